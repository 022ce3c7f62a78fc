//! The simplifying constructors: constant folding, neutral and absorbing elements, like
//! terms, constants and negations moved outwards, canonical operand order; and
//! substitution, which rebuilds through them.

use std::collections::HashMap;

use super::{Graph, Id, Node, powi_f64};

impl Graph {
    /// Constant-fold a value if it is finite.
    fn fold(&mut self, v: f64) -> Option<Id> {
        v.is_finite().then(|| self.constant(v))
    }

    /// `(c, x)` if `id` is `c * x` with a constant `c` and a non-constant `x`.
    pub(super) fn const_factor(&self, id: Id) -> Option<(f64, Id)> {
        match self.node(id) {
            Node::Mul(p, q) => match (self.as_const(p), self.as_const(q)) {
                (Some(c), None) => Some((c, q)),
                (None, Some(c)) => Some((c, p)),
                _ => None,
            },
            _ => None,
        }
    }

    /// `(c, x)` if `id` is `c + x` with a constant `c` and a non-constant `x`.
    fn const_term(&self, id: Id) -> Option<(f64, Id)> {
        match self.node(id) {
            Node::Add(p, q) => match (self.as_const(p), self.as_const(q)) {
                (Some(c), None) => Some((c, q)),
                (None, Some(c)) => Some((c, p)),
                _ => None,
            },
            _ => None,
        }
    }

    /// Split `id` into coefficient and base: `c*x -> (c, x)`, `-x -> (-1, x)`, `x -> (1, x)`.
    fn split_coeff(&self, id: Id) -> (f64, Id) {
        if let Some(cx) = self.const_factor(id) {
            return cx;
        }
        match self.node(id) {
            Node::Neg(x) => (-1.0, x),
            _ => (1.0, id),
        }
    }

    /// Split `id` into base and exponent: `x^n -> (x, n)`, `x -> (x, 1)`.
    fn split_pow(&self, id: Id) -> (Id, i32) {
        match self.node(id) {
            Node::Powi(x, n) => (x, n),
            _ => (id, 1),
        }
    }

    /// Build `node` through the simplifying constructors.
    ///
    /// `Node::Var(k)` must name an existing variable.
    pub fn build(&mut self, node: Node) -> Id {
        match node {
            Node::Const(bits) => self.constant(f64::from_bits(bits)),
            Node::Var(k) => self.vars[k as usize].1,
            Node::Add(a, b) => self.add(a, b),
            Node::Mul(a, b) => self.mul(a, b),
            Node::Neg(a) => self.neg(a),
            Node::Div(a, b) => self.div(a, b),
            Node::Sin(a) => self.sin(a),
            Node::Cos(a) => self.cos(a),
            Node::Sqrt(a) => self.sqrt(a),
            Node::Exp(a) => self.exp(a),
            Node::Ln(a) => self.ln(a),
            Node::Tanh(a) => self.tanh(a),
            Node::Powi(a, n) => self.powi(a, n),
            Node::Select { cond, nonneg, neg } => self.select_nonneg(cond, nonneg, neg),
            Node::Max(a, b) => self.max(a, b),
        }
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb)
            && let Some(r) = self.fold(x + y)
        {
            return r;
        }
        if ca == Some(0.0) {
            return b;
        }
        if cb == Some(0.0) {
            return a;
        }
        // Like terms: c1*x + c2*x -> (c1 + c2)*x.
        let (k1, x1) = self.split_coeff(a);
        let (k2, x2) = self.split_coeff(b);
        if x1 == x2
            && self.as_const(x1).is_none()
            && let Some(k) = self.fold(k1 + k2)
        {
            return self.mul(k, x1);
        }
        // Constants outwards: c1 + (c2 + x) -> (c1 + c2) + x, (c + x) + y -> c + (x + y).
        match (ca, cb) {
            (Some(c1), None) => {
                if let Some((c2, x)) = self.const_term(b)
                    && let Some(k) = self.fold(c1 + c2)
                {
                    return self.add(k, x);
                }
            }
            (None, Some(c1)) => {
                if let Some((c2, x)) = self.const_term(a)
                    && let Some(k) = self.fold(c1 + c2)
                {
                    return self.add(k, x);
                }
            }
            (None, None) => {
                if let Some((c, x)) = self.const_term(a) {
                    let s = self.add(x, b);
                    let k = self.constant(c);
                    return self.add(k, s);
                }
                if let Some((c, y)) = self.const_term(b) {
                    let s = self.add(a, y);
                    let k = self.constant(c);
                    return self.add(k, s);
                }
            }
            (Some(_), Some(_)) => {}
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Add(a, b))
    }

    /// `a - b`, represented as `a + (-b)`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        let nb = self.neg(b);
        self.add(a, nb)
    }

    /// `a * b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb)
            && let Some(r) = self.fold(x * y)
        {
            return r;
        }
        if ca == Some(0.0) || cb == Some(0.0) {
            return self.zero();
        }
        if ca == Some(1.0) {
            return b;
        }
        if cb == Some(1.0) {
            return a;
        }
        if ca == Some(-1.0) {
            return self.neg(b);
        }
        if cb == Some(-1.0) {
            return self.neg(a);
        }
        // Negations outwards.
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => return self.mul(x, y),
            (Node::Neg(x), _) => {
                let p = self.mul(x, b);
                return self.neg(p);
            }
            (_, Node::Neg(y)) => {
                let p = self.mul(a, y);
                return self.neg(p);
            }
            _ => {}
        }
        // Constant coefficients outwards: c1*(c2*x) -> (c1 c2)*x, (c*x)*y -> c*(x*y).
        match (ca, cb) {
            (Some(c1), None) => {
                if let Some((c2, x)) = self.const_factor(b)
                    && let Some(k) = self.fold(c1 * c2)
                {
                    return self.mul(k, x);
                }
            }
            (None, Some(c1)) => {
                if let Some((c2, x)) = self.const_factor(a)
                    && let Some(k) = self.fold(c1 * c2)
                {
                    return self.mul(k, x);
                }
            }
            (None, None) => {
                if let Some((c, x)) = self.const_factor(a) {
                    let p = self.mul(x, b);
                    let k = self.constant(c);
                    return self.mul(k, p);
                }
                if let Some((c, y)) = self.const_factor(b) {
                    let p = self.mul(a, y);
                    let k = self.constant(c);
                    return self.mul(k, p);
                }
                // Powers of the same base: x^m * x^n -> x^(m+n) for positive m, n.
                let (x1, n1) = self.split_pow(a);
                let (x2, n2) = self.split_pow(b);
                if x1 == x2
                    && n1 > 0
                    && n2 > 0
                    && let Some(n) = n1.checked_add(n2)
                {
                    return self.powi(x1, n);
                }
            }
            (Some(_), Some(_)) => {}
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Mul(a, b))
    }

    /// `a / b`.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        let (ca, cb) = (self.as_const(a), self.as_const(b));
        if let (Some(x), Some(y)) = (ca, cb)
            && let Some(r) = self.fold(x / y)
        {
            return r;
        }
        if cb == Some(1.0) {
            return a;
        }
        if cb == Some(-1.0) {
            return self.neg(a);
        }
        if ca == Some(0.0) && cb != Some(0.0) {
            return self.zero();
        }
        // Division by a power of two is an exact multiplication by its reciprocal.
        if let Some(c) = cb {
            let r = 1.0 / c;
            if c.is_finite() && r.is_normal() && c.abs().to_bits() & ((1u64 << 52) - 1) == 0 {
                let k = self.constant(r);
                return self.mul(k, a);
            }
        }
        match (self.node(a), self.node(b)) {
            (Node::Neg(x), Node::Neg(y)) => return self.div(x, y),
            (Node::Neg(x), _) => {
                let q = self.div(x, b);
                return self.neg(q);
            }
            (_, Node::Neg(y)) => {
                let q = self.div(a, y);
                return self.neg(q);
            }
            _ => {}
        }
        self.intern(Node::Div(a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(bits) => return self.constant(-f64::from_bits(bits)),
            Node::Neg(x) => return x,
            _ => {}
        }
        if let Some((c, x)) = self.const_factor(a) {
            let k = self.constant(-c);
            return self.mul(k, x);
        }
        if let Some((x, v)) = self.sub_form(a) {
            // -(x - v) = v - x
            let nx = self.neg(x);
            return self.add(v, nx);
        }
        self.intern(Node::Neg(a))
    }

    /// `sin(a)`.
    pub fn sin(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(bits) => {
                if let Some(r) = self.fold(f64::from_bits(bits).sin()) {
                    return r;
                }
            }
            Node::Neg(x) => {
                let s = self.sin(x);
                return self.neg(s);
            }
            _ => {}
        }
        self.intern(Node::Sin(a))
    }

    /// `cos(a)`.
    pub fn cos(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(bits) => {
                if let Some(r) = self.fold(f64::from_bits(bits).cos()) {
                    return r;
                }
            }
            Node::Neg(x) => return self.cos(x),
            _ => {}
        }
        self.intern(Node::Cos(a))
    }

    /// `sqrt(a)`.
    pub fn sqrt(&mut self, a: Id) -> Id {
        if let Some(v) = self.as_const(a)
            && let Some(r) = self.fold(v.sqrt())
        {
            return r;
        }
        self.intern(Node::Sqrt(a))
    }

    /// `exp(a)`; folded for a constant `a` when finite (`exp(0) = 1`).
    pub fn exp(&mut self, a: Id) -> Id {
        if let Some(v) = self.as_const(a)
            && let Some(r) = self.fold(v.exp())
        {
            return r;
        }
        self.intern(Node::Exp(a))
    }

    /// `ln(a)`, the natural logarithm; folded for a constant `a` when finite (`ln(1) = 0`,
    /// while `ln(0)` and the logarithm of a negative constant stay nodes).
    pub fn ln(&mut self, a: Id) -> Id {
        if let Some(v) = self.as_const(a)
            && let Some(r) = self.fold(v.ln())
        {
            return r;
        }
        self.intern(Node::Ln(a))
    }

    /// `tanh(a)`; folded for a constant `a` (`tanh(0) = 0`), and `tanh(-x) = -tanh(x)`, which
    /// libm's `tanh` keeps bit for bit (it works on `|x|` and copies the sign).
    pub fn tanh(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(bits) => {
                if let Some(r) = self.fold(f64::from_bits(bits).tanh()) {
                    return r;
                }
            }
            Node::Neg(x) => {
                let t = self.tanh(x);
                return self.neg(t);
            }
            _ => {}
        }
        self.intern(Node::Tanh(a))
    }

    /// `a^n` for an integer `n`.
    pub fn powi(&mut self, a: Id, n: i32) -> Id {
        if n == 0 {
            return self.one();
        }
        if n == 1 {
            return a;
        }
        match self.node(a) {
            Node::Const(bits) => {
                if let Some(r) = self.fold(powi_f64(f64::from_bits(bits), n)) {
                    return r;
                }
            }
            Node::Powi(x, m) => {
                if let Some(k) = m.checked_mul(n) {
                    return self.powi(x, k);
                }
            }
            Node::Neg(x) => {
                let p = self.powi(x, n);
                return if n % 2 == 0 { p } else { self.neg(p) };
            }
            _ => {}
        }
        self.intern(Node::Powi(a, n))
    }

    /// `a^2`.
    pub fn square(&mut self, a: Id) -> Id {
        self.powi(a, 2)
    }

    /// Sum of `terms` (left fold); the empty sum is 0.
    pub fn sum(&mut self, terms: impl IntoIterator<Item = Id>) -> Id {
        let mut acc = self.zero();
        for t in terms {
            acc = self.add(acc, t);
        }
        acc
    }

    /// Product of `factors` (left fold); the empty product is 1.
    pub fn product(&mut self, factors: impl IntoIterator<Item = Id>) -> Id {
        let mut acc = self.one();
        for f in factors {
            acc = self.mul(acc, f);
        }
        acc
    }

    /// `if cond >= 0 { nonneg } else { neg }`.
    ///
    /// Folds when `cond` is a constant or both branches are the same node.
    pub fn select_nonneg(&mut self, cond: Id, nonneg: Id, neg: Id) -> Id {
        if let Some(c) = self.as_const(cond) {
            return if c >= 0.0 { nonneg } else { neg };
        }
        if nonneg == neg {
            return nonneg;
        }
        self.intern(Node::Select { cond, nonneg, neg })
    }

    /// `max(a, b)` with the semantics of `f64::max`.
    pub fn max(&mut self, a: Id, b: Id) -> Id {
        if let (Some(x), Some(y)) = (self.as_const(a), self.as_const(b)) {
            return self.constant(x.max(y));
        }
        if a == b {
            return a;
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Max(a, b))
    }

    /// Replace nodes (normally variables) by expressions, simultaneously: the replacements
    /// themselves are not substituted into.  The first entry for a key wins.
    pub fn substitute(&mut self, e: Id, map: &[(Id, Id)]) -> Id {
        self.substitute_all(&[e], map)[0]
    }

    /// [`Graph::substitute`] into every one of `roots` in one sweep.
    pub fn substitute_all(&mut self, roots: &[Id], map: &[(Id, Id)]) -> Vec<Id> {
        let mut memo: HashMap<Id, Id> = HashMap::with_capacity(map.len());
        for &(k, v) in map {
            memo.entry(k).or_insert(v);
        }
        for n in self.reachable(roots) {
            if memo.contains_key(&n) {
                continue;
            }
            let node = self.node(n);
            let mapped = node.map_children(|c| memo[&c]);
            let new = if mapped == node {
                n
            } else {
                self.build(mapped)
            };
            memo.insert(n, new);
        }
        roots.iter().map(|r| memo[r]).collect()
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::testgen::{Rng, close, random_exprs};
    use crate::expr::{Graph, Node};

    #[test]
    fn simplifications() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let (zero, one) = (g.zero(), g.one());
        let two = g.constant(2.0);
        let three = g.constant(3.0);
        let m1 = g.constant(-1.0);
        // constant folding
        assert_eq!(g.add(two, three), g.constant(5.0));
        assert_eq!(g.mul(two, three), g.constant(6.0));
        assert_eq!(g.div(three, two), g.constant(1.5));
        assert_eq!(g.sub(two, three), m1);
        assert_eq!(g.neg(two), g.constant(-2.0));
        assert_eq!(g.sin(zero), zero);
        assert_eq!(g.cos(zero), one);
        let nine = g.constant(9.0);
        assert_eq!(g.sqrt(nine), three);
        assert_eq!(g.powi(three, 3), g.constant(27.0));
        assert_eq!(g.max(two, three), three);
        let n0 = g.neg(zero);
        assert_eq!(n0, zero);
        // no folding to non-finite values
        let d = g.div(one, zero);
        assert!(matches!(g.node(d), Node::Div(..)));
        let s = g.sqrt(m1);
        assert!(matches!(g.node(s), Node::Sqrt(_)));
        // neutral and absorbing elements
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.add(zero, x), x);
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.mul(one, x), x);
        assert_eq!(g.div(x, one), x);
        assert_eq!(g.div(zero, x), zero);
        assert_eq!(g.sub(x, x), zero);
        assert_eq!(g.sub(x, zero), x);
        let nx = g.neg(x);
        assert_eq!(g.mul(x, m1), nx);
        assert_eq!(g.div(x, m1), nx);
        assert_eq!(g.neg(nx), x);
        assert_eq!(g.add(x, nx), zero);
        assert_eq!(g.powi(x, 0), one);
        assert_eq!(g.powi(x, 1), x);
        assert_eq!(g.sum([]), zero);
        assert_eq!(g.sum([x]), x);
        // like terms
        let xx = g.add(x, x);
        assert_eq!(xx, g.mul(two, x));
        let x3 = g.mul(three, x);
        let five = g.constant(5.0);
        assert_eq!(g.add(xx, x3), g.mul(five, x));
        let six = g.constant(6.0);
        assert_eq!(g.mul(two, x3), g.mul(six, x));
        assert_eq!(g.sub(x3, x3), zero);
        assert_eq!(g.mul(x, x), g.square(x));
        let x2 = g.square(x);
        assert_eq!(g.mul(x2, x), g.powi(x, 3));
        assert_eq!(g.powi(x2, 3), g.powi(x, 6));
        assert_eq!(g.powi(nx, 2), x2);
        let half = g.constant(0.5);
        assert_eq!(g.div(x, two), g.mul(half, x));
        // negations
        let ny = g.neg(y);
        let xy = g.mul(x, y);
        assert_eq!(g.mul(nx, ny), xy);
        assert_eq!(g.mul(nx, y), g.neg(xy));
        let x_minus_y = g.sub(x, y);
        let y_minus_x = g.sub(y, x);
        assert_eq!(g.neg(x_minus_y), y_minus_x);
        let sx = g.sin(x);
        assert_eq!(g.sin(nx), g.neg(sx));
        assert_eq!(g.cos(nx), g.cos(x));
        // constants gathered
        let xp2 = g.add(x, two);
        assert_eq!(g.add(xp2, three), g.add(x, five));
        // select and max
        assert_eq!(g.select_nonneg(two, x, y), x);
        assert_eq!(g.select_nonneg(m1, x, y), y);
        assert_eq!(g.select_nonneg(zero, x, y), x);
        assert_eq!(g.select_nonneg(y, x, x), x);
        assert_eq!(g.max(x, x), x);
        assert_eq!(g.as_const(three), Some(3.0));
        assert_eq!(g.as_const(x), None);
    }

    #[test]
    fn exponentials_logarithms_and_tanh_fold_only_to_finite_values() {
        let mut g = Graph::new();
        let x = g.var("x");
        let (zero, one) = (g.zero(), g.one());
        assert_eq!(g.exp(zero), one);
        assert_eq!(g.ln(one), zero);
        assert_eq!(g.tanh(zero), zero);
        let two = g.constant(2.0);
        assert_eq!(g.exp(two), g.constant(2.0f64.exp()));
        assert_eq!(g.ln(two), g.constant(std::f64::consts::LN_2));
        assert_eq!(g.tanh(two), g.constant(2.0f64.tanh()));
        let m1 = g.constant(-1.0);
        assert_eq!(g.tanh(m1), g.constant(-(1.0f64.tanh())));
        // exp overflowing, ln(0) = -inf and ln of a negative number stay nodes
        let big = g.constant(710.0);
        let e = g.exp(big);
        assert_eq!(g.node(e), Node::Exp(big));
        let l0 = g.ln(zero);
        assert_eq!(g.node(l0), Node::Ln(zero));
        let lm = g.ln(m1);
        assert_eq!(g.node(lm), Node::Ln(m1));
        // tanh is odd; exp and ln are left as they are
        let nx = g.neg(x);
        let t = g.tanh(x);
        assert_eq!(g.node(t), Node::Tanh(x));
        assert_eq!(g.tanh(nx), g.neg(t));
        let en = g.exp(nx);
        assert_eq!(g.node(en), Node::Exp(nx));
        let ex = g.exp(x);
        let lx = g.ln(x);
        assert_eq!(g.node(ex), Node::Exp(x));
        assert_eq!(g.node(lx), Node::Ln(x));
        // rebuilding goes through the same constructors
        assert_eq!(g.build(Node::Tanh(nx)), g.neg(t));
        assert_eq!(g.build(Node::Exp(zero)), one);
        assert_eq!(g.substitute(lx, &[(x, one)]), zero);
    }

    /// `tanh(-x) = -tanh(x)` is a rewrite only if libm's tanh is odd bit for bit.
    #[test]
    fn tanh_is_odd_bit_for_bit() {
        let mut rng = Rng(17);
        for k in 0..100_000 {
            let scale = [1e-8, 1e-3, 0.1, 1.0, 5.0, 25.0][k % 6];
            let x = rng.uniform(0.0, scale);
            assert_eq!((-x).tanh().to_bits(), (-(x.tanh())).to_bits(), "{x}");
        }
    }

    #[test]
    fn simplified_graph_evaluates_like_plain_tree() {
        let mut g = Graph::new();
        let (vars, ids, trees) = random_exprs(&mut g, 7, 60, 5, 3);
        let mut rng = Rng(99);
        for _ in 0..20 {
            let x: Vec<f64> = (0..3).map(|_| rng.uniform(-1.5, 1.5)).collect();
            let got = g.eval(&ids, &|v| x[vars.iter().position(|&w| w == v).unwrap()]);
            for (t, v) in trees.iter().zip(got) {
                let want = t.eval(&x);
                assert!(close(v, want, 1e-9), "{v} vs {want}");
            }
        }
    }

    #[test]
    fn substitution() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let z = g.var("z");
        let s = g.sin(x);
        let e = g.mul(s, y);
        let sz = g.sin(z);
        assert_eq!(g.substitute(e, &[(x, z)]), g.mul(sz, y));
        // simultaneous swap
        let d = g.sub(x, y);
        let swapped = g.substitute(d, &[(x, y), (y, x)]);
        assert_eq!(swapped, g.sub(y, x));
        // substituting a constant triggers simplification
        let zero = g.zero();
        assert_eq!(g.substitute(e, &[(y, zero)]), zero);
        assert_eq!(g.substitute(e, &[]), e);
    }
}
