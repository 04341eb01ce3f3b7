//! The stacked regressor and least squares on it: ordinary, and weighted by each joint's noise
//! variance, with the standard deviation of every parameter and the residual per joint.

use crate::model::Model;
use crate::{IdentError, Samples};
use nalgebra::{DMatrix, DVector};

/// Y(q, q̇, q̈) of every sample stacked (row s·N + j is joint j of sample s), and the λ-free part.
#[derive(Clone, Debug)]
pub struct Stacked {
    /// Number of joints N.
    pub dof: usize,
    /// The (S·N)×P stacked regressor.
    pub regressor: DMatrix<f64>,
    /// The stacked λ-free torques (S·N).
    pub known: DVector<f64>,
}

/// The stacked regressor of `model` at the states of `samples` (τ is not read).
pub fn stack<M: Model + ?Sized>(model: &M, samples: &Samples) -> Stacked {
    let (n, p, s) = (model.dof(), model.num_params(), samples.len());
    let mut regressor = DMatrix::zeros(s * n, p);
    let mut known = DVector::zeros(s * n);
    for k in 0..s {
        model.regressor_into(
            &samples.q[k],
            &samples.qd[k],
            &samples.qdd[k],
            regressor.view_mut((k * n, 0), (n, p)),
            &mut known.as_mut_slice()[k * n..(k + 1) * n],
        );
    }
    Stacked {
        dof: n,
        regressor,
        known,
    }
}

/// Euclidean norm of each column.
fn column_norms(a: &DMatrix<f64>) -> Vec<f64> {
    a.column_iter().map(|c| c.norm()).collect()
}

/// The condition number of `a` with every column scaled to unit norm (∞ when a column is zero or
/// the columns are dependent), from the eigenvalues of the scaled Gram matrix: accurate while it
/// is below about 1e7, which is all a design needs to compare.
pub fn scaled_condition(a: &DMatrix<f64>) -> f64 {
    let norms = column_norms(a);
    if norms.iter().any(|&n| !(n > 0.0 && n.is_finite())) {
        return f64::INFINITY;
    }
    let mut gram = a.tr_mul(a);
    for i in 0..gram.nrows() {
        for j in 0..gram.ncols() {
            gram[(i, j)] /= norms[i] * norms[j];
        }
    }
    let eig = gram.symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.max());
    if lo <= 0.0 || !lo.is_finite() {
        f64::INFINITY
    } else {
        (hi / lo).sqrt()
    }
}

/// log det of the scaled Gram matrix (unit columns): larger is better excitation.
pub fn scaled_log_det(a: &DMatrix<f64>) -> f64 {
    let norms = column_norms(a);
    if norms.iter().any(|&n| !(n > 0.0 && n.is_finite())) {
        return f64::NEG_INFINITY;
    }
    let mut gram = a.tr_mul(a);
    for i in 0..gram.nrows() {
        for j in 0..gram.ncols() {
            gram[(i, j)] /= norms[i] * norms[j];
        }
    }
    match gram.cholesky() {
        Some(c) => 2.0 * c.l().diagonal().iter().map(|d| d.ln()).sum::<f64>(),
        None => f64::NEG_INFINITY,
    }
}

/// Parameters estimated by least squares, with their uncertainty.
#[derive(Clone, Debug)]
pub struct Estimate {
    /// Parameter names (the model's).
    pub names: Vec<String>,
    /// Estimated λ.
    pub values: Vec<f64>,
    /// Standard deviation of each estimate (from the residual variance and (YᵀWY)⁻¹).
    pub std_dev: Vec<f64>,
    /// Residual RMS per joint (N·m or N), measured τ minus prediction.
    pub residual_rms: Vec<f64>,
    /// The noise standard deviation per joint the weights used (all equal for OLS).
    pub noise_std: Vec<f64>,
    /// Condition number of the (weighted) stacked regressor with unit columns.
    pub condition: f64,
    /// Number of samples S (rows S·N).
    pub samples: usize,
    /// Whether rows were weighted by the per-joint noise variance.
    pub weighted: bool,
}

impl Estimate {
    /// σ/|value| of each parameter (∞ for a zero estimate).
    pub fn relative_std_dev(&self) -> Vec<f64> {
        self.values
            .iter()
            .zip(&self.std_dev)
            .map(|(v, s)| {
                if *v == 0.0 {
                    f64::INFINITY
                } else {
                    s / v.abs()
                }
            })
            .collect()
    }
}

/// How to weigh the joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Weighting {
    /// Ordinary least squares: every row alike.
    Ordinary,
    /// Weighted least squares: row j of every sample divided by joint j's noise standard deviation,
    /// estimated from the residuals of the ordinary fit, then of each weighted fit (three rounds).
    PerJoint,
}

/// Least squares of τ = Y·λ + known on the stacked regressor. `tau` is stacked like the
/// regressor (row s·N + j). Fails naming the parameter that the data do not determine.
pub fn least_squares(
    stacked: &Stacked,
    tau: &DVector<f64>,
    names: &[String],
    weighting: Weighting,
) -> Result<Estimate, IdentError> {
    let n = stacked.dof;
    let (rows, p) = stacked.regressor.shape();
    if rows <= p {
        return Err(IdentError::new(format!(
            "too few samples: {} rows for {p} parameters (need more than {p}; each sample gives {n})",
            rows
        )));
    }
    let y = tau - &stacked.known;
    let ordinary = solve(stacked, &y, &vec![1.0; n], names)?;
    let fit = match weighting {
        Weighting::Ordinary => ordinary,
        Weighting::PerJoint => {
            // The ordinary fit favours the joints with large torques, so its residuals overstate
            // the noise of the others: re-estimate the levels from each weighted fit (three
            // rounds settle them to well under 1 %).
            let dof = (rows - p) as f64 / rows as f64;
            let mut fit = ordinary;
            for _ in 0..3 {
                let sigma: Vec<f64> = fit
                    .residual_rms
                    .iter()
                    .map(|r| {
                        let s = r / dof.sqrt();
                        if s > 0.0 { s } else { f64::MIN_POSITIVE }
                    })
                    .collect();
                fit = solve(stacked, &y, &sigma, names)?;
            }
            fit.weighted = true;
            fit
        }
    };
    Ok(fit)
}

/// Least squares with row j of each sample divided by `sigma[j]`.
fn solve(
    stacked: &Stacked,
    y: &DVector<f64>,
    sigma: &[f64],
    names: &[String],
) -> Result<Estimate, IdentError> {
    let n = stacked.dof;
    let (rows, p) = stacked.regressor.shape();
    let mut a = stacked.regressor.clone();
    let mut b = y.clone();
    for r in 0..rows {
        let w = 1.0 / sigma[r % n];
        a.row_mut(r).scale_mut(w);
        b[r] *= w;
    }
    let norms = column_norms(&a);
    if let Some(k) = norms.iter().position(|&c| !(c > 0.0 && c.is_finite())) {
        return Err(IdentError::new(format!(
            "parameter {} (column {k}) is not excited: its regressor column is zero",
            names[k]
        )));
    }
    let condition = scaled_condition(&a);
    for (k, mut col) in a.column_iter_mut().enumerate() {
        col /= norms[k];
    }
    let qr = a.qr();
    let r = qr.r();
    let rmax = r.diagonal().iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if let Some(k) = r.diagonal().iter().position(|x| x.abs() <= 1e-12 * rmax) {
        return Err(IdentError::new(format!(
            "parameter {} is not determined by these data: its regressor column depends on the \
             others (use a base-parameter model and an exciting trajectory)",
            names[k]
        )));
    }
    let mut qtb = b.clone();
    qr.q_tr_mul(&mut qtb);
    let qtb = qtb.rows(0, p).into_owned();
    let r_inv = r
        .clone()
        .solve_upper_triangular(&DMatrix::identity(p, p))
        .ok_or_else(|| IdentError::new("the regressor is singular"))?;
    let xs = &r_inv * qtb;
    let values: Vec<f64> = (0..p).map(|k| xs[k] / norms[k]).collect();
    let x = DVector::from_column_slice(&values);
    // Residuals in measured units.
    let residual = y - &stacked.regressor * &x;
    let samples = rows / n;
    let residual_rms: Vec<f64> = (0..n)
        .map(|j| {
            let sum: f64 = (0..samples).map(|s| residual[s * n + j].powi(2)).sum();
            (sum / samples as f64).sqrt()
        })
        .collect();
    let weighted_ss: f64 = (0..rows)
        .map(|r| (residual[r] / sigma[r % n]).powi(2))
        .sum();
    let s2 = weighted_ss / (rows - p) as f64;
    let std_dev: Vec<f64> = (0..p)
        .map(|k| (s2 * r_inv.row(k).norm_squared()).sqrt() / norms[k])
        .collect();
    let uniform = sigma.iter().all(|s| *s == sigma[0]);
    Ok(Estimate {
        names: names.to_vec(),
        values,
        std_dev,
        residual_rms: residual_rms.clone(),
        noise_std: if uniform {
            vec![s2.sqrt() * sigma[0]; n]
        } else {
            sigma.to_vec()
        },
        condition,
        samples,
        weighted: false,
    })
}

/// Torques predicted by λ on the stacked regressor: Y·λ + known.
pub fn predict(stacked: &Stacked, lambda: &[f64]) -> DVector<f64> {
    &stacked.regressor * DVector::from_column_slice(lambda) + &stacked.known
}
