//! The muscles: their names, the points of their paths (on a link, a body or the seat), their
//! DeGrooteFregly2016 properties within OpenSim's bounds, their excitations and groups, and,
//! once the chain is assembled, that every path has length at the initial posture and that
//! every feedback law reads a channel the model has.

use super::{Checker, Sign, names};
use crate::model::Model;
use crate::muscles::{
    Excitation, Feedback, FeedbackChannel, Muscle, MuscleExcitation, MuscleGroup, MusclePoint,
    MuscleProperties, PointFrame, defaults,
};
use crate::raw::{self, Quantity};
use crate::units::Dimension;
use std::collections::BTreeMap;

/// The shortest path or segment the equations accept (m): a muscle's length is a square root,
/// whose derivative, the moment arm, is undefined at zero.
const SHORTEST: f64 = 1e-6;

/// A muscle's part of the document, for messages: `muscles[0]` or `muscle_groups[1]`.
struct Where<'p>(&'p str);

impl Where<'_> {
    fn at(&self, field: &str) -> String {
        format!("{}.{field}", self.0)
    }
}

impl Checker<'_> {
    /// The muscles and the groups, each `None` where a problem was reported.
    pub(super) fn muscles(
        &mut self,
        raw: &raw::ModelFile,
        order: Option<&[(usize, usize)]>,
    ) -> (Vec<Option<Muscle>>, Vec<Option<MuscleGroup>>) {
        let mut seen = BTreeMap::new();
        let groups: Vec<Option<MuscleGroup>> = raw
            .muscle_groups
            .iter()
            .enumerate()
            .map(|(g, group)| {
                let place = format!("muscle_groups[{g}]");
                let w = Where(&place);
                self.name(&w.at("name"), &group.name, &mut seen, "muscle group");
                let excitation =
                    self.excitation(&w.at("excitation"), &group.excitation, raw, order);
                Some(MuscleGroup {
                    name: group.name.clone(),
                    excitation: excitation?,
                })
            })
            .collect();
        let muscles = raw
            .muscles
            .iter()
            .enumerate()
            .map(|(m, muscle)| {
                let place = format!("muscles[{m}]");
                let w = Where(&place);
                self.name(&w.at("name"), &muscle.name, &mut seen, "muscle");
                let origin = self.muscle_point(&w.at("origin"), &muscle.origin, raw, order);
                let via: Vec<Option<MusclePoint>> = muscle
                    .via
                    .iter()
                    .enumerate()
                    .map(|(i, p)| self.muscle_point(&w.at(&format!("via[{i}]")), p, raw, order))
                    .collect();
                let insertion =
                    self.muscle_point(&w.at("insertion"), &muscle.insertion, raw, order);
                let properties = self.muscle_properties(&w, muscle);
                let excitation = match (&muscle.excitation, &muscle.group) {
                    (Some(e), None) => self
                        .excitation(&w.at("excitation"), e, raw, order)
                        .map(MuscleExcitation::Own),
                    (None, Some(group)) => {
                        let index = raw.muscle_groups.iter().position(|g| &g.name == group);
                        if index.is_none() {
                            let known: Vec<String> = raw
                                .muscle_groups
                                .iter()
                                .map(|g| format!("`{}`", g.name))
                                .collect();
                            let known = if known.is_empty() {
                                "the model has no muscle groups".to_string()
                            } else {
                                format!("muscle groups: {}", known.join(", "))
                            };
                            self.error(
                                &w.at("group"),
                                format!("no muscle group named `{group}` ({known})"),
                            );
                        }
                        index.map(MuscleExcitation::Group)
                    }
                    (Some(_), Some(_)) => {
                        self.error(
                            &w.at("group"),
                            "give exactly one of `excitation` and `group`, not both",
                        );
                        None
                    }
                    (None, None) => {
                        self.error(
                            &w.at("name"),
                            format!(
                                "muscle `{}` has no excitation: give `excitation` or `group`",
                                muscle.name
                            ),
                        );
                        None
                    }
                };
                let via: Option<Vec<MusclePoint>> = via.into_iter().collect();
                Some(Muscle {
                    name: muscle.name.clone(),
                    origin: origin?,
                    via: via?,
                    insertion: insertion?,
                    properties: properties?,
                    excitation: excitation?,
                })
            })
            .collect();
        (muscles, groups)
    }

    /// A point of a path: on a link (`along`, `normal`), a body (the same, from its CG) or the
    /// seat (`x`, `y`).
    fn muscle_point(
        &mut self,
        path: &str,
        point: &raw::MusclePoint,
        raw: &raw::ModelFile,
        order: Option<&[(usize, usize)]>,
    ) -> Option<MusclePoint> {
        let at = |field: &str| format!("{path}.{field}");
        let length = Dimension::LENGTH;
        let link = raw.links.iter().position(|l| l.name == point.on);
        let body = raw.bodies.iter().position(|b| b.name == point.on);
        let frame = match (point.on.as_str(), link, body) {
            ("seat", _, _) => Some(PointFrame::Seat),
            (_, Some(_), Some(_)) => {
                self.error(
                    &at("on"),
                    format!(
                        "`{}` names both a link and a body: rename one of them",
                        point.on
                    ),
                );
                None
            }
            (_, Some(link), None) => {
                // In chain order; a chain that is not sound was reported already.
                order
                    .and_then(|order| order.iter().position(|&(l, _)| l == link))
                    .map(PointFrame::Link)
            }
            (_, None, Some(body)) => Some(PointFrame::Body(body)),
            (name, None, None) => {
                self.error(
                    &at("on"),
                    format!(
                        "no link or body named `{name}` ({}; {}; or `seat`)",
                        names("links", &raw.links),
                        names("bodies", &raw.bodies)
                    ),
                );
                None
            }
        };
        let (a, b, wrong) = if point.on == "seat" {
            (
                (&point.x, "x"),
                (&point.y, "y"),
                [("along", &point.along), ("normal", &point.normal)],
            )
        } else {
            (
                (&point.along, "along"),
                (&point.normal, "normal"),
                [("x", &point.x), ("y", &point.y)],
            )
        };
        for (field, value) in wrong {
            if value.is_some() {
                let how = if point.on == "seat" {
                    "a point on the seat is given by `x` (forward) and `y` (up)"
                } else {
                    "a point on a link or a body is given by `along` and `normal`"
                };
                self.error(&at(field), format!("`{field}` does not apply here: {how}"));
                return None;
            }
        }
        let a = self.optional(&at(a.1), a.0.as_ref(), length, 0.0);
        let b = self.optional(&at(b.1), b.0.as_ref(), length, 0.0);
        Some(MusclePoint {
            frame: frame?,
            a: a?,
            b: b?,
        })
    }

    /// The DeGrooteFregly2016 properties, each at OpenSim's default when not given, within the
    /// bounds OpenSim enforces (and a positive optimal fibre length and contraction velocity,
    /// which the equations divide by).
    fn muscle_properties(&mut self, w: &Where<'_>, m: &raw::Muscle) -> Option<MuscleProperties> {
        use Dimension as D;
        let value = |checker: &mut Self,
                     field: &str,
                     q: &Option<Quantity>,
                     dimension: Dimension,
                     default: f64,
                     sign: Sign| {
            checker.signed_optional(
                &w.at(field),
                q.as_ref(),
                dimension,
                default,
                sign,
                &field.replace('_', " "),
            )
        };
        let force = value(
            self,
            "max_isometric_force",
            &m.max_isometric_force,
            D::FORCE,
            defaults::MAX_ISOMETRIC_FORCE,
            Sign::NonNegative,
        );
        let optimal = value(
            self,
            "optimal_fiber_length",
            &m.optimal_fiber_length,
            D::LENGTH,
            defaults::OPTIMAL_FIBER_LENGTH,
            Sign::Positive,
        );
        let slack = value(
            self,
            "tendon_slack_length",
            &m.tendon_slack_length,
            D::LENGTH,
            defaults::TENDON_SLACK_LENGTH,
            Sign::NonNegative,
        );
        let pennation = value(
            self,
            "pennation_angle_at_optimal",
            &m.pennation_angle_at_optimal,
            D::ANGLE,
            defaults::PENNATION_ANGLE_AT_OPTIMAL,
            Sign::NonNegative,
        );
        let pennation = match pennation {
            Some(alpha) if alpha >= std::f64::consts::FRAC_PI_2 => {
                self.error(
                    &w.at("pennation_angle_at_optimal"),
                    format!(
                        "pennation angle at optimal must be less than π/2 rad, got {alpha} rad"
                    ),
                );
                None
            }
            alpha => alpha,
        };
        let velocity = value(
            self,
            "max_contraction_velocity",
            &m.max_contraction_velocity,
            D::FREQUENCY,
            defaults::MAX_CONTRACTION_VELOCITY,
            Sign::Positive,
        );
        let strain = value(
            self,
            "passive_fiber_strain_at_one_norm_force",
            &m.passive_fiber_strain_at_one_norm_force,
            D::NONE,
            defaults::PASSIVE_FIBER_STRAIN_AT_ONE_NORM_FORCE,
            Sign::Positive,
        );
        let width = value(
            self,
            "active_force_width_scale",
            &m.active_force_width_scale,
            D::NONE,
            defaults::ACTIVE_FORCE_WIDTH_SCALE,
            Sign::Positive,
        );
        let width = match width {
            Some(s) if s < 1.0 => {
                self.error(
                    &w.at("active_force_width_scale"),
                    format!("active force width scale must be at least 1, got {s}"),
                );
                None
            }
            s => s,
        };
        let damping = value(
            self,
            "fiber_damping",
            &m.fiber_damping,
            D::NONE,
            defaults::FIBER_DAMPING,
            Sign::NonNegative,
        );
        let activation = self.optional(
            &w.at("default_activation"),
            m.default_activation.as_ref(),
            D::NONE,
            defaults::DEFAULT_ACTIVATION,
        );
        let activation = match activation {
            Some(a) if !(a > 0.0 && a <= 1.0) => {
                self.error(
                    &w.at("default_activation"),
                    format!("an activation must lie in (0, 1], got {a}"),
                );
                None
            }
            a => a,
        };
        let tau_a = value(
            self,
            "activation_time_constant",
            &m.activation_time_constant,
            D::TIME,
            defaults::ACTIVATION_TIME_CONSTANT,
            Sign::Positive,
        );
        let tau_d = value(
            self,
            "deactivation_time_constant",
            &m.deactivation_time_constant,
            D::TIME,
            defaults::DEACTIVATION_TIME_CONSTANT,
            Sign::Positive,
        );
        let smoothing = value(
            self,
            "activation_dynamics_smoothing",
            &m.activation_dynamics_smoothing,
            D::NONE,
            defaults::ACTIVATION_DYNAMICS_SMOOTHING,
            Sign::Positive,
        );
        Some(MuscleProperties {
            max_isometric_force: force?,
            optimal_fiber_length: optimal?,
            tendon_slack_length: slack?,
            pennation_angle_at_optimal: pennation?,
            max_contraction_velocity: velocity?,
            passive_fiber_strain_at_one_norm_force: strain?,
            active_force_width_scale: width?,
            fiber_damping: damping?,
            default_activation: activation?,
            activation_time_constant: tau_a?,
            deactivation_time_constant: tau_d?,
            activation_dynamics_smoothing: smoothing?,
        })
    }

    /// An excitation at `path`: exactly one of a constant, a table or feedback.
    fn excitation(
        &mut self,
        path: &str,
        e: &raw::Excitation,
        raw: &raw::ModelFile,
        order: Option<&[(usize, usize)]>,
    ) -> Option<Excitation> {
        let at = |field: &str| format!("{path}.{field}");
        match (&e.constant, &e.table, &e.feedback) {
            (Some(c), None, None) => {
                let c = self.quantity(&at("constant"), c, Dimension::NONE)?;
                self.excitation_value(&at("constant"), c)
                    .map(Excitation::Constant)
            }
            (None, Some(rows), None) => {
                let points = self.table(
                    &at("table"),
                    rows,
                    (Dimension::TIME, Dimension::NONE),
                    "time",
                )?;
                let mut ok = true;
                for (i, &(_, value)) in points.iter().enumerate() {
                    ok &= self
                        .excitation_value(&format!("{}[{i}][1]", at("table")), value)
                        .is_some();
                }
                ok.then_some(Excitation::Table(points))
            }
            (None, None, Some(f)) => self.feedback(&at("feedback"), f, raw, order),
            _ => {
                self.error(
                    path,
                    "give exactly one of `constant`, `table` and `feedback`",
                );
                None
            }
        }
    }

    /// An excitation's value, in [0, 1].
    fn excitation_value(&mut self, path: &str, value: f64) -> Option<f64> {
        if (0.0..=1.0).contains(&value) {
            Some(value)
        } else {
            self.error(
                path,
                format!("an excitation must lie in [0, 1], got {value}"),
            );
            None
        }
    }

    /// A feedback law: its channel named as the model's channels are (`head_rotation`,
    /// `phi_<pivot>`), its gains, a baseline in [0, 1] and a positive delay. Whether the model
    /// has a head for `head_rotation` is checked once it is assembled.
    fn feedback(
        &mut self,
        path: &str,
        f: &raw::Feedback,
        raw: &raw::ModelFile,
        order: Option<&[(usize, usize)]>,
    ) -> Option<Excitation> {
        let at = |field: &str| format!("{path}.{field}");
        let channel = match f.channel.as_str() {
            "head_rotation" => Some(FeedbackChannel::HeadRotation),
            name => {
                let pivot = name
                    .strip_prefix("phi_")
                    .and_then(|pivot| raw.pivots.iter().position(|p| p.name == pivot));
                match pivot {
                    Some(pivot) => order
                        .and_then(|order| order.iter().position(|&(_, j)| j == pivot))
                        .map(FeedbackChannel::Pivot),
                    None => {
                        let mut known = vec!["`head_rotation`".to_string()];
                        known.extend(raw.pivots.iter().map(|p| format!("`phi_{}`", p.name)));
                        self.error(
                            &at("channel"),
                            format!(
                                "no channel `{name}` to feed back (channels: {})",
                                known.join(", ")
                            ),
                        );
                        None
                    }
                }
            }
        };
        let target = self.optional(&at("target"), f.target.as_ref(), Dimension::ANGLE, 0.0);
        let gain = self.quantity(&at("gain"), &f.gain, Dimension::PER_ANGLE);
        let rate_gain = self.optional(
            &at("rate_gain"),
            f.rate_gain.as_ref(),
            Dimension::TIME_PER_ANGLE,
            0.0,
        );
        let baseline = self
            .optional(&at("baseline"), f.baseline.as_ref(), Dimension::NONE, 0.0)
            .and_then(|b| self.excitation_value(&at("baseline"), b));
        let delay = self.signed(
            &at("delay"),
            &f.delay,
            Dimension::TIME,
            Sign::Positive,
            "delay",
        );
        Some(Excitation::Feedback(Feedback {
            channel: channel?,
            target: target?,
            gain: gain?,
            rate_gain: rate_gain?,
            baseline: baseline?,
            delay: delay?,
        }))
    }

    /// What needs the assembled model: every segment of every path has length at the initial
    /// posture, the fibre too (the path is longer than the rigid tendon), and `head_rotation`
    /// is fed back only in a model with a head.
    pub(super) fn muscle_paths(&mut self, model: &Model, raw: &raw::ModelFile) {
        let raw_index = |name: &str| raw.muscles.iter().position(|m| m.name == name);
        for muscle in &model.muscles {
            let Some(m) = raw_index(&muscle.name) else {
                continue;
            };
            let place = format!("muscles[{m}]");
            let w = Where(&place);
            let points: Vec<(f64, f64)> = muscle
                .points()
                .map(|p| model.initial_muscle_point(p))
                .collect();
            let field = |k: usize| match k {
                0 => "origin".to_string(),
                k if k == points.len() - 1 => "insertion".to_string(),
                k => format!("via[{}]", k - 1),
            };
            let mut length = 0.0;
            for k in 1..points.len() {
                let (x0, y0) = points[k - 1];
                let (x1, y1) = points[k];
                let segment = (x1 - x0).hypot(y1 - y0);
                if segment < SHORTEST {
                    self.error(
                        &w.at(&format!("{}.on", field(k))),
                        format!(
                            "muscle `{}` has a path of zero length from its {} to its {} at the initial posture (both at x = {x1} m, y = {y1} m): its direction, and so its moment arms, would be undefined",
                            muscle.name,
                            field(k - 1).replace(['[', ']'], " ").trim(),
                            field(k).replace(['[', ']'], " ").trim(),
                        ),
                    );
                }
                length += segment;
            }
            let slack = muscle.properties.tendon_slack_length;
            if length > SHORTEST && length <= slack {
                self.error(
                    &w.at("tendon_slack_length"),
                    format!(
                        "the path of muscle `{}` is {length} m long at the initial posture, no longer than its rigid tendon's slack length {slack} m: the fibre would have no length",
                        muscle.name
                    ),
                );
            }
        }
        let feedbacks =
            model
                .muscles
                .iter()
                .enumerate()
                .filter_map(|(m, muscle)| match &muscle.excitation {
                    MuscleExcitation::Own(e) => Some((format!("muscles[{m}].excitation"), e)),
                    MuscleExcitation::Group(_) => None,
                })
                .chain(model.muscle_groups.iter().enumerate().map(|(g, group)| {
                    (format!("muscle_groups[{g}].excitation"), &group.excitation)
                }));
        let mut headless = Vec::new();
        for (path, excitation) in feedbacks {
            if let Excitation::Feedback(f) = excitation
                && f.channel == FeedbackChannel::HeadRotation
                && model.head().is_none()
            {
                headless.push(format!("{path}.feedback.channel"));
            }
        }
        for path in headless {
            self.error(
                &path,
                "no channel `head_rotation` to feed back: the model has no head (no head restraint and no body named `head`)",
            );
        }
    }

    /// `scenario.muscles`, which only a model with muscles may give.
    pub(super) fn muscle_state(&mut self, raw: &raw::ModelFile) -> Option<bool> {
        let state = raw.scenario.as_ref().and_then(|s| s.muscles);
        if state.is_some() && raw.muscles.is_empty() {
            self.error(
                "scenario.muscles",
                "the model has no muscles to be active or passive",
            );
            return None;
        }
        Some(state != Some(raw::MuscleState::Passive))
    }
}

#[cfg(test)]
mod tests {
    use crate::error::{Diagnostic, SpecError};
    use crate::model::{Excitation, FeedbackChannel, MuscleExcitation, PointFrame};
    use crate::parse;

    /// The muscle-pendulum, the canonical model with a muscle.
    const PENDULUM: &str = include_str!("../../models/muscle-pendulum.yaml");

    /// The pendulum's text with `from` replaced by `to` (which must be there).
    fn edited(from: &str, to: &str) -> String {
        assert!(PENDULUM.contains(from), "the pendulum has no `{from}`");
        PENDULUM.replacen(from, to, 1)
    }

    /// The diagnostics of `text`, which must fail.
    fn problems(text: &str) -> Vec<Diagnostic> {
        match parse(text, "pendulum.yaml") {
            Err(SpecError::Invalid(d)) => d.0,
            other => panic!("expected diagnostics, got {other:?}"),
        }
    }

    /// The one diagnostic of `text`, at `path`, on the line holding `line_text`, with a
    /// message containing `message`.
    fn refused(text: &str, path: &str, line_text: &str, message: &str) {
        let problems = problems(text);
        assert_eq!(problems.len(), 1, "{problems:#?}");
        let d = &problems[0];
        assert_eq!(d.file, "pendulum.yaml");
        assert_eq!(d.path, path, "{d}");
        let line = text
            .lines()
            .position(|l| l.contains(line_text))
            .map(|i| i + 1)
            .unwrap();
        assert_eq!(d.line, line, "{d}");
        assert!(d.message.contains(message), "{d}");
    }

    #[test]
    fn the_pendulum_reads_with_opensim_defaults() {
        let model = parse(PENDULUM, "muscle-pendulum.yaml").unwrap();
        let [muscle] = &model.muscles[..] else {
            panic!("one muscle: {:?}", model.muscles);
        };
        assert_eq!(muscle.name, "extensor");
        assert_eq!(muscle.origin.frame, PointFrame::Seat);
        assert_eq!((muscle.origin.a, muscle.origin.b), (-0.05, 0.0));
        assert_eq!(muscle.insertion.frame, PointFrame::Link(0));
        assert_eq!((muscle.insertion.a, muscle.insertion.b), (0.15, 0.0));
        let p = &muscle.properties;
        assert_eq!(p.max_isometric_force, 200.0);
        assert_eq!(p.optimal_fiber_length, 0.12);
        assert_eq!(p.tendon_slack_length, 0.05);
        assert_eq!(p.pennation_angle_at_optimal, 0.0);
        assert_eq!(p.max_contraction_velocity, 10.0);
        assert_eq!(p.fiber_damping, 0.0);
        assert_eq!(p.default_activation, 0.01);
        // OpenSim's defaults (DeGrooteFregly2016Muscle::constructProperties)
        assert_eq!(p.passive_fiber_strain_at_one_norm_force, 0.6);
        assert_eq!(p.active_force_width_scale, 1.0);
        assert_eq!(p.activation_time_constant, 0.015);
        assert_eq!(p.deactivation_time_constant, 0.060);
        assert_eq!(p.activation_dynamics_smoothing, 0.1);
        assert_eq!(
            muscle.excitation,
            MuscleExcitation::Own(Excitation::Table(vec![(0.02, 0.01), (0.03, 1.0)]))
        );
        assert!(model.scenario.muscles_active);
        assert_eq!(
            model.summary(),
            "muscle-pendulum: 1 link, 1 pivot, 1 muscle, no head restraint, half-sine pulse of 0 km/h over 100 ms"
        );
        assert_eq!(model.head_restraint, None);
        assert_eq!(model.pulse.acceleration(0.05), 0.0);
        // the path at the initial posture: from (−0.05, 0) to (0, 0.15)
        let (x, y) = model.initial_muscle_point(&muscle.insertion);
        assert!(x.abs() < 1e-15 && (y - 0.15).abs() < 1e-15);
    }

    #[test]
    fn the_muscle_parameters_are_listed_set_and_written() {
        let mut model = parse(PENDULUM, "muscle-pendulum.yaml").unwrap();
        let paths: Vec<String> = model
            .parameters()
            .into_iter()
            .map(|p| p.path)
            .filter(|p| p.starts_with("muscle"))
            .collect();
        let property = |name: &str| format!("muscles.extensor.{name}");
        let mut expected: Vec<String> = [
            "origin.x",
            "origin.y",
            "insertion.along",
            "insertion.normal",
            "max_isometric_force",
            "optimal_fiber_length",
            "tendon_slack_length",
            "pennation_angle_at_optimal",
            "max_contraction_velocity",
            "passive_fiber_strain_at_one_norm_force",
            "active_force_width_scale",
            "fiber_damping",
            "default_activation",
            "activation_time_constant",
            "deactivation_time_constant",
            "activation_dynamics_smoothing",
            "excitation.table.0.time",
            "excitation.table.0.value",
            "excitation.table.1.time",
            "excitation.table.1.value",
        ]
        .map(property)
        .to_vec();
        expected.push("muscles.active".into());
        assert_eq!(paths, expected);
        let flag = model
            .parameters()
            .into_iter()
            .find(|p| p.path == "muscles.active")
            .unwrap();
        assert!(flag.flag);
        assert_eq!(flag.value, 1.0);
        assert!(model.set_parameter("muscles.active", 0.5).is_err());
        model.set_parameter("muscles.active", 0.0).unwrap();
        model
            .set_parameter("muscles.extensor.max_isometric_force", 250.0)
            .unwrap();
        assert!(!model.scenario.muscles_active);
        assert_eq!(model.muscles[0].properties.max_isometric_force, 250.0);
        // written and read back, passive and all
        let again = parse(&model.to_yaml(), "muscle-pendulum.yaml").unwrap();
        assert_eq!(again, model);
        assert!(model.to_yaml().contains("muscles: passive"));
        assert_eq!(model.check(), Ok(()));
        // a model without muscles has none of these
        let plain = parse(&without_muscles(), "plain.yaml").unwrap();
        assert!(
            plain
                .parameters()
                .iter()
                .all(|p| !p.path.starts_with("muscle"))
        );
        assert!(!plain.to_yaml().contains("muscles"));
    }

    #[test]
    fn groups_vias_bodies_and_feedback_read_and_round_trip() {
        let text = r#"
links:
  - { name: thoracic, mass: 8 kg, length: 10 cm, inertia: uniform rod, angle: 20 deg }
  - { name: neck, mass: 1 kg, length: 10 cm, inertia: uniform rod, angle: 5 deg }
pivots:
  - { name: t4_t5, below: seat, above: thoracic, spring: { flexion: 100, extension: 140 } }
  - { name: c7_t1, below: thoracic, above: neck, spring: { flexion: 20, extension: 50 } }
bodies:
  - { name: head, link: neck, mass: 5 kg, inertia: 0.03 kg*m^2 }
muscle_groups:
  - name: extensors
    excitation:
      feedback: { channel: head_rotation, gain: 2 rad^-1, rate_gain: 0.1 s/rad, baseline: 0.05, delay: 20 ms }
muscles:
  - name: splenius
    origin: { on: thoracic, along: 10 cm, normal: -2 cm }
    via: [ { on: neck, along: 5 cm, normal: -1.5 cm } ]
    insertion: { on: head, along: 0 cm, normal: -4 cm }
    optimal_fiber_length: 6 cm
    tendon_slack_length: 2 cm
    group: extensors
  - name: scm
    origin: { on: seat, x: 3 cm, y: 10 cm }
    insertion: { on: head, normal: 2 cm }
    optimal_fiber_length: 6 cm
    tendon_slack_length: 2 cm
    excitation: { feedback: { channel: phi_c7_t1, target: 5 deg, gain: -1, delay: 30 ms } }
pulse:
  half_sine: { delta_v: 20 km/h, duration: 100 ms }
"#;
        let model = parse(text, "neck.yaml").unwrap();
        let splenius = &model.muscles[0];
        assert_eq!(splenius.origin.frame, PointFrame::Link(0));
        assert_eq!(splenius.via[0].frame, PointFrame::Link(1));
        assert_eq!(splenius.insertion.frame, PointFrame::Body(0));
        assert_eq!(splenius.excitation, MuscleExcitation::Group(0));
        let Excitation::Feedback(f) = &model.muscle_groups[0].excitation else {
            panic!("feedback");
        };
        assert_eq!(f.channel, FeedbackChannel::HeadRotation);
        assert_eq!(
            (f.gain, f.rate_gain, f.baseline, f.delay),
            (2.0, 0.1, 0.05, 0.02)
        );
        let MuscleExcitation::Own(Excitation::Feedback(f)) = &model.muscles[1].excitation else {
            panic!("feedback");
        };
        assert_eq!(f.channel, FeedbackChannel::Pivot(1));
        assert!((f.target - 5f64.to_radians()).abs() < 1e-15);
        assert!(
            model
                .parameters()
                .iter()
                .any(|p| p.path == "muscle_groups.extensors.excitation.feedback.delay")
        );
        assert!(
            model
                .parameters()
                .iter()
                .any(|p| p.path == "muscles.splenius.via.0.normal")
        );
        assert_eq!(parse(&model.to_yaml(), "neck.yaml").unwrap(), model);
    }

    #[test]
    fn a_point_on_nothing_is_refused() {
        refused(
            &edited("on: rod, along", "on: rdo, along"),
            "muscles[0].insertion.on",
            "on: rdo",
            "no link or body named `rdo` (links: `rod`; the model has no bodies; or `seat`)",
        );
        refused(
            &edited("on: seat, x: -5 cm, y: 0 cm", "on: seat, along: -5 cm"),
            "muscles[0].origin.along",
            "on: seat, along",
            "a point on the seat is given by `x` (forward) and `y` (up)",
        );
    }

    #[test]
    fn a_path_of_zero_length_is_refused() {
        refused(
            &edited(
                "{ on: seat, x: -5 cm, y: 0 cm }",
                "{ on: seat, x: 0 cm, y: 15 cm }",
            ),
            "muscles[0].insertion.on",
            "insertion: { on: rod",
            "muscle `extensor` has a path of zero length from its origin to its insertion at the initial posture",
        );
        refused(
            &edited("tendon_slack_length: 5 cm", "tendon_slack_length: 20 cm"),
            "muscles[0].tendon_slack_length",
            "tendon_slack_length: 20 cm",
            "no longer than its rigid tendon's slack length 0.2 m",
        );
    }

    #[test]
    fn a_negative_force_or_length_is_refused() {
        refused(
            &edited("max_isometric_force: 200 N", "max_isometric_force: -200 N"),
            "muscles[0].max_isometric_force",
            "max_isometric_force: -200 N",
            "max isometric force must not be negative, got -200 N",
        );
        refused(
            &edited(
                "optimal_fiber_length: 12 cm",
                "optimal_fiber_length: -12 cm",
            ),
            "muscles[0].optimal_fiber_length",
            "optimal_fiber_length: -12 cm",
            "optimal fiber length must be positive, got -0.12 m",
        );
        refused(
            &edited("tendon_slack_length: 5 cm", "tendon_slack_length: -5 cm"),
            "muscles[0].tendon_slack_length",
            "tendon_slack_length: -5 cm",
            "tendon slack length must not be negative, got -0.05 m",
        );
    }

    #[test]
    fn an_activation_outside_zero_one_is_refused() {
        for bad in ["0", "1.5", "-0.1"] {
            refused(
                &edited(
                    "default_activation: 0.01",
                    &format!("default_activation: {bad}"),
                ),
                "muscles[0].default_activation",
                "default_activation:",
                &format!(
                    "an activation must lie in (0, 1], got {}",
                    bad.parse::<f64>().unwrap()
                ),
            );
        }
        refused(
            &edited("[30 ms, 1]", "[30 ms, 1.2]"),
            "muscles[0].excitation.table[1][1]",
            "[30 ms, 1.2]",
            "an excitation must lie in [0, 1], got 1.2",
        );
    }

    #[test]
    fn a_time_constant_not_positive_is_refused() {
        for field in ["activation_time_constant", "deactivation_time_constant"] {
            refused(
                &edited(
                    "default_activation: 0.01",
                    &format!("default_activation: 0.01\n    {field}: 0 ms"),
                ),
                &format!("muscles[0].{field}"),
                &format!("{field}: 0 ms"),
                &format!("{} must be positive, got 0 s", field.replace('_', " ")),
            );
        }
    }

    #[test]
    fn a_feedback_on_an_unknown_channel_is_refused() {
        let feedback = |channel: &str| {
            edited(
                "table: [[20 ms, 0.01], [30 ms, 1]]",
                &format!("feedback: {{ channel: {channel}, gain: 2, delay: 20 ms }}"),
            )
        };
        refused(
            &feedback("phi_oc"),
            "muscles[0].excitation.feedback.channel",
            "channel: phi_oc",
            "no channel `phi_oc` to feed back (channels: `head_rotation`, `phi_base`)",
        );
        // the pendulum has no head
        refused(
            &feedback("head_rotation"),
            "muscles[0].excitation.feedback.channel",
            "channel: head_rotation",
            "no channel `head_rotation` to feed back: the model has no head",
        );
        assert!(parse(&feedback("phi_base"), "pendulum.yaml").is_ok());
        refused(
            &edited(
                "table: [[20 ms, 0.01], [30 ms, 1]]",
                "feedback: { channel: phi_base, gain: 2, delay: 0 ms }",
            ),
            "muscles[0].excitation.feedback.delay",
            "delay: 0 ms",
            "delay must be positive, got 0 s",
        );
    }

    #[test]
    fn an_excitation_is_given_once() {
        refused(
            &edited(
                "excitation:\n      table",
                "group: neck\n    excitation:\n      table",
            ),
            "muscles[0].group",
            "group: neck",
            "give exactly one of `excitation` and `group`, not both",
        );
        refused(
            &edited(
                "table: [[20 ms, 0.01], [30 ms, 1]]",
                "{ constant: 0.1, table: [[0, 0], [1, 1]] }",
            ),
            "muscles[0].excitation",
            "{ constant: 0.1",
            "give exactly one of `constant`, `table` and `feedback`",
        );
        // only a model with muscles says whether they are active
        refused(
            &(without_muscles() + "scenario:\n  muscles: passive\n"),
            "scenario.muscles",
            "muscles: passive",
            "the model has no muscles to be active or passive",
        );
    }

    /// The pendulum without its muscle (and so without its scenario).
    fn without_muscles() -> String {
        let end = PENDULUM.find("muscles:").unwrap();
        format!(
            "{}pulse:\n  half_sine: {{ delta_v: 0 m/s, duration: 100 ms }}\n",
            &PENDULUM[..end]
        )
    }
}
