//! Monte-Carlo robustness sweep: random parameter errors and initial states, all cores.

use super::laws::{Law, Tuning};
use super::profile;
use super::run::{self, Case, Measurement, Metrics, Motion, Sampling, Trajectory};
use dynreg::sim::{Plant, Rng};
use dynreg::{Manipulator, Vector};
use rayon::prelude::*;

/// Settings of a sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepSettings {
    /// Runs per law.
    pub runs: usize,
    /// Run length (s).
    pub duration: f64,
    /// λ̂(0)ᵢ = λᵢ(1 + uᵢ), uᵢ uniform in ±this.
    pub parameter_error: f64,
    /// q(0) = q_d(0) + uniform in ±this (rad) per joint.
    pub initial_error: f64,
    /// Bounded: all finite and max ‖q − q_d‖ below this (rad).
    pub bound: f64,
    /// Converged: RMS ‖q − q_d‖ over the last quarter below this (rad).
    pub tolerance: f64,
    /// Seed of the first run.
    pub seed: u64,
}

impl Default for SweepSettings {
    fn default() -> Self {
        Self {
            runs: 40,
            duration: 10.0,
            parameter_error: 0.3,
            initial_error: 0.2,
            bound: 1.0,
            tolerance: 1e-3,
            seed: 7,
        }
    }
}

/// The outcome for one law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepOutcome {
    /// The law.
    pub law: Law,
    /// Runs made.
    pub runs: usize,
    /// Runs that stayed bounded (and finite).
    pub bounded: usize,
    /// Runs that converged.
    pub converged: usize,
    /// Median final RMS joint error over the bounded runs (rad).
    pub median_final_error: f64,
}

/// Uniform in [−1, 1).
fn symmetric(rng: &mut Rng) -> f64 {
    2.0 * rng.uniform() - 1.0
}

/// The case of run `index`: nominal plant, perturbed estimate and initial state.
pub fn sweep_case<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    settings: &SweepSettings,
    index: usize,
) -> Case<N, P> {
    let mut rng = Rng::new(settings.seed.wrapping_add(index as u64 * 0x9E37_79B9));
    let truth = model.nominal();
    let lambda_hat0 = truth.map(|x| x * (1.0 + settings.parameter_error * symmetric(&mut rng)));
    let trajectory = Trajectory::exciting(profile::home::<M, N, P>(), 0.3);
    let q0 = trajectory.sample(0.0).q
        + Vector::<N>::from_fn(|_, _| settings.initial_error * symmetric(&mut rng));
    Case {
        name: format!("sweep {index}"),
        duration: settings.duration,
        motion: Motion::Joint(trajectory),
        q0,
        lambda_hat0,
        lambda_final: Some(truth),
        sampling: Sampling::Period(1e-3),
        measurement: Measurement::EXACT,
        torque_limit: None,
    }
}

/// Runs `settings.runs` perturbed cases per law on `model`.
pub fn sweep<M, const N: usize, const P: usize>(
    model: &M,
    laws: &[Law],
    tuning: &Tuning,
    settings: &SweepSettings,
) -> Vec<SweepOutcome>
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let jobs: Vec<(Law, usize)> = laws
        .iter()
        .flat_map(|&l| (0..settings.runs).map(move |i| (l, i)))
        .collect();
    let results: Vec<(Law, Option<Metrics>)> = jobs
        .par_iter()
        .map(|&(law, i)| {
            let case = sweep_case(model, settings, i);
            let plant = Plant::new(model.clone(), model.nominal());
            let metrics = run::run_law(law, model, &plant, &case, tuning, false)
                .ok()
                .map(|t| Metrics::of(&t, case.lambda_final.as_ref()));
            (law, metrics)
        })
        .collect();
    laws.iter()
        .map(|&law| {
            let mine: Vec<&Option<Metrics>> = results
                .iter()
                .filter(|(l, _)| *l == law)
                .map(|(_, m)| m)
                .collect();
            let bounded: Vec<&Metrics> = mine
                .iter()
                .filter_map(|m| m.as_ref())
                .filter(|m| m.finite && m.diverged_at.is_none() && m.joint_max < settings.bound)
                .collect();
            let mut finals: Vec<f64> = bounded.iter().map(|m| m.final_joint_rms).collect();
            finals.sort_by(f64::total_cmp);
            SweepOutcome {
                law,
                runs: mine.len(),
                bounded: bounded.len(),
                converged: finals.iter().filter(|&&e| e < settings.tolerance).count(),
                median_final_error: finals.get(finals.len() / 2).copied().unwrap_or(f64::NAN),
            }
        })
        .collect()
}
