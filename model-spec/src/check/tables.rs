//! Tables of pairs (a tabulated spring, a damping factor, a tabulated pulse) and the
//! interpolations through them: piecewise linear, and the monotone cubic (PCHIP).

use super::Checker;
use crate::raw::Quantity;
use crate::units::Dimension;

impl Checker<'_> {
    /// A table of pairs with strictly increasing first column.
    pub(super) fn table(
        &mut self,
        path: &str,
        rows: &[(Quantity, Quantity)],
        dimensions: (Dimension, Dimension),
        first: &str,
    ) -> Option<Vec<(f64, f64)>> {
        if rows.len() < 2 {
            self.error(
                path,
                format!("a table needs at least two rows, got {}", rows.len()),
            );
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
                        "{first} must increase strictly from row to row: `{}` follows `{}`",
                        rows[i].0.text(),
                        rows[i - 1].0.text()
                    ),
                );
                return None;
            }
        }
        Some(points)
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

/// The monotone piecewise cubic Hermite interpolant (PCHIP, Fritsch–Carlson, as SciPy's
/// `PchipInterpolator`) through `points` (strictly increasing in x, at least two) at `x`,
/// extended beyond the ends linearly by its end slopes: the value and the slope.
///
/// The slopes at the points: at an inner point the weighted harmonic mean of the two secants
/// beside it, `(w1 + w2)/(w1/δ_{k−1} + w2/δ_k)` with `w1 = 2h_k + h_{k−1}` and
/// `w2 = h_k + 2h_{k−1}`, or 0 where the secants differ in sign or one is 0; at an end the
/// one-sided three-point estimate `((2h_0 + h_1)δ_0 − h_0δ_1)/(h_0 + h_1)`, 0 when its sign is
/// not δ_0's, and 3δ_0 when δ_0 and δ_1 differ in sign and it is larger than that; with two
/// points the secant. Between monotone points it is monotone, and it is C¹ everywhere.
pub fn pchip(points: &[(f64, f64)], x: f64) -> (f64, f64) {
    let n = points.len();
    if n < 2 {
        return (points.first().map_or(0.0, |p| p.1), 0.0);
    }
    let slopes = pchip_slopes(points);
    let k = points.partition_point(|p| p.0 <= x);
    if k == 0 || k == n {
        let (end, d) = if k == 0 {
            (points[0], slopes[0])
        } else {
            (points[n - 1], slopes[n - 1])
        };
        return (end.1 + d * (x - end.0), d);
    }
    let ((x0, y0), (x1, y1)) = (points[k - 1], points[k]);
    let (d0, d1) = (slopes[k - 1], slopes[k]);
    let h = x1 - x0;
    let delta = (y1 - y0) / h;
    let c2 = (3.0 * delta - 2.0 * d0 - d1) / h;
    let c3 = (d0 + d1 - 2.0 * delta) / (h * h);
    let s = x - x0;
    (
        y0 + s * (d0 + s * (c2 + s * c3)),
        d0 + s * (2.0 * c2 + s * 3.0 * c3),
    )
}

/// The slopes of [`pchip`] at its points.
pub fn pchip_slopes(points: &[(f64, f64)]) -> Vec<f64> {
    let n = points.len();
    let h: Vec<f64> = points.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let delta: Vec<f64> = points
        .windows(2)
        .zip(&h)
        .map(|(w, h)| (w[1].1 - w[0].1) / h)
        .collect();
    if n == 2 {
        return vec![delta[0]; 2];
    }
    let sign = |v: f64| {
        if v > 0.0 {
            1
        } else if v < 0.0 {
            -1
        } else {
            0
        }
    };
    let edge = |h0: f64, h1: f64, m0: f64, m1: f64| {
        let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
        if sign(d) != sign(m0) {
            0.0
        } else if sign(m0) != sign(m1) && d.abs() > 3.0 * m0.abs() {
            3.0 * m0
        } else {
            d
        }
    };
    let mut d = vec![0.0; n];
    d[0] = edge(h[0], h[1], delta[0], delta[1]);
    d[n - 1] = edge(h[n - 2], h[n - 3], delta[n - 2], delta[n - 3]);
    for k in 1..n - 1 {
        let (before, after) = (delta[k - 1], delta[k]);
        if sign(before) != sign(after) || before == 0.0 || after == 0.0 {
            continue;
        }
        let w1 = 2.0 * h[k] + h[k - 1];
        let w2 = h[k] + 2.0 * h[k - 1];
        d[k] = (w1 + w2) / (w1 / before + w2 / after);
    }
    d
}
