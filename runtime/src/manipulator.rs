//! The interface every generated robot model implements.
//!
//! `N` is the number of degrees of freedom, `P` the number of entries of the parameter vector λ.
//! Joint order is the model's (depth-first over the URDF tree, siblings in file order).
//! Every generated model satisfies, for all q, q̇, u and λ:
//!
//! `D(q;λ)·u + C(q,q̇;λ) + g(q;λ) = regressor(q,q̇,u)·λ + known(q,q̇,u)`.

use nalgebra::{Isometry3, SMatrix, SVector};

/// A column vector of `N` reals.
pub type Vector<const N: usize> = SVector<f64, N>;
/// An `R`×`C` matrix of reals.
pub type Matrix<const R: usize, const C: usize> = SMatrix<f64, R, C>;

/// A coordinate axis of a body frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

/// An entry of a symmetric 3×3 inertia tensor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum InertiaEntry {
    /// I_xx.
    Xx,
    /// I_xy.
    Xy,
    /// I_yy.
    Yy,
    /// I_xz.
    Xz,
    /// I_yz.
    Yz,
    /// I_zz.
    Zz,
}

impl InertiaEntry {
    /// The six entries in the standard-parameter order Ixx, Ixy, Iyy, Ixz, Iyz, Izz.
    pub const ALL: [InertiaEntry; 6] = [
        InertiaEntry::Xx,
        InertiaEntry::Xy,
        InertiaEntry::Yy,
        InertiaEntry::Xz,
        InertiaEntry::Yz,
        InertiaEntry::Zz,
    ];

    /// Whether this is a moment of inertia (a diagonal entry) rather than a product of inertia.
    pub const fn is_diagonal(self) -> bool {
        matches!(self, InertiaEntry::Xx | InertiaEntry::Yy | InertiaEntry::Zz)
    }
}

/// What one entry of λ is physically, and so which physical constraint it implies.
///
/// `body` numbers the rigid bodies whose inertial parameters a spec can make uncertain: the
/// URDF's links in the model's order (depth-first, siblings in file order), then the spec's
/// payloads in file order. For a body of `standard_bodies = true` it is the link that carries
/// the body's frame (the child of its joint). `joint` is the index of a moving joint in
/// [`Manipulator::JOINT_NAMES`] (the index of its q).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ParamKind {
    /// The mass m (kg) of a body. Positive; when the body's first moment and inertia about its
    /// origin are in λ as well, the ten are constrained together by the pseudo-inertia J ⪰ 0.
    Mass {
        /// The body.
        body: u16,
    },
    /// One component of the first moment m·c (kg·m) about the body's frame origin, in its frame
    /// (a standard parameter). Constrained only through the pseudo-inertia of a complete body.
    FirstMoment {
        /// The body.
        body: u16,
        /// The component.
        axis: Axis,
    },
    /// One entry of the inertia about the body's frame origin, in its frame (kg·m², a standard
    /// parameter). Constrained only through the pseudo-inertia of a complete body.
    Inertia {
        /// The body.
        body: u16,
        /// The entry.
        entry: InertiaEntry,
    },
    /// One coordinate of the centre of mass (m) in the link frame, as URDF writes it (`com.x`):
    /// a position, not a moment, and of either sign. Free.
    ComPosition {
        /// The body.
        body: u16,
        /// The coordinate.
        axis: Axis,
    },
    /// One entry of the inertia about the centre of mass (kg·m², URDF's `ixx` … `izz`). A
    /// principal moment (diagonal entry) is positive; a product of inertia is free.
    ComInertia {
        /// The body.
        body: u16,
        /// The entry.
        entry: InertiaEntry,
    },
    /// Viscous friction coefficient (N·m·s/rad or N·s/m) of a joint: non-negative.
    Viscous {
        /// The joint.
        joint: u16,
    },
    /// Coulomb friction torque (N·m or N) of a joint: non-negative.
    Coulomb {
        /// The joint.
        joint: u16,
    },
    /// Rotor inertia (kg·m² or kg) added to D's diagonal at a joint: positive.
    Armature {
        /// The joint.
        joint: u16,
    },
    /// One coordinate (m) of a joint's or a payload's origin: a length of either sign. Free.
    Origin {
        /// The coordinate.
        axis: Axis,
    },
    /// A symbol the spec declares by name (`[[symbol]]`) and binds to URDF fields: its
    /// meaning is in the binds, so it is free.
    Symbol,
    /// A monomial of degree above one (m·cx, l2²) or of a symbol raised to a power: free.
    Product,
    /// A base parameter of a base model that regroups several entries of the full λ (its name
    /// is the combination, `link1.mcx + 0.5*link2.m`): free, since the physical constraints
    /// hold on the full parameters, which a base model does not carry.
    Combination,
}

/// Rigid-body dynamics of a manipulator, linear in a parameter vector λ ∈ R^P.
///
/// One notation for the whole project (the laws' docs use these symbols). A tilde marks the part
/// that does not depend on λ (the spec's known parameters); F(q̇;λ) is the joint friction.
///
/// | method | symbol | identity | shape |
/// |---|---|---|---|
/// | `inverse_dynamics` | τ | D(q;λ)q̈ + c(q,q̇;λ) + g(q;λ) | N |
/// | `mass_matrix` | D(q;λ) | rotor inertia included; symmetric positive definite | N×N |
/// | `coriolis_and_friction` | c(q,q̇;λ) | C(q,q̇;λ)q̇ + F(q̇;λ) | N |
/// | `coriolis_matrix` | C(q,q̇;λ) | Christoffel form: Ḋ − 2C skew-symmetric; no friction | N×N |
/// | `gravity` | g(q;λ) | τ at rest | N |
/// | `regressor_mass_times` | Ψ̃_D(q,u) | Ψ̃_D·λ + D̃(q)u = D(q;λ)u | N×P |
/// | `regressor_coriolis_and_friction` | Ψ_C(q,q̇) | Ψ_C·λ + c̃ = c(q,q̇;λ) | N×P |
/// | `regressor_gravity` | Ψ_g(q) | Ψ_g·λ + g̃ = g(q;λ) | N×P |
/// | `regressor` | Ψ(q,q̇,u) | Ψ̃_D + Ψ_C + Ψ_g, so τ = Ψ(q,q̇,q̈)λ + `known` | N×P |
/// | `known` | κ(q,q̇,u) | D̃(q)u + c̃(q,q̇) + g̃(q) | N |
/// | `regressor_slotine_li` | Y(q,q̇,q̇r,q̈r) | Y·λ + κ_Y = Dq̈r + Cq̇r + F(q̇r) + g | N×P |
/// | `known_slotine_li` | κ_Y(q,q̇,q̇r,q̈r) | the λ-free part of the line above | N |
/// | `tip_pose` | G(q) | tip frame in the base frame | SE(3) |
/// | `tip_jacobian` | J(q) | linear rows first, world-aligned | 6×N |
/// | `tip_jacobian_dot_qd` | J̇q̇ | ẍ_tip = Jq̈ + J̇q̇ | 6 |
///
/// Sums of these carry their parts' subscripts: Ψ_Cg = Ψ_C + Ψ_g is the regressor of c + g.
pub trait Manipulator<const N: usize, const P: usize> {
    /// The robot's name (from its spec).
    const NAME: &'static str;
    /// Names of the moving joints, in the model's order.
    const JOINT_NAMES: [&'static str; N];
    /// Names of the entries of λ (a monomial of the spec's physical symbols each).
    const PARAM_NAMES: [&'static str; P];
    /// What each entry of λ is physically (the generator knows every monomial's factors); the
    /// physical constraints of the robust modifications are read from these, never from names.
    const PARAM_KINDS: [ParamKind; P];
    /// λ at the spec's nominal values.
    const NOMINAL: [f64; P];

    /// The nominal λ as a vector.
    fn nominal(&self) -> Vector<P> {
        Vector::<P>::from_column_slice(&Self::NOMINAL)
    }

    /// Inverse dynamics τ = D(q;λ)q̈ + c(q,q̇;λ) + g(q;λ) (friction included in c).
    fn inverse_dynamics(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qdd: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Vector<N>;
    /// Joint-space inertia matrix D(q;λ), rotor inertia included.
    fn mass_matrix(&self, q: &Vector<N>, lambda: &Vector<P>) -> Matrix<N, N>;
    /// Coriolis, centrifugal and friction torques c(q,q̇;λ) = C(q,q̇;λ)q̇ + F(q̇;λ), without gravity.
    fn coriolis_and_friction(&self, q: &Vector<N>, qd: &Vector<N>, lambda: &Vector<P>)
    -> Vector<N>;
    /// Christoffel-form Coriolis matrix: `coriolis_matrix·q̇` is the Coriolis/centrifugal part of
    /// `coriolis_and_friction` (friction excluded) and Ḋ − 2·coriolis_matrix is skew-symmetric.
    fn coriolis_matrix(&self, q: &Vector<N>, qd: &Vector<N>, lambda: &Vector<P>) -> Matrix<N, N>;
    /// Gravity torques g(q;λ).
    fn gravity(&self, q: &Vector<N>, lambda: &Vector<P>) -> Vector<N>;

    /// Ψ̃_D(q,u): Ψ̃_D·λ = (D(q;λ) − D̃(q))·u.
    fn regressor_mass_times(&self, q: &Vector<N>, u: &Vector<N>) -> Matrix<N, P>;
    /// Ψ_C(q,q̇): Ψ_C·λ = c(q,q̇;λ) − c̃(q,q̇).
    fn regressor_coriolis_and_friction(&self, q: &Vector<N>, qd: &Vector<N>) -> Matrix<N, P>;
    /// Ψ_g(q): Ψ_g·λ = g(q;λ) − g̃(q).
    fn regressor_gravity(&self, q: &Vector<N>) -> Matrix<N, P>;
    /// Ψ̃_D(q,u) + Ψ_C(q,q̇) + Ψ_g(q).
    fn regressor(&self, q: &Vector<N>, qd: &Vector<N>, u: &Vector<N>) -> Matrix<N, P>;
    /// The λ-free part κ = D̃(q)u + c̃(q,q̇) + g̃(q).
    fn known(&self, q: &Vector<N>, qd: &Vector<N>, u: &Vector<N>) -> Vector<N>;

    /// Slotine–Li regressor: D(q)q̈r + C(q,q̇)q̇r + F(q̇r) + g(q) = Y·λ + `known_slotine_li`, with C the
    /// Christoffel matrix and F the friction evaluated at the reference velocity q̇r (so that
    /// sᵀ(F(q̇) − F(q̇r)) ≥ 0 dissipates; at q̇r = q̇, q̈r = q̈ it is the inverse dynamics).
    fn regressor_slotine_li(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qd_r: &Vector<N>,
        qdd_r: &Vector<N>,
    ) -> Matrix<N, P>;
    /// The λ-free part of the Slotine–Li expression.
    fn known_slotine_li(
        &self,
        q: &Vector<N>,
        qd: &Vector<N>,
        qd_r: &Vector<N>,
        qdd_r: &Vector<N>,
    ) -> Vector<N>;

    /// Pose of the tip frame in the base frame, G(q).
    fn tip_pose(&self, q: &Vector<N>) -> Isometry3<f64>;
    /// Geometric Jacobian of the tip frame origin: 6×N, linear rows first, world-aligned.
    fn tip_jacobian(&self, q: &Vector<N>) -> Matrix<6, N>;
    /// J̇(q,q̇)·q̇, the velocity-product part of the tip's spatial acceleration (same layout as the Jacobian).
    fn tip_jacobian_dot_qd(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<6>;
}

/// The physical symbols of a spec, and the map from them to λ (each λ entry is a monomial of symbols).
pub trait PhysicalParameters<const S: usize, const P: usize> {
    /// Names of the physical symbols declared in the spec.
    const SYMBOL_NAMES: [&'static str; S];
    /// Their nominal values.
    const SYMBOL_NOMINAL: [f64; S];
    /// λ for the given physical symbol values.
    fn lambda_from_symbols(&self, symbols: &Vector<S>) -> Vector<P>;
}
