//! Newton–Euler recursions, generic over the scalar algebra.
//!
//! Body quantities are in body coordinates: angular velocity ω, angular acceleration α, classical
//! linear acceleration of the body origin a. Gravity enters as a base acceleration of −g.

use super::SymModel;
use super::alg::Alg;
use super::coupling;
use super::spatial::{Pair, R3, V3, cross, dot, mat_t_vec, mat_vec, numeric_v, scale, vadd};
use super::tree::Placement;
use crate::expr::Var;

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

/// The motion of a floating base in its own frame, what the bodies on the root move with:
/// angular velocity ω, angular acceleration α and the classical linear acceleration of the base
/// origin (the fictitious −Rᵀg of gravity included when the state has gravity).
#[derive(Clone)]
pub struct Root<S> {
    pub omega: V3<S>,
    pub alpha: V3<S>,
    pub acc: V3<S>,
}

pub fn forward<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    state: &State<A::S>,
) -> Motion<A::S> {
    forward_from(a, m, place, state, None)
}

/// [`forward`] with the root moving as `root` (a floating base); `None` for a root fixed in the
/// world, accelerating by −g when the state has gravity.
pub fn forward_from<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    state: &State<A::S>,
    root: Option<&Root<A::S>>,
) -> Motion<A::S> {
    let n = m.dofs.len();
    let mut motion = Motion {
        omega: Vec::with_capacity(n),
        alpha: Vec::with_capacity(n),
        acc: Vec::with_capacity(n),
        lin: Vec::with_capacity(n),
    };
    for (i, dof) in m.dofs.iter().enumerate() {
        let (w_p, al_p, acc_p) = match (dof.parent, root) {
            (Some(pi), _) => (
                motion.omega[pi].clone(),
                motion.alpha[pi].clone(),
                motion.acc[pi].clone(),
            ),
            (None, Some(r)) => (r.omega.clone(), r.alpha.clone(), r.acc.clone()),
            (None, None) => {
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
        let qd = state.qd.as_ref().map(|v| coupling::body_rate(a, m, i, v));
        let qdd = state.qdd.as_ref().map(|v| coupling::body_rate(a, m, i, v));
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

/// Inverse dynamics τ for the given state, by the recursive Newton–Euler algorithm: rates and
/// accelerations per degree of freedom in, τ per degree of freedom out (Gᵀ of the bodies').
pub fn rnea<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    state: &State<A::S>,
    terms: JointTerms,
) -> Vec<A::S> {
    rnea_from(a, m, place, state, terms, None).0
}

/// A body's standard parameters [m, m·c, I] lifted into the algebra: m, the first moment m·c
/// and the symmetric rotational inertia about the body origin.
fn lift_body<A: Alg>(a: &mut A, body: &[crate::expr::Poly; 10]) -> (A::S, V3<A::S>, R3<A::S>) {
    let mass = a.lift(&body[0]);
    let h: V3<A::S> = std::array::from_fn(|k| a.lift(&body[1 + k]));
    let e: Vec<A::S> = (4..10).map(|k| a.lift(&body[k])).collect();
    let inertia: R3<A::S> = [
        [e[0].clone(), e[1].clone(), e[3].clone()],
        [e[1].clone(), e[2].clone(), e[4].clone()],
        [e[3].clone(), e[4].clone(), e[5].clone()],
    ];
    (mass, h, inertia)
}

/// The Newton–Euler force (f, n about the origin) a body with standard parameters `body` needs
/// for angular velocity ω, angular acceleration α and classical origin acceleration `acc`, all in
/// its frame: f = m·acc + α × h + ω × (ω × h), n = I·α + ω × I·ω + h × acc.
pub fn body_wrench<A: Alg>(
    a: &mut A,
    body: &[crate::expr::Poly; 10],
    w: &V3<A::S>,
    al: &V3<A::S>,
    acc: &V3<A::S>,
) -> Pair<A::S> {
    let (mass, h, inertia) = lift_body(a, body);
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
    (f, vadd(a, &nn, &hxa))
}

/// [`rnea`] with the root moving as `root`: also returns, for a floating base, the wrench the
/// world applies to the base (force, moment about its origin, in its frame): the base body's
/// own Newton–Euler force plus what every joint on the root transmits.
pub fn rnea_from<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[Placement<A::S>],
    state: &State<A::S>,
    terms: JointTerms,
    root: Option<&Root<A::S>>,
) -> (Vec<A::S>, Option<Pair<A::S>>) {
    let motion = forward_from(a, m, place, state, root);
    let mut on_root = root.map(|r| body_wrench(a, &m.base_body, &r.omega, &r.alpha, &r.acc));
    let n = m.dofs.len();
    let mut force: Vec<V3<A::S>> = Vec::with_capacity(n);
    let mut torque: Vec<V3<A::S>> = Vec::with_capacity(n);
    let mut masses: Vec<A::S> = Vec::with_capacity(n);
    let mut mass_in_f: Vec<bool> = Vec::with_capacity(n);
    for i in 0..n {
        let body = &m.bodies[i];
        let (mass, h, inertia) = lift_body(a, body);
        let (w, al, acc) = (&motion.omega[i], &motion.alpha[i], &motion.acc[i]);
        let axh = cross(a, al, &h);
        let wxh = cross(a, w, &h);
        let wxwxh = cross(a, w, &wxh);
        // The force without m·a: that part moves to the parent as m·lin (see `Motion::lin`).
        let mut f = vadd(a, &axh, &wxwxh);
        if m.dofs[i].prismatic || (m.dofs[i].parent.is_none() && root.is_none()) {
            // The prismatic terms of acc are not in lin; without a parent (on a fixed base),
            // nothing moves up.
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
        // A mimic joint has no friction or armature of its own (see `Dof::coupling`).
        let own = m.coordinates[dof.coupling.dof] == i;
        let d = m.v_index(dof.coupling.dof);
        if terms.friction && own {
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
            && own
            && let Some(qdd) = &state.qdd
        {
            let ja = a.lift(&dof.armature);
            let r = a.mul(&ja, &qdd[dof.coupling.dof]);
            t = a.add(&t, &r);
        }
        tau[i] = t;
        if dof.parent.is_none() && on_root.is_none() {
            continue;
        }
        let pl = &place[i];
        let mut f_up = mat_vec(a, &pl.r, &force[i]);
        if !mass_in_f[i] {
            let m_lin = scale(a, &masses[i], &motion.lin[i]);
            f_up = vadd(a, &m_lin, &f_up);
        }
        let n_up = mat_vec(a, &pl.r, &torque[i]);
        let pxf = cross(a, &pl.p, &f_up);
        let n_up = vadd(a, &n_up, &pxf);
        let (f_parent, n_parent) = match (dof.parent, on_root.as_mut()) {
            (Some(parent), _) => (&mut force[parent], &mut torque[parent]),
            (None, Some((f, n))) => (f, n),
            (None, None) => continue,
        };
        *f_parent = vadd(a, f_parent, &f_up);
        *n_parent = vadd(a, n_parent, &n_up);
    }
    (coupling::project(a, m, tau), on_root)
}
