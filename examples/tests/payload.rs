//! The physically faithful point-mass payload (the paper's §5 case) and the behaviour at a singular or
//! indefinite D̂.

use dynreg::control::law::{Controller, LawState};
use dynreg::control::nam::{Nam, NamConfig};
use dynreg::control::robust::Modifications;
use dynreg::control::{ContinuousController, SampledController};
use dynreg::sim::{self, Run, SimConfig};
use dynreg::{Manipulator, Vector};
use dynreg_examples::scenario::{self, Mode};
use dynreg_robots::planar2::Planar2;

fn finite_and_bounded<const P: usize>(run: &Run<2, P>, limit: f64) {
    for r in &run.records {
        assert!(
            r.torque.iter().all(|x| x.is_finite() && x.abs() < limit),
            "t = {}: {:?}",
            r.t,
            r.torque
        );
        assert!(r.lambda_hat.iter().all(|x| x.is_finite()));
        assert!(r.q.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn the_standard_truth_is_the_papers_payload() {
    let truth = scenario::standard_with_tip_mass(2.0);
    let idx = scenario::planar_standard_indices();
    let planar = idx.map(|i| truth[i]);
    assert_eq!(planar, [32.0, 8.5, 0.0, 5.375]);
}

#[test]
fn two_parameter_law_at_kappa_1000_goes_singular_but_stays_finite_and_bounded() {
    let config = scenario::paper_sim_config();
    let run = scenario::payload_two_parameter(
        1000.0,
        Modifications::none(),
        Mode::Sampled(1e-3),
        &config,
    )
    .unwrap();
    // As the paper's §5 says: the I2 estimate goes negative and D̂ singular within about a second.
    let first = run
        .records
        .iter()
        .find(|r| r.status.mass_matrix_fallback)
        .expect("D̂ becomes singular");
    assert!(first.t < 1.5, "first singular D̂ at {}", first.t);
    assert!(run.records.iter().any(|r| r.lambda_hat[0] < 0.0));
    // Defined behaviour: never NaN, torque bounded by what computed torque needs on this arm.
    finite_and_bounded(&run, 1000.0);
    // In continuous time the closed loop itself becomes singular there: the simulator stops with
    // an error instead of crawling or producing NaN.
    let continuous =
        scenario::payload_two_parameter(1000.0, Modifications::none(), Mode::Continuous, &config);
    match continuous {
        Err(sim::SimError::Integrator(sim::IntegratorError::StepTooSmall { t })) => {
            assert!(t < 1.5, "{t}")
        }
        other => panic!(
            "expected StepTooSmall, got {:?}",
            other.map(|r| r.records.len())
        ),
    }
}

#[test]
fn physical_projection_keeps_the_two_parameter_law_nonsingular() {
    let config = scenario::paper_sim_config();
    let mods = Modifications::physical_for::<Planar2>(0.05, 0.05);
    let run = scenario::payload_two_parameter(1000.0, mods, Mode::Sampled(1e-3), &config).unwrap();
    assert!(run.records.iter().all(|r| !r.status.mass_matrix_fallback));
    assert!(run.records.iter().all(|r| r.lambda_hat[0] >= 0.05 - 1e-12));
    finite_and_bounded(&run, 1000.0);
}

/// ‖λ̂ − λ‖ over (m, m·cx, m·cy, Izz) at time t.
fn planar_error(run: &Run<2, 10>, t: f64) -> f64 {
    let truth = scenario::standard_with_tip_mass(2.0);
    let r = run.records.iter().find(|r| r.t >= t - 1e-9).unwrap();
    scenario::planar_standard_indices()
        .iter()
        .map(|&i| (r.lambda_hat[i] - truth[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

#[test]
fn standard_parameters_converge_for_small_kappa() {
    let config = SimConfig::new(60.0, 0.01, scenario::planar_task());
    let known = dynreg::control::robust::Modifications {
        bounds: Some(scenario::payload_known_box()),
        ..Default::default()
    };
    let initial = {
        let truth = scenario::standard_with_tip_mass(2.0);
        let nominal = dynreg_robots::planar2_standard::Planar2Standard.nominal();
        scenario::planar_standard_indices()
            .iter()
            .map(|&i| (nominal[i] - truth[i]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    for kappa in [10.0, 100.0] {
        let run = scenario::payload_standard(kappa, known, Mode::Continuous, &config).unwrap();
        finite_and_bounded(&run, 1000.0);
        let (e20, e60) = (planar_error(&run, 20.0), planar_error(&run, 60.0));
        assert!(e20 < 0.05 * initial, "κ {kappa}: {e20} of {initial}");
        assert!(e60 < 1e-3 * initial, "κ {kappa}: {e60} of {initial}");
        let late = sim::window(&run.records, 55.0, 60.0, None);
        assert!(late.task_rms < 1e-4, "κ {kappa}: {}", late.task_rms);
    }
    // κ = 1 is slower but heads the same way.
    let slow = scenario::payload_standard(1.0, known, Mode::Continuous, &config).unwrap();
    assert!(planar_error(&slow, 60.0) < 0.5 * planar_error(&slow, 10.0));
    // Large κ does not converge in the same time (it drags λ̂ along the null space of H).
    let fast = scenario::payload_standard(1000.0, known, Mode::Continuous, &config).unwrap();
    assert!(planar_error(&fast, 60.0) > 100.0 * planar_error(&run_at(100.0, &config), 60.0));
}

fn run_at(kappa: f64, config: &SimConfig<2>) -> Run<2, 10> {
    let known = dynreg::control::robust::Modifications {
        bounds: Some(scenario::payload_known_box()),
        ..Default::default()
    };
    scenario::payload_standard(kappa, known, Mode::Continuous, config).unwrap()
}

#[test]
fn indefinite_mass_matrix_holds_adaptation_and_uses_the_fallback() {
    // D22 = I2 + m2 l2²/4 < 0 for λ̂ = [−5, 30]: D̂ indefinite everywhere.
    let bad = scenario::paper_lambda(-5.0, 30.0);
    let fallback = scenario::paper_initial();
    let mut cfg = NamConfig::new(scenario::paper_gains(), 1000.0, bad);
    cfg.fallback_lambda = fallback;
    let q = Vector::<2>::new(0.4, 0.9);
    let qd = Vector::<2>::new(0.3, -0.2);

    let mut nam = Controller::new(Nam::new(Planar2, cfg).unwrap(), scenario::paper_reference());
    let mut state = vec![0.0; nam.state_len()];
    let mut derivative = vec![0.0; nam.state_len()];
    nam.initial_state(0.0, &q, &qd, &mut state);
    let out = nam.evaluate(0.5, &q, &qd, &state, &mut derivative);
    assert!(out.status.mass_matrix_fallback);
    assert_eq!(&derivative[..2], &[0.0, 0.0], "adaptation held");
    // The torque is computed torque at the fallback parameters.
    // In the paper's form q_d starts at rest, so v is the reference's own.
    let s = dynreg::control::nam::NamState::<2, 2>::read(&state);
    assert_eq!((s.ref_q, s.ref_v), (Vector::zeros(), Vector::zeros()));
    let v = scenario::v_ext(0.5);
    let u = scenario::paper_gains().feedback(&q, &qd) + v;
    let expected = Planar2.mass_matrix(&q, &fallback) * u
        + Planar2.coriolis_and_friction(&q, &qd, &fallback)
        + Planar2.gravity(&q, &fallback);
    assert!((out.torque - expected).norm() < 1e-9 * expected.norm());

    // Sampled: the update is refused, λ̂ stays, the torque is finite.
    let nam = Controller::new(Nam::new(Planar2, cfg).unwrap(), scenario::paper_reference());
    let mut sampled = nam.sampled(1e-3).unwrap();
    sampled.reset(0.0, &q, &qd);
    for k in 0..100 {
        let out = sampled.step(k as f64 * 1e-3, &q, &qd);
        assert!(out.status.mass_matrix_fallback);
        assert_eq!(out.lambda_hat, bad);
        assert!(out.torque.iter().all(|x| x.is_finite()));
    }
    // A non-finite measurement: zero torque, flagged, state unchanged.
    let before = *sampled.state();
    let out = sampled.step(0.2, &Vector::<2>::new(f64::NAN, 0.0), &qd);
    assert!(out.status.input_not_finite);
    assert_eq!(out.torque, Vector::<2>::zeros());
    assert_eq!(*sampled.state(), before);
}
