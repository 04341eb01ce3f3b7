//! One step of the sampled-data Nam controller, of sampled Slotine–Li (forward Euler and the
//! normalized update), of the composite law (least squares over the tuned Slotine–Li
//! configuration) and of computed torque (h = 1 ms) on the generated models, at the
//! measurements of bench/states/NAME.txt. Each iteration runs one step per state (K steps);
//! bench/table.py divides by K. The model is robots/panda: all 70 standard parameters uncertain.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynreg::control::SampledController;
use dynreg::control::gains::Gains;
use dynreg::control::law::{Controller, Discretization};
use dynreg::control::nam::{DiscreteUpdate, Nam, NamConfig};
use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg::{Manipulator, Vector};
use dynreg_bench::read_states;

const H: f64 = 1e-3;

fn bench_step<const N: usize, const P: usize, M: Manipulator<N, P> + Clone>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    let states = read_states::<N>(robot);
    let k = states.states.len();
    let group = format!("{robot}_nam");
    println!("meta {group} {} N={N} P={P} K={k}", M::NAME);
    let mut g = c.benchmark_group(group);
    dynreg_bench::flat(&mut g);
    for (id, update) in [
        ("nam_step_euler", DiscreteUpdate::ForwardEuler),
        ("nam_step_implicit", DiscreteUpdate::Implicit),
    ] {
        let q0 = states.states[0].q;
        // ω = 5 rad/s; the step's cost does not depend on ω.
        let gains = Gains::decoupled(5.0, 1.0).expect("gains");
        let mut config = NamConfig::new(gains, 1.0, model.nominal());
        config.update = update;
        let reference = move || {
            JointTrajectory(move |t: f64| JointSample {
                q: q0.map(|x| x + 0.1 * t.sin()),
                qd: Vector::<N>::from_element(0.1 * t.cos()),
                qdd: Vector::<N>::from_element(-0.1 * t.sin()),
            })
        };
        let nam = || {
            Controller::new(
                Nam::new(model.clone(), config).expect("config"),
                reference(),
            )
        };
        // The default discretization when it accepts the gain, else the held-input one (same
        // cost per step); the log says which.
        let mut ctl = match nam().sampled(H) {
            Ok(ctl) => ctl,
            Err(e) => {
                println!(
                    "note {robot} {id}: default discretization refused ({e}), held input used"
                );
                nam()
                    .sampled_with(H, Discretization::HeldInput)
                    .expect("period")
            }
        };
        let mut t = 0.0;
        g.bench_function(id, |b| {
            b.iter(|| {
                // Restart each pass so λ̂ does not drift over millions of unrelated measurements.
                ctl.reset(0.0, &states.states[0].q, &states.states[0].qd);
                t = 0.0;
                for x in &states.states {
                    black_box(&ctl.step(t, black_box(&x.q), black_box(&x.qd)));
                    t += H;
                }
            })
        });
    }
    g.finish();
}

/// One step of sampled Slotine–Li, forward Euler against the normalized update
/// (`control::normalized`), with the gains of `control::tuning` at ω = 40 rad/s.
fn bench_slotine_li<const N: usize, const P: usize, M: Manipulator<N, P> + Clone>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    use dynreg::control::normalized::Update;
    use dynreg::control::slotine_li::SlotineLi;
    use dynreg::control::tuning::{ModelTuning, TuningSettings};
    let states = read_states::<N>(robot);
    let k = states.states.len();
    let group = format!("{robot}_slotine_li");
    println!("meta {group} {} N={N} P={P} K={k}", M::NAME);
    let mut g = c.benchmark_group(group);
    dynreg_bench::flat(&mut g);
    let q0 = states.states[0].q;
    let reference = move || {
        JointTrajectory(move |t: f64| JointSample {
            q: q0.map(|x| x + 0.1 * t.sin()),
            qd: Vector::<N>::from_element(0.1 * t.cos()),
            qdd: Vector::<N>::from_element(-0.1 * t.sin()),
        })
    };
    let samples: Vec<JointSample<N>> = states
        .states
        .iter()
        .map(|x| JointSample {
            q: x.q,
            qd: x.qd,
            qdd: Vector::<N>::zeros(),
        })
        .collect();
    let gains = ModelTuning::from_model(
        model,
        &model.nominal(),
        &q0,
        &samples,
        TuningSettings::at_bandwidth(40.0),
    )
    .expect("tuning");
    let law = |update: Update<P>| {
        let mut config = gains.slotine_li_config(&model.nominal());
        config.update = update;
        SlotineLi::new(model.clone(), config).expect("config")
    };
    let mut euler = Controller::new(law(Update::Euler), reference())
        .sampled(H)
        .expect("period");
    let mut normalized = Controller::new(law(gains.update()), reference())
        .sampled(H)
        .expect("period");
    let controllers: [(&str, &mut dyn SampledController<N, P>); 2] = [
        ("slotine_li_step_euler", &mut euler),
        ("slotine_li_step_normalized", &mut normalized),
    ];
    for (id, ctl) in controllers {
        g.bench_function(id, |b| {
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

/// One step of the composite law (least squares, G(0) = 10·Γ, forgetting 1/s, the gains of
/// `control::tuning` at ω = 60 rad/s with the normalized update, as the arms sweep runs it) and
/// of computed torque at the same bandwidth.
fn bench_composite_and_computed_torque<
    const N: usize,
    const P: usize,
    M: Manipulator<N, P> + Clone,
>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    use dynreg::control::composite::{Composite, CompositeConfig, Estimator};
    use dynreg::control::computed_torque::ComputedTorque;
    use dynreg::control::tuning::{ModelTuning, TuningSettings};
    let states = read_states::<N>(robot);
    let k = states.states.len();
    let group = format!("{robot}_composite_computed_torque");
    println!("meta {group} {} N={N} P={P} K={k}", M::NAME);
    let mut g = c.benchmark_group(group);
    dynreg_bench::flat(&mut g);
    let q0 = states.states[0].q;
    let reference = move || {
        JointTrajectory(move |t: f64| JointSample {
            q: q0.map(|x| x + 0.1 * t.sin()),
            qd: Vector::<N>::from_element(0.1 * t.cos()),
            qdd: Vector::<N>::from_element(-0.1 * t.sin()),
        })
    };
    let samples: Vec<JointSample<N>> = states
        .states
        .iter()
        .map(|x| JointSample {
            q: x.q,
            qd: x.qd,
            qdd: Vector::<N>::zeros(),
        })
        .collect();
    let gains = ModelTuning::from_model(
        model,
        &model.nominal(),
        &q0,
        &samples,
        TuningSettings::at_bandwidth(60.0),
    )
    .expect("tuning");
    let estimator = Estimator::LeastSquares {
        initial_gain: 10.0,
        forgetting: 1.0,
        max_trace: 100.0 * gains.gamma.sum(),
    };
    let config = CompositeConfig::new(gains.slotine_li_config(&model.nominal()), estimator);
    let mut composite = Controller::new(
        Composite::new(model.clone(), config).expect("config"),
        reference(),
    )
    .sampled(H)
    .expect("period");
    let ct_gains = Gains::decoupled(60.0, 1.0).expect("gains");
    let mut computed_torque = Controller::new(
        ComputedTorque::new(model.clone(), ct_gains, model.nominal()).expect("config"),
        reference(),
    )
    .sampled(H)
    .expect("period");
    let controllers: [(&str, &mut dyn SampledController<N, P>); 2] = [
        ("composite_step_least_squares", &mut composite),
        ("computed_torque_step", &mut computed_torque),
    ];
    for (id, ctl) in controllers {
        g.bench_function(id, |b| {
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

fn controller(c: &mut Criterion) {
    bench_step(c, "panda", &dynreg_robots::panda::Panda);
    bench_slotine_li(c, "panda", &dynreg_robots::panda::Panda);
    bench_composite_and_computed_torque(c, "panda", &dynreg_robots::panda::Panda);
}

criterion_group! {
    name = benches;
    config = dynreg_bench::criterion_config();
    targets = controller
}
criterion_main!(benches);
