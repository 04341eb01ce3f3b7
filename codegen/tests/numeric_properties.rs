//! Properties the numeric dynamics must have on a 3-D tree with every feature (rpy origins, skewed
//! axes, prismatic and continuous joints, merged fixed links, a branch): each quantity checked
//! against another computed a different way.

mod numeric_support;

use dynreg_codegen::model::Model;
use dynreg_codegen::numeric::Robot;
use nalgebra::{DMatrix, DVector, Vector3};
use numeric_support::{assert_close, assert_close_m, spatial_tree};
use proptest::prelude::*;
use std::f64::consts::PI;

const N: usize = 6;
const GRAVITY: [f64; 3] = [0.3, -0.2, -9.81];

fn robot() -> Robot {
    Robot::new(&spatial_tree(), GRAVITY).unwrap()
}

fn state() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-PI..PI, N),
        prop::collection::vec(-2.0..2.0, N),
        prop::collection::vec(-3.0..3.0, N),
    )
}

fn shifted(q: &[f64], dir: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(dir).map(|(x, d)| x + h * d).collect()
}

fn unit(j: usize) -> Vec<f64> {
    let mut e = vec![0.0; N];
    e[j] = 1.0;
    e
}

#[test]
fn the_tree_is_what_the_tests_assume() {
    let r = robot();
    assert_eq!(r.dof(), N);
    assert_eq!(r.joint_names(), ["j1", "j2", "j3", "j4", "j5", "j6"]);
    // The weld's block is merged into body j3 and the massless l4 leaves body j4 empty.
    let p = r.body_params();
    assert!((p[2].mass - 2.3).abs() < 1e-12);
    assert_eq!(p[3].mass, 0.0);
}

#[test]
fn invalid_models_are_rejected() {
    let mut m: Model = spatial_tree();
    m.joints[m.dofs[1]].axis = [0.0, 0.0, 0.0];
    assert!(Robot::new(&m, GRAVITY).is_err());
    let mut m = spatial_tree();
    m.dofs.swap(0, 1);
    assert!(Robot::new(&m, GRAVITY).is_err());
    assert!(Robot::new(&spatial_tree(), [0.0, f64::NAN, 0.0]).is_err());
}

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite((q, _v, _a) in state()) {
        let m = robot().mass_matrix(&q);
        assert_close_m("M - Mᵀ", &m, &m.transpose(), 1e-12);
        prop_assert!(m.clone().cholesky().is_some(), "M not positive definite: {m}");
    }

    #[test]
    fn torque_splits_into_m_a_plus_c_plus_g((q, v, a) in state()) {
        let r = robot();
        let sum = r.mass_matrix(&q) * DVector::from_column_slice(&a) + r.coriolis_and_friction(&q, &v) + r.gravity_torque(&q);
        assert_close("tau", r.inverse_dynamics(&q, &v, &a).as_slice(), sum.as_slice(), 1e-10);
    }

    #[test]
    fn crba_columns_equal_rnea_of_unit_accelerations((q, _v, _a) in state()) {
        let r = robot().with_gravity([0.0; 3]).unwrap();
        let m = r.mass_matrix(&q);
        for j in 0..N {
            let col = r.inverse_dynamics(&q, &[0.0; N], &unit(j));
            assert_close(&format!("M column {j}"), col.as_slice(), m.column(j).as_slice(), 1e-10);
        }
    }

    #[test]
    fn regressor_is_linear_in_any_parameters((q, v, a) in state(), p in prop::collection::vec(-2.0..2.0, 10 * N)) {
        let r = robot();
        let y = r.regressor(&q, &v, &a);
        prop_assert_eq!(y.shape(), (N, 10 * N));
        assert_close("Y params", (&y * r.params()).as_slice(), r.inverse_dynamics(&q, &v, &a).as_slice(), 1e-10);
        // Y does not depend on the parameters, and the identity holds for any of them.
        let other = r.with_params(&p).unwrap();
        assert_close_m("Y", &other.regressor(&q, &v, &a), &y, 1e-12);
        let yp = &y * DVector::from_column_slice(&p);
        assert_close("Y p", yp.as_slice(), other.inverse_dynamics(&q, &v, &a).as_slice(), 1e-10);
    }

    #[test]
    fn power_balance_gives_coriolis_from_mass_matrix((q, v, _a) in state()) {
        // d/dt ½ q̇ᵀMq̇ = q̇ᵀ(τ − g) along any motion, hence q̇ᵀc = ½ q̇ᵀṀq̇.
        let r = robot();
        let h = 1e-6;
        let m_dot = (r.mass_matrix(&shifted(&q, &v, h)) - r.mass_matrix(&shifted(&q, &v, -h))) / (2.0 * h);
        let vv = DVector::from_column_slice(&v);
        let lhs = vv.dot(&r.coriolis_and_friction(&q, &v));
        let rhs = 0.5 * vv.dot(&(m_dot * &vv));
        assert_close("q̇ᵀc", &[lhs], &[rhs], 1e-6);
    }

    #[test]
    fn gravity_is_the_gradient_of_potential_energy((q, _v, _a) in state()) {
        let r = robot();
        let model = spatial_tree();
        let gravity = Vector3::from(GRAVITY);
        let potential = |q: &[f64]| -> f64 {
            (0..N).map(|b| {
                let link = &model.links[model.body_link(b)].name;
                let pose = r.frame_pose(q, link).unwrap();
                let p = &r.body_params()[b];
                // m·(world COM) = m·origin + R·h.
                -gravity.dot(&(pose.translation.vector * p.mass + pose.rotation * p.first_moment))
            }).sum()
        };
        let h = 1e-6;
        let grad: Vec<f64> = (0..N)
            .map(|j| (potential(&shifted(&q, &unit(j), h)) - potential(&shifted(&q, &unit(j), -h))) / (2.0 * h))
            .collect();
        assert_close("g", r.gravity_torque(&q).as_slice(), &grad, 1e-7);
    }

    #[test]
    fn jacobians_are_derivatives_of_poses((q, _v, _a) in state()) {
        let r = robot();
        let h = 1e-6;
        for link in r.link_names() {
            let j = r.frame_jacobian(&q, link).unwrap();
            let mut fd = DMatrix::zeros(6, N);
            for k in 0..N {
                let plus = r.frame_pose(&shifted(&q, &unit(k), h), link).unwrap();
                let minus = r.frame_pose(&shifted(&q, &unit(k), -h), link).unwrap();
                let dp = (plus.translation.vector - minus.translation.vector) / (2.0 * h);
                // World angular velocity: the rotation from minus to plus, per unit time.
                let dw = (plus.rotation * minus.rotation.inverse()).scaled_axis() / (2.0 * h);
                fd.fixed_view_mut::<3, 1>(0, k).copy_from(&dp);
                fd.fixed_view_mut::<3, 1>(3, k).copy_from(&dw);
            }
            assert_close_m(&format!("J {link}"), &j, &fd, 1e-7);
        }
    }

    #[test]
    fn frame_acceleration_is_j_a_plus_j_dot_v((q, v, a) in state()) {
        let r = robot();
        let h = 1e-6;
        let vv = DVector::from_column_slice(&v);
        for link in r.link_names() {
            let j = r.frame_jacobian(&q, link).unwrap();
            let j_dot = (r.frame_jacobian(&shifted(&q, &v, h), link).unwrap()
                - r.frame_jacobian(&shifted(&q, &v, -h), link).unwrap()) / (2.0 * h);
            let expected = &j * DVector::from_column_slice(&a) + j_dot * &vv;
            let acc = r.frame_acceleration(&q, &v, &a, link).unwrap();
            assert_close(&format!("acceleration {link}"), acc.as_slice(), expected.as_slice(), 1e-6);
            let vel = r.frame_velocity(&q, &v, link).unwrap();
            assert_close(&format!("velocity {link}"), vel.as_slice(), (&j * &vv).as_slice(), 1e-12);
        }
    }

    #[test]
    fn frame_acceleration_is_the_second_derivative_of_position((q, v, a) in state()) {
        // Along q(t) = q + v t + a t²/2 the origin's acceleration at t = 0 is p̈.
        let r = robot();
        let h = 1e-4;
        let at = |t: f64| -> Vec<f64> {
            (0..N).map(|i| q[i] + v[i] * t + 0.5 * a[i] * t * t).collect()
        };
        for link in r.link_names() {
            let p = |t: f64| r.frame_pose(&at(t), link).unwrap().translation.vector;
            let fd = (p(h) - 2.0 * p(0.0) + p(-h)) / (h * h);
            let acc = r.frame_acceleration(&q, &v, &a, link).unwrap();
            assert_close(&format!("p̈ {link}"), &acc.as_slice()[..3], fd.as_slice(), 1e-5);
        }
    }
}
