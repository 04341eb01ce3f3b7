//! The `[[joint]]` stage: friction and armature values, and uncertain joint fields.

use super::{Resolver, Values, non_polynomial};
use crate::expr::NumPoly;
use crate::model::JointKind;
use crate::spec::{ANGLE_FIELDS_ORIGIN, Error, JOINT_FRICTION_FIELDS, SpecFile};
use dynreg::{Axis, ParamKind};

/// `[[joint]]` entries: numeric friction/armature values, then each listed field as a symbol.
pub(super) fn joints(r: &mut Resolver<'_>, v: &mut Values, file: &SpecFile) -> Result<(), Error> {
    let mut seen_joints = Vec::new();
    for entry in &file.joints {
        let context = format!("[[joint]] {:?}", entry.name);
        let ji = r.joint_index(&entry.name, &context)?;
        if seen_joints.contains(&ji) {
            return Err(r.err(format!("{context}: joint listed twice")));
        }
        seen_joints.push(ji);
        let moving = r.model.joints[ji].kind != JointKind::Fixed;
        let has_friction =
            entry.viscous.is_some() || entry.coulomb.is_some() || entry.armature.is_some();
        if !moving
            && (has_friction
                || entry
                    .uncertain
                    .iter()
                    .any(|f| JOINT_FRICTION_FIELDS.contains(&f.as_str())))
        {
            return Err(r.err(format!(
                "{context}: a fixed joint has no friction or armature"
            )));
        }
        if let Some(m) = r.model.joints[ji].mimic
            && (has_friction
                || entry
                    .uncertain
                    .iter()
                    .any(|f| JOINT_FRICTION_FIELDS.contains(&f.as_str())))
        {
            return Err(r.err(format!(
                "{context}: a mimic joint is no degree of freedom and has no friction or \
                 armature of its own; declare them on {:?}, the joint it follows",
                r.model.joints[m.joint].name
            )));
        }
        if let Some(x) = entry.viscous {
            v.joints[ji].viscous = NumPoly::constant(x);
        }
        if let Some(x) = entry.coulomb {
            v.joints[ji].coulomb = NumPoly::constant(x);
        }
        if let Some(x) = entry.armature {
            v.joints[ji].armature = NumPoly::constant(x);
        }
        for field in &entry.uncertain {
            if ANGLE_FIELDS_ORIGIN.contains(&field.as_str()) {
                return Err(r.err(format!("{context}: {}", non_polynomial("joint", field))));
            }
            let jv = &v.joints[ji];
            let nominal = match field.as_str() {
                "viscous" => jv.viscous.as_constant(),
                "coulomb" => jv.coulomb.as_constant(),
                "armature" => jv.armature.as_constant(),
                "origin.x" => jv.xyz[0].as_constant(),
                "origin.y" => jv.xyz[1].as_constant(),
                "origin.z" => jv.xyz[2].as_constant(),
                _ => {
                    return Err(r.err(format!(
                        "{context}: unknown field {field:?} in `uncertain` (expected viscous, coulomb, armature, origin.x, origin.y or origin.z)"
                    )));
                }
            }
            .unwrap_or(0.0);
            if v.claimed
                .contains(&(format!("joint {}", entry.name), field.clone()))
            {
                return Err(r.err(format!("{context}: field {field:?} listed twice")));
            }
            v.claimed
                .push((format!("joint {}", entry.name), field.clone()));
            let joint = r.model.joints[ji]
                .dof
                .map_or(Ok(0), |d| r.index16(d, "joint"));
            let kind = match field.as_str() {
                "viscous" => ParamKind::Viscous { joint: joint? },
                "coulomb" => ParamKind::Coulomb { joint: joint? },
                "armature" => ParamKind::Armature { joint: joint? },
                "origin.x" => ParamKind::Origin { axis: Axis::X },
                "origin.y" => ParamKind::Origin { axis: Axis::Y },
                _ => ParamKind::Origin { axis: Axis::Z },
            };
            let symbol = r.declare(format!("{}.{field}", entry.name), nominal, kind, false)?;
            let jv = &mut v.joints[ji];
            match field.as_str() {
                "viscous" => jv.viscous = symbol,
                "coulomb" => jv.coulomb = symbol,
                "armature" => jv.armature = symbol,
                "origin.x" => jv.xyz[0] = symbol,
                "origin.y" => jv.xyz[1] = symbol,
                _ => jv.xyz[2] = symbol,
            }
        }
    }
    Ok(())
}
