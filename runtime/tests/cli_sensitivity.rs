//! `whiplash sensitivity`: the global Sobol indices, their shards, and the local sensitivities.

mod common;

use common::{files, temp_dir, whiplash};
use std::path::Path;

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
