//! A 1 kHz control loop: at each tick read (q, q̇), call `step`, apply τ. Here the "robot" is the
//! generated model at heavier true parameters, advanced by RK4 over the tick.

use dynreg::control::SampledController;
use dynreg::{Manipulator, Vector};
use dynreg_embed_example::{PERIOD, TwoLink, controller};

/// The arm's true parameters [I2, m2] (the controller starts from the nominal [3, 30]).
const TRUE_LAMBDA: [f64; 2] = [3.5, 32.0];

fn acceleration(x: &[Vector<2>; 2], tau: &Vector<2>) -> Vector<2> {
    let lambda = Vector::<2>::from(TRUE_LAMBDA);
    let (q, qd) = (&x[0], &x[1]);
    let rhs = tau - TwoLink.coriolis_and_friction(q, qd, &lambda) - TwoLink.gravity(q, &lambda);
    TwoLink
        .mass_matrix(q, &lambda)
        .cholesky()
        .map_or_else(Vector::zeros, |ch| ch.solve(&rhs))
}

/// One tick of the arm with τ held, RK4 in 4 substeps.
fn advance(x: &mut [Vector<2>; 2], tau: &Vector<2>) {
    let h = PERIOD / 4.0;
    for _ in 0..4 {
        let f = |s: &[Vector<2>; 2]| [s[1], acceleration(s, tau)];
        let add =
            |s: &[Vector<2>; 2], k: &[Vector<2>; 2], a: f64| [s[0] + k[0] * a, s[1] + k[1] * a];
        let k1 = f(x);
        let k2 = f(&add(x, &k1, h / 2.0));
        let k3 = f(&add(x, &k2, h / 2.0));
        let k4 = f(&add(x, &k3, h));
        for i in 0..2 {
            x[i] += (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0);
        }
    }
}

fn main() {
    let mut ctl = match controller() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: {e:?}");
            std::process::exit(1);
        }
    };
    let mut x = [
        Vector::<2>::new(core::f64::consts::FRAC_PI_4, core::f64::consts::FRAC_PI_3),
        Vector::<2>::zeros(),
    ];
    ctl.reset(0.0, &x[0], &x[1]);
    let ticks = 20_000;
    for k in 0..=ticks {
        let t = k as f64 * PERIOD;
        let out = ctl.step(t, &x[0], &x[1]);
        if k % 2000 == 0 {
            println!(
                "t = {t:5.2} s  |q - q_d| = {:.3e} rad  lambda_hat = [{:.4}, {:.4}]  status ok: {}",
                (x[0] - out.q_desired).norm(),
                out.lambda_hat[0],
                out.lambda_hat[1],
                out.status.is_ok()
            );
        }
        advance(&mut x, &out.torque);
    }
}
