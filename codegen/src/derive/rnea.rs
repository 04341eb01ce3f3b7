//! Newton–Euler recursions and kinematics, generic over the scalar algebra.
//!
//! Body quantities are in body coordinates: angular velocity ω, angular acceleration α, classical
//! linear acceleration of the body origin a. Gravity enters as a base acceleration of −g.

use super::alg::Alg;
use super::{M3, SymModel};
use crate::expr::Var;

pub type V3<S> = [S; 3];
pub type R3<S> = [[S; 3]; 3];

fn dof_u16(i: usize) -> u16 {
    u16::try_from(i).unwrap_or(u16::MAX)
}

pub fn vadd<A: Alg>(a: &mut A, x: &V3<A::S>, y: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| a.add(&x[i], &y[i]))
}

pub fn cross<A: Alg>(a: &mut A, x: &V3<A::S>, y: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let p = a.mul(&x[j], &y[k]);
        let q = a.mul(&x[k], &y[j]);
        a.sub(&p, &q)
    })
}

pub fn dot<A: Alg>(a: &mut A, x: &V3<A::S>, y: &V3<A::S>) -> A::S {
    let mut acc = a.zero();
    for i in 0..3 {
        let p = a.mul(&x[i], &y[i]);
        acc = a.add(&acc, &p);
    }
    acc
}

pub fn scale<A: Alg>(a: &mut A, k: &A::S, x: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| a.mul(k, &x[i]))
}

pub fn mat_vec<A: Alg>(a: &mut A, m: &R3<A::S>, x: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| {
        let mut acc = a.zero();
        for k in 0..3 {
            let p = a.mul(&m[i][k], &x[k]);
            acc = a.add(&acc, &p);
        }
        acc
    })
}

pub fn mat_t_vec<A: Alg>(a: &mut A, m: &R3<A::S>, x: &V3<A::S>) -> V3<A::S> {
    std::array::from_fn(|i| {
        let mut acc = a.zero();
        for k in 0..3 {
            let p = a.mul(&m[k][i], &x[k]);
            acc = a.add(&acc, &p);
        }
        acc
    })
}

pub fn mat_mul<A: Alg>(a: &mut A, x: &R3<A::S>, y: &R3<A::S>) -> R3<A::S> {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let mut acc = a.zero();
            for k in 0..3 {
                let p = a.mul(&x[i][k], &y[k][j]);
                acc = a.add(&acc, &p);
            }
            acc
        })
    })
}

fn numeric<A: Alg>(a: &mut A, m: &M3) -> R3<A::S> {
    std::array::from_fn(|i| std::array::from_fn(|j| a.constant(m[i][j])))
}

fn numeric_v<A: Alg>(a: &mut A, v: [f64; 3]) -> V3<A::S> {
    std::array::from_fn(|i| a.constant(v[i]))
}

/// Pose of each body in its parent: rotation R (body axes in parent coordinates) and origin p.
pub struct Placement<S> {
    pub r: R3<S>,
    pub p: V3<S>,
}

/// R = R_fixed·Rot(axis, q) by Rodrigues with sin q and cos q as atoms; prismatic joints shift p.
pub fn placements<A: Alg>(a: &mut A, m: &SymModel) -> Vec<Placement<A::S>> {
    m.dofs
        .iter()
        .enumerate()
        .map(|(i, dof)| {
            let fixed = numeric(a, &dof.r);
            let p_fixed: V3<A::S> = std::array::from_fn(|k| a.lift(&dof.p[k]));
            let u = dof.axis;
            if dof.prismatic {
                let q = a.var(Var::Q(dof_u16(i)));
                let axis = numeric_v(a, u);
                let along = mat_vec(a, &fixed, &axis);
                let shift = scale(a, &q, &along);
                let p = vadd(a, &p_fixed, &shift);
                Placement { r: fixed, p }
            } else {
                let s = a.var(Var::Sin(dof_u16(i)));
                let c = a.var(Var::Cos(dof_u16(i)));
                let one = a.constant(1.0);
                let one_minus_c = a.sub(&one, &c);
                let rot: R3<A::S> = std::array::from_fn(|r| {
                    std::array::from_fn(|col| {
                        let outer = a.constant(u[r] * u[col]);
                        let mut value = a.mul(&outer, &one_minus_c);
                        if r == col {
                            value = a.add(&value, &c);
                        } else {
                            // [u]× entry (r, col): −ε(r, col, k) u_k.
                            let k = 3 - r - col;
                            let sign = if (col + 3 - r) % 3 == 1 { -1.0 } else { 1.0 };
                            let coef = a.constant(sign * u[k]);
                            let term = a.mul(&coef, &s);
                            value = a.add(&value, &term);
                        }
                        value
                    })
                });
                let r = mat_mul(a, &fixed, &rot);
                Placement { r, p: p_fixed }
            }
        })
        .collect()
}

/// Velocities and accelerations of every body, in body coordinates.
pub struct Motion<S> {
    pub omega: Vec<V3<S>>,
    pub alpha: Vec<V3<S>>,
    pub acc: Vec<V3<S>>,
}

/// What the recursion sees: joint velocities and accelerations (None = zero) and gravity.
pub struct State<S> {
    pub qd: Option<Vec<S>>,
    pub qdd: Option<Vec<S>>,
    pub gravity: bool,
}

pub fn forward<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    state: &State<A::S>,
) -> Motion<A::S> {
    let n = m.dofs.len();
    let mut motion = Motion {
        omega: Vec::with_capacity(n),
        alpha: Vec::with_capacity(n),
        acc: Vec::with_capacity(n),
    };
    for (i, dof) in m.dofs.iter().enumerate() {
        let (w_p, al_p, acc_p) = match dof.parent {
            Some(pi) => (
                motion.omega[pi].clone(),
                motion.alpha[pi].clone(),
                motion.acc[pi].clone(),
            ),
            None => {
                let zero = [a.zero(), a.zero(), a.zero()];
                let acc0 = if state.gravity {
                    numeric_v(a, m.gravity.map(|x| -x))
                } else {
                    zero.clone()
                };
                (zero.clone(), zero, acc0)
            }
        };
        let pl = &place[i];
        let axis = numeric_v(a, dof.axis);
        let qd = state.qd.as_ref().map(|v| v[i].clone());
        let qdd = state.qdd.as_ref().map(|v| v[i].clone());
        let axis_qd = qd.as_ref().map(|x| scale(a, x, &axis));
        let axis_qdd = qdd.as_ref().map(|x| scale(a, x, &axis));

        let mut omega = mat_t_vec(a, &pl.r, &w_p);
        let mut alpha = mat_t_vec(a, &pl.r, &al_p);
        let wxp = cross(a, &w_p, &pl.p);
        let wxwxp = cross(a, &w_p, &wxp);
        let axp = cross(a, &al_p, &pl.p);
        let lin = vadd(a, &acc_p, &axp);
        let lin = vadd(a, &lin, &wxwxp);
        let mut acc = mat_t_vec(a, &pl.r, &lin);
        if dof.prismatic {
            if let Some(aq) = &axis_qd {
                let coriolis = cross(a, &omega, aq);
                let two = a.constant(2.0);
                let coriolis = scale(a, &two, &coriolis);
                acc = vadd(a, &acc, &coriolis);
            }
            if let Some(aqq) = &axis_qdd {
                acc = vadd(a, &acc, aqq);
            }
        } else {
            if let Some(aq) = &axis_qd {
                omega = vadd(a, &omega, aq);
                let wxa = cross(a, &omega, aq);
                alpha = vadd(a, &alpha, &wxa);
            }
            if let Some(aqq) = &axis_qdd {
                alpha = vadd(a, &alpha, aqq);
            }
        }
        motion.omega.push(omega);
        motion.alpha.push(alpha);
        motion.acc.push(acc);
    }
    motion
}

/// Which joint-local terms to add to τ.
#[derive(Clone, Copy)]
pub struct JointTerms {
    /// Viscous and Coulomb friction (needs q̇ and sign q̇).
    pub friction: bool,
    /// Rotor inertia times q̈.
    pub armature: bool,
}

/// Inverse dynamics τ for the given state, by the recursive Newton–Euler algorithm.
pub fn rnea<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    state: &State<A::S>,
    terms: JointTerms,
) -> Vec<A::S> {
    let motion = forward(a, m, place, state);
    let n = m.dofs.len();
    let mut force: Vec<V3<A::S>> = Vec::with_capacity(n);
    let mut torque: Vec<V3<A::S>> = Vec::with_capacity(n);
    for i in 0..n {
        let body = &m.bodies[i];
        let mass = a.lift(&body[0]);
        let h: V3<A::S> = std::array::from_fn(|k| a.lift(&body[1 + k]));
        let e: Vec<A::S> = (4..10).map(|k| a.lift(&body[k])).collect();
        let inertia: R3<A::S> = [
            [e[0].clone(), e[1].clone(), e[3].clone()],
            [e[1].clone(), e[2].clone(), e[4].clone()],
            [e[3].clone(), e[4].clone(), e[5].clone()],
        ];
        let (w, al, acc) = (&motion.omega[i], &motion.alpha[i], &motion.acc[i]);
        let ma = scale(a, &mass, acc);
        let axh = cross(a, al, &h);
        let wxh = cross(a, w, &h);
        let wxwxh = cross(a, w, &wxh);
        let f = vadd(a, &ma, &axh);
        let f = vadd(a, &f, &wxwxh);
        let ia = mat_vec(a, &inertia, al);
        let iw = mat_vec(a, &inertia, w);
        let wxiw = cross(a, w, &iw);
        let hxa = cross(a, &h, acc);
        let nn = vadd(a, &ia, &wxiw);
        let nn = vadd(a, &nn, &hxa);
        force.push(f);
        torque.push(nn);
    }
    let mut tau: Vec<A::S> = (0..n).map(|_| a.zero()).collect();
    for i in (0..n).rev() {
        let dof = &m.dofs[i];
        let axis = numeric_v(a, dof.axis);
        let mut t = if dof.prismatic {
            dot(a, &axis, &force[i])
        } else {
            dot(a, &axis, &torque[i])
        };
        let d = dof_u16(i);
        if terms.friction {
            if state.qd.is_some() {
                let b = a.lift(&dof.viscous);
                let qd = a.var(Var::Qd(d));
                let v = a.mul(&b, &qd);
                t = a.add(&t, &v);
            }
            let fc = a.lift(&dof.coulomb);
            let sg = a.var(Var::SignQd(d));
            let c = a.mul(&fc, &sg);
            t = a.add(&t, &c);
        }
        if terms.armature
            && let Some(qdd) = &state.qdd
        {
            let ja = a.lift(&dof.armature);
            let r = a.mul(&ja, &qdd[i]);
            t = a.add(&t, &r);
        }
        tau[i] = t;
        if let Some(parent) = dof.parent {
            let pl = &place[i];
            let f_up = mat_vec(a, &pl.r, &force[i]);
            let n_up = mat_vec(a, &pl.r, &torque[i]);
            let pxf = cross(a, &pl.p, &f_up);
            let n_up = vadd(a, &n_up, &pxf);
            force[parent] = vadd(a, &force[parent], &f_up);
            torque[parent] = vadd(a, &torque[parent], &n_up);
        }
    }
    tau
}

/// World (base) rotation and origin of every body.
pub fn world_poses<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
) -> Vec<(R3<A::S>, V3<A::S>)> {
    let mut poses: Vec<(R3<A::S>, V3<A::S>)> = Vec::with_capacity(m.dofs.len());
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
pub fn tip_pose<A: Alg>(
    a: &mut A,
    m: &SymModel,
    poses: &[(R3<A::S>, V3<A::S>)],
) -> (R3<A::S>, V3<A::S>) {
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

/// Geometric Jacobian of the tip origin: per dof, (linear, angular) columns in the base frame.
pub fn tip_jacobian<A: Alg>(
    a: &mut A,
    m: &SymModel,
    poses: &[(R3<A::S>, V3<A::S>)],
    tip_origin: &V3<A::S>,
) -> Vec<(V3<A::S>, V3<A::S>)> {
    let on_chain = chain(m, m.tip.body);
    (0..m.dofs.len())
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
        .collect()
}

/// J̇q̇ of the tip origin: linear then angular, in the base frame.
pub fn tip_jacobian_dot_qd<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    poses: &[(R3<A::S>, V3<A::S>)],
    qd: Vec<A::S>,
) -> (V3<A::S>, V3<A::S>) {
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
