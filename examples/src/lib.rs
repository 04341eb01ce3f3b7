//! Shared helpers for the examples: the paper's scenario and the payload case on the generated
//! planar arms, CSV and SVG output.

pub mod compare;
pub mod ilqr;
pub mod scenario;
/// The SVG plots live in the identification crate; the examples use them from there.
pub use dynreg_ident::svg;
pub mod tuned;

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

/// Header of the table that [`metrics_row`] fills.
pub fn metrics_header() -> String {
    format!(
        "{:<36} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>6}",
        "run",
        "rms 0-5",
        "rms last5",
        "max last5",
        "q rms l5",
        "err(end)",
        "|dlam|",
        "peak tau",
        "D fallb"
    )
}

/// One line of metrics of a planar run ending at T: RMS of ‖z − r‖ over 0–5 s and over the last
/// 5 s, its max over the last 5 s, RMS of ‖q − q_d‖ over the last 5 s, ‖z − r‖ at T,
/// `parameter_error` (or "-"), the peak |τᵢ| and the number of samples where D̂ failed to factor.
pub fn metrics_row<const P: usize>(
    label: &str,
    run: &dynreg::sim::Run<2, P>,
    parameter_error: Option<f64>,
) -> String {
    let w = |a, b| dynreg::sim::window(&run.records, a, b, None);
    let end = run.records.last().map_or(0.0, |r| r.t);
    let (all, early, late) = (w(0.0, end), w(0.0, 5.0), w(end - 5.0, end));
    let pe = parameter_error.map_or_else(|| "-".to_string(), |e| format!("{e:.2e}"));
    format!(
        "{label:<36} {:>9.3e} {:>9.3e} {:>9.3e} {:>9.3e} {:>9.3e} {:>9} {:>8.1} {:>6}",
        early.task_rms,
        late.task_rms,
        late.task_max,
        late.joint_rms,
        run.records.last().map_or(f64::NAN, |r| r.task_error()),
        pe,
        all.peak_torque,
        run.records
            .iter()
            .filter(|r| r.status.mass_matrix_fallback)
            .count()
    )
}
