//! Reproduces §5 of Nam's paper: the planar arm with and without adaptation, 20 s.
//!
//! `cargo run --release --example paper [-- --out DIR]` writes adaptive.csv, nonadaptive.csv and
//! SVG figures to DIR (default out/paper) and prints a table of metrics.

use dynreg::control::nam::{AdaptationForm, DiscreteUpdate};
use dynreg::sim::{self, Run};
use dynreg_examples::scenario::{self, paper_arm};
use dynreg_examples::svg::{self, Plot, Series};
use std::path::PathBuf;

fn out_dir() -> PathBuf {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == "--out")
        .and_then(|i| args.get(i + 1))
        .map_or_else(|| PathBuf::from("out/paper"), PathBuf::from)
}

fn series<const P: usize>(
    run: &Run<2, P>,
    f: impl Fn(&sim::Record<2, P>) -> f64,
) -> Vec<(f64, f64)> {
    run.records.iter().map(|r| (r.t, f(r))).collect()
}

fn trajectory_figure(
    dir: &std::path::Path,
    file: &str,
    title: &str,
    run: &Run<2, 2>,
    axis: usize,
) -> std::io::Result<()> {
    let name = if axis == 0 { "x (m)" } else { "y (m)" };
    let doc = svg::render(
        &Plot {
            title,
            x_label: "t (s)",
            y_label: name,
            log_y: false,
        },
        &[
            Series {
                label: "model trajectory r",
                points: series(run, |r| r.r[axis]),
                color: "black",
                dotted: true,
            },
            Series {
                label: "system trajectory z",
                points: series(run, |r| r.z[axis]),
                color: "#1f77b4",
                dotted: false,
            },
        ],
    );
    std::fs::write(dir.join(file), doc)
}

fn row<const P: usize>(label: &str, run: &Run<2, P>, truth: Option<&dynreg::Vector<P>>) {
    let w = |a, b| sim::window(&run.records, a, b, truth);
    let (all, early, late) = (w(0.0, 20.0), w(0.0, 5.0), w(15.0, 20.0));
    let pe = all
        .final_parameter_error
        .map_or_else(|| "-".to_string(), |e| format!("{e:.3e}"));
    println!(
        "{label:<34} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.3e} {:>10.3e} {:>10} {:>9.1} {:>6}",
        early.task_rms,
        late.task_rms,
        late.task_max,
        late.joint_rms,
        run.records.last().map_or(0.0, |r| r.task_error()),
        pe,
        all.peak_torque,
        all.flagged
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = out_dir();
    std::fs::create_dir_all(&dir)?;
    let config = scenario::paper_sim_config();
    let adaptive = scenario::adaptive(paper_arm(), AdaptationForm::Direct, &config)?;
    let riccati = scenario::adaptive(paper_arm(), AdaptationForm::Riccati, &config)?;
    let baseline = scenario::nonadaptive(paper_arm(), &config)?;
    let sampled_1ms =
        scenario::adaptive_sampled(paper_arm(), 1e-3, DiscreteUpdate::Implicit, &config)?;
    let sampled_10ms =
        scenario::adaptive_sampled(paper_arm(), 1e-2, DiscreteUpdate::Implicit, &config)?;

    scenario::write_csv(&dir.join("adaptive.csv"), &adaptive)?;
    scenario::write_csv(&dir.join("nonadaptive.csv"), &baseline)?;
    trajectory_figure(
        &dir,
        "fig3_adaptive_x.svg",
        "Figure 3: x of the adaptive system and the model",
        &adaptive,
        0,
    )?;
    trajectory_figure(
        &dir,
        "fig4_adaptive_y.svg",
        "Figure 4: y of the adaptive system and the model",
        &adaptive,
        1,
    )?;
    trajectory_figure(
        &dir,
        "fig5_nonadaptive_x.svg",
        "Figure 5: x of the non-adaptive system and the model",
        &baseline,
        0,
    )?;
    trajectory_figure(
        &dir,
        "fig6_nonadaptive_y.svg",
        "Figure 6: y of the non-adaptive system and the model",
        &baseline,
        1,
    )?;
    std::fs::write(
        dir.join("lambda.svg"),
        svg::render(
            &Plot {
                title: "Parameter estimates (truth I2 = 3.5, m2 = 32)",
                x_label: "t (s)",
                y_label: "estimate",
                log_y: false,
            },
            &[
                Series {
                    label: "I2 estimate",
                    points: series(&adaptive, |r| r.lambda_hat[0]),
                    color: "#d62728",
                    dotted: false,
                },
                Series {
                    label: "m2 estimate",
                    points: series(&adaptive, |r| r.lambda_hat[1]),
                    color: "#1f77b4",
                    dotted: false,
                },
            ],
        ),
    )?;
    std::fs::write(
        dir.join("error.svg"),
        svg::render(
            &Plot {
                title: "Task error |z - r|",
                x_label: "t (s)",
                y_label: "|z - r| (m)",
                log_y: true,
            },
            &[
                Series {
                    label: "adaptive",
                    points: series(&adaptive, |r| r.task_error()),
                    color: "#1f77b4",
                    dotted: false,
                },
                Series {
                    label: "non-adaptive",
                    points: series(&baseline, |r| r.task_error()),
                    color: "#d62728",
                    dotted: false,
                },
                Series {
                    label: "1.2 e^-t",
                    points: series(&adaptive, |r| 1.2 * (-r.t).exp()),
                    color: "gray",
                    dotted: true,
                },
            ],
        ),
    )?;

    let truth = dynreg::Vector::<2>::new(3.5, 32.0);
    println!(
        "Paper, SPEC §5: planar2, 20 s, K = [-2 0 -2 0; 0 -2 0 -2], kappa = 1000, delta0 = 1e-3"
    );
    println!(
        "{:<34} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10} {:>9} {:>6}",
        "run",
        "rms 0-5",
        "rms 15-20",
        "max 15-20",
        "q rms15-20",
        "err(20)",
        "|dlambda|",
        "peak tau",
        "flags"
    );
    row("adaptive (direct 3.10)", &adaptive, Some(&truth));
    row("adaptive (Riccati 3.11-3.14)", &riccati, Some(&truth));
    row("non-adaptive (computed torque)", &baseline, Some(&truth));
    row(
        "adaptive sampled h=1ms implicit",
        &sampled_1ms,
        Some(&truth),
    );
    row(
        "adaptive sampled h=10ms implicit",
        &sampled_10ms,
        Some(&truth),
    );
    if let Some(last) = adaptive.records.last() {
        println!(
            "final estimate (direct): I2 = {:.6}, m2 = {:.6}",
            last.lambda_hat[0], last.lambda_hat[1]
        );
    }
    println!(
        "(errors in m: rms/max of |z - r| over windows; q rms in rad; |dlambda| = |lambda_hat(20) - lambda_true|)"
    );
    println!("integrator (adaptive, direct): {:?}", adaptive.stats);

    println!();
    println!(
        "Point-mass payload (2 kg at l2), not in the paper: truth in standard parameters (32, 8.5, 5.375)"
    );
    let payload_cfg = scenario::paper_sim_config();
    for kappa in [1000.0, 10.0] {
        let run = scenario::payload_two_parameter(kappa, None, &payload_cfg)?;
        row(&format!("2-param, kappa={kappa}, no remedy"), &run, None);
        let first_fallback = run
            .records
            .iter()
            .find(|r| r.status.mass_matrix_fallback)
            .map(|r| r.t);
        println!(
            "  first singular D-hat at t = {first_fallback:?}; final estimate {:?}",
            run.records.last().map(|r| r.lambda_hat.as_slice().to_vec())
        );
        let boxed = scenario::payload_two_parameter(
            kappa,
            Some((
                dynreg::Vector::<2>::new(0.1, 1.0),
                dynreg::Vector::<2>::new(50.0, 100.0),
            )),
            &payload_cfg,
        )?;
        row(
            &format!("2-param, kappa={kappa}, box projection"),
            &boxed,
            None,
        );
    }
    let std_truth = dynreg_examples::planar2_closed_form::Planar2Standard::with_tip_mass(2.0);
    for kappa in [1.0, 10.0, 1000.0] {
        let run = scenario::payload_standard(kappa, &payload_cfg)?;
        row(
            &format!("3 std params, kappa={kappa}"),
            &run,
            Some(&std_truth),
        );
    }
    println!("wrote {}", dir.display());
    Ok(())
}
