//! `whiplash figures` and `whiplash.figures`: the seed paper's Figures 2–11 as SVG files.

use super::error::{CommandError, Within};
use crate::equations::registry::DEFAULT_MODEL;
use crate::present::figures;
use crate::request;
use crate::solve::SolverOptions;
use serde::Deserialize;
use std::path::PathBuf;

/// The figures as asked for. The runs use the default solver options.
#[derive(Clone, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FiguresRequest {
    /// The directory to write `fig02_s_shape.svg` … `fig11_backset.svg` into.
    pub out: PathBuf,
    /// A compiled model's name or a YAML file; the default model when absent.
    pub model: Option<String>,
}

/// The figures written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FiguresOutcome {
    /// The SVG files, in figure order.
    pub written: Vec<PathBuf>,
}

/// Draw the figures of `request`'s model and write them into `out`.
pub fn figures(request: &FiguresRequest) -> Result<FiguresOutcome, CommandError> {
    let (model, _) = request::resolve(request.model.as_deref().unwrap_or(DEFAULT_MODEL))?;
    let plan = figures::SeedFigures::plan(&model).within(|| "making the figures".into())?;
    let runs = crate::study::simulate_each(plan.models(), &SolverOptions::default())
        .within(|| "making the figures".into())?;
    let figures = plan.draw(&runs).within(|| "making the figures".into())?;
    let written = figures::write_figures(&request.out, &figures)
        .within(|| format!("writing the figures to {}", request.out.display()))?;
    Ok(FiguresOutcome { written })
}
