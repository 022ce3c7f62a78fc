//! `whiplash simulate` and `whiplash.simulate`: one run, its summary, and with `out` its
//! `channels.csv`, `summary.json` and, with `iso_mme`, the ISO-MME test.

use super::error::{CommandError, Usage, Within};
use super::fields::{Filters, from_text};
use super::iso_mme::{self, IsoMmeOutcome};
use super::{interpreter_note, solver_options};
use crate::criteria::{self, Summary};
use crate::equations::Prepared;
use crate::present::files;
use crate::simulate::{self, Simulation};
use crate::solve::Method;
use std::path::PathBuf;
use whiplash_spec::Model;
use whiplash_spec::limits::RunLimits;

super::scenario::request_type! {
    /// One run as asked for.
    #[derive(Clone, Debug, Default, PartialEq)]
    pub struct SimulateRequest {
        /// The integration method; BDF when absent.
        #[serde(default, deserialize_with = "from_text")]
        pub solver: Option<Method>,
        /// The relative tolerance of the integration.
        pub rtol: Option<f64>,
        /// The absolute tolerance of the integration.
        pub atol: Option<f64>,
        /// CFC filters of the channels before the criteria.
        #[serde(default)]
        pub cfc: Filters,
        /// The directory to write `channels.csv` and `summary.json` into.
        pub out: Option<PathBuf>,
        /// Also write the run as an ISO-MME test into `out`.
        #[serde(default)]
        pub iso_mme: bool,
    }
}

/// A run done.
#[derive(Debug)]
pub struct SimulateOutcome {
    /// The model as run, with the scenario applied.
    pub model: Model,
    /// The sampled channels.
    pub simulation: Simulation,
    /// The summary, as `summary.json` holds it.
    pub summary: Summary,
    /// Whether the model ran through the interpreter rather than compiled equations.
    pub interpreted: bool,
    /// What the command line prints as `note: …`.
    pub notes: Vec<String>,
    /// `channels.csv` and `summary.json`, when written.
    pub written: Vec<PathBuf>,
    /// The ISO-MME test, when written.
    pub iso_mme: Option<IsoMmeOutcome>,
}

/// Run the scenario of `request`, summarize it, and write what `out` and `iso_mme` ask.
pub fn simulate(request: &SimulateRequest) -> Result<SimulateOutcome, CommandError> {
    simulate_within(request, &RunLimits::COMMAND_LINE)
}

/// [`simulate()`], its output grid refused past `limits` before the run.
pub fn simulate_within(
    request: &SimulateRequest,
    limits: &RunLimits,
) -> Result<SimulateOutcome, CommandError> {
    if request.iso_mme && request.out.is_none() {
        return Err(Usage::Needs {
            key: "iso_mme",
            needed: "out",
        }
        .into());
    }
    let loaded = request.scenario().load()?;
    let scenario = &loaded.model.scenario;
    limits.check_grid(scenario.duration, scenario.sample_rate)?;
    let options = solver_options(request.solver, request.rtol, request.atol)?;
    let prepared = Prepared::new(loaded.model, true)?;
    let mut notes = loaded.notes;
    if prepared.interpreted {
        notes.push(interpreter_note(
            &prepared.model,
            loaded.file.as_deref(),
            " (slower; add it to model-spec/models and rebuild to compile it)",
        ));
    }
    let simulation = simulate::simulate_filtered(&prepared, &options, &request.cfc.0)?;
    let summary = criteria::summarize(&prepared.model, &simulation)?;
    let mut written = Vec::new();
    let mut iso_mme = None;
    if let Some(dir) = &request.out {
        files::write_results(dir, &simulation, &summary)
            .within(|| format!("writing results to {}", dir.display()))?;
        written = vec![dir.join("channels.csv"), dir.join("summary.json")];
        if request.iso_mme {
            iso_mme = Some(iso_mme::export(dir, &prepared.model, &simulation)?);
        }
    }
    Ok(SimulateOutcome {
        model: prepared.model,
        simulation,
        summary,
        interpreted: prepared.interpreted,
        notes,
        written,
        iso_mme,
    })
}
