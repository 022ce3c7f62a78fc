//! A measured T1 motion as the base input of the equations driven at T1.
//!
//! Every signal becomes a value, a rate and an acceleration at each sample, by three-point
//! finite differences on the samples as given (central inside, one-sided at the two ends, on
//! an uneven spacing too; exact for a quadratic), and is linear between its samples:
//! - an acceleration (`g`, `m/s^2`) is a sampled signal, taken as it is and interpolated
//!   linearly;
//! - a displacement from the start is differentiated twice (its second difference);
//! - the rotation gives `rot` itself, its rate `omega` (first difference) and its
//!   acceleration `alpha` (second difference), each interpolated linearly.
//!
//! No smoothing and no CFC filter is applied: a noisy displacement should be filtered before.
//! Accelerations in T1's own axes are resolved into the ground's with the T1 link's angle
//! θ(t) = θ(0) + rot(t): T1's x axis is the link's forward normal `(cos θ, −sin θ)` and its z
//! axis (down) is minus the link's direction `(sin θ, cos θ)` (x forward, y up), so its axes
//! are the ground's when the link is upright. z is down (SAE J211): the equations' a_y (up) is
//! −a_z. Past the last sample the motion holds its last values.

use crate::equations::BaseInput;
use whiplash_spec::model::{T1Axes, T1Motion, T1Signal};

/// A T1 motion ready to drive a run: the base input at any time.
#[derive(Clone, Debug, PartialEq)]
pub struct T1Drive {
    /// Sample times (s).
    t: Vec<f64>,
    /// T1's acceleration along the ground's x, forward, at each sample (m/s²).
    a_x: Vec<f64>,
    /// T1's acceleration along the ground's y, up, at each sample (m/s²).
    a_y: Vec<f64>,
    /// The rotation from the start at each sample (rad), its rate (rad/s) and acceleration
    /// (rad/s²).
    rot: Vec<f64>,
    omega: Vec<f64>,
    alpha: Vec<f64>,
}

/// The first and second derivatives of `y` at each of the times `t`, by three-point
/// differences (one-sided at the ends); a single sample has zero derivatives, two a constant
/// slope.
fn derivatives(t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = t.len();
    if n < 3 {
        let slope = if n == 2 {
            (y[1] - y[0]) / (t[1] - t[0])
        } else {
            0.0
        };
        return (vec![slope; n], vec![0.0; n]);
    }
    // the derivatives at t[at] of the parabola through samples i, i+1, i+2
    let parabola = |i: usize, at: f64| -> (f64, f64) {
        let (t0, t1, t2) = (t[i], t[i + 1], t[i + 2]);
        let (y0, y1, y2) = (y[i], y[i + 1], y[i + 2]);
        let d01 = (y1 - y0) / (t1 - t0);
        let d12 = (y2 - y1) / (t2 - t1);
        let second = 2.0 * (d12 - d01) / (t2 - t0);
        // y' at `at` of y0 + d01·(s − t0) + second/2·(s − t0)(s − t1)
        let first = d01 + 0.5 * second * ((at - t0) + (at - t1));
        (first, second)
    };
    t.iter()
        .enumerate()
        .map(|(k, &at)| parabola(k.saturating_sub(1).min(n - 3), at))
        .unzip()
}

impl T1Drive {
    /// The drive of `motion`, whose T1 link starts at `initial_angle` (rad from the vertical,
    /// forward positive): T1's own axes turn with it from there.
    pub fn new(motion: &T1Motion, initial_angle: f64) -> T1Drive {
        let t = motion.t.clone();
        let acceleration = |signal: &T1Signal| match signal {
            T1Signal::Acceleration(a) => a.clone(),
            T1Signal::Displacement(d) => derivatives(&t, d).1,
        };
        let (x, z) = (acceleration(&motion.x), acceleration(&motion.z));
        let rot = motion.rot.clone();
        let (omega, alpha) = derivatives(&t, &rot);
        let (a_x, a_y) = match motion.axes {
            T1Axes::Ground => (x, z.iter().map(|z| -z).collect()),
            T1Axes::T1 => x
                .iter()
                .zip(&z)
                .zip(&rot)
                .map(|((&x, &z), &r)| {
                    let (s, c) = (initial_angle + r).sin_cos();
                    (x * c - z * s, -x * s - z * c)
                })
                .unzip(),
        };
        T1Drive {
            t,
            a_x,
            a_y,
            rot,
            omega,
            alpha,
        }
    }

    /// The base input at time `t` (s): linear between the samples, the last held after them.
    pub fn at(&self, t: f64) -> BaseInput {
        let times = &self.t;
        let last = times.len() - 1;
        let (i, w) = if t <= times[0] {
            (0, 0.0)
        } else if t >= times[last] {
            (last, 0.0)
        } else {
            let i = times.partition_point(|&s| s <= t) - 1;
            (i, (t - times[i]) / (times[i + 1] - times[i]))
        };
        let at = |v: &[f64]| {
            if w == 0.0 {
                v[i]
            } else {
                v[i] + w * (v[i + 1] - v[i])
            }
        };
        BaseInput {
            a_x: at(&self.a_x),
            a_y: at(&self.a_y),
            rot: at(&self.rot),
            omega: at(&self.omega),
            alpha: at(&self.alpha),
            t,
        }
    }

    /// The rate of [`T1Drive::at`] at time `t` (s): the slope of each interpolant over the
    /// interval holding t (the later one at a sample), zero before the first and after the
    /// last sample.
    pub fn rate(&self, t: f64) -> BaseInput {
        let times = &self.t;
        let last = times.len() - 1;
        if last == 0 || t < times[0] || t >= times[last] {
            return BaseInput {
                t: 1.0,
                ..BaseInput::default()
            };
        }
        let i = times.partition_point(|&s| s <= t) - 1;
        let h = times[i + 1] - times[i];
        let slope = |v: &[f64]| (v[i + 1] - v[i]) / h;
        BaseInput {
            a_x: slope(&self.a_x),
            a_y: slope(&self.a_y),
            rot: slope(&self.rot),
            omega: slope(&self.omega),
            alpha: slope(&self.alpha),
            t: 1.0,
        }
    }

    /// The kinks of the interpolants (s): every inner sample.
    pub fn breakpoints(&self) -> Vec<f64> {
        self.t[1..self.t.len().saturating_sub(1)].to_vec()
    }

    /// The time of the last sample (s), where a run without an explicit duration ends.
    pub fn end(&self) -> f64 {
        self.t[self.t.len() - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motion(t: Vec<f64>, x: T1Signal, z: T1Signal, rot: Vec<f64>, axes: T1Axes) -> T1Motion {
        T1Motion {
            source: "test".into(),
            t,
            x,
            z,
            rot,
            columns: ["x".into(), "z".into(), "rot".into()],
            axes,
        }
    }

    #[test]
    fn a_sine_displacement_has_minus_omega_squared_times_it_as_acceleration() {
        // x = A·sin(ωt) sampled at 10 kHz: ẍ = −ω²·A·sin(ωt); the second difference errs by
        // about ω⁴·A·h²/12 ≈ 2.6e-4 of ω²·A here, at the ends by its one-sided O(h) more
        let (amplitude, w, h) = (0.01, 2.0 * std::f64::consts::PI * 10.0, 1e-4);
        let t: Vec<f64> = (0..=2000).map(|k| k as f64 * h).collect();
        let x: Vec<f64> = t.iter().map(|&t| amplitude * (w * t).sin()).collect();
        let zero = vec![0.0; t.len()];
        let drive = T1Drive::new(
            &motion(
                t.clone(),
                T1Signal::Displacement(x),
                T1Signal::Displacement(zero.clone()),
                zero,
                T1Axes::Ground,
            ),
            0.3,
        );
        let peak = w * w * amplitude;
        for &at in &[0.0123, 0.05, 0.0777, 0.15] {
            let expected = -peak * (w * at).sin();
            let b = drive.at(at);
            // between samples linear interpolation adds ω²·h²/8 of the peak at most
            assert!(
                (b.a_x - expected).abs() < 2e-3 * peak,
                "{at}: {} {expected}",
                b.a_x
            );
            assert_eq!(b.a_y, 0.0);
        }
    }

    #[test]
    fn a_quadratic_rotation_has_a_constant_angular_acceleration() {
        // rot = 3·t² on an uneven grid: omega = 6·t, alpha = 6, exactly (to rounding)
        let t = vec![0.0, 0.001, 0.003, 0.004, 0.008, 0.0085, 0.01];
        let rot: Vec<f64> = t.iter().map(|t| 3.0 * t * t).collect();
        let zero = vec![0.0; t.len()];
        let drive = T1Drive::new(
            &motion(
                t.clone(),
                T1Signal::Acceleration(zero.clone()),
                T1Signal::Acceleration(zero),
                rot,
                T1Axes::Ground,
            ),
            0.0,
        );
        for &at in &[0.0, 0.0005, 0.002, 0.0041, 0.0083, 0.01] {
            let b = drive.at(at);
            assert!((b.alpha - 6.0).abs() < 1e-9, "{at}: {}", b.alpha);
            // omega linear between samples of 6·t is 6·t
            assert!((b.omega - 6.0 * at).abs() < 1e-12, "{at}: {}", b.omega);
        }
        assert_eq!(drive.end(), 0.01);
        assert_eq!(drive.breakpoints(), t[1..t.len() - 1].to_vec());
    }

    #[test]
    fn accelerations_in_t1_axes_turn_with_the_link_and_z_is_down() {
        // a pure 10 m/s² along T1's x when the link stands at 30° (20° and 10° of rotation):
        // along the forward normal (cos 30°, −sin 30°)
        let t = vec![0.0, 1.0];
        let drive = |axes| {
            T1Drive::new(
                &motion(
                    t.clone(),
                    T1Signal::Acceleration(vec![10.0, 10.0]),
                    T1Signal::Acceleration(vec![4.0, 4.0]),
                    vec![10f64.to_radians(); 2],
                    axes,
                ),
                20f64.to_radians(),
            )
            .at(0.5)
        };
        let ground = drive(T1Axes::Ground);
        assert_eq!((ground.a_x, ground.a_y), (10.0, -4.0));
        let own = drive(T1Axes::T1);
        let (s, c) = (0.5, 3f64.sqrt() / 2.0);
        // x along (c, −s), z (down) along −(s, c)
        assert!((own.a_x - (10.0 * c - 4.0 * s)).abs() < 1e-12);
        assert!((own.a_y - (-10.0 * s - 4.0 * c)).abs() < 1e-12);
    }
}
