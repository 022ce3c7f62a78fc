//! The command line: its outputs, its files, and its messages for bad input.

use std::path::{Path, PathBuf};
use std::process::Command;

fn whiplash(args: &[&str]) -> (bool, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_whiplash"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    (
        output.status.success(),
        String::from_utf8(output.stdout).unwrap(),
        String::from_utf8(output.stderr).unwrap(),
    )
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whiplash-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn files(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

#[test]
fn bad_command_lines_say_what_is_wrong() {
    let cases: &[(&str, &[&str])] = &[
        ("bare_delta_v", &["simulate", "--delta-v", "20"]),
        ("wrong_unit", &["simulate", "--backset", "8kg"]),
        (
            "unknown_unit",
            &["simulate", "--pulse-duration", "100 fortnights"],
        ),
        ("unknown_model", &["simulate", "--model", "seven-segment"]),
        (
            "missing_model_file",
            &["simulate", "--model", "no/such/model.yaml"],
        ),
        (
            "unknown_set_path",
            &["simulate", "--set", "links.femur.mass=1kg"],
        ),
        (
            "set_without_equals",
            &["simulate", "--set", "links.thoracic.mass"],
        ),
        (
            "set_bare_number",
            &["simulate", "--set", "links.thoracic.mass=8"],
        ),
        ("unknown_solver", &["simulate", "--solver", "rk4"]),
        ("negative_backset", &["simulate", "--backset=-2cm"]),
        ("zero_awareness", &["simulate", "--awareness", "0"]),
    ];
    let mut report = String::new();
    for (name, args) in cases {
        let (ok, _, stderr) = whiplash(args);
        assert!(!ok, "{name} succeeded");
        report.push_str(&format!("{name}: whiplash {}\n{stderr}\n", args.join(" ")));
    }
    insta::assert_snapshot!(report);
}

#[test]
fn check_reports_ok_or_every_problem() {
    let (ok, stdout, _) = whiplash(&["check", "../model-spec/models/four-segment.yaml"]);
    assert!(ok);
    assert_eq!(
        stdout,
        "ok: four-segment: 4 links, 4 pivots, 1 body, head restraint at 80 mm backset, half-sine pulse of 20 km/h over 100 ms\n"
    );
    let (ok, _, stderr) = whiplash(&["check", "../tests/bad-yaml-multi/many-problems.yaml"]);
    assert!(!ok);
    assert!(
        stderr.ends_with("11 problems in ../tests/bad-yaml-multi/many-problems.yaml\n"),
        "{stderr}"
    );
}

#[test]
fn simulate_writes_channels_and_summary() {
    let dir = temp_dir("out");
    let (ok, stdout, stderr) = whiplash(&["simulate", "--out", dir.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("NICmax"));
    // each channel's row of the table ends with its unit; a dimensionless threshold has none
    let row = |name: &str| {
        stdout
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("no row {name}: {stdout}"))
    };
    assert!(row("moment_oc").ends_with("  N*m"), "{}", row("moment_oc"));
    assert!(row("head_ang_acc").ends_with("  rad/s^2"));
    let nkm = stdout
        .lines()
        .skip_while(|l| *l != "thresholds")
        .find(|l| l.trim_start().starts_with("Nkm "))
        .unwrap();
    assert!(nkm.contains(" of 1: "), "{nkm}");
    assert_eq!(files(&dir), ["channels.csv", "summary.json"]);
    let csv = std::fs::read_to_string(dir.join("channels.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header[0], "t [s]");
    for name in [
        "theta_thoracic [deg]",
        "phi_oc [deg]",
        "head_ang_acc [rad/s^2]",
        "moment_oc [N*m]",
        "force_c7_t1_x [N]",
        "force_c7_t1_y [N]",
        "shear_c5_c6 [N]",
        "axial_oc [N]",
        "head_cg_x [m]",
        "head_cg_y [m]",
        "head_cg_in_t1_x [m]",
        "head_cg_in_t1_y [m]",
        "t1_rise [m]",
        "head_to_t1_rotation [deg]",
        "hr_force [N]",
        "hr_contact [1]",
        "pulse [m/s^2]",
    ] {
        assert!(header.contains(&name), "no column {name}");
    }
    // t_k = k·0.1 ms, k = 0…3000.
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 3001);
    assert!(rows.iter().all(|r| r.split(',').count() == header.len()));
    assert_eq!(
        rows[3000]
            .split(',')
            .next()
            .unwrap()
            .parse::<f64>()
            .unwrap(),
        0.3
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    for key in [
        "model", "scenario", "channels", "criteria", "s_shape", "ramping", "solver",
    ] {
        assert!(summary.get(key).is_some(), "summary.json has no {key}");
    }
    for key in [
        "method",
        "rtol",
        "atol",
        "steps",
        "rhs_evals",
        "jacobian_evals",
        "wall_ms",
    ] {
        assert!(summary["solver"].get(key).is_some(), "no solver.{key}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_failed_run_leaves_no_files() {
    let dir = temp_dir("failed");
    // A thoracic link of zero length makes the chain degenerate: the run must fail cleanly.
    let (ok, _, stderr) = whiplash(&[
        "simulate",
        "--set",
        "links.thoracic.mass=-5kg",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(stderr.starts_with("error: "), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(files(&dir).is_empty(), "left {:?}", files(&dir));
}

#[test]
fn models_eom_and_codegen_print() {
    let (ok, stdout, _) = whiplash(&["models"]);
    assert!(ok);
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("four-segment: 4 links"))
    );
    assert!(
        stdout
            .lines()
            .any(|l| l.starts_with("five-segment: 5 links"))
    );
    let (ok, stdout, _) = whiplash(&["eom", "four-segment"]);
    assert!(ok);
    assert!(stdout.contains("mass matrix") && stdout.contains("moment_oc [N*m] ="));
    let (ok, stdout, _) = whiplash(&["codegen", "four-segment"]);
    assert!(ok);
    assert!(
        stdout.starts_with(
            "// @generated by whiplash-codegen from model-spec/models/four-segment.yaml"
        )
    );
    let (ok, stdout, stderr) = whiplash(&[
        "simulate",
        "--model",
        "../model-spec/models/five-segment.yaml",
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("model five-segment"));
}

/// A run exported as ISO-MME and compared with itself scores 1, through the J211 signs; a
/// run of another scenario scores less; a bad reference writes nothing.
#[test]
fn compare_rates_channels_against_a_reference() {
    let run = temp_dir("compare-run");
    let (ok, _, stderr) = whiplash(&["simulate", "--iso-mme", "--out", run.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(files(&run).contains(&"WHIPLASH.mme".to_string()));
    let out = temp_dir("compare-out");
    let (ok, stdout, stderr) = whiplash(&[
        "compare",
        "--reference",
        run.to_str().unwrap(),
        "--channel",
        "head_ang_acc=S1HEAD0000VHAAY0",
        "--channel",
        "moment_oc=S1NECKUP00VHMOY0",
        "--channel",
        "t1_ax=S1THSP0100VHACX0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("excellent"), "{stdout}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    // t1_ax: the export is relative to the ground, so the pulse is added back to the model's.
    for channel in ["head_ang_acc", "moment_oc", "t1_ax"] {
        let c = &json["channels"][channel];
        for part in ["corridor", "phase", "magnitude", "slope", "overall"] {
            let score = c[part].as_f64().unwrap();
            assert!((score - 1.0).abs() < 1e-9, "{channel} {part} {score}");
        }
        assert_eq!(c["grade"], "excellent");
    }
    assert_eq!(
        files(&out),
        [
            "compare.json",
            "compare_head_ang_acc.svg",
            "compare_moment_oc.svg",
            "compare_t1_ax.svg",
        ]
    );

    let report = temp_dir("compare-report");
    let (ok, _, stderr) = whiplash(&[
        "report",
        "--reference",
        run.to_str().unwrap(),
        "--channel",
        "head_ang_acc=S1HEAD0000VHAAY0",
        "--out",
        report.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert!(html.contains("Against measured curves (ISO/TS 18571)"));
    assert!(html.contains("<td>excellent</td>"));
    // the sensitivity section: the tornado charts of NICmax and both OC moment peaks
    assert!(html.contains("<h2>Sensitivity</h2>"));
    for output in ["nic_max", "moment_oc.min", "moment_oc.max"] {
        assert!(
            html.contains(&format!("Normalised sensitivities of {output}")),
            "{output}"
        );
    }
    let _ = std::fs::remove_dir_all(report);

    let csv = run.join("channels.csv");
    let (ok, stdout, stderr) = whiplash(&[
        "compare",
        "--reference",
        csv.to_str().unwrap(),
        "--channel",
        "head_ang_acc",
        "--delta-v",
        "15km/h",
    ]);
    assert!(ok, "{stderr}");
    let overall: f64 = stdout
        .lines()
        .nth(1)
        .unwrap()
        .split_whitespace()
        .nth(5)
        .unwrap()
        .parse()
        .unwrap();
    assert!(overall < 0.95 && overall > 0.5, "{stdout}");

    let bad = temp_dir("compare-bad");
    std::fs::create_dir_all(&bad).unwrap();
    let reference = bad.join("reference.csv");
    std::fs::write(&reference, "a [rad/s^2],b\n1,2\n").unwrap();
    let failed = bad.join("out");
    let (ok, _, stderr) = whiplash(&[
        "compare",
        "--reference",
        reference.to_str().unwrap(),
        "--channel",
        "head_ang_acc=a",
        "--out",
        failed.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(stderr.contains("reference.csv"), "{stderr}");
    assert!(!failed.exists());
    for dir in [run, out, bad] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// `--pulse FILE:COLUMN`: the default half-sine, tabulated every 0.1 ms in ms and g, gives the
/// default run's criteria, through the compiled equations.
#[test]
fn a_measured_pulse_drives_the_run() {
    let dir = temp_dir("pulse");
    std::fs::create_dir_all(&dir).unwrap();
    let (dv, duration) = (20.0 / 3.6, 0.1);
    let mut csv = String::from("time [ms],sled [g]\n");
    for k in 0..=1500 {
        let t = k as f64 * 1e-4;
        let a = if t <= duration {
            std::f64::consts::PI * dv / (2.0 * duration)
                * (std::f64::consts::PI * t / duration).sin()
        } else {
            0.0
        };
        csv.push_str(&format!("{},{}\n", t * 1e3, a / 9.81));
    }
    let pulse = dir.join("sled.csv");
    std::fs::write(&pulse, csv).unwrap();
    let spec = format!("{}:sled", pulse.display());
    let nic = |args: &[&str]| -> f64 {
        let out = dir.join(format!("run{}", args.len()));
        let mut all = vec!["simulate", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let (ok, _, stderr) = whiplash(&all);
        assert!(ok, "{stderr}");
        assert!(!stderr.contains("interpreter"), "{stderr}");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap())
                .unwrap();
        json["criteria"]["nic_max"].as_f64().unwrap()
    };
    let (measured, default) = (nic(&["--pulse", &spec]), nic(&[]));
    assert!(
        (measured - default).abs() < 1e-3 * default,
        "{measured} {default}"
    );

    let (ok, _, stderr) = whiplash(&["simulate", "--pulse", &spec, "--delta-v", "10km/h"]);
    assert!(!ok);
    assert!(stderr.contains("half_sine"), "{stderr}");
    let _ = std::fs::remove_dir_all(dir);
}

/// `sobol.csv`'s rows as (output, parameter, the six numbers, unavailable).
fn sobol_rows(dir: &Path) -> Vec<(String, String, Vec<f64>, String)> {
    let mut reader = csv::Reader::from_path(dir.join("sobol.csv")).unwrap();
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        whiplash::sensitivity::SOBOL_COLUMNS
    );
    reader
        .records()
        .map(|record| {
            let fields = record.unwrap();
            let numbers = (2..8)
                .filter_map(|i| fields.get(i).filter(|f| !f.is_empty()))
                .map(|f| f.parse().unwrap())
                .collect();
            (
                fields[0].to_string(),
                fields[1].to_string(),
                numbers,
                fields[8].to_string(),
            )
        })
        .collect()
}

#[test]
fn sensitivity_global_gives_deterministic_sobol_indices_and_shards() {
    let vary = [
        "--vary",
        "head_restraint.backset=2cm:12cm",
        "--vary",
        "pivots.oc.spring.extension=60:100 N*m/rad",
    ];
    let run = |dir: &Path, extra: &[&str]| {
        let mut args = vec!["sensitivity", "--global", "--samples", "16"];
        args.extend(vary);
        args.extend(extra);
        args.extend(["--out", dir.to_str().unwrap()]);
        let (ok, stdout, stderr) = whiplash(&args);
        assert!(ok, "{stderr}");
        stdout
    };
    let one = temp_dir("sobol-one");
    let stdout = run(&one, &[]);
    assert!(
        stdout.contains("64 runs of a design of 64 (64 ok, 0 error)"),
        "{stdout}"
    );
    let outputs = [
        "nic_max",
        "nkm_max",
        "moment_oc_max",
        "moment_oc_min",
        "moment_c7_t1_max",
        "moment_c7_t1_min",
        "shear_c5_c6_max",
        "shear_c5_c6_min",
        "head_ang_acc_max",
        "head_ang_acc_min",
    ];
    let mut expected: Vec<String> = outputs.iter().map(|o| format!("sobol_{o}.svg")).collect();
    expected.extend(["sobol.csv", "sweep.csv", "sweep.json"].map(String::from));
    expected.sort();
    assert_eq!(files(&one), expected);
    let rows = sobol_rows(&one);
    assert_eq!(rows.len(), 2 * outputs.len());
    for (output, parameter, x, unavailable) in &rows {
        assert!(unavailable.is_empty(), "{output}: {unavailable}");
        let [s, s_low, s_high, st, st_low, st_high] = x[..] else {
            panic!("{output} {parameter}: {x:?}")
        };
        let what = format!("{output} {parameter}: {x:?}");
        assert!(
            s_low <= s && s <= s_high && st_low <= st && st <= st_high,
            "{what}"
        );
        // 0 ≤ S ≤ ST ≤ 1 within the intervals of N = 16
        assert!(st >= 0.0 && s_high >= 0.0, "{what}");
        assert!(s_low <= st_high && st_low <= 1.0, "{what}");
    }
    // the backset drives NICmax, the OC extension stiffness hardly matters
    let total = |output: &str, parameter: &str| {
        rows.iter()
            .find(|r| r.0 == output && r.1 == parameter)
            .map(|r| r.2[3])
            .unwrap()
    };
    assert!(total("nic_max", "head_restraint.backset") > 0.5);
    assert!(total("nic_max", "pivots.oc.spring.extension") < 0.1);

    // determinism: a second run writes the very same indices
    let two = temp_dir("sobol-two");
    run(&two, &[]);
    let sobol = |dir: &Path| std::fs::read_to_string(dir.join("sobol.csv")).unwrap();
    assert_eq!(sobol(&one), sobol(&two));

    // two shards write tables only; merged, --from gives the same indices
    let shards = [temp_dir("sobol-shard-1"), temp_dir("sobol-shard-2")];
    for (k, dir) in shards.iter().enumerate() {
        let shard = format!("{}/2", k + 1);
        let stdout = run(dir, &["--shard", &shard]);
        assert!(stdout.contains("whiplash sweep merge"), "{stdout}");
        assert_eq!(files(dir), ["sweep.csv", "sweep.json"]);
    }
    let (ok, _, stderr) = whiplash(&[
        "sensitivity",
        "--global",
        "--from",
        shards[0].to_str().unwrap(),
    ]);
    assert!(!ok && stderr.contains("merge the shards first"), "{stderr}");
    let merged = temp_dir("sobol-merged");
    let (ok, _, stderr) = whiplash(&[
        "sweep",
        "merge",
        shards[0].to_str().unwrap(),
        shards[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let (ok, stdout, stderr) = whiplash(&[
        "sensitivity",
        "--global",
        "--from",
        merged.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("nic_max"), "{stdout}");
    assert_eq!(sobol(&one), sobol(&merged));
    for dir in [one, two, merged].iter().chain(&shards) {
        let _ = std::fs::remove_dir_all(dir);
    }
}

#[test]
fn sensitivity_global_says_what_is_wrong() {
    let dir = temp_dir("sobol-failed");
    let out = dir.to_str().unwrap();
    // every run fails the model check: the indices are unavailable, and say why
    let (ok, stdout, stderr) = whiplash(&[
        "sensitivity",
        "--global",
        "--vary",
        "links.thoracic.mass=-2kg:-1kg",
        "--samples",
        "2",
        "--out",
        out,
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("(0 ok, 6 error)"), "{stdout}");
    assert!(
        stdout.contains("unavailable: 6 of 6 runs failed"),
        "{stdout}"
    );
    assert_eq!(files(&dir), ["sobol.csv", "sweep.csv", "sweep.json"]);
    for (output, _, numbers, unavailable) in sobol_rows(&dir) {
        assert!(numbers.is_empty(), "{output}");
        assert!(
            unavailable.contains("the indices need every run"),
            "{unavailable}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    for (args, message) in [
        (
            vec!["--vary", "backset=2cm", "--samples", "4"],
            "a range is LO:HI",
        ),
        (
            vec!["--vary", "backset=8cm:2cm", "--samples", "4"],
            "must be below",
        ),
        (
            vec!["--vary", "head_restraint=0:1", "--samples", "4"],
            "no range",
        ),
        (
            vec!["--vary", "backset=2cm:8cm", "--samples", "1"],
            "--samples",
        ),
    ] {
        let mut all = vec!["sensitivity", "--global", "--out", out];
        all.extend(args);
        let (ok, _, stderr) = whiplash(&all);
        assert!(!ok && stderr.contains(message), "{all:?}: {stderr}");
        assert!(!dir.exists(), "{all:?} wrote files");
    }
}

/// The twin of a fit: `simulate` with `flags` into a fresh directory named `name`, whose
/// `channels.csv` is then the measured reference.
fn twin_reference(name: &str, flags: &[&str]) -> PathBuf {
    let dir = temp_dir(name);
    let mut args = vec!["simulate"];
    args.extend_from_slice(flags);
    args.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    let (ok, _, stderr) = whiplash(&args);
    assert!(ok, "{stderr}");
    dir
}

/// The run's fit.json.
fn fit_json(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("fit.json")).unwrap()).unwrap()
}

/// The stop reasons of fit.json that are convergence tests (docs/outputs.md).
const CONVERGED: [&str; 3] = [
    "gradient_tolerance",
    "step_tolerance",
    "objective_tolerance",
];

/// fit.json's stop reason.
fn stop_reason(json: &serde_json::Value) -> &str {
    json["stop_reason"].as_str().unwrap()
}

/// A twin experiment: the default model with two stiffnesses moved (OC flexion ×1.3, C7-T1
/// extension ×0.75) is the reference, and the fit from the default values recovers both.
#[test]
fn fit_recovers_the_parameters_of_a_twin_experiment() {
    let reference = twin_reference(
        "fit-twin-reference",
        &[
            "--set",
            "pivots.oc.spring.flexion=52 N*m/rad",
            "--set",
            "pivots.c7_t1.spring.extension=37.5 N*m/rad",
            "--set",
            "scenario.duration=150ms",
        ],
    );
    let out = temp_dir("fit-twin");
    let (ok, stdout, stderr) = whiplash(&[
        "fit",
        "--reference",
        reference.join("channels.csv").to_str().unwrap(),
        "--channel",
        "phi_oc",
        "--channel",
        "phi_c7_t1",
        "--free",
        "pivots.oc.spring.flexion",
        "--free",
        "pivots.c7_t1.spring.extension=10:100 N*m/rad",
        "--set",
        "scenario.duration=150ms",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("pivots.oc.spring.flexion"), "{stdout}");
    assert!(stdout.contains("N*m/rad"), "{stdout}");
    assert_eq!(
        files(&out),
        [
            "fit.json",
            "fit_phi_c7_t1_end.svg",
            "fit_phi_c7_t1_start.svg",
            "fit_phi_oc_end.svg",
            "fit_phi_oc_start.svg",
            "fitted.yaml"
        ]
    );
    let json = fit_json(&out);
    for (path, start, truth) in [
        ("pivots.oc.spring.flexion", 40.0, 52.0),
        ("pivots.c7_t1.spring.extension", 50.0, 37.5),
    ] {
        assert_eq!(json["start"][path].as_f64(), Some(start), "{json}");
        let fitted = json["parameters"][path].as_f64().unwrap();
        assert!(
            ((fitted - truth) / truth).abs() < 1e-3,
            "{path}: {fitted} for {truth}"
        );
    }
    assert_eq!(json["converged"], true, "{json}");
    assert!(CONVERGED.contains(&stop_reason(&json)), "{json}");
    assert!(stdout.contains("(converged: "), "{stdout}");
    assert_eq!(json["unidentifiable"], serde_json::json!([]));
    let iterations = json["iterations"].as_u64().unwrap();
    assert!((1..50).contains(&iterations), "{iterations}");
    let (start, end) = (
        json["objective"]["start"].as_f64().unwrap(),
        json["objective"]["end"].as_f64().unwrap(),
    );
    assert!(start > 1e-4 && end < 1e-8 * start, "{start} -> {end}");
    for channel in ["phi_oc", "phi_c7_t1"] {
        let before = json["iso18571"]["start"][channel].as_f64().unwrap();
        let after = json["iso18571"]["end"][channel].as_f64().unwrap();
        assert!(
            before < 0.99 && after > 0.999,
            "{channel}: {before} -> {after}"
        );
    }
    // fitted.yaml is the whole model with the fitted values, and it checks.
    let fitted = out.join("fitted.yaml");
    let (ok, stdout, stderr) = whiplash(&["check", fitted.to_str().unwrap()]);
    assert!(ok && stdout.starts_with("ok: "), "{stdout}{stderr}");
    let (ok, params, _) = whiplash(&["params", fitted.to_str().unwrap()]);
    assert!(ok);
    let value = |path: &str| -> f64 {
        let line = params.lines().find(|l| l.starts_with(path)).unwrap();
        line.split_whitespace().nth(1).unwrap().parse().unwrap()
    };
    assert_eq!(
        value("pivots.oc.spring.flexion"),
        json["parameters"]["pivots.oc.spring.flexion"]
            .as_f64()
            .unwrap()
    );
    assert_eq!(value("scenario.duration"), 0.15);
    let _ = std::fs::remove_dir_all(&reference);
    let _ = std::fs::remove_dir_all(&out);
}

/// The ISO/TS 18571 objective: one residual per channel, 1 − its rating; a twin experiment
/// with one parameter moved comes back closer and rates near 1. The rating is flat where the
/// curves lie inside the inner corridor (5 % of the peak), so it does not pin the parameter
/// as least squares does (4 % off here, against 1e-6 by least squares).
#[test]
fn fit_by_the_iso18571_rating_recovers_a_twin_parameter() {
    let reference = twin_reference(
        "fit-iso-reference",
        &[
            "--set",
            "pivots.oc.spring.flexion=52 N*m/rad",
            "--set",
            "scenario.duration=150ms",
        ],
    );
    let out = temp_dir("fit-iso");
    let (ok, _, stderr) = whiplash(&[
        "fit",
        "--reference",
        reference.join("channels.csv").to_str().unwrap(),
        "--channel",
        "phi_oc",
        "--free",
        "pivots.oc.spring.flexion=20:80 N*m/rad",
        "--objective",
        "iso18571",
        "--set",
        "scenario.duration=150ms",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let json = fit_json(&out);
    let fitted = json["parameters"]["pivots.oc.spring.flexion"]
        .as_f64()
        .unwrap();
    assert!(
        ((fitted - 52.0) / 52.0).abs() < 0.1
            && (fitted - 52.0).abs() < (40.0f64 - 52.0).abs() / 4.0,
        "{fitted} for 52 ({json})"
    );
    let start = json["iso18571"]["start"]["phi_oc"].as_f64().unwrap();
    let end = json["iso18571"]["end"]["phi_oc"].as_f64().unwrap();
    assert!(end > start && end > 0.99, "{start} -> {end}");
    for dir in [reference, out] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// Without the head restraint no channel sees its stiffness: it is reported and left at its
/// start value while the other parameter is fitted; free alone, nothing is fitted and the fit
/// has not converged.
#[test]
fn fit_leaves_an_unidentifiable_parameter_at_its_start() {
    let reference = twin_reference(
        "fit-blind-reference",
        &[
            "--no-head-restraint",
            "--set",
            "pivots.oc.spring.flexion=52 N*m/rad",
            "--set",
            "scenario.duration=150ms",
        ],
    );
    let out = temp_dir("fit-blind");
    let (ok, stdout, stderr) = whiplash(&[
        "fit",
        "--reference",
        reference.join("channels.csv").to_str().unwrap(),
        "--channel",
        "phi_oc",
        "--free",
        "head_restraint.stiffness",
        "--free",
        "pivots.oc.spring.flexion",
        "--no-head-restraint",
        "--set",
        "scenario.duration=150ms",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("unidentifiable"), "{stdout}");
    let json = fit_json(&out);
    assert_eq!(
        json["unidentifiable"],
        serde_json::json!(["head_restraint.stiffness"])
    );
    assert_eq!(
        json["parameters"]["head_restraint.stiffness"].as_f64(),
        Some(20000.0)
    );
    let flexion = json["parameters"]["pivots.oc.spring.flexion"]
        .as_f64()
        .unwrap();
    assert!(((flexion - 52.0) / 52.0).abs() < 1e-3, "{flexion}");
    assert!(CONVERGED.contains(&stop_reason(&json)), "{json}");
    let alone = temp_dir("fit-blind-alone");
    let (ok, stdout, stderr) = whiplash(&[
        "fit",
        "--reference",
        reference.join("channels.csv").to_str().unwrap(),
        "--channel",
        "phi_oc",
        "--free",
        "head_restraint.stiffness",
        "--no-head-restraint",
        "--set",
        "scenario.duration=150ms",
        "--out",
        alone.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let json = fit_json(&alone);
    assert_eq!(json["converged"], false, "{json}");
    assert_eq!(stop_reason(&json), "nothing_identifiable", "{json}");
    assert!(
        stdout.contains("(not converged: no free parameter is identifiable)"),
        "{stdout}"
    );
    assert_eq!(json["iterations"], 0, "{json}");
    assert_eq!(json["objective"]["start"], json["objective"]["end"]);
    for dir in [reference, out, alone] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// A reference the model cannot follow: its own phi_oc with the sign flipped. The closer the
/// head's inertia gets to 0 the less it moves, so the fit drives it towards the open bound 0,
/// ten times smaller each step, until nothing improves; that is no convergence, and fit.json
/// says why it stopped.
#[test]
fn fit_of_a_reference_the_model_cannot_follow_does_not_converge() {
    let run = twin_reference("fit-unfollowable-run", &["--set", "scenario.duration=80ms"]);
    let csv = std::fs::read_to_string(run.join("channels.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let column = header.iter().position(|h| *h == "phi_oc [deg]").unwrap();
    let mut flipped = String::from("t [s],phi_oc [deg]\n");
    for line in lines {
        let values: Vec<&str> = line.split(',').collect();
        let phi: f64 = values[column].parse().unwrap();
        flipped.push_str(&format!("{},{}\n", values[0], -phi));
    }
    let reference = run.join("flipped.csv");
    std::fs::write(&reference, flipped).unwrap();
    let out = temp_dir("fit-unfollowable");
    let (ok, stdout, stderr) = whiplash(&[
        "fit",
        "--reference",
        reference.to_str().unwrap(),
        "--channel",
        "phi_oc",
        "--free",
        "bodies.head.inertia",
        "--set",
        "scenario.duration=80ms",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let json = fit_json(&out);
    assert_eq!(json["converged"], false, "{json}");
    assert!(stdout.contains("(not converged: "), "{stdout}");
    assert!(
        [
            "iteration_limit",
            "no_improving_step",
            "every_trial_run_failed"
        ]
        .contains(&stop_reason(&json)),
        "{json}"
    );
    let inertia = json["parameters"]["bodies.head.inertia"].as_f64().unwrap();
    assert!(inertia > 0.0 && inertia < 0.035e-6, "{json}");
    assert!(
        json["iso18571"]["end"]["phi_oc"].as_f64().unwrap() < 0.5,
        "{json}"
    );
    for dir in [run, out] {
        let _ = std::fs::remove_dir_all(dir);
    }
}

/// A missing or unreadable reference, an unknown parameter path and a parameter that is no
/// property of the model (the sample grid's) each give one error line naming the problem,
/// and nothing is written.
#[test]
fn fit_says_what_is_wrong_and_writes_nothing() {
    let dir = temp_dir("fit-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let garbage = dir.join("garbage.csv");
    std::fs::write(&garbage, "garbage\n1\n").unwrap();
    let missing = dir.join("missing.csv");
    let out = dir.join("out");
    let cases = [
        (
            garbage.to_str().unwrap(),
            "pivots.oc.spring.flexion",
            "no time column",
        ),
        (
            missing.to_str().unwrap(),
            "pivots.oc.spring.flexion",
            "cannot read",
        ),
        (
            garbage.to_str().unwrap(),
            "pivots.oc.spring.twist",
            "no parameter `pivots.oc.spring.twist` in model `four-segment`",
        ),
        (
            garbage.to_str().unwrap(),
            "scenario.sample_rate",
            "--free scenario.sample_rate: it sets the sample grid, not the model, so it cannot \
             be fitted",
        ),
        (
            garbage.to_str().unwrap(),
            "scenario.duration",
            "--free scenario.duration: it sets the sample grid, not the model, so it cannot be \
             fitted",
        ),
    ];
    for (reference, free, expected) in cases {
        let (ok, _, stderr) = whiplash(&[
            "fit",
            "--reference",
            reference,
            "--channel",
            "phi_oc",
            "--free",
            free,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(!ok);
        assert!(stderr.starts_with("error: "), "{stderr}");
        assert!(stderr.contains(expected), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
        assert!(
            !out.exists(),
            "{free} against {reference} wrote {:?}",
            files(&out)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `whiplash sensitivity` without `--global`: the exact local sensitivities of the chosen
/// parameters, printed for the headline outputs and written as sensitivity.csv and one
/// tornado chart per output; a bad `--param` is refused before anything is written.
#[test]
fn sensitivity_local_writes_the_table_and_tornado_charts() {
    let dir = temp_dir("local-sensitivity");
    let out = dir.to_str().unwrap();
    let (ok, stdout, stderr) = whiplash(&[
        "sensitivity",
        "--param",
        "head_restraint.backset",
        "--param",
        "pulse.half_sine.delta_v",
        "--delta-v",
        "20km/h",
        "--out",
        out,
    ]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("nic_max"), "{stdout}");
    assert!(
        stdout.contains("2 parameters: the sensitivities took"),
        "{stdout}"
    );
    let names = files(&dir);
    assert!(names.contains(&"sensitivity.csv".to_string()), "{names:?}");
    assert!(
        names.contains(&"tornado_nic_max.svg".to_string()),
        "{names:?}"
    );
    assert!(
        names.contains(&"tornado_moment_oc.min.svg".to_string()),
        "{names:?}"
    );
    let csv = std::fs::read_to_string(dir.join("sensitivity.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    assert_eq!(
        reader.headers().unwrap().iter().collect::<Vec<_>>(),
        whiplash::sensitivity::local::SENSITIVITY_COLUMNS
    );
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    // every output once per parameter, and a tornado chart per output
    assert_eq!(rows.len() % 2, 0);
    assert_eq!(names.len(), 1 + rows.len() / 2);
    let backset = rows
        .iter()
        .find(|r| &r[0] == "moment_oc.min" && &r[1] == "head_restraint.backset")
        .unwrap();
    assert_eq!(&backset[3], "0.08");
    assert_eq!(&backset[8], "m");
    let _ = std::fs::remove_dir_all(&dir);
    for (param, message) in [
        ("links.neck.mass", "no such parameter"),
        ("head_restraint.enabled", "not differentiable: it is a flag"),
        (
            "scenario.sample_rate",
            "not differentiable: it sets the sample grid",
        ),
    ] {
        let (ok, _, stderr) = whiplash(&["sensitivity", "--param", param, "--out", out]);
        assert!(!ok && stderr.contains(message), "{param}: {stderr}");
        assert!(!dir.exists(), "{param} wrote files");
    }
    let (ok, _, stderr) = whiplash(&["sensitivity", "--param", "gravity", "--samples", "4"]);
    assert!(!ok && stderr.contains("--global"), "{stderr}");
}
