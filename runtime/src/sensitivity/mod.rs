//! Variance-based global sensitivity of the injury outputs (`whiplash sensitivity --global`).
//!
//! Each parameter is uniform on a range `LO:HI`. A Saltelli design ([`sobol::Design`]) of N
//! base samples over d parameters is N·(d + 2) points, run as an explicit list of points
//! through the sweep engine ([`Grid::from_source`], [`Sweep`]), each made when its run
//! starts, so they run in parallel chunks, stream to `sweep.csv` and shard like any sweep
//! and a shard never holds the whole design; `sweep.json` records the design.
//! The indices are computed from the complete table ([`analyse`]): the first-order index by
//! Saltelli et al. (2010) and the total-effect index by Jansen (1999), each with a bootstrap
//! percentile interval ([`sobol::indices`]), written to `sobol.csv` and one bar chart per
//! output ([`write()`]).

mod chart;
mod error;
pub mod local;
pub mod sobol;

use crate::base::Staged;
use crate::criteria::CATALOGUE;
use crate::equations::roles::{ChannelRef, Role, Roles};
use crate::scenario::Quantity;
use crate::solve::SolverOptions;
use crate::study::{self, Axis, Grid, Sweep};
pub use error::SensitivityError;
use sobol::{Bootstrap, Design, Index, Outputs};
use std::path::{Path, PathBuf};
use whiplash_spec::{Dimension, Model, parse_quantity_with_unit};

/// The scheme `sweep.json` names for a Saltelli design on the Sobol sequence.
pub const SCHEME: &str = "saltelli-sobol";

/// The indices file of a global sensitivity study.
pub const SOBOL_FILE: &str = "sobol.csv";

/// The header of `sobol.csv`.
pub const SOBOL_COLUMNS: [&str; 9] = [
    "output",
    "parameter",
    "first_order",
    "first_order_low",
    "first_order_high",
    "total",
    "total_low",
    "total_high",
    "unavailable",
];

/// The channels studied, by anatomical role; each gives its `_max` and `_min` peaks.
const CHANNELS: [ChannelRef; 4] = [
    ChannelRef::Pivot("moment", Role::HeadPivot),
    ChannelRef::Pivot("moment", Role::LowerNeckPivot),
    ChannelRef::Pivot("shear", Role::MidNeckPivot),
    ChannelRef::Head("head_ang_acc"),
];

/// The outputs studied, as `sweep.csv` column names (without units): the catalogue's studied
/// criteria (`nic_max`, `nkm_max`), then the `_max` and `_min` peaks of the OC and C7-T1
/// moments, the C5-C6 shear and the head angular acceleration, named through `model`'s roles
/// (a role the model lacks is left out), or through the default model's when `model` is
/// `None`.
pub fn outputs(model: Option<&Model>) -> Vec<String> {
    let default;
    let model = match model {
        Some(model) => Some(model),
        None => {
            default = crate::equations::registry::find(crate::equations::registry::DEFAULT_MODEL)
                .and_then(|m| crate::equations::compiled_model(m).ok());
            default.as_ref()
        }
    };
    let channels: Vec<String> = model.map_or_else(Vec::new, |model| {
        let roles = Roles::of(model);
        CHANNELS
            .iter()
            .filter_map(|&c| roles.channel(c).ok())
            .collect()
    });
    let peaks = channels
        .iter()
        .flat_map(|c| [format!("{c}_max"), format!("{c}_min")]);
    CATALOGUE
        .iter()
        .filter(|e| e.studied)
        .map(|e| e.output().replace('.', "_"))
        .chain(peaks)
        .collect()
}

/// Parse `NAME=LO:HI` against the model it will vary: NAME as `--vary` takes it (not the
/// `head_restraint` switch nor a flag parameter such as `head_restraint.enabled`), LO and HI with units (`2cm:12cm`), or one unit written once
/// after HI (`60:100 N*m/rad`), LO < HI. The axis's values are `[LO, HI]` in SI.
pub fn parse_range(text: &str, model: &Model) -> Result<Axis, SensitivityError> {
    let error = |reason: String| SensitivityError::Range {
        spec: text.to_string(),
        reason,
    };
    let (name, spec) = text
        .split_once('=')
        .ok_or_else(|| error("expected NAME=LO:HI".into()))?;
    let (name, spec) = (name.trim(), spec.trim());
    let (target, dimension) = Quantity::parse(name, model).map_err(|e| error(e.to_string()))?;
    let flag = match &target {
        Quantity::HeadRestraint => true,
        Quantity::Parameter(path) => model.parameters().iter().any(|p| p.path == *path && p.flag),
        _ => false,
    };
    if flag {
        return Err(error(format!(
            "`{name}` is on or off (1 or 0): it has no range"
        )));
    }
    let (lo, hi) = spec
        .split_once(':')
        .filter(|(_, hi)| !hi.contains(':'))
        .ok_or_else(|| error("a range is LO:HI".into()))?;
    let (lo, hi) = (lo.trim(), hi.trim());
    let (lo_value, hi_value) = parse_ends(lo, hi, dimension).map_err(error)?;
    // both ends are finite: the parser rejects any other
    if lo_value >= hi_value {
        return Err(error(format!("{lo} must be below {hi}")));
    }
    Ok(Axis {
        name: name.to_string(),
        spec: spec.to_string(),
        target,
        unit: dimension.si_unit(),
        values: vec![lo_value, hi_value],
    })
}

/// The SI values of the ends `lo` and `hi`, `lo` taking `hi`'s unit when it has none.
fn parse_ends(lo: &str, hi: &str, dimension: Dimension) -> Result<(f64, f64), String> {
    let quantity =
        |text: &str| parse_quantity_with_unit(text, dimension).map_err(|e| e.to_string());
    let hi_value = quantity(hi)?;
    let lo_value = match (quantity(lo), lo.parse::<f64>()) {
        (Ok(value), _) => value,
        (Err(_), Ok(_)) => quantity(&format!("{lo} {}", unit_of(hi)))?,
        (Err(e), Err(_)) => return Err(e),
    };
    Ok((lo_value, hi_value))
}

/// The unit text after the number of a quantity (`N*m/rad` of `100 N*m/rad`).
fn unit_of(text: &str) -> &str {
    fn digits(s: &str) -> &str {
        s.trim_start_matches(|c: char| c.is_ascii_digit() || c == '.')
    }
    let rest = digits(text.trim_start_matches(['+', '-']));
    let exponent = rest
        .strip_prefix(['e', 'E'])
        .map(|r| r.trim_start_matches(['+', '-']))
        .filter(|r| r.starts_with(|c: char| c.is_ascii_digit()));
    exponent.map_or(rest, digits).trim()
}

/// A global sensitivity study ready to run: its design and the sweep of its points.
pub struct Study {
    /// The design.
    pub design: Design,
    /// The sweep over the design's N·(d + 2) points.
    pub sweep: Sweep,
}

impl Study {
    /// A study of `base` over the ranges `vary` (each `NAME=LO:HI`, see [`parse_range`])
    /// with `samples` base samples.
    pub fn new(
        base: Model,
        model_source: &str,
        vary: &[String],
        samples: usize,
        solver: SolverOptions,
    ) -> Result<Study, SensitivityError> {
        let axes = vary
            .iter()
            .map(|v| parse_range(v, &base))
            .collect::<Result<Vec<_>, _>>()?;
        let (design, grid) = design_grid(axes, samples)?;
        let sweep = Sweep::of_grid(base, model_source, grid, solver)?;
        Ok(Study { design, sweep })
    }
}

/// The design of `samples` base samples over `axes` (values `[LO, HI]`) and its points.
fn design_grid(axes: Vec<Axis>, samples: usize) -> Result<(Design, Grid), SensitivityError> {
    let design = Design::new(axes.len(), samples)?;
    let ranges: Vec<(f64, f64)> = axes
        .iter()
        .map(|a| match a.values[..] {
            [lo, hi] => Ok((lo, hi)),
            _ => Err(SensitivityError::Design(format!(
                "`{}` is not a range LO:HI",
                a.name
            ))),
        })
        .collect::<Result<_, _>>()?;
    let points = std::sync::Arc::new(sobol::DesignPoints::new(design, ranges));
    let grid = Grid::from_source(axes, SCHEME, samples, points)?;
    Ok((design, grid))
}

impl study::PointSource for sobol::DesignPoints {
    fn len(&self) -> usize {
        self.design().runs()
    }

    fn point(&self, index: usize) -> Vec<f64> {
        sobol::DesignPoints::point(self, index)
    }
}

/// The indices of one output.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputIndices {
    /// The output, as its `sweep.csv` column (`nic_max`).
    pub output: String,
    /// The parameters, in design order.
    pub parameters: Vec<String>,
    /// One index per parameter, or why there are none.
    pub indices: Result<Vec<Index>, String>,
}

/// The indices of every output of `outputs(model)` from the complete table of a design in
/// `dir` (`sweep.json` and `sweep.csv`, run or merged). A failed run, or a run without a
/// value, makes an output's indices unavailable, with the reason; a `bootstrap` out of its
/// limits ([`Bootstrap::check`]) is an error.
pub fn analyse(
    dir: &Path,
    model: Option<&Model>,
    bootstrap: &Bootstrap,
) -> Result<Vec<OutputIndices>, SensitivityError> {
    bootstrap.check()?;
    let json = dir.join(study::JSON_FILE);
    let table_error = |path: &Path, reason: String| SensitivityError::Table {
        path: path.to_path_buf(),
        reason,
    };
    let file = study::read_sweep_file(dir)?;
    let definition = &file.definition;
    let Some(recorded) = definition.design.as_ref().filter(|d| d.scheme == SCHEME) else {
        return Err(table_error(
            &json,
            format!("not a global sensitivity design ({SCHEME})"),
        ));
    };
    if let Some(shard) = file.shard {
        return Err(table_error(
            &json,
            format!("holds shard {shard} only: merge the shards first (whiplash sweep merge)"),
        ));
    }
    let (design, grid) = design_grid(definition.vary.clone(), recorded.samples)
        .map_err(|e| table_error(&json, e.to_string()))?;
    if grid.design() != Some(recorded) || design.runs() != definition.runs {
        return Err(table_error(
            &json,
            "the recorded design does not match its ranges and samples".into(),
        ));
    }
    let table = dir.join(study::CSV_FILE);
    let columns = read_table(&table, &design, &outputs(model))?;
    let parameters: Vec<String> = definition.vary.iter().map(|a| a.name.clone()).collect();
    Ok(columns
        .into_iter()
        .map(|(output, values)| {
            let indices = values.and_then(|values| {
                sobol::indices(&Outputs::from_runs(&design, &values), bootstrap)
                    .map_err(|e| e.to_string())
            });
            OutputIndices {
                output,
                parameters: parameters.clone(),
                indices,
            }
        })
        .collect())
}

/// Each output's values in run order from `table`, or why it has none.
type Columns = Vec<(String, Result<Vec<f64>, String>)>;

/// Read `outputs` from the design's table: every run once, in run order.
fn read_table(
    table: &Path,
    design: &Design,
    outputs: &[String],
) -> Result<Columns, SensitivityError> {
    let error = |reason: String| SensitivityError::Table {
        path: table.to_path_buf(),
        reason,
    };
    let mut reader = csv::Reader::from_path(table).map_err(|e| error(e.to_string()))?;
    let header = reader.headers().map_err(|e| error(e.to_string()))?.clone();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name || h.strip_prefix(name).is_some_and(|r| r.starts_with(" [")))
    };
    let status = column("status").ok_or_else(|| error("no status column".into()))?;
    let message = column("error").ok_or_else(|| error("no error column".into()))?;
    let found: Vec<Option<usize>> = outputs.iter().map(|o| column(o)).collect();
    // grown as rows come, not sized by the runs `sweep.json` claims
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); outputs.len()];
    let mut missing: Vec<Option<usize>> = vec![None; outputs.len()];
    let mut failed: Vec<usize> = Vec::new();
    let mut first_error = String::new();
    for (run, record) in reader.records().enumerate() {
        let record = record.map_err(|e| error(e.to_string()))?;
        if record.get(0) != Some(run.to_string().as_str()) {
            return Err(error(format!(
                "row {} is not run {run}: a design's table holds every run in order",
                run + 1
            )));
        }
        if record.get(status) == Some("error") {
            if failed.is_empty() {
                first_error = record.get(message).unwrap_or_default().to_string();
            }
            failed.push(run);
        }
        for (k, column) in found.iter().enumerate() {
            let value = column
                .and_then(|c| record.get(c))
                .and_then(|f| f.parse::<f64>().ok())
                .filter(|v| v.is_finite());
            match value {
                Some(v) => values[k].push(v),
                None => {
                    missing[k].get_or_insert(run);
                    values[k].push(f64::NAN);
                }
            }
        }
    }
    let runs = values.first().map_or(0, Vec::len);
    if runs != design.runs() {
        return Err(error(format!(
            "{runs} runs of a design of {}: a design's table holds every run",
            design.runs()
        )));
    }
    Ok(outputs
        .iter()
        .zip(found)
        .zip(values.into_iter().zip(missing))
        .map(|((output, column), (values, missing))| {
            let result = if column.is_none() {
                Err("the table has no such column".to_string())
            } else if !failed.is_empty() {
                Err(format!(
                    "{} of {runs} runs failed (first run {}: {first_error}); the indices need every run",
                    failed.len(),
                    failed[0]
                ))
            } else if let Some(run) = missing {
                Err(format!("run {run} has no finite value"))
            } else {
                Ok(values)
            };
            (output.clone(), result)
        })
        .collect())
}

/// `sobol.csv`'s text: one row per output and parameter, units-free numbers as `sweep.csv`
/// writes them; an unavailable output has one row per parameter with empty numbers and the
/// reason in `unavailable`.
pub fn sobol_csv(results: &[OutputIndices]) -> Vec<u8> {
    let mut out = csv::Writer::from_writer(Vec::new());
    let mut rows = vec![SOBOL_COLUMNS.map(String::from).to_vec()];
    for result in results {
        for (i, parameter) in result.parameters.iter().enumerate() {
            let mut row = vec![result.output.clone(), parameter.clone()];
            match &result.indices {
                Ok(indices) => {
                    let x = &indices[i];
                    row.extend(
                        [
                            x.first_order,
                            x.first_order_ci.0,
                            x.first_order_ci.1,
                            x.total,
                            x.total_ci.0,
                            x.total_ci.1,
                        ]
                        .map(crate::base::number),
                    );
                    row.push(String::new());
                }
                Err(reason) => {
                    row.extend(std::iter::repeat_n(String::new(), 6));
                    row.push(reason.clone());
                }
            }
            rows.push(row);
        }
    }
    for row in rows {
        // writing to memory cannot fail
        let _ = out.write_record(row);
    }
    out.into_inner().unwrap_or_default()
}

/// The chart file of `output`: `sobol_<output>.svg`.
pub fn chart_file(output: &str) -> String {
    format!("sobol_{output}.svg")
}

/// Write `dir/sobol.csv` and one bar chart `dir/sobol_<output>.svg` per output with
/// indices, all renamed into place only when every one is complete. Returns the paths.
pub fn write(dir: &Path, results: &[OutputIndices]) -> Result<Vec<PathBuf>, SensitivityError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SensitivityError::Io { path, source }
    };
    let mut staged = Staged::new();
    let csv = dir.join(SOBOL_FILE);
    staged.write(&csv, &sobol_csv(results)).map_err(io(&csv))?;
    for result in results {
        if let Ok(indices) = &result.indices {
            let svg = chart::bars(&result.output, &result.parameters, indices)?;
            let path = dir.join(chart_file(&result.output));
            staged.write(&path, svg.as_bytes()).map_err(io(&path))?;
        }
    }
    staged.commit().map_err(io(dir))
}

/// The indices as a table for the terminal: one line per output and parameter.
pub fn table(results: &[OutputIndices]) -> String {
    let mut text = format!(
        "{:<22} {:<34} {:>24} {:>24}\n",
        "output", "parameter", "first order [95% CI]", "total [95% CI]"
    );
    let width = |x: f64, (lo, hi): (f64, f64)| format!("{x:.3} [{lo:.3}, {hi:.3}]");
    for result in results {
        match &result.indices {
            Ok(indices) => {
                for (parameter, x) in result.parameters.iter().zip(indices) {
                    text.push_str(&format!(
                        "{:<22} {:<34} {:>24} {:>24}\n",
                        result.output,
                        parameter,
                        width(x.first_order, x.first_order_ci),
                        width(x.total, x.total_ci)
                    ));
                }
            }
            Err(reason) => {
                text.push_str(&format!("{:<22} unavailable: {reason}\n", result.output));
            }
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::compiled_model;
    use crate::equations::registry::{DEFAULT_MODEL, find};

    fn default_model() -> Model {
        compiled_model(find(DEFAULT_MODEL).unwrap()).unwrap()
    }

    #[test]
    fn ranges_parse_with_units() {
        let model = default_model();
        let axis = parse_range("head_restraint.backset=2cm:12cm", &model).unwrap();
        assert_eq!(axis.values, vec![0.02, 0.12]);
        assert_eq!(axis.unit, "m");
        let axis = parse_range("pivots.oc.spring.extension=60:100 N*m/rad", &model).unwrap();
        assert_eq!(axis.values, vec![60.0, 100.0]);
        let axis = parse_range("delta_v=1e1km/h:2e1 km/h", &model).unwrap();
        assert!((axis.values[1] - 20.0 / 3.6).abs() < 1e-12);
        for bad in [
            "backset=12cm:2cm",
            "backset=2cm",
            "backset=2cm:4cm:1cm",
            "backset=2:4",
            "head_restraint=0:1",
            "head_restraint.enabled=0:1",
            "nothing=1:2",
        ] {
            assert!(parse_range(bad, &model).is_err(), "{bad}");
        }
        assert_eq!(unit_of("100 N*m/rad"), "N*m/rad");
        assert_eq!(unit_of("-1.5e-3m"), "m");
        assert_eq!(unit_of("2em"), "em");
    }

    #[test]
    fn the_design_made_on_demand_is_the_list_of_its_points() {
        let model = default_model();
        let axes = vec![
            parse_range("head_restraint.backset=2cm:12cm", &model).unwrap(),
            parse_range("scenario.awareness=1:1.2", &model).unwrap(),
        ];
        let (design, grid) = design_grid(axes.clone(), 8).unwrap();
        let points = design.points(&[(0.02, 0.12), (1.0, 1.2)]);
        let listed = Grid::from_points(axes, SCHEME, 8, points.clone()).unwrap();
        assert_eq!(grid, listed, "the same design and fingerprint");
        assert_eq!(grid.len(), 32);
        for (run, point) in points.iter().enumerate() {
            assert_eq!(&grid.point(run), point, "run {run}");
        }
    }

    #[test]
    fn outputs_follow_the_roles() {
        let model = default_model();
        assert_eq!(outputs(Some(&model)), outputs(None));
        assert_eq!(outputs(None).len(), 10);
        assert!(outputs(None).contains(&"shear_c5_c6_min".to_string()));
    }

    #[test]
    fn unavailable_outputs_are_said() {
        let results = vec![OutputIndices {
            output: "nic_max".into(),
            parameters: vec!["backset".into()],
            indices: Err("1 of 4 runs failed".into()),
        }];
        let text = String::from_utf8(sobol_csv(&results)).unwrap();
        assert_eq!(
            text,
            "output,parameter,first_order,first_order_low,first_order_high,total,total_low,total_high,unavailable\n\
             nic_max,backset,,,,,,,1 of 4 runs failed\n"
        );
    }
}
