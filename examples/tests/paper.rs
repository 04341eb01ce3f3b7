//! The paper's claims (its §5), pinned with numbers on the generated planar2 model.

use dynreg::control::law::Discretization;
use dynreg::control::nam::{AdaptationForm, DiscreteUpdate, EvaluationPoint};
use dynreg::sim::{self, Run};
use dynreg_examples::scenario;

fn adaptive(form: AdaptationForm) -> Run<2, 2> {
    scenario::adaptive(form, &scenario::paper_sim_config()).expect("the adaptive run completes")
}

fn at(run: &Run<2, 2>, t: f64) -> &sim::Record<2, 2> {
    run.records
        .iter()
        .find(|r| (r.t - t).abs() < 1e-9)
        .expect("a record at t")
}

#[test]
fn initial_mismatch_is_as_the_spec_computes() {
    let run = adaptive(AdaptationForm::Direct);
    let first = at(&run, 0.0);
    // r(0) = G(0, 0) = (1, 0); z(0) = G(π/4, π/3).
    assert!((first.r - dynreg::Vector::<2>::new(1.0, 0.0)).norm() < 1e-12);
    assert!(
        (first.task_error() - 1.141).abs() < 1e-3,
        "{}",
        first.task_error()
    );
}

#[test]
fn adaptation_leaves_only_the_decaying_tail_and_finds_the_truth() {
    let run = adaptive(AdaptationForm::Direct);
    let e0 = at(&run, 0.0).task_error();
    // After the transient, ‖z − r‖ is bounded by the e^{−t} tail of the initial mismatch (the
    // closed-loop poles are −1 ± j): ‖z − r‖ e^{t} stays below 2‖z(0) − r(0)‖ from 8 s on, and
    // the error keeps shrinking at that rate to 20 s.
    for r in run.records.iter().filter(|r| r.t >= 8.0) {
        let scaled = r.task_error() * r.t.exp();
        assert!(scaled < 2.0 * e0, "t = {}: ‖z − r‖ e^t = {scaled}", r.t);
    }
    assert!(at(&run, 20.0).task_error() < 1e-8);
    let last = at(&run, 20.0).lambda_hat;
    assert!(
        (last - scenario::paper_truth()).norm() < 1e-6,
        "λ̂(20) = {last:?}"
    );
    // Already close within a few seconds.
    let early = at(&run, 5.0).lambda_hat;
    assert!(
        (early - scenario::paper_truth()).norm() < 0.05,
        "λ̂(5) = {early:?}"
    );
}

#[test]
fn without_adaptation_a_periodic_error_of_about_a_decimetre_persists() {
    let run = scenario::nonadaptive(&scenario::paper_sim_config()).unwrap();
    let period = core::f64::consts::TAU;
    let w1 = sim::window(&run.records, 20.0 - 2.0 * period, 20.0 - period, None);
    let w2 = sim::window(&run.records, 20.0 - period, 20.0, None);
    for w in [&w1, &w2] {
        assert!(
            (0.05..0.3).contains(&w.task_rms),
            "RMS ‖z − r‖ = {}",
            w.task_rms
        );
    }
    // Periodic with the reference's period 2π: two consecutive periods agree.
    assert!((w1.task_rms - w2.task_rms).abs() < 0.05 * w2.task_rms);
    assert!((w1.task_max - w2.task_max).abs() < 0.05 * w2.task_max);
    // And it is not decaying: far above the adaptive run's error.
    let adaptive = adaptive(AdaptationForm::Direct);
    let wa = sim::window(&adaptive.records, 20.0 - period, 20.0, None);
    assert!(wa.task_rms < 1e-5 * w2.task_rms);
}

#[test]
fn riccati_form_equals_the_direct_form() {
    let direct = adaptive(AdaptationForm::Direct);
    let riccati = adaptive(AdaptationForm::Riccati);
    assert_eq!(direct.records.len(), riccati.records.len());
    let worst = direct
        .records
        .iter()
        .zip(&riccati.records)
        .map(|(a, b)| (a.lambda_hat - b.lambda_hat).norm())
        .fold(0.0, f64::max);
    // Both integrated to rtol 1e-9: the two forms agree to the integration accuracy.
    assert!(worst < 1e-4, "max ‖λ̂_direct − λ̂_R‖ = {worst}");
    let worst_q = direct
        .records
        .iter()
        .zip(&riccati.records)
        .map(|(a, b)| (a.q - b.q).norm())
        .fold(0.0, f64::max);
    assert!(worst_q < 1e-6, "max ‖q_direct − q_R‖ = {worst_q}");
}

#[test]
fn forward_euler_diverges_at_5_ms_where_the_implicit_update_converges() {
    let config = scenario::paper_sim_config();
    // Forward Euler's estimate runs away within a second (10 to 60 times its initial error,
    // depending on the last bits of rounding: the closed loop is chaotic from there on, and
    // whether the plant integration survives to t = 20 s depends on them too). Its first 1.2 s
    // show the divergence.
    let mut early = config;
    early.t_end = 1.2;
    let euler =
        scenario::adaptive_sampled(1000.0, 5e-3, DiscreteUpdate::ForwardEuler, &early).unwrap();
    let implicit =
        scenario::adaptive_sampled(1000.0, 5e-3, DiscreteUpdate::Implicit, &config).unwrap();
    let truth = scenario::paper_truth();
    let initial_error = (scenario::paper_initial() - truth).norm();
    let worst = |run: &Run<2, 2>| {
        run.records
            .iter()
            .map(|r| (r.lambda_hat - truth).norm())
            .fold(0.0, f64::max)
    };
    // κh = 5 > 2: forward Euler's estimate error grows far beyond where it started, until D̂
    // no longer factors.
    assert!(worst(&euler) > 5.0 * initial_error, "{}", worst(&euler));
    assert!(euler.records.iter().any(|r| r.status.mass_matrix_fallback));
    // The implicit update stays bounded and converges (to the sampling-limited accuracy).
    assert!(
        worst(&implicit) < 2.0 * initial_error,
        "{}",
        worst(&implicit)
    );
    let final_error = (implicit.records.last().unwrap().lambda_hat - truth).norm();
    assert!(final_error < 0.25 * initial_error, "{final_error}");
    let late = sim::window(&implicit.records, 15.0, 20.0, None);
    let baseline = scenario::nonadaptive(&config).unwrap();
    let late_baseline = sim::window(&baseline.records, 15.0, 20.0, None);
    assert!(late.task_rms < 0.1 * late_baseline.task_rms);
    assert!(implicit.records.iter().all(|r| r.status.is_ok()));
}

/// The paper's run sampled at period `h` with the torque evaluated at `point`; `known` starts
/// λ̂ at the truth with adaptation off, which leaves only the plant between samples.
fn sampled_at(h: f64, point: EvaluationPoint, known: bool) -> Run<2, 2> {
    let truth = scenario::paper_truth();
    let mut cfg = scenario::paper_config(if known { 0.0 } else { 1000.0 }, AdaptationForm::Direct);
    if known {
        cfg.lambda_hat0 = truth;
        cfg.fallback_lambda = truth;
    }
    cfg.evaluation_point = point;
    scenario::sampled(
        cfg,
        h,
        Discretization::SampledLoop,
        &scenario::paper_sim_config(),
    )
    .unwrap()
}

fn late_rms(run: &Run<2, 2>) -> f64 {
    sim::window(&run.records, 15.0, 20.0, None).task_rms
}

/// The claim of docs/paper.md §8.4: at 1 kHz the sampled law comes within 2e-4 m RMS of the
/// model trajectory over 15–20 s and within 1e-2 of λ; the law as it was (torque evaluated at
/// the sample and held) kept 1.5e-3 m and 8.4e-2.
#[test]
fn sampled_at_1_khz_comes_close_to_continuous_time() {
    let run = scenario::adaptive_sampled(
        1000.0,
        1e-3,
        DiscreteUpdate::Implicit,
        &scenario::paper_sim_config(),
    )
    .unwrap();
    let rms = late_rms(&run);
    let last = run.records.last().unwrap();
    let parameter_error = (last.lambda_hat - scenario::paper_truth()).norm();
    assert!(rms <= 2e-4, "RMS ‖z − r‖ over 15–20 s = {rms}");
    assert!(parameter_error < 1e-2, "‖λ̂(20) − λ‖ = {parameter_error}");
    assert!(run.records.iter().all(|r| r.status.is_ok()));
}

/// With λ known and adaptation off, what remains is the plant between samples. A torque
/// evaluated at the sample and held misses the acceleration the sampled-loop filters assume by
/// half a period of its drift: 8.5e-4 m RMS at 1 ms, first order in h. Evaluated at the
/// predicted midpoint the error is second order: 3.2e-7 m at 1 ms, a quarter at half the
/// period.
#[test]
fn the_held_torque_at_the_sample_is_the_sampled_error_and_the_midpoint_removes_it() {
    let at_sample = late_rms(&sampled_at(1e-3, EvaluationPoint::Sample, true));
    assert!(at_sample > 5e-4, "torque at the sample: {at_sample}");
    let midpoint: Vec<f64> = [2e-3, 1e-3]
        .map(|h| late_rms(&sampled_at(h, EvaluationPoint::PredictedMidpoint, true)))
        .to_vec();
    assert!(midpoint[1] < 1e-6, "torque at the midpoint: {midpoint:?}");
    assert!(
        midpoint[1] < 0.3 * midpoint[0],
        "not second order: {midpoint:?}"
    );
}

/// The adaptive law keeps the second order: halving h quarters the residual (first order would
/// halve it), and λ̂(20) approaches λ as fast.
#[test]
fn sampled_adaptive_law_is_second_order_in_h() {
    let truth = scenario::paper_truth();
    let runs = [2e-3, 1e-3].map(|h| sampled_at(h, EvaluationPoint::PredictedMidpoint, false));
    let rms = runs.each_ref().map(late_rms);
    let parameter_error = runs
        .each_ref()
        .map(|r| (r.records.last().unwrap().lambda_hat - truth).norm());
    assert!(rms[1] < 0.3 * rms[0], "{rms:?}");
    assert!(
        parameter_error[1] < 0.3 * parameter_error[0],
        "{parameter_error:?}"
    );
}

#[test]
fn sampled_controller_approaches_the_continuous_one_as_h_shrinks() {
    let config = scenario::paper_sim_config();
    let truth = scenario::paper_truth();
    let mut errors = Vec::new();
    for h in [4e-3, 2e-3, 1e-3] {
        let run = scenario::adaptive_sampled(1000.0, h, DiscreteUpdate::Implicit, &config).unwrap();
        errors.push(sim::window(&run.records, 15.0, 20.0, None).task_rms);
        assert!((run.records.last().unwrap().lambda_hat - truth).norm() < 0.5);
    }
    // Halving h at least nearly halves the residual error (with the torque at the predicted
    // midpoint it quarters it: see `sampled_adaptive_law_is_second_order_in_h`).
    for pair in errors.windows(2) {
        assert!(pair[1] < 0.7 * pair[0], "{errors:?}");
    }
}

#[test]
fn csv_has_the_documented_columns_every_centisecond() {
    let dir = tempfile::tempdir().unwrap();
    let run = adaptive(AdaptationForm::Direct);
    let path = dir.path().join("adaptive.csv");
    scenario::write_csv(&path, &run).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,q1,q2,qd1,qd2,z_x,z_y,r_x,r_y,lambda_1,lambda_2,err"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 2001);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 12);
        assert!((row[0] - k as f64 * 0.01).abs() < 1e-9);
        let err = ((row[5] - row[7]).powi(2) + (row[6] - row[8]).powi(2)).sqrt();
        assert!((err - row[11]).abs() < 1e-9);
    }
}

#[test]
fn results_are_insensitive_to_delta0() {
    // The paper does not give δ0; 1e-6 … 1e-1 all lead to the truth.
    for delta0 in [1e-6, 1e-1] {
        let mut cfg = dynreg::control::nam::NamConfig::new(
            scenario::paper_gains(),
            scenario::KAPPA,
            scenario::paper_initial(),
        );
        cfg.delta0 = delta0;
        let nam = dynreg::control::nam::Nam::new(dynreg_robots::planar2::Planar2, cfg).unwrap();
        let mut nam = dynreg::control::law::Controller::new(nam, scenario::paper_reference());
        let run = sim::run_continuous(
            &scenario::paper_plant(),
            &mut nam,
            &scenario::q0(),
            &dynreg::Vector::zeros(),
            &scenario::paper_sim_config(),
        )
        .unwrap();
        let last = run.records.last().unwrap();
        assert!(
            (last.lambda_hat - scenario::paper_truth()).norm() < 1e-4,
            "δ0 {delta0}"
        );
        assert!(last.task_error() < 1e-7, "δ0 {delta0}");
    }
}
