//! Algebraic clean-up of one function's outputs before emission.
//!
//! The recursions build each output as a tree of binary operations in the order the algorithm
//! happens to produce them, and hash-consing shares only identical trees. This pass rewrites a
//! function's outputs into an equal DAG with fewer operations, in rounds of two phases:
//!
//! 1. **Local algebra** ([`local`]). Every subtree whose inner nodes are used once is flattened
//!    into a sum of products over its atoms (inputs, constants, and nodes used more than once,
//!    which stay whole so that no work is repeated). Like terms merge (x + y − x = y); a sum that
//!    contains a multiple of what a shared node stands for uses that node instead, and a shared
//!    sum is opened where its terms then cancel with the others; products of sums are also tried
//!    multiplied out, and the cheaper form is kept. Common factors come out greedily
//!    (a·x + a·y → a·(x + y), constant factors too), and each sum and product is re-associated
//!    shallowest operand first, so that dependency chains get shorter, not longer.
//! 2. **Shared operand pairs** ([`share`]). Sums and products become n-ary sets of operands (a
//!    constant factor of an operand of a sum is its coefficient); an operand pair that several of
//!    them hold, in the same ratio, is computed once, most frequent pair first (what SymPy's `cse`
//!    does with the arguments of its n-ary `Add` and `Mul`).
//!
//! A round sees the uses the previous one left (a node that was shared may now be flattened into
//! its last user). The result of a round is kept only if it has fewer operations and a
//! dependency chain no longer than the function as derived.
//!
//! Deterministic: every decision is taken over id-ordered vectors or ordered maps; hash maps are
//! only looked up. Each phase is about linear in the size of the function (sums longer than
//! [`MAX_PAIRED`] pair only their first operands; products of sums are multiplied out only up to
//! [`EXPAND_CAP`] terms).

use super::graph::{FxMap, FxSet, Graph, Node, NodeId};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BTreeSet, BinaryHeap};

/// Rounds of both phases at most (a third one gains almost nothing).
const MAX_ROUNDS: usize = 2;

/// Products of sums are multiplied out only up to this many terms.
const EXPAND_CAP: usize = 32;

/// Shared nodes remembered per monomial for [`Local::contract`] (bounds its search).
const MAX_HOLDERS: usize = 16;

/// Openings [`Local::inline`] tries per sum, at least (twice the number of terms otherwise).
const INLINE_TRIES: usize = 64;

/// Clusters longer than this pair only their first operands in [`share`] (pair counts grow with
/// the square of the length).
const MAX_PAIRED: usize = 48;

/// Sums with at most this many products are factored by plain counting.
const SMALL_SUM: usize = 8;

/// Relative tolerance under which coefficients are equal or cancel: products of the same
/// constants formed in another order differ in the last bits.
const ROUNDING: f64 = 1e-12;

/// The rewritten outputs of one function: the same values with fewer operations, on a
/// dependency chain no longer than before.
pub fn optimize(g: &mut Graph, outputs: &[NodeId]) -> Vec<NodeId> {
    let score = |g: &Graph, o: &[NodeId]| {
        let c = g.op_count(o);
        (c.mul + c.add, c.neg, g.critical_path(o))
    };
    let mut best = outputs.to_vec();
    let mut best_score = score(g, &best);
    // Fewer operations on a longer chain are not faster: the derived chain is the limit.
    let critical = best_score.2;
    let mut current = best.clone();
    for _ in 0..MAX_ROUNDS {
        current = local(g, &current);
        current = share(g, &current);
        let s = score(g, &current);
        if s.2 <= critical && s < best_score {
            best_score = s;
            best.clone_from(&current);
        } else if s.0 >= best_score.0 {
            break;
        }
    }
    best
}

/// The operand uses of a function's nodes, and which nodes are outputs.
struct Uses {
    count: FxMap<NodeId, u32>,
    outputs: FxSet<NodeId>,
}

impl Uses {
    /// How often each live node is an operand (or an output); a negation passes its uses on to
    /// its operand, since it is free (it folds into a subtraction).
    fn new(g: &Graph, outputs: &[NodeId], live: &[NodeId]) -> Uses {
        let mut count: FxMap<NodeId, u32> = FxMap::default();
        count.reserve(live.len());
        for &o in outputs {
            *count.entry(o).or_default() += 1;
        }
        for &id in live {
            match g.node(id) {
                Node::Add(a, b) | Node::Mul(a, b) => {
                    *count.entry(a).or_default() += 1;
                    *count.entry(b).or_default() += 1;
                }
                Node::Neg(a) => *count.entry(a).or_default() += 1,
                Node::Const(_) | Node::Var(_) => {}
            }
        }
        for &id in live.iter().rev() {
            if let Node::Neg(a) = g.node(id) {
                let passed = count.get(&id).copied().unwrap_or(0).saturating_sub(1);
                *count.entry(a).or_default() += passed;
            }
        }
        Uses {
            count,
            outputs: outputs.iter().copied().collect(),
        }
    }

    fn of(&self, id: NodeId) -> u32 {
        self.count.get(&id).copied().unwrap_or(0)
    }

    /// Uses by other nodes only.
    fn as_operand(&self, id: NodeId, outputs: &[NodeId]) -> u32 {
        let as_output = outputs.iter().filter(|&&o| o == id).count();
        self.of(id)
            .saturating_sub(u32::try_from(as_output).unwrap_or(u32::MAX))
    }

    /// A node built on its own: an output, or an operation used more than once (negations never
    /// are, except as outputs: their operand carries their uses).
    fn boundary(&self, g: &Graph, id: NodeId) -> bool {
        match g.node(id) {
            Node::Const(_) | Node::Var(_) => false,
            Node::Neg(_) => self.outputs.contains(&id),
            Node::Add(..) | Node::Mul(..) => self.outputs.contains(&id) || self.of(id) >= 2,
        }
    }
}

/// Coefficients equal up to rounding.
fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= ROUNDING * a.abs().max(b.abs())
}

/// Whether two coefficients cancel up to rounding.
fn cancels(a: f64, b: f64) -> bool {
    a + b == 0.0 || (a + b).abs() <= ROUNDING * a.abs().max(b.abs())
}

/// ±1 when x is within rounding of it (a coefficient divided by a common factor).
fn snap_unit(x: f64) -> f64 {
    if close(x.abs(), 1.0) { x.signum() } else { x }
}

/// Multiplications of one term written out: its product, and a coefficient other than ±1.
fn term_cost(m: &Mono, c: f64) -> i64 {
    i64::try_from(m.len().saturating_sub(1)).unwrap_or(i64::MAX) + i64::from(c.abs() != 1.0)
}

/// A monomial: sorted atoms (with repetition); up to [`INLINE`] of them without allocating
/// (almost all of them: the pass makes millions).
#[derive(Clone, Debug)]
enum Mono {
    Inline(u8, [NodeId; INLINE]),
    Heap(Vec<NodeId>),
}

const INLINE: usize = 4;

impl Mono {
    fn new(atoms: &[NodeId]) -> Mono {
        if atoms.len() <= INLINE {
            let mut inline = [NodeId::default(); INLINE];
            inline[..atoms.len()].copy_from_slice(atoms);
            Mono::Inline(u8::try_from(atoms.len()).unwrap_or(0), inline)
        } else {
            Mono::Heap(atoms.to_vec())
        }
    }

    fn one(atom: NodeId) -> Mono {
        Mono::new(&[atom])
    }

    /// The monomial without the atom at `pos`.
    fn without(&self, pos: usize) -> Mono {
        merge_monos(&self[..pos], &self[pos + 1..])
    }
}

impl Default for Mono {
    fn default() -> Self {
        Mono::new(&[])
    }
}

impl std::ops::Deref for Mono {
    type Target = [NodeId];
    fn deref(&self) -> &[NodeId] {
        match self {
            Mono::Inline(n, atoms) => &atoms[..usize::from(*n)],
            Mono::Heap(atoms) => atoms,
        }
    }
}

impl PartialEq for Mono {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl Eq for Mono {}

impl std::hash::Hash for Mono {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        (**self).hash(state);
    }
}

impl PartialOrd for Mono {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Mono {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (**self).cmp(&**other)
    }
}

/// Σ coefficient·monomial + constant.
#[derive(Clone, Debug, Default)]
struct Lin {
    terms: Vec<(Mono, f64)>,
    konst: f64,
}

impl Lin {
    fn konst(v: f64) -> Self {
        Lin {
            terms: Vec::new(),
            konst: v,
        }
    }

    fn term(c: f64, mono: Mono) -> Self {
        if mono.is_empty() {
            return Lin::konst(c);
        }
        Lin {
            terms: vec![(mono, c)],
            konst: 0.0,
        }
    }

    fn scale(mut self, k: f64) -> Self {
        for t in &mut self.terms {
            t.1 *= k;
        }
        self.konst *= k;
        self
    }

    /// Terms, counting a constant as one.
    fn size(&self) -> usize {
        self.terms.len() + usize::from(self.konst != 0.0)
    }

    /// Like terms merged, zero terms dropped; terms in monomial order.
    fn merge(&mut self) {
        self.terms.sort_by(|a, b| a.0.cmp(&b.0));
        // (monomial, coefficient, largest magnitude merged into it)
        let mut out: Vec<(Mono, f64, f64)> = Vec::with_capacity(self.terms.len());
        for (m, c) in self.terms.drain(..) {
            match out.last_mut() {
                Some(last) if last.0 == m => {
                    last.1 += c;
                    last.2 = last.2.max(c.abs());
                }
                _ => out.push((m, c, c.abs())),
            }
        }
        // A term that cancels up to rounding is zero (0.1·x + 0.2·x − 0.3·x).
        self.terms = out
            .into_iter()
            .filter(|t| t.1 != 0.0 && t.1.abs() > ROUNDING * t.2)
            .map(|(m, c, _)| (m, c))
            .collect();
    }
}

fn merge_monos(a: &[NodeId], b: &[NodeId]) -> Mono {
    let n = a.len() + b.len();
    let (mut i, mut j) = (0, 0);
    let mut next = || {
        if j == b.len() || (i < a.len() && a[i] <= b[j]) {
            i += 1;
            a[i - 1]
        } else {
            j += 1;
            b[j - 1]
        }
    };
    if n > INLINE {
        Mono::Heap((0..n).map(|_| next()).collect())
    } else {
        let mut inline = [NodeId::default(); INLINE];
        for slot in &mut inline[..n] {
            *slot = next();
        }
        Mono::Inline(u8::try_from(n).unwrap_or(0), inline)
    }
}

/// The distinct atoms of a monomial.
fn distinct(m: &[NodeId]) -> impl Iterator<Item = NodeId> + '_ {
    m.iter()
        .enumerate()
        .filter(|&(i, x)| i == 0 || m[i - 1] != *x)
        .map(|(_, &x)| x)
}

/// (coefficient, monomial) of a built node: negations and constant factors are read off.
fn as_term(g: &Graph, id: NodeId) -> (f64, Mono) {
    match g.node(id) {
        Node::Const(bits) => (f64::from_bits(bits), Mono::default()),
        Node::Neg(x) => {
            let (c, m) = as_term(g, x);
            (-c, m)
        }
        Node::Mul(k, x) if g.const_value(k).is_some() => {
            let (c, m) = as_term(g, x);
            (c * g.const_value(k).unwrap_or(1.0), m)
        }
        _ => (1.0, Mono::one(id)),
    }
}

/// Sum or product of nodes, the two shallowest combined first (ties by id): a balanced tree
/// when the operands are equally deep, the deep operand last otherwise.
fn combine(g: &mut Graph, nodes: Vec<NodeId>, product: bool) -> NodeId {
    match nodes[..] {
        [] => return g.constant(if product { 1.0 } else { 0.0 }),
        [a] => return a,
        [a, b] => return if product { g.mul(a, b) } else { g.add(a, b) },
        _ => {}
    }
    let mut heap: BinaryHeap<Reverse<(u32, NodeId)>> = nodes
        .into_iter()
        .map(|n| Reverse((g.depth(n), n)))
        .collect();
    while heap.len() > 1 {
        let (Some(Reverse((_, a))), Some(Reverse((_, b)))) = (heap.pop(), heap.pop()) else {
            break;
        };
        let n = if product { g.mul(a, b) } else { g.add(a, b) };
        heap.push(Reverse((g.depth(n), n)));
    }
    match heap.pop() {
        Some(Reverse((_, n))) => n,
        None => g.constant(if product { 1.0 } else { 0.0 }),
    }
}

/// What a child contributes to its user's sum (a constant or a single term without building a
/// sum for it).
enum Part {
    Konst(f64),
    Term(f64, Mono),
    Sum(Lin),
}

impl Part {
    fn scale(self, k: f64) -> Part {
        match self {
            Part::Konst(c) => Part::Konst(c * k),
            Part::Term(c, m) => Part::Term(c * k, m),
            Part::Sum(l) => Part::Sum(l.scale(k)),
        }
    }

    fn add_to(self, out: &mut Lin, sign: f64) {
        match self {
            Part::Konst(c) => out.konst += sign * c,
            Part::Term(c, m) if m.is_empty() => out.konst += sign * c,
            Part::Term(c, m) => out.terms.push((m, sign * c)),
            Part::Sum(l) => {
                out.konst += sign * l.konst;
                out.terms
                    .extend(l.terms.into_iter().map(|(m, c)| (m, sign * c)));
            }
        }
    }

    fn into_lin(self) -> Lin {
        match self {
            Part::Konst(c) => Lin::konst(c),
            Part::Term(c, m) => Lin::term(c, m),
            Part::Sum(l) => l,
        }
    }
}

/// Phase 1 over one function.
struct Local<'g> {
    g: &'g mut Graph,
    uses: Uses,
    /// The rebuilt node of each boundary node processed so far.
    map: FxMap<NodeId, NodeId>,
    /// What each rebuilt shared node stands for (a merged sum), and the shared nodes by the
    /// monomials they hold.
    definitions: BTreeMap<NodeId, Lin>,
    holders: FxMap<Mono, Vec<NodeId>>,
    /// Whether products of sums are multiplied out while flattening.
    expand: bool,
    /// Whether the last flattening met a product of a sum (else multiplying out changes nothing).
    expandable: bool,
    /// Whether a common coefficient goes outside a sum also when that saves nothing there.
    scale_ties: bool,
    /// Whether a build met such a tie (else the other choice builds the same).
    tie_seen: bool,
    /// Nodes below the rebuilt ones: already paid for.
    built: FxSet<NodeId>,
}

/// Phase 1: every output and shared node rebuilt from its flattened, merged, factored sum.
fn local(g: &mut Graph, outputs: &[NodeId]) -> Vec<NodeId> {
    let live = g.reachable(outputs);
    let uses = Uses::new(g, outputs, &live);
    let mut map = FxMap::default();
    map.reserve(live.len() / 4);
    let mut ctx = Local {
        g,
        uses,
        map,
        definitions: BTreeMap::new(),
        holders: FxMap::default(),
        expand: false,
        expandable: false,
        scale_ties: false,
        tie_seen: false,
        built: FxSet::default(),
    };
    // Shared nodes in id order (operands first); outputs that nothing else reads last, the
    // smaller ones first, so that a larger one can be written with them.
    let mut last: Vec<(usize, NodeId)> = Vec::new();
    for &id in &live {
        if !ctx.uses.boundary(ctx.g, id) {
            continue;
        }
        if ctx.uses.as_operand(id, outputs) == 0 {
            last.push((ctx.expanded_size(id), id));
        } else {
            ctx.rebuild(id);
        }
    }
    last.sort_unstable();
    for (_, id) in last {
        ctx.rebuild(id);
    }
    outputs
        .iter()
        .map(|&o| ctx.map.get(&o).copied().unwrap_or(o))
        .collect()
}

impl Local<'_> {
    /// Rebuilds one boundary node: from its sum as flattened, and from the sum with its products
    /// of sums multiplied out (which can merge or cancel terms, or contain a sum built
    /// elsewhere); the one with fewer new operations (then the shallower) is kept.
    fn rebuild(&mut self, id: NodeId) {
        let mut best: Option<((usize, u32), NodeId, Lin)> = None;
        let mut plain_len = 0;
        for expand in [false, true] {
            if expand && !self.expandable {
                break;
            }
            self.expand = expand;
            self.expandable = false;
            let mut lin = self.flatten(id);
            self.expand = false;
            lin.merge();
            if !expand {
                plain_len = lin.terms.len();
            } else if lin.terms.len() <= plain_len {
                // Nothing was multiplied out: the same sum again.
                break;
            }
            let lin = self.substitute(lin);
            // A common coefficient taken out where it saves nothing may still pay off in a
            // user: both choices are built when the first met such a tie.
            for ties in [false, true] {
                self.scale_ties = ties;
                self.tie_seen = false;
                let node = self.factor(lin.terms.clone(), lin.konst);
                self.scale_ties = false;
                let cost = self.cost(node);
                if best.as_ref().is_none_or(|b| cost < b.0) {
                    best = Some((cost, node, lin.clone()));
                }
                if !self.tie_seen {
                    break;
                }
            }
        }
        if let Some((_, node, lin)) = best {
            self.map.insert(id, node);
            self.mark_built(node);
            self.define(node, lin);
        }
    }

    /// About how many terms a node's own sum has multiplied out, without building anything.
    fn expanded_size(&self, id: NodeId) -> usize {
        let mut size: FxMap<NodeId, usize> = FxMap::default();
        let mut stack = vec![(id, false)];
        while let Some((n, done)) = stack.pop() {
            let leaf = n != id
                && (self.uses.boundary(self.g, n)
                    || matches!(self.g.node(n), Node::Const(_) | Node::Var(_)));
            if !leaf && !done {
                match self.g.node(n) {
                    Node::Add(a, b) | Node::Mul(a, b) => {
                        stack.extend([(n, true), (a, false), (b, false)]);
                        continue;
                    }
                    Node::Neg(a) => {
                        stack.extend([(n, true), (a, false)]);
                        continue;
                    }
                    Node::Const(_) | Node::Var(_) => {}
                }
            }
            let get = |x: NodeId| size.get(&x).copied().unwrap_or(1);
            let s = match self.g.node(n) {
                _ if leaf => 1,
                Node::Add(a, b) => get(a) + get(b),
                Node::Mul(a, b) => (get(a) * get(b)).min(4 * EXPAND_CAP),
                Node::Neg(a) => get(a),
                Node::Const(_) | Node::Var(_) => 1,
            };
            size.insert(n, s);
        }
        size.get(&id).copied().unwrap_or(1)
    }

    /// Marks `root` and everything below it as paid for.
    fn mark_built(&mut self, root: NodeId) {
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            if !self.built.insert(n) {
                continue;
            }
            match self.g.node(n) {
                Node::Add(a, b) | Node::Mul(a, b) => stack.extend([a, b]),
                Node::Neg(a) => stack.push(a),
                Node::Const(_) | Node::Var(_) => {}
            }
        }
    }

    /// Operations below `root` not yet paid for, and the depth of `root`.
    fn cost(&self, root: NodeId) -> (usize, u32) {
        let mut seen: FxSet<NodeId> = FxSet::default();
        let mut stack = vec![root];
        let mut ops = 0;
        while let Some(n) = stack.pop() {
            if self.built.contains(&n) || !seen.insert(n) {
                continue;
            }
            match self.g.node(n) {
                Node::Add(a, b) | Node::Mul(a, b) => {
                    ops += 1;
                    stack.extend([a, b]);
                }
                Node::Neg(a) => stack.push(a),
                Node::Const(_) | Node::Var(_) => {}
            }
        }
        (ops, self.g.depth(root))
    }

    /// A child as its user sees it: atoms stay whole, a single-use subtree is flattened into it.
    fn child(&mut self, id: NodeId) -> Part {
        match self.g.node(id) {
            Node::Const(bits) => Part::Konst(f64::from_bits(bits)),
            Node::Var(_) => Part::Term(1.0, Mono::one(id)),
            _ if self.uses.boundary(self.g, id) => {
                let new = self.map.get(&id).copied().unwrap_or(id);
                // A negation is free, so it is read off; other factors of a shared node stay
                // inside it (pulling them out would repeat them in every user).
                match self.g.node(new) {
                    Node::Neg(x) => Part::Term(-1.0, Mono::one(x)),
                    Node::Const(bits) => Part::Konst(f64::from_bits(bits)),
                    _ => Part::Term(1.0, Mono::one(new)),
                }
            }
            _ => Part::Sum(self.flatten(id)),
        }
    }

    /// A node's own sum over atoms (sums walked iteratively: they can be long chains).
    fn flatten(&mut self, id: NodeId) -> Lin {
        let mut out = Lin::default();
        let mut stack = vec![(id, 1.0)];
        while let Some((n, sign)) = stack.pop() {
            let atom = n != id
                && (self.uses.boundary(self.g, n)
                    || matches!(self.g.node(n), Node::Const(_) | Node::Var(_)));
            match self.g.node(n) {
                _ if atom => {
                    let part = self.child(n);
                    part.add_to(&mut out, sign);
                }
                Node::Add(a, b) => stack.extend([(b, sign), (a, sign)]),
                Node::Neg(a) => stack.push((a, -sign)),
                Node::Mul(a, b) => {
                    let part = self.product(a, b);
                    part.add_to(&mut out, sign);
                }
                Node::Const(_) | Node::Var(_) => {
                    let part = self.child(n);
                    part.add_to(&mut out, sign);
                }
            }
        }
        out
    }

    fn product(&mut self, a: NodeId, b: NodeId) -> Part {
        let pa = self.child(a);
        let pb = self.child(b);
        match (pa, pb) {
            (Part::Konst(k), p) | (p, Part::Konst(k)) => p.scale(k),
            (Part::Term(ca, ma), Part::Term(cb, mb)) => Part::Term(ca * cb, merge_monos(&ma, &mb)),
            (pa, pb) => Part::Sum(self.product_of_sums(pa.into_lin(), pb.into_lin())),
        }
    }

    /// A product with a sum as a factor: multiplied out when flattening so, else the sum is
    /// built into one factor.
    fn product_of_sums(&mut self, mut la: Lin, mut lb: Lin) -> Lin {
        la.merge();
        lb.merge();
        let single = la.size() <= 1 && lb.size() <= 1;
        if !single {
            self.expandable = true;
        }
        if !(single || self.expand) || la.size() * lb.size() > EXPAND_CAP {
            let (ca, ma) = self.monomial(la);
            let (cb, mb) = self.monomial(lb);
            return Lin::term(ca * cb, merge_monos(&ma, &mb));
        }
        let mut out = Lin::konst(la.konst * lb.konst);
        for (m, c) in &la.terms {
            if lb.konst != 0.0 {
                out.terms.push((m.clone(), c * lb.konst));
            }
            for (n, d) in &lb.terms {
                out.terms.push((merge_monos(m, n), c * d));
            }
        }
        if la.konst != 0.0 {
            for (n, d) in &lb.terms {
                out.terms.push((n.clone(), d * la.konst));
            }
        }
        out
    }

    /// A factor of a product: a single term as it is, a sum built into one node.
    fn monomial(&mut self, mut lin: Lin) -> (f64, Mono) {
        lin.merge();
        if lin.konst == 0.0 && lin.terms.len() == 1 {
            let (m, c) = lin.terms.pop().unwrap_or_default();
            return (c, m);
        }
        lin = self.substitute(lin);
        let node = self.factor(lin.terms, lin.konst);
        as_term(self.g, node)
    }

    /// Records what a rebuilt node stands for (sums of two or more terms only).
    fn define(&mut self, node: NodeId, lin: Lin) {
        if lin.terms.len() < 2 || self.definitions.contains_key(&node) {
            return;
        }
        for (m, _) in &lin.terms {
            let list = self.holders.entry(m.clone()).or_default();
            if list.len() < MAX_HOLDERS {
                list.push(node);
            }
        }
        self.definitions.insert(node, lin);
    }

    /// A merged sum rewritten against the shared nodes' definitions.
    fn substitute(&mut self, lin: Lin) -> Lin {
        let lin = self.inline(lin);
        self.contract(lin)
    }

    /// Opens shared sums inside a merged sum where their terms then merge or cancel with the
    /// others enough to pay for it (s·(x + y) − s·x → s·y although x + y is shared). Each
    /// opening is priced from the terms it touches only.
    fn inline(&mut self, lin: Lin) -> Lin {
        if lin.terms.len() < 2 || self.definitions.is_empty() {
            return lin;
        }
        let openable =
            |defs: &BTreeMap<NodeId, Lin>, m: &Mono| m.iter().any(|a| defs.contains_key(a));
        if !lin.terms.iter().any(|t| openable(&self.definitions, &t.0)) {
            return lin;
        }
        let mut map: BTreeMap<Mono, f64> = lin.terms.into_iter().collect();
        let mut konst = lin.konst;
        let mut queue: Vec<Mono> = map
            .keys()
            .rev()
            .filter(|m| openable(&self.definitions, m))
            .cloned()
            .collect();
        let mut budget = INLINE_TRIES.max(2 * map.len());
        while let Some(m) = queue.pop() {
            if budget == 0 {
                break;
            }
            budget -= 1;
            let Some(&c) = map.get(&m) else { continue };
            for (pos, a) in m.iter().enumerate() {
                if pos > 0 && m[pos - 1] == *a {
                    continue;
                }
                let Some(d) = self.definitions.get(a) else {
                    continue;
                };
                let rest = m.without(pos);
                let mut landed: Vec<(Mono, f64)> = d
                    .terms
                    .iter()
                    .map(|(dm, dc)| (merge_monos(&rest, dm), c * dc))
                    .collect();
                if d.konst != 0.0 {
                    landed.push((rest, c * d.konst));
                }
                // Change of the cost written out: the term goes, each term of c·rest·d lands.
                let mut delta = -term_cost(&m, c) - 1;
                for (nm, nc) in &landed {
                    if nm.is_empty() {
                        continue;
                    }
                    match map.get(nm) {
                        Some(&old) if nm != &m => {
                            if cancels(old, *nc) {
                                delta -= term_cost(nm, old) + 1;
                            } else {
                                delta += term_cost(nm, old + nc) - term_cost(nm, old);
                            }
                        }
                        _ => delta += term_cost(nm, *nc) + 1,
                    }
                }
                if delta >= 0 {
                    continue;
                }
                map.remove(&m);
                for (nm, nc) in landed {
                    if nm.is_empty() {
                        konst += nc;
                        continue;
                    }
                    let entry = map.entry(nm.clone()).or_insert(0.0);
                    if cancels(*entry, nc) {
                        map.remove(&nm);
                    } else {
                        *entry += nc;
                        if openable(&self.definitions, &nm) {
                            queue.push(nm);
                        }
                    }
                }
                break;
            }
        }
        Lin {
            terms: map.into_iter().collect(),
            konst,
        }
    }

    /// Replaces k·(definition of a shared node) inside a merged sum by k·node, the largest
    /// definition that fits first, in one pass over the terms: the sum reuses the additions
    /// already paid for (with a gravity torque τ₂ = c₀·a − s₀·b, τ₁ = c₀·(a + x) − s₀·b
    /// multiplied out becomes τ₂ + c₀·x).
    fn contract(&mut self, lin: Lin) -> Lin {
        if lin.terms.len() < 2 || self.definitions.is_empty() {
            return lin;
        }
        if !lin.terms.iter().any(|t| self.holders.contains_key(&t.0)) {
            return lin;
        }
        let order: Vec<Mono> = lin.terms.iter().map(|t| t.0.clone()).collect();
        let mut map: BTreeMap<Mono, f64> = lin.terms.into_iter().collect();
        let mut konst = lin.konst;
        for m in order {
            let Some(&c) = map.get(&m) else { continue };
            let Some(list) = self.holders.get(&m) else {
                continue;
            };
            let mut best: Option<(usize, NodeId, f64)> = None;
            for &n in list {
                let d = &self.definitions[&n];
                let better = best
                    .is_none_or(|(len, id, _)| (d.terms.len(), Reverse(n)) > (len, Reverse(id)));
                if d.terms.len() > map.len() || !better {
                    continue;
                }
                let Ok(at) = d.terms.binary_search_by(|t| t.0.cmp(&m)) else {
                    continue;
                };
                let r = c / d.terms[at].1;
                let fits = d
                    .terms
                    .iter()
                    .all(|(dm, dc)| map.get(dm).is_some_and(|&lc| close(lc, r * dc)));
                if fits {
                    best = Some((d.terms.len(), n, r));
                }
            }
            let Some((_, n, r)) = best else { continue };
            let d = &self.definitions[&n];
            for (dm, _) in &d.terms {
                map.remove(dm);
            }
            konst -= r * d.konst;
            let (cn, mn) = as_term(self.g, n);
            let entry = map.entry(mn.clone()).or_insert(0.0);
            if cancels(*entry, cn * r) {
                map.remove(&mn);
            } else {
                *entry += cn * r;
            }
        }
        Lin {
            terms: map.into_iter().collect(),
            konst,
        }
    }

    /// Builds a merged sum: common atoms out first ([`Self::pull_factors`]), then a common
    /// coefficient, then constant factors shared by several terms; the terms are summed
    /// shallowest first.
    fn factor(&mut self, terms: Vec<(Mono, f64)>, konst: f64) -> NodeId {
        let mut terms = self.pull_factors(terms);
        // 9.81·x + 4.905·y → 9.81·(x + 0.5·y) where that costs nothing here: a user can then
        // merge the 9.81 with its own.
        let scale = self.common_scale(&terms);
        let konst = match scale {
            Some(k) => {
                for t in &mut terms {
                    t.1 = snap_unit(t.1 / k);
                }
                konst / k
            }
            None => konst,
        };
        // 0.5·x − 0.5·y → 0.5·(x − y).
        let mut by_scale: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
        for (i, (_, c)) in terms.iter().enumerate() {
            if c.abs() != 1.0 && c.is_normal() {
                by_scale.entry(c.abs().to_bits()).or_default().push(i);
            }
        }
        let mut taken = vec![false; terms.len()];
        let mut leaves = Vec::with_capacity(terms.len() + 1);
        for (bits, idx) in by_scale {
            if idx.len() < 2 {
                continue;
            }
            let group: Vec<(Mono, f64)> = idx
                .iter()
                .map(|&i| {
                    taken[i] = true;
                    (terms[i].0.clone(), terms[i].1.signum())
                })
                .collect();
            let sub = self.factor(group, 0.0);
            let (c, m) = as_term(self.g, sub);
            leaves.push((m, c * f64::from_bits(bits)));
        }
        for (i, t) in terms.into_iter().enumerate() {
            if !taken[i] {
                leaves.push(t);
            }
        }
        let mut nodes: Vec<NodeId> = leaves
            .into_iter()
            .map(|(m, c)| {
                let product = combine(self.g, m.to_vec(), true);
                let k = self.g.constant(c);
                self.g.mul(k, product)
            })
            .collect();
        if konst != 0.0 {
            nodes.push(self.g.constant(konst));
        }
        let sum = combine(self.g, nodes, false);
        match scale {
            Some(k) => {
                let k = self.g.constant(k);
                self.g.mul(k, sum)
            }
            None => sum,
        }
    }

    /// While an atom is a factor of two or more products, the first by [`rank`] comes out of
    /// them: a·x + a·y + b → a·(x + y) + b. Counts are kept up to date as
    /// terms come and go, so a level costs O(atoms · log).
    fn pull_factors(&mut self, terms: Vec<(Mono, f64)>) -> Vec<(Mono, f64)> {
        let products = terms.iter().filter(|t| t.0.len() >= 2).count();
        if products < 2 {
            return terms;
        }
        if products <= SMALL_SUM {
            return self.pull_factors_small(terms);
        }
        let mut f = Factoring::default();
        for (m, c) in terms {
            f.insert(self.g, m, c);
        }
        while let Some(&(_, _, atom)) = f.ranked.iter().next_back() {
            let mut group = Vec::new();
            for i in f.holders.remove(&atom).unwrap_or_default() {
                let Some((m, c)) = f.take(i) else { continue };
                match m.iter().position(|&x| x == atom) {
                    Some(pos) => group.push((m.without(pos), c)),
                    None => group.push((m, c)),
                }
            }
            let sub = self.factor(group, 0.0);
            let (c, m) = as_term(self.g, sub);
            f.insert(self.g, merge_monos(&m, &[atom]), c);
        }
        f.slots.into_iter().flatten().collect()
    }

    /// [`Self::pull_factors`] for a few products: the same choices, counted afresh each time.
    fn pull_factors_small(&mut self, mut terms: Vec<(Mono, f64)>) -> Vec<(Mono, f64)> {
        loop {
            let mut count: Vec<(NodeId, u32)> = Vec::with_capacity(2 * SMALL_SUM);
            for (m, _) in terms.iter().filter(|t| t.0.len() >= 2) {
                for x in distinct(m) {
                    match count.iter_mut().find(|e| e.0 == x) {
                        Some(e) => e.1 += 1,
                        None => count.push((x, 1)),
                    }
                }
            }
            let best = count
                .iter()
                .filter(|e| e.1 >= 2)
                .max_by_key(|e| rank(e.1, self.g.depth(e.0), e.0))
                .map(|e| e.0);
            let Some(atom) = best else {
                return terms;
            };
            let mut group = Vec::new();
            let mut rest = Vec::with_capacity(terms.len());
            for (m, c) in terms {
                match m.iter().position(|&x| x == atom) {
                    Some(pos) if m.len() >= 2 => group.push((m.without(pos), c)),
                    _ => rest.push((m, c)),
                }
            }
            let sub = self.factor(group, 0.0);
            let (c, m) = as_term(self.g, sub);
            let mut merged = Lin {
                terms: rest,
                konst: 0.0,
            };
            // The new term may coincide with one already there.
            merged.terms.push((merge_monos(&m, &[atom]), c));
            merged.merge();
            terms = merged.terms;
        }
    }

    /// A coefficient k whose removal (every coefficient divided by k, one multiplication by k)
    /// adds no multiplication: the most frequent one, the largest on a tie.
    fn common_scale(&mut self, terms: &[(Mono, f64)]) -> Option<f64> {
        let mut count: BTreeMap<u64, usize> = BTreeMap::new();
        for (_, c) in terms {
            if c.abs() != 1.0 && c.is_normal() {
                *count.entry(c.abs().to_bits()).or_default() += 1;
            }
        }
        // Bits of positive floats order as their values.
        let (&bits, _) = count.iter().max_by_key(|&(&b, &n)| (n, b))?;
        let k = f64::from_bits(bits);
        let before = terms.iter().filter(|t| t.1.abs() != 1.0).count();
        let after = 1 + terms
            .iter()
            .filter(|t| snap_unit(t.1 / k).abs() != 1.0)
            .count();
        if after == before {
            self.tie_seen = true;
            return self.scale_ties.then_some(k);
        }
        (after < before).then_some(k)
    }
}

/// The terms of a sum being factored, with how many products hold each atom.
#[derive(Default)]
struct Factoring {
    slots: Vec<Option<(Mono, f64)>>,
    by_mono: FxMap<Mono, usize>,
    /// Atom → slots of the products (two or more atoms) that hold it.
    holders: FxMap<NodeId, Vec<usize>>,
    count: FxMap<NodeId, u32>,
    /// [`rank`] of the atoms in two or more products.
    ranked: BTreeSet<(u32, u32, NodeId)>,
    depth: FxMap<NodeId, u32>,
}

/// The order in which common atoms come out of a sum (the largest first): the one in most
/// products, then the deepest, then the newest. A derived quantity is more particular to its
/// products than an input (sin, cos, λ), which is then left to be shared between sums
/// (measured: a UR5 regressor with 60 λ needs 18% fewer operations than with inputs first).
fn rank(count: u32, depth: u32, x: NodeId) -> (u32, u32, NodeId) {
    (count, depth, x)
}

impl Factoring {
    fn bump(&mut self, x: NodeId, up: bool) {
        let d = self.depth.get(&x).copied().unwrap_or(0);
        let c = self.count.entry(x).or_default();
        if *c >= 2 {
            self.ranked.remove(&rank(*c, d, x));
        }
        if up {
            *c += 1;
        } else {
            *c = c.saturating_sub(1);
        }
        if *c >= 2 {
            self.ranked.insert(rank(*c, d, x));
        }
    }

    fn insert(&mut self, g: &Graph, m: Mono, c: f64) {
        for &x in m.iter() {
            self.depth.insert(x, g.depth(x));
        }
        if let Some(&i) = self.by_mono.get(&m) {
            // The same monomial again (a built factor can coincide with an atom): merge.
            let cancel = self.slots[i].as_ref().is_some_and(|s| cancels(s.1, c));
            if cancel {
                self.take(i);
            } else if let Some(slot) = self.slots[i].as_mut() {
                slot.1 += c;
            }
            return;
        }
        let i = self.slots.len();
        if m.len() >= 2 {
            for x in distinct(&m) {
                self.holders.entry(x).or_default().push(i);
                self.bump(x, true);
            }
        }
        self.by_mono.insert(m.clone(), i);
        self.slots.push(Some((m, c)));
    }

    fn take(&mut self, i: usize) -> Option<(Mono, f64)> {
        let (m, c) = self.slots[i].take()?;
        self.by_mono.remove(&m);
        if m.len() >= 2 {
            for x in distinct(&m).collect::<Vec<_>>() {
                self.bump(x, false);
            }
        }
        Some((m, c))
    }
}

/// One n-ary sum or product of phase 2: its root and its operands.
struct Cluster {
    root: NodeId,
    product: bool,
    /// (symbol, coefficient): a symbol is an operand node or a shared pair (see [`Pairs`]). In a
    /// sum the constant factor of a single-use product is its operand's coefficient, so that
    /// 2·x + 2·y and x + y share x + y; in a product it is 1.
    items: Vec<(u32, f64)>,
}

/// Two symbols, the second one's coefficient relative to the first (its bits rounded, so that
/// ratios of differently rounded products meet), and whether the pair is a product.
type PairKey = (u32, u32, u64, bool);

/// Operand pairs that several clusters hold, most frequent first.
#[derive(Default)]
struct Pairs {
    /// The node of each leaf symbol; then each pair symbol a + r·b (a·b for products).
    leaf: Vec<NodeId>,
    pair: Vec<(u32, u32, f64)>,
    /// Pair → the clusters that hold it (sorted). Only pairs that two clusters held at the
    /// start, or that involve a new pair symbol, are tracked: no other pair can gain a holder.
    holders: FxMap<PairKey, Vec<usize>>,
    ranked: BTreeSet<(Reverse<usize>, PairKey)>,
    /// The ratio a rounded key stands for (the first one met).
    ratio: FxMap<PairKey, f64>,
    /// Symbols below this are operands; from it on, pairs.
    first_pair: u32,
}

/// Every operand pair of a cluster (of its first [`MAX_PAIRED`] operands).
fn for_pairs(cluster: &Cluster, mut f: impl FnMut(PairKey, f64)) {
    let items = &cluster.items;
    let n = items.len().min(MAX_PAIRED);
    for i in 0..n {
        for j in i + 1..n {
            if items[i].0 != items[j].0 || cluster.product {
                let (key, r) = Pairs::key(cluster.product, items[i], items[j]);
                f(key, r);
            }
        }
    }
}

impl Pairs {
    /// The key of two items and their ratio.
    fn key(product: bool, a: (u32, f64), b: (u32, f64)) -> (PairKey, f64) {
        let (a, b) = if a.0 <= b.0 { (a, b) } else { (b, a) };
        let r = if product { 1.0 } else { b.1 / a.1 };
        // To about 1e-13 relative.
        let bits = r.to_bits().wrapping_add(1 << 7) & !((1 << 8) - 1);
        ((a.0, b.0, bits, product), r)
    }

    fn adjust(&mut self, key: PairKey, r: f64, cluster: usize, add: bool) {
        let fresh = key.1 >= self.first_pair;
        let Some(set) = (if fresh {
            Some(self.holders.entry(key).or_default())
        } else {
            self.holders.get_mut(&key)
        }) else {
            return;
        };
        let before = set.len();
        match (set.binary_search(&cluster), add) {
            (Err(at), true) => set.insert(at, cluster),
            (Ok(at), false) => {
                set.remove(at);
            }
            _ => {}
        }
        let after = set.len();
        self.ratio.entry(key).or_insert(r);
        if before != after {
            if before >= 2 {
                self.ranked.remove(&(Reverse(before), key));
            }
            if after >= 2 {
                self.ranked.insert((Reverse(after), key));
            }
        }
    }

    fn register(&mut self, cluster: &Cluster, c: usize, add: bool) {
        for_pairs(cluster, |key, r| self.adjust(key, r, c, add));
    }

    /// Tracks the operand pairs that two or more clusters hold.
    fn start(&mut self, clusters: &[Cluster]) {
        self.first_pair = u32::try_from(self.leaf.len()).unwrap_or(u32::MAX);
        let mut count: FxMap<PairKey, u32> = FxMap::default();
        for cluster in clusters {
            for_pairs(cluster, |key, _| *count.entry(key).or_default() += 1);
        }
        for (c, cluster) in clusters.iter().enumerate() {
            for_pairs(cluster, |key, r| {
                if count.get(&key).is_some_and(|&n| n >= 2) {
                    self.holders.entry(key).or_default();
                    self.adjust(key, r, c, true);
                }
            });
        }
    }

    fn symbol(&mut self, symbols: &mut FxMap<NodeId, u32>, n: NodeId) -> u32 {
        let next = u32::try_from(self.leaf.len()).unwrap_or(u32::MAX);
        let s = *symbols.entry(n).or_insert(next);
        if s == next {
            self.leaf.push(n);
        }
        s
    }
}

/// Phase 2: sums and products as n-ary sets of operands; an operand pair that several of them
/// hold becomes one shared node, most frequent pair first.
fn share(g: &mut Graph, outputs: &[NodeId]) -> Vec<NodeId> {
    let live = g.reachable(outputs);
    let uses = Uses::new(g, outputs, &live);
    let mut pairs = Pairs::default();
    let mut symbols: FxMap<NodeId, u32> = FxMap::default();
    let mut clusters: Vec<Cluster> = Vec::new();
    let mut seen: FxSet<NodeId> = FxSet::default();
    let mut work: Vec<NodeId> = live
        .iter()
        .copied()
        .filter(|&id| uses.boundary(g, id))
        .collect();
    while let Some(root) = work.pop() {
        if !seen.insert(root) {
            continue;
        }
        let product = match g.node(root) {
            Node::Mul(..) => true,
            Node::Add(..) => false,
            Node::Neg(x) if matches!(g.node(x), Node::Add(..)) && !uses.boundary(g, x) => false,
            Node::Neg(x) => {
                if !uses.boundary(g, x) && !matches!(g.node(x), Node::Const(_) | Node::Var(_)) {
                    work.push(x);
                }
                continue;
            }
            Node::Const(_) | Node::Var(_) => continue,
        };
        let mut items: Vec<(u32, f64)> = Vec::new();
        let mut stack = vec![(root, 1.0)];
        while let Some((n, coef)) = stack.pop() {
            let inner = n == root || !uses.boundary(g, n);
            let (leaf, coef) = match g.node(n) {
                Node::Add(a, b) if inner && !product => {
                    stack.extend([(b, coef), (a, coef)]);
                    continue;
                }
                Node::Neg(a) if inner && !product => {
                    stack.push((a, -coef));
                    continue;
                }
                Node::Mul(a, b) if inner && product => {
                    stack.extend([(b, coef), (a, coef)]);
                    continue;
                }
                Node::Mul(k, x) if inner && !product && g.const_value(k).is_some() => {
                    (x, coef * g.const_value(k).unwrap_or(1.0))
                }
                _ => (n, coef),
            };
            if !matches!(g.node(leaf), Node::Const(_) | Node::Var(_)) && !uses.boundary(g, leaf) {
                work.push(leaf);
            }
            items.push((pairs.symbol(&mut symbols, leaf), coef));
        }
        items.sort_by_key(|a| a.0);
        if !product {
            // One operand twice (x and 2·x): one item.
            let mut merged: Vec<(u32, f64)> = Vec::with_capacity(items.len());
            for (s, c) in items {
                match merged.last_mut() {
                    Some(last) if last.0 == s => last.1 += c,
                    _ => merged.push((s, c)),
                }
            }
            merged.retain(|t| t.1 != 0.0);
            items = merged;
        }
        clusters.push(Cluster {
            root,
            product,
            items,
        });
    }
    pairs.start(&clusters);
    let leaves = pairs.first_pair;
    while let Some(&(_, key)) = pairs.ranked.iter().next() {
        let (a, b, _, _) = key;
        let r = pairs.ratio.get(&key).copied().unwrap_or(1.0);
        let p = leaves.saturating_add(u32::try_from(pairs.pair.len()).unwrap_or(u32::MAX));
        pairs.pair.push((a, b, r));
        let holders: Vec<usize> = pairs.holders[&key].clone();
        for c in holders {
            pairs.register(&clusters[c], c, false);
            let items = &mut clusters[c].items;
            let ia = items.iter().position(|&(s, _)| s == a);
            let ib = items
                .iter()
                .enumerate()
                .position(|(i, &(s, _))| s == b && Some(i) != ia);
            if let (Some(ia), Some(ib)) = (ia, ib) {
                let coef = items[ia].1;
                items.remove(ia.max(ib));
                items.remove(ia.min(ib));
                items.push((p, coef));
            }
            pairs.register(&clusters[c], c, true);
        }
    }
    // Rebuilt in id order of the roots, so that operands come first.
    clusters.sort_by_key(|c| c.root);
    let mut built: Vec<Option<NodeId>> = vec![None; pairs.leaf.len() + pairs.pair.len()];
    let mut map: FxMap<NodeId, NodeId> = FxMap::default();
    for cluster in &clusters {
        let mut nodes = Vec::with_capacity(cluster.items.len());
        for &(s, coef) in &cluster.items {
            let n = build_symbol(g, &pairs, &mut built, &map, s, cluster.product);
            let k = g.constant(coef);
            nodes.push(g.mul(k, n));
        }
        let new = combine(g, nodes, cluster.product);
        map.insert(cluster.root, new);
    }
    outputs.iter().map(|&o| rebuilt(g, &map, o)).collect()
}

/// A node as rebuilt: a cluster root's new node, the negation of one, or the node itself.
fn rebuilt(g: &mut Graph, map: &FxMap<NodeId, NodeId>, id: NodeId) -> NodeId {
    if let Some(&n) = map.get(&id) {
        return n;
    }
    match g.node(id) {
        Node::Neg(x) => {
            let inner = rebuilt(g, map, x);
            g.neg(inner)
        }
        _ => id,
    }
}

fn build_symbol(
    g: &mut Graph,
    pairs: &Pairs,
    built: &mut [Option<NodeId>],
    map: &FxMap<NodeId, NodeId>,
    s: u32,
    product: bool,
) -> NodeId {
    let i = s as usize;
    if let Some(n) = built[i] {
        return n;
    }
    let n = if i < pairs.leaf.len() {
        rebuilt(g, map, pairs.leaf[i])
    } else {
        let (a, b, r) = pairs.pair[i - pairs.leaf.len()];
        let x = build_symbol(g, pairs, built, map, a, product);
        let y = build_symbol(g, pairs, built, map, b, product);
        if product {
            g.mul(x, y)
        } else {
            let k = g.constant(r);
            let ry = g.mul(k, y);
            g.add(x, ry)
        }
    };
    built[i] = Some(n);
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::Var;

    fn env(v: Var) -> f64 {
        match v {
            Var::Sin(i) => (0.3 + f64::from(i)).sin(),
            Var::Cos(i) => (0.3 + f64::from(i)).cos(),
            Var::Lambda(i) => 0.7 + 0.13 * f64::from(i),
            Var::Qd(i) => -0.4 + 0.21 * f64::from(i),
            _ => 1.1,
        }
    }

    fn same_values(g: &Graph, a: &[NodeId], b: &[NodeId]) {
        let (x, y) = (g.eval(a, &env), g.eval(b, &env));
        for (u, v) in x.iter().zip(&y) {
            assert!((u - v).abs() <= 1e-12 * u.abs().max(1.0), "{u} vs {v}");
        }
    }

    #[test]
    fn pulls_out_common_factors() {
        let mut g = Graph::new();
        let (a, x, y, z) = (
            g.var(Var::Lambda(0)),
            g.var(Var::Lambda(1)),
            g.var(Var::Lambda(2)),
            g.var(Var::Lambda(3)),
        );
        // a·x + a·y + a·z: three multiplications, two additions; a·(x + y + z): one and two.
        let ax = g.mul(a, x);
        let ay = g.mul(a, y);
        let az = g.mul(a, z);
        let s = g.sum(&[ax, ay, az]);
        let out = optimize(&mut g, &[s]);
        same_values(&g, &[s], &out);
        let c = g.op_count(&out);
        assert_eq!((c.mul, c.add), (1, 2));
    }

    #[test]
    fn merges_terms_that_hash_consing_keeps_apart() {
        let mut g = Graph::new();
        let (x, y) = (g.var(Var::Lambda(0)), g.var(Var::Lambda(1)));
        // (x + y) − x, written so that no constructor sees the cancellation.
        let s = g.add(x, y);
        let nx = g.neg(x);
        let d = g.add(s, nx);
        let out = optimize(&mut g, &[d]);
        assert_eq!(out, vec![y]);
    }

    #[test]
    fn reuses_a_shared_sum_inside_a_larger_one() {
        let mut g = Graph::new();
        let (s0, c0) = (g.var(Var::Sin(0)), g.var(Var::Cos(0)));
        let (a, b, x) = (
            g.var(Var::Lambda(0)),
            g.var(Var::Lambda(1)),
            g.var(Var::Lambda(2)),
        );
        // τ₂ = c₀·a − s₀·b and τ₁ = c₀·(a + x) − s₀·b: τ₁ = τ₂ + c₀·x.
        let c0a = g.mul(c0, a);
        let s0b = g.mul(s0, b);
        let t2 = g.sub(c0a, s0b);
        let ax = g.add(a, x);
        let c0ax = g.mul(c0, ax);
        let t1 = g.sub(c0ax, s0b);
        let before = g.op_count(&[t1, t2]);
        let out = optimize(&mut g, &[t1, t2]);
        same_values(&g, &[t1, t2], &out);
        let after = g.op_count(&out);
        assert_eq!((before.mul, before.add), (3, 3));
        assert_eq!((after.mul, after.add), (3, 2));
    }

    #[test]
    fn shares_a_pair_of_operands_between_sums() {
        let mut g = Graph::new();
        let v: Vec<NodeId> = (0..4).map(|i| g.var(Var::Lambda(i))).collect();
        // x + y + z and 2·x + 2·y + w: x + y once.
        let s1 = g.sum(&[v[0], v[2], v[1]]);
        let two = g.constant(2.0);
        let x2 = g.mul(two, v[0]);
        let y2 = g.mul(two, v[1]);
        let p = g.add(x2, v[3]);
        let s2 = g.add(p, y2);
        let out = optimize(&mut g, &[s1, s2]);
        same_values(&g, &[s1, s2], &out);
        let c = g.op_count(&out);
        assert_eq!((c.mul, c.add), (1, 3));
    }

    #[test]
    fn never_lengthens_the_dependency_chain() {
        let mut g = Graph::new();
        // A long product chain and a sum of products of it: the rewrite may not deepen it.
        let v: Vec<NodeId> = (0..12).map(|i| g.var(Var::Lambda(i))).collect();
        let mut acc = v[0];
        let mut terms = Vec::new();
        for &x in &v[1..] {
            acc = g.mul(acc, x);
            let qd = g.var(Var::Qd(0));
            terms.push(g.mul(acc, qd));
        }
        let s = g.sum(&terms);
        let out = optimize(&mut g, &[s, acc]);
        same_values(&g, &[s, acc], &out);
        assert!(g.critical_path(&out) <= g.critical_path(&[s, acc]));
        let (before, after) = (g.op_count(&[s, acc]), g.op_count(&out));
        assert!(after.mul + after.add <= before.mul + before.add);
    }

    #[test]
    fn is_deterministic() {
        let build = || {
            let mut g = Graph::new();
            let v: Vec<NodeId> = (0..6).map(|i| g.var(Var::Lambda(i))).collect();
            let s = g.var(Var::Sin(0));
            let c = g.var(Var::Cos(0));
            let mut outs = Vec::new();
            for i in 0..5 {
                let a = g.mul(s, v[i]);
                let b = g.mul(c, v[i + 1]);
                let t = g.add(a, b);
                let k = g.constant(0.5 + f64::from(u8::try_from(i).unwrap_or(0)));
                let u = g.mul(k, t);
                outs.push(g.add(u, v[(i + 2) % 6]));
            }
            let out = optimize(&mut g, &outs);
            (g.len(), out)
        };
        assert_eq!(build(), build());
    }
}
