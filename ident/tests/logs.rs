//! Every error path of the CSV reader and the pre-processing, each naming the file, the line and
//! the column; and the filter and differences against closed forms.

// Per-joint quantities of several vectors are compared by one joint index.
#![allow(clippy::needless_range_loop)]

use dynreg_ident::filter::{Preprocess, differentiate, filtfilt, prepare};
use dynreg_ident::log::{check_enough, parse_log, read_log};

fn err(text: &str, dof: usize) -> String {
    parse_log(text, "arm.csv", dof, true)
        .unwrap_err()
        .to_string()
}

fn assert_names(message: &str, parts: &[&str]) {
    for p in parts {
        assert!(message.contains(p), "`{message}` does not name `{p}`");
    }
}

const GOOD: &str =
    "t,q0,q1,tau0,tau1\n0,0.1,0.2,1,2\n0.01,0.11,0.21,1.1,2.1\n0.02,0.12,0.22,1.2,2.2\n";

#[test]
fn a_good_log_reads_in_any_column_order_with_comments_and_extra_columns() {
    let text = "# logged on the bench\nt, tau1 ,q1,q0,tau0,temperature\n0,2,0.2,0.1,1,31\n\n0.01,2.1,0.21,0.11,1.1,31\n";
    let log = parse_log(text, "arm.csv", 2, true).unwrap();
    assert_eq!(log.q, vec![vec![0.1, 0.2], vec![0.11, 0.21]]);
    assert_eq!(log.tau, Some(vec![vec![1.0, 2.0], vec![1.1, 2.1]]));
    assert_eq!(log.lines, vec![3, 5]);
    assert_eq!(log.ignored, vec!["temperature".to_string()]);
    assert!(log.qd.is_none() && log.qdd.is_none());
    assert_eq!(parse_log(GOOD, "arm.csv", 2, true).unwrap().len(), 3);
}

#[test]
fn empty_file_and_header_only() {
    assert_names(&err("", 2), &["arm.csv", "no header"]);
    assert_names(&err("# only a comment\n", 2), &["arm.csv", "no header"]);
    assert_names(
        &err("t,q0,q1,tau0,tau1\n", 2),
        &["arm.csv", "no samples", "line 1"],
    );
}

#[test]
fn missing_columns() {
    assert_names(
        &err("q0,q1,tau0,tau1\n1,2,3,4\n", 2),
        &["arm.csv:1", "missing column `t`"],
    );
    assert_names(
        &err("t,q0,tau0,tau1\n0,1,2,3\n", 2),
        &["arm.csv:1", "missing column `q1`", "1 of the robot's 2"],
    );
    assert_names(
        &err("t,q0,q1,tau0\n0,1,2,3\n", 2),
        &["arm.csv:1", "missing column `tau1`"],
    );
    assert_names(
        &err("t,q0,q1\n0,1,2\n", 2),
        &["arm.csv:1", "missing column `tau0`"],
    );
    assert_names(
        &err("t,q0,q1,qd0,tau0,tau1\n0,1,2,3,4,5\n", 2),
        &["arm.csv:1", "missing column `qd1`"],
    );
    assert_names(
        &err("t,q0,q1,qdd1,tau0,tau1\n0,1,2,3,4,5\n", 2),
        &["arm.csv:1", "missing column `qdd0`"],
    );
    // Torques are optional where they are not needed (an excitation file).
    assert!(parse_log("t,q0,q1\n0,1,2\n", "arm.csv", 2, false).is_ok());
}

#[test]
fn wrong_joint_count() {
    // A log of a 3-joint arm given to a 2-joint model.
    let e = err("t,q0,q1,q2,tau0,tau1,tau2\n0,1,2,3,4,5,6\n", 2);
    assert_names(
        &e,
        &[
            "arm.csv:1",
            "column `q2`",
            "at least 3 joints",
            "the robot has 2",
        ],
    );
    // A log of a 1-joint arm given to a 2-joint model.
    assert_names(
        &err("t,q0,tau0\n0,1,2\n", 2),
        &["arm.csv:1", "missing column `q1`", "1 of the robot's 2"],
    );
}

#[test]
fn duplicate_column() {
    assert_names(
        &err("t,q0,q1,q0,tau0,tau1\n0,1,2,3,4,5\n", 2),
        &["arm.csv:1", "column `q0` appears twice", "columns 2 and 4"],
    );
}

#[test]
fn bad_values() {
    let at = |row: &str| err(&format!("t,q0,q1,tau0,tau1\n0,1,2,3,4\n{row}\n"), 2);
    assert_names(
        &at("0.01,1,abc,3,4"),
        &[
            "arm.csv:3",
            "column `q1` (column 3)",
            "`abc` is not a number",
        ],
    );
    assert_names(
        &at("0.01,1,2,NaN,4"),
        &[
            "arm.csv:3",
            "column `tau0` (column 4)",
            "NaN is not a finite number",
        ],
    );
    assert_names(
        &at("0.01,1,2,3,inf"),
        &[
            "arm.csv:3",
            "column `tau1` (column 5)",
            "inf is not a finite number",
        ],
    );
    assert_names(
        &at("0.01,1,,3,4"),
        &["arm.csv:3", "column `q1`", "`` is not a number"],
    );
    assert_names(
        &at("0.01,1,2,3"),
        &["arm.csv:3", "4 fields", "header (line 1) has 5 columns"],
    );
    assert_names(&at("0.01,1,2,3,4,5"), &["arm.csv:3", "6 fields"]);
}

#[test]
fn time_must_increase() {
    let e = err(
        "t,q0,q1,tau0,tau1\n0,1,2,3,4\n0.01,1,2,3,4\n0.01,1,2,3,4\n",
        2,
    );
    assert_names(
        &e,
        &[
            "arm.csv:4",
            "column `t`",
            "does not increase",
            "line 3 has 0.01",
        ],
    );
    let e = err("t,q0,q1,tau0,tau1\n0,1,2,3,4\n# pause\n-1,1,2,3,4\n", 2);
    assert_names(&e, &["arm.csv:4", "column `t`", "line 2 has 0"]);
}

#[test]
fn too_few_samples() {
    let e = check_enough("arm.csv", 5, 7, 43).unwrap_err().to_string();
    assert_names(
        &e,
        &[
            "arm.csv",
            "too few samples",
            "5 samples × 7 joints = 35",
            "43 parameters",
        ],
    );
    assert!(check_enough("arm.csv", 7, 7, 43).is_ok());
}

#[test]
fn a_file_that_cannot_be_read_is_named() {
    let e = read_log(std::path::Path::new("/nonexistent/arm.csv"), 2, true)
        .unwrap_err()
        .to_string();
    assert_names(&e, &["/nonexistent/arm.csv", "cannot read"]);
}

#[test]
fn preprocessing_errors_name_the_line() {
    let mut text = String::from("t,q0,tau0\n");
    for k in 0..50 {
        let t = if k == 30 { 0.3051 } else { k as f64 * 0.01 };
        text.push_str(&format!("{t},{},1\n", (t * 3.0).sin()));
    }
    let log = parse_log(&text, "arm.csv", 1, true).unwrap();
    let e = prepare(&log, &Preprocess::default())
        .unwrap_err()
        .to_string();
    assert_names(&e, &["arm.csv:32", "column `t`", "constant sample rate"]);
    // Without filtering, a varying rate is fine.
    assert!(
        prepare(
            &log,
            &Preprocess {
                cutoff: None,
                ..Preprocess::default()
            }
        )
        .is_ok()
    );
    let uniform = parse_log(&text.replace("0.3051,", "0.3,"), "arm.csv", 1, true).unwrap();
    let e = prepare(
        &uniform,
        &Preprocess {
            cutoff: Some(60.0),
            ..Preprocess::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert_names(&e, &["arm.csv", "cutoff 60 Hz", "half the sample rate"]);
    let e = prepare(
        &uniform,
        &Preprocess {
            order: 3,
            ..Preprocess::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert_names(&e, &["order 3"]);
    let e = prepare(
        &uniform,
        &Preprocess {
            decimate: 0,
            ..Preprocess::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert_names(&e, &["decimation"]);
}

/// The zero-phase filter passes a slow sine unchanged (no lag), removes a fast one, and the
/// differences of the filtered signal give the derivatives.
#[test]
fn filter_and_differences_against_closed_forms() {
    let rate = 1000.0;
    let t: Vec<f64> = (0..5000).map(|k| k as f64 / rate).collect();
    let w = std::f64::consts::TAU * 0.7;
    let slow: Vec<f64> = t.iter().map(|t| (w * t).sin()).collect();
    let fast: Vec<f64> = t
        .iter()
        .map(|t| 0.1 * (std::f64::consts::TAU * 80.0 * t).sin())
        .collect();
    let mixed: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + b).collect();
    let out = filtfilt(&mixed, 5.0, rate, 4);
    // Away from the ends (one second each): within 1e-6 of the slow sine (|H|² at 0.7/5 Hz is 1 − 1.5e-7; the fast
    // one is attenuated by (5/80)^8).
    for k in 1000..4000 {
        assert!(
            (out[k] - slow[k]).abs() < 1e-6,
            "t = {}: {} vs {}",
            t[k],
            out[k],
            slow[k]
        );
    }
    // Central differences are off by about ω·(ωh)²/6 = 1.4e-5 in q̇ here.
    let d = differentiate(&t, &out);
    let dd = differentiate(&t, &d);
    for k in 1000..4000 {
        assert!((d[k] - w * (w * t[k]).cos()).abs() < 2e-5, "q̇ at {}", t[k]);
        assert!(
            (dd[k] + w * w * (w * t[k]).sin()).abs() < 1e-3,
            "q̈ at {}",
            t[k]
        );
    }
    // Non-uniform grid: second order exact for a parabola.
    let tn = [0.0, 0.1, 0.25, 0.3, 0.5];
    let x: Vec<f64> = tn.iter().map(|t| 3.0 * t * t - t).collect();
    let dx = differentiate(&tn, &x);
    for k in 1..4 {
        assert!((dx[k] - (6.0 * tn[k] - 1.0)).abs() < 1e-12);
    }
}
