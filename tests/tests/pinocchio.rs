//! Every generated model against the Pinocchio fixtures (tests/fixtures/*.json, written by
//! tools/pinocchio_fixtures.py) of its URDF, at the URDF's own parameters: payloads whose mass is
//! a symbol are set to zero. What the spec adds beyond the URDF and Pinocchio does not model
//! (friction, armature, a payload that cannot vanish) is taken off as computed by the numeric
//! oracle, spec minus bare URDF; for most robots that difference is exactly zero and the
//! comparison independent of the oracle. Joints are matched by name.

mod support;

use dynreg::{Manipulator, Matrix, PhysicalParameters, Vector};
use nalgebra::DMatrix;
use serde_json::Value;
use std::path::{Path, PathBuf};
use support::{Oracle, TOL, assert_close, load, robot_spec};

struct Fixture {
    file: PathBuf,
    urdf: PathBuf,
    json: Value,
}

fn fixtures() -> Vec<Fixture> {
    let folder = Path::new(support::REPO).join("tests/fixtures");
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
            let json: Value = serde_json::from_str(&text).expect("fixture is JSON");
            let urdf = Path::new(support::REPO)
                .join(json["urdf"].as_str().expect("fixture names its URDF"))
                .canonicalize()
                .expect("the fixture's URDF exists");
            Fixture { file, urdf, json }
        })
        .collect()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

fn rows(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("rows").iter().map(numbers).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// Whether the spec at `oracle`'s symbols has exactly the URDF's body parameters.
fn same_bodies(oracle: &Oracle, fixture: &Fixture) -> bool {
    let ours = oracle.robot.params();
    let theirs = numbers(&fixture.json["params"]);
    let scale = theirs.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    ours.len() == theirs.len()
        && ours
            .iter()
            .zip(&theirs)
            .all(|(a, b)| (a - b).abs() <= TOL * scale)
}

/// Compares one robot with the fixture of its URDF; returns false when it cannot be compared.
fn compare<M, const N: usize, const P: usize, const S: usize>(module: &str, robot: M) -> bool
where
    M: Manipulator<N, P> + PhysicalParameters<S, P>,
{
    let (spec, model) = load(&robot_spec(module));
    let urdf = spec.urdf_path.canonicalize().expect("URDF exists");
    let Some(fixture) = fixtures().into_iter().find(|f| f.urdf == urdf) else {
        eprintln!("{module}: no Pinocchio fixture for {}", urdf.display());
        return false;
    };
    // The URDF's own parameters: payloads with a symbolic mass vanish at mass zero.
    let mut symbols = spec.nominal_symbols();
    for payload in &spec.payloads {
        let mass = format!("{}.mass", payload.name);
        match spec.symbols.iter().position(|s| s.name == mass) {
            Some(k) => symbols[k] = 0.0,
            None => {
                eprintln!("{module}: payload {:?} has a fixed mass", payload.name);
                return false;
            }
        }
    }
    let oracle = Oracle::new(&spec, &model, &symbols);
    if spec.base != 0 {
        eprintln!("{module}: its base is not the URDF root; not compared with Pinocchio");
        return false;
    }
    let direct = same_bodies(&oracle, &fixture);
    if !direct {
        eprintln!(
            "{module}: the spec adds bodies the URDF lacks; they are taken off by the oracle"
        );
    }
    let fixture_gravity = numbers(&fixture.json["gravity"]);
    let bare = dynreg_codegen::numeric::Robot::new(
        &model,
        [fixture_gravity[0], fixture_gravity[1], fixture_gravity[2]],
    )
    .expect("the URDF's robot");
    let lambda = robot.lambda_from_symbols(&Vector::<S>::from_column_slice(&symbols));
    let names: Vec<&str> = fixture.json["joint_names"]
        .as_array()
        .expect("joint_names")
        .iter()
        .map(|n| n.as_str().expect("a joint name"))
        .collect();
    assert_eq!(names.len(), N, "{module}: number of joints");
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
        let m = rows(v);
        let mut out = Matrix::<N, N>::zeros();
        for (i, &k) in order.iter().enumerate() {
            for (j, &l) in order.iter().enumerate() {
                out[(k, l)] = m[(i, j)];
            }
        }
        out
    };
    let same_gravity = oracle.robot.gravity().to_vec() == fixture_gravity;
    if !same_gravity {
        eprintln!("{module}: gravity differs from the fixture's; g and τ not compared");
    }
    // Standard parameters of every body in joint order: the regressor is Pinocchio's Y.
    let standard_columns: Option<Vec<usize>> = (direct && P == 10 * N)
        .then(|| {
            (0..N)
                .flat_map(|body| {
                    let head = &model.links[model.joints[model.dofs[body]].child].name;
                    dynreg_codegen::spec::STANDARD_FIELDS
                        .iter()
                        .map(move |field| format!("{head}.{field}"))
                })
                .map(|name| M::PARAM_NAMES.iter().position(|p| *p == name))
                .collect()
        })
        .flatten();

    let points = fixture.json["points"].as_array().expect("points");
    for (k, point) in points.iter().enumerate() {
        let at = |what: &str| format!("{module} vs {} point {k}: {what}", fixture.file.display());
        let (q, v, a) = (
            vector_of(&point["q"]),
            vector_of(&point["v"]),
            vector_of(&point["a"]),
        );
        // What the spec adds: friction and armature always, bodies unless `direct`.
        let (qs, vs, as_) = (q.as_slice(), v.as_slice(), a.as_slice());
        let added_m = oracle.mass_matrix(&q) - support::matrix::<N, N>(&bare.mass_matrix(qs));
        let added_c = oracle.coriolis_and_friction(&q, &v)
            - support::vector::<N>(&bare.coriolis_and_friction(qs, vs));
        let added_g = oracle.gravity(&q) - support::vector::<N>(&bare.gravity_torque(qs));
        let added_tau = oracle.inverse_dynamics(&q, &v, &a)
            - support::vector::<N>(&bare.inverse_dynamics(qs, vs, as_));
        assert_close(
            &at("M"),
            &(robot.mass_matrix(&q, &lambda) - added_m),
            &matrix_of(&point["M"]),
            TOL,
        );
        assert_close(
            &at("c"),
            &(robot.coriolis_and_friction(&q, &v, &lambda) - added_c),
            &vector_of(&point["c"]),
            TOL,
        );
        if same_gravity {
            assert_close(
                &at("g"),
                &(robot.gravity(&q, &lambda) - added_g),
                &vector_of(&point["g"]),
                TOL,
            );
            let tau = robot.inverse_dynamics(&q, &v, &a, &lambda) - added_tau;
            assert_close(&at("tau"), &tau, &vector_of(&point["tau"]), TOL);
            if let Some(columns) = &standard_columns {
                let y_fixture = rows(&point["Y"]);
                let y = robot.regressor(&q, &v, &a);
                let mut y_ours = DMatrix::<f64>::zeros(N, 10 * N);
                for (i, &ri) in order.iter().enumerate() {
                    for (j, &bj) in order.iter().enumerate() {
                        for f in 0..10 {
                            y_ours[(i, 10 * j + f)] = y[(ri, columns[10 * bj + f])];
                        }
                    }
                }
                let scale = y_fixture.amax().max(1.0);
                let error = (&y_ours - &y_fixture).amax();
                assert!(error <= TOL * scale, "{}: error {error:e}", at("Y"));
            }
        }
        let frame = point["frames"]
            .as_array()
            .expect("frames")
            .iter()
            .find(|f| f["frame"].as_str() == Some(oracle.tip.as_str()))
            .unwrap_or_else(|| panic!("{}", at("tip frame missing from the fixture")));
        let pose = robot.tip_pose(&q);
        let p = numbers(&frame["p"]);
        assert_close(
            &at("tip position"),
            &pose.translation.vector,
            &nalgebra::Vector3::new(p[0], p[1], p[2]),
            TOL,
        );
        let r = rows(&frame["R"]);
        assert_close(
            &at("tip rotation"),
            pose.rotation.to_rotation_matrix().matrix(),
            &nalgebra::Matrix3::from_fn(|i, j| r[(i, j)]),
            TOL,
        );
        let j_fixture = rows(&frame["J"]);
        let mut j = Matrix::<6, N>::zeros();
        for (i, &col) in order.iter().enumerate() {
            for row in 0..6 {
                j[(row, col)] = j_fixture[(row, i)];
            }
        }
        assert_close(&at("tip Jacobian"), &robot.tip_jacobian(&q), &j, TOL);
    }
    true
}

#[test]
fn generated_models_match_pinocchio() {
    let mut compared: Vec<PathBuf> = Vec::new();
    macro_rules! check {
        ($module:ident, $ty:ident, $n:expr, $p:expr) => {{
            use dynreg_robots::$module::$ty;
            if compare::<$ty, $n, $p, { $ty::NUM_SYMBOLS }>(stringify!($module), $ty) {
                eprintln!("{}: matches Pinocchio", stringify!($module));
                let (spec, _) = load(&robot_spec(stringify!($module)));
                compared.push(spec.urdf_path.canonicalize().expect("URDF exists"));
            }
        }};
    }
    dynreg_robots::for_each_robot!(check);
    for fixture in fixtures() {
        assert!(
            compared.contains(&fixture.urdf),
            "no generated model was compared with {}",
            fixture.file.display()
        );
    }
}
