//! The muscles: OpenSim 4.6's `DeGrooteFregly2016Muscle` with a rigid tendon along a path of
//! straight segments, its generalised forces through the path's Jacobian, its activation a
//! first-order state driven by its excitation (a constant, a time table or PD feedback through
//! a reflex lag, itself a state).
//!
//! The formulas and constants are OpenSim's (`OpenSim/Actuators/DeGrooteFregly2016Muscle.h`
//! and `.cpp`), as `model-spec/README.md` ("Muscles") gives them.

use super::{Builder, Chain, Channel, ChannelKind, FirstOrderState, V2};
use crate::expr::Id;
use whiplash_spec::model::{
    Excitation, FeedbackChannel, MuscleExcitation, MusclePoint, PointFrame,
};

/// The active force–length curve's Gaussian-like terms `(b1, b2, b3, b4)`:
/// `b1·exp(−½(x − b2)²/(b3 + b4·x)²)` (OpenSim's b11 … b43; b11 makes f_L(1) = 1).
const ACTIVE_FORCE_LENGTH: [(f64, f64, f64, f64); 3] = [
    (
        0.8150671134243542,
        1.055033428970575,
        0.162384573599574,
        0.063303448465465,
    ),
    (
        0.433004984392647,
        0.716775413397760,
        -0.029947116970696,
        0.200356847296188,
    ),
    (0.1, 1.0, 0.353553390593274, 0.0),
];

/// The force–velocity curve's `d1 … d4`: `d1·ln(d2·v + d3 + √((d2·v + d3)² + 1)) + d4`, through
/// (−1, 0) and (0, 1).
const FORCE_VELOCITY: [f64; 4] = [-0.3211346127989808, -8.149, -0.374, 0.8825327733249912];

/// The passive force–length curve's exponential shape factor kPE.
const PASSIVE_SHAPE: f64 = 4.0;

/// The normalised fibre length where the passive force–length curve is zero.
const MIN_NORM_FIBER_LENGTH: f64 = 0.2;

impl Builder<'_> {
    /// Every muscle's generalised forces (pushed into `force_terms`), its activation (and a
    /// feedback law's lag) as first-order states (pushed into `states`: the groups' lags first,
    /// then each muscle's own lag and its activation, in the file's order), the kinks of the
    /// excitations as `roots`, and the channels `muscle_force_NAME`, `activation_NAME`,
    /// `excitation_NAME` and `muscle_length_NAME` of each muscle. The passive fibres' potential
    /// energy goes into the builder's elastic energy.
    pub(super) fn muscles(
        &mut self,
        chain: &Chain,
        force_terms: &mut [Vec<Id>],
        states: &mut Vec<FirstOrderState>,
        roots: &mut Vec<(String, Id)>,
    ) -> Vec<Channel> {
        let model = self.model;
        if model.muscles.is_empty() {
            return Vec::new();
        }
        let active = self.p("muscles.active");
        let groups: Vec<Id> = model
            .muscle_groups
            .iter()
            .map(|group| {
                let at = format!("muscle_groups.{}.excitation", group.name);
                self.excitation(chain, &at, &group.name, &group.excitation, states, roots)
            })
            .collect();
        let mut channels = Vec::with_capacity(4 * model.muscles.len());
        for muscle in &model.muscles {
            let name = &muscle.name;
            let at = |field: &str| format!("muscles.{name}.{field}");
            let excitation = match &muscle.excitation {
                MuscleExcitation::Own(e) => {
                    self.excitation(chain, &at("excitation"), name, e, states, roots)
                }
                MuscleExcitation::Group(g) => groups[*g],
            };
            // `muscles.active` = 0 holds excitation and activation at zero: a passive subject
            let excitation = self.g.mul(active, excitation);

            let mut points = Vec::with_capacity(muscle.via.len() + 2);
            points.push(self.muscle_point(chain, &at("origin"), &muscle.origin));
            for (i, via) in muscle.via.iter().enumerate() {
                points.push(self.muscle_point(chain, &at(&format!("via.{i}")), via));
            }
            points.push(self.muscle_point(chain, &at("insertion"), &muscle.insertion));
            let spans: Vec<(V2, Id)> = points
                .windows(2)
                .map(|ends| {
                    let d = V2 {
                        x: self.g.sub(ends[1].x, ends[0].x),
                        y: self.g.sub(ends[1].y, ends[0].y),
                    };
                    let d2 = self.g.square(d.x);
                    let e2 = self.g.square(d.y);
                    let s = self.g.add(d2, e2);
                    (d, self.g.sqrt(s))
                })
                .collect();
            let length = self.g.sum(spans.iter().map(|s| s.1));
            let lengthening = self.rate(length, &chain.q, &chain.qd);

            let activation = self.g.var(&format!("activation_{name}"));
            let (force, potential) = self.fibre(&at(""), length, lengthening, activation);
            self.elastic.push(potential);
            // Q_r = −F_T·∂l/∂q_r: the tension pulls each segment's ends together
            for (terms, &qr) in force_terms.iter_mut().zip(&chain.q) {
                let arm = self.g.diff(length, qr);
                let load = self.g.mul(force, arm);
                terms.push(self.g.neg(load));
            }

            // the tension at each point fixed on a link: F_T along each segment towards
            // the other end, for the pivots' reaction forces
            let frames: Vec<PointFrame> = muscle.points().map(|p| p.frame).collect();
            for (k, frame) in frames.iter().enumerate() {
                let link = match *frame {
                    PointFrame::Seat => continue,
                    PointFrame::Link(i) => i,
                    PointFrame::Body(b) => model.bodies[b].link,
                };
                let mut pull = self.origin();
                // towards the point before (segment k) and the point after (segment k + 1)
                for (s, sign) in [(k.wrapping_sub(1), -1.0), (k, 1.0)] {
                    if let Some(&(d, span)) = spans.get(s) {
                        let signed = self.g.constant(sign);
                        let per_length = self.g.div(force, span);
                        let scale = self.g.mul(signed, per_length);
                        let part = self.scale2(scale, d);
                        pull = self.add2(pull, part);
                    }
                }
                self.applied.push((link, pull));
            }

            let rate = self.activation_rate(&at(""), excitation, activation);
            let default = self.p(&at("default_activation"));
            let initial = self.g.mul(active, default);
            states.push(FirstOrderState {
                name: format!("activation_{name}"),
                var: activation,
                initial,
                rate,
            });
            let channel = |name: String, kind: ChannelKind, expr: Id| Channel {
                name,
                kind,
                unit: kind.unit(),
                expr,
                auxiliary: false,
            };
            channels.push(channel(
                format!("muscle_force_{name}"),
                ChannelKind::Force,
                force,
            ));
            channels.push(channel(
                format!("activation_{name}"),
                ChannelKind::Fraction,
                activation,
            ));
            channels.push(channel(
                format!("excitation_{name}"),
                ChannelKind::Fraction,
                excitation,
            ));
            channels.push(channel(
                format!("muscle_length_{name}"),
                ChannelKind::Length,
                length,
            ));
        }
        channels
    }

    /// A point of a path as a function of q: on the seat, fixed in the vehicle frame; on a
    /// link, `along` it from its lower pivot and `normal` to it; on a body, the same from its CG.
    fn muscle_point(&mut self, chain: &Chain, at: &str, point: &MusclePoint) -> V2 {
        let (a_name, b_name) = match point.frame {
            PointFrame::Seat => ("x", "y"),
            PointFrame::Link(_) | PointFrame::Body(_) => ("along", "normal"),
        };
        let a = self.p(&format!("{at}.{a_name}"));
        let b = self.p(&format!("{at}.{b_name}"));
        let (from, link) = match point.frame {
            PointFrame::Seat => return V2 { x: a, y: b },
            PointFrame::Link(i) if i == 0 => (self.origin(), i),
            PointFrame::Link(i) => (chain.tips[i - 1], i),
            PointFrame::Body(k) => {
                let link = self.model.bodies[k].link;
                (chain.points[self.model.links.len() + k].position, link)
            }
        };
        let along = self.scale2(a, chain.e[link]);
        let across = self.scale2(b, chain.normal[link]);
        let offset = self.add2(along, across);
        self.add2(from, offset)
    }

    /// The rigid-tendon fibre at musculotendon length `length` and lengthening speed
    /// `lengthening` with activation `activation`: the tendon force F_T = F_M·cos α (N) and the
    /// passive fibre's potential energy F_max·l_opt·∫f_PE dl̃ from l̃ = 0.2 (J). `at` is the
    /// muscle's parameter prefix (`muscles.NAME.`).
    fn fibre(&mut self, at: &str, length: Id, lengthening: Id, activation: Id) -> (Id, Id) {
        let p = |b: &mut Self, field: &str| b.p(&format!("{at}{field}"));
        let max_force = p(self, "max_isometric_force");
        let optimal = p(self, "optimal_fiber_length");
        let slack = p(self, "tendon_slack_length");
        let pennation = p(self, "pennation_angle_at_optimal");
        let max_velocity = p(self, "max_contraction_velocity");
        let strain = p(self, "passive_fiber_strain_at_one_norm_force");
        let width_scale = p(self, "active_force_width_scale");
        let damping = p(self, "fiber_damping");
        let one = self.g.one();

        // l_M^AT = l − l_ts, l_M = √((l_M^AT)² + w²), w = l_opt·sin α_opt, cos α = l_M^AT/l_M
        let along = self.g.sub(length, slack);
        let sin_opt = self.g.sin(pennation);
        let width = self.g.mul(optimal, sin_opt);
        let along2 = self.g.square(along);
        let width2 = self.g.square(width);
        let squared = self.g.add(along2, width2);
        let fibre = self.g.sqrt(squared);
        let norm_length = self.g.div(fibre, optimal);
        let cos_pennation = self.g.div(along, fibre);
        // v_M = l̇·cos α (the rigid tendon does not stretch), ṽ = v_M/(v_max·l_opt)
        let velocity = self.g.mul(lengthening, cos_pennation);
        let scale = self.g.mul(max_velocity, optimal);
        let norm_velocity = self.g.div(velocity, scale);

        // f_L at x = (l̃ − 1)/s + 1
        let shifted = self.g.sub(norm_length, one);
        let scaled = self.g.div(shifted, width_scale);
        let x = self.g.add(scaled, one);
        let terms: Vec<Id> = ACTIVE_FORCE_LENGTH
            .iter()
            .map(|&(b1, b2, b3, b4)| {
                let b1 = self.g.constant(b1);
                let b2 = self.g.constant(b2);
                let b3 = self.g.constant(b3);
                let b4 = self.g.constant(b4);
                let minus_half = self.g.constant(-0.5);
                let dx = self.g.sub(x, b2);
                let dx2 = self.g.square(dx);
                let b4x = self.g.mul(b4, x);
                let spread = self.g.add(b3, b4x);
                let spread2 = self.g.square(spread);
                let ratio = self.g.div(dx2, spread2);
                let exponent = self.g.mul(minus_half, ratio);
                let bell = self.g.exp(exponent);
                self.g.mul(b1, bell)
            })
            .collect();
        let active_length = self.g.sum(terms);

        // f_V(ṽ) = d1·ln(u + √(u² + 1)) + d4, u = d2·ṽ + d3
        let [d1, d2, d3, d4] = FORCE_VELOCITY.map(|d| self.g.constant(d));
        let d2v = self.g.mul(d2, norm_velocity);
        let u = self.g.add(d2v, d3);
        let u2 = self.g.square(u);
        let u2_1 = self.g.add(u2, one);
        let root = self.g.sqrt(u2_1);
        let argument = self.g.add(u, root);
        let log = self.g.ln(argument);
        let d1_log = self.g.mul(d1, log);
        let force_velocity = self.g.add(d1_log, d4);

        // f_PE(l̃) = (exp(kPE·(l̃ − 1)/e₀) − c)/(exp(kPE) − c), c = exp(kPE·(0.2 − 1)/e₀)
        let kpe = self.g.constant(PASSIVE_SHAPE);
        let kpe_over_strain = self.g.div(kpe, strain);
        let below = self.g.constant(MIN_NORM_FIBER_LENGTH - 1.0);
        let offset_exponent = self.g.mul(kpe_over_strain, below);
        let offset = self.g.exp(offset_exponent);
        let top = self.g.constant(PASSIVE_SHAPE.exp());
        let denominator = self.g.sub(top, offset);
        let stretch = self.g.mul(kpe_over_strain, shifted);
        let grown = self.g.exp(stretch);
        let numerator = self.g.sub(grown, offset);
        let passive = self.g.div(numerator, denominator);

        // F_M = F_max·(a·f_L·f_V + f_PE + β·ṽ), F_T = F_M·cos α
        let afl = self.g.mul(activation, active_length);
        let active_part = self.g.mul(afl, force_velocity);
        let damper = self.g.mul(damping, norm_velocity);
        let normalised = self.g.sum([active_part, passive, damper]);
        let fibre_force = self.g.mul(max_force, normalised);
        let tendon_force = self.g.mul(fibre_force, cos_pennation);

        // ∫_{0.2}^{l̃} f_PE = ((e₀/kPE)·(exp(kPE·(l̃ − 1)/e₀) − c) − c·(l̃ − 0.2))/(exp(kPE) − c)
        let grown_part = self.g.div(numerator, kpe_over_strain);
        let min = self.g.constant(MIN_NORM_FIBER_LENGTH);
        let from_min = self.g.sub(norm_length, min);
        let linear = self.g.mul(offset, from_min);
        let integral_numerator = self.g.sub(grown_part, linear);
        let integral = self.g.div(integral_numerator, denominator);
        let work = self.g.mul(max_force, optimal);
        let potential = self.g.mul(work, integral);
        (tendon_force, potential)
    }

    /// ȧ = ((f + ½)/(τ_a·z) + (½ − f)·z/τ_d)·(e − a), f = ½·tanh(b·(e − a)), z = ½ + 1.5·a
    /// (OpenSim's activation dynamics). `at` is the muscle's parameter prefix.
    fn activation_rate(&mut self, at: &str, excitation: Id, activation: Id) -> Id {
        let tau_a = self.p(&format!("{at}activation_time_constant"));
        let tau_d = self.p(&format!("{at}deactivation_time_constant"));
        let smoothing = self.p(&format!("{at}activation_dynamics_smoothing"));
        let half = self.g.constant(0.5);
        let gap = self.g.sub(excitation, activation);
        let steep = self.g.mul(smoothing, gap);
        let tanh = self.g.tanh(steep);
        let f = self.g.mul(half, tanh);
        let three_halves = self.g.constant(1.5);
        let grown = self.g.mul(three_halves, activation);
        let z = self.g.add(half, grown);
        let rising = self.g.add(f, half);
        let tau_z = self.g.mul(tau_a, z);
        let activating = self.g.div(rising, tau_z);
        let falling = self.g.sub(half, f);
        let fz = self.g.mul(falling, z);
        let deactivating = self.g.div(fz, tau_d);
        let factor = self.g.add(activating, deactivating);
        self.g.mul(factor, gap)
    }

    /// An excitation in [0, 1] as an expression of t and the state, `at` its parameter prefix
    /// (`muscles.NAME.excitation`) and `owner` the muscle's or group's name: a table's
    /// breakpoints and a feedback law's bounds are roots, and a feedback law's lag a state
    /// `reflex_OWNER`.
    fn excitation(
        &mut self,
        chain: &Chain,
        at: &str,
        owner: &str,
        excitation: &Excitation,
        states: &mut Vec<FirstOrderState>,
        roots: &mut Vec<(String, Id)>,
    ) -> Id {
        match excitation {
            Excitation::Constant(_) => self.p(&format!("{at}.constant")),
            Excitation::Table(points) => {
                // e(t) = e_0 + Σ_i s_i·(max(t − t_{i−1}, 0) − max(t − t_i, 0)): linear between
                // the points and held outside them
                let t = self.time();
                let zero = self.g.zero();
                let times: Vec<Id> = (0..points.len())
                    .map(|i| self.p(&format!("{at}.table.{i}.time")))
                    .collect();
                let values: Vec<Id> = (0..points.len())
                    .map(|i| self.p(&format!("{at}.table.{i}.value")))
                    .collect();
                let since: Vec<Id> = times
                    .iter()
                    .enumerate()
                    .map(|(i, &ti)| {
                        let from = self.g.sub(t, ti);
                        roots.push((format!("excitation_{owner}_{i}"), from));
                        self.g.max(from, zero)
                    })
                    .collect();
                let mut terms = vec![values[0]];
                for i in 1..points.len() {
                    let rise = self.g.sub(values[i], values[i - 1]);
                    let run = self.g.sub(times[i], times[i - 1]);
                    let slope = self.g.div(rise, run);
                    let within = self.g.sub(since[i - 1], since[i]);
                    terms.push(self.g.mul(slope, within));
                }
                self.g.sum(terms)
            }
            Excitation::Feedback(feedback) => {
                let field = |b: &mut Self, name: &str| b.p(&format!("{at}.feedback.{name}"));
                let channel = match feedback.channel {
                    FeedbackChannel::HeadRotation => {
                        let link =
                            self.model.bodies[self.model.head().expect("checked: a head")].link;
                        self.g.sub(chain.q[link], chain.initial[link])
                    }
                    FeedbackChannel::Pivot(0) => chain.q[0],
                    FeedbackChannel::Pivot(j) => self.g.sub(chain.q[j], chain.q[j - 1]),
                };
                // the reflex delay as a first-order lag: ẋ_d = (x − x_d)/τ, x_d(0) = x(0)
                let lagged = self.g.var(&format!("reflex_{owner}"));
                let delay = field(self, "delay");
                let behind = self.g.sub(channel, lagged);
                let lag_rate = self.g.div(behind, delay);
                let initial = self.g.substitute(channel, &chain.at_initial);
                states.push(FirstOrderState {
                    name: format!("reflex_{owner}"),
                    var: lagged,
                    initial,
                    rate: lag_rate,
                });
                let target = field(self, "target");
                let gain = field(self, "gain");
                let rate_gain = field(self, "rate_gain");
                let baseline = field(self, "baseline");
                let error = self.g.sub(lagged, target);
                let proportional = self.g.mul(gain, error);
                let derivative = self.g.mul(rate_gain, lag_rate);
                let raw = self.g.sum([baseline, proportional, derivative]);
                // clamped to [0, 1], each bound a kink
                let one = self.g.one();
                let zero = self.g.zero();
                let over = self.g.sub(raw, one);
                roots.push((format!("excitation_{owner}_low"), raw));
                roots.push((format!("excitation_{owner}_high"), over));
                let capped = self.g.select_nonneg(over, one, raw);
                self.g.select_nonneg(raw, capped, zero)
            }
        }
    }
}
