//! `whiplash compare` and `whiplash report --reference`: a run rated against measured curves.

mod common;

use common::{files, temp_dir, whiplash};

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
