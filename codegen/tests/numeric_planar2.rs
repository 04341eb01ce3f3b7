//! The two-link planar arm of the paper (docs/paper.md §6) against its closed-form dynamics.

mod numeric_support;

use dynreg_codegen::numeric::{JointExtras, Robot};
use nalgebra::{DMatrix, DVector};
use numeric_support::{assert_close, assert_close_m, planar2};
use proptest::prelude::*;
use std::f64::consts::PI;

const L1: f64 = 0.5;
const L2: f64 = 0.5;
const M1: f64 = 50.0;
const I1: f64 = 5.0;
const M2: f64 = 30.0;
const I2: f64 = 3.0;
const G: f64 = 9.81;
const TOL: f64 = 1e-12;

fn robot() -> Robot {
    Robot::new(&planar2(), [0.0, -G, 0.0]).unwrap()
}

struct Closed {
    m: DMatrix<f64>,
    c: DVector<f64>,
    g: DVector<f64>,
}

fn closed_form(q: &[f64], v: &[f64]) -> Closed {
    let (lc1, lc2) = (L1 / 2.0, L2 / 2.0);
    let (h1, h2) = (M1 * lc1, M2 * lc2);
    let (j1, j2) = (I1 + M1 * lc1 * lc1, I2 + M2 * lc2 * lc2);
    let (c1, c2, s2, c12) = (q[0].cos(), q[1].cos(), q[1].sin(), (q[0] + q[1]).cos());
    let d11 = j1 + j2 + M2 * L1 * L1 + 2.0 * L1 * h2 * c2;
    let d12 = j2 + L1 * h2 * c2;
    Closed {
        m: DMatrix::from_row_slice(2, 2, &[d11, d12, d12, j2]),
        c: DVector::from_vec(vec![
            -L1 * h2 * s2 * (2.0 * v[0] * v[1] + v[1] * v[1]),
            L1 * h2 * s2 * v[0] * v[0],
        ]),
        g: DVector::from_vec(vec![G * ((h1 + M2 * L1) * c1 + h2 * c12), G * h2 * c12]),
    }
}

fn state() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-PI..PI, 2),
        prop::collection::vec(-3.0..3.0, 2),
        prop::collection::vec(-3.0..3.0, 2),
    )
}

#[test]
fn nominal_parameters_are_the_papers() {
    // Link i about its joint: m, m·l/2 along x, Izz = I + m·l²/4.
    let p = robot().params();
    assert_close("m1", &[p[0], p[1], p[9]], &[50.0, 12.5, 8.125], TOL);
    assert_close("m2", &[p[10], p[11], p[19]], &[30.0, 7.5, 4.875], TOL);
}

#[test]
fn unknown_frame_is_an_error() {
    let err = robot().frame_pose(&[0.0, 0.0], "nope").unwrap_err();
    assert!(err.to_string().contains("nope"), "{err}");
    assert!(robot().frame_jacobian(&[0.0, 0.0], "").is_err());
}

proptest! {
    #[test]
    fn dynamics_match_closed_form((q, v, a) in state()) {
        let r = robot();
        let cf = closed_form(&q, &v);
        assert_close_m("M", &r.mass_matrix(&q), &cf.m, TOL);
        assert_close("c", r.coriolis_and_friction(&q, &v).as_slice(), cf.c.as_slice(), TOL);
        assert_close("g", r.gravity_torque(&q).as_slice(), cf.g.as_slice(), TOL);
        let tau = &cf.m * DVector::from_column_slice(&a) + &cf.c + &cf.g;
        assert_close("tau", r.inverse_dynamics(&q, &v, &a).as_slice(), tau.as_slice(), TOL);
        let y = r.regressor(&q, &v, &a);
        assert_close("Y params", (&y * r.params()).as_slice(), tau.as_slice(), TOL);
    }

    #[test]
    fn regressor_gives_the_papers_w((q, v, a) in state()) {
        // λ = [I2, m2] with lc2 = l2/2: ∂/∂I2 is the Izz column of body 2; ∂/∂m2 moves m, m·cx
        // and Izz together.
        let y = robot().regressor(&q, &v, &a);
        let lc2 = L2 / 2.0;
        let w1: Vec<f64> = (0..2).map(|i| y[(i, 19)]).collect();
        let w2: Vec<f64> = (0..2)
            .map(|i| y[(i, 10)] + lc2 * y[(i, 11)] + lc2 * lc2 * y[(i, 19)])
            .collect();
        let (u1, u2) = (a[0], a[1]);
        let (c1, c2, s2, c12) = (q[0].cos(), q[1].cos(), q[1].sin(), (q[0] + q[1]).cos());
        let expected_w2 = [
            0.25 * L2 * L2 * (u1 + u2) + L1 * L2 * c2 * (u1 + 0.5 * u2) + L1 * L1 * u1
                - L1 * L2 * s2 * (0.5 * v[1] * v[1] + v[0] * v[1])
                + (0.5 * L2 * c12 + L1 * c1) * G,
            0.25 * L2 * L2 * (u1 + u2) + 0.5 * L1 * L2 * c2 * u1 + 0.5 * L1 * L2 * s2 * v[0] * v[0]
                + 0.5 * L2 * c12 * G,
        ];
        assert_close("W(:,1)", &w1, &[u1 + u2, u1 + u2], TOL);
        assert_close("W(:,2)", &w2, &expected_w2, TOL);
    }

    #[test]
    fn kinematics_match_closed_form((q, v, a) in state()) {
        let r = robot();
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let tip = r.frame_pose(&q, "tip").unwrap();
        assert_close("tip p", tip.translation.vector.as_slice(), &[L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0], TOL);
        let rz = DMatrix::from_row_slice(3, 3, &[c12, -s12, 0.0, s12, c12, 0.0, 0.0, 0.0, 1.0]);
        let rot = tip.rotation.to_rotation_matrix().into_inner();
        assert_close("tip R", rot.as_slice(), rz.as_slice(), TOL);
        let elbow = r.frame_pose(&q, "link2").unwrap();
        assert_close("link2 p", elbow.translation.vector.as_slice(), &[L1 * c1, L1 * s1, 0.0], TOL);

        let j = r.frame_jacobian(&q, "tip").unwrap();
        let expected = DMatrix::from_row_slice(6, 2, &[
            -L1 * s1 - L2 * s12, -L2 * s12,
            L1 * c1 + L2 * c12, L2 * c12,
            0.0, 0.0,
            0.0, 0.0,
            0.0, 0.0,
            1.0, 1.0,
        ]);
        assert_close_m("J tip", &j, &expected, TOL);
        let j_base = r.frame_jacobian(&q, "base_link").unwrap();
        assert_close_m("J base", &j_base, &DMatrix::zeros(6, 2), TOL);

        let w12 = v[0] + v[1];
        let a12 = a[0] + a[1];
        let acc = r.frame_acceleration(&q, &v, &a, "tip").unwrap();
        let expected_acc = [
            -L1 * c1 * v[0] * v[0] - L1 * s1 * a[0] - L2 * c12 * w12 * w12 - L2 * s12 * a12,
            -L1 * s1 * v[0] * v[0] + L1 * c1 * a[0] - L2 * s12 * w12 * w12 + L2 * c12 * a12,
            0.0,
            0.0,
            0.0,
            a12,
        ];
        assert_close("tip acceleration", acc.as_slice(), &expected_acc, TOL);
        let vel = r.frame_velocity(&q, &v, "tip").unwrap();
        let jv = &j * DVector::from_column_slice(&v);
        assert_close("tip velocity", vel.as_slice(), jv.as_slice(), TOL);
    }

    #[test]
    fn extras_add_armature_and_friction((q, v, a) in state()) {
        let extras = [
            JointExtras { armature: 0.7, viscous: 1.5, coulomb: 2.0 },
            JointExtras { armature: 0.2, viscous: 0.4, coulomb: 0.9 },
        ];
        let plain = robot();
        let r = plain.with_extras(&extras).unwrap();
        let mut tau = plain.inverse_dynamics(&q, &v, &a);
        let mut m = plain.mass_matrix(&q);
        let mut c = plain.coriolis_and_friction(&q, &v);
        for i in 0..2 {
            let e = &extras[i];
            let friction = e.viscous * v[i] + e.coulomb * v[i].signum();
            tau[i] += e.armature * a[i] + friction;
            m[(i, i)] += e.armature;
            c[i] += friction;
        }
        assert_close("tau", r.inverse_dynamics(&q, &v, &a).as_slice(), tau.as_slice(), TOL);
        assert_close_m("M", &r.mass_matrix(&q), &m, TOL);
        assert_close("c", r.coriolis_and_friction(&q, &v).as_slice(), c.as_slice(), TOL);
        assert_close("g", r.gravity_torque(&q).as_slice(), plain.gravity_torque(&q).as_slice(), TOL);
        let sum = r.mass_matrix(&q) * DVector::from_column_slice(&a) + r.coriolis_and_friction(&q, &v) + r.gravity_torque(&q);
        assert_close("M a + c + g", r.inverse_dynamics(&q, &v, &a).as_slice(), sum.as_slice(), 1e-10);
    }
}

#[test]
fn coulomb_friction_is_zero_at_rest() {
    let e = JointExtras {
        armature: 0.0,
        viscous: 1.0,
        coulomb: 5.0,
    };
    let r = robot().with_extras(&[e, e]).unwrap();
    let q = [0.3, -0.4];
    assert_close(
        "c at rest",
        r.coriolis_and_friction(&q, &[0.0, 0.0]).as_slice(),
        &[0.0, 0.0],
        TOL,
    );
    assert_close(
        "c",
        r.coriolis_and_friction(&q, &[0.0, -0.0]).as_slice(),
        &[0.0, 0.0],
        TOL,
    );
    assert!(robot().with_extras(&[e]).is_err());
}

#[test]
fn other_parameters_change_the_dynamics() {
    // The paper's true plant: m2 = 32, I2 = 3.5, COM at l2/2.
    let r = robot();
    let mut p = r.params();
    p[10] = 32.0;
    p[11] = 32.0 * 0.25;
    p[19] = 3.5 + 32.0 * 0.0625;
    let truth = r.with_params(p.as_slice()).unwrap();
    let q = [0.4, 1.1];
    let d22 = truth.mass_matrix(&q)[(1, 1)];
    assert_close("D22", &[d22], &[3.5 + 32.0 * 0.0625], TOL);
    assert!(r.with_params(&p.as_slice()[..19]).is_err());
    let mut bad = p.clone();
    bad[3] = f64::NAN;
    assert!(r.with_params(bad.as_slice()).is_err());
}
