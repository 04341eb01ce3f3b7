//! The validated robot model: our own IR of a URDF kinematic tree.
//!
//! The IR keeps the tree exactly as the URDF states it (every link, every joint, fixed ones
//! included, each value as written), so that a spec can bind symbols to any field, and adds the
//! derived structure the dynamics need: the order of the moving joints (degrees of freedom) and
//! the moving body each link is rigidly attached to (fixed children are merged into their parent
//! body and remain named frames).
//!
//! # Reading
//!
//! [`load_urdf`] / [`parse_urdf`] run three stages, each failing with a [`ModelError`] that names
//! the file, the link or joint and the field:
//!
//! 1. `urdf.rs`, the only user of urdf-rs: a bounded lexical pre-scan (size, nesting depth, no
//!    `<!DOCTYPE>`/`<!ENTITY>`, which `<inertial>` and `<limit>` elements are present), then
//!    urdf-rs, then conversion to flat link and joint lists in file order;
//! 2. `tree.rs`: names resolved, exactly one root (the link that is no joint's child), no cycle,
//!    no link with two parents; links and joints ordered depth-first, indices filled;
//! 3. `validate.rs`: every number finite and bounded, physical inertias, axes normalized,
//!    singular mass matrices rejected, [`Warning`]s for legal but suspicious input. The rules are
//!    listed there.
//!
//! # Conventions
//!
//! - Origin rpy is fixed-axis X-Y-Z, R = Rz(yaw)·Ry(pitch)·Rx(roll); a joint's origin is the
//!   pose of its child link's frame in its parent link's frame at q = 0.
//! - The URDF inertia is about the COM in the inertial frame and enters the link frame as R·I·Rᵀ.
//! - A link without `<inertial>` has `inertial: None` (massless). A present `<inertial>` is kept
//!   as written, even if all zero.
//! - Axes are unit vectors in the joint frame; a moving joint without `<axis>` gets (1, 0, 0), as
//!   URDF specifies; fixed joints always carry (1, 0, 0).
//! - A continuous joint has one coordinate, the angle. Limits may be infinite (no bound).
//! - The base is fixed: `links[0]` is the root. Joint order is depth-first over the tree,
//!   siblings in file order (the order their joints appear in the file; Pinocchio sorts siblings
//!   by name instead, so compare with it by joint name). `links` and `joints` are both in that
//!   depth-first order; `bodies` lists the moving joints in it, `dofs` those that are no mimic.
//! - Fixed joints merge their child into the parent's body ([`Link::body`]); see
//!   [`Model::body_params`] for the standard parameters after merging.
//!
//! # Mimic joints
//!
//! A moving joint with `<mimic joint multiplier offset>` follows its leader: q_f = a·q_l + b
//! (multiplier a, default 1; offset b, default 0). It moves a body ([`Model::bodies`]) but is no
//! degree of freedom ([`Model::dofs`]); [`Model::coupling`] states each body's coordinate as
//! a·q[dof] + b, with chains (a mimic of a mimic) composed down to an independent joint. The
//! dynamics project through the coupling: with G = ∂q_bodies/∂q, τ = Gᵀτ_bodies and
//! D = Gᵀ·D_bodies·G. A `<mimic>` on a fixed joint is ignored (with a warning), as other tools
//! do. An unknown leader, a fixed leader, a zero or non-finite multiplier and a cycle of mimics
//! are errors naming the joint and the field.
//!
//! # Not supported (rejected with an error naming the joint)
//!
//! - Floating, planar and spherical joints, and unknown joint types.
//!
//! # Hostile input
//!
//! Input is bounded before parsing (64 MiB, nesting depth 64, no DTD), so entity bombs and
//! deeply nested XML are refused up front; all our passes are iterative and linear, so long
//! chains (10,000 links) cost no stack; huge numbers are refused above 1e12 in magnitude, so
//! nothing downstream overflows.

/// An origin as URDF writes it: translation xyz, then fixed-axis roll-pitch-yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    /// Translation (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad): R = Rz(yaw)·Ry(pitch)·Rx(roll).
    pub rpy: [f64; 3],
}

/// A link's `<inertial>` as URDF writes it (inertia about the COM, in the inertial frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    /// The COM frame in the link frame.
    pub origin: Origin,
    /// Mass (kg).
    pub mass: f64,
    /// Inertia about the COM, in the COM frame (kg·m²).
    pub ixx: f64,
    /// Inertia about the COM, in the COM frame (kg·m²).
    pub ixy: f64,
    /// Inertia about the COM, in the COM frame (kg·m²).
    pub ixz: f64,
    /// Inertia about the COM, in the COM frame (kg·m²).
    pub iyy: f64,
    /// Inertia about the COM, in the COM frame (kg·m²).
    pub iyz: f64,
    /// Inertia about the COM, in the COM frame (kg·m²).
    pub izz: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
/// The joint types the dynamics support.
pub enum JointKind {
    /// Rigid: its child is merged into the parent body.
    Fixed,
    /// Rotation about the axis.
    Revolute,
    /// A revolute joint without limits; one angle (never Pinocchio's cos/sin pair).
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// Whether the joint is a degree of freedom.
    pub fn is_moving(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
/// A joint's `<limit>`.
pub struct Limit {
    /// Lower position limit (rad or m).
    pub lower: f64,
    /// Upper position limit (rad or m).
    pub upper: f64,
    /// Effort limit (N·m or N).
    pub effort: f64,
    /// Velocity limit (rad/s or m/s).
    pub velocity: f64,
}

#[derive(Clone, Debug, PartialEq)]
/// A URDF link.
pub struct Link {
    /// Its name in the URDF.
    pub name: String,
    /// `None` for a link without `<inertial>` (massless).
    pub inertial: Option<Inertial>,
    /// Index into `Model::joints` of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Indices into `Model::joints` of the joints whose parent this link is, in file order.
    pub child_joints: Vec<usize>,
    /// The moving body (index into [`Model::bodies`]) this link is rigidly part of; `None` when
    /// the link is fixed to the base.
    pub body: Option<usize>,
}

#[derive(Clone, Debug, PartialEq)]
/// A URDF joint.
pub struct Joint {
    /// Its name in the URDF.
    pub name: String,
    /// Fixed, revolute (continuous included) or prismatic.
    pub kind: JointKind,
    /// Index into `Model::links`.
    pub parent: usize,
    /// Index into `Model::links`.
    pub child: usize,
    /// Pose of the joint (= child link) frame in the parent link frame at q = 0.
    pub origin: Origin,
    /// Unit axis in the joint frame (normalized from the URDF; (1,0,0) for fixed joints).
    pub axis: [f64; 3],
    /// `<limit>`, when the URDF gives one.
    pub limit: Option<Limit>,
    /// `<dynamics damping>`: viscous friction coefficient (0 when absent).
    pub damping: f64,
    /// `<dynamics friction>`: Coulomb friction (0 when absent).
    pub friction: f64,
    /// Index into [`Model::dofs`] of an independent moving joint; `None` for fixed joints and
    /// mimic joints.
    pub dof: Option<usize>,
    /// Index into [`Model::bodies`] of a moving joint (mimic joints included); `None` for fixed
    /// joints.
    pub body: Option<usize>,
    /// `<mimic>` of a moving joint, as written; `None` for independent and fixed joints.
    pub mimic: Option<Mimic>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
/// A joint's `<mimic>`: its position is `multiplier`·q_leader + `offset`.
pub struct Mimic {
    /// Index into `Model::joints` of the leader (itself possibly a mimic joint).
    pub joint: usize,
    /// a (1 when absent); never 0.
    pub multiplier: f64,
    /// b (0 when absent).
    pub offset: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
/// How one moving body's joint position follows the degrees of freedom:
/// q_body = `multiplier`·q[`dof`] + `offset` (1, 0 for an independent joint).
pub struct Coupling {
    /// Index into [`Model::dofs`] of the independent joint at the end of the mimic chain.
    pub dof: usize,
    /// The product of the multipliers along the chain.
    pub multiplier: f64,
    /// The offset composed along the chain.
    pub offset: f64,
}

impl Coupling {
    /// Whether the body's joint is the degree of freedom itself.
    pub fn is_identity(&self) -> bool {
        self.multiplier == 1.0 && self.offset == 0.0
    }
}

/// A warning about suspicious but legal input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    /// What is suspicious, naming the element.
    pub message: String,
}

#[derive(Clone, Debug, PartialEq)]
/// The validated kinematic tree of a URDF (see the module docs for its invariants).
pub struct Model {
    /// `<robot name>`.
    pub name: String,
    /// Where the model was read from (used in messages).
    pub source: String,
    /// Every link; `links[0]` is the root; depth-first order.
    pub links: Vec<Link>,
    /// Every joint, fixed ones included; depth-first order (siblings in file order).
    pub joints: Vec<Joint>,
    /// `dofs[i]` is the index into `joints` of the i-th independent moving joint (degree of
    /// freedom): the joint order of every joint vector (q, q̇, τ).
    pub dofs: Vec<usize>,
    /// `bodies[b]` is the index into `joints` of the b-th moving joint, mimic joints included;
    /// body b is its child link with the links fixed to it. Equal to `dofs` without mimics.
    pub bodies: Vec<usize>,
    /// `coupling[b]`: body b's joint position in terms of the degrees of freedom.
    pub coupling: Vec<Coupling>,
    /// Legal but suspicious input found while reading and validating.
    pub warnings: Vec<Warning>,
}

pub mod geometry;
mod tree;
mod urdf;
pub mod validate;
pub use geometry::StandardParams;
pub use urdf::{MAX_DEPTH, MAX_INPUT_BYTES};
pub use validate::{INERTIA_TOLERANCE, INERTIA_TOLERANCE_FLOOR, MAX_MAGNITUDE};

/// Why a URDF was rejected: names the file, the link or joint and the field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{source_name}: {message}")]
pub struct ModelError {
    /// The file (or other source) the model was read from.
    pub source_name: String,
    /// What is wrong, naming the link or joint and the field.
    pub message: String,
}

/// A name as messages and reports print it: control characters and bidirectional formatting
/// characters (which can make a terminal show text reordered, e.g. U+202E) are escaped as
/// `\u{202e}`; everything else is kept.
pub fn printable(name: &str) -> std::borrow::Cow<'_, str> {
    let unsafe_char = |c: char| {
        c.is_control()
            || matches!(c, '\u{061c}' | '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
    };
    if !name.chars().any(unsafe_char) {
        return std::borrow::Cow::Borrowed(name);
    }
    let mut out = String::with_capacity(name.len() + 8);
    for c in name.chars() {
        if unsafe_char(c) {
            out.push_str(&format!("\\u{{{:x}}}", u32::from(c)));
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

/// Reads and validates a URDF file.
pub fn load_urdf(path: &std::path::Path) -> Result<Model, ModelError> {
    let source_name = path.display().to_string();
    let xml = crate::read::read_to_string_capped(path, MAX_INPUT_BYTES as u64, "URDF").map_err(
        |message| ModelError {
            source_name: source_name.clone(),
            message,
        },
    )?;
    parse_urdf(&xml, &source_name)
}

/// Parses and validates URDF text; `source_name` is used in messages.
pub fn parse_urdf(xml: &str, source_name: &str) -> Result<Model, ModelError> {
    let raw = urdf::read(xml, source_name)?;
    let mut model = tree::build(raw, source_name)?;
    validate::validate(&mut model)?;
    Ok(model)
}
