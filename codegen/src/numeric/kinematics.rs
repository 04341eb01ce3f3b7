//! Forward kinematics in the world frame: poses of bodies and links, the geometric Jacobian of a
//! link frame, and the classical acceleration of a link frame's origin.
//!
//! Written with world-frame vectors and the textbook formulas (ω, α, point velocity and
//! acceleration, a × (p − o) columns), independent of the spatial algebra that RNEA uses.

use super::tree::{MotionKind, Tree};
use nalgebra::{DMatrix, Isometry3, Vector3, Vector6};

/// World pose of every body frame at configuration `q` (length n).
pub fn body_poses(tree: &Tree, q: &[f64]) -> Vec<Isometry3<f64>> {
    let mut poses: Vec<Isometry3<f64>> = Vec::with_capacity(tree.body_count());
    for (i, joint) in tree.joints.iter().enumerate() {
        let local = joint.pose(q[i]);
        let pose = match joint.parent {
            Some(p) => poses[p] * local,
            None => local,
        };
        poses.push(pose);
    }
    poses
}

/// World pose of link `link`'s frame, given the body poses.
pub fn link_pose(tree: &Tree, bodies: &[Isometry3<f64>], link: usize) -> Isometry3<f64> {
    let l = &tree.links[link];
    match l.body {
        Some(b) => bodies[b] * l.pose_in_body,
        None => l.pose_in_body,
    }
}

/// The 6×n geometric Jacobian of link `link`'s frame: rows 0..3 map q̇ to the world velocity of
/// the frame origin, rows 3..6 to the world angular velocity.
pub fn link_jacobian(tree: &Tree, q: &[f64], link: usize) -> DMatrix<f64> {
    let bodies = body_poses(tree, q);
    let p = link_pose(tree, &bodies, link).translation.vector;
    let mut jac = DMatrix::zeros(6, tree.body_count());
    let mut current = tree.links[link].body;
    while let Some(b) = current {
        let joint = &tree.joints[b];
        // The joint axis passes through the body frame origin and does not move with q.
        let axis = bodies[b].rotation * joint.axis;
        let origin = bodies[b].translation.vector;
        let (linear, angular) = match joint.kind {
            MotionKind::Rotation => (axis.cross(&(p - origin)), axis),
            MotionKind::Translation => (axis, Vector3::zeros()),
        };
        jac.fixed_view_mut::<3, 1>(0, b).copy_from(&linear);
        jac.fixed_view_mut::<3, 1>(3, b).copy_from(&angular);
        current = joint.parent;
    }
    jac
}

/// Classical world-frame motion of each body frame: origin position, velocity and acceleration;
/// angular velocity and acceleration.
#[derive(Clone, Copy, Debug, Default)]
pub struct BodyMotion {
    /// Origin position in the world frame.
    pub position: Vector3<f64>,
    /// Origin velocity in the world frame.
    pub velocity: Vector3<f64>,
    /// Origin acceleration in the world frame.
    pub acceleration: Vector3<f64>,
    /// Angular velocity in the world frame.
    pub omega: Vector3<f64>,
    /// Angular acceleration in the world frame.
    pub alpha: Vector3<f64>,
}

/// Velocity and acceleration of `d` fixed in a body moving with `m`, d = point − body origin.
fn point_motion(m: &BodyMotion, d: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let velocity = m.velocity + m.omega.cross(d);
    let acceleration = m.acceleration + m.alpha.cross(d) + m.omega.cross(&m.omega.cross(d));
    (velocity, acceleration)
}

/// Classical motion of every body for joint positions, rates and accelerations (each length n),
/// with the world at rest (no gravity).
pub fn body_motions(tree: &Tree, q: &[f64], v: &[f64], a: &[f64]) -> Vec<BodyMotion> {
    let poses = body_poses(tree, q);
    let mut out: Vec<BodyMotion> = Vec::with_capacity(tree.body_count());
    for (i, joint) in tree.joints.iter().enumerate() {
        let parent = joint.parent.map(|p| out[p]).unwrap_or_default();
        let axis = poses[i].rotation * joint.axis;
        let position = poses[i].translation.vector;
        // The joint frame origin is a point of the parent body.
        let (base_velocity, base_acceleration) =
            point_motion(&parent, &(position - parent.position));
        let m = match joint.kind {
            MotionKind::Rotation => BodyMotion {
                position,
                velocity: base_velocity,
                acceleration: base_acceleration,
                omega: parent.omega + axis * v[i],
                // The axis turns with the parent: d/dt(axis) = ω_parent × axis.
                alpha: parent.alpha + axis * a[i] + parent.omega.cross(&axis) * v[i],
            },
            MotionKind::Translation => BodyMotion {
                position,
                velocity: base_velocity + axis * v[i],
                // Coriolis term 2 ω × (axis q̇) from sliding along a rotating axis.
                acceleration: base_acceleration
                    + axis * a[i]
                    + parent.omega.cross(&axis) * (2.0 * v[i]),
                omega: parent.omega,
                alpha: parent.alpha,
            },
        };
        out.push(m);
    }
    out
}

/// World velocity and classical acceleration of link `link`'s frame: returns (velocity,
/// acceleration), each [linear of the origin; angular].
pub fn link_motion(
    tree: &Tree,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    link: usize,
) -> (Vector6<f64>, Vector6<f64>) {
    let Some(body) = tree.links[link].body else {
        return (Vector6::zeros(), Vector6::zeros());
    };
    let motions = body_motions(tree, q, v, a);
    let m = &motions[body];
    let bodies = body_poses(tree, q);
    let p = link_pose(tree, &bodies, link).translation.vector;
    let (velocity, acceleration) = point_motion(m, &(p - m.position));
    let stack = |l: Vector3<f64>, w: Vector3<f64>| Vector6::new(l.x, l.y, l.z, w.x, w.y, w.z);
    (stack(velocity, m.omega), stack(acceleration, m.alpha))
}
