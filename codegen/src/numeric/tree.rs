//! The kinematic tree of the moving bodies, read from a [`Model`]: what every algorithm walks.
//!
//! Body i is the child link of the i-th moving joint (`Model::bodies`, mimic joints included), with every link fixed to it merged in. Its
//! frame is that link's frame. The world frame is the root link's frame; links fixed to the root
//! belong to no body.

use crate::model::geometry::origin_isometry;
use crate::model::{JointKind, Model};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::NumericError;
use super::spatial::Motion;

/// How a moving joint moves its child.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MotionKind {
    /// Rotation by q about the axis (revolute and continuous joints).
    Rotation,
    /// Translation by q along the axis.
    Translation,
}

/// One moving joint with the body it moves.
#[derive(Clone, Debug)]
pub struct TreeJoint {
    /// The body the joint's parent link belongs to; `None` when it is fixed to the world.
    pub parent: Option<usize>,
    /// The joint frame at q = 0 in the parent body's frame (in the world frame when `parent` is
    /// `None`): the fixed joints between, then the joint's own origin.
    pub placement: Isometry3<f64>,
    /// Unit axis in the joint frame (equal in the child frame, since the motion keeps it).
    pub axis: Vector3<f64>,
    /// How the joint moves.
    pub kind: MotionKind,
}

/// Where one URDF link sits.
#[derive(Clone, Debug)]
pub struct TreeLink {
    /// The body the link is rigidly part of; `None` for links fixed to the world.
    pub body: Option<usize>,
    /// The link frame in its body's frame (in the world frame when `body` is `None`).
    pub pose_in_body: Isometry3<f64>,
}

/// The moving bodies in joint order, parents before children, and every link.
#[derive(Clone, Debug)]
pub struct Tree {
    /// Joints in the model's order.
    pub joints: Vec<TreeJoint>,
    /// Links in the model's order.
    pub links: Vec<TreeLink>,
}

impl TreeJoint {
    /// The child body's frame in the parent body's frame at joint position `q`:
    /// placement · motion(q).
    pub fn pose(&self, q: f64) -> Isometry3<f64> {
        let motion = match self.kind {
            MotionKind::Rotation => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_scaled_axis(self.axis * q),
            ),
            MotionKind::Translation => Isometry3::from_parts(
                Translation3::from(self.axis * q),
                UnitQuaternion::identity(),
            ),
        };
        self.placement * motion
    }

    /// The motion subspace S in the child frame: the spatial velocity of unit joint rate.
    pub fn subspace(&self) -> Motion {
        match self.kind {
            MotionKind::Rotation => Motion::new(self.axis, Vector3::zeros()),
            MotionKind::Translation => Motion::new(Vector3::zeros(), self.axis),
        }
    }
}

impl Tree {
    /// Reads the tree of a model, checking the invariants the algorithms rely on.
    pub fn new(model: &Model) -> Result<Tree, NumericError> {
        let bad = |message: String| NumericError::InvalidModel(message);
        let poses = model.link_poses_in_body();
        let mut joints = Vec::with_capacity(model.bodies.len());
        for (i, &j) in model.bodies.iter().enumerate() {
            let joint = model
                .joints
                .get(j)
                .ok_or_else(|| bad(format!("degree of freedom {i} names joint index {j}")))?;
            let kind = match joint.kind {
                JointKind::Revolute | JointKind::Continuous => MotionKind::Rotation,
                JointKind::Prismatic => MotionKind::Translation,
                JointKind::Fixed => {
                    return Err(bad(format!(
                        "joint {}: fixed joint listed as a degree of freedom",
                        joint.name
                    )));
                }
            };
            if joint.body != Some(i) {
                return Err(bad(format!(
                    "joint {}: body index {:?}, expected {i}",
                    joint.name, joint.body
                )));
            }
            let parent_link = model.links.get(joint.parent).ok_or_else(|| {
                bad(format!(
                    "joint {}: parent link index out of range",
                    joint.name
                ))
            })?;
            let parent = parent_link.body;
            if parent.is_some_and(|p| p >= i) {
                return Err(bad(format!(
                    "joint {}: its parent body comes after it in joint order",
                    joint.name
                )));
            }
            let axis = Vector3::from(joint.axis);
            if !axis.iter().all(|x| x.is_finite()) || (axis.norm() - 1.0).abs() > 1e-9 {
                return Err(bad(format!(
                    "joint {}: axis {:?} is not a unit vector",
                    joint.name, joint.axis
                )));
            }
            let placement = poses[joint.parent] * origin_isometry(&joint.origin);
            joints.push(TreeJoint {
                parent,
                placement,
                axis,
                kind,
            });
        }
        let mut links = Vec::with_capacity(model.links.len());
        for (index, link) in model.links.iter().enumerate() {
            if let Some(body) = link.body.filter(|&b| b >= joints.len()) {
                return Err(bad(format!(
                    "link {}: body index {body} out of range",
                    link.name
                )));
            }
            links.push(TreeLink {
                body: link.body,
                pose_in_body: poses[index],
            });
        }
        for (i, &j) in model.bodies.iter().enumerate() {
            let child = model.joints[j].child;
            if model.links.get(child).and_then(|l| l.body) != Some(i) {
                return Err(bad(format!(
                    "joint {}: its child link is not body {i}",
                    model.joints[j].name
                )));
            }
        }
        Ok(Tree { joints, links })
    }

    /// Number of moving bodies (one per moving joint, mimic joints included).
    pub fn body_count(&self) -> usize {
        self.joints.len()
    }

    /// Whether body `ancestor` is `body` or lies on the path from `body` to the world.
    pub fn supports(&self, ancestor: usize, body: usize) -> bool {
        let mut current = Some(body);
        while let Some(b) = current {
            if b == ancestor {
                return true;
            }
            current = self.joints[b].parent;
        }
        false
    }
}
