//! A model without a head (`tests/models/two-link-chain.yaml`: two links on the seat, no
//! bodies, no head restraint) through the command line: `simulate` gives its channels and
//! their peaks with the criteria left out and said so, and the commands that need a head
//! refuse it, naming the model and what it lacks, before they write anything.

mod common;

use common::{files, temp_dir, whiplash};

/// The model, from the runtime's folder, where the tests run the binary.
const MODEL: &str = "../tests/models/two-link-chain.yaml";

/// What every message about the model says it lacks.
const NO_HEAD: &str =
    "model `two-link-chain` has no head (no head restraint and no body named `head`)";

#[test]
fn simulate_gives_the_channels_and_peaks_of_a_model_without_a_head() {
    let dir = temp_dir("headless");
    let out = dir.to_str().unwrap();
    let (ok, stdout, stderr) = whiplash(&["simulate", "--model", MODEL, "--out", out, "--iso-mme"]);
    assert!(ok, "{stderr}");
    assert!(!stderr.contains("error"), "{stderr}");
    // the table: the scenario, every channel's peaks, the one note, the solver
    assert!(
        stdout
            .contains("scenario: half-sine pulse 10.0000 km/h over 100.0000 ms, no head restraint"),
        "{stdout}"
    );
    assert!(
        stdout.contains(&format!(
            "\ncriteria: none: {NO_HEAD}: no neck criteria or head kinematic measures\n"
        )),
        "{stdout}"
    );
    assert!(!stdout.contains("thresholds"), "{stdout}");
    assert!(stdout.contains("\nsolver bdf "), "{stdout}");
    assert_eq!(
        files(&dir),
        ["Channel", "WHIPLASH.mme", "channels.csv", "summary.json"]
    );
    // the ISO-MME test has what needs no head: T1's acceleration and the sled's
    assert!(stdout.contains("(2 channels)"), "{stdout}");

    let csv = std::fs::read_to_string(dir.join("channels.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // 0 to 200 ms at 1 kHz
    assert_eq!(rows.len(), 201);
    for name in [
        "phi_root [deg]",
        "phi_joint [deg]",
        "moment_root [N*m]",
        "pulse [m/s^2]",
    ] {
        assert!(header.contains(&name), "no column {name}: {header:?}");
    }
    assert!(!header.iter().any(|h| h.starts_with("head")), "{header:?}");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["model"], "two-link-chain");
    assert_eq!(summary["scenario"]["head_restraint"], false);
    assert_eq!(summary["criteria"], serde_json::json!({}));
    assert_eq!(summary["thresholds"], serde_json::json!([]));
    assert!(summary.get("s_shape").is_none() && summary.get("ramping").is_none());
    assert_eq!(
        summary["criteria_omitted"],
        format!("{NO_HEAD}: no neck criteria or head kinematic measures")
    );
    assert!(summary["solver"]["steps"].as_u64().unwrap() > 0);
    // every published channel has its peaks, the extremes of its column (no root crossings:
    // linear springs have no kinks) and their times
    let channels = summary["channels"].as_object().unwrap();
    assert_eq!(channels.len(), header.len() - 1);
    for (i, column) in header.iter().enumerate().skip(1) {
        let name = column.split(' ').next().unwrap();
        let peak = &summary["channels"][name];
        let (k_max, max) =
            rows.iter()
                .map(|r| r[i])
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |m, (k, v)| if v > m.1 { (k, v) } else { m },
                );
        // both in the channel's unit, the same number
        assert_eq!(peak["max"].as_f64().unwrap(), max, "{name}");
        assert_eq!(peak["t_max"].as_f64().unwrap(), rows[k_max][0], "{name}");
    }
    // the pulse is the half-sine's: its peak π·Δv/(2T) at T/2
    let pulse = &summary["channels"]["pulse"];
    let expected = std::f64::consts::PI * (10.0 / 3.6) / (2.0 * 0.1);
    assert!((pulse["max"].as_f64().unwrap() - expected).abs() < 1e-9 * expected);
    assert_eq!(pulse["t_max"].as_f64().unwrap(), 0.05);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_commands_that_need_a_head_refuse_a_model_without_one() {
    let dir = temp_dir("headless-refused");
    let out = dir.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["report", "--model", MODEL, "--out", out],
            "which the report (its criteria and their sensitivities) needs",
        ),
        (
            &[
                "sweep",
                "--model",
                MODEL,
                "--vary",
                "links.lower.mass=1kg,2kg",
                "--out",
                out,
            ],
            "which a sweep's criteria columns need",
        ),
        (
            &["sensitivity", "--model", MODEL],
            "which the sensitivities of the criteria need",
        ),
        (
            &["figures", "--model", MODEL, "--out", out],
            "Figure 3 (fig03_ramping.svg) needs the head, but model `two-link-chain` has no head",
        ),
        (
            &["validate", "--model", MODEL],
            "model `two-link-chain` cannot give the findings",
        ),
    ];
    for (args, says) in cases {
        let (ok, _, stderr) = whiplash(args);
        assert!(!ok, "{args:?} succeeded");
        assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
        assert!(stderr.contains(NO_HEAD), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
        assert!(files(&dir).is_empty(), "{args:?} left {:?}", files(&dir));
    }
}

/// The canonical muscle-pendulum, compiled in and without a head, runs through `simulate`:
/// its muscle's channels and peaks, and the note in place of the criteria.
#[test]
fn the_muscle_pendulum_simulates() {
    let (ok, stdout, stderr) = whiplash(&["simulate", "--model", "muscle-pendulum"]);
    assert!(ok, "{stderr}");
    for channel in [
        "muscle_force_extensor",
        "activation_extensor",
        "excitation_extensor",
        "muscle_length_extensor",
        "phi_base",
    ] {
        assert!(
            stdout
                .lines()
                .any(|l| l.split_whitespace().next() == Some(channel)),
            "no row {channel}: {stdout}"
        );
    }
    assert!(
        stdout.contains(
            "criteria: none: model `muscle-pendulum` has no head (no head restraint and no body \
             named `head`): no neck criteria or head kinematic measures"
        ),
        "{stdout}"
    );
}
