//! The case the paper skips (docs/paper.md §6.4, §9): a 2 kg point mass at the tip of link 2, simulated
//! faithfully (the plant is planar2 with link 2's standard parameters, so the payload also moves
//! link 2's centre of mass), under
//!
//! - the paper's two-parameter law λ = [I2, m2], which cannot represent that truth, with and
//!   without projection onto the physically consistent set (D̂ kept positive definite);
//! - the law on link 2's standard parameters (λ ∈ R¹⁰, of which m, m·cx, m·cy, Izz enter planar
//!   motion), which can, for several κ: adapting m, m·cx, Izz (the rest held at known values), and
//!   m·cy as well.
//!
//! `cargo run --release --example payload` prints the table.

use dynreg::control::robust::Modifications;
use dynreg::sim::Run;
use dynreg_examples::scenario::{self, Mode, payload_standard, payload_two_parameter};
use dynreg_examples::{metrics_header, metrics_row};
use dynreg_robots::planar2::Planar2;
use dynreg_robots::planar2_standard::Planar2Standard;

/// Length of the standard-parameter runs (s): long enough to see whether λ̂ converges.
const STANDARD_DURATION: f64 = 60.0;

/// Which standard parameters the law adapts.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Adapted {
    /// m, m·cx, Izz (the three of docs/paper.md §9).
    Three,
    /// m, m·cx, m·cy, Izz.
    Four,
}

/// Margin of the physical projection (kg, kg·m²): masses ≥ it, λ_min(D̂) ≥ it.
const MARGIN: f64 = 0.05;

/// The sampled runs: 1 ms with the implicit update.
const SAMPLED: Mode = Mode::Sampled(1e-3);

fn mode_name(mode: Mode) -> String {
    match mode {
        Mode::Continuous => "cont.".into(),
        Mode::Sampled(h) => format!("{} ms", h * 1e3),
    }
}

fn first_fallback<const P: usize>(run: &Run<2, P>) -> Option<f64> {
    run.records
        .iter()
        .find(|r| r.status.mass_matrix_fallback)
        .map(|r| r.t)
}

fn all_finite<const P: usize>(run: &Run<2, P>) -> bool {
    run.records.iter().all(|r| {
        r.torque.iter().all(|x| x.is_finite()) && r.lambda_hat.iter().all(|x| x.is_finite())
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = scenario::paper_sim_config();
    let truth = scenario::standard_with_tip_mass(scenario::TIP_MASS);
    let planar = scenario::planar_standard_indices();
    println!("Point-mass payload: planar2, 2 kg at the tip of link 2, the paper's K, v and q(0).");
    println!(
        "Truth of link 2 in standard parameters (m, m cx, m cy, Izz) = ({}, {}, {}, {})",
        truth[planar[0]], truth[planar[1]], truth[planar[2]], truth[planar[3]]
    );
    println!("The paper's two-parameter law, 20 s:");
    println!("{}", metrics_header());

    for (kappa, projected, mode) in [
        (1000.0, false, Mode::Continuous),
        (1000.0, false, SAMPLED),
        (1000.0, true, Mode::Continuous),
        (1000.0, true, SAMPLED),
        (10.0, false, SAMPLED),
        (1.0, false, SAMPLED),
    ] {
        let mods = if projected {
            Modifications::physical_for::<Planar2>(MARGIN, MARGIN)
        } else {
            Modifications::none()
        };
        let label = format!(
            "[I2, m2], k {kappa}, {}{}",
            mode_name(mode),
            if projected { ", proj." } else { "" }
        );
        let run = match payload_two_parameter(kappa, mods, mode, &config) {
            Ok(run) => run,
            Err(e) => {
                println!("{label:<36} stopped: {e}");
                continue;
            }
        };
        println!("{}", metrics_row(&label, &run, None));
        let min_i2 = run
            .records
            .iter()
            .map(|r| r.lambda_hat[0])
            .fold(f64::INFINITY, f64::min);
        println!(
            "    final [I2, m2] = [{:.4}, {:.4}], min I2 = {min_i2:.4}, first singular D-hat at t = {}, all finite: {}",
            run.records.last().map_or(f64::NAN, |r| r.lambda_hat[0]),
            run.records.last().map_or(f64::NAN, |r| r.lambda_hat[1]),
            first_fallback(&run).map_or_else(|| "never".into(), |t| format!("{t:.2} s")),
            all_finite(&run)
        );
    }

    let planar_error = |run: &Run<2, 10>| {
        run.records.last().map(|r| {
            planar
                .iter()
                .map(|&i| (r.lambda_hat[i] - truth[i]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
    };
    let long =
        dynreg::sim::SimConfig::new(STANDARD_DURATION, scenario::DT_OUT, scenario::planar_task());
    println!(
        "Law on link 2's standard parameters, {STANDARD_DURATION} s (|dlam| over m, m cx, m cy, Izz):"
    );
    println!("{}", metrics_header());
    for (kappa, adapted, projected, mode) in [
        (1.0, Adapted::Three, false, Mode::Continuous),
        (10.0, Adapted::Three, false, Mode::Continuous),
        (10.0, Adapted::Three, false, SAMPLED),
        (10.0, Adapted::Four, false, Mode::Continuous),
        (100.0, Adapted::Three, false, Mode::Continuous),
        (1000.0, Adapted::Three, false, Mode::Continuous),
        (1000.0, Adapted::Three, true, Mode::Continuous),
    ] {
        let mut mods = if projected {
            Modifications::physical_for::<Planar2Standard>(MARGIN, MARGIN)
        } else {
            Modifications::none()
        };
        if adapted == Adapted::Three {
            mods.bounds = Some(scenario::payload_known_box());
        }
        let label = format!(
            "std {}, k {kappa}, {}{}",
            if adapted == Adapted::Three { "3" } else { "4" },
            mode_name(mode),
            if projected { ", proj." } else { "" }
        );
        let run = match payload_standard(kappa, mods, mode, &long) {
            Ok(run) => run,
            Err(e) => {
                println!("{label:<36} stopped: {e}");
                continue;
            }
        };
        println!("{}", metrics_row(&label, &run, planar_error(&run)));
        let at = |t: f64| {
            run.records
                .iter()
                .find(|r| r.t >= t - 1e-9)
                .map(|r| {
                    planar
                        .iter()
                        .map(|&i| (r.lambda_hat[i] - truth[i]).powi(2))
                        .sum::<f64>()
                        .sqrt()
                })
                .unwrap_or(f64::NAN)
        };
        if let Some(last) = run.records.last() {
            println!(
                "    final (m, m cx, m cy, Izz) = ({:.4}, {:.4}, {:.4}, {:.4}); |dlam| at 10/20/40 s = {:.2e}/{:.2e}/{:.2e}",
                last.lambda_hat[planar[0]],
                last.lambda_hat[planar[1]],
                last.lambda_hat[planar[2]],
                last.lambda_hat[planar[3]],
                at(10.0),
                at(20.0),
                at(40.0),
            );
        }
    }
    println!(
        "(cont. = controller integrated with the plant; 1 ms = sampled, implicit update; proj. = \
         projection onto the physical set with lambda_min(D-hat) >= {MARGIN})"
    );
    println!(
        "(std 3: m, m cx, Izz adapted, the other seven held at their known nominal values by a box; \
         std 4: m cy adapted too; |dlam| = error of (m, m cx, m cy, Izz) at the end)"
    );
    Ok(())
}
