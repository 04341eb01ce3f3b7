//! Hostile input: handled in bounded time and memory, never a panic.

use dynreg_codegen::model::parse_urdf;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Generous: only guards against pathological (quadratic or worse) behaviour.
const SANITY: Duration = Duration::from_secs(10);

fn chain(n: usize) -> String {
    let mut xml = String::from("<robot name=\"chain\"><link name=\"l0\"/>");
    for i in 1..=n {
        xml.push_str(&format!(
            "<joint name=\"j{i}\" type=\"revolute\"><origin xyz=\"0 0 0.1\" rpy=\"0.1 0 0\"/>\
             <parent link=\"l{}\"/><child link=\"l{i}\"/><axis xyz=\"0 1 0\"/>\
             <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\
             <link name=\"l{i}\"><inertial><origin xyz=\"0 0 0.05\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>\
             </inertial></link>",
            i - 1
        ));
    }
    xml.push_str("</robot>");
    xml
}

#[test]
fn ten_thousand_link_chain() {
    let xml = chain(10_000);
    let start = Instant::now();
    let model = match parse_urdf(&xml, "chain.urdf") {
        Ok(model) => model,
        Err(e) => panic!("{e}"),
    };
    let elapsed = start.elapsed();
    assert_eq!(model.links.len(), 10_001);
    assert_eq!(model.dofs.len(), 10_000);
    assert_eq!(model.links[10_000].name, "l10000");
    assert_eq!(model.links[10_000].body, Some(9_999));
    assert!(elapsed < SANITY, "took {elapsed:?}");
    println!("10,000-link chain parsed and validated in {elapsed:?}");
}

#[test]
fn ten_thousand_fixed_joints_in_a_row() {
    let xml = chain(10_000)
        .replace("type=\"revolute\"", "type=\"fixed\"")
        .replacen(
            "<joint name=\"j1\" type=\"fixed\"",
            "<joint name=\"j1\" type=\"revolute\"",
            1,
        );
    let start = Instant::now();
    let model = match parse_urdf(&xml, "fixed_chain.urdf") {
        Ok(model) => model,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(model.dofs.len(), 1);
    assert!(model.links.iter().skip(1).all(|l| l.body == Some(0)));
    assert!(start.elapsed() < SANITY, "took {:?}", start.elapsed());
}

#[test]
fn entity_bomb_is_refused_before_parsing() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/urdf/entity_bomb.urdf");
    let start = Instant::now();
    let Err(e) = dynreg_codegen::model::load_urdf(&path) else {
        panic!("entity bomb accepted");
    };
    assert!(start.elapsed() < SANITY);
    let text = e.to_string();
    assert!(text.contains("entity_bomb.urdf"), "{text}");
    assert!(text.contains("<!DOCTYPE"), "{text}");
    // An entity declaration without DOCTYPE is refused too.
    let Err(e) = parse_urdf(
        "<robot name=\"r\"><!ENTITY a \"b\"><link name=\"a\"/></robot>",
        "e.urdf",
    ) else {
        panic!("entity accepted");
    };
    assert!(e.message.contains("<!ENTITY"), "{e}");
}

#[test]
fn undeclared_entity_is_an_error_not_an_expansion() {
    let Err(e) = parse_urdf(
        "<robot name=\"&lol9;\"><link name=\"a\"/></robot>",
        "ent.urdf",
    ) else {
        panic!("undeclared entity accepted");
    };
    assert!(e.message.contains("malformed URDF"), "{e}");
}

#[test]
fn deep_nesting_is_refused() {
    let depth = 200_000;
    let xml = format!(
        "<robot name=\"r\"><link name=\"a\"><visual>{}{}</visual></link></robot>",
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    );
    let start = Instant::now();
    let Err(e) = parse_urdf(&xml, "deep.urdf") else {
        panic!("deep nesting accepted");
    };
    assert!(start.elapsed() < SANITY);
    assert!(e.message.contains("nested more than"), "{e}");
    // Inside a joint too (urdf-rs keeps unknown children of joints).
    let xml = format!(
        "<robot name=\"r\"><link name=\"a\"/><joint name=\"j\" type=\"fixed\">{}{}</joint></robot>",
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    );
    assert!(parse_urdf(&xml, "deep2.urdf").is_err());
}

#[test]
fn one_megabyte_attribute() {
    let big = "x".repeat(1 << 20);
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\" note=\"{big}\"/><joint name=\"j\" type=\"revolute\">\
         <parent link=\"base\"/><child link=\"{big}\"/>\
         <limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\
         <link name=\"a\"><inertial><mass value=\"1\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link></robot>"
    );
    let start = Instant::now();
    let Err(e) = parse_urdf(&xml, "bigattr.urdf") else {
        panic!("unknown 1 MB child accepted");
    };
    assert!(start.elapsed() < SANITY, "took {:?}", start.elapsed());
    assert!(
        e.message.contains("joint `j`: field `child`"),
        "{}",
        &e.message[..200]
    );
    // The link name in the message is the whole name: messages may be long but are bounded by
    // the input. A 1 MB number is refused by the float parser.
    let number = format!("1{}", "0".repeat(1 << 20));
    let xml = format!(
        "<robot name=\"r\"><link name=\"base\"><inertial><mass value=\"{number}\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link></robot>"
    );
    let start = Instant::now();
    let Err(e) = parse_urdf(&xml, "bignum.urdf") else {
        panic!("1 MB number accepted");
    };
    assert!(start.elapsed() < SANITY);
    assert!(
        e.message.contains("link `base`"),
        "{}",
        &e.message[..e.message.len().min(200)]
    );
}

#[test]
fn garbage_never_panics() {
    let inputs = [
        "<",
        "<robot",
        "<robot name='a'><link name='b'/><joint name='j' type='revolute'><parent link='b'/>",
        "<robot><link name='a'><inertial><mass value='x'/></inertial></link></robot>",
        "<robot><link/></robot>",
        "<robot><joint name='j'/></robot>",
        "<a:robot xmlns:a='u'><a:link name='x'/></a:robot>",
        "<robot><b:link name='x'/></robot>",
        "<?xml version='1.0'?><robot name='r'><link name='a'/>",
        "<robot name='r'><link name='a'/></robot><robot/>",
        "\u{feff}<robot name='r'><link name='a'/></robot>",
        "<robot name='r'><![CDATA[<link name='x'>]]><link name='a'/></robot>",
        "<robot name='r'><link name='a'><inertial><origin xyz='1 2'/><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link></robot>",
    ];
    for input in inputs {
        let _ = parse_urdf(input, "garbage.urdf");
    }
}
