//! The parameter kinds the generator emits (`PARAM_KINDS`) against the names it emits
//! (`PARAM_NAMES`) for every shipped robot, and the physical set the runtime derives from them.

mod support;

use dynreg::control::robust::{ParameterRole, PhysicalSet};
use dynreg::{Axis, InertiaEntry, Manipulator, ParamKind, Vector};
use dynreg_codegen::Spec;
use std::path::PathBuf;
use support::{REPO, load, robot_spec};

fn axis(a: Axis) -> &'static str {
    match a {
        Axis::X => "x",
        Axis::Y => "y",
        Axis::Z => "z",
    }
}

fn entry(e: InertiaEntry) -> &'static str {
    match e {
        InertiaEntry::Xx => "xx",
        InertiaEntry::Xy => "xy",
        InertiaEntry::Yy => "yy",
        InertiaEntry::Xz => "xz",
        InertiaEntry::Yz => "yz",
        InertiaEntry::Zz => "zz",
    }
}

/// The names a parameter of this kind may carry: the spec names a body's or joint's symbol
/// `OWNER.FIELD`, a user symbol by its own name, a product by its factors.
fn names_of(kind: ParamKind, bodies: &[String], joints: &[&str], spec: &Spec) -> Vec<String> {
    let body = |b: u16| bodies[usize::from(b)].clone();
    let joint = |j: u16| joints[usize::from(j)].to_string();
    match kind {
        ParamKind::Mass { body: b } => vec![format!("{}.m", body(b)), format!("{}.mass", body(b))],
        ParamKind::FirstMoment { body: b, axis: a } => vec![format!("{}.mc{}", body(b), axis(a))],
        ParamKind::Inertia { body: b, entry: e } => vec![format!("{}.I{}", body(b), entry(e))],
        ParamKind::ComPosition { body: b, axis: a } => {
            vec![format!("{}.com.{}", body(b), axis(a))]
        }
        ParamKind::ComInertia { body: b, entry: e } => vec![format!("{}.i{}", body(b), entry(e))],
        ParamKind::Viscous { joint: j } => vec![format!("{}.viscous", joint(j))],
        ParamKind::Coulomb { joint: j } => vec![format!("{}.coulomb", joint(j))],
        ParamKind::Armature { joint: j } => vec![format!("{}.armature", joint(j))],
        // The owner (a joint of the URDF or a payload) is named, not numbered.
        ParamKind::Origin { axis: a } => spec
            .symbol_names()
            .into_iter()
            .filter(|s| s.ends_with(&format!(".origin.{}", axis(a))))
            .collect(),
        ParamKind::Symbol => spec
            .symbol_names()
            .into_iter()
            .filter(|s| !s.contains('.'))
            .collect(),
        ParamKind::Product | ParamKind::Combination => Vec::new(),
    }
}

fn check_kinds<M: Manipulator<N, P>, const N: usize, const P: usize>(module: &str) {
    let (spec, model) = load(&robot_spec(module));
    let bodies: Vec<String> = model
        .links
        .iter()
        .map(|l| l.name.clone())
        .chain(spec.payloads.iter().map(|p| p.name.clone()))
        .collect();
    for (name, &kind) in M::PARAM_NAMES.iter().zip(&M::PARAM_KINDS) {
        // A base model's regrouped entry is named as its combination.
        let combination = name.contains(" + ") || name.contains(" - ");
        let product = !combination && (name.contains('*') || name.contains('^'));
        assert_eq!(
            combination,
            kind == ParamKind::Combination,
            "{module}: {name} is {kind:?}"
        );
        assert_eq!(
            product,
            kind == ParamKind::Product,
            "{module}: {name} is {kind:?}"
        );
        if !product && !combination {
            let allowed = names_of(kind, &bodies, &M::JOINT_NAMES, &spec);
            assert!(
                allowed.iter().any(|a| a == name),
                "{module}: {name} is {kind:?}, which names {allowed:?}"
            );
        }
    }
    // Every λ entry is a distinct monomial, so no two entries share a kind (except products,
    // symbols and origins, whose kinds do not name their factors).
    for (i, a) in M::PARAM_KINDS.iter().enumerate() {
        let unnamed = matches!(
            a,
            ParamKind::Product
                | ParamKind::Combination
                | ParamKind::Symbol
                | ParamKind::Origin { .. }
        );
        assert!(
            unnamed || !M::PARAM_KINDS[..i].contains(a),
            "{module}: {a:?} twice"
        );
    }
    // Each standard body of the spec is one pseudo-inertia constraint.
    let set = PhysicalSet::from_kinds(&M::PARAM_KINDS, 1e-6);
    let standard_bodies = set
        .roles()
        .iter()
        .filter(|r| matches!(r, ParameterRole::StandardBody { .. }))
        .count();
    // A base model keeps no body whole: its constraints live on the full parameters.
    let standard_symbols = if spec.base_parameters {
        0
    } else {
        spec.symbols.iter().filter(|s| s.standard).count()
    };
    assert_eq!(standard_bodies * 10, standard_symbols, "{module}");
}

#[test]
fn every_robot_kinds_agree_with_its_names() {
    macro_rules! check {
        ($module:ident, $ty:ident, $n:expr, $p:expr) => {
            check_kinds::<dynreg_robots::$module::$ty, $n, $p>(stringify!($module));
        };
    }
    dynreg_robots::for_each_robot!(check);
}

/// The roles the shipped robots' λ had when they were read from the text after the last `.` of
/// each name; the kinds keep every one of them (none of these robots has a product that the
/// name-based reading mistook).
fn role_from_name(names: &[&str], i: usize) -> ParameterRole {
    let field = |n: &str| {
        n.rsplit_once('.')
            .map(|(b, f)| (b.to_string(), f.to_string()))
    };
    // A base model's combination (`link1.mcx + 0.5*link2.m`) is free; read by its last
    // name it would be taken for a mass.
    if names[i].contains(" + ") || names[i].contains(" - ") {
        return ParameterRole::Free;
    }
    let Some((body, f)) = field(names[i]) else {
        return ParameterRole::Free;
    };
    match f.as_str() {
        "mass" | "ixx" | "iyy" | "izz" | "armature" => ParameterRole::Positive,
        "viscous" | "coulomb" => ParameterRole::NonNegative,
        "m" => {
            let fields = [
                "m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
            ];
            let mut members = [0u16; 10];
            for (k, want) in fields.iter().enumerate() {
                match names
                    .iter()
                    .position(|n| field(n) == Some((body.clone(), want.to_string())))
                {
                    Some(index) => members[k] = index as u16,
                    None => return ParameterRole::Positive,
                }
            }
            ParameterRole::StandardBody { members }
        }
        _ => ParameterRole::Free,
    }
}

fn check_roles<M: Manipulator<N, P>, const N: usize, const P: usize>(module: &str) {
    let set = PhysicalSet::from_kinds(&M::PARAM_KINDS, 1e-6);
    for (i, role) in set.roles().iter().enumerate() {
        let by_name = role_from_name(&M::PARAM_NAMES, i);
        let expected = match by_name {
            // A member's own entry was marked through its body's mass entry.
            ParameterRole::Free
                if set.roles().iter().any(|r| {
                    matches!(r, ParameterRole::StandardBody { members }
                        if members[1..].contains(&(i as u16)))
                }) =>
            {
                ParameterRole::StandardMember
            }
            other => other,
        };
        assert_eq!(*role, expected, "{module}: {}", M::PARAM_NAMES[i]);
    }
}

#[test]
fn every_robot_keeps_its_physical_constraints() {
    macro_rules! check {
        ($module:ident, $ty:ident, $n:expr, $p:expr) => {
            check_roles::<dynreg_robots::$module::$ty, $n, $p>(stringify!($module));
        };
    }
    dynreg_robots::for_each_robot!(check);
}

/// `uncertain = ["com.x", "mass"]` on a link makes λ = [m·cx, m·cx², m] (cx enters only through
/// the first moment and the inertia about the joint): the monomial m·cx is a first moment of
/// either sign, so it is free; only the mass is kept positive, and a COM behind the link origin
/// stays feasible.
#[test]
fn a_mass_times_a_com_coordinate_is_not_a_mass() {
    let urdf_dir = PathBuf::from(REPO).join("robots/planar2");
    let (_, model) = load(&urdf_dir.join("robot.toml"));
    let text = r#"
        urdf = "robot.urdf"
        base = "base_link"
        tip = "tip"
        [[link]]
        name = "link2"
        uncertain = ["com.x", "mass"]
    "#;
    let spec = Spec::parse(text, &urdf_dir.join("com_and_mass.toml"), &model)
        .unwrap_or_else(|e| panic!("{e}"));
    let derived = dynreg_codegen::derive(&model, &spec).unwrap_or_else(|e| panic!("{e}"));
    let names = derived.param_names();
    let kinds = derived.param_kinds();
    let link2 = u16::try_from(model.link_index("link2").expect("link2")).expect("small");
    let at = |name: &str| {
        names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("{name} not in {names:?}"))
    };
    let m_cx = at("link2.com.x*link2.mass");
    let m = at("link2.mass");
    let m_cx2 = at("link2.com.x^2*link2.mass");
    assert_eq!(kinds[m_cx], ParamKind::Product);
    assert_eq!(kinds[m_cx2], ParamKind::Product);
    assert_eq!(kinds[m], ParamKind::Mass { body: link2 });
    let kinds: [ParamKind; 3] = kinds.try_into().unwrap_or_else(|_| panic!("{names:?}"));
    let set = PhysicalSet::from_kinds(&kinds, 1e-6);
    assert_eq!(set.roles()[m_cx], ParameterRole::Free);
    assert_eq!(set.roles()[m], ParameterRole::Positive);
    // m = 2 kg with its COM 0.1 m behind the joint: m·cx = −0.2, m·cx² = 0.02.
    let mut lambda = Vector::<3>::zeros();
    lambda[m_cx] = -0.2;
    lambda[m] = 2.0;
    lambda[m_cx2] = 0.02;
    assert_eq!(set.roles()[m_cx2], ParameterRole::Free);
    assert!(set.contains(&lambda), "{names:?}: {lambda}");
}
