//! The scenario: how long to simulate, how often to sample, the occupant's awareness and a
//! T1 motion that drives the neck; an output grid of more than
//! [`limits::MAX_OUTPUT_INTERVALS`] intervals is refused.

use super::{Checker, DEFAULT_DURATION, DEFAULT_SAMPLE_RATE, Sign};
use crate::limits;
use crate::model;
use crate::raw::{self, Quantity};
use crate::units::Dimension;

impl Checker<'_> {
    pub(super) fn scenario(&mut self, scenario: Option<&raw::Scenario>) -> Option<model::Scenario> {
        let field =
            |f: fn(&raw::Scenario) -> &Option<Quantity>| scenario.and_then(|s| f(s).as_ref());
        let t1_motion = match scenario.and_then(|s| s.t1_motion.as_ref()) {
            Some(raw) => Some(self.t1_motion(raw)?),
            None => None,
        };
        // A run driven by a T1 motion ends with it, unless told otherwise.
        let default_duration = t1_motion.as_ref().map_or(DEFAULT_DURATION, |m| m.end());
        let duration = self.signed_optional(
            "scenario.duration",
            field(|s| &s.duration),
            Dimension::TIME,
            default_duration,
            Sign::Positive,
            "duration",
        );
        if let (Some(motion), Some(duration)) = (&t1_motion, duration)
            && duration > motion.end()
        {
            self.error(
                "scenario.duration",
                format!(
                    "the run of {duration} s is longer than the T1 motion {}, which ends at \
                     {} s",
                    motion.source,
                    motion.end()
                ),
            );
            return None;
        }
        let sample_rate = self.signed_optional(
            "scenario.sample_rate",
            field(|s| &s.sample_rate),
            Dimension::FREQUENCY,
            DEFAULT_SAMPLE_RATE,
            Sign::Positive,
            "sample rate",
        );
        let awareness = self.signed_optional(
            "scenario.awareness",
            field(|s| &s.awareness),
            Dimension::NONE,
            1.0,
            Sign::Positive,
            "awareness",
        );
        let (duration, sample_rate) = (duration?, sample_rate?);
        if let Err(message) = limits::check_output_grid(duration, sample_rate) {
            // Named by the field further above its default: the one most likely mistyped.
            let path = if sample_rate / DEFAULT_SAMPLE_RATE >= duration / DEFAULT_DURATION {
                "scenario.sample_rate"
            } else {
                "scenario.duration"
            };
            self.error(path, message);
            return None;
        }
        Some(model::Scenario {
            duration,
            sample_rate,
            awareness: awareness?,
            t1_motion,
            // set from `scenario.muscles` by the caller, which knows the muscles
            muscles_active: true,
        })
    }
}
