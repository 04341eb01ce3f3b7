//! Closed-loop simulation (feature `std`): a [`Plant`] at the true parameters driven by a
//! continuous-time controller (plant and controller states integrated together,
//! [`run_continuous`]) or by a sampled-data controller (plant integrated between samples with τ
//! held, [`run_sampled`]), by adaptive Dormand–Prince 5(4) whose steps land exactly on the output
//! grid, so every record is a step end; the plant's Coulomb friction is regularized so that the
//! integrator crosses q̇ = 0 ([`Friction`], [`plant`]). [`SimConfig`] adds measurement noise, a velocity
//! differenced from the measured q, torque limits and a run-away guard; the plant can change its
//! parameters at a time ([`Plant::with_change`]); [`window`] gives error and effort metrics.

pub mod integrator;
pub mod metrics;
pub mod plant;

pub use integrator::{DormandPrince, IntegratorError, Stats, Tolerances};
pub use metrics::{WindowMetrics, window};
pub use plant::{Friction, Plant, REGULARIZATION_VELOCITY, coulomb_torques};

use crate::control::reference::TaskSelection;
use crate::control::{ContinuousController, SampledController, Status};
use crate::manipulator::{Manipulator, Vector};
use std::vec::Vec;

/// One output sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record<const N: usize, const P: usize> {
    /// Time (s).
    pub t: f64,
    /// True joint position q (N).
    pub q: Vector<N>,
    /// True joint velocity q̇ (N).
    pub qd: Vector<N>,
    /// Desired joint position q_d (N).
    pub q_desired: Vector<N>,
    /// Task coordinates of the system, z = G(q) (N); zero without [`SimConfig::task`].
    pub z: Vector<N>,
    /// Task coordinates of the model trajectory, r = G(q_d) (N); zero without
    /// [`SimConfig::task`].
    pub r: Vector<N>,
    /// λ̂ of the controller (P).
    pub lambda_hat: Vector<P>,
    /// Applied torque, after limits (N).
    pub torque: Vector<N>,
    /// Controller status at this sample.
    pub status: Status,
}

impl<const N: usize, const P: usize> Record<N, P> {
    /// ‖z − r‖.
    pub fn task_error(&self) -> f64 {
        (self.z - self.r).norm()
    }

    /// ‖q − q_d‖.
    pub fn joint_error(&self) -> f64 {
        (self.q - self.q_desired).norm()
    }
}

/// Gaussian measurement noise on q and q̇, from a seeded SplitMix64 generator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Standard deviation on each qᵢ (rad).
    pub q_std: f64,
    /// Standard deviation on each q̇ᵢ (rad/s).
    pub qd_std: f64,
    /// Seed.
    pub seed: u64,
}

/// SplitMix64 with Box–Muller normals.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// Standard normal.
    pub fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (core::f64::consts::TAU * u2).cos()
    }
}

/// What a sampled controller is given as q̇.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Velocity {
    /// The plant's q̇ (plus its noise, if any).
    #[default]
    Measured,
    /// A first-order low-pass (cutoff in Hz) of the difference (q_k − q_{k−1})/h of the
    /// measured q, starting at 0; the q̇ noise is then not drawn. Sampled runs only.
    Differenced {
        /// Cutoff frequency (Hz).
        cutoff_hz: f64,
    },
}

/// Simulation settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig<const N: usize> {
    /// End time (s); runs start at 0.
    pub t_end: f64,
    /// Output spacing (s). Sampled runs record every round(dt_out/h)-th sample.
    pub dt_out: f64,
    /// Integrator settings.
    pub tolerances: Tolerances,
    /// A run stops with [`IntegratorError::StepTooSmall`] when the integrator needs a step
    /// shorter than this (s) (see [`DormandPrince::with_min_step`]).
    pub min_step: f64,
    /// Measurement noise (continuous runs hold one draw over each output interval).
    pub noise: Option<Noise>,
    /// |τᵢ| ≤ limitᵢ (N).
    pub torque_limit: Option<Vector<N>>,
    /// q̇ given to a sampled controller.
    pub velocity: Velocity,
    /// A sampled run stops (with [`Run::stopped_at`]) once some |q̇ᵢ| reaches this (rad/s) or
    /// q̇ is not finite: an arm that ran away would otherwise be integrated through ever faster
    /// spinning.
    pub max_speed: Option<f64>,
    /// Task coordinates z of the records; `None` records zeros (e.g. 7 joints, where N of the
    /// 6 pose rows cannot be picked).
    pub task: Option<TaskSelection<N>>,
}

impl<const N: usize> SimConfig<N> {
    /// Noise-free, unlimited, q̇ measured, no run-away guard, rtol 1e-9, atol 1e-11, max step
    /// 0.01 s, min step 1e-9 s, task records in `task`.
    pub fn new(t_end: f64, dt_out: f64, task: TaskSelection<N>) -> Self {
        Self {
            task: Some(task),
            ..Self::joint_space(t_end, dt_out)
        }
    }

    /// As [`new`](Self::new) without task records.
    pub fn joint_space(t_end: f64, dt_out: f64) -> Self {
        Self {
            t_end,
            dt_out,
            tolerances: Tolerances {
                rtol: 1e-9,
                atol: 1e-11,
                max_step: 0.01,
            },
            min_step: 1e-9,
            noise: None,
            torque_limit: None,
            velocity: Velocity::Measured,
            max_speed: None,
            task: None,
        }
    }
}

/// Why a simulation stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimError {
    /// Bad times or period.
    Config(&'static str),
    /// The integrator failed.
    Integrator(IntegratorError),
}

impl core::fmt::Display for SimError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SimError::Config(s) => write!(f, "invalid simulation settings: {s}"),
            SimError::Integrator(e) => write!(f, "integration failed: {e:?}"),
        }
    }
}

impl std::error::Error for SimError {}

/// A finished run.
#[derive(Clone, Debug)]
pub struct Run<const N: usize, const P: usize> {
    /// The output samples.
    pub records: Vec<Record<N, P>>,
    /// Integrator work.
    pub stats: Stats,
    /// When the run-away guard ([`SimConfig::max_speed`]) stopped the run.
    pub stopped_at: Option<f64>,
}

fn task_coordinates<M: Manipulator<N, P>, const N: usize, const P: usize>(
    task: Option<&TaskSelection<N>>,
    model: &M,
    q: &Vector<N>,
) -> Vector<N> {
    task.map_or_else(Vector::zeros, |t| t.coordinates(&model.tip_pose(q)))
}

fn clamp_torque<const N: usize>(tau: &Vector<N>, limit: Option<&Vector<N>>) -> Vector<N> {
    match limit {
        Some(l) => Vector::<N>::from_fn(|i, _| tau[i].clamp(-l[i].abs(), l[i].abs())),
        None => *tau,
    }
}

/// The q noise alone (a differenced velocity has no noise of its own).
fn draw_q<const N: usize>(rng: &mut Rng, noise: Option<&Noise>) -> Vector<N> {
    match noise {
        Some(n) => Vector::<N>::from_fn(|_, _| n.q_std * rng.normal()),
        None => Vector::zeros(),
    }
}

fn draw<const N: usize>(rng: &mut Rng, noise: Option<&Noise>) -> (Vector<N>, Vector<N>) {
    match noise {
        Some(n) => (
            Vector::<N>::from_fn(|_, _| n.q_std * rng.normal()),
            Vector::<N>::from_fn(|_, _| n.qd_std * rng.normal()),
        ),
        None => (Vector::zeros(), Vector::zeros()),
    }
}

/// Splits [a, b] at the plant's change time when it lies strictly inside.
fn segments(a: f64, b: f64, change: Option<f64>) -> ([f64; 3], usize) {
    match change {
        Some(tc) if tc > a && tc < b => ([a, tc, b], 2),
        _ => ([a, b, b], 1),
    }
}

fn check<const N: usize>(config: &SimConfig<N>) -> Result<usize, SimError> {
    if !(config.t_end.is_finite()
        && config.t_end > 0.0
        && config.dt_out.is_finite()
        && config.dt_out > 0.0)
    {
        return Err(SimError::Config(
            "t_end and dt_out must be finite and positive",
        ));
    }
    Ok((config.t_end / config.dt_out).round().max(1.0) as usize)
}

fn check_plant<M, const N: usize, const P: usize>(plant: &Plant<M, N, P>) -> Result<(), SimError> {
    match plant.friction {
        Friction::Regularized { velocity } if !(velocity.is_finite() && velocity > 0.0) => {
            Err(SimError::Config(
                "plant friction: the regularization velocity must be finite and positive",
            ))
        }
        _ => Ok(()),
    }
}

/// Runs a continuous-time controller from (q0, q̇0) at t = 0 on `plant` (controller with PC
/// parameters, plant with PP).
pub fn run_continuous<M, C, const N: usize, const PP: usize, const PC: usize>(
    plant: &Plant<M, N, PP>,
    controller: &mut C,
    q0: &Vector<N>,
    qd0: &Vector<N>,
    config: &SimConfig<N>,
) -> Result<Run<N, PC>, SimError>
where
    M: Manipulator<N, PP>,
    C: ContinuousController<N, PC> + ?Sized,
{
    let steps = check(config)?;
    check_plant(plant)?;
    let task = config.task.as_ref();
    let dim = 2 * N + controller.state_len();
    let mut y = std::vec![0.0; dim];
    y[..N].copy_from_slice(q0.as_slice());
    y[N..2 * N].copy_from_slice(qd0.as_slice());
    controller.initial_state(0.0, q0, qd0, &mut y[2 * N..]);
    let mut integrator = DormandPrince::new(config.tolerances, dim).with_min_step(config.min_step);
    let mut rng = Rng::new(config.noise.map_or(0, |n| n.seed));
    let mut scratch = std::vec![0.0; dim];
    let mut records = Vec::with_capacity(steps + 1);
    let limit = config.torque_limit;
    let change = plant.change.map(|c| c.0);
    let mut active = plant.lambda_from(0.0);
    for k in 0..=steps {
        let t = k as f64 * config.dt_out;
        let (nq, nqd) = draw::<N>(&mut rng, config.noise.as_ref());
        let q = Vector::<N>::from_column_slice(&y[..N]);
        let qd = Vector::<N>::from_column_slice(&y[N..2 * N]);
        let out = controller.evaluate(
            t,
            &(q + nq),
            &(qd + nqd),
            &y[2 * N..],
            &mut scratch[2 * N..],
        );
        records.push(Record {
            t,
            q,
            qd,
            q_desired: out.q_desired,
            z: task_coordinates(task, &plant.model, &q),
            r: task_coordinates(task, &plant.model, &out.q_desired),
            lambda_hat: out.lambda_hat,
            torque: clamp_torque(&out.torque, limit.as_ref()),
            status: out.status,
        });
        if k == steps {
            break;
        }
        let t_next = (k + 1) as f64 * config.dt_out;
        let (bounds, count) = segments(t, t_next, change);
        for s in 0..count {
            let lambda = plant.lambda_from(bounds[s]);
            // The right-hand side changes with a new noise draw or new plant parameters.
            if config.noise.is_some() || lambda != active {
                integrator.invalidate();
                active = lambda;
            }
            let rhs = |tt: f64, yy: &[f64], dy: &mut [f64]| {
                let q = Vector::<N>::from_column_slice(&yy[..N]);
                let qd = Vector::<N>::from_column_slice(&yy[N..2 * N]);
                let out =
                    controller.evaluate(tt, &(q + nq), &(qd + nqd), &yy[2 * N..], &mut dy[2 * N..]);
                let tau = clamp_torque(&out.torque, limit.as_ref());
                let qdd = plant.acceleration(&q, &qd, &tau, &lambda);
                dy[..N].copy_from_slice(qd.as_slice());
                dy[N..2 * N].copy_from_slice(qdd.as_slice());
            };
            integrator
                .integrate(rhs, bounds[s], bounds[s + 1], &mut y)
                .map_err(SimError::Integrator)?;
        }
    }
    Ok(Run {
        records,
        stats: integrator.stats(),
        stopped_at: None,
    })
}

/// Runs a sampled-data controller from (q0, q̇0) at t = 0: at each t_k = k·h the controller sees
/// the (noisy) measurement and its torque is held over [t_k, t_k + h).
pub fn run_sampled<M, C, const N: usize, const PP: usize, const PC: usize>(
    plant: &Plant<M, N, PP>,
    controller: &mut C,
    q0: &Vector<N>,
    qd0: &Vector<N>,
    config: &SimConfig<N>,
) -> Result<Run<N, PC>, SimError>
where
    M: Manipulator<N, PP>,
    C: SampledController<N, PC> + ?Sized,
{
    check(config)?;
    check_plant(plant)?;
    let task = config.task.as_ref();
    let h = controller.period();
    if !(h.is_finite() && h > 0.0) {
        return Err(SimError::Config(
            "sample period must be finite and positive",
        ));
    }
    let samples = (config.t_end / h).round() as usize;
    let every = (config.dt_out / h).round().max(1.0) as usize;
    let mut y = std::vec![0.0; 2 * N];
    y[..N].copy_from_slice(q0.as_slice());
    y[N..].copy_from_slice(qd0.as_slice());
    let mut integrator =
        DormandPrince::new(config.tolerances, 2 * N).with_min_step(config.min_step);
    let mut rng = Rng::new(config.noise.map_or(0, |n| n.seed));
    let mut records = Vec::with_capacity(samples / every + 1);
    let change = plant.change.map(|c| c.0);
    let mut differenced = Differenced::new(config.velocity, h);
    let mut stopped_at = None;
    for k in 0..=samples {
        let t = k as f64 * h;
        let q = Vector::<N>::from_column_slice(&y[..N]);
        let qd = Vector::<N>::from_column_slice(&y[N..]);
        let (q_meas, qd_meas) = match &mut differenced {
            Some(d) => {
                let q_meas = q + draw_q::<N>(&mut rng, config.noise.as_ref());
                (q_meas, d.next(&q_meas))
            }
            None => {
                let (nq, nqd) = draw::<N>(&mut rng, config.noise.as_ref());
                (q + nq, qd + nqd)
            }
        };
        if k == 0 {
            controller.reset(0.0, &q_meas, &qd_meas);
        }
        let out = controller.step(t, &q_meas, &qd_meas);
        let tau = clamp_torque(&out.torque, config.torque_limit.as_ref());
        if k % every == 0 {
            records.push(Record {
                t,
                q,
                qd,
                q_desired: out.q_desired,
                z: task_coordinates(task, &plant.model, &q),
                r: task_coordinates(task, &plant.model, &out.q_desired),
                lambda_hat: out.lambda_hat,
                torque: tau,
                status: out.status,
            });
        }
        if k == samples {
            break;
        }
        if let Some(limit) = config.max_speed
            && (qd.iter().any(|x| !x.is_finite()) || qd.amax() >= limit)
        {
            stopped_at = Some(t);
            break;
        }
        let (bounds, count) = segments(t, (k + 1) as f64 * h, change);
        for s in 0..count {
            let lambda = plant.lambda_from(bounds[s]);
            integrator.invalidate();
            let rhs = |_t: f64, yy: &[f64], dy: &mut [f64]| {
                let q = Vector::<N>::from_column_slice(&yy[..N]);
                let qd = Vector::<N>::from_column_slice(&yy[N..]);
                let qdd = plant.acceleration(&q, &qd, &tau, &lambda);
                dy[..N].copy_from_slice(qd.as_slice());
                dy[N..].copy_from_slice(qdd.as_slice());
            };
            integrator
                .integrate(rhs, bounds[s], bounds[s + 1], &mut y)
                .map_err(SimError::Integrator)?;
        }
    }
    Ok(Run {
        records,
        stats: integrator.stats(),
        stopped_at,
    })
}

/// The differenced-velocity filter of [`Velocity::Differenced`].
struct Differenced<const N: usize> {
    alpha: f64,
    h: f64,
    previous: Option<Vector<N>>,
    estimate: Vector<N>,
}

impl<const N: usize> Differenced<N> {
    fn new(velocity: Velocity, h: f64) -> Option<Self> {
        match velocity {
            Velocity::Measured => None,
            Velocity::Differenced { cutoff_hz } => Some(Self {
                alpha: (-core::f64::consts::TAU * cutoff_hz * h).exp(),
                h,
                previous: None,
                estimate: Vector::zeros(),
            }),
        }
    }

    /// The estimate after the measurement `q`.
    fn next(&mut self, q: &Vector<N>) -> Vector<N> {
        if let Some(previous) = self.previous {
            self.estimate =
                self.estimate * self.alpha + (q - previous) / self.h * (1.0 - self.alpha);
        }
        self.previous = Some(*q);
        self.estimate
    }
}
