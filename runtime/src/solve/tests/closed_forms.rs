//! Every method against closed forms: a linear oscillator and its sensitivities, a double
//! pendulum's energy, a bilinear spring's switch times.

use super::*;

/// I·q̈ = −k·q − c·q̇ + b·a_v: a linear torsional spring-damper.
pub(super) struct Linear {
    pub(super) layout: Layout,
    /// Equilibrium angle (rad).
    pub(super) q_eq: f64,
    pub(super) inertia: f64,
    pub(super) k: f64,
    pub(super) c: f64,
    pub(super) b: f64,
}

impl Linear {
    pub(super) fn new() -> Self {
        Self {
            layout: Layout {
                parameters: ["inertia", "stiffness", "damping"]
                    .map(String::from)
                    .to_vec(),
                ..layout("linear", 1, &[])
            },
            q_eq: 0.0,
            inertia: 0.01,
            k: 1.0e4,
            c: 1.0,
            b: 0.0,
        }
    }

    /// Closed-form q(t) for q(0) = q0, q̇(0) = 0, no forcing.
    fn exact(&self, q0: f64, t: f64) -> f64 {
        let wn = (self.k / self.inertia).sqrt();
        let zeta = self.c / (2.0 * (self.k * self.inertia).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        (-zeta * wn * t).exp() * (q0 * (wd * t).cos() + zeta * wn * q0 / wd * (wd * t).sin())
    }
}

impl Dynamics for Linear {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        _z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        mass[0] = self.inertia;
        force[0] = -self.k * (q[0] - self.q_eq) - self.c * qd[0] + self.b * base.a_x;
    }
    fn jacobian(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        jq[0] = -self.k;
        jqd[0] = -self.c;
    }
    fn channels(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        _out: &mut [f64],
    ) {
    }
    no_samples!();
    fn roots(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _z: &[f64], _out: &mut [f64]) {}
    fn energy(&self, _base: &BaseInput, q: &[f64], qd: &[f64], _z: &[f64]) -> f64 {
        0.5 * self.inertia * qd[0] * qd[0] + 0.5 * self.k * q[0] * q[0]
    }
    fn parameters(&self) -> Vec<f64> {
        vec![self.inertia, self.k, self.c]
    }
    fn force_tangent(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        _z: &[f64],
        qdd: &[f64],
        d: &Direction<'_>,
        out: &mut [f64],
    ) {
        // R = −k·(q − q_eq) − c·q̇ + b·a_v − I·q̈ with p = (I, k, c)
        let (di, dk, dc) = (d.params[0], d.params[1], d.params[2]);
        out[0] = -dk * (q[0] - self.q_eq) - self.k * d.q[0] - dc * qd[0] - self.c * d.qd[0]
            + self.b * d.a_v
            - di * qdd[0];
        let _ = base;
    }
    fn channel_tangent(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        _d: &Direction<'_>,
        _out: &mut [f64],
    ) {
    }
    fn root_tangent(
        &self,
        _base: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _d: &Direction<'_>,
        _out: &mut [f64],
    ) {
    }
}

/// The textbook double pendulum (absolute angles from the downward vertical), with optional
/// joint damping and a horizontal base acceleration a_v.
pub(super) struct DoublePendulum {
    layout: Layout,
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    g: f64,
    c: f64,
}

impl DoublePendulum {
    pub(super) fn new(c: f64) -> Self {
        Self {
            layout: layout("double", 2, &[]),
            m1: 1.0,
            m2: 0.7,
            l1: 0.4,
            l2: 0.3,
            g: 9.81,
            c,
        }
    }
}

impl Dynamics for DoublePendulum {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        _z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        let Self {
            m1,
            m2,
            l1,
            l2,
            g,
            c,
            ..
        } = *self;
        let (s, co) = (q[0] - q[1]).sin_cos();
        mass[0] = (m1 + m2) * l1 * l1;
        mass[1] = m2 * l1 * l2 * co;
        mass[2] = mass[1];
        mass[3] = m2 * l2 * l2;
        force[0] = -m2 * l1 * l2 * qd[1] * qd[1] * s
            - (m1 + m2) * g * l1 * q[0].sin()
            - (m1 + m2) * l1 * base.a_x * q[0].cos()
            - c * qd[0];
        force[1] = m2 * l1 * l2 * qd[0] * qd[0] * s
            - m2 * g * l2 * q[1].sin()
            - m2 * l2 * base.a_x * q[1].cos()
            - c * qd[1];
    }
    fn jacobian(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        _z: &[f64],
        qdd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        let Self {
            m1,
            m2,
            l1,
            l2,
            g,
            c,
            ..
        } = *self;
        let (s, co) = (q[0] - q[1]).sin_cos();
        let p = m2 * l1 * l2;
        jq[0] = -p * qd[1] * qd[1] * co - (m1 + m2) * g * l1 * q[0].cos()
            + (m1 + m2) * l1 * base.a_x * q[0].sin()
            + p * s * qdd[1];
        jq[1] = p * qd[1] * qd[1] * co - p * s * qdd[1];
        jq[2] = p * qd[0] * qd[0] * co + p * s * qdd[0];
        jq[3] = -p * qd[0] * qd[0] * co - m2 * g * l2 * q[1].cos()
            + m2 * l2 * base.a_x * q[1].sin()
            - p * s * qdd[0];
        jqd[0] = -c;
        jqd[1] = -2.0 * p * qd[1] * s;
        jqd[2] = 2.0 * p * qd[0] * s;
        jqd[3] = -c;
    }
    fn channels(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        _out: &mut [f64],
    ) {
    }
    no_samples!();
    fn roots(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _z: &[f64], _out: &mut [f64]) {}
    fn energy(&self, _base: &BaseInput, q: &[f64], qd: &[f64], _z: &[f64]) -> f64 {
        let Self {
            m1, m2, l1, l2, g, ..
        } = *self;
        let kinetic = 0.5 * (m1 + m2) * l1 * l1 * qd[0] * qd[0]
            + 0.5 * m2 * l2 * l2 * qd[1] * qd[1]
            + m2 * l1 * l2 * qd[0] * qd[1] * (q[0] - q[1]).cos();
        let potential = (m1 + m2) * g * l1 * (1.0 - q[0].cos()) + m2 * g * l2 * (1.0 - q[1].cos());
        kinetic + potential
    }
    fn parameters(&self) -> Vec<f64> {
        vec![self.m1, self.m2, self.l1, self.l2]
    }
    no_tangents!();
}

/// I·q̈ = −k(q)·q with k = k_pos for q > 0 and k_neg for q < 0; root function q.
struct Bilinear {
    layout: Layout,
    inertia: f64,
    k_pos: f64,
    k_neg: f64,
}

impl Bilinear {
    fn new() -> Self {
        Self {
            layout: layout("bilinear", 1, &["switch"]),
            inertia: 0.02,
            k_pos: 50.0,
            k_neg: 800.0,
        }
    }
    fn k(&self, q: f64) -> f64 {
        if q > 0.0 { self.k_pos } else { self.k_neg }
    }
}

impl Dynamics for Bilinear {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(
        &self,
        _a: &BaseInput,
        q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        mass[0] = self.inertia;
        force[0] = -self.k(q[0]) * q[0];
    }
    fn jacobian(
        &self,
        _a: &BaseInput,
        q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        jq[0] = -self.k(q[0]);
        jqd[0] = 0.0;
    }
    fn channels(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        _qdd: &[f64],
        _out: &mut [f64],
    ) {
    }
    no_samples!();
    fn roots(&self, _base: &BaseInput, q: &[f64], _qd: &[f64], _z: &[f64], out: &mut [f64]) {
        out[0] = q[0];
    }
    fn energy(&self, _base: &BaseInput, q: &[f64], qd: &[f64], _z: &[f64]) -> f64 {
        0.5 * self.inertia * qd[0] * qd[0] + 0.5 * self.k(q[0]) * q[0] * q[0]
    }
    fn parameters(&self) -> Vec<f64> {
        vec![self.inertia, self.k_pos, self.k_neg]
    }
    no_tangents!();
}

/// (1) every method against the closed-form damped oscillator.
#[test]
fn linear_oscillator_matches_closed_form() {
    let model = Linear::new();
    let q0 = 0.1;
    let t_eval = grid(0.05, 501);
    for (method, rtol, tol) in [
        (Method::Bdf, 1e-10, 5e-8),
        (Method::DiffsolBdf, 1e-10, 5e-8),
        (Method::Esdirk34, 1e-10, 3e-7),
        (Method::TrBdf2, 1e-9, 5e-6),
    ] {
        let traj = integrate(
            &model,
            &no_pulse,
            &[],
            &[q0, 0.0],
            &t_eval,
            &options(method, rtol, 1e-12),
        )
        .unwrap();
        let err = t_eval
            .iter()
            .enumerate()
            .map(|(k, &t)| (traj.sample(k)[0] - model.exact(q0, t)).abs())
            .fold(0.0, f64::max);
        assert!(
            err < tol * q0,
            "{method}: max error {err:e} ({:?})",
            traj.stats
        );
        assert_eq!(traj.t, t_eval);
        assert_eq!(traj.y.len(), 2 * t_eval.len());
        assert_eq!(traj.sample(0), &[q0, 0.0]);
        assert_eq!(
            traj.stats.jac_mul_evals, 0,
            "{method} asked for jacobian-vector products"
        );
        assert!(traj.stats.jacobian_evals > 0);
    }
}

/// The forward sensitivities of the oscillator to its inertia, stiffness and damping (each
/// scaled by its value) against central differences of the closed form, for every method;
/// the state integrated with them stays that of the plain solve.
#[test]
fn linear_oscillator_sensitivities_match_closed_form() {
    let model = Linear::new();
    let q0 = 0.1;
    let t_eval = grid(0.05, 501);
    let values = model.parameters();
    let zero = |_t: f64| 0.0;
    let sensitivities: Vec<Sensitivity<'_>> = (0..3)
        .map(|j| {
            let mut params = vec![0.0; 3];
            params[j] = values[j];
            Sensitivity {
                params,
                pulse: &zero,
            }
        })
        .collect();
    let exact_derivative = |j: usize, t: f64| {
        let at = |factor: f64| {
            let mut moved = Linear::new();
            let v = values[j] * factor;
            match j {
                0 => moved.inertia = v,
                1 => moved.k = v,
                _ => moved.c = v,
            }
            moved.exact(q0, t)
        };
        let h = 1e-5;
        (at(1.0 + h) - at(1.0 - h)) / (2.0 * h)
    };
    let mut y0 = vec![0.0; 8];
    y0[0] = q0;
    for (method, rtol, tol) in [
        (Method::Bdf, 1e-10, 1e-6),
        (Method::DiffsolBdf, 1e-10, 1e-6),
        (Method::Esdirk34, 1e-10, 1e-6),
        (Method::TrBdf2, 1e-9, 2e-5),
    ] {
        let traj = integrate_with_sensitivities(
            &model,
            &no_pulse,
            &[],
            &y0,
            &t_eval,
            &options(method, rtol, 1e-12),
            &sensitivities,
        )
        .unwrap();
        assert_eq!(traj.nstates(), 8);
        let mut largest = [0.0f64; 3];
        for (k, &t) in t_eval.iter().enumerate() {
            let y = traj.sample(k);
            assert!(
                (y[0] - model.exact(q0, t)).abs() < 1e-6 * q0,
                "{method}: state"
            );
            for j in 0..3 {
                let want = exact_derivative(j, t);
                largest[j] = largest[j].max(want.abs());
                let got = y[2 + 2 * j];
                assert!(
                    (got - want).abs() < tol * q0,
                    "{method}: p_{j}·dq/dp_{j} at {t}: {got} vs {want}"
                );
            }
        }
        // the oscillation's phase moves with I and k, its decay with c: none is trivial
        assert!(largest.iter().all(|&d| d > 1e-3 * q0), "{largest:?}");
    }
}

/// (2) the undamped double pendulum conserves energy.
#[test]
fn double_pendulum_conserves_energy() {
    let model = DoublePendulum::new(0.0);
    let y0 = [1.0, 0.5, 0.0, 0.0];
    let t_eval = grid(1.0, 201);
    let traj = integrate(
        &model,
        &no_pulse,
        &[],
        &y0,
        &t_eval,
        &options(Method::Bdf, 1e-10, 1e-12),
    )
    .unwrap();
    let e0 = model.energy(&BaseInput::default(), &y0[..2], &y0[2..], &[]);
    let drift = (0..t_eval.len())
        .map(|k| {
            let y = traj.sample(k);
            (model.energy(&BaseInput::default(), &y[..2], &y[2..], &[]) - e0).abs() / e0
        })
        .fold(0.0, f64::max);
    assert!(drift < 1e-7, "relative energy drift {drift:e}");
}

/// Times at which the bilinear oscillator started at q0 > 0 at rest crosses q = 0.
fn bilinear_crossings(model: &Bilinear, t_end: f64) -> Vec<(f64, bool)> {
    let w_pos = (model.k_pos / model.inertia).sqrt();
    let w_neg = (model.k_neg / model.inertia).sqrt();
    let mut t = std::f64::consts::FRAC_PI_2 / w_pos;
    let mut out = Vec::new();
    let mut rising = false;
    while t < t_end {
        out.push((t, rising));
        t += std::f64::consts::PI / if rising { w_pos } else { w_neg };
        rising = !rising;
    }
    out
}

/// (3) root events at the analytic switch times, with and without restarts.
#[test]
fn bilinear_spring_events_at_switch_times() {
    let model = Bilinear::new();
    let t_eval = grid(0.5, 501);
    let expected = bilinear_crossings(&model, 0.5);
    assert!(expected.len() >= 4);
    for method in Method::ALL {
        let opts = options(method, 1e-9, 1e-11);
        let traj = integrate(&model, &no_pulse, &[], &[0.1, 0.0], &t_eval, &opts).unwrap();
        assert_eq!(
            traj.events.len(),
            expected.len(),
            "{method}: {:?}",
            traj.events
        );
        for (event, &(t, rising)) in traj.events.iter().zip(&expected) {
            assert_eq!(event.root, 0);
            assert_eq!(event.rising, rising, "{method}: {event:?}");
            assert!(
                (event.t - t).abs() < 2e-7,
                "{method}: {event:?}, expected t = {t}"
            );
        }
        assert_eq!(traj.stats.restarts, expected.len());
    }
    // grid detection: same events, each within one output interval
    let opts = SolverOptions {
        restart_at_roots: false,
        ..options(Method::Bdf, 1e-9, 1e-11)
    };
    let traj = integrate(&model, &no_pulse, &[], &[0.1, 0.0], &t_eval, &opts).unwrap();
    assert_eq!(traj.events.len(), expected.len(), "{:?}", traj.events);
    for (event, &(t, rising)) in traj.events.iter().zip(&expected) {
        assert_eq!(event.rising, rising);
        assert!((event.t - t).abs() < 1e-3, "{event:?}, expected t = {t}");
    }
    assert_eq!(traj.stats.restarts, 0);
    assert_eq!(traj.stats.root_evals, 0);
}
