//! The `whiplash` command line.

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use whiplash::output;
use whiplash::registry::{self, DEFAULT_MODEL, MODELS};
use whiplash::simulate::{self, Prepared};
use whiplash::solver::{Method, SolverOptions};
use whiplash_spec::{Dimension, Model, parse_quantity_with_unit};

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
}

#[derive(clap::Args)]
struct SimulateArgs {
    /// A compiled model's name or a YAML file (run by the interpreter if not compiled in).
    #[arg(long, default_value = DEFAULT_MODEL)]
    model: String,
    /// Velocity change of the struck vehicle, with a unit: `20km/h`, `5.56m/s`.
    #[arg(long)]
    delta_v: Option<String>,
    /// Duration of the half-sine pulse, with a unit: `100ms`.
    #[arg(long)]
    pulse_duration: Option<String>,
    /// Head restraint backset, with a unit: `8cm`, `80mm`.
    #[arg(long)]
    backset: Option<String>,
    /// Awareness factor on every pivot stiffness and damping (1.0 unaware).
    #[arg(long)]
    awareness: Option<String>,
    /// Remove the head restraint force.
    #[arg(long)]
    no_head_restraint: bool,
    /// Set any parameter by its path, with a unit: `--set links.thoracic.mass=8kg`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Integration method: bdf, esdirk34 or tr-bdf2.
    #[arg(long, default_value = "bdf")]
    solver: String,
    /// Relative tolerance of the integration.
    #[arg(long)]
    rtol: Option<f64>,
    /// Absolute tolerance of the integration.
    #[arg(long)]
    atol: Option<f64>,
    /// Write channels.csv and summary.json into this directory.
    #[arg(long)]
    out: Option<PathBuf>,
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
                let model = simulate::compiled_model(compiled)?;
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
            if let Some(hr) = &model.head_restraint {
                println!(
                    "{:<45} {:>14} 1",
                    "head_restraint.enabled",
                    u8::from(hr.enabled)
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
    }
}

/// A compiled model's name, or a YAML file; the file's path when it is one.
fn resolve(name: &str) -> Result<(Model, Option<PathBuf>)> {
    let path = Path::new(name);
    if name.ends_with(".yaml") || name.ends_with(".yml") || path.exists() {
        let model = whiplash_spec::load(path).with_context(|| format!("loading {name}"))?;
        return Ok((model, Some(path.to_path_buf())));
    }
    match registry::find(name) {
        Some(compiled) => Ok((simulate::compiled_model(compiled)?, None)),
        None => {
            let names: Vec<&str> = MODELS.iter().map(|m| m.name).collect();
            bail!(
                "no compiled model named `{name}` (compiled: {}; or give a .yaml file)",
                names.join(", ")
            )
        }
    }
}

fn quantity(flag: &str, text: &str, dimension: Dimension) -> Result<f64> {
    parse_quantity_with_unit(text, dimension).with_context(|| format!("--{flag} {text}"))
}

fn simulate_command(args: SimulateArgs) -> Result<ExitCode> {
    let (mut model, file) = resolve(&args.model)?;
    if let Some(dv) = &args.delta_v {
        simulate::set_delta_v(&mut model, quantity("delta-v", dv, Dimension::SPEED)?)?;
    }
    if let Some(duration) = &args.pulse_duration {
        let duration = quantity("pulse-duration", duration, Dimension::TIME)?;
        simulate::set_pulse_duration(&mut model, duration)?;
    }
    if let Some(backset) = &args.backset {
        let backset = quantity("backset", backset, Dimension::LENGTH)?;
        if backset < 0.0 {
            bail!("--backset {backset}: the head would start inside the head restraint");
        }
        model
            .set_parameter("head_restraint.backset", backset)
            .context("--backset")?;
    }
    if let Some(awareness) = &args.awareness {
        let awareness = quantity("awareness", awareness, Dimension::NONE)?;
        if awareness <= 0.0 {
            bail!("--awareness {awareness}: must be positive");
        }
        model.scenario.awareness = awareness;
    }
    if args.no_head_restraint {
        match &mut model.head_restraint {
            Some(hr) => hr.enabled = false,
            None => eprintln!("note: model `{}` has no head restraint", model.name),
        }
    }
    for assignment in &args.set {
        let (path, value) = assignment
            .split_once('=')
            .with_context(|| format!("--set {assignment}: expected PATH=VALUE"))?;
        let dimension = model.parameter_dimension(path).with_context(|| {
            format!(
                "--set {assignment}: no parameter `{path}` (see `whiplash params {}`)",
                model.name
            )
        })?;
        let value = quantity("set", value, dimension)
            .with_context(|| format!("parameter `{path}` is in {dimension}"))?;
        model
            .set_parameter(path, value)
            .with_context(|| format!("--set {assignment}"))?;
    }
    let method: Method = args
        .solver
        .parse()
        .map_err(|e| anyhow::anyhow!("--solver: {e}"))?;
    let mut options = SolverOptions {
        method,
        ..SolverOptions::default()
    };
    if let Some(rtol) = args.rtol {
        options.rtol = rtol;
    }
    if let Some(atol) = args.atol {
        options.atol = atol;
    }
    let prepared = Prepared::new(model, true)?;
    if prepared.interpreted {
        eprintln!(
            "note: model `{}` from {} is not compiled in: running it through the interpreter (slower; add it to model-spec/models and rebuild to compile it)",
            prepared.model.name,
            file.as_deref()
                .map_or("?".into(), |f| f.display().to_string())
        );
    }
    let simulation = simulate::simulate(&prepared, &options)?;
    let summary = simulate::summarize(&prepared.model, &simulation)?;
    print!("{}", output::summary_table(&summary));
    if let Some(dir) = &args.out {
        output::write_results(dir, &simulation, &summary)
            .with_context(|| format!("writing results to {}", dir.display()))?;
        println!(
            "wrote {} and {}",
            dir.join("channels.csv").display(),
            dir.join("summary.json").display()
        );
    }
    Ok(ExitCode::SUCCESS)
}
