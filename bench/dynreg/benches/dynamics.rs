//! Criterion timings of the generated models on bench/states/NAME.txt. Each iteration runs one
//! call per state (K calls); bench/table.py divides by K. Lines starting with `meta` and `check`
//! on stdout are read by bench/table.py too.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use dynreg::Manipulator;
use dynreg_bench::{check, forward_dynamics, read_states, sincos_all};

fn bench_model<const N: usize, const P: usize, M: Manipulator<N, P>>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    let states = read_states::<N>(robot);
    match check(model, &states) {
        Ok(err) => println!("check {robot} id dynreg {err:.3e}"),
        Err(e) => panic!("{robot}: {e}"),
    }
    println!(
        "meta {robot} {} N={N} P={P} K={}",
        M::NAME,
        states.states.len()
    );
    let lambda = model.nominal();
    let s = &states.states;
    let mut g = c.benchmark_group(robot);
    g.bench_function("sincos", |b| {
        b.iter(|| {
            for x in s {
                black_box(sincos_all(black_box(&x.q)));
            }
        })
    });
    g.bench_function("id", |b| {
        b.iter(|| {
            for x in s {
                black_box(model.inverse_dynamics(
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&x.qdd),
                    &lambda,
                ));
            }
        })
    });
    g.bench_function("mass", |b| {
        b.iter(|| {
            for x in s {
                black_box(model.mass_matrix(black_box(&x.q), &lambda));
            }
        })
    });
    g.bench_function("gravity", |b| {
        b.iter(|| {
            for x in s {
                black_box(model.gravity(black_box(&x.q), &lambda));
            }
        })
    });
    g.bench_function("coriolis", |b| {
        b.iter(|| {
            for x in s {
                black_box(model.coriolis(black_box(&x.q), black_box(&x.qd), &lambda));
            }
        })
    });
    g.bench_function("regressor", |b| {
        b.iter(|| {
            for x in s {
                black_box(model.regressor(black_box(&x.q), black_box(&x.qd), black_box(&x.qdd)));
            }
        })
    });
    g.bench_function("fd", |b| {
        b.iter(|| {
            for x in s {
                black_box(forward_dynamics(
                    model,
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&x.tau),
                    &lambda,
                ));
            }
        })
    });
    g.finish();
}

fn dynamics(c: &mut Criterion) {
    bench_model(c, "planar2", &dynreg_robots::planar2::Planar2);
    bench_model(c, "ur5", &dynreg_robots::ur5::Ur5);
    bench_model(c, "panda", &dynreg_robots::panda::Panda);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(2));
    targets = dynamics
}
criterion_main!(benches);
