//! `whiplash compare`: a run's channels (or an earlier run's) rated against measured curves.

use super::scenario::ScenarioArgs;
use super::{FilterArgs, ReferenceArgs, notes};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::compare::{CompareOutcome, CompareRequest, compare};

/// `whiplash compare`'s flags.
#[derive(clap::Args)]
pub struct CompareArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    filters: FilterArgs,
    #[command(flatten)]
    measured: ReferenceArgs,
    /// Rate an earlier run (a directory with channels.csv) instead of simulating.
    #[arg(long, value_name = "DIR")]
    run: Option<PathBuf>,
    /// Write compare.json and one overlay SVG per channel into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

impl CompareArgs {
    fn request(self) -> CompareRequest {
        CompareRequest {
            scenario: self.scenario.0,
            reference: self.measured.reference,
            channels: self.measured.channels,
            cfc: self.filters.filters(),
            run: self.run,
            out: self.out,
        }
    }

    /// Rate the channels and print each one's scores.
    pub fn run(self) -> Result<ExitCode> {
        let CompareOutcome {
            comparison,
            written,
            notes: said,
        } = compare(&self.request())?;
        notes(&said);
        println!(
            "{:<24} {:>9} {:>9} {:>9} {:>9} {:>9}  grade",
            "channel", "corridor", "phase", "magnitude", "slope", "overall"
        );
        for (name, c) in &comparison.channels {
            println!(
                "{name:<24} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>9.3}  {}",
                c.corridor, c.phase, c.magnitude, c.slope, c.overall, c.grade
            );
        }
        for path in written {
            println!("wrote {}", path.display());
        }
        Ok(ExitCode::SUCCESS)
    }
}
