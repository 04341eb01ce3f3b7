//! Reading URDF text with urdf-rs: the only module that sees urdf-rs types; they never leave it.
//!
//! Before urdf-rs sees the text, a small lexical pre-scan (no allocation per element beyond a
//! bounded stack) guards the parsers underneath and recovers what urdf-rs cannot tell us:
//!
//! - input larger than [`MAX_INPUT_BYTES`] is rejected;
//! - any `<!DOCTYPE` or `<!ENTITY` declaration is rejected: URDF never needs one, and refusing
//!   them rules out entity-expansion bombs whatever the parsers below do with them;
//! - nesting deeper than [`MAX_DEPTH`] elements is rejected, because the XML layers under
//!   urdf-rs recurse once per level and would overflow the stack;
//! - which top-level `<link>` has an `<inertial>` and which `<joint>` has a `<limit>` (urdf-rs
//!   fills absent ones with zeros), plus each joint's `name` and `type` so that an unsupported
//!   type is reported with the joint's name.
//!
//! urdf-rs keeps links in file order and joints in file order (it only moves links before
//! joints), so the i-th `<link>` of the scan is the i-th link urdf-rs returns. Should the counts
//! ever disagree, an all-zero inertial is read as absent and an all-zero limit as absent.

use super::tree::{RawJoint, RawLink, RawMimic, RawRobot};
use super::validate::{field_error, item_error, plain_error, short};
use super::{Inertial, JointKind, Limit, ModelError, Origin};

/// Largest accepted URDF text (bytes). Real arms are well under 1 MB without meshes inline.
pub const MAX_INPUT_BYTES: usize = 64 * 1024 * 1024;
/// Deepest accepted element nesting. URDF itself needs 5 (robot/link/visual/geometry/mesh).
pub const MAX_DEPTH: usize = 64;

/// What the pre-scan learned about one top-level element.
#[derive(Default, Debug)]
struct ScannedJoint {
    name: Option<String>,
    kind: Option<String>,
    has_limit: bool,
}

#[derive(Default, Debug)]
struct Scan {
    link_has_inertial: Vec<bool>,
    joints: Vec<ScannedJoint>,
    /// Byte ranges of elements the dynamics never read (a link's `<visual>` and `<collision>`,
    /// top-level `<gazebo>`, `<transmission>`, `<material>`, ...), removed before urdf-rs sees
    /// the text, so that a simulator extension or a mesh without a file name cannot make a
    /// correct kinematic and inertial description unreadable.
    ignored: Vec<(usize, usize)>,
}

/// Top-level elements kept for urdf-rs: everything else is ignored.
const KEPT_TOP_LEVEL: [&str; 2] = ["link", "joint"];
/// Elements inside `<link>` that are ignored.
const IGNORED_IN_LINK: [&str; 2] = ["visual", "collision"];

/// `xml` without the ignored ranges (sorted and disjoint).
fn without_ranges<'a>(xml: &'a str, ranges: &[(usize, usize)]) -> std::borrow::Cow<'a, str> {
    if ranges.is_empty() {
        return std::borrow::Cow::Borrowed(xml);
    }
    let mut kept = String::with_capacity(xml.len());
    let mut from = 0;
    for &(start, end) in ranges {
        kept.push_str(xml.get(from..start).unwrap_or(""));
        from = end;
    }
    kept.push_str(xml.get(from..).unwrap_or(""));
    std::borrow::Cow::Owned(kept)
}

/// Parses URDF text into the flat link and joint lists, in file order.
pub(crate) fn read(xml: &str, source: &str) -> Result<RawRobot, ModelError> {
    let scan = prescan(xml, source)?;
    for scanned in &scan.joints {
        if let Some(kind) = &scanned.kind {
            check_kind_name(kind, scanned.name.as_deref().unwrap_or("?"), source)?;
        }
    }
    let kinematic_xml = without_ranges(xml, &scan.ignored);
    // The XML layers below urdf-rs are not ours; contain any panic they might raise.
    let parsed = std::panic::catch_unwind(|| urdf_rs::read_from_string(&kinematic_xml));
    let robot = match parsed {
        Ok(Ok(robot)) => robot,
        Ok(Err(e)) => {
            return Err(plain_error(source, &format!("malformed URDF: {e}")));
        }
        Err(_) => {
            return Err(plain_error(
                source,
                "malformed URDF: the XML parser failed on this input",
            ));
        }
    };
    convert(robot, &scan, source)
}

fn check_kind_name(kind: &str, joint: &str, source: &str) -> Result<(), ModelError> {
    match kind.trim() {
        "revolute" | "continuous" | "prismatic" | "fixed" => Ok(()),
        "floating" | "planar" | "spherical" => Err(field_error(
            source,
            "joint",
            joint,
            "type",
            &format!(
                "`{}` joints are not supported (supported: revolute, continuous, prismatic, \
                 fixed; the base is always fixed)",
                kind.trim()
            ),
        )),
        other => Err(field_error(
            source,
            "joint",
            joint,
            "type",
            &format!(
                "unknown joint type `{}` (supported: revolute, continuous, prismatic, fixed)",
                short(other)
            ),
        )),
    }
}

fn convert(robot: urdf_rs::Robot, scan: &Scan, source: &str) -> Result<RawRobot, ModelError> {
    let links_known = scan.link_has_inertial.len() == robot.links.len();
    let joints_known = scan.joints.len() == robot.joints.len();

    let mut links = Vec::with_capacity(robot.links.len());
    for (i, link) in robot.links.into_iter().enumerate() {
        let inertial = convert_inertial(&link.inertial);
        let present = if links_known {
            scan.link_has_inertial.get(i).copied().unwrap_or(true)
        } else {
            !is_all_zero(&inertial)
        };
        links.push(RawLink {
            name: link.name,
            inertial: present.then_some(inertial),
        });
    }

    let mut joints = Vec::with_capacity(robot.joints.len());
    for (j, joint) in robot.joints.into_iter().enumerate() {
        let kind = match joint.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            urdf_rs::JointType::Floating => {
                return Err(unsupported(&joint.name, "floating", source));
            }
            urdf_rs::JointType::Planar => return Err(unsupported(&joint.name, "planar", source)),
            urdf_rs::JointType::Spherical => {
                return Err(unsupported(&joint.name, "spherical", source));
            }
        };
        let mimic = joint.mimic.as_ref().map(|m| RawMimic {
            joint: m.joint.clone(),
            multiplier: m.multiplier.unwrap_or(1.0),
            offset: m.offset.unwrap_or(0.0),
        });
        let limit = Limit {
            lower: joint.limit.lower,
            upper: joint.limit.upper,
            effort: joint.limit.effort,
            velocity: joint.limit.velocity,
        };
        let has_limit = if joints_known {
            scan.joints.get(j).is_some_and(|s| s.has_limit)
        } else {
            joint.limit != urdf_rs::JointLimit::default()
        };
        let (damping, friction) = joint
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        joints.push(RawJoint {
            name: joint.name,
            kind,
            parent: joint.parent.link,
            child: joint.child.link,
            origin: convert_pose(&joint.origin),
            axis: *joint.axis.xyz,
            limit: has_limit.then_some(limit),
            damping,
            friction,
            mimic,
        });
    }

    Ok(RawRobot {
        name: robot.name,
        links,
        joints,
    })
}

fn unsupported(joint: &str, kind: &str, source: &str) -> ModelError {
    field_error(
        source,
        "joint",
        joint,
        "type",
        &format!(
            "`{kind}` joints are not supported (supported: revolute, continuous, prismatic, \
             fixed; the base is always fixed)"
        ),
    )
}

fn convert_pose(pose: &urdf_rs::Pose) -> Origin {
    Origin {
        xyz: *pose.xyz,
        rpy: *pose.rpy,
    }
}

fn convert_inertial(i: &urdf_rs::Inertial) -> Inertial {
    Inertial {
        origin: convert_pose(&i.origin),
        mass: i.mass.value,
        ixx: i.inertia.ixx,
        ixy: i.inertia.ixy,
        ixz: i.inertia.ixz,
        iyy: i.inertia.iyy,
        iyz: i.inertia.iyz,
        izz: i.inertia.izz,
    }
}

fn is_all_zero(i: &Inertial) -> bool {
    let values = [
        i.mass,
        i.ixx,
        i.ixy,
        i.ixz,
        i.iyy,
        i.iyz,
        i.izz,
        i.origin.xyz[0],
        i.origin.xyz[1],
        i.origin.xyz[2],
        i.origin.rpy[0],
        i.origin.rpy[1],
        i.origin.rpy[2],
    ];
    values.iter().all(|v| *v == 0.0)
}

/// One pass over the bytes: comments, CDATA, processing instructions and quoted attribute values
/// are skipped as units, so a `>` or `<` inside them is not mistaken for markup. Malformed text
/// is left for the real parser to report.
fn prescan(xml: &str, source: &str) -> Result<Scan, ModelError> {
    if xml.len() > MAX_INPUT_BYTES {
        return Err(plain_error(
            source,
            &format!(
                "the file is {} bytes, above the limit of {MAX_INPUT_BYTES} bytes",
                xml.len()
            ),
        ));
    }
    for decl in ["<!DOCTYPE", "<!ENTITY"] {
        if xml.contains(decl) {
            return Err(plain_error(
                source,
                &format!(
                    "the URDF contains a `{decl}` declaration; document type and entity \
                     declarations are not accepted (URDF needs none): remove it"
                ),
            ));
        }
    }
    let bytes = xml.as_bytes();
    let mut scan = Scan::default();
    // Local names of the open elements, up to depth 3 (deeper names are not needed).
    let mut stack: Vec<&str> = Vec::new();
    let mut depth: usize = 0;
    // The top-level <link> or <joint> being scanned, for messages.
    let mut owner: (&str, &str) = ("robot", "");
    // Start and depth of the ignored element being skipped.
    let mut ignoring: Option<(usize, usize)> = None;
    // Children already seen in the current <link> or <joint>, and in its <inertial>.
    let mut seen_in_owner: Vec<&str> = Vec::new();
    let mut seen_in_inertial: Vec<&str> = Vec::new();
    let mut pos = 0;
    while let Some(offset) = bytes.get(pos..).and_then(|rest| memchr(b'<', rest)) {
        let start = pos + offset;
        let rest = bytes.get(start..).unwrap_or_default();
        if rest.starts_with(b"<!--") {
            pos = skip_past(bytes, start + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            pos = skip_past(bytes, start + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            pos = skip_past(bytes, start + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            pos = skip_past(bytes, start + 2, b">");
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            if stack.len() > depth {
                stack.truncate(depth);
            }
            pos = skip_past(bytes, start + 2, b">");
            if let Some((from, at_depth)) = ignoring
                && depth == at_depth
            {
                scan.ignored.push((from, pos));
                ignoring = None;
            }
        } else {
            let tag = read_start_tag(xml, start + 1);
            pos = tag.end;
            let local = tag.name.rsplit(':').next().unwrap_or(tag.name);
            let ignored = ignoring.is_none()
                && match depth {
                    1 => !KEPT_TOP_LEVEL.contains(&local),
                    2 => stack.get(1) == Some(&"link") && IGNORED_IN_LINK.contains(&local),
                    _ => false,
                };
            if ignored {
                if tag.self_closing {
                    scan.ignored.push((start, pos));
                } else {
                    ignoring = Some((start, depth));
                }
            }
            if depth == 1 && (local == "link" || local == "joint") {
                owner = (local, tag.attr("name").unwrap_or("?"));
                seen_in_owner.clear();
            }
            if ignoring.is_none() && !ignored && depth >= 2 && owner.0 != "robot" {
                let line = || line_of(xml, start);
                check_numbers(&tag, local, owner, source, line)?;
                // A second <origin>, <inertial>, <axis>, ... would silently replace the first.
                let seen = match depth {
                    2 => Some(&mut seen_in_owner),
                    3 if stack.get(2) == Some(&"inertial") => Some(&mut seen_in_inertial),
                    _ => None,
                };
                if let Some(seen) = seen {
                    if seen.contains(&local) && SINGLE_CHILDREN.contains(&local) {
                        return Err(item_error(
                            source,
                            owner.0,
                            owner.1,
                            &format!(
                                "a second <{local}> element (line {}); URDF allows one",
                                line()
                            ),
                        ));
                    }
                    seen.push(local);
                }
                if depth == 2 && local == "inertial" {
                    seen_in_inertial.clear();
                }
            }
            match (depth, local) {
                (1, "link") => scan.link_has_inertial.push(false),
                (1, "joint") => scan.joints.push(ScannedJoint {
                    name: tag.attr("name").map(str::to_string),
                    kind: tag.attr("type").map(str::to_string),
                    has_limit: false,
                }),
                (2, "inertial") if stack.get(1) == Some(&"link") => {
                    if let Some(last) = scan.link_has_inertial.last_mut() {
                        *last = true;
                    }
                }
                (2, "limit") if stack.get(1) == Some(&"joint") => {
                    if let Some(last) = scan.joints.last_mut() {
                        last.has_limit = true;
                    }
                }
                _ => {}
            }
            if !tag.self_closing {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Err(plain_error(
                        source,
                        &format!(
                            "XML elements are nested more than {MAX_DEPTH} deep (URDF needs 5)"
                        ),
                    ));
                }
                if stack.len() < 3 {
                    stack.push(local);
                }
            }
        }
    }
    Ok(scan)
}

/// Elements that may appear once in their `<link>`, `<joint>` or `<inertial>`.
const SINGLE_CHILDREN: [&str; 12] = [
    "inertial",
    "origin",
    "mass",
    "inertia",
    "axis",
    "parent",
    "child",
    "limit",
    "dynamics",
    "calibration",
    "mimic",
    "safety_controller",
];

/// The numeric attributes of each element the dynamics read, with how many numbers each holds.
const NUMERIC_ATTRIBUTES: [(&str, &[(&str, usize)]); 9] = [
    ("origin", &[("xyz", 3), ("rpy", 3)]),
    ("axis", &[("xyz", 3)]),
    ("mass", &[("value", 1)]),
    (
        "inertia",
        &[
            ("ixx", 1),
            ("ixy", 1),
            ("ixz", 1),
            ("iyy", 1),
            ("iyz", 1),
            ("izz", 1),
        ],
    ),
    (
        "limit",
        &[("lower", 1), ("upper", 1), ("effort", 1), ("velocity", 1)],
    ),
    ("dynamics", &[("damping", 1), ("friction", 1)]),
    ("mimic", &[("multiplier", 1), ("offset", 1)]),
    ("calibration", &[("rising", 1), ("falling", 1)]),
    (
        "safety_controller",
        &[
            ("soft_lower_limit", 1),
            ("soft_upper_limit", 1),
            ("k_position", 1),
            ("k_velocity", 1),
        ],
    ),
];

/// Longest numeral accepted: a longer one carries no more precision, only cost.
pub const MAX_NUMERAL_CHARS: usize = 100;

/// 1-based line of byte `at`.
fn line_of(xml: &str, at: usize) -> usize {
    1 + xml
        .as_bytes()
        .get(..at)
        .unwrap_or_default()
        .iter()
        .filter(|&&c| c == b'\n')
        .count()
}

/// Every numeric attribute holds the right count of numbers, each one a plain decimal numeral
/// (character references such as `&#48;` expanded, as the XML parser will): urdf-rs skips
/// tokens of a vector that do not parse ("0 0 x 1" reads as (0, 0, 1)) and reports a bad scalar
/// without naming the element, so both are refused here with the element and its line.
fn check_numbers(
    tag: &StartTag<'_>,
    local: &str,
    (kind, name): (&str, &str),
    source: &str,
    line: impl Fn() -> usize,
) -> Result<(), ModelError> {
    let Some((_, attributes)) = NUMERIC_ATTRIBUTES.iter().find(|(e, _)| *e == local) else {
        return Ok(());
    };
    for &(attr, count) in attributes.iter() {
        let Some(raw) = tag.attr(attr) else {
            continue;
        };
        let value = unescape(raw);
        let fail = |message: String| {
            Err(field_error(
                source,
                kind,
                name,
                &format!("{local} {attr}"),
                &format!("{message} (line {})", line()),
            ))
        };
        let mut found = 0;
        for token in value.split_whitespace() {
            found += 1;
            if token.chars().count() > MAX_NUMERAL_CHARS {
                return fail(format!(
                    "`{}` is a numeral of {} characters, beyond the limit of {MAX_NUMERAL_CHARS}",
                    short(token),
                    token.chars().count()
                ));
            }
            if token.parse::<f64>().is_err() {
                return fail(format!("`{}` is not a number", short(token)));
            }
        }
        if found != count && !(count == 3 && found == 0) {
            return fail(format!(
                "holds {found} number{}, expected {count}",
                if found == 1 { "" } else { "s" }
            ));
        }
    }
    Ok(())
}

/// `text` with the XML predefined entities and character references expanded (others kept).
fn unescape(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.contains('&') {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find('&') {
        out.push_str(&rest[..at]);
        rest = &rest[at..];
        let Some(end) = rest.find(';').filter(|&e| e <= 12) else {
            out.push('&');
            rest = &rest[1..];
            continue;
        };
        let entity = &rest[1..end];
        let decoded = match entity {
            "amp" => Some('&'),
            "lt" => Some('<'),
            "gt" => Some('>'),
            "quot" => Some('"'),
            "apos" => Some('\''),
            _ => entity
                .strip_prefix("#x")
                .map(|h| u32::from_str_radix(h, 16))
                .or_else(|| entity.strip_prefix('#').map(str::parse::<u32>))
                .and_then(Result::ok)
                .and_then(char::from_u32),
        };
        match decoded {
            Some(c) => {
                out.push(c);
                rest = &rest[end + 1..];
            }
            None => {
                out.push('&');
                rest = &rest[1..];
            }
        }
    }
    out.push_str(rest);
    std::borrow::Cow::Owned(out)
}

struct StartTag<'a> {
    name: &'a str,
    /// Raw text between the name and the closing `>`.
    attrs: &'a str,
    self_closing: bool,
    /// Byte index just past the tag.
    end: usize,
}

impl<'a> StartTag<'a> {
    /// The value of attribute `key` (raw, entities not expanded), if present.
    fn attr(&self, key: &str) -> Option<&'a str> {
        let b = self.attrs.as_bytes();
        let mut i = 0;
        while i < b.len() {
            while b.get(i).is_some_and(|c| c.is_ascii_whitespace()) {
                i += 1;
            }
            let name_start = i;
            while b
                .get(i)
                .is_some_and(|&c| c != b'=' && !c.is_ascii_whitespace() && c != b'/')
            {
                i += 1;
            }
            let name = self.attrs.get(name_start..i)?;
            while b.get(i).is_some_and(|c| c.is_ascii_whitespace()) {
                i += 1;
            }
            if b.get(i) != Some(&b'=') {
                i += 1;
                continue;
            }
            i += 1;
            while b.get(i).is_some_and(|c| c.is_ascii_whitespace()) {
                i += 1;
            }
            let quote = *b.get(i)?;
            if quote != b'"' && quote != b'\'' {
                return None;
            }
            let value_start = i + 1;
            let len = memchr(quote, b.get(value_start..)?)?;
            if name == key {
                return self.attrs.get(value_start..value_start + len);
            }
            i = value_start + len + 1;
        }
        None
    }
}

/// Reads a start tag whose name begins at `from` (just after `<`).
fn read_start_tag(xml: &str, from: usize) -> StartTag<'_> {
    let b = xml.as_bytes();
    let mut i = from;
    while b
        .get(i)
        .is_some_and(|&c| !c.is_ascii_whitespace() && c != b'>' && c != b'/')
    {
        i += 1;
    }
    let name = xml.get(from..i).unwrap_or("");
    let attrs_start = i;
    let mut quote: Option<u8> = None;
    while let Some(&c) = b.get(i) {
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == b'"' || c == b'\'' => quote = Some(c),
            None if c == b'>' => break,
            None => {}
        }
        i += 1;
    }
    let self_closing = i > attrs_start && b.get(i - 1) == Some(&b'/');
    let attrs = xml.get(attrs_start..i).unwrap_or("");
    StartTag {
        name,
        attrs,
        self_closing,
        end: (i + 1).min(b.len()),
    }
}

/// Index just past the first `pattern` at or after `from` (end of input when absent).
fn skip_past(bytes: &[u8], from: usize, pattern: &[u8]) -> usize {
    let Some(hay) = bytes.get(from..) else {
        return bytes.len();
    };
    hay.windows(pattern.len())
        .position(|w| w == pattern)
        .map_or(bytes.len(), |p| from + p + pattern.len())
}

fn memchr(needle: u8, hay: &[u8]) -> Option<usize> {
    hay.iter().position(|&c| c == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prescan_sees_inertials_limits_and_skips_comments() {
        let xml = r#"<robot name="r">
            <!-- <link name="fake"><inertial/></link> -->
            <link name="a"><inertial><mass value="1"/></inertial></link>
            <link name="b"/>
            <link name="c" note='x > y'><visual/></link>
            <joint name="j" type="revolute"><limit lower="0" upper="1" velocity="1"/></joint>
            <joint name='k' type='fixed'/>
        </robot>"#;
        let scan = prescan(xml, "t.urdf").unwrap();
        assert_eq!(scan.link_has_inertial, vec![true, false, false]);
        assert_eq!(scan.joints.len(), 2);
        assert_eq!(scan.joints[0].name.as_deref(), Some("j"));
        assert_eq!(scan.joints[0].kind.as_deref(), Some("revolute"));
        assert!(scan.joints[0].has_limit);
        assert_eq!(scan.joints[1].name.as_deref(), Some("k"));
        assert!(!scan.joints[1].has_limit);
    }

    #[test]
    fn geometry_and_extensions_are_ignored() {
        let xml = r#"<robot name="r">
            <material name="m"/>
            <link name="a"><visual><geometry><mesh/></geometry><origin xyz="x"/></visual>
              <inertial><mass value="1"/>
              <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial><collision/></link>
            <gazebo reference="a"><sensor><frame>child</frame></sensor></gazebo>
            <joint name="j" type="fixed"><parent link="a"/><child link="b"/></joint>
            <link name="b"/>
        </robot>"#;
        let scan = prescan(xml, "t.urdf").unwrap();
        let kept = without_ranges(xml, &scan.ignored);
        for gone in [
            "material",
            "visual",
            "mesh",
            "collision",
            "gazebo",
            "sensor",
        ] {
            assert!(!kept.contains(gone), "{gone} left in {kept}");
        }
        for staying in ["<inertial>", "<joint name=\"j\"", "<link name=\"b\"/>"] {
            assert!(kept.contains(staying), "{staying} missing from {kept}");
        }
        let robot = read(xml, "t.urdf").unwrap();
        assert_eq!(robot.links.len(), 2);
    }

    #[test]
    fn prescan_bounds_depth() {
        let xml = format!("<robot>{}{}</robot>", "<a>".repeat(100), "</a>".repeat(100));
        let err = prescan(&xml, "deep.urdf").unwrap_err();
        assert!(err.message.contains("nested"), "{err}");
    }
}
