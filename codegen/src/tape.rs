//! A register-machine tape interpreting an expression graph.
//!
//! The tape is an independent numerical oracle for the emitted code and a way to run
//! models that are not compiled in.  It computes exactly the same floating-point
//! operations as [`Graph::eval`] and the emitted Rust, so results agree bit for bit.

use std::collections::HashMap;

use crate::error::CodegenError;
use crate::expr::{Graph, Id, Node, powi_f64};

/// Register index into the scratch buffer.
type Reg = u32;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Instr {
    Add(Reg, Reg, Reg),
    Sub(Reg, Reg, Reg),
    Mul(Reg, Reg, Reg),
    Div(Reg, Reg, Reg),
    Neg(Reg, Reg),
    Sin(Reg, Reg),
    Cos(Reg, Reg),
    Sqrt(Reg, Reg),
    Exp(Reg, Reg),
    Ln(Reg, Reg),
    Tanh(Reg, Reg),
    Powi(Reg, Reg, i32),
    Select(Reg, Reg, Reg, Reg),
    Max(Reg, Reg, Reg),
}

/// Flat instruction list over registers compiled from the part of a graph reachable from
/// the outputs.
///
/// Scratch layout: inputs, then constants, then temporaries (reused once dead).
#[derive(Clone, Debug)]
pub struct Tape {
    n_inputs: usize,
    consts: Vec<f64>,
    n_regs: usize,
    instrs: Vec<Instr>,
    outputs: Vec<Reg>,
}

fn reg(i: usize) -> Reg {
    Reg::try_from(i).expect("tape exceeds u32 registers")
}

impl Tape {
    /// Compile the computation of `outputs` from the variables `inputs`, given in the order
    /// their values will be passed to [`Tape::eval`].
    ///
    /// Fails if an input is not a variable or is repeated, or if a variable needed by an
    /// output is not among the inputs.  Inputs that no output needs are allowed.
    pub fn new(graph: &Graph, inputs: &[Id], outputs: &[Id]) -> Result<Tape, CodegenError> {
        let mut input_slot: HashMap<Id, usize> = HashMap::with_capacity(inputs.len());
        for (position, &id) in inputs.iter().enumerate() {
            let Some(name) = graph.var_name(id) else {
                return Err(CodegenError::NotAVariable { position });
            };
            if input_slot.insert(id, position).is_some() {
                return Err(CodegenError::DuplicateInput {
                    name: name.to_owned(),
                });
            }
        }

        let live = graph.live_nodes(outputs);
        // Position in `live` of the last node reading each node's value.
        let mut pos_of: HashMap<Id, usize> = HashMap::with_capacity(live.len());
        let mut last_use = vec![0usize; live.len()];
        for (p, &n) in live.iter().enumerate() {
            pos_of.insert(n, p);
            graph.for_each_value_operand(n, |c| last_use[pos_of[&c]] = p);
        }
        for o in outputs {
            last_use[pos_of[o]] = usize::MAX;
        }

        // Constants first, so that temporaries follow them.
        let mut consts = Vec::new();
        let mut slot: Vec<Reg> = vec![0; live.len()];
        for (p, &n) in live.iter().enumerate() {
            match graph.node(n) {
                Node::Const(bits) => {
                    slot[p] = reg(inputs.len() + consts.len());
                    consts.push(f64::from_bits(bits));
                }
                Node::Var(_) => match input_slot.get(&n) {
                    Some(&i) => slot[p] = reg(i),
                    None => {
                        return Err(CodegenError::UnboundVariable {
                            name: graph.var_name(n).unwrap_or_default().to_owned(),
                        });
                    }
                },
                _ => {}
            }
        }
        let first_temp = inputs.len() + consts.len();
        let mut n_regs = first_temp;
        let mut free: Vec<Reg> = Vec::new();
        let mut instrs = Vec::new();
        for (p, &n) in live.iter().enumerate() {
            let node = graph.node(n);
            if matches!(node, Node::Const(_) | Node::Var(_)) {
                continue;
            }
            let r = |id: Id| slot[pos_of[&id]];
            // Release operands whose last reader is this node before allocating the
            // destination: operands are read before the destination is written.
            let mut operands: Vec<Id> = Vec::with_capacity(3);
            graph.for_each_value_operand(n, |c| {
                if !operands.contains(&c) {
                    operands.push(c);
                }
            });
            let instr_operands: Vec<Reg> = operands.iter().map(|&c| r(c)).collect();
            for (&c, &rc) in operands.iter().zip(&instr_operands) {
                if last_use[pos_of[&c]] == p && rc as usize >= first_temp {
                    free.push(rc);
                }
            }
            let dst = free.pop().unwrap_or_else(|| {
                n_regs += 1;
                reg(n_regs - 1)
            });
            slot[p] = dst;
            let r = |id: Id| slot[pos_of[&id]];
            let instr = match node {
                Node::Const(_) | Node::Var(_) => unreachable!(),
                Node::Add(a, b) => match graph.sub_form(n) {
                    Some((x, v)) => Instr::Sub(dst, r(x), r(v)),
                    None => Instr::Add(dst, r(a), r(b)),
                },
                Node::Mul(a, b) => Instr::Mul(dst, r(a), r(b)),
                Node::Div(a, b) => Instr::Div(dst, r(a), r(b)),
                Node::Neg(a) => Instr::Neg(dst, r(a)),
                Node::Sin(a) => Instr::Sin(dst, r(a)),
                Node::Cos(a) => Instr::Cos(dst, r(a)),
                Node::Sqrt(a) => Instr::Sqrt(dst, r(a)),
                Node::Exp(a) => Instr::Exp(dst, r(a)),
                Node::Ln(a) => Instr::Ln(dst, r(a)),
                Node::Tanh(a) => Instr::Tanh(dst, r(a)),
                Node::Powi(a, k) => Instr::Powi(dst, r(a), k),
                Node::Select { cond, nonneg, neg } => {
                    Instr::Select(dst, r(cond), r(nonneg), r(neg))
                }
                Node::Max(a, b) => Instr::Max(dst, r(a), r(b)),
            };
            instrs.push(instr);
        }
        let outputs = outputs.iter().map(|o| slot[pos_of[o]]).collect();
        Ok(Tape {
            n_inputs: inputs.len(),
            consts,
            n_regs,
            instrs,
            outputs,
        })
    }

    /// Number of input values expected by [`Tape::eval`].
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    /// Number of output values produced by [`Tape::eval`].
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.instrs.len()
    }

    /// Whether the tape has no instruction (every output is an input or a constant).
    pub fn is_empty(&self) -> bool {
        self.instrs.is_empty()
    }

    /// Size of the scratch buffer used by [`Tape::eval`].
    pub fn n_registers(&self) -> usize {
        self.n_regs
    }

    /// Evaluate the outputs.  `scratch` is grown on the first call and can be reused to
    /// avoid any further allocation.
    ///
    /// # Panics
    /// If `inputs` or `outputs` do not have the lengths given by [`Tape::n_inputs`] and
    /// [`Tape::n_outputs`].
    pub fn eval(&self, inputs: &[f64], scratch: &mut Vec<f64>, outputs: &mut [f64]) {
        assert_eq!(inputs.len(), self.n_inputs, "wrong number of tape inputs");
        assert_eq!(
            outputs.len(),
            self.outputs.len(),
            "wrong number of tape outputs"
        );
        if scratch.len() < self.n_regs {
            scratch.resize(self.n_regs, 0.0);
        }
        let s = &mut scratch[..self.n_regs];
        s[..self.n_inputs].copy_from_slice(inputs);
        s[self.n_inputs..self.n_inputs + self.consts.len()].copy_from_slice(&self.consts);
        for &instr in &self.instrs {
            let (dst, v) = match instr {
                Instr::Add(d, a, b) => (d, s[a as usize] + s[b as usize]),
                Instr::Sub(d, a, b) => (d, s[a as usize] - s[b as usize]),
                Instr::Mul(d, a, b) => (d, s[a as usize] * s[b as usize]),
                Instr::Div(d, a, b) => (d, s[a as usize] / s[b as usize]),
                Instr::Neg(d, a) => (d, -s[a as usize]),
                Instr::Sin(d, a) => (d, s[a as usize].sin()),
                Instr::Cos(d, a) => (d, s[a as usize].cos()),
                Instr::Sqrt(d, a) => (d, s[a as usize].sqrt()),
                Instr::Exp(d, a) => (d, s[a as usize].exp()),
                Instr::Ln(d, a) => (d, s[a as usize].ln()),
                Instr::Tanh(d, a) => (d, s[a as usize].tanh()),
                Instr::Powi(d, a, k) => (d, powi_f64(s[a as usize], k)),
                Instr::Select(d, c, a, b) => {
                    let v = if s[c as usize] >= 0.0 {
                        s[a as usize]
                    } else {
                        s[b as usize]
                    };
                    (d, v)
                }
                Instr::Max(d, a, b) => (d, s[a as usize].max(s[b as usize])),
            };
            s[dst as usize] = v;
        }
        for (o, &r) in outputs.iter_mut().zip(&self.outputs) {
            *o = s[r as usize];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::expr::testgen::{Rng, random_exprs};

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn tape_matches_graph_eval_bit_for_bit() {
        let mut g = Graph::new();
        let (vars, mut outs, _) = random_exprs(&mut g, 3, 40, 5, 3);
        // derivatives make larger shared DAGs; add trivial and repeated outputs too
        let n = outs.len();
        for i in 0..n {
            let d = g.diff(outs[i], vars[i % 3]);
            outs.push(d);
        }
        let c = g.constant(-2.5);
        outs.extend([vars[1], c, outs[0]]);
        // inputs in a different order than creation, plus an unused one
        let unused = g.var("unused");
        let inputs = [vars[2], unused, vars[0], vars[1]];
        let tape = Tape::new(&g, &inputs, &outs).unwrap();
        assert_eq!(tape.n_inputs(), 4);
        assert_eq!(tape.n_outputs(), outs.len());
        assert!(tape.n_registers() < g.len(), "registers are reused");
        let mut scratch = Vec::new();
        let mut got = vec![0.0; outs.len()];
        let mut rng = Rng(42);
        let mut ptr = None;
        for _ in 0..25 {
            let x: Vec<f64> = (0..3).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let input_vals = [x[2], 123.0, x[0], x[1]];
            tape.eval(&input_vals, &mut scratch, &mut got);
            let want = g.eval(&outs, &|v| x[vars.iter().position(|&w| w == v).unwrap()]);
            for (k, (a, b)) in got.iter().zip(&want).enumerate() {
                assert!(same(*a, *b), "output {k}: tape {a} vs graph {b}");
            }
            // no reallocation after the first call
            let p = scratch.as_ptr();
            assert_eq!(*ptr.get_or_insert(p), p);
        }
    }

    #[test]
    fn tape_errors() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let e = g.mul(x, y);
        let err = Tape::new(&g, &[x], &[e]).unwrap_err();
        assert!(matches!(&err, CodegenError::UnboundVariable { name } if name == "y"));
        assert_eq!(
            err.to_string(),
            "variable `y` is reachable but not an input of the tape"
        );
        assert!(matches!(
            Tape::new(&g, &[x, e], &[e]).unwrap_err(),
            CodegenError::NotAVariable { position: 1 }
        ));
        assert!(matches!(
            Tape::new(&g, &[x, y, x], &[e]).unwrap_err(),
            CodegenError::DuplicateInput { name } if name == "x"
        ));
    }

    #[test]
    fn trivial_tapes() {
        let mut g = Graph::new();
        let x = g.var("x");
        let c = g.constant(7.0);
        let tape = Tape::new(&g, &[x], &[c, x]).unwrap();
        assert!(tape.is_empty());
        let mut out = [0.0; 2];
        tape.eval(&[3.0], &mut Vec::new(), &mut out);
        assert_eq!(out, [7.0, 3.0]);
        let empty = Tape::new(&g, &[], &[]).unwrap();
        empty.eval(&[], &mut Vec::new(), &mut []);
        // subtraction and an output negation
        let y = g.var("y");
        let d = g.sub(x, y);
        let ny = g.neg(y);
        let tape = Tape::new(&g, &[x, y], &[d, ny]).unwrap();
        assert_eq!(tape.len(), 2);
        tape.eval(&[1.0, 4.0], &mut Vec::new(), &mut out);
        assert_eq!(out, [-3.0, -4.0]);
    }

    #[test]
    fn deep_graphs_do_not_overflow_the_stack() {
        let mut g = Graph::new();
        let x = g.var("x");
        let y = g.var("y");
        let mut e = x;
        for _ in 0..2000 {
            let s = g.sin(e);
            let p = g.mul(s, y);
            e = g.add(p, e);
        }
        let d = g.diff(e, y);
        let z = g.var("z");
        let e2 = g.substitute(e, &[(x, z)]);
        let tape = Tape::new(&g, &[x, y, z], &[e, d, e2]).unwrap();
        let mut out = [0.0; 3];
        tape.eval(&[0.3, 1e-4, 0.3], &mut Vec::new(), &mut out);
        let want = g.eval(&[e, d, e2], &|v| if v == y { 1e-4 } else { 0.3 });
        assert_eq!(out.to_vec(), want);
        assert_eq!(out[0], out[2]);
        let (lets, _) = crate::emit::emit_block(&g, &[e, d], &|_, n| {
            let i = proc_macro2::Ident::new(n, proc_macro2::Span::call_site());
            quote::quote! { #i }
        });
        assert!(!lets.is_empty());
    }
}
