//! The command line's own modules: one per command, its clap arguments beside the function
//! that turns them into the command's request, runs it and prints its outcome; here, what
//! several share (the scenario's flags, read from `command::Scenario::KEYS`, the solver's and
//! the filters' flags, the value parsers over the library's tables, the notes).
//!
//! clap lives here only: the library's enums a user names (`Method`, `Format`, `Objective`,
//! `CorridorMethod`, `Muscles`) keep one table each (`base::Choice`), which [`choice`] offers.

pub mod compare;
pub mod corridor;
pub mod fit;
pub mod report;
pub mod scenario;
pub mod sensitivity;
pub mod simulate;
pub mod sweep;

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use std::path::PathBuf;
use whiplash::base::Choice;
use whiplash::command;
use whiplash::compare::ChannelPair;
use whiplash::simulate::ChannelFilter;
use whiplash::solve::Method;
use whiplash::study::Shard;

/// A value parser offering every name of `T` (with its help), from `T`'s one table.
pub fn choice<T: Choice + Clone + Send + Sync>() -> impl TypedValueParser<Value = T> {
    PossibleValuesParser::new(
        T::CHOICES
            .iter()
            .map(|c| PossibleValue::new(c.name).help(c.help)),
    )
    .map(|name| T::parse(&name).expect("a name the parser offered"))
}

/// A positive finite number.
pub fn positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() => Ok(v),
        _ => Err("must be a positive number".into()),
    }
}

/// `K/N`.
pub fn shard(text: &str) -> Result<Shard, String> {
    text.parse::<Shard>().map_err(|e| e.to_string())
}

/// CFC filtering of output channels, shared by every command that simulates.
#[derive(clap::Args)]
pub struct FilterArgs {
    /// Filter channels with the SAE J211-1 / ISO 6487 CFC filter before the criteria:
    /// NAME=CLASS or all=CLASS, CLASS one of 60, 180, 600, 1000; repeatable, later wins.
    #[arg(long = "cfc", value_name = "NAME=CLASS")]
    pub cfc: Vec<ChannelFilter>,
}

impl FilterArgs {
    /// The filters as a request holds them.
    pub fn filters(self) -> command::Filters {
        command::Filters(self.cfc)
    }
}

/// The integration flags shared by `simulate`, `sweep`, `sensitivity`, `fit` and
/// `biofidelity`.
#[derive(clap::Args)]
pub struct SolverArgs {
    /// Integration method (bdf by default).
    #[arg(long, value_parser = choice::<Method>())]
    pub solver: Option<Method>,
    /// Relative tolerance of the integration.
    #[arg(long, value_parser = positive)]
    pub rtol: Option<f64>,
    /// Absolute tolerance of the integration.
    #[arg(long, value_parser = positive)]
    pub atol: Option<f64>,
}

/// The measured curves and the channels rated or matched against them, shared by `compare`
/// and `fit`.
#[derive(clap::Args)]
pub struct ReferenceArgs {
    /// The measured curves: a CSV file with a time column (units in brackets) or an ISO-MME
    /// test (folder or .mme file).
    #[arg(long)]
    pub reference: PathBuf,
    /// A model channel, and the reference column or ISO code it is compared with (the
    /// channel's own name when none is given); repeatable.
    #[arg(long = "channel", value_name = "NAME[=COLUMN]", required = true)]
    pub channels: Vec<ChannelPair>,
}

/// The notes of a command, on stderr.
pub fn notes(notes: &[String]) {
    for note in notes {
        if note.starts_with(command::WARNING) {
            eprintln!("{note}");
        } else {
            eprintln!("note: {note}");
        }
    }
}
