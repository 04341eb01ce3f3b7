//! Identification of the UR5 and the Panda on simulated data: design an excitation, log it on the
//! arm with perturbed "true" parameters and realistic sensor noise, identify the base parameters
//! (weighted least squares) and a physically consistent full λ, validate on another trajectory.
//! Tables on stdout, plots and CSV files in out/identify/.
//!
//! `cargo run --release --example identify`

use dynreg::Manipulator;
use dynreg::control::robust::PhysicalSet;
use dynreg_ident::consistent::{self, ConsistentConfig};
use dynreg_ident::estimate::{Weighting, least_squares, predict, stack};
use dynreg_ident::excite::{ExcitationConfig, condition_of, design, random_trajectory};
use dynreg_ident::filter::{Preprocess, prepare};
use dynreg_ident::fourier::limits_from_urdf;
use dynreg_ident::study::{SensorNoise, exact, measured};
use dynreg_ident::validate::{plots, validate};
use dynreg_ident::{Model, generated, log::to_csv};
use dynreg_robots::{
    panda::Panda, panda_base::PandaBase, ur5_base::Ur5Base, ur5_standard::Ur5Standard,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

/// Logging rate of the simulated arm (Hz) and how many excitation periods are logged.
const RATE: f64 = 1000.0;
const PERIODS: f64 = 2.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    run(
        "ur5",
        &generated(Ur5Base),
        &generated(Ur5Standard),
        &Ur5Base::BASE_FROM_FULL
            .iter()
            .map(|r| r.to_vec())
            .collect::<Vec<_>>(),
        |l| {
            PhysicalSet::from_kinds(&Ur5Standard::PARAM_KINDS, 0.0)
                .contains(&dynreg::Vector::<60>::from_column_slice(l))
        },
    )?;
    run(
        "panda",
        &generated(PandaBase),
        &generated(Panda),
        &PandaBase::BASE_FROM_FULL
            .iter()
            .map(|r| r.to_vec())
            .collect::<Vec<_>>(),
        |l| {
            PhysicalSet::from_kinds(&Panda::PARAM_KINDS, 0.0)
                .contains(&dynreg::Vector::<70>::from_column_slice(l))
        },
    )?;
    Ok(())
}

fn spinner(message: String) -> ProgressBar {
    let bar = ProgressBar::new_spinner();
    bar.set_message(message);
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

fn run(
    name: &str,
    base: &dyn Model,
    full: &dyn Model,
    base_from_full: &[Vec<f64>],
    physical: impl Fn(&[f64]) -> bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new("out/identify").join(name);
    std::fs::create_dir_all(&dir)?;
    let urdf = dynreg_codegen::model::load_urdf(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../robots/{name}/robot.urdf")),
    )?;
    let limits = limits_from_urdf(&urdf, false)?;
    let config = ExcitationConfig::default();
    println!(
        "== {name}: {} joints, {} base parameters of {} standard ones",
        base.dof(),
        base.num_params(),
        full.num_params()
    );

    // 1. Excitation.
    let bar = ProgressBar::new(config.evaluations as u64);
    bar.set_style(ProgressStyle::with_template(
        "excitation design {bar:40} {pos}/{len} {elapsed}",
    )?);
    let started = std::time::Instant::now();
    let ex = design(base, &limits, &config, &|k| bar.set_position(k as u64))?;
    bar.finish_and_clear();
    let random = random_trajectory(base, &limits, &config, 1000, true)?;
    println!(
        "excitation: cond {:.2} (best random start {:.2}, a random trajectory within the same limits {:.2}) in {:.1} s",
        ex.condition,
        ex.condition_initial,
        condition_of(base, &random, config.samples),
        started.elapsed().as_secs_f64()
    );
    std::fs::write(
        dir.join("excitation.csv"),
        to_csv(&ex.trajectory.samples(100.0, 1.0)),
    )?;
    std::fs::write(
        dir.join("excitation.json"),
        serde_json::to_string_pretty(&ex.trajectory)?,
    )?;

    // 2. The "true" arm and its log.
    let truth = consistent::perturbed(&full.param_kinds(), &full.nominal(), 0.1, 7);
    let beta: Vec<f64> = base_from_full
        .iter()
        .map(|row| row.iter().zip(&truth).map(|(k, x)| k * x).sum())
        .collect();
    let noise = SensorNoise {
        encoder_bits: 20,
        torque_fraction: 0.01,
        seed: 11,
    };
    let (log, sigma) = measured(
        &exact(full, &truth, &ex.trajectory, RATE, PERIODS),
        &noise,
        "excitation log",
    );
    let pre = Preprocess {
        cutoff: Some(5.0),
        order: 4,
        decimate: 10,
        filter_torque: false,
    };
    let samples = prepare(&log, &pre)?;

    // 3. Estimate.
    let st = stack(base, &samples);
    let est = least_squares(
        &st,
        &samples.stacked_tau()?,
        &base.param_names(),
        Weighting::PerJoint,
    )?;
    println!(
        "weighted least squares on {} samples, condition number {:.2}",
        samples.len(),
        est.condition
    );
    println!(
        "{:>3} {:>13} {:>13} {:>10} {:>8} {:>7}  name",
        "#", "truth", "estimate", "std dev", "rel %", "err/σ"
    );
    let rel = est.relative_std_dev();
    let (mut well, mut inside) = (0, 0);
    for k in 0..est.values.len() {
        let z = (est.values[k] - beta[k]) / est.std_dev[k];
        if rel[k] < 0.01 {
            well += 1;
            inside += usize::from(z.abs() <= 3.0);
        }
        println!(
            "{k:>3} {:>13.6e} {:>13.6e} {:>10.3e} {:>8.3} {:>7.2}  {}",
            beta[k],
            est.values[k],
            est.std_dev[k],
            100.0 * rel[k],
            z,
            est.names[k]
        );
    }
    println!(
        "well excited (rel. std dev < 1 %): {well} of {}, {inside} of them within 3σ of the truth",
        est.values.len()
    );

    // 4. Physically consistent fit.
    let bar = spinner("physically consistent fit".into());
    let full_st = stack(full, &samples);
    let fit = consistent::fit(
        &full_st,
        &samples,
        &full.param_kinds(),
        &full.nominal(),
        &est.noise_std,
        &ConsistentConfig::default(),
    )?;
    bar.finish_and_clear();
    let (a, b) = (predict(&st, &est.values), predict(&full_st, &fit.lambda));
    let gap = ((&a - &b).norm_squared() / a.len() as f64).sqrt();
    println!(
        "consistent fit: {} iterations, passes the physical-consistency check: {}, smallest pseudo-inertia eigenvalue {:.2e}, torque prediction RMS {:.3e} from the unconstrained fit",
        fit.iterations,
        physical(&fit.lambda),
        fit.min_eigenvalues
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min),
        gap
    );

    // 5. Validation on another trajectory.
    let other = random_trajectory(base, &limits, &config, 2024, false)?;
    let noise_v = SensorNoise { seed: 12, ..noise };
    let (vlog, _) = measured(
        &exact(full, &truth, &other, RATE, 1.0),
        &noise_v,
        "validation log",
    );
    let vsamples = prepare(&vlog, &pre)?;
    let v = validate(base, &est.values, &vsamples)?;
    let vc = validate(full, &fit.lambda, &vsamples)?;
    println!(
        "{:<26} {:>11} {:>11} {:>11} {:>9} {:>11}",
        "validation, joint", "noise σ", "RMS", "max", "R²", "RMS consist."
    );
    let joints = base.joint_names();
    for (j, joint) in joints.iter().enumerate() {
        println!(
            "{joint:<26} {:>11.4e} {:>11.4e} {:>11.4e} {:>9.6} {:>11.4e}",
            sigma[j], v.rms[j], v.max[j], v.r2[j], vc.rms[j]
        );
    }
    for (file, doc) in plots(&joints, &vsamples, &v, &format!("{name} validation")) {
        std::fs::write(dir.join(file), doc)?;
    }
    println!("wrote {}", dir.display());
    Ok(())
}
