//! A measured motion of T1 (`scenario.t1_motion`): its samples from a file or inline, each
//! column's kind from its unit, and the checks every T1 motion passes however it is given
//! ([`T1Motion::from_columns`], which the runtime's `--t1-motion` uses too).

use super::Checker;
use crate::model::{T1Axes, T1Motion, T1Signal};
use crate::raw;
use crate::units::{Dimension, parse_quantity, unit_dimension};
use std::path::Path;

/// The column names a T1 motion reads when none are given: x, z and the rotation.
pub const DEFAULT_T1_COLUMNS: [&str; 3] = ["x", "z", "rot"];

/// A time within this of 0 s is the start (1 ns: far below any sample interval, above the
/// rounding of a time written in ms).
const START_TOLERANCE: f64 = 1e-9;

/// One column of a T1 motion as read: its name, the dimension its unit has, and its values
/// in SI.
#[derive(Clone, Debug, PartialEq)]
pub struct T1Column {
    /// The column's name as the file gives it (`t1_x_acc`).
    pub name: String,
    /// The dimension of its unit: a length or an acceleration for x and z, an angle for rot.
    pub dimension: Dimension,
    /// One value per sample time, in SI (m, m/s², rad).
    pub values: Vec<f64>,
}

/// Reads the file a model's `scenario.t1_motion.file` names: the model language reads no
/// data format but its pulse's two columns, so the caller that can read CSV files with units
/// and ISO-MME tests (the runtime) supplies this.
pub trait T1Files {
    /// The T1 motion in `file` (resolved against the YAML's folder; `written` is the file as
    /// the YAML writes it, for the motion's `source`), from the columns `columns` (x, z,
    /// rot), or why not: one lowercase clause naming the file and the column.
    fn read_t1_motion(
        &self,
        file: &Path,
        written: &str,
        columns: [&str; 3],
        axes: T1Axes,
    ) -> Result<T1Motion, String>;
}

impl T1Motion {
    /// A T1 motion from its columns as read: `t` the sample times (s) of the time column
    /// `time` (its name, when known, for messages), `columns` x, z and rot. The unit of x and z says what they are (a length is a
    /// displacement, an acceleration T1's acceleration relative to the ground); rot must be
    /// an angle. A displacement and the rotation are taken from the start: their first
    /// sample is subtracted. `Err` is why not, one lowercase clause naming the column.
    pub fn from_columns(
        source: &str,
        time: Option<&str>,
        t: Vec<f64>,
        columns: [T1Column; 3],
        axes: T1Axes,
    ) -> Result<T1Motion, String> {
        let [x, z, rot] = columns;
        let time = time.map_or(String::new(), |name| format!("column `{name}`: "));
        if t.len() < 2 {
            return Err(format!(
                "{time}a T1 motion needs at least two samples, got {}",
                t.len()
            ));
        }
        let mut t = t;
        if t.iter().any(|v| !v.is_finite()) {
            return Err(format!("{time}a time is not a finite number"));
        }
        if t[0].abs() > START_TOLERANCE {
            return Err(format!(
                "{time}the time starts at {} s, not at 0 (a T1 motion starts with \
                 the run)",
                t[0]
            ));
        }
        t[0] = 0.0;
        if let Some(k) = (1..t.len()).find(|&k| t[k] <= t[k - 1]) {
            return Err(format!(
                "{time}the time must increase strictly from sample to sample: {} s \
                 follows {} s (sample {})",
                t[k],
                t[k - 1],
                k + 1
            ));
        }
        for column in [&x, &z, &rot] {
            if column.values.len() != t.len() {
                return Err(format!(
                    "column `{}`: {} values for {} sample times",
                    column.name,
                    column.values.len(),
                    t.len()
                ));
            }
            if let Some(k) = column.values.iter().position(|v| !v.is_finite()) {
                return Err(format!(
                    "column `{}`: sample {} is not a finite number",
                    column.name,
                    k + 1
                ));
            }
            let implausible = column.values.iter().enumerate().find_map(|(k, &v)| {
                super::check_plausible(v, column.dimension)
                    .err()
                    .map(|why| (k, why))
            });
            if let Some((k, why)) = implausible {
                return Err(format!("column `{}`: sample {}: {why}", column.name, k + 1));
            }
        }
        let from_start = |values: Vec<f64>| {
            let first = values[0];
            values.into_iter().map(|v| v - first).collect::<Vec<f64>>()
        };
        let translation = |column: T1Column, along: &str| match column.dimension {
            Dimension::LENGTH => Ok(T1Signal::Displacement(from_start(column.values))),
            Dimension::ACCELERATION => Ok(T1Signal::Acceleration(column.values)),
            other => Err(format!(
                "column `{}`: T1's motion along {along} must be a length (a displacement, m) \
                 or an acceleration (m/s^2), but its unit is {}",
                column.name,
                other.describe()
            )),
        };
        if rot.dimension != Dimension::ANGLE {
            return Err(format!(
                "column `{}`: T1's rotation must be an angle (rad), but its unit is {}",
                rot.name,
                rot.dimension.describe()
            ));
        }
        let columns = [x.name.clone(), z.name.clone(), rot.name.clone()];
        Ok(T1Motion {
            source: source.to_string(),
            x: translation(x, "x")?,
            z: translation(z, "z")?,
            rot: from_start(rot.values),
            t,
            columns,
            axes,
        })
    }

    /// The time of the last sample (s), where a run it drives ends unless told otherwise.
    pub fn end(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }
}

impl Checker<'_> {
    /// `scenario.t1_motion`: a file read through the caller's [`T1Files`], or inline units
    /// and points.
    pub(super) fn t1_motion(&mut self, raw: &raw::T1Motion) -> Option<T1Motion> {
        const AT: &str = "scenario.t1_motion";
        let names = [
            raw.x.as_deref().unwrap_or(DEFAULT_T1_COLUMNS[0]),
            raw.z.as_deref().unwrap_or(DEFAULT_T1_COLUMNS[1]),
            raw.rot.as_deref().unwrap_or(DEFAULT_T1_COLUMNS[2]),
        ];
        let axes = match raw.axes.unwrap_or(raw::T1Axes::Ground) {
            raw::T1Axes::Ground => T1Axes::Ground,
            raw::T1Axes::T1 => T1Axes::T1,
        };
        match (&raw.file, &raw.units, &raw.points) {
            (Some(file), None, None) => {
                if raw.source.is_some() {
                    self.error(
                        &format!("{AT}.source"),
                        "`source` names inline samples; a file is its own source",
                    );
                    return None;
                }
                let Some(files) = self.files else {
                    self.error(
                        &format!("{AT}.file"),
                        format!(
                            "{file}: a T1 motion file is read by the whiplash command line and \
                             Python package, not by the model language alone"
                        ),
                    );
                    return None;
                };
                let path = match self.base_dir {
                    Some(dir) => dir.join(file),
                    None => Path::new(file).to_path_buf(),
                };
                match files.read_t1_motion(&path, file, names, axes) {
                    Ok(motion) => Some(motion),
                    Err(why) => {
                        self.error(&format!("{AT}.file"), why);
                        None
                    }
                }
            }
            (None, Some(units), Some(points)) => {
                self.inline_t1_motion(raw, units, points, names, axes)
            }
            (Some(_), _, _) => {
                self.error(
                    &format!("{AT}.file"),
                    "give either `file` or `units` and `points`, not both",
                );
                None
            }
            (None, None, Some(_)) => {
                self.error(
                    &format!("{AT}.points"),
                    "inline points need `units`: the units of time, x, z and rot (`[s, m/s^2, m/s^2, rad]`)",
                );
                None
            }
            (None, _, None) => {
                self.error(
                    AT,
                    "give `file` (a CSV file or an ISO-MME test) or inline `units` and `points`",
                );
                None
            }
        }
    }

    fn inline_t1_motion(
        &mut self,
        raw: &raw::T1Motion,
        units: &[String],
        points: &[Vec<f64>],
        names: [&str; 3],
        axes: T1Axes,
    ) -> Option<T1Motion> {
        const AT: &str = "scenario.t1_motion";
        if units.len() != 4 {
            self.error(
                &format!("{AT}.units"),
                format!(
                    "expected four units, of time, x, z and rot (`[s, m/s^2, m/s^2, rad]`), got {}",
                    units.len()
                ),
            );
            return None;
        }
        let mut dimensions = Vec::with_capacity(4);
        for (i, unit) in units.iter().enumerate() {
            match unit_dimension(unit) {
                Ok(dimension) => dimensions.push(dimension),
                Err(error) => {
                    self.error(&format!("{AT}.units[{i}]"), error.to_string());
                    return None;
                }
            }
        }
        if dimensions[0] != Dimension::TIME {
            self.error(
                &format!("{AT}.units[0]"),
                format!(
                    "the first column is the time: `{}` is {}, expected a time (s)",
                    units[0],
                    dimensions[0].describe()
                ),
            );
            return None;
        }
        let mut columns: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(points.len()));
        for (k, row) in points.iter().enumerate() {
            if row.len() != 4 {
                self.error(
                    &format!("{AT}.points[{k}]"),
                    format!(
                        "expected four numbers `[time, x, z, rot]`, got {}",
                        row.len()
                    ),
                );
                return None;
            }
            for (i, &value) in row.iter().enumerate() {
                // The decimal text and the unit together: one rounding, as a quantity has.
                match parse_quantity(&format!("{value} {}", units[i]), dimensions[i]) {
                    Ok(si) if value.is_finite() => columns[i].push(si),
                    _ => {
                        self.error(
                            &format!("{AT}.points[{k}][{i}]"),
                            format!("must be a finite number, got {value}"),
                        );
                        return None;
                    }
                }
            }
        }
        let [t, x, z, rot] = columns;
        let column = |i: usize, values: Vec<f64>| T1Column {
            name: names[i].to_string(),
            dimension: dimensions[i + 1],
            values,
        };
        let (x, z, rot) = (column(0, x), column(1, z), column(2, rot));
        let source = raw.source.clone().unwrap_or_else(|| AT.to_string());
        match T1Motion::from_columns(&source, None, t, [x, z, rot], axes) {
            Ok(motion) => Some(motion),
            Err(why) => {
                let hint = if units[1..].iter().any(|u| u.trim() == "g") {
                    " (`g` is the gram here: write `gn` for one g)"
                } else {
                    ""
                };
                self.error(&format!("{AT}.points"), format!("{why}{hint}"));
                None
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::SpecError;
    use crate::{parse, parse_model_with};

    const ROD: &str = "\
links:
  - { name: rod, mass: 1 kg, length: 50 cm, inertia: uniform rod, angle: 10 deg }
pivots:
  - { name: base, below: seat, above: rod, spring: { flexion: 10 N*m/rad, extension: 20 N*m/rad } }
pulse:
  half_sine: { delta_v: 20 km/h, duration: 100 ms }
";

    fn column(name: &str, dimension: Dimension, values: &[f64]) -> T1Column {
        T1Column {
            name: name.to_string(),
            dimension,
            values: values.to_vec(),
        }
    }

    fn motion(t: &[f64], columns: [T1Column; 3]) -> Result<T1Motion, String> {
        T1Motion::from_columns("m.csv", Some("time"), t.to_vec(), columns, T1Axes::Ground)
    }

    /// The messages of an invalid model's diagnostics, `path: message` each.
    fn diagnostics(result: Result<crate::Model, SpecError>) -> Vec<String> {
        match result {
            Err(SpecError::Invalid(d)) => {
                d.0.iter()
                    .map(|d| format!("{}:{}: {}", d.line, d.path, d.message))
                    .collect()
            }
            other => panic!("expected diagnostics, got {other:?}"),
        }
    }

    #[test]
    fn a_columns_unit_says_what_it_is_and_displacements_start_from_zero() {
        let t = [0.0, 0.01, 0.02];
        let m = motion(
            &t,
            [
                column("ax", Dimension::ACCELERATION, &[1.0, -2.0, 3.0]),
                column("dz", Dimension::LENGTH, &[0.5, 0.25, 0.75]),
                column("r", Dimension::ANGLE, &[0.1, 0.3, 0.2]),
            ],
        )
        .unwrap();
        assert_eq!(m.x, T1Signal::Acceleration(vec![1.0, -2.0, 3.0]));
        // a displacement and the rotation from the start: the first sample subtracted
        assert_eq!(
            m.z,
            T1Signal::Displacement(vec![0.0, 0.25 - 0.5, 0.75 - 0.5])
        );
        assert_eq!(m.rot, [0.0, 0.3 - 0.1, 0.2 - 0.1]);
        assert_eq!(m.columns, ["ax", "dz", "r"].map(String::from));
        assert_eq!((m.end(), m.source.as_str()), (0.02, "m.csv"));
    }

    #[test]
    fn a_motion_that_does_not_fit_names_its_column() {
        let ok = |name: &str| column(name, Dimension::ACCELERATION, &[0.0, 1.0, 2.0]);
        let angle = column("rot", Dimension::ANGLE, &[0.0, 0.1, 0.2]);
        let cases: [(&[f64], [T1Column; 3], &str); 6] = [
            (
                &[0.001, 0.002, 0.003],
                [ok("x"), ok("z"), angle.clone()],
                "column `time`: the time starts at 0.001 s, not at 0",
            ),
            (
                &[0.0, 0.002, 0.002],
                [ok("x"), ok("z"), angle.clone()],
                "column `time`: the time must increase strictly from sample to sample: 0.002 s follows 0.002 s (sample 3)",
            ),
            (
                &[0.0, 0.001, 0.002],
                [
                    column("x", Dimension::ANGLE, &[0.0; 3]),
                    ok("z"),
                    angle.clone(),
                ],
                "column `x`: T1's motion along x must be a length (a displacement, m) or an acceleration (m/s^2), but its unit is an angle (rad)",
            ),
            (
                &[0.0, 0.001, 0.002],
                [
                    ok("x"),
                    ok("z"),
                    column("rot", Dimension::LENGTH, &[0.0; 3]),
                ],
                "column `rot`: T1's rotation must be an angle (rad), but its unit is a length (m)",
            ),
            (
                &[0.0, 0.001, 0.002],
                [
                    ok("x"),
                    column("fz", Dimension::FORCE, &[0.0; 3]),
                    angle.clone(),
                ],
                "column `fz`: T1's motion along z must be a length (a displacement, m) or an acceleration (m/s^2), but its unit is a force (N)",
            ),
            (
                &[0.0],
                [ok("x"), ok("z"), angle.clone()],
                "column `time`: a T1 motion needs at least two samples, got 1",
            ),
        ];
        for (t, columns, message) in cases {
            let error = motion(t, columns).unwrap_err();
            assert!(error.starts_with(message), "{error}");
        }
    }

    #[test]
    fn an_inline_motion_is_read_in_its_units_and_ends_the_run() {
        let text = format!(
            "{ROD}scenario:\n  t1_motion:\n    units: [ms, gn, mm, deg]\n    axes: t1\n    \
             points: [[0, 0, 0, 0], [10, -1.5, 2, 5], [20, -3, 4, 10]]\n"
        );
        let model = parse(&text, "rod.yaml").unwrap();
        let m = model.scenario.t1_motion.as_ref().unwrap();
        assert_eq!(m.t, [0.0, 0.01, 0.02]);
        assert_eq!(
            m.x,
            T1Signal::Acceleration(vec![0.0, -1.5 * 9.81, -3.0 * 9.81])
        );
        assert_eq!(m.z, T1Signal::Displacement(vec![0.0, 0.002, 0.004]));
        assert_eq!(m.rot, [0.0, 5f64.to_radians(), 10f64.to_radians()]);
        assert_eq!(m.axes, T1Axes::T1);
        assert_eq!(m.columns, ["x", "z", "rot"].map(String::from));
        // no duration given: the run ends with the motion
        assert_eq!(model.scenario.duration, 0.02);
        // written back inline, in SI, it reads as the same model
        let again = parse(&model.to_yaml(), "rod.yaml").unwrap();
        assert_eq!(again, model);
        assert_eq!(model.check(), Ok(()));
    }

    #[test]
    fn a_bad_inline_motion_gets_a_diagnostic_at_its_field() {
        let with = |section: &str| format!("{ROD}scenario:\n{section}");
        let cases = [
            (
                with(
                    "  duration: 30 ms\n  t1_motion: { units: [s, m, m, rad], points: [[0, 0, 0, 0], [0.02, 1, 1, 1]] }\n",
                ),
                "8:scenario.duration: the run of 0.03 s is longer than the T1 motion scenario.t1_motion, which ends at 0.02 s",
            ),
            (
                with(
                    "  t1_motion: { units: [s, m, m, m], points: [[0, 0, 0, 0], [0.02, 1, 1, 1]] }\n",
                ),
                "8:scenario.t1_motion.points: column `rot`: T1's rotation must be an angle (rad), but its unit is a length (m)",
            ),
            (
                with(
                    "  t1_motion: { units: [s, g, m, rad], points: [[0, 0, 0, 0], [0.02, 1, 1, 1]] }\n",
                ),
                "8:scenario.t1_motion.points: column `x`: T1's motion along x must be a length (a displacement, m) or an acceleration (m/s^2), but its unit is a mass (kg) (`g` is the gram here: write `gn` for one g)",
            ),
            (
                with(
                    "  t1_motion: { units: [m, m, m, rad], points: [[0, 0, 0, 0], [0.02, 1, 1, 1]] }\n",
                ),
                "8:scenario.t1_motion.units[0]: the first column is the time: `m` is a length (m), expected a time (s)",
            ),
            (
                with(
                    "  t1_motion: { units: [s, m, m, rad], points: [[0, 0, 0], [0.02, 1, 1, 1]] }\n",
                ),
                "8:scenario.t1_motion.points[0]: expected four numbers `[time, x, z, rot]`, got 3",
            ),
            (
                with(
                    "  t1_motion: { units: [s, m, m, rad], points: [[0.1, 0, 0, 0], [0.2, 1, 1, 1]] }\n",
                ),
                "8:scenario.t1_motion.points: the time starts at 0.1 s, not at 0 (a T1 motion starts with the run)",
            ),
            (
                with("  t1_motion: { axes: ground }\n"),
                "8:scenario.t1_motion: give `file` (a CSV file or an ISO-MME test) or inline `units` and `points`",
            ),
            (
                with("  t1_motion: { file: m.csv, units: [s, m, m, rad], points: [] }\n"),
                "8:scenario.t1_motion.file: give either `file` or `units` and `points`, not both",
            ),
            (
                with("  t1_motion: { file: m.csv }\n"),
                "8:scenario.t1_motion.file: m.csv: a T1 motion file is read by the whiplash command line and Python package, not by the model language alone",
            ),
        ];
        for (text, expected) in cases {
            let found = diagnostics(parse(&text, "rod.yaml"));
            assert!(
                found.iter().any(|d| d.starts_with(expected)),
                "{expected}\n{found:?}"
            );
        }
        // a wrong key or axes is serde's, with its place
        let found = diagnostics(parse(
            &with("  t1_motion: { file: m.csv, axes: sled }\n"),
            "rod.yaml",
        ));
        assert!(found[0].contains("unknown variant `sled`"), "{found:?}");
    }

    /// A reader that records what it was asked and gives a fixed motion, or an error.
    struct Fixed(Result<(), String>);

    impl T1Files for Fixed {
        fn read_t1_motion(
            &self,
            file: &Path,
            written: &str,
            columns: [&str; 3],
            axes: T1Axes,
        ) -> Result<T1Motion, String> {
            self.0.clone()?;
            let c = |i: usize, dimension| column(columns[i], dimension, &[0.0, 1.0]);
            let source = format!("{written} at {}", file.display());
            let columns = [
                c(0, Dimension::ACCELERATION),
                c(1, Dimension::LENGTH),
                c(2, Dimension::ANGLE),
            ];
            T1Motion::from_columns(&source, Some("t"), vec![0.0, 0.05], columns, axes)
        }
    }

    #[test]
    fn a_motion_file_is_read_by_the_callers_reader_relative_to_the_yaml() {
        let text = format!(
            "{ROD}scenario:\n  t1_motion: {{ file: 1635.csv, x: ax, z: az, rot: ry, axes: t1 }}\n"
        );
        let dir = Path::new("tests/nbdl");
        let model =
            parse_model_with(&text, "rod.yaml", "rod", Some(dir), Some(&Fixed(Ok(())))).unwrap();
        let m = model.scenario.t1_motion.as_ref().unwrap();
        assert_eq!(
            m.source,
            format!("1635.csv at {}", dir.join("1635.csv").display())
        );
        assert_eq!(m.columns, ["ax", "az", "ry"].map(String::from));
        assert_eq!(m.axes, T1Axes::T1);
        assert_eq!(model.scenario.duration, 0.05);
        // written inline: it re-checks and round-trips without the file
        assert_eq!(parse(&model.to_yaml(), "rod.yaml").unwrap(), model);
        let refused = Fixed(Err("1635.csv: no column `ax`; the columns are `t`".into()));
        let found = diagnostics(parse_model_with(
            &text,
            "rod.yaml",
            "rod",
            Some(dir),
            Some(&refused),
        ));
        assert_eq!(
            found,
            ["8:scenario.t1_motion.file: 1635.csv: no column `ax`; the columns are `t`"]
        );
    }
}
