//! Trajectory optimization with the generated derivatives: iLQR moves the Panda from its ready
//! pose to a target in 1 s, within the joint torque limits of its URDF (87 N·m on joints 1–4,
//! 12 N·m on 5–7), on the generated model at its nominal parameters. Each iteration linearizes
//! all 100 steps with `dynreg::linearize` (∂q̈/∂q, ∂q̈/∂q̇, D⁻¹ from the generated ∂τ/∂q, ∂τ/∂q̇).
//!
//! `cargo run --release --example ilqr [-- --out DIR]` prints the iterations and writes
//! joints.svg (q against the target), torques.svg (τ/τ_max) and cost.svg to DIR (default
//! out/ilqr).

use dynreg::{Manipulator, Vector};
use dynreg_examples::ilqr::Problem;
use dynreg_examples::svg::{self, Plot, Series};
use dynreg_robots::panda::Panda;
use std::path::PathBuf;
use std::time::Instant;

const COLORS: [&str; 7] = [
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
];
const LABELS: [&str; 7] = ["q1", "q2", "q3", "q4", "q5", "q6", "q7"];
const TARGETS: [&str; 7] = ["q1*", "q2*", "q3*", "q4*", "q5*", "q6*", "q7*"];

fn out_dir() -> Result<PathBuf, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => Ok(PathBuf::from("out/ilqr")),
        [flag, dir] if flag == "--out" => Ok(PathBuf::from(dir)),
        _ => Err(format!(
            "usage: ilqr [--out DIR] (got {:?})",
            args.join(" ")
        )),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = out_dir()?;
    let model = Panda;
    let lambda = model.nominal();
    let problem = Problem::<7> {
        q0: Vector::<7>::from_column_slice(&[0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]),
        qd0: Vector::<7>::zeros(),
        q_target: Vector::<7>::from_column_slice(&[0.8, -0.3, 0.4, -1.8, 0.5, 1.9, 0.2]),
        h: 0.01,
        steps: 100,
        torque_limit: Vector::<7>::from_column_slice(&[87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]),
        w_q: 10.0,
        w_qd: 0.1,
        w_tau: 1e-3,
        w_q_final: 1e4,
        w_qd_final: 1e3,
    };
    let start = Instant::now();
    let solution = problem.solve(&model, &lambda, 60)?;
    let elapsed = start.elapsed();
    println!(
        "{:>4} {:>14} {:>7} {:>9} {:>8}",
        "iter", "cost", "alpha", "mu", "clamped"
    );
    println!(
        "{:>4} {:>14.6e}   (gravity compensation at q0)",
        0, solution.initial_cost
    );
    for (k, it) in solution.iterations.iter().enumerate() {
        println!(
            "{:>4} {:>14.6e} {:>7.4} {:>9.1e} {:>8}",
            k + 1,
            it.cost,
            it.alpha,
            it.mu,
            it.clamped
        );
    }
    let t = &solution.trajectory;
    let last = problem.steps;
    println!(
        "{} iterations in {:.1} ms; final |q − q*|∞ = {:.2e} rad, |q̇|∞ = {:.2e} rad/s, peak |τᵢ|/τ_max,i = {:.3}",
        solution.iterations.len(),
        elapsed.as_secs_f64() * 1e3,
        (t.q[last] - problem.q_target).amax(),
        t.qd[last].amax(),
        t.tau
            .iter()
            .map(|tau| tau.component_div(&problem.torque_limit).amax())
            .fold(0.0, f64::max)
    );

    std::fs::create_dir_all(&dir)?;
    let time = |k: usize| k as f64 * problem.h;
    let mut joints: Vec<Series<'_>> = Vec::new();
    let mut torques: Vec<Series<'_>> = Vec::new();
    for i in 0..7 {
        joints.push(Series {
            label: LABELS[i],
            points: t
                .q
                .iter()
                .enumerate()
                .map(|(k, q)| (time(k), q[i]))
                .collect(),
            color: COLORS[i],
            dotted: false,
        });
        joints.push(Series {
            label: TARGETS[i],
            points: vec![
                (0.0, problem.q_target[i]),
                (time(last), problem.q_target[i]),
            ],
            color: COLORS[i],
            dotted: true,
        });
        torques.push(Series {
            label: LABELS[i],
            points: t
                .tau
                .iter()
                .enumerate()
                .map(|(k, tau)| (time(k), tau[i] / problem.torque_limit[i]))
                .collect(),
            color: COLORS[i],
            dotted: false,
        });
    }
    let figures = [
        (
            "joints.svg",
            Plot {
                title: "Panda, iLQR: joint positions (dotted: target)",
                x_label: "t (s)",
                y_label: "q (rad)",
                log_y: false,
            },
            joints,
        ),
        (
            "torques.svg",
            Plot {
                title: "Panda, iLQR: torques relative to their limits",
                x_label: "t (s)",
                y_label: "τ / τ_max",
                log_y: false,
            },
            torques,
        ),
        (
            "cost.svg",
            Plot {
                title: "iLQR cost per iteration",
                x_label: "iteration",
                y_label: "cost",
                log_y: true,
            },
            vec![Series {
                label: "cost",
                points: std::iter::once((0.0, solution.initial_cost))
                    .chain(
                        solution
                            .iterations
                            .iter()
                            .enumerate()
                            .map(|(k, it)| ((k + 1) as f64, it.cost)),
                    )
                    .collect(),
                color: COLORS[0],
                dotted: false,
            }],
        ),
    ];
    for (file, plot, series) in &figures {
        std::fs::write(dir.join(file), svg::render(plot, series))?;
    }
    println!(
        "wrote joints.svg, torques.svg and cost.svg to {}",
        dir.display()
    );
    Ok(())
}
