//! One step of the sampled-data Nam controller (h = 1 ms) on the generated models, at the
//! measurements of bench/states/NAME.txt. Each iteration runs one step per state (K steps);
//! bench/table.py divides by K.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use dynreg::Manipulator;
use dynreg::control::SampledController;
use dynreg::control::gains::Gains;
use dynreg::control::nam::{DiscreteUpdate, Nam, NamConfig};
use dynreg::control::reference::{JointSample, JointTrajectory};
use dynreg_bench::read_states;

const H: f64 = 1e-3;

fn bench_step<const N: usize, const P: usize, M: Manipulator<N, P> + Clone>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    let states = read_states::<N>(robot);
    let k = states.states.len();
    println!("meta {robot} {} N={N} P={P} K={k}", M::NAME);
    let mut g = c.benchmark_group(robot);
    for (id, update) in [
        ("nam_step_euler", DiscreteUpdate::ForwardEuler),
        ("nam_step_implicit", DiscreteUpdate::Implicit),
    ] {
        let q0 = states.states[0].q;
        let reference = JointTrajectory(move |t: f64| JointSample {
            q: q0.map(|x| x + 0.1 * t.sin()),
            qd: dynreg::Vector::<N>::from_element(0.1 * t.cos()),
            qdd: dynreg::Vector::<N>::from_element(-0.1 * t.sin()),
        });
        let gains = Gains::decoupled(10.0, 1.0).expect("gains");
        let config = NamConfig::new(gains, 1.0, model.nominal());
        let nam = Nam::new(model.clone(), reference, config).expect("config");
        let mut ctl = nam.sampled(H, update).expect("period");
        let mut t = 0.0;
        g.bench_function(id, |b| {
            b.iter(|| {
                // Restart each pass so λ̂ does not drift over millions of unrelated measurements.
                ctl.reset(0.0, &states.states[0].q, &states.states[0].qd);
                t = 0.0;
                for x in &states.states {
                    black_box(ctl.step(t, black_box(&x.q), black_box(&x.qd)));
                    t += H;
                }
            })
        });
    }
    g.finish();
}

fn controller(c: &mut Criterion) {
    bench_step(c, "panda", &dynreg_robots::panda::Panda);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    targets = controller
}
criterion_main!(benches);
