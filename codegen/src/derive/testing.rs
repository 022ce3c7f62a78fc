//! A synthetic first-order state, for the tests of the machinery of the states (the Jacobian
//! blocks, the tangents, the emission, the interpreter, the solvers) on a model that has none
//! of its own: no model's physics, and nothing in the product adds it.

use super::{Extension, FirstOrderState};

/// Adds one state z to the equations of any chain: a lag of the first link's rotation from its
/// initial angle θ₀ (and of the top link's rate), with a gain rising in time,
/// `ż = ((θ_first − θ₀ + 0.01 s·θ̇_top)·(1 + t/T) − z)/τ` (T = 1 s, τ = 20 ms), starting at
/// `z₀ = θ₀/2`, which feeds back a torque `−k·z/2` on the top link (k the first pivot's
/// flexion stiffness, a bilinear spring's): rates that read the time, an angle, a rate, the
/// state and two parameters, and an initial value of a parameter. In the equations driven at
/// T1 the first link is prescribed, so its angle comes through the substitution.
pub fn lag_feedback(ext: &mut Extension) {
    let model = ext.model();
    let (first, pivot) = (model.links[0].name.clone(), model.pivots[0].name.clone());
    let top = ext.q.len() - 1;
    let (theta, omega_top) = (ext.q[0], ext.qd[top]);
    let angle = ext.parameter(&format!("links.{first}.angle"));
    let stiffness = ext.parameter(&format!("pivots.{pivot}.spring.flexion"));
    let t = ext.time();
    let g = ext.graph();
    let z = g.var("lag");
    let rotation = g.sub(theta, angle);
    let lead = g.constant(0.01);
    let lead = g.mul(lead, omega_top);
    let rotation = g.add(rotation, lead);
    let one = g.one();
    let gain = g.add(one, t);
    let target = g.mul(rotation, gain);
    let behind = g.sub(target, z);
    let tau = g.constant(0.02);
    let rate = g.div(behind, tau);
    let half = g.constant(0.5);
    let initial = g.mul(half, angle);
    let k_half = g.mul(half, stiffness);
    let torque = g.mul(k_half, z);
    let torque = g.neg(torque);
    ext.force_terms[top].push(torque);
    ext.states.push(FirstOrderState {
        name: "lag".to_string(),
        var: z,
        initial,
        rate,
    });
}

#[cfg(test)]
mod tests {
    use super::lag_feedback;
    use crate::derive::{Equations, derive_driven_with, derive_with};
    use crate::expr::Id;
    use crate::expr::testgen::Rng;
    use crate::tape::Tape;
    use std::collections::HashMap;
    use whiplash_spec::Model;

    fn models() -> Vec<Model> {
        let chain =
            whiplash_spec::parse(&whiplash_spec::examples::chain_yaml(2), "chain-2.yaml").unwrap();
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../model-spec/models/four-segment.yaml");
        vec![chain, whiplash_spec::load(&path).unwrap()]
    }

    /// The seat-driven equations with the lag, and those driven at T1 where the model has them.
    fn equations() -> Vec<Equations> {
        let mut all = Vec::new();
        for model in models() {
            all.push(derive_with(&model, &mut lag_feedback));
            all.extend(derive_driven_with(&model, &mut lag_feedback));
        }
        all
    }

    /// Every variable of `eq` (inputs, state, parameters, directions) at a random value.
    fn point(eq: &Equations, rng: &mut Rng) -> HashMap<Id, f64> {
        let mut at = HashMap::new();
        for (i, &q) in eq.q.iter().enumerate() {
            at.insert(q, 0.2 + 0.1 * i as f64 + rng.uniform(-0.3, 0.3));
        }
        let t = &eq.tangents;
        for &v in eq
            .qd
            .iter()
            .chain(&eq.qdd)
            .chain(&t.q)
            .chain(&t.qd)
            .chain(&t.qdd)
        {
            at.insert(v, rng.uniform(-2.0, 2.0));
        }
        for s in &eq.states {
            at.insert(s.var, rng.uniform(-0.5, 0.5));
        }
        for &v in &t.z {
            at.insert(v, rng.uniform(-1.0, 1.0));
        }
        at.insert(
            eq.time.expect("the lag reads the time"),
            rng.uniform(0.0, 0.3),
        );
        at.insert(
            t.time.expect("and so its direction"),
            rng.uniform(-1.0, 1.0),
        );
        at.insert(eq.pulse, rng.uniform(-50.0, 50.0));
        at.insert(t.pulse, rng.uniform(-5.0, 5.0));
        if let (Some(d), Some(dd)) = (&eq.driven, &t.driven) {
            for v in [d.a_x, d.a_y, d.rot, d.omega, d.alpha] {
                at.insert(v, rng.uniform(-5.0, 5.0));
            }
            for v in [dd.a_x, dd.a_y, dd.rot, dd.omega, dd.alpha] {
                at.insert(v, rng.uniform(-1.0, 1.0));
            }
        }
        for (p, &dp) in eq.params.iter().zip(&t.params) {
            at.insert(p.id, p.value);
            at.insert(dp, rng.uniform(-1.0, 1.0) * p.value.abs().max(1e-3));
        }
        at
    }

    fn eval(eq: &Equations, roots: &[Id], at: &HashMap<Id, f64>) -> Vec<f64> {
        eq.graph.eval(roots, &|v| {
            *at.get(&v)
                .unwrap_or_else(|| panic!("unset {:?}", eq.graph.var_name(v)))
        })
    }

    /// Central difference of `roots` along the variables `moved` (each by its step).
    fn along(eq: &Equations, roots: &[Id], at: &HashMap<Id, f64>, moved: &[(Id, f64)]) -> Vec<f64> {
        let h = 1e-6;
        let shifted = |sign: f64| {
            let mut p = at.clone();
            for &(v, d) in moved {
                *p.get_mut(&v).unwrap() += sign * h * d;
            }
            eval(eq, roots, &p)
        };
        let (up, down) = (shifted(1.0), shifted(-1.0));
        up.iter()
            .zip(&down)
            .map(|(u, d)| (u - d) / (2.0 * h))
            .collect()
    }

    fn close(got: &[f64], want: &[f64], what: &str) {
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-5 * (1.0 + w.abs()),
                "{what}[{i}]: {g} vs {w}"
            );
        }
    }

    #[test]
    fn the_jacobian_blocks_of_a_state_match_finite_differences() {
        let mut rng = Rng(7);
        for eq in equations() {
            let (n, k) = (eq.n, eq.states.len());
            assert_eq!(k, 1);
            let j = &eq.jac_states;
            assert_eq!((j.force_z.len(), j.rate_q.len(), j.rate_z.len()), (n, n, 1));
            let rates: Vec<Id> = eq.states.iter().map(|s| s.rate).collect();
            for _ in 0..5 {
                let at = point(&eq, &mut rng);
                let z = eq.states[0].var;
                close(
                    &eval(&eq, &j.force_z, &at),
                    &along(&eq, &eq.force, &at, &[(z, 1.0)]),
                    "∂f/∂z",
                );
                close(
                    &eval(&eq, &j.rate_z, &at),
                    &along(&eq, &rates, &at, &[(z, 1.0)]),
                    "∂ż/∂z",
                );
                for c in 0..n {
                    let column =
                        |block: &[Id]| (0..k).map(|r| block[r * n + c]).collect::<Vec<_>>();
                    close(
                        &eval(&eq, &column(&j.rate_q), &at),
                        &along(&eq, &rates, &at, &[(eq.q[c], 1.0)]),
                        "∂ż/∂q",
                    );
                    close(
                        &eval(&eq, &column(&j.rate_qd), &at),
                        &along(&eq, &rates, &at, &[(eq.qd[c], 1.0)]),
                        "∂ż/∂q̇",
                    );
                }
                // the rate reads the first link's angle (prescribed when driven at T1: through
                // the substitution, its rotation) and the top link's rate
                assert!(eval(&eq, &j.rate_qd, &at)[n - 1] != 0.0);
            }
        }
    }

    #[test]
    fn the_tangents_of_a_state_match_finite_differences() {
        let mut rng = Rng(11);
        for eq in equations() {
            let t = &eq.tangents;
            let rates: Vec<Id> = eq.states.iter().map(|s| s.rate).collect();
            let initial: Vec<Id> = eq.states.iter().map(|s| s.initial).collect();
            for _ in 0..5 {
                let at = point(&eq, &mut rng);
                // the direction: every input variable moved by its direction's value
                let mut moved: Vec<(Id, f64)> = Vec::new();
                let pair = |v: Id, d: Id, moved: &mut Vec<(Id, f64)>| moved.push((v, at[&d]));
                for (&v, &d) in eq.q.iter().zip(&t.q).chain(eq.qd.iter().zip(&t.qd)) {
                    pair(v, d, &mut moved);
                }
                for (s, &d) in eq.states.iter().zip(&t.z) {
                    pair(s.var, d, &mut moved);
                }
                pair(eq.time.unwrap(), t.time.unwrap(), &mut moved);
                match (&eq.driven, &t.driven) {
                    (Some(b), Some(d)) => {
                        for (v, dv) in [
                            (b.a_x, d.a_x),
                            (b.a_y, d.a_y),
                            (b.rot, d.rot),
                            (b.omega, d.omega),
                            (b.alpha, d.alpha),
                        ] {
                            pair(v, dv, &mut moved);
                        }
                    }
                    _ => pair(eq.pulse, t.pulse, &mut moved),
                }
                for (p, &d) in eq.params.iter().zip(&t.params) {
                    pair(p.id, d, &mut moved);
                }
                close(
                    &eval(&eq, &t.rates, &at),
                    &along(&eq, &rates, &at, &moved),
                    "δż",
                );
                let params: Vec<(Id, f64)> = eq
                    .params
                    .iter()
                    .zip(&t.params)
                    .map(|(p, &d)| (p.id, at[&d]))
                    .collect();
                close(
                    &eval(&eq, &t.initial, &at),
                    &along(&eq, &initial, &at, &params),
                    "δz₀",
                );
                // the residual's tangent at fixed q̈ along δz alone is ∂f/∂z·δz
                let mut only_z = at.clone();
                for v in t.q.iter().chain(&t.qd).chain(&t.params) {
                    only_z.insert(*v, 0.0);
                }
                only_z.insert(t.time.unwrap(), 0.0);
                only_z.insert(t.pulse, 0.0);
                if let Some(d) = &t.driven {
                    for v in [d.a_x, d.a_y, d.rot, d.omega, d.alpha] {
                        only_z.insert(v, 0.0);
                    }
                }
                let dz = only_z[&t.z[0]];
                let want: Vec<f64> = eval(&eq, &eq.jac_states.force_z, &only_z)
                    .iter()
                    .map(|f| f * dz)
                    .collect();
                close(&eval(&eq, &t.residual, &only_z), &want, "δR along δz");
            }
        }
    }

    #[test]
    fn the_tape_of_the_states_functions_is_the_graphs_evaluation() {
        let mut rng = Rng(13);
        for eq in equations() {
            let at = point(&eq, &mut rng);
            let mut outputs: Vec<Id> = eq.states.iter().flat_map(|s| [s.rate, s.initial]).collect();
            outputs.extend(eq.jac_states.outputs());
            outputs.extend(&eq.tangents.rates);
            outputs.extend(&eq.tangents.initial);
            outputs.extend(&eq.tangents.residual);
            outputs.extend(&eq.tangents.channels);
            let mut inputs: Vec<Id> = at.keys().copied().collect();
            inputs.sort_by_key(|v| v.index());
            let tape = Tape::new(&eq.graph, &inputs, &outputs).unwrap();
            let values: Vec<f64> = inputs.iter().map(|v| at[v]).collect();
            let mut out = vec![0.0; outputs.len()];
            tape.eval(&values, &mut Vec::new(), &mut out);
            let want = eval(&eq, &outputs, &at);
            assert!(
                out.iter()
                    .zip(&want)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
    }

    #[test]
    fn a_model_with_a_state_generates_its_functions() {
        let model = &models()[1];
        let generated =
            crate::generate_with(model, "four-segment.yaml", &mut lag_feedback).unwrap();
        std::fs::write(
            std::env::temp_dir().join("lagged-four-segment.rs"),
            &generated.source,
        )
        .unwrap();
        for function in [
            "fn rates(",
            "fn rate_jacobian(",
            "fn rate_tangent(",
            "fn initial_states(",
            "fn initial_state_tangent(",
            "pub const K: usize = 1usize;",
            "let time = b.t;",
        ] {
            assert!(generated.source.contains(function), "{function}");
        }
        // the per-sample lanes carry no first-order state: the runtime's default takes them
        assert!(!generated.source.contains("fn sample_lanes("));
        // `whiplash eom` writes the state's rate and initial value
        assert!(generated.equations.contains("first-order states"));
        assert!(generated.equations.contains("d/dt lag = "));
        assert!(generated.equations.contains("lag(0) = "));
    }
}
