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
                // linear between the points and held outside them, the interval chosen by
                // selects on t − t_i so that a held value is the point's value exactly
                let t = self.time();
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
                        from
                    })
                    .collect();
                let last = points.len() - 1;
                let mut e = values[last];
                for i in (1..=last).rev() {
                    let rise = self.g.sub(values[i], values[i - 1]);
                    let run = self.g.sub(times[i], times[i - 1]);
                    let fraction = self.g.div(since[i - 1], run);
                    let change = self.g.mul(rise, fraction);
                    let between = self.g.add(values[i - 1], change);
                    e = self.g.select_nonneg(since[i], e, between);
                }
                self.g.select_nonneg(since[0], e, values[0])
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

#[cfg(test)]
mod tests {
    use crate::expr::Id;
    use crate::tape::Tape;
    use crate::{Equations, derive, derive_driven};

    /// A three-link neck without gravity or springs, with a head, a muscle from the seat over a
    /// via point on the middle link to the back of the head, and one from the T1 link to the
    /// head fed back on C7-T1's rotation through a group's lag.
    const NECK: &str = r#"
gravity: 0 m/s^2
links:
  - { name: thoracic, mass: 8 kg, length: 10 cm, inertia: uniform rod, angle: 20 deg }
  - { name: lower, mass: 1 kg, length: 8 cm, inertia: uniform rod, angle: 10 deg }
  - { name: upper, mass: 1 kg, length: 8 cm, inertia: uniform rod, angle: -5 deg }
pivots:
  - { name: t4_t5, below: seat, above: thoracic, spring: { flexion: 0, extension: 0 } }
  - { name: c7_t1, below: thoracic, above: lower, spring: { flexion: 0, extension: 0 } }
  - { name: c3_c4, below: lower, above: upper, spring: { flexion: 0, extension: 0 } }
bodies:
  - { name: head, link: upper, mass: 4 kg, inertia: 0.02 kg*m^2, offset_normal: 1 cm }
muscle_groups:
  - name: deep
    excitation:
      feedback: { channel: phi_c7_t1, target: 5 deg, gain: 3, rate_gain: 0.05, baseline: 0.2, delay: 25 ms }
muscles:
  - name: long
    origin: { on: seat, x: -6 cm, y: 2 cm }
    via: [ { on: lower, along: 4 cm, normal: -2 cm } ]
    insertion: { on: head, along: 1 cm, normal: -5 cm }
    max_isometric_force: 300 N
    optimal_fiber_length: 12 cm
    tendon_slack_length: 8 cm
    pennation_angle_at_optimal: 10 deg
    fiber_damping: 0.1
    default_activation: 0.3
    excitation: { constant: 0.4 }
  - name: short
    origin: { on: thoracic, along: 9 cm, normal: -1 cm }
    insertion: { on: upper, along: 6 cm, normal: -2 cm }
    optimal_fiber_length: 6 cm
    tendon_slack_length: 2 cm
    group: deep
pulse:
  half_sine: { delta_v: 0 m/s, duration: 100 ms }
posture: none
"#;

    fn neck() -> whiplash_spec::Model {
        whiplash_spec::parse(NECK, "neck.yaml").unwrap()
    }

    /// The channel of `eq` named `name`.
    fn channel(eq: &Equations, name: &str) -> Id {
        eq.channels.iter().find(|c| c.name == name).unwrap().expr
    }

    #[test]
    fn the_states_are_the_groups_lags_then_each_muscles_activation() {
        let eq = derive(&neck());
        let names: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            ["reflex_deep", "activation_long", "activation_short"]
        );
        let roots: Vec<&str> = eq
            .roots
            .iter()
            .map(|r| r.0.as_str())
            .filter(|r| r.starts_with("excitation"))
            .collect();
        assert_eq!(roots, ["excitation_deep_low", "excitation_deep_high"]);
        // nothing reads time: the excitations are a constant and feedback
        assert_eq!(eq.time, None);
        for name in ["muscle_force_long", "activation_short", "excitation_short"] {
            assert!(eq.channels.iter().any(|c| c.name == name), "{name}");
        }
    }

    /// The generalised forces are −F_T·∂l/∂q_r, the moment arms the path's exact derivatives:
    /// at rest without gravity, springs or a pulse, f equals −F_T times central differences of
    /// the muscles' lengths, over a seat point, a via point, points on links and on a body.
    #[test]
    fn the_generalised_forces_are_the_tension_times_the_path_jacobian() {
        let eq = derive(&neck());
        let n = eq.n;
        let mut inputs: Vec<Id> = eq.q.iter().chain(&eq.qd).copied().collect();
        inputs.extend(eq.states.iter().map(|s| s.var));
        inputs.push(eq.pulse);
        inputs.extend(eq.params.iter().map(|p| p.id));
        let mut outputs = eq.force.clone();
        for name in ["long", "short"] {
            outputs.push(channel(&eq, &format!("muscle_force_{name}")));
            outputs.push(channel(&eq, &format!("muscle_length_{name}")));
        }
        let tape = Tape::new(&eq.graph, &inputs, &outputs).unwrap();
        let eval = |q: &[f64]| {
            let mut values: Vec<f64> = q.to_vec();
            values.extend(std::iter::repeat_n(0.0, n)); // at rest
            values.extend([0.0, 0.6, 0.8]); // x_d, the activations
            values.push(0.0);
            values.extend(eq.params.iter().map(|p| p.value));
            let mut out = vec![0.0; outputs.len()];
            tape.eval(&values, &mut Vec::new(), &mut out);
            out
        };
        let q = [0.3, 0.15, -0.05];
        let at = eval(&q);
        let (f_long, f_short) = (at[n], at[n + 2]);
        assert!(f_long > 10.0 && f_short > 10.0, "{f_long} {f_short}");
        for r in 0..n {
            let h = 1e-6;
            let (mut up, mut down) = (q, q);
            up[r] += h;
            down[r] -= h;
            let (up, down) = (eval(&up), eval(&down));
            let arm = |k: usize| (up[k] - down[k]) / (2.0 * h);
            let expected = -f_long * arm(n + 1) - f_short * arm(n + 3);
            assert!(
                (at[r] - expected).abs() < 1e-6 * (1.0 + expected.abs()),
                "f[{r}] = {} vs {expected}",
                at[r]
            );
        }
    }

    /// The group's feedback is e = clamp(0.2 + 3·(x_d − 5°) + 0.05·ẋ_d, 0, 1) with
    /// ẋ_d = (φ_c7_t1 − x_d)/25 ms and x_d(0) = φ_c7_t1(0), and the short muscle takes it:
    /// within the bounds, above 1 and below 0.
    /// A tabulated excitation is linear between its points and held outside them at the end
    /// points' values exactly (a held value that drifted by an ulp would move the peak's time).
    #[test]
    fn a_table_excitation_holds_its_end_values_exactly() {
        let text = NECK.replace(
            "excitation: { constant: 0.4 }",
            "excitation: { table: [[10 ms, 0.05], [20 ms, 0.7], [35 ms, 0.3]] }",
        );
        let model = whiplash_spec::parse(&text, "neck.yaml").unwrap();
        let eq = derive(&model);
        let t = eq.time.expect("the table reads time");
        let mut inputs = vec![t];
        inputs.extend(eq.params.iter().map(|p| p.id));
        let outputs = [channel(&eq, "excitation_long")];
        let tape = Tape::new(&eq.graph, &inputs, &outputs).unwrap();
        let at = |time: f64| {
            let mut values = vec![time];
            values.extend(eq.params.iter().map(|p| p.value));
            let mut out = [0.0];
            tape.eval(&values, &mut Vec::new(), &mut out);
            out[0]
        };
        for (time, expected) in [
            (0.0, 0.05),
            (0.01, 0.05),
            (0.02, 0.7),
            (0.035, 0.3),
            (0.04, 0.3),
            (10.0, 0.3),
        ] {
            assert_eq!(at(time), expected, "e({time} s)");
        }
        for (time, expected) in [(0.015, 0.375), (0.0275, 0.5)] {
            assert!(
                (at(time) - expected).abs() < 1e-15,
                "e({time} s) = {}",
                at(time)
            );
        }
    }

    #[test]
    fn the_feedback_is_a_clamped_pd_law_on_the_lagged_channel() {
        let eq = derive(&neck());
        let lag = &eq.states[0];
        let mut inputs: Vec<Id> = eq.q.clone();
        inputs.push(lag.var);
        inputs.extend(eq.params.iter().map(|p| p.id));
        let outputs = [
            channel(&eq, "excitation_short"),
            lag.rate,
            lag.initial,
            channel(&eq, "excitation_long"),
        ];
        let tape = Tape::new(&eq.graph, &inputs, &outputs).unwrap();
        let target = 5f64.to_radians();
        for (theta_t1, theta_lower, lagged) in [
            (0.3, 0.35, 0.1),
            (0.3, 0.2, 0.09),
            (0.3, 0.8, 0.4),
            (0.3, 0.25, -0.3),
        ] {
            let mut values = vec![theta_t1, theta_lower, 0.0, lagged];
            values.extend(eq.params.iter().map(|p| p.value));
            let mut out = [0.0; 4];
            tape.eval(&values, &mut Vec::new(), &mut out);
            let phi = theta_lower - theta_t1;
            let rate = (phi - lagged) / 0.025;
            let raw: f64 = 0.2 + 3.0 * (lagged - target) + 0.05 * rate;
            assert!(
                (out[0] - raw.clamp(0.0, 1.0)).abs() < 1e-14,
                "{out:?} vs {raw}"
            );
            assert!((out[1] - rate).abs() < 1e-12, "{} vs {rate}", out[1]);
            // x_d(0) = φ(0) = 10° − 20°
            assert!((out[2] - (-10f64).to_radians()).abs() < 1e-15);
            assert_eq!(out[3], 0.4);
        }
    }

    /// Driven at T1 the thoracic link is prescribed: the muscles' forces and the states' rates
    /// read the base inputs in its place, and no variable of the prescribed link is left.
    #[test]
    fn the_muscles_survive_the_t1_driven_substitution() {
        let eq = derive_driven(&neck()).unwrap();
        assert_eq!(eq.n, 2);
        assert_eq!(eq.states.len(), 3);
        let d = eq.driven.unwrap();
        let mut inputs: Vec<Id> = eq.q.iter().chain(&eq.qd).chain(&eq.qdd).copied().collect();
        inputs.extend(eq.states.iter().map(|s| s.var));
        inputs.extend([d.a_x, d.a_y, d.rot, d.omega, d.alpha]);
        inputs.extend(eq.params.iter().map(|p| p.id));
        let mut outputs: Vec<Id> = eq.force.clone();
        outputs.extend(eq.states.iter().flat_map(|s| [s.rate, s.initial]));
        outputs.extend(eq.channels.iter().map(|c| c.expr));
        // fails if an output still reads θ, ω or α of the thoracic link
        Tape::new(&eq.graph, &inputs, &outputs).unwrap();
        // the rotation of the T1 link moves the short muscle's origin: its length reads rot
        let length = channel(&eq, "muscle_length_short");
        let mut g = eq.graph;
        let d_rot = g.diff(length, d.rot);
        assert_ne!(d_rot, g.zero());
    }
}
