//! The robot spec (`robot.toml`): which URDF, base and tip, gravity, and the uncertain physical
//! parameters, payloads, joint friction and symbols bound to URDF fields.
//!
//! Symbols are numbered in this order (their declaration order): `[[link]]` entries in file order
//! (each one's `uncertain` fields as listed, or its 10 standard parameters), then the bodies of
//! `standard_bodies = true` in joint order, then `[[payload]]`, then `[[joint]]`, then
//! `[[symbol]]` entries. See `docs` in the crate README for the format.

mod apply;
mod parse_expr;

pub use apply::JointExtras;
pub use parse_expr::parse_polynomial;

use crate::expr::NumPoly;
use crate::model::{JointKind, Model};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Why generation failed: names the file and the thing in it that is wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct Error {
    message: String,
}

impl Error {
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }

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
struct InertiaEntry {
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
    inertia: Option<InertiaEntry>,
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
    value: String,
}

/// A physical symbol of the spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbol {
    pub name: String,
    pub nominal: f64,
    /// A standard inertial parameter: always kept as an entry of λ, even when it cannot influence
    /// the torques (so a standard body contributes exactly 10 entries).
    pub standard: bool,
}

/// An `<inertial>` whose values are polynomials in the symbols (the rotation stays numeric).
#[derive(Clone, Debug, PartialEq)]
pub struct InertialPoly {
    pub mass: NumPoly,
    pub com: [NumPoly; 3],
    pub rpy: [f64; 3],
    /// ixx, ixy, ixz, iyy, iyz, izz about the COM in the inertial frame.
    pub inertia: [NumPoly; 6],
}

#[derive(Clone, Debug, PartialEq)]
pub enum LinkInertia {
    Massless,
    Urdf(InertialPoly),
    /// The 10 standard parameters about the link frame.
    Standard(Box<[NumPoly; 10]>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct JointValues {
    pub xyz: [NumPoly; 3],
    pub rpy: [f64; 3],
    pub viscous: NumPoly,
    pub coulomb: NumPoly,
    pub armature: NumPoly,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Payload {
    pub name: String,
    /// Index into `Model::links`.
    pub link: usize,
    pub xyz: [NumPoly; 3],
    pub rpy: [f64; 3],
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
    pub symbols: Vec<Symbol>,
    /// Per model link.
    pub links: Vec<LinkInertia>,
    /// Per model joint.
    pub joints: Vec<JointValues>,
    pub payloads: Vec<Payload>,
}

impl Spec {
    /// Reads a spec file and the URDF it names.
    pub fn load(spec_path: &Path) -> Result<(Spec, Model), Error> {
        let shown = spec_path.display().to_string();
        let text = std::fs::read_to_string(spec_path)
            .map_err(|e| Error::new(format!("{shown}: cannot read spec file: {e}")))?;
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

    pub fn symbol_names(&self) -> Vec<String> {
        self.symbols.iter().map(|s| s.name.clone()).collect()
    }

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

    fn declare(&mut self, name: String, nominal: f64, standard: bool) -> Result<NumPoly, Error> {
        if self.symbols.iter().any(|s| s.name == name) {
            return Err(self.err(format!("symbol {name:?} is declared twice")));
        }
        let index = u16::try_from(self.symbols.len()).map_err(|_| self.err("too many symbols"))?;
        self.symbols.push(Symbol {
            name,
            nominal,
            standard,
        });
        Ok(NumPoly::symbol(index))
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

fn angle_index(field: &str, prefix: &str) -> Option<usize> {
    ["roll", "pitch", "yaw"]
        .iter()
        .position(|a| field.strip_prefix(prefix) == Some(a))
}

fn non_polynomial(what: &str, field: &str) -> String {
    format!(
        "{what} field {field:?}: an uncertain angle enters the dynamics through its sine and cosine, which are not \
         polynomial in the symbols; give it a numeric value"
    )
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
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
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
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
        Some(t) => return Err(r.err(format!("field `type_name`: {t:?} is not a Rust identifier"))),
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
            let mut params = Vec::new();
            for (k, field) in STANDARD_FIELDS.iter().enumerate() {
                params.push(r.declare(format!("{}.{field}", entry.name), nominal[k], true)?);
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
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, false)?;
            if let Some(slot) = inertial_slot(&mut inertial, field) {
                *slot = symbol;
            }
        }
        links[li] = LinkInertia::Urdf(inertial);
    }

    if file.standard_bodies {
        let nominal_bodies = crate::spec::apply::nominal_body_standard(model, &joints);
        for (dof, &ji) in model.dofs.iter().enumerate() {
            let head = model.joints[ji].child;
            let head_name = model.links[head].name.clone();
            let mut params = Vec::new();
            for (k, field) in STANDARD_FIELDS.iter().enumerate() {
                params.push(r.declare(
                    format!("{head_name}.{field}"),
                    nominal_bodies[dof][k],
                    true,
                )?);
            }
            for (li, link) in model.links.iter().enumerate() {
                if link.body == Some(dof) {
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
        for field in &entry.uncertain {
            let nominal = match inertial_slot(&mut inertial, field) {
                Some(slot) => slot.as_constant().unwrap_or(0.0),
                None => return Err(r.err(format!("{context}: unknown field {field:?} in `uncertain` (expected one of {INERTIAL_FIELDS:?})"))),
            };
            if claimed.contains(&(format!("payload {}", entry.name), field.clone())) {
                return Err(r.err(format!("{context}: field {field:?} listed twice")));
            }
            claimed.push((format!("payload {}", entry.name), field.clone()));
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, false)?;
            if let Some(slot) = inertial_slot(&mut inertial, field) {
                *slot = symbol;
            }
        }
        payloads.push(Payload {
            name: entry.name.clone(),
            link: li,
            xyz: constant3(entry.xyz),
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
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, false)?;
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
        r.declare(entry.name.clone(), entry.nominal, false)?;
    }

    let mut used = vec![false; r.symbols.len()];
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
        let symbols = r.symbols.clone();
        let lookup = |name: &str| {
            symbols
                .iter()
                .position(|s| s.name == name)
                .and_then(|i| u16::try_from(i).ok())
        };
        let value =
            parse_polynomial(&bind.value, &lookup).map_err(|e| r.err(format!("{context}: {e}")))?;
        for m in value.terms.keys() {
            for &(s, _) in m {
                used[usize::from(s)] = true;
            }
        }
        let key = (format!("{kind} {target}"), bind.field.clone());
        if claimed.contains(&key) || claimed.contains(&(key.0.clone(), "*".to_string())) {
            return Err(r.err(format!("{context}: the field already has a value from the spec (uncertain, standard or bound)")));
        }
        claimed.push(key);
        let field = bind.field.as_str();
        let angle = |prefix: &str| angle_index(field, prefix);
        let constant_angle = |value: &NumPoly| -> Result<f64, Error> {
            value
                .as_constant()
                .ok_or_else(|| r.err(format!("{context}: {}", non_polynomial(kind, field))))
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
                    inertial.rpy[a] = constant_angle(&value)?;
                } else if let Some(slot) = inertial_slot(&mut inertial, field) {
                    *slot = value;
                } else {
                    return Err(r.err(format!("{context}: unknown field (expected one of {INERTIAL_FIELDS:?} or com.roll/pitch/yaw)")));
                }
                links[li] = LinkInertia::Urdf(inertial);
            }
            "joint" => {
                let ji = r.joint_index(&target, &context)?;
                let jv = &mut joints[ji];
                if let Some(a) = angle("origin.") {
                    jv.rpy[a] = constant_angle(&value)?;
                } else if let Some(k) = ORIGIN_FIELDS.iter().position(|f| *f == field) {
                    jv.xyz[k] = value;
                } else if model.joints[ji].kind == JointKind::Fixed
                    && JOINT_FRICTION_FIELDS.contains(&field)
                {
                    return Err(r.err(format!(
                        "{context}: a fixed joint has no friction or armature"
                    )));
                } else {
                    match field {
                        "viscous" => jv.viscous = value,
                        "coulomb" => jv.coulomb = value,
                        "armature" => jv.armature = value,
                        _ => {
                            return Err(r.err(format!(
                                "{context}: unknown field (expected origin.x/y/z, origin.roll/pitch/yaw, viscous, coulomb or armature)"
                            )));
                        }
                    }
                }
            }
            _ => {
                let Some(p) = payloads.iter_mut().find(|p| p.name == target) else {
                    return Err(r.err(format!("{context}: unknown payload {target:?}")));
                };
                if let Some(a) = angle("origin.") {
                    p.rpy[a] = constant_angle(&value)?;
                } else if let Some(k) = ORIGIN_FIELDS.iter().position(|f| *f == field) {
                    p.xyz[k] = value;
                } else if let Some(slot) = inertial_slot(&mut p.inertial, field) {
                    *slot = value;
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
