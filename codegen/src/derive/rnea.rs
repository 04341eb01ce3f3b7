//! Newton–Euler recursions and kinematics, generic over the scalar algebra.
//!
//! Body quantities are in body coordinates: angular velocity ω, angular acceleration α, classical
//! linear acceleration of the body origin a. Gravity enters as a base acceleration of −g.

use super::alg::Alg;
use super::{M3, SymModel};

const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
use crate::expr::Var;

pub type V3<S> = [S; 3];
pub type R3<S> = [[S; 3]; 3];
/// A rotation and an origin.
pub type Pose<S> = (R3<S>, V3<S>);
/// Two 3-vectors: (linear, angular) of a motion, or (force, moment) of a wrench.
pub type Pair<S> = (V3<S>, V3<S>);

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
    /// The same pose as two stages, parent ← joint frame at q = 0 ← body: the fixed origin
    /// (a numeric rotation, often a signed permutation, unless an origin angle is a symbol) and the joint motion (a rotation about
    /// the axis, or a shift along it). Transforming in stages keeps each one sparse.
    pub fixed: Pose<S>,
    pub motion: Pose<S>,
}

/// R = R_fixed·Rot(axis, q) by Rodrigues with sin q and cos q as atoms; prismatic joints shift p.
pub fn placements<A: Alg>(a: &mut A, m: &SymModel) -> Vec<Placement<A::S>> {
    m.dofs
        .iter()
        .enumerate()
        .map(|(i, dof)| {
            let fixed = match &dof.r_poly {
                Some(r) => std::array::from_fn(|i| std::array::from_fn(|j| a.lift(&r[i][j]))),
                None => numeric(a, &dof.r),
            };
            let p_fixed: V3<A::S> = std::array::from_fn(|k| a.lift(&dof.p[k]));
            let u = dof.axis;
            if dof.prismatic {
                let q = a.var(Var::Q(dof_u16(i)));
                let axis = numeric_v(a, u);
                let along = mat_vec(a, &fixed, &axis);
                let shift = scale(a, &q, &along);
                let p = vadd(a, &p_fixed, &shift);
                let identity = numeric(a, &IDENTITY);
                let local_shift = scale(a, &q, &axis);
                Placement {
                    r: fixed.clone(),
                    p,
                    fixed: (fixed, p_fixed),
                    motion: (identity, local_shift),
                }
            } else {
                let s = a.var(Var::Sin(dof_u16(i)));
                let c = a.var(Var::Cos(dof_u16(i)));
                // Rodrigues expanded as u·uᵀ + c·(1 − u·uᵀ) + s·[u]×, so that an axis along x, y or
                // z folds to exact zeros and ones instead of c + (1 − c).
                let rot: R3<A::S> = std::array::from_fn(|r| {
                    std::array::from_fn(|col| {
                        let outer = u[r] * u[col];
                        let identity = if r == col { 1.0 } else { 0.0 };
                        let fixed_part = a.constant(outer);
                        let c_coef = a.constant(identity - outer);
                        let c_term = a.mul(&c_coef, &c);
                        let mut value = a.add(&fixed_part, &c_term);
                        if r != col {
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
                let zero = numeric_v(a, [0.0; 3]);
                Placement {
                    r,
                    p: p_fixed.clone(),
                    fixed: (fixed, p_fixed),
                    motion: (rot, zero),
                }
            }
        })
        .collect()
}

/// Velocities and accelerations of every body, in body coordinates.
pub struct Motion<S> {
    pub omega: Vec<V3<S>>,
    pub alpha: Vec<V3<S>>,
    pub acc: Vec<V3<S>>,
    /// The acceleration of each body origin in its parent's coordinates, before the rotation
    /// into the body: acc = Rᵀ·lin (+ the prismatic terms). R·(m·acc) is then m·lin without
    /// forming R·Rᵀ, which the graph cannot see to be the identity.
    pub lin: Vec<V3<S>>,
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
        lin: Vec::with_capacity(n),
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
                    m.gravity.map(|x| a.gravity(-x))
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
        motion.lin.push(lin);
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

impl JointTerms {
    pub const ALL: Self = Self {
        friction: true,
        armature: true,
    };
    pub const NONE: Self = Self {
        friction: false,
        armature: false,
    };
    pub const ARMATURE: Self = Self {
        friction: false,
        armature: true,
    };
    pub const FRICTION: Self = Self {
        friction: true,
        armature: false,
    };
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
    let mut masses: Vec<A::S> = Vec::with_capacity(n);
    let mut mass_in_f: Vec<bool> = Vec::with_capacity(n);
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
        let axh = cross(a, al, &h);
        let wxh = cross(a, w, &h);
        let wxwxh = cross(a, w, &wxh);
        // The force without m·a: that part moves to the parent as m·lin (see `Motion::lin`).
        let mut f = vadd(a, &axh, &wxwxh);
        if m.dofs[i].prismatic || m.dofs[i].parent.is_none() {
            // The prismatic terms of acc are not in lin; without a parent, nothing moves up.
            let ma = scale(a, &mass, acc);
            f = vadd(a, &f, &ma);
            mass_in_f.push(true);
        } else {
            mass_in_f.push(false);
        }
        masses.push(mass);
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
            let mut f_up = mat_vec(a, &pl.r, &force[i]);
            if !mass_in_f[i] {
                let m_lin = scale(a, &masses[i], &motion.lin[i]);
                f_up = vadd(a, &m_lin, &f_up);
            }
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

/// Geometric Jacobian of the tip origin: per dof, (linear, angular) columns in the base frame.
pub fn tip_jacobian<A: Alg>(
    a: &mut A,
    m: &SymModel,
    poses: &[Pose<A::S>],
    tip_origin: &V3<A::S>,
) -> Vec<Pair<A::S>> {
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

fn body_inertia<A: Alg>(a: &mut A, m: &SymModel, i: usize) -> Inertia<A::S> {
    let body = &m.bodies[i];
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

/// The mass matrix D(q) (armature on the diagonal) by the composite-rigid-body algorithm, in
/// body frames; `cols[j][i]` = D(i, j) for i ≤ j (the upper triangle, columns).
///
/// Composite inertias and the column forces move to the parent in two stages (joint motion,
/// then the fixed origin), so that a rotation about a coordinate axis followed by a quarter-turn
/// origin never forms the products that would come back as sin² + cos².
pub fn crba<A: Alg>(a: &mut A, m: &SymModel, place: &[Placement<A::S>]) -> Vec<Vec<A::S>> {
    let n = m.dofs.len();
    let mut composite: Vec<Inertia<A::S>> = (0..n).map(|i| body_inertia(a, m, i)).collect();
    for i in (0..n).rev() {
        if let Some(parent) = m.dofs[i].parent {
            let in_joint = move_inertia(a, &composite[i], &place[i].motion);
            let in_parent = move_inertia(a, &in_joint, &place[i].fixed);
            composite[parent] = add_inertia(a, &composite[parent], &in_parent);
        }
    }
    let mut cols: Vec<Vec<A::S>> = (0..n).map(|_| Vec::new()).collect();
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
            let Some(parent) = b.parent else { break };
            let in_joint = move_force(a, &force, &place[body].motion);
            force = move_force(a, &in_joint, &place[body].fixed);
            body = parent;
        }
        cols[j] = column;
    }
    cols
}

/// Gravity torques g(q) without a full recursion: gravity rotated down into each body frame, and
/// each subtree's mass and first moment gathered up into its joint frame; τᵢ = zᵢ·(hᵢ × aᵢ)
/// (revolute) or zᵢ·(mᵢ aᵢ) (prismatic), with a = −g the base acceleration that stands for
/// gravity. Only 4 numbers per body move up, against 6 of force and 10 of inertia.
pub fn gravity_torques<A: Alg>(a: &mut A, m: &SymModel, place: &[Placement<A::S>]) -> Vec<A::S> {
    let n = m.dofs.len();
    let mut acc: Vec<V3<A::S>> = Vec::with_capacity(n);
    for (i, dof) in m.dofs.iter().enumerate() {
        let above = match dof.parent {
            Some(parent) => acc[parent].clone(),
            None => m.gravity.map(|x| a.gravity(-x)),
        };
        acc.push(mat_t_vec(a, &place[i].r, &above));
    }
    let mut mass: Vec<A::S> = (0..n).map(|i| a.lift(&m.bodies[i][0])).collect();
    let mut moment: Vec<V3<A::S>> = (0..n)
        .map(|i| std::array::from_fn(|k| a.lift(&m.bodies[i][1 + k])))
        .collect();
    for i in (0..n).rev() {
        if let Some(parent) = m.dofs[i].parent {
            let mut h = moment[i].clone();
            for (r, p) in [&place[i].motion, &place[i].fixed] {
                let rotated = mat_vec(a, r, &h);
                let shift = scale(a, &mass[i], p);
                h = vadd(a, &rotated, &shift);
            }
            moment[parent] = vadd(a, &moment[parent], &h);
            mass[parent] = a.add(&mass[parent], &mass[i]);
        }
    }
    let mut has_child = vec![false; n];
    for dof in &m.dofs {
        if let Some(p) = dof.parent {
            has_child[p] = true;
        }
    }
    (0..n)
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
        .collect()
}
