//! Trajectories, scenario settings, the closed-loop runner and its metrics.

use super::laws::{self, Law, Tuning};
use super::profile;
use dynreg::control::reference::{
    ExternalInput, JointSample, JointTrajectory, Reference, TaskSelection,
};
use dynreg::control::{ControlOutput, SampledController, Status};
use dynreg::sim::{self, Plant, Run, SimConfig, Tolerances, Velocity};
use dynreg::{Manipulator, Vector};
use std::time::Instant;

/// q_d(t) = center + Σₖ aₖ ∘ sin(ωₖ t + φₖ), three terms per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trajectory<const N: usize> {
    /// Center (N).
    pub center: Vector<N>,
    /// (amplitude, frequency in rad/s, phase) of each term, per joint (N each).
    pub terms: [(Vector<N>, Vector<N>, Vector<N>); 3],
}

impl<const N: usize> Trajectory<N> {
    /// Every joint moves with three incommensurate frequencies (0.4–2.6 rad/s): persistently
    /// exciting for the parameters that the motion can reveal.
    pub fn exciting(center: Vector<N>, amplitude: f64) -> Self {
        let term = |k: usize| {
            let a = Vector::<N>::repeat(amplitude / (1 << k) as f64);
            let w = Vector::<N>::from_fn(|j, _| 0.4 + 0.9 * k as f64 + 0.23 * j as f64);
            let p = Vector::<N>::from_fn(|j, _| 0.7 * (j + k) as f64);
            (a, w, p)
        };
        Self {
            center,
            terms: [term(0), term(1), term(2)],
        }
    }

    /// Only the first joint moves, slowly and with one frequency: tracking is easy, the
    /// parameters are not revealed.
    pub fn non_exciting(center: Vector<N>, amplitude: f64) -> Self {
        let a = Vector::<N>::from_fn(|j, _| if j == 0 { amplitude } else { 0.0 });
        let zero = Vector::<N>::zeros();
        Self {
            center,
            terms: [
                (a, Vector::repeat(0.5), zero),
                (zero, zero, zero),
                (zero, zero, zero),
            ],
        }
    }

    /// q_d, q̇_d, q̈_d at t.
    pub fn sample(&self, t: f64) -> JointSample<N> {
        let mut s = JointSample {
            q: self.center,
            qd: Vector::zeros(),
            qdd: Vector::zeros(),
        };
        for (a, w, p) in &self.terms {
            for j in 0..N {
                let (sin, cos) = (w[j] * t + p[j]).sin_cos();
                s.q[j] += a[j] * sin;
                s.qd[j] += a[j] * w[j] * cos;
                s.qdd[j] -= a[j] * w[j] * w[j] * sin;
            }
        }
        s
    }
}

/// The desired motion of a case.
#[derive(Clone, Copy, Debug)]
pub enum Motion<const N: usize> {
    /// A joint trajectory.
    Joint(Trajectory<N>),
    /// The paper's form: the external input v(t); q_d = H_t(v) with the laws' K.
    Input(fn(f64) -> Vector<N>),
}

/// How the controller runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sampling {
    /// Continuous time, integrated with the plant.
    Continuous,
    /// Sampled at this period (s), torque held.
    Period(f64),
}

/// What the controller measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Gaussian noise σ on q (rad).
    pub q_std: f64,
    /// Gaussian noise σ on q̇ (rad/s); ignored when q̇ is differenced.
    pub qd_std: f64,
    /// q̇ = first-order low-pass (cutoff `cutoff_hz`) of (q_k − q_{k−1})/h (sampled runs only).
    pub differenced_velocity: bool,
    /// Cutoff of the differenced-velocity filter (Hz).
    pub cutoff_hz: f64,
    /// Noise seed.
    pub seed: u64,
}

impl Measurement {
    /// Exact q and q̇.
    pub const EXACT: Measurement = Measurement {
        q_std: 0.0,
        qd_std: 0.0,
        differenced_velocity: false,
        cutoff_hz: 50.0,
        seed: 1,
    };
}

/// One scenario: everything but the law and the plant's model.
#[derive(Clone, Debug)]
pub struct Case<const N: usize, const P: usize> {
    /// Label.
    pub name: String,
    /// Run length (s).
    pub duration: f64,
    /// Desired motion.
    pub motion: Motion<N>,
    /// Initial q (N); q̇(0) = 0.
    pub q0: Vector<N>,
    /// λ̂(0) (P), also computed torque's fixed parameters.
    pub lambda_hat0: Vector<P>,
    /// The λ the estimate should reach at the end, when the plant shares the controller's
    /// parameterization (for the parameter error).
    pub lambda_final: Option<Vector<P>>,
    /// Timing of the controller.
    pub sampling: Sampling,
    /// Measurement.
    pub measurement: Measurement,
    /// |τᵢ| ≤ limitᵢ at the plant (and at the robust laws' saturation).
    pub torque_limit: Option<Vector<N>>,
}

/// One recorded sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize, const P: usize> {
    /// Time (s).
    pub t: f64,
    /// True q.
    pub q: Vector<N>,
    /// Desired q.
    pub q_desired: Vector<N>,
    /// λ̂.
    pub lambda_hat: Vector<P>,
    /// Applied torque.
    pub torque: Vector<N>,
    /// ‖p_tip(q) − p_tip(q_d)‖ (m).
    pub task_error: f64,
    /// Controller status.
    pub status: Status,
}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Trace<const N: usize, const P: usize> {
    /// Samples every `dt_out`.
    pub samples: Vec<Sample<N, P>>,
    /// Median wall time of one controller step (µs), when measured.
    pub step_time_us: Option<f64>,
    /// When the run was stopped because the arm ran away (|q̇ᵢ| > [`RUNAWAY_SPEED`]).
    pub diverged_at: Option<f64>,
}

/// A joint speed (rad/s) no arm reaches under control: the run stops there (the plant would
/// otherwise be integrated through ever faster spinning).
pub const RUNAWAY_SPEED: f64 = 100.0;

/// Output spacing of the traces (s).
pub const DT_OUT: f64 = 0.01;

fn tolerances() -> Tolerances {
    Tolerances {
        rtol: 1e-8,
        atol: 1e-10,
        max_step: 0.01,
    }
}

fn task_error<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    q: &Vector<N>,
    q_desired: &Vector<N>,
) -> f64 {
    (model.tip_pose(q).translation.vector - model.tip_pose(q_desired).translation.vector).norm()
}

/// A sampled controller whose steps are timed (wall clock, one entry per step).
struct Timed<'a, const N: usize, const P: usize> {
    inner: &'a mut dyn SampledController<N, P>,
    seconds: Vec<f64>,
}

impl<const N: usize, const P: usize> SampledController<N, P> for Timed<'_, N, P> {
    fn period(&self) -> f64 {
        self.inner.period()
    }

    fn reset(&mut self, t0: f64, q0: &Vector<N>, qd0: &Vector<N>) {
        self.inner.reset(t0, q0, qd0)
    }

    fn step(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>) -> ControlOutput<N, P> {
        let start = Instant::now();
        let out = self.inner.step(t, q, qd);
        self.seconds.push(start.elapsed().as_secs_f64());
        out
    }

    fn estimate(&self) -> Vector<P> {
        self.inner.estimate()
    }
}

/// The simulator settings of a case: its noise, differenced velocity, torque limits and the
/// run-away guard ([`RUNAWAY_SPEED`], sampled runs).
fn sim_config<const N: usize, const P: usize>(case: &Case<N, P>) -> SimConfig<N> {
    let mut config = match task_selection::<N>() {
        Some(task) => SimConfig::new(case.duration, DT_OUT, task),
        None => SimConfig::joint_space(case.duration, DT_OUT),
    };
    config.tolerances = tolerances();
    config.torque_limit = case.torque_limit;
    config.max_speed = Some(RUNAWAY_SPEED);
    let m = case.measurement;
    if m.q_std > 0.0 || m.qd_std > 0.0 {
        config.noise = Some(sim::Noise {
            q_std: m.q_std,
            qd_std: m.qd_std,
            seed: m.seed,
        });
    }
    if m.differenced_velocity {
        config.velocity = Velocity::Differenced {
            cutoff_hz: m.cutoff_hz,
        };
    }
    config
}

/// A runtime run as a trace, the task error measured at the tip position.
fn trace<MP, const N: usize, const PP: usize, const PC: usize>(
    plant: &Plant<MP, N, PP>,
    run: &Run<N, PC>,
    mut step_seconds: Vec<f64>,
) -> Trace<N, PC>
where
    MP: Manipulator<N, PP>,
{
    step_seconds.sort_by(f64::total_cmp);
    Trace {
        samples: run
            .records
            .iter()
            .map(|r| Sample {
                t: r.t,
                q: r.q,
                q_desired: r.q_desired,
                lambda_hat: r.lambda_hat,
                torque: r.torque,
                task_error: task_error(&plant.model, &r.q, &r.q_desired),
                status: r.status,
            })
            .collect(),
        // The median: robust to the run being preempted now and then.
        step_time_us: step_seconds.get(step_seconds.len() / 2).map(|t| t * 1e6),
        diverged_at: run.stopped_at,
    }
}

/// Runs a sampled controller of `case` on `plant` in the runtime's sampled loop, timing each
/// step when `measure_time`.
pub fn run_sampled<MP, const N: usize, const PP: usize, const PC: usize>(
    plant: &Plant<MP, N, PP>,
    controller: &mut dyn SampledController<N, PC>,
    case: &Case<N, PC>,
    measure_time: bool,
) -> Result<Trace<N, PC>, String>
where
    MP: Manipulator<N, PP>,
{
    let mut config = sim_config(case);
    // No smallest step: only the resolution of t limits it (the run-away guard stops first).
    config.min_step = 0.0;
    let (run, seconds) = if measure_time {
        let samples = (case.duration / controller.period()).round() as usize;
        let mut timed = Timed {
            inner: controller,
            seconds: Vec::with_capacity(samples + 1),
        };
        let run = sim::run_sampled(plant, &mut timed, &case.q0, &Vector::zeros(), &config);
        (run, timed.seconds)
    } else {
        let run = sim::run_sampled(plant, controller, &case.q0, &Vector::zeros(), &config);
        (run, Vec::new())
    };
    let run = run.map_err(|e| format!("plant integration failed: {e}"))?;
    Ok(trace(plant, &run, seconds))
}

/// Task coordinates for the runtime simulator's records (unused by the metrics here, which use
/// the tip position); `None` for more than 6 joints.
fn task_selection<const N: usize>() -> Option<TaskSelection<N>> {
    let mut rows = [0usize; N];
    for (i, r) in rows.iter_mut().enumerate() {
        *r = i;
    }
    TaskSelection::new(rows)
}

/// Runs `law` on `model` in `case` against `plant` (whose model may differ, e.g. a payload the
/// controller's parameterization cannot represent).
pub fn run_law<MC, MP, const N: usize, const PP: usize, const PC: usize>(
    law: Law,
    model: &MC,
    plant: &Plant<MP, N, PP>,
    case: &Case<N, PC>,
    tuning: &Tuning,
    measure_time: bool,
) -> Result<Trace<N, PC>, String>
where
    MC: Manipulator<N, PC> + Clone + Send + 'static,
    MP: Manipulator<N, PP>,
{
    match case.motion {
        Motion::Joint(trajectory) => {
            let reference = JointTrajectory(move |t| trajectory.sample(t));
            run_with(law, model, plant, case, tuning, measure_time, reference)
        }
        Motion::Input(v) => run_with(
            law,
            model,
            plant,
            case,
            tuning,
            measure_time,
            ExternalInput(v),
        ),
    }
}

fn run_with<MC, MP, R, const N: usize, const PP: usize, const PC: usize>(
    law: Law,
    model: &MC,
    plant: &Plant<MP, N, PP>,
    case: &Case<N, PC>,
    tuning: &Tuning,
    measure_time: bool,
    reference: R,
) -> Result<Trace<N, PC>, String>
where
    MC: Manipulator<N, PC> + Clone + Send + 'static,
    MP: Manipulator<N, PP>,
    R: Reference<N> + Send + 'static,
{
    let limit = case.torque_limit.as_ref();
    match case.sampling {
        Sampling::Period(h) => {
            let mut controller = laws::sampled(
                law,
                model.clone(),
                reference,
                tuning,
                &case.lambda_hat0,
                h,
                limit,
            )?;
            run_sampled(plant, controller.as_mut(), case, measure_time)
        }
        Sampling::Continuous => {
            let mut controller = laws::continuous(
                law,
                model.clone(),
                reference,
                tuning,
                &case.lambda_hat0,
                limit,
            )?;
            if task_selection::<N>().is_none() {
                return Err("continuous runs need at most 6 joints".into());
            }
            let run = sim::run_continuous(
                plant,
                controller.as_mut(),
                &case.q0,
                &Vector::zeros(),
                &sim_config(case),
            )
            .map_err(|e| e.to_string())?;
            Ok(trace(plant, &run, Vec::new()))
        }
    }
}

/// The numbers of one run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// RMS of ‖q − q_d‖ over the run (rad).
    pub joint_rms: f64,
    /// Max of ‖q − q_d‖ (rad).
    pub joint_max: f64,
    /// RMS of the tip position error (m).
    pub task_rms: f64,
    /// Max of the tip position error (m).
    pub task_max: f64,
    /// RMS of ‖q − q_d‖ over the last quarter (rad): what is left after adaptation.
    pub final_joint_rms: f64,
    /// ‖λ̂ − λ‖/‖λ‖ at the end, when defined.
    pub parameter_error: Option<f64>,
    /// Largest |τᵢ| applied (N·m).
    pub peak_torque: f64,
    /// Mean controller step time (µs), when measured.
    pub step_time_us: Option<f64>,
    /// Every recorded number is finite.
    pub finite: bool,
    /// When the arm ran away and the run was stopped.
    pub diverged_at: Option<f64>,
    /// Samples with a mass-matrix fallback (Nam's D̂ failed to factor).
    pub fallbacks: usize,
}

impl Metrics {
    /// Metrics of a trace; `lambda_final` gives the parameter error.
    pub fn of<const N: usize, const P: usize>(
        trace: &Trace<N, P>,
        lambda_final: Option<&Vector<P>>,
    ) -> Self {
        let s = &trace.samples;
        let n = s.len().max(1) as f64;
        let t_end = s.last().map_or(0.0, |x| x.t);
        let joint = |x: &Sample<N, P>| (x.q - x.q_desired).norm();
        let tail: Vec<f64> = s
            .iter()
            .filter(|x| x.t >= 0.75 * t_end)
            .map(joint)
            .collect();
        let rms = |v: &mut dyn Iterator<Item = f64>, count: f64| {
            (v.map(|e| e * e).sum::<f64>() / count.max(1.0)).sqrt()
        };
        let finite = s.iter().all(|x| {
            x.q.iter()
                .chain(x.lambda_hat.iter())
                .chain(x.torque.iter())
                .all(|v| v.is_finite())
        });
        Self {
            joint_rms: rms(&mut s.iter().map(joint), n),
            joint_max: s.iter().map(joint).fold(0.0, f64::max),
            task_rms: rms(&mut s.iter().map(|x| x.task_error), n),
            task_max: s.iter().map(|x| x.task_error).fold(0.0, f64::max),
            final_joint_rms: rms(&mut tail.iter().copied(), tail.len() as f64),
            parameter_error: match (lambda_final, s.last()) {
                (Some(l), Some(last)) => Some((last.lambda_hat - l).norm() / l.norm().max(1e-12)),
                _ => None,
            },
            peak_torque: s.iter().map(|x| x.torque.amax()).fold(0.0, f64::max),
            step_time_us: trace.step_time_us,
            finite,
            diverged_at: trace.diverged_at,
            fallbacks: s.iter().filter(|x| x.status.mass_matrix_fallback).count(),
        }
    }
}

/// The peak |τᵢ| of inverse dynamics along the trajectory at λ (a torque budget).
pub fn trajectory_torque_peak<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    trajectory: &Trajectory<N>,
    lambda: &Vector<P>,
    duration: f64,
) -> Vector<N> {
    let mut peak = Vector::<N>::zeros();
    let steps = (duration / DT_OUT).round() as usize;
    for k in 0..=steps {
        let s = trajectory.sample(k as f64 * DT_OUT);
        let tau = model.inverse_dynamics(&s.q, &s.qd, &s.qdd, lambda);
        peak = peak.zip_map(&tau, |p, t| p.max(t.abs()));
    }
    peak
}

/// The scenarios every robot runs, with the controller's own model as the plant: (name, case,
/// plant λ before, optional (time, λ after)).
pub struct Scenario<const N: usize, const P: usize> {
    /// Settings.
    pub case: Case<N, P>,
    /// Plant λ at t = 0.
    pub truth: Vector<P>,
    /// Optional payload change (t, λ after).
    pub change: Option<(f64, Vector<P>)>,
}

impl<const N: usize, const P: usize> Scenario<N, P> {
    /// The plant of this scenario on `model`.
    pub fn plant<M: Manipulator<N, P> + Clone>(&self, model: &M) -> Plant<M, N, P> {
        let plant = Plant::new(model.clone(), self.truth);
        match self.change {
            Some((t, after)) => plant.with_change(t, after),
            None => plant,
        }
    }
}

/// The scenario set of the comparison for robot `M` (run length `duration`).
pub fn scenarios<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    duration: f64,
) -> Vec<Scenario<N, P>> {
    let home = profile::home::<M, N, P>();
    let exciting = Trajectory::exciting(home, 0.3);
    let quiet = Trajectory::non_exciting(home, 0.3);
    let nominal = model.nominal();
    let payload = profile::payload_truth(model);
    let offset = Vector::<N>::from_fn(|j, _| if j % 2 == 0 { 0.05 } else { -0.05 });
    let base = Case {
        name: String::new(),
        duration,
        motion: Motion::Joint(exciting),
        q0: exciting.sample(0.0).q + offset,
        lambda_hat0: nominal,
        lambda_final: Some(payload),
        sampling: Sampling::Period(1e-3),
        measurement: Measurement::EXACT,
        torque_limit: None,
    };
    let with = |name: &str, f: &dyn Fn(&mut Case<N, P>)| {
        let mut c = base.clone();
        c.name = name.to_string();
        f(&mut c);
        c
    };
    // Exactly what the loaded arm needs along the trajectory: the initial error, the wrong
    // estimates and the adaptation transients all ask for more.
    let limit = trajectory_torque_peak(model, &exciting, &payload, duration);
    let one = |case: Case<N, P>| Scenario {
        case,
        truth: payload,
        change: None,
    };
    vec![
        one(with("payload, 1 kHz", &|_| {})),
        one(with("payload, 250 Hz", &|c| {
            c.sampling = Sampling::Period(4e-3)
        })),
        Scenario {
            case: with("payload step at T/2", &|_| {}),
            truth: nominal,
            change: Some((0.5 * duration, payload)),
        },
        one(with("noise on q, q̇", &|c| {
            c.measurement = Measurement {
                q_std: 1e-4,
                qd_std: 1e-2,
                ..Measurement::EXACT
            }
        })),
        one(with("q̇ from differences of noisy q", &|c| {
            c.measurement = Measurement {
                q_std: 1e-4,
                differenced_velocity: true,
                ..Measurement::EXACT
            }
        })),
        one(with("torque limits (peak of the trajectory)", &|c| {
            c.torque_limit = Some(limit)
        })),
        one(with("non-exciting trajectory", &|c| {
            c.motion = Motion::Joint(quiet);
            c.q0 = quiet.sample(0.0).q + offset;
        })),
    ]
}
