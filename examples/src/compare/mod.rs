//! Side-by-side comparison of the control laws on any generated robot.
//!
//! Any law on any robot is one call; change the robot type or the [`Law`] value:
//!
//! ```no_run
//! use dynreg_examples::compare::{self, Law, Tuning};
//! use dynreg_robots::ur5::Ur5; // or planar2::Planar2, panda::Panda, ur5_standard::Ur5Standard, ...
//!
//! let scenario = &compare::scenarios(&Ur5, 10.0)[0];
//! let trace = compare::run_law(
//!     Law::SlotineLi,
//!     &Ur5,
//!     &scenario.plant(&Ur5),
//!     &scenario.case,
//!     &Tuning::default(),
//!     false,
//! )
//! .unwrap();
//! println!("{:?}", compare::Metrics::of(&trace, scenario.case.lambda_final.as_ref()));
//! ```
//!
//! - [`profile`]: what is derived from the model (home pose, payload, gain scaling).
//! - [`laws`]: [`Law`] and the shared [`Tuning`]; builds sampled or continuous controllers.
//! - [`run`]: trajectories, scenarios, the runner, metrics.
//! - [`planar`]: the point-mass payload planar2's model cannot represent (paper's §5 too).
//! - [`sweep`]: the Monte-Carlo robustness sweep (rayon).
//! - [`report`]: markdown tables and SVG plots.

pub mod laws;
pub mod planar;
pub mod profile;
pub mod report;
pub mod run;
pub mod sweep;

pub use laws::{Law, Tuning};
pub use run::{
    Case, Measurement, Metrics, Motion, Sampling, Scenario, Trace, Trajectory, run_law, scenarios,
};

use dynreg::Manipulator;
use rayon::prelude::*;

/// One cell of the comparison.
#[derive(Clone, Debug)]
pub struct Row<const N: usize, const P: usize> {
    /// Robot name.
    pub robot: &'static str,
    /// Scenario name.
    pub scenario: String,
    /// Law.
    pub law: Law,
    /// Metrics, or why the run failed.
    pub result: Result<Metrics, String>,
    /// The trace (kept for plots).
    pub trace: Option<Trace<N, P>>,
}

/// Runs every law of `laws` on every scenario of `scenarios` for `model`, in parallel (no
/// timing: see [`step_times`]).
pub fn compare<M, const N: usize, const P: usize>(
    model: &M,
    scenarios: &[Scenario<N, P>],
    laws: &[Law],
    tuning: &Tuning,
) -> Vec<Row<N, P>>
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let jobs: Vec<(usize, Law)> = (0..scenarios.len())
        .flat_map(|s| laws.iter().map(move |&l| (s, l)))
        .collect();
    let run_one = |&(s, law): &(usize, Law)| {
        let sc = &scenarios[s];
        let result = run_law(law, model, &sc.plant(model), &sc.case, tuning, false);
        Row {
            robot: M::NAME,
            scenario: sc.case.name.clone(),
            law,
            result: result
                .as_ref()
                .map(|t| Metrics::of(t, sc.case.lambda_final.as_ref()))
                .map_err(Clone::clone),
            trace: result.ok(),
        }
    };
    jobs.par_iter().map(run_one).collect()
}

/// Mean controller step time (µs) of each law on `scenario` shortened to `seconds`, run one
/// after another so that no other run competes for the core.
pub fn step_times<M, const N: usize, const P: usize>(
    model: &M,
    scenario: &Scenario<N, P>,
    laws: &[Law],
    tuning: &Tuning,
    seconds: f64,
) -> Vec<(Law, Option<f64>)>
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let mut case = scenario.case.clone();
    case.duration = seconds;
    laws.iter()
        .map(|&law| {
            let trace = run_law(law, model, &scenario.plant(model), &case, tuning, true);
            (law, trace.ok().and_then(|t| t.step_time_us))
        })
        .collect()
}
