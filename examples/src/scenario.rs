//! The paper's §5 simulation and the point-mass payload case, on the generated
//! models `dynreg_robots::planar2::Planar2` (λ = [I2, m2]) and
//! `dynreg_robots::planar2_standard::Planar2Standard` (link 2's 10 standard parameters).

use crate::lambda_by_name;
use dynreg::control::computed_torque::ComputedTorque;
use dynreg::control::gains::Gains;
use dynreg::control::law::{Controller, Discretization};
use dynreg::control::nam::{AdaptationForm, DiscreteUpdate, Nam, NamConfig};
use dynreg::control::reference::{ExternalInput, TaskSelection};
use dynreg::control::robust::{Modifications, ParameterBox};
use dynreg::sim::{self, Plant, Run, SimConfig, SimError};
use dynreg::{Manipulator, Vector};
use dynreg_robots::planar2::Planar2;
use dynreg_robots::planar2_standard::Planar2Standard;
use std::fmt::Write as _;
use std::path::Path;

/// Duration of the paper's run (s).
pub const DURATION: f64 = 20.0;
/// Output spacing (s).
pub const DT_OUT: f64 = 0.01;
/// κ of §5.
pub const KAPPA: f64 = 1000.0;
/// The point mass of the payload case (kg), at the tip (l2 = 0.5 m from joint 2).
pub const TIP_MASS: f64 = 2.0;
/// Link 2's length (m), where the point mass sits.
pub const L2: f64 = 0.5;

/// K = [[−2, 0, −2, 0], [0, −2, 0, −2]].
pub fn paper_gains() -> Gains<2> {
    Gains::from_row_major(&[-2.0, 0.0, -2.0, 0.0, 0.0, -2.0, 0.0, -2.0])
        .expect("the paper's K is Hurwitz")
}

/// v(t) = [2 sin t, 4 cos t]; the model trajectory is q_d = H_t(v), r = G(q_d).
pub fn v_ext(t: f64) -> Vector<2> {
    Vector::<2>::new(2.0 * t.sin(), 4.0 * t.cos())
}

/// The reference of §5.
pub type PaperReference = ExternalInput<fn(f64) -> Vector<2>>;

/// The reference of §5 as a value.
pub fn paper_reference() -> PaperReference {
    ExternalInput(v_ext as fn(f64) -> Vector<2>)
}

/// q(0) = [π/4, π/3] (q̇(0) = 0).
pub fn q0() -> Vector<2> {
    Vector::<2>::new(core::f64::consts::FRAC_PI_4, core::f64::consts::FRAC_PI_3)
}

/// λ = [I2, m2] of planar2, mapped by parameter name.
pub fn paper_lambda(i2: f64, m2: f64) -> Vector<2> {
    lambda_by_name(&Planar2, &[("link2.izz", i2), ("link2.mass", m2)])
        .expect("planar2 has link2.izz and link2.mass")
}

/// λ̂(0) = [3, 30] (the nominal arm).
pub fn paper_initial() -> Vector<2> {
    paper_lambda(3.0, 30.0)
}

/// The paper's truth λ = [3.5, 32].
pub fn paper_truth() -> Vector<2> {
    paper_lambda(3.5, 32.0)
}

/// Index of a parameter of `M` by name.
pub fn param_index<M: Manipulator<N, P>, const N: usize, const P: usize>(
    name: &str,
) -> Option<usize> {
    M::PARAM_NAMES.iter().position(|n| *n == name)
}

/// Link 2's standard parameters for a point mass `mass` added at the tip (distance l2 along its x
/// axis) to the nominal link: m += mass, m·cx += mass·l2, Iyy and Izz += mass·l2² (about the
/// joint-2 frame). For 2 kg the planar ones are (m, m·cx, Izz) = (32, 8.5, 5.375).
pub fn standard_with_tip_mass(mass: f64) -> Vector<10> {
    let mut lambda = Planar2Standard.nominal();
    let add = [
        ("link2.m", mass),
        ("link2.mcx", mass * L2),
        ("link2.Iyy", mass * L2 * L2),
        ("link2.Izz", mass * L2 * L2),
    ];
    for (name, delta) in add {
        let i = param_index::<Planar2Standard, 2, 10>(name).expect("standard parameter names");
        lambda[i] += delta;
    }
    lambda
}

/// The indices of the standard parameters of link 2 that enter planar motion: m, m·cx, m·cy, Izz.
pub fn planar_standard_indices() -> [usize; 4] {
    ["link2.m", "link2.mcx", "link2.mcy", "link2.Izz"]
        .map(|n| param_index::<Planar2Standard, 2, 10>(n).expect("standard parameter names"))
}

/// The standard parameters of link 2 a tip payload changes and the law adapts: m, m·cx, Izz.
pub const PAYLOAD_ADAPTED: [&str; 3] = ["link2.m", "link2.mcx", "link2.Izz"];

/// A box that keeps every standard parameter of link 2 except [`PAYLOAD_ADAPTED`] at its nominal
/// value (m·cy = 0 is known: the payload sits on link 2's axis; the other six do not enter planar
/// motion), leaving the adapted ones free. With it the law on the 10-parameter model adapts
/// exactly the three unknowns of the payload case.
pub fn payload_known_box() -> ParameterBox<10> {
    let nominal = Planar2Standard.nominal();
    let (mut lower, mut upper) = (nominal, nominal);
    for name in PAYLOAD_ADAPTED {
        let i = param_index::<Planar2Standard, 2, 10>(name).expect("standard parameter names");
        lower[i] = -1e9;
        upper[i] = 1e9;
    }
    ParameterBox { lower, upper }
}

/// Task coordinates z = (x, y) of the tip.
pub fn planar_task() -> TaskSelection<2> {
    TaskSelection::new([0, 1]).expect("rows 0 and 1 are distinct and < 6")
}

/// Simulation settings of the paper's runs (20 s, records every 0.01 s, rtol 1e-9).
pub fn paper_sim_config() -> SimConfig<2> {
    SimConfig::new(DURATION, DT_OUT, planar_task())
}

/// The paper's plant: planar2 at [3.5, 32].
pub fn paper_plant() -> Plant<Planar2, 2, 2> {
    Plant::new(Planar2, paper_truth())
}

/// Nam's controller of §5.
pub type PaperController = Controller<Nam<Planar2, 2, 2>, PaperReference, 2, 2>;

/// The paper's law (§5) with adaptation gain `kappa`.
pub fn paper_config(kappa: f64, form: AdaptationForm) -> NamConfig<2, 2> {
    let mut cfg = NamConfig::new(paper_gains(), kappa, paper_initial());
    cfg.form = form;
    cfg
}

/// Nam's controller of §5 with adaptation gain `kappa`.
pub fn paper_controller(kappa: f64, form: AdaptationForm) -> PaperController {
    let nam = Nam::new(Planar2, paper_config(kappa, form)).expect("valid configuration");
    Controller::new(nam, paper_reference())
}

/// The paper's adaptive run (continuous time): truth [3.5, 32], λ̂(0) = [3, 30], κ = 1000.
pub fn adaptive(form: AdaptationForm, config: &SimConfig<2>) -> Result<Run<2, 2>, SimError> {
    let mut nam = paper_controller(KAPPA, form);
    sim::run_continuous(&paper_plant(), &mut nam, &q0(), &Vector::zeros(), config)
}

/// The same feedback without adaptation (computed torque at λ̂(0) = [3, 30]).
pub fn nonadaptive(config: &SimConfig<2>) -> Result<Run<2, 2>, SimError> {
    let ct = ComputedTorque::new(Planar2, paper_gains(), paper_initial()).expect("finite λ");
    let mut ct = Controller::new(ct, paper_reference());
    sim::run_continuous(&paper_plant(), &mut ct, &q0(), &Vector::zeros(), config)
}

/// The adaptive law sampled at period `h` with adaptation gain `kappa` (the torque at the
/// predicted midpoint of each period, the default).
pub fn adaptive_sampled(
    kappa: f64,
    h: f64,
    update: DiscreteUpdate,
    config: &SimConfig<2>,
) -> Result<Run<2, 2>, SimError> {
    let mut cfg = paper_config(kappa, AdaptationForm::Direct);
    cfg.update = update;
    sampled(cfg, h, Discretization::SampledLoop, config)
}

/// The paper's plant and reference with Nam's law of configuration `cfg` sampled at period `h`
/// with its filters discretized by `discretization`.
pub fn sampled(
    cfg: NamConfig<2, 2>,
    h: f64,
    discretization: Discretization,
    config: &SimConfig<2>,
) -> Result<Run<2, 2>, SimError> {
    let nam = Nam::new(Planar2, cfg).expect("valid configuration");
    let mut sampled = Controller::new(nam, paper_reference())
        .sampled_with(h, discretization)
        .expect("valid period");
    sim::run_sampled(
        &paper_plant(),
        &mut sampled,
        &q0(),
        &Vector::zeros(),
        config,
    )
}

/// The physically faithful payload plant: planar2 with link 2's standard parameters, nominal link
/// plus [`TIP_MASS`] at the tip.
pub fn payload_plant() -> Plant<Planar2Standard, 2, 10> {
    Plant::new(Planar2Standard, standard_with_tip_mass(TIP_MASS))
}

/// How a controller is run: in continuous time with the plant, or sampled at a period (s) with
/// the implicit update (the default of [`NamConfig`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mode {
    /// Controller and plant integrated together.
    Continuous,
    /// Sampled at this period with [`DiscreteUpdate::Implicit`].
    Sampled(f64),
}

fn run_nam<M: Manipulator<2, P> + Clone, const P: usize>(
    model: M,
    cfg: NamConfig<2, P>,
    mode: Mode,
    config: &SimConfig<2>,
) -> Result<Run<2, P>, SimError> {
    let nam = Nam::new(model, cfg).expect("valid configuration");
    let mut nam = Controller::new(nam, paper_reference());
    match mode {
        Mode::Continuous => {
            sim::run_continuous(&payload_plant(), &mut nam, &q0(), &Vector::zeros(), config)
        }
        Mode::Sampled(h) => {
            let mut sampled = nam.sampled(h).expect("valid period");
            sim::run_sampled(
                &payload_plant(),
                &mut sampled,
                &q0(),
                &Vector::zeros(),
                config,
            )
        }
    }
}

/// Payload plant, the paper's two-parameter law (λ̂(0) = [3, 30]) with optional modifications.
pub fn payload_two_parameter(
    kappa: f64,
    modifications: Modifications<2, 2>,
    mode: Mode,
    config: &SimConfig<2>,
) -> Result<Run<2, 2>, SimError> {
    let mut cfg = NamConfig::new(paper_gains(), kappa, paper_initial());
    cfg.modifications = modifications;
    run_nam(Planar2, cfg, mode, config)
}

/// Payload plant, the law on link 2's standard parameters (λ̂(0) = the nominal link, so the
/// truth is exactly representable), with optional modifications.
pub fn payload_standard(
    kappa: f64,
    modifications: Modifications<2, 10>,
    mode: Mode,
    config: &SimConfig<2>,
) -> Result<Run<2, 10>, SimError> {
    let mut cfg = NamConfig::new(paper_gains(), kappa, Planar2Standard.nominal());
    cfg.modifications = modifications;
    run_nam(Planar2Standard, cfg, mode, config)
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
