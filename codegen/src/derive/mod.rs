//! Symbolic derivation: the model as polynomials in the symbols, then Newton–Euler recursions,
//! kinematics and Christoffel symbols over it.

pub mod alg;
pub mod base;
pub mod christoffel;
pub mod coupling;
pub mod crba;
pub mod derivatives;
pub mod floating;
pub mod functions;
pub mod gravity;
pub mod kinematics;
#[cfg(test)]
mod reverse;
pub mod rnea;
pub mod spatial;
pub mod tree;

pub use base::{APPROXIMATE_LIMIT, BaseParameters, Report, base_parameters, derive_model, reduce};
pub use functions::{
    CompiledFunction, Derived, Function, FunctionId, Inputs, derive, nominal_op_counts,
};

#[cfg(test)]
mod tests;

use crate::expr::{Graph, NumPoly, Poly};
use crate::model::{Coupling, JointKind, Model};
use crate::spec::{Angle, Error, InertialPoly, JointValues, LinkInertia, Spec, rpy_poly};
use spatial::IDENTITY;

pub type M3 = [[f64; 3]; 3];

/// A frame rigidly attached to a moving body (or to the base when `body` is `None`).
#[derive(Clone, Debug)]
pub struct Frame {
    pub body: Option<usize>,
    /// Rotation of the frame in the body frame.
    pub r: M3,
    /// Origin of the frame in the body frame.
    pub p: [Poly; 3],
}

/// One moving joint (a degree of freedom or a mimic joint) and the fixed transform from its
/// parent body to its joint frame.
#[derive(Clone, Debug)]
pub struct Dof {
    pub name: String,
    pub prismatic: bool,
    /// Unit axis in the joint (= body) frame.
    pub axis: [f64; 3],
    /// Parent body; `None` for the base.
    pub parent: Option<usize>,
    /// Joint frame at q = 0 in the parent body frame (at the nominal angles).
    pub r: M3,
    /// The same rotation as polynomials when an origin angle is bound to symbols.
    pub r_poly: Option<[[Poly; 3]; 3]>,
    pub p: [Poly; 3],
    pub viscous: Poly,
    pub coulomb: Poly,
    pub armature: Poly,
    /// This joint's position in terms of the degrees of freedom (identity for a degree of
    /// freedom; a mimic joint has no friction or armature of its own).
    pub coupling: Coupling,
}

/// The robot as the recursions see it: every value a polynomial in the symbols.
#[derive(Clone, Debug)]
pub struct SymModel {
    /// Every moving joint, one per body, in depth-first order (mimic joints included).
    pub dofs: Vec<Dof>,
    /// The body index of each degree of freedom's own joint: the inputs q, q̇, τ are in this order.
    pub coordinates: Vec<usize>,
    /// Standard parameters [m, m·c, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] of each body about its frame.
    pub bodies: Vec<[Poly; 10]>,
    pub tip: Frame,
    pub gravity: [f64; 3],
    /// Whether a joint placement between bodies depends on a symbol.
    pub symbolic_geometry: bool,
    /// A floating base (`base = "floating"`): the root link and the links fixed to it are one
    /// free body, `base_body`, on a free-flyer joint (see `floating.rs`).
    pub floating: bool,
    /// The base body's standard parameters about the root frame (zero on a fixed base, where
    /// nothing fixed to the root moves).
    pub base_body: [Poly; 10],
}

fn num(g: &mut Graph, p: &NumPoly) -> Poly {
    p.to_poly(g)
}

/// Σₖ m[i][k]·v[k] for a numeric matrix and polynomial vector.
fn mat_poly(g: &mut Graph, m: &M3, v: &[Poly; 3]) -> [Poly; 3] {
    std::array::from_fn(|i| {
        let mut acc = Poly::zero();
        for (k, vk) in v.iter().enumerate() {
            let c = g.constant(m[i][k]);
            let term = vk.scale(c, g);
            acc = acc.add(&term, g);
        }
        acc
    })
}

fn mat_mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(a: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

fn add3(g: &mut Graph, a: &[Poly; 3], b: &[Poly; 3]) -> [Poly; 3] {
    std::array::from_fn(|i| a[i].add(&b[i], g))
}

fn compose(g: &mut Graph, f: &Frame, r: &M3, p: &[Poly; 3]) -> Frame {
    let rotated = mat_poly(g, &f.r, p);
    Frame {
        body: f.body,
        r: mat_mul(&f.r, r),
        p: add3(g, &rotated, &f.p),
    }
}

fn inverse(g: &mut Graph, f: &Frame) -> Frame {
    let rt = transpose(&f.r);
    let back = mat_poly(g, &rt, &f.p);
    Frame {
        body: f.body,
        r: rt,
        p: back.map(|x| x.neg(g)),
    }
}

/// Symmetric 3×3 from [xx, xy, yy, xz, yz, zz] order of standard parameters 4..10.
fn sym_from_standard(s: &[Poly; 10]) -> [[Poly; 3]; 3] {
    [
        [s[4].clone(), s[5].clone(), s[7].clone()],
        [s[5].clone(), s[6].clone(), s[8].clone()],
        [s[7].clone(), s[8].clone(), s[9].clone()],
    ]
}

/// R·I·Rᵀ for numeric R.
fn rotate_inertia(g: &mut Graph, r: &M3, i: &[[Poly; 3]; 3]) -> [[Poly; 3]; 3] {
    std::array::from_fn(|a| {
        std::array::from_fn(|b| {
            let mut acc = Poly::zero();
            for k in 0..3 {
                for l in 0..3 {
                    let c = r[a][k] * r[b][l];
                    if c != 0.0 {
                        let cn = g.constant(c);
                        let term = i[k][l].scale(cn, g);
                        acc = acc.add(&term, g);
                    }
                }
            }
            acc
        })
    })
}

fn pack(m: Poly, h: [Poly; 3], i: [[Poly; 3]; 3]) -> [Poly; 10] {
    let [h0, h1, h2] = h;
    [
        m,
        h0,
        h1,
        h2,
        i[0][0].clone(),
        i[0][1].clone(),
        i[1][1].clone(),
        i[0][2].clone(),
        i[1][2].clone(),
        i[2][2].clone(),
    ]
}

fn standard_of_urdf(g: &mut Graph, ip: &InertialPoly) -> [Poly; 10] {
    let m = num(g, &ip.mass);
    let c: [Poly; 3] = std::array::from_fn(|k| num(g, &ip.com[k]));
    let e: Vec<Poly> = ip.inertia.iter().map(|x| num(g, x)).collect();
    // ixx, ixy, ixz, iyy, iyz, izz
    let local = [
        [e[0].clone(), e[1].clone(), e[2].clone()],
        [e[1].clone(), e[3].clone(), e[4].clone()],
        [e[2].clone(), e[4].clone(), e[5].clone()],
    ];
    let rotated = rotate_inertia(g, &exact_rpy(ip.rpy), &local);
    let h: [Poly; 3] = std::array::from_fn(|k| m.mul(&c[k], g));
    let mut cc = Poly::zero();
    for ck in &c {
        let sq = ck.mul(ck, g);
        cc = cc.add(&sq, g);
    }
    let io: [[Poly; 3]; 3] = std::array::from_fn(|a| {
        std::array::from_fn(|b| {
            let mut shift = if a == b { cc.clone() } else { Poly::zero() };
            let cab = c[a].mul(&c[b], g).neg(g);
            shift = shift.add(&cab, g);
            let shift = shift.mul(&m, g);
            rotated[a][b].add(&shift, g)
        })
    });
    pack(m, h, io)
}

/// Standard parameters moved into a frame where the original frame sits at (r, p).
fn transform_standard(g: &mut Graph, s: &[Poly; 10], r: &M3, p: &[Poly; 3]) -> [Poly; 10] {
    let m = s[0].clone();
    let y = mat_poly(g, r, &[s[1].clone(), s[2].clone(), s[3].clone()]);
    let h: [Poly; 3] = std::array::from_fn(|k| {
        let mp = m.mul(&p[k], g);
        y[k].add(&mp, g)
    });
    let rotated = rotate_inertia(g, r, &sym_from_standard(s));
    let mut pp = Poly::zero();
    let mut py = Poly::zero();
    for k in 0..3 {
        let a = p[k].mul(&p[k], g);
        pp = pp.add(&a, g);
        let b = p[k].mul(&y[k], g);
        py = py.add(&b, g);
    }
    let mpp = m.mul(&pp, g);
    let two = g.constant(2.0);
    let two_py = py.scale(two, g);
    let diagonal = mpp.add(&two_py, g);
    let io: [[Poly; 3]; 3] = std::array::from_fn(|a| {
        std::array::from_fn(|b| {
            let mut v = rotated[a][b].clone();
            if a == b {
                v = v.add(&diagonal, g);
            }
            let mpab = m.mul(&p[a], g).mul(&p[b], g);
            let yp = y[a].mul(&p[b], g);
            let py_ = p[a].mul(&y[b], g);
            let off = mpab.add(&yp, g).add(&py_, g).neg(g);
            v.add(&off, g)
        })
    });
    pack(m, h, io)
}

/// Rotation entries this close to 0 or ±1 are a quarter turn written to finite precision
/// (cos(π/2) evaluates to 6.1e-17; URDFs often write π/2 as 1.57079632679, whose cosine is
/// 4.9e-12). They become exact so that they fold away downstream; no output moves by more than
/// about this much, relative, far below the 1e-9 agreement required with the oracle.
const SNAP: f64 = 1e-10;

fn snap(x: f64) -> f64 {
    if x.abs() < SNAP {
        0.0
    } else if (x.abs() - 1.0).abs() < SNAP {
        x.signum()
    } else {
        x
    }
}

/// The unit joint axis with the rounding of quarter turns removed: URDFs exported from a
/// rotated frame write (0, -1, 0) as `0 -1 6.12323e-17`, and kept literally that component makes
/// a parameter that never enters look identifiable at the 1e-17 level (icub: a base parameter
/// with the coefficient 1.6e16). Components below `SNAP` become 0 and the rest is renormalized.
fn exact_axis(axis: [f64; 3]) -> [f64; 3] {
    let snapped = axis.map(|x| if x.abs() < SNAP { 0.0 } else { x });
    let norm = snapped.iter().map(|x| x * x).sum::<f64>().sqrt();
    if norm > 0.0 && snapped != axis {
        snapped.map(|x| x / norm)
    } else {
        axis
    }
}

/// The URDF rpy rotation with the rounding of quarter turns removed.
fn exact_rpy(rpy: [f64; 3]) -> M3 {
    crate::model::geometry::rotation_rpy_rows(rpy).map(|row| row.map(snap))
}

/// `prefix`·Rz·Ry·Rx as polynomials when a joint origin angle is bound through its sine and
/// cosine (the numeric angles snapped like `exact_rpy`); `None` when every angle is numeric.
fn symbolic_rotation(g: &mut Graph, prefix: &M3, values: &JointValues) -> Option<[[Poly; 3]; 3]> {
    if values.rpy_sin_cos.iter().all(Option::is_none) {
        return None;
    }
    let angles: [Angle; 3] = std::array::from_fn(|k| match &values.rpy_sin_cos[k] {
        Some((s, c)) => Angle::SinCos(s.clone(), c.clone()),
        None => {
            let (s, c) = values.rpy[k].sin_cos();
            Angle::SinCos(NumPoly::constant(snap(s)), NumPoly::constant(snap(c)))
        }
    });
    let local = rpy_poly(&angles);
    Some(std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            (0..3)
                .fold(NumPoly::default(), |acc, k| {
                    acc.add(&local[k][j].scale(prefix[i][k]))
                })
                .to_poly(g)
        })
    }))
}

fn origin_frame(g: &mut Graph, xyz: &[NumPoly; 3], rpy: [f64; 3]) -> (M3, [Poly; 3]) {
    (exact_rpy(rpy), std::array::from_fn(|k| num(g, &xyz[k])))
}

fn has_symbol(p: &[Poly; 3]) -> bool {
    p.iter().any(|x| x.terms.keys().any(|m| !m.is_empty()))
}

/// The generated code reads a revolute mimic joint's sin and cos from its leader's (see
/// `coupling::sin_cos`): that needs a revolute leader and a multiplier of ±1.
fn check_mimic(
    model: &Model,
    joint: &crate::model::Joint,
    mimic: &crate::model::Mimic,
    coupling: &Coupling,
    prismatic: bool,
) -> Result<(), Error> {
    if prismatic {
        return Ok(());
    }
    let leader = model.joints[model.dofs[coupling.dof]].kind;
    if leader == JointKind::Prismatic || coupling.multiplier.abs() != 1.0 {
        let leader_name = &model.joints[mimic.joint].name;
        return Err(Error::new(format!(
            "{}: joint {:?}: field `mimic`: a revolute mimic joint needs a revolute leader and \
             a multiplier of 1 or -1 in generated code (sin(a·q) is no polynomial in sin q and \
             cos q otherwise); it mimics {leader_name:?} with multiplier {} (composed along the \
             chain); `dynreg eval` evaluates it",
            model.source, joint.name, coupling.multiplier
        )));
    }
    Ok(())
}

impl SymModel {
    /// Number of degrees of freedom n (the length of q, q̇, τ).
    pub fn n(&self) -> usize {
        self.coordinates.len()
    }

    /// The index of degree of freedom `dof`'s position in the q input: on a floating base the
    /// joints follow the base's 7 entries (position, quaternion), so every variable is named by
    /// its place in the generated function's argument.
    pub fn q_index(&self, dof: usize) -> u16 {
        spatial::dof_u16(dof + if self.floating { 7 } else { 0 })
    }

    /// The index of degree of freedom `dof`'s rate in the velocity and acceleration inputs (after
    /// the base's 6 on a floating base).
    pub fn v_index(&self, dof: usize) -> u16 {
        spatial::dof_u16(dof + if self.floating { 6 } else { 0 })
    }

    /// Builds the symbolic model; fails when the tree and the spec disagree.
    pub fn new(model: &Model, spec: &Spec, g: &mut Graph) -> Result<SymModel, Error> {
        let n_links = model.links.len();
        let zero3 = || [Poly::zero(), Poly::zero(), Poly::zero()];
        let mut frames: Vec<Option<Frame>> = vec![None; n_links];
        frames[0] = Some(Frame {
            body: None,
            r: IDENTITY,
            p: zero3(),
        });
        let mut dofs: Vec<Option<Dof>> = vec![None; model.bodies.len()];
        // Joints are in depth-first order, so a parent's frame is known before its children.
        for (ji, joint) in model.joints.iter().enumerate() {
            let values = &spec.joints[ji];
            let parent = frames[joint.parent].clone().ok_or_else(|| {
                Error::new(format!(
                    "{}: joint {:?}: parent link is not reached from the root",
                    model.source, joint.name
                ))
            })?;
            let (r, p) = origin_frame(g, &values.xyz, values.rpy);
            let at_joint = compose(g, &parent, &r, &p);
            match joint.body {
                None if values.rpy_sin_cos.iter().any(Option::is_some) => {
                    return Err(Error::new(format!(
                        "{}: fixed joint {:?}: its origin angles must be numeric",
                        model.source, joint.name
                    )));
                }
                None => frames[joint.child] = Some(at_joint),
                Some(d) => {
                    // `prefix` rotates the joint's own origin rotation into the parent body.
                    let (relative, prefix) = if at_joint.body.is_none() && spec.base != 0 {
                        let base = frames[spec.base]
                            .clone()
                            .ok_or_else(|| Error::new("base link is not reached from the root"))?;
                        let inv = inverse(g, &base);
                        let prefix = mat_mul(&inv.r, &parent.r);
                        (compose(g, &inv, &at_joint.r, &at_joint.p), prefix)
                    } else {
                        (at_joint, parent.r)
                    };
                    let r_poly = symbolic_rotation(g, &prefix, values);
                    let axis = exact_axis(joint.axis);
                    let coupling = model.coupling.get(d).copied().unwrap_or(Coupling {
                        dof: d,
                        multiplier: 1.0,
                        offset: 0.0,
                    });
                    let prismatic = joint.kind == JointKind::Prismatic;
                    if let Some(m) = joint.mimic {
                        check_mimic(model, joint, &m, &coupling, prismatic)?;
                    }
                    let own = |p: &NumPoly, g: &mut Graph| {
                        if joint.mimic.is_some() {
                            Poly::zero()
                        } else {
                            num(g, p)
                        }
                    };
                    dofs[d] = Some(Dof {
                        name: joint.name.clone(),
                        prismatic,
                        axis,
                        parent: relative.body,
                        r: relative.r,
                        r_poly,
                        p: relative.p,
                        viscous: own(&values.viscous, g),
                        coulomb: own(&values.coulomb, g),
                        armature: own(&values.armature, g),
                        coupling,
                    });
                    frames[joint.child] = Some(Frame {
                        body: Some(d),
                        r: IDENTITY,
                        p: zero3(),
                    });
                }
            }
        }
        let frames: Vec<Frame> = frames
            .into_iter()
            .enumerate()
            .map(|(i, f)| {
                f.ok_or_else(|| {
                    Error::new(format!(
                        "{}: link {:?} is not reached from the root",
                        model.source, model.links[i].name
                    ))
                })
            })
            .collect::<Result<_, _>>()?;
        let dofs: Vec<Dof> = dofs
            .into_iter()
            .map(|d| d.ok_or_else(|| Error::new("a moving body has no joint")))
            .collect::<Result<_, _>>()?;
        let coordinates: Vec<usize> = model
            .dofs
            .iter()
            .map(|&j| {
                model.joints[j]
                    .body
                    .ok_or_else(|| Error::new("a degree of freedom has no body"))
            })
            .collect::<Result<_, _>>()?;
        // Only the joint placements enter the recursions as kinematics; symbols elsewhere (body
        // inertia, the tip) keep the dynamics linear in the entries of λ.
        let symbolic_geometry = dofs.iter().any(|d| has_symbol(&d.p) || d.r_poly.is_some());

        let zero10 = || std::array::from_fn::<Poly, 10, _>(|_| Poly::zero());
        let mut bodies: Vec<[Poly; 10]> = (0..dofs.len()).map(|_| zero10()).collect();
        let mut base_body = zero10();
        let floating = spec.floating_base;
        let mut add_to_body = |g: &mut Graph, frame: &Frame, local: &[Poly; 10]| {
            // On a fixed base what is fixed to the root never moves; on a floating one it is the
            // base body (frames of links fixed to the root are in the root frame: spec.base = 0).
            let target = match frame.body {
                Some(b) => &mut bodies[b],
                None if floating => &mut base_body,
                None => return,
            };
            let moved = transform_standard(g, local, &frame.r, &frame.p);
            for k in 0..10 {
                target[k] = target[k].add(&moved[k], g);
            }
        };
        for (li, inertia) in spec.links.iter().enumerate() {
            let local = match inertia {
                LinkInertia::Massless => continue,
                LinkInertia::Urdf(ip) => standard_of_urdf(g, ip),
                LinkInertia::Standard(s) => std::array::from_fn(|k| num(g, &s[k])),
            };
            add_to_body(g, &frames[li], &local);
        }
        for payload in &spec.payloads {
            let (r, p) = origin_frame(g, &payload.xyz, payload.rpy);
            let frame = compose(g, &frames[payload.link], &r, &p);
            let local = standard_of_urdf(g, &payload.inertial);
            add_to_body(g, &frame, &local);
        }

        let mut tip = frames[spec.tip].clone();
        if tip.body.is_none() && spec.base != 0 {
            let inv = inverse(g, &frames[spec.base]);
            tip = compose(g, &inv, &tip.r, &tip.p);
        }
        Ok(SymModel {
            dofs,
            coordinates,
            bodies,
            tip,
            gravity: spec.gravity,
            symbolic_geometry,
            floating,
            base_body,
        })
    }
}
