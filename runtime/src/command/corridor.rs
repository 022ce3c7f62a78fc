//! `whiplash corridor` and `whiplash.corridor`: the characteristic average and corridor of
//! one channel of several measured tests (`docs/outputs.md`, "Corridors").

use super::error::{CommandError, Usage, Within};
use crate::base::Choice;
use crate::base::choice::Named;
use crate::measured::MeasuredError;
use crate::measured::{self, Curve};
use crate::present::corridor::{corridor_csv, corridor_svg, write_corridor};
use crate::signal::CorridorError;
use crate::signal::corridor::{self, Corridor, DEFAULT_ARC_POINTS, Method};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use whiplash_spec::Dimension;

/// How the average is made, as a request names it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CorridorMethod {
    /// The mean and standard deviation at each time of a common grid.
    #[default]
    Pointwise,
    /// By normalised arc length, registered when `warp_points` > 0.
    ArcLength,
}

impl Choice for CorridorMethod {
    const WHAT: &'static str = "corridor method";
    const CHOICES: &'static [Named<CorridorMethod>] = &[
        Named {
            name: "pointwise",
            value: CorridorMethod::Pointwise,
            help: "mean and standard deviation at each time of the grid all curves cover",
        },
        Named {
            name: "arc-length",
            value: CorridorMethod::ArcLength,
            help: "mean and standard deviations in time and value at points of normalised arc length",
        },
    ];
}

impl<'de> Deserialize<'de> for CorridorMethod {
    /// By its name in [`Choice::CHOICES`].
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        CorridorMethod::parse(&name).map_err(serde::de::Error::custom)
    }
}

/// Interior control points of each curve's warp by arc length when none are asked for.
pub const DEFAULT_WARP_POINTS: usize = 3;

/// A corridor as asked for.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorridorRequest {
    /// The tests: CSV files (units in brackets) or ISO-MME tests, at least two.
    pub files: Vec<PathBuf>,
    /// The column (or ISO channel code) taken from each.
    pub channel: String,
    /// Point-wise (the default) or by arc length.
    #[serde(default)]
    pub method: CorridorMethod,
    /// The corridor's half-width in standard deviations; 1 when absent.
    pub sd: Option<f64>,
    /// Points of normalised arc length (arc length only); 500 when absent.
    pub points: Option<usize>,
    /// Interior control points of each curve's warp (arc length only; 0: no registration);
    /// 3 when absent.
    pub warp_points: Option<usize>,
    /// The directory to write `corridor.csv` and `corridor.svg` into.
    pub out: Option<PathBuf>,
}

/// A corridor made.
#[derive(Clone, Debug)]
pub struct CorridorOutcome {
    /// The average and its corridor.
    pub corridor: Corridor,
    /// The curves' SI unit.
    pub unit: String,
    /// The curves, one per file, in SI units.
    pub curves: Vec<Curve>,
    /// `corridor.csv` and `corridor.svg`, when written.
    pub written: Vec<PathBuf>,
}

/// Read `request`'s channel from each of its files, make the average and the corridor, and
/// write them into `out`.
pub fn corridor(request: &CorridorRequest) -> Result<CorridorOutcome, CommandError> {
    let channel = &request.channel;
    let name = |i: usize| format!("{}: column `{channel}`", request.files[i].display());
    let curves = request
        .files
        .iter()
        .map(|file| read(file, channel))
        .collect::<Result<Vec<Curve>, _>>()?;
    if let Some(first) = curves.first()
        && let Some(index) = curves.iter().position(|c| c.unit != first.unit)
    {
        return Err(CommandError::within(
            name(index),
            CorridorError::Units {
                unit: curves[index].unit.clone(),
                first: first.unit.clone(),
            },
        ));
    }
    let method = match request.method {
        CorridorMethod::Pointwise => {
            // refused rather than ignored
            for (key, given) in [
                ("points", request.points.is_some()),
                ("warp_points", request.warp_points.is_some()),
            ] {
                if given {
                    return Err(Usage::Invalid {
                        key,
                        reason: "only the arc-length method takes it".into(),
                    }
                    .into());
                }
            }
            Method::Pointwise
        }
        CorridorMethod::ArcLength => Method::ArcLength {
            points: request.points.unwrap_or(DEFAULT_ARC_POINTS),
            warp_points: request.warp_points.unwrap_or(DEFAULT_WARP_POINTS),
        },
    };
    let refs: Vec<(&[f64], &[f64])> = curves.iter().map(|c| (&c.t[..], &c.values[..])).collect();
    let made =
        corridor::corridor(&refs, method, request.sd.unwrap_or(1.0), None).map_err(|error| {
            match error {
                CorridorError::Curve { index, .. } | CorridorError::Repeated { index, .. } => {
                    CommandError::within(name(index), error)
                }
                _ => CommandError::within(
                    format!(
                        "the corridor of column `{channel}` of {} file{}",
                        request.files.len(),
                        if request.files.len() == 1 { "" } else { "s" }
                    ),
                    error,
                ),
            }
        })?;
    let unit = curves.first().map_or_else(String::new, |c| c.unit.clone());
    let written = match &request.out {
        Some(dir) => {
            let labels: Vec<String> = request
                .files
                .iter()
                .map(|f| f.display().to_string())
                .collect();
            let drawn: Vec<(&str, &[f64], &[f64])> = curves
                .iter()
                .zip(&labels)
                .map(|(c, label)| (label.as_str(), &c.t[..], &c.values[..]))
                .collect();
            let svg = corridor_svg(channel, &unit, &drawn, &made, None)?;
            write_corridor(dir, &corridor_csv(&made, &unit), &svg)
                .within(|| format!("writing the corridor to {}", dir.display()))?
        }
        None => Vec::new(),
    };
    Ok(CorridorOutcome {
        corridor: made,
        unit,
        curves,
        written,
    })
}

/// The column `channel` of `file` in SI units. A unit that does not tell its dimension on its
/// own (`g`, the gram or one g) is read as an acceleration, the one a measured channel means.
fn read(file: &Path, channel: &str) -> Result<Curve, MeasuredError> {
    match measured::read_curve(file, Some(channel), None) {
        Err(error @ MeasuredError::Unit { .. }) => {
            measured::read_curve(file, Some(channel), Some(Dimension::ACCELERATION))
                .map_err(|_| error)
        }
        read => read,
    }
}
