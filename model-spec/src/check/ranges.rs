//! Plausible ranges: the largest magnitude a value of each dimension may have, in SI.
//!
//! A finite value can still be far past anything a body, a seat or a vehicle has: `mass:
//! 1e308 kg` reads, and the run then fails deep in the solver ("mass matrix is not positive
//! definite") naming no field. The checker refuses such a value where it is written. The
//! bounds are generous on purpose, a thousand times or more beyond what the product models,
//! so no real model, pulse or measurement meets them; they only catch a typo in an exponent
//! or a hostile number, well before squares and products of values overflow `f64` (1.8e308).

use crate::units::Dimension;

/// One dimension's bound and the reason for it.
struct Bound {
    dimension: Dimension,
    /// The largest magnitude (SI).
    most: f64,
}

/// The bounds, by dimension (SI). The reason for each:
/// - length 1 km: a car is 5 m long, a link or a backset centimetres, a sled's travel a metre;
/// - mass 1 000 t: 25 times the heaviest road vehicle (40 t) of a two-vehicle impact, a body
///   is tens of kilograms;
/// - time 10 000 s: a crash lasts 0.1 s and a run 0.3 s;
/// - frequency 1 GHz: crash data are sampled at 10 kHz;
/// - angle 1 000 rad: 160 turns, where a posture, a spring's or a damping factor's table and
///   a range of motion's limits and angle scales stay within one;
/// - speed 1 km/s: three times the speed of sound, a rear impact's Δv is a few m/s;
/// - acceleration 10⁶ m/s² (10⁵ g): a crash pulse peaks below 100 g, a head's acceleration
///   below 1 000 g;
/// - a pure number (awareness, a ratio, a damping factor) 10⁶.
///
/// Every other dimension (stiffness, damping, inertia, force, moment, a feedback law's gains)
/// may reach 10¹²: a neck's rotational stiffness is 10² N·m/rad, a bumper's 10⁶ N/m, a
/// contact's at most 10⁷, a spring table's or a range of motion's moments tens of N·m, a
/// muscle's maximum isometric force 10³ N and a reflex gain a few per radian.
const BOUNDS: [Bound; 8] = [
    Bound {
        dimension: Dimension::LENGTH,
        most: 1e3,
    },
    Bound {
        dimension: Dimension::MASS,
        most: 1e6,
    },
    Bound {
        dimension: Dimension::TIME,
        most: 1e4,
    },
    Bound {
        dimension: Dimension::FREQUENCY,
        most: 1e9,
    },
    Bound {
        dimension: Dimension::ANGLE,
        most: 1e3,
    },
    Bound {
        dimension: Dimension::SPEED,
        most: 1e3,
    },
    Bound {
        dimension: Dimension::ACCELERATION,
        most: 1e6,
    },
    Bound {
        dimension: Dimension::NONE,
        most: 1e6,
    },
];

/// The bound of every dimension not in [`BOUNDS`] (SI).
const OTHER_BOUND: f64 = 1e12;

/// The largest magnitude a value of `dimension` may have (SI): see the module's reasons.
pub fn plausible_bound(dimension: Dimension) -> f64 {
    BOUNDS
        .iter()
        .find(|b| b.dimension == dimension)
        .map_or(OTHER_BOUND, |b| b.most)
}

/// `Err` with the reason when `value` (SI, of `dimension`) is past its plausible bound.
pub fn check_plausible(value: f64, dimension: Dimension) -> Result<(), String> {
    let most = plausible_bound(dimension);
    if value.abs() <= most {
        return Ok(());
    }
    let unit = |v: f64| {
        if dimension == Dimension::NONE {
            format!("{v:e}")
        } else {
            format!("{v:e} {dimension}")
        }
    };
    Err(format!(
        "{} is past the plausible range of {}: at most {} in magnitude",
        unit(value),
        dimension.describe(),
        unit(most)
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_past_its_bound_is_refused_with_the_bound() {
        assert_eq!(check_plausible(80.0, Dimension::MASS), Ok(()));
        assert_eq!(check_plausible(-1e6, Dimension::MASS), Ok(()));
        assert_eq!(
            check_plausible(1e308, Dimension::MASS),
            Err(
                "1e308 kg is past the plausible range of a mass (kg): at most 1e6 kg in magnitude"
                    .into()
            )
        );
        assert_eq!(
            check_plausible(-2e6, Dimension::NONE),
            Err(
                "-2e6 is past the plausible range of a pure number: at most 1e6 in magnitude"
                    .into()
            )
        );
        assert_eq!(plausible_bound(Dimension::ROTATIONAL_STIFFNESS), 1e12);
    }
}
