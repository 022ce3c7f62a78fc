//! Curves from a CSV file: a time column and value columns, each header with an optional
//! unit in brackets; the product's own `channels.csv` among them.

use std::path::Path;

use whiplash_spec::Dimension;
use whiplash_spec::limits::MAX_DATA_BYTES;

use super::units::{Unit, si_unit};
use super::{Curve, Select, listed, read_bytes};
use crate::measured::MeasuredError;

/// The unit of the product channel `name` (`docs/outputs.md`), for a column without one: the
/// unit that a compiled model's channel of that name carries.
fn product_unit(name: &str) -> Option<String> {
    crate::equations::registry::channel(name).map(|c| c.unit)
}

/// A header `name [unit]` split into its name and its unit.
fn split_header(header: &str) -> (String, Option<String>) {
    let header = header.trim();
    let unit = header
        .rfind('[')
        .and_then(|open| Some((open, header[open + 1..].strip_suffix(']')?)));
    match unit {
        Some((open, inner)) => (
            header[..open].trim().to_string(),
            Some(inner.trim().to_string()),
        ),
        None => (header.to_string(), None),
    }
}

fn csv_error(file: &str, error: ::csv::Error) -> MeasuredError {
    let line = |pos: Option<&::csv::Position>| pos.map_or(1, ::csv::Position::line);
    match error.kind() {
        ::csv::ErrorKind::UnequalLengths {
            pos,
            expected_len,
            len,
        } => MeasuredError::Csv {
            file: file.to_string(),
            line: line(pos.as_ref()),
            reason: format!(
                "{len} field{} where the header has {expected_len}",
                if *len == 1 { "" } else { "s" }
            ),
        },
        ::csv::ErrorKind::Utf8 { pos, .. } => MeasuredError::Csv {
            file: file.to_string(),
            line: line(pos.as_ref()),
            reason: "not UTF-8 text".to_string(),
        },
        _ => MeasuredError::Csv {
            file: file.to_string(),
            line: error.position().map_or(1, ::csv::Position::line),
            reason: error.to_string(),
        },
    }
}

/// The curves `select` names from the CSV file at `path`.
pub(super) fn read(path: &Path, select: Select<'_>) -> Result<Vec<Curve>, MeasuredError> {
    let file = path.display().to_string();
    let bytes = read_bytes(path, MAX_DATA_BYTES)?;
    let mut reader = ::csv::ReaderBuilder::new()
        .trim(::csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(bytes.as_slice());
    let header_record = reader.headers().map_err(|e| csv_error(&file, e))?.clone();
    let headers: Vec<(String, Option<String>)> = header_record.iter().map(split_header).collect();
    if headers.is_empty() || headers == [(String::new(), None)] {
        return Err(MeasuredError::Empty { file });
    }
    let names: Vec<&str> = headers.iter().map(|(n, _)| n.as_str()).collect();
    for (i, name) in names.iter().enumerate() {
        if name.is_empty() {
            return Err(MeasuredError::UnnamedColumn { file, index: i + 1 });
        }
        if names[..i].contains(name) {
            return Err(MeasuredError::DuplicateColumn {
                file,
                column: name.to_string(),
            });
        }
    }
    let Some(time) = names
        .iter()
        .position(|n| n.eq_ignore_ascii_case("t") || n.eq_ignore_ascii_case("time"))
    else {
        // A spreadsheet saved with `;` (or tab) separators reads as one column.
        let separator = [(';', ";"), ('\t', "\\t"), ('|', "|")]
            .into_iter()
            .find(|(c, _)| header_record.len() == 1 && header_record[0].contains(*c));
        if let Some((_, shown)) = separator {
            return Err(MeasuredError::Separator {
                file,
                header: header_record[0].to_string(),
                separator: shown.to_string(),
            });
        }
        return Err(MeasuredError::NoTimeColumn {
            file,
            columns: listed(&names),
        });
    };
    let value_columns: Vec<usize> = (0..names.len()).filter(|&i| i != time).collect();
    let value_names: Vec<&str> = value_columns.iter().map(|&i| names[i]).collect();
    let (chosen, expected) = match select {
        Select::All => (value_columns.clone(), &[][..]),
        Select::One { column, expected } => {
            let index = match column {
                Some(column) => names
                    .iter()
                    .position(|n| *n == column && *n != names[time])
                    .ok_or_else(|| MeasuredError::NoColumn {
                        file: file.clone(),
                        column: column.to_string(),
                        columns: listed(&value_names),
                    })?,
                None => match value_columns.as_slice() {
                    [only] => *only,
                    _ => {
                        return Err(MeasuredError::Choose {
                            file,
                            choices: listed(&value_names),
                        });
                    }
                },
            };
            (vec![index], expected)
        }
    };
    if chosen.is_empty() {
        return Err(MeasuredError::NoValueColumn { file });
    }

    let unit_of = |i: usize, expected: &[Dimension]| -> Result<Unit, MeasuredError> {
        let (name, written) = &headers[i];
        let unit_error = |reason| MeasuredError::Unit {
            file: file.clone(),
            column: format!("column `{name}`"),
            reason,
        };
        match (written, product_unit(name), expected) {
            (Some(written), _, _) => Unit::read_among(written, expected).map_err(unit_error),
            (None, Some(unit), _) => Unit::read_among(&unit, expected).map_err(unit_error),
            (None, None, [expected]) => Ok(Unit::si(*expected)),
            (None, None, _) => Err(MeasuredError::NoUnit {
                file: file.clone(),
                column: name.clone(),
            }),
        }
    };
    let time_unit = match &headers[time].1 {
        Some(_) => unit_of(time, &[Dimension::TIME])?,
        None => Unit::si(Dimension::TIME),
    };
    let units = chosen
        .iter()
        .map(|&i| unit_of(i, expected))
        .collect::<Result<Vec<_>, _>>()?;

    let mut t: Vec<f64> = Vec::new();
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); chosen.len()];
    let mut previous = String::new();
    for record in reader.records() {
        let record = record.map_err(|e| csv_error(&file, e))?;
        let line = record.position().map_or(0, ::csv::Position::line);
        let not_a_number = |i: usize| MeasuredError::NotANumber {
            file: file.clone(),
            line,
            column: format!("column `{}`", names[i]),
            text: record[i].to_string(),
        };
        let time_value = time_unit
            .value(&record[time])
            .ok_or_else(|| not_a_number(time))?;
        if t.last().is_some_and(|&last| time_value <= last) {
            return Err(MeasuredError::TimeNotIncreasing {
                file: file.clone(),
                line,
                column: format!("column `{}`", names[time]),
                text: record[time].to_string(),
                previous,
            });
        }
        t.push(time_value);
        previous = record[time].to_string();
        for ((column, &i), unit) in values.iter_mut().zip(&chosen).zip(&units) {
            column.push(unit.value(&record[i]).ok_or_else(|| not_a_number(i))?);
        }
    }
    if t.is_empty() {
        return Err(MeasuredError::NoRows { file });
    }
    Ok(chosen
        .iter()
        .zip(units)
        .zip(values)
        .map(|((&i, unit), values)| Curve {
            name: names[i].to_string(),
            unit: si_unit(unit.dimension),
            t: t.clone(),
            values,
            source: format!("{file} column `{}`", names[i]),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measured::{read_curve, read_curves};
    use std::path::PathBuf;

    fn file(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn units_in_brackets_convert_to_si() {
        let dir = tempfile::tempdir().unwrap();
        let path = file(
            &dir,
            "sled.csv",
            "# a sled test\ntime [ms], force [kN], T1 accel [g], head_ang_acc [rad/s^2]\n\
             0, 0.5, 0, 10\n0.1, 1.25, 2, -20\n\n0.2, -0.004, 1.5e1, 0\n",
        );
        let force = read_curve(&path, Some("force"), None).unwrap();
        assert_eq!(force.t, [0.0, 1e-4, 2e-4]);
        assert_eq!(force.values, [500.0, 1250.0, -4.0]);
        assert_eq!(force.unit, "N");
        assert_eq!(force.source, format!("{} column `force`", path.display()));
        let accel = read_curve(&path, Some("T1 accel"), Some(Dimension::ACCELERATION)).unwrap();
        assert_eq!(accel.values, [0.0, 2.0 * 9.81, 15.0 * 9.81]);
        assert_eq!(accel.unit, "m/s^2");
        let aa = read_curve(&path, Some("head_ang_acc"), None).unwrap();
        assert_eq!(aa.unit, "rad/s^2");
        assert_eq!(aa.values, [10.0, -20.0, 0.0]);
    }

    #[test]
    fn a_spreadsheet_export_reads_too() {
        let dir = tempfile::tempdir().unwrap();
        // A byte order mark, CRLF line ends, quoted fields and spaces around them.
        let path = file(
            &dir,
            "excel.csv",
            "\u{feff}Time [ms],\"Force, upper [N]\"\r\n 0 , 1 \r\n\"0.5\",2\r\n",
        );
        let curve = read_curve(&path, Some("Force, upper"), None).unwrap();
        assert_eq!((curve.t, curve.values), (vec![0.0, 5e-4], vec![1.0, 2.0]));
    }

    #[test]
    fn a_column_without_a_unit_is_si_of_the_expected_dimension_or_the_products_unit() {
        let dir = tempfile::tempdir().unwrap();
        // As `channels.csv` writes it: `t` in s, every channel in its unit of docs/outputs.md.
        let path = file(
            &dir,
            "channels.csv",
            "t,theta_thoracic,moment_oc,hr_contact,pulse\n0,20,1.5,0,0\n0.0001,21,1.25,1,0.5\n",
        );
        let curves = read_curves(&path).unwrap();
        let names: Vec<&str> = curves.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            ["theta_thoracic", "moment_oc", "hr_contact", "pulse"]
        );
        let units: Vec<&str> = curves.iter().map(|c| c.unit.as_str()).collect();
        assert_eq!(units, ["rad", "N*m", "1", "m/s^2"]);
        assert_eq!(curves[0].values, [20f64.to_radians(), 21f64.to_radians()]);
        assert_eq!(curves[0].t, [0.0, 1e-4]);
        let plain = file(&dir, "plain.csv", "t,x\n0,3\n1,4\n");
        let x = read_curve(&plain, None, Some(Dimension::FORCE)).unwrap();
        assert_eq!((x.values, x.unit.as_str()), (vec![3.0, 4.0], "N"));
    }

    #[test]
    fn the_product_units_are_those_of_every_compiled_channel() {
        for compiled in crate::equations::registry::MODELS {
            let model = crate::equations::compiled_model(compiled).unwrap();
            let prepared = crate::equations::Prepared::new(model, true).unwrap();
            let channels = &prepared.dynamics.layout().channels;
            assert_eq!(&(compiled.channels)(), channels, "{}", compiled.name);
            for channel in channels {
                // one unit per kind
                let same = channels.iter().find(|c| c.kind == channel.kind).unwrap();
                assert_eq!(channel.unit, same.unit, "{}", channel.name);
                assert_eq!(
                    product_unit(&channel.name).as_deref(),
                    Some(channel.unit.as_str()),
                    "{}: {}",
                    compiled.name,
                    channel.name
                );
            }
        }
        assert_eq!(product_unit("no_such_channel"), None);
    }

    /// Each bad input, with its one message naming the file and the column.
    #[test]
    fn bad_input_is_one_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let acc = Some(Dimension::ACCELERATION);
        // `None`: `read_curves`; `Some((column, expected))`: `read_curve`.
        type Call<'a> = Option<(Option<&'a str>, Option<Dimension>)>;
        let cases: &[(&str, &str, Call, &str)] = &[
            (
                "no-time.csv",
                "x [N],y [N]\n1,2\n",
                None,
                "no-time.csv: no time column `t` or `time` (as in `t [s]`, `time [ms]`); \
                 the columns are `x`, `y`",
            ),
            (
                "semicolons.csv",
                "time [ms];sled [g]\n0;0\n0,1;1\n",
                None,
                "semicolons.csv: the header `time [ms];sled [g]` is one column: columns are \
                 separated by `,`, and this file separates them by `;`",
            ),
            (
                "tabs.csv",
                "t\tf [N]\n0\t1\n",
                None,
                "tabs.csv: the header `t\tf [N]` is one column: columns are separated by `,`, \
                 and this file separates them by `\\t`",
            ),
            (
                "backwards.csv",
                "t [ms],f [N]\n0,1\n2,1\n1,1\n",
                None,
                "backwards.csv:4: column `t`: `1` does not come after `2`: the time must \
                 increase from row to row",
            ),
            (
                "repeated.csv",
                "t,f [N]\n0,1\n0,1\n",
                None,
                "repeated.csv:3: column `t`: `0` does not come after `0`: the time must \
                 increase from row to row",
            ),
            (
                "text.csv",
                "t,f [N]\n0,1\n0.1,one\n",
                Some((Some("f"), None)),
                "text.csv:3: column `f`: `one` is not a number",
            ),
            (
                "nan.csv",
                "t,f [N]\n0,NaN\n",
                None,
                "nan.csv:2: column `f`: `NaN` is not a number",
            ),
            (
                "bad-time.csv",
                "t,f [N]\n0,1\n1 s,1\n",
                None,
                "bad-time.csv:3: column `t`: `1 s` is not a number",
            ),
            (
                "wrong-unit.csv",
                "t,T1 accel [kN]\n0,1\n",
                Some((Some("T1 accel"), acc)),
                "wrong-unit.csv: column `T1 accel`: `kN` is a force (N), expected an \
                 acceleration (m/s^2)",
            ),
            (
                "hertz.csv",
                "t [Hz],f [N]\n0,1\n",
                None,
                "hertz.csv: column `t`: `Hz` is a frequency (Hz), expected a time (s)",
            ),
            (
                "gram.csv",
                "t,a [g]\n0,1\n",
                None,
                "gram.csv: column `a`: `g` is ambiguous: the gram in the model language, one \
                 g only where an acceleration is expected; write `gn` for one g (9.81 m/s^2)",
            ),
            (
                "unknown-unit.csv",
                "t,f [lbf]\n0,1\n",
                None,
                "unknown-unit.csv: column `f`: unknown unit `lbf` (known: m, cm, mm, km, kg, \
                 g, t, s, ms, min, h, Hz, kHz, rad, deg, N, kN, gn)",
            ),
            (
                "no-unit.csv",
                "t,f\n0,1\n",
                None,
                "no-unit.csv: column `f` has no unit: write it in brackets (`f [N]`) or read \
                 the column with an expected dimension",
            ),
            (
                "missing.csv",
                "t,a [N],b [N]\n0,1,2\n",
                Some((Some("c"), None)),
                "missing.csv: no column `c`; the columns are `a`, `b`",
            ),
            (
                "which.csv",
                "t,a [N],b [N]\n0,1,2\n",
                Some((None, None)),
                "which.csv: name one of `a`, `b`",
            ),
            (
                "header-only.csv",
                "t,f [N]\n# no data\n",
                None,
                "header-only.csv: no data rows below the header",
            ),
            ("empty.csv", "", None, "empty.csv: the file is empty"),
            (
                "time-only.csv",
                "t\n0\n",
                None,
                "time-only.csv: no value column besides the time column",
            ),
            (
                "ragged.csv",
                "t,f [N]\n0,1\n1\n",
                None,
                "ragged.csv:3: 1 field where the header has 2",
            ),
            (
                "twice.csv",
                "t,f [N],f [kN]\n0,1,2\n",
                None,
                "twice.csv: column `f` appears twice",
            ),
            (
                "unnamed.csv",
                "t,,f [N]\n0,1,2\n",
                None,
                "unnamed.csv: column 2 has no name",
            ),
        ];
        for (name, text, call, message) in cases {
            let path = file(&dir, name, text);
            let error = match call {
                None => read_curves(&path).unwrap_err(),
                Some((column, expected)) => read_curve(&path, *column, *expected).unwrap_err(),
            };
            let message = format!("{}/{message}", dir.path().display());
            assert_eq!(error.to_string(), message);
        }
        let absent = dir.path().join("absent.csv");
        let error = read_curves(&absent).unwrap_err().to_string();
        assert!(
            error.starts_with(&format!("cannot read {}: ", absent.display())),
            "{error}"
        );
    }
}
