//! A model's equations behind the [`Dynamics`] trait: compiled in at build time or
//! interpreted from any YAML.

pub mod cholesky;
pub mod compiled;
pub mod dynamics;
#[cfg(test)]
mod first_order;
pub mod interpreted;
pub mod lanes;
pub mod prepare;
pub mod registry;
pub mod roles;
pub mod trig;

pub use dynamics::{BaseInput, ChannelInfo, Dynamics, Layout};
pub use prepare::{Prepared, compiled_model};
