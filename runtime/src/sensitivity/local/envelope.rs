//! Each output of a run as the maximum of a series over a window, its value and its
//! derivative by the envelope rule, in continuous time at a kink, and the places where it is
//! not differentiable (see the parent module).

use super::{Derivative, JUMP_FRACTION, KinkSide, Output, Parameter, SensitivityRun};
use crate::criteria::{self, G, NKM_FX_INT_N, NKM_MY_EXTENSION_INT_NM, NKM_MY_FLEXION_INT_NM};
use crate::error::RunError;
use crate::simulate::Simulation;
use std::ops::Range;
use whiplash_spec::Model;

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
        if channel.auxiliary || channel.is_flag() {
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
/// at the [`KINK_POINTS`](super::KINK_POINTS)).
pub(super) fn outputs(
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
/// ([`KINK_POINTS`](super::KINK_POINTS)); the two agree since y is continuous there (checked, to 1e-3 or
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
