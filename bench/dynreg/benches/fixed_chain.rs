//! Reading and evaluating a long fixed chain: one revolute joint, then N fixed links. Every
//! link's pose in its body is computed once, in depth-first order, so the cost is linear in N
//! (`codegen/tests/hostile_input.rs` checks the 20,000-link result).

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dynreg_codegen::model::parse_urdf;
use dynreg_codegen::numeric::Robot;
use std::hint::black_box;

fn chain(fixed: usize) -> String {
    let mut xml = String::from(
        "<robot name=\"chain\"><link name=\"base\"/>\
         <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"l0\"/>\
         <axis xyz=\"0 0 1\"/></joint>\
         <link name=\"l0\"><inertial><mass value=\"1\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
    );
    for i in 1..=fixed {
        xml.push_str(&format!(
            "<joint name=\"f{i}\" type=\"fixed\"><origin xyz=\"0.001 0 0\"/>\
             <parent link=\"l{}\"/><child link=\"l{i}\"/></joint>\
             <link name=\"l{i}\"><inertial><mass value=\"0.001\"/>\
             <inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>",
            i - 1
        ));
    }
    xml + "</robot>"
}

fn fixed_chain(c: &mut Criterion) {
    let mut group = c.benchmark_group("fixed_chain");
    group.sample_size(10);
    for n in [5_000, 10_000, 20_000, 40_000] {
        let xml = chain(n);
        let model = parse_urdf(&xml, "chain.urdf").expect("valid chain");
        // What `dynreg eval` does per file: read, build the oracle, evaluate one state.
        group.bench_with_input(BenchmarkId::new("eval", n), &xml, |b, xml| {
            b.iter(|| {
                let model = parse_urdf(black_box(xml), "chain.urdf").expect("valid chain");
                let robot = Robot::new(&model, [0.0, 0.0, -9.81]).expect("robot");
                black_box(robot.mass_matrix(&[0.3]));
                black_box(robot.link_poses(&[0.3]));
            })
        });
        // The part that was quadratic: every link's pose in its body, and the merged bodies.
        group.bench_with_input(
            BenchmarkId::new("poses_and_bodies", n),
            &model,
            |b, model| {
                b.iter(|| {
                    black_box(model.link_poses_in_body());
                    black_box(model.body_params());
                })
            },
        );
        group.bench_with_input(BenchmarkId::new("inspect_report", n), &model, |b, model| {
            b.iter(|| black_box(dynreg_codegen::cli::inspect::report(model)))
        });
    }
    group.finish();
}

criterion_group!(benches, fixed_chain);
criterion_main!(benches);
