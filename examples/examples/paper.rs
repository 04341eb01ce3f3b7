//! Reproduces §5 of Nam's paper: the planar arm with and without adaptation, 20 s.
//!
//! `cargo run --release --example paper [-- --out DIR]` writes adaptive.csv, nonadaptive.csv and
//! SVG figures (fig3–fig6, lambda.svg, error.svg) to DIR (default out/paper) and prints a table
//! of metrics. The sampled runs evaluate the held torque at the predicted midpoint of each
//! period (the default); one row shows the torque evaluated at the sample instead.

use dynreg::control::law::Discretization;
use dynreg::control::nam::{AdaptationForm, DiscreteUpdate, EvaluationPoint};
use dynreg::sim::{self, Run};
use dynreg_examples::svg::{self, Plot, Series};
use dynreg_examples::{metrics_header, metrics_row, scenario};
use std::path::{Path, PathBuf};

fn out_dir() -> Result<PathBuf, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => Ok(PathBuf::from("out/paper")),
        [flag, dir] if flag == "--out" => Ok(PathBuf::from(dir)),
        _ => Err(format!(
            "usage: paper [--out DIR] (got {:?})",
            args.join(" ")
        )),
    }
}

fn series<const P: usize>(
    run: &Run<2, P>,
    f: impl Fn(&sim::Record<2, P>) -> f64,
) -> Vec<(f64, f64)> {
    run.records.iter().map(|r| (r.t, f(r))).collect()
}

fn trajectory_figure(
    dir: &Path,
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
                label: "model trajectory r = G(q_d)",
                points: series(run, |r| r.r[axis]),
                color: "black",
                dotted: true,
            },
            Series {
                label: "system trajectory z = G(q)",
                points: series(run, |r| r.z[axis]),
                color: "#1f77b4",
                dotted: false,
            },
        ],
    );
    std::fs::write(dir.join(file), doc)
}

/// The diverging 5 ms forward-Euler run. Once its estimate has run away the closed loop blows up,
/// and the plant integration may stop (step too small, or a non-finite state) before 20 s: then
/// the run up to shortly before that instant is shown, and the label says so.
fn forward_euler_5ms(config: &sim::SimConfig<2>) -> Result<(Run<2, 2>, String), sim::SimError> {
    let label = "adaptive sampled 5 ms, forward Euler".to_string();
    let run = |c: &sim::SimConfig<2>| {
        scenario::adaptive_sampled(scenario::KAPPA, 5e-3, DiscreteUpdate::ForwardEuler, c)
    };
    match run(config) {
        Ok(r) => Ok((r, label)),
        Err(sim::SimError::Integrator(
            sim::IntegratorError::StepTooSmall { t } | sim::IntegratorError::NotFinite { t },
        )) => {
            let mut shorter = *config;
            shorter.t_end = (0.9 * t / config.dt_out).floor() * config.dt_out;
            println!("forward Euler at 5 ms: the closed loop blew up at t = {t:.2} s");
            Ok((
                run(&shorter)?,
                format!("sampled 5 ms, Euler (to {:.2} s)", shorter.t_end),
            ))
        }
        Err(e) => Err(e),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = out_dir()?;
    std::fs::create_dir_all(&dir)?;
    let config = scenario::paper_sim_config();
    let adaptive = scenario::adaptive(AdaptationForm::Direct, &config)?;
    let riccati = scenario::adaptive(AdaptationForm::Riccati, &config)?;
    let baseline = scenario::nonadaptive(&config)?;
    let sampled_1ms =
        scenario::adaptive_sampled(scenario::KAPPA, 1e-3, DiscreteUpdate::Implicit, &config)?;
    let sampled_5ms =
        scenario::adaptive_sampled(scenario::KAPPA, 5e-3, DiscreteUpdate::Implicit, &config)?;
    // The torque evaluated at the sample and held, as the sampled law was first written.
    let mut at_sample = scenario::paper_config(scenario::KAPPA, AdaptationForm::Direct);
    at_sample.evaluation_point = EvaluationPoint::Sample;
    let sampled_1ms_at_sample =
        scenario::sampled(at_sample, 1e-3, Discretization::SampledLoop, &config)?;
    let (euler_5ms, euler_label) = forward_euler_5ms(&config)?;

    scenario::write_csv(&dir.join("adaptive.csv"), &adaptive)?;
    scenario::write_csv(&dir.join("nonadaptive.csv"), &baseline)?;
    let figures = [
        (
            "fig3_adaptive_x.svg",
            "Figure 3: x of the adaptive system and the model",
            &adaptive,
            0,
        ),
        (
            "fig4_adaptive_y.svg",
            "Figure 4: y of the adaptive system and the model",
            &adaptive,
            1,
        ),
        (
            "fig5_nonadaptive_x.svg",
            "Figure 5: x of the non-adaptive system and the model",
            &baseline,
            0,
        ),
        (
            "fig6_nonadaptive_y.svg",
            "Figure 6: y of the non-adaptive system and the model",
            &baseline,
            1,
        ),
    ];
    for (file, title, run, axis) in figures {
        trajectory_figure(&dir, file, title, run, axis)?;
    }
    std::fs::write(
        dir.join("lambda.svg"),
        svg::render(
            &Plot {
                title: "Parameter estimates, adaptive run (truth I2 = 3.5, m2 = 32)",
                x_label: "t (s)",
                y_label: "estimate",
                log_y: false,
            },
            &[
                Series {
                    label: "I2 estimate (kg m^2)",
                    points: series(&adaptive, |r| r.lambda_hat[0]),
                    color: "#d62728",
                    dotted: false,
                },
                Series {
                    label: "m2 estimate (kg)",
                    points: series(&adaptive, |r| r.lambda_hat[1]),
                    color: "#1f77b4",
                    dotted: false,
                },
            ],
        ),
    )?;
    let e0 = adaptive.records.first().map_or(1.0, |r| r.task_error());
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
                    label: "|z(0) - r(0)| e^-t",
                    points: series(&adaptive, |r| e0 * (-r.t).exp()),
                    color: "gray",
                    dotted: true,
                },
            ],
        ),
    )?;

    let truth = scenario::paper_truth();
    println!(
        "Nam, section 5: planar2, 20 s, K = [-2 0 -2 0; 0 -2 0 -2], kappa = 1000, delta0 = 1e-3,"
    );
    println!("truth [I2, m2] = [3.5, 32], initial estimate [3, 30], q(0) = [pi/4, pi/3]");
    println!("{}", metrics_header());
    let error = |run: &Run<2, 2>| run.records.last().map(|r| (r.lambda_hat - truth).norm());
    let runs = [
        ("adaptive (direct, 3.10)", &adaptive),
        ("adaptive (R-ODE, 3.11-3.14)", &riccati),
        ("non-adaptive (computed torque)", &baseline),
        ("adaptive sampled 1 ms, implicit", &sampled_1ms),
        ("adaptive sampled 5 ms, implicit", &sampled_5ms),
        ("sampled 1 ms, torque at the sample", &sampled_1ms_at_sample),
        (euler_label.as_str(), &euler_5ms),
    ];
    for (label, run) in runs {
        println!("{}", metrics_row(label, run, error(run)));
    }
    println!(
        "(|z - r| in m: rms/max over the window; q rms in rad; err(end) = |z - r| at 20 s; \
         |dlam| = |lambda_hat(20) - truth|; peak |tau_i| in N m; D fallb = samples where D-hat failed to factor)"
    );
    if let Some(last) = adaptive.records.last() {
        println!(
            "final estimate (direct): I2 = {:.6}, m2 = {:.6}; |z(0) - r(0)| = {e0:.4} m, \
             |z(0) - r(0)| e^-20 = {:.2e} m",
            last.lambda_hat[0],
            last.lambda_hat[1],
            e0 * (-20.0_f64).exp()
        );
    }
    println!("integrator (adaptive, direct): {:?}", adaptive.stats);
    println!("wrote {}", dir.display());
    Ok(())
}
