//! The placement of every body in its parent: the fixed origin and the joint motion, with sin q
//! and cos q as atoms.

use super::SymModel;
use super::alg::Alg;
use super::coupling;
use super::spatial::{IDENTITY, Pose, R3, V3, mat_mul, mat_vec, numeric, numeric_v, scale, vadd};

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
                let q = coupling::position(a, m, i);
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
                let (s, c) = coupling::sin_cos(a, m, i);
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
