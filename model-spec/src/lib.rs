//! The YAML language of whiplash neck models: schema, units and validation.
//!
//! A model is a planar serial chain of rigid links rooted at a pivot on the seat, with
//! rotational springs and dampers at the pivots, rigid bodies (the head) fixed to links,
//! an optional head restraint contact and a crash pulse.
//! [`load`] reads a file and returns a validated [`Model`] in SI units, or every problem
//! found, each with file, line, column and field path.
//!
//! ```
//! let text = r#"
//! links:
//!   - { name: rod, mass: 1 kg, length: 50 cm, inertia: uniform rod, angle: 10 deg }
//! pivots:
//!   - name: base
//!     below: seat
//!     above: rod
//!     spring: { flexion: 10 N*m/rad, extension: 20 N*m/rad }
//! pulse:
//!   half_sine: { delta_v: 20 km/h, duration: 100 ms }
//! "#;
//! let model = whiplash_spec::parse(text, "rod.yaml").unwrap();
//! assert_eq!(model.links[0].length, 0.5);
//! assert_eq!(model.pulse.half_sine(), Some((50.0 / 9.0, 0.1)));
//! ```

mod check;
pub mod error;
pub mod examples;
pub mod limits;
pub mod model;
pub mod muscles;
mod parameters;
pub mod raw;
pub mod source_map;
pub mod units;
mod write;

pub use check::{
    DEFAULT_DURATION, DEFAULT_GRAVITY, DEFAULT_SAMPLE_RATE, DEFAULT_T1_COLUMNS, T1Column, T1Files,
    check_plausible, parse_model, parse_model_with, pchip, pchip_slopes, piecewise_linear,
    plausible_bound,
};
pub use error::{Diagnostic, Diagnostics, SpecError};
pub use model::{Model, Parameter, ParameterError, T1Axes, T1Motion, T1Signal};
pub use units::{Dimension, UnitError, parse_quantity, parse_quantity_with_unit};

use std::path::Path;

/// Read and check the model file at `path`; the model is named by the file's stem. A file
/// larger than [`limits::MAX_MODEL_BYTES`] is refused, read no further than that.
pub fn load(path: &Path) -> Result<Model, SpecError> {
    load_with(path, None)
}

/// [`load`], with `files` to read a `scenario.t1_motion.file` (without it such a file is a
/// diagnostic).
pub fn load_with(path: &Path, files: Option<&dyn T1Files>) -> Result<Model, SpecError> {
    let read_error = |source| SpecError::Read {
        path: path.to_path_buf(),
        source,
    };
    let bytes = limits::read_file_at_most(path, limits::MAX_MODEL_BYTES)
        .map_err(read_error)?
        .ok_or_else(|| SpecError::TooLarge {
            path: path.to_path_buf(),
            limit: limits::MAX_MODEL_BYTES,
        })?;
    let text = String::from_utf8(bytes).map_err(|_| read_error(limits::not_utf8()))?;
    let name = model_name(path);
    parse_model_with(
        &text,
        &path.display().to_string(),
        &name,
        path.parent(),
        files,
    )
}

/// Check a model from text; `file` names it in diagnostics and gives its name (the stem).
pub fn parse(text: &str, file: &str) -> Result<Model, SpecError> {
    let path = Path::new(file);
    parse_model(text, file, &model_name(path), path.parent())
}

/// The name of the model in the file at `path`: its stem (`four-segment`).
pub fn model_name(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "model".to_string())
}
