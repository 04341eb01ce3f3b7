//! Kinematics of the tip frame: world poses of the bodies, the tip pose, its geometric Jacobian
//! and J̇q̇, generic over the scalar algebra.

use super::SymModel;
use super::alg::Alg;
use super::coupling;
use super::rnea::{State, forward};
use super::spatial::{Pair, Pose, V3, cross, mat_mul, mat_vec, numeric, numeric_v, vadd};
use super::tree::Placement;

/// World (base) rotation and origin of every body.
pub fn world_poses<A: Alg>(a: &mut A, m: &SymModel, place: &[Placement<A::S>]) -> Vec<Pose<A::S>> {
    let mut poses: Vec<Pose<A::S>> = Vec::with_capacity(m.dofs.len());
    for (i, dof) in m.dofs.iter().enumerate() {
        let pose = match dof.parent {
            Some(pi) => {
                let (rp, op) = poses[pi].clone();
                let r = mat_mul(a, &rp, &place[i].r);
                let d = mat_vec(a, &rp, &place[i].p);
                (r, vadd(a, &op, &d))
            }
            None => (place[i].r.clone(), place[i].p.clone()),
        };
        poses.push(pose);
    }
    poses
}

/// The tip frame's pose in the base frame.
pub fn tip_pose<A: Alg>(a: &mut A, m: &SymModel, poses: &[Pose<A::S>]) -> Pose<A::S> {
    let r_local = numeric(a, &m.tip.r);
    let p_local: V3<A::S> = std::array::from_fn(|k| a.lift(&m.tip.p[k]));
    match m.tip.body {
        Some(b) => {
            let (rb, ob) = poses[b].clone();
            let r = mat_mul(a, &rb, &r_local);
            let d = mat_vec(a, &rb, &p_local);
            (r, vadd(a, &ob, &d))
        }
        None => (r_local, p_local),
    }
}

/// Ancestors of a body (itself included), root first.
pub fn chain(m: &SymModel, body: Option<usize>) -> Vec<usize> {
    let mut out = Vec::new();
    let mut cur = body;
    while let Some(b) = cur {
        out.push(b);
        cur = m.dofs[b].parent;
    }
    out.reverse();
    out
}

/// Geometric Jacobian of the tip origin: per degree of freedom, (linear, angular) columns in the
/// base frame (the bodies' columns through the mimic coupling, J_bodies·G).
pub fn tip_jacobian<A: Alg>(
    a: &mut A,
    m: &SymModel,
    poses: &[Pose<A::S>],
    tip_origin: &V3<A::S>,
) -> Vec<Pair<A::S>> {
    let on_chain = chain(m, m.tip.body);
    let per_body: Vec<Pair<A::S>> = (0..m.dofs.len())
        .map(|j| {
            let zero = [a.zero(), a.zero(), a.zero()];
            if !on_chain.contains(&j) {
                return (zero.clone(), zero);
            }
            let axis = numeric_v(a, m.dofs[j].axis);
            let z = mat_vec(a, &poses[j].0, &axis);
            if m.dofs[j].prismatic {
                (z, zero)
            } else {
                let neg_o = poses[j].1.clone().map(|x| a.neg(&x));
                let r = vadd(a, tip_origin, &neg_o);
                (cross(a, &z, &r), z)
            }
        })
        .collect();
    let stacked: Vec<[A::S; 6]> = per_body
        .into_iter()
        .map(|(l, w)| {
            let [l0, l1, l2] = l;
            let [w0, w1, w2] = w;
            [l0, l1, l2, w0, w1, w2]
        })
        .collect();
    coupling::project_columns(a, m, stacked)
        .into_iter()
        .map(|[l0, l1, l2, w0, w1, w2]| ([l0, l1, l2], [w0, w1, w2]))
        .collect()
}

/// J̇q̇ of the tip origin: linear then angular, in the base frame.
pub fn tip_jacobian_dot_qd<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    poses: &[Pose<A::S>],
    qd: Vec<A::S>,
) -> Pair<A::S> {
    let Some(b) = m.tip.body else {
        let zero = [a.zero(), a.zero(), a.zero()];
        return (zero.clone(), zero);
    };
    let motion = forward(
        a,
        m,
        place,
        &State {
            qd: Some(qd),
            qdd: None,
            gravity: false,
        },
    );
    let p: V3<A::S> = std::array::from_fn(|k| a.lift(&m.tip.p[k]));
    let (w, al, acc) = (&motion.omega[b], &motion.alpha[b], &motion.acc[b]);
    let axp = cross(a, al, &p);
    let wxp = cross(a, w, &p);
    let wxwxp = cross(a, w, &wxp);
    let lin = vadd(a, acc, &axp);
    let lin = vadd(a, &lin, &wxwxp);
    let rb = &poses[b].0;
    (mat_vec(a, rb, &lin), mat_vec(a, rb, al))
}
