//! Validation: the torques of a log predicted with identified parameters, compared per joint.

use crate::estimate::{predict, stack};
use crate::model::Model;
use crate::svg::{self, Plot, Series};
use crate::{IdentError, Samples};

/// Prediction errors per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Validation {
    /// RMS of measured − predicted (N·m or N).
    pub rms: Vec<f64>,
    /// Largest |measured − predicted|.
    pub max: Vec<f64>,
    /// 1 − Σ(measured − predicted)² / Σ(measured − mean)².
    pub r2: Vec<f64>,
    /// The predicted torques, one row per sample.
    pub predicted: Vec<Vec<f64>>,
}

/// Predicts the torques of `samples` with `lambda` on `model` and compares them with the
/// measured ones.
pub fn validate<M: Model + ?Sized>(
    model: &M,
    lambda: &[f64],
    samples: &Samples,
) -> Result<Validation, IdentError> {
    if lambda.len() != model.num_params() {
        return Err(IdentError::new(format!(
            "{} parameters given, the model has {}",
            lambda.len(),
            model.num_params()
        )));
    }
    let measured = samples
        .tau
        .as_ref()
        .ok_or_else(|| IdentError::new("validation needs measured torques"))?;
    let n = model.dof();
    let st = stack(model, samples);
    let tau = predict(&st, lambda);
    let predicted: Vec<Vec<f64>> = (0..samples.len())
        .map(|k| tau.as_slice()[k * n..(k + 1) * n].to_vec())
        .collect();
    let s = samples.len() as f64;
    let mut out = Validation {
        rms: vec![0.0; n],
        max: vec![0.0; n],
        r2: vec![0.0; n],
        predicted,
    };
    for j in 0..n {
        let mean = measured.iter().map(|r| r[j]).sum::<f64>() / s;
        let (mut se, mut st) = (0.0, 0.0);
        for (m, p) in measured.iter().zip(&out.predicted) {
            let e = m[j] - p[j];
            se += e * e;
            st += (m[j] - mean).powi(2);
            out.max[j] = out.max[j].max(e.abs());
        }
        out.rms[j] = (se / s).sqrt();
        out.r2[j] = if st > 0.0 { 1.0 - se / st } else { f64::NAN };
    }
    Ok(out)
}

/// One SVG per joint: measured and predicted torque against time, named `tau_<joint>.svg`.
pub fn plots(
    joint_names: &[String],
    samples: &Samples,
    validation: &Validation,
    title: &str,
) -> Vec<(String, String)> {
    let Some(measured) = samples.tau.as_ref() else {
        return Vec::new();
    };
    joint_names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let series = [
                Series {
                    label: "measured",
                    points: samples
                        .t
                        .iter()
                        .zip(measured)
                        .map(|(t, m)| (*t, m[j]))
                        .collect(),
                    color: "#888888",
                    dotted: false,
                },
                Series {
                    label: "predicted",
                    points: samples
                        .t
                        .iter()
                        .zip(&validation.predicted)
                        .map(|(t, p)| (*t, p[j]))
                        .collect(),
                    color: "#d62728",
                    dotted: true,
                },
            ];
            let plot_title = format!(
                "{title}: joint {name} (RMS {:.3}, R² {:.4})",
                validation.rms[j], validation.r2[j]
            );
            let doc = svg::render(
                &Plot {
                    title: &plot_title,
                    x_label: "t (s)",
                    y_label: "torque",
                    log_y: false,
                },
                &series,
            );
            (format!("tau_{}.svg", sanitize(name)), doc)
        })
        .collect()
}

/// A joint name as a file-name part (letters, digits, `-`, `_`).
fn sanitize(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
