//! The library's errors as Python exceptions, with the command line's messages (the keys
//! named as keywords, from the command layer's one table).

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use whiplash::command::{Class, CommandError, Names};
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

/// A command's error as the exception its class calls for, its message naming the keywords
/// where the command line names flags: a model problem is a `ModelError` (with its
/// diagnostics), a model file that cannot be read an `OSError`, a bad value a `ValueError`,
/// anything after the inputs were accepted a `SimulationError`.
pub(crate) fn command_error(py: Python<'_>, error: &CommandError) -> PyErr {
    let message = error.message(Names::Keywords);
    match error.class() {
        Class::Model => model_error(py, message, error.diagnostics()),
        Class::Read => PyOSError::new_err(message),
        Class::Input => PyValueError::new_err(message),
        Class::Failed => SimulationError::new_err(message),
    }
}

pub(crate) fn json_error(error: serde_json::Error) -> PyErr {
    SimulationError::new_err(error.to_string())
}

/// Text the library wrote, or a `SimulationError` if it is not UTF-8.
pub(crate) fn text_error(text: Result<String, std::string::FromUtf8Error>) -> PyResult<String> {
    text.map_err(|e| SimulationError::new_err(e.to_string()))
}
