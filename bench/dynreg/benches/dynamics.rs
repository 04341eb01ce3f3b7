//! Criterion timings of the generated models on bench/states/NAME.txt. Each iteration runs one
//! call per state (K calls); bench/table.py divides by K. Lines starting with `meta` and `check`
//! on stdout are read by bench/table.py too.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynreg::{Derivatives, Manipulator};
use dynreg_bench::{check, forward_dynamics, read_states, sincos_all, sincos_all_libm};

fn bench_model<const N: usize, const P: usize, M: Derivatives<N, P>>(
    c: &mut Criterion,
    robot: &str,
    model: &M,
) {
    let states = read_states::<N>(robot);
    match check(model, &states) {
        Ok(errors) => {
            for (function, err) in errors {
                println!("check {robot} {function} dynreg {err:.3e}");
            }
        }
        Err(e) => panic!("{robot}: {e}"),
    }
    println!(
        "meta {robot} {} N={N} P={P} K={}",
        M::NAME,
        states.states.len()
    );
    // λ goes through black_box like the states: a model's λ is data that changes (an adaptive
    // law updates it every step), so the compiler must not fold or hoist work on it out of the loop.
    // Results are read through a reference, as the C++ harness reads its outputs in place: a
    // by-value black_box would add a copy of the returned matrix to every call.
    let lambda = model.nominal();
    let s = &states.states;
    let mut g = c.benchmark_group(robot);
    dynreg_bench::flat(&mut g);
    g.bench_function("sincos", |b| {
        b.iter(|| {
            for x in s {
                black_box(&sincos_all(black_box(&x.q)));
            }
        })
    });
    g.bench_function("sincos_libm", |b| {
        b.iter(|| {
            for x in s {
                black_box(&sincos_all_libm(black_box(&x.q)));
            }
        })
    });
    g.bench_function("id", |b| {
        b.iter(|| {
            for x in s {
                black_box(&model.inverse_dynamics(
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&x.qdd),
                    black_box(&lambda),
                ));
            }
        })
    });
    g.bench_function("mass", |b| {
        b.iter(|| {
            for x in s {
                black_box(&model.mass_matrix(black_box(&x.q), black_box(&lambda)));
            }
        })
    });
    g.bench_function("gravity", |b| {
        b.iter(|| {
            for x in s {
                black_box(&model.gravity(black_box(&x.q), black_box(&lambda)));
            }
        })
    });
    g.bench_function("coriolis", |b| {
        b.iter(|| {
            for x in s {
                black_box(&model.coriolis_and_friction(
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&lambda),
                ));
            }
        })
    });
    g.bench_function("regressor", |b| {
        b.iter(|| {
            for x in s {
                black_box(&model.regressor(black_box(&x.q), black_box(&x.qd), black_box(&x.qdd)));
            }
        })
    });
    g.bench_function("fd", |b| {
        b.iter(|| {
            for x in s {
                black_box(&forward_dynamics(
                    model,
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&x.tau),
                    black_box(&lambda),
                ));
            }
        })
    });
    // ∂τ/∂q and ∂τ/∂q̇ together, as computeRNEADerivatives computes them.
    g.bench_function("id_derivs", |b| {
        b.iter(|| {
            for x in s {
                let (q, qd, lambda) = (black_box(&x.q), black_box(&x.qd), black_box(&lambda));
                black_box(&model.inverse_dynamics_dq(q, qd, black_box(&x.qdd), lambda));
                black_box(&model.inverse_dynamics_dqd(q, qd, lambda));
            }
        })
    });
    g.bench_function("fd_derivs", |b| {
        b.iter(|| {
            for x in s {
                black_box(&model.forward_dynamics_derivatives(
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&x.tau),
                    black_box(&lambda),
                ));
            }
        })
    });
    g.bench_function("gravity_derivs", |b| {
        b.iter(|| {
            for x in s {
                black_box(&model.gravity_dq(black_box(&x.q), black_box(&lambda)));
            }
        })
    });
    g.finish();
}

/// The base-parameter model beside the full-λ one on the same states: `id_full`, `regressor_full`
/// (the 10 standard parameters of every body), `id_base`, `regressor_base` (the B base
/// parameters), in the robot's group. Prints `base ROBOT MODULE` for bench/table.py (operation
/// counts) and checks that both give the same torque at λ_base = map(λ).
fn bench_base<const N: usize, const P: usize, const B: usize, F, M>(
    c: &mut Criterion,
    robot: &str,
    full: &F,
    base: &M,
    map: impl Fn(&dynreg::Vector<P>) -> dynreg::Vector<B>,
) where
    F: Manipulator<N, P>,
    M: Manipulator<N, B>,
{
    let states = read_states::<N>(robot);
    let (lf, lb) = (full.nominal(), map(&full.nominal()));
    for x in &states.states {
        let (a, b) = (
            full.inverse_dynamics(&x.q, &x.qd, &x.qdd, &lf),
            base.inverse_dynamics(&x.q, &x.qd, &x.qdd, &lb),
        );
        assert!(
            (a - b).amax() <= 1e-12 * a.amax().max(1.0),
            "{robot}: base and full torques differ"
        );
    }
    println!("base {robot} {}", M::NAME);
    let s = &states.states;
    let mut g = c.benchmark_group(robot);
    dynreg_bench::flat(&mut g);
    g.bench_function("id_full", |b| {
        b.iter(|| {
            for x in s {
                black_box(&full.inverse_dynamics(
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&x.qdd),
                    black_box(&lf),
                ));
            }
        })
    });
    g.bench_function("regressor_full", |b| {
        b.iter(|| {
            for x in s {
                black_box(&full.regressor(black_box(&x.q), black_box(&x.qd), black_box(&x.qdd)));
            }
        })
    });
    g.bench_function("id_base", |b| {
        b.iter(|| {
            for x in s {
                black_box(&base.inverse_dynamics(
                    black_box(&x.q),
                    black_box(&x.qd),
                    black_box(&x.qdd),
                    black_box(&lb),
                ));
            }
        })
    });
    g.bench_function("regressor_base", |b| {
        b.iter(|| {
            for x in s {
                black_box(&base.regressor(black_box(&x.q), black_box(&x.qd), black_box(&x.qdd)));
            }
        })
    });
    g.finish();
}

/// Prints `f32 ROBOT FUNCTION ABS REL` lines: the largest |f32 − f64| of the generated f32 variant
/// over the states, and that divided by the largest |f64| entry (normwise relative error), and
/// times the f32 inverse dynamics.
macro_rules! f32_variant {
    ($c:expr, $robot:literal, $model:expr, $n:literal) => {{
        let model = &$model;
        let states = read_states::<$n>($robot);
        let lambda = Manipulator::nominal(model);
        let lambda32 = lambda.cast::<f32>();
        let mut worst = [(0.0_f64, 0.0_f64); 5];
        let mut update = |k: usize, a: &[f32], b: &[f64]| {
            for (x, y) in a.iter().zip(b) {
                worst[k].0 = worst[k].0.max((f64::from(*x) - y).abs());
                worst[k].1 = worst[k].1.max(y.abs());
            }
        };
        for x in &states.states {
            let (q, qd, qdd) = (x.q.cast::<f32>(), x.qd.cast::<f32>(), x.qdd.cast::<f32>());
            update(
                0,
                model
                    .inverse_dynamics_f32(&q, &qd, &qdd, &lambda32)
                    .as_slice(),
                model
                    .inverse_dynamics(&x.q, &x.qd, &x.qdd, &lambda)
                    .as_slice(),
            );
            update(
                1,
                model.mass_matrix_f32(&q, &lambda32).as_slice(),
                model.mass_matrix(&x.q, &lambda).as_slice(),
            );
            update(
                2,
                model.gravity_f32(&q, &lambda32).as_slice(),
                model.gravity(&x.q, &lambda).as_slice(),
            );
            update(
                3,
                model
                    .coriolis_and_friction_f32(&q, &qd, &lambda32)
                    .as_slice(),
                model.coriolis_and_friction(&x.q, &x.qd, &lambda).as_slice(),
            );
            update(
                4,
                model.regressor_f32(&q, &qd, &qdd).as_slice(),
                model.regressor(&x.q, &x.qd, &x.qdd).as_slice(),
            );
        }
        for (name, (abs, scale)) in ["id", "mass", "gravity", "coriolis", "regressor"]
            .iter()
            .zip(worst)
        {
            println!("f32 {} {name} {abs:.3e} {:.3e}", $robot, abs / scale);
        }
        let s32: Vec<_> = states
            .states
            .iter()
            .map(|x| (x.q.cast::<f32>(), x.qd.cast::<f32>(), x.qdd.cast::<f32>()))
            .collect();
        let mut g = $c.benchmark_group($robot);
        dynreg_bench::flat(&mut g);
        g.bench_function("id_f32", |b| {
            b.iter(|| {
                for (q, qd, qdd) in &s32 {
                    black_box(&model.inverse_dynamics_f32(
                        black_box(q),
                        black_box(qd),
                        black_box(qdd),
                        black_box(&lambda32),
                    ));
                }
            })
        });
        g.finish();
    }};
}

fn dynamics(c: &mut Criterion) {
    bench_model(c, "planar2", &dynreg_bench::planar2_rigid::Planar2Rigid);
    bench_model(c, "ur5", &dynreg_robots::ur5_standard::Ur5Standard);
    bench_model(c, "panda", &dynreg_bench::panda_rigid::PandaRigid);
    use dynreg_robots::{panda::Panda, panda_base::PandaBase, ur5_base::Ur5Base};
    bench_base(
        c,
        "ur5",
        &dynreg_robots::ur5_standard::Ur5Standard,
        &Ur5Base,
        |l| Ur5Base.base_from_full(l),
    );
    bench_base(c, "panda", &Panda, &PandaBase, |l| {
        PandaBase.base_from_full(l)
    });
    f32_variant!(c, "planar2", dynreg_bench::planar2_rigid::Planar2Rigid, 2);
    f32_variant!(c, "ur5", dynreg_robots::ur5_standard::Ur5Standard, 6);
    f32_variant!(c, "panda", dynreg_bench::panda_rigid::PandaRigid, 7);
}

criterion_group! {
    name = benches;
    config = dynreg_bench::criterion_config();
    targets = dynamics
}
criterion_main!(benches);
