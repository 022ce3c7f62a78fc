//! The errors of judging a model against data: comparison, sensitivity, fitting and biofidelity.

use super::{
    CorridorError, DatasetError, Key, MeasuredError, RunError, ScenarioError, SignalError,
    SweepError,
};

/// Why a model cannot be run against a dataset of volunteers' tests.
#[derive(Debug, thiserror::Error)]
pub enum BiofidelityError {
    /// The manifest or a test's curve cannot be read.
    #[error(transparent)]
    Dataset(#[from] DatasetError),
    /// The dataset holds peak values where its curves are needed.
    #[error("the dataset `{dataset}` holds peak values, not the curves of tests")]
    NotCurves {
        /// The dataset's name.
        dataset: String,
    },
    /// A test's T1 motion cannot be read (the reason names the file and the column).
    #[error("test {test}: {reason}")]
    Motion {
        /// The test.
        test: String,
        /// Why.
        reason: String,
    },
    /// A test's T1 motion or a scenario setting does not fit the model.
    #[error("test {test}: {source}")]
    Scenario {
        /// The test.
        test: String,
        /// Why.
        source: Box<ScenarioError>,
    },
    /// A response to be CFC-filtered is not sampled evenly.
    #[error(
        "test {test}: {channel}: {curve} is not sampled evenly, so its CFC filter cannot be applied"
    )]
    Uneven {
        /// The test.
        test: String,
        /// The response's channel.
        channel: String,
        /// The curve: its file and column.
        curve: String,
    },
    /// A test's measured curve cannot be filtered.
    #[error("test {test}: {channel}: {source}")]
    Signal {
        /// The test.
        test: String,
        /// The response's channel.
        channel: String,
        /// Why.
        source: SignalError,
    },
    /// A run failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A run cannot be rated against its test.
    #[error(transparent)]
    Compare(#[from] CompareError),
    /// A fit failed.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// The volunteers' curves of a channel make no corridor.
    #[error("the corridor of `{channel}`: {source}")]
    Corridor {
        /// The response's channel.
        channel: String,
        /// Why.
        source: CorridorError,
    },
    /// A group's run has no value of a catalogue output it is compared on.
    #[error("group {group}: the model's run has no value of `{output}`")]
    NoValue {
        /// The group.
        group: String,
        /// The catalogue output.
        output: String,
    },
    /// A group's scenario setting does not fit the model.
    #[error("group {group}: {source}")]
    GroupScenario {
        /// The group.
        group: String,
        /// Why.
        source: Box<ScenarioError>,
    },
}

/// Why a run cannot be compared with a measured curve.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// Keys that change a new run were given with `run`, which rates a recorded one.
    #[error(
        "{} {}: a recorded run is rated as it ran, and {} would change only a new run: leave them out, or leave out {} to simulate",
        Key("run"),
        dir.display(),
        super::key::list(keys),
        Key("run")
    )]
    RecordedRun {
        /// The run's directory.
        dir: std::path::PathBuf,
        /// The keys given (`delta_v`, `cfc`).
        keys: Vec<String>,
    },
    /// The model has no channel of that name.
    #[error("the model has no channel `{channel}` (channels: {known})")]
    NoChannel {
        /// The name given.
        channel: String,
        /// The model's channels.
        known: String,
    },
    /// A ground-relative reference acceleration needs the pulse, which the run lacks.
    #[error(
        "`{channel}` against {column} needs the run's `pulse` channel on the same samples, to add it as an accelerometer reads relative to the ground"
    )]
    NeedsPulse {
        /// The model channel.
        channel: String,
        /// The reference's ISO code.
        column: String,
    },
    /// The reference curve cannot be read.
    #[error(transparent)]
    Measured(#[from] MeasuredError),
    /// The curves cannot be resampled or rated together (no common interval, too short).
    #[error("{source_name}: {reason}")]
    Signal {
        /// The reference curve: file and column.
        source_name: String,
        /// Why.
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
    /// Drawing an overlay failed.
    #[error("drawing {chart}: {message}")]
    Draw {
        /// The chart.
        chart: String,
        /// What went wrong.
        message: String,
    },
}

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
