//! The planar arm's extra cases: the point-mass payload its [I2, m2] model cannot represent.

use super::laws::Tuning;
use super::profile;
use super::run::{Case, Motion, Scenario};
use crate::scenario;
use dynreg::Manipulator;
use dynreg::sim::Plant;
use dynreg_robots::planar2::Planar2;
use dynreg_robots::planar2_standard::Planar2Standard;

/// The plant: link 2 with a 2 kg point mass at the tip (l2 = 0.5 m from joint 2), in the exact
/// standard parameters of planar2_standard.
pub fn point_mass_plant() -> Plant<Planar2Standard, 2, 10> {
    let truth = profile::with_payload::<Planar2Standard, 2, 10>(
        &Planar2Standard.nominal(),
        profile::PAYLOAD_MASS,
        [scenario::L2, 0.0, 0.0],
    )
    .unwrap_or_else(|| Planar2Standard.nominal());
    Plant::new(Planar2Standard, truth)
}

/// The point-mass payload on the comparison's trajectory (from the first scenario of
/// [`scenarios`](super::run::scenarios)).
pub fn point_mass_case(base: &Scenario<2, 2>) -> Case<2, 2> {
    let mut case = base.case.clone();
    case.name = "point-mass payload (not representable)".into();
    case.lambda_final = None;
    case
}

/// The paper's §5 setting with the point-mass payload: v(t) = [2 sin t, 4 cos t],
/// K = [−2 −2] (ω = √2, ζ = 1/√2), κ = 1000, q(0) = [π/4, π/3], 20 s at 1 kHz.
pub fn paper_point_mass_case(base: &Scenario<2, 2>, tuning: &Tuning) -> (Case<2, 2>, Tuning) {
    let mut case = base.case.clone();
    case.name = "paper §5 reference, point-mass payload".into();
    case.motion = Motion::Input(scenario::v_ext);
    case.q0 = scenario::q0();
    case.duration = scenario::DURATION;
    case.lambda_final = None;
    let paper = Tuning {
        omega: core::f64::consts::SQRT_2,
        zeta: core::f64::consts::FRAC_1_SQRT_2,
        kappa: scenario::KAPPA,
        // The paper's gains, not the model-derived ones.
        model_tuned: false,
        ..*tuning
    };
    (case, paper)
}

/// The planar arm the extra cases run on.
pub const ARM: Planar2 = Planar2;
