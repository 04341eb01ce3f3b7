//! Adaptive Dormand–Prince 5(4) with error control on the 5th-order solution (local
//! extrapolation), first-same-as-last, and steps that end exactly at the requested time (no
//! dense output).

use std::vec::Vec;

/// Tolerances and step limits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Largest step (s).
    pub max_step: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            atol: 1e-10,
            max_step: 0.01,
        }
    }
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub evaluations: usize,
}

/// Why an integration stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum IntegratorError {
    /// The step size fell below the resolution of t.
    StepTooSmall {
        /// Where it happened.
        t: f64,
    },
    /// The state became NaN or infinite.
    NotFinite {
        /// Where it happened.
        t: f64,
    },
}

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error weights: 5th-order minus embedded 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// The integrator with its work buffers; `step` carries the step size from one call to the next.
#[derive(Debug)]
pub struct DormandPrince {
    tolerances: Tolerances,
    step: f64,
    k: [Vec<f64>; 7],
    stage: Vec<f64>,
    next: Vec<f64>,
    /// Whether k[0] holds f(t, y) for the current (t, y).
    fsal_valid: bool,
    stats: Stats,
    min_step: f64,
}

impl DormandPrince {
    /// An integrator for states of `dim` reals.
    pub fn new(tolerances: Tolerances, dim: usize) -> Self {
        let v = || std::vec![0.0; dim];
        Self {
            tolerances,
            step: 0.0,
            k: [v(), v(), v(), v(), v(), v(), v()],
            stage: v(),
            next: v(),
            fsal_valid: false,
            stats: Stats::default(),
            min_step: 0.0,
        }
    }

    /// Fails with [`IntegratorError::StepTooSmall`] when the error control asks for a step
    /// shorter than `min_step` (s) instead of crawling on (a closed loop that became singular or
    /// discontinuous). Default 0: only the resolution of t limits the step.
    pub fn with_min_step(mut self, min_step: f64) -> Self {
        self.min_step = min_step;
        self
    }

    /// Counters so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Forgets f(t, y) from the previous call (call when the right-hand side changed, e.g. a held
    /// torque or a plant parameter jumped).
    pub fn invalidate(&mut self) {
        self.fsal_valid = false;
    }

    /// Advances `y` from `t0` to exactly `t1` (> t0).
    pub fn integrate<F>(
        &mut self,
        mut f: F,
        t0: f64,
        t1: f64,
        y: &mut [f64],
    ) -> Result<(), IntegratorError>
    where
        F: FnMut(f64, &[f64], &mut [f64]),
    {
        let n = y.len();
        let tol = self.tolerances;
        let mut t = t0;
        if !self.fsal_valid {
            f(t, y, &mut self.k[0]);
            self.stats.evaluations += 1;
            self.fsal_valid = true;
        }
        if self.step <= 0.0 {
            self.step = initial_step(y, &self.k[0], tol).min(tol.max_step);
        }
        while t < t1 {
            let remaining = t1 - t;
            let mut h = self.step.min(tol.max_step);
            let last = h >= remaining * (1.0 - 1e-12);
            if last {
                h = remaining;
            }
            if h <= 4.0 * f64::EPSILON * t.abs().max(1.0) || (h < self.min_step && !last) {
                return Err(IntegratorError::StepTooSmall { t });
            }
            let stages: [(f64, &[f64]); 5] = [
                (C2, &[A21]),
                (C3, &[A31, A32]),
                (C4, &[A41, A42, A43]),
                (C5, &[A51, A52, A53, A54]),
                (1.0, &[A61, A62, A63, A64, A65]),
            ];
            for (s, (c, a)) in stages.iter().enumerate() {
                let k = &self.k;
                for (i, (stage, yi)) in self.stage.iter_mut().zip(y.iter()).enumerate() {
                    let acc: f64 = a.iter().zip(k.iter()).map(|(aj, kj)| aj * kj[i]).sum();
                    *stage = yi + h * acc;
                }
                f(t + c * h, &self.stage, &mut self.k[s + 1]);
            }
            let k = &self.k;
            for (i, (next, yi)) in self.next.iter_mut().zip(y.iter()).enumerate() {
                *next = yi
                    + h * (B1 * k[0][i]
                        + B3 * k[2][i]
                        + B4 * k[3][i]
                        + B5 * k[4][i]
                        + B6 * k[5][i]);
            }
            let t_new = if last { t1 } else { t + h };
            f(t_new, &self.next, &mut self.k[6]);
            self.stats.evaluations += 6;
            let mut err = 0.0;
            let k = &self.k;
            for (i, (yi, next)) in y.iter().zip(self.next.iter()).enumerate() {
                let e = h
                    * (E1 * k[0][i]
                        + E3 * k[2][i]
                        + E4 * k[3][i]
                        + E5 * k[4][i]
                        + E6 * k[5][i]
                        + E7 * k[6][i]);
                let scale = tol.atol + tol.rtol * yi.abs().max(next.abs());
                err += (e / scale) * (e / scale);
            }
            let err = (err / n.max(1) as f64).sqrt();
            if !err.is_finite() {
                self.stats.rejected += 1;
                self.step = h * 0.1;
                if !self.next.iter().all(|x| x.is_finite()) && h <= 1e-12 {
                    return Err(IntegratorError::NotFinite { t });
                }
                continue;
            }
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                y.copy_from_slice(&self.next);
                self.k.swap(0, 6);
                t = t_new;
                self.stats.accepted += 1;
                // A shortened final step says nothing about the step size the solution allows.
                if !last || h >= self.step {
                    self.step = h * factor;
                }
            } else {
                self.stats.rejected += 1;
                self.step = h * factor.min(1.0);
            }
        }
        Ok(())
    }
}

/// Hairer's starting-step heuristic, first-order part.
fn initial_step(y: &[f64], f0: &[f64], tol: Tolerances) -> f64 {
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for (yi, fi) in y.iter().zip(f0) {
        let s = tol.atol + tol.rtol * yi.abs();
        d0 += (yi / s) * (yi / s);
        d1 += (fi / s) * (fi / s);
    }
    let h = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * (d0 / d1).sqrt()
    };
    h.max(1e-8)
}
