//! One simulation: a prepared model integrated over its scenario and every channel sampled on
//! its grid.

use crate::equations::prepare::Prepared;
use crate::equations::{BaseInput, ChannelInfo};
use crate::error::RunError;
use crate::scenario::t1::T1Drive;
use crate::signal::{CfcClass, cfc_filter};
use crate::solve::{self, SolverOptions, SolverStats};
use std::collections::BTreeMap;

/// The sampled result of one simulation.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Channel names, units and whether auxiliary, in column order.
    pub channels: Vec<crate::equations::dynamics::ChannelInfo>,
    /// One column per channel, one value per sample; empty for a channel the run did not keep
    /// ([`simulate_kept`]), whose peaks [`Simulation::extremes`] still has.
    pub columns: Vec<Vec<f64>>,
    /// Exact times of first head restraint touch and release (s), from root finding.
    pub contact: (Option<f64>, Option<f64>),
    /// Every root crossing (a spring changing side, the head restraint touched or left), in
    /// time order; `root` indexes [`Simulation::roots`].
    pub events: Vec<crate::solve::RootEvent>,
    /// Every channel at each crossing of `events`, in its order, when the solver located the
    /// crossing (it restarts at roots, the default): the channels at the crossing's exact time,
    /// unfiltered, where a peak that sits on the kink has its value in continuous time.
    /// `None` for a crossing only seen between two samples.
    pub instants: Vec<Option<Vec<f64>>>,
    /// The names of the model's root functions.
    pub roots: Vec<String>,
    /// Solver statistics.
    pub stats: SolverStats,
    /// Wall time of the solve and the channels (ms).
    pub wall_ms: f64,
    /// The solver options used.
    pub options: SolverOptions,
    /// The CFC filter each filtered channel had, by channel name; empty when unfiltered.
    pub filters: BTreeMap<String, CfcClass>,
    /// The extremes of each column as it is, taken while the columns were filled and again
    /// for each column [`filter`] changes; empty for a simulation built otherwise, whose
    /// columns [`Simulation::extremes`] then scans.
    pub(crate) extremes: Vec<Extremes>,
}

impl Simulation {
    /// The column of channel `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.columns[i].as_slice())
            // a column the run did not keep is no column
            .filter(|column| column.len() == self.t.len())
    }

    /// The extremes of the column of channel `c` (an index of [`Simulation::channels`]):
    /// those taken while it was filled, else from a scan of it; `None` for an empty column.
    pub fn extremes(&self, c: usize) -> Option<Extremes> {
        match self.extremes.get(c) {
            Some(&extremes) => Some(extremes),
            None => Extremes::of(&self.columns[c]),
        }
    }
}

/// The largest and smallest sample of a column and the first samples that attain them, as
/// [`criteria::peak`](crate::criteria::peak) finds them (a later sample replaces one only when
/// strictly beyond it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes {
    /// The largest sample, in the channel's unit.
    pub max: f64,
    /// The index of the first sample that attains `max`.
    pub k_max: usize,
    /// The smallest sample, in the channel's unit.
    pub min: f64,
    /// The index of the first sample that attains `min`.
    pub k_min: usize,
}

impl Extremes {
    /// The extremes of the first sample `v`.
    fn first(v: f64) -> Extremes {
        Extremes {
            max: v,
            k_max: 0,
            min: v,
            k_min: 0,
        }
    }

    /// Sample `k` of value `v` taken in, after those before it.
    #[inline]
    fn take(&mut self, k: usize, v: f64) {
        if v > self.max {
            (self.max, self.k_max) = (v, k);
        }
        if v < self.min {
            (self.min, self.k_min) = (v, k);
        }
    }

    /// The extremes of `column`; `None` when it is empty.
    pub fn of(column: &[f64]) -> Option<Extremes> {
        let mut extremes = Extremes::first(*column.first()?);
        for (k, &v) in column.iter().enumerate().skip(1) {
            extremes.take(k, v);
        }
        Some(extremes)
    }
}

/// The columns being filled from blocks of rows (a row per sample, a value per channel), the
/// extremes and the first non-finite sample of each taken in the same pass.
///
/// Each row updates every channel's running largest and smallest value at once (side by side,
/// which the compiler vectorises) while it is in cache; where a block raised a channel's
/// largest value, its sample is the first of the block's values equal to it, which is the
/// sample a scan replacing only on a strictly larger value keeps. Keeping the index in the
/// row loop, or scanning each column with it, cost five times the move of the values.
struct Fill {
    columns: Vec<Vec<f64>>,
    /// Whether each channel's column is kept (its extremes are taken either way).
    keep: Vec<bool>,
    max: Vec<f64>,
    k_max: Vec<usize>,
    min: Vec<f64>,
    k_min: Vec<usize>,
    /// The running extremes before the block being taken.
    max_before: Vec<f64>,
    min_before: Vec<f64>,
    /// NaN once a channel has had a value that is not finite (v·0 is NaN then, ±0 else).
    finite: Vec<f64>,
    non_finite: Vec<Option<usize>>,
    /// Samples taken so far.
    taken: usize,
}

impl Fill {
    /// Columns of `samples` samples for `channels` channels, each kept.
    #[cfg(test)]
    fn new(channels: usize, samples: usize) -> Fill {
        Fill::keeping(vec![true; channels], samples)
    }

    /// Columns of `samples` samples for the channels `keep` says, the extremes of every one.
    fn keeping(keep: Vec<bool>, samples: usize) -> Fill {
        let channels = keep.len();
        Fill {
            columns: keep
                .iter()
                .map(|&kept| Vec::with_capacity(if kept { samples } else { 0 }))
                .collect(),
            keep,
            max: vec![0.0; channels],
            k_max: vec![0; channels],
            min: vec![0.0; channels],
            k_min: vec![0; channels],
            max_before: vec![0.0; channels],
            min_before: vec![0.0; channels],
            finite: vec![0.0; channels],
            non_finite: vec![None; channels],
            taken: 0,
        }
    }

    /// The rows of `block` (`nc` values each, `nc` the number of channels) taken onto the
    /// columns, while the block is in cache.
    fn take(&mut self, block: &[f64], nc: usize) {
        if nc == 0 || block.len() < nc {
            return;
        }
        if self.taken == 0 {
            // the first sample starts every channel's extremes, as `criteria::peak` does
            self.max.copy_from_slice(&block[..nc]);
            self.min.copy_from_slice(&block[..nc]);
        }
        self.max_before.copy_from_slice(&self.max);
        self.min_before.copy_from_slice(&self.min);
        let (max, min, finite) = (
            &mut self.max[..nc],
            &mut self.min[..nc],
            &mut self.finite[..nc],
        );
        for row in block.chunks_exact(nc) {
            for (((&v, max), min), finite) in row[..nc]
                .iter()
                .zip(max.iter_mut())
                .zip(min.iter_mut())
                .zip(finite.iter_mut())
            {
                *max = if v > *max { v } else { *max };
                *min = if v < *min { v } else { *min };
                *finite += v * 0.0;
            }
        }
        let start = self.taken;
        for (c, column) in self.columns.iter_mut().enumerate() {
            let values = block.chunks_exact(nc).map(|row| row[c]);
            if self.keep[c] {
                column.extend(values.clone());
            }
            let first = |x: f64| values.clone().position(|v| v == x).map_or(0, |k| start + k);
            if self.max[c] > self.max_before[c] {
                self.k_max[c] = first(self.max[c]);
            }
            if self.min[c] < self.min_before[c] {
                self.k_min[c] = first(self.min[c]);
            }
            if self.finite[c].is_nan() && self.non_finite[c].is_none() {
                self.non_finite[c] = values
                    .clone()
                    .position(|v| !v.is_finite())
                    .map(|k| start + k);
            }
        }
        self.taken += block.len() / nc;
    }

    /// Each channel's extremes.
    fn extremes(&self) -> Vec<Extremes> {
        if self.taken == 0 {
            return Vec::new();
        }
        (0..self.columns.len())
            .map(|c| Extremes {
                max: self.max[c],
                k_max: self.k_max[c],
                min: self.min[c],
                k_min: self.k_min[c],
            })
            .collect()
    }
}

/// The sample grid of a scenario: `t_k = k / rate` for `k = 0..=duration·rate`.
pub fn sample_grid(duration: f64, sample_rate: f64) -> Vec<f64> {
    let samples = (duration * sample_rate + 1e-9).floor() as usize;
    (0..=samples).map(|k| k as f64 / sample_rate).collect()
}

/// What drives a run: the seat's pulse, or the T1 motion of its scenario.
pub(crate) enum Drive<'m> {
    /// The pulse a_v(t), the base input's `a_x`.
    Pulse(&'m whiplash_spec::model::Pulse),
    /// T1's motion.
    T1(T1Drive),
}

impl Drive<'_> {
    /// The drive of `model`: its T1 motion when it has one, else its pulse.
    pub(crate) fn of(model: &whiplash_spec::Model) -> Drive<'_> {
        match &model.scenario.t1_motion {
            Some(motion) => Drive::T1(T1Drive::new(motion, model.links[0].angle)),
            None => Drive::Pulse(&model.pulse),
        }
    }

    /// The base input at t (s).
    pub(crate) fn at(&self, t: f64) -> BaseInput {
        match self {
            Drive::Pulse(pulse) => BaseInput {
                a_x: pulse.acceleration(t),
                t,
                ..BaseInput::default()
            },
            Drive::T1(drive) => drive.at(t),
        }
    }

    /// The rate of the pulse (m/s³) at t (s), which the seat-driven equations' tangents take
    /// along time.
    pub(crate) fn jerk(&self, t: f64) -> f64 {
        match self {
            Drive::Pulse(pulse) => pulse.jerk(t),
            Drive::T1(drive) => drive.rate(t).a_x,
        }
    }

    /// The rate of the base input at t (s), which the tangents of the equations driven at T1
    /// take along time (the seat-driven ones read [`Drive::jerk`]), its time's rate one.
    pub(crate) fn rate(&self, t: f64) -> BaseInput {
        match self {
            Drive::Pulse(pulse) => BaseInput {
                a_x: pulse.jerk(t),
                t: 1.0,
                ..BaseInput::default()
            },
            Drive::T1(drive) => drive.rate(t),
        }
    }

    /// The kinks of the base input (s).
    fn kinks(&self) -> Vec<f64> {
        match self {
            Drive::Pulse(pulse) => pulse.breakpoints(),
            Drive::T1(drive) => drive.breakpoints(),
        }
    }
}

/// The index of the first link integrated: past the prescribed links of a run driven at T1
/// (those below its lower-neck pivot), else 0.
pub(crate) fn first_free_link(model: &whiplash_spec::Model) -> usize {
    match model.scenario.t1_motion {
        Some(_) => model
            .anatomy()
            .and_then(|a| a.lower_neck_pivot)
            .unwrap_or(0),
        None => 0,
    }
}

/// The state a run starts from: the posture's angles (rad) of the links it integrates, at
/// rest, then the first-order states' initial values z₀ at the run's parameters
/// ([`crate::equations::Dynamics::initial_states`]); `dynamics` are the model's equations.
pub(crate) fn initial_state(
    model: &whiplash_spec::Model,
    dynamics: &dyn crate::equations::Dynamics,
) -> Vec<f64> {
    let free = &model.links[first_free_link(model)..];
    let n = free.len();
    let mut y0 = vec![0.0; dynamics.layout().state_len()];
    for (i, link) in free.iter().enumerate() {
        y0[i] = link.angle;
    }
    dynamics.initial_states(&mut y0[2 * n..]);
    y0
}

/// How many output intervals a segment of a T1 motion must be long for a kink at its end to
/// be a stop: the solver's steps are bounded by a twentieth of the shortest interval between
/// stop times (`solve::grid::Stops`), so a stop never bounds them below one output interval.
pub(crate) const T1_COARSE_INTERVALS: f64 = 20.0;

/// The kinks of the pulse or of the T1 motion inside the run (s), the integrator's stop times,
/// no two closer than one output interval h = 1 / `scenario.sample_rate` (nor closer than h to
/// the run's start or end); with [`SolverOptions::stop_at_every_kink`], every kink so spaced.
///
/// A table is linear between its samples, so each sample is a kink: a jump of the jerk, with
/// q̈ continuous across it. A kink is a stop time where the table is coarse, with a segment at
/// least h long on one side of it. Kinks between two shorter segments lie in a densely
/// sampled stretch (a measured pulse at 500 kHz): the error-controlled steps integrate across
/// them, the pulse still evaluated exactly between its samples, instead of stopping at each
/// (which bounded the step by a twentieth of the sample spacing and ran out of steps). Of
/// kinks closer together than h, the first is kept.
///
/// A T1 motion is coarse where a segment on one side of a kink is at least
/// [`T1_COARSE_INTERVALS`] output intervals long. A measured motion (the NBDL tests, 0.5 ms
/// apart at a 0.1 ms output interval) is integrated across: stopping at each of its samples
/// bounded the step by 25 µs, where the error control, across the same kinks, takes 55 µs on
/// average (14 321 steps of a run down to 5 426), with every peak and rating within 0.1 % of a
/// solve at rtol 1e-10 stopping at every sample (tested).
pub(crate) fn breakpoints(model: &whiplash_spec::Model, options: &SolverOptions) -> Vec<f64> {
    let h = 1.0 / model.scenario.sample_rate;
    // the samples of a grid at h are h apart but for rounding
    let at_least = |gap: f64, span: f64| gap >= span * (1.0 - 1e-6);
    let at_least_h = |gap: f64| at_least(gap, h);
    let drive = Drive::of(model);
    let coarse_from = match (&drive, options.stop_at_every_kink) {
        (_, true) => 0.0,
        (Drive::Pulse(_), false) => h,
        (Drive::T1(_), false) => T1_COARSE_INTERVALS * h,
    };
    let kinks = drive.kinks();
    // a T1 motion's kinks are its inner samples: its first (at 0) and last sample bound the
    // segments at either end
    let (start, end) = match &drive {
        Drive::Pulse(_) => (f64::NEG_INFINITY, f64::INFINITY),
        Drive::T1(motion) => (0.0, motion.end()),
    };
    let at = |i: usize| kinks.get(i).copied().unwrap_or(end);
    let mut stops: Vec<f64> = Vec::new();
    for (i, &kink) in kinks.iter().enumerate() {
        let before = kink - i.checked_sub(1).map_or(start, |j| kinks[j]);
        let coarse = at_least(before, coarse_from) || at_least(at(i + 1) - kink, coarse_from);
        let previous = stops.last().copied().unwrap_or(0.0);
        if coarse && at_least_h(kink - previous) && at_least_h(model.scenario.duration - kink) {
            stops.push(kink);
        }
    }
    stops
}

/// A failed solve of a run driven by a table pulse, the pulse named: its samples are the
/// likeliest cause (too dense, too noisy, too large).
pub(crate) fn named_pulse(model: &whiplash_spec::Model, error: solve::SolveError) -> RunError {
    if model.scenario.t1_motion.is_some() {
        // the pulse does not drive a run driven at T1
        return RunError::Solve(error);
    }
    match &model.pulse {
        whiplash_spec::model::Pulse::Table { points, .. }
            if !matches!(error, solve::SolveError::InvalidInput(_)) && points.len() >= 2 =>
        {
            let (start, end) = (points[0].0, points[points.len() - 1].0);
            RunError::TablePulse {
                samples: points.len(),
                start,
                end,
                spacing: (end - start) / (points.len() - 1) as f64,
                source: error,
            }
        }
        _ => RunError::Solve(error),
    }
}

/// [`simulate`], then the channels CFC-filtered as `filters` say ([`filter`]), as every
/// command that takes `--cfc` runs a model.
pub fn simulate_filtered(
    prepared: &Prepared,
    options: &SolverOptions,
    filters: &[ChannelFilter],
) -> Result<Simulation, RunError> {
    let mut simulation = simulate(prepared, options)?;
    filter(&mut simulation, filters)?;
    Ok(simulation)
}

/// [`simulate_filtered`] keeping the columns of the channels `kept` names and of those
/// `filters` filter, the others' peaks only (their columns empty): what a sweep's row needs,
/// `kept` the channels its criteria read (`criteria::catalogue::channels_read`).
pub fn simulate_kept(
    prepared: &Prepared,
    options: &SolverOptions,
    filters: &[ChannelFilter],
    kept: &std::collections::BTreeSet<String>,
) -> Result<Simulation, RunError> {
    let channels = &prepared.dynamics.layout().channels;
    let filtered = filter_classes(channels, filters)?;
    let keep = channels
        .iter()
        .enumerate()
        .map(|(c, channel)| kept.contains(&channel.name) || filtered.contains_key(&c))
        .collect();
    let mut simulation = simulate_keeping(prepared, options, Some(keep))?;
    filter(&mut simulation, filters)?;
    Ok(simulation)
}

/// Integrate a prepared model over its scenario and sample every channel.
pub fn simulate(prepared: &Prepared, options: &SolverOptions) -> Result<Simulation, RunError> {
    simulate_keeping(prepared, options, None)
}

/// [`simulate`], keeping the columns `keep` says (every one for `None`), and the head
/// restraint's penetration, whose samples give the contact without root restarts.
fn simulate_keeping(
    prepared: &Prepared,
    options: &SolverOptions,
    keep: Option<Vec<bool>>,
) -> Result<Simulation, RunError> {
    let started = std::time::Instant::now();
    let model = &prepared.model;
    let dynamics = &*prepared.dynamics;
    let layout = dynamics.layout().clone();
    let len = layout.state_len();
    // a checked model is within the limit; one built in code is refused here, not allocated
    whiplash_spec::limits::check_output_grid(model.scenario.duration, model.scenario.sample_rate)
        .map_err(|reason| RunError::OutputGrid { reason })?;
    let t = sample_grid(model.scenario.duration, model.scenario.sample_rate);
    let y0 = initial_state(model, dynamics);
    let drive = Drive::of(model);
    let base = |t: f64| drive.at(t);
    let breakpoints = breakpoints(model, options);
    let trajectory = solve::integrate(dynamics, &base, &breakpoints, &y0, &t, options)
        .map_err(|error| named_pulse(model, error))?;

    let nc = layout.channels.len();
    // Every channel at every sample, computed into a row-major block of samples that is
    // transposed onto the columns while it is in cache: pushing the 30-odd values of each
    // sample onto their columns, or transposing one table of all samples, is slower.
    const BLOCK: usize = 64;
    let mut rows = vec![0.0; BLOCK * nc];
    let mut keep = keep.unwrap_or_else(|| vec![true; nc]);
    if let Some(c) = layout.channel("hr_penetration") {
        keep[c] = true;
    }
    let mut fill = Fill::keeping(keep, t.len());
    for (times, states) in t.chunks(BLOCK).zip(trajectory.y.chunks(BLOCK * len)) {
        // q̈ and the channels from one generated function, four samples at a time (as
        // `solve::accelerations`, then `channels`, would give them)
        solve::sample_rows(dynamics, times, &base, states, &mut rows)?;
        // the extremes and the finiteness check in the same pass
        fill.take(&rows[..times.len() * nc], nc);
    }
    // the first channel, in channel order, with a sample that is not finite
    for (channel, non_finite) in layout.channels.iter().zip(&fill.non_finite) {
        if let &Some(k) = non_finite {
            return Err(RunError::NotFinite {
                channel: channel.name.clone(),
                t: t[k],
            });
        }
    }
    let extremes = fill.extremes();
    let columns = fill.columns;
    let restraint_acts = model.head_restraint.as_ref().is_some_and(|h| h.enabled);
    let contact = match layout.roots.iter().position(|r| r == "head_restraint") {
        // Without the restraint's force, crossing its plane is no contact.
        Some(_) if !restraint_acts => (None, None),
        Some(root) => {
            let mut touches = trajectory.events.iter().filter(|e| e.root == root);
            let start = touches.find(|e| e.rising).map(|e| e.t);
            let end = start.and_then(|s| {
                trajectory
                    .events
                    .iter()
                    .find(|e| e.root == root && !e.rising && e.t > s)
                    .map(|e| e.t)
            });
            // Without root restarts the events come from the grid; fall back to the samples.
            match (start, layout.channel("hr_penetration")) {
                (None, Some(c)) => contact_interval(&t, &columns[c]),
                _ => (start, end),
            }
        }
        None => (None, None),
    };
    let kinks = if trajectory.events.is_empty() {
        Vec::new()
    } else {
        drive.kinks()
    };
    let instants = trajectory
        .events
        .iter()
        .map(|event| {
            options
                .restart_at_roots
                .then(|| {
                    let crossing = Crossing::of(&t, &trajectory.events, &kinks, event.t);
                    at_crossing(
                        prepared,
                        options,
                        &base,
                        &t,
                        &trajectory,
                        &breakpoints,
                        crossing,
                    )
                })
                .transpose()
        })
        .collect::<Result<Vec<_>, RunError>>()?;
    Ok(Simulation {
        t,
        channels: layout.channels,
        columns,
        contact,
        instants,
        events: trajectory.events,
        roots: layout.roots,
        stats: trajectory.stats,
        wall_ms: started.elapsed().as_secs_f64() * 1e3,
        options: options.clone(),
        filters: BTreeMap::new(),
        extremes,
    })
}

/// A root crossing at `at` (s), the last sample `k` before it, and whether the equations are
/// smooth between them: no other crossing and no kink of the base input in `[t_k, at)`.
struct Crossing {
    at: f64,
    k: usize,
    smooth: bool,
}

impl Crossing {
    /// The crossing at `at` of a run sampled at `t` with root crossings `events` and the base
    /// input's `kinks` (s).
    fn of(t: &[f64], events: &[solve::RootEvent], kinks: &[f64], at: f64) -> Crossing {
        let k = t.iter().rposition(|&tk| tk < at).unwrap_or(0);
        let from = t[k];
        let smooth = !events.iter().any(|e| e.t > from && e.t < at)
            && !kinks.iter().any(|&kink| kink >= from && kink < at);
        Crossing { at, k, smooth }
    }
}

/// Every channel at a root crossing: the state there carried on from the last sample before it
/// by [`solve::state_ahead`] where the equations are smooth between them, else integrated on
/// from that sample (within a sample, under the same options), then the channels there.
fn at_crossing(
    prepared: &Prepared,
    options: &SolverOptions,
    base: &dyn Fn(f64) -> BaseInput,
    t: &[f64],
    trajectory: &solve::Trajectory,
    breakpoints: &[f64],
    crossing: Crossing,
) -> Result<Vec<f64>, RunError> {
    let dynamics = &*prepared.dynamics;
    let (n, nc) = (dynamics.layout().n(), dynamics.layout().channels.len());
    let Crossing { at, k, smooth } = crossing;
    let y = if t[k] >= at {
        trajectory.sample(k).to_vec()
    } else if smooth {
        solve::state_ahead(dynamics, base, t[k], trajectory.sample(k), at)?
    } else {
        let on = solve::integrate(
            dynamics,
            base,
            breakpoints,
            trajectory.sample(k),
            &[t[k], at],
            options,
        )?;
        on.sample(1).to_vec()
    };
    let (mut qdd, mut out) = (vec![0.0; n], vec![0.0; nc]);
    let (q, rest) = y[..dynamics.layout().state_len()].split_at(n);
    let (qd, z) = rest.split_at(n);
    let b = crate::equations::dynamics::base_at(base, at);
    solve::sample(dynamics, at, &b, q, qd, z, &mut qdd, &mut out)?;
    Ok(out)
}

/// Which channels a CFC filter applies to: one by name, or every channel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FilterTarget {
    /// Every channel, published and auxiliary, but the 0/1 flags (`hr_contact`).
    All,
    /// The channel of this name.
    Channel(String),
}

/// One `--cfc NAME=CLASS`: a channel frequency class for some channels.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelFilter {
    /// The channels.
    pub target: FilterTarget,
    /// The class.
    pub class: CfcClass,
}

impl std::str::FromStr for ChannelFilter {
    type Err = String;

    /// `NAME=CLASS` or `all=CLASS`, CLASS one of 60, 180, 600, 1000.
    fn from_str(text: &str) -> Result<ChannelFilter, String> {
        let (name, class) = text
            .split_once('=')
            .ok_or_else(|| "expected NAME=CLASS, e.g. all=60 or head_ang_acc=1000".to_string())?;
        let class: CfcClass = class
            .trim()
            .parse()
            .map_err(|e: crate::signal::SignalError| e.to_string())?;
        let target = match name.trim() {
            "all" => FilterTarget::All,
            name => FilterTarget::Channel(name.to_string()),
        };
        Ok(ChannelFilter { target, class })
    }
}

impl std::fmt::Display for ChannelFilter {
    /// As `--cfc` takes it: `all=60`, `head_ang_acc=1000`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.target {
            FilterTarget::All => write!(f, "all={}", self.class.number()),
            FilterTarget::Channel(name) => write!(f, "{name}={}", self.class.number()),
        }
    }
}

/// Filter the channels of `simulation` as `filters` say, in order (a later filter of a
/// channel replaces an earlier one: each channel is filtered once, from its raw samples),
/// at the output sample rate; the criteria are then computed from the filtered channels.
pub fn filter(simulation: &mut Simulation, filters: &[ChannelFilter]) -> Result<(), RunError> {
    let classes = filter_classes(&simulation.channels, filters)?;
    let named: BTreeMap<String, CfcClass> = classes
        .iter()
        .map(|(&i, &class)| (simulation.channels[i].name.clone(), class))
        .collect();
    apply_filters(
        &simulation.t,
        &simulation.channels,
        &mut simulation.columns,
        &named,
    )?;
    // the filtered columns' extremes are no longer those taken when they were filled
    if !simulation.extremes.is_empty() {
        for &c in classes.keys() {
            if let Some(extremes) = Extremes::of(&simulation.columns[c]) {
                simulation.extremes[c] = extremes;
            }
        }
    }
    simulation.filters.extend(named);
    Ok(())
}

/// The CFC filters `named` (class by channel name, as [`Simulation::filters`] holds them)
/// applied to `columns` of `channels` sampled at times `t`: a run's channels, or their
/// derivatives, which the filter being linear are filtered the same way.
pub(crate) fn apply_filters(
    t: &[f64],
    channels: &[ChannelInfo],
    columns: &mut [Vec<f64>],
    named: &BTreeMap<String, CfcClass>,
) -> Result<(), RunError> {
    if named.is_empty() {
        // nothing asked: a run too short to filter is no fault of `--cfc`
        return Ok(());
    }
    let rate = match t {
        [t0, .., last] if last > t0 => (t.len() - 1) as f64 / (last - t0),
        _ => {
            return Err(RunError::Filter(
                "a single sample cannot be filtered".into(),
            ));
        }
    };
    // in channel order, so the first channel that cannot be filtered is the one named
    for (channel, column) in channels.iter().zip(columns.iter_mut()) {
        if let Some(&class) = named.get(&channel.name) {
            let name = &channel.name;
            *column = cfc_filter(column, rate, class)
                .map_err(|e| RunError::Filter(format!("`{name}`: {e}")))?;
        }
    }
    Ok(())
}

/// The class each channel of `channels` (by index) is filtered with; an error for a filter
/// that names no channel, or a flag.
pub fn filter_classes(
    channels: &[ChannelInfo],
    filters: &[ChannelFilter],
) -> Result<BTreeMap<usize, CfcClass>, RunError> {
    let mut classes: BTreeMap<usize, CfcClass> = BTreeMap::new();
    for filter in filters {
        match &filter.target {
            FilterTarget::All => {
                for (i, channel) in channels.iter().enumerate() {
                    // flags are 0 or 1 and stay so: a filter would give values in between
                    if !channel.is_flag() {
                        classes.insert(i, filter.class);
                    }
                }
            }
            FilterTarget::Channel(name) => {
                let i = channels
                    .iter()
                    .position(|c| c.name == *name)
                    .ok_or_else(|| {
                        let names: Vec<&str> = channels.iter().map(|c| c.name.as_str()).collect();
                        RunError::Filter(format!(
                            "no channel `{name}` to filter (channels: {})",
                            names.join(", ")
                        ))
                    })?;
                if channels[i].is_flag() {
                    return Err(RunError::Filter(format!(
                        "`{name}` is a 0/1 flag and is not filtered"
                    )));
                }
                classes.insert(i, filter.class);
            }
        }
    }
    Ok(classes)
}

/// First head restraint contact interval `(start, end)`, s, located from a
/// sampled penetration signal `penetration` (δ, any length unit; contact
/// while δ > 0) at times `t` (s).
///
/// The start is the zero crossing between the last non-contact sample
/// (δ ≤ 0) and the first contact sample (δ > 0), and the end the crossing
/// between the last contact sample and the next sample with δ ≤ 0, both by
/// linear interpolation of δ between those two samples. If the very first
/// sample is already in contact, the start is `t[0]`. `end` is `None` when the
/// first contact lasts to the end of the run; both are `None` when δ is never
/// positive. Later contact intervals are ignored.
///
/// # Panics
///
/// Panics if `t` and `penetration` differ in length.
pub fn contact_interval(t: &[f64], penetration: &[f64]) -> (Option<f64>, Option<f64>) {
    assert_eq!(
        t.len(),
        penetration.len(),
        "contact_interval: lengths differ"
    );
    let d = penetration;
    let Some(k) = d.iter().position(|&x| x > 0.0) else {
        return (None, None);
    };
    let start = if k == 0 {
        t[0]
    } else {
        // d[k-1] <= 0 < d[k], so the denominator is > 0.
        zero_crossing(t[k - 1], d[k - 1], t[k], d[k])
    };
    let end = d[k..].iter().position(|&x| x <= 0.0).map(|off| {
        let j = k + off;
        // d[j-1] > 0 >= d[j], so the denominator is < 0.
        zero_crossing(t[j - 1], d[j - 1], t[j], d[j])
    });
    (Some(start), end)
}

/// Time where the line through `(t0, d0)` and `(t1, d1)` crosses zero.
/// Requires `d0 != d1` (guaranteed by the callers' sign conditions).
fn zero_crossing(t0: f64, d0: f64, t1: f64, d1: f64) -> f64 {
    t0 + (0.0 - d0) / (d1 - d0) * (t1 - t0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::criteria;
    use whiplash_spec::model::Pulse;

    fn assert_opt_close(got: Option<f64>, want: Option<f64>) {
        match (got, want) {
            (None, None) => {}
            (Some(g), Some(w)) => assert!((g - w).abs() <= 1e-12 * (1.0 + g.abs().max(w.abs()))),
            _ => panic!("got {got:?}, want {want:?}"),
        }
    }

    #[test]
    fn contact_intervals() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        // (δ, start, end)
        type Case = ([f64; 6], Option<f64>, Option<f64>);
        let cases: &[Case] = &[
            // Up between t=1 (-0.5) and t=2 (0.5): 1 + 0.5/1.0 = 1.5.
            // Down between t=3 (1.0) and t=4 (-1.0): 3 + 1/2 = 3.5.
            ([-1.0, -0.5, 0.5, 1.0, -1.0, -2.0], Some(1.5), Some(3.5)),
            // Unequal slopes: up between t=0 (-3) and t=1 (1): 0 + 3/4 = 0.75;
            // down between t=2 (2) and t=3 (-6): 2 + 2/8 = 2.25.
            ([-3.0, 1.0, 2.0, -6.0, -1.0, -1.0], Some(0.75), Some(2.25)),
            // Two contacts: only the first (0.5 .. 1.5) is reported.
            ([-1.0, 1.0, -1.0, -1.0, 3.0, -1.0], Some(0.5), Some(1.5)),
            // Never positive (δ = 0 is not contact).
            ([-1.0, 0.0, -2.0, 0.0, -1.0, -1.0], None, None),
            // Contact to the end of the run: up at 2 + 1/(1+3) = 2.25.
            ([-1.0, -1.0, -1.0, 3.0, 2.0, 0.1], Some(2.25), None),
            // In contact at the first sample: start = t0; down at 0 + 1/2 = 0.5.
            ([1.0, -1.0, -1.0, -1.0, -1.0, -1.0], Some(0.0), Some(0.5)),
            // Exact zeros bracket the contact: start at t=1, end at t=3.
            ([-1.0, 0.0, 2.0, 0.0, -1.0, -1.0], Some(1.0), Some(3.0)),
            // Contact only in the last sample: up at 4 + 1/(1+1) = 4.5, no end.
            ([-1.0, -1.0, -1.0, -1.0, -1.0, 1.0], Some(4.5), None),
        ];
        for (d, start, end) in cases {
            let (s, e) = contact_interval(&t, d);
            assert_opt_close(s, *start);
            assert_opt_close(e, *end);
        }
        // Non-unit, non-zero-based grid: t = 0.010, 0.011 s, δ = -1 mm, 3 mm
        // -> 0.010 + 0.001 * 1/4 = 0.01025 s.
        let (s, e) = contact_interval(&[0.010, 0.011], &[-1e-3, 3e-3]);
        assert_opt_close(s, Some(0.01025));
        assert_eq!(e, None);
        assert_eq!(contact_interval(&[], &[]), (None, None));
    }

    /// The channels at each root crossing, carried on from the sample before by a Taylor step
    /// ([`solve::state_ahead`]) where no other crossing or kink lies between, else by a second
    /// solve from it, against a second solve from the same sample (the way every crossing was
    /// taken before): from a sample of an rtol 1e-10 run, the step alone within 1e-6 of each
    /// channel's range of the solve at rtol 1e-12 (a run's crossings err 2e-5; the third case,
    /// a spring's crossing and the head's touch within one sample interval, gave 3.6e-4 before
    /// the touch fell back to the solve); in a run at the default tolerances, as close to the
    /// tight values as the second solve.
    #[test]
    fn the_channels_at_a_crossing_are_those_of_a_second_solve() {
        let tight = SolverOptions {
            rtol: 1e-10,
            atol: 1e-12,
            ..SolverOptions::default()
        };
        let tighter = SolverOptions {
            rtol: 1e-12,
            atol: 1e-14,
            ..SolverOptions::default()
        };
        let cases = [
            ("default", vec![]),
            ("far head restraint", vec![("head_restraint.backset", 0.16)]),
            (
                "25 km/h, 6.5 cm",
                vec![
                    ("pulse.half_sine.delta_v", 6.944444444444444),
                    ("head_restraint.backset", 0.065),
                ],
            ),
        ];
        for (name, settings) in cases {
            let mut model = default_model();
            for (path, value) in settings {
                model.set_parameter(path, value).unwrap();
            }
            let prepared = Prepared::new(model, true).unwrap();
            let dynamics = &*prepared.dynamics;
            let n = dynamics.layout().n();
            let drive = Drive::of(&prepared.model);
            let base = |t: f64| drive.at(t);
            let stops = breakpoints(&prepared.model, &SolverOptions::default());
            let y0 = initial_state(&prepared.model, dynamics);
            let grid = sample_grid(
                prepared.model.scenario.duration,
                prepared.model.scenario.sample_rate,
            );
            let channels = |at: f64, y: &[f64]| {
                let (mut qdd, mut out) =
                    (vec![0.0; n], vec![0.0; dynamics.layout().channels.len()]);
                solve::sample(
                    dynamics,
                    at,
                    &base(at),
                    &y[..n],
                    &y[n..2 * n],
                    &y[2 * n..],
                    &mut qdd,
                    &mut out,
                )
                .unwrap();
                out
            };
            let by_solve = |trajectory: &solve::Trajectory, at: f64, options: &SolverOptions| {
                let k = grid.iter().rposition(|&tk| tk < at).unwrap();
                let on = solve::integrate(
                    dynamics,
                    &base,
                    &stops,
                    trajectory.sample(k),
                    &[grid[k], at],
                    options,
                )
                .unwrap();
                channels(at, on.sample(1))
            };
            // as a run takes them: by the Taylor step where smooth, else by a second solve
            let by_rule = |trajectory: &solve::Trajectory, at: f64, options: &SolverOptions| {
                let crossing = Crossing::of(&grid, &trajectory.events, &drive.kinks(), at);
                at_crossing(
                    &prepared, options, &base, &grid, trajectory, &stops, crossing,
                )
                .unwrap()
            };
            let run = simulate(&prepared, &SolverOptions::default()).unwrap();
            let reference = simulate(&prepared, &tight).unwrap();
            let default = solve::integrate(
                dynamics,
                &base,
                &stops,
                &y0,
                &grid,
                &SolverOptions::default(),
            )
            .unwrap();
            let precise = solve::integrate(dynamics, &base, &stops, &y0, &grid, &tight).unwrap();
            assert!(
                reference.events.len() >= 4,
                "{name}: {} crossings",
                reference.events.len()
            );
            assert_eq!(run.events.len(), reference.events.len(), "{name}");
            let range: Vec<f64> = reference
                .columns
                .iter()
                .map(|column| column.iter().fold(1e-300_f64, |m, v| m.max(v.abs())))
                .collect();
            let flag: Vec<bool> = reference.channels.iter().map(|c| c.is_flag()).collect();
            let worst = |a: &[f64], b: &[f64]| {
                (0..a.len())
                    .filter(|&c| !flag[c])
                    .map(|c| (a[c] - b[c]).abs() / range[c])
                    .fold(0.0_f64, f64::max)
            };
            let (mut step, mut taylor, mut second) = (0.0_f64, 0.0_f64, 0.0_f64);
            for (event, got) in reference.events.iter().zip(&run.instants) {
                let want = by_solve(&precise, event.t, &tighter);
                step = step.max(worst(&by_rule(&precise, event.t, &tighter), &want));
                taylor = taylor.max(worst(got.as_ref().unwrap(), &want));
                second = second.max(worst(
                    &by_solve(&default, event.t, &SolverOptions::default()),
                    &want,
                ));
            }
            eprintln!(
                "{name}: the step {step:.1e}; in a run the rule {taylor:.2e}, the second solve {second:.2e}"
            );
            assert!(step < 1e-6, "{name}: the step alone {step:e}");
            assert!(
                taylor <= 1.1 * second + 1e-9,
                "{name}: {taylor:e} against {second:e}"
            );
        }
    }

    fn default_model() -> whiplash_spec::Model {
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        crate::equations::compiled_model(compiled).unwrap()
    }

    /// The default model driven by its own half-sine sampled at `rate` (Hz) from 0 to 150 ms,
    /// through `--pulse`'s one way in.
    fn sampled(rate: f64) -> whiplash_spec::Model {
        let mut model = default_model();
        let count = (0.15 * rate).round() as usize;
        let (t, a): (Vec<f64>, Vec<f64>) = (0..=count)
            .map(|k| {
                let t = k as f64 / rate;
                (t, model.pulse.acceleration(t))
            })
            .unzip();
        crate::scenario::measured_pulse(&mut model, &t, &a).unwrap();
        model
    }

    fn table(points: &[(f64, f64)]) -> whiplash_spec::Model {
        let mut model = default_model();
        model.pulse = Pulse::Table {
            points: points.to_vec(),
            csv: None,
        };
        model
    }

    /// The columns filled block by block are the rows' values in order, and each column's
    /// extremes and first non-finite sample are what a scan of the whole column finds: the
    /// first sample on a tie, across the blocks' boundaries too.
    #[test]
    fn the_fill_takes_each_columns_extremes_and_first_non_finite_sample() {
        // four channels over 10 samples: ties within and across blocks, a NaN and an
        // infinity late in the second, signed zeros in the fourth
        let column = |c: usize| -> Vec<f64> {
            match c {
                0 => vec![1.0, 3.0, -2.0, 3.0, -2.0, 0.0, 3.0, -2.0, 1.0, 1.0],
                1 => vec![
                    0.5,
                    0.5,
                    0.5,
                    0.5,
                    0.5,
                    0.5,
                    0.5,
                    f64::NAN,
                    f64::INFINITY,
                    0.5,
                ],
                2 => vec![-1.0, 0.0, 4.0, 4.0, -7.0, 9.0, 9.0, -7.0, 2.0, -0.0],
                _ => vec![-1.0, -1.0, -0.0, 0.0, -0.0, 0.0, -2.0, -2.0, -0.0, 0.0],
            }
        };
        let nc = 4;
        let columns: Vec<Vec<f64>> = (0..nc).map(column).collect();
        let rows: Vec<f64> = (0..10)
            .flat_map(|k| (0..nc).map(move |c| column(c)[k]))
            .collect();
        let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        let times: Vec<f64> = (0..10).map(f64::from).collect();
        for block in [1, 3, 4, 10] {
            let mut fill = Fill::new(nc, 10);
            for chunk in rows.chunks(block * nc) {
                fill.take(chunk, nc);
            }
            assert_eq!(fill.taken, 10);
            let extremes = fill.extremes();
            for c in 0..nc {
                let x = &columns[c];
                assert_eq!(bits(&fill.columns[c]), bits(x));
                let peak = criteria::peak(&times, x);
                let e = extremes[c];
                assert_eq!(
                    bits(&[e.max, e.k_max as f64, e.min, e.k_min as f64]),
                    bits(&[peak.max, peak.t_max, peak.min, peak.t_min]),
                    "channel {c}, blocks of {block}"
                );
                assert_eq!(Extremes::of(x), Some(e));
                assert_eq!(fill.non_finite[c], x.iter().position(|v| !v.is_finite()));
            }
        }
        // the values that make the case: first of the ties, the non-finite at sample 7, the
        // first zero (a negative one) kept over the positive zeros after it
        let mut fill = Fill::new(nc, 10);
        fill.take(&rows, nc);
        let extremes = fill.extremes();
        assert_eq!((extremes[0].k_max, extremes[0].k_min), (1, 2));
        assert_eq!((extremes[2].k_max, extremes[2].k_min), (5, 4));
        assert_eq!(
            (extremes[3].k_max, extremes[3].max.to_bits()),
            (2, (-0.0f64).to_bits())
        );
        assert_eq!(fill.non_finite, [None, Some(7), None, None]);
    }

    /// A filtered run's extremes are its filtered columns', not those taken before the filter.
    #[test]
    fn a_filtered_runs_extremes_are_of_its_filtered_columns() {
        let prepared = Prepared::new(default_model(), true).unwrap();
        let raw = simulate(&prepared, &SolverOptions::default()).unwrap();
        assert_eq!(raw.extremes.len(), raw.channels.len());
        for c in 0..raw.channels.len() {
            assert_eq!(raw.extremes[c], Extremes::of(&raw.columns[c]).unwrap());
        }
        let filters: Vec<ChannelFilter> = ["all=60", "moment_oc=1000"]
            .iter()
            .map(|f| f.parse().unwrap())
            .collect();
        let mut filtered = raw.clone();
        filter(&mut filtered, &filters).unwrap();
        let mut changed = 0;
        for c in 0..filtered.channels.len() {
            let scanned = Extremes::of(&filtered.columns[c]).unwrap();
            assert_eq!(
                filtered.extremes(c),
                Some(scanned),
                "{}",
                filtered.channels[c].name
            );
            changed += usize::from(scanned != raw.extremes[c]);
        }
        // the filter moved most peaks: stale extremes would fail above
        assert!(changed > filtered.channels.len() / 2, "{changed}");
    }

    #[test]
    fn stop_times_are_a_tables_coarse_kinks_no_two_within_an_output_interval() {
        let stops = |model: &whiplash_spec::Model| breakpoints(model, &SolverOptions::default());
        // a hand-written table: every kink a stop (h = 0.1 ms)
        let coarse = table(&[(0.0, 0.0), (0.05, 80.0), (0.1, 0.0)]);
        assert_eq!(stops(&coarse), [0.05, 0.1]);
        // a near-jump: two kinks 1 µs apart, the first kept
        let jump = table(&[(0.0, 0.0), (0.05, 80.0), (0.050001, 0.0), (0.2, 0.0)]);
        assert_eq!(stops(&jump), [0.05, 0.2]);
        // 500 kHz from 0 to 150 ms: only the end, where the table stops
        let dense = sampled(500e3);
        assert_eq!(stops(&dense), [0.15]);
        // at the output rate itself, every sample is still a stop, as before
        assert_eq!(stops(&sampled(10e3)).len(), 1500);
        // the half-sine's one kink
        assert_eq!(stops(&default_model()), [0.1]);
        // the reference rule stops at every kink, no two within h: at 500 kHz, every 50th
        let every = SolverOptions {
            stop_at_every_kink: true,
            ..SolverOptions::default()
        };
        let reference = breakpoints(&dense, &every);
        assert_eq!(reference.len(), 1500);
        assert!(
            reference
                .windows(2)
                .all(|w| w[1] - w[0] >= 0.1e-3 * (1.0 - 1e-6))
        );
    }

    /// The default model driven by a T1 motion sampled at `times` (s), a forward acceleration
    /// of 3 g between its first and last sample, through `--t1-motion`'s one way in.
    fn driven(times: &[f64]) -> whiplash_spec::Model {
        let mut model = default_model();
        let (first, last) = (times[0], times[times.len() - 1]);
        let x = times
            .iter()
            .map(|&t| {
                if t > first && t < last {
                    3.0 * 9.81
                } else {
                    0.0
                }
            })
            .collect();
        let motion = whiplash_spec::model::T1Motion {
            source: "test".into(),
            t: times.to_vec(),
            x: whiplash_spec::model::T1Signal::Acceleration(x),
            z: whiplash_spec::model::T1Signal::Acceleration(vec![0.0; times.len()]),
            rot: vec![0.0; times.len()],
            columns: ["x".into(), "z".into(), "rot".into()],
            axes: whiplash_spec::model::T1Axes::Ground,
        };
        crate::scenario::measured_t1_motion(&mut model, motion).unwrap();
        model
    }

    #[test]
    fn a_t1_motion_stops_where_a_segment_spans_twenty_output_intervals() {
        let every = SolverOptions {
            stop_at_every_kink: true,
            ..SolverOptions::default()
        };
        let default = SolverOptions::default();
        // 2 kHz from 0 to 299 ms, as the NBDL tests (h = 0.1 ms): integrated across
        let measured: Vec<f64> = (0..=598).map(|k| k as f64 * 0.5e-3).collect();
        assert_eq!(breakpoints(&driven(&measured), &default), Vec::<f64>::new());
        // the reference stops at each of its 597 inner samples, as before
        let reference = breakpoints(&driven(&measured), &every);
        assert_eq!(reference, measured[1..598].to_vec());
        // hand-written: segments of 2 ms (20 h) and more are coarse, the kinks between two
        // shorter ones (1.5 ms) are not
        let written = [0.0, 0.01, 0.012, 0.0135, 0.015, 0.0165, 0.05, 0.2];
        assert_eq!(
            breakpoints(&driven(&written), &default),
            [0.01, 0.012, 0.0165, 0.05]
        );
        assert_eq!(
            breakpoints(&driven(&written), &every),
            written[1..7].to_vec()
        );
    }

    /// The default half-sine sampled at 500 kHz runs (stopping at each sample, it ran out of
    /// steps) and gives the run of the same half-sine sampled at 10 kHz.
    #[test]
    fn a_pulse_sampled_at_500_khz_runs_as_at_10_khz() {
        let options = SolverOptions::default();
        let run = |model: whiplash_spec::Model| {
            let prepared = Prepared::new(model, true).unwrap();
            assert!(!prepared.interpreted);
            simulate(&prepared, &options).unwrap()
        };
        let (dense, moderate) = (run(sampled(500e3)), run(sampled(10e3)));
        assert_eq!(dense.t, moderate.t);
        for (channel, (a, b)) in dense
            .channels
            .iter()
            .zip(dense.columns.iter().zip(&moderate.columns))
        {
            let peak = b.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
            let worst = a
                .iter()
                .zip(b)
                .fold(0.0, |m: f64, (x, y)| m.max((x - y).abs()));
            // both tables are within 2e-5 of the half-sine's peak; the solves within rtol 1e-6
            assert!(
                worst <= 1e-3 * peak + 1e-9,
                "{}: {worst} of a peak of {peak}",
                channel.name
            );
        }
        let nic = |s: &Simulation| {
            let summary = criteria::summarize(&sampled(10e3), s).unwrap();
            summary.criteria.value("nic_max").unwrap()
        };
        let (a, b) = (nic(&dense), nic(&moderate));
        assert!((a - b).abs() <= 1e-4 * b, "NICmax {a} and {b}");
    }

    #[test]
    fn a_solve_that_fails_under_a_table_pulse_names_the_pulse() {
        let prepared = Prepared::new(sampled(500e3), true).unwrap();
        let options = SolverOptions {
            max_steps: 10,
            ..SolverOptions::default()
        };
        let error = simulate(&prepared, &options).unwrap_err();
        // as the command line prints it: the message and its causes
        let mut message = error.to_string();
        let mut source = std::error::Error::source(&error);
        while let Some(cause) = source {
            message.push_str(&format!(": {cause}"));
            source = cause.source();
        }
        assert!(
            message.starts_with(
                "the run driven by the tabulated pulse of 75001 samples from 0 s to 0.15 s \
                 (every 2.000e-6 s on average): too many steps (10) at t = "
            ),
            "{message}"
        );
    }

    #[test]
    fn an_output_grid_past_the_limit_is_refused_before_it_is_allocated() {
        // set in code, past the checker: 3e8 samples would be some 19 GB of trajectory
        let mut model = default_model();
        model.scenario.sample_rate = 1e9;
        let prepared = Prepared::new(model, true).unwrap();
        let error = simulate(&prepared, &SolverOptions::default()).unwrap_err();
        assert_eq!(
            error.to_string(),
            "model: scenario.sample_rate: 1000000000 Hz over 0.3 s is 300000001 output \
             samples, more than the 1000001 allowed (duration × sample rate at most 1000000)"
        );
    }
}
