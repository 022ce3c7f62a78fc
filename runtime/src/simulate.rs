//! One simulation: a prepared model integrated over its scenario and every channel sampled on
//! its grid.

use crate::equations::ChannelInfo;
use crate::equations::prepare::Prepared;
use crate::error::RunError;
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
    /// One column per channel, one value per sample.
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
}

impl Simulation {
    /// The column of channel `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.columns[i].as_slice())
    }
}

/// The sample grid of a scenario: `t_k = k / rate` for `k = 0..=duration·rate`.
pub fn sample_grid(duration: f64, sample_rate: f64) -> Vec<f64> {
    let samples = (duration * sample_rate + 1e-9).floor() as usize;
    (0..=samples).map(|k| k as f64 / sample_rate).collect()
}

/// The state a run starts from: the posture's link angles (rad) at rest.
pub(crate) fn initial_state(model: &whiplash_spec::Model) -> Vec<f64> {
    let n = model.links.len();
    let mut y0 = vec![0.0; 2 * n];
    for (i, link) in model.links.iter().enumerate() {
        y0[i] = link.angle;
    }
    y0
}

/// The pulse's kinks inside the run (s), the integrator's stop times.
pub(crate) fn breakpoints(model: &whiplash_spec::Model) -> Vec<f64> {
    model
        .pulse
        .breakpoints()
        .into_iter()
        .filter(|&b| b > 0.0 && b < model.scenario.duration)
        .collect()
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

/// Integrate a prepared model over its scenario and sample every channel.
pub fn simulate(prepared: &Prepared, options: &SolverOptions) -> Result<Simulation, RunError> {
    let started = std::time::Instant::now();
    let model = &prepared.model;
    let dynamics = &*prepared.dynamics;
    let layout = dynamics.layout().clone();
    let n = layout.n();
    let t = sample_grid(model.scenario.duration, model.scenario.sample_rate);
    let y0 = initial_state(model);
    let pulse = |t: f64| model.pulse.acceleration(t);
    let breakpoints = breakpoints(model);
    let trajectory = solve::integrate(dynamics, &pulse, &breakpoints, &y0, &t, options)?;

    let nc = layout.channels.len();
    // Every channel at every sample, computed into a row-major block of samples that is
    // transposed onto the columns while it is in cache: pushing the 30-odd values of each
    // sample onto their columns, or transposing one table of all samples, is slower.
    const BLOCK: usize = 64;
    let mut rows = vec![0.0; BLOCK * nc];
    let mut columns: Vec<Vec<f64>> = (0..nc).map(|_| Vec::with_capacity(t.len())).collect();
    let mut qdd = vec![0.0; n];
    for (times, states) in t.chunks(BLOCK).zip(trajectory.y.chunks(BLOCK * 2 * n)) {
        let samples = states.chunks_exact(2 * n);
        for ((&tk, y), row) in times
            .iter()
            .zip(samples)
            .zip(rows.chunks_exact_mut(nc.max(1)))
        {
            let (q, qd) = y.split_at(n);
            let a_v = pulse(tk);
            // q̈ and the channels from one generated function (as `solve::accelerations`, then
            // `channels`, would give them)
            solve::sample(dynamics, tk, a_v, q, qd, &mut qdd, &mut row[..nc])?;
        }
        let block = &rows[..times.len() * nc];
        for (c, column) in columns.iter_mut().enumerate() {
            column.extend(block.chunks_exact(nc).map(|row| row[c]));
        }
    }
    for (channel, column) in layout.channels.iter().zip(&columns) {
        if let Some(k) = column.iter().position(|v| !v.is_finite()) {
            return Err(RunError::NotFinite {
                channel: channel.name.clone(),
                t: t[k],
            });
        }
    }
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
    let instants = trajectory
        .events
        .iter()
        .map(|event| {
            options
                .restart_at_roots
                .then(|| at_crossing(prepared, options, &t, &trajectory, event.t, &breakpoints))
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
    })
}

/// Every channel at the root crossing at `at` (s): the state integrated on from the last sample
/// before it (within a sample, under the same options), then the channels there.
fn at_crossing(
    prepared: &Prepared,
    options: &SolverOptions,
    t: &[f64],
    trajectory: &solve::Trajectory,
    at: f64,
    breakpoints: &[f64],
) -> Result<Vec<f64>, RunError> {
    let dynamics = &*prepared.dynamics;
    let (n, nc) = (dynamics.layout().n(), dynamics.layout().channels.len());
    let pulse = |t: f64| prepared.model.pulse.acceleration(t);
    let k = t.iter().rposition(|&tk| tk < at).unwrap_or(0);
    let y = if t[k] < at {
        let on = solve::integrate(
            dynamics,
            &pulse,
            breakpoints,
            trajectory.sample(k),
            &[t[k], at],
            options,
        )?;
        on.sample(1).to_vec()
    } else {
        trajectory.sample(k).to_vec()
    };
    let (mut qdd, mut out) = (vec![0.0; n], vec![0.0; nc]);
    solve::sample(
        dynamics,
        at,
        pulse(at),
        &y[..n],
        &y[n..2 * n],
        &mut qdd,
        &mut out,
    )?;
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
}
