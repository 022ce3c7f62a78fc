//! The scenario's flags, made from the library's one list of its keys
//! (`whiplash::command::Scenario::KEYS`) through clap's builder: each key a flag (its name
//! from `command::flag`, its help the key's documentation), parsed by its kind (a quantity
//! with a unit into SI, a choice among its names), and read back into a `Scenario` through
//! the very serde form the JSON requests take, so no key is listed here.

use clap::builder::{PossibleValue, PossibleValuesParser};
use clap::{Arg, ArgAction, ArgMatches};
use whiplash::command::flag;
use whiplash::command::scenario::{Kind, Scenario};
use whiplash_spec::parse_quantity_with_unit;

/// The model and the scenario changes applied to it, shared by `simulate`, `sweep`,
/// `report`, `compare`, `sensitivity` and `fit`.
pub struct ScenarioArgs(pub Scenario);

/// The flag of `key`, as clap's `long` takes it (`delta-v`); leaked, once per key and run,
/// as clap keeps only static text.
fn long(key: &str) -> &'static str {
    flag(key).trim_start_matches('-').to_string().leak()
}

/// The key as the help names its value (`DELTA_V`), leaked as [`long`] is.
fn upper(key: &str) -> &'static str {
    key.to_uppercase().leak()
}

/// A key's documentation on one line.
fn help(doc: &str) -> String {
    doc.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl clap::Args for ScenarioArgs {
    fn augment_args(command: clap::Command) -> clap::Command {
        Scenario::KEYS.iter().fold(command, |command, key| {
            let arg = Arg::new(key.name).long(long(key.name)).help(help(key.doc));
            let arg = match key.kind {
                Kind::Text(name) => arg.value_name(name),
                Kind::Quantity(dimension) => {
                    arg.value_name(upper(key.name))
                        .value_parser(move |text: &str| {
                            match parse_quantity_with_unit(text, dimension) {
                                // JSON, which reads the flags back, has no infinities
                                Ok(value) if !value.is_finite() => {
                                    Err("must be finite".to_string())
                                }
                                parsed => parsed.map_err(|e| e.to_string()),
                            }
                        })
                }
                Kind::Switch => arg.action(ArgAction::SetTrue),
                Kind::Choice(names) => {
                    arg.value_name(upper(key.name))
                        .value_parser(PossibleValuesParser::new(
                            names()
                                .into_iter()
                                .map(|(name, help)| PossibleValue::new(name).help(help)),
                        ))
                }
                Kind::Assignments => arg.action(ArgAction::Append).value_name("PATH=VALUE"),
            };
            command.arg(arg)
        })
    }

    fn augment_args_for_update(command: clap::Command) -> clap::Command {
        Self::augment_args(command)
    }
}

impl clap::FromArgMatches for ScenarioArgs {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        use serde_json::Value as Json;
        let mut keys = serde_json::Map::new();
        for key in Scenario::KEYS {
            let value = match key.kind {
                Kind::Text(_) | Kind::Choice(_) => {
                    matches.get_one::<String>(key.name).cloned().map(Json::from)
                }
                // in SI, as clap parsed it
                Kind::Quantity(_) => matches.get_one::<f64>(key.name).copied().map(Json::from),
                // the flag switches it off
                Kind::Switch => matches.get_flag(key.name).then_some(Json::Bool(false)),
                Kind::Assignments => matches
                    .get_many::<String>(key.name)
                    .map(|texts| Json::from(texts.cloned().collect::<Vec<_>>())),
            };
            if let Some(value) = value {
                keys.insert(key.name.to_string(), value);
            }
        }
        serde_json::from_value(Json::Object(keys))
            .map(ScenarioArgs)
            .map_err(|e| clap::Error::raw(clap::error::ErrorKind::ValueValidation, e))
    }

    fn update_from_arg_matches(&mut self, matches: &ArgMatches) -> Result<(), clap::Error> {
        *self = Self::from_arg_matches(matches)?;
        Ok(())
    }
}
