//! From the YAML text to a validated [`Model`]: every problem reported at once, with place.
//!
//! This file holds the entry point, the checker's conversions and the assembly of the
//! model in chain order; each part of the document is checked in its own file.

use crate::error::{Diagnostic, Diagnostics, SpecError};
use crate::limits::MAX_NESTING;
use crate::model::{self, Model};
use crate::raw::{self, Quantity};
use crate::source_map::SourceMap;
use crate::units::{Dimension, parse_quantity};
use std::collections::BTreeMap;
use std::path::Path;

mod chain;
mod head_restraint;
mod muscles;
mod pivots;
mod pulse;
mod ranges;
mod scenario;
mod serde_errors;
mod t1_motion;
mod tables;

pub use ranges::{check_plausible, plausible_bound};
pub use t1_motion::{DEFAULT_T1_COLUMNS, T1Column, T1Files};
pub use tables::{pchip, pchip_slopes, piecewise_linear};

use serde_errors::serde_diagnostic;

/// Default gravitational acceleration (m/s²).
pub const DEFAULT_GRAVITY: f64 = crate::units::G;
/// Default simulated time (s).
pub const DEFAULT_DURATION: f64 = 0.3;
/// Default output sample rate (Hz): crash-test data are sampled at 10 kHz.
pub const DEFAULT_SAMPLE_RATE: f64 = 10_000.0;

/// Parse and check a model from its text. A text nested deeper than
/// [`MAX_NESTING`](crate::limits::MAX_NESTING) gets that one diagnostic, and is not parsed on.
///
/// `file` names the source in diagnostics, `name` is the model's name and `base_dir` is
/// where relative paths (a pulse CSV) are resolved.
pub fn parse_model(
    text: &str,
    file: &str,
    name: &str,
    base_dir: Option<&Path>,
) -> Result<Model, SpecError> {
    parse_model_with(text, file, name, base_dir, None)
}

/// [`parse_model`], with `files` to read a `scenario.t1_motion.file` (without it such a file
/// is a diagnostic).
pub fn parse_model_with(
    text: &str,
    file: &str,
    name: &str,
    base_dir: Option<&Path>,
    files: Option<&dyn T1Files>,
) -> Result<Model, SpecError> {
    let map = SourceMap::new(text);
    if let Some((path, location)) = map.too_deep() {
        return Err(SpecError::Invalid(Diagnostics(vec![Diagnostic {
            file: file.to_string(),
            line: location.line,
            column: location.column,
            path: path.to_string(),
            message: format!(
                "nested deeper than {MAX_NESTING} levels, the most a model file may nest"
            ),
        }])));
    }
    let raw: raw::ModelFile = match serde_norway::from_str(text) {
        Ok(raw) => raw,
        Err(error) => {
            return Err(SpecError::Invalid(Diagnostics(vec![serde_diagnostic(
                text, file, &map, &error,
            )])));
        }
    };
    check_document(&raw, file, name, &map, base_dir, files)
}

/// Check a document already read (by serde from `file`, whose places `map` knows, or made in
/// memory with an empty map): the model, or every diagnostic sorted by place.
pub(crate) fn check_document(
    raw: &raw::ModelFile,
    file: &str,
    name: &str,
    map: &SourceMap,
    base_dir: Option<&Path>,
    files: Option<&dyn T1Files>,
) -> Result<Model, SpecError> {
    let mut checker = Checker {
        file,
        map,
        diagnostics: Vec::new(),
        base_dir,
        files,
    };
    let model = checker.model(raw, name);
    let mut diagnostics = checker.diagnostics;
    if diagnostics.is_empty()
        && let Some(model) = model
    {
        return Ok(model);
    }
    diagnostics.sort_by_key(|d| (d.line, d.column));
    diagnostics.dedup();
    Err(SpecError::Invalid(Diagnostics(diagnostics)))
}

/// The sign a value must have.
#[derive(Clone, Copy)]
enum Sign {
    /// Greater than zero.
    Positive,
    /// Zero or more.
    NonNegative,
}

/// Something with a name in the file: a link or a body.
trait Named {
    fn name(&self) -> &str;
}

impl Named for raw::Link {
    fn name(&self) -> &str {
        &self.name
    }
}

impl Named for raw::Body {
    fn name(&self) -> &str {
        &self.name
    }
}

/// The names there are, for a message: `links: `torso`, `neck``.
fn names<T: Named>(kind: &str, items: &[T]) -> String {
    if items.is_empty() {
        return format!("the model has no {kind}");
    }
    let names: Vec<String> = items.iter().map(|i| format!("`{}`", i.name())).collect();
    format!("{kind}: {}", names.join(", "))
}

/// A value in SI with its unit, for messages: `-0.01 m`.
fn show(value: f64, dimension: Dimension) -> String {
    if dimension == Dimension::NONE {
        format!("{value}")
    } else {
        format!("{value} {dimension}")
    }
}

struct Checker<'a> {
    file: &'a str,
    map: &'a SourceMap,
    diagnostics: Vec<Diagnostic>,
    base_dir: Option<&'a Path>,
    /// The reader of a T1 motion's file, when the caller has one.
    files: Option<&'a dyn T1Files>,
}

impl Checker<'_> {
    fn error(&mut self, path: &str, message: impl Into<String>) {
        let location = self.map.locate(path);
        self.diagnostics.push(Diagnostic {
            file: self.file.to_string(),
            line: location.line,
            column: location.column,
            path: path.to_string(),
            message: message.into(),
        });
    }

    /// Convert a quantity to SI, within the plausible range of its dimension
    /// ([`check_plausible`]); `None` (and a diagnostic) when it cannot be.
    fn quantity(&mut self, path: &str, quantity: &Quantity, dimension: Dimension) -> Option<f64> {
        let result = match quantity {
            Quantity::Number(value) if value.is_finite() => Ok(*value),
            Quantity::Number(value) if value.is_nan() => {
                Err("must be a finite number, got .nan".to_string())
            }
            Quantity::Number(value) => Err(format!(
                "must be a finite number, got {}",
                if *value > 0.0 { ".inf" } else { "-.inf" }
            )),
            Quantity::Text(text) => parse_quantity(text, dimension).map_err(|e| e.to_string()),
        }
        .and_then(|value| check_plausible(value, dimension).map(|()| value));
        result.map_err(|message| self.error(path, message)).ok()
    }

    fn optional(
        &mut self,
        path: &str,
        quantity: Option<&Quantity>,
        dimension: Dimension,
        default: f64,
    ) -> Option<f64> {
        match quantity {
            Some(q) => self.quantity(path, q, dimension),
            None => Some(default),
        }
    }

    /// Check the sign of a converted value: `what` names it in the message ("mass").
    fn sign(
        &mut self,
        path: &str,
        value: Option<f64>,
        dimension: Dimension,
        sign: Sign,
        what: &str,
    ) -> Option<f64> {
        let value = value?;
        let (ok, rule) = match sign {
            Sign::Positive => (value > 0.0, "must be positive"),
            Sign::NonNegative => (value >= 0.0, "must not be negative"),
        };
        if ok {
            Some(value)
        } else {
            self.error(
                path,
                format!("{what} {rule}, got {}", show(value, dimension)),
            );
            None
        }
    }

    /// Convert a quantity and check its sign.
    fn signed(
        &mut self,
        path: &str,
        quantity: &Quantity,
        dimension: Dimension,
        sign: Sign,
        what: &str,
    ) -> Option<f64> {
        let value = self.quantity(path, quantity, dimension);
        self.sign(path, value, dimension, sign, what)
    }

    /// Convert an optional quantity (or take its default) and check its sign.
    fn signed_optional(
        &mut self,
        path: &str,
        quantity: Option<&Quantity>,
        dimension: Dimension,
        default: f64,
        sign: Sign,
        what: &str,
    ) -> Option<f64> {
        let value = self.optional(path, quantity, dimension, default);
        self.sign(path, value, dimension, sign, what)
    }

    fn name(&mut self, path: &str, name: &str, seen: &mut BTreeMap<String, String>, kind: &str) {
        let valid = name.starts_with(|c: char| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !valid {
            self.error(
                path,
                format!(
                    "{kind} name `{name}` must be snake_case (a-z, 0-9, _), starting with a letter"
                ),
            );
        }
        if name == "seat" {
            self.error(path, "`seat` is reserved for the ground of the chain");
        }
        if let Some(first) = seen.get(name) {
            let line = self.map.locate(first).line;
            self.error(
                path,
                format!("duplicate {kind} name `{name}` (first at line {line})"),
            );
        } else {
            seen.insert(name.to_string(), path.to_string());
        }
    }

    fn model(&mut self, raw: &raw::ModelFile, name: &str) -> Option<Model> {
        let gravity = self.optional(
            "gravity",
            raw.gravity.as_ref(),
            Dimension::ACCELERATION,
            DEFAULT_GRAVITY,
        );
        let links = self.links(&raw.links);
        let order = self.chain(raw, &links);
        let pivots = self.pivots(&raw.pivots);
        let bodies = self.bodies(&raw.bodies, &raw.links, order.as_deref());
        let head_restraint = raw
            .head_restraint
            .as_ref()
            .map(|hr| self.head_restraint(hr, &raw.bodies));
        let (muscles, muscle_groups) = self.muscles(raw, order.as_deref());
        let muscles_active = self.muscle_state(raw);
        let pulse = self.pulse(&raw.pulse);
        let scenario = self.scenario(raw.scenario.as_ref());
        let posture = match raw.posture.unwrap_or(raw::Posture::Equilibrium) {
            raw::Posture::Equilibrium => model::Posture::Equilibrium,
            raw::Posture::None => model::Posture::None,
        };

        // Assemble in chain order; everything below needs the chain to be sound.
        let order = order?;
        let links: Vec<model::Link> = order
            .iter()
            .map(|&(link, _)| links[link].clone())
            .collect::<Option<_>>()?;
        let pivots: Vec<model::Pivot> = order
            .iter()
            .map(|&(_, pivot)| pivots[pivot].clone())
            .collect::<Option<_>>()?;
        let bodies: Vec<model::Body> = bodies.into_iter().collect::<Option<_>>()?;
        let muscles: Vec<model::Muscle> = muscles.into_iter().collect::<Option<_>>()?;
        let muscle_groups: Vec<model::MuscleGroup> =
            muscle_groups.into_iter().collect::<Option<_>>()?;
        let scenario = model::Scenario {
            muscles_active: muscles_active?,
            ..scenario?
        };
        let model = Model {
            name: name.to_string(),
            description: raw.description.clone(),
            gravity: gravity?,
            links,
            pivots,
            bodies,
            head_restraint: match head_restraint {
                Some(hr) => Some(hr?),
                None => None,
            },
            pulse: pulse?,
            posture,
            muscles,
            muscle_groups,
            scenario,
        };
        self.massless_ends(&model, &order);
        self.muscle_paths(&model, raw);
        Some(model)
    }
}
