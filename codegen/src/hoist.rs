//! Parameter-only subexpressions hoisted out of the generated functions: computed once per
//! run (`Hoisted::new`), not in every call of the right-hand side, the Jacobian and the
//! channels (the posture preload's sines of the initial angles, products of masses and
//! lengths, the awareness factor on every stiffness).

use crate::derive::Equations;
use crate::expr::{Id, Node};

/// The hoisted values of a model's equations.
#[derive(Debug, Default)]
pub struct Hoisting {
    /// The variable standing for each value in the functions, in field order.
    pub vars: Vec<Id>,
    /// Each value's expression in the parameters.
    pub exprs: Vec<Id>,
}

impl Hoisting {
    /// The field index of the hoisted variable `id`, if it is one.
    pub fn field(&self, id: Id) -> Option<usize> {
        self.vars.iter().position(|&v| v == id)
    }
}

/// Every output of the generated functions, in a fixed order, as mutable references.
fn outputs(eq: &mut Equations) -> Vec<&mut Id> {
    let Equations {
        mass,
        force,
        jac_q,
        jac_qd,
        jac_states,
        channels,
        roots,
        energy,
        tangents,
        states,
        ..
    } = eq;
    let mut out: Vec<&mut Id> = Vec::new();
    out.extend(mass.iter_mut());
    out.extend(force.iter_mut());
    out.extend(jac_q.iter_mut());
    out.extend(jac_qd.iter_mut());
    out.extend(channels.iter_mut().map(|c| &mut c.expr));
    out.extend(roots.iter_mut().map(|r| &mut r.1));
    out.push(energy);
    out.extend(tangents.residual.iter_mut());
    out.extend(tangents.channels.iter_mut());
    out.extend(tangents.roots.iter_mut());
    // the first-order states' functions last, so a model without any keeps its order
    out.extend(
        states
            .iter_mut()
            .flat_map(|s| [&mut s.rate, &mut s.initial]),
    );
    out.extend(jac_states.force_z.iter_mut());
    out.extend(jac_states.rate_q.iter_mut());
    out.extend(jac_states.rate_qd.iter_mut());
    out.extend(jac_states.rate_z.iter_mut());
    out.extend(tangents.rates.iter_mut());
    out.extend(tangents.initial.iter_mut());
    out
}

/// Replace, in every output of `eq`, each largest subexpression of the parameters alone (an
/// operation whose operands are parameters and constants, used by an expression that is
/// not) by a variable, and return the hoisted values. The equations' meaning is unchanged;
/// their ids are those of the substituted graph.
pub fn hoist(eq: &mut Equations) -> Hoisting {
    let roots: Vec<Id> = outputs(eq).into_iter().map(|id| *id).collect();
    let graph = &eq.graph;
    let live = graph.reachable(&roots);
    let size = live.last().map_or(0, |l| l.index() + 1);
    let mut param_only = vec![false; size];
    for &n in &live {
        param_only[n.index()] = match graph.node(n) {
            Node::Const(_) => true,
            Node::Var(_) => eq.params.iter().any(|p| p.id == n),
            node => node.children().all(|c| param_only[c.index()]),
        };
    }
    let operation = |n: Id| !matches!(graph.node(n), Node::Const(_) | Node::Var(_));
    let mut hoisted = vec![false; size];
    for &n in &live {
        if !param_only[n.index()] {
            for c in graph.node(n).children() {
                hoisted[c.index()] |= param_only[c.index()] && operation(c);
            }
        }
    }
    for &r in &roots {
        hoisted[r.index()] |= param_only[r.index()] && operation(r);
    }
    let exprs: Vec<Id> = live
        .iter()
        .copied()
        .filter(|n| hoisted[n.index()])
        .collect();
    let vars: Vec<Id> = (0..exprs.len())
        .map(|k| eq.graph.var(&format!("hoisted_{k}")))
        .collect();
    let map: Vec<(Id, Id)> = exprs.iter().copied().zip(vars.iter().copied()).collect();
    let substituted = eq.graph.substitute_all(&roots, &map);
    for (slot, new) in outputs(eq).into_iter().zip(substituted) {
        *slot = new;
    }
    Hoisting { vars, exprs }
}

#[cfg(test)]
mod tests {
    use super::hoist;
    use crate::expr::{Id, Node};

    /// An exponential, a logarithm and a hyperbolic tangent of the parameters alone are
    /// hoisted like every other parameter-only operation; one of the state is not.
    #[test]
    fn parameter_only_exp_ln_tanh_are_hoisted() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../model-spec/models/four-segment.yaml");
        let mut eq = crate::derive(&whiplash_spec::load(&path).unwrap());
        let (p0, p1) = (eq.params[0].id, eq.params[1].id);
        let g = &mut eq.graph;
        let e = g.exp(p0);
        let pp = g.mul(p0, p1);
        let l = g.ln(pp);
        let t = g.tanh(p1);
        let q_t = g.tanh(eq.q[0]);
        let sum = g.sum([e, l, t]);
        let term = g.mul(sum, q_t);
        let energy = g.add(eq.energy, term);
        eq.energy = energy;
        let hoisting = hoist(&mut eq);
        let g = &eq.graph;
        // the sum of the three is the largest parameter-only operation: hoisted whole
        let at = hoisting
            .exprs
            .iter()
            .position(|&x| x == sum)
            .expect("the parameter-only sum hoisted");
        let kinds = |x: Id| g.reachable(&[x]).into_iter().map(|n| g.node(n));
        assert!(kinds(sum).any(|n| n == Node::Exp(p0)));
        assert!(kinds(sum).any(|n| n == Node::Ln(pp)));
        assert!(kinds(sum).any(|n| n == Node::Tanh(p1)));
        // the energy reads it through its variable, and still takes tanh of the state
        let reached: Vec<Node> = kinds(eq.energy).collect();
        assert!(reached.contains(&g.node(hoisting.vars[at])));
        assert!(reached.contains(&Node::Tanh(eq.q[0])));
        assert!(!reached.contains(&Node::Exp(p0)) && !reached.contains(&Node::Tanh(p1)));
    }
}
