//! Nam's law on the paper's arm: its configuration errors, its flat state, and the perturbed
//! linear model (2.13), where ξ = H·Δλ holds exactly and ‖Δλ‖ never increases (the paper's §5).
use dynreg::control::gains::Gains;
use dynreg::control::law::{ConfigError, Controller, LawState};
use dynreg::control::nam::{AdaptationForm, Nam, NamConfig, NamState};
use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg::sim::{DormandPrince, Tolerances};
use dynreg::{Manipulator, Matrix, Vector};
use dynreg_examples::scenario;
use dynreg_robots::planar2::Planar2;

#[test]
fn configuration_errors_are_reported() {
    let g = scenario::paper_gains();
    let l = scenario::paper_initial();
    assert_eq!(
        Nam::new(Planar2, NamConfig::new(g, -1.0, l)).err(),
        Some(ConfigError::AdaptationGain)
    );
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut cfg = NamConfig::new(g, 1.0, l);
        cfg.gamma[1] = bad;
        assert_eq!(
            Nam::new(Planar2, cfg).err(),
            Some(ConfigError::AdaptationGain),
            "metric {bad}"
        );
    }
    let mut cfg = NamConfig::new(g, 1.0, l);
    cfg.delta0 = 0.0;
    assert_eq!(
        Nam::new(Planar2, cfg).err(),
        Some(ConfigError::Regularization)
    );
    let cfg = NamConfig::new(g, 1.0, Vector::<2>::new(f64::NAN, 1.0));
    assert_eq!(
        Nam::new(Planar2, cfg).err(),
        Some(ConfigError::InitialEstimate)
    );
    let mut cfg = NamConfig::new(g, 1.0, l);
    cfg.fallback_lambda[1] = f64::INFINITY;
    assert_eq!(Nam::new(Planar2, cfg).err(), Some(ConfigError::Fallback));
    let mut cfg = NamConfig::new(g, 1.0, l);
    cfg.min_pivot_ratio = -1.0;
    assert_eq!(Nam::new(Planar2, cfg).err(), Some(ConfigError::PivotRatio));
    let nam = || {
        Controller::new(
            Nam::new(Planar2, NamConfig::new(g, 1.0, l)).unwrap(),
            scenario::paper_reference(),
        )
    };
    assert_eq!(nam().sampled(-1.0).err(), Some(ConfigError::Period));
    assert_eq!(nam().sampled(f64::NAN).err(), Some(ConfigError::Period));
    // ω = √2 per joint: the sampled loop is unstable for h beyond about 1.4 s.
    assert_eq!(nam().sampled(10.0).err(), Some(ConfigError::PeriodTooLong));
    assert!(nam().sampled(1e-3).is_ok());
}

#[test]
fn state_round_trips_through_its_flat_form() {
    let mut s = NamState::<2, 2>::zeros();
    let mut counter = 0.0;
    let mut next = || {
        counter += 1.0;
        counter
    };
    s.lambda_hat = Vector::<2>::from_fn(|_, _| next());
    s.chi_q = Matrix::<2, 2>::from_fn(|_, _| next());
    s.chi_v = Matrix::<2, 2>::from_fn(|_, _| next());
    s.free_q = Vector::<2>::from_fn(|_, _| next());
    s.r = Matrix::<2, 2>::from_fn(|_, _| next());
    let mut flat = vec![0.0; NamState::<2, 2>::LEN];
    s.write(&mut flat);
    assert_eq!(NamState::<2, 2>::read(&flat), s);
}

/// The law's continuous-time evaluation and state derivative, as a closure.
type LawDerivative<'a> = dyn FnMut(
        f64,
        &Vector<2>,
        &Vector<2>,
        &NamState<2, 2>,
    ) -> (dynreg::control::nam::NamEvaluation<2, 2>, NamState<2, 2>)
    + 'a;

/// Integrates the perturbed linear model ẋ = Acl x + B(v + Ψ̄Δλ), Δλ = λ̂ − λ, with the law, and
/// checks ξ = HΔλ and the monotone decrease of ‖Δλ‖ along the way.
fn perturbed_linear_model(form: AdaptationForm, reference_is_joint: bool) {
    let truth = scenario::paper_truth();
    let mut cfg = NamConfig::new(scenario::paper_gains(), 50.0, scenario::paper_initial());
    cfg.form = form;
    let joint = |t: f64| JointSample {
        q: Vector::<2>::new(0.5 + 0.4 * t.sin(), 1.0 + 0.3 * (1.3 * t).cos()),
        qd: Vector::<2>::new(0.4 * t.cos(), -0.39 * (1.3 * t).sin()),
        qdd: Vector::<2>::new(-0.4 * t.sin(), -0.507 * (1.3 * t).cos()),
    };
    let q0 = Vector::<2>::new(0.9, 0.7);
    let qd0 = Vector::<2>::new(0.1, -0.2);
    let check = |nam: &mut LawDerivative<'_>, initial: NamState<2, 2>| {
        let n = NamState::<2, 2>::LEN;
        let mut y = vec![0.0; 4 + n];
        y[..2].copy_from_slice(q0.as_slice());
        y[2..4].copy_from_slice(qd0.as_slice());
        initial.write(&mut y[4..]);
        let mut integrator = DormandPrince::new(
            Tolerances {
                rtol: 1e-10,
                atol: 1e-12,
                max_step: 0.01,
            },
            4 + n,
        );
        let mut previous = (initial.lambda_hat - truth).norm();
        let mut worst_identity = 0.0_f64;
        for k in 1..=300 {
            let (t0, t1) = ((k - 1) as f64 * 0.02, k as f64 * 0.02);
            integrator
                .integrate(
                    |t, yy, dy| {
                        let q = Vector::<2>::new(yy[0], yy[1]);
                        let qd = Vector::<2>::new(yy[2], yy[3]);
                        let s = NamState::<2, 2>::read(&yy[4..]);
                        let (ev, ds) = nam(t, &q, &qd, &s);
                        let qdd = ev.u + ev.psi * (s.lambda_hat - truth);
                        dy[..2].copy_from_slice(qd.as_slice());
                        dy[2..4].copy_from_slice(qdd.as_slice());
                        ds.write(&mut dy[4..]);
                    },
                    t0,
                    t1,
                    &mut y,
                )
                .unwrap();
            let q = Vector::<2>::new(y[0], y[1]);
            let qd = Vector::<2>::new(y[2], y[3]);
            let s = NamState::<2, 2>::read(&y[4..]);
            let (ev, _) = nam(t1, &q, &qd, &s);
            assert!(ev.output.status.is_ok());
            if form == AdaptationForm::Riccati {
                // (3.12) integrated keeps R = (HHᵀ + δ0 I)⁻¹.
                let direct = (s.chi_q * s.chi_q.transpose() + Matrix::<2, 2>::identity() * 1e-3)
                    .try_inverse()
                    .unwrap();
                let gap = (s.r - direct).norm() / direct.norm();
                assert!(
                    gap < 1e-6,
                    "t = {t1}: relative ‖R − (HHᵀ + δ0 I)⁻¹‖ = {gap}"
                );
            }
            let identity = (ev.xi - s.chi_q * (s.lambda_hat - truth)).norm();
            worst_identity = worst_identity.max(identity);
            let error = (s.lambda_hat - truth).norm();
            assert!(
                error <= previous + 1e-9,
                "t = {t1}: ‖Δλ‖ {error} > {previous}"
            );
            previous = error;
        }
        assert!(worst_identity < 1e-7, "max ‖ξ − HΔλ‖ = {worst_identity}");
        // And the estimate has moved a good way toward the truth.
        assert!(
            previous < 0.5 * (scenario::paper_initial() - truth).norm(),
            "{previous}"
        );
    };
    let fallback = cfg.fallback_lambda;
    let nam = Nam::new(Planar2, cfg).unwrap();
    if reference_is_joint {
        let mut nam = Controller::new(nam, JointTrajectory(joint));
        let initial = nam.initial(0.0, &q0, &qd0);
        check(
            &mut |t, q, qd, s| {
                let desired = nam.desired(t, s);
                let ev = nam.law().evaluate_law(q, qd, &desired, s, &fallback);
                (ev, nam.derivative(t, q, qd, s).1)
            },
            initial,
        );
    } else {
        let mut nam = Controller::new(nam, scenario::paper_reference());
        let initial = nam.initial(0.0, &q0, &qd0);
        check(
            &mut |t, q, qd, s| {
                let desired = nam.desired(t, s);
                let ev = nam.law().evaluate_law(q, qd, &desired, s, &fallback);
                (ev, nam.derivative(t, q, qd, s).1)
            },
            initial,
        );
    }
}

#[test]
fn on_the_perturbed_linear_model_xi_is_h_times_the_error_and_the_error_never_grows() {
    perturbed_linear_model(AdaptationForm::Direct, false);
    perturbed_linear_model(AdaptationForm::Riccati, false);
    perturbed_linear_model(AdaptationForm::Direct, true);
}

#[test]
fn gains_other_than_the_papers_work_too() {
    // A coupled Hurwitz K: the adaptive run still finds the truth.
    let gains = Gains::new(
        Matrix::<2, 2>::new(-4.0, 0.5, 0.2, -3.0),
        Matrix::<2, 2>::new(-4.0, 0.0, 0.3, -3.5),
    )
    .unwrap();
    let nam = Nam::new(
        Planar2,
        NamConfig::new(gains, 1000.0, scenario::paper_initial()),
    )
    .unwrap();
    let mut nam = Controller::new(nam, scenario::paper_reference());
    let run = dynreg::sim::run_continuous(
        &scenario::paper_plant(),
        &mut nam,
        &scenario::q0(),
        &Vector::zeros(),
        &scenario::paper_sim_config(),
    )
    .unwrap();
    let last = run.records.last().unwrap();
    assert!((last.lambda_hat - scenario::paper_truth()).norm() < 1e-4);
}

/// The sampled law on the sampled perturbed linear model: the double integrator under a
/// zero-order hold with acceleration u_k + Ψ̄_k(λ̂_k − λ), u_k = K x_k + v_k, Ψ̄_k evaluated where
/// the law evaluates it (`point`). There the sampled-loop filters are exact, so ξ_k = H_k Δλ_k
/// and the implicit update contracts ‖Δλ‖ at every step for any κh, while forward Euler at
/// κh = 5 diverges.
fn sampled_linear_model(
    update: dynreg::control::nam::DiscreteUpdate,
    point: dynreg::control::nam::EvaluationPoint,
    kappa: f64,
    h: f64,
) -> Vec<f64> {
    use dynreg::control::SampledController;
    let truth = scenario::paper_truth();
    let gains = scenario::paper_gains();
    let mut cfg = NamConfig::new(gains, kappa, scenario::paper_initial());
    cfg.update = update;
    cfg.evaluation_point = point;
    let nam = Nam::new(Planar2, cfg).unwrap();
    let mut sampled = Controller::new(nam, scenario::paper_reference())
        .sampled(h)
        .unwrap();
    let (mut q, mut qd) = (scenario::q0(), Vector::<2>::zeros());
    sampled.reset(0.0, &q, &qd);
    let mut errors = vec![(scenario::paper_initial() - truth).norm()];
    for k in 0..(4.0 / h) as usize {
        let t = k as f64 * h;
        let out = sampled.step(t, &q, &qd);
        let lambda = out.lambda_hat;
        if !lambda.iter().all(|x| x.is_finite()) || out.status.mass_matrix_fallback {
            errors.push(f64::INFINITY);
            break;
        }
        let u = gains.feedback(&q, &qd) + scenario::v_ext(t);
        let (qe, qde) = point.state(&q, &qd, &u, h);
        let d = Planar2.mass_matrix(&qe, &lambda);
        let psi = d
            .cholesky()
            .unwrap()
            .solve(&Planar2.regressor(&qe, &qde, &u));
        let a = u + psi * (lambda - truth);
        q += qd * h + a * (0.5 * h * h);
        qd += a * h;
        errors.push((lambda - truth).norm());
    }
    errors
}

#[test]
fn sampled_law_on_the_sampled_linear_model_is_stable_for_large_kappa_h() {
    use dynreg::control::nam::{DiscreteUpdate, EvaluationPoint};
    for point in [EvaluationPoint::Sample, EvaluationPoint::PredictedMidpoint] {
        for (kappa, h) in [(1000.0, 5e-3), (1000.0, 2e-2), (50.0, 1e-3)] {
            let errors = sampled_linear_model(DiscreteUpdate::Implicit, point, kappa, h);
            for pair in errors.windows(2) {
                assert!(
                    pair[1] <= pair[0] + 1e-9,
                    "{point:?}, κ {kappa}, h {h}: {pair:?}"
                );
            }
            assert!(
                *errors.last().unwrap() < 0.1 * errors[0],
                "{point:?}, κ {kappa}, h {h}: {:?}",
                errors.last()
            );
        }
        let euler = sampled_linear_model(DiscreteUpdate::ForwardEuler, point, 1000.0, 5e-3);
        let worst = euler.iter().fold(0.0_f64, |m, e| m.max(*e));
        assert!(
            worst > 10.0 * euler[0],
            "{point:?}: forward Euler at κh = 5 stayed within {worst}"
        );
    }
}
