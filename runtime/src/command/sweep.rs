//! `whiplash sweep` and `whiplash.sweep`: a grid of scenarios run in parallel, its table
//! written to `out` or its rows handed over in run order.

use super::error::{CommandError, Usage, Within};
use super::fields::{Axes, Filters, from_text};
use super::{in_pool, interpreter_note, pool_for, solver_options};
use crate::equations::registry;
use crate::solve::Method;
use crate::study::{Format, Row, RunSettings, Shard, Sweep};
use std::path::PathBuf;

super::scenario::request_type! {
    /// A sweep as asked for: the axes over a base scenario.
    #[derive(Clone, Debug, Default, PartialEq)]
    pub struct SweepRequest {
        /// The varied quantities in grid order, the last varying fastest.
        pub vary: Axes,
        /// The integration method of every run.
        #[serde(default, deserialize_with = "from_text")]
        pub solver: Option<Method>,
        /// The relative tolerance of every run.
        pub rtol: Option<f64>,
        /// The absolute tolerance of every run.
        pub atol: Option<f64>,
        /// CFC filters of every run's channels before its criteria.
        #[serde(default)]
        pub cfc: Filters,
        /// The table's format; CSV when absent.
        #[serde(default, deserialize_with = "from_text")]
        pub format: Option<Format>,
        /// Run only part K of N of the grid.
        #[serde(default, deserialize_with = "from_text")]
        pub shard: Option<Shard>,
        /// The directory to write the table and `sweep.json` into.
        pub out: Option<PathBuf>,
        /// The threads to run on; every core when absent.
        pub threads: Option<usize>,
        /// Draw a progress bar on stderr.
        #[serde(default)]
        pub progress: bool,
    }
}

/// A sweep set up: its grid checked, ready to run.
pub struct SweepSetup {
    /// The sweep.
    pub sweep: Sweep,
    /// What the command line prints as `note: …`.
    pub notes: Vec<String>,
    pool: Option<rayon::ThreadPool>,
    shard: Option<Shard>,
    progress: bool,
}

/// A sweep run and written.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOutcome {
    /// Runs in this table (the shard's).
    pub runs: usize,
    /// Runs in the whole grid.
    pub grid_runs: usize,
    /// Runs that succeeded.
    pub ok: usize,
    /// Runs that failed.
    pub errors: usize,
    /// The shard run, if not the whole grid.
    pub shard: Option<Shard>,
    /// The table file.
    pub table: PathBuf,
    /// `sweep.json`.
    pub json: PathBuf,
    /// The wall time of the runs (s).
    pub seconds: f64,
    /// What the command line prints as `note: …`.
    pub notes: Vec<String>,
}

/// The sweep of `request` set up: the base model loaded with its scenario, the axes parsed
/// against it, the filters checked.
pub fn setup(request: &SweepRequest) -> Result<SweepSetup, CommandError> {
    let loaded = request.scenario().load()?;
    let options = solver_options(request.solver, request.rtol, request.atol)?;
    let specs = request.vary.specs(&loaded.model);
    super::refuse_pulse_axes(&loaded.model, &specs)?;
    let sweep = Sweep::new(loaded.model, &loaded.source, &specs, options)?
        .with_filters(request.cfc.0.clone())?;
    let runs = request.shard.unwrap_or(Shard::ALL).count(sweep.grid.len());
    let (pool, capped) = pool_for(request.threads, runs)?;
    let mut notes = loaded.notes;
    notes.extend(capped);
    if registry::find(&sweep.base.name).is_none() {
        notes.push(interpreter_note(&sweep.base, loaded.file.as_deref(), ""));
    }
    Ok(SweepSetup {
        sweep,
        notes,
        pool,
        shard: request.shard,
        progress: request.progress,
    })
}

/// Run the sweep of `request` and write its table and `sweep.json` into `out`.
pub fn sweep(request: &SweepRequest) -> Result<SweepOutcome, CommandError> {
    let out = request.out.as_ref().ok_or(Usage::Missing { key: "out" })?;
    let setup = setup(request)?;
    let settings = RunSettings {
        format: request.format.unwrap_or_default(),
        shard: request.shard,
        progress: request.progress,
    };
    let started = std::time::Instant::now();
    let report = in_pool(&setup.pool, || setup.sweep.run(out, settings))
        .within(|| format!("running the sweep into {}", out.display()))?;
    Ok(SweepOutcome {
        runs: report.runs,
        grid_runs: setup.sweep.grid.len(),
        ok: report.ok,
        errors: report.errors,
        shard: request.shard,
        table: report.table,
        json: report.json,
        seconds: started.elapsed().as_secs_f64(),
        notes: setup.notes,
    })
}

impl SweepSetup {
    /// Run the sweep (or its shard) and hand each row to `each` in run order, as
    /// [`Sweep::for_each_row`]; (ok, errors), or the first error of `each`.
    pub fn rows<E: Send>(
        &self,
        each: impl FnMut(&Row) -> Result<(), E> + Send,
    ) -> Result<(usize, usize), E> {
        in_pool(&self.pool, || {
            self.sweep.for_each_row(self.shard, self.progress, each)
        })
    }
}

/// The sweep of `request` set up to hand its rows over rather than write them: `format`
/// needs `out`, which is [`sweep`]'s.
pub fn rows(request: &SweepRequest) -> Result<SweepSetup, CommandError> {
    if request.format.is_some() {
        return Err(Usage::Needs {
            key: "format",
            needed: "out",
        }
        .into());
    }
    setup(request)
}
