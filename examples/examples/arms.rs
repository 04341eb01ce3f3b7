//! The model-tuned Slotine–Li law (`dynreg::control::tuning`, the normalized sampled update) on
//! the 6- and 7-joint arms: a Monte-Carlo sweep per arm (±30 % on every parameter, a 2 kg
//! payload unknown to the estimate, ±0.2 rad initial offsets, 20 s at 1 kHz) and the
//! user's check on the UR5 (one run from the nominal λ against computed torque at the same
//! bandwidth).
//!
//! `cargo run --release --example arms [-- --runs N] [--only ROBOT] [--out DIR] [--omega W]
//! [--gamma G]` (default: 100 runs on each 6-joint arm, 50 on each 7-joint arm, the
//! `TuningSettings::at_bandwidth(40)` defaults; writes DIR/arms.md, default out/compare).

use dynreg::Manipulator;
use dynreg::control::tuning::TuningSettings;
use dynreg::sim::Plant;
use dynreg_examples::compare::profile;
use dynreg_examples::compare::run::{Case, Measurement, Motion, Sampling};
use dynreg_examples::tuned::{self, SweepSettings};
use dynreg_robots::kinova::Kinova;
use dynreg_robots::panda::Panda;
use dynreg_robots::ur5::Ur5;
use dynreg_robots::ur5_standard::Ur5Standard;
use dynreg_robots::xarm7::Xarm7;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;

fn sweep_row<M, const N: usize, const P: usize>(
    model: &M,
    runs: usize,
    tuning: TuningSettings,
) -> String
where
    M: Manipulator<N, P> + Clone + Send + Sync,
{
    let settings = SweepSettings {
        runs,
        tuning,
        ..SweepSettings::default()
    };
    let progress = |done: usize| {
        let width = 40;
        let filled = done * width / runs.max(1);
        eprint!(
            "\r{:<14} [{}{}] {done}/{runs}",
            M::NAME,
            "#".repeat(filled),
            " ".repeat(width - filled)
        );
        let _ = std::io::stderr().flush();
    };
    let o = tuned::sweep(model, &settings, progress);
    eprintln!();
    format!(
        "| {} | {N} | {P} | {} | {}/{} | {}/{} | {:.2e} | {:.2e} | {} |\n",
        M::NAME,
        o.runs,
        o.bounded,
        o.runs,
        o.converged,
        o.runs,
        o.median_final,
        o.worst_final,
        o.flagged
    )
}

/// One run from the nominal λ with the payload unknown: tuned law vs computed torque, RMS over
/// the last 5 s.
fn user_check<M, const N: usize, const P: usize>(model: &M) -> String
where
    M: Manipulator<N, P> + Clone,
{
    let settings = TuningSettings::at_bandwidth(40.0);
    let trajectory = tuned::reference::<M, N, P>();
    let offset = dynreg::Vector::<N>::from_fn(|j, _| if j % 2 == 0 { 0.05 } else { -0.05 });
    let case: Case<N, P> = Case {
        name: "user".into(),
        duration: 20.0,
        motion: Motion::Joint(trajectory),
        q0: trajectory.sample(0.0).q + offset,
        lambda_hat0: model.nominal(),
        lambda_final: Some(profile::payload_truth(model)),
        sampling: Sampling::Period(1e-3),
        measurement: Measurement::EXACT,
        torque_limit: None,
    };
    let plant = Plant::new(model.clone(), profile::payload_truth(model));
    let adaptive = tuned::run(model, &plant, &case, settings).map(|t| tuned::final_rms(&t, 5.0));
    let ct = tuned::run_computed_torque(model, &plant, &case, settings.bandwidth)
        .map(|t| tuned::final_rms(&t, 5.0));
    match (adaptive, ct) {
        (Ok(a), Ok(c)) => format!("| {} | {:.2e} | {:.2e} | {:.0}× |\n", M::NAME, c, a, c / a),
        (a, c) => format!("| {} | {c:?} | {a:?} | |\n", M::NAME),
    }
}

fn main() -> std::io::Result<()> {
    let a: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        a.iter()
            .position(|x| x == flag)
            .and_then(|i| a.get(i + 1))
            .cloned()
    };
    let runs: Option<usize> = value("--runs").and_then(|r| r.parse().ok());
    let only = value("--only");
    let out = value("--out").map_or_else(|| PathBuf::from("out/compare"), PathBuf::from);
    let wanted = |name: &str| only.as_deref().is_none_or(|o| o == name);
    let six = runs.unwrap_or(100);
    let seven = runs.unwrap_or(50);
    let mut d = SweepSettings::default();
    if let Some(w) = value("--omega").and_then(|x| x.parse().ok()) {
        d.tuning = TuningSettings::at_bandwidth(w);
    }
    if let Some(g) = value("--gamma").and_then(|x| x.parse().ok()) {
        d.tuning.adaptation = g;
    }
    let t = d.tuning;
    let mut md = String::from("## Tuned Slotine–Li on 6- and 7-joint arms\n\n");
    let _ = writeln!(
        md,
        "ω = {} rad/s, γ = {}, cap = {}·ω; λ̂(0) = λ_nominal(1 + u), u uniform in ±{:.0} %; a \
         {} kg payload in the plant only; q(0) = q_d(0) + uniform ±{} rad; {} s at 1 kHz; \
         converged: RMS ‖q − q_d‖ over the last {} s < {:.0e} rad.\n",
        d.tuning.bandwidth,
        d.tuning.adaptation,
        d.tuning.cap,
        100.0 * d.parameter_error,
        profile::PAYLOAD_MASS,
        d.initial_error,
        d.duration,
        d.window,
        d.tolerance
    );
    md.push_str(
        "| robot | joints | λ | runs | bounded | converged | median final RMS (rad) | worst | \
         flagged out of bounds |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    if wanted("ur5_standard") {
        md.push_str(&sweep_row(&Ur5Standard, six, t));
    }
    if wanted("ur5") {
        md.push_str(&sweep_row(&Ur5, six, t));
    }
    if wanted("kinova") {
        md.push_str(&sweep_row(&Kinova, six, t));
    }
    if wanted("panda") {
        md.push_str(&sweep_row(&Panda, seven, t));
    }
    if wanted("xarm7") {
        md.push_str(&sweep_row(&Xarm7, seven, t));
    }
    md.push_str(
        "\nThe user's check: one 20 s run from the nominal λ, payload unknown, 0.05 rad offsets; \
         RMS ‖q − q_d‖ over the last 5 s.\n\n| robot | computed torque (ω = 40) | tuned \
         Slotine–Li | ratio |\n|---|---|---|---|\n",
    );
    if wanted("ur5_standard") {
        md.push_str(&user_check(&Ur5Standard));
    }
    if wanted("ur5") {
        md.push_str(&user_check(&Ur5));
    }
    print!("{md}");
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("arms.md"), &md)
}
