//! The objective rating of ISO/TS 18571:2024 ("Road vehicles — Objective rating metric for
//! non-ambiguous signals", second edition): how well a model curve C (here: a simulated
//! channel) follows a reference curve T (a measured one), as one number R from 0 to 1 and
//! its four parts.
//!
//! Both curves are N samples on one uniform grid of step Δt ([`super::resample()`] puts them
//! there). The public implementations resample to 10 kHz, the rate the standard assumes;
//! the rating depends on the rate through the slope's nine-sample smoothing (0.9 ms at
//! 10 kHz). The warping keeps one byte for each of its L · (2w + 1) cells, about 0.2 · L²
//! bytes (2 MB for 300 ms at 10 kHz). The clauses, with this module's defaults
//! ([`Iso18571Params::default`]):
//!
//! - **Corridor rating** Z: inner and outer corridors T ± δ_i and T ± δ_o around the
//!   reference, δ_i = a0 · max|T| and δ_o = b0 · max|T| (a0 = 0.05, b0 = 0.5). Each sample
//!   scores 1 where |T − C| ≤ δ_i, 0 where |T − C| ≥ δ_o and
//!   ((δ_o − |T − C|) / (δ_o − δ_i))^kz between (kz = 2); Z is their mean over all N samples
//!   of the curves as given (not shifted).
//! - **Phase rating** E_P: C is shifted against T one sample at a time, up to
//!   ⌊ε_P* · N⌋ samples either way (ε_P* = 0.2), and at each shift n the Pearson correlation
//!   ρ(n) of the overlapping N − |n| samples is taken; the shift with the largest ρ wins.
//!   Shifts are tried from 0 outward, at each size the one that makes C late first, and only
//!   a strictly larger ρ replaces the best, so that of equal correlations the smallest shift
//!   wins. E_P = 1 at n = 0, 0 when |n| ≥ ε_P* · N and ((ε_P* · N − |n|) / (ε_P* · N))^kp
//!   between (kp = 1). A correlation that is undefined (one part constant) never wins.
//! - **Magnitude rating** E_M: on the phase-shifted curves (the N − |n| overlapping samples),
//!   dynamic time warping pairs the samples of C and T along the path of least summed
//!   squared difference, with steps (1, 0), (0, 1) and (1, 1) and the Sakoe-Chiba window of
//!   the 2024 edition, |i − j| < ⌈0.1 · (N − |n|)⌉; of equal-cost predecessors the
//!   (i − 1, j) step wins, then (i, j − 1), then (i − 1, j − 1) (i indexes C). The magnitude
//!   error ε_mag = Σ|C_w − T_w| / Σ|T_w| over the warped pairs, and
//!   E_M = ((ε_M* − ε_mag) / ε_M*)^km, 1 at no error and 0 from ε_M* on (ε_M* = 0.5,
//!   km = 1).
//! - **Slope rating** E_S: the derivatives of the phase-shifted curves, by central
//!   differences (`(x[i+1] − x[i−1]) / 2Δt`, one-sided at the two ends), each smoothed by a
//!   centred moving average over 9 samples, narrowed near the ends to the 2h + 1 samples
//!   around sample i, h = min(4, i, L − 1 − i) (1, 3, 5 and 7 samples at the first and last
//!   four); the slope error ε_slope = Σ|C' − T'| / Σ|T'| and
//!   E_S = ((ε_S* − ε_slope) / ε_S*)^ks (ε_S* = 2, ks = 1).
//! - **Overall rating** R = w_Z · Z + w_P · E_P + w_M · E_M + w_S · E_S
//!   (0.4, 0.2, 0.2, 0.2), graded excellent (R > 0.94), good (R > 0.80), fair (R > 0.58)
//!   or poor.
//!
//! These are the formulas of the 2024 edition as the public implementations
//! `objective-rating-metrics` 1.3 (TU Graz / OpenVT) and `crashmetrics` carry them out;
//! this code was written from their descriptions and the clause names, not copied. The
//! 2014 edition left the warping window open and smoothed the slope otherwise, so a tool
//! that follows it can rate the same curves slightly differently.

use super::{SignalError, check_finite, check_length, check_positive};

/// The parameters of the rating; [`Default`] gives the standard's values.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Iso18571Params {
    /// a0: half width of the inner corridor, as a fraction of max|T| (1).
    pub a0: f64,
    /// b0: half width of the outer corridor, as a fraction of max|T| (1).
    pub b0: f64,
    /// kz: exponent of the corridor score between the corridors (1).
    pub kz: f64,
    /// ε_P*: the largest time shift, as a fraction of the N samples (1).
    pub max_shift: f64,
    /// kp: exponent of the phase score (1).
    pub kp: f64,
    /// The dynamic time warping window, as a fraction of the shifted curves' length (1).
    pub dtw_window: f64,
    /// ε_M*: the magnitude error at which E_M reaches 0 (1).
    pub magnitude_limit: f64,
    /// km: exponent of the magnitude score (1).
    pub km: f64,
    /// ε_S*: the slope error at which E_S reaches 0 (1).
    pub slope_limit: f64,
    /// ks: exponent of the slope score (1).
    pub ks: f64,
    /// w_Z: weight of the corridor rating in R (1).
    pub w_corridor: f64,
    /// w_P: weight of the phase rating in R (1).
    pub w_phase: f64,
    /// w_M: weight of the magnitude rating in R (1).
    pub w_magnitude: f64,
    /// w_S: weight of the slope rating in R (1).
    pub w_slope: f64,
}

impl Default for Iso18571Params {
    fn default() -> Iso18571Params {
        Iso18571Params {
            a0: 0.05,
            b0: 0.5,
            kz: 2.0,
            max_shift: 0.2,
            kp: 1.0,
            dtw_window: 0.1,
            magnitude_limit: 0.5,
            km: 1.0,
            slope_limit: 2.0,
            ks: 1.0,
            w_corridor: 0.4,
            w_phase: 0.2,
            w_magnitude: 0.2,
            w_slope: 0.2,
        }
    }
}

impl Iso18571Params {
    /// `Err(Parameter)` for the first parameter out of its range: 0 ≤ a0 < b0; every
    /// exponent and limit positive; 0 < ε_P* < 1 and 0 < window ≤ 1; weights ≥ 0 that add
    /// up to 1 (to 10⁻⁹).
    pub fn check(&self) -> Result<(), SignalError> {
        let fail = |name, value, reason| {
            Err(SignalError::Parameter {
                name,
                value,
                reason,
            })
        };
        if !(self.a0.is_finite() && self.a0 >= 0.0) {
            return fail("a0", self.a0, "must be 0 or more");
        }
        if !(self.b0.is_finite() && self.b0 > self.a0) {
            return fail("b0", self.b0, "must be greater than a0");
        }
        for (name, value) in [
            ("kz", self.kz),
            ("kp", self.kp),
            ("km", self.km),
            ("ks", self.ks),
            ("magnitude_limit", self.magnitude_limit),
            ("slope_limit", self.slope_limit),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return fail(name, value, "must be a positive finite number");
            }
        }
        if !(self.max_shift > 0.0 && self.max_shift < 1.0) {
            return fail("max_shift", self.max_shift, "must lie between 0 and 1");
        }
        if !(self.dtw_window > 0.0 && self.dtw_window <= 1.0) {
            return fail("dtw_window", self.dtw_window, "must lie in (0, 1]");
        }
        let weights = [
            ("w_corridor", self.w_corridor),
            ("w_phase", self.w_phase),
            ("w_magnitude", self.w_magnitude),
            ("w_slope", self.w_slope),
        ];
        for (name, value) in weights {
            if !(value.is_finite() && value >= 0.0) {
                return fail(name, value, "must be 0 or more");
            }
        }
        let sum: f64 = weights.iter().map(|(_, w)| w).sum();
        if (sum - 1.0).abs() > 1e-9 {
            return fail(
                "w_corridor + w_phase + w_magnitude + w_slope",
                sum,
                "must be 1",
            );
        }
        Ok(())
    }
}

/// The grade of an overall rating R.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Grade {
    /// R > 0.94.
    Excellent,
    /// 0.80 < R ≤ 0.94.
    Good,
    /// 0.58 < R ≤ 0.80.
    Fair,
    /// R ≤ 0.58.
    Poor,
}

impl Grade {
    /// The grade of the overall rating `overall` (1).
    pub fn of(overall: f64) -> Grade {
        if overall > 0.94 {
            Grade::Excellent
        } else if overall > 0.80 {
            Grade::Good
        } else if overall > 0.58 {
            Grade::Fair
        } else {
            Grade::Poor
        }
    }
}

/// `excellent`, `good`, `fair`, `poor`.
impl std::fmt::Display for Grade {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Grade::Excellent => "excellent",
            Grade::Good => "good",
            Grade::Fair => "fair",
            Grade::Poor => "poor",
        })
    }
}

/// A corridor around the reference, one lower and one upper bound per sample, in the unit
/// of the curves: for an overlay plot.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Band {
    /// T − δ at each sample.
    pub lower: Vec<f64>,
    /// T + δ at each sample.
    pub upper: Vec<f64>,
}

impl Band {
    fn around(reference: &[f64], delta: f64) -> Band {
        Band {
            lower: reference.iter().map(|t| t - delta).collect(),
            upper: reference.iter().map(|t| t + delta).collect(),
        }
    }
}

/// The ISO/TS 18571 rating of a model curve against a reference, with what it was made of.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Rating {
    /// Z, the corridor rating, 0 to 1 (1).
    pub corridor: f64,
    /// E_P, the phase rating, 0 to 1 (1).
    pub phase: f64,
    /// E_M, the magnitude rating, 0 to 1 (1).
    pub magnitude: f64,
    /// E_S, the slope rating, 0 to 1 (1).
    pub slope: f64,
    /// R, the weighted overall rating, 0 to 1 (1).
    pub overall: f64,
    /// The grade of R.
    pub grade: Grade,
    /// The phase shift n that maximises the correlation, samples: positive when the model
    /// is late (its sample i + n pairs with the reference's sample i).
    pub shift_samples: i64,
    /// The same shift in time, n · Δt, s.
    pub shift_s: f64,
    /// ρ(n), the Pearson correlation at that shift (1); −∞ when no shift has one.
    pub correlation: f64,
    /// ε_mag, the magnitude error after the shift and the time warping (1).
    pub magnitude_error: f64,
    /// ε_slope, the slope error after the shift (1).
    pub slope_error: f64,
    /// δ_i, the half width of the inner corridor, in the unit of the curves.
    pub delta_inner: f64,
    /// δ_o, the half width of the outer corridor, in the unit of the curves.
    pub delta_outer: f64,
    /// The inner corridor, T ± δ_i, in the unit of the curves.
    pub inner: Band,
    /// The outer corridor, T ± δ_o, in the unit of the curves.
    pub outer: Band,
}

/// The fewest samples the slope's smoothing needs after the phase shift.
const MIN_SHIFTED_SAMPLES: usize = 9;

/// Curves with a value beyond this magnitude are rated scaled by [`DOWN`]: their squares in
/// the time warping, their slopes and their corridors would overflow.
const LARGE: f64 = 1e150;

/// 2^−600, and [`UP`] 2^600: a scale by a power of two changes no rounding, so a rating of
/// scaled curves is the rating of the curves, bit for bit, and the corridors scale back.
const DOWN: f64 = f64::from_bits((1023 - 600) << 52);

/// 2^600, the inverse of [`DOWN`].
const UP: f64 = f64::from_bits((1023 + 600) << 52);

/// The ISO/TS 18571 rating of `model` against `reference`, both sampled on one uniform
/// grid of step `dt` (s) and in one unit; the formulas are the [module](self)'s.
///
/// Refused: curves of different lengths, values that are not finite, a reference that is
/// zero everywhere (the corridors would have no width) or whose slope is zero where it is
/// compared, parameters out of range ([`Iso18571Params::check`]) and curves too short to
/// keep 9 samples at the largest shift.
pub fn rate(
    reference: &[f64],
    model: &[f64],
    dt: f64,
    params: &Iso18571Params,
) -> Result<Rating, SignalError> {
    params.check()?;
    check_positive("the time step (s)", dt)?;
    check_length("the model curve", model, reference.len())?;
    check_finite("the reference curve", reference)?;
    check_finite("the model curve", model)?;
    if reference.iter().chain(model).any(|v| v.abs() > LARGE) {
        let scaled = |curve: &[f64]| curve.iter().map(|v| v * DOWN).collect::<Vec<_>>();
        // at most f64::MAX · 2^−600 ≈ 4e127 now: no second scaling
        let mut rating = rate(&scaled(reference), &scaled(model), dt, params)?;
        rating.delta_inner *= UP;
        rating.delta_outer *= UP;
        for band in [&mut rating.inner, &mut rating.outer] {
            for v in band.lower.iter_mut().chain(band.upper.iter_mut()) {
                *v *= UP;
            }
        }
        return Ok(rating);
    }
    let n = reference.len();
    let max_shift = (params.max_shift * n as f64).floor() as usize;
    if n < max_shift + MIN_SHIFTED_SAMPLES {
        let min = (1..)
            .find(|&m| m >= (params.max_shift * m as f64).floor() as usize + MIN_SHIFTED_SAMPLES);
        return Err(SignalError::TooShort {
            what: "the curves to rate (9 samples at the largest phase shift)",
            len: n,
            min: min.unwrap_or(usize::MAX),
        });
    }
    let peak = reference.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
    if peak == 0.0 {
        return Err(SignalError::ZeroReference { what: "curve" });
    }
    let delta_inner = params.a0 * peak;
    let delta_outer = params.b0 * peak;
    let corridor = corridor_rating(reference, model, delta_inner, delta_outer, params.kz);

    let (shift, correlation) = best_shift(reference, model, max_shift);
    let allowed = params.max_shift * n as f64;
    let phase = score(shift.unsigned_abs() as f64, allowed, params.kp);
    let (reference_s, model_s) = overlap(reference, model, shift);

    let (difference, norm) = warped_sums(model_s, reference_s, params.dtw_window);
    if norm == 0.0 {
        return Err(SignalError::ZeroReference { what: "curve" });
    }
    let magnitude_error = difference / norm;
    let magnitude = score(magnitude_error, params.magnitude_limit, params.km);

    let reference_slope = smoothed_slope(reference_s, dt);
    let model_slope = smoothed_slope(model_s, dt);
    let slope_norm: f64 = reference_slope.iter().map(|s| s.abs()).sum();
    if slope_norm == 0.0 {
        return Err(SignalError::ZeroReference { what: "slope" });
    }
    let slope_difference: f64 = model_slope
        .iter()
        .zip(&reference_slope)
        .map(|(c, t)| (c - t).abs())
        .sum();
    let slope_error = slope_difference / slope_norm;
    let slope = score(slope_error, params.slope_limit, params.ks);

    let overall = params.w_corridor * corridor
        + params.w_phase * phase
        + params.w_magnitude * magnitude
        + params.w_slope * slope;
    Ok(Rating {
        corridor,
        phase,
        magnitude,
        slope,
        overall,
        grade: Grade::of(overall),
        shift_samples: shift,
        shift_s: shift as f64 * dt,
        correlation,
        magnitude_error,
        slope_error,
        delta_inner,
        delta_outer,
        inner: Band::around(reference, delta_inner),
        outer: Band::around(reference, delta_outer),
    })
}

/// Z: the mean over the samples of 1 inside the inner corridor, 0 outside the outer one and
/// ((δ_o − d) / (δ_o − δ_i))^kz between, d = |T − C|.
fn corridor_rating(reference: &[f64], model: &[f64], inner: f64, outer: f64, kz: f64) -> f64 {
    let sum: f64 = reference
        .iter()
        .zip(model)
        .map(|(t, c)| {
            let d = (t - c).abs();
            if d <= inner {
                1.0
            } else if d >= outer {
                0.0
            } else {
                ((outer - d) / (outer - inner)).powf(kz)
            }
        })
        .sum();
    sum / reference.len() as f64
}

/// ((limit − error) / limit)^k, 1 at no error and 0 from the limit on: the phase, magnitude
/// and slope scores.
fn score(error: f64, limit: f64, k: f64) -> f64 {
    if error <= 0.0 {
        1.0
    } else if error >= limit {
        0.0
    } else {
        ((limit - error) / limit).powf(k)
    }
}

/// The overlapping parts of the curves when the model is shifted by `shift` samples
/// (positive: the model is late, its sample i + shift pairs with the reference's i).
fn overlap<'a>(reference: &'a [f64], model: &'a [f64], shift: i64) -> (&'a [f64], &'a [f64]) {
    let m = shift.unsigned_abs() as usize;
    let n = reference.len();
    if shift >= 0 {
        (&reference[..n - m], &model[m..])
    } else {
        (&reference[m..], &model[..n - m])
    }
}

/// The Pearson correlation of `a` and `b`, or −∞ when either is constant.
fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len() as f64;
    let mean_a = a.iter().sum::<f64>() / len;
    let mean_b = b.iter().sum::<f64>() / len;
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        let (dx, dy) = (x - mean_a, y - mean_b);
        ab += dx * dy;
        aa += dx * dx;
        bb += dy * dy;
    }
    let denominator = (aa * bb).sqrt();
    if denominator > 0.0 {
        ab / denominator
    } else {
        f64::NEG_INFINITY
    }
}

/// The shift (samples, positive: the model late) of at most `max_shift` either way with the
/// largest correlation, and that correlation; the smallest shift of equal correlations,
/// the late one of two equal shifts.
fn best_shift(reference: &[f64], model: &[f64], max_shift: usize) -> (i64, f64) {
    let mut best = (0, pearson(reference, model));
    for m in 1..=max_shift as i64 {
        for shift in [m, -m] {
            let (t, c) = overlap(reference, model, shift);
            let rho = pearson(t, c);
            if rho > best.1 {
                best = (shift, rho);
            }
        }
    }
    best
}

/// The step into a cell of the warping path, in the order that wins ties.
#[derive(Clone, Copy)]
enum Step {
    /// From (i − 1, j): the model advances, the reference repeats.
    Model,
    /// From (i, j − 1): the reference advances, the model repeats.
    Reference,
    /// From (i − 1, j − 1).
    Both,
}

/// Σ|C_w − T_w| and Σ|T_w| along the dynamic time warping path of `model` (C, index i)
/// and `reference` (T, index j), both of length L: squared-difference cost, steps
/// (1, 0), (0, 1), (1, 1), band |i − j| ≤ w = ⌈window · L⌉ − 1.
///
/// Accumulated costs are kept for two rows of the band and the winning steps for all of
/// it, one byte a cell.
fn warped_sums(model: &[f64], reference: &[f64], window: f64) -> (f64, f64) {
    let len = model.len();
    let w = ((window * len as f64).ceil() as usize)
        .saturating_sub(1)
        .min(len - 1);
    let width = 2 * w + 1;
    // Cell (i, j) sits at column j + w − i of row i.
    let mut steps = vec![Step::Both; len * width];
    let mut previous = vec![f64::INFINITY; width];
    let mut current = vec![f64::INFINITY; width];
    for i in 0..len {
        current.fill(f64::INFINITY);
        let (j_lo, j_hi) = (i.saturating_sub(w), (i + w).min(len - 1));
        for (j, t) in (j_lo..).zip(&reference[j_lo..=j_hi]) {
            let k = j + w - i;
            let cost = (model[i] - t).powi(2);
            if i == 0 && j == 0 {
                current[k] = cost;
                continue;
            }
            // The predecessors, in the order that wins ties.
            let from_model = if i > 0 && k + 1 < width {
                previous[k + 1]
            } else {
                f64::INFINITY
            };
            let from_reference = if k > 0 { current[k - 1] } else { f64::INFINITY };
            let from_both = if i > 0 { previous[k] } else { f64::INFINITY };
            let (mut best, mut step) = (from_model, Step::Model);
            if from_reference < best {
                (best, step) = (from_reference, Step::Reference);
            }
            if from_both < best {
                (best, step) = (from_both, Step::Both);
            }
            current[k] = cost + best;
            steps[i * width + k] = step;
        }
        std::mem::swap(&mut previous, &mut current);
    }
    let (mut i, mut j) = (len - 1, len - 1);
    let (mut difference, mut norm) = (0.0, 0.0);
    loop {
        difference += (model[i] - reference[j]).abs();
        norm += reference[j].abs();
        if i == 0 && j == 0 {
            return (difference, norm);
        }
        match steps[i * width + j + w - i] {
            Step::Model => i -= 1,
            Step::Reference => j -= 1,
            Step::Both => (i, j) = (i - 1, j - 1),
        }
    }
}

/// The derivative of `x` (unit per s) by central differences, one-sided at the ends, then
/// smoothed by a centred moving average over 2h + 1 samples, h = min(4, i, L − 1 − i).
fn smoothed_slope(x: &[f64], dt: f64) -> Vec<f64> {
    let len = x.len();
    let raw: Vec<f64> = (0..len)
        .map(|i| match i {
            0 => (x[1] - x[0]) / dt,
            _ if i == len - 1 => (x[i] - x[i - 1]) / dt,
            _ => (x[i + 1] - x[i - 1]) / (2.0 * dt),
        })
        .collect();
    (0..len)
        .map(|i| {
            let h = 4.min(i).min(len - 1 - i);
            raw[i - h..=i + h].iter().sum::<f64>() / (2 * h + 1) as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const DT: f64 = 1e-4;

    /// A Gaussian pulse of unit height at `centre` with deviation `sigma`, s, at sample
    /// `i` of a 10 kHz grid.
    fn gaussian(i: i64, centre: f64, sigma: f64) -> f64 {
        let t = i as f64 * DT;
        (-0.5 * ((t - centre) / sigma).powi(2)).exp()
    }

    /// A half-sine of unit height from 10 ms to 90 ms, 0 elsewhere, at sample `i`.
    fn half_sine(i: i64) -> f64 {
        let t = i as f64 * DT;
        if (0.01..=0.09).contains(&t) {
            (PI * (t - 0.01) / 0.08).sin()
        } else {
            0.0
        }
    }

    fn curve(n: i64, f: impl Fn(i64) -> f64) -> Vec<f64> {
        (0..n).map(f).collect()
    }

    #[test]
    fn identical_curves_score_one_everywhere() {
        for reference in [
            curve(1001, half_sine),
            curve(1001, |i| 3.0 * gaussian(i, 0.04, 0.006)),
            curve(1001, |i| -2.0 * half_sine(i)),
        ] {
            let r = rate(&reference, &reference, DT, &Iso18571Params::default()).unwrap();
            assert_eq!(
                (r.corridor, r.phase, r.magnitude, r.slope),
                (1.0, 1.0, 1.0, 1.0)
            );
            assert!((r.overall - 1.0).abs() < 1e-15, "{}", r.overall);
            assert_eq!(r.grade, Grade::Excellent);
            assert_eq!(r.shift_samples, 0);
            assert!((r.correlation - 1.0).abs() < 1e-12);
            assert_eq!((r.magnitude_error, r.slope_error), (0.0, 0.0));
        }
    }

    #[test]
    fn a_time_shift_lowers_the_phase_score_by_the_formula() {
        // The Gaussian is 10⁻¹⁴ at the ends, so shifting it by k samples moves it whole:
        // the shifted model equals the reference sample for sample on the overlap.
        let n = 1001;
        let reference = curve(n, |i| gaussian(i, 0.05, 0.005));
        for k in [1_i64, 7, 30, -30, 150] {
            let model = curve(n, |i| gaussian(i - k, 0.05, 0.005));
            for kp in [1.0, 2.0] {
                let params = Iso18571Params {
                    kp,
                    ..Iso18571Params::default()
                };
                let r = rate(&reference, &model, DT, &params).unwrap();
                assert_eq!(r.shift_samples, k);
                assert!((r.shift_s - k as f64 * 1e-4).abs() < 1e-15);
                // E_P = ((ε_P* · N − |k|) / (ε_P* · N))^kp with ε_P* · N = 0.2 · 1001.
                let expected = ((200.2 - k.abs() as f64) / 200.2).powf(kp);
                assert!(
                    (r.phase - expected).abs() < 1e-12,
                    "k = {k}: {} vs {expected}",
                    r.phase
                );
                // Phase-corrected, magnitude and slope see identical curves.
                assert!(r.magnitude > 1.0 - 1e-12 && r.slope > 1.0 - 1e-12, "{r:?}");
                assert!((r.correlation - 1.0).abs() < 1e-12);
            }
        }
        // A shift of 0.2 · N or more scores 0: the search stops at ⌊0.2 · N⌋ = 200.
        let model = curve(n, |i| gaussian(i - 200, 0.05, 0.005));
        let r = rate(&reference, &model, DT, &Iso18571Params::default()).unwrap();
        assert_eq!(r.shift_samples, 200);
        assert!((r.phase - 0.2 / 200.2).abs() < 1e-12, "{}", r.phase);
        let model = curve(1000, |i| gaussian(i - 200, 0.05, 0.005));
        let r = rate(&reference[..1000], &model, DT, &Iso18571Params::default()).unwrap();
        assert_eq!((r.shift_samples, r.phase), (200, 0.0));
    }

    #[test]
    fn of_equal_correlations_the_late_shift_wins() {
        // A sine of period 50 samples, computed from the index modulo 50 so that it repeats
        // exactly, against itself half a period on: shifts of +25 (the model late) and −25
        // both pair identical samples, ρ = 1 exactly, and no smaller shift does.
        let wave = |i: i64| (2.0 * PI * i.rem_euclid(50) as f64 / 50.0).sin();
        let reference = curve(1001, wave);
        let model = curve(1001, |i| wave(i + 25));
        let r = rate(&reference, &model, DT, &Iso18571Params::default()).unwrap();
        assert_eq!((r.shift_samples, r.correlation), (25, 1.0));
        // The other way round, the model is late by −25 and by +25 alike: still +25.
        let r = rate(&model, &reference, DT, &Iso18571Params::default()).unwrap();
        assert_eq!((r.shift_samples, r.correlation), (25, 1.0));
    }

    #[test]
    fn a_scaling_leaves_the_phase_and_gives_the_magnitude_and_slope_errors() {
        // A rectangular pulse, 1 on samples 300..500 of 1001: the warping can pair no
        // plateau sample of the model with anything cheaper than a plateau sample of the
        // reference, so the path is the diagonal there and ε_mag = e exactly.
        let n = 1001;
        let reference = curve(n, |i| if (300..500).contains(&i) { 1.0 } else { 0.0 });
        for e in [0.02, 0.1, 0.3, -0.2, 0.6] {
            let model: Vec<f64> = reference.iter().map(|t| (1.0 + e) * t).collect();
            let r = rate(&reference, &model, DT, &Iso18571Params::default()).unwrap();
            assert_eq!((r.shift_samples, r.phase), (0, 1.0));
            let e_abs: f64 = e.abs();
            assert!((r.magnitude_error - e_abs).abs() < 1e-12, "{e}: {r:?}");
            // E_M = (0.5 − |e|) / 0.5, 0 from 0.5 on.
            let magnitude = ((0.5 - e_abs) / 0.5).max(0.0);
            assert!(
                (r.magnitude - magnitude).abs() < 1e-12,
                "{e}: {}",
                r.magnitude
            );
            // The slopes scale too: ε_slope = |e|, E_S = (2 − |e|) / 2.
            assert!((r.slope_error - e_abs).abs() < 1e-12, "{e}: {r:?}");
            assert!(
                (r.slope - (2.0 - e_abs) / 2.0).abs() < 1e-12,
                "{e}: {}",
                r.slope
            );
            // Z: 800 samples off the plateau score 1, the 200 on it d = |e|:
            // 1 if |e| ≤ 0.05, 0 if |e| ≥ 0.5, else ((0.5 − |e|) / 0.45)².
            let on_plateau = if e_abs <= 0.05 {
                1.0
            } else if e_abs >= 0.5 {
                0.0
            } else {
                ((0.5 - e_abs) / 0.45_f64).powi(2)
            };
            let corridor = (801.0 + 200.0 * on_plateau) / 1001.0;
            assert!((r.corridor - corridor).abs() < 1e-12, "{e}: {}", r.corridor);
            let overall = 0.4 * corridor + 0.2 + 0.2 * magnitude + 0.2 * (2.0 - e_abs) / 2.0;
            assert!((r.overall - overall).abs() < 1e-12, "{e}: {}", r.overall);
            assert_eq!(r.grade, Grade::of(overall));
        }
    }

    #[test]
    fn curves_near_the_largest_float_rate_as_the_same_curves_scaled_down() {
        // Scaled by 2^1000 (about 1e301) the squares of the warping and the slopes overflow
        // unless the rating scales them back down; the ratings are then the same bit for
        // bit, the corridors 2^1000 times as wide.
        let reference = curve(1001, half_sine);
        let model: Vec<f64> = reference.iter().map(|t| 1.1 * t).collect();
        let huge = f64::from_bits((1023 + 1000) << 52);
        let big = |c: &[f64]| c.iter().map(|v| v * huge).collect::<Vec<_>>();
        let params = Iso18571Params::default();
        let small = rate(&reference, &model, DT, &params).unwrap();
        let large = rate(&big(&reference), &big(&model), DT, &params).unwrap();
        assert_eq!(
            (large.corridor, large.phase, large.magnitude, large.slope),
            (small.corridor, small.phase, small.magnitude, small.slope)
        );
        assert_eq!(large.overall, small.overall);
        assert_eq!(large.delta_outer, small.delta_outer * huge);
        assert_eq!(large.inner.upper, big(&small.inner.upper));
        // one sample near the largest float in a curve of zeros: rated, not a panic
        let mut spike = vec![0.0; 1001];
        spike[500] = 1e308;
        let r = rate(&spike, &curve(1001, half_sine), DT, &params).unwrap();
        assert!((0.0..=1.0).contains(&r.overall), "{r:?}");
    }

    #[test]
    fn a_scaled_half_sine_keeps_its_phase_and_warps_below_the_scaling() {
        // On a smooth pulse the warping pairs the taller model's flanks with higher
        // samples of the reference, so ε_mag is below e (the diagonal's value) but above 0.
        let reference = curve(1001, half_sine);
        let model: Vec<f64> = reference.iter().map(|t| 1.1 * t).collect();
        let r = rate(&reference, &model, DT, &Iso18571Params::default()).unwrap();
        assert_eq!((r.shift_samples, r.phase), (0, 1.0));
        assert!(
            r.magnitude_error > 0.0 && r.magnitude_error < 0.1,
            "{}",
            r.magnitude_error
        );
        assert!((r.slope_error - 0.1).abs() < 1e-12, "{}", r.slope_error);
    }

    /// Uniform noise in [−1, 1) from a fixed 64-bit xorshift.
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut state = seed;
        (0..n)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    #[test]
    fn small_noise_lowers_the_slope_rating_most() {
        let reference = curve(1001, half_sine);
        let model: Vec<f64> = reference
            .iter()
            .zip(noise(1001, 0x9e37_79b9))
            .map(|(t, u)| t + 0.02 * u)
            .collect();
        let r = rate(&reference, &model, DT, &Iso18571Params::default()).unwrap();
        // The noise, at most 0.02, stays inside the inner corridor (±0.05); it may move the
        // best correlation by a few samples, and adds about 2 % to the magnitude.
        assert_eq!(r.corridor, 1.0);
        assert!(r.phase > 0.9 && r.magnitude > 0.9, "{r:?}");
        // The smoothed derivative of the noise, (u[i+5] + u[i+4] − u[i−4] − u[i−5]) · 0.02
        // / 18Δt, has a deviation of 13 s⁻¹, where the pulse's mean absolute slope over the
        // interval is 2 / 100 ms = 20 s⁻¹: a slope error near 0.5.
        let lowest_other = r.corridor.min(r.phase).min(r.magnitude);
        assert!(r.slope < lowest_other - 0.1, "{r:?}");
        assert!(r.slope > 0.5 && r.slope < 0.9, "{r:?}");
    }

    #[test]
    fn the_corridors_are_the_reference_plus_and_minus_their_widths() {
        let reference = curve(1001, |i| 2.0 * half_sine(i) - 0.5);
        let model = curve(1001, |i| 1.9 * half_sine(i - 5) - 0.5);
        let r = rate(&reference, &model, DT, &Iso18571Params::default()).unwrap();
        // max|T| = 1.5.
        assert!((r.delta_inner - 0.075).abs() < 1e-15 && (r.delta_outer - 0.75).abs() < 1e-15);
        for (i, t) in reference.iter().enumerate() {
            assert!((r.inner.lower[i] - (t - 0.075)).abs() < 1e-15);
            assert!((r.inner.upper[i] - (t + 0.075)).abs() < 1e-15);
            assert!((r.outer.lower[i] - (t - 0.75)).abs() < 1e-15);
            assert!((r.outer.upper[i] - (t + 0.75)).abs() < 1e-15);
        }
        assert_eq!(r.shift_samples, 5);
        assert!(
            r.grade == Grade::Excellent || r.grade == Grade::Good,
            "{r:?}"
        );
    }

    #[test]
    fn grades_follow_their_thresholds() {
        let grades: Vec<Grade> = [1.0, 0.9401, 0.94, 0.8001, 0.80, 0.5801, 0.58, 0.0]
            .into_iter()
            .map(Grade::of)
            .collect();
        use Grade::*;
        assert_eq!(
            grades,
            [Excellent, Excellent, Good, Good, Fair, Fair, Poor, Poor]
        );
        assert_eq!(Good.to_string(), "good");
        assert_eq!(serde_json::to_string(&Excellent).unwrap(), "\"excellent\"");
    }

    #[test]
    fn bad_input_is_refused() {
        let reference = curve(1001, half_sine);
        let p = Iso18571Params::default();
        assert_eq!(
            rate(&reference, &reference[..1000], DT, &p),
            Err(SignalError::LengthMismatch {
                what: "the model curve",
                len: 1000,
                expected: 1001
            })
        );
        assert_eq!(
            rate(&[0.0; 100], &[1.0; 100], DT, &p),
            Err(SignalError::ZeroReference { what: "curve" })
        );
        assert_eq!(
            rate(&[1.0; 100], &[1.0; 100], DT, &p),
            Err(SignalError::ZeroReference { what: "slope" })
        );
        let mut model = reference.clone();
        model[17] = f64::NAN;
        assert_eq!(
            rate(&reference, &model, DT, &p),
            Err(SignalError::NotFinite {
                what: "the model curve",
                index: 17
            })
        );
        assert!(matches!(
            rate(&reference, &reference, 0.0, &p),
            Err(SignalError::NotPositive { .. })
        ));
        // 11 samples keep 9 at the largest shift, ⌊0.2 · 11⌋ = 2; 10 keep only 8.
        let short: Vec<f64> = (0..11).map(|i| (i as f64).sin()).collect();
        assert!(rate(&short, &short, DT, &p).is_ok());
        assert_eq!(
            rate(&short[..10], &short[..10], DT, &p),
            Err(SignalError::TooShort {
                what: "the curves to rate (9 samples at the largest phase shift)",
                len: 10,
                min: 11
            })
        );
        for params in [
            Iso18571Params {
                b0: 0.05,
                ..p.clone()
            },
            Iso18571Params {
                kz: 0.0,
                ..p.clone()
            },
            Iso18571Params {
                max_shift: 1.0,
                ..p.clone()
            },
            Iso18571Params {
                dtw_window: 0.0,
                ..p.clone()
            },
            Iso18571Params {
                w_slope: 0.3,
                ..p.clone()
            },
            Iso18571Params {
                a0: f64::NAN,
                ..p.clone()
            },
        ] {
            assert!(
                matches!(
                    rate(&reference, &reference, DT, &params),
                    Err(SignalError::Parameter { .. })
                ),
                "{params:?}"
            );
        }
        assert_eq!(
            Iso18571Params { w_slope: 0.3, ..p }
                .check()
                .unwrap_err()
                .to_string(),
            "rating parameter `w_corridor + w_phase + w_magnitude + w_slope` = 1.1: must be 1"
        );
    }

    #[test]
    fn the_warping_window_bounds_the_path() {
        // A model that is the reference delayed by 100 samples (2σ), rated without the
        // phase shift (ε_P* · N < 1): a band of ⌈0.1 · 1001⌉ − 1 = 100 samples lets the
        // warping undo the delay, and ε_mag is near 0; a band of ⌈0.01 · 1001⌉ − 1 = 10
        // leaves at least 90 samples of it, an L1 difference near that of Gaussians 1.8σ
        // apart, 2 · (2Φ(0.9) − 1) = 1.26 of their area.
        let n = 1001;
        let reference = curve(n, |i| gaussian(i, 0.05, 0.005));
        let model = curve(n, |i| gaussian(i - 100, 0.05, 0.005));
        let narrow = Iso18571Params {
            max_shift: 1e-4,
            dtw_window: 0.01,
            ..Default::default()
        };
        let wide = Iso18571Params {
            dtw_window: 0.1,
            ..narrow.clone()
        };
        let r_narrow = rate(&reference, &model, DT, &narrow).unwrap();
        let r_wide = rate(&reference, &model, DT, &wide).unwrap();
        assert_eq!((r_narrow.shift_samples, r_wide.shift_samples), (0, 0));
        assert_eq!((r_narrow.phase, r_wide.phase), (1.0, 1.0));
        assert!(r_wide.magnitude_error < 1e-3, "{}", r_wide.magnitude_error);
        assert!(
            r_narrow.magnitude_error > 0.5,
            "{}",
            r_narrow.magnitude_error
        );
        // One sample more of delay than the band: every pair is at least a sample apart,
        // about the L1 difference of Gaussians 1/50 σ apart, 2 · (2Φ(0.01) − 1) = 0.016.
        let model = curve(n, |i| gaussian(i - 101, 0.05, 0.005));
        let r = rate(&reference, &model, DT, &wide).unwrap();
        assert!(r.magnitude_error > 0.005, "{}", r.magnitude_error);
    }

    #[test]
    fn equal_costs_are_broken_model_step_first_then_reference_then_both() {
        // C = [0, 0, 1] against T = [1, 1, 1], band over all cells. The accumulated costs:
        // row 0: 1, 2, 3; row 1: 2, 2 (from (0, 0)), 3 (from (1, 1), tied with (0, 1));
        // row 2: 2, 2 (from (1, 1), tied three ways), 2 (from (2, 1), tied with (1, 1)).
        // Back from (2, 2): (2, 1), (1, 1), (0, 0): Σ|C − T| = 1 + 1 + 0 + 0 = 2 and
        // Σ|T| = 4. The other five orders end with Σ|T| = 3 or 5.
        assert_eq!(
            warped_sums(&[0.0, 0.0, 1.0], &[1.0, 1.0, 1.0], 1.0),
            (2.0, 4.0)
        );
    }

    #[test]
    fn the_slope_is_a_smoothed_central_difference() {
        // x = (iΔt)²: the central differences are exact, 2iΔt, and a centred mean of a
        // straight line is the line. Only the one-sided ends differ, (x[1] − x[0]) / Δt = Δt
        // where the line has 0 and (x[19] − x[18]) / Δt = 37Δt where it has 38Δt, and the
        // shrinking windows (1, 3, 5, 7 and 9 samples) carry that into the first and last
        // samples: slope[m] = 2mΔt + Δt / (2m + 1), slope[19 − m] = 2(19 − m)Δt − Δt / (2m + 1)
        // for m = 0 … 4; exact in between.
        let x: Vec<f64> = (0..20).map(|i| (i as f64 * DT).powi(2)).collect();
        let slope = smoothed_slope(&x, DT);
        for (i, s) in slope.iter().enumerate() {
            let line = 2.0 * i as f64 * DT;
            let expected = match i {
                0..=4 => line + DT / (2 * i + 1) as f64,
                15..=19 => line - DT / (2 * (19 - i) + 1) as f64,
                _ => line,
            };
            assert!(
                (s - expected).abs() < 1e-12,
                "{i}: {s}, expected {expected}"
            );
        }
    }
}
