//! Every generated function as DAG outputs.

use super::SymModel;
use super::alg::{Alg, NodeAlg, PolyAlg};
use super::christoffel::{christoffel, slotine_li};
use super::rnea::{self, JointTerms, State};
use super::{crba, gravity, kinematics, tree};
use crate::expr::opt;
use crate::expr::poly::monomial_value;
use crate::expr::{Graph, Monomial, NodeId, OpCount, Poly, Var, monomial_name};
use crate::model::Model;
use crate::spec::{Error, Spec};
use dynreg::ParamKind;
use std::collections::{BTreeMap, BTreeSet};

/// A generated function: how derive and emit (and the tests) name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FunctionId {
    /// `inverse_dynamics`.
    InverseDynamics,
    /// `mass_matrix`.
    MassMatrix,
    /// `coriolis_and_friction`.
    CoriolisAndFriction,
    /// `coriolis_matrix`.
    CoriolisMatrix,
    /// `gravity`.
    Gravity,
    /// `friction`.
    Friction,
    /// `regressor_mass_times`.
    RegressorMassTimes,
    /// `regressor_coriolis_and_friction`.
    RegressorCoriolisAndFriction,
    /// `regressor_gravity`.
    RegressorGravity,
    /// `regressor`.
    Regressor,
    /// `known`.
    Known,
    /// `regressor_slotine_li`.
    RegressorSlotineLi,
    /// `known_slotine_li`.
    KnownSlotineLi,
    /// `tip_pose`.
    TipPose,
    /// `tip_jacobian`.
    TipJacobian,
    /// `tip_jacobian_dot_qd`.
    TipJacobianDotQd,
    /// `lambda_from_symbols`.
    LambdaFromSymbols,
    /// `inverse_dynamics_dq` (∂τ/∂q, of `Derivatives`).
    InverseDynamicsDq,
    /// `inverse_dynamics_dqd` (∂τ/∂q̇, of `Derivatives`).
    InverseDynamicsDqd,
    /// `gravity_dq` (∂g/∂q, of `Derivatives`).
    GravityDq,
}

impl FunctionId {
    /// Every function, in the order the generated file lists them.
    pub const ALL: [FunctionId; 20] = [
        FunctionId::InverseDynamics,
        FunctionId::MassMatrix,
        FunctionId::CoriolisAndFriction,
        FunctionId::CoriolisMatrix,
        FunctionId::Gravity,
        FunctionId::Friction,
        FunctionId::RegressorMassTimes,
        FunctionId::RegressorCoriolisAndFriction,
        FunctionId::RegressorGravity,
        FunctionId::Regressor,
        FunctionId::Known,
        FunctionId::RegressorSlotineLi,
        FunctionId::KnownSlotineLi,
        FunctionId::TipPose,
        FunctionId::TipJacobian,
        FunctionId::TipJacobianDotQd,
        FunctionId::LambdaFromSymbols,
        FunctionId::InverseDynamicsDq,
        FunctionId::InverseDynamicsDqd,
        FunctionId::GravityDq,
    ];

    /// The function's name in the generated code (`NAME_f32` for its single-precision twin).
    pub const fn name(self) -> &'static str {
        match self {
            FunctionId::InverseDynamics => "inverse_dynamics",
            FunctionId::MassMatrix => "mass_matrix",
            FunctionId::CoriolisAndFriction => "coriolis_and_friction",
            FunctionId::CoriolisMatrix => "coriolis_matrix",
            FunctionId::Gravity => "gravity",
            FunctionId::Friction => "friction",
            FunctionId::RegressorMassTimes => "regressor_mass_times",
            FunctionId::RegressorCoriolisAndFriction => "regressor_coriolis_and_friction",
            FunctionId::RegressorGravity => "regressor_gravity",
            FunctionId::Regressor => "regressor",
            FunctionId::Known => "known",
            FunctionId::RegressorSlotineLi => "regressor_slotine_li",
            FunctionId::KnownSlotineLi => "known_slotine_li",
            FunctionId::TipPose => "tip_pose",
            FunctionId::TipJacobian => "tip_jacobian",
            FunctionId::TipJacobianDotQd => "tip_jacobian_dot_qd",
            FunctionId::LambdaFromSymbols => "lambda_from_symbols",
            FunctionId::InverseDynamicsDq => "inverse_dynamics_dq",
            FunctionId::InverseDynamicsDqd => "inverse_dynamics_dqd",
            FunctionId::GravityDq => "gravity_dq",
        }
    }

    /// Whether the function belongs to the `Derivatives` trait rather than `Manipulator`.
    pub const fn is_derivative(self) -> bool {
        matches!(
            self,
            FunctionId::InverseDynamicsDq | FunctionId::InverseDynamicsDqd | FunctionId::GravityDq
        )
    }
}

/// One generated function: `rows`×`cols` outputs, column-major.
#[derive(Clone, Debug)]
pub struct Function {
    pub id: FunctionId,
    pub rows: usize,
    pub cols: usize,
    pub outputs: Vec<NodeId>,
}

/// Everything the emitter needs.
#[derive(Debug)]
pub struct Derived {
    pub(crate) graph: Graph,
    pub(crate) joint_names: Vec<String>,
    pub(crate) symbol_names: Vec<String>,
    pub(crate) symbol_nominal: Vec<f64>,
    pub(crate) lambda: Vec<Monomial>,
    pub(crate) param_names: Vec<String>,
    /// What each entry of λ is: its symbol's kind for a lone symbol, otherwise a product.
    pub(crate) param_kinds: Vec<ParamKind>,
    pub(crate) nominal: Vec<f64>,
    pub(crate) gravity: [f64; 3],
    /// Whether the λ-evaluated functions run Newton–Euler on λ directly (otherwise they contract
    /// the regressor with λ, because a joint placement depends on a symbol).
    pub(crate) direct: bool,
    pub(crate) functions: Vec<Function>,
    /// For a base model: how λ (the base parameters) relates to the full λ.
    pub(crate) base: Option<super::BaseParameters>,
    /// A floating-base model (`base = "floating"`): q has 7 + N entries, the velocity and
    /// acceleration 6 + N, and the functions are those of `dynreg::FloatingBase`.
    pub(crate) floating: bool,
}

/// How a variable reads its input value.
enum Read {
    Value,
    Sin,
    Cos,
    Sign,
}

/// The input value a variable reads (0 when absent) and what is taken of it.
fn raw_input(inputs: &Inputs<'_>, var: Var) -> (f64, Read) {
    let get = |v: &[f64], i: u16| v.get(usize::from(i)).copied().unwrap_or(0.0);
    match var {
        Var::Sin(i) => (get(inputs.q, i), Read::Sin),
        Var::Cos(i) => (get(inputs.q, i), Read::Cos),
        Var::Q(i) => (get(inputs.q, i), Read::Value),
        Var::Qd(i) => (get(inputs.qd, i), Read::Value),
        Var::SignQd(i) => (get(inputs.qd, i), Read::Sign),
        Var::U(i) => (get(inputs.u, i), Read::Value),
        Var::QdR(i) => (get(inputs.qd_r, i), Read::Value),
        Var::SignQdR(i) => (get(inputs.qd_r, i), Read::Sign),
        Var::QddR(i) => (get(inputs.qdd_r, i), Read::Value),
        Var::Lambda(i) => (get(inputs.lambda, i), Read::Value),
        Var::Symbol(i) => (get(inputs.symbols, i), Read::Value),
    }
}

/// sign(x) with sign(0) = 0, as the generated friction uses it.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Each coordinate's joint friction, viscous·v + Coulomb·sign(v), at the velocity `v` reads.
fn joint_friction(
    a: &mut PolyAlg<'_>,
    sm: &SymModel,
    v: fn(u16) -> Var,
    sign: fn(u16) -> Var,
) -> Vec<Poly> {
    (0..sm.coordinates.len())
        .map(|i| {
            let dof = &sm.dofs[sm.coordinates[i]];
            let idx = u16::try_from(i).unwrap_or(u16::MAX);
            let velocity = a.var(v(idx));
            let sg = a.var(sign(idx));
            let viscous = a.mul(&dof.viscous, &velocity);
            let coulomb = a.mul(&dof.coulomb, &sg);
            a.add(&viscous, &coulomb)
        })
        .collect()
}

impl Derived {
    /// The function with this id (every id is derived).
    pub fn function(&self, id: FunctionId) -> Option<&Function> {
        self.functions.iter().find(|f| f.id == id)
    }

    /// Names of the entries of λ, as `PARAM_NAMES` lists them.
    pub fn param_names(&self) -> &[String] {
        &self.param_names
    }

    /// λ at the spec's nominal values, as `NOMINAL` lists it.
    pub fn nominal(&self) -> &[f64] {
        &self.nominal
    }

    /// Kinds of the entries of λ, as `PARAM_KINDS` lists them.
    pub fn param_kinds(&self) -> &[ParamKind] {
        &self.param_kinds
    }

    /// Names of the moving joints, as `JOINT_NAMES` lists them.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// For a base model, how its λ relates to the full λ (`None` for a full model).
    pub fn base(&self) -> Option<&super::BaseParameters> {
        self.base.as_ref()
    }

    /// Number of degrees of freedom N.
    pub fn n(&self) -> usize {
        self.joint_names.len()
    }

    /// Number of entries P of λ.
    pub fn p(&self) -> usize {
        self.lambda.len()
    }

    /// Whether this is a floating-base model (the functions of `dynreg::FloatingBase`).
    pub fn floating(&self) -> bool {
        self.floating
    }

    /// Length of the configuration q: N, or 7 + N on a floating base.
    pub fn nq(&self) -> usize {
        self.n() + if self.floating { 7 } else { 0 }
    }

    /// Length of the velocity, acceleration and τ: N, or 6 + N on a floating base.
    pub fn nv(&self) -> usize {
        self.n() + if self.floating { 6 } else { 0 }
    }
}

pub(super) fn vars(g: &mut Graph, n: usize, f: impl Fn(u16) -> Var) -> Vec<NodeId> {
    (0..n)
        .map(|i| g.var(f(u16::try_from(i).unwrap_or(u16::MAX))))
        .collect()
}

pub(super) fn poly_vars(g: &mut Graph, n: usize, f: impl Fn(u16) -> Var) -> Vec<Poly> {
    vars(g, n, f)
        .into_iter()
        .map(|v| Poly::from_node(g, v))
        .collect()
}

/// Mirrors the upper triangle so that D is exactly symmetric. `cols[j][i]` = D(i, j).
pub(super) fn symmetric<T: Clone>(cols: &[Vec<T>]) -> Vec<Vec<T>> {
    let n = cols.len();
    (0..n)
        .map(|j| {
            (0..n)
                .map(|i| {
                    if i <= j {
                        cols[j][i].clone()
                    } else {
                        cols[i][j].clone()
                    }
                })
                .collect()
        })
        .collect()
}

pub(super) fn monomials(into: &mut BTreeSet<Monomial>, polys: &[Poly]) {
    for p in polys {
        for m in p.terms.keys() {
            if !m.is_empty() {
                into.insert(m.clone());
            }
        }
    }
}

/// Regressor columns of a polynomial vector: entry (i, k) is the coefficient of λₖ in polys[i].
pub(super) fn regressor(g: &mut Graph, polys: &[Poly], lambda: &[Monomial]) -> Vec<NodeId> {
    let mut out = Vec::with_capacity(polys.len() * lambda.len());
    for m in lambda {
        for p in polys {
            out.push(match p.terms.get(m) {
                Some(&c) => c,
                None => g.zero(),
            });
        }
    }
    out
}

pub(super) fn known(g: &mut Graph, polys: &[Poly]) -> Vec<NodeId> {
    polys.iter().map(|p| p.constant_part(g)).collect()
}

/// The entries of λ (the distinct monomials of the dynamics, sorted) and what the generated file
/// says about them.
pub(super) struct LambdaTable {
    pub lambda: Vec<Monomial>,
    pub index: BTreeMap<Monomial, usize>,
    pub symbol_names: Vec<String>,
    pub param_names: Vec<String>,
    pub param_kinds: Vec<ParamKind>,
    pub nominal: Vec<f64>,
}

/// λ from the monomials found in the dynamics, plus every declared standard parameter (one that
/// does not enter stays an entry, with a zero regressor column); an error when there is none.
pub(super) fn lambda_table(spec: &Spec, mut set: BTreeSet<Monomial>) -> Result<LambdaTable, Error> {
    for (i, s) in spec.symbols.iter().enumerate() {
        if s.standard {
            set.insert(vec![(u16::try_from(i).unwrap_or(u16::MAX), 1)]);
        }
    }
    let nominal_symbols = spec.nominal_symbols();
    let lambda: Vec<Monomial> = set.into_iter().collect();
    if lambda.is_empty() {
        return Err(Error::new(format!(
            "{}: no uncertain parameter enters the dynamics; declare at least one",
            spec.spec_path.display()
        )));
    }
    let index: BTreeMap<Monomial, usize> = lambda
        .iter()
        .enumerate()
        .map(|(k, m)| (m.clone(), k))
        .collect();
    let symbol_names = spec.symbol_names();
    let param_names: Vec<String> = lambda
        .iter()
        .map(|m| monomial_name(m, &symbol_names))
        .collect();
    let param_kinds: Vec<ParamKind> = lambda
        .iter()
        .map(|m| match m.as_slice() {
            [(s, 1)] => spec.symbols[usize::from(*s)].kind,
            _ => ParamKind::Product,
        })
        .collect();
    let nominal: Vec<f64> = lambda
        .iter()
        .map(|m| monomial_value(m, &nominal_symbols))
        .collect();

    Ok(LambdaTable {
        lambda,
        index,
        symbol_names,
        param_names,
        param_kinds,
        nominal,
    })
}

/// `lambda_from_symbols`: each entry of λ as the product of its symbols.
pub(super) fn lambda_from_symbols(g: &mut Graph, lambda: &[Monomial]) -> Vec<NodeId> {
    lambda
        .iter()
        .map(|m| {
            let mut acc = g.one();
            for &(s, e) in m {
                let v = g.var(Var::Symbol(s));
                for _ in 0..e {
                    acc = g.mul(acc, v);
                }
            }
            acc
        })
        .collect()
}

/// Derives every generated function of a spec over its model, each one optimized (see
/// `expr::opt`); fails when the tree and the spec disagree or no parameter enters the dynamics.
pub fn derive(model: &Model, spec: &Spec) -> Result<Derived, Error> {
    if spec.floating_base {
        return super::floating::derive_floating(model, spec);
    }
    let mut g = Graph::new();
    let sm = SymModel::new(model, spec, &mut g)?;
    let n = sm.n();
    if n == 0 {
        return Err(Error::new(format!(
            "{}: the model has no moving joint",
            model.source
        )));
    }
    let nominal_symbols = spec.nominal_symbols();
    let all = JointTerms::ALL;
    let armature_only = JointTerms::ARMATURE;
    let friction_only = JointTerms::FRICTION;

    // Polynomial (regressor) forms.
    let qd_p = poly_vars(&mut g, n, Var::Qd);
    let u_p = poly_vars(&mut g, n, Var::U);
    let qdr_p = poly_vars(&mut g, n, Var::QdR);
    let qddr_p = poly_vars(&mut g, n, Var::QddR);
    let (tau_full, tau_mass, tau_cor, tau_grav, d_poly, friction_poly, friction_r_poly) = {
        let mut a = PolyAlg { g: &mut g };
        let place = tree::placements(&mut a, &sm);
        let full = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: Some(qd_p.clone()),
                qdd: Some(u_p.clone()),
                gravity: true,
            },
            all,
        );
        let mass = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: None,
                qdd: Some(u_p.clone()),
                gravity: false,
            },
            armature_only,
        );
        let cor = rnea::rnea(
            &mut a,
            &sm,
            &place,
            &State {
                qd: Some(qd_p.clone()),
                qdd: None,
                gravity: false,
            },
            friction_only,
        );
        // A polynomial joint rotation meets its transpose in the gathering recursion, and R·Rᵀ
        // is the identity only modulo sin² + cos² = 1; the Newton–Euler form keeps the gravity
        // regressor the exact gravity part of the full one.
        let grav = if sm.dofs.iter().any(|d| d.r_poly.is_some()) {
            rnea::rnea(
                &mut a,
                &sm,
                &place,
                &State {
                    qd: None,
                    qdd: None,
                    gravity: true,
                },
                JointTerms::NONE,
            )
        } else {
            gravity::gravity_torques(&mut a, &sm, &place)
        };
        let d = symmetric(&crba::crba(&mut a, &sm, &place));
        let friction = joint_friction(&mut a, &sm, Var::Qd, Var::SignQd);
        let friction_r = joint_friction(&mut a, &sm, Var::QdR, Var::SignQdR);
        (full, mass, cor, grav, d, friction, friction_r)
    };
    let direct = !sm.symbolic_geometry;
    // The Christoffel matrix as polynomials is needed only to contract it with λ when the
    // recursion cannot run on λ directly.
    let c_poly = if direct {
        Vec::new()
    } else {
        christoffel(&mut PolyAlg { g: &mut g }, &sm, &qd_p)
    };
    // Slotine–Li: D q̈r + C(q, q̇) q̇r + g (one dual recursion) + F(q̇r). Friction at the
    // reference velocity: the plant's F(q̇) − F(q̇r) then dissipates along s = q̇ − q̇r (F is
    // monotone), and the compensation pushes towards the reference even where the true
    // friction differs from the model's at low speed (where F(q̇) would push along the motion).
    let sl_poly: Vec<Poly> = slotine_li(&mut PolyAlg { g: &mut g }, &sm, &qd_p, &qdr_p, &qddr_p)
        .iter()
        .zip(&friction_r_poly)
        .map(|(base, friction)| base.add(friction, &mut g))
        .collect();

    let mut set = BTreeSet::new();
    monomials(&mut set, &tau_full);
    for col in d_poly.iter().chain(c_poly.iter()) {
        monomials(&mut set, col);
    }
    monomials(&mut set, &sl_poly);
    let LambdaTable {
        lambda,
        index,
        symbol_names,
        param_names,
        param_kinds,
        nominal,
    } = lambda_table(spec, set)?;

    let mut functions = Vec::new();
    let push = |functions: &mut Vec<Function>,
                id: FunctionId,
                rows: usize,
                cols: usize,
                outputs: Vec<NodeId>| {
        debug_assert_eq!(outputs.len(), rows * cols);
        functions.push(Function {
            id,
            rows,
            cols,
            outputs,
        });
    };

    let qd_n = vars(&mut g, n, Var::Qd);
    let u_n = vars(&mut g, n, Var::U);
    {
        let mut a = NodeAlg {
            g: &mut g,
            lambda: &index,
            nominal: &nominal_symbols,
        };
        if direct {
            let place = tree::placements(&mut a, &sm);
            let tau = rnea::rnea(
                &mut a,
                &sm,
                &place,
                &State {
                    qd: Some(qd_n.clone()),
                    qdd: Some(u_n.clone()),
                    gravity: true,
                },
                all,
            );
            push(&mut functions, FunctionId::InverseDynamics, n, 1, tau);
            let cols = crba::crba(&mut a, &sm, &place);
            push(
                &mut functions,
                FunctionId::MassMatrix,
                n,
                n,
                symmetric(&cols).concat(),
            );
            let cor = rnea::rnea(
                &mut a,
                &sm,
                &place,
                &State {
                    qd: Some(qd_n.clone()),
                    qdd: None,
                    gravity: false,
                },
                friction_only,
            );
            push(&mut functions, FunctionId::CoriolisAndFriction, n, 1, cor);
        } else {
            let tau = tau_full.iter().map(|p| a.contract(p)).collect();
            push(&mut functions, FunctionId::InverseDynamics, n, 1, tau);
            let d: Vec<NodeId> = d_poly
                .iter()
                .flat_map(|col| col.iter().map(|p| a.contract(p)).collect::<Vec<_>>())
                .collect();
            push(&mut functions, FunctionId::MassMatrix, n, n, d);
            let cor = tau_cor.iter().map(|p| a.contract(p)).collect();
            push(&mut functions, FunctionId::CoriolisAndFriction, n, 1, cor);
        }
        let cm: Vec<NodeId> = if direct {
            christoffel(&mut a, &sm, &qd_n).concat()
        } else {
            c_poly
                .iter()
                .flat_map(|col| col.iter().map(|p| a.contract(p)).collect::<Vec<_>>())
                .collect()
        };
        push(&mut functions, FunctionId::CoriolisMatrix, n, n, cm);
        let grav = if direct {
            let place = tree::placements(&mut a, &sm);
            gravity::gravity_torques(&mut a, &sm, &place)
        } else {
            tau_grav.iter().map(|p| a.contract(p)).collect()
        };
        push(&mut functions, FunctionId::Gravity, n, 1, grav);
        let fr = friction_poly.iter().map(|p| a.contract(p)).collect();
        push(&mut functions, FunctionId::Friction, n, 1, fr);
    }
    functions.extend(super::derivatives::functions(
        &mut g,
        &sm,
        &index,
        &nominal_symbols,
        direct,
    ));
    let p = lambda.len();
    let reg_mass = regressor(&mut g, &tau_mass, &lambda);
    push(
        &mut functions,
        FunctionId::RegressorMassTimes,
        n,
        p,
        reg_mass,
    );
    let reg_cor = regressor(&mut g, &tau_cor, &lambda);
    push(
        &mut functions,
        FunctionId::RegressorCoriolisAndFriction,
        n,
        p,
        reg_cor,
    );
    let reg_grav = regressor(&mut g, &tau_grav, &lambda);
    push(&mut functions, FunctionId::RegressorGravity, n, p, reg_grav);
    let reg = regressor(&mut g, &tau_full, &lambda);
    push(&mut functions, FunctionId::Regressor, n, p, reg);
    let kn = known(&mut g, &tau_full);
    push(&mut functions, FunctionId::Known, n, 1, kn);
    let reg_sl = regressor(&mut g, &sl_poly, &lambda);
    push(&mut functions, FunctionId::RegressorSlotineLi, n, p, reg_sl);
    let kn_sl = known(&mut g, &sl_poly);
    push(&mut functions, FunctionId::KnownSlotineLi, n, 1, kn_sl);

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
        let (r, o) = kinematics::tip_pose(&mut a, &sm, &poses);
        let mut pose: Vec<NodeId> = (0..3)
            .flat_map(|c| (0..3).map(move |row| (row, c)))
            .map(|(row, c)| r[row][c])
            .collect();
        pose.extend(o);
        push(&mut functions, FunctionId::TipPose, 12, 1, pose);
        let jac = kinematics::tip_jacobian(&mut a, &sm, &poses, &o);
        let mut j_out = Vec::with_capacity(6 * n);
        for (lin, ang) in &jac {
            j_out.extend(lin.iter().copied());
            j_out.extend(ang.iter().copied());
        }
        push(&mut functions, FunctionId::TipJacobian, 6, n, j_out);
        let (lin, ang) = kinematics::tip_jacobian_dot_qd(&mut a, &sm, &place, &poses, qd_n.clone());
        let mut jd: Vec<NodeId> = lin.to_vec();
        jd.extend(ang);
        push(&mut functions, FunctionId::TipJacobianDotQd, 6, 1, jd);
    }

    let from_symbols = lambda_from_symbols(&mut g, &lambda);
    push(
        &mut functions,
        FunctionId::LambdaFromSymbols,
        p,
        1,
        from_symbols,
    );
    // Each function's outputs rewritten with fewer operations (see `expr::opt`).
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
        symbol_names,
        symbol_nominal: nominal_symbols,
        lambda,
        param_names,
        param_kinds,
        nominal,
        gravity: spec.gravity,
        direct,
        functions,
        base: None,
        floating: false,
    })
}

/// Values of the inputs of a generated function (missing ones are zero).
#[derive(Clone, Debug, Default)]
pub struct Inputs<'a> {
    /// Joint positions q (N).
    pub q: &'a [f64],
    /// Joint velocities q̇ (N).
    pub qd: &'a [f64],
    /// Accelerations q̈, or the `u` of the regressors (N).
    pub u: &'a [f64],
    /// Reference velocity q̇r of the Slotine–Li functions (N).
    pub qd_r: &'a [f64],
    /// Reference acceleration q̈r of the Slotine–Li functions (N).
    pub qdd_r: &'a [f64],
    /// Parameters λ (P).
    pub lambda: &'a [f64],
    /// Physical symbols (S), for `lambda_from_symbols`.
    pub symbols: &'a [f64],
}

impl Derived {
    /// Evaluates a function's outputs in f64 straight from the DAG (column-major).
    pub fn eval(&self, id: FunctionId, inputs: &Inputs<'_>) -> Option<Vec<f64>> {
        let f = self.function(id)?;
        let env = |var: Var| {
            let (x, read) = raw_input(inputs, var);
            match read {
                Read::Value => x,
                Read::Sin => x.sin(),
                Read::Cos => x.cos(),
                Read::Sign => sign(x),
            }
        };
        Some(self.graph.eval(&f.outputs, &env))
    }

    /// A function prepared for many evaluations: only the nodes it reaches, in order.
    pub fn compile(&self, id: FunctionId) -> Option<CompiledFunction> {
        let f = self.function(id)?;
        Some(CompiledFunction {
            tape: self.graph.tape(&f.outputs),
        })
    }

    /// Evaluates a function's outputs in f32, as the generated f32 code does: inputs rounded to
    /// f32, sin and cos taken in f32.
    pub fn eval_f32(&self, id: FunctionId, inputs: &Inputs<'_>) -> Option<Vec<f32>> {
        let f = self.function(id)?;
        let env = |var: Var| {
            let (x, read) = raw_input(inputs, var);
            let x = x as f32;
            match read {
                Read::Value => x,
                Read::Sin => x.sin(),
                Read::Cos => x.cos(),
                Read::Sign => sign(f64::from(x)) as f32,
            }
        };
        Some(self.graph.eval_f32(&f.outputs, &env))
    }
}

/// A function of a [`Derived`] ready to evaluate many times ([`Derived::compile`]); the same
/// values as [`Derived::eval`].
#[derive(Clone, Debug)]
pub struct CompiledFunction {
    tape: crate::expr::Tape,
}

impl CompiledFunction {
    /// The outputs in f64 (column-major).
    pub fn eval(&self, inputs: &Inputs<'_>) -> Vec<f64> {
        let env = |var: Var| {
            let (x, read) = raw_input(inputs, var);
            match read {
                Read::Value => x,
                Read::Sin => x.sin(),
                Read::Cos => x.cos(),
                Read::Sign => sign(x),
            }
        };
        self.tape.eval(&env)
    }
}

/// Operation counts of the dynamics of the all-numeric model: every parameter at its nominal
/// value, folded into the constants (what a generator for numeric parameters would emit).
pub fn nominal_op_counts(model: &Model, spec: &Spec) -> Result<Vec<(FunctionId, OpCount)>, Error> {
    let mut g = Graph::new();
    let sm = SymModel::new(model, spec, &mut g)?;
    let n = sm.n();
    let nominal_symbols = spec.nominal_symbols();
    let empty = BTreeMap::new();
    let qd = vars(&mut g, n, Var::Qd);
    let u = vars(&mut g, n, Var::U);
    let mut a = NodeAlg {
        g: &mut g,
        lambda: &empty,
        nominal: &nominal_symbols,
    };
    let place = tree::placements(&mut a, &sm);
    let run = |a: &mut NodeAlg<'_>,
               qd: Option<Vec<NodeId>>,
               qdd: Option<Vec<NodeId>>,
               gravity: bool,
               terms: JointTerms| {
        rnea::rnea(a, &sm, &place, &State { qd, qdd, gravity }, terms)
    };
    let tau = run(&mut a, Some(qd.clone()), Some(u), true, JointTerms::ALL);
    let mass = symmetric(&crba::crba(&mut a, &sm, &place)).concat();
    let coriolis = run(&mut a, Some(qd.clone()), None, false, JointTerms::FRICTION);
    let gravity = gravity::gravity_torques(&mut a, &sm, &place);
    let christoffel_matrix = christoffel(&mut a, &sm, &qd).concat();
    let mut count = |outputs: &[NodeId]| {
        let outputs = opt::optimize(&mut g, outputs);
        g.op_count(&outputs)
    };
    Ok(vec![
        (FunctionId::InverseDynamics, count(&tau)),
        (FunctionId::MassMatrix, count(&mass)),
        (FunctionId::CoriolisAndFriction, count(&coriolis)),
        (FunctionId::CoriolisMatrix, count(&christoffel_matrix)),
        (FunctionId::Gravity, count(&gravity)),
    ])
}
