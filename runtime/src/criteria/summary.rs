//! The summary of a run: scenario, channel peaks, criteria, thresholds, S-shape, ramping and
//! solver facts, as `summary.json` holds them.

use super::catalogue::{self, PEAKS, Run, Values};
use super::{Peak, Threshold};
use crate::error::RunError;
use crate::scenario::HalfSineSummary;
use crate::simulate::Simulation;
use serde::Serialize;
use std::collections::BTreeMap;
use whiplash_spec::Model;

/// The scenario values of a run, SI.
#[derive(Clone, Debug, Serialize)]
pub struct ScenarioSummary {
    /// The half-sine pulse's Δv, duration and peak, when the pulse is a half-sine.
    #[serde(flatten)]
    pub pulse: HalfSineSummary,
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
    /// Where the T1 motion that drove the run came from (its file, as given), when one did:
    /// then there is no pulse, and the half-sine's values are absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t1_motion: Option<String>,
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
    /// The catalogue's criteria ([`Place::Criteria`](super::catalogue::Place)), by key.
    pub criteria: Values,
    /// The criteria beside their published thresholds.
    pub thresholds: Vec<Threshold>,
    /// The catalogue's other measures, beside `criteria` in `summary.json`: the S-shape of
    /// the cervical spine (null when it does not occur) and the ramping of the head.
    #[serde(flatten)]
    pub measures: Values,
    /// Solver facts.
    pub solver: SolverSummary,
    /// Why `criteria`, `thresholds` and the measures are empty, when they are: the model has
    /// no head (`Model::anatomy`), which every criterion and measure reads. Absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub criteria_omitted: Option<String>,
}

impl Summary {
    /// The number named `name`, as `sensitivity.csv` names its outputs: a criterion or measure
    /// (`nic_max`, `nkm.max`, `s_shape.start_ms`) or a channel's peak statistic
    /// (`moment_oc.min`, `moment_oc.t_min`); `None` when it is `null` or there is none.
    pub fn value(&self, name: &str) -> Option<f64> {
        let values = self
            .criteria
            .value(name)
            .or_else(|| self.measures.value(name));
        values.or_else(|| {
            let (channel, statistic) = name.rsplit_once('.')?;
            let peak = self.channels.get(channel)?;
            PEAKS
                .iter()
                .find(|p| p.key == statistic)
                .map(|p| (p.value)(peak))
        })
    }
}

/// The scenario of a model.
pub fn scenario_summary(model: &Model) -> ScenarioSummary {
    let t1_motion = model.scenario.t1_motion.as_ref().map(|m| m.source.clone());
    ScenarioSummary {
        // a run driven by a T1 motion does not use its pulse
        pulse: HalfSineSummary::of(model),
        backset: model.head_restraint.as_ref().map(|h| h.backset),
        head_restraint: model.head_restraint.as_ref().is_some_and(|h| h.enabled),
        awareness: model.scenario.awareness,
        gravity: model.gravity,
        posture_preload: model.posture == whiplash_spec::model::Posture::Equilibrium,
        duration: model.scenario.duration,
        sample_rate: model.scenario.sample_rate,
        t1_motion,
    }
}

/// Why a model without a head has no criteria or measures, as the summary says it.
pub fn criteria_omitted(model: &Model) -> String {
    format!(
        "{}: no neck criteria or head kinematic measures",
        crate::error::no_head(&model.name)
    )
}

/// Peaks, criteria and kinematic measures of a simulation; a model without a head (a
/// pendulum, a test rig) has its peaks and none of the others, and says why
/// ([`Summary::criteria_omitted`]).
pub fn summarize(model: &Model, sim: &Simulation) -> Result<Summary, RunError> {
    let mut channels = BTreeMap::new();
    let mut units = BTreeMap::new();
    for (c, info) in sim.channels.iter().enumerate() {
        if !info.auxiliary {
            channels.insert(info.name.clone(), catalogue::channel_peak_at(sim, c)?);
            units.insert(info.name.clone(), info.unit.clone());
        }
    }
    let filters = sim
        .filters
        .iter()
        .map(|(name, class)| (name.clone(), class.number()))
        .collect();
    let (criteria, measures, thresholds, criteria_omitted) = if model.anatomy().is_some() {
        let run = Run::new(model, sim)?;
        let (criteria, measures) = catalogue::measure(&run)?;
        let thresholds = catalogue::thresholds(&run, &[&criteria, &measures])?;
        (criteria, measures, thresholds, None)
    } else {
        let none = Values::default();
        (
            none.clone(),
            none,
            Vec::new(),
            Some(criteria_omitted(model)),
        )
    };
    Ok(Summary {
        model: model.name.clone(),
        scenario: scenario_summary(model),
        channels,
        units,
        filters,
        criteria,
        thresholds,
        measures,
        solver: SolverSummary {
            method: sim.options.method.to_string(),
            rtol: sim.options.rtol,
            atol: sim.options.atol,
            steps: sim.stats.steps,
            rhs_evals: sim.stats.rhs_evals,
            jacobian_evals: sim.stats.jacobian_evals,
            wall_ms: sim.wall_ms,
        },
        criteria_omitted,
    })
}
