//! From a [`Model`] back to YAML, in SI numbers: `parse(write(m)) == m`.

use crate::model::{self, Model};
use crate::raw::{self, Quantity};

fn q(value: f64) -> Quantity {
    Quantity::Number(value)
}

fn pairs(points: &[(f64, f64)]) -> Vec<(Quantity, Quantity)> {
    points.iter().map(|&(x, y)| (q(x), q(y))).collect()
}

/// A spring law as the document writes it.
fn spring(spring: &model::Spring) -> raw::Spring {
    let none = raw::Spring {
        flexion: None,
        extension: None,
        table: None,
        smooth_table: None,
        range_of_motion: None,
    };
    let stiffening = |s: &model::Stiffening| raw::Stiffening {
        limit: q(s.limit),
        moment: q(s.moment),
        scale: q(s.scale),
    };
    match spring {
        model::Spring::Bilinear { flexion, extension } => raw::Spring {
            flexion: Some(q(*flexion)),
            extension: Some(q(*extension)),
            ..none
        },
        model::Spring::Table { points } => raw::Spring {
            table: Some(pairs(points)),
            ..none
        },
        model::Spring::SmoothTable { points } => raw::Spring {
            smooth_table: Some(pairs(points)),
            ..none
        },
        model::Spring::RangeOfMotion {
            flexion,
            extension,
            past_flexion,
            past_extension,
        } => raw::Spring {
            flexion: Some(q(*flexion)),
            extension: Some(q(*extension)),
            range_of_motion: Some(raw::RangeOfMotion {
                flexion: stiffening(past_flexion),
                extension: stiffening(past_extension),
            }),
            ..none
        },
    }
}

/// A T1 motion written inline, in SI, so the document stands alone: the units say each
/// column's kind, and `source` and the column names keep what it was read from.
fn t1_motion(motion: &model::T1Motion) -> raw::T1Motion {
    let (x_unit, x) = signal(&motion.x);
    let (z_unit, z) = signal(&motion.z);
    let [x_name, z_name, rot_name] = motion.columns.clone();
    raw::T1Motion {
        file: None,
        x: Some(x_name),
        z: Some(z_name),
        rot: Some(rot_name),
        axes: Some(match motion.axes {
            model::T1Axes::Ground => raw::T1Axes::Ground,
            model::T1Axes::T1 => raw::T1Axes::T1,
        }),
        units: Some(["s", x_unit, z_unit, "rad"].map(String::from).to_vec()),
        points: Some(
            (0..motion.t.len())
                .map(|k| vec![motion.t[k], x[k], z[k], motion.rot[k]])
                .collect(),
        ),
        source: Some(motion.source.clone()),
    }
}

/// A muscle's point as written: `on` its link, body or the seat, with its two coordinates.
fn muscle_point(model: &Model, point: &model::MusclePoint) -> raw::MusclePoint {
    let (a, b) = (Some(q(point.a)), Some(q(point.b)));
    let on = |on: String| raw::MusclePoint {
        on,
        along: None,
        normal: None,
        x: None,
        y: None,
    };
    match point.frame {
        model::PointFrame::Seat => raw::MusclePoint {
            x: a,
            y: b,
            ..on("seat".to_string())
        },
        model::PointFrame::Link(i) => raw::MusclePoint {
            along: a,
            normal: b,
            ..on(model.links[i].name.clone())
        },
        model::PointFrame::Body(i) => raw::MusclePoint {
            along: a,
            normal: b,
            ..on(model.bodies[i].name.clone())
        },
    }
}

/// An excitation as written, in SI.
fn excitation(model: &Model, excitation: &model::Excitation) -> raw::Excitation {
    let none = raw::Excitation {
        constant: None,
        table: None,
        feedback: None,
    };
    match excitation {
        model::Excitation::Constant(c) => raw::Excitation {
            constant: Some(q(*c)),
            ..none
        },
        model::Excitation::Table(points) => raw::Excitation {
            table: Some(pairs(points)),
            ..none
        },
        model::Excitation::Feedback(f) => raw::Excitation {
            feedback: Some(raw::Feedback {
                channel: match f.channel {
                    model::FeedbackChannel::HeadRotation => "head_rotation".to_string(),
                    model::FeedbackChannel::Pivot(j) => format!("phi_{}", model.pivots[j].name),
                },
                target: Some(q(f.target)),
                gain: q(f.gain),
                rate_gain: Some(q(f.rate_gain)),
                baseline: Some(q(f.baseline)),
                delay: q(f.delay),
            }),
            ..none
        },
    }
}

/// A muscle as written, every property given.
fn muscle(model: &Model, m: &model::Muscle) -> raw::Muscle {
    let p = &m.properties;
    let (own, group) = match &m.excitation {
        model::MuscleExcitation::Own(e) => (Some(excitation(model, e)), None),
        model::MuscleExcitation::Group(g) => (None, Some(model.muscle_groups[*g].name.clone())),
    };
    raw::Muscle {
        name: m.name.clone(),
        origin: muscle_point(model, &m.origin),
        via: m.via.iter().map(|v| muscle_point(model, v)).collect(),
        insertion: muscle_point(model, &m.insertion),
        max_isometric_force: Some(q(p.max_isometric_force)),
        optimal_fiber_length: Some(q(p.optimal_fiber_length)),
        tendon_slack_length: Some(q(p.tendon_slack_length)),
        pennation_angle_at_optimal: Some(q(p.pennation_angle_at_optimal)),
        max_contraction_velocity: Some(q(p.max_contraction_velocity)),
        passive_fiber_strain_at_one_norm_force: Some(q(p.passive_fiber_strain_at_one_norm_force)),
        active_force_width_scale: Some(q(p.active_force_width_scale)),
        fiber_damping: Some(q(p.fiber_damping)),
        default_activation: Some(q(p.default_activation)),
        activation_time_constant: Some(q(p.activation_time_constant)),
        deactivation_time_constant: Some(q(p.deactivation_time_constant)),
        activation_dynamics_smoothing: Some(q(p.activation_dynamics_smoothing)),
        excitation: own,
        group,
    }
}

/// A translational signal's SI unit and samples.
fn signal(signal: &model::T1Signal) -> (&'static str, &[f64]) {
    match signal {
        model::T1Signal::Displacement(values) => ("m", values),
        model::T1Signal::Acceleration(values) => ("m/s^2", values),
    }
}

impl Model {
    /// The model as a YAML document (the chain in order, every value in plain SI).
    pub fn to_yaml(&self) -> String {
        serde_norway::to_string(&self.to_raw()).expect("a model always serializes")
    }

    /// Check the model's values again (after parameters were set at run time), by the same
    /// rules as a file: each problem as `path: message`.
    pub fn check(&self) -> Result<(), Vec<String>> {
        // the document itself, not its YAML text: the rules are the same, the places unused
        let places = crate::source_map::SourceMap::new("");
        match crate::check::check_document(
            &self.to_raw(),
            &self.name,
            &self.name,
            &places,
            None,
            None,
        ) {
            Ok(_) => Ok(()),
            Err(error) => Err(error
                .diagnostics()
                .iter()
                .map(|d| format!("{}: {}", d.path, d.message))
                .collect()),
        }
    }

    /// The model as the serde document it would be parsed from.
    pub fn to_raw(&self) -> raw::ModelFile {
        let link_name = |i: usize| self.links[i].name.clone();
        raw::ModelFile {
            description: self.description.clone(),
            gravity: Some(q(self.gravity)),
            links: self
                .links
                .iter()
                .map(|l| raw::Link {
                    name: l.name.clone(),
                    mass: q(l.mass),
                    length: q(l.length),
                    cg: Some(q(l.cg)),
                    inertia: q(l.inertia),
                    angle: q(l.angle),
                })
                .collect(),
            pivots: self
                .pivots
                .iter()
                .enumerate()
                .map(|(j, p)| raw::Pivot {
                    name: p.name.clone(),
                    below: if j == 0 {
                        "seat".to_string()
                    } else {
                        link_name(j - 1)
                    },
                    above: link_name(j),
                    spring: spring(&p.spring),
                    damping: Some(q(p.damping)),
                    damping_factor: p.damping_factor.as_deref().map(pairs),
                    neutral: p.neutral.map(q),
                })
                .collect(),
            bodies: self
                .bodies
                .iter()
                .map(|b| raw::Body {
                    name: b.name.clone(),
                    link: link_name(b.link),
                    mass: q(b.mass),
                    inertia: q(b.inertia),
                    offset_along: Some(q(b.offset_along)),
                    offset_normal: Some(q(b.offset_normal)),
                    // The CG, the default, is left unwritten.
                    measuring_point: (b.measuring_point != (0.0, 0.0)).then(|| {
                        raw::MeasuringPoint {
                            x: Some(q(b.measuring_point.0)),
                            z: Some(q(b.measuring_point.1)),
                        }
                    }),
                })
                .collect(),
            head_restraint: self.head_restraint.as_ref().map(|hr| raw::HeadRestraint {
                enabled: Some(hr.enabled),
                body: self.bodies[hr.body].name.clone(),
                head_radius: q(hr.head_radius),
                backset: q(hr.backset),
                stiffness: q(hr.stiffness),
                damping: q(hr.damping),
            }),
            pulse: match &self.pulse {
                model::Pulse::HalfSine { delta_v, duration } => raw::Pulse::HalfSine {
                    delta_v: q(*delta_v),
                    duration: q(*duration),
                },
                model::Pulse::TwoVehicle {
                    bullet_mass,
                    target_mass,
                    bullet_speed,
                    bumper_stiffness,
                } => raw::Pulse::TwoVehicle {
                    bullet_mass: q(*bullet_mass),
                    target_mass: q(*target_mass),
                    bullet_speed: q(*bullet_speed),
                    bumper_stiffness: q(*bumper_stiffness),
                },
                // Written inline so the document stands alone.
                model::Pulse::Table { points, .. } => raw::Pulse::Table {
                    points: Some(pairs(points)),
                    csv: None,
                },
            },
            muscles: self.muscles.iter().map(|m| muscle(self, m)).collect(),
            muscle_groups: self
                .muscle_groups
                .iter()
                .map(|g| raw::MuscleGroup {
                    name: g.name.clone(),
                    excitation: excitation(self, &g.excitation),
                })
                .collect(),
            posture: Some(match self.posture {
                model::Posture::Equilibrium => raw::Posture::Equilibrium,
                model::Posture::None => raw::Posture::None,
            }),
            scenario: Some(raw::Scenario {
                duration: Some(q(self.scenario.duration)),
                sample_rate: Some(q(self.scenario.sample_rate)),
                awareness: Some(q(self.scenario.awareness)),
                t1_motion: self.scenario.t1_motion.as_ref().map(t1_motion),
                // Only a model with muscles says, as only it may.
                muscles: (!self.muscles.is_empty()).then_some(if self.scenario.muscles_active {
                    raw::MuscleState::Active
                } else {
                    raw::MuscleState::Passive
                }),
            }),
        }
    }
}
