//! Reverse-mode differentiation on the expression DAG, a second, independent route to ∂τ/∂q and
//! ∂τ/∂q̇ that the tests hold the generated (forward dual-number) derivatives against.
//!
//! One sweep per output gives the adjoint of every node of its cone, down from the output in
//! decreasing id order (ids grow in creation order, so every user of a node is visited before
//! it); row i of both ∂τ/∂q and ∂τ/∂q̇ come from the same sweep of τᵢ. Summed over the rows this
//! costs fewer operations than the two forward-mode matrices on the Panda, more on both UR5
//! models (the test below pins all three), and it would need one generated function for both
//! matrices, so the generated code keeps the forward mode.

use crate::expr::graph::{FxMap, Node};
use crate::expr::{Graph, NodeId, Var};

/// ∂root/∂v for every input atom v that root depends on, as DAG nodes. Adjoint contributions
/// to a node are summed once all its users have been visited; zero contributions fold away.
pub fn adjoints(g: &mut Graph, root: NodeId) -> FxMap<Var, NodeId> {
    let live = g.reachable(&[root]);
    let mut terms: FxMap<NodeId, Vec<NodeId>> = FxMap::default();
    let one = g.one();
    terms.insert(root, vec![one]);
    let mut out: FxMap<Var, NodeId> = FxMap::default();
    for &id in live.iter().rev() {
        let Some(contributions) = terms.remove(&id) else {
            continue;
        };
        let bar = g.sum(&contributions);
        if g.is_zero(bar) {
            continue;
        }
        match g.node(id) {
            Node::Const(_) => {}
            Node::Var(v) => {
                out.insert(v, bar);
            }
            Node::Add(a, b) => {
                terms.entry(a).or_default().push(bar);
                terms.entry(b).or_default().push(bar);
            }
            Node::Mul(a, b) => {
                let da = g.mul(bar, b);
                let db = g.mul(bar, a);
                terms.entry(a).or_default().push(da);
                terms.entry(b).or_default().push(db);
            }
            Node::Neg(a) => {
                let d = g.neg(bar);
                terms.entry(a).or_default().push(d);
            }
        }
    }
    out
}

/// ∂τ/∂q and ∂τ/∂q̇ (column-major, n×n) of the outputs τ by one reverse sweep per row: through
/// sin qⱼ, cos qⱼ (revolute) and qⱼ (prismatic) for q, through q̇ⱼ for q̇. sign q̇ⱼ (Coulomb
/// friction) is not followed: its derivative is taken as 0, as in the generated functions.
pub fn jacobians(g: &mut Graph, tau: &[NodeId]) -> (Vec<NodeId>, Vec<NodeId>) {
    let n = tau.len();
    let zero = g.zero();
    let (mut dq, mut dqd) = (vec![zero; n * n], vec![zero; n * n]);
    for (i, &t) in tau.iter().enumerate() {
        let adjoint = adjoints(g, t);
        for j in 0..n {
            let k = u16::try_from(j).unwrap_or(u16::MAX);
            let get = |v| adjoint.get(&v).copied();
            let mut d = g.zero();
            if let Some(s) = get(Var::Sin(k)) {
                let c = g.var(Var::Cos(k));
                let x = g.mul(s, c);
                d = g.add(d, x);
            }
            if let Some(c) = get(Var::Cos(k)) {
                let s = g.var(Var::Sin(k));
                let x = g.mul(c, s);
                d = g.sub(d, x);
            }
            if let Some(x) = get(Var::Q(k)) {
                d = g.add(d, x);
            }
            dq[j * n + i] = d;
            if let Some(x) = get(Var::Qd(k)) {
                dqd[j * n + i] = x;
            }
        }
    }
    (dq, dqd)
}

#[cfg(test)]
mod tests {
    use super::jacobians;
    use crate::derive::{FunctionId, Inputs, derive};
    use crate::expr::{Var, opt};
    use crate::spec::Spec;
    use std::path::PathBuf;

    fn load(name: &str) -> crate::derive::Derived {
        let path =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../robots/{name}/robot.toml"));
        let (spec, model) = Spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
        derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The generated ∂τ/∂q and ∂τ/∂q̇ (forward mode over the recursions) equal the reverse sweep
    /// over τ's graph to rounding, on models with parallel and alternating axes, symbolic joint
    /// placements (ur5_standard: τ contracted from the regressor), rotor inertia (kinova) and
    /// mimic joints with a prismatic follower (gripper), at states away from q̇ = 0.
    #[test]
    fn forward_derivatives_match_a_reverse_sweep() {
        for name in [
            "planar2",
            "ur5",
            "ur5_standard",
            "panda",
            "kinova",
            "gripper",
        ] {
            let mut derived = load(name);
            let n = derived.n();
            let outputs = |d: &crate::derive::Derived, id| d.function(id).unwrap().outputs.clone();
            let tau = outputs(&derived, FunctionId::InverseDynamics);
            let (dq, dqd) = jacobians(&mut derived.graph, &tau);
            let p = derived.param_names().len();
            let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
            let mut next = |scale: f64| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * scale - scale
            };
            for _ in 0..4 {
                let q: Vec<f64> = (0..n).map(|_| next(3.0)).collect();
                let qd: Vec<f64> = (0..n).map(|_| 0.2 + next(1.0).abs()).collect();
                let u: Vec<f64> = (0..n).map(|_| next(1.0)).collect();
                let lambda: Vec<f64> = (0..p).map(|_| next(1.0)).collect();
                let inputs = Inputs {
                    q: &q,
                    qd: &qd,
                    u: &u,
                    lambda: &lambda,
                    ..Default::default()
                };
                let at = |x: &[f64], i: u16| x[usize::from(i)];
                let env = |v| match v {
                    Var::Sin(i) => at(&q, i).sin(),
                    Var::Cos(i) => at(&q, i).cos(),
                    Var::Q(i) => at(&q, i),
                    Var::Qd(i) => at(&qd, i),
                    Var::SignQd(i) => at(&qd, i).signum(),
                    Var::U(i) => at(&u, i),
                    Var::Lambda(i) => at(&lambda, i),
                    _ => f64::NAN,
                };
                for (id, reverse) in [
                    (FunctionId::InverseDynamicsDq, &dq),
                    (FunctionId::InverseDynamicsDqd, &dqd),
                ] {
                    let generated = derived.eval(id, &inputs).unwrap();
                    let swept = derived.graph.eval(reverse, &env);
                    let scale = generated.iter().fold(1e-300_f64, |m, v| m.max(v.abs()));
                    for (k, (a, b)) in generated.iter().zip(&swept).enumerate() {
                        assert!(
                            (a - b).abs() <= 1e-12 * scale,
                            "{name} {id:?} entry {k}: generated {a} reverse {b}"
                        );
                    }
                }
            }
        }
    }

    /// The operation counts behind keeping the forward mode: both matrices from the reverse
    /// sweep against the two generated functions, optimized as the emitter optimizes them.
    #[test]
    fn reverse_sweep_costs_less_on_the_panda_and_more_on_the_ur5s() {
        for (name, reverse_is_cheaper) in [("panda", true), ("ur5", false), ("ur5_standard", false)]
        {
            let mut derived = load(name);
            let outputs = |d: &crate::derive::Derived, id| d.function(id).unwrap().outputs.clone();
            let tau = outputs(&derived, FunctionId::InverseDynamics);
            let forward = [
                outputs(&derived, FunctionId::InverseDynamicsDq),
                outputs(&derived, FunctionId::InverseDynamicsDqd),
            ];
            let g = &mut derived.graph;
            let (dq, dqd) = jacobians(g, &tau);
            let mut mul = |roots: &[crate::expr::NodeId]| {
                let optimized = opt::optimize(g, roots);
                g.op_count(&optimized).mul
            };
            let separate = mul(&forward[0]) + mul(&forward[1]);
            let swept = mul(&[dq, dqd].concat());
            assert_eq!(
                swept < separate,
                reverse_is_cheaper,
                "{name}: {swept} against {separate}"
            );
        }
    }
}
