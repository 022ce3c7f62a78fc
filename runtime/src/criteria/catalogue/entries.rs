//! The catalogue's entries: every criterion, kinematic measure and peak statistic as data,
//! with the functions of their own that some of them are computed by and the columns those
//! read.

use super::{
    Against, CHANNEL, CHANNEL_TANGENT, Compute, EURO_NCAP_2026, Entry, Envelope, Field, Group,
    Limit, Place, Run, Series, Window, channel_peak,
};
use crate::criteria::{self, G, Peak, RAMPING_WINDOW_S, S_SHAPE_WINDOW_S};
use crate::equations::roles::{ChannelRef, NECK_AXIAL, NECK_MOMENT, NECK_SHEAR, Role, Roles};
use crate::error::RunError;
use whiplash_spec::Model;

/// A channel in words: its default model's name with the role (`shear_<head pivot>`).
pub(super) fn channel_words(channel: ChannelRef) -> String {
    match channel {
        ChannelRef::Head(name) | ChannelRef::Named(name) => name.to_string(),
        ChannelRef::Pivot(quantity, role) => {
            let role = match role {
                Role::HeadPivot => "head pivot",
                Role::LowerNeckPivot => "lower-neck pivot",
                Role::MidNeckPivot => "mid-neck pivot",
            };
            format!("{quantity}_<{role}>")
        }
    }
}

const UPPER_NECK_SHEAR: ChannelRef = ChannelRef::Pivot(NECK_SHEAR.quantity, Role::HeadPivot);
const UPPER_NECK_AXIAL: ChannelRef = ChannelRef::Pivot(NECK_AXIAL.quantity, Role::HeadPivot);
const UPPER_NECK_MOMENT: ChannelRef = ChannelRef::Pivot(NECK_MOMENT.quantity, Role::HeadPivot);

/// NIC's series: T1's and the head CG's x accelerations and velocities.
const NIC: Series = Series {
    channels: &[
        ChannelRef::Named("t1_ax"),
        ChannelRef::Head("head_cg_ax"),
        ChannelRef::Named("t1_vx"),
        ChannelRef::Head("head_cg_vx"),
    ],
    value: |x| criteria::nic(x[0] - x[1], x[2] - x[3]),
    tangent: |x, d| 0.2 * (d[0] - d[1]) + 2.0 * (x[2] - x[3]) * (d[2] - d[3]),
    absolute: &[],
    formula: "0.2·(`t1_ax` − `head_cg_ax`) + (`t1_vx` − `head_cg_vx`)²",
};

/// Nkm's series at the head pivot.
const NKM: Series = Series {
    channels: &[UPPER_NECK_SHEAR, UPPER_NECK_MOMENT],
    value: |x| criteria::nkm_at(x[0], x[1]),
    tangent: |x, d| {
        x[0].signum() * d[0] / criteria::NKM_FX_INT_N
            + x[1].signum() * d[1] / criteria::nkm_moment_intercept(x[1])
    },
    absolute: &[0, 1],
    formula: "|`shear_<head pivot>`|/845 N + |`moment_<head pivot>`|/M_int",
};

/// The published limits of NIC.
const NIC_LIMITS: &[Limit] = &[
    Limit {
        name: "NIC",
        group: Group::Published,
        value: 15.0,
        higher_performance: None,
        against: Against::Value,
        source: "Boström et al. (1996)",
    },
    Limit {
        name: "NIC, Euro NCAP medium pulse",
        group: Group::EuroNcapMedium,
        value: 24.0,
        higher_performance: Some(11.0),
        against: Against::Value,
        source: EURO_NCAP_2026,
    },
    Limit {
        name: "NIC, Euro NCAP high pulse",
        group: Group::EuroNcapHigh,
        value: 23.0,
        higher_performance: Some(13.0),
        against: Against::Value,
        source: EURO_NCAP_2026,
    },
];

/// The magnitude of the most negative head pivot moment over the run (its peak, as
/// `summary.json` has it), `max(−min, 0)` (N·m); NaN stays NaN.
fn extension_moment(run: &Run<'_>) -> Result<f64, RunError> {
    let min = channel_peak(run.simulation, &run.name(UPPER_NECK_MOMENT)?)?.min;
    // `f64::max` would turn NaN into 0; keep NaN visible instead
    Ok(if min.is_nan() {
        f64::NAN
    } else {
        (-min).max(0.0)
    })
}

/// Nkm's classes and maximum at the head pivot, over the samples and the located root
/// crossings (as [`extreme_at`] takes a peak: a class's maximum is the larger).
fn nkm(run: &Run<'_>, _: &[&[f64]]) -> Result<Option<Vec<f64>>, RunError> {
    let (shear, moment) = (
        run.column(UPPER_NECK_SHEAR)?,
        run.column(UPPER_NECK_MOMENT)?,
    );
    let mut n = criteria::nkm(shear, moment);
    let t = run.t();
    for (_, at, x) in run.crossings(NKM.channels)? {
        if t.is_empty() || at < t[0] || at > t[t.len() - 1] {
            continue;
        }
        let at_crossing = criteria::nkm(&x[..1], &x[1..]);
        n.nfa = n.nfa.max(at_crossing.nfa);
        n.nea = n.nea.max(at_crossing.nea);
        n.nfp = n.nfp.max(at_crossing.nfp);
        n.nep = n.nep.max(at_crossing.nep);
        n.max = n.max.max(at_crossing.max);
    }
    Ok(Some(vec![n.nfa, n.nea, n.nfp, n.nep, n.max]))
}

/// An own function that reads no column beyond its series' (Nkm's is its series).
fn reads_nothing(_: &Model) -> Result<Vec<String>, RunError> {
    Ok(Vec::new())
}

/// The model's name of `channel`, which the criteria need.
fn name_in(model: &Model, channel: ChannelRef) -> Result<String, RunError> {
    Roles::of(model)
        .channel(channel)
        .map_err(|missing| RunError::Lacks {
            model: model.name.clone(),
            missing,
        })
}

/// The columns [`s_shape`] reads: every lower-neck pivot's rotation and the head pivot's.
fn reads_s_shape(model: &Model) -> Result<Vec<String>, RunError> {
    let anatomy = model.anatomy().ok_or_else(|| RunError::NoHead {
        model: model.name.clone(),
        needs: "the criteria need",
    })?;
    let mut names: Vec<String> = model.pivots[anatomy.lower_neck_pivots.clone()]
        .iter()
        .map(|pivot| format!("phi_{}", pivot.name))
        .collect();
    names.push(name_in(model, ChannelRef::Pivot("phi", Role::HeadPivot))?);
    Ok(names)
}

/// The column [`ramping`] reads.
fn reads_ramping(model: &Model) -> Result<Vec<String>, RunError> {
    Ok(vec![name_in(model, ChannelRef::Head("head_cg_in_t1_y"))?])
}

/// The channels whose columns the catalogue reads in a run of `model`: every entry's series,
/// the channel a window starts at, what its own function reads. The others' peaks come from
/// the extremes a run takes of every channel, so a run that keeps only these columns
/// (`simulate::simulate_kept`) gives every output of the catalogue to the bit.
pub fn channels_read(model: &Model) -> Result<std::collections::BTreeSet<String>, RunError> {
    let mut names = std::collections::BTreeSet::new();
    for entry in CATALOGUE {
        for &channel in entry.series.iter().flat_map(|s| s.channels) {
            names.insert(name_in(model, channel)?);
        }
        if let Window::FromMinimum { channel, .. } = entry.window {
            names.insert(name_in(model, channel)?);
        }
        names.extend(entry.compute.reads(model)?);
    }
    Ok(names)
}

/// The first head restraint contact's start (ms).
fn contact_start(run: &Run<'_>, _: &[&[f64]]) -> Result<Option<Vec<f64>>, RunError> {
    Ok(run.simulation.contact.0.map(|s| vec![s * 1e3]))
}

/// The first head restraint contact's end (ms).
fn contact_end(run: &Run<'_>, _: &[&[f64]]) -> Result<Option<Vec<f64>>, RunError> {
    Ok(run.simulation.contact.1.map(|e| vec![e * 1e3]))
}

/// The S-shape, from the sum of the lower-neck pivots' rotations and the head pivot's (the
/// columns [`reads_s_shape`] names, the head pivot's last).
fn s_shape(run: &Run<'_>, columns: &[&[f64]]) -> Result<Option<Vec<f64>>, RunError> {
    let t = run.t();
    let (phi_head, lower_neck_pivots) = columns
        .split_last()
        .expect("reads_s_shape names the head pivot's rotation");
    let mut lower_neck = vec![0.0; t.len()];
    for column in lower_neck_pivots {
        for (sum, v) in lower_neck.iter_mut().zip(*column) {
            *sum += v;
        }
    }
    Ok(criteria::s_shape_of_sum(t, &lower_neck, phi_head).map(|s| {
        vec![
            s.start_ms,
            s.end_ms,
            s.max_oc_flexion_deg,
            s.min_lower_extension_deg,
        ]
    }))
}

/// The ramping of the head CG in the T1 frame (the column [`reads_ramping`] names).
fn ramping(run: &Run<'_>, columns: &[&[f64]]) -> Result<Option<Vec<f64>>, RunError> {
    let r = criteria::ramping(run.t(), columns[0]);
    Ok(Some(vec![r.max_rise_m, r.t_ms]))
}

/// NICmax, the first entry of the catalogue: the report plots its series and charts its
/// sensitivities by this entry, not by its key.
pub const NIC_MAX: Entry = Entry {
    key: "nic_max",
    title: "NICmax",
    place: Place::Criteria,
    unit: "m^2/s^2",
    fields: &[],
    headline: None,
    description: "NICmax: the largest NIC, 0.2·a_rel + v_rel² of T1 relative to the head CG along x, over its window",
    window: Window::Nic,
    series: Some(NIC),
    envelope: Envelope::Maximum,
    compute: Compute::Extreme,
    limits: NIC_LIMITS,
    studied: true,
    nullable: false,
};

const ONE: &str = "1";

/// Every criterion and kinematic measure, in the order of `summary.json`, the sweep table
/// and `sensitivity.csv`.
pub const CATALOGUE: &[Entry] = &[
    NIC_MAX,
    Entry {
        key: "nkm",
        title: "Nkm",
        place: Place::Criteria,
        unit: "",
        fields: &[
            Field {
                key: "nfa",
                unit: ONE,
                label: "NFA",
                description: "the largest Nkm in flexion-anterior samples",
            },
            Field {
                key: "nea",
                unit: ONE,
                label: "NEA",
                description: "the largest Nkm in extension-anterior samples",
            },
            Field {
                key: "nfp",
                unit: ONE,
                label: "NFP",
                description: "the largest Nkm in flexion-posterior samples",
            },
            Field {
                key: "nep",
                unit: ONE,
                label: "NEP",
                description: "the largest Nkm in extension-posterior samples",
            },
            Field {
                key: "max",
                unit: ONE,
                label: "max",
                description: "the largest Nkm over all samples",
            },
        ],
        headline: Some("max"),
        description: "Nkm at the head pivot: |Fx|/845 N + |My|/M_int, per load class and overall",
        window: Window::Run,
        series: Some(NKM),
        envelope: Envelope::Maximum,
        compute: Compute::Own(nkm, reads_nothing),
        limits: &[
            Limit {
                name: "Nkm",
                group: Group::Published,
                value: 1.0,
                higher_performance: None,
                against: Against::Value,
                source: "Schmitt et al. (2002)",
            },
            Limit {
                name: "OC extension moment",
                group: Group::Published,
                value: 47.5,
                higher_performance: None,
                against: Against::Own {
                    what: "the magnitude of the most negative `moment_<head pivot>` over the whole run, max(−min, 0); 0 when the head pivot never carries an extension moment",
                    unit: "N*m",
                    measure: extension_moment,
                },
                source: "the extension intercept of Nkm (Schmitt et al. 2002)",
            },
        ],
        studied: true,
        nullable: false,
    },
    Entry {
        key: "hrc_start_ms",
        title: "head restraint contact start",
        place: Place::Criteria,
        unit: "ms",
        fields: &[],
        headline: None,
        description: "the first head restraint contact's start; `null` if none",
        window: Window::Run,
        series: None,
        envelope: Envelope::NotDifferentiated,
        compute: Compute::Own(contact_start, reads_nothing),
        limits: &[],
        studied: false,
        nullable: true,
    },
    Entry {
        key: "hrc_end_ms",
        title: "head restraint contact end",
        place: Place::Criteria,
        unit: "ms",
        fields: &[],
        headline: None,
        description: "the first head restraint contact's end; `null` if none or not released",
        window: Window::Run,
        series: None,
        envelope: Envelope::NotDifferentiated,
        compute: Compute::Own(contact_end, reads_nothing),
        limits: &[],
        studied: false,
        nullable: true,
    },
    Entry {
        key: "rebound_velocity",
        title: "rebound velocity",
        place: Place::Criteria,
        unit: "m/s",
        fields: &[],
        headline: None,
        description: "the largest forward head CG velocity `head_cg_vx` after the most rearward head position",
        window: Window::FromMinimum {
            channel: ChannelRef::Head("head_cg_x"),
            what: "the most rearward head position, which starts the rebound window",
        },
        series: Some(Series {
            channels: &[ChannelRef::Head("head_cg_vx")],
            value: CHANNEL,
            tangent: CHANNEL_TANGENT,
            absolute: &[],
            formula: "`head_cg_vx`",
        }),
        envelope: Envelope::Maximum,
        compute: Compute::Extreme,
        limits: &[],
        studied: false,
        nullable: false,
    },
    Entry {
        key: "t1_acc_max_g",
        title: "T1 acceleration max",
        place: Place::Criteria,
        unit: "g",
        fields: &[],
        headline: None,
        description: "the largest T1 x acceleration relative to the ground, (a_v + `t1_ax`)/9.81 m/s², signed",
        window: Window::Run,
        series: Some(Series {
            channels: &[ChannelRef::Named("pulse"), ChannelRef::Named("t1_ax")],
            value: |x| (x[0] + x[1]) / G,
            tangent: |_, d| (d[0] + d[1]) / G,
            absolute: &[],
            formula: "(`pulse` + `t1_ax`)/9.81 m/s²",
        }),
        envelope: Envelope::Maximum,
        compute: Compute::Extreme,
        limits: &[],
        studied: false,
        nullable: false,
    },
    Entry {
        key: "head_to_t1_rotation_min_deg",
        title: "head-to-T1 rotation min",
        place: Place::Criteria,
        unit: "deg",
        fields: &[],
        headline: None,
        description: "the most rearward head-to-T1 rotation, the smallest `head_to_t1_rotation`",
        window: Window::Run,
        series: Some(Series {
            channels: &[ChannelRef::Head("head_to_t1_rotation")],
            value: CHANNEL,
            tangent: CHANNEL_TANGENT,
            absolute: &[],
            formula: "`head_to_t1_rotation`",
        }),
        envelope: Envelope::Minimum,
        compute: Compute::Extreme,
        limits: &[],
        studied: false,
        nullable: false,
    },
    Entry {
        key: "s_shape",
        title: "S-shape",
        place: Place::Summary,
        unit: "",
        fields: &[
            Field {
                key: "start_ms",
                unit: "ms",
                label: "start",
                description: "the time of the first qualifying sample",
            },
            Field {
                key: "end_ms",
                unit: "ms",
                label: "end",
                description: "the time of the last sample of the first unbroken run of qualifying samples",
            },
            Field {
                key: "max_oc_flexion_deg",
                unit: "deg",
                label: "{pivot} flexion up to",
                description: "the largest head pivot flexion φ − φ(0) over all qualifying samples (> 0)",
            },
            Field {
                key: "min_lower_extension_deg",
                unit: "deg",
                label: "lower neck down to",
                description: "the most negative lower-neck sum Σ (φ_j − φ_j(0)) over all qualifying samples (< 0)",
            },
        ],
        headline: None,
        description: "the S-shape of the cervical spine: the head pivot in flexion while the lower neck is in extension; `null` when it does not occur",
        window: Window::To(S_SHAPE_WINDOW_S),
        series: None,
        envelope: Envelope::NotDifferentiated,
        compute: Compute::Own(s_shape, reads_s_shape),
        limits: &[],
        studied: false,
        nullable: true,
    },
    Entry {
        key: "ramping",
        title: "ramping",
        place: Place::Summary,
        unit: "",
        fields: &[
            Field {
                key: "max_rise_m",
                unit: "m",
                label: "rise",
                description: "the largest rise of `head_cg_in_t1_y` above its first sample; ≥ 0",
            },
            Field {
                key: "t_ms",
                unit: "ms",
                label: "at",
                description: "the time of the first sample that attains it",
            },
        ],
        headline: None,
        description: "the rise of the head CG along the thoracic link at the start of the impact",
        window: Window::To(RAMPING_WINDOW_S),
        series: None,
        envelope: Envelope::NotDifferentiated,
        compute: Compute::Own(ramping, reads_ramping),
        limits: &[],
        studied: false,
        nullable: false,
    },
    Entry {
        key: "upper_neck_shear_max",
        title: "upper neck shear +Fx max",
        place: Place::Criteria,
        unit: "N",
        fields: &[],
        headline: None,
        description: "the largest upper neck shear force F_x in the SAE J211 sign of the ISO-MME export (`shear_<head pivot>`, positive the head pushed forward), over the NIC window",
        window: Window::Nic,
        series: Some(Series {
            channels: &[UPPER_NECK_SHEAR],
            value: |x| NECK_SHEAR.sign * x[0],
            tangent: |_, d| NECK_SHEAR.sign * d[0],
            absolute: &[],
            formula: "the SAE J211 F_x of `shear_<head pivot>`",
        }),
        envelope: Envelope::Maximum,
        compute: Compute::Extreme,
        limits: &[
            Limit {
                name: "upper neck shear +Fx, Euro NCAP medium pulse",
                group: Group::EuroNcapMedium,
                value: 190.0,
                higher_performance: Some(30.0),
                against: Against::Value,
                source: EURO_NCAP_2026,
            },
            Limit {
                name: "upper neck shear +Fx, Euro NCAP high pulse",
                group: Group::EuroNcapHigh,
                value: 210.0,
                higher_performance: Some(30.0),
                against: Against::Value,
                source: EURO_NCAP_2026,
            },
        ],
        studied: false,
        nullable: false,
    },
    Entry {
        key: "upper_neck_tension_max",
        title: "upper neck tension Fz max",
        place: Place::Criteria,
        unit: "N",
        fields: &[],
        headline: None,
        description: "the largest upper neck axial force F_z in the SAE J211 sign of the ISO-MME export (`axial_<head pivot>`, positive tension), over the NIC window",
        window: Window::Nic,
        series: Some(Series {
            channels: &[UPPER_NECK_AXIAL],
            value: |x| NECK_AXIAL.sign * x[0],
            tangent: |_, d| NECK_AXIAL.sign * d[0],
            absolute: &[],
            formula: "the SAE J211 F_z of `axial_<head pivot>`",
        }),
        envelope: Envelope::Maximum,
        compute: Compute::Extreme,
        limits: &[
            Limit {
                name: "upper neck tension Fz, Euro NCAP medium pulse",
                group: Group::EuroNcapMedium,
                value: 750.0,
                higher_performance: Some(360.0),
                against: Against::Value,
                source: EURO_NCAP_2026,
            },
            Limit {
                name: "upper neck tension Fz, Euro NCAP high pulse",
                group: Group::EuroNcapHigh,
                value: 770.0,
                higher_performance: Some(470.0),
                against: Against::Value,
                source: EURO_NCAP_2026,
            },
        ],
        studied: false,
        nullable: false,
    },
];

/// The entry called `key`.
pub fn entry(key: &str) -> Option<&'static Entry> {
    CATALOGUE.iter().find(|e| e.key == key)
}

/// One statistic of every published channel's peak, as `summary.json`'s `channels.<name>`
/// holds it and the sweep table's `<channel>_<key>` columns.
#[derive(Clone, Copy, Debug)]
pub struct PeakStatistic {
    /// Its key (`max`, `t_max`).
    pub key: &'static str,
    /// Whether it is a time (s) rather than a value in the channel's unit.
    pub time: bool,
    /// How its derivative is taken (`<channel>.max` in `sensitivity.csv`).
    pub envelope: Envelope,
    /// What it is, for `docs/outputs.md`.
    pub description: &'static str,
    /// Its value in a peak.
    pub value: fn(&Peak) -> f64,
}

impl PeakStatistic {
    /// Its unit for a channel in `unit`: that unit, or s for a time.
    pub fn unit<'u>(&self, unit: &'u str) -> &'u str {
        if self.time { "s" } else { unit }
    }
}

/// The statistics of a channel's peak, in the order of the sweep table's columns.
pub const PEAKS: [PeakStatistic; 4] = [
    PeakStatistic {
        key: "max",
        time: false,
        envelope: Envelope::Maximum,
        description: "the largest sample, or the value at a located root crossing beyond it",
        value: |p| p.max,
    },
    PeakStatistic {
        key: "t_max",
        time: true,
        envelope: Envelope::NotDifferentiated,
        description: "the time of the first sample that attains `max`, or of that crossing",
        value: |p| p.t_max,
    },
    PeakStatistic {
        key: "min",
        time: false,
        envelope: Envelope::Minimum,
        description: "the smallest sample, or the value at a located root crossing beyond it",
        value: |p| p.min,
    },
    PeakStatistic {
        key: "t_min",
        time: true,
        envelope: Envelope::NotDifferentiated,
        description: "the time of the first sample that attains `min`, or of that crossing",
        value: |p| p.t_min,
    },
];
