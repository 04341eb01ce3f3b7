//! The simulator's parts that need no robot: the Dormand–Prince integrator against a closed form,
//! and the window metrics over a hand-made record.

use dynreg::Vector;
use dynreg::sim::{self, DormandPrince, Tolerances};

#[test]
fn dormand_prince_meets_its_tolerance_and_lands_on_the_end_time() {
    // y'' = −y, y(0) = 1, y'(0) = 0: y = cos t.
    for rtol in [1e-6, 1e-9, 1e-11] {
        let tol = Tolerances {
            rtol,
            atol: rtol * 1e-2,
            max_step: 1.0,
        };
        let mut dp = DormandPrince::new(tol, 2);
        let mut y = [1.0, 0.0];
        let mut t = 0.0;
        for k in 1..=20 {
            let t1 = k as f64 * 0.5;
            dp.integrate(
                |_, y, dy| {
                    dy[0] = y[1];
                    dy[1] = -y[0];
                },
                t,
                t1,
                &mut y,
            )
            .unwrap();
            t = t1;
        }
        let error = (y[0] - 10.0_f64.cos()).abs() + (y[1] + 10.0_f64.sin()).abs();
        // Global error over 10 s stays within a small multiple of the local tolerance.
        assert!(error < 200.0 * rtol, "rtol {rtol}: error {error}");
        assert!(dp.stats().accepted > 0);
    }
}

#[test]
fn window_metrics_are_rms_and_max_over_the_window() {
    use dynreg::control::Status;
    use dynreg::sim::Record;
    // ‖z − r‖ = 0.1·k and ‖q − q_d‖ = 0.2·k at t = k, k = 0..=4; torque (k, −2k).
    let records: Vec<Record<2, 2>> = (0..=4)
        .map(|k| {
            let k = k as f64;
            Record {
                t: k,
                q: Vector::<2>::new(0.2 * k, 0.0),
                qd: Vector::<2>::zeros(),
                q_desired: Vector::<2>::zeros(),
                z: Vector::<2>::new(0.0, 0.1 * k),
                r: Vector::<2>::zeros(),
                lambda_hat: Vector::<2>::new(k, 1.0),
                torque: Vector::<2>::new(k, -2.0 * k),
                status: Status::default(),
            }
        })
        .collect();
    let truth = Vector::<2>::new(1.0, 1.0);
    let m = sim::window(&records, 1.0, 3.0, Some(&truth));
    assert_eq!(m.samples, 3);
    let rms = |a: f64| (a * a * (1.0 + 4.0 + 9.0) / 3.0).sqrt();
    assert!((m.task_rms - rms(0.1)).abs() < 1e-15);
    assert!((m.joint_rms - rms(0.2)).abs() < 1e-15);
    assert!((m.task_max - 0.3).abs() < 1e-15);
    assert!((m.joint_max - 0.6).abs() < 1e-15);
    assert_eq!(m.peak_torque, 6.0);
    assert_eq!(m.final_parameter_error, Some(2.0));
    assert_eq!(m.flagged, 0);
}
