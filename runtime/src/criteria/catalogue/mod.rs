//! The catalogue of a run's outputs: every criterion, kinematic measure and peak statistic,
//! defined once with its name, unit, thresholds and their sources, window, how it is
//! computed, how its derivative is taken and its columns in the sweep table.
//!
//! `summary.json` ([`super::summarize`]), the sweep table (`study::table`), `sensitivity.csv`
//! (`sensitivity::local`), the global study's outputs, the terminal table and the report
//! (`present`) all read [`CATALOGUE`] and [`PEAKS`]; `docs/outputs.md` holds tables generated
//! from them (a test keeps them equal).
//!
//! Adding a criterion is one [`Entry`] in [`CATALOGUE`]: its function (an [`Series`] whose
//! extreme over a [`Window`] it is, or a function of its own) and its thresholds; every
//! output takes it from there.

use super::{NIC_WINDOW_NO_CONTACT_S, Peak, Threshold};
use crate::equations::roles::{ChannelRef, Roles};
use crate::error::RunError;
use crate::simulate::Simulation;
use std::ops::Range;
use whiplash_spec::Model;
use whiplash_spec::model::Anatomy;

mod entries;
mod markdown;

use entries::channel_words;
pub use entries::{CATALOGUE, NIC_MAX, PEAKS, PeakStatistic, channels_read, entry};
pub use markdown::{MARKDOWN_TABLES, markdown};

/// Where an entry's value sits in `summary.json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    /// Under `criteria`.
    Criteria,
    /// At the top level, beside `criteria` (`s_shape`, `ramping`).
    Summary,
}

/// One named number of an entry that has several (Nkm's classes, the S-shape's times).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Field {
    /// Its key in the entry's object (`nfa`); its sweep column is `<entry>_<key>`.
    pub key: &'static str,
    /// Its unit (`ms`, `1`).
    pub unit: &'static str,
    /// How a person's table labels it (`NFA`, `{pivot} flexion up to`: `{pivot}` is the head
    /// pivot's word).
    pub label: &'static str,
    /// What it is, for `docs/outputs.md`.
    pub description: &'static str,
}

/// The samples an entry is taken over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Window {
    /// Every sample of the run.
    Run,
    /// NICmax's: from 0 to the end of the first head restraint contact (the end of the run
    /// when the head stays in contact), or to [`NIC_WINDOW_NO_CONTACT_S`] without contact.
    Nic,
    /// From the first sample where `channel` is smallest to the end of the run; `what` says
    /// what that sample is, for a note that the window's start moves with the parameters.
    FromMinimum {
        /// The channel whose minimum starts the window.
        channel: ChannelRef,
        /// That minimum in words.
        what: &'static str,
    },
    /// From 0 to this time (s).
    To(f64),
}

/// The samples of a window in one run, and why each end moves with the parameters (`None`:
/// it stays), for the sensitivities.
#[derive(Clone, Debug, PartialEq)]
pub struct Samples {
    /// The sample indices.
    pub range: Range<usize>,
    /// What moves the start.
    pub start_moves: Option<&'static str>,
    /// What moves the end.
    pub end_moves: Option<&'static str>,
}

impl Window {
    /// The window's samples in `run`.
    pub fn samples(&self, run: &Run<'_>) -> Result<Samples, RunError> {
        let t = run.t();
        let fixed = |range| Samples {
            range,
            start_moves: None,
            end_moves: None,
        };
        Ok(match *self {
            Window::Run => fixed(0..t.len()),
            Window::Nic => {
                let sim = run.simulation;
                let end = nic_window_end(sim).unwrap_or(NIC_WINDOW_NO_CONTACT_S);
                Samples {
                    range: 0..super::samples_through(t, end),
                    start_moves: None,
                    end_moves: matches!(sim.contact, (Some(_), Some(_))).then_some(
                        "the end of the head restraint contact, which ends the NIC window",
                    ),
                }
            }
            Window::FromMinimum { channel, what } => {
                let start = super::argmin(run.column(channel)?).unwrap_or(0);
                Samples {
                    range: start..t.len(),
                    start_moves: Some(what),
                    end_moves: None,
                }
            }
            Window::To(end) => fixed(0..super::samples_through(t, end)),
        })
    }

    /// The window in words, for `docs/outputs.md`.
    pub fn describe(&self) -> String {
        match self {
            Window::Run => "the whole run".into(),
            Window::Nic => format!(
                "0 to the end of the first head restraint contact (the end of the run if it \
                 does not end), or to {} ms without contact",
                NIC_WINDOW_NO_CONTACT_S * 1e3
            ),
            Window::FromMinimum { channel, .. } => format!(
                "from the first sample where `{}` is smallest to the end of the run",
                channel_words(*channel)
            ),
            Window::To(end) => format!("0 to {} ms", end * 1e3),
        }
    }
}

/// The end of NICmax's window (s): the end of the first head restraint contact, the end of
/// the run if the head stays in contact, `None` without contact.
pub fn nic_window_end(sim: &Simulation) -> Option<f64> {
    match sim.contact {
        (Some(_), Some(end)) => Some(end),
        (Some(_), None) => sim.t.last().copied(),
        _ => None,
    }
}

/// A quantity at every instant of a run, made of some of its channels: what an extreme
/// criterion is the extreme of, and what its derivative is the derivative of.
#[derive(Clone, Copy, Debug)]
pub struct Series {
    /// The channels it is made of.
    pub channels: &'static [ChannelRef],
    /// Its value from the channels' values at one instant, in the order of `channels`.
    pub value: fn(&[f64]) -> f64,
    /// Its derivative along a direction from the channels' values and their derivatives
    /// along it (`value`'s chain rule).
    pub tangent: fn(&[f64], &[f64]) -> f64,
    /// The channels (indices into `channels`) whose change of sign is a kink of the series
    /// (it takes their absolute values).
    pub absolute: &'static [usize],
    /// The series in words, for `docs/outputs.md`.
    pub formula: &'static str,
}

impl Series {
    /// The series at every sample, from one column per channel (in the order of
    /// [`Series::channels`]).
    pub fn values(&self, columns: &[&[f64]]) -> Vec<f64> {
        let len = columns.first().map_or(0, |c| c.len());
        let mut at = vec![0.0; columns.len()];
        (0..len)
            .map(|k| {
                for (a, c) in at.iter_mut().zip(columns) {
                    *a = c[k];
                }
                (self.value)(&at)
            })
            .collect()
    }

    /// The series' derivative at every sample, from the channels' columns and their
    /// derivatives' columns.
    pub fn tangents(&self, columns: &[&[f64]], derivatives: &[&[f64]]) -> Vec<f64> {
        let len = columns.first().map_or(0, |c| c.len());
        let (mut at, mut along) = (vec![0.0; columns.len()], vec![0.0; columns.len()]);
        (0..len)
            .map(|k| {
                for ((a, d), (c, dc)) in at
                    .iter_mut()
                    .zip(along.iter_mut())
                    .zip(columns.iter().zip(derivatives))
                {
                    (*a, *d) = (c[k], dc[k]);
                }
                (self.tangent)(&at, &along)
            })
            .collect()
    }
}

/// One channel as it is.
pub const CHANNEL: fn(&[f64]) -> f64 = |x| x[0];

/// One channel's derivative.
pub const CHANNEL_TANGENT: fn(&[f64], &[f64]) -> f64 = |_, d| d[0];

/// How an output's derivative is taken: `sensitivity::local` matches it, so a new kind is a
/// compile error there until it is differentiated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Envelope {
    /// The largest value of its series over its window: the series' derivative at the sample
    /// of the maximum (the envelope rule), or in continuous time at a kink.
    Maximum,
    /// The smallest value: the maximum of the negated series.
    Minimum,
    /// Not differentiated: a time, a detection or a count.
    NotDifferentiated,
}

impl Envelope {
    /// The derivative in words, for `docs/outputs.md`.
    pub fn describe(self) -> &'static str {
        match self {
            Envelope::Maximum => "envelope rule at the maximum",
            Envelope::Minimum => "envelope rule at the minimum",
            Envelope::NotDifferentiated => "not differentiated",
        }
    }
}

/// The sample of the extreme of `series` over `range` that `envelope` takes, the first that
/// attains it; `None` for an empty range or an output that is no extreme.
pub fn extreme(envelope: Envelope, series: &[f64], range: Range<usize>) -> Option<usize> {
    let within = &series[range.clone()];
    let offset = match envelope {
        Envelope::Maximum => super::argmax(within),
        Envelope::Minimum => super::argmin(within),
        Envelope::NotDifferentiated => None,
    }?;
    Some(range.start + offset)
}

/// Where an extreme of a series sits: at a sample, or at a root crossing that the solver
/// located (an index of `Simulation::events`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum At {
    /// At this sample.
    Sample(usize),
    /// At this crossing.
    Crossing(usize),
}

/// The extreme that `envelope` takes of a series over `range` of its samples at times `t`, and
/// over `crossings` (the series at root crossings: the event, its time (s) and the value):
/// where it sits, its value and its time (s). A crossing counts when it lies within the span
/// of the samples of `range` and its value is beyond every one of them (the most extreme
/// crossing, the first on a tie): the peak that sits on a kink, in continuous time.
pub fn extreme_at(
    envelope: Envelope,
    series: &[f64],
    range: Range<usize>,
    t: &[f64],
    crossings: &[(usize, f64, f64)],
) -> Option<(At, f64, f64)> {
    let k = extreme(envelope, series, range.clone())?;
    let beyond = |a: f64, b: f64| match envelope {
        Envelope::Maximum => a > b,
        Envelope::Minimum => a < b,
        Envelope::NotDifferentiated => false,
    };
    let (first, last) = (t[range.start], t[range.end - 1]);
    let mut best = (At::Sample(k), series[k], t[k]);
    for &(event, at, value) in crossings {
        if at >= first && at <= last && beyond(value, best.1) {
            best = (At::Crossing(event), value, at);
        }
    }
    Some(best)
}

/// How an entry's numbers are found.
#[derive(Clone, Copy, Debug)]
pub enum Compute {
    /// The extreme its [`Envelope`] names of its series over its window (NaN when the window
    /// holds no sample).
    Extreme,
    /// A function of the run and of the columns it reads beyond its series', given in the
    /// order its [`Reads`] names them: one number per field (one for an entry without
    /// fields), or `None` when it does not occur (`null`). The function is handed those
    /// columns and reads no other, so the list that names them is the one place that says
    /// what a run must keep for it ([`channels_read`]).
    Own(Measure, Reads),
}

/// An entry's own function: its numbers in a run, given the columns its [`Reads`] names.
pub type Measure = fn(&Run<'_>, &[&[f64]]) -> Result<Option<Vec<f64>>, RunError>;

/// The channels whose columns an entry's own function reads beyond its series', in a model:
/// their names, in the order the function is handed them.
pub type Reads = fn(&Model) -> Result<Vec<String>, RunError>;

impl Compute {
    /// The columns an own function reads in a run of `model` (none for an extreme).
    pub fn reads(&self, model: &Model) -> Result<Vec<String>, RunError> {
        match self {
            Compute::Extreme => Ok(Vec::new()),
            Compute::Own(_, reads) => reads(model),
        }
    }
}

/// Which set of limits a threshold belongs to; `summary.json` lists them in this order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Group {
    /// The seed paper's thresholds of the criteria.
    Published,
    /// The Euro NCAP 2026 rear impact limits for the medium severity sled pulse.
    EuroNcapMedium,
    /// The Euro NCAP 2026 rear impact limits for the high severity sled pulse.
    EuroNcapHigh,
}

/// The Euro NCAP 2026 rear impact (whiplash) limits, as the open `crashmetrics` package
/// implements them (`crashmetrics.whiplash.WHIPLASH_LIMITS`, after the ANCAP / Euro NCAP Crash
/// Protection Rear Impact Protocol v1.2, 2026).
pub const EURO_NCAP_2026: &str = "Euro NCAP 2026 rear impact, as crashmetrics implements ANCAP / Euro NCAP Crash Protection Rear Impact Protocol v1.2";

/// What a threshold is compared with.
#[derive(Clone, Copy, Debug)]
pub enum Against {
    /// The entry's value: its number, or its headline field.
    Value,
    /// A quantity of its own, with its definition in words.
    Own {
        /// What it is, for `docs/outputs.md`.
        what: &'static str,
        /// Its unit.
        unit: &'static str,
        /// Its value in a run.
        measure: fn(&Run<'_>) -> Result<f64, RunError>,
    },
}

/// A published limit of a criterion.
#[derive(Clone, Copy, Debug)]
pub struct Limit {
    /// The threshold's name in `summary.json` (`NIC`, `NIC, Euro NCAP medium pulse`).
    pub name: &'static str,
    /// Its set of limits.
    pub group: Group,
    /// The threshold, in the entry's unit: exceeded when the measured value is above it. For
    /// a sliding scale, the lower performance limit, at which the points run out.
    pub value: f64,
    /// For a sliding scale, the higher performance limit, up to which the points are full.
    pub higher_performance: Option<f64>,
    /// What it is compared with.
    pub against: Against,
    /// Where the value comes from.
    pub source: &'static str,
}

impl Limit {
    /// The unit of the threshold and of what it is compared with: the entry's output unit, or
    /// the own quantity's.
    pub fn unit(&self, entry: &Entry) -> &'static str {
        match self.against {
            Against::Value => entry.output_unit(),
            Against::Own { unit, .. } => unit,
        }
    }
}

/// One output of a run in the catalogue.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    /// Its key in `summary.json` (`nic_max`, `nkm`, `s_shape`), its sweep column (or the
    /// prefix of its fields' columns) and its name in `sensitivity.csv`.
    pub key: &'static str,
    /// Its name in a person's table (`NICmax`).
    pub title: &'static str,
    /// Where `summary.json` holds it.
    pub place: Place,
    /// Its unit, for an entry without fields.
    pub unit: &'static str,
    /// Its named numbers, for an entry with several (empty: one number).
    pub fields: &'static [Field],
    /// The field its derivative and its thresholds describe (Nkm's `max`).
    pub headline: Option<&'static str>,
    /// What it is, for `docs/outputs.md`.
    pub description: &'static str,
    /// The samples it is taken over.
    pub window: Window,
    /// The series it is an extreme of, when it is one.
    pub series: Option<Series>,
    /// How its derivative is taken.
    pub envelope: Envelope,
    /// How its numbers are found.
    pub compute: Compute,
    /// Its published limits.
    pub limits: &'static [Limit],
    /// Whether `whiplash sensitivity` prints it and `--global` studies it.
    pub studied: bool,
    /// Whether a number of it may be `null` (or the whole of it, with fields).
    pub nullable: bool,
}

impl Entry {
    /// Its name as an output (`nic_max`, `nkm.max`): the key, or the key and its headline
    /// field.
    pub fn output(&self) -> String {
        match self.headline {
            Some(field) => format!("{}.{field}", self.key),
            None => self.key.to_string(),
        }
    }

    /// The unit of its output: its own, or its headline field's.
    pub fn output_unit(&self) -> &'static str {
        match self.headline {
            Some(field) => self.field(field).map_or(self.unit, |f| f.unit),
            None => self.unit,
        }
    }

    /// The field called `key`.
    pub fn field(&self, key: &str) -> Option<&'static Field> {
        self.fields.iter().find(|f| f.key == key)
    }

    /// Its sweep columns and their units: the key, or `<key>_<field>` for each field.
    pub fn columns(&self) -> Vec<(String, &'static str)> {
        if self.fields.is_empty() {
            vec![(self.key.to_string(), self.unit)]
        } else {
            self.fields
                .iter()
                .map(|f| (format!("{}_{}", self.key, f.key), f.unit))
                .collect()
        }
    }

    /// Its numbers in `run`: one per field (one without fields), `None` when it does not
    /// occur.
    pub fn measure(&self, run: &Run<'_>) -> Result<Option<Vec<f64>>, RunError> {
        match self.compute {
            Compute::Own(f, reads) => {
                let names = reads(run.model)?;
                let columns = names
                    .iter()
                    .map(|name| run.named(name))
                    .collect::<Result<Vec<_>, _>>()?;
                f(run, &columns)
            }
            Compute::Extreme => {
                let series = self.series.ok_or(RunError::NoSeries {
                    criterion: self.key,
                })?;
                let values = series.values(&run.columns(series.channels)?);
                let crossings: Vec<(usize, f64, f64)> = run
                    .crossings(series.channels)?
                    .into_iter()
                    .map(|(e, at, x)| (e, at, (series.value)(&x)))
                    .collect();
                let samples = self.window.samples(run)?;
                let value = extreme_at(self.envelope, &values, samples.range, run.t(), &crossings)
                    .map(|(_, value, _)| value);
                Ok(Some(vec![value.unwrap_or(f64::NAN)]))
            }
        }
    }

    /// The value its thresholds and derivative describe, from its numbers.
    pub fn headline_value(&self, numbers: Option<&[f64]>) -> Option<f64> {
        let numbers = numbers?;
        match self.headline {
            Some(field) => {
                let i = self.fields.iter().position(|f| f.key == field)?;
                numbers.get(i).copied()
            }
            None => numbers.first().copied(),
        }
    }

    /// Its numbers as a person reads them, four significant digits with units (written by
    /// `unit`): `20.01 m^2/s^2`, `0.3916 (NFA 0.3372, …)`, `none`; `pivot` is the head pivot's
    /// word for the labels.
    pub fn text(
        &self,
        numbers: Option<&[f64]>,
        unit: &dyn Fn(&str) -> String,
        pivot: &str,
    ) -> String {
        let Some(numbers) = numbers else {
            return "none".into();
        };
        let with_unit = |v: f64, u: &str| {
            let u = unit(u);
            if u.is_empty() {
                significant(v)
            } else {
                format!("{} {u}", significant(v))
            }
        };
        if self.fields.is_empty() {
            return numbers
                .first()
                .map_or("none".into(), |&v| with_unit(v, self.unit));
        }
        let labelled = |skip: Option<&str>| {
            self.fields
                .iter()
                .zip(numbers)
                .filter(|(f, _)| Some(f.key) != skip)
                .map(|(f, &v)| {
                    format!(
                        "{} {}",
                        f.label.replace("{pivot}", pivot),
                        with_unit(v, f.unit)
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self
            .headline
            .and_then(|h| self.headline_value(Some(numbers)).map(|v| (h, v)))
        {
            Some((field, value)) => {
                let unit = self.field(field).map_or("", |f| f.unit);
                format!("{} ({})", with_unit(value, unit), labelled(Some(field)))
            }
            None => labelled(None),
        }
    }
}

/// `v` to four significant digits, as a person's table shows it (`20.01`, `0.0003724`,
/// `1467`).
pub fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return v.to_string();
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

/// The channels of a run as the catalogue reads them, the model's roles resolved.
pub struct Run<'a> {
    /// The model that ran.
    pub model: &'a Model,
    /// Its simulation.
    pub simulation: &'a Simulation,
    roles: Roles<'a>,
    anatomy: Anatomy,
}

impl<'a> Run<'a> {
    /// `simulation` of `model`; an error when the model has no head, which the criteria need.
    pub fn new(model: &'a Model, simulation: &'a Simulation) -> Result<Run<'a>, RunError> {
        let anatomy = model.anatomy().ok_or_else(|| RunError::NoHead {
            model: model.name.clone(),
            needs: "the criteria need",
        })?;
        Ok(Run {
            model,
            simulation,
            roles: Roles::of(model),
            anatomy,
        })
    }

    /// The sample times (s).
    pub fn t(&self) -> &'a [f64] {
        &self.simulation.t
    }

    /// The model's name of `channel`.
    pub fn name(&self, channel: ChannelRef) -> Result<String, RunError> {
        self.roles
            .channel(channel)
            .map_err(|missing| RunError::Lacks {
                model: self.model.name.clone(),
                missing,
            })
    }

    /// The column of the channel called `name`.
    pub fn named(&self, name: &str) -> Result<&'a [f64], RunError> {
        self.simulation
            .column(name)
            .ok_or_else(|| RunError::NoChannel {
                model: Some(self.model.name.clone()),
                channel: name.to_string(),
            })
    }

    /// The column of `channel`.
    pub fn column(&self, channel: ChannelRef) -> Result<&'a [f64], RunError> {
        self.named(&self.name(channel)?)
    }

    /// The columns of `channels`, in order.
    pub fn columns(&self, channels: &[ChannelRef]) -> Result<Vec<&'a [f64]>, RunError> {
        channels.iter().map(|&c| self.column(c)).collect()
    }

    /// The head's anatomy.
    pub fn anatomy(&self) -> &Anatomy {
        &self.anatomy
    }

    /// The values of `channels` (in order) at each root crossing the solver located: the
    /// event, its time (s) and the values; none when any of the channels is filtered, which
    /// smooths the kink away.
    pub fn crossings(
        &self,
        channels: &[ChannelRef],
    ) -> Result<Vec<(usize, f64, Vec<f64>)>, RunError> {
        let names = channels
            .iter()
            .map(|&c| self.name(c))
            .collect::<Result<Vec<_>, _>>()?;
        crossings(self.simulation, &names)
    }
}

/// The values of the channels called `names` (in order) at each root crossing of `sim` that
/// the solver located: the event, its time (s) and the values; none when any of them is
/// filtered, which smooths the kink away.
pub fn crossings(
    sim: &Simulation,
    names: &[String],
) -> Result<Vec<(usize, f64, Vec<f64>)>, RunError> {
    if names.iter().any(|n| sim.filters.contains_key(n)) {
        return Ok(Vec::new());
    }
    let indices = names
        .iter()
        .map(|n| {
            sim.channels
                .iter()
                .position(|c| c.name == *n)
                .ok_or_else(|| RunError::NoChannel {
                    model: None,
                    channel: n.clone(),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(sim
        .instants
        .iter()
        .enumerate()
        .filter_map(|(e, instant)| {
            let values = instant.as_ref()?;
            Some((
                e,
                sim.events[e].t,
                indices.iter().map(|&i| values[i]).collect(),
            ))
        })
        .collect())
}

/// The peak of the channel called `name` in `sim`: its largest and smallest samples with the
/// times they are first attained, or the value at a located root crossing beyond them (the
/// peak on a kink, in continuous time, at the crossing's time).
pub fn channel_peak(sim: &Simulation, name: &str) -> Result<Peak, RunError> {
    let c = sim
        .channels
        .iter()
        .position(|c| c.name == name)
        .ok_or_else(|| RunError::NoChannel {
            model: None,
            channel: name.to_string(),
        })?;
    channel_peak_at(sim, c)
}

/// [`channel_peak`] of channel `c`, an index of `sim.channels`: the extremes the run took of
/// its samples ([`Simulation::extremes`]), then the located crossings beyond them, as
/// [`extreme_at`] takes them over the whole run (the most extreme crossing, the first on a
/// tie, within the span of the samples).
pub fn channel_peak_at(sim: &Simulation, c: usize) -> Result<Peak, RunError> {
    let t = &sim.t;
    let (Some(extremes), Some(&first), Some(&last)) = (sim.extremes(c), t.first(), t.last()) else {
        return Ok(super::peak(&[], &[]));
    };
    let mut peak = Peak {
        max: extremes.max,
        t_max: t[extremes.k_max],
        min: extremes.min,
        t_min: t[extremes.k_min],
    };
    let channel = &sim.channels[c];
    // a flag jumps at its crossing: its value there is neither side's; a filtered channel's
    // kink is smoothed away
    if channel.is_flag() || sim.filters.contains_key(&channel.name) {
        return Ok(peak);
    }
    for (event, instant) in sim.events.iter().zip(&sim.instants) {
        let (Some(values), at) = (instant, event.t) else {
            continue;
        };
        if at >= first && at <= last {
            let v = values[c];
            if v > peak.max {
                (peak.max, peak.t_max) = (v, at);
            }
            if v < peak.min {
                (peak.min, peak.t_min) = (v, at);
            }
        }
    }
    Ok(peak)
}

/// Some entries' numbers in one run, in catalogue order: one per field (one without fields),
/// or `None` where the entry does not occur (`null`). It serialises as `summary.json` holds
/// it: an object of each entry's number, object of fields, or `null`.
#[derive(Clone, Default)]
pub struct Values(pub Vec<(&'static Entry, Option<Vec<f64>>)>);

impl Values {
    /// The numbers of the entry called `key`; `None` when it has none or is not here.
    pub fn numbers(&self, key: &str) -> Option<&[f64]> {
        self.0
            .iter()
            .find(|(e, _)| e.key == key)
            .and_then(|(_, v)| v.as_deref())
    }

    /// The number named `name`: an entry's key (`nic_max`) or `<key>.<field>` (`nkm.max`);
    /// `None` when it is `null` or not here.
    pub fn value(&self, name: &str) -> Option<f64> {
        let (key, field) = match name.split_once('.') {
            Some((key, field)) => (key, Some(field)),
            None => (name, None),
        };
        let (entry, numbers) = self.0.iter().find(|(e, _)| e.key == key)?;
        let numbers = numbers.as_deref()?;
        match field {
            None if entry.fields.is_empty() => numbers.first().copied(),
            Some(field) => {
                let i = entry.fields.iter().position(|f| f.key == field)?;
                numbers.get(i).copied()
            }
            None => None,
        }
    }
}

impl std::fmt::Debug for Values {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_map()
            .entries(self.0.iter().map(|(e, v)| (e.key, v)))
            .finish()
    }
}

impl PartialEq for Values {
    fn eq(&self, other: &Values) -> bool {
        self.0.len() == other.0.len()
            && self
                .0
                .iter()
                .zip(&other.0)
                .all(|((a, x), (b, y))| a.key == b.key && x == y)
    }
}

impl serde::Serialize for Values {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        struct Fields<'a>(&'a [Field], &'a [f64]);
        impl serde::Serialize for Fields<'_> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                let mut map = serializer.serialize_map(Some(self.0.len()))?;
                for (field, value) in self.0.iter().zip(self.1) {
                    map.serialize_entry(field.key, value)?;
                }
                map.end()
            }
        }
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (entry, numbers) in &self.0 {
            match numbers {
                None => map.serialize_entry(entry.key, &None::<f64>)?,
                Some(numbers) if entry.fields.is_empty() => {
                    map.serialize_entry(entry.key, &numbers.first())?
                }
                Some(numbers) => map.serialize_entry(entry.key, &Fields(entry.fields, numbers))?,
            }
        }
        map.end()
    }
}

/// The catalogue's numbers in `run`, those `summary.json` holds under `criteria` and those
/// at its top level.
pub fn measure(run: &Run<'_>) -> Result<(Values, Values), RunError> {
    let (mut criteria, mut summary) = (Values::default(), Values::default());
    for entry in CATALOGUE {
        let numbers = entry.measure(run)?;
        match entry.place {
            Place::Criteria => criteria.0.push((entry, numbers)),
            Place::Summary => summary.0.push((entry, numbers)),
        }
    }
    Ok((criteria, summary))
}

/// Every limit of the catalogue with its entry, in the order `summary.json` lists them: by
/// group, then in catalogue order.
pub fn limits() -> Vec<(&'static Entry, &'static Limit)> {
    let mut all: Vec<(&'static Entry, &'static Limit)> = CATALOGUE
        .iter()
        .flat_map(|e| e.limits.iter().map(move |l| (e, l)))
        .collect();
    // a stable sort keeps the catalogue order within a group
    all.sort_by_key(|(_, l)| l.group);
    all
}

/// The threshold checks of a run whose entries' numbers are `values`.
pub fn thresholds(run: &Run<'_>, values: &[&Values]) -> Result<Vec<Threshold>, RunError> {
    limits()
        .into_iter()
        .map(|(entry, limit)| {
            let measured = match limit.against {
                Against::Value => values
                    .iter()
                    .find_map(|v| v.0.iter().find(|(e, _)| e.key == entry.key))
                    .and_then(|(e, numbers)| e.headline_value(numbers.as_deref()))
                    .unwrap_or(f64::NAN),
                Against::Own { measure, .. } => measure(run)?,
            };
            Ok(Threshold {
                name: limit.name,
                value: limit.value,
                higher_performance_limit: limit.higher_performance,
                unit: limit.unit(entry),
                measured,
                exceeded: measured > limit.value,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::registry::{DEFAULT_MODEL, find};
    use crate::equations::roles::{NECK_AXIAL, NECK_SHEAR};
    use std::collections::BTreeSet;

    fn default_model() -> Model {
        crate::equations::compiled_model(find(DEFAULT_MODEL).unwrap()).unwrap()
    }

    /// A simulation of the default model's channels at times `t`, every channel 0 but those
    /// given, with the head restraint contact `contact` (s).
    fn simulation(
        t: &[f64],
        given: &[(&str, &[f64])],
        contact: (Option<f64>, Option<f64>),
    ) -> Simulation {
        let channels = (find(DEFAULT_MODEL).unwrap().channels)();
        let columns = channels
            .iter()
            .map(|c| {
                given
                    .iter()
                    .find(|(name, _)| *name == c.name)
                    .map_or(vec![0.0; t.len()], |(_, v)| v.to_vec())
            })
            .collect();
        Simulation {
            t: t.to_vec(),
            channels,
            columns,
            contact,
            events: Vec::new(),
            instants: Vec::new(),
            roots: Vec::new(),
            stats: Default::default(),
            wall_ms: 0.0,
            options: Default::default(),
            filters: Default::default(),
            extremes: Vec::new(),
        }
    }

    fn value(model: &Model, sim: &Simulation, key: &str) -> Option<Vec<f64>> {
        entry(key)
            .unwrap()
            .measure(&Run::new(model, sim).unwrap())
            .unwrap()
    }

    #[test]
    fn the_catalogue_is_consistent() {
        let keys: BTreeSet<&str> = CATALOGUE.iter().map(|e| e.key).collect();
        assert_eq!(keys.len(), CATALOGUE.len(), "keys are unique");
        let names: BTreeSet<&str> = limits().iter().map(|(_, l)| l.name).collect();
        assert_eq!(names.len(), limits().len(), "threshold names are unique");
        for e in CATALOGUE {
            // what is differentiated is an extreme of a series
            assert_eq!(
                e.envelope != Envelope::NotDifferentiated,
                e.series.is_some(),
                "{}",
                e.key
            );
            if matches!(e.compute, Compute::Extreme) {
                assert!(e.series.is_some() && e.fields.is_empty(), "{}", e.key);
            }
            if let Some(h) = e.headline {
                assert!(e.field(h).is_some(), "{}: headline {h}", e.key);
            }
            assert_eq!(e.fields.is_empty(), !e.unit.is_empty(), "{}", e.key);
            let fields: BTreeSet<&str> = e.fields.iter().map(|f| f.key).collect();
            assert_eq!(fields.len(), e.fields.len(), "{}", e.key);
            if let Some(s) = e.series {
                assert!(
                    s.absolute.iter().all(|&i| i < s.channels.len()),
                    "{}",
                    e.key
                );
            }
            for l in e.limits {
                assert!(!l.source.is_empty(), "{}", l.name);
                if let Some(full) = l.higher_performance {
                    assert!(full < l.value, "{}: {full} then {}", l.name, l.value);
                }
            }
        }
        // the keys a summary's peak object has are the statistics'
        let peak = serde_json::to_value(Peak {
            max: 1.0,
            t_max: 2.0,
            min: 3.0,
            t_min: 4.0,
        })
        .unwrap();
        let keys: BTreeSet<&str> = peak
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(keys, PEAKS.iter().map(|p| p.key).collect());
        for p in PEAKS {
            assert_eq!(
                peak[p.key].as_f64(),
                Some((p.value)(&Peak {
                    max: 1.0,
                    t_max: 2.0,
                    min: 3.0,
                    t_min: 4.0,
                }))
            );
        }
    }

    /// A peak on a kink: the value at a located root crossing replaces the sampled one when it
    /// is beyond every sample of the window, at the crossing's time; not when it lies outside
    /// the window's span, nor for a filtered channel or a flag.
    #[test]
    fn a_crossing_beyond_the_samples_is_the_peak() {
        let x = [0.0, 2.0, 5.0, 4.0, 1.0];
        let t = [0.0, 0.1, 0.2, 0.3, 0.4];
        let at = |crossings: &[(usize, f64, f64)], range: Range<usize>| {
            extreme_at(Envelope::Maximum, &x, range, &t, crossings)
        };
        assert_eq!(at(&[], 0..5), Some((At::Sample(2), 5.0, 0.2)));
        // beyond the samples: the crossing (the most extreme of two)
        assert_eq!(
            at(&[(0, 0.25, 5.5), (1, 0.27, 6.0)], 0..5),
            Some((At::Crossing(1), 6.0, 0.27))
        );
        // not beyond: the sample (a tie keeps the sample)
        assert_eq!(at(&[(0, 0.25, 5.0)], 0..5), Some((At::Sample(2), 5.0, 0.2)));
        // outside the window's span of samples
        assert_eq!(at(&[(0, 0.35, 9.0)], 0..3), Some((At::Sample(2), 5.0, 0.2)));
        let min = extreme_at(Envelope::Minimum, &x, 1..5, &t, &[(0, 0.15, -1.0)]);
        assert_eq!(min, Some((At::Crossing(0), -1.0, 0.15)));

        let model = default_model();
        let mut sim = simulation(
            &t,
            &[
                ("moment_oc", &x),
                ("hr_contact", &[0.0, 1.0, 1.0, 1.0, 0.0]),
            ],
            (None, None),
        );
        sim.events = vec![crate::solve::RootEvent {
            t: 0.25,
            root: 0,
            rising: true,
        }];
        sim.roots = vec!["head_restraint".into()];
        let mut instant = vec![0.0; sim.channels.len()];
        let moment = sim
            .channels
            .iter()
            .position(|c| c.name == "moment_oc")
            .unwrap();
        let flag = sim
            .channels
            .iter()
            .position(|c| c.name == "hr_contact")
            .unwrap();
        (instant[moment], instant[flag]) = (7.0, 3.0);
        sim.instants = vec![Some(instant)];
        let peak = channel_peak(&sim, "moment_oc").unwrap();
        assert_eq!(
            (peak.max, peak.t_max, peak.min, peak.t_min),
            (7.0, 0.25, 0.0, 0.0)
        );
        assert_eq!(channel_peak(&sim, "hr_contact").unwrap().max, 1.0);
        // the criteria see the crossing too: Nkm at 7 N·m is 7/88.1 in flexion-anterior
        let run = Run::new(&model, &sim).unwrap();
        let nkm = entry("nkm").unwrap().measure(&run).unwrap().unwrap();
        assert_eq!((nkm[0], nkm[4]), (7.0 / 88.1, 7.0 / 88.1));
        // filtered, the channel keeps its sampled peak
        sim.filters
            .insert("moment_oc".into(), crate::signal::CfcClass::Cfc60);
        let peak = channel_peak(&sim, "moment_oc").unwrap();
        assert_eq!((peak.max, peak.t_max), (5.0, 0.2));
    }

    /// The peak of a channel as it was computed before the run took its extremes while
    /// filling the columns: a scan of the column, then [`extreme_at`] over the crossings.
    fn peak_by_scanning(sim: &Simulation, name: &str) -> Peak {
        let x = sim.column(name).unwrap();
        let t = &sim.t;
        let mut peak = crate::criteria::peak(t, x);
        let flag = sim.channels.iter().any(|c| c.name == name && c.is_flag());
        let crossings: Vec<(usize, f64, f64)> = if flag {
            Vec::new()
        } else {
            crossings(sim, &[name.to_string()])
                .unwrap()
                .into_iter()
                .map(|(e, at, v)| (e, at, v[0]))
                .collect()
        };
        let whole = 0..t.len();
        if let Some((_, v, at)) = extreme_at(Envelope::Maximum, x, whole.clone(), t, &crossings) {
            (peak.max, peak.t_max) = (v, at);
        }
        if let Some((_, v, at)) = extreme_at(Envelope::Minimum, x, whole, t, &crossings) {
            (peak.min, peak.t_min) = (v, at);
        }
        peak
    }

    /// Every channel's peak from the extremes taken while the columns were filled is the one
    /// a scan of the columns finds, to the bit: unfiltered (where crossings decide peaks on
    /// kinks), filtered, and in a run whose head never touches the restraint.
    #[test]
    fn peaks_from_the_fill_are_those_of_a_scan() {
        use crate::simulate::{self, ChannelFilter};
        let bits = |p: Peak| [p.max, p.t_max, p.min, p.t_min].map(f64::to_bits);
        let mut far = default_model();
        far.head_restraint.as_mut().unwrap().backset = 0.5;
        let filters: Vec<ChannelFilter> = vec!["all=180".parse().unwrap()];
        let mut on_crossings = 0;
        for (model, filters) in [
            (default_model(), &[][..]),
            (default_model(), &filters[..]),
            (far, &[][..]),
        ] {
            let prepared = crate::equations::Prepared::new(model, true).unwrap();
            let sim = simulate::simulate_filtered(&prepared, &Default::default(), filters).unwrap();
            assert!(!sim.extremes.is_empty());
            for (c, channel) in sim.channels.iter().enumerate() {
                let new = channel_peak_at(&sim, c).unwrap();
                let old = peak_by_scanning(&sim, &channel.name);
                assert_eq!(bits(new), bits(old), "{}: {new:?} {old:?}", channel.name);
                let sampled = crate::criteria::peak(&sim.t, &sim.columns[c]);
                on_crossings += usize::from(bits(new) != bits(sampled));
            }
        }
        // some peaks sit on a kink, so the crossings were taken
        assert!(on_crossings > 0);
    }

    /// An extreme is the first sample that attains it; a minimum is the smallest.
    #[test]
    fn extremes_are_first_attained() {
        let x = [1.0, 3.0, -2.0, 3.0, -2.0];
        assert_eq!(extreme(Envelope::Maximum, &x, 0..5), Some(1));
        assert_eq!(extreme(Envelope::Minimum, &x, 0..5), Some(2));
        assert_eq!(extreme(Envelope::Maximum, &x, 2..5), Some(3));
        assert_eq!(extreme(Envelope::Minimum, &x, 3..5), Some(4));
        assert_eq!(extreme(Envelope::Maximum, &x, 2..2), None);
        assert_eq!(extreme(Envelope::NotDifferentiated, &x, 0..5), None);
    }

    #[test]
    fn rebound_is_the_largest_forward_velocity_after_the_most_rearward_head() {
        let model = default_model();
        let t = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
        // (head_cg_x, head_cg_vx, expected)
        type Case = ([f64; 6], [f64; 6], f64);
        let cases: &[Case] = &[
            // Min x = -0.05 first at index 2 (tie at 3); max vx over [2..]
            // = max(-0.3, 0.1, 0.8, 0.6) = 0.8; the 5.0 at index 0 is before
            // the most rearward sample and is ignored.
            (
                [0.0, -0.02, -0.05, -0.05, -0.03, 0.0],
                [5.0, -0.5, -0.3, 0.1, 0.8, 0.6],
                0.8,
            ),
            // Most rearward at the last sample: only its velocity counts.
            (
                [0.0, -0.1, -0.2, -0.3, -0.4, -0.5],
                [3.0, 2.0, 2.0, 2.0, 2.0, -1.0],
                -1.0,
            ),
            // Most rearward at the first sample: the whole run.
            (
                [-1.0, 0.0, 0.5, 0.5, 0.5, 0.5],
                [0.0, 2.0, 1.5, 1.0, 1.0, 1.0],
                2.0,
            ),
        ];
        for (x, vx, want) in cases {
            let sim = simulation(&t, &[("head_cg_x", x), ("head_cg_vx", vx)], (None, None));
            assert_eq!(value(&model, &sim, "rebound_velocity"), Some(vec![*want]));
        }
    }

    #[test]
    fn t1_acceleration_and_head_rotation() {
        let model = default_model();
        let t = [0.0, 0.1, 0.2, 0.3];
        // a_v + ẍ: [0, 98.1 - 49.05, 49.05 + 49.05, 0 - 10] = [0, 49.05, 98.1, -10]:
        // max 98.1 m/s² / 9.81 = 10 g.
        let sim = simulation(
            &t,
            &[
                ("pulse", &[0.0, 98.1, 49.05, 0.0]),
                ("t1_ax", &[0.0, -49.05, 49.05, -10.0]),
                ("head_to_t1_rotation", &[3.0, -12.5, 4.0, -12.5]),
            ],
            (None, None),
        );
        let g = value(&model, &sim, "t1_acc_max_g").unwrap()[0];
        assert!((g - 10.0).abs() < 1e-12, "{g}");
        assert_eq!(
            value(&model, &sim, "head_to_t1_rotation_min_deg"),
            Some(vec![-12.5])
        );
        // signed, not magnitude: [-98.1, -9.81] -> max -1 g
        let sim = simulation(
            &t[..2],
            &[("pulse", &[-98.1, 0.0]), ("t1_ax", &[0.0, -9.81])],
            (None, None),
        );
        let g = value(&model, &sim, "t1_acc_max_g").unwrap()[0];
        assert!((g + 1.0).abs() < 1e-12, "{g}");
    }

    /// The upper neck loads in SAE J211 signs (`shear_oc` and `axial_oc` as the export writes
    /// them, each +1), over the NIC window: to the end of contact, or 150 ms without.
    #[test]
    fn upper_neck_loads_over_the_nic_window() {
        let model = default_model();
        let t = [0.0, 0.05, 0.1, 0.15, 0.2];
        let shear = [-30.0, 120.0, 80.0, 40.0, 500.0];
        let axial = [-45.0, 10.0, 300.0, -20.0, 900.0];
        let given: [(&str, &[f64]); 2] = [("shear_oc", &shear), ("axial_oc", &axial)];
        // without contact, to 150 ms: the 500 N and 900 N at 200 ms are outside
        let sim = simulation(&t, &given, (None, None));
        assert_eq!(
            value(&model, &sim, "upper_neck_shear_max"),
            Some(vec![120.0])
        );
        assert_eq!(
            value(&model, &sim, "upper_neck_tension_max"),
            Some(vec![300.0])
        );
        // contact from 40 ms to 60 ms: the window ends at 60 ms
        let sim = simulation(&t, &given, (Some(0.04), Some(0.06)));
        assert_eq!(
            value(&model, &sim, "upper_neck_shear_max"),
            Some(vec![120.0])
        );
        assert_eq!(
            value(&model, &sim, "upper_neck_tension_max"),
            Some(vec![10.0])
        );
        // contact to the end of the run: the whole run
        let sim = simulation(&t, &given, (Some(0.04), None));
        assert_eq!(
            value(&model, &sim, "upper_neck_shear_max"),
            Some(vec![500.0])
        );
        // the signs are those of the ISO-MME export's upper neck channels
        let codes = crate::measured::iso_channels(&model);
        let sign = |product: &str| codes.iter().find(|c| c.product == product).unwrap().sign;
        assert_eq!(
            (sign("shear_oc"), sign("axial_oc")),
            (NECK_SHEAR.sign, NECK_AXIAL.sign)
        );
    }

    #[test]
    fn thresholds_compare_strictly() {
        let model = default_model();
        let t = [0.0, 0.05, 0.1];
        // NIC = 0.2·a_rel + v_rel²: with v_rel = 0 and a_rel = 5·NIC
        let nic = |nic: f64| [0.0, 5.0 * nic, 0.0];
        let thresholds_of = |given: &[(&str, &[f64])]| {
            let sim = simulation(&t, given, (None, None));
            let run = Run::new(&model, &sim).unwrap();
            let (criteria, measures) = measure(&run).unwrap();
            thresholds(&run, &[&criteria, &measures]).unwrap()
        };
        let find = |th: &[Threshold], name: &str| *th.iter().find(|x| x.name == name).unwrap();
        // exactly at 15 m²/s²: not exceeded; above: exceeded
        let th = thresholds_of(&[("t1_ax", &nic(15.0))]);
        assert!(!find(&th, "NIC").exceeded);
        assert!((find(&th, "NIC").measured - 15.0).abs() < 1e-12);
        let th = thresholds_of(&[("t1_ax", &nic(20.0))]);
        let (boström, medium, high) = (
            find(&th, "NIC"),
            find(&th, "NIC, Euro NCAP medium pulse"),
            find(&th, "NIC, Euro NCAP high pulse"),
        );
        assert!(boström.exceeded && !medium.exceeded && !high.exceeded);
        assert_eq!(
            (medium.higher_performance_limit, medium.value),
            (Some(11.0), 24.0)
        );
        assert_eq!(
            (high.higher_performance_limit, high.value),
            (Some(13.0), 23.0)
        );
        assert_eq!(boström.higher_performance_limit, None);
        // the OC extension moment: the most negative moment's magnitude, 0 without extension
        let th = thresholds_of(&[("moment_oc", &[10.0, -50.0, 3.0])]);
        let extension = find(&th, "OC extension moment");
        assert_eq!(
            (extension.measured, extension.exceeded, extension.unit),
            (50.0, true, "N*m")
        );
        let th = thresholds_of(&[("moment_oc", &[10.0, 1.0, 3.0])]);
        assert_eq!(find(&th, "OC extension moment").measured, 0.0);
        // Nkm against 1: |Fx|/845 + |My|/88.1 = 845/845 + 88.1/88.1 = 2
        let th = thresholds_of(&[
            ("shear_oc", &[0.0, 845.0, 0.0]),
            ("moment_oc", &[0.0, 88.1, 0.0]),
        ]);
        let nkm = find(&th, "Nkm");
        assert!((nkm.measured - 2.0).abs() < 1e-12 && nkm.exceeded && nkm.unit == "1");
        // the Euro NCAP neck limits: 200 N of shear is past the medium pulse's 190 N only
        let th = thresholds_of(&[("shear_oc", &[0.0, 200.0, 0.0])]);
        assert!(find(&th, "upper neck shear +Fx, Euro NCAP medium pulse").exceeded);
        assert!(!find(&th, "upper neck shear +Fx, Euro NCAP high pulse").exceeded);
        // the order: the published thresholds, then each pulse's
        let names: Vec<&str> = th.iter().map(|x| x.name).collect();
        assert_eq!(
            names,
            [
                "NIC",
                "Nkm",
                "OC extension moment",
                "NIC, Euro NCAP medium pulse",
                "upper neck shear +Fx, Euro NCAP medium pulse",
                "upper neck tension Fz, Euro NCAP medium pulse",
                "NIC, Euro NCAP high pulse",
                "upper neck shear +Fx, Euro NCAP high pulse",
                "upper neck tension Fz, Euro NCAP high pulse",
            ]
        );
    }

    /// A NaN measured value is not exceeded.
    #[test]
    fn a_nan_is_not_exceeded() {
        let model = default_model();
        // no sample in the NIC window (the run starts after 150 ms)
        let sim = simulation(&[0.2, 0.3], &[], (None, None));
        let run = Run::new(&model, &sim).unwrap();
        let (criteria, measures) = measure(&run).unwrap();
        assert!(criteria.value("nic_max").is_some_and(f64::is_nan));
        let th = thresholds(&run, &[&criteria, &measures]).unwrap();
        let nic = th.iter().find(|x| x.name == "NIC").unwrap();
        assert!(nic.measured.is_nan() && !nic.exceeded);
    }

    #[test]
    fn values_serialise_as_summary_json_holds_them() {
        let model = default_model();
        let sim = simulation(&[0.0, 0.1], &[("t1_ax", &[0.0, 10.0])], (Some(0.05), None));
        let run = Run::new(&model, &sim).unwrap();
        let (criteria, measures) = measure(&run).unwrap();
        let json = serde_json::to_value(&criteria).unwrap();
        let keys: Vec<&str> = json
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        let mut expected: Vec<&str> = CATALOGUE
            .iter()
            .filter(|e| e.place == Place::Criteria)
            .map(|e| e.key)
            .collect();
        expected.sort_unstable();
        assert_eq!(keys, expected);
        assert_eq!(json["hrc_start_ms"], 50.0);
        assert_eq!(json["hrc_end_ms"], serde_json::Value::Null);
        assert_eq!(json["nkm"]["nfa"], 0.0);
        assert_eq!(criteria.value("nkm.max"), Some(0.0));
        assert_eq!(criteria.value("nkm"), None);
        assert_eq!(criteria.value("hrc_end_ms"), None);
        let json = serde_json::to_value(&measures).unwrap();
        // no qualifying sample: no S-shape
        assert_eq!(json["s_shape"], serde_json::Value::Null);
        assert_eq!(json["ramping"]["max_rise_m"], 0.0);
    }

    #[test]
    fn text_is_four_significant_digits() {
        assert_eq!(significant(20.0123), "20.01");
        assert_eq!(significant(0.000372), "0.0003720");
        assert_eq!(significant(0.0003724), "0.0003724");
        assert_eq!(significant(1467.3), "1467");
        assert_eq!(significant(-28.364), "-28.36");
        assert_eq!(significant(0.0), "0");
        let plain = |u: &str| u.to_string();
        let nkm = entry("nkm").unwrap();
        assert_eq!(
            nkm.text(Some(&[0.5, 0.0, 0.25, 0.125, 0.5]), &plain, "OC"),
            "0.5000 1 (NFA 0.5000 1, NEA 0 1, NFP 0.2500 1, NEP 0.1250 1)"
        );
        let shape = entry("s_shape").unwrap();
        assert_eq!(
            shape.text(Some(&[66.9, 98.5, 7.535, -16.4]), &plain, "OC"),
            "start 66.90 ms, end 98.50 ms, OC flexion up to 7.535 deg, lower neck down to -16.40 deg"
        );
        assert_eq!(shape.text(None, &plain, "OC"), "none");
    }

    /// `docs/outputs.md` holds the catalogue's tables between markers; with
    /// `WHIPLASH_BLESS_DOCS=1` the test writes them there.
    #[test]
    fn docs_outputs_md_holds_the_catalogues_tables() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/outputs.md");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut updated = text.clone();
        let mut stale = Vec::new();
        for name in MARKDOWN_TABLES {
            let open = format!("<!-- catalogue: {name} -->\n");
            let close = "<!-- end catalogue -->";
            let start = updated
                .find(&open)
                .unwrap_or_else(|| panic!("docs/outputs.md has no `{}`", open.trim()))
                + open.len();
            let end = start + updated[start..].find(close).unwrap();
            let table = markdown(name).unwrap();
            if updated[start..end] != table {
                stale.push(name);
                updated.replace_range(start..end, &table);
            }
        }
        if !stale.is_empty() && std::env::var_os("WHIPLASH_BLESS_DOCS").is_some() {
            std::fs::write(&path, &updated).unwrap();
            return;
        }
        assert!(
            stale.is_empty(),
            "docs/outputs.md's catalogue tables {stale:?} differ from the catalogue; rerun with \
             WHIPLASH_BLESS_DOCS=1 to write them"
        );
    }
}
