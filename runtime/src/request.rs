//! A run as a user asks for it: the model by name or file, its measured pulse or T1 motion,
//! the values as a user gives them ([`Value`]) and the parameters set by path, turned into a
//! model and the [`Change`]s of [`scenario`].
//!
//! The scenario's keys (`model`, `pulse`, `t1_motion`, `delta_v` … `set`) are defined once,
//! in `command::scenario`, which every front end reads and which comes through here, so the
//! command line, the Python package and the server resolve the same models, make the same
//! changes in the same order and fail with the same messages, each naming the keys in its
//! own words ([`Key`]).

use crate::equations::registry::{self, MODELS};
use crate::error::Key;
use crate::measured;
use crate::scenario::{self, Change, Quantity};
use std::path::{Path, PathBuf};
use whiplash_spec::{Dimension, Model, parse_quantity_with_unit};

mod error;

pub use crate::measured::{T1Reader, T1Spelling, read_t1_motion, read_t1_spec};
pub use error::RequestError;

/// A compiled model's name, or a YAML file (a name ending in `.yaml` or `.yml`, or one that
/// exists as a path); the model, and the file's path when it is one.
pub fn resolve(name: &str) -> Result<(Model, Option<PathBuf>), RequestError> {
    let path = Path::new(name);
    if name.ends_with(".yaml") || name.ends_with(".yml") || path.exists() {
        let model = load_file(path).map_err(|source| RequestError::Load {
            name: name.to_string(),
            source,
        })?;
        return Ok((model, Some(path.to_path_buf())));
    }
    match registry::find(name) {
        Some(compiled) => Ok((crate::equations::compiled_model(compiled)?, None)),
        None => Err(RequestError::UnknownModel {
            name: name.to_string(),
            compiled: MODELS.iter().map(|m| m.name).collect::<Vec<_>>().join(", "),
        }),
    }
}

/// The model file at `path`, read and checked, a `scenario.t1_motion.file` in it read as
/// `--t1-motion` reads its file ([`T1Reader`]).
pub fn load_file(path: &Path) -> Result<Model, whiplash_spec::SpecError> {
    whiplash_spec::load_with(path, Some(&T1Reader))
}

/// [`resolve`] `name`, then drive it with the measured pulse `pulse` (`FILE[:CHANNEL]`, see
/// [`use_measured_pulse`]) or the T1 motion `t1_motion` (`FILE[:X,Z,ROT][@t1]`, see
/// [`use_t1_motion`]) when one is given; both, or a pulse for a model whose scenario has a
/// T1 motion, are refused.
pub fn load(
    name: &str,
    pulse: Option<&str>,
    t1_motion: Option<&str>,
) -> Result<(Model, Option<PathBuf>), RequestError> {
    if let (Some(pulse), Some(t1_motion)) = (pulse, t1_motion) {
        return Err(RequestError::PulseAndT1Motion {
            pulse: pulse.to_string(),
            t1_motion: t1_motion.to_string(),
        });
    }
    let (mut model, file) = resolve(name)?;
    if let Some(pulse) = pulse {
        if let Some(motion) = &model.scenario.t1_motion {
            return Err(RequestError::PulseOnT1Motion {
                spec: pulse.to_string(),
                model: model.name.clone(),
                motion: motion.source.clone(),
            });
        }
        use_measured_pulse(&mut model, pulse)?;
    }
    if let Some(t1_motion) = t1_motion {
        use_t1_motion(&mut model, t1_motion)?;
    }
    Ok((model, file))
}

/// `FILE[:X,Z,ROT][@t1]` ([`T1Spelling`]): a measured motion of T1 (a CSV file or an
/// ISO-MME test) drives `model` instead of its pulse, and its run ends at the motion's last
/// sample ([`scenario::measured_t1_motion`]).
pub fn use_t1_motion(model: &mut Model, spec: &str) -> Result<(), RequestError> {
    let motion = read_t1_spec(spec).map_err(|reason| RequestError::T1Motion {
        spec: spec.to_string(),
        reason,
    })?;
    scenario::measured_t1_motion(model, motion).map_err(|source| RequestError::T1MotionScenario {
        spec: spec.to_string(),
        source: Box::new(source),
    })
}

/// `FILE[:CHANNEL]`: a measured sled acceleration (a CSV column or an ISO-MME channel, in
/// any acceleration unit) as `model`'s pulse; CHANNEL may be left out when the file has one
/// curve. A `:` followed by a path separator belongs to the file name (`C:\tests\…`).
pub fn use_measured_pulse(model: &mut Model, spec: &str) -> Result<(), RequestError> {
    let (file, channel) = pulse_file(spec);
    let curve = measured::read_curve(Path::new(file), channel, Some(Dimension::ACCELERATION))
        .map_err(|source| RequestError::PulseFile {
            spec: spec.to_string(),
            source: Box::new(source),
        })?;
    scenario::measured_pulse(model, &curve.t, &curve.values).map_err(|source| RequestError::Pulse {
        spec: spec.to_string(),
        curve: curve.source.clone(),
        source: Box::new(source),
    })
}

/// `FILE[:CHANNEL]` split into the file (always the start of `spec`) and the channel, as
/// [`use_measured_pulse`] reads it.
pub fn pulse_file(spec: &str) -> (&str, Option<&str>) {
    match spec.rsplit_once(':') {
        Some((file, channel)) if !channel.contains(['/', '\\']) && !file.is_empty() => {
            (file, Some(channel))
        }
        _ => (spec, None),
    }
}

/// What a user should know about the run of `model`, its scenario settings applied, that
/// does not stop it: the [`scenario::pulse_warnings`], each named by where the pulse came
/// from (the key `pulse` and `FILE[:CHANNEL]` when `pulse` is given, else the model's `pulse`). The
/// command line prints them after `warning: `; the Python package raises them as
/// `UserWarning`s. A run driven by a T1 motion has none: its pulse is unused.
pub fn warnings(model: &Model, pulse: Option<&str>) -> Vec<String> {
    // a run driven by a T1 motion does not use its pulse: nothing of it is doubtful
    if model.scenario.t1_motion.is_some() {
        return Vec::new();
    }
    let origin = match pulse {
        Some(spec) => format!("{} {spec}", Key("pulse")),
        None => "pulse".to_string(),
    };
    scenario::pulse_warnings(model)
        .iter()
        .map(|warning| format!("{origin}: {warning}"))
        .collect()
}

/// A value as a user gives it: text with a unit (`20 km/h`), or a number in the SI unit of
/// the quantity.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Text with a unit, read by [`parse_quantity_with_unit`].
    Text(String),
    /// A number in SI (m/s, s, m, N·m/rad …; 1 for pure numbers).
    Si(f64),
}

impl Value {
    /// The value in SI for `dimension`.
    pub fn si(&self, dimension: Dimension) -> Result<f64, whiplash_spec::UnitError> {
        match self {
            Value::Text(text) => parse_quantity_with_unit(text, dimension),
            Value::Si(value) => Ok(*value),
        }
    }
}

impl<'de> serde::Deserialize<'de> for Value {
    /// Text (`"20 km/h"`) or a number (SI).
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Value, D::Error> {
        struct ValueVisitor;
        impl serde::de::Visitor<'_> for ValueVisitor {
            type Value = Value;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a quantity as text with a unit (`20 km/h`) or a number in SI")
            }
            fn visit_str<E: serde::de::Error>(self, text: &str) -> Result<Value, E> {
                Ok(Value::Text(text.to_string()))
            }
            fn visit_f64<E: serde::de::Error>(self, number: f64) -> Result<Value, E> {
                Ok(Value::Si(number))
            }
            fn visit_i64<E: serde::de::Error>(self, number: i64) -> Result<Value, E> {
                Ok(Value::Si(number as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, number: u64) -> Result<Value, E> {
                Ok(Value::Si(number as f64))
            }
        }
        deserializer.deserialize_any(ValueVisitor)
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Text(text) => f.write_str(text),
            Value::Si(value) => write!(f, "{value}"),
        }
    }
}

/// One `set` entry `PATH=VALUE` as a path and its value; an error without `=`.
pub fn split_assignment(assignment: &str) -> Result<(String, Value), RequestError> {
    let (path, value) = assignment
        .split_once('=')
        .ok_or_else(|| RequestError::SetSyntax {
            assignment: assignment.to_string(),
        })?;
    Ok((path.to_string(), Value::Text(value.to_string())))
}

/// The change of the parameter `path` of `model` to `value`: an error naming the assignment
/// for a path the model does not have or a value not of its dimension.
pub fn parameter_change(model: &Model, path: &str, value: &Value) -> Result<Change, RequestError> {
    let assignment = format!("{path}={value}");
    let dimension =
        model
            .parameter_dimension(path)
            .ok_or_else(|| RequestError::UnknownParameter {
                assignment: assignment.clone(),
                path: path.to_string(),
                model: model.name.clone(),
            })?;
    let value = value
        .si(dimension)
        .map_err(|source| RequestError::SetValue { assignment, source })?;
    Ok(Change::new(Quantity::Parameter(path.to_string()), value))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_file_reads_its_motion_file_beside_it_and_refuses_a_pulse_with_it() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("m.csv"),
            "t [ms],x [g],z [g],rot [deg]\n0,0,0,0\n50,-10,1,20\n100,0,0,30\n",
        )
        .unwrap();
        let default_yaml = crate::equations::registry::find("four-segment")
            .unwrap()
            .yaml;
        let yaml = default_yaml.replace("\nscenario:", "\nscenario:\n  t1_motion: { file: m.csv }");
        let yaml = yaml.replace("  duration: 300 ms", "  duration: 80 ms");
        let path = dir.path().join("driven.yaml");
        std::fs::write(&path, yaml).unwrap();
        let name = path.to_str().unwrap();
        let (model, _) = load(name, None, None).unwrap();
        let m = model.scenario.t1_motion.as_ref().unwrap();
        assert_eq!(m.source, "m.csv");
        assert_eq!(m.t, [0.0, 0.05, 0.1]);
        assert_eq!(model.scenario.duration, 0.08);
        let error = load(name, Some("m.csv:x"), None).unwrap_err();
        assert_eq!(
            error.to_string(),
            "pulse m.csv:x cannot be used with model `driven`: its scenario.t1_motion (m.csv) \
             drives the neck instead of a pulse"
        );
        let error = load("four-segment", Some("m.csv:x"), Some("m.csv")).unwrap_err();
        assert_eq!(
            error.to_string(),
            "pulse m.csv:x cannot be used with t1_motion m.csv: a T1 motion drives the neck \
             instead of a pulse"
        );
        // the flag's motion ends the run; a duration set after may shorten it, not lengthen
        let spec = dir.path().join("m.csv").display().to_string();
        let (model, _) = load("four-segment", None, Some(&spec)).unwrap();
        assert_eq!(model.scenario.duration, 0.1);
        let longer = parameter_change(&model, "scenario.duration", &Value::Text("120 ms".into()));
        let error = scenario::apply(&mut model.clone(), &[longer.unwrap()]).unwrap_err();
        let message = crate::command::chain(&error);
        assert!(
            message.ends_with(&format!(
                "scenario.duration: the run of 0.12 s is longer than the T1 motion {spec}, which \
                 ends at 0.1 s"
            )),
            "{message}"
        );
    }
}
