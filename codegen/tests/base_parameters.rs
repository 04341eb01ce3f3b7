//! Base parameters of every robot spec and of random torture trees (arbitrary axes, prismatic
//! joints, branches, tilted origins): the base model's functions at λ_base = map(λ) equal the full
//! model's at λ, the null space changes no torque, and the minimum-norm inverse is one.

use dynreg_codegen::Spec;
use dynreg_codegen::model::{Model, load_urdf, parse_urdf};
use dynreg_codegen::{
    BaseParameters, Derived, FunctionId, Inputs, base_parameters, derive, reduce,
};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Agreement of the base model with the full one, relative to the size of the output.
const TOL: f64 = 1e-12;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.uniform()).collect()
    }
}

/// The full model, its base parameters, and the base model.
fn full_and_base(model: &Model, spec: &Spec) -> (Derived, BaseParameters, Derived) {
    let mut full = derive(model, spec).unwrap_or_else(|e| panic!("{e}"));
    let bp = base_parameters(&mut full).unwrap_or_else(|e| panic!("{e}"));
    let mut base = derive(model, spec).unwrap_or_else(|e| panic!("{e}"));
    reduce(&mut base, bp.clone());
    (full, bp, base)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let error = got
        .iter()
        .zip(want)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    let scale = max_abs(want);
    assert!(
        error <= tol * scale || error == 0.0,
        "{what}: error {error:e} against {scale:e}"
    );
}

/// Y (rows×cols, column-major) times x.
fn apply(y: &[f64], rows: usize, x: &[f64]) -> Vec<f64> {
    (0..rows)
        .map(|r| x.iter().enumerate().map(|(c, v)| y[c * rows + r] * v).sum())
        .collect()
}

fn check(what: &str, model: &Model, spec: &Spec, seed: u64) -> BaseParameters {
    let (full, bp, base) = full_and_base(model, spec);
    let (n, p, b) = (full.n(), full.p(), bp.b());
    assert_eq!(base.p(), b, "{what}: base model size");
    assert!(b <= p && b > 0, "{what}: B = {b} of {p}");
    // Exact regroupings give the full model's values to rounding; approximate ones (geometry a
    // hair from a degenerate one) to the limit they were accepted at.
    let tol = if bp.report.approximate.is_empty() {
        TOL
    } else {
        dynreg_codegen::APPROXIMATE_LIMIT
    };
    let mut rng = Rng(seed | 1);
    for trial in 0..6 {
        let at = |f: &str| format!("{what} (trial {trial}): {f}");
        let lambda: Vec<f64> = full
            .nominal()
            .iter()
            .map(|v| v * (1.0 + 0.3 * rng.uniform()) + 0.05 * rng.uniform())
            .collect();
        let lambda_b = bp.map(&lambda);
        let (q, qd, u) = (rng.vec(n, 3.0), rng.vec(n, 2.0), rng.vec(n, 3.0));
        let (qd_r, qdd_r) = (rng.vec(n, 1.5), rng.vec(n, 2.0));
        let full_in = Inputs {
            q: &q,
            qd: &qd,
            u: &u,
            qd_r: &qd_r,
            qdd_r: &qdd_r,
            lambda: &lambda,
            symbols: &[],
        };
        let base_in = Inputs {
            lambda: &lambda_b,
            ..full_in.clone()
        };
        for f in [
            FunctionId::InverseDynamics,
            FunctionId::MassMatrix,
            FunctionId::CoriolisAndFriction,
            FunctionId::CoriolisMatrix,
            FunctionId::Gravity,
            FunctionId::Friction,
            FunctionId::Known,
            FunctionId::KnownSlotineLi,
            FunctionId::TipPose,
            FunctionId::InverseDynamicsDq,
            FunctionId::InverseDynamicsDqd,
            FunctionId::GravityDq,
        ] {
            let want = full.eval(f, &full_in).expect("derived");
            let got = base.eval(f, &base_in).expect("derived");
            assert_close(&at(f.name()), &got, &want, tol);
        }
        for f in [
            FunctionId::Regressor,
            FunctionId::RegressorMassTimes,
            FunctionId::RegressorCoriolisAndFriction,
            FunctionId::RegressorGravity,
            FunctionId::RegressorSlotineLi,
        ] {
            let y_full = full.eval(f, &full_in).expect("derived");
            let y_base = base.eval(f, &base_in).expect("derived");
            assert_close(
                &at(&format!("{}·λ", f.name())),
                &apply(&y_base, n, &lambda_b),
                &apply(&y_full, n, &lambda),
                tol,
            );
            if f == FunctionId::Regressor {
                // The null space changes no torque: Y·(λ + t·v) = Y·λ with t·v as large as λ.
                let tau = apply(&y_full, n, &lambda);
                let size = max_abs(&lambda);
                for (k, v) in bp.null_space().iter().enumerate() {
                    let t = size / max_abs(v);
                    let moved: Vec<f64> = lambda.iter().zip(v).map(|(l, x)| l + t * x).collect();
                    assert_close(
                        &at(&format!("Y·(λ + t·null {k})")),
                        &apply(&y_full, n, &moved),
                        &tau,
                        tol,
                    );
                }
            }
        }
        let symbols: Vec<f64> = spec
            .nominal_symbols()
            .iter()
            .map(|v| v * (1.0 + 0.2 * rng.uniform()))
            .collect();
        let s_in = Inputs {
            symbols: &symbols,
            ..Inputs::default()
        };
        let full_l = full
            .eval(FunctionId::LambdaFromSymbols, &s_in)
            .expect("derived");
        let base_l = base
            .eval(FunctionId::LambdaFromSymbols, &s_in)
            .expect("derived");
        assert_close(&at("lambda_from_symbols"), &base_l, &bp.map(&full_l), TOL);
    }
    assert_close(
        &format!("{what}: NOMINAL"),
        base.nominal(),
        &bp.map(full.nominal()),
        0.0,
    );
    // BASE_FROM_FULL · FULL_FROM_BASE = I; the minimum-norm λ is orthogonal to the null space.
    let k = bp.base_from_full();
    let pinv = bp.full_from_base();
    for (i, row) in k.iter().enumerate() {
        for j in 0..b {
            let kp: f64 = row.iter().zip(&pinv).map(|(x, col)| x * col[j]).sum();
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((kp - want).abs() <= 1e-12, "{what}: K·K⁺ ({i}, {j}) = {kp}");
        }
    }
    for v in bp.null_space() {
        for j in 0..b {
            let dot: f64 = v.iter().zip(&pinv).map(|(x, row)| x * row[j]).sum();
            assert!(
                dot.abs() <= 1e-12,
                "{what}: K⁺ not orthogonal to the null space"
            );
        }
    }
    bp
}

fn robot_specs() -> Vec<PathBuf> {
    let mut specs: Vec<PathBuf> = std::fs::read_dir(repo().join("robots"))
        .expect("robots/")
        .filter_map(|e| e.ok())
        .map(|e| e.path().join("robot.toml"))
        .filter(|p| p.is_file())
        // A floating-base model has no base parameters yet (refused, see spec_errors.rs).
        .filter(|p| Spec::load(p).is_ok_and(|(spec, _)| !spec.floating_base))
        .collect();
    specs.sort();
    specs.push(repo().join("tests/specs/tilted/robot.toml"));
    specs.push(repo().join("tests/specs/tilted/mounted.toml"));
    specs
}

/// Every shipped spec, as written: standard bodies, selected fields, payloads, friction,
/// armature, symbol monomials and symbolic geometry.
#[test]
fn every_spec_reduces_to_its_base_parameters() {
    for (i, path) in robot_specs().iter().enumerate() {
        let (spec, model) = Spec::load(path).unwrap_or_else(|e| panic!("{e}"));
        let bp = check(&path.display().to_string(), &model, &spec, 17 + i as u64);
        assert!(
            bp.report.approximate.is_empty(),
            "{}: {:?}",
            path.display(),
            bp.report.approximate
        );
    }
}

/// Every shipped URDF with the 10 standard parameters of every body.
#[test]
fn every_urdf_with_standard_bodies() {
    for (i, path) in robot_specs().iter().enumerate() {
        let (spec, model) = Spec::load(path).unwrap_or_else(|e| panic!("{e}"));
        let text = format!(
            "urdf = {:?}\ntip = {:?}\nstandard_bodies = true\n",
            spec.urdf_as_written, model.links[spec.tip].name
        );
        let spec = Spec::parse(&text, path, &model).unwrap_or_else(|e| panic!("{e}"));
        check(
            &format!("{} (standard bodies)", path.display()),
            &model,
            &spec,
            91 + i as u64,
        );
    }
}

/// A random tree: `n` joints, each attached to a random earlier link, with a random unit axis
/// (or, with `parallel`, axes along z), a random origin and rpy, a fifth of them prismatic, and a
/// random physical inertia.
fn torture_urdf(rng: &mut Rng, n: usize, parallel: bool) -> String {
    let mut s = String::from("<robot name=\"torture\">\n  <link name=\"base\"/>\n");
    for j in 0..n {
        let parent = if j == 0 || rng.uniform() > 0.4 {
            if j == 0 {
                "base".to_string()
            } else {
                format!("l{}", j - 1)
            }
        } else {
            let k = ((rng.uniform() + 1.0) * 0.5 * j as f64) as usize;
            format!("l{}", k.min(j - 1))
        };
        let kind = if j > 0 && rng.uniform() > 0.6 {
            "prismatic"
        } else {
            "revolute"
        };
        let axis = if parallel {
            [0.0, 0.0, 1.0]
        } else {
            let a = [rng.uniform(), rng.uniform(), rng.uniform()];
            let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt().max(1e-3);
            [a[0] / norm, a[1] / norm, a[2] / norm]
        };
        let xyz = rng.vec(3, 0.3);
        let rpy = if parallel {
            vec![0.0; 3]
        } else {
            rng.vec(3, 1.5)
        };
        let (m, c) = (1.0 + rng.uniform().abs(), rng.vec(3, 0.1));
        let d = [
            0.02 + 0.004 * rng.uniform(),
            0.02 + 0.004 * rng.uniform(),
            0.02 + 0.004 * rng.uniform(),
        ];
        let _ = write!(
            s,
            "  <joint name=\"j{j}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"l{j}\"/>\n    \
             <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>\n    <axis xyz=\"{} {} {}\"/>\n    \
             <limit lower=\"-1\" upper=\"1\" effort=\"10\" velocity=\"1\"/>\n  </joint>\n  \
             <link name=\"l{j}\">\n    <inertial>\n      <origin xyz=\"{} {} {}\" rpy=\"{} 0 0\"/>\n      \
             <mass value=\"{m}\"/>\n      <inertia ixx=\"{}\" iyy=\"{}\" izz=\"{}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>\n    \
             </inertial>\n  </link>\n",
            xyz[0],
            xyz[1],
            xyz[2],
            rpy[0],
            rpy[1],
            rpy[2],
            axis[0],
            axis[1],
            axis[2],
            c[0],
            c[1],
            c[2],
            rng.uniform(),
            d[0],
            d[1],
            d[2],
        );
    }
    s.push_str("</robot>\n");
    s
}

#[test]
fn torture_trees() {
    let mut rng = Rng(0xDEC0DE);
    for case in 0..8 {
        let (n, parallel) = (3 + case % 4, case % 3 == 2);
        let urdf = torture_urdf(&mut rng, n, parallel);
        let model = parse_urdf(&urdf, "torture.urdf").unwrap_or_else(|e| panic!("{e}\n{urdf}"));
        let text = "urdf = \"torture.urdf\"\ntip = \"l0\"\nstandard_bodies = true\n\
                    [[joint]]\nname = \"j1\"\nuncertain = [\"viscous\", \"coulomb\", \"armature\"]\n";
        let scratch = tempfile::tempdir().expect("temp dir");
        let dir = scratch.path();
        std::fs::write(dir.join("torture.urdf"), &urdf).expect("write");
        let spec = Spec::parse(text, &dir.join("robot.toml"), &model)
            .unwrap_or_else(|e| panic!("{e}\n{urdf}"));
        let bp = check(
            &format!("torture {case} (n = {n}, parallel {parallel})"),
            &model,
            &spec,
            5 + case as u64,
        );
        assert!(
            bp.b() < bp.p_full(),
            "torture {case}: some parameters regroup"
        );
    }
}

#[test]
fn panda_matches_the_literature_count() {
    // Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca (2019) identify the Panda in 43 base
    // parameters of its 70 standard ones (friction aside).
    let path = repo().join("robots/panda/robot.urdf");
    let model = load_urdf(&path).unwrap_or_else(|e| panic!("{e}"));
    let text = "urdf = \"robot.urdf\"\ntip = \"panda_hand_tcp\"\nstandard_bodies = true\n";
    let spec = Spec::parse(text, &path.with_file_name("robot.toml"), &model)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut full = derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
    let bp = base_parameters(&mut full).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((bp.b(), bp.p_full()), (43, 70));
}
