//! Nam's law with the robust modifications stays bounded on the arms it is measured bounded on
//! (a short version of `cargo run --release --example nam_arms`): two runs each of the tuned
//! sweep's cases (±30 % on λ̂(0), a 2 kg payload in the plant only, ±0.2 rad offsets, 20 s at
//! 1 kHz): the comparison's settings (ω = 5 rad/s) on the UR5 and the Kinova arm, the sweep's
//! defaults (ω = 60 rad/s) on all four arms.

use dynreg::Manipulator;
use dynreg::sim::Plant;
use dynreg_examples::compare::{Law, Tuning, profile, run_law};
use dynreg_examples::tuned::{self, SweepSettings};
use dynreg_robots::kinova::Kinova;
use dynreg_robots::ur5::Ur5;

fn assert_bounded<M, const N: usize, const P: usize>(model: &M, runs: usize, final_bound: f64)
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let settings = SweepSettings::default();
    let tuning = Tuning::for_model::<M, N, P>();
    let plant = Plant::new(model.clone(), profile::payload_truth(model));
    for i in 0..runs {
        let case = tuned::sweep_case(model, &settings, i);
        let trace = run_law(Law::NamRobust, model, &plant, &case, &tuning, false)
            .unwrap_or_else(|e| panic!("{} run {i}: {e}", M::NAME));
        assert!(trace.diverged_at.is_none(), "{} run {i} ran away", M::NAME);
        for s in &trace.samples {
            assert!(
                s.q.iter().chain(s.torque.iter()).all(|x| x.is_finite()),
                "{} run {i} at t = {}",
                M::NAME,
                s.t
            );
            let e = (s.q - s.q_desired).norm();
            assert!(
                e < settings.bound,
                "{} run {i}: ‖q − q_d‖ = {e} at t = {}",
                M::NAME,
                s.t
            );
        }
        let last = tuned::final_rms(&trace, settings.window);
        assert!(last < final_bound, "{} run {i}: final RMS {last}", M::NAME);
    }
}

#[test]
fn nam_robust_is_bounded_and_settles_on_the_ur5() {
    // Measured: final RMS 6.6e-4 and 2.0e-3 rad in runs 0 and 1.
    assert_bounded(&Ur5, 2, 5e-3);
}

#[test]
fn nam_robust_is_bounded_and_settles_on_the_kinova_arm() {
    // Measured: final RMS 1.4e-4 rad in runs 0 and 1.
    assert_bounded(&Kinova, 2, 5e-4);
}

/// Nam's law with the robust modifications at [`tuned::NamSettings::defaults`] (the relative
/// metric Γ = `nam_metric`) on `model`: `runs` of the sweep's cases, each bounded for 20 s and
/// with a final RMS below `final_bound`.
fn assert_bounded_at_defaults<M, const N: usize, const P: usize>(
    model: &M,
    runs: usize,
    final_bound: f64,
) where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let settings = SweepSettings::default();
    let nam = tuned::NamSettings::defaults::<N, P>();
    let plant = Plant::new(model.clone(), profile::payload_truth(model));
    for i in 0..runs {
        let case = tuned::sweep_case(model, &settings, i);
        let trace = tuned::run_nam(model, &plant, &case, &nam)
            .unwrap_or_else(|e| panic!("{} run {i}: {e}", M::NAME));
        assert!(
            trace.diverged_at.is_none(),
            "{} run {i} ran away at {:?}",
            M::NAME,
            trace.diverged_at
        );
        assert!(
            (trace.samples.last().unwrap().t - settings.duration).abs() < 0.01,
            "{} run {i} stopped early",
            M::NAME
        );
        for s in &trace.samples {
            assert!(
                s.q.iter().chain(s.torque.iter()).all(|x| x.is_finite())
                    && (s.q - s.q_desired).norm() < settings.bound,
                "{} run {i} at t = {}",
                M::NAME,
                s.t
            );
        }
        let last = tuned::final_rms(&trace, settings.window);
        assert!(last < final_bound, "{} run {i}: final RMS {last}", M::NAME);
    }
}

/// With Γ = I the Panda's distal inertias grow until the sampled law runs away at 12–14 s (8 of 8
/// runs); with the relative metric at ω = 60 rad/s it stays bounded and converges (measured:
/// 50/50, median final RMS 3.4e-4 rad; at ω = 5 rad/s 48/50 bounded, 0.22 rad).
#[test]
fn nam_robust_at_the_defaults_converges_on_the_panda() {
    assert_bounded_at_defaults(&dynreg_robots::panda::Panda, 2, 1e-3);
}

/// The xArm7's joint 7 (ω²·D₇₇ of stiffness against 1 N·m of Coulomb friction): bounded at
/// ω = 60 rad/s (measured 50/50, median final RMS 1.5e-3 rad); at 5 rad/s 0/50.
#[test]
fn nam_robust_at_the_defaults_is_bounded_on_the_xarm7() {
    assert_bounded_at_defaults(&dynreg_robots::xarm7::Xarm7, 2, 5e-3);
}

/// The relative metric on the 6-joint arms: bounded and converged (measured median final RMS
/// 3.4e-5 rad on the UR5, 3.1e-6 on the Kinova arm, over 100 runs each).
#[test]
fn nam_robust_at_the_defaults_converges_on_the_ur5_and_the_kinova_arm() {
    assert_bounded_at_defaults(&Ur5, 2, 1e-3);
    assert_bounded_at_defaults(&Kinova, 2, 1e-3);
}
