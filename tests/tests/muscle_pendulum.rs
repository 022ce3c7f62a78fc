//! The muscle-pendulum (`model-spec/models/muscle-pendulum.yaml`) against an independent
//! evaluation written here, in plain f64 and not through the product's expression graph: the
//! scalar ODE of the one-link system, the DeGroote–Fregly curves coded from their formulas
//! (OpenSim 4.6's `DeGrooteFregly2016Muscle`, as `model-spec/README.md` gives them), integrated
//! by a fixed-step RK4 whose own convergence is shown by halving its step.

#[path = "muscle_pendulum/oracle.rs"]
mod oracle;

/// OpenSim's curves pass through their key points (the header's: f_L(1) = 1, f_V through
/// (−1, 0) and (0, 1), f_PE zero at 0.2 and one at 1 + e₀), as coded here.
#[test]
fn the_curves_pass_through_their_key_points() {
    use oracle::*;
    assert!((active_force_length(1.0) - 1.0).abs() < 1e-12);
    assert!((force_velocity(0.0) - 1.0).abs() < 1e-12);
    assert!(force_velocity(-1.0).abs() < 1e-12);
    assert!(passive_force_length(0.2).abs() < 1e-15);
    assert!((passive_force_length(1.6) - 1.0).abs() < 1e-12);
    // the rigid tendon's fibre at the upright posture: l = √0.025, l̃ = (l − 0.05)/0.12 ≈ 0.90
    let (length, _) = path(0.0);
    assert!((length - 0.025f64.sqrt()).abs() < 1e-15);
    // dl/dθ by hand against a central difference
    for theta in [-0.6, -0.2, 0.0, 0.3] {
        let h = 1e-6;
        let fd = (path(theta + h).0 - path(theta - h).0) / (2.0 * h);
        assert!((path(theta).1 - fd).abs() < 1e-9, "{theta}");
    }
}

/// The oracle's RK4 converges at fourth order: halving the step divides the difference of
/// successive runs by about 16, and at 10 µs it is well within 1e-9 rad.
#[test]
fn the_oracle_converges_when_its_step_is_halved() {
    let at = |h: f64| {
        let run = oracle::run(h, 0.3);
        let k = (0.2 / h).round() as usize - 1;
        (run[k][0], run.last().unwrap()[0])
    };
    let (a, b, c) = (at(1e-4), at(5e-5), at(2.5e-5));
    for (first, second, what) in [
        ((a.0 - b.0).abs(), (b.0 - c.0).abs(), "200 ms"),
        ((a.1 - b.1).abs(), (b.1 - c.1).abs(), "300 ms"),
    ] {
        let ratio = first / second;
        assert!((12.0..20.0).contains(&ratio), "{what}: ratio {ratio}");
    }
    let (fine, finer) = (at(1e-5), at(5e-6));
    assert!((fine.0 - finer.0).abs() < 1e-9, "{fine:?} {finer:?}");
}

/// The figure: the rod extends by about 30° within 200 ms. The oracle gives −30.4° at
/// 200 ms, the most −31.4° at 230 ms, activation 0.998 at 200 ms (printed; the bounds are the
/// issue's "about", not fitted to the oracle).
#[test]
fn the_rod_extends_by_about_30_degrees_within_200_ms() {
    let h = 1e-5;
    let run = oracle::run(h, 0.3);
    let at = |t: f64| run[(t / h).round() as usize - 1];
    let theta_200 = at(0.2)[0].to_degrees();
    let (most, when) = run
        .iter()
        .enumerate()
        .map(|(k, y)| (y[0].to_degrees(), (k + 1) as f64 * h))
        .fold((0.0, 0.0), |m, x| if x.0 < m.0 { x } else { m });
    eprintln!(
        "oracle: θ(200 ms) = {theta_200:.3}°, most extended {most:.3}° at {:.1} ms, a(200 ms) = {:.4}",
        when * 1e3,
        at(0.2)[2]
    );
    assert!((-35.0..-25.0).contains(&theta_200), "{theta_200}");
    assert!((-35.0..-25.0).contains(&most), "{most}");
    // before the excitation rises, the activation holds at 0.01 and the rod barely moves
    assert!((at(0.02)[2] - 0.01).abs() < 1e-12);
    assert!(at(0.02)[0].to_degrees().abs() < 0.1);
}

/// With the muscle left out the spring-damper loses exactly its damping's work: the energy
/// ½Jω² + m·g·c·cos θ + ½kθ² plus ∫c·ω² dt stays at its start, from a push.
#[test]
fn the_passive_spring_damper_keeps_its_energy() {
    use oracle::*;
    let energy = |y: oracle::State| {
        let about_pivot = INERTIA + MASS * CG * CG;
        0.5 * about_pivot * y[1] * y[1] + MASS * G * CG * y[0].cos() + 0.5 * STIFFNESS * y[0] * y[0]
    };
    let h = 1e-5;
    let start = [0.0, 3.0, 0.0];
    let run = rk4(start, h, 30_000, false);
    let mut dissipated = 0.0;
    let mut previous = start;
    let mut worst = 0.0f64;
    for y in &run {
        // the trapezoid rule on c·ω², accurate to h² = 1e-10
        dissipated += 0.5 * h * DAMPING * (previous[1].powi(2) + y[1].powi(2));
        previous = *y;
        worst = worst.max((energy(*y) + dissipated - energy(start)).abs());
    }
    assert!(dissipated > 0.01, "the damper did work: {dissipated}");
    assert!(worst < 1e-8, "energy drifts by {worst} J");
}

/// The reflex delay is a first-order lag: integrated here against a sinusoid, its gain and
/// phase are 1/√(1 + (ωτ)²) and −atan(ωτ), and its error against a true delay is the
/// README's table, |1/(1 + iωτ) − e^(−iωτ)| per unit input.
#[test]
fn a_reflex_lag_against_a_true_delay() {
    let tau = 0.02;
    let table = [
        (1.0, 0.992, 0.008),
        (2.0, 0.970, 0.031),
        (5.0, 0.847, 0.165),
        (10.0, 0.623, 0.471),
        (20.0, 0.370, 0.977),
    ];
    for (hz, gain, error) in table {
        let omega = 2.0 * std::f64::consts::PI * hz;
        // RK4 on ẋ_d = (sin ωt − x_d)/τ from rest, five time constants past the transient
        let h = 1e-5;
        let rate = |t: f64, x: f64| ((omega * t).sin() - x) / tau;
        let mut x = 0.0;
        let settle = 10.0 * tau + 2.0 / hz;
        let steps = (settle / h) as usize;
        let (mut worst_lag, mut worst_delay, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        let wt = omega * tau;
        let (g, phase) = (1.0 / (1.0 + wt * wt).sqrt(), -wt.atan());
        for k in 0..steps {
            let t = k as f64 * h;
            let k1 = rate(t, x);
            let k2 = rate(t + h / 2.0, x + h / 2.0 * k1);
            let k3 = rate(t + h / 2.0, x + h / 2.0 * k2);
            let k4 = rate(t + h, x + h * k3);
            x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            let t = t + h;
            if t > 10.0 * tau {
                worst_lag = worst_lag.max((x - g * (omega * t + phase).sin()).abs());
                worst_delay = worst_delay.max((x - (omega * (t - tau)).sin()).abs());
                peak = peak.max(x.abs());
            }
        }
        // the lag is the closed form (within its transient's e^−10), the table's gain and error
        assert!(worst_lag < 1e-4, "{hz} Hz: {worst_lag}");
        assert!((peak - gain).abs() < 2e-3, "{hz} Hz: gain {peak} vs {gain}");
        assert!(
            (worst_delay - error).abs() < 2e-3,
            "{hz} Hz: {worst_delay} vs {error}"
        );
    }
}

/// The muscle-pendulum as the language reads it.
fn pendulum() -> whiplash_spec::Model {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../model-spec/models/muscle-pendulum.yaml");
    whiplash_spec::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The derived equations of a one-link model through the tape: at (t, θ, ω, α, a, parameters)
/// the mass, the force, ȧ, a(0) and the named channels.
struct Derived {
    equations: whiplash_codegen::Equations,
    tape: whiplash_codegen::tape::Tape,
    channels: Vec<String>,
}

impl Derived {
    fn new(model: &whiplash_spec::Model, channels: &[&str]) -> Derived {
        let equations = whiplash_codegen::derive(model);
        assert_eq!(equations.n, 1);
        let names: Vec<&str> = equations.states.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["activation_extensor"]);
        let mut inputs = vec![
            equations.time.expect("the excitation table reads time"),
            equations.q[0],
            equations.qd[0],
            equations.qdd[0],
            equations.states[0].var,
            equations.pulse,
        ];
        inputs.extend(equations.params.iter().map(|p| p.id));
        let mut outputs = vec![
            equations.mass[0],
            equations.force[0],
            equations.states[0].rate,
            equations.states[0].initial,
            equations.energy,
        ];
        for name in channels {
            let channel = equations
                .channels
                .iter()
                .find(|c| c.name == *name)
                .unwrap_or_else(|| panic!("no channel {name}"));
            outputs.push(channel.expr);
        }
        let tape = whiplash_codegen::tape::Tape::new(&equations.graph, &inputs, &outputs).unwrap();
        Derived {
            equations,
            tape,
            channels: channels.iter().map(|c| c.to_string()).collect(),
        }
    }

    /// `(mass, force, ȧ, a(0), energy, channels…)` at the state, with `set` parameters changed.
    fn eval(&self, t: f64, y: oracle::State, alpha: f64, set: &[(&str, f64)]) -> Vec<f64> {
        let mut inputs = vec![t, y[0], y[1], alpha, y[2], 0.0];
        for p in &self.equations.params {
            let value = set
                .iter()
                .find(|(path, _)| *path == p.path)
                .map_or(p.value, |s| s.1);
            inputs.push(value);
        }
        let mut scratch = Vec::new();
        let mut outputs = vec![0.0; 5 + self.channels.len()];
        self.tape.eval(&inputs, &mut scratch, &mut outputs);
        outputs
    }
}

/// A small deterministic generator, so failures reproduce.
struct Lcg(u64);

impl Lcg {
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The derived equations (through the tape, not the oracle's code) equal the oracle's at random
/// states: the generalised force with the muscle's exact moment arm, ȧ from the tabulated
/// excitation, the channels, and a(0).
#[test]
fn the_derived_equations_are_the_oracles_at_random_states() {
    let model = pendulum();
    let channels = [
        "muscle_force_extensor",
        "activation_extensor",
        "excitation_extensor",
        "muscle_length_extensor",
        "theta_rod",
        "force_base_x",
        "force_base_y",
    ];
    let derived = Derived::new(&model, &channels);
    let about_pivot = oracle::INERTIA + oracle::MASS * oracle::CG * oracle::CG;
    let mut rng = Lcg(27);
    for _ in 0..200 {
        let t = rng.range(0.0, 0.3);
        let y = [
            rng.range(-0.8, 0.5),
            rng.range(-8.0, 8.0),
            rng.range(0.0, 1.0),
        ];
        let force = oracle::muscle_force(y[0], y[1], y[2]);
        let alpha = oracle::acceleration(y[0], y[1], force);
        let out = derived.eval(t, y, alpha, &[]);
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                "{what} at t = {t}, y = {y:?}: {a} vs {b}"
            );
        };
        close(out[0], about_pivot, "mass");
        close(
            out[1],
            about_pivot * oracle::acceleration(y[0], y[1], force),
            "force",
        );
        close(
            out[2],
            oracle::activation_rate(oracle::excitation(t), y[2]),
            "activation rate",
        );
        close(out[3], oracle::DEFAULT_ACTIVATION, "initial activation");
        close(out[5], force, "muscle force");
        close(out[6], y[2], "activation");
        close(out[7], oracle::excitation(t), "excitation");
        close(out[8], oracle::path(y[0]).0, "muscle length");
        close(out[9], y[0].to_degrees(), "theta");
        // the pivot's reaction: the rod's m·a_CG + m·g·ŷ less the tension pulling its
        // insertion towards the origin
        let (s, c) = y[0].sin_cos();
        let (w2, cg, m) = (y[1] * y[1], oracle::CG, oracle::MASS);
        let (length, _) = oracle::path(y[0]);
        let towards = (
            oracle::ORIGIN.0 - oracle::INSERTION * s,
            oracle::ORIGIN.1 - oracle::INSERTION * c,
        );
        let pull = (force * towards.0 / length, force * towards.1 / length);
        let fx = m * cg * (alpha * c - w2 * s) - pull.0;
        let fy = m * cg * (-alpha * s - w2 * c) + m * oracle::G - pull.1;
        let near = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-10 * (1.0 + b.abs()),
                "{what}: {a} vs {b}"
            );
        };
        near(out[10], fx, "force_base_x");
        near(out[11], fy, "force_base_y");
    }
}

/// `muscles.active` = 0 is a passive subject: a(0) = 0, the excitation zero, ȧ = 0 at a = 0,
/// and the passive fibre force kept (the oracle's at zero activation).
#[test]
fn a_passive_subject_keeps_only_the_passive_fibre_force() {
    let model = pendulum();
    let derived = Derived::new(&model, &["excitation_extensor", "muscle_force_extensor"]);
    let passive = [("muscles.active", 0.0)];
    let mut rng = Lcg(5);
    for _ in 0..50 {
        let t = rng.range(0.0, 0.3);
        let y = [rng.range(-0.8, 0.5), rng.range(-8.0, 8.0), 0.0];
        let out = derived.eval(t, y, 0.0, &passive);
        assert_eq!(out[2], 0.0, "ȧ");
        assert_eq!(out[3], 0.0, "a(0)");
        assert_eq!(out[5], 0.0, "excitation");
        let force = oracle::muscle_force(y[0], y[1], 0.0);
        assert!(
            (out[6] - force).abs() <= 1e-12 * force.abs(),
            "{} vs {force}",
            out[6]
        );
        assert!(force > 0.0, "the fibre at l̃ ≈ 0.9 pulls passively: {force}");
    }
}

/// The derived energy holds the passive fibre's potential: with zero activation and no fibre
/// damping, d(energy)/dt along the motion is the pivot damper's loss −c·ω² alone (the
/// muscle's passive force is conservative), by a central difference along the trajectory.
#[test]
fn the_passive_fibre_is_conservative_in_the_derived_energy() {
    let model = pendulum();
    let derived = Derived::new(&model, &[]);
    let mut rng = Lcg(11);
    for _ in 0..50 {
        let y = [rng.range(-0.6, 0.4), rng.range(-5.0, 5.0), 0.0];
        let at = |y: oracle::State| {
            let force = oracle::muscle_force(y[0], y[1], 0.0);
            let alpha = oracle::acceleration(y[0], y[1], force);
            (derived.eval(0.1, y, alpha, &[])[4], alpha)
        };
        let (_, alpha) = at(y);
        let h = 1e-6;
        let ahead = [y[0] + h * y[1], y[1] + h * alpha, 0.0];
        let behind = [y[0] - h * y[1], y[1] - h * alpha, 0.0];
        let rate = (at(ahead).0 - at(behind).0) / (2.0 * h);
        let loss = -oracle::DAMPING * y[1] * y[1];
        assert!(
            (rate - loss).abs() < 1e-5 * (1.0 + loss.abs()),
            "{rate} vs {loss}"
        );
    }
}

/// `whiplash eom`'s text names the activation state and prints its rate and initial value,
/// and the muscle's channels.
#[test]
fn the_equations_text_prints_the_activation_state() {
    let text = whiplash_codegen::equations(&pendulum());
    for line in [
        "and 1 first-order states: activation_extensor; t: the time (s)",
        "first-order states (muscle activations, reflex lags), their rates and initial values:",
        "d/dt activation_extensor = ",
        "activation_extensor(0) = ",
        "muscle_force_extensor [N] = ",
        "activation_extensor [1] = ",
        "root excitation_extensor_1 = ",
    ] {
        assert!(text.contains(line), "no `{line}` in\n{text}");
    }
}

/// The derived Jacobian parts ∂f/∂q and ∂f/∂q̇, with the muscle's terms, against central
/// differences of the derived force at random states (the blocks in the activation are the
/// runtime's, with the first-order states).
#[test]
fn the_force_jacobian_matches_central_differences() {
    let model = pendulum();
    let equations = whiplash_codegen::derive(&model);
    let mut inputs = vec![
        equations.time.unwrap(),
        equations.q[0],
        equations.qd[0],
        equations.qdd[0],
        equations.states[0].var,
        equations.pulse,
    ];
    inputs.extend(equations.params.iter().map(|p| p.id));
    let outputs = [equations.force[0], equations.jac_q[0], equations.jac_qd[0]];
    let tape = whiplash_codegen::tape::Tape::new(&equations.graph, &inputs, &outputs).unwrap();
    let eval = |t: f64, y: oracle::State| {
        let mut values = vec![t, y[0], y[1], 0.0, y[2], 0.0];
        values.extend(equations.params.iter().map(|p| p.value));
        let mut out = [0.0; 3];
        tape.eval(&values, &mut Vec::new(), &mut out);
        out
    };
    let mut rng = Lcg(3);
    for _ in 0..100 {
        let t = rng.range(0.0, 0.3);
        let y = [
            rng.range(-0.8, 0.5),
            rng.range(-8.0, 8.0),
            rng.range(0.0, 1.0),
        ];
        let [_, d_theta, d_omega] = eval(t, y);
        let h = 1e-6;
        let fd = |i: usize| {
            let (mut up, mut down) = (y, y);
            up[i] += h;
            down[i] -= h;
            (eval(t, up)[0] - eval(t, down)[0]) / (2.0 * h)
        };
        for (exact, fd, what) in [(d_theta, fd(0), "∂f/∂θ"), (d_omega, fd(1), "∂f/∂ω")] {
            assert!(
                (exact - fd).abs() <= 1e-6 * (1.0 + fd.abs()),
                "{what} at {y:?}: {exact} vs {fd}"
            );
        }
    }
}
