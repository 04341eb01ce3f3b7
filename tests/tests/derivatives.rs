//! The generated derivatives (`dynreg::Derivatives`) of every robot: against central differences
//! of the generated functions themselves, against exact identities (∂τ/∂q̇ = 2C + diag(viscous),
//! D·∂q̈/∂τ = 1, the linearized step), and against Pinocchio's analytical derivatives
//! (tests/fixtures/derivatives/*.json, written by tools/pinocchio_derivative_fixtures.py) at the
//! URDF's parameters, joints matched by name.

mod support;

use dynreg::linearize::{Integrator, linearize};
use dynreg::{Derivatives, Matrix, PhysicalParameters, Vector};
use serde_json::Value;
use std::path::{Path, PathBuf};
use support::{Oracle, Rng, TOL, load, perturbed_symbols, robot_spec};

/// Central-difference step. The truncation error is h²/6·|f'''| ≈ 2e-11·|f'''| and the rounding
/// error ε·|f|/h ≈ 2e-11·|f|; the dynamics' third derivatives are of the size of the torques
/// themselves (products of sines and cosines times inertias), so both stay below 1e-9 of the
/// largest entry, and [`FD_TOL`] leaves two orders of magnitude to that.
const STEP: f64 = 1e-5;
/// Relative tolerance of a comparison with central differences, to the largest entry.
const FD_TOL: f64 = 1e-7;

/// max |a − b| ≤ tol·max(1, max |b|).
fn assert_close<const R: usize, const C: usize>(
    what: &str,
    a: &Matrix<R, C>,
    b: &Matrix<R, C>,
    tol: f64,
) {
    let scale = b.amax().max(1.0);
    let error = (a - b).amax();
    assert!(
        error <= tol * scale,
        "{what}: error {error:e} > {tol:e}·{scale:e}\nours {a}\nreference {b}"
    );
}

/// Column j: (f(x + h·eⱼ) − f(x − h·eⱼ)) / 2h.
fn central<const N: usize>(x: &Vector<N>, f: impl Fn(&Vector<N>) -> Vector<N>) -> Matrix<N, N> {
    Matrix::<N, N>::from_fn(|i, j| {
        let mut plus = *x;
        let mut minus = *x;
        plus[j] += STEP;
        minus[j] -= STEP;
        (f(&plus)[i] - f(&minus)[i]) / (2.0 * STEP)
    })
}

/// Random velocities at least 0.05 from zero in every joint, so that sign(q̇) (Coulomb friction)
/// is constant across every central difference.
fn velocities<const N: usize>(rng: &mut Rng) -> Vector<N> {
    rng.vector::<N>(2.0).map(|v| {
        if v.abs() < 0.05 {
            v.signum() * 0.05 + v
        } else {
            v
        }
    })
}

/// A random state of a robot: λ at perturbed symbols, q, q̇ (away from 0), q̈.
struct Point<const N: usize, const P: usize> {
    lambda: Vector<P>,
    q: Vector<N>,
    qd: Vector<N>,
    qdd: Vector<N>,
}

fn points<M, const N: usize, const P: usize, const S: usize>(
    module: &str,
    robot: &M,
) -> Vec<Point<N, P>>
where
    M: PhysicalParameters<S, P>,
{
    let (spec, _) = load(&robot_spec(module));
    let mut rng = Rng::new(0xd1ff_0000 + module.len() as u64);
    (0..4)
        .map(|_| {
            let symbols = perturbed_symbols(&spec, &mut rng);
            Point {
                lambda: robot.lambda_from_symbols(&Vector::<S>::from_column_slice(&symbols)),
                q: rng.vector::<N>(3.0),
                qd: velocities::<N>(&mut rng),
                qdd: rng.vector::<N>(3.0),
            }
        })
        .collect()
}

/// ∂τ/∂q, ∂τ/∂q̇ and ∂g/∂q against central differences, and ∂τ/∂q̇ = 2C + diagonal.
fn generated_against_differences<M, const N: usize, const P: usize, const S: usize>(
    module: &str,
    robot: M,
) where
    M: Derivatives<N, P> + PhysicalParameters<S, P>,
{
    for (k, x) in points(module, &robot).iter().enumerate() {
        let at = |what: &str| format!("{module} state {k}: {what}");
        let (q, qd, qdd, lambda) = (&x.q, &x.qd, &x.qdd, &x.lambda);
        let tau_dq = robot.inverse_dynamics_dq(q, qd, qdd, lambda);
        let reference = central(q, |q| robot.inverse_dynamics(q, qd, qdd, lambda));
        assert_close(&at("∂τ/∂q"), &tau_dq, &reference, FD_TOL);
        let tau_dqd = robot.inverse_dynamics_dqd(q, qd, lambda);
        let reference = central(qd, |qd| robot.inverse_dynamics(q, qd, qdd, lambda));
        assert_close(&at("∂τ/∂q̇"), &tau_dqd, &reference, FD_TOL);
        // ∂(C(q, q̇)q̇)/∂q̇ = 2·C(q, q̇) exactly; friction adds only to the diagonal.
        let mut off_diagonal = tau_dqd - 2.0 * robot.coriolis_matrix(q, qd, lambda);
        off_diagonal.fill_diagonal(0.0);
        assert_close(
            &at("∂τ/∂q̇ − 2C off the diagonal"),
            &off_diagonal,
            &Matrix::<N, N>::zeros(),
            TOL * tau_dqd.amax().max(1.0),
        );
        let g_dq = robot.gravity_dq(q, lambda);
        let reference = central(q, |q| robot.gravity(q, lambda));
        assert_close(&at("∂g/∂q"), &g_dq, &reference, FD_TOL);
    }
}

/// Forward dynamics at τ = ID(q, q̇, q̈) returns q̈, and its derivatives are the differences of
/// the forward dynamics; at the nominal λ, since perturbed standard parameters need not give a
/// positive definite D.
fn forward_against_differences<M, const N: usize, const P: usize, const S: usize>(
    module: &str,
    robot: M,
) where
    M: Derivatives<N, P> + PhysicalParameters<S, P>,
{
    let lambda = &robot.nominal();
    for (k, x) in points(module, &robot).iter().enumerate() {
        let at = |what: &str| format!("{module} state {k}: {what}");
        let (q, qd, qdd) = (&x.q, &x.qd, &x.qdd);
        let tau = robot.inverse_dynamics(q, qd, qdd, lambda);
        let fd = robot
            .forward_dynamics_derivatives(q, qd, &tau, lambda)
            .expect("D positive definite");
        assert_close(&at("q̈ of FD(ID(q̈))"), &fd.qdd, qdd, TOL * 1e2);
        let forward = |q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>| {
            robot
                .forward_dynamics(q, qd, tau, lambda)
                .expect("D positive definite")
        };
        assert_close(&at("forward_dynamics"), &forward(q, qd, &tau), &fd.qdd, TOL);
        let fd_tol = FD_TOL * 10.0; // D⁻¹ amplifies both error terms by its condition
        assert_close(
            &at("∂q̈/∂q"),
            &fd.qdd_dq,
            &central(q, |q| forward(q, qd, &tau)),
            fd_tol,
        );
        assert_close(
            &at("∂q̈/∂q̇"),
            &fd.qdd_dqd,
            &central(qd, |qd| forward(q, qd, &tau)),
            fd_tol,
        );
        assert_close(
            &at("∂q̈/∂τ"),
            &fd.qdd_dtau,
            &central(&tau, |tau| forward(q, qd, tau)),
            fd_tol,
        );
        assert_close(
            &at("D·∂q̈/∂τ"),
            &(robot.mass_matrix(q, lambda) * fd.qdd_dtau),
            &Matrix::<N, N>::identity(),
            TOL,
        );
    }
}

fn linearization_against_differences<M, const N: usize, const P: usize, const S: usize>(
    module: &str,
    robot: M,
) where
    M: Derivatives<N, P> + PhysicalParameters<S, P>,
{
    let lambda = &robot.nominal();
    for (k, x) in points(module, &robot).iter().enumerate() {
        let tau = robot.inverse_dynamics(&x.q, &x.qd, &x.qdd, lambda);
        let at = format!("{module} state {k}: linearized step");
        linearized_step(&at, &robot, &x.q, &x.qd, &tau, lambda);
    }
}

/// The (A, B) of both integrators against central differences of the step they linearize.
fn linearized_step<M, const N: usize, const P: usize>(
    what: &str,
    robot: &M,
    q: &Vector<N>,
    qd: &Vector<N>,
    tau: &Vector<N>,
    lambda: &Vector<P>,
) where
    M: Derivatives<N, P>,
{
    let h = 0.01;
    for integrator in [Integrator::SemiImplicitEuler, Integrator::ExplicitEuler] {
        let at = |part: &str| format!("{what} {integrator:?} {part}");
        let lin = linearize(robot, q, qd, tau, lambda, h, integrator).expect("D positive definite");
        let step = |q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>| {
            let qdd = robot
                .forward_dynamics(q, qd, tau, lambda)
                .expect("D positive definite");
            let qd_next = qd + qdd * h;
            match integrator {
                Integrator::SemiImplicitEuler => (q + qd_next * h, qd_next),
                Integrator::ExplicitEuler => (q + qd * h, qd_next),
            }
        };
        let (q_next, qd_next) = step(q, qd, tau);
        assert_close(&at("q⁺"), &lin.q_next, &q_next, TOL);
        assert_close(&at("q̇⁺"), &lin.qd_next, &qd_next, TOL);
        let top = |f: &dyn Fn(&Vector<N>) -> (Vector<N>, Vector<N>), x: &Vector<N>| {
            (central(x, |x| f(x).0), central(x, |x| f(x).1))
        };
        let (a11, a21) = top(&|q| step(q, qd, tau), q);
        let (a12, a22) = top(&|qd| step(q, qd, tau), qd);
        let (b1, b2) = top(&|tau| step(q, qd, tau), tau);
        let tol = FD_TOL * 10.0;
        assert_close(&at("A11"), &lin.a.b11, &a11, tol);
        assert_close(&at("A12"), &lin.a.b12, &a12, tol);
        assert_close(&at("A21"), &lin.a.b21, &a21, tol);
        assert_close(&at("A22"), &lin.a.b22, &a22, tol);
        assert_close(&at("B top"), &lin.b_q, &b1, tol);
        assert_close(&at("B bottom"), &lin.b_qd, &b2, tol);
    }
}

macro_rules! for_every_robot {
    ($test:ident) => {{
        macro_rules! check {
            ($module:ident, $ty:ident, $n:expr, $p:expr) => {{
                use dynreg_robots::$module::$ty;
                $test::<$ty, $n, $p, { $ty::NUM_SYMBOLS }>(stringify!($module), $ty);
            }};
        }
        dynreg_robots::for_each_robot!(check);
    }};
}

#[test]
fn generated_derivatives_match_central_differences() {
    for_every_robot!(generated_against_differences);
}

#[test]
fn forward_dynamics_derivatives_match_central_differences() {
    for_every_robot!(forward_against_differences);
}

#[test]
fn linearization_matches_central_differences() {
    for_every_robot!(linearization_against_differences);
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn fixture_files() -> Vec<(PathBuf, Value)> {
    let folder = Path::new(support::REPO).join("tests/fixtures/derivatives");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
        .unwrap_or_else(|e| panic!("{}: {e}", folder.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|file| {
            let text = std::fs::read_to_string(&file).expect("fixture readable");
            let json = serde_json::from_str(&text).expect("fixture is JSON");
            (file, json)
        })
        .collect()
}

/// Compares one robot with the derivative fixture of its URDF; returns the URDF when compared.
fn against_pinocchio<M, const N: usize, const P: usize, const S: usize>(
    module: &str,
    robot: M,
) -> Option<PathBuf>
where
    M: Derivatives<N, P> + PhysicalParameters<S, P>,
{
    let (spec, model) = load(&robot_spec(module));
    let urdf = spec.urdf_path.canonicalize().expect("URDF exists");
    let (file, json) = fixture_files().into_iter().find(|(_, json)| {
        let theirs = Path::new(support::REPO).join(json["urdf"].as_str().expect("urdf"));
        theirs.canonicalize().ok().as_ref() == Some(&urdf)
    })?;
    if spec.base != 0 {
        eprintln!("{module}: its base is not the URDF root; not compared");
        return None;
    }
    // The URDF's own bodies: payloads whose mass is a symbol vanish at mass zero.
    let mut symbols = spec.nominal_symbols();
    for payload in &spec.payloads {
        let mass = format!("{}.mass", payload.name);
        symbols[spec.symbols.iter().position(|s| s.name == mass)?] = 0.0;
    }
    let oracle = Oracle::new(&spec, &model, &symbols);
    let fixture_gravity = numbers(&json["gravity"]);
    let bare = dynreg_codegen::numeric::Robot::new(
        &model,
        [fixture_gravity[0], fixture_gravity[1], fixture_gravity[2]],
    )
    .expect("the URDF's robot");
    let (ours, theirs) = (oracle.robot.params(), bare.params());
    let same_bodies =
        ours.len() == theirs.len() && (&ours - &theirs).amax() <= TOL * theirs.amax().max(1.0);
    if !same_bodies || oracle.robot.gravity() != bare.gravity() {
        eprintln!("{module}: the spec's bodies or gravity differ from the URDF's; not compared");
        return None;
    }
    // Friction and rotor inertia, which Pinocchio's algorithms leave out, are added analytically:
    // ∂τ/∂q̇ gains diag(viscous), τ gains F(q̇); rotor inertia would change D itself.
    let viscous =
        Matrix::<N, N>::from_diagonal(&Vector::<N>::from_fn(|i, _| oracle.extras[i].viscous));
    let no_armature = oracle.extras.iter().all(|e| e.armature == 0.0);
    let lambda = robot.lambda_from_symbols(&Vector::<S>::from_column_slice(&symbols));
    let names: Vec<&str> = json["joint_names"]
        .as_array()
        .expect("joint_names")
        .iter()
        .map(|n| n.as_str().expect("a joint name"))
        .collect();
    // ours[order[i]] is the fixture's joint i.
    let order: Vec<usize> = names
        .iter()
        .map(|name| {
            M::JOINT_NAMES
                .iter()
                .position(|ours| ours == name)
                .unwrap_or_else(|| panic!("{module}: fixture joint {name:?} is not generated"))
        })
        .collect();
    let vector_of = |v: &Value| {
        let x = numbers(v);
        let mut out = Vector::<N>::zeros();
        for (i, &k) in order.iter().enumerate() {
            out[k] = x[i];
        }
        out
    };
    let matrix_of = |v: &Value| {
        let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
        let mut out = Matrix::<N, N>::zeros();
        for (i, &k) in order.iter().enumerate() {
            for (j, &l) in order.iter().enumerate() {
                out[(k, l)] = rows[i][j];
            }
        }
        out
    };
    for (k, point) in json["points"]
        .as_array()
        .expect("points")
        .iter()
        .enumerate()
    {
        let at = |what: &str| format!("{module} vs {} point {k}: {what}", file.display());
        let (q, v, a) = (
            vector_of(&point["q"]),
            vector_of(&point["v"]),
            vector_of(&point["a"]),
        );
        assert_close(
            &at("∂τ/∂q"),
            &robot.inverse_dynamics_dq(&q, &v, &a, &lambda),
            &matrix_of(&point["dtau_dq"]),
            TOL,
        );
        assert_close(
            &at("∂τ/∂q̇"),
            &robot.inverse_dynamics_dqd(&q, &v, &lambda),
            &(matrix_of(&point["dtau_dv"]) + viscous),
            TOL,
        );
        assert_close(
            &at("∂g/∂q"),
            &robot.gravity_dq(&q, &lambda),
            &matrix_of(&point["dg_dq"]),
            TOL,
        );
        if !no_armature {
            continue;
        }
        // The same q̈ = a under our friction: τ + F(q̇).
        let tau = vector_of(&point["tau"]) + oracle.friction(&v);
        let fd = robot
            .forward_dynamics_derivatives(&q, &v, &tau, &lambda)
            .expect("D positive definite");
        let d_inv = matrix_of(&point["ddq_dtau"]);
        assert_close(&at("q̈"), &fd.qdd, &a, TOL);
        assert_close(&at("∂q̈/∂q"), &fd.qdd_dq, &matrix_of(&point["ddq_dq"]), TOL);
        assert_close(
            &at("∂q̈/∂q̇"),
            &fd.qdd_dqd,
            &(matrix_of(&point["ddq_dv"]) - d_inv * viscous),
            TOL,
        );
        assert_close(&at("∂q̈/∂τ"), &fd.qdd_dtau, &d_inv, TOL);
    }
    if !no_armature {
        eprintln!("{module}: rotor inertia changes D; forward-dynamics derivatives not compared");
    }
    Some(urdf)
}

#[test]
fn derivatives_match_pinocchio() {
    let mut compared: Vec<PathBuf> = Vec::new();
    macro_rules! check {
        ($module:ident, $ty:ident, $n:expr, $p:expr) => {{
            use dynreg_robots::$module::$ty;
            if let Some(urdf) =
                against_pinocchio::<$ty, $n, $p, { $ty::NUM_SYMBOLS }>(stringify!($module), $ty)
            {
                eprintln!("{}: derivatives match Pinocchio", stringify!($module));
                compared.push(urdf);
            }
        }};
    }
    dynreg_robots::for_each_robot!(check);
    for (file, json) in fixture_files() {
        let urdf = Path::new(support::REPO)
            .join(json["urdf"].as_str().expect("urdf"))
            .canonicalize()
            .expect("URDF exists");
        assert!(
            compared.contains(&urdf),
            "no generated model was compared with {}",
            file.display()
        );
    }
}
