//! `whiplash compare` and `whiplash.compare`: a run's channels, or an earlier run's
//! `channels.csv`, rated against measured curves with ISO/TS 18571.

use super::error::{CommandError, Usage, Within};
use super::fields::{Filters, each_from_text};
use crate::compare::{self, ChannelPair, Comparison};
use crate::equations::Prepared;
use crate::measured;
use crate::present::files;
use crate::simulate;
use crate::solve::SolverOptions;
use std::path::{Path, PathBuf};

super::scenario::request_type! {
    /// A comparison as asked for. The run uses the default solver options.
    #[derive(Clone, Debug, Default, PartialEq)]
    pub struct CompareRequest {
        /// The measured curves: a CSV file (units in brackets) or an ISO-MME test.
        pub reference: PathBuf,
        /// Each model channel and the reference column or ISO code it is rated against,
        /// `NAME[=COLUMN]`.
        #[serde(deserialize_with = "each_from_text")]
        pub channels: Vec<ChannelPair>,
        /// CFC filters of the run's channels.
        #[serde(default)]
        pub cfc: Filters,
        /// Rate an earlier run (a directory with `channels.csv`) instead of simulating.
        pub run: Option<PathBuf>,
        /// The directory to write `compare.json` and the overlays into.
        pub out: Option<PathBuf>,
    }
}

/// A comparison done.
#[derive(Clone, Debug)]
pub struct CompareOutcome {
    /// The ratings, as `compare.json` holds them.
    pub comparison: Comparison,
    /// `compare.json` and the overlays, when written.
    pub written: Vec<PathBuf>,
    /// What the command line prints as `note: …`.
    pub notes: Vec<String>,
}

/// Rate the channels of `request`'s run (or of its earlier `run`) against its reference,
/// and write the ratings and overlays into `out`.
pub fn compare(request: &CompareRequest) -> Result<CompareOutcome, CommandError> {
    if request.channels.is_empty() {
        return Err(Usage::Missing { key: "channels" }.into());
    }
    if let Some(dir) = &request.run {
        // an earlier run's channels cannot take a scenario: refuse what would be ignored
        check_recorded_run(dir, &request.scenario, &request.cfc.0)?;
    }
    let loaded = request.scenario().load()?;
    let iso = measured::iso_channels(&loaded.model);
    let model_curves = match &request.run {
        Some(dir) => measured::read_curves(&dir.join("channels.csv"))
            .within(|| format!("{} {}", crate::error::Key("run"), dir.display()))?,
        None => {
            let prepared = Prepared::new(loaded.model, true)?;
            let simulation =
                simulate::simulate_filtered(&prepared, &SolverOptions::default(), &request.cfc.0)?;
            compare::model_curves(&simulation)
        }
    };
    let reference = &request.reference;
    let comparison = compare::compare(&model_curves, reference, &request.channels, &iso)
        .within(|| format!("comparing with {}", reference.display()))?;
    let written = match &request.out {
        Some(dir) => files::write_comparison(dir, &comparison)
            .within(|| format!("writing the comparison to {}", dir.display()))?,
        None => Vec::new(),
    };
    Ok(CompareOutcome {
        comparison,
        written,
        notes: loaded.notes,
    })
}

/// `run` rates the run recorded in `dir` as it ran: the scenario's keys (but the model,
/// which names the channels) and CFC `filters` could change only a new run, so any of them is
/// an error here rather than silently ignored.
fn check_recorded_run(
    dir: &Path,
    scenario: &super::Scenario,
    filters: &[crate::simulate::ChannelFilter],
) -> Result<(), crate::compare::CompareError> {
    let mut keys: Vec<String> = scenario
        .keys_given()
        .into_iter()
        .map(String::from)
        .collect();
    if !filters.is_empty() {
        keys.push("cfc".into());
    }
    if keys.is_empty() {
        return Ok(());
    }
    Err(crate::compare::CompareError::RecordedRun {
        dir: dir.to_path_buf(),
        keys,
    })
}
