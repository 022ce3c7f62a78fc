//! Preparing a run: the compiled equations when a compiled model has the model's structure,
//! otherwise the interpreter.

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
    /// name and structure, otherwise the interpreter; those driven at T1 when its scenario
    /// has a T1 motion.
    pub fn new(model: Model, prefer_compiled: bool) -> Result<Prepared, RunError> {
        let driven = model.scenario.t1_motion.is_some();
        let no_t1 = || RunError::NoLowerNeck {
            model: model.name.clone(),
        };
        if prefer_compiled && let Some(compiled) = registry::find(&model.name) {
            let reference = cached_compiled_model(compiled)?;
            let parameters = model.parameters();
            if same_structure(reference, &model, &parameters) {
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
    cached_compiled_model(compiled).map(|c| c.model.clone())
}

/// A compiled-in model as parsed from its embedded YAML, and its parameter paths.
struct CompiledReference {
    model: Model,
    paths: Vec<String>,
}

/// The compiled-in model, parsed once per process: parsing the YAML costs more than all
/// the rest of preparing a run, and a sweep prepares one run per grid point.
fn cached_compiled_model(
    compiled: &registry::CompiledModel,
) -> Result<&'static CompiledReference, RunError> {
    static PARSED: OnceLock<Vec<Result<CompiledReference, Arc<SpecError>>>> = OnceLock::new();
    let parsed = PARSED.get_or_init(|| {
        registry::MODELS
            .iter()
            .map(|m| {
                let model =
                    whiplash_spec::parse(m.yaml, &format!("{}.yaml", m.name)).map_err(Arc::new)?;
                let paths = model.parameters().into_iter().map(|p| p.path).collect();
                Ok(CompiledReference { model, paths })
            })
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

/// Models with the same topology and spring laws share generated code; `parameters` are
/// those of `b`. The pulse and the sampling do not enter the generated equations, so a
/// tabulated pulse in place of the half-sine keeps the compiled code.
fn same_structure(a: &CompiledReference, b: &Model, parameters: &[Parameter]) -> bool {
    let a_model = &a.model;
    let in_equations = |path: &&str| !whiplash_codegen::derive::is_runtime_only(path);
    a.paths
        .iter()
        .map(String::as_str)
        .filter(in_equations)
        .eq(parameters
            .iter()
            .map(|p| p.path.as_str())
            .filter(in_equations))
        && a_model.posture == b.posture
        && a_model.head_restraint.is_some() == b.head_restraint.is_some()
        && a_model
            .bodies
            .iter()
            .map(|b| b.link)
            .eq(b.bodies.iter().map(|b| b.link))
        && a_model.head_restraint.as_ref().map(|h| h.body)
            == b.head_restraint.as_ref().map(|h| h.body)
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
