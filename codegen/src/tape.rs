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
        assert_eq!(outputs.len(), self.outputs.len(), "wrong number of tape outputs");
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
