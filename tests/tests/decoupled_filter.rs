//! The per-joint fast path of the sampled filters (diagonal K1, K2) against the dense path it
//! replaces, on the Panda with all 70 standard parameters uncertain: the same controller with
//! a coupling of 1e-200 between the joints (far below rounding, but enough to force the dense
//! blocks) must give the same torques, estimates and filter states.

use dynreg::control::SampledController;
use dynreg::control::gains::Gains;
use dynreg::control::law::{Controller, Discretization};
use dynreg::control::nam::{DiscreteUpdate, Nam, NamConfig, NamState};
use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg::control::robust::{Modifications, Saturation};
use dynreg::{Manipulator, Matrix, Vector};
use dynreg_robots::panda::Panda;

const N: usize = 7;
const P: usize = 70;
const H: f64 = 1e-3;

fn reference() -> JointTrajectory<impl FnMut(f64) -> JointSample<N>> {
    JointTrajectory(|t: f64| JointSample {
        q: Vector::<N>::from_fn(|i, _| 0.3 * (t + i as f64).sin()),
        qd: Vector::<N>::from_fn(|i, _| 0.3 * (t + i as f64).cos()),
        qdd: Vector::<N>::from_fn(|i, _| -0.3 * (t + i as f64).sin()),
    })
}

/// A measured state that leaves the reference, so that ξ and the update are not trivial.
fn measurement(k: usize) -> (Vector<N>, Vector<N>) {
    let t = k as f64 * H;
    (
        Vector::<N>::from_fn(|i, _| 0.35 * (1.1 * t + i as f64).sin() + 0.02 * (7.0 * t).cos()),
        Vector::<N>::from_fn(|i, _| 0.4 * (1.1 * t + i as f64).cos() - 0.1 * (3.0 * t).sin()),
    )
}

fn relative_difference<const R: usize, const C: usize>(a: &Matrix<R, C>, b: &Matrix<R, C>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

fn run(
    gains: Gains<N>,
    update: DiscreteUpdate,
    discretization: Discretization,
    modifications: Modifications<N, P>,
    expect_decoupled: bool,
) -> (Vec<(Vector<N>, Vector<P>)>, NamState<N, P>) {
    let mut lambda_hat0 = Panda.nominal();
    // A wrong initial estimate, so that λ̂ moves.
    for (i, x) in lambda_hat0.iter_mut().enumerate() {
        *x *= 1.0 + 0.2 * ((i % 5) as f64 - 2.0) / 2.0;
    }
    let mut config = NamConfig::new(gains, 2.0, lambda_hat0);
    config.update = update;
    config.modifications = modifications;
    let mut ctl = Controller::new(Nam::new(Panda, config).unwrap(), reference())
        .sampled_with(H, discretization)
        .unwrap();
    assert_eq!(ctl.discrete().filter().is_decoupled(), expect_decoupled);
    assert_eq!(
        ctl.reference_filter().map(|f| f.is_decoupled()),
        Some(expect_decoupled)
    );
    let (q0, qd0) = measurement(0);
    ctl.reset(0.0, &q0, &qd0);
    let outputs = (0..300)
        .map(|k| {
            let (q, qd) = measurement(k);
            let out = ctl.step(k as f64 * H, &q, &qd);
            assert!(
                !out.status.mass_matrix_fallback,
                "{update:?} {discretization:?} {modifications:?} step {k}"
            );
            (out.torque, out.lambda_hat)
        })
        .collect();
    (outputs, *ctl.state())
}

#[test]
fn per_joint_filters_match_the_dense_path() {
    let (omega, zeta) = ([4.0, 5.0, 6.0, 5.5, 4.5, 7.0, 3.0], 0.9);
    let k1 = Matrix::<N, N>::from_diagonal(&Vector::from_fn(|i, _| -omega[i] * omega[i]));
    let k2 = Matrix::<N, N>::from_diagonal(&Vector::from_fn(|i, _| -2.0 * zeta * omega[i]));
    let coupling = Matrix::<N, N>::from_fn(|i, j| if i == j { 0.0 } else { 1e-200 });
    let decoupled = Gains::new(k1, k2).unwrap();
    let coupled = Gains::new(k1 + coupling, k2 + coupling).unwrap();
    let saturation = Modifications {
        saturation: Some(Saturation {
            limit: Vector::from_element(2.0),
            hold_adaptation: false,
        }),
        ..Modifications::none()
    };
    let mut saturated_steps = 0;
    for update in [DiscreteUpdate::ForwardEuler, DiscreteUpdate::Implicit] {
        for discretization in [Discretization::SampledLoop, Discretization::HeldInput] {
            for modifications in [Modifications::none(), saturation] {
                let (fast, fast_state) =
                    run(decoupled, update, discretization, modifications, true);
                let (dense, dense_state) =
                    run(coupled, update, discretization, modifications, false);
                let case = format!("{update:?} {discretization:?} {modifications:?}");
                for (k, ((tf, lf), (td, ld))) in fast.iter().zip(&dense).enumerate() {
                    assert!(relative_difference(tf, td) < 1e-12, "{case}, step {k}: τ");
                    assert!(relative_difference(lf, ld) < 1e-12, "{case}, step {k}: λ̂");
                    if !modifications.is_identity() && td.amax() >= 2.0 {
                        saturated_steps += 1;
                    }
                }
                let (f, d) = (&fast_state, &dense_state);
                assert!(relative_difference(&f.chi_q, &d.chi_q) < 1e-12, "{case}");
                assert!(relative_difference(&f.chi_v, &d.chi_v) < 1e-12, "{case}");
                assert!(relative_difference(&f.chit_q, &d.chit_q) < 1e-12, "{case}");
                assert!(relative_difference(&f.free_q, &d.free_q) < 1e-12, "{case}");
                assert!(relative_difference(&f.ref_q, &d.ref_q) < 1e-12, "{case}");
                // The estimate moved: the comparison covered the update, not only the torque.
                assert!((fast.last().unwrap().1 - fast[0].1).norm() > 1e-6, "{case}");
            }
        }
    }
    assert!(saturated_steps > 0, "the saturation case never clipped");
}
