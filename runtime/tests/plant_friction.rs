//! The plant's Coulomb friction against closed forms: a rotor of inertia I with friction
//! τ_f = b q̇ + F_c·sign(q̇), λ = [I, b, F_c], under a constant torque, integrated by the
//! simulator with the sign as generated ([`Friction::Model`]) and regularized
//! (F_c·tanh(q̇/v_s), [`Friction::Regularized`]).

use dynreg::control::{ControlOutput, SampledController, Status};
use dynreg::sim::{self, Friction, IntegratorError, Plant, SimConfig, SimError, Tolerances};
use dynreg::{InertiaEntry, Manipulator, Matrix, ParamKind, Vector};
use nalgebra::Isometry3;

#[derive(Clone, Copy, Debug)]
struct Rotor;

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Manipulator<1, 3> for Rotor {
    const NAME: &'static str = "rotor";
    const JOINT_NAMES: [&'static str; 1] = ["joint"];
    const PARAM_NAMES: [&'static str; 3] = ["link.izz", "joint.viscous", "joint.coulomb"];
    const PARAM_KINDS: [ParamKind; 3] = [
        ParamKind::Inertia {
            body: 1,
            entry: InertiaEntry::Zz,
        },
        ParamKind::Viscous { joint: 0 },
        ParamKind::Coulomb { joint: 0 },
    ];
    const NOMINAL: [f64; 3] = [0.5, 0.0, 1.0];

    fn inverse_dynamics(
        &self,
        _q: &Vector<1>,
        qd: &Vector<1>,
        qdd: &Vector<1>,
        l: &Vector<3>,
    ) -> Vector<1> {
        Vector::<1>::new(l[0] * qdd[0] + l[1] * qd[0] + l[2] * sign(qd[0]))
    }
    fn mass_matrix(&self, _q: &Vector<1>, l: &Vector<3>) -> Matrix<1, 1> {
        Matrix::<1, 1>::new(l[0])
    }
    fn coriolis_and_friction(&self, _q: &Vector<1>, qd: &Vector<1>, l: &Vector<3>) -> Vector<1> {
        Vector::<1>::new(l[1] * qd[0] + l[2] * sign(qd[0]))
    }
    fn coriolis_matrix(&self, _q: &Vector<1>, _qd: &Vector<1>, _l: &Vector<3>) -> Matrix<1, 1> {
        Matrix::zeros()
    }
    fn gravity(&self, _q: &Vector<1>, _l: &Vector<3>) -> Vector<1> {
        Vector::zeros()
    }
    fn regressor_mass_times(&self, _q: &Vector<1>, u: &Vector<1>) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(u[0], 0.0, 0.0)
    }
    fn regressor_coriolis_and_friction(&self, _q: &Vector<1>, qd: &Vector<1>) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(0.0, qd[0], sign(qd[0]))
    }
    fn regressor_gravity(&self, _q: &Vector<1>) -> Matrix<1, 3> {
        Matrix::zeros()
    }
    fn regressor(&self, _q: &Vector<1>, qd: &Vector<1>, u: &Vector<1>) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(u[0], qd[0], sign(qd[0]))
    }
    fn known(&self, _q: &Vector<1>, _qd: &Vector<1>, _u: &Vector<1>) -> Vector<1> {
        Vector::zeros()
    }
    fn regressor_slotine_li(
        &self,
        _q: &Vector<1>,
        _qd: &Vector<1>,
        qd_r: &Vector<1>,
        qdd_r: &Vector<1>,
    ) -> Matrix<1, 3> {
        Matrix::<1, 3>::new(qdd_r[0], qd_r[0], sign(qd_r[0]))
    }
    fn known_slotine_li(
        &self,
        _q: &Vector<1>,
        _qd: &Vector<1>,
        _qd_r: &Vector<1>,
        _qdd_r: &Vector<1>,
    ) -> Vector<1> {
        Vector::zeros()
    }
    fn tip_pose(&self, _q: &Vector<1>) -> Isometry3<f64> {
        Isometry3::identity()
    }
    fn tip_jacobian(&self, _q: &Vector<1>) -> Matrix<6, 1> {
        Matrix::zeros()
    }
    fn tip_jacobian_dot_qd(&self, _q: &Vector<1>, _qd: &Vector<1>) -> Vector<6> {
        Vector::zeros()
    }
}

/// A constant torque at 1 kHz.
struct Constant(f64);

impl SampledController<1, 3> for Constant {
    fn period(&self) -> f64 {
        1e-3
    }
    fn reset(&mut self, _t0: f64, _q0: &Vector<1>, _qd0: &Vector<1>) {}
    fn step(&mut self, _t: f64, _q: &Vector<1>, _qd: &Vector<1>) -> ControlOutput<1, 3> {
        ControlOutput {
            torque: Vector::<1>::new(self.0),
            q_desired: Vector::zeros(),
            lambda_hat: Vector::zeros(),
            status: Status::default(),
        }
    }
    fn estimate(&self) -> Vector<3> {
        Vector::zeros()
    }
}

const INERTIA: f64 = 0.5;
const COULOMB: f64 = 1.0;
const VS: f64 = 1e-3;

fn plant(friction: Friction) -> Plant<Rotor, 1, 3> {
    Plant::new(Rotor, Vector::<3>::new(INERTIA, 0.0, COULOMB)).with_friction(friction)
}

/// (t, q, q̇) every 1 ms over `seconds` from (0, q̇0) under the torque `tau`.
fn simulate(
    friction: Friction,
    tau: f64,
    qd0: f64,
    seconds: f64,
) -> Result<Vec<(f64, f64, f64)>, SimError> {
    let mut config = SimConfig::joint_space(seconds, 1e-3);
    config.tolerances = Tolerances {
        rtol: 1e-11,
        atol: 1e-13,
        max_step: 1e-3,
    };
    let run = sim::run_sampled(
        &plant(friction),
        &mut Constant(tau),
        &Vector::zeros(),
        &Vector::<1>::new(qd0),
        &config,
    )?;
    Ok(run.records.iter().map(|r| (r.t, r.q[0], r.qd[0])).collect())
}

fn at(records: &[(f64, f64, f64)], t: f64) -> (f64, f64) {
    let r = records
        .iter()
        .find(|r| (r.0 - t).abs() < 1e-9)
        .expect("a record at t");
    (r.1, r.2)
}

const REGULARIZED: Friction = Friction::Regularized { velocity: VS };

#[test]
fn coulomb_torques_are_read_from_the_model_and_zero_without_friction() {
    let fc = sim::coulomb_torques(&Rotor, &Vector::<3>::new(0.5, 0.3, 0.8));
    assert!((fc[0] - 0.8).abs() < 1e-14, "{fc}");
    assert_eq!(
        sim::coulomb_torques(&Rotor, &Vector::<3>::new(0.5, 0.3, 0.0))[0],
        0.0
    );
    let p = Plant::new(Rotor, Vector::<3>::new(0.5, 0.3, 0.8)).with_change(1.0, Vector::zeros());
    assert!((p.coulomb(&Vector::<3>::new(0.5, 0.3, 0.8))[0] - 0.8).abs() < 1e-14);
    assert_eq!(p.coulomb(&Vector::zeros())[0], 0.0);
    assert!((p.coulomb(&Vector::<3>::new(1.0, 0.0, 0.2))[0] - 0.2).abs() < 1e-14);
}

#[test]
fn a_sliding_joint_decelerates_at_coulomb_over_inertia_and_stops_where_the_closed_form_says() {
    // From q̇0 = 1 rad/s with τ = 0: q̈ = −F_c/I until t* = I q̇0/F_c = 0.5 s, q(t*) = I q̇0²/(2F_c).
    let v0 = 1.0;
    let records = simulate(REGULARIZED, 0.0, v0, 1.0).unwrap();
    let deceleration = COULOMB / INERTIA;
    for t in [0.1, 0.25, 0.4] {
        let (q, qd) = at(&records, t);
        // tanh(q̇/v_s) = 1 − O(e^{−2q̇/v_s}): exact to rounding while q̇ ≥ 0.2 rad/s.
        assert!(
            (q - (v0 * t - 0.5 * deceleration * t * t)).abs() < 1e-9,
            "t {t}: q {q}"
        );
        assert!((qd - (v0 - deceleration * t)).abs() < 1e-9, "t {t}: q̇ {qd}");
    }
    // After t* the regularized joint creeps: it travels (I/F_c)·v_s²·∫₀^∞ x(coth x − 1)dx
    // = (I/F_c)·v_s²·π²/12 further than with the sign, and comes to rest.
    let (q, qd) = at(&records, 1.0);
    let stop = INERTIA * v0 * v0 / (2.0 * COULOMB);
    let creep = INERTIA / COULOMB * VS * VS * std::f64::consts::PI.powi(2) / 12.0;
    assert!(
        (q - (stop + creep)).abs() < 2e-9,
        "q(1) − stop = {:e}",
        q - stop
    );
    assert!(qd.abs() < 1e-9, "q̇(1) = {qd:e}");
}

#[test]
fn the_sign_as_generated_stalls_the_integrator_where_the_joint_should_stick() {
    // Same case with F_c·sign(q̇): the slide integrates, but at t* = 0.5 s q̇ chatters about 0
    // and the step size collapses (the simulator refuses steps below 1e-9 s).
    match simulate(Friction::Model, 0.0, 1.0, 1.0) {
        Err(SimError::Integrator(IntegratorError::StepTooSmall { t })) => {
            assert!((t - 0.5).abs() < 2e-3, "stalled at {t}")
        }
        other => panic!(
            "expected a stall at 0.5 s, got {:?}",
            other.map(|r| r.len())
        ),
    }
}

#[test]
fn below_breakaway_the_regularized_joint_creeps_at_vs_atanh_tau_over_coulomb() {
    // τ = F_c/2 from rest: the true joint sticks; the regularized one creeps at the q̇ where
    // F_c·tanh(q̇/v_s) = τ, reached with time constant I·v_s/F_c (0.5 ms).
    let tau = 0.5 * COULOMB;
    let records = simulate(REGULARIZED, tau, 0.0, 0.5).unwrap();
    let creep = VS * (tau / COULOMB).atanh();
    let (q, qd) = at(&records, 0.5);
    assert!(
        (qd - creep).abs() < 1e-9 * creep.max(1.0),
        "q̇ {qd:e} vs {creep:e}"
    );
    // Its displacement is at most the creep speed times the time: 0.27 mrad in 0.5 s.
    assert!(q > 0.0 && q <= creep * 0.5, "q {q:e}");
}

#[test]
fn above_breakaway_the_regularized_joint_leads_the_sign_model_by_the_closed_form() {
    // τ = 2F_c from rest: with the sign q̇ = (τ − F_c)t/I. Regularized, I q̈ = τ − F_c·tanh(q̇/v_s)
    // separates: with u = q̇/v_s, t = I·v_s·[τu + F_c·ln((τ cosh u − F_c sinh u)/τ)]/(τ² − F_c²),
    // so once tanh u = 1 (u ≳ 20) q̇ = (τ − F_c)t/I + δ, δ = F_c·v_s·ln(2τ/(τ − F_c))/(τ + F_c)
    // (here v_s·ln4/3), inside the bounds F_c·v_s·ln2/τ ≤ δ ≤ F_c·v_s·ln2/(τ − F_c).
    let tau = 2.0 * COULOMB;
    let records = simulate(REGULARIZED, tau, 0.0, 0.2).unwrap();
    let lead = COULOMB * VS * (2.0 * tau / (tau - COULOMB)).ln() / (tau + COULOMB);
    let ln2 = std::f64::consts::LN_2;
    assert!(lead > COULOMB * VS * ln2 / tau && lead < COULOMB * VS * ln2 / (tau - COULOMB));
    for t in [0.1, 0.2] {
        let (_, qd) = at(&records, t);
        let measured = qd - (tau - COULOMB) * t / INERTIA;
        assert!(
            (measured - lead).abs() < 1e-9 * lead.max(1e-3),
            "t {t}: lead {measured:e} vs {lead:e}"
        );
    }
    // Early on, t(q̇) itself: at each record with u ≤ 20, the closed-form time of its q̇.
    let mut checked = 0;
    for &(t, _, qd) in &records {
        let u = qd / VS;
        if t > 0.0 && u <= 20.0 {
            let (a, b) = (tau, COULOMB);
            let t_of_u = INERTIA * VS * (a * u + b * ((a * u.cosh() - b * u.sinh()) / a).ln())
                / (a * a - b * b);
            assert!((t_of_u - t).abs() < 1e-9, "q̇ {qd:e} at {t} vs {t_of_u}");
            checked += 1;
        }
    }
    assert!(checked > 0, "no record before tanh saturates");
    // With the sign as generated the same start stalls at once: sign(0) = 0 at rest, 1 after,
    // so no step from q̇ = 0 meets the error test.
    assert!(matches!(
        simulate(Friction::Model, tau, 0.0, 0.2),
        Err(SimError::Integrator(IntegratorError::StepTooSmall { t })) if t == 0.0
    ));
}

#[test]
fn a_regularization_velocity_that_is_not_positive_is_refused() {
    for velocity in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let err = simulate(Friction::Regularized { velocity }, 0.0, 1.0, 0.01).unwrap_err();
        assert!(
            matches!(err, SimError::Config(m) if m.contains("regularization velocity")),
            "{velocity}: {err}"
        );
    }
}
