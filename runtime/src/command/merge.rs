//! `whiplash sweep merge` and `whiplash.merge`: the shards of one sweep merged into one
//! table, in run order.

use super::error::{CommandError, Within};
use crate::study;
use serde::Deserialize;
use std::path::PathBuf;

/// The shards to merge and where.
#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MergeRequest {
    /// The shard directories, each with `sweep.json` and its table.
    pub shards: Vec<PathBuf>,
    /// The directory to write the merged table and `sweep.json` into.
    pub out: PathBuf,
}

/// A merge done.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MergeOutcome {
    /// The shards merged.
    pub shards: usize,
    /// What was merged and written.
    pub report: study::MergeReport,
}

/// Merge the shards of `request` into its `out`.
pub fn merge(request: &MergeRequest) -> Result<MergeOutcome, CommandError> {
    let report =
        study::merge(&request.shards, &request.out).within(|| "merging the shards".into())?;
    Ok(MergeOutcome {
        shards: request.shards.len(),
        report,
    })
}
