//! The model-tuned gradient laws: gains as the tuning module documents them; Slotine–Li bounded
//! and converged on the UR5 where forward Euler runs away; the composite law reaching the
//! targets on the UR5, the Kinova, the Panda and the xArm7 and identifying the base parameters of the UR5
//! and the Panda; both at least 10× below computed torque in the user's check.

use dynreg::Manipulator;
use dynreg::control::reference::JointSample;
use dynreg::control::tuning::{ModelTuning, TuningError, TuningSettings};
use dynreg::sim::Plant;
use dynreg_examples::compare::profile;
use dynreg_examples::compare::run::{Case, Measurement, Motion, Sampling};
use dynreg_examples::tuned::{self, SweepSettings};
use dynreg_robots::planar2_standard::Planar2Standard;
use dynreg_robots::ur5::Ur5;
use dynreg_robots::ur5_standard::Ur5Standard;

#[test]
fn gains_follow_the_documented_formulas() {
    let model = Planar2Standard;
    let nominal = model.nominal();
    let home = profile::home::<Planar2Standard, 2, 10>();
    let trajectory = tuned::reference::<Planar2Standard, 2, 10>();
    let reference = tuned::samples(&trajectory, 10.0, 50);
    let settings = TuningSettings::at_bandwidth(30.0);
    let t = ModelTuning::from_model(&model, &nominal, &home, &reference, settings).unwrap();
    let d_home = model.mass_matrix(&home, &nominal);
    assert_eq!(t.sliding_gain, dynreg::Matrix::<2, 2>::identity() * 30.0);
    assert!((t.kd - d_home * 30.0).amax() <= 1e-12 * d_home.amax());
    // Independently: the explicit inverse instead of the Cholesky solve.
    let d_inv = d_home.try_inverse().unwrap();
    let mut energy = [0.0; 10];
    for s in &reference {
        let y = model.regressor_slotine_li(&s.q, &s.qd, &s.qd, &s.qdd);
        for (i, e) in energy.iter_mut().enumerate() {
            let c = y.column(i);
            *e += (c.transpose() * d_inv * c)[0] / reference.len() as f64;
        }
    }
    let max = energy.iter().copied().fold(0.0, f64::max);
    assert!(max > 0.0);
    for (i, e) in energy.iter().enumerate() {
        let expected = 4.0 * 900.0 / (10.0 * (e + 1e-3 * max));
        assert!(
            (t.gamma[i] - expected).abs() <= 1e-9 * expected,
            "Γ[{i}] = {} vs {expected}",
            t.gamma[i]
        );
    }
    assert_eq!(t.adaptation_cap(), 15.0);
}

/// The runtime's parameter magnitudes (from the parameter kinds) agree with the examples'
/// `profile::parameter_scale` (from the parameter names), an independent implementation.
#[test]
fn parameter_magnitudes_match_the_profile_scale() {
    fn check<M: Manipulator<N, P>, const N: usize, const P: usize>(model: &M) {
        let s = dynreg::control::tuning::parameter_magnitudes::<M, N, P>(&model.nominal());
        let expected = profile::parameter_scale(model);
        assert!(
            (s - expected).amax() <= 1e-15 * expected.amax(),
            "{}",
            M::NAME
        );
        let metric = dynreg::control::tuning::nam_metric::<M, N, P>(&model.nominal());
        assert_eq!(metric, s.component_mul(&s), "{}", M::NAME);
    }
    check(&dynreg_robots::panda::Panda);
    check(&Ur5Standard);
    check(&Ur5);
    check(&dynreg_robots::kinova::Kinova);
}

/// The start blend joins the trajectory smoothly: at 0 it is the offset itself, from T on zero,
/// and its velocity and acceleration are the derivatives of its position (central differences).
#[test]
fn start_blend_is_smooth_and_ends_at_the_trajectory() {
    let dq = dynreg::Vector::<2>::new(0.2, -0.1);
    let dqd = dynreg::Vector::<2>::new(-0.5, 0.3);
    let t_end = 0.5;
    let at = |t| tuned::start_blend(&dq, &dqd, t_end, t);
    assert!((at(0.0).q - dq).norm() < 1e-15 && (at(0.0).qd - dqd).norm() < 1e-15);
    assert!(at(0.0).qdd.norm() < 1e-12);
    for t in [t_end, 0.7] {
        let s = at(t);
        assert_eq!((s.q.norm(), s.qd.norm(), s.qdd.norm()), (0.0, 0.0, 0.0));
    }
    let just_before = at(t_end - 1e-9);
    assert!(just_before.q.norm() < 1e-12 && just_before.qd.norm() < 1e-7);
    let eps = 1e-6;
    for k in 1..50 {
        let t = t_end * k as f64 / 50.0;
        let (a, b, c) = (at(t - eps), at(t), at(t + eps));
        assert!(((c.q - a.q) / (2.0 * eps) - b.qd).norm() < 1e-6, "q̇ at {t}");
        assert!(
            ((c.qd - a.qd) / (2.0 * eps) - b.qdd).norm() < 1e-5,
            "q̈ at {t}"
        );
    }
}

#[test]
fn bad_settings_and_references_are_refused() {
    let model = Planar2Standard;
    let nominal = model.nominal();
    let home = profile::home::<Planar2Standard, 2, 10>();
    let reference = tuned::samples(&tuned::reference::<Planar2Standard, 2, 10>(), 10.0, 10);
    let ok = TuningSettings::at_bandwidth(20.0);
    let bad = [
        TuningSettings {
            bandwidth: 0.0,
            ..ok
        },
        TuningSettings {
            adaptation: f64::NAN,
            ..ok
        },
        TuningSettings { cap: -1.0, ..ok },
        TuningSettings { floor: -1e-3, ..ok },
    ];
    for s in bad {
        assert_eq!(
            ModelTuning::from_model(&model, &nominal, &home, &reference, s),
            Err(TuningError::Setting),
            "{s:?}"
        );
    }
    assert_eq!(
        ModelTuning::from_model(&model, &nominal, &home, &[], ok),
        Err(TuningError::Reference)
    );
    let mut broken = reference.clone();
    broken[3] = JointSample {
        qd: dynreg::Vector::<2>::new(f64::INFINITY, 0.0),
        ..broken[3]
    };
    assert_eq!(
        ModelTuning::from_model(&model, &nominal, &home, &broken, ok),
        Err(TuningError::Reference)
    );
    assert_eq!(
        ModelTuning::from_model(&model, &(nominal * 0.0), &home, &reference, ok),
        Err(TuningError::HomeInertia)
    );
}

/// A short version of the sweep of `cargo run --release --example arms`: the UR5 with 60
/// standard parameters, ±30 % errors, a 2 kg payload unknown to the estimate, ±0.2 rad offsets.
#[test]
fn short_sweep_on_the_ur5_is_bounded_and_converges() {
    let settings = SweepSettings {
        runs: 3,
        duration: 12.0,
        ..SweepSettings::default()
    };
    let o = tuned::sweep(&Ur5Standard, &settings, |_| {});
    assert_eq!(o.bounded, 3, "{o:?}");
    assert_eq!(o.converged, 3, "{o:?}");
    assert!(o.worst_final < 1e-3, "{o:?}");
}

/// The user's check: 20 s at 1 kHz on the UR5 with the payload the estimate starts without;
/// each tuned law (Slotine–Li, composite) at its defaults against computed torque at the same
/// bandwidth.
#[test]
fn tuned_law_is_ten_times_below_computed_torque_on_the_ur5() {
    let model = Ur5;
    let settings = TuningSettings::at_bandwidth(40.0);
    let trajectory = tuned::reference::<Ur5, 6, 8>();
    let offset = dynreg::Vector::<6>::from_fn(|j, _| if j % 2 == 0 { 0.05 } else { -0.05 });
    let case = Case {
        name: "user".into(),
        duration: 20.0,
        motion: Motion::Joint(trajectory),
        q0: trajectory.sample(0.0).q + offset,
        lambda_hat0: model.nominal(),
        lambda_final: Some(profile::payload_truth(&model)),
        sampling: Sampling::Period(1e-3),
        measurement: Measurement::EXACT,
        torque_limit: None,
    };
    let plant = Plant::new(model, profile::payload_truth(&model));
    let ct = tuned::run_computed_torque(&model, &plant, &case, 40.0).unwrap();
    let c = tuned::final_rms(&ct, 5.0);
    for law in [tuned::TunedLaw::SlotineLi, tuned::TunedLaw::COMPOSITE] {
        let adaptive = tuned::run_law(law, &model, &plant, &case, settings).unwrap();
        let a = tuned::final_rms(&adaptive, 5.0);
        assert!(
            a.is_finite() && c / a >= 10.0,
            "{law:?}: adaptive {a:.3e}, computed torque {c:.3e}"
        );
    }
}

/// A short sweep of the composite law (least squares, the tuned gains and the normalized
/// update) at ω = 60 rad/s: `runs` runs of 20 s, the 2 kg payload unknown, ±30 % errors, ±0.2 rad
/// offsets, as `cargo run --release --example arms` runs it.
fn composite_sweep<M, const N: usize, const P: usize>(model: &M, runs: usize) -> tuned::SweepOutcome
where
    M: Manipulator<N, P> + Clone + Send + Sync,
{
    let settings = SweepSettings {
        runs,
        law: tuned::TunedLaw::COMPOSITE,
        tuning: TuningSettings::at_bandwidth(60.0),
        ..SweepSettings::default()
    };
    tuned::sweep(model, &settings, |_| {})
}

/// The targets on the UR5 with 60 standard parameters: bounded, converged, median final RMS
/// below 2e-4 rad.
#[test]
fn composite_law_reaches_the_targets_on_the_ur5_with_standard_parameters() {
    let o = composite_sweep(&Ur5Standard, 2);
    assert_eq!((o.bounded, o.converged), (2, 2), "{o:?}");
    assert!(o.median_final < 2e-4, "{o:?}");
}

#[test]
fn composite_law_reaches_the_targets_on_the_kinova() {
    let o = composite_sweep(&dynreg_robots::kinova::Kinova, 2);
    assert_eq!((o.bounded, o.converged), (2, 2), "{o:?}");
    assert!(o.median_final < 2e-4, "{o:?}");
}

/// The targets on the Panda with 70 standard parameters at the sweep's defaults (g0 = 100, the
/// reference blended from the measured state over 0.5 s): bounded, converged, median final RMS
/// below 2e-4 rad (measured over 50 runs in docs/adaptive-control.md; with g0 = 10 the median is
/// 3.0e-4).
#[test]
fn composite_law_reaches_the_targets_on_the_panda() {
    let o = composite_sweep(&dynreg_robots::panda::Panda, 2);
    assert_eq!((o.bounded, o.converged), (2, 2), "{o:?}");
    assert!(o.median_final < 2e-4, "{o:?}");
}

/// The xArm7 (its plant's Coulomb friction regularized, `sim::Friction::default()`): joint 7's
/// model-derived stiffness ω²·D₇₇ ≈ 0.58 N·m/rad is below its 1 N·m Coulomb friction, so a
/// compensation F_c·sign(q̇) at the measured velocity held the joint creeping away from the
/// reference and all 50 sweep runs left the 1 rad bound. The Slotine–Li functions evaluate the
/// friction at q̇r (F(q̇) − F(q̇r) then dissipates along s), and the composite law reaches the
/// targets.
#[test]
fn composite_law_reaches_the_targets_on_the_xarm7() {
    let o = composite_sweep(&dynreg_robots::xarm7::Xarm7, 2);
    assert_eq!((o.bounded, o.converged), (2, 2), "{o:?}");
    assert!(o.median_final < 2e-4, "{o:?}");
}

/// On the exciting reference, the composite law with G(0) = 100·Γ estimates the UR5's 36 base
/// parameters (against a plant of the 60 standard ones with the payload, λ̂(0) the base part of
/// the ±30 % perturbed standard λ) within 5 % of the truth after 20 s (with g0 = 1, 14 %).
#[test]
fn composite_law_identifies_the_base_parameters_of_the_ur5() {
    use dynreg_robots::ur5_base::Ur5Base;
    let settings = SweepSettings {
        runs: 2,
        law: tuned::TunedLaw::CompositeLeastSquares {
            initial_gain: 100.0,
        },
        tuning: TuningSettings::at_bandwidth(60.0),
        ..SweepSettings::default()
    };
    let o = tuned::sweep_on(
        &Ur5Base,
        &Ur5Standard,
        |x| Ur5Base.base_from_full(x),
        &settings,
        |_| {},
    );
    assert_eq!(o.bounded, 2, "{o:?}");
    assert!(o.median_estimate_error < 0.05, "{o:?}");
}

/// The same on the Panda: its 43 base parameters (plant: the 70 standard ones with the payload)
/// end within 5 % of the truth at the sweep's defaults (measured 1.1 % median over 8 runs).
#[test]
fn composite_law_identifies_the_base_parameters_of_the_panda() {
    use dynreg_robots::panda::Panda;
    use dynreg_robots::panda_base::PandaBase;
    let settings = SweepSettings {
        runs: 2,
        law: tuned::TunedLaw::COMPOSITE,
        tuning: TuningSettings::at_bandwidth(60.0),
        ..SweepSettings::default()
    };
    let o = tuned::sweep_on(
        &PandaBase,
        &Panda,
        |x| PandaBase.base_from_full(x),
        &settings,
        |_| {},
    );
    assert_eq!((o.bounded, o.converged), (2, 2), "{o:?}");
    assert!(o.median_estimate_error < 0.05, "{o:?}");
}
