//! A floating base in the symbolic recursions: the fixed-base Newton–Euler, CRBA, gravity and
//! kinematics of this module's siblings, run with the root frame moving as the base does.
//!
//! Pinocchio's free-flyer convention, as `numeric::FloatingRobot` evaluates it: q = [base
//! position; quaternion x, y, z, w; joints] (nq = 7 + n), v and v̇ = [base linear, angular in the
//! base frame; joint rates] (nv = 6 + n), τ's first six rows the base wrench (force, moment about
//! the base origin, in the base frame). The base is body 0 with the identity as motion subspace
//! in its own frame: its velocity and acceleration enter the recursions as the root's motion
//! (ω, α and the classical acceleration v̇_lin + ω × v_lin of its origin, gravity as −Rᵀg), and
//! what the joints on the root transmit, plus the base body's own Newton–Euler force, is the base
//! wrench. The rotation matrix is the quaternion's (entries polynomial in x, y, z, w: no sin or
//! cos for the base), so the generated code reads the quaternion as written.
//!
//! Every variable is named by its place in the generated function's argument: the base position
//! and quaternion are `Var::Q(0..7)`, the base velocity `Var::Qd(0..6)` and acceleration
//! `Var::U(0..6)`; the joints follow (`SymModel::q_index`, `SymModel::v_index`).

use super::SymModel;
use super::alg::{Alg, NodeAlg, PolyAlg};
use super::functions::{
    Derived, Function, FunctionId, lambda_from_symbols, lambda_table, monomials, poly_vars,
    regressor, vars,
};
use super::rnea::{self, JointTerms, Root, State};
use super::spatial::{Pair, Pose, R3, V3, cross, mat_mul, mat_t_vec, mat_vec, vadd};
use super::{crba, gravity, kinematics, tree};
use crate::expr::{Graph, NodeId, Poly, Var, opt};
use crate::model::Model;
use crate::spec::{Error, Spec};
use std::collections::{BTreeMap, BTreeSet};

/// The base rotation R (base axes in world coordinates) from the unit quaternion (x, y, z, w) in
/// q[3..7], as Eigen and Pinocchio form it: R = 1 + 2w[u]× + 2[u]×² with u = (x, y, z).
pub fn base_rotation<A: Alg>(a: &mut A) -> R3<A::S> {
    let [x, y, z, w] = [3u16, 4, 5, 6].map(|k| a.var(Var::Q(k)));
    let two = a.constant(2.0);
    let one = a.constant(1.0);
    let mut prod = |p: &A::S, q: &A::S| {
        let pq = a.mul(p, q);
        a.mul(&two, &pq)
    };
    let (xx, yy, zz) = (prod(&x, &x), prod(&y, &y), prod(&z, &z));
    let (xy, xz, yz) = (prod(&x, &y), prod(&x, &z), prod(&y, &z));
    let (xw, yw, zw) = (prod(&x, &w), prod(&y, &w), prod(&z, &w));
    let diag = |a: &mut A, p: &A::S, q: &A::S| {
        let s = a.add(p, q);
        a.sub(&one, &s)
    };
    [
        [diag(a, &yy, &zz), a.sub(&xy, &zw), a.add(&xz, &yw)],
        [a.add(&xy, &zw), diag(a, &xx, &zz), a.sub(&yz, &xw)],
        [a.sub(&xz, &yw), a.add(&yz, &xw), diag(a, &xx, &yy)],
    ]
}

/// −Rᵀg: the acceleration that stands for gravity, in the base frame (through `Alg::gravity`, so
/// the dual algebras carry it where the fixed base's −g goes).
fn gravity_in_base<A: Alg>(a: &mut A, m: &SymModel, r: &R3<A::S>) -> V3<A::S> {
    let g = m.gravity.map(|x| a.gravity(-x));
    mat_t_vec(a, r, &g)
}

fn split<S: Clone>(x: &[S]) -> (V3<S>, V3<S>) {
    (
        std::array::from_fn(|k| x[k].clone()),
        std::array::from_fn(|k| x[3 + k].clone()),
    )
}

/// The base's motion from its velocity v[0..6] and acceleration v̇[0..6] (each `None` = zero),
/// −Rᵀg included when `gravity`.
pub fn root<A: Alg>(
    a: &mut A,
    m: &SymModel,
    v: Option<&[A::S]>,
    vd: Option<&[A::S]>,
    gravity: bool,
) -> Root<A::S> {
    let z3 = |a: &mut A| -> V3<A::S> { [a.zero(), a.zero(), a.zero()] };
    let (lin_v, omega) = match v {
        Some(v) => split(v),
        None => (z3(a), z3(a)),
    };
    let (lin_a, alpha) = match vd {
        Some(x) => split(x),
        None => (z3(a), z3(a)),
    };
    let mut acc = lin_a;
    if v.is_some() {
        let wxv = cross(a, &omega, &lin_v);
        acc = vadd(a, &acc, &wxv);
    }
    if gravity {
        let r = base_rotation(a);
        let g = gravity_in_base(a, m, &r);
        acc = vadd(a, &acc, &g);
    }
    Root { omega, alpha, acc }
}

/// τ on a floating base, nv entries: the base wrench, then the joint torques.
pub fn inverse_dynamics<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[tree::Placement<A::S>],
    v: Option<&[A::S]>,
    vd: Option<&[A::S]>,
    gravity: bool,
    terms: JointTerms,
) -> Vec<A::S> {
    let base = root(a, m, v, vd, gravity);
    let state = State {
        qd: v.map(|v| v[6..].to_vec()),
        qdd: vd.map(|x| x[6..].to_vec()),
        gravity,
    };
    let (tau, wrench) = rnea::rnea_from(a, m, place, &state, terms, Some(&base));
    stack(wrench, tau, a)
}

fn stack<A: Alg>(wrench: Option<Pair<A::S>>, joints: Vec<A::S>, a: &mut A) -> Vec<A::S> {
    let (f, n) = wrench.unwrap_or_else(|| {
        let z = [a.zero(), a.zero(), a.zero()];
        (z.clone(), z)
    });
    f.into_iter().chain(n).chain(joints).collect()
}

/// g(q) on a floating base: the weight wrench of the whole robot in the base frame, then the
/// joints' gravity torques (the subtree gathering of `gravity::gravity_torques`).
pub fn gravity_vector<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[tree::Placement<A::S>],
) -> Vec<A::S> {
    let r = base_rotation(a);
    let g = gravity_in_base(a, m, &r);
    let (tau, wrench) = gravity::gravity_torques_from(a, m, place, Some(&g));
    stack(wrench, tau, a)
}

/// The tip frame's world pose: the base pose composed with the tip's pose in the base frame.
fn tip_world_pose<A: Alg>(a: &mut A, m: &SymModel, poses: &[Pose<A::S>]) -> (R3<A::S>, Pose<A::S>) {
    let (r_t, o_t) = kinematics::tip_pose(a, m, poses);
    let r_b = base_rotation(a);
    let p_b: V3<A::S> = [0u16, 1, 2].map(|k| a.var(Var::Q(k)));
    let r = mat_mul(a, &r_b, &r_t);
    let d = mat_vec(a, &r_b, &o_t);
    (r_b, (r, vadd(a, &p_b, &d)))
}

/// The tip's 6 × nv Jacobian (world-aligned, at the tip origin, linear rows first) from
/// v = [base linear; base angular (base frame); joint rates], as columns.
fn tip_jacobian<A: Alg>(
    a: &mut A,
    m: &SymModel,
    poses: &[Pose<A::S>],
    r_b: &R3<A::S>,
) -> Vec<[A::S; 6]> {
    let (_, o) = kinematics::tip_pose(a, m, poses);
    let joints = kinematics::tip_jacobian(a, m, poses, &o);
    let unit = |a: &mut A, k: usize| -> V3<A::S> {
        std::array::from_fn(|i| a.constant(if i == k { 1.0 } else { 0.0 }))
    };
    let mut in_base: Vec<Pair<A::S>> = Vec::with_capacity(6 + joints.len());
    for k in 0..3 {
        let e = unit(a, k);
        let z = [a.zero(), a.zero(), a.zero()];
        in_base.push((e, z));
    }
    for k in 0..3 {
        // A base rotation about e_k moves the tip origin o by e_k × o.
        let e = unit(a, k);
        in_base.push((cross(a, &e, &o), e));
    }
    in_base.extend(joints);
    in_base
        .iter()
        .map(|(lin, ang)| {
            let [l0, l1, l2] = mat_vec(a, r_b, lin);
            let [w0, w1, w2] = mat_vec(a, r_b, ang);
            [l0, l1, l2, w0, w1, w2]
        })
        .collect()
}

/// J̇·v of the tip at v̇ = 0: the tip origin's classical acceleration and the tip's angular
/// acceleration, in world coordinates, with the base moving at v and the joints at their rates.
fn tip_jacobian_dot_v<A: Alg>(
    a: &mut A,
    m: &SymModel,
    place: &[tree::Placement<A::S>],
    poses: &[Pose<A::S>],
    r_b: &R3<A::S>,
    v: &[A::S],
) -> Vec<A::S> {
    let base = root(a, m, Some(v), None, false);
    let motion = rnea::forward_from(
        a,
        m,
        place,
        &State {
            qd: Some(v[6..].to_vec()),
            qdd: None,
            gravity: false,
        },
        Some(&base),
    );
    let p: V3<A::S> = std::array::from_fn(|k| a.lift(&m.tip.p[k]));
    let (w, al, acc, rot) = match m.tip.body {
        Some(b) => (
            motion.omega[b].clone(),
            motion.alpha[b].clone(),
            motion.acc[b].clone(),
            Some(poses[b].0.clone()),
        ),
        None => (base.omega, base.alpha, base.acc, None),
    };
    let axp = cross(a, &al, &p);
    let wxp = cross(a, &w, &p);
    let wxwxp = cross(a, &w, &wxp);
    let lin = vadd(a, &acc, &axp);
    let mut lin = vadd(a, &lin, &wxwxp);
    let mut ang = al;
    if let Some(r) = rot {
        lin = mat_vec(a, &r, &lin);
        ang = mat_vec(a, &r, &ang);
    }
    let lin = mat_vec(a, r_b, &lin);
    let ang = mat_vec(a, r_b, &ang);
    lin.into_iter().chain(ang).collect()
}

/// Every function of a floating-base model (`dynreg::FloatingBase`), each optimized.
pub fn derive_floating(model: &Model, spec: &Spec) -> Result<Derived, Error> {
    if spec.base_parameters {
        return Err(Error::new(format!(
            "{}: field `base_parameters`: base parameters of a floating-base model are not \
             generated yet; remove `base_parameters = true` (the full regressor, base rows \
             included, is generated)",
            spec.spec_path.display()
        )));
    }
    let mut g = Graph::new();
    let sm = SymModel::new(model, spec, &mut g)?;
    let n = sm.n();
    let nv = 6 + n;
    let nominal_symbols = spec.nominal_symbols();
    let direct = !sm.symbolic_geometry;

    let v_p = poly_vars(&mut g, nv, Var::Qd);
    let a_p = poly_vars(&mut g, nv, Var::U);
    let (tau_full, m_poly, cor_poly, grav_poly) = {
        let mut a = PolyAlg { g: &mut g };
        let place = tree::placements(&mut a, &sm);
        let full = inverse_dynamics(
            &mut a,
            &sm,
            &place,
            Some(&v_p),
            Some(&a_p),
            true,
            JointTerms::ALL,
        );
        let m_poly = crba::crba_floating(&mut a, &sm, &place);
        let (cor, grav) = if direct {
            (Vec::new(), Vec::new())
        } else {
            let cor = inverse_dynamics(
                &mut a,
                &sm,
                &place,
                Some(&v_p),
                None,
                false,
                JointTerms::FRICTION,
            );
            let grav = inverse_dynamics(&mut a, &sm, &place, None, None, true, JointTerms::NONE);
            (cor, grav)
        };
        (full, m_poly, cor, grav)
    };
    let mut set = BTreeSet::new();
    monomials(&mut set, &tau_full);
    for col in &m_poly {
        monomials(&mut set, col);
    }
    let table = lambda_table(spec, set)?;
    let (lambda, index) = (&table.lambda, &table.index);
    let p = lambda.len();

    let mut functions = Vec::new();
    let mut push = |id: FunctionId, rows: usize, cols: usize, outputs: Vec<NodeId>| {
        debug_assert_eq!(outputs.len(), rows * cols);
        functions.push(Function {
            id,
            rows,
            cols,
            outputs,
        });
    };
    let v_n = vars(&mut g, nv, Var::Qd);
    let a_n = vars(&mut g, nv, Var::U);
    {
        let mut a = NodeAlg {
            g: &mut g,
            lambda: index,
            nominal: &nominal_symbols,
        };
        let contract = |a: &mut NodeAlg<'_>, polys: &[Poly]| -> Vec<NodeId> {
            polys.iter().map(|x| a.contract(x)).collect()
        };
        if direct {
            let place = tree::placements(&mut a, &sm);
            let tau = inverse_dynamics(
                &mut a,
                &sm,
                &place,
                Some(&v_n),
                Some(&a_n),
                true,
                JointTerms::ALL,
            );
            push(FunctionId::InverseDynamics, nv, 1, tau);
            let mm = crba::crba_floating(&mut a, &sm, &place).concat();
            push(FunctionId::MassMatrix, nv, nv, mm);
            let cor = inverse_dynamics(
                &mut a,
                &sm,
                &place,
                Some(&v_n),
                None,
                false,
                JointTerms::FRICTION,
            );
            push(FunctionId::CoriolisAndFriction, nv, 1, cor);
            let grav = gravity_vector(&mut a, &sm, &place);
            push(FunctionId::Gravity, nv, 1, grav);
        } else {
            let tau = contract(&mut a, &tau_full);
            push(FunctionId::InverseDynamics, nv, 1, tau);
            let mm = m_poly.iter().flat_map(|c| contract(&mut a, c)).collect();
            push(FunctionId::MassMatrix, nv, nv, mm);
            let cor = contract(&mut a, &cor_poly);
            push(FunctionId::CoriolisAndFriction, nv, 1, cor);
            let grav = contract(&mut a, &grav_poly);
            push(FunctionId::Gravity, nv, 1, grav);
        }
    }
    let reg = regressor(&mut g, &tau_full, lambda);
    push(FunctionId::Regressor, nv, p, reg);
    let kn = super::functions::known(&mut g, &tau_full);
    push(FunctionId::Known, nv, 1, kn);

    // Kinematics at the nominal geometry.
    {
        let empty = BTreeMap::new();
        let mut a = NodeAlg {
            g: &mut g,
            lambda: &empty,
            nominal: &nominal_symbols,
        };
        let place = tree::placements(&mut a, &sm);
        let poses = kinematics::world_poses(&mut a, &sm, &place);
        let (r_b, (r, o)) = tip_world_pose(&mut a, &sm, &poses);
        let mut pose: Vec<NodeId> = (0..3)
            .flat_map(|c| (0..3).map(move |row| (row, c)))
            .map(|(row, c)| r[row][c])
            .collect();
        pose.extend(o);
        push(FunctionId::TipPose, 12, 1, pose);
        let jac = tip_jacobian(&mut a, &sm, &poses, &r_b).concat();
        push(FunctionId::TipJacobian, 6, nv, jac);
        let jd = tip_jacobian_dot_v(&mut a, &sm, &place, &poses, &r_b, &v_n);
        push(FunctionId::TipJacobianDotQd, 6, 1, jd);
    }
    let from_symbols = lambda_from_symbols(&mut g, lambda);
    push(FunctionId::LambdaFromSymbols, p, 1, from_symbols);
    for f in &mut functions {
        f.outputs = opt::optimize(&mut g, &f.outputs);
    }
    Ok(Derived {
        graph: g,
        joint_names: sm
            .coordinates
            .iter()
            .map(|&b| sm.dofs[b].name.clone())
            .collect(),
        symbol_names: table.symbol_names,
        symbol_nominal: nominal_symbols,
        lambda: table.lambda,
        param_names: table.param_names,
        param_kinds: table.param_kinds,
        nominal: table.nominal,
        gravity: spec.gravity,
        direct,
        functions,
        base: None,
        floating: true,
    })
}
