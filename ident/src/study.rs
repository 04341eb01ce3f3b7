//! Simulated logs, for studying a design before the robot is there: a trajectory's torques on a
//! model with known parameters, as a sensor would report them.
//!
//! The arm is taken to follow the trajectory exactly (the torques are the inverse dynamics
//! τ = Y(q, q̇, q̈)·λ + known along it), the encoders report q rounded to their resolution, and
//! the torque sensor adds white Gaussian noise. Only t, q and τ are logged, as on most arms, so
//! q̇ and q̈ go through the same filtering and differentiation as a real log.

use crate::Samples;
use crate::estimate::{predict, stack};
use crate::fourier::Fourier;
use crate::log::Log;
use crate::model::Model;
use dynreg::sim::Rng;

/// Sensor noise of a simulated log.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorNoise {
    /// Encoder resolution: q is rounded to a multiple of 2π/2^bits.
    pub encoder_bits: u32,
    /// Torque noise standard deviation of each joint as a fraction of that joint's peak |τ|.
    pub torque_fraction: f64,
    /// Seed of the noise.
    pub seed: u64,
}

/// The exact samples of `trajectory` at `rate` (Hz) over `periods` periods with the torques of
/// `model` at `lambda`.
pub fn exact<M: Model + ?Sized>(
    model: &M,
    lambda: &[f64],
    trajectory: &Fourier,
    rate: f64,
    periods: f64,
) -> Samples {
    let mut samples = trajectory.samples(rate, periods);
    let n = model.dof();
    let tau = predict(&stack(model, &samples), lambda);
    samples.tau = Some(
        (0..samples.len())
            .map(|k| tau.as_slice()[k * n..(k + 1) * n].to_vec())
            .collect(),
    );
    samples
}

/// A log of `samples` as the sensors report it: q quantized, τ with noise; returns the log and
/// the torque noise standard deviation of each joint.
pub fn measured(samples: &Samples, noise: &SensorNoise, file: &str) -> (Log, Vec<f64>) {
    let n = samples.q.first().map_or(0, Vec::len);
    let tau = samples.tau.clone().unwrap_or_default();
    let sigma: Vec<f64> = (0..n)
        .map(|j| noise.torque_fraction * tau.iter().map(|r| r[j].abs()).fold(0.0, f64::max))
        .collect();
    let step = std::f64::consts::TAU / 2f64.powi(noise.encoder_bits as i32);
    let mut rng = Rng::new(noise.seed);
    let q = samples
        .q
        .iter()
        .map(|r| r.iter().map(|x| (x / step).round() * step).collect())
        .collect();
    let tau = tau
        .iter()
        .map(|r| {
            r.iter()
                .zip(&sigma)
                .map(|(x, s)| x + s * rng.normal())
                .collect()
        })
        .collect();
    let log = Log {
        file: file.to_string(),
        lines: (2..samples.len() + 2).collect(),
        t: samples.t.clone(),
        q,
        qd: None,
        qdd: None,
        tau: Some(tau),
        ignored: Vec::new(),
    };
    (log, sigma)
}
