//! Nam's law with the robust modifications (projection onto the physical set and D̂ ≻ 0) at
//! `tuned::NamSettings::defaults` — the comparison's `Law::NamRobust` settings (κ = 1000·N/P)
//! with the relative metric Γ = `tuning::nam_metric`, at the sweep's bandwidth
//! ω = `tuned::ARMS_BANDWIDTH` (60 rad/s; `OMEGA=5` for the comparison's) — on the 6- and
//! 7-joint arms: each run from the tuned sweep's cases (λ̂(0) = λ_nominal(1 ± 30 %), a 2 kg
//! payload in the plant only, ±0.2 rad initial offsets, 20 s at 1 kHz), bounded = finite, no
//! runaway, ‖q − q_d‖ < 1 rad.
//!
//! `cargo run --release --example nam_arms [-- RUNS [ROBOT [KAPPA]]]` (default 100 runs on ur5
//! and kinova, 50 on panda and xarm7; KAPPA overrides κ). `-- --trace ROBOT RUN [KAPPA]` prints one run every
//! second: ‖q − q_d‖ and its largest joint, ‖λ̂ − λ‖/‖λ‖, the eigenvalue range of
//! D(q; λ)⁻¹D(q; λ̂), λ_min of both, projected and fallback samples, and the parameters furthest
//! from the truth.
//!
//! Settings by environment (one factor at a time): `REL=0` (Γ = I, the paper's metric), `SIGMA`
//! and `M0` (σ-modification toward the nominal λ, switching threshold as a fraction of
//! ‖λ_nominal‖), `BOX` (λ_nominal ± BOX × parameter scale), `OMEGA`, `MMM` and `PHYS` (the
//! margins; negative: off).

use dynreg::Manipulator;
use dynreg::sim::Plant;
use dynreg_examples::compare::profile;
use dynreg_examples::tuned::{self, SweepSettings};
use dynreg_robots::kinova::Kinova;
use dynreg_robots::panda::Panda;
use dynreg_robots::ur5::Ur5;
use dynreg_robots::xarm7::Xarm7;
use rayon::prelude::*;

/// (bounded, first runaway time, max ‖q − q_d‖, final RMS over the last 2 s) of run `index`.
pub fn run_one<M, const N: usize, const P: usize>(
    model: &M,
    nam: &tuned::NamSettings,
    index: usize,
) -> Result<(bool, Option<f64>, f64, f64), String>
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let settings = SweepSettings::default();
    let case = tuned::sweep_case(model, &settings, index);
    let plant = Plant::new(model.clone(), profile::payload_truth(model));
    let trace = tuned::run_nam(model, &plant, &case, nam)?;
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
    let tuning = settings_from_env::<N, P>(kappa);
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

fn settings_from_env<const N: usize, const P: usize>(kappa: Option<f64>) -> tuned::NamSettings {
    let mut nam = tuned::NamSettings::defaults::<N, P>();
    if let Some(k) = kappa {
        nam.kappa = k;
    }
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    nam.sigma = env("SIGMA").unwrap_or(nam.sigma);
    nam.sigma_threshold = env("M0").unwrap_or(nam.sigma_threshold);
    nam.bandwidth = env("OMEGA").unwrap_or(nam.bandwidth);
    nam.bounds = env("BOX");
    nam.relative_metric = env("REL").is_none_or(|x| x > 0.0);
    if let Some(m) = env("MMM") {
        nam.mass_matrix_margin = (m >= 0.0).then_some(m);
    }
    if let Some(m) = env("PHYS") {
        nam.physical_margin = (m >= 0.0).then_some(m);
    }
    nam
}

/// Prints run `index` every 0.5 s: ‖q − q_d‖, ‖λ̂ − λ‖/‖λ‖, λ_min of D(q; λ̂) and D(q; λ),
/// how many samples were projected or fell back, and the parameters furthest from the truth in
/// units of their nominal magnitude.
fn trace<M, const N: usize, const P: usize>(model: &M, index: usize, kappa: Option<f64>)
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let nam = settings_from_env::<N, P>(kappa);
    let settings = SweepSettings::default();
    let case = tuned::sweep_case(model, &settings, index);
    let truth = profile::payload_truth(model);
    let plant = Plant::new(model.clone(), truth);
    let trace = tuned::run_nam(model, &plant, &case, &nam).unwrap();
    let scale = profile::parameter_scale(model);
    println!("diverged at {:?}", trace.diverged_at);
    let (mut projected, mut fallback) = (0, 0);
    for (k, s) in trace.samples.iter().enumerate() {
        projected += s.status.adaptation_projected as usize;
        fallback += s.status.mass_matrix_fallback as usize;
        if k % 100 != 0 && k + 1 != trace.samples.len() {
            continue;
        }
        let (dmin, _) = dynreg::linalg::min_eigen(&model.mass_matrix(&s.q, &s.lambda_hat));
        let (tmin, _) = dynreg::linalg::min_eigen(&model.mass_matrix(&s.q, &truth));
        // The spread of D(q; λ)⁻¹D(q; λ̂): the factor by which the law's Ψ̄ misjudges q̈.
        let l = model.mass_matrix(&s.q, &truth).cholesky().unwrap().l();
        let li = l.try_inverse().unwrap();
        let g = li * model.mass_matrix(&s.q, &s.lambda_hat) * li.transpose();
        let (gmin, _) = dynreg::linalg::min_eigen(&g);
        let (gmax, _) = dynreg::linalg::min_eigen(&(-g));
        let ratio = format!("[{gmin:.2}, {:.2}]", -gmax);
        let off = (s.lambda_hat - truth).component_div(&scale);
        let mut idx: Vec<usize> = (0..P).collect();
        idx.sort_by(|&a, &b| off[b].abs().total_cmp(&off[a].abs()));
        let worst: Vec<String> = idx[..4]
            .iter()
            .map(|&i| format!("{} {:+.1}", M::PARAM_NAMES[i], off[i]))
            .collect();
        let e = s.q - s.q_desired;
        let joint = e.iamax();
        println!(
            "t {:6.2} e {:.2e} (joint {}: {:+.2e}) dl {:.2e} D⁻¹D̂ {ratio} dmin {:+.2e}/{:.2e} proj {projected} fb {fallback} |tau| {:.1e} {}",
            s.t,
            e.norm(),
            joint + 1,
            e[joint],
            (s.lambda_hat - truth).norm() / truth.norm(),
            dmin,
            tmin,
            s.torque.norm(),
            worst.join(", ")
        );
        projected = 0;
        fallback = 0;
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--trace") {
        let index = args.get(2).and_then(|x| x.parse().ok()).unwrap_or(0);
        let kappa = args.get(3).and_then(|x| x.parse().ok());
        match args.get(1).map(String::as_str) {
            Some("ur5") => trace(&Ur5, index, kappa),
            Some("kinova") => trace(&Kinova, index, kappa),
            Some("panda") => trace(&Panda, index, kappa),
            Some("xarm7") => trace(&Xarm7, index, kappa),
            other => eprintln!("--trace ROBOT: ur5, kinova, panda or xarm7, not {other:?}"),
        }
        return;
    }
    let runs: Option<usize> = args.first().and_then(|x| x.parse().ok());
    let (six, seven) = (runs.unwrap_or(100), runs.unwrap_or(50));
    let only = args.get(1).map(String::as_str);
    let kappa = args.get(2).and_then(|x| x.parse().ok());
    println!(
        "| robot | λ | κ | bounded | converged (< 1e-3 rad) | median final (rad) | runaway at (s) |"
    );
    println!("|---|---|---|---|---|---|---|");
    let wanted = |name: &str| only.is_none_or(|o| o == name);
    if wanted("ur5") {
        arm(&Ur5, six, kappa);
    }
    if wanted("kinova") {
        arm(&Kinova, six, kappa);
    }
    if wanted("panda") {
        arm(&Panda, seven, kappa);
    }
    if wanted("xarm7") {
        arm(&Xarm7, seven, kappa);
    }
}
