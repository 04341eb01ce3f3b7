//! Identified parameters written back: the URDF with new `<inertial>` values and a robot.toml
//! naming it, with the identified friction and armature as nominal values, so the generated
//! model can be regenerated from them.

use crate::IdentError;
use crate::consistent::{Role, roles};
use dynreg::ParamKind;
use dynreg_codegen::model::Model as UrdfModel;

/// One link's new `<inertial>`: mass, COM in the link frame, inertia about the COM in the link
/// frame (rpy zero).
#[derive(Clone, Debug, PartialEq)]
pub struct Inertial {
    /// The link.
    pub link: String,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: [f64; 3],
    /// ixx, ixy, ixz, iyy, iyz, izz about the COM (kg·m²), URDF's attribute order.
    pub inertia: [f64; 6],
}

impl Inertial {
    /// From standard parameters [m, h, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] about the link origin.
    pub fn from_standard(link: &str, pi: &[f64; 10]) -> Inertial {
        let m = pi[0];
        let c = [pi[1] / m, pi[2] / m, pi[3] / m];
        let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
        // I_com = I_origin − m(|c|²·1 − c·cᵀ).
        let shift = |a: usize, b: usize| m * (if a == b { cc } else { 0.0 } - c[a] * c[b]);
        Inertial {
            link: link.to_string(),
            mass: m,
            com: c,
            inertia: [
                pi[4] - shift(0, 0),
                pi[5] - shift(0, 1),
                pi[7] - shift(0, 2),
                pi[6] - shift(1, 1),
                pi[8] - shift(1, 2),
                pi[9] - shift(2, 2),
            ],
        }
    }

    fn element(&self, indent: &str) -> String {
        let [ixx, ixy, ixz, iyy, iyz, izz] = self.inertia;
        format!(
            "{indent}<inertial>\n{indent}  <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n{indent}  <mass \
             value=\"{}\"/>\n{indent}  <inertia ixx=\"{ixx}\" ixy=\"{ixy}\" ixz=\"{ixz}\" \
             iyy=\"{iyy}\" iyz=\"{iyz}\" izz=\"{izz}\"/>\n{indent}</inertial>\n",
            self.com[0], self.com[1], self.com[2], self.mass
        )
    }
}

/// The new inertials of a full λ whose bodies are standard (`kinds` as the model lists them),
/// and the links whose `<inertial>` must go because their body's parameters now sit on the body's
/// link (`merged`: the spec has `standard_bodies = true`, so a body includes its fixed children).
pub fn inertials(
    model: &UrdfModel,
    lambda: &[f64],
    kinds: &[ParamKind],
    merged: bool,
) -> Result<(Vec<Inertial>, Vec<String>), IdentError> {
    let mut out = Vec::new();
    let mut removed = Vec::new();
    for role in roles(kinds) {
        let Role::Body(idx) = role else { continue };
        let ParamKind::Mass { body } = kinds[idx[0]] else {
            continue;
        };
        let link = model.links.get(usize::from(body)).ok_or_else(|| {
            IdentError::new(format!(
                "parameter kinds name body {body}, the URDF has {} links",
                model.links.len()
            ))
        })?;
        let pi: [f64; 10] = std::array::from_fn(|k| lambda[idx[k]]);
        if pi[0].is_nan() || pi[0] <= 0.0 {
            return Err(IdentError::new(format!(
                "link `{}`: mass {} is not positive; export the physically consistent fit",
                link.name, pi[0]
            )));
        }
        out.push(Inertial::from_standard(&link.name, &pi));
        if merged && let Some(b) = link.body {
            for other in &model.links {
                if other.body == Some(b) && other.name != link.name && other.inertial.is_some() {
                    removed.push(other.name.clone());
                }
            }
        }
    }
    if out.is_empty() {
        return Err(IdentError::new(
            "no body has all ten standard parameters in λ: export needs a spec with \
             `standard_bodies = true` (or `standard = true` links)",
        ));
    }
    Ok((out, removed))
}

/// Where a `<link name="…">` element starts and ends in `text`, and whether it is self-closing.
fn find_link(text: &str, name: &str) -> Option<(usize, usize, usize, bool)> {
    let mut from = 0;
    while let Some(rel) = text[from..].find("<link") {
        let start = from + rel;
        let after = text[start + 5..].chars().next();
        from = start + 5;
        if !after.is_some_and(char::is_whitespace) {
            continue;
        }
        let tag_end = start + text[start..].find('>')?;
        let tag = &text[start..tag_end];
        let named = [format!("name=\"{name}\""), format!("name='{name}'")]
            .iter()
            .any(|a| tag.split_whitespace().any(|w| w.trim_end_matches('/') == a));
        if !named {
            continue;
        }
        if tag.ends_with('/') {
            return Some((start, tag_end + 1, tag_end + 1, true));
        }
        let close = tag_end + text[tag_end..].find("</link>")?;
        return Some((start, tag_end + 1, close, false));
    }
    None
}

/// Removes every `<inertial>…</inertial>` (or `<inertial/>`) from `body`.
fn strip_inertial(body: &str) -> String {
    let mut out = body.to_string();
    while let Some(s) = out.find("<inertial") {
        let line_start = out[..s].rfind('\n').map_or(s, |i| i + 1);
        let start = if out[line_start..s].trim().is_empty() {
            line_start
        } else {
            s
        };
        let end = match out[s..].find("</inertial>") {
            Some(e) => s + e + "</inertial>".len(),
            None => match out[s..].find("/>") {
                Some(e) => s + e + 2,
                None => break,
            },
        };
        let end = if out[end..].starts_with('\n') {
            end + 1
        } else {
            end
        };
        out.replace_range(start..end, "");
    }
    out
}

/// The URDF text with each link's `<inertial>` replaced (or added), and removed from `removed`.
pub fn rewrite_urdf(
    urdf: &str,
    inertials: &[Inertial],
    removed: &[String],
) -> Result<String, IdentError> {
    let mut text = urdf.to_string();
    let missing = |name: &str| IdentError::new(format!("the URDF has no <link name=\"{name}\">"));
    for name in removed {
        let (_, open_end, close, self_closing) =
            find_link(&text, name).ok_or_else(|| missing(name))?;
        if !self_closing {
            let body = strip_inertial(&text[open_end..close]);
            text.replace_range(open_end..close, &body);
        }
    }
    for inertial in inertials {
        let (start, open_end, close, self_closing) =
            find_link(&text, &inertial.link).ok_or_else(|| missing(&inertial.link))?;
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let indent: String = text[line_start..start]
            .chars()
            .take_while(|c| c.is_whitespace())
            .collect();
        let inner = format!("{indent}  ");
        if self_closing {
            let tag = text[start..open_end - 2].trim_end().to_string();
            let replacement = format!("{tag}>\n{}{indent}</link>", inertial.element(&inner));
            text.replace_range(start..open_end, &replacement);
        } else {
            let body = strip_inertial(&text[open_end..close]);
            let body = format!(
                "\n{}{}",
                inertial.element(&inner),
                body.trim_start_matches('\n')
            );
            text.replace_range(open_end..close, &body);
        }
    }
    Ok(text)
}

/// The robot.toml text `spec` with `urdf` pointing at `urdf_path` and the identified friction
/// and armature of `lambda` as nominal values of the `[[joint]]` entries (created as needed).
pub fn rewrite_spec(
    spec: &str,
    spec_name: &str,
    urdf_path: &str,
    joint_names: &[String],
    lambda: &[f64],
    kinds: &[ParamKind],
) -> Result<String, IdentError> {
    let mut table: toml::Table = spec
        .parse()
        .map_err(|e| IdentError::new(format!("{spec_name}: {e}")))?;
    table.insert("urdf".into(), toml::Value::String(urdf_path.into()));
    for (value, kind) in lambda.iter().zip(kinds) {
        let (joint, field) = match *kind {
            ParamKind::Viscous { joint } => (joint, "viscous"),
            ParamKind::Coulomb { joint } => (joint, "coulomb"),
            ParamKind::Armature { joint } => (joint, "armature"),
            _ => continue,
        };
        let name = joint_names
            .get(usize::from(joint))
            .ok_or_else(|| IdentError::new(format!("parameter kinds name joint {joint}")))?;
        let joints = table
            .entry("joint")
            .or_insert_with(|| toml::Value::Array(Vec::new()));
        let toml::Value::Array(list) = joints else {
            return Err(IdentError::new(format!(
                "{spec_name}: `joint` is not an array of tables"
            )));
        };
        let position = list
            .iter()
            .position(|j| j.get("name").and_then(toml::Value::as_str) == Some(name.as_str()));
        let entry = match position {
            Some(i) => &mut list[i],
            None => {
                let mut t = toml::Table::new();
                t.insert("name".into(), toml::Value::String(name.clone()));
                list.push(toml::Value::Table(t));
                let last = list.len() - 1;
                &mut list[last]
            }
        };
        if let toml::Value::Table(t) = entry {
            t.insert(field.into(), toml::Value::Float(*value));
        }
    }
    let body = toml::to_string(&table).map_err(|e| IdentError::new(e.to_string()))?;
    Ok(format!(
        "# Identified parameters: the inertials are in {urdf_path}, friction and armature below.\n{body}"
    ))
}
