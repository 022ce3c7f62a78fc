//! Parameter studies (`whiplash sweep`, `whiplash sweep merge`) and `whiplash validate`:
//! grid parsing and order, shards, a real sweep against single runs, merge round trips and
//! their errors, failed runs, Parquet output, and the findings against the runs they are made of.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use whiplash::criteria::Summary;
use whiplash::equations::Prepared;
use whiplash::equations::registry;
use whiplash::simulate;
use whiplash::solve::SolverOptions;
use whiplash::study::findings::{self, Verdict};
use whiplash::study::{
    self, Axis, Format, Grid, RunSettings, Shard, Sweep, criteria_columns, parse_values,
};
use whiplash_spec::{Dimension, Model};

fn base() -> Model {
    whiplash::equations::compiled_model(registry::find(registry::DEFAULT_MODEL).unwrap()).unwrap()
}

/// A fresh, empty directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
}

/// The csv as rows of fields, header first.
fn read_csv(path: &Path) -> Vec<Vec<String>> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .from_path(path)
        .unwrap();
    reader
        .records()
        .map(|record| record.unwrap().iter().map(String::from).collect())
        .collect()
}

fn column(table: &[Vec<String>], name: &str) -> Vec<String> {
    let i = table[0].iter().position(|c| c == name).unwrap_or_else(|| {
        panic!("no column `{name}`");
    });
    table[1..].iter().map(|row| row[i].clone()).collect()
}

fn single_run(delta_v: &str, backset: &str) -> Summary {
    let mut model = base();
    let dv = whiplash_spec::parse_quantity_with_unit(delta_v, Dimension::SPEED).unwrap();
    whiplash::scenario::Quantity::DeltaV
        .apply(&mut model, dv)
        .unwrap();
    let b = whiplash_spec::parse_quantity_with_unit(backset, Dimension::LENGTH).unwrap();
    model.set_parameter("head_restraint.backset", b).unwrap();
    let prepared = Prepared::new(model, true).unwrap();
    let sim = simulate::simulate(&prepared, &SolverOptions::default()).unwrap();
    whiplash::criteria::summarize(&prepared.model, &sim).unwrap()
}

fn small_sweep() -> Sweep {
    Sweep::new(
        base(),
        "four-segment",
        &["delta_v=10km/h,20km/h".into(), "backset=4cm,8cm".into()],
        SolverOptions::default(),
    )
    .unwrap()
}

fn settings(shard: Option<Shard>) -> RunSettings {
    RunSettings {
        format: Format::Csv,
        shard,
        progress: false,
    }
}

#[test]
fn ranges_include_the_end_only_on_the_grid() {
    let speeds = parse_values("10km/h:30km/h:5km/h", Dimension::SPEED).unwrap();
    assert_eq!(speeds.len(), 5, "{speeds:?}");
    for (k, v) in speeds.iter().enumerate() {
        let expected = (10.0 + 5.0 * k as f64) / 3.6;
        assert!(close(*v, expected), "value {k}: {v} != {expected}");
    }
    let numbers = parse_values("0:1:0.3", Dimension::NONE).unwrap();
    assert_eq!(numbers.len(), 4, "{numbers:?}");
    for (v, expected) in numbers.iter().zip([0.0, 0.3, 0.6, 0.9]) {
        assert!((v - expected).abs() < 1e-15, "{v} != {expected}");
    }
    // 0.9/0.3 is 2.9999999999999996 in floating point: the end is still on the grid
    assert_eq!(parse_values("0:0.9:0.3", Dimension::NONE).unwrap().len(), 4);
    // an end just off the grid is left out, one well within the tolerance is kept
    assert_eq!(
        parse_values("0:0.8999:0.3", Dimension::NONE).unwrap().len(),
        3
    );
    assert_eq!(
        parse_values("0:0.8999999999999:0.3", Dimension::NONE)
            .unwrap()
            .len(),
        4
    );
    assert_eq!(
        parse_values("1cm:1cm:1cm", Dimension::LENGTH).unwrap(),
        [0.01]
    );
    let lengths = parse_values("2cm, 4cm,80mm", Dimension::LENGTH).unwrap();
    assert_eq!(lengths, [0.02, 0.04, 0.08]);
}

#[test]
fn bad_vary_specs_are_refused_clearly() {
    let model = base();
    let cases = [
        ("delta_v", "expected NAME=VALUES"),
        ("speed=10km/h", "unknown name `speed`"),
        (
            "links.thoracic.colour=1",
            "unknown name `links.thoracic.colour`",
        ),
        ("delta_v=10,20", "has no unit"),
        ("backset=2kg", "expected a length"),
        (
            "delta_v=10km/h:30km/h:0km/h",
            "the step 0km/h must be positive",
        ),
        ("delta_v=10km/h:30km/h:-5km/h", "must be positive"),
        (
            "delta_v=30km/h:10km/h:5km/h",
            "the end 10km/h is below the start 30km/h",
        ),
        ("delta_v=", "no values"),
        ("delta_v=10km/h,,20km/h", "an empty value in the list"),
        ("delta_v=10km/h:20km/h", "a range is START:END:STEP"),
        ("head_restraint=maybe", "expected on or off"),
        ("awareness=0:1e9:1e-9", "more than"),
    ];
    for (spec, expected) in cases {
        let error = Axis::parse(spec, &model).unwrap_err().to_string();
        assert!(
            error.starts_with(&format!("vary {spec}: ")) && error.contains(expected),
            "{spec}: {error}"
        );
    }
    let twice = ["delta_v=10km/h", "delta_v=20km/h"].map(|s| Axis::parse(s, &model).unwrap());
    let error = Grid::new(twice.to_vec()).unwrap_err().to_string();
    assert_eq!(error, "`delta_v` is varied twice");
    assert!(Grid::new(Vec::new()).is_err());
    for (spec, expected) in [
        ("0/3", "K must be between 1 and N"),
        ("4/3", "K must be between 1 and N"),
        ("1/0", "N must be at least 1"),
        ("3", "expected K/N"),
        ("a/b", "whole numbers"),
    ] {
        let error = spec.parse::<Shard>().unwrap_err().to_string();
        assert!(error.contains(expected), "{spec}: {error}");
    }
    assert_eq!("3/16".parse::<Shard>().unwrap(), Shard { k: 3, n: 16 });
}

#[test]
fn grid_is_the_product_in_order_last_fastest() {
    let model = base();
    let axes = [
        "delta_v=10km/h,20km/h,30km/h",
        "head_restraint=on,off",
        "links.thoracic.mass=1kg:4kg:1kg",
    ]
    .map(|s| Axis::parse(s, &model).unwrap());
    let grid = Grid::new(axes.to_vec()).unwrap();
    assert_eq!(grid.len(), 3 * 2 * 4);
    let mut expected = Vec::new();
    for a in &axes[0].values {
        for b in &axes[1].values {
            for c in &axes[2].values {
                expected.push(vec![*a, *b, *c]);
            }
        }
    }
    let points: Vec<Vec<f64>> = (0..grid.len()).map(|i| grid.point(i)).collect();
    assert_eq!(points, expected);
    assert_eq!(axes[1].values, [1.0, 0.0]);
    assert_eq!(axes[2].values, [1.0, 2.0, 3.0, 4.0]);
}

#[test]
fn shards_partition_the_grid() {
    for total in [1, 7, 24] {
        for n in 1..=5 {
            let mut seen = vec![0; total];
            for k in 1..=n {
                let shard = Shard { k, n };
                let runs: Vec<usize> = shard.runs(total).collect();
                assert_eq!(runs.len(), shard.count(total), "{shard} of {total}");
                for (j, &i) in runs.iter().enumerate() {
                    assert_eq!(shard.index(j), i);
                    assert!(shard.contains(i));
                    seen[i] += 1;
                }
                for i in 0..total {
                    assert_eq!(shard.contains(i), runs.contains(&i));
                }
            }
            assert!(
                seen.iter().all(|&c| c == 1),
                "n {n}, total {total}: {seen:?}"
            );
        }
    }
}

#[test]
fn criteria_columns_cover_summary_json() {
    let summary = single_run("20km/h", "8cm");
    assert!(
        summary.measures.numbers("s_shape").is_some(),
        "the default scenario has an S-shape"
    );
    let json = serde_json::to_value(&summary).unwrap();
    let mut names = BTreeSet::new();
    for (key, value) in json["criteria"].as_object().unwrap() {
        match value.as_object() {
            Some(inner) => names.extend(inner.keys().map(|k| format!("{key}_{k}"))),
            None => {
                names.insert(key.clone());
            }
        }
    }
    for part in ["s_shape", "ramping"] {
        for key in json[part].as_object().unwrap().keys() {
            names.insert(format!("{part}_{key}"));
        }
    }
    let columns: BTreeSet<String> = criteria_columns().into_iter().map(|(c, _)| c).collect();
    assert_eq!(columns, names);
    // A name that ends in a unit has that unit in its header.
    for (name, unit) in criteria_columns() {
        for suffix in ["ms", "deg", "g", "m"] {
            if name.ends_with(&format!("_{suffix}")) {
                assert_eq!(unit, suffix, "{name}");
            }
        }
    }
}

#[test]
fn sweep_rows_match_single_runs_and_shards_merge_back() {
    let dir = temp_dir("real");
    let sweep = small_sweep();
    let whole = dir.join("whole");
    let report = sweep.run(&whole, settings(None)).unwrap();
    assert_eq!((report.runs, report.ok, report.errors), (4, 4, 0));
    let table = read_csv(&whole.join("sweep.csv"));
    assert_eq!(table[0], sweep.columns.names());
    assert_eq!(table.len(), 5);
    assert_eq!(column(&table, "run"), ["0", "1", "2", "3"]);
    assert_eq!(column(&table, "status"), ["ok"; 4]);
    let cases = [
        ("10km/h", "4cm"),
        ("10km/h", "8cm"),
        ("20km/h", "4cm"),
        ("20km/h", "8cm"),
    ];
    let nic = column(&table, "nic_max [m^2/s^2]");
    let moment = column(&table, "moment_oc_min [N*m]");
    let steps = column(&table, "solver_steps");
    let backset = column(&table, "backset [m]");
    for (i, (dv, b)) in cases.iter().enumerate() {
        let single = single_run(dv, b);
        assert_eq!(
            nic[i].parse::<f64>().unwrap(),
            single.value("nic_max").unwrap(),
            "run {i}"
        );
        assert_eq!(
            moment[i].parse::<f64>().unwrap(),
            single.channels["moment_oc"].min,
            "run {i}"
        );
        assert_eq!(steps[i], single.solver.steps.to_string(), "run {i}");
        assert_eq!(backset[i].parse::<f64>().unwrap(), [0.04, 0.08][i % 2]);
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json["runs"], 4);
    assert_eq!(json["vary"][0]["spec"], "10km/h,20km/h");
    assert_eq!(json["shard"], serde_json::Value::Null);

    let shards: Vec<PathBuf> = (1..=3).map(|k| dir.join(format!("shard-{k}"))).collect();
    for (k, shard_dir) in shards.iter().enumerate() {
        let shard = Shard { k: k + 1, n: 3 };
        let report = sweep.run(shard_dir, settings(Some(shard))).unwrap();
        assert_eq!(report.runs, shard.count(4));
    }
    let merged = dir.join("merged");
    let report = study::merge(&shards, &merged).unwrap();
    assert_eq!((report.runs, report.ok), (4, 4));
    for file in ["sweep.csv", "sweep.json"] {
        assert_eq!(
            std::fs::read(merged.join(file)).unwrap(),
            std::fs::read(whole.join(file)).unwrap(),
            "{file}"
        );
    }

    // a missing shard, a repeated one, a shard of another sweep: refused, nothing written
    let failed = dir.join("failed");
    let error = study::merge(&[shards[0].clone(), shards[2].clone()], &failed)
        .unwrap_err()
        .to_string();
    assert_eq!(
        error,
        "the shards do not cover the grid once: missing shard 2/3 (1 of 4 runs)"
    );
    let copy = dir.join("shard-2-copy");
    std::fs::create_dir_all(&copy).unwrap();
    for file in ["sweep.csv", "sweep.json"] {
        std::fs::copy(shards[1].join(file), copy.join(file)).unwrap();
    }
    let mut repeated = shards.clone();
    repeated.push(copy.clone());
    let error = study::merge(&repeated, &failed).unwrap_err().to_string();
    assert_eq!(
        error,
        format!(
            "the shards do not cover the grid once: shard 2/3 given 2 times ({}, {})",
            shards[1].display(),
            copy.display()
        )
    );
    // without the shard numbers (the whole grid beside one of its shards), by run index
    let error = study::merge(&[whole.clone(), shards[1].clone()], &failed)
        .unwrap_err()
        .to_string();
    assert_eq!(
        error,
        "the shards do not cover the grid once: 1 run given more than once: 1"
    );
    let other = Sweep::new(
        base(),
        "four-segment",
        &["delta_v=10km/h,30km/h".into(), "backset=4cm,8cm".into()],
        SolverOptions::default(),
    )
    .unwrap();
    let other_dir = dir.join("other");
    other
        .run(&other_dir, settings(Some(Shard { k: 2, n: 3 })))
        .unwrap();
    let error = study::merge(&[shards[0].clone(), other_dir.clone()], &failed)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("is not a shard of the same sweep")
            && error.contains("the varied axes differ"),
        "{error}"
    );
    assert!(!failed.join("sweep.csv").exists());
    assert!(!failed.join("sweep.json").exists());

    // the same grid with its channels CFC-filtered: recorded in sweep.json, not mergeable
    // with the unfiltered shards
    let filtered = small_sweep()
        .with_filters(vec!["all=60".parse().unwrap()])
        .unwrap();
    assert_eq!(filtered.definition().cfc, ["all=60"]);
    let filtered_dir = dir.join("filtered");
    filtered
        .run(&filtered_dir, settings(Some(Shard { k: 2, n: 3 })))
        .unwrap();
    let json = std::fs::read_to_string(filtered_dir.join("sweep.json")).unwrap();
    assert!(json.contains("\"cfc\": [\n    \"all=60\"\n  ]"), "{json}");
    let error = study::merge(
        &[shards[0].clone(), filtered_dir, shards[2].clone()],
        &failed,
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("the CFC filters differ"), "{error}");
    assert!(!failed.join("sweep.csv").exists());
    let error = small_sweep()
        .with_filters(vec!["nope=60".parse().unwrap()])
        .err()
        .unwrap()
        .to_string();
    assert!(error.contains("no channel `nope` to filter"), "{error}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failed_run_is_a_row_and_the_sweep_goes_on() {
    let dir = temp_dir("failing");
    let sweep = Sweep::new(
        base(),
        "four-segment",
        &["links.thoracic.length=-1m,0.1m".into()],
        SolverOptions::default(),
    )
    .unwrap();
    let report = sweep.run(&dir, settings(None)).unwrap();
    assert_eq!((report.ok, report.errors), (1, 1));
    let table = read_csv(&dir.join("sweep.csv"));
    assert_eq!(column(&table, "status"), ["error", "ok"]);
    let errors = column(&table, "error");
    assert!(
        errors[0].contains("length must be positive"),
        "{}",
        errors[0]
    );
    assert_eq!(errors[1], "");
    let nic = column(&table, "nic_max [m^2/s^2]");
    assert_eq!(nic[0], "");
    assert!(nic[1].parse::<f64>().unwrap() > 0.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_that_cannot_finish_leaves_no_table() {
    let dir = temp_dir("blocked");
    // a directory where the table should go: the final rename fails
    std::fs::create_dir_all(dir.join("sweep.csv")).unwrap();
    let error = small_sweep().run(&dir, settings(None)).unwrap_err();
    assert!(error.to_string().contains("sweep.csv"), "{error}");
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["sweep.csv"], "only the blocking directory is left");
    assert!(dir.join("sweep.csv").is_dir());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn parquet_holds_the_same_table() {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;
    let dir = temp_dir("parquet");
    let sweep = small_sweep();
    sweep.run(&dir.join("csv"), settings(None)).unwrap();
    let parquet_settings = RunSettings {
        format: Format::Parquet,
        ..settings(None)
    };
    sweep.run(&dir.join("pq"), parquet_settings).unwrap();
    assert!(!dir.join("pq/sweep.csv").exists());
    let table = read_csv(&dir.join("csv/sweep.csv"));
    let file = std::fs::File::open(dir.join("pq/sweep.parquet")).unwrap();
    let reader = SerializedFileReader::new(file).unwrap();
    let names: Vec<String> = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .iter()
        .map(|c| c.name().to_string())
        .collect();
    assert_eq!(names, table[0]);
    let rows: Vec<_> = reader
        .get_row_iter(None)
        .unwrap()
        .map(|r| r.unwrap())
        .collect();
    assert_eq!(rows.len(), table.len() - 1);
    for (row, csv_row) in rows.iter().zip(&table[1..]) {
        for ((name, field), text) in row.get_column_iter().zip(csv_row) {
            match field {
                Field::Long(v) => assert_eq!(v.to_string(), *text, "{name}"),
                Field::Double(v) => assert_eq!(*v, text.parse::<f64>().unwrap(), "{name}"),
                Field::Str(v) => assert_eq!(v, text, "{name}"),
                Field::Null => assert_eq!(text, "", "{name}"),
                other => panic!("{name}: unexpected {other:?}"),
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn validate_reports_every_finding_with_the_runs_behind_it() {
    let model = base();
    let options = SolverOptions::default();
    let validation = findings::validate(&model, &options).unwrap();
    let ids: Vec<&str> = validation.findings.iter().map(|f| f.id).collect();
    assert_eq!(
        ids,
        [
            "s_shape",
            "ramping",
            "delta_v",
            "awareness",
            "head_restraint",
            "backset"
        ]
    );
    let default = {
        let prepared = Prepared::new(model.clone(), true).unwrap();
        let sim = simulate::simulate(&prepared, &options).unwrap();
        whiplash::criteria::summarize(&prepared.model, &sim).unwrap()
    };
    let default_loads = findings::Loads::of(&model, &default).unwrap();
    let s_shape = &validation.findings[0];
    let shape = default.measures.numbers("s_shape");
    assert_eq!(
        s_shape.facts.iter().map(|f| f.value).collect::<Vec<_>>(),
        (0..4).map(|i| shape.map(|s| s[i])).collect::<Vec<_>>()
    );
    assert_eq!(s_shape.verdict == Verdict::Yes, shape.is_some());
    let ramping = &validation.findings[1];
    let rise = default.value("ramping.max_rise_m").unwrap();
    assert_eq!(ramping.facts[0].value, Some(rise * 1e3));
    assert_eq!(ramping.verdict == Verdict::Yes, rise > 0.0);

    let expected_points = [
        (
            "delta_v",
            vec!["10km/h", "15km/h", "20km/h", "25km/h", "30km/h"],
        ),
        ("awareness", vec!["1.0", "1.1", "1.2"]),
        ("head_restraint", vec!["on", "off"]),
        ("backset", vec!["2cm", "4cm", "8cm", "12cm", "16cm"]),
    ];
    for (finding, (id, labels)) in validation.findings[2..].iter().zip(&expected_points) {
        assert_eq!(finding.id, *id);
        let trend = finding.trend.as_ref().unwrap();
        let got: Vec<&str> = trend.points.iter().map(|p| p.label.as_str()).collect();
        assert_eq!(&got, labels, "{id}");
        // how each measure is judged, and the verdict from those, are tested on hand-made
        // loads in the findings' unit tests
        let measures: Vec<&str> = trend.measures.iter().map(|m| m.measure).collect();
        assert_eq!(
            measures,
            ["lower_neck_moment", "mid_neck_shear", "nic_max"],
            "{id}"
        );
        // the default scenario is on every trend: its loads are those of the default run
        let at_default = if matches!(*id, "awareness" | "head_restraint") {
            0
        } else {
            2
        };
        assert_eq!(trend.points[at_default].loads, default_loads, "{id}");
    }

    // the delta-v row is the single simulations at those values
    let delta_v = validation.findings[2].trend.as_ref().unwrap();
    for (k, point) in delta_v.points.iter().enumerate() {
        assert!(close(point.value, (10.0 + 5.0 * k as f64) / 3.6));
        let mut m = model.clone();
        whiplash::scenario::Quantity::DeltaV
            .apply(&mut m, point.value)
            .unwrap();
        let prepared = Prepared::new(m, true).unwrap();
        let sim = simulate::simulate(&prepared, &options).unwrap();
        let summary = whiplash::criteria::summarize(&prepared.model, &sim).unwrap();
        let c7 = summary.channels["moment_c7_t1"];
        let shear = summary.channels["shear_c5_c6"];
        assert_eq!(
            point.loads.lower_neck_moment,
            c7.max.abs().max(c7.min.abs())
        );
        assert_eq!(
            point.loads.mid_neck_shear,
            shear.max.abs().max(shear.min.abs())
        );
        assert_eq!(Some(point.loads.nic_max), summary.value("nic_max"));
    }
    let off = &validation.findings[4].trend.as_ref().unwrap().points[1];
    assert_eq!(off.value, 0.0);

    let text = findings::table(&validation);
    for finding in &validation.findings {
        assert!(text.contains(finding.claim), "{}", finding.claim);
    }
    assert!(
        serde_json::to_string(&validation)
            .unwrap()
            .contains("\"verdict\":")
    );
}
