//! The errors of a sweep.

use super::JSON_FILE;
use crate::error::RunError;
use std::path::PathBuf;

/// Why a sweep could not be set up, written or merged.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A `--vary` specification is malformed.
    #[error("--vary {spec}: {reason}")]
    Vary {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// A `--shard` specification is malformed.
    #[error("--shard {spec}: {reason}")]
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
    /// A `sweep.json` does not read as a sweep definition.
    #[error("{}: not a sweep definition", path.display())]
    Definition {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: serde_json::Error,
    },
    /// A shard holds a Parquet table, which merge does not read.
    #[error(
        "{} holds a parquet table: merge reads csv shards only (run the shards with --format csv)",
        dir.display()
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
}
