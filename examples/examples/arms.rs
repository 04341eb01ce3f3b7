//! The model-tuned gradient laws (`dynreg::control::tuning`, the normalized update) on the 6- and
//! 7-joint arms: a Monte-Carlo sweep per arm (±30 % on every parameter, a 2 kg payload unknown
//! to the estimate, ±0.2 rad initial offsets, 20 s at 1 kHz) and the user's check on the UR5
//! (one run from the nominal λ against computed torque at the same bandwidth).
//!
//! `cargo run --release --example arms [-- --runs N] [--only ROBOT] [--out DIR] [--omega W]
//! [--gamma G] [--floor E] [--cap C] [--g0 G0] [--offsets RAD] [--law slotine_li|composite]
//! [--trace RUN] [--integration SECONDS [--vs V] [--link7 S] [--coulomb S] [--period H]
//! [--joint7]]` (default: 100 runs on each 6-joint arm, 50 on each 7-joint arm, the composite
//! law with g0 = 100 at `TuningSettings::at_bandwidth(60)`, ±0.2 rad offsets, the reference
//! blended from the measured state over 0.5 s; writes DIR/arms.md, default out/compare).
//! ROBOT: ur5, ur5_standard, ur5_base, kinova, panda, panda_base, xarm7.
//!
//! `--trace RUN` prints run RUN of the `--only` robot instead: every 0.2 s the tracking error,
//! ‖τ‖, the range of the eigenvalues of D(q;λ)⁻¹D(q;λ̂) and the parameter furthest from the truth
//! (in units of `profile::parameter_scale`). A base-parameter model (`*_base`) runs against a
//! plant of its standard model with the payload; its λ̂(0) is the base part of the perturbed
//! standard λ. The xArm7's plant integrates its Coulomb friction regularized
//! (`dynreg::sim::Friction`).
//!
//! `--integration SECONDS` measures instead where the plant's integrator spends its steps on
//! run 0 of the xArm7: `--vs V` regularized at v_s = V, else the sign as generated; `--link7 S`
//! the last link S times heavier; `--coulomb S` the uncertain Coulomb friction times S;
//! `--period H` sampled at H s instead of 1 ms; `--joint7` joint 7's q, q_d, q̇, q̇_d and τ
//! every 50 samples.

use dynreg::Manipulator;
use dynreg::control::tuning::TuningSettings;
use dynreg::sim::{Friction, Plant};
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
    if !o.unbounded_runs.is_empty() {
        eprintln!("{name}: runs not bounded {:?}", o.unbounded_runs);
    }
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

/// Run `index` of the sweep, printed every 0.2 s (see the module docs): `model` against a plant
/// of `plant_model` with the payload, as [`tuned::sweep_on`] runs it (the start blend included).
fn trace<M, MP, const N: usize, const PP: usize, const P: usize>(
    model: &M,
    plant_model: &MP,
    to_model: impl Fn(&dynreg::Vector<PP>) -> dynreg::Vector<P>,
    settings: &SweepSettings,
    index: usize,
) where
    M: Manipulator<N, P> + Clone,
    MP: Manipulator<N, PP> + Clone,
{
    let truth = to_model(&profile::payload_truth(plant_model));
    let plant = Plant::new(plant_model.clone(), profile::payload_truth(plant_model));
    let t = match tuned::sweep_run(model, plant_model, &plant, &to_model, settings, index).1 {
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
            "t {:6.2}  ‖q − q_d‖ {:.2e}  ‖τ‖ {:.2e}  eig(D⁻¹D̂) [{:+.2}, {:+.2}]  worst {} {:+.1}",
            s.t,
            (s.q - s.q_desired).norm(),
            s.torque.norm(),
            values.min(),
            values.max(),
            M::PARAM_NAMES[worst],
            off[worst]
        );
    }
}

/// Where the plant's integrator spends its steps: run 0 of the xArm7 sweep (the tuned composite
/// law) for `seconds`, integrated sample by sample with the plant's friction `friction` and
/// the xArm7's λ with its last link `link7_scale` times heavier and its Coulomb friction
/// times `coulomb_scale` (the spec's uncertain ones, joints 1–4); stops after 30 s of wall time
/// or when the step falls below 1e-9 s. Prints D⁻¹'s diagonal and the friction stiffnesses at
/// q(0), the steps per sample, the largest |q − q_d| per joint, and the worst five samples with the joints whose q̇ changed
/// sign in them.
fn integration_study(
    settings: &SweepSettings,
    seconds: f64,
    friction: Friction,
    link7_scale: f64,
    coulomb_scale: f64,
    h: f64,
    joint7: bool,
) {
    use dynreg::control::composite::{Composite, CompositeConfig};
    use dynreg::control::law::Controller;
    use dynreg::control::normalized::SaneBounds;
    use dynreg::control::reference::JointTrajectory;
    use dynreg::sim::{DormandPrince, Tolerances};
    use dynreg::{ParamKind, SampledController};
    let model = Xarm7;
    let case = tuned::sweep_case(&model, settings, 0);
    let mut truth = profile::payload_truth(&model);
    for (i, kind) in Xarm7::PARAM_KINDS.iter().enumerate() {
        if Xarm7::PARAM_NAMES[i].starts_with("link7.") {
            truth[i] *= link7_scale;
        }
        if matches!(kind, ParamKind::Coulomb { .. }) {
            truth[i] *= coulomb_scale;
        }
    }
    let plant = Plant::new(model, truth).with_friction(friction);
    let d_inv = model
        .mass_matrix(&case.q0, &truth)
        .try_inverse()
        .expect("D(q0) invertible");
    let fc = dynreg::sim::coulomb_torques(&model, &truth);
    // Viscous b: the part of c(0, s·1) linear in s (see `coulomb_torques`).
    let zero = dynreg::Vector::<7>::zeros();
    let c = |s: f64| model.coriolis_and_friction(&zero, &dynreg::Vector::<7>::repeat(s), &truth);
    let b = (c(2.0) - c(-2.0) - (c(1.0) - c(-1.0))) / 2.0;
    for j in 0..7 {
        println!(
            "joint {}: (D⁻¹)_jj = {:.3e} 1/(kg·m²), viscous {:.2} → b(D⁻¹)_jj = {:.2e} /s, \
             F_c {:.2} N·m → F_c(D⁻¹)_jj/v_s = {:.2e} /s at v_s = 1e-3",
            j + 1,
            d_inv[(j, j)],
            b[j],
            b[j] * d_inv[(j, j)],
            fc[j],
            fc[j] * d_inv[(j, j)] / 1e-3
        );
    }
    let gains = tuned::tuning(&model, settings.tuning).expect("xArm7 tuning");
    let Motion::Joint(trajectory) = case.motion else {
        unreachable!("sweep cases follow joint trajectories")
    };
    let peak = dynreg_examples::compare::run::trajectory_torque_peak(
        &model,
        &trajectory,
        &model.nominal(),
        case.duration,
    );
    let mut config = gains.slotine_li_config(&case.lambda_hat0);
    config.sane_bounds = Some(SaneBounds::around(
        &model.nominal(),
        10.0,
        10.0 * profile::parameter_scale(&model).max(),
        peak.map(|t| 10.0 * t.max(1.0)),
    ));
    let initial_gain = match settings.law {
        TunedLaw::CompositeLeastSquares { initial_gain } => initial_gain,
        TunedLaw::SlotineLi => 10.0,
    };
    let config = CompositeConfig::new(config, tuned::least_squares(&gains.gamma, initial_gain));
    let law = Composite::new(model, config).expect("composite law");
    let reference = JointTrajectory(move |t| trajectory.sample(t));
    let mut controller = Controller::new(law, reference)
        .sampled(h)
        .expect("sampled law");
    let tolerances = Tolerances {
        rtol: 1e-8,
        atol: 1e-10,
        max_step: 0.01,
    };
    let mut dp = DormandPrince::new(tolerances, 14).with_min_step(1e-9);
    let mut y = [0.0; 14];
    y[..7].copy_from_slice(case.q0.as_slice());
    let mut q = case.q0;
    let mut qd = dynreg::Vector::<7>::zeros();
    controller.reset(0.0, &q, &qd);
    let mut per_sample: Vec<(f64, usize, Vec<usize>)> = Vec::new();
    let mut total = 0;
    let start = Instant::now();
    let samples = (seconds / h).round() as usize;
    let mut reached = 0.0;
    let mut worst_joint_error = dynreg::Vector::<7>::zeros();
    for k in 0..samples {
        let t = k as f64 * h;
        let tau = controller.step(t, &q, &qd).torque;
        if joint7 && k % 50 == 0 {
            let d = trajectory.sample(t);
            println!(
                "t {t:.3}: q7 {:+.4} q_d7 {:+.4} q̇7 {:+.4} q̇_d7 {:+.4} τ7 {:+.4}",
                q[6], d.q[6], qd[6], d.qd[6], tau[6]
            );
        }
        let stats = |dp: &DormandPrince| dp.stats().accepted + dp.stats().rejected;
        let before = stats(&dp);
        dp.invalidate();
        let rhs = |_t: f64, yy: &[f64], dy: &mut [f64]| {
            let q = dynreg::Vector::<7>::from_column_slice(&yy[..7]);
            let qd = dynreg::Vector::<7>::from_column_slice(&yy[7..]);
            let qdd = plant.acceleration(&q, &qd, &tau, &plant.lambda);
            dy[..7].copy_from_slice(qd.as_slice());
            dy[7..].copy_from_slice(qdd.as_slice());
        };
        if let Err(e) = dp.integrate(rhs, t, t + h, &mut y) {
            println!("integration failed: {e:?}");
            break;
        }
        let steps = stats(&dp) - before;
        let new_qd = dynreg::Vector::<7>::from_column_slice(&y[7..]);
        let reversed = (0..7).filter(|&j| qd[j] * new_qd[j] <= 0.0).collect();
        per_sample.push((t, steps, reversed));
        q = dynreg::Vector::<7>::from_column_slice(&y[..7]);
        qd = new_qd;
        let e = q - trajectory.sample(t + h).q;
        worst_joint_error = worst_joint_error.zip_map(&e, |w, x| w.max(x.abs()));
        total += steps;
        reached = t + h;
        if start.elapsed().as_secs_f64() > 30.0 {
            println!("stopped after 30 s wall at t = {reached:.4} s");
            break;
        }
    }
    let reversing = per_sample.iter().filter(|s| !s.2.is_empty()).count();
    let steps_reversing: usize = per_sample
        .iter()
        .filter(|s| !s.2.is_empty())
        .map(|s| s.1)
        .sum();
    println!(
        "{friction:?}, link7 ×{link7_scale}, F_c ×{coulomb_scale}: reached t = {reached:.3} s in \
         {:.1} s wall, {total} steps ({:.1} per sample; samples with a q̇ reversal: {reversing} \
         of {}, {steps_reversing} steps), final ‖q − q_d‖ = {:.2e}",
        start.elapsed().as_secs_f64(),
        total as f64 / per_sample.len().max(1) as f64,
        per_sample.len(),
        (q - trajectory.sample(reached).q).norm(),
    );
    println!(
        "max |q − q_d| per joint (rad): {:?}",
        worst_joint_error
            .iter()
            .map(|x| format!("{x:.2e}"))
            .collect::<Vec<_>>()
    );
    per_sample.sort_by_key(|s| std::cmp::Reverse(s.1));
    for (t, steps, reversed) in per_sample.iter().take(5) {
        println!("  t = {t:.3} s: {steps} steps, q̇ changed sign on joints {reversed:?}");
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
        tuning: TuningSettings::at_bandwidth(tuned::ARMS_BANDWIDTH),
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
    if let Some(seconds) = value("--integration").and_then(|x| x.parse().ok()) {
        let scale = |flag: &str| value(flag).and_then(|x| x.parse().ok()).unwrap_or(1.0);
        let friction = match value("--vs").and_then(|x| x.parse().ok()) {
            Some(velocity) => Friction::Regularized { velocity },
            None => Friction::Model,
        };
        let period = value("--period")
            .and_then(|x| x.parse().ok())
            .unwrap_or(1e-3);
        integration_study(
            &d,
            seconds,
            friction,
            scale("--link7"),
            scale("--coulomb"),
            period,
            a.iter().any(|x| x == "--joint7"),
        );
        return Ok(());
    }
    if let Some(run) = value("--trace").and_then(|x| x.parse().ok()) {
        match only.as_deref() {
            Some("ur5") => trace(&Ur5, &Ur5, |x| *x, &d, run),
            Some("ur5_standard") => trace(&Ur5Standard, &Ur5Standard, |x| *x, &d, run),
            Some("ur5_base") => trace(
                &Ur5Base,
                &Ur5Standard,
                |x| Ur5Base.base_from_full(x),
                &d,
                run,
            ),
            Some("kinova") => trace(&Kinova, &Kinova, |x| *x, &d, run),
            Some("panda") => trace(&Panda, &Panda, |x| *x, &d, run),
            Some("panda_base") => {
                trace(&PandaBase, &Panda, |x| PandaBase.base_from_full(x), &d, run)
            }
            Some("xarm7") => trace(&Xarm7, &Xarm7, |x| *x, &d, run),
            _ => eprintln!("--trace needs --only ROBOT"),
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
    if wanted("xarm7") {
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
