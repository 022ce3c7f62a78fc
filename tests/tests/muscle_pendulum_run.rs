//! The muscle-pendulum run end to end by the product (its equations, interpreted and
//! compiled; its solver) against the independent evaluation of
//! `muscle_pendulum/oracle.rs`, integrated by its own fixed-step RK4; the runtime integrates
//! the activation as a first-order state of y = (q, q̇, z).

#[path = "muscle_pendulum/oracle.rs"]
mod oracle;

use whiplash::equations::Prepared;
use whiplash::simulate;
use whiplash::solve::SolverOptions;

/// The muscle-pendulum as the language reads it.
fn pendulum() -> whiplash_spec::Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../model-spec/models/muscle-pendulum.yaml");
    whiplash_spec::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The product's run at a tight tolerance equals the oracle's at every output sample: the rod's
/// angle, the activation and the muscle's force, interpreted and compiled.
#[test]
fn the_muscle_pendulum_equals_its_independent_evaluation() {
    let h = 1e-5;
    let reference = oracle::run(h, 0.3);
    let tight = SolverOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..SolverOptions::default()
    };
    for prefer_compiled in [false, true] {
        let prepared = Prepared::new(pendulum(), prefer_compiled).unwrap();
        assert_eq!(prepared.interpreted, !prefer_compiled, "compiled in");
        let run = simulate::simulate(&prepared, &tight).unwrap();
        let column = |name: &str| {
            run.column(name)
                .unwrap_or_else(|| panic!("no channel {name}"))
        };
        let (theta, activation, force) = (
            column("theta_rod"),
            column("activation_extensor"),
            column("muscle_force_extensor"),
        );
        assert_eq!(run.t.len(), 3001, "300 ms at 10 kHz");
        let mut worst = 0.0f64;
        for (k, &t) in run.t.iter().enumerate() {
            let y = match k {
                0 => [0.0, 0.0, oracle::DEFAULT_ACTIVATION],
                _ => reference[(t / h).round() as usize - 1],
            };
            let expected_force = oracle::muscle_force(y[0], y[1], y[2]);
            assert!(
                (theta[k] - y[0].to_degrees()).abs() < 1e-5,
                "θ at {t} s: {} vs {}",
                theta[k],
                y[0].to_degrees()
            );
            assert!(
                (activation[k] - y[2]).abs() < 1e-7,
                "a at {t} s: {} vs {}",
                activation[k],
                y[2]
            );
            assert!(
                (force[k] - expected_force).abs() < 1e-6 * (1.0 + expected_force.abs()),
                "F at {t} s: {} vs {expected_force}",
                force[k]
            );
            worst = worst.max((theta[k] - y[0].to_degrees()).abs());
        }
        // the figure, from the product's run
        let at_200 = theta[2000];
        assert!((-35.0..-25.0).contains(&at_200), "θ(200 ms) = {at_200}°");
        eprintln!(
            "muscle-pendulum ({}): θ(200 ms) = {at_200:.4}°, worst |Δθ| {worst:e}°",
            if prepared.interpreted {
                "interpreted"
            } else {
                "compiled"
            }
        );
    }
}

/// The exact sensitivities of the rod's angle and the activation to the muscle's
/// `max_isometric_force` and `optimal_fiber_length` (forward sensitivities through the
/// activation state, s_z with s and ṡ) against central differences of whole runs.
#[test]
fn the_muscle_pendulums_sensitivities_match_differences_of_whole_runs() {
    let options = SolverOptions {
        rtol: 1e-10,
        atol: 1e-12,
        ..SolverOptions::default()
    };
    for path in [
        "muscles.extensor.max_isometric_force",
        "muscles.extensor.optimal_fiber_length",
    ] {
        let model = pendulum();
        let value = model
            .parameters()
            .into_iter()
            .find(|p| p.path == path)
            .unwrap_or_else(|| panic!("no parameter {path}"))
            .value;
        let at = |v: f64| {
            let mut m = pendulum();
            m.set_parameter(path, v).unwrap();
            Prepared::new(m, true).unwrap()
        };
        let centre = at(value);
        let run = simulate::simulate(&centre, &options).unwrap();
        let parameter = whiplash::sensitivity::local::Parameter {
            path: path.to_string(),
            value,
            unit: String::new(),
        };
        let derivatives =
            whiplash::sensitivity::local::channel_derivatives(&centre, &options, &run, &parameter)
                .unwrap();
        let h = 1e-4 * value;
        let (up, down) = (
            simulate::simulate(&at(value + h), &options).unwrap(),
            simulate::simulate(&at(value - h), &options).unwrap(),
        );
        for name in ["theta_rod", "muscle_force_extensor"] {
            let c = run.channels.iter().position(|c| c.name == name).unwrap();
            let fd: Vec<f64> = (0..run.t.len())
                .map(|k| (up.columns[c][k] - down.columns[c][k]) / (2.0 * h))
                .collect();
            let largest = fd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            assert!(largest > 0.0, "d {name} / d {path} is not zero");
            for (k, (d, fd)) in derivatives[c].iter().zip(&fd).enumerate() {
                assert!(
                    (d - fd).abs() <= 1e-3 * (fd.abs() + 0.05 * largest),
                    "d {name} / d {path} at {} s: {d} vs {fd}",
                    run.t[k]
                );
            }
        }
    }
}

/// With the muscle passive (`muscles.active` 0: the activation 0 throughout) and no damping,
/// the swinging rod keeps its total energy, kinetic + gravity + spring + the passive fibre's
/// potential, compiled and interpreted; the muscle's passive force does work on it (the fibre
/// is stretched past its optimal length as the rod flexes), so the test also holds that
/// potential to its force.
#[test]
fn the_passive_muscle_pendulum_keeps_its_energy_without_damping() {
    use whiplash::equations::dynamics::BaseInput;
    for prefer_compiled in [true, false] {
        let mut model = pendulum();
        model.set_parameter("muscles.active", 0.0).unwrap();
        model.set_parameter("pivots.base.damping", 0.0).unwrap();
        let prepared = Prepared::new(model, prefer_compiled).unwrap();
        assert_eq!(prepared.interpreted, !prefer_compiled);
        let d = &*prepared.dynamics;
        assert_eq!(d.layout().k(), 1);
        let mut z0 = [f64::NAN];
        d.initial_states(&mut z0);
        assert_eq!(z0, [0.0], "a passive muscle starts inactive");
        // swing forward (flexion stretches the extensor) and back
        let y0 = [0.0, 10.0, z0[0]];
        let t: Vec<f64> = (0..=300).map(|k| k as f64 * 1e-3).collect();
        let options = SolverOptions {
            rtol: 1e-11,
            atol: 1e-13,
            ..SolverOptions::default()
        };
        let rest = |t: f64| BaseInput {
            t,
            ..BaseInput::default()
        };
        let trajectory = whiplash::solve::integrate(d, &rest, &[], &y0, &t, &options).unwrap();
        let energy = |k: usize| {
            let y = trajectory.sample(k);
            d.energy(&rest(t[k]), &y[..1], &y[1..2], &y[2..])
        };
        let e0 = energy(0);
        let (mut swing, mut stretched) = (0.0f64, 0.0f64);
        for (k, tk) in t.iter().enumerate() {
            let drift = (energy(k) - e0).abs();
            assert!(
                drift < 1e-7 * e0.abs().max(1.0),
                "energy drifts {drift} J at {tk} s"
            );
            let y = trajectory.sample(k);
            assert_eq!(y[2], 0.0, "the activation stays 0");
            swing = swing.max(y[0].abs());
            stretched = stretched.max(oracle::muscle_force(y[0], y[1], 0.0));
        }
        assert!(swing > 0.3, "the rod barely moved ({swing} rad)");
        // the passive fibre pulls with some force: its potential is in the balance
        assert!(
            stretched > 5.0,
            "the passive fibre hardly pulls ({stretched} N)"
        );
    }
}
