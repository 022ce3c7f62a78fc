//! The sine and cosine of the generated per-sample functions (`sample`, `sample_lanes`): a
//! polynomial with its own argument reduction, written so that four lanes of it
//! ([`crate::equations::lanes::F64x4`]) vectorise and give, lane by lane, the scalar bits.
//!
//! The argument is reduced by π/2 in the Cody–Waite manner: j = x·2/π rounded to the nearest
//! integer (by adding 1.5·2⁵²), and r = x − j·π/2 as a head and a tail from π/2 in three parts
//! (the first two of 33 bits, so that j times them is exact for |j| < 2²⁰): 118 bits of π/2,
//! an absolute error of r of about |j|·2⁻¹¹⁷. The sine and cosine of r ∈ [−π/4, π/4] are
//! fdlibm's minimax polynomials (`k_sin.c`, `k_cos.c`, of degree 13 and 14, their error below
//! 2⁻⁵⁸ relative), which take the tail, and the quadrant j mod 4 swaps and negates them.
//!
//! Largest error: 0.75 ulp against 200-bit references (mpmath) at 120 000 random arguments in
//! |x| ≤ 100 rad and beside the multiples of π/2 up to 300·π/2, where glibc's libm is within
//! 0.56 ulp; the tests hold it within 1 ulp of the platform's libm over |x| ≤ 100 rad densely,
//! beside the multiples of π/2 and out to the reduction's limit (the two differ in the last bit
//! at about one argument in eight). Past [`REDUCTION_LIMIT`], for infinities and NaN, and
//! where r is so small against j that its relative error could pass 2⁻⁶⁰ (|r| < |j|·2⁻⁵⁷,
//! within about 2⁻⁵⁷·|j| of a multiple of π/2), both functions are libm's.

use std::f64::consts::FRAC_2_PI;
use std::ops::{Add, Mul, Sub};

/// The largest |x| (rad) the polynomial's reduction takes: past it, libm's `sin_cos`.
pub const REDUCTION_LIMIT: f64 = 1.0e6;

/// 1.5·2⁵²: adding it rounds a value below 2⁵¹ to an integer, held in the low mantissa bits.
const TO_INT: f64 = 6755399441055744.0;
/// π/2 in three parts: the first 33 bits, the next 33 bits, the rest (fdlibm's `pio2_1`,
/// `pio2_2`, `pio2_2t`).
const PIO2_1: f64 = 1.5707963267341256;
const PIO2_2: f64 = 6.077100506303966e-11;
const PIO2_2T: f64 = 2.0222662487959506e-21;
/// 2⁻⁵⁷: below |j| times it, r is left to libm.
const SMALL_R: f64 = 6.938893903907228e-18;

const S1: f64 = -0.16666666666666632;
const S2: f64 = 0.00833333333332249;
const S3: f64 = -0.0001984126982985795;
const S4: f64 = 2.7557313707070068e-6;
const S5: f64 = -2.5050760253406863e-8;
const S6: f64 = 1.58969099521155e-10;

const C1: f64 = 0.0416666666666666;
const C2: f64 = -0.001388888888887411;
const C3: f64 = 2.480158728947673e-5;
const C4: f64 = -2.7557314351390663e-7;
const C5: f64 = 2.087572321298175e-9;
const C6: f64 = -1.1359647557788195e-11;

/// What the generated code takes sines and cosines of: one value, or four lanes of them
/// ([`crate::equations::lanes::F64x4`]), each lane as the scalar function gives it.
pub trait Angle: Copy {
    /// The sine and cosine (the polynomial, or libm's where it does not apply).
    fn sin_and_cos(self) -> (Self, Self);
}

impl Angle for f64 {
    #[inline]
    fn sin_and_cos(self) -> (f64, f64) {
        let (s, c, y0, j) = polynomial(self);
        if applies(self, y0, j) {
            (s, c)
        } else {
            self.sin_cos()
        }
    }
}

/// The sine and cosine of x (rad): the polynomial, or libm's where it does not apply (see the
/// module's documentation).
#[inline]
pub fn sin_cos<T: Angle>(x: T) -> (T, T) {
    x.sin_and_cos()
}

/// The sine of x (rad), as [`sin_cos`] gives it.
#[inline]
pub fn sin<T: Angle>(x: T) -> T {
    x.sin_and_cos().0
}

/// The cosine of x (rad), as [`sin_cos`] gives it.
#[inline]
pub fn cos<T: Angle>(x: T) -> T {
    x.sin_and_cos().1
}

/// The values the polynomial is computed on: one, or four lanes, with the same operations.
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
{
    /// The value `v` (in every lane).
    fn splat(v: f64) -> Self;
    /// The sine and cosine of x from those of r = x − j·π/2, `k` holding j mod 4 in its low
    /// bits.
    fn quadrant(k: Self, sin_r: Self, cos_r: Self) -> (Self, Self);
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }

    #[inline(always)]
    fn quadrant(k: f64, sin_r: f64, cos_r: f64) -> (f64, f64) {
        // j mod 4: the low bits of k's mantissa (1.5·2⁵² contributes a multiple of 4);
        // 1: (cos r, −sin r); 2: (−sin r, −cos r); 3: (−cos r, sin r)
        let quadrant = k.to_bits();
        let swap = 0u64.wrapping_sub(quadrant & 1);
        let (sb, cb) = (sin_r.to_bits(), cos_r.to_bits());
        let s = (sb & !swap) | (cb & swap);
        let c = (cb & !swap) | (sb & swap);
        let s = s ^ ((quadrant & 2) << 62);
        let c = c ^ ((quadrant.wrapping_add(1) & 2) << 62);
        (f64::from_bits(s), f64::from_bits(c))
    }
}

/// Whether the polynomial's values at x are its to give, from its reduced y0 and j: x within
/// the reduction's range, and not too close to a multiple of π/2 (NaN and infinities not).
#[inline(always)]
pub(crate) fn applies(x: f64, y0: f64, j: f64) -> bool {
    x.abs() <= REDUCTION_LIMIT && y0.abs() >= j.abs() * SMALL_R
}

/// The polynomial's sine and cosine, with the reduced argument's head y0 and j for
/// [`applies`]: straight-line arithmetic, the same for every lane, without a branch.
#[inline(always)]
pub(crate) fn polynomial<T: Real>(x: T) -> (T, T, T, T) {
    let k = x * FRAC_2_PI + TO_INT;
    let j = k - TO_INT;
    // r = x − j·π/2 = y0 + y1: j·PIO2_1 and j·PIO2_2 are exact, x − j·PIO2_1 too (Sterbenz)
    let t = x - j * PIO2_1;
    let w = j * PIO2_2;
    let r = t - w;
    let w = j * PIO2_2T - ((t - r) - w);
    let y0 = r - w;
    let y1 = (r - y0) - w;

    let z = y0 * y0;
    let v = z * y0;
    let zz = z * z;
    let rs = (z * (z * S4 + S3) + S2) + z * zz * (z * S6 + S5);
    let sin_r = y0 - ((z * (y1 * 0.5 - v * rs) - y1) - v * S1);
    let rc = z * (z * (z * C3 + C2) + C1) + zz * zz * (z * (z * C6 + C5) + C4);
    let hz = z * 0.5;
    let one_minus = T::splat(1.0) - hz;
    let cos_r = one_minus + (((T::splat(1.0) - one_minus) - hz) + (z * rc - y0 * y1));
    let (s, c) = T::quadrant(k, sin_r, cos_r);
    (s, c, y0, j)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance in units in the last place between two finite values of one sign, or
    /// between zeros.
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        a.to_bits().abs_diff(b.to_bits())
    }

    fn largest_error(xs: impl Iterator<Item = f64>) -> (u64, usize, usize) {
        let (mut worst, mut differ, mut count) = (0, 0, 0);
        for x in xs {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            let e = ulps(s, ls).max(ulps(c, lc));
            worst = worst.max(e);
            differ += usize::from(e > 0);
            count += 1;
        }
        (worst, differ, count)
    }

    #[test]
    fn within_one_ulp_of_libm_densely_over_a_hundred_radians() {
        // 2·10⁶ arguments over [−100, 100], not on a grid libm could favour
        let xs = (0..2_000_000).map(|i| -100.0 + (i as f64 + 0.377) * 1e-4);
        let (worst, differ, count) = largest_error(xs);
        assert!(worst <= 1, "{worst} ulps");
        // the polynomial is no libm call in disguise: it differs somewhere
        assert!(
            differ > 0 && differ < count / 4,
            "{differ} of {count} differ"
        );
    }

    #[test]
    fn within_one_ulp_near_multiples_of_half_pi_and_far_out() {
        let mut xs = Vec::new();
        for j in -200i32..=200 {
            let centre = f64::from(j) * std::f64::consts::FRAC_PI_2;
            let mut x = centre;
            for _ in 0..50 {
                xs.push(x);
                x = f64::from_bits(x.to_bits() + 1);
            }
            let mut x = centre;
            for _ in 0..50 {
                x = f64::from_bits(x.to_bits() - 1);
                xs.push(x);
            }
            for e in 1..40 {
                xs.push(centre + 2f64.powi(-e));
                xs.push(centre - 2f64.powi(-e));
            }
        }
        // out to the reduction's limit, logarithmically
        let mut x = 100.0;
        while x < REDUCTION_LIMIT {
            xs.extend([x, -x, x.next_up(), x * 1.000_000_1]);
            x *= 1.001;
        }
        let (worst, _, _) = largest_error(xs.into_iter());
        assert!(worst <= 1, "{worst} ulps");
    }

    #[test]
    fn special_values_are_exact_or_libms() {
        let (s, c) = sin_cos(0.0);
        assert_eq!((s.to_bits(), c), (0.0f64.to_bits(), 1.0));
        let (s, c) = sin_cos(-0.0);
        assert_eq!((s.to_bits(), c), ((-0.0f64).to_bits(), 1.0));
        for tiny in [5e-324, 1e-300, f64::MIN_POSITIVE, 1e-20, 1e-9] {
            assert_eq!(sin_cos(tiny), (tiny, 1.0), "{tiny}");
            assert_eq!(sin_cos(-tiny), (-tiny, 1.0), "{tiny}");
        }
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        for x in [REDUCTION_LIMIT.next_up(), 1e7, -3e9, 1e300, f64::MAX] {
            assert_eq!(sin_cos(x), x.sin_cos(), "{x}");
        }
        assert_eq!(sin(0.5), sin_cos(0.5).0);
        assert_eq!(cos(0.5), sin_cos(0.5).1);
    }

    #[test]
    fn arguments_next_to_a_multiple_of_half_pi_are_left_to_libm() {
        // the doubles next to j·π/2: some are within |j|·2⁻⁵⁷ of it
        let mut left = 0;
        for j in 1..20_000 {
            let centre = f64::from(j) * std::f64::consts::FRAC_PI_2;
            for x in [centre.next_down(), centre, centre.next_up()] {
                let (_, _, y0, j) = polynomial(x);
                if !applies(x, y0, j) {
                    left += 1;
                    assert_eq!(sin_cos(x), x.sin_cos(), "{x}");
                }
            }
        }
        assert!(left > 0);
    }
}
