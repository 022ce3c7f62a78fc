//! `whiplash biofidelity` and `whiplash.biofidelity`: a model rated against a dataset of
//! volunteers' tests (`docs/outputs.md`, "Biofidelity").

use super::corridor::{CorridorMethod, DEFAULT_WARP_POINTS};
use super::error::{CommandError, Within};
use super::fields::from_text;
use super::{in_pool, interpreter_note, pool, solver_options};
use crate::biofidelity::{Biofidelity, rate_dataset};
use crate::measured::read_dataset;
use crate::present::biofidelity::write_biofidelity;
use crate::request;
use crate::signal::corridor::{DEFAULT_ARC_POINTS, Method};
use crate::solve;
use serde::Deserialize;
use std::path::PathBuf;

/// A rating as asked for.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BiofidelityRequest {
    /// The dataset's folder, with its `manifest.yaml`.
    pub dataset: PathBuf,
    /// A compiled model's name or a YAML file; the default model when absent.
    pub model: Option<String>,
    /// How the volunteers' averages and corridors are made; point-wise when absent.
    #[serde(default)]
    pub corridor: CorridorMethod,
    /// The integration method of every run.
    #[serde(default, deserialize_with = "from_text")]
    pub solver: Option<solve::Method>,
    /// The relative tolerance of every run.
    pub rtol: Option<f64>,
    /// The absolute tolerance of every run.
    pub atol: Option<f64>,
    /// The threads to run on; every core when absent.
    pub threads: Option<usize>,
    /// The directory to write `biofidelity.json` and the overlays into.
    pub out: Option<PathBuf>,
}

/// A rating done.
#[derive(Clone, Debug)]
pub struct BiofidelityOutcome {
    /// The ratings, as `biofidelity.json` holds them.
    pub rated: Biofidelity,
    /// `biofidelity.json` and the overlays, when written.
    pub written: Vec<PathBuf>,
    /// What the command line prints as `note: …`.
    pub notes: Vec<String>,
}

/// The corridor method of `method` with the defaults of `whiplash corridor`.
pub fn corridor_method(method: CorridorMethod) -> Method {
    match method {
        CorridorMethod::Pointwise => Method::Pointwise,
        CorridorMethod::ArcLength => Method::ArcLength {
            points: DEFAULT_ARC_POINTS,
            warp_points: DEFAULT_WARP_POINTS,
        },
    }
}

/// Rate `request`'s model against its dataset and write the ratings and overlays into `out`.
pub fn biofidelity(request: &BiofidelityRequest) -> Result<BiofidelityOutcome, CommandError> {
    let options = solver_options(request.solver, request.rtol, request.atol)?;
    let pool = pool(request.threads)?;
    let source = request
        .model
        .as_deref()
        .unwrap_or(crate::equations::registry::DEFAULT_MODEL);
    let (model, file) = request::resolve(source)?;
    let mut notes = Vec::new();
    if file.is_some() && crate::equations::registry::find(&model.name).is_none() {
        notes.push(interpreter_note(&model, file.as_deref(), " (slower)"));
    }
    let dir = &request.dataset;
    let dataset = read_dataset(dir)
        .map_err(crate::biofidelity::BiofidelityError::from)
        .within(|| format!("reading the dataset {}", dir.display()))?;
    let method = corridor_method(request.corridor);
    let rated = in_pool(&pool, || rate_dataset(&model, &dataset, method, &options))
        .within(|| format!("rating model `{}` against {}", model.name, dataset.name))?;
    let written = match &request.out {
        Some(out) => write_biofidelity(out, &rated)
            .within(|| format!("writing the ratings to {}", out.display()))?,
        None => Vec::new(),
    };
    Ok(BiofidelityOutcome {
        rated,
        written,
        notes,
    })
}
