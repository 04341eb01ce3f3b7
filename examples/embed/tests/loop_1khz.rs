//! The embedded controller runs: 2 s of the 1 kHz loop on the nominal arm at rest from the
//! model trajectory's start keeps the torque finite and the status clean.

use dynreg::control::SampledController;
use dynreg::{Manipulator, Vector};
use dynreg_embed_example::{PERIOD, TwoLink, controller};

#[test]
fn the_generated_model_and_controller_run_at_1_khz() {
    assert_eq!(TwoLink::PARAM_NAMES, ["link2.izz", "link2.mass"]);
    let mut ctl = controller().expect("the paper's gains and settings are valid");
    let (q, qd) = (Vector::<2>::new(0.3, 0.4), Vector::<2>::zeros());
    ctl.reset(0.0, &q, &qd);
    for k in 0..2000 {
        let out = ctl.step(k as f64 * PERIOD, &q, &qd);
        assert!(out.torque.iter().all(|x| x.is_finite()));
        assert!(!out.status.mass_matrix_fallback);
    }
}
