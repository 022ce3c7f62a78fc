//! Four samples at once: the value type of the generated per-sample functions over lanes
//! (`sample_lanes`), its operations, and the Cholesky solve over lanes.
//!
//! Every operation is the scalar one applied lane by lane, in the same order (Rust fuses no
//! multiply and add), so a lane holds, bit for bit, what the scalar function gives for its
//! sample; the arrays are what the compiler vectorises (two SSE2 registers a value).

use std::ops::{Add, Div, Mul, Neg, Sub};

use super::dynamics::BaseInput;
use super::trig::{Angle, Real, applies, polynomial};

/// The number of samples a lane value holds.
pub const LANES: usize = 4;

/// Four values, one per sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F64x4(pub [f64; LANES]);

impl F64x4 {
    /// The same value in every lane.
    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        F64x4([v; LANES])
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let a = self.0;
        F64x4([f(a[0]), f(a[1]), f(a[2]), f(a[3])])
    }

    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.0, other.0);
        F64x4([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])])
    }

    /// The square root of every lane.
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    /// `e` to the power of every lane (`f64::exp`).
    #[inline(always)]
    pub fn exp(self) -> Self {
        self.map(f64::exp)
    }

    /// The natural logarithm of every lane (`f64::ln`).
    #[inline(always)]
    pub fn ln(self) -> Self {
        self.map(f64::ln)
    }

    /// The hyperbolic tangent of every lane (`f64::tanh`).
    #[inline(always)]
    pub fn tanh(self) -> Self {
        self.map(f64::tanh)
    }

    /// Every lane to the integer power `k`.
    #[inline(always)]
    pub fn powi(self, k: i32) -> Self {
        self.map(|v| v.powi(k))
    }

    /// Whether every lane is finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
}

impl From<f64> for F64x4 {
    #[inline(always)]
    fn from(v: f64) -> Self {
        F64x4::splat(v)
    }
}

macro_rules! lane_op {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, rhs: F64x4) -> F64x4 {
                self.zip(rhs, |a, b| a $op b)
            }
        }
        impl $trait<f64> for F64x4 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, rhs: f64) -> F64x4 {
                self.map(|a| a $op rhs)
            }
        }
        impl $trait<F64x4> for f64 {
            type Output = F64x4;
            #[inline(always)]
            fn $method(self, rhs: F64x4) -> F64x4 {
                rhs.map(|b| self $op b)
            }
        }
    };
}

lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        self.map(|a| -a)
    }
}

/// `if c >= 0.0 { nonneg } else { neg }`, lane by lane.
#[inline(always)]
pub fn if_nonneg(c: impl Into<F64x4>, nonneg: impl Into<F64x4>, neg: impl Into<F64x4>) -> F64x4 {
    let (c, p, q) = (c.into().0, nonneg.into().0, neg.into().0);
    F64x4(std::array::from_fn(
        |i| if c[i] >= 0.0 { p[i] } else { q[i] },
    ))
}

/// `a.max(b)`, lane by lane.
#[inline(always)]
pub fn max(a: impl Into<F64x4>, b: impl Into<F64x4>) -> F64x4 {
    a.into().zip(b.into(), f64::max)
}

impl Angle for F64x4 {
    /// The polynomial in every lane, and libm's in a lane it does not apply to (see
    /// [`crate::equations::trig`]), so every lane is the scalar `sin_cos` of its value.
    #[inline(always)]
    fn sin_and_cos(self) -> (F64x4, F64x4) {
        let (mut s, mut c, y0, j) = polynomial(self);
        let x = self.0;
        let applies: [bool; LANES] = std::array::from_fn(|i| applies(x[i], y0.0[i], j.0[i]));
        if !applies.iter().all(|&a| a) {
            for i in 0..LANES {
                if !applies[i] {
                    (s.0[i], c.0[i]) = x[i].sin_cos();
                }
            }
        }
        (s, c)
    }
}

impl Real for F64x4 {
    #[inline(always)]
    fn splat(v: f64) -> F64x4 {
        F64x4::splat(v)
    }

    #[inline(always)]
    fn quadrant(k: F64x4, sin_r: F64x4, cos_r: F64x4) -> (F64x4, F64x4) {
        let parts: [(f64, f64); LANES] =
            std::array::from_fn(|i| f64::quadrant(k.0[i], sin_r.0[i], cos_r.0[i]));
        (
            F64x4(std::array::from_fn(|i| parts[i].0)),
            F64x4(std::array::from_fn(|i| parts[i].1)),
        )
    }
}

/// Four samples' channels `out` (lane values) into `rows`, the four rows of the channels one
/// after the other.
#[inline(always)]
pub fn store_rows<const NC: usize>(out: &[F64x4; NC], rows: &mut [f64]) {
    for (lane, row) in rows[..LANES * NC].chunks_exact_mut(NC).enumerate() {
        for (channel, value) in row.iter_mut().zip(out) {
            *channel = value.0[lane];
        }
    }
}

/// The base inputs of four samples ([`BaseInput`]), field by field.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseLanes {
    /// The base pivot's acceleration along x (m/s²).
    pub a_x: F64x4,
    /// The base pivot's acceleration along y (m/s²).
    pub a_y: F64x4,
    /// The prescribed links' rotation (rad).
    pub rot: F64x4,
    /// Their angular velocity (rad/s).
    pub omega: F64x4,
    /// Their angular acceleration (rad/s²).
    pub alpha: F64x4,
    /// The time (s).
    pub t: F64x4,
}

impl BaseLanes {
    /// The base inputs of four samples.
    pub fn new(b: [BaseInput; LANES]) -> Self {
        let field = |f: fn(&BaseInput) -> f64| F64x4(std::array::from_fn(|i| f(&b[i])));
        BaseLanes {
            a_x: field(|b| b.a_x),
            a_y: field(|b| b.a_y),
            rot: field(|b| b.rot),
            omega: field(|b| b.omega),
            alpha: field(|b| b.alpha),
            t: field(|b| b.t),
        }
    }

    /// Lane `i`'s base input.
    pub fn lane(&self, i: usize) -> BaseInput {
        BaseInput {
            a_x: self.a_x.0[i],
            a_y: self.a_y.0[i],
            rot: self.rot.0[i],
            omega: self.omega.0[i],
            alpha: self.alpha.0[i],
            t: self.t.0[i],
        }
    }
}

/// [`crate::equations::cholesky::factor_and_solve`] over lanes: `M·x = b` in place for four
/// samples, the same operations in every lane. Returns a non-positive pivot's index if any
/// lane has one (the caller then finds which sample, by the scalar function).
#[inline(always)]
pub fn factor_and_solve<const N: usize, const NN: usize>(
    mass: &mut [F64x4; NN],
    b: &mut [F64x4; N],
) -> Result<(), usize> {
    let n = N;
    let a = mass;
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d = d - a[j * n + k] * a[j * n + k];
        }
        if !d.0.iter().all(|&d| d > 0.0 && d.is_finite()) {
            return Err(j);
        }
        let inv = 1.0 / d.sqrt();
        a[j * n + j] = inv;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s = s - a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s * inv;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s = s - a[i * n + k] * b[k];
        }
        b[i] = s * a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s = s - a[k * n + i] * b[k];
        }
        b[i] = s * a[i * n + i];
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::equations::cholesky;
    use crate::equations::trig::sin_cos;

    /// A small deterministic generator of test values.
    struct Lcg(u64);

    impl Lcg {
        fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            lo + (hi - lo) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn every_lane_is_the_scalar_sin_cos_bit_for_bit() {
        let mut rng = Lcg(3);
        let special = [0.0, -0.0, f64::NAN, f64::INFINITY, 2e6, -1e300, 1e-310];
        for k in 0..20_000 {
            let mut x: [f64; LANES] = std::array::from_fn(|_| rng.uniform(-40.0, 40.0));
            if k % 50 == 0 {
                x[k % LANES] = special[(k / 50) % special.len()];
            }
            let (s, c) = sin_cos(F64x4(x));
            for (i, &x) in x.iter().enumerate() {
                let (ws, wc) = sin_cos(x);
                assert_eq!(s.0[i].to_bits(), ws.to_bits(), "sin {x}");
                assert_eq!(c.0[i].to_bits(), wc.to_bits(), "cos {x}");
            }
        }
    }

    #[test]
    fn every_lane_is_the_scalar_function_bit_for_bit() {
        let mut rng = Lcg(5);
        let special = [
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-310,
            -1e-310,
            709.8,
            -745.2,
            -1.0,
            f64::MAX,
            20.0,
            -20.0,
        ];
        for k in 0..20_000 {
            let mut x: [f64; LANES] = std::array::from_fn(|_| rng.uniform(-40.0, 40.0));
            if k % 2 == 0 {
                x[k % LANES] = rng.uniform(0.0, 1e-3);
            }
            if k % 50 == 1 {
                x[k % LANES] = special[(k / 50) % special.len()];
            }
            let each = |name: &str, got: F64x4, scalar: fn(f64) -> f64| {
                for (i, &x) in x.iter().enumerate() {
                    let want = scalar(x);
                    assert!(
                        got.0[i].to_bits() == want.to_bits()
                            || (got.0[i].is_nan() && want.is_nan()),
                        "{name} {x}: {} vs {want}",
                        got.0[i]
                    );
                }
            };
            each("sqrt", F64x4(x).sqrt(), f64::sqrt);
            each("exp", F64x4(x).exp(), f64::exp);
            each("ln", F64x4(x).ln(), f64::ln);
            each("tanh", F64x4(x).tanh(), f64::tanh);
        }
    }

    #[test]
    fn operations_are_lane_by_lane() {
        let (a, b) = (
            F64x4([1.0, -2.0, 0.5, 3.0]),
            F64x4([2.0, 0.0, -1.0, f64::NAN]),
        );
        assert_eq!((a + b).0[..3], [3.0, -2.0, -0.5]);
        assert_eq!((a - 1.0).0, [0.0, -3.0, -0.5, 2.0]);
        assert_eq!((2.0 * a).0, [2.0, -4.0, 1.0, 6.0]);
        assert_eq!((a / 2.0).0, [0.5, -1.0, 0.25, 1.5]);
        assert_eq!((1.0 / a).0, [1.0, -0.5, 2.0, 1.0 / 3.0]);
        assert_eq!((-a).0, [-1.0, 2.0, -0.5, -3.0]);
        assert_eq!(max(a, b).0, [2.0, 0.0, 0.5, 3.0]);
        assert_eq!(max(0.0, a).0, [1.0, 0.0, 0.5, 3.0]);
        assert_eq!(if_nonneg(a, 1.0, b).0[..3], [1.0, 0.0, 1.0]);
        assert_eq!(a.powi(3).0, [1.0, -8.0, 0.125, 27.0]);
        assert_eq!(F64x4([4.0, 9.0, 0.25, 2.0]).sqrt().0[..3], [2.0, 3.0, 0.5]);
        let e = std::f64::consts::E;
        assert_eq!(F64x4([0.0, 1.0, -1.0, 2.0]).exp().0[..2], [1.0, e]);
        assert_eq!(
            F64x4([1.0, e, 0.0, -1.0]).ln().0[..3],
            [0.0, 1.0, f64::NEG_INFINITY]
        );
        assert!(F64x4([1.0, e, 0.0, -1.0]).ln().0[3].is_nan());
        assert_eq!(
            F64x4([0.0, 30.0, -30.0, 0.5]).tanh().0[..3],
            [0.0, 1.0, -1.0]
        );
        assert!(!b.is_finite() && a.is_finite());
    }

    #[test]
    fn the_cholesky_solve_over_lanes_is_the_scalar_one_in_each_lane() {
        let mut rng = Lcg(9);
        for _ in 0..200 {
            // M = A·Aᵀ + I, positive definite
            let samples: Vec<([f64; 16], [f64; 4])> = (0..LANES)
                .map(|_| {
                    let a: [f64; 16] = std::array::from_fn(|_| rng.uniform(-1.0, 1.0));
                    let m = std::array::from_fn(|k| {
                        let (r, c) = (k / 4, k % 4);
                        (0..4).map(|i| a[r * 4 + i] * a[c * 4 + i]).sum::<f64>()
                            + f64::from(u8::from(r == c))
                    });
                    (m, std::array::from_fn(|_| rng.uniform(-5.0, 5.0)))
                })
                .collect();
            let mut m: [F64x4; 16] =
                std::array::from_fn(|k| F64x4(std::array::from_fn(|i| samples[i].0[k])));
            let mut b: [F64x4; 4] =
                std::array::from_fn(|k| F64x4(std::array::from_fn(|i| samples[i].1[k])));
            factor_and_solve(&mut m, &mut b).unwrap();
            for (i, (mut ms, mut bs)) in samples.into_iter().enumerate() {
                cholesky::factor_and_solve(&mut ms, &mut bs).unwrap();
                for k in 0..4 {
                    assert_eq!(b[k].0[i].to_bits(), bs[k].to_bits());
                }
            }
        }
        // one lane's matrix not positive definite: its pivot
        let mut m = [F64x4::splat(0.0); 4];
        m[0] = F64x4([1.0, 1.0, 1.0, 1.0]);
        m[3] = F64x4([1.0, -1.0, 1.0, 1.0]);
        let mut b = [F64x4::splat(1.0); 2];
        assert_eq!(factor_and_solve(&mut m, &mut b), Err(1));
    }
}
