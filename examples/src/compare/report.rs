//! Markdown tables and SVG plots of a comparison.

use super::Row;
use super::laws::Law;
use super::sweep::SweepOutcome;
use crate::svg::{self, Plot, Series};
use std::fmt::Write as _;
use std::path::Path;

const COLORS: [&str; 7] = [
    "black", "#1f77b4", "#aec7e8", "#d62728", "#ff9896", "#2ca02c", "#98df8a",
];

fn color(law: Law) -> &'static str {
    let i = Law::ALL.iter().position(|&l| l == law).unwrap_or(0);
    COLORS[i % COLORS.len()]
}

fn sci(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2e}")
    } else {
        "—".into()
    }
}

/// The header of [`table_rows`].
pub const TABLE_HEADER: &str = "| robot | scenario | law | RMS ‖q−q_d‖ (rad) | max ‖q−q_d‖ (rad) \
| final RMS (rad) | RMS tip (mm) | max tip (mm) | ‖λ̂−λ‖/‖λ‖ end | peak τ (N·m) | D̂ fallbacks |\n\
|---|---|---|---|---|---|---|---|---|---|---|\n";

/// One markdown row per run.
pub fn table_rows<const N: usize, const P: usize>(rows: &[Row<N, P>]) -> String {
    let mut s = String::new();
    for r in rows {
        match &r.result {
            Ok(m) if m.finite && m.diverged_at.is_some() => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | ran away at t = {:.2} s | | | | | | {:.1} | {} |",
                    r.robot,
                    r.scenario,
                    r.law.name(),
                    m.diverged_at.unwrap_or(f64::NAN),
                    m.peak_torque,
                    m.fallbacks,
                );
            }
            Ok(m) if m.finite => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {} | {:.1} | {} |",
                    r.robot,
                    r.scenario,
                    r.law.name(),
                    sci(m.joint_rms),
                    sci(m.joint_max),
                    sci(m.final_joint_rms),
                    1e3 * m.task_rms,
                    1e3 * m.task_max,
                    m.parameter_error.map_or("—".into(), |e| format!("{e:.3}")),
                    m.peak_torque,
                    m.fallbacks,
                );
            }
            Ok(_) => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | not finite | | | | | | | |",
                    r.robot,
                    r.scenario,
                    r.law.name()
                );
            }
            Err(e) => {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | failed: {e} | | | | | | | |",
                    r.robot,
                    r.scenario,
                    r.law.name()
                );
            }
        }
    }
    s
}

/// Step times as a markdown table.
pub fn step_time_table(robot: &str, times: &[(Law, Option<f64>)]) -> String {
    let mut s = String::from("| robot | law | controller step (µs) |\n|---|---|---|\n");
    for (law, t) in times {
        let _ = writeln!(
            s,
            "| {robot} | {} | {} |",
            law.name(),
            t.map_or("—".into(), |t| format!("{t:.1}"))
        );
    }
    s
}

/// The sweep as a markdown table.
pub fn sweep_table(robot: &str, outcomes: &[SweepOutcome], tolerance: f64) -> String {
    let mut s = format!(
        "| robot | law | runs | bounded | converged (final RMS < {tolerance:.0e} rad) | median final RMS (rad) |\n|---|---|---|---|---|---|\n"
    );
    for o in outcomes {
        let _ = writeln!(
            s,
            "| {robot} | {} | {} | {:.0} % | {:.0} % | {} |",
            o.law.name(),
            o.runs,
            100.0 * o.bounded as f64 / o.runs.max(1) as f64,
            100.0 * o.converged as f64 / o.runs.max(1) as f64,
            sci(o.median_final_error),
        );
    }
    s
}

/// Plots ‖q − q_d‖(t) of every law of one scenario (log scale) to `path`.
pub fn error_plot<const N: usize, const P: usize>(
    path: &Path,
    title: &str,
    rows: &[&Row<N, P>],
) -> std::io::Result<()> {
    let series: Vec<Series<'_>> = rows
        .iter()
        .filter_map(|r| {
            let t = r.trace.as_ref()?;
            Some(Series {
                label: r.law.name(),
                points: t
                    .samples
                    .iter()
                    .map(|s| (s.t, (s.q - s.q_desired).norm()))
                    .collect(),
                color: color(r.law),
                dotted: r.law.is_robust(),
            })
        })
        .collect();
    let doc = svg::render(
        &Plot {
            title,
            x_label: "t (s)",
            y_label: "‖q − q_d‖ (rad)",
            log_y: true,
        },
        &series,
    );
    std::fs::write(path, doc)
}

/// Plots λ̂ᵢ(t) of one run (every entry, relative to `reference`: λ̂ᵢ/λᵢ) to `path`.
pub fn parameter_plot<const N: usize, const P: usize>(
    path: &Path,
    title: &str,
    rows: &[&Row<N, P>],
    entry: usize,
    reference: f64,
) -> std::io::Result<()> {
    let series: Vec<Series<'_>> = rows
        .iter()
        .filter_map(|r| {
            let t = r.trace.as_ref()?;
            Some(Series {
                label: r.law.name(),
                points: t
                    .samples
                    .iter()
                    .map(|s| (s.t, s.lambda_hat[entry] / reference))
                    .collect(),
                color: color(r.law),
                dotted: r.law.is_robust(),
            })
        })
        .collect();
    let doc = svg::render(
        &Plot {
            title,
            x_label: "t (s)",
            y_label: "λ̂ / λ",
            log_y: false,
        },
        &series,
    );
    std::fs::write(path, doc)
}
