//! The command line's result files under hostile conditions: their permissions, two writers
//! into one directory, interrupts, sizes beyond the limits, unplottable values, and the
//! messages of flags that cannot apply.

mod common;

use common::whiplash;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_whiplash");

/// The binary run by `sh` after `setup` (shell commands), with `args`.
fn whiplash_after(setup: &str, args: &[&str]) -> (bool, String, String) {
    let output = Command::new("sh")
        .arg("-c")
        .arg(format!("{setup} && exec \"$0\" \"$@\""))
        .arg(BIN)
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
    let dir = std::env::temp_dir().join(format!("whiplash-outputs-{name}-{}", std::process::id()));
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

/// Result files get the mode a plain `File::create` gets under the same umask, not the
/// owner-only mode of a temporary file.
#[cfg(unix)]
#[test]
fn result_files_are_readable_as_the_umask_allows() {
    use std::os::unix::fs::PermissionsExt;
    let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    for (umask, expected) in [("022", 0o644), ("002", 0o664)] {
        let dir = temp_dir(&format!("mode-{umask}"));
        std::fs::create_dir_all(&dir).unwrap();
        let sibling = dir.join("sibling");
        let out = dir.join("run");
        let (ok, _, stderr) = whiplash_after(
            &format!("umask {umask} && touch '{}'", sibling.display()),
            &["simulate", "--out", out.to_str().unwrap()],
        );
        assert!(ok, "{stderr}");
        assert_eq!(mode(&sibling), expected, "umask {umask}");
        for file in ["channels.csv", "summary.json"] {
            assert_eq!(
                mode(&out.join(file)),
                mode(&sibling),
                "{file}, umask {umask}"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// A second sweep into a directory whose lock another writer holds fails at once with a
/// message naming the lock, and leaves the first one's files as they were.
#[test]
fn a_second_writer_into_a_locked_directory_fails_and_changes_nothing() {
    let dir = temp_dir("lock");
    let out = dir.to_str().unwrap();
    let sweep = |values: &str| {
        whiplash(&[
            "sweep",
            "--vary",
            &format!("backset={values}"),
            "--out",
            out,
        ])
    };
    let (ok, _, stderr) = sweep("2cm,4cm");
    assert!(ok, "{stderr}");
    assert_eq!(
        files(&dir),
        ["sweep.csv", "sweep.json"],
        "the lock is removed"
    );
    let table = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let json = std::fs::read_to_string(dir.join("sweep.json")).unwrap();

    // the first writer, as `Staged` holds it: the lock file open and locked
    let lock_path = dir.join(".whiplash.lock");
    let lock = std::fs::File::create(&lock_path).unwrap();
    lock.try_lock().unwrap();
    let (ok, _, stderr) = sweep("6cm,8cm,10cm");
    assert!(!ok);
    assert!(
        stderr.contains("is being written by another whiplash run")
            && stderr.contains(lock_path.to_str().unwrap()),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("sweep.csv")).unwrap(),
        table
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("sweep.json")).unwrap(),
        json
    );
    assert_eq!(files(&dir), [".whiplash.lock", "sweep.csv", "sweep.json"]);

    drop(lock);
    let (ok, _, stderr) = sweep("6cm,8cm,10cm");
    assert!(ok, "{stderr}");
    let json = std::fs::read_to_string(dir.join("sweep.json")).unwrap();
    assert!(json.contains("6cm,8cm,10cm"), "{json}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// SIGINT and SIGTERM during a sweep remove its staged table and the lock, and the exit
/// status is 128 + the signal's number.
#[cfg(unix)]
#[test]
fn an_interrupted_sweep_leaves_no_temporary_file() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let dir = temp_dir(&format!("signal-{signal}"));
        // 100 001 runs: far more than run before the signal comes
        let mut child = Command::new(BIN)
            .args([
                "sweep",
                "--vary",
                "backset=2cm:12cm:0.0001cm",
                "--out",
                dir.to_str().unwrap(),
            ])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // the table is staged before the first run: wait for it
        let staged = |dir: &Path| files(dir).iter().any(|f| f.ends_with(".tmp"));
        let mut waited = 0;
        while !staged(&dir) {
            assert!(
                waited < 6000,
                "no staged table appeared in {}",
                dir.display()
            );
            std::thread::sleep(std::time::Duration::from_millis(10));
            waited += 1;
        }
        let killed = Command::new("kill")
            .args([format!("-{signal}"), child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        let mut stderr = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}: {stderr}");
        assert!(
            stderr.contains(&format!(
                "interrupted by SIG{signal}: removed 1 staged file"
            )),
            "{stderr}"
        );
        assert_eq!(files(&dir), Vec::<String>::new(), "SIG{signal}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}

/// `kill -KILL` leaves a sweep's staged table and its lock: the next command to take the
/// lock removes them, and only them.
#[cfg(unix)]
#[test]
fn a_killed_writers_staged_files_are_removed_by_the_next() {
    let dir = temp_dir("killed");
    let mut child = Command::new(BIN)
        .args([
            "sweep",
            "--vary",
            "backset=2cm:12cm:0.0001cm",
            "--out",
            dir.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let staged = |dir: &Path| {
        files(dir)
            .into_iter()
            .filter(|f| f.ends_with(".tmp"))
            .collect::<Vec<_>>()
    };
    let mut waited = 0;
    while staged(&dir).is_empty() {
        assert!(waited < 6000, "no staged table in {}", dir.display());
        std::thread::sleep(std::time::Duration::from_millis(10));
        waited += 1;
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let left = staged(&dir);
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(left[0].starts_with(".sweep.csv."), "{left:?}");
    // the user's own file that looks like a staged one is not the dead writer's
    std::fs::write(dir.join(".notes.csv.abc123.tmp"), "mine").unwrap();
    assert_eq!(
        files(&dir),
        [".notes.csv.abc123.tmp", left[0].as_str(), ".whiplash.lock"]
    );
    let (ok, _, stderr) = whiplash(&[
        "sweep",
        "--vary",
        "backset=2cm,4cm",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert_eq!(
        files(&dir),
        [".notes.csv.abc123.tmp", "sweep.csv", "sweep.json"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The shard of a large Saltelli design makes its own points only: 51 runs of a design of
/// 50 331 648 run in a 1 GB address space (the whole design took 1.6 GB), and sizes beyond
/// the limits are refused with the limit.
#[test]
fn a_shard_of_a_large_design_holds_its_points_only() {
    let dir = temp_dir("large-design");
    let out = dir.to_str().unwrap();
    let design = [
        "sensitivity",
        "--global",
        "--vary",
        "backset=2cm:12cm",
        "--out",
        out,
    ];
    let mut args = design.to_vec();
    args.extend(["--samples", "16777216", "--shard", "1/1000000"]);
    let (ok, stdout, stderr) = whiplash_after("ulimit -v 1000000", &args);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("51 runs (shard 1/1000000) of a design of 50331648 (51 ok"),
        "{stdout}"
    );
    let rows = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(rows.lines().count(), 52, "a header and 51 runs");
    let _ = std::fs::remove_dir_all(&dir);

    for (flags, limit) in [
        (["--samples", "2147483649"], "2147483648"),
        (["--samples", "4294967295"], "2147483648"),
        (["--resamples", "100001"], "100000"),
    ] {
        let mut args = design.to_vec();
        args.extend(flags);
        if flags[0] != "--samples" {
            args.extend(["--samples", "4"]);
        }
        let (ok, _, stderr) = whiplash(&args);
        assert!(!ok && stderr.contains(limit), "{flags:?}: {stderr}");
        assert!(!dir.exists(), "{flags:?} wrote files");
    }
}

/// A reference curve reaching 1e308 is rated and drawn (the plot clamps its axis), instead
/// of looping while the SVG is drawn.
#[test]
fn a_reference_near_the_largest_float_is_rated_and_drawn() {
    let dir = temp_dir("huge-reference");
    std::fs::create_dir_all(&dir).unwrap();
    let mut reference = String::from("t [s],head_ang_acc [rad/s^2]\n");
    for i in 0..=300 {
        let value = if i == 150 { "1e308" } else { "0" };
        reference.push_str(&format!("{},{value}\n", f64::from(i) / 1000.0));
    }
    let csv = dir.join("reference.csv");
    std::fs::write(&csv, reference).unwrap();
    let out = dir.join("out");
    let (ok, _, stderr) = whiplash(&[
        "compare",
        "--reference",
        csv.to_str().unwrap(),
        "--channel",
        "head_ang_acc",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{stderr}");
    assert_eq!(files(&out), ["compare.json", "compare_head_ang_acc.svg"]);
    let svg = std::fs::read_to_string(out.join("compare_head_ang_acc.svg")).unwrap();
    assert!(
        svg.contains("1.000e300"),
        "the axis ends at the plot's limit"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Flags that could not apply are refused, with a message naming them, and nothing is
/// written.
#[test]
fn flags_that_cannot_apply_are_refused() {
    let run = temp_dir("recorded-run");
    let (ok, _, stderr) = whiplash(&["simulate", "--out", run.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let channels = run.join("channels.csv");
    let compare = |extra: &[&str]| {
        let mut args = vec![
            "compare",
            "--run",
            run.to_str().unwrap(),
            "--reference",
            channels.to_str().unwrap(),
            "--channel",
            "head_ang_acc",
        ];
        args.extend_from_slice(extra);
        whiplash(&args)
    };
    let (ok, stdout, stderr) = compare(&[]);
    assert!(ok && stdout.contains("excellent"), "{stderr}");
    let (ok, _, stderr) = compare(&["--delta-v", "30km/h", "--cfc", "all=60"]);
    assert!(!ok);
    assert!(
        stderr.contains("--delta-v, --cfc would change only a new run"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&run);

    let out = temp_dir("refused");
    let cases: [(&[&str], &str); 2] = [
        (
            &["sensitivity", "--param", "gravity", "--param", "gravity"],
            "--param gravity is given twice",
        ),
        (
            &[
                "sensitivity",
                "--global",
                "--vary",
                "head_restraint.enabled=0:1",
                "--samples",
                "4",
            ],
            "`head_restraint.enabled` is on or off (1 or 0): it has no range",
        ),
    ];
    for (args, message) in cases {
        let mut args = args.to_vec();
        args.extend(["--out", out.to_str().unwrap()]);
        let (ok, _, stderr) = whiplash(&args);
        assert!(!ok && stderr.contains(message), "{args:?}: {stderr}");
        assert!(!out.exists(), "{args:?} wrote files");
    }
}

/// A run too short to filter is no fault of `--cfc` when no filter is asked; an error's
/// cause is said once.
#[test]
fn messages_blame_what_was_given_and_say_their_cause_once() {
    let (_, _, stderr) = whiplash(&["simulate", "--set", "scenario.sample_rate=1Hz"]);
    assert!(!stderr.contains("--cfc"), "{stderr}");

    let dir = temp_dir("file-as-out");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "").unwrap();
    let (ok, _, stderr) = whiplash(&[
        "sweep",
        "--vary",
        "backset=2cm",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(!ok);
    // said once, and as what it is, not as the system's "File exists (os error 17)"
    assert_eq!(
        stderr.matches("a file is there, not a directory").count(),
        1,
        "{stderr}"
    );
    assert!(!stderr.contains("os error"), "{stderr}");
    let below = file.join("run");
    for out in [&file, &below] {
        let (ok, _, stderr) = whiplash(&["simulate", "--out", out.to_str().unwrap()]);
        assert!(!ok);
        let expected = if out == &file {
            "a file is there, not a directory".to_string()
        } else {
            format!("{} is a file, not a directory", file.display())
        };
        assert_eq!(
            stderr,
            format!("error: writing results to {}: {expected}\n", out.display())
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
