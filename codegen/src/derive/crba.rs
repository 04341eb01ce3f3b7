//! The mass matrix by the composite-rigid-body algorithm in body frames, generic over the scalar
//! algebra.

use super::SymModel;
use super::alg::Alg;
use super::coupling;
use super::spatial::{Pair, Pose, R3, V3, cross, dot, mat_mul, mat_vec, numeric_v, scale, vadd};
use super::tree::Placement;

/// Standard parameters of a rigid body: mass, first moment h = m·c, inertia about the origin.
#[derive(Clone)]
struct Inertia<S> {
    mass: S,
    h: V3<S>,
    i: R3<S>,
}

fn add_inertia<A: Alg>(a: &mut A, x: &Inertia<A::S>, y: &Inertia<A::S>) -> Inertia<A::S> {
    Inertia {
        mass: a.add(&x.mass, &y.mass),
        h: vadd(a, &x.h, &y.h),
        i: std::array::from_fn(|r| std::array::from_fn(|c| a.add(&x.i[r][c], &y.i[r][c]))),
    }
}

/// The inertia of a body whose frame sits at (r, p) in the new frame, about the new origin:
/// R·I·Rᵀ + m(|p|²1 − p·pᵀ) + 2(p·y)1 − (p·yᵀ + y·pᵀ) with y = R·h.
fn move_inertia<A: Alg>(a: &mut A, x: &Inertia<A::S>, pose: &Pose<A::S>) -> Inertia<A::S> {
    let (r, p) = pose;
    let y = mat_vec(a, r, &x.h);
    let mp = scale(a, &x.mass, p);
    let h = vadd(a, &y, &mp);
    let ri = mat_mul(a, r, &x.i);
    let pp = dot(a, p, p);
    let py = dot(a, p, &y);
    let two = a.constant(2.0);
    let two_py = a.mul(&two, &py);
    let mpp = a.mul(&x.mass, &pp);
    let diagonal = a.add(&mpp, &two_py);
    let mut i: R3<A::S> = std::array::from_fn(|_| std::array::from_fn(|_| a.zero()));
    for row in 0..3 {
        for col in row..3 {
            let mut acc = a.zero();
            for k in 0..3 {
                let t = a.mul(&ri[row][k], &r[col][k]);
                acc = a.add(&acc, &t);
            }
            if row == col {
                acc = a.add(&acc, &diagonal);
            }
            let mpp_rc = a.mul(&mp[row], &p[col]);
            let py_rc = a.mul(&p[row], &y[col]);
            let yp_rc = a.mul(&y[row], &p[col]);
            let off = a.add(&mpp_rc, &py_rc);
            let off = a.add(&off, &yp_rc);
            acc = a.sub(&acc, &off);
            i[row][col] = acc.clone();
            i[col][row] = acc;
        }
    }
    Inertia {
        mass: x.mass.clone(),
        h,
        i,
    }
}

/// A force (f, n about the origin) given in a frame that sits at (r, p), in the new frame.
fn move_force<A: Alg>(a: &mut A, force: &Pair<A::S>, pose: &Pose<A::S>) -> Pair<A::S> {
    let (r, p) = pose;
    let f = mat_vec(a, r, &force.0);
    let n = mat_vec(a, r, &force.1);
    let pxf = cross(a, p, &f);
    (f, vadd(a, &n, &pxf))
}

/// The mass matrix D(q) (armature on the diagonal) by the composite-rigid-body algorithm, in
/// body frames; `cols[j][i]` = D(i, j) for i ≤ j (the upper triangle, columns).
///
/// Composite inertias and the column forces move to the parent in two stages (joint motion,
/// then the fixed origin), so that a rotation about a coordinate axis followed by a quarter-turn
/// origin never forms the products that would come back as sin² + cos².
pub fn crba<A: Alg>(a: &mut A, m: &SymModel, place: &[Placement<A::S>]) -> Vec<Vec<A::S>> {
    let (cols, _) = crba_parts(a, m, place, false);
    coupling::project_upper(a, m, cols)
}

/// The body-level upper triangle and, with `to_root`, what reaches the root: the composite
/// inertia of the whole robot about the root frame (the base body's own included) and, per body
/// column, the force (f, n about the root origin, in the root frame) its unit acceleration needs.
#[allow(clippy::type_complexity)]
fn crba_parts<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    to_root: bool,
) -> (Vec<Vec<A::S>>, Option<(Inertia<A::S>, Vec<[A::S; 6]>)>) {
    let n = m.dofs.len();
    let mut composite: Vec<Inertia<A::S>> = (0..n).map(|i| inertia_of(a, &m.bodies[i])).collect();
    let mut root = to_root.then(|| inertia_of(a, &m.base_body));
    for i in (0..n).rev() {
        let target = match (m.dofs[i].parent, root.as_ref()) {
            (Some(parent), _) => Some(parent),
            (None, Some(_)) => None,
            (None, None) => continue,
        };
        let in_joint = move_inertia(a, &composite[i], &place[i].motion);
        let in_parent = move_inertia(a, &in_joint, &place[i].fixed);
        match target {
            Some(parent) => composite[parent] = add_inertia(a, &composite[parent], &in_parent),
            None => {
                if let Some(r) = root.as_mut() {
                    *r = add_inertia(a, r, &in_parent);
                }
            }
        }
    }
    let mut cols: Vec<Vec<A::S>> = (0..n).map(|_| Vec::new()).collect();
    let mut root_forces: Vec<[A::S; 6]> = Vec::with_capacity(if to_root { n } else { 0 });
    for j in 0..n {
        let dof = &m.dofs[j];
        let axis = numeric_v(a, dof.axis);
        let c = &composite[j];
        // The force that a unit acceleration of joint j needs from the subtree of j.
        let mut force = if dof.prismatic {
            (scale(a, &c.mass, &axis), cross(a, &c.h, &axis))
        } else {
            (cross(a, &axis, &c.h), mat_vec(a, &c.i, &axis))
        };
        let mut column: Vec<A::S> = (0..=j).map(|_| a.zero()).collect();
        let mut body = j;
        loop {
            let b = &m.dofs[body];
            let z = numeric_v(a, b.axis);
            let mut entry = if b.prismatic {
                dot(a, &z, &force.0)
            } else {
                dot(a, &z, &force.1)
            };
            if body == j {
                let armature = a.lift(&b.armature);
                entry = a.add(&entry, &armature);
            }
            column[body] = entry;
            if b.parent.is_none() && !to_root {
                break;
            }
            let in_joint = move_force(a, &force, &place[body].motion);
            force = move_force(a, &in_joint, &place[body].fixed);
            match b.parent {
                Some(parent) => body = parent,
                None => {
                    let ([f0, f1, f2], [n0, n1, n2]) = force;
                    root_forces.push([f0, f1, f2, n0, n1, n2]);
                    break;
                }
            }
        }
        cols[j] = column;
    }
    let root = root.map(|r| (r, root_forces));
    (cols, root)
}

fn inertia_of<A: Alg>(a: &mut A, body: &[crate::expr::Poly; 10]) -> Inertia<A::S> {
    let e: Vec<A::S> = (4..10).map(|k| a.lift(&body[k])).collect();
    Inertia {
        mass: a.lift(&body[0]),
        h: std::array::from_fn(|k| a.lift(&body[1 + k])),
        i: [
            [e[0].clone(), e[1].clone(), e[3].clone()],
            [e[1].clone(), e[2].clone(), e[4].clone()],
            [e[3].clone(), e[4].clone(), e[5].clone()],
        ],
    }
}

/// The mass matrix of a floating base, nv × nv with nv = 6 + n, as full columns (`cols[c][r]`):
/// the base block is the composite inertia of the whole robot in the base frame, linear rows
/// and columns first ([[m·1, −[h]×], [[h]×, I]]); the base–joint block holds, per joint, the
/// base wrench its unit acceleration needs (Gᵀ-projected like the joint block).
pub fn crba_floating<A: Alg>(a: &mut A, m: &SymModel, place: &[Placement<A::S>]) -> Vec<Vec<A::S>> {
    let (cols, root) = crba_parts(a, m, place, true);
    let n = m.n();
    let joints = coupling::project_upper(a, m, cols);
    let (total, forces) = root.unwrap_or_else(|| unreachable!("crba_parts was asked for the root"));
    let forces = coupling::project_columns(a, m, forces);
    let zero = a.zero();
    let h = &total.h;
    let neg = |a: &mut A, x: &A::S| a.neg(x);
    // −[h]× (rows: linear; columns: angular).
    let nh = [
        [zero.clone(), h[2].clone(), neg(a, &h[1])],
        [neg(a, &h[2]), zero.clone(), h[0].clone()],
        [h[1].clone(), neg(a, &h[0]), zero.clone()],
    ];
    let nv = 6 + n;
    let entry = |a: &mut A, r: usize, c: usize| -> A::S {
        let (lo, hi) = if r <= c { (r, c) } else { (c, r) };
        if hi >= 6 {
            if lo >= 6 {
                joints[hi - 6][lo - 6].clone()
            } else {
                forces[hi - 6][lo].clone()
            }
        } else {
            match (lo < 3, hi < 3) {
                (true, true) => {
                    if lo == hi {
                        total.mass.clone()
                    } else {
                        a.zero()
                    }
                }
                (true, false) => nh[lo][hi - 3].clone(),
                _ => total.i[lo - 3][hi - 3].clone(),
            }
        }
    };
    (0..nv)
        .map(|c| (0..nv).map(|r| entry(a, r, c)).collect())
        .collect()
}
