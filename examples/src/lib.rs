//! Shared helpers for the examples: the closed-form planar arm, the paper's scenario, CSV and SVG
//! output.

pub mod planar2_closed_form;
pub mod scenario;
pub mod svg;

use dynreg::{Manipulator, Vector};

/// λ for model `M` from (name, value) pairs, matched against `M::PARAM_NAMES` (never by
/// position); an error names the first parameter of `M` that no pair gives.
pub fn lambda_by_name<M: Manipulator<N, P>, const N: usize, const P: usize>(
    _model: &M,
    values: &[(&str, f64)],
) -> Result<Vector<P>, String> {
    let mut lambda = Vector::<P>::zeros();
    for (i, name) in M::PARAM_NAMES.iter().enumerate() {
        let value = values
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
            .ok_or_else(|| format!("no value given for parameter {name} of {}", M::NAME))?;
        lambda[i] = value;
    }
    Ok(lambda)
}
