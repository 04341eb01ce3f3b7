//! Polynomials in the spec's physical symbols.
//!
//! A monomial is a sorted list of (symbol index, exponent) pairs; the empty monomial is 1. The
//! derived `Ord` (lexicographic over the pairs, a prefix first) is the documented order of λ.

use super::graph::{Graph, NodeId};
use std::collections::BTreeMap;

pub type Monomial = Vec<(u16, u16)>;

pub fn monomial_product(a: &Monomial, b: &Monomial) -> Monomial {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        if j == b.len() || (i < a.len() && a[i].0 < b[j].0) {
            out.push(a[i]);
            i += 1;
        } else if i == a.len() || b[j].0 < a[i].0 {
            out.push(b[j]);
            j += 1;
        } else {
            // Saturates rather than wraps: an exponent that large is refused before emission
            // (`spec::limits::check_derived`), and a saturated one stays above that limit.
            out.push((a[i].0, a[i].1.saturating_add(b[j].1)));
            i += 1;
            j += 1;
        }
    }
    out
}

/// Readable name of a monomial, e.g. `link2.mass*l2^2`; `1` for the empty monomial.
pub fn monomial_name(monomial: &Monomial, symbol_names: &[String]) -> String {
    if monomial.is_empty() {
        return "1".to_string();
    }
    monomial
        .iter()
        .map(|&(s, e)| {
            let name = &symbol_names[usize::from(s)];
            if e == 1 {
                name.clone()
            } else {
                format!("{name}^{e}")
            }
        })
        .collect::<Vec<_>>()
        .join("*")
}

/// Value of a monomial at symbol values.
pub fn monomial_value(monomial: &Monomial, values: &[f64]) -> f64 {
    monomial
        .iter()
        .map(|&(s, e)| values[usize::from(s)].powi(i32::from(e)))
        .product()
}

/// A polynomial with numeric coefficients (what a spec expression denotes).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NumPoly {
    /// Coefficient of each monomial; no zero coefficient is stored.
    pub terms: BTreeMap<Monomial, f64>,
}

impl NumPoly {
    /// The constant polynomial.
    pub fn constant(value: f64) -> Self {
        let mut terms = BTreeMap::new();
        if value != 0.0 {
            terms.insert(Vec::new(), value);
        }
        Self { terms }
    }

    /// The polynomial of symbol `index` alone.
    pub fn symbol(index: u16) -> Self {
        let mut terms = BTreeMap::new();
        terms.insert(vec![(index, 1)], 1.0);
        Self { terms }
    }

    /// The value when the polynomial has no symbol.
    pub fn as_constant(&self) -> Option<f64> {
        match self.terms.len() {
            0 => Some(0.0),
            1 => self.terms.get(&Vec::new()).copied(),
            _ => None,
        }
    }

    /// The sum.
    pub fn add(&self, other: &Self) -> Self {
        let mut terms = self.terms.clone();
        for (m, c) in &other.terms {
            *terms.entry(m.clone()).or_insert(0.0) += c;
        }
        terms.retain(|_, c| *c != 0.0);
        Self { terms }
    }

    /// Every coefficient times `k`.
    pub fn scale(&self, k: f64) -> Self {
        let mut terms: BTreeMap<Monomial, f64> =
            self.terms.iter().map(|(m, c)| (m.clone(), c * k)).collect();
        terms.retain(|_, c| *c != 0.0);
        Self { terms }
    }

    /// The product.
    pub fn mul(&self, other: &Self) -> Self {
        let mut terms = BTreeMap::new();
        for (ma, ca) in &self.terms {
            for (mb, cb) in &other.terms {
                *terms.entry(monomial_product(ma, mb)).or_insert(0.0) += ca * cb;
            }
        }
        terms.retain(|_, c: &mut f64| *c != 0.0);
        Self { terms }
    }

    /// The value at the given symbol values (in symbol order).
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.terms
            .iter()
            .map(|(m, c)| c * monomial_value(m, values))
            .sum()
    }

    /// The polynomial as DAG coefficients.
    pub fn to_poly(&self, g: &mut Graph) -> Poly {
        let mut p = Poly::default();
        for (m, &c) in &self.terms {
            let node = g.constant(c);
            p.terms.insert(m.clone(), node);
        }
        p
    }
}

/// A polynomial in the physical symbols whose coefficients are DAG nodes over the state atoms.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Poly {
    pub terms: BTreeMap<Monomial, NodeId>,
}

impl Poly {
    pub fn zero() -> Self {
        Self::default()
    }

    pub fn from_node(g: &Graph, node: NodeId) -> Self {
        let mut terms = BTreeMap::new();
        if !g.is_zero(node) {
            terms.insert(Vec::new(), node);
        }
        Self { terms }
    }

    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// The coefficient of the empty monomial (the symbol-free part).
    pub fn constant_part(&self, g: &mut Graph) -> NodeId {
        match self.terms.get(&Vec::new()) {
            Some(&n) => n,
            None => g.zero(),
        }
    }

    pub fn add(&self, other: &Self, g: &mut Graph) -> Self {
        let mut terms = self.terms.clone();
        for (m, &c) in &other.terms {
            let sum = match terms.get(m) {
                Some(&existing) => g.add(existing, c),
                None => c,
            };
            if g.is_zero(sum) {
                terms.remove(m);
            } else {
                terms.insert(m.clone(), sum);
            }
        }
        Self { terms }
    }

    pub fn neg(&self, g: &mut Graph) -> Self {
        Self {
            terms: self
                .terms
                .iter()
                .map(|(m, &c)| (m.clone(), g.neg(c)))
                .collect(),
        }
    }

    pub fn scale(&self, k: NodeId, g: &mut Graph) -> Self {
        let mut terms = BTreeMap::new();
        for (m, &c) in &self.terms {
            let product = g.mul(c, k);
            if !g.is_zero(product) {
                terms.insert(m.clone(), product);
            }
        }
        Self { terms }
    }

    pub fn mul(&self, other: &Self, g: &mut Graph) -> Self {
        if self.terms.len() == 1 && self.terms.contains_key(&Vec::new()) {
            return other.scale(self.terms[&Vec::new()], g);
        }
        if other.terms.len() == 1 && other.terms.contains_key(&Vec::new()) {
            return self.scale(other.terms[&Vec::new()], g);
        }
        let mut result = Self::zero();
        for (ma, &ca) in &self.terms {
            let mut partial = Self::zero();
            for (mb, &cb) in &other.terms {
                let product = g.mul(ca, cb);
                if !g.is_zero(product) {
                    partial.terms.insert(monomial_product(ma, mb), product);
                }
            }
            result = result.add(&partial, g);
        }
        result
    }

    /// Applies `f` to every coefficient (e.g. a derivative with respect to a joint).
    pub fn map(&self, g: &mut Graph, mut f: impl FnMut(&mut Graph, NodeId) -> NodeId) -> Self {
        let mut terms = BTreeMap::new();
        for (m, &c) in &self.terms {
            let mapped = f(g, c);
            if !g.is_zero(mapped) {
                terms.insert(m.clone(), mapped);
            }
        }
        Self { terms }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Var;

    #[test]
    fn monomial_order_is_declaration_then_degree() {
        let mass: Monomial = vec![(0, 1)];
        let mass_l: Monomial = vec![(0, 1), (1, 1)];
        let mass_l2: Monomial = vec![(0, 1), (1, 2)];
        let l: Monomial = vec![(1, 1)];
        let mut all = vec![
            l.clone(),
            mass_l2.clone(),
            mass.clone(),
            mass_l.clone(),
            Vec::new(),
        ];
        all.sort();
        assert_eq!(all, vec![Vec::new(), mass, mass_l, mass_l2, l]);
    }

    #[test]
    fn exponents_saturate_instead_of_wrapping() {
        let big: Monomial = vec![(0, 65_000)];
        let more: Monomial = vec![(0, 1_000), (1, 2)];
        assert_eq!(monomial_product(&big, &more), vec![(0, u16::MAX), (1, 2)]);
    }

    #[test]
    fn products_convolve_monomials() {
        let mut g = Graph::new();
        let x = g.var(Var::Sin(0));
        let a = NumPoly::symbol(0)
            .add(&NumPoly::constant(2.0))
            .to_poly(&mut g);
        let b = NumPoly::symbol(0)
            .add(&NumPoly::symbol(1))
            .to_poly(&mut g)
            .scale(x, &mut g);
        let p = a.mul(&b, &mut g);
        let keys: Vec<_> = p.terms.keys().cloned().collect();
        assert_eq!(
            keys,
            vec![
                vec![(0, 1)],
                vec![(0, 1), (1, 1)],
                vec![(0, 2)],
                vec![(1, 1)]
            ]
        );
        let names = vec!["m".to_string(), "l".to_string()];
        assert_eq!(monomial_name(&vec![(0, 1), (1, 2)], &names), "m*l^2");
        let env = |v: Var| if v == Var::Sin(0) { 0.5 } else { 0.0 };
        assert_eq!(g.eval(&[p.terms[&vec![(0, 1)]]], &env)[0], 1.0);
    }
}
