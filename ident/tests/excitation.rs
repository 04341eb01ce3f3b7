//! The excitation design on the UR5 and the Panda: at least 5× better conditioned than random
//! Fourier trajectories within the same limits, every limit respected, at rest at both ends,
//! deterministic for a seed.

// Per-joint quantities of several vectors are compared by one joint index.
#![allow(clippy::needless_range_loop)]

use dynreg_ident::estimate::{predict, stack};
use dynreg_ident::excite::{ExcitationConfig, condition_of, design, random_trajectory};
use dynreg_ident::fourier::{Fourier, JointLimits, limits_from_urdf};
use dynreg_ident::{Model, generated};
use dynreg_robots::{panda_base::PandaBase, ur5_base::Ur5Base};
use std::path::Path;

fn limits(robot: &str, effort: bool) -> Vec<JointLimits> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../robots/{robot}/robot.urdf"));
    limits_from_urdf(&dynreg_codegen::model::load_urdf(&path).unwrap(), effort).unwrap()
}

/// Positions and speeds within the limits on a grid 40× finer than the design's, and rest at
/// t = 0 and at the end of the period.
fn assert_within(f: &Fourier, limits: &[JointLimits], what: &str) {
    let points = 20_000;
    for k in 0..=points {
        let t = f.period() * k as f64 / points as f64;
        let (q, qd, _) = f.state(t);
        for (j, l) in limits.iter().enumerate() {
            assert!(
                q[j] >= l.lower && q[j] <= l.upper,
                "{what}: joint {j} at t = {t}: q = {} outside [{}, {}]",
                q[j],
                l.lower,
                l.upper
            );
            assert!(
                qd[j].abs() <= l.velocity,
                "{what}: joint {j} at t = {t}: |q̇| = {} above {}",
                qd[j].abs(),
                l.velocity
            );
        }
    }
    for t in [0.0, f.period()] {
        let (_, qd, qdd) = f.state(t);
        for j in 0..qd.len() {
            assert!(
                qd[j].abs() < 1e-12 && qdd[j].abs() < 1e-12,
                "{what}: joint {j} not at rest at t = {t}: {} {}",
                qd[j],
                qdd[j]
            );
        }
    }
}

fn check(robot: &str, model: &dyn Model) {
    let lim = limits(robot, false);
    let config = ExcitationConfig::default();
    let ex = design(model, &lim, &config, &|_| {}).unwrap();
    assert_within(&ex.trajectory, &lim, robot);
    let cond = condition_of(model, &ex.trajectory, config.samples);
    assert!(
        (cond / ex.condition - 1.0).abs() < 1e-9,
        "{robot}: reported {} vs {cond}",
        ex.condition
    );
    // Random coefficients and offsets within the same limits (one common factor brings them in).
    let mut random: Vec<f64> = (0..5)
        .map(|s| {
            let f = random_trajectory(model, &lim, &config, 500 + s, true).unwrap();
            assert_within(&f, &lim, "random");
            condition_of(model, &f, config.samples)
        })
        .collect();
    random.sort_by(f64::total_cmp);
    assert!(
        5.0 * cond <= random[2],
        "{robot}: designed {cond:.2}, median random {:.2} ({random:?})",
        random[2]
    );
    // The best random start is what the search improves on.
    assert!(
        ex.condition < ex.condition_initial,
        "{robot}: {} vs start {}",
        ex.condition,
        ex.condition_initial
    );
}

#[test]
fn ur5_design_beats_random_by_five() {
    check("ur5", &generated(Ur5Base));
}

#[test]
fn panda_design_beats_random_by_five() {
    check("panda", &generated(PandaBase));
}

/// With the URDF's effort limits, the nominal model's torques stay within them (on a grid 4× the
/// design's), and the same seed gives the same trajectory.
#[test]
fn torque_limits_hold_and_the_design_is_deterministic() {
    let model = generated(Ur5Base);
    // Halved efforts, so that they bind.
    let lim: Vec<JointLimits> = limits("ur5", true)
        .into_iter()
        .map(|l| JointLimits {
            effort: l.effort.map(|e| 0.25 * e),
            ..l
        })
        .collect();
    let config = ExcitationConfig {
        evaluations: 600,
        ..ExcitationConfig::default()
    };
    let a = design(&model, &lim, &config, &|_| {}).unwrap();
    let b = design(&model, &lim, &config, &|_| {}).unwrap();
    assert_eq!(a.trajectory, b.trajectory);
    assert_within(&a.trajectory, &lim, "torque-limited");
    let samples = a.trajectory.samples(2000.0 / a.trajectory.period(), 1.0);
    let tau = predict(&stack(&model, &samples), &model.nominal());
    let mut peak: f64 = 0.0;
    for (r, t) in tau.iter().enumerate() {
        let e = lim[r % 6].effort.unwrap();
        peak = peak.max(t.abs() / e);
        assert!(
            t.abs() <= 1.0001 * e,
            "joint {}: |τ| = {} above {e}",
            r % 6,
            t.abs()
        );
    }
    assert!(peak > 0.5, "the limits should bind: peak ratio {peak}");
    let c = design(
        &model,
        &lim,
        &ExcitationConfig { seed: 2, ..config },
        &|_| {},
    )
    .unwrap();
    assert_ne!(a.trajectory, c.trajectory);
}

/// Bad settings and a URDF joint without a velocity limit are refused.
#[test]
fn bad_settings_are_refused() {
    let model = generated(Ur5Base);
    let lim = limits("ur5", false);
    let bad = |config: ExcitationConfig, lim: &[JointLimits]| {
        design(&model, lim, &config, &|_| {})
            .unwrap_err()
            .to_string()
    };
    assert!(
        bad(
            ExcitationConfig {
                harmonics: 1,
                ..Default::default()
            },
            &lim
        )
        .contains("harmonics")
    );
    assert!(
        bad(
            ExcitationConfig {
                base_frequency: 0.0,
                ..Default::default()
            },
            &lim
        )
        .contains("base frequency")
    );
    assert!(
        bad(
            ExcitationConfig {
                samples: 5,
                ..Default::default()
            },
            &lim
        )
        .contains("cannot determine")
    );
    assert!(bad(ExcitationConfig::default(), &lim[..5]).contains("5 joint limits"));
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/ur5/robot.urdf"),
    )
    .unwrap();
    let without = text.replacen("velocity=\"3.15\"", "velocity=\"0\"", 1);
    let urdf = dynreg_codegen::model::parse_urdf(&without, "no-velocity.urdf").unwrap();
    let err = limits_from_urdf(&urdf, false).unwrap_err().to_string();
    assert!(
        err.contains("no-velocity.urdf")
            && err.contains("shoulder_pan_joint")
            && err.contains("velocity"),
        "{err}"
    );
}
