//! `whiplash._whiplash`: the Python extension module, a thin binding over the `whiplash`
//! library.
//!
//! Every function here converts Python arguments into the library's types, calls the same
//! library functions as the command line (`runtime/src/main.rs`) with the same defaults,
//! and converts the results back; nothing is computed here. The Python package
//! (`python/whiplash/__init__.py`) wraps these functions into the documented API: the
//! `Run` class, pandas data frames, keyword defaults.
//!
//! The GIL is released around every simulation, so other Python threads run meanwhile, and
//! a sweep runs on the rayon pool of all cores (or `threads`).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyList};
use std::path::PathBuf;
use std::str::FromStr;
use whiplash::compare::{self, ChannelPair};
use whiplash::equations::Prepared;
use whiplash::equations::registry::{DEFAULT_MODEL, MODELS};
use whiplash::error::{RunError, SensitivityError};
use whiplash::request::{self, Settings};
use whiplash::simulate;
use whiplash::solve::SolverOptions;
use whiplash::study::{Shard, Sweep};

mod arguments;
mod errors;

use arguments::{
    assignments, filters, float_bytes, in_pool, load, pool, scenario_model, settings,
    solver_options, vary_specs, warn,
};
use errors::{
    Diagnostic, ModelError, SimulationError, chain, compare_error, fit_error, in_context,
    json_error, run_error, sensitivity_error, spec_error, sweep_error,
};

// ---- functions ----

/// The names of the compiled-in models, the default first.
#[pyfunction]
fn models() -> Vec<&'static str> {
    let mut names: Vec<&str> = MODELS.iter().map(|m| m.name).collect();
    names.sort_by_key(|&n| n != DEFAULT_MODEL);
    names
}

/// Each parameter of `model` as (path, value in SI, SI unit), as `whiplash params` lists them.
#[pyfunction]
#[pyo3(signature = (model = DEFAULT_MODEL))]
fn params(py: Python<'_>, model: &str) -> PyResult<Vec<(String, f64, String)>> {
    let model = load(py, model, None)?;
    Ok(model
        .parameters()
        .into_iter()
        .map(|p| (p.path, p.value, p.dimension.to_string()))
        .collect())
}

/// Check a model file: its one-line summary, or `ModelError` with every diagnostic.
#[pyfunction]
fn check(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    match whiplash_spec::load(&path) {
        Ok(model) => Ok(model.summary()),
        Err(error) => Err(spec_error(py, chain(&error), &error)),
    }
}

/// One run, as `whiplash simulate`: (t bytes, [(name, unit, bytes)], summary JSON, whether
/// the model ran through the interpreter).
#[pyfunction(name = "simulate")]
#[pyo3(signature = (model, pulse, delta_v, pulse_duration, backset, awareness, head_restraint, set, solver, rtol, atol, cfc))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn simulate_run<'py>(
    py: Python<'py>,
    model: &str,
    pulse: Option<&str>,
    delta_v: Option<&Bound<'py, PyAny>>,
    pulse_duration: Option<&Bound<'py, PyAny>>,
    backset: Option<&Bound<'py, PyAny>>,
    awareness: Option<&Bound<'py, PyAny>>,
    head_restraint: Option<bool>,
    set: Option<&Bound<'py, PyAny>>,
    solver: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cfc: Option<&Bound<'py, PyAny>>,
) -> PyResult<(
    Bound<'py, PyByteArray>,
    Vec<(String, String, Bound<'py, PyByteArray>)>,
    String,
    bool,
)> {
    let settings = settings(
        py,
        delta_v,
        pulse_duration,
        backset,
        awareness,
        head_restraint,
        set,
    )?;
    let model = scenario_model(py, model, pulse, &settings)?;
    let options = solver_options(solver, rtol, atol)?;
    let filters = filters(cfc)?;
    let (simulation, summary, interpreted) = py
        .detach(|| {
            let prepared = Prepared::new(model, true)?;
            let simulation = simulate::simulate_filtered(&prepared, &options, &filters)?;
            let summary = whiplash::criteria::summarize(&prepared.model, &simulation)?;
            Ok((simulation, summary, prepared.interpreted))
        })
        .map_err(|e: RunError| run_error(&e))?;
    let summary = serde_json::to_string(&summary).map_err(json_error)?;
    let channels = simulation
        .channels
        .iter()
        .zip(&simulation.columns)
        .filter(|(c, _)| !c.auxiliary)
        .map(|(c, column)| Ok((c.name.clone(), c.unit.clone(), float_bytes(py, column)?)))
        .collect::<PyResult<_>>()?;
    Ok((
        float_bytes(py, &simulation.t)?,
        channels,
        summary,
        interpreted,
    ))
}

/// A sweep, as `whiplash sweep`, its rows kept in memory: (column names, columns), each
/// column a bytearray of f64 (NaN for an empty cell) or a list.
#[pyfunction]
#[pyo3(signature = (vary, model, pulse, set, solver, rtol, atol, cfc, threads, progress))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    vary: &Bound<'py, PyAny>,
    model: &str,
    pulse: Option<&str>,
    set: Option<&Bound<'py, PyAny>>,
    solver: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cfc: Option<&Bound<'py, PyAny>>,
    threads: Option<usize>,
    progress: bool,
) -> PyResult<(Vec<String>, Vec<Bound<'py, PyAny>>)> {
    let set = Settings {
        set: assignments(py, set)?,
        ..Settings::default()
    };
    let model = scenario_model(py, model, pulse, &set)?;
    let specs = vary_specs(&model, vary)?;
    let options = solver_options(solver, rtol, atol)?;
    let filters = filters(cfc)?;
    let pool = pool(threads)?;
    let source = model.name.clone();
    let sweep = py
        .detach(|| Sweep::new(model, &source, &specs, options)?.with_filters(filters))
        .map_err(|e| sweep_error(&e))?;
    let names = sweep.columns.names();
    let axes = sweep.grid.axes.len();
    let numbers = names.len() - axes - 5;
    let mut run = Vec::new();
    let mut points = vec![Vec::new(); axes];
    let mut status = Vec::new();
    let mut error = Vec::new();
    let mut values = vec![Vec::new(); numbers];
    let mut steps = Vec::new();
    let mut rhs_evals = Vec::new();
    let mut seen = 0usize;
    let outcome = py.detach(|| {
        in_pool(&pool, || {
            sweep.for_each_row(None, progress, |row| {
                run.push(row.run);
                for (column, v) in points.iter_mut().zip(&row.point) {
                    column.push(*v);
                }
                status.push(row.status());
                // The error cell exactly as sweep.csv writes it (one line).
                error.push(
                    row.error
                        .as_ref()
                        .map(|_| row.csv_fields()[axes + 2].clone()),
                );
                for (column, v) in values.iter_mut().zip(&row.numbers) {
                    column.push(v.unwrap_or(f64::NAN));
                }
                steps.push(row.steps);
                rhs_evals.push(row.rhs_evals);
                seen += 1;
                // Ctrl-C in Python stops a long sweep between runs.
                if seen % 64 == 0 {
                    Python::attach(|py| py.check_signals())?;
                }
                Ok::<(), PyErr>(())
            })
        })
    });
    outcome?;
    let mut columns: Vec<Bound<'py, PyAny>> = Vec::with_capacity(names.len());
    columns.push(PyList::new(py, run)?.into_any());
    for column in &points {
        columns.push(float_bytes(py, column)?.into_any());
    }
    columns.push(PyList::new(py, status)?.into_any());
    columns.push(PyList::new(py, error)?.into_any());
    for column in &values {
        columns.push(float_bytes(py, column)?.into_any());
    }
    columns.push(PyList::new(py, steps)?.into_any());
    columns.push(PyList::new(py, rhs_evals)?.into_any());
    Ok((names, columns))
}

fn channel_pairs(channels: &[String]) -> PyResult<Vec<ChannelPair>> {
    channels
        .iter()
        .map(|c| {
            ChannelPair::from_str(c).map_err(|e| PyValueError::new_err(format!("channel {c}: {e}")))
        })
        .collect()
}

/// `whiplash compare`: the comparison as `compare.json` holds it (JSON), written to `out`
/// with the overlays when given.
#[pyfunction(name = "compare")]
#[pyo3(signature = (reference, channels, model, pulse, delta_v, pulse_duration, backset, awareness, head_restraint, set, cfc, run, out))]
#[allow(clippy::too_many_arguments)]
fn compare_run<'py>(
    py: Python<'py>,
    reference: PathBuf,
    channels: Vec<String>,
    model: &str,
    pulse: Option<&str>,
    delta_v: Option<&Bound<'py, PyAny>>,
    pulse_duration: Option<&Bound<'py, PyAny>>,
    backset: Option<&Bound<'py, PyAny>>,
    awareness: Option<&Bound<'py, PyAny>>,
    head_restraint: Option<bool>,
    set: Option<&Bound<'py, PyAny>>,
    cfc: Option<&Bound<'py, PyAny>>,
    run: Option<PathBuf>,
    out: Option<PathBuf>,
) -> PyResult<String> {
    let settings = settings(
        py,
        delta_v,
        pulse_duration,
        backset,
        awareness,
        head_restraint,
        set,
    )?;
    let filters = filters(cfc)?;
    if let Some(dir) = &run {
        compare::check_recorded_run(dir, &settings, pulse, &filters)
            .map_err(|e| compare_error("", &e))?;
    }
    let model = scenario_model(py, model, pulse, &settings)?;
    let pairs = channel_pairs(&channels)?;
    let iso = whiplash::measured::iso_channels(&model);
    let comparison = py.detach(|| {
        let model_curves = match &run {
            Some(dir) => {
                whiplash::measured::read_curves(&dir.join("channels.csv")).map_err(|e| {
                    SimulationError::new_err(format!("--run {}: {}", dir.display(), chain(&e)))
                })?
            }
            None => {
                // compare runs with the default solver options, as the command line does
                let prepared = Prepared::new(model, true).map_err(|e| run_error(&e))?;
                let simulation =
                    simulate::simulate_filtered(&prepared, &SolverOptions::default(), &filters)
                        .map_err(|e| run_error(&e))?;
                compare::model_curves(&simulation)
            }
        };
        let context = format!("comparing with {}", reference.display());
        let comparison = compare::compare(&model_curves, &reference, &pairs, &iso)
            .map_err(|e| compare_error(&context, &e))?;
        if let Some(dir) = &out {
            let context = format!("writing the comparison to {}", dir.display());
            whiplash::present::files::write_comparison(dir, &comparison)
                .map_err(|e| compare_error(&context, &e))?;
        }
        Ok::<_, PyErr>(comparison)
    })?;
    serde_json::to_string(&comparison).map_err(json_error)
}

/// `whiplash fit`: the result as `fit.json` holds it (JSON), written to `out` with
/// `fitted.yaml` and the overlays when given.
#[pyfunction]
#[pyo3(signature = (reference, channels, free, model, pulse, delta_v, pulse_duration, backset, awareness, head_restraint, set, solver, rtol, atol, cfc, objective, max_iterations, out))]
#[allow(clippy::too_many_arguments)]
fn fit<'py>(
    py: Python<'py>,
    reference: PathBuf,
    channels: Vec<String>,
    free: Vec<String>,
    model: &str,
    pulse: Option<&str>,
    delta_v: Option<&Bound<'py, PyAny>>,
    pulse_duration: Option<&Bound<'py, PyAny>>,
    backset: Option<&Bound<'py, PyAny>>,
    awareness: Option<&Bound<'py, PyAny>>,
    head_restraint: Option<bool>,
    set: Option<&Bound<'py, PyAny>>,
    solver: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cfc: Option<&Bound<'py, PyAny>>,
    objective: &str,
    max_iterations: usize,
    out: Option<PathBuf>,
) -> PyResult<String> {
    use whiplash::fit::{self, FitSettings, Objective};
    let settings = settings(
        py,
        delta_v,
        pulse_duration,
        backset,
        awareness,
        head_restraint,
        set,
    )?;
    let model = scenario_model(py, model, pulse, &settings)?;
    let free = free
        .iter()
        .map(|spec| fit::parse_free(spec, &model))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| fit_error("", &e))?;
    let objective = Objective::from_str(objective)
        .map_err(|e| PyValueError::new_err(format!("objective: {e}")))?;
    let fit_settings = FitSettings {
        objective,
        max_iterations,
        options: solver_options(solver, rtol, atol)?,
        filters: filters(cfc)?,
    };
    let pairs = channel_pairs(&channels)?;
    let result = py.detach(|| {
        let context = format!("fitting to {}", reference.display());
        let result = fit::fit(&model, &reference, &pairs, &free, &fit_settings)
            .map_err(|e| fit_error(&context, &e))?;
        if let Some(dir) = &out {
            let context = format!("writing the fit to {}", dir.display());
            whiplash::present::files::write_fit(dir, &result)
                .map_err(|e| fit_error(&context, &e))?;
        }
        Ok::<_, PyErr>(result)
    })?;
    serde_json::to_string(&result).map_err(json_error)
}

/// `whiplash sensitivity --global`: the design run as a sweep into `out` and the indices
/// computed from it, or from the complete table in `from_dir`; `sobol.csv`'s text, or
/// `None` for a shard (whose table is merged and analysed later).
#[pyfunction]
#[pyo3(signature = (vary, samples, model, pulse, solver, rtol, atol, cfc, shard, resamples, out, from_dir, progress))]
#[allow(clippy::too_many_arguments)]
fn sensitivity_global<'py>(
    py: Python<'py>,
    vary: Vec<String>,
    samples: Option<usize>,
    model: &str,
    pulse: Option<&str>,
    solver: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cfc: Option<&Bound<'py, PyAny>>,
    shard: Option<&str>,
    resamples: usize,
    out: Option<PathBuf>,
    from_dir: Option<PathBuf>,
    progress: bool,
) -> PyResult<Option<String>> {
    use whiplash::sensitivity::{self, Study, sobol::Bootstrap};
    use whiplash::study::{Format, RunSettings, read_sweep_file};
    if resamples == 0 {
        return Err(PyValueError::new_err("resamples: must be at least 1"));
    }
    let bootstrap = Bootstrap {
        resamples,
        ..Bootstrap::default()
    };
    // refused before a design runs, not after
    bootstrap.check().map_err(|e| sensitivity_error(&e))?;
    let shard = shard
        .map(|s| s.parse::<Shard>().map_err(|e| sweep_error(&e)))
        .transpose()?;
    let (dir, model) = match from_dir {
        Some(dir) => {
            let file = read_sweep_file(&dir).map_err(|e| sweep_error(&e))?;
            // the roles name the output channels; without the model, the default names serve
            let model = request::resolve(&file.model_source).ok().map(|(m, _)| m);
            (dir, model)
        }
        None => {
            let out = out.ok_or_else(|| PyValueError::new_err("out: a directory is required"))?;
            let samples = samples
                .filter(|&n| n >= 2)
                .ok_or_else(|| PyValueError::new_err("samples: at least 2 are required"))?;
            let source = model.to_string();
            let model = load(py, model, pulse)?;
            warn(py, &model, pulse)?;
            let options = solver_options(solver, rtol, atol)?;
            let filters = filters(cfc)?;
            let study = py.detach(|| {
                let mut study = Study::new(model, &source, &vary, samples, options)
                    .map_err(|e| sensitivity_error(&e))?;
                study.sweep = study
                    .sweep
                    .with_filters(filters)
                    .map_err(|e| sweep_error(&e))?;
                let settings = RunSettings {
                    format: Format::Csv,
                    shard,
                    progress,
                };
                let context = format!("running the design into {}", out.display());
                study
                    .sweep
                    .run(&out, settings)
                    .map_err(|e| SimulationError::new_err(in_context(&context, chain(&e))))?;
                Ok::<_, PyErr>(study)
            })?;
            if shard.is_some() {
                return Ok(None);
            }
            (out, Some(study.sweep.base))
        }
    };
    py.detach(|| {
        let context = format!("computing the indices from {}", dir.display());
        let results = sensitivity::analyse(&dir, model.as_ref(), &bootstrap)
            .map_err(|e| SimulationError::new_err(in_context(&context, chain(&e))))?;
        sensitivity::write(&dir, &results).map_err(|e| sensitivity_error(&e))?;
        String::from_utf8(sensitivity::sobol_csv(&results))
            .map(Some)
            .map_err(|e| SimulationError::new_err(e.to_string()))
    })
}

/// `whiplash sensitivity` (local): the exact sensitivities as `sensitivity.csv` holds them
/// (CSV text), written to `out` with the tornado charts when given.
#[pyfunction]
#[pyo3(signature = (params, model, pulse, delta_v, pulse_duration, backset, awareness, head_restraint, set, solver, rtol, atol, cfc, out))]
#[allow(clippy::too_many_arguments)]
fn sensitivity_local<'py>(
    py: Python<'py>,
    params: Vec<String>,
    model: &str,
    pulse: Option<&str>,
    delta_v: Option<&Bound<'py, PyAny>>,
    pulse_duration: Option<&Bound<'py, PyAny>>,
    backset: Option<&Bound<'py, PyAny>>,
    awareness: Option<&Bound<'py, PyAny>>,
    head_restraint: Option<bool>,
    set: Option<&Bound<'py, PyAny>>,
    solver: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
    cfc: Option<&Bound<'py, PyAny>>,
    out: Option<PathBuf>,
) -> PyResult<String> {
    use whiplash::sensitivity::local;
    let settings = settings(
        py,
        delta_v,
        pulse_duration,
        backset,
        awareness,
        head_restraint,
        set,
    )?;
    let model = scenario_model(py, model, pulse, &settings)?;
    let options = solver_options(solver, rtol, atol)?;
    let filters = filters(cfc)?;
    let parameters = local::parameters(&model, &params).map_err(|e| match e {
        SensitivityError::UnknownParameter { .. } | SensitivityError::NotDifferentiable { .. } => {
            PyValueError::new_err(chain(&e))
        }
        _ => sensitivity_error(&e),
    })?;
    let csv = py.detach(|| {
        let prepared = Prepared::new(model, true).map_err(|e| run_error(&e))?;
        let result = local::local(&prepared, &options, &filters, parameters).map_err(|e| {
            SimulationError::new_err(in_context("computing the sensitivities", chain(&e)))
        })?;
        if let Some(dir) = &out {
            local::write(dir, &result).map_err(|e| {
                SimulationError::new_err(in_context(
                    &format!("writing the sensitivities to {}", dir.display()),
                    chain(&e),
                ))
            })?;
        }
        Ok::<_, PyErr>(local::sensitivity_csv(&result))
    })?;
    String::from_utf8(csv).map_err(|e| SimulationError::new_err(e.to_string()))
}

/// The command line's allocator, for the same sweep speed (see the `whiplash` binary): Rust's
/// allocations only; Python's objects keep Python's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The extension module `whiplash._whiplash`.
#[pymodule]
fn _whiplash(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("DEFAULT_MODEL", DEFAULT_MODEL)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Diagnostic>()?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(compare_run, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    // One function per sensitivity mode; the Python package maps `method` to it.
    m.add_function(wrap_pyfunction!(sensitivity_global, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity_local, m)?)?;
    Ok(())
}
