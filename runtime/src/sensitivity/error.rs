//! The errors of a sensitivity study.

use crate::error::Key;
use crate::error::RunError;
use crate::study::SweepError;

/// Why a global sensitivity study cannot be set up, run or analysed.
#[derive(Debug, thiserror::Error)]
pub enum SensitivityError {
    /// A `vary` range `NAME=LO:HI` is malformed.
    #[error("{} {spec}: {reason}", Key("vary"))]
    Range {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// The design cannot be made (too many parameters, too few samples).
    #[error("{0}")]
    Design(String),
    /// Running the design's sweep or writing its table failed.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A sweep directory is not a complete sensitivity design, or its table is unreadable.
    #[error("{}: {reason}", path.display())]
    Table {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Writing a result file failed.
    #[error("{}", path.display())]
    Io {
        /// The file or directory.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing a chart failed.
    #[error("drawing {chart}: {message}")]
    Draw {
        /// The chart.
        chart: String,
        /// What went wrong.
        message: String,
    },
    /// A `params` path is not a parameter of the model.
    #[error(
        "{} {path}: model `{model}` has no such parameter (see `whiplash params {model}`)",
        Key("params")
    )]
    UnknownParameter {
        /// The path as given.
        path: String,
        /// The model's name.
        model: String,
    },
    /// A `params` path is given more than once.
    #[error(
        "{} {path} is given twice: each parameter is one row of the tables",
        Key("params")
    )]
    RepeatedParameter {
        /// The path.
        path: String,
    },
    /// A `params` path cannot be differentiated against.
    #[error("{} {path}: not differentiable: {reason}", Key("params"))]
    NotDifferentiable {
        /// The path.
        path: String,
        /// Why.
        reason: String,
    },
    /// The run or its sensitivities failed.
    #[error(transparent)]
    Run(#[from] RunError),
}
