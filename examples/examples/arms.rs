//! The model-tuned gradient laws (`dynreg::control::tuning`, the normalized update) on the 6- and
//! 7-joint arms: a Monte-Carlo sweep per arm (±30 % on every parameter, a 2 kg payload unknown
//! to the estimate, ±0.2 rad initial offsets, 20 s at 1 kHz) and the user's check on the UR5
//! (one run from the nominal λ against computed torque at the same bandwidth).
//!
//! `cargo run --release --example arms [-- --runs N] [--only ROBOT] [--out DIR] [--omega W]
//! [--gamma G] [--floor E] [--cap C] [--g0 G0] [--offsets RAD] [--law slotine_li|composite]
//! [--trace RUN]` (default: 100 runs on each 6-joint arm, 50 on each 7-joint arm, the composite
//! law with g0 = 10 at `TuningSettings::at_bandwidth(60)`, ±0.2 rad offsets; writes
//! DIR/arms.md, default out/compare). `--trace RUN` prints run RUN of the `--only` robot
//! instead: every 0.2 s the tracking error, the range of the eigenvalues of D(q;λ)⁻¹D(q;λ̂) and
//! the parameter furthest from the truth (in units of `profile::parameter_scale`). ROBOT: ur5, ur5_standard, ur5_base, kinova, panda, panda_base, xarm7.
//! A base-parameter model (`*_base`) runs against a plant of its standard model with the
//! payload; its λ̂(0) is the base part of the perturbed standard λ. The xArm7 runs only when
//! asked for by `--only xarm7`: its Coulomb friction stalls the plant's adaptive integrator
//! (docs/adaptive-control.md).

use dynreg::Manipulator;
use dynreg::control::tuning::TuningSettings;
use dynreg::sim::Plant;
use dynreg_examples::compare::profile;
use dynreg_examples::compare::run::{Case, Measurement, Motion, Sampling};
use dynreg_examples::tuned::{self, SweepOutcome, SweepSettings, TunedLaw};
use dynreg_robots::kinova::Kinova;
use dynreg_robots::panda::Panda;
use dynreg_robots::panda_base::PandaBase;
use dynreg_robots::ur5::Ur5;
use dynreg_robots::ur5_base::Ur5Base;
use dynreg_robots::ur5_standard::Ur5Standard;
use dynreg_robots::xarm7::Xarm7;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// A progress bar on stderr for `runs` runs of `name`.
fn progress(name: &'static str, runs: usize) -> impl Fn(usize) + Sync {
    move |done: usize| {
        let width = 40;
        let filled = done * width / runs.max(1);
        eprint!(
            "\r{name:<14} [{}{}] {done}/{runs}",
            "#".repeat(filled),
            " ".repeat(width - filled)
        );
        let _ = std::io::stderr().flush();
    }
}

fn row(name: &str, n: usize, p: usize, o: &SweepOutcome, seconds: f64) -> String {
    eprintln!();
    format!(
        "| {name} | {n} | {p} | {} | {}/{} | {}/{} | {:.2e} | {:.2e} | {:.1e} | {} | {seconds:.0} |\n",
        o.runs,
        o.bounded,
        o.runs,
        o.converged,
        o.runs,
        o.median_final,
        o.worst_final,
        o.median_estimate_error,
        o.flagged
    )
}

fn sweep_row<M, const N: usize, const P: usize>(model: &M, settings: &SweepSettings) -> String
where
    M: Manipulator<N, P> + Clone + Send + Sync,
{
    let start = Instant::now();
    let o = tuned::sweep(model, settings, progress(M::NAME, settings.runs));
    row(M::NAME, N, P, &o, start.elapsed().as_secs_f64())
}

/// A base-parameter model against a plant of its standard model.
fn base_row<M, MP, const N: usize, const PP: usize, const P: usize>(
    model: &M,
    plant_model: &MP,
    to_model: impl Fn(&dynreg::Vector<PP>) -> dynreg::Vector<P> + Sync,
    settings: &SweepSettings,
) -> String
where
    M: Manipulator<N, P> + Clone + Send + Sync,
    MP: Manipulator<N, PP> + Clone + Send + Sync,
{
    let start = Instant::now();
    let o = tuned::sweep_on(
        model,
        plant_model,
        to_model,
        settings,
        progress(M::NAME, settings.runs),
    );
    let name = format!("{} (plant {})", M::NAME, MP::NAME);
    row(&name, N, P, &o, start.elapsed().as_secs_f64())
}

/// One run from the nominal λ with the payload unknown: each tuned law at its defaults vs
/// computed torque, RMS over the last 5 s.
fn user_check<M, const N: usize, const P: usize>(model: &M, settings: TuningSettings) -> String
where
    M: Manipulator<N, P> + Clone,
{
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
    let ct = tuned::run_computed_torque(model, &plant, &case, settings.bandwidth)
        .map(|t| tuned::final_rms(&t, 5.0));
    let mut out = String::new();
    for law in [TunedLaw::SlotineLi, TunedLaw::COMPOSITE] {
        let adaptive =
            tuned::run_law(law, model, &plant, &case, settings).map(|t| tuned::final_rms(&t, 5.0));
        let _ = match (&adaptive, &ct) {
            (Ok(a), Ok(c)) => writeln!(
                out,
                "| {} | {law:?} | {:.2e} | {:.2e} | {:.0}× |",
                M::NAME,
                c,
                a,
                c / a
            ),
            (a, c) => writeln!(out, "| {} | {law:?} | {c:?} | {a:?} | |", M::NAME),
        };
    }
    out
}

/// Run `index` of the sweep, printed every 0.2 s (see the module docs).
fn trace<M, const N: usize, const P: usize>(model: &M, settings: &SweepSettings, index: usize)
where
    M: Manipulator<N, P> + Clone,
{
    let case = tuned::sweep_case(model, settings, index);
    let truth = profile::payload_truth(model);
    let plant = Plant::new(model.clone(), truth);
    let t = match tuned::run_law(settings.law, model, &plant, &case, settings.tuning) {
        Ok(t) => t,
        Err(e) => return eprintln!("{e}"),
    };
    println!("{} run {index}: stopped at {:?}", M::NAME, t.diverged_at);
    let scale = profile::parameter_scale(model);
    for s in t.samples.iter().step_by(20).chain(t.samples.last()) {
        let d = model.mass_matrix(&s.q, &truth);
        let Some(l_inv) = d.cholesky().and_then(|c| c.l().try_inverse()) else {
            continue;
        };
        let relative = l_inv * model.mass_matrix(&s.q, &s.lambda_hat) * l_inv.transpose();
        let (values, _) = dynreg::linalg::jacobi_eigen(&relative);
        let off = (s.lambda_hat - truth).component_div(&scale);
        let worst = off.iamax();
        println!(
            "t {:6.2}  ‖q − q_d‖ {:.2e}  eig(D⁻¹D̂) [{:+.2}, {:+.2}]  worst {} {:+.1}",
            s.t,
            (s.q - s.q_desired).norm(),
            values.min(),
            values.max(),
            M::PARAM_NAMES[worst],
            off[worst]
        );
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
    let mut d = SweepSettings {
        law: TunedLaw::COMPOSITE,
        tuning: TuningSettings::at_bandwidth(60.0),
        ..SweepSettings::default()
    };
    if let Some(w) = value("--omega").and_then(|x| x.parse().ok()) {
        d.tuning = TuningSettings::at_bandwidth(w);
    }
    if let Some(g) = value("--gamma").and_then(|x| x.parse().ok()) {
        d.tuning.adaptation = g;
    }
    if let Some(e) = value("--floor").and_then(|x| x.parse().ok()) {
        d.tuning.floor = e;
    }
    if let Some(c) = value("--cap").and_then(|x| x.parse().ok()) {
        d.tuning.cap = c;
    }
    if let Some(r) = value("--offsets").and_then(|x| x.parse().ok()) {
        d.initial_error = r;
    }
    let g0 = value("--g0").and_then(|x| x.parse().ok());
    match value("--law").as_deref() {
        Some("slotine_li") => d.law = TunedLaw::SlotineLi,
        Some("composite") | None => d.law = TunedLaw::COMPOSITE,
        Some(other) => {
            eprintln!("unknown law {other}: slotine_li or composite");
            std::process::exit(2);
        }
    }
    if let (Some(initial_gain), TunedLaw::CompositeLeastSquares { .. }) = (g0, d.law) {
        d.law = TunedLaw::CompositeLeastSquares { initial_gain };
    }
    if let Some(run) = value("--trace").and_then(|x| x.parse().ok()) {
        match only.as_deref() {
            Some("ur5_standard") => trace(&Ur5Standard, &d, run),
            Some("kinova") => trace(&Kinova, &d, run),
            Some("panda") => trace(&Panda, &d, run),
            _ => eprintln!("--trace needs --only ur5_standard, kinova or panda"),
        }
        return Ok(());
    }
    let six = SweepSettings {
        runs: runs.unwrap_or(100),
        ..d
    };
    let seven = SweepSettings {
        runs: runs.unwrap_or(50),
        ..d
    };
    let mut md = format!("## Tuned {:?} on 6- and 7-joint arms\n\n", d.law);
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
         median ‖λ̂ − λ‖/‖λ‖ | flagged out of bounds | wall (s) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    if wanted("ur5") {
        md.push_str(&sweep_row(&Ur5, &six));
    }
    if wanted("ur5_standard") {
        md.push_str(&sweep_row(&Ur5Standard, &six));
    }
    if wanted("ur5_base") {
        md.push_str(&base_row(
            &Ur5Base,
            &Ur5Standard,
            |x| Ur5Base.base_from_full(x),
            &six,
        ));
    }
    if wanted("kinova") {
        md.push_str(&sweep_row(&Kinova, &six));
    }
    if wanted("panda") {
        md.push_str(&sweep_row(&Panda, &seven));
    }
    if wanted("panda_base") {
        md.push_str(&base_row(
            &PandaBase,
            &Panda,
            |x| PandaBase.base_from_full(x),
            &seven,
        ));
    }
    if only.as_deref() == Some("xarm7") {
        md.push_str(&sweep_row(&Xarm7, &seven));
    }
    md.push_str(
        "\nThe user's check: one 20 s run from the nominal λ, payload unknown, 0.05 rad offsets; \
         RMS ‖q − q_d‖ over the last 5 s, each law at `TuningSettings::at_bandwidth(ω)`.\n\n\
         | robot | law | computed torque | tuned law | ratio |\n|---|---|---|---|---|\n",
    );
    if wanted("ur5") {
        md.push_str(&user_check(&Ur5, d.tuning));
    }
    if wanted("ur5_standard") {
        md.push_str(&user_check(&Ur5Standard, d.tuning));
    }
    print!("{md}");
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("arms.md"), &md)
}
