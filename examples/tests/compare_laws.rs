//! The qualitative results of the comparison, pinned on the generated models.

use dynreg::control::composite::prediction_terms;
use dynreg::control::robust::{Modifications, pseudo_inertia};
use dynreg::linalg::min_eigen;
use dynreg::{Manipulator, Vector};
use dynreg_examples::compare::{self, Law, Metrics, Scenario, Tuning, planar, profile};
use dynreg_robots::planar2::Planar2;
use dynreg_robots::ur5::Ur5;
use dynreg_robots::ur5_standard::Ur5Standard;

fn final_error<M, const N: usize, const P: usize>(
    model: &M,
    scenario: &Scenario<N, P>,
    law: Law,
) -> f64
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let trace = compare::run_law(
        law,
        model,
        &scenario.plant(model),
        &scenario.case,
        &Tuning::for_model::<M, N, P>(),
        false,
    )
    .unwrap();
    let m = Metrics::of(&trace, scenario.case.lambda_final.as_ref());
    assert!(m.finite, "{law:?} on {}", M::NAME);
    m.final_joint_rms
}

fn adaptive_beats_computed_torque<M, const N: usize, const P: usize>(model: &M, duration: f64)
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let scenarios = compare::scenarios(model, duration);
    let payload = &scenarios[0];
    assert!(payload.case.name.starts_with("payload"));
    let baseline = final_error(model, payload, Law::ComputedTorque);
    for law in Law::ADAPTIVE {
        let e = final_error(model, payload, law);
        // The payload leaves computed torque with a persistent error; adaptation removes most.
        assert!(
            e < 0.3 * baseline,
            "{} on {}: {e:.3e} vs computed torque {baseline:.3e}",
            law.name(),
            M::NAME
        );
    }
}

#[test]
fn every_adaptive_law_beats_computed_torque_with_wrong_parameters_on_planar2() {
    adaptive_beats_computed_torque(&Planar2, 20.0);
}

#[test]
fn every_adaptive_law_beats_computed_torque_with_wrong_parameters_on_ur5() {
    adaptive_beats_computed_torque(&Ur5, 10.0);
}

#[test]
fn projection_keeps_nam_mass_matrix_positive_definite_on_the_point_mass_payload() {
    let scenarios = compare::scenarios(&Planar2, 20.0);
    let (case, tuning) =
        planar::paper_point_mass_case(&scenarios[0], &Tuning::for_model::<Planar2, 2, 2>());
    let plant = planar::point_mass_plant();
    let smallest_eigen = |law: Law| {
        let trace = compare::run_law(law, &Planar2, &plant, &case, &tuning, false).unwrap();
        let fallbacks = trace
            .samples
            .iter()
            .filter(|s| s.status.mass_matrix_fallback)
            .count();
        let worst = trace
            .samples
            .iter()
            .map(|s| min_eigen(&Planar2.mass_matrix(&s.q, &s.lambda_hat)).0)
            .fold(f64::INFINITY, f64::min);
        (worst, fallbacks)
    };
    // The paper's two-parameter law drives D̂ singular (the paper's §5)...
    let (plain, plain_fallbacks) = smallest_eigen(Law::Nam);
    assert!(
        plain <= 0.0 || plain_fallbacks > 0,
        "unmodified law kept D̂ ≻ 0: λ_min = {plain}"
    );
    // ...the projection keeps it positive definite at every sample, with no fallback.
    let (projected, fallbacks) = smallest_eigen(Law::NamRobust);
    assert_eq!(fallbacks, 0);
    assert!(projected > 0.0, "λ_min(D̂) = {projected}");
}

fn no_law_emits_nan<M, const N: usize, const P: usize>(model: &M, duration: f64)
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let scenarios = compare::scenarios(model, duration);
    let rows = compare::compare(
        model,
        &scenarios,
        &Law::ALL,
        &Tuning::for_model::<M, N, P>(),
    );
    assert_eq!(rows.len(), scenarios.len() * Law::ALL.len());
    for r in rows {
        let m = r
            .result
            .unwrap_or_else(|e| panic!("{} / {}: {e}", r.scenario, r.law.name()));
        assert!(m.finite, "{} / {} / {}", M::NAME, r.scenario, r.law.name());
        assert!(
            m.diverged_at.is_none(),
            "{} / {} / {} ran away",
            M::NAME,
            r.scenario,
            r.law.name()
        );
    }
}

#[test]
fn no_law_emits_nan_in_any_scenario_on_planar2() {
    no_law_emits_nan(&Planar2, 20.0);
    let scenarios = compare::scenarios(&Planar2, 20.0);
    let (paper, tuning) =
        planar::paper_point_mass_case(&scenarios[0], &Tuning::for_model::<Planar2, 2, 2>());
    let plant = planar::point_mass_plant();
    for law in Law::ALL {
        for (case, tuning) in [
            (
                planar::point_mass_case(&scenarios[0]),
                Tuning::for_model::<Planar2, 2, 2>(),
            ),
            (paper.clone(), tuning),
        ] {
            let trace = compare::run_law(law, &Planar2, &plant, &case, &tuning, false).unwrap();
            assert!(
                Metrics::of(&trace, None).finite,
                "{}: {}",
                case.name,
                law.name()
            );
        }
    }
}

#[test]
fn no_law_emits_nan_in_any_scenario_on_ur5() {
    no_law_emits_nan(&Ur5, 3.0);
}

#[test]
fn no_law_emits_nan_in_any_scenario_on_ur5_standard() {
    // 60 standard parameters: the physical-set projection acts on six bodies.
    no_law_emits_nan(&Ur5Standard, 1.0);
}

#[test]
fn prediction_terms_reproduce_inverse_dynamics() {
    // τ = d/dt(Ψ_p λ + D̃q̇) + rest·λ + rest_known along q(t) = q + q̇t + ½q̈t², against the
    // model's own inverse dynamics (a separate recursion).
    let model = Ur5;
    let lambda = profile::payload_truth(&model);
    let q = Vector::<6>::from_column_slice(&[0.3, -1.1, 1.2, -0.7, 0.4, 0.9]);
    let qd = Vector::<6>::from_column_slice(&[0.5, -0.4, 0.8, 1.1, -0.9, 0.6]);
    let qdd = Vector::<6>::from_column_slice(&[1.0, 0.5, -0.7, 0.3, 0.8, -1.2]);
    let step = 1e-5;
    let at = |t: f64| {
        let (q, qd) = (q + qd * t + qdd * (0.5 * t * t), qd + qdd * t);
        let terms = prediction_terms(&model, &q, &qd, step);
        terms.momentum_regressor * lambda + terms.momentum_known
    };
    let dt = 1e-5;
    let momentum_rate = (at(dt) - at(-dt)) / (2.0 * dt);
    let terms = prediction_terms(&model, &q, &qd, step);
    let predicted = momentum_rate + terms.rest_regressor * lambda + terms.rest_known;
    let tau = model.inverse_dynamics(&q, &qd, &qdd, &lambda);
    let error = (predicted - tau).amax();
    assert!(
        error < 1e-6 * tau.amax().max(1.0),
        "error {error:e}, τ = {tau:?}"
    );
}

#[test]
fn projection_restores_a_physically_consistent_ur5_standard_estimate() {
    let model = Ur5Standard;
    let mods = Modifications::<6, 60>::physical_for::<Ur5Standard>(1e-6, 1e-6);
    let q = Vector::<6>::from_column_slice(&[0.1, -1.0, 1.3, -0.4, 0.8, 0.2]);
    let previous = model.nominal();
    assert!(mods.is_feasible(&model, &q, &previous));
    // Negative masses and inertias that violate the triangle inequality.
    let mut candidate = previous;
    for body in 0..6 {
        candidate[10 * body] = -1.0;
        candidate[10 * body + 9] += 5.0;
    }
    assert!(!mods.is_feasible(&model, &q, &candidate));
    let projected = mods.project(&model, &q, &previous, &candidate);
    assert!(mods.is_feasible(&model, &q, &projected));
    for body in 0..6 {
        let mut pi = [0.0; 10];
        pi.copy_from_slice(&projected.as_slice()[10 * body..10 * body + 10]);
        assert!(
            min_eigen(&pseudo_inertia(&pi)).0 >= 1e-6 - 1e-12,
            "body {body}"
        );
    }
    assert!(min_eigen(&model.mass_matrix(&q, &projected)).0 > 0.0);
    // A feasible candidate is left alone.
    assert_eq!(mods.project(&model, &q, &previous, &previous), previous);
}

#[test]
fn rate_projection_never_lets_the_mass_matrix_constraint_decrease_on_its_boundary() {
    // planar2: λ = [I2, m2]; at a λ where λ_min(D̂) equals the margin, a rate pushing I2 down
    // must be turned so that λ_min does not decrease (first order).
    let model = Planar2;
    let q = Vector::<2>::new(0.3, 0.4);
    let mut mods = Modifications::<2, 2>::none();
    let margin_of = |l: &Vector<2>| min_eigen(&model.mass_matrix(&q, l)).0;
    let lambda = Vector::<2>::new(0.05, 30.0);
    mods.mass_matrix_margin = Some(margin_of(&lambda) + 1e-9);
    let rate = Vector::<2>::new(-1.0, 0.3);
    let projected = mods.project_rate(&model, &q, &lambda, &rate);
    assert_ne!(projected, rate);
    let h = 1e-6;
    let slope =
        (margin_of(&(lambda + projected * h)) - margin_of(&(lambda - projected * h))) / (2.0 * h);
    assert!(
        slope > -1e-6,
        "λ_min decreases along the projected rate: {slope}"
    );
    let raw_slope = (margin_of(&(lambda + rate * h)) - margin_of(&(lambda - rate * h))) / (2.0 * h);
    assert!(raw_slope < 0.0);
}

#[test]
fn the_xarm7_with_its_coulomb_friction_is_simulated_to_the_end() {
    // Every xArm7 joint has Coulomb friction (0.3–1 N·m, sign(q̇) in the model): with the sign
    // the plant's integrator stalls at t = 0 (`arms --integration`); regularized, a 2 s run of
    // computed torque at the true parameters (ω = 60 rad/s, 1 kHz) from run 0's offsets ends at
    // 2 s, finite, without running away.
    use dynreg::control::tuning::TuningSettings;
    use dynreg::sim::Plant;
    use dynreg_examples::tuned::{self, SweepSettings, TunedLaw};
    use dynreg_robots::xarm7::Xarm7;
    let settings = SweepSettings {
        duration: 2.0,
        law: TunedLaw::COMPOSITE,
        tuning: TuningSettings::at_bandwidth(60.0),
        ..SweepSettings::default()
    };
    let mut case = tuned::sweep_case(&Xarm7, &settings, 0);
    let plant = Plant::new(Xarm7, profile::payload_truth(&Xarm7));
    case.lambda_hat0 = plant.lambda;
    assert!(plant.coulomb(&plant.lambda).iter().all(|&f| f > 0.29));
    let trace = tuned::run_computed_torque(&Xarm7, &plant, &case, 60.0).unwrap();
    assert!(trace.diverged_at.is_none());
    let last = trace.samples.last().unwrap();
    assert!((last.t - 2.0).abs() < 1e-9, "ended at {}", last.t);
    assert!(
        trace
            .samples
            .iter()
            .all(|s| s.q.iter().chain(s.torque.iter()).all(|x| x.is_finite()))
    );
}

#[test]
fn the_harness_keeps_nam_from_running_away_on_the_panda_with_the_relative_metric() {
    // The Panda's payload scenario (10 s, 1 kHz, 70 standard parameters): with the paper's
    // Γ = I (`model_tuned: false`) plain Nam runs away (at 3.4 s); at the model-derived defaults
    // it uses `tuning::nam_metric` and reaches the end, though without the projection it
    // tracks poorly (max ‖q − q_d‖ 3.3 rad, D̂ falls back in 676 samples; docs/comparison.md).
    use dynreg_robots::panda::Panda;
    let scenarios = compare::scenarios(&Panda, 10.0);
    let payload = &scenarios[0];
    assert!(payload.case.name.starts_with("payload"));
    let run = |model_tuned: bool| {
        let tuning = Tuning {
            model_tuned,
            ..Tuning::for_model::<Panda, 7, 70>()
        };
        let trace = compare::run_law(
            Law::Nam,
            &Panda,
            &payload.plant(&Panda),
            &payload.case,
            &tuning,
            false,
        )
        .unwrap();
        let end = trace.samples.last().map_or(0.0, |s| s.t);
        (Metrics::of(&trace, payload.case.lambda_final.as_ref()), end)
    };
    let (euclidean, _) = run(false);
    assert!(euclidean.diverged_at.is_some(), "{euclidean:?}");
    let (relative, end) = run(true);
    assert!(
        relative.finite && relative.diverged_at.is_none(),
        "{relative:?}"
    );
    assert!((end - 10.0).abs() < 1e-9, "ended at {end}");
}
