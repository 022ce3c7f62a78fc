//! The commands, each one function from a typed request to a typed outcome: the command
//! line (`main.rs`) parses its flags into the request and prints the outcome, the Python
//! package builds the same request from its keywords (as JSON, [`from_json`]) and converts
//! the same outcome, so both make the same runs, write the same files and fail with the same
//! messages.
//!
//! A request's keys are the Python keywords (`delta_v`, `set`, `out`); quantities are text
//! with a unit or numbers in SI ([`crate::request::Value`]); an unknown key is an error. Every file is
//! written through `base::Staged` by the stage that owns it.
//!
//! The scenario's keys, which six of the requests share, are defined once in [`scenario`];
//! a message names a key as [`Names`] asks, flags for the command line and keywords for
//! Python and the server.
//!
//! One file per command: [`simulate`] (with the [`iso_mme`] export), [`sweep`] and its
//! [`merge`], [`compare`], [`fit`], [`sensitivity`] (local and global), [`report`],
//! [`figures`], [`corridor`] and [`biofidelity`].

pub mod biofidelity;
pub mod compare;
pub mod corridor;
pub mod error;
pub mod fields;
pub mod figures;
pub mod fit;
pub mod iso_mme;
pub mod keys;
pub mod merge;
pub mod report;
pub mod scenario;
pub mod sensitivity;
pub mod simulate;
pub mod sweep;

pub use error::{Class, CommandError, Usage, chain};
pub use fields::{Assignments, Axes, Filters};
pub use keys::{Names, flag};
pub use scenario::Scenario;

use crate::request::RequestError;
use crate::solve::{Method, SolverOptions};
use serde::de::DeserializeOwned;
use whiplash_spec::Model;

/// A request from its JSON text, an object whose keys are the Python keywords; a value of
/// the wrong type, an unknown key or a missing one is an error naming the key.
pub fn from_json<R: DeserializeOwned>(text: &str) -> Result<R, CommandError> {
    let json_error = |key: String, error: &serde_json::Error| {
        // the place in the JSON text means nothing to whoever wrote the keywords
        let message = error.to_string();
        let place = format!(" at line {} column {}", error.line(), error.column());
        let message = message.strip_suffix(&place).unwrap_or(&message).to_string();
        let key = if key == "." { String::new() } else { key };
        CommandError::Json { key, message }
    };
    let mut deserializer = serde_json::Deserializer::from_str(text);
    let request = serde_path_to_error::deserialize(&mut deserializer)
        .map_err(|e| json_error(e.path().to_string(), e.inner()))?;
    deserializer
        .end()
        .map_err(|e| json_error(String::new(), &e))?;
    Ok(request)
}

/// The start of a note that is a warning: the command line prints it as `warning: …`, the
/// Python package raises it as a `UserWarning`.
pub const WARNING: &str = "warning: ";

/// `specs`, the `NAME=VALUES` of a sweep's axes or a global study's ranges, for `model`: an
/// axis over the pulse (one `scenario::names_pulse` names) is refused when a T1 motion
/// drives the model, which then has no pulse to vary.
pub(crate) fn refuse_pulse_axes(model: &Model, specs: &[String]) -> Result<(), CommandError> {
    refuse_pulse_names(model, "vary", specs)
}

/// `specs`, each `NAME` or `NAME=…` of the key `key` (`vary`, `params`, `free`), for
/// `model`: one that names the pulse is refused when a T1 motion drives the model.
pub(crate) fn refuse_pulse_names(
    model: &Model,
    key: &str,
    specs: &[String],
) -> Result<(), CommandError> {
    let Some(motion) = &model.scenario.t1_motion else {
        return Ok(());
    };
    let named = specs.iter().find(|spec| {
        let name = spec.split_once('=').map_or(spec.as_str(), |(name, _)| name);
        crate::scenario::names_pulse(name.trim())
    });
    match named {
        Some(spec) => Err(RequestError::PulseSettingOnT1Motion {
            key: key.to_string(),
            value: Some(spec.clone()),
            motion: motion.source.clone(),
        }
        .into()),
        None => Ok(()),
    }
}

/// The range of a relative tolerance a user may ask for. Below 1e-14 (about 50 times the
/// spacing of `f64`s near 1, 2.2e-16) no step can be that accurate, as its own rounding is
/// larger, and the step size collapses; above 1 a relative error is no accuracy at all.
pub const RTOL_RANGE: (f64, f64) = (1e-14, 1.0);

/// The range of an absolute tolerance (in the state's units: rad, rad/s, m, m/s). Below
/// 1e-20 it is 10¹⁴ times finer than the smallest motion the model resolves and the error
/// test asks the impossible of a state near zero; above 1 it accepts an error of a radian.
pub const ATOL_RANGE: (f64, f64) = (1e-20, 1.0);

/// The solver options of `solver`, `rtol` and `atol`, the defaults for those not given;
/// a tolerance outside [`RTOL_RANGE`] or [`ATOL_RANGE`] is refused.
pub(crate) fn solver_options(
    solver: Option<Method>,
    rtol: Option<f64>,
    atol: Option<f64>,
) -> Result<SolverOptions, CommandError> {
    let defaults = SolverOptions::default();
    let within = |key: &'static str, value: Option<f64>, default: f64, (low, high): (f64, f64)| {
        match value {
            Some(v) if v > 0.0 && v.is_finite() && (low..=high).contains(&v) => Ok(v),
            Some(v) if v > 0.0 && v.is_finite() => Err(Usage::Invalid {
                key,
                reason: format!("{v:e} is outside the plausible range {low:e} to {high:e}"),
            }),
            Some(_) => Err(Usage::Invalid {
                key,
                reason: "must be a positive number".into(),
            }),
            None => Ok(default),
        }
    };
    Ok(SolverOptions {
        method: solver.unwrap_or(defaults.method),
        rtol: within("rtol", rtol, defaults.rtol, RTOL_RANGE)?,
        atol: within("atol", atol, defaults.atol, ATOL_RANGE)?,
        ..defaults
    })
}

/// A rayon pool of `threads` threads, or `None` for the global pool of every core; more
/// threads than cores are capped at the cores, as [`pool_for`] caps them.
pub(crate) fn pool(threads: Option<usize>) -> Result<Option<rayon::ThreadPool>, CommandError> {
    Ok(pool_for(threads, usize::MAX)?.0)
}

/// A rayon pool of `threads` threads for `work` independent runs, or `None` for the global
/// pool of every core, with the note of a cap: threads beyond the cores or the runs would
/// only idle, each holding its stack (10 000 of them for a sweep of 2 runs took 39 s and
/// 1.5 GB), so a pool gets at most as many threads as either.
pub(crate) fn pool_for(
    threads: Option<usize>,
    work: usize,
) -> Result<(Option<rayon::ThreadPool>, Option<String>), CommandError> {
    let invalid = |reason: String| Usage::Invalid {
        key: "threads",
        reason,
    };
    let asked = match threads {
        None => return Ok((None, None)),
        Some(0) => return Err(invalid("must be at least 1".into()).into()),
        Some(n) => n,
    };
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    let used = asked.min(cores).min(work.max(1));
    let note = (used < asked).then(|| {
        let by = if used == work.max(1) && used < cores {
            format!("the runs ({work})")
        } else {
            format!("the cores of this machine ({cores})")
        };
        format!("threads: {asked} asked for, {used} used: no more than {by}")
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(used)
        .build()
        .map_err(|e| CommandError::from(invalid(e.to_string())))?;
    Ok((Some(pool), note))
}

/// `f` on `pool`, or on the global pool.
pub(crate) fn in_pool<T: Send>(
    pool: &Option<rayon::ThreadPool>,
    f: impl FnOnce() -> T + Send,
) -> T {
    match pool {
        Some(pool) => pool.install(f),
        None => f(),
    }
}

/// The note of a model file that runs through the interpreter, `detail` after it.
pub(crate) fn interpreter_note(
    model: &Model,
    file: Option<&std::path::Path>,
    detail: &str,
) -> String {
    format!(
        "model `{}` from {} is not compiled in: running it through the interpreter{detail}",
        model.name,
        file.map_or("?".into(), |f| f.display().to_string())
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::simulate::SimulateRequest;
    use crate::request::Value;

    #[test]
    fn a_request_reads_from_the_python_keywords() {
        let request: SimulateRequest = from_json(
            r#"{"delta_v": "15 km/h", "backset": 0.04, "set": {"b.x": "2 kg", "a.y": 1},
                "cfc": {"all": 60, "phi_oc": "180"}, "solver": "esdirk34"}"#,
        )
        .unwrap();
        assert_eq!(
            request.scenario.delta_v,
            Some(Value::Text("15 km/h".into()))
        );
        assert_eq!(request.scenario.backset, Some(Value::Si(0.04)));
        // in the order given, not sorted
        let pairs = request.scenario.set.pairs().unwrap();
        assert_eq!(pairs[0], ("b.x".into(), Value::Text("2 kg".into())));
        assert_eq!(pairs[1], ("a.y".into(), Value::Si(1.0)));
        let filters: Vec<String> = request.cfc.0.iter().map(ToString::to_string).collect();
        assert_eq!(filters, ["all=60", "phi_oc=180"]);
        assert_eq!(request.solver, Some(Method::Esdirk34));
    }

    #[test]
    fn a_bad_request_names_its_key() {
        let message = |text: &str| {
            from_json::<SimulateRequest>(text)
                .err()
                .unwrap()
                .message(Names::Keywords)
        };
        assert_eq!(
            message(r#"{"awareness": [1]}"#),
            "awareness: invalid type: sequence, expected a quantity as text with a unit (`20 km/h`) or a number in SI"
        );
        let unknown = message(r#"{"dleta_v": 1}"#);
        assert!(
            unknown.starts_with("dleta_v: unknown field `dleta_v`, expected one of"),
            "{unknown}"
        );
        assert!(
            message(r#"{"cfc": {"all": 7}}"#)
                .starts_with("cfc: all=7: unknown channel frequency class `7`")
        );
        assert!(message(r#"{"solver": "rk4"}"#).starts_with("solver: unknown solver method `rk4`"));
        assert_eq!(
            message(r#"{"set": 3}"#),
            "set: invalid type: integer `3`, expected a mapping of parameter path to value or a list of `PATH=VALUE`"
        );
        assert_eq!(message(r#"{} {}"#), "trailing characters");
    }

    #[test]
    fn a_number_reads_back_to_the_very_float() {
        // the Python package writes floats by repr, the shortest text that reads back
        for x in [
            25.0 / 3.6,
            0.1 + 0.2,
            1e-300,
            5e-324,
            123456789.12345679,
            2.0f64.sqrt(),
        ] {
            let text = format!(r#"{{"delta_v": {}}}"#, serde_json::to_string(&x).unwrap());
            let request: SimulateRequest = from_json(&text).unwrap();
            assert_eq!(request.scenario.delta_v, Some(Value::Si(x)), "{text}");
        }
    }
}
