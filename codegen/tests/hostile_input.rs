//! Hostile and careless input: every reproducer gives a clear error naming the file and the
//! entry (or the correct result), in bounded time and memory, from the library (`Spec`,
//! `Builder`) and from the CLI. The limits are listed in docs/limits.md.

use dynreg_codegen::model::{parse_urdf, printable};
use dynreg_codegen::numeric::Robot;
use dynreg_codegen::spec::{limits, parse_polynomial};
use dynreg_codegen::{Builder, Spec};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const PLANAR2_URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/planar2/robot.urdf");

fn dynreg(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynreg"))
        .args(args)
        .output()
        .expect("the dynreg binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A fresh folder holding a copy of the planar2 URDF as `robot.urdf`.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("hostile_input")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    std::fs::copy(PLANAR2_URDF, dir.join("robot.urdf")).expect("URDF copied");
    dir
}

/// planar2 with `extra` appended to its spec, written as `robot.toml` in its own folder.
fn planar2_spec(name: &str, extra: &str) -> PathBuf {
    let dir = scratch(name);
    let text = format!(
        "urdf = \"robot.urdf\"\nbase = \"base_link\"\ntip = \"tip\"\n\
         gravity = [0.0, -9.81, 0.0]\n{extra}"
    );
    let path = dir.join("robot.toml");
    std::fs::write(&path, text).expect("spec written");
    path
}

/// The spec fails the same way from `Builder` and from `dynreg generate`, naming the file and
/// every fragment.
fn refused_everywhere(spec: &Path, fragments: &[&str]) {
    let out_dir = spec.parent().expect("folder").join("out");
    let from_builder = Builder::new()
        .spec(spec)
        .out_dir(&out_dir)
        .quiet()
        .generate()
        .expect_err("Builder refuses the spec")
        .to_string();
    let cli = dynreg(&["generate", spec.to_str().expect("UTF-8 path")]);
    assert_eq!(cli.status.code(), Some(1), "the CLI refuses the spec");
    let from_cli = stderr(&cli);
    for message in [&from_builder, &from_cli] {
        assert!(
            message.contains(&spec.display().to_string()),
            "no file named: {message}"
        );
        for fragment in fragments {
            assert!(
                message.contains(fragment),
                "{fragment:?} missing: {message}"
            );
        }
    }
    assert!(!out_dir.exists(), "nothing is written for a refused spec");
}

fn bind(field: &str, value: &str) -> String {
    format!("[[bind]]\nlink = \"link2\"\nfield = \"{field}\"\nvalue = \"{value}\"\n")
}

const L2: &str = "[[symbol]]\nname = \"l2\"\nnominal = 2.0\n";

#[test]
fn deep_parentheses_are_refused_without_overflowing_the_stack() {
    let deep = format!("{}l2{}", "(".repeat(10_000), ")".repeat(10_000));
    let spec = planar2_spec("deep_parentheses", &format!("{L2}{}", bind("mass", &deep)));
    refused_everywhere(
        &spec,
        &[
            "[[bind]] link \"link2\" field \"mass\"",
            "parentheses nested deeper than 256",
        ],
    );
    // At the limit the expression is fine.
    let ok = format!("{}l2{}", "(".repeat(256), ")".repeat(256));
    let lookup = |n: &str| (n == "l2").then_some(0u16);
    assert_eq!(
        parse_polynomial(&ok, &lookup).expect("256 levels parse"),
        parse_polynomial("l2", &lookup).expect("l2")
    );
}

#[test]
fn long_runs_of_unary_signs_are_read_in_a_loop() {
    let lookup = |n: &str| (n == "l2").then_some(0u16);
    let even = format!("{}l2", "-".repeat(50_000));
    let odd = format!("{}l2", "-".repeat(50_001));
    let l2 = parse_polynomial("l2", &lookup).expect("l2");
    assert_eq!(parse_polynomial(&even, &lookup).expect("even"), l2);
    assert_eq!(
        parse_polynomial(&odd, &lookup).expect("odd"),
        l2.scale(-1.0)
    );
    // Through a whole spec too: the bound value is l2 itself.
    let spec = planar2_spec("unary_signs", &format!("{L2}{}", bind("mass", &even)));
    let (spec, _) = Spec::load(&spec).expect("50,000 signs are accepted");
    assert_eq!(spec.symbols.len(), 1);
}

#[test]
fn exponents_beyond_the_degree_limit_are_refused_not_wrapped() {
    let spec = planar2_spec(
        "wrapping_exponent",
        &format!("{L2}{}", bind("mass", "((l2^64)^64)^16")),
    );
    refused_everywhere(
        &spec,
        &["field \"mass\"", "degree 4096, beyond the limit of 64"],
    );
    let lookup = |n: &str| (n == "l2").then_some(0u16);
    let e = parse_polynomial("l2^40 * l2^40", &lookup).expect_err("degree 80");
    assert!(e.contains("degree 80"), "{e}");
    let p = parse_polynomial("l2^64", &lookup).expect("degree 64 is the limit");
    assert_eq!(p.terms.keys().next(), Some(&vec![(0u16, 64u16)]));
}

#[test]
fn expansion_is_bounded_before_any_syntax_error() {
    let lookup = |n: &str| {
        ["s", "c", "a", "b", "l2"]
            .iter()
            .position(|k| *k == n)
            .map(|i| i as u16)
    };
    // 24 s before: now the degree limit stops the expansion at the second power.
    let e = parse_polynomial("(((s+c)^64+++c)^64-", &lookup).expect_err("refused");
    assert!(e.contains("beyond the limit of 64"), "{e}");
    // Minutes before: the inner power already passes the term limit.
    let e = parse_polynomial("((a+b+l2)^64)^8", &lookup).expect_err("refused");
    assert!(e.contains("more than 1024 terms"), "{e}");
    // Within the degree limit, the term count is the bound: (a+b+l2)^64 has 2145 terms.
    let e = parse_polynomial("(a+b+l2)^64", &lookup).expect_err("refused");
    assert!(e.contains("more than 1024 terms"), "{e}");
    let p = parse_polynomial("(a+b)^20", &lookup).expect("21 terms");
    assert_eq!(p.terms.len(), 21);
    assert_eq!(p.terms[&vec![(2u16, 10u16), (3, 10)]], 184_756.0);
}

#[test]
fn symbol_count_is_bounded() {
    let mut extra = String::new();
    for i in 0..=limits::MAX_SYMBOLS {
        extra.push_str(&format!("[[symbol]]\nname = \"s{i}\"\nnominal = 1.0\n"));
    }
    let spec = planar2_spec("many_symbols", &extra);
    let e = Spec::load(&spec).expect_err("refused").to_string();
    assert!(e.contains("at most 4096 symbols"), "{e}");
    // One bind summing 1000 symbols resolves (a long sum is linear).
    let mut extra = String::new();
    for i in 0..1000 {
        extra.push_str(&format!("[[symbol]]\nname = \"s{i}\"\nnominal = 0.001\n"));
    }
    let sum: Vec<String> = (0..1000).map(|i| format!("s{i}")).collect();
    extra.push_str(&bind("mass", &sum.join(" + ")));
    let (spec, _) = Spec::load(&planar2_spec("long_sum", &extra)).expect("resolves");
    assert_eq!(spec.symbols.len(), 1000);
}

#[test]
fn spec_magnitudes_are_bounded() {
    let cases: [(&str, String, &[&str]); 7] = [
        (
            "gravity",
            String::new(),
            &["field `gravity`", "beyond the limit of 1e12"],
        ),
        (
            "payload_xyz",
            "[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = 1.0\nxyz = [1e300, 0, 0]\n"
                .to_string(),
            &["[[payload]] \"box\" field `xyz`", "1e300"],
        ),
        (
            "payload_mass",
            "[[payload]]\nname = \"box\"\nlink = \"link2\"\nmass = 1e300\n".to_string(),
            &["[[payload]] \"box\" field `mass`", "beyond the limit"],
        ),
        (
            "nominal",
            "[[symbol]]\nname = \"l2\"\nnominal = 1e308\n".to_string() + &bind("mass", "l2"),
            &["symbol \"l2\" field `nominal`", "beyond the limit"],
        ),
        (
            "coefficient",
            format!("{L2}{}", bind("mass", "1e300 * l2")),
            &["field \"mass\"", "the number \"1e300\" is beyond the limit"],
        ),
        (
            "product",
            format!("{L2}{}", bind("mass", "(1e12*l2)^2")),
            &[
                "field \"mass\"",
                "a coefficient of the expanded expression: 1e24 is beyond",
            ],
        ),
        (
            "at_nominal",
            "[[symbol]]\nname = \"l2\"\nnominal = 1e12\n".to_string() + &bind("mass", "l2^2"),
            &[
                "link \"link2\"",
                "at the nominal values 1e24 is beyond the limit",
            ],
        ),
    ];
    for (name, extra, fragments) in cases {
        let spec = if name == "gravity" {
            let dir = scratch(name);
            let path = dir.join("robot.toml");
            std::fs::write(
                &path,
                "urdf = \"robot.urdf\"\ntip = \"tip\"\ngravity = [1e308, 1e308, 1e308]\n",
            )
            .expect("written");
            path
        } else {
            planar2_spec(name, &extra)
        };
        refused_everywhere(&spec, fragments);
    }
}

#[test]
fn generated_code_never_holds_a_non_finite_constant() {
    assert!(limits::check_source("const X: f64 = f64::NAN;", "x.toml").is_err());
    assert!(limits::check_source("const X: f32 = f32::NEG_INFINITY;", "x.toml").is_err());
    assert!(limits::check_source("const X: f64 = 1.0;", "x.toml").is_ok());
    let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for entry in std::fs::read_dir(robots).expect("robots folder") {
        let spec = entry.expect("entry").path().join("robot.toml");
        if spec.is_file() {
            let source = dynreg_codegen::generate_to_string(&spec).expect("generates");
            assert!(
                limits::check_source(&source, "robot").is_ok(),
                "{}",
                spec.display()
            );
        }
    }
}

#[test]
fn oversized_and_endless_inputs_are_cut_off_while_reading() {
    // A spec past 1 MiB (a comment, so only the size is wrong).
    let dir = scratch("big_spec");
    let spec = dir.join("robot.toml");
    let mut text = String::from("urdf = \"robot.urdf\"\ntip = \"tip\"\n#");
    text.push_str(&"x".repeat(limits::MAX_SPEC_BYTES as usize));
    std::fs::write(&spec, text).expect("written");
    refused_everywhere(
        &spec,
        &["spec file larger than 1048576 bytes (1 MiB), the limit"],
    );
    #[cfg(unix)]
    {
        let out = dynreg(&["inspect", "/dev/zero"]);
        assert_eq!(out.status.code(), Some(1));
        assert!(stderr(&out).contains("/dev/zero: URDF larger than 67108864 bytes (64 MiB)"));
        let out = dynreg(&["generate", "/dev/zero"]);
        assert!(
            stderr(&out).contains("/dev/zero: spec file larger than"),
            "{}",
            stderr(&out)
        );
        let out = dynreg(&["eval", PLANAR2_URDF, "--points", "/dev/zero"]);
        assert!(
            stderr(&out).contains("/dev/zero: points file larger than 16777216 bytes (16 MiB)"),
            "{}",
            stderr(&out)
        );
    }
}

/// One revolute joint about z, then `fixed` fixed joints of 1 mm along x, each child 1 g.
fn fixed_chain(fixed: usize) -> String {
    let mut xml = String::from(
        "<robot name=\"chain\"><link name=\"base\"/>\
         <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"l0\"/>\
         <axis xyz=\"0 0 1\"/></joint>\
         <link name=\"l0\"><inertial><mass value=\"1\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
    );
    for i in 1..=fixed {
        xml.push_str(&format!(
            "<joint name=\"f{i}\" type=\"fixed\"><origin xyz=\"0.001 0 0\"/>\
             <parent link=\"l{}\"/><child link=\"l{i}\"/></joint>\
             <link name=\"l{i}\"><inertial><mass value=\"0.001\"/>\
             <inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/></inertial></link>",
            i - 1
        ));
    }
    xml + "</robot>"
}

#[test]
fn a_20000_link_fixed_chain_is_evaluated_correctly() {
    let n = 20_000;
    let model = parse_urdf(&fixed_chain(n), "chain.urdf").expect("valid");
    let robot = Robot::new(&model, [0.0, 0.0, -9.81]).expect("robot");
    let q = 0.7f64;
    let tip = robot.frame_pose(&[q], &format!("l{n}")).expect("tip frame");
    let reach = n as f64 * 0.001;
    let expected = [reach * q.cos(), reach * q.sin(), 0.0];
    for (got, want) in tip.translation.vector.iter().zip(expected) {
        assert!((got - want).abs() < 1e-9, "{tip}");
    }
    // Body: 1 kg at the origin plus 1 g at every 1 mm along x.
    let body = &model.body_params()[0];
    assert!((body.mass - (1.0 + n as f64 * 0.001)).abs() < 1e-9);
    let first_moment: f64 = (1..=n).map(|i| 0.001 * 0.001 * i as f64).sum();
    assert!((body.first_moment.x - first_moment).abs() < 1e-9 * first_moment);
    // Gravity along −z about a z axis gives no torque; the inertia about z is 1 + Σ m r².
    let izz: f64 = 1.0
        + (1..=n)
            .map(|i| 0.001 * (0.001 * i as f64).powi(2))
            .sum::<f64>();
    let m = robot.mass_matrix(&[q]);
    assert!((m[(0, 0)] - izz).abs() < 1e-9 * izz, "{m}");
    let report = dynreg_codegen::cli::inspect::report(&model);
    assert!(
        report.contains("20002 links, 20001 joints"),
        "{}",
        &report[..200]
    );
}

#[test]
fn eval_refuses_more_joints_than_it_can_print() {
    let dir = scratch("eval_joints");
    let mut xml = String::from("<robot name=\"long\"><link name=\"l0\"/>");
    for i in 1..=600 {
        xml.push_str(&format!(
            "<joint name=\"j{i}\" type=\"continuous\"><parent link=\"l{}\"/>\
             <child link=\"l{i}\"/><axis xyz=\"0 0 1\"/></joint>\
             <link name=\"l{i}\"><inertial><mass value=\"1\"/>\
             <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>",
            i - 1
        ));
    }
    xml.push_str("</robot>");
    let urdf = dir.join("long.urdf");
    std::fs::write(&urdf, xml).expect("written");
    let points = dir.join("points.json");
    std::fs::write(&points, "{\"points\": []}").expect("written");
    let out = dynreg(&[
        "eval",
        urdf.to_str().unwrap(),
        "--points",
        points.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(
        e.contains("long.urdf: 600 degrees of freedom; eval handles at most 512"),
        "{e}"
    );
    // Points × n² bounded too: 200,000 points of planar2 would print 14.8 million numbers.
    let planar = dir.join("many.json");
    let point = "{\"q\": [0, 0], \"v\": [0, 0], \"a\": [0, 0]}";
    let many = vec![point; 200_000].join(",");
    std::fs::write(&planar, format!("{{\"points\": [{many}]}}")).expect("written");
    let out = dynreg(&["eval", PLANAR2_URDF, "--points", planar.to_str().unwrap()]);
    let e = stderr(&out);
    assert!(
        e.contains("many.json: 200000 points of 2 joints would print"),
        "{e}"
    );
}

#[test]
fn eval_names_the_points_file_when_the_result_is_not_finite() {
    let dir = scratch("eval_inf");
    let points = dir.join("points.json");
    std::fs::write(
        &points,
        "{\"points\": [{\"q\": [0, 0], \"v\": [1e300, 1e300], \"a\": [0, 0]}]}",
    )
    .expect("written");
    let out = dynreg(&["eval", PLANAR2_URDF, "--points", points.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(
        e.contains("points.json: points[0]: the result is not finite"),
        "{e}"
    );
}

#[test]
fn inspect_refuses_a_spec_for_another_urdf() {
    let dir = scratch("inspect_other");
    let other = dir.join("other.urdf");
    std::fs::write(&other, fixed_chain(2)).expect("written");
    let spec = dir.join("robot.toml");
    let text = "urdf = \"robot.urdf\"\ntip = \"tip\"\n[[link]]\nname = \"link2\"\nuncertain = [\"mass\"]\n";
    std::fs::write(&spec, text).expect("written");
    let out = dynreg(&[
        "inspect",
        other.to_str().unwrap(),
        "--spec",
        spec.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.contains("the spec describes"), "{e}");
    assert!(e.contains("not ") && e.contains("other.urdf"), "{e}");
    // The spec's own URDF, through another path, is fine.
    let same = dir.join(".").join("robot.urdf");
    let out = dynreg(&[
        "inspect",
        same.to_str().unwrap(),
        "--spec",
        spec.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
}

/// A two-link URDF with `joint_extra` inside the joint and `link_extra` inside link `l1`.
fn small_urdf(joint_extra: &str, link_extra: &str) -> String {
    format!(
        "<robot name=\"r\">\n<link name=\"base\"/>\n\
         <joint name=\"j1\" type=\"continuous\">\n<parent link=\"base\"/>\n<child link=\"l1\"/>\n\
         {joint_extra}\n</joint>\n\
         <link name=\"l1\">\n{link_extra}\n</link>\n</robot>\n"
    )
}

const INERTIAL: &str = "<inertial><mass value=\"1\"/>\
     <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>";

fn urdf_error(xml: &str) -> String {
    parse_urdf(xml, "t.urdf").expect_err("refused").to_string()
}

#[test]
fn urdf_messages_name_the_element_and_its_line() {
    let bad_mass = small_urdf(
        "<axis xyz=\"0 0 1\"/>",
        "<inertial><mass value=\"heavy\"/>\
         <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>",
    );
    let e = urdf_error(&bad_mass);
    assert!(
        e.contains("t.urdf: link `l1`: field `mass value`: `heavy` is not a number (line 9)"),
        "{e}"
    );
    let e = urdf_error(&small_urdf("<axis xyz=\"0 1\"/>", INERTIAL));
    assert!(
        e.contains("joint `j1`: field `axis xyz`: holds 2 numbers, expected 3 (line 6)"),
        "{e}"
    );
    let e = urdf_error(&small_urdf(
        "<origin xyz=\"0 0 1\"/><origin xyz=\"0 0 2\"/>",
        INERTIAL,
    ));
    assert!(
        e.contains("joint `j1`: a second <origin> element (line 6)"),
        "{e}"
    );
    let e = urdf_error(&small_urdf("", &format!("{INERTIAL}\n{INERTIAL}")));
    assert!(
        e.contains("link `l1`: a second <inertial> element (line 10)"),
        "{e}"
    );
    let e = urdf_error(&small_urdf(
        "",
        "<inertial><mass value=\"1\"/><mass value=\"2\"/></inertial>",
    ));
    assert!(e.contains("link `l1`: a second <mass> element"), "{e}");
    let long = format!("5.{}", "0".repeat(1_000_000));
    let e = urdf_error(&small_urdf(
        "",
        &format!(
            "<inertial><mass value=\"{long}\"/>\
             <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"
        ),
    ));
    assert!(
        e.contains("a numeral of 1000002 characters, beyond the limit of 100"),
        "{e}"
    );
}

#[test]
fn character_references_in_numbers_are_legal_xml() {
    let xml = small_urdf(
        "<origin xyz=\"&#48; 0 &#x31;\"/><axis xyz=\"0 0 1\"/>",
        INERTIAL,
    );
    let model = parse_urdf(&xml, "t.urdf").expect("legal XML is read");
    assert_eq!(model.joints[0].origin.xyz, [0.0, 0.0, 1.0]);
}

#[test]
fn names_with_bidirectional_controls_are_escaped_when_printed() {
    assert_eq!(printable("a\u{202e}b"), "a\\u{202e}b");
    assert_eq!(printable("plain_name"), "plain_name");
    let xml = small_urdf("<axis xyz=\"0 0 1\"/>", INERTIAL).replace("l1", "l\u{202e}1");
    let model = parse_urdf(&xml, "t.urdf").expect("valid");
    let report = dynreg_codegen::cli::inspect::report(&model);
    assert!(!report.contains('\u{202e}'), "raw U+202E printed");
    assert!(report.contains("l\\u{202e}1"), "{report}");
    let e = urdf_error(&xml.replace("value=\"1\"", "value=\"x\""));
    assert!(!e.contains('\u{202e}') && e.contains("l\\u{202e}1"), "{e}");
}

/// Values finite in f64 but beyond f32's range: the single-precision twins would hold
/// `f32::INFINITY`. Refused by the check on the derived model, before emission, with a message
/// that says why. The spec is the one a fuzzer found (`generate` target), on its robot.
#[test]
fn constants_beyond_single_precision_are_refused_before_emission() {
    let dir = scratch("beyond_f32");
    std::fs::write(dir.join("robot.urdf"), dynreg_codegen::fuzzing::FUZZ_URDF).expect("URDF");
    let spec = dir.join("robot.toml");
    std::fs::write(&spec, BEYOND_F32_SPEC).expect("spec written");
    refused_everywhere(&spec, &["beyond single precision's range", "too large"]);
}

const BEYOND_F32_SPEC: &str = r#"urdf = "robot.urdf"
tip = "l3"
gravity = [0.5, 3.25, 1e12]
[[joint]]
name = "j2"
viscous = -0.0
uncertain = ["origin.z"]
[[payload]]
name = "p1"
link = "tip"
mass = 0
xyz = [1e-3, 0, -0.0]
uncertain = ["mass"]
[[link]]
name = "l2"
uncertain = ["iyz"]
[[joint]]
name = "j1"
viscous = 3.25
uncertain = ["origin.z"]
[[bind]]
link = "l1"
field = "com.pitch"
sin = "l2.iyz^64 * 1e-3^64 + (j1.origin.z + 1)"
cos = "0^2"
"#;
