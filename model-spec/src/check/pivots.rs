//! The pivots' springs (bilinear, stiffening past a range of motion, or tabulated, linear or
//! smooth) and dampers (with a factor of the deflection).

use super::{Checker, Sign, pchip, pchip_slopes, piecewise_linear};
use crate::model;
use crate::raw::{self, Quantity};
use crate::units::Dimension;

impl Checker<'_> {
    pub(super) fn pivots(&mut self, pivots: &[raw::Pivot]) -> Vec<Option<model::Pivot>> {
        pivots
            .iter()
            .enumerate()
            .map(|(j, pivot)| {
                let at = |field: &str| format!("pivots[{j}].{field}");
                let spring = self.spring(&at("spring"), &pivot.spring);
                let damping = self.signed_optional(
                    &at("damping"),
                    pivot.damping.as_ref(),
                    Dimension::ROTATIONAL_DAMPING,
                    0.0,
                    Sign::NonNegative,
                    "damping",
                );
                let damping_factor = match &pivot.damping_factor {
                    Some(rows) => self.damping_factor(&at("damping_factor"), rows).map(Some),
                    None => Some(None),
                };
                let neutral = match &pivot.neutral {
                    Some(q) => self.quantity(&at("neutral"), q, Dimension::ANGLE).map(Some),
                    None => Some(None),
                };
                Some(model::Pivot {
                    name: pivot.name.clone(),
                    spring: spring?,
                    damping: damping?,
                    damping_factor: damping_factor?,
                    neutral: neutral?,
                })
            })
            .collect()
    }

    fn spring(&mut self, path: &str, spring: &raw::Spring) -> Option<model::Spring> {
        let at = |field: &str| format!("{path}.{field}");
        let raw::Spring {
            flexion,
            extension,
            table,
            smooth_table,
            range_of_motion,
        } = spring;
        if let (Some(_), Some(_)) = (table, smooth_table) {
            self.error(
                &at("smooth_table"),
                "give either `table` or `smooth_table`, not both",
            );
            return None;
        }
        if range_of_motion.is_some() && (table.is_some() || smooth_table.is_some()) {
            self.error(
                &at("range_of_motion"),
                "a range of motion stiffens the two stiffnesses: give it with `flexion` and `extension`, not with a table",
            );
            return None;
        }
        match (flexion, extension, table, smooth_table) {
            (Some(flexion), Some(extension), None, None) => {
                let k = Dimension::ROTATIONAL_STIFFNESS;
                let nonnegative = Sign::NonNegative;
                let flexion = self.signed(&at("flexion"), flexion, k, nonnegative, "stiffness");
                let extension =
                    self.signed(&at("extension"), extension, k, nonnegative, "stiffness");
                match range_of_motion {
                    None => Some(model::Spring::Bilinear {
                        flexion: flexion?,
                        extension: extension?,
                    }),
                    Some(range) => {
                        let rom = |field: &str| at(&format!("range_of_motion.{field}"));
                        let past_flexion = self.stiffening(&rom("flexion"), &range.flexion);
                        let past_extension = self.stiffening(&rom("extension"), &range.extension);
                        Some(model::Spring::RangeOfMotion {
                            flexion: flexion?,
                            extension: extension?,
                            past_flexion: past_flexion?,
                            past_extension: past_extension?,
                        })
                    }
                }
            }
            (None, None, Some(table), None) => {
                let points = self.table(
                    &at("table"),
                    table,
                    (Dimension::ANGLE, Dimension::MOMENT),
                    "rotation",
                )?;
                self.relaxed_at_zero(&at("table"), piecewise_linear(&points, 0.0))?;
                Some(model::Spring::Table { points })
            }
            (None, None, None, Some(rows)) => {
                let path = at("smooth_table");
                let points = self.table(
                    &path,
                    rows,
                    (Dimension::ANGLE, Dimension::MOMENT),
                    "rotation",
                )?;
                // a smooth table stiffens: a moment that falls would be a spring that gives way
                if let Some(i) = (1..points.len()).find(|&i| points[i].1 < points[i - 1].1) {
                    self.error(
                        &format!("{path}[{i}][1]"),
                        format!(
                            "the moment of a smooth table must not decrease from row to row: `{}` follows `{}`",
                            rows[i].1.text(),
                            rows[i - 1].1.text()
                        ),
                    );
                    return None;
                }
                self.relaxed_at_zero(&path, pchip(&points, 0.0).0)?;
                Some(model::Spring::SmoothTable { points })
            }
            (_, _, Some(_), _) | (_, _, _, Some(_)) => {
                let table = if table.is_some() {
                    "table"
                } else {
                    "smooth_table"
                };
                self.error(
                    &at(table),
                    format!("give either `{table}` or `flexion` and `extension`, not both"),
                );
                None
            }
            (None, _, None, None) => {
                self.error(path, "missing field `flexion` (or give a `table`)");
                None
            }
            (Some(_), None, None, None) => {
                self.error(path, "missing field `extension`");
                None
            }
        }
    }

    /// `None` (and a diagnostic at `path`) unless a table's moment at zero rotation is 0.
    fn relaxed_at_zero(&mut self, path: &str, moment_at_zero: f64) -> Option<()> {
        if moment_at_zero.abs() > 1e-9 {
            self.error(
                path,
                format!(
                    "the bending moment at zero rotation must be 0 N*m (the posture preload holds the initial posture), got {moment_at_zero} N*m"
                ),
            );
            return None;
        }
        Some(())
    }

    /// The stiffening past one limit of a range of motion.
    fn stiffening(&mut self, path: &str, raw: &raw::Stiffening) -> Option<model::Stiffening> {
        let at = |field: &str| format!("{path}.{field}");
        let raw::Stiffening {
            limit,
            moment,
            scale,
        } = raw;
        let angle = Dimension::ANGLE;
        let limit = self.signed(&at("limit"), limit, angle, Sign::NonNegative, "limit");
        let moment = self.signed(
            &at("moment"),
            moment,
            Dimension::MOMENT,
            Sign::NonNegative,
            "moment scale",
        );
        let scale = self.signed(&at("scale"), scale, angle, Sign::Positive, "angle scale");
        Some(model::Stiffening {
            limit: limit?,
            moment: moment?,
            scale: scale?,
        })
    }

    /// A damping factor's table: factors not negative, and not falling towards either end,
    /// where the cubic goes on linearly with its end slope and would turn negative.
    fn damping_factor(
        &mut self,
        path: &str,
        rows: &[(Quantity, Quantity)],
    ) -> Option<Vec<(f64, f64)>> {
        let points = self.table(path, rows, (Dimension::ANGLE, Dimension::NONE), "rotation")?;
        if let Some(i) = points.iter().position(|p| p.1 < 0.0) {
            self.error(
                &format!("{path}[{i}][1]"),
                format!("damping factor must not be negative, got {}", points[i].1),
            );
            return None;
        }
        let slopes = pchip_slopes(&points);
        let n = points.len();
        // the end slope has the sign of the end segment's secant, or is 0
        let falling = [(0, slopes[0] > 0.0), (n - 1, slopes[n - 1] < 0.0)];
        if let Some(&(i, _)) = falling.iter().find(|(_, falls)| *falls) {
            let (end, side) = if i == 0 {
                ("first", "below")
            } else {
                ("last", "above")
            };
            self.error(
                &format!("{path}[{i}][1]"),
                format!(
                    "the damping factor must not fall towards the {end} row, as it goes on with its end slope {side} the table and would turn negative: `{}` at the {end} row, `{}` next to it",
                    rows[i].1.text(),
                    rows[if i == 0 { 1 } else { n - 2 }].1.text()
                ),
            );
            return None;
        }
        Some(points)
    }
}
