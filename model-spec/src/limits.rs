//! The sizes past which input is refused, so that a hostile or mistaken file gives an error
//! instead of exhausting memory or time: how much of a file is read, how deep YAML nests and
//! how many samples an output grid holds. Each is listed in `docs/outputs.md` ("Limits").

use std::io::Read;
use std::path::Path;

/// The most a model file (YAML) may hold (bytes): 64 MiB. A model is a few kilobytes; a
/// fitted model with a measured pulse of a million samples written inline is some 40 MB.
pub const MAX_MODEL_BYTES: u64 = 64 << 20;

/// The most a data file may hold (bytes): 1 GiB. This covers a model's pulse CSV and every
/// measured-curve file (a CSV file, an ISO-MME test's `.mme`, `.chn` and channel files); the
/// product's own `channels.csv` at the largest output grid is some 700 MB.
pub const MAX_DATA_BYTES: u64 = 1 << 30;

/// The deepest mappings and sequences may nest in a model file: 64 levels. A model nests five
/// (`pulse.table.points[i][j]`); parsing YAML nested 100 000 deep took minutes.
pub const MAX_NESTING: usize = 64;

/// The most intervals an output grid may have: `scenario.duration` × `scenario.sample_rate` ≤
/// 1 000 000 (1 MHz over 1 s), so at most 1 000 001 samples. The grid, the trajectory and
/// every channel are allocated at this length before the run.
pub const MAX_OUTPUT_INTERVALS: f64 = 1e6;

/// The bytes of `reader`, of which no more than `limit` + 1 are read: `None` when it holds
/// more than `limit` (a device that never ends, as `/dev/zero`, among them).
pub fn read_at_most(reader: impl Read, limit: u64) -> std::io::Result<Option<Vec<u8>>> {
    let mut bytes = Vec::new();
    reader
        .take(limit.saturating_add(1))
        .read_to_end(&mut bytes)?;
    Ok((bytes.len() as u64 <= limit).then_some(bytes))
}

/// The bytes of the file at `path`, as [`read_at_most`].
pub fn read_file_at_most(path: &Path, limit: u64) -> std::io::Result<Option<Vec<u8>>> {
    read_at_most(std::fs::File::open(path)?, limit)
}

/// Text read from a file that is not UTF-8, as `std::fs::read_to_string` reports it.
pub(crate) fn not_utf8() -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::InvalidData,
        "stream did not contain valid UTF-8",
    )
}

/// A size in bytes as a message gives it: `64 MiB`, `1 GiB`, `1000 bytes`.
pub fn byte_size(bytes: u64) -> String {
    const UNITS: [(u64, &str); 3] = [(1 << 30, "GiB"), (1 << 20, "MiB"), (1 << 10, "KiB")];
    for (size, unit) in UNITS {
        if bytes >= size && bytes.is_multiple_of(size) {
            return format!("{} {unit}", bytes / size);
        }
    }
    format!("{bytes} bytes")
}

/// Whether an output grid of `duration` (s) at `sample_rate` (Hz) stays within
/// [`MAX_OUTPUT_INTERVALS`]; the message says how many samples it would have.
pub fn check_output_grid(duration: f64, sample_rate: f64) -> Result<(), String> {
    let intervals = duration * sample_rate;
    if intervals <= MAX_OUTPUT_INTERVALS {
        return Ok(());
    }
    Err(format!(
        "{} Hz over {} s is {} output samples, more than the {} allowed (duration × sample \
         rate at most {})",
        format_number(sample_rate),
        format_number(duration),
        format_count(intervals.floor() + 1.0),
        format_count(MAX_OUTPUT_INTERVALS + 1.0),
        format_count(MAX_OUTPUT_INTERVALS),
    ))
}

/// A number as a message gives it: `0.3`, `1000000000`, `1e300`.
fn format_number(value: f64) -> String {
    if value.abs() >= 1e15 {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

/// A whole number as a count: `300000001`, or `3e300` past what a u64 holds.
fn format_count(count: f64) -> String {
    if count < 1e18 {
        format!("{}", count as u64)
    } else {
        format!("{count:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reader_that_never_ends_is_read_to_the_limit_only() {
        // `repeat` never ends: without the limit this would read until memory runs out.
        assert_eq!(read_at_most(std::io::repeat(b'a'), 1000).unwrap(), None);
        let short = read_at_most(&b"links: []"[..], 9).unwrap();
        assert_eq!(short.as_deref(), Some(&b"links: []"[..]));
        assert_eq!(read_at_most(&b"links: []"[..], 8).unwrap(), None);
    }

    #[test]
    fn sizes_and_grids_read_as_messages() {
        assert_eq!(byte_size(MAX_MODEL_BYTES), "64 MiB");
        assert_eq!(byte_size(MAX_DATA_BYTES), "1 GiB");
        assert_eq!(byte_size(1000), "1000 bytes");
        assert_eq!(check_output_grid(0.3, 10_000.0), Ok(()));
        assert_eq!(check_output_grid(1.0, 1e6), Ok(()));
        assert_eq!(
            check_output_grid(0.3, 1e9).unwrap_err(),
            "1000000000 Hz over 0.3 s is 300000001 output samples, more than the 1000001 \
             allowed (duration × sample rate at most 1000000)"
        );
        assert_eq!(
            check_output_grid(1e300, 1e300).unwrap_err(),
            "1e300 Hz over 1e300 s is inf output samples, more than the 1000001 allowed \
             (duration × sample rate at most 1000000)"
        );
    }
}
