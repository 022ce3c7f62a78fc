//! The library's errors as Python exceptions, with the command line's messages.

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use whiplash::error::{CompareError, FitError, RequestError, RunError, SensitivityError};
use whiplash::study::SweepError;
use whiplash_spec::SpecError;

create_exception!(
    whiplash,
    ModelError,
    PyValueError,
    "A model file or name cannot be used; `.diagnostics` lists every problem found in the file."
);
create_exception!(
    whiplash,
    SimulationError,
    PyRuntimeError,
    "A run, sweep, comparison, sensitivity study or fit failed after its inputs were accepted."
);

/// One problem in a model file, with where it is (see `whiplash check`).
#[pyclass(frozen, get_all, module = "whiplash")]
#[derive(Clone)]
pub(crate) struct Diagnostic {
    /// The file, as named.
    file: String,
    /// Line, from 1.
    line: usize,
    /// Column, from 1.
    column: usize,
    /// Field path, e.g. `links[2].mass` (empty for the whole document).
    path: String,
    /// What is wrong, lowercase, no trailing period.
    message: String,
}

#[pymethods]
impl Diagnostic {
    fn __repr__(&self) -> String {
        format!(
            "Diagnostic(file={:?}, line={}, column={}, path={:?}, message={:?})",
            self.file, self.line, self.column, self.path, self.message
        )
    }

    fn __str__(&self) -> String {
        whiplash_spec::Diagnostic {
            file: self.file.clone(),
            line: self.line,
            column: self.column,
            path: self.path.clone(),
            message: self.message.clone(),
        }
        .to_string()
    }
}

/// The message and its causes joined by `: `, as the command line prints them after
/// `error: ` (anyhow's `{:#}`).
pub(crate) fn chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut message = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        message.push_str(": ");
        message.push_str(&cause.to_string());
        source = cause.source();
    }
    message
}

/// The exception of a model that cannot be loaded: `ModelError` with its diagnostics, or
/// `OSError` for a file that cannot be read or is too large to.
pub(crate) fn spec_error(py: Python<'_>, message: String, spec: &SpecError) -> PyErr {
    if let SpecError::Read { .. } | SpecError::TooLarge { .. } = spec {
        return PyOSError::new_err(message);
    }
    model_error(py, message, spec.diagnostics())
}

pub(crate) fn model_error(
    py: Python<'_>,
    message: String,
    diagnostics: &[whiplash_spec::Diagnostic],
) -> PyErr {
    let error = ModelError::new_err(message);
    let list: Vec<Diagnostic> = diagnostics
        .iter()
        .map(|d| Diagnostic {
            file: d.file.clone(),
            line: d.line,
            column: d.column,
            path: d.path.clone(),
            message: d.message.clone(),
        })
        .collect();
    // Setting an attribute on a fresh exception cannot fail but for memory.
    let _ = error.value(py).setattr("diagnostics", list);
    error
}

/// A request error as the exception its cause calls for: a model problem is a
/// `ModelError`, a bad value a `ValueError`.
pub(crate) fn request_error(py: Python<'_>, error: &RequestError) -> PyErr {
    let message = chain(error);
    match error {
        RequestError::Load { source, .. } => spec_error(py, message, source),
        RequestError::UnknownModel { .. } => model_error(py, message, &[]),
        RequestError::Compiled(_) => SimulationError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

pub(crate) fn run_error(error: &RunError) -> PyErr {
    let message = chain(error);
    match error {
        RunError::Scenario(_) | RunError::Filter(_) => PyValueError::new_err(message),
        _ => SimulationError::new_err(message),
    }
}

pub(crate) fn sweep_error(error: &SweepError) -> PyErr {
    let message = chain(error);
    match error {
        SweepError::Vary { .. } | SweepError::Shard { .. } | SweepError::Grid(_) => {
            PyValueError::new_err(message)
        }
        SweepError::Model(run) => run_error(run),
        _ => SimulationError::new_err(message),
    }
}

pub(crate) fn sensitivity_error(error: &SensitivityError) -> PyErr {
    match error {
        SensitivityError::Range { .. } | SensitivityError::Design(_) => {
            PyValueError::new_err(chain(error))
        }
        SensitivityError::Sweep(sweep) => sweep_error(sweep),
        _ => SimulationError::new_err(chain(error)),
    }
}

/// `message` after `context` and `: `, as anyhow's `with_context` prints it; `message` alone
/// for an empty context.
pub(crate) fn in_context(context: &str, message: String) -> String {
    if context.is_empty() {
        message
    } else {
        format!("{context}: {message}")
    }
}

/// A comparison error after `context` (`comparing with FILE`), as the command line prints it.
pub(crate) fn compare_error(context: &str, error: &CompareError) -> PyErr {
    let message = in_context(context, chain(error));
    match error {
        CompareError::NoChannel { .. } | CompareError::RecordedRun { .. } => {
            PyValueError::new_err(message)
        }
        _ => SimulationError::new_err(message),
    }
}

/// A fit error after `context` (`fitting to FILE`), as the command line prints it.
pub(crate) fn fit_error(context: &str, error: &FitError) -> PyErr {
    let message = in_context(context, chain(error));
    match error {
        FitError::Free { .. } | FitError::UnknownParameter { .. } | FitError::NoFree => {
            PyValueError::new_err(message)
        }
        FitError::Compare(CompareError::NoChannel { .. }) => PyValueError::new_err(message),
        FitError::Run(RunError::Scenario(_) | RunError::Filter(_)) => {
            PyValueError::new_err(message)
        }
        _ => SimulationError::new_err(message),
    }
}

pub(crate) fn json_error(error: serde_json::Error) -> PyErr {
    SimulationError::new_err(error.to_string())
}
