//! The `whiplash` command line.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use whiplash::compare::{self, ChannelPair};
use whiplash::equations::Prepared;
use whiplash::equations::registry::{self, DEFAULT_MODEL, MODELS};
use whiplash::measured;
use whiplash::present::files;
use whiplash::request::{self, Settings, Value};
use whiplash::sensitivity::sobol::{MAX_RESAMPLES, MAX_SAMPLES};
use whiplash::simulate::{self, ChannelFilter};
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
}

/// The model and the scenario changes applied to it, shared by `simulate`, `report`,
/// `compare` and `fit`.
#[derive(clap::Args)]
struct ScenarioArgs {
    #[command(flatten)]
    base: ModelArgs,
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

impl ModelArgs {
    /// The model, with the measured pulse if one is given; the file's path when it is one.
    fn load(&self) -> Result<(Model, Option<PathBuf>)> {
        Ok(request::load(&self.model, self.pulse.as_deref())?)
    }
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

impl ScenarioArgs {
    /// The scenario settings of the flags.
    fn settings(&self) -> Result<Settings> {
        Ok(Settings {
            delta_v: self.delta_v.map(Value::Si),
            pulse_duration: self.pulse_duration.map(Value::Si),
            backset: self.backset.map(Value::Si),
            awareness: self.awareness.map(Value::Si),
            head_restraint: self.no_head_restraint.then_some(false),
            set: self
                .set
                .iter()
                .map(|a| request::split_assignment(a))
                .collect::<Result<_, _>>()?,
        })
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
    /// Integration method.
    #[arg(long, value_enum, default_value_t = Method::Bdf)]
    solver: Method,
    /// Relative tolerance of the integration.
    #[arg(long, value_parser = positive)]
    rtol: Option<f64>,
    /// Absolute tolerance of the integration.
    #[arg(long, value_parser = positive)]
    atol: Option<f64>,
}

impl SolverArgs {
    fn options(&self) -> SolverOptions {
        let defaults = SolverOptions::default();
        SolverOptions {
            method: self.solver,
            rtol: self.rtol.unwrap_or(defaults.rtol),
            atol: self.atol.unwrap_or(defaults.atol),
            ..defaults
        }
    }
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
        Command::Check { file } => match whiplash_spec::load(&file) {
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
        Command::Simulate(args) => simulate_command(*args),
        Command::Sweep(command) => sweep_command(*command),
        Command::Validate(args) => validate_command(args),
        Command::Figures { model, out } => figures_command(&model, &out),
        Command::Report(args) => report_command(*args),
        Command::Compare(args) => compare_command(*args),
        Command::Sensitivity(args) => sensitivity_command(*args),
        Command::Fit(args) => fit_command(*args),
    }
}

/// A compiled model's name, or a YAML file; the file's path when it is one.
fn resolve(name: &str) -> Result<(Model, Option<PathBuf>)> {
    Ok(request::resolve(name)?)
}

/// The model of `args` with the scenario flags applied; the file's path when it is one. The
/// warnings about its pulse go to stderr.
fn scenario_model(args: &ScenarioArgs) -> Result<(Model, Option<PathBuf>)> {
    let settings = args.settings()?;
    let (mut model, file) = args.base.load()?;
    if args.no_head_restraint && model.head_restraint.is_none() {
        eprintln!("note: model `{}` has no head restraint", model.name);
    }
    settings.apply(&mut model)?;
    warn(&model, args.base.pulse.as_deref());
    Ok((model, file))
}

/// The warnings about the run of `model` (its pulse given by `--pulse`, if it was), on stderr.
fn warn(model: &Model, pulse: Option<&str>) {
    for warning in request::warnings(model, pulse) {
        eprintln!("warning: {warning}");
    }
}

fn compare_command(args: CompareArgs) -> Result<ExitCode> {
    if let Some(dir) = &args.run {
        let scenario = &args.scenario;
        compare::check_recorded_run(
            dir,
            &scenario.settings()?,
            scenario.base.pulse.as_deref(),
            &args.filters.cfc,
        )?;
    }
    let (model, _) = scenario_model(&args.scenario)?;
    let iso = measured::iso_channels(&model);
    let model_curves = match &args.run {
        Some(dir) => {
            let csv = dir.join("channels.csv");
            measured::read_curves(&csv).with_context(|| format!("--run {}", dir.display()))?
        }
        None => {
            let prepared = Prepared::new(model, true)?;
            let simulation = simulate::simulate_filtered(
                &prepared,
                &SolverOptions::default(),
                &args.filters.cfc,
            )?;
            compare::model_curves(&simulation)
        }
    };
    let measured = &args.measured;
    let comparison = compare::compare(&model_curves, &measured.reference, &measured.channels, &iso)
        .with_context(|| format!("comparing with {}", measured.reference.display()))?;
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
    if let Some(dir) = &args.out {
        let written = whiplash::present::files::write_comparison(dir, &comparison)
            .with_context(|| format!("writing the comparison to {}", dir.display()))?;
        for path in written {
            println!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn simulate_command(args: SimulateArgs) -> Result<ExitCode> {
    let (model, file) = scenario_model(&args.scenario)?;
    let options = args.solver.options();
    let prepared = Prepared::new(model, true)?;
    if prepared.interpreted {
        eprintln!(
            "note: model `{}` from {} is not compiled in: running it through the interpreter (slower; add it to model-spec/models and rebuild to compile it)",
            prepared.model.name,
            file.as_deref()
                .map_or("?".into(), |f| f.display().to_string())
        );
    }
    let simulation = simulate::simulate_filtered(&prepared, &options, &args.filters.cfc)?;
    let summary = whiplash::criteria::summarize(&prepared.model, &simulation)?;
    print!("{}", files::summary_table(&summary, &simulation.channels));
    if let Some(dir) = &args.out {
        files::write_results(dir, &simulation, &summary)
            .with_context(|| format!("writing results to {}", dir.display()))?;
        println!(
            "wrote {} and {}",
            dir.join("channels.csv").display(),
            dir.join("summary.json").display()
        );
        if args.iso_mme {
            // Each channel's code carries the CFC class its product channel was filtered with.
            let channels: Vec<_> = measured::iso_channels(&prepared.model)
                .into_iter()
                .map(|c| {
                    let cfc = simulation
                        .filters
                        .get(&c.product)
                        .map(|class| class.number());
                    c.with_cfc(cfc)
                })
                .collect();
            let curves = measured::simulation_curves(&simulation, &channels)?;
            let title = format!("whiplash {} model", prepared.model.name);
            let mme = measured::write_iso_mme(dir, "WHIPLASH", &curves, &title)
                .with_context(|| format!("writing the ISO-MME test to {}", dir.display()))?;
            println!("wrote {} ({} channels)", mme.display(), curves.len());
        }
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
    /// Directory to write report.html into.
    #[arg(long)]
    out: PathBuf,
}

fn figures_command(model: &str, out: &Path) -> Result<ExitCode> {
    let (model, _) = resolve(model)?;
    let plan =
        whiplash::present::figures::SeedFigures::plan(&model).context("making the figures")?;
    let runs = whiplash::study::simulate_each(plan.models(), &SolverOptions::default())
        .context("making the figures")?;
    let figures = plan.draw(&runs).context("making the figures")?;
    let written = whiplash::present::figures::write_figures(out, &figures)
        .with_context(|| format!("writing the figures to {}", out.display()))?;
    for path in written {
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn report_command(args: ReportArgs) -> Result<ExitCode> {
    let (model, _) = scenario_model(&args.scenario)?;
    let prepared = Prepared::new(model, true)?;
    let simulation =
        simulate::simulate_filtered(&prepared, &SolverOptions::default(), &args.filters.cfc)?;
    let summary = whiplash::criteria::summarize(&prepared.model, &simulation)?;
    let comparison = match &args.reference {
        Some(reference) => Some(
            compare::compare(
                &compare::model_curves(&simulation),
                reference,
                &args.channels,
                &measured::iso_channels(&prepared.model),
            )
            .with_context(|| format!("comparing with {}", reference.display()))?,
        ),
        None => None,
    };
    let sensitivity = {
        use whiplash::sensitivity::local;
        let parameters = local::parameters(&prepared.model, &[])?;
        local::local(
            &prepared,
            &SolverOptions::default(),
            &args.filters.cfc,
            parameters,
        )
        .context("computing the sensitivities for the report")?
    };
    let html = whiplash::present::report::report_html_with(
        &prepared.model,
        &simulation,
        &summary,
        comparison.as_ref(),
        Some(&sensitivity),
    )
    .context("making the report")?;
    let path = whiplash::present::report::write_report(&args.out, &html)
        .with_context(|| format!("writing the report to {}", args.out.display()))?;
    println!("wrote {}", path.display());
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
    base: ModelArgs,
    #[command(flatten)]
    solver: SolverArgs,
    #[command(flatten)]
    filters: FilterArgs,
    /// Table format.
    #[arg(long, value_enum, default_value_t = Format::Csv)]
    format: Format,
    /// Run only part K of N of the grid (1-based): the runs whose index i has i % N == K-1.
    #[arg(long, value_name = "K/N", value_parser = |s: &str| s.parse::<Shard>().map_err(|e| e.to_string()))]
    shard: Option<Shard>,
    /// Write sweep.csv (or sweep.parquet) and sweep.json into this directory.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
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
    use std::io::IsTerminal;
    use whiplash::study::{self, RunSettings, Sweep};
    if let Some(SweepAction::Merge { shards, out }) = command.action {
        let report = study::merge(&shards, &out).context("merging the shards")?;
        println!(
            "merged {} shards: {} runs ({} ok, {} error); wrote {} and {}",
            shards.len(),
            report.runs,
            report.ok,
            report.errors,
            report.table.display(),
            report.json.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let args = command.run;
    let out = args.out.context("--out DIR is required")?;
    let (model, file) = args.base.load()?;
    warn(&model, args.base.pulse.as_deref());
    let options = args.solver.options();
    let (format, shard) = (args.format, args.shard);
    let sweep =
        Sweep::new(model, &args.base.model, &args.vary, options)?.with_filters(args.filters.cfc)?;
    if registry::find(&sweep.base.name).is_none() {
        eprintln!(
            "note: model `{}` from {} is not compiled in: running it through the interpreter",
            sweep.base.name,
            file.as_deref()
                .map_or("?".into(), |f| f.display().to_string())
        );
    }
    let started = std::time::Instant::now();
    let settings = RunSettings {
        format,
        shard,
        progress: std::io::stderr().is_terminal(),
    };
    let report = sweep
        .run(&out, settings)
        .with_context(|| format!("running the sweep into {}", out.display()))?;
    println!(
        "{} runs{} of a grid of {} ({} ok, {} error) in {:.1} s; wrote {} and {}",
        report.runs,
        shard.map_or(String::new(), |s| format!(" (shard {s})")),
        sweep.grid.len(),
        report.ok,
        report.errors,
        started.elapsed().as_secs_f64(),
        report.table.display(),
        report.json.display()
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
    #[arg(long, value_name = "K/N", value_parser = |s: &str| s.parse::<Shard>().map_err(|e| e.to_string()))]
    shard: Option<Shard>,
    /// Global: bootstrap resamples of the confidence intervals, 1 to 100000.
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=MAX_RESAMPLES as u64))]
    resamples: u64,
    /// Local: write sensitivity.csv and tornado_<output>.svg into this directory. Global
    /// (required): write sweep.csv, sweep.json, sobol.csv and sobol_<output>.svg.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Global: compute the indices from the complete (merged) table of a study in DIR, and
    /// write sobol.csv and the charts there.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["vary", "samples", "shard", "out", "pulse"])]
    from: Option<PathBuf>,
}

/// `whiplash sensitivity` without `--global`: the exact local sensitivities.
fn local_sensitivity_command(args: SensitivityArgs) -> Result<ExitCode> {
    use whiplash::sensitivity::local;
    let global_only = [
        ("--vary", !args.vary.is_empty()),
        ("--samples", args.samples.is_some()),
        ("--shard", args.shard.is_some()),
        ("--from", args.from.is_some()),
    ];
    if let Some((flag, _)) = global_only.iter().find(|(_, given)| *given) {
        bail!("{flag} belongs to the global study: add --global");
    }
    let (model, _) = scenario_model(&args.scenario)?;
    let prepared = Prepared::new(model, true)?;
    let parameters = local::parameters(&prepared.model, &args.param)?;
    let count = parameters.len();
    let result = local::local(
        &prepared,
        &args.solver.options(),
        &args.filters.cfc,
        parameters,
    )
    .context("computing the sensitivities")?;
    print!(
        "{}",
        local::table(&result, &local::headline(&prepared.model), 5)
    );
    println!(
        "{count} parameters: the sensitivities took {:.0} ms, the simulation {:.1} ms",
        result.sensitivities_ms, result.simulation_ms
    );
    if let Some(dir) = &args.out {
        let written = local::write(dir, &result)
            .with_context(|| format!("writing the sensitivities to {}", dir.display()))?;
        println!(
            "wrote {} and {} tornado charts",
            dir.join(local::SENSITIVITY_FILE).display(),
            written.len() - 1
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn sensitivity_command(args: SensitivityArgs) -> Result<ExitCode> {
    if !args.global {
        return local_sensitivity_command(args);
    }
    use std::io::IsTerminal;
    use whiplash::sensitivity::{self, Study, sobol::Bootstrap};
    use whiplash::study::{self, RunSettings};
    let bootstrap = Bootstrap {
        resamples: args.resamples as usize,
        ..Bootstrap::default()
    };
    let (dir, model) = if let Some(dir) = args.from {
        let file = study::read_sweep_file(&dir)?;
        // the roles name the output channels; without the model, the default names serve
        let model = resolve(&file.model_source).ok().map(|(model, _)| model);
        (dir, model)
    } else {
        let out = args.out.context("--global needs --out DIR")?;
        let samples = args.samples.context("--global needs --samples N")? as usize;
        if args.vary.is_empty() {
            bail!("--global needs a --vary NAME=LO:HI for each parameter");
        }
        let (model, _) = scenario_model(&args.scenario)?;
        let mut study = Study::new(
            model,
            &args.scenario.base.model,
            &args.vary,
            samples,
            args.solver.options(),
        )?;
        study.sweep = study.sweep.with_filters(args.filters.cfc)?;
        let started = std::time::Instant::now();
        let settings = RunSettings {
            format: Format::Csv,
            shard: args.shard,
            progress: std::io::stderr().is_terminal(),
        };
        let report = study
            .sweep
            .run(&out, settings)
            .with_context(|| format!("running the design into {}", out.display()))?;
        println!(
            "{} runs{} of a design of {} ({} ok, {} error) in {:.1} s; wrote {} and {}",
            report.runs,
            args.shard
                .map_or(String::new(), |s| format!(" (shard {s})")),
            study.design.runs(),
            report.ok,
            report.errors,
            started.elapsed().as_secs_f64(),
            report.table.display(),
            report.json.display()
        );
        if args.shard.is_some() {
            println!(
                "merge the shards with `whiplash sweep merge`, then run `whiplash sensitivity --global --from DIR`"
            );
            return Ok(ExitCode::SUCCESS);
        }
        (out, Some(study.sweep.base))
    };
    let results = sensitivity::analyse(&dir, model.as_ref(), &bootstrap)
        .with_context(|| format!("computing the indices from {}", dir.display()))?;
    let written = sensitivity::write(&dir, &results)?;
    print!("{}", sensitivity::table(&results));
    println!(
        "wrote {}",
        written
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(ExitCode::SUCCESS)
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
    #[command(flatten)]
    measured: ReferenceArgs,
    /// A parameter to fit (a path of `whiplash params`), with bounds LO:HI with units as
    /// `sensitivity --vary` takes them; without them the start value's sign is kept
    /// ((0, inf) for a positive start). Repeatable.
    #[arg(long = "free", value_name = "PATH[=LO:HI]", required = true)]
    free: Vec<String>,
    /// The objective minimised.
    #[arg(long, value_enum, default_value_t = whiplash::fit::Objective::LeastSquares)]
    objective: whiplash::fit::Objective,
    /// The most Levenberg-Marquardt iterations (accepted steps).
    #[arg(long, default_value_t = 50)]
    max_iterations: usize,
    /// Write fit.json, fitted.yaml and the overlays before and after into this directory.
    #[arg(long)]
    out: PathBuf,
}

fn fit_command(args: FitArgs) -> Result<ExitCode> {
    use whiplash::fit::{self, FitSettings};
    let (model, _) = scenario_model(&args.scenario)?;
    let free = args
        .free
        .iter()
        .map(|spec| fit::parse_free(spec, &model))
        .collect::<Result<Vec<_>, _>>()?;
    let settings = FitSettings {
        objective: args.objective,
        max_iterations: args.max_iterations,
        options: args.solver.options(),
        filters: args.filters.cfc,
    };
    let measured = &args.measured;
    let result = fit::fit(
        &model,
        &measured.reference,
        &measured.channels,
        &free,
        &settings,
    )
    .with_context(|| format!("fitting to {}", measured.reference.display()))?;
    print!("{}", fit::table(&result));
    let written = whiplash::present::files::write_fit(&args.out, &result)
        .with_context(|| format!("writing the fit to {}", args.out.display()))?;
    for path in written {
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

// --- end fit ---
