//! Gravity torques g(q) by gathering each subtree's mass and first moment, generic over the
//! scalar algebra.

use super::SymModel;
use super::alg::Alg;
use super::coupling;
use super::spatial::{Pair, V3, cross, dot, mat_t_vec, mat_vec, numeric_v, scale, vadd};
use super::tree::Placement;

/// Gravity torques g(q) without a full recursion: gravity rotated down into each body frame, and
/// each subtree's mass and first moment gathered up into its joint frame; τᵢ = zᵢ·(hᵢ × aᵢ)
/// (revolute) or zᵢ·(mᵢ aᵢ) (prismatic), with a = −g the base acceleration that stands for
/// gravity. Only 4 numbers per body move up, against 6 of force and 10 of inertia.
pub fn gravity_torques<A: Alg>(a: &mut A, m: &SymModel, place: &[Placement<A::S>]) -> Vec<A::S> {
    gravity_torques_from(a, m, place, None).0
}

/// [`gravity_torques`] on a floating base whose frame accelerates by `root` (−Rᵀg, in the base
/// frame); also returns the base rows, the weight wrench (m·a, h × a with the whole robot's mass
/// and first moment about the base origin). `None`: a fixed base, accelerating by −g.
pub fn gravity_torques_from<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    root: Option<&V3<A::S>>,
) -> (Vec<A::S>, Option<Pair<A::S>>) {
    let n = m.dofs.len();
    let mut acc: Vec<V3<A::S>> = Vec::with_capacity(n);
    for (i, dof) in m.dofs.iter().enumerate() {
        let above = match (dof.parent, root) {
            (Some(parent), _) => acc[parent].clone(),
            (None, Some(r)) => r.clone(),
            (None, None) => m.gravity.map(|x| a.gravity(-x)),
        };
        acc.push(mat_t_vec(a, &place[i].r, &above));
    }
    let mut mass: Vec<A::S> = (0..n).map(|i| a.lift(&m.bodies[i][0])).collect();
    let mut moment: Vec<V3<A::S>> = (0..n)
        .map(|i| std::array::from_fn(|k| a.lift(&m.bodies[i][1 + k])))
        .collect();
    let mut base = root.map(|_| {
        let body = &m.base_body;
        let h: V3<A::S> = std::array::from_fn(|k| a.lift(&body[1 + k]));
        (a.lift(&body[0]), h)
    });
    for i in (0..n).rev() {
        if m.dofs[i].parent.is_none() && base.is_none() {
            continue;
        }
        let mut h = moment[i].clone();
        for (r, p) in [&place[i].motion, &place[i].fixed] {
            let rotated = mat_vec(a, r, &h);
            let shift = scale(a, &mass[i], p);
            h = vadd(a, &rotated, &shift);
        }
        let mass_i = mass[i].clone();
        let (mass_parent, moment_parent) = match (m.dofs[i].parent, base.as_mut()) {
            (Some(parent), _) => (&mut mass[parent], &mut moment[parent]),
            (None, Some((m_b, h_b))) => (m_b, h_b),
            (None, None) => continue,
        };
        *moment_parent = vadd(a, moment_parent, &h);
        *mass_parent = a.add(mass_parent, &mass_i);
    }
    let mut has_child = vec![false; n];
    for dof in &m.dofs {
        if let Some(p) = dof.parent {
            has_child[p] = true;
        }
    }
    let per_body = (0..n)
        .map(|i| {
            let dof = &m.dofs[i];
            let z = numeric_v(a, dof.axis);
            if dof.prismatic {
                let f = scale(a, &mass[i], &acc[i]);
                dot(a, &z, &f)
            } else if let (Some(parent), false) = (dof.parent, has_child[i]) {
                // A leaf needs its gravity vector only here, and u·(h × Rotᵀ·b) = u·(Rot·h × b)
                // for a rotation about the axis u (Rot·u = u), with b = R_Fᵀ·a_parent and Rot·h
                // already formed to move h up: the rotation of b into the body is saved.
                let rotated = mat_vec(a, &place[i].motion.0, &moment[i]);
                let b = mat_t_vec(a, &place[i].fixed.0, &acc[parent]);
                let torque = cross(a, &rotated, &b);
                dot(a, &z, &torque)
            } else {
                let torque = cross(a, &moment[i], &acc[i]);
                dot(a, &z, &torque)
            }
        })
        .collect();
    let base_rows = match (base, root) {
        (Some((m_b, h_b)), Some(r)) => Some((scale(a, &m_b, r), cross(a, &h_b, r))),
        _ => None,
    };
    (coupling::project(a, m, per_body), base_rows)
}
