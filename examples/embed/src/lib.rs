//! Embedding dynreg the way another project would: `build.rs` runs `dynreg_codegen::Builder` on
//! this crate's `arm/robot.toml`, `dynreg::include_model!` pulls the generated model in, and the
//! sampled-data Nam controller runs on it. This library is `no_std`, like firmware would be.
#![no_std]

use dynreg::control::gains::{GainError, Gains};
use dynreg::control::law::{ConfigError, Controller as Shell, Sampled};
use dynreg::control::nam::{Nam, NamConfig};
use dynreg::control::reference::ExternalInput;
use dynreg::{Manipulator, Vector};

dynreg::include_model!("two_link");

/// The control period (s): 1 kHz.
pub const PERIOD: f64 = 1e-3;

/// The desired motion: the paper's external input v(t) = [2 sin t, 4 cos t].
pub type Reference = ExternalInput<fn(f64) -> Vector<2>>;

/// The controller as it runs on the robot.
pub type Controller = Sampled<Nam<TwoLink, 2, 2>, Reference, 2, 2>;

fn v_ext(t: f64) -> Vector<2> {
    let (s, c) = dynreg::math::sincos(t);
    Vector::<2>::new(2.0 * s, 4.0 * c)
}

/// Why the controller could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SetupError {
    /// The gains were refused.
    Gains(GainError),
    /// The law's configuration was refused.
    Config(ConfigError),
}

/// Nam's controller at 1 kHz with the paper's gains, κ = 1000 and the nominal parameters as
/// the initial estimate.
pub fn controller() -> Result<Controller, SetupError> {
    let gains = Gains::from_row_major(&[-2.0, 0.0, -2.0, 0.0, 0.0, -2.0, 0.0, -2.0])
        .map_err(SetupError::Gains)?;
    let config = NamConfig::new(gains, 1000.0, TwoLink.nominal());
    let nam = Nam::new(TwoLink, config).map_err(SetupError::Config)?;
    Shell::new(nam, ExternalInput(v_ext as fn(f64) -> Vector<2>))
        .sampled(PERIOD)
        .map_err(SetupError::Config)
}
