//! The method of a fit: projected Levenberg–Marquardt in scaled parameters, its tolerances
//! and the reasons it stops, and which parameters a Jacobian can identify; independent of
//! what the residuals are (the problem is a [`Scaled`]).

use crate::fit::FitError;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// A free parameter whose scaled Jacobian column norm is below this fraction of the largest
/// column's is unidentifiable (1).
pub const COLUMN_TOLERANCE: f64 = 1e-8;

/// The largest condition number (1) of the Gauss–Newton matrix JᵀJ, its columns normalised,
/// of the parameters that are fitted; beyond it the parameter that dominates the direction
/// of its smallest eigenvalue is unidentifiable.
pub const CONDITION_LIMIT: f64 = 1e12;

/// The step test (MINPACK's `lmder` `xtol`): the fit has converged when the step proposed at
/// the damping carried over, before any rejection, changes no scaled parameter by more than
/// this (1, relative to the start value) times 1 + the largest scaled parameter; looser than
/// MINPACK's √ε ≈ 1.5e-8 because every residual comes from a run at rtol 1e-6.
pub const STEP_TOLERANCE: f64 = 1e-7;

/// The gradient test (MINPACK's `lmder` `gtol`, SciPy's `least_squares` default value): the
/// fit has converged when the cosine of the angle between the residuals and every Jacobian
/// column that a bound does not block is at most this (1); met when r = 0 and at a minimum
/// on the bounds.
pub const GRADIENT_TOLERANCE: f64 = 1e-8;

/// The objective test's relative part (MINPACK's `lmder` `ftol`, the relative error desired
/// in the sum of squares): the fit has converged when the Gauss–Newton step, the largest
/// decrease the linear model allows, is predicted to reduce ½‖r‖² by at most this fraction
/// of it (1). Not MINPACK's √ε ≈ 1.5e-8: the runs, at rtol 1e-6, do not give ½‖r‖² better,
/// and near a minimum the model cannot reach exactly the exact sensitivities' gradient and
/// the computed objective disagree by a cosine of about 1e-3 (`docs/outputs.md`), a
/// predicted reduction of about 1e-6.
pub const OBJECTIVE_TOLERANCE: f64 = 1e-6;

/// The objective test's absolute part (levmar's `eps3` on ‖r‖²): the fit has converged when
/// ½‖r‖² is at most this (1); for least squares a channel whose relative misfit is about
/// 1.4e-6 root-mean-square, the runs' own accuracy; for the ISO/TS 18571 objective ratings
/// within about 1.4e-6 of 1.
pub const OBJECTIVE_FLOOR: f64 = 1e-12;

/// The damping λ beyond which an iteration stops looking for a decrease (1): the step is
/// then about 1/λ of the Gauss–Newton step's, long below [`STEP_TOLERANCE`], unless the
/// Jacobian is broken (not finite).
pub const DAMPING_LIMIT: f64 = 1e16;

/// Why a fit stopped, as `fit.json`'s `stop_reason` names it; the first three are the
/// convergence tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The gradient test ([`GRADIENT_TOLERANCE`]) was met: the residuals are orthogonal to
    /// every column of the Jacobian a bound does not block, or zero.
    GradientTolerance,
    /// The step test ([`STEP_TOLERANCE`]) was met: the step proposed before any rejection
    /// was negligible.
    StepTolerance,
    /// The objective test was met: the Gauss–Newton step is predicted to reduce ½‖r‖² by at
    /// most [`OBJECTIVE_TOLERANCE`] of it, or ½‖r‖² is at most [`OBJECTIVE_FLOOR`].
    ObjectiveTolerance,
    /// `max_iterations` steps were accepted without a test being met.
    IterationLimit,
    /// No step decreased ½‖r‖²: the damping grew until the step was negligible (or beyond
    /// [`DAMPING_LIMIT`]) with no convergence test met, and not every trial run failed.
    NoImprovingStep,
    /// No step decreased ½‖r‖² because every trial run of the last iteration failed (values
    /// the model rejects, a solve that fails).
    EveryTrialRunFailed,
    /// Every free parameter is unidentifiable: nothing was fitted.
    NothingIdentifiable,
}

impl StopReason {
    /// True for the convergence tests (gradient, step, objective).
    pub fn converged(self) -> bool {
        matches!(
            self,
            StopReason::GradientTolerance
                | StopReason::StepTolerance
                | StopReason::ObjectiveTolerance
        )
    }

    /// What it means, for the printed table.
    pub fn description(self) -> &'static str {
        match self {
            StopReason::GradientTolerance => "gradient tolerance met",
            StopReason::StepTolerance => "step tolerance met",
            StopReason::ObjectiveTolerance => "objective tolerance met",
            StopReason::IterationLimit => "iteration limit reached",
            StopReason::NoImprovingStep => "no step improves the objective",
            StopReason::EveryTrialRunFailed => "every trial run failed",
            StopReason::NothingIdentifiable => "no free parameter is identifiable",
        }
    }
}

/// ½‖r‖².
pub(super) fn half_square(r: &[f64]) -> f64 {
    0.5 * r.iter().map(|v| v * v).sum::<f64>()
}

/// The indices of `active` the Jacobian `jacobian` (one column each) can identify: columns
/// of norm at least [`COLUMN_TOLERANCE`] of the largest, then, while the normalised JᵀJ has a
/// condition number above [`CONDITION_LIMIT`], without the parameter with the largest
/// component in the eigenvector of its smallest eigenvalue.
pub fn identifiable(jacobian: &DMatrix<f64>) -> Vec<usize> {
    let norms: Vec<f64> = jacobian.column_iter().map(|c| c.norm()).collect();
    let largest = norms.iter().cloned().fold(0.0, f64::max);
    let mut kept: Vec<usize> = (0..norms.len())
        .filter(|&j| largest > 0.0 && norms[j] >= COLUMN_TOLERANCE * largest)
        .collect();
    while !kept.is_empty() {
        let mut normalised = DMatrix::zeros(jacobian.nrows(), kept.len());
        for (k, &j) in kept.iter().enumerate() {
            normalised.set_column(k, &(jacobian.column(j) / norms[j]));
        }
        let eigen = (normalised.transpose() * &normalised).symmetric_eigen();
        let (mut min, mut max) = (0, 0);
        for k in 0..kept.len() {
            if eigen.eigenvalues[k] < eigen.eigenvalues[min] {
                min = k;
            }
            if eigen.eigenvalues[k] > eigen.eigenvalues[max] {
                max = k;
            }
        }
        let smallest = eigen.eigenvalues[min].max(0.0);
        if smallest * CONDITION_LIMIT >= eigen.eigenvalues[max] {
            break;
        }
        let vector = eigen.eigenvectors.column(min);
        let worst = (0..kept.len())
            .max_by(|&a, &b| vector[a].abs().total_cmp(&vector[b].abs()))
            .unwrap_or(0);
        kept.remove(worst);
    }
    kept
}

/// Where Levenberg–Marquardt stopped.
pub(super) struct Minimum {
    /// The scaled parameters.
    pub(super) x: Vec<f64>,
    /// ½‖r‖² there.
    pub(super) objective: f64,
    /// The accepted steps.
    pub(super) iterations: usize,
    /// Why it stopped.
    pub(super) stop: StopReason,
}

/// What [`levenberg_marquardt`] needs of a problem in scaled parameters x: residuals, their
/// Jacobian and the bounds.
pub(super) trait Scaled {
    /// The residuals at `x`; an error is a run that failed (a value the model rejects).
    fn residuals_at(&self, x: &[f64]) -> Result<Vec<f64>, FitError>;
    /// The Jacobian at `x` in the columns `active`, `rows` rows.
    fn jacobian(&self, x: &[f64], active: &[usize], rows: usize) -> Result<DMatrix<f64>, FitError>;
    /// Scaled parameter `j` moved to `value` from `current`, projected onto its bounds.
    fn project_one(&self, j: usize, value: f64, current: f64) -> f64;
    /// The bounds of scaled parameter `j`, (LO, HI).
    fn bounds(&self, j: usize) -> (f64, f64);
}

/// The first-order view of ½‖r‖² at an iterate, for the gradient and objective tests.
struct Slope {
    /// The largest cosine between the residuals and a Jacobian column whose descent direction
    /// is not blocked, as MINPACK's `lmder` measures the gradient for its `gtol` test; 0 when
    /// r = 0 or every direction is blocked, NaN when the Jacobian is not finite.
    cosine: f64,
    /// The reduction of ½‖r‖² that the Gauss–Newton step in those columns predicts,
    /// ½·gᵀ(JᵀJ)⁻¹g, a fraction of ½‖r‖² (1); infinite when JᵀJ cannot be factored.
    predicted: f64,
}

/// The [`Slope`] at `x` (residuals `r`, their `jacobian` in the columns `active`): a column
/// is blocked when its parameter sits on a bound that the descent direction −Jᵀr points past.
fn slope(
    problem: &impl Scaled,
    x: &[f64],
    r: &[f64],
    jacobian: &DMatrix<f64>,
    active: &[usize],
) -> Slope {
    let residual = DVector::from_column_slice(r);
    let norm = residual.norm();
    if norm == 0.0 {
        return Slope {
            cosine: 0.0,
            predicted: 0.0,
        };
    }
    let gradient = jacobian.transpose() * &residual;
    let free: Vec<usize> = (0..active.len())
        .filter(|&k| {
            let (lo, hi) = problem.bounds(active[k]);
            let x = x[active[k]];
            !((x <= lo && gradient[k] > 0.0) || (x >= hi && gradient[k] < 0.0))
        })
        .collect();
    let mut cosine = 0.0f64;
    for &k in &free {
        let column_norm = jacobian.column(k).norm();
        if column_norm > 0.0 || column_norm.is_nan() {
            // NaN (a broken Jacobian) propagates, so no test is met on it
            let c = gradient[k].abs() / (column_norm * norm);
            cosine = if c.is_nan() { f64::NAN } else { cosine.max(c) };
        }
    }
    let columns = DMatrix::from_fn(r.len(), free.len(), |i, k| jacobian[(i, free[k])]);
    let g = DVector::from_fn(free.len(), |k, _| gradient[free[k]]);
    let mut normal = columns.transpose() * &columns;
    let floor = normal.diagonal().max() * 1e-12;
    for k in 0..free.len() {
        normal[(k, k)] = normal[(k, k)].max(floor);
    }
    let predicted = match normal.cholesky() {
        Some(cholesky) => 0.5 * g.dot(&cholesky.solve(&g)) / (0.5 * norm * norm),
        None if free.is_empty() => 0.0,
        None => f64::INFINITY,
    };
    Slope { cosine, predicted }
}

/// Projected Levenberg–Marquardt in the columns `active` from `x` (residuals `r`, their
/// `jacobian` in those columns), at most `max_iterations` accepted steps, as [`fit`]
/// describes it; it stops at the first of the tests [`StopReason`] lists that is met.
pub(super) fn levenberg_marquardt(
    problem: &impl Scaled,
    mut x: Vec<f64>,
    mut r: Vec<f64>,
    mut jacobian: DMatrix<f64>,
    active: &[usize],
    max_iterations: usize,
) -> Result<Minimum, FitError> {
    let mut f = half_square(&r);
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let stop = loop {
        if active.is_empty() {
            break StopReason::NothingIdentifiable;
        }
        let Slope { cosine, predicted } = slope(problem, &x, &r, &jacobian, active);
        if cosine <= GRADIENT_TOLERANCE {
            break StopReason::GradientTolerance;
        }
        if f <= OBJECTIVE_FLOOR || predicted <= OBJECTIVE_TOLERANCE {
            break StopReason::ObjectiveTolerance;
        }
        if iterations >= max_iterations {
            break StopReason::IterationLimit;
        }
        let residual = DVector::from_column_slice(&r);
        let gradient = jacobian.transpose() * &residual;
        let normal = jacobian.transpose() * &jacobian;
        let diagonal_floor = normal.diagonal().max() * 1e-12;
        // the trials of this iteration that did not decrease ½‖r‖², and those whose run failed
        let (mut rejected, mut failed) = (0, 0);
        // the last rejected trial and whether its run failed: an open bound's limit can make
        // the next the same point, which need not run again
        let mut previous: Option<(Vec<f64>, bool)> = None;
        let stalled = |rejected, failed| {
            if rejected > 0 && failed == rejected {
                StopReason::EveryTrialRunFailed
            } else {
                StopReason::NoImprovingStep
            }
        };
        let accepted = loop {
            if lambda > DAMPING_LIMIT {
                break Err(stalled(rejected, failed));
            }
            let mut damped = normal.clone();
            for k in 0..active.len() {
                damped[(k, k)] += lambda * normal[(k, k)].max(diagonal_floor);
            }
            let Some(cholesky) = damped.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let step = cholesky.solve(&(-&gradient));
            if step.iter().any(|v| !v.is_finite()) {
                lambda *= 10.0;
                continue;
            }
            let mut trial = x.clone();
            for (k, &j) in active.iter().enumerate() {
                trial[j] = problem.project_one(j, x[j] + step[k], x[j]);
            }
            // the step's size, but for what a bound it sits on blocks: the limit of an open
            // bound does not shrink it, so a parameter creeping towards 0 has not converged
            let size = active
                .iter()
                .enumerate()
                .map(|(k, &j)| {
                    let (lo, hi) = problem.bounds(j);
                    let blocked = (x[j] <= lo && step[k] < 0.0) || (x[j] >= hi && step[k] > 0.0);
                    if blocked { 0.0 } else { step[k].abs() }
                })
                .fold(0.0, f64::max);
            let largest = x.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            if size <= STEP_TOLERANCE * (1.0 + largest) {
                // the step at the damping carried over, before any rejection, is negligible:
                // x is where the method leads; after rejections, the damping made it so
                break Err(if rejected == 0 {
                    StopReason::StepTolerance
                } else {
                    stalled(rejected, failed)
                });
            }
            if let Some((point, run_failed)) = &previous
                && *point == trial
            {
                failed += usize::from(*run_failed);
                rejected += 1;
                lambda *= 10.0;
                continue;
            }
            // A run that fails (a value the model rejects), or whose Jacobian's runs fail,
            // counts as no decrease.
            let result = problem.residuals_at(&trial);
            let run_failed = match result {
                Ok(trial_r) if half_square(&trial_r) < f => {
                    // at the iteration limit too, so that a last step that converged says so
                    match problem.jacobian(&trial, active, trial_r.len()) {
                        Ok(trial_jacobian) => break Ok((trial, trial_r, trial_jacobian)),
                        Err(_) => true,
                    }
                }
                Ok(_) => false,
                Err(_) => true,
            };
            failed += usize::from(run_failed);
            previous = Some((trial, run_failed));
            rejected += 1;
            lambda *= 10.0;
        };
        (x, r, jacobian) = match accepted {
            Ok(accepted) => accepted,
            Err(stop) => break stop,
        };
        f = half_square(&r);
        lambda = (lambda / 10.0).max(1e-12);
        iterations += 1;
    };
    Ok(Minimum {
        x,
        objective: f,
        iterations,
        stop,
    })
}
