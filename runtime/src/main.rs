//! The `whiplash` command line.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Simulate the neck of a car occupant in a rear-end collision.
#[derive(Parser)]
#[command(name = "whiplash", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a model file and print its diagnostics, or "ok" and a summary.
    Check {
        /// The model YAML file.
        file: PathBuf,
    },
    /// Run the default scenario of a model.
    Simulate {
        /// A model YAML file (default: the four-segment model).
        #[arg(long)]
        model: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { file } => match whiplash_spec::load(&file) {
            Ok(model) => {
                println!("ok: {}", model.summary());
                Ok(ExitCode::SUCCESS)
            }
            Err(whiplash_spec::SpecError::Invalid(diagnostics)) => {
                eprintln!("{diagnostics}");
                let n = diagnostics.0.len();
                eprintln!("{n} problem{} in {}", if n == 1 { "" } else { "s" }, file.display());
                Ok(ExitCode::FAILURE)
            }
            Err(error) => Err(error).context("checking the model"),
        },
        Command::Simulate { model } => {
            let path = model.unwrap_or_else(|| {
                PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../model-spec/models/four-segment.yaml"))
            });
            let model = whiplash_spec::load(&path)
                .with_context(|| format!("loading {}", path.display()))?;
            println!("{}", model.summary());
            Ok(ExitCode::SUCCESS)
        }
    }
}
