//! `whiplash sweep merge` against shards edited by hand or given carelessly: every field of
//! `sweep.json` checked against the others and the tables against it, an `--out` that is
//! one of the shards refused, and `--threads` capped.

mod common;

use common::{files, temp_dir, whiplash};
use std::path::{Path, PathBuf};

/// Two shards of a sweep of two runs (`backset=2cm,4cm`), in `dir/s1` and `dir/s2`.
fn shards(dir: &Path) -> [PathBuf; 2] {
    [1, 2].map(|k| {
        let shard = dir.join(format!("s{k}"));
        let (ok, _, stderr) = whiplash(&[
            "sweep",
            "--vary",
            "backset=2cm,4cm",
            "--shard",
            &format!("{k}/2"),
            "--out",
            shard.to_str().unwrap(),
        ]);
        assert!(ok, "{stderr}");
        shard
    })
}

/// `dir`'s `sweep.json` with `edit` applied to it.
fn edit_json(dir: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let path = dir.join("sweep.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut json);
    std::fs::write(&path, serde_json::to_string_pretty(&json).unwrap()).unwrap();
}

/// `sweep merge` of `shards` into `out`: the error's message, and nothing written.
fn refused(shards: &[&Path], out: &Path) -> String {
    let mut args = vec!["sweep", "merge"];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    args.extend(["--out", out.to_str().unwrap()]);
    let (ok, _, stderr) = whiplash(&args);
    assert!(!ok, "merged: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(files(out), Vec::<String>::new(), "{stderr}");
    stderr
}

/// A `shard.k` of 0 or past `shard.n` panicked (index out of bounds); a `shard.n` of 0, of
/// 2^64 − 1 or null, and a `table_runs` or `ok` that disagrees, were merged silently. Each
/// is refused naming the file and the field.
#[test]
fn a_hand_edited_sweep_json_is_refused_naming_the_field() {
    let dir = temp_dir("merge-edited");
    let [s1, s2] = shards(&dir);
    let out = dir.join("merged");
    let original = std::fs::read_to_string(s1.join("sweep.json")).unwrap();
    let json = s1.join("sweep.json").display().to_string();
    let cases: [(&str, serde_json::Value, &str); 7] = [
        (
            "/shard/k",
            0.into(),
            "shard.k: 0: it must be between 1 and shard.n (2)",
        ),
        (
            "/shard/k",
            3.into(),
            "shard.k: 3: it must be between 1 and shard.n (2)",
        ),
        (
            "/shard/n",
            0.into(),
            "shard.n: 0: a sweep has 1 to 1099511627776 shards",
        ),
        (
            "/shard/n",
            u64::MAX.into(),
            "shard.n: 18446744073709551615: a sweep has 1 to 1099511627776 shards",
        ),
        (
            "/shard/n",
            serde_json::Value::Null,
            "shard.n: not a sweep definition: ",
        ),
        (
            "/table_runs",
            2.into(),
            "table_runs: 2, but shard 1/2 of a grid of 2 runs holds 1",
        ),
        (
            "/ok",
            0.into(),
            "ok: 0 runs ok and 0 failed do not add up to table_runs (1)",
        ),
    ];
    for (pointer, value, expected) in cases {
        edit_json(&s1, |json| {
            *json.pointer_mut(pointer).unwrap() = value.clone()
        });
        let stderr = refused(&[&s1, &s2], &out);
        assert!(
            stderr.contains(&format!("{json}: {expected}")),
            "{pointer} = {value}: {stderr}"
        );
        std::fs::write(s1.join("sweep.json"), &original).unwrap();
    }
    // a grid's runs that its axes do not make
    edit_json(&s1, |json| json["runs"] = 3.into());
    let stderr = refused(&[&s1, &s2], &out);
    assert!(
        stderr.contains(&format!(
            "{json}: runs: 3, where the axes of `vary` make 2 runs"
        )),
        "{stderr}"
    );
    std::fs::write(s1.join("sweep.json"), &original).unwrap();
    let (ok, _, stderr) = whiplash(&[
        "sweep",
        "merge",
        s1.to_str().unwrap(),
        s2.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "the shards as written merge: {stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A table whose axis value was edited, that holds another shard's run, or more rows than
/// its `sweep.json` says, is refused naming the table's line.
#[test]
fn a_hand_edited_table_is_refused_naming_its_line() {
    let dir = temp_dir("merge-table");
    let [s1, s2] = shards(&dir);
    let out = dir.join("merged");
    let table = s1.join("sweep.csv");
    let original = std::fs::read_to_string(&table).unwrap();
    let lines: Vec<&str> = original.lines().collect();
    assert_eq!(lines.len(), 2, "{original}");
    assert!(lines[1].starts_with("0,0.02,ok,"), "{original}");
    let shown = table.display().to_string();

    std::fs::write(&table, original.replacen("0,0.02,ok,", "0,0.05,ok,", 1)).unwrap();
    let stderr = refused(&[&s1, &s2], &out);
    assert!(
        stderr.contains(&format!(
            "{shown}:2: run 0: `backset` is 0.05 where the grid of sweep.json has 0.02"
        )),
        "{stderr}"
    );
    // run 1 is shard 2/2's
    let other = std::fs::read_to_string(s2.join("sweep.csv")).unwrap();
    let row = other.lines().nth(1).unwrap();
    std::fs::write(&table, format!("{}\n{row}\n", lines[0])).unwrap();
    let stderr = refused(&[&s1, &s2], &out);
    assert!(
        stderr.contains(&format!("{shown}:2: run 1 is not of shard 1/2")),
        "{stderr}"
    );
    // the row removed: the table holds fewer rows than table_runs
    std::fs::write(&table, format!("{}\n", lines[0])).unwrap();
    let stderr = refused(&[&s1, &s2], &out);
    assert!(
        stderr.contains(&format!(
            "{shown}: 0 rows where sweep.json says table_runs = 1"
        )),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `sweep merge s1 s2 --out s1` replaced the shard's own table. An `--out` that is one of
/// the shards, by its name, through `.` or a symlink, is refused, and the shard is kept.
#[test]
fn an_out_that_is_a_shard_is_refused() {
    let dir = temp_dir("merge-into-shard");
    let [s1, s2] = shards(&dir);
    let table = std::fs::read(s1.join("sweep.csv")).unwrap();
    let json = std::fs::read(s1.join("sweep.json")).unwrap();
    let link = dir.join("link");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&s1, &link).unwrap();
    #[cfg(not(unix))]
    let link = s1.clone();
    for out in [s1.clone(), s1.join("."), link] {
        let (ok, _, stderr) = whiplash(&[
            "sweep",
            "merge",
            s1.to_str().unwrap(),
            s2.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(!ok);
        assert!(
            stderr.contains(&format!(
                "the output directory {} is the shard directory {}: merging into it would \
                 replace that shard's table; write elsewhere",
                out.display(),
                s1.display()
            )),
            "{stderr}"
        );
        assert_eq!(std::fs::read(s1.join("sweep.csv")).unwrap(), table);
        assert_eq!(std::fs::read(s1.join("sweep.json")).unwrap(), json);
        assert_eq!(files(&s1), ["sweep.csv", "sweep.json"]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--threads 10000` on a sweep of 2 runs took 39 s and 1.5 GB: the pool gets no more
/// threads than the runs (or the cores), and a note says so.
#[test]
fn threads_past_the_runs_are_capped_with_a_note() {
    let dir = temp_dir("threads");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let (ok, _, stderr) = whiplash(&[
        "sweep",
        "--vary",
        "backset=2cm,4cm",
        "--threads",
        "10000",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    let used = cores.min(2);
    let by = if cores > 2 {
        "the runs (2)".to_string()
    } else {
        format!("the cores of this machine ({cores})")
    };
    assert!(
        stderr.contains(&format!(
            "threads: 10000 asked for, {used} used: no more than {by}"
        )),
        "{stderr}"
    );
    // as many as the runs and cores allow: no note
    let (ok, _, stderr) = whiplash(&[
        "sweep",
        "--vary",
        "backset=2cm,4cm",
        "--threads",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert!(!stderr.contains("threads:"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
