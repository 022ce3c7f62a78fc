//! The errors of the signal functions and of corridors.

/// Why a signal function (CFC filter, resampling, ISO/TS 18571 rating) refuses its input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The text or number names no channel frequency class.
    #[error("unknown channel frequency class `{0}`: expected 60, 180, 600 or 1000")]
    UnknownClass(String),
    /// A sample rate, time step or parameter that must be positive is not.
    #[error("{what} is {value}: it must be a positive finite number")]
    NotPositive {
        /// The quantity, with its unit (`sample rate (Hz)`).
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// The sample rate is below the filter's lowest rate, 10 × CFC.
    #[error(
        "a sample rate of {rate_hz} Hz is too low for CFC {cfc}: it must be at least {min_hz} Hz (10 × CFC)"
    )]
    SampleRateTooLow {
        /// The sample rate given (Hz).
        rate_hz: f64,
        /// The channel frequency class.
        cfc: u32,
        /// The lowest sample rate accepted (Hz).
        min_hz: f64,
    },
    /// A curve has too few samples.
    #[error("{what} has {len} samples: it needs at least {min}")]
    TooShort {
        /// The curve and what needs the samples.
        what: &'static str,
        /// Its number of samples.
        len: usize,
        /// The fewest samples accepted.
        min: usize,
    },
    /// Two slices that pair sample by sample differ in length.
    #[error("{what} has {len} values where {expected} are expected")]
    LengthMismatch {
        /// The slice.
        what: &'static str,
        /// Its length.
        len: usize,
        /// The length of the slice it pairs with.
        expected: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what} is not finite at sample {index}")]
    NotFinite {
        /// The slice.
        what: &'static str,
        /// The index of the first value that is not finite.
        index: usize,
    },
    /// A time slice does not increase strictly.
    #[error("{what} does not increase strictly at sample {index}")]
    NotIncreasing {
        /// The time slice.
        what: &'static str,
        /// The first index whose time is not greater than the one before.
        index: usize,
    },
    /// Two curves have no time interval in common.
    #[error(
        "the curves do not overlap: one spans {a_start} s to {a_end} s, the other {b_start} s to {b_end} s"
    )]
    NoOverlap {
        /// First time of the first curve (s).
        a_start: f64,
        /// Last time of the first curve (s).
        a_end: f64,
        /// First time of the second curve (s).
        b_start: f64,
        /// Last time of the second curve (s).
        b_end: f64,
    },
    /// A grid time lies outside the curve that is resampled onto it.
    #[error("grid time {t} s is outside the curve's span {start} s to {end} s")]
    OutsideSpan {
        /// The grid time (s).
        t: f64,
        /// First time of the curve (s).
        start: f64,
        /// Last time of the curve (s).
        end: f64,
    },
    /// The reference of a rating is zero where a norm of it divides.
    #[error(
        "the reference {what} is zero everywhere it is compared, so the {what} rating is undefined"
    )]
    ZeroReference {
        /// The quantity whose norm is zero (`curve`, `slope`).
        what: &'static str,
    },
    /// An ISO/TS 18571 parameter is out of its range.
    #[error("rating parameter `{name}` = {value}: {reason}")]
    Parameter {
        /// The field of `Iso18571Params`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The range it must lie in.
        reason: &'static str,
    },
}

/// Why a characteristic average and corridor cannot be made of some curves; a curve is
/// named by its place in the list (from 0), which the caller turns into its file and column.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CorridorError {
    /// Fewer than two curves: a standard deviation needs two.
    #[error("a corridor needs at least 2 curves, {count} given")]
    TooFewCurves {
        /// The curves given.
        count: usize,
    },
    /// A curve is refused (too short, time not increasing, values not finite).
    #[error("curve {index}: {source}")]
    Curve {
        /// Its place in the list, from 0.
        index: usize,
        /// Why.
        #[source]
        source: SignalError,
    },
    /// The curves (or a curve and the corridor) share no interval of time.
    #[error(
        "the curves share no interval of time: the latest start {start} s is not before the earliest end {end} s"
    )]
    NoCommonInterval {
        /// The latest start (s).
        start: f64,
        /// The earliest end (s).
        end: f64,
    },
    /// A parameter is out of range.
    #[error("{what} is {value}: it must be {range}")]
    Parameter {
        /// The parameter, with its unit.
        what: &'static str,
        /// The value given.
        value: f64,
        /// The range it must lie in.
        range: &'static str,
    },
    /// The corridor's grid would have more samples than an output may.
    #[error(
        "the corridor's grid would have {samples:.0} samples, more than the limit of {limit:.0}"
    )]
    GridTooLarge {
        /// The samples it would have.
        samples: f64,
        /// The limit.
        limit: f64,
    },
    /// A curve is not in the unit of the first.
    #[error("it is in {unit}, the first curve in {first}")]
    Units {
        /// Its SI unit.
        unit: String,
        /// The first curve's SI unit.
        first: String,
    },
    /// The curve compared with the corridor is refused.
    #[error("the curve compared with the corridor: {source}")]
    Model {
        /// Why.
        #[source]
        source: SignalError,
    },
    /// The average cannot be resampled as asked.
    #[error("the characteristic average: {source}")]
    Average {
        /// Why.
        #[source]
        source: SignalError,
    },
    /// A curve is another's again, sample for sample: a test given twice, which would
    /// narrow the corridor to nothing.
    #[error(
        "curve {index} is curve {first} again (the same times and values): give each test once"
    )]
    Repeated {
        /// Its place in the list, from 0.
        index: usize,
        /// The place of the curve it repeats.
        first: usize,
    },
}
