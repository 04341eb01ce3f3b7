//! Least squares on simulated logs of the UR5 and the Panda, against the "true" base parameters
//! K·λ_true of a perturbed, physically consistent full λ.

// Per-joint quantities of several vectors are compared by one joint index.
#![allow(clippy::needless_range_loop)]

use dynreg_ident::estimate::{Weighting, least_squares, stack};
use dynreg_ident::excite::{ExcitationConfig, random_trajectory};
use dynreg_ident::filter::{Preprocess, prepare};
use dynreg_ident::fourier::limits_from_urdf;
use dynreg_ident::study::{SensorNoise, exact, measured};
use dynreg_ident::validate::validate;
use dynreg_ident::{Model, consistent, generated};
use dynreg_robots::{
    panda::Panda, panda_base::PandaBase, ur5_base::Ur5Base, ur5_standard::Ur5Standard,
};
use std::path::Path;

fn limits(robot: &str) -> Vec<dynreg_ident::fourier::JointLimits> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../robots/{robot}/robot.urdf"));
    limits_from_urdf(&dynreg_codegen::model::load_urdf(&path).unwrap(), false).unwrap()
}

fn base_truth(k: &[Vec<f64>], truth: &[f64]) -> Vec<f64> {
    k.iter()
        .map(|row| row.iter().zip(truth).map(|(a, b)| a * b).sum())
        .collect()
}

struct Case<'a> {
    robot: &'a str,
    base: &'a dyn Model,
    full: &'a dyn Model,
    k: Vec<Vec<f64>>,
}

fn cases() -> Vec<Case<'static>> {
    assert_eq!(
        Ur5Base::FULL_PARAM_NAMES,
        <Ur5Standard as dynreg::Manipulator<6, 60>>::PARAM_NAMES
    );
    assert_eq!(
        PandaBase::FULL_PARAM_NAMES,
        <Panda as dynreg::Manipulator<7, 70>>::PARAM_NAMES
    );
    vec![
        Case {
            robot: "ur5",
            base: Box::leak(Box::new(generated(Ur5Base))),
            full: Box::leak(Box::new(generated(Ur5Standard))),
            k: Ur5Base::BASE_FROM_FULL.iter().map(|r| r.to_vec()).collect(),
        },
        Case {
            robot: "panda",
            base: Box::leak(Box::new(generated(PandaBase))),
            full: Box::leak(Box::new(generated(Panda))),
            k: PandaBase::BASE_FROM_FULL
                .iter()
                .map(|r| r.to_vec())
                .collect(),
        },
    ]
}

/// Exact states and torques: the estimate is the truth to 1e-8 relative, entry by entry.
#[test]
fn noiseless_estimate_is_the_truth() {
    for case in cases() {
        let config = ExcitationConfig::default();
        let trajectory =
            random_trajectory(case.base, &limits(case.robot), &config, 5, false).unwrap();
        let truth = consistent::perturbed(&case.full.param_kinds(), &case.full.nominal(), 0.1, 3);
        let beta = base_truth(&case.k, &truth);
        let samples = exact(case.full, &truth, &trajectory, 20.0, 1.0);
        for weighting in [Weighting::Ordinary, Weighting::PerJoint] {
            let est = least_squares(
                &stack(case.base, &samples),
                &samples.stacked_tau().unwrap(),
                &case.base.param_names(),
                weighting,
            )
            .unwrap();
            for (k, (e, t)) in est.values.iter().zip(&beta).enumerate() {
                assert!(
                    (e - t).abs() <= 1e-8 * t.abs(),
                    "{} {weighting:?} {}: {e} vs truth {t}",
                    case.robot,
                    est.names[k]
                );
            }
        }
    }
}

/// Encoder quantization (20 bits) and torque noise of 1 % of each joint's peak, q̇ and q̈ from the
/// filtered q: every well-excited base parameter (σ/|value| < 1 %) lies within 3σ of the truth,
/// and a second trajectory is predicted to within 2× the noise level on every joint. The 3σ bound
/// is statistical (each parameter breaks it with probability 0.27 %, so about one noise draw in
/// eight breaks it for one of the ~50 parameters of the two arms); this draw meets it, and
/// `standard_deviations_are_calibrated` guards the standard deviations themselves.
#[test]
fn noisy_estimate_within_three_sigma_and_validates() {
    for case in cases() {
        let config = ExcitationConfig::default();
        let lim = limits(case.robot);
        let trajectory = random_trajectory(case.base, &lim, &config, 5, false).unwrap();
        let truth = consistent::perturbed(&case.full.param_kinds(), &case.full.nominal(), 0.1, 3);
        let beta = base_truth(&case.k, &truth);
        let noise = SensorNoise {
            encoder_bits: 20,
            torque_fraction: 0.01,
            seed: 12,
        };
        let (log, sigma) = measured(
            &exact(case.full, &truth, &trajectory, 1000.0, 2.0),
            &noise,
            "log",
        );
        let pre = Preprocess {
            cutoff: Some(5.0),
            order: 4,
            decimate: 10,
            filter_torque: false,
        };
        let samples = prepare(&log, &pre).unwrap();
        let est = least_squares(
            &stack(case.base, &samples),
            &samples.stacked_tau().unwrap(),
            &case.base.param_names(),
            Weighting::PerJoint,
        )
        .unwrap();
        let rel = est.relative_std_dev();
        let mut well = 0;
        for k in 0..beta.len() {
            if rel[k] < 0.01 {
                well += 1;
                let z = (est.values[k] - beta[k]) / est.std_dev[k];
                assert!(
                    z.abs() <= 3.0,
                    "{} {}: {} vs truth {}, {z:.2}σ",
                    case.robot,
                    est.names[k],
                    est.values[k],
                    beta[k]
                );
            }
        }
        assert!(
            well >= 10,
            "{}: only {well} well-excited parameters",
            case.robot
        );
        // The weights are the noise levels the residuals show.
        for j in 0..sigma.len() {
            assert!(
                (est.noise_std[j] / sigma[j] - 1.0).abs() < 0.1,
                "{} joint {j}: {} vs {}",
                case.robot,
                est.noise_std[j],
                sigma[j]
            );
        }
        let other = random_trajectory(case.base, &lim, &config, 77, false).unwrap();
        let (vlog, _) = measured(
            &exact(case.full, &truth, &other, 1000.0, 1.0),
            &SensorNoise { seed: 22, ..noise },
            "validation",
        );
        let vs = prepare(&vlog, &pre).unwrap();
        let v = validate(case.base, &est.values, &vs).unwrap();
        for j in 0..sigma.len() {
            assert!(
                v.rms[j] <= 2.0 * sigma[j],
                "{} joint {j}: validation RMS {} vs noise {}",
                case.robot,
                v.rms[j],
                sigma[j]
            );
            assert!(v.r2[j] > 0.99, "{} joint {j}: R² {}", case.robot, v.r2[j]);
        }
    }
}

/// The standard deviations are the spread of the estimates: over 8 noise draws on the Panda, the
/// errors in units of σ have mean ≈ 0 and mean square ≈ 1 (344 values: the bounds are more than
/// 3 standard errors wide).
#[test]
fn standard_deviations_are_calibrated() {
    let base = generated(PandaBase);
    let full = generated(Panda);
    let k: Vec<Vec<f64>> = PandaBase::BASE_FROM_FULL
        .iter()
        .map(|r| r.to_vec())
        .collect();
    let trajectory = random_trajectory(
        &base,
        &limits("panda"),
        &ExcitationConfig::default(),
        5,
        false,
    )
    .unwrap();
    let truth = consistent::perturbed(&full.param_kinds(), &full.nominal(), 0.1, 3);
    let beta = base_truth(&k, &truth);
    let clean = exact(&full, &truth, &trajectory, 1000.0, 2.0);
    let pre = Preprocess {
        cutoff: Some(5.0),
        order: 4,
        decimate: 10,
        filter_torque: false,
    };
    let mut z = Vec::new();
    for seed in 0..8 {
        let (log, _) = measured(
            &clean,
            &SensorNoise {
                encoder_bits: 20,
                torque_fraction: 0.01,
                seed: 100 + seed,
            },
            "log",
        );
        let samples = prepare(&log, &pre).unwrap();
        let est = least_squares(
            &stack(&base, &samples),
            &samples.stacked_tau().unwrap(),
            &base.param_names(),
            Weighting::PerJoint,
        )
        .unwrap();
        z.extend((0..beta.len()).map(|i| (est.values[i] - beta[i]) / est.std_dev[i]));
    }
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    let mean_square = z.iter().map(|x| x * x).sum::<f64>() / z.len() as f64;
    assert!(mean.abs() < 0.2, "mean error {mean:.3}σ");
    assert!(
        (0.8..1.25).contains(&mean_square),
        "mean square error {mean_square:.3}σ²"
    );
}

/// A log that does not determine a parameter is refused, naming it: at rest only gravity is
/// seen, so the first base parameter (inertia about joint 1) has a zero column.
#[test]
fn unexcited_parameter_is_named() {
    let base = generated(Ur5Base);
    let trajectory = random_trajectory(
        &base,
        &limits("ur5"),
        &ExcitationConfig::default(),
        5,
        false,
    )
    .unwrap();
    let mut samples = trajectory.samples(20.0, 1.0);
    for k in 0..samples.len() {
        samples.qd[k] = vec![0.0; 6];
        samples.qdd[k] = vec![0.0; 6];
    }
    let tau = dynreg_ident::estimate::predict(&stack(&base, &samples), &base.nominal());
    let err = least_squares(
        &stack(&base, &samples),
        &tau,
        &base.param_names(),
        Weighting::Ordinary,
    )
    .unwrap_err();
    assert!(
        err.message().contains("parameter shoulder_link.Izz")
            && err.message().contains("not excited"),
        "{err}"
    );
}
