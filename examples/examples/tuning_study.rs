//! Why the adaptive laws do not converge on 6- and 7-joint arms: one factor at a time.
//!
//! `cargo run --release --example tuning_study -- ROBOT FACTOR [--runs N] [--seconds S]`
//!
//! ROBOT: `ur5_standard` (60 λ), `panda` (70 λ), `ur5` (8 λ). Every run: 1 kHz, a 2 kg payload the
//! estimate starts without; run 0 starts from the nominal λ with the comparison's 0.05 rad
//! offsets, runs 1.. from λ̂(0) = λ_payload(1 + u), u uniform in ±30 %, and random initial
//! offsets of ±0.2 rad. Printed per setting: the median and worst final RMS ‖q − q_d‖ (last
//! quarter) and the median ‖λ̂ − λ‖/‖λ‖ at the end, and the number of bounded runs.
//!
//! FACTOR:
//! - `omega`: the closed-loop bandwidth ω (Λ = ωI, K_D = ω D(q_home)), today's Γ and update;
//! - `gamma`: γ of today's Γ scaling (energy of the inverse-dynamics regressor columns);
//! - `scaling`: Γ from today's formula vs the Slotine–Li regressor's column norms along the
//!   reference vs |λ|²-proportional, each at a matched total gain;
//! - `update`: Slotine–Li's sampled update, forward Euler vs the linearly implicit update;
//! - `excitation`: the trajectory's amplitude and frequency;
//! - `robust`: the projection (physical set, D̂ ⪰ margin) on or off;
//! - `blend`: the composite law of the `arms` sweep with the reference starting at the measured
//!   state (`--g0`, `--omega`; ROBOT also `panda_base`);
//! - `laws`: every law of the comparison at today's tuning and at ω = 20 (for the baseline).

use dynreg::control::gains::Gains;
use dynreg::control::law::{
    ConfigError, ContinuousLaw, Controller, DesiredMotion, Discretization, SampledLaw,
};
use dynreg::control::reference::JointTrajectory;
use dynreg::control::robust::Modifications;
use dynreg::control::slotine_li::{SlotineLi, SlotineLiConfig, SlotineLiState, tracking};
use dynreg::control::{ControlOutput, Status};
use dynreg::sim::{Plant, Rng};
use dynreg::{Manipulator, Matrix, Vector};
use dynreg_examples::compare::laws::{self, Law, Tuning};
use dynreg_examples::compare::run::{self, Case, Measurement, Motion, Sampling, Trajectory};
use dynreg_examples::compare::{Metrics, profile};
use dynreg_robots::panda::Panda;
use dynreg_robots::panda_base::PandaBase;
use dynreg_robots::ur5::Ur5;
use dynreg_robots::ur5_standard::Ur5Standard;
use rayon::prelude::*;

/// Slotine–Li's sampled parameter update.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Update {
    /// λ̂⁺ = λ̂ − hΓYᵀs (today's).
    Euler,
    /// λ̂⁺ = λ̂ − hΓYᵀ(D̂ + hK_D + h²YΓYᵀ)⁻¹(D̂ + hK_D)s: backward Euler of the error system
    /// D ṡ = −K_D s + Yλ̃, dλ̃/dt = −ΓYᵀs in s, solved for the increment. Bounded for any Γ:
    /// the torque change YΔλ̂ cannot exceed what cancels s in one step.
    Implicit,
    /// As `Implicit` with the adaptation term weighted 1/c² (c = 0.05): the adaptation loop's
    /// frequency is held below about c/h whatever the regressor's size at this state.
    Capped,
}

/// One setting of the study.
#[derive(Clone, Copy, Debug)]
struct Setting {
    omega: f64,
    gamma: f64,
    scaling: Scaling,
    update: Update,
    amplitude: f64,
    frequency: f64,
    robust: bool,
}

impl Default for Setting {
    fn default() -> Self {
        Self {
            omega: 5.0,
            gamma: 1.0,
            scaling: Scaling::Today,
            update: Update::Euler,
            amplitude: 0.3,
            frequency: 1.0,
            robust: false,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Scaling {
    /// `profile::adaptation_gains`: γ ω λ_max(D_home) (N/P) / (cᵢ + 10⁻³ max c).
    Today,
    /// γ ω λ_max(D_home) / cᵢ with cᵢ the mean ‖Yᵢ‖² of the Slotine–Li regressor on the
    /// reference (q = q_d, q̇r = q̇_d, q̈r = q̈_d), floored at 10⁻⁶ max c.
    ColumnNorms,
    /// γ ω λ_max(D_home) λ_scaleᵢ² / Σ cᵢ λ_scaleᵢ² (uniform relative rate).
    Relative,
    /// γ ω² / (P (dᵢ + 10⁻³ max d)) with dᵢ the mean YᵢᵀD_home⁻¹Yᵢ on the reference: the
    /// adaptation loop's stiffness tr(ΓYᵀD⁻¹Y) is γω² on average, whatever the arm.
    Metric,
}

fn trajectory<const N: usize>(home: Vector<N>, s: &Setting) -> Trajectory<N> {
    let mut t = Trajectory::exciting(home, s.amplitude);
    for term in &mut t.terms {
        term.1 *= s.frequency;
    }
    t
}

fn gamma_vector<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    s: &Setting,
    traj: &Trajectory<N>,
) -> Vector<P> {
    let (values, _) = dynreg::linalg::jacobi_eigen(&profile::home_inertia(model));
    let d_max = values.max();
    let energy = || {
        let mut c = Vector::<P>::zeros();
        for k in 0..200 {
            let x = traj.sample(0.1 * k as f64);
            let y = model.regressor_slotine_li(&x.q, &x.qd, &x.qd, &x.qdd);
            for i in 0..P {
                c[i] += y.column(i).norm_squared() / 200.0;
            }
        }
        c
    };
    match s.scaling {
        Scaling::Today => profile::adaptation_gains(model, s.gamma, s.omega),
        Scaling::ColumnNorms => {
            let c = energy();
            let floor = 1e-6 * c.max().max(1e-12);
            c.map(|ci| s.gamma * s.omega * d_max / (ci + floor))
        }
        Scaling::Metric => {
            let d_inv = profile::home_inertia(model)
                .try_inverse()
                .unwrap_or_else(Matrix::identity);
            let mut c = Vector::<P>::zeros();
            for k in 0..200 {
                let x = traj.sample(0.1 * k as f64);
                let y = model.regressor_slotine_li(&x.q, &x.qd, &x.qd, &x.qdd);
                for i in 0..P {
                    let col = y.column(i);
                    c[i] += (col.transpose() * d_inv * col)[0] / 200.0;
                }
            }
            let floor = 1e-3 * c.max().max(1e-12);
            c.map(|ci| s.gamma * s.omega * s.omega / (P as f64 * (ci + floor)))
        }
        Scaling::Relative => {
            let c = energy();
            let w = profile::parameter_scale(model).map(|x| x * x);
            let total: f64 = c.component_mul(&w).sum().max(1e-12);
            w * (s.gamma * s.omega * d_max * (N as f64) / total)
        }
    }
}

/// Slotine–Li sampled with a chosen update (the torque law is the runtime's).
struct StudySlotineLi<M, const N: usize, const P: usize> {
    law: SlotineLi<M, N, P>,
    update: Update,
    omega: f64,
}

impl<M: Manipulator<N, P>, const N: usize, const P: usize> ContinuousLaw<N, P>
    for StudySlotineLi<M, N, P>
{
    type State = SlotineLiState<N, P>;

    fn reference_gains(&self) -> Option<&Gains<N>> {
        None
    }

    fn estimate<'a>(&'a self, state: &'a SlotineLiState<N, P>) -> &'a Vector<P> {
        &state.lambda_hat
    }

    fn initial(
        &mut self,
        _t0: f64,
        _q0: &Vector<N>,
        _qd0: &Vector<N>,
        _desired: &mut dyn FnMut() -> DesiredMotion<N>,
    ) -> SlotineLiState<N, P> {
        SlotineLiState::initial(&self.law.config().lambda_hat0)
    }

    fn derivative(
        &mut self,
        t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
        state: &SlotineLiState<N, P>,
    ) -> (ControlOutput<N, P>, SlotineLiState<N, P>) {
        self.law.derivative(t, q, qd, desired, state)
    }
}

impl<M: Manipulator<N, P>, const N: usize, const P: usize> SampledLaw<N, P>
    for StudySlotineLi<M, N, P>
{
    type Discrete = f64;

    fn discretize(&self, h: f64, _d: Discretization) -> Result<f64, ConfigError> {
        Ok(h)
    }

    fn step(
        &mut self,
        h: &mut f64,
        state: &mut SlotineLiState<N, P>,
        _t: f64,
        q: &Vector<N>,
        qd: &Vector<N>,
        desired: &DesiredMotion<N>,
    ) -> ControlOutput<N, P> {
        let cfg = *self.law.config();
        let h = *h;
        let Some(tr) = tracking(self.law.model(), &cfg, q, qd, desired, &state.lambda_hat) else {
            return ControlOutput {
                torque: Vector::zeros(),
                q_desired: desired.q,
                lambda_hat: state.lambda_hat,
                status: Status {
                    input_not_finite: true,
                    ..Status::default()
                },
            };
        };
        let mut out = ControlOutput {
            torque: tr.torque,
            q_desired: desired.q,
            lambda_hat: state.lambda_hat,
            status: tr.status,
        };
        let y = tr.regressor;
        let s = tr.sliding.s;
        let increment = match self.update {
            Update::Euler => (y.transpose() * s).component_mul(&cfg.gamma) * -h,
            Update::Implicit | Update::Capped => {
                let weight = if self.update == Update::Capped {
                    // ω_a ≤ cap·ω: weight (1/(cap ω h))².
                    let cap: f64 = std::env::var("CAP")
                        .ok()
                        .and_then(|v| v.parse().ok())
                        .unwrap_or(0.05 / (self.omega * h));
                    (1.0 / (cap * self.omega * h)).powi(2).max(1.0)
                } else {
                    1.0
                };
                let d = self.law.model().mass_matrix(q, &self.law.model().nominal());
                let gy = Matrix::<P, N>::from_fn(|i, j| cfg.gamma[i] * y[(j, i)]);
                let a = d + cfg.kd * h;
                let m = a + y * gy * (h * h * weight);
                match m.cholesky() {
                    Some(ch) => gy * ch.solve(&(a * s)) * -h,
                    None => (y.transpose() * s).component_mul(&cfg.gamma) * -h,
                }
            }
        };
        let adjusted = cfg.modifications.sampled_update(
            self.law.model(),
            q,
            &state.lambda_hat,
            &increment,
            h,
            s.norm(),
            tr.status.torque_saturated,
        );
        state.lambda_hat = adjusted.value;
        out.status.adaptation_projected = adjusted.projected;
        out
    }
}

/// The case of run `index` (0: nominal start; others: ±30 %, ±0.2 rad).
fn case<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    traj: Trajectory<N>,
    index: usize,
    seconds: f64,
) -> (Case<N, P>, Vector<P>) {
    let truth = profile::payload_truth(model);
    let mut rng = Rng::new(17 + index as u64 * 0x9E37_79B9);
    let mut sym = || 2.0 * rng.uniform() - 1.0;
    let (lambda_hat0, offset) = if index == 0 {
        (
            model.nominal(),
            Vector::<N>::from_fn(|j, _| if j % 2 == 0 { 0.05 } else { -0.05 }),
        )
    } else {
        (
            truth.map(|x| x * (1.0 + 0.3 * sym())),
            Vector::<N>::from_fn(|_, _| 0.2 * sym()),
        )
    };
    (
        Case {
            name: format!("run {index}"),
            duration: seconds,
            motion: Motion::Joint(traj),
            q0: traj.sample(0.0).q + offset,
            lambda_hat0,
            lambda_final: Some(truth),
            sampling: Sampling::Period(1e-3),
            measurement: Measurement::EXACT,
            torque_limit: None,
        },
        truth,
    )
}

/// Runs `law` (Slotine–Li variants through [`StudySlotineLi`]) at setting `s`.
fn run_one<M, const N: usize, const P: usize>(
    model: &M,
    law: Law,
    s: &Setting,
    index: usize,
    seconds: f64,
) -> Option<Metrics>
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let traj = trajectory(profile::home::<M, N, P>(), s);
    let (case, truth) = case(model, traj, index, seconds);
    let plant = Plant::new(model.clone(), truth);
    let trace = if matches!(law, Law::SlotineLi | Law::SlotineLiRobust) {
        let mut cfg = SlotineLiConfig::new(s.omega, 1.0, 1.0, case.lambda_hat0);
        cfg.kd = profile::home_inertia(model) * s.omega;
        cfg.gamma = gamma_vector(model, s, &traj);
        cfg.modifications = if s.robust || law == Law::SlotineLiRobust {
            laws::modifications(Law::SlotineLiRobust, model, &Tuning::default(), None)
        } else {
            Modifications::none()
        };
        let reference = JointTrajectory(move |t| traj.sample(t));
        let law = SlotineLi::new(model.clone(), cfg).ok()?;
        let law = StudySlotineLi {
            law,
            update: s.update,
            omega: s.omega,
        };
        let mut c = Controller::new(law, reference).sampled(1e-3).ok()?;
        run::run_sampled(&plant, &mut c, &case, false)
    } else {
        let tuning = Tuning {
            omega: s.omega,
            gamma: s.gamma,
            ..Tuning::default()
        }
        .scaled_to::<N, P>();
        run::run_law(law, model, &plant, &case, &tuning, false)
    };
    trace.ok().map(|t| Metrics::of(&t, Some(&truth)))
}

fn report<M, const N: usize, const P: usize>(
    model: &M,
    label: &str,
    law: Law,
    s: &Setting,
    runs: usize,
    seconds: f64,
) where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let results: Vec<Option<Metrics>> = (0..runs)
        .into_par_iter()
        .map(|i| run_one(model, law, s, i, seconds))
        .collect();
    let bounded: Vec<&Metrics> = results
        .iter()
        .flatten()
        .filter(|m| m.finite && m.diverged_at.is_none() && m.joint_max < 1.0)
        .collect();
    let mut finals: Vec<f64> = bounded.iter().map(|m| m.final_joint_rms).collect();
    finals.sort_by(f64::total_cmp);
    let mut perr: Vec<f64> = bounded.iter().filter_map(|m| m.parameter_error).collect();
    perr.sort_by(f64::total_cmp);
    let first = results[0].map_or(f64::NAN, |m| m.final_joint_rms);
    let med = |v: &[f64]| v.get(v.len() / 2).copied().unwrap_or(f64::NAN);
    let conv = finals.iter().filter(|&&e| e < 1e-3).count();
    let peak = bounded.iter().map(|m| m.peak_torque).fold(0.0, f64::max);
    println!(
        "| {} | {} | {label} | {:.2e} | {:.2e} | {:.2e} | {:.3} | {}/{runs} | {conv}/{runs} | {:.0} |",
        M::NAME,
        law.name(),
        first,
        med(&finals),
        finals.last().copied().unwrap_or(f64::NAN),
        med(&perr),
        bounded.len(),
        peak
    );
}

fn study<M, const N: usize, const P: usize>(model: &M, factor: &str, runs: usize, seconds: f64)
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    println!(
        "| robot | law | setting | run 0 final RMS | median final RMS | worst | median ‖λ̃‖/‖λ‖ | bounded | < 1e-3 | peak τ |\n|---|---|---|---|---|---|---|---|---|---|"
    );
    let d = Setting::default();
    let sl = Law::SlotineLi;
    match factor {
        "omega" => {
            for omega in [5.0, 10.0, 20.0, 40.0] {
                let s = Setting { omega, ..d };
                report(
                    model,
                    &format!("ω = {omega}"),
                    Law::ComputedTorque,
                    &s,
                    runs,
                    seconds,
                );
                report(model, &format!("ω = {omega}"), sl, &s, runs, seconds);
            }
        }
        "gamma" => {
            for omega in [5.0, 20.0] {
                for gamma in [0.1, 1.0, 10.0, 100.0] {
                    let s = Setting { omega, gamma, ..d };
                    report(
                        model,
                        &format!("ω = {omega}, γ = {gamma}"),
                        sl,
                        &s,
                        runs,
                        seconds,
                    );
                }
            }
        }
        "scaling" => {
            for omega in [5.0, 20.0] {
                for (scaling, gammas) in [
                    (Scaling::Today, [1.0, 10.0, 100.0]),
                    (Scaling::ColumnNorms, [0.01, 0.1, 1.0]),
                    (Scaling::Relative, [0.01, 0.1, 1.0]),
                ] {
                    for gamma in gammas {
                        let s = Setting {
                            omega,
                            gamma,
                            scaling,
                            ..d
                        };
                        report(
                            model,
                            &format!("ω = {omega}, {scaling:?}, γ = {gamma}"),
                            sl,
                            &s,
                            runs,
                            seconds,
                        );
                    }
                }
            }
        }
        "update" => {
            for omega in [5.0, 20.0] {
                for gamma in [1.0, 10.0, 100.0, 1000.0] {
                    for update in [Update::Euler, Update::Implicit] {
                        let s = Setting {
                            omega,
                            gamma,
                            update,
                            ..d
                        };
                        report(
                            model,
                            &format!("ω = {omega}, γ = {gamma}, {update:?}"),
                            sl,
                            &s,
                            runs,
                            seconds,
                        );
                    }
                }
            }
        }
        "excitation" => {
            for omega in [5.0, 20.0] {
                for (amplitude, frequency) in [(0.3, 1.0), (0.6, 1.0), (0.3, 2.0), (0.6, 2.0)] {
                    let s = Setting {
                        omega,
                        amplitude,
                        frequency,
                        ..d
                    };
                    report(
                        model,
                        &format!("ω = {omega}, a = {amplitude}, f × {frequency}"),
                        sl,
                        &s,
                        runs,
                        seconds,
                    );
                }
            }
        }
        "metric" => {
            for omega in [20.0, 40.0] {
                for gamma in [0.25, 1.0, 4.0] {
                    for update in [Update::Euler, Update::Capped] {
                        let s = Setting {
                            omega,
                            gamma,
                            update,
                            scaling: Scaling::Metric,
                            ..d
                        };
                        report(
                            model,
                            &format!("ω = {omega}, Metric, γ = {gamma}, {update:?}"),
                            sl,
                            &s,
                            runs,
                            seconds,
                        );
                    }
                }
            }
        }
        "nam" => {
            for omega in [10.0, 20.0, 40.0] {
                let s = Setting { omega, ..d };
                for law in [Law::Nam, Law::NamRobust, Law::Composite] {
                    report(model, &format!("ω = {omega}"), law, &s, runs, seconds);
                }
            }
        }
        "robust" => {
            for omega in [5.0, 20.0] {
                for robust in [false, true] {
                    let s = Setting { omega, robust, ..d };
                    report(
                        model,
                        &format!("ω = {omega}, projection {robust}"),
                        sl,
                        &s,
                        runs,
                        seconds,
                    );
                }
            }
        }
        "laws" => {
            for omega in [5.0, 20.0] {
                let s = Setting { omega, ..d };
                for law in Law::ALL {
                    report(model, &format!("ω = {omega}"), law, &s, runs, seconds);
                }
            }
        }
        "trace" => {
            let omega = std::env::var("OMEGA")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(20.0);
            let gamma = std::env::var("GAMMA")
                .ok()
                .and_then(|v| v.parse().ok())
                .unwrap_or(1.0);
            let mut s = Setting { omega, gamma, ..d };
            if std::env::var("METRIC").is_ok() {
                s.scaling = Scaling::Metric;
            }
            if std::env::var("CAPPED").is_ok() {
                s.update = Update::Capped;
            }
            trace(model, &s, runs);
        }
        other => eprintln!("unknown factor {other}"),
    }
}

/// Prints one Slotine–Li run (index `index`) every 0.5 s: ‖e‖, ‖s‖, max |τ|, ‖λ̂ − λ‖.
fn trace<M, const N: usize, const P: usize>(model: &M, s: &Setting, index: usize)
where
    M: Manipulator<N, P> + Clone + Send + Sync + 'static,
{
    let traj = trajectory(profile::home::<M, N, P>(), s);
    let (case, truth) = case(model, traj, index, 20.0);
    let plant = Plant::new(model.clone(), truth);
    let mut cfg = SlotineLiConfig::new(s.omega, 1.0, 1.0, case.lambda_hat0);
    cfg.kd = profile::home_inertia(model) * s.omega;
    cfg.gamma = gamma_vector(model, s, &traj);
    let reference = JointTrajectory(move |t| traj.sample(t));
    let Ok(law) = SlotineLi::new(model.clone(), cfg) else {
        return;
    };
    let law = StudySlotineLi {
        law,
        update: s.update,
        omega: s.omega,
    };
    let Ok(mut c) = Controller::new(law, reference).sampled(1e-3) else {
        return;
    };
    let Ok(t) = run::run_sampled(&plant, &mut c, &case, false) else {
        return;
    };
    println!("diverged at {:?}", t.diverged_at);
    let q0 = case.q0;
    let d_true = model.mass_matrix(&q0, &truth);
    let d_hat = model.mass_matrix(&q0, &case.lambda_hat0);
    let (e_true, _) = dynreg::linalg::jacobi_eigen(&d_true);
    let (e_hat, _) = dynreg::linalg::jacobi_eigen(&d_hat);
    let (e_home, _) = dynreg::linalg::jacobi_eigen(&profile::home_inertia(model));
    println!("eig D(q0) {e_true:.4}\neig D^(q0) {e_hat:.4}\neig D_home {e_home:.4}");
    if let Some(ch) = d_true.cholesky() {
        let l = ch.l();
        let li = l.try_inverse().unwrap_or_else(Matrix::identity);
        let a = li * (d_hat + profile::home_inertia(model)) * li.transpose() * (s.omega * 1e-3);
        let (ev, _) = dynreg::linalg::jacobi_eigen(&a);
        println!("eig h ω D^-1 (D^ + D_home): {ev:.4}");
    }
    for x in t.samples.iter().step_by(10) {
        println!(
            "t {:5.2} e {:.3e} qmax {:.2} tau {:.1} dl {:.3e} q {:?}",
            x.t,
            (x.q - x.q_desired).norm(),
            (x.q - x.q_desired).amax(),
            x.torque.amax(),
            (x.lambda_hat - truth).norm(),
            x.q.as_slice()
                .iter()
                .map(|v| (v * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
    }
}

/// The composite law of the `arms` sweep (its cases: ±30 %, payload, ±0.2 rad offsets, 20 s)
/// with the controller's reference starting at the measured state and joining the trajectory
/// after T s (`tuned::start_blend`), T = 0 (the sweep as it is), 0.25, 0.5, 1 and 2 s, or only
/// `--blend T`.
/// `panda_base` runs on the Panda plant with λ̂(0) the base part of the perturbed λ.
fn blend_study(robot: &str, runs: usize, g0: f64, omega: f64, only: Option<f64>) {
    use dynreg::control::tuning::TuningSettings;
    use dynreg_examples::tuned::{self, SweepSettings, TunedLaw};
    println!(
        "| T (s) | g0 | ω | bounded | converged | median final (rad) | worst | median ‖λ̂ − λ‖/‖λ‖ |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let all = [0.0, 0.25, 0.5, 1.0, 2.0];
    for blend in only.map_or(all.to_vec(), |t| vec![t]) {
        let settings = SweepSettings {
            runs,
            law: TunedLaw::CompositeLeastSquares { initial_gain: g0 },
            tuning: TuningSettings::at_bandwidth(omega),
            start_blend: blend,
            ..SweepSettings::default()
        };
        let o = match robot {
            "panda" => tuned::sweep(&Panda, &settings, |_| {}),
            "panda_base" => tuned::sweep_on(
                &PandaBase,
                &Panda,
                |x| PandaBase.base_from_full(x),
                &settings,
                |_| {},
            ),
            "kinova" => tuned::sweep(&dynreg_robots::kinova::Kinova, &settings, |_| {}),
            "ur5" => tuned::sweep(&Ur5, &settings, |_| {}),
            "ur5_base" => tuned::sweep_on(
                &dynreg_robots::ur5_base::Ur5Base,
                &Ur5Standard,
                |x| dynreg_robots::ur5_base::Ur5Base.base_from_full(x),
                &settings,
                |_| {},
            ),
            _ => tuned::sweep(&Ur5Standard, &settings, |_| {}),
        };
        println!(
            "| {blend} | {g0} | {omega} | {}/{runs} | {} | {:.2e} | {:.2e} | {:.1e} |",
            o.bounded, o.converged, o.median_final, o.worst_final, o.median_estimate_error
        );
    }
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let value = |flag: &str| {
        a.iter()
            .position(|x| x == flag)
            .and_then(|i| a.get(i + 1))
            .and_then(|v| v.parse::<f64>().ok())
    };
    let runs = value("--runs").map_or(4, |r| r as usize).max(1);
    let seconds = value("--seconds").unwrap_or(20.0);
    let robot = a.get(1).map_or("ur5_standard", String::as_str);
    let factor = a.get(2).map_or("omega", String::as_str);
    println!("{robot}, {factor}: {runs} runs of {seconds} s at 1 kHz\n");
    if factor == "blend" {
        let g0 = value("--g0").unwrap_or(10.0);
        let omega = value("--omega").unwrap_or(60.0);
        blend_study(robot, runs, g0, omega, value("--blend"));
        return;
    }
    match robot {
        "ur5_standard" => study(&Ur5Standard, factor, runs, seconds),
        "panda" => study(&Panda, factor, runs, seconds),
        "ur5" => study(&Ur5, factor, runs, seconds),
        other => eprintln!("unknown robot {other}"),
    }
}
