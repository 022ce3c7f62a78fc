//! `whiplash compare` and `whiplash.compare`: a run's channels, or an earlier run's
//! `channels.csv`, rated against measured curves with ISO/TS 18571.

use super::ScenarioKeys;
use super::error::{CommandError, Usage, Within};
use super::fields::{Assignments, Filters, each_from_text};
use crate::compare::{self, ChannelPair, Comparison};
use crate::equations::Prepared;
use crate::measured;
use crate::present::files;
use crate::request::Value;
use crate::simulate;
use crate::solve::SolverOptions;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A comparison as asked for. The run uses the default solver options.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompareRequest {
    /// The measured curves: a CSV file (units in brackets) or an ISO-MME test.
    pub reference: PathBuf,
    /// Each model channel and the reference column or ISO code it is rated against,
    /// `NAME[=COLUMN]`.
    #[serde(deserialize_with = "each_from_text")]
    pub channels: Vec<ChannelPair>,
    /// A compiled model's name or a YAML file; the default model when absent.
    pub model: Option<String>,
    /// A measured sled acceleration as the crash pulse, `FILE[:CHANNEL]`.
    pub pulse: Option<String>,
    /// A measured motion of T1 that drives the neck instead of the pulse, `FILE[:X,Z,ROT][@t1]`.
    pub t1_motion: Option<String>,
    /// The half-sine pulse's Δv (m/s).
    pub delta_v: Option<Value>,
    /// The half-sine pulse's duration (s).
    pub pulse_duration: Option<Value>,
    /// The head restraint's backset (m).
    pub backset: Option<Value>,
    /// The awareness factor.
    pub awareness: Option<Value>,
    /// The head restraint on or off.
    pub head_restraint: Option<bool>,
    /// Parameters set by path, in order.
    #[serde(default)]
    pub set: Assignments,
    /// CFC filters of the run's channels.
    #[serde(default)]
    pub cfc: Filters,
    /// Rate an earlier run (a directory with `channels.csv`) instead of simulating.
    pub run: Option<PathBuf>,
    /// The directory to write `compare.json` and the overlays into.
    pub out: Option<PathBuf>,
}

impl CompareRequest {
    pub(crate) fn scenario(&self) -> ScenarioKeys<'_> {
        ScenarioKeys {
            model: &self.model,
            pulse: &self.pulse,
            t1_motion: &self.t1_motion,
            delta_v: &self.delta_v,
            pulse_duration: &self.pulse_duration,
            backset: &self.backset,
            awareness: &self.awareness,
            head_restraint: self.head_restraint,
            set: &self.set,
        }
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
        check_recorded_run(
            dir,
            &request.scenario().settings()?,
            request.pulse.as_deref(),
            request.t1_motion.as_deref(),
            &request.cfc.0,
        )?;
    }
    let loaded = request.scenario().load()?;
    let iso = measured::iso_channels(&loaded.model);
    let model_curves = match &request.run {
        Some(dir) => measured::read_curves(&dir.join("channels.csv"))
            .within(|| format!("--run {}", dir.display()))?,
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

/// `--run DIR` rates the run recorded in `dir` as it ran: the scenario `settings`, a
/// measured `pulse` or `t1_motion` and CFC `filters` could change only a new run, so any of
/// them is an
/// error here rather than silently ignored.
fn check_recorded_run(
    dir: &Path,
    settings: &crate::request::Settings,
    pulse: Option<&str>,
    t1_motion: Option<&str>,
    filters: &[crate::simulate::ChannelFilter],
) -> Result<(), crate::compare::CompareError> {
    let mut flags = settings.flags();
    if pulse.is_some() {
        flags.push("--pulse");
    }
    if t1_motion.is_some() {
        flags.push("--t1-motion");
    }
    if !filters.is_empty() {
        flags.push("--cfc");
    }
    if flags.is_empty() {
        return Ok(());
    }
    Err(crate::compare::CompareError::RecordedRun {
        dir: dir.to_path_buf(),
        flags: flags.join(", "),
    })
}
