//! A model evaluated by the tape interpreter: any YAML file, no rebuild, slower.

use crate::equations::dynamics::{BaseInput, ChannelInfo, Direction, Dynamics, Layout};
use std::cell::RefCell;
use whiplash_codegen::error::CodegenError;
use whiplash_codegen::expr::Id;
use whiplash_codegen::tape::Tape;
use whiplash_codegen::{Equations, derive, derive_driven};
use whiplash_spec::Model;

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
    /// The first-order states' rates, their Jacobian blocks (∂f/∂z, ∂ż/∂q, ∂ż/∂q̇, ∂ż/∂z),
    /// the rates' tangent, the initial values and their tangent.
    rates: Tape,
    rate_jacobian: Tape,
    rate_tangent: Tape,
    initial_states: Tape,
    initial_state_tangent: Tape,
    /// Where the time, z, δt and δz start among the inputs, after the direction's parameters
    /// (the time and δt only when the equations read it).
    extra: Extra,
    /// Whether the equations are those driven at T1, whose base input is the whole
    /// [`BaseInput`] rather than its `a_x` (the pulse).
    driven: bool,
    /// Inputs `[base, q, q̇, q̈, params, δa_v, δq, δq̇, δq̈, δparams]`, the tape's registers, and outputs that are split
    /// between two slices (M and f, the two Jacobian parts); reused, so no call allocates
    /// after the first.
    scratch: RefCell<(Vec<f64>, Vec<f64>, Vec<f64>)>,
    /// M and f of [`Dynamics::sample`], reused.
    sample_scratch: RefCell<(Vec<f64>, Vec<f64>)>,
}

impl Interpreted {
    /// Derive the equations of `model` and compile them to tapes.
    pub fn new(model: &Model) -> Result<Interpreted, CodegenError> {
        Interpreted::from_equations(derive(model))
    }

    /// Derive the equations of `model` driven at T1 and compile them to tapes; `None` when
    /// its anatomy has no lower-neck pivot.
    pub fn driven(model: &Model) -> Option<Result<Interpreted, CodegenError>> {
        derive_driven(model).map(Interpreted::from_equations)
    }

    /// The tapes of equations already derived (with first-order states, say, which no YAML
    /// model has yet).
    pub fn from_equations(eq: Equations) -> Result<Interpreted, CodegenError> {
        let driven = eq.driven.is_some();
        let (inputs, extra) = inputs(&eq);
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
                    kind: c.kind,
                    auxiliary: c.auxiliary,
                })
                .collect(),
            roots: eq.roots.iter().map(|r| r.0.clone()).collect(),
            parameters: eq.params.iter().map(|p| p.path.clone()).collect(),
            states: eq.states.iter().map(|s| s.name.clone()).collect(),
        };
        let mut values = vec![0.0; inputs.len()];
        let params: Vec<f64> = eq.params.iter().map(|p| p.value).collect();
        let offset = base_len(driven) + 3 * eq.n;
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
            rates: tape(eq.states.iter().map(|s| s.rate).collect())?,
            rate_jacobian: tape(eq.jac_states.outputs())?,
            rate_tangent: tape(eq.tangents.rates.clone())?,
            initial_states: tape(eq.states.iter().map(|s| s.initial).collect())?,
            initial_state_tangent: tape(eq.tangents.initial.clone())?,
            extra,
            layout,
            params,
            driven,
            scratch: RefCell::new((values, Vec::new(), Vec::new())),
            sample_scratch: RefCell::new((vec![0.0; eq.n * eq.n], vec![0.0; eq.n])),
        })
    }

    #[allow(clippy::too_many_arguments)]
    fn eval(
        &self,
        tape: &Tape,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: Option<&[f64]>,
        out: &mut [f64],
    ) {
        let n = self.layout.n();
        let nb = base_len(self.driven);
        let mut scratch = self.scratch.borrow_mut();
        let (inputs, registers, _) = &mut *scratch;
        let Extra { time, z: at_z, .. } = self.extra;
        if let Some(at) = time {
            inputs[at] = base.t;
        }
        inputs[at_z..at_z + z.len()].copy_from_slice(z);
        if self.driven {
            inputs[..nb].copy_from_slice(&[base.a_x, base.a_y, base.rot, base.omega, base.alpha]);
        } else {
            inputs[0] = base.a_x;
        }
        inputs[nb..nb + n].copy_from_slice(q);
        inputs[nb + n..nb + 2 * n].copy_from_slice(qd);
        if let Some(qdd) = qdd {
            inputs[nb + 2 * n..nb + 3 * n].copy_from_slice(qdd);
        }
        tape.eval(inputs, registers, out);
    }

    /// [`Interpreted::eval`] of a tangent tape, the direction's inputs set first.
    #[allow(clippy::too_many_arguments)]
    fn eval_tangent(
        &self,
        tape: &Tape,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        let (n, np) = (self.layout.n(), self.params.len());
        let nb = base_len(self.driven);
        {
            let mut scratch = self.scratch.borrow_mut();
            let Extra { d_time, d_z, .. } = self.extra;
            if let Some(at) = d_time {
                scratch.0[at] = direction.base.t;
            }
            scratch.0[d_z..d_z + direction.z.len()].copy_from_slice(direction.z);
            let tangent = &mut scratch.0[nb + 3 * n + np..nb + 3 * n + 2 * np + nb + 3 * n];
            let db = &direction.base;
            if self.driven {
                tangent[..nb].copy_from_slice(&[db.a_x, db.a_y, db.rot, db.omega, db.alpha]);
            } else {
                tangent[0] = direction.a_v;
            }
            tangent[nb..nb + n].copy_from_slice(direction.q);
            tangent[nb + n..nb + 2 * n].copy_from_slice(direction.qd);
            // the residual's tape does not read δq̈
            tangent[nb + 2 * n..nb + 3 * n].copy_from_slice(direction.qdd);
            tangent[nb + 3 * n..].copy_from_slice(direction.params);
        }
        self.eval(tape, base, q, qd, z, Some(qdd), out);
    }

    /// [`Interpreted::eval`] of a tape whose outputs are the slices of `outputs`, in order.
    #[allow(clippy::too_many_arguments)]
    fn eval_split(
        &self,
        tape: &Tape,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: Option<&[f64]>,
        outputs: &mut [&mut [f64]],
    ) {
        let mut out = std::mem::take(&mut self.scratch.borrow_mut().2);
        out.resize(outputs.iter().map(|o| o.len()).sum(), 0.0);
        self.eval(tape, base, q, qd, z, qdd, &mut out);
        let mut at = 0;
        for o in outputs.iter_mut() {
            o.copy_from_slice(&out[at..at + o.len()]);
            at += o.len();
        }
        self.scratch.borrow_mut().2 = out;
    }
}

/// Where the inputs of the first-order states and the time start, after those of the
/// equations without them (whose places they keep).
#[derive(Clone, Copy, Debug)]
struct Extra {
    time: Option<usize>,
    z: usize,
    d_time: Option<usize>,
    d_z: usize,
}

/// The number of base inputs: the pulse a_v, or the five of [`BaseInput`] when driven at T1.
fn base_len(driven: bool) -> usize {
    if driven { 5 } else { 1 }
}

/// The tape inputs, in order: the base input (a_v, or a_x, a_y, rot, omega, alpha when driven
/// at T1), q, q̇, q̈, the parameters, then the same for a direction (δa_v, or the five of δb);
/// then the time (if read), z, δt (if the time is read) and δz.
fn inputs(eq: &Equations) -> (Vec<Id>, Extra) {
    let tangents = &eq.tangents;
    let mut inputs = match &eq.driven {
        Some(d) => vec![d.a_x, d.a_y, d.rot, d.omega, d.alpha],
        None => vec![eq.pulse],
    };
    inputs.extend(&eq.q);
    inputs.extend(&eq.qd);
    inputs.extend(&eq.qdd);
    inputs.extend(eq.params.iter().map(|p| p.id));
    match &tangents.driven {
        Some(d) => inputs.extend([d.a_x, d.a_y, d.rot, d.omega, d.alpha]),
        None => inputs.push(tangents.pulse),
    }
    inputs.extend(&tangents.q);
    inputs.extend(&tangents.qd);
    inputs.extend(&tangents.qdd);
    inputs.extend(&tangents.params);
    let time = eq.time.map(|t| {
        inputs.push(t);
        inputs.len() - 1
    });
    let z = inputs.len();
    inputs.extend(eq.states.iter().map(|s| s.var));
    let d_time = tangents.time.map(|t| {
        inputs.push(t);
        inputs.len() - 1
    });
    let d_z = inputs.len();
    inputs.extend(&tangents.z);
    (
        inputs,
        Extra {
            time,
            z,
            d_time,
            d_z,
        },
    )
}

impl Dynamics for Interpreted {
    fn layout(&self) -> &Layout {
        &self.layout
    }

    fn driven(&self) -> bool {
        self.driven
    }

    fn mass_and_force(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        let tape = &self.mass_and_force;
        self.eval_split(tape, base, q, qd, z, None, &mut [mass, force]);
    }

    fn jacobian(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        jac_q: &mut [f64],
        jac_qd: &mut [f64],
    ) {
        let tape = &self.jacobian;
        self.eval_split(tape, base, q, qd, z, Some(qdd), &mut [jac_q, jac_qd]);
    }

    fn channels(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        out: &mut [f64],
    ) {
        self.eval(&self.channels, base, q, qd, z, Some(qdd), out);
    }

    fn sample(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), usize> {
        let mut scratch = self.sample_scratch.borrow_mut();
        let (mass, force) = &mut *scratch;
        self.mass_and_force(base, q, qd, z, mass, force);
        crate::equations::cholesky::factor_and_solve(mass, force)?;
        qdd.copy_from_slice(force);
        self.channels(base, q, qd, z, qdd, out);
        Ok(())
    }

    fn roots(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], out: &mut [f64]) {
        self.eval(&self.roots, base, q, qd, z, None, out);
    }

    fn energy(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64]) -> f64 {
        let mut out = [0.0];
        self.eval(&self.energy, base, q, qd, z, None, &mut out);
        out[0]
    }

    fn parameters(&self) -> Vec<f64> {
        self.params.clone()
    }

    fn force_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        self.eval_tangent(&self.force_tangent, base, q, qd, z, qdd, direction, out);
    }

    fn channel_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        self.eval_tangent(&self.channel_tangent, base, q, qd, z, qdd, direction, out);
    }

    fn root_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        // the roots read no q̈: any values serve
        let (tape, qdd) = (&self.root_tangent, direction.qdd);
        self.eval_tangent(tape, base, q, qd, z, qdd, direction, out);
    }

    fn rates(&self, base: &BaseInput, q: &[f64], qd: &[f64], z: &[f64], out: &mut [f64]) {
        self.eval(&self.rates, base, q, qd, z, None, out);
    }

    fn rate_jacobian(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        force_z: &mut [f64],
        rate_q: &mut [f64],
        rate_qd: &mut [f64],
        rate_z: &mut [f64],
    ) {
        let blocks: &mut [&mut [f64]] = &mut [force_z, rate_q, rate_qd, rate_z];
        self.eval_split(&self.rate_jacobian, base, q, qd, z, None, blocks);
    }

    fn rate_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        direction: &Direction<'_>,
        out: &mut [f64],
    ) {
        // the rates read no q̈: any values serve
        let (tape, qdd) = (&self.rate_tangent, direction.qdd);
        self.eval_tangent(tape, base, q, qd, z, qdd, direction, out);
    }

    fn initial_states(&self, out: &mut [f64]) {
        // the initial values read the parameters alone: any state serves
        let n = self.layout.n();
        let zeros = vec![0.0; 2 * n + self.layout.k()];
        let (q, rest) = zeros.split_at(n);
        let (qd, z) = rest.split_at(n);
        self.eval(
            &self.initial_states,
            &BaseInput::default(),
            q,
            qd,
            z,
            None,
            out,
        );
    }

    fn initial_state_tangent(&self, params: &[f64], out: &mut [f64]) {
        let n = self.layout.n();
        let zeros = vec![0.0; 2 * n + self.layout.k()];
        let (q, rest) = zeros.split_at(n);
        let (qd, z) = rest.split_at(n);
        let direction = Direction {
            a_v: 0.0,
            base: BaseInput::default(),
            q,
            qd,
            z,
            qdd: q,
            params,
        };
        let tape = &self.initial_state_tangent;
        self.eval_tangent(tape, &BaseInput::default(), q, qd, z, q, &direction, out);
    }
}

impl Interpreted {
    /// Set the parameter values, in the order of [`Layout::parameters`].
    pub fn set_parameters(&mut self, values: &[f64]) {
        self.params.copy_from_slice(values);
        let offset = base_len(self.driven) + 3 * self.layout.n();
        self.scratch.get_mut().0[offset..offset + values.len()].copy_from_slice(values);
    }
}
