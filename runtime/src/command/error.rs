//! The command layer's one error type: every stage's error a command can meet, the contexts
//! the command line prints before them (`comparing with FILE: …`), the mistakes of a request
//! itself, and what kind of failure each is.

use super::keys::Names;
use crate::biofidelity::BiofidelityError;
use crate::compare::CompareError;
use crate::error::RunError;
use crate::fit::FitError;
use crate::measured::MeasuredError;
use crate::present::figures::FigureError;
use crate::present::report::ReportError;
use crate::request::RequestError;
use crate::sensitivity::SensitivityError;
use crate::signal::CorridorError;
use crate::study::SweepError;
use whiplash_spec::{Diagnostic, SpecError};

/// Why a command failed. Its `Display` and source chain are the message (`error: ` and the
/// chain joined by `: `), the keys named as keywords; [`CommandError::message`] names them
/// as a front end asks, flags for the command line.
#[derive(Debug, thiserror::Error)]
pub enum CommandError {
    /// The request's JSON is malformed or a value has the wrong type.
    #[error("{}", if .key.is_empty() { .message.clone() } else { format!("{}: {}", .key, .message) })]
    Json {
        /// The key, with the path into its value (`set.links.thoracic.mass`, `channels[0]`);
        /// empty for the request as a whole.
        key: String,
        /// What is wrong.
        message: String,
    },
    /// The request's keys do not go together, or a value is out of its range.
    #[error(transparent)]
    Usage(#[from] Usage),
    /// A stage's error after what the command was doing (`fitting to FILE`).
    #[error("{context}")]
    Context {
        /// What the command was doing.
        context: String,
        /// Why it failed.
        #[source]
        source: Box<CommandError>,
    },
    /// The model, the pulse or the scenario settings cannot be used.
    #[error(transparent)]
    Request(#[from] RequestError),
    /// A run failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A sweep cannot be set up, run, written or merged.
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// A sensitivity study failed.
    #[error(transparent)]
    Sensitivity(#[from] SensitivityError),
    /// A comparison failed.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// A fit failed.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// Measured data cannot be read or written.
    #[error(transparent)]
    Measured(#[from] MeasuredError),
    /// The figures cannot be made.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// The report cannot be made.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A corridor cannot be made of the curves.
    #[error(transparent)]
    Corridor(#[from] CorridorError),
    /// A dataset cannot be read or run through the model.
    #[error(transparent)]
    Biofidelity(#[from] BiofidelityError),
    /// A run is larger than its limits allow (its output grid, its sensitivities).
    #[error(transparent)]
    Limit(#[from] whiplash_spec::limits::LimitError),
    /// A file cannot be written.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// A request whose keys do not go together, or whose value is out of range, named by key
/// (each an `error::Key`, named as the front end showing it asks).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.describe())]
pub enum Usage {
    /// A value is out of its range (`--rtol: must be a positive number`).
    Invalid {
        /// The key.
        key: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A key belongs to the global sensitivity study only.
    GlobalOnly {
        /// The key.
        key: &'static str,
    },
    /// A key belongs to the local sensitivities only.
    LocalOnly {
        /// The key.
        key: &'static str,
    },
    /// A key must be given.
    Missing {
        /// The key.
        key: &'static str,
    },
    /// A key needs another (`--global` needs `--samples`).
    Needs {
        /// The key that needs.
        key: &'static str,
        /// The key it needs.
        needed: &'static str,
    },
    /// A key has no effect with another (a scenario setting with `--from`).
    Conflicts {
        /// The key given.
        key: &'static str,
        /// The key it conflicts with.
        with: &'static str,
    },
}

impl Usage {
    /// The message.
    fn describe(&self) -> String {
        use crate::error::Key;
        match self {
            Usage::Invalid { key, reason } => format!("{}: {reason}", Key(key)),
            Usage::GlobalOnly { key } => format!(
                "{} belongs to the global study: add {}",
                Key(key),
                Key("method")
            ),
            Usage::LocalOnly { key } => format!(
                "{} belongs to the local sensitivities, not to {}",
                Key(key),
                Key("method")
            ),
            Usage::Missing { key } => format!("{} is required", Key(key)),
            Usage::Needs { key, needed } => format!("{} needs {}", Key(key), Key(needed)),
            Usage::Conflicts { key, with } => {
                format!("{} cannot be used with {}", Key(key), Key(with))
            }
        }
    }
}

/// What kind of failure an error is, for a caller that tells them apart (the Python
/// package's exceptions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// The model cannot be used: an unknown name or an invalid file, with diagnostics.
    Model,
    /// A model file cannot be read.
    Read,
    /// A value of the request is bad.
    Input,
    /// The command failed after its inputs were accepted.
    Failed,
}

impl CommandError {
    /// `error` after the context `context`.
    pub fn within(context: String, error: impl Into<CommandError>) -> CommandError {
        CommandError::Context {
            context,
            source: Box::new(error.into()),
        }
    }

    /// The message and its causes joined by `: `, as the command line prints it after
    /// `error: `, with the request's keys named as `names` writes them.
    pub fn message(&self, names: Names) -> String {
        names.show(|| chain(self))
    }

    /// What kind of failure this is.
    pub fn class(&self) -> Class {
        use CommandError as E;
        match self {
            E::Json { .. } | E::Usage(_) | E::Limit(_) => Class::Input,
            E::Context { source, .. } => source.class(),
            E::Request(error) => match error {
                RequestError::Load {
                    source: SpecError::Read { .. },
                    ..
                } => Class::Read,
                RequestError::Load { .. } | RequestError::UnknownModel { .. } => Class::Model,
                RequestError::Compiled(_) => Class::Failed,
                _ => Class::Input,
            },
            E::Run(error) => run_class(error),
            E::Sweep(error) => sweep_class(error),
            E::Sensitivity(error) => match error {
                SensitivityError::Range { .. }
                | SensitivityError::Design(_)
                | SensitivityError::UnknownParameter { .. }
                | SensitivityError::NotDifferentiable { .. } => Class::Input,
                SensitivityError::Sweep(error) => sweep_class(error),
                _ => Class::Failed,
            },
            E::Compare(error) => compare_class(error),
            E::Biofidelity(error) => match error {
                BiofidelityError::Run(error) => run_class(error),
                BiofidelityError::Fit(_) | BiofidelityError::Compare(_) => Class::Failed,
                _ => Class::Input,
            },
            E::Fit(error) => match error {
                FitError::Free { .. } | FitError::UnknownParameter { .. } | FitError::NoFree => {
                    Class::Input
                }
                FitError::Compare(error) => compare_class(error),
                FitError::Run(error) => run_class(error),
                _ => Class::Failed,
            },
            E::Corridor(error) => match error {
                CorridorError::Model { .. } | CorridorError::Average { .. } => Class::Failed,
                _ => Class::Input,
            },
            E::Measured(_) | E::Figure(_) | E::Report(_) | E::Io(_) => Class::Failed,
        }
    }

    /// Every problem found in the model file, for an invalid one; empty otherwise.
    pub fn diagnostics(&self) -> &[Diagnostic] {
        match self {
            CommandError::Request(RequestError::Load { source, .. }) => source.diagnostics(),
            CommandError::Context { source, .. } => source.diagnostics(),
            _ => &[],
        }
    }
}

fn run_class(error: &RunError) -> Class {
    match error {
        RunError::Scenario(_) | RunError::Filter(_) => Class::Input,
        _ => Class::Failed,
    }
}

fn sweep_class(error: &SweepError) -> Class {
    match error {
        SweepError::Vary { .. } | SweepError::Shard { .. } | SweepError::Grid(_) => Class::Input,
        SweepError::Model(error) => run_class(error),
        _ => Class::Failed,
    }
}

fn compare_class(error: &CompareError) -> Class {
    match error {
        CompareError::NoChannel { .. } => Class::Input,
        _ => Class::Failed,
    }
}

pub use crate::error::chain;

/// A result's error after a context, as the command line's `with_context` did.
pub(crate) trait Within<T> {
    /// The error after the context `context()` makes.
    fn within(self, context: impl FnOnce() -> String) -> Result<T, CommandError>;
}

impl<T, E: Into<CommandError>> Within<T> for Result<T, E> {
    fn within(self, context: impl FnOnce() -> String) -> Result<T, CommandError> {
        self.map_err(|error| CommandError::within(context(), error))
    }
}
