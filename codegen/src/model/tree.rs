//! Building the kinematic tree: from the flat link and joint lists of a URDF to the ordered,
//! indexed [`Model`](super::Model).
//!
//! Everything here is iterative (no recursion) and linear in the number of links and joints
//! (name lookups through hash maps), so a 10,000-link chain costs no stack and little time.

use super::validate::MAX_MAGNITUDE;
use super::validate::{field_error, item_error, short};
use super::{
    Coupling, Inertial, Joint, JointKind, Limit, Link, Mimic, Model, ModelError, Origin, Warning,
};
use std::collections::HashMap;

/// A link as read from the file, before the tree is built.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawLink {
    pub name: String,
    pub inertial: Option<Inertial>,
}

/// A joint as read from the file, before the tree is built; `axis` is still as written.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawJoint {
    pub name: String,
    pub kind: JointKind,
    pub parent: String,
    pub child: String,
    pub origin: Origin,
    pub axis: [f64; 3],
    pub limit: Option<Limit>,
    pub damping: f64,
    pub friction: f64,
    pub mimic: Option<RawMimic>,
}

/// A `<mimic>` as read: the leader's name, multiplier and offset (defaults filled in).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawMimic {
    pub joint: String,
    pub multiplier: f64,
    pub offset: f64,
}

/// A robot as read from the file: links and joints in file order.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RawRobot {
    pub name: String,
    pub links: Vec<RawLink>,
    pub joints: Vec<RawJoint>,
}

/// Orders the tree depth-first from its single root (siblings in file order) and fills every
/// index. Rejects duplicate names, unknown links, links with two parents, several roots and
/// cycles. Axes are copied as given (normalization belongs to validation).
pub(crate) fn build(raw: RawRobot, source: &str) -> Result<Model, ModelError> {
    if raw.links.is_empty() {
        return Err(item_error(
            source,
            "robot",
            &raw.name,
            "the URDF has no <link>",
        ));
    }
    let mut link_by_name: HashMap<&str, usize> = HashMap::with_capacity(raw.links.len());
    for (i, link) in raw.links.iter().enumerate() {
        if link.name.is_empty() {
            return Err(field_error(
                source,
                "link",
                &format!("#{}", i + 1),
                "name",
                "a link has an empty name",
            ));
        }
        if link_by_name.insert(link.name.as_str(), i).is_some() {
            return Err(field_error(
                source,
                "link",
                &link.name,
                "name",
                "duplicate link name: defined more than once",
            ));
        }
    }
    let mut joint_names: HashMap<&str, usize> = HashMap::with_capacity(raw.joints.len());
    // For every link (file index): the joint (file index) whose child it is.
    let mut parent_of: Vec<Option<usize>> = vec![None; raw.links.len()];
    // For every link (file index): the joints (file index) whose parent it is, in file order.
    let mut children_of: Vec<Vec<usize>> = vec![Vec::new(); raw.links.len()];
    let mut ends: Vec<(usize, usize)> = Vec::with_capacity(raw.joints.len());
    for (j, joint) in raw.joints.iter().enumerate() {
        if joint.name.is_empty() {
            return Err(field_error(
                source,
                "joint",
                &format!("#{}", j + 1),
                "name",
                "a joint has an empty name",
            ));
        }
        if joint_names.insert(joint.name.as_str(), j).is_some() {
            return Err(field_error(
                source,
                "joint",
                &joint.name,
                "name",
                "duplicate joint name: defined more than once",
            ));
        }
        let lookup = |name: &str, field: &str| {
            link_by_name.get(name).copied().ok_or_else(|| {
                field_error(
                    source,
                    "joint",
                    &joint.name,
                    field,
                    &format!("unknown link `{}` (no <link> has this name)", short(name)),
                )
            })
        };
        let parent = lookup(&joint.parent, "parent")?;
        let child = lookup(&joint.child, "child")?;
        if parent == child {
            return Err(field_error(
                source,
                "joint",
                &joint.name,
                "child",
                &format!(
                    "link `{}` is both parent and child: a cycle",
                    short(&joint.child)
                ),
            ));
        }
        if let Some(other) = parent_of.get(child).copied().flatten() {
            let other_name = raw.joints.get(other).map_or("?", |o| o.name.as_str());
            return Err(field_error(
                source,
                "joint",
                &joint.name,
                "child",
                &format!(
                    "link `{}` is already the child of joint `{}`; a link can have only one \
                     parent joint",
                    short(&joint.child),
                    short(other_name)
                ),
            ));
        }
        if let Some(slot) = parent_of.get_mut(child) {
            *slot = Some(j);
        }
        if let Some(list) = children_of.get_mut(parent) {
            list.push(j);
        }
        ends.push((parent, child));
    }

    let roots: Vec<usize> = (0..raw.links.len())
        .filter(|&l| parent_of.get(l).copied().flatten().is_none())
        .collect();
    let root = match roots.as_slice() {
        [root] => *root,
        [] => {
            let names = cycle_names(&raw, &parent_of, &ends, 0);
            return Err(item_error(
                source,
                "link",
                names.first().map_or("?", String::as_str),
                &format!(
                    "the joints form a cycle through links {}: every link is a child, so there \
                     is no root",
                    quote_list(&names)
                ),
            ));
        }
        many => {
            let names: Vec<String> = many
                .iter()
                .filter_map(|&l| raw.links.get(l).map(|x| x.name.clone()))
                .collect();
            return Err(item_error(
                source,
                "link",
                names.first().map_or("?", String::as_str),
                &format!(
                    "several root links (links that are no joint's child): {}; a fixed-base tree \
                     has exactly one root, connect the others with joints",
                    quote_list(&names)
                ),
            ));
        }
    };

    // Iterative pre-order walk; children pushed in reverse so they pop in file order.
    let mut link_order: Vec<usize> = Vec::with_capacity(raw.links.len());
    let mut joint_order: Vec<usize> = Vec::with_capacity(raw.joints.len());
    let mut stack: Vec<(usize, Option<usize>)> = vec![(root, None)];
    while let Some((link, via)) = stack.pop() {
        link_order.push(link);
        if let Some(j) = via {
            joint_order.push(j);
        }
        if let Some(children) = children_of.get(link) {
            for &j in children.iter().rev() {
                if let Some(&(_, child)) = ends.get(j) {
                    stack.push((child, Some(j)));
                }
            }
        }
    }
    if link_order.len() != raw.links.len() {
        let mut reached = vec![false; raw.links.len()];
        for &l in &link_order {
            if let Some(r) = reached.get_mut(l) {
                *r = true;
            }
        }
        let start = reached.iter().position(|r| !r).unwrap_or(0);
        let names = cycle_names(&raw, &parent_of, &ends, start);
        return Err(item_error(
            source,
            "link",
            names.first().map_or("?", String::as_str),
            &format!(
                "the joints form a cycle through links {} (not connected to the root `{}`)",
                quote_list(&names),
                short(raw.links.get(root).map_or("?", |l| l.name.as_str()))
            ),
        ));
    }

    // New indices from file indices.
    let mut new_link = vec![0usize; raw.links.len()];
    for (new, &old) in link_order.iter().enumerate() {
        if let Some(slot) = new_link.get_mut(old) {
            *slot = new;
        }
    }
    let mut new_joint = vec![0usize; raw.joints.len()];
    for (new, &old) in joint_order.iter().enumerate() {
        if let Some(slot) = new_joint.get_mut(old) {
            *slot = new;
        }
    }

    let mut raw_links: Vec<Option<RawLink>> = raw.links.into_iter().map(Some).collect();
    let mut raw_joints: Vec<Option<RawJoint>> = raw.joints.into_iter().map(Some).collect();

    let mut joints: Vec<Joint> = Vec::with_capacity(joint_order.len());
    let mut raw_mimics: Vec<Option<RawMimic>> = Vec::with_capacity(joint_order.len());
    let mut bodies = Vec::new();
    for &old in &joint_order {
        let (Some(rj), Some(&(p, c))) = (
            raw_joints.get_mut(old).and_then(Option::take),
            ends.get(old),
        ) else {
            continue;
        };
        let body = rj.kind.is_moving().then(|| {
            bodies.push(joints.len());
            bodies.len() - 1
        });
        raw_mimics.push(rj.mimic);
        joints.push(Joint {
            name: rj.name,
            kind: rj.kind,
            parent: new_link.get(p).copied().unwrap_or(0),
            child: new_link.get(c).copied().unwrap_or(0),
            origin: rj.origin,
            axis: rj.axis,
            limit: rj.limit,
            damping: rj.damping,
            friction: rj.friction,
            dof: None,
            body,
            mimic: None,
        });
    }
    let mut warnings = Vec::new();
    resolve_mimics(&mut joints, raw_mimics, source, &mut warnings)?;
    let mut dofs = Vec::new();
    for (j, joint) in joints.iter_mut().enumerate() {
        if joint.kind.is_moving() && joint.mimic.is_none() {
            joint.dof = Some(dofs.len());
            dofs.push(j);
        }
    }
    let coupling = couplings(&joints, &bodies, source)?;

    let mut links: Vec<Link> = Vec::with_capacity(link_order.len());
    for &old in &link_order {
        let Some(rl) = raw_links.get_mut(old).and_then(Option::take) else {
            continue;
        };
        let parent_joint = parent_of
            .get(old)
            .copied()
            .flatten()
            .and_then(|j| new_joint.get(j).copied());
        let child_joints = children_of
            .get(old)
            .map(|list| {
                list.iter()
                    .filter_map(|&j| new_joint.get(j).copied())
                    .collect()
            })
            .unwrap_or_default();
        // Pre-order: the parent link is already placed, so its body is known.
        let body = parent_joint.and_then(|j| {
            let joint = joints.get(j)?;
            match joint.body {
                Some(b) => Some(b),
                None => links.get(joint.parent).and_then(|l| l.body),
            }
        });
        links.push(Link {
            name: rl.name,
            inertial: rl.inertial,
            parent_joint,
            child_joints,
            body,
        });
    }

    Ok(Model {
        name: raw.name,
        source: source.to_string(),
        links,
        joints,
        dofs,
        bodies,
        coupling,
        warnings,
    })
}

/// Resolves each `<mimic>` to its leader's index: the leader must exist and move, and the
/// multiplier must be finite, non-zero and bounded (a zero one would make the joint fixed). A
/// mimic on a fixed joint moves nothing and is dropped with a warning.
fn resolve_mimics(
    joints: &mut [Joint],
    raw: Vec<Option<RawMimic>>,
    source: &str,
    warnings: &mut Vec<Warning>,
) -> Result<(), ModelError> {
    let by_name: HashMap<String, usize> = joints
        .iter()
        .enumerate()
        .map(|(i, j)| (j.name.clone(), i))
        .collect();
    for (j, mimic) in raw.into_iter().enumerate() {
        let Some(m) = mimic else { continue };
        let name = joints[j].name.clone();
        let bad = |message: String| field_error(source, "joint", &name, "mimic", &message);
        if !joints[j].kind.is_moving() {
            warnings.push(Warning {
                message: format!(
                    "joint `{}`: field `mimic`: ignored, a fixed joint does not move",
                    short(&name)
                ),
            });
            continue;
        }
        let Some(&leader) = by_name.get(&m.joint) else {
            return Err(bad(format!(
                "attribute `joint`: no joint is named `{}`",
                short(&m.joint)
            )));
        };
        if !joints[leader].kind.is_moving() {
            return Err(bad(format!(
                "attribute `joint`: `{}` is a fixed joint; a mimic joint follows a moving one",
                short(&m.joint)
            )));
        }
        if m.multiplier == 0.0 || !m.multiplier.is_finite() || m.multiplier.abs() > MAX_MAGNITUDE {
            return Err(bad(format!(
                "attribute `multiplier`: {} is not allowed (a non-zero number of magnitude at \
                 most {MAX_MAGNITUDE:e}; a zero multiplier would make the joint fixed)",
                m.multiplier
            )));
        }
        if !m.offset.is_finite() || m.offset.abs() > MAX_MAGNITUDE {
            return Err(bad(format!(
                "attribute `offset`: {} is not a finite number of magnitude at most \
                 {MAX_MAGNITUDE:e}",
                m.offset
            )));
        }
        if joints[j].damping != 0.0 || joints[j].friction != 0.0 {
            warnings.push(Warning {
                message: format!(
                    "joint `{}`: field `dynamics`: ignored on a mimic joint (friction acts on \
                     the degree of freedom `{}`; declare it there)",
                    short(&name),
                    short(&m.joint)
                ),
            });
        }
        joints[j].mimic = Some(Mimic {
            joint: leader,
            multiplier: m.multiplier,
            offset: m.offset,
        });
    }
    Ok(())
}

/// Each body's position in terms of the degrees of freedom: the mimic chain from its joint is
/// followed to an independent joint, composing q = a·q_leader + b along the way. Every joint is
/// resolved once (memoized), so long chains cost linear time; a chain that comes back to a joint
/// on it is a cycle, reported with its joints.
fn couplings(
    joints: &[Joint],
    bodies: &[usize],
    source: &str,
) -> Result<Vec<Coupling>, ModelError> {
    let mut resolved: Vec<Option<Coupling>> = vec![None; joints.len()];
    let mut on_path = vec![false; joints.len()];
    for &start in bodies {
        let mut path = Vec::new();
        let mut current = start;
        let mut tail = loop {
            if let Some(c) = resolved[current] {
                break c;
            }
            let Some(m) = joints[current].mimic else {
                let dof = joints[current].dof.unwrap_or(0);
                break Coupling {
                    dof,
                    multiplier: 1.0,
                    offset: 0.0,
                };
            };
            if on_path[current] {
                let from = path.iter().position(|&j| j == current).unwrap_or(0);
                let on_cycle = &path[from..];
                let mut names: Vec<String> = on_cycle
                    .iter()
                    .take(8)
                    .map(|&j: &usize| format!("`{}`", short(&joints[j].name)))
                    .collect();
                if on_cycle.len() > 8 {
                    names.push(format!("… ({} joints)", on_cycle.len()));
                }
                names.push(format!("`{}`", short(&joints[current].name)));
                return Err(field_error(
                    source,
                    "joint",
                    &joints[current].name,
                    "mimic",
                    &format!(
                        "the mimic joints form a cycle ({}), so no joint of it is a degree of \
                         freedom",
                        names.join(" → ")
                    ),
                ));
            }
            on_path[current] = true;
            path.push(current);
            current = m.joint;
        };
        if joints[current].mimic.is_none() {
            resolved[current] = Some(tail);
        }
        // Unwind: q_j = a·q_leader + b with q_leader = tail.
        for &j in path.iter().rev() {
            let Some(m) = joints[j].mimic else { continue };
            tail = Coupling {
                dof: tail.dof,
                multiplier: m.multiplier * tail.multiplier,
                offset: m.multiplier * tail.offset + m.offset,
            };
            if tail.multiplier.abs() > MAX_MAGNITUDE || tail.offset.abs() > MAX_MAGNITUDE {
                return Err(field_error(
                    source,
                    "joint",
                    &joints[j].name,
                    "mimic",
                    &format!(
                        "the mimic chain composes to multiplier {:e}, offset {:e}, beyond \
                         {MAX_MAGNITUDE:e}",
                        tail.multiplier, tail.offset
                    ),
                ));
            }
            resolved[j] = Some(tail);
            on_path[j] = false;
        }
    }
    Ok(bodies
        .iter()
        .map(|&j| {
            resolved[j].unwrap_or(Coupling {
                dof: 0,
                multiplier: 1.0,
                offset: 0.0,
            })
        })
        .collect())
}

/// Names of the links on the cycle reached by walking parents up from `start` (bounded walk).
fn cycle_names(
    raw: &RawRobot,
    parent_of: &[Option<usize>],
    ends: &[(usize, usize)],
    start: usize,
) -> Vec<String> {
    let mut seen = vec![false; raw.links.len()];
    let mut current = start;
    // Walk up until a link repeats: that link lies on the cycle.
    for _ in 0..=raw.links.len() {
        if seen.get(current).copied().unwrap_or(true) {
            break;
        }
        if let Some(s) = seen.get_mut(current) {
            *s = true;
        }
        match parent_of
            .get(current)
            .copied()
            .flatten()
            .and_then(|j| ends.get(j))
        {
            Some(&(p, _)) => current = p,
            None => return Vec::new(),
        }
    }
    let mut names = Vec::new();
    let first = current;
    for _ in 0..=raw.links.len() {
        names.push(
            raw.links
                .get(current)
                .map_or("?".to_string(), |l| l.name.clone()),
        );
        match parent_of
            .get(current)
            .copied()
            .flatten()
            .and_then(|j| ends.get(j))
        {
            Some(&(p, _)) if p != first => current = p,
            _ => break,
        }
    }
    names.reverse();
    names
}

fn quote_list(names: &[String]) -> String {
    const SHOWN: usize = 10;
    let mut out: Vec<String> = names
        .iter()
        .take(SHOWN)
        .map(|n| format!("`{}`", short(n)))
        .collect();
    if names.len() > SHOWN {
        out.push(format!("… ({} in all)", names.len()));
    }
    out.join(", ")
}
