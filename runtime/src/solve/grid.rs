//! What every method shares: the checks of a solve's arguments, its stop times and step cap,
//! and the output grid being filled with the root crossings found.

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::system::System;
use super::{RootEvent, Sensitivity, SolveError, SolverOptions, SolverStats, Trajectory};
use crate::equations::Dynamics;
use crate::equations::dynamics::BaseInput;

/// One solve as [`super::integrate_with_sensitivities`] was asked for it.
pub(super) struct Problem<'a> {
    pub(super) dynamics: &'a dyn Dynamics,
    pub(super) base: &'a dyn Fn(f64) -> BaseInput,
    pub(super) breakpoints: &'a [f64],
    pub(super) y0: &'a [f64],
    pub(super) t_eval: &'a [f64],
    pub(super) options: &'a SolverOptions,
    pub(super) sensitivities: &'a [Sensitivity<'a>],
}

impl<'a> Problem<'a> {
    /// The first and last output times (s).
    pub(super) fn span(&self) -> (f64, f64) {
        (self.t_eval[0], self.t_eval[self.t_eval.len() - 1])
    }

    /// The equations of the solve.
    pub(super) fn system(&self) -> System<'a> {
        System::new(
            self.dynamics,
            self.base,
            self.sensitivities,
            self.options.restart_at_roots,
            self.y0,
        )
    }
}

/// Runs `solve`, turning a panic inside the model or the solver into
/// [`SolveError::Solver`] at the last time `last_t` (s) recorded.
pub(super) fn caught<T>(
    last_t: &Cell<f64>,
    solve: impl FnOnce() -> Result<T, SolveError>,
) -> Result<T, SolveError> {
    catch_unwind(AssertUnwindSafe(solve)).unwrap_or_else(|payload| {
        let cause = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        Err(SolveError::Solver {
            t: last_t.get(),
            cause: format!("panic: {cause}"),
        })
    })
}

/// The trajectory of a solve over an interval of no length: y0 at every time.
pub(super) fn constant(problem: &Problem<'_>) -> Trajectory {
    let system = problem.system();
    let mut out = Output::new(problem.t_eval, system.nstates(), system.nroots);
    out.write_initial(problem.y0, &system);
    for k in 1..problem.t_eval.len() {
        out.write(k, problem.y0, &system);
    }
    out.finish(&system, SolverStats::default(), 0)
}

/// Checks the arguments of a solve of a state of `len` values (2n + k) with `sensitivities`
/// sensitivities.
pub(super) fn validate(
    len: usize,
    sensitivities: usize,
    y0: &[f64],
    t_eval: &[f64],
    options: &SolverOptions,
) -> Result<(), SolveError> {
    let invalid = |msg: String| Err(SolveError::InvalidInput(msg));
    let m = len * (1 + sensitivities);
    if y0.len() != m {
        return invalid(format!(
            "y0 has {} values, expected (2n + k)·(1 + sensitivities) = {m}",
            y0.len(),
        ));
    }
    if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
        return invalid(format!("y0[{i}] is not finite"));
    }
    if t_eval.is_empty() {
        return invalid("t_eval is empty".to_string());
    }
    if let Some(i) = t_eval.iter().position(|v| !v.is_finite()) {
        return invalid(format!("t_eval[{i}] is not finite"));
    }
    if let Some(i) = t_eval.windows(2).position(|w| w[1] < w[0]) {
        return invalid(format!("t_eval decreases at index {}", i + 1));
    }
    if let Some(h) = options.max_step.filter(|h| h.is_nan() || *h <= 0.0) {
        return invalid(format!("max_step must be positive, got {h}"));
    }
    if !(options.rtol > 0.0 && options.atol > 0.0) {
        return invalid(format!(
            "tolerances must be positive (rtol {}, atol {})",
            options.rtol, options.atol
        ));
    }
    Ok(())
}

/// The times a solve stops at exactly, and its largest step.
pub(super) struct Stops {
    /// The breakpoints strictly inside (t0, t_end), sorted and without duplicates, then t_end (s).
    pub(super) times: Vec<f64>,
    /// Largest step (s): [`SolverOptions::max_step`], or 1/20 of the shortest interval between
    /// successive stop times.
    pub(super) max_step: f64,
}

impl Stops {
    /// The stop times of a solve from `t0` to `t_end` (s, `t_end > t0`) through `breakpoints`.
    pub(super) fn new(t0: f64, t_end: f64, breakpoints: &[f64], options: &SolverOptions) -> Self {
        let span = t_end - t0;
        let guard = 1e-12 * span;
        let mut times: Vec<f64> = breakpoints
            .iter()
            .copied()
            .filter(|&b| b.is_finite() && b > t0 + guard && b < t_end - guard)
            .collect();
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() <= guard);
        times.push(t_end);
        let max_step = options.max_step.unwrap_or_else(|| {
            let mut shortest = span;
            let mut previous = t0;
            for &stop in &times {
                shortest = shortest.min(stop - previous);
                previous = stop;
            }
            shortest / 20.0
        });
        Self { times, max_step }
    }
}

/// The output grid being filled, and the root crossings found.
pub(super) struct Output<'a> {
    pub(super) t_eval: &'a [f64],
    m: usize,
    y: Vec<f64>,
    /// Next sample to write.
    pub(super) col: usize,
    pub(super) events: Vec<RootEvent>,
    /// Grid detection: last non-zero sign of each root function and the time it was seen.
    last_sign: Vec<(f64, f64)>,
    g: Vec<f64>,
}

impl<'a> Output<'a> {
    pub(super) fn new(t_eval: &'a [f64], m: usize, nroots: usize) -> Self {
        Self {
            t_eval,
            m,
            y: vec![0.0; t_eval.len() * m],
            col: 0,
            events: Vec::new(),
            last_sign: vec![(0.0, 0.0); nroots],
            g: vec![0.0; nroots],
        }
    }

    pub(super) fn write_initial(&mut self, y0: &[f64], system: &System<'_>) {
        self.y[..self.m].copy_from_slice(y0);
        system.roots(y0, self.t_eval[0], &mut self.g);
        for (s, &g) in self.last_sign.iter_mut().zip(&self.g) {
            *s = (self.t_eval[0], g);
        }
        self.col = 1;
    }

    /// Writes sample k; without the solver's root finder, detects crossings between samples.
    /// Returns false if the sample is not finite.
    pub(super) fn write(&mut self, k: usize, y: &[f64], system: &System<'_>) -> bool {
        self.fill(k, system, |row| row.copy_from_slice(y))
    }

    /// Writes sample k by `write_row` into its row of the grid, then as [`Output::write`].
    pub(super) fn fill(
        &mut self,
        k: usize,
        system: &System<'_>,
        write_row: impl FnOnce(&mut [f64]),
    ) -> bool {
        let row = &mut self.y[k * self.m..(k + 1) * self.m];
        write_row(row);
        let finite = row.iter().all(|v| v.is_finite());
        if system.use_roots || self.g.is_empty() {
            return finite;
        }
        let t = self.t_eval[k];
        system.roots(&self.y[k * self.m..(k + 1) * self.m], t, &mut self.g);
        for (i, (&g, last)) in self.g.iter().zip(self.last_sign.iter_mut()).enumerate() {
            if g == 0.0 || !g.is_finite() {
                continue;
            }
            let (t_last, g_last) = *last;
            if crosses(g_last, g) {
                // secant estimate of the crossing between the two samples
                let tc = t_last + (t - t_last) * g_last / (g_last - g);
                self.events.push(RootEvent {
                    t: tc,
                    root: i,
                    rising: g > 0.0,
                });
            }
            *last = (t, g);
        }
        finite
    }

    pub(super) fn finish(
        mut self,
        system: &System<'_>,
        mut stats: SolverStats,
        restarts: usize,
    ) -> Trajectory {
        // grid detection finds crossings sample by sample, their secant times can interleave
        self.events.sort_by(|a, b| a.t.total_cmp(&b.t));
        stats.rhs_evals = system.rhs_evals.get();
        stats.jacobian_evals = system.jacobian_evals.get();
        stats.jac_mul_evals = system.jac_mul_evals.get();
        stats.root_evals = system.root_evals.get();
        stats.restarts = restarts;
        Trajectory {
            t: self.t_eval.to_vec(),
            y: self.y,
            events: self.events,
            stats,
        }
    }
}

/// A sign change of a root function from `a` to `b`, from one side to the other: a value of
/// exactly 0 is on neither side, and a non-finite one on none.
pub(super) fn crosses(a: f64, b: f64) -> bool {
    a != 0.0 && b != 0.0 && a.is_finite() && b.is_finite() && (a > 0.0) != (b > 0.0)
}

/// Record the root `index` located at `t`, and any other root function that crossed with it
/// (values `before` at the start of the step, `at` the root).
pub(super) fn record_crossings(
    events: &mut Vec<RootEvent>,
    t: f64,
    index: usize,
    before: &[f64],
    at: &[f64],
) {
    for (i, (&g0, &g1)) in before.iter().zip(at).enumerate() {
        if i == index || crosses(g0, g1) {
            events.push(RootEvent {
                t,
                root: i,
                rising: g0 < 0.0,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_in_a_solve_is_an_error_at_the_last_time() {
        let last_t = Cell::new(0.25);
        let result: Result<(), SolveError> = caught(&last_t, || panic!("boom"));
        assert_eq!(
            result,
            Err(SolveError::Solver {
                t: 0.25,
                cause: "panic: boom".to_string()
            })
        );
        let error = SolveError::StepSizeCollapse { t: 0.1 };
        assert_eq!(caught(&last_t, || Err::<(), _>(error.clone())), Err(error));
        assert_eq!(caught(&last_t, || Ok(7)), Ok(7));
    }
}
