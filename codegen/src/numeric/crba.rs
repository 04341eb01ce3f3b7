//! The joint-space mass matrix by the composite-rigid-body algorithm (Featherstone, *Rigid Body
//! Dynamics Algorithms*, §6.2): independent of RNEA, it sums each subtree's inertia and projects
//! it onto the joint axes.

use super::spatial::{force_to_parent, inertia_times};
use super::tree::Tree;
use crate::model::StandardParams;
use nalgebra::DMatrix;

/// The n×n symmetric mass matrix M(q) of the rigid bodies (no armature): q of length n,
/// `params` one per body.
pub fn crba(tree: &Tree, params: &[StandardParams], q: &[f64]) -> DMatrix<f64> {
    let n = tree.body_count();
    let poses: Vec<_> = (0..n).map(|i| tree.joints[i].pose(q[i])).collect();
    // Composite inertia of the subtree rooted at each body, in that body's frame.
    let mut composite = params.to_vec();
    for i in (0..n).rev() {
        if let Some(p) = tree.joints[i].parent {
            let moved = composite[i].transformed(&poses[i]);
            composite[p] = composite[p].add(&moved);
        }
    }
    let mut m = DMatrix::zeros(n, n);
    for i in 0..n {
        // The force the subtree needs for unit acceleration of joint i, carried towards the root
        // and projected onto each supporting joint.
        let mut f = inertia_times(&composite[i], &tree.joints[i].subspace());
        m[(i, i)] = tree.joints[i].subspace().dot(&f);
        let mut j = i;
        while let Some(p) = tree.joints[j].parent {
            f = force_to_parent(&poses[j], &f);
            j = p;
            let value = tree.joints[j].subspace().dot(&f);
            m[(i, j)] = value;
            m[(j, i)] = value;
        }
    }
    m
}
