//! The closed-loop simulator on the paper's arm: payload change, torque limits, noise, and the
//! law's modifications being the identity when off (the integrator and the metrics alone:
//! runtime/tests/sim.rs).

use dynreg::control::law::Controller;
use dynreg::control::nam::{AdaptationForm, Nam, NamConfig};
use dynreg::control::robust::{DeadZone, Leakage, Modifications, ParameterBox, Saturation};
use dynreg::sim::{self, Noise, SimConfig};
use dynreg::{Manipulator, Vector};
use dynreg_examples::scenario;
use dynreg_robots::planar2::Planar2;

#[test]
fn payload_change_is_tracked_by_the_adaptation() {
    let after = scenario::paper_lambda(4.0, 34.0);
    let plant = scenario::paper_plant().with_change(10.0, after);
    let mut nam = scenario::paper_controller(scenario::KAPPA, AdaptationForm::Direct);
    let config = SimConfig::new(25.0, 0.01, scenario::planar_task());
    let run =
        sim::run_continuous(&plant, &mut nam, &scenario::q0(), &Vector::zeros(), &config).unwrap();
    let at = |t: f64| run.records.iter().find(|r| (r.t - t).abs() < 1e-9).unwrap();
    assert!((at(9.99).lambda_hat - scenario::paper_truth()).norm() < 1e-5);
    // Just after the change the estimate is still the old truth, then it moves to the new one.
    assert!((at(10.0).lambda_hat - scenario::paper_truth()).norm() < 1e-5);
    assert!(
        (at(25.0).lambda_hat - after).norm() < 1e-4,
        "{:?}",
        at(25.0).lambda_hat
    );
    assert!(sim::window(&run.records, 20.0, 25.0, None).task_rms < 1e-4);
}

#[test]
fn torque_limits_are_applied() {
    let mut config = scenario::paper_sim_config();
    config.torque_limit = Some(Vector::<2>::new(250.0, 1000.0));
    let run = scenario::nonadaptive(&config).unwrap();
    assert!(run.records.iter().all(|r| r.torque[0].abs() <= 250.0));
    // The unlimited run needs about 340 N·m at joint 1 early on, so the limit is active.
    assert!(run.records.iter().any(|r| r.torque[0].abs() == 250.0));
    // Nam's law told of the saturation feeds the defect D̂⁻¹(τ_clipped − τ) into its free
    // response, so the clipping is not mistaken for a parameter error: it converges as without
    // the limit. Without that the same run ends far from the truth (see the unaware case).
    let mut cfg = NamConfig::new(scenario::paper_gains(), 1000.0, scenario::paper_initial());
    cfg.modifications = Modifications {
        saturation: Some(dynreg::control::robust::Saturation {
            limit: Vector::<2>::new(250.0, 1000.0),
            hold_adaptation: false,
        }),
        ..Modifications::none()
    };
    let mut nam = Controller::new(Nam::new(Planar2, cfg).unwrap(), scenario::paper_reference());
    let run = sim::run_continuous(
        &scenario::paper_plant(),
        &mut nam,
        &scenario::q0(),
        &Vector::zeros(),
        &config,
    )
    .unwrap();
    assert!(run.records.iter().any(|r| r.status.torque_saturated));
    assert!(run.records.iter().all(|r| r.torque[0].abs() <= 250.0));
    let last = run.records.last().unwrap();
    assert!(
        (last.lambda_hat - scenario::paper_truth()).norm() < 1e-4,
        "{:?}",
        last.lambda_hat
    );
    // Unaware of the limit (plant clips, law does not know), the same law fails: the integrator
    // stops where D̂ degenerates or λ̂ ends far off.
    let unaware = scenario::adaptive(AdaptationForm::Direct, &config);
    match unaware {
        Err(_) => {}
        Ok(run) => {
            let last = run.records.last().unwrap();
            assert!((last.lambda_hat - scenario::paper_truth()).norm() > 0.1);
        }
    }
}

#[test]
fn noise_is_seeded_and_the_law_tolerates_it() {
    let mut config = scenario::paper_sim_config();
    config.noise = Some(Noise {
        q_std: 1e-5,
        qd_std: 1e-4,
        seed: 7,
    });
    let a = scenario::adaptive(AdaptationForm::Direct, &config).unwrap();
    let b = scenario::adaptive(AdaptationForm::Direct, &config).unwrap();
    assert_eq!(a.records, b.records);
    let last = a.records.last().unwrap();
    assert!(
        (last.lambda_hat - scenario::paper_truth()).norm() < 0.1,
        "{:?}",
        last.lambda_hat
    );
    assert!(sim::window(&a.records, 15.0, 20.0, None).task_rms < 1e-3);
    let clean = scenario::adaptive(AdaptationForm::Direct, &scenario::paper_sim_config()).unwrap();
    assert_ne!(a.records, clean.records);
}

/// Modifications that are on but cannot act (σ = 0, a dead zone of width 0, a box of ±1e9, a
/// torque limit of 1e12) run the full modification path of the law; they must give exactly the
/// records of the law without modifications, which skips that path.
#[test]
fn modifications_that_cannot_act_change_nothing() {
    let config = scenario::paper_sim_config();
    let run = |mods: Modifications<2, 2>, sampled: bool| {
        let mut cfg = NamConfig::new(scenario::paper_gains(), 1000.0, scenario::paper_initial());
        cfg.modifications = mods;
        let nam = Controller::new(Nam::new(Planar2, cfg).unwrap(), scenario::paper_reference());
        if sampled {
            let mut s = nam.sampled(1e-3).unwrap();
            sim::run_sampled(
                &scenario::paper_plant(),
                &mut s,
                &scenario::q0(),
                &Vector::zeros(),
                &config,
            )
            .unwrap()
        } else {
            let mut nam = nam;
            sim::run_continuous(
                &scenario::paper_plant(),
                &mut nam,
                &scenario::q0(),
                &Vector::zeros(),
                &config,
            )
            .unwrap()
        }
    };
    let inert = Modifications {
        bounds: Some(ParameterBox {
            lower: Vector::repeat(-1e9),
            upper: Vector::repeat(1e9),
        }),
        leakage: Some(Leakage {
            sigma: 0.0,
            center: Vector::zeros(),
            threshold: 0.0,
        }),
        dead_zone: Some(DeadZone { width: 0.0 }),
        saturation: Some(Saturation {
            limit: Vector::repeat(1e12),
            hold_adaptation: true,
        }),
        ..Modifications::none()
    };
    assert!(!inert.is_identity());
    for sampled in [false, true] {
        let plain = run(Modifications::none(), sampled);
        let off = run(inert, sampled);
        assert_eq!(plain.records, off.records, "sampled {sampled}");
    }
    assert_eq!(Planar2.nominal(), scenario::paper_initial());
}
