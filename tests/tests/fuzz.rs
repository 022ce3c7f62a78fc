//! No input makes the model checker panic: arbitrary text, YAML-shaped token soup and
//! mutations of the four-segment model, of the joint laws' model and of the muscle-pendulum
//! all give a model or diagnostics.

use proptest::prelude::*;
use proptest::sample::Index;

const FOUR_SEGMENT: &str = include_str!("../../model-spec/models/four-segment.yaml");
/// One pivot of each joint law: a smooth table, a damping factor, a range of motion.
const JOINT_LAWS: &str = include_str!("../models/joint-laws.yaml");
/// One muscle from the seat to a rod.
const MUSCLE_PENDULUM: &str = include_str!("../../model-spec/models/muscle-pendulum.yaml");

/// Check `text`; a panic fails the test, any `Result` passes it.
fn check(text: &str) {
    let result = whiplash_spec::parse(text, "fuzz.yaml");
    if let Err(error) = result {
        // Diagnostics always have a place.
        for diagnostic in error.diagnostics() {
            assert!(diagnostic.line > 0 && diagnostic.column > 0, "{diagnostic}");
        }
        let _ = error.to_string();
    }
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 500,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// Replacements for a number in the model text.
const NUMBERS: &[&str] = &[
    ".nan",
    "-.inf",
    ".inf",
    "-1",
    "0",
    "-0",
    "1e400",
    "1e-400",
    "1.2.3",
    "1e99999999999",
    "~",
    "''",
    "[]",
    "{}",
    "9223372036854775808",
    "-9223372036854775809",
    "0x10",
    "1_000",
];

/// Replacements for a unit in the model text.
const UNITS: &[&str] = &[
    "",
    "furlong",
    "kg^200",
    "m^127*m",
    "s/m^-128",
    "m^-128",
    "gn^99",
    "min^-20",
    "deg^127*rad^-126",
    "m/s/s",
    "**",
    "^",
    "m^",
    "^2",
    "/",
    "*m",
    "N*m*s/rad*rad",
    "km/h",
    "kg*m^2",
    "uniform rod",
    "µm",
    "m²",
];

/// One edit of the model text.
#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapLines(Index, Index),
    ReplaceLine(Index, String),
    DeleteChar(Index),
    InsertChar(Index, char),
    ReplaceNumber(Index, Index),
    ReplaceUnit(Index, Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<Index>().prop_map(Mutation::DeleteLine),
        any::<Index>().prop_map(Mutation::DuplicateLine),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (any::<Index>(), "[ -~]{0,30}").prop_map(|(i, s)| Mutation::ReplaceLine(i, s)),
        any::<Index>().prop_map(Mutation::DeleteChar),
        (
            any::<Index>(),
            prop::sample::select(vec![
                ':', '-', ' ', '\t', '{', '[', '#', '*', '&', '"', '\n'
            ])
        )
            .prop_map(|(i, c)| Mutation::InsertChar(i, c)),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::ReplaceNumber(a, b)),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::ReplaceUnit(a, b)),
    ]
}

/// Byte ranges `(start, end)` in a text.
type Spans = Vec<(usize, usize)>;

/// Byte ranges of the decimal numbers in `text` and of the unit words that follow them.
fn numbers_and_units(text: &str) -> (Spans, Spans) {
    let bytes = text.as_bytes();
    let (mut numbers, mut units) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < bytes.len() {
        let starts_number = bytes[i].is_ascii_digit()
            && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
        if !starts_number {
            i += 1;
            continue;
        }
        let start = if i > 0 && bytes[i - 1] == b'-' {
            i - 1
        } else {
            i
        };
        while i < bytes.len() && (bytes[i].is_ascii_digit() || b".eE-".contains(&bytes[i])) {
            i += 1;
        }
        numbers.push((start, i));
        let unit_start = i + usize::from(bytes.get(i) == Some(&b' '));
        let mut j = unit_start;
        while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || b"*/^-".contains(&bytes[j])) {
            j += 1;
        }
        if j > unit_start && bytes[unit_start].is_ascii_alphabetic() {
            units.push((unit_start, j));
        }
        i = j.max(i);
    }
    (numbers, units)
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut text = text.to_string();
    for m in mutations {
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        match m {
            Mutation::DeleteLine(i) if !lines.is_empty() => {
                lines.remove(i.index(lines.len()));
            }
            Mutation::DuplicateLine(i) if !lines.is_empty() => {
                let i = i.index(lines.len());
                lines.insert(i, lines[i].clone());
            }
            Mutation::SwapLines(a, b) if !lines.is_empty() => {
                let (a, b) = (a.index(lines.len()), b.index(lines.len()));
                lines.swap(a, b);
            }
            Mutation::ReplaceLine(i, s) if !lines.is_empty() => {
                let i = i.index(lines.len());
                lines[i] = s.clone();
            }
            Mutation::DeleteChar(i) if !text.is_empty() => {
                let (at, _) = text
                    .char_indices()
                    .nth(i.index(text.chars().count()))
                    .unwrap();
                text.remove(at);
                continue;
            }
            Mutation::InsertChar(i, c) => {
                let at = text
                    .char_indices()
                    .nth(i.index(text.chars().count() + 1))
                    .map_or(text.len(), |(at, _)| at);
                text.insert(at, *c);
                continue;
            }
            Mutation::ReplaceNumber(which, with) => {
                let (numbers, _) = numbers_and_units(&text);
                if !numbers.is_empty() {
                    let (start, end) = numbers[which.index(numbers.len())];
                    text.replace_range(start..end, NUMBERS[with.index(NUMBERS.len())]);
                }
                continue;
            }
            Mutation::ReplaceUnit(which, with) => {
                let (_, units) = numbers_and_units(&text);
                if !units.is_empty() {
                    let (start, end) = units[which.index(units.len())];
                    text.replace_range(start..end, UNITS[with.index(UNITS.len())]);
                }
                continue;
            }
            _ => continue,
        }
        text = lines.join("\n");
        text.push('\n');
    }
    text
}

/// YAML-shaped fragments, so that random text reaches the schema and the checks.
const TOKENS: &[&str] = &[
    "\n",
    "\n  ",
    "\n    ",
    "- ",
    ": ",
    "{",
    "}",
    "[",
    "]",
    ", ",
    "links:",
    "pivots:",
    "bodies:",
    "pulse:",
    "half_sine:",
    "table:",
    "points:",
    "csv: x.csv",
    "name: a",
    "name: b",
    "below: seat",
    "below: a",
    "above: a",
    "above: b",
    "mass: 1 kg",
    "length: 10 cm",
    "inertia: uniform rod",
    "angle: 20 deg",
    "spring:",
    "flexion: 10",
    "extension: 20",
    "smooth_table:",
    "damping_factor:",
    "range_of_motion:",
    "limit: 5 deg",
    "moment: -1",
    "scale: 0",
    "delta_v: 20 km/h",
    "duration: 100 ms",
    "head_restraint:",
    "body: h",
    "link: b",
    "backset: -1 cm",
    "muscles:",
    "muscle_groups:",
    "origin: { on: seat }",
    "insertion: { on: b, along: 5 cm }",
    "on: a",
    "group: a",
    "excitation:",
    "constant: 0.5",
    "feedback: { channel: phi_a, gain: 1, delay: 10 ms }",
    "channel: head_rotation",
    "tendon_slack_length: 1 cm",
    "&x ",
    "*x",
    "<<: ",
    "!!str ",
    ".nan",
    "1e400",
    "-0",
    "'",
    "\"",
    "#",
    "---",
    "...",
    "? ",
    "|",
    ">",
];

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_text_does_not_panic(text in any::<String>()) {
        check(&text);
    }

    #[test]
    fn token_soup_does_not_panic(tokens in prop::collection::vec(prop::sample::select(TOKENS), 0..60)) {
        check(&tokens.concat());
    }

    #[test]
    fn mutated_model_does_not_panic(mutations in prop::collection::vec(mutation(), 1..6)) {
        check(&apply(FOUR_SEGMENT, &mutations));
    }

    #[test]
    fn mutated_joint_laws_do_not_panic(mutations in prop::collection::vec(mutation(), 1..6)) {
        check(&apply(JOINT_LAWS, &mutations));
    }

    #[test]
    fn mutated_muscle_model_does_not_panic(mutations in prop::collection::vec(mutation(), 1..6)) {
        check(&apply(MUSCLE_PENDULUM, &mutations));
    }
}

/// The unmutated model passes, and the mutation helpers find its numbers and units.
#[test]
fn mutations_find_numbers_and_units() {
    assert!(whiplash_spec::parse(FOUR_SEGMENT, "four-segment.yaml").is_ok());
    let (numbers, units) = numbers_and_units(FOUR_SEGMENT);
    assert!(numbers.len() > 40, "{}", numbers.len());
    assert!(units.len() > 30, "{}", units.len());
    let units: Vec<&str> = units.iter().map(|&(a, b)| &FOUR_SEGMENT[a..b]).collect();
    assert!(
        units.contains(&"kg*m^2") && units.contains(&"km/h"),
        "{units:?}"
    );
    assert!(whiplash_spec::parse(JOINT_LAWS, "joint-laws.yaml").is_ok());
    let (numbers, units) = numbers_and_units(JOINT_LAWS);
    assert!(
        numbers.len() > 40 && units.len() > 30,
        "{numbers:?} {units:?}"
    );
}

/// Inputs that have broken YAML readers and unit parsers elsewhere.
#[test]
fn nasty_inputs_do_not_panic() {
    let deep = format!("links: {}{}", "[".repeat(5000), "]".repeat(5000));
    let deep_map = format!("links: {}{}", "{a: ".repeat(2000), "}".repeat(2000));
    // past the nesting limit by far: minutes to parse before it was checked first
    let deeper = format!("links: {}{}", "[".repeat(100_000), "]".repeat(100_000));
    let deeper_lines = format!("links:\n{}", "  [\n".repeat(100_000));
    let deeper_block = (1..200).fold(String::from("links:\n"), |s, i| {
        format!("{s}{}- \n", " ".repeat(i))
    });
    let laughs = (0..12).fold(
        String::from("a0: &a0 [x, x, x, x, x, x, x, x, x]\n"),
        |s, i| {
            let refs = vec![format!("*a{i}"); 9].join(", ");
            format!("{s}a{}: &a{} [{refs}]\n", i + 1, i + 1)
        },
    );
    let long_unit = FOUR_SEGMENT.replace(
        "angle: 20 deg",
        &format!("angle: '20 {}deg'", "deg^127*rad^-127*".repeat(200)),
    );
    let inputs = [
        String::new(),
        "\u{feff}".to_string(),
        "\0".to_string(),
        "---\n---\n".to_string(),
        "links: *nope".to_string(),
        "<<: {links: []}".to_string(),
        "? [a, b]\n: c".to_string(),
        "links:\n  - &l {name: a}\n  - <<: *l\n    mass: 1".to_string(),
        deep,
        deep_map,
        deeper,
        deeper_lines,
        deeper_block,
        laughs,
        long_unit,
        FOUR_SEGMENT.replace("angle: 20 deg", "angle: 1e999999999999 deg"),
        FOUR_SEGMENT.replace("angle: 20 deg", "angle: 20 m^-128"),
        FOUR_SEGMENT.replace("mass: 8.14 kg", "mass: 8.14 kg^127*kg"),
        FOUR_SEGMENT.replace("mass: 8.14 kg", "mass: 8.14 t^127"),
        FOUR_SEGMENT.replace("mass: 8.14 kg", "mass: !!binary aGVsbG8="),
        FOUR_SEGMENT.replace("half_sine:", "table:\n    csv: /dev/null\n  x:"),
        FOUR_SEGMENT.replace(
            "  half_sine:\n    delta_v: 20 km/h           # seed paper, section 3\n    duration: 100 ms\n",
            "  table: { csv: . }\n",
        ),
    ];
    for input in &inputs {
        check(input);
    }
}
