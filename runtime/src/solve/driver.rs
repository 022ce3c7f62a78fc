//! The integration driver: builds the solver, steps it through the stop times, locates the
//! roots, restarts at them and fills the output grid from the dense output.

use std::cell::Cell;

use diffsol::{
    DiffsolError, NalgebraContext, NalgebraLU, OdeBuilder, OdeSolverMethod, OdeSolverStopReason,
    Vector, error::OdeSolverError,
};

use super::adapter::{Mat, Model, Vec64};
use super::grid::{Output, Problem, Stops, caught, record_crossings};
use super::{Method, SolveError, SolverOptions, SolverStats, Trajectory};

type Lu = NalgebraLU<f64>;

/// Integrates as [`super::integrate_with_sensitivities`] documents, with one of diffsol's
/// methods; the arguments are already validated and `t_eval` spans a positive interval.
pub(super) fn integrate(from: &Problem<'_>) -> Result<Trajectory, SolveError> {
    let (t0, t_end) = from.span();
    let options = from.options;
    let model = Model {
        system: from.system(),
        ctx: NalgebraContext::default(),
    };
    let mut problem = OdeBuilder::<Mat>::new()
        .t0(t0)
        .rtol(options.rtol)
        .atol([options.atol])
        .build_from_eqn(model)
        .map_err(|e| solver_error(e, t0))?;
    problem.ode_options.max_number_timesteps = options.max_steps;
    let span = t_end - t0;
    // a step this short on the solve's time scale means the integration has failed
    problem.ode_options.min_timestep = (1e-14 * span).max(f64::EPSILON);
    let model = &problem.eqn;
    let system = &model.system;

    let mut out = Output::new(from.t_eval, system.nstates(), system.nroots);
    out.write_initial(from.y0, system);
    let stops = Stops::new(t0, t_end, from.breakpoints, options);

    let last_t = Cell::new(t0);
    let ctx = Ctx {
        stops: &stops,
        options,
        last_t: &last_t,
    };
    // `Method::Bdf` is the product's own and never comes here (`super::integrate` sends it to
    // `bdf.rs`); it is matched with diffsol's BDF to keep the match total
    let (stats, restarts) = caught(&last_t, || match options.method {
        Method::DiffsolBdf | Method::Bdf => {
            let solver = problem.bdf::<Lu>().map_err(|e| fault_or(model, e, t0))?;
            drive(solver, &ctx, &mut out)
        }
        Method::Esdirk34 => {
            let solver = problem
                .esdirk34::<Lu>()
                .map_err(|e| fault_or(model, e, t0))?;
            drive(solver, &ctx, &mut out)
        }
        Method::TrBdf2 => {
            let solver = problem
                .tr_bdf2::<Lu>()
                .map_err(|e| fault_or(model, e, t0))?;
            drive(solver, &ctx, &mut out)
        }
    })?;
    Ok(out.finish(system, stats, restarts))
}

/// Maps a diffsol error to a [`SolveError`].
fn solver_error(e: DiffsolError, t: f64) -> SolveError {
    match e {
        DiffsolError::OdeSolverError(OdeSolverError::TooManyTimesteps { time, num_steps }) => {
            SolveError::TooManySteps {
                t: time,
                steps: num_steps,
            }
        }
        DiffsolError::OdeSolverError(OdeSolverError::StepSizeTooSmall { time }) => {
            SolveError::StepSizeCollapse { t: time }
        }
        DiffsolError::OdeSolverError(OdeSolverError::TooManyErrorTestFailures {
            time,
            num_failures,
        }) => SolveError::ErrorTestFailures {
            t: time,
            failures: num_failures,
        },
        DiffsolError::OdeSolverError(OdeSolverError::TooManyNonlinearSolverFailures {
            time,
            num_failures,
        }) => SolveError::NewtonFailures {
            t: time,
            failures: num_failures,
        },
        other => SolveError::Solver {
            t,
            cause: other.to_string().to_lowercase(),
        },
    }
}

/// A failed step is reported by its first fault (NaN, indefinite M) if there was one.
fn fault_or(model: &Model<'_>, e: DiffsolError, t: f64) -> SolveError {
    model
        .system
        .take_fault()
        .unwrap_or_else(|| solver_error(e, t))
}

struct Ctx<'a> {
    /// The stop times, and the largest step, enforced with intermediate stop times.
    stops: &'a Stops,
    options: &'a SolverOptions,
    last_t: &'a Cell<f64>,
}

/// Steps `solver` through the stop times, writing the output grid and handling roots.
///
/// One loop over diffsol's stop reasons: the stop time, the last state and the root values
/// it carries from step to step are what the three branches share, so it stays one piece.
fn drive<'p, 'm: 'p, S>(
    mut solver: S,
    ctx: &Ctx<'_>,
    out: &mut Output<'_>,
) -> Result<(SolverStats, usize), SolveError>
where
    S: OdeSolverMethod<'p, Model<'m>>,
{
    let model: &'p Model<'m> = &solver.problem().eqn;
    let m = model.system.nstates();
    let nroots = model.system.nroots;
    let t_eval = out.t_eval;
    let mut ybuf = Vec64::zeros(m, model.ctx);
    let mut dybuf = vec![0.0; m];
    // the state at the start of the current step, whose root values (those the solver's root
    // finder compares with) are computed only when a root is found; and the values at a root
    let mut y_last = model.system.y0.to_vec();
    let mut t_last = out.t_eval[0];
    let mut g_last = vec![0.0; nroots];
    let mut g_root = vec![0.0; nroots];
    let mut restarts = 0;
    // index of the next breakpoint or final time
    let mut stop = 0;
    // the stop time set in the solver (NaN: none): `ctx.stops.times[stop]`, or an intermediate
    // time that bounds the next step by `ctx.stops.max_step`
    let mut current_stop = f64::NAN;
    let roundoff = |t: f64, h: f64| 1000.0 * f64::EPSILON * (t.abs() + h.abs());

    // writes every sample at or before `t_limit` from the solver's interpolant
    let write_until = |solver: &S, out: &mut Output<'_>, ybuf: &mut Vec64, t_limit: f64| {
        while out.col < t_eval.len() && t_eval[out.col] <= t_limit {
            let t = t_eval[out.col];
            solver
                .interpolate_inplace(t, ybuf)
                .map_err(|e| solver_error(e, t))?;
            if !out.write(out.col, ybuf.batch_as_slice(0), &model.system) {
                return Err(SolveError::NonFinite { t, what: "state" });
            }
            out.col += 1;
        }
        Ok(())
    };

    loop {
        let t = solver.state().t;
        let h = solver.state().h.abs();
        ctx.last_t.set(t);
        // diffsol has no maximum step: a stop time shortens a step that would be too long
        // (BDF rescales its history to the shorter step, it does not restart)
        let target = ctx.stops.times[stop];
        let wanted = if h > ctx.stops.max_step && t + ctx.stops.max_step < target - roundoff(t, h) {
            t + ctx.stops.max_step
        } else {
            target
        };
        if wanted != current_stop {
            solver
                .set_stop_time(wanted)
                .map_err(|e| solver_error(e, t))?;
            current_stop = wanted;
        }
        let reason = solver
            .step()
            .map_err(|e| fault_or(model, e, solver.state().t))?;
        model.system.fault.set(None);
        match reason {
            OdeSolverStopReason::InternalTimestep => {
                write_until(&solver, out, &mut ybuf, solver.state().t)?;
                if model.system.use_roots {
                    y_last.copy_from_slice(solver.state().y.batch_as_slice(0));
                    t_last = solver.state().t;
                }
            }
            OdeSolverStopReason::TstopReached => {
                let t = solver.state().t;
                write_until(&solver, out, &mut ybuf, t)?;
                let reached_target = current_stop == target;
                // the solver unsets a stop time once reached
                current_stop = f64::NAN;
                if reached_target {
                    if stop + 1 == ctx.stops.times.len() {
                        break;
                    }
                    if ctx.options.restart_at_breakpoints {
                        restart(&mut solver, model, t, &mut dybuf)?;
                        restarts += 1;
                    }
                    stop += 1;
                }
                if model.system.use_roots {
                    y_last.copy_from_slice(solver.state().y.batch_as_slice(0));
                    t_last = solver.state().t;
                }
            }
            OdeSolverStopReason::RootFound(t_root, index) => {
                write_until(&solver, out, &mut ybuf, t_root)?;
                solver
                    .interpolate_inplace(t_root, &mut ybuf)
                    .map_err(|e| solver_error(e, t_root))?;
                model
                    .system
                    .roots(ybuf.batch_as_slice(0), t_root, &mut g_root);
                model.system.roots(&y_last, t_last, &mut g_last);
                record_crossings(&mut out.events, t_root, index, &g_last, &g_root);
                y_last.copy_from_slice(ybuf.batch_as_slice(0));
                t_last = t_root;
                // continue from the root: the next step starts on the far side of the kink
                restart(&mut solver, model, t_root, &mut dybuf)?;
                restarts += 1;
                let h = solver.state().h;
                if (current_stop - t_root).abs() <= roundoff(t_root, h) {
                    // the root is at the stop time, which counts as reached (the solver would
                    // refuse to restart with a stop time at its current time)
                    if current_stop == target {
                        if stop + 1 == ctx.stops.times.len() {
                            let y = solver.state().y.batch_as_slice(0).to_vec();
                            while out.col < t_eval.len() {
                                if !out.write(out.col, &y, &model.system) {
                                    return Err(SolveError::NonFinite {
                                        t: t_root,
                                        what: "state",
                                    });
                                }
                                out.col += 1;
                            }
                            break;
                        }
                        stop += 1;
                    }
                    let next = ctx.stops.times[stop];
                    solver
                        .set_stop_time(next)
                        .map_err(|e| solver_error(e, t_root))?;
                    current_stop = next;
                }
            }
        }
    }
    let s = solver.get_statistics();
    let stats = SolverStats {
        steps: s.number_of_steps,
        error_test_failures: s.number_of_error_test_failures,
        newton_iterations: s.number_of_nonlinear_solver_iterations,
        newton_failures: s.number_of_nonlinear_solver_fails,
        linear_solver_setups: s.number_of_linear_solver_setups,
        ..Default::default()
    };
    Ok((stats, restarts))
}

/// Pins the solver at `t` (within its last step) and restarts it there, with ẏ re-evaluated
/// on the far side of the kink.
fn restart<'p, 'm: 'p, S>(
    solver: &mut S,
    model: &Model<'m>,
    t: f64,
    dy: &mut [f64],
) -> Result<(), SolveError>
where
    S: OdeSolverMethod<'p, Model<'m>>,
{
    solver.state_mut_back(t).map_err(|e| solver_error(e, t))?;
    model.system.rhs(solver.state().y.batch_as_slice(0), t, dy);
    if let Some(fault) = model.system.take_fault() {
        return Err(fault);
    }
    solver
        .state_mut()
        .dy
        .batch_as_mut_slice(0)
        .copy_from_slice(dy);
    Ok(())
}
