//! Robust modifications shared by every adaptive law (Nam's, Slotine–Li, composite).
//!
//! [`Modifications`] bundles the safeguards an adaptive law can apply to its parameter update and
//! its torque. Every one is off by default, and [`Modifications::default`] is the identity: the
//! law behaves exactly as without it.
//!
//! | field | what it does |
//! |---|---|
//! | [`bounds`](Modifications::bounds) | keeps λ̂ in a box `[lower, upper]` |
//! | [`physical`](Modifications::physical) | keeps λ̂ physically consistent: positive masses and COM inertias, non-negative friction, and for every body whose 10 standard parameters are all in λ a positive-definite pseudo-inertia (positive mass, positive-definite inertia, triangle inequality) |
//! | [`mass_matrix_margin`](Modifications::mass_matrix_margin) | keeps D̂(q) = D(q; λ̂) positive definite at the measured q: λ_min(D̂) ≥ margin (for laws that invert D̂) |
//! | [`leakage`](Modifications::leakage) | σ-modification: adds −σ(λ̂ − λ_c) to dλ̂/dt (optionally switching-σ) |
//! | [`dead_zone`](Modifications::dead_zone) | stops adaptation while the adaptation error is below a width |
//! | [`saturation`](Modifications::saturation) | clips τ to ±limit and (optionally) holds adaptation while clipped |
//!
//! How a law uses it (all calls are allocation-free and never panic):
//!
//! 1. Torque: `let limited = mods.limit_torque(&tau);` apply `limited.torque`; remember
//!    `limited.saturated`.
//! 2. Continuous time: `let rate = mods.continuous_rate(&model, &q, &lambda_hat, &raw_rate,
//!    error_norm, saturated);` and integrate `rate.value` instead of the law's raw dλ̂/dt.
//! 3. Sampled: `let next = mods.sampled_update(&model, &q, &lambda_hat, &raw_increment, h,
//!    error_norm, saturated);` and take `next.value` as λ̂ for the next period.
//!
//! `error_norm` is the norm of the error that drives the law (ξ for Nam's law, s for Slotine–Li,
//! the combined error for the composite law); it is only read by the dead zone. A law that
//! scales several terms separately can call [`Modifications::adaptation_scale`] itself.
//!
//! Projection, precisely. Every constraint is a function φ(λ) ≥ 0 on a convex set (a box, a
//! positivity, λ_min of the pseudo-inertia, λ_min of D(q;λ), which is affine in λ). Continuous
//! time: where φ ≤ 0 and the rate decreases φ, the rate loses its component along ∇φ (the usual
//! projection operator; with a box this zeroes the outward components). Sampled: the candidate
//! is clamped to the box, pseudo-inertias are projected onto {J ⪰ εI} by clipping eigenvalues,
//! positivities are clamped; if the result still violates a constraint (they interact), the
//! step is shortened along the segment from the previous, feasible λ̂ by bisection. The previous
//! λ̂ is returned unchanged if it was itself infeasible and no feasible point was found.
//!
//! Parameter roles are read from the model's `PARAM_KINDS` ([`PhysicalSet::from_kinds`]): the
//! ten standard parameters of a body (mass, first moment and inertia about its origin) together,
//! a mass, a principal moment about the COM or an armature alone, a friction coefficient. Every
//! other entry (a COM coordinate, a product of inertia about the COM, a user symbol, a monomial
//! such as m·cx or `l2^2`) is unconstrained.

use crate::linalg::{jacobi_eigen, min_eigen};
use crate::manipulator::{Axis, InertiaEntry, Manipulator, Matrix, ParamKind, Vector};

/// Why a [`Modifications`] was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModificationError {
    /// Box bounds are not finite or a lower bound exceeds its upper one.
    Bounds,
    /// A margin of the physical set or of D̂ is negative or not finite.
    Margin,
    /// σ, its threshold or its center is negative or not finite.
    Leakage,
    /// The dead-zone width is negative or not finite.
    DeadZone,
    /// A torque limit is not positive or not finite.
    Saturation,
}

impl core::fmt::Display for ModificationError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ModificationError::Bounds => "parameter bounds must be finite with lower <= upper",
            ModificationError::Margin => "projection margins must be finite and non-negative",
            ModificationError::Leakage => {
                "sigma and its threshold must be finite and non-negative, the center finite"
            }
            ModificationError::DeadZone => "dead-zone width must be finite and non-negative",
            ModificationError::Saturation => "torque limits must be finite and positive",
        })
    }
}

/// A box `lower ≤ λ̂ ≤ upper` (each P).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParameterBox<const P: usize> {
    /// Lower bounds (P); `f64::NEG_INFINITY` is not allowed, use a large finite value.
    pub lower: Vector<P>,
    /// Upper bounds (P).
    pub upper: Vector<P>,
}

impl<const P: usize> ParameterBox<P> {
    /// `center ± fraction·|center|` entrywise, widened to at least `± floor` (for zero entries).
    pub fn relative(center: &Vector<P>, fraction: f64, floor: f64) -> Self {
        let half = Vector::<P>::from_fn(|i, _| (fraction * center[i].abs()).max(floor));
        Self {
            lower: center - half,
            upper: center + half,
        }
    }

    /// The nearest point of the box.
    pub fn clamp(&self, lambda: &Vector<P>) -> Vector<P> {
        Vector::<P>::from_fn(|i, _| lambda[i].max(self.lower[i]).min(self.upper[i]))
    }

    fn contains(&self, lambda: &Vector<P>) -> bool {
        (0..P).all(|i| lambda[i] >= self.lower[i] && lambda[i] <= self.upper[i])
    }
}

/// What one entry of λ is, for the physical set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ParameterRole {
    /// No physical constraint (a symbol monomial, a COM coordinate, a lone standard entry).
    Free,
    /// Must be ≥ the positive margin (a mass, a COM principal inertia, an armature).
    Positive,
    /// Must be ≥ 0 (a friction coefficient).
    NonNegative,
    /// The mass entry of a body whose 10 standard parameters are all in λ; `members` are their
    /// indices in λ in the order m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz.
    StandardBody {
        /// Indices in λ.
        members: [u16; 10],
    },
    /// A non-mass entry of such a body (constrained through its `StandardBody` entry).
    StandardMember,
}

/// The physically consistent set: which entries are masses, inertias, friction, standard bodies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhysicalSet<const P: usize> {
    roles: [ParameterRole; P],
    /// Smallest allowed mass / COM inertia / armature, and the ε of the pseudo-inertia J ⪰ εI.
    pub margin: f64,
}

impl<const P: usize> PhysicalSet<P> {
    /// Roles from the model's parameter kinds ([`Manipulator::PARAM_KINDS`]) with margin
    /// `margin` (≥ 0): a body whose mass, three first moments and six inertias about its origin
    /// are all in λ is a standard body (pseudo-inertia); other masses, principal moments about
    /// the COM and armatures are positive; friction is non-negative; everything else is free.
    pub fn from_kinds(kinds: &[ParamKind; P], margin: f64) -> Self {
        let mut roles = [ParameterRole::Free; P];
        for (i, kind) in kinds.iter().enumerate() {
            roles[i] = match *kind {
                ParamKind::Mass { body } => match standard_members(kinds, i, body) {
                    Some(members) => ParameterRole::StandardBody { members },
                    None => ParameterRole::Positive,
                },
                ParamKind::ComInertia { entry, .. } if entry.is_diagonal() => {
                    ParameterRole::Positive
                }
                ParamKind::Armature { .. } => ParameterRole::Positive,
                ParamKind::Viscous { .. } | ParamKind::Coulomb { .. } => ParameterRole::NonNegative,
                ParamKind::FirstMoment { .. }
                | ParamKind::Inertia { .. }
                | ParamKind::ComPosition { .. }
                | ParamKind::ComInertia { .. }
                | ParamKind::Origin { .. }
                | ParamKind::Symbol
                | ParamKind::Product
                | ParamKind::Combination => ParameterRole::Free,
            };
        }
        for i in 0..P {
            if let ParameterRole::StandardBody { members } = roles[i] {
                for &m in &members[1..] {
                    roles[m as usize] = ParameterRole::StandardMember;
                }
            }
        }
        Self { roles, margin }
    }

    /// The role of each entry of λ.
    pub fn roles(&self) -> &[ParameterRole; P] {
        &self.roles
    }

    /// Whether every constraint holds at λ.
    pub fn contains(&self, lambda: &Vector<P>) -> bool {
        let mut inside = true;
        self.for_each_constraint(lambda, |c| inside &= c.value >= 0.0);
        inside
    }

    /// Calls `f` with each constraint (value φ and gradient ∇φ) at λ.
    fn for_each_constraint(&self, lambda: &Vector<P>, mut f: impl FnMut(Constraint<P>)) {
        for (i, role) in self.roles.iter().enumerate() {
            let lower = match role {
                ParameterRole::Positive => self.margin,
                ParameterRole::NonNegative => 0.0,
                ParameterRole::StandardBody { members } => {
                    let pi = gather(lambda, members);
                    let (value, grad10) = pseudo_inertia_min_eigen(&pi);
                    let mut gradient = Vector::<P>::zeros();
                    for (k, &m) in members.iter().enumerate() {
                        gradient[m as usize] = grad10[k];
                    }
                    f(Constraint {
                        value: value - self.margin,
                        gradient,
                    });
                    continue;
                }
                ParameterRole::Free | ParameterRole::StandardMember => continue,
            };
            let mut gradient = Vector::<P>::zeros();
            gradient[i] = 1.0;
            f(Constraint {
                value: lambda[i] - lower,
                gradient,
            });
        }
    }

    /// A nearby point of the set: positivities clamped, pseudo-inertias with eigenvalues clipped
    /// to the margin (the nearest point in the Frobenius norm of J).
    fn pull_inside(&self, lambda: &Vector<P>) -> Vector<P> {
        let mut out = *lambda;
        for (i, role) in self.roles.iter().enumerate() {
            match role {
                ParameterRole::Positive => out[i] = out[i].max(self.margin),
                ParameterRole::NonNegative => out[i] = out[i].max(0.0),
                ParameterRole::StandardBody { members } => {
                    let pi = gather(&out, members);
                    let projected = project_pseudo_inertia(&pi, self.margin);
                    for (k, &m) in members.iter().enumerate() {
                        out[m as usize] = projected[k];
                    }
                }
                ParameterRole::Free | ParameterRole::StandardMember => {}
            }
        }
        out
    }
}

/// Indices in λ of body `body`'s ten standard parameters (its mass at `mass`), if all are there.
fn standard_members<const P: usize>(
    kinds: &[ParamKind; P],
    mass: usize,
    body: u16,
) -> Option<[u16; 10]> {
    let find = |want: ParamKind| {
        kinds
            .iter()
            .position(|k| *k == want)
            .and_then(|i| u16::try_from(i).ok())
    };
    let mut members = [u16::try_from(mass).ok()?; 10];
    for (k, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
        members[1 + k] = find(ParamKind::FirstMoment { body, axis })?;
    }
    for (k, entry) in InertiaEntry::ALL.into_iter().enumerate() {
        members[4 + k] = find(ParamKind::Inertia { body, entry })?;
    }
    Some(members)
}

fn gather<const P: usize>(lambda: &Vector<P>, members: &[u16; 10]) -> [f64; 10] {
    let mut pi = [0.0; 10];
    for (k, &m) in members.iter().enumerate() {
        pi[k] = lambda[m as usize];
    }
    pi
}

/// The 4×4 pseudo-inertia J = [[½tr(I)·1 − I, h], [hᵀ, m]] of π = [m, h, Ixx, Ixy, Iyy, Ixz,
/// Iyz, Izz] (inertia about the body origin). J ≻ 0 ⇔ m > 0, I_com ≻ 0 and the triangle
/// inequality (Wensing, Kim, Slotine 2017).
pub fn pseudo_inertia(pi: &[f64; 10]) -> Matrix<4, 4> {
    let [m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz] = *pi;
    let half_trace = 0.5 * (ixx + iyy + izz);
    Matrix::<4, 4>::new(
        half_trace - ixx,
        -ixy,
        -ixz,
        hx,
        -ixy,
        half_trace - iyy,
        -iyz,
        hy,
        -ixz,
        -iyz,
        half_trace - izz,
        hz,
        hx,
        hy,
        hz,
        m,
    )
}

/// The inverse of [`pseudo_inertia`]: I = tr(Σ)·1 − Σ.
fn from_pseudo_inertia(j: &Matrix<4, 4>) -> [f64; 10] {
    let trace = j[(0, 0)] + j[(1, 1)] + j[(2, 2)];
    [
        j[(3, 3)],
        j[(0, 3)],
        j[(1, 3)],
        j[(2, 3)],
        trace - j[(0, 0)],
        -j[(0, 1)],
        trace - j[(1, 1)],
        -j[(0, 2)],
        -j[(1, 2)],
        trace - j[(2, 2)],
    ]
}

/// λ_min(J(π)) and its gradient with respect to π (vᵀ ∂J/∂πₖ v for the unit eigenvector v).
fn pseudo_inertia_min_eigen(pi: &[f64; 10]) -> (f64, [f64; 10]) {
    let (value, v) = min_eigen(&pseudo_inertia(pi));
    let s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    let gradient = [
        v[3] * v[3],
        2.0 * v[0] * v[3],
        2.0 * v[1] * v[3],
        2.0 * v[2] * v[3],
        0.5 * s - v[0] * v[0],
        -2.0 * v[0] * v[1],
        0.5 * s - v[1] * v[1],
        -2.0 * v[0] * v[2],
        -2.0 * v[1] * v[2],
        0.5 * s - v[2] * v[2],
    ];
    (value, gradient)
}

fn project_pseudo_inertia(pi: &[f64; 10], margin: f64) -> [f64; 10] {
    let j = pseudo_inertia(pi);
    let (values, vectors) = jacobi_eigen(&j);
    if values.iter().all(|&x| x >= margin) {
        return *pi;
    }
    // A little inside the margin, so that the re-check (its own round-off) accepts the result.
    let target = margin + 1e-10 * (1.0 + values.amax());
    let clipped = Matrix::<4, 4>::from_diagonal(&values.map(|x| x.max(target)));
    let projected = vectors * clipped * vectors.transpose();
    let out = from_pseudo_inertia(&projected);
    if out.iter().all(|x| x.is_finite()) {
        out
    } else {
        *pi
    }
}

/// A constraint φ(λ) ≥ 0 at one λ: its value and gradient.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Constraint<const P: usize> {
    value: f64,
    gradient: Vector<P>,
}

/// σ-modification (leakage): dλ̂/dt gets −σ_eff (λ̂ − center). With `threshold` = 0, σ_eff = σ
/// (fixed σ); with `threshold` = M0 > 0, σ_eff = σ·clamp(‖λ̂ − center‖/M0 − 1, 0, 1) (switching σ,
/// no bias while the estimate stays within M0 of the center).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leakage<const P: usize> {
    /// σ (1/s), ≥ 0.
    pub sigma: f64,
    /// λ_c (P), usually the nominal λ.
    pub center: Vector<P>,
    /// M0 of switching σ; 0 for fixed σ.
    pub threshold: f64,
}

impl<const P: usize> Leakage<P> {
    /// The leakage term of dλ̂/dt at λ̂.
    pub fn rate(&self, lambda: &Vector<P>) -> Vector<P> {
        let offset = lambda - self.center;
        let sigma = if self.threshold > 0.0 {
            self.sigma * (offset.norm() / self.threshold - 1.0).clamp(0.0, 1.0)
        } else {
            self.sigma
        };
        offset * (-sigma)
    }
}

/// A dead zone on the adaptation error e: adaptation is scaled by max(0, 1 − width/‖e‖), i.e. the
/// law sees e − width·e/‖e‖ outside the zone and nothing inside (continuous, so no chattering).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeadZone {
    /// Width (units of the law's error), ≥ 0.
    pub width: f64,
}

impl DeadZone {
    /// The factor applied to a rate linear in e.
    pub fn scale(&self, error_norm: f64) -> f64 {
        if error_norm.is_finite() && error_norm > self.width {
            1.0 - self.width / error_norm
        } else {
            0.0
        }
    }
}

/// Torque saturation |τᵢ| ≤ limitᵢ, with adaptation held while any joint is clipped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Saturation<const N: usize> {
    /// Limits (N), > 0.
    pub limit: Vector<N>,
    /// Hold dλ̂/dt = 0 while saturated (the torque the law assumed was not applied).
    pub hold_adaptation: bool,
}

/// A torque after [`Modifications::limit_torque`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitedTorque<const N: usize> {
    /// The torque to apply (N).
    pub torque: Vector<N>,
    /// Whether any joint was clipped.
    pub saturated: bool,
}

/// A parameter rate or new estimate after the modifications, and which of them acted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adjusted<const P: usize> {
    /// The rate (continuous) or the new λ̂ (sampled) (P).
    pub value: Vector<P>,
    /// A projection changed it.
    pub projected: bool,
    /// Adaptation was held (saturation) or the dead zone removed all of it.
    pub held: bool,
}

/// The robust modifications of one adaptive law; see the module docs. Default: none (identity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Modifications<const N: usize, const P: usize> {
    /// Box projection.
    pub bounds: Option<ParameterBox<P>>,
    /// Projection onto the physically consistent set.
    pub physical: Option<PhysicalSet<P>>,
    /// Keep λ_min(D(q; λ̂)) ≥ this (kg·m²) at the measured q.
    pub mass_matrix_margin: Option<f64>,
    /// σ-modification.
    pub leakage: Option<Leakage<P>>,
    /// Dead zone on the adaptation error.
    pub dead_zone: Option<DeadZone>,
    /// Torque saturation.
    pub saturation: Option<Saturation<N>>,
}

impl<const N: usize, const P: usize> Default for Modifications<N, P> {
    fn default() -> Self {
        Self::none()
    }
}

impl<const N: usize, const P: usize> Modifications<N, P> {
    /// No modification (identity).
    pub const fn none() -> Self {
        Self {
            bounds: None,
            physical: None,
            mass_matrix_margin: None,
            leakage: None,
            dead_zone: None,
            saturation: None,
        }
    }

    /// Projection onto the physical set of model `M` (roles from `M::PARAM_KINDS`), whose
    /// masses, COM inertias and armatures stay ≥ `physical_margin` and whose pseudo-inertias stay
    /// ⪰ `physical_margin`·I ([`PhysicalSet::margin`], kg and kg·m²), and onto
    /// {λ : λ_min(D(q; λ)) ≥ `mass_matrix_margin`} at the measured q
    /// ([`mass_matrix_margin`](Self::mass_matrix_margin), kg·m²); nothing else. The two margins
    /// bound different quantities: a body's inertia, and the whole arm's mass matrix.
    pub fn physical_for<M: Manipulator<N, P>>(
        physical_margin: f64,
        mass_matrix_margin: f64,
    ) -> Self {
        Self {
            physical: Some(PhysicalSet::from_kinds(&M::PARAM_KINDS, physical_margin)),
            mass_matrix_margin: Some(mass_matrix_margin),
            ..Self::none()
        }
    }

    /// Whether all modifications are off.
    pub fn is_identity(&self) -> bool {
        *self == Self::none()
    }

    /// Checks every enabled modification's settings.
    pub fn validate(&self) -> Result<(), ModificationError> {
        let finite = |v: &Vector<P>| v.iter().all(|x| x.is_finite());
        if let Some(b) = &self.bounds
            && !(finite(&b.lower) && finite(&b.upper) && (0..P).all(|i| b.lower[i] <= b.upper[i]))
        {
            return Err(ModificationError::Bounds);
        }
        let margin_ok = |m: f64| m.is_finite() && m >= 0.0;
        if self.physical.is_some_and(|p| !margin_ok(p.margin))
            || self.mass_matrix_margin.is_some_and(|m| !margin_ok(m))
        {
            return Err(ModificationError::Margin);
        }
        if let Some(l) = &self.leakage
            && !(margin_ok(l.sigma) && margin_ok(l.threshold) && finite(&l.center))
        {
            return Err(ModificationError::Leakage);
        }
        if self.dead_zone.is_some_and(|d| !margin_ok(d.width)) {
            return Err(ModificationError::DeadZone);
        }
        if let Some(s) = &self.saturation
            && !s.limit.iter().all(|x| x.is_finite() && *x > 0.0)
        {
            return Err(ModificationError::Saturation);
        }
        Ok(())
    }

    /// τ clipped to the saturation limits (unchanged without saturation).
    pub fn limit_torque(&self, tau: &Vector<N>) -> LimitedTorque<N> {
        let Some(s) = &self.saturation else {
            return LimitedTorque {
                torque: *tau,
                saturated: false,
            };
        };
        let torque = Vector::<N>::from_fn(|i, _| tau[i].clamp(-s.limit[i], s.limit[i]));
        LimitedTorque {
            torque,
            saturated: torque != *tau,
        }
    }

    /// The factor on the law's own adaptation: the dead zone's, and 0 while saturated with
    /// `hold_adaptation`.
    pub fn adaptation_scale(&self, error_norm: f64, saturated: bool) -> f64 {
        if saturated && self.saturation.is_some_and(|s| s.hold_adaptation) {
            return 0.0;
        }
        self.dead_zone.map_or(1.0, |d| d.scale(error_norm))
    }

    /// The leakage term of dλ̂/dt at λ̂ (zero without leakage).
    pub fn leakage_rate(&self, lambda: &Vector<P>) -> Vector<P> {
        self.leakage.map_or_else(Vector::zeros, |l| l.rate(lambda))
    }

    /// Continuous time: dλ̂/dt from the law's `raw_rate` at λ̂ and the measured q: scaled (dead
    /// zone, saturation hold), plus leakage, then projected.
    pub fn continuous_rate<M: Manipulator<N, P>>(
        &self,
        model: &M,
        q: &Vector<N>,
        lambda: &Vector<P>,
        raw_rate: &Vector<P>,
        error_norm: f64,
        saturated: bool,
    ) -> Adjusted<P> {
        let scale = self.adaptation_scale(error_norm, saturated);
        let mut rate = raw_rate * scale + self.leakage_rate(lambda);
        if !rate.iter().all(|x| x.is_finite()) {
            rate = Vector::zeros();
        }
        let projected = self.project_rate(model, q, lambda, &rate);
        Adjusted {
            projected: projected != rate,
            value: projected,
            held: scale == 0.0,
        }
    }

    /// Sampled: the next λ̂ from the law's `raw_increment` over one period h (λ̂ + scale·increment
    /// + h·leakage, then projected).
    #[allow(clippy::too_many_arguments)]
    pub fn sampled_update<M: Manipulator<N, P>>(
        &self,
        model: &M,
        q: &Vector<N>,
        lambda: &Vector<P>,
        raw_increment: &Vector<P>,
        h: f64,
        error_norm: f64,
        saturated: bool,
    ) -> Adjusted<P> {
        let scale = self.adaptation_scale(error_norm, saturated);
        let mut candidate = lambda + raw_increment * scale + self.leakage_rate(lambda) * h;
        if !candidate.iter().all(|x| x.is_finite()) {
            candidate = *lambda;
        }
        let value = self.project(model, q, lambda, &candidate);
        Adjusted {
            projected: value != candidate,
            value,
            held: scale == 0.0,
        }
    }

    /// Whether λ satisfies every enabled constraint at q.
    pub fn is_feasible<M: Manipulator<N, P>>(
        &self,
        model: &M,
        q: &Vector<N>,
        lambda: &Vector<P>,
    ) -> bool {
        lambda.iter().all(|x| x.is_finite())
            && self.bounds.is_none_or(|b| b.contains(lambda))
            && self.physical.is_none_or(|p| p.contains(lambda))
            && self
                .mass_matrix_constraint(model, q, lambda)
                .is_none_or(|c| c.value >= 0.0)
    }

    /// A feasible λ̂ near `candidate`, reached from the previous estimate (see the module docs).
    pub fn project<M: Manipulator<N, P>>(
        &self,
        model: &M,
        q: &Vector<N>,
        previous: &Vector<P>,
        candidate: &Vector<P>,
    ) -> Vector<P> {
        if self.bounds.is_none() && self.physical.is_none() && self.mass_matrix_margin.is_none() {
            return *candidate;
        }
        if self.is_feasible(model, q, candidate) {
            return *candidate;
        }
        let mut c = *candidate;
        for _ in 0..3 {
            if let Some(b) = &self.bounds {
                c = b.clamp(&c);
            }
            if let Some(p) = &self.physical {
                c = p.pull_inside(&c);
            }
        }
        if let Some(b) = &self.bounds {
            c = b.clamp(&c);
        }
        if self.is_feasible(model, q, &c) {
            return c;
        }
        if !self.is_feasible(model, q, previous) {
            // Nothing feasible to fall back on: the best effort is the pulled-in candidate.
            return c;
        }
        // Largest step along previous → c that stays feasible (the set is convex).
        let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
        for _ in 0..30 {
            let mid = 0.5 * (lo + hi);
            if self.is_feasible(model, q, &(previous + (c - previous) * mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        previous + (c - previous) * lo
    }

    /// The rate with the components that would leave the feasible set removed.
    pub fn project_rate<M: Manipulator<N, P>>(
        &self,
        model: &M,
        q: &Vector<N>,
        lambda: &Vector<P>,
        rate: &Vector<P>,
    ) -> Vector<P> {
        let mut r = *rate;
        // Two passes so constraints that interact are revisited.
        for _ in 0..2 {
            if let Some(p) = &self.physical {
                p.for_each_constraint(lambda, |c| remove_outward(&mut r, &c));
            }
            if let Some(c) = self.mass_matrix_constraint(model, q, lambda) {
                remove_outward(&mut r, &c);
            }
            if let Some(b) = &self.bounds {
                for i in 0..P {
                    if (lambda[i] <= b.lower[i] && r[i] < 0.0)
                        || (lambda[i] >= b.upper[i] && r[i] > 0.0)
                    {
                        r[i] = 0.0;
                    }
                }
            }
        }
        if r.iter().all(|x| x.is_finite()) {
            r
        } else {
            Vector::zeros()
        }
    }

    /// φ = λ_min(D(q;λ)) − margin and ∇φ = Ψ̃_D(q, v)ᵀ v (v the unit eigenvector), since
    /// vᵀD(q;λ)v = vᵀΨ̃_D(q,v)λ + vᵀD̃(q)v.
    fn mass_matrix_constraint<M: Manipulator<N, P>>(
        &self,
        model: &M,
        q: &Vector<N>,
        lambda: &Vector<P>,
    ) -> Option<Constraint<P>> {
        let margin = self.mass_matrix_margin?;
        let (value, v) = min_eigen(&model.mass_matrix(q, lambda));
        let gradient = model.regressor_mass_times(q, &v).transpose() * v;
        Some(Constraint {
            // NaN counts as violated.
            value: if value.is_finite() {
                value - margin
            } else {
                -1.0
            },
            gradient,
        })
    }
}

/// At an active constraint (φ ≤ 0), removes the part of the rate that decreases φ.
fn remove_outward<const P: usize>(rate: &mut Vector<P>, c: &Constraint<P>) {
    if c.value > 0.0 {
        return;
    }
    let slope = c.gradient.dot(rate);
    let norm2 = c.gradient.norm_squared();
    if slope < 0.0 && norm2 > 0.0 && norm2.is_finite() {
        *rate -= c.gradient * (slope / norm2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pseudo_inertia_round_trips_and_flags_triangle_violation() {
        // Solid box 1 kg, sides 0.2/0.3/0.4 at the origin: consistent.
        let (a, b, c) = (0.2_f64, 0.3_f64, 0.4_f64);
        let ixx = (b * b + c * c) / 12.0;
        let iyy = (a * a + c * c) / 12.0;
        let izz = (a * a + b * b) / 12.0;
        let good = [1.0, 0.0, 0.0, 0.0, ixx, 0.0, iyy, 0.0, 0.0, izz];
        let back = from_pseudo_inertia(&pseudo_inertia(&good));
        assert!(
            back.iter()
                .zip(good.iter())
                .all(|(a, b)| (a - b).abs() < 1e-15)
        );
        assert!(pseudo_inertia_min_eigen(&good).0 > 0.0);
        // Izz > Ixx + Iyy violates the triangle inequality though every entry is positive.
        let bad = [1.0, 0.0, 0.0, 0.0, 0.01, 0.0, 0.01, 0.0, 0.0, 0.03];
        assert!(pseudo_inertia_min_eigen(&bad).0 < 0.0);
        let fixed = project_pseudo_inertia(&bad, 1e-6);
        assert!(pseudo_inertia_min_eigen(&fixed).0 >= 1e-6 - 1e-12);
    }

    #[test]
    fn pseudo_inertia_gradient_matches_finite_differences() {
        let pi = [2.0, 0.1, -0.05, 0.2, 0.3, 0.01, 0.25, -0.02, 0.03, 0.2];
        let (_, grad) = pseudo_inertia_min_eigen(&pi);
        for k in 0..10 {
            let (mut up, mut down) = (pi, pi);
            up[k] += 1e-6;
            down[k] -= 1e-6;
            let fd = (pseudo_inertia_min_eigen(&up).0 - pseudo_inertia_min_eigen(&down).0) / 2e-6;
            assert!(
                (fd - grad[k]).abs() < 1e-6,
                "entry {k}: {fd} vs {}",
                grad[k]
            );
        }
    }

    #[test]
    fn roles_from_kinds() {
        let body = 3;
        let mut kinds = [ParamKind::Symbol; 17];
        kinds[0] = ParamKind::Mass { body };
        for (k, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
            kinds[1 + k] = ParamKind::FirstMoment { body, axis };
        }
        // The inertias in another order than the standard one: found by kind, not position.
        for (k, entry) in InertiaEntry::ALL.into_iter().rev().enumerate() {
            kinds[4 + k] = ParamKind::Inertia { body, entry };
        }
        kinds[10] = ParamKind::Mass { body: 5 };
        kinds[11] = ParamKind::Viscous { joint: 0 };
        kinds[12] = ParamKind::Product;
        // A lone standard mass (its body has no first moment in λ) is still a mass.
        kinds[13] = ParamKind::Mass { body: 7 };
        kinds[14] = ParamKind::ComInertia {
            body: 5,
            entry: InertiaEntry::Yy,
        };
        kinds[15] = ParamKind::ComInertia {
            body: 5,
            entry: InertiaEntry::Xz,
        };
        kinds[16] = ParamKind::Armature { joint: 1 };
        let set = PhysicalSet::from_kinds(&kinds, 1e-6);
        let r = set.roles();
        assert_eq!(
            r[0],
            ParameterRole::StandardBody {
                members: [0, 1, 2, 3, 9, 8, 7, 6, 5, 4]
            }
        );
        assert_eq!(r[5], ParameterRole::StandardMember);
        assert_eq!(r[10], ParameterRole::Positive);
        assert_eq!(r[11], ParameterRole::NonNegative);
        assert_eq!(r[12], ParameterRole::Free);
        assert_eq!(r[13], ParameterRole::Positive);
        assert_eq!(r[14], ParameterRole::Positive);
        assert_eq!(r[15], ParameterRole::Free);
        assert_eq!(r[16], ParameterRole::Positive);
    }

    /// A link with `uncertain = ["com.x", "mass"]` gives λ = [cx, m·cx, m]: m·cx is a first
    /// moment of either sign, so only m is constrained (a negative offset stays feasible).
    #[test]
    fn a_product_with_a_mass_is_free() {
        let body = 2;
        let kinds = [
            ParamKind::ComPosition {
                body,
                axis: Axis::X,
            },
            ParamKind::Product,
            ParamKind::Mass { body },
        ];
        let set = PhysicalSet::from_kinds(&kinds, 1e-6);
        assert_eq!(
            set.roles(),
            &[
                ParameterRole::Free,
                ParameterRole::Free,
                ParameterRole::Positive
            ]
        );
        // m = 2 kg with its COM 0.1 m behind the link origin.
        assert!(set.contains(&Vector::<3>::new(-0.1, -0.2, 2.0)));
    }

    #[test]
    fn dead_zone_and_saturation_hold() {
        let mut m = Modifications::<2, 2>::none();
        assert_eq!(m.adaptation_scale(0.5, true), 1.0);
        m.dead_zone = Some(DeadZone { width: 0.1 });
        assert_eq!(m.adaptation_scale(0.05, false), 0.0);
        assert!((m.adaptation_scale(0.2, false) - 0.5).abs() < 1e-15);
        m.saturation = Some(Saturation {
            limit: Vector::<2>::new(1.0, 2.0),
            hold_adaptation: true,
        });
        let limited = m.limit_torque(&Vector::<2>::new(-3.0, 1.0));
        assert!(limited.saturated);
        assert_eq!(limited.torque, Vector::<2>::new(-1.0, 1.0));
        assert_eq!(m.adaptation_scale(0.2, limited.saturated), 0.0);
        assert!(!m.limit_torque(&Vector::<2>::new(0.5, -2.0)).saturated);
    }

    #[test]
    fn switching_sigma_is_zero_inside_threshold() {
        let l = Leakage {
            sigma: 2.0,
            center: Vector::<2>::new(1.0, 1.0),
            threshold: 1.0,
        };
        assert_eq!(l.rate(&Vector::<2>::new(1.5, 1.0)), Vector::<2>::zeros());
        // ‖offset‖ = 3 ≥ 2·M0: full σ.
        assert_eq!(
            l.rate(&Vector::<2>::new(4.0, 1.0)),
            Vector::<2>::new(-6.0, 0.0)
        );
        let fixed = Leakage {
            threshold: 0.0,
            ..l
        };
        assert_eq!(
            fixed.rate(&Vector::<2>::new(1.5, 1.0)),
            Vector::<2>::new(-1.0, 0.0)
        );
    }

    #[test]
    fn box_clamp_and_relative_box() {
        let b = ParameterBox {
            lower: Vector::<2>::new(0.0, 0.0),
            upper: Vector::<2>::new(1.0, 1.0),
        };
        assert_eq!(
            b.clamp(&Vector::<2>::new(-1.0, 0.5)),
            Vector::<2>::new(0.0, 0.5)
        );
        let rel = ParameterBox::relative(&Vector::<2>::new(10.0, 0.0), 0.3, 0.1);
        assert_eq!(rel.lower, Vector::<2>::new(7.0, -0.1));
        assert_eq!(rel.upper, Vector::<2>::new(13.0, 0.1));
    }
}
