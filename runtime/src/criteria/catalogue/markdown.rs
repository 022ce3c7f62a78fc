//! The catalogue's tables in `docs/outputs.md`, generated from its entries.

use super::{Against, CATALOGUE, Envelope, PEAKS, Place, limits};

/// The markdown tables of `docs/outputs.md` that are the catalogue's, by the name of their
/// marker (`<!-- catalogue: NAME -->`).
pub fn markdown(name: &str) -> Option<String> {
    let mut out = String::new();
    let row = |out: &mut String, cells: &[String]| {
        // a bar inside a cell (an absolute value) would end it
        let cells: Vec<String> = cells.iter().map(|c| c.replace('|', "\\|")).collect();
        out.push_str("| ");
        out.push_str(&cells.join(" | "));
        out.push_str(" |\n");
    };
    let code = |s: &str| format!("`{s}`");
    let unit_cell = |u: &str| if u.is_empty() { String::new() } else { code(u) };
    match name {
        "criteria" => {
            row(
                &mut out,
                &[
                    "output",
                    "unit",
                    "window",
                    "series",
                    "derivative",
                    "thresholds",
                    "meaning",
                ]
                .map(String::from),
            );
            row(&mut out, &["---"; 7].map(String::from));
            for e in CATALOGUE {
                let thresholds: Vec<String> = e.limits.iter().map(|l| code(l.name)).collect();
                row(
                    &mut out,
                    &[
                        code(&e.output()),
                        unit_cell(e.output_unit()),
                        e.window.describe(),
                        e.series.map_or(String::new(), |s| s.formula.to_string()),
                        e.envelope.describe().to_string(),
                        thresholds.join(", "),
                        e.description.to_string(),
                    ],
                );
            }
        }
        "summary" => {
            row(&mut out, &["key", "unit", "meaning"].map(String::from));
            row(&mut out, &["---"; 3].map(String::from));
            for e in CATALOGUE.iter().filter(|e| e.place == Place::Criteria) {
                if e.fields.is_empty() {
                    row(
                        &mut out,
                        &[code(e.key), unit_cell(e.unit), e.description.to_string()],
                    );
                }
                for f in e.fields {
                    row(
                        &mut out,
                        &[
                            code(&format!("{}.{}", e.key, f.key)),
                            unit_cell(f.unit),
                            f.description.to_string(),
                        ],
                    );
                }
            }
        }
        "thresholds" => {
            row(
                &mut out,
                &[
                    "`name`",
                    "`measured`",
                    "`value`",
                    "`higher_performance_limit`",
                    "`unit`",
                    "source",
                ]
                .map(String::from),
            );
            row(&mut out, &["---"; 6].map(String::from));
            for (e, l) in limits() {
                let measured = match l.against {
                    Against::Value => code(&e.output()),
                    Against::Own { what, .. } => what.to_string(),
                };
                row(
                    &mut out,
                    &[
                        code(l.name),
                        measured,
                        l.value.to_string(),
                        l.higher_performance
                            .map_or(String::new(), |v| v.to_string()),
                        code(l.unit(e)),
                        l.source.to_string(),
                    ],
                );
            }
        }
        "sweep" => {
            row(&mut out, &["column", "unit", "meaning"].map(String::from));
            row(&mut out, &["---"; 3].map(String::from));
            for e in CATALOGUE {
                let descriptions: Vec<&str> = if e.fields.is_empty() {
                    vec![e.description]
                } else {
                    e.fields.iter().map(|f| f.description).collect()
                };
                for ((column, unit), description) in e.columns().into_iter().zip(descriptions) {
                    row(
                        &mut out,
                        &[code(&column), unit_cell(unit), description.to_string()],
                    );
                }
            }
            for p in PEAKS {
                row(
                    &mut out,
                    &[
                        code(&format!("<channel>_{}", p.key)),
                        if p.time {
                            code("s")
                        } else {
                            "the channel's".into()
                        },
                        format!("{}, for every published channel", p.description),
                    ],
                );
            }
        }
        "sensitivity" => {
            row(
                &mut out,
                &["output", "unit", "derivative"].map(String::from),
            );
            row(&mut out, &["---"; 3].map(String::from));
            for e in CATALOGUE
                .iter()
                .filter(|e| e.envelope != Envelope::NotDifferentiated)
            {
                row(
                    &mut out,
                    &[
                        code(&e.output()),
                        unit_cell(e.output_unit()),
                        e.envelope.describe().into(),
                    ],
                );
            }
            for p in PEAKS
                .iter()
                .filter(|p| p.envelope != Envelope::NotDifferentiated)
            {
                row(
                    &mut out,
                    &[
                        code(&format!("<channel>.{}", p.key)),
                        "the channel's".into(),
                        format!(
                            "{}, for every published channel but the flags",
                            p.envelope.describe()
                        ),
                    ],
                );
            }
        }
        _ => return None,
    }
    Some(out)
}

/// The names of the tables [`markdown`] makes.
pub const MARKDOWN_TABLES: [&str; 5] =
    ["criteria", "summary", "thresholds", "sweep", "sensitivity"];
