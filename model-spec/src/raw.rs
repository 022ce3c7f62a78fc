//! The YAML document as written: serde types that mirror the file one to one.
//!
//! Quantities stay as the researcher wrote them (`10 cm`) until [`crate::parse_model`] converts
//! them to SI with the dimension each field needs and reports every problem at once.

use serde::{Deserialize, Serialize};
use std::fmt;

/// A quantity as written: a plain SI number or a string with a unit (`10 cm`).
#[derive(Clone, Debug, PartialEq)]
pub enum Quantity {
    /// A bare number, SI.
    Number(f64),
    /// A number with a unit, e.g. `20 km/h`.
    Text(String),
}

impl Quantity {
    /// The text of the quantity, as written.
    pub fn text(&self) -> String {
        match self {
            Quantity::Number(value) => format!("{value:?}"),
            Quantity::Text(text) => text.clone(),
        }
    }
}

impl Serialize for Quantity {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match self {
            Quantity::Number(value) => serializer.serialize_f64(*value),
            Quantity::Text(text) => serializer.serialize_str(text),
        }
    }
}

impl<'de> Deserialize<'de> for Quantity {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = Quantity;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number (SI) or a quantity with a unit such as `10 cm`")
            }
            fn visit_f64<E>(self, v: f64) -> Result<Quantity, E> {
                Ok(Quantity::Number(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<Quantity, E> {
                Ok(Quantity::Number(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<Quantity, E> {
                Ok(Quantity::Number(v as f64))
            }
            fn visit_str<E>(self, v: &str) -> Result<Quantity, E> {
                Ok(Quantity::Text(v.to_string()))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

/// A whole model file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Free text shown by `whiplash check`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    /// Gravitational acceleration, along −y (default 9.81 m/s²).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<Quantity>,
    /// The rigid links, in any order.
    pub links: Vec<Link>,
    /// The pivots joining the links to each other and the lowest one to the seat.
    pub pivots: Vec<Pivot>,
    /// Rigid bodies attached to links (the head).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<Body>,
    /// The head restraint contact, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub head_restraint: Option<HeadRestraint>,
    /// The crash pulse, written as a one-key map (`half_sine: {...}`).
    #[serde(with = "serde_norway::with::singleton_map")]
    pub pulse: Pulse,
    /// How the initial posture is held.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub posture: Option<Posture>,
    /// Muscles (DeGrooteFregly2016, rigid tendon), each a path from an origin to an insertion.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub muscles: Vec<Muscle>,
    /// Named groups of muscles that share one excitation.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub muscle_groups: Vec<MuscleGroup>,
    /// Default scenario values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<Scenario>,
}

/// A rigid link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Unique snake_case name.
    pub name: String,
    /// Mass (kg); may be 0 for a massless link that carries a body.
    pub mass: Quantity,
    /// Length from the pivot below to the pivot (or end) above (m).
    pub length: Quantity,
    /// Distance of the CG from the pivot below, along the link (default: half the length).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cg: Option<Quantity>,
    /// Moment of inertia about the CG (kg·m²), or the string `uniform rod` for m·L²/12.
    pub inertia: Quantity,
    /// Initial absolute angle from the vertical, positive forward.
    pub angle: Quantity,
}

/// A pivot between a link and the link (or the seat) below it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pivot {
    /// Unique snake_case name.
    pub name: String,
    /// The link below, or `seat` for the root pivot.
    pub below: String,
    /// The link above.
    pub above: String,
    /// The rotational spring.
    pub spring: Spring,
    /// Rotational damping (N·m·s/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Quantity>,
    /// A factor on the damping that depends on the deflection: pairs `[rotation from
    /// neutral, factor]`, rotations strictly increasing, joined by the monotone cubic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_factor: Option<Vec<(Quantity, Quantity)>>,
    /// Pivot rotation at which the spring is relaxed (default: the initial rotation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neutral: Option<Quantity>,
}

/// A rotational spring law.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// Stiffness when the pivot is flexed beyond neutral (N·m/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flexion: Option<Quantity>,
    /// Stiffness when the pivot is extended beyond neutral (N·m/rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extension: Option<Quantity>,
    /// A piecewise-linear moment–rotation table instead of the two stiffnesses:
    /// pairs `[rotation from neutral, bending moment]`, rotations strictly increasing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<(Quantity, Quantity)>>,
    /// A smooth moment–rotation table instead: the same pairs, moments non-decreasing,
    /// joined by the C¹ monotone cubic (PCHIP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smooth_table: Option<Vec<(Quantity, Quantity)>>,
    /// Exponential stiffening of the two stiffnesses past a limit in each direction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range_of_motion: Option<RangeOfMotion>,
}

/// The limits of a spring's range of motion, one in each direction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RangeOfMotion {
    /// The stiffening past the flexion limit.
    pub flexion: Stiffening,
    /// The stiffening past the extension limit.
    pub extension: Stiffening,
}

/// Exponential stiffening past a limit: `moment·(exp(x/scale) − 1 − x/scale)` at x past it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stiffening {
    /// The limit, a deflection from neutral in the side's direction, ≥ 0 (angle).
    pub limit: Quantity,
    /// The moment scale A ≥ 0 (moment).
    pub moment: Quantity,
    /// The angle scale θ > 0: the moment grows e-fold every θ past the limit (angle).
    pub scale: Quantity,
}

/// A rigid body fixed to a link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Unique snake_case name.
    pub name: String,
    /// The link it is fixed to.
    pub link: String,
    /// Mass (kg).
    pub mass: Quantity,
    /// Moment of inertia about its CG (kg·m²).
    pub inertia: Quantity,
    /// CG offset from the link's upper end, along the link (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_along: Option<Quantity>,
    /// CG offset from the link's upper end, along its anterior normal (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset_normal: Option<Quantity>,
    /// The point whose acceleration the head's acceleration channels give, relative to the
    /// CG in the body's own axes (default the CG).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measuring_point: Option<MeasuringPoint>,
}

/// A point fixed in a body, relative to its CG, in the body's own axes: at t = 0 they are the
/// vehicle's, x forward and z down (SAE J211), and they turn with the body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuringPoint {
    /// Forward of the CG (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<Quantity>,
    /// Below the CG (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<Quantity>,
}

/// The head restraint: a vertical plane behind the head.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadRestraint {
    /// Whether the contact acts (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub enabled: Option<bool>,
    /// The body that touches it.
    pub body: String,
    /// Radius of the back of the head, a circle about the body's CG (m).
    pub head_radius: Quantity,
    /// Horizontal gap between the back of the head and the restraint at t = 0 (m).
    pub backset: Quantity,
    /// Contact stiffness (N/m).
    pub stiffness: Quantity,
    /// Hunt–Crossley damping (N·s/m²).
    pub damping: Quantity,
}

/// The crash pulse: the acceleration of the struck vehicle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum Pulse {
    /// A half-sine of given velocity change and duration.
    HalfSine {
        /// Velocity change of the struck vehicle (m/s).
        delta_v: Quantity,
        /// Pulse duration (s).
        duration: Quantity,
    },
    /// An elastic impact of two vehicles through a linear bumper spring.
    TwoVehicle {
        /// Mass of the striking (bullet) vehicle (kg).
        bullet_mass: Quantity,
        /// Mass of the struck (target) vehicle (kg).
        target_mass: Quantity,
        /// Speed of the bullet vehicle before impact (m/s).
        bullet_speed: Quantity,
        /// Bumper stiffness (N/m).
        bumper_stiffness: Quantity,
    },
    /// A tabulated acceleration, linearly interpolated, zero outside the table.
    Table {
        /// Inline pairs `[time, acceleration]`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        points: Option<Vec<(Quantity, Quantity)>>,
        /// A CSV file of two columns, time (s) and acceleration (m/s²), relative to the YAML.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        csv: Option<String>,
    },
}

/// How the initial posture is held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Posture {
    /// Constant pivot preloads make the initial posture a static equilibrium under gravity.
    Equilibrium,
    /// No preload.
    None,
}

/// Scenario defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Simulated time (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<Quantity>,
    /// Output sample rate (Hz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_rate: Option<Quantity>,
    /// Factor on every stiffness and damping of the pivots (1.0 unaware).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub awareness: Option<Quantity>,
    /// A measured motion of T1 that drives the neck instead of the pulse.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t1_motion: Option<T1Motion>,
    /// Whether the muscles are active or passive (a post-mortem subject); `active` when not
    /// given. Only a model with muscles may say.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub muscles: Option<MuscleState>,
}

/// The state of a model's muscles in a scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MuscleState {
    /// Excitation and activation as the model gives them.
    Active,
    /// Activation held at zero: passive fibre force only.
    Passive,
}

/// A muscle: OpenSim 4.6's `DeGrooteFregly2016Muscle` with a rigid tendon, its properties
/// named as OpenSim names them and, when not given, at OpenSim's defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Muscle {
    /// Unique snake_case name.
    pub name: String,
    /// Where the path starts.
    pub origin: MusclePoint,
    /// Points the path passes through, in order from the origin (none by default).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub via: Vec<MusclePoint>,
    /// Where the path ends.
    pub insertion: MusclePoint,
    /// Maximum isometric force (N, default 1000 N).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_isometric_force: Option<Quantity>,
    /// Optimal fibre length (m, default 0.1 m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimal_fiber_length: Option<Quantity>,
    /// Tendon slack length (m, default 0.2 m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tendon_slack_length: Option<Quantity>,
    /// Pennation angle at the optimal fibre length (rad, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pennation_angle_at_optimal: Option<Quantity>,
    /// Maximum contraction velocity, in optimal fibre lengths per second (1/s, default 10).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_contraction_velocity: Option<Quantity>,
    /// Fibre strain at which the passive fibre force is the maximum isometric force (default 0.6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub passive_fiber_strain_at_one_norm_force: Option<Quantity>,
    /// Scale factor on the width of the active force–length curve (default 1, at least 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub active_force_width_scale: Option<Quantity>,
    /// Fibre damping, times the normalised fibre velocity and the maximum isometric force
    /// (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fiber_damping: Option<Quantity>,
    /// Activation at t = 0 (default 0.5, in (0, 1]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default_activation: Option<Quantity>,
    /// Activation time constant (s, default 0.015 s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub activation_time_constant: Option<Quantity>,
    /// Deactivation time constant (s, default 0.060 s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deactivation_time_constant: Option<Quantity>,
    /// Steepness of the tanh that switches between activation and deactivation (default 0.1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub activation_dynamics_smoothing: Option<Quantity>,
    /// The muscle's own excitation; give this or `group`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub excitation: Option<Excitation>,
    /// The group whose excitation the muscle takes; give this or `excitation`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub group: Option<String>,
}

/// A point of a muscle's path, fixed on a link, on a body or on the seat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MusclePoint {
    /// What it is fixed on: a link's name, a body's name or `seat`.
    pub on: String,
    /// On a link: distance along it from its lower pivot; on a body: from its CG along its
    /// link's axis (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub along: Option<Quantity>,
    /// On a link or a body: distance along the link's anterior normal, forward positive at an
    /// upright link (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<Quantity>,
    /// On the seat: forward of the root pivot (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<Quantity>,
    /// On the seat: above the root pivot (m, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<Quantity>,
}

/// A muscle's (or a group's) excitation: exactly one of a constant, a time table or feedback.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Excitation {
    /// A constant excitation, in [0, 1].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constant: Option<Quantity>,
    /// Pairs `[time, excitation]`, times strictly increasing, linear between them and held at
    /// the end values outside.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<Vec<(Quantity, Quantity)>>,
    /// PD feedback on a channel of the model's own state, through a reflex delay.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feedback: Option<Feedback>,
}

/// PD feedback: `e = clamp(baseline + gain·(x_d − target) + rate_gain·ẋ_d, 0, 1)`, with `x_d`
/// the channel through a first-order lag of time constant `delay`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Feedback {
    /// The channel fed back: `head_rotation` or `phi_<pivot>`.
    pub channel: String,
    /// The channel's target (rad, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Quantity>,
    /// Excitation per radian of the error `x_d − target` (1/rad).
    pub gain: Quantity,
    /// Excitation per radian per second of the lagged channel's rate (s/rad, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_gain: Option<Quantity>,
    /// Excitation at zero error (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baseline: Option<Quantity>,
    /// The reflex delay, the time constant of the lag (s, positive).
    pub delay: Quantity,
}

/// A named group of muscles with one excitation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MuscleGroup {
    /// Unique snake_case name, apart from every muscle's.
    pub name: String,
    /// The excitation every muscle of the group takes.
    pub excitation: Excitation,
}

/// A motion of T1: from a file (`file`, with the columns `x`, `z`, `rot` to read), or
/// inline (`units` and `points`, the columns then named by `x`, `z`, `rot` for messages).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct T1Motion {
    /// A CSV file with units in brackets or an ISO-MME test, relative to the YAML file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// The column of T1's motion along x (forward); `x` when not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<String>,
    /// The column of T1's motion along z (down); `z` when not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<String>,
    /// The column of T1's rotation about y from the start; `rot` when not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rot: Option<String>,
    /// The axes x and z are resolved in; `ground` when not given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axes: Option<T1Axes>,
    /// Inline: the units of the columns time, x, z and rot (`[s, m/s^2, m/s^2, rad]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<Vec<String>>,
    /// Inline: rows `[time, x, z, rot]`, plain numbers in `units`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<Vec<f64>>>,
    /// Inline: where the samples came from, for messages (`1635.csv`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
}

/// The axes a T1 motion's x and z are resolved in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum T1Axes {
    /// Fixed to the ground.
    Ground,
    /// T1's own, rotating with it.
    T1,
}
