//! The `[[symbol]]` and `[[bind]]` stages: named symbols, expressions bound to URDF fields, and
//! uncertain angles folded into the inertials once every bind is read.

use super::{Resolver, Values, angle_index, inertial_poly, inertial_slot, non_polynomial};
use crate::expr::NumPoly;
use crate::model::JointKind;
use crate::spec::{
    Angle, BoundValue, Error, INERTIAL_FIELDS, JOINT_FRICTION_FIELDS, LinkInertia, ORIGIN_FIELDS,
    SpecFile, is_identifier, parse_expr, rotation,
};
use dynreg::ParamKind;
use std::collections::BTreeMap;

/// `[[symbol]]` entries, declared after every other symbol; returns the index of the first.
pub(super) fn symbols(r: &mut Resolver<'_>, file: &SpecFile) -> Result<usize, Error> {
    let first_free_symbol = r.symbols.len();
    for entry in &file.symbols {
        if !is_identifier(&entry.name) {
            return Err(r.err(format!(
                "[[symbol]] {:?}: a symbol name must be an identifier (letters, digits, _)",
                entry.name
            )));
        }
        r.declare(entry.name.clone(), entry.nominal, ParamKind::Symbol, false)?;
    }
    Ok(first_free_symbol)
}

/// `[[bind]]` entries, each setting one field to a polynomial in the symbols (or an angle to a
/// checked sine/cosine pair); every `[[symbol]]` from `first_free_symbol` on must be used.
pub(super) fn binds(
    r: &Resolver<'_>,
    v: &mut Values,
    file: &SpecFile,
    first_free_symbol: usize,
) -> Result<(), Error> {
    let mut used = vec![false; r.symbols.len()];
    let mut budget = parse_expr::ExpansionBudget::default();
    // Every symbol is declared before the binds: one index for all their expressions.
    let symbol_index: std::collections::HashMap<String, u16> = (r.symbols.iter().enumerate())
        .filter_map(|(i, s)| Some((s.name.clone(), u16::try_from(i).ok()?)))
        .collect();
    // Angles bound through their sine and cosine, folded into the inertials after every bind.
    let mut link_angles: BTreeMap<(usize, usize), (NumPoly, NumPoly)> = BTreeMap::new();
    let mut payload_angles: BTreeMap<(usize, usize), (NumPoly, NumPoly)> = BTreeMap::new();
    for bind in &file.binds {
        let (kind, target) = match (&bind.link, &bind.joint, &bind.payload) {
            (Some(l), None, None) => ("link", l.clone()),
            (None, Some(j), None) => ("joint", j.clone()),
            (None, None, Some(p)) => ("payload", p.clone()),
            _ => {
                return Err(r.err(format!(
                    "[[bind]] field {:?}: give exactly one of `link`, `joint`, `payload`",
                    bind.field
                )));
            }
        };
        let context = format!("[[bind]] {kind} {target:?} field {:?}", bind.field);
        let lookup = |name: &str| symbol_index.get(name).copied();
        let mut parse = |text: &str, what: &str| {
            parse_expr::parse_polynomial_within(text, &lookup, &mut budget)
                .map_err(|e| r.err(format!("{context}: {what}: {e}")))
        };
        let value = match (&bind.value, &bind.sin, &bind.cos) {
            (Some(v), None, None) => BoundValue::Poly(parse(v, "`value`")?),
            (None, Some(s), Some(c)) => BoundValue::SinCos(parse(s, "`sin`")?, parse(c, "`cos`")?),
            _ => {
                return Err(r.err(format!(
                    "{context}: give either `value`, or both `sin` and `cos` (for an angle field)"
                )));
            }
        };
        let polys: Vec<&NumPoly> = match &value {
            BoundValue::Poly(p) => vec![p],
            BoundValue::SinCos(s, c) => vec![s, c],
        };
        for poly in polys {
            for m in poly.terms.keys() {
                for &(s, _) in m {
                    used[usize::from(s)] = true;
                }
            }
        }
        let key = (format!("{kind} {target}"), bind.field.clone());
        if v.claimed.contains(&key) || v.claimed.contains(&(key.0.clone(), "*".to_string())) {
            return Err(r.err(format!("{context}: the field already has a value from the spec (uncertain, standard or bound)")));
        }
        v.claimed.push(key);
        let field = bind.field.as_str();
        let angle = |prefix: &str| angle_index(field, prefix);
        let nominal: Vec<f64> = r.symbols.iter().map(|s| s.nominal).collect();
        // A numeric angle, or the checked (sin, cos) pair of an uncertain one.
        let angle_value = |value: &BoundValue| -> Result<Angle, Error> {
            match value {
                BoundValue::Poly(p) => p
                    .as_constant()
                    .map(Angle::Numeric)
                    .ok_or_else(|| r.err(format!("{context}: {}", non_polynomial(kind, field)))),
                BoundValue::SinCos(s, c) => {
                    let (sn, cn) = (s.eval(&nominal), c.eval(&nominal));
                    if (sn * sn + cn * cn - 1.0).abs() > 1e-9 {
                        return Err(r.err(format!(
                            "{context}: at the nominal values sin = {sn} and cos = {cn}, so \
                             sin² + cos² = {} is not 1",
                            sn * sn + cn * cn
                        )));
                    }
                    Ok(Angle::SinCos(s.clone(), c.clone()))
                }
            }
        };
        let poly_value = |value: BoundValue| -> Result<NumPoly, Error> {
            match value {
                BoundValue::Poly(p) => Ok(p),
                BoundValue::SinCos(..) => Err(r.err(format!(
                    "{context}: `sin` and `cos` bind only an angle field (roll, pitch or yaw); use `value`"
                ))),
            }
        };
        match kind {
            "link" => {
                let li = r.link_index(&target, &context)?;
                let mut inertial = match &v.links[li] {
                    LinkInertia::Urdf(i) => i.clone(),
                    LinkInertia::Massless => inertial_poly(None),
                    LinkInertia::Standard(_) => unreachable!("standard links are v.claimed"),
                };
                if let Some(a) = angle("com.") {
                    match angle_value(&value)? {
                        Angle::Numeric(x) => inertial.rpy[a] = x,
                        Angle::SinCos(s, c) => {
                            link_angles.insert((li, a), (s, c));
                        }
                    }
                } else if inertial_slot(&mut inertial, field).is_some() {
                    let value = poly_value(value)?;
                    if let Some(slot) = inertial_slot(&mut inertial, field) {
                        *slot = value;
                    }
                } else {
                    return Err(r.err(format!("{context}: unknown field (expected one of {INERTIAL_FIELDS:?} or com.roll/pitch/yaw)")));
                }
                v.links[li] = LinkInertia::Urdf(inertial);
            }
            "joint" => {
                let ji = r.joint_index(&target, &context)?;
                if let Some(a) = angle("origin.") {
                    match angle_value(&value)? {
                        Angle::Numeric(x) => v.joints[ji].rpy[a] = x,
                        Angle::SinCos(..) if r.model.joints[ji].kind == JointKind::Fixed => {
                            return Err(r.err(format!(
                                "{context}: the origin angles of a fixed joint must be numeric \
                                 (links joined by it are merged into one body with a numeric \
                                 rotation); uncertain angles are supported on a moving joint's \
                                 origin, inertial (com.roll/pitch/yaw) and payload frames"
                            )));
                        }
                        Angle::SinCos(s, c) => {
                            let jv = &mut v.joints[ji];
                            jv.rpy[a] = s.eval(&nominal).atan2(c.eval(&nominal));
                            jv.rpy_sin_cos[a] = Some((s, c));
                        }
                    }
                } else if let Some(k) = ORIGIN_FIELDS.iter().position(|f| *f == field) {
                    v.joints[ji].xyz[k] = poly_value(value)?;
                } else if r.model.joints[ji].kind == JointKind::Fixed
                    && JOINT_FRICTION_FIELDS.contains(&field)
                {
                    return Err(r.err(format!(
                        "{context}: a fixed joint has no friction or armature"
                    )));
                } else if JOINT_FRICTION_FIELDS.contains(&field) {
                    let value = poly_value(value)?;
                    let jv = &mut v.joints[ji];
                    match field {
                        "viscous" => jv.viscous = value,
                        "coulomb" => jv.coulomb = value,
                        _ => jv.armature = value,
                    }
                } else {
                    return Err(r.err(format!(
                        "{context}: unknown field (expected origin.x/y/z, origin.roll/pitch/yaw, viscous, coulomb or armature)"
                    )));
                }
            }
            _ => {
                let Some(pi) = v.payloads.iter().position(|p| p.name == target) else {
                    return Err(r.err(format!("{context}: unknown payload {target:?}")));
                };
                if let Some(a) = angle("origin.") {
                    match angle_value(&value)? {
                        Angle::Numeric(x) => v.payloads[pi].rpy[a] = x,
                        Angle::SinCos(s, c) => {
                            payload_angles.insert((pi, a), (s, c));
                        }
                    }
                } else if let Some(k) = ORIGIN_FIELDS.iter().position(|f| *f == field) {
                    v.payloads[pi].xyz[k] = poly_value(value)?;
                } else if inertial_slot(&mut v.payloads[pi].inertial, field).is_some() {
                    let value = poly_value(value)?;
                    if let Some(slot) = inertial_slot(&mut v.payloads[pi].inertial, field) {
                        *slot = value;
                    }
                } else {
                    return Err(r.err(format!("{context}: unknown field (expected one of {INERTIAL_FIELDS:?} or origin.x/y/z/roll/pitch/yaw)")));
                }
            }
        }
    }
    for (i, symbol) in r.symbols.iter().enumerate().skip(first_free_symbol) {
        if !used[i] {
            return Err(r.err(format!(
                "[[symbol]] {:?} is declared but no [[bind]] uses it",
                symbol.name
            )));
        }
    }
    let angles_of = |rpy: [f64; 3], bound: &BTreeMap<(usize, usize), (NumPoly, NumPoly)>, owner| {
        std::array::from_fn::<Angle, 3, _>(|k| match bound.get(&(owner, k)) {
            Some((s, c)) => Angle::SinCos(s.clone(), c.clone()),
            None => Angle::Numeric(rpy[k]),
        })
    };
    // Once per link or payload, however many of its angles are symbolic.
    let symbolic_links: std::collections::BTreeSet<usize> =
        link_angles.keys().map(|&(li, _)| li).collect();
    for li in symbolic_links {
        if let LinkInertia::Urdf(inertial) = &v.links[li] {
            let angles = angles_of(inertial.rpy, &link_angles, li);
            v.links[li] = LinkInertia::Urdf(rotation::fold_inertial_rotation(inertial, &angles));
        }
    }
    let symbolic_payloads: std::collections::BTreeSet<usize> =
        payload_angles.keys().map(|&(pi, _)| pi).collect();
    for pi in symbolic_payloads {
        let payload = &mut v.payloads[pi];
        let r = rotation::rpy_poly(&angles_of(payload.rpy, &payload_angles, pi));
        payload.inertial.com = rotation::rotate(&r, &payload.inertial.com);
        payload.inertial.inertia = rotation::rotate_inertia(&r, &payload.inertial.inertia);
        payload.rpy = [0.0; 3];
    }
    Ok(())
}
