//! The f32 variant of every generated model (`NAME_f32`, for microcontrollers) against its f64
//! functions: normwise relative error far below f32's 1e-5 resolution of typical values.

use dynreg::Manipulator;
use dynreg::nalgebra::SVector;

/// Largest |f64 − f32| over the largest |f64| entry.
fn relative_error(double: &[f64], single: &[f32]) -> f64 {
    let scale = double.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let error = double
        .iter()
        .zip(single)
        .fold(0.0f64, |m, (x, y)| m.max((x - f64::from(*y)).abs()));
    error / scale.max(1e-300)
}

macro_rules! f32_matches_f64 {
    ($module:ident, $ty:ident, $n:expr, $p:expr) => {{
        let robot = dynreg_robots::$module::$ty;
        let mut worst = 0.0f64;
        for k in 0..50 {
            let q = SVector::<f64, $n>::from_fn(|i, _| {
                (((i * 7 + k * 13) % 17) as f64 / 17.0 - 0.5) * 5.0
            });
            let qd = SVector::<f64, $n>::from_fn(|i, _| {
                (((i * 5 + k * 11) % 19) as f64 / 19.0 - 0.5) * 3.0
            });
            let lambda = robot.nominal();
            let (q32, qd32, l32) = (q.cast::<f32>(), qd.cast::<f32>(), lambda.cast::<f32>());
            let errors = [
                relative_error(
                    robot.inverse_dynamics(&q, &qd, &qd, &lambda).as_slice(),
                    robot
                        .inverse_dynamics_f32(&q32, &qd32, &qd32, &l32)
                        .as_slice(),
                ),
                relative_error(
                    robot.mass_matrix(&q, &lambda).as_slice(),
                    robot.mass_matrix_f32(&q32, &l32).as_slice(),
                ),
                relative_error(
                    robot.gravity(&q, &lambda).as_slice(),
                    robot.gravity_f32(&q32, &l32).as_slice(),
                ),
                relative_error(
                    robot.regressor(&q, &qd, &qd).as_slice(),
                    robot.regressor_f32(&q32, &qd32, &qd32).as_slice(),
                ),
            ];
            worst = errors.iter().fold(worst, |m, e| m.max(*e));
        }
        assert!(
            worst < 2e-5,
            "{}: worst relative error {worst:e}",
            stringify!($module)
        );
    }};
}

#[test]
fn single_precision_variant_matches_double_on_every_robot() {
    dynreg_robots::for_each_robot!(f32_matches_f64);
}
