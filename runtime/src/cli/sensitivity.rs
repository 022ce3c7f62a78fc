//! `whiplash sensitivity`: the exact local sensitivities, or Sobol indices (`--global`).

use super::scenario::ScenarioArgs;
use super::{FilterArgs, SolverArgs, notes, shard};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::Axes;
use whiplash::command::fields::AxisValues;
use whiplash::command::sensitivity::{
    GlobalOutcome, LocalOutcome, SensitivityMethod, SensitivityOutcome, SensitivityRequest,
    sensitivity,
};
use whiplash::sensitivity::local;
use whiplash::sensitivity::sobol::{MAX_RESAMPLES, MAX_SAMPLES};
use whiplash::study::Shard;

/// `whiplash sensitivity`'s flags.
#[derive(clap::Args)]
pub struct SensitivityArgs {
    /// Variance-based global indices: first-order and total Sobol indices by Saltelli
    /// sampling of a Sobol sequence, with bootstrap 95 % intervals. Without it, the exact
    /// local sensitivities of the scenario's criteria and peaks.
    #[arg(long)]
    global: bool,
    /// Local: a parameter to differentiate against (a path of `whiplash params`); every
    /// parameter by default. Repeatable.
    #[arg(long = "param", value_name = "PATH", conflicts_with = "global")]
    param: Vec<String>,
    /// Global: a parameter and its range, uniform on it: NAME=LO:HI with units
    /// (backset=2cm:12cm, or one unit after HI: pivots.oc.spring.extension=60:100 N*m/rad);
    /// NAME as `sweep --vary` takes it. Repeat for each parameter.
    #[arg(long = "vary", value_name = "NAME=LO:HI")]
    vary: Vec<String>,
    /// Global: N, the base samples, 2 to 2147483648: the study runs N·(d + 2) simulations
    /// for d parameters.
    #[arg(long, value_parser = clap::value_parser!(u64).range(2..=MAX_SAMPLES as u64))]
    samples: Option<u64>,
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    solver: SolverArgs,
    #[command(flatten)]
    filters: FilterArgs,
    /// Global: run only part K of N of the runs (i % N == K-1) and write only their table;
    /// merge the shards with `whiplash sweep merge`, then compute the indices with --from.
    #[arg(long, value_name = "K/N", value_parser = shard)]
    shard: Option<Shard>,
    /// Global: bootstrap resamples of the confidence intervals, 1 to 100000 (1000 by default).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_RESAMPLES as i64))]
    resamples: Option<u32>,
    /// The threads to run on (every core by default).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// Local: write sensitivity.csv and tornado_<output>.svg into this directory. Global:
    /// write sweep.csv, sweep.json, sobol.csv and sobol_<output>.svg (without it the design
    /// runs in a temporary directory and only the indices are printed).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Global: compute the indices from the complete (merged) table of a study in DIR, and
    /// write sobol.csv and the charts there.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["vary", "samples", "shard", "out", "pulse", "t1_motion"])]
    from: Option<PathBuf>,
}

impl SensitivityArgs {
    fn request(self) -> SensitivityRequest {
        use std::io::IsTerminal;
        SensitivityRequest {
            // the design's table names the model; `--model` is for the runs
            scenario: self.scenario.0,
            method: Some(if self.global {
                SensitivityMethod::Global
            } else {
                SensitivityMethod::Local
            }),
            params: self.param,
            vary: Axes(self.vary.into_iter().map(AxisValues::Text).collect()),
            samples: self.samples.map(|n| n as usize),
            resamples: self.resamples.map(|n| n as usize),
            shard: self.shard,
            from_dir: self.from,
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            cfc: self.filters.filters(),
            out: self.out,
            threads: self.threads.map(|n| n as usize),
            progress: std::io::stderr().is_terminal(),
        }
    }

    /// Compute the sensitivities and print them.
    pub fn run(self) -> Result<ExitCode> {
        match sensitivity(&self.request())? {
            SensitivityOutcome::Local(outcome) => print_local(&outcome),
            SensitivityOutcome::Global(outcome) => print_global(&outcome),
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// The local sensitivities: the largest of the headline outputs, the time taken, the files.
fn print_local(outcome: &LocalOutcome) {
    notes(&outcome.notes);
    let result = &outcome.local;
    print!("{}", local::table(result, &outcome.headline, 5));
    println!(
        "{} parameters: the sensitivities took {:.0} ms, the simulation {:.1} ms",
        result.parameters.len(),
        result.sensitivities_ms,
        result.simulation_ms
    );
    if let Some((csv, charts)) = outcome.written.split_first() {
        println!(
            "wrote {} and {} tornado charts",
            csv.display(),
            charts.len()
        );
    }
}

/// The global study: its design run, then the indices and the files.
fn print_global(outcome: &GlobalOutcome) {
    use whiplash::sensitivity;
    notes(&outcome.notes);
    if let Some(design) = &outcome.design {
        let wrote = match (&outcome.dir, &outcome.written[..]) {
            (Some(_), [table, json, ..]) => {
                format!("; wrote {} and {}", table.display(), json.display())
            }
            _ => String::new(),
        };
        println!(
            "{} runs{} of a design of {} ({} ok, {} error) in {:.1} s{wrote}",
            design.runs,
            design
                .shard
                .map_or(String::new(), |s| format!(" (shard {s})")),
            design.design_runs,
            design.ok,
            design.errors,
            design.seconds,
        );
    }
    let Some(indices) = &outcome.indices else {
        println!(
            "merge the shards with `whiplash sweep merge`, then run `whiplash sensitivity --global --from DIR`"
        );
        return;
    };
    print!("{}", sensitivity::table(indices));
    // the design's table and sweep.json were named above
    let skip = if outcome.design.is_some() { 2 } else { 0 };
    let written: Vec<String> = outcome
        .written
        .iter()
        .skip(skip)
        .map(|p| p.display().to_string())
        .collect();
    if !written.is_empty() {
        println!("wrote {}", written.join(", "));
    }
}
