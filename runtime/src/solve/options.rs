//! What a solve is asked for and what it gives back: the method, tolerances, statistics,
//! the sampled trajectory and the errors.

use std::fmt;
use std::str::FromStr;

use crate::base::choice::{Choice, Named};
use serde::Serialize;

/// An implicit integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// Variable-order (1–5) BDF in NDF form, as in `ode15s`, written for these equations: its
    /// Newton systems are solved through their n×n Schur complement (`"bdf"`).
    #[default]
    Bdf,
    /// diffsol's variable-order (1–5) BDF, the same method in a generic implementation
    /// (`"diffsol-bdf"`).
    DiffsolBdf,
    /// diffsol's ESDIRK3(4): a 4-stage, third-order singly diagonally implicit Runge–Kutta
    /// method with an embedded error estimate (`"esdirk34"`).
    Esdirk34,
    /// diffsol's TR-BDF2: a second-order, L-stable one-step method (`"tr-bdf2"`).
    TrBdf2,
}

impl Choice for Method {
    const WHAT: &'static str = "solver method";
    const CHOICES: &'static [Named<Method>] = &[
        Named {
            name: "bdf",
            value: Method::Bdf,
            help: "variable-order BDF written for these equations (the default)",
        },
        Named {
            name: "diffsol-bdf",
            value: Method::DiffsolBdf,
            help: "diffsol's variable-order BDF",
        },
        Named {
            name: "esdirk34",
            value: Method::Esdirk34,
            help: "diffsol's third-order ESDIRK3(4)",
        },
        Named {
            name: "tr-bdf2",
            value: Method::TrBdf2,
            help: "diffsol's second-order TR-BDF2",
        },
    ];
}

impl Method {
    /// Every method, in the order of the enum.
    pub const ALL: [Method; 4] = [
        Method::Bdf,
        Method::DiffsolBdf,
        Method::Esdirk34,
        Method::TrBdf2,
    ];

    /// The method's name as parsed by [`FromStr`] (`bdf`, `diffsol-bdf`, `esdirk34`,
    /// `tr-bdf2`), from [`Choice::CHOICES`].
    pub fn name(self) -> &'static str {
        Choice::name(self)
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.pad(self.name())
    }
}

/// The name given to [`Method::from_str`] is none of `bdf`, `diffsol-bdf`, `esdirk34`,
/// `tr-bdf2`.
pub type UnknownMethod = crate::base::choice::Unknown;

impl FromStr for Method {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::parse(s)
    }
}

/// How to integrate.
///
/// The default is BDF at rtol 1e-6, atol 1e-8, restarting at roots: on a 3-link neck model
/// under a 100 ms pulse this gives angles to about 1e-6 rad and rates to about 2e-4 rad/s
/// (1e-5 of their peak) for some 650 steps.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// Integration method.
    pub method: Method,
    /// Relative tolerance of the local error test (dimensionless).
    pub rtol: f64,
    /// Absolute tolerance of the local error test, on every state: angles (rad) and angular
    /// velocities (rad/s).
    pub atol: f64,
    /// Maximum number of accepted steps over the whole solve, restarts included.
    pub max_steps: usize,
    /// Locate the sign changes of [`Dynamics::roots`](crate::equations::Dynamics::roots) with the solver's root finder and restart
    /// the integration from each root. When false, the solver steps over the kinks and
    /// crossings are only detected between output samples (their times are then linear
    /// interpolations between two samples).
    pub restart_at_roots: bool,
    /// Restart the integration (BDF back to order 1) at each pulse breakpoint. Off by default:
    /// the breakpoints are always stop times, so no step straddles one either way.
    pub restart_at_breakpoints: bool,
    /// Largest step (s). `None` chooses 1/20 of the shortest of the solve's span and the
    /// intervals between breakpoints. Without a bound, a solve that starts at rest takes its
    /// first step across the whole pulse (the forcing is only sampled at the step's end, where
    /// the half-sine is back to zero) and never sees it.
    pub max_step: Option<f64>,
    /// Stop at every kink of the drive (each sample of a table pulse or of a T1 motion, no two
    /// within an output interval), as the reference of the default rule, which integrates
    /// across the kinks of a densely sampled stretch (`simulate::breakpoints`). Off by default.
    pub stop_at_every_kink: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            method: Method::Bdf,
            rtol: 1e-6,
            atol: 1e-8,
            max_steps: 1_000_000,
            restart_at_roots: true,
            restart_at_breakpoints: false,
            max_step: None,
            stop_at_every_kink: false,
        }
    }
}

/// Work counters of one solve.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct SolverStats {
    /// Accepted steps.
    pub steps: usize,
    /// Right-hand side evaluations (each one `mass_and_force` call and a Cholesky solve).
    pub rhs_evals: usize,
    /// Dense Jacobian evaluations (each one `mass_and_force` and one `jacobian` call).
    pub jacobian_evals: usize,
    /// Jacobian–vector products requested by the solver (expected to stay 0).
    pub jac_mul_evals: usize,
    /// Root-function evaluations requested by the solver's root finder.
    pub root_evals: usize,
    /// Steps rejected by the local error test.
    pub error_test_failures: usize,
    /// Newton iterations.
    pub newton_iterations: usize,
    /// Newton convergence failures.
    pub newton_failures: usize,
    /// Factorisations of the Newton matrix.
    pub linear_solver_setups: usize,
    /// Restarts of the integration (at roots and, if enabled, at breakpoints).
    pub restarts: usize,
}

/// A sign change of one of the model's root functions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RootEvent {
    /// Time of the crossing (s).
    pub t: f64,
    /// Index of the root function, in the order of [`crate::equations::dynamics::Layout::roots`].
    pub root: usize,
    /// True when the function went from negative to positive.
    pub rising: bool,
}

/// One forward sensitivity integrated with the state: the derivative of the state along a
/// direction in the parameters (see [`integrate_with_sensitivities`](super::integrate_with_sensitivities)).
pub struct Sensitivity<'a> {
    /// δp, in the order of [`Layout::parameters`](crate::equations::Layout::parameters).
    pub params: Vec<f64>,
    /// δa_v(t): the pulse's derivative along the direction (m/s² per unit of it) at t (s).
    pub pulse: &'a dyn Fn(f64) -> f64,
}

impl std::fmt::Debug for Sensitivity<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sensitivity")
            .field("params", &self.params)
            .finish_non_exhaustive()
    }
}

/// The solution on the output grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    /// Output times (s), a copy of `t_eval`.
    pub t: Vec<f64>,
    /// States, row-major: sample k is `y[k*m .. (k+1)*m] = (q (rad), q̇ (rad/s), z)`, 2n + k
    /// values, followed by each sensitivity's `(s, ṡ, s_z)` when integrated with them
    /// (m = (2n + k)·(1 + sensitivities)).
    pub y: Vec<f64>,
    /// Every root crossing, in time order.
    pub events: Vec<RootEvent>,
    /// Work counters.
    pub stats: SolverStats,
}

impl Trajectory {
    /// Number of states per sample: 2n + k, and as many more per sensitivity.
    pub fn nstates(&self) -> usize {
        self.y.len().checked_div(self.t.len()).unwrap_or(0)
    }

    /// State (q, q̇, z) of sample k, its sensitivities after it.
    pub fn sample(&self, k: usize) -> &[f64] {
        let m = self.nstates();
        &self.y[k * m..(k + 1) * m]
    }
}
