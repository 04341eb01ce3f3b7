//! dynreg-ident: identification of a robot's dynamic parameters on the generated regressor.
//!
//! The pipeline, one module each:
//!
//! | step | module |
//! |---|---|
//! | the model, generated (`Manipulator<N, P>`) or a robot.toml evaluated numerically | [`model`]: [`Model`], [`generated`], [`SpecModel`] |
//! | an exciting trajectory: finite Fourier series within the joint limits, optimized for the condition number of the scaled base regressor | [`fourier`], [`excite`] |
//! | logged data: CSV with errors naming file, line and column; zero-phase low-pass, differentiation, decimation | [`log`], [`filter`] |
//! | the stacked regressor; ordinary and weighted least squares, standard deviations, residuals | [`estimate`] |
//! | physically consistent parameters: log-Cholesky coordinates, Levenberg–Marquardt | [`consistent`] |
//! | validation on another log: RMS, max, R² per joint, SVG plots | [`validate`], [`svg`] |
//! | URDF `<inertial>` values and robot.toml nominal values | [`export`] |
//! | simulated logs with encoder quantization and torque noise | [`study`] |
//!
//! The command line `dynreg-ident` (excite, estimate, validate, export) runs all of it on any
//! robot.toml; see docs/identification.md.
#![warn(missing_docs, missing_debug_implementations)]

pub mod cli;
pub mod consistent;
pub mod estimate;
pub mod excite;
pub mod export;
pub mod filter;
pub mod fourier;
pub mod log;
pub mod model;
pub mod study;
pub mod svg;
pub mod validate;

pub use model::{Generated, Model, SpecModel, generated};

/// An identification failure, with a message that names what is wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct IdentError {
    message: String,
}

impl IdentError {
    /// An error with this message.
    pub fn new(message: impl Into<String>) -> Self {
        IdentError {
            message: message.into(),
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        &self.message
    }
}

impl std::fmt::Display for IdentError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for IdentError {}

/// Joint states (and optionally torques) at sample times: row k of each is sample k, N entries
/// in the model's joint order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    /// Times (s), strictly increasing.
    pub t: Vec<f64>,
    /// Positions.
    pub q: Vec<Vec<f64>>,
    /// Velocities.
    pub qd: Vec<Vec<f64>>,
    /// Accelerations.
    pub qdd: Vec<Vec<f64>>,
    /// Measured torques, when known.
    pub tau: Option<Vec<Vec<f64>>>,
}

impl Samples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The torques stacked as the regressor is (row k·N + j), or an error when absent.
    pub fn stacked_tau(&self) -> Result<nalgebra::DVector<f64>, IdentError> {
        let tau = self
            .tau
            .as_ref()
            .ok_or_else(|| IdentError::new("the samples hold no measured torques"))?;
        Ok(nalgebra::DVector::from_iterator(
            tau.iter().map(Vec::len).sum(),
            tau.iter().flatten().copied(),
        ))
    }

    /// Every `step`-th sample, starting with the first.
    pub fn decimated(&self, step: usize) -> Samples {
        let step = step.max(1);
        let pick = |v: &Vec<Vec<f64>>| v.iter().step_by(step).cloned().collect::<Vec<_>>();
        Samples {
            t: self.t.iter().step_by(step).copied().collect(),
            q: pick(&self.q),
            qd: pick(&self.qd),
            qdd: pick(&self.qdd),
            tau: self.tau.as_ref().map(pick),
        }
    }
}
