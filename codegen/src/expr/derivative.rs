//! Exact differentiation, memoised per node and variable, and forward-mode tangents.

use super::{Graph, Id, Node};
use std::collections::HashMap;

impl Graph {
    /// Exact derivative of `e` with respect to the variable `x`, memoised per `(e, x)`.
    ///
    /// # Panics
    /// If `x` is not a variable.
    pub fn diff(&mut self, e: Id, x: Id) -> Id {
        assert!(
            matches!(self.node(x), Node::Var(_)),
            "derivative with respect to a non-variable node"
        );
        if let Some(&d) = self.diff_cache.get(&(e, x)) {
            return d;
        }
        // Collect the nodes below `e` whose derivative is not cached yet, then sweep them
        // forward in topological (increasing id) order.
        let mut todo = Vec::new();
        let mut seen = std::collections::HashSet::new();
        let mut stack = vec![e];
        while let Some(n) = stack.pop() {
            if self.diff_cache.contains_key(&(n, x)) || !seen.insert(n) {
                continue;
            }
            todo.push(n);
            stack.extend(self.node(n).children());
        }
        todo.sort_unstable();
        for n in todo {
            let d = match self.node(n) {
                Node::Var(_) if n == x => self.one(),
                Node::Var(_) => self.zero(),
                _ => self.chain_rule(n, &|g: &Graph, c: Id| g.diff_cache[&(c, x)]),
            };
            self.diff_cache.insert((n, x), d);
        }
        self.diff_cache[&(e, x)]
    }

    /// Forward-mode tangents of `roots`: `Σ_x ∂root/∂x · seed(x)` over the variables x, with
    /// `seed(x)` the tangent of variable x (an expression of the graph) or `None` for zero.
    ///
    /// One sweep over the nodes below the roots builds each node's tangent from its
    /// operands' (at most about three times the nodes of the roots), where summing
    /// [`Graph::diff`] over the variables would build one derivative graph per variable.
    pub fn tangents(&mut self, roots: &[Id], seed: &dyn Fn(Id) -> Option<Id>) -> Vec<Id> {
        let order = self.reachable(roots);
        // lookup only: the sweep follows `order`, so the result does not depend on hashing
        let mut tangent: HashMap<Id, Id> = HashMap::with_capacity(order.len());
        for n in order {
            let t = match self.node(n) {
                Node::Var(_) => match seed(n) {
                    Some(t) => t,
                    None => self.zero(),
                },
                _ => self.chain_rule(n, &|_: &Graph, c: Id| tangent[&c]),
            };
            tangent.insert(n, t);
        }
        roots.iter().map(|r| tangent[r]).collect()
    }

    /// The derivative of the non-variable node `n` from its operands' derivatives `d`.
    fn chain_rule(&mut self, n: Id, d: &dyn Fn(&Graph, Id) -> Id) -> Id {
        match self.node(n) {
            Node::Const(_) => self.zero(),
            Node::Var(_) => unreachable!("variables are seeded by the caller"),
            Node::Add(a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                self.add(da, db)
            }
            Node::Mul(a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                let p = self.mul(da, b);
                let q = self.mul(a, db);
                self.add(p, q)
            }
            Node::Neg(a) => {
                let da = d(self, a);
                self.neg(da)
            }
            Node::Div(a, b) => {
                // d(a/b) = (da - (a/b) db) / b
                let (da, db) = (d(self, a), d(self, b));
                let t = self.mul(n, db);
                let num = self.sub(da, t);
                self.div(num, b)
            }
            Node::Sin(a) => {
                let da = d(self, a);
                let c = self.cos(a);
                self.mul(c, da)
            }
            Node::Cos(a) => {
                let da = d(self, a);
                let s = self.sin(a);
                let p = self.mul(s, da);
                self.neg(p)
            }
            Node::Sqrt(a) => {
                // d sqrt(a) = da / (2 sqrt(a))
                let da = d(self, a);
                let two = self.constant(2.0);
                let den = self.mul(two, n);
                self.div(da, den)
            }
            Node::Exp(a) => {
                // d exp(a) = exp(a) da, the node itself
                let da = d(self, a);
                self.mul(n, da)
            }
            Node::Ln(a) => {
                // d ln(a) = da / a
                let da = d(self, a);
                self.div(da, a)
            }
            Node::Tanh(a) => {
                // d tanh(a) = (1 - tanh(a)^2) da, the node itself squared
                let da = d(self, a);
                let one = self.one();
                let t2 = self.square(n);
                let slope = self.sub(one, t2);
                self.mul(slope, da)
            }
            Node::Powi(a, k) => {
                let da = d(self, a);
                let kc = self.constant(f64::from(k));
                let p = match k.checked_sub(1) {
                    Some(k1) => self.powi(a, k1),
                    None => self.div(n, a),
                };
                let kp = self.mul(kc, p);
                self.mul(kp, da)
            }
            Node::Select { cond, nonneg, neg } => {
                let (dp, dq) = (d(self, nonneg), d(self, neg));
                self.select_nonneg(cond, dp, dq)
            }
            Node::Max(a, b) => {
                let (da, db) = (d(self, a), d(self, b));
                let c = self.sub(a, b);
                self.select_nonneg(c, da, db)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::testgen::{Rng, close, random_exprs};
    use crate::expr::{Graph, Id, Node};

    /// Central difference with Richardson extrapolation, or `None` near a kink or jump.
    fn fd(g: &Graph, e: Id, vars: &[Id], x: &[f64], k: usize) -> Option<f64> {
        let f = |dx: f64| {
            let mut y = x.to_vec();
            y[k] += dx;
            g.eval(&[e], &|v| y[vars.iter().position(|&w| w == v).unwrap()])[0]
        };
        let h = 1e-3 * (1.0 + x[k].abs());
        let d1 = (f(h) - f(-h)) / (2.0 * h);
        let d2 = (f(h / 2.0) - f(-h / 2.0)) / h;
        let r = (4.0 * d2 - d1) / 3.0;
        (r.is_finite() && (d1 - d2).abs() <= 1e-4 * (1.0 + d2.abs())).then_some(r)
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let mut g = Graph::new();
        let (vars, ids, _) = random_exprs(&mut g, 11, 60, 5, 3);
        let mut rng = Rng(5);
        let (mut checked, mut skipped, mut nonzero) = (0, 0, 0);
        for &e in &ids {
            let ds: Vec<Id> = vars.iter().map(|&v| g.diff(e, v)).collect();
            for _ in 0..3 {
                let x: Vec<f64> = (0..3).map(|_| rng.uniform(-1.5, 1.5)).collect();
                let exact = g.eval(&ds, &|v| x[vars.iter().position(|&w| w == v).unwrap()]);
                for (k, &dk) in exact.iter().enumerate() {
                    match fd(&g, e, &vars, &x, k) {
                        Some(approx) => {
                            checked += 1;
                            nonzero += usize::from(dk != 0.0);
                            assert!(
                                close(dk, approx, 1e-8),
                                "d/d{k} of {} at {x:?}: {dk} vs {approx}",
                                g.display(e),
                            );
                        }
                        None => skipped += 1,
                    }
                }
            }
        }
        assert!(
            skipped * 10 < checked,
            "{skipped} skipped, {checked} checked"
        );
        assert!(nonzero > 150, "only {nonzero} non-zero derivatives checked");
        // memoised: same id, no growth
        let len = g.len();
        let d = g.diff(ids[0], vars[0]);
        assert_eq!(g.diff(ids[0], vars[0]), d);
        assert_eq!(g.len(), len);
    }

    #[test]
    fn tangents_are_derivatives_along_the_seed() {
        let mut g = Graph::new();
        let (vars, ids, _) = random_exprs(&mut g, 13, 60, 5, 3);
        // the tangent direction: one variable per input, not an input itself
        let dirs: Vec<Id> = (0..vars.len()).map(|k| g.var(&format!("d{k}"))).collect();
        let seed = |v: Id| vars.iter().position(|&w| w == v).map(|k| dirs[k]);
        let tangents = g.tangents(&ids, &seed);
        let grads: Vec<Vec<Id>> = ids
            .iter()
            .map(|&e| vars.iter().map(|&v| g.diff(e, v)).collect())
            .collect();
        let mut rng = Rng(9);
        let mut nonzero = 0;
        for _ in 0..5 {
            let x: Vec<f64> = (0..3).map(|_| rng.uniform(-1.5, 1.5)).collect();
            let dx: Vec<f64> = (0..3).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let value = |v: Id| match vars.iter().position(|&w| w == v) {
                Some(k) => x[k],
                None => dx[dirs.iter().position(|&w| w == v).unwrap()],
            };
            let along = g.eval(&tangents, &value);
            for (e, grad) in grads.iter().enumerate() {
                let parts = g.eval(grad, &value);
                let want: f64 = parts.iter().zip(&dx).map(|(d, s)| d * s).sum();
                nonzero += usize::from(want != 0.0);
                assert!(
                    close(along[e], want, 1e-12),
                    "tangent of {} at {x:?} along {dx:?}: {} vs {want}",
                    g.display(ids[e]),
                    along[e]
                );
            }
        }
        assert!(nonzero > 100, "only {nonzero} non-zero tangents checked");
    }

    /// exp, ln and tanh of composite arguments: their derivatives by the graph against the
    /// closed forms written out in f64, and against finite differences.
    #[test]
    fn exp_ln_tanh_derivatives_match_closed_forms() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let vars = [x, y];
        // exp(y sin x), ln(1 + x^2 y^2), tanh(x y) + sqrt(1 + x^2)
        let s = g.sin(x);
        let ys = g.mul(y, s);
        let f1 = g.exp(ys);
        let xy = g.mul(x, y);
        let xy2 = g.square(xy);
        let one = g.one();
        let arg = g.add(one, xy2);
        let f2 = g.ln(arg);
        let t = g.tanh(xy);
        let x2 = g.square(x);
        let r_arg = g.add(one, x2);
        let r = g.sqrt(r_arg);
        let f3 = g.add(t, r);
        let closed: [fn(f64, f64) -> [f64; 2]; 3] = [
            |x, y| {
                let e = (y * x.sin()).exp();
                [e * y * x.cos(), e * x.sin()]
            },
            |x, y| {
                let d = 1.0 + (x * y).powi(2);
                [2.0 * x * y * y / d, 2.0 * x * x * y / d]
            },
            |x, y| {
                let sech2 = 1.0 - (x * y).tanh().powi(2);
                [sech2 * y + x / (1.0 + x * x).sqrt(), sech2 * x]
            },
        ];
        let mut rng = Rng(23);
        for (f, closed) in [f1, f2, f3].into_iter().zip(closed) {
            let grad = [g.diff(f, x), g.diff(f, y)];
            for _ in 0..50 {
                let p = [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)];
                let exact = g.eval(&grad, &|v| if v == x { p[0] } else { p[1] });
                let want = closed(p[0], p[1]);
                for k in 0..2 {
                    assert!(
                        close(exact[k], want[k], 1e-13),
                        "d/d{k} of {} at {p:?}: {} vs {}",
                        g.display(f),
                        exact[k],
                        want[k]
                    );
                    let approx = fd(&g, f, &vars, &p, k).expect("smooth");
                    assert!(close(exact[k], approx, 1e-8), "{} vs {approx}", exact[k]);
                }
            }
        }
    }

    #[test]
    fn derivative_rules_exact() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let one = g.one();
        let zero = g.zero();
        assert_eq!(g.diff(x, x), one);
        assert_eq!(g.diff(y, x), zero);
        let c = g.constant(4.0);
        assert_eq!(g.diff(c, x), zero);
        let s = g.sin(x);
        assert_eq!(g.diff(s, x), g.cos(x));
        let co = g.cos(x);
        assert_eq!(g.diff(co, x), g.neg(s));
        let x3 = g.powi(x, 3);
        let (three, xx) = (g.constant(3.0), g.square(x));
        let want = g.mul(three, xx);
        assert_eq!(g.diff(x3, x), want);
        // select: branches differentiated, condition kept
        let x2 = g.square(x);
        let sel = g.select_nonneg(y, x2, s);
        let dsel = g.diff(sel, x);
        let two = g.constant(2.0);
        let two_x = g.mul(two, x);
        assert_eq!(dsel, g.select_nonneg(y, two_x, co));
        // max: select on the difference
        let m = g.max(x2, y);
        let dm = g.diff(m, x);
        // operands are stored in canonical order: y (a variable) before x^2
        assert_eq!(g.node(m), Node::Max(y, x2));
        let cond = g.sub(y, x2);
        assert_eq!(dm, g.select_nonneg(cond, zero, two_x));
        let f = |xv: f64, yv: f64| g.eval(&[dm], &|v| if v == x { xv } else { yv })[0];
        assert_eq!(f(2.0, 1.0), 4.0);
        assert_eq!(f(0.5, 1.0), 0.0);
        let dmy = g.diff(m, y);
        let fy = |xv: f64, yv: f64| g.eval(&[dmy], &|v| if v == x { xv } else { yv })[0];
        assert_eq!(fy(2.0, 1.0), 0.0);
        assert_eq!(fy(0.5, 1.0), 1.0);
        // exp is its own derivative, ln's is 1/x, tanh's 1 - tanh^2 of the same node
        let ex = g.exp(x);
        assert_eq!(g.diff(ex, x), ex);
        let lx = g.ln(x);
        assert_eq!(g.diff(lx, x), g.div(one, x));
        let tx = g.tanh(x);
        let tx2 = g.square(tx);
        let want = g.sub(one, tx2);
        assert_eq!(g.diff(tx, x), want);
        assert_eq!(g.diff(ex, y), zero);
        // the chain rule through them
        let two_x_exp = g.exp(two_x);
        let want = g.mul(two, two_x_exp);
        assert_eq!(g.diff(two_x_exp, x), want);
        // sqrt and quotient at a point
        let r = g.sqrt(x2);
        let q = g.div(r, y);
        let dq = g.diff(q, y);
        let v = g.eval(&[dq], &|v| if v == x { 3.0 } else { 2.0 })[0];
        assert!(close(v, -0.75, 1e-15));
    }
}
