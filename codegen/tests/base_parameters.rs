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
                // The null space changes no torque: Y·(λ + t·v) = Y·λ with t·v as large as λ,
                // to `tol` of the torque or of the terms that cancel in Y·t·v (Σ|Y||t·v|, which
                // on deep trees exceeds the torque by orders of magnitude), whichever is larger.
                let tau = apply(&y_full, n, &lambda);
                let size = max_abs(&lambda);
                let y_abs: Vec<f64> = y_full.iter().map(|x| x.abs()).collect();
                for (k, v) in bp.null_space().iter().enumerate() {
                    let t = size / max_abs(v);
                    let step: Vec<f64> = v.iter().map(|x| t * x).collect();
                    let moved: Vec<f64> = lambda.iter().zip(&step).map(|(l, x)| l + x).collect();
                    let got = apply(&y_full, n, &moved);
                    let error = got
                        .iter()
                        .zip(&tau)
                        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                    let step_abs: Vec<f64> = step.iter().map(|x| x.abs()).collect();
                    let cancelling = max_abs(&apply(&y_abs, n, &step_abs));
                    let scale = max_abs(&tau).max(cancelling);
                    assert!(
                        error <= tol * scale || error == 0.0,
                        "{}: error {error:e} against the torque {:e} and the cancelling terms {cancelling:e}",
                        at(&format!("Y·(λ + t·null {k})")),
                        max_abs(&tau)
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

/// URDFs from outside the repository (`tools/base_rank_sweep.py` writes the file named by
/// `DYNREG_EXTRA_RANKS`, with Pinocchio's rank of each stacked regressor): with the 10 standard
/// parameters of every body, B equals that rank and the base model reproduces the full one.
/// Without the variable there is nothing to check.
#[test]
fn hidden_urdfs_match_pinocchio_rank() {
    let Ok(file) = std::env::var("DYNREG_EXTRA_RANKS") else {
        return;
    };
    // A relative path is taken from the repository root, where the command is documented.
    let text =
        std::fs::read_to_string(repo().join(&file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    let sweep: serde_json::Value =
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
    let robots = sweep["robots"]
        .as_array()
        .unwrap_or_else(|| panic!("{file}: no `robots` list"));
    let mut failures = Vec::new();
    for (i, entry) in robots.iter().enumerate() {
        let field = |key: &str| {
            entry[key]
                .as_str()
                .unwrap_or_else(|| panic!("{file}: robots[{i}].{key} missing"))
                .to_string()
        };
        let (urdf, tip) = (PathBuf::from(field("urdf")), field("tip"));
        let rank = entry["rank"]
            .as_u64()
            .unwrap_or_else(|| panic!("{file}: robots[{i}].rank missing"))
            as usize;
        let gravity = &entry["gravity"];
        // A URDF the model layer refuses (an inertia no rigid body has, say) has no base
        // parameters to compare: it is listed, not counted as a disagreement.
        let model = match load_urdf(&urdf) {
            Ok(m) => m,
            Err(e) => {
                eprintln!("{}: refused: {e}", urdf.display());
                continue;
            }
        };
        let spec_text = format!(
            "urdf = {:?}\ntip = {tip:?}\ngravity = {gravity}\nstandard_bodies = true\n",
            urdf.display().to_string()
        );
        let spec_path = urdf.with_file_name("robot.toml");
        let spec = match Spec::parse(&spec_text, &spec_path, &model) {
            Ok(s) => s,
            Err(e) => {
                failures.push(format!("{}: spec refused: {e}", urdf.display()));
                continue;
            }
        };
        let what = urdf.display().to_string();
        // One file's disagreement is reported with the others, not in place of them.
        let checked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            check(&what, &model, &spec, 211 + i as u64)
        }));
        let bp = match checked {
            Ok(bp) => bp,
            Err(panic) => {
                let message = panic
                    .downcast_ref::<String>()
                    .cloned()
                    .unwrap_or_else(|| "check failed".to_string());
                failures.push(message);
                continue;
            }
        };
        let approximate = bp.report.approximate.len();
        eprintln!(
            "{what}: B = {} of {}, Pinocchio's rank {rank}{}",
            bp.b(),
            bp.p_full(),
            if approximate > 0 {
                format!(", {approximate} approximate regroupings")
            } else {
                String::new()
            }
        );
        if bp.b() != rank {
            failures.push(format!(
                "{what}: B = {} but Pinocchio's rank is {rank}",
                bp.b()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The base parameters of `noisy` (a URDF with rounding residue in its geometry) equal those of
/// `exact`: the same split, the same coefficients.
fn assert_same_base_parameters(what: &str, exact: &str, noisy: &str, tip: &str) {
    assert_ne!(noisy, exact, "{what}: the URDF was rewritten");
    let spec_path = repo().join("robots/ur5/robot.toml");
    let bases: Vec<BaseParameters> = [exact, noisy]
        .iter()
        .map(|urdf| {
            let model = parse_urdf(urdf, "robot.urdf").unwrap_or_else(|e| panic!("{e}"));
            let text = format!("urdf = \"robot.urdf\"\ntip = {tip:?}\nstandard_bodies = true\n");
            let spec = Spec::parse(&text, &spec_path, &model).unwrap_or_else(|e| panic!("{e}"));
            check(what, &model, &spec, 7)
        })
        .collect();
    let (exact, noisy) = (&bases[0], &bases[1]);
    assert_eq!(noisy.base, exact.base, "{what}: base entries");
    assert_eq!(
        noisy.unidentifiable, exact.unidentifiable,
        "{what}: unidentifiable entries"
    );
    for (row_n, row_e) in noisy.beta.iter().zip(&exact.beta) {
        for (n, e) in row_n.iter().zip(row_e) {
            assert!(
                (n - e).abs() <= 1e-12 * e.abs().max(1.0),
                "{what}: β {n} against {e}"
            );
        }
    }
}

/// Axes as URDFs exported from a rotated frame write them (`0 6.12323e-17 1`: the rounding of
/// cos(π/2)). Kept literally, the 6e-17 components made a parameter that never enters look
/// identifiable and regrouped others into it with coefficients of 1e16 (icub's URDFs).
#[test]
fn axes_with_rounding_residue_give_the_exact_base_parameters() {
    let text = std::fs::read_to_string(repo().join("robots/ur5/robot.urdf")).expect("ur5 URDF");
    let noisy = text
        .replace(r#"axis xyz="0 0 1""#, r#"axis xyz="0 6.12323e-17 1""#)
        .replace(
            r#"axis xyz="0 1 0""#,
            r#"axis xyz="-6.12323e-17 1 5.55112e-17""#,
        );
    assert_same_base_parameters("ur5, axes with residue", &text, &noisy, "tool0");
}

/// A joint origin 1.1e-16 off the axis before it (exporters write `-1.11022e-16` for 0): the
/// second body's mass then reaches the first joint through a lever of 1e-16, a column of pure
/// rounding residue that must count as zero, not as a base column.
#[test]
fn origins_with_rounding_residue_give_the_exact_base_parameters() {
    let arm = |x: &str| {
        let link = |name: &str| {
            format!(
                r#"<link name="{name}"><inertial><origin xyz="0.1 0.02 0.3"/><mass value="2"/><inertia ixx="0.2" ixy="0.01" ixz="0.02" iyy="0.25" iyz="0.03" izz="0.3"/></inertial></link>"#
            )
        };
        format!(
            r#"<robot name="arm"><link name="base"/>{}{}{}
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="{x} 0 0.4"/><axis xyz="0 0 1"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>
<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/><limit effort="1" velocity="1" lower="-1" upper="1"/></joint>
</robot>"#,
            link("l1"),
            link("l2"),
            link("l3")
        )
    };
    assert_same_base_parameters("origin with residue", &arm("0"), &arm("-1.11022e-16"), "l3");
}
