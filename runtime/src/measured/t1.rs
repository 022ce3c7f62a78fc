//! A measured motion of T1 as `--t1-motion` spells it (`FILE[:X,Z,ROT][@t1]`) and as a
//! model's `scenario.t1_motion.file` names it: three curves of a CSV file or an ISO-MME test,
//! each column's kind from its unit, checked into a [`T1Motion`].

use std::path::Path;

use whiplash_spec::{DEFAULT_T1_COLUMNS, Dimension, T1Axes, T1Column, T1Files, T1Motion};

use super::read_curve_among;

/// A T1 motion as `--t1-motion` spells it: `FILE[:X,Z,ROT][@t1]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct T1Spelling<'a> {
    /// The CSV file or ISO-MME test.
    pub file: &'a str,
    /// The columns (or ISO-MME channels) of x, z and rot.
    pub columns: [&'a str; 3],
    /// The axes x and z are resolved in.
    pub axes: T1Axes,
}

impl<'a> T1Spelling<'a> {
    /// Split `spec`: a trailing `@t1` or `@ground` gives the axes (ground when absent); then
    /// the text after the last `:` is the columns when it is exactly three names separated
    /// by commas, none empty and none holding `/`, `\` or `@`, and the file is the text
    /// before it; otherwise the whole is the file and the columns are `x`, `z`, `rot`. So a
    /// drive letter (`C:\tests\1635.csv`) or a colon in a file name stays in the file.
    pub fn parse(spec: &'a str) -> T1Spelling<'a> {
        let (rest, axes) = if let Some(rest) = spec.strip_suffix("@t1") {
            (rest, T1Axes::T1)
        } else if let Some(rest) = spec.strip_suffix("@ground") {
            (rest, T1Axes::Ground)
        } else {
            (spec, T1Axes::Ground)
        };
        let columns = rest.rsplit_once(':').and_then(|(file, suffix)| {
            let names: Vec<&str> = suffix.split(',').map(str::trim).collect();
            let named = names.len() == 3
                && names
                    .iter()
                    .all(|n| !n.is_empty() && !n.contains(['/', '\\', '@']));
            (named && !file.is_empty()).then(|| (file, [names[0], names[1], names[2]]))
        });
        match columns {
            Some((file, columns)) => T1Spelling {
                file,
                columns,
                axes,
            },
            None => T1Spelling {
                file: rest,
                columns: DEFAULT_T1_COLUMNS,
                axes,
            },
        }
    }
}

impl T1Spelling<'_> {
    /// What may be a mistyped suffix of `spec` when its file does not exist: an `@` suffix
    /// that is neither `@t1` nor `@ground`, or a `:` suffix of names that are not three
    /// (both taken as part of the file's name, so `cannot read FILE@t2` alone would hide the
    /// slip).
    fn doubtful_suffix(&self, spec: &str) -> Option<String> {
        if Path::new(self.file).exists() {
            return None;
        }
        let plain = |text: &str| !text.is_empty() && !text.contains(['/', '\\', ':']);
        if let Some((_, axes)) = spec.rsplit_once('@')
            && plain(axes)
            && !["t1", "ground"].contains(&axes)
        {
            return Some(format!(
                "`@{axes}` is no axes: write `@t1` or `@ground` after the file and its columns"
            ));
        }
        let rest = spec
            .strip_suffix("@t1")
            .or_else(|| spec.strip_suffix("@ground"))
            .unwrap_or(spec);
        // only when the whole was taken for the file: three names are the columns
        if let Some((file, columns)) = rest.rsplit_once(':')
            && self.file == rest
            && !file.is_empty()
            && !columns.contains(['/', '\\', '@'])
        {
            let names = columns.split(',').count();
            if columns.contains(',') || names != 3 {
                return Some(format!(
                    "`:{columns}` names {names} column{} where the columns of a T1 motion are three, \
                     `:X,Z,ROT`, none empty",
                    if names == 1 { "" } else { "s" }
                ));
            }
        }
        None
    }
}

/// The T1 motion `spec` names, `FILE[:X,Z,ROT][@t1]` ([`T1Spelling`]), read by
/// [`read_t1_motion`]; when its file does not exist, a suffix that looks mistyped is named
/// in the error rather than taken as part of the file's name.
pub fn read_t1_spec(spec: &str) -> Result<T1Motion, String> {
    let spelling = T1Spelling::parse(spec);
    if let Some(why) = spelling.doubtful_suffix(spec) {
        return Err(format!("{why} (no file {} exists)", spelling.file));
    }
    read_t1_motion(
        Path::new(spelling.file),
        spelling.file,
        spelling.columns,
        spelling.axes,
    )
}

/// The T1 motion in the CSV file or ISO-MME test at `path` (`written`, the file as the user
/// wrote it, is its `source`): the columns x, z (each a length or an acceleration, by its
/// unit) and rot (an angle), read through [`read_curve_among`] and checked by
/// [`T1Motion::from_columns`]; a column named with a leading `-` (`-t1_z_acc`) is read
/// negated; `Err` names the file and the column.
pub fn read_t1_motion(
    path: &Path,
    written: &str,
    columns: [&str; 3],
    axes: T1Axes,
) -> Result<T1Motion, String> {
    const TRANSLATION: [Dimension; 2] = [Dimension::LENGTH, Dimension::ACCELERATION];
    let expected: [&[Dimension]; 3] = [&TRANSLATION, &TRANSLATION, &[Dimension::ANGLE]];
    let mut curves = Vec::with_capacity(3);
    for (column, expected) in columns.iter().zip(expected) {
        // a leading `-` negates the column: a set whose z points up drives as `-z`
        let (name, sign) = match column.strip_prefix('-') {
            Some(name) => (name, -1.0),
            None => (*column, 1.0),
        };
        let mut curve = read_curve_among(path, Some(name), expected).map_err(|e| e.to_string())?;
        curve.values.iter_mut().for_each(|v| *v *= sign);
        curves.push(curve);
    }
    let file = path.display().to_string();
    // The columns of a CSV file share its time column; an ISO-MME test's channels need not.
    if let Some(other) = curves[1..].iter().find(|c| c.t != curves[0].t) {
        return Err(format!(
            "{}: sampled at other times than {}: the three curves of a T1 motion must share \
             their sample times",
            other.source, curves[0].source
        ));
    }
    let t = curves[0].t.clone();
    let mut read = Vec::with_capacity(3);
    for (curve, column) in curves.into_iter().zip(columns) {
        let dimension = whiplash_spec::units::unit_dimension(&curve.unit)
            .map_err(|e| format!("{}: {e}", curve.source))?;
        read.push(T1Column {
            name: column.to_string(),
            dimension,
            values: curve.values,
        });
    }
    let [x, z, rot]: [T1Column; 3] = read
        .try_into()
        .map_err(|_| format!("{file}: three columns were not read"))?;
    T1Motion::from_columns(written, None, t, [x, z, rot], axes)
        .map_err(|why| format!("{file}: {why}"))
}

/// The reader of a model file's `scenario.t1_motion.file`: [`read_t1_motion`], as for
/// `--t1-motion`.
pub struct T1Reader;

impl T1Files for T1Reader {
    fn read_t1_motion(
        &self,
        file: &Path,
        written: &str,
        columns: [&str; 3],
        axes: T1Axes,
    ) -> Result<T1Motion, String> {
        read_t1_motion(file, written, columns, axes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measured::{Curve, Frame, IsoChannel, write_iso_mme};
    use whiplash_spec::T1Signal;

    #[test]
    fn the_spelling_finds_its_columns_after_the_last_colon_and_its_axes_after_the_at() {
        let cases = [
            ("1635.csv", "1635.csv", DEFAULT_T1_COLUMNS, T1Axes::Ground),
            (
                "1635.csv:ax,az,ry",
                "1635.csv",
                ["ax", "az", "ry"],
                T1Axes::Ground,
            ),
            ("1635.csv@t1", "1635.csv", DEFAULT_T1_COLUMNS, T1Axes::T1),
            (
                "data/1635.csv:t1_x_acc, t1_z_acc ,t1_rot@ground",
                "data/1635.csv",
                ["t1_x_acc", "t1_z_acc", "t1_rot"],
                T1Axes::Ground,
            ),
            // a drive letter, a colon in a folder's name and an ISO-MME code with `?`
            (
                r"C:\tests\1635.csv",
                r"C:\tests\1635.csv",
                DEFAULT_T1_COLUMNS,
                T1Axes::Ground,
            ),
            (
                r"C:\tests\1635.csv:ax,az,ry@t1",
                r"C:\tests\1635.csv",
                ["ax", "az", "ry"],
                T1Axes::T1,
            ),
            (
                "runs/12:30/m.csv",
                "runs/12:30/m.csv",
                DEFAULT_T1_COLUMNS,
                T1Axes::Ground,
            ),
            (
                "T1.mme:??THSP??????ACX?,??THSP??????ACZ?,??THSP??????ANY?",
                "T1.mme",
                ["??THSP??????ACX?", "??THSP??????ACZ?", "??THSP??????ANY?"],
                T1Axes::Ground,
            ),
            // a file whose own name ends like a suffix, named with the suffix written out
            ("m@t1@ground", "m@t1", DEFAULT_T1_COLUMNS, T1Axes::Ground),
            (
                "a:b,c,d:x,z,rot",
                "a:b,c,d",
                DEFAULT_T1_COLUMNS,
                T1Axes::Ground,
            ),
            // two names, or an empty one, are not the suffix: the whole is the file
            (
                "m.csv:ax,az",
                "m.csv:ax,az",
                DEFAULT_T1_COLUMNS,
                T1Axes::Ground,
            ),
            (
                "m.csv:ax,,ry",
                "m.csv:ax,,ry",
                DEFAULT_T1_COLUMNS,
                T1Axes::Ground,
            ),
            (":ax,az,ry", ":ax,az,ry", DEFAULT_T1_COLUMNS, T1Axes::Ground),
        ];
        for (spec, file, columns, axes) in cases {
            assert_eq!(
                T1Spelling::parse(spec),
                T1Spelling {
                    file,
                    columns,
                    axes
                },
                "{spec}"
            );
        }
    }

    #[test]
    fn a_csv_motion_is_read_in_si_its_kinds_from_its_units() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("1635.csv");
        std::fs::write(
            &path,
            "time [ms],ax [g],dz [mm],ry [deg]\n0,0,10,2\n1,-1.5,12,3\n2,-3,15,5\n",
        )
        .unwrap();
        let m = read_t1_motion(&path, "1635.csv", ["ax", "dz", "ry"], T1Axes::T1).unwrap();
        assert_eq!(m.t, [0.0, 0.001, 0.002]);
        // `g` is the product's one g, 9.81 m/s² (whiplash_spec::units::G)
        assert_eq!(
            m.x,
            T1Signal::Acceleration(vec![0.0, -1.5 * 9.81, -3.0 * 9.81])
        );
        let T1Signal::Displacement(z) = &m.z else {
            panic!("z is a displacement: {:?}", m.z)
        };
        let expected_z = [0.0, 0.002, 0.005];
        for (a, b) in z.iter().zip(expected_z) {
            assert!((a - b).abs() < 1e-15, "{a} != {b}");
        }
        let expected_rot = [0.0, 1f64.to_radians(), 3f64.to_radians()];
        for (a, b) in m.rot.iter().zip(expected_rot) {
            assert!((a - b).abs() < 1e-15, "{a} != {b}");
        }
        assert_eq!((m.source.as_str(), m.axes), ("1635.csv", T1Axes::T1));
        assert_eq!(m.columns, ["ax", "dz", "ry"].map(String::from));
    }

    #[test]
    fn a_column_named_with_a_minus_is_read_negated() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("up.csv");
        std::fs::write(
            &path,
            "t [s],ax [g],az [g],ry [deg]\n0,0,0,0\n0.001,1,2,3\n",
        )
        .unwrap();
        let spelling = T1Spelling::parse("up.csv:ax,-az,-ry");
        assert_eq!(spelling.columns, ["ax", "-az", "-ry"]);
        let m = read_t1_motion(&path, "up.csv", spelling.columns, T1Axes::Ground).unwrap();
        assert_eq!(m.z, T1Signal::Acceleration(vec![0.0, -2.0 * 9.81]));
        assert_eq!(m.rot, [0.0, -(3f64.to_radians())]);
        assert_eq!(m.x, T1Signal::Acceleration(vec![0.0, 9.81]));
    }

    #[test]
    fn a_motion_that_does_not_fit_is_refused_naming_the_file_and_the_column() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("m.csv");
        let file = path.display().to_string();
        std::fs::write(
            &path,
            "t [s],ax [m/s^2],az [m/s^2],ry [rad],f [N],dx [m],n\n\
             0,0,0,0,0,0,0\n0.001,1,1,1,1,1,1\n",
        )
        .unwrap();
        let late = dir.path().join("late.csv");
        std::fs::write(
            &late,
            "t [s],x [m],z [m],rot [rad]\n0.01,0,0,0\n0.02,1,1,1\n",
        )
        .unwrap();
        let back = dir.path().join("back.csv");
        std::fs::write(
            &back,
            "t [s],x [m],z [m],rot [rad]\n0,0,0,0\n0.02,1,1,1\n0.01,1,1,1\n",
        )
        .unwrap();
        let read = |path: &Path, columns| read_t1_motion(path, "m", columns, T1Axes::Ground);
        let cases = [
            (
                read(&path, ["ax", "az", "rz"]),
                format!("{file}: no column `rz`; the columns are `ax`, `az`, `ry`, `f`, `dx`, `n`"),
            ),
            (
                read(&path, ["ry", "az", "ry"]),
                format!(
                    "{file}: column `ry`: `rad` is an angle (rad), expected a length (m) or an \
                     acceleration (m/s^2)"
                ),
            ),
            (
                read(&path, ["ax", "f", "ry"]),
                format!(
                    "{file}: column `f`: `N` is a force (N), expected a length (m) or an \
                     acceleration (m/s^2)"
                ),
            ),
            (
                read(&path, ["ax", "az", "dx"]),
                format!("{file}: column `dx`: `m` is a length (m), expected an angle (rad)"),
            ),
            (
                read(&path, ["n", "az", "ry"]),
                format!(
                    "{file}: column `n` has no unit: write it in brackets (`n [N]`) or read the \
                     column with an expected dimension"
                ),
            ),
            (
                read(&late, DEFAULT_T1_COLUMNS),
                format!(
                    "{}: the time starts at 0.01 s, not at 0 (a T1 motion starts \
                     with the run)",
                    late.display()
                ),
            ),
            (
                read(&back, DEFAULT_T1_COLUMNS),
                format!(
                    "{}:4: column `t`: `0.01` does not come after `0.02`: the time must \
                     increase from row to row",
                    back.display()
                ),
            ),
            (
                read(&dir.path().join("none.csv"), DEFAULT_T1_COLUMNS),
                format!(
                    "cannot read {}: No such file or directory (os error 2)",
                    dir.path().join("none.csv").display()
                ),
            ),
        ];
        for (result, expected) in cases {
            assert_eq!(result.unwrap_err(), expected);
        }
    }

    #[test]
    fn an_iso_mme_motion_is_read_from_its_channels_codes() {
        let dir = tempfile::tempdir().unwrap();
        let channel = |code: &str, unit: &str| IsoChannel {
            code: code.to_string(),
            name: code.to_string(),
            product: code.to_string(),
            plus_pulse: false,
            unit: unit.to_string(),
            scale: 1.0,
            sign: 1.0,
            frame: Frame::Vehicle,
        };
        let t: Vec<f64> = (0..5).map(|k| k as f64 * 1e-3).collect();
        let curve = |values: Vec<f64>| Curve {
            name: String::new(),
            unit: "SI".into(),
            t: t.clone(),
            values,
            source: String::new(),
        };
        let x = vec![0.0, -10.0, -20.0, -15.0, -5.0];
        let z = vec![0.0, 1.0, 2.0, 1.5, 0.5];
        let rot = vec![0.0, 0.05, 0.1, 0.2, 0.25];
        let curves = [
            (channel("S1THSP0100VHACX0", "m/(s*s)"), curve(x.clone())),
            (channel("S1THSP0100VHACZ0", "m/(s*s)"), curve(z.clone())),
            (channel("S1THSP0100VHANY0", "rad"), curve(rot.clone())),
            // sampled at half the rate of the others
            (
                channel("S1THSP0100VHACY0", "m/(s*s)"),
                Curve {
                    t: (0..3).map(|k| k as f64 * 2e-3).collect(),
                    ..curve(vec![0.0, 1.0, 2.0])
                },
            ),
        ];
        let mme = write_iso_mme(dir.path(), "T1RUN", &curves, "a T1 motion").unwrap();
        let spec = format!(
            "{}:??THSP??????ACX?,??THSP??????ACZ?,??THSP??????ANY?",
            mme.display()
        );
        let spelling = T1Spelling::parse(&spec);
        let m = read_t1_motion(
            Path::new(spelling.file),
            spelling.file,
            spelling.columns,
            spelling.axes,
        )
        .unwrap();
        let close = |a: &[f64], b: &[f64]| {
            a.len() == b.len()
                && a.iter()
                    .zip(b)
                    .all(|(a, b)| (a - b).abs() <= 1e-12 * b.abs().max(1.0))
        };
        assert!(close(&m.t, &t), "{:?}", m.t);
        let (T1Signal::Acceleration(mx), T1Signal::Acceleration(mz)) = (&m.x, &m.z) else {
            panic!("accelerations: {:?} {:?}", m.x, m.z)
        };
        assert!(
            close(mx, &x) && close(mz, &z) && close(&m.rot, &rot),
            "{m:?}"
        );
        // channels sampled at other times are refused
        let error = read_t1_motion(
            &mme,
            "T1RUN.mme",
            ["??THSP??????ACX?", "??THSP??????ACY?", "??THSP??????ANY?"],
            T1Axes::Ground,
        )
        .unwrap_err();
        assert!(
            error.contains("channel `S1THSP0100VHACY0`: sampled at other times than ")
                && error.ends_with(
                    "channel `S1THSP0100VHACX0`: the three curves of a T1 motion must share \
                     their sample times"
                ),
            "{error}"
        );
        // a channel of another dimension is refused by its code
        let force = format!(
            "{}:??THSP??????ACX?,??THSP??????ANY?,??THSP??????ACZ?",
            mme.display()
        );
        let error = read_t1_motion(
            &mme,
            &force,
            ["??THSP??????ACX?", "??THSP??????ANY?", "??THSP??????ACZ?"],
            T1Axes::Ground,
        )
        .unwrap_err();
        assert!(
            error.ends_with(
                "channel `S1THSP0100VHANY0`: the code's physical dimension `AN` is an angle \
                 (rad), expected a length (m) or an acceleration (m/s^2)"
            ),
            "{error}"
        );
    }

    /// A file that does not exist, with an `@` or `:` suffix that is not one: the suffix is
    /// named, not only the file that was not found.
    #[test]
    fn a_mistyped_suffix_of_a_missing_file_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("m.csv").display().to_string();
        let cases = [
            (
                format!("{f}@t2"),
                format!(
                    "`@t2` is no axes: write `@t1` or `@ground` after the file and its columns \
                     (no file {f}@t2 exists)"
                ),
            ),
            (
                format!("{f}:x,z"),
                format!(
                    "`:x,z` names 2 columns where the columns of a T1 motion are three, \
                     `:X,Z,ROT`, none empty (no file {f}:x,z exists)"
                ),
            ),
            (
                format!("{f}:x,,rot@t1"),
                format!(
                    "`:x,,rot` names 3 columns where the columns of a T1 motion are three, \
                     `:X,Z,ROT`, none empty (no file {f}:x,,rot exists)"
                ),
            ),
        ];
        for (spec, expected) in cases {
            assert_eq!(read_t1_spec(&spec).unwrap_err(), expected, "{spec}");
        }
        // a right suffix on a missing file: the file is what is missing
        let error = read_t1_spec(&format!("{f}:x,z,rot@t1")).unwrap_err();
        assert!(error.starts_with(&format!("cannot read {f}: ")), "{error}");
        // a file whose own name ends like a suffix reads
        let odd = dir.path().join("m@t2");
        std::fs::write(&odd, "t [s],x [m],z [m],rot [rad]\n0,0,0,0\n0.02,1,1,1\n").unwrap();
        assert!(read_t1_spec(&odd.display().to_string()).is_ok());
    }
}
