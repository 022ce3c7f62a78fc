//! A characteristic average and statistical response corridors of several measured curves
//! of one channel (the volunteers of a test series), point-wise or by arc length.
//!
//! - [`pointwise`]: every curve resampled onto the uniform grid over the interval all of them
//!   cover ([`super::resample()`]); at each time the mean and the sample standard deviation
//!   (n − 1); the corridor is mean ± k · SD.
//! - [`arc_length`]: after the arc-length re-parametrisation of Hartlen and Cronin (2022,
//!   Front. Bioeng. Biotechnol. 10:843148). Each curve's time and value are divided by the mean
//!   of the curves' extents in each, its cumulative arc length in that plane is normalised to
//!   0 … 1, and every curve is resampled at common points of normalised arc length. With
//!   `warp_points` > 0 the curves are first registered: each one's arc length is warped by a
//!   piecewise-linear function through (0, 0), `warp_points` evenly spaced interior control
//!   points and (1, 1), the control points chosen to maximise the correlation of the warped
//!   curve with the mean of the others. At each point of arc length the average is the mean
//!   time and the mean value, with the standard deviations in both; the corridor is the
//!   envelope of the ellipses centred on the average with semi-axes k · SD in time and in
//!   value, read time-wise on a uniform grid.
//!
//! The registration here follows the paper's outline only: its cost (the mean of the
//! correlations in time and in value), the bounds on the warp's slopes and the search are
//! this product's own, not the paper's nor ARCGen's. Nothing here reads or writes a file.

use super::{SignalError, common_grid, resample};
use crate::error::CorridorError;

/// How the average and the corridor are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Method {
    /// Mean and standard deviation at each time of a common grid.
    Pointwise,
    /// Mean and standard deviations at common points of normalised arc length.
    ArcLength {
        /// Points of normalised arc length the curves are resampled at (at least 2).
        points: usize,
        /// Interior control points of each curve's warp; 0 registers nothing.
        warp_points: usize,
    },
}

/// Points of arc length when none are asked for.
pub const DEFAULT_ARC_POINTS: usize = 500;

/// The most points of arc length a corridor takes. The curves are linear between their
/// samples, so points past their samples add nothing: 10 000 is a second of a test sampled at
/// 10 kHz, 20 times the default. The registration's work grows with the points (three
/// NBDL tests took 4 s at 1 000 points and 25 s at 10 000 on a loaded machine; the former
/// limit, 1 000 000, took 6 minutes with no sign of progress).
pub const MAX_ARC_POINTS: usize = 10_000;

/// The most interior control points a warp takes: each is searched for in turn, sweep after
/// sweep, so the registration's work grows with their number.
pub const MAX_WARP_POINTS: usize = 100;

/// The steepest a registration's warp may rise, and the inverse the flattest: a segment of
/// arc length is stretched or squeezed at most fourfold, so no feature is warped away.
pub const MAX_WARP_SLOPE: f64 = 4.0;

/// The most samples a corridor's time grid may have (the product's output grid limit).
const MAX_GRID_SAMPLES: f64 = whiplash_spec::limits::MAX_OUTPUT_INTERVALS;

/// The characteristic average: one point per time (point-wise) or per point of arc length.
#[derive(Clone, Debug, PartialEq)]
pub struct Average {
    /// The average's times (s), increasing.
    pub t: Vec<f64>,
    /// Its values, in the curves' unit.
    pub value: Vec<f64>,
    /// The sample standard deviation of the curves' times at each point (s); 0 point-wise.
    pub sd_t: Vec<f64>,
    /// The sample standard deviation of the curves' values at each point, in their unit.
    pub sd_value: Vec<f64>,
}

/// A characteristic average and its corridor.
#[derive(Clone, Debug, PartialEq)]
pub struct Corridor {
    /// How it was made.
    pub method: Method,
    /// The corridor's half-width in standard deviations.
    pub k: f64,
    /// The number of curves.
    pub curves: usize,
    /// The average.
    pub average: Average,
    /// The corridor's uniform time grid (s).
    pub t: Vec<f64>,
    /// Its lower bound at each time of `t`, in the curves' unit.
    pub lower: Vec<f64>,
    /// Its upper bound at each time of `t`, in the curves' unit.
    pub upper: Vec<f64>,
}

/// One curve: strictly increasing times (s) and a value at each, in one unit for all curves.
pub type CurveRef<'a> = (&'a [f64], &'a [f64]);

/// The average and corridor of `curves` by `method`, at `k` standard deviations, the
/// corridor's grid at `rate_hz` (Hz; `None`: the densest curve's mean sample rate).
pub fn corridor(
    curves: &[CurveRef<'_>],
    method: Method,
    k: f64,
    rate_hz: Option<f64>,
) -> Result<Corridor, CorridorError> {
    // Measured tests: one given twice adds no spread but narrows the deviation. (A model's
    // curves of several tests, averaged by `pointwise`, may well repeat.)
    for (index, curve) in curves.iter().enumerate() {
        if let Some(first) = curves[..index].iter().position(|c| c == curve) {
            return Err(CorridorError::Repeated { index, first });
        }
    }
    match method {
        Method::Pointwise => pointwise(curves, k, rate_hz),
        Method::ArcLength {
            points,
            warp_points,
        } => arc_length(curves, k, points, warp_points, rate_hz),
    }
}

/// The point-wise average and corridor: every curve on the uniform grid at `rate_hz` over
/// the interval all cover, the mean and sample standard deviation at each time, and the
/// corridor mean ± `k` · SD on the same grid.
pub fn pointwise(
    curves: &[CurveRef<'_>],
    k: f64,
    rate_hz: Option<f64>,
) -> Result<Corridor, CorridorError> {
    check_curves(curves)?;
    check_k(k)?;
    let start = curves.iter().map(|c| c.0[0]).fold(f64::MIN, f64::max);
    let end = curves
        .iter()
        .map(|c| c.0[c.0.len() - 1])
        .fold(f64::MAX, f64::min);
    if end <= start {
        return Err(CorridorError::NoCommonInterval { start, end });
    }
    let grid = grid(start, end, rate_hz.unwrap_or_else(|| densest_rate(curves)))?;
    let on_grid = curves
        .iter()
        .enumerate()
        .map(|(index, (t, v))| resample(t, v, &grid).map_err(curve_error(index)))
        .collect::<Result<Vec<_>, _>>()?;
    let (value, sd_value) = mean_and_sd(&on_grid, grid.len());
    let lower = value
        .iter()
        .zip(&sd_value)
        .map(|(m, s)| m - k * s)
        .collect();
    let upper = value
        .iter()
        .zip(&sd_value)
        .map(|(m, s)| m + k * s)
        .collect();
    Ok(Corridor {
        method: Method::Pointwise,
        k,
        curves: curves.len(),
        average: Average {
            t: grid.clone(),
            value,
            sd_t: vec![0.0; grid.len()],
            sd_value,
        },
        t: grid,
        lower,
        upper,
    })
}

/// The arc-length average and corridor (the [module](self)'s method): `points` points of
/// normalised arc length, `warp_points` interior control points of each curve's warp (0: no
/// registration), the ellipses' semi-axes `k` standard deviations, the corridor read on a
/// uniform grid at `rate_hz` (Hz; `None`: the densest curve's mean sample rate).
pub fn arc_length(
    curves: &[CurveRef<'_>],
    k: f64,
    points: usize,
    warp_points: usize,
    rate_hz: Option<f64>,
) -> Result<Corridor, CorridorError> {
    check_curves(curves)?;
    check_k(k)?;
    if !(2..=MAX_ARC_POINTS).contains(&points) {
        return Err(CorridorError::Parameter {
            what: "the number of arc-length points",
            value: points as f64,
            range: "from 2 to 10000",
        });
    }
    if warp_points > MAX_WARP_POINTS {
        return Err(CorridorError::Parameter {
            what: "the number of warp control points",
            value: warp_points as f64,
            range: "from 0 to 100",
        });
    }
    let n = curves.len() as f64;
    let extent = |values: &[f64]| {
        let (lo, hi) = values
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        hi - lo
    };
    let t_scale = curves.iter().map(|c| extent(c.0)).sum::<f64>() / n;
    let v_scale = curves.iter().map(|c| extent(c.1)).sum::<f64>() / n;
    // Constant curves have no extent in value: their arc length is their time's alone.
    let v_scale = if v_scale > 0.0 { v_scale } else { 1.0 };
    let s_grid: Vec<f64> = (0..points)
        .map(|j| j as f64 / (points - 1) as f64)
        .collect();
    // Each curve at the common points of normalised arc length, in its own units.
    let mut resampled = Vec::with_capacity(curves.len());
    for (index, (t, v)) in curves.iter().enumerate() {
        let mut s = Vec::with_capacity(t.len());
        let mut length = 0.0;
        s.push(0.0);
        for i in 1..t.len() {
            length += ((t[i] - t[i - 1]) / t_scale).hypot((v[i] - v[i - 1]) / v_scale);
            s.push(length);
        }
        // Time increases strictly, so every step has a length and s increases strictly.
        s.iter_mut().for_each(|si| *si /= length);
        let last = s.len() - 1;
        s[last] = 1.0;
        let at_t = resample(&s, t, &s_grid).map_err(curve_error(index))?;
        let at_v = resample(&s, v, &s_grid).map_err(curve_error(index))?;
        resampled.push(ArcCurve { t: at_t, v: at_v });
    }
    let warps = if warp_points > 0 {
        register(&resampled, &s_grid, warp_points)
    } else {
        vec![Vec::new(); curves.len()]
    };
    let warped: Vec<(Vec<f64>, Vec<f64>)> = resampled
        .iter()
        .zip(&warps)
        .map(|(curve, warp)| curve.warped(&s_grid, warp))
        .collect();
    let times: Vec<Vec<f64>> = warped.iter().map(|w| w.0.clone()).collect();
    let values: Vec<Vec<f64>> = warped.iter().map(|w| w.1.clone()).collect();
    let (mean_t, sd_t) = mean_and_sd(&times, points);
    let (mean_v, sd_v) = mean_and_sd(&values, points);
    let average = Average {
        t: mean_t,
        value: mean_v,
        sd_t,
        sd_value: sd_v,
    };
    let (t, lower, upper) =
        ellipse_envelope(&average, k, rate_hz.unwrap_or_else(|| densest_rate(curves)))?;
    Ok(Corridor {
        method: Method::ArcLength {
            points,
            warp_points,
        },
        k,
        curves: curves.len(),
        average,
        t,
        lower,
        upper,
    })
}

impl Corridor {
    /// The fraction (0 … 1) of the corridor's grid times, within the span of the curve
    /// (`t`, s, strictly increasing; `values` in the corridor's unit), at which the curve lies
    /// between the corridor's bounds (inclusive).
    pub fn fraction_inside(&self, t: &[f64], values: &[f64]) -> Result<f64, CorridorError> {
        let model = |source| CorridorError::Model { source };
        let (start, end) = match (t.first(), t.last()) {
            (Some(&a), Some(&b)) => (a, b),
            _ => {
                return Err(model(SignalError::TooShort {
                    what: "the curve's time",
                    len: t.len(),
                    min: 2,
                }));
            }
        };
        let within: Vec<usize> = (0..self.t.len())
            .filter(|&i| self.t[i] >= start && self.t[i] <= end)
            .collect();
        if within.is_empty() {
            return Err(CorridorError::NoCommonInterval {
                start: start.max(self.t[0]),
                end: end.min(self.t[self.t.len() - 1]),
            });
        }
        let grid: Vec<f64> = within.iter().map(|&i| self.t[i]).collect();
        let at = resample(t, values, &grid).map_err(model)?;
        let inside = within
            .iter()
            .zip(&at)
            .filter(|&(&i, &v)| v >= self.lower[i] && v <= self.upper[i])
            .count();
        Ok(inside as f64 / within.len() as f64)
    }

    /// The characteristic average at the times of `grid` (s, within the average's span), by
    /// linear interpolation: a reference curve for [`super::rate`] on that grid.
    pub fn average_on(&self, grid: &[f64]) -> Result<Vec<f64>, CorridorError> {
        resample(&self.average.t, &self.average.value, grid)
            .map_err(|source| CorridorError::Average { source })
    }
}

/// One curve's time (s) and value at the common points of arc length.
struct ArcCurve {
    t: Vec<f64>,
    v: Vec<f64>,
}

impl ArcCurve {
    /// Time and value at the warped arc length h(s) of each `s`, the warp's interior control
    /// values `warp` (empty: none) at evenly spaced interior points.
    fn warped(&self, s: &[f64], warp: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let h: Vec<f64> = s.iter().map(|&si| warp_at(warp, si)).collect();
        (interpolate(s, &self.t, &h), interpolate(s, &self.v, &h))
    }
}

/// The piecewise-linear warp through (0, 0), (j/(m+1), `warp[j−1]`) and (1, 1) at `s`.
fn warp_at(warp: &[f64], s: f64) -> f64 {
    if warp.is_empty() {
        return s;
    }
    let m = warp.len();
    let knot = |j: usize| j as f64 / (m + 1) as f64;
    let value = |j: usize| match j {
        0 => 0.0,
        j if j == m + 1 => 1.0,
        j => warp[j - 1],
    };
    let j = ((s * (m + 1) as f64).floor() as usize).min(m);
    let fraction = (s - knot(j)) * (m + 1) as f64;
    value(j) + fraction * (value(j + 1) - value(j))
}

/// Values of the curve (`s`, uniform 0 … 1; `values`) at each `at` (within 0 … 1), linearly.
fn interpolate(s: &[f64], values: &[f64], at: &[f64]) -> Vec<f64> {
    let last = s.len() - 1;
    at.iter()
        .map(|&x| {
            let position = (x.clamp(0.0, 1.0) * last as f64).min(last as f64);
            let i = (position.floor() as usize).min(last - 1);
            let fraction = position - i as f64;
            values[i] + fraction * (values[i + 1] - values[i])
        })
        .collect()
}

/// Each curve's warp (its interior control values), each chosen in turn, sweep after sweep,
/// to maximise the mean of the correlations in time and in value of the warped curve with the
/// mean of the other warped curves; the warp's slopes kept within 1/[`MAX_WARP_SLOPE`] …
/// [`MAX_WARP_SLOPE`].
fn register(curves: &[ArcCurve], s: &[f64], m: usize) -> Vec<Vec<f64>> {
    let identity: Vec<f64> = (1..=m).map(|j| j as f64 / (m + 1) as f64).collect();
    let mut warps = vec![identity; curves.len()];
    let mut warped: Vec<(Vec<f64>, Vec<f64>)> = curves
        .iter()
        .zip(&warps)
        .map(|(c, w)| c.warped(s, w))
        .collect();
    let step = 1.0 / (m + 1) as f64;
    for _sweep in 0..30 {
        let mut improved = 0.0_f64;
        for i in 0..curves.len() {
            // The mean of the others.
            let others = |axis: usize| -> Vec<f64> {
                let count = (curves.len() - 1) as f64;
                (0..s.len())
                    .map(|j| {
                        warped
                            .iter()
                            .enumerate()
                            .filter(|&(o, _)| o != i)
                            .map(|(_, w)| if axis == 0 { w.0[j] } else { w.1[j] })
                            .sum::<f64>()
                            / count
                    })
                    .collect()
            };
            let (mean_t, mean_v) = (others(0), others(1));
            // Pearson's correlation is blind to scale: normalising the axes changes nothing
            let score = |warp: &[f64]| {
                let (t, v) = curves[i].warped(s, warp);
                (correlation(&t, &mean_t) + correlation(&v, &mean_v)) / 2.0
            };
            let before = score(&warps[i]);
            let mut best = before;
            for j in 0..m {
                let below = if j == 0 { 0.0 } else { warps[i][j - 1] };
                let above = if j + 1 == m { 1.0 } else { warps[i][j + 1] };
                // the slopes on either side of the control point within the bounds
                let lo = (below + step / MAX_WARP_SLOPE).max(above - step * MAX_WARP_SLOPE);
                let hi = (below + step * MAX_WARP_SLOPE).min(above - step / MAX_WARP_SLOPE);
                if hi <= lo {
                    continue;
                }
                let mut candidate = warps[i].clone();
                let mut at = |x: f64| {
                    candidate[j] = x;
                    score(&candidate)
                };
                // a coarse scan for the basin, then golden-section search within it
                let scan = 24;
                let (mut best_x, mut best_score) = (warps[i][j], best);
                for q in 0..=scan {
                    let x = lo + (hi - lo) * q as f64 / scan as f64;
                    let value = at(x);
                    if value > best_score {
                        (best_x, best_score) = (x, value);
                    }
                }
                let width = (hi - lo) / scan as f64;
                let (mut a, mut b) = ((best_x - width).max(lo), (best_x + width).min(hi));
                let ratio = (5f64.sqrt() - 1.0) / 2.0;
                let (mut x1, mut x2) = (b - ratio * (b - a), a + ratio * (b - a));
                let (mut f1, mut f2) = (at(x1), at(x2));
                for _ in 0..30 {
                    if f1 >= f2 {
                        (b, x2, f2) = (x2, x1, f1);
                        x1 = b - ratio * (b - a);
                        f1 = at(x1);
                    } else {
                        (a, x1, f1) = (x1, x2, f2);
                        x2 = a + ratio * (b - a);
                        f2 = at(x2);
                    }
                }
                let x = (a + b) / 2.0;
                let value = at(x);
                if value > best_score {
                    (best_x, best_score) = (x, value);
                }
                warps[i][j] = best_x;
                best = best_score;
            }
            warped[i] = curves[i].warped(s, &warps[i]);
            improved = improved.max(best - before);
        }
        if improved < 1e-10 {
            break;
        }
    }
    warps
}

/// Pearson's correlation of `a` and `b`; 1 where either is constant (nothing to align).
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        ab += (x - ma) * (y - mb);
        aa += (x - ma) * (x - ma);
        bb += (y - mb) * (y - mb);
    }
    if aa <= 0.0 || bb <= 0.0 {
        1.0
    } else {
        ab / (aa * bb).sqrt()
    }
}

/// A corridor's grid (s) and its lower and upper bounds at each of its times.
type Bounds = (Vec<f64>, Vec<f64>, Vec<f64>);

/// The corridor of the ellipses centred on the average's points with semi-axes `k` · SD in
/// time and value, time-wise on the uniform grid at `rate_hz` over their span: at each time
/// the lowest and highest point of every ellipse and of the average's segments, the segments'
/// value half-widths interpolated between their ends (so SD in time of 0 gives mean ± k·SD).
fn ellipse_envelope(average: &Average, k: f64, rate_hz: f64) -> Result<Bounds, CorridorError> {
    let n = average.t.len();
    let half_t: Vec<f64> = average.sd_t.iter().map(|s| k * s).collect();
    let half_v: Vec<f64> = average.sd_value.iter().map(|s| k * s).collect();
    let start = (0..n)
        .map(|j| average.t[j] - half_t[j])
        .fold(f64::MAX, f64::min);
    let end = (0..n)
        .map(|j| average.t[j] + half_t[j])
        .fold(f64::MIN, f64::max);
    if end <= start {
        return Err(CorridorError::NoCommonInterval { start, end });
    }
    let grid = grid(start, end, rate_hz)?;
    let dt = 1.0 / rate_hz;
    let mut lower = vec![f64::INFINITY; grid.len()];
    let mut upper = vec![f64::NEG_INFINITY; grid.len()];
    let index_range = |from: f64, to: f64| {
        let first = ((from - start) / dt - 1e-9).ceil().max(0.0) as usize;
        let last = (((to - start) / dt + 1e-9).floor().max(0.0) as usize).min(grid.len() - 1);
        first..=last
    };
    for j in 0..n {
        let (cx, cy, ax, ay) = (average.t[j], average.value[j], half_t[j], half_v[j]);
        if ax > 0.0 {
            for g in index_range(cx - ax, cx + ax) {
                let u = (grid[g] - cx) / ax;
                let h = ay * (1.0 - u * u).max(0.0).sqrt();
                lower[g] = lower[g].min(cy - h);
                upper[g] = upper[g].max(cy + h);
            }
        }
        if j + 1 < n {
            let (x0, x1) = (cx, average.t[j + 1]);
            for g in index_range(x0.min(x1), x0.max(x1)) {
                let fraction = if x1 > x0 {
                    ((grid[g] - x0) / (x1 - x0)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let y = cy + fraction * (average.value[j + 1] - cy);
                let h = ay + fraction * (half_v[j + 1] - ay);
                lower[g] = lower[g].min(y - h);
                upper[g] = upper[g].max(y + h);
            }
        }
    }
    // The grid's ends lie on an ellipse's tip or the average's ends; rounding can leave a
    // time just outside every one: it takes its neighbour's bounds.
    for g in 0..grid.len() {
        if !lower[g].is_finite() {
            let near = (0..grid.len())
                .filter(|&o| lower[o].is_finite())
                .min_by_key(|&o| o.abs_diff(g))
                .unwrap_or(g);
            lower[g] = lower[near];
            upper[g] = upper[near];
        }
    }
    Ok((grid, lower, upper))
}

/// Mean and sample standard deviation (n − 1) across `curves` (each of `len` values) at each
/// index.
fn mean_and_sd(curves: &[Vec<f64>], len: usize) -> (Vec<f64>, Vec<f64>) {
    let n = curves.len() as f64;
    let mean: Vec<f64> = (0..len)
        .map(|j| curves.iter().map(|c| c[j]).sum::<f64>() / n)
        .collect();
    let sd = (0..len)
        .map(|j| {
            let squares: f64 = curves.iter().map(|c| (c[j] - mean[j]).powi(2)).sum();
            (squares / (n - 1.0)).sqrt()
        })
        .collect();
    (mean, sd)
}

/// The uniform grid at `rate_hz` from `start` to `end` (s), refused past the output limit.
fn grid(start: f64, end: f64, rate_hz: f64) -> Result<Vec<f64>, CorridorError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(CorridorError::Parameter {
            what: "the corridor's sample rate (Hz)",
            value: rate_hz,
            range: "a positive finite number",
        });
    }
    if (end - start) * rate_hz > MAX_GRID_SAMPLES {
        return Err(CorridorError::GridTooLarge {
            samples: (end - start) * rate_hz,
            limit: MAX_GRID_SAMPLES,
        });
    }
    common_grid(&[start, end], &[start, end], rate_hz)
        .map_err(|source| CorridorError::Average { source })
}

/// The highest mean sample rate among `curves` (Hz): samples − 1 over each one's span.
fn densest_rate(curves: &[CurveRef<'_>]) -> f64 {
    curves
        .iter()
        .map(|(t, _)| (t.len() - 1) as f64 / (t[t.len() - 1] - t[0]))
        .fold(0.0, f64::max)
}

fn curve_error(index: usize) -> impl Fn(SignalError) -> CorridorError {
    move |source| CorridorError::Curve { index, source }
}

/// At least two curves, each with increasing finite times and finite values of its length.
fn check_curves(curves: &[CurveRef<'_>]) -> Result<(), CorridorError> {
    if curves.len() < 2 {
        return Err(CorridorError::TooFewCurves {
            count: curves.len(),
        });
    }
    for (index, (t, v)) in curves.iter().enumerate() {
        // resample checks the times, the values' length and finiteness, at t[0]
        resample(t, v, &t[..t.len().min(1)]).map_err(curve_error(index))?;
    }
    Ok(())
}

fn check_k(k: f64) -> Result<(), CorridorError> {
    if k.is_finite() && k >= 0.0 {
        Ok(())
    } else {
        Err(CorridorError::Parameter {
            what: "the corridor's half-width in standard deviations",
            value: k,
            range: "a finite number of at least 0",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform times from `start` to `end` (s) at `rate` (Hz).
    fn times(start: f64, end: f64, rate: f64) -> Vec<f64> {
        let n = ((end - start) * rate).round() as usize;
        (0..=n).map(|i| start + i as f64 / rate).collect()
    }

    /// A sin² pulse of height 1 and duration 40 ms starting at `t0` (s).
    fn pulse(t: f64, t0: f64) -> f64 {
        let u = (t - t0) / 0.04;
        if (0.0..=1.0).contains(&u) {
            (std::f64::consts::PI * u).sin().powi(2)
        } else {
            0.0
        }
    }

    const ARC: Method = Method::ArcLength {
        points: 400,
        warp_points: 0,
    };

    /// Identical curves, which `corridor` refuses as one test given thrice, give that curve
    /// and no width by either method's own function.
    #[test]
    fn identical_curves_give_that_curve_and_no_width() {
        let t = times(0.0, 0.2, 1000.0);
        let v: Vec<f64> = t.iter().map(|&x| pulse(x, 0.05) - 0.3 * x).collect();
        let curves = [(&t[..], &v[..]); 3];
        for method in [Method::Pointwise, ARC] {
            assert_eq!(
                corridor(&curves, method, 1.0, None),
                Err(CorridorError::Repeated { index: 1, first: 0 })
            );
            let c = match method {
                Method::Pointwise => pointwise(&curves, 1.0, None),
                Method::ArcLength {
                    points,
                    warp_points,
                } => arc_length(&curves, 1.0, points, warp_points, None),
            }
            .unwrap();
            assert_eq!(c.curves, 3);
            for (lo, hi) in c.lower.iter().zip(&c.upper) {
                assert!((hi - lo).abs() < 1e-12, "{method:?}: {lo} … {hi}");
            }
            assert!(c.average.sd_value.iter().all(|s| s.abs() < 1e-12));
            assert!(c.average.sd_t.iter().all(|s| s.abs() < 1e-12));
            // every point of the average lies on the curve's polyline
            let on_curve = resample(&t, &v, &c.average.t).unwrap();
            for (a, x) in c.average.value.iter().zip(&on_curve) {
                assert!((a - x).abs() < 1e-12, "{method:?}: {a} vs {x}");
            }
            // point-wise the grid is the samples'; by arc length the corridor between its
            // points is their chord, which the samples of a curved stretch leave
            if method == Method::Pointwise {
                assert_eq!(c.fraction_inside(&t, &v).unwrap(), 1.0);
            }
        }
    }

    #[test]
    fn scaled_copies_give_the_mean_and_deviation_of_their_factors() {
        // f is linear between samples every grid has, so resampling is exact
        let f = |t: f64| if t < 0.1 { t } else { 0.2 - t };
        let factors = [1.0, 2.0, 3.0, 6.0];
        let grids = [
            times(0.0, 0.2, 1000.0),
            times(0.0, 0.2, 2000.0),
            times(0.0, 0.25, 1000.0),
            times(0.0, 0.2, 4000.0),
        ];
        let values: Vec<Vec<f64>> = grids
            .iter()
            .zip(factors)
            .map(|(t, c)| t.iter().map(|&x| c * f(x)).collect())
            .collect();
        let curves: Vec<CurveRef<'_>> = grids
            .iter()
            .zip(&values)
            .map(|(t, v)| (&t[..], &v[..]))
            .collect();
        let c = pointwise(&curves, 2.0, Some(1000.0)).unwrap();
        // mean of the factors 3; deviations −2, −1, 0, 3: SD = √(14 / 3)
        let (mean, sd) = (3.0, (14.0_f64 / 3.0).sqrt());
        assert_eq!(c.t.len(), 201);
        assert!((c.t[200] - 0.2).abs() < 1e-12, "the interval all cover");
        for (i, &t) in c.t.iter().enumerate() {
            let expected = mean * f(t);
            assert!((c.average.value[i] - expected).abs() < 1e-12);
            assert!((c.average.sd_value[i] - sd * f(t).abs()).abs() < 1e-12);
            assert!((c.upper[i] - (expected + 2.0 * sd * f(t).abs())).abs() < 1e-12);
            assert!((c.lower[i] - (expected - 2.0 * sd * f(t).abs())).abs() < 1e-12);
        }
    }

    /// Five copies of the pulse shifted by −6, −2, 0, 3 and 5 ms from 50 ms, 0 … 200 ms at
    /// 10 kHz.
    fn shifted_pulses() -> (Vec<f64>, Vec<Vec<f64>>, f64) {
        let shifts = [-0.006, -0.002, 0.0, 0.003, 0.005];
        let t = times(0.0, 0.2, 10_000.0);
        let curves = shifts
            .iter()
            .map(|d| t.iter().map(|&x| pulse(x, 0.05 + d)).collect())
            .collect();
        // sample SD of the shifts: mean 0, squares 36 + 4 + 0 + 9 + 25 = 74 (ms²), over 4
        (t, curves, (74.0_f64 / 4.0).sqrt() * 1e-3)
    }

    #[test]
    fn registered_arc_length_keeps_the_shape_of_shifted_pulses() {
        let (t, values, sd_shift) = shifted_pulses();
        let curves: Vec<CurveRef<'_>> = values.iter().map(|v| (&t[..], &v[..])).collect();
        let mean_shift = 0.0;
        let point = pointwise(&curves, 1.0, None).unwrap();
        let point_peak = point.average.value.iter().fold(0.0_f64, |a, &b| a.max(b));
        let method = Method::ArcLength {
            points: 500,
            warp_points: 5,
        };
        let arc = corridor(&curves, method, 1.0, None).unwrap();
        let arc_peak = arc.average.value.iter().fold(0.0_f64, |a, &b| a.max(b));
        // the point-wise mean of misaligned pulses is lower and wider than the pulse
        assert!(point_peak < 0.95, "point-wise peak {point_peak}");
        let width = |c: &Corridor, peak: f64| {
            c.average
                .t
                .windows(2)
                .zip(c.average.value.windows(2))
                .filter(|(_, v)| v[0] >= peak / 2.0)
                .map(|(t, _)| t[1] - t[0])
                .sum::<f64>()
        };
        assert!(
            width(&point, point_peak) > 0.021,
            "{}",
            width(&point, point_peak)
        );
        // registered by arc length it is the pulse at the mean shift
        assert!(arc_peak > 0.99, "arc-length peak {arc_peak}");
        for (&ta, &va) in arc.average.t.iter().zip(&arc.average.value) {
            let expected = pulse(ta, 0.05 + mean_shift);
            assert!(
                (va - expected).abs() < 0.03,
                "at {ta} s: {va} vs {expected}"
            );
        }
        // its spread is in time, the shifts' SD, and hardly in value
        let max_sd_v = arc.average.sd_value.iter().fold(0.0_f64, |a, &b| a.max(b));
        assert!(max_sd_v < 0.05, "SD in value up to {max_sd_v}");
        let top = arc
            .average
            .value
            .iter()
            .position(|&v| v == arc_peak)
            .unwrap();
        let sd_t = arc.average.sd_t[top];
        assert!(
            (sd_t - sd_shift).abs() < 0.1 * sd_shift,
            "{sd_t} vs {sd_shift}"
        );
        // unregistered, the pulses sit at slightly different arc lengths: more spread in value
        let plain = corridor(&curves, ARC, 1.0, None).unwrap();
        let plain_sd_v = plain
            .average
            .sd_value
            .iter()
            .fold(0.0_f64, |a, &b| a.max(b));
        assert!(plain_sd_v > 1.5 * max_sd_v, "{plain_sd_v} vs {max_sd_v}");
    }

    #[test]
    fn the_average_is_inside_its_corridor_and_a_far_curve_is_not() {
        let (t, values, _) = shifted_pulses();
        let curves: Vec<CurveRef<'_>> = values.iter().map(|v| (&t[..], &v[..])).collect();
        for method in [
            Method::Pointwise,
            ARC,
            Method::ArcLength {
                points: 300,
                warp_points: 2,
            },
        ] {
            let c = corridor(&curves, method, 1.0, None).unwrap();
            let (at, av) = (&c.average.t, &c.average.value);
            assert_eq!(c.fraction_inside(at, av).unwrap(), 1.0, "{method:?}");
            let far: Vec<f64> = av.iter().map(|v| v + 10.0).collect();
            assert_eq!(c.fraction_inside(at, &far).unwrap(), 0.0, "{method:?}");
            // a curve in the corridor's middle to 100 ms and above it after: inside for
            // that share of the corridor's grid
            let half: Vec<f64> = (0..c.t.len())
                .map(|i| {
                    let middle = (c.lower[i] + c.upper[i]) / 2.0;
                    if c.t[i] < 0.1 {
                        middle
                    } else {
                        c.upper[i] + 1.0
                    }
                })
                .collect();
            let fraction = c.fraction_inside(&c.t, &half).unwrap();
            let expected = c.t.iter().filter(|&&x| x < 0.1).count() as f64 / c.t.len() as f64;
            assert!(
                (fraction - expected).abs() < 1e-12,
                "{method:?}: {fraction}"
            );
            assert!(c.lower.iter().zip(&c.upper).all(|(l, u)| l <= u));
        }
    }

    #[test]
    fn the_average_is_a_reference_for_the_rating() {
        let (t, values, _) = shifted_pulses();
        let curves: Vec<CurveRef<'_>> = values.iter().map(|v| (&t[..], &v[..])).collect();
        let method = Method::ArcLength {
            points: 300,
            warp_points: 2,
        };
        let c = corridor(&curves, method, 1.0, None).unwrap();
        // the 10 kHz grid over the average's span, as `compare` rates on
        let span = [c.average.t[0], c.average.t[c.average.t.len() - 1]];
        let grid = common_grid(&span, &span, 10_000.0).unwrap();
        let reference = c.average_on(&grid).unwrap();
        let params = super::super::Iso18571Params::default();
        let itself = super::super::rate(&reference, &reference, 1e-4, &params).unwrap();
        assert!((itself.overall - 1.0).abs() < 1e-12, "{}", itself.overall);
        // the most shifted volunteer rates lower against it, a far curve lower still
        let first = resample(&t, &values[0], &grid).unwrap();
        let shifted = super::super::rate(&reference, &first, 1e-4, &params).unwrap();
        let far: Vec<f64> = reference.iter().map(|v| v + 1.0).collect();
        let far = super::super::rate(&reference, &far, 1e-4, &params).unwrap();
        assert!(shifted.overall < 1.0 && far.overall < shifted.overall);
        assert!(c.average_on(&[span[1] + 1.0]).is_err());
    }

    #[test]
    fn bad_input_is_refused() {
        let t = [0.0, 0.1, 0.2];
        let v = [0.0, 1.0, 0.0];
        let w = [0.0, 2.0, 0.0];
        for method in [Method::Pointwise, ARC] {
            assert_eq!(
                corridor(&[(&t, &v)], method, 1.0, None),
                Err(CorridorError::TooFewCurves { count: 1 })
            );
            let nan = [0.0, f64::NAN, 0.0];
            assert_eq!(
                corridor(&[(&t, &v), (&t, &nan)], method, 1.0, None),
                Err(CorridorError::Curve {
                    index: 1,
                    source: SignalError::NotFinite {
                        what: "the curve's values",
                        index: 1
                    }
                })
            );
            let back = [0.0, 0.2, 0.1];
            assert!(matches!(
                corridor(&[(&back, &v), (&t, &v)], method, 1.0, None),
                Err(CorridorError::Curve { index: 0, .. })
            ));
            assert!(matches!(
                corridor(&[(&t, &v), (&t, &w)], method, -1.0, None),
                Err(CorridorError::Parameter { .. })
            ));
            // one test twice, the same samples: no spread, refused
            assert_eq!(
                corridor(&[(&t, &w), (&t, &v), (&t, &w)], method, 1.0, None),
                Err(CorridorError::Repeated { index: 2, first: 0 })
            );
        }
        for (points, warp_points) in [(1, 0), (MAX_ARC_POINTS + 1, 0), (10, MAX_WARP_POINTS + 1)] {
            let method = Method::ArcLength {
                points,
                warp_points,
            };
            assert!(matches!(
                corridor(&[(&t, &v), (&t, &w)], method, 1.0, None),
                Err(CorridorError::Parameter { .. })
            ));
        }
        let later = [0.3, 0.4, 0.5];
        assert_eq!(
            pointwise(&[(&t, &v), (&later, &v)], 1.0, None),
            Err(CorridorError::NoCommonInterval {
                start: 0.3,
                end: 0.2
            })
        );
        assert_eq!(
            CorridorError::TooFewCurves { count: 1 }.to_string(),
            "a corridor needs at least 2 curves, 1 given"
        );
    }
}
