//! Rust emission of expression graphs with common-subexpression elimination.
//!
//! Every node of the shared DAG that must be computed becomes one `let` binding, in
//! increasing id order; constants and variables are inlined.  The emitted operations are
//! exactly those of [`Graph::eval`] and the tape, so the generated code reproduces their
//! results bit for bit.

use std::collections::HashMap;

use proc_macro2::{Delimiter, Group, Ident, Literal, Punct, Spacing, Span, TokenStream};
use quote::{TokenStreamExt, quote};

use crate::error::CodegenError;
use crate::expr::{Graph, Id, Node};

/// Emit a block of `let` statements computing all `outputs` with shared subexpressions,
/// one `let tN = ...;` per reachable non-trivial node in increasing id order (constants
/// and variables inlined, not bound), with `N` counting up from 0.
///
/// `var_expr(id, name)` gives the expression of a variable; it is inserted at every use
/// and must be a primary expression (a path, field access, index, call or parenthesised
/// expression) of type `f64`.  When a sine and a cosine of the same argument are both
/// needed they are bound together by `let (tN, tM) = x.sin_cos();`.
///
/// Returns the statements and one expression per output: a `tN` ident, or an inline
/// constant or variable expression.  Emit all the outputs of one scope in a single call
/// (or use [`emit_block_with_prefix`]), since the names of separate calls collide.
pub fn emit_block(
    graph: &Graph,
    outputs: &[Id],
    var_expr: &dyn Fn(Id, &str) -> TokenStream,
) -> (TokenStream, Vec<TokenStream>) {
    emit_block_with_prefix(graph, outputs, var_expr, "t")
}

/// [`emit_block`] with bindings named `{prefix}N` instead of `tN`.
///
/// # Panics
/// If `{prefix}0` is not a valid Rust identifier.
pub fn emit_block_with_prefix(
    graph: &Graph,
    outputs: &[Id],
    var_expr: &dyn Fn(Id, &str) -> TokenStream,
    prefix: &str,
) -> (TokenStream, Vec<TokenStream>) {
    let live = graph.live_nodes(outputs);
    let mut is_live = vec![false; live.last().map_or(0, |l| l.index() + 1)];
    for n in &live {
        is_live[n.index()] = true;
    }
    let mut em = Emitter {
        graph,
        var_expr,
        names: HashMap::with_capacity(live.len()),
    };
    let mut counter = 0usize;
    let mut fresh = || {
        let ident = Ident::new(&format!("{prefix}{counter}"), Span::call_site());
        counter += 1;
        ident
    };
    let mut lets = TokenStream::new();
    for &n in &live {
        let node = graph.node(n);
        if matches!(node, Node::Const(_) | Node::Var(_)) || em.names.contains_key(&n) {
            continue;
        }
        // sin and cos of the same argument: one `sin_cos` call.
        let partner = match node {
            Node::Sin(a) => graph.lookup(Node::Cos(a)).map(|p| (a, n, p)),
            Node::Cos(a) => graph.lookup(Node::Sin(a)).map(|p| (a, p, n)),
            _ => None,
        };
        if let Some((arg, s, c)) = partner.filter(|&(_, s, c)| {
            let other = if s == n { c } else { s };
            is_live.get(other.index()).copied().unwrap_or(false)
        }) {
            let (first, second) = (fresh(), fresh());
            let (si, ci) = if s == n {
                (first, second)
            } else {
                (second, first)
            };
            let recv = em.operand(arg, Ctx::Receiver);
            lets.extend(quote! { let (#si, #ci) = #recv.sin_cos(); });
            em.names.insert(s, si);
            em.names.insert(c, ci);
            continue;
        }
        let value = em.node_expr(n);
        let ident = fresh();
        lets.extend(quote! { let #ident = #value; });
        em.names.insert(n, ident);
    }
    let outs = outputs
        .iter()
        .map(|&o| match graph.node(o) {
            Node::Const(bits) => f64_literal(f64::from_bits(bits)),
            _ => em.operand(o, Ctx::Plain),
        })
        .collect();
    (lets, outs)
}

/// How an inline operand is used.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Ctx {
    /// Operand of a binary operator, an `if` branch or a call argument.
    Plain,
    /// Like `Plain`, but a literal must carry its type (all operands are literals, so the
    /// type of the binding would otherwise be an ambiguous `{float}`).
    Typed,
    /// Receiver of a method call: literals are typed and negative ones parenthesised.
    Receiver,
}

struct Emitter<'a> {
    graph: &'a Graph,
    var_expr: &'a dyn Fn(Id, &str) -> TokenStream,
    names: HashMap<Id, Ident>,
}

impl Emitter<'_> {
    fn operand(&self, id: Id, ctx: Ctx) -> TokenStream {
        if let Some(ident) = self.names.get(&id) {
            return quote! { #ident };
        }
        match self.graph.node(id) {
            Node::Const(bits) => {
                let v = f64::from_bits(bits);
                let typed = ctx != Ctx::Plain;
                if v.is_sign_negative() && v.is_finite() {
                    let mut t = TokenStream::new();
                    t.append(Punct::new('-', Spacing::Alone));
                    t.append(literal_token(-v, typed));
                    if ctx == Ctx::Receiver {
                        paren(t)
                    } else {
                        t
                    }
                } else {
                    literal_or_path(v, typed)
                }
            }
            Node::Var(_) => {
                let name = self.graph.var_name(id).unwrap_or_default();
                (self.var_expr)(id, name)
            }
            _ => unreachable!("non-trivial node used before its binding"),
        }
    }

    fn node_expr(&self, n: Id) -> TokenStream {
        let g = self.graph;
        let node = g.node(n);
        let is_lit = |id: Id| g.as_const(id).is_some() && !self.names.contains_key(&id);
        let ctx2 = |a: Id, b: Id| {
            if is_lit(a) && is_lit(b) {
                Ctx::Typed
            } else {
                Ctx::Plain
            }
        };
        let recv = |a: Id| self.operand(a, Ctx::Receiver);
        match node {
            Node::Const(_) | Node::Var(_) => unreachable!("trivial nodes are inlined"),
            Node::Add(a, b) => {
                let (x, y, minus) = if let Some((x, v)) = g.sub_form(n) {
                    (x, v, true)
                } else if g.as_const(b).is_some_and(|c| c < 0.0) {
                    (a, b, true)
                } else if g.as_const(a).is_some_and(|c| c < 0.0) {
                    (b, a, true)
                } else {
                    (a, b, false)
                };
                let c = ctx2(x, y);
                let lhs = self.operand(x, c);
                if minus {
                    let rhs = self.operand_abs(y, c);
                    quote! { #lhs - #rhs }
                } else {
                    let rhs = self.operand(y, c);
                    quote! { #lhs + #rhs }
                }
            }
            Node::Mul(a, b) => {
                let c = ctx2(a, b);
                let (l, r) = (self.operand(a, c), self.operand(b, c));
                quote! { #l * #r }
            }
            Node::Div(a, b) => {
                let c = ctx2(a, b);
                let (l, r) = (self.operand(a, c), self.operand(b, c));
                quote! { #l / #r }
            }
            Node::Neg(a) => {
                let x = self.operand(a, Ctx::Receiver);
                quote! { -#x }
            }
            Node::Sin(a) => {
                let x = recv(a);
                quote! { #x.sin() }
            }
            Node::Cos(a) => {
                let x = recv(a);
                quote! { #x.cos() }
            }
            Node::Sqrt(a) => {
                let x = recv(a);
                quote! { #x.sqrt() }
            }
            Node::Powi(a, 2) => {
                let c = ctx2(a, a);
                let x = self.operand(a, c);
                quote! { #x * #x }
            }
            Node::Powi(a, k) => {
                let x = recv(a);
                let mut exp = TokenStream::new();
                if k < 0 {
                    exp.append(Punct::new('-', Spacing::Alone));
                }
                exp.append(Literal::u32_unsuffixed(k.unsigned_abs()));
                quote! { #x.powi(#exp) }
            }
            Node::Select { cond, nonneg, neg } => {
                let c = self.operand(cond, Ctx::Plain);
                let bc = ctx2(nonneg, neg);
                let (p, q) = (self.operand(nonneg, bc), self.operand(neg, bc));
                quote! { if #c >= 0.0 { #p } else { #q } }
            }
            Node::Max(a, b) => {
                let x = recv(a);
                let y = self.operand(b, ctx2(a, b));
                quote! { #x.max(#y) }
            }
        }
    }

    /// The operand that is subtracted: the argument of a negation, or the absolute value
    /// of a negative literal.
    fn operand_abs(&self, id: Id, ctx: Ctx) -> TokenStream {
        match self.graph.as_const(id) {
            Some(v) if !self.names.contains_key(&id) => {
                literal_or_path(v.abs(), ctx != Ctx::Plain)
            }
            _ => self.operand(id, ctx),
        }
    }
}

fn paren(t: TokenStream) -> TokenStream {
    let mut out = TokenStream::new();
    out.append(Group::new(Delimiter::Parenthesis, t));
    out
}

/// Literal token for a finite non-negative value, exact when parsed back.
fn literal_token(v: f64, typed: bool) -> Literal {
    debug_assert!(v.is_finite() && v.is_sign_positive());
    // Debug formatting is the shortest text that round-trips, with an exponent for very
    // small or large magnitudes; it always contains a `.` or an `e`.
    let mut text = format!("{v:?}");
    if typed {
        text.push_str("_f64");
    }
    text.parse().expect("float literal")
}

/// A non-negative value, or one of the non-finite `f64` constants.
fn literal_or_path(v: f64, typed: bool) -> TokenStream {
    if v.is_nan() {
        quote! { f64::NAN }
    } else if v == f64::INFINITY {
        quote! { f64::INFINITY }
    } else if v == f64::NEG_INFINITY {
        quote! { f64::NEG_INFINITY }
    } else {
        let mut t = TokenStream::new();
        t.append(literal_token(v, typed));
        t
    }
}

/// An `f64` literal that parses back to exactly `v`, valid in any expression position:
/// negative values are parenthesised, e.g. `(-2.5)`; non-finite values become
/// `f64::INFINITY`, `f64::NEG_INFINITY` or `f64::NAN`.
pub fn f64_literal(v: f64) -> TokenStream {
    if v.is_sign_negative() && v.is_finite() {
        let mut t = TokenStream::new();
        t.append(Punct::new('-', Spacing::Alone));
        t.append(literal_token(-v, false));
        paren(t)
    } else {
        literal_or_path(v, false)
    }
}

/// Format a token stream that is a whole file with prettyplease.
pub fn format_file(tokens: TokenStream) -> Result<String, CodegenError> {
    let file: syn::File =
        syn::parse2(tokens).map_err(|e| CodegenError::Syntax(e.to_string()))?;
    Ok(prettyplease::unparse(&file))
}
