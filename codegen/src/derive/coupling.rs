//! Mimic joints in the symbolic recursions: every body's joint reads its degree of freedom
//! through q_b = a·q[dof] + c (so q̇_b = a·q̇[dof], q̈_b = a·q̈[dof]), and what the bodies'
//! joints feel is projected back with Gᵀ: τ = Gᵀτ_bodies, D = Gᵀ·D_bodies·G, J = J_bodies·G.
//! G is constant, so the Christoffel matrix of D is Gᵀ·C_bodies(q, G·q̇)·G, which is what the
//! dual recursions give when their velocity seeds go through G; the derivatives seed the leader's
//! atoms, which every follower reads. Without mimic joints each function here is the identity.

use super::SymModel;
use super::alg::Alg;
use crate::expr::Var;

/// Whether the model has mimic joints (more bodies than degrees of freedom).
pub fn has_mimic(m: &SymModel) -> bool {
    m.dofs.len() != m.coordinates.len()
}

/// Body `i`'s joint rate (or acceleration) from the degree-of-freedom vector `v`: a·v[dof].
pub fn body_rate<A: Alg>(a: &mut A, m: &SymModel, i: usize, v: &[A::S]) -> A::S {
    let c = m.dofs[i].coupling;
    let x = v[c.dof].clone();
    if c.multiplier == 1.0 {
        x
    } else {
        let k = a.constant(c.multiplier);
        a.mul(&k, &x)
    }
}

/// sin and cos of a revolute body's joint angle q_b = a·q + c, as the leader's atoms: with
/// a = ±1, sin(±q + c) = ±sin q·cos c + cos q·sin c and cos(±q + c) = cos q·cos c ∓ sin q·sin c.
/// `SymModel::new` refuses any other multiplier on a revolute follower.
pub fn sin_cos<A: Alg>(a: &mut A, m: &SymModel, i: usize) -> (A::S, A::S) {
    let c = m.dofs[i].coupling;
    let s = a.var(Var::Sin(m.q_index(c.dof)));
    let co = a.var(Var::Cos(m.q_index(c.dof)));
    if c.multiplier == 1.0 && c.offset == 0.0 {
        return (s, co);
    }
    let sign = a.constant(c.multiplier.signum());
    let signed_s = a.mul(&sign, &s);
    if c.offset == 0.0 {
        return (signed_s, co);
    }
    let (sin_c, cos_c) = c.offset.sin_cos();
    let (sin_c, cos_c) = (a.constant(sin_c), a.constant(cos_c));
    let sine = {
        let x = a.mul(&signed_s, &cos_c);
        let y = a.mul(&co, &sin_c);
        a.add(&x, &y)
    };
    let cosine = {
        let x = a.mul(&co, &cos_c);
        let y = a.mul(&signed_s, &sin_c);
        a.sub(&x, &y)
    };
    (sine, cosine)
}

/// A prismatic body's joint position a·q + c (q the leader's position or angle).
pub fn position<A: Alg>(a: &mut A, m: &SymModel, i: usize) -> A::S {
    let c = m.dofs[i].coupling;
    let q = a.var(Var::Q(m.q_index(c.dof)));
    if c.multiplier == 1.0 && c.offset == 0.0 {
        return q;
    }
    let k = a.constant(c.multiplier);
    let scaled = a.mul(&k, &q);
    let offset = a.constant(c.offset);
    a.add(&scaled, &offset)
}

/// Gᵀ·x for one value per body: entry k of the result sums a_b·x_b over the bodies b that
/// degree of freedom k moves.
pub fn project<A: Alg>(a: &mut A, m: &SymModel, per_body: Vec<A::S>) -> Vec<A::S> {
    if !has_mimic(m) {
        return per_body;
    }
    let mut out: Vec<Option<A::S>> = vec![None; m.coordinates.len()];
    for (i, x) in per_body.into_iter().enumerate() {
        let c = m.dofs[i].coupling;
        let x = if c.multiplier == 1.0 {
            x
        } else {
            let k = a.constant(c.multiplier);
            a.mul(&k, &x)
        };
        out[c.dof] = Some(match out[c.dof].take() {
            None => x,
            Some(acc) => a.add(&acc, &x),
        });
    }
    out.into_iter()
        .map(|x| x.unwrap_or_else(|| a.zero()))
        .collect()
}

/// Gᵀ·D·G for the upper triangle of a body matrix (`cols[j][i]` = D(i, j), i ≤ j); the result
/// is the upper triangle of the degree-of-freedom matrix in the same layout.
pub fn project_upper<A: Alg>(a: &mut A, m: &SymModel, cols: Vec<Vec<A::S>>) -> Vec<Vec<A::S>> {
    if !has_mimic(m) {
        return cols;
    }
    let nb = cols.len();
    let entry = |i: usize, j: usize| {
        if i <= j {
            cols[j][i].clone()
        } else {
            cols[i][j].clone()
        }
    };
    // Gᵀ·D column by column: half[j] = Gᵀ·D[:, j] (n entries per body column j).
    let half: Vec<Vec<A::S>> = (0..nb)
        .map(|j| {
            let column: Vec<A::S> = (0..nb).map(|i| entry(i, j)).collect();
            project(a, m, column)
        })
        .collect();
    // Then (Gᵀ·D)·G row by row: row k of the result is Gᵀ applied to row k of `half`.
    let n = m.coordinates.len();
    let rows: Vec<Vec<A::S>> = (0..n)
        .map(|k| {
            let row: Vec<A::S> = (0..nb).map(|j| half[j][k].clone()).collect();
            project(a, m, row)
        })
        .collect();
    (0..n)
        .map(|l| (0..=l).map(|k| rows[k][l].clone()).collect())
        .collect()
}

/// J·G for per-body Jacobian columns.
pub fn project_columns<A: Alg, const R: usize>(
    a: &mut A,
    m: &SymModel,
    cols: Vec<[A::S; R]>,
) -> Vec<[A::S; R]> {
    if !has_mimic(m) {
        return cols;
    }
    let rows: Vec<Vec<A::S>> = (0..R)
        .map(|r| {
            let row: Vec<A::S> = cols.iter().map(|c| c[r].clone()).collect();
            project(a, m, row)
        })
        .collect();
    (0..m.coordinates.len())
        .map(|k| std::array::from_fn(|r| rows[r][k].clone()))
        .collect()
}
