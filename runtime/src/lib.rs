//! Whiplash: simulate the neck of a car occupant in a rear-end collision.
//!
//! The models of `model-spec/models` are compiled in: their equations of motion, analytic
//! Jacobians and output channels are generated at build time by `whiplash-codegen`.

pub mod criteria;
pub mod dynamics;
pub mod error;
pub mod figures;
pub mod interpreted;
pub mod output;
pub mod registry;
pub mod report;
pub mod simulate;
pub mod solver;
pub mod sweep;
pub mod validate;
