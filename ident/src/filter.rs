//! From a log to samples: zero-phase low-pass filtering, differentiation where q̇ or q̈ are
//! absent, decimation.
//!
//! The low-pass is a Butterworth filter of even order as a cascade of biquads (bilinear
//! transform with pre-warping), run forward and then backward over the signal (zero phase, the
//! magnitude response squared), each end padded with its odd reflection (2x₀ − x_k) and the
//! sections started in their steady state, so a signal that is not zero at its ends does not
//! ring. Derivatives are central differences on the (non-uniform) time grid, one-sided at the
//! ends (those samples are then dropped), taken of the filtered signal: q̇ from q, then q̈ from
//! the filtered q̇.
//!
//! The torques are not filtered by default: least squares treats their noise as independent from
//! sample to sample, which filtering would break (the standard deviations would come out too
//! small). The positions are filtered only to differentiate them, with a cutoff far above the
//! excitation's harmonics, so the filter does not change the motion the torques answer.

use crate::log::Log;
use crate::{IdentError, Samples};

/// How a log becomes samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preprocess {
    /// Low-pass cutoff (Hz) for the signals that are filtered; `None` filters nothing.
    pub cutoff: Option<f64>,
    /// Order of the Butterworth filter (even, ≥ 2); the zero-phase result has twice this order.
    pub order: usize,
    /// Keep every `decimate`-th sample after filtering and differentiating.
    pub decimate: usize,
    /// Low-pass the torques as well.
    pub filter_torque: bool,
}

impl Default for Preprocess {
    fn default() -> Self {
        Preprocess {
            cutoff: Some(5.0),
            order: 4,
            decimate: 1,
            filter_torque: false,
        }
    }
}

/// One biquad in transposed direct form II, normalized (a0 = 1).
#[derive(Clone, Copy, Debug)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    fn run(&self, x: &mut [f64]) {
        let Some(&x0) = x.first() else { return };
        // Steady state for a constant input x0 (DC gain 1).
        let mut z2 = (self.b[2] - self.a[1]) * x0;
        let mut z1 = (1.0 - self.b[0]) * x0;
        for v in x.iter_mut() {
            let input = *v;
            let y = self.b[0] * input + z1;
            z1 = self.b[1] * input - self.a[0] * y + z2;
            z2 = self.b[2] * input - self.a[1] * y;
            *v = y;
        }
    }
}

/// The biquad sections of a Butterworth low-pass of `order` (even) at `cutoff`/`rate`.
fn butterworth(order: usize, cutoff: f64, rate: f64) -> Vec<Biquad> {
    let w0 = std::f64::consts::TAU * cutoff / rate;
    let (s, c) = w0.sin_cos();
    (1..=order / 2)
        .map(|k| {
            let theta = std::f64::consts::PI * (2 * k - 1) as f64 / (2 * order) as f64;
            let q = 1.0 / (2.0 * theta.cos());
            let alpha = s / (2.0 * q);
            let a0 = 1.0 + alpha;
            let b0 = (1.0 - c) / 2.0 / a0;
            Biquad {
                b: [b0, 2.0 * b0, b0],
                a: [-2.0 * c / a0, (1.0 - alpha) / a0],
            }
        })
        .collect()
}

/// The zero-phase low-pass of `x` sampled at `rate` (Hz).
pub fn filtfilt(x: &[f64], cutoff: f64, rate: f64, order: usize) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let sections = butterworth(order, cutoff, rate);
    // Pad by a few time constants of the slowest pole, at most the signal length.
    let pad = ((3.0 * rate / cutoff) as usize).clamp(1, n - 1);
    let mut y = Vec::with_capacity(n + 2 * pad);
    y.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
    y.extend_from_slice(x);
    y.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
    for _ in 0..2 {
        for s in &sections {
            s.run(&mut y);
        }
        y.reverse();
    }
    y[pad..pad + n].to_vec()
}

/// dx/dt on the grid `t`: central differences inside (second order on a non-uniform grid),
/// one-sided at the ends.
pub fn differentiate(t: &[f64], x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![0.0; n];
    }
    let mut d = vec![0.0; n];
    d[0] = (x[1] - x[0]) / (t[1] - t[0]);
    d[n - 1] = (x[n - 1] - x[n - 2]) / (t[n - 1] - t[n - 2]);
    for i in 1..n - 1 {
        let (hm, hp) = (t[i] - t[i - 1], t[i + 1] - t[i]);
        d[i] = (hm * hm * x[i + 1] - hp * hp * x[i - 1] + (hp * hp - hm * hm) * x[i])
            / (hm * hp * (hm + hp));
    }
    d
}

fn column(rows: &[Vec<f64>], j: usize) -> Vec<f64> {
    rows.iter().map(|r| r[j]).collect()
}

fn set_column(rows: &mut [Vec<f64>], j: usize, values: &[f64]) {
    for (r, v) in rows.iter_mut().zip(values) {
        r[j] = *v;
    }
}

/// The sample rate of `log`, refused (naming the line) when the spacing varies by more than 1 %
/// (filtering needs a constant rate).
fn uniform_rate(log: &Log) -> Result<f64, IdentError> {
    let n = log.len();
    if n < 2 {
        return Err(IdentError::new(format!(
            "{}: one sample cannot be filtered or differentiated",
            log.file
        )));
    }
    let mean = (log.t[n - 1] - log.t[0]) / (n - 1) as f64;
    for k in 1..n {
        let dt = log.t[k] - log.t[k - 1];
        if (dt - mean).abs() > 0.01 * mean {
            return Err(IdentError::new(format!(
                "{}:{}: column `t`: step {dt} s differs from the mean step {mean} s by more than \
                 1 %; filtering needs a constant sample rate (resample the log, or give no cutoff)",
                log.file, log.lines[k]
            )));
        }
    }
    Ok(1.0 / mean)
}

/// The samples of `log`: filtered, with q̇ and q̈ differentiated where absent, decimated.
pub fn prepare(log: &Log, config: &Preprocess) -> Result<Samples, IdentError> {
    let n = log.q.first().map_or(0, Vec::len);
    if config.order < 2 || config.order % 2 == 1 {
        return Err(IdentError::new(format!(
            "filter order {} is not an even number ≥ 2",
            config.order
        )));
    }
    if config.decimate == 0 {
        return Err(IdentError::new(
            "decimation must keep every k-th sample, k ≥ 1",
        ));
    }
    let lowpass = match config.cutoff {
        Some(fc) => {
            let rate = uniform_rate(log)?;
            if !(fc > 0.0 && fc < 0.5 * rate) {
                return Err(IdentError::new(format!(
                    "{}: cutoff {fc} Hz must be positive and below half the sample rate \
                     ({} Hz)",
                    log.file,
                    0.5 * rate
                )));
            }
            Some((fc, rate))
        }
        None => None,
    };
    let smooth = |x: Vec<f64>| match lowpass {
        Some((fc, rate)) => filtfilt(&x, fc, rate, config.order),
        None => x,
    };
    let mut q = log.q.clone();
    let mut qd = log
        .qd
        .clone()
        .unwrap_or_else(|| vec![vec![0.0; n]; log.len()]);
    let mut qdd = log
        .qdd
        .clone()
        .unwrap_or_else(|| vec![vec![0.0; n]; log.len()]);
    for j in 0..n {
        let qf = smooth(column(&log.q, j));
        set_column(&mut q, j, &qf);
        let vf = match &log.qd {
            Some(v) => smooth(column(v, j)),
            None => differentiate(&log.t, &qf),
        };
        set_column(&mut qd, j, &vf);
        let af = match &log.qdd {
            Some(a) => smooth(column(a, j)),
            None => differentiate(&log.t, &vf),
        };
        set_column(&mut qdd, j, &af);
    }
    let tau = log.tau.as_ref().map(|tau| {
        let mut out = tau.clone();
        if config.filter_torque {
            for j in 0..n {
                set_column(&mut out, j, &smooth(column(tau, j)));
            }
        }
        out
    });
    // One-sided differences at the ends are first order: drop those samples.
    let trim = usize::from(log.qd.is_none()) + usize::from(log.qdd.is_none());
    let keep = trim..log.len().saturating_sub(trim).max(trim);
    let samples = Samples {
        t: log.t[keep.clone()].to_vec(),
        q: q[keep.clone()].to_vec(),
        qd: qd[keep.clone()].to_vec(),
        qdd: qdd[keep.clone()].to_vec(),
        tau: tau.map(|t| t[keep].to_vec()),
    };
    Ok(samples.decimated(config.decimate))
}
