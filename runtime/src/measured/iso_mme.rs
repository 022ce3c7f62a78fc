//! ISO-MME tests (ISO/TS 13499), read into curves and written from them.
//!
//! A test is a folder holding `<test>.mme` (the test's description), `Channel/<test>.chn`
//! (the channels: `Name of channel 001 :<code> / <name>`) and one data file per channel,
//! `Channel/<test>.001` and so on. Every file is lines `Name :value`, the name padded to
//! 28 characters; a data file's header is followed by its samples, one a line, in the
//! header's `Unit`. The time axis is implicit: sample k is at `Time of first sample` + k ·
//! `Sampling interval` (s). File names match whatever their case; text that is not UTF-8
//! is read as Latin-1.

use std::path::{Path, PathBuf};

use whiplash_spec::Dimension;
use whiplash_spec::limits::MAX_DATA_BYTES;

use super::codes::IsoChannel;
use super::units::{self, Unit, describe, describe_among, si_unit};
use super::{Curve, Select, listed, read_bytes};
use crate::base::Staged;
use crate::base::number;
use crate::error::MeasuredError;

/// Header lines `Name :value`, the names and values trimmed, in file order.
type Header = Vec<(String, String)>;

/// A file's text: UTF-8, or else Latin-1 (as older ISO-MME files are).
fn read_text(path: &Path) -> Result<String, MeasuredError> {
    let bytes = read_bytes(path, MAX_DATA_BYTES)?;
    Ok(String::from_utf8(bytes)
        .unwrap_or_else(|e| e.into_bytes().iter().map(|&b| char::from(b)).collect()))
}

/// A header line's name and value; `None` for a line without a name before a `:`.
fn header_line(line: &str) -> Option<(String, String)> {
    let (name, value) = line.split_once(':')?;
    let name = name.trim();
    (!name.is_empty()).then(|| (name.to_string(), value.trim().to_string()))
}

/// A header field's value; `NOVALUE` and an empty value are no value.
fn field<'a>(header: &'a Header, name: &str) -> Option<&'a str> {
    header
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_str())
        .filter(|v| !v.is_empty() && !v.eq_ignore_ascii_case("NOVALUE"))
}

/// The entry of `dir` named `name`, whatever its case.
fn find_entry(dir: &Path, name: &str) -> Result<Option<PathBuf>, MeasuredError> {
    let entries = std::fs::read_dir(dir).map_err(|error| MeasuredError::Read {
        file: dir.display().to_string(),
        error,
    })?;
    Ok(entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .find(|p| p.file_name().is_some_and(|n| n.eq_ignore_ascii_case(name))))
}

/// The dimension a code's physical dimension (characters 13 and 14) names, where the
/// product has one.
fn code_dimension(code: &str) -> Option<Dimension> {
    Some(match code.get(12..14)? {
        "AC" => Dimension::ACCELERATION,
        "AA" => units::ANGULAR_ACCELERATION,
        "AV" => units::ANGULAR_VELOCITY,
        "AN" => Dimension::ANGLE,
        "FO" => Dimension::FORCE,
        "MO" => Dimension::MOMENT,
        "DS" | "DC" | "DV" | "LE" => Dimension::LENGTH,
        "VE" | "VA" | "VD" => Dimension::SPEED,
        "TI" => Dimension::TIME,
        "MA" => Dimension::MASS,
        "FR" => Dimension::FREQUENCY,
        _ => return None,
    })
}

/// Whether `pattern` matches `code`, `?` matching any character, case aside.
fn code_matches(pattern: &str, code: &str) -> bool {
    pattern.chars().count() == code.chars().count()
        && pattern
            .chars()
            .zip(code.chars())
            .all(|(p, c)| p == '?' || p.eq_ignore_ascii_case(&c))
}

/// An ISO-MME test found on disk: its channel folder and the channels its `.chn` lists.
struct Test {
    name: String,
    channel_dir: PathBuf,
    chn: PathBuf,
    /// Each channel's number as the `.chn` writes it (`001`) and its code.
    channels: Vec<(String, String)>,
}

impl Test {
    /// The test at `path`: a folder with one `.mme` file, or the `.mme` file.
    fn open(path: &Path) -> Result<Test, MeasuredError> {
        let not_iso = |path: &Path, reason: String| MeasuredError::NotIsoMme {
            path: path.display().to_string(),
            reason,
        };
        let mme = if path.is_dir() {
            let entries = std::fs::read_dir(path).map_err(|error| MeasuredError::Read {
                file: path.display().to_string(),
                error,
            })?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| {
                    p.is_file() && p.extension().is_some_and(|e| e.eq_ignore_ascii_case("mme"))
                })
                .collect();
            found.sort();
            match found.len() {
                1 => found.remove(0),
                0 => return Err(not_iso(path, "no .mme file".to_string())),
                _ => {
                    let names: Vec<String> = found
                        .iter()
                        .filter_map(|p| p.file_name())
                        .map(|n| n.to_string_lossy().into_owned())
                        .collect();
                    let reason = format!("several .mme files: {}", listed(&names));
                    return Err(not_iso(path, reason));
                }
            }
        } else {
            std::fs::metadata(path).map_err(|error| MeasuredError::Read {
                file: path.display().to_string(),
                error,
            })?;
            path.to_path_buf()
        };
        let name = mme
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let root = match mme.parent() {
            Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let channel_dir = find_entry(&root, "Channel")?
            .filter(|p| p.is_dir())
            .ok_or_else(|| not_iso(&mme, "no Channel folder beside it".to_string()))?;
        let chn = find_entry(&channel_dir, &format!("{name}.chn"))?
            .ok_or_else(|| not_iso(&mme, format!("no Channel/{name}.chn")))?;
        let chn_header: Header = read_text(&chn)?.lines().filter_map(header_line).collect();
        let channels: Vec<(String, String)> = chn_header
            .iter()
            .filter_map(|(key, value)| {
                let number = key.strip_prefix("Name of channel")?.trim().to_string();
                let code = value.split('/').next()?.split_whitespace().next()?;
                Some((number, code.to_string()))
            })
            .collect();
        if channels.is_empty() {
            let reason = format!("{} lists no channel", chn.display());
            return Err(not_iso(&mme, reason));
        }
        // A file cut short (a copy interrupted) lists fewer channels than its header counts.
        if let Some(count) = field(&chn_header, "Number of channels") {
            let count_error = |reason| MeasuredError::ChannelCount {
                file: chn.display().to_string(),
                reason,
            };
            match count.parse::<usize>() {
                Ok(n) if n == channels.len() => {}
                Ok(n) => {
                    let listed = channels.len();
                    let truncated = if listed < n {
                        ": it may be truncated"
                    } else {
                        ""
                    };
                    return Err(count_error(format!(
                        "is {n}, but the file lists {listed} channel{}{truncated}",
                        if listed == 1 { "" } else { "s" }
                    )));
                }
                Err(_) => {
                    return Err(count_error(format!("is `{count}`, not a whole number")));
                }
            }
        }
        Ok(Test {
            name,
            channel_dir,
            chn,
            channels,
        })
    }

    /// The channels `select` names: by code pattern, or the only one.
    fn select(&self, column: Option<&str>) -> Result<Vec<&(String, String)>, MeasuredError> {
        let codes: Vec<&str> = self.channels.iter().map(|(_, c)| c.as_str()).collect();
        let file = self.chn.display().to_string();
        let Some(pattern) = column else {
            return match self.channels.as_slice() {
                [only] => Ok(vec![only]),
                _ => Err(MeasuredError::Choose {
                    file,
                    choices: listed(&codes),
                }),
            };
        };
        let matching: Vec<&(String, String)> = self
            .channels
            .iter()
            .filter(|(_, code)| code_matches(pattern, code))
            .collect();
        match matching.len() {
            1 => Ok(matching),
            0 => Err(MeasuredError::NoChannel {
                file,
                code: pattern.to_string(),
                codes: listed(&codes),
            }),
            _ => {
                let found: Vec<&str> = matching.iter().map(|(_, c)| c.as_str()).collect();
                Err(MeasuredError::AmbiguousChannel {
                    file,
                    code: pattern.to_string(),
                    codes: listed(&found),
                })
            }
        }
    }

    /// One channel's curve, in SI units.
    fn curve(
        &self,
        (number, listed_code): &(String, String),
        expected: &[Dimension],
    ) -> Result<Curve, MeasuredError> {
        let channel = format!("channel `{listed_code}`");
        let data_name = format!("{}.{number}", self.name);
        let data = find_entry(&self.channel_dir, &data_name)?.ok_or_else(|| {
            MeasuredError::NoDataFile {
                file: self.chn.display().to_string(),
                column: channel.clone(),
                data_file: self.channel_dir.join(&data_name).display().to_string(),
            }
        })?;
        let file = data.display().to_string();
        let text = read_text(&data)?;
        let mut header = Header::new();
        let mut samples: Vec<(u64, &str)> = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line_number = i as u64 + 1;
            if line.trim().is_empty() {
                continue;
            }
            match header_line(line) {
                Some(entry) if samples.is_empty() => header.push(entry),
                _ => samples.push((line_number, line.trim())),
            }
        }
        let code = field(&header, "Channel code")
            .unwrap_or(listed_code)
            .to_string();
        let header_error = |name: &str, reason: String| MeasuredError::IsoHeader {
            file: file.clone(),
            column: channel.clone(),
            field: name.to_string(),
            reason,
        };
        let seconds = |name: &str, positive: bool| -> Result<f64, MeasuredError> {
            let text =
                field(&header, name).ok_or_else(|| header_error(name, "is missing".into()))?;
            text.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && (!positive || *v > 0.0))
                .ok_or_else(|| {
                    let kind = if positive {
                        "a positive number"
                    } else {
                        "a number"
                    };
                    header_error(name, format!("is `{text}`, not {kind} of seconds"))
                })
        };
        let explicit = field(&header, "Reference channel")
            .is_some_and(|reference| reference.eq_ignore_ascii_case("explicit"));
        if explicit {
            return Err(header_error(
                "Reference channel",
                "is `explicit`: only an implicit time axis (`Time of first sample`, \
                 `Sampling interval`) is read"
                    .to_string(),
            ));
        }
        let interval = seconds("Sampling interval", true)?;
        let first = seconds("Time of first sample", false)?;
        let written_unit =
            field(&header, "Unit").ok_or_else(|| header_error("Unit", "is missing".into()))?;
        let unit_error = |reason: String| MeasuredError::Unit {
            file: file.clone(),
            column: channel.clone(),
            reason,
        };
        let coded = code_dimension(&code);
        let expected = match (expected, &coded) {
            ([_, ..], Some(coded)) if !expected.contains(coded) => {
                return Err(unit_error(format!(
                    "the code's physical dimension `{}` is {}, expected {}",
                    &code[12..14],
                    describe(*coded),
                    describe_among(expected)
                )));
            }
            ([_, ..], Some(coded)) => std::slice::from_ref(coded),
            ([_, ..], None) => expected,
            ([], coded) => coded.as_slice(),
        };
        let unit = Unit::read_among(written_unit, expected).map_err(unit_error)?;
        let values = samples
            .iter()
            .map(|&(line, text)| {
                unit.value(text).ok_or_else(|| MeasuredError::NotANumber {
                    file: file.clone(),
                    line,
                    column: channel.clone(),
                    text: text.to_string(),
                })
            })
            .collect::<Result<Vec<f64>, _>>()?;
        if let Some(count) = field(&header, "Number of samples") {
            match count.parse::<usize>() {
                Ok(n) if n == values.len() => {}
                Ok(n) => {
                    let reason = format!("is {n}, but the file holds {} samples", values.len());
                    return Err(header_error("Number of samples", reason));
                }
                Err(_) => {
                    let reason = format!("is `{count}`, not a whole number");
                    return Err(header_error("Number of samples", reason));
                }
            }
        }
        if values.is_empty() {
            return Err(MeasuredError::NoRows { file });
        }
        Ok(Curve {
            t: (0..values.len())
                .map(|k| first + k as f64 * interval)
                .collect(),
            values,
            unit: si_unit(unit.dimension),
            source: format!("{file} channel `{code}`"),
            name: code,
        })
    }
}

/// The curves `select` names from the ISO-MME test at `path`.
pub(super) fn read(path: &Path, select: Select<'_>) -> Result<Vec<Curve>, MeasuredError> {
    let test = Test::open(path)?;
    match select {
        Select::All => test.channels.iter().map(|c| test.curve(c, &[])).collect(),
        Select::One { column, expected } => test
            .select(column)?
            .into_iter()
            .map(|c| test.curve(c, expected))
            .collect(),
    }
}

/// Every channel of the ISO-MME test at `path` (its folder or its `.mme` file), in the
/// order of its `Channel/<test>.chn`, in SI units with the file's signs, each named by its
/// code.
pub fn read_iso_mme(path: &Path) -> Result<Vec<Curve>, MeasuredError> {
    read(path, Select::All)
}

/// A header line as ISO-MME tools write it: the name padded to 28 characters, `:`, the
/// value.
fn line(out: &mut String, name: &str, value: &str) {
    out.push_str(&format!("{name:<28}:{value}\n"));
}

/// The sampling interval of evenly spaced times (s), rounded to 12 significant digits so
/// that it is written as the grid's step (`0.0001`), with the first time.
fn interval(channel: &IsoChannel, curve: &Curve) -> Result<(f64, f64), MeasuredError> {
    let export = |reason: String| MeasuredError::Export {
        curve: curve.source.clone(),
        code: channel.code.clone(),
        reason,
    };
    let t = &curve.t;
    if t.len() < 2 {
        return Err(export("needs two samples or more".to_string()));
    }
    let raw = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    let dt = format!("{raw:.11e}").parse::<f64>().unwrap_or(raw);
    if !(dt.is_finite() && dt > 0.0) {
        return Err(export("the times do not increase".to_string()));
    }
    for (k, &tk) in t.iter().enumerate() {
        let on_grid = t[0] + k as f64 * dt;
        if (tk - on_grid).abs() > 1e-6 * dt {
            return Err(export(format!(
                "the samples are not evenly spaced (sample {k} at {tk} s, not {on_grid} s): \
                 ISO-MME needs one sampling interval"
            )));
        }
    }
    Ok((t[0], dt))
}

/// One channel's data file: its header, then its values in its unit with SAE J211 signs.
fn channel_file(channel: &IsoChannel, curve: &Curve) -> Result<String, MeasuredError> {
    let export = |reason: String| MeasuredError::Export {
        curve: curve.source.clone(),
        code: channel.code.clone(),
        reason,
    };
    let code_ok = channel.code.len() == 16
        && channel
            .code
            .bytes()
            .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit());
    if !code_ok {
        return Err(export(
            "an ISO code is 16 capital letters and digits".to_string(),
        ));
    }
    if curve.t.len() != curve.values.len() {
        let reason = format!("{} times but {} values", curve.t.len(), curve.values.len());
        return Err(export(reason));
    }
    let (first, dt) = interval(channel, curve)?;
    let values: Vec<f64> = curve.values.iter().map(|&v| channel.iso_value(v)).collect();
    if let Some(k) = values.iter().position(|v| !v.is_finite()) {
        return Err(export(format!("sample {k} is not a finite number")));
    }
    let (mut max, mut min) = (0, 0);
    for (k, v) in values.iter().enumerate() {
        if *v > values[max] {
            max = k;
        }
        if *v < values[min] {
            min = k;
        }
    }
    let mut out = String::new();
    let direction = channel.code[14..15].to_string();
    let comment = format!(
        "whiplash {} times {:+} (SAE J211 sign), in {}",
        channel.quantity(),
        channel.sign,
        channel.unit
    );
    let fields: [(&str, String); 18] = [
        ("Name of the channel", channel.name.clone()),
        ("Laboratory channel code", "NOVALUE".into()),
        ("Customer channel code", "NOVALUE".into()),
        ("Channel code", channel.code.clone()),
        ("Direction", direction),
        ("Reference system", channel.frame.reference_system().into()),
        ("Data source", "calculation".into()),
        ("Unit", channel.unit.clone()),
        (
            "Channel frequency class",
            channel_frequency_class(&channel.code),
        ),
        ("Sampling interval", number(dt)),
        ("Time of first sample", number(first)),
        ("Number of samples", values.len().to_string()),
        ("Reference channel", "implicit".into()),
        ("First global maximum value", number(values[max])),
        ("Time of maximum value", number(curve.t[max])),
        ("First global minimum value", number(values[min])),
        ("Time of minimum value", number(curve.t[min])),
        ("Comments", comment),
    ];
    for (name, value) in &fields {
        line(&mut out, name, value);
    }
    for v in values {
        out.push_str(&number(v));
        out.push('\n');
    }
    Ok(out)
}

/// The CFC number of a channel code's filter class (its 16th character), `NOVALUE` when
/// unfiltered.
fn channel_frequency_class(code: &str) -> String {
    match code.chars().nth(15) {
        Some('A') => "1000".into(),
        Some('B') => "600".into(),
        Some('C') => "180".into(),
        Some('D') => "60".into(),
        _ => "NOVALUE".into(),
    }
}

/// The files of `curves` (each in SI units with the product's signs, as
/// [`super::simulation_curves`] gives them) as the ISO-MME test `test_name`, each with its
/// path inside the test's folder: `<test_name>.mme`, titled `title`,
/// `Channel/<test_name>.chn` and one data file per channel, `Channel/<test_name>.001` on,
/// each value `sign · value / scale` in the channel's unit. [`write_iso_mme`] writes them;
/// `whiplash serve` packs them into a download.
pub fn iso_mme_files(
    test_name: &str,
    curves: &[(IsoChannel, Curve)],
    title: &str,
) -> Result<Vec<(String, String)>, MeasuredError> {
    let name_ok = !test_name.is_empty()
        && test_name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
    if !name_ok {
        return Err(MeasuredError::TestName {
            name: test_name.to_string(),
        });
    }
    let files = curves
        .iter()
        .map(|(channel, curve)| channel_file(channel, curve))
        .collect::<Result<Vec<String>, _>>()?;

    let mut mme = String::new();
    line(&mut mme, "Data format edition number", "1.6");
    line(&mut mme, "Laboratory name", "NOVALUE");
    line(&mut mme, "Laboratory test ref. number", test_name);
    line(&mut mme, "Title", title);
    line(&mut mme, "Medium No./number of media", "1/1");
    line(&mut mme, "Type of the test", "rear impact, simulated");
    let version = env!("CARGO_PKG_VERSION");
    let comments = [
        format!("simulated by whiplash {version}, a mathematical model of the neck"),
        "filter class as each channel code's last character: 0 unfiltered, A CFC 1000, B 600, C 180, D 60".to_string(),
        "signs as SAE J211: +X forward, +Y to the occupant's right, +Z down".to_string(),
    ];
    for comment in &comments {
        line(&mut mme, "Comments", comment);
    }
    let mut chn = String::new();
    line(&mut chn, "Number of channels", &curves.len().to_string());
    for (k, (channel, _)) in curves.iter().enumerate() {
        let listed = format!("{} / {}", channel.code, channel.name);
        line(&mut chn, &format!("Name of channel {:03}", k + 1), &listed);
    }

    let mut files_in = vec![
        (format!("{test_name}.mme"), mme),
        (format!("Channel/{test_name}.chn"), chn),
    ];
    for (k, text) in files.into_iter().enumerate() {
        files_in.push((format!("Channel/{test_name}.{:03}", k + 1), text));
    }
    Ok(files_in)
}

/// Write `curves` as the ISO-MME test `test_name` in `dir` (created if missing), the files of
/// [`iso_mme_files`]. Every file is renamed into place only when all are complete. Returns
/// the `.mme` file.
pub fn write_iso_mme(
    dir: &Path,
    test_name: &str,
    curves: &[(IsoChannel, Curve)],
    title: &str,
) -> Result<PathBuf, MeasuredError> {
    let files = iso_mme_files(test_name, curves, title)?;
    let channel_dir = dir.join("Channel");
    crate::base::create_folder(&channel_dir).map_err(|error| MeasuredError::Write {
        file: channel_dir.display().to_string(),
        error,
    })?;
    let mme_path = dir.join(format!("{test_name}.mme"));
    let targets: Vec<(PathBuf, String)> = files
        .into_iter()
        .map(|(inside, text)| (dir.join(inside), text))
        .collect();
    let mut staged = Staged::new();
    for (target, text) in &targets {
        staged
            .write(target, text.as_bytes())
            .map_err(|error| MeasuredError::Write {
                file: target.display().to_string(),
                error,
            })?;
    }
    staged.commit().map_err(|error| MeasuredError::Write {
        file: dir.display().to_string(),
        error,
    })?;
    Ok(mme_path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measured::codes::Frame;
    use crate::measured::{iso_channels, read_curve, read_curves};

    fn default_channels() -> Vec<IsoChannel> {
        let compiled = crate::equations::registry::find("four-segment").unwrap();
        iso_channels(&crate::equations::compiled_model(compiled).unwrap())
    }

    /// Curves on the product's grid (t_k = k / 10 kHz), one per channel, each its own shape.
    fn sample_curves(channels: &[IsoChannel]) -> Vec<(IsoChannel, Curve)> {
        let t: Vec<f64> = (0..=300).map(|k| k as f64 / 1e4).collect();
        channels
            .iter()
            .enumerate()
            .map(|(i, channel)| {
                let values = t
                    .iter()
                    .map(|t| (i as f64 + 1.0) * 37.3 * (t * 61.0 + i as f64).sin() - 0.1)
                    .collect();
                let curve = Curve {
                    name: channel.quantity(),
                    unit: "SI".into(),
                    t: t.clone(),
                    values,
                    source: format!("sample {}", channel.product),
                };
                (channel.clone(), curve)
            })
            .collect()
    }

    #[test]
    fn written_then_read_is_the_same_to_the_precision_written() {
        let dir = tempfile::tempdir().unwrap();
        let mut channels = default_channels();
        // One channel in g: scaled on writing, one g (9.81 m/s^2) on reading.
        let t1 = channels.iter_mut().find(|c| c.product == "t1_ax").unwrap();
        (t1.unit, t1.scale) = ("g".to_string(), whiplash_spec::units::G);
        let curves = sample_curves(&channels);
        let mme = write_iso_mme(dir.path(), "RUN1", &curves, "round trip").unwrap();
        assert_eq!(mme, dir.path().join("RUN1.mme"));
        for name in [
            "RUN1.mme",
            "Channel/RUN1.chn",
            "Channel/RUN1.001",
            "Channel/RUN1.011",
        ] {
            assert!(dir.path().join(name).is_file(), "{name}");
        }
        for path in [dir.path(), mme.as_path()] {
            let read = read_iso_mme(path).unwrap();
            assert_eq!(read.len(), curves.len());
            for ((channel, written), read) in curves.iter().zip(&read) {
                assert_eq!(read.name, channel.code);
                assert_eq!(read.t.len(), written.t.len());
                for (a, b) in read.t.iter().zip(&written.t) {
                    assert!((a - b).abs() < 1e-15, "{}: t {a} != {b}", channel.code);
                }
                let back = channel.to_product(read);
                assert_eq!(back.name, channel.quantity());
                for (a, b) in back.values.iter().zip(&written.values) {
                    if channel.scale == 1.0 {
                        assert_eq!(a, b, "{}", channel.code);
                    } else {
                        assert!(
                            (a - b).abs() <= 1e-15 * b.abs(),
                            "{}: {a} != {b}",
                            channel.code
                        );
                    }
                }
            }
        }
        let units: Vec<String> = read_iso_mme(dir.path())
            .unwrap()
            .into_iter()
            .map(|c| c.unit)
            .collect();
        assert_eq!(units[0], "rad/s^2");
        assert_eq!(units[4], "N*m");
        assert_eq!(units[8], "m/s^2");
        let moment = read_curve(dir.path(), Some("??NECKUP????MOY?"), None).unwrap();
        assert_eq!(moment.name, "S1NECKUP00VHMOY0");
        let text = std::fs::read_to_string(dir.path().join("Channel/RUN1.005")).unwrap();
        let head: Vec<&str> = text.lines().take(13).collect();
        assert_eq!(
            head,
            [
                "Name of the channel         :Upper neck moment Y",
                "Laboratory channel code     :NOVALUE",
                "Customer channel code       :NOVALUE",
                "Channel code                :S1NECKUP00VHMOY0",
                "Direction                   :Y",
                "Reference system            :local",
                "Data source                 :calculation",
                "Unit                        :Nm",
                "Channel frequency class     :NOVALUE",
                "Sampling interval           :0.0001",
                "Time of first sample        :0.0",
                "Number of samples           :301",
                "Reference channel           :implicit",
            ]
        );
        let chn = std::fs::read_to_string(dir.path().join("Channel/RUN1.chn")).unwrap();
        assert!(chn.starts_with(
            "Number of channels          :11\n\
             Name of channel 001         :S1HEAD0000VHAAY0 / Head angular acceleration Y\n"
        ));
    }

    /// A test written by hand, as another tool would: capitals, CRLF, Latin-1, a time of
    /// first sample before 0, units in g, kN, Nm, rad/s**2 and °.
    #[test]
    fn a_hand_written_test_reads() {
        let dir = tempfile::tempdir().unwrap();
        let channel_dir = dir.path().join("CHANNEL");
        std::fs::create_dir(&channel_dir).unwrap();
        std::fs::write(
            dir.path().join("HAND.MME"),
            "Data format edition number  :1.6\r\nTitle                       :by hand\r\n",
        )
        .unwrap();
        std::fs::write(
            channel_dir.join("HAND.CHN"),
            "Instrumentation standard    :SAE J211\r\n\
             Number of channels          :4\r\n\
             Name of channel 001         :11THSP0100BRACXA / T1 X\r\n\
             Name of channel 002         :11NECKUP00BRFOXA\r\n\
             Name of channel 003         :11NECKUP00BRMOYB / upper neck My\r\n\
             Name of channel 004         :11HEAD0000BRANYA / head angle\r\n",
        )
        .unwrap();
        let data = |code: &str, unit: &[u8], values: &str| -> Vec<u8> {
            let mut text = format!(
                "Channel code                :{code}\r\n\
                 Time of test                :10:32:45\r\n\
                 Sampling interval           :5.0E-4\r\n\
                 Time of first sample        :-1.0E-3\r\n\
                 Number of samples           :3\r\n\
                 Reference channel           :implicit\r\n\
                 Unit                        :"
            )
            .into_bytes();
            text.extend_from_slice(unit);
            text.extend_from_slice(b"\r\n");
            text.extend_from_slice(values.as_bytes());
            text
        };
        let files: [(&str, Vec<u8>); 4] = [
            (
                "HAND.001",
                data("11THSP0100BRACXA", b"g", "1.0E+0\r\n-2.5E-1\r\n0\r\n"),
            ),
            (
                "HAND.002",
                data("11NECKUP00BRFOXA", b"kN", "0.25\r\n-1.5E-1\r\n1\r\n"),
            ),
            (
                "HAND.003",
                data("11NECKUP00BRMOYB", b"Nm", "12.5\r\n-3\r\n0.0\r\n\r\n"),
            ),
            (
                "HAND.004",
                data("11HEAD0000BRANYA", &[0xB0], "90\r\n-45\r\n0\r\n"),
            ),
        ];
        for (name, bytes) in files {
            std::fs::write(channel_dir.join(name), bytes).unwrap();
        }
        let curves = read_curves(&dir.path().join("HAND.MME")).unwrap();
        let t = [-1e-3, -1e-3 + 5e-4, -1e-3 + 2.0 * 5e-4];
        let expected: [(&str, &str, [f64; 3]); 4] = [
            ("11THSP0100BRACXA", "m/s^2", [9.81, -0.25 * 9.81, 0.0]),
            ("11NECKUP00BRFOXA", "N", [250.0, -150.0, 1000.0]),
            ("11NECKUP00BRMOYB", "N*m", [12.5, -3.0, 0.0]),
            (
                "11HEAD0000BRANYA",
                "rad",
                [90f64.to_radians(), (-45f64).to_radians(), 0.0],
            ),
        ];
        assert_eq!(curves.len(), 4);
        for (curve, (code, unit, values)) in curves.iter().zip(expected) {
            assert_eq!((curve.name.as_str(), curve.unit.as_str()), (code, unit));
            assert_eq!(curve.values, values, "{code}");
            assert_eq!(curve.t, t, "{code}");
        }
        assert!(
            curves[1]
                .source
                .ends_with("HAND.002 channel `11NECKUP00BRFOXA`")
        );
        // The product's channel matched, whatever the dummy, test object and filter.
        let channels = default_channels();
        let moment = channels.iter().find(|c| c.product == "moment_oc").unwrap();
        assert!(moment.matches(&curves[2].name));
        assert_eq!(moment.frame, Frame::Link("oc_head".into()));
        let force = read_curve(dir.path(), Some("11NECKUP00BRFOXA"), Some(Dimension::FORCE));
        assert_eq!(force.unwrap().values, [250.0, -150.0, 1000.0]);
    }

    /// A one-channel test whose data file header is `header`, for the error cases.
    fn one_channel(dir: &Path, code: &str, header: &str, values: &str) {
        std::fs::create_dir_all(dir.join("Channel")).unwrap();
        std::fs::write(dir.join("T.mme"), "Title :t\n").unwrap();
        let chn = format!("Number of channels :1\nName of channel 001 :{code} / x\n");
        std::fs::write(dir.join("Channel/T.chn"), chn).unwrap();
        let data = format!("Channel code :{code}\n{header}{values}");
        std::fs::write(dir.join("Channel/T.001"), data).unwrap();
    }

    #[test]
    fn bad_tests_are_one_clear_error() {
        let ok = "Unit :N\nSampling interval :0.001\nTime of first sample :0\n";
        let cases: &[(&str, &str, &str, Option<Dimension>, &str)] = &[
            (
                "S1NECKUP00VHFOX0",
                "Unit :N\nTime of first sample :0\n",
                "1\n",
                None,
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: `Sampling interval` is missing",
            ),
            (
                "S1NECKUP00VHFOX0",
                "Unit :N\nSampling interval :0.001\n",
                "1\n",
                None,
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: `Time of first sample` is missing",
            ),
            (
                "S1NECKUP00VHFOX0",
                "Unit :N\nSampling interval :-1\nTime of first sample :0\n",
                "1\n",
                None,
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: `Sampling interval` is `-1`, not \
                 a positive number of seconds",
            ),
            (
                "S1NECKUP00VHFOX0",
                "Sampling interval :0.001\nTime of first sample :0\n",
                "1\n",
                None,
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: `Unit` is missing",
            ),
            (
                "S1NECKUP00VHFOX0",
                "Unit :g\nSampling interval :0.001\nTime of first sample :0\n",
                "1\n",
                None,
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: `g` is a mass (kg), expected a \
                 force (N)",
            ),
            (
                "S1NECKUP00VHFOX0",
                ok,
                "1\n2\n",
                Some(Dimension::MOMENT),
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: the code's physical dimension `FO` \
                 is a force (N), expected a moment (N*m)",
            ),
            (
                "S1NECKUP00VHFOX0",
                ok,
                "1\nNOVALUE\n",
                None,
                "Channel/T.001:6: channel `S1NECKUP00VHFOX0`: `NOVALUE` is not a number",
            ),
            (
                "S1NECKUP00VHFOX0",
                "Number of samples :3\nUnit :N\nSampling interval :0.001\nTime of first sample :0\n",
                "1\n2\n",
                None,
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: `Number of samples` is 3, but the \
                 file holds 2 samples",
            ),
            (
                "S1NECKUP00VHFOX0",
                "Reference channel :explicit\nUnit :N\n",
                "1\n",
                None,
                "Channel/T.001: channel `S1NECKUP00VHFOX0`: `Reference channel` is `explicit`: \
                 only an implicit time axis (`Time of first sample`, `Sampling interval`) is read",
            ),
            (
                "S1NECKUP00VHFOX0",
                ok,
                "",
                None,
                "Channel/T.001: no data rows below the header",
            ),
        ];
        for (code, header, values, expected, message) in cases {
            let dir = tempfile::tempdir().unwrap();
            one_channel(dir.path(), code, header, values);
            let error = read_curve(dir.path(), None, *expected).unwrap_err();
            let message = format!("{}/{message}", dir.path().display());
            assert_eq!(error.to_string(), message);
        }

        let dir = tempfile::tempdir().unwrap();
        let root = dir.path().display();
        one_channel(dir.path(), "S1NECKUP00VHFOX0", ok, "1\n");
        let error = |column| {
            read_curve(dir.path(), Some(column), None)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            error("??NECKLO????FOX?"),
            format!(
                "{root}/Channel/T.chn: no channel `??NECKLO????FOX?`; the channels are \
                 `S1NECKUP00VHFOX0`"
            )
        );
        std::fs::write(
            dir.path().join("Channel/T.chn"),
            "Name of channel 001 :S1NECKUP00VHFOX0\nName of channel 002 :S1NECKUP00VHFOZ0\n",
        )
        .unwrap();
        assert_eq!(
            error("S1NECKUP00VHFO??"),
            format!(
                "{root}/Channel/T.chn: `S1NECKUP00VHFO??` matches several channels: \
                 `S1NECKUP00VHFOX0`, `S1NECKUP00VHFOZ0`"
            )
        );
        assert_eq!(
            error("S1NECKUP00VHFOZ0"),
            format!(
                "{root}/Channel/T.chn: channel `S1NECKUP00VHFOZ0`: no data file \
                 {root}/Channel/T.002"
            )
        );
        let none = read_curve(dir.path(), None, None).unwrap_err().to_string();
        assert_eq!(
            none,
            format!("{root}/Channel/T.chn: name one of `S1NECKUP00VHFOX0`, `S1NECKUP00VHFOZ0`")
        );
        std::fs::remove_file(dir.path().join("Channel/T.chn")).unwrap();
        assert_eq!(
            read_curves(dir.path()).unwrap_err().to_string(),
            format!("{root}/T.mme: not an ISO-MME test: no Channel/T.chn")
        );
        std::fs::write(dir.path().join("U.mme"), "").unwrap();
        assert_eq!(
            read_curves(dir.path()).unwrap_err().to_string(),
            format!("{root}: not an ISO-MME test: several .mme files: `T.mme`, `U.mme`")
        );
        let empty = tempfile::tempdir().unwrap();
        assert_eq!(
            read_curves(empty.path()).unwrap_err().to_string(),
            format!(
                "{}: not an ISO-MME test: no .mme file",
                empty.path().display()
            )
        );
    }

    /// A `.chn` cut short lists fewer channels than its `Number of channels`.
    #[test]
    fn a_truncated_channel_list_is_refused() {
        let ok = "Unit :N\nSampling interval :0.001\nTime of first sample :0\n";
        let dir = tempfile::tempdir().unwrap();
        one_channel(dir.path(), "S1NECKUP00VHFOX0", ok, "1\n");
        let chn = dir.path().join("Channel/T.chn");
        let error = |text: &str| {
            std::fs::write(&chn, text).unwrap();
            read_curves(dir.path())
                .map(|_| ())
                .map_err(|e| e.to_string())
        };
        let listed = "Name of channel 001 :S1NECKUP00VHFOX0 / x\n";
        assert_eq!(
            error(&format!("Number of channels :3\n{listed}")),
            Err(format!(
                "{}: `Number of channels` is 3, but the file lists 1 channel: it may be \
                 truncated",
                chn.display()
            ))
        );
        assert_eq!(
            error(&format!("Number of channels :one\n{listed}")),
            Err(format!(
                "{}: `Number of channels` is `one`, not a whole number",
                chn.display()
            ))
        );
        assert_eq!(error(&format!("Number of channels :1\n{listed}")), Ok(()));
        // without the count, the channels listed are all there is
        assert_eq!(error(listed), Ok(()));
    }

    #[test]
    fn curves_that_cannot_be_written_are_refused_before_any_file() {
        let dir = tempfile::tempdir().unwrap();
        let channels = default_channels();
        let mut curves = sample_curves(&channels[..2]);
        let error = write_iso_mme(dir.path(), "a/b", &curves, "").unwrap_err();
        assert_eq!(
            error.to_string(),
            "test name `a/b`: use letters, digits, `-` and `_`"
        );
        curves[1].1.t[7] += 3e-5;
        let error = write_iso_mme(dir.path(), "T", &curves, "").unwrap_err();
        assert_eq!(
            error.to_string(),
            "sample head_cg_ax: channel S1HEAD0000VHACX0: the samples are not evenly spaced \
             (sample 7 at 0.00073 s, not 0.0007 s): ISO-MME needs one sampling interval"
        );
        curves[1].1.t[7] -= 3e-5;
        curves[0].1.values[3] = f64::INFINITY;
        let error = write_iso_mme(dir.path(), "T", &curves, "").unwrap_err();
        assert_eq!(
            error.to_string(),
            "sample head_ang_acc: channel S1HEAD0000VHAAY0: sample 3 is not a finite number"
        );
        curves[0].0.code = "S1HEAD0000VHAAY".into();
        let error = write_iso_mme(dir.path(), "T", &curves, "").unwrap_err();
        assert_eq!(
            error.to_string(),
            "sample head_ang_acc: channel S1HEAD0000VHAAY: an ISO code is 16 capital letters \
             and digits"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
