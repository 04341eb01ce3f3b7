//! The generated base-parameter models: the planar two-link arm against its base parameters
//! derived by hand, UR5 and Panda against their full-λ models, every one against the numeric
//! oracle, the maps between full and base λ, and B against the numerical rank of Pinocchio's
//! stacked regressor (tests/fixtures/rank/base_rank.json).

mod support;

use dynreg::{Manipulator, Matrix, PhysicalParameters, Vector};
use dynreg_robots::panda::Panda;
use dynreg_robots::panda_base::PandaBase;
use dynreg_robots::planar2_base::Planar2Base;
use dynreg_robots::ur5_base::Ur5Base;
use dynreg_robots::ur5_standard::Ur5Standard;
use support::{Oracle, Rng, load, robot_spec};

/// Base model against full model (or oracle), relative to the size of the compared quantity.
const TOL: f64 = 1e-12;

fn assert_close<const R: usize, const C: usize>(
    what: &str,
    got: &Matrix<R, C>,
    want: &Matrix<R, C>,
    tol: f64,
) {
    let error = (got - want).amax();
    let scale = want.amax();
    assert!(
        error <= tol * scale || error == 0.0,
        "{what}: error {error:e} against {scale:e}\ngot {got}\nwant {want}"
    );
}

fn state<const N: usize>(rng: &mut Rng) -> [Vector<N>; 3] {
    [rng.vector(3.0), rng.vector(2.0), rng.vector(3.0)]
}

/// A full λ near the nominal one (every entry moved, zeros too).
fn perturbed<const P: usize>(nominal: &Vector<P>, rng: &mut Rng) -> Vector<P> {
    nominal.map(|v| v * (1.0 + 0.3 * rng.uniform())) + rng.vector::<P>(0.05)
}

/// The paper's arm with both links' 10 standard parameters: by hand, with l₁ = 0.5 the distance
/// from joint 1 to joint 2 and standard parameters about each joint frame, the planar dynamics
/// see only X₁ = mcx₁ + l₁·m₂, Y₁ = mcy₁, Z₁ = Izz₁ + l₁²·m₂, X₂ = mcx₂, Y₂ = mcy₂, Z₂ = Izz₂:
///   D₁₁ = Z₁ + Z₂ + 2l₁(X₂c₂ − Y₂s₂),  D₁₂ = Z₂ + l₁(X₂c₂ − Y₂s₂),  D₂₂ = Z₂,
///   h = l₁(X₂s₂ + Y₂c₂):  C₁ = −h(2q̇₁q̇₂ + q̇₂²),  C₂ = h·q̇₁²,
///   with gravity g₀ along −y:  g₁ = g₀(X₁c₁ − Y₁s₁ + X₂c₁₂ − Y₂s₁₂),  g₂ = g₀(X₂c₁₂ − Y₂s₁₂).
/// Every other entry (the mass and the out-of-plane moments of link 1, m₂'s own column aside)
/// never enters.
#[test]
fn planar2_base_parameters_match_the_hand_derivation() {
    assert_eq!(
        Planar2Base::PARAM_NAMES,
        [
            "link1.mcx + 0.5*link2.m",
            "link1.mcy",
            "link1.Izz + 0.25*link2.m",
            "link2.mcx",
            "link2.mcy",
            "link2.Izz",
        ]
    );
    let index = |name: &str| {
        Planar2Base::FULL_PARAM_NAMES
            .iter()
            .position(|n| *n == name)
            .unwrap_or_else(|| panic!("{name}"))
    };
    let mut k = [[0.0; 20]; 6];
    for (row, terms) in [
        vec![("link1.mcx", 1.0), ("link2.m", 0.5)],
        vec![("link1.mcy", 1.0)],
        vec![("link1.Izz", 1.0), ("link2.m", 0.25)],
        vec![("link2.mcx", 1.0)],
        vec![("link2.mcy", 1.0)],
        vec![("link2.Izz", 1.0)],
    ]
    .iter()
    .enumerate()
    {
        for (name, c) in terms {
            k[row][index(name)] = *c;
        }
    }
    assert_eq!(Planar2Base::BASE_FROM_FULL, k, "coefficients, exactly");
    let never: Vec<usize> = [
        "link1.m",
        "link1.mcz",
        "link1.Ixx",
        "link1.Ixy",
        "link1.Iyy",
        "link1.Ixz",
        "link1.Iyz",
        "link2.mcz",
        "link2.Ixx",
        "link2.Ixy",
        "link2.Iyy",
        "link2.Ixz",
        "link2.Iyz",
    ]
    .iter()
    .map(|n| index(n))
    .collect();
    assert_eq!(Planar2Base::UNIDENTIFIABLE.to_vec(), never);

    let (l1, g0) = (0.5, 9.81);
    let mut rng = Rng::new(0x2_0B45E);
    for trial in 0..20 {
        let [q, qd, qdd] = state::<2>(&mut rng);
        let lambda = perturbed(&Planar2Base.nominal(), &mut rng);
        let [x1, y1, z1, x2, y2, z2] = [0, 1, 2, 3, 4, 5].map(|i| lambda[i]);
        let (s2, c2) = q[1].sin_cos();
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let a = l1 * (x2 * c2 - y2 * s2);
        let d = Matrix::<2, 2>::new(z1 + z2 + 2.0 * a, z2 + a, z2 + a, z2);
        let h = l1 * (x2 * s2 + y2 * c2);
        let c = Vector::<2>::new(
            -h * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
            h * qd[0] * qd[0],
        );
        let g = Vector::<2>::new(
            g0 * (x1 * c1 - y1 * s1 + x2 * c12 - y2 * s12),
            g0 * (x2 * c12 - y2 * s12),
        );
        let at = |what: &str| format!("planar2_base trial {trial}: {what}");
        let robot = Planar2Base;
        assert_close(&at("D"), &robot.mass_matrix(&q, &lambda), &d, TOL);
        assert_close(
            &at("C"),
            &robot.coriolis_and_friction(&q, &qd, &lambda),
            &c,
            TOL,
        );
        assert_close(&at("g"), &robot.gravity(&q, &lambda), &g, TOL);
        let tau = d * qdd + c + g;
        assert_close(
            &at("τ"),
            &robot.inverse_dynamics(&q, &qd, &qdd, &lambda),
            &tau,
            TOL,
        );
        assert_close(
            &at("Y·λ"),
            &(robot.regressor(&q, &qd, &qdd) * lambda + robot.known(&q, &qd, &qdd)),
            &tau,
            TOL,
        );
    }
}

/// Base model at λ_base = map(λ) against the full model at λ, every λ-evaluated function and the
/// regressors contracted with their λ.
fn base_equals_full<F, B, const N: usize, const PF: usize, const PB: usize>(
    what: &str,
    full: &F,
    base: &B,
    map: impl Fn(&Vector<PF>) -> Vector<PB>,
) where
    F: Manipulator<N, PF>,
    B: Manipulator<N, PB>,
{
    let mut rng = Rng::new(what.len() as u64 * 0x9E37_79B9);
    for trial in 0..20 {
        let at = |f: &str| format!("{what} trial {trial}: {f}");
        let [q, qd, qdd] = state::<N>(&mut rng);
        let (qd_r, qdd_r) = (rng.vector::<N>(1.5), rng.vector::<N>(2.0));
        let lf = perturbed(&full.nominal(), &mut rng);
        let lb = map(&lf);
        assert_close(
            &at("τ"),
            &base.inverse_dynamics(&q, &qd, &qdd, &lb),
            &full.inverse_dynamics(&q, &qd, &qdd, &lf),
            TOL,
        );
        assert_close(
            &at("D"),
            &base.mass_matrix(&q, &lb),
            &full.mass_matrix(&q, &lf),
            TOL,
        );
        assert_close(
            &at("C"),
            &base.coriolis_and_friction(&q, &qd, &lb),
            &full.coriolis_and_friction(&q, &qd, &lf),
            TOL,
        );
        assert_close(
            &at("Christoffel C"),
            &base.coriolis_matrix(&q, &qd, &lb),
            &full.coriolis_matrix(&q, &qd, &lf),
            TOL,
        );
        assert_close(
            &at("g"),
            &base.gravity(&q, &lb),
            &full.gravity(&q, &lf),
            TOL,
        );
        assert_close(
            &at("Y·λ"),
            &(base.regressor(&q, &qd, &qdd) * lb),
            &(full.regressor(&q, &qd, &qdd) * lf),
            TOL,
        );
        assert_close(
            &at("Slotine–Li Y·λ"),
            &(base.regressor_slotine_li(&q, &qd, &qd_r, &qdd_r) * lb),
            &(full.regressor_slotine_li(&q, &qd, &qd_r, &qdd_r) * lf),
            TOL,
        );
    }
}

#[test]
fn ur5_base_equals_the_full_model() {
    assert_eq!(Ur5Base::FULL_PARAM_NAMES, Ur5Standard::PARAM_NAMES);
    base_equals_full::<_, _, 6, 60, 36>("ur5_base", &Ur5Standard, &Ur5Base, |l| {
        Ur5Base.base_from_full(l)
    });
}

#[test]
fn panda_base_equals_the_full_model() {
    assert_eq!(PandaBase::FULL_PARAM_NAMES, Panda::PARAM_NAMES);
    base_equals_full::<_, _, 7, 70, 43>("panda_base", &Panda, &PandaBase, |l| {
        PandaBase.base_from_full(l)
    });
}

/// The oracle at a random full λ (the symbols of a standard-bodies spec are λ itself) against the
/// base model at map(λ), to the tolerance of every oracle comparison (the oracle sums in another
/// order; base against full model is the 1e-12 test above); the maps: K·K⁺ = I, K·null = 0, and NOMINAL = map(full nominal).
fn against_oracle<M, const N: usize, const P: usize, const S: usize>(
    module: &str,
    robot: &M,
    base_from_full: &[[f64; S]; P],
    full_from_base: &[[f64; P]; S],
    null_space: &[[f64; S]],
) where
    M: Manipulator<N, P> + PhysicalParameters<S, P>,
{
    let (spec, model) = load(&robot_spec(module));
    let k = Matrix::<P, S>::from_fn(|i, j| base_from_full[i][j]);
    let pinv = Matrix::<S, P>::from_fn(|i, j| full_from_base[i][j]);
    assert_close(
        &format!("{module}: K·K⁺"),
        &(k * pinv),
        &Matrix::<P, P>::identity(),
        TOL,
    );
    for (j, v) in null_space.iter().enumerate() {
        let kv = k * Vector::<S>::from_column_slice(v);
        assert!(kv.amax() == 0.0, "{module}: K·null[{j}] = {kv}");
    }
    let nominal_full = Vector::<S>::from_column_slice(&M::SYMBOL_NOMINAL);
    assert_close(
        &format!("{module}: NOMINAL"),
        &robot.nominal(),
        &(k * nominal_full),
        TOL,
    );
    let mut rng = Rng::new(module.len() as u64 + 0xB45E);
    for trial in 0..6 {
        let full = perturbed(&nominal_full, &mut rng);
        let lambda = robot.lambda_from_symbols(&full);
        assert_close(
            &format!("{module}: λ of symbols"),
            &lambda,
            &(k * full),
            TOL,
        );
        let oracle = Oracle::new(&spec, &model, full.as_slice());
        let [q, qd, qdd] = state::<N>(&mut rng);
        assert_close(
            &format!("{module} trial {trial}: τ against the oracle"),
            &robot.inverse_dynamics(&q, &qd, &qdd, &lambda),
            &oracle.inverse_dynamics(&q, &qd, &qdd),
            support::TOL,
        );
        assert_close(
            &format!("{module} trial {trial}: D against the oracle"),
            &robot.mass_matrix(&q, &lambda),
            &oracle.mass_matrix(&q),
            support::TOL,
        );
    }
}

#[test]
fn base_models_match_the_oracle_and_their_maps_are_consistent() {
    against_oracle::<_, 2, 6, 20>(
        "planar2_base",
        &Planar2Base,
        &Planar2Base::BASE_FROM_FULL,
        &Planar2Base::FULL_FROM_BASE,
        &Planar2Base::NULL_SPACE,
    );
    against_oracle::<_, 6, 36, 60>(
        "ur5_base",
        &Ur5Base,
        &Ur5Base::BASE_FROM_FULL,
        &Ur5Base::FULL_FROM_BASE,
        &Ur5Base::NULL_SPACE,
    );
    against_oracle::<_, 7, 43, 70>(
        "panda_base",
        &PandaBase,
        &PandaBase::BASE_FROM_FULL,
        &PandaBase::FULL_FROM_BASE,
        &PandaBase::NULL_SPACE,
    );
}

/// B equals the numerical rank of Pinocchio's stacked joint-torque regressor, for every robot's
/// URDF with the 10 standard parameters of every body and the fixture's gravity.
#[test]
fn base_count_equals_pinocchio_rank() {
    let path = std::path::Path::new(support::REPO).join("tests/fixtures/rank/base_rank.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let json: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    let robots = json["robots"].as_object().expect("robots");
    assert!(robots.len() >= 6, "every robot URDF has a rank fixture");
    for (name, entry) in robots {
        let urdf = std::path::Path::new(support::REPO).join(entry["urdf"].as_str().expect("urdf"));
        let model = dynreg_codegen::model::load_urdf(&urdf).unwrap_or_else(|e| panic!("{e}"));
        let g: Vec<f64> = entry["gravity"]
            .as_array()
            .expect("gravity")
            .iter()
            .map(|v| v.as_f64().expect("number"))
            .collect();
        let tip = &model.links.last().expect("links").name;
        let text = format!(
            "urdf = \"robot.urdf\"\ntip = {tip:?}\ngravity = [{}, {}, {}]\nstandard_bodies = true\n",
            g[0], g[1], g[2]
        );
        let spec = dynreg_codegen::Spec::parse(&text, &urdf.with_file_name("robot.toml"), &model)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut full = dynreg_codegen::derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
        let bp = dynreg_codegen::base_parameters(&mut full).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            (bp.b(), bp.p_full()),
            (
                entry["rank"].as_u64().expect("rank") as usize,
                entry["parameters"].as_u64().expect("parameters") as usize
            ),
            "{name}: B and P against Pinocchio's numerical rank"
        );
    }
}
