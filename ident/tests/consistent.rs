//! The physically consistent fit: every robot in robots/ (each generated model's own λ, and
//! every URDF with all its bodies' standard parameters) comes out inside the runtime's physical
//! set, and on data from a consistent arm it predicts the torques as well as least squares.

// Per-joint quantities of several vectors are compared by one joint index.
#![allow(clippy::needless_range_loop)]

use dynreg::control::robust::PhysicalSet;
use dynreg::{Axis, InertiaEntry, Manipulator, ParamKind, Vector};
use dynreg_codegen::{Spec, derive};
use dynreg_ident::consistent::{self, ConsistentConfig, Role, roles};
use dynreg_ident::estimate::{Weighting, least_squares, predict, stack};
use dynreg_ident::filter::{Preprocess, prepare};
use dynreg_ident::fourier::Fourier;
use dynreg_ident::study::{SensorNoise, exact, measured};
use dynreg_ident::{Model, SpecModel, generated};
use std::path::Path;

/// A smooth motion of every joint (±0.6 rad about 0.3 rad, a few harmonics), at rest at the ends.
fn motion(n: usize) -> Fourier {
    let free: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            (0..3)
                .map(|l| 0.3 * ((j * 7 + l * 3) as f64).sin())
                .collect()
        })
        .collect();
    let free_b: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            (0..3)
                .map(|l| 0.2 * ((j * 5 + l * 11) as f64).cos())
                .collect()
        })
        .collect();
    Fourier::from_free(0.2, vec![0.3; n], &free, &free_b)
}

/// A consistent "true" λ near nominal, its noisy log (1 % torque noise), and the fit.
fn fit_on(model: &dyn Model, seed: u64) -> (Vec<f64>, consistent::Consistent) {
    fit_with(model, seed, &ConsistentConfig::default())
}

fn fit_with(
    model: &dyn Model,
    seed: u64,
    config: &ConsistentConfig,
) -> (Vec<f64>, consistent::Consistent) {
    let kinds = model.param_kinds();
    let truth = consistent::perturbed(&kinds, &model.nominal(), 0.1, seed);
    let clean = exact(model, &truth, &motion(model.dof()), 200.0, 1.0);
    let (log, sigma) = measured(
        &clean,
        &SensorNoise {
            encoder_bits: 20,
            torque_fraction: 0.01,
            seed,
        },
        "log",
    );
    let samples = prepare(&log, &Preprocess::default()).unwrap();
    let sigma: Vec<f64> = sigma.iter().map(|s| s.max(1e-9)).collect();
    let fit = consistent::fit(
        &stack(model, &samples),
        &samples,
        &kinds,
        &model.nominal(),
        &sigma,
        config,
    )
    .unwrap();
    (truth, fit)
}

/// The fit says whether it stopped at its iteration cap or because no step helped any more.
#[test]
fn the_fit_reports_its_iteration_cap() {
    let model = generated(dynreg_robots::ur5_standard::Ur5Standard);
    let (_, full) = fit_on(&model, 3);
    assert!(full.converged, "{} iterations", full.iterations);
    assert!(full.iterations < ConsistentConfig::default().iterations);
    let capped = ConsistentConfig {
        iterations: 1,
        ..ConsistentConfig::default()
    };
    let (_, one) = fit_with(&model, 3, &capped);
    assert_eq!(one.iterations, 1);
    assert!(!one.converged);
    assert!(one.data_cost >= full.data_cost);
}

static CHECKED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

macro_rules! generated_model_is_consistent {
    ($module:ident, $ty:ident, $n:expr, $p:expr) => {{
        let model = generated(dynreg_robots::$module::$ty);
        let set = PhysicalSet::from_kinds(
            &<dynreg_robots::$module::$ty as Manipulator<$n, $p>>::PARAM_KINDS,
            0.0,
        );
        let (_, fit) = fit_on(&model, 5);
        assert!(
            set.contains(&Vector::<$p>::from_column_slice(&fit.lambda)),
            "{}: {:?}",
            stringify!($module),
            fit.lambda
        );
        CHECKED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }};
}

/// Each generated model's own λ (base models hold combinations, which the set leaves free).
#[test]
fn every_generated_model_fits_inside_its_physical_set() {
    dynreg_robots::for_each_robot!(generated_model_is_consistent);
    assert_eq!(CHECKED.load(std::sync::atomic::Ordering::Relaxed), 13);
}

/// The kinds of one standard body, for the runtime's check of that body alone.
fn body_kinds() -> [ParamKind; 10] {
    let mut k = [ParamKind::Mass { body: 0 }; 10];
    for (i, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
        k[1 + i] = ParamKind::FirstMoment { body: 0, axis };
    }
    for (i, entry) in InertiaEntry::ALL.into_iter().enumerate() {
        k[4 + i] = ParamKind::Inertia { body: 0, entry };
    }
    k
}

/// Every URDF of robots/ with every moving body's 10 standard parameters uncertain: each body
/// of the fit passes the runtime's pseudo-inertia check (margin 0), and has positive mass.
#[test]
fn every_urdf_with_standard_bodies_fits_consistent_bodies() {
    let set = PhysicalSet::from_kinds(&body_kinds(), 0.0);
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for (robot, tip) in [
        ("awkward", "tool"),
        ("kinova", "j2s6s200_end_effector"),
        ("panda", "panda_hand_tcp"),
        ("planar2", "tip"),
        ("ur5", "tool0"),
        ("xarm7", "link_eef"),
    ] {
        let path = robots.join(robot).join("robot.urdf");
        let urdf = dynreg_codegen::model::load_urdf(&path).unwrap();
        let spec_path = robots.join(robot).join("standard.toml");
        let spec = Spec::parse(
            &format!("urdf = \"robot.urdf\"\ntip = \"{tip}\"\nstandard_bodies = true\n"),
            &spec_path,
            &urdf,
        )
        .unwrap();
        let model = SpecModel::new(derive(&urdf, &spec).unwrap());
        let (_, fit) = fit_on(&model, 9);
        let mut bodies = 0;
        for role in roles(&model.param_kinds()) {
            if let Role::Body(idx) = role {
                let pi = Vector::<10>::from_fn(|k, _| fit.lambda[idx[k]]);
                assert!(
                    set.contains(&pi) && pi[0] > 0.0,
                    "{robot}: body {bodies}: {pi:?}"
                );
                bodies += 1;
            }
        }
        assert_eq!(bodies, model.dof(), "{robot}");
    }
}

/// On data from a consistent arm, the consistent fit predicts the torques within 10 % of the
/// noise level of the unconstrained weighted least squares (UR5 and Panda, 1 % torque noise).
#[test]
fn consistent_fit_predicts_like_least_squares() {
    use dynreg_robots::{
        panda::Panda, panda_base::PandaBase, ur5_base::Ur5Base, ur5_standard::Ur5Standard,
    };
    let pairs: [(&str, &dyn Model, &dyn Model); 2] = [
        ("ur5", &generated(Ur5Base), &generated(Ur5Standard)),
        ("panda", &generated(PandaBase), &generated(Panda)),
    ];
    for (robot, base, full) in pairs {
        let truth = consistent::perturbed(&full.param_kinds(), &full.nominal(), 0.1, 4);
        let clean = exact(full, &truth, &motion(full.dof()), 500.0, 2.0);
        let (log, sigma) = measured(
            &clean,
            &SensorNoise {
                encoder_bits: 20,
                torque_fraction: 0.01,
                seed: 4,
            },
            "log",
        );
        let samples = prepare(
            &log,
            &Preprocess {
                decimate: 5,
                ..Preprocess::default()
            },
        )
        .unwrap();
        let st = stack(base, &samples);
        let est = least_squares(
            &st,
            &samples.stacked_tau().unwrap(),
            &base.param_names(),
            Weighting::PerJoint,
        )
        .unwrap();
        let full_st = stack(full, &samples);
        let fit = consistent::fit(
            &full_st,
            &samples,
            &full.param_kinds(),
            &full.nominal(),
            &est.noise_std,
            &ConsistentConfig::default(),
        )
        .unwrap();
        let (a, b) = (predict(&st, &est.values), predict(&full_st, &fit.lambda));
        let n = full.dof();
        for j in 0..n {
            let gap = ((0..samples.len())
                .map(|k| (a[k * n + j] - b[k * n + j]).powi(2))
                .sum::<f64>()
                / samples.len() as f64)
                .sqrt();
            assert!(
                gap <= 0.1 * sigma[j],
                "{robot} joint {j}: gap {gap:.3e} vs noise {:.3e}",
                sigma[j]
            );
        }
    }
}
