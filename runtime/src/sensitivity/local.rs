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
    let model = &prepared.model;
    let dynamics = &*prepared.dynamics;
    let layout = dynamics.layout();
    let (n, nc) = (layout.n(), layout.channels.len());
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
    let trajectory = solve::integrate_with_sensitivities(
        dynamics,
        &pulse,
        &simulate::breakpoints(model),
        &y0,
        t,
        options,
        std::slice::from_ref(&sensitivity),
    )?;
    let mut columns: Vec<Vec<f64>> = (0..nc).map(|_| Vec::with_capacity(t.len())).collect();
    let mut work = solve::Workspace::new(n);
    let (mut qdd, mut sdd, mut out) = (vec![0.0; n], vec![0.0; n], vec![0.0; nc]);
    for (k, &tk) in t.iter().enumerate() {
        let y = trajectory.sample(k);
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
        for (column, v) in columns.iter_mut().zip(&out) {
            column.push(v / scale);
        }
    }
    let rate = (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]);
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
    Ok(columns)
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
    let derivatives: Vec<Vec<Vec<f64>>> = parameters
        .par_iter()
        .map_init(
            || Prepared::new(model.clone(), compiled),
            |own, parameter| match own {
                Ok(own) => channel_derivatives(own, options, &simulation, parameter),
                Err(e) => Err(RunError::Model(e.to_string())),
            },
        )
        .collect::<Result<_, RunError>>()?;
    let sensitivities_ms = started.elapsed().as_secs_f64() * 1e3;
    let outputs = outputs(&prepared.model, &simulation, &parameters, &derivatives)?;
    Ok(Local {
        model: prepared.model.name.clone(),
        parameters,
        outputs,
        simulation_ms,
        sensitivities_ms,
    })
}

/// The columns of a run by channel name.
struct Columns<'a> {
    simulation: &'a Simulation,
    columns: &'a [Vec<f64>],
}

impl Columns<'_> {
    fn get(&self, name: &str) -> Result<&[f64], RunError> {
        self.simulation
            .channels
            .iter()
            .position(|c| c.name == name)
            .map(|i| self.columns[i].as_slice())
            .ok_or_else(|| RunError::Model(format!("no channel `{name}`, which the criteria need")))
    }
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
            let mut sum = vec![0.0; base.simulation.t.len()];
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
    fn window(&self, base: &Columns) -> Result<Window, RunError> {
        let sim = base.simulation;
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

/// Each output's value and its derivative with respect to each parameter.
fn outputs(
    model: &Model,
    simulation: &Simulation,
    parameters: &[Parameter],
    derivatives: &[Vec<Vec<f64>>],
) -> Result<Vec<Output>, RunError> {
    let base = Columns {
        simulation,
        columns: &simulation.columns,
    };
    let sample =
        (simulation.t[simulation.t.len() - 1] - simulation.t[0]) / (simulation.t.len() - 1) as f64;
    let kinks: Vec<(f64, &str)> = simulation
        .events
        .iter()
        .map(|e| (e.t, simulation.roots[e.root].as_str()))
        .collect();
    let mut outputs = Vec::new();
    for (name, unit, kind) in kinds(model, simulation) {
        let series = kind.series(&base, None)?;
        let (window, moving_start, moving_end) = kind.window(&base)?;
        let Some(offset) = criteria::argmax(&series[window.clone()]) else {
            continue;
        };
        let peak = window.start + offset;
        let sign = if kind.negated() { -1.0 } else { 1.0 };
        let value = sign * series[peak];
        let t_peak = simulation.t[peak];
        // reasons that hold for every parameter
        let mut shared = None;
        if let Some((t, root)) = kinks
            .iter()
            .find(|(t, _)| (t - t_peak).abs() <= 1.5 * sample)
        {
            shared = Some(format!(
                "`{root}` switches at {:.2} ms, at the peak ({:.2} ms)",
                t * 1e3,
                t_peak * 1e3
            ));
        }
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
        for (parameter, columns) in parameters.iter().zip(derivatives) {
            let d = Columns {
                simulation,
                columns,
            };
            let tangent = kind.series(&base, Some(&d))?;
            let derivative = sign * tangent[peak];
            let jump = maxima.iter().find_map(|&i| {
                let gap = series[peak] - series[i];
                let closing = (tangent[i] - tangent[peak]).abs();
                (gap <= JUMP_FRACTION * parameter.scale() * closing).then(|| {
                    format!(
                        "the local maximum at {:.2} ms overtakes the peak ({:.2} ms) within a {} % change",
                        simulation.t[i] * 1e3,
                        t_peak * 1e3,
                        JUMP_FRACTION * 100.0
                    )
                })
            });
            let not_differentiable = shared.clone().or(jump).or_else(|| {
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
    "reason",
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
                    d.not_differentiable.clone().unwrap_or_default(),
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
