//! Base (minimal) parameters: the linear combinations of λ that the dynamics can tell apart.
//!
//! The full regressor Y(q, q̇, u) has P columns but rank B ≤ P over all states. Taking the
//! columns in λ order, a column is *base* when it is independent of the base columns before it,
//! otherwise *dependent*: Y_d = Y_b·β_d, so Y·λ = Y_b·(λ_b + β·λ_d) and the base parameters are
//! λ_base = λ_b + β·λ_d. A dependent column that is zero (the parameter never enters, e.g. the
//! mass of a body turning about a fixed axis through its origin) is *unidentifiable*: β = 0.
//!
//! How they are found and checked:
//! 1. The regressor's graph is evaluated at random states, each entry together with its
//!    cancellation-free magnitude (|a| + |b| for a sum, |a|·|b| for a product). A column whose
//!    value is below 1e-12 of its own magnitude (or 1e-13 of the largest column) is zero; the others are scaled to unit norm and
//!    taken in λ order through Gram–Schmidt (twice, for orthogonality): the relative residual of
//!    a column against the base columns before it decides. Every tolerance is relative to a
//!    column's own scale, and a residual in the band between clear dependence (< 1e-10) and
//!    clear independence (> 1e-6) is an error rather than a guess.
//! 2. β solves the least-squares problem on the scaled base columns (SVD, one refinement step).
//!    The geometry constants are short decimals, so each coefficient is replaced by the shortest
//!    decimal within the solve's accuracy (16·ε·cond relative) when that fits the identity at
//!    least as well; it prints as that decimal, exactly the f64 the generated code holds.
//! 3. Every regrouping Y_d − Y_b·β is built in the expression graph with β as constants; where
//!    it folds to a structural zero it is proven. Elsewhere it cannot fold: the identity needs
//!    sin² + cos² = 1 (a joint rotation meets its transpose) or rests on geometry constants the
//!    graph folded in f64 in another order. Those are checked at fresh random states (not the
//!    ones that found them) to `IDENTITY_TOL` relative to the column scale, the
//!    cancellation-free magnitude of the combination (the scale of the rounding in evaluating
//!    it). Geometry a hair away from a degenerate one (an origin angle of 1.5708 for π/2)
//!    separates parameters at the 1e-12 level: those regroupings are kept, reported as
//!    approximate with their residual, and above `APPROXIMATE_LIMIT` generation fails.

use super::Derived;
use super::functions::FunctionId;
use crate::expr::{Graph, Node, NodeId, Var, opt};
use crate::spec::Error;
use dynreg::ParamKind;
use nalgebra::DMatrix;

/// A column is zero when its value is below this fraction of its cancellation-free magnitude.
const ZERO_COLUMN: f64 = 1e-12;
/// … or when it is below this fraction of the largest column: a column made of rounding residue
/// (a constant such as cos(π/2) = 6.1e-17 folded into the geometry) has a magnitude as small as
/// its value, and taken as a base column it would regroup real ones with coefficients of 1e16.
/// No parameter can be estimated from a column this small in double precision anyway.
const NEGLIGIBLE_COLUMN: f64 = 1e-13;
/// A unit column whose residual against the earlier base columns is below this is dependent.
const DEPENDENT_BELOW: f64 = 1e-10;
/// … and above this is independent; in between the numerical rank is not clear.
const INDEPENDENT_ABOVE: f64 = 1e-6;
/// Largest residual of a verified regrouping, relative to the column scale.
pub const IDENTITY_TOL: f64 = 1e-13;
/// A regrouping with a larger residual is an error; between the two it is kept and reported as
/// approximate: the geometry is within a hair of a degenerate one (an origin angle written
/// 1.5708 for π/2), and what the hair separates is below 1e-10 of the torque.
pub const APPROXIMATE_LIMIT: f64 = 1e-10;

/// The base parameters of a model, and how they were established.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    /// Names of the full λ.
    pub full_names: Vec<String>,
    /// Indices into the full λ of the base entries, ascending.
    pub base: Vec<usize>,
    /// Indices of the other entries, ascending (regrouped and unidentifiable).
    pub dependent: Vec<usize>,
    /// The dependent entries whose regressor column is zero: they never enter the dynamics.
    pub unidentifiable: Vec<usize>,
    /// `beta[i][j]`: coefficient of λ[dependent[j]] in base parameter i.
    pub beta: Vec<Vec<f64>>,
    /// Each base parameter as its combination, `link3.Izz + 0.1225*link4.m`.
    pub names: Vec<String>,
    /// How well the rank and the regroupings are determined.
    pub report: Report,
}

/// How well the rank and the regroupings are determined.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Random states stacked to find the rank, and fresh ones to verify the regroupings.
    pub samples: usize,
    /// Fresh random states at which the regroupings were verified.
    pub verification_samples: usize,
    /// Largest relative residual of a column taken as dependent (0 when none).
    pub max_dependent_residual: f64,
    /// Smallest relative residual of a column taken as base.
    pub min_base_residual: f64,
    /// Condition number of the stacked base regressor with unit columns.
    pub condition: f64,
    /// Largest residual of a regrouping at the fresh states, relative to the column scale.
    pub max_identity_error: f64,
    /// Regroupings (full-λ index, residual) above `IDENTITY_TOL`.
    pub approximate: Vec<(usize, f64)>,
    /// Regroupings (nonzero dependent columns) that fold to a structural zero in the graph.
    pub structural: usize,
    /// Zero columns that are structurally zero in the graph (the rest are zero numerically).
    pub structural_zero_columns: usize,
}

impl BaseParameters {
    /// B, the number of base parameters.
    pub fn b(&self) -> usize {
        self.base.len()
    }

    /// P, the number of entries of the full λ.
    pub fn p_full(&self) -> usize {
        self.full_names.len()
    }

    /// K (B×P, row-major) with λ_base = K·λ.
    pub fn base_from_full(&self) -> Vec<Vec<f64>> {
        (0..self.b())
            .map(|i| {
                let mut row = vec![0.0; self.p_full()];
                row[self.base[i]] = 1.0;
                for (j, &d) in self.dependent.iter().enumerate() {
                    row[d] = self.beta[i][j];
                }
                row
            })
            .collect()
    }

    /// λ_base for a full λ.
    pub fn map(&self, full: &[f64]) -> Vec<f64> {
        self.base_from_full()
            .iter()
            .map(|row| row.iter().zip(full).map(|(k, x)| k * x).sum())
            .collect()
    }

    /// Kᵀ(KKᵀ)⁻¹ (P×B, row-major): the minimum-norm full λ for a base λ.
    pub fn full_from_base(&self) -> Vec<Vec<f64>> {
        let (b, p) = (self.b(), self.p_full());
        let rows = self.base_from_full();
        let k = DMatrix::from_fn(b, p, |i, j| rows[i][j]);
        // K⁺ = Kᵀ(KKᵀ)⁻¹ = Q·R⁻ᵀ with Kᵀ = QR: KKᵀ = I + ββᵀ squares the condition of K, which
        // large coefficients β (a light link regrouped into a heavy one) make too large to invert
        // explicitly; the QR factors of Kᵀ keep K·K⁺ = I to rounding.
        let qr = k.transpose().qr();
        let (q, r) = (qr.q(), qr.r());
        let pinv = r
            .solve_upper_triangular(&q.transpose())
            .map(|x| x.transpose())
            .unwrap_or_else(|| k.transpose());
        (0..p)
            .map(|r| (0..b).map(|c| pinv[(r, c)]).collect())
            .collect()
    }

    /// A basis of the null space (P − B rows of length P): full-λ directions with no effect on
    /// any torque. Row j is e_{dependent[j]} − Σᵢ β[i][j]·e_{base[i]}.
    pub fn null_space(&self) -> Vec<Vec<f64>> {
        self.dependent
            .iter()
            .enumerate()
            .map(|(j, &d)| {
                let mut row = vec![0.0; self.p_full()];
                row[d] = 1.0;
                for (i, &b) in self.base.iter().enumerate() {
                    row[b] = -self.beta[i][j];
                }
                row
            })
            .collect()
    }
}

/// splitmix64: reproducible states, so the generator stays deterministic.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The regressor at `samples` random states, stacked: values and cancellation-free magnitudes,
/// each (samples·N)×P.
fn sample(
    d: &Derived,
    outputs: &[NodeId],
    samples: usize,
    seed: u64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, p) = (d.n(), d.p());
    let live = d.graph.reachable(outputs);
    let max = live.last().map_or(0, |id| id.index() + 1);
    let mut value = vec![0.0; max];
    let mut magnitude = vec![0.0; max];
    let mut rng = Rng(seed);
    let mut y = DMatrix::zeros(samples * n, p);
    let mut m = DMatrix::zeros(samples * n, p);
    for s in 0..samples {
        let q: Vec<f64> = (0..n)
            .map(|_| std::f64::consts::PI * rng.uniform())
            .collect();
        let qd: Vec<f64> = (0..n).map(|_| 2.0 * rng.uniform()).collect();
        let u: Vec<f64> = (0..n).map(|_| 3.0 * rng.uniform()).collect();
        let input = |var: Var| -> f64 {
            let at = |v: &[f64], i: u16| v.get(usize::from(i)).copied().unwrap_or(0.0);
            match var {
                Var::Sin(i) => at(&q, i).sin(),
                Var::Cos(i) => at(&q, i).cos(),
                Var::Q(i) => at(&q, i),
                Var::Qd(i) => at(&qd, i),
                Var::SignQd(i) => at(&qd, i).signum(),
                Var::U(i) => at(&u, i),
                _ => 0.0,
            }
        };
        for &id in &live {
            let k = id.index();
            let (v, mg) = match d.graph.node(id) {
                Node::Const(bits) => {
                    let c = f64::from_bits(bits);
                    (c, c.abs())
                }
                Node::Var(var) => {
                    let x = input(var);
                    (x, x.abs())
                }
                Node::Add(a, b) => (
                    value[a.index()] + value[b.index()],
                    magnitude[a.index()] + magnitude[b.index()],
                ),
                Node::Mul(a, b) => (
                    value[a.index()] * value[b.index()],
                    magnitude[a.index()] * magnitude[b.index()],
                ),
                Node::Neg(a) => (-value[a.index()], magnitude[a.index()]),
            };
            value[k] = v;
            magnitude[k] = mg;
        }
        for col in 0..p {
            for row in 0..n {
                let id = outputs[col * n + row];
                y[(s * n + row, col)] = value[id.index()];
                m[(s * n + row, col)] = magnitude[id.index()];
            }
        }
    }
    (y, m)
}

/// The shortest decimal within `tol` (relative) of `x`.
fn shortest_decimal(x: f64, tol: f64) -> f64 {
    for digits in 1..17 {
        let candidate: f64 = format!("{:.*e}", digits - 1, x).parse().unwrap_or(x);
        if (candidate - x).abs() <= tol * x.abs() {
            return candidate;
        }
    }
    x
}

/// Residual of regrouping `d` at the stacked states, relative to the column scale
/// ‖Y_d‖ + Σᵢ |β_i|·‖Y_bᵢ‖ of `scale` (the values themselves, or their cancellation-free
/// magnitudes: the scale of the rounding in evaluating them).
fn identity_error(
    y: &DMatrix<f64>,
    scale: &DMatrix<f64>,
    d: usize,
    base: &[usize],
    beta: &[f64],
) -> f64 {
    let mut residual = y.column(d).clone_owned();
    let mut size = scale.column(d).norm();
    for (&b, &c) in base.iter().zip(beta) {
        if c != 0.0 {
            residual -= y.column(b) * c;
            size += c.abs() * scale.column(b).norm();
        }
    }
    if size == 0.0 {
        0.0
    } else {
        residual.norm() / size
    }
}

fn term(coefficient: f64, name: &str) -> String {
    let sign = if coefficient < 0.0 { "-" } else { "+" };
    let c = coefficient.abs();
    if c == 1.0 {
        format!(" {sign} {name}")
    } else {
        format!(" {sign} {c}*{name}")
    }
}

/// Finds the base parameters of a derived (full) model. Adds the regrouping checks to its graph
/// (unreachable from every function, so the output does not change).
pub fn base_parameters(d: &mut Derived) -> Result<BaseParameters, Error> {
    if d.floating() {
        return Err(Error::new(
            "base parameters of a floating-base model are not computed yet (the full regressor, \
             base rows included, is generated)",
        ));
    }
    let regressor = d
        .function(FunctionId::Regressor)
        .ok_or_else(|| Error::new("internal: the regressor was not derived"))?
        .outputs
        .clone();
    let (n, p) = (d.n(), d.p());
    let name = |k: usize| d.param_names[k].clone();
    // Enough rows for the rank to show with a wide margin.
    let samples = ((4 * p).div_ceil(n) + 8).max(32);
    let (y, magnitude) = sample(d, &regressor, samples, 0x5EED_BA5E);

    let mut base = Vec::new();
    let mut dependent = Vec::new();
    let mut unidentifiable = Vec::new();
    let mut q: Vec<nalgebra::DVector<f64>> = Vec::new();
    let mut report = Report {
        samples,
        min_base_residual: f64::INFINITY,
        ..Report::default()
    };
    let largest = (0..p).fold(0.0_f64, |m, k| m.max(y.column(k).norm()));
    for k in 0..p {
        let column = y.column(k);
        let norm = column.norm();
        if norm <= ZERO_COLUMN * magnitude.column(k).norm() || norm <= NEGLIGIBLE_COLUMN * largest {
            dependent.push(k);
            unidentifiable.push(k);
            continue;
        }
        let mut r = column / norm;
        for _ in 0..2 {
            for basis in &q {
                let c = basis.dot(&r);
                r -= basis * c;
            }
        }
        let residual = r.norm();
        if residual > DEPENDENT_BELOW && residual < INDEPENDENT_ABOVE {
            return Err(Error::new(format!(
                "{}: the numerical rank of the regressor is not clear at λ entry {:?}: its \
                 column is {residual:.1e} (relative) away from the span of the base columns \
                 before it, neither clearly dependent (< {DEPENDENT_BELOW:e}) nor independent \
                 (> {INDEPENDENT_ABOVE:e})",
                d.joint_names.join(","),
                name(k)
            )));
        }
        if residual >= INDEPENDENT_ABOVE {
            report.min_base_residual = report.min_base_residual.min(residual);
            base.push(k);
            q.push(r / residual);
        } else {
            report.max_dependent_residual = report.max_dependent_residual.max(residual);
            dependent.push(k);
        }
    }
    if base.is_empty() {
        return Err(Error::new(
            "no parameter enters the dynamics: the regressor is zero",
        ));
    }

    // β on unit columns, then unscaled.
    let norms: Vec<f64> = (0..p).map(|k| y.column(k).norm()).collect();
    let a = DMatrix::from_fn(y.nrows(), base.len(), |r, c| {
        y[(r, base[c])] / norms[base[c]]
    });
    let regrouped: Vec<usize> = dependent
        .iter()
        .copied()
        .filter(|k| !unidentifiable.contains(k))
        .collect();
    let rhs = DMatrix::from_fn(y.nrows(), regrouped.len(), |r, c| {
        y[(r, regrouped[c])] / norms[regrouped[c]]
    });
    let svd = a.clone().svd(true, true);
    let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
    report.condition = if smin > 0.0 {
        smax / smin
    } else {
        f64::INFINITY
    };
    let mut x = svd
        .solve(&rhs, 0.0)
        .map_err(|e| Error::new(format!("internal: least squares for β: {e}")))?;
    let correction = svd
        .solve(&(&rhs - &a * &x), 0.0)
        .map_err(|e| Error::new(format!("internal: least squares for β: {e}")))?;
    x += correction;
    let accuracy = (16.0 * f64::EPSILON * report.condition).max(1e-13);

    let verification_samples = samples;
    report.verification_samples = verification_samples;
    let (fresh, fresh_magnitude) = sample(d, &regressor, verification_samples, 0xF2E5_4B5E);
    let mut beta = vec![vec![0.0; dependent.len()]; base.len()];
    for (c, &k) in regrouped.iter().enumerate() {
        let raw: Vec<f64> = (0..base.len())
            .map(|i| x[(i, c)] * norms[k] / norms[base[i]])
            .collect();
        let snapped: Vec<f64> = (0..base.len())
            .map(|i| {
                if x[(i, c)].abs() <= ZERO_COLUMN {
                    0.0
                } else {
                    shortest_decimal(raw[i], accuracy)
                }
            })
            .collect();
        let (e_raw, e_snapped) = (
            identity_error(&fresh, &fresh_magnitude, k, &base, &raw),
            identity_error(&fresh, &fresh_magnitude, k, &base, &snapped),
        );
        let (chosen, error) = if e_snapped <= 2.0 * e_raw + f64::EPSILON {
            (snapped, e_snapped)
        } else {
            (raw, e_raw)
        };
        if error > APPROXIMATE_LIMIT {
            return Err(Error::new(format!(
                "the regrouping of λ entry {:?} into the base parameters leaves a residual of \
                 {error:.1e} (relative) at fresh random states; the numerical rank is not reliable",
                name(k)
            )));
        }
        if error > IDENTITY_TOL {
            report.approximate.push((k, error));
        }
        report.max_identity_error = report.max_identity_error.max(error);
        let j = dependent.iter().position(|&dk| dk == k).unwrap_or(0);
        for i in 0..base.len() {
            beta[i][j] = chosen[i];
        }
    }

    // Exact check in the graph: Y_d − Y_b·β folds to zero in every row.
    let column = |k: usize| &regressor[k * n..(k + 1) * n];
    for &k in &unidentifiable {
        if column(k).iter().all(|&id| d.graph.is_zero(id)) {
            report.structural_zero_columns += 1;
        }
    }
    for &k in &regrouped {
        let j = dependent.iter().position(|&dk| dk == k).unwrap_or(0);
        let g: &mut Graph = &mut d.graph;
        let rows: Vec<NodeId> = (0..n)
            .map(|row| {
                let mut acc = regressor[k * n + row];
                for (i, &b) in base.iter().enumerate() {
                    if beta[i][j] != 0.0 {
                        let c = g.constant(-beta[i][j]);
                        let t = g.mul(c, regressor[b * n + row]);
                        acc = g.add(acc, t);
                    }
                }
                acc
            })
            .collect();
        // The clean-up's local algebra merges like terms of sums of products.
        let folds = opt::optimize(g, &rows).iter().all(|&id| g.is_zero(id));
        if folds {
            report.structural += 1;
        }
    }

    let names = base
        .iter()
        .enumerate()
        .map(|(i, &b)| {
            let mut s = d.param_names[b].clone();
            for (j, &k) in dependent.iter().enumerate() {
                if beta[i][j] != 0.0 {
                    s.push_str(&term(beta[i][j], &d.param_names[k]));
                }
            }
            s
        })
        .collect();
    Ok(BaseParameters {
        full_names: d.param_names.clone(),
        base,
        dependent,
        unidentifiable,
        beta,
        names,
        report,
    })
}

/// Rebuilds `roots` with every λₖ input replaced by `lambda(k)` (a node).
fn substitute(
    g: &mut Graph,
    roots: &[NodeId],
    lambda: &dyn Fn(&mut Graph, u16) -> NodeId,
) -> Vec<NodeId> {
    let live = g.reachable(roots);
    let mut map: std::collections::HashMap<NodeId, NodeId> = std::collections::HashMap::new();
    for id in live {
        let new = match g.node(id) {
            Node::Var(Var::Lambda(k)) => lambda(g, k),
            Node::Const(_) | Node::Var(_) => id,
            Node::Add(a, b) => g.add(map[&a], map[&b]),
            Node::Mul(a, b) => g.mul(map[&a], map[&b]),
            Node::Neg(a) => g.neg(map[&a]),
        };
        map.insert(id, new);
    }
    roots.iter().map(|r| map[r]).collect()
}

/// Turns a full model into its base model: λ becomes the B base parameters. The λ-evaluated
/// functions are the full ones with λ_b := λ_base and λ_d := 0 (equal for every λ_base, since
/// the dependent columns are combinations of the base ones); the regressors keep the base
/// columns; `lambda_from_symbols` returns the base combinations.
pub fn reduce(d: &mut Derived, bp: BaseParameters) {
    let (n, b) = (d.n(), bp.b());
    let position: std::collections::BTreeMap<u16, u16> = bp
        .base
        .iter()
        .enumerate()
        .map(|(i, &k)| (k as u16, i as u16))
        .collect();
    let lambda = |g: &mut Graph, k: u16| match position.get(&k) {
        Some(&i) => g.var(Var::Lambda(i)),
        None => g.zero(),
    };
    let k_matrix = bp.base_from_full();
    let mut functions = std::mem::take(&mut d.functions);
    for f in &mut functions {
        let outputs = match f.id {
            FunctionId::InverseDynamics
            | FunctionId::MassMatrix
            | FunctionId::CoriolisAndFriction
            | FunctionId::CoriolisMatrix
            | FunctionId::Gravity
            | FunctionId::Friction
            | FunctionId::InverseDynamicsDq
            | FunctionId::InverseDynamicsDqd
            | FunctionId::GravityDq => substitute(&mut d.graph, &f.outputs, &lambda),
            FunctionId::RegressorMassTimes
            | FunctionId::RegressorCoriolisAndFriction
            | FunctionId::RegressorGravity
            | FunctionId::Regressor
            | FunctionId::RegressorSlotineLi => {
                f.cols = b;
                bp.base
                    .iter()
                    .flat_map(|&k| f.outputs[k * n..(k + 1) * n].to_vec())
                    .collect()
            }
            FunctionId::LambdaFromSymbols => {
                f.rows = b;
                k_matrix
                    .iter()
                    .map(|row| {
                        let mut acc = d.graph.zero();
                        for (k, &c) in row.iter().enumerate() {
                            if c != 0.0 {
                                let c = d.graph.constant(c);
                                let t = d.graph.mul(c, f.outputs[k]);
                                acc = d.graph.add(acc, t);
                            }
                        }
                        acc
                    })
                    .collect()
            }
            FunctionId::Known
            | FunctionId::KnownSlotineLi
            | FunctionId::TipPose
            | FunctionId::TipJacobian
            | FunctionId::TipJacobianDotQd => continue,
        };
        f.outputs = opt::optimize(&mut d.graph, &outputs);
    }
    d.functions = functions;
    d.nominal = bp.map(&d.nominal);
    d.lambda = bp.base.iter().map(|&k| d.lambda[k].clone()).collect();
    d.param_names = bp.names.clone();
    // An entry that regroups nothing is still the full parameter; a regrouped one is a
    // combination, whose physical constraint lives on the full parameters.
    d.param_kinds = bp
        .base
        .iter()
        .zip(&bp.beta)
        .map(|(&k, row)| {
            if row.iter().all(|&c| c == 0.0) {
                d.param_kinds[k]
            } else {
                ParamKind::Combination
            }
        })
        .collect();
    d.base = Some(bp);
}

/// The model a spec asks for: the full one, or with `base_parameters = true` its base model.
pub fn derive_model(
    model: &crate::model::Model,
    spec: &crate::spec::Spec,
) -> Result<Derived, Error> {
    let mut derived = super::derive(model, spec)?;
    if spec.base_parameters {
        let base = base_parameters(&mut derived).map_err(|e| {
            Error::new(format!(
                "{}: base parameters: {}",
                spec.spec_path.display(),
                e.message()
            ))
        })?;
        reduce(&mut derived, base);
    }
    Ok(derived)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::derive::Function;

    /// Builds one regressor column from the graph, sin q and cos q.
    type Column<'a> = &'a dyn Fn(&mut Graph, NodeId, NodeId) -> NodeId;

    /// A one-joint model whose regressor columns are the given functions of sin q, cos q.
    fn model(columns: &[Column<'_>]) -> Derived {
        let mut graph = Graph::new();
        let (s, c) = (graph.var(Var::Sin(0)), graph.var(Var::Cos(0)));
        let outputs: Vec<NodeId> = columns.iter().map(|f| f(&mut graph, s, c)).collect();
        let p = outputs.len();
        let names: Vec<String> = (0..p).map(|k| format!("p{k}")).collect();
        Derived {
            graph,
            joint_names: vec!["j".into()],
            symbol_names: names.clone(),
            symbol_nominal: vec![1.0; p],
            lambda: (0..p).map(|k| vec![(k as u16, 1)]).collect(),
            param_names: names,
            param_kinds: vec![ParamKind::Symbol; p],
            nominal: vec![1.0; p],
            gravity: [0.0, 0.0, -9.81],
            direct: true,
            functions: vec![Function {
                id: FunctionId::Regressor,
                rows: 1,
                cols: p,
                outputs,
            }],
            base: None,
            floating: false,
        }
    }

    #[test]
    fn dependent_columns_regroup_with_exact_coefficients() {
        let mut d = model(&[
            &|_, s, _| s,
            &|g, _, _| g.zero(),
            &|_, _, c| c,
            // 0.35²·s − c: dependent on p0 and p2.
            &|g, s, c| {
                let k = g.constant(0.1225);
                let t = g.mul(k, s);
                g.sub(t, c)
            },
        ]);
        let bp = base_parameters(&mut d).unwrap();
        assert_eq!(bp.base, [0, 2]);
        assert_eq!(bp.dependent, [1, 3]);
        assert_eq!(bp.unidentifiable, [1]);
        assert_eq!(bp.names, ["p0 + 0.1225*p3", "p2 - p3"]);
        assert_eq!(bp.report.structural_zero_columns, 1);
        // p3's column minus 0.1225·p0 + p2 folds to zero in the graph.
        assert_eq!(bp.report.structural, 1);
        assert_eq!(
            bp.map(&[1.0, 2.0, 3.0, 4.0]),
            [1.0 + 0.1225 * 4.0, 3.0 - 4.0]
        );
    }

    #[test]
    fn a_rank_that_is_not_clear_is_an_error() {
        // p1 = p0 + 1e-8·c: neither clearly dependent nor clearly independent.
        let mut d = model(&[&|_, s, _| s, &|g, s, c| {
            let k = g.constant(1e-8);
            let t = g.mul(k, c);
            g.add(s, t)
        }]);
        let error = base_parameters(&mut d).unwrap_err();
        assert!(
            error.message().contains("not clear at λ entry \"p1\""),
            "{error}"
        );
    }

    #[test]
    fn a_zero_regressor_is_an_error() {
        let mut d = model(&[&|g, _, _| g.zero()]);
        let error = base_parameters(&mut d).unwrap_err();
        assert!(error.message().contains("no parameter enters"), "{error}");
    }
}
