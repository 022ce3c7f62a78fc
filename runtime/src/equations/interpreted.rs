//! A model evaluated by the tape interpreter: any YAML file, no rebuild, slower.

use crate::equations::dynamics::{ChannelInfo, ChannelKind, Direction, Dynamics, Layout};
use std::cell::RefCell;
use whiplash_codegen::error::CodegenError;
use whiplash_codegen::expr::Id;
use whiplash_codegen::tape::Tape;
use whiplash_codegen::{Equations, derive};
use whiplash_spec::Model;

/// The runtime's name of a channel kind codegen derived.
fn kind(kind: whiplash_codegen::ChannelKind) -> ChannelKind {
    use whiplash_codegen::ChannelKind as K;
    match kind {
        K::Angle => ChannelKind::Angle,
        K::AngularAcceleration => ChannelKind::AngularAcceleration,
        K::Moment => ChannelKind::Moment,
        K::Force => ChannelKind::Force,
        K::Length => ChannelKind::Length,
        K::Velocity => ChannelKind::Velocity,
        K::Acceleration => ChannelKind::Acceleration,
        K::Flag => ChannelKind::Flag,
    }
}

/// A model's equations as tapes, evaluated by the interpreter.
pub struct Interpreted {
    layout: Layout,
    params: Vec<f64>,
    mass_and_force: Tape,
    jacobian: Tape,
    channels: Tape,
    roots: Tape,
    energy: Tape,
    force_tangent: Tape,
    channel_tangent: Tape,
    root_tangent: Tape,
    /// Inputs `[a_v, q, q̇, q̈, params, δa_v, δq, δq̇, δq̈, δparams]`, the tape's registers, and outputs that are split
    /// between two slices (M and f, the two Jacobian parts); reused, so no call allocates
    /// after the first.
    scratch: RefCell<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// M and f of [`Dynamics::sample`], reused.
    sample_scratch: RefCell<(Vec<f64>, Vec<f64>)>,
}

impl Interpreted {
    /// Derive the equations of `model` and compile them to tapes.
    pub fn new(model: &Model) -> Result<Interpreted, CodegenError> {
        let eq = derive(model);
        let inputs = inputs(&eq);
        let tape = |outputs: Vec<Id>| Tape::new(&eq.graph, &inputs, &outputs);
        let layout = Layout {
            name: eq.name.clone(),
            links: eq.links.clone(),
            pivots: eq.pivots.clone(),
            channels: eq
                .channels
                .iter()
                .map(|c| ChannelInfo {
                    name: c.name.clone(),
                    unit: c.unit.to_string(),
                    kind: kind(c.kind),
                    auxiliary: c.auxiliary,
                })
                .collect(),
            roots: eq.roots.iter().map(|r| r.0.clone()).collect(),
            parameters: eq.params.iter().map(|p| p.path.clone()).collect(),
        };
        let mut values = vec![0.0; inputs.len()];
        let params: Vec<f64> = eq.params.iter().map(|p| p.value).collect();
        let offset = 1 + 3 * eq.n;
        values[offset..offset + params.len()].copy_from_slice(&params);
        Ok(Interpreted {
            mass_and_force: tape(eq.mass.iter().chain(&eq.force).copied().collect())?,
            jacobian: tape(eq.jac_q.iter().chain(&eq.jac_qd).copied().collect())?,
            channels: tape(eq.channels.iter().map(|c| c.expr).collect())?,
            roots: tape(eq.roots.iter().map(|r| r.1).collect())?,
            energy: tape(vec![eq.energy])?,
            force_tangent: tape(eq.tangents.residual.clone())?,
            channel_tangent: tape(eq.tangents.channels.clone())?,
            root_tangent: tape(eq.tangents.roots.clone())?,
            layout,
            params,
            scratch: RefCell::new((values, Vec::new(), Vec::new())),
            sample_scratch: RefCell::new((vec![0.0; eq.n * eq.n], vec![0.0; eq.n])),
        })
    }

    fn eval(
        &self,
        tape: &Tape,
        a_v: f64,
        q: &[f64],
        qd: &[f64],
        qdd: Option<&[f64]>,
        out: &mut [f64],
    ) {
        let n = self.layout.n();
        let mut scratch = self.scratch.borrow_mut();
        let (inputs, registers, _) = &mut *scratch;
        inputs[0] = a_v;
        inputs[1..1 + n].copy_from_slice(q);
        inputs[1 + n..1 + 2 * n].copy_from_slice(qd);
        if let Some(qdd) = qdd {
            inputs[1 + 2 * n..1 + 3 * n].copy_from_slice(qdd);
        }
        tape.eval(inputs, registers, out);
    }

    /// [`Interpreted::eval`] of a tangent tape, the direction's inputs set first.
    #[allow(clippy::too_many_arguments)]
    fn eval_tangent(
        &self,
        tape: &Tape,
        a_v: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        let (n, np) = (self.layout.n(), self.params.len());
        {
            let mut scratch = self.scratch.borrow_mut();
            let tangent = &mut scratch.0[1 + 3 * n + np..];
            tangent[0] = direction.a_v;
            tangent[1..1 + n].copy_from_slice(direction.q);
            tangent[1 + n..1 + 2 * n].copy_from_slice(direction.qd);
            // the residual's tape does not read δq̈
            tangent[1 + 2 * n..1 + 3 * n].copy_from_slice(direction.qdd);
            tangent[1 + 3 * n..].copy_from_slice(direction.params);
        }
        self.eval(tape, a_v, q, qd, Some(qdd), out);
    }

    /// [`Interpreted::eval`] of a tape whose outputs are `first` then `second`.
    #[allow(clippy::too_many_arguments)]
    fn eval_split(
        &self,
        tape: &Tape,
        a_v: f64,
        q: &[f64],
        qd: &[f64],
        qdd: Option<&[f64]>,
        first: &mut [f64],
        second: &mut [f64],
    ) {
        let mut out = std::mem::take(&mut self.scratch.borrow_mut().2);
        out.resize(first.len() + second.len(), 0.0);
        self.eval(tape, a_v, q, qd, qdd, &mut out);
        first.copy_from_slice(&out[..first.len()]);
        second.copy_from_slice(&out[first.len()..]);
        self.scratch.borrow_mut().2 = out;
    }
}

/// The tape inputs, in order: a_v, q, q̇, q̈, the parameters, then the same for a direction.
fn inputs(eq: &Equations) -> Vec<Id> {
    let tangents = &eq.tangents;
    let mut inputs = vec![eq.pulse];
    inputs.extend(&eq.q);
    inputs.extend(&eq.qd);
    inputs.extend(&eq.qdd);
    inputs.extend(eq.params.iter().map(|p| p.id));
    inputs.push(tangents.pulse);
    inputs.extend(&tangents.q);
    inputs.extend(&tangents.qd);
    inputs.extend(&tangents.qdd);
    inputs.extend(&tangents.params);
    inputs
}

impl Dynamics for Interpreted {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn mass_and_force(&self, a_v: f64, q: &[f64], qd: &[f64], mass: &mut [f64], force: &mut [f64]) {
        self.eval_split(&self.mass_and_force, a_v, q, qd, None, mass, force);
    }

    fn jacobian(
        &self,
        a_v: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        jac_q: &mut [f64],
        jac_qd: &mut [f64],
    ) {
        self.eval_split(&self.jacobian, a_v, q, qd, Some(qdd), jac_q, jac_qd);
    }

    fn channels(&self, a_v: f64, q: &[f64], qd: &[f64], qdd: &[f64], out: &mut [f64]) {
        self.eval(&self.channels, a_v, q, qd, Some(qdd), out);
    }

    fn sample(
        &self,
        a_v: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), usize> {
        let mut scratch = self.sample_scratch.borrow_mut();
        let (mass, force) = &mut *scratch;
        self.mass_and_force(a_v, q, qd, mass, force);
        crate::equations::cholesky::factor_and_solve(mass, force)?;
        qdd.copy_from_slice(force);
        self.channels(a_v, q, qd, qdd, out);
        Ok(())
    }

    fn roots(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        self.eval(&self.roots, 0.0, q, qd, None, out);
    }

    fn energy(&self, q: &[f64], qd: &[f64]) -> f64 {
        let mut out = [0.0];
        self.eval(&self.energy, 0.0, q, qd, None, &mut out);
        out[0]
    }

    fn parameters(&self) -> Vec<f64> {
        self.params.clone()
    }

    fn force_tangent(
        &self,
        a_v: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        self.eval_tangent(&self.force_tangent, a_v, q, qd, qdd, direction, out);
    }

    fn channel_tangent(
        &self,
        a_v: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        self.eval_tangent(&self.channel_tangent, a_v, q, qd, qdd, direction, out);
    }

    fn root_tangent(&self, q: &[f64], qd: &[f64], direction: &Direction<'_>, out: &mut [f64]) {
        // the roots read neither the pulse nor q̈: any values serve
        self.eval_tangent(
            &self.root_tangent,
            0.0,
            q,
            qd,
            direction.qdd,
            direction,
            out,
        );
    }
}

impl Interpreted {
    /// Set the parameter values, in the order of [`Layout::parameters`].
    pub fn set_parameters(&mut self, values: &[f64]) {
        self.params.copy_from_slice(values);
        let offset = 1 + 3 * self.layout.n();
        self.scratch.get_mut().0[offset..offset + values.len()].copy_from_slice(values);
    }
}
