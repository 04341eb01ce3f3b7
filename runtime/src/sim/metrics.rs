//! Error and effort metrics over time windows of a recorded run.

use crate::manipulator::Vector;
use crate::sim::Record;

/// Metrics of one window [t0, t1] of a run (the samples inside it, equally weighted).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowMetrics {
    /// Window start (s).
    pub t0: f64,
    /// Window end (s).
    pub t1: f64,
    /// Samples in the window.
    pub samples: usize,
    /// RMS of ‖z − r‖ (task units).
    pub task_rms: f64,
    /// Max of ‖z − r‖.
    pub task_max: f64,
    /// RMS of ‖q − q_d‖ (rad).
    pub joint_rms: f64,
    /// Max of ‖q − q_d‖.
    pub joint_max: f64,
    /// Max over the window of the largest |τᵢ|.
    pub peak_torque: f64,
    /// ‖λ̂ − λ_ref‖ at the window's last sample, if a reference λ was given.
    pub final_parameter_error: Option<f64>,
    /// Samples whose controller status was not ok.
    pub flagged: usize,
}

/// Metrics of the samples with t0 ≤ t ≤ t1; `lambda_ref` (P) gives the parameter error.
pub fn window<const N: usize, const P: usize>(
    records: &[Record<N, P>],
    t0: f64,
    t1: f64,
    lambda_ref: Option<&Vector<P>>,
) -> WindowMetrics {
    let mut m = WindowMetrics {
        t0,
        t1,
        samples: 0,
        task_rms: 0.0,
        task_max: 0.0,
        joint_rms: 0.0,
        joint_max: 0.0,
        peak_torque: 0.0,
        final_parameter_error: None,
        flagged: 0,
    };
    let eps = 1e-9 * t1.abs().max(1.0);
    let mut last = None;
    for r in records
        .iter()
        .filter(|r| r.t >= t0 - eps && r.t <= t1 + eps)
    {
        let e = r.task_error();
        let j = r.joint_error();
        m.samples += 1;
        m.task_rms += e * e;
        m.joint_rms += j * j;
        m.task_max = m.task_max.max(e);
        m.joint_max = m.joint_max.max(j);
        m.peak_torque = m.peak_torque.max(r.torque.amax());
        m.flagged += usize::from(!r.status.is_ok());
        last = Some(r);
    }
    if m.samples > 0 {
        m.task_rms = (m.task_rms / m.samples as f64).sqrt();
        m.joint_rms = (m.joint_rms / m.samples as f64).sqrt();
    }
    if let (Some(r), Some(l)) = (last, lambda_ref) {
        m.final_parameter_error = Some((r.lambda_hat - l).norm());
    }
    m
}
