//! Parameter studies: a grid of scenarios run in parallel and streamed to one table.
//!
//! A sweep varies one or more quantities ([`Axis`]), each over a list or a range of values;
//! the grid is their Cartesian product in the order given, the last varying fastest, and
//! each run has an index `0..N`. A shard `K/N` runs the indices `i` with `i % N == K − 1`,
//! so shards partition the grid and can run on separate machines (a Slurm job array) and be
//! merged afterwards ([`merge`](fn@merge)).
//!
//! Each run clones the base model, applies its values, re-checks the model (so a bad
//! combination is reported like a bad YAML value), prepares its equations, simulates and
//! summarizes. A failed run is a row with status `error` and its message; the sweep goes on.
//! Runs go in parallel in chunks of [`CHUNK`], each written in run order before the next
//! starts, so memory stays flat however large the grid; the table goes to a temporary file
//! renamed into place only when complete.

use crate::base::Staged;
use crate::criteria::Summary;
use crate::equations::Prepared;
use crate::error::RunError;
use crate::scenario::{self, Change};
use crate::simulate::{self, ChannelFilter};
use crate::solve::SolverOptions;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use whiplash_spec::Model;

mod error;
pub mod findings;
mod grid;
mod merge;
mod parquet;
mod shard;
mod table;

pub use error::{MergeError, SweepError};
pub use grid::{
    Axis, Design, FINGERPRINT_POINTS, Grid, MAX_AXIS_VALUES, MAX_RUNS, PointSource,
    RANGE_TOLERANCE, parse_values,
};
pub use merge::{MergeReport, merge, read_sweep_file};
pub use shard::Shard;
use table::TableWriter;
pub use table::{Columns, Format, Row, criteria_columns};

/// Runs held at once by a sweep: they run in parallel, then are written in run order.
pub const CHUNK: usize = 1024;

/// The table file of a sweep in CSV.
pub const CSV_FILE: &str = "sweep.csv";
/// The table file of a sweep in Parquet.
pub const PARQUET_FILE: &str = "sweep.parquet";
/// The grid definition of a sweep.
pub const JSON_FILE: &str = "sweep.json";

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> SweepError + '_ {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The model of one grid point: `base` with each axis set to its value, re-checked.
pub fn model_at(base: &Model, axes: &[Axis], point: &[f64]) -> Result<Model, RunError> {
    let changes: Vec<Change> = axes
        .iter()
        .zip(point)
        .map(|(axis, &value)| axis.change(value))
        .collect();
    Ok(scenario::changed(base, &changes)?)
}

/// Run one grid point: its model, prepared with the compiled equations when they fit,
/// simulated and summarized; the run keeps only the columns the criteria read (a row is the
/// one a full run gives, to the bit).
pub fn run_point(
    base: &Model,
    axes: &[Axis],
    point: &[f64],
    options: &SolverOptions,
) -> Result<Summary, RunError> {
    run_filtered_point(base, axes, point, options, &[])
}

/// [`run_point`] with the channels CFC-filtered as `filters` say before the criteria.
pub fn run_filtered_point(
    base: &Model,
    axes: &[Axis],
    point: &[f64],
    options: &SolverOptions,
    filters: &[ChannelFilter],
) -> Result<Summary, RunError> {
    let prepared = Prepared::new(model_at(base, axes, point)?, true)?;
    // a row needs the peaks and criteria: the columns the criteria read, the others' peaks
    let kept = crate::criteria::catalogue::channels_read(&prepared.model)?;
    let simulation = simulate::simulate_kept(&prepared, options, filters, &kept)?;
    crate::criteria::summarize(&prepared.model, &simulation)
}

/// One simulation of each of `models`, in order, run in parallel (each run is independent,
/// so the results are those of running them one by one); the first failure in order is the
/// error.
pub fn simulate_each(
    models: &[Model],
    options: &SolverOptions,
) -> Result<Vec<simulate::Simulation>, RunError> {
    let runs: Vec<Result<simulate::Simulation, RunError>> = models
        .par_iter()
        .map(|model| simulate::simulate(&Prepared::new(model.clone(), true)?, options))
        .collect();
    runs.into_iter().collect()
}

/// The model a sweep ran, as `sweep.json` records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelId {
    /// The model's name.
    pub name: String,
    /// FNV-1a 64 hash of the model written as YAML in SI: shards of one sweep must have run
    /// the very same model.
    pub fingerprint: String,
}

impl ModelId {
    /// The identity of `model`.
    pub fn of(model: &Model) -> ModelId {
        ModelId {
            name: model.name.clone(),
            fingerprint: fnv1a64(model.to_yaml().bytes()),
        }
    }
}

/// The FNV-1a 64 hash of `bytes`, written `fnv1a64:` and 16 hex digits.
fn fnv1a64(bytes: impl IntoIterator<Item = u8>) -> String {
    let mut hash = Fnv1a64::default();
    hash.update(bytes);
    hash.text()
}

/// An FNV-1a 64 hash fed piece by piece, for bytes that come a row at a time.
#[derive(Clone, Copy, Debug)]
struct Fnv1a64(u64);

impl Default for Fnv1a64 {
    fn default() -> Fnv1a64 {
        Fnv1a64(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a64 {
    fn update(&mut self, bytes: impl IntoIterator<Item = u8>) {
        for byte in bytes {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The hash written `fnv1a64:` and 16 hex digits.
    fn text(self) -> String {
        format!("fnv1a64:{:016x}", self.0)
    }
}

/// The solver settings a sweep ran with.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverId {
    /// Method name.
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
}

/// What makes two shards parts of one sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Definition {
    /// The whiplash version that ran it.
    pub whiplash: String,
    /// The model.
    pub model: ModelId,
    /// The solver settings.
    pub solver: SolverId,
    /// The axes, in grid order.
    pub vary: Vec<Axis>,
    /// Runs in the full grid.
    pub runs: usize,
    /// The table's columns.
    pub columns: Vec<String>,
    /// The CFC filters of every run, as given (`all=60`); absent when none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cfc: Vec<String>,
    /// For an explicit list of points ([`Grid::from_points`]), what made them; absent for a
    /// Cartesian grid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub design: Option<Design>,
}

/// `sweep.json`: the grid definition and what this directory holds of it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepFile {
    /// The grid definition.
    #[serde(flatten)]
    pub definition: Definition,
    /// The model as named on the command line (a compiled name or a file).
    pub model_source: String,
    /// The table's format.
    pub format: Format,
    /// The shard this directory holds; null for the whole grid.
    pub shard: Option<Shard>,
    /// Runs in this directory's table.
    pub table_runs: usize,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed.
    pub errors: usize,
}

/// A sweep ready to run.
pub struct Sweep {
    /// The base model.
    pub base: Model,
    /// The model as named on the command line.
    pub model_source: String,
    /// The grid.
    pub grid: Grid,
    /// The columns.
    pub columns: Columns,
    /// Solver settings of every run.
    pub solver: SolverOptions,
    /// CFC filters applied to the channels of every run before its criteria.
    pub filters: Vec<ChannelFilter>,
}

/// How to run a sweep.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunSettings {
    /// The table format.
    pub format: Format,
    /// The part of the grid to run; `None` for all of it.
    pub shard: Option<Shard>,
    /// Draw a progress bar with ETA on stderr.
    pub progress: bool,
}

/// What a finished sweep did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Report {
    /// Runs in this sweep's table.
    pub runs: usize,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed.
    pub errors: usize,
    /// The table file.
    pub table: PathBuf,
    /// The grid definition file.
    pub json: PathBuf,
}

impl Sweep {
    /// A sweep of `base` over the `--vary` specifications `vary`, in order.
    pub fn new(
        base: Model,
        model_source: &str,
        vary: &[String],
        solver: SolverOptions,
    ) -> Result<Sweep, SweepError> {
        let axes = vary
            .iter()
            .map(|v| Axis::parse(v, &base))
            .collect::<Result<Vec<_>, _>>()?;
        Sweep::of_grid(base, model_source, Grid::new(axes)?, solver)
    }

    /// A sweep of `base` over `grid`, a Cartesian product or an explicit list of points
    /// ([`Grid::from_points`]).
    pub fn of_grid(
        base: Model,
        model_source: &str,
        grid: Grid,
        solver: SolverOptions,
    ) -> Result<Sweep, SweepError> {
        if base.anatomy().is_none() {
            // refused before any run: every row would be its peaks beside empty criteria
            // columns, which read as criteria that did not occur
            return Err(RunError::NoHead {
                model: base.name.clone(),
                needs: "a sweep's criteria columns need",
            }
            .into());
        }
        let columns = Columns::new(&base, &grid)?;
        Ok(Sweep {
            base,
            model_source: model_source.to_string(),
            grid,
            columns,
            solver,
            filters: Vec::new(),
        })
    }

    /// The sweep with every run's channels CFC-filtered as `filters` say; an error now for a
    /// filter that names no channel of the model.
    pub fn with_filters(mut self, filters: Vec<ChannelFilter>) -> Result<Sweep, SweepError> {
        let prepared = Prepared::new(self.base.clone(), true)?;
        simulate::filter_classes(&prepared.dynamics.layout().channels, &filters)?;
        self.filters = filters;
        Ok(self)
    }

    /// The grid definition shards must share.
    pub fn definition(&self) -> Definition {
        Definition {
            whiplash: env!("CARGO_PKG_VERSION").to_string(),
            model: ModelId::of(&self.base),
            solver: SolverId {
                method: self.solver.method.to_string(),
                rtol: self.solver.rtol,
                atol: self.solver.atol,
            },
            vary: self.grid.axes.clone(),
            runs: self.grid.len(),
            columns: self.columns.names(),
            cfc: self.filters.iter().map(ToString::to_string).collect(),
            design: self.grid.design().cloned(),
        }
    }

    /// Run the row of grid index `run`; a failure or a panic becomes an error row.
    pub fn row(&self, run: usize) -> Row {
        let point = self.grid.point(run);
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            run_filtered_point(
                &self.base,
                &self.grid.axes,
                &point,
                &self.solver,
                &self.filters,
            )
        }));
        let outcome = match outcome {
            Ok(Ok(summary)) => Ok(summary),
            Ok(Err(error)) => Err(crate::error::chain(&error)),
            Err(panic) => Err(format!(
                "the run panicked: {}",
                panic
                    .downcast_ref::<&str>()
                    .map(|s| s.to_string())
                    .or_else(|| panic.downcast_ref::<String>().cloned())
                    .unwrap_or_default()
            )),
        };
        Row::new(&self.columns, run, point, outcome)
    }

    /// Run the sweep (or its shard) on every core and write `DIR/sweep.csv` (or
    /// `sweep.parquet`) and `DIR/sweep.json`. Nothing is left under those names if it fails.
    pub fn run(&self, dir: &Path, settings: RunSettings) -> Result<Report, SweepError> {
        crate::base::create_folder(dir).map_err(io_error(dir))?;
        let shard = settings.shard.unwrap_or(Shard::ALL);
        let count = shard.count(self.grid.len());
        let table = dir.join(settings.format.file_name());
        let json = dir.join(JSON_FILE);
        let mut staged = Staged::new();
        let file = staged.create(&table).map_err(io_error(&table))?;
        let mut writer = TableWriter::new(settings.format, file, &table, &self.columns)?;
        let (ok, errors) =
            self.for_each_row(settings.shard, settings.progress, |row| writer.write(row))?;
        writer.finish()?;
        let file = SweepFile {
            definition: self.definition(),
            model_source: self.model_source.clone(),
            format: settings.format,
            shard: settings.shard,
            table_runs: count,
            ok,
            errors,
        };
        staged
            .write(&json, &sweep_json(&file))
            .map_err(io_error(&json))?;
        staged.commit().map_err(io_error(dir))?;
        Ok(Report {
            runs: count,
            ok,
            errors,
            table,
            json,
        })
    }

    /// Run the sweep (or its shard) on the rayon pool and hand each row to `each` in run
    /// order; returns (ok, errors), or the first error of `each`, which stops the sweep.
    ///
    /// The runs go in chunks of [`CHUNK`]: each chunk runs in parallel and is handed over in
    /// order before the next starts, so at most one chunk of rows is held. A chunk waits for
    /// its slowest run; at about a millisecond a run and a thousand runs a chunk that idles
    /// a core for well under one per cent of the sweep. [`Sweep::run`] writes the rows to the
    /// table; the Python package collects them into a data frame.
    pub fn for_each_row<E>(
        &self,
        shard: Option<Shard>,
        progress: bool,
        mut each: impl FnMut(&Row) -> Result<(), E>,
    ) -> Result<(usize, usize), E> {
        let shard = shard.unwrap_or(Shard::ALL);
        let count = shard.count(self.grid.len());
        let bar = if progress {
            let bar = indicatif::ProgressBar::new(count as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs, {elapsed} elapsed, eta {eta}",
            ) {
                bar.set_style(style);
            }
            bar
        } else {
            indicatif::ProgressBar::hidden()
        };
        let mut counts = (0, 0);
        for start in (0..count).step_by(CHUNK) {
            let rows: Vec<Row> = (start..count.min(start + CHUNK))
                .into_par_iter()
                .map(|j| self.row(shard.index(j)))
                .collect();
            for row in &rows {
                if row.error.is_some() {
                    counts.1 += 1;
                } else {
                    counts.0 += 1;
                }
                each(row)?;
            }
            bar.inc(rows.len() as u64);
        }
        bar.finish_and_clear();
        Ok(counts)
    }
}

/// `sweep.json`'s text.
fn sweep_json(file: &SweepFile) -> Vec<u8> {
    let mut text = serde_json::to_string_pretty(file).unwrap_or_default();
    text.push('\n');
    text.into_bytes()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::registry;

    /// A sweep's row, from a run that keeps only the columns the criteria read, is the row a
    /// full run gives, to the bit: for two models (the five-segment one has another vertebral
    /// level for the S-shape), unfiltered, with a channel the criteria do not read filtered,
    /// and with every channel filtered.
    #[test]
    fn a_sweep_row_is_the_row_of_a_full_run() {
        let options = SolverOptions::default();
        let bits = |row: &Row| {
            row.numbers
                .iter()
                .map(|v| v.map(f64::to_bits))
                .collect::<Vec<_>>()
        };
        for name in ["four-segment", "five-segment"] {
            let model = crate::equations::compiled_model(registry::find(name).unwrap()).unwrap();
            let prepared = Prepared::new(model.clone(), true).unwrap();
            let channels = &prepared.dynamics.layout().channels;
            let published = || channels.iter().filter(|c| !c.auxiliary);
            let columns = Columns {
                axes: Vec::new(),
                axis_units: Vec::new(),
                channels: published().map(|c| c.name.clone()).collect(),
                channel_units: published().map(|c| c.unit.clone()).collect(),
            };
            let kept = crate::criteria::catalogue::channels_read(&model).unwrap();
            // the run keeps few columns: the rest are peaks only
            let sparse = simulate::simulate_kept(&prepared, &options, &[], &kept).unwrap();
            let dropped = sparse.columns.iter().filter(|c| c.is_empty()).count();
            assert!(dropped > channels.len() / 2, "{name}: {dropped} dropped");
            for filters in [&[][..], &["axial_t4_t5=180"][..], &["all=60"][..]] {
                let filters: Vec<ChannelFilter> =
                    filters.iter().map(|f| f.parse().unwrap()).collect();
                let full = simulate::simulate_filtered(&prepared, &options, &filters).unwrap();
                assert!(full.columns.iter().all(|c| c.len() == full.t.len()));
                let whole = crate::criteria::summarize(&model, &full).unwrap();
                let from_full = Row::new(&columns, 0, Vec::new(), Ok(whole));
                let swept = run_filtered_point(&model, &[], &[], &options, &filters).unwrap();
                let row = Row::new(&columns, 0, Vec::new(), Ok(swept));
                assert_eq!(bits(&row), bits(&from_full), "{name} {filters:?}");
                assert_eq!(row.error, None);
                assert_eq!(
                    (row.steps, row.rhs_evals),
                    (from_full.steps, from_full.rhs_evals)
                );
            }
        }
    }
}
