//! From the YAML text to a validated [`Model`]: every problem reported at once, with place.

use crate::error::{Diagnostic, Diagnostics, SpecError};
use crate::model::{self, Model};
use crate::raw::{self, Quantity};
use crate::source_map::SourceMap;
use crate::units::{Dimension, parse_quantity};
use std::collections::BTreeMap;
use std::path::Path;

/// Default gravitational acceleration (m/s²).
pub const DEFAULT_GRAVITY: f64 = 9.81;
/// Default simulated time (s).
pub const DEFAULT_DURATION: f64 = 0.3;
/// Default output sample rate (Hz): crash-test data are sampled at 10 kHz.
pub const DEFAULT_SAMPLE_RATE: f64 = 10_000.0;

/// Parse and check a model from its text.
///
/// `file` names the source in diagnostics, `name` is the model's name and `base_dir` is
/// where relative paths (a pulse CSV) are resolved.
pub fn parse_model(
    text: &str,
    file: &str,
    name: &str,
    base_dir: Option<&Path>,
) -> Result<Model, SpecError> {
    let map = SourceMap::new(text);
    let raw: raw::ModelFile = match serde_norway::from_str(text) {
        Ok(raw) => raw,
        Err(error) => {
            return Err(SpecError::Invalid(Diagnostics(vec![serde_diagnostic(
                file, &map, &error,
            )])));
        }
    };
    let mut checker = Checker {
        file,
        map: &map,
        diagnostics: Vec::new(),
        base_dir,
    };
    let model = checker.model(&raw, name);
    let mut diagnostics = checker.diagnostics;
    if diagnostics.is_empty() {
        if let Some(model) = model {
            return Ok(model);
        }
    }
    diagnostics.sort_by(|a, b| (a.line, a.column).cmp(&(b.line, b.column)));
    diagnostics.dedup();
    Err(SpecError::Invalid(Diagnostics(diagnostics)))
}

/// Turn a serde error into a diagnostic, splitting its `path: message at line L column C`.
fn serde_diagnostic(file: &str, map: &SourceMap, error: &serde_norway::Error) -> Diagnostic {
    let mut message = error.to_string();
    if let Some(at) = message.rfind(" at line ") {
        message.truncate(at);
    }
    let mut path = String::new();
    if let Some((head, tail)) = message.split_once(": ") {
        let looks_like_path = !head.is_empty()
            && head
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '[' | ']'));
        if looks_like_path {
            path = head.to_string();
            message = tail.to_string();
        }
    }
    let (line, column) = match error.location() {
        Some(location) => (location.line(), location.column()),
        None => {
            let location = map.locate(&path);
            (location.line, location.column)
        }
    };
    Diagnostic {
        file: file.to_string(),
        line,
        column,
        path,
        message,
    }
}

struct Checker<'a> {
    file: &'a str,
    map: &'a SourceMap,
    diagnostics: Vec<Diagnostic>,
    base_dir: Option<&'a Path>,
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

    /// Convert a quantity to SI; `None` (and a diagnostic) when it cannot be.
    fn quantity(&mut self, path: &str, quantity: &Quantity, dimension: Dimension) -> Option<f64> {
        let result = match quantity {
            Quantity::Number(value) if value.is_finite() => Ok(*value),
            Quantity::Number(value) => Err(format!("`{value}` is not a finite number")),
            Quantity::Text(text) => parse_quantity(text, dimension).map_err(|e| e.to_string()),
        };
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

    /// A value that must satisfy `ok`, described by `rule` (e.g. "must be positive").
    fn require(&mut self, path: &str, value: Option<f64>, ok: fn(f64) -> bool, rule: &str) {
        if let Some(v) = value {
            if !ok(v) {
                self.error(path, format!("{rule}, got {v}"));
            }
        }
    }

    fn name(&mut self, path: &str, name: &str, seen: &mut BTreeMap<String, String>, kind: &str) {
        let valid = name.starts_with(|c: char| c.is_ascii_lowercase())
            && name
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
        if !valid {
            self.error(
                path,
                format!("{kind} name `{name}` must be snake_case (a-z, 0-9, _), starting with a letter"),
            );
        }
        if name == "seat" {
            self.error(path, "`seat` is reserved for the ground of the chain");
        }
        if let Some(first) = seen.get(name) {
            let first = first.clone();
            self.error(path, format!("duplicate {kind} name `{name}` (first at {first})"));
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
        let mut model = Model {
            name: name.to_string(),
            description: raw.description.clone(),
            gravity: gravity?,
            links,
            pivots,
            bodies,
            head_restraint: None,
            pulse: pulse?,
            posture,
            scenario: scenario?,
        };
        self.massless_ends(&model, &order);
        model.head_restraint = match &raw.head_restraint {
            Some(hr) => Some(self.head_restraint(hr, &model)?),
            None => None,
        };
        Some(model)
    }

    fn links(&mut self, links: &[raw::Link]) -> Vec<Option<model::Link>> {
        let mut seen = BTreeMap::new();
        if links.is_empty() {
            self.error("links", "a model needs at least one link");
        }
        links
            .iter()
            .enumerate()
            .map(|(i, link)| {
                let at = |field: &str| format!("links[{i}].{field}");
                self.name(&at("name"), &link.name, &mut seen, "link");
                let mass = self.quantity(&at("mass"), &link.mass, Dimension::MASS);
                self.require(&at("mass"), mass, |m| m >= 0.0, "mass must not be negative");
                let length = self.quantity(&at("length"), &link.length, Dimension::LENGTH);
                self.require(&at("length"), length, |l| l > 0.0, "length must be positive");
                let cg = match &link.cg {
                    Some(q) => self.quantity(&at("cg"), q, Dimension::LENGTH),
                    None => length.map(|l| l / 2.0),
                };
                if let (Some(cg), Some(length)) = (cg, length) {
                    if !(0.0..=length).contains(&cg) {
                        self.error(
                            &at("cg"),
                            format!("cg must lie on the link, between 0 and its length {length} m, got {cg}"),
                        );
                    }
                }
                let inertia = match &link.inertia {
                    Quantity::Text(t) if t.trim() == "uniform rod" => match (mass, length) {
                        (Some(m), Some(l)) => Some(m * l * l / 12.0),
                        _ => None,
                    },
                    q => self.quantity(&at("inertia"), q, Dimension::INERTIA),
                };
                self.require(
                    &at("inertia"),
                    inertia,
                    |v| v >= 0.0,
                    "inertia must not be negative",
                );
                let angle = self.quantity(&at("angle"), &link.angle, Dimension::ANGLE);
                Some(model::Link {
                    name: link.name.clone(),
                    mass: mass.filter(|m| *m >= 0.0)?,
                    length: length.filter(|l| *l > 0.0)?,
                    cg: cg?,
                    inertia: inertia.filter(|v| *v >= 0.0)?,
                    angle: angle?,
                })
            })
            .collect()
    }

    /// The chain from the seat upward as `(link index, pivot index)` pairs.
    fn chain(
        &mut self,
        raw: &raw::ModelFile,
        links: &[Option<model::Link>],
    ) -> Option<Vec<(usize, usize)>> {
        let link_index = |name: &str| raw.links.iter().position(|l| l.name == name);
        let mut ok = true;
        let mut seen = BTreeMap::new();
        // For each link, the pivot below it; for each "below" end, the pivot on it.
        let mut pivot_below_link: BTreeMap<usize, usize> = BTreeMap::new();
        let mut pivot_on: BTreeMap<Option<usize>, usize> = BTreeMap::new();
        if raw.pivots.is_empty() {
            self.error("pivots", "a model needs at least one pivot, on the seat");
            ok = false;
        }
        for (j, pivot) in raw.pivots.iter().enumerate() {
            let at = |field: &str| format!("pivots[{j}].{field}");
            self.name(&at("name"), &pivot.name, &mut seen, "pivot");
            let above = link_index(&pivot.above);
            let below = if pivot.below == "seat" {
                Some(None)
            } else {
                link_index(&pivot.below).map(Some)
            };
            if above.is_none() {
                self.error(
                    &at("above"),
                    format!("no link named `{}`", pivot.above),
                );
                ok = false;
            }
            if below.is_none() {
                self.error(
                    &at("below"),
                    format!("no link named `{}` (the root pivot has `below: seat`)", pivot.below),
                );
                ok = false;
            }
            if let (Some(above), Some(below)) = (above, below) {
                if below == Some(above) {
                    self.error(&at("above"), "a pivot cannot join a link to itself");
                    ok = false;
                    continue;
                }
                if let Some(&other) = pivot_below_link.get(&above) {
                    self.error(
                        &at("above"),
                        format!(
                            "link `{}` already sits on pivot `{}`",
                            pivot.above, raw.pivots[other].name
                        ),
                    );
                    ok = false;
                }
                pivot_below_link.insert(above, j);
                if let Some(&other) = pivot_on.get(&below) {
                    let end = below.map_or("the seat".to_string(), |b| {
                        format!("link `{}`", raw.links[b].name)
                    });
                    self.error(
                        &at("below"),
                        format!(
                            "{end} already carries pivot `{}`: only serial chains are supported",
                            raw.pivots[other].name
                        ),
                    );
                    ok = false;
                }
                pivot_on.insert(below, j);
            }
        }
        if !ok {
            return None;
        }
        if !pivot_on.contains_key(&None) && !raw.pivots.is_empty() {
            self.error("pivots", "no pivot has `below: seat`: the chain is not rooted at the seat");
            return None;
        }
        // Walk up from the seat.
        let mut order = Vec::new();
        let mut end = None;
        while let Some(&j) = pivot_on.get(&end) {
            let above = link_index(&raw.pivots[j].above)?;
            if order.iter().any(|&(l, _)| l == above) {
                break;
            }
            order.push((above, j));
            end = Some(above);
        }
        for (i, link) in raw.links.iter().enumerate() {
            if !order.iter().any(|&(l, _)| l == i) {
                let why = if pivot_below_link.contains_key(&i) {
                    "is not connected to the seat through the chain of pivots"
                } else {
                    "sits on no pivot"
                };
                self.error(&format!("links[{i}].name"), format!("link `{}` {why}", link.name));
                ok = false;
            }
        }
        if !ok || links.iter().any(Option::is_none) {
            return None;
        }
        Some(order)
    }

    fn pivots(&mut self, pivots: &[raw::Pivot]) -> Vec<Option<model::Pivot>> {
        pivots
            .iter()
            .enumerate()
            .map(|(j, pivot)| {
                let at = |field: &str| format!("pivots[{j}].{field}");
                let spring = self.spring(&at("spring"), &pivot.spring);
                let damping = self.optional(
                    &at("damping"),
                    pivot.damping.as_ref(),
                    Dimension::ROTATIONAL_DAMPING,
                    0.0,
                );
                self.require(&at("damping"), damping, |c| c >= 0.0, "damping must not be negative");
                let neutral = match &pivot.neutral {
                    Some(q) => Some(Some(self.quantity(&at("neutral"), q, Dimension::ANGLE)?)),
                    None => Some(None),
                };
                Some(model::Pivot {
                    name: pivot.name.clone(),
                    spring: spring?,
                    damping: damping.filter(|c| *c >= 0.0)?,
                    neutral: neutral?,
                })
            })
            .collect()
    }

    fn spring(&mut self, path: &str, spring: &raw::Spring) -> Option<model::Spring> {
        let at = |field: &str| format!("{path}.{field}");
        match (&spring.flexion, &spring.extension, &spring.table) {
            (Some(flexion), Some(extension), None) => {
                let k = Dimension::ROTATIONAL_STIFFNESS;
                let flexion = self.quantity(&at("flexion"), flexion, k);
                let extension = self.quantity(&at("extension"), extension, k);
                let rule = "stiffness must not be negative";
                self.require(&at("flexion"), flexion, |v| v >= 0.0, rule);
                self.require(&at("extension"), extension, |v| v >= 0.0, rule);
                Some(model::Spring::Bilinear {
                    flexion: flexion.filter(|v| *v >= 0.0)?,
                    extension: extension.filter(|v| *v >= 0.0)?,
                })
            }
            (None, None, Some(table)) => {
                let points = self.table(
                    &at("table"),
                    table,
                    (Dimension::ANGLE, Dimension::MOMENT),
                    "rotation",
                )?;
                let moment_at_zero = piecewise_linear(&points, 0.0);
                if moment_at_zero.abs() > 1e-9 {
                    self.error(
                        &at("table"),
                        format!("the moment at zero rotation must be 0 N*m so the posture holds, got {moment_at_zero}"),
                    );
                    return None;
                }
                Some(model::Spring::Table { points })
            }
            (_, _, Some(_)) => {
                self.error(path, "give either `table` or `flexion` and `extension`, not both");
                None
            }
            (None, _, None) => {
                self.error(path, "missing field `flexion` (or give a `table`)");
                None
            }
            (Some(_), None, None) => {
                self.error(path, "missing field `extension`");
                None
            }
        }
    }

    /// A table of pairs with strictly increasing first column.
    fn table(
        &mut self,
        path: &str,
        rows: &[(Quantity, Quantity)],
        dimensions: (Dimension, Dimension),
        first: &str,
    ) -> Option<Vec<(f64, f64)>> {
        if rows.len() < 2 {
            self.error(path, "a table needs at least two rows");
            return None;
        }
        let mut points = Vec::with_capacity(rows.len());
        let mut ok = true;
        for (i, (x, y)) in rows.iter().enumerate() {
            let x = self.quantity(&format!("{path}[{i}][0]"), x, dimensions.0);
            let y = self.quantity(&format!("{path}[{i}][1]"), y, dimensions.1);
            match (x, y) {
                (Some(x), Some(y)) => points.push((x, y)),
                _ => ok = false,
            }
        }
        if !ok {
            return None;
        }
        for i in 1..points.len() {
            if points[i].0 <= points[i - 1].0 {
                self.error(
                    &format!("{path}[{i}][0]"),
                    format!(
                        "{first} must increase strictly from row to row: {} follows {}",
                        points[i].0,
                        points[i - 1].0
                    ),
                );
                return None;
            }
        }
        Some(points)
    }

    fn bodies(
        &mut self,
        bodies: &[raw::Body],
        links: &[raw::Link],
        order: Option<&[(usize, usize)]>,
    ) -> Vec<Option<model::Body>> {
        let mut seen = BTreeMap::new();
        bodies
            .iter()
            .enumerate()
            .map(|(b, body)| {
                let at = |field: &str| format!("bodies[{b}].{field}");
                self.name(&at("name"), &body.name, &mut seen, "body");
                let link = links.iter().position(|l| l.name == body.link);
                if link.is_none() {
                    self.error(&at("link"), format!("no link named `{}`", body.link));
                }
                let mass = self.quantity(&at("mass"), &body.mass, Dimension::MASS);
                self.require(&at("mass"), mass, |m| m >= 0.0, "mass must not be negative");
                let inertia = self.quantity(&at("inertia"), &body.inertia, Dimension::INERTIA);
                self.require(
                    &at("inertia"),
                    inertia,
                    |v| v >= 0.0,
                    "inertia must not be negative",
                );
                let offset_along = self.optional(
                    &at("offset_along"),
                    body.offset_along.as_ref(),
                    Dimension::LENGTH,
                    0.0,
                );
                let offset_normal = self.optional(
                    &at("offset_normal"),
                    body.offset_normal.as_ref(),
                    Dimension::LENGTH,
                    0.0,
                );
                // Index in chain order.
                let link = order?.iter().position(|&(l, _)| Some(l) == link)?;
                Some(model::Body {
                    name: body.name.clone(),
                    link,
                    mass: mass.filter(|m| *m >= 0.0)?,
                    inertia: inertia.filter(|v| *v >= 0.0)?,
                    offset_along: offset_along?,
                    offset_normal: offset_normal?,
                })
            })
            .collect()
    }

    /// Every link angle must move some inertia, or the mass matrix is singular.
    fn massless_ends(&mut self, model: &Model, order: &[(usize, usize)]) {
        let carries = |i: usize| {
            let link = &model.links[i];
            let own = link.inertia > 0.0 || (link.mass > 0.0 && link.cg > 0.0);
            let body = model.bodies.iter().any(|b| {
                b.link == i
                    && (b.inertia > 0.0
                        || (b.mass > 0.0
                            && (link.length + b.offset_along != 0.0 || b.offset_normal != 0.0)))
            });
            let above = model.links[i + 1..].iter().any(|l| l.mass > 0.0)
                || model.bodies.iter().any(|b| b.link > i && b.mass > 0.0);
            own || body || above
        };
        for i in 0..model.links.len() {
            if !carries(i) {
                let raw_index = order[i].0;
                self.error(
                    &format!("links[{raw_index}].mass"),
                    format!(
                        "link `{}` is massless at the end of the chain and carries no body: its angle would have no inertia",
                        model.links[i].name
                    ),
                );
            }
        }
    }

    fn head_restraint(
        &mut self,
        hr: &raw::HeadRestraint,
        model: &Model,
    ) -> Option<model::HeadRestraint> {
        let at = |field: &str| format!("head_restraint.{field}");
        let body = model.bodies.iter().position(|b| b.name == hr.body);
        if body.is_none() {
            self.error(&at("body"), format!("no body named `{}`", hr.body));
        }
        let head_radius = self.quantity(&at("head_radius"), &hr.head_radius, Dimension::LENGTH);
        self.require(&at("head_radius"), head_radius, |r| r > 0.0, "head radius must be positive");
        let backset = self.quantity(&at("backset"), &hr.backset, Dimension::LENGTH);
        self.require(
            &at("backset"),
            backset,
            |b| b >= 0.0,
            "backset must not be negative: the head would start inside the head restraint",
        );
        let stiffness = self.quantity(&at("stiffness"), &hr.stiffness, Dimension::STIFFNESS);
        self.require(&at("stiffness"), stiffness, |k| k >= 0.0, "stiffness must not be negative");
        let damping = self.quantity(&at("damping"), &hr.damping, Dimension::HUNT_CROSSLEY_DAMPING);
        self.require(&at("damping"), damping, |d| d >= 0.0, "damping must not be negative");
        Some(model::HeadRestraint {
            enabled: hr.enabled.unwrap_or(true),
            body: body?,
            head_radius: head_radius.filter(|r| *r > 0.0)?,
            backset: backset.filter(|b| *b >= 0.0)?,
            stiffness: stiffness.filter(|k| *k >= 0.0)?,
            damping: damping.filter(|d| *d >= 0.0)?,
        })
    }

    fn pulse(&mut self, pulse: &raw::Pulse) -> Option<model::Pulse> {
        match pulse {
            raw::Pulse::HalfSine { delta_v, duration } => {
                let delta_v = self.quantity("pulse.half_sine.delta_v", delta_v, Dimension::SPEED);
                let at = "pulse.half_sine.duration";
                let duration = self.quantity(at, duration, Dimension::TIME);
                self.require(at, duration, |t| t > 0.0, "duration must be positive");
                Some(model::Pulse::HalfSine {
                    delta_v: delta_v?,
                    duration: duration.filter(|t| *t > 0.0)?,
                })
            }
            raw::Pulse::TwoVehicle {
                bullet_mass,
                target_mass,
                bullet_speed,
                bumper_stiffness,
            } => {
                let at = |field: &str| format!("pulse.two_vehicle.{field}");
                let positive = |v: f64| v > 0.0;
                let bullet_mass = self.quantity(&at("bullet_mass"), bullet_mass, Dimension::MASS);
                self.require(&at("bullet_mass"), bullet_mass, positive, "mass must be positive");
                let target_mass = self.quantity(&at("target_mass"), target_mass, Dimension::MASS);
                self.require(&at("target_mass"), target_mass, positive, "mass must be positive");
                let bullet_speed =
                    self.quantity(&at("bullet_speed"), bullet_speed, Dimension::SPEED);
                let k = self.quantity(&at("bumper_stiffness"), bumper_stiffness, Dimension::STIFFNESS);
                self.require(&at("bumper_stiffness"), k, positive, "stiffness must be positive");
                Some(model::Pulse::TwoVehicle {
                    bullet_mass: bullet_mass.filter(|v| positive(*v))?,
                    target_mass: target_mass.filter(|v| positive(*v))?,
                    bullet_speed: bullet_speed?,
                    bumper_stiffness: k.filter(|v| positive(*v))?,
                })
            }
            raw::Pulse::Table { points, csv } => {
                let dimensions = (Dimension::TIME, Dimension::ACCELERATION);
                let points = match (points, csv) {
                    (Some(points), None) => {
                        self.table("pulse.table.points", points, dimensions, "time")?
                    }
                    (None, Some(csv)) => {
                        let rows = self.read_csv("pulse.table.csv", csv)?;
                        self.table("pulse.table.csv", &rows, dimensions, "time")?
                    }
                    _ => {
                        self.error("pulse.table", "give exactly one of `points` and `csv`");
                        return None;
                    }
                };
                Some(model::Pulse::Table {
                    points,
                    csv: csv.clone(),
                })
            }
        }
    }

    /// Read a two-column CSV (time s, acceleration m/s²; a header line is allowed).
    fn read_csv(&mut self, path: &str, csv: &str) -> Option<Vec<(Quantity, Quantity)>> {
        let file = match self.base_dir {
            Some(dir) => dir.join(csv),
            None => Path::new(csv).to_path_buf(),
        };
        let text = match std::fs::read_to_string(&file) {
            Ok(text) => text,
            Err(error) => {
                self.error(path, format!("cannot read {}: {error}", file.display()));
                return None;
            }
        };
        let mut rows = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            let numbers: Vec<Option<f64>> = cells.iter().map(|c| c.parse().ok()).collect();
            match numbers.as_slice() {
                [Some(t), Some(a)] => rows.push((Quantity::Number(*t), Quantity::Number(*a))),
                _ if rows.is_empty() && n == 0 => {} // a header
                _ => {
                    self.error(
                        path,
                        format!(
                            "{}:{}: expected two numbers `time, acceleration`, got `{line}`",
                            file.display(),
                            n + 1
                        ),
                    );
                    return None;
                }
            }
        }
        Some(rows)
    }

    fn scenario(&mut self, scenario: Option<&raw::Scenario>) -> Option<model::Scenario> {
        let field = |f: fn(&raw::Scenario) -> &Option<Quantity>| scenario.and_then(|s| f(s).as_ref());
        let positive = |v: f64| v > 0.0;
        let duration = self.optional(
            "scenario.duration",
            field(|s| &s.duration),
            Dimension::TIME,
            DEFAULT_DURATION,
        );
        self.require("scenario.duration", duration, positive, "duration must be positive");
        let sample_rate = self.optional(
            "scenario.sample_rate",
            field(|s| &s.sample_rate),
            Dimension::FREQUENCY,
            DEFAULT_SAMPLE_RATE,
        );
        self.require(
            "scenario.sample_rate",
            sample_rate,
            positive,
            "sample rate must be positive",
        );
        let awareness = self.optional(
            "scenario.awareness",
            field(|s| &s.awareness),
            Dimension::NONE,
            1.0,
        );
        self.require("scenario.awareness", awareness, positive, "awareness must be positive");
        Some(model::Scenario {
            duration: duration.filter(|v| positive(*v))?,
            sample_rate: sample_rate.filter(|v| positive(*v))?,
            awareness: awareness.filter(|v| positive(*v))?,
        })
    }
}

/// Linear interpolation through `points`, extended by the end segments.
pub fn piecewise_linear(points: &[(f64, f64)], x: f64) -> f64 {
    let n = points.len();
    if n == 0 {
        return 0.0;
    }
    if n == 1 {
        return points[0].1;
    }
    let segment = points.partition_point(|p| p.0 <= x).clamp(1, n - 1);
    let (x0, y0) = points[segment - 1];
    let (x1, y1) = points[segment];
    y0 + (y1 - y0) * (x - x0) / (x1 - x0)
}
