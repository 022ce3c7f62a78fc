//! Tests of the YAML language (`whiplash-spec`): the reference model's every number, round
//! trips, the five-segment split, the parameter paths, the corpus of bad files and the
//! schema reference's example.
//!
//! The expected numbers are typed here from the seed paper's Tables 1-3 and the conventions
//! of docs/outputs.md, independently of the YAML.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use whiplash_spec::model::{Posture, Pulse, Spring, Stiffening};
use whiplash_spec::{Model, ParameterError};

fn spec_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../model-spec")
}

fn model_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(spec_dir().join("models"))
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "yaml"))
        .collect();
    files.sort();
    assert!(files.len() >= 2, "the models directory holds {files:?}");
    files
}

fn load(name: &str) -> Model {
    let path = spec_dir().join("models").join(format!("{name}.yaml"));
    whiplash_spec::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// Distance in units in the last place between two finite doubles of the same sign.
fn ulps(a: f64, b: f64) -> u64 {
    (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
}

fn assert_relative(actual: f64, expected: f64, tolerance: f64, what: &str) {
    let error = (actual - expected).abs() / expected.abs();
    assert!(
        error <= tolerance,
        "{what}: {actual} vs {expected} (relative error {error:e})"
    );
}

/// The four-segment model is the seed paper's (Tables 1-3, with the default scenario), value
/// by value.
#[test]
fn four_segment_is_the_model_card() {
    let model = load("four-segment");
    assert_eq!(model.name, "four-segment");

    // Section 2: links from the seat up, with mass, length, inertia and initial angle.
    let links: [(&str, f64, f64, f64, f64); 4] = [
        ("thoracic", 8.14, 0.1000, 6.78e-3, 20.0),
        ("lower_cervical", 0.456, 0.0375, 5.34e-5, 16.0),
        ("upper_cervical", 1.02, 0.0951, 7.69e-4, 3.0),
        ("oc_head", 0.0, 0.0503, 0.0, 33.0),
    ];
    assert_eq!(model.links.len(), links.len());
    for (link, (name, mass, length, inertia, angle)) in model.links.iter().zip(links) {
        assert_eq!(link.name, name);
        assert_eq!(link.mass, mass, "{name} mass");
        assert_eq!(link.length, length, "{name} length");
        assert_eq!(link.inertia, inertia, "{name} inertia");
        assert_eq!(link.angle, angle.to_radians(), "{name} angle");
        // Uniform rods: the CG at mid-length (the default).
        assert_eq!(link.cg, length / 2.0, "{name} cg");
    }

    // The head: 5.5 kg, 0.035 kg·m², its CG at the end of oc_head.
    assert_eq!(model.bodies.len(), 1);
    let head = &model.bodies[0];
    assert_eq!(head.name, "head");
    assert_eq!(model.links[head.link].name, "oc_head");
    assert_eq!(head.mass, 5.5);
    assert_eq!(head.inertia, 0.035);
    assert_eq!(head.offset_along, 0.0);
    assert_eq!(head.offset_normal, 0.0);

    // φ(0) = (20°, −4°, −13°, 30°).
    let phi = model.initial_rotations();
    let expected = [20.0, -4.0, -13.0, 30.0];
    assert_eq!(phi.len(), expected.len());
    for (j, (phi, deg)) in phi.iter().zip(expected).enumerate() {
        let deg: f64 = deg;
        assert!(
            (phi - deg.to_radians()).abs() <= 1e-12,
            "phi_{j}(0) = {phi} rad, expected {deg} deg"
        );
    }

    // Section 3: pivots from the seat up, springs relaxed at the initial rotation.
    let pivots: [(&str, f64, f64, f64); 4] = [
        ("t4_t5", 100.0, 140.0, 2.5),
        ("c7_t1", 20.0, 50.0, 0.8),
        ("c5_c6", 20.0, 50.0, 0.8),
        ("oc", 40.0, 80.0, 2.0),
    ];
    assert_eq!(model.pivots.len(), pivots.len());
    for (pivot, (name, flexion, extension, damping)) in model.pivots.iter().zip(pivots) {
        assert_eq!(pivot.name, name);
        assert_eq!(
            pivot.spring,
            Spring::Bilinear { flexion, extension },
            "{name} spring"
        );
        assert_eq!(pivot.damping, damping, "{name} damping");
        assert_eq!(pivot.neutral, None, "{name} neutral");
    }
    assert_eq!(model.neutral_rotations(), model.initial_rotations());
    assert_eq!(model.posture, Posture::Equilibrium);

    // Section 4: the head restraint.
    let hr = model.head_restraint.as_ref().expect("a head restraint");
    assert!(hr.enabled);
    assert_eq!(model.bodies[hr.body].name, "head");
    assert_eq!(hr.head_radius, 0.10);
    assert_eq!(hr.backset, 0.08);
    assert_eq!(hr.stiffness, 20_000.0);
    assert_eq!(hr.damping, 5_000.0);

    // Section 5: the half-sine pulse, Δv = 20 km/h exactly as 20/3.6 m/s, T = 100 ms.
    let Pulse::HalfSine { delta_v, duration } = model.pulse else {
        panic!("expected a half-sine pulse, got {:?}", model.pulse);
    };
    assert!(
        ulps(delta_v, 20.0 / 3.6) <= 1,
        "delta_v = {delta_v}, expected {}",
        20.0 / 3.6
    );
    assert_eq!(duration, 0.1);

    // Sections 1 and 6: gravity and the default scenario.
    assert_eq!(model.gravity, 9.81);
    assert_eq!(model.scenario.duration, 0.3);
    assert_eq!(model.scenario.sample_rate, 10_000.0);
    assert_eq!(model.scenario.awareness, 1.0);
}

/// Every compiled-in model survives `parse(to_yaml(m)) == m`, and writing is a fixed point.
#[test]
fn models_round_trip() {
    for path in model_files() {
        let model = whiplash_spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        let first = model.to_yaml();
        let again = whiplash_spec::parse(&first, &file)
            .unwrap_or_else(|e| panic!("{file} as written does not parse:\n{e}\n{first}"));
        assert_eq!(again, model, "{file}: the model changed in a round trip");
        let second = again.to_yaml();
        assert_eq!(first, second, "{file}: the YAML changed in a second round");
    }
}

/// The five-segment model's two upper halves, locked together, are the four-segment
/// model's upper cervical link: same mass, CG and inertia (parallel axis theorem).
#[test]
fn five_segment_halves_make_the_upper_cervical_link() {
    let four = load("four-segment");
    let five = load("five-segment");
    let names: Vec<&str> = five.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "thoracic",
            "lower_cervical",
            "mid_cervical",
            "upper_cervical",
            "oc_head"
        ]
    );
    let original = &four.links[2];
    assert_eq!(original.name, "upper_cervical");
    let (lower, upper) = (&five.links[2], &five.links[3]);
    // Collinear at the start, so positions along the link add up.
    assert_eq!(lower.angle, original.angle);
    assert_eq!(upper.angle, original.angle);

    let mass = lower.mass + upper.mass;
    let lower_cg = lower.cg;
    let upper_cg = lower.length + upper.cg;
    let cg = (lower.mass * lower_cg + upper.mass * upper_cg) / mass;
    let inertia = lower.inertia
        + lower.mass * (lower_cg - cg).powi(2)
        + upper.inertia
        + upper.mass * (upper_cg - cg).powi(2);
    assert_relative(mass, original.mass, 1e-12, "mass");
    assert_relative(
        lower.length + upper.length,
        original.length,
        1e-12,
        "length",
    );
    assert_relative(cg, original.cg, 1e-12, "cg");
    assert_relative(inertia, original.inertia, 1e-12, "inertia");

    // Everything else is the four-segment model's.
    assert_eq!(five.links[..2], four.links[..2]);
    assert_eq!(five.links[4], four.links[3]);
    assert_eq!(five.bodies[0].mass, four.bodies[0].mass);
    assert_eq!(five.links[five.bodies[0].link].name, "oc_head");
    assert_eq!(five.head_restraint.as_ref().unwrap().backset, 0.08);
    assert_eq!(five.pulse, four.pulse);
    assert_eq!(five.scenario, four.scenario);
}

/// Parameter paths are unique, each can be set and read back, and others are refused.
#[test]
fn parameters_can_be_set() {
    for path in model_files() {
        let model = whiplash_spec::load(&path).unwrap();
        let parameters = model.parameters();
        let paths: BTreeSet<&str> = parameters.iter().map(|p| p.path.as_str()).collect();
        assert_eq!(
            paths.len(),
            parameters.len(),
            "{}: duplicate parameter paths",
            model.name
        );
        for parameter in &parameters {
            assert!(parameter.value.is_finite(), "{}", parameter.path);
            assert_eq!(
                model.parameter_dimension(&parameter.path),
                Some(parameter.dimension)
            );
            let mut changed = model.clone();
            let value = if parameter.flag {
                1.0 - parameter.value
            } else {
                parameter.value * 1.5 + 0.25
            };
            changed.set_parameter(&parameter.path, value).unwrap();
            for (before, after) in parameters.iter().zip(changed.parameters()) {
                assert_eq!(before.path, after.path);
                if before.path == parameter.path {
                    assert_eq!(after.value, value, "{} was not set", before.path);
                } else {
                    assert_eq!(
                        after.value, before.value,
                        "setting {} changed {}",
                        parameter.path, before.path
                    );
                }
            }
        }
        let mut model = model;
        assert_eq!(
            model.set_parameter("links.nope.mass", 1.0),
            Err(ParameterError::Unknown {
                path: "links.nope.mass".to_string(),
                model: model.name.clone(),
            })
        );
        assert!(matches!(
            model.set_parameter("links.thoracic.mass", f64::NAN),
            Err(ParameterError::NotFinite { .. })
        ));
        // each model's flags: the head restraint's and the muscles', where it has them
        let unknown = |model: &Model, path: &str| ParameterError::Unknown {
            path: path.to_string(),
            model: model.name.clone(),
        };
        match model.head_restraint {
            Some(_) => {
                model.set_parameter("head_restraint.enabled", 0.0).unwrap();
                assert!(!model.head_restraint.as_ref().unwrap().enabled);
                assert!(matches!(
                    model.set_parameter("head_restraint.enabled", 0.5),
                    Err(ParameterError::NotAFlag { .. })
                ));
            }
            None => assert_eq!(
                model.clone().set_parameter("head_restraint.enabled", 0.0),
                Err(unknown(&model, "head_restraint.enabled"))
            ),
        }
        match model.muscles.first().map(|m| m.name.clone()) {
            Some(name) => {
                assert!(model.scenario.muscles_active, "{}", model.name);
                model.set_parameter("muscles.active", 0.0).unwrap();
                assert!(!model.scenario.muscles_active);
                assert!(matches!(
                    model.set_parameter("muscles.active", 0.5),
                    Err(ParameterError::NotAFlag { .. })
                ));
                let path = format!("muscles.{name}.max_isometric_force");
                model.set_parameter(&path, 321.0).unwrap();
                assert_eq!(model.muscles[0].properties.max_isometric_force, 321.0);
            }
            None => assert_eq!(
                model.clone().set_parameter("muscles.active", 0.0),
                Err(unknown(&model, "muscles.active"))
            ),
        }
    }

    // The paths of the four-segment model, as `--set` takes them.
    let model = load("four-segment");
    let paths: Vec<String> = model.parameters().into_iter().map(|p| p.path).collect();
    for expected in [
        "gravity",
        "links.thoracic.mass",
        "links.oc_head.angle",
        "pivots.t4_t5.spring.flexion",
        "pivots.oc.spring.extension",
        "pivots.c5_c6.damping",
        "bodies.head.inertia",
        "head_restraint.backset",
        "head_restraint.enabled",
        "pulse.half_sine.delta_v",
        "scenario.awareness",
    ] {
        assert!(
            paths.iter().any(|p| p == expected),
            "no parameter {expected}"
        );
    }
    // The on/off switch is the one flag.
    let flags: Vec<String> = model
        .parameters()
        .into_iter()
        .filter(|p| p.flag)
        .map(|p| p.path)
        .collect();
    assert_eq!(flags, ["head_restraint.enabled"]);
    // gravity, 4 links × 5, 4 pivots × 3, the head × 6 (with its measuring point), the
    // restraint × 5 (with its on/off flag), the pulse × 2, the scenario × 3.
    assert_eq!(paths.len(), 1 + 20 + 12 + 6 + 5 + 2 + 3);
}

fn bad_yaml_settings() -> insta::Settings {
    let mut settings = insta::Settings::clone_current();
    settings.set_omit_expression(true);
    // `/any/where/tests/bad-yaml/x.yaml` (or `C:\…\tests\bad-yaml\x.yaml`) → `bad-yaml/x.yaml`.
    settings.add_filter(
        r"(?:[A-Za-z]:)?[^\s:`]*[\\/]tests[\\/](bad-yaml(?:-multi)?)[\\/]",
        "$1/",
    );
    settings
}

/// Each bad file has one defect and gets one diagnostic, placed and named, snapshotted.
#[test]
fn bad_yaml() {
    bad_yaml_settings().bind(|| {
        insta::glob!("../bad-yaml", "*.yaml", |path| {
            let file = path.file_name().unwrap().to_string_lossy().into_owned();
            let error = match whiplash_spec::load(path) {
                Ok(_) => panic!("{file} was accepted"),
                Err(error) => error,
            };
            let diagnostics = error.diagnostics();
            assert_eq!(diagnostics.len(), 1, "{file}: {error}");
            let diagnostic = &diagnostics[0];
            assert!(
                diagnostic.line > 0 && diagnostic.column > 0,
                "{file}: {error}"
            );
            let whole_document = matches!(file.as_str(), "syntax-error.yaml" | "empty-file.yaml");
            if !whole_document {
                assert!(!diagnostic.path.is_empty(), "{file}: {error}");
                assert!(
                    error
                        .to_string()
                        .contains(&format!(": {}: ", diagnostic.path)),
                    "{file}: {error}"
                );
            }
            assert!(
                diagnostic.message.starts_with(|c: char| !c.is_uppercase())
                    && !diagnostic.message.ends_with('.'),
                "{file}: {error}"
            );
            insta::assert_snapshot!(error.to_string());
        });
    });
}

/// A file with many independent problems gets them all, in source order.
#[test]
fn bad_yaml_multi() {
    bad_yaml_settings().bind(|| {
        insta::glob!("../bad-yaml-multi", "*.yaml", |path| {
            let error = whiplash_spec::load(path).unwrap_err();
            let diagnostics = error.diagnostics();
            assert!(diagnostics.len() >= 5, "{error}");
            let places: Vec<(usize, usize)> =
                diagnostics.iter().map(|d| (d.line, d.column)).collect();
            let mut sorted = places.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(places, sorted, "not in source order: {error}");
            let paths: BTreeSet<&str> = diagnostics.iter().map(|d| d.path.as_str()).collect();
            assert_eq!(paths.len(), diagnostics.len(), "{error}");
            insta::assert_snapshot!(error.to_string());
        });
    });
}

/// The complete example in the schema reference parses.
#[test]
fn readme_example_parses() {
    let readme = std::fs::read_to_string(spec_dir().join("README.md")).unwrap();
    let mut blocks = Vec::new();
    let mut lines = readme.lines();
    while let Some(line) = lines.next() {
        if line.trim() == "```yaml" {
            let block: Vec<&str> = lines.by_ref().take_while(|l| l.trim() != "```").collect();
            blocks.push(block.join("\n"));
        }
    }
    assert_eq!(blocks.len(), 1, "the README has one ```yaml block");
    let model = whiplash_spec::parse(&blocks[0], "example.yaml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(model.name, "example");
    assert!(!model.links.is_empty());
}

/// A pulse from a CSV file: header, comments and blank lines skipped; a bad row named by
/// its line.
#[test]
fn pulse_csv_files_are_read_and_bad_rows_named() {
    let dir = tempfile::tempdir().unwrap();
    let yaml = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("bad-yaml/missing-pulse-csv.yaml"),
    )
    .unwrap()
    .replace("no-such-pulse.csv", "pulse.csv");
    let model_file = dir.path().join("model.yaml");
    std::fs::write(&model_file, &yaml).unwrap();

    let csv = dir.path().join("pulse.csv");
    std::fs::write(
        &csv,
        "time, acceleration\n# sled, m/s^2\n0, 0\n\n0.05,\"80.5\"\n0.1,0\n",
    )
    .unwrap();
    let model = whiplash_spec::load(&model_file).unwrap();
    let Pulse::Table { points, .. } = &model.pulse else {
        panic!("not a table pulse")
    };
    assert_eq!(points, &[(0.0, 0.0), (0.05, 80.5), (0.1, 0.0)]);

    std::fs::write(&csv, "t,a\n# a comment\n0,0\n\n0.05,fast\n").unwrap();
    let error = whiplash_spec::load(&model_file).unwrap_err().to_string();
    assert!(
        error.contains("pulse.csv:5: expected two numbers `time, acceleration`, got `0.05,fast`"),
        "{error}"
    );
}

/// YAML nested past the limit gets one diagnostic naming the file and the limit, whatever the
/// depth: one level past it, or 100 000 levels (which took minutes to parse), on one line or
/// on many. At the limit the file parses on.
#[test]
fn nesting_past_the_limit_is_one_diagnostic() {
    use whiplash_spec::limits::MAX_NESTING;
    let message =
        format!("nested deeper than {MAX_NESTING} levels, the most a model file may nest");
    // the document's mapping is the first level
    let nested = |levels: usize| {
        format!(
            "description: {}{}\n",
            "[".repeat(levels - 1),
            "]".repeat(levels - 1)
        )
    };
    let error = whiplash_spec::parse(&nested(MAX_NESTING + 1), "deep.yaml").unwrap_err();
    assert_eq!(
        error.to_string(),
        format!(
            "deep.yaml:1:{}: description: {message}",
            14 + MAX_NESTING - 1
        )
    );
    let at_limit = whiplash_spec::parse(&nested(MAX_NESTING), "deep.yaml").unwrap_err();
    assert_eq!(
        at_limit.to_string(),
        "deep.yaml:1:14: description: invalid type: sequence, expected a string"
    );
    let deep_lines = format!(
        "description:\n{}{}",
        "  [\n".repeat(100_000),
        "  ]\n".repeat(100_000)
    );
    let deep_mappings = format!("pulse: {}1{}", "{a: ".repeat(100_000), "}".repeat(100_000));
    for text in [nested(100_000), deep_lines, deep_mappings] {
        let error = whiplash_spec::parse(&text, "deep.yaml").unwrap_err();
        let diagnostics = error.diagnostics();
        assert_eq!(diagnostics.len(), 1, "{error}");
        assert_eq!(diagnostics[0].message, message);
        assert!(error.to_string().starts_with("deep.yaml:"), "{error}");
    }
}

/// A model file is read no further than its limit: a file larger than it is refused, named
/// with the limit, instead of being read until memory runs out; a device that never ends is
/// refused unread, as it is no regular file.
#[cfg(target_os = "linux")]
#[test]
fn a_model_file_past_the_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let large = dir.path().join("large.yaml");
    // sparse: its zeros take no disk
    std::fs::File::create(&large)
        .unwrap()
        .set_len((64 << 20) + 1)
        .unwrap();
    let error = whiplash_spec::load(&large).unwrap_err();
    assert_eq!(
        error.to_string(),
        format!(
            "{} holds more than 64 MiB, the most a model file may hold",
            large.display()
        )
    );
    assert!(error.diagnostics().is_empty());
    let error = whiplash_spec::load(Path::new("/dev/zero")).unwrap_err();
    assert_eq!(error.to_string(), "cannot read /dev/zero");
    assert_eq!(
        std::error::Error::source(&error).unwrap().to_string(),
        "a device, not a regular file"
    );
}

/// A head's measuring point is read in the head's axes, round-trips through the writer, and
/// one that is not a length is refused at its field.
#[test]
fn a_measuring_point_reads_round_trips_and_is_checked() {
    let text = std::fs::read_to_string(spec_dir().join("models/four-segment.yaml")).unwrap();
    let point = "    inertia: 0.035 kg*m^2\n    measuring_point: { x: 1 cm, z: -2 cm }\n";
    let with_point = text.replacen("    inertia: 0.035 kg*m^2\n", point, 1);
    assert_ne!(with_point, text, "the head's inertia line moved");
    let model = whiplash_spec::parse(&with_point, "point.yaml").unwrap();
    let head = &model.bodies[model.head().unwrap()];
    assert_eq!(head.measuring_point, (0.01, -0.02));
    let again = whiplash_spec::parse(&model.to_yaml(), "point.yaml").unwrap();
    assert_eq!(again, model);
    // The CG, the default, is not written.
    let plain = load("four-segment");
    assert_eq!(plain.bodies[0].measuring_point, (0.0, 0.0));
    assert!(!plain.to_yaml().contains("measuring_point"));
    let bad = text.replacen(
        "    inertia: 0.035 kg*m^2\n",
        "    inertia: 0.035 kg*m^2\n    measuring_point: { x: 2 kg }\n",
        1,
    );
    let message = whiplash_spec::parse(&bad, "point.yaml")
        .unwrap_err()
        .to_string();
    assert!(message.contains("bodies[0].measuring_point.x"), "{message}");
}

/// `tests/models/joint-laws.yaml`: one pivot of each joint law.
fn joint_laws() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/joint-laws.yaml");
    whiplash_spec::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The joint laws read as written (in SI), list their points as parameters, round-trip
/// through the written YAML, and a value set at run time that breaks a law's rule is refused
/// by `Model::check`, naming the field.
#[test]
fn joint_laws_read_round_trip_and_are_checked_again_when_set() {
    let model = joint_laws();
    let deg = |d: f64| d.to_radians();
    let lower = &model.pivots[1];
    assert_eq!(
        lower.spring,
        Spring::SmoothTable {
            points: vec![
                (deg(-40.0), -30.0),
                (deg(-15.0), -1.0),
                (0.0, 0.0),
                (deg(10.0), 0.5),
                (deg(35.0), 20.0),
            ]
        }
    );
    assert_eq!(lower.damping, 0.8);
    assert_eq!(
        lower.damping_factor,
        Some(vec![
            (deg(-40.0), 4.0),
            (0.0, 1.0),
            (deg(20.0), 1.2),
            (deg(35.0), 3.0)
        ])
    );
    assert_eq!(model.pivots[0].damping_factor, None);
    assert_eq!(
        model.pivots[2].spring,
        Spring::RangeOfMotion {
            flexion: 20.0,
            extension: 30.0,
            past_flexion: Stiffening {
                limit: deg(15.0),
                moment: 0.5,
                scale: deg(8.0)
            },
            past_extension: Stiffening {
                limit: deg(20.0),
                moment: 0.8,
                scale: deg(6.0)
            },
        }
    );
    let paths: Vec<String> = model.parameters().into_iter().map(|p| p.path).collect();
    for expected in [
        "pivots.lower.spring.smooth_table.0.rotation",
        "pivots.lower.spring.smooth_table.4.moment",
        "pivots.lower.damping",
        "pivots.lower.damping_factor.0.rotation",
        "pivots.lower.damping_factor.3.factor",
        "pivots.oc.spring.flexion",
        "pivots.oc.spring.extension",
        "pivots.oc.spring.range_of_motion.flexion.limit",
        "pivots.oc.spring.range_of_motion.flexion.moment",
        "pivots.oc.spring.range_of_motion.extension.scale",
    ] {
        assert!(
            paths.iter().any(|p| p == expected),
            "no parameter {expected}"
        );
    }
    assert_eq!(
        model.parameter_dimension("pivots.lower.damping_factor.3.factor"),
        Some(whiplash_spec::Dimension::NONE)
    );
    // written and read back, the same model, and the same text a second time
    let written = model.to_yaml();
    let again = whiplash_spec::parse(&written, "joint-laws.yaml").unwrap();
    assert_eq!(again, model);
    assert_eq!(again.to_yaml(), written);
    // every value of a law held to its dimension's plausible range, where it is written
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/joint-laws.yaml"),
    )
    .unwrap();
    for (from, to, path) in [
        (
            "[35 deg, 20 N*m]",
            "[35 deg, 2e13 N*m]",
            "pivots[1].spring.smooth_table[4][1]",
        ),
        (
            "[35 deg, 3]]",
            "[35 deg, 3e6]]",
            "pivots[1].damping_factor[3][1]",
        ),
        (
            "scale: 6 deg",
            "scale: 1e5 rad",
            "pivots[2].spring.range_of_motion.extension.scale",
        ),
    ] {
        assert_eq!(text.matches(from).count(), 1, "{from}");
        let error = whiplash_spec::parse(&text.replace(from, to), "joint-laws.yaml").unwrap_err();
        let diagnostics = error.diagnostics();
        assert_eq!(diagnostics.len(), 1, "{error}");
        assert_eq!(diagnostics[0].path, path, "{error}");
        assert!(
            diagnostics[0].message.contains("past the plausible range"),
            "{error}"
        );
    }
    // values set at run time, checked by the file's rules
    let refused = |path: &str, value: f64| {
        let mut m = model.clone();
        m.set_parameter(path, value).unwrap();
        m.check().unwrap_err()
    };
    assert_eq!(
        refused("pivots.lower.spring.smooth_table.3.moment", -2.0),
        [
            "pivots[1].spring.smooth_table[3][1]: the moment of a smooth table must not decrease from row to row: `-2.0` follows `0.0`"
        ]
    );
    assert_eq!(
        refused("pivots.lower.damping_factor.1.factor", -1.0),
        ["pivots[1].damping_factor[1][1]: damping factor must not be negative, got -1"]
    );
    assert_eq!(
        refused("pivots.oc.spring.range_of_motion.extension.scale", 0.0),
        [
            "pivots[2].spring.range_of_motion.extension.scale: angle scale must be positive, got 0 rad"
        ]
    );
    assert_eq!(
        refused("pivots.lower.damping_factor.0.factor", 0.5),
        [
            "pivots[1].damping_factor[0][1]: the damping factor must not fall towards the first row, as it goes on with its end slope below the table and would turn negative: `0.5` at the first row, `1.0` next to it"
        ]
    );
}
