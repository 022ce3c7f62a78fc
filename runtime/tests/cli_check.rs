//! `whiplash check`: ok, or every problem of a model file.

mod common;

use common::whiplash;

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
