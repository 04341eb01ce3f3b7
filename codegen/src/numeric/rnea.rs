//! Inverse dynamics by the recursive Newton–Euler algorithm over the moving bodies (Featherstone,
//! *Rigid Body Dynamics Algorithms*, §5.3), each quantity in its body's frame.
//!
//! Gravity enters as an acceleration −g of the world, so every body feels it without a separate
//! gravity force. Joint extras (armature, friction) are not applied here; see [`super::Robot`].

use super::spatial::{Force, Motion, force_to_parent, inertia_times, motion_from_parent};
use super::tree::Tree;
use crate::model::StandardParams;
use nalgebra::{DVector, Vector3};

/// Spatial velocity and acceleration of every body in its own frame (world acceleration −g
/// included in the accelerations).
pub fn body_velocities_accelerations(
    tree: &Tree,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
) -> (Vec<Motion>, Vec<Motion>) {
    let root = RootMotion::fixed(gravity);
    body_velocities_accelerations_from(tree, q, v, a, &root)
}

/// The motion of the tree's root frame (the root link's frame), in that frame: what the bodies
/// fixed to the root (parent `None`) move with.
#[derive(Clone, Copy, Debug)]
pub struct RootMotion {
    /// Spatial velocity of the root.
    pub velocity: Motion,
    /// Spatial acceleration of the root, the fictitious −g of gravity included.
    pub acceleration: Motion,
}

impl RootMotion {
    /// A root fixed in the world: at rest, accelerating by −g (world frame = root frame).
    pub fn fixed(gravity: &Vector3<f64>) -> Self {
        RootMotion {
            velocity: Motion::zero(),
            acceleration: Motion::new(Vector3::zeros(), -gravity),
        }
    }
}

/// [`body_velocities_accelerations`] for a root moving with `root`.
pub fn body_velocities_accelerations_from(
    tree: &Tree,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    root: &RootMotion,
) -> (Vec<Motion>, Vec<Motion>) {
    let n = tree.body_count();
    let base_velocity = root.velocity;
    let base_acceleration = root.acceleration;
    let mut vel: Vec<Motion> = Vec::with_capacity(n);
    let mut acc: Vec<Motion> = Vec::with_capacity(n);
    for (i, joint) in tree.joints.iter().enumerate() {
        let pose = joint.pose(q[i]);
        let s = joint.subspace();
        let (vp, ap) = match joint.parent {
            Some(p) => (vel[p], acc[p]),
            None => (base_velocity, base_acceleration),
        };
        let vi = motion_from_parent(&pose, &vp) + s * v[i];
        let ai = motion_from_parent(&pose, &ap) + s * a[i] + vi.cross(&(s * v[i]));
        vel.push(vi);
        acc.push(ai);
    }
    (vel, acc)
}

/// The net spatial force a body needs for velocity `v` and acceleration `a`:
/// f = I·a + v ×* (I·v). Linear in the body parameters.
pub fn body_force(body: &StandardParams, v: &Motion, a: &Motion) -> Force {
    inertia_times(body, a) + v.cross_force(&inertia_times(body, v))
}

/// Joint torques (forces for prismatic joints) τ(q, q̇, q̈) of the rigid bodies alone: q, v, a of
/// length n in joint order, `params` one per body, `gravity` in the world frame.
pub fn rnea(
    tree: &Tree,
    params: &[StandardParams],
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
) -> DVector<f64> {
    rnea_from(tree, params, q, v, a, &RootMotion::fixed(gravity)).0
}

/// [`rnea`] for a root moving with `root`: the joint torques and the spatial force the bodies
/// exert on the root (the sum of what each joint fixed to the root transmits), in the root frame.
pub fn rnea_from(
    tree: &Tree,
    params: &[StandardParams],
    q: &[f64],
    v: &[f64],
    a: &[f64],
    root: &RootMotion,
) -> (DVector<f64>, Force) {
    let n = tree.body_count();
    let (vel, acc) = body_velocities_accelerations_from(tree, q, v, a, root);
    let mut forces: Vec<Force> = (0..n)
        .map(|i| body_force(&params[i], &vel[i], &acc[i]))
        .collect();
    let mut tau = DVector::zeros(n);
    let mut on_root = Force::zero();
    // Children come after parents, so a reverse sweep has collected every subtree's force.
    for i in (0..n).rev() {
        let joint = &tree.joints[i];
        tau[i] = joint.subspace().dot(&forces[i]);
        let f = force_to_parent(&joint.pose(q[i]), &forces[i]);
        match joint.parent {
            Some(p) => forces[p] += f,
            None => on_root += f,
        }
    }
    (tau, on_root)
}
