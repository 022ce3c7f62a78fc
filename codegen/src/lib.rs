//! Symbolic equations of motion for whiplash models and their Rust emission.

pub mod emit;
pub mod error;
pub mod expr;
pub mod tape;
