//! The excitation design: a [`Fourier`] trajectory whose stacked base regressor is as well
//! conditioned as the joint limits allow.
//!
//! The decision vector holds, per joint, an offset coordinate u (the mean position is
//! mid + 0.3·range·tanh(u), so it stays in the middle 60 % of the range) and the free coefficients
//! of harmonics 2…H. Every candidate is then scaled per joint to *fill* its limits: the largest
//! factor keeping the position within the range shrunk by `position_margin` at both ends and the
//! speed below (1 − `velocity_margin`)·limit on a grid of 64·H points per period. So every
//! candidate is feasible for positions and velocities by construction, and the optimizer only
//! chooses shapes. Torque limits, when given, add a penalty during the search, and the result is
//! then shrunk uniformly (bisection on one factor) until the nominal model's torques respect them.
//!
//! The cost is the condition number of the stacked regressor with unit columns at `samples`
//! points of one period (or −log det of its Gram matrix), minimized by Nelder–Mead (argmin)
//! from the best of `candidates` random shapes, restarted `restarts` times around the best point
//! with a halving simplex. Random numbers come from one seeded SplitMix64, so a seed gives the
//! same trajectory every time.

use crate::estimate::{scaled_condition, scaled_log_det, stack};
use crate::fourier::{Fourier, JointLimits};
use crate::model::Model;
use crate::{IdentError, Samples};
use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;
use dynreg::sim::Rng;
use std::cell::Cell;

/// What the design minimizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Criterion {
    /// cond(Y) of the stacked regressor with unit columns.
    Condition,
    /// −log det(YᵀY) with unit columns (D-optimality).
    LogDet,
}

/// Settings of the design.
#[derive(Clone, Debug, PartialEq)]
pub struct ExcitationConfig {
    /// Base frequency f₀ (Hz): the period is 1/f₀.
    pub base_frequency: f64,
    /// Number of harmonics H (≥ 2: the first one makes the rest conditions hold).
    pub harmonics: usize,
    /// Points of one period at which the regressor is stacked for the cost.
    pub samples: usize,
    /// Cost evaluations of the search in all (the random candidates included).
    pub evaluations: usize,
    /// Random shapes tried before the search starts from the best.
    pub candidates: usize,
    /// Nelder–Mead restarts (each with half the previous simplex size).
    pub restarts: usize,
    /// Seed of the random numbers.
    pub seed: u64,
    /// What to minimize.
    pub criterion: Criterion,
    /// Fraction of each position range kept free at both ends.
    pub position_margin: f64,
    /// Fraction of each velocity limit kept free.
    pub velocity_margin: f64,
}

impl Default for ExcitationConfig {
    fn default() -> Self {
        ExcitationConfig {
            base_frequency: 0.1,
            harmonics: 5,
            samples: 120,
            evaluations: 4000,
            candidates: 40,
            restarts: 4,
            seed: 1,
            criterion: Criterion::Condition,
            position_margin: 0.05,
            velocity_margin: 0.1,
        }
    }
}

/// A designed excitation.
#[derive(Clone, Debug)]
pub struct Excitation {
    /// The trajectory.
    pub trajectory: Fourier,
    /// Scaled condition number of the starting point (the best random shape).
    pub condition_initial: f64,
    /// Scaled condition number of the result.
    pub condition: f64,
    /// Cost evaluations used.
    pub evaluations: usize,
    /// The uniform factor applied at the end for the torque limits (1 when none bind).
    pub torque_scale: f64,
}

/// The design problem: model, limits, settings.
struct Design<'a, M: Model + ?Sized> {
    model: &'a M,
    limits: &'a [JointLimits],
    config: &'a ExcitationConfig,
    nominal: Vec<f64>,
    count: Cell<usize>,
    progress: &'a dyn Fn(usize),
}

impl<M: Model + ?Sized> Design<'_, M> {
    fn dim(&self) -> usize {
        self.model.dof() * (2 * self.config.harmonics - 1)
    }

    /// The filled trajectory of a decision vector.
    fn trajectory(&self, x: &[f64]) -> Fourier {
        let mut f = self.trajectory_unfilled(x);
        fill(&mut f, self.limits, self.config);
        f
    }

    /// The trajectory of a decision vector before it is scaled to the limits.
    fn trajectory_unfilled(&self, x: &[f64]) -> Fourier {
        let n = self.model.dof();
        let h = self.config.harmonics;
        let per = 2 * h - 1;
        let mut offset = vec![0.0; n];
        let mut free_a = vec![vec![0.0; h - 1]; n];
        let mut free_b = vec![vec![0.0; h - 1]; n];
        for j in 0..n {
            let v = &x[j * per..(j + 1) * per];
            let lim = &self.limits[j];
            offset[j] = if lim.bounded() {
                0.5 * (lim.lower + lim.upper) + 0.3 * (lim.upper - lim.lower) * v[0].tanh()
            } else {
                v[0]
            };
            free_a[j].copy_from_slice(&v[1..h]);
            free_b[j].copy_from_slice(&v[h..per]);
        }
        Fourier::from_free(self.config.base_frequency, offset, &free_a, &free_b)
    }

    fn stacked_samples(&self, f: &Fourier) -> Samples {
        let rate = self.config.samples as f64 / f.period();
        let mut s = f.samples(rate, 1.0);
        // The last sample repeats the first (periodic).
        s.t.pop();
        s.q.pop();
        s.qd.pop();
        s.qdd.pop();
        s
    }

    /// Cost and the largest torque ratio |τ|/limit (0 without limits).
    fn evaluate(&self, f: &Fourier) -> (f64, f64) {
        let samples = self.stacked_samples(f);
        let st = stack(self.model, &samples);
        let cost = match self.config.criterion {
            Criterion::Condition => scaled_condition(&st.regressor),
            Criterion::LogDet => -scaled_log_det(&st.regressor),
        };
        let ratio = torque_ratio(&st, &self.nominal, self.limits);
        (cost, ratio)
    }

    fn penalized(&self, x: &[f64]) -> f64 {
        let c = self.count.get() + 1;
        self.count.set(c);
        (self.progress)(c);
        let (cost, ratio) = self.evaluate(&self.trajectory(x));
        let cost = if cost.is_finite() { cost } else { 1e12 };
        cost + cost.abs().max(1.0) * 10.0 * (ratio - 1.0).max(0.0)
    }
}

/// The largest |τⱼ|/limitⱼ of the nominal model along stacked samples (0 without limits).
fn torque_ratio(st: &crate::estimate::Stacked, nominal: &[f64], limits: &[JointLimits]) -> f64 {
    if limits.iter().all(|l| l.effort.is_none()) {
        return 0.0;
    }
    let tau = crate::estimate::predict(st, nominal);
    let n = st.dof;
    tau.iter()
        .enumerate()
        .filter_map(|(r, t)| limits[r % n].effort.map(|e| t.abs() / e))
        .fold(0.0, f64::max)
}

/// Scales every joint of `f` so that it fills its position and velocity limits.
pub fn fill(f: &mut Fourier, limits: &[JointLimits], config: &ExcitationConfig) {
    let points = 64 * f.harmonics().max(1);
    for (j, lim) in limits.iter().enumerate() {
        let (up, down, speed) = f.extremes(j, points);
        let mut factor = f64::INFINITY;
        if lim.bounded() {
            let margin = config.position_margin * (lim.upper - lim.lower);
            let (lo, hi) = (lim.lower + margin, lim.upper - margin);
            let q0 = f.offset[j];
            if up > 0.0 {
                factor = factor.min((hi - q0) / up);
            }
            if down > 0.0 {
                factor = factor.min((q0 - lo) / down);
            }
        }
        if speed > 0.0 {
            factor = factor.min((1.0 - config.velocity_margin) * lim.velocity / speed);
        }
        if factor.is_finite() && factor > 0.0 {
            f.scale_joint(j, factor);
        }
    }
}

fn check_config(
    model: &(impl Model + ?Sized),
    limits: &[JointLimits],
    config: &ExcitationConfig,
) -> Result<(), IdentError> {
    if limits.len() != model.dof() {
        return Err(IdentError::new(format!(
            "{} joint limits for a model of {} joints",
            limits.len(),
            model.dof()
        )));
    }
    if config.harmonics < 2 {
        return Err(IdentError::new(
            "harmonics must be at least 2 (the first one brings the trajectory to rest)",
        ));
    }
    if !(config.base_frequency > 0.0 && config.base_frequency.is_finite()) {
        return Err(IdentError::new("the base frequency must be positive"));
    }
    if config.samples * model.dof() <= model.num_params() {
        return Err(IdentError::new(format!(
            "{} samples of {} joints cannot determine {} parameters",
            config.samples,
            model.dof(),
            model.num_params()
        )));
    }
    if !(0.0..0.5).contains(&config.position_margin)
        || !(0.0..1.0).contains(&config.velocity_margin)
    {
        return Err(IdentError::new(
            "margins must be in [0, 0.5) (position) and [0, 1) (velocity)",
        ));
    }
    Ok(())
}

fn random_point(rng: &mut Rng, dim: usize) -> Vec<f64> {
    (0..dim).map(|_| rng.normal()).collect()
}

/// A random Fourier trajectory within the same limits (the shape and offsets drawn from `seed`):
/// the baseline the design is measured against. With `uniform`, the drawn coefficients are scaled
/// by one common factor until every joint is within its limits; otherwise each joint is filled
/// to its limits as the design's candidates are.
pub fn random_trajectory<M: Model + ?Sized>(
    model: &M,
    limits: &[JointLimits],
    config: &ExcitationConfig,
    seed: u64,
    uniform: bool,
) -> Result<Fourier, IdentError> {
    check_config(model, limits, config)?;
    let design = Design {
        model,
        limits,
        config,
        nominal: model.nominal(),
        count: Cell::new(0),
        progress: &|_| {},
    };
    let mut rng = Rng::new(seed);
    let x = random_point(&mut rng, design.dim());
    let mut f = design.trajectory(&x);
    if uniform {
        // Undo the per-joint fill: the drawn shape, scaled by one factor until every joint is
        // within its limits.
        let mut raw = design.trajectory_unfilled(&x);
        let mut factor = f64::INFINITY;
        for j in 0..raw.dof() {
            let ratio = joint_amplitude(&f, j) / joint_amplitude(&raw, j);
            if ratio.is_finite() {
                factor = factor.min(ratio);
            }
        }
        for j in 0..raw.dof() {
            raw.scale_joint(j, factor);
        }
        f = raw;
    }
    Ok(f)
}

/// Largest |coefficient| of joint `j`.
fn joint_amplitude(f: &Fourier, j: usize) -> f64 {
    f.a[j]
        .iter()
        .chain(&f.b[j])
        .fold(0.0, |m, c| m.max(c.abs()))
}

/// Scaled condition number of the stacked regressor of `model` at `samples` points of one period
/// of `f`.
pub fn condition_of<M: Model + ?Sized>(model: &M, f: &Fourier, samples: usize) -> f64 {
    let rate = samples as f64 / f.period();
    let mut s = f.samples(rate, 1.0);
    s.t.pop();
    s.q.pop();
    s.qd.pop();
    s.qdd.pop();
    scaled_condition(&stack(model, &s).regressor)
}

/// Designs an excitation for `model` within `limits` (one per joint). `progress` is called with
/// the number of cost evaluations so far (up to `config.evaluations`, a little more at the end).
pub fn design<M: Model + ?Sized>(
    model: &M,
    limits: &[JointLimits],
    config: &ExcitationConfig,
    progress: &dyn Fn(usize),
) -> Result<Excitation, IdentError> {
    check_config(model, limits, config)?;
    let problem = Design {
        model,
        limits,
        config,
        nominal: model.nominal(),
        count: Cell::new(0),
        progress,
    };
    let dim = problem.dim();
    let mut rng = Rng::new(config.seed);
    let mut best = random_point(&mut rng, dim);
    let mut best_cost = problem.penalized(&best);
    for _ in 1..config.candidates.max(1) {
        let x = random_point(&mut rng, dim);
        let c = problem.penalized(&x);
        if c < best_cost {
            best = x;
            best_cost = c;
        }
    }
    let condition_initial = problem.evaluate(&problem.trajectory(&best)).0;
    let restarts = config.restarts.max(1);
    let mut step = 0.5;
    for round in 0..restarts {
        let left = config.evaluations.saturating_sub(problem.count.get());
        let per_round = left / (restarts - round);
        // The simplex costs dim + 1 evaluations, then an iteration costs one to two.
        if per_round <= 2 * (dim + 1) {
            break;
        }
        let mut simplex = vec![best.clone()];
        for k in 0..dim {
            let mut v = best.clone();
            v[k] += step;
            simplex.push(v);
        }
        let solver = NelderMead::new(simplex)
            .with_sd_tolerance(1e-10)
            .map_err(|e| IdentError::new(format!("Nelder–Mead: {e}")))?;
        let iterations = ((per_round - dim - 1) * 2 / 3) as u64;
        let result = Executor::new(&problem, solver)
            .configure(|s| s.max_iters(iterations))
            .run()
            .map_err(|e| IdentError::new(format!("excitation search failed: {e}")))?;
        if let Some(x) = result.state().get_best_param()
            && result.state().get_best_cost() < best_cost
        {
            best = x.clone();
            best_cost = result.state().get_best_cost();
        }
        step *= 0.5;
    }
    let mut trajectory = problem.trajectory(&best);
    let torque_scale = shrink_for_torque(&problem, &mut trajectory)?;
    let condition = problem.evaluate(&trajectory).0;
    Ok(Excitation {
        trajectory,
        condition_initial,
        condition,
        evaluations: problem.count.get(),
        torque_scale,
    })
}

impl<M: Model + ?Sized> CostFunction for &Design<'_, M> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Vec<f64>) -> Result<f64, argmin::core::Error> {
        Ok(self.penalized(x))
    }
}

/// Shrinks every joint's amplitude by one factor until the nominal torques respect the limits
/// (checked at 4× the design's samples); the factor, or an error when even standing still at
/// the offsets exceeds a limit.
fn shrink_for_torque<M: Model + ?Sized>(
    problem: &Design<'_, M>,
    f: &mut Fourier,
) -> Result<f64, IdentError> {
    let ratio_at = |f: &Fourier| {
        let rate = 4.0 * problem.config.samples as f64 / f.period();
        let st = stack(problem.model, &f.samples(rate, 1.0));
        torque_ratio(&st, &problem.nominal, problem.limits)
    };
    if ratio_at(f) <= 1.0 {
        return Ok(1.0);
    }
    let scaled = |k: f64| {
        let mut g = f.clone();
        for j in 0..g.dof() {
            g.scale_joint(j, k);
        }
        g
    };
    if ratio_at(&scaled(0.0)) > 1.0 {
        return Err(IdentError::new(
            "the torque limits are exceeded even at rest at the trajectory's mean position",
        ));
    }
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if ratio_at(&scaled(mid)) <= 1.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    *f = scaled(lo);
    Ok(lo)
}
