//! The library's errors, one enum per stage: changing a scenario, preparing and running a
//! simulation, solving, sweeping, signals, measured data, comparison, sensitivity and fitting.
//!
//! Below every stage, it imports none of them. The running stages' are here; `measured.rs`
//! has those of measured data, `rating.rs` those of judging a model, `request.rs` the
//! request's.

pub mod key;
mod measured;
mod rating;
mod request;

pub use key::Key;
pub use measured::*;
pub use rating::*;
pub use request::*;

/// Why a simulation could not be run.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The model cannot be simulated as given.
    #[error("model: {0}")]
    Model(String),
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

/// Why a sweep could not be set up, written or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--vary` specification is malformed.
    #[error("{} {spec}: {reason}", Key("vary"))]
    Vary {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// A `--shard` specification is malformed.
    #[error("{} {spec}: {reason}", Key("shard"))]
    Shard {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// The grid as a whole is unusable.
    #[error("{0}")]
    Grid(String),
    /// The base model cannot be run at all.
    #[error(transparent)]
    Model(#[from] RunError),
    /// Reading or writing a file failed.
    #[error("{}", path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Writing the Parquet table failed.
    #[error("writing {}", path.display())]
    Parquet {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: ::parquet::errors::ParquetError,
    },
    /// Shards do not form one complete grid, or a shard directory is unusable.
    #[error("{0}")]
    Merge(String),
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

/// Why a signal function (CFC filter, resampling, ISO/TS 18571 rating) refuses its input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The text or number names no channel frequency class.
    #[error("unknown channel frequency class `{0}`: expected 60, 180, 600 or 1000")]
    UnknownClass(String),
    /// A sample rate, time step or parameter that must be positive is not.
    #[error("{what} is {value}: it must be a positive finite number")]
    NotPositive {
        /// The quantity, with its unit (`sample rate (Hz)`).
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// The sample rate is below the filter's lowest rate, 10 × CFC.
    #[error(
        "a sample rate of {rate_hz} Hz is too low for CFC {cfc}: it must be at least {min_hz} Hz (10 × CFC)"
    )]
    SampleRateTooLow {
        /// The sample rate given (Hz).
        rate_hz: f64,
        /// The channel frequency class.
        cfc: u32,
        /// The lowest sample rate accepted (Hz).
        min_hz: f64,
    },
    /// A curve has too few samples.
    #[error("{what} has {len} samples: it needs at least {min}")]
    TooShort {
        /// The curve and what needs the samples.
        what: &'static str,
        /// Its number of samples.
        len: usize,
        /// The fewest samples accepted.
        min: usize,
    },
    /// Two slices that pair sample by sample differ in length.
    #[error("{what} has {len} values where {expected} are expected")]
    LengthMismatch {
        /// The slice.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The length of the slice it pairs with.
        expected: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what} is not finite at sample {index}")]
    NotFinite {
        /// The slice.
        what: &'static str,
        /// The index of the first value that is not finite.
        index: usize,
    },
    /// A time slice does not increase strictly.
    #[error("{what} does not increase strictly at sample {index}")]
    NotIncreasing {
        /// The time slice.
        what: &'static str,
        /// The first index whose time is not greater than the one before.
        index: usize,
    },
    /// Two curves have no time interval in common.
    #[error(
        "the curves do not overlap: one spans {a_start} s to {a_end} s, the other {b_start} s to {b_end} s"
    )]
    NoOverlap {
        /// First time of the first curve (s).
        a_start: f64,
        /// Last time of the first curve (s).
        a_end: f64,
        /// First time of the second curve (s).
        b_start: f64,
        /// Last time of the second curve (s).
        b_end: f64,
    },
    /// A grid time lies outside the curve that is resampled onto it.
    #[error("grid time {t} s is outside the curve's span {start} s to {end} s")]
    OutsideSpan {
        /// The grid time (s).
        t: f64,
        /// First time of the curve (s).
        start: f64,
        /// Last time of the curve (s).
        end: f64,
    },
    /// The reference of a rating is zero where a norm of it divides.
    #[error(
        "the reference {what} is zero everywhere it is compared, so the {what} rating is undefined"
    )]
    ZeroReference {
        /// The quantity whose norm is zero (`curve`, `slope`).
        what: &'static str,
    },
    /// An ISO/TS 18571 parameter is out of its range.
    #[error("rating parameter `{name}` = {value}: {reason}")]
    Parameter {
        /// The field of `Iso18571Params`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
}

/// Why a characteristic average and corridor cannot be made of some curves; a curve is
/// named by its place in the list (from 0), which the caller turns into its file and column.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CorridorError {
    /// Fewer than two curves: a standard deviation needs two.
    #[error("a corridor needs at least 2 curves, {count} given")]
    TooFewCurves {
        /// The curves given.
        count: usize,
    },
    /// A curve is refused (too short, time not increasing, values not finite).
    #[error("curve {index}: {source}")]
    Curve {
        /// Its place in the list, from 0.
        index: usize,
        /// Why.
        #[source]
        source: SignalError,
    },
    /// The curves (or a curve and the corridor) share no interval of time.
    #[error(
        "the curves share no interval of time: the latest start {start} s is not before the earliest end {end} s"
    )]
    NoCommonInterval {
        /// The latest start (s).
        start: f64,
        /// The earliest end (s).
        end: f64,
    },
    /// A parameter is out of range.
    #[error("{what} is {value}: it must be {range}")]
    Parameter {
        /// The parameter, with its unit.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The range it must lie in.
        range: &'static str,
    },
    /// The corridor's grid would have more samples than an output may.
    #[error(
        "the corridor's grid would have {samples:.0} samples, more than the limit of {limit:.0}"
    )]
    GridTooLarge {
        /// The samples it would have.
        samples: f64,
        /// The limit.
        limit: f64,
    },
    /// A curve is not in the unit of the first.
    #[error("it is in {unit}, the first curve in {first}")]
    Units {
        /// Its SI unit.
        unit: String,
        /// The first curve's SI unit.
        first: String,
    },
    /// The curve compared with the corridor is refused.
    #[error("the curve compared with the corridor: {source}")]
    Model {
        /// Why.
        #[source]
        source: SignalError,
    },
    /// The average cannot be resampled as asked.
    #[error("the characteristic average: {source}")]
    Average {
        /// Why.
        #[source]
        source: SignalError,
    },
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::SweepError;
    use std::error::Error;

    /// The message and its causes joined by `: `, as the command line prints them.
    fn chain(error: &dyn Error) -> String {
        let mut text = error.to_string();
        let mut source = error.source();
        while let Some(cause) = source {
            text = format!("{text}: {cause}");
            source = cause.source();
        }
        text
    }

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
}
