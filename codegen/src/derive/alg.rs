//! The scalar algebras the recursions run in: polynomials in the symbols (for regressors), and
//! plain DAG nodes with λ or nominal values substituted (for the λ-evaluated dynamics).

use crate::expr::poly::monomial_value;
use crate::expr::{Graph, Monomial, NodeId, Poly, Var};
use std::collections::BTreeMap;

pub trait Alg {
    type S: Clone;
    fn constant(&mut self, v: f64) -> Self::S;
    fn var(&mut self, v: Var) -> Self::S;
    fn add(&mut self, a: &Self::S, b: &Self::S) -> Self::S;
    fn mul(&mut self, a: &Self::S, b: &Self::S) -> Self::S;
    fn neg(&mut self, a: &Self::S) -> Self::S;
    /// A model quantity (polynomial in the symbols) in this algebra.
    fn lift(&mut self, p: &Poly) -> Self::S;
    /// A component of the base acceleration −g (a constant that enters the recursions linearly).
    fn gravity(&mut self, v: f64) -> Self::S {
        self.constant(v)
    }
    fn zero(&mut self) -> Self::S {
        self.constant(0.0)
    }
    fn sub(&mut self, a: &Self::S, b: &Self::S) -> Self::S {
        let nb = self.neg(b);
        self.add(a, &nb)
    }
}

/// Polynomials in the symbols with DAG coefficients.
pub struct PolyAlg<'g> {
    pub g: &'g mut Graph,
}

impl Alg for PolyAlg<'_> {
    type S = Poly;
    fn constant(&mut self, v: f64) -> Poly {
        let n = self.g.constant(v);
        Poly::from_node(self.g, n)
    }
    fn var(&mut self, v: Var) -> Poly {
        let n = self.g.var(v);
        Poly::from_node(self.g, n)
    }
    fn add(&mut self, a: &Poly, b: &Poly) -> Poly {
        a.add(b, self.g)
    }
    fn mul(&mut self, a: &Poly, b: &Poly) -> Poly {
        a.mul(b, self.g)
    }
    fn neg(&mut self, a: &Poly) -> Poly {
        a.neg(self.g)
    }
    fn lift(&mut self, p: &Poly) -> Poly {
        p.clone()
    }
}

/// DAG nodes; a monomial of the symbols becomes the λ input that holds it, or (for monomials
/// that are not entries of λ, which then cannot influence the result) its nominal value.
pub struct NodeAlg<'g> {
    pub g: &'g mut Graph,
    /// λ index of each monomial; empty to evaluate everything at nominal values.
    pub lambda: &'g BTreeMap<Monomial, usize>,
    pub nominal: &'g [f64],
}

impl NodeAlg<'_> {
    /// Σ coefficient·λₖ over a polynomial's monomials.
    pub fn contract(&mut self, p: &Poly) -> NodeId {
        let mut acc = self.g.zero();
        for (m, &c) in &p.terms {
            let factor = if m.is_empty() {
                c
            } else if let Some(&k) = self.lambda.get(m) {
                let l = self
                    .g
                    .var(Var::Lambda(u16::try_from(k).unwrap_or(u16::MAX)));
                self.g.mul(c, l)
            } else {
                let v = self.g.constant(monomial_value(m, self.nominal));
                self.g.mul(c, v)
            };
            acc = self.g.add(acc, factor);
        }
        acc
    }
}

impl Alg for NodeAlg<'_> {
    type S = NodeId;
    fn constant(&mut self, v: f64) -> NodeId {
        self.g.constant(v)
    }
    fn var(&mut self, v: Var) -> NodeId {
        self.g.var(v)
    }
    fn add(&mut self, a: &NodeId, b: &NodeId) -> NodeId {
        self.g.add(*a, *b)
    }
    fn mul(&mut self, a: &NodeId, b: &NodeId) -> NodeId {
        self.g.mul(*a, *b)
    }
    fn neg(&mut self, a: &NodeId) -> NodeId {
        self.g.neg(*a)
    }
    fn lift(&mut self, p: &Poly) -> NodeId {
        self.contract(p)
    }
}

/// Dual numbers a + εb over another algebra (ε² = 0): running a recursion on them yields, in the
/// ε part, its derivative along the seeded direction. Seeding velocity q̇ + ε·½y in the
/// Coriolis recursion h(q̇) = C(q, q̇)q̇ gives C(q, q̇)y in the ε part, with C in Christoffel
/// form: h is quadratic, so ½·dh(q̇)[y] is its polarisation, and the Christoffel C is the unique
/// one with C(q, x)y = C(q, y)x.
pub struct DualAlg<'a, A: Alg> {
    pub inner: &'a mut A,
}

impl<A: Alg> Alg for DualAlg<'_, A> {
    type S = (A::S, A::S);
    fn constant(&mut self, v: f64) -> Self::S {
        (self.inner.constant(v), self.inner.zero())
    }
    fn var(&mut self, v: Var) -> Self::S {
        (self.inner.var(v), self.inner.zero())
    }
    fn add(&mut self, a: &Self::S, b: &Self::S) -> Self::S {
        (self.inner.add(&a.0, &b.0), self.inner.add(&a.1, &b.1))
    }
    fn mul(&mut self, a: &Self::S, b: &Self::S) -> Self::S {
        let value = self.inner.mul(&a.0, &b.0);
        let left = self.inner.mul(&a.0, &b.1);
        let right = self.inner.mul(&a.1, &b.0);
        (value, self.inner.add(&left, &right))
    }
    fn neg(&mut self, a: &Self::S) -> Self::S {
        (self.inner.neg(&a.0), self.inner.neg(&a.1))
    }
    fn lift(&mut self, p: &Poly) -> Self::S {
        (self.inner.lift(p), self.inner.zero())
    }
    /// Gravity is carried in the ε part, so that one seeded recursion yields D·ẍ + C·y + g.
    fn gravity(&mut self, v: f64) -> Self::S {
        (self.inner.zero(), self.inner.constant(v))
    }
}
