//! The equations' derivatives beyond M and f: the Jacobian parts in the link coordinates, the
//! first-order states' Jacobian blocks, and the forward-mode tangents of the residual, the
//! channels, the roots, the states' rates and their initial values, each seeded along its
//! direction's variables.

use super::{Builder, Chain, Channel, FirstOrderState, StateJacobian, Tangents};
use crate::expr::Id;

/// The seed of a tangent: for each input variable of the equations, the variable of its
/// direction, `(variables, directions)` pairs searched in order (the base inputs first; q̈ only
/// for the channels' tangents, which take q̈'s change).
pub(super) struct Seeds<'a> {
    pub(super) inputs: &'a [(Id, Id)],
    pub(super) q: (&'a [Id], &'a [Id]),
    pub(super) qd: (&'a [Id], &'a [Id]),
    pub(super) z: (&'a [Id], &'a [Id]),
    pub(super) qdd: Option<(&'a [Id], &'a [Id])>,
    pub(super) params: (&'a [Id], &'a [Id]),
}

impl Seeds<'_> {
    /// The direction of variable `v`, `None` for a variable held fixed.
    pub(super) fn of(&self, v: Id) -> Option<Id> {
        let find = |(from, to): (&[Id], &[Id])| from.iter().position(|&x| x == v).map(|i| to[i]);
        if let Some(&(_, d)) = self.inputs.iter().find(|(x, _)| *x == v) {
            return Some(d);
        }
        find(self.q)
            .or_else(|| find(self.qd))
            .or_else(|| find(self.z))
            .or_else(|| self.qdd.and_then(find))
            .or_else(|| find(self.params))
    }
}

impl Builder<'_> {
    /// The Jacobian blocks of the states (empty when there are none): ∂f/∂z, ∂ż/∂q, ∂ż/∂q̇
    /// and ∂ż/∂z, differentiated exactly.
    pub(super) fn state_jacobian(
        &mut self,
        (q, qd): (&[Id], &[Id]),
        force: &[Id],
        states: &[FirstOrderState],
    ) -> StateJacobian {
        let mut jac = StateJacobian::default();
        if states.is_empty() {
            return jac;
        }
        for &f in force {
            for s in states {
                jac.force_z.push(self.g.diff(f, s.var));
            }
        }
        for s in states {
            for &qc in q {
                jac.rate_q.push(self.g.diff(s.rate, qc));
            }
        }
        for s in states {
            for &qdc in qd {
                jac.rate_qd.push(self.g.diff(s.rate, qdc));
            }
        }
        for s in states {
            for z in states {
                jac.rate_z.push(self.g.diff(s.rate, z.var));
            }
        }
        jac
    }

    /// The variables δz (one per state, `dz_{name}`) and δt (when the equations read the
    /// time), made only when there are states or time, so that a model with neither keeps
    /// its nodes.
    pub(super) fn state_directions(&mut self, states: &[FirstOrderState]) -> (Vec<Id>, Option<Id>) {
        let z = states
            .iter()
            .map(|s| self.g.var(&format!("dz_{}", s.name)))
            .collect();
        let time = self.time.map(|_| self.g.var("d_t"));
        (z, time)
    }

    /// The tangents of the states' rates along `(δt, δb, δq, δq̇, δz, δp)` and of their
    /// initial values along δp, into `tangents` (whose directions are made); `base` the base
    /// input's pairs of variable and direction. Nothing when there are no states.
    pub(super) fn state_tangents(
        &mut self,
        tangents: &mut Tangents,
        (q, qd): (&[Id], &[Id]),
        states: &[FirstOrderState],
        base: &[(Id, Id)],
    ) {
        if states.is_empty() {
            return;
        }
        let mut inputs = base.to_vec();
        if let (Some(t), Some(dt)) = (self.time, tangents.time) {
            inputs.push((t, dt));
        }
        let vars: Vec<Id> = states.iter().map(|s| s.var).collect();
        let param_ids: Vec<Id> = self.params.iter().map(|p| p.id).collect();
        let seeds = Seeds {
            inputs: &inputs,
            q: (q, &tangents.q),
            qd: (qd, &tangents.qd),
            z: (&vars, &tangents.z),
            qdd: None,
            params: (&param_ids, &tangents.params),
        };
        let rates: Vec<Id> = states.iter().map(|s| s.rate).collect();
        tangents.rates = self.g.tangents(&rates, &|v| seeds.of(v));
        let initial: Vec<Id> = states.iter().map(|s| s.initial).collect();
        let params = Seeds {
            inputs: &[],
            q: (&[], &[]),
            qd: (&[], &[]),
            z: (&[], &[]),
            qdd: None,
            params: (&param_ids, &tangents.params),
        };
        tangents.initial = self.g.tangents(&initial, &|v| params.of(v));
    }
}

impl Builder<'_> {
    /// Jacobian parts: ∂f/∂q − ∂(M·a)/∂q at a = q̈, and ∂f/∂q̇.
    pub(super) fn jacobian_parts(
        &mut self,
        chain: &Chain,
        mass: &[Id],
        force: &[Id],
    ) -> (Vec<Id>, Vec<Id>) {
        let n = chain.q.len();
        let mut jac_q = Vec::with_capacity(n * n);
        let mut jac_qd = Vec::with_capacity(n * n);
        let m_a = self.mass_times_accelerations(chain, mass);
        for r in 0..n {
            for &qc in &chain.q {
                let df = self.g.diff(force[r], qc);
                let dm = self.g.diff(m_a[r], qc);
                jac_q.push(self.g.sub(df, dm));
            }
        }
        for &fr in force {
            for &qdc in &chain.qd {
                jac_qd.push(self.g.diff(fr, qdc));
            }
        }
        (jac_q, jac_qd)
    }

    /// The tangents of the residual, the channels and the roots, built last so the nodes of
    /// the other functions keep their ids.
    pub(super) fn tangents(
        &mut self,
        chain: &Chain,
        mass: &[Id],
        force: &[Id],
        channels: &[Channel],
        roots: &[(String, Id)],
        states: &[FirstOrderState],
    ) -> Tangents {
        let n = chain.q.len();
        let pulse = self.g.var("d_a_v");
        let q = self.link_variables("d_theta");
        let qd = self.link_variables("d_omega");
        let qdd = self.link_variables("d_alpha");
        let fields: Vec<String> = self
            .params
            .iter()
            .map(|p| format!("d_{}", p.field))
            .collect();
        let params: Vec<Id> = fields.iter().map(|f| self.g.var(f)).collect();
        let (dz, dt) = self.state_directions(states);
        let z_vars: Vec<Id> = states.iter().map(|s| s.var).collect();
        let m_a = self.mass_times_accelerations(chain, mass);
        let residual_of: Vec<Id> = (0..n).map(|r| self.g.sub(force[r], m_a[r])).collect();
        let param_ids: Vec<Id> = self.params.iter().map(|p| p.id).collect();
        let mut inputs = vec![(chain.pulse, pulse)];
        if let (Some(t), Some(dt)) = (self.time, dt) {
            inputs.push((t, dt));
        }
        let seed = |with_qdd: bool| {
            let seeds = Seeds {
                inputs: &inputs,
                q: (&chain.q, &q),
                qd: (&chain.qd, &qd),
                z: (&z_vars, &dz),
                qdd: with_qdd.then_some((&chain.qdd[..], &qdd[..])),
                params: (&param_ids, &params),
            };
            move |v: Id| seeds.of(v)
        };
        let residual = self.g.tangents(&residual_of, &seed(false));
        let channel_exprs: Vec<Id> = channels.iter().map(|c| c.expr).collect();
        let channels = self.g.tangents(&channel_exprs, &seed(true));
        let root_exprs: Vec<Id> = roots.iter().map(|r| r.1).collect();
        let roots = self.g.tangents(&root_exprs, &seed(false));
        Tangents {
            pulse,
            q,
            qd,
            qdd,
            params,
            z: dz,
            time: dt,
            rates: Vec::new(),
            initial: Vec::new(),
            residual,
            channels,
            roots,
            driven: None,
        }
    }
}
