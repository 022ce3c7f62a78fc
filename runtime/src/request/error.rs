//! The errors of a run as a user asks for it: the model, its pulse or T1 motion, the settings.

use crate::error::{Key, RunError, ScenarioError};
use crate::measured::MeasuredError;

/// Why a run as a user asks for it (model, pulse, scenario settings) cannot be set up; the
/// messages name the request's keys ([`Key`]), each front end in its own words.
#[derive(Debug, thiserror::Error)]
pub enum RequestError {
    /// A model file cannot be read or is invalid (with every diagnostic).
    #[error("loading {name}")]
    Load {
        /// The file as named.
        name: String,
        /// Why.
        #[source]
        source: whiplash_spec::SpecError,
    },
    /// No compiled model has the name, and it names no file.
    #[error("no compiled model named `{name}` (compiled: {compiled}; or give a .yaml file)")]
    UnknownModel {
        /// The name as given.
        name: String,
        /// The compiled models, listed.
        compiled: String,
    },
    /// A compiled model's embedded YAML cannot be used.
    #[error(transparent)]
    Compiled(#[from] RunError),
    /// The measured pulse cannot be read.
    #[error("{} {spec}", Key("pulse"))]
    PulseFile {
        /// `FILE[:CHANNEL]` as given.
        spec: String,
        /// Why (boxed: a measured-data error is large and rare).
        #[source]
        source: Box<MeasuredError>,
    },
    /// The measured pulse cannot drive the model.
    #[error("{} {spec}: {curve}", Key("pulse"))]
    Pulse {
        /// `FILE[:CHANNEL]` as given.
        spec: String,
        /// The curve: its file and column.
        curve: String,
        /// Why (boxed, as rare as it is large).
        #[source]
        source: Box<ScenarioError>,
    },
    /// The T1 motion cannot be read or used.
    #[error("{} {spec}: {reason}", Key("t1_motion"))]
    T1Motion {
        /// `FILE[:X,Z,ROT][@t1]` as given.
        spec: String,
        /// Why, naming the file and the column.
        reason: String,
    },
    /// The T1 motion makes the model unusable (an output grid past its limit).
    #[error("{} {spec}", Key("t1_motion"))]
    T1MotionScenario {
        /// `FILE[:X,Z,ROT][@t1]` as given.
        spec: String,
        /// Why (boxed, as rare as it is large).
        #[source]
        source: Box<ScenarioError>,
    },
    /// A measured pulse and a T1 motion were both given: a T1 motion replaces the pulse.
    #[error(
        "{} {pulse} cannot be used with {} {t1_motion}: a T1 motion drives the neck instead of a pulse",
        Key("pulse"),
        Key("t1_motion")
    )]
    PulseAndT1Motion {
        /// The pulse as given.
        pulse: String,
        /// The T1 motion as given.
        t1_motion: String,
    },
    /// A measured pulse was given for a model whose scenario has a T1 motion.
    #[error(
        "{} {spec} cannot be used with model `{model}`: its scenario.t1_motion ({motion}) drives the neck instead of a pulse",
        Key("pulse")
    )]
    PulseOnT1Motion {
        /// The pulse as given.
        spec: String,
        /// The model's name.
        model: String,
        /// Where its T1 motion came from.
        motion: String,
    },
    /// A setting of the pulse was given for a run driven by a T1 motion, which has none.
    #[error(
        "{}{} cannot be used with a T1 motion ({motion}): a T1 motion drives the neck instead of the pulse",
        Key(key),
        value.as_ref().map_or(String::new(), |v| format!(" {v}"))
    )]
    PulseSettingOnT1Motion {
        /// The key that sets it (`delta_v`, `set`, `vary`).
        key: String,
        /// What the key gave, when more than the key says (`pulse.half_sine.delta_v=…`).
        value: Option<String>,
        /// Where the T1 motion came from.
        motion: String,
    },
    /// The model cannot take a scenario setting (`delta_v` on a tabulated pulse).
    #[error("{}", Key(name))]
    Setting {
        /// The setting (`delta_v`).
        name: String,
        /// Why.
        #[source]
        source: ScenarioError,
    },
    /// A scenario setting's text is not a quantity of its dimension.
    #[error("{}", Key(name))]
    Unit {
        /// The setting (`delta_v`).
        name: String,
        /// Why.
        #[source]
        source: whiplash_spec::UnitError,
    },
    /// A `set` lacks its `=`.
    #[error("{} {assignment}: expected PATH=VALUE", Key("set"))]
    SetSyntax {
        /// The assignment as given.
        assignment: String,
    },
    /// A `set` names no parameter of the model.
    #[error(
        "{} {assignment}: no parameter `{path}` (see `whiplash params {model}`)",
        Key("set")
    )]
    UnknownParameter {
        /// The assignment as given.
        assignment: String,
        /// Its path.
        path: String,
        /// The model's name.
        model: String,
    },
    /// A `set` value is not a quantity of the parameter's dimension.
    #[error("{} {assignment}", Key("set"))]
    SetValue {
        /// The assignment as given.
        assignment: String,
        /// Why.
        #[source]
        source: whiplash_spec::UnitError,
    },
    /// The settings make the model unusable (a negative backset, an invalid combination).
    #[error("applying the scenario")]
    Apply(#[source] ScenarioError),
}
