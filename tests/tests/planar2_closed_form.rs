//! The paper's two-link arm in closed form, written out by hand from the paper's §1–§2 (its
//! typos corrected), against the generated planar2, planar2_standard and planar2_length models,
//! and the task-space reference through inverse kinematics on it.
#![allow(dead_code)] // the closed-form module implements more than these tests read

#[path = "support/planar2_closed_form.rs"]
mod closed_form;
mod support;

use dynreg::control::reference::{
    Desired, IkSettings, JointSample, Reference, ReferenceStatus, TaskSample, TaskSelection,
    TaskSpace,
};
use dynreg::{Manipulator, Matrix, PhysicalParameters, Vector};
use dynreg_robots::planar2::Planar2;
use dynreg_robots::planar2_length::Planar2Length;
use dynreg_robots::planar2_standard::Planar2Standard;
use support::{Rng, TOL, assert_close};

const L1: f64 = 0.5;
const L2: f64 = 0.5;
const M1: f64 = 50.0;
const I1: f64 = 5.0;
const M2: f64 = 30.0;
const I2: f64 = 3.0;
const G: f64 = 9.81;

struct Point {
    q: Vector<2>,
    qd: Vector<2>,
    u: Vector<2>,
}

fn points() -> Vec<Point> {
    let mut rng = Rng::new(0x2_1A2B);
    (0..8)
        .map(|_| Point {
            q: rng.vector(std::f64::consts::PI),
            qd: rng.vector(2.0),
            u: rng.vector(3.0),
        })
        .collect()
}

/// Ψ̃_D(q, u), Ψ_C(q, q̇), Ψ_g(q) of docs/paper.md §6.3 for λ = [I2, m2], columns in that order.
fn paper_regressors(p: &Point) -> (Matrix<2, 2>, Matrix<2, 2>, Matrix<2, 2>) {
    let (q1, q2) = (p.q[0], p.q[1]);
    let (qd1, qd2) = (p.qd[0], p.qd[1]);
    let (u1, u2) = (p.u[0], p.u[1]);
    let (c1, s2, c2, c12) = (q1.cos(), q2.sin(), q2.cos(), (q1 + q2).cos());
    // Typo T4 of docs/paper.md §11.1 corrected: Ψ̃_D(2,2) has ½ l1 l2 c2 u1, not ¼.
    let mass = Matrix::<2, 2>::new(
        u1 + u2,
        0.25 * L2 * L2 * (u1 + u2) + L1 * L2 * c2 * (u1 + 0.5 * u2) + L1 * L1 * u1,
        u1 + u2,
        0.25 * L2 * L2 * (u1 + u2) + 0.5 * L1 * L2 * c2 * u1,
    );
    // Typo T6 of docs/paper.md §11.1 corrected: the q̇1² term of row 2 carries s2.
    let coriolis = Matrix::<2, 2>::new(
        0.0,
        -L1 * L2 * s2 * (0.5 * qd2 * qd2 + qd1 * qd2),
        0.0,
        0.5 * L1 * L2 * s2 * qd1 * qd1,
    );
    // Typo T5 of docs/paper.md §11.1 corrected: (½ l2 c12 + l1 c1) g.
    let gravity = Matrix::<2, 2>::new(0.0, (0.5 * L2 * c12 + L1 * c1) * G, 0.0, 0.5 * L2 * c12 * G);
    (mass, coriolis, gravity)
}

/// D̃u + C̃ + g̃ with typo T3 of docs/paper.md §11.1 corrected: g̃ = [½ m1 l1 g c1, 0], not 0.
fn paper_known(p: &Point) -> Vector<2> {
    Vector::<2>::new(
        (I1 + 0.25 * M1 * L1 * L1) * p.u[0] + 0.5 * M1 * L1 * G * p.q[0].cos(),
        0.0,
    )
}

#[test]
fn planar2_lambda_is_i2_and_m2() {
    assert_eq!(Planar2::JOINT_NAMES, ["joint1", "joint2"]);
    assert_eq!(Planar2::PARAM_NAMES, ["link2.izz", "link2.mass"]);
    assert_eq!(Planar2::NOMINAL, [I2, M2]);
    let physical = Vector::<2>::new(3.5, 32.0);
    assert_eq!(Planar2.lambda_from_symbols(&physical), physical);
}

#[test]
fn planar2_regressors_are_the_papers() {
    let robot = Planar2;
    for (k, p) in points().iter().enumerate() {
        let (mass, coriolis, gravity) = paper_regressors(p);
        let at = |what: &str| format!("point {k}: {what}");
        assert_close(
            &at("Ψ̃_D"),
            &robot.regressor_mass_times(&p.q, &p.u),
            &mass,
            TOL,
        );
        assert_close(
            &at("Ψ_C"),
            &robot.regressor_coriolis_and_friction(&p.q, &p.qd),
            &coriolis,
            TOL,
        );
        assert_close(&at("Ψ_g"), &robot.regressor_gravity(&p.q), &gravity, TOL);
        assert_close(
            &at("W"),
            &robot.regressor(&p.q, &p.qd, &p.u),
            &(mass + coriolis + gravity),
            TOL,
        );
        assert_close(
            &at("known"),
            &robot.known(&p.q, &p.qd, &p.u),
            &paper_known(p),
            TOL,
        );
    }
}

#[test]
fn the_printed_typos_would_be_caught() {
    // Ψ̃_D(2,2) as printed (¼ l1 l2 c2 u1): the test above distinguishes it from the corrected ½.
    let p = &points()[0];
    let printed = 0.25 * L2 * L2 * (p.u[0] + p.u[1]) + 0.25 * L1 * L2 * p.q[1].cos() * p.u[0];
    let generated = Planar2.regressor_mass_times(&p.q, &p.u)[(1, 1)];
    assert!(
        (generated - printed).abs() > 1e-3,
        "{generated} vs printed {printed}"
    );
}

/// D, C, g and the Christoffel matrix of docs/paper.md §6.2 at λ = [I2, m2].
/// D, C, g and the Christoffel matrix of the closed-form Lagrangian at λ = [I2, m2].
fn lagrangian(p: &Point, i2: f64, m2: f64) -> (Matrix<2, 2>, Vector<2>, Vector<2>, Matrix<2, 2>) {
    let closed = closed_form::Planar2;
    let lambda = Vector::<2>::new(i2, m2);
    (
        closed.mass_matrix(&p.q, &lambda),
        closed.coriolis_and_friction(&p.q, &p.qd, &lambda),
        closed.gravity(&p.q, &lambda),
        closed.coriolis_matrix(&p.q, &p.qd, &lambda),
    )
}

#[test]
fn planar2_dynamics_are_the_lagrangian() {
    let robot = Planar2;
    for (i2, m2) in [(I2, M2), (3.5, 32.0), (1.0, 12.0)] {
        let lambda = Vector::<2>::new(i2, m2);
        for (k, p) in points().iter().enumerate() {
            let at = |what: &str| format!("λ = [{i2}, {m2}], point {k}: {what}");
            let (d, c, g, christoffel) = lagrangian(p, i2, m2);
            assert_close(&at("D"), &robot.mass_matrix(&p.q, &lambda), &d, TOL);
            assert_close(
                &at("C"),
                &robot.coriolis_and_friction(&p.q, &p.qd, &lambda),
                &c,
                TOL,
            );
            assert_close(&at("g"), &robot.gravity(&p.q, &lambda), &g, TOL);
            assert_close(
                &at("Christoffel C"),
                &robot.coriolis_matrix(&p.q, &p.qd, &lambda),
                &christoffel,
                TOL,
            );
            assert_close(
                &at("τ"),
                &robot.inverse_dynamics(&p.q, &p.qd, &p.u, &lambda),
                &(d * p.u + c + g),
                TOL,
            );
        }
    }
}

#[test]
fn planar2_kinematics_are_equation_5_2() {
    let robot = Planar2;
    for (k, p) in points().iter().enumerate() {
        let (q1, q2) = (p.q[0], p.q[1]);
        let (s1, c1, s12, c12) = (q1.sin(), q1.cos(), (q1 + q2).sin(), (q1 + q2).cos());
        let pose = robot.tip_pose(&p.q);
        let z = nalgebra::Vector3::new(L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0);
        assert_close(
            &format!("point {k}: G(q)"),
            &pose.translation.vector,
            &z,
            TOL,
        );
        let rotation = nalgebra::Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), q1 + q2);
        assert_close(
            &format!("point {k}: tip rotation"),
            pose.rotation.to_rotation_matrix().matrix(),
            rotation.matrix(),
            TOL,
        );
        let mut j = Matrix::<6, 2>::zeros();
        j[(0, 0)] = -L1 * s1 - L2 * s12;
        j[(0, 1)] = -L2 * s12;
        j[(1, 0)] = L1 * c1 + L2 * c12;
        j[(1, 1)] = L2 * c12;
        j[(5, 0)] = 1.0;
        j[(5, 1)] = 1.0;
        assert_close(&format!("point {k}: J"), &robot.tip_jacobian(&p.q), &j, TOL);
        // d/dt of J·q̇ at q̈ = 0: the tip's centripetal acceleration.
        let (w1, w12) = (p.qd[0], p.qd[0] + p.qd[1]);
        let mut jdqd = Vector::<6>::zeros();
        jdqd[0] = -L1 * c1 * w1 * w1 - L2 * c12 * w12 * w12;
        jdqd[1] = -L1 * s1 * w1 * w1 - L2 * s12 * w12 * w12;
        assert_close(
            &format!("point {k}: J̇q̇"),
            &robot.tip_jacobian_dot_qd(&p.q, &p.qd),
            &jdqd,
            TOL,
        );
    }
}

/// The footnote case: λ = [l2, l2²] from the one symbol l2, which places link 2's COM at l2/2
/// (its mass 30 kg and inertia 3 kg·m² about the COM known).
#[test]
fn planar2_length_is_linear_in_l2_and_l2_squared() {
    let robot = Planar2Length;
    assert_eq!(Planar2Length::SYMBOL_NAMES, ["l2"]);
    assert_eq!(Planar2Length::PARAM_NAMES, ["l2", "l2^2"]);
    assert_close(
        "NOMINAL",
        &robot.nominal(),
        &Vector::<2>::new(L2, L2 * L2),
        TOL,
    );
    let l2 = 0.7;
    assert_close(
        "λ(l2 = 0.7)",
        &robot.lambda_from_symbols(&Vector::<1>::new(l2)),
        &Vector::<2>::new(l2, l2 * l2),
        TOL,
    );
    let (h1, j1) = (M1 * L1 / 2.0, I1 + M1 * L1 * L1 / 4.0);
    for (k, p) in points().iter().enumerate() {
        let (q1, q2) = (p.q[0], p.q[1]);
        let (qd1, qd2) = (p.qd[0], p.qd[1]);
        let (u1, u2) = (p.u[0], p.u[1]);
        let (c1, s2, c2, c12) = (q1.cos(), q2.sin(), q2.cos(), (q1 + q2).cos());
        // Column l2: everything through h2 = m2·l2/2; column l2²: through m2·lc2² = m2·l2²/4.
        let y = Matrix::<2, 2>::new(
            M2 * L1 * c2 * (u1 + 0.5 * u2) - 0.5 * M2 * L1 * s2 * (2.0 * qd1 * qd2 + qd2 * qd2)
                + 0.5 * G * M2 * c12,
            0.25 * M2 * (u1 + u2),
            0.5 * M2 * L1 * c2 * u1 + 0.5 * M2 * L1 * s2 * qd1 * qd1 + 0.5 * G * M2 * c12,
            0.25 * M2 * (u1 + u2),
        );
        let known = Vector::<2>::new(
            (j1 + I2 + M2 * L1 * L1) * u1 + I2 * u2 + G * (h1 + M2 * L1) * c1,
            I2 * (u1 + u2),
        );
        assert_close(
            &format!("point {k}: regressor"),
            &robot.regressor(&p.q, &p.qd, &p.u),
            &y,
            TOL,
        );
        assert_close(
            &format!("point {k}: known"),
            &robot.known(&p.q, &p.qd, &p.u),
            &known,
            TOL,
        );
        // And the dynamics at l2 = 0.7 are those of the Lagrangian with lc2 = 0.35.
        let lambda = robot.lambda_from_symbols(&Vector::<1>::new(l2));
        let lc2 = l2 / 2.0;
        let (h2, j2) = (M2 * lc2, I2 + M2 * lc2 * lc2);
        let d = Matrix::<2, 2>::new(
            j1 + j2 + M2 * L1 * L1 + 2.0 * L1 * h2 * c2,
            j2 + L1 * h2 * c2,
            j2 + L1 * h2 * c2,
            j2,
        );
        assert_close(
            &format!("point {k}: D(l2 = 0.7)"),
            &robot.mass_matrix(&p.q, &lambda),
            &d,
            TOL,
        );
        let g = Vector::<2>::new(G * ((h1 + M2 * L1) * c1 + h2 * c12), G * h2 * c12);
        assert_close(
            &format!("point {k}: g(l2 = 0.7)"),
            &robot.gravity(&p.q, &lambda),
            &g,
            TOL,
        );
    }
}

/// Link 2's standard parameters of planar2_standard with a point mass `mass` at its tip
/// (l2 = 0.5 m along its x axis): m += mass, m·cx += mass·l2, Iyy and Izz += mass·l2².
fn standard_with_tip_mass(mass: f64) -> Vector<10> {
    let mut lambda = Planar2Standard.nominal();
    for (name, delta) in [
        ("link2.m", mass),
        ("link2.mcx", mass * L2),
        ("link2.Iyy", mass * L2 * L2),
        ("link2.Izz", mass * L2 * L2),
    ] {
        let i = Planar2Standard::PARAM_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap();
        lambda[i] += delta;
    }
    lambda
}

fn states() -> Vec<(Vector<2>, Vector<2>, Vector<2>)> {
    let mut out = Vec::new();
    for k in 0..25 {
        let a = k as f64 * 0.7;
        out.push((
            Vector::<2>::new(a.sin() * 2.5, (1.3 * a).cos() * 2.0),
            Vector::<2>::new((0.5 * a).cos() * 3.0, a.sin() * -2.0),
            Vector::<2>::new(a.cos() * 4.0, (2.0 * a).sin() * 5.0),
        ));
    }
    out
}

#[test]
fn generated_planar2_is_the_closed_form_lagrangian() {
    let closed = closed_form::Planar2;
    for (q, qd, u) in states() {
        for lambda in [Vector::<2>::new(3.0, 30.0), Vector::<2>::new(3.5, 32.0)] {
            let close = |a: f64, b: f64| (a - b).abs() < 1e-10 * (1.0 + b.abs());
            let (dg, dc) = (
                Planar2.mass_matrix(&q, &lambda),
                closed.mass_matrix(&q, &lambda),
            );
            assert!(dg.iter().zip(dc.iter()).all(|(a, b)| close(*a, *b)));
            let (cg, cc) = (
                Planar2.coriolis_and_friction(&q, &qd, &lambda),
                closed.coriolis_and_friction(&q, &qd, &lambda),
            );
            assert!(cg.iter().zip(cc.iter()).all(|(a, b)| close(*a, *b)));
            let (gg, gc) = (Planar2.gravity(&q, &lambda), closed.gravity(&q, &lambda));
            assert!(gg.iter().zip(gc.iter()).all(|(a, b)| close(*a, *b)));
        }
        // W of the paper's §2 (its Ψ with the typos corrected).
        let w = Planar2.regressor(&q, &qd, &u);
        let (l1, l2, g) = (0.5, 0.5, 9.81);
        let (s2, c2) = q[1].sin_cos();
        let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
        let spec = Matrix::<2, 2>::new(
            u[0] + u[1],
            0.25 * l2 * l2 * (u[0] + u[1]) + l1 * l2 * c2 * (u[0] + 0.5 * u[1]) + l1 * l1 * u[0]
                - l1 * l2 * s2 * (0.5 * qd[1] * qd[1] + qd[0] * qd[1])
                + (0.5 * l2 * c12 + l1 * c1) * g,
            u[0] + u[1],
            0.25 * l2 * l2 * (u[0] + u[1])
                + 0.5 * l1 * l2 * c2 * u[0]
                + 0.5 * l1 * l2 * s2 * qd[0] * qd[0]
                + 0.5 * l2 * c12 * g,
        );
        assert!(
            (w - spec).norm() < 1e-10 * (1.0 + spec.norm()),
            "{w} vs {spec}"
        );
        let z = Planar2.tip_pose(&q).translation.vector;
        let zc = closed.tip_pose(&q).translation.vector;
        assert!((z - zc).norm() < 1e-12);
    }
}

#[test]
fn generated_standard_model_carries_the_point_mass_payload() {
    let closed = closed_form::Planar2Standard;
    let truth = standard_with_tip_mass(2.0);
    let closed_truth = closed_form::Planar2Standard::with_tip_mass(2.0);
    for (q, qd, qdd) in states() {
        let a = Planar2Standard.inverse_dynamics(&q, &qd, &qdd, &truth);
        let b = closed.inverse_dynamics(&q, &qd, &qdd, &closed_truth);
        assert!((a - b).norm() < 1e-10 * (1.0 + b.norm()), "{a} vs {b}");
        // And the nominal link is the paper's arm at [3, 30].
        let n = Planar2Standard.inverse_dynamics(&q, &qd, &qdd, &Planar2Standard.nominal());
        let p = Planar2.inverse_dynamics(&q, &qd, &qdd, &Vector::<2>::new(3.0, 30.0));
        assert!((n - p).norm() < 1e-10 * (1.0 + p.norm()));
    }
}

#[test]
fn task_space_reference_recovers_the_joint_trajectory() {
    // r(t) = G(q_d(t)) of a known joint trajectory; IK with the generated Jacobian and J̇q̇ must
    // give back q_d, q̇_d, q̈_d.
    let joint = |t: f64| JointSample {
        q: Vector::<2>::new(0.6 + 0.3 * t.sin(), 1.2 + 0.4 * (0.7 * t).cos()),
        qd: Vector::<2>::new(0.3 * t.cos(), -0.28 * (0.7 * t).sin()),
        qdd: Vector::<2>::new(-0.3 * t.sin(), -0.196 * (0.7 * t).cos()),
    };
    let task = move |t: f64| {
        let s = joint(t);
        let j = Planar2.tip_jacobian(&s.q);
        let jdqd = Planar2.tip_jacobian_dot_qd(&s.q, &s.qd);
        let p = Planar2.tip_pose(&s.q).translation.vector;
        let rd = j * s.qd;
        let rdd = j * s.qdd + jdqd;
        TaskSample {
            r: Vector::<2>::new(p[0], p[1]),
            rd: Vector::<2>::new(rd[0], rd[1]),
            rdd: Vector::<2>::new(rdd[0], rdd[1]),
        }
    };
    let mut reference = TaskSpace::new(
        Planar2,
        TaskSelection::new([0, 1]).unwrap(),
        task,
        Vector::<2>::new(0.5, 1.0),
        IkSettings::default(),
    );
    for k in 0..200 {
        let t = k as f64 * 0.05;
        let (desired, status) = reference.desired(t);
        assert_eq!(status, ReferenceStatus::Ok);
        let Desired::Joint(s) = desired else {
            panic!("a task reference yields joint samples")
        };
        let want = joint(t);
        assert!((s.q - want.q).norm() < 1e-9, "t = {t}");
        assert!((s.qd - want.qd).norm() < 1e-8, "t = {t}");
        assert!((s.qdd - want.qdd).norm() < 1e-7, "t = {t}");
    }
}
