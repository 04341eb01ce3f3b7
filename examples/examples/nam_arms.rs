//! Nam's law with the robust modifications (projection onto the physical set and D̂ ≻ 0, the
//! comparison's `Law::NamRobust` at `Tuning::for_model`) on the 6- and 7-joint arms: each run
//! from the tuned sweep's cases (λ̂(0) = λ_nominal(1 ± 30 %), a 2 kg payload in the plant only,
//! ±0.2 rad initial offsets, 20 s at 1 kHz), bounded = finite, no runaway, ‖q − q_d‖ < 1 rad.
//!
//! `cargo run --release --example nam_arms [-- RUNS [ROBOT [KAPPA]]]` (default 8 runs on ur5,
//! kinova and panda; KAPPA overrides the scaled κ). The xArm7 is listed but not run by default:
//! its plant's Coulomb friction makes the plant integration crawl (see docs/paper.md §10.5).

use dynreg::Manipulator;
use dynreg::sim::Plant;
use dynreg_examples::compare::{Law, Tuning, profile, run_law};
use dynreg_examples::tuned::{self, SweepSettings};
use dynreg_robots::kinova::Kinova;
use dynreg_robots::panda::Panda;
use dynreg_robots::ur5::Ur5;
use dynreg_robots::xarm7::Xarm7;
use rayon::prelude::*;

/// (bounded, first runaway time, max ‖q − q_d‖, final RMS over the last 2 s) of run `index`.
pub fn run_one<M, const N: usize, const P: usize>(
    model: &M,
    tuning: &Tuning,
    index: usize,
) -> Result<(bool, Option<f64>, f64, f64), String>
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let settings = SweepSettings::default();
    let case = tuned::sweep_case(model, &settings, index);
    let plant = Plant::new(model.clone(), profile::payload_truth(model));
    let trace = run_law(Law::NamRobust, model, &plant, &case, tuning, false)?;
    let finite = trace
        .samples
        .iter()
        .all(|s| s.q.iter().chain(s.torque.iter()).all(|x| x.is_finite()));
    let worst = trace
        .samples
        .iter()
        .map(|s| (s.q - s.q_desired).norm())
        .fold(0.0, f64::max);
    let bounded = finite && trace.diverged_at.is_none() && worst < settings.bound;
    Ok((
        bounded,
        trace.diverged_at,
        worst,
        tuned::final_rms(&trace, settings.window),
    ))
}

fn arm<M, const N: usize, const P: usize>(model: &M, runs: usize, kappa: Option<f64>)
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let mut tuning = Tuning::for_model::<M, N, P>();
    if let Some(k) = kappa {
        tuning.kappa = k;
    }
    let results: Vec<_> = (0..runs)
        .into_par_iter()
        .map(|i| run_one(model, &tuning, i))
        .collect();
    let ok: Vec<_> = results.iter().filter_map(|r| r.as_ref().ok()).collect();
    let bounded = ok.iter().filter(|r| r.0).count();
    let mut finals: Vec<f64> = ok.iter().filter(|r| r.0).map(|r| r.3).collect();
    finals.sort_by(f64::total_cmp);
    let runaway: Vec<String> = ok
        .iter()
        .filter_map(|r| r.1.map(|t| format!("{t:.2}")))
        .collect();
    println!(
        "| {} | {P} | {} | {bounded}/{runs} | {} | {:.2e} | {} |",
        M::NAME,
        tuning.kappa,
        finals.iter().filter(|&&e| e < 1e-3).count(),
        finals.get(finals.len() / 2).copied().unwrap_or(f64::NAN),
        if runaway.is_empty() {
            "-".to_string()
        } else {
            runaway.join(", ")
        }
    );
    for e in results.iter().filter_map(|r| r.as_ref().err()) {
        println!("  failed: {e}");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let runs = args.first().and_then(|x| x.parse().ok()).unwrap_or(8);
    let only = args.get(1).map(String::as_str);
    let kappa = args.get(2).and_then(|x| x.parse().ok());
    println!(
        "| robot | λ | κ | bounded | converged (< 1e-3 rad) | median final (rad) | runaway at (s) |"
    );
    println!("|---|---|---|---|---|---|---|");
    let wanted = |name: &str| only.map_or(name != "xarm7", |o| o == name);
    if wanted("ur5") {
        arm(&Ur5, runs, kappa);
    }
    if wanted("kinova") {
        arm(&Kinova, runs, kappa);
    }
    if wanted("panda") {
        arm(&Panda, runs, kappa);
    }
    if wanted("xarm7") {
        arm(&Xarm7, runs, kappa);
    }
}
