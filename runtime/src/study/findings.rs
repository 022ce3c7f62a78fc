//! The seed paper's findings (its Figures 2–11), checked against a model.
//!
//! Each finding is computed from simulations at the model's own default scenario, varying
//! one quantity at a time, and judged `yes`, `no` or `partly` with the numbers behind it.
//! The model is never tuned here: a finding it does not show is a result, reported as such.

use crate::criteria::Peak;
use crate::criteria::Summary;
use crate::equations::roles::{ChannelRef, Missing, Role, Roles};
use crate::error::RunError;
use crate::solve::SolverOptions;
use crate::study::{self, Axis, SweepError};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use whiplash_spec::Model;

/// Why the findings could not be computed.
#[derive(Debug, thiserror::Error)]
pub enum ValidateError {
    /// A scenario the findings need could not be set up.
    #[error(transparent)]
    Setup(#[from] SweepError),
    /// A run failed.
    #[error("{run}")]
    Run {
        /// Which run.
        run: String,
        /// Why.
        source: RunError,
    },
    /// The model lacks what some findings need (a head, a pivot in a role).
    #[error("model `{model}` cannot give the findings: {needs}")]
    Lacking {
        /// The model.
        model: String,
        /// Which findings need what, in words.
        needs: String,
    },
    /// The model lacks a channel the load statistics need.
    #[error("model `{model}` has no channel `{channel}`, which the load statistics need")]
    MissingChannel {
        /// The model.
        model: String,
        /// The channel.
        channel: String,
    },
}

/// Whether the model shows a finding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Verdict {
    /// It does.
    #[serde(rename = "yes")]
    Yes,
    /// It does not.
    #[serde(rename = "no")]
    No,
    /// Some of its measures do.
    #[serde(rename = "partly")]
    Partly,
    /// The model cannot be asked (no head restraint, no half-sine pulse).
    #[serde(rename = "n/a")]
    NotApplicable,
}

impl Verdict {
    /// `yes`, `no`, `partly` or `n/a`.
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Yes => "yes",
            Verdict::No => "no",
            Verdict::Partly => "partly",
            Verdict::NotApplicable => "n/a",
        }
    }
}

/// The load measures of one run that the trend findings compare.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Loads {
    /// Peak magnitude of the moment at the lower-neck pivot (C7-T1 in the default model):
    /// `max(|max|, |min|)` of its `moment_<pivot>` channel over the whole run (N·m).
    pub lower_neck_moment: f64,
    /// Peak magnitude of the shear at the mid-neck pivot (C5-C6 in the default model):
    /// `max(|max|, |min|)` of its `shear_<pivot>` channel over the whole run (N).
    pub mid_neck_shear: f64,
    /// NICmax (m²/s²).
    pub nic_max: f64,
    /// When the lower-neck moment first reaches its peak magnitude (ms).
    pub lower_neck_moment_t_ms: f64,
    /// When the mid-neck shear first reaches its peak magnitude (ms).
    pub mid_neck_shear_t_ms: f64,
}

/// The load measures: name (that of [`Loads`], after the role of the pivot it is read at),
/// unit, and the channel each is the peak magnitude of (none for NICmax).
const MEASURES: [(&str, &str, Option<ChannelRef>); 3] = [
    (
        "lower_neck_moment",
        "N*m",
        Some(ChannelRef::Pivot("moment", Role::LowerNeckPivot)),
    ),
    (
        "mid_neck_shear",
        "N",
        Some(ChannelRef::Pivot("shear", Role::MidNeckPivot)),
    ),
    ("nic_max", "m^2/s^2", None),
];

/// The trend findings, which compare the load measures.
const TREND_FINDINGS: &str =
    "the trend findings (`delta_v`, `awareness`, `head_restraint`, `backset`; Figures 7-11)";

/// One load measure that the trend findings compare.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadMeasure {
    /// Its name, as [`Loads`] and [`MeasureTrend`] call it: after the role of its pivot
    /// (`lower_neck_moment`), whatever the model calls the pivot.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// How it is taken from a run, naming this model's channel.
    pub how: String,
}

fn lacking(model: &Model, needs: String) -> ValidateError {
    ValidateError::Lacking {
        model: model.name.clone(),
        needs,
    }
}

/// The channels of the load measures in `model` (`moment_c7_t1` and `shear_c5_c6` in the
/// default model), in the order of [`load_measures`], or which measure needs what.
fn load_channels(model: &Model) -> Result<[String; 2], ValidateError> {
    let roles = Roles::of(model);
    let channel = |(name, _, channel): (&str, &str, Option<ChannelRef>)| {
        let channel = channel.unwrap_or_else(|| unreachable!("the first two are channels"));
        roles.channel(channel).map_err(|missing: Missing| {
            lacking(
                model,
                format!("the load measure `{name}` of {TREND_FINDINGS} needs {missing}"),
            )
        })
    };
    Ok([channel(MEASURES[0])?, channel(MEASURES[1])?])
}

/// The load measures of `model`, each saying which of its channels it is taken from.
pub fn load_measures(model: &Model) -> Result<Vec<LoadMeasure>, ValidateError> {
    let channels = load_channels(model)?;
    Ok(MEASURES
        .iter()
        .enumerate()
        .map(|(m, &(name, unit, _))| LoadMeasure {
            name,
            unit,
            how: match channels.get(m) {
                Some(channel) => format!("max(|max|, |min|) of {channel} over the whole run"),
                None => "NICmax".to_string(),
            },
        })
        .collect())
}

impl Loads {
    /// The measures of a run's summary.
    pub fn of(model: &Model, summary: &Summary) -> Result<Loads, ValidateError> {
        // the larger magnitude and its time; the maximum wins a tie
        let peak = |channel: &str| {
            summary
                .channels
                .get(channel)
                .map(|p: &Peak| {
                    if p.max.abs() >= p.min.abs() {
                        (p.max.abs(), p.t_max * 1e3)
                    } else {
                        (p.min.abs(), p.t_min * 1e3)
                    }
                })
                .ok_or_else(|| ValidateError::MissingChannel {
                    model: model.name.clone(),
                    channel: channel.to_string(),
                })
        };
        let [moment, shear] = load_channels(model)?;
        let (lower_neck_moment, lower_neck_moment_t_ms) = peak(&moment)?;
        let (mid_neck_shear, mid_neck_shear_t_ms) = peak(&shear)?;
        Ok(Loads {
            lower_neck_moment,
            mid_neck_shear,
            nic_max: summary.value("nic_max").unwrap_or(f64::NAN),
            lower_neck_moment_t_ms,
            mid_neck_shear_t_ms,
        })
    }

    /// The measures in the order of [`load_measures`].
    pub fn values(&self) -> [f64; 3] {
        [self.lower_neck_moment, self.mid_neck_shear, self.nic_max]
    }

    /// When each measure peaks (ms), in the order of [`load_measures`]; `None` for NICmax,
    /// whose time the summary does not keep.
    pub fn times_ms(&self) -> [Option<f64>; 3] {
        [
            Some(self.lower_neck_moment_t_ms),
            Some(self.mid_neck_shear_t_ms),
            None,
        ]
    }
}

/// One scenario of a trend.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrendPoint {
    /// The value as written (`10km/h`, `on`).
    pub label: String,
    /// The value, SI (on/off as 1/0).
    pub value: f64,
    /// The loads there.
    pub loads: Loads,
}

/// How one measure behaves along a trend.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Shows {
    /// Every step goes the expected way.
    Monotonic,
    /// The last point is beyond the first the expected way, but not every step is.
    NetOnly,
    /// The last point is not beyond the first the expected way.
    Against,
}

/// One measure along a trend.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasureTrend {
    /// The measure (a [`LoadMeasure::name`]).
    pub measure: &'static str,
    /// Whether it behaves as the paper found.
    pub shows: Shows,
}

/// A one-at-a-time variation from the default scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trend {
    /// The varied quantity, as `whiplash sweep --vary` names it.
    pub varied: String,
    /// True when the paper found the loads rising along the points, false when falling.
    pub expect_rising: bool,
    /// The scenarios, in order.
    pub points: Vec<TrendPoint>,
    /// Each measure's behaviour.
    pub measures: Vec<MeasureTrend>,
}

/// One number behind a single-run finding.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fact {
    /// What it is.
    pub name: String,
    /// Its value, null when absent.
    pub value: Option<f64>,
    /// Its unit.
    pub unit: &'static str,
}

/// One finding of the paper and whether this model shows it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// Short identifier: `s_shape`, `ramping`, `delta_v`, `awareness`, `head_restraint`,
    /// `backset`.
    pub id: &'static str,
    /// The paper's figure(s).
    pub figure: &'static str,
    /// The finding in words.
    pub claim: &'static str,
    /// Whether the model shows it.
    pub verdict: Verdict,
    /// The numbers of a single-run finding.
    pub facts: Vec<Fact>,
    /// The numbers of a trend finding.
    pub trend: Option<Trend>,
    /// Why the verdict, briefly.
    pub note: String,
}

/// Every finding for one model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Validation {
    /// The model.
    pub model: String,
    /// Solver method and tolerances.
    pub solver: String,
    /// The findings, in the paper's order.
    pub findings: Vec<Finding>,
    /// The load measures that the trend findings compare.
    pub measures: Vec<LoadMeasure>,
}

/// A trend to compute: finding, figure, claim, `--vary` spec, direction.
struct TrendSpec {
    id: &'static str,
    figure: &'static str,
    claim: &'static str,
    vary: &'static str,
    expect_rising: bool,
}

const TRENDS: [TrendSpec; 4] = [
    TrendSpec {
        id: "delta_v",
        figure: "7",
        claim: "loads grow with delta-v",
        vary: "delta_v=10km/h,15km/h,20km/h,25km/h,30km/h",
        expect_rising: true,
    },
    TrendSpec {
        id: "awareness",
        figure: "8",
        claim: "loads fall as awareness rises",
        vary: "awareness=1.0,1.1,1.2",
        expect_rising: false,
    },
    TrendSpec {
        id: "head_restraint",
        figure: "9, 10",
        claim: "loads are larger without the head restraint",
        vary: "head_restraint=on,off",
        expect_rising: true,
    },
    TrendSpec {
        id: "backset",
        figure: "11",
        claim: "loads grow with backset",
        vary: "backset=2cm,4cm,8cm,12cm,16cm",
        expect_rising: true,
    },
];

/// How a sequence behaves against the expected direction.
pub fn shows(values: &[f64], expect_rising: bool) -> Shows {
    let beyond = |a: f64, b: f64| if expect_rising { b > a } else { b < a };
    if values.windows(2).all(|w| beyond(w[0], w[1])) {
        Shows::Monotonic
    } else if values.len() >= 2 && beyond(values[0], values[values.len() - 1]) {
        Shows::NetOnly
    } else {
        Shows::Against
    }
}

/// The verdict of a trend from its measures: yes when every measure is monotonic the
/// expected way, no when none goes the expected way even on net, partly otherwise.
pub fn trend_verdict(measures: &[MeasureTrend]) -> Verdict {
    if measures.iter().all(|m| m.shows == Shows::Monotonic) {
        Verdict::Yes
    } else if measures.iter().all(|m| m.shows == Shows::Against) {
        Verdict::No
    } else {
        Verdict::Partly
    }
}

fn run(
    model: &Model,
    axes: &[Axis],
    point: &[f64],
    what: &str,
    options: &SolverOptions,
) -> Result<Summary, ValidateError> {
    study::run_point(model, axes, point, options).map_err(|source| ValidateError::Run {
        run: what.to_string(),
        source,
    })
}

/// Compute every finding for `model` at its default scenario.
///
/// A model that lacks what the findings need (a head, the pivots of the load measures)
/// gives [`ValidateError::Lacking`] before anything is simulated; one that cannot take a
/// trend's variation (no head restraint, no half-sine pulse) has that finding `n/a`.
pub fn validate(model: &Model, options: &SolverOptions) -> Result<Validation, ValidateError> {
    let roles = Roles::of(model);
    let oc = roles.word(Role::HeadPivot).map_err(|missing| {
        lacking(
            model,
            format!("every finding (the criteria of each run) needs {missing}"),
        )
    })?;
    let measures = load_measures(model)?;
    let base = run(model, &[], &[], "the default scenario", options)?;
    let mut findings = vec![s_shape_finding(&base, &oc), ramping_finding(&base)];
    let axes: Vec<Result<Axis, String>> = TRENDS
        .iter()
        .map(|spec| Axis::parse(spec.vary, model).map_err(|error| error.to_string()))
        .collect();
    let mut results = trend_loads(model, &axes, options).into_iter();
    for (t, (spec, axis)) in TRENDS.iter().zip(&axes).enumerate() {
        findings.push(match axis {
            Ok(axis) => trend_finding(spec, axis, &measures, |k| {
                results
                    .next()
                    .filter(|(job, _)| *job == (t, k))
                    .map(|(_, loads)| loads)
                    .unwrap_or_else(|| unreachable!("results come in job order"))
            })?,
            Err(reason) => Finding {
                id: spec.id,
                figure: spec.figure,
                claim: spec.claim,
                verdict: Verdict::NotApplicable,
                facts: Vec::new(),
                trend: None,
                note: reason.clone(),
            },
        });
    }
    Ok(Validation {
        model: model.name.clone(),
        solver: format!(
            "{} rtol {:e} atol {:e}",
            options.method, options.rtol, options.atol
        ),
        findings,
        measures,
    })
}

fn fact(name: &str, value: Option<f64>, unit: &'static str) -> Fact {
    Fact {
        name: name.to_string(),
        value,
        unit,
    }
}

/// Figure 2: the S-shape of the default run; `oc` is the word for the head pivot.
fn s_shape_finding(base: &Summary, oc: &str) -> Finding {
    let shape = base.measures.numbers("s_shape");
    let of = |field: &str| base.value(&format!("s_shape.{field}"));
    Finding {
        id: "s_shape",
        figure: "2",
        claim: "the cervical spine takes an S-shape",
        verdict: if shape.is_some() {
            Verdict::Yes
        } else {
            Verdict::No
        },
        facts: vec![
            fact("start", of("start_ms"), "ms"),
            fact("end", of("end_ms"), "ms"),
            fact(
                &format!("max {oc} flexion"),
                of("max_oc_flexion_deg"),
                "deg",
            ),
            fact("min lower-neck sum", of("min_lower_extension_deg"), "deg"),
        ],
        trend: None,
        note: match shape {
            Some(_) => format!("{oc} in flexion while the lower neck is in extension, t <= 150 ms"),
            None => format!(
                "no sample with {oc} in flexion and the lower neck in extension, t <= 150 ms"
            ),
        },
    }
}

/// Figure 3: the ramping of the default run.
fn ramping_finding(base: &Summary) -> Finding {
    let rise = base.value("ramping.max_rise_m");
    Finding {
        id: "ramping",
        figure: "3",
        claim: "the head ramps up along T1 at the start",
        verdict: if rise.is_some_and(|r| r > 0.0) {
            Verdict::Yes
        } else {
            Verdict::No
        },
        facts: vec![
            fact("max rise of head_cg_in_t1_y", rise.map(|r| r * 1e3), "mm"),
            fact("at", base.value("ramping.t_ms"), "ms"),
        ],
        trend: None,
        note: "largest rise above the initial value over t <= 100 ms".into(),
    }
}

/// The loads of every point of every parsed trend axis, run at once in parallel, in job
/// order: `((trend, point), loads)`.
fn trend_loads(
    model: &Model,
    axes: &[Result<Axis, String>],
    options: &SolverOptions,
) -> Vec<((usize, usize), Result<Loads, ValidateError>)> {
    let jobs: Vec<(usize, usize)> = axes
        .iter()
        .enumerate()
        .filter_map(|(t, a)| a.as_ref().ok().map(|a| (t, a.values.len())))
        .flat_map(|(t, n)| (0..n).map(move |k| (t, k)))
        .collect();
    let results: Vec<Result<Loads, ValidateError>> = jobs
        .par_iter()
        .map(|&(t, k)| {
            let Ok(axis) = &axes[t] else {
                unreachable!("jobs are made only for parsed axes")
            };
            let label = axis.spec.split(',').nth(k).unwrap_or_default().trim();
            let summary = run(
                model,
                std::slice::from_ref(axis),
                &[axis.values[k]],
                &format!("{}={label}", axis.name),
                options,
            )?;
            Loads::of(model, &summary)
        })
        .collect();
    jobs.into_iter().zip(results).collect()
}

fn describe(shows: Shows) -> &'static str {
    match shows {
        Shows::Monotonic => "monotonic",
        Shows::NetOnly => "net only",
        Shows::Against => "against",
    }
}

/// A trend finding from the loads at each point of its axis, which `loads` gives by point
/// index.
fn trend_finding(
    spec: &TrendSpec,
    axis: &Axis,
    measures: &[LoadMeasure],
    mut loads: impl FnMut(usize) -> Result<Loads, ValidateError>,
) -> Result<Finding, ValidateError> {
    let mut points = Vec::new();
    for (k, label) in axis.spec.split(',').enumerate() {
        points.push(TrendPoint {
            label: label.trim().to_string(),
            value: axis.values[k],
            loads: loads(k)?,
        });
    }
    let measures: Vec<MeasureTrend> = measures
        .iter()
        .enumerate()
        .map(|(m, measure)| {
            let values: Vec<f64> = points.iter().map(|p| p.loads.values()[m]).collect();
            MeasureTrend {
                measure: measure.name,
                shows: shows(&values, spec.expect_rising),
            }
        })
        .collect();
    let note = measures
        .iter()
        .map(|m| format!("{} {}", m.measure, describe(m.shows)))
        .collect::<Vec<_>>()
        .join(", ");
    Ok(Finding {
        id: spec.id,
        figure: spec.figure,
        claim: spec.claim,
        verdict: trend_verdict(&measures),
        facts: Vec::new(),
        trend: Some(Trend {
            varied: axis.name.clone(),
            expect_rising: spec.expect_rising,
            points,
            measures,
        }),
        note,
    })
}

/// The findings as a readable table.
pub fn table(validation: &Validation) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "model {}, default scenario, one quantity varied at a time; solver {}",
        validation.model, validation.solver
    );
    let _ = writeln!(out, "loads compared:");
    for LoadMeasure { name, unit, how } in &validation.measures {
        let _ = writeln!(out, "  {name:<13} {how} ({unit})");
    }
    let _ = writeln!(out, "\n{:<6} {:<46} verdict", "fig", "finding");
    for f in &validation.findings {
        let _ = writeln!(out, "{:<6} {:<46} {}", f.figure, f.claim, f.verdict.word());
        if !f.facts.is_empty() {
            let facts: Vec<String> = f
                .facts
                .iter()
                .map(|fact| match fact.value {
                    Some(v) => format!("{} {v:.3} {}", fact.name, fact.unit),
                    None => format!("{} none", fact.name),
                })
                .collect();
            let _ = writeln!(out, "       {}", facts.join(", "));
        }
        if let Some(trend) = &f.trend {
            let _ = write!(out, "       {:<16}", trend.varied);
            for LoadMeasure { name, unit, .. } in &validation.measures {
                let _ = write!(out, " {:>22}", format!("{name} {unit}"));
            }
            out.push('\n');
            for p in &trend.points {
                let _ = write!(out, "       {:<16}", p.label);
                for (v, t) in p.loads.values().into_iter().zip(p.loads.times_ms()) {
                    let cell = match t {
                        Some(t) => format!("{v:.3} @{t:.1}ms"),
                        None => format!("{v:.3}"),
                    };
                    let _ = write!(out, " {cell:>22}");
                }
                out.push('\n');
            }
            let _ = write!(
                out,
                "       {:<16}",
                if trend.expect_rising {
                    "expect rising"
                } else {
                    "expect falling"
                }
            );
            for m in &trend.measures {
                let _ = write!(out, " {:>22}", describe(m.shows));
            }
            out.push('\n');
        } else {
            let _ = writeln!(out, "       {}", f.note);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Quantity;
    use Shows::{Against, Monotonic, NetOnly};

    #[test]
    fn shows_is_judged_step_by_step_and_first_to_last() {
        // (values, expect rising, answer): every step strictly the expected way is monotonic;
        // else the last beyond the first is net only; else against
        let cases: [(&[f64], bool, Shows); 14] = [
            (&[1.0, 2.0, 3.0], true, Monotonic),
            (&[1.0, 3.0, 2.0], true, NetOnly),
            (&[2.0, 1.0, 3.0], true, NetOnly),
            (&[3.0, 1.0, 2.0], true, Against),
            (&[1.0, 3.0, 1.0], true, Against),
            // a flat step does not go the expected way, nor does a flat trend
            (&[1.0, 2.0, 2.0], true, NetOnly),
            (&[2.0, 2.0, 2.0], true, Against),
            (&[3.0, 2.0, 1.0], true, Against),
            (&[3.0, 2.0, 1.0], false, Monotonic),
            (&[3.0, 1.0, 2.0], false, NetOnly),
            (&[1.0, 2.0, 3.0], false, Against),
            // two points (head restraint on, off): the one step is the net change
            (&[5.0, 7.0], true, Monotonic),
            (&[7.0, 5.0], true, Against),
            (&[7.0, 5.0], false, Monotonic),
        ];
        for (values, expect_rising, answer) in cases {
            assert_eq!(
                shows(values, expect_rising),
                answer,
                "{values:?}, rising {expect_rising}"
            );
        }
    }

    #[test]
    fn trend_verdict_is_yes_only_when_all_are_monotonic_and_no_only_when_all_are_against() {
        let cases: [(&[Shows], Verdict); 9] = [
            (&[Monotonic, Monotonic, Monotonic], Verdict::Yes),
            (&[Monotonic], Verdict::Yes),
            (&[Against, Against, Against], Verdict::No),
            (&[Against], Verdict::No),
            (&[Monotonic, Monotonic, NetOnly], Verdict::Partly),
            (&[Monotonic, Against, Against], Verdict::Partly),
            (&[NetOnly, Against, Against], Verdict::Partly),
            // every measure rising on net but none step by step is not a no
            (&[NetOnly, NetOnly, NetOnly], Verdict::Partly),
            (&[NetOnly], Verdict::Partly),
        ];
        for (shows, answer) in cases {
            let measures: Vec<MeasureTrend> = shows
                .iter()
                .map(|&shows| MeasureTrend {
                    measure: "m",
                    shows,
                })
                .collect();
            assert_eq!(trend_verdict(&measures), answer, "{shows:?}");
        }
    }

    fn loads(lower_neck_moment: f64, mid_neck_shear: f64, nic_max: f64) -> Loads {
        Loads {
            lower_neck_moment,
            mid_neck_shear,
            nic_max,
            lower_neck_moment_t_ms: 100.0,
            mid_neck_shear_t_ms: 110.0,
        }
    }

    /// A trend finding from hand-made loads: each measure judged on its own column of the
    /// points, in the order of the measures, and the verdict and note from those.
    #[test]
    fn a_trend_finding_judges_each_measure_on_its_own_loads() {
        let spec = TrendSpec {
            id: "backset",
            figure: "11",
            claim: "loads grow with backset",
            vary: "backset=2cm,4cm,8cm",
            expect_rising: true,
        };
        let axis = Axis {
            name: "backset".into(),
            spec: "2cm, 4cm,8cm".into(),
            target: Quantity::Backset,
            unit: "m".into(),
            values: vec![0.02, 0.04, 0.08],
        };
        let measures: Vec<LoadMeasure> = MEASURES
            .iter()
            .map(|&(name, unit, _)| LoadMeasure {
                name,
                unit,
                how: String::new(),
            })
            .collect();
        // moment 10, 20, 30: monotonic; shear 5, 4, 6: net only; NICmax 3, 2, 1: against
        let points = [
            loads(10.0, 5.0, 3.0),
            loads(20.0, 4.0, 2.0),
            loads(30.0, 6.0, 1.0),
        ];
        let finding = trend_finding(&spec, &axis, &measures, |k| Ok(points[k])).unwrap();
        let trend = finding.trend.as_ref().unwrap();
        let judged: Vec<(&str, Shows)> = trend
            .measures
            .iter()
            .map(|m| (m.measure, m.shows))
            .collect();
        assert_eq!(
            judged,
            [
                ("lower_neck_moment", Monotonic),
                ("mid_neck_shear", NetOnly),
                ("nic_max", Against)
            ]
        );
        assert_eq!(finding.verdict, Verdict::Partly);
        assert_eq!(
            finding.note,
            "lower_neck_moment monotonic, mid_neck_shear net only, nic_max against"
        );
        let labels: Vec<&str> = trend.points.iter().map(|p| p.label.as_str()).collect();
        assert_eq!(labels, ["2cm", "4cm", "8cm"]);
        assert_eq!(trend.points[2].value, 0.08);
        assert_eq!(trend.points[1].loads, points[1]);

        // the same loads, the paper expecting them to fall: NICmax is now the monotonic one
        let falling = TrendSpec {
            expect_rising: false,
            ..spec
        };
        let finding = trend_finding(&falling, &axis, &measures, |k| Ok(points[k])).unwrap();
        let judged: Vec<Shows> = finding
            .trend
            .unwrap()
            .measures
            .iter()
            .map(|m| m.shows)
            .collect();
        assert_eq!(judged, [Against, Against, Monotonic]);
        assert_eq!(finding.verdict, Verdict::Partly);

        // every measure rising step by step: yes
        let rising = [
            loads(1.0, 1.0, 1.0),
            loads(2.0, 1.5, 1.1),
            loads(4.0, 2.0, 1.2),
        ];
        let finding = trend_finding(&spec, &axis, &measures, |k| Ok(rising[k])).unwrap();
        assert_eq!(finding.verdict, Verdict::Yes);
        assert_eq!(
            finding.note,
            "lower_neck_moment monotonic, mid_neck_shear monotonic, nic_max monotonic"
        );
    }
}
