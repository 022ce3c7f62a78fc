//! The summary of a run: scenario, channel peaks, criteria, thresholds, S-shape, ramping and
//! solver facts, as `summary.json` holds them.

use super::{Nkm, Peak, Ramping, SShape, Threshold};
use crate::criteria;
use crate::error::RunError;
use crate::simulate::Simulation;
use serde::Serialize;
use std::collections::BTreeMap;
use whiplash_spec::Model;

/// The scenario values of a run, SI.
#[derive(Clone, Debug, Serialize)]
pub struct ScenarioSummary {
    /// Velocity change of the struck vehicle (m/s), when the pulse is a half-sine.
    pub delta_v: Option<f64>,
    /// Pulse duration (s), when the pulse is a half-sine.
    pub pulse_duration: Option<f64>,
    /// Peak pulse acceleration (m/s²), when the pulse is a half-sine.
    pub pulse_peak: Option<f64>,
    /// Backset (m), when the model has a head restraint.
    pub backset: Option<f64>,
    /// Whether the head restraint acts.
    pub head_restraint: bool,
    /// Awareness factor on the pivot stiffness and damping.
    pub awareness: f64,
    /// Gravity (m/s²).
    pub gravity: f64,
    /// Whether the posture is preloaded to equilibrium.
    pub posture_preload: bool,
    /// Simulated time (s).
    pub duration: f64,
    /// Output sample rate (Hz).
    pub sample_rate: f64,
}

/// The criteria of a run (defined in docs/outputs.md, "Injury criteria and kinematic measures").
#[derive(Clone, Debug, Serialize)]
pub struct Criteria {
    /// NICmax (m²/s²).
    pub nic_max: f64,
    /// Nkm at OC, per class and overall.
    pub nkm: Nkm,
    /// First head restraint contact (ms), null if none.
    pub hrc_start_ms: Option<f64>,
    /// End of the first head restraint contact (ms), null if none or unreleased.
    pub hrc_end_ms: Option<f64>,
    /// Largest forward head CG velocity after its most rearward position (m/s).
    pub rebound_velocity: f64,
    /// Peak T1 x acceleration (g).
    pub t1_acc_max_g: f64,
    /// Most rearward head-to-T1 rotation (deg).
    pub head_to_t1_rotation_min_deg: f64,
}

/// Solver facts of a run.
#[derive(Clone, Debug, Serialize)]
pub struct SolverSummary {
    /// Method.
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Steps taken.
    pub steps: usize,
    /// Right-hand side evaluations.
    pub rhs_evals: usize,
    /// Jacobian evaluations.
    pub jacobian_evals: usize,
    /// Wall time of the solve and the channels (ms).
    pub wall_ms: f64,
}

/// Everything `summary.json` holds.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Model name.
    pub model: String,
    /// Scenario values.
    pub scenario: ScenarioSummary,
    /// Peaks of every published channel.
    pub channels: BTreeMap<String, Peak>,
    /// The unit of every published channel (`N*m`, `rad/s^2`).
    pub units: BTreeMap<String, String>,
    /// The CFC class each filtered channel had (published or auxiliary), by name; empty when
    /// nothing was filtered, as by default.
    pub filters: BTreeMap<String, u32>,
    /// Injury criteria.
    pub criteria: Criteria,
    /// The criteria beside their published thresholds.
    pub thresholds: Vec<Threshold>,
    /// The S-shape of the cervical spine, null when it does not occur.
    pub s_shape: Option<SShape>,
    /// Upward ramping of the head in the T1 frame.
    pub ramping: Ramping,
    /// Solver facts.
    pub solver: SolverSummary,
}

/// The scenario of a model.
pub fn scenario_summary(model: &Model) -> ScenarioSummary {
    let half_sine = model.pulse.half_sine();
    ScenarioSummary {
        delta_v: half_sine.map(|h| h.0),
        pulse_duration: half_sine.map(|h| h.1),
        pulse_peak: half_sine.map(|(dv, t)| std::f64::consts::PI * dv / (2.0 * t)),
        backset: model.head_restraint.as_ref().map(|h| h.backset),
        head_restraint: model.head_restraint.as_ref().is_some_and(|h| h.enabled),
        awareness: model.scenario.awareness,
        gravity: model.gravity,
        posture_preload: model.posture == whiplash_spec::model::Posture::Equilibrium,
        duration: model.scenario.duration,
        sample_rate: model.scenario.sample_rate,
    }
}

/// The end of the NIC window of [`criteria::nic_max`] (s): the end of the first head restraint
/// contact, the end of the run if the head stays in contact, `None` without contact.
pub(crate) fn nic_window_end(sim: &Simulation) -> Option<f64> {
    match sim.contact {
        (Some(_), Some(end)) => Some(end),
        (Some(_), None) => sim.t.last().copied(),
        _ => None,
    }
}

/// Peaks, criteria and kinematic measures of a simulation.
pub fn summarize(model: &Model, sim: &Simulation) -> Result<Summary, RunError> {
    let column = |name: &str| {
        sim.column(name).ok_or_else(|| {
            RunError::Model(format!(
                "model `{}` has no channel `{name}`, which the criteria need",
                model.name
            ))
        })
    };
    let t = &sim.t;
    let mut channels = BTreeMap::new();
    let mut units = BTreeMap::new();
    for (info, values) in sim.channels.iter().zip(&sim.columns) {
        if !info.auxiliary {
            channels.insert(info.name.clone(), criteria::peak(t, values));
            units.insert(info.name.clone(), info.unit.clone());
        }
    }
    let filters = sim
        .filters
        .iter()
        .map(|(name, class)| (name.clone(), class.number()))
        .collect();
    let anatomy = model
        .anatomy()
        .ok_or_else(|| RunError::Model(format!("model `{}` has no head body", model.name)))?;
    let head_pivot = &model.pivots[anatomy.head_pivot].name;
    let a_rel: Vec<f64> = column("t1_ax")?
        .iter()
        .zip(column("head_cg_ax")?)
        .map(|(a, b)| a - b)
        .collect();
    let v_rel: Vec<f64> = column("t1_vx")?
        .iter()
        .zip(column("head_cg_vx")?)
        .map(|(a, b)| a - b)
        .collect();
    let nic = criteria::nic_series(&a_rel, &v_rel);
    let (start, end) = sim.contact;
    let window_end = nic_window_end(sim);
    let shear = column(&format!("shear_{head_pivot}"))?;
    let moment = column(&format!("moment_{head_pivot}"))?;
    let nkm = criteria::nkm(shear, moment);
    let nic_max = criteria::nic_max(t, &nic, window_end);
    let mut lower_neck = vec![0.0; t.len()];
    for pivot in &model.pivots[anatomy.lower_neck_pivots] {
        for (sum, v) in lower_neck
            .iter_mut()
            .zip(column(&format!("phi_{}", pivot.name))?)
        {
            *sum += v;
        }
    }
    let phi_head = column(&format!("phi_{head_pivot}"))?;
    let criteria = Criteria {
        nic_max,
        nkm,
        hrc_start_ms: start.map(|s| s * 1e3),
        hrc_end_ms: end.map(|e| e * 1e3),
        rebound_velocity: criteria::rebound_velocity(column("head_cg_x")?, column("head_cg_vx")?),
        t1_acc_max_g: criteria::t1_acc_max_g(column("pulse")?, column("t1_ax")?),
        head_to_t1_rotation_min_deg: criteria::min_value(column("head_to_t1_rotation")?),
    };
    let thresholds = criteria::thresholds(nic_max, nkm.max, criteria::min_value(moment));
    Ok(Summary {
        model: model.name.clone(),
        scenario: scenario_summary(model),
        channels,
        units,
        filters,
        criteria,
        thresholds,
        s_shape: criteria::s_shape_of_sum(t, &lower_neck, phi_head),
        ramping: criteria::ramping(t, column("head_cg_in_t1_y")?),
        solver: SolverSummary {
            method: sim.options.method.to_string(),
            rtol: sim.options.rtol,
            atol: sim.options.atol,
            steps: sim.stats.steps,
            rhs_evals: sim.stats.rhs_evals,
            jacobian_evals: sim.stats.jacobian_evals,
            wall_ms: sim.wall_ms,
        },
    })
}
