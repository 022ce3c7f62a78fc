//! A model's structure, the part of it the generated code bakes in, and its fingerprint.
//!
//! The generated code of a model depends on its structure and takes its values at run time:
//! - **Structure**, here: the model's name; every link's name, in chain order; every pivot's
//!   name, its spring law (bilinear, stiffening past a range of motion, or a table, linear
//!   or smooth, and its number of points: the code has one segment per pair), whether it has
//!   a damping factor and its number of points, and whether its neutral rotation is given or
//!   the initial one; every
//!   body's name and the link it sits on, in order; whether there is a head restraint and the
//!   body that touches it; the posture (equilibrium or none); every muscle's name, what each
//!   point of its path is fixed on (the seat, a link or a body, by index) and what drives it
//!   (a constant, a table and its number of points, feedback and the channel it reads, or a
//!   group by index); every muscle group's name and excitation, the same way; and the
//!   parameter paths of the generated `Params`, in order, which the rest implies.
//! - **Values**: every numeric value of the model (`Model::parameters`: what `Params` holds and
//!   `--set` changes, the head restraint's `enabled` flag and the flag `muscles.active`, the
//!   scenario's muscle state, among them).
//! - **Neither**: what the runtime uses itself and the equations do not read (the pulse, of
//!   whatever kind, the scenario's duration, sample rate and T1 motion, which picks the
//!   equations driven at T1, compiled for every model whose anatomy has the lower-neck pivot)
//!   and the description.
//!
//! [`structure`] destructures every type of the model without `..`, so a field added to the
//! model does not compile here until it is sorted into one of the three.
//! The fingerprint is the 64-bit FNV-1a hash of that text: the same on every machine and
//! from one build to the next.

use crate::derive::is_runtime_only;
use std::fmt::Write as _;
use whiplash_spec::Parameter;
use whiplash_spec::model::{
    Body, Excitation, Feedback, FeedbackChannel, HeadRestraint, Link, Model, Muscle,
    MuscleExcitation, MuscleGroup, MusclePoint, MuscleProperties, Pivot, PointFrame, Posture,
    Scenario, Spring, Stiffening,
};

/// The structure of `model`, every value blanked, as text: one line per element, in the
/// model's order (the module's doc says what is structure).
pub fn structure(model: &Model) -> String {
    structure_with(model, &model.parameters())
}

/// [`structure`], with `model`'s parameters (`Model::parameters`) as the caller has them.
fn structure_with(model: &Model, parameters: &[Parameter]) -> String {
    let Model {
        name,
        description: _,
        gravity: _,
        links,
        pivots,
        bodies,
        head_restraint,
        pulse: _,
        posture,
        muscles,
        muscle_groups,
        scenario,
    } = model;
    let Scenario {
        duration: _,
        sample_rate: _,
        awareness: _,
        t1_motion: _,
        muscles_active: _,
    } = scenario;
    let mut out = format!("model {name:?}\n");
    for link in links {
        let Link {
            name,
            mass: _,
            length: _,
            cg: _,
            inertia: _,
            angle: _,
        } = link;
        let _ = writeln!(out, "link {name:?}");
    }
    for pivot in pivots {
        let Pivot {
            name,
            spring,
            damping: _,
            damping_factor,
            neutral,
        } = pivot;
        let law = match spring {
            Spring::Bilinear {
                flexion: _,
                extension: _,
            } => "bilinear".to_string(),
            Spring::Table { points } => format!("table of {} points", points.len()),
            Spring::SmoothTable { points } => format!("smooth table of {} points", points.len()),
            Spring::RangeOfMotion {
                flexion: _,
                extension: _,
                past_flexion,
                past_extension,
            } => {
                for stiffening in [past_flexion, past_extension] {
                    let Stiffening {
                        limit: _,
                        moment: _,
                        scale: _,
                    } = stiffening;
                }
                "range of motion".to_string()
            }
        };
        let neutral = match neutral {
            Some(_) => "given",
            None => "initial",
        };
        // nothing written without a factor, so the line of a plain damper stays as it was
        let factor = match damping_factor {
            Some(points) => format!(" damping factor of {} points", points.len()),
            None => String::new(),
        };
        let _ = writeln!(out, "pivot {name:?} spring {law} neutral {neutral}{factor}");
    }
    for body in bodies {
        let Body {
            name,
            link,
            mass: _,
            inertia: _,
            offset_along: _,
            offset_normal: _,
            measuring_point: _,
        } = body;
        let _ = writeln!(out, "body {name:?} on link {link}");
    }
    match head_restraint {
        Some(HeadRestraint {
            enabled: _,
            body,
            head_radius: _,
            backset: _,
            stiffness: _,
            damping: _,
        }) => {
            let _ = writeln!(out, "head restraint on body {body}");
        }
        None => out.push_str("no head restraint\n"),
    }
    let posture = match posture {
        Posture::Equilibrium => "equilibrium",
        Posture::None => "none",
    };
    let _ = writeln!(out, "posture {posture}");
    for muscle in muscles {
        let Muscle {
            name,
            origin,
            via,
            insertion,
            properties,
            excitation,
        } = muscle;
        let MuscleProperties {
            max_isometric_force: _,
            optimal_fiber_length: _,
            tendon_slack_length: _,
            pennation_angle_at_optimal: _,
            max_contraction_velocity: _,
            passive_fiber_strain_at_one_norm_force: _,
            active_force_width_scale: _,
            fiber_damping: _,
            default_activation: _,
            activation_time_constant: _,
            deactivation_time_constant: _,
            activation_dynamics_smoothing: _,
        } = properties;
        let path: Vec<String> = std::iter::once(origin)
            .chain(via)
            .chain(std::iter::once(insertion))
            .map(point)
            .collect();
        let drive = match excitation {
            MuscleExcitation::Own(e) => drive(e),
            MuscleExcitation::Group(g) => format!("group {g}"),
        };
        let _ = writeln!(
            out,
            "muscle {name:?} path {} excitation {drive}",
            path.join(" ")
        );
    }
    for group in muscle_groups {
        let MuscleGroup { name, excitation } = group;
        let _ = writeln!(
            out,
            "muscle group {name:?} excitation {}",
            drive(excitation)
        );
    }
    for parameter in parameters {
        if !is_runtime_only(&parameter.path) {
            let _ = writeln!(out, "parameter {:?}", parameter.path);
        }
    }
    out
}

/// What a muscle's point is fixed on, its coordinates blanked.
fn point(point: &MusclePoint) -> String {
    let MusclePoint { frame, a: _, b: _ } = point;
    match frame {
        PointFrame::Seat => "seat".to_string(),
        PointFrame::Link(i) => format!("link {i}"),
        PointFrame::Body(i) => format!("body {i}"),
    }
}

/// The kind of an excitation, its values blanked.
fn drive(excitation: &Excitation) -> String {
    match excitation {
        Excitation::Constant(_) => "constant".to_string(),
        Excitation::Table(points) => format!("table of {} points", points.len()),
        Excitation::Feedback(Feedback {
            channel,
            target: _,
            gain: _,
            rate_gain: _,
            baseline: _,
            delay: _,
        }) => match channel {
            FeedbackChannel::HeadRotation => "feedback on head rotation".to_string(),
            FeedbackChannel::Pivot(j) => format!("feedback on pivot {j}"),
        },
    }
}

/// The fingerprint of `model`'s structure: two models with the same fingerprint have the same
/// generated code but for `Params`' default values.
pub fn fingerprint(model: &Model) -> u64 {
    fingerprint_with(model, &model.parameters())
}

/// [`fingerprint`], with `model`'s parameters (`Model::parameters`) as the caller has them:
/// the runtime needs them for the compiled equations' values too, once per run of a sweep.
pub fn fingerprint_with(model: &Model, parameters: &[Parameter]) -> u64 {
    fnv1a(structure_with(model, parameters).as_bytes())
}

/// The 64-bit FNV-1a hash of `bytes`.
fn fnv1a(bytes: &[u8]) -> u64 {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes
        .iter()
        .fold(OFFSET, |hash, &b| (hash ^ u64::from(b)).wrapping_mul(PRIME))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_model() -> Model {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../model-spec/models/four-segment.yaml");
        whiplash_spec::load(&path).unwrap()
    }

    #[test]
    fn fnv1a_is_the_published_hash() {
        // the reference vectors of the FNV specification (draft-eastlake-fnv)
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn values_and_the_runtimes_inputs_leave_the_fingerprint() {
        let model = default_model();
        let mut changed = model.clone();
        for p in model.parameters() {
            let value = if p.flag {
                1.0 - p.value
            } else {
                p.value * 1.25 + 0.01
            };
            changed.set_parameter(&p.path, value).unwrap();
        }
        changed.pulse = whiplash_spec::model::Pulse::Table {
            points: vec![(0.0, 0.0), (0.1, 50.0)],
            csv: None,
        };
        changed.description = Some("another".into());
        assert_eq!(fingerprint(&changed), fingerprint(&model));
    }

    #[test]
    fn each_structural_detail_moves_the_fingerprint() {
        let model = default_model();
        type Edit = (&'static str, fn(&mut Model));
        let edits: [Edit; 11] = [
            ("a link's name", |m| m.links[1].name = "other".into()),
            ("a spring law", |m| {
                m.pivots[0].spring = Spring::Table {
                    points: vec![(-1.0, -10.0), (0.0, 0.0), (1.0, 10.0)],
                }
            }),
            ("a smooth table", |m| {
                m.pivots[0].spring = Spring::SmoothTable {
                    points: vec![(-1.0, -10.0), (0.0, 0.0), (1.0, 10.0)],
                }
            }),
            ("a range of motion", |m| {
                let past = Stiffening {
                    limit: 0.3,
                    moment: 1.0,
                    scale: 0.1,
                };
                m.pivots[0].spring = Spring::RangeOfMotion {
                    flexion: 10.0,
                    extension: 20.0,
                    past_flexion: past.clone(),
                    past_extension: past,
                }
            }),
            ("a damping factor", |m| {
                m.pivots[1].damping_factor = Some(vec![(-1.0, 2.0), (0.0, 1.0), (1.0, 2.0)])
            }),
            ("a neutral given", |m| m.pivots[2].neutral = Some(0.0)),
            ("a body's link", |m| m.bodies[0].link = 2),
            ("a body's name", |m| m.bodies[0].name = "skull".into()),
            ("the head restraint", |m| m.head_restraint = None),
            ("the posture", |m| m.posture = Posture::None),
            ("the name", |m| m.name = "four-segment-copy".into()),
        ];
        let mut seen = vec![fingerprint(&model)];
        for (what, edit) in edits {
            let mut changed = model.clone();
            edit(&mut changed);
            let f = fingerprint(&changed);
            assert!(!seen.contains(&f), "{what}: the fingerprint stayed");
            seen.push(f);
        }
        // a table's number of points is structure, its values are not: a linear or a smooth
        // spring table's, and a damping factor's
        type Tabulate = fn(&mut Model, Vec<(f64, f64)>);
        let tables: [Tabulate; 3] = [
            |m, points| m.pivots[0].spring = Spring::Table { points },
            |m, points| m.pivots[0].spring = Spring::SmoothTable { points },
            |m, points| m.pivots[0].damping_factor = Some(points),
        ];
        for tabulate in tables {
            let table = |points: &[(f64, f64)]| {
                let mut m = model.clone();
                tabulate(&mut m, points.to_vec());
                fingerprint(&m)
            };
            let three = table(&[(-1.0, -10.0), (0.0, 0.0), (1.0, 10.0)]);
            assert_eq!(three, table(&[(-2.0, -5.0), (0.0, 0.0), (3.0, 12.0)]));
            assert_ne!(
                three,
                table(&[(-1.0, -10.0), (0.0, 0.0), (0.5, 4.0), (1.0, 10.0)])
            );
        }
    }

    fn muscle_pendulum() -> Model {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../model-spec/models/muscle-pendulum.yaml");
        whiplash_spec::load(&path).unwrap()
    }

    #[test]
    fn a_muscles_values_leave_the_fingerprint_and_its_structure_moves_it() {
        let model = muscle_pendulum();
        let mut changed = model.clone();
        for p in model.parameters() {
            let value = if p.flag {
                1.0 - p.value
            } else {
                p.value * 1.25 + 0.01
            };
            changed.set_parameter(&p.path, value).unwrap();
        }
        assert_eq!(fingerprint(&changed), fingerprint(&model));
        type Edit = (&'static str, fn(&mut Model));
        let edits: [Edit; 5] = [
            ("a muscle's name", |m| m.muscles[0].name = "flexor".into()),
            ("what a point is on", |m| {
                m.muscles[0].origin.frame = PointFrame::Link(0)
            }),
            ("a via point", |m| {
                let via = m.muscles[0].insertion.clone();
                m.muscles[0].via.push(via)
            }),
            ("a table's length", |m| {
                m.muscles[0].excitation = MuscleExcitation::Own(Excitation::Table(vec![
                    (0.0, 0.1),
                    (0.1, 0.2),
                    (0.2, 0.3),
                ]))
            }),
            ("the excitation's kind", |m| {
                m.muscles[0].excitation = MuscleExcitation::Own(Excitation::Constant(0.1))
            }),
        ];
        let mut seen = vec![fingerprint(&model)];
        for (what, edit) in edits {
            let mut changed = model.clone();
            edit(&mut changed);
            let f = fingerprint(&changed);
            assert!(!seen.contains(&f), "{what}: the fingerprint stayed");
            seen.push(f);
        }
    }
}
