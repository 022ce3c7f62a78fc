//! `whiplash fit` and `whiplash.fit`: free parameters fitted so that the model's channels
//! match measured curves.

use super::error::{CommandError, Usage, Within};
use super::fields::{Filters, each_from_text, from_text};
use super::solver_options;
use crate::biofidelity;
use crate::biofidelity::BiofidelityError;
use crate::compare::ChannelPair;
use crate::fit::{self, FitResult, FitSettings, Objective};
use crate::present::files;
use crate::solve::Method;
use std::path::PathBuf;

/// The most Levenberg–Marquardt iterations when a request gives none.
pub const MAX_ITERATIONS: usize = 50;

super::scenario::request_type! {
    /// A fit as asked for.
    #[derive(Clone, Debug, Default, PartialEq)]
    pub struct FitRequest {
        /// The measured curves: a CSV file (units in brackets) or an ISO-MME test; or `dataset`.
        #[serde(default)]
        pub reference: Option<PathBuf>,
        /// A dataset folder (`data/nbdl-15g-frontal`): every test fitted at once, each driven by its
        /// own T1 motion, its responses the references; instead of `reference`.
        #[serde(default)]
        pub dataset: Option<PathBuf>,
        /// Each model channel and the reference column or ISO code it matches, `NAME[=COLUMN]`;
        /// with a dataset, the responses fitted (every response when empty).
        #[serde(default, deserialize_with = "each_from_text")]
        pub channels: Vec<ChannelPair>,
        /// With a dataset: also fit once without each test and rate the fit on the test left out.
        #[serde(default)]
        pub leave_one_out: bool,
        /// Each parameter to fit, `PATH[=LO:HI]` with units.
        pub free: Vec<String>,
        /// The integration method of every run.
        #[serde(default, deserialize_with = "from_text")]
        pub solver: Option<Method>,
        /// The relative tolerance of every run.
        pub rtol: Option<f64>,
        /// The absolute tolerance of every run.
        pub atol: Option<f64>,
        /// CFC filters of every run's channels.
        #[serde(default)]
        pub cfc: Filters,
        /// The objective minimised; least squares when absent.
        #[serde(default, deserialize_with = "from_text")]
        pub objective: Option<Objective>,
        /// The most Levenberg–Marquardt iterations; [`MAX_ITERATIONS`] when absent.
        pub max_iterations: Option<usize>,
        /// The directory to write `fit.json`, `fitted.yaml` and the overlays into.
        pub out: Option<PathBuf>,
    }
}

/// A fit done.
#[derive(Clone, Debug)]
pub struct FitOutcome {
    /// The result, as `fit.json` holds it, with the fitted model.
    pub fit: FitResult,
    /// `fit.json`, `fitted.yaml` and the overlays, when written.
    pub written: Vec<PathBuf>,
    /// What the command line prints as `note: …`.
    pub notes: Vec<String>,
}

/// Fit the free parameters of `request` to its reference, and write the result into `out`.
pub fn fit(request: &FitRequest) -> Result<FitOutcome, CommandError> {
    if request.dataset.is_some() {
        return fit_dataset(request);
    }
    if request.leave_one_out {
        return Err(Usage::Needs {
            key: "leave_one_out",
            needed: "dataset",
        }
        .into());
    }
    let Some(reference) = &request.reference else {
        return Err(Usage::Missing { key: "reference" }.into());
    };
    if request.channels.is_empty() {
        return Err(Usage::Missing { key: "channels" }.into());
    }
    let loaded = request.scenario().load()?;
    let model = &loaded.model;
    super::refuse_pulse_names(model, "free", &request.free)?;
    let free = request
        .free
        .iter()
        .map(|spec| fit::parse_free(spec, model))
        .collect::<Result<Vec<_>, _>>()?;
    let settings = settings(request)?;
    let result = fit::fit(model, reference, &request.channels, &free, &settings)
        .within(|| format!("fitting to {}", reference.display()))?;
    let written = match &request.out {
        Some(dir) => files::write_fit(dir, &result)
            .within(|| format!("writing the fit to {}", dir.display()))?,
        None => Vec::new(),
    };
    Ok(FitOutcome {
        fit: result,
        written,
        notes: loaded.notes,
    })
}

/// The fit's settings from `request`: the objective, the iterations, the solver and `cfc`.
fn settings(request: &FitRequest) -> Result<FitSettings, CommandError> {
    Ok(FitSettings {
        objective: request.objective.unwrap_or_default(),
        max_iterations: request.max_iterations.unwrap_or(MAX_ITERATIONS),
        options: solver_options(request.solver, request.rtol, request.atol)?,
        filters: request.cfc.0.clone(),
    })
}

/// A fit to every test of a dataset at once ([`fit::fit_cases`]), and with `leave_one_out`
/// one fit without each test, rated on that test.
fn fit_dataset(request: &FitRequest) -> Result<FitOutcome, CommandError> {
    let dir = request.dataset.as_ref().expect("a dataset");
    for (given, key) in [
        (request.reference.is_some(), "reference"),
        (request.scenario.t1_motion.is_some(), "t1_motion"),
        (request.scenario.pulse.is_some(), "pulse"),
    ] {
        if given {
            return Err(Usage::Conflicts {
                key,
                with: "dataset",
            }
            .into());
        }
    }
    let within = || format!("fitting to the dataset {}", dir.display());
    let dataset = crate::measured::read_dataset(dir)
        .map_err(BiofidelityError::from)
        .within(within)?;
    let mut set = biofidelity::curve_set(&dataset).within(within)?.clone();
    if !request.channels.is_empty() {
        set.responses.retain(|r| {
            request
                .channels
                .iter()
                .any(|pair| pair.channel == r.channel)
        });
        if let Some(pair) = request
            .channels
            .iter()
            .find(|pair| !set.responses.iter().any(|r| r.channel == pair.channel))
        {
            return Err(Usage::Invalid {
                key: "channels",
                reason: format!(
                    "`{}` is not a response of the dataset `{}`",
                    pair.channel, dataset.name
                ),
            }
            .into());
        }
    }
    let loaded = request.scenario().load()?;
    let model = &loaded.model;
    let cases = biofidelity::fit_cases(model, &set).within(within)?;
    if request.leave_one_out {
        fit::check_leave_one_out(&cases).within(within)?;
    }
    // parsed against a test's model: driven by its T1 motion, which refuses the pulse's
    let driven = cases.first().map_or(model, |case| &case.model);
    let free = request
        .free
        .iter()
        .map(|spec| fit::parse_free(spec, driven))
        .collect::<Result<Vec<_>, _>>()?;
    let mut settings = settings(request)?;
    settings.filters.extend(biofidelity::filters(&set));
    let mut result = fit::fit_cases(model, &cases, &free, &settings).within(within)?;
    if request.leave_one_out {
        result.leave_one_out =
            fit::leave_one_out(model, &cases, &free, &settings).within(within)?;
    }
    let written = match &request.out {
        Some(dir) => files::write_fit(dir, &result)
            .within(|| format!("writing the fit to {}", dir.display()))?,
        None => Vec::new(),
    };
    Ok(FitOutcome {
        fit: result,
        written,
        notes: loaded.notes,
    })
}
