//! A URDF whose names try to inject code (tests/specs/hostile/): build.rs generated it and this
//! crate compiled it, so the names cannot have broken the syntax; here we check that they come
//! through exactly, only as string literals, and that the model still computes the right thing.

mod support;

use dynreg::{Manipulator, PhysicalParameters, Vector};
use dynreg_tests::hostile::Hostile;
use proc_macro2::{TokenStream, TokenTree};
use support::{Oracle, Rng, TOL, assert_close, load};

const JOINTS: [&str; 2] = ["j1\"); panic!(\"joint */", "j2 '\\u{0}' //! doc"];
const ARM: &str = "arm\"); panic!(\"link\n#[cfg(any())]";
const PAYLOAD: &str = "load */ \"); }";

fn spec_path() -> std::path::PathBuf {
    std::path::Path::new(support::REPO).join("tests/specs/hostile/robot.toml")
}

#[test]
fn names_come_through_exactly() {
    assert_eq!(Hostile::JOINT_NAMES, JOINTS);
    assert_eq!(Hostile::NAME, "hostile");
    let expected_params = [
        format!("{ARM}.mass*{ARM}.com.x^2"),
        format!("{PAYLOAD}.mass"),
        format!("{}.viscous", JOINTS[0]),
        format!("{}.coulomb", JOINTS[0]),
    ];
    assert_eq!(Hostile::PARAM_NAMES.map(String::from), expected_params);
    assert_eq!(
        Hostile::SYMBOL_NAMES.map(String::from),
        [
            format!("{ARM}.mass"),
            format!("{ARM}.com.x"),
            format!("{PAYLOAD}.mass"),
            format!("{}.viscous", JOINTS[0]),
            format!("{}.coulomb", JOINTS[0]),
        ]
    );
}

fn walk(stream: TokenStream, idents: &mut Vec<String>, literals: &mut Vec<String>) {
    for tree in stream {
        match tree {
            TokenTree::Group(g) => walk(g.stream(), idents, literals),
            TokenTree::Ident(i) => idents.push(i.to_string()),
            TokenTree::Literal(l) => literals.push(l.to_string()),
            TokenTree::Punct(_) => {}
        }
    }
}

#[test]
fn names_reach_the_code_only_as_escaped_literals() {
    let source = dynreg_codegen::generate_to_string(spec_path()).unwrap_or_else(|e| panic!("{e}"));
    let stream: TokenStream = source.parse().expect("the generated file tokenizes");
    let (mut idents, mut literals) = (Vec::new(), Vec::new());
    walk(stream, &mut idents, &mut literals);
    for injected in ["panic", "cfg", "any", "raw"] {
        assert!(
            !idents.iter().any(|i| i == injected),
            "the identifier `{injected}` of a hostile name reached the code"
        );
    }
    for name in JOINTS.iter().chain([&ARM]) {
        let literal = proc_macro2::Literal::string(name).to_string();
        assert!(
            literals
                .iter()
                .any(|l| *l == literal || l.contains(&literal[1..literal.len() - 1])),
            "{name:?} is not in the code as the literal {literal}"
        );
    }
    // Comments cannot be broken out of: every line of the header is still a comment.
    for line in source.lines().take_while(|l| !l.is_empty()) {
        assert!(line.starts_with("//"), "header line {line:?}");
    }
}

#[test]
fn the_hostile_model_matches_the_oracle() {
    let (spec, model) = load(&spec_path());
    let mut rng = Rng::new(99);
    let symbols = support::perturbed_symbols(&spec, &mut rng);
    let oracle = Oracle::new(&spec, &model, &symbols);
    let lambda = Hostile.lambda_from_symbols(&Vector::<5>::from_column_slice(&symbols));
    for _ in 0..3 {
        let q: Vector<2> = rng.vector(3.0);
        let qd: Vector<2> = rng.vector(2.0);
        let qdd: Vector<2> = rng.vector(2.0);
        assert_close(
            "inverse_dynamics",
            &Hostile.inverse_dynamics(&q, &qd, &qdd, &lambda),
            &oracle.inverse_dynamics(&q, &qd, &qdd),
            TOL,
        );
        assert_close(
            "tip_jacobian",
            &Hostile.tip_jacobian(&q),
            &oracle.tip_jacobian(&q),
            TOL,
        );
    }
}
