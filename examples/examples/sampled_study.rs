//! Where the sampled Nam law's residual on the paper's example comes from: one factor at a
//! time at each sample period.
//!
//! `cargo run --release --example sampled_study [-- H...]` (periods in s, default 2e-3 1e-3
//! 5e-4) prints, per run, RMS ‖z − r‖ over 15–20 s (r = G(q_d), q_d the sampled loop's model
//! trajectory), ‖λ̂(20) − λ‖, max ‖q_d − q_d,cont‖ over 15–20 s (the sampled model trajectory
//! against the continuous-time one) and RMS ‖z − r_cont‖ (the plant against the continuous-time
//! model trajectory). Every run: the plant at the truth [3.5, 32], κ = 1000 from λ̂(0) = [3, 30],
//! or κ = 0 at λ̂ = λ to isolate the plant between samples from the adaptation.

use dynreg::Vector;
use dynreg::control::law::Discretization;
use dynreg::control::nam::{AdaptationForm, DiscreteUpdate, EvaluationPoint};
use dynreg::sim::{self, Run};
use dynreg_examples::scenario;

struct Variant {
    label: &'static str,
    kappa: f64,
    at_truth: bool,
    update: DiscreteUpdate,
    point: EvaluationPoint,
    discretization: Discretization,
}

const fn variant(
    label: &'static str,
    kappa: f64,
    at_truth: bool,
    update: DiscreteUpdate,
    point: EvaluationPoint,
    discretization: Discretization,
) -> Variant {
    Variant {
        label,
        kappa,
        at_truth,
        update,
        point,
        discretization,
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    use DiscreteUpdate::{ForwardEuler, Implicit};
    use Discretization::{HeldInput, SampledLoop};
    use EvaluationPoint::{PredictedMidpoint, Sample};
    let periods: Vec<f64> = {
        let args: Vec<String> = std::env::args().skip(1).collect();
        if args.is_empty() {
            vec![2e-3, 1e-3, 5e-4]
        } else {
            args.iter()
                .map(|a| a.parse::<f64>().map_err(|e| format!("period {a:?}: {e}")))
                .collect::<Result<_, _>>()?
        }
    };
    let variants = [
        variant(
            "adaptive, torque at the sample",
            1000.0,
            false,
            Implicit,
            Sample,
            SampledLoop,
        ),
        variant(
            "adaptive, torque at the midpoint",
            1000.0,
            false,
            Implicit,
            PredictedMidpoint,
            SampledLoop,
        ),
        variant(
            "lambda known, torque at the sample",
            0.0,
            true,
            Implicit,
            Sample,
            SampledLoop,
        ),
        variant(
            "lambda known, torque at the midpoint",
            0.0,
            true,
            Implicit,
            PredictedMidpoint,
            SampledLoop,
        ),
        variant(
            "adaptive, sample, forward Euler",
            1000.0,
            false,
            ForwardEuler,
            Sample,
            SampledLoop,
        ),
        variant(
            "adaptive, midpoint, forward Euler",
            1000.0,
            false,
            ForwardEuler,
            PredictedMidpoint,
            SampledLoop,
        ),
        variant(
            "adaptive, sample, held-input filters",
            1000.0,
            false,
            Implicit,
            Sample,
            HeldInput,
        ),
        variant(
            "adaptive, midpoint, held-input filters",
            1000.0,
            false,
            Implicit,
            PredictedMidpoint,
            HeldInput,
        ),
    ];
    let config = scenario::paper_sim_config();
    let continuous = scenario::adaptive(AdaptationForm::Direct, &config)?;
    let truth = scenario::paper_truth();
    println!(
        "{:<40} {:>10} {:>10} {:>12} {:>12}",
        "run", "rms z-r", "|dlam|", "max qd-qd_c", "rms z-r_c"
    );
    for h in periods {
        println!("h = {h} s");
        for v in &variants {
            let mut cfg = scenario::paper_config(v.kappa, AdaptationForm::Direct);
            if v.at_truth {
                cfg.lambda_hat0 = truth;
                cfg.fallback_lambda = truth;
            }
            cfg.update = v.update;
            cfg.evaluation_point = v.point;
            let run = scenario::sampled(cfg, h, v.discretization, &config)?;
            println!("{}", row(v.label, &run, &continuous, &truth));
        }
    }
    Ok(())
}

fn row(label: &str, run: &Run<2, 2>, continuous: &Run<2, 2>, truth: &Vector<2>) -> String {
    let late = sim::window(&run.records, 15.0, 20.0, None);
    let parameter_error = run
        .records
        .last()
        .map_or(f64::NAN, |r| (r.lambda_hat - truth).norm());
    let (mut model_gap, mut sum, mut count) = (0.0_f64, 0.0, 0.0);
    for (s, c) in run.records.iter().zip(&continuous.records) {
        if s.t >= 15.0 - 1e-9 {
            model_gap = model_gap.max((s.q_desired - c.q_desired).norm());
            sum += (s.z - c.r).norm_squared();
            count += 1.0;
        }
    }
    format!(
        "{label:<40} {:>10.3e} {:>10.3e} {:>12.3e} {:>12.3e}",
        late.task_rms,
        parameter_error,
        model_gap,
        (sum / count).sqrt()
    )
}
