//! The normalized parameter update of the gradient laws (Slotine–Li and the composite law),
//! whose adaptation stiffness is bounded for any Γ and any size of the regressor, and the sane
//! bounds of [`Status::out_of_bounds`](crate::control::Status::out_of_bounds).
//!
//! The error system of Slotine–Li is D ṡ = −K_D s + Yλ̃, dλ̃/dt = −ΓYᵀs: near s = 0 a
//! mass-spring system whose stiffness ΓYᵀD⁻¹Y grows with Γ and with Y², and Y grows with
//! q̇r = q̇_d − Λe (Coriolis terms are quadratic in it) during every transient. Forward Euler of
//! dλ̂/dt = −ΓYᵀs ([`Update::Euler`]) then lets the estimate run away within a few samples
//! once ω·h or that stiffness is large (measured in docs/adaptive-control.md).
//!
//! [`Update::Normalized`] replaces s in the update by the normalized sliding error
//!
//! w = (D̂ + YΓYᵀ/ω_a²)⁻¹D̂ s,  λ̂_{k+1} = λ̂_k − hΓYᵀw,
//!
//! with D̂ = D(q; λ_nominal) and the cap ω_a (an N×N Cholesky solve, however large P). Where
//! YΓYᵀ ≪ ω_a²D̂, w ≈ s and the update is the law's own; where Y or Γ is large the torque change
//! it causes per second, YΓYᵀw, stays below ω_a²·D̂s in the D̂-norm: the parameter loop never
//! runs faster than ω_a, however Γ is chosen. The torque law is unchanged; in continuous time the
//! same w replaces s in dλ̂/dt. For the composite law's least squares, G replaces Γ.

use crate::control::law::ConfigError;
use crate::control::robust::ParameterBox;
use crate::control::{self as ctl};
use crate::manipulator::{Manipulator, Matrix, Vector};

/// How a gradient law turns its sliding error s into a parameter update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Update<const P: usize> {
    /// dλ̂/dt = −ΓYᵀs, sampled λ̂_{k+1} = λ̂_k − hΓYᵀs (forward Euler).
    Euler,
    /// s replaced by w = (D̂ + YΓYᵀ/ω_a²)⁻¹D̂s (see the module docs).
    Normalized {
        /// ω_a (rad/s, > 0), e.g.
        /// [`ModelTuning::adaptation_cap`](crate::control::tuning::ModelTuning::adaptation_cap).
        cap: f64,
        /// The λ of D̂ = D(q; λ) (P), e.g. the nominal λ.
        nominal: Vector<P>,
    },
}

impl<const P: usize> Update<P> {
    /// Checks the cap and D̂'s parameters.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Update::Euler => Ok(()),
            Update::Normalized { cap, nominal } => {
                if !(cap.is_finite() && *cap > 0.0) {
                    Err(ConfigError::AdaptationGain)
                } else if !ctl::all_finite(nominal) {
                    Err(ConfigError::InitialEstimate)
                } else {
                    Ok(())
                }
            }
        }
    }

    /// The error the update multiplies by ΓYᵀ at measured q: s itself ([`Update::Euler`]) or the
    /// normalized w; `gain_yt` gives ΓYᵀ (or GYᵀ), computed only when needed. Zero when D̂ does
    /// not factor or w is not finite (the estimate then holds for this sample).
    pub fn sliding_error<M: Manipulator<N, P>, const N: usize>(
        &self,
        model: &M,
        q: &Vector<N>,
        regressor: &Matrix<N, P>,
        gain_yt: impl FnOnce() -> Matrix<P, N>,
        s: &Vector<N>,
    ) -> Vector<N> {
        match self {
            Update::Euler => *s,
            Update::Normalized { cap, nominal } => {
                let mass = model.mass_matrix(q, nominal);
                normalized_sliding_error(&mass, regressor, &gain_yt(), s, *cap)
                    .unwrap_or_else(Vector::zeros)
            }
        }
    }
}

/// ΓYᵀ for a diagonal Γ (P×N).
pub fn diagonal_gain_times_transpose<const N: usize, const P: usize>(
    gamma: &Vector<P>,
    regressor: &Matrix<N, P>,
) -> Matrix<P, N> {
    Matrix::<P, N>::from_fn(|i, j| gamma[i] * regressor[(j, i)])
}

/// w = (D̂ + Y·GYᵀ/ω_a²)⁻¹D̂s with `gain_yt` = GYᵀ (P×N) and ω_a = `cap`; `None` when the N×N
/// system does not factor (D̂ not positive definite) or w is not finite.
pub fn normalized_sliding_error<const N: usize, const P: usize>(
    mass: &Matrix<N, N>,
    regressor: &Matrix<N, P>,
    gain_yt: &Matrix<P, N>,
    s: &Vector<N>,
    cap: f64,
) -> Option<Vector<N>> {
    let system = mass + regressor * gain_yt * (1.0 / (cap * cap));
    let ch = ctl::factor_positive_definite(&system, 0.0)?;
    let w = ch.solve(&(mass * s));
    ctl::all_finite(&w).then_some(w)
}

/// Where an estimate or a torque stops being plausible: a law with these bounds sets
/// [`Status::out_of_bounds`](crate::control::Status::out_of_bounds) when λ̂ leaves the box or
/// |τᵢ| exceeds its limit. The controller keeps running (the caller decides), but a run that
/// looks fine by its status is then one that is fine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SaneBounds<const N: usize, const P: usize> {
    /// λ̂ is flagged outside this box.
    pub parameters: ParameterBox<P>,
    /// |τᵢ| is flagged above this (N).
    pub torque: Vector<N>,
}

impl<const N: usize, const P: usize> SaneBounds<N, P> {
    /// λ̂ within ±`fraction`·|λ_nominal,i| (at least ±`floor`) of the nominal λ, |τᵢ| ≤ `torque`.
    pub fn around(nominal: &Vector<P>, fraction: f64, floor: f64, torque: Vector<N>) -> Self {
        Self {
            parameters: ParameterBox::relative(nominal, fraction, floor),
            torque,
        }
    }

    /// Whether λ̂ or τ is outside the bounds (or not finite).
    pub fn violated(&self, lambda: &Vector<P>, torque: &Vector<N>) -> bool {
        let inside = lambda.iter().all(|x| x.is_finite())
            && (0..P).all(|i| {
                self.parameters.lower[i] <= lambda[i] && lambda[i] <= self.parameters.upper[i]
            })
            && (0..N).all(|i| torque[i].is_finite() && torque[i].abs() <= self.torque[i]);
        !inside
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd() -> Matrix<2, 2> {
        Matrix::<2, 2>::new(2.0, 0.3, 0.3, 0.5)
    }

    fn regressor() -> Matrix<2, 3> {
        Matrix::<2, 3>::new(1.0, -0.4, 2.0, 0.2, 3.0, -1.0)
    }

    /// −hΓYᵀw for a diagonal Γ.
    fn increment(gamma: &Vector<3>, w: &Vector<2>, h: f64) -> Vector<3> {
        diagonal_gain_times_transpose(gamma, &regressor()) * w * -h
    }

    /// Small Γ: the update is Slotine–Li's forward Euler −hΓYᵀs to first order in Γ.
    #[test]
    fn small_gains_give_slotine_li() {
        let gamma = Vector::<3>::new(1e-6, 2e-6, 3e-6);
        let s = Vector::<2>::new(0.3, -0.7);
        let h = 1e-3;
        let gy = diagonal_gain_times_transpose(&gamma, &regressor());
        let w = normalized_sliding_error(&spd(), &regressor(), &gy, &s, 10.0).unwrap();
        let got = increment(&gamma, &w, h);
        let euler = (regressor().transpose() * s).component_mul(&gamma) * -h;
        assert!(
            (got - euler).norm() <= 1e-6 * euler.norm(),
            "{got} vs {euler}"
        );
    }

    /// Huge Γ: the torque change per second stays below ω_a²·‖D̂s‖ (in the D̂⁻¹ norm), where
    /// forward Euler's grows with Γ.
    #[test]
    fn the_torque_rate_is_bounded_for_any_gain() {
        let s = Vector::<2>::new(0.3, -0.7);
        let (h, cap) = (1e-3, 10.0);
        let d = spd();
        let d_inv = d.try_inverse().unwrap();
        let norm = |tau: &Vector<2>| tau.dot(&(d_inv * tau)).sqrt();
        let bound = cap * cap * norm(&(d * s));
        for scale in [1.0, 1e3, 1e6, 1e9] {
            let gamma = Vector::<3>::new(1.0, 2.0, 0.5) * scale;
            let gy = diagonal_gain_times_transpose(&gamma, &regressor());
            let w = normalized_sliding_error(&d, &regressor(), &gy, &s, cap).unwrap();
            let delta = increment(&gamma, &w, h);
            let rate = regressor() * delta / h;
            assert!(norm(&rate) <= bound * (1.0 + 1e-9), "Γ × {scale}: {rate}");
            let euler = regressor() * (regressor().transpose() * s).component_mul(&gamma);
            if scale >= 1e3 {
                assert!(
                    norm(&euler) > 10.0 * bound,
                    "forward Euler is not bounded here"
                );
            }
        }
    }

    #[test]
    fn indefinite_mass_is_refused() {
        let d = Matrix::<2, 2>::new(1.0, 0.0, 0.0, -1.0);
        let s = Vector::<2>::new(0.3, -0.7);
        let gy = diagonal_gain_times_transpose(&Vector::<3>::repeat(1e-9), &regressor());
        assert!(normalized_sliding_error(&d, &regressor(), &gy, &s, 1.0).is_none());
    }
}
