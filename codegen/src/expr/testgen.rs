//! Random expressions for the tests of this crate, with an independent reference evaluator.

use super::{Graph, Id};
use std::rc::Rc;

/// Deterministic splitmix64 generator.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub(crate) fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
    pub(crate) fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A plain expression tree, built and evaluated without any simplification.
pub(crate) enum T {
    Var(usize),
    Const(f64),
    Add(Rc<T>, Rc<T>),
    Sub(Rc<T>, Rc<T>),
    Mul(Rc<T>, Rc<T>),
    Div(Rc<T>, Rc<T>),
    Neg(Rc<T>),
    Sin(Rc<T>),
    Cos(Rc<T>),
    Sqrt(Rc<T>),
    Exp(Rc<T>),
    Ln(Rc<T>),
    Tanh(Rc<T>),
    Powi(Rc<T>, i32),
    Select(Rc<T>, Rc<T>, Rc<T>),
    Max(Rc<T>, Rc<T>),
}

impl T {
    pub(crate) fn eval(&self, x: &[f64]) -> f64 {
        match self {
            T::Var(i) => x[*i],
            T::Const(c) => *c,
            T::Add(a, b) => a.eval(x) + b.eval(x),
            T::Sub(a, b) => a.eval(x) - b.eval(x),
            T::Mul(a, b) => a.eval(x) * b.eval(x),
            T::Div(a, b) => a.eval(x) / b.eval(x),
            T::Neg(a) => -a.eval(x),
            T::Sin(a) => a.eval(x).sin(),
            T::Cos(a) => a.eval(x).cos(),
            T::Sqrt(a) => a.eval(x).sqrt(),
            T::Exp(a) => a.eval(x).exp(),
            T::Ln(a) => a.eval(x).ln(),
            T::Tanh(a) => a.eval(x).tanh(),
            T::Powi(a, n) => a.eval(x).powi(*n),
            T::Select(c, a, b) => {
                if c.eval(x) >= 0.0 {
                    a.eval(x)
                } else {
                    b.eval(x)
                }
            }
            T::Max(a, b) => a.eval(x).max(b.eval(x)),
        }
    }

    pub(crate) fn build(&self, g: &mut Graph, vars: &[Id]) -> Id {
        match self {
            T::Var(i) => vars[*i],
            T::Const(c) => g.constant(*c),
            T::Add(a, b) => {
                let (a, b) = (a.build(g, vars), b.build(g, vars));
                g.add(a, b)
            }
            T::Sub(a, b) => {
                let (a, b) = (a.build(g, vars), b.build(g, vars));
                g.sub(a, b)
            }
            T::Mul(a, b) => {
                let (a, b) = (a.build(g, vars), b.build(g, vars));
                g.mul(a, b)
            }
            T::Div(a, b) => {
                let (a, b) = (a.build(g, vars), b.build(g, vars));
                g.div(a, b)
            }
            T::Neg(a) => {
                let a = a.build(g, vars);
                g.neg(a)
            }
            T::Sin(a) => {
                let a = a.build(g, vars);
                g.sin(a)
            }
            T::Cos(a) => {
                let a = a.build(g, vars);
                g.cos(a)
            }
            T::Sqrt(a) => {
                let a = a.build(g, vars);
                g.sqrt(a)
            }
            T::Exp(a) => {
                let a = a.build(g, vars);
                g.exp(a)
            }
            T::Ln(a) => {
                let a = a.build(g, vars);
                g.ln(a)
            }
            T::Tanh(a) => {
                let a = a.build(g, vars);
                g.tanh(a)
            }
            T::Powi(a, n) => {
                let a = a.build(g, vars);
                g.powi(a, *n)
            }
            T::Select(c, a, b) => {
                let (c, a, b) = (c.build(g, vars), a.build(g, vars), b.build(g, vars));
                g.select_nonneg(c, a, b)
            }
            T::Max(a, b) => {
                let (a, b) = (a.build(g, vars), b.build(g, vars));
                g.max(a, b)
            }
        }
    }
}

/// `a^2 + c`, positive for `c > 0`.
fn positive(a: Rc<T>, c: f64) -> Rc<T> {
    Rc::new(T::Add(Rc::new(T::Powi(a, 2)), Rc::new(T::Const(c))))
}

/// `2a/(a^2 + 1)`, within [-1, 1].
fn bounded(a: Rc<T>) -> Rc<T> {
    let ratio = Rc::new(T::Div(a.clone(), positive(a, 1.0)));
    Rc::new(T::Mul(Rc::new(T::Const(2.0)), ratio))
}

/// Random expression over `n_vars` variables using every node kind, with sharing
/// through `pool`.  Divisions, square roots, logarithms and negative powers get positive
/// arguments, exponentials bounded ones (so none overflows).
pub(crate) fn random_tree(
    rng: &mut Rng,
    depth: u32,
    n_vars: usize,
    pool: &mut Vec<Rc<T>>,
) -> Rc<T> {
    if !pool.is_empty() && depth > 0 && rng.below(6) == 0 {
        return pool[rng.below(pool.len() as u64) as usize].clone();
    }
    let t = if depth == 0 {
        match rng.below(5) {
            0 => {
                const NICE: [f64; 7] = [0.0, 1.0, -1.0, 2.0, 0.5, -3.0, 0.25];
                T::Const(NICE[rng.below(NICE.len() as u64) as usize])
            }
            1 => T::Const((rng.uniform(-2.0, 2.0) * 1000.0).round() / 1000.0),
            _ => T::Var(rng.below(n_vars as u64) as usize),
        }
    } else {
        let mut sub = |rng: &mut Rng| random_tree(rng, depth - 1, n_vars, pool);
        match rng.below(17) {
            0 => T::Add(sub(rng), sub(rng)),
            1 => T::Sub(sub(rng), sub(rng)),
            2 | 3 => T::Mul(sub(rng), sub(rng)),
            4 => T::Div(sub(rng), positive(sub(rng), 0.5)),
            5 => T::Neg(sub(rng)),
            6 => T::Sin(sub(rng)),
            7 => T::Cos(sub(rng)),
            8 => T::Sqrt(positive(sub(rng), 0.25)),
            9 => {
                let n = rng.below(4) as i32;
                T::Powi(sub(rng), n)
            }
            10 => {
                let n = -(1 + rng.below(2) as i32);
                T::Powi(positive(sub(rng), 0.5), n)
            }
            11 => T::Powi(sub(rng), 2),
            12 => T::Select(sub(rng), sub(rng), sub(rng)),
            13 => T::Exp(bounded(sub(rng))),
            14 => T::Ln(positive(sub(rng), 0.25)),
            15 => T::Tanh(sub(rng)),
            _ => T::Max(sub(rng), sub(rng)),
        }
    };
    let t = Rc::new(t);
    pool.push(t.clone());
    t
}

/// `n` random expressions over variables `x0..x{n_vars}` built into `g`.
pub(crate) fn random_exprs(
    g: &mut Graph,
    seed: u64,
    n: usize,
    depth: u32,
    n_vars: usize,
) -> (Vec<Id>, Vec<Id>, Vec<Rc<T>>) {
    let vars: Vec<Id> = (0..n_vars).map(|i| g.var(&format!("x{i}"))).collect();
    let mut rng = Rng(seed);
    let mut pool = Vec::new();
    let trees: Vec<Rc<T>> = (0..n)
        .map(|_| random_tree(&mut rng, depth, n_vars, &mut pool))
        .collect();
    let ids = trees.iter().map(|t| t.build(g, &vars)).collect();
    (vars, ids, trees)
}

/// Whether `a` and `b` agree to the relative tolerance `rel` (absolute near zero).
pub(crate) fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}

#[cfg(test)]
mod tests {
    use super::random_exprs;
    use crate::expr::{Graph, Node};
    use std::collections::BTreeSet;

    /// The property tests over random expressions (the graph against the plain tree, the
    /// derivatives and tangents against finite differences, the tape and the emitted code
    /// against the graph) cover every node kind with the seeds and sizes they use.
    #[test]
    fn random_expressions_hold_every_node_kind() {
        for (seed, n) in [(3, 40), (7, 60), (11, 60), (13, 60), (21, 30)] {
            let mut g = Graph::new();
            let (_, ids, _) = random_exprs(&mut g, seed, n, 5, 3);
            let kinds: BTreeSet<&str> = g
                .reachable(&ids)
                .into_iter()
                .map(|id| match g.node(id) {
                    Node::Const(_) => "const",
                    Node::Var(_) => "var",
                    Node::Add(..) => "add",
                    Node::Mul(..) => "mul",
                    Node::Neg(_) => "neg",
                    Node::Div(..) => "div",
                    Node::Sin(_) => "sin",
                    Node::Cos(_) => "cos",
                    Node::Sqrt(_) => "sqrt",
                    Node::Exp(_) => "exp",
                    Node::Ln(_) => "ln",
                    Node::Tanh(_) => "tanh",
                    Node::Powi(..) => "powi",
                    Node::Select { .. } => "select",
                    Node::Max(..) => "max",
                })
                .collect();
            assert_eq!(kinds.len(), 15, "seed {seed}: only {kinds:?}");
        }
    }
}
