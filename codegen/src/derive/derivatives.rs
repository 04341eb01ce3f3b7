//! Partial derivatives of the dynamics: ∂τ/∂q and ∂τ/∂q̇ of inverse dynamics and ∂g/∂q, by
//! forward-mode dual numbers run through the same recursions as the functions they differentiate.
//!
//! Column j of ∂τ/∂q is the ε part of Newton–Euler on `Along::Q(j)` duals: sin qⱼ and cos qⱼ
//! carry ε parts cos qⱼ and −sin qⱼ (a prismatic qⱼ carries 1), every other input 0. The value
//! parts are the undifferentiated recursion, hash-consed into one copy shared by all columns, and
//! an ε part that folds to zero (bodies that do not move with qⱼ) costs nothing, so the columns
//! share their subexpressions the way a hand-written derivative recursion would.
//!
//! ∂τ/∂q̇ seeds q̇ⱼ instead. Since C(q, q̇)q̇ is quadratic in q̇, its derivative along eⱼ is twice
//! the polarisation: ∂(C(q, q̇)q̇)/∂q̇ = 2·C(q, q̇) with C the Christoffel matrix (the same dual
//! recursion as `coriolis_matrix` with seed 1 instead of ½), plus the viscous friction on the
//! diagonal. Coulomb friction's derivative is taken as 0: sign q̇ is constant away from q̇ = 0 and
//! has no derivative there.

use super::SymModel;
use super::alg::{Alg, NodeAlg, PolyAlg};
use super::functions::{Function, FunctionId};
use super::rnea::{self, JointTerms, State};
use super::{gravity, tree};
use crate::expr::{Graph, Monomial, NodeId, OpCount, Poly, Var, opt};
use crate::model::Model;
use crate::spec::{Error, Spec};
use std::collections::BTreeMap;

/// The input a dual recursion differentiates along.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Along {
    /// The joint position qⱼ.
    Q(u16),
    /// The joint velocity q̇ⱼ.
    Qd(u16),
}

/// Dual numbers a + εb over another algebra, whose ε part is the derivative along one input.
pub struct Tangent<'a, A: Alg> {
    pub inner: &'a mut A,
    pub along: Along,
}

impl<A: Alg> Alg for Tangent<'_, A> {
    type S = (A::S, A::S);
    fn constant(&mut self, v: f64) -> Self::S {
        (self.inner.constant(v), self.inner.zero())
    }
    fn var(&mut self, v: Var) -> Self::S {
        let value = self.inner.var(v);
        let tangent = match (self.along, v) {
            (Along::Q(j), Var::Sin(i)) if i == j => self.inner.var(Var::Cos(i)),
            (Along::Q(j), Var::Cos(i)) if i == j => {
                let s = self.inner.var(Var::Sin(i));
                self.inner.neg(&s)
            }
            (Along::Q(j), Var::Q(i)) | (Along::Qd(j), Var::Qd(i)) if i == j => {
                self.inner.constant(1.0)
            }
            // sign q̇ (Coulomb friction) included: its derivative is taken as 0 everywhere.
            _ => self.inner.zero(),
        };
        (value, tangent)
    }
    fn add(&mut self, a: &Self::S, b: &Self::S) -> Self::S {
        (self.inner.add(&a.0, &b.0), self.inner.add(&a.1, &b.1))
    }
    fn mul(&mut self, a: &Self::S, b: &Self::S) -> Self::S {
        let value = self.inner.mul(&a.0, &b.0);
        let left = self.inner.mul(&a.0, &b.1);
        let right = self.inner.mul(&a.1, &b.0);
        (value, self.inner.add(&left, &right))
    }
    fn neg(&mut self, a: &Self::S) -> Self::S {
        (self.inner.neg(&a.0), self.inner.neg(&a.1))
    }
    /// Model quantities (inertias, geometry, friction coefficients) do not depend on q or q̇.
    fn lift(&mut self, p: &Poly) -> Self::S {
        (self.inner.lift(p), self.inner.zero())
    }
}

fn index(i: usize) -> u16 {
    u16::try_from(i).unwrap_or(u16::MAX)
}

/// The ε parts of a recursion run once per direction; `out[j]` is column j.
fn columns<A: Alg>(
    a: &mut A,
    n: usize,
    along: impl Fn(u16) -> Along,
    run: impl Fn(&mut Tangent<'_, A>) -> Vec<(A::S, A::S)>,
) -> Vec<Vec<A::S>> {
    (0..n)
        .map(|j| {
            let mut t = Tangent {
                inner: &mut *a,
                along: along(index(j)),
            };
            run(&mut t)
                .into_iter()
                .map(|(_, tangent)| tangent)
                .collect()
        })
        .collect()
}

/// The state (q̇, q̈) read from the generated function's inputs through the dual algebra, so that
/// a q̇ⱼ seeded by `Along::Qd(j)` carries its ε part into the recursion.
fn inputs<A: Alg>(t: &mut Tangent<'_, A>, n: usize, qd: bool, qdd: bool) -> State<(A::S, A::S)> {
    let read = |t: &mut Tangent<'_, A>, f: fn(u16) -> Var| {
        (0..n).map(|i| t.var(f(index(i)))).collect::<Vec<_>>()
    };
    State {
        qd: qd.then(|| read(t, Var::Qd)),
        qdd: qdd.then(|| read(t, Var::U)),
        gravity: qdd,
    }
}

/// ∂τ/∂q, ∂τ/∂q̇ and ∂g/∂q in any algebra, column-major.
struct Jacobians<S> {
    tau_dq: Vec<Vec<S>>,
    tau_dqd: Vec<Vec<S>>,
    gravity_dq: Vec<Vec<S>>,
}

fn jacobians<A: Alg>(a: &mut A, m: &SymModel, gravity_by_gathering: bool) -> Jacobians<A::S> {
    let n = m.n();
    let tau_dq = columns(a, n, Along::Q, |t| {
        let place = tree::placements(t, m);
        let state = inputs(t, n, true, true);
        rnea::rnea(t, m, &place, &state, JointTerms::ALL)
    });
    // Only velocity terms depend on q̇: q̈, gravity and armature are left out of the recursion.
    let tau_dqd = columns(a, n, Along::Qd, |t| {
        let place = tree::placements(t, m);
        let state = inputs(t, n, true, false);
        rnea::rnea(t, m, &place, &state, JointTerms::FRICTION)
    });
    let gravity_dq = columns(a, n, Along::Q, |t| {
        let place = tree::placements(t, m);
        if gravity_by_gathering {
            gravity::gravity_torques(t, m, &place)
        } else {
            let state = State {
                qd: None,
                qdd: None,
                gravity: true,
            };
            rnea::rnea(t, m, &place, &state, JointTerms::NONE)
        }
    });
    Jacobians {
        tau_dq,
        tau_dqd,
        gravity_dq,
    }
}

/// The derivative functions, λ-evaluated: directly on λ when the joint placements are numeric,
/// else as polynomials contracted with λ (as `derive` does for the dynamics themselves).
pub fn functions(
    g: &mut Graph,
    m: &SymModel,
    lambda: &BTreeMap<Monomial, usize>,
    nominal: &[f64],
    direct: bool,
) -> Vec<Function> {
    let n = m.n();
    let jac: Jacobians<NodeId> = if direct {
        let mut a = NodeAlg { g, lambda, nominal };
        jacobians(&mut a, m, true)
    } else {
        let polys = jacobians(&mut PolyAlg { g: &mut *g }, m, false);
        let mut a = NodeAlg { g, lambda, nominal };
        let mut contract = |cols: Vec<Vec<Poly>>| -> Vec<Vec<NodeId>> {
            cols.iter()
                .map(|col| col.iter().map(|p| a.contract(p)).collect())
                .collect()
        };
        Jacobians {
            tau_dq: contract(polys.tau_dq),
            tau_dqd: contract(polys.tau_dqd),
            gravity_dq: contract(polys.gravity_dq),
        }
    };
    let square = |id: FunctionId, cols: Vec<Vec<NodeId>>| Function {
        id,
        rows: n,
        cols: n,
        outputs: cols.concat(),
    };
    vec![
        square(FunctionId::InverseDynamicsDq, jac.tau_dq),
        square(FunctionId::InverseDynamicsDqd, jac.tau_dqd),
        square(FunctionId::GravityDq, jac.gravity_dq),
    ]
}

/// Operation counts of the derivative functions of the all-numeric model (every parameter at its
/// nominal value, folded into the constants), for `dynreg inspect`.
// Read by `dynreg inspect` only.
#[cfg_attr(not(feature = "cli"), allow(dead_code))]
pub fn nominal_op_counts(
    model: &Model,
    spec: &Spec,
) -> Result<Vec<(&'static str, OpCount)>, Error> {
    let mut g = Graph::new();
    let m = SymModel::new(model, spec, &mut g)?;
    let empty = BTreeMap::new();
    let nominal = spec.nominal_symbols();
    let derived = functions(&mut g, &m, &empty, &nominal, true);
    Ok(derived
        .into_iter()
        .map(|f| {
            let outputs = opt::optimize(&mut g, &f.outputs);
            (f.id.name(), g.op_count(&outputs))
        })
        .collect())
}
