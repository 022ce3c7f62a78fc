//! `whiplash sweep` (and `sweep merge`) and `whiplash validate`: a grid of scenarios, its
//! shards merged, the seed paper's findings checked.

use super::scenario::ScenarioArgs;
use super::{FilterArgs, SolverArgs, choice, notes, shard};
use anyhow::{Context, Result};
use clap::Subcommand;
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::Axes;
use whiplash::command::fields::AxisValues;
use whiplash::command::merge::{MergeRequest, merge};
use whiplash::command::sweep::{SweepRequest, sweep};
use whiplash::equations::registry::DEFAULT_MODEL;
use whiplash::solve::SolverOptions;
use whiplash::study::{Format, Shard};

/// `whiplash sweep`: a grid run, or its action.
#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepCommand {
    #[command(subcommand)]
    action: Option<SweepAction>,
    #[command(flatten)]
    run: SweepArgs,
}

#[derive(Subcommand)]
enum SweepAction {
    /// Merge the shard directories of one sweep into one table, in run order.
    Merge {
        /// The shard directories (each with sweep.json and sweep.csv).
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// Write the merged sweep.csv and sweep.json into this directory.
        #[arg(long)]
        out: PathBuf,
    },
}

#[derive(clap::Args)]
struct SweepArgs {
    /// A varied quantity, NAME=a,b,c or NAME=start:end:step with units: a scenario quantity
    /// (delta_v, backset, …, as its flag's name), head_restraint (on,off) or any `--set` path.
    /// Repeat for a grid; the last varies fastest.
    #[arg(long = "vary", value_name = "NAME=VALUES", required = true)]
    vary: Vec<String>,
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    solver: SolverArgs,
    #[command(flatten)]
    filters: FilterArgs,
    /// Table format.
    #[arg(long, value_parser = choice::<Format>(), default_value = "csv")]
    format: Format,
    /// Run only part K of N of the grid (1-based): the runs whose index i has i % N == K-1.
    #[arg(long, value_name = "K/N", value_parser = shard)]
    shard: Option<Shard>,
    /// The threads to run on (every core by default).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// Write sweep.csv (or sweep.parquet) and sweep.json into this directory.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
}

impl SweepArgs {
    fn request(self) -> SweepRequest {
        use std::io::IsTerminal;
        SweepRequest {
            scenario: self.scenario.0,
            vary: Axes(self.vary.into_iter().map(AxisValues::Text).collect()),
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            cfc: self.filters.filters(),
            format: Some(self.format),
            shard: self.shard,
            out: self.out,
            threads: self.threads.map(|n| n as usize),
            progress: std::io::stderr().is_terminal(),
        }
    }
}

impl SweepCommand {
    /// Run the sweep (or merge its shards) and say what was written.
    pub fn run(self) -> Result<ExitCode> {
        if let Some(SweepAction::Merge { shards, out }) = self.action {
            let outcome = merge(&MergeRequest { shards, out })?;
            let report = &outcome.report;
            println!(
                "merged {} shards: {} runs ({} ok, {} error); wrote {} and {}",
                outcome.shards,
                report.runs,
                report.ok,
                report.errors,
                report.table.display(),
                report.json.display()
            );
            return Ok(ExitCode::SUCCESS);
        }
        let outcome = sweep(&self.run.request())?;
        notes(&outcome.notes);
        println!(
            "{} runs{} of a grid of {} ({} ok, {} error) in {:.1} s; wrote {} and {}",
            outcome.runs,
            outcome
                .shard
                .map_or(String::new(), |s| format!(" (shard {s})")),
            outcome.grid_runs,
            outcome.ok,
            outcome.errors,
            outcome.seconds,
            outcome.table.display(),
            outcome.json.display()
        );
        Ok(ExitCode::SUCCESS)
    }
}

/// `whiplash validate`'s flags.
#[derive(clap::Args)]
pub struct ValidateArgs {
    /// A compiled model's name or a YAML file.
    #[arg(long, default_value = DEFAULT_MODEL)]
    model: String,
    /// Print the findings as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

impl ValidateArgs {
    /// Check the findings and print them.
    pub fn run(self) -> Result<ExitCode> {
        let (model, _) = whiplash::request::resolve(&self.model)?;
        let validation = whiplash::study::findings::validate(&model, &SolverOptions::default())
            .context("computing the findings")?;
        if self.json {
            println!("{}", serde_json::to_string_pretty(&validation)?);
        } else {
            print!("{}", whiplash::study::findings::table(&validation));
        }
        Ok(ExitCode::SUCCESS)
    }
}
