//! `whiplash corridor` and `whiplash biofidelity`: the average and corridor of several tests,
//! and a model rated against a dataset of volunteers' tests.

use super::{SolverArgs, choice, notes};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::biofidelity::{BiofidelityRequest, biofidelity};
use whiplash::command::corridor::{CorridorMethod, CorridorRequest, corridor};

/// `whiplash corridor`'s flags.
#[derive(clap::Args)]
pub struct CorridorArgs {
    /// The tests: CSV files (units in brackets) or ISO-MME tests, at least two.
    #[arg(value_name = "FILE", required = true)]
    files: Vec<PathBuf>,
    /// The column (or ISO channel code) taken from each file.
    #[arg(long)]
    channel: String,
    /// How the curves are averaged.
    #[arg(long, value_parser = choice::<CorridorMethod>(), default_value = "pointwise")]
    method: CorridorMethod,
    /// The corridor's half-width in standard deviations.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    sd: f64,
    /// Points of normalised arc length (arc-length only; 500 when absent).
    #[arg(long)]
    points: Option<usize>,
    /// Interior control points of each curve's warp (arc-length only; 0: no registration;
    /// 3 when absent).
    #[arg(long)]
    warp_points: Option<usize>,
    /// Write corridor.csv and corridor.svg into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

impl CorridorArgs {
    fn request(self) -> CorridorRequest {
        CorridorRequest {
            files: self.files,
            channel: self.channel,
            method: self.method,
            sd: Some(self.sd),
            points: self.points,
            warp_points: self.warp_points,
            out: self.out,
        }
    }

    /// Make the corridor and print its extent.
    pub fn run(self) -> Result<ExitCode> {
        let request = self.request();
        let outcome = corridor(&request)?;
        let c = &outcome.corridor;
        let width = c
            .lower
            .iter()
            .zip(&c.upper)
            .map(|(l, u)| u - l)
            .fold(0.0, f64::max);
        let (start, end) = (c.average.t[0], c.average.t[c.average.t.len() - 1]);
        println!(
            "{} curves of `{}`: average from {:.1} ms to {:.1} ms, corridor (±{} SD) at most {:.4} {} wide",
            c.curves,
            request.channel,
            start * 1e3,
            end * 1e3,
            c.k,
            width,
            outcome.unit
        );
        for path in outcome.written {
            println!("wrote {}", path.display());
        }
        Ok(ExitCode::SUCCESS)
    }
}

/// `whiplash biofidelity`'s flags.
#[derive(clap::Args)]
pub struct BiofidelityArgs {
    /// The dataset's folder, with its manifest.yaml (data/nbdl-15g-frontal).
    #[arg(long)]
    dataset: PathBuf,
    /// A compiled model's name or a YAML file.
    #[arg(long)]
    model: Option<String>,
    /// How the volunteers' averages and corridors are made.
    #[arg(long, value_parser = choice::<CorridorMethod>(), default_value = "pointwise")]
    corridor: CorridorMethod,
    #[command(flatten)]
    solver: SolverArgs,
    /// The threads to run on (every core by default).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    threads: Option<u32>,
    /// Write biofidelity.json and one overlay SVG per channel into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
}

impl BiofidelityArgs {
    fn request(self) -> BiofidelityRequest {
        BiofidelityRequest {
            dataset: self.dataset,
            model: self.model,
            corridor: self.corridor,
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            threads: self.threads.map(|n| n as usize),
            out: self.out,
        }
    }

    /// Rate the model and print the table and files.
    pub fn run(self) -> Result<ExitCode> {
        let outcome = biofidelity(&self.request())?;
        notes(&outcome.notes);
        print!("{}", whiplash::present::biofidelity::table(&outcome.rated));
        for path in outcome.written {
            println!("wrote {}", path.display());
        }
        Ok(ExitCode::SUCCESS)
    }
}
