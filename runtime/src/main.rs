//! The `whiplash` command line: flags parsed and checked by clap into a command's request,
//! the command run by its library function (`whiplash::command`), its outcome printed; each
//! command's flags and printing are in its module of `cli/`. Every message names the
//! request's keys as flags (`command::Names::Flags`).

mod cli;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use cli::compare::CompareArgs;
use cli::corridor::{BiofidelityArgs, CorridorArgs};
use cli::fit::FitArgs;
use cli::report::ReportArgs;
use cli::sensitivity::SensitivityArgs;
use cli::simulate::SimulateArgs;
use cli::sweep::{SweepCommand, ValidateArgs};
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::{self, Names};
use whiplash::equations::registry::{self, DEFAULT_MODEL, MODELS};
use whiplash::request;
use whiplash_spec::Model;

/// A sweep run frees and allocates again its trajectory and channel columns (about 1 MB);
/// glibc's malloc serves blocks that large from fresh pages by mmap, and their page faults
/// took 17 % of a 10 000-run sweep. mimalloc keeps them in its thread-local heaps.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
    /// List the compiled-in models.
    Models,
    /// List a model's parameters (the paths `--set` takes) with their values.
    Params {
        /// A compiled model's name or a YAML file.
        #[arg(default_value = DEFAULT_MODEL)]
        model: String,
    },
    /// Print a model's equations of motion and output channels in mathematical form.
    Eom {
        /// A compiled model's name or a YAML file.
        #[arg(default_value = DEFAULT_MODEL)]
        model: String,
    },
    /// Print the Rust generated for a model.
    Codegen {
        /// A compiled model's name or a YAML file.
        #[arg(default_value = DEFAULT_MODEL)]
        model: String,
    },
    /// Simulate a scenario and print its peaks and criteria (and write them with --out).
    Simulate(Box<SimulateArgs>),
    // ---- figures and report ----
    /// Draw the seed paper's Figures 2-11 as SVG files into a directory.
    Figures {
        /// A compiled model's name or a YAML file.
        #[arg(long, default_value = DEFAULT_MODEL)]
        model: String,
        /// Directory to write fig02_s_shape.svg ... fig11_backset.svg into.
        #[arg(long)]
        out: PathBuf,
    },
    /// Simulate a scenario and write a self-contained HTML report (DIR/report.html).
    Report(Box<ReportArgs>),
    /// Rate channels of a run against measured curves with ISO/TS 18571.
    Compare(Box<CompareArgs>),
    // ---- end of figures and report ----
    // --- sweep and validate ---
    /// Run a parameter study over a grid of scenarios (or merge shards of one).
    Sweep(Box<SweepCommand>),
    /// Check the seed paper's findings against a model and print them as a table.
    Validate(ValidateArgs),
    // --- end sweep and validate ---
    // --- sensitivity ---
    /// Sensitivity of the injury outputs to parameters: Sobol indices over ranges (--global).
    Sensitivity(Box<SensitivityArgs>),
    // --- end sensitivity ---
    // --- fit ---
    /// Fit free parameters so that the model's channels match measured curves.
    Fit(Box<FitArgs>),
    // --- end fit ---
    // --- corridor ---
    /// The characteristic average and corridor of one channel of several tests.
    Corridor(Box<CorridorArgs>),
    // --- end corridor ---
    // --- biofidelity ---
    /// Rate a model against a dataset of volunteers' tests (data/<name>/manifest.yaml).
    Biofidelity(Box<BiofidelityArgs>),
    // --- end biofidelity ---
    // --- serve ---
    /// Serve the explorer page and the JSON API on a local web server (writes no files).
    Serve {
        /// The port to listen on; 0 picks a free one.
        #[arg(long, default_value_t = 8080)]
        port: u16,
        /// The address to listen on; only this machine reaches 127.0.0.1.
        #[arg(long, default_value = "127.0.0.1")]
        host: String,
        /// The model a request runs when it names none: a compiled model's name or a YAML file.
        #[arg(long, default_value = DEFAULT_MODEL)]
        model: String,
        /// A directory whose files (models, pulses, T1 motions) a request may name, by a path
        /// under it; repeatable. Without it a request names only compiled models.
        #[arg(long, value_name = "DIR")]
        data: Vec<std::path::PathBuf>,
        /// A name besides localhost and the address bound that the server is reached by (a
        /// request's Host), for `--host 0.0.0.0`; repeatable.
        #[arg(long, value_name = "NAME")]
        allow_host: Vec<String>,
    },
    // --- end serve ---
}

fn main() -> ExitCode {
    #[cfg(unix)]
    if let Err(error) = remove_staged_files_on_signals() {
        eprintln!("warning: {error:#}");
    }
    // every key a message names, read as the command line's flag
    Names::Flags.show(|| match run() {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    })
}

/// On SIGINT or SIGTERM, remove the result files staged and not yet renamed into place
/// (the final names are never half-written), say so, and exit with 128 + the signal's
/// number (130, 143), as a shell reports a program the signal ended.
#[cfg(unix)]
fn remove_staged_files_on_signals() -> Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])
        .context("cannot install the SIGINT and SIGTERM handlers")?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                let removed = whiplash::base::files::abandon_staged();
                let name = if signal == SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                eprintln!(
                    "interrupted by {name}: removed {removed} staged file{}",
                    if removed == 1 { "" } else { "s" }
                );
                std::process::exit(128 + signal);
            }
        })
        .context("cannot start the signal handler")?;
    Ok(())
}

fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Check { file } => match whiplash::request::load_file(&file) {
            Ok(model) => {
                println!("ok: {}", model.summary());
                Ok(ExitCode::SUCCESS)
            }
            Err(whiplash_spec::SpecError::Invalid(diagnostics)) => {
                eprintln!("{diagnostics}");
                let n = diagnostics.0.len();
                eprintln!(
                    "{n} problem{} in {}",
                    if n == 1 { "" } else { "s" },
                    file.display()
                );
                Ok(ExitCode::FAILURE)
            }
            Err(error) => Err(error).context("checking the model"),
        },
        Command::Models => {
            for compiled in MODELS {
                let model = whiplash::equations::compiled_model(compiled)?;
                println!("{}", model.summary());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Params { model } => {
            let model = resolve(&model)?.0;
            let parameters = model.parameters();
            // 45 columns, or the longest path (a muscle's property names are OpenSim's, long)
            let width = parameters.iter().map(|p| p.path.len()).fold(45, usize::max);
            for p in parameters {
                println!(
                    "{:<width$} {:>14} {}",
                    p.path,
                    format!("{}", p.value),
                    p.dimension
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Serve {
            port,
            host,
            model,
            data,
            allow_host,
        } => {
            let config = whiplash::serve::ServerConfig {
                data,
                allow_hosts: allow_host,
                ..Default::default()
            };
            let server = whiplash::serve::Server::bind(&host, port, Some(&model), config)
                .map_err(|e| anyhow::anyhow!(command::chain(&e)))?;
            println!(
                "whiplash serve: {} (model {model}); Ctrl+C stops it",
                server.url()
            );
            std::io::Write::flush(&mut std::io::stdout())?;
            server.run();
            Ok(ExitCode::SUCCESS)
        }
        Command::Eom { model } => {
            let (model, _) = resolve(&model)?;
            match registry::find(&model.name) {
                Some(compiled) => print!("{}", compiled.equations),
                None => print!(
                    "{}",
                    whiplash_codegen::generate(&model, &model.name)?.equations
                ),
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Codegen { model } => {
            let (model, file) = resolve(&model)?;
            match (registry::find(&model.name), file) {
                (Some(compiled), None) => print!("{}", compiled.source),
                (_, file) => {
                    let shown = file.map_or(model.name.clone(), |f| f.display().to_string());
                    print!("{}", whiplash_codegen::generate(&model, &shown)?.source);
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate(args) => args.run(),
        Command::Sweep(command) => command.run(),
        Command::Validate(args) => args.run(),
        Command::Figures { model, out } => cli::report::figures_command(model, out),
        Command::Report(args) => args.run(),
        Command::Compare(args) => args.run(),
        Command::Sensitivity(args) => args.run(),
        Command::Fit(args) => args.run(),
        Command::Corridor(args) => args.run(),
        Command::Biofidelity(args) => args.run(),
    }
}

/// A compiled model's name, or a YAML file; the file's path when it is one.
fn resolve(name: &str) -> Result<(Model, Option<PathBuf>)> {
    Ok(request::resolve(name)?)
}
