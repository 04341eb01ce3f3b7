//! Gains of the Slotine–Li family derived from the model, so that a user chooses one number, the
//! closed-loop bandwidth ω, instead of Λ, K_D and P adaptation rates.
//!
//! - Λ = ωI and K_D = ω·D(q_home): e and s both decay at ω (a double pole at −ω) about q_home.
//! - Γᵢ = γ·ω² / (P·(dᵢ + ε·max d)), dᵢ = mean over the reference of YᵢᵀD(q_home)⁻¹Yᵢ (Yᵢ the
//!   i-th column of the Slotine–Li regressor at q = q_d, q̇ = q̇r = q̇_d, q̈r = q̈_d). Near the
//!   reference the error system D ṡ = −K_D s + Yλ̃, dλ̃/dt = −ΓYᵀs has the adaptation stiffness
//!   ΓYᵀD⁻¹Y, whose trace is then at most γω² on average: the parameter loop runs at a fraction
//!   of the tracking bandwidth on every arm, whatever its masses and inertias (a mass column and
//!   an inertia column differ by orders of magnitude in ‖Yᵢ‖). ε (default 10⁻³) bounds the rate
//!   of parameters the reference hardly reveals.
//! - The adaptation-stiffness cap ω_a = cap·ω (default cap = ½) of the normalized sampled update
//!   ([`normalized`](crate::control::normalized)) bounds the same stiffness off the reference,
//!   where q̇r = q̇_d − Λe makes Y far larger than along it.
//!
//! Measured (the `tuning_study` and `arms` examples, docs/adaptive-control.md): with Γ from
//! Euclidean column norms and forward Euler, raising ω above 10 rad/s makes Slotine–Li run away
//! on the UR5 and the Panda within the first 20 ms; with this scaling and the cap, ω = 40 rad/s
//! at 1 kHz is bounded and converged in 8 of 8 UR5 sweep runs (60 standard parameters).

use crate::control::normalized::Update;
use crate::control::reference::JointSample;
use crate::control::slotine_li::SlotineLiConfig;
use crate::manipulator::ParamKind;
use crate::manipulator::{Manipulator, Matrix, Vector};

/// Why gains could not be derived.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TuningError {
    /// ω, γ, the floor or the cap is not finite and positive (the floor may be 0).
    Setting,
    /// The reference has no sample, or a sample is not finite.
    Reference,
    /// D(q_home) is not positive definite at the nominal λ.
    HomeInertia,
}

impl core::fmt::Display for TuningError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            TuningError::Setting => {
                "bandwidth, adaptation and cap must be finite and > 0, the floor finite and >= 0"
            }
            TuningError::Reference => "the reference needs at least one finite sample",
            TuningError::HomeInertia => {
                "D(q_home) at the nominal parameters is not positive definite"
            }
        })
    }
}

/// What the user chooses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TuningSettings {
    /// Closed-loop bandwidth ω (rad/s). At a sample period h keep ωh ≲ 0.05 (40 rad/s at 1 kHz).
    pub bandwidth: f64,
    /// γ: the average adaptation stiffness tr(ΓYᵀD⁻¹Y) along the reference is γω².
    pub adaptation: f64,
    /// ε: rates of parameters the reference hardly reveals are computed with dᵢ ≥ ε·max d.
    pub floor: f64,
    /// The normalized update holds the adaptation loop's frequency below cap·ω.
    pub cap: f64,
}

impl TuningSettings {
    /// The defaults at bandwidth ω: γ = 4, ε = 10⁻³, cap = ½ (the measured best on the UR5 and
    /// Kinova at 1 kHz). On the Panda, Slotine–Li at these defaults is not bounded in every run;
    /// the composite law's least squares over them at ω = 60 rad/s is
    /// (docs/adaptive-control.md).
    pub fn at_bandwidth(bandwidth: f64) -> Self {
        Self {
            bandwidth,
            adaptation: 4.0,
            floor: 1e-3,
            cap: 0.5,
        }
    }

    fn validate(&self) -> Result<(), TuningError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if positive(self.bandwidth)
            && positive(self.adaptation)
            && positive(self.cap)
            && self.floor.is_finite()
            && self.floor >= 0.0
        {
            Ok(())
        } else {
            Err(TuningError::Setting)
        }
    }
}

/// Λ, K_D, Γ and the adaptation-stiffness cap derived from a model (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelTuning<const N: usize, const P: usize> {
    /// The settings they were derived with.
    pub settings: TuningSettings,
    /// Λ = ωI.
    pub sliding_gain: Matrix<N, N>,
    /// K_D = ω·D(q_home; λ_nominal).
    pub kd: Matrix<N, N>,
    /// Diagonal of Γ.
    pub gamma: Vector<P>,
    /// dᵢ = mean YᵢᵀD(q_home)⁻¹Yᵢ along the reference (before the floor).
    pub column_energy: Vector<P>,
    /// The λ the gains were derived at (D̂ of the normalized update).
    pub nominal: Vector<P>,
}

impl<const N: usize, const P: usize> ModelTuning<N, P> {
    /// Derives the gains of `model` at `nominal` for the home pose `home` and the reference
    /// samples `reference` (a few hundred samples of the trajectory the arm will follow).
    pub fn from_model<M: Manipulator<N, P>>(
        model: &M,
        nominal: &Vector<P>,
        home: &Vector<N>,
        reference: &[JointSample<N>],
        settings: TuningSettings,
    ) -> Result<Self, TuningError> {
        settings.validate()?;
        let finite = |v: &Vector<N>| v.iter().all(|x| x.is_finite());
        if reference.is_empty()
            || !finite(home)
            || !reference
                .iter()
                .all(|s| finite(&s.q) && finite(&s.qd) && finite(&s.qdd))
        {
            return Err(TuningError::Reference);
        }
        let d_home = model.mass_matrix(home, nominal);
        let chol = crate::control::factor_positive_definite(&d_home, 1e-12)
            .ok_or(TuningError::HomeInertia)?;
        let mut energy = Vector::<P>::zeros();
        for s in reference {
            let y = model.regressor_slotine_li(&s.q, &s.qd, &s.qd, &s.qdd);
            for i in 0..P {
                let col: Vector<N> = y.column(i).into_owned();
                energy[i] += col.dot(&chol.solve(&col));
            }
        }
        energy /= reference.len() as f64;
        if !energy.iter().all(|x| x.is_finite()) {
            return Err(TuningError::Reference);
        }
        let omega = settings.bandwidth;
        let floor = (settings.floor * energy.max()).max(f64::MIN_POSITIVE);
        let gamma = energy.map(|d| settings.adaptation * omega * omega / (P as f64 * (d + floor)));
        Ok(Self {
            settings,
            sliding_gain: Matrix::identity() * omega,
            kd: d_home * omega,
            gamma,
            column_energy: energy,
            nominal: *nominal,
        })
    }

    /// The adaptation-stiffness cap ω_a = cap·ω (rad/s) of the normalized update.
    pub fn adaptation_cap(&self) -> f64 {
        self.settings.cap * self.settings.bandwidth
    }

    /// The normalized update with cap ω_a = [`adaptation_cap`](Self::adaptation_cap) and D̂ at
    /// [`nominal`](Self::nominal).
    pub fn update(&self) -> Update<P> {
        Update::Normalized {
            cap: self.adaptation_cap(),
            nominal: self.nominal,
        }
    }

    /// A Slotine–Li (or composite tracking) configuration with these gains and the normalized
    /// [`update`](Self::update), starting from λ̂(0) = `lambda_hat0`, no modification, no sane
    /// bounds.
    pub fn slotine_li_config(&self, lambda_hat0: &Vector<P>) -> SlotineLiConfig<N, P> {
        let mut cfg = SlotineLiConfig::new(1.0, 1.0, 1.0, *lambda_hat0);
        cfg.sliding_gain = self.sliding_gain;
        cfg.kd = self.kd;
        cfg.gamma = self.gamma;
        cfg.update = self.update();
        cfg
    }
}

/// The length L (m) that sets a body's first-moment and inertia magnitudes in
/// [`parameter_magnitudes`]: m·L and m·L², about the size of an arm's link.
pub const LINK_LENGTH: f64 = 0.2;

/// A magnitude sᵢ > 0 for each parameter of model `M` at `nominal`: |λᵢ|, at least 1 % of the
/// mean |λ| (and 10⁻⁶); a standard body's first moments at least m·L and its inertias about the
/// origin at least m·L² ([`LINK_LENGTH`]; m that body's nominal mass), so that a parameter
/// whose nominal value is 0 still has the size of its kind.
///
/// Nam's law on a real arm uses Γᵢ = sᵢ² ([`nam_metric`]).
pub fn parameter_magnitudes<M: Manipulator<N, P>, const N: usize, const P: usize>(
    nominal: &Vector<P>,
) -> Vector<P> {
    let mean = nominal.iter().map(|x| x.abs()).sum::<f64>() / P.max(1) as f64;
    let mass_of = |body: u16| {
        M::PARAM_KINDS
            .iter()
            .position(|k| *k == ParamKind::Mass { body })
            .map(|i| nominal[i].abs())
    };
    Vector::<P>::from_fn(|i, _| {
        let generic = nominal[i].abs().max(0.01 * mean).max(1e-6);
        match M::PARAM_KINDS[i] {
            ParamKind::FirstMoment { body, .. } => {
                mass_of(body).map_or(generic, |m| generic.max(m * LINK_LENGTH))
            }
            ParamKind::Inertia { body, .. } => {
                mass_of(body).map_or(generic, |m| generic.max(m * LINK_LENGTH * LINK_LENGTH))
            }
            _ => generic,
        }
    })
}

/// The metric Γ of Nam's law ([`NamConfig::gamma`](crate::control::nam::NamConfig::gamma)) for
/// model `M`: Γᵢ = sᵢ² with sᵢ the [`parameter_magnitudes`], i.e. Nam's law in the relative
/// parameters λᵢ/sᵢ. Measured (`cargo run --release --example nam_arms`, docs/adaptive-control.md):
/// with the Euclidean metric Γ = I the Panda's distal inertias grow to 50× their magnitude and
/// the sampled law runs away at 12–14 s in 8 of 8 runs; with this metric 8 of 8 stay bounded,
/// and the UR5 and the Kinova arm track closer than with Γ = I.
pub fn nam_metric<M: Manipulator<N, P>, const N: usize, const P: usize>(
    nominal: &Vector<P>,
) -> Vector<P> {
    parameter_magnitudes::<M, N, P>(nominal).map(|s| s * s)
}
