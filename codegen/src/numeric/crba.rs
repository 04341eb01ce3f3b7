//! The joint-space mass matrix by the composite-rigid-body algorithm (Featherstone, *Rigid Body
//! Dynamics Algorithms*, §6.2): independent of RNEA, it sums each subtree's inertia and projects
//! it onto the joint axes.

use super::spatial::{Force, force_to_parent, inertia_times};
use super::tree::Tree;
use crate::model::StandardParams;
use nalgebra::DMatrix;

/// The n×n symmetric mass matrix M(q) of the rigid bodies (no armature): q of length n,
/// `params` one per body.
pub fn crba(tree: &Tree, params: &[StandardParams], q: &[f64]) -> DMatrix<f64> {
    crba_with_root(tree, params, q).mass_matrix
}

/// What [`crba_with_root`] computes.
#[derive(Clone, Debug)]
pub struct CrbaResult {
    /// The n×n mass matrix of the joints.
    pub mass_matrix: DMatrix<f64>,
    /// The composite inertia of every body, in the root frame (the root's own inertia not
    /// included).
    pub composite_on_root: StandardParams,
    /// Column i: the spatial force on the root that unit acceleration of joint i needs, in the
    /// root frame.
    pub root_forces: Vec<Force>,
}

/// The mass matrix together with the terms a moving root adds (its coupling to every joint).
pub fn crba_with_root(tree: &Tree, params: &[StandardParams], q: &[f64]) -> CrbaResult {
    let n = tree.body_count();
    let poses: Vec<_> = (0..n).map(|i| tree.joints[i].pose(q[i])).collect();
    // Composite inertia of the subtree rooted at each body, in that body's frame.
    let mut composite = params.to_vec();
    let mut composite_on_root = StandardParams::default();
    for i in (0..n).rev() {
        let moved = composite[i].transformed(&poses[i]);
        match tree.joints[i].parent {
            Some(p) => composite[p] = composite[p].add(&moved),
            None => composite_on_root = composite_on_root.add(&moved),
        }
    }
    let mut root_forces = Vec::with_capacity(n);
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
        root_forces.push(force_to_parent(&poses[j], &f));
    }
    CrbaResult {
        mass_matrix: m,
        composite_on_root,
        root_forces,
    }
}
