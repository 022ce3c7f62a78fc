//! `whiplash report` and `whiplash.report`: a run as a self-contained HTML page, with its
//! local sensitivities and, given a reference, its ratings.

use super::ScenarioKeys;
use super::biofidelity::corridor_method;
use super::corridor::CorridorMethod;
use super::error::{CommandError, Usage, Within};
use super::fields::{Assignments, Filters, each_from_text};
use crate::compare::{self, ChannelPair};
use crate::criteria;
use crate::equations::Prepared;
use crate::measured::{self, read_dataset};
use crate::present::report;
use crate::request::Value;
use crate::sensitivity::local;
use crate::simulate;
use crate::solve::SolverOptions;
use serde::Deserialize;
use std::path::PathBuf;

/// A report as asked for. The runs use the default solver options.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportRequest {
    /// The directory to write `report.html` into.
    pub out: PathBuf,
    /// Measured curves to rate channels against (a CSV file or an ISO-MME test).
    pub reference: Option<PathBuf>,
    /// Each channel to rate against the reference, `NAME[=COLUMN]`.
    #[serde(default, deserialize_with = "each_from_text")]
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
    /// A dataset of volunteers' tests (a folder with its `manifest.yaml`) to rate the model
    /// against, in a section of its own.
    pub dataset: Option<PathBuf>,
    /// How the dataset's averages and corridors are made; point-wise when absent.
    pub corridor: Option<CorridorMethod>,
}

impl ReportRequest {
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

/// A report written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReportOutcome {
    /// `report.html`.
    pub path: PathBuf,
    /// What the command line prints as `note: …`.
    pub notes: Vec<String>,
}

/// Run `request`'s scenario with its local sensitivities, rate it against the reference if
/// given, and write `report.html` into `out`.
pub fn report(request: &ReportRequest) -> Result<ReportOutcome, CommandError> {
    match (&request.reference, request.channels.is_empty()) {
        (Some(_), true) => {
            return Err(Usage::Needs {
                key: "reference",
                needed: "channels",
            }
            .into());
        }
        (None, false) => {
            return Err(Usage::Needs {
                key: "channels",
                needed: "reference",
            }
            .into());
        }
        _ => {}
    }
    let loaded = request.scenario().load()?;
    let prepared = Prepared::new(loaded.model, true)?;
    let options = SolverOptions::default();
    let simulation = simulate::simulate_filtered(&prepared, &options, &request.cfc.0)?;
    let summary = criteria::summarize(&prepared.model, &simulation)?;
    let comparison = match &request.reference {
        Some(reference) => Some(
            compare::compare(
                &compare::model_curves(&simulation),
                reference,
                &request.channels,
                &measured::iso_channels(&prepared.model),
            )
            .within(|| format!("comparing with {}", reference.display()))?,
        ),
        None => None,
    };
    let parameters = local::parameters(&prepared.model, &[])?;
    let sensitivity = local::local(&prepared, &options, &request.cfc.0, parameters)
        .within(|| "computing the sensitivities for the report".into())?;
    let rated = match &request.dataset {
        // the scenario's model, as the rest of the report shows it
        Some(dir) => Some(rate(&prepared.model, dir, request.corridor, &options)?),
        None if request.corridor.is_some() => {
            return Err(Usage::Needs {
                key: "corridor",
                needed: "dataset",
            }
            .into());
        }
        None => None,
    };
    let html = report::report_html_with(
        &prepared.model,
        &simulation,
        &summary,
        comparison.as_ref(),
        Some(&sensitivity),
        rated.as_ref(),
    )
    .within(|| "making the report".into())?;
    let path = report::write_report(&request.out, &html)
        .within(|| format!("writing the report to {}", request.out.display()))?;
    Ok(ReportOutcome {
        path,
        notes: loaded.notes,
    })
}

/// `model` rated against the dataset in `dir`, its averages made by `method`.
fn rate(
    model: &whiplash_spec::Model,
    dir: &std::path::Path,
    method: Option<CorridorMethod>,
    options: &SolverOptions,
) -> Result<crate::biofidelity::Biofidelity, CommandError> {
    let dataset = read_dataset(dir)
        .map_err(crate::biofidelity::BiofidelityError::from)
        .within(|| format!("reading the dataset {}", dir.display()))?;
    let method = corridor_method(method.unwrap_or_default());
    crate::biofidelity::rate_dataset(model, &dataset, method, options)
        .within(|| format!("rating model `{}` against {}", model.name, dataset.name))
}
