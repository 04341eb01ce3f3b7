//! Printing one function's DAG as Rust statements with minimal parentheses.

use crate::expr::{Graph, Node, NodeId, Var};
use std::collections::HashMap;

const ADD: u8 = 1;
const MUL: u8 = 2;
const UNARY: u8 = 3;
const ATOM: u8 = 4;
/// Inlined expressions deeper than this are bound to a `let`, to keep parsing shallow.
const MAX_INLINE_DEPTH: u32 = 24;

pub fn var_prefix(prefix: &str) -> String {
    format!("{prefix}_")
}

pub fn var_name(v: Var) -> String {
    match v {
        Var::Sin(i) => format!("s_{i}"),
        Var::Cos(i) => format!("c_{i}"),
        Var::Q(i) => format!("q_{i}"),
        Var::Qd(i) => format!("qd_{i}"),
        Var::SignQd(i) => format!("sg_{i}"),
        Var::U(i) => format!("u_{i}"),
        Var::QdR(i) => format!("qdr_{i}"),
        Var::SignQdR(i) => format!("sgr_{i}"),
        Var::QddR(i) => format!("qddr_{i}"),
        Var::Lambda(i) => format!("l_{i}"),
        Var::Symbol(i) => format!("sym_{i}"),
    }
}

/// A Rust float literal that round-trips (shortest representation).
pub fn float(v: f64) -> String {
    literal_text(v.is_nan(), v.is_infinite(), v > 0.0, "f64", || {
        format!("{v:?}")
    })
}

/// A Rust f32 literal: the value rounded to f32, printed shortest (so no excess digits).
pub fn float32(v: f64) -> String {
    let v = v as f32;
    literal_text(v.is_nan(), v.is_infinite(), v > 0.0, "f32", || {
        format!("{v:?}")
    })
}

/// The literal of a value of type `ty` from its shortest `Debug` text: named constants for NaN
/// and ±∞, and a `.0` added to integral values so the literal stays a float.
fn literal_text(
    nan: bool,
    infinite: bool,
    positive: bool,
    ty: &str,
    shortest: impl FnOnce() -> String,
) -> String {
    if nan {
        return format!("{ty}::NAN");
    }
    if infinite {
        return if positive {
            format!("{ty}::INFINITY")
        } else {
            format!("{ty}::NEG_INFINITY")
        };
    }
    let text = shortest();
    if text.contains(['.', 'e', 'E']) {
        text
    } else {
        format!("{text}.0")
    }
}

pub struct Body {
    statements: String,
    repr: HashMap<NodeId, (String, u8)>,
    vars: Vec<Var>,
    fused: usize,
}

/// A product printed inline, kept as its two operands so that a sum using it can print
/// `mul_add(x, y, c)` instead of `x * y + c`.
struct InlineProduct {
    left: String,
    left_neg: String,
    right: String,
}

impl Body {
    /// The statements of `outputs`; constants printed as f32 literals when `single` is set.
    /// A sum with an inline product as an operand is printed as `mul_add` (or `mul_addf`), which
    /// the caller brings into scope: one fused instruction where the target has FMA.
    pub fn new(g: &Graph, outputs: &[NodeId], single: bool) -> Body {
        let literal = if single { float32 } else { float };
        let mul_add = if single { "mul_addf" } else { "mul_add" };
        let mut products: HashMap<NodeId, InlineProduct> = HashMap::new();
        let mut fused = 0usize;
        let live = g.reachable(outputs);
        let mut uses: HashMap<NodeId, usize> = HashMap::new();
        for &o in outputs {
            *uses.entry(o).or_default() += 1;
        }
        let mut vars = Vec::new();
        for &id in &live {
            match g.node(id) {
                Node::Add(a, b) | Node::Mul(a, b) => {
                    *uses.entry(a).or_default() += 1;
                    *uses.entry(b).or_default() += 1;
                }
                Node::Neg(a) => *uses.entry(a).or_default() += 1,
                Node::Var(v) => vars.push(v),
                Node::Const(_) => {}
            }
        }
        let mut repr: HashMap<NodeId, (String, u8)> = HashMap::new();
        let mut depth: HashMap<NodeId, u32> = HashMap::new();
        let mut inlined_neg: HashMap<NodeId, bool> = HashMap::new();
        let mut statements = String::new();
        let mut next_temp = 0usize;
        for &id in &live {
            let node = g.node(id);
            let (text, prec, d) = match node {
                Node::Const(bits) => {
                    let v = f64::from_bits(bits);
                    let prec = if v < 0.0 { UNARY } else { ATOM };
                    (literal(v), prec, 0)
                }
                Node::Var(v) => (var_name(v), ATOM, 0),
                Node::Mul(a, b) => {
                    let (ta, pa) = &repr[&a];
                    let (tb, pb) = &repr[&b];
                    let left = if *pa < MUL {
                        format!("({ta})")
                    } else {
                        ta.clone()
                    };
                    let right = if *pb <= MUL {
                        format!("({tb})")
                    } else {
                        tb.clone()
                    };
                    let left_neg = match g.node(a) {
                        Node::Const(bits) => literal(-f64::from_bits(bits)),
                        _ if *pa < ATOM => format!("-({ta})"),
                        _ => format!("-{ta}"),
                    };
                    products.insert(
                        id,
                        InlineProduct {
                            left: ta.clone(),
                            left_neg,
                            right: tb.clone(),
                        },
                    );
                    (
                        format!("{left} * {right}"),
                        MUL,
                        1 + depth[&a].max(depth[&b]),
                    )
                }
                Node::Add(a, b) => {
                    let d = 1 + depth[&a].max(depth[&b]);
                    let negated = |x: NodeId| -> Option<String> {
                        match g.node(x) {
                            Node::Neg(inner) if inlined_neg.get(&x) == Some(&true) => {
                                let (t, p) = &repr[&inner];
                                Some(if *p <= ADD {
                                    format!("({t})")
                                } else {
                                    t.clone()
                                })
                            }
                            Node::Const(bits) if f64::from_bits(bits) < 0.0 => {
                                Some(literal(-f64::from_bits(bits)))
                            }
                            _ => None,
                        }
                    };
                    // The operands of x if it is a product printed inline (used once).
                    let product = |x: NodeId| -> Option<&InlineProduct> {
                        (repr[&x].1 == MUL).then(|| products.get(&x)).flatten()
                    };
                    // The same for x = −(product) printed inline.
                    let negated_product = |x: NodeId| -> Option<&InlineProduct> {
                        match g.node(x) {
                            Node::Neg(inner) if inlined_neg.get(&x) == Some(&true) => {
                                product(inner)
                            }
                            _ => None,
                        }
                    };
                    let (ta, _) = &repr[&a];
                    let (tb, pb) = &repr[&b];
                    let fma = |x: &str, y: &str, c: &str| format!("{mul_add}({x}, {y}, {c})");
                    // Negated products first: fused, their sign costs nothing.
                    let fused_text = if let Some(p) = negated_product(b) {
                        Some(fma(&p.left_neg, &p.right, ta))
                    } else if let Some(p) = negated_product(a) {
                        Some(fma(&p.left_neg, &p.right, tb))
                    } else if let Some(p) = product(a) {
                        Some(fma(&p.left, &p.right, tb))
                    } else {
                        product(b).map(|p| fma(&p.left, &p.right, ta))
                    };
                    if let Some(text) = fused_text {
                        fused += 1;
                        (text, ATOM, d)
                    } else if let Some(x) = negated(b) {
                        (format!("{ta} - {x}"), ADD, d)
                    } else if let Some(x) = negated(a) {
                        (format!("{tb} - {x}"), ADD, d)
                    } else {
                        let right = if *pb <= ADD {
                            format!("({tb})")
                        } else {
                            tb.clone()
                        };
                        (format!("{ta} + {right}"), ADD, d)
                    }
                }
                Node::Neg(a) => {
                    let (ta, pa) = &repr[&a];
                    let inner = if *pa < ATOM {
                        format!("({ta})")
                    } else {
                        ta.clone()
                    };
                    (format!("-{inner}"), UNARY, 1 + depth[&a])
                }
            };
            let is_op = !matches!(node, Node::Const(_) | Node::Var(_));
            let count = uses.get(&id).copied().unwrap_or(0);
            if is_op && (count >= 2 || d > MAX_INLINE_DEPTH) {
                let name = format!("t{next_temp}");
                next_temp += 1;
                statements.push_str(&format!("let {name} = {text};\n"));
                repr.insert(id, (name, ATOM));
                depth.insert(id, 0);
            } else {
                if matches!(node, Node::Neg(_)) {
                    inlined_neg.insert(id, true);
                }
                repr.insert(id, (text, prec));
                depth.insert(id, d);
            }
        }
        vars.sort();
        vars.dedup();
        Body {
            statements,
            repr,
            vars,
            fused,
        }
    }

    /// How many sums were printed as `mul_add`.
    pub fn fused(&self) -> usize {
        self.fused
    }

    pub fn statements(&self) -> String {
        self.statements.clone()
    }

    pub fn vars(&self) -> &[Var] {
        &self.vars
    }

    pub fn output(&self, id: NodeId) -> String {
        self.repr
            .get(&id)
            .map(|(t, _)| t.clone())
            .unwrap_or_else(|| "0.0".to_string())
    }
}
