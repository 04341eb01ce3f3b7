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
mod rotation;

pub use apply::JointExtras;
pub use parse_expr::parse_polynomial;
pub use rotation::{Angle, rpy_poly};

use crate::expr::NumPoly;
use crate::model::{JointKind, Model};
use dynreg::{Axis, InertiaEntry, ParamKind};
use serde::Deserialize;
use std::collections::BTreeMap;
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
    /// Index into `Model::links` of the base frame.
    pub base: usize,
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
        let spec = resolve(file, spec_path, urdf_path, &model)?;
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
        resolve(file, spec_path, urdf_path, model)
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

struct Resolver<'a> {
    shown: String,
    model: &'a Model,
    symbols: Vec<Symbol>,
}

impl Resolver<'_> {
    fn err(&self, what: impl std::fmt::Display) -> Error {
        Error::new(format!("{}: {what}", self.shown))
    }

    fn declare(
        &mut self,
        name: String,
        nominal: f64,
        kind: ParamKind,
        standard: bool,
    ) -> Result<NumPoly, Error> {
        if self.symbols.iter().any(|s| s.name == name) {
            return Err(self.err(format!("symbol {name:?} is declared twice")));
        }
        limits::check_symbol_count(self)?;
        let index = u16::try_from(self.symbols.len()).map_err(|_| self.err("too many symbols"))?;
        self.symbols.push(Symbol {
            name,
            nominal,
            kind,
            standard,
        });
        Ok(NumPoly::symbol(index))
    }

    /// A body or joint index as the generated `PARAM_KINDS` hold it.
    fn index16(&self, index: usize, what: &str) -> Result<u16, Error> {
        u16::try_from(index).map_err(|_| {
            self.err(format!(
                "{what} number {index} is beyond the 65536 a parameter kind can name"
            ))
        })
    }

    fn link_index(&self, name: &str, context: &str) -> Result<usize, Error> {
        self.model
            .links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| {
                self.err(format!(
                    "{context}: unknown link {name:?} (not in {})",
                    self.model.source
                ))
            })
    }

    fn joint_index(&self, name: &str, context: &str) -> Result<usize, Error> {
        self.model
            .joints
            .iter()
            .position(|j| j.name == name)
            .ok_or_else(|| {
                self.err(format!(
                    "{context}: unknown joint {name:?} (not in {})",
                    self.model.source
                ))
            })
    }
}

fn constant3(v: [f64; 3]) -> [NumPoly; 3] {
    v.map(NumPoly::constant)
}

fn inertial_poly(inertial: Option<&crate::model::Inertial>) -> InertialPoly {
    match inertial {
        Some(i) => InertialPoly {
            mass: NumPoly::constant(i.mass),
            com: constant3(i.origin.xyz),
            rpy: i.origin.rpy,
            inertia: [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz].map(NumPoly::constant),
        },
        None => InertialPoly {
            mass: NumPoly::constant(0.0),
            com: constant3([0.0; 3]),
            rpy: [0.0; 3],
            inertia: [0.0; 6].map(NumPoly::constant),
        },
    }
}

/// The slot of an inertial field, or `None` if `field` is not one.
fn inertial_slot<'a>(inertial: &'a mut InertialPoly, field: &str) -> Option<&'a mut NumPoly> {
    match field {
        "mass" => Some(&mut inertial.mass),
        "com.x" => Some(&mut inertial.com[0]),
        "com.y" => Some(&mut inertial.com[1]),
        "com.z" => Some(&mut inertial.com[2]),
        "ixx" => Some(&mut inertial.inertia[0]),
        "ixy" => Some(&mut inertial.inertia[1]),
        "ixz" => Some(&mut inertial.inertia[2]),
        "iyy" => Some(&mut inertial.inertia[3]),
        "iyz" => Some(&mut inertial.inertia[4]),
        "izz" => Some(&mut inertial.inertia[5]),
        _ => None,
    }
}

const AXES: [Axis; 3] = [Axis::X, Axis::Y, Axis::Z];

/// The kind of standard parameter `k` (in [`STANDARD_FIELDS`] order) of a body.
fn standard_kind(body: u16, k: usize) -> ParamKind {
    match k {
        0 => ParamKind::Mass { body },
        1..=3 => ParamKind::FirstMoment {
            body,
            axis: AXES[k - 1],
        },
        _ => ParamKind::Inertia {
            body,
            entry: InertiaEntry::ALL[(k - 4).min(5)],
        },
    }
}

/// The kind of a URDF inertial field (one of [`INERTIAL_FIELDS`]) of a body.
fn inertial_kind(body: u16, field: &str) -> ParamKind {
    let com = |axis| ParamKind::ComPosition { body, axis };
    let inertia = |entry| ParamKind::ComInertia { body, entry };
    match field {
        "mass" => ParamKind::Mass { body },
        "com.x" => com(Axis::X),
        "com.y" => com(Axis::Y),
        "com.z" => com(Axis::Z),
        "ixx" => inertia(InertiaEntry::Xx),
        "ixy" => inertia(InertiaEntry::Xy),
        "ixz" => inertia(InertiaEntry::Xz),
        "iyy" => inertia(InertiaEntry::Yy),
        "iyz" => inertia(InertiaEntry::Yz),
        _ => inertia(InertiaEntry::Zz),
    }
}

fn angle_index(field: &str, prefix: &str) -> Option<usize> {
    ["roll", "pitch", "yaw"]
        .iter()
        .position(|a| field.strip_prefix(prefix) == Some(a))
}

fn non_polynomial(what: &str, field: &str) -> String {
    format!(
        "{what} field {field:?}: an uncertain angle enters the dynamics through its sine and cosine, which are not \
         polynomial in the symbols; give it a numeric value, or declare its sine and cosine as two [[symbol]]s and \
         bind them with `sin = ...` and `cos = ...` in place of `value`"
    )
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

fn resolve(
    file: SpecFile,
    spec_path: &Path,
    urdf_path: PathBuf,
    model: &Model,
) -> Result<Spec, Error> {
    let shown = spec_path.display().to_string();
    let mut r = Resolver {
        shown: shown.clone(),
        model,
        symbols: Vec::new(),
    };
    limits::check_file(&file, &r)?;

    let default_name = match spec_path.file_stem().and_then(|s| s.to_str()) {
        Some("robot") | None => spec_path
            .canonicalize()
            .ok()
            .and_then(|p| {
                p.parent()
                    .and_then(|d| d.file_name())
                    .map(|n| n.to_string_lossy().into_owned())
            })
            .unwrap_or_else(|| model.name.clone()),
        Some(stem) => stem.to_string(),
    };
    let name = module_identifier(file.name.as_deref().unwrap_or(&default_name));
    let type_name = match &file.type_name {
        Some(t) if is_identifier(t) => t.clone(),
        Some(t) => {
            return Err(r.err(format!(
                "field `type_name`: {t:?} is not a Rust identifier (or is a keyword)"
            )));
        }
        None => type_identifier(&name),
    };

    let base = match &file.base {
        Some(b) => r.link_index(b, "field `base`")?,
        None => 0,
    };
    if model.links[base].body.is_some() {
        return Err(r.err(format!(
            "field `base`: link {:?} moves with a joint; the base must be fixed to the root",
            model.links[base].name
        )));
    }
    let tip = r.link_index(&file.tip, "field `tip`")?;

    let mut links: Vec<LinkInertia> = model
        .links
        .iter()
        .map(|l| match &l.inertial {
            Some(i) => LinkInertia::Urdf(inertial_poly(Some(i))),
            None => LinkInertia::Massless,
        })
        .collect();
    let mut joints: Vec<JointValues> = model
        .joints
        .iter()
        .map(|j| JointValues {
            xyz: constant3(j.origin.xyz),
            rpy: j.origin.rpy,
            rpy_sin_cos: [None, None, None],
            viscous: NumPoly::constant(if j.kind.is_moving() { j.damping } else { 0.0 }),
            coulomb: NumPoly::constant(if j.kind.is_moving() { j.friction } else { 0.0 }),
            armature: NumPoly::constant(0.0),
        })
        .collect();
    // Which (target, field) pairs already have a value from the spec, to reject a second one.
    let mut claimed: Vec<(String, String)> = Vec::new();

    let mut seen_links = Vec::new();
    for entry in &file.links {
        let context = format!("[[link]] {:?}", entry.name);
        let li = r.link_index(&entry.name, &context)?;
        if seen_links.contains(&li) {
            return Err(r.err(format!("{context}: link listed twice")));
        }
        seen_links.push(li);
        if model.links[li].body.is_none() {
            return Err(r.err(format!(
                "{context}: link is fixed to the base, so its parameters do not enter the dynamics"
            )));
        }
        if file.standard_bodies {
            return Err(r.err(format!(
                "{context}: `standard_bodies = true` already makes every link's inertia uncertain"
            )));
        }
        if entry.standard {
            if !entry.uncertain.is_empty() {
                return Err(r.err(format!("{context}: `standard = true` already makes every inertial value uncertain; remove `uncertain`")));
            }
            let nominal = standard_of_inertial(model.links[li].inertial.as_ref());
            let body = r.index16(li, "link")?;
            let mut params = Vec::new();
            for (k, field) in STANDARD_FIELDS.iter().enumerate() {
                params.push(r.declare(
                    format!("{}.{field}", entry.name),
                    nominal[k],
                    standard_kind(body, k),
                    true,
                )?);
            }
            links[li] = LinkInertia::Standard(Box::new(
                params.try_into().unwrap_or_else(|_| unreachable!()),
            ));
            claimed.push((format!("link {}", entry.name), "*".to_string()));
            continue;
        }
        let mut inertial = match &links[li] {
            LinkInertia::Urdf(i) => i.clone(),
            _ => inertial_poly(None),
        };
        for field in &entry.uncertain {
            if ANGLE_FIELDS_COM.contains(&field.as_str()) {
                return Err(r.err(format!("{context}: {}", non_polynomial("link", field))));
            }
            let nominal = match inertial_slot(&mut inertial, field) {
                Some(slot) => slot.as_constant().unwrap_or(0.0),
                None => {
                    return Err(r.err(format!("{context}: unknown field {field:?} in `uncertain` (expected one of {INERTIAL_FIELDS:?})")));
                }
            };
            if claimed.contains(&(format!("link {}", entry.name), field.clone())) {
                return Err(r.err(format!("{context}: field {field:?} listed twice")));
            }
            claimed.push((format!("link {}", entry.name), field.clone()));
            let kind = inertial_kind(r.index16(li, "link")?, field);
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, kind, false)?;
            if let Some(slot) = inertial_slot(&mut inertial, field) {
                *slot = symbol;
            }
        }
        links[li] = LinkInertia::Urdf(inertial);
    }

    if file.standard_bodies {
        let nominal_bodies = crate::spec::apply::nominal_body_standard(model);
        for (body_index, &ji) in model.bodies.iter().enumerate() {
            let head = model.joints[ji].child;
            let head_name = model.links[head].name.clone();
            let body = r.index16(head, "link")?;
            let mut params = Vec::new();
            for (k, field) in STANDARD_FIELDS.iter().enumerate() {
                params.push(r.declare(
                    format!("{head_name}.{field}"),
                    nominal_bodies[body_index][k],
                    standard_kind(body, k),
                    true,
                )?);
            }
            for (li, link) in model.links.iter().enumerate() {
                if link.body == Some(body_index) {
                    links[li] = LinkInertia::Massless;
                    claimed.push((format!("link {}", link.name), "*".to_string()));
                }
            }
            links[head] = LinkInertia::Standard(Box::new(
                params.try_into().unwrap_or_else(|_| unreachable!()),
            ));
        }
    }

    let mut payloads = Vec::new();
    for entry in &file.payloads {
        let context = format!("[[payload]] {:?}", entry.name);
        if model.links.iter().any(|l| l.name == entry.name)
            || payloads.iter().any(|p: &Payload| p.name == entry.name)
        {
            return Err(r.err(format!(
                "{context}: the name is already used by a link or payload"
            )));
        }
        let li = r.link_index(&entry.link, &context)?;
        if model.links[li].body.is_none() {
            return Err(r.err(format!("{context}: link {:?} is fixed to the base, so a payload on it does not enter the dynamics", entry.link)));
        }
        let inertia = entry
            .inertia
            .as_ref()
            .map_or([0.0; 6], |i| [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz]);
        let mut inertial = InertialPoly {
            mass: NumPoly::constant(entry.mass),
            com: constant3(entry.com),
            rpy: [0.0; 3],
            inertia: inertia.map(NumPoly::constant),
        };
        let mut xyz = constant3(entry.xyz);
        for field in &entry.uncertain {
            if ANGLE_FIELDS_ORIGIN.contains(&field.as_str()) {
                return Err(r.err(format!("{context}: {}", non_polynomial("payload", field))));
            }
            let origin = ORIGIN_FIELDS.iter().position(|f| f == field);
            let nominal = match (origin, inertial_slot(&mut inertial, field)) {
                (Some(k), _) => entry.xyz[k],
                (None, Some(slot)) => slot.as_constant().unwrap_or(0.0),
                (None, None) => return Err(r.err(format!("{context}: unknown field {field:?} in `uncertain` (expected one of {INERTIAL_FIELDS:?} or origin.x/y/z)"))),
            };
            if claimed.contains(&(format!("payload {}", entry.name), field.clone())) {
                return Err(r.err(format!("{context}: field {field:?} listed twice")));
            }
            claimed.push((format!("payload {}", entry.name), field.clone()));
            let kind = match origin {
                Some(k) => ParamKind::Origin { axis: AXES[k] },
                None => inertial_kind(
                    r.index16(model.links.len() + payloads.len(), "body")?,
                    field,
                ),
            };
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, kind, false)?;
            if let Some(k) = origin {
                xyz[k] = symbol;
            } else if let Some(slot) = inertial_slot(&mut inertial, field) {
                *slot = symbol;
            }
        }
        payloads.push(Payload {
            name: entry.name.clone(),
            link: li,
            xyz,
            rpy: entry.rpy,
            inertial,
        });
    }

    let mut seen_joints = Vec::new();
    for entry in &file.joints {
        let context = format!("[[joint]] {:?}", entry.name);
        let ji = r.joint_index(&entry.name, &context)?;
        if seen_joints.contains(&ji) {
            return Err(r.err(format!("{context}: joint listed twice")));
        }
        seen_joints.push(ji);
        let moving = model.joints[ji].kind != JointKind::Fixed;
        let has_friction =
            entry.viscous.is_some() || entry.coulomb.is_some() || entry.armature.is_some();
        if !moving
            && (has_friction
                || entry
                    .uncertain
                    .iter()
                    .any(|f| JOINT_FRICTION_FIELDS.contains(&f.as_str())))
        {
            return Err(r.err(format!(
                "{context}: a fixed joint has no friction or armature"
            )));
        }
        if let Some(m) = model.joints[ji].mimic
            && (has_friction
                || entry
                    .uncertain
                    .iter()
                    .any(|f| JOINT_FRICTION_FIELDS.contains(&f.as_str())))
        {
            return Err(r.err(format!(
                "{context}: a mimic joint is no degree of freedom and has no friction or \
                 armature of its own; declare them on {:?}, the joint it follows",
                model.joints[m.joint].name
            )));
        }
        if let Some(v) = entry.viscous {
            joints[ji].viscous = NumPoly::constant(v);
        }
        if let Some(v) = entry.coulomb {
            joints[ji].coulomb = NumPoly::constant(v);
        }
        if let Some(v) = entry.armature {
            joints[ji].armature = NumPoly::constant(v);
        }
        for field in &entry.uncertain {
            if ANGLE_FIELDS_ORIGIN.contains(&field.as_str()) {
                return Err(r.err(format!("{context}: {}", non_polynomial("joint", field))));
            }
            let jv = &joints[ji];
            let nominal = match field.as_str() {
                "viscous" => jv.viscous.as_constant(),
                "coulomb" => jv.coulomb.as_constant(),
                "armature" => jv.armature.as_constant(),
                "origin.x" => jv.xyz[0].as_constant(),
                "origin.y" => jv.xyz[1].as_constant(),
                "origin.z" => jv.xyz[2].as_constant(),
                _ => {
                    return Err(r.err(format!(
                        "{context}: unknown field {field:?} in `uncertain` (expected viscous, coulomb, armature, origin.x, origin.y or origin.z)"
                    )));
                }
            }
            .unwrap_or(0.0);
            if claimed.contains(&(format!("joint {}", entry.name), field.clone())) {
                return Err(r.err(format!("{context}: field {field:?} listed twice")));
            }
            claimed.push((format!("joint {}", entry.name), field.clone()));
            let joint = model.joints[ji]
                .dof
                .map_or(Ok(0), |d| r.index16(d, "joint"));
            let kind = match field.as_str() {
                "viscous" => ParamKind::Viscous { joint: joint? },
                "coulomb" => ParamKind::Coulomb { joint: joint? },
                "armature" => ParamKind::Armature { joint: joint? },
                "origin.x" => ParamKind::Origin { axis: Axis::X },
                "origin.y" => ParamKind::Origin { axis: Axis::Y },
                _ => ParamKind::Origin { axis: Axis::Z },
            };
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, kind, false)?;
            let jv = &mut joints[ji];
            match field.as_str() {
                "viscous" => jv.viscous = symbol,
                "coulomb" => jv.coulomb = symbol,
                "armature" => jv.armature = symbol,
                "origin.x" => jv.xyz[0] = symbol,
                "origin.y" => jv.xyz[1] = symbol,
                _ => jv.xyz[2] = symbol,
            }
        }
    }

    let first_free_symbol = r.symbols.len();
    for entry in &file.symbols {
        if !is_identifier(&entry.name) {
            return Err(r.err(format!(
                "[[symbol]] {:?}: a symbol name must be an identifier (letters, digits, _)",
                entry.name
            )));
        }
        r.declare(entry.name.clone(), entry.nominal, ParamKind::Symbol, false)?;
    }

    let mut used = vec![false; r.symbols.len()];
    let mut budget = parse_expr::ExpansionBudget::default();
    // Every symbol is declared before the binds: one index for all their expressions.
    let symbol_index: std::collections::HashMap<String, u16> = (r.symbols.iter().enumerate())
        .filter_map(|(i, s)| Some((s.name.clone(), u16::try_from(i).ok()?)))
        .collect();
    // Angles bound through their sine and cosine, folded into the inertials after every bind.
    let mut link_angles: BTreeMap<(usize, usize), (NumPoly, NumPoly)> = BTreeMap::new();
    let mut payload_angles: BTreeMap<(usize, usize), (NumPoly, NumPoly)> = BTreeMap::new();
    for bind in &file.binds {
        let (kind, target) = match (&bind.link, &bind.joint, &bind.payload) {
            (Some(l), None, None) => ("link", l.clone()),
            (None, Some(j), None) => ("joint", j.clone()),
            (None, None, Some(p)) => ("payload", p.clone()),
            _ => {
                return Err(r.err(format!(
                    "[[bind]] field {:?}: give exactly one of `link`, `joint`, `payload`",
                    bind.field
                )));
            }
        };
        let context = format!("[[bind]] {kind} {target:?} field {:?}", bind.field);
        let lookup = |name: &str| symbol_index.get(name).copied();
        let mut parse = |text: &str, what: &str| {
            parse_expr::parse_polynomial_within(text, &lookup, &mut budget)
                .map_err(|e| r.err(format!("{context}: {what}: {e}")))
        };
        let value = match (&bind.value, &bind.sin, &bind.cos) {
            (Some(v), None, None) => BoundValue::Poly(parse(v, "`value`")?),
            (None, Some(s), Some(c)) => BoundValue::SinCos(parse(s, "`sin`")?, parse(c, "`cos`")?),
            _ => {
                return Err(r.err(format!(
                    "{context}: give either `value`, or both `sin` and `cos` (for an angle field)"
                )));
            }
        };
        let polys: Vec<&NumPoly> = match &value {
            BoundValue::Poly(p) => vec![p],
            BoundValue::SinCos(s, c) => vec![s, c],
        };
        for poly in polys {
            for m in poly.terms.keys() {
                for &(s, _) in m {
                    used[usize::from(s)] = true;
                }
            }
        }
        let key = (format!("{kind} {target}"), bind.field.clone());
        if claimed.contains(&key) || claimed.contains(&(key.0.clone(), "*".to_string())) {
            return Err(r.err(format!("{context}: the field already has a value from the spec (uncertain, standard or bound)")));
        }
        claimed.push(key);
        let field = bind.field.as_str();
        let angle = |prefix: &str| angle_index(field, prefix);
        let nominal: Vec<f64> = r.symbols.iter().map(|s| s.nominal).collect();
        // A numeric angle, or the checked (sin, cos) pair of an uncertain one.
        let angle_value = |value: &BoundValue| -> Result<Angle, Error> {
            match value {
                BoundValue::Poly(p) => p
                    .as_constant()
                    .map(Angle::Numeric)
                    .ok_or_else(|| r.err(format!("{context}: {}", non_polynomial(kind, field)))),
                BoundValue::SinCos(s, c) => {
                    let (sn, cn) = (s.eval(&nominal), c.eval(&nominal));
                    if (sn * sn + cn * cn - 1.0).abs() > 1e-9 {
                        return Err(r.err(format!(
                            "{context}: at the nominal values sin = {sn} and cos = {cn}, so \
                             sin² + cos² = {} is not 1",
                            sn * sn + cn * cn
                        )));
                    }
                    Ok(Angle::SinCos(s.clone(), c.clone()))
                }
            }
        };
        let poly_value = |value: BoundValue| -> Result<NumPoly, Error> {
            match value {
                BoundValue::Poly(p) => Ok(p),
                BoundValue::SinCos(..) => Err(r.err(format!(
                    "{context}: `sin` and `cos` bind only an angle field (roll, pitch or yaw); use `value`"
                ))),
            }
        };
        match kind {
            "link" => {
                let li = r.link_index(&target, &context)?;
                let mut inertial = match &links[li] {
                    LinkInertia::Urdf(i) => i.clone(),
                    LinkInertia::Massless => inertial_poly(None),
                    LinkInertia::Standard(_) => unreachable!("standard links are claimed"),
                };
                if let Some(a) = angle("com.") {
                    match angle_value(&value)? {
                        Angle::Numeric(x) => inertial.rpy[a] = x,
                        Angle::SinCos(s, c) => {
                            link_angles.insert((li, a), (s, c));
                        }
                    }
                } else if inertial_slot(&mut inertial, field).is_some() {
                    let value = poly_value(value)?;
                    if let Some(slot) = inertial_slot(&mut inertial, field) {
                        *slot = value;
                    }
                } else {
                    return Err(r.err(format!("{context}: unknown field (expected one of {INERTIAL_FIELDS:?} or com.roll/pitch/yaw)")));
                }
                links[li] = LinkInertia::Urdf(inertial);
            }
            "joint" => {
                let ji = r.joint_index(&target, &context)?;
                if let Some(a) = angle("origin.") {
                    match angle_value(&value)? {
                        Angle::Numeric(x) => joints[ji].rpy[a] = x,
                        Angle::SinCos(..) if model.joints[ji].kind == JointKind::Fixed => {
                            return Err(r.err(format!(
                                "{context}: the origin angles of a fixed joint must be numeric \
                                 (links joined by it are merged into one body with a numeric \
                                 rotation); uncertain angles are supported on a moving joint's \
                                 origin, inertial (com.roll/pitch/yaw) and payload frames"
                            )));
                        }
                        Angle::SinCos(s, c) => {
                            let jv = &mut joints[ji];
                            jv.rpy[a] = s.eval(&nominal).atan2(c.eval(&nominal));
                            jv.rpy_sin_cos[a] = Some((s, c));
                        }
                    }
                } else if let Some(k) = ORIGIN_FIELDS.iter().position(|f| *f == field) {
                    joints[ji].xyz[k] = poly_value(value)?;
                } else if model.joints[ji].kind == JointKind::Fixed
                    && JOINT_FRICTION_FIELDS.contains(&field)
                {
                    return Err(r.err(format!(
                        "{context}: a fixed joint has no friction or armature"
                    )));
                } else if JOINT_FRICTION_FIELDS.contains(&field) {
                    let value = poly_value(value)?;
                    let jv = &mut joints[ji];
                    match field {
                        "viscous" => jv.viscous = value,
                        "coulomb" => jv.coulomb = value,
                        _ => jv.armature = value,
                    }
                } else {
                    return Err(r.err(format!(
                        "{context}: unknown field (expected origin.x/y/z, origin.roll/pitch/yaw, viscous, coulomb or armature)"
                    )));
                }
            }
            _ => {
                let Some(pi) = payloads.iter().position(|p| p.name == target) else {
                    return Err(r.err(format!("{context}: unknown payload {target:?}")));
                };
                if let Some(a) = angle("origin.") {
                    match angle_value(&value)? {
                        Angle::Numeric(x) => payloads[pi].rpy[a] = x,
                        Angle::SinCos(s, c) => {
                            payload_angles.insert((pi, a), (s, c));
                        }
                    }
                } else if let Some(k) = ORIGIN_FIELDS.iter().position(|f| *f == field) {
                    payloads[pi].xyz[k] = poly_value(value)?;
                } else if inertial_slot(&mut payloads[pi].inertial, field).is_some() {
                    let value = poly_value(value)?;
                    if let Some(slot) = inertial_slot(&mut payloads[pi].inertial, field) {
                        *slot = value;
                    }
                } else {
                    return Err(r.err(format!("{context}: unknown field (expected one of {INERTIAL_FIELDS:?} or origin.x/y/z/roll/pitch/yaw)")));
                }
            }
        }
    }
    for (i, symbol) in r.symbols.iter().enumerate().skip(first_free_symbol) {
        if !used[i] {
            return Err(r.err(format!(
                "[[symbol]] {:?} is declared but no [[bind]] uses it",
                symbol.name
            )));
        }
    }
    let angles_of = |rpy: [f64; 3], bound: &BTreeMap<(usize, usize), (NumPoly, NumPoly)>, owner| {
        std::array::from_fn::<Angle, 3, _>(|k| match bound.get(&(owner, k)) {
            Some((s, c)) => Angle::SinCos(s.clone(), c.clone()),
            None => Angle::Numeric(rpy[k]),
        })
    };
    // Once per link or payload, however many of its angles are symbolic.
    let symbolic_links: std::collections::BTreeSet<usize> =
        link_angles.keys().map(|&(li, _)| li).collect();
    for li in symbolic_links {
        if let LinkInertia::Urdf(inertial) = &links[li] {
            let angles = angles_of(inertial.rpy, &link_angles, li);
            links[li] = LinkInertia::Urdf(rotation::fold_inertial_rotation(inertial, &angles));
        }
    }
    let symbolic_payloads: std::collections::BTreeSet<usize> =
        payload_angles.keys().map(|&(pi, _)| pi).collect();
    for pi in symbolic_payloads {
        let payload = &mut payloads[pi];
        let r = rotation::rpy_poly(&angles_of(payload.rpy, &payload_angles, pi));
        payload.inertial.com = rotation::rotate(&r, &payload.inertial.com);
        payload.inertial.inertia = rotation::rotate_inertia(&r, &payload.inertial.inertia);
        payload.rpy = [0.0; 3];
    }

    check_nominal(&r, &links, &joints, &payloads, &file.gravity)?;
    limits::check_values(&r, &links, &joints, &payloads)?;

    Ok(Spec {
        spec_path: spec_path.to_path_buf(),
        urdf_as_written: file.urdf,
        urdf_path,
        name,
        type_name,
        base,
        tip,
        gravity: file.gravity.unwrap_or([0.0, 0.0, -9.81]),
        symbols: r.symbols,
        links,
        joints,
        payloads,
        base_parameters: file.base_parameters,
    })
}

pub(crate) type Mat3 = [[f64; 3]; 3];

/// R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub fn rpy_matrix(rpy: [f64; 3]) -> Mat3 {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Standard parameters [m, m·c, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] (about the link origin) of an inertial.
pub fn standard_of_inertial(inertial: Option<&crate::model::Inertial>) -> [f64; 10] {
    let Some(i) = inertial else { return [0.0; 10] };
    let r = rpy_matrix(i.origin.rpy);
    let local = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let mut rotated = [[0.0; 3]; 3];
    for (a, row) in rotated.iter_mut().enumerate() {
        for (b, value) in row.iter_mut().enumerate() {
            *value = (0..3)
                .map(|k| (0..3).map(|l| r[a][k] * local[k][l] * r[b][l]).sum::<f64>())
                .sum();
        }
    }
    let c = i.origin.xyz;
    let m = i.mass;
    let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    let io = |a: usize, b: usize| rotated[a][b] + m * (if a == b { cc } else { 0.0 } - c[a] * c[b]);
    [
        m,
        m * c[0],
        m * c[1],
        m * c[2],
        io(0, 0),
        io(0, 1),
        io(1, 1),
        io(0, 2),
        io(1, 2),
        io(2, 2),
    ]
}

/// Why a symmetric inertia about the COM is not physical, if it is not: a negative principal
/// moment or one larger than the sum of the other two.
fn inertia_problem(i: [f64; 6]) -> Option<String> {
    let m = nalgebra::Matrix3::new(i[0], i[1], i[2], i[1], i[3], i[4], i[2], i[4], i[5]);
    let moments = m.symmetric_eigenvalues();
    let scale = moments.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let tol = 1e-9 * scale;
    let (a, b, c) = (moments[0], moments[1], moments[2]);
    if a < -tol || b < -tol || c < -tol {
        Some(format!(
            "principal moments {a}, {b}, {c} include a negative one"
        ))
    } else if a + b < c - tol || b + c < a - tol || a + c < b - tol {
        Some(format!(
            "principal moments {a}, {b}, {c} violate the triangle inequality"
        ))
    } else {
        None
    }
}

/// The values the spec gives at the nominal symbols are physical: finite, masses, friction and
/// armature not negative, payload inertias valid.
fn check_nominal(
    r: &Resolver<'_>,
    links: &[LinkInertia],
    joints: &[JointValues],
    payloads: &[Payload],
    gravity: &Option<[f64; 3]>,
) -> Result<(), Error> {
    if let Some(bad) = r.symbols.iter().find(|s| !s.nominal.is_finite()) {
        return Err(r.err(format!(
            "symbol {:?}: nominal value {} is not a finite number",
            bad.name, bad.nominal
        )));
    }
    if gravity.is_some_and(|g| g.iter().any(|x| !x.is_finite())) {
        return Err(r.err("field `gravity`: not a finite vector"));
    }
    let nominal: Vec<f64> = r.symbols.iter().map(|s| s.nominal).collect();
    let check_inertial = |what: String, i: &InertialPoly, check_inertia: bool| {
        let values: Vec<f64> = std::iter::once(&i.mass)
            .chain(&i.com)
            .chain(&i.inertia)
            .map(|p| p.eval(&nominal))
            .chain(i.rpy)
            .collect();
        if values.iter().any(|x| !x.is_finite()) {
            return Err(r.err(format!("{what}: a value is not a finite number")));
        }
        if values[0] < 0.0 {
            return Err(r.err(format!(
                "{what}: field \"mass\" is {} at the nominal values; a mass cannot be negative",
                values[0]
            )));
        }
        let inertia = [
            values[4], values[5], values[6], values[7], values[8], values[9],
        ];
        if check_inertia && let Some(problem) = inertia_problem(inertia) {
            return Err(r.err(format!(
                "{what}: the inertia about the COM at the nominal values is not physical: {problem}"
            )));
        }
        Ok(())
    };
    for (link, inertia) in r.model.links.iter().zip(links) {
        let LinkInertia::Urdf(i) = inertia else {
            continue;
        };
        // The URDF's own values are validated by the model layer; check what the spec changed.
        let urdf = inertial_poly(link.inertial.as_ref());
        if *i != urdf {
            check_inertial(format!("link {:?}", link.name), i, true)?;
        }
    }
    for p in payloads {
        check_inertial(format!("[[payload]] {:?}", p.name), &p.inertial, true)?;
        let placement: Vec<f64> = p
            .xyz
            .iter()
            .map(|x| x.eval(&nominal))
            .chain(p.rpy)
            .collect();
        if placement.iter().any(|x| !x.is_finite()) {
            return Err(r.err(format!(
                "[[payload]] {:?}: its origin is not finite",
                p.name
            )));
        }
    }
    for (joint, values) in r.model.joints.iter().zip(joints) {
        for (field, poly) in [
            ("viscous", &values.viscous),
            ("coulomb", &values.coulomb),
            ("armature", &values.armature),
        ] {
            let v = poly.eval(&nominal);
            if !v.is_finite() || v < 0.0 {
                return Err(r.err(format!(
                    "joint {:?}: field {field:?} is {v} at the nominal values; it must be a \
                     finite number not below zero",
                    joint.name
                )));
            }
        }
        let origin: Vec<f64> = values
            .xyz
            .iter()
            .map(|x| x.eval(&nominal))
            .chain(values.rpy)
            .collect();
        if origin.iter().any(|x| !x.is_finite()) {
            return Err(r.err(format!(
                "joint {:?}: its origin is not finite at the nominal values",
                joint.name
            )));
        }
    }
    Ok(())
}
