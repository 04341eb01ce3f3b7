//! The physically consistent fit: the model's full λ with every body's pseudo-inertia positive
//! definite, masses, principal COM inertias and armatures positive, friction non-negative, fitted
//! to the same data as least squares.
//!
//! **Coordinates.** Each body whose ten standard parameters are all in λ is written in
//! log-Cholesky coordinates (Rucker & Wensing 2022): η = (α, d₁, d₂, d₃, s₁₂, s₂₃, s₁₃, t₁, t₂, t₃),
//!
//! U = e^α·[[e^d₁, s₁₂, s₁₃, t₁], [0, e^d₂, s₂₃, t₂], [0, 0, e^d₃, t₃], [0, 0, 0, 1]],
//! J = U·Uᵀ = [[½tr(I)·1 − I, h], [hᵀ, m]],
//!
//! so J ≻ 0 for every real η, and every η is reached by exactly one J ≻ 0. The other entries are
//! θ = e^η (positive), θ = η² (non-negative) or θ = η (free), by their
//! [`ParamKind`](dynreg::ParamKind) exactly as the runtime's `PhysicalSet` reads them.
//!
//! **Problem.** With the stacked regressor weighted per joint (W), QR gives
//! ‖W(Yθ + known − τ)‖² = ‖Rθ − z‖² + constant, so the fit minimizes
//! ‖Rθ(η) − z‖² + Σₖ (ρ·c̄·sₖ·(ηₖ − η_prior,ₖ))²: the data term is the torque misfit itself (so
//! the result reproduces the base parameters the data determine, in the metric the data give),
//! and the small prior term (ρ = 10⁻³ of the mean column norm c̄ of R by default, sₖ = ‖∂θ/∂ηₖ‖
//! at the prior, at least 10⁻³ of the largest) fixes the directions the data cannot see — the unidentifiable and regrouped
//! parts of λ — near the prior (the URDF's values). The prior is taken in η, not in θ, on
//! purpose: the nearest θ to the prior on the data's solution set often lies on the boundary of
//! the consistent set (a singular pseudo-inertia, a body flat as a sheet), while in η that
//! boundary is infinitely far, so the result stays strictly inside. Levenberg–Marquardt with the analytic Jacobian (∂θ/∂η in closed form,
//! Marquardt's diagonal scaling), started from the data's solution nearest the prior,
//! θ_prior + R⁺(z − Rθ_prior), with any body that is not physical there raised to a small
//! positive pseudo-inertia (or from the prior itself when that is better). A body the fit leaves
//! within rounding of the boundary is lifted to λ_min(J) = 10⁻⁶·tr(J) at the end.

use crate::estimate::Stacked;
use crate::{IdentError, Samples};
use dynreg::{Axis, InertiaEntry, ParamKind};
use nalgebra::{DMatrix, DVector, Matrix4};

/// Smallest eigenvalue of a fitted body's pseudo-inertia relative to its trace.
pub const MIN_RELATIVE_EIGENVALUE: f64 = 1e-6;

/// How one entry (or body) of λ is parametrized.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// A body's ten standard parameters (indices in λ: m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz,
    /// Izz): log-Cholesky.
    Body([usize; 10]),
    /// θ = e^η: a mass alone, a principal COM inertia, an armature.
    Positive(usize),
    /// θ = η²: a friction coefficient.
    NonNegative(usize),
    /// θ = η.
    Free(usize),
}

/// The roles of λ from its kinds, as the runtime's physical set assigns them.
pub fn roles(kinds: &[ParamKind]) -> Vec<Role> {
    let find = |want: ParamKind| kinds.iter().position(|k| *k == want);
    let mut roles = Vec::new();
    let mut member = vec![false; kinds.len()];
    for (i, kind) in kinds.iter().enumerate() {
        if let ParamKind::Mass { body } = *kind {
            let mut idx = [i; 10];
            let mut complete = true;
            for (k, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
                match find(ParamKind::FirstMoment { body, axis }) {
                    Some(p) => idx[1 + k] = p,
                    None => complete = false,
                }
            }
            for (k, entry) in InertiaEntry::ALL.into_iter().enumerate() {
                match find(ParamKind::Inertia { body, entry }) {
                    Some(p) => idx[4 + k] = p,
                    None => complete = false,
                }
            }
            if complete {
                for &p in &idx {
                    member[p] = true;
                }
                roles.push(Role::Body(idx));
            }
        }
    }
    for (i, kind) in kinds.iter().enumerate() {
        if member[i] {
            continue;
        }
        roles.push(match *kind {
            ParamKind::Mass { .. } | ParamKind::Armature { .. } => Role::Positive(i),
            ParamKind::ComInertia { entry, .. } if entry.is_diagonal() => Role::Positive(i),
            ParamKind::Viscous { .. } | ParamKind::Coulomb { .. } => Role::NonNegative(i),
            _ => Role::Free(i),
        });
    }
    roles
}

/// Settings of the fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConsistentConfig {
    /// ρ: weight of the prior relative to the mean column norm of the data term.
    pub prior_weight: f64,
    /// Most Levenberg–Marquardt iterations (default 5000: the UR5's 60 parameters from a 20 s
    /// log take about 1500 before no step lowers the cost).
    pub iterations: usize,
}

impl Default for ConsistentConfig {
    fn default() -> Self {
        ConsistentConfig {
            prior_weight: 1e-3,
            iterations: 5000,
        }
    }
}

/// A physically consistent λ.
#[derive(Clone, Debug)]
pub struct Consistent {
    /// λ, physically consistent by construction.
    pub lambda: Vec<f64>,
    /// Smallest eigenvalue of each body's pseudo-inertia (in the order of [`roles`]).
    pub min_eigenvalues: Vec<f64>,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
    /// Whether the iterations stopped because no step lowered the cost any more; `false` when
    /// they ran into [`ConsistentConfig::iterations`] (the result is consistent, but a larger
    /// cap may fit the data better).
    pub converged: bool,
    /// Weighted torque misfit ‖W(Yλ + known − τ)‖² at the result.
    pub data_cost: f64,
}

/// U of a body's log-Cholesky coordinates.
fn upper(eta: &[f64]) -> Matrix4<f64> {
    let [a, d1, d2, d3, s12, s23, s13, t1, t2, t3] = eta[..10] else {
        return Matrix4::identity();
    };
    let e = a.exp();
    e * Matrix4::new(
        d1.exp(),
        s12,
        s13,
        t1,
        0.0,
        d2.exp(),
        s23,
        t2,
        0.0,
        0.0,
        d3.exp(),
        t3,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// ∂U/∂ηₖ.
fn upper_derivative(eta: &[f64], k: usize) -> Matrix4<f64> {
    let u = upper(eta);
    let e = eta[0].exp();
    let mut d = Matrix4::zeros();
    match k {
        0 => return u,
        1..=3 => d[(k - 1, k - 1)] = e * eta[k].exp(),
        4 => d[(0, 1)] = e,
        5 => d[(1, 2)] = e,
        6 => d[(0, 2)] = e,
        7..=9 => d[(k - 7, 3)] = e,
        _ => {}
    }
    d
}

/// The standard parameters [m, h, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] of a pseudo-inertia (linear in J).
pub fn from_pseudo_inertia(j: &Matrix4<f64>) -> [f64; 10] {
    let trace = j[(0, 0)] + j[(1, 1)] + j[(2, 2)];
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        trace - j[(0, 0)],
        -j[(0, 1)],
        trace - j[(1, 1)],
        -j[(0, 2)],
        -j[(1, 2)],
        trace - j[(2, 2)],
    ]
}

/// The log-Cholesky coordinates of standard parameters, their pseudo-inertia first raised to
/// at least `floor`·I when it is not that positive (a URDF body that is not physical).
fn log_cholesky(pi: &[f64; 10], floor: f64) -> [f64; 10] {
    let mut j = dynreg::control::robust::pseudo_inertia(pi);
    let lo = j.symmetric_eigenvalues().min();
    if lo < floor {
        j += Matrix4::identity() * (floor - lo);
    }
    // U·Uᵀ = J with U upper triangular: Cholesky of the reversed matrix, reversed back.
    let rev = |m: &Matrix4<f64>| Matrix4::from_fn(|r, c| m[(3 - r, 3 - c)]);
    let Some(chol) = rev(&j).cholesky() else {
        return [0.0; 10];
    };
    let u = rev(&chol.l());
    let e = u[(3, 3)];
    let v = u / e;
    [
        e.ln(),
        v[(0, 0)].ln(),
        v[(1, 1)].ln(),
        v[(2, 2)].ln(),
        v[(0, 1)],
        v[(1, 2)],
        v[(0, 2)],
        v[(0, 3)],
        v[(1, 3)],
        v[(2, 3)],
    ]
}

/// Number of coordinates of a role.
fn width(role: &Role) -> usize {
    match role {
        Role::Body(_) => 10,
        _ => 1,
    }
}

/// θ(η) and ∂θ/∂η (P × dim η, block diagonal).
fn theta(roles: &[Role], eta: &[f64], p: usize) -> (DVector<f64>, DMatrix<f64>) {
    let dim = eta.len();
    let mut th = DVector::zeros(p);
    let mut jac = DMatrix::zeros(p, dim);
    let mut at = 0;
    for role in roles {
        match *role {
            Role::Body(idx) => {
                let e = &eta[at..at + 10];
                let u = upper(e);
                let pi = from_pseudo_inertia(&(u * u.transpose()));
                for k in 0..10 {
                    th[idx[k]] = pi[k];
                }
                for c in 0..10 {
                    let du = upper_derivative(e, c);
                    let dj = du * u.transpose() + u * du.transpose();
                    let dpi = from_pseudo_inertia(&dj);
                    for k in 0..10 {
                        jac[(idx[k], at + c)] = dpi[k];
                    }
                }
            }
            Role::Positive(i) => {
                th[i] = eta[at].exp();
                jac[(i, at)] = th[i];
            }
            Role::NonNegative(i) => {
                th[i] = eta[at] * eta[at];
                jac[(i, at)] = 2.0 * eta[at];
            }
            Role::Free(i) => {
                th[i] = eta[at];
                jac[(i, at)] = 1.0;
            }
        }
        at += width(role);
    }
    (th, jac)
}

/// η of a prior λ (bodies that are not physical are first made so, friction 0 is started a
/// little above 0 where η² has a gradient).
fn initial(roles: &[Role], prior: &[f64]) -> Vec<f64> {
    let scale = prior.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1.0);
    let mut eta = Vec::new();
    for role in roles {
        match *role {
            Role::Body(idx) => {
                let pi: [f64; 10] = std::array::from_fn(|k| prior[idx[k]]);
                let floor = 1e-6 * pi[0].abs().max(1e-3);
                eta.extend_from_slice(&log_cholesky(&pi, floor));
            }
            Role::Positive(i) => eta.push(prior[i].max(1e-9 * scale).ln()),
            Role::NonNegative(i) => eta.push(prior[i].max(1e-6 * scale).sqrt()),
            Role::Free(i) => eta.push(prior[i]),
        }
    }
    eta
}

/// The physically consistent fit of the full model's stacked regressor to `samples`' torques,
/// rows of joint j weighted by 1/`noise_std[j]`, starting from and regularized towards `prior`.
pub fn fit(
    stacked: &Stacked,
    samples: &Samples,
    kinds: &[ParamKind],
    prior: &[f64],
    noise_std: &[f64],
    config: &ConsistentConfig,
) -> Result<Consistent, IdentError> {
    let n = stacked.dof;
    let (rows, p) = stacked.regressor.shape();
    if kinds.len() != p || prior.len() != p || noise_std.len() != n {
        return Err(IdentError::new(format!(
            "consistent fit: {} kinds, {} prior values and {} noise levels for {p} parameters \
             and {n} joints",
            kinds.len(),
            prior.len(),
            noise_std.len()
        )));
    }
    let tau = samples.stacked_tau()?;
    let mut a = stacked.regressor.clone();
    let mut y = tau - &stacked.known;
    for r in 0..rows {
        let w = 1.0 / noise_std[r % n];
        a.row_mut(r).scale_mut(w);
        y[r] *= w;
    }
    let total: f64 = y.norm_squared();
    let qr = a.qr();
    let r_full = qr.r();
    let mut qty = y.clone();
    qr.q_tr_mul(&mut qty);
    let z = qty.rows(0, p.min(rows)).into_owned();
    let r_mat = r_full.rows(0, p.min(rows)).into_owned();
    // ‖Wy‖² − ‖z‖²: the part of the misfit no λ can reduce.
    let floor = (total - z.norm_squared()).max(0.0);
    let mean_norm = (r_mat.norm_squared() / p as f64).sqrt();
    let w_prior = config.prior_weight * mean_norm;
    let roles = roles(kinds);
    let eta0 = initial(&roles, prior);
    let dim = eta0.len();
    // The prior acts in η, each coordinate weighted by how much it moves λ there.
    let (_, dth0) = theta(&roles, &eta0, p);
    // A coordinate that barely moves λ at the prior (the α of a nearly massless body) still gets
    // a thousandth of the largest weight, so the data cannot push it off to −∞.
    let widest = (0..dim).map(|k| dth0.column(k).norm()).fold(0.0, f64::max);
    let prior_scale: Vec<f64> = (0..dim)
        .map(|k| w_prior * dth0.column(k).norm().max(1e-3 * widest).max(1e-12))
        .collect();
    let residual = |th: &DVector<f64>, eta: &[f64]| -> DVector<f64> {
        let data = &r_mat * th - &z;
        let mut out = DVector::zeros(data.len() + dim);
        out.rows_mut(0, data.len()).copy_from(&data);
        for k in 0..dim {
            out[data.len() + k] = prior_scale[k] * (eta[k] - eta0[k]);
        }
        out
    };
    // Start from the data's solution nearest the prior (θ_prior + R⁺(z − Rθ_prior)), made
    // consistent, when that is better than the prior itself.
    let mut eta = eta0.clone();
    let (mut th, mut dth) = theta(&roles, &eta, p);
    let mut res = residual(&th, &eta);
    let mut cost = res.norm_squared();
    let svd = r_mat.clone().svd(true, true);
    let tol = 1e-10 * svd.singular_values.max();
    if let Ok(step) = svd.solve(&(&z - &r_mat * DVector::from_column_slice(prior)), tol) {
        let start: Vec<f64> = prior.iter().zip(step.iter()).map(|(a, b)| a + b).collect();
        let eta_start = initial(&roles, &start);
        let (t_th, t_dth) = theta(&roles, &eta_start, p);
        let t_res = residual(&t_th, &eta_start);
        if t_res.norm_squared() < cost {
            cost = t_res.norm_squared();
            eta = eta_start;
            th = t_th;
            dth = t_dth;
            res = t_res;
        }
    }
    let mut mu = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    for it in 0..config.iterations {
        iterations = it + 1;
        let mut jac = DMatrix::zeros(res.len(), eta.len());
        jac.rows_mut(0, r_mat.nrows()).copy_from(&(&r_mat * &dth));
        for k in 0..dim {
            jac[(r_mat.nrows() + k, k)] = prior_scale[k];
        }
        let jtj = jac.tr_mul(&jac);
        let g = jac.tr_mul(&res);
        let mut improved = false;
        for _ in 0..30 {
            let mut lhs = jtj.clone();
            for k in 0..lhs.nrows() {
                lhs[(k, k)] += mu * jtj[(k, k)].max(1e-12);
            }
            let Some(step) = lhs.cholesky().map(|c| c.solve(&(-&g))) else {
                mu *= 10.0;
                continue;
            };
            let trial: Vec<f64> = eta.iter().zip(step.iter()).map(|(e, s)| e + s).collect();
            let (t_th, t_dth) = theta(&roles, &trial, p);
            let t_res = residual(&t_th, &trial);
            let t_cost = t_res.norm_squared();
            if t_cost.is_finite() && t_cost < cost {
                let decrease = cost - t_cost;
                eta = trial;
                th = t_th;
                dth = t_dth;
                res = t_res;
                cost = t_cost;
                mu = (mu / 3.0).max(1e-15);
                improved = decrease > 1e-14 * (cost + floor).max(f64::MIN_POSITIVE);
                break;
            }
            mu *= 4.0;
        }
        if !improved {
            converged = true;
            break;
        }
    }
    // A body the data flattened to the edge of the set (a pseudo-inertia with eigenvalues at
    // rounding level) is lifted to λ_min(J) = 10⁻⁶·tr(J): a change far below any torque the data
    // resolve, and what keeps every body inside the set in floating point.
    for role in &roles {
        if let Role::Body(idx) = *role {
            let pi: [f64; 10] = std::array::from_fn(|k| th[idx[k]]);
            let mut j = dynreg::control::robust::pseudo_inertia(&pi);
            let floor = MIN_RELATIVE_EIGENVALUE * j.trace();
            let lo = j.symmetric_eigenvalues().min();
            if lo < floor {
                j += Matrix4::identity() * (floor - lo);
                let lifted = from_pseudo_inertia(&j);
                for k in 0..10 {
                    th[idx[k]] = lifted[k];
                }
            }
        }
    }
    let min_eigenvalues = roles
        .iter()
        .filter_map(|role| match role {
            Role::Body(idx) => {
                let pi: [f64; 10] = std::array::from_fn(|k| th[idx[k]]);
                Some(
                    dynreg::control::robust::pseudo_inertia(&pi)
                        .symmetric_eigenvalues()
                        .min(),
                )
            }
            _ => None,
        })
        .collect();
    let data_cost = (&r_mat * &th - &z).norm_squared() + floor;
    Ok(Consistent {
        lambda: th.iter().copied().collect(),
        min_eigenvalues,
        iterations,
        converged,
        data_cost,
    })
}

/// λ moved by a random physically consistent perturbation: each body's log-Cholesky
/// coordinates, each positive entry's logarithm and each non-negative entry's square root
/// shifted by `fraction`·N(0, 1) (so a body stays a body), free entries scaled by
/// 1 + `fraction`·N(0, 1). For simulation studies: "true" parameters near nominal ones.
pub fn perturbed(kinds: &[ParamKind], lambda: &[f64], fraction: f64, seed: u64) -> Vec<f64> {
    let roles = roles(kinds);
    let mut rng = dynreg::sim::Rng::new(seed);
    let mut eta = initial(&roles, lambda);
    let mut at = 0;
    for role in &roles {
        match role {
            Role::Free(i) => eta[at] = lambda[*i] * (1.0 + fraction * rng.normal()),
            _ => {
                for e in &mut eta[at..at + width(role)] {
                    *e += fraction * rng.normal();
                }
            }
        }
        at += width(role);
    }
    theta(&roles, &eta, lambda.len())
        .0
        .iter()
        .copied()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body_kinds() -> Vec<ParamKind> {
        let mut k = vec![ParamKind::Mass { body: 3 }];
        k.extend([Axis::X, Axis::Y, Axis::Z].map(|axis| ParamKind::FirstMoment { body: 3, axis }));
        k.extend(InertiaEntry::ALL.map(|entry| ParamKind::Inertia { body: 3, entry }));
        k.push(ParamKind::Viscous { joint: 0 });
        k.push(ParamKind::Armature { joint: 0 });
        k.push(ParamKind::Symbol);
        k
    }

    /// ∂θ/∂η against central differences.
    #[test]
    fn jacobian_matches_differences() {
        let roles = roles(&body_kinds());
        let eta = [
            0.3, -1.1, -0.7, -1.4, 0.05, -0.02, 0.03, 0.1, -0.2, 0.05, 0.4, -0.3, 1.7,
        ];
        let (_, jac) = theta(&roles, &eta, 13);
        for k in 0..eta.len() {
            let h = 1e-6;
            let mut up = eta;
            let mut down = eta;
            up[k] += h;
            down[k] -= h;
            let d = (theta(&roles, &up, 13).0 - theta(&roles, &down, 13).0) / (2.0 * h);
            for i in 0..13 {
                assert!(
                    (d[i] - jac[(i, k)]).abs() <= 1e-7 * (1.0 + d[i].abs()),
                    "∂θ{i}/∂η{k}: {} vs {}",
                    jac[(i, k)],
                    d[i]
                );
            }
        }
    }

    /// η of θ(η) is η: the coordinates are a bijection onto J ≻ 0.
    #[test]
    fn log_cholesky_round_trip() {
        let roles = roles(&body_kinds());
        let eta = [
            0.3, -1.1, -0.7, -1.4, 0.05, -0.02, 0.03, 0.1, -0.2, 0.05, 0.4, -0.3, 1.7,
        ];
        let (th, _) = theta(&roles, &eta, 13);
        let back = initial(&roles, th.as_slice());
        for (a, b) in eta.iter().zip(&back) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }
}
