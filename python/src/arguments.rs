//! Python arguments as the library's types (quantities, `--set` assignments, solver options,
//! CFC filters, `--vary` ranges), and results back as bytes numpy views.

use crate::errors::{SimulationError, chain, request_error};
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict, PyString};
use std::str::FromStr;
use whiplash::request::{self, Settings, Value};
use whiplash::simulate::ChannelFilter;
use whiplash::solve::{Method, SolverOptions};
use whiplash_spec::Model;

/// A quantity as Python gives it: text with a unit, or a number in SI.
pub(crate) fn value(field: &str, object: &Bound<'_, PyAny>) -> PyResult<Value> {
    if object.is_instance_of::<PyString>() {
        return Ok(Value::Text(object.extract()?));
    }
    match object.extract::<f64>() {
        Ok(number) => Ok(Value::Si(number)),
        Err(_) => Err(PyValueError::new_err(format!(
            "{field}: expected a quantity as text with a unit (`20 km/h`) or a number in SI, not {}",
            object.get_type().name()?
        ))),
    }
}

pub(crate) fn optional_value(
    field: &str,
    object: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<Value>> {
    object
        .filter(|o| !o.is_none())
        .map(|o| value(field, o))
        .transpose()
}

/// `set`: a mapping of parameter path to value, or `PATH=VALUE` strings as `--set` takes
/// them.
pub(crate) fn assignments(
    py: Python<'_>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<(String, Value)>> {
    let Some(set) = set.filter(|s| !s.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(dict) = set.cast::<PyDict>() {
        return dict
            .iter()
            .map(|(path, v)| {
                let path: String = path.extract()?;
                Ok((path.clone(), value(&format!("set {path}"), &v)?))
            })
            .collect();
    }
    let texts: Vec<String> = set.extract().map_err(|_| {
        PyValueError::new_err("set: expected a dict of path to value or a list of `PATH=VALUE`")
    })?;
    texts
        .iter()
        .map(|a| request::split_assignment(a).map_err(|e| request_error(py, &e)))
        .collect()
}

/// The scenario keyword arguments of `simulate`, `compare` and `fit`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn settings(
    py: Python<'_>,
    delta_v: Option<&Bound<'_, PyAny>>,
    pulse_duration: Option<&Bound<'_, PyAny>>,
    backset: Option<&Bound<'_, PyAny>>,
    awareness: Option<&Bound<'_, PyAny>>,
    head_restraint: Option<bool>,
    set: Option<&Bound<'_, PyAny>>,
) -> PyResult<Settings> {
    Ok(Settings {
        delta_v: optional_value("delta_v", delta_v)?,
        pulse_duration: optional_value("pulse_duration", pulse_duration)?,
        backset: optional_value("backset", backset)?,
        awareness: optional_value("awareness", awareness)?,
        head_restraint,
        set: assignments(py, set)?,
    })
}

/// The model named `model` (compiled name or YAML file) with the measured pulse `pulse`.
pub(crate) fn load(py: Python<'_>, model: &str, pulse: Option<&str>) -> PyResult<Model> {
    request::load(model, pulse)
        .map(|(model, _)| model)
        .map_err(|e| request_error(py, &e))
}

/// The model with the scenario settings applied, as `simulate`, `compare` and `fit` run it;
/// the warnings about its pulse raised as Python warnings ([`warn`]).
pub(crate) fn scenario_model(
    py: Python<'_>,
    model: &str,
    pulse: Option<&str>,
    settings: &Settings,
) -> PyResult<Model> {
    let mut model = load(py, model, pulse)?;
    settings
        .apply(&mut model)
        .map_err(|e| request_error(py, &e))?;
    warn(py, &model, pulse)?;
    Ok(model)
}

/// The command line's warnings about the run of `model` (`request::warnings`), each a
/// `UserWarning` at the caller of the package's function; an error only where the warning
/// filter turns warnings into errors.
pub(crate) fn warn(py: Python<'_>, model: &Model, pulse: Option<&str>) -> PyResult<()> {
    let category = py.get_type::<PyUserWarning>();
    for warning in request::warnings(model, pulse) {
        // A message holds no NUL: it is made of numbers and the user's pulse argument.
        let message = std::ffi::CString::new(warning.replace('\0', ""))
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        // stacklevel 2: the user's line that called `whiplash.simulate`, not the package's
        PyErr::warn(py, &category, &message, 2)?;
    }
    Ok(())
}

/// The solver options of `solver`, `rtol` and `atol`, the command line's defaults for those
/// not given.
pub(crate) fn solver_options(
    solver: Option<&str>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> PyResult<SolverOptions> {
    let defaults = SolverOptions::default();
    let method = match solver {
        Some(name) => {
            Method::from_str(name).map_err(|e| PyValueError::new_err(format!("solver: {e}")))?
        }
        None => defaults.method,
    };
    let positive = |name: &str, v: Option<f64>, default: f64| match v {
        Some(v) if v > 0.0 && v.is_finite() => Ok(v),
        Some(_) => Err(PyValueError::new_err(format!(
            "{name}: must be a positive number"
        ))),
        None => Ok(default),
    };
    Ok(SolverOptions {
        method,
        rtol: positive("rtol", rtol, defaults.rtol)?,
        atol: positive("atol", atol, defaults.atol)?,
        ..defaults
    })
}

/// `cfc`: a mapping of channel (or `all`) to class, or `NAME=CLASS` strings as `--cfc`
/// takes them.
pub(crate) fn filters(cfc: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<ChannelFilter>> {
    let Some(cfc) = cfc.filter(|c| !c.is_none()) else {
        return Ok(Vec::new());
    };
    let texts: Vec<String> = if let Ok(dict) = cfc.cast::<PyDict>() {
        dict.iter()
            .map(|(name, class)| Ok(format!("{}={}", name.str()?, class.str()?)))
            .collect::<PyResult<_>>()?
    } else {
        cfc.extract().map_err(|_| {
            PyValueError::new_err(
                "cfc: expected a dict of channel to class or a list of `NAME=CLASS`",
            )
        })?
    };
    texts
        .iter()
        .map(|t| {
            ChannelFilter::from_str(t).map_err(|e| PyValueError::new_err(format!("cfc {t}: {e}")))
        })
        .collect()
}

/// `--vary` specifications from a mapping of name to values: text as `--vary` takes it
/// (`10km/h:30km/h:5km/h`, `2cm,4cm`), or a sequence of values, each text with a unit or a
/// number in the quantity's SI unit.
pub(crate) fn vary_specs(model: &Model, vary: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    let dict = vary
        .cast::<PyDict>()
        .map_err(|_| PyValueError::new_err("vary: expected a dict of name to values"))?;
    let mut specs = Vec::new();
    for (name, values) in dict.iter() {
        let name: String = name.extract()?;
        if values.is_instance_of::<PyString>() {
            specs.push(format!("{name}={}", values.extract::<String>()?));
            continue;
        }
        let list: Vec<Bound<'_, PyAny>> = values.extract().map_err(|_| {
            PyValueError::new_err(format!(
                "vary {name}: expected text as --vary takes it or a list of values"
            ))
        })?;
        let mut texts = Vec::new();
        for item in &list {
            match value(&format!("vary {name}"), item)? {
                Value::Text(text) => texts.push(text),
                Value::Si(number) => {
                    // A number is SI: written with its SI unit, which converts exactly.
                    let unit = whiplash::scenario::Quantity::parse(&name, model)
                        .map(|(_, d)| d.si_unit())
                        .map_err(|e| {
                            PyValueError::new_err(format!("--vary {name}: {}", chain(&e)))
                        })?;
                    texts.push(if unit == "1" {
                        format!("{number:?}")
                    } else {
                        format!("{number:?} {unit}")
                    });
                }
            }
        }
        specs.push(format!("{name}={}", texts.join(",")));
    }
    Ok(specs)
}

/// A float slice as a bytearray of native-endian f64, which `numpy.frombuffer` views
/// without a copy.
pub(crate) fn float_bytes<'py>(
    py: Python<'py>,
    values: &[f64],
) -> PyResult<Bound<'py, PyByteArray>> {
    PyByteArray::new_with(py, values.len() * 8, |buffer| {
        for (chunk, v) in buffer.chunks_exact_mut(8).zip(values) {
            chunk.copy_from_slice(&v.to_ne_bytes());
        }
        Ok(())
    })
}

/// A pool of `threads` threads, or `None` for rayon's pool of every core.
pub(crate) fn pool(threads: Option<usize>) -> PyResult<Option<rayon::ThreadPool>> {
    match threads {
        None => Ok(None),
        Some(0) => Err(PyValueError::new_err("threads: must be at least 1")),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Some)
            .map_err(|e| SimulationError::new_err(format!("threads: {e}"))),
    }
}

pub(crate) fn in_pool<T: Send>(
    pool: &Option<rayon::ThreadPool>,
    f: impl FnOnce() -> T + Send,
) -> T {
    match pool {
        Some(pool) => pool.install(f),
        None => f(),
    }
}
