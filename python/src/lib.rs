//! `whiplash._whiplash`: the Python extension module, a thin binding over the `whiplash`
//! library.
//!
//! Each command here takes its request as JSON text, the Python keywords as its keys (the
//! package builds it), reads it into the library's request type, calls the command's
//! library function (`whiplash::command`), the very one the command line calls, and
//! converts the outcome back; nothing is computed here. The Python package
//! (`python/whiplash/__init__.py`) wraps these functions into the documented API: the `Run`
//! class, pandas data frames, keyword defaults.
//!
//! The GIL is released around every command, so other Python threads run meanwhile, and a
//! sweep runs on the rayon pool of all cores (or `threads`).

use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyList};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use whiplash::command::compare::CompareRequest;
use whiplash::command::figures::FiguresRequest;
use whiplash::command::fit::FitRequest;
use whiplash::command::merge::MergeRequest;
use whiplash::command::report::ReportRequest;
use whiplash::command::sensitivity::{SensitivityOutcome, SensitivityRequest};
use whiplash::command::simulate::SimulateRequest;
use whiplash::command::sweep::SweepRequest;
use whiplash::command::{self, CommandError};
use whiplash::equations::registry::{DEFAULT_MODEL, MODELS};
use whiplash::request;

mod errors;

use errors::{
    Diagnostic, ModelError, SimulationError, command_error, json_error, spec_error, text_error,
};

/// A request of its JSON text, or the `ValueError` naming the key that is wrong.
fn read<R: DeserializeOwned>(py: Python<'_>, text: &str) -> PyResult<R> {
    command::from_json(text).map_err(|e| command_error(py, &e))
}

/// A command run with the GIL released; its error as the exception its class calls for.
fn run<T: Send>(
    py: Python<'_>,
    command: impl FnOnce() -> Result<T, CommandError> + Send,
) -> PyResult<T> {
    py.detach(command).map_err(|e| command_error(py, &e))
}

/// A command's warnings (its notes marked [`command::WARNING`]) as `UserWarning`s at the
/// caller's line; its other notes are the command line's alone.
fn warn(py: Python<'_>, notes: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for note in notes {
        if let Some(warning) = note.strip_prefix(command::WARNING) {
            let message = std::ffi::CString::new(warning)
                .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
            // 1 is the package's line calling this function, 2 the user's call of the package
            PyErr::warn(py, &category, &message, 2)?;
        }
    }
    Ok(())
}

fn text(path: &Path) -> String {
    path.display().to_string()
}

/// A float slice as a bytearray of native-endian f64, which `numpy.frombuffer` views
/// without a copy.
fn float_bytes<'py>(py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * 8, |buffer| {
        for (chunk, v) in buffer.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_ne_bytes());
        }
        Ok(())
    })
}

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
    let (model, _) =
        request::resolve(model).map_err(|e| command_error(py, &CommandError::from(e)))?;
    Ok(model
        .parameters()
        .into_iter()
        .map(|p| (p.path, p.value, p.dimension.to_string()))
        .collect())
}

/// Check a model file: its one-line summary, or `ModelError` with every diagnostic.
#[pyfunction]
fn check(py: Python<'_>, path: PathBuf) -> PyResult<String> {
    match whiplash::request::load_file(&path) {
        Ok(model) => Ok(model.summary()),
        Err(error) => Err(spec_error(py, command::chain(&error), &error)),
    }
}

/// `whiplash simulate`: (t bytes, [(name, unit, bytes)], summary JSON, whether the model ran
/// through the interpreter, the files written).
#[pyfunction(name = "simulate")]
#[allow(clippy::type_complexity)]
fn simulate_run<'py>(
    py: Python<'py>,
    request: &str,
) -> PyResult<(
    Bound<'py, PyByteArray>,
    Vec<(String, String, Bound<'py, PyByteArray>)>,
    String,
    bool,
    Vec<String>,
)> {
    let request: SimulateRequest = read(py, request)?;
    let outcome = run(py, || command::simulate::simulate(&request))?;
    warn(py, &outcome.notes)?;
    let summary = serde_json::to_string(&outcome.summary).map_err(json_error)?;
    let simulation = &outcome.simulation;
    let channels = simulation
        .channels
        .iter()
        .zip(&simulation.columns)
        .filter(|(c, _)| !c.auxiliary)
        .map(|(c, column)| Ok((c.name.clone(), c.unit.clone(), float_bytes(py, column)?)))
        .collect::<PyResult<_>>()?;
    let written = outcome
        .written
        .iter()
        .chain(outcome.iso_mme.as_ref().map(|m| &m.path))
        .map(|p| text(p))
        .collect();
    Ok((
        float_bytes(py, &simulation.t)?,
        channels,
        summary,
        outcome.interpreted,
        written,
    ))
}

/// `whiplash sweep` with `out`: the table and `sweep.json` written; the table's path.
#[pyfunction]
fn sweep(py: Python<'_>, request: &str) -> PyResult<String> {
    let request: SweepRequest = read(py, request)?;
    let outcome = run(py, || command::sweep::sweep(&request))?;
    Ok(text(&outcome.table))
}

/// `whiplash sweep`, its rows kept in memory: (column names, columns), each column a
/// bytearray of f64 (NaN for an empty cell) or a list.
#[pyfunction]
fn sweep_rows<'py>(
    py: Python<'py>,
    request: &str,
) -> PyResult<(Vec<String>, Vec<Bound<'py, PyAny>>)> {
    let request: SweepRequest = read(py, request)?;
    let setup = run(py, || command::sweep::rows(&request))?;
    let names = setup.sweep.columns.names();
    let axes = setup.sweep.grid.axes.len();
    let numbers = names.len() - axes - 5;
    let mut run = Vec::new();
    let mut points = vec![Vec::new(); axes];
    let mut status = Vec::new();
    let mut error = Vec::new();
    let mut values = vec![Vec::new(); numbers];
    let mut steps = Vec::new();
    let mut rhs_evals = Vec::new();
    let mut seen = 0usize;
    py.detach(|| {
        setup.rows(|row| {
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
            if seen.is_multiple_of(64) {
                Python::attach(|py| py.check_signals())?;
            }
            Ok::<(), PyErr>(())
        })
    })?;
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

/// `whiplash sweep merge`: (runs, ok, errors, table, sweep.json).
#[pyfunction]
fn merge(py: Python<'_>, request: &str) -> PyResult<(usize, usize, usize, String, String)> {
    let request: MergeRequest = read(py, request)?;
    let report = run(py, || command::merge::merge(&request))?.report;
    Ok((
        report.runs,
        report.ok,
        report.errors,
        text(&report.table),
        text(&report.json),
    ))
}

/// `whiplash compare`: the comparison as `compare.json` holds it (JSON).
#[pyfunction(name = "compare")]
fn compare_run(py: Python<'_>, request: &str) -> PyResult<String> {
    let request: CompareRequest = read(py, request)?;
    let outcome = run(py, || command::compare::compare(&request))?;
    serde_json::to_string(&outcome.comparison).map_err(json_error)
}

/// `whiplash fit`: the result as `fit.json` holds it (JSON).
#[pyfunction]
fn fit(py: Python<'_>, request: &str) -> PyResult<String> {
    let request: FitRequest = read(py, request)?;
    let outcome = run(py, || command::fit::fit(&request))?;
    serde_json::to_string(&outcome.fit).map_err(json_error)
}

/// `whiplash sensitivity`: `sensitivity.csv`'s text (local) or `sobol.csv`'s (global), `None`
/// for a shard of a global study, whose table is merged and analysed later.
#[pyfunction]
fn sensitivity(py: Python<'_>, request: &str) -> PyResult<Option<String>> {
    use whiplash::sensitivity::{local, sobol_csv};
    let request: SensitivityRequest = read(py, request)?;
    let csv = match run(py, || command::sensitivity::sensitivity(&request))? {
        SensitivityOutcome::Local(outcome) => Some(local::sensitivity_csv(&outcome.local)),
        SensitivityOutcome::Global(outcome) => outcome.indices.map(|i| sobol_csv(&i)),
    };
    csv.map(|bytes| text_error(String::from_utf8(bytes)))
        .transpose()
}

/// `whiplash report`: the path of `report.html`.
#[pyfunction]
fn report(py: Python<'_>, request: &str) -> PyResult<String> {
    let request: ReportRequest = read(py, request)?;
    Ok(text(&run(py, || command::report::report(&request))?.path))
}

/// `whiplash figures`: the SVG files written, in figure order.
#[pyfunction]
fn figures(py: Python<'_>, request: &str) -> PyResult<Vec<String>> {
    let request: FiguresRequest = read(py, request)?;
    let outcome = run(py, || command::figures::figures(&request))?;
    Ok(outcome.written.iter().map(|p| text(p)).collect())
}

// --- corridor ---
/// `whiplash corridor`: `corridor.csv`'s text.
#[pyfunction]
fn corridor(py: Python<'_>, request: &str) -> PyResult<String> {
    let request: whiplash::command::corridor::CorridorRequest = read(py, request)?;
    let outcome = run(py, || command::corridor::corridor(&request))?;
    Ok(whiplash::present::corridor::corridor_csv(
        &outcome.corridor,
        &outcome.unit,
    ))
}
// --- end corridor ---

// --- biofidelity ---
/// `whiplash biofidelity`: the ratings as `biofidelity.json` holds them (JSON).
#[pyfunction]
fn biofidelity(py: Python<'_>, request: &str) -> PyResult<String> {
    let request: whiplash::command::biofidelity::BiofidelityRequest = read(py, request)?;
    let outcome = run(py, || command::biofidelity::biofidelity(&request))?;
    Ok(whiplash::present::biofidelity::biofidelity_json(
        &outcome.rated,
    ))
}
// --- end biofidelity ---

/// The command line's allocator, for the same sweep speed (see the `whiplash` binary): Rust's
/// allocations only; Python's objects keep Python's.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The extension module `whiplash._whiplash`.
/// The scenario's keys as the library defines them (`command::Scenario::KEYS`), each
/// (keyword, kind, documentation), the kind `text`, `quantity`, `switch`, `choice` or
/// `assignments`: the package's functions take these keywords and document them from here.
fn scenario_keys() -> Vec<(&'static str, &'static str, String)> {
    use whiplash::command::scenario::{Kind, Scenario};
    Scenario::KEYS
        .iter()
        .map(|key| {
            let kind = match key.kind {
                Kind::Text(_) => "text",
                Kind::Quantity(_) => "quantity",
                Kind::Switch => "switch",
                Kind::Choice(_) => "choice",
                Kind::Assignments => "assignments",
            };
            let doc = key.doc.split_whitespace().collect::<Vec<_>>().join(" ");
            (key.name, kind, doc)
        })
        .collect()
}

#[pymodule]
fn _whiplash(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("DEFAULT_MODEL", DEFAULT_MODEL)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add("SCENARIO_KEYS", scenario_keys())?;
    m.add_class::<Diagnostic>()?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(corridor, m)?)?;
    m.add_function(wrap_pyfunction!(biofidelity, m)?)?;
    m.add_function(wrap_pyfunction!(params, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_rows, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(compare_run, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    m.add_function(wrap_pyfunction!(report, m)?)?;
    m.add_function(wrap_pyfunction!(figures, m)?)?;
    Ok(())
}
