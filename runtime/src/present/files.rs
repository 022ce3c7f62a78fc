//! Result files: `channels.csv` and `summary.json` of a run, `compare.json` and `fit.json` with
//! their overlays, each set written all or none through [`Staged`]; and the summary table of
//! the terminal.

use super::overlay::overlay_svg;
use crate::base::{Staged, with_unit};
use crate::compare::CompareError;
use crate::compare::Comparison;
use crate::criteria::{CATALOGUE, PEAKS, Summary, Threshold};
use crate::equations::ChannelInfo;
use crate::fit::FitError;
use crate::fit::FitResult;
use crate::simulate::Simulation;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The readable summary: scenario, channel peaks with times and units (from `channels`),
/// criteria beside thresholds.
pub fn summary_table(summary: &Summary, channels: &[ChannelInfo]) -> String {
    let mut out = String::new();
    let s = &summary.scenario;
    let _ = writeln!(out, "model {}", summary.model);
    let mut scenario = Vec::new();
    if let (Some(dv), Some(t)) = (s.pulse.delta_v, s.pulse.duration) {
        scenario.push(format!(
            "half-sine pulse {:.4} km/h over {:.4} ms",
            dv * 3.6,
            t * 1e3
        ));
    }
    match (s.head_restraint, s.backset) {
        (true, Some(b)) => scenario.push(format!("head restraint at {:.4} cm backset", b * 100.0)),
        _ => scenario.push("no head restraint".to_string()),
    }
    scenario.push(format!("awareness {}", s.awareness));
    let _ = writeln!(out, "scenario: {}", scenario.join(", "));
    // the peak statistics, a time in ms and a value in the channel's unit
    let _ = write!(out, "\n{:<24}", "channel");
    for p in &PEAKS {
        if p.time {
            let _ = write!(out, " {:>9}", format!("{} ms", p.key));
        } else {
            let _ = write!(out, " {:>12}", p.key);
        }
    }
    let _ = writeln!(out, "  unit");
    for (name, peak) in &summary.channels {
        let unit = channels
            .iter()
            .find(|c| c.name == *name)
            .map_or("", |c| c.unit.as_str());
        let _ = write!(out, "{name:<24}");
        for p in &PEAKS {
            let v = (p.value)(peak);
            if p.time {
                let _ = write!(out, " {:>9.1}", v * 1e3);
            } else {
                let _ = write!(out, " {v:>12.5}");
            }
        }
        let _ = writeln!(out, "  {unit}");
    }
    if let Some(omitted) = &summary.criteria_omitted {
        let _ = writeln!(out, "\ncriteria: none: {omitted}");
    } else {
        criteria_table(&mut out, summary);
    }
    let v = &summary.solver;
    let _ = writeln!(
        out,
        "\nsolver {} rtol {:e} atol {:e}: {} steps, {} rhs, {} jacobians",
        v.method, v.rtol, v.atol, v.steps, v.rhs_evals, v.jacobian_evals
    );
    out
}

/// The criteria and thresholds of the summary table.
fn criteria_table(out: &mut String, summary: &Summary) {
    let _ = writeln!(out, "\ncriteria");
    // the summary does not name the model's pivots: labels say "head pivot"
    let pivot = "head pivot";
    for entry in CATALOGUE {
        let numbers = summary
            .criteria
            .numbers(entry.key)
            .or_else(|| summary.measures.numbers(entry.key));
        let _ = writeln!(
            out,
            "  {:<28} {}",
            entry.title,
            entry.text(
                numbers,
                &|u| if u == "1" {
                    String::new()
                } else {
                    u.to_string()
                },
                pivot
            )
        );
    }
    let _ = writeln!(out, "\nthresholds");
    let width = summary
        .thresholds
        .iter()
        .map(|t| t.name.len())
        .max()
        .unwrap_or(0);
    for t in &summary.thresholds {
        let verdict = verdict(t);
        let unit = if t.unit == "1" { "" } else { t.unit };
        let scale = match t.higher_performance_limit {
            Some(full) => format!("{full} to {}", t.value),
            None => t.value.to_string(),
        };
        let _ = writeln!(
            out,
            "  {:<width$} {:>10.3} of {scale}{}{unit}: {verdict}",
            t.name,
            t.measured,
            if unit.is_empty() { "" } else { " " }
        );
    }
}

/// A threshold check in a word: `EXCEEDED` above the threshold, else `below`; on a sliding
/// scale, `between` above its higher performance limit.
pub fn verdict(t: &Threshold) -> &'static str {
    match t.higher_performance_limit {
        _ if t.exceeded => "EXCEEDED",
        Some(full) if t.measured > full => "between",
        _ => "below",
    }
}

/// `channels.csv`: `t [s]` then the published channels with their units, one row per
/// sample.
pub fn channels_csv(simulation: &Simulation) -> String {
    let published: Vec<usize> = (0..simulation.channels.len())
        .filter(|&i| !simulation.channels[i].auxiliary)
        .collect();
    let capacity = simulation.t.len() * published.len() * 12;
    let mut out = csv::Writer::from_writer(Vec::with_capacity(capacity));
    let header = std::iter::once("t [s]".to_string()).chain(published.iter().map(|&i| {
        let channel = &simulation.channels[i];
        with_unit(&channel.name, &channel.unit)
    }));
    // Writing to a Vec cannot fail; the results are ignored for that reason.
    let _ = out.write_record(header);
    let mut field = String::new();
    for (k, t) in simulation.t.iter().enumerate() {
        let values = std::iter::once(*t).chain(published.iter().map(|&i| simulation.columns[i][k]));
        for v in values {
            field.clear();
            let _ = write!(field, "{v}");
            let _ = out.write_field(&field);
        }
        let _ = out.write_record(None::<&[u8]>);
    }
    let bytes = out.into_inner().unwrap_or_default();
    String::from_utf8(bytes).unwrap_or_default()
}

/// `summary.json`: the summary as indented JSON with a final line break.
pub fn summary_json(summary: &Summary) -> std::io::Result<String> {
    Ok(serde_json::to_string_pretty(summary).map_err(std::io::Error::other)? + "\n")
}

/// Write `channels.csv` and `summary.json` into `dir` (created if missing), both renamed into
/// place only when both are complete, so a failure leaves no partial file.
pub fn write_results(
    dir: &Path,
    simulation: &Simulation,
    summary: &Summary,
) -> std::io::Result<()> {
    crate::base::create_folder(dir)?;
    let json = summary_json(summary)?;
    let mut staged = Staged::new();
    staged.write(
        &dir.join("channels.csv"),
        channels_csv(simulation).as_bytes(),
    )?;
    staged.write(&dir.join("summary.json"), json.as_bytes())?;
    staged.commit()?;
    Ok(())
}

/// Write `DIR/compare.json` and one overlay `DIR/compare_<channel>.svg` per channel, all
/// renamed into place only when every one is complete. Returns the paths.
pub fn write_comparison(dir: &Path, comparison: &Comparison) -> Result<Vec<PathBuf>, CompareError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| CompareError::Io { path, source }
    };
    crate::base::create_folder(dir).map_err(io(dir))?;
    let mut staged = Staged::new();
    let json_path = dir.join("compare.json");
    let json = serde_json::to_string_pretty(comparison).map_err(|e| CompareError::Io {
        path: json_path.clone(),
        source: std::io::Error::other(e),
    })? + "\n";
    staged
        .write(&json_path, json.as_bytes())
        .map_err(io(&json_path))?;
    for (name, compared) in &comparison.channels {
        let chart = format!("compare_{name}.svg");
        let svg = overlay_svg(name, compared).map_err(|e| CompareError::Draw {
            chart: chart.clone(),
            message: e.to_string(),
        })?;
        let path = dir.join(&chart);
        staged.write(&path, svg.as_bytes()).map_err(io(&path))?;
    }
    staged.commit().map_err(io(dir))
}

/// Write `DIR/fit.json`, `DIR/fitted.yaml` and `DIR/fit_<channel>_start.svg` and
/// `DIR/fit_<channel>_end.svg`, all or none (`base::Staged`); the fitted model is
/// re-read by the model checker first. Returns the files written.
pub fn write_fit(dir: &Path, result: &FitResult) -> Result<Vec<PathBuf>, FitError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| FitError::Io { path, source }
    };
    let yaml = result.model.to_yaml();
    whiplash_spec::parse(&yaml, "fitted.yaml").map_err(|e| FitError::Fitted(e.to_string()))?;
    let json = serde_json::to_string_pretty(result).map_err(|e| FitError::Io {
        path: dir.join("fit.json"),
        source: std::io::Error::other(e),
    })? + "\n";
    let mut svgs = Vec::new();
    for (when, comparison) in [
        ("start", &result.start_comparison),
        ("end", &result.end_comparison),
    ] {
        for (name, compared) in &comparison.channels {
            let svg = overlay_svg(name, compared).map_err(|e| FitError::Draw {
                chart: format!("fit_{name}_{when}.svg"),
                message: e.to_string(),
            })?;
            svgs.push((dir.join(format!("fit_{name}_{when}.svg")), svg));
        }
    }
    crate::base::create_folder(dir).map_err(io(dir))?;
    let mut staged = Staged::new();
    let json_path = dir.join("fit.json");
    staged
        .write(&json_path, json.as_bytes())
        .map_err(io(&json_path))?;
    let yaml_path = dir.join("fitted.yaml");
    staged
        .write(&yaml_path, yaml.as_bytes())
        .map_err(io(&yaml_path))?;
    for (path, svg) in &svgs {
        staged.write(path, svg.as_bytes()).map_err(io(path))?;
    }
    staged.commit().map_err(io(dir))
}
