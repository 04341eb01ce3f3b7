//! The paper's §5 simulation (SPEC.md §5) and the point-mass payload case.

use crate::lambda_by_name;
use crate::planar2_closed_form::{Planar2, Planar2Standard};
use dynreg::control::computed_torque::ComputedTorque;
use dynreg::control::gains::Gains;
use dynreg::control::nam::{AdaptationForm, DiscreteUpdate, Nam, NamConfig};
use dynreg::control::reference::{ExternalInput, TaskSelection};
use dynreg::sim::{self, Plant, Run, SimConfig, SimError};
use dynreg::{Manipulator, Vector};
use std::fmt::Write as _;
use std::path::Path;

/// The arm the paper example runs on. Swapping in the generated model is this one line
/// (e.g. `dynreg_robots::planar2::Planar2`).
pub fn paper_arm() -> impl Manipulator<2, 2> + Clone {
    Planar2
}

/// Duration of the paper's run (s).
pub const DURATION: f64 = 20.0;
/// Output spacing (s).
pub const DT_OUT: f64 = 0.01;
/// κ of §5.
pub const KAPPA: f64 = 1000.0;

/// K = [[−2, 0, −2, 0], [0, −2, 0, −2]].
pub fn paper_gains() -> Gains<2> {
    Gains::from_row_major(&[-2.0, 0.0, -2.0, 0.0, 0.0, -2.0, 0.0, -2.0])
        .expect("the paper's K is Hurwitz")
}

/// v_ext(t) = [2 sin t, 4 cos t].
pub fn v_ext(t: f64) -> Vector<2> {
    Vector::<2>::new(2.0 * t.sin(), 4.0 * t.cos())
}

/// q(0) = [π/4, π/3].
pub fn q0() -> Vector<2> {
    Vector::<2>::new(core::f64::consts::FRAC_PI_4, core::f64::consts::FRAC_PI_3)
}

/// λ = [I2, m2] of model `M`, mapped by parameter name.
pub fn paper_lambda<M: Manipulator<2, 2>>(model: &M, i2: f64, m2: f64) -> Vector<2> {
    lambda_by_name(model, &[("link2.izz", i2), ("link2.mass", m2)])
        .expect("model has link2.izz and link2.mass")
}

/// Task coordinates z = (x, y) of the tip.
pub fn planar_task() -> TaskSelection<2> {
    TaskSelection::new([0, 1]).expect("rows 0 and 1 are distinct and < 6")
}

/// Simulation settings of the paper's runs.
pub fn paper_sim_config() -> SimConfig<2> {
    SimConfig::new(DURATION, DT_OUT, planar_task())
}

/// The paper's adaptive run (continuous time) on `model`, truth [3.5, 32], λ̂(0) = [3, 30].
pub fn adaptive<M: Manipulator<2, 2> + Clone>(
    model: M,
    form: AdaptationForm,
    config: &SimConfig<2>,
) -> Result<Run<2, 2>, SimError> {
    let lambda0 = paper_lambda(&model, 3.0, 30.0);
    let plant = Plant::new(model.clone(), paper_lambda(&model, 3.5, 32.0));
    let mut cfg = NamConfig::new(paper_gains(), KAPPA, lambda0);
    cfg.form = form;
    let mut nam = Nam::new(model, ExternalInput(v_ext), cfg).expect("valid configuration");
    sim::run_continuous(&plant, &mut nam, &q0(), &Vector::zeros(), config)
}

/// The same feedback without adaptation (computed torque at λ̂(0)).
pub fn nonadaptive<M: Manipulator<2, 2> + Clone>(
    model: M,
    config: &SimConfig<2>,
) -> Result<Run<2, 2>, SimError> {
    let lambda0 = paper_lambda(&model, 3.0, 30.0);
    let plant = Plant::new(model.clone(), paper_lambda(&model, 3.5, 32.0));
    let mut ct = ComputedTorque::new(model, ExternalInput(v_ext), paper_gains(), lambda0);
    sim::run_continuous(&plant, &mut ct, &q0(), &Vector::zeros(), config)
}

/// The adaptive law sampled at period `h`.
pub fn adaptive_sampled<M: Manipulator<2, 2> + Clone>(
    model: M,
    h: f64,
    update: DiscreteUpdate,
    config: &SimConfig<2>,
) -> Result<Run<2, 2>, SimError> {
    let lambda0 = paper_lambda(&model, 3.0, 30.0);
    let plant = Plant::new(model.clone(), paper_lambda(&model, 3.5, 32.0));
    let nam = Nam::new(
        model,
        ExternalInput(v_ext),
        NamConfig::new(paper_gains(), KAPPA, lambda0),
    )
    .expect("valid configuration");
    let mut sampled = nam.sampled(h, update).expect("valid period");
    sim::run_sampled(&plant, &mut sampled, &q0(), &Vector::zeros(), config)
}

/// Physically faithful payload, two-parameter law: plant = link 2 + 2 kg point mass at l2 (in
/// standard parameters), controller on the paper's [I2, m2] model. `bounds` optionally boxes λ̂.
pub fn payload_two_parameter(
    kappa: f64,
    bounds: Option<(Vector<2>, Vector<2>)>,
    config: &SimConfig<2>,
) -> Result<Run<2, 2>, SimError> {
    let plant = Plant::new(Planar2Standard, Planar2Standard::with_tip_mass(2.0));
    let mut cfg = NamConfig::new(paper_gains(), kappa, Vector::<2>::new(3.0, 30.0));
    cfg.bounds = bounds;
    let mut nam = Nam::new(Planar2, ExternalInput(v_ext), cfg).expect("valid configuration");
    sim::run_continuous(&plant, &mut nam, &q0(), &Vector::zeros(), config)
}

/// Physically faithful payload, three standard parameters of link 2 (H is 2×3).
pub fn payload_standard(kappa: f64, config: &SimConfig<2>) -> Result<Run<2, 3>, SimError> {
    let plant = Plant::new(Planar2Standard, Planar2Standard::with_tip_mass(2.0));
    let cfg = NamConfig::new(paper_gains(), kappa, Planar2Standard::from_paper(3.0, 30.0));
    let mut nam =
        Nam::new(Planar2Standard, ExternalInput(v_ext), cfg).expect("valid configuration");
    sim::run_continuous(&plant, &mut nam, &q0(), &Vector::zeros(), config)
}

/// Writes `t,q1,q2,qd1,qd2,z_x,z_y,r_x,r_y,lambda_1..lambda_P,err` (qd = the desired q_d,
/// err = ‖z − r‖), one row per record.
pub fn write_csv<const P: usize>(path: &Path, run: &Run<2, P>) -> std::io::Result<()> {
    let mut s = String::from("t,q1,q2,qd1,qd2,z_x,z_y,r_x,r_y");
    for i in 1..=P {
        let _ = write!(s, ",lambda_{i}");
    }
    s.push_str(",err\n");
    for r in &run.records {
        let _ = write!(
            s,
            "{:.2},{},{},{},{},{},{},{},{}",
            r.t, r.q[0], r.q[1], r.q_desired[0], r.q_desired[1], r.z[0], r.z[1], r.r[0], r.r[1]
        );
        for l in r.lambda_hat.iter() {
            let _ = write!(s, ",{l}");
        }
        let _ = writeln!(s, ",{}", r.task_error());
    }
    std::fs::write(path, s)
}
