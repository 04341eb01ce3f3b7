//! The robot spec (`robot.toml`): which URDF, base and tip, gravity, and the uncertain physical
//! parameters, payloads, joint friction and symbols bound to URDF fields.
//!
//! Symbols are numbered in this order (their declaration order): `[[link]]` entries in file order
//! (each one's `uncertain` fields as listed, or its 10 standard parameters), then the bodies of
//! `standard_bodies = true` in joint order, then `[[payload]]`, then `[[joint]]`, then
//! `[[symbol]]` entries. The format is docs/robot-toml.md.
//!
//! - Friction: joint i adds viscous·q̇ᵢ + coulomb·sign(q̇ᵢ) to `coriolis_and_friction`, with sign(0) = 0 (a
//!   joint at rest feels no Coulomb torque); nominals default to the URDF's
//!   `<dynamics damping friction>`. Armature (rotor inertia) is added to D's diagonal.
//! - An angle (`com.roll`, a payload's `origin.yaw`, …) enters through its sine and cosine, which
//!   are not polynomial in the angle: a `[[bind]]` gives it either a numeric `value`, or `sin`
//!   and `cos` polynomials in declared symbols; the rotation is then folded into the polynomial
//!   COM and inertia (see `rotation`). A moving joint's origin angle bound that way makes its
//!   fixed rotation polynomial (`JointValues::rpy_sin_cos`); a fixed joint's must be numeric.
//! - At the nominal symbol values every value must be physical: finite, masses, friction and
//!   armature not negative, inertias with non-negative principal moments that satisfy the
//!   triangle inequality.

mod apply;
pub mod limits;
mod parse_expr;
mod resolve;
mod rotation;

pub use apply::JointExtras;
pub use parse_expr::parse_polynomial;
pub use rotation::{Angle, rpy_poly};

use crate::expr::NumPoly;
use crate::model::Model;
use dynreg::ParamKind;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Why generation failed: names the file and the thing in it that is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct Error {
    message: String,
}

impl Error {
    /// An error with this message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

/// The names of the 10 standard parameters, in order, as they appear in symbol names.
pub const STANDARD_FIELDS: [&str; 10] = [
    "m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
];
/// URDF inertial fields that may be uncertain or bound (inertia about the COM, as URDF writes it).
const INERTIAL_FIELDS: [&str; 10] = [
    "mass", "com.x", "com.y", "com.z", "ixx", "ixy", "ixz", "iyy", "iyz", "izz",
];
const ANGLE_FIELDS_COM: [&str; 3] = ["com.roll", "com.pitch", "com.yaw"];
const ORIGIN_FIELDS: [&str; 3] = ["origin.x", "origin.y", "origin.z"];
const ANGLE_FIELDS_ORIGIN: [&str; 3] = ["origin.roll", "origin.pitch", "origin.yaw"];
const JOINT_FRICTION_FIELDS: [&str; 3] = ["viscous", "coulomb", "armature"];
/// The value of `base` that floats the root link instead of naming a base frame.
pub const FLOATING_BASE: &str = "floating";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    urdf: String,
    name: Option<String>,
    type_name: Option<String>,
    base: Option<String>,
    tip: String,
    gravity: Option<[f64; 3]>,
    #[serde(default)]
    standard_bodies: bool,
    #[serde(default)]
    base_parameters: bool,
    #[serde(default, rename = "link")]
    links: Vec<LinkEntry>,
    #[serde(default, rename = "payload")]
    payloads: Vec<PayloadEntry>,
    #[serde(default, rename = "joint")]
    joints: Vec<JointEntry>,
    #[serde(default, rename = "symbol")]
    symbols: Vec<SymbolEntry>,
    #[serde(default, rename = "bind")]
    binds: Vec<BindEntry>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LinkEntry {
    name: String,
    #[serde(default)]
    uncertain: Vec<String>,
    #[serde(default)]
    standard: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointEntry {
    name: String,
    viscous: Option<f64>,
    coulomb: Option<f64>,
    armature: Option<f64>,
    #[serde(default)]
    uncertain: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PayloadInertia {
    ixx: f64,
    #[serde(default)]
    ixy: f64,
    #[serde(default)]
    ixz: f64,
    iyy: f64,
    #[serde(default)]
    iyz: f64,
    izz: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PayloadEntry {
    name: String,
    link: String,
    #[serde(default)]
    xyz: [f64; 3],
    #[serde(default)]
    rpy: [f64; 3],
    mass: f64,
    #[serde(default)]
    com: [f64; 3],
    inertia: Option<PayloadInertia>,
    #[serde(default)]
    uncertain: Vec<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SymbolEntry {
    name: String,
    nominal: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BindEntry {
    link: Option<String>,
    joint: Option<String>,
    payload: Option<String>,
    field: String,
    /// A polynomial in the symbols.
    value: Option<String>,
    /// For an angle field: its sine and cosine, polynomials in the symbols (usually one symbol
    /// each), in place of `value`.
    sin: Option<String>,
    cos: Option<String>,
}

/// What a `[[bind]]` gives its field.
enum BoundValue {
    Poly(NumPoly),
    SinCos(NumPoly, NumPoly),
}

/// A physical symbol of the spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    /// Its name (`link2.mass`, or a `[[symbol]]`'s own).
    pub name: String,
    /// Its nominal value.
    pub nominal: f64,
    /// What the symbol is physically (the kind of λ entry it is alone).
    pub kind: ParamKind,
    /// A standard inertial parameter: always kept as an entry of λ, even when it cannot influence
    /// the torques (so a standard body contributes exactly 10 entries).
    pub standard: bool,
}

/// An `<inertial>` whose values are polynomials in the symbols (the rotation stays numeric).
#[derive(Clone, Debug, PartialEq)]
pub struct InertialPoly {
    /// Mass.
    pub mass: NumPoly,
    /// COM in the link frame.
    pub com: [NumPoly; 3],
    /// Rotation of the inertia frame (numeric; symbolic angles are folded into `inertia`).
    pub rpy: [f64; 3],
    /// ixx, ixy, ixz, iyy, iyz, izz about the COM in the inertial frame.
    pub inertia: [NumPoly; 6],
}

// A handful per spec, built once: the size of the variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
/// The inertial description of one link.
pub enum LinkInertia {
    /// No `<inertial>` (or merged into a standard body).
    Massless,
    /// The URDF fields, some of them polynomials in the symbols.
    Urdf(InertialPoly),
    /// The 10 standard parameters about the link frame.
    Standard(Box<[NumPoly; 10]>),
}

#[derive(Clone, Debug, PartialEq)]
/// One joint's origin, friction and armature, as polynomials in the symbols.
pub struct JointValues {
    /// Origin translation.
    pub xyz: [NumPoly; 3],
    /// Roll, pitch, yaw; for an angle bound through its sine and cosine, its nominal value.
    pub rpy: [f64; 3],
    /// (sin, cos) of each origin angle bound to symbols; `None` for a numeric one.
    pub rpy_sin_cos: [Option<(NumPoly, NumPoly)>; 3],
    /// Viscous friction coefficient.
    pub viscous: NumPoly,
    /// Coulomb friction.
    pub coulomb: NumPoly,
    /// Rotor inertia.
    pub armature: NumPoly,
}

#[derive(Clone, Debug, PartialEq)]
/// A `[[payload]]`: a rigid body fixed to a link.
pub struct Payload {
    /// Its name (not a link's).
    pub name: String,
    /// Index into `Model::links`.
    pub link: usize,
    /// Origin translation in the link frame.
    pub xyz: [NumPoly; 3],
    /// Origin rotation in the link frame (numeric; symbolic angles are folded in).
    pub rpy: [f64; 3],
    /// Its inertial values.
    pub inertial: InertialPoly,
}

/// A resolved spec: every value the dynamics need, as a polynomial in the symbols.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// The spec file as given.
    pub spec_path: PathBuf,
    /// The URDF as written in the spec (relative to the spec).
    pub urdf_as_written: String,
    /// The URDF resolved against the spec's folder.
    pub urdf_path: PathBuf,
    /// Module name (a Rust identifier).
    pub name: String,
    /// Type name of the generated unit struct.
    pub type_name: String,
    /// Index into `Model::links` of the base frame (the root when the base floats).
    pub base: usize,
    /// `base = "floating"`: the root link floats on a free-flyer joint (see
    /// `numeric::floating`); the generator emits a `dynreg::FloatingBase` model
    /// (`derive::floating`).
    pub floating_base: bool,
    /// Index into `Model::links` of the tip frame G(q).
    pub tip: usize,
    /// Gravity in the base frame.
    pub gravity: [f64; 3],
    /// The physical symbols, in declaration order (see the module docs).
    pub symbols: Vec<Symbol>,
    /// Per model link.
    pub links: Vec<LinkInertia>,
    /// Per model joint.
    pub joints: Vec<JointValues>,
    /// The payloads, in file order.
    pub payloads: Vec<Payload>,
    /// Generate the base-parameter model: λ = the base parameters (see `derive::base`).
    pub base_parameters: bool,
}

impl Spec {
    /// Reads a spec file and the URDF it names.
    pub fn load(spec_path: &Path) -> Result<(Spec, Model), Error> {
        let shown = spec_path.display().to_string();
        let text =
            crate::read::read_to_string_capped(spec_path, limits::MAX_SPEC_BYTES, "spec file")
                .map_err(|e| Error::new(format!("{shown}: {e}")))?;
        let file: SpecFile = toml::from_str(&text)
            .map_err(|e| Error::new(format!("{shown}: {}", e.to_string().trim_end())))?;
        let dir = spec_path.parent().unwrap_or_else(|| Path::new(""));
        let urdf_path = dir.join(&file.urdf);
        if !urdf_path.is_file() {
            return Err(Error::new(format!(
                "{shown}: field `urdf`: URDF file {} not found",
                urdf_path.display()
            )));
        }
        let model =
            crate::model::load_urdf(&urdf_path).map_err(|e| Error::new(format!("{shown}: {e}")))?;
        let spec = resolve::resolve(file, spec_path, urdf_path, &model)?;
        Ok((spec, model))
    }

    /// Parses spec text against an already loaded model (`spec_path` names it in messages and
    /// gives its folder for the module name).
    pub fn parse(text: &str, spec_path: &Path, model: &Model) -> Result<Spec, Error> {
        let shown = spec_path.display().to_string();
        let file: SpecFile = toml::from_str(text)
            .map_err(|e| Error::new(format!("{shown}: {}", e.to_string().trim_end())))?;
        let dir = spec_path.parent().unwrap_or_else(|| Path::new(""));
        let urdf_path = dir.join(&file.urdf);
        resolve::resolve(file, spec_path, urdf_path, model)
    }

    /// The symbols' names, in order.
    pub fn symbol_names(&self) -> Vec<String> {
        self.symbols.iter().map(|s| s.name.clone()).collect()
    }

    /// The symbols' nominal values, in order.
    pub fn nominal_symbols(&self) -> Vec<f64> {
        self.symbols.iter().map(|s| s.nominal).collect()
    }
}

/// Rust's strict and reserved keywords (edition 2024), which cannot name a module or a type.
const KEYWORDS: [&str; 52] = [
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern",
    "false", "fn", "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub",
    "ref", "return", "self", "Self", "static", "struct", "super", "trait", "true", "type",
    "unsafe", "use", "where", "while", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && name != "_"
        && !KEYWORDS.contains(&name)
}

/// `snake_case` module name from any text.
pub fn module_identifier(raw: &str) -> String {
    let mut out = String::new();
    for c in raw.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let out = out.trim_matches('_').to_string();
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        format!("robot_{out}")
    } else if KEYWORDS.contains(&out.as_str()) {
        format!("{out}_robot")
    } else {
        out
    }
}

/// `CamelCase` type name from a module name.
pub fn type_identifier(module: &str) -> String {
    let mut out = String::new();
    for part in module.split('_').filter(|p| !p.is_empty()) {
        let mut chars = part.chars();
        if let Some(first) = chars.next() {
            out.push(first.to_ascii_uppercase());
            out.extend(chars);
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) || !is_identifier(&out) {
        format!("Robot{out}")
    } else {
        out
    }
}

pub(crate) type Mat3 = [[f64; 3]; 3];

/// Standard parameters [m, m·c, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] (about the link origin) of an
/// inertial; zero for a massless link.
pub fn standard_of_inertial(inertial: Option<&crate::model::Inertial>) -> [f64; 10] {
    inertial.map_or([0.0; 10], |i| {
        crate::model::StandardParams::from_inertial(i).to_array()
    })
}
