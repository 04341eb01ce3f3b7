//! The controllers of the comparison, built from one [`Law`] value for any robot: swapping the
//! law is changing that value.

use super::profile;
use crate::tuned::{self, TunedLaw};
use dynreg::control::composite::{Composite, CompositeConfig, Estimator};
use dynreg::control::computed_torque::ComputedTorque;
use dynreg::control::gains::Gains;
use dynreg::control::law::{ConfigError, Controller, SampledLaw};
use dynreg::control::nam::{DiscreteUpdate, Nam, NamConfig};
use dynreg::control::reference::Reference;
use dynreg::control::robust::{DeadZone, Leakage, Modifications, Saturation};
use dynreg::control::slotine_li::{SlotineLi, SlotineLiConfig};
use dynreg::control::tuning::{self, ModelTuning, TuningSettings};
use dynreg::control::{ContinuousController, SampledController};
use dynreg::linalg::min_eigen;
use dynreg::{Manipulator, Vector};

/// A control law of the comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Law {
    /// Computed torque at the (wrong) initial parameters: the non-adaptive baseline.
    ComputedTorque,
    /// Nam's direct adaptive law as in the paper.
    Nam,
    /// Nam's law with the robust modifications (projection onto the physical set and D̂ ≻ 0;
    /// saturation hold under torque limits).
    NamRobust,
    /// Slotine–Li.
    SlotineLi,
    /// Slotine–Li with the robust modifications.
    SlotineLiRobust,
    /// Composite (Slotine–Li tracking + least-squares prediction with bounded-gain forgetting).
    Composite,
    /// Composite with the robust modifications.
    CompositeRobust,
}

impl Law {
    /// Every law, baseline first.
    pub const ALL: [Law; 7] = [
        Law::ComputedTorque,
        Law::Nam,
        Law::NamRobust,
        Law::SlotineLi,
        Law::SlotineLiRobust,
        Law::Composite,
        Law::CompositeRobust,
    ];

    /// The adaptive laws.
    pub const ADAPTIVE: [Law; 6] = [
        Law::Nam,
        Law::NamRobust,
        Law::SlotineLi,
        Law::SlotineLiRobust,
        Law::Composite,
        Law::CompositeRobust,
    ];

    /// Short name for tables.
    pub fn name(self) -> &'static str {
        match self {
            Law::ComputedTorque => "computed torque",
            Law::Nam => "Nam",
            Law::NamRobust => "Nam + robust",
            Law::SlotineLi => "Slotine-Li",
            Law::SlotineLiRobust => "Slotine-Li + robust",
            Law::Composite => "composite",
            Law::CompositeRobust => "composite + robust",
        }
    }

    /// Whether the law carries the robust modifications.
    pub fn is_robust(self) -> bool {
        matches!(
            self,
            Law::NamRobust | Law::SlotineLiRobust | Law::CompositeRobust
        )
    }
}

/// Gains shared by all laws, so that they are compared at the same closed-loop bandwidth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tuning {
    /// Closed-loop bandwidth ω (rad/s): CT and Nam get K1 = −ω²I, K2 = −2ζωI;
    /// Slotine–Li Λ = ωI and K_D = ω·D(q_home) (e and s decay at ω: a double pole at −ω).
    pub omega: f64,
    /// Damping ζ of CT and Nam (1: the same double pole as Slotine–Li).
    pub zeta: f64,
    /// Nam's κ.
    pub kappa: f64,
    /// Nam's δ0.
    pub delta0: f64,
    /// Dimensionless adaptation gain γ of [`profile::adaptation_gains`] (Slotine–Li Γ, the
    /// composite law's G(0)).
    pub gamma: f64,
    /// Composite: G(0) = g0·Γ.
    pub composite_initial_gain: f64,
    /// Composite: forgetting β0 (1/s).
    pub composite_forgetting: f64,
    /// Composite: tr G ≤ this × tr G(0).
    pub composite_trace_bound: f64,
    /// Composite: prediction filter bandwidth (rad/s).
    pub composite_filter: f64,
    /// Margin of the physical-set projection (kg, kg·m²); small, since real URDFs sit close to
    /// the boundary (Panda's link 2: λ_min of its pseudo-inertia is 8.6e-7).
    pub physical_margin: f64,
    /// D̂ ⪰ this × λ_min(D(q_home; λ_nominal)) under projection.
    pub mass_matrix_margin: f64,
    /// σ of a fixed σ-modification toward the nominal λ in the robust laws (0: off).
    pub sigma: f64,
    /// Width of a dead zone on the adaptation error in the robust laws (0: off).
    pub dead_zone: f64,
    /// The model-derived defaults (true unless a case sets gains by hand, as the paper's does):
    /// Slotine–Li and the composite law's tracking take Λ, K_D, Γ and the normalized update
    /// from [`ModelTuning::from_model`] at [`TuningSettings::at_bandwidth`]`(omega)` along the
    /// tuned runs' reference ([`tuned::tuning`]), the composite law's least squares is
    /// [`tuned::least_squares`] at g0 of [`TunedLaw::COMPOSITE`], and Nam's law uses the
    /// relative metric Γ = [`tuning::nam_metric`]. `gamma` and the `composite_*` fields then
    /// do not apply. False: Γ from [`profile::adaptation_gains`], K_D = ω·D(q_home), forward
    /// Euler, Nam's Γ = I.
    pub model_tuned: bool,
}

impl Default for Tuning {
    fn default() -> Self {
        Self {
            omega: 5.0,
            zeta: 1.0,
            kappa: 1000.0,
            delta0: 1e-3,
            gamma: 1.0,
            composite_initial_gain: 1.0,
            composite_forgetting: 0.5,
            composite_trace_bound: 1.0,
            composite_filter: 10.0,
            physical_margin: 1e-9,
            mass_matrix_margin: 1e-3,
            sigma: 0.0,
            dead_zone: 0.0,
            model_tuned: true,
        }
    }
}

impl Tuning {
    /// The defaults scaled to model `M`: the adaptation gains Γ and κ shrink as N/P when there
    /// are more parameters than joints (each joint's torque then moves with P/N estimates at
    /// once; unscaled, the 70-parameter Panda oscillates).
    pub fn for_model<M: Manipulator<N, P>, const N: usize, const P: usize>() -> Self {
        Self::default().scaled_to::<N, P>()
    }

    /// These gains scaled as in [`for_model`](Self::for_model).
    pub fn scaled_to<const N: usize, const P: usize>(self) -> Self {
        let ratio = (N as f64 / P as f64).min(1.0);
        // γ is scaled inside the gain formula already.
        Self {
            kappa: self.kappa * ratio,
            ..self
        }
    }
}

/// A sampled controller of any law (boxed so laws can be chosen at run time).
pub type BoxedSampled<const N: usize, const P: usize> = Box<dyn SampledController<N, P> + Send>;
/// A continuous-time controller of any law.
pub type BoxedContinuous<const N: usize, const P: usize> =
    Box<dyn ContinuousController<N, P> + Send>;

/// The modifications a law uses: none for the plain laws; for the robust ones, projection onto
/// the physical set of `M`, D̂ ⪰ margin, and adaptation held while the torque saturates at
/// `torque_limit`.
pub fn modifications<M: Manipulator<N, P>, const N: usize, const P: usize>(
    law: Law,
    model: &M,
    tuning: &Tuning,
    torque_limit: Option<&Vector<N>>,
) -> Modifications<N, P> {
    if !law.is_robust() {
        return Modifications::none();
    }
    let (smallest, _) = min_eigen(&profile::home_inertia(model));
    let mut mods = Modifications::physical_for::<M>(
        tuning.physical_margin,
        tuning.mass_matrix_margin * smallest.max(0.0),
    );
    mods.saturation = torque_limit.map(|limit| Saturation {
        limit: *limit,
        hold_adaptation: true,
    });
    if tuning.sigma > 0.0 {
        mods.leakage = Some(Leakage {
            sigma: tuning.sigma,
            center: model.nominal(),
            threshold: 0.0,
        });
    }
    if tuning.dead_zone > 0.0 {
        mods.dead_zone = Some(DeadZone {
            width: tuning.dead_zone,
        });
    }
    mods
}

fn feedback_gains<const N: usize>(tuning: &Tuning) -> Result<Gains<N>, String> {
    Gains::decoupled(tuning.omega, tuning.zeta).map_err(|e| format!("gains: {e}"))
}

/// The model-derived gains of `model` at the harness's bandwidth (see [`Tuning::model_tuned`]).
fn model_tuning<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    tuning: &Tuning,
) -> Result<ModelTuning<N, P>, String> {
    tuned::tuning(model, TuningSettings::at_bandwidth(tuning.omega))
        .map_err(|e| format!("model tuning: {e}"))
}

fn slotine_li_config<M: Manipulator<N, P>, const N: usize, const P: usize>(
    law: Law,
    model: &M,
    tuning: &Tuning,
    lambda_hat0: &Vector<P>,
    torque_limit: Option<&Vector<N>>,
) -> Result<SlotineLiConfig<N, P>, String> {
    let mut cfg = if tuning.model_tuned {
        model_tuning(model, tuning)?.slotine_li_config(lambda_hat0)
    } else {
        let mut cfg = SlotineLiConfig::new(tuning.omega, 1.0, 1.0, *lambda_hat0);
        cfg.kd = profile::home_inertia(model) * tuning.omega;
        cfg.gamma = profile::adaptation_gains(model, tuning.gamma, tuning.omega);
        cfg
    };
    cfg.modifications = modifications(law, model, tuning, torque_limit);
    // Resolves the paper's reference form (q_d = H_t(v)) with the same K as Nam's law.
    cfg.reference_gains = feedback_gains(tuning).ok();
    Ok(cfg)
}

fn composite_config<M: Manipulator<N, P>, const N: usize, const P: usize>(
    law: Law,
    model: &M,
    tuning: &Tuning,
    lambda_hat0: &Vector<P>,
    torque_limit: Option<&Vector<N>>,
) -> Result<CompositeConfig<N, P>, String> {
    let tracking = slotine_li_config(law, model, tuning, lambda_hat0, torque_limit)?;
    if tuning.model_tuned {
        let TunedLaw::CompositeLeastSquares { initial_gain } = TunedLaw::COMPOSITE else {
            unreachable!("TunedLaw::COMPOSITE is the composite law")
        };
        let estimator = tuned::least_squares(&tracking.gamma, initial_gain);
        return Ok(CompositeConfig::new(tracking, estimator));
    }
    let initial_trace = tuning.composite_initial_gain * tracking.gamma.sum();
    let mut cfg = CompositeConfig::new(
        tracking,
        Estimator::LeastSquares {
            initial_gain: tuning.composite_initial_gain,
            forgetting: tuning.composite_forgetting,
            max_trace: tuning.composite_trace_bound * initial_trace,
        },
    );
    cfg.filter_bandwidth = tuning.composite_filter;
    // Normalize by the torque scale of the arm so m stays O(1) for typical regressors.
    let scale = profile::parameter_scale(model).norm().max(1e-9);
    cfg.normalization = 1.0 / (scale * scale);
    Ok(cfg)
}

fn nam_config<M: Manipulator<N, P>, const N: usize, const P: usize>(
    law: Law,
    model: &M,
    tuning: &Tuning,
    lambda_hat0: &Vector<P>,
    torque_limit: Option<&Vector<N>>,
) -> Result<NamConfig<N, P>, String> {
    let mut cfg = NamConfig::new(feedback_gains(tuning)?, tuning.kappa, *lambda_hat0);
    cfg.delta0 = tuning.delta0;
    cfg.update = DiscreteUpdate::Implicit;
    cfg.modifications = modifications(law, model, tuning, torque_limit);
    if tuning.model_tuned {
        cfg.gamma = tuning::nam_metric::<M, N, P>(&model.nominal());
    }
    Ok(cfg)
}

/// A law sampled at period h, boxed.
fn boxed_sampled<L, R, const N: usize, const P: usize>(
    law: Result<L, ConfigError>,
    reference: R,
    h: f64,
) -> Result<BoxedSampled<N, P>, String>
where
    L: SampledLaw<N, P> + Send + 'static,
    L::Discrete: Send,
    L::State: Send,
    R: Reference<N> + Send + 'static,
{
    let law = law.map_err(|e| e.to_string())?;
    let sampled = Controller::new(law, reference)
        .sampled(h)
        .map_err(|e| e.to_string())?;
    Ok(Box::new(sampled))
}

/// A law in continuous time, boxed.
fn boxed_continuous<L, R, const N: usize, const P: usize>(
    law: Result<L, ConfigError>,
    reference: R,
) -> Result<BoxedContinuous<N, P>, String>
where
    L: SampledLaw<N, P> + Send + 'static,
    R: Reference<N> + Send + 'static,
{
    let law = law.map_err(|e| e.to_string())?;
    Ok(Box::new(Controller::new(law, reference)))
}

/// `law` on `model` following `reference`, sampled at period `h`, starting from λ̂(0) =
/// `lambda_hat0`. `torque_limit` is what the robust variants saturate at (the plant clamps anyway).
pub fn sampled<M, R, const N: usize, const P: usize>(
    law: Law,
    model: M,
    reference: R,
    tuning: &Tuning,
    lambda_hat0: &Vector<P>,
    h: f64,
    torque_limit: Option<&Vector<N>>,
) -> Result<BoxedSampled<N, P>, String>
where
    M: Manipulator<N, P> + Send + 'static,
    R: Reference<N> + Send + 'static,
{
    match law {
        Law::ComputedTorque => {
            let ct = ComputedTorque::new(model, feedback_gains(tuning)?, *lambda_hat0);
            boxed_sampled(ct, reference, h)
        }
        Law::Nam | Law::NamRobust => {
            let cfg = nam_config(law, &model, tuning, lambda_hat0, torque_limit)?;
            boxed_sampled(Nam::new(model, cfg), reference, h)
        }
        Law::SlotineLi | Law::SlotineLiRobust => {
            let cfg = slotine_li_config(law, &model, tuning, lambda_hat0, torque_limit)?;
            boxed_sampled(SlotineLi::new(model, cfg), reference, h)
        }
        Law::Composite | Law::CompositeRobust => {
            let cfg = composite_config(law, &model, tuning, lambda_hat0, torque_limit)?;
            boxed_sampled(Composite::new(model, cfg), reference, h)
        }
    }
}

/// `law` on `model` in continuous time (see [`sampled`]).
pub fn continuous<M, R, const N: usize, const P: usize>(
    law: Law,
    model: M,
    reference: R,
    tuning: &Tuning,
    lambda_hat0: &Vector<P>,
    torque_limit: Option<&Vector<N>>,
) -> Result<BoxedContinuous<N, P>, String>
where
    M: Manipulator<N, P> + Send + 'static,
    R: Reference<N> + Send + 'static,
{
    match law {
        Law::ComputedTorque => {
            let ct = ComputedTorque::new(model, feedback_gains(tuning)?, *lambda_hat0);
            boxed_continuous(ct, reference)
        }
        Law::Nam | Law::NamRobust => {
            let cfg = nam_config(law, &model, tuning, lambda_hat0, torque_limit)?;
            boxed_continuous(Nam::new(model, cfg), reference)
        }
        Law::SlotineLi | Law::SlotineLiRobust => {
            let cfg = slotine_li_config(law, &model, tuning, lambda_hat0, torque_limit)?;
            boxed_continuous(SlotineLi::new(model, cfg), reference)
        }
        Law::Composite | Law::CompositeRobust => {
            let cfg = composite_config(law, &model, tuning, lambda_hat0, torque_limit)?;
            boxed_continuous(Composite::new(model, cfg), reference)
        }
    }
}
