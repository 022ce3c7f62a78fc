//! Readable infix rendering of expressions, for the equations text and for messages.

use super::{Graph, Id, Node};

/// Precedence levels used by [`Graph::display`].
const PREC_ADD: u8 = 1;
const PREC_MUL: u8 = 2;
const PREC_NEG: u8 = 3;
const PREC_POW: u8 = 4;
const PREC_ATOM: u8 = 5;

impl Graph {
    /// Readable infix rendering, e.g. `m1*l1^2*cos(q0 - q1)`.
    ///
    /// Shared subexpressions are expanded, so this is meant for small expressions.
    pub fn display(&self, id: Id) -> String {
        self.fmt_expr(id).0
    }

    fn fmt_const(v: f64) -> (String, u8) {
        let mut s = format!("{:?}", v.abs());
        if let Some(t) = s.strip_suffix(".0") {
            s = t.to_owned();
        }
        if v < 0.0 {
            (format!("-{s}"), PREC_NEG)
        } else {
            (s, PREC_ATOM)
        }
    }

    /// Render `id` in parentheses unless its precedence is in `ok`.
    fn fmt_operand(&self, id: Id, ok: impl Fn(u8) -> bool) -> String {
        Self::wrap(self.fmt_expr(id), ok)
    }

    fn wrap((s, p): (String, u8), ok: impl Fn(u8) -> bool) -> String {
        if ok(p) { s } else { format!("({s})") }
    }

    /// If `id` reads as a negative term, the rendering of its opposite.
    fn fmt_negated(&self, id: Id) -> Option<(String, u8)> {
        match self.node(id) {
            Node::Neg(y) => Some(self.fmt_expr(y)),
            Node::Const(bits) if f64::from_bits(bits) < 0.0 => {
                Some(Self::fmt_const(-f64::from_bits(bits)))
            }
            Node::Mul(..) => {
                let (c, x) = self.const_factor(id)?;
                (c < 0.0).then(|| self.fmt_mul_const(-c, x))
            }
            _ => None,
        }
    }

    fn fmt_mul_const(&self, c: f64, x: Id) -> (String, u8) {
        let l = Self::wrap(Self::fmt_const(c), |p| p >= PREC_MUL);
        let r = self.fmt_operand(x, |p| p >= PREC_MUL && p != PREC_NEG);
        (format!("{l}*{r}"), PREC_MUL)
    }

    fn fmt_expr(&self, id: Id) -> (String, u8) {
        match self.node(id) {
            Node::Const(bits) => Self::fmt_const(f64::from_bits(bits)),
            Node::Var(k) => (self.vars[k as usize].0.clone(), PREC_ATOM),
            Node::Add(a, b) => {
                let (left, right, minus) = if let Some(r) = self.fmt_negated(b) {
                    (self.fmt_expr(a), r, true)
                } else if let Some(r) = self.fmt_negated(a) {
                    (self.fmt_expr(b), r, true)
                } else {
                    (self.fmt_expr(a), self.fmt_expr(b), false)
                };
                let s = if minus {
                    format!("{} - {}", left.0, Self::wrap(right, |p| p >= PREC_MUL))
                } else {
                    format!("{} + {}", left.0, right.0)
                };
                (s, PREC_ADD)
            }
            Node::Mul(a, b) => {
                if let Some((c, x)) = self.const_factor(id) {
                    return self.fmt_mul_const(c, x);
                }
                let l = self.fmt_operand(a, |p| p >= PREC_MUL);
                let r = self.fmt_operand(b, |p| p >= PREC_MUL && p != PREC_NEG);
                (format!("{l}*{r}"), PREC_MUL)
            }
            Node::Div(a, b) => {
                let l = self.fmt_operand(a, |p| p >= PREC_MUL);
                let r = self.fmt_operand(b, |p| p >= PREC_POW);
                (format!("{l}/{r}"), PREC_MUL)
            }
            Node::Neg(a) => {
                let s = self.fmt_operand(a, |p| p >= PREC_MUL && p != PREC_NEG);
                (format!("-{s}"), PREC_NEG)
            }
            Node::Powi(a, n) => {
                let base = self.fmt_operand(a, |p| p >= PREC_ATOM);
                let s = if n < 0 {
                    format!("{base}^({n})")
                } else {
                    format!("{base}^{n}")
                };
                (s, PREC_POW)
            }
            Node::Sin(a) => (format!("sin({})", self.fmt_expr(a).0), PREC_ATOM),
            Node::Cos(a) => (format!("cos({})", self.fmt_expr(a).0), PREC_ATOM),
            Node::Sqrt(a) => (format!("sqrt({})", self.fmt_expr(a).0), PREC_ATOM),
            Node::Exp(a) => (format!("exp({})", self.fmt_expr(a).0), PREC_ATOM),
            Node::Ln(a) => (format!("ln({})", self.fmt_expr(a).0), PREC_ATOM),
            Node::Tanh(a) => (format!("tanh({})", self.fmt_expr(a).0), PREC_ATOM),
            Node::Select { cond, nonneg, neg } => (
                format!(
                    "({} >= 0 ? {} : {})",
                    self.fmt_expr(cond).0,
                    self.fmt_expr(nonneg).0,
                    self.fmt_expr(neg).0
                ),
                PREC_ATOM,
            ),
            Node::Max(a, b) => (
                format!("max({}, {})", self.fmt_expr(a).0, self.fmt_expr(b).0),
                PREC_ATOM,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::expr::Graph;

    #[test]
    fn display_is_readable() {
        let mut g = Graph::new();
        let m1 = g.var("m1");
        let l1 = g.var("l1");
        let q0 = g.var("q0");
        let q1 = g.var("q1");
        let l2 = g.square(l1);
        let p = g.mul(m1, l2);
        let dq = g.sub(q0, q1);
        let c = g.cos(dq);
        let e = g.mul(p, c);
        assert_eq!(g.display(e), "m1*l1^2*cos(q0 - q1)");
        let s = g.add(q0, q1);
        let two = g.constant(2.0);
        let t = g.mul(two, s);
        let u = g.div(t, p);
        assert_eq!(g.display(u), "2*(q0 + q1)/(m1*l1^2)");
        let n = g.neg(s);
        let w = g.sub(m1, u);
        assert_eq!(g.display(n), "-(q0 + q1)");
        assert_eq!(g.display(w), "m1 - 2*(q0 + q1)/(m1*l1^2)");
        let half = g.constant(-0.5);
        let v = g.mul(half, q0);
        let z = g.add(q1, v);
        assert_eq!(g.display(z), "q1 - 0.5*q0");
        let sel = g.select_nonneg(dq, q0, v);
        assert_eq!(g.display(sel), "(q0 - q1 >= 0 ? q0 : -0.5*q0)");
        let mx = g.max(q0, l2);
        let inv = g.powi(mx, -2);
        assert_eq!(g.display(inv), "max(q0, l1^2)^(-2)");
        let r = g.sqrt(s);
        let k = g.sub(r, two);
        assert_eq!(g.display(k), "sqrt(q0 + q1) - 2");
        let ex = g.exp(dq);
        let lx = g.ln(l2);
        let tx = g.tanh(q0);
        let p = g.mul(ex, lx);
        let f = g.sub(p, tx);
        assert_eq!(g.display(f), "exp(q0 - q1)*ln(l1^2) - tanh(q0)");
        // deterministic
        assert_eq!(g.display(e), g.display(e));
    }
}
