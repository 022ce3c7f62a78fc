use super::linalg::{Workspace, lu_in_place, lu_solve};
use super::system::System;
use super::*;
use crate::equations::cholesky::{cholesky_in_place, cholesky_solve};
use crate::equations::dynamics::Layout;
use crate::equations::dynamics::{BaseInput, Direction, Dynamics};

/// The `Dynamics` methods a solver test double never has called: the per-sample function.
macro_rules! no_samples {
    () => {
        fn sample(
            &self,
            _a: &BaseInput,
            _q: &[f64],
            _qd: &[f64],
            _qdd: &mut [f64],
            _out: &mut [f64],
        ) -> Result<(), usize> {
            unreachable!("the solver tests sample no channels")
        }
    };
}

/// The `Dynamics` tangents of a test double that integrates no sensitivities: the force
/// tangent along a direction in the state and the pulse only (what a restart of the default
/// BDF asks for, its q⃛), from the double's own `jacobian` and its forces at a_v ± 1 (exact,
/// the forces being linear in a_v); the others are never called.
macro_rules! no_tangents {
    () => {
        fn force_tangent(
            &self,
            a: &BaseInput,
            q: &[f64],
            qd: &[f64],
            qdd: &[f64],
            d: &Direction<'_>,
            out: &mut [f64],
        ) {
            let n = q.len();
            let (mut jq, mut jqd) = (vec![0.0; n * n], vec![0.0; n * n]);
            self.jacobian(a, q, qd, qdd, &mut jq, &mut jqd);
            let (mut mass, mut up, mut down) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
            self.mass_and_force(
                &BaseInput {
                    a_x: a.a_x + 1.0,
                    ..*a
                },
                q,
                qd,
                &mut mass,
                &mut up,
            );
            self.mass_and_force(
                &BaseInput {
                    a_x: a.a_x - 1.0,
                    ..*a
                },
                q,
                qd,
                &mut mass,
                &mut down,
            );
            for i in 0..n {
                out[i] = 0.5 * (up[i] - down[i]) * d.a_v;
                for j in 0..n {
                    out[i] += jq[i * n + j] * d.q[j] + jqd[i * n + j] * d.qd[j];
                }
            }
        }
        fn channel_tangent(
            &self,
            _a: &BaseInput,
            _q: &[f64],
            _qd: &[f64],
            _qdd: &[f64],
            _d: &Direction<'_>,
            _out: &mut [f64],
        ) {
            unreachable!("the solver tests integrate no sensitivities of this model")
        }
        fn root_tangent(
            &self,
            _base: &BaseInput,
            _q: &[f64],
            _qd: &[f64],
            _d: &Direction<'_>,
            _out: &mut [f64],
        ) {
            unreachable!("the solver tests integrate no sensitivities of this model")
        }
    };
}

fn layout(name: &str, n: usize, roots: &[&str]) -> Layout {
    Layout {
        name: name.to_string(),
        links: (0..n).map(|i| format!("link{i}")).collect(),
        pivots: (0..n).map(|i| format!("pivot{i}")).collect(),
        channels: Vec::new(),
        roots: roots.iter().map(|r| r.to_string()).collect(),
        parameters: Vec::new(),
    }
}

fn grid(t_end: f64, samples: usize) -> Vec<f64> {
    (0..samples)
        .map(|k| t_end * k as f64 / (samples - 1) as f64)
        .collect()
}

fn no_pulse(_t: f64) -> BaseInput {
    BaseInput::default()
}

/// The seat-driven base input of the pulse `a_v` (m/s²).
fn pulse_of(a_v: f64) -> BaseInput {
    BaseInput {
        a_x: a_v,
        ..BaseInput::default()
    }
}

/// I·q̈ = −k·q − c·q̇ + b·a_v: a linear torsional spring-damper.
struct Linear {
    layout: Layout,
    /// Equilibrium angle (rad).
    q_eq: f64,
    inertia: f64,
    k: f64,
    c: f64,
    b: f64,
}

impl Linear {
    fn new() -> Self {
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
        _qdd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        jq[0] = -self.k;
        jqd[0] = -self.c;
    }
    fn channels(&self, _a: &BaseInput, _q: &[f64], _qd: &[f64], _qdd: &[f64], _out: &mut [f64]) {}
    no_samples!();
    fn roots(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _out: &mut [f64]) {}
    fn energy(&self, _base: &BaseInput, q: &[f64], qd: &[f64]) -> f64 {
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
        _d: &Direction<'_>,
        _out: &mut [f64],
    ) {
    }
}

/// The textbook double pendulum (absolute angles from the downward vertical), with optional
/// joint damping and a horizontal base acceleration a_v.
struct DoublePendulum {
    layout: Layout,
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    g: f64,
    c: f64,
}

impl DoublePendulum {
    fn new(c: f64) -> Self {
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
    fn channels(&self, _a: &BaseInput, _q: &[f64], _qd: &[f64], _qdd: &[f64], _out: &mut [f64]) {}
    no_samples!();
    fn roots(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _out: &mut [f64]) {}
    fn energy(&self, _base: &BaseInput, q: &[f64], qd: &[f64]) -> f64 {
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
        _qdd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        jq[0] = -self.k(q[0]);
        jqd[0] = 0.0;
    }
    fn channels(&self, _a: &BaseInput, _q: &[f64], _qd: &[f64], _qdd: &[f64], _out: &mut [f64]) {}
    no_samples!();
    fn roots(&self, _base: &BaseInput, q: &[f64], _qd: &[f64], out: &mut [f64]) {
        out[0] = q[0];
    }
    fn energy(&self, _base: &BaseInput, q: &[f64], qd: &[f64]) -> f64 {
        0.5 * self.inertia * qd[0] * qd[0] + 0.5 * self.k(q[0]) * q[0] * q[0]
    }
    fn parameters(&self) -> Vec<f64> {
        vec![self.inertia, self.k_pos, self.k_neg]
    }
    no_tangents!();
}

/// A model whose force turns NaN once q exceeds 0.05, or whose mass is negative.
struct Broken {
    layout: Layout,
    negative_mass: bool,
}

impl Dynamics for Broken {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(
        &self,
        _a: &BaseInput,
        q: &[f64],
        _qd: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        mass[0] = if self.negative_mass { -1.0 } else { 1.0 };
        force[0] = if q[0] > 0.05 { f64::NAN } else { 1.0 };
    }
    fn jacobian(
        &self,
        _a: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _qdd: &[f64],
        jq: &mut [f64],
        jqd: &mut [f64],
    ) {
        jq[0] = 0.0;
        jqd[0] = 0.0;
    }
    fn channels(&self, _a: &BaseInput, _q: &[f64], _qd: &[f64], _qdd: &[f64], _out: &mut [f64]) {}
    no_samples!();
    fn roots(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _out: &mut [f64]) {}
    fn energy(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64]) -> f64 {
        0.0
    }
    fn parameters(&self) -> Vec<f64> {
        Vec::new()
    }
    no_tangents!();
}

fn options(method: Method, rtol: f64, atol: f64) -> SolverOptions {
    SolverOptions {
        method,
        rtol,
        atol,
        ..Default::default()
    }
}

#[test]
fn method_names_round_trip() {
    for method in Method::ALL {
        assert_eq!(method.to_string().parse::<Method>(), Ok(method));
    }
    let err = "rk4".parse::<Method>().unwrap_err();
    assert_eq!(
        err.to_string(),
        "unknown solver method `rk4` (expected bdf, diffsol-bdf, esdirk34 or tr-bdf2)"
    );
}

#[test]
fn cholesky_solves_spd_system() {
    let n = 3;
    let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
    let b = [1.0, -2.0, 0.5];
    let mut l = a;
    cholesky_in_place(&mut l, n).unwrap();
    let mut x = b;
    cholesky_solve(&l, n, &mut x);
    for i in 0..n {
        let ax: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum();
        assert!((ax - b[i]).abs() < 1e-14, "row {i}: {ax} != {}", b[i]);
    }
    let mut indefinite = [1.0, 2.0, 2.0, 1.0];
    assert_eq!(cholesky_in_place(&mut indefinite, 2), Err(1));
}

#[test]
fn lu_solves_a_system_that_needs_pivoting() {
    let a = [0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.5, 4.0];
    let x = [1.5, -2.0, 0.25];
    let mut b: Vec<f64> = (0..3)
        .map(|i| (0..3).map(|j| a[i * 3 + j] * x[j]).sum())
        .collect();
    let (mut lu, mut pivots) = (a, [0; 3]);
    assert!(lu_in_place(&mut lu, 3, &mut pivots));
    lu_solve(&lu, 3, &pivots, &mut b);
    for i in 0..3 {
        assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
    }
    let mut singular = [1.0, 2.0, 2.0, 4.0];
    assert!(!lu_in_place(&mut singular, 2, &mut [0; 2]));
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
    let e0 = model.energy(&BaseInput::default(), &y0[..2], &y0[2..]);
    let drift = (0..t_eval.len())
        .map(|k| {
            let y = traj.sample(k);
            (model.energy(&BaseInput::default(), &y[..2], &y[2..]) - e0).abs() / e0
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

/// (4) NaN and an indefinite mass matrix give errors, not panics.
#[test]
fn broken_dynamics_return_errors() {
    let t_eval = grid(1.0, 11);
    for method in Method::ALL {
        let model = Broken {
            layout: layout("nan", 1, &[]),
            negative_mass: false,
        };
        let err = integrate(
            &model,
            &no_pulse,
            &[],
            &[0.0, 0.0],
            &t_eval,
            &options(method, 1e-6, 1e-8),
        )
        .unwrap_err();
        assert!(
            matches!(err, SolveError::NonFinite { .. }),
            "{method}: {err}"
        );
        let model = Broken {
            layout: layout("indefinite", 1, &[]),
            negative_mass: true,
        };
        let err = integrate(
            &model,
            &no_pulse,
            &[],
            &[0.0, 0.0],
            &t_eval,
            &options(method, 1e-6, 1e-8),
        )
        .unwrap_err();
        assert!(
            matches!(err, SolveError::MassNotPositiveDefinite { pivot: 0, .. }),
            "{method}: {err}"
        );
    }
    let model = Linear::new();
    let err = integrate(
        &model,
        &no_pulse,
        &[],
        &[0.1],
        &t_eval,
        &SolverOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, SolveError::InvalidInput(_)), "{err}");
    let opts = SolverOptions {
        max_step: Some(0.0),
        ..Default::default()
    };
    let err = integrate(&model, &no_pulse, &[], &[0.1, 0.0], &t_eval, &opts).unwrap_err();
    assert!(matches!(err, SolveError::InvalidInput(_)), "{err}");
    let opts = SolverOptions {
        max_steps: 10,
        ..Default::default()
    };
    let err = integrate(&model, &no_pulse, &[], &[0.1, 0.0], &t_eval, &opts).unwrap_err();
    assert!(
        matches!(err, SolveError::TooManySteps { steps: 10, .. }),
        "{err}"
    );
    assert!(
        err.to_string().starts_with("too many steps (10) at t = "),
        "{err}"
    );
}

/// (5) the assembled Jacobian equals central differences of the right-hand side.
#[test]
fn jacobian_matches_finite_differences() {
    let dynamics = DoublePendulum::new(0.3);
    let pulse = |t: f64| pulse_of(80.0 * (std::f64::consts::PI * t / 0.1).sin());
    let y0 = [0.3, -0.4, 1.5, -2.0];
    let model = System::new(&dynamics, &pulse, &[], false, &y0);
    let (m, t) = (4, 0.03);
    let mut jac = vec![f64::NAN; m * m];
    model.jacobian(&y0, t, &mut jac);
    let (mut plus, mut minus) = (vec![0.0; m], vec![0.0; m]);
    for j in 0..m {
        let h = 1e-6 * (1.0 + y0[j].abs());
        let mut y = y0;
        y[j] = y0[j] + h;
        model.rhs(&y, t, &mut plus);
        y[j] = y0[j] - h;
        model.rhs(&y, t, &mut minus);
        for i in 0..m {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            let an = jac[j * m + i];
            assert!(
                (fd - an).abs() < 1e-6 * (1.0 + an.abs()),
                "d f{i} / d y{j}: analytic {an}, fd {fd}"
            );
        }
    }
    let v = [0.7, -0.2, 0.4, 1.1];
    let mut jv = vec![0.0; m];
    model.jac_mul(&y0, t, &v, &mut jv);
    for i in 0..m {
        let dense: f64 = (0..m).map(|j| jac[j * m + i] * v[j]).sum();
        assert!((dense - jv[i]).abs() < 1e-12 * (1.0 + dense.abs()));
    }
    // accelerations() agrees with the right-hand side
    let mut work = Workspace::new(2);
    let mut qdd = [0.0; 2];
    accelerations(
        &dynamics,
        t,
        &pulse(t),
        &y0[..2],
        &y0[2..],
        &mut qdd,
        &mut work,
    )
    .unwrap();
    model.rhs(&y0, t, &mut plus);
    assert_eq!(&plus[2..], &qdd);
}

/// Stop times at the pulse breakpoints are hit exactly and do not disturb the solution.
#[test]
fn breakpoints_and_degenerate_grids() {
    let model = Linear {
        b: 1.0,
        ..Linear::new()
    };
    let pulse = |t: f64| {
        pulse_of(if t < 0.02 {
            50.0 * (std::f64::consts::PI * t / 0.02).sin()
        } else {
            0.0
        })
    };
    let t_eval = grid(0.05, 101);
    let base = options(Method::Bdf, 1e-10, 1e-12);
    let reference = integrate(&model, &pulse, &[0.02], &[0.0, 0.0], &t_eval, &base).unwrap();
    for restart_at_breakpoints in [false, true] {
        for method in Method::ALL {
            let opts = SolverOptions {
                method,
                restart_at_breakpoints,
                rtol: 1e-8,
                ..base.clone()
            };
            let traj = integrate(
                &model,
                &pulse,
                &[0.02, -1.0, 0.02, 7.0],
                &[0.0, 0.0],
                &t_eval,
                &opts,
            )
            .unwrap();
            let err = traj
                .y
                .iter()
                .zip(&reference.y)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                err < 5e-5,
                "{method}, restart {restart_at_breakpoints}: {err:e}"
            );
        }
    }
    let single = integrate(&model, &pulse, &[], &[0.1, 0.0], &[0.0], &base).unwrap();
    assert_eq!(single.y, vec![0.1, 0.0]);
}

/// A solve that starts at rest, away from the origin and with a roundoff imbalance, must
/// still see the pulse: diffsol's first-step heuristic alone proposes a step across all of
/// it, and the implicit step samples the forcing only at its end, where the pulse is over.
#[test]
fn first_step_does_not_skip_the_pulse() {
    // undamped and soft, so that the heuristic's second evaluation, far past the pulse,
    // sees no change
    let model = Linear {
        q_eq: 0.35,
        k: 1.0,
        c: 0.0,
        b: 1.0,
        ..Linear::new()
    };
    let pulse = |t: f64| {
        pulse_of(if t < 0.02 {
            50.0 * (std::f64::consts::PI * t / 0.02).sin()
        } else {
            0.0
        })
    };
    let t_eval = grid(0.05, 101);
    let y0 = [0.35 + 1e-13, 0.0];
    let peak = |opts: &SolverOptions| {
        let traj = integrate(&model, &pulse, &[0.02], &y0, &t_eval, opts).unwrap();
        (0..t_eval.len())
            .map(|k| (traj.sample(k)[0] - 0.35).abs())
            .fold(0.0, f64::max)
    };
    let reference = peak(&SolverOptions {
        max_step: Some(1e-5),
        ..options(Method::Bdf, 1e-10, 1e-12)
    });
    assert!(reference > 1e-3, "reference peak {reference}");
    for method in Method::ALL {
        let got = peak(&options(method, 1e-6, 1e-8));
        assert!(
            (got - reference).abs() < 1e-3 * reference,
            "{method}: peak {got}, reference {reference}"
        );
    }
}

/// A one-link model for the samples alone: M = 1 − q, so not positive definite from q = 1,
/// and f = 1/(q + 2), not finite at q = −2; its channel is q̈.
struct Sampled {
    layout: Layout,
}

impl Dynamics for Sampled {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(&self, _: &BaseInput, q: &[f64], _: &[f64], m: &mut [f64], f: &mut [f64]) {
        m[0] = 1.0 - q[0];
        f[0] = 1.0 / (q[0] + 2.0);
    }
    fn jacobian(
        &self,
        _: &BaseInput,
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
        _: &mut [f64],
    ) {
        unreachable!("nothing is integrated")
    }
    fn channels(&self, _: &BaseInput, _: &[f64], _: &[f64], qdd: &[f64], out: &mut [f64]) {
        out[0] = qdd[0];
    }
    fn sample(
        &self,
        base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
        out: &mut [f64],
    ) -> Result<(), usize> {
        let (mut m, mut f) = ([0.0], [0.0]);
        self.mass_and_force(base, q, qd, &mut m, &mut f);
        crate::equations::cholesky::factor_and_solve(&mut m, &mut f)?;
        qdd.copy_from_slice(&f);
        self.channels(base, q, qd, qdd, out);
        Ok(())
    }
    fn roots(&self, _: &BaseInput, _: &[f64], _: &[f64], _: &mut [f64]) {}
    fn energy(&self, _: &BaseInput, _: &[f64], _: &[f64]) -> f64 {
        0.0
    }
    fn parameters(&self) -> Vec<f64> {
        Vec::new()
    }
    no_tangents!();
}

#[test]
fn sample_rows_report_the_first_failing_sample() {
    let d = Sampled {
        layout: Layout {
            channels: vec![crate::equations::dynamics::ChannelInfo {
                name: "qdd".into(),
                unit: "rad/s^2".into(),
                kind: crate::equations::dynamics::ChannelKind::AngularAcceleration,
                auxiliary: false,
            }],
            ..layout("sampled", 1, &[])
        },
    };
    let rows_of = |q: &[f64]| {
        let times: Vec<f64> = (0..q.len()).map(|k| k as f64 * 0.25).collect();
        let states: Vec<f64> = q.iter().flat_map(|&q| [q, 0.0]).collect();
        let mut rows = vec![0.0; q.len()];
        sample_rows(&d, &times, &|_| BaseInput::default(), &states, &mut rows).map(|()| rows)
    };
    // every sample fine: q̈ = 1/((q + 2)(1 − q)), in groups of four and the remainder
    let q = [0.0, 0.5, -1.0, 0.25, 0.75, -0.5];
    let rows = rows_of(&q).unwrap();
    for (row, q) in rows.iter().zip(q) {
        let exact = 1.0 / (q + 2.0) / (1.0 - q);
        assert!(
            (row - exact).abs() <= 1e-15 * exact.abs(),
            "{row} vs {exact}"
        );
    }
    // in one group of lanes, sample 2 fails before sample 3 (as the time says), pivot 0
    let err = rows_of(&[0.0, 0.5, 1.5, 3.0, 0.0]).unwrap_err();
    assert!(
        matches!(err, SolveError::MassNotPositiveDefinite { t, pivot: 0 } if t == 0.5),
        "{err:?}"
    );
    // a q̈ not finite, in the second group
    let err = rows_of(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.5, -2.0, 1.5]).unwrap_err();
    assert!(
        matches!(err, SolveError::NonFinite { t, what: "acceleration" } if t == 1.5),
        "{err:?}"
    );
    // in the remainder
    let err = rows_of(&[0.0, 0.0, 0.0, 0.0, 1.0]).unwrap_err();
    assert!(
        matches!(err, SolveError::MassNotPositiveDefinite { t, pivot: 0 } if t == 1.0),
        "{err:?}"
    );
}
