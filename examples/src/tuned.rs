//! Slotine–Li with every gain derived from the model ([`dynreg::control::tuning`]) and the
//! normalized sampled update ([`dynreg::control::normalized`]), on any generated arm, and its
//! Monte-Carlo sweep.
//!
//! ```no_run
//! use dynreg_examples::tuned::{self, SweepSettings};
//! use dynreg_robots::ur5_standard::Ur5Standard;
//!
//! let outcome = tuned::sweep(&Ur5Standard, &SweepSettings::default(), |_| {});
//! println!("{outcome:?}");
//! ```

use crate::compare::profile;
use crate::compare::run::{self, Case, Measurement, Motion, Sampling, Trace, Trajectory};
use dynreg::control::composite::{Composite, CompositeConfig, Estimator};
use dynreg::control::computed_torque::ComputedTorque;
use dynreg::control::gains::Gains;
use dynreg::control::law::{ConfigError, Controller};
use dynreg::control::normalized::SaneBounds;
use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg::control::slotine_li::SlotineLi;
use dynreg::control::tuning::{ModelTuning, TuningSettings};
use dynreg::sim::{Plant, Rng};
use dynreg::{Manipulator, Vector};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The reference every tuned run follows: the comparison's exciting trajectory about the home
/// pose (three incommensurate sines per joint, amplitude 0.3 rad).
pub fn reference<M: Manipulator<N, P>, const N: usize, const P: usize>() -> Trajectory<N> {
    Trajectory::exciting(profile::home::<M, N, P>(), 0.3)
}

/// `count` samples of `trajectory` over [0, `seconds`] (what [`ModelTuning::from_model`] reads).
pub fn samples<const N: usize>(
    trajectory: &Trajectory<N>,
    seconds: f64,
    count: usize,
) -> Vec<JointSample<N>> {
    (0..count)
        .map(|k| trajectory.sample(seconds * k as f64 / count.max(1) as f64))
        .collect()
}

/// The gains of `model` at `settings` for the tuned runs' reference.
pub fn tuning<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    settings: TuningSettings,
) -> Result<ModelTuning<N, P>, String> {
    let trajectory = reference::<M, N, P>();
    ModelTuning::from_model(
        model,
        &model.nominal(),
        &profile::home::<M, N, P>(),
        &samples(&trajectory, 20.0, 400),
        settings,
    )
    .map_err(|e| e.to_string())
}

/// The composite law's least squares for the tuned runs: G(0) = g0·Γ, forgetting β0 = 1/s,
/// tr G ≤ 10·g0·tr Γ (the tracking term's Γ and update are the tuned ones; the normalized
/// update bounds the adaptation stiffness however large G is).
pub fn least_squares<const P: usize>(gamma: &Vector<P>, initial_gain: f64) -> Estimator {
    Estimator::LeastSquares {
        initial_gain,
        forgetting: 1.0,
        max_trace: 10.0 * initial_gain * gamma.sum(),
    }
}

/// Which tuned law runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TunedLaw {
    /// Slotine–Li with the tuned gains and the normalized update.
    SlotineLi,
    /// The composite law over the same tracking configuration with [`least_squares`].
    CompositeLeastSquares {
        /// g0 of G(0) = g0·Γ.
        initial_gain: f64,
    },
}

impl TunedLaw {
    /// The composite law with g0 = 100: with the sweep's start blend of 0.5 s, bounded and
    /// converged on the Panda at ω = 60 rad/s with a median below 2e-4 rad, where g0 = 10 stays
    /// near 3e-4 (docs/adaptive-control.md).
    pub const COMPOSITE: TunedLaw = TunedLaw::CompositeLeastSquares {
        initial_gain: 100.0,
    };
}

/// Runs the tuned Slotine–Li law of `model` in `case` against `plant` at 1 kHz or the case's
/// period, flagging λ̂ beyond ±10× the nominal magnitudes or |τ| beyond 10× the trajectory's peak.
pub fn run<M, MP, const N: usize, const PP: usize, const P: usize>(
    model: &M,
    plant: &Plant<MP, N, PP>,
    case: &Case<N, P>,
    settings: TuningSettings,
) -> Result<Trace<N, P>, String>
where
    M: Manipulator<N, P> + Clone,
    MP: Manipulator<N, PP>,
{
    run_law(TunedLaw::SlotineLi, model, plant, case, settings)
}

/// Runs `law` with the gains of `settings` (see [`run`]).
pub fn run_law<M, MP, const N: usize, const PP: usize, const P: usize>(
    law: TunedLaw,
    model: &M,
    plant: &Plant<MP, N, PP>,
    case: &Case<N, P>,
    settings: TuningSettings,
) -> Result<Trace<N, P>, String>
where
    M: Manipulator<N, P> + Clone,
    MP: Manipulator<N, PP>,
{
    run_law_blended(law, model, plant, case, settings, 0.0)
}

/// The blend of a reference that starts at the measured state: the offset (Δq, Δq̇) = (q(0) −
/// q_d(0), q̇(0) − q̇_d(0)) fades out over `duration` T as b(τ)Δq + c(τ)Δq̇, τ = t/T, with the
/// quintics b = 1 − 10τ³ + 15τ⁴ − 6τ⁵ and c = T(τ − 6τ³ + 8τ⁴ − 3τ⁵): position, velocity and
/// acceleration continuous, equal to the measured state at 0 and to q_d from T on. Returns the
/// offset sample to add to q_d(t).
pub fn start_blend<const N: usize>(
    dq: &Vector<N>,
    dqd: &Vector<N>,
    duration: f64,
    t: f64,
) -> JointSample<N> {
    if !duration.is_finite() || duration <= 0.0 || t >= duration {
        return JointSample {
            q: Vector::zeros(),
            qd: Vector::zeros(),
            qdd: Vector::zeros(),
        };
    }
    let tau = (t / duration).max(0.0);
    let (t2, t3, t4, t5) = (tau * tau, tau.powi(3), tau.powi(4), tau.powi(5));
    let b = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5;
    let db = (-30.0 * t2 + 60.0 * t3 - 30.0 * t4) / duration;
    let ddb = (-60.0 * tau + 180.0 * t2 - 120.0 * t3) / (duration * duration);
    let c = duration * (tau - 6.0 * t3 + 8.0 * t4 - 3.0 * t5);
    let dc = 1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4;
    let ddc = (-36.0 * tau + 96.0 * t2 - 60.0 * t3) / duration;
    JointSample {
        q: dq * b + dqd * c,
        qd: dq * db + dqd * dc,
        qdd: dq * ddb + dqd * ddc,
    }
}

/// [`run_law`] with a reference that starts at the measured state and joins the case's
/// trajectory after `blend` s ([`start_blend`]; 0: the trajectory itself). The plant starts at
/// rest.
pub fn run_law_blended<M, MP, const N: usize, const PP: usize, const P: usize>(
    law: TunedLaw,
    model: &M,
    plant: &Plant<MP, N, PP>,
    case: &Case<N, P>,
    settings: TuningSettings,
    blend: f64,
) -> Result<Trace<N, P>, String>
where
    M: Manipulator<N, P> + Clone,
    MP: Manipulator<N, PP>,
{
    let (trajectory, h) = joint_and_sampled(case)?;
    let gains = tuning(model, settings)?;
    let start = trajectory.sample(0.0);
    let (dq, dqd) = (case.q0 - start.q, -start.qd);
    let reference = JointTrajectory(move |t| {
        let d = trajectory.sample(t);
        let o = start_blend(&dq, &dqd, blend, t);
        JointSample {
            q: d.q + o.q,
            qd: d.qd + o.qd,
            qdd: d.qdd + o.qdd,
        }
    });
    let peak = run::trajectory_torque_peak(model, &trajectory, &model.nominal(), case.duration);
    let mut config = gains.slotine_li_config(&case.lambda_hat0);
    config.sane_bounds = Some(SaneBounds::around(
        &model.nominal(),
        10.0,
        10.0 * profile::parameter_scale(model).max(),
        peak.map(|t| 10.0 * t.max(1.0)),
    ));
    let error = |e: ConfigError| e.to_string();
    match law {
        TunedLaw::SlotineLi => {
            let law = SlotineLi::new(model.clone(), config).map_err(error)?;
            let mut controller = Controller::new(law, reference).sampled(h).map_err(error)?;
            run::run_sampled(plant, &mut controller, case, false)
        }
        TunedLaw::CompositeLeastSquares { initial_gain } => {
            let config = CompositeConfig::new(config, least_squares(&gains.gamma, initial_gain));
            let law = Composite::new(model.clone(), config).map_err(error)?;
            let mut controller = Controller::new(law, reference).sampled(h).map_err(error)?;
            run::run_sampled(plant, &mut controller, case, false)
        }
    }
}

/// Computed torque at the bandwidth of `settings` (K1 = −ω²I, K2 = −2ωI) with the case's λ̂(0).
pub fn run_computed_torque<M, MP, const N: usize, const PP: usize, const P: usize>(
    model: &M,
    plant: &Plant<MP, N, PP>,
    case: &Case<N, P>,
    bandwidth: f64,
) -> Result<Trace<N, P>, String>
where
    M: Manipulator<N, P> + Clone,
    MP: Manipulator<N, PP>,
{
    let (trajectory, h) = joint_and_sampled(case)?;
    let gains = Gains::decoupled(bandwidth, 1.0).map_err(|e| e.to_string())?;
    let reference = JointTrajectory(move |t| trajectory.sample(t));
    let ct =
        ComputedTorque::new(model.clone(), gains, case.lambda_hat0).map_err(|e| e.to_string())?;
    let mut ct = Controller::new(ct, reference)
        .sampled(h)
        .map_err(|e| e.to_string())?;
    run::run_sampled(plant, &mut ct, case, false)
}

/// Settings of a tuned sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSettings {
    /// Runs.
    pub runs: usize,
    /// Run length (s).
    pub duration: f64,
    /// λ̂(0)ᵢ = λ_nominal,i(1 + uᵢ), uᵢ uniform in ±this; the plant carries the 2 kg payload.
    pub parameter_error: f64,
    /// q(0) = q_d(0) + uniform in ±this (rad) per joint.
    pub initial_error: f64,
    /// Bounded: finite, no runaway, max ‖q − q_d‖ below this (rad).
    pub bound: f64,
    /// Converged: RMS ‖q − q_d‖ over the last [`window`](Self::window) s below this (rad).
    pub tolerance: f64,
    /// Length of the final window (s).
    pub window: f64,
    /// The law.
    pub law: TunedLaw,
    /// The law's settings.
    pub tuning: TuningSettings,
    /// Seed of the first run.
    pub seed: u64,
    /// The controller's reference starts at the measured state and joins the trajectory after
    /// this many seconds ([`start_blend`]; 0: it is the trajectory from t = 0). Default 0.5 s:
    /// the ±0.2 rad offsets at ω = 60 otherwise ask for s(0) = Λe ≈ 12 rad/s, which the
    /// composite law with g0 = 100 learns from and loses a Panda run of eight.
    pub start_blend: f64,
}

impl Default for SweepSettings {
    fn default() -> Self {
        Self {
            runs: 100,
            duration: 20.0,
            parameter_error: 0.3,
            initial_error: 0.2,
            bound: 1.0,
            tolerance: 1e-3,
            window: 2.0,
            law: TunedLaw::SlotineLi,
            tuning: TuningSettings::at_bandwidth(40.0),
            seed: 11,
            start_blend: 0.5,
        }
    }
}

/// The outcome of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOutcome {
    /// Runs made.
    pub runs: usize,
    /// Runs that stayed bounded.
    pub bounded: usize,
    /// Runs that converged.
    pub converged: usize,
    /// Median final-window RMS over the bounded runs (rad).
    pub median_final: f64,
    /// Worst final-window RMS over the bounded runs (rad).
    pub worst_final: f64,
    /// Runs whose status flagged λ̂ or τ out of the sane bounds at some sample.
    pub flagged: usize,
    /// Median over the bounded runs of ‖λ̂(end) − λ‖/‖λ‖, λ the plant's (the controller
    /// model's part of it for a base-parameter model).
    pub median_estimate_error: f64,
    /// The indices of the runs that did not stay bounded (`--trace` replays one).
    pub unbounded_runs: Vec<usize>,
}

/// The case of run `index`: plant with the 2 kg payload, λ̂(0) the perturbed nominal λ.
pub fn sweep_case<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    settings: &SweepSettings,
    index: usize,
) -> Case<N, P> {
    sweep_case_on(model, |x: &Vector<P>| *x, settings, index)
}

/// The case of run `index` for a controller model whose λ is `to_model` of the plant model
/// `plant_model`'s (a base-parameter model of a standard one): λ̂(0) = `to_model` of the
/// perturbed nominal plant λ, so every plant parameter is perturbed; the reference is the
/// controller model's.
pub fn sweep_case_on<MP, const N: usize, const PP: usize, const P: usize>(
    plant_model: &MP,
    to_model: impl Fn(&Vector<PP>) -> Vector<P>,
    settings: &SweepSettings,
    index: usize,
) -> Case<N, P>
where
    MP: Manipulator<N, PP>,
{
    let mut rng = Rng::new(settings.seed.wrapping_add(index as u64 * 0x9E37_79B9));
    let mut symmetric = || 2.0 * rng.uniform() - 1.0;
    let perturbed = plant_model
        .nominal()
        .map(|x| x * (1.0 + settings.parameter_error * symmetric()));
    let trajectory = reference::<MP, N, PP>();
    let q0 = trajectory.sample(0.0).q
        + Vector::<N>::from_fn(|_, _| settings.initial_error * symmetric());
    Case {
        name: format!("sweep {index}"),
        duration: settings.duration,
        motion: Motion::Joint(trajectory),
        q0,
        lambda_hat0: to_model(&perturbed),
        lambda_final: Some(to_model(&profile::payload_truth(plant_model))),
        sampling: Sampling::Period(1e-3),
        measurement: Measurement::EXACT,
        torque_limit: None,
    }
}

/// ‖λ̂(end) − λ‖/‖λ‖ with λ the case's `lambda_final` (NaN without it or without samples).
pub fn estimate_error<const N: usize, const P: usize>(
    trace: &Trace<N, P>,
    case: &Case<N, P>,
) -> f64 {
    match (trace.samples.last(), case.lambda_final) {
        (Some(s), Some(truth)) => (s.lambda_hat - truth).norm() / truth.norm(),
        _ => f64::NAN,
    }
}

/// RMS ‖q − q_d‖ over the last `window` s of a trace.
pub fn final_rms<const N: usize, const P: usize>(trace: &Trace<N, P>, window: f64) -> f64 {
    let end = trace.samples.last().map_or(0.0, |s| s.t);
    let tail: Vec<f64> = trace
        .samples
        .iter()
        .filter(|s| s.t >= end - window - 1e-9)
        .map(|s| (s.q - s.q_desired).norm_squared())
        .collect();
    (tail.iter().sum::<f64>() / tail.len().max(1) as f64).sqrt()
}

/// Runs the sweep of the tuned law on `model` (all cores); `progress` is called with the number
/// of finished runs after each.
pub fn sweep<M, const N: usize, const P: usize>(
    model: &M,
    settings: &SweepSettings,
    progress: impl Fn(usize) + Sync,
) -> SweepOutcome
where
    M: Manipulator<N, P> + Clone + Send + Sync,
{
    sweep_on(model, model, |x: &Vector<P>| *x, settings, progress)
}

/// Run `index` of [`sweep_on`]: its case and the trace of the tuned law on `model` against
/// `plant` (of `plant_model` with the payload), the reference blended from the measured state.
pub fn sweep_run<M, MP, const N: usize, const PP: usize, const P: usize>(
    model: &M,
    plant_model: &MP,
    plant: &Plant<MP, N, PP>,
    to_model: impl Fn(&Vector<PP>) -> Vector<P>,
    settings: &SweepSettings,
    index: usize,
) -> (Case<N, P>, Result<Trace<N, P>, String>)
where
    M: Manipulator<N, P> + Clone,
    MP: Manipulator<N, PP>,
{
    let case = sweep_case_on(plant_model, to_model, settings, index);
    let trace = run_law_blended(
        settings.law,
        model,
        plant,
        &case,
        settings.tuning,
        settings.start_blend,
    );
    (case, trace)
}

/// The sweep of the tuned law on `model` against a plant of `plant_model` (with the payload),
/// λ̂(0) mapped by `to_model` ([`sweep_case_on`]): a base-parameter model on its standard one.
pub fn sweep_on<M, MP, const N: usize, const PP: usize, const P: usize>(
    model: &M,
    plant_model: &MP,
    to_model: impl Fn(&Vector<PP>) -> Vector<P> + Sync,
    settings: &SweepSettings,
    progress: impl Fn(usize) + Sync,
) -> SweepOutcome
where
    M: Manipulator<N, P> + Clone + Send + Sync,
    MP: Manipulator<N, PP> + Clone + Send + Sync,
{
    let done = AtomicUsize::new(0);
    let plant = Plant::new(plant_model.clone(), profile::payload_truth(plant_model));
    let results: Vec<Option<(bool, f64, bool, f64)>> = (0..settings.runs)
        .into_par_iter()
        .map(|i| {
            let (case, trace) = sweep_run(model, plant_model, &plant, &to_model, settings, i);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
            trace.ok().map(|t| {
                let bounded = t.diverged_at.is_none()
                    && t.samples.iter().all(|s| {
                        s.q.iter().chain(s.torque.iter()).all(|x| x.is_finite())
                            && (s.q - s.q_desired).norm() < settings.bound
                    });
                let flagged = t.samples.iter().any(|s| s.status.out_of_bounds);
                let estimate = estimate_error(&t, &case);
                (bounded, final_rms(&t, settings.window), flagged, estimate)
            })
        })
        .collect();
    let mut finals: Vec<f64> = results
        .iter()
        .flatten()
        .filter(|r| r.0)
        .map(|r| r.1)
        .collect();
    finals.sort_by(f64::total_cmp);
    let mut estimates: Vec<f64> = results
        .iter()
        .flatten()
        .filter(|r| r.0)
        .map(|r| r.3)
        .collect();
    estimates.sort_by(f64::total_cmp);
    SweepOutcome {
        runs: settings.runs,
        bounded: finals.len(),
        converged: finals.iter().filter(|&&e| e < settings.tolerance).count(),
        median_final: finals.get(finals.len() / 2).copied().unwrap_or(f64::NAN),
        worst_final: finals.last().copied().unwrap_or(f64::NAN),
        flagged: results.iter().flatten().filter(|r| r.2).count(),
        median_estimate_error: estimates
            .get(estimates.len() / 2)
            .copied()
            .unwrap_or(f64::NAN),
        unbounded_runs: results
            .iter()
            .enumerate()
            .filter(|(_, r)| !r.is_some_and(|r| r.0))
            .map(|(i, _)| i)
            .collect(),
    }
}

/// The closed-loop bandwidth (rad/s) every law runs at in the arms sweeps (`arms`, `nam_arms`).
pub const ARMS_BANDWIDTH: f64 = 60.0;

/// Settings of Nam's law with the robust modifications in the tuned runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NamSettings {
    /// ω of K1 = −ω²I, K2 = −2ωI (rad/s).
    pub bandwidth: f64,
    /// κ (1/s).
    pub kappa: f64,
    /// Projection onto the physically consistent set, with this margin (None: off).
    pub physical_margin: Option<f64>,
    /// λ_min(D(q; λ̂)) ≥ this × λ_min(D(q_home; λ_nominal)) (None: off).
    pub mass_matrix_margin: Option<f64>,
    /// σ of a σ-modification toward the nominal λ (0: off) and its switching threshold M0 as a
    /// fraction of ‖λ_nominal‖ (0: fixed σ).
    pub sigma: f64,
    /// Switching threshold (fraction of ‖λ_nominal‖).
    pub sigma_threshold: f64,
    /// Box λ_nominal ± this × `parameter_scale` (None: off).
    pub bounds: Option<f64>,
    /// Γ = [`nam_metric`](dynreg::control::tuning::nam_metric) (the relative metric) instead of
    /// Γ = I.
    pub relative_metric: bool,
}

impl NamSettings {
    /// [`at_bandwidth`](Self::at_bandwidth) at [`ARMS_BANDWIDTH`], the gradient laws'. At the
    /// comparison's 5 rad/s the xArm7's joint 7 gets ω²·D₇₇ ≈ 0.004 N·m/rad of stiffness against
    /// 1 N·m of Coulomb friction, and no run of 50 stays bounded.
    pub fn defaults<const N: usize, const P: usize>() -> Self {
        Self::at_bandwidth::<N, P>(ARMS_BANDWIDTH)
    }

    /// The comparison's `Law::NamRobust` settings at bandwidth ω (κ = 1000·N/P, physical set
    /// with margin 10⁻⁹, λ_min(D̂) ≥ 10⁻³ λ_min(D_home)) with the relative metric.
    pub fn at_bandwidth<const N: usize, const P: usize>(bandwidth: f64) -> Self {
        Self {
            bandwidth,
            kappa: 1000.0 * (N as f64 / P as f64).min(1.0),
            physical_margin: Some(1e-9),
            mass_matrix_margin: Some(1e-3),
            sigma: 0.0,
            sigma_threshold: 0.0,
            bounds: None,
            relative_metric: true,
        }
    }
}

/// The joint trajectory and sample period of `case`: the tuned runs follow joint trajectories,
/// sampled.
fn joint_and_sampled<const N: usize, const P: usize>(
    case: &Case<N, P>,
) -> Result<(Trajectory<N>, f64), String> {
    let Motion::Joint(trajectory) = case.motion else {
        return Err("the tuned laws follow joint trajectories".into());
    };
    let Sampling::Period(h) = case.sampling else {
        return Err("the tuned laws are sampled".into());
    };
    Ok((trajectory, h))
}

/// Runs Nam's law (implicit sampled update, predicted midpoint) with `settings` in `case`.
pub fn run_nam<M, MP, const N: usize, const PP: usize, const P: usize>(
    model: &M,
    plant: &Plant<MP, N, PP>,
    case: &Case<N, P>,
    settings: &NamSettings,
) -> Result<Trace<N, P>, String>
where
    M: Manipulator<N, P> + Clone,
    MP: Manipulator<N, PP>,
{
    use dynreg::control::nam::{Nam, NamConfig};
    use dynreg::control::robust::{Leakage, Modifications, ParameterBox, PhysicalSet};
    let (trajectory, h) = joint_and_sampled(case)?;
    let gains = Gains::decoupled(settings.bandwidth, 1.0).map_err(|e| e.to_string())?;
    let mut cfg = NamConfig::new(gains, settings.kappa, case.lambda_hat0);
    let nominal = model.nominal();
    let mut mods = Modifications::none();
    mods.physical = settings
        .physical_margin
        .map(|m| PhysicalSet::from_kinds(&M::PARAM_KINDS, m));
    if let Some(f) = settings.mass_matrix_margin {
        let (smallest, _) = dynreg::linalg::min_eigen(&profile::home_inertia(model));
        mods.mass_matrix_margin = Some(f * smallest.max(0.0));
    }
    if settings.sigma > 0.0 {
        mods.leakage = Some(Leakage {
            sigma: settings.sigma,
            center: nominal,
            threshold: settings.sigma_threshold * nominal.norm(),
        });
    }
    if let Some(f) = settings.bounds {
        let scale = profile::parameter_scale(model);
        mods.bounds = Some(ParameterBox {
            lower: nominal - scale * f,
            upper: nominal + scale * f,
        });
    }
    cfg.modifications = mods;
    if settings.relative_metric {
        cfg.gamma = dynreg::control::tuning::nam_metric::<M, N, P>(&nominal);
    }
    let reference = JointTrajectory(move |t| trajectory.sample(t));
    let law = Nam::new(model.clone(), cfg).map_err(|e| e.to_string())?;
    let mut controller = Controller::new(law, reference)
        .sampled(h)
        .map_err(|e| e.to_string())?;
    run::run_sampled(plant, &mut controller, case, false)
}
