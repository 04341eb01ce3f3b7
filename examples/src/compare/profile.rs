//! What a scenario needs to know about a robot, derived from the model itself (joint count,
//! `NAME`, `PARAM_NAMES`, nominal λ) so that every robot in robots/ works without extra code;
//! a few named robots get a better home pose.

use dynreg::{Manipulator, Matrix, Vector};

/// A joint configuration away from singularities for the robots the comparison uses by name;
/// a mild generic pose otherwise.
pub fn home<M: Manipulator<N, P>, const N: usize, const P: usize>() -> Vector<N> {
    let named: &[f64] = match M::NAME {
        "planar2" | "planar2_standard" | "planar2_length" => &[0.5, 0.8],
        "ur5" | "ur5_standard" | "ur5_base" => &[0.0, -1.2, 1.4, -1.5, -1.57, 0.0],
        "panda" | "panda_base" => &[0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8],
        _ => &[],
    };
    if named.len() == N {
        Vector::<N>::from_column_slice(named)
    } else {
        Vector::<N>::from_fn(|i, _| if i % 2 == 0 { 0.3 } else { -0.6 })
    }
}

/// Where a payload sits in the frame of the last body (m).
pub fn payload_offset<M: Manipulator<N, P>, const N: usize, const P: usize>() -> [f64; 3] {
    match M::NAME {
        "planar2" | "planar2_standard" => [0.5, 0.0, 0.0],
        // panda_link7 → panda_hand_tcp (the hand is merged into link 7).
        "panda" => [0.0, 0.0, 0.2104],
        _ => [0.0, 0.0, 0.05],
    }
}

/// The payload mass (kg) of the payload scenarios: the paper's 2 kg for every arm.
pub const PAYLOAD_MASS: f64 = 2.0;

/// The body the payload is attached to: the body of the last mass-like entry of λ
/// (`body.m` or `body.mass`).
pub fn payload_body<M: Manipulator<N, P>, const N: usize, const P: usize>() -> Option<&'static str>
{
    M::PARAM_NAMES.iter().rev().find_map(|name| {
        let (body, field) = name.rsplit_once('.')?;
        matches!(field, "m" | "mass").then_some(body)
    })
}

/// λ with a point mass `mass` at `offset` (last body's frame) added to `lambda`.
///
/// Standard parameters (`body.m, mcx, …, Izz` about the body origin) represent it exactly:
/// m += mₚ, mc += mₚp, I += mₚ(|p|²1 − ppᵀ). A model with `body.mass` and COM inertias
/// (`body.ixx|iyy|izz`) cannot represent a COM shift; it gets the paper's stand-in, mass += mₚ and
/// each inertia += mₚ|p|² (on planar2 with |p| = l2 = 0.5 m: I2 3 → 3.5, m2 30 → 32, the truth of
/// the paper's §5). Returns `None` when the model has no mass parameter.
pub fn with_payload<M: Manipulator<N, P>, const N: usize, const P: usize>(
    lambda: &Vector<P>,
    mass: f64,
    offset: [f64; 3],
) -> Option<Vector<P>> {
    let body = payload_body::<M, N, P>()?;
    let [x, y, z] = offset;
    let r2 = x * x + y * y + z * z;
    let mut out = *lambda;
    for (i, name) in M::PARAM_NAMES.iter().enumerate() {
        let Some((b, field)) = name.rsplit_once('.') else {
            continue;
        };
        if b != body {
            continue;
        }
        out[i] += mass
            * match field {
                "m" | "mass" => 1.0,
                "mcx" => x,
                "mcy" => y,
                "mcz" => z,
                "Ixx" => y * y + z * z,
                "Iyy" => x * x + z * z,
                "Izz" => x * x + y * y,
                "Ixy" => -x * y,
                "Ixz" => -x * z,
                "Iyz" => -y * z,
                "ixx" | "iyy" | "izz" => r2,
                _ => 0.0,
            };
    }
    Some(out)
}

/// λ = nominal with the standard payload.
pub fn payload_truth<M: Manipulator<N, P>, const N: usize, const P: usize>(model: &M) -> Vector<P> {
    let nominal = model.nominal();
    with_payload::<M, N, P>(&nominal, PAYLOAD_MASS, payload_offset::<M, N, P>())
        .unwrap_or(nominal * 1.2)
}

/// D(q_home; λ_nominal), used to scale the Slotine–Li damping so every robot gets the same
/// closed-loop bandwidth.
pub fn home_inertia<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
) -> Matrix<N, N> {
    model.mass_matrix(&home::<M, N, P>(), &model.nominal())
}

/// Per-parameter scale for adaptation gains: |λ_nominal,i|, floored so that small or zero
/// nominal entries still adapt: a standard body's first moments at m·L and inertias at m·L²
/// (L = 0.2 m, m its nominal mass), any other entry at 1 % of the mean magnitude.
pub fn parameter_scale<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
) -> Vector<P> {
    const LENGTH: f64 = 0.2;
    let nominal = model.nominal();
    let mean = nominal.iter().map(|x| x.abs()).sum::<f64>() / P.max(1) as f64;
    let body_mass = |body: &str| {
        M::PARAM_NAMES
            .iter()
            .position(|n| n.rsplit_once('.') == Some((body, "m")))
            .map(|i| nominal[i].abs())
    };
    Vector::<P>::from_fn(|i, _| {
        let generic = nominal[i].abs().max(0.01 * mean).max(1e-6);
        let Some((body, field)) = M::PARAM_NAMES[i].rsplit_once('.') else {
            return generic;
        };
        match (field, body_mass(body)) {
            ("mcx" | "mcy" | "mcz", Some(m)) => generic.max(m * LENGTH),
            ("Ixx" | "Ixy" | "Iyy" | "Ixz" | "Iyz" | "Izz", Some(m)) => {
                generic.max(m * LENGTH * LENGTH)
            }
            _ => generic,
        }
    })
}

/// Mean squared norm of each regressor column, cᵢ = mean‖Yᵢ(q, q̇, q̈)‖², over 100 samples of
/// the comparison's exciting trajectory (the λ-free inverse-dynamics regressor).
pub fn regressor_energy<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
) -> Vector<P> {
    let trajectory = super::run::Trajectory::exciting(home::<M, N, P>(), 0.3);
    let mut energy = Vector::<P>::zeros();
    let samples = 100;
    for k in 0..samples {
        let s = trajectory.sample(0.1 * k as f64);
        let y = model.regressor(&s.q, &s.qd, &s.qdd);
        for i in 0..P {
            energy[i] += y.column(i).norm_squared() / samples as f64;
        }
    }
    energy
}

/// Adaptation gains Γᵢ = γ·ω·λ_max(D(q_home))·(N/P)/(cᵢ + 10⁻³ max c) with c from
/// [`regressor_energy`]: every parameter moves its share of the torque at a similar rate (γ is
/// dimensionless), shared among the P/N estimates that act on each joint; parameters the motion
/// hardly reveals (cᵢ ≈ 0) get the floor instead of an unbounded gain.
pub fn adaptation_gains<M: Manipulator<N, P>, const N: usize, const P: usize>(
    model: &M,
    gamma: f64,
    omega: f64,
) -> Vector<P> {
    let energy = regressor_energy(model);
    let floor = 1e-3 * energy.max().max(1e-12);
    let (values, _) = dynreg::linalg::jacobi_eigen(&home_inertia(model));
    let ratio = (N as f64 / P as f64).min(1.0);
    energy.map(|c| gamma * omega * values.max() * ratio / (c + floor))
}
