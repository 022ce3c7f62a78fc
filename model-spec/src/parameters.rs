//! The model's parameters: every numeric value named by its path (`links.thoracic.mass`),
//! listed, read and set at run time (`--set`, sweeps, sensitivities, fits) through one visitor
//! of the model's values, which also says each one's dimension and whether it is a flag.

use crate::model::{Excitation, Model, MuscleExcitation, MusclePoint, PointFrame, Pulse, Spring};
use crate::units::Dimension;

/// One numeric value of the model that can be changed at run time, named by its path.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// The path, mirroring the YAML with names for list items: `links.thoracic.mass`.
    pub path: String,
    /// The value (SI).
    pub value: f64,
    /// Its dimension.
    pub dimension: Dimension,
    /// Whether it is a flag, 1 on and 0 off (`head_restraint.enabled`): it takes no other
    /// value, so it is neither differentiated nor fitted.
    pub flag: bool,
}

/// Why a parameter could not be set.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// No parameter has this path.
    #[error("no parameter `{path}` in model `{model}` (see `whiplash params {model}`)")]
    Unknown {
        /// The path asked for.
        path: String,
        /// The model.
        model: String,
    },
    /// The value is not finite.
    #[error("parameter `{path}` must be finite, got {value}")]
    NotFinite {
        /// The path.
        path: String,
        /// The value.
        value: f64,
    },
    /// A flag (such as `head_restraint.enabled`) takes 1 (on) or 0 (off).
    #[error("parameter `{path}` is a flag: 1 (on) or 0 (off), got {value}")]
    NotAFlag {
        /// The path.
        path: String,
        /// The value.
        value: f64,
    },
}

/// What the parameter visitor calls for each parameter: its path, value and dimension, and
/// whether it is a flag (1 on, 0 off).
struct Visitor<'v>(&'v mut dyn FnMut(String, &mut f64, Dimension, bool));

impl Visitor<'_> {
    /// A quantity.
    fn value(&mut self, path: String, value: &mut f64, dimension: Dimension) {
        (self.0)(path, value, dimension, false);
    }

    /// A flag, 1 on and 0 off.
    fn flag(&mut self, path: String, value: &mut f64) {
        (self.0)(path, value, Dimension::NONE, true);
    }
}

/// An excitation's numbers, under `at` (`muscles.extensor.excitation`).
fn visit_excitation(visit: &mut Visitor<'_>, at: &str, excitation: &mut Excitation) {
    use Dimension as D;
    match excitation {
        Excitation::Constant(value) => visit.value(format!("{at}.constant"), value, D::NONE),
        Excitation::Table(points) => {
            for (i, (t, e)) in points.iter_mut().enumerate() {
                visit.value(format!("{at}.table.{i}.time"), t, D::TIME);
                visit.value(format!("{at}.table.{i}.value"), e, D::NONE);
            }
        }
        Excitation::Feedback(f) => {
            let at = |field: &str| format!("{at}.feedback.{field}");
            visit.value(at("target"), &mut f.target, D::ANGLE);
            visit.value(at("gain"), &mut f.gain, D::PER_ANGLE);
            visit.value(at("rate_gain"), &mut f.rate_gain, D::TIME_PER_ANGLE);
            visit.value(at("baseline"), &mut f.baseline, D::NONE);
            visit.value(at("delay"), &mut f.delay, D::TIME);
        }
    }
}

impl Model {
    /// Every numeric value of the model, in a fixed order: gravity, links, pivots, bodies,
    /// head restraint, muscles, pulse, scenario.
    pub fn parameters(&self) -> Vec<Parameter> {
        let mut out = Vec::new();
        self.clone()
            .visit_parameters(&mut |path, value, dimension, flag| {
                out.push(Parameter {
                    path,
                    value: *value,
                    dimension,
                    flag,
                })
            });
        out
    }

    /// Set the parameter at `path` to `value` (SI).
    pub fn set_parameter(&mut self, path: &str, value: f64) -> Result<(), ParameterError> {
        if !value.is_finite() {
            return Err(ParameterError::NotFinite {
                path: path.to_string(),
                value,
            });
        }
        let mut found = None;
        self.visit_parameters(&mut |p, v, _, flag| {
            if p == path {
                if !flag || value == 0.0 || value == 1.0 {
                    *v = value;
                }
                found = Some(flag);
            }
        });
        match found {
            Some(true) if value != 0.0 && value != 1.0 => Err(ParameterError::NotAFlag {
                path: path.to_string(),
                value,
            }),
            Some(_) => Ok(()),
            None => Err(ParameterError::Unknown {
                path: path.to_string(),
                model: self.name.clone(),
            }),
        }
    }

    /// The dimension of the parameter at `path`, if there is one.
    pub fn parameter_dimension(&self, path: &str) -> Option<Dimension> {
        self.parameters()
            .into_iter()
            .find(|p| p.path == path)
            .map(|p| p.dimension)
    }

    fn visit_parameters(&mut self, visit: &mut dyn FnMut(String, &mut f64, Dimension, bool)) {
        use Dimension as D;
        let mut visit = Visitor(visit);
        visit.value("gravity".into(), &mut self.gravity, D::ACCELERATION);
        for link in &mut self.links {
            let at = |field: &str| format!("links.{}.{field}", link.name);
            visit.value(at("mass"), &mut link.mass, D::MASS);
            visit.value(at("length"), &mut link.length, D::LENGTH);
            visit.value(at("cg"), &mut link.cg, D::LENGTH);
            visit.value(at("inertia"), &mut link.inertia, D::INERTIA);
            visit.value(at("angle"), &mut link.angle, D::ANGLE);
        }
        for pivot in &mut self.pivots {
            let at = |field: &str| format!("pivots.{}.{field}", pivot.name);
            match &mut pivot.spring {
                Spring::Bilinear { flexion, extension } => {
                    visit.value(at("spring.flexion"), flexion, D::ROTATIONAL_STIFFNESS);
                    visit.value(at("spring.extension"), extension, D::ROTATIONAL_STIFFNESS);
                }
                Spring::Table { points } => {
                    for (i, (angle, moment)) in points.iter_mut().enumerate() {
                        visit.value(at(&format!("spring.table.{i}.rotation")), angle, D::ANGLE);
                        visit.value(at(&format!("spring.table.{i}.moment")), moment, D::MOMENT);
                    }
                }
                Spring::SmoothTable { points } => {
                    for (i, (angle, moment)) in points.iter_mut().enumerate() {
                        let row = |field: &str| at(&format!("spring.smooth_table.{i}.{field}"));
                        visit.value(row("rotation"), angle, D::ANGLE);
                        visit.value(row("moment"), moment, D::MOMENT);
                    }
                }
                Spring::RangeOfMotion {
                    flexion,
                    extension,
                    past_flexion,
                    past_extension,
                } => {
                    visit.value(at("spring.flexion"), flexion, D::ROTATIONAL_STIFFNESS);
                    visit.value(at("spring.extension"), extension, D::ROTATIONAL_STIFFNESS);
                    for (side, s) in [("flexion", past_flexion), ("extension", past_extension)] {
                        let of =
                            |field: &str| at(&format!("spring.range_of_motion.{side}.{field}"));
                        visit.value(of("limit"), &mut s.limit, D::ANGLE);
                        visit.value(of("moment"), &mut s.moment, D::MOMENT);
                        visit.value(of("scale"), &mut s.scale, D::ANGLE);
                    }
                }
            }
            visit.value(at("damping"), &mut pivot.damping, D::ROTATIONAL_DAMPING);
            if let Some(points) = &mut pivot.damping_factor {
                for (i, (angle, factor)) in points.iter_mut().enumerate() {
                    visit.value(at(&format!("damping_factor.{i}.rotation")), angle, D::ANGLE);
                    visit.value(at(&format!("damping_factor.{i}.factor")), factor, D::NONE);
                }
            }
            if let Some(neutral) = &mut pivot.neutral {
                visit.value(at("neutral"), neutral, D::ANGLE);
            }
        }
        for body in &mut self.bodies {
            let at = |field: &str| format!("bodies.{}.{field}", body.name);
            visit.value(at("mass"), &mut body.mass, D::MASS);
            visit.value(at("inertia"), &mut body.inertia, D::INERTIA);
            visit.value(at("offset_along"), &mut body.offset_along, D::LENGTH);
            visit.value(at("offset_normal"), &mut body.offset_normal, D::LENGTH);
            let (x, z) = &mut body.measuring_point;
            visit.value(at("measuring_point.x"), x, D::LENGTH);
            visit.value(at("measuring_point.z"), z, D::LENGTH);
        }
        if let Some(hr) = &mut self.head_restraint {
            visit.value(
                "head_restraint.head_radius".into(),
                &mut hr.head_radius,
                D::LENGTH,
            );
            visit.value("head_restraint.backset".into(), &mut hr.backset, D::LENGTH);
            visit.value(
                "head_restraint.stiffness".into(),
                &mut hr.stiffness,
                D::STIFFNESS,
            );
            visit.value(
                "head_restraint.damping".into(),
                &mut hr.damping,
                D::HUNT_CROSSLEY_DAMPING,
            );
            // A flag in the model, a 1/0 factor on the restraint force in the equations.
            let mut enabled = f64::from(u8::from(hr.enabled));
            visit.flag("head_restraint.enabled".into(), &mut enabled);
            hr.enabled = enabled != 0.0;
        }
        self.visit_muscle_parameters(&mut visit);
        match &mut self.pulse {
            Pulse::HalfSine { delta_v, duration } => {
                visit.value("pulse.half_sine.delta_v".into(), delta_v, D::SPEED);
                visit.value("pulse.half_sine.duration".into(), duration, D::TIME);
            }
            Pulse::TwoVehicle {
                bullet_mass,
                target_mass,
                bullet_speed,
                bumper_stiffness,
            } => {
                visit.value("pulse.two_vehicle.bullet_mass".into(), bullet_mass, D::MASS);
                visit.value("pulse.two_vehicle.target_mass".into(), target_mass, D::MASS);
                visit.value(
                    "pulse.two_vehicle.bullet_speed".into(),
                    bullet_speed,
                    D::SPEED,
                );
                visit.value(
                    "pulse.two_vehicle.bumper_stiffness".into(),
                    bumper_stiffness,
                    D::STIFFNESS,
                );
            }
            Pulse::Table { points, .. } => {
                for (i, (t, a)) in points.iter_mut().enumerate() {
                    visit.value(format!("pulse.table.points.{i}.time"), t, D::TIME);
                    visit.value(
                        format!("pulse.table.points.{i}.acceleration"),
                        a,
                        D::ACCELERATION,
                    );
                }
            }
        }
        let s = &mut self.scenario;
        visit.value("scenario.duration".into(), &mut s.duration, D::TIME);
        visit.value(
            "scenario.sample_rate".into(),
            &mut s.sample_rate,
            D::FREQUENCY,
        );
        visit.value("scenario.awareness".into(), &mut s.awareness, D::NONE);
    }

    /// The muscles' parameters: `muscles.<name>.<property>` under OpenSim's names, the path's
    /// points (`muscles.<name>.origin.x`, `.via.0.along`), the excitation's numbers
    /// (`muscles.<name>.excitation.table.2.value`, `muscle_groups.<group>.excitation.feedback.gain`)
    /// and the flag `muscles.active`; none for a model without muscles.
    fn visit_muscle_parameters(&mut self, visit: &mut Visitor<'_>) {
        use Dimension as D;
        if self.muscles.is_empty() {
            return;
        }
        for muscle in &mut self.muscles {
            let at = |field: &str| format!("muscles.{}.{field}", muscle.name);
            let mut points: Vec<(String, &mut MusclePoint)> =
                vec![("origin".into(), &mut muscle.origin)];
            for (i, via) in muscle.via.iter_mut().enumerate() {
                points.push((format!("via.{i}"), via));
            }
            points.push(("insertion".into(), &mut muscle.insertion));
            for (name, point) in points {
                let (a, b) = match point.frame {
                    PointFrame::Seat => ("x", "y"),
                    PointFrame::Link(_) | PointFrame::Body(_) => ("along", "normal"),
                };
                visit.value(at(&format!("{name}.{a}")), &mut point.a, D::LENGTH);
                visit.value(at(&format!("{name}.{b}")), &mut point.b, D::LENGTH);
            }
            let p = &mut muscle.properties;
            visit.value(
                at("max_isometric_force"),
                &mut p.max_isometric_force,
                D::FORCE,
            );
            visit.value(
                at("optimal_fiber_length"),
                &mut p.optimal_fiber_length,
                D::LENGTH,
            );
            visit.value(
                at("tendon_slack_length"),
                &mut p.tendon_slack_length,
                D::LENGTH,
            );
            visit.value(
                at("pennation_angle_at_optimal"),
                &mut p.pennation_angle_at_optimal,
                D::ANGLE,
            );
            visit.value(
                at("max_contraction_velocity"),
                &mut p.max_contraction_velocity,
                D::FREQUENCY,
            );
            visit.value(
                at("passive_fiber_strain_at_one_norm_force"),
                &mut p.passive_fiber_strain_at_one_norm_force,
                D::NONE,
            );
            visit.value(
                at("active_force_width_scale"),
                &mut p.active_force_width_scale,
                D::NONE,
            );
            visit.value(at("fiber_damping"), &mut p.fiber_damping, D::NONE);
            visit.value(at("default_activation"), &mut p.default_activation, D::NONE);
            visit.value(
                at("activation_time_constant"),
                &mut p.activation_time_constant,
                D::TIME,
            );
            visit.value(
                at("deactivation_time_constant"),
                &mut p.deactivation_time_constant,
                D::TIME,
            );
            visit.value(
                at("activation_dynamics_smoothing"),
                &mut p.activation_dynamics_smoothing,
                D::NONE,
            );
            if let MuscleExcitation::Own(excitation) = &mut muscle.excitation {
                visit_excitation(visit, &at("excitation"), excitation);
            }
        }
        for group in &mut self.muscle_groups {
            let at = format!("muscle_groups.{}.excitation", group.name);
            visit_excitation(visit, &at, &mut group.excitation);
        }
        // A flag in the model, a 1/0 factor on every excitation and initial activation.
        let mut active = f64::from(u8::from(self.scenario.muscles_active));
        visit.flag("muscles.active".into(), &mut active);
        self.scenario.muscles_active = active != 0.0;
    }
}
