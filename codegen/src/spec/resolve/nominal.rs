//! The checks at the nominal symbol values: every value the spec gives is physical.

use super::{Resolver, inertial_poly};
use crate::spec::{Error, InertialPoly, JointValues, LinkInertia, Payload};

/// Why a symmetric inertia about the COM is not physical, if it is not: a negative principal
/// moment or one larger than the sum of the other two.
fn inertia_problem(i: [f64; 6]) -> Option<String> {
    let m = nalgebra::Matrix3::new(i[0], i[1], i[2], i[1], i[3], i[4], i[2], i[4], i[5]);
    let moments = m.symmetric_eigenvalues();
    let scale = moments.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let tol = 1e-9 * scale;
    let (a, b, c) = (moments[0], moments[1], moments[2]);
    if a < -tol || b < -tol || c < -tol {
        Some(format!(
            "principal moments {a}, {b}, {c} include a negative one"
        ))
    } else if a + b < c - tol || b + c < a - tol || a + c < b - tol {
        Some(format!(
            "principal moments {a}, {b}, {c} violate the triangle inequality"
        ))
    } else {
        None
    }
}

/// The values the spec gives at the nominal symbols are physical: finite, masses, friction and
/// armature not negative, payload inertias valid.
pub(super) fn check_nominal(
    r: &Resolver<'_>,
    links: &[LinkInertia],
    joints: &[JointValues],
    payloads: &[Payload],
    gravity: &Option<[f64; 3]>,
) -> Result<(), Error> {
    if let Some(bad) = r.symbols.iter().find(|s| !s.nominal.is_finite()) {
        return Err(r.err(format!(
            "symbol {:?}: nominal value {} is not a finite number",
            bad.name, bad.nominal
        )));
    }
    if gravity.is_some_and(|g| g.iter().any(|x| !x.is_finite())) {
        return Err(r.err("field `gravity`: not a finite vector"));
    }
    let nominal: Vec<f64> = r.symbols.iter().map(|s| s.nominal).collect();
    let check_inertial = |what: String, i: &InertialPoly, check_inertia: bool| {
        let values: Vec<f64> = std::iter::once(&i.mass)
            .chain(&i.com)
            .chain(&i.inertia)
            .map(|p| p.eval(&nominal))
            .chain(i.rpy)
            .collect();
        if values.iter().any(|x| !x.is_finite()) {
            return Err(r.err(format!("{what}: a value is not a finite number")));
        }
        if values[0] < 0.0 {
            return Err(r.err(format!(
                "{what}: field \"mass\" is {} at the nominal values; a mass cannot be negative",
                values[0]
            )));
        }
        let inertia = [
            values[4], values[5], values[6], values[7], values[8], values[9],
        ];
        if check_inertia && let Some(problem) = inertia_problem(inertia) {
            return Err(r.err(format!(
                "{what}: the inertia about the COM at the nominal values is not physical: {problem}"
            )));
        }
        Ok(())
    };
    for (link, inertia) in r.model.links.iter().zip(links) {
        let LinkInertia::Urdf(i) = inertia else {
            continue;
        };
        // The URDF's own values are validated by the model layer; check what the spec changed.
        let urdf = inertial_poly(link.inertial.as_ref());
        if *i != urdf {
            check_inertial(format!("link {:?}", link.name), i, true)?;
        }
    }
    for p in payloads {
        check_inertial(format!("[[payload]] {:?}", p.name), &p.inertial, true)?;
        let placement: Vec<f64> = p
            .xyz
            .iter()
            .map(|x| x.eval(&nominal))
            .chain(p.rpy)
            .collect();
        if placement.iter().any(|x| !x.is_finite()) {
            return Err(r.err(format!(
                "[[payload]] {:?}: its origin is not finite",
                p.name
            )));
        }
    }
    for (joint, values) in r.model.joints.iter().zip(joints) {
        for (field, poly) in [
            ("viscous", &values.viscous),
            ("coulomb", &values.coulomb),
            ("armature", &values.armature),
        ] {
            let v = poly.eval(&nominal);
            if !v.is_finite() || v < 0.0 {
                return Err(r.err(format!(
                    "joint {:?}: field {field:?} is {v} at the nominal values; it must be a \
                     finite number not below zero",
                    joint.name
                )));
            }
        }
        let origin: Vec<f64> = values
            .xyz
            .iter()
            .map(|x| x.eval(&nominal))
            .chain(values.rpy)
            .collect();
        if origin.iter().any(|x| !x.is_finite()) {
            return Err(r.err(format!(
                "joint {:?}: its origin is not finite at the nominal values",
                joint.name
            )));
        }
    }
    Ok(())
}
