//! Validation of a built model: every number checked, axes normalized, and the model-level
//! checks that keep the mass matrix D(q) invertible. Each error names the file, the link or
//! joint and the field; a [`Warning`] flags input that is legal but probably not meant.
//!
//! # Rules
//!
//! Numbers (every origin xyz/rpy, axis, mass, inertia entry, damping, friction):
//! - NaN or ±infinity: **error**. Joint limits are the exception: they may be infinite (URDF 1.2
//!   writes an omitted limit as infinity: no bound), but NaN is an error.
//! - magnitude above [`MAX_MAGNITUDE`] (1e12, far beyond any physical robot in SI units, and
//!   small enough that products in the dynamics cannot overflow): **error**.
//!
//! Links (`<inertial>`):
//! - negative `mass`: **error**;
//! - negative diagonal `inertia` entry (ixx, iyy, izz) beyond tol (below): **error**;
//! - inertia not positive semi-definite (a principal moment below −tol): **error**, values given;
//! - principal moments violating the triangle inequality (one exceeds the sum of the other two
//!   by more than tol): **error**, values given. tol = 1e-6 × the largest |entry| + 1e-12 kg·m²,
//!   so inertias rounded to a few digits, or zero up to rounding, in real URDFs pass. On a link fixed to the world (the root and
//!   links merged into it) both are **warnings** instead: its inertia never enters the dynamics;
//! - `mass` 0 with a non-zero inertia: **warning** (physically impossible, dynamically harmless).
//!
//! Joints:
//! - moving joint with a zero `axis`: **error**; the axis is normalized (scaled by its largest
//!   component first, so tiny and huge axes normalize exactly); fixed joints get (1, 0, 0);
//! - negative `damping` or `friction`: **error**;
//! - `limit`: `lower` > `upper` on a revolute or prismatic joint: **error** (a continuous
//!   joint's position limits are ignored, as URDF says); negative `effort` or `velocity`:
//!   **error**;
//! - revolute or prismatic joint without `<limit>` (URDF requires one): **warning**.
//!
//! Model (configuration q = 0):
//! - a moving joint whose subtree (every link below it) has zero mass and, for a revolute or
//!   continuous joint, no rotational inertia about the joint axis: **error** (its row and column
//!   of D vanish: D is singular for every q);
//! - a moving joint whose subtree has zero mass but some inertia about the axis: **warning**
//!   (D is invertible, but the joint moves no mass and gravity does nothing on it);
//! - a massless moving body (no mass and no inertia in any link merged into it) carrying mass
//!   further out: **warning** (D is singular wherever the next joint's axis coincides with
//!   this one);
//! - no moving joint at all: **warning**.
//!
//! Structure (checked while the tree is built, see `tree.rs`): duplicate link or joint names,
//! empty names, unknown `parent` or `child` links, a link that is the child of two joints,
//! several roots (all named), cycles (the links on it named), a `<mimic>` naming an unknown or
//! fixed joint, a zero multiplier, a cycle of mimics: **errors**; a `<mimic>` on a fixed joint:
//! **warning** (ignored). Floating, planar, spherical or unknown joint types are rejected while
//! reading (`urdf.rs`).
//!
//! With mimic joints, the singular-D error applies to a degree of freedom: it is raised when
//! every body the degree of freedom moves (its own and its mimic joints') moves nothing.
//!
//! Everything is linear in the size of the model and iterative (no recursion).

use super::geometry::{StandardParams, origin_isometry};
use super::{Inertial, JointKind, Model, ModelError, Origin, Warning};

/// Largest accepted magnitude of any number in the URDF (SI units).
pub const MAX_MAGNITUDE: f64 = 1e12;
/// Relative tolerance of the inertia checks (positive semi-definiteness, triangle inequality).
pub const INERTIA_TOLERANCE: f64 = 1e-6;
/// Absolute floor of the inertia checks' tolerance (kg·m²): far below any physical link (a 1 g
/// bead of 1 mm radius has 4e-10), so inertias that are zero up to rounding (1e-20) pass.
pub const INERTIA_TOLERANCE_FLOOR: f64 = 1e-12;

/// An error about one field of one link or joint: "`kind` `name`: field `field`: message".
pub(crate) fn field_error(
    source: &str,
    kind: &str,
    name: &str,
    field: &str,
    message: &str,
) -> ModelError {
    let name = short(name);
    ModelError {
        source_name: source.to_string(),
        message: format!("{kind} `{name}`: field `{field}`: {message}"),
    }
}

/// A name cut to a readable length for messages (names may be megabytes long).
pub(crate) fn short(name: &str) -> String {
    const MAX_CHARS: usize = 120;
    match name.char_indices().nth(MAX_CHARS) {
        Some((cut, _)) => format!("{}…", super::printable(name.get(..cut).unwrap_or(""))),
        None => super::printable(name).into_owned(),
    }
}

/// An error about one link or joint as a whole.
pub(crate) fn item_error(source: &str, kind: &str, name: &str, message: &str) -> ModelError {
    let name = short(name);
    ModelError {
        source_name: source.to_string(),
        message: format!("{kind} `{name}`: {message}"),
    }
}

/// An error about the file as a whole.
pub(crate) fn plain_error(source: &str, message: &str) -> ModelError {
    ModelError {
        source_name: source.to_string(),
        message: message.to_string(),
    }
}

/// Checks every value, normalizes axes and appends warnings to `model.warnings`.
pub(crate) fn validate(model: &mut Model) -> Result<(), ModelError> {
    let source = model.source.clone();
    let mut warnings = Vec::new();
    for link in &model.links {
        if let Some(inertial) = &link.inertial {
            let fixed_to_world = link.body.is_none();
            check_inertial(inertial, &link.name, fixed_to_world, &source, &mut warnings)?;
        }
    }
    for joint in &mut model.joints {
        let name = joint.name.as_str();
        let e = |field: &str, msg: &str| field_error(&source, "joint", name, field, msg);
        check_origin(&joint.origin, "origin", &e)?;
        check_numbers("axis", &joint.axis, &e)?;
        check_numbers("dynamics damping", &[joint.damping], &e)?;
        check_numbers("dynamics friction", &[joint.friction], &e)?;
        if joint.damping < 0.0 {
            return Err(e(
                "dynamics damping",
                &format!("negative damping {}", joint.damping),
            ));
        }
        if joint.friction < 0.0 {
            return Err(e(
                "dynamics friction",
                &format!("negative friction {}", joint.friction),
            ));
        }
        if let Some(limit) = &joint.limit {
            for (field, v) in [
                ("limit lower", limit.lower),
                ("limit upper", limit.upper),
                ("limit effort", limit.effort),
                ("limit velocity", limit.velocity),
            ] {
                if v.is_nan() {
                    return Err(e(field, "not a number (NaN)"));
                }
            }
            let positional = matches!(joint.kind, JointKind::Revolute | JointKind::Prismatic);
            if positional && limit.lower > limit.upper {
                return Err(e(
                    "limit",
                    &format!(
                        "lower limit {} is above upper limit {}",
                        limit.lower, limit.upper
                    ),
                ));
            }
            if limit.effort < 0.0 {
                return Err(e(
                    "limit effort",
                    &format!("negative effort {}", limit.effort),
                ));
            }
            if limit.velocity < 0.0 {
                return Err(e(
                    "limit velocity",
                    &format!("negative velocity {}", limit.velocity),
                ));
            }
        } else if matches!(joint.kind, JointKind::Revolute | JointKind::Prismatic) {
            warnings.push(Warning {
                message: format!(
                    "joint `{name}`: field `limit`: a {} joint has no <limit> (URDF requires \
                     one); treated as unbounded",
                    kind_name(joint.kind)
                ),
            });
        }
        if joint.kind.is_moving() {
            joint.axis = normalized(joint.axis).ok_or_else(|| {
                e(
                    "axis",
                    &format!(
                        "zero axis ({} {} {}): a moving joint needs a direction",
                        joint.axis[0], joint.axis[1], joint.axis[2]
                    ),
                )
            })?;
        } else {
            joint.axis = [1.0, 0.0, 0.0];
        }
    }
    check_mass_distribution(model, &mut warnings)?;
    if model.dofs.is_empty() {
        warnings.push(Warning {
            message: "the model has no moving joint (no degree of freedom)".to_string(),
        });
    }
    model.warnings.extend(warnings);
    Ok(())
}

pub(crate) fn kind_name(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Fixed => "fixed",
        JointKind::Revolute => "revolute",
        JointKind::Continuous => "continuous",
        JointKind::Prismatic => "prismatic",
    }
}

fn check_numbers(
    field: &str,
    values: &[f64],
    e: &dyn Fn(&str, &str) -> ModelError,
) -> Result<(), ModelError> {
    for &v in values {
        if !v.is_finite() {
            return Err(e(field, &format!("non-finite value {v}")));
        }
        if v.abs() > MAX_MAGNITUDE {
            return Err(e(
                field,
                &format!("value {v:e} exceeds the accepted magnitude {MAX_MAGNITUDE:e}"),
            ));
        }
    }
    Ok(())
}

fn check_origin(
    origin: &Origin,
    field: &str,
    e: &dyn Fn(&str, &str) -> ModelError,
) -> Result<(), ModelError> {
    check_numbers(&format!("{field} xyz"), &origin.xyz, e)?;
    check_numbers(&format!("{field} rpy"), &origin.rpy, e)
}

fn check_inertial(
    i: &Inertial,
    link: &str,
    fixed_to_world: bool,
    source: &str,
    warnings: &mut Vec<Warning>,
) -> Result<(), ModelError> {
    let e = |field: &str, msg: &str| field_error(source, "link", link, field, msg);
    check_origin(&i.origin, "inertial origin", &e)?;
    check_numbers("inertial mass", &[i.mass], &e)?;
    for (field, v) in [
        ("ixx", i.ixx),
        ("ixy", i.ixy),
        ("ixz", i.ixz),
        ("iyy", i.iyy),
        ("iyz", i.iyz),
        ("izz", i.izz),
    ] {
        check_numbers(&format!("inertial inertia {field}"), &[v], &e)?;
    }
    if i.mass < 0.0 {
        return Err(e("inertial mass", &format!("negative mass {}", i.mass)));
    }
    let scale = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz]
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = INERTIA_TOLERANCE * scale + INERTIA_TOLERANCE_FLOOR;
    for (field, v) in [("ixx", i.ixx), ("iyy", i.iyy), ("izz", i.izz)] {
        if v < -tol {
            return Err(e(
                &format!("inertial inertia {field}"),
                &format!("negative diagonal inertia {v}"),
            ));
        }
    }
    let [a, b, c] = symmetric_eigenvalues([i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz]);
    let mut problem = None;
    if a < -tol {
        problem = Some(format!(
            "not positive semi-definite: principal moments {a:.6e}, {b:.6e}, {c:.6e} \
             (ixx {} ixy {} ixz {} iyy {} iyz {} izz {})",
            i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz
        ));
    } else if c > a + b + tol {
        // a ≤ b ≤ c: the triangle inequality can only fail for the largest.
        problem = Some(format!(
            "principal moments {a:.6e}, {b:.6e}, {c:.6e} violate the triangle inequality \
             ({c:.6e} > {a:.6e} + {b:.6e}): no rigid body has this inertia"
        ));
    }
    match problem {
        // A link fixed to the world never moves, so its inertia cannot enter the dynamics:
        // real URDFs often carry placeholder inertias there, which are not worth rejecting.
        Some(message) if fixed_to_world => warnings.push(Warning {
            message: format!(
                "link `{link}`: field `inertial inertia`: {message}; ignored, because the link \
                 is fixed to the world (on a floating base only the merged base body is \
                 checked)"
            ),
        }),
        Some(message) => return Err(e("inertial inertia", &message)),
        None => {}
    }
    if i.mass == 0.0 && scale > 0.0 {
        warnings.push(Warning {
            message: format!(
                "link `{link}`: field `inertial mass`: mass is 0 but the inertia is not zero"
            ),
        });
    }
    Ok(())
}

/// The check a floating base adds. The links fixed to the root move with it as one body, the
/// base, so that body (not each link: URDFs often carry placeholder inertias on dummy root links,
/// which stay warnings) must be physical and, more, have mass and a positive definite rotational
/// inertia about its centre of mass: else a joint at the root turning or sliding one way while
/// the base moves the other way moves nothing (D singular), and a robot without joints has no
/// inertia along some motion.
pub fn check_floating_base(model: &Model) -> Result<(), ModelError> {
    let base = model.root_params();
    let root = model.links.first().map_or("", |l| l.name.as_str());
    let problem = if base.mass > 0.0 {
        let c = base.first_moment / base.mass;
        let s = super::geometry::skew(&c);
        // Symmetric by construction; the eigenvalue routine reads the upper triangle.
        let i = base.inertia + s * s * base.mass;
        let [a, b, c] = symmetric_eigenvalues([
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 2)],
        ]);
        let tol = INERTIA_TOLERANCE * i.amax() + INERTIA_TOLERANCE_FLOOR;
        if a <= tol {
            Some(format!(
                "its rotational inertia about its centre of mass is not positive definite \
                 (principal moments {a:.6e}, {b:.6e}, {c:.6e})"
            ))
        } else if c > a + b + tol {
            Some(format!(
                "its principal moments {a:.6e}, {b:.6e}, {c:.6e} violate the triangle inequality"
            ))
        } else {
            None
        }
    } else {
        Some(format!("it has mass {:e}", base.mass))
    };
    match problem {
        Some(problem) => Err(plain_error(
            &model.source,
            &format!(
                "a floating base needs mass and a positive definite rotational inertia in link \
                 `{}` and the links fixed to it (the base body), else D is singular; {problem}",
                short(root)
            ),
        )),
        None => Ok(()),
    }
}

/// Eigenvalues, ascending, of the symmetric matrix [[d0, o0, o1], [o0, d1, o2], [o1, o2, d2]]
/// given as [d0, d1, d2, o0, o1, o2]; closed form (no iteration), finite for finite input.
pub(crate) fn symmetric_eigenvalues(m: [f64; 6]) -> [f64; 3] {
    let [a11, a22, a33, a12, a13, a23] = m;
    let p1 = a12 * a12 + a13 * a13 + a23 * a23;
    let mut out = if p1 == 0.0 {
        [a11, a22, a33]
    } else {
        let q = (a11 + a22 + a33) / 3.0;
        let p2 = (a11 - q).powi(2) + (a22 - q).powi(2) + (a33 - q).powi(2) + 2.0 * p1;
        let p = (p2 / 6.0).sqrt();
        let (b11, b22, b33) = ((a11 - q) / p, (a22 - q) / p, (a33 - q) / p);
        let (b12, b13, b23) = (a12 / p, a13 / p, a23 / p);
        let det = b11 * (b22 * b33 - b23 * b23) - b12 * (b12 * b33 - b23 * b13)
            + b13 * (b12 * b23 - b22 * b13);
        let r = (det / 2.0).clamp(-1.0, 1.0);
        let phi = r.acos() / 3.0;
        let e1 = q + 2.0 * p * phi.cos();
        let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
        [e3, 3.0 * q - e1 - e3, e1]
    };
    out.sort_by(f64::total_cmp);
    out
}

/// The unit vector along `v`, or `None` for a zero (or non-finite) vector.
fn normalized(v: [f64; 3]) -> Option<[f64; 3]> {
    let scale = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let s = v.map(|x| x / scale);
    let norm = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Some(s.map(|x| x / norm))
}

/// The singular-D error and the massless-subtree and massless-body warnings (at q = 0).
fn check_mass_distribution(model: &Model, warnings: &mut Vec<Warning>) -> Result<(), ModelError> {
    let n = model.links.len();
    // Subtree parameters of each link about its own frame; links are in pre-order, so walking
    // backwards sees every child before its parent.
    let mut subtree: Vec<StandardParams> = model
        .links
        .iter()
        .map(|l| {
            l.inertial
                .as_ref()
                .map(StandardParams::from_inertial)
                .unwrap_or_default()
        })
        .collect();
    for index in (0..n).rev() {
        let Some(link) = model.links.get(index) else {
            continue;
        };
        let Some(j) = link.parent_joint else {
            continue;
        };
        let Some(joint) = model.joints.get(j) else {
            continue;
        };
        let Some(own) = subtree.get(index).copied() else {
            continue;
        };
        let moved = own.transformed(&origin_isometry(&joint.origin));
        if let Some(parent) = subtree.get_mut(joint.parent) {
            *parent = parent.add(&moved);
        }
    }

    // Whether each body has any mass or inertia of its own (merged links included).
    let mut body_massive = vec![false; model.bodies.len()];
    for link in &model.links {
        if let (Some(body), Some(i)) = (link.body, &link.inertial) {
            let any = [i.mass, i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz]
                .iter()
                .any(|v| *v != 0.0);
            if any && let Some(slot) = body_massive.get_mut(body) {
                *slot = true;
            }
        }
    }

    // Whether each body's subtree moves nothing under its joint (its row and column of the
    // bodies' mass matrix vanish). A degree of freedom is singular only when every body it moves
    // (its own and its mimic joints') is.
    let moves_nothing: Vec<bool> = model
        .bodies
        .iter()
        .map(|&j| {
            let (Some(joint), Some(sub)) = (
                model.joints.get(j),
                model.joints.get(j).and_then(|jt| subtree.get(jt.child)),
            ) else {
                return false;
            };
            let k = nalgebra::Vector3::from(joint.axis);
            let about_axis = (k.transpose() * sub.inertia * k).x;
            let trace = sub.inertia.trace().abs();
            let rotational = matches!(joint.kind, JointKind::Revolute | JointKind::Continuous);
            sub.mass == 0.0 && (!rotational || about_axis <= 1e-9 * trace)
        })
        .collect();
    let mut dof_moves_something = vec![false; model.dofs.len()];
    for (b, coupling) in model.coupling.iter().enumerate() {
        if !moves_nothing.get(b).copied().unwrap_or(true)
            && let Some(slot) = dof_moves_something.get_mut(coupling.dof)
        {
            *slot = true;
        }
    }

    for (b, &j) in model.bodies.iter().enumerate() {
        let Some(joint) = model.joints.get(j) else {
            continue;
        };
        let Some(sub) = subtree.get(joint.child) else {
            continue;
        };
        let name = &joint.name;
        let child_name = model
            .links
            .get(joint.child)
            .map_or("?", |l| l.name.as_str());
        let rotational = matches!(joint.kind, JointKind::Revolute | JointKind::Continuous);
        if moves_nothing.get(b).copied().unwrap_or(false) {
            let what = if rotational {
                "no mass and no rotational inertia about the joint axis"
            } else {
                "no mass"
            };
            let coupled = model
                .coupling
                .get(b)
                .and_then(|c| dof_moves_something.get(c.dof))
                .copied()
                .unwrap_or(false);
            if coupled {
                // Its degree of freedom moves mass through another body of the same mimic group.
                warnings.push(Warning {
                    message: format!(
                        "joint `{name}`: field `child`: the {} joint moves {what} (every link \
                         from `{child_name}` outwards is massless); its mimic group moves mass \
                         elsewhere",
                        kind_name(joint.kind)
                    ),
                });
                continue;
            }
            return Err(field_error(
                &model.source,
                "joint",
                name,
                "child",
                &format!(
                    "the {} joint moves {what} (every link from `{child_name}` outwards is \
                     massless): the mass matrix would be singular; give a link below it an \
                     <inertial>, or make the joint fixed",
                    kind_name(joint.kind),
                ),
            ));
        }
        if sub.mass == 0.0 {
            warnings.push(Warning {
                message: format!(
                    "joint `{name}`: field `child`: the joint moves no mass, only rotational \
                     inertia (every link outwards is massless)"
                ),
            });
        } else if !body_massive.get(b).copied().unwrap_or(true) {
            warnings.push(Warning {
                message: format!(
                    "joint `{name}`: field `child`: its body (link `{child_name}`) is massless \
                     but carries mass further out; the mass matrix is singular wherever the \
                     next joint's axis lines up with this one"
                ),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_diagonal_and_rotated() {
        assert_eq!(
            symmetric_eigenvalues([3.0, 1.0, 2.0, 0.0, 0.0, 0.0]),
            [1.0, 2.0, 3.0]
        );
        // [[2,1,0],[1,2,0],[0,0,5]] has eigenvalues 1, 3, 5.
        let e = symmetric_eigenvalues([2.0, 2.0, 5.0, 1.0, 0.0, 0.0]);
        for (got, want) in e.iter().zip([1.0, 3.0, 5.0]) {
            assert!((got - want).abs() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn normalize_tiny_and_huge() {
        let t = normalized([1e-300, 1e-300, 0.0]).unwrap();
        assert!((t[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        let h = normalized([0.0, 1e300, 1e300]).unwrap();
        assert!((h[2] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15);
        assert!(normalized([0.0, 0.0, 0.0]).is_none());
    }
}
