//! The Christoffel matrix C(q, q̇) and the Slotine–Li torque D·q̈r + C·q̇r + g, each the ε part
//! of one dual Newton–Euler recursion (see [`DualAlg`]).

use super::SymModel;
use super::alg::{Alg, DualAlg};
use super::rnea::{self, JointTerms, State};
use super::tree;

/// Christoffel-form C(q, q̇), column-major (`out[j][k]` = C(k, j)): column j is the ε part of
/// the Coriolis recursion at velocity q̇ + ε·½eⱼ (see [`DualAlg`]).
pub fn christoffel<A: Alg>(a: &mut A, m: &SymModel, qd: &[A::S]) -> Vec<Vec<A::S>> {
    let n = m.n();
    let mut d = DualAlg { inner: a };
    let place = tree::placements(&mut d, m);
    (0..n)
        .map(|j| {
            let velocity: Vec<(A::S, A::S)> = (0..n)
                .map(|i| {
                    let seed = if i == j { 0.5 } else { 0.0 };
                    (qd[i].clone(), d.inner.constant(seed))
                })
                .collect();
            let state = State {
                qd: Some(velocity),
                qdd: None,
                gravity: false,
            };
            rnea::rnea(&mut d, m, &place, &state, JointTerms::NONE)
                .into_iter()
                .map(|(_, tangent)| tangent)
                .collect()
        })
        .collect()
}

/// D(q)·q̈r + C(q, q̇)·q̇r + g(q) (Christoffel C, no friction) in one recursion: the ε part at
/// velocity q̇ + ε·½q̇r, acceleration ε·q̈r and gravity ε·g.
pub fn slotine_li<A: Alg>(
    a: &mut A,
    m: &SymModel,
    qd: &[A::S],
    qd_r: &[A::S],
    qdd_r: &[A::S],
) -> Vec<A::S> {
    let mut d = DualAlg { inner: a };
    let place = tree::placements(&mut d, m);
    let half = d.inner.constant(0.5);
    let zero = d.inner.zero();
    let velocity = qd
        .iter()
        .zip(qd_r)
        .map(|(v, r)| (v.clone(), d.inner.mul(&half, r)))
        .collect();
    let acceleration = qdd_r.iter().map(|r| (zero.clone(), r.clone())).collect();
    let state = State {
        qd: Some(velocity),
        qdd: Some(acceleration),
        gravity: true,
    };
    rnea::rnea(&mut d, m, &place, &state, JointTerms::ARMATURE)
        .into_iter()
        .map(|(_, tangent)| tangent)
        .collect()
}
