//! The default method: a variable-order (1–5) BDF in the NDF form of Shampine and Reichelt
//! (1997), the method of MATLAB's `ode15s` and SciPy's `BDF` that diffsol's BDF follows too,
//! written for the equations this product integrates rather than for any ODE.
//!
//! What it knows of them:
//! - The state is y = (q, q̇, z) and the Jacobian `[[0, I, 0], [M⁻¹A, M⁻¹B, M⁻¹F], [G_q,
//!   G_q̇, G_z]]` (F = ∂f/∂z, G the rates' blocks ∂ż/∂·), so the Newton matrix `I − c·J` is
//!   solved by eliminating the correction to q, `Δq = r₁ + c·Δq̇`, through its (n + k)×(n + k)
//!   Schur complement `S = [[I − c·M⁻¹B − c²·M⁻¹A, −c·M⁻¹F], [−c·G_q̇ − c²·G_q, I − c·G_z]]`:
//!   `S·(Δq̇, Δz) = (r₂ + c·M⁻¹A·r₁, r₃ + c·G_q·r₁)`. One (n + k)² LU replaces a (2n + k)²
//!   one, and refactoring it when the step changes costs next to nothing. Without first-order
//!   states (k = 0) it is the n×n `I − c·M⁻¹B − c²·M⁻¹A`, the same operations as before they
//!   existed.
//! - With forward sensitivities the Newton matrix is block diagonal (see
//!   [`System::jacobian`]), so the one factor serves every block.
//! - Every buffer is allocated once per solve; a step allocates nothing, and no call goes
//!   through a generic vector type. Every compiled model's sizes, alone and with one
//!   sensitivity, are const-generic instantiations ([`Fixed`](sizes::Fixed)), so the loops over the states
//!   unroll: whiplash-codegen lists the compiled models' numbers of coordinates in the build's
//!   `sizes.rs`, and [`at_sizes`] is defined from that list, none written by hand. Any other
//!   size runs the same code with its sizes known at run time ([`Dynamic`](sizes::Dynamic)).
//!
//! The rest is the textbook method, as SciPy's `BDF` implements it: the backward differences
//! of the solution scaled by the step (`D`), rescaled when the step changes; a modified Newton
//! iteration with a convergence-rate test (its first iteration judged by the last rate under
//! the same factor, as in CVODE); the local error estimated from the corrector's correction;
//! the order raised or lowered after order + 1 steps of one size; and the dense output the
//! interpolating polynomial of the differences. Roots are located on that polynomial
//! (Illinois), strictly on their far side, and the integration restarts from them at order 1
//! with a fresh Jacobian, as the diffsol methods do.
//!
//! This file holds the steps and their size and order; `roots.rs` the dense output, the
//! roots located on it and the restarts, and the loop through the stop times that calls
//! them; `sizes.rs` the sizes a solve is compiled for.

// the method's formulas index differences by order and states by number, as the papers do
#![allow(clippy::needless_range_loop)]

use std::cell::Cell;

use super::grid::{Output, Problem, Stops, caught};
use super::linalg::{lu_in_place, lu_solve};
use super::system::System;
use super::{SolveError, SolverOptions, SolverStats, Trajectory};
use roots::drive;
use sizes::{AtSizes, Dims, at_sizes};

mod roots;
mod sizes;

/// Highest order.
const MAX_ORDER: usize = 5;
/// Rows of the difference array: orders 0 to MAX_ORDER, and the two the error estimates use.
const ROWS: usize = MAX_ORDER + 3;
/// Newton iterations per attempt.
const NEWTON_MAXITER: usize = 4;
/// Smallest and largest change of the step in one adjustment.
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// The Newton iteration has converged when its remaining error, estimated from its rate, is
/// below this fraction of the error tolerance (weighted norm). SciPy's `BDF` takes
/// min(0.03, √rtol), 0.001 at rtol 1e-6; on the default run 0.03 takes 849 right-hand sides
/// instead of 1041, and the largest peak error against rtol 1e-10 goes from 4.6e-5 to 5.0e-5
/// of its channel's range (BENCHMARKS.md).
const NEWTON_TOLERANCE: f64 = 0.03;
/// The step's change after a Newton failure with a current Jacobian (diffsol's; SciPy halves).
const NEWTON_FAILURE_FACTOR: f64 = 0.3;
/// Consecutive error test failures, and Newton failures within one step, before giving up
/// (diffsol's defaults).
const MAX_ERROR_TEST_FAILURES: usize = 40;
const MAX_NEWTON_FAILURES: usize = 10;
/// A Jacobian older than this many steps is re-evaluated when the Newton matrix is next
/// refactored: a stale one costs Newton iterations, which cost more than a Jacobian.
const JACOBIAN_MAX_AGE: usize = 20;
/// The NDF coefficients κ of Shampine and Reichelt (1997), Table 1.
const KAPPA: [f64; MAX_ORDER + 1] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// The method's coefficients by order: γ_k = Σ 1/j, α_k = (1 − κ_k)·γ_k, the error
/// constants κ_k·γ_k + 1/(k + 1), 1/k, and the spacing matrix U of each order at factor 1.
struct Coefficients {
    gamma: [f64; MAX_ORDER + 2],
    alpha: [f64; MAX_ORDER + 2],
    error: [f64; MAX_ORDER + 2],
    reciprocal: [f64; MAX_ORDER + 2],
    unit_spacing: [[[f64; MAX_ORDER + 1]; MAX_ORDER + 1]; MAX_ORDER + 1],
}

impl Coefficients {
    fn new() -> Self {
        let mut c = Self {
            gamma: [0.0; MAX_ORDER + 2],
            alpha: [0.0; MAX_ORDER + 2],
            error: [0.0; MAX_ORDER + 2],
            reciprocal: [0.0; MAX_ORDER + 2],
            unit_spacing: [[[0.0; MAX_ORDER + 1]; MAX_ORDER + 1]; MAX_ORDER + 1],
        };
        for k in 0..=MAX_ORDER + 1 {
            let kappa = KAPPA.get(k).copied().unwrap_or(0.0);
            if k > 0 {
                c.gamma[k] = c.gamma[k - 1] + 1.0 / k as f64;
            }
            c.alpha[k] = (1.0 - kappa) * c.gamma[k];
            c.error[k] = kappa * c.gamma[k] + 1.0 / (k + 1) as f64;
            c.reciprocal[k] = if k > 0 { 1.0 / k as f64 } else { 0.0 };
        }
        for (order, u) in c.unit_spacing.iter_mut().enumerate() {
            *u = spacing_matrix(order, 1.0);
        }
        c
    }
}

/// Integrates as [`super::integrate_with_sensitivities`] documents, with this module's BDF;
/// the arguments are already validated and `t_eval` spans a positive interval.
pub(super) fn integrate(problem: &Problem<'_>) -> Result<Trajectory, SolveError> {
    let system = problem.system();
    let (t0, t_end) = problem.span();
    let options = problem.options;
    let mut out = Output::new(problem.t_eval, system.nstates(), system.nroots);
    out.write_initial(problem.y0, &system);
    let stops = Stops::new(t0, t_end, problem.breakpoints, options);
    let last_t = Cell::new(t0);
    let (n, k, m) = (system.n, system.k, system.nstates());
    let (stats, restarts) = caught(&last_t, || {
        let work = Solve {
            system: &system,
            options,
            stops: &stops,
            out: &mut out,
            last_t: &last_t,
        };
        at_sizes(n, k, m, work)
    })?;
    Ok(out.finish(&system, stats, restarts))
}

/// The whole solve, as [`solve`] at the sizes it is given.
struct Solve<'s, 'a, 'o> {
    system: &'s System<'a>,
    options: &'s SolverOptions,
    stops: &'s Stops,
    out: &'s mut Output<'o>,
    last_t: &'s Cell<f64>,
}

impl AtSizes for Solve<'_, '_, '_> {
    type Output = Result<(SolverStats, usize), SolveError>;
    fn at<D: Dims>(self, dims: D) -> Self::Output {
        solve(
            dims,
            self.system,
            self.options,
            self.stops,
            self.out,
            self.last_t,
        )
    }
}

/// The whole solve at sizes `dims`: returns the statistics and the number of restarts.
fn solve<D: Dims>(
    dims: D,
    system: &System<'_>,
    options: &SolverOptions,
    stops: &Stops,
    out: &mut Output<'_>,
    last_t: &Cell<f64>,
) -> Result<(SolverStats, usize), SolveError> {
    let (t0, t_end) = (out.t_eval[0], out.t_eval[out.t_eval.len() - 1]);
    let mut bdf = Bdf::new(system, options, dims, t0, t_end, stops.max_step)?;
    let restarts = drive(&mut bdf, stops, out, last_t)?;
    Ok((bdf.stats, restarts))
}

/// The integrator's state between steps.
struct Bdf<'s, 'm, D: Dims> {
    system: &'s System<'m>,
    options: &'s SolverOptions,
    coefficients: Coefficients,
    dims: D,
    /// Time (s) of the last accepted step and its size (s).
    t: f64,
    h: f64,
    order: usize,
    /// Steps taken at the current order and step size.
    equal_steps: usize,
    /// The change of order and step the last accepted step chose, applied before the next.
    pending: Option<(usize, f64)>,
    /// D: the backward differences at `t`, `ROWS` rows of m, row j scaled by h^j; row 0 is y.
    diff: Vec<f64>,
    /// M⁻¹A and M⁻¹B (n·n, row-major) at the last Jacobian evaluation; with first-order
    /// states M⁻¹F (n·k), G_q and G_q̇ (k·n) and G_z (k·k) too, empty else.
    jac_q: Vec<f64>,
    jac_qd: Vec<f64>,
    force_z: Vec<f64>,
    rate_q: Vec<f64>,
    rate_qd: Vec<f64>,
    rate_z: Vec<f64>,
    /// The Jacobian was evaluated at the current step's prediction.
    jacobian_current: bool,
    /// Steps since the Jacobian was evaluated; `usize::MAX` asks for a new one.
    jacobian_age: usize,
    /// LU of S ((n + k)², row-major, unit lower part below the diagonal) with its row swaps,
    /// and the c it was factored for (NaN: none).
    lu: Vec<f64>,
    pivots: Vec<usize>,
    lu_c: f64,
    /// The Newton iteration's last convergence rate since the factor was made (1 after).
    rate: f64,
    y_predict: Vec<f64>,
    y_new: Vec<f64>,
    psi: Vec<f64>,
    /// The corrector's total correction y_new − y_predict.
    correction: Vec<f64>,
    residual: Vec<f64>,
    scale: Vec<f64>,
    /// The differences before a rescaling.
    scratch: Vec<f64>,
    /// Smallest step (s) before the solve is declared failed.
    min_step: f64,
    /// A zero per parameter, the parameters' part of the direction of a restart's q⃛.
    zero_params: Vec<f64>,
    stats: SolverStats,
}

impl<'s, 'm, D: Dims> Bdf<'s, 'm, D> {
    /// Starts at `t0` from the system's y0, with an initial step chosen as Hairer, Nørsett and
    /// Wanner (1993, II.4) do.
    fn new(
        system: &'s System<'m>,
        options: &'s SolverOptions,
        dims: D,
        t0: f64,
        t_end: f64,
        max_step: f64,
    ) -> Result<Self, SolveError> {
        let (n, k, m) = (dims.n(), dims.k(), dims.m());
        let nk = n + k;
        let mut bdf = Self {
            system,
            options,
            coefficients: Coefficients::new(),
            dims,
            t: t0,
            h: 0.0,
            order: 1,
            equal_steps: 0,
            pending: None,
            diff: vec![0.0; ROWS * m],
            jac_q: vec![0.0; n * n],
            jac_qd: vec![0.0; n * n],
            force_z: vec![0.0; n * k],
            rate_q: vec![0.0; k * n],
            rate_qd: vec![0.0; k * n],
            rate_z: vec![0.0; k * k],
            jacobian_current: false,
            jacobian_age: usize::MAX,
            lu: vec![0.0; nk * nk],
            pivots: vec![0; nk],
            lu_c: f64::NAN,
            rate: 1.0,
            y_predict: vec![0.0; m],
            y_new: vec![0.0; m],
            psi: vec![0.0; m],
            correction: vec![0.0; m],
            residual: vec![0.0; m],
            scale: vec![0.0; m],
            scratch: vec![0.0; (MAX_ORDER + 1) * m],
            min_step: (1e-14 * (t_end - t0)).max(f64::EPSILON),
            zero_params: vec![0.0; system.dynamics.layout().parameters.len()],
            stats: SolverStats::default(),
        };
        let y0 = system.y0;
        let mut f0 = vec![0.0; m];
        bdf.rhs(t0, y0, &mut f0)?;
        bdf.h = bdf.initial_step(t0, y0, &f0, t_end, max_step)?;
        bdf.diff[..m].copy_from_slice(y0);
        for (d, f) in bdf.diff[m..2 * m].iter_mut().zip(&f0) {
            *d = f * bdf.h;
        }
        Ok(bdf)
    }

    /// ẏ at (t, y) into `out`, failing on a fault of the equations.
    fn rhs(&self, t: f64, y: &[f64], out: &mut [f64]) -> Result<(), SolveError> {
        self.system.rhs(y, t, out);
        match self.system.take_fault() {
            Some(fault) => Err(fault),
            None => Ok(()),
        }
    }

    fn initial_step(
        &self,
        t0: f64,
        y0: &[f64],
        f0: &[f64],
        t_end: f64,
        max_step: f64,
    ) -> Result<f64, SolveError> {
        let (rtol, atol) = (self.options.rtol, self.options.atol);
        // the trial step is bounded like the steps, so that it sees the pulse
        let span = (t_end - t0).min(max_step);
        let norm = |v: &dyn Fn(usize) -> f64| rms((0..self.dims.m()).map(v), self.dims.m());
        let scale = |i: usize| atol + rtol * y0[i].abs();
        let d0 = norm(&|i| y0[i] / scale(i));
        let d1 = norm(&|i| f0[i] / scale(i));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(span);
        let y1: Vec<f64> = y0.iter().zip(f0).map(|(y, f)| y + h0 * f).collect();
        let mut f1 = vec![0.0; self.dims.m()];
        self.rhs(t0 + h0, &y1, &mut f1)?;
        let d2 = norm(&|i| (f1[i] - f0[i]) / scale(i)) / h0;
        let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).sqrt()
        };
        Ok((100.0 * h0).min(h1).min(span).min(max_step))
    }

    /// Rescales the differences of the current order to the step h·factor (the same
    /// polynomial at the new spacing), and the step with them.
    fn change_step(&mut self, factor: f64) {
        let m = self.dims.m();
        let order = self.order;
        let r = spacing_matrix(order, factor);
        let u = &self.coefficients.unit_spacing[order];
        let mut ru = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
        for k in 0..=order {
            for i in 1..=order {
                for l in 0..=order {
                    ru[k][i] += r[k][l] * u[l][i];
                }
            }
        }
        // row i of the new differences is Σ_k (R·U)[k][i] times row k of the old; row 0 stays
        let rows = (order + 1) * m;
        self.scratch[..rows].copy_from_slice(&self.diff[..rows]);
        for i in 1..=order {
            let row = &mut self.diff[i * m..(i + 1) * m];
            row.fill(0.0);
            for k in 0..=order {
                let old = &self.scratch[k * m..(k + 1) * m];
                for s in 0..m {
                    row[s] += ru[k][i] * old[s];
                }
            }
        }
        self.h *= factor;
        self.equal_steps = 0;
    }

    /// Applies the pending change, bounds the step by `max_step` and lands it on `t_stop`,
    /// in one rescaling of the differences. Returns the time the step ends at.
    fn plan_step(&mut self, t_stop: f64, max_step: f64) -> f64 {
        let mut factor = 1.0;
        if let Some((order, pending)) = self.pending.take() {
            self.order = order;
            factor = pending;
        }
        if self.h * factor > max_step {
            factor = max_step / self.h;
        }
        let roundoff = 1000.0 * f64::EPSILON * (self.t.abs() + self.h * factor);
        let lands = self.t + self.h * factor >= t_stop - roundoff;
        if lands {
            factor = (t_stop - self.t) / self.h;
        }
        if factor != 1.0 {
            self.change_step(factor);
        }
        if lands { t_stop } else { self.t + self.h }
    }

    /// Takes one accepted step towards `t_stop` (s), at most `max_step` (s) long.
    fn step(&mut self, t_stop: f64, max_step: f64) -> Result<(), SolveError> {
        if self.stats.steps >= self.options.max_steps {
            return Err(SolveError::TooManySteps {
                t: self.t,
                steps: self.stats.steps,
            });
        }
        let mut error_failures = 0;
        let mut newton_failures = 0;
        let mut t_new = self.plan_step(t_stop, max_step);
        let m = self.dims.m();
        loop {
            if self.h < self.min_step {
                return Err(self.failure(SolveError::StepSizeCollapse { t: self.t }));
            }
            let order = self.order;
            let alpha = self.coefficients.alpha[order];
            for s in 0..m {
                let mut y = 0.0;
                let mut psi = 0.0;
                for k in 0..=order {
                    let d = self.diff[k * m + s];
                    y += d;
                    psi += self.coefficients.gamma[k] * d;
                }
                self.y_predict[s] = y;
                self.psi[s] = psi / alpha;
                self.scale[s] = self.options.atol + self.options.rtol * y.abs();
            }
            let c = self.h / alpha;
            let Some(iterations) = self.newton(t_new, c) else {
                newton_failures += 1;
                self.stats.newton_failures += 1;
                if newton_failures > MAX_NEWTON_FAILURES {
                    return Err(self.failure(SolveError::NewtonFailures {
                        t: self.t,
                        failures: newton_failures,
                    }));
                }
                if !self.jacobian_current {
                    self.jacobian_age = usize::MAX;
                } else {
                    self.change_step(NEWTON_FAILURE_FACTOR);
                    t_new = self.t + self.h;
                }
                continue;
            };
            self.system.fault.set(None);
            let safety =
                0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iterations) as f64;
            for s in 0..m {
                self.scale[s] = self.options.atol + self.options.rtol * self.y_new[s].abs();
            }
            let error_const = self.coefficients.error[order];
            let error = self.norm(|s| error_const * self.correction[s]);
            if error.is_finite() && error <= 1.0 {
                self.accept(t_new, error, safety);
                return Ok(());
            }
            error_failures += 1;
            self.stats.error_test_failures += 1;
            if error_failures >= MAX_ERROR_TEST_FAILURES {
                return Err(self.failure(SolveError::ErrorTestFailures {
                    t: self.t,
                    failures: error_failures,
                }));
            }
            let factor = if error.is_finite() {
                (safety * error.powf(-1.0 / (order + 1) as f64)).max(MIN_FACTOR)
            } else {
                MIN_FACTOR
            };
            self.change_step(factor);
            t_new = self.t + self.h;
        }
    }

    /// A failed step is reported by the first fault of the equations since the last accepted
    /// step (NaN, an indefinite M), if there was one, else as `error`.
    fn failure(&self, error: SolveError) -> SolveError {
        self.system.take_fault().unwrap_or(error)
    }

    /// The weighted root mean square of `value(s)` over the states, by the current scale.
    fn norm(&self, value: impl Fn(usize) -> f64) -> f64 {
        rms(
            (0..self.dims.m()).map(|s| value(s) / self.scale[s]),
            self.dims.m(),
        )
    }

    /// The corrector: a modified Newton iteration on the NDF equation from the prediction.
    /// Returns the iterations it took, or `None` if it did not converge.
    fn newton(&mut self, t_new: f64, c: f64) -> Option<usize> {
        self.jacobian_current = false;
        let due = self.jacobian_age >= JACOBIAN_MAX_AGE
            && (c != self.lu_c || self.jacobian_age == usize::MAX);
        if due && !self.evaluate_jacobian(t_new) {
            return None;
        }
        if c != self.lu_c && !self.factor(c) {
            return None;
        }
        let m = self.dims.m();
        self.y_new.copy_from_slice(&self.y_predict);
        self.correction.fill(0.0);
        let mut previous: Option<f64> = None;
        for k in 0..NEWTON_MAXITER {
            self.stats.newton_iterations += 1;
            self.system.rhs(&self.y_new, t_new, &mut self.residual);
            if self.residual.iter().any(|v| !v.is_finite()) {
                return None;
            }
            for s in 0..m {
                self.residual[s] = c * self.residual[s] - self.psi[s] - self.correction[s];
            }
            self.solve_newton(c);
            let dy_norm = self.norm(|s| self.residual[s]);
            let rate = previous.map(|p| dy_norm / p);
            // converged when the remaining error, estimated from this iteration's rate (or
            // the last one seen while the factor was current, as CVODE does), is below the
            // tolerance: at rest the corrections are roundoff, whose rate means nothing
            let estimate = rate.unwrap_or(self.rate).min(1.0);
            let converged = dy_norm == 0.0
                || match rate {
                    Some(rate) if rate < 1.0 => rate / (1.0 - rate) * dy_norm < NEWTON_TOLERANCE,
                    _ => estimate * dy_norm < NEWTON_TOLERANCE,
                };
            if !converged
                && let Some(rate) = rate
                && (rate >= 1.0
                    || rate.powi((NEWTON_MAXITER - k) as i32) / (1.0 - rate) * dy_norm
                        > NEWTON_TOLERANCE)
            {
                return None;
            }
            for s in 0..m {
                self.y_new[s] += self.residual[s];
                self.correction[s] += self.residual[s];
            }
            if let Some(rate) = rate {
                self.rate = rate;
            }
            if converged {
                return Some(k + 1);
            }
            previous = Some(dy_norm);
        }
        None
    }

    /// The Jacobian blocks at the prediction; false on a fault of the equations.
    fn evaluate_jacobian(&mut self, t_new: f64) -> bool {
        self.system
            .jacobian_evals
            .set(self.system.jacobian_evals.get() + 1);
        let mut work = self.system.work.borrow_mut();
        let len = 2 * self.dims.n() + self.dims.k();
        self.system
            .jacobian_blocks(&self.y_predict[..len], t_new, &mut work);
        self.jac_q.copy_from_slice(&work.jac_q);
        self.jac_qd.copy_from_slice(&work.jac_qd);
        if self.dims.k() > 0 {
            self.force_z.copy_from_slice(&work.force_z);
            self.rate_q.copy_from_slice(&work.rate_q);
            self.rate_qd.copy_from_slice(&work.rate_qd);
            self.rate_z.copy_from_slice(&work.rate_z);
        }
        drop(work);
        self.jacobian_current = true;
        self.jacobian_age = 0;
        self.lu_c = f64::NAN;
        // a fault (M not positive definite, NaN) at a trial point fails this attempt, which a
        // shorter step may mend; it stays noted for the error if none does
        self.system.fault.get().is_none()
    }

    /// Factors S (see the module's documentation: I − c·M⁻¹B − c²·M⁻¹A without first-order
    /// states); false if it is singular.
    fn factor(&mut self, c: f64) -> bool {
        self.stats.linear_solver_setups += 1;
        let (n, k) = (self.dims.n(), self.dims.k());
        let nk = n + k;
        for i in 0..n {
            for j in 0..n {
                let identity = if i == j { 1.0 } else { 0.0 };
                self.lu[i * nk + j] =
                    identity - c * self.jac_qd[i * n + j] - c * c * self.jac_q[i * n + j];
            }
            for j in 0..k {
                self.lu[i * nk + n + j] = -c * self.force_z[i * k + j];
            }
        }
        for i in 0..k {
            for j in 0..n {
                self.lu[(n + i) * nk + j] =
                    -c * self.rate_qd[i * n + j] - c * c * self.rate_q[i * n + j];
            }
            for j in 0..k {
                let identity = if i == j { 1.0 } else { 0.0 };
                self.lu[(n + i) * nk + n + j] = identity - c * self.rate_z[i * k + j];
            }
        }
        self.rate = 1.0;
        let factored = lu_in_place(&mut self.lu, nk, &mut self.pivots);
        self.lu_c = if factored { c } else { f64::NAN };
        factored
    }

    /// Solves (I − c·J)·x = r in place in `residual`, block by block: (Δq̇, Δz) through S,
    /// then Δq = r₁ + c·Δq̇.
    fn solve_newton(&mut self, c: f64) {
        let (n, k) = (self.dims.n(), self.dims.k());
        for block in self.residual.chunks_exact_mut(2 * n + k) {
            // r₂ and r₃ are contiguous: (Δq̇, Δz) is solved in their place
            let (r1, r23) = block.split_at_mut(n);
            for i in 0..n {
                let row = &self.jac_q[i * n..(i + 1) * n];
                let a_r1: f64 = row.iter().zip(r1.iter()).map(|(a, r)| a * r).sum();
                r23[i] += c * a_r1;
            }
            for i in 0..k {
                let row = &self.rate_q[i * n..(i + 1) * n];
                let g_r1: f64 = row.iter().zip(r1.iter()).map(|(a, r)| a * r).sum();
                r23[n + i] += c * g_r1;
            }
            lu_solve(&self.lu, n + k, &self.pivots, r23);
            for i in 0..n {
                r1[i] += c * r23[i];
            }
        }
    }

    /// Accepts the step to `t_new` with error norm `error`: updates the differences and
    /// chooses the next order and step.
    fn accept(&mut self, t_new: f64, error: f64, safety: f64) {
        let m = self.dims.m();
        let order = self.order;
        self.stats.steps += 1;
        self.t = t_new;
        if self.jacobian_age != usize::MAX {
            self.jacobian_age += 1;
        }
        for s in 0..m {
            let d = self.correction[s];
            self.diff[(order + 2) * m + s] = d - self.diff[(order + 1) * m + s];
            self.diff[(order + 1) * m + s] = d;
        }
        for k in (0..=order).rev() {
            for s in 0..m {
                self.diff[k * m + s] += self.diff[(k + 1) * m + s];
            }
        }
        self.equal_steps += 1;
        if self.equal_steps < order + 1 {
            return;
        }
        let coefficients = &self.coefficients;
        let error_m = if order > 1 {
            self.norm(|s| coefficients.error[order - 1] * self.diff[order * m + s])
        } else {
            f64::INFINITY
        };
        let error_p = if order < MAX_ORDER {
            self.norm(|s| coefficients.error[order + 1] * self.diff[(order + 2) * m + s])
        } else {
            f64::INFINITY
        };
        let factors = [
            error_m.powf(-1.0 / order as f64),
            error.powf(-1.0 / (order + 1) as f64),
            error_p.powf(-1.0 / (order + 2) as f64),
        ];
        let mut best = 1;
        for i in [0, 2] {
            if factors[i] > factors[best] {
                best = i;
            }
        }
        let factor = (safety * factors[best]).min(MAX_FACTOR);
        self.pending = Some((order + best - 1, factor));
    }
}

/// The root mean square of `values` over `m` entries.
fn rms(values: impl Iterator<Item = f64>, m: usize) -> f64 {
    (values.map(|v| v * v).sum::<f64>() / m as f64).sqrt()
}

/// The matrix R of Shampine and Reichelt (1997) that maps differences at one spacing to
/// another `factor` times it: `R[i][j] = Π_{k=1..i} (k − 1 − factor·j)/k`, `R[0][j] = 1`.
fn spacing_matrix(order: usize, factor: f64) -> [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] {
    let mut r = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    r[0][..=order].fill(1.0);
    for i in 1..=order {
        for j in 1..=order {
            r[i][j] = r[i - 1][j] * (i as f64 - 1.0 - factor * j as f64) / i as f64;
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::sizes::{Dynamic, Fixed};
    use super::*;

    #[test]
    fn spacing_matrix_rescales_a_polynomial_exactly() {
        // y(t) = t³ sampled backwards from t = 1 at spacing h: its differences at spacing
        // h·factor after the change equal those computed directly
        let (h, factor, order) = (0.1, 0.37, 3);
        let differences = |h: f64| {
            let y: Vec<f64> = (0..=order).map(|k| (1.0 - k as f64 * h).powi(3)).collect();
            let mut d = vec![y.clone()];
            for j in 1..=order {
                let prev = &d[j - 1];
                d.push((0..=order - j).map(|k| prev[k] - prev[k + 1]).collect());
            }
            (0..=order).map(|j| d[j][0]).collect::<Vec<f64>>()
        };
        let before = differences(h);
        let r = spacing_matrix(order, factor);
        let u = spacing_matrix(order, 1.0);
        for i in 0..=order {
            let ru: Vec<f64> = (0..=order)
                .map(|k| (0..=order).map(|l| r[k][l] * u[l][i]).sum())
                .collect();
            let rescaled: f64 = (0..=order).map(|k| ru[k] * before[k]).sum();
            let direct = differences(h * factor)[i];
            assert!(
                (rescaled - direct).abs() < 1e-13,
                "row {i}: {rescaled} vs {direct}"
            );
        }
    }

    #[test]
    fn sizes_known_at_compile_time_change_no_bit() {
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        let model = crate::equations::compiled_model(compiled).unwrap();
        let prepared = crate::equations::Prepared::new(model.clone(), true).unwrap();
        let y0 = crate::simulate::initial_state(&model, &*prepared.dynamics);
        let t_eval = crate::simulate::sample_grid(0.3, 10_000.0);
        let pulse = |t: f64| crate::equations::BaseInput {
            a_x: model.pulse.acceleration(t),
            ..Default::default()
        };
        let options = SolverOptions::default();
        let breakpoints = crate::simulate::breakpoints(&model, &options);
        let stops = Stops::new(0.0, 0.3, &breakpoints, &options);
        let run = |fixed: bool| {
            let system = System::new(&*prepared.dynamics, &pulse, &[], true, &y0);
            let mut out = Output::new(&t_eval, 8, system.nroots);
            out.write_initial(&y0, &system);
            let last_t = Cell::new(0.0);
            let (stats, restarts) = if fixed {
                solve(Fixed::<4, 8>, &system, &options, &stops, &mut out, &last_t)
            } else {
                solve(
                    Dynamic { n: 4, k: 0, m: 8 },
                    &system,
                    &options,
                    &stops,
                    &mut out,
                    &last_t,
                )
            }
            .unwrap();
            out.finish(&system, stats, restarts)
        };
        let (fixed, dynamic) = (run(true), run(false));
        assert_eq!(fixed.stats, dynamic.stats);
        assert_eq!(fixed.y.len(), dynamic.y.len());
        assert!(
            fixed
                .y
                .iter()
                .zip(&dynamic.y)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        assert_eq!(fixed.events, dynamic.events);
        assert!(fixed.stats.restarts > 0, "the run crosses roots");
    }

    #[test]
    fn every_compiled_model_has_sizes_known_at_compile_time() {
        // what `integrate` chooses, for every model of the registry, with the size it has
        // when prepared to run
        struct KnownAtCompileTime;
        impl AtSizes for KnownAtCompileTime {
            type Output = bool;
            fn at<D: Dims>(self, _: D) -> bool {
                D::FIXED
            }
        }
        let fixed = |n: usize, m: usize| at_sizes(n, 0, m, KnownAtCompileTime);
        // a model with first-order states runs at sizes known at run time, whatever its n
        assert!(!at_sizes(4, 1, 9, KnownAtCompileTime), "k > 0");
        let mut largest = 0;
        for compiled in crate::equations::registry::MODELS {
            let model = crate::equations::compiled_model(compiled).unwrap();
            let prepared = crate::equations::Prepared::new(model, true).unwrap();
            assert!(!prepared.interpreted, "{} runs compiled", compiled.name);
            let (n, k) = (
                prepared.dynamics.layout().n(),
                prepared.dynamics.layout().k(),
            );
            if k > 0 {
                // with first-order states (muscles) the sizes are known at run time (above)
                continue;
            }
            assert!(fixed(n, 2 * n), "{}, alone", compiled.name);
            assert!(fixed(n, 4 * n), "{}, with one sensitivity", compiled.name);
            assert!(
                !fixed(n, 6 * n),
                "{}, with two sensitivities",
                compiled.name
            );
            largest = largest.max(n);
            // and its equations driven at T1, prepared for a run with a T1 motion
            if compiled.driven.is_some() {
                let mut model = crate::equations::compiled_model(compiled).unwrap();
                model.scenario.t1_motion = Some(whiplash_spec::model::T1Motion {
                    source: "test".into(),
                    t: vec![0.0, 1.0],
                    x: whiplash_spec::model::T1Signal::Acceleration(vec![0.0; 2]),
                    z: whiplash_spec::model::T1Signal::Acceleration(vec![0.0; 2]),
                    rot: vec![0.0; 2],
                    columns: ["x".into(), "z".into(), "rot".into()],
                    axes: whiplash_spec::model::T1Axes::Ground,
                });
                let prepared = crate::equations::Prepared::new(model, true).unwrap();
                assert!(!prepared.interpreted && prepared.dynamics.driven());
                let n = prepared.dynamics.layout().n();
                assert!(fixed(n, 2 * n), "{} driven at T1, alone", compiled.name);
                assert!(
                    fixed(n, 4 * n),
                    "{} driven, with one sensitivity",
                    compiled.name
                );
                largest = largest.max(n);
            }
        }
        assert!(largest > 0, "a compiled model");
        assert!(
            !fixed(largest + 1, 2 * (largest + 1)),
            "a size no model has"
        );
    }

    #[test]
    fn a_restarts_acceleration_rate_is_the_derivative_along_the_motion() {
        // q⃛ at a state in the middle of the crash against the central difference of q̈ along
        // (t, y) + δ·(1, ẏ), for the compiled model
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        let model = crate::equations::compiled_model(compiled).unwrap();
        let prepared = crate::equations::Prepared::new(model.clone(), true).unwrap();
        let pulse = |t: f64| crate::equations::BaseInput {
            a_x: model.pulse.acceleration(t),
            ..Default::default()
        };
        let y = [0.1, 0.3, 0.2, -0.1, 2.0, -3.0, 5.0, 1.0];
        let t = 0.04;
        let system = System::new(&*prepared.dynamics, &pulse, &[], true, &y);
        let zero_params = vec![0.0; prepared.dynamics.layout().parameters.len()];
        let mut ydot = [0.0; 8];
        system.rhs(&y, t, &mut ydot);
        let mut rate = [0.0; 4];
        system.acceleration_rate(&y, &ydot, t, 1e-7, &zero_params, &mut rate);
        let delta = 1e-6;
        let (mut plus, mut minus) = ([0.0; 8], [0.0; 8]);
        let shifted =
            |sign: f64| -> [f64; 8] { std::array::from_fn(|i| y[i] + sign * delta * ydot[i]) };
        system.rhs(&shifted(1.0), t + delta, &mut plus);
        system.rhs(&shifted(-1.0), t - delta, &mut minus);
        for i in 0..4 {
            let difference = (plus[4 + i] - minus[4 + i]) / (2.0 * delta);
            assert!(
                (rate[i] - difference).abs() <= 1e-7 * difference.abs().max(1.0),
                "q⃛[{i}]: {} against {difference}",
                rate[i]
            );
        }
    }

    #[test]
    fn a_restart_starts_from_the_quadratic_through_the_far_sides_derivatives() {
        // the restarted polynomial at t + s is y + s·ẏ + s²/2·ÿ, ÿ = (q̈, q⃛)
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        let model = crate::equations::compiled_model(compiled).unwrap();
        let prepared = crate::equations::Prepared::new(model.clone(), true).unwrap();
        let pulse = |t: f64| crate::equations::BaseInput {
            a_x: model.pulse.acceleration(t),
            ..Default::default()
        };
        let y = [0.1, 0.3, 0.2, -0.1, 2.0, -3.0, 5.0, 1.0];
        let t = 0.04;
        let system = System::new(&*prepared.dynamics, &pulse, &[], true, &y);
        let options = SolverOptions::default();
        let mut bdf = Bdf::new(&system, &options, Fixed::<4, 8>, 0.0, 0.3, 0.005).unwrap();
        bdf.restart(t, &y).unwrap();
        assert_eq!(bdf.order, 2);
        let mut ydot = [0.0; 8];
        system.rhs(&y, t, &mut ydot);
        let mut jerk = [0.0; 4];
        system.acceleration_rate(
            &y,
            &ydot,
            t,
            1e-7 * (t + bdf.h),
            &bdf.zero_params,
            &mut jerk,
        );
        let ydd: Vec<f64> = ydot[4..].iter().chain(&jerk).copied().collect();
        let s = 0.3 * bdf.h;
        let mut at = [0.0; 8];
        bdf.interpolate(t + s, &mut at);
        for i in 0..8 {
            let taylor = y[i] + s * ydot[i] + 0.5 * s * s * ydd[i];
            assert!(
                (at[i] - taylor).abs() <= 1e-12 * taylor.abs().max(1.0),
                "y[{i}]"
            );
        }
    }
}
