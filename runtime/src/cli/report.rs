//! `whiplash report` and `whiplash figures`: a run as an HTML page, the seed paper's figures.

use super::scenario::ScenarioArgs;
use super::{FilterArgs, choice, notes};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::corridor::CorridorMethod;
use whiplash::command::figures::{FiguresRequest, figures};
use whiplash::command::report::{ReportRequest, report};
use whiplash::compare::ChannelPair;

/// `whiplash report`'s flags.
#[derive(clap::Args)]
pub struct ReportArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    filters: FilterArgs,
    /// Measured curves to rate channels against (see `compare --reference`).
    #[arg(long, requires = "channels")]
    reference: Option<PathBuf>,
    /// A channel to rate against the reference, NAME[=COLUMN]; repeatable.
    #[arg(long = "channel", value_name = "NAME[=COLUMN]", requires = "reference")]
    channels: Vec<ChannelPair>,
    /// A dataset of volunteers' tests to rate the model against (see `biofidelity`).
    #[arg(long)]
    dataset: Option<PathBuf>,
    /// How the dataset's averages and corridors are made (pointwise by default).
    #[arg(long, value_parser = choice::<CorridorMethod>(), requires = "dataset")]
    corridor: Option<CorridorMethod>,
    /// Directory to write report.html into.
    #[arg(long)]
    out: PathBuf,
}

impl ReportArgs {
    fn request(self) -> ReportRequest {
        ReportRequest {
            scenario: self.scenario.0,
            out: self.out,
            reference: self.reference,
            channels: self.channels,
            cfc: self.filters.filters(),
            dataset: self.dataset,
            corridor: self.corridor,
        }
    }

    /// Write the report and say where.
    pub fn run(self) -> Result<ExitCode> {
        let outcome = report(&self.request())?;
        notes(&outcome.notes);
        println!("wrote {}", outcome.path.display());
        Ok(ExitCode::SUCCESS)
    }
}

/// `whiplash figures`: draw the figures of `model` into `out` and name each file.
pub fn figures_command(model: String, out: PathBuf) -> Result<ExitCode> {
    let request = FiguresRequest {
        out,
        model: Some(model),
    };
    for path in figures(&request)?.written {
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
