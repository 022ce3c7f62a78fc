//! The independent evaluation of the muscle-pendulum (`model-spec/models/muscle-pendulum.yaml`),
//! shared by `muscle_pendulum.rs` and `muscle_pendulum_run.rs`: the rod's angle θ from the
//! vertical (positive forward), its rate ω and the extensor's activation a, in plain f64 and
//! not through the product's expression graph, the DeGroote–Fregly curves coded from their
//! formulas (OpenSim 4.6's `DeGrooteFregly2016Muscle`, as `model-spec/README.md` gives them),
//! integrated by a fixed-step RK4.

// each test binary uses some of these
#![allow(dead_code)]

/// Gravity (m/s²).
pub const G: f64 = 9.81;
/// The rod: mass (kg), CG from the pivot (m), inertia about the CG (kg·m²).
pub const MASS: f64 = 4.0;
pub const CG: f64 = 0.10;
pub const INERTIA: f64 = 0.02;
/// The pivot: stiffness both ways (N·m/rad), damping (N·m·s/rad).
pub const STIFFNESS: f64 = 20.0;
pub const DAMPING: f64 = 0.1;
/// The muscle: origin on the seat, insertion up the rod (m).
pub const ORIGIN: (f64, f64) = (-0.05, 0.0);
pub const INSERTION: f64 = 0.15;
/// F_max (N), l_opt (m), l_ts (m), v_max (l_opt/s), e₀, a(0).
pub const MAX_FORCE: f64 = 200.0;
pub const OPTIMAL_LENGTH: f64 = 0.12;
pub const SLACK_LENGTH: f64 = 0.05;
pub const MAX_VELOCITY: f64 = 10.0;
pub const PASSIVE_STRAIN: f64 = 0.6;
pub const DEFAULT_ACTIVATION: f64 = 0.01;
/// τ_a, τ_d (s), the tanh's smoothing b.
pub const TAU_A: f64 = 0.015;
pub const TAU_D: f64 = 0.060;
pub const SMOOTHING: f64 = 0.1;

/// The active force–length curve's (b1, b2, b3, b4) per Gaussian-like term.
const B: [(f64, f64, f64, f64); 3] = [
    (
        0.8150671134243542,
        1.055033428970575,
        0.162384573599574,
        0.063303448465465,
    ),
    (
        0.433004984392647,
        0.716775413397760,
        -0.029947116970696,
        0.200356847296188,
    ),
    (0.1, 1.0, 0.353553390593274, 0.0),
];
/// The force–velocity curve's d1 … d4.
const D: [f64; 4] = [-0.3211346127989808, -8.149, -0.374, 0.8825327733249912];

/// f_L at the normalised fibre length, width scale 1.
pub fn active_force_length(l: f64) -> f64 {
    B.iter()
        .map(|&(b1, b2, b3, b4)| {
            let width = b3 + b4 * l;
            b1 * (-0.5 * (l - b2) * (l - b2) / (width * width)).exp()
        })
        .sum()
}

/// f_V at the normalised fibre velocity (negative shortening).
pub fn force_velocity(v: f64) -> f64 {
    let [d1, d2, d3, d4] = D;
    let u = d2 * v + d3;
    d1 * (u + (u * u + 1.0).sqrt()).ln() + d4
}

/// f_PE at the normalised fibre length: zero at 0.2, one at 1 + e₀.
pub fn passive_force_length(l: f64) -> f64 {
    let kpe = 4.0;
    let offset = (kpe * (0.2 - 1.0) / PASSIVE_STRAIN).exp();
    ((kpe * (l - 1.0) / PASSIVE_STRAIN).exp() - offset) / (kpe.exp() - offset)
}

/// The path's length and dl/dθ, by hand: l² = |P − O|² with P = 0.15·(sin θ, cos θ),
/// O = (−0.05, 0), so l² = 0.15² + 0.05² + 2·0.15·0.05·sin θ.
pub fn path(theta: f64) -> (f64, f64) {
    let (r, (ox, oy)) = (INSERTION, ORIGIN);
    let squared = r * r + ox * ox + oy * oy - 2.0 * r * (ox * theta.sin() + oy * theta.cos());
    let length = squared.sqrt();
    let rate = -r * (ox * theta.cos() - oy * theta.sin()) / length;
    (length, rate)
}

/// The tendon force along the path (N) at angle θ, rate ω and activation a.
pub fn muscle_force(theta: f64, omega: f64, a: f64) -> f64 {
    let (length, dl) = path(theta);
    let fibre = (length - SLACK_LENGTH) / OPTIMAL_LENGTH;
    let velocity = dl * omega / (MAX_VELOCITY * OPTIMAL_LENGTH);
    MAX_FORCE
        * (a * active_force_length(fibre) * force_velocity(velocity) + passive_force_length(fibre))
}

/// ȧ at excitation e and activation a (OpenSim's activation dynamics).
pub fn activation_rate(e: f64, a: f64) -> f64 {
    let f = 0.5 * (SMOOTHING * (e - a)).tanh();
    let z = 0.5 + 1.5 * a;
    ((f + 0.5) / (TAU_A * z) + (0.5 - f) * z / TAU_D) * (e - a)
}

/// The excitation: 0.01 until 20 ms, linear to 1 at 30 ms, 1 after.
pub fn excitation(t: f64) -> f64 {
    if t <= 0.02 {
        0.01
    } else if t >= 0.03 {
        1.0
    } else {
        0.01 + 0.99 * (t - 0.02) / 0.01
    }
}

/// The rod's angular acceleration: gravity tips it, the spring and damper hold it, the
/// muscle's tension times its moment arm −dl/dθ pulls it back.
pub fn acceleration(theta: f64, omega: f64, force: f64) -> f64 {
    let (_, dl) = path(theta);
    let about_pivot = INERTIA + MASS * CG * CG;
    (MASS * G * CG * theta.sin() - STIFFNESS * theta - DAMPING * omega - force * dl) / about_pivot
}

/// The state (θ, ω, a).
pub type State = [f64; 3];

/// The right-hand side; `muscle` false leaves the spring-damper alone.
pub fn rhs(t: f64, y: State, muscle: bool) -> State {
    let [theta, omega, a] = y;
    let force = if muscle {
        muscle_force(theta, omega, a)
    } else {
        0.0
    };
    [
        omega,
        acceleration(theta, omega, force),
        activation_rate(excitation(t), a),
    ]
}

/// Fixed-step RK4 from `y` over `steps` steps of `h`, the state after each step. The
/// excitation's kinks (20 ms, 30 ms) fall on steps for every h used here.
pub fn rk4(mut y: State, h: f64, steps: usize, muscle: bool) -> Vec<State> {
    let mut out = Vec::with_capacity(steps);
    let axpy = |y: State, k: State, s: f64| [y[0] + s * k[0], y[1] + s * k[1], y[2] + s * k[2]];
    for step in 0..steps {
        let t = step as f64 * h;
        let k1 = rhs(t, y, muscle);
        let k2 = rhs(t + h / 2.0, axpy(y, k1, h / 2.0), muscle);
        let k3 = rhs(t + h / 2.0, axpy(y, k2, h / 2.0), muscle);
        let k4 = rhs(t + h, axpy(y, k3, h), muscle);
        for i in 0..3 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        out.push(y);
    }
    out
}

/// The muscle-pendulum's run from rest, upright, over `duration` at step `h`.
pub fn run(h: f64, duration: f64) -> Vec<State> {
    let steps = (duration / h).round() as usize;
    rk4([0.0, 0.0, DEFAULT_ACTIVATION], h, steps, true)
}
