//! `whiplash figures`: the ten SVG files of the seed paper's Figures 2–11, each well formed
//! with its title and axis labels, and the posture figure drawn from the model's geometry.
//!
//! The initial posture is computed here from the seed paper's lengths and angles (Tables 1
//! and 2), typed independently of the YAML.

use std::path::{Path, PathBuf};
use whiplash::present::figures::{self, Figure};
use whiplash::solve::SolverOptions;
use whiplash_spec::Model;

const FILES: [&str; 10] = [
    "fig02_s_shape.svg",
    "fig03_ramping.svg",
    "fig04_head_angular_acceleration.svg",
    "fig05_oc_moment.svg",
    "fig06_c5_c6_shear.svg",
    "fig07_delta_v.svg",
    "fig08_awareness.svg",
    "fig09_head_restraint_oc.svg",
    "fig10_head_restraint_c7_t1.svg",
    "fig11_backset.svg",
];

fn model() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../model-spec/models/four-segment.yaml");
    whiplash_spec::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh, empty folder under the system temp folder.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("whiplash-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn seed_figures() -> Vec<Figure> {
    figures_of(&model(), &SolverOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}
/// The seed paper's figures of `model`: their plan, one run of each variant, the drawing.
fn figures_of(
    model: &Model,
    options: &SolverOptions,
) -> Result<Vec<figures::Figure>, figures::FigureError> {
    let plan = figures::SeedFigures::plan(model)?;
    let runs = whiplash::study::simulate_each(plan.models(), options)?;
    plan.draw(&runs)
}

/// Every element opened is closed in order; returns the names of the elements seen.
fn check_tags(svg: &str) -> Vec<String> {
    let mut stack: Vec<String> = Vec::new();
    let mut seen = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find('<') {
        let end = rest[start..].find('>').expect("a tag is not closed") + start;
        let tag = &rest[start + 1..end];
        rest = &rest[end + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            let open = stack
                .pop()
                .unwrap_or_else(|| panic!("</{name}> closes nothing"));
            assert_eq!(open, name.trim(), "</{name}> closes <{open}>");
        } else {
            let name: String = tag
                .chars()
                .take_while(|c| !c.is_whitespace() && *c != '/')
                .collect();
            assert!(!name.is_empty(), "empty tag <{tag}>");
            seen.push(name.clone());
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
    }
    assert!(stack.is_empty(), "unclosed elements {stack:?}");
    seen
}

/// The text of every `<text>` element.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|s| {
            let body = &s[s.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// The points of every `<polyline>`, in drawing order (pixels).
fn polylines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polyline")
        .skip(1)
        .map(|s| {
            let points = &s[s.find("points=\"").expect("a polyline without points") + 8..];
            points[..points.find('"').unwrap()]
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect()
}

#[test]
fn figures_writes_ten_well_formed_svgs() {
    let figures = seed_figures();
    let dir = temp_dir("figures");
    let written = figures::write_figures(&dir, &figures).unwrap();
    assert_eq!(written.len(), FILES.len());

    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, FILES, "the folder holds exactly the ten figures");

    for (figure, file) in figures.iter().zip(FILES) {
        assert_eq!(figure.file_name, file);
        let svg = std::fs::read_to_string(dir.join(file)).unwrap();
        assert_eq!(svg, figure.svg);
        assert!(svg.starts_with("<svg"), "{file} does not start with <svg");
        assert!(
            svg.trim_end().ends_with("</svg>"),
            "{file} does not end with </svg>"
        );
        let elements = check_tags(&svg);
        assert_eq!(elements.iter().filter(|e| *e == "svg").count(), 1);
        assert!(
            elements.iter().any(|e| e == "polyline"),
            "{file} draws no curve"
        );

        // Title and axis labels as set, drawn as text; the number in the title is the file's.
        let number: u32 = file[3..5].parse().unwrap();
        assert!(
            figure.title.starts_with(&format!("Figure {number}: ")),
            "{file}: {}",
            figure.title
        );
        let texts = texts(&svg);
        for wanted in [&figure.title, &figure.x_label, &figure.y_label] {
            assert!(
                texts.iter().any(|t| t == wanted),
                "{file} has no text `{wanted}` among {texts:?}"
            );
        }
        // Every label has a unit in parentheses.
        for label in [&figure.x_label, &figure.y_label] {
            assert!(
                label.contains('(') && label.contains(')'),
                "{file}: `{label}`"
            );
        }
    }

    // The comparisons have one legend entry per variant.
    let legend = |i: usize| texts(&figures[i].svg);
    for kmh in [10, 15, 20, 25, 30] {
        assert!(legend(5).contains(&format!("Δv = {kmh} km/h")));
    }
    for a in ["1.0", "1.1", "1.2"] {
        assert!(legend(6).contains(&format!("awareness {a}")));
    }
    for i in [7, 8] {
        assert!(legend(i).contains(&"with head restraint".to_string()));
        assert!(legend(i).contains(&"without head restraint".to_string()));
    }
    for cm in [2, 4, 8, 12, 16] {
        assert!(legend(9).contains(&format!("backset {cm} cm")));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// P_0 = 0, P_i = P_{i−1} + L_i·(sin θ_i, cos θ_i) with the seed paper's Table 1 lengths
/// and Table 2 angles.
fn card_initial_pivots() -> Vec<(f64, f64)> {
    let lengths = [0.1000, 0.0375, 0.0951, 0.0503];
    let angles_deg: [f64; 4] = [20.0, 16.0, 3.0, 33.0];
    let mut pivots = vec![(0.0, 0.0)];
    for (l, a) in lengths.iter().zip(angles_deg) {
        let (x, y) = *pivots.last().unwrap();
        let a = a.to_radians();
        pivots.push((x + l * a.sin(), y + l * a.cos()));
    }
    pivots
}

#[test]
fn posture_figure_starts_at_the_initial_posture() {
    let model = model();
    let expected = card_initial_pivots();
    // Model card section 4: x_HR = x_P4(0) − r_head − backset, head CG at P4.
    let expected_hr = expected[4].0 - 0.10 - 0.08;

    let prepared = whiplash::equations::Prepared::new(model.clone(), true).unwrap();
    let sim = whiplash::simulate::simulate(&prepared, &SolverOptions::default()).unwrap();
    let postures = figures::postures_at(&model, &sim, &figures::POSTURE_TIMES).unwrap();
    assert_eq!(postures.len(), 7);
    assert_eq!(postures[0].t, 0.0);
    assert_eq!(postures[6].t, 0.150);
    assert_eq!(postures[0].pivots.len(), 5);
    for (got, want) in postures[0].pivots.iter().zip(&expected) {
        assert!(
            (got.0 - want.0).abs() < 1e-12 && (got.1 - want.1).abs() < 1e-12,
            "pivot {got:?} vs {want:?}"
        );
    }
    let head = postures[0].head_cg.unwrap();
    assert!((head.0 - expected[4].0).abs() < 1e-12 && (head.1 - expected[4].1).abs() < 1e-12);
    let x_hr = figures::head_restraint_plane(&model, &sim).unwrap();
    assert!(
        (x_hr - expected_hr).abs() < 1e-12,
        "{x_hr} vs {expected_hr}"
    );
    // The posture moves: by 100 ms the head is well behind where it started.
    assert!(postures[4].head_cg.unwrap().0 < head.0 - 0.05);

    // In the drawn figure the first five-point polyline is the spine at t = 0: an image of
    // the expected pivots under one scale for x and y (pixels are whole numbers).
    let figure = &seed_figures()[0];
    assert_eq!(figure.file_name, "fig02_s_shape.svg");
    let lines = polylines(&figure.svg);
    let spines: Vec<&Vec<(f64, f64)>> = lines.iter().filter(|l| l.len() == 5).collect();
    assert_eq!(spines.len(), 7, "one spine per snapshot");
    let drawn = spines[0];
    let (p0, p4) = (drawn[0], drawn[4]);
    let sx = (p4.0 - p0.0) / (expected[4].0 - expected[0].0);
    let sy = (p4.1 - p0.1) / (expected[4].1 - expected[0].1);
    assert!(sx > 0.0 && sy < 0.0, "x to the right, y up: {sx} {sy}");
    assert!(
        (sx + sy).abs() / sx < 0.02,
        "equal axis scaling: {sx} px/m in x, {} px/m in y",
        -sy
    );
    for (d, e) in drawn.iter().zip(&expected) {
        let (x, y) = (p0.0 + sx * e.0, p0.1 + sy * e.1);
        assert!(
            (d.0 - x).abs() <= 1.5 && (d.1 - y).abs() <= 1.5,
            "drawn {d:?}, expected ({x}, {y})"
        );
    }
    // The head restraint plane is a vertical two-point line at x_HR.
    let x_pixel = p0.0 + sx * expected_hr;
    assert!(
        lines
            .iter()
            .any(|l| l.len() == 2 && l[0].0 == l[1].0 && (l[0].0 - x_pixel).abs() <= 1.5),
        "no vertical line at x_HR = {expected_hr} m (pixel {x_pixel})"
    );
}

#[test]
fn a_failed_set_leaves_no_files() {
    // No head restraint: figures 9–11 cannot be made, so no figure is made.
    let mut model = model();
    model.head_restraint = None;
    let error = figures_of(&model, &SolverOptions::default()).unwrap_err();
    assert!(
        error.to_string().contains("no head restraint"),
        "unclear error: {error}"
    );

    // A folder in the way of one file: the write fails before any file is renamed.
    let figures = seed_figures();
    let dir = temp_dir("figures-blocked");
    std::fs::create_dir_all(dir.join("fig05_oc_moment.svg").join("inside")).unwrap();
    assert!(figures::write_figures(&dir, &figures).is_err());
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["fig05_oc_moment.svg"], "left behind: {names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
