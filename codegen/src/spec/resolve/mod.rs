//! Resolving a parsed spec against its URDF model, in stages that follow the order symbols are
//! numbered in: `[[link]]`, `standard_bodies`, `[[payload]]`, `[[joint]]`, `[[symbol]]`; then
//! `[[bind]]` (with uncertain angles folded in), then the checks at the nominal values.

mod binds;
mod bodies;
mod joints;
mod nominal;

use super::{
    Error, FLOATING_BASE, InertialPoly, JointValues, LinkInertia, Payload, Spec, SpecFile, Symbol,
    is_identifier, limits, module_identifier, type_identifier,
};
use crate::expr::NumPoly;
use crate::model::Model;
use dynreg::{Axis, InertiaEntry, ParamKind};
use std::path::{Path, PathBuf};

/// The spec file being resolved: its name for messages, its model, and the symbols declared so
/// far (in declaration order, which numbers them).
pub(super) struct Resolver<'a> {
    pub(super) shown: String,
    pub(super) model: &'a Model,
    pub(super) symbols: Vec<Symbol>,
}

impl Resolver<'_> {
    pub(super) fn err(&self, what: impl std::fmt::Display) -> Error {
        Error::new(format!("{}: {what}", self.shown))
    }

    pub(super) fn declare(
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

/// What the spec gives every link, joint and payload, filled stage by stage.
struct Values {
    links: Vec<LinkInertia>,
    joints: Vec<JointValues>,
    payloads: Vec<Payload>,
    /// Which (target, field) pairs already have a value from the spec, to reject a second one.
    claimed: Vec<(String, String)>,
}

impl Values {
    /// The URDF's own values: its inertials, joint origins and `<dynamics>`, no payload.
    fn from_model(model: &Model) -> Self {
        let links: Vec<LinkInertia> = model
            .links
            .iter()
            .map(|l| match &l.inertial {
                Some(i) => LinkInertia::Urdf(inertial_poly(Some(i))),
                None => LinkInertia::Massless,
            })
            .collect();
        let joints: Vec<JointValues> = model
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
        Values {
            links,
            joints,
            payloads: Vec::new(),
            claimed: Vec::new(),
        }
    }
}

pub(super) fn resolve(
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

    let floating_base = file.base.as_deref() == Some(FLOATING_BASE);
    if floating_base {
        if model.link_index(FLOATING_BASE).is_some() {
            return Err(r.err(format!(
                "field `base`: {FLOATING_BASE:?} asks for a floating base, but the URDF also has \
                 a link named {FLOATING_BASE:?}; rename the link to use it as the base frame"
            )));
        }
        crate::model::validate::check_floating_base(model)
            .map_err(|e| r.err(format!("field `base`: {}", e.message)))?;
    }
    let base = match &file.base {
        Some(_) if floating_base => 0,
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

    let mut v = Values::from_model(model);
    bodies::links(&mut r, &mut v, &file)?;
    bodies::standard_bodies(&mut r, &mut v, &file)?;
    bodies::payloads(&mut r, &mut v, &file)?;
    joints::joints(&mut r, &mut v, &file)?;
    let first_free_symbol = binds::symbols(&mut r, &file)?;
    binds::binds(&r, &mut v, &file, first_free_symbol)?;

    nominal::check_nominal(&r, &v.links, &v.joints, &v.payloads, &file.gravity)?;
    limits::check_values(&r, &v.links, &v.joints, &v.payloads)?;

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
        links: v.links,
        joints: v.joints,
        payloads: v.payloads,
        base_parameters: file.base_parameters,
        floating_base,
    })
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
