//! Finite Fourier series per joint (Swevers et al. 1997), periodic, starting and ending at rest.
//!
//! With ω_l = 2π·l·f₀ (f₀ the base frequency, l = 1…H):
//!
//! q̇ⱼ(t) = Σ_l aⱼₗ cos(ω_l t) + bⱼₗ sin(ω_l t),
//! qⱼ(t) = q₀ⱼ + Σ_l (aⱼₗ sin(ω_l t) − bⱼₗ cos(ω_l t))/ω_l,
//! q̈ⱼ(t) = Σ_l ω_l (bⱼₗ cos(ω_l t) − aⱼₗ sin(ω_l t)).
//!
//! q₀ⱼ is the mean position. Rest at t = 0 (and so at every multiple of the period 1/f₀):
//! Σ_l aⱼₗ = 0 (q̇ = 0) and Σ_l l·bⱼₗ = 0 (q̈ = 0); [`Fourier::from_free`] builds the first
//! harmonic from the others so that both hold exactly.

use crate::{IdentError, Samples};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// One joint's limits, from the URDF `<limit>` (and an optional torque limit).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lowest position (rad or m); −∞ for a joint without position limits.
    pub lower: f64,
    /// Highest position; +∞ for a joint without position limits.
    pub upper: f64,
    /// Largest |q̇|.
    pub velocity: f64,
    /// Largest |τ|, when the design must respect it.
    pub effort: Option<f64>,
}

impl JointLimits {
    /// Whether the joint has a finite position range.
    pub fn bounded(&self) -> bool {
        self.lower.is_finite() && self.upper.is_finite()
    }
}

/// The limits of every moving joint of a URDF model, in its joint order; `effort` is taken from
/// the URDF when `with_effort`. A joint without `<limit>`, or with no positive velocity limit, is
/// an error naming it; a joint whose lower limit is not below its upper one (a continuous joint)
/// has no position limits.
pub fn limits_from_urdf(
    model: &dynreg_codegen::model::Model,
    with_effort: bool,
) -> Result<Vec<JointLimits>, IdentError> {
    model
        .dofs
        .iter()
        .map(|&j| {
            let joint = &model.joints[j];
            let limit = joint.limit.as_ref().ok_or_else(|| {
                IdentError::new(format!(
                    "{}: joint `{}` has no <limit>: the excitation needs its velocity limit",
                    model.source, joint.name
                ))
            })?;
            if !(limit.velocity > 0.0 && limit.velocity.is_finite()) {
                return Err(IdentError::new(format!(
                    "{}: joint `{}`: <limit velocity> is {}, not a positive number",
                    model.source, joint.name, limit.velocity
                )));
            }
            let effort = if with_effort {
                if !(limit.effort > 0.0 && limit.effort.is_finite()) {
                    return Err(IdentError::new(format!(
                        "{}: joint `{}`: <limit effort> is {}, not a positive number",
                        model.source, joint.name, limit.effort
                    )));
                }
                Some(limit.effort)
            } else {
                None
            };
            let (lower, upper) = if limit.lower < limit.upper {
                (limit.lower, limit.upper)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            };
            Ok(JointLimits {
                lower,
                upper,
                velocity: limit.velocity,
                effort,
            })
        })
        .collect()
}

/// A finite Fourier series per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fourier {
    /// Base frequency f₀ (Hz); the period is 1/f₀.
    pub base_frequency: f64,
    /// Mean position q₀ⱼ of each joint.
    pub offset: Vec<f64>,
    /// aⱼₗ: joint j, harmonic l + 1 (cosine coefficients of q̇).
    pub a: Vec<Vec<f64>>,
    /// bⱼₗ: joint j, harmonic l + 1 (sine coefficients of q̇).
    pub b: Vec<Vec<f64>>,
}

impl Fourier {
    /// The series of the free coefficients `a[j][l]`, `b[j][l]` of harmonics 2…H (first index of
    /// each row is harmonic 2), the first harmonic chosen so that the trajectory starts at rest.
    pub fn from_free(
        base_frequency: f64,
        offset: Vec<f64>,
        free_a: &[Vec<f64>],
        free_b: &[Vec<f64>],
    ) -> Fourier {
        let complete = |free: &[f64], weight: &dyn Fn(usize) -> f64| {
            let first = -free
                .iter()
                .enumerate()
                .map(|(i, c)| weight(i + 2) * c)
                .sum::<f64>();
            std::iter::once(first)
                .chain(free.iter().copied())
                .collect::<Vec<f64>>()
        };
        Fourier {
            base_frequency,
            offset,
            a: free_a.iter().map(|f| complete(f, &|_| 1.0)).collect(),
            b: free_b.iter().map(|f| complete(f, &|l| l as f64)).collect(),
        }
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.offset.len()
    }

    /// Number of harmonics H.
    pub fn harmonics(&self) -> usize {
        self.a.first().map_or(0, Vec::len)
    }

    /// The period 1/f₀ (s).
    pub fn period(&self) -> f64 {
        1.0 / self.base_frequency
    }

    /// Deviation from the mean position, velocity and acceleration of joint `j` at `t`.
    pub fn joint(&self, j: usize, t: f64) -> (f64, f64, f64) {
        let (mut q, mut qd, mut qdd) = (0.0, 0.0, 0.0);
        for l in 0..self.a[j].len() {
            let w = TAU * self.base_frequency * (l + 1) as f64;
            let (s, c) = (w * t).sin_cos();
            let (a, b) = (self.a[j][l], self.b[j][l]);
            q += (a * s - b * c) / w;
            qd += a * c + b * s;
            qdd += w * (b * c - a * s);
        }
        (q, qd, qdd)
    }

    /// q, q̇, q̈ at `t`.
    pub fn state(&self, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.dof();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let (d, v, a) = self.joint(j, t);
            q[j] = self.offset[j] + d;
            qd[j] = v;
            qdd[j] = a;
        }
        (q, qd, qdd)
    }

    /// Samples at `rate` (Hz) over `periods` periods, t = 0 to the end inclusive (both at rest).
    pub fn samples(&self, rate: f64, periods: f64) -> Samples {
        let count = (periods * self.period() * rate).round() as usize;
        let mut out = Samples::default();
        for k in 0..=count {
            let t = k as f64 / rate;
            let (q, qd, qdd) = self.state(t);
            out.t.push(t);
            out.q.push(q);
            out.qd.push(qd);
            out.qdd.push(qdd);
        }
        out
    }

    /// Every coefficient of joint `j` multiplied by `factor` (the offset kept): the trajectory's
    /// deviation, velocity and acceleration all scale by it, and it still starts at rest.
    pub fn scale_joint(&mut self, j: usize, factor: f64) {
        for c in self.a[j].iter_mut().chain(self.b[j].iter_mut()) {
            *c *= factor;
        }
    }

    /// The largest excursions of joint `j` over one period on a grid of `points`: (max of the
    /// deviation, max of −deviation, max |q̇|).
    pub fn extremes(&self, j: usize, points: usize) -> (f64, f64, f64) {
        let (mut up, mut down, mut speed) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..points {
            let t = self.period() * k as f64 / points as f64;
            let (d, v, _) = self.joint(j, t);
            up = up.max(d);
            down = down.max(-d);
            speed = speed.max(v.abs());
        }
        (up, down, speed)
    }
}
