//! The grid of a sweep: the `--vary` axes, their values, and the Cartesian product.

use super::SweepError;
use crate::scenario::{Change, Quantity};
use serde::{Deserialize, Serialize};
use whiplash_spec::{Dimension, Model, parse_quantity_with_unit};

/// Tolerance, relative to the step, within which a range's end counts as on the grid.
pub const RANGE_TOLERANCE: f64 = 1e-9;

/// Most values one `--vary` range may produce: a guard against a mistyped step.
pub const MAX_AXIS_VALUES: usize = 1_000_000;

/// Most runs one grid may have.
pub const MAX_RUNS: usize = 1 << 40;

/// One varied quantity and its values.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// The name as given (`delta_v`, `links.thoracic.mass`): the table's column.
    pub name: String,
    /// The values as given (`10km/h:30km/h:5km/h`).
    pub spec: String,
    /// What it changes.
    pub target: Quantity,
    /// The SI unit of `values` (`m/s`; `1` for pure numbers and on/off).
    pub unit: String,
    /// The values, SI; for `head_restraint` 1 (on) and 0 (off).
    pub values: Vec<f64>,
}

/// Parse a list (`2cm,4cm,8cm`) or a range (`a:b:step`, each with a unit) of quantities of
/// `dimension` into SI values.
///
/// A range holds `a + k·step` for `k = 0, 1, …` up to `b`, including `b` when it lies on the
/// grid within [`RANGE_TOLERANCE`] of the step. Pure numbers (`dimension` NONE) need no unit.
pub fn parse_values(spec: &str, dimension: Dimension) -> Result<Vec<f64>, String> {
    let spec = spec.trim();
    if spec.is_empty() {
        return Err("no values".into());
    }
    let quantity = |text: &str| -> Result<f64, String> {
        let text = text.trim();
        if text.is_empty() {
            return Err("an empty value in the list".into());
        }
        parse_quantity_with_unit(text, dimension).map_err(|e| e.to_string())
    };
    if spec.contains(':') {
        let parts: Vec<&str> = spec.split(':').collect();
        let [a, b, step] = parts[..] else {
            return Err("a range is START:END:STEP".into());
        };
        let (a_text, b_text, step_text) = (a.trim(), b.trim(), step.trim());
        let (a, b, step) = (quantity(a_text)?, quantity(b_text)?, quantity(step_text)?);
        if step <= 0.0 {
            return Err(format!("the step {step_text} must be positive"));
        }
        if b < a {
            return Err(format!("the end {b_text} is below the start {a_text}"));
        }
        let steps = ((b - a) / step + RANGE_TOLERANCE).floor();
        if steps >= MAX_AXIS_VALUES as f64 {
            return Err(format!(
                "the range has more than {MAX_AXIS_VALUES} values (is the step right?)"
            ));
        }
        // a + k·step, not accumulated, so no rounding error builds up along the range
        Ok((0..=steps as usize).map(|k| a + k as f64 * step).collect())
    } else {
        spec.split(',').map(quantity).collect()
    }
}

fn parse_switch(spec: &str) -> Result<Vec<f64>, String> {
    spec.split(',')
        .map(|v| match v.trim() {
            "on" => Ok(1.0),
            "off" => Ok(0.0),
            "" => Err("an empty value in the list".to_string()),
            other => Err(format!("`{other}`: expected on or off")),
        })
        .collect()
}

impl Axis {
    /// Parse `NAME=VALUES` against the model it will vary.
    ///
    /// NAME is one of [`SCENARIO_NAMES`](crate::scenario::SCENARIO_NAMES) or a parameter path of `model` (see
    /// `whiplash params`); VALUES is a list or range as [`parse_values`] takes, or `on,off`
    /// for `head_restraint`.
    pub fn parse(text: &str, model: &Model) -> Result<Axis, SweepError> {
        let error = |reason: String| SweepError::Vary {
            spec: text.to_string(),
            reason,
        };
        let (name, spec) = text
            .split_once('=')
            .ok_or_else(|| error("expected NAME=VALUES".into()))?;
        let (name, spec) = (name.trim(), spec.trim());
        let (target, dimension) = Quantity::parse(name, model).map_err(|e| error(e.to_string()))?;
        let values = match target {
            Quantity::HeadRestraint => parse_switch(spec),
            _ => parse_values(spec, dimension),
        }
        .map_err(error)?;
        Ok(Axis {
            name: name.to_string(),
            spec: spec.to_string(),
            target,
            unit: dimension.si_unit(),
            values,
        })
    }

    /// This axis at `value` (SI).
    pub fn change(&self, value: f64) -> Change {
        Change::new(self.target.clone(), value)
    }
}

/// The Cartesian product of the axes, in the order given, the last varying fastest; or an
/// explicit list of points ([`Grid::from_points`], [`Grid::from_source`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The axes.
    pub axes: Vec<Axis>,
    runs: usize,
    explicit: Option<Explicit>,
}

/// The points of an explicit list, each made when its run needs it: a shard of a large
/// design holds only the points it runs, never the whole list.
pub trait PointSource: Send + Sync {
    /// The number of points.
    fn len(&self) -> usize;

    /// Whether there is no point.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Point `index` (SI, one value per axis), for `index` below [`PointSource::len`].
    fn point(&self, index: usize) -> Vec<f64>;
}

impl PointSource for Vec<Vec<f64>> {
    fn len(&self) -> usize {
        self.as_slice().len()
    }

    fn point(&self, index: usize) -> Vec<f64> {
        self[index].clone()
    }
}

/// Points given one by one in run order, in place of the Cartesian product of the axes.
#[derive(Clone)]
struct Explicit {
    design: Design,
    points: std::sync::Arc<dyn PointSource>,
}

impl std::fmt::Debug for Explicit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Explicit")
            .field("design", &self.design)
            .field("points", &self.points.len())
            .finish()
    }
}

impl PartialEq for Explicit {
    /// The same design, by its scheme, samples and fingerprint.
    fn eq(&self, other: &Explicit) -> bool {
        self.design == other.design && self.points.len() == other.points.len()
    }
}

/// Points whose values [`Design::fingerprint`] hashes: all of a list up to this many, else
/// the first this many, so a large design is not made whole to be checked.
pub const FINGERPRINT_POINTS: usize = 1 << 16;

/// What made an explicit list of points, as `sweep.json` records it: the shards of one
/// design must agree on it, and a command reading the table back learns from it which run
/// is which point.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Design {
    /// The sampling scheme (`saltelli-sobol`): how run indices map to points.
    pub scheme: String,
    /// The scheme's number of base samples N.
    pub samples: usize,
    /// FNV-1a 64 hash of the values of the first [`FINGERPRINT_POINTS`] points (every point
    /// of a shorter list), bit for bit, in run order.
    pub fingerprint: String,
}

impl Grid {
    /// The grid of `axes`: at least one, no name twice, at most [`MAX_RUNS`] runs.
    pub fn new(axes: Vec<Axis>) -> Result<Grid, SweepError> {
        if axes.is_empty() {
            return Err(SweepError::Grid(format!(
                "a sweep needs at least one axis in {}",
                crate::error::Key("vary")
            )));
        }
        for (i, axis) in axes.iter().enumerate() {
            if axes[..i]
                .iter()
                .any(|a| a.name == axis.name || a.target == axis.target)
            {
                return Err(SweepError::Grid(format!("`{}` is varied twice", axis.name)));
            }
        }
        let runs = axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .filter(|&n| n <= MAX_RUNS)
            .ok_or_else(|| SweepError::Grid(format!("the grid has more than {MAX_RUNS} runs")))?;
        Ok(Grid {
            axes,
            runs,
            explicit: None,
        })
    }

    /// An explicit list of `points` (SI, one value per axis each), run `i` at `points[i]`,
    /// made by `scheme` from `samples` base samples. The axes name the columns and say what
    /// each value changes; their `values` are not used to make points.
    pub fn from_points(
        axes: Vec<Axis>,
        scheme: &str,
        samples: usize,
        points: Vec<Vec<f64>>,
    ) -> Result<Grid, SweepError> {
        if let Some(i) = points.iter().position(|p| p.len() != axes.len()) {
            return Err(SweepError::Grid(format!(
                "point {i} has {} values for {} axes",
                points[i].len(),
                axes.len()
            )));
        }
        Grid::from_source(axes, scheme, samples, std::sync::Arc::new(points))
    }

    /// [`Grid::from_points`] with the points made on demand by `points`, each with one
    /// value per axis.
    pub fn from_source(
        axes: Vec<Axis>,
        scheme: &str,
        samples: usize,
        points: std::sync::Arc<dyn PointSource>,
    ) -> Result<Grid, SweepError> {
        let mut grid = Grid::new(axes)?;
        if points.is_empty() || points.len() > MAX_RUNS {
            return Err(SweepError::Grid(format!(
                "a list of points has 1 to {MAX_RUNS} runs, not {}",
                points.len()
            )));
        }
        let first = points.point(0).len();
        if first != grid.axes.len() {
            return Err(SweepError::Grid(format!(
                "point 0 has {first} values for {} axes",
                grid.axes.len()
            )));
        }
        let hashed = points.len().min(FINGERPRINT_POINTS);
        let bytes = (0..hashed)
            .flat_map(|i| points.point(i))
            .flat_map(|v| v.to_bits().to_le_bytes());
        grid.runs = points.len();
        grid.explicit = Some(Explicit {
            design: Design {
                scheme: scheme.to_string(),
                samples,
                fingerprint: super::fnv1a64(bytes),
            },
            points,
        });
        Ok(grid)
    }

    /// What made the points of an explicit list; `None` for a Cartesian product.
    pub fn design(&self) -> Option<&Design> {
        self.explicit.as_ref().map(|e| &e.design)
    }

    /// The number of runs.
    pub fn len(&self) -> usize {
        self.runs
    }

    /// Whether the grid has no run (never, since every axis has a value).
    pub fn is_empty(&self) -> bool {
        self.runs == 0
    }

    /// The values (SI, one per axis) of run `index`.
    ///
    /// # Panics
    ///
    /// Panics if `index` is not below [`Grid::len`].
    pub fn point(&self, index: usize) -> Vec<f64> {
        assert!(index < self.runs, "run {index} of a grid of {}", self.runs);
        if let Some(explicit) = &self.explicit {
            return explicit.points.point(index);
        }
        let mut rest = index;
        let mut point = vec![0.0; self.axes.len()];
        for (value, axis) in point.iter_mut().zip(&self.axes).rev() {
            let n = axis.values.len();
            *value = axis.values[rest % n];
            rest /= n;
        }
        point
    }
}
