//! The validated robot model: our own IR of a URDF kinematic tree.
//!
//! The IR keeps the tree exactly as the URDF states it (every link, every joint, fixed ones
//! included, each value as written), so that a spec can bind symbols to any field, and adds the
//! derived structure the dynamics need: the order of the moving joints (degrees of freedom) and
//! the moving body each link is rigidly attached to (fixed children are merged into their parent
//! body and remain named frames).
//!
//! Conventions: origin rpy is fixed-axis X-Y-Z, R = Rz(yaw)·Ry(pitch)·Rx(roll); the URDF inertia
//! is about the COM in the inertial frame and enters the link frame as R·I·Rᵀ; moving-joint order
//! is depth-first over the tree, siblings in file order.

/// An origin as URDF writes it: translation xyz, then fixed-axis roll-pitch-yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    pub xyz: [f64; 3],
    pub rpy: [f64; 3],
}

/// A link's `<inertial>` as URDF writes it (inertia about the COM, in the inertial frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertial {
    pub origin: Origin,
    pub mass: f64,
    pub ixx: f64,
    pub ixy: f64,
    pub ixz: f64,
    pub iyy: f64,
    pub iyz: f64,
    pub izz: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    Fixed,
    Revolute,
    /// A revolute joint without limits; one angle (never Pinocchio's cos/sin pair).
    Continuous,
    Prismatic,
}

impl JointKind {
    pub fn is_moving(self) -> bool {
        !matches!(self, JointKind::Fixed)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    pub lower: f64,
    pub upper: f64,
    pub effort: f64,
    pub velocity: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    pub name: String,
    /// `None` for a link without `<inertial>` (massless).
    pub inertial: Option<Inertial>,
    /// Index into `Model::joints` of the joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Indices into `Model::joints` of the joints whose parent this link is, in file order.
    pub child_joints: Vec<usize>,
    /// The degree of freedom whose moving body this link is rigidly part of; `None` when the link
    /// is fixed to the base.
    pub body: Option<usize>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    /// Index into `Model::links`.
    pub parent: usize,
    /// Index into `Model::links`.
    pub child: usize,
    /// Pose of the joint (= child link) frame in the parent link frame at q = 0.
    pub origin: Origin,
    /// Unit axis in the joint frame (normalized from the URDF; (1,0,0) for fixed joints).
    pub axis: [f64; 3],
    pub limit: Option<Limit>,
    /// `<dynamics damping>`: viscous friction coefficient (0 when absent).
    pub damping: f64,
    /// `<dynamics friction>`: Coulomb friction (0 when absent).
    pub friction: f64,
    /// Index of the degree of freedom for a moving joint; `None` for fixed joints.
    pub dof: Option<usize>,
}

/// A warning about suspicious but legal input.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Warning {
    pub message: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    /// `<robot name>`.
    pub name: String,
    /// Where the model was read from (used in messages).
    pub source: String,
    /// Every link; `links[0]` is the root; depth-first order.
    pub links: Vec<Link>,
    /// Every joint, fixed ones included; depth-first order (siblings in file order).
    pub joints: Vec<Joint>,
    /// `dofs[i]` is the index into `joints` of the i-th moving joint.
    pub dofs: Vec<usize>,
    pub warnings: Vec<Warning>,
}

pub mod geometry;
pub use geometry::StandardParams;

/// Why a URDF was rejected: names the file, the link or joint and the field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{source_name}: {message}")]
pub struct ModelError {
    /// The file (or other source) the model was read from.
    pub source_name: String,
    /// What is wrong, naming the link or joint and the field.
    pub message: String,
}

/// Reads and validates a URDF file.
pub fn load_urdf(path: &std::path::Path) -> Result<Model, ModelError> {
    let source_name = path.display().to_string();
    let xml = std::fs::read_to_string(path).map_err(|e| ModelError {
        source_name: source_name.clone(),
        message: format!("cannot read file: {e}"),
    })?;
    parse_urdf(&xml, &source_name)
}

/// Parses and validates URDF text; `source_name` is used in messages.
pub fn parse_urdf(_xml: &str, source_name: &str) -> Result<Model, ModelError> {
    Err(ModelError {
        source_name: source_name.to_string(),
        message: "URDF reading is not implemented yet".to_string(),
    })
}
