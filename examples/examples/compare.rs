//! Computed torque, Nam's law, Slotine–Li and the composite law, plain and with the robust
//! modifications, on planar2, UR5 and Panda: every scenario of `compare::scenarios`, the
//! point-mass payload on planar2, a Monte-Carlo sweep, step times.
//!
//! `cargo run --release --example compare [-- --out DIR] [--only ROBOT] [--runs N]` prints the
//! markdown tables and writes them with SVG plots to DIR (default out/compare).
//!
//! To run one law on one robot, see the `dynreg_examples::compare` module docs: the robot is a
//! type, the law a value.

use dynreg::{Manipulator, Vector};
use dynreg_examples::compare::report::{self, TABLE_HEADER};
use dynreg_examples::compare::sweep::{self, SweepSettings};
use dynreg_examples::compare::{self, Law, Metrics, Row, Sampling, Tuning, planar};
use dynreg_robots::panda::Panda;
use dynreg_robots::planar2::Planar2;
use dynreg_robots::ur5::Ur5;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

struct Args {
    out: PathBuf,
    only: Option<String>,
    runs: usize,
    tuning: Tuning,
}

fn args() -> Args {
    let a: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        a.iter()
            .position(|x| x == flag)
            .and_then(|i| a.get(i + 1))
            .cloned()
    };
    Args {
        out: value("--out").map_or_else(|| PathBuf::from("out/compare"), PathBuf::from),
        only: value("--only"),
        runs: value("--runs").and_then(|r| r.parse().ok()).unwrap_or(40),
        tuning: Tuning {
            gamma: value("--gamma")
                .and_then(|g| g.parse().ok())
                .unwrap_or(Tuning::default().gamma),
            kappa: value("--kappa")
                .and_then(|g| g.parse().ok())
                .unwrap_or(Tuning::default().kappa),
            ..Tuning::default()
        },
    }
}

/// Scenarios × laws on one robot, its plots and step times; returns the markdown.
fn robot_section<M, const N: usize, const P: usize>(
    model: &M,
    duration: f64,
    tuning: &Tuning,
    out: &Path,
    extra_rows: Vec<Row<N, P>>,
) -> std::io::Result<String>
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let scenarios = compare::scenarios(model, duration);
    let mut rows = compare::compare(model, &scenarios, &Law::ALL, tuning);
    rows.extend(extra_rows);
    let mut md = format!(
        "### {} ({N} joints, {P} parameters, {duration} s)\n\n",
        M::NAME
    );
    md.push_str(TABLE_HEADER);
    md.push_str(&report::table_rows(&rows));
    md.push('\n');
    let mut names: Vec<&str> = Vec::new();
    for r in &rows {
        if !names.contains(&r.scenario.as_str()) {
            names.push(&r.scenario);
        }
    }
    for (i, name) in names.iter().enumerate() {
        let of: Vec<&Row<N, P>> = rows.iter().filter(|r| r.scenario == *name).collect();
        let file = format!("{}_{i}.svg", M::NAME);
        report::error_plot(&out.join(&file), &format!("{}: {name}", M::NAME), &of)?;
    }
    let times = compare::step_times(model, &scenarios[0], &Law::ALL, tuning, 1.0);
    md.push_str(&report::step_time_table(M::NAME, &times));
    md.push('\n');
    Ok(md)
}

/// planar2's extra cases: the point-mass payload its [I2, m2] model cannot represent, on the
/// comparison's trajectory and in the paper's §5 setting; the payload case in continuous time.
fn planar2_extras(tuning: &Tuning, duration: f64) -> Vec<Row<2, 2>> {
    let scenarios = compare::scenarios(&Planar2, duration);
    let base = &scenarios[0];
    let point_mass = planar::point_mass_plant();
    let (paper_case, paper_tuning) = planar::paper_point_mass_case(base, tuning);
    let mut rows = Vec::new();
    for law in Law::ALL {
        let case = planar::point_mass_case(base);
        let trace = compare::run_law(law, &Planar2, &point_mass, &case, tuning, false);
        rows.push(row(law, &case.name, trace, None));
        let trace = compare::run_law(
            law,
            &Planar2,
            &point_mass,
            &paper_case,
            &paper_tuning,
            false,
        );
        rows.push(row(law, &paper_case.name, trace, None));
        let mut case = base.case.clone();
        case.name = "payload, continuous time".into();
        case.sampling = Sampling::Continuous;
        let trace = compare::run_law(law, &Planar2, &base.plant(&Planar2), &case, tuning, false);
        rows.push(row(law, &case.name, trace, case.lambda_final.as_ref()));
    }
    rows
}

fn row<const N: usize, const P: usize>(
    law: Law,
    scenario: &str,
    trace: Result<compare::Trace<N, P>, String>,
    truth: Option<&Vector<P>>,
) -> Row<N, P> {
    Row {
        robot: "planar2",
        scenario: scenario.to_string(),
        law,
        result: trace
            .as_ref()
            .map(|t| Metrics::of(t, truth))
            .map_err(Clone::clone),
        trace: trace.ok(),
    }
}

/// The effect of each robust modification alone, on the noisy-measurement scenario.
fn modification_section<M, const N: usize, const P: usize>(model: &M, tuning: &Tuning) -> String
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let scenarios = compare::scenarios(model, 10.0);
    let noisy = scenarios
        .iter()
        .find(|s| s.case.name.starts_with("noise"))
        .unwrap_or(&scenarios[0]);
    let variants: [(&str, Law, Tuning); 6] = [
        ("none", Law::SlotineLi, *tuning),
        (
            "projection (physical set, D̂ ⪰ margin)",
            Law::SlotineLiRobust,
            *tuning,
        ),
        (
            "projection + σ-modification (σ = 0.1 /s)",
            Law::SlotineLiRobust,
            Tuning {
                sigma: 0.1,
                ..*tuning
            },
        ),
        (
            "projection + dead zone (width 0.02)",
            Law::SlotineLiRobust,
            Tuning {
                dead_zone: 0.02,
                ..*tuning
            },
        ),
        ("none", Law::Nam, *tuning),
        (
            "projection (physical set, D̂ ⪰ margin)",
            Law::NamRobust,
            *tuning,
        ),
    ];
    let mut md = format!(
        "Each robust modification on {} alone: scenario \"{}\", 10 s.\n\n\
         | robot | law | modification | final RMS (rad) | ‖λ̂−λ‖/‖λ‖ end | peak τ (N·m) |\n\
         |---|---|---|---|---|---|\n",
        M::NAME,
        noisy.case.name
    );
    for (label, law, t) in variants {
        let cell = compare::run_law(law, model, &noisy.plant(model), &noisy.case, &t, false)
            .map(|trace| Metrics::of(&trace, noisy.case.lambda_final.as_ref()));
        let _ = match cell {
            Ok(m) => writeln!(
                md,
                "| {} | {} | {label} | {:.2e} | {} | {:.1} |",
                M::NAME,
                law.name(),
                m.final_joint_rms,
                m.parameter_error.map_or("—".into(), |e| format!("{e:.3}")),
                m.peak_torque
            ),
            Err(e) => writeln!(
                md,
                "| {} | {} | {label} | failed: {e} | | |",
                M::NAME,
                law.name()
            ),
        };
    }
    md.push('\n');
    md
}

fn sweep_section<M, const N: usize, const P: usize>(
    model: &M,
    tuning: &Tuning,
    settings: &SweepSettings,
) -> String
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let outcomes = sweep::sweep(model, &Law::ALL, tuning, settings);
    report::sweep_table(M::NAME, &outcomes, settings.tolerance)
}

fn main() -> std::io::Result<()> {
    let args = args();
    std::fs::create_dir_all(&args.out)?;
    let wanted = |name: &str| args.only.as_deref().is_none_or(|o| o == name);
    let base = args.tuning;
    let mut md = String::from("## Comparison\n\n");
    let mut sweeps = String::from("## Monte-Carlo sweep\n\n");
    let settings = SweepSettings {
        runs: args.runs,
        ..SweepSettings::default()
    };
    let _ = writeln!(
        sweeps,
        "{} runs per law; λ̂(0) = λ(1 + u), u uniform in ±{:.0} % per parameter; q(0) = q_d(0) + \
         uniform ±{} rad; {} s at 1 kHz; bounded: finite and max ‖q − q_d‖ < {} rad.\n",
        settings.runs,
        100.0 * settings.parameter_error,
        settings.initial_error,
        settings.duration,
        settings.bound
    );
    if wanted("planar2") {
        let tuning = base.scaled_to::<2, 2>();
        let extras = planar2_extras(&tuning, 20.0);
        md.push_str(&robot_section(&Planar2, 20.0, &tuning, &args.out, extras)?);
        md.push_str(&modification_section(&Planar2, &tuning));
        sweeps.push_str(&sweep_section(&Planar2, &tuning, &settings));
        sweeps.push('\n');
    }
    if wanted("ur5") {
        let tuning = base.scaled_to::<6, 8>();
        md.push_str(&robot_section(&Ur5, 10.0, &tuning, &args.out, Vec::new())?);
        md.push_str(&modification_section(&Ur5, &tuning));
        sweeps.push_str(&sweep_section(&Ur5, &tuning, &settings));
        sweeps.push('\n');
    }
    if wanted("panda") {
        let tuning = base.scaled_to::<7, 70>();
        md.push_str(&robot_section(
            &Panda,
            10.0,
            &tuning,
            &args.out,
            Vec::new(),
        )?);
        let panda = SweepSettings {
            runs: settings.runs.div_ceil(4),
            ..settings
        };
        sweeps.push_str(&sweep_section(&Panda, &tuning, &panda));
        sweeps.push('\n');
    }
    md.push_str(&sweeps);
    print!("{md}");
    std::fs::write(args.out.join("compare.md"), &md)
}
