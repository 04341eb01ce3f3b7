//! What each fuzz target of `fuzz/` runs, shared with the corpus replay test
//! (`codegen/tests/fuzz_corpus.rs`), so `cargo test` on stable replays the committed corpus
//! through exactly the code the fuzzer exercised. Each function must return normally for every
//! input: an error is a result, a panic is a bug.

use crate::derive::derive;
use crate::emit::{Provenance, emit};
use crate::model::{Model, parse_urdf};
use crate::numeric::{JointExtras, Robot};
use crate::spec::{STANDARD_FIELDS, Spec, limits, parse_polynomial};
use std::path::Path;

/// The robot every spec-side target resolves against: a revolute joint, a prismatic one, a
/// continuous one, a fixed tip and a massless link, so every kind of field exists.
pub const FUZZ_URDF: &str = r#"<robot name="fuzz">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/><dynamics damping="0.1" friction="0.2"/>
  </joint>
  <link name="l1"><inertial><origin xyz="0.2 0 0" rpy="0 0.1 0"/><mass value="2"/>
    <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.25"/></inertial></link>
  <joint name="j2" type="prismatic">
    <origin xyz="0.4 0 0" rpy="0 0 0.3"/><parent link="l1"/><child link="l2"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="10" velocity="5"/>
  </joint>
  <link name="l2"><inertial><origin xyz="0.1 0.05 0"/><mass value="1"/>
    <inertia ixx="0.05" ixy="0.001" ixz="0" iyy="0.05" iyz="0" izz="0.08"/></inertial></link>
  <joint name="j3" type="continuous">
    <origin xyz="0 0 0.3"/><parent link="l2"/><child link="l3"/><axis xyz="0 1 0"/>
  </joint>
  <link name="l3"><inertial><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="tip_joint" type="fixed">
    <origin xyz="0.1 0 0"/><parent link="l3"/><child link="tip"/>
  </joint>
  <link name="tip"/>
</robot>
"#;

fn fuzz_model() -> &'static Model {
    static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    MODEL.get_or_init(|| match parse_urdf(FUZZ_URDF, "fuzz.urdf") {
        Ok(model) => model,
        Err(e) => unreachable!("the fuzz robot is valid: {e}"),
    })
}

/// Joint values from the input's bytes (the same input gives the same state).
fn state(data: &[u8], n: usize, salt: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let b = data.get((i * 3 + salt) % data.len().max(1)).copied();
            f64::from(b.unwrap_or(0)) / 40.0 - 3.0
        })
        .collect()
}

/// Every numeric function of the oracle at one state derived from `data`.
fn exercise_robot(robot: &Robot, data: &[u8]) {
    let n = robot.dof();
    let (q, v, a) = (state(data, n, 0), state(data, n, 1), state(data, n, 2));
    let _ = robot.mass_matrix(&q);
    let _ = robot.coriolis_and_friction(&q, &v);
    let _ = robot.gravity_torque(&q);
    let _ = robot.inverse_dynamics(&q, &v, &a);
    let _ = robot.regressor(&q, &v, &a);
    let _ = robot.link_poses(&q);
    if let Some(last) = robot.link_names().last() {
        let _ = robot.frame_jacobian(&q, last);
    }
}

/// URDF reader, model validation, the inspect report and the numeric dynamics.
pub fn urdf(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(model) = parse_urdf(text, "fuzz.urdf") else {
        return;
    };
    // The inspect report exists with the command line (feature `cli`, on for the fuzz crate).
    #[cfg(feature = "cli")]
    let _ = crate::cli::inspect::report(&model);
    let _ = model.body_params();
    // The regressor is n × 10n: keep one run fast.
    if model.dofs.len() <= 32
        && let Ok(robot) = Robot::new(&model, [0.0, 0.0, -9.81])
    {
        exercise_robot(&robot, data);
    }
}

/// Spec parser and resolution against [`FUZZ_URDF`], then the numeric model at the nominal
/// symbols (`Spec::apply`).
pub fn spec(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let model = fuzz_model();
    let Ok(spec) = Spec::parse(text, Path::new("fuzz/robot.toml"), model) else {
        return;
    };
    let Ok((applied, extras)) = spec.apply(model, &spec.nominal_symbols()) else {
        return;
    };
    let extras: Vec<JointExtras> = (0..extras.armature.len())
        .map(|i| JointExtras {
            armature: extras.armature[i],
            viscous: extras.viscous[i],
            coulomb: extras.coulomb[i],
        })
        .collect();
    if let Ok(robot) = Robot::new(&applied, spec.gravity).and_then(|r| r.with_extras(&extras)) {
        exercise_robot(&robot, data);
    }
}

/// The expression parser alone, over five symbols.
pub fn expr(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    const NAMES: [&str; 5] = ["a", "b", "c", "l2", "link1.mass"];
    let lookup = |name: &str| NAMES.iter().position(|n| *n == name).map(|i| i as u16);
    if let Ok(p) = parse_polynomial(text, &lookup) {
        let _ = p.eval(&[0.5, -1.5, 2.0, 0.25, 3.0]);
    }
}

/// Reads the input as a sequence of choices among the spec vocabulary, so every generated
/// spec is valid TOML and names real links, joints and fields: the fuzzer spends its time in
/// resolution, derivation and emission instead of in the TOML syntax.
struct Choices<'a> {
    data: &'a [u8],
    pos: usize,
}

impl Choices<'_> {
    fn byte(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    fn done(&self) -> bool {
        self.pos >= self.data.len()
    }

    fn pick<'v>(&mut self, options: &[&'v str]) -> &'v str {
        options[usize::from(self.byte()) % options.len()]
    }

    fn number(&mut self) -> String {
        const NUMBERS: [&str; 12] = [
            "0", "1", "2", "0.5", "-1", "1e-3", "3.25", "1e12", "-0.0", "1e13", "7", "0.1",
        ];
        self.pick(&NUMBERS).to_string()
    }

    /// A short expression over the declared symbols and numbers.
    fn expression(&mut self, symbols: &[String]) -> String {
        let mut out = String::new();
        let parts = 1 + usize::from(self.byte() % 4);
        for k in 0..parts {
            if k > 0 {
                out.push_str(self.pick(&[" + ", " - ", " * ", "*", " / 2 + "]));
            }
            let atom = match (self.byte() % 4, symbols.is_empty()) {
                (0, _) | (_, true) => self.number(),
                (1, false) => format!("({} + 1)", self.pick_owned(symbols)),
                _ => self.pick_owned(symbols),
            };
            out.push_str(&atom);
            if self.byte().is_multiple_of(3) {
                out.push_str(self.pick(&["^2", "^3", "^0", "^64", "^1"]));
            }
        }
        out
    }

    fn pick_owned(&mut self, options: &[String]) -> String {
        options[usize::from(self.byte()) % options.len()].clone()
    }
}

/// The spec text a structured input describes.
pub fn structured_spec(data: &[u8]) -> String {
    const LINKS: [&str; 5] = ["l1", "l2", "l3", "tip", "base"];
    const MOVING_JOINTS: [&str; 3] = ["j1", "j2", "j3"];
    const JOINTS: [&str; 4] = ["j1", "j2", "j3", "tip_joint"];
    const INERTIAL: [&str; 13] = [
        "mass",
        "com.x",
        "com.y",
        "com.z",
        "ixx",
        "ixy",
        "ixz",
        "iyy",
        "iyz",
        "izz",
        "com.roll",
        "com.pitch",
        "com.yaw",
    ];
    const JOINT_FIELDS: [&str; 9] = [
        "viscous",
        "coulomb",
        "armature",
        "origin.x",
        "origin.y",
        "origin.z",
        "origin.roll",
        "origin.pitch",
        "origin.yaw",
    ];
    let mut c = Choices { data, pos: 0 };
    let mut text = String::from("urdf = \"robot.urdf\"\n");
    text.push_str(&format!("tip = \"{}\"\n", c.pick(&LINKS)));
    if c.byte().is_multiple_of(2) {
        text.push_str(&format!(
            "gravity = [{}, {}, {}]\n",
            c.number(),
            c.number(),
            c.number()
        ));
    }
    if c.byte().is_multiple_of(8) {
        text.push_str("standard_bodies = true\n");
    }
    let mut symbols: Vec<String> = Vec::new();
    let mut sections = String::new();
    while !c.done() && sections.len() < 4096 {
        match c.byte() % 6 {
            0 => {
                let link = c.pick(&LINKS);
                if c.byte().is_multiple_of(4) {
                    sections.push_str(&format!("[[link]]\nname = \"{link}\"\nstandard = true\n"));
                    symbols.extend(STANDARD_FIELDS.iter().map(|f| format!("{link}.{f}")));
                } else {
                    let field = c.pick(&INERTIAL);
                    sections.push_str(&format!(
                        "[[link]]\nname = \"{link}\"\nuncertain = [\"{field}\"]\n"
                    ));
                    symbols.push(format!("{link}.{field}"));
                }
            }
            1 => {
                let joint = c.pick(&JOINTS);
                let field = c.pick(&JOINT_FIELDS);
                sections.push_str(&format!(
                    "[[joint]]\nname = \"{joint}\"\nviscous = {}\nuncertain = [\"{field}\"]\n",
                    c.number()
                ));
                symbols.push(format!("{joint}.{field}"));
            }
            2 => {
                let name = format!("s{}", symbols.len());
                sections.push_str(&format!(
                    "[[symbol]]\nname = \"{name}\"\nnominal = {}\n",
                    c.number()
                ));
                symbols.push(name);
            }
            3 => {
                let (kind, target, field) = if c.byte().is_multiple_of(2) {
                    ("link", c.pick(&LINKS), c.pick(&INERTIAL))
                } else {
                    ("joint", c.pick(&MOVING_JOINTS), c.pick(&JOINT_FIELDS))
                };
                let value = if field.ends_with("roll")
                    || field.ends_with("pitch")
                    || field.ends_with("yaw")
                {
                    let (s, k) = (c.expression(&symbols), c.expression(&symbols));
                    format!("sin = \"{s}\"\ncos = \"{k}\"")
                } else {
                    format!("value = \"{}\"", c.expression(&symbols))
                };
                sections.push_str(&format!(
                    "[[bind]]\n{kind} = \"{target}\"\nfield = \"{field}\"\n{value}\n"
                ));
            }
            4 => {
                let name = format!("p{}", c.byte() % 3);
                sections.push_str(&format!(
                    "[[payload]]\nname = \"{name}\"\nlink = \"{}\"\nmass = {}\nxyz = [{}, 0, {}]\n",
                    c.pick(&LINKS),
                    c.number(),
                    c.number(),
                    c.number()
                ));
                if c.byte().is_multiple_of(2) {
                    let field = c.pick(&["mass", "origin.x", "com.y"]);
                    sections.push_str(&format!("uncertain = [\"{field}\"]\n"));
                    symbols.push(format!("{name}.{field}"));
                }
            }
            _ => {
                let base = c.pick(&LINKS);
                if !text.contains("base =") {
                    text.push_str(&format!("base = \"{base}\"\n"));
                }
            }
        }
    }
    text + &sections
}

/// A structured spec (see [`structured_spec`]) through resolution, derivation, the output
/// limits and emission; generated code never holds a non-finite constant.
pub fn generate(data: &[u8]) {
    let text = structured_spec(data);
    let model = fuzz_model();
    let Ok(spec) = Spec::parse(&text, Path::new("fuzz/robot.toml"), model) else {
        return;
    };
    let Ok(derived) = derive(model, &spec) else {
        return;
    };
    let options = crate::emit::EmitOptions::default();
    if limits::check_derived(&derived, "fuzz/robot.toml", options.f32).is_err() {
        return;
    }
    let provenance = Provenance {
        spec: "fuzz/robot.toml".to_string(),
        urdf: "robot.urdf".to_string(),
        content_hash: 0,
    };
    if let Ok(source) = emit(&derived, &spec.name, &spec.type_name, &provenance, options) {
        // `check_derived` passed, so emission must not have produced a non-finite constant.
        assert!(
            limits::check_source(&source, "fuzz").is_ok(),
            "non-finite constant emitted for\n{text}"
        );
    }
}
