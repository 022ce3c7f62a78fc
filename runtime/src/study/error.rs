//! The errors of a sweep.

use super::JSON_FILE;
use crate::error::Key;
use crate::error::RunError;
use std::path::PathBuf;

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
    #[error(transparent)]
    Merge(#[from] MergeError),
}

/// Why shards cannot be merged: each message names the directory or file.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// No shard directory was given.
    #[error("no shard directories to merge")]
    NoShards,
    /// A directory has no `sweep.json`.
    #[error("{} has no {JSON_FILE}: is it a sweep directory?", dir.display())]
    NotASweep {
        /// The directory.
        dir: PathBuf,
    },
    /// A shard holds a Parquet table, which merge does not read.
    #[error(
        "{} holds a parquet table: merge reads csv shards only (run the shards with {} csv)",
        dir.display(),
        Key("format")
    )]
    Parquet {
        /// The shard's directory.
        dir: PathBuf,
    },
    /// A shard's definition differs from the first shard's.
    #[error(
        "{} is not a shard of the same sweep as {}: the {what} differ",
        dir.display(),
        first.display()
    )]
    NotSameSweep {
        /// The shard's directory.
        dir: PathBuf,
        /// The first shard's directory.
        first: PathBuf,
        /// What differs (`model`, `--vary axes`).
        what: &'static str,
    },
    /// The shards do not hold every run of the grid exactly once.
    #[error("the shards do not cover the grid once: {}", problems.join("; "))]
    Cover {
        /// Each problem: the shards or runs missing or repeated.
        problems: Vec<String>,
    },
    /// A shard table's header is not the sweep's columns.
    #[error("{}: the header does not match {JSON_FILE}", path.display())]
    Header {
        /// The table.
        path: PathBuf,
    },
    /// A row's run index is not one of the grid's.
    #[error("{}:{line}: not a run of this grid (0 to {})", path.display(), runs.saturating_sub(1))]
    NotARun {
        /// The table.
        path: PathBuf,
        /// The line (from 1).
        line: u64,
        /// The grid's runs.
        runs: usize,
    },
    /// A shard's rows do not ascend.
    #[error("{}:{line}: run {run} is out of order (the rows of a shard ascend)", path.display())]
    OutOfOrder {
        /// The table.
        path: PathBuf,
        /// The line (from 1).
        line: u64,
        /// The run index.
        run: usize,
    },
    /// A row has no status.
    #[error("{}: run {run} has no status", path.display())]
    NoStatus {
        /// The table.
        path: PathBuf,
        /// The run index.
        run: usize,
    },
    /// A shard table cannot be read or the merged one written.
    #[error("{}", path.display())]
    Csv {
        /// The table.
        path: PathBuf,
        /// Why.
        #[source]
        source: csv::Error,
    },
    /// A shard's `sweep.json` does not read as a sweep definition.
    #[error("{}{}: not a sweep definition", path.display(), in_field(field))]
    SweepFile {
        /// The `sweep.json`.
        path: PathBuf,
        /// The field serde stopped at (`shard.n`); empty for the whole document.
        field: String,
        /// Why.
        #[source]
        source: serde_json::Error,
    },
    /// A field of a shard's `sweep.json` is out of its range or disagrees with the others.
    #[error("{}: {field}: {reason}", path.display())]
    ShardFile {
        /// The `sweep.json`.
        path: PathBuf,
        /// The field (`shard.k`, `table_runs`).
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A shard's table holds a run's axis value other than its grid's.
    #[error(
        "{}:{line}: run {run}: `{axis}` is {found} where the grid of sweep.json has {expected}",
        path.display()
    )]
    AxisValue {
        /// The table.
        path: PathBuf,
        /// The line (from 1).
        line: u64,
        /// The run's index.
        run: usize,
        /// The axis column.
        axis: String,
        /// The value in the table, as written.
        found: String,
        /// The grid's value, as the table writes it.
        expected: String,
    },
    /// The design's points, hashed from a shard's table, are not those `sweep.json` records.
    #[error(
        "the axis values of the first {points} runs in the shards' tables are not the points of the design their sweep.json records (fingerprint {fingerprint}): was a table edited?"
    )]
    DesignValues {
        /// The runs hashed.
        points: usize,
        /// The fingerprint `sweep.json` records.
        fingerprint: String,
    },
    /// A shard's table holds another number of rows than its `sweep.json` says.
    #[error("{}: {rows} rows where sweep.json says table_runs = {table_runs}", path.display())]
    RowCount {
        /// The table.
        path: PathBuf,
        /// The rows it holds.
        rows: usize,
        /// The rows its `sweep.json` says.
        table_runs: usize,
    },
    /// A shard's table holds a run of another shard.
    #[error("{}:{line}: run {run} is not of shard {shard}", path.display())]
    ForeignRun {
        /// The table.
        path: PathBuf,
        /// The line (from 1).
        line: u64,
        /// The run's index.
        run: usize,
        /// The shard, `K/N`.
        shard: String,
    },
    /// The merged table would be written over one of the shards merged.
    #[error(
        "the output directory {} is the shard directory {}: merging into it would replace that shard's table; write elsewhere",
        out.display(),
        shard.display()
    )]
    OutIsShard {
        /// The output directory.
        out: PathBuf,
        /// The shard directory as given.
        shard: PathBuf,
    },
}

/// `: field` after a file's name, or nothing for the whole document.
fn in_field(field: &str) -> String {
    if field.is_empty() {
        String::new()
    } else {
        format!(": {field}")
    }
}
