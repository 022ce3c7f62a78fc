//! Hash-consed expression DAG stored in an arena.
//!
//! Every node lives in [`Graph`], is identified by an [`Id`] and is unique: building the
//! same node twice returns the same id.  Children always have smaller ids than their
//! parents, so walking ids in increasing order is a topological order.  The constructors
//! apply cheap local simplifications (constant folding, neutral elements, like terms,
//! canonical operand order of commutative operations).
//!
//! Hash maps are used for lookup only, never iterated, so everything derived from a graph
//! is deterministic.
//!
//! This file holds the arena and its node types; the simplifying constructors are in
//! `simplify`, differentiation in `derivative`, reachability in `reach`, operation counts
//! in `op_count` and the readable rendering in `display`.

use std::collections::HashMap;
use std::fmt;

mod derivative;
mod display;
mod op_count;
mod reach;
mod simplify;
#[cfg(test)]
pub(crate) mod testgen;

pub use op_count::OpCount;

/// Identifier of a node of a [`Graph`]: an index into its node arena.
///
/// Children always have smaller ids than their parents.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct Id(u32);

impl Id {
    /// Index of the node in the arena of its graph.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One node of the expression graph.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A finite constant, stored as its `f64` bit pattern (`-0.0` is normalised to `0.0`).
    Const(u64),
    /// A variable: index into the variable table of the graph.
    Var(u32),
    /// Sum; the operand with the smaller id comes first.
    Add(Id, Id),
    /// Product; the operand with the smaller id comes first.
    Mul(Id, Id),
    /// Negation.
    Neg(Id),
    /// Quotient `numerator / denominator`.
    Div(Id, Id),
    /// Sine.
    Sin(Id),
    /// Cosine.
    Cos(Id),
    /// Square root.
    Sqrt(Id),
    /// Exponential `e^a`.
    Exp(Id),
    /// Natural logarithm.
    Ln(Id),
    /// Hyperbolic tangent.
    Tanh(Id),
    /// Integer power.
    Powi(Id, i32),
    /// `if cond >= 0 { nonneg } else { neg }`.
    Select {
        /// The value whose sign selects the branch.
        cond: Id,
        /// Value when `cond >= 0`.
        nonneg: Id,
        /// Value when `cond < 0` (or NaN).
        neg: Id,
    },
    /// Maximum (`f64::max`); the operand with the smaller id comes first.
    Max(Id, Id),
}

impl Node {
    /// The operands of the node, in storage order.
    pub fn children(self) -> impl Iterator<Item = Id> {
        let arr: [Option<Id>; 3] = match self {
            Node::Const(_) | Node::Var(_) => [None, None, None],
            Node::Neg(a)
            | Node::Sin(a)
            | Node::Cos(a)
            | Node::Sqrt(a)
            | Node::Exp(a)
            | Node::Ln(a)
            | Node::Tanh(a)
            | Node::Powi(a, _) => [Some(a), None, None],
            Node::Add(a, b) | Node::Mul(a, b) | Node::Div(a, b) | Node::Max(a, b) => {
                [Some(a), Some(b), None]
            }
            Node::Select { cond, nonneg, neg } => [Some(cond), Some(nonneg), Some(neg)],
        };
        arr.into_iter().flatten()
    }

    /// The same node with every operand replaced by `f(operand)`.
    pub fn map_children(self, mut f: impl FnMut(Id) -> Id) -> Node {
        match self {
            Node::Const(_) | Node::Var(_) => self,
            Node::Add(a, b) => Node::Add(f(a), f(b)),
            Node::Mul(a, b) => Node::Mul(f(a), f(b)),
            Node::Neg(a) => Node::Neg(f(a)),
            Node::Div(a, b) => Node::Div(f(a), f(b)),
            Node::Sin(a) => Node::Sin(f(a)),
            Node::Cos(a) => Node::Cos(f(a)),
            Node::Sqrt(a) => Node::Sqrt(f(a)),
            Node::Exp(a) => Node::Exp(f(a)),
            Node::Ln(a) => Node::Ln(f(a)),
            Node::Tanh(a) => Node::Tanh(f(a)),
            Node::Powi(a, n) => Node::Powi(f(a), n),
            Node::Select { cond, nonneg, neg } => Node::Select {
                cond: f(cond),
                nonneg: f(nonneg),
                neg: f(neg),
            },
            Node::Max(a, b) => Node::Max(f(a), f(b)),
        }
    }
}

/// Integer power with the same rounding as the emitted code (`a * a` for squares).
pub(crate) fn powi_f64(v: f64, n: i32) -> f64 {
    if n == 2 { v * v } else { v.powi(n) }
}

/// Numeric value of a non-variable node given the values of its operands.
///
/// This is the single definition of the semantics shared by [`Graph::eval`] and the tape.
pub(crate) fn apply(node: Node, v: impl Fn(Id) -> f64) -> f64 {
    match node {
        Node::Const(bits) => f64::from_bits(bits),
        Node::Var(_) => unreachable!("variables have no operands to apply"),
        Node::Add(a, b) => v(a) + v(b),
        Node::Mul(a, b) => v(a) * v(b),
        Node::Neg(a) => -v(a),
        Node::Div(a, b) => v(a) / v(b),
        Node::Sin(a) => v(a).sin(),
        Node::Cos(a) => v(a).cos(),
        Node::Sqrt(a) => v(a).sqrt(),
        Node::Exp(a) => v(a).exp(),
        Node::Ln(a) => v(a).ln(),
        Node::Tanh(a) => v(a).tanh(),
        Node::Powi(a, n) => powi_f64(v(a), n),
        Node::Select { cond, nonneg, neg } => {
            if v(cond) >= 0.0 {
                v(nonneg)
            } else {
                v(neg)
            }
        }
        Node::Max(a, b) => v(a).max(v(b)),
    }
}

/// Hash-consed arena of expression nodes with a variable table.
#[derive(Clone, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    memo: HashMap<Node, Id>,
    vars: Vec<(String, Id)>,
    var_ids: HashMap<String, Id>,
    diff_cache: HashMap<(Id, Id), Id>,
}

impl fmt::Debug for Graph {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Graph")
            .field("nodes", &self.nodes)
            .field("vars", &self.vars)
            .finish_non_exhaustive()
    }
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Graph {
        Graph::default()
    }

    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.memo.get(&node) {
            return id;
        }
        let id = Id(u32::try_from(self.nodes.len()).expect("expression graph exceeds u32 ids"));
        debug_assert!(node.children().all(|c| c < id), "child id not below parent");
        self.nodes.push(node);
        self.memo.insert(node, id);
        id
    }

    /// The id of `node` if it already exists in the graph (no simplification, no insertion).
    pub fn lookup(&self, node: Node) -> Option<Id> {
        self.memo.get(&node).copied()
    }

    /// The variable called `name`, created on first use (same name, same id).
    pub fn var(&mut self, name: &str) -> Id {
        if let Some(&id) = self.var_ids.get(name) {
            return id;
        }
        let k = u32::try_from(self.vars.len()).expect("too many variables");
        let id = self.intern(Node::Var(k));
        self.vars.push((name.to_owned(), id));
        self.var_ids.insert(name.to_owned(), id);
        id
    }

    /// Name of the variable `id`, or `None` if `id` is not a variable.
    pub fn var_name(&self, id: Id) -> Option<&str> {
        match self.node(id) {
            Node::Var(k) => Some(self.vars[k as usize].0.as_str()),
            _ => None,
        }
    }

    /// All variables with their names, in creation order.
    pub fn vars(&self) -> impl Iterator<Item = (Id, &str)> {
        self.vars.iter().map(|(name, id)| (*id, name.as_str()))
    }

    /// A constant.  `-0.0` is stored as `0.0`; constants must not be NaN (debug assertion).
    pub fn constant(&mut self, v: f64) -> Id {
        debug_assert!(!v.is_nan(), "NaN constant in expression graph");
        let v = if v == 0.0 {
            0.0
        } else if v.is_nan() {
            f64::NAN
        } else {
            v
        };
        self.intern(Node::Const(v.to_bits()))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> Id {
        self.constant(0.0)
    }

    /// The constant 1.
    pub fn one(&mut self) -> Id {
        self.constant(1.0)
    }

    /// The value of `id` if it is a constant.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    /// The node `id`.
    pub fn node(&self, id: Id) -> Node {
        self.nodes[id.index()]
    }

    /// Number of nodes in the graph.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Numeric values of `roots`, with `vars` giving the value of each variable node.
    pub fn eval(&self, roots: &[Id], vars: &dyn Fn(Id) -> f64) -> Vec<f64> {
        let order = self.reachable(roots);
        let mut vals = vec![0.0; order.last().map_or(0, |l| l.index() + 1)];
        for n in order {
            vals[n.index()] = match self.node(n) {
                Node::Var(_) => vars(n),
                node => apply(node, |c| vals[c.index()]),
            };
        }
        roots.iter().map(|r| vals[r.index()]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hash_consing_and_canonical_order() {
        let mut g = Graph::new();
        let a = g.var("a");
        let b = g.var("b");
        assert_eq!(g.var("a"), a);
        let ab = g.add(a, b);
        assert_eq!(g.add(b, a), ab);
        let m = g.mul(b, ab);
        assert_eq!(g.mul(ab, b), m);
        assert_eq!(g.max(b, a), g.max(a, b));
        let len = g.len();
        for _ in 0..3 {
            let ab2 = g.add(b, a);
            let s = g.sin(ab2);
            let c = g.cos(ab2);
            let p = g.mul(s, c);
            let _ = g.div(p, a);
        }
        let after_first = g.len();
        assert!(after_first > len);
        let ab2 = g.add(b, a);
        let s = g.sin(ab2);
        let c = g.cos(ab2);
        let p = g.mul(s, c);
        let _ = g.div(p, a);
        assert_eq!(
            g.len(),
            after_first,
            "repeated construction must not grow the graph"
        );
        assert_eq!(g.constant(-0.0), g.zero());
        assert_eq!(
            g.lookup(Node::Const(0.0f64.to_bits())),
            Some(g.constant(0.0))
        );
        let names: Vec<_> = g.vars().map(|(id, n)| (id, n.to_owned())).collect();
        assert_eq!(names, vec![(a, "a".to_owned()), (b, "b".to_owned())]);
        assert_eq!(g.var_name(a), Some("a"));
        assert_eq!(g.var_name(ab), None);
        // children below parents
        for i in 0..g.len() {
            let id = Id(i as u32);
            assert!(g.node(id).children().all(|c| c < id));
        }
    }
}
