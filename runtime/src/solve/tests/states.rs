//! Every method on a model with a first-order state against its closed form: a linear
//! oscillator coupled to a first-order lag of its own angle, `I·q̈ = −k·q − c·q̇ − g·z`,
//! `ż = (q − z)/τ`. The state y = (q, q̇, z) obeys ẏ = A·y, so y(t) = exp(A·t)·y₀, and the
//! derivative along a parameter p is `exp(A·t)·∂y₀/∂p + ∫₀ᵗ exp(A·(t − s))·∂A/∂p·exp(A·s)·y₀ ds`,
//! the upper right block of the exponential of `[[A, ∂A/∂p], [0, A]]·t` (Van Loan, 1978):
//! matrix exponentials computed here by scaling and squaring a Taylor series, not by any
//! solver.

use super::*;

/// The oscillator with a lagged feedback torque; parameters (I, k, c, g, τ, z₀).
pub(super) struct Lagged {
    layout: Layout,
    inertia: f64,
    k: f64,
    c: f64,
    g: f64,
    tau: f64,
    z0: f64,
}

impl Lagged {
    pub(super) fn new() -> Self {
        Self {
            layout: Layout {
                parameters: ["inertia", "stiffness", "damping", "gain", "tau", "z0"]
                    .map(String::from)
                    .to_vec(),
                states: vec!["lag".to_string()],
                ..layout("lagged", 1, &[])
            },
            inertia: 0.01,
            k: 100.0,
            c: 0.05,
            g: 40.0,
            tau: 0.02,
            z0: 0.03,
        }
    }

    fn parameter(&self, j: usize) -> f64 {
        [self.inertia, self.k, self.c, self.g, self.tau, self.z0][j]
    }

    /// A (3×3, row-major) of ẏ = A·y, and its derivative along parameter j.
    fn matrix(&self) -> [f64; 9] {
        let (i, t) = (self.inertia, self.tau);
        [
            0.0,
            1.0,
            0.0,
            -self.k / i,
            -self.c / i,
            -self.g / i,
            1.0 / t,
            0.0,
            -1.0 / t,
        ]
    }

    fn matrix_derivative(&self, j: usize) -> [f64; 9] {
        let (i, t) = (self.inertia, self.tau);
        let mut d = [0.0; 9];
        match j {
            0 => {
                // ∂(−x/I)/∂I = x/I²
                d[3] = self.k / (i * i);
                d[4] = self.c / (i * i);
                d[5] = self.g / (i * i);
            }
            1 => d[3] = -1.0 / i,
            2 => d[4] = -1.0 / i,
            3 => d[5] = -1.0 / i,
            4 => {
                d[6] = -1.0 / (t * t);
                d[8] = 1.0 / (t * t);
            }
            _ => {}
        }
        d
    }

    /// The exact state and its derivative along parameter j at t, from y₀ = (q0, 0, z₀).
    fn exact(&self, q0: f64, j: usize, t: f64) -> ([f64; 3], [f64; 3]) {
        let (a, da) = (self.matrix(), self.matrix_derivative(j));
        // [[A, ∂A], [0, A]] (6×6)
        let mut big = [0.0; 36];
        for r in 0..3 {
            for c in 0..3 {
                big[r * 6 + c] = a[r * 3 + c] * t;
                big[r * 6 + 3 + c] = da[r * 3 + c] * t;
                big[(r + 3) * 6 + 3 + c] = a[r * 3 + c] * t;
            }
        }
        let e = expm(&big, 6);
        let y0 = [q0, 0.0, self.z0];
        let dy0 = [0.0, 0.0, if j == 5 { 1.0 } else { 0.0 }];
        let (mut y, mut dy) = ([0.0; 3], [0.0; 3]);
        for r in 0..3 {
            for c in 0..3 {
                y[r] += e[r * 6 + c] * y0[c];
                dy[r] += e[r * 6 + 3 + c] * y0[c] + e[r * 6 + c] * dy0[c];
            }
        }
        (y, dy)
    }
}

/// exp(M) of the row-major n×n `m`: its Taylor series on M/2ˢ (‖M/2ˢ‖ ≤ 1/2, 30 terms), then
/// squared s times.
fn expm(m: &[f64], n: usize) -> Vec<f64> {
    let norm: f64 = (0..n)
        .map(|r| (0..n).map(|c| m[r * n + c].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let s = (norm * 2.0).log2().ceil().max(0.0) as i32;
    let scaled: Vec<f64> = m.iter().map(|v| v / 2f64.powi(s)).collect();
    let mul = |a: &[f64], b: &[f64]| -> Vec<f64> {
        let mut out = vec![0.0; n * n];
        for r in 0..n {
            for k in 0..n {
                for c in 0..n {
                    out[r * n + c] += a[r * n + k] * b[k * n + c];
                }
            }
        }
        out
    };
    let mut sum: Vec<f64> = (0..n * n)
        .map(|i| if i % (n + 1) == 0 { 1.0 } else { 0.0 })
        .collect();
    let mut term = sum.clone();
    for k in 1..30 {
        term = mul(&term, &scaled).iter().map(|v| v / k as f64).collect();
        for (s, t) in sum.iter_mut().zip(&term) {
            *s += t;
        }
    }
    for _ in 0..s {
        sum = mul(&sum, &sum);
    }
    sum
}

impl Dynamics for Lagged {
    fn layout(&self) -> &Layout {
        &self.layout
    }
    fn mass_and_force(
        &self,
        _base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        mass: &mut [f64],
        force: &mut [f64],
    ) {
        mass[0] = self.inertia;
        force[0] = -self.k * q[0] - self.c * qd[0] - self.g * z[0];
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
    fn energy(&self, _base: &BaseInput, _q: &[f64], _qd: &[f64], _z: &[f64]) -> f64 {
        0.0
    }
    fn parameters(&self) -> Vec<f64> {
        (0..6).map(|j| self.parameter(j)).collect()
    }
    fn force_tangent(
        &self,
        _base: &BaseInput,
        q: &[f64],
        qd: &[f64],
        z: &[f64],
        qdd: &[f64],
        d: &Direction<'_>,
        out: &mut [f64],
    ) {
        // R = −k·q − c·q̇ − g·z − I·q̈
        let p = d.params;
        out[0] = -p[1] * q[0]
            - self.k * d.q[0]
            - p[2] * qd[0]
            - self.c * d.qd[0]
            - p[3] * z[0]
            - self.g * d.z[0]
            - p[0] * qdd[0];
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
    fn rates(&self, _base: &BaseInput, q: &[f64], _qd: &[f64], z: &[f64], out: &mut [f64]) {
        out[0] = (q[0] - z[0]) / self.tau;
    }
    fn rate_jacobian(
        &self,
        _base: &BaseInput,
        _q: &[f64],
        _qd: &[f64],
        _z: &[f64],
        force_z: &mut [f64],
        rate_q: &mut [f64],
        rate_qd: &mut [f64],
        rate_z: &mut [f64],
    ) {
        force_z[0] = -self.g;
        rate_q[0] = 1.0 / self.tau;
        rate_qd[0] = 0.0;
        rate_z[0] = -1.0 / self.tau;
    }
    fn rate_tangent(
        &self,
        _base: &BaseInput,
        q: &[f64],
        _qd: &[f64],
        z: &[f64],
        d: &Direction<'_>,
        out: &mut [f64],
    ) {
        let tau = self.tau;
        out[0] = (d.q[0] - d.z[0]) / tau - d.params[4] * (q[0] - z[0]) / (tau * tau);
    }
    fn initial_states(&self, out: &mut [f64]) {
        out[0] = self.z0;
    }
    fn initial_state_tangent(&self, params: &[f64], out: &mut [f64]) {
        out[0] = params[5];
    }
}

/// Every method integrates the lagged oscillator and its sensitivities to every parameter
/// (those of the forces, of the rate and of the initial value) as the closed form has them.
#[test]
fn a_first_order_state_and_its_sensitivities_match_the_closed_form() {
    let model = Lagged::new();
    let q0 = 0.1;
    let t_eval = grid(0.2, 401);
    let values = model.parameters();
    let zero = |_t: f64| 0.0;
    let np = values.len();
    let sensitivities: Vec<Sensitivity<'_>> = (0..np)
        .map(|j| {
            let mut params = vec![0.0; np];
            params[j] = values[j];
            Sensitivity {
                params,
                pulse: &zero,
            }
        })
        .collect();
    // y₀ = (q0, 0, z₀(p)), each sensitivity's (0, 0, p_j·∂z₀/∂p_j)
    let mut y0 = vec![0.0; 3 * (1 + np)];
    y0[0] = q0;
    model.initial_states(&mut y0[2..3]);
    for (j, s) in sensitivities.iter().enumerate() {
        let at = 3 * (j + 1) + 2;
        model.initial_state_tangent(&s.params, &mut y0[at..at + 1]);
    }
    for (method, rtol, tol) in [
        (Method::Bdf, 1e-10, 1e-6),
        (Method::DiffsolBdf, 1e-10, 1e-6),
        (Method::Esdirk34, 1e-10, 1e-6),
        (Method::TrBdf2, 1e-10, 2e-5),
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
        assert_eq!(traj.nstates(), 3 * (1 + np));
        let mut largest = vec![0.0f64; np];
        for (k, &t) in t_eval.iter().enumerate() {
            let y = traj.sample(k);
            let (exact, _) = model.exact(q0, 0, t);
            for i in 0..3 {
                assert!(
                    (y[i] - exact[i]).abs() < tol * q0 * [1.0, 100.0, 1.0][i],
                    "{method}: y[{i}] at {t}: {} vs {}",
                    y[i],
                    exact[i]
                );
            }
            for j in 0..np {
                let (_, derivative) = model.exact(q0, j, t);
                for i in [0, 2] {
                    let want = values[j] * derivative[i];
                    largest[j] = largest[j].max(want.abs());
                    let got = y[3 * (j + 1) + i];
                    // within tol of the state's scale, or of the derivative's where it has grown
                    assert!(
                        (got - want).abs() < tol * (q0 + want.abs()),
                        "{method}: p_{j}·dy_{i}/dp_{j} at {t}: {got} vs {want}"
                    );
                }
            }
        }
        // every parameter moves the solution: none of the derivatives is trivially zero
        assert!(largest.iter().all(|&d| d > 1e-3 * q0), "{largest:?}");
    }
}

/// The dense Jacobian, with the first-order state's blocks, against central differences of
/// the right-hand side, and `jac_mul` against it.
#[test]
fn the_jacobian_with_a_first_order_state_matches_finite_differences() {
    let model = Lagged::new();
    let y = [0.05, -1.5, 0.02];
    let system = System::new(&model, &no_pulse, &[], false, &y);
    let mut jac = vec![0.0; 9];
    system.jacobian(&y, 0.0, &mut jac);
    for c in 0..3 {
        let h = 1e-6;
        let (mut up, mut down) = ([0.0; 3], [0.0; 3]);
        let mut yp = y;
        yp[c] += h;
        system.rhs(&yp, 0.0, &mut up);
        yp[c] -= 2.0 * h;
        system.rhs(&yp, 0.0, &mut down);
        for r in 0..3 {
            let fd = (up[r] - down[r]) / (2.0 * h);
            let got = jac[c * 3 + r];
            assert!(
                (got - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "∂ẏ{r}/∂y{c}: {got} vs {fd}"
            );
        }
    }
    let v = [0.3, -0.7, 1.1];
    let mut jv = [0.0; 3];
    system.jac_mul(&y, 0.0, &v, &mut jv);
    for r in 0..3 {
        let dense: f64 = (0..3).map(|c| jac[c * 3 + r] * v[c]).sum();
        assert!((dense - jv[r]).abs() < 1e-12 * (1.0 + dense.abs()));
    }
}

/// The state carried ahead by its Taylor polynomial (q to third order, q̇ and z to second,
/// q⃛ and z̈ from the tangents along the motion) against the closed form a moment later.
#[test]
fn the_state_ahead_of_a_first_order_state_is_its_taylor_step() {
    let model = Lagged::new();
    let q0 = 0.1;
    let t = 0.013;
    let (y, _) = model.exact(q0, 0, t);
    for s in [1e-5, 2e-5] {
        let ahead = state_ahead(&model, &no_pulse, t, &y, t + s).unwrap();
        let (exact, _) = model.exact(q0, 0, t + s);
        // errors of order s⁴·q⁽⁴⁾ in q and s³ in q̇ and z: the rates here are of order
        // ω ≈ 100/s, so s = 1e-5 s leaves ~1e-9 of each's scale
        for i in 0..3 {
            let scale = [q0, 100.0 * q0, q0][i];
            assert!(
                (ahead[i] - exact[i]).abs() < 1e-8 * scale,
                "y[{i}] after {s}: {} vs {}",
                ahead[i],
                exact[i]
            );
        }
    }
}
