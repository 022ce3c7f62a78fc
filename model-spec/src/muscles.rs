//! The validated muscles of a model: OpenSim 4.6's `DeGrooteFregly2016Muscle` with a rigid
//! tendon, its properties in SI under OpenSim's names, its path and its excitation.
//!
//! The formulas the equations build from these values are in `model-spec/README.md`
//! ("Muscles"), with their source, `OpenSim/Actuators/DeGrooteFregly2016Muscle.h` and `.cpp`.

/// OpenSim's default of each property a muscle may leave out (SI): `Muscle`'s for the first
/// five, `DeGrooteFregly2016Muscle`'s for the rest.
pub mod defaults {
    /// `max_isometric_force` (N).
    pub const MAX_ISOMETRIC_FORCE: f64 = 1000.0;
    /// `optimal_fiber_length` (m).
    pub const OPTIMAL_FIBER_LENGTH: f64 = 0.1;
    /// `tendon_slack_length` (m).
    pub const TENDON_SLACK_LENGTH: f64 = 0.2;
    /// `pennation_angle_at_optimal` (rad).
    pub const PENNATION_ANGLE_AT_OPTIMAL: f64 = 0.0;
    /// `max_contraction_velocity`, optimal fibre lengths per second (1/s).
    pub const MAX_CONTRACTION_VELOCITY: f64 = 10.0;
    /// `passive_fiber_strain_at_one_norm_force` (1).
    pub const PASSIVE_FIBER_STRAIN_AT_ONE_NORM_FORCE: f64 = 0.6;
    /// `active_force_width_scale` (1).
    pub const ACTIVE_FORCE_WIDTH_SCALE: f64 = 1.0;
    /// `fiber_damping` (1).
    pub const FIBER_DAMPING: f64 = 0.0;
    /// `default_activation` (1).
    pub const DEFAULT_ACTIVATION: f64 = 0.5;
    /// `activation_time_constant` (s).
    pub const ACTIVATION_TIME_CONSTANT: f64 = 0.015;
    /// `deactivation_time_constant` (s).
    pub const DEACTIVATION_TIME_CONSTANT: f64 = 0.060;
    /// `activation_dynamics_smoothing` (1).
    pub const ACTIVATION_DYNAMICS_SMOOTHING: f64 = 0.1;
}

/// A muscle: a path of straight segments from its origin through its via points to its
/// insertion, a DeGrooteFregly2016 fibre with a rigid tendon along it, and its activation, a
/// first-order state driven by its excitation.
#[derive(Clone, Debug, PartialEq)]
pub struct Muscle {
    /// Name.
    pub name: String,
    /// Where the path starts.
    pub origin: MusclePoint,
    /// The points the path passes through, in order.
    pub via: Vec<MusclePoint>,
    /// Where the path ends.
    pub insertion: MusclePoint,
    /// The DeGrooteFregly2016 properties.
    pub properties: MuscleProperties,
    /// What drives the activation.
    pub excitation: MuscleExcitation,
}

impl Muscle {
    /// The path's points in order: the origin, the via points, the insertion.
    pub fn points(&self) -> impl Iterator<Item = &MusclePoint> {
        std::iter::once(&self.origin)
            .chain(&self.via)
            .chain(std::iter::once(&self.insertion))
    }
}

/// The properties of a DeGrooteFregly2016 muscle, SI, named as OpenSim names them.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleProperties {
    /// `max_isometric_force` F_max (N).
    pub max_isometric_force: f64,
    /// `optimal_fiber_length` l_opt (m).
    pub optimal_fiber_length: f64,
    /// `tendon_slack_length` l_ts (m): the rigid tendon's length.
    pub tendon_slack_length: f64,
    /// `pennation_angle_at_optimal` α_opt (rad), in [0, π/2).
    pub pennation_angle_at_optimal: f64,
    /// `max_contraction_velocity` v_max, optimal fibre lengths per second (1/s).
    pub max_contraction_velocity: f64,
    /// `passive_fiber_strain_at_one_norm_force` e₀ (1).
    pub passive_fiber_strain_at_one_norm_force: f64,
    /// `active_force_width_scale` (1), at least 1.
    pub active_force_width_scale: f64,
    /// `fiber_damping` (1): the damping force is this times the normalised fibre velocity and F_max.
    pub fiber_damping: f64,
    /// `default_activation` a(0) (1), in (0, 1].
    pub default_activation: f64,
    /// `activation_time_constant` τ_a (s).
    pub activation_time_constant: f64,
    /// `deactivation_time_constant` τ_d (s).
    pub deactivation_time_constant: f64,
    /// `activation_dynamics_smoothing` b (1).
    pub activation_dynamics_smoothing: f64,
}

/// A point of a muscle's path: `(a, b)` in the frame it is fixed in.
#[derive(Clone, Debug, PartialEq)]
pub struct MusclePoint {
    /// What the point is fixed on.
    pub frame: PointFrame,
    /// On a link: along it from its lower pivot; on a body: from its CG along its link's axis;
    /// on the seat: x, forward of the root pivot (m).
    pub a: f64,
    /// On a link or a body: along the link's anterior normal (forward at an upright link); on
    /// the seat: y, above the root pivot (m).
    pub b: f64,
}

/// What a muscle's point is fixed on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PointFrame {
    /// The seat (the vehicle frame: x forward, y up, origin at the root pivot).
    Seat,
    /// A link, by its index in chain order.
    Link(usize),
    /// A body, by its index in [`crate::Model::bodies`].
    Body(usize),
}

/// What drives a muscle's activation.
#[derive(Clone, Debug, PartialEq)]
pub enum MuscleExcitation {
    /// Its own excitation.
    Own(Excitation),
    /// The excitation of a group, by its index in [`crate::Model::muscle_groups`].
    Group(usize),
}

/// An excitation: a function of time or of the model's state, within [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub enum Excitation {
    /// A constant, in [0, 1].
    Constant(f64),
    /// `(t s, e)` points, t strictly increasing, linear between them and held at the first and
    /// last values outside them.
    Table(Vec<(f64, f64)>),
    /// PD feedback through a reflex delay.
    Feedback(Feedback),
}

/// PD feedback on a channel of the model's own state:
/// `e = clamp(baseline + gain·(x_d − target) + rate_gain·ẋ_d, 0, 1)`, where the lagged channel
/// x_d follows `ẋ_d = (x − x_d)/delay` from `x_d(0) = x(0)`: the delay is a first-order lag, a
/// state of the model (its error against a true delay is in `model-spec/README.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct Feedback {
    /// The channel x (rad).
    pub channel: FeedbackChannel,
    /// The target (rad).
    pub target: f64,
    /// Excitation per radian of error (1/rad).
    pub gain: f64,
    /// Excitation per rad/s of the lagged channel's rate (s/rad).
    pub rate_gain: f64,
    /// Excitation at zero error (1).
    pub baseline: f64,
    /// The reflex delay, the lag's time constant (s), positive.
    pub delay: f64,
}

/// The channel a feedback law reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeedbackChannel {
    /// `head_rotation`: the head link's angle from its initial one (rad).
    HeadRotation,
    /// `phi_<pivot>`: a pivot's rotation (rad, flexion positive), by the pivot's index.
    Pivot(usize),
}

/// A named group of muscles sharing one excitation (and, for feedback, one lag state).
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleGroup {
    /// Name.
    pub name: String,
    /// The excitation.
    pub excitation: Excitation,
}

impl crate::Model {
    /// Position of a muscle's point at the initial posture (m, vehicle frame).
    pub fn initial_muscle_point(&self, point: &MusclePoint) -> (f64, f64) {
        let on_link = |link: usize, (x, y): (f64, f64), a: f64, b: f64| {
            let angle = self.links[link].angle;
            let (s, c) = angle.sin_cos();
            // e = (sin θ, cos θ) along the link, n = (cos θ, −sin θ) its anterior normal
            (x + a * s + b * c, y + a * c - b * s)
        };
        match point.frame {
            PointFrame::Seat => (point.a, point.b),
            PointFrame::Link(link) => {
                let base = if link == 0 {
                    (0.0, 0.0)
                } else {
                    self.initial_tip(link - 1)
                };
                on_link(link, base, point.a, point.b)
            }
            PointFrame::Body(body) => on_link(
                self.bodies[body].link,
                self.initial_body_cg(body),
                point.a,
                point.b,
            ),
        }
    }
}
