//! The machinery of first-order states on the default model with a synthetic one
//! (`whiplash_codegen::derive::testing::lag_feedback`, a lag of the first link's rotation
//! feeding back a torque on the top link, reading time), compiled in by the build script for
//! these tests alone: the compiled functions against the interpreter's, seat-driven and driven
//! at T1, whole runs of both, and the forward sensitivities to parameters of the state's rate
//! and initial value against central differences of whole runs.
//!
//! Its tests run whole runs and their sensitivities, the layers above the equations, as only
//! tests may: everything here is under `cfg(test)`.

#[cfg(test)]
mod tests {
    use crate::equations::compiled::{Compiled, Generated};
    use crate::equations::dynamics::{BaseInput, Direction, Dynamics};
    use crate::equations::interpreted::Interpreted;
    use crate::equations::prepare::Prepared;
    use crate::solve::SolverOptions;
    use whiplash_codegen::derive::testing::lag_feedback;
    use whiplash_codegen::derive::{derive_driven_with, derive_with};
    use whiplash_spec::Model;

    #[allow(clippy::all, clippy::pedantic, unused, missing_docs)]
    mod lagged {
        include!(concat!(env!("OUT_DIR"), "/lagged.rs"));
    }

    fn model() -> Model {
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        crate::equations::compiled_model(compiled).unwrap()
    }

    fn interpreted(model: &Model, driven: bool) -> Interpreted {
        let eq = if driven {
            derive_driven_with(model, &mut lag_feedback).unwrap()
        } else {
            derive_with(model, &mut lag_feedback)
        };
        Interpreted::from_equations(eq).unwrap()
    }

    /// A small deterministic generator of values in a range.
    struct Rng(u64);
    impl Rng {
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
        }
        fn values(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
            (0..n).map(|_| self.range(lo, hi)).collect()
        }
    }

    fn close(got: &[f64], want: &[f64], what: &str) {
        assert_eq!(got.len(), want.len(), "{what}");
        for (i, (g, w)) in got.iter().zip(want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
                "{what}[{i}]: {g} vs {w}"
            );
        }
    }

    /// Every function of `a` and `b` at random states, inputs and directions.
    fn agree(a: &dyn Dynamics, b: &dyn Dynamics, rng: &mut Rng) {
        let layout = a.layout();
        assert_eq!(layout, b.layout());
        let (n, k, nc, nr) = (
            layout.n(),
            layout.k(),
            layout.channels.len(),
            layout.roots.len(),
        );
        let np = layout.parameters.len();
        assert_eq!(k, 1);
        let (mut za, mut zb) = (vec![0.0; k], vec![0.0; k]);
        a.initial_states(&mut za);
        b.initial_states(&mut zb);
        close(&za, &zb, "z₀");
        for _ in 0..20 {
            let base = BaseInput {
                a_x: rng.range(-100.0, 100.0),
                a_y: rng.range(-20.0, 20.0),
                rot: rng.range(-0.3, 0.3),
                omega: rng.range(-5.0, 5.0),
                alpha: rng.range(-100.0, 100.0),
                t: rng.range(0.0, 0.3),
            };
            let q = rng.values(n, -0.5, 0.8);
            let qd = rng.values(n, -10.0, 10.0);
            let z = rng.values(k, -0.5, 0.5);
            let qdd = rng.values(n, -100.0, 100.0);
            let (dq, dqd, dz) = (
                rng.values(n, -1.0, 1.0),
                rng.values(n, -5.0, 5.0),
                rng.values(k, -1.0, 1.0),
            );
            let dqdd = rng.values(n, -10.0, 10.0);
            let dp: Vec<f64> = a
                .parameters()
                .iter()
                .map(|p| p * rng.range(-1.0, 1.0))
                .collect();
            let direction = Direction {
                a_v: rng.range(-10.0, 10.0),
                base: BaseInput {
                    t: rng.range(-1.0, 1.0),
                    ..base
                },
                q: &dq,
                qd: &dqd,
                z: &dz,
                qdd: &dqdd,
                params: &dp,
            };
            let pair = |len: usize, f: &dyn Fn(&dyn Dynamics, &mut [f64])| {
                let (mut x, mut y) = (vec![0.0; len], vec![0.0; len]);
                f(a, &mut x);
                f(b, &mut y);
                (x, y)
            };
            let (x, y) = pair(n * n + n, &|d, out| {
                let (m, f) = out.split_at_mut(n * n);
                d.mass_and_force(&base, &q, &qd, &z, m, f)
            });
            close(&x, &y, "M, f");
            let (x, y) = pair(2 * n * n, &|d, out| {
                let (jq, jqd) = out.split_at_mut(n * n);
                d.jacobian(&base, &q, &qd, &z, &qdd, jq, jqd)
            });
            close(&x, &y, "jacobian");
            let (x, y) = pair(nc, &|d, out| d.channels(&base, &q, &qd, &z, &qdd, out));
            close(&x, &y, "channels");
            let (x, y) = pair(nr, &|d, out| d.roots(&base, &q, &qd, &z, out));
            close(&x, &y, "roots");
            let (x, y) = pair(1, &|d, out| out[0] = d.energy(&base, &q, &qd, &z));
            close(&x, &y, "energy");
            let (x, y) = pair(n + nc, &|d, out| {
                let (acc, channels) = out.split_at_mut(n);
                d.sample(&base, &q, &qd, &z, acc, channels).unwrap()
            });
            // the compiled sample's sines and cosines are the polynomial's, within ulps of libm's
            for (i, (g, w)) in x.iter().zip(&y).enumerate() {
                assert!(
                    (g - w).abs() <= 1e-9 * (1.0 + w.abs()),
                    "sample[{i}]: {g} vs {w}"
                );
            }
            let (x, y) = pair(n, &|d, out| {
                d.force_tangent(&base, &q, &qd, &z, &qdd, &direction, out)
            });
            close(&x, &y, "force tangent");
            let (x, y) = pair(nc, &|d, out| {
                d.channel_tangent(&base, &q, &qd, &z, &qdd, &direction, out)
            });
            close(&x, &y, "channel tangent");
            let (x, y) = pair(nr, &|d, out| {
                d.root_tangent(&base, &q, &qd, &z, &direction, out)
            });
            close(&x, &y, "root tangent");
            let (x, y) = pair(k, &|d, out| d.rates(&base, &q, &qd, &z, out));
            close(&x, &y, "rates");
            assert!(x[0] != 0.0);
            let (x, y) = pair(n * k + 2 * k * n + k * k, &|d, out| {
                let (fz, rest) = out.split_at_mut(n * k);
                let (rq, rest) = rest.split_at_mut(k * n);
                let (rqd, rz) = rest.split_at_mut(k * n);
                d.rate_jacobian(&base, &q, &qd, &z, fz, rq, rqd, rz)
            });
            close(&x, &y, "rate jacobian");
            let (x, y) = pair(k, &|d, out| {
                d.rate_tangent(&base, &q, &qd, &z, &direction, out)
            });
            close(&x, &y, "rate tangent");
            let (x, y) = pair(k, &|d, out| d.initial_state_tangent(&dp, out));
            close(&x, &y, "initial state tangent");
            assert!(x[0] != 0.0);
            let _ = np;
        }
    }

    #[test]
    fn compiled_functions_of_a_first_order_state_are_the_interpreters() {
        let model = model();
        let seat = interpreted(&model, false);
        let values = seat.parameters();
        assert_eq!(lagged::Equations::STATES, ["lag"]);
        let compiled = Compiled::<lagged::Equations>::new(&values);
        let mut rng = Rng(3);
        agree(&compiled, &seat, &mut rng);
        let driven = interpreted(&model, true);
        let compiled = Compiled::<lagged::t1::Equations>::new(&values);
        agree(&compiled, &driven, &mut rng);
    }

    /// The lagged default model prepared to run, interpreted or compiled.
    fn prepared(model: Model, compiled: bool) -> Prepared {
        let dynamics: Box<dyn Dynamics> = if compiled {
            let values = interpreted(&model, false).parameters();
            Box::new(Compiled::<lagged::Equations>::new(&values))
        } else {
            Box::new(interpreted(&model, false))
        };
        Prepared {
            model,
            dynamics,
            interpreted: !compiled,
        }
    }

    #[test]
    fn a_run_with_a_first_order_state_is_the_same_compiled_and_interpreted() {
        let options = SolverOptions::default();
        let run = |compiled: bool| {
            crate::simulate::simulate(&prepared(model(), compiled), &options).unwrap()
        };
        let (compiled, interpreted) = (run(true), run(false));
        let plain =
            crate::simulate::simulate(&Prepared::new(model(), true).unwrap(), &options).unwrap();
        let c = compiled
            .channels
            .iter()
            .position(|c| c.name == "phi_oc")
            .expect("the head's pivot angle");
        let largest = |columns: &[Vec<f64>]| columns[c].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut moved = 0.0f64;
        for (i, (a, b)) in compiled
            .columns
            .iter()
            .zip(&interpreted.columns)
            .enumerate()
        {
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-9);
            for (x, y) in a.iter().zip(b) {
                assert!(
                    (x - y).abs() <= 1e-6 * scale,
                    "{}: {x} vs {y}",
                    compiled.channels[i].name
                );
            }
        }
        for (x, y) in compiled.columns[c].iter().zip(&plain.columns[c]) {
            moved = moved.max((x - y).abs());
        }
        // the lag's torque changes the run
        assert!(moved > 1e-3 * largest(&plain.columns), "{moved}");
    }

    #[test]
    fn sensitivities_to_a_states_parameters_match_differences_of_whole_runs() {
        let options = SolverOptions {
            rtol: 1e-10,
            atol: 1e-12,
            ..SolverOptions::default()
        };
        let base_model = model();
        let first = &base_model.links[0].name;
        let pivot = &base_model.pivots[0].name;
        // the first link's initial angle enters the lag's rate and its initial value, the first
        // pivot's stiffness its torque
        for path in [
            format!("links.{first}.angle"),
            format!("pivots.{pivot}.spring.flexion"),
        ] {
            let value = base_model
                .parameters()
                .into_iter()
                .find(|p| p.path == path)
                .unwrap()
                .value;
            let parameter = crate::sensitivity::local::Parameter {
                path: path.clone(),
                value,
                unit: String::new(),
            };
            let at = |v: f64| {
                let mut m = model();
                m.set_parameter(&path, v).unwrap();
                prepared(m, true)
            };
            let centre = at(value);
            let simulation = crate::simulate::simulate(&centre, &options).unwrap();
            let derivatives = crate::sensitivity::local::channel_derivatives(
                &centre,
                &options,
                &simulation,
                &parameter,
            )
            .unwrap();
            let h = 1e-4 * value.abs();
            let (up, down) = (
                crate::simulate::simulate(&at(value + h), &options).unwrap(),
                crate::simulate::simulate(&at(value - h), &options).unwrap(),
            );
            let c = simulation
                .channels
                .iter()
                .position(|c| c.name == "phi_oc")
                .unwrap();
            let fd: Vec<f64> = (0..simulation.t.len())
                .map(|k| (up.columns[c][k] - down.columns[c][k]) / (2.0 * h))
                .collect();
            // relative to each value, or to a twentieth of the largest where it crosses zero
            let largest = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(largest > 0.0, "{path}");
            for (k, (d, fd)) in derivatives[c].iter().zip(&fd).enumerate() {
                assert!(
                    (d - fd).abs() <= 1e-3 * (fd.abs() + 0.05 * largest),
                    "{path}: dφ/dp at {}: {d} vs {fd}",
                    simulation.t[k]
                );
            }
        }
    }
}
