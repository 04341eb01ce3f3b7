//! Slotine–Li, composite and the robust modifications on a closed-form pendulum:
//! τ = (J + J_m)q̈ + b q̇ + (m l) g sin q, λ = [J, m l, b], J_m = 0.1 kg·m² known (motor).

use dynreg::control::composite::{Composite, CompositeConfig, Estimator};
use dynreg::control::law::{ConfigError, Controller};
use dynreg::control::reference::{JointSample, JointTrajectory, TaskSelection};
use dynreg::control::robust::ModificationError;
use dynreg::control::robust::{DeadZone, Leakage, Modifications, ParameterBox, Saturation};
use dynreg::control::slotine_li::{SlotineLi, SlotineLiConfig};
use dynreg::control::{ContinuousController, SampledController};
use dynreg::sim::{self, Plant, SimConfig};
use dynreg::{Axis, InertiaEntry, Manipulator, Matrix, ParamKind, Vector};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

const G: f64 = 9.81;
const MOTOR: f64 = 0.1;

#[derive(Clone, Copy, Debug)]
struct Pendulum;

impl Manipulator<1, 3> for Pendulum {
    const NAME: &'static str = "pendulum";
    const JOINT_NAMES: [&'static str; 1] = ["joint"];
    const PARAM_NAMES: [&'static str; 3] = ["link.j_pivot", "link.ml", "joint.viscous"];
    const PARAM_KINDS: [ParamKind; 3] = [
        ParamKind::Inertia {
            body: 1,
            entry: InertiaEntry::Zz,
        },
        ParamKind::FirstMoment {
            body: 1,
            axis: Axis::X,
        },
        ParamKind::Viscous { joint: 0 },
    ];
    const NOMINAL: [f64; 3] = [1.0, 2.0, 0.5];

    fn inverse_dynamics(
        &self,
        q: &Vector<1>,
        qd: &Vector<1>,
        qdd: &Vector<1>,
        l: &Vector<3>,
    ) -> Vector<1> {
        Vector::<1>::new((l[0] + MOTOR) * qdd[0] + l[2] * qd[0] + l[1] * G * q[0].sin())
    }
    fn mass_matrix(&self, _q: &Vector<1>, l: &Vector<3>) -> Matrix<1, 1> {
        Matrix::<1, 1>::new(l[0] + MOTOR)
    }
    fn coriolis_and_friction(&self, _q: &Vector<1>, qd: &Vector<1>, l: &Vector<3>) -> Vector<1> {
        Vector::<1>::new(l[2] * qd[0])
    }
    fn coriolis_matrix(&self, _q: &Vector<1>, _qd: &Vector<1>, _l: &Vector<3>) -> Matrix<1, 1> {
        Matrix::zeros()
    }
    fn gravity(&self, q: &Vector<1>, l: &Vector<3>) -> Vector<1> {
        Vector::<1>::new(l[1] * G * q[0].sin())
    }
    fn regressor_mass_times(&self, _q: &Vector<1>, u: &Vector<1>) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(u[0], 0.0, 0.0)
    }
    fn regressor_coriolis_and_friction(&self, _q: &Vector<1>, qd: &Vector<1>) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(0.0, 0.0, qd[0])
    }
    fn regressor_gravity(&self, q: &Vector<1>) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(0.0, G * q[0].sin(), 0.0)
    }
    fn regressor(&self, q: &Vector<1>, qd: &Vector<1>, u: &Vector<1>) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(u[0], G * q[0].sin(), qd[0])
    }
    fn known(&self, _q: &Vector<1>, _qd: &Vector<1>, u: &Vector<1>) -> Vector<1> {
        Vector::<1>::new(MOTOR * u[0])
    }
    fn regressor_slotine_li(
        &self,
        q: &Vector<1>,
        qd: &Vector<1>,
        _qd_r: &Vector<1>,
        qdd_r: &Vector<1>,
    ) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(qdd_r[0], G * q[0].sin(), qd[0])
    }
    fn known_slotine_li(
        &self,
        _q: &Vector<1>,
        _qd: &Vector<1>,
        _qd_r: &Vector<1>,
        qdd_r: &Vector<1>,
    ) -> Vector<1> {
        Vector::<1>::new(MOTOR * qdd_r[0])
    }
    fn tip_pose(&self, q: &Vector<1>) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(q[0].sin(), -q[0].cos(), 0.0),
            UnitQuaternion::identity(),
        )
    }
    fn tip_jacobian(&self, q: &Vector<1>) -> Matrix<6, 1> {
        Matrix::<6, 1>::from_column_slice(&[q[0].cos(), q[0].sin(), 0.0, 0.0, 0.0, 1.0])
    }
    fn tip_jacobian_dot_qd(&self, q: &Vector<1>, qd: &Vector<1>) -> Vector<6> {
        let w2 = qd[0] * qd[0];
        Vector::<6>::from_column_slice(&[-q[0].sin() * w2, q[0].cos() * w2, 0.0, 0.0, 0.0, 0.0])
    }
}

fn truth() -> Vector<3> {
    Vector::<3>::new(1.0, 2.0, 0.5)
}

fn wrong() -> Vector<3> {
    Vector::<3>::new(0.6, 1.2, 0.1)
}

/// Two frequencies: persistently exciting for the three parameters.
fn desired(t: f64) -> JointSample<1> {
    let (a, w1, b, w2) = (0.8, 1.0, 0.4, 2.7);
    JointSample {
        q: Vector::<1>::new(a * (w1 * t).sin() + b * (w2 * t).sin()),
        qd: Vector::<1>::new(a * w1 * (w1 * t).cos() + b * w2 * (w2 * t).cos()),
        qdd: Vector::<1>::new(-a * w1 * w1 * (w1 * t).sin() - b * w2 * w2 * (w2 * t).sin()),
    }
}

type Reference = JointTrajectory<fn(f64) -> JointSample<1>>;

fn reference() -> Reference {
    JointTrajectory(desired as fn(f64) -> JointSample<1>)
}

type Shell<L> = Controller<L, Reference, 1, 3>;

fn slotine_li(cfg: SlotineLiConfig<1, 3>) -> Result<Shell<SlotineLi<Pendulum, 1, 3>>, ConfigError> {
    Ok(Controller::new(SlotineLi::new(Pendulum, cfg)?, reference()))
}

fn composite(cfg: CompositeConfig<1, 3>) -> Result<Shell<Composite<Pendulum, 1, 3>>, ConfigError> {
    Ok(Controller::new(Composite::new(Pendulum, cfg)?, reference()))
}

fn sl_config() -> SlotineLiConfig<1, 3> {
    SlotineLiConfig::new(4.0, 6.0, 2.0, wrong())
}

fn sim_config(t_end: f64) -> SimConfig<1> {
    SimConfig::new(t_end, 0.01, TaskSelection::new([0]).unwrap())
}

#[test]
fn slotine_li_lyapunov_function_never_increases() {
    let cfg = sl_config();
    let mut law = slotine_li(cfg).unwrap();
    let plant = Plant::new(Pendulum, truth());
    let q0 = Vector::<1>::new(0.5);
    let run =
        sim::run_continuous(&plant, &mut law, &q0, &Vector::zeros(), &sim_config(10.0)).unwrap();
    let lyapunov = |r: &sim::Record<1, 3>| {
        let d = desired(r.t);
        let e = r.q[0] - d.q[0];
        let s = (r.qd[0] - d.qd[0]) + 4.0 * e;
        let tilde = r.lambda_hat - truth();
        0.5 * (truth()[0] + MOTOR) * s * s + 0.5 * tilde.component_div(&cfg.gamma).dot(&tilde)
    };
    let v: Vec<f64> = run.records.iter().map(lyapunov).collect();
    assert!(
        v[0] > 0.1,
        "the run starts away from the truth: V(0) = {}",
        v[0]
    );
    for (k, pair) in v.windows(2).enumerate() {
        assert!(
            pair[1] <= pair[0] + 1e-9 * v[0],
            "V rose at sample {k}: {} -> {}",
            pair[0],
            pair[1]
        );
    }
    assert!(v.last().unwrap() < &(0.2 * v[0]));
}

#[test]
fn sampled_slotine_li_tracks_and_learns() {
    let law = slotine_li(sl_config()).unwrap();
    let mut sampled = law.sampled(1e-3).unwrap();
    assert_eq!(sampled.period(), 1e-3);
    let plant = Plant::new(Pendulum, truth());
    let run = sim::run_sampled(
        &plant,
        &mut sampled,
        &Vector::<1>::new(0.5),
        &Vector::zeros(),
        &sim_config(30.0),
    )
    .unwrap();
    let last = run.records.last().unwrap();
    assert!(last.joint_error() < 1e-3, "error {}", last.joint_error());
    let start = (wrong() - truth()).norm();
    assert!((last.lambda_hat - truth()).norm() < 0.1 * start);
}

fn composite_config(estimator: Estimator) -> CompositeConfig<1, 3> {
    let mut cfg = CompositeConfig::new(sl_config(), estimator);
    cfg.filter_bandwidth = 5.0;
    cfg
}

#[test]
fn composite_least_squares_identifies_the_parameters() {
    let estimator = Estimator::LeastSquares {
        initial_gain: 5.0,
        forgetting: 0.2,
        max_trace: 5.0 * 6.0,
    };
    for sampled in [false, true] {
        let law = composite(composite_config(estimator)).unwrap();
        let plant = Plant::new(Pendulum, truth());
        let q0 = Vector::<1>::new(0.5);
        let run = if sampled {
            let mut c = law.sampled(1e-3).unwrap();
            sim::run_sampled(&plant, &mut c, &q0, &Vector::zeros(), &sim_config(20.0))
        } else {
            let mut c = law;
            sim::run_continuous(&plant, &mut c, &q0, &Vector::zeros(), &sim_config(20.0))
        }
        .unwrap();
        let last = run.records.last().unwrap();
        let relative = (last.lambda_hat - truth()).norm() / truth().norm();
        // Continuous time is exact up to integration; the sampled filters carry an O(h) bias.
        let tolerance = if sampled { 1e-2 } else { 1e-4 };
        assert!(
            relative < tolerance,
            "sampled = {sampled}: relative error {relative}"
        );
    }
}

#[test]
fn composite_gradient_beats_slotine_li_on_parameter_error() {
    let plant = Plant::new(Pendulum, truth());
    let q0 = Vector::<1>::new(0.5);
    let mut sl = slotine_li(sl_config()).unwrap();
    let sl_run =
        sim::run_continuous(&plant, &mut sl, &q0, &Vector::zeros(), &sim_config(10.0)).unwrap();
    let mut composite = composite(composite_config(Estimator::Gradient {
        prediction_weight: 20.0,
    }))
    .unwrap();
    let c_run = sim::run_continuous(
        &plant,
        &mut composite,
        &q0,
        &Vector::zeros(),
        &sim_config(10.0),
    )
    .unwrap();
    let err = |r: &sim::Run<1, 3>| (r.records.last().unwrap().lambda_hat - truth()).norm();
    assert!(
        err(&c_run) < 0.5 * err(&sl_run),
        "{} vs {}",
        err(&c_run),
        err(&sl_run)
    );
}

#[test]
fn box_projection_holds_the_estimate_in_its_box() {
    let mut cfg = sl_config();
    let lower = Vector::<3>::new(0.5, 1.0, 0.0);
    let upper = Vector::<3>::new(0.8, 1.5, 0.3);
    cfg.modifications.bounds = Some(ParameterBox { lower, upper });
    let plant = Plant::new(Pendulum, truth());
    let q0 = Vector::<1>::new(0.5);
    for sampled in [false, true] {
        let law = slotine_li(cfg).unwrap();
        let run = if sampled {
            let mut c = law.sampled(1e-3).unwrap();
            sim::run_sampled(&plant, &mut c, &q0, &Vector::zeros(), &sim_config(10.0))
        } else {
            let mut c = law;
            sim::run_continuous(&plant, &mut c, &q0, &Vector::zeros(), &sim_config(10.0))
        }
        .unwrap();
        // Sampled: clamped exactly. Continuous: the rate is projected where λ̂ is on the face,
        // so λ̂ can pass it by what one integrator step carries (≈ 1e-7 at these tolerances).
        let slack = if sampled { 1e-12 } else { 1e-6 };
        for r in &run.records {
            for i in 0..3 {
                assert!(
                    r.lambda_hat[i] >= lower[i] - slack && r.lambda_hat[i] <= upper[i] + slack,
                    "sampled = {sampled}, t = {}: {:?}",
                    r.t,
                    r.lambda_hat
                );
            }
        }
        assert!(run.records.iter().any(|r| r.status.adaptation_projected));
    }
    // Not vacuous: without the box the same run leaves it (the truth lies outside).
    let mut free = slotine_li(sl_config()).unwrap();
    let run =
        sim::run_continuous(&plant, &mut free, &q0, &Vector::zeros(), &sim_config(10.0)).unwrap();
    assert!(
        run.records
            .iter()
            .any(|r| r.lambda_hat[0] > upper[0] + 0.05)
    );
}

#[test]
fn dead_zone_stops_adaptation_inside_its_width() {
    let mut cfg = sl_config();
    // Wider than any sliding error of this run: nothing adapts.
    cfg.modifications.dead_zone = Some(DeadZone { width: 100.0 });
    let mut law = slotine_li(cfg).unwrap();
    let plant = Plant::new(Pendulum, truth());
    let run = sim::run_continuous(
        &plant,
        &mut law,
        &Vector::<1>::new(0.5),
        &Vector::zeros(),
        &sim_config(3.0),
    )
    .unwrap();
    assert!(run.records.iter().all(|r| r.lambda_hat == wrong()));
}

#[test]
fn leakage_pulls_toward_its_center_without_excitation() {
    let mut cfg = sl_config();
    cfg.gamma = Vector::repeat(1e-12);
    let center = Vector::<3>::new(0.9, 1.9, 0.4);
    cfg.modifications.leakage = Some(Leakage {
        sigma: 2.0,
        center,
        threshold: 0.0,
    });
    let mut sampled = slotine_li(cfg).unwrap().sampled(1e-3).unwrap();
    let plant = Plant::new(Pendulum, truth());
    let run = sim::run_sampled(
        &plant,
        &mut sampled,
        &Vector::<1>::new(0.0),
        &Vector::zeros(),
        &sim_config(5.0),
    )
    .unwrap();
    // λ̂ − c decays as (1 − σh)^k ≈ e^{−σt}: at t = 5 s, e^{−10}.
    let last = run.records.last().unwrap().lambda_hat;
    let expected = (wrong() - center) * (1.0_f64 - 2.0e-3).powi(5000);
    assert!(((last - center) - expected).amax() < 1e-6, "{last:?}");
}

#[test]
fn saturation_clips_the_torque_and_holds_adaptation() {
    let mut cfg = sl_config();
    cfg.modifications.saturation = Some(Saturation {
        limit: Vector::<1>::new(1.0),
        hold_adaptation: true,
    });
    let mut law = slotine_li(cfg).unwrap();
    let mut state = vec![0.0; law.state_len()];
    let mut derivative = vec![0.0; law.state_len()];
    let q = Vector::<1>::new(1.0);
    law.initial_state(0.0, &q, &Vector::zeros(), &mut state);
    let out = law.evaluate(0.0, &q, &Vector::zeros(), &state, &mut derivative);
    assert!(out.status.torque_saturated);
    assert_eq!(out.torque.amax(), 1.0);
    // The λ̂ part of the derivative (first P entries) is held at zero.
    assert_eq!(&derivative[..3], &[0.0, 0.0, 0.0]);
    // Without the hold, the same evaluation adapts.
    let mut cfg = sl_config();
    cfg.modifications = Modifications {
        saturation: Some(Saturation {
            limit: Vector::<1>::new(1.0),
            hold_adaptation: false,
        }),
        ..Modifications::none()
    };
    let mut law = slotine_li(cfg).unwrap();
    law.evaluate(0.0, &q, &Vector::zeros(), &state, &mut derivative);
    assert!(derivative[..3].iter().any(|x| *x != 0.0));
}

#[test]
fn non_finite_measurements_give_zero_torque_and_no_adaptation() {
    let law = slotine_li(sl_config()).unwrap();
    let mut sampled = law.sampled(1e-3).unwrap();
    let out = sampled.step(0.0, &Vector::<1>::new(f64::NAN), &Vector::zeros());
    assert!(out.status.input_not_finite);
    assert_eq!(out.torque, Vector::<1>::zeros());
    assert_eq!(sampled.state().lambda_hat, wrong());
    let law = composite(composite_config(Estimator::Gradient {
        prediction_weight: 1.0,
    }))
    .unwrap();
    let mut sampled = law.sampled(1e-3).unwrap();
    let out = sampled.step(0.0, &Vector::zeros(), &Vector::<1>::new(f64::INFINITY));
    assert!(out.status.input_not_finite);
    assert!(out.torque.iter().all(|x| x.is_finite()));
}

#[test]
fn invalid_configurations_are_refused() {
    let mut cfg = sl_config();
    cfg.kd = Matrix::<1, 1>::new(-1.0);
    assert_eq!(slotine_li(cfg).err(), Some(ConfigError::Gains));
    let mut cfg = sl_config();
    cfg.gamma[1] = 0.0;
    assert_eq!(slotine_li(cfg).err(), Some(ConfigError::AdaptationGain));
    let mut cfg = sl_config();
    cfg.lambda_hat0[2] = f64::NAN;
    assert_eq!(slotine_li(cfg).err(), Some(ConfigError::InitialEstimate));
    let mut cfg = sl_config();
    cfg.modifications.dead_zone = Some(DeadZone { width: -1.0 });
    assert_eq!(
        slotine_li(cfg).err(),
        Some(ConfigError::Modifications(ModificationError::DeadZone))
    );
    let mut c = composite_config(Estimator::Gradient {
        prediction_weight: 1.0,
    });
    c.filter_bandwidth = 0.0;
    assert_eq!(composite(c).err(), Some(ConfigError::Estimator));
    let law = slotine_li(sl_config()).unwrap();
    assert_eq!(law.sampled(0.0).err(), Some(ConfigError::Period));
}

/// Through the shared trait, as a program that picks the law at run time holds it: `estimate()`
/// is the λ̂ after the step's update, while the output carries the estimate the torque used
/// (Slotine–Li updates after its torque, so it is one update behind).
#[test]
fn the_current_estimate_is_readable_through_the_shared_trait() {
    let mut laws: Vec<Box<dyn SampledController<1, 3>>> = vec![
        Box::new(slotine_li(sl_config()).unwrap().sampled(1e-3).unwrap()),
        Box::new(
            composite(composite_config(Estimator::LeastSquares {
                initial_gain: 1.0,
                forgetting: 0.1,
                max_trace: 10.0,
            }))
            .unwrap()
            .sampled(1e-3)
            .unwrap(),
        ),
    ];
    for law in &mut laws {
        let q0 = Vector::<1>::new(0.3);
        law.reset(0.0, &q0, &Vector::zeros());
        assert_eq!(law.estimate(), wrong());
        let mut used = Vec::new();
        let mut current = Vec::new();
        for k in 0..50 {
            let t = k as f64 * 1e-3;
            let q = Vector::<1>::new(0.3 + 0.1 * t);
            let out = law.step(t, &q, &Vector::<1>::new(0.1));
            used.push(out.lambda_hat);
            current.push(law.estimate());
        }
        assert_eq!(used[0], wrong());
        assert_ne!(current[0], wrong(), "the first step adapts");
        for k in 1..50 {
            assert_eq!(used[k], current[k - 1], "step {k}");
        }
    }
}

/// One reference resolver: in the paper's form (q_d = H_t(v)) every law's sampled q_d is the
/// same discretized filter response, whatever the law does with it.
#[test]
fn every_law_tracks_the_same_reference() {
    use dynreg::control::computed_torque::ComputedTorque;
    use dynreg::control::gains::Gains;
    use dynreg::control::reference::ExternalInput;
    let gains = Gains::<1>::decoupled(3.0, 0.8).unwrap();
    let v = |t: f64| Vector::<1>::new(2.0 * t.sin());
    let input = || ExternalInput(v);
    let mut sl = sl_config();
    sl.reference_gains = Some(gains);
    let mut laws: Vec<Box<dyn SampledController<1, 3>>> = vec![
        Box::new(
            Controller::new(SlotineLi::new(Pendulum, sl).unwrap(), input())
                .sampled(1e-2)
                .unwrap(),
        ),
        Box::new(
            Controller::new(
                Composite::new(
                    Pendulum,
                    CompositeConfig::new(
                        sl,
                        Estimator::Gradient {
                            prediction_weight: 1.0,
                        },
                    ),
                )
                .unwrap(),
                input(),
            )
            .sampled(1e-2)
            .unwrap(),
        ),
        Box::new(
            Controller::new(
                ComputedTorque::new(Pendulum, gains, truth()).unwrap(),
                input(),
            )
            .sampled(1e-2)
            .unwrap(),
        ),
        Box::new(
            Controller::new(
                dynreg::control::nam::Nam::new(
                    Pendulum,
                    dynreg::control::nam::NamConfig::new(gains, 1.0, wrong()),
                )
                .unwrap(),
                input(),
            )
            .sampled(1e-2)
            .unwrap(),
        ),
    ];
    let filter = dynreg::control::filters::DiscreteFilter::sampled_loop(&gains, 1e-2).unwrap();
    let (mut p, mut w) = (Vector::<1>::zeros(), Vector::<1>::zeros());
    let mut expected = Vec::new();
    for k in 0..300 {
        expected.push(p);
        (p, w) = filter.step(&p, &w, &v(k as f64 * 1e-2));
    }
    assert!(
        expected.iter().any(|p| p[0].abs() > 0.1),
        "the reference moves"
    );
    for (i, law) in laws.iter_mut().enumerate() {
        for (k, want) in expected.iter().enumerate() {
            let t = k as f64 * 1e-2;
            // Any measurement: q_d does not depend on it.
            let q = Vector::<1>::new(0.5 * (3.0 * t).cos());
            let out = law.step(t, &q, &Vector::zeros());
            assert_eq!(out.q_desired, *want, "law {i}, step {k}");
        }
    }
}
