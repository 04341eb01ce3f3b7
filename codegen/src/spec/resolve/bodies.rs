//! The stages that give bodies their values: `[[link]]` entries, `standard_bodies = true`, and
//! `[[payload]]` entries (declared in that order, so their symbols are numbered so).

use super::{
    AXES, Resolver, Values, constant3, inertial_kind, inertial_poly, inertial_slot, non_polynomial,
    standard_kind,
};
use crate::expr::NumPoly;
use crate::spec::{
    ANGLE_FIELDS_COM, ANGLE_FIELDS_ORIGIN, Error, INERTIAL_FIELDS, InertialPoly, LinkInertia,
    ORIGIN_FIELDS, Payload, STANDARD_FIELDS, SpecFile, standard_of_inertial,
};
use dynreg::ParamKind;

/// `[[link]]` entries: each link's listed URDF fields become symbols, or its 10 standard
/// parameters with `standard = true`.
pub(super) fn links(r: &mut Resolver<'_>, v: &mut Values, file: &SpecFile) -> Result<(), Error> {
    let mut seen_links = Vec::new();
    for entry in &file.links {
        let context = format!("[[link]] {:?}", entry.name);
        let li = r.link_index(&entry.name, &context)?;
        if seen_links.contains(&li) {
            return Err(r.err(format!("{context}: link listed twice")));
        }
        seen_links.push(li);
        if r.model.links[li].body.is_none() && !floating(file) {
            return Err(r.err(format!(
                "{context}: link is fixed to the base, so its parameters do not enter the dynamics"
            )));
        }
        if file.standard_bodies {
            return Err(r.err(format!(
                "{context}: `standard_bodies = true` already makes every link's inertia uncertain"
            )));
        }
        if entry.standard {
            if !entry.uncertain.is_empty() {
                return Err(r.err(format!("{context}: `standard = true` already makes every inertial value uncertain; remove `uncertain`")));
            }
            let nominal = standard_of_inertial(r.model.links[li].inertial.as_ref());
            let body = r.index16(li, "link")?;
            let mut params = Vec::new();
            for (k, field) in STANDARD_FIELDS.iter().enumerate() {
                params.push(r.declare(
                    format!("{}.{field}", entry.name),
                    nominal[k],
                    standard_kind(body, k),
                    true,
                )?);
            }
            v.links[li] = LinkInertia::Standard(Box::new(
                params.try_into().unwrap_or_else(|_| unreachable!()),
            ));
            v.claimed
                .push((format!("link {}", entry.name), "*".to_string()));
            continue;
        }
        let mut inertial = match &v.links[li] {
            LinkInertia::Urdf(i) => i.clone(),
            _ => inertial_poly(None),
        };
        for field in &entry.uncertain {
            if ANGLE_FIELDS_COM.contains(&field.as_str()) {
                return Err(r.err(format!("{context}: {}", non_polynomial("link", field))));
            }
            let nominal = match inertial_slot(&mut inertial, field) {
                Some(slot) => slot.as_constant().unwrap_or(0.0),
                None => {
                    return Err(r.err(format!("{context}: unknown field {field:?} in `uncertain` (expected one of {INERTIAL_FIELDS:?})")));
                }
            };
            if v.claimed
                .contains(&(format!("link {}", entry.name), field.clone()))
            {
                return Err(r.err(format!("{context}: field {field:?} listed twice")));
            }
            v.claimed
                .push((format!("link {}", entry.name), field.clone()));
            let kind = inertial_kind(r.index16(li, "link")?, field);
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, kind, false)?;
            if let Some(slot) = inertial_slot(&mut inertial, field) {
                *slot = symbol;
            }
        }
        v.links[li] = LinkInertia::Urdf(inertial);
    }
    Ok(())
}

/// `standard_bodies = true`: the 10 standard parameters of every moving body (its links merged
/// into the frame of the child of its joint), in joint order.
pub(super) fn standard_bodies(
    r: &mut Resolver<'_>,
    v: &mut Values,
    file: &SpecFile,
) -> Result<(), Error> {
    if file.standard_bodies && floating(file) {
        // The base body first (the root link with every link fixed to it, merged, about the root
        // frame), as `numeric::FloatingRobot` orders its parameters.
        let nominal = r.model.root_params().to_array();
        let root_name = r.model.links[0].name.clone();
        let mut params = Vec::new();
        for (k, field) in STANDARD_FIELDS.iter().enumerate() {
            params.push(r.declare(
                format!("{root_name}.{field}"),
                nominal[k],
                standard_kind(0, k),
                true,
            )?);
        }
        for (li, link) in r.model.links.iter().enumerate() {
            if link.body.is_none() {
                v.links[li] = LinkInertia::Massless;
                v.claimed
                    .push((format!("link {}", link.name), "*".to_string()));
            }
        }
        v.links[0] = LinkInertia::Standard(Box::new(
            params.try_into().unwrap_or_else(|_| unreachable!()),
        ));
    }
    if file.standard_bodies {
        let nominal_bodies = crate::spec::apply::nominal_body_standard(r.model);
        for (body_index, &ji) in r.model.bodies.iter().enumerate() {
            let head = r.model.joints[ji].child;
            let head_name = r.model.links[head].name.clone();
            let body = r.index16(head, "link")?;
            let mut params = Vec::new();
            for (k, field) in STANDARD_FIELDS.iter().enumerate() {
                params.push(r.declare(
                    format!("{head_name}.{field}"),
                    nominal_bodies[body_index][k],
                    standard_kind(body, k),
                    true,
                )?);
            }
            for (li, link) in r.model.links.iter().enumerate() {
                if link.body == Some(body_index) {
                    v.links[li] = LinkInertia::Massless;
                    v.claimed
                        .push((format!("link {}", link.name), "*".to_string()));
                }
            }
            v.links[head] = LinkInertia::Standard(Box::new(
                params.try_into().unwrap_or_else(|_| unreachable!()),
            ));
        }
    }
    Ok(())
}

/// `[[payload]]` entries: extra bodies fixed to a moving link, with their uncertain fields.
pub(super) fn payloads(r: &mut Resolver<'_>, v: &mut Values, file: &SpecFile) -> Result<(), Error> {
    for entry in &file.payloads {
        let context = format!("[[payload]] {:?}", entry.name);
        if r.model.links.iter().any(|l| l.name == entry.name)
            || v.payloads.iter().any(|p: &Payload| p.name == entry.name)
        {
            return Err(r.err(format!(
                "{context}: the name is already used by a link or payload"
            )));
        }
        let li = r.link_index(&entry.link, &context)?;
        if r.model.links[li].body.is_none() && !floating(file) {
            return Err(r.err(format!("{context}: link {:?} is fixed to the base, so a payload on it does not enter the dynamics", entry.link)));
        }
        let inertia = entry
            .inertia
            .as_ref()
            .map_or([0.0; 6], |i| [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz]);
        let mut inertial = InertialPoly {
            mass: NumPoly::constant(entry.mass),
            com: constant3(entry.com),
            rpy: [0.0; 3],
            inertia: inertia.map(NumPoly::constant),
        };
        let mut xyz = constant3(entry.xyz);
        for field in &entry.uncertain {
            if ANGLE_FIELDS_ORIGIN.contains(&field.as_str()) {
                return Err(r.err(format!("{context}: {}", non_polynomial("payload", field))));
            }
            let origin = ORIGIN_FIELDS.iter().position(|f| f == field);
            let nominal = match (origin, inertial_slot(&mut inertial, field)) {
                (Some(k), _) => entry.xyz[k],
                (None, Some(slot)) => slot.as_constant().unwrap_or(0.0),
                (None, None) => return Err(r.err(format!("{context}: unknown field {field:?} in `uncertain` (expected one of {INERTIAL_FIELDS:?} or origin.x/y/z)"))),
            };
            if v.claimed
                .contains(&(format!("payload {}", entry.name), field.clone()))
            {
                return Err(r.err(format!("{context}: field {field:?} listed twice")));
            }
            v.claimed
                .push((format!("payload {}", entry.name), field.clone()));
            let kind = match origin {
                Some(k) => ParamKind::Origin { axis: AXES[k] },
                None => inertial_kind(
                    r.index16(r.model.links.len() + v.payloads.len(), "body")?,
                    field,
                ),
            };
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, kind, false)?;
            if let Some(k) = origin {
                xyz[k] = symbol;
            } else if let Some(slot) = inertial_slot(&mut inertial, field) {
                *slot = symbol;
            }
        }
        v.payloads.push(Payload {
            name: entry.name.clone(),
            link: li,
            xyz,
            rpy: entry.rpy,
            inertial,
        });
    }
    Ok(())
}

/// Whether the spec floats its base: then the links fixed to the root are the base body, whose
/// parameters enter the dynamics (its six base rows).
fn floating(file: &SpecFile) -> bool {
    file.base.as_deref() == Some(crate::spec::FLOATING_BASE)
}
