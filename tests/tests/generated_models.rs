//! Every generated model in dynreg-robots, compiled, against the numeric Newton–Euler oracle of
//! its spec at random points and random parameters, and the structural properties the trait
//! documents: D symmetric positive definite, the Christoffel form of the Coriolis matrix
//! (Ḋ − 2C skew), the regressor identity and its split for arbitrary λ, the Slotine–Li identity,
//! and the map from physical symbols to λ.

mod support;

use dynreg::{Manipulator, Matrix, PhysicalParameters, Vector};
use support::{
    Oracle, Rng, TOL, assert_close, assert_symmetric_positive_definite, load, perturbed_symbols,
    robot_spec,
};

/// Parameter sets per robot (the first is nominal) and random states per parameter set.
const SYMBOL_TRIALS: usize = 3;
const STATES: usize = 3;
/// Step of the central differences and the tolerance of what they are compared with: the
/// truncation error is O(h²) and the rounding error O(ε/h), both far below 1e-7.
const STEP: f64 = 1e-5;
const DIFFERENCE_TOL: f64 = 1e-7;

fn seed(module: &str) -> u64 {
    module.bytes().fold(0x9E37_79B9_7F4A_7C15, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

fn random_state<const N: usize>(rng: &mut Rng) -> [Vector<N>; 3] {
    [
        rng.vector(std::f64::consts::PI),
        rng.vector(2.0),
        rng.vector(3.0),
    ]
}

/// ∂D/∂qₖ by central differences of the oracle's mass matrix.
fn mass_matrix_derivatives<const N: usize>(oracle: &Oracle, q: &Vector<N>) -> Vec<Matrix<N, N>> {
    (0..N)
        .map(|k| {
            let mut plus = *q;
            let mut minus = *q;
            plus[k] += STEP;
            minus[k] -= STEP;
            (oracle.mass_matrix(&plus) - oracle.mass_matrix(&minus)) / (2.0 * STEP)
        })
        .collect()
}

/// The Christoffel-form Coriolis matrix Cᵢⱼ = Σₖ ½(∂ₖDᵢⱼ + ∂ⱼDᵢₖ − ∂ᵢDⱼₖ)·q̇ₖ and Ḋ = Σₖ ∂ₖD·q̇ₖ.
fn christoffel<const N: usize>(
    dd: &[Matrix<N, N>],
    qd: &Vector<N>,
) -> (Matrix<N, N>, Matrix<N, N>) {
    let c = Matrix::<N, N>::from_fn(|i, j| {
        (0..N)
            .map(|k| 0.5 * (dd[k][(i, j)] + dd[j][(i, k)] - dd[i][(j, k)]) * qd[k])
            .sum()
    });
    let d_dot = (0..N).fold(Matrix::<N, N>::zeros(), |acc, k| acc + dd[k] * qd[k]);
    (c, d_dot)
}

fn check_against_oracle<M, const N: usize, const P: usize, const S: usize>(module: &str, robot: M)
where
    M: Manipulator<N, P> + PhysicalParameters<S, P>,
{
    let path = robot_spec(module);
    let (spec, model) = load(&path);
    let mut rng = Rng::new(seed(module));

    assert_eq!(
        M::SYMBOL_NAMES.to_vec(),
        spec.symbol_names(),
        "{module}: symbols"
    );
    assert_eq!(
        M::SYMBOL_NOMINAL.to_vec(),
        spec.nominal_symbols(),
        "{module}: symbol nominals"
    );
    let nominal_symbols = Vector::<S>::from_column_slice(&M::SYMBOL_NOMINAL);
    assert_close(
        &format!("{module}: NOMINAL = lambda_from_symbols(SYMBOL_NOMINAL)"),
        &robot.nominal(),
        &robot.lambda_from_symbols(&nominal_symbols),
        1e-14,
    );

    // Each λ entry is what its name spells: a monomial of the symbols, `a*b^2`, or for a base
    // model a combination of them, `a + 0.25*b - c`.
    let values = perturbed_symbols(&spec, &mut rng);
    let lambda = robot.lambda_from_symbols(&Vector::<S>::from_column_slice(&values));
    let monomial = |name: &str, text: &str| -> f64 {
        text.split('*')
            .map(|factor| {
                if let Ok(coefficient) = factor.parse::<f64>() {
                    return coefficient;
                }
                let (symbol, power) = match factor.rsplit_once('^') {
                    Some((symbol, power)) => {
                        (symbol, power.parse::<i32>().expect("an integer power"))
                    }
                    None => (factor, 1),
                };
                let index = M::SYMBOL_NAMES
                    .iter()
                    .position(|s| *s == symbol)
                    .unwrap_or_else(|| {
                        panic!("{module}: λ name {name:?} has no symbol {symbol:?}")
                    });
                values[index].powi(power)
            })
            .product()
    };
    for (k, name) in M::PARAM_NAMES.iter().enumerate() {
        let (mut value, mut size) = (0.0, 0.0_f64);
        for signed in name.split(" + ") {
            for (j, term) in signed.split(" - ").enumerate() {
                let sign = if j > 0 { -1.0 } else { 1.0 };
                let v = sign * monomial(name, term);
                value += v;
                size = size.max(v.abs());
            }
        }
        assert!(
            (lambda[k] - value).abs() <= 1e-12 * size.max(1.0),
            "{module}: λ[{k}] = {} but {name} = {value}",
            lambda[k]
        );
    }

    for trial in 0..SYMBOL_TRIALS {
        let symbols = if trial == 0 {
            spec.nominal_symbols()
        } else {
            perturbed_symbols(&spec, &mut rng)
        };
        let lambda = robot.lambda_from_symbols(&Vector::<S>::from_column_slice(&symbols));
        let oracle = Oracle::new(&spec, &model, &symbols);
        assert_eq!(
            M::JOINT_NAMES.to_vec(),
            oracle.joint_names(),
            "{module}: joint order"
        );
        for point in 0..STATES {
            let at = |what: &str| format!("{module} (parameters {trial}, point {point}): {what}");
            let [q, mut qd, qdd] = random_state::<N>(&mut rng);
            if point == 0 {
                // A joint at rest: its Coulomb friction is coulomb·sign(0) = 0.
                qd[N - 1] = 0.0;
            }
            let (qd_r, qdd_r) = (rng.vector::<N>(1.5), rng.vector::<N>(2.0));

            let tau = oracle.inverse_dynamics(&q, &qd, &qdd);
            assert_close(
                &at("inverse_dynamics"),
                &robot.inverse_dynamics(&q, &qd, &qdd, &lambda),
                &tau,
                TOL,
            );
            let d = robot.mass_matrix(&q, &lambda);
            assert_close(&at("mass_matrix"), &d, &oracle.mass_matrix(&q), TOL);
            let c = robot.coriolis_and_friction(&q, &qd, &lambda);
            assert_close(
                &at("coriolis"),
                &c,
                &oracle.coriolis_and_friction(&q, &qd),
                TOL,
            );
            let g = robot.gravity(&q, &lambda);
            assert_close(&at("gravity"), &g, &oracle.gravity(&q), TOL);
            let friction = oracle.friction(&qd);

            // Christoffel form, against differences of the oracle's D.
            let cm = robot.coriolis_matrix(&q, &qd, &lambda);
            assert_close(
                &at("coriolis_matrix·q̇ + friction = coriolis"),
                &(cm * qd + friction),
                &c,
                TOL,
            );
            let dd = mass_matrix_derivatives(&oracle, &q);
            let (christoffel, d_dot) = christoffel(&dd, &qd);
            assert_close(
                &at("coriolis_matrix is the Christoffel form"),
                &cm,
                &christoffel,
                DIFFERENCE_TOL,
            );
            let n = d_dot - 2.0 * cm;
            assert_close(
                &at("Ḋ − 2C is skew-symmetric"),
                &(n + n.transpose()),
                &Matrix::<N, N>::zeros(),
                DIFFERENCE_TOL * d.amax().max(1.0),
            );

            // Slotine–Li: D q̈r + C(q, q̇) q̇r + F(q̇r) + g = Y·λ + known_slotine_li.
            let want = oracle.mass_matrix(&q) * qdd_r
                + cm * qd_r
                + oracle.friction(&qd_r)
                + oracle.gravity(&q);
            let got = robot.regressor_slotine_li(&q, &qd, &qd_r, &qdd_r) * lambda
                + robot.known_slotine_li(&q, &qd, &qd_r, &qdd_r);
            assert_close(&at("Slotine–Li identity"), &got, &want, TOL);

            // The regressor reproduces the oracle's τ at this λ.
            let got = robot.regressor(&q, &qd, &qdd) * lambda + robot.known(&q, &qd, &qdd);
            assert_close(&at("regressor·λ + known = τ"), &got, &tau, TOL);
        }
    }
}

/// The identities that must hold for every λ, not only those of physical symbols.
fn check_identities<M: Manipulator<N, P>, const N: usize, const P: usize>(module: &str, robot: M) {
    let mut rng = Rng::new(seed(module) ^ 0xA5A5);
    let nominal = robot.nominal();
    let zero = Vector::<N>::zeros();
    for point in 0..STATES {
        let at = |what: &str| format!("{module} (random λ, point {point}): {what}");
        let lambda = nominal.component_mul(&(Vector::<P>::repeat(1.0) + rng.vector::<P>(0.5)))
            + rng.vector::<P>(0.1);
        let [q, qd, u] = random_state::<N>(&mut rng);
        let (qd_r, qdd_r) = (rng.vector::<N>(1.5), rng.vector::<N>(2.0));

        let d = robot.mass_matrix(&q, &lambda);
        assert_close(&at("D symmetric"), &d, &d.transpose(), 1e-12);
        // At rest there is neither Coriolis torque nor friction: sign(0) = 0.
        assert_eq!(
            robot.coriolis_and_friction(&q, &zero, &lambda),
            zero,
            "{}",
            at("coriolis at q̇ = 0")
        );
        let c = robot.coriolis_and_friction(&q, &qd, &lambda);
        let g = robot.gravity(&q, &lambda);
        let lhs = d * u + c + g;
        assert_close(
            &at("inverse_dynamics = D u + C + g"),
            &robot.inverse_dynamics(&q, &qd, &u, &lambda),
            &lhs,
            TOL,
        );
        let y = robot.regressor(&q, &qd, &u);
        assert_close(
            &at("D u + C + g = regressor·λ + known"),
            &(y * lambda + robot.known(&q, &qd, &u)),
            &lhs,
            TOL,
        );

        let (y_d, y_c, y_g) = (
            robot.regressor_mass_times(&q, &u),
            robot.regressor_coriolis_and_friction(&q, &qd),
            robot.regressor_gravity(&q),
        );
        assert_close(
            &at("regressor = mass + coriolis + gravity parts"),
            &(y_d + y_c + y_g),
            &y,
            TOL,
        );
        // known = D̃u + C̃ + g̃, and each part is the λ-free remainder of its term.
        let g_known = robot.known(&q, &zero, &zero);
        let d_known_u = robot.known(&q, &zero, &u) - g_known;
        let c_known = robot.known(&q, &qd, &zero) - g_known;
        assert_close(
            &at("(D − D̃)u = Ψ̃_D λ"),
            &(y_d * lambda + d_known_u),
            &(d * u),
            TOL,
        );
        assert_close(&at("C − C̃ = Ψ_C λ"), &(y_c * lambda + c_known), &c, TOL);
        assert_close(&at("g − g̃ = Ψ_g λ"), &(y_g * lambda + g_known), &g, TOL);
        assert_close(
            &at("gravity regressor at rest"),
            &robot.regressor(&q, &zero, &zero),
            &y_g,
            TOL,
        );

        // Slotine–Li for this λ, friction at q̇r taken from `coriolis_and_friction` at q̇r minus
        // its Christoffel part.
        let cm = robot.coriolis_matrix(&q, &qd, &lambda);
        let friction_r = robot.coriolis_and_friction(&q, &qd_r, &lambda)
            - robot.coriolis_matrix(&q, &qd_r, &lambda) * qd_r;
        let want = d * qdd_r + cm * qd_r + friction_r + g;
        let got = robot.regressor_slotine_li(&q, &qd, &qd_r, &qdd_r) * lambda
            + robot.known_slotine_li(&q, &qd, &qd_r, &qdd_r);
        assert_close(&at("Slotine–Li identity"), &got, &want, TOL);
        // With q̇r = q̇ and q̈r = u it is the inverse dynamics.
        let got = robot.regressor_slotine_li(&q, &qd, &qd, &u) * lambda
            + robot.known_slotine_li(&q, &qd, &qd, &u);
        assert_close(&at("Slotine–Li at q̇r = q̇, q̈r = u"), &got, &lhs, TOL);
    }
}

fn check_positive_definite<M: Manipulator<N, P>, const N: usize, const P: usize>(
    module: &str,
    robot: M,
) {
    let mut rng = Rng::new(seed(module) ^ 0x5A5A);
    let nominal = robot.nominal();
    for point in 0..5 {
        let q = rng.vector::<N>(std::f64::consts::PI);
        assert_symmetric_positive_definite(
            &format!("{module} D(q; nominal) at point {point}"),
            &robot.mass_matrix(&q, &nominal),
        );
    }
}

/// Kinematics at the nominal geometry (the generated kinematics do not take λ).
fn check_kinematics<M, const N: usize, const P: usize>(module: &str, robot: M)
where
    M: Manipulator<N, P>,
{
    let (spec, model) = load(&robot_spec(module));
    let oracle = Oracle::new(&spec, &model, &spec.nominal_symbols());
    let mut rng = Rng::new(seed(module) ^ 0x0F0F);
    for point in 0..STATES {
        let at = |what: &str| format!("{module} (point {point}): {what}");
        let [q, qd, _] = random_state::<N>(&mut rng);
        let pose = robot.tip_pose(&q);
        let want = oracle.tip_pose(&q);
        assert_close(
            &at("tip_pose translation"),
            &pose.translation.vector,
            &want.translation.vector,
            TOL,
        );
        assert_close(
            &at("tip_pose rotation"),
            pose.rotation.to_rotation_matrix().matrix(),
            want.rotation.to_rotation_matrix().matrix(),
            TOL,
        );
        let j = robot.tip_jacobian(&q);
        assert_close(&at("tip_jacobian"), &j, &oracle.tip_jacobian(&q), TOL);
        let jdqd = robot.tip_jacobian_dot_qd(&q, &qd);
        assert_close(
            &at("tip_jacobian_dot_qd"),
            &jdqd,
            &oracle.tip_jacobian_dot_qd(&q, &qd),
            TOL,
        );

        // Independently of the oracle: J̇q̇ is the derivative of J along q̇, and J that of the pose.
        let j_ahead = robot.tip_jacobian(&(q + qd * STEP));
        let j_behind = robot.tip_jacobian(&(q - qd * STEP));
        let difference = (j_ahead - j_behind) / (2.0 * STEP) * qd;
        assert_close(
            &at("tip_jacobian_dot_qd = d/dt J · q̇"),
            &jdqd,
            &difference,
            DIFFERENCE_TOL,
        );
        let rotation = pose.rotation.to_rotation_matrix();
        for k in 0..N {
            let mut step = Vector::<N>::zeros();
            step[k] = STEP;
            let (ahead, behind) = (robot.tip_pose(&(q + step)), robot.tip_pose(&(q - step)));
            let linear = (ahead.translation.vector - behind.translation.vector) / (2.0 * STEP);
            let r_dot = (ahead.rotation.to_rotation_matrix().matrix()
                - behind.rotation.to_rotation_matrix().matrix())
                / (2.0 * STEP);
            let w = r_dot * rotation.matrix().transpose();
            let angular = nalgebra::Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let column =
                Vector::<6>::from_fn(|i, _| if i < 3 { linear[i] } else { angular[i - 3] });
            assert_close(
                &at(&format!("tip_jacobian column {k} = ∂G/∂q")),
                &j.fixed_view::<6, 1>(0, k).into_owned(),
                &column,
                DIFFERENCE_TOL,
            );
        }
    }
}

macro_rules! robot_tests {
    ($module:ident, $ty:ident, $n:expr, $p:expr) => {
        mod $module {
            use dynreg_robots::$module::$ty;
            const SYMBOLS: usize = $ty::NUM_SYMBOLS;

            #[test]
            fn dynamics_match_the_oracle_at_random_parameters() {
                super::check_against_oracle::<$ty, $n, $p, SYMBOLS>(stringify!($module), $ty);
            }

            #[test]
            fn regressor_identities_hold_for_random_lambda() {
                super::check_identities::<$ty, $n, $p>(stringify!($module), $ty);
            }

            #[test]
            fn mass_matrix_is_positive_definite() {
                super::check_positive_definite::<$ty, $n, $p>(stringify!($module), $ty);
            }

            #[test]
            fn kinematics_match_the_oracle() {
                super::check_kinematics::<$ty, $n, $p>(stringify!($module), $ty);
            }
        }
    };
}

dynreg_robots::for_each_robot!(robot_tests);

#[test]
fn every_robot_folder_is_generated() {
    let mut folders: Vec<String> =
        std::fs::read_dir(std::path::Path::new(support::REPO).join("robots"))
            .expect("robots/ is readable")
            .filter_map(|e| e.ok())
            .filter(|e| {
                e.path().join("robot.urdf").is_file() || e.path().join("robot.toml").is_file()
            })
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
    folders.sort();
    let mut generated = Vec::new();
    macro_rules! name {
        ($module:ident, $ty:ident, $n:expr, $p:expr) => {
            generated.push(stringify!($module).to_string());
        };
    }
    dynreg_robots::for_each_robot!(name);
    macro_rules! floating {
        ($module:ident, $ty:ident, $nq:expr, $nv:expr, $p:expr) => {
            generated.push(stringify!($module).to_string());
        };
    }
    dynreg_robots::for_each_floating_robot!(floating);
    generated.sort();
    assert_eq!(
        generated, folders,
        "every robot folder needs a robot.toml, and each one is generated"
    );
}

/// The shipped robots exercise the spec's kinds of parameter: a nonlinear one (a monomial of
/// degree two or more), a payload, friction, armature and standard parameters.
#[test]
fn the_robots_cover_every_kind_of_parameter() {
    let (mut nonlinear, mut payload, mut friction, mut armature, mut standard) =
        (false, false, false, false, false);
    macro_rules! survey {
        ($module:ident, $ty:ident, $n:expr, $p:expr) => {{
            use dynreg::Manipulator;
            let names = <dynreg_robots::$module::$ty as Manipulator<$n, $p>>::PARAM_NAMES;
            nonlinear |= names.iter().any(|n| n.contains('*') || n.contains('^'));
            let (spec, _) = load(&robot_spec(stringify!($module)));
            payload |= !spec.payloads.is_empty();
            friction |= spec
                .symbol_names()
                .iter()
                .any(|s| s.ends_with(".viscous") || s.ends_with(".coulomb"));
            armature |= spec.symbol_names().iter().any(|s| s.ends_with(".armature"));
            standard |= spec.symbols.iter().any(|s| s.standard);
        }};
    }
    dynreg_robots::for_each_robot!(survey);
    assert!(
        nonlinear && payload && friction && armature && standard,
        "nonlinear {nonlinear}, payload {payload}, friction {friction}, armature {armature}, standard {standard}"
    );
}
