//! The errors of a fit.

use crate::compare::CompareError;
use crate::error::Key;
use crate::error::RunError;

/// Why a fit (`whiplash fit`) cannot be set up, run or written.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// A `free` parameter `PATH[=LO:HI]` is malformed, out of its range or repeated.
    #[error("{} {spec}: {reason}", Key("free"))]
    Free {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// No parameter has this path.
    #[error("no parameter `{path}` in model `{model}` (see `whiplash params {model}`)")]
    UnknownParameter {
        /// The path as given.
        path: String,
        /// The model.
        model: String,
    },
    /// Nothing is free.
    #[error("no free parameter: give at least one in {}", Key("free"))]
    NoFree,
    /// Leave-one-out asked of fewer than two tests: without one, none is left to fit to.
    #[error(
        "leave_one_out needs at least two tests (each is left out of a fit to the others), the dataset has {tests}"
    )]
    LeaveOneOutTests {
        /// The tests there are.
        tests: usize,
    },
    /// A measured channel is zero throughout, so it gives no scale to the residuals.
    #[error("{reference} is zero throughout: it gives no scale to the residuals")]
    ZeroReference {
        /// The reference curve: file and column.
        reference: String,
    },
    /// The reference cannot be read or rated against the model's channel.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// A run failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The fitted model does not pass the model checker.
    #[error("the fitted model is not valid: {0}")]
    Fitted(String),
    /// Writing a result file failed.
    #[error("{}", path.display())]
    Io {
        /// The file or directory.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing an overlay failed.
    #[error("drawing {chart}: {message}")]
    Draw {
        /// The chart.
        chart: String,
        /// What went wrong.
        message: String,
    },
}
