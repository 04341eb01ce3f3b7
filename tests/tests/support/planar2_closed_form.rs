//! The planar two-link arm of the paper (its §1–2) in closed form, two parameterizations:
//!
//! - [`Planar2`]: the paper's λ = [I2, m2] (I2 about link 2's COM, COM at mid-link).
//! - [`Planar2Standard`]: link 2's standard parameters about the joint-2 axis,
//!   λ = [m2, m2·cx2, Izz2], which can also represent a point-mass payload.
//!
//! Vertical plane, gravity along −y, q1 from +x, q2 relative to link 1. Written from the
//! Lagrangian, independently of the code generator, so it serves as a reference in tests.

use dynreg::nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use dynreg::{Axis, InertiaEntry, Manipulator, Matrix, ParamKind, Vector};

/// Link 1 length (m).
pub const L1: f64 = 0.5;
/// Link 2 length (m).
pub const L2: f64 = 0.5;
/// Link 1 mass (kg).
pub const M1: f64 = 50.0;
/// Link 1 inertia about its COM (kg·m²).
pub const I1: f64 = 5.0;
/// Gravitational acceleration (m/s²), along −y.
pub const GRAVITY: f64 = 9.81;
/// Link 1 COM distance from joint 1.
const LC1: f64 = L1 / 2.0;
/// Link 1 inertia about joint 1.
const J1: f64 = I1 + M1 * LC1 * LC1;
/// Link 1 first moment.
const H1: f64 = M1 * LC1;

/// Link 2 as (m, h = m·cx, J = Izz about joint 2).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Link2 {
    m: f64,
    h: f64,
    j: f64,
}

fn mass_matrix(q: &Vector<2>, p: Link2) -> Matrix<2, 2> {
    let c2 = q[1].cos();
    let d11 = J1 + p.j + p.m * L1 * L1 + 2.0 * L1 * p.h * c2;
    let d12 = p.j + L1 * p.h * c2;
    Matrix::<2, 2>::new(d11, d12, d12, p.j)
}

fn coriolis_forces(q: &Vector<2>, qd: &Vector<2>, p: Link2) -> Vector<2> {
    let k = L1 * p.h * q[1].sin();
    Vector::<2>::new(
        -k * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
        k * qd[0] * qd[0],
    )
}

fn coriolis_matrix(q: &Vector<2>, qd: &Vector<2>, p: Link2) -> Matrix<2, 2> {
    let k = L1 * p.h * q[1].sin();
    Matrix::<2, 2>::new(-k * qd[1], -k * (qd[0] + qd[1]), k * qd[0], 0.0)
}

fn gravity(q: &Vector<2>, p: Link2) -> Vector<2> {
    let c1 = q[0].cos();
    let c12 = (q[0] + q[1]).cos();
    Vector::<2>::new(
        GRAVITY * ((H1 + p.m * L1) * c1 + p.h * c12),
        GRAVITY * p.h * c12,
    )
}

/// Slotine–Li regressor in (m, h, J): D q̈r + C(q,q̇) q̇r + g·`with_gravity`, columns m, h, J.
fn standard_columns(
    q: &Vector<2>,
    qd: &Vector<2>,
    qdr: &Vector<2>,
    qddr: &Vector<2>,
    with_gravity: bool,
) -> Matrix<2, 3> {
    let (s2, c2) = q[1].sin_cos();
    let c1 = q[0].cos();
    let c12 = (q[0] + q[1]).cos();
    let g = if with_gravity { GRAVITY } else { 0.0 };
    let (a1, a2) = (qddr[0], qddr[1]);
    let col_m = [L1 * L1 * a1 + g * L1 * c1, 0.0];
    let col_h = [
        L1 * c2 * (2.0 * a1 + a2) - L1 * s2 * (qd[1] * qdr[0] + (qd[0] + qd[1]) * qdr[1]) + g * c12,
        L1 * c2 * a1 + L1 * s2 * qd[0] * qdr[0] + g * c12,
    ];
    let col_j = [a1 + a2, a1 + a2];
    Matrix::<2, 3>::new(col_m[0], col_h[0], col_j[0], col_m[1], col_h[1], col_j[1])
}

fn standard_known(q: &Vector<2>, qddr: &Vector<2>) -> Vector<2> {
    Vector::<2>::new(J1 * qddr[0] + GRAVITY * H1 * q[0].cos(), 0.0)
}

fn tip_pose(q: &Vector<2>) -> Isometry3<f64> {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    Isometry3::from_parts(
        Translation3::new(L1 * c1 + L2 * c12, L1 * s1 + L2 * s12, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[0] + q[1]),
    )
}

fn tip_jacobian(q: &Vector<2>) -> Matrix<6, 2> {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let mut j = Matrix::<6, 2>::zeros();
    j[(0, 0)] = -L1 * s1 - L2 * s12;
    j[(0, 1)] = -L2 * s12;
    j[(1, 0)] = L1 * c1 + L2 * c12;
    j[(1, 1)] = L2 * c12;
    j[(5, 0)] = 1.0;
    j[(5, 1)] = 1.0;
    j
}

fn tip_jacobian_dot_qd(q: &Vector<2>, qd: &Vector<2>) -> Vector<6> {
    let (s1, c1) = q[0].sin_cos();
    let (s12, c12) = (q[0] + q[1]).sin_cos();
    let w1 = qd[0] * qd[0];
    let w12 = (qd[0] + qd[1]) * (qd[0] + qd[1]);
    let mut a = Vector::<6>::zeros();
    a[0] = -L1 * c1 * w1 - L2 * c12 * w12;
    a[1] = -L1 * s1 * w1 - L2 * s12 * w12;
    a
}

/// The paper's parameterization λ = [I2, m2] with link 2's COM at l2/2.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Planar2;

impl Planar2 {
    fn link2(lambda: &Vector<2>) -> Link2 {
        let (i2, m2) = (lambda[0], lambda[1]);
        Link2 {
            m: m2,
            h: m2 * L2 / 2.0,
            j: i2 + m2 * L2 * L2 / 4.0,
        }
    }

    /// (m, h, J) columns → (I2, m2) columns: J = I2 + m2 l2²/4, h = m2 l2/2, m = m2.
    fn to_paper(y: &Matrix<2, 3>) -> Matrix<2, 2> {
        Matrix::<2, 2>::from_fn(|i, c| {
            if c == 0 {
                y[(i, 2)]
            } else {
                y[(i, 0)] + y[(i, 1)] * L2 / 2.0 + y[(i, 2)] * L2 * L2 / 4.0
            }
        })
    }
}

impl Manipulator<2, 2> for Planar2 {
    const NAME: &'static str = "planar2";
    const JOINT_NAMES: [&'static str; 2] = ["joint1", "joint2"];
    const PARAM_NAMES: [&'static str; 2] = ["link2.izz", "link2.mass"];
    const PARAM_KINDS: [ParamKind; 2] = [
        ParamKind::ComInertia {
            body: 2,
            entry: InertiaEntry::Zz,
        },
        ParamKind::Mass { body: 2 },
    ];
    const NOMINAL: [f64; 2] = [3.0, 30.0];

    fn inverse_dynamics(
        &self,
        q: &Vector<2>,
        qd: &Vector<2>,
        qdd: &Vector<2>,
        lambda: &Vector<2>,
    ) -> Vector<2> {
        let p = Self::link2(lambda);
        mass_matrix(q, p) * qdd + coriolis_forces(q, qd, p) + gravity(q, p)
    }
    fn mass_matrix(&self, q: &Vector<2>, lambda: &Vector<2>) -> Matrix<2, 2> {
        mass_matrix(q, Self::link2(lambda))
    }
    fn coriolis_and_friction(
        &self,
        q: &Vector<2>,
        qd: &Vector<2>,
        lambda: &Vector<2>,
    ) -> Vector<2> {
        coriolis_forces(q, qd, Self::link2(lambda))
    }
    fn coriolis_matrix(&self, q: &Vector<2>, qd: &Vector<2>, lambda: &Vector<2>) -> Matrix<2, 2> {
        coriolis_matrix(q, qd, Self::link2(lambda))
    }
    fn gravity(&self, q: &Vector<2>, lambda: &Vector<2>) -> Vector<2> {
        gravity(q, Self::link2(lambda))
    }
    /// docs/paper.md §6.3, Ψ̃_D.
    fn regressor_mass_times(&self, q: &Vector<2>, u: &Vector<2>) -> Matrix<2, 2> {
        let c2 = q[1].cos();
        let s = u[0] + u[1];
        Matrix::<2, 2>::new(
            s,
            L2 * L2 / 4.0 * s + L1 * L2 * c2 * (u[0] + u[1] / 2.0) + L1 * L1 * u[0],
            s,
            L2 * L2 / 4.0 * s + L1 * L2 * c2 * u[0] / 2.0,
        )
    }
    /// docs/paper.md §6.3, Ψ_C.
    fn regressor_coriolis_and_friction(&self, q: &Vector<2>, qd: &Vector<2>) -> Matrix<2, 2> {
        let s2 = q[1].sin();
        Matrix::<2, 2>::new(
            0.0,
            -L1 * L2 * s2 * (qd[1] * qd[1] / 2.0 + qd[0] * qd[1]),
            0.0,
            L1 * L2 * s2 * qd[0] * qd[0] / 2.0,
        )
    }
    /// docs/paper.md §6.3, Ψ_g.
    fn regressor_gravity(&self, q: &Vector<2>) -> Matrix<2, 2> {
        let c1 = q[0].cos();
        let c12 = (q[0] + q[1]).cos();
        Matrix::<2, 2>::new(
            0.0,
            (L2 * c12 / 2.0 + L1 * c1) * GRAVITY,
            0.0,
            L2 * c12 / 2.0 * GRAVITY,
        )
    }
    fn regressor(&self, q: &Vector<2>, qd: &Vector<2>, u: &Vector<2>) -> Matrix<2, 2> {
        self.regressor_mass_times(q, u)
            + self.regressor_coriolis_and_friction(q, qd)
            + self.regressor_gravity(q)
    }
    /// D̃u + g̃ = [(I1 + ¼ m1 l1²) u1 + ½ m1 l1 g c1, 0].
    fn known(&self, q: &Vector<2>, _qd: &Vector<2>, u: &Vector<2>) -> Vector<2> {
        Vector::<2>::new(
            (I1 + M1 * L1 * L1 / 4.0) * u[0] + M1 * L1 * GRAVITY * q[0].cos() / 2.0,
            0.0,
        )
    }
    fn regressor_slotine_li(
        &self,
        q: &Vector<2>,
        qd: &Vector<2>,
        qd_r: &Vector<2>,
        qdd_r: &Vector<2>,
    ) -> Matrix<2, 2> {
        Self::to_paper(&standard_columns(q, qd, qd_r, qdd_r, true))
    }
    fn known_slotine_li(
        &self,
        q: &Vector<2>,
        _qd: &Vector<2>,
        _qd_r: &Vector<2>,
        qdd_r: &Vector<2>,
    ) -> Vector<2> {
        standard_known(q, qdd_r)
    }
    fn tip_pose(&self, q: &Vector<2>) -> Isometry3<f64> {
        tip_pose(q)
    }
    fn tip_jacobian(&self, q: &Vector<2>) -> Matrix<6, 2> {
        tip_jacobian(q)
    }
    fn tip_jacobian_dot_qd(&self, q: &Vector<2>, qd: &Vector<2>) -> Vector<6> {
        tip_jacobian_dot_qd(q, qd)
    }
}

/// Link 2's standard parameters about the joint-2 axis, λ = [m2, m2·cx2, Izz2].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Planar2Standard;

impl Planar2Standard {
    fn link2(lambda: &Vector<3>) -> Link2 {
        Link2 {
            m: lambda[0],
            h: lambda[1],
            j: lambda[2],
        }
    }

    /// Standard parameters of link 2 for the paper's λ = [I2, m2] (COM at l2/2).
    pub fn from_paper(i2: f64, m2: f64) -> Vector<3> {
        Vector::<3>::new(m2, m2 * L2 / 2.0, i2 + m2 * L2 * L2 / 4.0)
    }

    /// Standard parameters of nominal link 2 plus a point mass `mass` at distance l2 from joint 2
    /// ((32, 8.5, 5.375) for 2 kg).
    pub fn with_tip_mass(mass: f64) -> Vector<3> {
        Self::from_paper(3.0, 30.0) + Vector::<3>::new(mass, mass * L2, mass * L2 * L2)
    }
}

impl Manipulator<2, 3> for Planar2Standard {
    const NAME: &'static str = "planar2_standard";
    const JOINT_NAMES: [&'static str; 2] = ["joint1", "joint2"];
    const PARAM_NAMES: [&'static str; 3] = ["link2.m", "link2.m_cx", "link2.izz_joint"];
    const PARAM_KINDS: [ParamKind; 3] = [
        ParamKind::Mass { body: 2 },
        ParamKind::FirstMoment {
            body: 2,
            axis: Axis::X,
        },
        ParamKind::Inertia {
            body: 2,
            entry: InertiaEntry::Zz,
        },
    ];
    const NOMINAL: [f64; 3] = [30.0, 7.5, 4.875];

    fn inverse_dynamics(
        &self,
        q: &Vector<2>,
        qd: &Vector<2>,
        qdd: &Vector<2>,
        lambda: &Vector<3>,
    ) -> Vector<2> {
        let p = Self::link2(lambda);
        mass_matrix(q, p) * qdd + coriolis_forces(q, qd, p) + gravity(q, p)
    }
    fn mass_matrix(&self, q: &Vector<2>, lambda: &Vector<3>) -> Matrix<2, 2> {
        mass_matrix(q, Self::link2(lambda))
    }
    fn coriolis_and_friction(
        &self,
        q: &Vector<2>,
        qd: &Vector<2>,
        lambda: &Vector<3>,
    ) -> Vector<2> {
        coriolis_forces(q, qd, Self::link2(lambda))
    }
    fn coriolis_matrix(&self, q: &Vector<2>, qd: &Vector<2>, lambda: &Vector<3>) -> Matrix<2, 2> {
        coriolis_matrix(q, qd, Self::link2(lambda))
    }
    fn gravity(&self, q: &Vector<2>, lambda: &Vector<3>) -> Vector<2> {
        gravity(q, Self::link2(lambda))
    }
    fn regressor_mass_times(&self, q: &Vector<2>, u: &Vector<2>) -> Matrix<2, 3> {
        let z = Vector::<2>::zeros();
        standard_columns(q, &z, &z, u, false)
    }
    fn regressor_coriolis_and_friction(&self, q: &Vector<2>, qd: &Vector<2>) -> Matrix<2, 3> {
        standard_columns(q, qd, qd, &Vector::<2>::zeros(), false)
    }
    fn regressor_gravity(&self, q: &Vector<2>) -> Matrix<2, 3> {
        let z = Vector::<2>::zeros();
        standard_columns(q, &z, &z, &z, true)
    }
    fn regressor(&self, q: &Vector<2>, qd: &Vector<2>, u: &Vector<2>) -> Matrix<2, 3> {
        standard_columns(q, qd, qd, u, true)
    }
    fn known(&self, q: &Vector<2>, _qd: &Vector<2>, u: &Vector<2>) -> Vector<2> {
        standard_known(q, u)
    }
    fn regressor_slotine_li(
        &self,
        q: &Vector<2>,
        qd: &Vector<2>,
        qd_r: &Vector<2>,
        qdd_r: &Vector<2>,
    ) -> Matrix<2, 3> {
        standard_columns(q, qd, qd_r, qdd_r, true)
    }
    fn known_slotine_li(
        &self,
        q: &Vector<2>,
        _qd: &Vector<2>,
        _qd_r: &Vector<2>,
        qdd_r: &Vector<2>,
    ) -> Vector<2> {
        standard_known(q, qdd_r)
    }
    fn tip_pose(&self, q: &Vector<2>) -> Isometry3<f64> {
        tip_pose(q)
    }
    fn tip_jacobian(&self, q: &Vector<2>) -> Matrix<6, 2> {
        tip_jacobian(q)
    }
    fn tip_jacobian_dot_qd(&self, q: &Vector<2>, qd: &Vector<2>) -> Vector<6> {
        tip_jacobian_dot_qd(q, qd)
    }
}
