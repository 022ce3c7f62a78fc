//! The `whiplash` command line: flags parsed and checked by clap into a command's request,
//! the command run by its library function (`whiplash::command`), its outcome printed.

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use whiplash::command::compare::{CompareOutcome, CompareRequest};
use whiplash::command::fields::{Assignment, AxisValues};
use whiplash::command::figures::FiguresRequest;
use whiplash::command::fit::FitRequest;
use whiplash::command::merge::MergeRequest;
use whiplash::command::report::ReportRequest;
use whiplash::command::sensitivity::{
    GlobalOutcome, LocalOutcome, SensitivityMethod, SensitivityOutcome, SensitivityRequest,
};
use whiplash::command::simulate::{SimulateOutcome, SimulateRequest};
use whiplash::command::sweep::SweepRequest;
use whiplash::command::{self, Assignments, Axes, Filters};
use whiplash::compare::ChannelPair;
use whiplash::equations::registry::{self, DEFAULT_MODEL, MODELS};
use whiplash::present::files;
use whiplash::request::{self, Value};
use whiplash::sensitivity::local;
use whiplash::sensitivity::sobol::{MAX_RESAMPLES, MAX_SAMPLES};
use whiplash::simulate::ChannelFilter;
use whiplash::solve::{Method, SolverOptions};
use whiplash::study::{Format, Shard};
use whiplash_spec::{Dimension, Model, parse_quantity_with_unit};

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

/// The model and the scenario changes applied to it, shared by `simulate`, `sweep`,
/// `report`, `compare`, `sensitivity` and `fit`.
#[derive(clap::Args)]
struct ScenarioArgs {
    #[command(flatten)]
    base: ModelArgs,
    /// A measured motion of T1 that drives the neck instead of the pulse: a CSV file (a time
    /// column and units in brackets) or an ISO-MME test, and the columns (or channel codes) of
    /// T1's motion along x (forward) and z (down) and of its rotation about y from the start
    /// (flexion positive), `x,z,rot` when left out. A length is a displacement, an
    /// acceleration T1's acceleration relative to the ground; `@t1` says they are resolved in
    /// T1's own rotating axes (`@ground`, the default: the ground's). The run ends at the
    /// motion's last sample unless `--set scenario.duration=…` ends it earlier.
    #[arg(long, value_name = "FILE[:X,Z,ROT][@t1]")]
    t1_motion: Option<String>,
    /// Velocity change of the struck vehicle, with a unit: `20km/h`, `5.56m/s`.
    #[arg(long, value_parser = speed)]
    delta_v: Option<f64>,
    /// Duration of the half-sine pulse, with a unit: `100ms`.
    #[arg(long, value_parser = time)]
    pulse_duration: Option<f64>,
    /// Head restraint backset, with a unit: `8cm`, `80mm`.
    #[arg(long, value_parser = length)]
    backset: Option<f64>,
    /// Awareness factor on every pivot stiffness and damping (1.0 unaware).
    #[arg(long, value_parser = number)]
    awareness: Option<f64>,
    /// Remove the head restraint force.
    #[arg(long)]
    no_head_restraint: bool,
    /// Set any parameter by its path, with a unit: `--set links.thoracic.mass=8kg`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
}

/// The model a command runs and its crash pulse, shared by every command that simulates.
#[derive(clap::Args)]
struct ModelArgs {
    /// A compiled model's name or a YAML file (run by the interpreter if not compiled in).
    #[arg(long, default_value = DEFAULT_MODEL)]
    model: String,
    /// A measured sled acceleration as the crash pulse: a CSV file (a time column and the
    /// named acceleration column, units in brackets) or an ISO-MME test (folder or .mme) and
    /// its channel code; CHANNEL may be left out when the file has one curve.
    #[arg(long, value_name = "FILE[:CHANNEL]")]
    pulse: Option<String>,
}

fn quantity(text: &str, dimension: Dimension) -> Result<f64, String> {
    parse_quantity_with_unit(text, dimension).map_err(|e| e.to_string())
}

fn speed(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::SPEED)
}

fn time(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::TIME)
}

fn length(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::LENGTH)
}

fn number(text: &str) -> Result<f64, String> {
    quantity(text, Dimension::NONE)
}

fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err("must be a positive number".into()),
    }
}

fn shard(text: &str) -> Result<Shard, String> {
    text.parse::<Shard>().map_err(|e| e.to_string())
}

/// A request's scenario keys from the flags: the quantities clap parsed, in SI.
struct Scenario {
    model: Option<String>,
    pulse: Option<String>,
    t1_motion: Option<String>,
    delta_v: Option<Value>,
    pulse_duration: Option<Value>,
    backset: Option<Value>,
    awareness: Option<Value>,
    head_restraint: Option<bool>,
    set: Assignments,
}

impl ScenarioArgs {
    fn keys(self) -> Scenario {
        Scenario {
            model: Some(self.base.model),
            pulse: self.base.pulse,
            t1_motion: self.t1_motion,
            delta_v: self.delta_v.map(Value::Si),
            pulse_duration: self.pulse_duration.map(Value::Si),
            backset: self.backset.map(Value::Si),
            awareness: self.awareness.map(Value::Si),
            head_restraint: self.no_head_restraint.then_some(false),
            set: Assignments(self.set.into_iter().map(Assignment::Text).collect()),
        }
    }
}

/// CFC filtering of output channels, shared by every command that simulates.
#[derive(clap::Args)]
struct FilterArgs {
    /// Filter channels with the SAE J211-1 / ISO 6487 CFC filter before the criteria:
    /// NAME=CLASS or all=CLASS, CLASS one of 60, 180, 600, 1000; repeatable, later wins.
    #[arg(long = "cfc", value_name = "NAME=CLASS")]
    cfc: Vec<ChannelFilter>,
}

/// The integration flags shared by `simulate`, `sweep`, `sensitivity` and `fit`.
#[derive(clap::Args)]
struct SolverArgs {
    /// Integration method (bdf by default).
    #[arg(long, value_enum)]
    solver: Option<Method>,
    /// Relative tolerance of the integration.
    #[arg(long, value_parser = positive)]
    rtol: Option<f64>,
    /// Absolute tolerance of the integration.
    #[arg(long, value_parser = positive)]
    atol: Option<f64>,
}

/// The measured curves and the channels rated or matched against them, shared by `compare`
/// and `fit`.
#[derive(clap::Args)]
struct ReferenceArgs {
    /// The measured curves: a CSV file with a time column (units in brackets) or an ISO-MME
    /// test (folder or .mme file).
    #[arg(long)]
    reference: PathBuf,
    /// A model channel, and the reference column or ISO code it is compared with (the
    /// channel's own name when none is given); repeatable.
    #[arg(long = "channel", value_name = "NAME[=COLUMN]", required = true)]
    channels: Vec<ChannelPair>,
}

#[derive(clap::Args)]
struct SimulateArgs {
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
        let s = self.scenario.keys();
        SimulateRequest {
            model: s.model,
            pulse: s.pulse,
            t1_motion: s.t1_motion,
            delta_v: s.delta_v,
            pulse_duration: s.pulse_duration,
            backset: s.backset,
            awareness: s.awareness,
            head_restraint: s.head_restraint,
            set: s.set,
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            cfc: Filters(self.filters.cfc),
            out: self.out,
            iso_mme: self.iso_mme,
        }
    }
}

#[derive(clap::Args)]
struct CompareArgs {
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
        let s = self.scenario.keys();
        CompareRequest {
            reference: self.measured.reference,
            channels: self.measured.channels,
            model: s.model,
            pulse: s.pulse,
            t1_motion: s.t1_motion,
            delta_v: s.delta_v,
            pulse_duration: s.pulse_duration,
            backset: s.backset,
            awareness: s.awareness,
            head_restraint: s.head_restraint,
            set: s.set,
            cfc: Filters(self.filters.cfc),
            run: self.run,
            out: self.out,
        }
    }
}

fn main() -> ExitCode {
    #[cfg(unix)]
    if let Err(error) = remove_staged_files_on_signals() {
        eprintln!("warning: {error:#}");
    }
    match run() {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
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
            for p in model.parameters() {
                println!(
                    "{:<45} {:>14} {}",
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
        Command::Simulate(args) => simulate_command(args.request()),
        Command::Sweep(command) => sweep_command(*command),
        Command::Validate(args) => validate_command(args),
        Command::Figures { model, out } => figures_command(FiguresRequest {
            out,
            model: Some(model),
        }),
        Command::Report(args) => report_command(args.request()),
        Command::Compare(args) => compare_command(args.request()),
        Command::Sensitivity(args) => sensitivity_command(args.request()),
        Command::Fit(args) => fit_command(args.request()),
        Command::Corridor(args) => corridor_command(args.request()),
        Command::Biofidelity(args) => biofidelity_command(args.request()),
    }
}

/// A compiled model's name, or a YAML file; the file's path when it is one.
fn resolve(name: &str) -> Result<(Model, Option<PathBuf>)> {
    Ok(request::resolve(name)?)
}

/// The notes of a command, on stderr.
fn notes(notes: &[String]) {
    for note in notes {
        if note.starts_with(command::WARNING) {
            eprintln!("{note}");
        } else {
            eprintln!("note: {note}");
        }
    }
}

fn compare_command(request: CompareRequest) -> Result<ExitCode> {
    let CompareOutcome {
        comparison,
        written,
        notes: said,
    } = command::compare::compare(&request)?;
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

fn simulate_command(request: SimulateRequest) -> Result<ExitCode> {
    let SimulateOutcome {
        simulation,
        summary,
        notes: said,
        written,
        iso_mme,
        ..
    } = command::simulate::simulate(&request)?;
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

// ---- figures and report ----
#[derive(clap::Args)]
struct ReportArgs {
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
    #[arg(long, value_enum, requires = "dataset")]
    corridor: Option<CorridorMethodArg>,
    /// Directory to write report.html into.
    #[arg(long)]
    out: PathBuf,
}

impl ReportArgs {
    fn request(self) -> ReportRequest {
        let s = self.scenario.keys();
        ReportRequest {
            out: self.out,
            reference: self.reference,
            channels: self.channels,
            model: s.model,
            pulse: s.pulse,
            t1_motion: s.t1_motion,
            delta_v: s.delta_v,
            pulse_duration: s.pulse_duration,
            backset: s.backset,
            awareness: s.awareness,
            head_restraint: s.head_restraint,
            set: s.set,
            cfc: Filters(self.filters.cfc),
            dataset: self.dataset,
            corridor: self.corridor.map(|method| match method {
                CorridorMethodArg::Pointwise => command::corridor::CorridorMethod::Pointwise,
                CorridorMethodArg::ArcLength => command::corridor::CorridorMethod::ArcLength,
            }),
        }
    }
}

fn figures_command(request: FiguresRequest) -> Result<ExitCode> {
    for path in command::figures::figures(&request)?.written {
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn report_command(request: ReportRequest) -> Result<ExitCode> {
    let outcome = command::report::report(&request)?;
    notes(&outcome.notes);
    println!("wrote {}", outcome.path.display());
    Ok(ExitCode::SUCCESS)
}
// ---- end of figures and report ----

// --- sweep and validate ---

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
struct SweepCommand {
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
    /// A varied quantity, NAME=a,b,c or NAME=start:end:step with units: delta_v,
    /// pulse_duration, backset, awareness, head_restraint (on,off) or any `--set` path.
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
    #[arg(long, value_enum, default_value_t = Format::Csv)]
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
        let s = self.scenario.keys();
        SweepRequest {
            vary: Axes(self.vary.into_iter().map(AxisValues::Text).collect()),
            model: s.model,
            pulse: s.pulse,
            t1_motion: s.t1_motion,
            delta_v: s.delta_v,
            pulse_duration: s.pulse_duration,
            backset: s.backset,
            awareness: s.awareness,
            head_restraint: s.head_restraint,
            set: s.set,
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            cfc: Filters(self.filters.cfc),
            format: Some(self.format),
            shard: self.shard,
            out: self.out,
            threads: self.threads.map(|n| n as usize),
            progress: std::io::stderr().is_terminal(),
        }
    }
}

#[derive(clap::Args)]
struct ValidateArgs {
    /// A compiled model's name or a YAML file.
    #[arg(long, default_value = DEFAULT_MODEL)]
    model: String,
    /// Print the findings as JSON instead of a table.
    #[arg(long)]
    json: bool,
}

fn sweep_command(command: SweepCommand) -> Result<ExitCode> {
    if let Some(SweepAction::Merge { shards, out }) = command.action {
        let outcome = command::merge::merge(&MergeRequest { shards, out })?;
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
    let outcome = command::sweep::sweep(&command.run.request())?;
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

fn validate_command(args: ValidateArgs) -> Result<ExitCode> {
    let (model, _) = resolve(&args.model)?;
    let validation = whiplash::study::findings::validate(&model, &SolverOptions::default())
        .context("computing the findings")?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&validation)?);
    } else {
        print!("{}", whiplash::study::findings::table(&validation));
    }
    Ok(ExitCode::SUCCESS)
}

// --- end sweep and validate ---

// --- sensitivity ---

#[derive(clap::Args)]
struct SensitivityArgs {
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
        let s = self.scenario.keys();
        SensitivityRequest {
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
            // the design's table names the model; `--model` is for the runs
            model: s.model,
            pulse: s.pulse,
            t1_motion: s.t1_motion,
            delta_v: s.delta_v,
            pulse_duration: s.pulse_duration,
            backset: s.backset,
            awareness: s.awareness,
            head_restraint: s.head_restraint,
            set: s.set,
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            cfc: Filters(self.filters.cfc),
            out: self.out,
            threads: self.threads.map(|n| n as usize),
            progress: std::io::stderr().is_terminal(),
        }
    }
}

fn sensitivity_command(request: SensitivityRequest) -> Result<ExitCode> {
    match command::sensitivity::sensitivity(&request)? {
        SensitivityOutcome::Local(outcome) => print_local(&outcome),
        SensitivityOutcome::Global(outcome) => print_global(&outcome),
    }
    Ok(ExitCode::SUCCESS)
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

// --- end sensitivity ---

// --- fit ---

#[derive(clap::Args)]
struct FitArgs {
    #[command(flatten)]
    scenario: ScenarioArgs,
    #[command(flatten)]
    solver: SolverArgs,
    #[command(flatten)]
    filters: FilterArgs,
    /// The measured curves: a CSV file with a time column (units in brackets) or an ISO-MME
    /// test (folder or .mme file).
    #[arg(long, required_unless_present = "dataset")]
    reference: Option<PathBuf>,
    /// A dataset folder (its manifest.yaml names the tests, the T1 motion that drives each,
    /// the responses and their channels): every test fitted at once, each driven by its own
    /// T1 motion; instead of --reference.
    #[arg(long, conflicts_with_all = ["reference", "t1_motion", "pulse"])]
    dataset: Option<PathBuf>,
    /// A model channel, and the reference column or ISO code it is compared with (the
    /// channel's own name when none is given); repeatable. With --dataset, the responses
    /// fitted (all when none is given).
    #[arg(
        long = "channel",
        value_name = "NAME[=COLUMN]",
        required_unless_present = "dataset"
    )]
    channels: Vec<ChannelPair>,
    /// With --dataset: also fit once without each test and rate that fit on the test left out.
    #[arg(long, requires = "dataset")]
    leave_one_out: bool,
    /// A parameter to fit (a path of `whiplash params`), with bounds LO:HI with units as
    /// `sensitivity --vary` takes them; without them the start value's sign is kept
    /// ((0, inf) for a positive start). Repeatable.
    #[arg(long = "free", value_name = "PATH[=LO:HI]", required = true)]
    free: Vec<String>,
    /// The objective minimised.
    #[arg(long, value_enum, default_value_t = whiplash::fit::Objective::LeastSquares)]
    objective: whiplash::fit::Objective,
    /// The most Levenberg-Marquardt iterations (accepted steps).
    #[arg(long, default_value_t = command::fit::MAX_ITERATIONS)]
    max_iterations: usize,
    /// Write fit.json, fitted.yaml and the overlays before and after into this directory.
    #[arg(long)]
    out: PathBuf,
}

impl FitArgs {
    fn request(self) -> FitRequest {
        let s = self.scenario.keys();
        FitRequest {
            reference: self.reference,
            dataset: self.dataset,
            channels: self.channels,
            leave_one_out: self.leave_one_out,
            free: self.free,
            model: s.model,
            pulse: s.pulse,
            t1_motion: s.t1_motion,
            delta_v: s.delta_v,
            pulse_duration: s.pulse_duration,
            backset: s.backset,
            awareness: s.awareness,
            head_restraint: s.head_restraint,
            set: s.set,
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            cfc: Filters(self.filters.cfc),
            objective: Some(self.objective),
            max_iterations: Some(self.max_iterations),
            out: Some(self.out),
        }
    }
}

fn fit_command(request: FitRequest) -> Result<ExitCode> {
    let outcome = command::fit::fit(&request)?;
    notes(&outcome.notes);
    print!("{}", whiplash::fit::table(&outcome.fit));
    for path in outcome.written {
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

// --- end fit ---

// --- corridor ---
/// How `whiplash corridor` averages the curves.
#[derive(Clone, Copy, clap::ValueEnum)]
enum CorridorMethodArg {
    /// Mean and standard deviation at each time of the grid all curves cover.
    Pointwise,
    /// Mean and standard deviations in time and value at points of normalised arc length.
    ArcLength,
}

#[derive(clap::Args)]
struct CorridorArgs {
    /// The tests: CSV files (units in brackets) or ISO-MME tests, at least two.
    #[arg(value_name = "FILE", required = true)]
    files: Vec<PathBuf>,
    /// The column (or ISO channel code) taken from each file.
    #[arg(long)]
    channel: String,
    /// How the curves are averaged.
    #[arg(long, value_enum, default_value = "pointwise")]
    method: CorridorMethodArg,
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
    fn request(self) -> command::corridor::CorridorRequest {
        use command::corridor::CorridorMethod;
        command::corridor::CorridorRequest {
            files: self.files,
            channel: self.channel,
            method: match self.method {
                CorridorMethodArg::Pointwise => CorridorMethod::Pointwise,
                CorridorMethodArg::ArcLength => CorridorMethod::ArcLength,
            },
            sd: Some(self.sd),
            points: self.points,
            warp_points: self.warp_points,
            out: self.out,
        }
    }
}

fn corridor_command(request: command::corridor::CorridorRequest) -> Result<ExitCode> {
    let outcome = command::corridor::corridor(&request)?;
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
// --- end corridor ---

// --- biofidelity ---
#[derive(clap::Args)]
struct BiofidelityArgs {
    /// The dataset's folder, with its manifest.yaml (data/nbdl-15g-frontal).
    #[arg(long)]
    dataset: PathBuf,
    /// A compiled model's name or a YAML file.
    #[arg(long)]
    model: Option<String>,
    /// How the volunteers' averages and corridors are made.
    #[arg(long, value_enum, default_value = "pointwise")]
    corridor: CorridorMethodArg,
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
    fn request(self) -> command::biofidelity::BiofidelityRequest {
        use command::corridor::CorridorMethod;
        command::biofidelity::BiofidelityRequest {
            dataset: self.dataset,
            model: self.model,
            corridor: match self.corridor {
                CorridorMethodArg::Pointwise => CorridorMethod::Pointwise,
                CorridorMethodArg::ArcLength => CorridorMethod::ArcLength,
            },
            solver: self.solver.solver,
            rtol: self.solver.rtol,
            atol: self.solver.atol,
            threads: self.threads.map(|n| n as usize),
            out: self.out,
        }
    }
}

fn biofidelity_command(request: command::biofidelity::BiofidelityRequest) -> Result<ExitCode> {
    let outcome = command::biofidelity::biofidelity(&request)?;
    notes(&outcome.notes);
    print!("{}", whiplash::present::biofidelity::table(&outcome.rated));
    for path in outcome.written {
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
// --- end biofidelity ---
