//! Exact local sensitivities of the peaks and criteria (`whiplash sensitivity`).
//!
//! For each parameter p, the state's sensitivities `s = ∂q/∂p` are integrated with the state
//! ([`solve::integrate_with_sensitivities`]); at every sample the generated tangents give
//! `s̈` and every channel's derivative, CFC-filtered like the channel when it is (the filter
//! is linear). A peak or criterion is the maximum of a series over a window, so its
//! derivative is the series' derivative at the sample of the maximum (the envelope rule).
//! That rule fails where the maximum is not differentiable, and each such place is reported
//! with its reason instead of a number that looks fine:
//! - a root of the model (a spring changing side, the head restraint touched or left) within
//!   1.5 samples of the peak, where the series has a kink in time;
//! - the peak at the end of a window that itself moves with the parameters (the end of the
//!   head restraint contact for NICmax, the most rearward head position for the rebound);
//! - another local maximum that overtakes the peak within a change of the parameter of
//!   [`JUMP_FRACTION`] of its value (at the first order), where the peak jumps between them;
//! - for Nkm, the shear or the moment changing sign at the peak (the criterion takes their
//!   absolute values).

use super::CHANNELS;
use crate::criteria::{self, G, NKM_FX_INT_N, NKM_MY_EXTENSION_INT_NM, NKM_MY_FLEXION_INT_NM};
use crate::equations::dynamics::Direction;
use crate::equations::prepare::Prepared;
use crate::error::{RunError, SensitivityError};
use crate::present::roles::Roles;
use crate::signal::cfc_filter;
use crate::simulate::{self, ChannelFilter, FLAG_CHANNELS, Simulation};
use crate::solve::{self, Sensitivity, SolverOptions};
use rayon::prelude::*;
use std::ops::Range;
use whiplash_spec::Model;
use whiplash_spec::model::FLAGS;

/// The relative change of a parameter within which a competing local maximum overtaking the
/// peak makes the peak count as not differentiable (it would jump).
pub const JUMP_FRACTION: f64 = 0.01;

/// A parameter differentiated against.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Its path (`pivots.oc.spring.extension`), as `whiplash params` lists it.
    pub path: String,
    /// Its value (SI).
    pub value: f64,
    /// Its SI unit (`N*m/rad`).
    pub unit: String,
}

impl Parameter {
    /// The size of the direction it is differentiated along: its magnitude, or 1 SI unit for
    /// a parameter that is zero, so the sensitivity has the state's scale under the solver's
    /// tolerances.
    fn scale(&self) -> f64 {
        if self.value != 0.0 {
            self.value.abs()
        } else {
            1.0
        }
    }
}

/// The derivative of one output with respect to one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Derivative {
    /// dy/dp, in the output's unit per the parameter's SI unit.
    pub derivative: f64,
    /// (p/y)·dy/dp, dimensionless; NaN when y or p is zero.
    pub normalised: f64,
    /// Why the envelope rule does not hold here, `None` when the output is differentiable.
    pub not_differentiable: Option<String>,
    /// How a differentiable derivative was found, when not by the envelope rule at a sample
    /// (a peak at a kink).
    pub note: Option<String>,
}

/// One output (a criterion or a channel's peak) and its derivatives.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// The criterion's name as in `summary.json` (`nic_max`, `nkm.max`), or a channel's peak
    /// as `CHANNEL.max` / `CHANNEL.min`.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// Its value.
    pub value: f64,
    /// The time of the peak (s).
    pub t: f64,
    /// One derivative per parameter, in the order of [`Local::parameters`].
    pub derivatives: Vec<Derivative>,
}

/// The local sensitivities of a run.
#[derive(Clone, Debug)]
pub struct Local {
    /// The model's name.
    pub model: String,
    /// The parameters, in order.
    pub parameters: Vec<Parameter>,
    /// The outputs: the criteria, then each published channel's maximum and minimum.
    pub outputs: Vec<Output>,
    /// Wall time of the simulation (ms).
    pub simulation_ms: f64,
    /// Wall time of all the sensitivities (ms).
    pub sensitivities_ms: f64,
}

impl Local {
    /// The output called `name`.
    pub fn output(&self, name: &str) -> Option<&Output> {
        self.outputs.iter().find(|o| o.name == name)
    }
}

/// Why a parameter cannot be differentiated against, `None` if it can.
fn not_differentiable(model: &Model, path: &str) -> Option<&'static str> {
    if FLAGS.contains(&path) {
        return Some("it is a flag (0 or 1)");
    }
    if matches!(path, "scenario.duration" | "scenario.sample_rate") {
        return Some("it sets the sample grid, not the model");
    }
    if path.starts_with("pulse.") && model.pulse.acceleration_derivative(path, 0.0).is_none() {
        return Some("a tabulated pulse's points are data, not parameters");
    }
    None
}

/// The parameters to differentiate against: `requested` (paths of `whiplash params`), or
/// every parameter that can be when it is empty.
pub fn parameters(model: &Model, requested: &[String]) -> Result<Vec<Parameter>, SensitivityError> {
    let all = model.parameters();
    let describe = |p: &whiplash_spec::model::Parameter| Parameter {
        path: p.path.clone(),
        value: p.value,
        unit: p.dimension.si_unit(),
    };
    if requested.is_empty() {
        return Ok(all
            .iter()
            .filter(|p| not_differentiable(model, &p.path).is_none())
            .map(describe)
            .collect());
    }
    requested
        .iter()
        .map(|path| {
            let parameter = all.iter().find(|p| p.path == *path).ok_or_else(|| {
                SensitivityError::UnknownParameter {
                    path: path.clone(),
                    model: model.name.clone(),
                }
            })?;
            match not_differentiable(model, path) {
                Some(reason) => Err(SensitivityError::NotDifferentiable {
                    path: path.clone(),
                    reason: reason.to_string(),
                }),
                None => Ok(describe(parameter)),
            }
        })
        .collect()
}

/// The derivative of every channel of `simulation` with respect to `parameter` at every
/// sample, per SI unit of it, filtered as `simulation` was: one column per channel.
///
/// The state is integrated again with its sensitivities, under the same options.
pub fn channel_derivatives(
    prepared: &Prepared,
    options: &SolverOptions,
    simulation: &Simulation,
    parameter: &Parameter,
) -> Result<Vec<Vec<f64>>, RunError> {
    Ok(sensitivity_run(prepared, options, simulation, parameter, &[])?.0)
}

/// A run's channels and one root function just before or just after a root crossing.
#[derive(Clone, Debug)]
struct KinkSide {
    /// The channels.
    values: Vec<f64>,
    /// Their rates d/dt.
    rates: Vec<f64>,
    /// Their derivatives d/dp per SI unit of p.
    derivatives: Vec<f64>,
    /// The root function's rate d/dt.
    root_rate: f64,
    /// The root function's derivative d/dp per SI unit of p.
    root_derivative: f64,
}

/// How far from a root crossing its two sides are evaluated (s), at one and two times this
/// on each side, so that each side's derivative is extrapolated to the crossing linearly:
/// far enough that the run with sensitivities, whose own crossing is within its tolerance of
/// the first run's, is on the right side, near enough that the error of the extrapolation,
/// second order in this, stays below 1e-4 for modes of periods down to 0.1 ms.
const KINK_SIDE: f64 = 1e-6;

/// One parameter's channel derivatives (a column per channel) and root crossings' sides.
type SensitivityRun = (Vec<Vec<f64>>, Vec<[KinkSide; 4]>);

/// The points at which a root crossing's sides are evaluated, in units of the offset.
const KINK_POINTS: [f64; 4] = [-2.0, -1.0, 1.0, 2.0];

/// [`channel_derivatives`], and the sides of each root crossing of `kinks` (time (s), root
/// index) for the peaks at a kink, at the [`KINK_POINTS`].
fn sensitivity_run(
    prepared: &Prepared,
    options: &SolverOptions,
    simulation: &Simulation,
    parameter: &Parameter,
    kinks: &[(f64, usize)],
) -> Result<SensitivityRun, RunError> {
    let model = &prepared.model;
    let dynamics = &*prepared.dynamics;
    let layout = dynamics.layout();
    let (n, nc, nr) = (layout.n(), layout.channels.len(), layout.roots.len());
    let scale = parameter.scale();
    let mut params = vec![0.0; layout.parameters.len()];
    if let Some(j) = layout.parameters.iter().position(|p| *p == parameter.path) {
        params[j] = scale;
    }
    let pulse = |t: f64| model.pulse.acceleration(t);
    let pulse_derivative = |t: f64| {
        scale
            * model
                .pulse
                .acceleration_derivative(&parameter.path, t)
                .unwrap_or(0.0)
    };
    let sensitivity = Sensitivity {
        params,
        pulse: &pulse_derivative,
    };
    let mut y0 = simulate::initial_state(model);
    y0.resize(4 * n, 0.0);
    // the initial angles are parameters: their sensitivities start at the unit vector
    if let Some(i) = model
        .links
        .iter()
        .position(|l| parameter.path == format!("links.{}.angle", l.name))
    {
        y0[2 * n + i] = scale;
    }
    let t = &simulation.t;
    let sample = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let side = KINK_SIDE.min(sample / 4.0);
    // the samples, then the kinks' sides, integrated on one grid in time order
    let mut times: Vec<(f64, usize)> = t.iter().copied().zip(0..).collect();
    for (k, &(at, _)) in kinks.iter().enumerate() {
        for (i, offset) in KINK_POINTS.iter().enumerate() {
            times.push((at + offset * side, t.len() + KINK_POINTS.len() * k + i));
        }
    }
    times.sort_by(|a, b| a.0.total_cmp(&b.0));
    let grid: Vec<f64> = times
        .iter()
        .map(|p| p.0.clamp(t[0], t[t.len() - 1]))
        .collect();
    let trajectory = solve::integrate_with_sensitivities(
        dynamics,
        &pulse,
        &simulate::breakpoints(model),
        &y0,
        &grid,
        options,
        std::slice::from_ref(&sensitivity),
    )?;
    let mut columns: Vec<Vec<f64>> = (0..nc).map(|_| vec![0.0; t.len()]).collect();
    let mut sides: Vec<Option<KinkSide>> = vec![None; KINK_POINTS.len() * kinks.len()];
    let mut work = solve::Workspace::new(n);
    let (mut qdd, mut sdd, mut jerk) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut out, mut roots) = (vec![0.0; nc], vec![0.0; nr]);
    let zero = vec![0.0; layout.parameters.len()];
    for (position, (&tk, &(_, index))) in grid.iter().zip(&times).enumerate() {
        let y = trajectory.sample(position);
        let (q, qd, s, sd) = (&y[..n], &y[n..2 * n], &y[2 * n..3 * n], &y[3 * n..]);
        let a_v = pulse(tk);
        solve::accelerations(dynamics, tk, a_v, q, qd, &mut qdd, &mut work)?;
        let mut direction = Direction {
            a_v: pulse_derivative(tk),
            q: s,
            qd: sd,
            qdd: &qdd,
            params: &sensitivity.params,
        };
        solve::tangent_accelerations(dynamics, a_v, q, qd, &qdd, &direction, &mut sdd, &work);
        direction.qdd = &sdd;
        dynamics.channel_tangent(a_v, q, qd, &qdd, &direction, &mut out);
        if index < t.len() {
            for (column, v) in columns.iter_mut().zip(&out) {
                column[index] = v / scale;
            }
            continue;
        }
        let root = kinks[(index - t.len()) / KINK_POINTS.len()].1;
        let derivatives: Vec<f64> = out.iter().map(|v| v / scale).collect();
        dynamics.root_tangent(q, qd, &direction, &mut roots);
        let root_derivative = roots[root] / scale;
        // the rates: the derivative along time, (q̇, q̈, q⃛) and the pulse's jerk
        let mut along_time = Direction {
            a_v: model.pulse.jerk(tk),
            q: qd,
            qd: &qdd,
            qdd: &qdd,
            params: &zero,
        };
        solve::tangent_accelerations(dynamics, a_v, q, qd, &qdd, &along_time, &mut jerk, &work);
        along_time.qdd = &jerk;
        let mut rates = vec![0.0; nc];
        dynamics.channel_tangent(a_v, q, qd, &qdd, &along_time, &mut rates);
        dynamics.root_tangent(q, qd, &along_time, &mut roots);
        let mut values = vec![0.0; nc];
        dynamics.channels(a_v, q, qd, &qdd, &mut values);
        sides[index - t.len()] = Some(KinkSide {
            values,
            rates,
            derivatives,
            root_rate: roots[root],
            root_derivative,
        });
    }
    let rate = 1.0 / sample;
    for (name, &class) in &simulation.filters {
        if let Some(c) = layout.channel(name) {
            columns[c] = cfc_filter(&columns[c], rate, class)
                .map_err(|e| RunError::Filter(format!("`{name}`: {e}")))?;
        }
    }
    for (channel, column) in layout.channels.iter().zip(&columns) {
        if let Some(k) = column.iter().position(|v| !v.is_finite()) {
            return Err(RunError::NotFinite {
                channel: format!("d {} / d {}", channel.name, parameter.path),
                t: t[k],
            });
        }
    }
    let mut sides = sides.into_iter().map(|s| s.expect("every side evaluated"));
    let kinks = (0..kinks.len())
        .map(|_| std::array::from_fn(|_| sides.next().expect("four points per kink")))
        .collect();
    Ok((columns, kinks))
}

/// Run `prepared` (filtered as `filters` say) and differentiate its criteria and peaks with
/// respect to each of `parameters`, in parallel.
pub fn local(
    prepared: &Prepared,
    options: &SolverOptions,
    filters: &[ChannelFilter],
    parameters: Vec<Parameter>,
) -> Result<Local, SensitivityError> {
    let started = std::time::Instant::now();
    let simulation = simulate::simulate_filtered(prepared, options, filters)?;
    let simulation_ms = started.elapsed().as_secs_f64() * 1e3;
    let started = std::time::Instant::now();
    // the equations keep scratch space, so each worker prepares its own
    let (model, compiled) = (&prepared.model, !prepared.interpreted);
    let kinks: Vec<(f64, usize)> = simulation.events.iter().map(|e| (e.t, e.root)).collect();
    let runs: Vec<SensitivityRun> = parameters
        .par_iter()
        .map_init(
            || Prepared::new(model.clone(), compiled),
            |own, parameter| match own {
                Ok(own) => sensitivity_run(own, options, &simulation, parameter, &kinks),
                Err(e) => Err(RunError::Model(e.to_string())),
            },
        )
        .collect::<Result<_, RunError>>()?;
    let sensitivities_ms = started.elapsed().as_secs_f64() * 1e3;
    let outputs = outputs(&prepared.model, &simulation, &parameters, &runs)?;
    Ok(Local {
        model: prepared.model.name.clone(),
        parameters,
        outputs,
        simulation_ms,
        sensitivities_ms,
    })
}

/// The columns of a run by channel name: every sample, or one instant.
struct Columns<'a> {
    channels: &'a [crate::equations::ChannelInfo],
    columns: &'a [Vec<f64>],
}

impl<'a> Columns<'a> {
    fn of(simulation: &'a Simulation, columns: &'a [Vec<f64>]) -> Columns<'a> {
        Columns {
            channels: &simulation.channels,
            columns,
        }
    }

    fn get(&self, name: &str) -> Result<&[f64], RunError> {
        self.channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| RunError::Model(format!("no channel `{name}`, which the criteria need")))
    }

    fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }
}

/// One instant's channel values as one-sample columns.
fn instant(values: &[f64]) -> Vec<Vec<f64>> {
    values.iter().map(|&v| vec![v]).collect()
}

/// The samples an output's maximum is taken over, and what moves its start and its end
/// with the parameters (`None`: it stays).
type Window = (Range<usize>, Option<&'static str>, Option<&'static str>);

/// How an output is made from the channels.
#[derive(Clone, Debug)]
enum Kind {
    /// The maximum (`sign` 1) or minimum (`sign` −1) of a channel, in its unit.
    Peak { channel: String, sign: f64 },
    /// NICmax: `0.2·a_rel + v_rel²` of the T1 and head CG x motions, over its window.
    Nic,
    /// Nkm: `|Fx|/845 N + |My|/M_int(My)` at the head pivot.
    Nkm { shear: String, moment: String },
    /// The largest forward head CG velocity after its most rearward position.
    Rebound,
    /// The largest T1 x acceleration relative to the ground, in g.
    T1Acceleration,
    /// The most rearward head-to-T1 rotation (deg).
    HeadToT1Rotation,
}

impl Kind {
    /// The series whose maximum the output is (a minimum is the maximum of the negation),
    /// and its derivative along a run's channel derivatives `d`.
    fn series(&self, base: &Columns, d: Option<&Columns>) -> Result<Vec<f64>, RunError> {
        let linear = |terms: &[(&str, f64)]| -> Result<Vec<f64>, RunError> {
            let source = d.unwrap_or(base);
            let mut sum = vec![0.0; base.len()];
            for &(name, weight) in terms {
                for (s, v) in sum.iter_mut().zip(source.get(name)?) {
                    *s += weight * v;
                }
            }
            Ok(sum)
        };
        Ok(match self {
            Kind::Peak { channel, sign } => linear(&[(channel, *sign)])?,
            Kind::T1Acceleration => linear(&[("pulse", 1.0 / G), ("t1_ax", 1.0 / G)])?,
            Kind::HeadToT1Rotation => linear(&[("head_to_t1_rotation", -1.0)])?,
            Kind::Rebound => linear(&[("head_cg_vx", 1.0)])?,
            Kind::Nic => {
                let a_rel = Kind::relative(base, "t1_ax", "head_cg_ax")?;
                let v_rel = Kind::relative(base, "t1_vx", "head_cg_vx")?;
                match d {
                    None => criteria::nic_series(&a_rel, &v_rel),
                    Some(d) => {
                        let da = Kind::relative(d, "t1_ax", "head_cg_ax")?;
                        let dv = Kind::relative(d, "t1_vx", "head_cg_vx")?;
                        (0..a_rel.len())
                            .map(|k| 0.2 * da[k] + 2.0 * v_rel[k] * dv[k])
                            .collect()
                    }
                }
            }
            Kind::Nkm { shear, moment } => {
                let (fx, my) = (base.get(shear)?, base.get(moment)?);
                let m_int = |my: f64| {
                    if my >= 0.0 {
                        NKM_MY_FLEXION_INT_NM
                    } else {
                        NKM_MY_EXTENSION_INT_NM
                    }
                };
                match d {
                    None => (0..fx.len())
                        .map(|k| fx[k].abs() / NKM_FX_INT_N + my[k].abs() / m_int(my[k]))
                        .collect(),
                    Some(d) => {
                        let (dfx, dmy) = (d.get(shear)?, d.get(moment)?);
                        (0..fx.len())
                            .map(|k| {
                                fx[k].signum() * dfx[k] / NKM_FX_INT_N
                                    + my[k].signum() * dmy[k] / m_int(my[k])
                            })
                            .collect()
                    }
                }
            }
        })
    }

    fn relative(columns: &Columns, a: &str, b: &str) -> Result<Vec<f64>, RunError> {
        Ok(columns
            .get(a)?
            .iter()
            .zip(columns.get(b)?)
            .map(|(a, b)| a - b)
            .collect())
    }

    /// Whether the output is the negation of its series' maximum.
    fn negated(&self) -> bool {
        match self {
            Kind::Peak { sign, .. } => *sign < 0.0,
            Kind::HeadToT1Rotation => true,
            _ => false,
        }
    }

    /// The samples the maximum is taken over, and why each end moves with the parameters
    /// (`None`: it stays).
    fn window(&self, sim: &Simulation, base: &Columns) -> Result<Window, RunError> {
        let len = sim.t.len();
        Ok(match self {
            Kind::Nic => {
                let end = crate::criteria::summary::nic_window_end(sim);
                let t_end = end.unwrap_or(criteria::NIC_WINDOW_NO_CONTACT_S);
                let last = sim
                    .t
                    .iter()
                    .filter(|&&t| criteria::in_window(t, t_end))
                    .count();
                let moves = matches!(sim.contact, (Some(_), Some(_)))
                    .then_some("the end of the head restraint contact, which ends the NIC window");
                (0..last, None, moves)
            }
            Kind::Rebound => {
                let start = criteria::argmin(base.get("head_cg_x")?).unwrap_or(0);
                (
                    start..len,
                    Some("the most rearward head position, which starts the rebound window"),
                    None,
                )
            }
            _ => (0..len, None, None),
        })
    }

    /// The channels the series is made of.
    fn channels(&self) -> Vec<&str> {
        match self {
            Kind::Peak { channel, .. } => vec![channel],
            Kind::Nic => vec!["t1_ax", "head_cg_ax", "t1_vx", "head_cg_vx"],
            Kind::Nkm { shear, moment } => vec![shear, moment],
            Kind::Rebound => vec!["head_cg_vx"],
            Kind::T1Acceleration => vec!["pulse", "t1_ax"],
            Kind::HeadToT1Rotation => vec!["head_to_t1_rotation"],
        }
    }

    /// The channels whose sign change is a kink of the series (Nkm takes absolute values).
    fn absolute_values(&self) -> Vec<&str> {
        match self {
            Kind::Nkm { shear, moment } => vec![shear, moment],
            _ => Vec::new(),
        }
    }
}

/// The outputs of a run: the criteria named as in `summary.json`, then the maximum and
/// minimum of every published channel but the contact flag.
fn kinds(model: &Model, simulation: &Simulation) -> Vec<(String, String, Kind)> {
    let head = model
        .anatomy()
        .map(|a| model.pivots[a.head_pivot].name.clone());
    let mut kinds = vec![
        ("nic_max".to_string(), "m^2/s^2".to_string(), Kind::Nic),
        (
            "rebound_velocity".to_string(),
            "m/s".to_string(),
            Kind::Rebound,
        ),
        (
            "t1_acc_max_g".to_string(),
            "g".to_string(),
            Kind::T1Acceleration,
        ),
        (
            "head_to_t1_rotation_min_deg".to_string(),
            "deg".to_string(),
            Kind::HeadToT1Rotation,
        ),
    ];
    if let Some(head) = head {
        kinds.insert(
            1,
            (
                "nkm.max".to_string(),
                "1".to_string(),
                Kind::Nkm {
                    shear: format!("shear_{head}"),
                    moment: format!("moment_{head}"),
                },
            ),
        );
    }
    for channel in &simulation.channels {
        if channel.auxiliary || FLAG_CHANNELS.contains(&channel.name.as_str()) {
            continue;
        }
        for (suffix, sign) in [("max", 1.0), ("min", -1.0)] {
            kinds.push((
                format!("{}.{suffix}", channel.name),
                channel.unit.clone(),
                Kind::Peak {
                    channel: channel.name.clone(),
                    sign,
                },
            ));
        }
    }
    kinds
}

/// Each output's value and its derivative with respect to each parameter, from each
/// parameter's channel derivatives and root crossings' sides (those of `simulation.events`,
/// at the [`KINK_POINTS`]).
fn outputs(
    model: &Model,
    simulation: &Simulation,
    parameters: &[Parameter],
    runs: &[SensitivityRun],
) -> Result<Vec<Output>, RunError> {
    let base = Columns::of(simulation, &simulation.columns);
    let t = &simulation.t;
    let sample = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let mut outputs = Vec::new();
    for (name, unit, kind) in kinds(model, simulation) {
        let series = kind.series(&base, None)?;
        let (window, moving_start, moving_end) = kind.window(simulation, &base)?;
        let Some(offset) = criteria::argmax(&series[window.clone()]) else {
            continue;
        };
        let peak = window.start + offset;
        let sign = if kind.negated() { -1.0 } else { 1.0 };
        let value = sign * series[peak];
        let t_peak = t[peak];
        let (kink, mut shared) = kink_at(simulation, &kind, t_peak, sample);
        if peak == window.start && peak > 0 {
            shared = shared.or(moving_start.map(|m| format!("the peak is at {m}")));
        }
        if peak + 1 == window.end && window.end < series.len() {
            shared = shared.or(moving_end.map(|m| format!("the peak is at {m}")));
        }
        for channel in kind.absolute_values() {
            let values = base.get(channel)?;
            let around = &values[peak.saturating_sub(1)..(peak + 2).min(values.len())];
            if around.iter().any(|v| v.signum() != values[peak].signum()) {
                shared = shared.or(Some(format!("`{channel}` changes sign at the peak")));
            }
        }
        let maxima = local_maxima(&series, &window, peak);
        let mut per_parameter = Vec::with_capacity(parameters.len());
        for (parameter, (columns, sides)) in parameters.iter().zip(runs) {
            let tangent = kind.series(&base, Some(&Columns::of(simulation, columns)))?;
            let mut derivative = sign * tangent[peak];
            let mut note = None;
            let mut not_differentiable = shared.clone();
            if let Some(e) = kink {
                let root = &simulation.roots[simulation.events[e].root];
                // a derivative this small next to y/p is zero for the sides' comparison
                let floor = 1e-6 * (value / parameter.scale()).abs();
                match corner(&kind, simulation, &sides[e], floor)? {
                    Corner::Smooth => {}
                    Corner::At(d) => {
                        derivative = sign * d;
                        note = Some(format!(
                            "the peak is at the kink of `{root}` ({:.2} ms): the derivative includes the kink's motion",
                            simulation.events[e].t * 1e3
                        ));
                    }
                    Corner::Undefined(reason) => {
                        not_differentiable = not_differentiable
                            .or(Some(format!("`{root}` switches at the peak: {reason}")));
                    }
                }
            }
            let jump = maxima.iter().find_map(|&i| {
                let gap = series[peak] - series[i];
                let closing = (tangent[i] - sign * derivative).abs();
                (gap <= JUMP_FRACTION * parameter.scale() * closing).then(|| {
                    format!(
                        "the local maximum at {:.2} ms overtakes the peak ({:.2} ms) within a {} % change",
                        t[i] * 1e3,
                        t_peak * 1e3,
                        JUMP_FRACTION * 100.0
                    )
                })
            });
            let not_differentiable = not_differentiable.or(jump).or_else(|| {
                (!derivative.is_finite()).then(|| "the derivative is not finite".to_string())
            });
            let normalised = if value != 0.0 && parameter.value != 0.0 {
                parameter.value / value * derivative
            } else {
                f64::NAN
            };
            per_parameter.push(Derivative {
                derivative,
                normalised,
                not_differentiable,
                note,
            });
        }
        outputs.push(Output {
            name,
            unit,
            value,
            t: t_peak,
            derivatives: per_parameter,
        });
    }
    Ok(outputs)
}

/// The root crossing (an index of `simulation.events`) within 1.5 samples of a peak at
/// `t_peak` whose kink the peak may sit on, or why the peak cannot be differentiated there.
///
/// A CFC filter smooths a kink away: when every channel of the output is filtered, no
/// crossing counts; when only some are, the output is not differentiable there.
fn kink_at(
    simulation: &Simulation,
    kind: &Kind,
    t_peak: f64,
    sample: f64,
) -> (Option<usize>, Option<String>) {
    let near: Vec<usize> = (0..simulation.events.len())
        .filter(|&e| (simulation.events[e].t - t_peak).abs() <= 1.5 * sample)
        .collect();
    let filtered = kind
        .channels()
        .iter()
        .filter(|c| simulation.filters.contains_key(**c))
        .count();
    match near.as_slice() {
        [] => (None, None),
        _ if filtered == kind.channels().len() => (None, None),
        [_, _, ..] => {
            let names: Vec<String> = near
                .iter()
                .map(|&e| format!("`{}`", simulation.roots[simulation.events[e].root]))
                .collect();
            (
                None,
                Some(format!("{} switch at the peak", names.join(" and "))),
            )
        }
        [e] if filtered > 0 => (
            None,
            Some(format!(
                "`{}` switches at the peak, and only some of the output's channels are filtered",
                simulation.roots[simulation.events[*e].root]
            )),
        ),
        [e] => (Some(*e), None),
    }
}

/// What a root crossing near the peak makes of the peak's derivative.
enum Corner {
    /// The series keeps its direction through the kink: the maximum is not at it, and the
    /// envelope rule at the sample holds.
    Smooth,
    /// The maximum is the kink (the series rises into it and falls after): its derivative,
    /// the series' derivative at the kink plus its rate times the kink's motion in time.
    At(f64),
    /// The kink's motion is undefined, or the two sides disagree.
    Undefined(String),
}

/// The peak of `kind`'s series at a root crossing, from the crossing's two sides: at a
/// corner, `C(p) = y(τ(p), p)`, so `C' = ∂y/∂p + ẏ·τ'` with `τ' = −(∂g/∂p)/(dg/dt)` from the
/// root function g, at τ: from each side, extrapolated linearly from the side's two points
/// ([`KINK_POINTS`]); the two agree since y is continuous there (checked, to 1e-3 or
/// `floor`).
fn corner(
    kind: &Kind,
    simulation: &Simulation,
    sides: &[KinkSide; 4],
    floor: f64,
) -> Result<Corner, RunError> {
    // (rate, the total derivative ∂y/∂p + ẏ·τ') at one point
    let at = |side: &KinkSide| -> Result<(f64, f64), RunError> {
        let values = instant(&side.values);
        let base = Columns::of(simulation, &values);
        let rates = instant(&side.rates);
        let derivatives = instant(&side.derivatives);
        let rate = kind.series(&base, Some(&Columns::of(simulation, &rates)))?[0];
        let derivative = kind.series(&base, Some(&Columns::of(simulation, &derivatives)))?[0];
        let motion = -side.root_derivative / side.root_rate;
        Ok((rate, derivative + rate * motion))
    };
    let points = [
        at(&sides[0])?,
        at(&sides[1])?,
        at(&sides[2])?,
        at(&sides[3])?,
    ];
    if !(points[1].0 > 0.0 && points[2].0 < 0.0) {
        return Ok(Corner::Smooth);
    }
    if points.iter().any(|p| !p.1.is_finite()) {
        return Ok(Corner::Undefined(
            "the root function does not cross, it touches zero".into(),
        ));
    }
    let left = 2.0 * points[1].1 - points[0].1;
    let right = 2.0 * points[2].1 - points[3].1;
    if (left - right).abs() > 1e-3 * (left.abs() + right.abs()) + floor {
        return Ok(Corner::Undefined(format!(
            "its two sides give {left:e} and {right:e}"
        )));
    }
    Ok(Corner::At(0.5 * (left + right)))
}

/// The samples of `window` other than `peak` that could take its place: interior local
/// maxima not next to it, and the window's ends.
fn local_maxima(series: &[f64], window: &Range<usize>, peak: usize) -> Vec<usize> {
    let w = &series[window.clone()];
    (0..w.len())
        .filter(|&i| {
            let left = i == 0 || w[i] >= w[i - 1];
            let right = i + 1 == w.len() || w[i] > w[i + 1];
            left && right
        })
        .map(|i| window.start + i)
        .filter(|&i| i.abs_diff(peak) > 1)
        .collect()
}

/// The headline outputs printed by the command line: NICmax, Nkm, then the peaks of the OC
/// and C7-T1 moments, the C5-C6 shear and the head angular acceleration, through the roles.
pub fn headline(model: &Model) -> Vec<String> {
    let roles = Roles::of(model);
    let channels: Vec<String> = CHANNELS
        .iter()
        .filter_map(|&c| roles.channel(c).ok())
        .collect();
    ["nic_max".to_string(), "nkm.max".to_string()]
        .into_iter()
        .chain(
            channels
                .iter()
                .flat_map(|c| [format!("{c}.max"), format!("{c}.min")]),
        )
        .collect()
}

/// The file of the local sensitivities.
pub const SENSITIVITY_FILE: &str = "sensitivity.csv";

/// The header of `sensitivity.csv`.
pub const SENSITIVITY_COLUMNS: [&str; 10] = [
    "output",
    "parameter",
    "value",
    "parameter_value",
    "derivative",
    "normalised",
    "differentiable",
    "unit",
    "parameter_unit",
    "note",
];

/// The tornado chart of one output.
pub fn tornado_file(output: &str) -> String {
    format!("tornado_{output}.svg")
}

/// The tornado chart of the output `name` as SVG, `None` if the run has no such output.
pub fn tornado_svg(local: &Local, name: &str) -> Result<Option<String>, SensitivityError> {
    local
        .output(name)
        .map(|output| super::chart::tornado(output, &local.parameters))
        .transpose()
}

/// `sensitivity.csv`: one row per output and parameter, numbers in Rust's shortest
/// round-trip form, an undefined normalised sensitivity empty.
pub fn sensitivity_csv(local: &Local) -> Vec<u8> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    let number = |v: f64| {
        if v.is_finite() {
            v.to_string()
        } else {
            String::new()
        }
    };
    // writing to memory cannot fail
    writer.write_record(SENSITIVITY_COLUMNS).expect("in memory");
    for output in &local.outputs {
        for (parameter, d) in local.parameters.iter().zip(&output.derivatives) {
            writer
                .write_record([
                    output.name.clone(),
                    parameter.path.clone(),
                    number(output.value),
                    number(parameter.value),
                    number(d.derivative),
                    number(d.normalised),
                    d.not_differentiable.is_none().to_string(),
                    output.unit.clone(),
                    parameter.unit.clone(),
                    d.not_differentiable
                        .clone()
                        .or_else(|| d.note.clone())
                        .unwrap_or_default(),
                ])
                .expect("in memory");
        }
    }
    writer.into_inner().expect("in memory")
}

/// Write `dir/sensitivity.csv` and one tornado chart `dir/tornado_<output>.svg` per output,
/// renamed into place only when every one is complete. Returns the paths.
pub fn write(
    dir: &std::path::Path,
    local: &Local,
) -> Result<Vec<std::path::PathBuf>, SensitivityError> {
    let io = |path: &std::path::Path| {
        let path = path.to_path_buf();
        move |source| SensitivityError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut staged = crate::present::files::Staged::new();
    let csv = dir.join(SENSITIVITY_FILE);
    staged
        .write(&csv, &sensitivity_csv(local))
        .map_err(io(&csv))?;
    for output in &local.outputs {
        let svg = super::chart::tornado(output, &local.parameters)?;
        let path = dir.join(tornado_file(&output.name));
        staged.write(&path, svg.as_bytes()).map_err(io(&path))?;
    }
    staged.commit().map_err(io(dir))
}

/// The `count` largest normalised sensitivities of each of `outputs`, as a text table.
pub fn table(local: &Local, outputs: &[String], count: usize) -> String {
    let mut text = format!(
        "{:<24} {:<36} {:>12} {:>14}  {}\n",
        "output", "parameter", "normalised", "derivative", "note"
    );
    for name in outputs {
        let Some(output) = local.output(name) else {
            continue;
        };
        for (parameter, d) in largest(local, output, count) {
            text.push_str(&format!(
                "{:<24} {:<36} {:>12.4} {:>14.6e}  {}\n",
                output.name,
                parameter.path,
                d.normalised,
                d.derivative,
                d.not_differentiable
                    .as_deref()
                    .map_or(String::new(), |r| format!("not differentiable: {r}"))
            ));
        }
    }
    text
}

/// The `count` parameters with the largest |normalised| sensitivity of `output` (undefined
/// ones last), largest first.
pub fn largest<'l>(
    local: &'l Local,
    output: &'l Output,
    count: usize,
) -> Vec<(&'l Parameter, &'l Derivative)> {
    let mut pairs: Vec<(&Parameter, &Derivative)> =
        local.parameters.iter().zip(&output.derivatives).collect();
    let key = |d: &Derivative| {
        if d.normalised.is_finite() {
            d.normalised.abs()
        } else {
            -1.0
        }
    };
    pairs.sort_by(|a, b| key(b.1).total_cmp(&key(a.1)));
    pairs.truncate(count);
    pairs
}
