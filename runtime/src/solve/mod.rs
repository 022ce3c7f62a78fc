//! Integration: a [`Dynamics`](crate::equations::Dynamics) model solved with diffsol.
//!
//! A model is `M(q)·q̈ = f(a_v(t), q, q̇)` with n link angles q (rad). It is integrated as the
//! first-order system y = (q, q̇), ẏ = (q̇, M⁻¹f), with a dense analytic Jacobian
//! `∂ẏ/∂y = [[0, I], [M⁻¹·A, M⁻¹·B]]` where A and B come from [`Dynamics::jacobian`](crate::equations::Dynamics::jacobian).
//!
//! This is the only module that names diffsol: the equations are a custom type implementing
//! diffsol's `OdeEquations` / `NonLinearOpJacobian` traits, so the solver calls
//! `jacobian_inplace`, which writes the dense matrix directly (no Jacobian–vector products, no
//! sparsity detection). The mass matrix is factored by a small in-place Cholesky on buffers
//! allocated once per solve: the right-hand side and the Jacobian do not allocate.
//!
//! Kinks of the right-hand side are handled two ways:
//! - the pulse breakpoints are stop times, so no step straddles the end of the pulse, and the
//!   step is bounded ([`SolverOptions::max_step`]) so that no step jumps over the pulse;
//! - the sign changes of [`Dynamics::roots`](crate::equations::Dynamics::roots) are located by diffsol's root finder and the
//!   integration restarts from the root (see [`SolverOptions::restart_at_roots`]).
//!
//! Output is interpolated on the caller's grid from the solver's dense output.

mod adapter;
mod driver;
mod grid;
mod linalg;
mod options;
mod system;

pub use driver::{integrate, integrate_with_sensitivities};
pub use linalg::{Workspace, accelerations, factor_and_solve, sample, tangent_accelerations};
pub use options::{
    Method, RootEvent, Sensitivity, SolveError, SolverOptions, SolverStats, Trajectory,
    UnknownMethod,
};

#[cfg(test)]
mod tests;
