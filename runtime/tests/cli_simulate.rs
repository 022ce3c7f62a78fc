//! `whiplash simulate`: its outputs, its files, a measured pulse, and its messages for bad
//! command lines.

mod common;

use common::{files, temp_dir, whiplash};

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
