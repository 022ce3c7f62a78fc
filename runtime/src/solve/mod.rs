//! Integration: a [`Dynamics`] model solved by the product's own BDF (the default) or by one
//! of diffsol's methods.
//!
//! A model is `M(q)·q̈ = f(b(t), q, q̇, z)`, `ż = g(b(t), q, q̇, z)` with n link angles q (rad),
//! k first-order states z (activations, reflex lags; none for most models) and the base input
//! b(t) ([`BaseInput`]: the pulse, or T1's motion). It is integrated as the first-order system
//! y = (q, q̇, z), ẏ = (q̇, M⁻¹f, g), with a dense analytic Jacobian, for k = 0
//! `∂ẏ/∂y = [[0, I], [M⁻¹·A, M⁻¹·B]]` where A and B come from [`Dynamics::jacobian`], and the
//! blocks of z from [`Dynamics::rate_jacobian`].
//!
//! [`Method::Bdf`] (`bdf.rs`) is written for these equations: it solves its Newton systems
//! through their n×n Schur complement and allocates nothing per step. For diffsol's methods
//! the equations are a custom type implementing diffsol's `OdeEquations` /
//! `NonLinearOpJacobian` traits (`adapter.rs`; it and `driver.rs` are the only files that
//! name diffsol), so the solver calls `jacobian_inplace`, which writes the dense matrix
//! directly. The mass matrix is factored by a small in-place Cholesky on buffers allocated
//! once per solve: the right-hand side and the Jacobian do not allocate.
//!
//! Kinks of the right-hand side are handled two ways:
//! - the pulse breakpoints are stop times, so no step straddles the end of the pulse, and the
//!   step is bounded ([`SolverOptions::max_step`]) so that no step jumps over the pulse;
//! - the sign changes of [`Dynamics::roots`] are located within the step that crosses them
//!   (by the default BDF on its interpolating polynomial, by diffsol's root finder for its
//!   methods) and the integration restarts from the root (see
//!   [`SolverOptions::restart_at_roots`]).
//!
//! Output is interpolated on the caller's grid from the solver's dense output.

mod adapter;
mod bdf;
mod driver;
mod grid;
mod linalg;
mod options;
mod system;

pub use linalg::{Workspace, accelerations, sample, sample_rows, tangent_accelerations};
pub use options::{
    Method, RootEvent, Sensitivity, SolverOptions, SolverStats, Trajectory, UnknownMethod,
};

use crate::equations::Dynamics;
pub use crate::equations::dynamics::BaseInput;
pub use crate::error::SolveError;

/// Integrates `dynamics` from `y0 = (q (rad), q̇ (rad/s))` at `t_eval[0]` to the last time of
/// `t_eval` (s, non-decreasing), returning the state at every time of `t_eval`.
///
/// `base(t)` is the base input at time t (s): for the seat-driven equations the sled
/// acceleration a_v (m/s²) as its `a_x`, for those driven at T1 T1's motion; `breakpoints`
/// (s) are the times where it has a kink (those outside the interval are ignored); the integration stops
/// exactly at each. Root crossings of [`Dynamics::roots`] are returned as events (see
/// [`SolverOptions::restart_at_roots`]). Allocates once per call; the right-hand side and
/// Jacobian evaluations do not allocate.
///
/// Never panics: every failure is a [`SolveError`] (a panic inside the model or the solver is
/// caught and returned as [`SolveError::Solver`]).
pub fn integrate(
    dynamics: &dyn Dynamics,
    base: &dyn Fn(f64) -> BaseInput,
    breakpoints: &[f64],
    y0: &[f64],
    t_eval: &[f64],
    options: &SolverOptions,
) -> Result<Trajectory, SolveError> {
    integrate_with_sensitivities(dynamics, base, breakpoints, y0, t_eval, options, &[])
}

/// [`integrate`] with forward sensitivities: the derivatives `s = ∂q/∂p` along each
/// direction of `sensitivities`, integrated with the state as `M·s̈ = δR` (see
/// [`Dynamics::force_tangent`]) under the same error control.
///
/// `y0` is the state `(q, q̇, z)` followed by each sensitivity's initial `(s, ṡ, s_z)` (2n + k
/// each), and
/// each sample of the trajectory is laid out the same way. The right-hand side is continuous
/// at the roots and the breakpoints, so the sensitivities are too: a restart re-evaluates
/// their derivatives like the state's.
pub fn integrate_with_sensitivities(
    dynamics: &dyn Dynamics,
    base: &dyn Fn(f64) -> BaseInput,
    breakpoints: &[f64],
    y0: &[f64],
    t_eval: &[f64],
    options: &SolverOptions,
    sensitivities: &[Sensitivity<'_>],
) -> Result<Trajectory, SolveError> {
    let len = dynamics.layout().state_len();
    grid::validate(len, sensitivities.len(), y0, t_eval, options)?;
    let problem = grid::Problem {
        dynamics,
        base,
        breakpoints,
        y0,
        t_eval,
        options,
        sensitivities,
    };
    if t_eval[t_eval.len() - 1] <= t_eval[0] {
        return Ok(grid::constant(&problem));
    }
    match options.method {
        Method::Bdf => bdf::integrate(&problem),
        Method::DiffsolBdf | Method::Esdirk34 | Method::TrBdf2 => driver::integrate(&problem),
    }
}

#[cfg(test)]
mod tests;

/// The state at `at` (s), a moment less than an output interval after the state
/// `y` = (q, q̇, z) at `t` (s) with no kink of the equations between them: q's Taylor
/// polynomial to third order, q̇'s and z's to second, from q̈, q⃛, ż and z̈ at `t` (q⃛ and z̈
/// from the generated tangents of the forces and the rates along the motion, as a restart
/// takes them). Over a sample interval h its error is of order h⁴·q⁽⁴⁾ in q, h³·q⁽⁴⁾ in q̇ and
/// h³·z⃛ in z, below the solver's own; it spares a solve.
pub fn state_ahead(
    dynamics: &dyn Dynamics,
    base: &dyn Fn(f64) -> BaseInput,
    t: f64,
    y: &[f64],
    at: f64,
) -> Result<Vec<f64>, SolveError> {
    let (n, k) = (dynamics.layout().n(), dynamics.layout().k());
    let len = 2 * n + k;
    let y = &y[..len];
    let system = system::System::new(dynamics, base, &[], false, y);
    let mut ydot = vec![0.0; len];
    system.rhs(y, t, &mut ydot);
    let mut second = vec![0.0; n + k];
    let s = at - t;
    let zero_params = vec![0.0; dynamics.layout().parameters.len()];
    let dt = 1e-7 * (t.abs() + s);
    system.acceleration_rate(y, &ydot, t, dt, &zero_params, &mut second);
    if let Some(fault) = system.take_fault() {
        return Err(fault);
    }
    let mut ahead = vec![0.0; len];
    for i in 0..n {
        let (q, qd, qdd, qddd) = (y[i], y[n + i], ydot[n + i], second[i]);
        ahead[i] = q + s * (qd + s * (qdd / 2.0 + s * qddd / 6.0));
        ahead[n + i] = qd + s * (qdd + s * qddd / 2.0);
    }
    for i in 0..k {
        let (z, zd, zdd) = (y[2 * n + i], ydot[2 * n + i], second[n + i]);
        ahead[2 * n + i] = z + s * (zd + s * zdd / 2.0);
    }
    if ahead.iter().any(|v| !v.is_finite()) {
        return Err(SolveError::NonFinite {
            t: at,
            what: "state",
        });
    }
    Ok(ahead)
}
