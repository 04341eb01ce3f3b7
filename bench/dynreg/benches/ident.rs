//! Identification: the stacked base regressor of the Panda (43 base parameters) at 10,000 samples
//! of an excitation trajectory, as `dynreg_ident::estimate::stack` builds it (70,000 × 43).
//! `cargo bench -p dynreg-bench --bench ident`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use dynreg_ident::estimate::stack;
use dynreg_ident::excite::{ExcitationConfig, random_trajectory};
use dynreg_ident::fourier::limits_from_urdf;
use dynreg_ident::generated;
use dynreg_robots::{panda::Panda, panda_base::PandaBase};

fn bench(c: &mut Criterion) {
    let urdf =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/panda/robot.urdf");
    let limits = limits_from_urdf(
        &dynreg_codegen::model::load_urdf(&urdf).expect("URDF"),
        false,
    )
    .expect("limits");
    let base = generated(PandaBase);
    let full = generated(Panda);
    let trajectory = random_trajectory(&base, &limits, &ExcitationConfig::default(), 1, false)
        .expect("trajectory");
    // 10,000 samples over one 10 s period.
    let mut samples = trajectory.samples(1000.0, 1.0);
    samples.t.truncate(10_000);
    samples.q.truncate(10_000);
    samples.qd.truncate(10_000);
    samples.qdd.truncate(10_000);
    let mut g = c.benchmark_group("ident");
    g.sample_size(20);
    g.bench_function("panda_stacked_base_regressor_10000", |b| {
        b.iter(|| black_box(stack(&base, black_box(&samples))))
    });
    g.bench_function("panda_stacked_full_regressor_10000", |b| {
        b.iter(|| black_box(stack(&full, black_box(&samples))))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
