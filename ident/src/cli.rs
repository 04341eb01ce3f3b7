//! The `dynreg-ident` command line: excite, estimate, validate and export on any robot.toml.
//!
//! The model is the spec's own λ evaluated by the generator's expression graph
//! ([`SpecModel`]): the names, kinds, friction and base parameters are exactly those the
//! generated code would have, and nothing needs compiling. Estimation runs on the base model of
//! the spec (its base parameters, computed by the generator); the physically consistent fit and
//! the export on the spec's full λ.

use crate::consistent::{self, ConsistentConfig};
use crate::estimate::{Estimate, Weighting, least_squares, predict, stack};
use crate::excite::{Criterion, ExcitationConfig, design};
use crate::filter::{Preprocess, prepare};
use crate::fourier::{Fourier, limits_from_urdf};
use crate::log::{check_enough, read_log, to_csv};
use crate::model::{Model, SpecModel};
use crate::validate::{plots, validate};
use crate::{IdentError, Samples, export};
use dynreg_codegen::{Spec, base_parameters, derive, reduce};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Identification of the dynamic parameters of the robot a robot.toml describes.
#[derive(clap::Parser, Debug)]
#[command(name = "dynreg-ident", version)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The sub-commands.
#[derive(clap::Subcommand, Debug)]
pub enum Command {
    /// Design an exciting trajectory (CSV of t, q, q̇, q̈ and JSON coefficients).
    Excite(ExciteArgs),
    /// Estimate the base parameters from a log (and a physically consistent full λ).
    Estimate(EstimateArgs),
    /// Predict the torques of another log with estimated parameters.
    Validate(ValidateArgs),
    /// Write the consistent parameters as a URDF and a robot.toml.
    Export(ExportArgs),
}

/// `excite`.
#[derive(clap::Args, Debug)]
pub struct ExciteArgs {
    /// The robot.toml.
    pub spec: PathBuf,
    /// The trajectory as CSV.
    #[arg(short, long, value_name = "TRAJECTORY.csv")]
    pub output: PathBuf,
    /// The Fourier coefficients as JSON.
    #[arg(long, value_name = "COEFFICIENTS.json")]
    pub coefficients: Option<PathBuf>,
    /// Base frequency (Hz).
    #[arg(long, default_value_t = 0.1)]
    pub base_frequency: f64,
    /// Number of harmonics.
    #[arg(long, default_value_t = 5)]
    pub harmonics: usize,
    /// Rate of the CSV (Hz).
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Periods written to the CSV.
    #[arg(long, default_value_t = 1.0)]
    pub periods: f64,
    /// Seed of the design.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Cost evaluations of the search.
    #[arg(long, default_value_t = 4000)]
    pub evaluations: usize,
    /// Respect the URDF's effort limits with the nominal parameters.
    #[arg(long)]
    pub torque_limits: bool,
    /// Minimize −log det instead of the condition number.
    #[arg(long)]
    pub log_det: bool,
}

/// How a log is turned into samples.
#[derive(clap::Args, Debug, Clone)]
pub struct PreprocessArgs {
    /// Low-pass cutoff (Hz) of the zero-phase filter on q (and logged q̇, q̈); 0 for none.
    #[arg(long, default_value_t = 5.0)]
    pub cutoff: f64,
    /// Butterworth order (even).
    #[arg(long, default_value_t = 4)]
    pub order: usize,
    /// Keep every k-th sample.
    #[arg(long, default_value_t = 1)]
    pub decimate: usize,
    /// Filter the torques too.
    #[arg(long)]
    pub filter_torque: bool,
}

impl PreprocessArgs {
    fn config(&self) -> Preprocess {
        Preprocess {
            cutoff: (self.cutoff > 0.0).then_some(self.cutoff),
            order: self.order,
            decimate: self.decimate,
            filter_torque: self.filter_torque,
        }
    }
}

/// `estimate`.
#[derive(clap::Args, Debug)]
pub struct EstimateArgs {
    /// The robot.toml.
    pub spec: PathBuf,
    /// The log (CSV: t, q0…, optional qd0…, qdd0…, tau0…).
    pub log: PathBuf,
    /// Where to write the parameters (JSON).
    #[arg(short, long, value_name = "PARAMS.json")]
    pub output: Option<PathBuf>,
    /// Ordinary least squares only (default: weighted by each joint's noise variance).
    #[arg(long)]
    pub ordinary: bool,
    /// Also fit the full λ with every body physically consistent.
    #[arg(long)]
    pub consistent: bool,
    /// Log pre-processing.
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
}

/// `validate`.
#[derive(clap::Args, Debug)]
pub struct ValidateArgs {
    /// The robot.toml.
    pub spec: PathBuf,
    /// Parameters written by `estimate`.
    pub params: PathBuf,
    /// Another log.
    pub log: PathBuf,
    /// Write one SVG per joint (measured and predicted torque) into this folder.
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Predict with the consistent full λ instead of the base parameters.
    #[arg(long)]
    pub consistent: bool,
    /// Log pre-processing.
    #[command(flatten)]
    pub preprocess: PreprocessArgs,
}

/// `export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// The robot.toml.
    pub spec: PathBuf,
    /// Parameters written by `estimate --consistent`.
    pub params: PathBuf,
    /// The URDF to write.
    #[arg(long, value_name = "OUT.urdf")]
    pub urdf: PathBuf,
    /// The robot.toml to write (naming the new URDF).
    #[arg(long, value_name = "OUT.toml")]
    pub toml: Option<PathBuf>,
}

/// What `estimate` writes and `validate`/`export` read.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ParamsFile {
    /// The spec it was estimated for, as given.
    pub spec: String,
    /// The base parameters.
    pub base: ParamTable,
    /// Noise standard deviation per joint (the weights).
    pub noise_std: Vec<f64>,
    /// Residual RMS per joint.
    pub residual_rms: Vec<f64>,
    /// Condition number of the scaled stacked base regressor.
    pub condition: f64,
    /// The physically consistent full λ, when fitted.
    pub consistent: Option<ParamTable>,
}

/// Named values.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ParamTable {
    /// Names.
    pub names: Vec<String>,
    /// Values.
    pub values: Vec<f64>,
    /// Standard deviations (base parameters only).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub std_dev: Vec<f64>,
}

/// The spec's models: the full λ and its base parameters.
pub struct Models {
    /// The spec and the URDF model.
    pub spec: Spec,
    /// The URDF.
    pub urdf: dynreg_codegen::model::Model,
    /// The spec's λ (not reduced).
    pub full: SpecModel,
    /// Its base parameters.
    pub base: SpecModel,
}

impl std::fmt::Debug for Models {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Models")
            .field("spec", &self.spec.spec_path)
            .finish()
    }
}

fn spinner(message: &str) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    bar.set_message(message.to_string());
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

/// Loads a robot.toml and derives its full and base models.
pub fn load_models(path: &Path) -> Result<Models, IdentError> {
    let bar = spinner(&format!("deriving the model of {}", path.display()));
    let (spec, urdf) = Spec::load(path).map_err(|e| IdentError::new(e.message()))?;
    let full = derive(&urdf, &spec).map_err(|e| IdentError::new(e.message()))?;
    let mut base = derive(&urdf, &spec).map_err(|e| IdentError::new(e.message()))?;
    let bp = base_parameters(&mut base).map_err(|e| {
        IdentError::new(format!(
            "{}: base parameters: {}",
            path.display(),
            e.message()
        ))
    })?;
    reduce(&mut base, bp);
    bar.finish_and_clear();
    Ok(Models {
        spec,
        urdf,
        full: SpecModel::new(full),
        base: SpecModel::new(base),
    })
}

fn write(path: &Path, text: &str) -> Result<(), IdentError> {
    dynreg_codegen::write_atomically(path, text)
        .map_err(|e| IdentError::new(format!("{}: {e}", path.display())))
}

fn read_params(path: &Path) -> Result<ParamsFile, IdentError> {
    let text = dynreg_codegen::read::read_to_string_capped(path, 64 << 20, "parameter file")
        .map_err(|e| IdentError::new(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| IdentError::new(format!("{}: {e}", path.display())))
}

/// Runs the command line.
pub fn run(cli: Cli) -> Result<(), IdentError> {
    match cli.command {
        Command::Excite(a) => excite(a),
        Command::Estimate(a) => estimate(a),
        Command::Validate(a) => validate_cmd(a),
        Command::Export(a) => export_cmd(a),
    }
}

fn excite(a: ExciteArgs) -> Result<(), IdentError> {
    let models = load_models(&a.spec)?;
    let limits = limits_from_urdf(&models.urdf, a.torque_limits)?;
    let config = ExcitationConfig {
        base_frequency: a.base_frequency,
        harmonics: a.harmonics,
        evaluations: a.evaluations,
        seed: a.seed,
        criterion: if a.log_det {
            Criterion::LogDet
        } else {
            Criterion::Condition
        },
        ..ExcitationConfig::default()
    };
    if !(a.rate > 0.0 && a.rate.is_finite() && a.periods > 0.0 && a.periods.is_finite()) {
        return Err(IdentError::new("--rate and --periods must be positive"));
    }
    let bar = ProgressBar::new(config.evaluations as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "excitation design {bar:40} {pos}/{len} evaluations {elapsed}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let ex = design(&models.base, &limits, &config, &|k| {
        bar.set_position(k as u64)
    })?;
    bar.finish_and_clear();
    println!(
        "{}: {} base parameters, {} joints, {} harmonics at {} Hz",
        a.spec.display(),
        models.base.num_params(),
        models.base.dof(),
        config.harmonics,
        config.base_frequency
    );
    println!(
        "condition number of the scaled base regressor: {:.3} before, {:.3} after ({} evaluations)",
        ex.condition_initial, ex.condition, ex.evaluations
    );
    if ex.torque_scale < 1.0 {
        println!(
            "amplitudes scaled by {:.3} for the torque limits",
            ex.torque_scale
        );
    }
    let samples = ex.trajectory.samples(a.rate, a.periods);
    write(&a.output, &to_csv(&samples))?;
    println!("wrote {} ({} samples)", a.output.display(), samples.len());
    if let Some(path) = &a.coefficients {
        let text = serde_json::to_string_pretty(&ex.trajectory)
            .map_err(|e| IdentError::new(e.to_string()))?;
        write(path, &text)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The log at `path` as samples for `model`, with the pre-processing of `pre`.
fn load_samples(
    path: &Path,
    model: &dyn Model,
    pre: &PreprocessArgs,
) -> Result<Samples, IdentError> {
    let log = read_log(path, model.dof(), true)?;
    if !log.ignored.is_empty() {
        eprintln!(
            "{}: ignoring columns {}",
            path.display(),
            log.ignored.join(", ")
        );
    }
    let samples = prepare(&log, &pre.config())?;
    check_enough(&log.file, samples.len(), model.dof(), model.num_params())?;
    Ok(samples)
}

fn print_table(e: &Estimate) {
    println!(
        "{:>4}  {:>14} {:>12} {:>9}  name",
        "#", "value", "std dev", "rel %"
    );
    for (k, name) in e.names.iter().enumerate() {
        let rel = e.relative_std_dev()[k] * 100.0;
        println!(
            "{k:>4}  {:>14.6e} {:>12.3e} {:>9.3}  {name}",
            e.values[k], e.std_dev[k], rel
        );
    }
}

fn estimate(a: EstimateArgs) -> Result<(), IdentError> {
    let models = load_models(&a.spec)?;
    let samples = load_samples(&a.log, &models.base, &a.preprocess)?;
    let bar = spinner("stacking the regressor");
    let st = stack(&models.base, &samples);
    bar.finish_and_clear();
    let weighting = if a.ordinary {
        Weighting::Ordinary
    } else {
        Weighting::PerJoint
    };
    let est = least_squares(
        &st,
        &samples.stacked_tau()?,
        &models.base.param_names(),
        weighting,
    )?;
    println!(
        "{}: {} samples, {} base parameters, {} least squares",
        a.log.display(),
        samples.len(),
        est.values.len(),
        if est.weighted { "weighted" } else { "ordinary" }
    );
    print_table(&est);
    let joints = models.base.joint_names();
    println!("condition number (scaled): {:.3}", est.condition);
    for (j, name) in joints.iter().enumerate() {
        println!(
            "joint {name}: residual RMS {:.4e}, noise std {:.4e}",
            est.residual_rms[j], est.noise_std[j]
        );
    }
    let mut consistent_table = None;
    if a.consistent {
        let bar = spinner("physically consistent fit");
        let full_st = stack(&models.full, &samples);
        let fit = consistent::fit(
            &full_st,
            &samples,
            &models.full.param_kinds(),
            &models.full.nominal(),
            &est.noise_std,
            &ConsistentConfig::default(),
        )?;
        bar.finish_and_clear();
        let unconstrained = predict(&st, &est.values);
        let constrained = predict(&full_st, &fit.lambda);
        let n = models.base.dof();
        println!(
            "physically consistent fit: {} iterations{}, smallest pseudo-inertia eigenvalue {:.3e}",
            fit.iterations,
            if fit.converged {
                ""
            } else {
                " (the cap: the fit is consistent but may not be the best one)"
            },
            fit.min_eigenvalues
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        );
        for (j, name) in joints.iter().enumerate() {
            let gap = (0..samples.len())
                .map(|k| (constrained[k * n + j] - unconstrained[k * n + j]).powi(2))
                .sum::<f64>()
                / samples.len() as f64;
            println!(
                "joint {name}: consistent vs unconstrained prediction RMS {:.4e}",
                gap.sqrt()
            );
        }
        consistent_table = Some(ParamTable {
            names: models.full.param_names(),
            values: fit.lambda,
            std_dev: Vec::new(),
        });
    }
    if let Some(path) = &a.output {
        let file = ParamsFile {
            spec: a.spec.display().to_string(),
            base: ParamTable {
                names: est.names.clone(),
                values: est.values.clone(),
                std_dev: est.std_dev.clone(),
            },
            noise_std: est.noise_std.clone(),
            residual_rms: est.residual_rms.clone(),
            condition: est.condition,
            consistent: consistent_table,
        };
        let text =
            serde_json::to_string_pretty(&file).map_err(|e| IdentError::new(e.to_string()))?;
        write(path, &text)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The values of `table` for `model`, matched by name (never by position).
fn values_for(model: &dyn Model, table: &ParamTable, file: &Path) -> Result<Vec<f64>, IdentError> {
    model
        .param_names()
        .iter()
        .map(|name| {
            table
                .names
                .iter()
                .position(|n| n == name)
                .map(|i| table.values[i])
                .ok_or_else(|| {
                    IdentError::new(format!(
                        "{}: no value for parameter `{name}` (estimated for another spec?)",
                        file.display()
                    ))
                })
        })
        .collect()
}

fn validate_cmd(a: ValidateArgs) -> Result<(), IdentError> {
    let models = load_models(&a.spec)?;
    let params = read_params(&a.params)?;
    let (model, table): (&SpecModel, &ParamTable) = if a.consistent {
        let t = params.consistent.as_ref().ok_or_else(|| {
            IdentError::new(format!(
                "{}: no consistent parameters (run estimate --consistent)",
                a.params.display()
            ))
        })?;
        (&models.full, t)
    } else {
        (&models.base, &params.base)
    };
    let lambda = values_for(model, table, &a.params)?;
    let samples = load_samples(&a.log, model, &a.preprocess)?;
    let v = validate(model, &lambda, &samples)?;
    println!(
        "{}: {} samples predicted with {} ({})",
        a.log.display(),
        samples.len(),
        a.params.display(),
        if a.consistent {
            "consistent full λ"
        } else {
            "base parameters"
        }
    );
    println!("{:<24} {:>12} {:>12} {:>9}", "joint", "RMS", "max", "R²");
    let joints = model.joint_names();
    for (j, name) in joints.iter().enumerate() {
        println!(
            "{name:<24} {:>12.4e} {:>12.4e} {:>9.5}",
            v.rms[j], v.max[j], v.r2[j]
        );
    }
    if let Some(dir) = &a.plots {
        std::fs::create_dir_all(dir)
            .map_err(|e| IdentError::new(format!("{}: {e}", dir.display())))?;
        for (file, doc) in plots(&joints, &samples, &v, "validation") {
            write(&dir.join(file), &doc)?;
        }
        println!("wrote {} plots into {}", joints.len(), dir.display());
    }
    Ok(())
}

fn export_cmd(a: ExportArgs) -> Result<(), IdentError> {
    let models = load_models(&a.spec)?;
    let params = read_params(&a.params)?;
    let table = params.consistent.as_ref().ok_or_else(|| {
        IdentError::new(format!(
            "{}: no consistent parameters: export writes the physically consistent fit (run \
             estimate --consistent)",
            a.params.display()
        ))
    })?;
    let lambda = values_for(&models.full, table, &a.params)?;
    let spec_text = dynreg_codegen::read::read_to_string_capped(&a.spec, 1 << 20, "spec file")
        .map_err(|e| IdentError::new(format!("{}: {e}", a.spec.display())))?;
    let merged = spec_text
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("standard_bodies").and_then(toml::Value::as_bool))
        .unwrap_or(false);
    let kinds = models.full.param_kinds();
    let (inertials, removed) = export::inertials(&models.urdf, &lambda, &kinds, merged)?;
    let urdf_text =
        dynreg_codegen::read::read_to_string_capped(&models.spec.urdf_path, 64 << 20, "URDF")
            .map_err(|e| IdentError::new(format!("{}: {e}", models.spec.urdf_path.display())))?;
    let new_urdf = export::rewrite_urdf(&urdf_text, &inertials, &removed)?;
    write(&a.urdf, &new_urdf)?;
    println!(
        "wrote {} ({} inertials replaced, {} merged into their body)",
        a.urdf.display(),
        inertials.len(),
        removed.len()
    );
    if let Some(toml_path) = &a.toml {
        let relative = relative_to(&a.urdf, toml_path);
        let text = export::rewrite_spec(
            &spec_text,
            &a.spec.display().to_string(),
            &relative,
            &models.full.joint_names(),
            &lambda,
            &kinds,
        )?;
        write(toml_path, &text)?;
        println!("wrote {}", toml_path.display());
    }
    Ok(())
}

/// `target` as the spec at `from` should name it: relative to its folder when both are in the
/// same folder, otherwise as given (absolute if it was).
fn relative_to(target: &Path, from: &Path) -> String {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let (t, f) = (abs(target), abs(from));
    match (t.parent(), f.parent(), t.file_name()) {
        (Some(a), Some(b), Some(name)) if a == b => name.to_string_lossy().into_owned(),
        _ => t.display().to_string(),
    }
}

/// The trajectory of a coefficients file (for scripts that want to resample it).
pub fn read_coefficients(path: &Path) -> Result<Fourier, IdentError> {
    let text = dynreg_codegen::read::read_to_string_capped(path, 16 << 20, "coefficients file")
        .map_err(|e| IdentError::new(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text).map_err(|e| IdentError::new(format!("{}: {e}", path.display())))
}
