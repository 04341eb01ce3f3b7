//! One step of the sampled-data Nam controller, of sampled Slotine–Li (forward Euler and the
//! normalized update), of the composite law (least squares over the tuned Slotine–Li
//! configuration) and of computed torque (h = 1 ms) on the generated models, at the
//! measurements of bench/states/NAME.txt. Each iteration runs one step per state (K steps);
//! bench/table.py divides by K. The model is robots/panda: all 70 standard parameters uncertain.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynreg::control::SampledController;
use dynreg::control::composite::{Composite, CompositeConfig, Estimator};
use dynreg::control::computed_torque::ComputedTorque;
use dynreg::control::gains::Gains;
use dynreg::control::law::{Controller, Discretization};
use dynreg::control::nam::{DiscreteUpdate, Nam, NamConfig};
use dynreg::control::normalized::Update;
use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg::control::slotine_li::SlotineLi;
use dynreg::control::tuning::{ModelTuning, TuningSettings};
use dynreg::{Manipulator, Vector};
use dynreg_bench::{States, read_states};

const H: f64 = 1e-3;

/// The reference every controller tracks: 0.1 rad sines about the first measured state.
fn reference<const N: usize>(q0: Vector<N>) -> JointTrajectory<impl FnMut(f64) -> JointSample<N>> {
    JointTrajectory(move |t: f64| JointSample {
        q: q0.map(|x| x + 0.1 * t.sin()),
        qd: Vector::<N>::from_element(0.1 * t.cos()),
        qdd: Vector::<N>::from_element(-0.1 * t.sin()),
    })
}

/// The gains of `control::tuning` at bandwidth `omega`, from the measured states as samples.
fn tuned<const N: usize, const P: usize, M: Manipulator<N, P>>(
    model: &M,
    states: &States<N>,
    omega: f64,
) -> ModelTuning<N, P> {
    let samples: Vec<JointSample<N>> = states
        .states
        .iter()
        .map(|x| JointSample {
            q: x.q,
            qd: x.qd,
            qdd: Vector::<N>::zeros(),
        })
        .collect();
    ModelTuning::from_model(
        model,
        &model.nominal(),
        &states.states[0].q,
        &samples,
        TuningSettings::at_bandwidth(omega),
    )
    .expect("tuning")
}

/// Times each controller over all states, one step per state, restarting each pass so λ̂ does
/// not drift over millions of unrelated measurements.
fn time_steps<const N: usize, const P: usize>(
    c: &mut Criterion,
    robot: &str,
    name: &str,
    group: &str,
    states: &States<N>,
    controllers: &mut [(&str, &mut dyn SampledController<N, P>)],
) {
    let k = states.states.len();
    let group = format!("{robot}_{group}");
    println!("meta {group} {name} N={N} P={P} K={k}");
    let mut g = c.benchmark_group(group);
    dynreg_bench::flat(&mut g);
    for (id, ctl) in controllers.iter_mut() {
        g.bench_function(*id, |b| {
            b.iter(|| {
                ctl.reset(0.0, &states.states[0].q, &states.states[0].qd);
                let mut t = 0.0;
                for x in &states.states {
                    black_box(&ctl.step(t, black_box(&x.q), black_box(&x.qd)));
                    t += H;
                }
            })
        });
    }
    g.finish();
}

/// Sampled Nam, forward Euler and the implicit update (ω = 5 rad/s; the step's cost does not
/// depend on ω).
fn bench_nam<const N: usize, const P: usize, M: Manipulator<N, P> + Clone>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    let states = read_states::<N>(robot);
    let q0 = states.states[0].q;
    let sampled = |update: DiscreteUpdate| {
        let gains = Gains::decoupled(5.0, 1.0).expect("gains");
        let mut config = NamConfig::new(gains, 1.0, model.nominal());
        config.update = update;
        let nam = || {
            Controller::new(
                Nam::new(model.clone(), config).expect("config"),
                reference(q0),
            )
        };
        // The default discretization when it accepts the gain, else the held-input one (same
        // cost per step); the log says which.
        nam().sampled(H).unwrap_or_else(|e| {
            println!(
                "note {robot} {update:?}: default discretization refused ({e}), held input used"
            );
            nam()
                .sampled_with(H, Discretization::HeldInput)
                .expect("period")
        })
    };
    let mut euler = sampled(DiscreteUpdate::ForwardEuler);
    let mut implicit = sampled(DiscreteUpdate::Implicit);
    time_steps(
        c,
        robot,
        M::NAME,
        "nam",
        &states,
        &mut [
            ("nam_step_euler", &mut euler),
            ("nam_step_implicit", &mut implicit),
        ],
    );
}

/// Sampled Slotine–Li, forward Euler against the normalized update (`control::normalized`),
/// with the gains of `control::tuning` at ω = 40 rad/s.
fn bench_slotine_li<const N: usize, const P: usize, M: Manipulator<N, P> + Clone>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    let states = read_states::<N>(robot);
    let gains = tuned(model, &states, 40.0);
    let sampled = |update: Update<P>| {
        let mut config = gains.slotine_li_config(&model.nominal());
        config.update = update;
        let law = SlotineLi::new(model.clone(), config).expect("config");
        Controller::new(law, reference(states.states[0].q))
            .sampled(H)
            .expect("period")
    };
    let mut euler = sampled(Update::Euler);
    let mut normalized = sampled(gains.update());
    time_steps(
        c,
        robot,
        M::NAME,
        "slotine_li",
        &states,
        &mut [
            ("slotine_li_step_euler", &mut euler),
            ("slotine_li_step_normalized", &mut normalized),
        ],
    );
}

/// The composite law (least squares, G(0) = 10·Γ, forgetting 1/s, the gains of
/// `control::tuning` at ω = 60 rad/s with the normalized update, as the arms sweep runs it) and
/// computed torque at the same bandwidth.
fn bench_composite_and_computed_torque<
    const N: usize,
    const P: usize,
    M: Manipulator<N, P> + Clone,
>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    let states = read_states::<N>(robot);
    let q0 = states.states[0].q;
    let gains = tuned(model, &states, 60.0);
    let estimator = Estimator::LeastSquares {
        initial_gain: 10.0,
        forgetting: 1.0,
        max_trace: 100.0 * gains.gamma.sum(),
    };
    let config = CompositeConfig::new(gains.slotine_li_config(&model.nominal()), estimator);
    let law = Composite::new(model.clone(), config).expect("config");
    let mut composite = Controller::new(law, reference(q0))
        .sampled(H)
        .expect("period");
    let ct_gains = Gains::decoupled(60.0, 1.0).expect("gains");
    let law = ComputedTorque::new(model.clone(), ct_gains, model.nominal()).expect("config");
    let mut computed_torque = Controller::new(law, reference(q0))
        .sampled(H)
        .expect("period");
    time_steps(
        c,
        robot,
        M::NAME,
        "composite_computed_torque",
        &states,
        &mut [
            ("composite_step_least_squares", &mut composite),
            ("computed_torque_step", &mut computed_torque),
        ],
    );
}

fn controller(c: &mut Criterion) {
    bench_nam(c, "panda", &dynreg_robots::panda::Panda);
    bench_slotine_li(c, "panda", &dynreg_robots::panda::Panda);
    bench_composite_and_computed_torque(c, "panda", &dynreg_robots::panda::Panda);
}

criterion_group! {
    name = benches;
    config = dynreg_bench::criterion_config();
    targets = controller
}
criterion_main!(benches);
