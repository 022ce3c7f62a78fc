//! `whiplash simulate`: one run, its peaks and criteria printed, its files written with
//! `--out`.

use super::scenario::ScenarioArgs;
use super::{FilterArgs, SolverArgs, notes};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::simulate::{SimulateOutcome, SimulateRequest, simulate};
use whiplash::present::files;

/// `whiplash simulate`'s flags.
#[derive(clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    solver: SolverArgs,
    #[command(flatten)]
    filters: FilterArgs,
    /// Write channels.csv and summary.json into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
    /// With --out, also write the run as an ISO-MME test (ISO/TS 13499) into DIR: the .mme
    /// test file and the Channel/ folder, ISO codes and units, J211 signs.
    #[arg(long, requires = "out")]
    iso_mme: bool,
}

impl SimulateArgs {
    fn request(self) -> SimulateRequest {
        SimulateRequest {
            scenario: self.scenario.0,
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            cfc: self.filters.filters(),
            out: self.out,
            iso_mme: self.iso_mme,
        }
    }

    /// Run it and print the summary table and the files written.
    pub fn run(self) -> Result<ExitCode> {
        let SimulateOutcome {
            simulation,
            summary,
            notes: said,
            written,
            iso_mme,
            ..
        } = simulate(&self.request())?;
        notes(&said);
        print!("{}", files::summary_table(&summary, &simulation.channels));
        if let [channels, summary] = &written[..] {
            println!("wrote {} and {}", channels.display(), summary.display());
        }
        if let Some(mme) = iso_mme {
            println!("wrote {} ({} channels)", mme.path.display(), mme.channels);
        }
        Ok(ExitCode::SUCCESS)
    }
}
