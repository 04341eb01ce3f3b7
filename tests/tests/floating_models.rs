//! Every generated floating-base model in dynreg-robots (`base = "floating"`, a
//! `dynreg::FloatingBase`), compiled, against the numeric free-flyer oracle of its spec
//! (`FloatingRobot`) at random states with random unit quaternions and random parameters, and
//! against Pinocchio's free-flyer fixtures (tests/fixtures/floating/*.json) where one is of the
//! same URDF: M, c, g, τ, the regressor with its base rows, the tip pose and Jacobian at 1e-9
//! relative; M symmetric positive definite; τ = M·v̇ + c + g = Y·λ + known; J̇·v against a
//! central difference of J·v along the motion; the f32 twins against the f64 functions.

mod support;

use dynreg::{FloatingBase, Matrix, PhysicalParameters, Vector};
use dynreg_codegen::Spec;
use dynreg_codegen::model::Model;
use dynreg_codegen::numeric::{FloatingRobot, JointExtras, Robot};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use serde_json::Value;
use support::{
    REPO, Rng, TOL, assert_symmetric_positive_definite, load, perturbed_symbols, robot_spec,
};

fn assert_close<const R: usize, const C: usize>(
    ours: &Matrix<R, C>,
    reference: &Matrix<R, C>,
    tol: f64,
    what: &str,
) {
    support::assert_close(what, ours, reference, tol);
}

const SYMBOL_TRIALS: usize = 3;
const STATES: usize = 3;

/// The oracle of a floating spec at given symbol values. Perturbed standard parameters need not
/// be physical, which `FloatingRobot::new` checks of the base, so the robot is built at the
/// URDF's values and takes the spec's.
fn oracle(spec: &Spec, model: &Model, symbols: &[f64]) -> FloatingRobot {
    let (applied, extras) = spec.apply(model, symbols).unwrap_or_else(|e| panic!("{e}"));
    let mut params = applied.root_params().to_array().to_vec();
    params.extend(Robot::new(&applied, spec.gravity).unwrap().params().iter());
    let extras: Vec<JointExtras> = (0..extras.viscous.len())
        .map(|i| JointExtras {
            armature: extras.armature[i],
            viscous: extras.viscous[i],
            coulomb: extras.coulomb[i],
        })
        .collect();
    FloatingRobot::new(model, spec.gravity)
        .and_then(|r| r.with_params(&params))
        .and_then(|r| r.with_extras(&extras))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// q = [position; unit quaternion (x, y, z, w); joints] at a random orientation.
fn configuration<const NQ: usize>(rng: &mut Rng) -> Vector<NQ> {
    let axis = Vector3::new(rng.uniform(), rng.uniform(), rng.uniform() + 0.5);
    let r = UnitQuaternion::from_scaled_axis(axis.normalize() * 3.0 * rng.uniform());
    let c = r.quaternion().coords;
    let mut q: Vector<NQ> = rng.vector(std::f64::consts::PI);
    let head = [
        rng.uniform(),
        rng.uniform(),
        1.0 + rng.uniform(),
        c.x,
        c.y,
        c.z,
        c.w,
    ];
    q.fixed_rows_mut::<7>(0).copy_from_slice(&head);
    q
}

fn dvector<const N: usize>(v: &nalgebra::DVector<f64>) -> Vector<N> {
    Vector::<N>::from_column_slice(v.as_slice())
}

fn dmatrix<const R: usize, const C: usize>(m: &nalgebra::DMatrix<f64>) -> Matrix<R, C> {
    assert_eq!(m.shape(), (R, C));
    Matrix::<R, C>::from_column_slice(m.as_slice())
}

/// The configuration at time t along the motion with constant v: the base pose composed with
/// the exponential of the body twist t·(v_linear, ω) (closed form), the joints moved by t·v.
fn along<const NQ: usize, const NV: usize>(q: &Vector<NQ>, v: &Vector<NV>, t: f64) -> Vector<NQ> {
    let r0 = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    let (lin, omega) = (
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    );
    let (w, k) = (omega.norm(), omega.cross_matrix());
    let th = w * t;
    let integral = Matrix3::identity() * t
        + k * ((1.0 - th.cos()) / (w * w))
        + k * k * ((th - th.sin()) / (w * w * w));
    let p = Vector3::new(q[0], q[1], q[2]) + r0 * (integral * lin);
    let c = (r0 * UnitQuaternion::from_scaled_axis(omega * t))
        .quaternion()
        .coords;
    let mut out = *q;
    out.fixed_rows_mut::<7>(0)
        .copy_from_slice(&[p.x, p.y, p.z, c.x, c.y, c.z, c.w]);
    for j in 7..NQ {
        out[j] += t * v[j - 1];
    }
    out
}

fn check_against_oracle<M, const NQ: usize, const NV: usize, const P: usize, const S: usize>(
    module: &str,
    robot: M,
) where
    M: FloatingBase<NQ, NV, P> + PhysicalParameters<S, P>,
{
    let (spec, model) = load(&robot_spec(module));
    assert_eq!((NQ, NV), (7 + model.dofs.len(), 6 + model.dofs.len()));
    let mut rng = Rng::new(module.bytes().fold(0x51_7cc1_b727_220a, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    }));
    let tip = model.links[spec.tip].name.clone();
    for trial in 0..SYMBOL_TRIALS {
        let symbols = if trial == 0 {
            spec.nominal_symbols()
        } else {
            perturbed_symbols(&spec, &mut rng)
        };
        let lambda = robot.lambda_from_symbols(&Vector::<S>::from_column_slice(&symbols));
        let o = oracle(&spec, &model, &symbols);
        for state in 0..STATES {
            let at = format!("{module} trial {trial} state {state}");
            let q: Vector<NQ> = configuration(&mut rng);
            let v: Vector<NV> = rng.vector(2.0);
            let vd: Vector<NV> = rng.vector(3.0);
            let (qs, vs, vds) = (q.as_slice(), v.as_slice(), vd.as_slice());
            let tau = robot.inverse_dynamics(&q, &v, &vd, &lambda);
            assert_close(
                &tau,
                &dvector(&o.inverse_dynamics(qs, vs, vds)),
                TOL,
                &format!("{at}: τ"),
            );
            let m = robot.mass_matrix(&q, &lambda);
            assert_close(&m, &dmatrix(&o.mass_matrix(qs)), TOL, &format!("{at}: M"));
            // Positive definite where the parameters are physical (perturbed standard
            // parameters need not be); exactly symmetric always.
            assert_eq!(m, m.transpose(), "{at}: M is symmetric");
            if trial == 0 {
                assert_symmetric_positive_definite(&format!("{at}: M"), &m);
            }
            let c = robot.coriolis_and_friction(&q, &v, &lambda);
            assert_close(
                &c,
                &dvector(&o.coriolis_and_friction(qs, vs)),
                TOL,
                &format!("{at}: c"),
            );
            let g = robot.gravity(&q, &lambda);
            assert_close(
                &g,
                &dvector(&o.gravity_torque(qs)),
                TOL,
                &format!("{at}: g"),
            );
            assert_close(
                &(m * vd + c + g),
                &tau,
                TOL,
                &format!("{at}: M·v̇ + c + g = τ"),
            );
            let y = robot.regressor(&q, &v, &vd);
            let known = robot.known(&q, &v, &vd);
            assert_close(
                &(y * lambda + known),
                &tau,
                TOL,
                &format!("{at}: Y·λ + known = τ"),
            );
            if trial != 0 {
                continue;
            }
            // Kinematics: at the nominal geometry, which every trial shares here (the specs
            // make only inertial values uncertain).
            let pose = robot.tip_pose(&q);
            let want = o.frame_pose(qs, &tip).unwrap();
            assert_close(
                &pose.to_homogeneous(),
                &want.to_homogeneous(),
                TOL,
                &format!("{at}: tip pose"),
            );
            let j = robot.tip_jacobian(&q);
            assert_close(
                &j,
                &dmatrix(&o.frame_jacobian(qs, &tip).unwrap()),
                TOL,
                &format!("{at}: J"),
            );
            let h = 1e-4;
            let jv = |t: f64| robot.tip_jacobian(&along(&q, &v, t)) * v;
            let fd = (jv(h) - jv(-h)) / (2.0 * h);
            assert_close(
                &robot.tip_jacobian_dot_v(&q, &v),
                &fd,
                1e-6,
                &format!("{at}: J̇·v"),
            );
        }
    }
}

/// A fixture of Pinocchio's free-flyer model of the same URDF, if there is one.
fn fixture_for(spec: &Spec) -> Option<Value> {
    let folder = std::path::Path::new(REPO).join("tests/fixtures/floating");
    let urdf = spec.urdf_path.canonicalize().ok()?;
    std::fs::read_dir(folder).ok()?.find_map(|entry| {
        let text = std::fs::read_to_string(entry.ok()?.path()).ok()?;
        let fx: Value = serde_json::from_str(&text).ok()?;
        let theirs = std::path::Path::new(REPO)
            .join(fx["urdf"].as_str()?)
            .canonicalize()
            .ok()?;
        (theirs == urdf).then_some(fx)
    })
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn rows<const R: usize, const C: usize>(v: &Value) -> Matrix<R, C> {
    let rows: Vec<Vec<f64>> = v.as_array().unwrap().iter().map(numbers).collect();
    assert_eq!((rows.len(), rows[0].len()), (R, C));
    Matrix::<R, C>::from_fn(|i, j| rows[i][j])
}

/// The generated functions at Pinocchio's points, λ = Pinocchio's parameters (the specs here
/// make every body's standard parameters uncertain, the base's first). Returns the worst
/// relative difference seen.
fn check_against_pinocchio<M, const NQ: usize, const NV: usize, const P: usize>(
    module: &str,
    robot: M,
) -> Option<f64>
where
    M: FloatingBase<NQ, NV, P>,
{
    let (spec, model) = load(&robot_spec(module));
    let fx = fixture_for(&spec)?;
    let names: Vec<&str> = fx["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(names, M::JOINT_NAMES, "{module}: joint order");
    let lambda = Vector::<P>::from_column_slice(&numbers(&fx["params"]));
    assert_close(
        &lambda,
        &robot.nominal(),
        1e-12,
        &format!("{module}: λ is Pinocchio's parameters"),
    );
    let (_, extras) = spec.apply(&model, &spec.nominal_symbols()).unwrap();
    let tip = &model.links[spec.tip].name;
    let mut worst = 0.0f64;
    let mut compare = |ours: &[f64], theirs: &[f64], what: &str| {
        for (a, b) in ours.iter().zip(theirs) {
            let e = (a - b).abs() / b.abs().max(1.0);
            assert!(
                e <= TOL,
                "{module} {what}: ours {a} vs Pinocchio {b} (relative {e:e})"
            );
            worst = worst.max(e);
        }
    };
    for (k, p) in fx["points"].as_array().unwrap().iter().enumerate() {
        let q = Vector::<NQ>::from_column_slice(&numbers(&p["q"]));
        let v = Vector::<NV>::from_column_slice(&numbers(&p["v"]));
        let vd = Vector::<NV>::from_column_slice(&numbers(&p["a"]));
        // Pinocchio's c and τ leave out the URDF's joint damping and friction, which the spec keeps.
        let friction = Vector::<NV>::from_fn(|i, _| {
            if i < 6 {
                return 0.0;
            }
            let (vj, j) = (v[i], i - 6);
            extras.viscous[j] * vj
                + extras.coulomb[j]
                    * if vj > 0.0 {
                        1.0
                    } else if vj < 0.0 {
                        -1.0
                    } else {
                        0.0
                    }
        });
        let at = |what: &str| format!("point {k} {what}");
        compare(
            robot.mass_matrix(&q, &lambda).as_slice(),
            rows::<NV, NV>(&p["M"]).as_slice(),
            &at("M"),
        );
        let c = robot.coriolis_and_friction(&q, &v, &lambda) - friction;
        compare(c.as_slice(), &numbers(&p["c"]), &at("c"));
        compare(
            robot.gravity(&q, &lambda).as_slice(),
            &numbers(&p["g"]),
            &at("g"),
        );
        let tau = robot.inverse_dynamics(&q, &v, &vd, &lambda) - friction;
        compare(tau.as_slice(), &numbers(&p["tau"]), &at("τ"));
        compare(
            robot.regressor(&q, &v, &vd).as_slice(),
            rows::<NV, P>(&p["Y"]).as_slice(),
            &at("Y"),
        );
        let frame = p["frames"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["frame"] == tip.as_str())
            .unwrap();
        let pose = robot.tip_pose(&q);
        let r = pose.rotation.to_rotation_matrix();
        compare(
            r.matrix().as_slice(),
            rows::<3, 3>(&frame["R"]).as_slice(),
            &at("tip R"),
        );
        compare(
            pose.translation.vector.as_slice(),
            &numbers(&frame["p"]),
            &at("tip p"),
        );
        compare(
            robot.tip_jacobian(&q).as_slice(),
            rows::<6, NV>(&frame["J"]).as_slice(),
            &at("tip J"),
        );
    }
    Some(worst)
}

/// Largest |f64 − f32| over the largest |f64| entry.
fn relative_error(double: &[f64], single: &[f32]) -> f64 {
    let scale = double.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let error = double
        .iter()
        .zip(single)
        .fold(0.0f64, |m, (x, y)| m.max((x - f64::from(*y)).abs()));
    error / scale.max(1e-300)
}

macro_rules! floating_tests {
    ($module:ident, $ty:ident, $nq:expr, $nv:expr, $p:expr) => {
        mod $module {
            use dynreg::{FloatingBase, PhysicalParameters, Vector};
            use dynreg_robots::$module::$ty;

            #[test]
            fn matches_the_oracle() {
                super::check_against_oracle::<$ty, $nq, $nv, $p, { <$ty>::NUM_SYMBOLS }>(
                    stringify!($module),
                    $ty,
                );
                let _ = <$ty as PhysicalParameters<{ <$ty>::NUM_SYMBOLS }, $p>>::SYMBOL_NAMES;
            }

            #[test]
            fn matches_pinocchio() {
                let worst =
                    super::check_against_pinocchio::<$ty, $nq, $nv, $p>(stringify!($module), $ty);
                eprintln!(
                    "{}: worst relative difference from Pinocchio {worst:?}",
                    stringify!($module)
                );
            }

            #[test]
            fn f32_matches_f64() {
                let robot = $ty;
                let mut rng = super::Rng::new(7);
                let mut worst = 0.0f64;
                for _ in 0..20 {
                    let q: Vector<$nq> = super::configuration(&mut rng);
                    let v: Vector<$nv> = rng.vector(2.0);
                    let l = robot.nominal();
                    let (q32, v32, l32) = (q.cast::<f32>(), v.cast::<f32>(), l.cast::<f32>());
                    for e in [
                        super::relative_error(
                            robot.inverse_dynamics(&q, &v, &v, &l).as_slice(),
                            robot
                                .inverse_dynamics_f32(&q32, &v32, &v32, &l32)
                                .as_slice(),
                        ),
                        super::relative_error(
                            robot.mass_matrix(&q, &l).as_slice(),
                            robot.mass_matrix_f32(&q32, &l32).as_slice(),
                        ),
                        super::relative_error(
                            robot.regressor(&q, &v, &v).as_slice(),
                            robot.regressor_f32(&q32, &v32, &v32).as_slice(),
                        ),
                        super::relative_error(
                            robot.tip_jacobian(&q).as_slice(),
                            robot.tip_jacobian_f32(&q32).as_slice(),
                        ),
                    ] {
                        worst = worst.max(e);
                    }
                }
                assert!(
                    worst < 2e-5,
                    "{}: worst relative error {worst:e}",
                    stringify!($module)
                );
            }
        }
    };
}

dynreg_robots::for_each_floating_robot!(floating_tests);

/// At least one floating model is generated, and each has a Pinocchio fixture of its URDF.
#[test]
fn every_floating_robot_has_a_pinocchio_fixture() {
    let mut count = 0;
    macro_rules! fixture {
        ($module:ident, $ty:ident, $nq:expr, $nv:expr, $p:expr) => {{
            let (spec, _) = load(&robot_spec(stringify!($module)));
            assert!(
                fixture_for(&spec).is_some(),
                "{}: no fixture of its URDF",
                stringify!($module)
            );
            count += 1;
        }};
    }
    dynreg_robots::for_each_floating_robot!(fixture);
    assert!(count >= 1, "no floating-base model in robots/");
}
