//! Every bound the spec side enforces, in one place (the table in docs/limits.md lists them with
//! their messages). The URDF side keeps its own in `model` (size, depth, magnitudes).
//!
//! Hooks: [`check_file`] runs on the deserialized spec before anything is resolved,
//! [`check_values`] on the resolved values at the nominal symbols, [`check_derived`] on what is
//! about to be emitted, so a generated file never holds a non-finite constant.

use super::resolve::Resolver;
use super::{Error, LinkInertia, Payload, SpecFile};
use crate::expr::{Node, NodeId, NumPoly};

/// Largest accepted spec file (bytes), enforced while reading.
pub const MAX_SPEC_BYTES: u64 = 1024 * 1024;
/// Deepest nesting of an expression: parentheses and unary signs together.
pub const MAX_EXPRESSION_DEPTH: usize = 256;
/// Largest total degree of an expression (so also of any exponent in it).
pub const MAX_DEGREE: u32 = 64;
/// Most terms an expression may have, in its result and at every step of its expansion.
pub const MAX_TERMS: usize = 1024;
/// Most term-by-term products all expressions of one spec may take to expand: a budget that
/// bounds the parse time of the whole file (about 0.1 s of work).
pub const MAX_EXPANSION_WORK: u64 = 1 << 22;
/// Most symbols one spec may declare (standard parameters included).
pub const MAX_SYMBOLS: usize = 4096;
/// Largest magnitude of any number of the spec, of any coefficient of an expression and of any
/// value at the nominal symbols: the bound the URDF side applies to its numbers.
pub const MAX_MAGNITUDE: f64 = crate::model::MAX_MAGNITUDE;
/// Largest exponent of one symbol in a λ entry of the derived dynamics (products of bound
/// fields along a chain raise it beyond a single expression's degree).
pub const MAX_DYNAMICS_EXPONENT: u16 = 4096;

/// `Ok` when `x` is finite and within [`MAX_MAGNITUDE`]; otherwise why not.
pub fn magnitude_problem(x: f64) -> Option<String> {
    if !x.is_finite() {
        Some(format!("{x} is not a finite number"))
    } else if x.abs() > MAX_MAGNITUDE {
        Some(format!(
            "{x:e} is beyond the limit of {MAX_MAGNITUDE:e} in magnitude"
        ))
    } else {
        None
    }
}

/// Every number written in the spec file is finite and within [`MAX_MAGNITUDE`]; there are at
/// most [`MAX_SYMBOLS`] `[[symbol]]` entries.
pub(super) fn check_file(file: &SpecFile, r: &Resolver<'_>) -> Result<(), Error> {
    let check = |what: String, values: &[f64]| -> Result<(), Error> {
        match values.iter().find_map(|&x| magnitude_problem(x)) {
            Some(problem) => Err(r.err(format!("{what}: {problem}"))),
            None => Ok(()),
        }
    };
    if let Some(g) = &file.gravity {
        check("field `gravity`".to_string(), g)?;
    }
    for p in &file.payloads {
        let context = format!("[[payload]] {:?}", p.name);
        check(format!("{context} field `xyz`"), &p.xyz)?;
        check(format!("{context} field `rpy`"), &p.rpy)?;
        check(format!("{context} field `mass`"), &[p.mass])?;
        check(format!("{context} field `com`"), &p.com)?;
        if let Some(i) = &p.inertia {
            check(
                format!("{context} field `inertia`"),
                &[i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz],
            )?;
        }
    }
    for j in &file.joints {
        let context = format!("[[joint]] {:?}", j.name);
        for (field, v) in [
            ("viscous", j.viscous),
            ("coulomb", j.coulomb),
            ("armature", j.armature),
        ] {
            if let Some(v) = v {
                check(format!("{context} field `{field}`"), &[v])?;
            }
        }
    }
    if file.symbols.len() > MAX_SYMBOLS {
        return Err(r.err(format!(
            "{} [[symbol]] entries: at most {MAX_SYMBOLS} symbols are supported",
            file.symbols.len()
        )));
    }
    for s in &file.symbols {
        check(format!("symbol {:?} field `nominal`", s.name), &[s.nominal])?;
    }
    Ok(())
}

/// A declared symbol beyond [`MAX_SYMBOLS`] (counting standard parameters).
pub(super) fn check_symbol_count(r: &Resolver<'_>) -> Result<(), Error> {
    if r.symbols.len() >= MAX_SYMBOLS {
        return Err(r.err(format!(
            "more than {MAX_SYMBOLS} symbols (standard parameters included): the limit of one spec"
        )));
    }
    Ok(())
}

/// Every value the spec gives, evaluated at the nominal symbols, is within [`MAX_MAGNITUDE`].
pub(super) fn check_values(
    r: &Resolver<'_>,
    links: &[LinkInertia],
    joints: &[super::JointValues],
    payloads: &[Payload],
) -> Result<(), Error> {
    let nominal: Vec<f64> = r.symbols.iter().map(|s| s.nominal).collect();
    let check = |what: &str, poly: &NumPoly| -> Result<(), Error> {
        match magnitude_problem(poly.eval(&nominal)) {
            Some(problem) => Err(r.err(format!("{what}: at the nominal values {problem}"))),
            None => Ok(()),
        }
    };
    for (link, inertia) in r.model.links.iter().zip(links) {
        let what = format!("link {:?}", link.name);
        match inertia {
            LinkInertia::Massless => {}
            LinkInertia::Urdf(i) => {
                for p in std::iter::once(&i.mass).chain(&i.com).chain(&i.inertia) {
                    check(&what, p)?;
                }
            }
            LinkInertia::Standard(params) => {
                for p in params.iter() {
                    check(&what, p)?;
                }
            }
        }
    }
    for (joint, values) in r.model.joints.iter().zip(joints) {
        let what = format!("joint {:?}", joint.name);
        for p in values
            .xyz
            .iter()
            .chain([&values.viscous, &values.coulomb, &values.armature])
        {
            check(&what, p)?;
        }
    }
    for p in payloads {
        let what = format!("[[payload]] {:?}", p.name);
        let i = &p.inertial;
        for poly in p
            .xyz
            .iter()
            .chain(std::iter::once(&i.mass))
            .chain(&i.com)
            .chain(&i.inertia)
        {
            check(&what, poly)?;
        }
    }
    Ok(())
}

/// What is about to be emitted holds only finite numbers, and no λ entry raises a symbol beyond
/// [`MAX_DYNAMICS_EXPONENT`]; `shown` names the spec in the message.
pub fn check_derived(
    derived: &crate::derive::Derived,
    shown: &str,
    single_precision: bool,
) -> Result<(), Error> {
    let fail = |what: String| Err(Error::new(format!("{shown}: {what}")));
    for (monomial, name) in derived.lambda.iter().zip(&derived.param_names) {
        if let Some(&(_, e)) = monomial.iter().find(|&&(_, e)| e > MAX_DYNAMICS_EXPONENT) {
            return fail(format!(
                "the dynamics reach the exponent {e} in parameter {name:?}, beyond the limit of \
                 {MAX_DYNAMICS_EXPONENT}"
            ));
        }
    }
    for (value, name) in derived.nominal.iter().zip(&derived.param_names) {
        if !value.is_finite() {
            return fail(format!(
                "parameter {name:?} is {value} at the nominal values: not a finite number"
            ));
        }
    }
    if derived.gravity.iter().any(|g| !g.is_finite()) {
        return fail("gravity is not finite".to_string());
    }
    if let Some(v) = derived.symbol_nominal.iter().find(|v| !v.is_finite()) {
        return fail(format!(
            "a symbol's nominal value is {v}: not a finite number"
        ));
    }
    // Every constant the functions reach (ids below their users, so one pass from the top).
    let g = &derived.graph;
    let mut pending: Vec<NodeId> = derived
        .functions
        .iter()
        .flat_map(|f| f.outputs.iter().copied())
        .collect();
    let mut seen = std::collections::HashSet::new();
    while let Some(id) = pending.pop() {
        if !seen.insert(id) {
            continue;
        }
        match g.node(id) {
            Node::Const(bits) if !f64::from_bits(bits).is_finite() => {
                return fail(format!(
                    "a coefficient of the dynamics is {} (the spec's values overflow when \
                     multiplied out): not a finite number",
                    f64::from_bits(bits)
                ));
            }
            // The f32 twins hold every constant rounded to f32: beyond its range it is infinite.
            Node::Const(bits)
                if single_precision && f64::from_bits(bits).abs() > f32::MAX as f64 =>
            {
                return fail(format!(
                    "a coefficient of the dynamics is {:e}, beyond single precision's range \
                     (±{:e}) that the generated f32 functions hold: the spec's values (gravity, \
                     masses, lengths, symbol nominals) are too large when multiplied out",
                    f64::from_bits(bits),
                    f32::MAX
                ));
            }
            Node::Const(_) | Node::Var(_) => {}
            Node::Add(a, b) | Node::Mul(a, b) => pending.extend([a, b]),
            Node::Neg(a) => pending.push(a),
        }
    }
    Ok(())
}

/// The emitted text holds no non-finite constant (the optimizer folds constants after
/// [`check_derived`]; this is the last guard before a file is written).
pub fn check_source(source: &str, shown: &str) -> Result<(), Error> {
    for ty in ["f64", "f32"] {
        for word in ["NAN", "INFINITY", "NEG_INFINITY"] {
            if source.contains(&format!("{ty}::{word}")) {
                return Err(Error::new(format!(
                    "{shown}: the generated code would contain the non-finite constant \
                     {ty}::{word}: a value of the spec overflows"
                )));
            }
        }
    }
    Ok(())
}
