//! The sweep's table: its columns, one row per run, and the writer of either format.

use super::parquet::ParquetTable;
use super::{CSV_FILE, Grid, PARQUET_FILE, SweepError, io_error};
use crate::base::{number, with_unit};
use crate::criteria::summary::Summary;
use crate::criteria::{CATALOGUE, Entry, PEAKS};
use crate::equations::Prepared;
use crate::error::RunError;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::str::FromStr;
use whiplash_spec::Model;

/// The criteria columns and their units, in table order: each criterion and measure of the
/// catalogue (`summary.json`'s `criteria`, S-shape and ramping), flattened to one column per
/// number.
pub fn criteria_columns() -> Vec<(String, &'static str)> {
    CATALOGUE.iter().flat_map(Entry::columns).collect()
}

/// The numbers of [`criteria_columns`] in a summary, `None` for a null.
fn criteria_values(s: &Summary) -> impl Iterator<Item = Option<f64>> + '_ {
    CATALOGUE.iter().flat_map(move |entry| {
        let numbers = s
            .criteria
            .numbers(entry.key)
            .or_else(|| s.measures.numbers(entry.key));
        let width = entry.fields.len().max(1);
        (0..width).map(move |i| numbers.and_then(|n| n.get(i).copied()))
    })
}

/// The columns of a sweep table.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    /// The varied names.
    pub axes: Vec<String>,
    /// The SI unit of each axis's values.
    pub axis_units: Vec<String>,
    /// The published channels whose peaks are columns.
    pub channels: Vec<String>,
    /// The unit of each channel.
    pub channel_units: Vec<String>,
}

impl Columns {
    /// The columns of a sweep of `base` over `grid`: the channels are the base model's
    /// published channels (a parameter change never adds or removes one).
    pub fn new(base: &Model, grid: &Grid) -> Result<Columns, RunError> {
        let prepared = Prepared::new(base.clone(), true)?;
        let published = || {
            prepared
                .dynamics
                .layout()
                .channels
                .iter()
                .filter(|c| !c.auxiliary)
        };
        Ok(Columns {
            axes: grid.axes.iter().map(|a| a.name.clone()).collect(),
            axis_units: grid.axes.iter().map(|a| a.unit.clone()).collect(),
            channels: published().map(|c| c.name.clone()).collect(),
            channel_units: published().map(|c| c.unit.clone()).collect(),
        })
    }

    /// Every column name, in table order, with the unit of each quantity in brackets
    /// (`delta_v [m/s]`, `moment_oc_max [N*m]`, `moment_oc_t_max [s]`).
    pub fn names(&self) -> Vec<String> {
        let mut names = vec!["run".to_string()];
        names.extend(
            self.axes
                .iter()
                .zip(&self.axis_units)
                .map(|(axis, unit)| with_unit(axis, unit)),
        );
        names.push("status".into());
        names.push("error".into());
        names.extend(
            criteria_columns()
                .iter()
                .map(|(c, unit)| with_unit(c, unit)),
        );
        for (channel, unit) in self.channels.iter().zip(&self.channel_units) {
            names.extend(
                PEAKS
                    .iter()
                    .map(|p| with_unit(&format!("{channel}_{}", p.key), p.unit(unit))),
            );
        }
        names.push("solver_steps".into());
        names.push("solver_rhs_evals".into());
        names
    }
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Run index in the full grid.
    pub run: usize,
    /// The varied values, SI.
    pub point: Vec<f64>,
    /// Why the run failed, if it did.
    pub error: Option<String>,
    /// The criteria values (as [`criteria_columns`]) then each channel's peaks (as
    /// [`PEAKS`]); `None` for a null or absent value.
    pub numbers: Vec<Option<f64>>,
    /// Solver steps.
    pub steps: Option<u64>,
    /// Right-hand side evaluations.
    pub rhs_evals: Option<u64>,
}

impl Row {
    /// The row of run `run` at `point`, from its outcome.
    pub fn new(
        columns: &Columns,
        run: usize,
        point: Vec<f64>,
        outcome: Result<Summary, String>,
    ) -> Row {
        let width = criteria_columns().len() + PEAKS.len() * columns.channels.len();
        match outcome {
            Ok(summary) => {
                let mut numbers = Vec::with_capacity(width);
                numbers.extend(criteria_values(&summary));
                for channel in &columns.channels {
                    let peak = summary.channels.get(channel);
                    numbers.extend(PEAKS.iter().map(|p| peak.map(|peak| (p.value)(peak))));
                }
                Row {
                    run,
                    point,
                    error: None,
                    numbers,
                    steps: Some(summary.solver.steps as u64),
                    rhs_evals: Some(summary.solver.rhs_evals as u64),
                }
            }
            Err(message) => Row {
                run,
                point,
                error: Some(message),
                numbers: vec![None; width],
                steps: None,
                rhs_evals: None,
            },
        }
    }

    /// `ok` or `error`.
    pub fn status(&self) -> &'static str {
        if self.error.is_some() { "error" } else { "ok" }
    }

    /// The row's CSV fields, in column order.
    pub fn csv_fields(&self) -> Vec<String> {
        let optional = |v: Option<String>| v.unwrap_or_default();
        let mut fields = Vec::with_capacity(self.point.len() + self.numbers.len() + 5);
        fields.push(self.run.to_string());
        fields.extend(self.point.iter().map(|&v| number(v)));
        fields.push(self.status().to_string());
        fields.push(optional(self.error.as_deref().map(one_line)));
        fields.extend(self.numbers.iter().map(|v| optional(v.map(number))));
        fields.extend([self.steps, self.rhs_evals].map(|v| optional(v.map(|v| v.to_string()))));
        fields
    }
}

/// An error message on one line (newlines become `; `), so every row of the table is one
/// line for `grep` and line-based tools.
fn one_line(text: &str) -> String {
    text.replace("\r\n", "; ").replace(['\n', '\r'], "; ")
}

/// The table's file format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// `sweep.csv`.
    #[default]
    Csv,
    /// `sweep.parquet`, Snappy-compressed, in row groups of 1024 rows.
    Parquet,
}

impl crate::base::Choice for Format {
    const WHAT: &'static str = "format";
    const CHOICES: &'static [crate::base::choice::Named<Format>] = &[
        crate::base::choice::Named {
            name: "csv",
            value: Format::Csv,
            help: "sweep.csv",
        },
        crate::base::choice::Named {
            name: "parquet",
            value: Format::Parquet,
            help: "sweep.parquet, Snappy-compressed, in row groups of 1024 rows",
        },
    ];
}

impl FromStr for Format {
    type Err = crate::base::choice::Unknown;

    fn from_str(s: &str) -> Result<Format, Self::Err> {
        <Format as crate::base::Choice>::parse(s)
    }
}

impl Format {
    /// The table's file name.
    pub fn file_name(self) -> &'static str {
        match self {
            Format::Csv => CSV_FILE,
            Format::Parquet => PARQUET_FILE,
        }
    }
}

/// A table being written, row by row.
pub(super) enum TableWriter {
    Csv {
        path: PathBuf,
        out: Box<csv::Writer<std::fs::File>>,
    },
    Parquet(Box<ParquetTable>),
}

impl TableWriter {
    /// A table of `columns` written to `file`, which will be renamed to `path` (named in
    /// errors).
    pub(super) fn new(
        format: Format,
        file: std::fs::File,
        path: &Path,
        columns: &Columns,
    ) -> Result<TableWriter, SweepError> {
        match format {
            Format::Csv => {
                let mut out = Box::new(csv::Writer::from_writer(file));
                out.write_record(columns.names())
                    .map_err(|e| csv_error(path, e))?;
                Ok(TableWriter::Csv {
                    path: path.to_path_buf(),
                    out,
                })
            }
            Format::Parquet => Ok(TableWriter::Parquet(Box::new(ParquetTable::new(
                path, file, columns,
            )?))),
        }
    }

    pub(super) fn write(&mut self, row: &Row) -> Result<(), SweepError> {
        match self {
            TableWriter::Csv { path, out } => out
                .write_record(row.csv_fields())
                .map_err(|e| csv_error(path, e)),
            TableWriter::Parquet(table) => table.push(row),
        }
    }

    pub(super) fn finish(self) -> Result<(), SweepError> {
        match self {
            TableWriter::Csv { path, mut out } => out.flush().map_err(io_error(&path)),
            TableWriter::Parquet(table) => table.finish(),
        }
    }
}

fn csv_error(path: &Path, error: csv::Error) -> SweepError {
    SweepError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(error),
    }
}
