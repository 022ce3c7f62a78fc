//! Preparing a run: the compiled equations when a compiled model has the model's name and
//! structural fingerprint (`whiplash_codegen::fingerprint`), otherwise the interpreter.

use super::dynamics::Dynamics;
use super::interpreted::Interpreted;
use super::registry;
use crate::error::RunError;
use std::sync::{Arc, OnceLock};
use whiplash_spec::{Model, Parameter, SpecError};

/// A model ready to run: the validated model (with any overrides) and its equations.
pub struct Prepared {
    /// The model, parameters as they will be used.
    pub model: Model,
    /// Its equations.
    pub dynamics: Box<dyn Dynamics>,
    /// True when the equations are interpreted rather than compiled in.
    pub interpreted: bool,
}

impl Prepared {
    /// Build the equations of `model`: the compiled ones if a compiled model has its
    /// name and structural fingerprint, otherwise the interpreter; those driven at T1 when
    /// its scenario has a T1 motion.
    pub fn new(model: Model, prefer_compiled: bool) -> Result<Prepared, RunError> {
        let driven = model.scenario.t1_motion.is_some();
        let no_t1 = || RunError::NoLowerNeck {
            model: model.name.clone(),
        };
        if prefer_compiled && let Some(compiled) = registry::find(&model.name) {
            let parameters = model.parameters();
            if whiplash_codegen::fingerprint_with(&model, &parameters) == compiled.fingerprint {
                let values = parameter_values(&parameters, compiled.parameters)?;
                let build = match driven {
                    true => compiled.driven.ok_or_else(no_t1)?,
                    false => compiled.build,
                };
                return Ok(Prepared {
                    dynamics: build(&values),
                    model,
                    interpreted: false,
                });
            }
        }
        let dynamics = match driven {
            true => Interpreted::driven(&model).ok_or_else(no_t1)?,
            false => Interpreted::new(&model),
        }
        .map_err(RunError::Equations)?;
        Ok(Prepared {
            dynamics: Box::new(dynamics),
            model,
            interpreted: true,
        })
    }

    /// Whether the equations are those driven at T1 (the scenario has a T1 motion).
    pub fn driven(&self) -> bool {
        self.model.scenario.t1_motion.is_some()
    }
}

/// The validated model of a compiled-in model.
pub fn compiled_model(compiled: &registry::CompiledModel) -> Result<Model, RunError> {
    cached_compiled_model(compiled).cloned()
}

/// The compiled-in model, parsed once per process: parsing the YAML costs more than all
/// the rest of preparing a run, and a sweep prepares one run per grid point.
fn cached_compiled_model(compiled: &registry::CompiledModel) -> Result<&'static Model, RunError> {
    static PARSED: OnceLock<Vec<Result<Model, Arc<SpecError>>>> = OnceLock::new();
    let parsed = PARSED.get_or_init(|| {
        registry::MODELS
            .iter()
            .map(|m| whiplash_spec::parse(m.yaml, &format!("{}.yaml", m.name)).map_err(Arc::new))
            .collect()
    });
    let index = registry::MODELS
        .iter()
        .position(|m| m.name == compiled.name)
        .ok_or_else(|| RunError::NotCompiled {
            model: compiled.name.to_string(),
        })?;
    parsed[index]
        .as_ref()
        .map_err(|source| RunError::CompiledYaml {
            model: compiled.name.to_string(),
            source: Arc::clone(source),
        })
}

/// The values of `parameters` (a model's) in the order of a generated parameter vector, which
/// lists them in the same order less those that do not enter the equations.
fn parameter_values(parameters: &[Parameter], paths: &[&str]) -> Result<Vec<f64>, RunError> {
    // search from just after the previous match, so the usual case is one comparison each
    let mut next = 0;
    paths
        .iter()
        .map(|&path| {
            let (before, after) = parameters.split_at(next.min(parameters.len()));
            let found = after
                .iter()
                .position(|p| p.path == path)
                .map(|i| next + i)
                .or_else(|| before.iter().position(|p| p.path == path));
            match found {
                Some(i) => {
                    next = i + 1;
                    Ok(parameters[i].value)
                }
                None => Err(RunError::CompiledParameter {
                    path: path.to_string(),
                }),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::registry::DEFAULT_MODEL;

    /// The default model's YAML with `from` replaced by `to` (once), prepared.
    fn prepared_with(from: &str, to: &str) -> Prepared {
        let yaml = registry::find(DEFAULT_MODEL).unwrap().yaml;
        assert_eq!(yaml.matches(from).count(), 1, "`{from}` once in the YAML");
        let edited = yaml.replacen(from, to, 1);
        let model = whiplash_spec::parse(&edited, &format!("{DEFAULT_MODEL}.yaml")).unwrap();
        Prepared::new(model, true).unwrap()
    }

    #[test]
    fn a_structural_edit_runs_the_interpreter() {
        let edits = [
            // a spring law: a table of three points where the pivot was bilinear
            (
                "spring: { flexion: 40 N*m/rad, extension: 80 N*m/rad }",
                "spring: { table: [[-1 rad, -80 N*m], [0 rad, 0 N*m], [1 rad, 40 N*m]] }",
            ),
            ("posture: equilibrium", "posture: none"),
            // a neutral rotation given where the initial one was
            (
                "damping: 2.0 N*m*s/rad",
                "damping: 2.0 N*m*s/rad\n    neutral: 0 deg",
            ),
        ];
        for (from, to) in edits {
            let prepared = prepared_with(from, to);
            assert!(prepared.interpreted, "`{to}` runs the interpreter");
        }
    }

    #[test]
    fn a_value_edit_keeps_the_compiled_equations() {
        let edits = [
            ("mass: 8.14 kg", "mass: 9 kg"),
            ("backset: 8 cm", "backset: 3 cm"),
            ("gravity: 9.81 m/s^2", "gravity: 0 m/s^2"),
            // the pulse is the runtime's: another kind keeps the equations
            (
                "  half_sine:\n    delta_v: 20 km/h           # seed paper, section 3\n    duration: 100 ms\n",
                "  table: { points: [[0 ms, 0 m/s^2], [50 ms, 50 m/s^2], [100 ms, 0 m/s^2]] }\n",
            ),
        ];
        for (from, to) in edits {
            let prepared = prepared_with(from, to);
            assert!(!prepared.interpreted, "`{to}` keeps the compiled equations");
            // and the equations run at the edited values
            let values = prepared.dynamics.parameters();
            let expected: Vec<f64> = prepared
                .model
                .parameters()
                .into_iter()
                .filter(|p| !whiplash_codegen::derive::is_runtime_only(&p.path))
                .map(|p| p.value)
                .collect();
            assert_eq!(values, expected);
        }
    }
}
