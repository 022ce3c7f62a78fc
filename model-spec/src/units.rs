//! Quantities with units, as a researcher writes them (`10 cm`, `20 deg`, `100 N*m/rad`).
//!
//! A plain number is SI.
//! A string is a decimal number followed by a unit expression: unit symbols joined by `*`
//! and `/`, each with an optional integer power (`kg*m^2`, `N*s/m^2`, `m/s^2`).
//! Conversion is exact: the decimal digits are shifted by the unit's power of ten before
//! the one rounding to `f64`, and a remaining rational factor (`km/h` is 10/36 m/s) costs
//! one more correctly rounded division.
//! So `9.51 cm` is the same `f64` as `0.0951` and `20 km/h` the same as `50.0 / 9.0`.

/// One g (m/s²): the acceleration of every value this product reads or reports in g (the
/// `gn` unit, the T1 acceleration criterion, the report). It is the model's default
/// gravity, 9.81 m/s², not standard gravity (9.80665 m/s², 0.03 % less), so that a value in
/// g and the model's own weight use one number.
pub const G: f64 = 9.81;
use std::fmt;

/// Physical dimension as integer powers of mass, length, time and plane angle.
///
/// Angle is kept as its own base dimension so that `N*m/rad` and `N*m` differ.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Dimension {
    /// Power of mass (kg).
    pub mass: i8,
    /// Power of length (m).
    pub length: i8,
    /// Power of time (s).
    pub time: i8,
    /// Power of plane angle (rad).
    pub angle: i8,
}

impl Dimension {
    const fn new(mass: i8, length: i8, time: i8, angle: i8) -> Dimension {
        Dimension {
            mass,
            length,
            time,
            angle,
        }
    }
    /// A pure number.
    pub const NONE: Dimension = Dimension::new(0, 0, 0, 0);
    /// Mass, kg.
    pub const MASS: Dimension = Dimension::new(1, 0, 0, 0);
    /// Length, m.
    pub const LENGTH: Dimension = Dimension::new(0, 1, 0, 0);
    /// Time, s.
    pub const TIME: Dimension = Dimension::new(0, 0, 1, 0);
    /// Frequency, 1/s.
    pub const FREQUENCY: Dimension = Dimension::new(0, 0, -1, 0);
    /// Plane angle, rad.
    pub const ANGLE: Dimension = Dimension::new(0, 0, 0, 1);
    /// Speed, m/s.
    pub const SPEED: Dimension = Dimension::new(0, 1, -1, 0);
    /// Acceleration, m/s².
    pub const ACCELERATION: Dimension = Dimension::new(0, 1, -2, 0);
    /// Force, N.
    pub const FORCE: Dimension = Dimension::new(1, 1, -2, 0);
    /// Moment of inertia, kg·m².
    pub const INERTIA: Dimension = Dimension::new(1, 2, 0, 0);
    /// Moment (torque), N·m.
    pub const MOMENT: Dimension = Dimension::new(1, 2, -2, 0);
    /// Rotational stiffness, N·m/rad.
    pub const ROTATIONAL_STIFFNESS: Dimension = Dimension::new(1, 2, -2, -1);
    /// Rotational damping, N·m·s/rad.
    pub const ROTATIONAL_DAMPING: Dimension = Dimension::new(1, 2, -1, -1);
    /// Linear stiffness, N/m.
    pub const STIFFNESS: Dimension = Dimension::new(1, 0, -2, 0);
    /// Hunt–Crossley damping, N·s/m².
    pub const HUNT_CROSSLEY_DAMPING: Dimension = Dimension::new(1, -1, -1, 0);
    /// A gain per angle, 1/rad (a feedback law's excitation per radian).
    pub const PER_ANGLE: Dimension = Dimension::new(0, 0, 0, -1);
    /// A gain per angular rate, s/rad (a feedback law's excitation per rad/s).
    pub const TIME_PER_ANGLE: Dimension = Dimension::new(0, 0, 1, -1);

    /// The SI unit of this dimension, written as the YAML accepts it.
    pub fn si_unit(self) -> String {
        let named = [
            (Dimension::NONE, "1"),
            (Dimension::MASS, "kg"),
            (Dimension::LENGTH, "m"),
            (Dimension::TIME, "s"),
            (Dimension::FREQUENCY, "Hz"),
            (Dimension::ANGLE, "rad"),
            (Dimension::SPEED, "m/s"),
            (Dimension::ACCELERATION, "m/s^2"),
            (Dimension::INERTIA, "kg*m^2"),
            (Dimension::FORCE, "N"),
            (Dimension::MOMENT, "N*m"),
            (Dimension::ROTATIONAL_STIFFNESS, "N*m/rad"),
            (Dimension::ROTATIONAL_DAMPING, "N*m*s/rad"),
            (Dimension::STIFFNESS, "N/m"),
            (Dimension::HUNT_CROSSLEY_DAMPING, "N*s/m^2"),
        ];
        if let Some((_, name)) = named.iter().find(|(d, _)| *d == self) {
            return (*name).to_string();
        }
        let mut parts = Vec::new();
        for (power, symbol) in [
            (self.mass, "kg"),
            (self.length, "m"),
            (self.time, "s"),
            (self.angle, "rad"),
        ] {
            match power {
                0 => {}
                1 => parts.push(symbol.to_string()),
                p => parts.push(format!("{symbol}^{p}")),
            }
        }
        parts.join("*")
    }

    /// What a quantity of this dimension is called, with its article and SI unit:
    /// `a mass (kg)`, `an angle (rad)`; `a quantity in kg*m^3` when it has no name.
    pub fn describe(self) -> String {
        let named = [
            (Dimension::NONE, "a pure number"),
            (Dimension::MASS, "a mass"),
            (Dimension::LENGTH, "a length"),
            (Dimension::TIME, "a time"),
            (Dimension::FREQUENCY, "a frequency"),
            (Dimension::ANGLE, "an angle"),
            (Dimension::SPEED, "a speed"),
            (Dimension::ACCELERATION, "an acceleration"),
            (Dimension::FORCE, "a force"),
            (Dimension::INERTIA, "a moment of inertia"),
            (Dimension::MOMENT, "a moment"),
            (Dimension::ROTATIONAL_STIFFNESS, "a rotational stiffness"),
            (Dimension::ROTATIONAL_DAMPING, "a rotational damping"),
            (Dimension::STIFFNESS, "a stiffness"),
            (Dimension::HUNT_CROSSLEY_DAMPING, "a contact damping"),
        ];
        match named.iter().find(|(d, _)| *d == self) {
            Some((Dimension::NONE, name)) => (*name).to_string(),
            Some((_, name)) => format!("{name} ({self})"),
            None => format!("a quantity in {self}"),
        }
    }

    /// `self · other^sign`, or `None` when a power leaves the range of `i8`.
    fn mul(self, other: Dimension, sign: i8) -> Option<Dimension> {
        let add = |a: i8, b: i8| a.checked_add(b.checked_mul(sign)?);
        Some(Dimension {
            mass: add(self.mass, other.mass)?,
            length: add(self.length, other.length)?,
            time: add(self.time, other.time)?,
            angle: add(self.angle, other.angle)?,
        })
    }
}

impl fmt::Display for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.si_unit())
    }
}

/// A unit's factor to SI: `10^pow10 · num / den · (π/180)^deg`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Factor {
    pow10: i32,
    num: u64,
    den: u64,
    deg: i32,
}

impl Factor {
    const ONE: Factor = Factor {
        pow10: 0,
        num: 1,
        den: 1,
        deg: 0,
    };

    fn times(self, other: Factor, power: i32) -> Option<Factor> {
        let (mut num, mut den) = (self.num, self.den);
        let (n, d) = if power >= 0 {
            (other.num, other.den)
        } else {
            (other.den, other.num)
        };
        for _ in 0..power.unsigned_abs() {
            num = num.checked_mul(n)?;
            den = den.checked_mul(d)?;
        }
        let g = gcd(num, den);
        Some(Factor {
            pow10: self.pow10 + other.pow10 * power,
            num: num / g,
            den: den / g,
            deg: self.deg + other.deg * power,
        })
    }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// Unit symbols the YAML accepts, with their dimension and factor to SI.
const UNITS: &[(&str, Dimension, Factor)] = &[
    ("m", Dimension::LENGTH, f(0, 1, 1)),
    ("cm", Dimension::LENGTH, f(-2, 1, 1)),
    ("mm", Dimension::LENGTH, f(-3, 1, 1)),
    ("km", Dimension::LENGTH, f(3, 1, 1)),
    ("kg", Dimension::MASS, f(0, 1, 1)),
    ("g", Dimension::MASS, f(-3, 1, 1)),
    ("t", Dimension::MASS, f(3, 1, 1)),
    ("s", Dimension::TIME, f(0, 1, 1)),
    ("ms", Dimension::TIME, f(-3, 1, 1)),
    ("min", Dimension::TIME, f(0, 60, 1)),
    ("h", Dimension::TIME, f(0, 3600, 1)),
    ("Hz", Dimension::FREQUENCY, f(0, 1, 1)),
    ("kHz", Dimension::FREQUENCY, f(3, 1, 1)),
    ("rad", Dimension::ANGLE, f(0, 1, 1)),
    (
        "deg",
        Dimension::ANGLE,
        Factor {
            pow10: 0,
            num: 1,
            den: 1,
            deg: 1,
        },
    ),
    ("N", Dimension::FORCE, f(0, 1, 1)),
    ("kN", Dimension::FORCE, f(3, 1, 1)),
    // One g, for pulses written in g: [`G`], 9.81 m/s² exactly.
    ("gn", Dimension::ACCELERATION, f(-2, 981, 1)),
];

const fn f(pow10: i32, num: u64, den: u64) -> Factor {
    Factor {
        pow10,
        num,
        den,
        deg: 0,
    }
}

/// Why a quantity could not be read.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum UnitError {
    /// The text does not start with a decimal number.
    #[error("`{text}` is not a number with a unit (write e.g. `10 cm` or a plain SI number)")]
    NotANumber {
        /// The offending text.
        text: String,
    },
    /// The number is NaN or infinite, or overflows `f64`.
    #[error("`{text}` is not a finite number")]
    NotFinite {
        /// The offending text.
        text: String,
    },
    /// A unit symbol is not known.
    #[error("unknown unit `{unit}` (known: {known})")]
    UnknownUnit {
        /// The unknown symbol.
        unit: String,
        /// The known symbols, comma separated.
        known: String,
    },
    /// The unit expression does not parse.
    #[error("malformed unit `{unit}`: {why}")]
    MalformedUnit {
        /// The unit expression.
        unit: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// The unit has the wrong dimension for the field.
    #[error("{}", wrong_dimension(text, *found, *expected))]
    WrongDimension {
        /// The offending text.
        text: String,
        /// The dimension of its unit.
        found: Dimension,
        /// The dimension the field needs.
        expected: Dimension,
    },
}

fn wrong_dimension(text: &str, found: Dimension, expected: Dimension) -> String {
    let expected = expected.describe();
    if found == Dimension::NONE {
        format!("`{text}` has no unit, expected {expected}")
    } else {
        format!("`{text}` is {}, expected {expected}", found.describe())
    }
}

/// Parse a unit expression such as `N*m/rad` or `kg*m^2` into its dimension and factor.
fn parse_unit(unit: &str) -> Result<(Dimension, Factor), UnitError> {
    let malformed = |why| UnitError::MalformedUnit {
        unit: unit.to_string(),
        why,
    };
    let mut dimension = Dimension::NONE;
    let mut factor = Factor::ONE;
    let mut sign = 1;
    let mut rest = unit;
    loop {
        let end = rest.find(['*', '/']).unwrap_or(rest.len());
        let (term, tail) = rest.split_at(end);
        let term = term.trim();
        if term.is_empty() {
            return Err(malformed("empty factor"));
        }
        let (symbol, power) = match term.split_once('^') {
            Some((symbol, power)) => (
                symbol.trim(),
                power
                    .trim()
                    .parse::<i8>()
                    .map_err(|_| malformed("a power must be a small integer"))?,
            ),
            None => (term, 1),
        };
        let Some((_, dim, fac)) = UNITS.iter().find(|(name, _, _)| *name == symbol) else {
            let known = UNITS.iter().map(|(n, _, _)| *n).collect::<Vec<_>>();
            return Err(UnitError::UnknownUnit {
                unit: symbol.to_string(),
                known: known.join(", "),
            });
        };
        let power = power
            .checked_mul(sign)
            .ok_or_else(|| malformed("a power must be a small integer"))?;
        for _ in 0..power.unsigned_abs() {
            dimension = dimension
                .mul(*dim, power.signum())
                .ok_or_else(|| malformed("a power must be a small integer"))?;
        }
        factor = factor
            .times(*fac, i32::from(power))
            .ok_or_else(|| malformed("unit factor overflows"))?;
        if tail.is_empty() {
            break;
        }
        // Everything after a `/` is in the denominator: `N*s/m*rad` reads as `N*s/(m*rad)`.
        if tail.starts_with('/') {
            sign = -1;
        }
        rest = &tail[1..];
    }
    Ok((dimension, factor))
}

/// Split `"9.51 cm"` into the decimal number's text and the unit text.
fn split_number(text: &str) -> Option<(&str, &str)> {
    let bytes = text.as_bytes();
    let mut i = 0;
    if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
        i += 1;
    }
    let digits_start = i;
    while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
        i += 1;
    }
    if i == digits_start || !text[digits_start..i].bytes().any(|b| b.is_ascii_digit()) {
        return None;
    }
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        let mut j = i + 1;
        if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
            j += 1;
        }
        let exp_start = j;
        while j < bytes.len() && bytes[j].is_ascii_digit() {
            j += 1;
        }
        if j > exp_start {
            i = j;
        }
    }
    Some((&text[..i], text[i..].trim()))
}

/// Read `number` (a decimal literal) times `10^shift` with a single rounding.
///
/// `Err(true)` when the text is not a decimal literal (`1.2.3`), `Err(false)` when its
/// exponent is out of any range (`1e99999999999`).
fn decimal_shifted(number: &str, shift: i32) -> Result<f64, bool> {
    let (mantissa, exponent) = match number.find(['e', 'E']) {
        Some(at) => (&number[..at], &number[at + 1..]),
        None => (number, "0"),
    };
    if mantissa.matches('.').count() > 1 {
        return Err(true);
    }
    let exponent = exponent.parse::<i32>().map_err(|_| false)?;
    format!("{mantissa}e{}", exponent.checked_add(shift).ok_or(false)?)
        .parse::<f64>()
        .map_err(|_| true)
}

/// Convert the text of a quantity to SI, checking that its unit has dimension `expected`.
///
/// A bare number is taken as SI whatever the dimension.
pub fn parse_quantity(text: &str, expected: Dimension) -> Result<f64, UnitError> {
    let text = text.trim();
    let (number, unit) = split_number(text).ok_or_else(|| UnitError::NotANumber {
        text: text.to_string(),
    })?;
    let (dimension, factor) = if unit.is_empty() {
        (expected, Factor::ONE)
    } else {
        parse_unit(unit)?
    };
    if dimension != expected {
        return Err(UnitError::WrongDimension {
            text: text.to_string(),
            found: dimension,
            expected,
        });
    }
    let not_finite = || UnitError::NotFinite {
        text: text.to_string(),
    };
    let mut value = decimal_shifted(number, factor.pow10).map_err(|malformed| {
        if malformed {
            UnitError::NotANumber {
                text: text.to_string(),
            }
        } else {
            not_finite()
        }
    })?;
    if factor.num != 1 {
        value *= factor.num as f64;
    }
    if factor.den != 1 {
        value /= factor.den as f64;
    }
    for _ in 0..factor.deg.max(0) {
        value = value.to_radians();
    }
    for _ in 0..(-factor.deg).max(0) {
        value = value.to_degrees();
    }
    if !value.is_finite() {
        return Err(not_finite());
    }
    Ok(value)
}

/// The dimension of a unit written in the model language (`m/s^2`, `deg`, `gn`).
pub fn unit_dimension(unit: &str) -> Result<Dimension, UnitError> {
    parse_unit(unit.trim()).map(|(dimension, _)| dimension)
}

/// Parse a quantity that must carry a unit (used by command-line flags, where a bare
/// number is ambiguous), returning its SI value.
pub fn parse_quantity_with_unit(text: &str, expected: Dimension) -> Result<f64, UnitError> {
    let trimmed = text.trim();
    match split_number(trimmed) {
        Some((_, "")) if expected != Dimension::NONE => Err(UnitError::WrongDimension {
            text: trimmed.to_string(),
            found: Dimension::NONE,
            expected,
        }),
        _ => parse_quantity(trimmed, expected),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str, dimension: Dimension, expected: f64) {
        let value = parse_quantity(text, dimension).unwrap();
        assert_eq!(
            value.to_bits(),
            expected.to_bits(),
            "{text}: {value} != {expected}"
        );
    }

    #[test]
    fn conversions_are_exact() {
        check("10 cm", Dimension::LENGTH, 0.1);
        check("10.00 cm", Dimension::LENGTH, 0.1);
        check("3.75 cm", Dimension::LENGTH, 0.0375);
        check("9.51 cm", Dimension::LENGTH, 0.0951);
        check("5.03 cm", Dimension::LENGTH, 0.0503);
        check("80mm", Dimension::LENGTH, 0.08);
        check("8 cm", Dimension::LENGTH, 0.08);
        check("20 km/h", Dimension::SPEED, 20.0 / 3.6);
        check("20 km/h", Dimension::SPEED, 50.0 / 9.0);
        check("10 km/h", Dimension::SPEED, 25.0 / 9.0);
        check("5.56m/s", Dimension::SPEED, 5.56);
        check("100 ms", Dimension::TIME, 0.1);
        check("0.1 ms", Dimension::TIME, 1e-4);
        check("10 kHz", Dimension::FREQUENCY, 1e4);
        check("20 deg", Dimension::ANGLE, 20f64.to_radians());
        check("-13 deg", Dimension::ANGLE, (-13f64).to_radians());
        check("8.14 kg", Dimension::MASS, 8.14);
        check("6.78e-3 kg*m^2", Dimension::INERTIA, 6.78e-3);
        check("100 N*m/rad", Dimension::ROTATIONAL_STIFFNESS, 100.0);
        check("2.5 N*m*s/rad", Dimension::ROTATIONAL_DAMPING, 2.5);
        check("5000 N*s/m^2", Dimension::HUNT_CROSSLEY_DAMPING, 5000.0);
        check("20 kN/m", Dimension::STIFFNESS, 20000.0);
        check("9.81 m/s^2", Dimension::ACCELERATION, 9.81);
        check("1 gn", Dimension::ACCELERATION, G);
        check("8.9 gn", Dimension::ACCELERATION, 87.309);
        check("1500 g", Dimension::MASS, 1.5);
        check("0.7", Dimension::LENGTH, 0.7);
        check("1e3", Dimension::TIME, 1000.0);
    }

    #[test]
    fn bad_quantities_are_errors() {
        let cases: &[(&str, Dimension, &str)] = &[
            ("ten cm", Dimension::LENGTH, "is not a number"),
            ("10 furlong", Dimension::LENGTH, "unknown unit `furlong`"),
            (
                "10 kg",
                Dimension::LENGTH,
                "`10 kg` is a mass (kg), expected a length (m)",
            ),
            (
                "100 N*m",
                Dimension::ROTATIONAL_STIFFNESS,
                "is a moment (N*m), expected a rotational stiffness (N*m/rad)",
            ),
            (
                "3 kg*m^3",
                Dimension::MASS,
                "is a quantity in kg*m^3, expected a mass (kg)",
            ),
            ("1.2.3 m", Dimension::LENGTH, "is not a number"),
            ("1 s/m^-128", Dimension::LENGTH, "small integer"),
            ("1 m^127*m", Dimension::LENGTH, "small integer"),
            ("1e999 m", Dimension::LENGTH, "not a finite number"),
            ("3 m^x", Dimension::LENGTH, "small integer"),
            ("3 m**2", Dimension::LENGTH, "empty factor"),
        ];
        for (text, dimension, message) in cases {
            let error = parse_quantity(text, *dimension).unwrap_err().to_string();
            assert!(error.contains(message), "{text}: {error}");
        }
    }

    #[test]
    fn flags_need_units() {
        let error = parse_quantity_with_unit("20", Dimension::SPEED).unwrap_err();
        assert_eq!(
            error.to_string(),
            "`20` has no unit, expected a speed (m/s)"
        );
        assert_eq!(
            parse_quantity_with_unit("8cm", Dimension::LENGTH).unwrap(),
            0.08
        );
        assert_eq!(
            parse_quantity_with_unit("1.2", Dimension::NONE).unwrap(),
            1.2
        );
    }
}
