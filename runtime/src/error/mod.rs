//! The errors of running a simulation: preparing and running it ([`RunError`]), solving
//! ([`SolveError`], re-exported as `solve::SolveError`) and changing its scenario
//! ([`ScenarioError`]).
//!
//! They sit below every stage because the lowest one that fails a run, preparing its
//! equations, already returns a [`RunError`], which holds the other two. Every other stage's
//! errors live beside it (`signal::SignalError`, `study::SweepError`, `fit::FitError`, …).

pub mod key;

pub use key::Key;

/// That `model` has no head, in the words every message about it uses: `model `x` has no
/// head (no head restraint and no body named `head`)`.
pub fn no_head(model: &str) -> String {
    format!("model `{model}` has no head (no head restraint and no body named `head`)")
}

/// Why a simulation could not be run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The model has no head, which something asked of the run needs (a criterion, a
    /// sweep's criteria columns, the report's head animation).
    #[error("model: {}, which {needs}", no_head(.model))]
    NoHead {
        /// The model's name.
        model: String,
        /// What needs the head, with its verb (`the criteria need`).
        needs: &'static str,
    },
    /// A T1 motion drives a model without the lower-neck pivot it would drive.
    #[error(
        "model: model `{model}` has no lower-neck pivot (C7-T1, below the head's pivot) for a T1 motion to drive"
    )]
    NoLowerNeck {
        /// The model's name.
        model: String,
    },
    /// The model lacks a pivot or body of the role a criterion reads (not a `source`: it
    /// reads inside the message).
    #[error("model: model `{model}` lacks {missing}, which the criteria need")]
    Lacks {
        /// The model's name.
        model: String,
        /// What it lacks and why.
        missing: Missing,
    },
    /// The run has no channel of a name the criteria read.
    #[error("model: {}no channel `{channel}`, which the criteria need", model_prefix(.model))]
    NoChannel {
        /// The model's name, when known.
        model: Option<String>,
        /// The channel.
        channel: String,
    },
    /// A catalogue entry computed as the extreme of a series has none.
    #[error("model: criterion `{criterion}` has no series")]
    NoSeries {
        /// The entry's key.
        criterion: &'static str,
    },
    /// A compiled-in model's name is not in the registry.
    #[error("model: `{model}` is not compiled in")]
    NotCompiled {
        /// The name.
        model: String,
    },
    /// A compiled-in model's embedded YAML does not load.
    #[error("model: the YAML compiled in as `{model}` does not load")]
    CompiledYaml {
        /// The compiled model's name.
        model: String,
        /// Why (shared: it is read once per process).
        #[source]
        source: std::sync::Arc<whiplash_spec::SpecError>,
    },
    /// The compiled equations have a parameter the model lacks.
    #[error("model: the compiled model has parameter `{path}` that the model lacks")]
    CompiledParameter {
        /// The parameter's path.
        path: String,
    },
    /// The interpreter cannot be built from the model's equations.
    #[error("model: its equations cannot be interpreted")]
    Equations(#[source] whiplash_codegen::error::CodegenError),
    /// The output grid is past its limit (a model built in code, not checked).
    #[error("model: scenario.sample_rate: {reason}")]
    OutputGrid {
        /// Why, with the numbers.
        reason: String,
    },
    /// A worker's own preparation of a model failed, as the first preparation did (shared by
    /// the runs of that worker).
    #[error(transparent)]
    Worker(std::sync::Arc<RunError>),
    /// The scenario asks for something the model cannot do (not a `source`: the message
    /// holds it, and a sweep's table shows the message alone).
    #[error("scenario: {0}")]
    Scenario(ScenarioError),
    /// The integration failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The integration of a run driven by a tabulated pulse failed; the pulse is named.
    #[error(
        "the run driven by the tabulated pulse of {samples} samples from {start} s to {end} s (every {spacing:.3e} s on average)"
    )]
    TablePulse {
        /// The table's samples.
        samples: usize,
        /// Its first time (s).
        start: f64,
        /// Its last time (s).
        end: f64,
        /// The mean interval between its samples (s).
        spacing: f64,
        /// Why the integration failed.
        #[source]
        source: SolveError,
    },
    /// A channel cannot be filtered as asked.
    #[error("{}: {}", Key("cfc"), .0)]
    Filter(String),
    /// A channel is NaN or infinite.
    #[error("channel `{channel}` is not finite at t = {t} s")]
    NotFinite {
        /// The channel.
        channel: String,
        /// The first sample time where it is not finite (s).
        t: f64,
    },
}

/// `model `NAME` has ` for a message naming the model, or nothing.
fn model_prefix(model: &Option<String>) -> String {
    model
        .as_ref()
        .map(|m| format!("model `{m}` has "))
        .unwrap_or_default()
}

/// What a model lacks for a figure, a finding, a plot of the report or a criterion.
///
/// It reads after "X needs": "the mid-neck pivot (C5-C6: …), but the head pivot `p2` is
/// directly above the lower-neck pivot `p1`". The equations' roles find it
/// (`equations::roles::Roles`); it is here for [`RunError::Lacks`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{what}, but {reason}")]
pub struct Missing {
    /// What is needed, in words.
    pub what: String,
    /// Why the model does not have it.
    pub reason: String,
}

/// `error`'s message and its causes joined by `: `, as the command line prints them after
/// `error: ` (anyhow's `{:#}`) and a sweep's table shows a failed run.
pub fn chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut message = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        message.push_str(": ");
        message.push_str(&cause.to_string());
        source = cause.source();
    }
    message
}

impl From<ScenarioError> for RunError {
    fn from(error: ScenarioError) -> RunError {
        RunError::Scenario(error)
    }
}

/// A failed integration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The arguments are inconsistent (lengths, ordering, non-finite values).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// The right-hand side or the state became NaN or infinite.
    #[error("non-finite {what} at t = {t} s")]
    NonFinite {
        /// Time (s).
        t: f64,
        /// What was non-finite.
        what: &'static str,
    },
    /// The Cholesky factorisation of M(q) met a non-positive pivot.
    #[error("mass matrix is not positive definite at t = {t} s (pivot {pivot})")]
    MassNotPositiveDefinite {
        /// Time (s).
        t: f64,
        /// Index of the failing pivot.
        pivot: usize,
    },
    /// The step budget [`crate::solve::SolverOptions::max_steps`] is exhausted.
    #[error("too many steps ({steps}) at t = {t} s")]
    TooManySteps {
        /// Time reached (s).
        t: f64,
        /// Steps taken.
        steps: usize,
    },
    /// The step size fell below the minimum step.
    #[error("step size collapsed at t = {t} s")]
    StepSizeCollapse {
        /// Time (s).
        t: f64,
    },
    /// Too many consecutive steps were rejected by the error test.
    #[error("too many error test failures ({failures}) at t = {t} s")]
    ErrorTestFailures {
        /// Time (s).
        t: f64,
        /// Failures counted.
        failures: usize,
    },
    /// The Newton iteration failed to converge too often within one step.
    #[error("newton iteration failed to converge ({failures} times) at t = {t} s")]
    NewtonFailures {
        /// Time (s).
        t: f64,
        /// Failures counted.
        failures: usize,
    },
    /// Any other solver failure, with diffsol's message.
    #[error("solver failed at t = {t} s: {cause}")]
    Solver {
        /// Time (s).
        t: f64,
        /// Cause, as reported by the solver.
        cause: String,
    },
}

/// Why a scenario change cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The name is neither a scenario quantity nor a parameter path of the model.
    #[error(
        "unknown name `{name}`: expected {expected} or a parameter path (see `whiplash params {model}`)"
    )]
    UnknownName {
        /// The name as given.
        name: String,
        /// The scenario names.
        expected: String,
        /// The model's name.
        model: String,
    },
    /// The model has nothing this quantity could change.
    #[error("`{name}`: {reason}")]
    Unsupported {
        /// The quantity.
        name: String,
        /// Why the model cannot take it.
        reason: String,
    },
    /// The value is out of the quantity's range.
    #[error("`{name}` = {value}: {reason}")]
    Value {
        /// The quantity.
        name: String,
        /// The value with its SI unit (`-0.02 m`, `0`).
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Setting a parameter failed.
    #[error("{0}")]
    Parameter(String),
    /// A measured pulse cannot be used.
    #[error("pulse: {0}")]
    Pulse(String),
    /// The changed model is invalid, with every problem the checker found.
    #[error("the values make the model invalid: {}", .0.join("; "))]
    Invalid(Vec<String>),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compare::CompareError;
    use crate::fit::FitError;
    use crate::sensitivity::SensitivityError;
    use crate::study::SweepError;
    use std::error::Error;

    #[test]
    fn a_cause_is_said_once() {
        let io = || std::io::Error::from(std::io::ErrorKind::AlreadyExists);
        let cause = io().to_string();
        let path = std::path::PathBuf::from("out/sweep.csv");
        let errors: Vec<Box<dyn Error>> = vec![
            Box::new(SweepError::Io {
                path: path.clone(),
                source: io(),
            }),
            Box::new(CompareError::Io {
                path: path.clone(),
                source: io(),
            }),
            Box::new(SensitivityError::Io {
                path: path.clone(),
                source: io(),
            }),
            Box::new(FitError::Io {
                path: path.clone(),
                source: io(),
            }),
        ];
        for error in &errors {
            let text = chain(error.as_ref());
            assert_eq!(text, format!("out/sweep.csv: {cause}"));
        }
        let scenario = ScenarioError::Pulse("too short".into());
        let run = RunError::from(scenario);
        assert_eq!(chain(&run), "scenario: pulse: too short");
        assert_eq!(
            run.to_string(),
            chain(&run),
            "a sweep's table shows it whole"
        );
    }

    /// A worker that prepares its own copy of a model fails with the first preparation's
    /// error, said once: the message was `model: model: …` when it was re-wrapped as text.
    #[test]
    fn a_worker_says_the_first_error_once() {
        let first = RunError::NoHead {
            model: "two-link".into(),
            needs: "the criteria need",
        };
        let worker = RunError::Worker(std::sync::Arc::new(first));
        assert_eq!(
            chain(&worker),
            "model: model `two-link` has no head (no head restraint and no body named `head`), \
             which the criteria need"
        );
    }

    /// A failed run's message keeps its cause, which a sweep's table shows with it: a
    /// tabulated pulse's run named the pulse and not why its integration failed.
    #[test]
    fn a_run_keeps_its_cause() {
        let run = RunError::TablePulse {
            samples: 3,
            start: 0.0,
            end: 0.1,
            spacing: 0.05,
            source: SolveError::StepSizeCollapse { t: 0.02 },
        };
        let text = chain(&run);
        assert!(
            text.ends_with(": step size collapsed at t = 0.02 s"),
            "{text}"
        );
        let yaml = whiplash_spec::parse("links: [", "broken.yaml").unwrap_err();
        let compiled = RunError::CompiledYaml {
            model: "broken".into(),
            source: std::sync::Arc::new(yaml),
        };
        assert!(
            compiled.source().is_some(),
            "the YAML's error is its source"
        );
        assert!(
            chain(&compiled).contains("broken.yaml"),
            "{}",
            chain(&compiled)
        );
    }
}
