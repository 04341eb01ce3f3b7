//! The standard-parameter regressor: Y(q, q̇, q̈), n×10n, with τ = Y·params for the rigid bodies.
//!
//! The body force f = I·a + v ×* (I·v) is linear in the body's ten parameters, so column k of
//! body i's block is the torque that body i alone would need if its parameters were the k-th
//! unit vector: that body force carried to each supporting joint and projected on its axis.

use super::rnea::{RootMotion, body_force, body_velocities_accelerations_from};
use super::spatial::force_to_parent;
use super::tree::Tree;
use crate::model::StandardParams;
use nalgebra::{DMatrix, Vector3};

/// Y(q, q̇, q̈): row i is joint i, columns 10·b..10·b+10 are body b's parameters
/// [m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] about its frame origin, in its frame.
pub fn regressor(
    tree: &Tree,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    gravity: &Vector3<f64>,
) -> DMatrix<f64> {
    regressor_from(tree, q, v, a, &RootMotion::fixed(gravity)).0
}

/// [`regressor`] for a root moving with `root`: the joint rows, and the 6×10n rows of the spatial
/// force on the root ([force; moment] about the root origin, in the root frame, as
/// [`super::rnea::rnea_from`] returns it).
pub fn regressor_from(
    tree: &Tree,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    root: &RootMotion,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = tree.body_count();
    let (vel, acc) = body_velocities_accelerations_from(tree, q, v, a, root);
    let mut y = DMatrix::zeros(n, 10 * n);
    let mut y_root = DMatrix::zeros(6, 10 * n);
    for body in 0..n {
        for k in 0..10 {
            let mut unit = [0.0; 10];
            unit[k] = 1.0;
            let mut f = body_force(&StandardParams::from_array(unit), &vel[body], &acc[body]);
            let mut j = body;
            loop {
                let joint = &tree.joints[j];
                y[(j, 10 * body + k)] = joint.subspace().dot(&f);
                f = force_to_parent(&joint.pose(q[j]), &f);
                match joint.parent {
                    Some(p) => j = p,
                    None => break,
                }
            }
            for r in 0..3 {
                y_root[(r, 10 * body + k)] = f.linear[r];
                y_root[(3 + r, 10 * body + k)] = f.angular[r];
            }
        }
    }
    (y, y_root)
}
