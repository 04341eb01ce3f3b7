//! Shared pieces of the dynreg column of the benchmark: the states of `bench/states/NAME.txt`
//! (written by `bench/states.py`, also read by the Pinocchio and SymPy-C columns) and the
//! functions timed beside the generated ones.

use std::fs;
use std::path::PathBuf;
use std::time::Duration;

use criterion::{Criterion, SamplingMode};

use dynreg::{Manipulator, Matrix, Vector};

/// planar2 with both links' standard parameters as λ (bench/specs/planar2_rigid).
pub mod planar2_rigid {
    dynreg::include_model!("planar2_rigid");
}

/// The Panda without joint damping (bench/specs/panda_rigid): the rigid-body model Pinocchio has.
pub mod panda_rigid {
    dynreg::include_model!("panda_rigid");
}

/// One benchmark state in our joint order, with Pinocchio's results on it.
#[derive(Clone, Debug)]
pub struct State<const N: usize> {
    /// Joint positions.
    pub q: Vector<N>,
    /// Joint velocities.
    pub qd: Vector<N>,
    /// Joint accelerations.
    pub qdd: Vector<N>,
    /// Pinocchio's inverse dynamics at (q, q̇, q̈) with the URDF's inertias.
    pub tau: Vector<N>,
    /// Pinocchio's crba(q), both triangles.
    pub mass: Matrix<N, N>,
    /// Pinocchio's computeGeneralizedGravity(q).
    pub gravity: Vector<N>,
    /// Pinocchio's rnea(q, q̇, 0) − g(q).
    pub coriolis: Vector<N>,
    /// Pinocchio's aba(q, q̇, τ), which is q̈ up to rounding.
    pub fd: Vector<N>,
}

/// The states of one robot.
#[derive(Clone, Debug)]
pub struct States<const N: usize> {
    /// Joint names, our order.
    pub joints: Vec<String>,
    /// Pinocchio's standard parameters, 10 per body in our body order.
    pub params: Vec<f64>,
    /// The states.
    pub states: Vec<State<N>>,
}

/// Many short samples of equal length, the median taken (as the C++ column does): on a shared
/// machine a sample of a fraction of a millisecond is rarely preempted, so the median is the
/// undisturbed time while a long sample always includes other processes' slices.
pub fn criterion_config() -> Criterion {
    Criterion::default()
        .sample_size(500)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_millis(200))
        .nresamples(5000)
        .without_plots()
}

/// Flat sampling for every group, so that all samples have the same length.
pub fn flat<M: criterion::measurement::Measurement>(group: &mut criterion::BenchmarkGroup<'_, M>) {
    group.sampling_mode(SamplingMode::Flat);
}

/// Path of `bench/states/NAME.txt`.
pub fn states_path(robot: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../states")
        .join(format!("{robot}.txt"))
}

/// Reads `bench/states/NAME.txt`; panics with a readable message when it is missing or malformed,
/// since a benchmark cannot go on without it.
pub fn read_states<const N: usize>(robot: &str) -> States<N> {
    let path = states_path(robot);
    let text = fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (run bench/states.py)", path.display()));
    let mut out = States {
        joints: Vec::new(),
        params: Vec::new(),
        states: Vec::new(),
    };
    for line in text.lines() {
        let mut words = line.split_whitespace();
        let key = words.next().unwrap_or("");
        let nums = || words.clone().map(|w| w.parse::<f64>().expect("number"));
        match key {
            "n" => {
                let n: usize = words.next().and_then(|w| w.parse().ok()).expect("n");
                assert_eq!(n, N, "{}: {n} joints, model has {N}", path.display());
            }
            "joints" => out.joints = words.map(String::from).collect(),
            "params" => out.params = nums().collect(),
            "state" => {
                let x: Vec<f64> = nums().collect();
                assert_eq!(x.len(), 4 * N, "{}: bad state line", path.display());
                let v = |k: usize| Vector::<N>::from_column_slice(&x[k * N..(k + 1) * N]);
                out.states.push(State {
                    q: v(0),
                    qd: v(1),
                    qdd: v(2),
                    tau: v(3),
                    mass: Matrix::<N, N>::zeros(),
                    gravity: Vector::<N>::zeros(),
                    coriolis: Vector::<N>::zeros(),
                    fd: Vector::<N>::from_element(f64::NAN),
                });
            }
            "ref" => {
                let x: Vec<f64> = nums().collect();
                assert_eq!(x.len(), N * N + 3 * N, "{}: bad ref line", path.display());
                let s = out
                    .states
                    .last_mut()
                    .unwrap_or_else(|| panic!("{}: ref line before any state", path.display()));
                // Row-major in the file; nalgebra is column-major, hence the transpose.
                s.mass = Matrix::<N, N>::from_column_slice(&x[..N * N]).transpose();
                let v = |k: usize| {
                    Vector::<N>::from_column_slice(&x[N * N + k * N..N * N + (k + 1) * N])
                };
                s.gravity = v(0);
                s.coriolis = v(1);
                s.fd = v(2);
            }
            _ => {}
        }
    }
    out
}

/// Forward dynamics from the generated D, C and g: q̈ = D⁻¹(τ − C − g) by Cholesky.
#[inline]
pub fn forward_dynamics<const N: usize, const P: usize, M: Manipulator<N, P>>(
    model: &M,
    q: &Vector<N>,
    qd: &Vector<N>,
    tau: &Vector<N>,
    lambda: &Vector<P>,
) -> Vector<N> {
    let rhs = tau - model.coriolis_and_friction(q, qd, lambda) - model.gravity(q, lambda);
    match model.mass_matrix(q, lambda).cholesky() {
        Some(chol) => chol.solve(&rhs),
        None => Vector::<N>::from_element(f64::NAN),
    }
}

/// sin and cos of every joint angle with the libm the generated code calls: the floor under any
/// function of q that needs them all.
#[inline]
pub fn sincos_all<const N: usize>(q: &Vector<N>) -> [(f64, f64); N] {
    dynreg::math::sincos_array(q.data.0[0])
}

/// The same angles through libm one at a time: what the floor was before dynreg's own kernel.
pub fn sincos_all_libm<const N: usize>(q: &Vector<N>) -> [(f64, f64); N] {
    core::array::from_fn(|i| libm::sincos(q[i]))
}

/// Largest difference to Pinocchio over the states at the model's nominal λ, per function (the
/// names of bench/table.py), or an error when the joint order differs (the comparison would be
/// meaningless). The regressor is checked through `regressor·λ + known = τ`, which holds whatever
/// the order and reference point of its columns.
pub fn check<const N: usize, const P: usize, M: Manipulator<N, P>>(
    model: &M,
    states: &States<N>,
) -> Result<Vec<(&'static str, f64)>, String> {
    if states
        .joints
        .iter()
        .map(String::as_str)
        .ne(M::JOINT_NAMES.iter().copied())
    {
        return Err(format!(
            "joint order {:?} differs from the states' {:?}",
            M::JOINT_NAMES,
            states.joints
        ));
    }
    let lambda = model.nominal();
    let worst = |f: &dyn Fn(&State<N>) -> f64| states.states.iter().map(f).fold(0.0, f64::max);
    Ok(vec![
        (
            "id",
            worst(&|s| (model.inverse_dynamics(&s.q, &s.qd, &s.qdd, &lambda) - s.tau).amax()),
        ),
        (
            "mass",
            worst(&|s| (model.mass_matrix(&s.q, &lambda) - s.mass).amax()),
        ),
        (
            "gravity",
            worst(&|s| (model.gravity(&s.q, &lambda) - s.gravity).amax()),
        ),
        (
            "coriolis",
            worst(&|s| (model.coriolis_and_friction(&s.q, &s.qd, &lambda) - s.coriolis).amax()),
        ),
        (
            "regressor",
            worst(&|s| {
                (model.regressor(&s.q, &s.qd, &s.qdd) * lambda + model.known(&s.q, &s.qd, &s.qdd)
                    - s.tau)
                    .amax()
            }),
        ),
        (
            "fd",
            worst(&|s| (forward_dynamics(model, &s.q, &s.qd, &s.tau, &lambda) - s.fd).amax()),
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The benchmark's models compute what Pinocchio computes on the benchmark states (the
    /// harness prints the same differences before timing).
    fn assert_matches<const N: usize, const P: usize, M: Manipulator<N, P>>(
        robot: &str,
        model: &M,
    ) {
        let states = read_states::<N>(robot);
        assert_eq!(states.states.len(), 64, "{robot}: states");
        assert!(
            states
                .states
                .iter()
                .all(|s| s.fd.iter().all(|x| x.is_finite())),
            "{robot}: ref lines"
        );
        for (function, err) in check(model, &states).expect("joint order") {
            // Forward dynamics divides by D, whose smallest eigenvalue is small for the Panda's wrist.
            let tol = if function == "fd" { 1e-8 } else { 1e-9 };
            assert!(err < tol, "{robot} {function}: {err:e} >= {tol:e}");
        }
    }

    #[test]
    fn planar2_matches_pinocchio() {
        assert_matches("planar2", &planar2_rigid::Planar2Rigid);
    }

    #[test]
    fn ur5_matches_pinocchio() {
        assert_matches("ur5", &dynreg_robots::ur5_standard::Ur5Standard);
    }

    #[test]
    fn panda_matches_pinocchio() {
        assert_matches("panda", &panda_rigid::PandaRigid);
    }

    /// robots/panda keeps the URDF's joint damping, which Pinocchio's rnea leaves out: the check
    /// must see it (the reason the benchmark uses bench/specs/panda_rigid).
    #[test]
    fn damping_is_detected() {
        let states = read_states::<7>("panda");
        let errors = check(&dynreg_robots::panda::Panda, &states).expect("joint order");
        let id = errors
            .iter()
            .find(|(f, _)| *f == "id")
            .map(|(_, e)| *e)
            .expect("id");
        assert!(id > 1e-4, "damping 0.003·q̇ not seen: {id:e}");
    }
}
