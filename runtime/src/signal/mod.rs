//! Sampled curves as a crash-test laboratory treats them: the CFC filter, resampling onto a
//! common grid and the ISO/TS 18571 rating of a model curve against a measured one; the
//! characteristic average and corridors of several measured curves.
//!
//! Every function is pure: it takes slices of samples (`f64`, in any one unit) and returns
//! new vectors, or a [`SignalError`] that says why the input is refused. Times are in s and
//! rates in Hz. Nothing here reads or writes a file, and no output of `whiplash simulate` is
//! filtered: a caller applies these functions to channels it chooses.
//!
//! - [`cfc`]: the SAE J211-1 / ISO 6487 channel frequency class filter.
//! - [`mod@resample`]: linear interpolation onto the uniform grid two curves share.
//! - [`corridor`]: the characteristic average and corridors of several curves of one channel.
//! - [`iso18571`]: the corridor, phase, magnitude and slope ratings of ISO/TS 18571:2024.

pub mod cfc;
pub mod corridor;
mod error;
pub mod iso18571;
pub mod resample;

pub use cfc::{CfcClass, cfc_filter};
pub use error::{CorridorError, SignalError};
pub use iso18571::{Band, Grade, Iso18571Params, Rating, rate};
pub use resample::{common_grid, resample};

/// `Err(NotFinite)` at the first value of `values` that is NaN or infinite.
fn check_finite(what: &'static str, values: &[f64]) -> Result<(), SignalError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(SignalError::NotFinite { what, index }),
        None => Ok(()),
    }
}

/// `Err(NotPositive)` unless `value` is finite and greater than 0.
fn check_positive(what: &'static str, value: f64) -> Result<(), SignalError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SignalError::NotPositive { what, value })
    }
}

/// `Err(LengthMismatch)` unless `values` has `expected` elements.
fn check_length(what: &'static str, values: &[f64], expected: usize) -> Result<(), SignalError> {
    if values.len() == expected {
        Ok(())
    } else {
        Err(SignalError::LengthMismatch {
            what,
            len: values.len(),
            expected,
        })
    }
}
