//! The crash pulse: a half-sine, a two-vehicle impact or a table, given inline or as a CSV file.

use super::{Checker, Sign};
use crate::limits;
use crate::model;
use crate::raw::{self, Quantity};
use crate::units::Dimension;
use std::path::Path;

impl Checker<'_> {
    pub(super) fn pulse(&mut self, pulse: &raw::Pulse) -> Option<model::Pulse> {
        match pulse {
            raw::Pulse::HalfSine { delta_v, duration } => {
                let delta_v = self.quantity("pulse.half_sine.delta_v", delta_v, Dimension::SPEED);
                let duration = self.signed(
                    "pulse.half_sine.duration",
                    duration,
                    Dimension::TIME,
                    Sign::Positive,
                    "duration",
                );
                Some(model::Pulse::HalfSine {
                    delta_v: delta_v?,
                    duration: duration?,
                })
            }
            raw::Pulse::TwoVehicle {
                bullet_mass,
                target_mass,
                bullet_speed,
                bumper_stiffness,
            } => {
                let at = |field: &str| format!("pulse.two_vehicle.{field}");
                let positive = Sign::Positive;
                let mass = Dimension::MASS;
                let bullet_mass =
                    self.signed(&at("bullet_mass"), bullet_mass, mass, positive, "mass");
                let target_mass =
                    self.signed(&at("target_mass"), target_mass, mass, positive, "mass");
                let bullet_speed =
                    self.quantity(&at("bullet_speed"), bullet_speed, Dimension::SPEED);
                let k = self.signed(
                    &at("bumper_stiffness"),
                    bumper_stiffness,
                    Dimension::STIFFNESS,
                    positive,
                    "stiffness",
                );
                Some(model::Pulse::TwoVehicle {
                    bullet_mass: bullet_mass?,
                    target_mass: target_mass?,
                    bullet_speed: bullet_speed?,
                    bumper_stiffness: k?,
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
                    (Some(_), Some(_)) => {
                        self.error(
                            "pulse.table.csv",
                            "give exactly one of `points` and `csv`, not both",
                        );
                        return None;
                    }
                    (None, None) => {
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
        let read = limits::read_file_at_most(&file, limits::MAX_DATA_BYTES).and_then(|bytes| {
            bytes
                .map(String::from_utf8)
                .transpose()
                .map_err(|_| limits::not_utf8())
        });
        let text = match read {
            Ok(Some(text)) => text,
            Ok(None) => {
                let limit = limits::byte_size(limits::MAX_DATA_BYTES);
                self.error(
                    path,
                    format!(
                        "cannot read the pulse file {}: it holds more than {limit}, the most a \
                         data file may hold",
                        file.display()
                    ),
                );
                return None;
            }
            Err(error) => {
                let why = match error.kind() {
                    std::io::ErrorKind::NotFound => "no such file".to_string(),
                    _ => error.to_string(),
                };
                self.error(
                    path,
                    format!("cannot read the pulse file {}: {why}", file.display()),
                );
                return None;
            }
        };
        // Line by line, so a bad row is named by its line: `#` starts a comment, blank lines
        // are skipped, a first row that is not two numbers is a header; each line is one CSV
        // record (quoted fields allowed).
        let mut rows = Vec::new();
        let lines = text
            .lines()
            .enumerate()
            .map(|(n, line)| (n + 1, line.trim()))
            .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
        for (k, (line_number, line)) in lines.enumerate() {
            let mut reader = csv::ReaderBuilder::new()
                .has_headers(false)
                .trim(csv::Trim::All)
                .from_reader(line.as_bytes());
            let numbers: Vec<Option<f64>> = match reader.records().next() {
                Some(Ok(record)) => record.iter().map(|c| c.parse().ok()).collect(),
                _ => Vec::new(),
            };
            match numbers.as_slice() {
                [Some(t), Some(a)] => rows.push((Quantity::Number(*t), Quantity::Number(*a))),
                _ if k == 0 => {} // a header
                _ => {
                    self.error(
                        path,
                        format!(
                            "{}:{line_number}: expected two numbers `time, acceleration`, got `{line}`",
                            file.display(),
                        ),
                    );
                    return None;
                }
            }
        }
        Some(rows)
    }
}
