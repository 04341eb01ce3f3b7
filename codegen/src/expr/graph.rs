//! Hash-consed expression DAG with constant folding and symbolic differentiation.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// A node of the DAG. Ids grow in creation order, so every operand precedes its users.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct NodeId(u32);

impl NodeId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An input atom of a generated function. The index is a degree of freedom, or an entry of λ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// sin qᵢ of a revolute joint.
    Sin(u16),
    /// cos qᵢ of a revolute joint.
    Cos(u16),
    /// qᵢ of a prismatic joint.
    Q(u16),
    /// q̇ᵢ.
    Qd(u16),
    /// sign(q̇ᵢ), with sign(0) = 0.
    SignQd(u16),
    /// The acceleration-like input: q̈ᵢ or uᵢ.
    U(u16),
    /// Reference velocity q̇rᵢ (Slotine–Li).
    QdR(u16),
    /// sign(q̇rᵢ), with sign(0) = 0 (the friction of the Slotine–Li functions).
    SignQdR(u16),
    /// Reference acceleration q̈rᵢ (Slotine–Li).
    QddR(u16),
    /// λₖ.
    Lambda(u16),
    /// A physical symbol (only in `lambda_from_symbols`).
    Symbol(u16),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// An f64 constant, by bit pattern (−0.0 is stored as 0.0).
    Const(u64),
    Var(Var),
    Add(NodeId, NodeId),
    Mul(NodeId, NodeId),
    Neg(NodeId),
}

/// Operation counts of a set of outputs, each shared node counted once.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Multiplications.
    pub mul: usize,
    /// Additions and subtractions.
    pub add: usize,
    /// Negations that are not absorbed into a subtraction.
    pub neg: usize,
}

/// Hash maps and sets keyed by nodes, for lookups only (never iterated where order matters).
pub type FxMap<K, V> = HashMap<K, V, BuildHasherDefault<FxHasher>>;
pub type FxSet<K> = std::collections::HashSet<K, BuildHasherDefault<FxHasher>>;

/// A multiply-rotate hasher (as in rustc's FxHash) for the node index: the index is only
/// looked up, never iterated, so a fast unkeyed hash changes no output.
#[derive(Clone, Copy, Debug, Default)]
pub struct FxHasher(u64);

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x517c_c1b7_2722_0a95);
    }

    fn write_u32(&mut self, word: u32) {
        self.write_u64(u64::from(word));
    }

    fn write_u16(&mut self, word: u16) {
        self.write_u64(u64::from(word));
    }

    fn write_u8(&mut self, word: u8) {
        self.write_u64(u64::from(word));
    }

    fn write_usize(&mut self, word: usize) {
        self.write_u64(word as u64);
    }

    fn write_isize(&mut self, word: isize) {
        self.write_u64(word as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

#[derive(Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, NodeId, BuildHasherDefault<FxHasher>>,
    /// Operations on the longest path from the inputs to each node (a negation is free: it
    /// folds into a subtraction).
    depth: Vec<u32>,
}

impl Graph {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    pub fn node(&self, id: NodeId) -> Node {
        self.nodes[id.index()]
    }

    fn intern(&mut self, node: Node) -> NodeId {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id =
            NodeId(u32::try_from(self.nodes.len()).expect("expression graph exceeds u32 nodes"));
        let depth = match node {
            Node::Add(a, b) | Node::Mul(a, b) => {
                1 + self.depth[a.index()].max(self.depth[b.index()])
            }
            Node::Neg(a) => self.depth[a.index()],
            Node::Const(_) | Node::Var(_) => 0,
        };
        self.nodes.push(node);
        self.depth.push(depth);
        self.index.insert(node, id);
        id
    }

    /// Operations on the longest path from the inputs to `id` (negations free).
    pub fn depth(&self, id: NodeId) -> u32 {
        self.depth[id.index()]
    }

    /// The longest dependency chain of a function: the largest depth of its outputs.
    pub fn critical_path(&self, roots: &[NodeId]) -> u32 {
        roots.iter().map(|&r| self.depth(r)).max().unwrap_or(0)
    }

    pub fn constant(&mut self, value: f64) -> NodeId {
        let value = if value == 0.0 { 0.0 } else { value };
        self.intern(Node::Const(value.to_bits()))
    }

    pub fn zero(&mut self) -> NodeId {
        self.constant(0.0)
    }

    pub fn one(&mut self) -> NodeId {
        self.constant(1.0)
    }

    pub fn var(&mut self, var: Var) -> NodeId {
        self.intern(Node::Var(var))
    }

    pub fn const_value(&self, id: NodeId) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    pub fn is_zero(&self, id: NodeId) -> bool {
        self.const_value(id) == Some(0.0)
    }

    pub fn neg(&mut self, a: NodeId) -> NodeId {
        match self.node(a) {
            Node::Const(bits) => self.constant(-f64::from_bits(bits)),
            Node::Neg(inner) => inner,
            _ => self.intern(Node::Neg(a)),
        }
    }

    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.const_value(a), self.const_value(b)) {
            return self.constant(x + y);
        }
        if self.is_zero(a) {
            return b;
        }
        if self.is_zero(b) {
            return a;
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), _) if x == b => return self.zero(),
            (_, Node::Neg(y)) if y == a => return self.zero(),
            (Node::Neg(x), Node::Neg(y)) => {
                let sum = self.add(x, y);
                return self.neg(sum);
            }
            _ => {}
        }
        if a == b {
            let two = self.constant(2.0);
            return self.mul(two, a);
        }
        // k·x + k·y = k·(x + y) and k·x − k·y = k·(x − y): one multiplication instead of two.
        if let Some((k, x, y)) = self.common_factor(a, b) {
            let sum = self.add(x, y);
            return self.mul(k, sum);
        }
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(lo, hi))
    }

    /// (k, x, y) when a = k·x and b = ±k·y for one constant k (y then carries the sign).
    fn common_factor(&mut self, a: NodeId, b: NodeId) -> Option<(NodeId, NodeId, NodeId)> {
        let scaled = |g: &Self, id: NodeId| match g.node(id) {
            Node::Mul(k, x) if g.const_value(k).is_some() => Some((k, x, false)),
            Node::Neg(inner) => match g.node(inner) {
                Node::Mul(k, x) if g.const_value(k).is_some() => Some((k, x, true)),
                _ => None,
            },
            _ => None,
        };
        let (ka, x, negative_a) = scaled(self, a)?;
        let (kb, y, negative_b) = scaled(self, b)?;
        if ka != kb {
            return None;
        }
        let x = if negative_a { self.neg(x) } else { x };
        let y = if negative_b { self.neg(y) } else { y };
        Some((ka, x, y))
    }

    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        // Constants go first so that the folding below sees them.
        let (a, b) = if self.const_value(b).is_some() && self.const_value(a).is_none() {
            (b, a)
        } else {
            (a, b)
        };
        if let Some(x) = self.const_value(a) {
            if let Some(y) = self.const_value(b) {
                return self.constant(x * y);
            }
            if x == 0.0 {
                return a;
            }
            if x == 1.0 {
                return b;
            }
            if x < 0.0 {
                let positive = self.constant(-x);
                let product = self.mul(positive, b);
                return self.neg(product);
            }
            match self.node(b) {
                Node::Neg(inner) => {
                    let product = self.mul(a, inner);
                    return self.neg(product);
                }
                Node::Mul(c, rest) if self.const_value(c).is_some() => {
                    let folded = self.constant(x * self.const_value(c).unwrap_or(1.0));
                    return self.mul(folded, rest);
                }
                _ => {}
            }
            return self.intern(Node::Mul(a, b));
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), _) => {
                let product = self.mul(x, b);
                return self.neg(product);
            }
            (_, Node::Neg(y)) => {
                let product = self.mul(a, y);
                return self.neg(product);
            }
            // Keep a constant factor outermost: c·x times y becomes c·(x·y).
            (Node::Mul(c, x), _) if self.const_value(c).is_some() => {
                let inner = self.mul(x, b);
                return self.mul(c, inner);
            }
            (_, Node::Mul(c, y)) if self.const_value(c).is_some() => {
                let inner = self.mul(a, y);
                return self.mul(c, inner);
            }
            _ => {}
        }
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(lo, hi))
    }

    /// Sum of many nodes, left to right.
    pub fn sum(&mut self, terms: &[NodeId]) -> NodeId {
        let mut acc = self.zero();
        for &t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// ∂node/∂qᵢ, with sin qᵢ, cos qᵢ (revolute) and qᵢ (prismatic) the only atoms that depend on qᵢ.
    pub fn diff(&mut self, node: NodeId, dof: u16, memo: &mut HashMap<NodeId, NodeId>) -> NodeId {
        // Iterative post-order so that deep graphs cannot overflow the stack.
        let mut stack = vec![(node, false)];
        while let Some((id, expanded)) = stack.pop() {
            if memo.contains_key(&id) {
                continue;
            }
            let n = self.node(id);
            let children: Vec<NodeId> = match n {
                Node::Add(a, b) | Node::Mul(a, b) => vec![a, b],
                Node::Neg(a) => vec![a],
                _ => vec![],
            };
            if !expanded && children.iter().any(|c| !memo.contains_key(c)) {
                stack.push((id, true));
                for c in children {
                    if !memo.contains_key(&c) {
                        stack.push((c, false));
                    }
                }
                continue;
            }
            let d = match n {
                Node::Const(_) => self.zero(),
                Node::Var(Var::Sin(i)) if i == dof => self.var(Var::Cos(i)),
                Node::Var(Var::Cos(i)) if i == dof => {
                    let s = self.var(Var::Sin(i));
                    self.neg(s)
                }
                Node::Var(Var::Q(i)) if i == dof => self.one(),
                Node::Var(_) => self.zero(),
                Node::Add(a, b) => {
                    let (da, db) = (memo[&a], memo[&b]);
                    self.add(da, db)
                }
                Node::Mul(a, b) => {
                    let (da, db) = (memo[&a], memo[&b]);
                    let left = self.mul(da, b);
                    let right = self.mul(a, db);
                    self.add(left, right)
                }
                Node::Neg(a) => {
                    let da = memo[&a];
                    self.neg(da)
                }
            };
            memo.insert(id, d);
        }
        memo[&node]
    }

    /// Evaluates nodes in f64 (for tests and nominal values).
    pub fn eval(&self, roots: &[NodeId], env: &dyn Fn(Var) -> f64) -> Vec<f64> {
        let max = roots.iter().map(|r| r.index()).max().map_or(0, |m| m + 1);
        let mut values: Vec<f64> = Vec::with_capacity(max);
        for node in &self.nodes[..max] {
            let value = match *node {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Var(v) => env(v),
                Node::Add(a, b) => values[a.index()] + values[b.index()],
                Node::Mul(a, b) => values[a.index()] * values[b.index()],
                Node::Neg(a) => -values[a.index()],
            };
            values.push(value);
        }
        roots.iter().map(|r| values[r.index()]).collect()
    }

    /// The nodes `roots` reach, renumbered in id order, so that evaluating them many times costs
    /// those nodes only (not every node before the largest root, as [`Graph::eval`] does).
    pub fn tape(&self, roots: &[NodeId]) -> Tape {
        let max = roots.iter().map(|r| r.index()).max().map_or(0, |m| m + 1);
        let mut reached = vec![false; max];
        for r in roots {
            reached[r.index()] = true;
        }
        for i in (0..max).rev() {
            if !reached[i] {
                continue;
            }
            match self.nodes[i] {
                Node::Add(a, b) | Node::Mul(a, b) => {
                    reached[a.index()] = true;
                    reached[b.index()] = true;
                }
                Node::Neg(a) => reached[a.index()] = true,
                Node::Const(_) | Node::Var(_) => {}
            }
        }
        let mut position = vec![0u32; max];
        let mut nodes = Vec::new();
        let at = |position: &[u32], id: NodeId| NodeId(position[id.index()]);
        for i in 0..max {
            if !reached[i] {
                continue;
            }
            position[i] = nodes.len() as u32;
            nodes.push(match self.nodes[i] {
                Node::Add(a, b) => Node::Add(at(&position, a), at(&position, b)),
                Node::Mul(a, b) => Node::Mul(at(&position, a), at(&position, b)),
                Node::Neg(a) => Node::Neg(at(&position, a)),
                other => other,
            });
        }
        Tape {
            nodes,
            roots: roots.iter().map(|r| position[r.index()]).collect(),
        }
    }

    /// Evaluates nodes in f32, every constant rounded to f32 first: what generated f32 code
    /// computes, operation for operation.
    pub fn eval_f32(&self, roots: &[NodeId], env: &dyn Fn(Var) -> f32) -> Vec<f32> {
        let max = roots.iter().map(|r| r.index()).max().map_or(0, |m| m + 1);
        let mut values: Vec<f32> = Vec::with_capacity(max);
        for node in &self.nodes[..max] {
            let value = match *node {
                Node::Const(bits) => f64::from_bits(bits) as f32,
                Node::Var(v) => env(v),
                Node::Add(a, b) => values[a.index()] + values[b.index()],
                Node::Mul(a, b) => values[a.index()] * values[b.index()],
                Node::Neg(a) => -values[a.index()],
            };
            values.push(value);
        }
        roots.iter().map(|r| values[r.index()]).collect()
    }

    /// Nodes reachable from `roots`, in increasing id order (a topological order). Linear in
    /// the size of the result, not of the graph.
    pub fn reachable(&self, roots: &[NodeId]) -> Vec<NodeId> {
        let mut seen: FxSet<NodeId> = FxSet::default();
        let mut out = Vec::new();
        let mut stack: Vec<NodeId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if !seen.insert(id) {
                continue;
            }
            out.push(id);
            match self.node(id) {
                Node::Add(a, b) | Node::Mul(a, b) => {
                    stack.push(a);
                    stack.push(b);
                }
                Node::Neg(a) => stack.push(a),
                _ => {}
            }
        }
        out.sort_unstable();
        out
    }

    /// Operation counts of the outputs `roots`, shared nodes once; a + (−b) counts as one addition.
    pub fn op_count(&self, roots: &[NodeId]) -> OpCount {
        let live = self.reachable(roots);
        let mut absorbed: FxSet<NodeId> = FxSet::default();
        let mut count = OpCount::default();
        for &id in &live {
            match self.node(id) {
                Node::Add(a, b) => {
                    count.add += 1;
                    for x in [a, b] {
                        if matches!(self.node(x), Node::Neg(_)) {
                            absorbed.insert(x);
                        }
                    }
                }
                Node::Mul(..) => count.mul += 1,
                _ => {}
            }
        }
        count.neg = live
            .iter()
            .filter(|&&id| matches!(self.node(id), Node::Neg(_)) && !absorbed.contains(&id))
            .count();
        count
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folds_structural_zeros_and_ones() {
        let mut g = Graph::new();
        let x = g.var(Var::Sin(0));
        let zero = g.zero();
        let one = g.one();
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.mul(one, x), x);
        assert_eq!(g.add(x, zero), x);
        let nx = g.neg(x);
        assert_eq!(g.add(x, nx), zero);
        assert_eq!(g.neg(nx), x);
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let six = g.mul(two, three);
        assert_eq!(g.const_value(six), Some(6.0));
    }

    #[test]
    fn hash_consing_shares_commuted_operands() {
        let mut g = Graph::new();
        let x = g.var(Var::Sin(0));
        let y = g.var(Var::Cos(1));
        assert_eq!(g.mul(x, y), g.mul(y, x));
        assert_eq!(g.add(x, y), g.add(y, x));
        let before = g.len();
        let _ = g.mul(x, y);
        assert_eq!(g.len(), before);
    }

    #[test]
    fn derivative_of_sin_cos_product_matches_finite_difference() {
        let mut g = Graph::new();
        let s = g.var(Var::Sin(0));
        let c = g.var(Var::Cos(0));
        let k = g.constant(1.7);
        let sc = g.mul(s, c);
        let f = g.mul(k, sc);
        let f = g.add(f, c);
        let mut memo = HashMap::new();
        let df = g.diff(f, 0, &mut memo);
        let at = |q: f64| {
            move |v: Var| match v {
                Var::Sin(_) => q.sin(),
                Var::Cos(_) => q.cos(),
                _ => 0.0,
            }
        };
        let q = 0.37;
        let h = 1e-6;
        let numeric = (g.eval(&[f], &at(q + h))[0] - g.eval(&[f], &at(q - h))[0]) / (2.0 * h);
        let symbolic = g.eval(&[df], &at(q))[0];
        assert!((numeric - symbolic).abs() < 1e-8, "{numeric} vs {symbolic}");
    }

    #[test]
    fn op_count_counts_shared_nodes_once() {
        let mut g = Graph::new();
        let x = g.var(Var::Sin(0));
        let y = g.var(Var::Cos(0));
        let xy = g.mul(x, y);
        let a = g.add(xy, x);
        let b = g.sub(xy, y);
        let count = g.op_count(&[a, b]);
        assert_eq!(
            count,
            OpCount {
                mul: 1,
                add: 2,
                neg: 0
            }
        );
    }
}

/// The nodes some outputs reach, in evaluation order ([`Graph::tape`]).
#[derive(Clone, Debug)]
pub struct Tape {
    nodes: Vec<Node>,
    roots: Vec<u32>,
}

impl Tape {
    /// The outputs' values, each variable read through `env` (as [`Graph::eval`]).
    pub fn eval(&self, env: &dyn Fn(Var) -> f64) -> Vec<f64> {
        let mut values: Vec<f64> = Vec::with_capacity(self.nodes.len());
        for node in &self.nodes {
            let value = match *node {
                Node::Const(bits) => f64::from_bits(bits),
                Node::Var(v) => env(v),
                Node::Add(a, b) => values[a.index()] + values[b.index()],
                Node::Mul(a, b) => values[a.index()] * values[b.index()],
                Node::Neg(a) => -values[a.index()],
            };
            values.push(value);
        }
        self.roots.iter().map(|&r| values[r as usize]).collect()
    }
}
