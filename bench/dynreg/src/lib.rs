//! Shared pieces of the dynreg column of the benchmark: the states of `bench/states/NAME.txt`
//! (written by `bench/states.py`, also read by the Pinocchio and SymPy-C columns) and the
//! functions timed beside the generated ones.

use std::fs;
use std::path::PathBuf;

use dynreg::{Manipulator, Vector};

/// One benchmark state in our joint order, with Pinocchio's τ = rnea(q, q̇, q̈).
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
                });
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
    let rhs = tau - model.coriolis(q, qd, lambda) - model.gravity(q, lambda);
    match model.mass_matrix(q, lambda).cholesky() {
        Some(chol) => chol.solve(&rhs),
        None => Vector::<N>::from_element(f64::NAN),
    }
}

/// sin and cos of every joint angle with the libm the generated code calls: the floor under any
/// function of q that needs them all.
#[inline]
pub fn sincos_all<const N: usize>(q: &Vector<N>) -> [(f64, f64); N] {
    core::array::from_fn(|i| dynreg::math::sincos(q[i]))
}

/// Largest |τ_generated − τ_Pinocchio| over the states at the model's nominal λ, and an error
/// when the joint order differs (the comparison would be meaningless).
pub fn check<const N: usize, const P: usize, M: Manipulator<N, P>>(
    model: &M,
    states: &States<N>,
) -> Result<f64, String> {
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
    Ok(states
        .states
        .iter()
        .map(|s| (model.inverse_dynamics(&s.q, &s.qd, &s.qdd, &lambda) - s.tau).amax())
        .fold(0.0, f64::max))
}
