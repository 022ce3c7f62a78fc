//! Whiplash: simulate the neck of a car occupant in a rear-end collision.
//!
//! The models of `model-spec/models` are compiled in: their equations of motion, analytic
//! Jacobians and output channels are generated at build time by `whiplash-codegen`.
//!
//! The modules follow a run through the pipeline: [`equations`] (compiled or interpreted,
//! behind the `Dynamics` trait), [`solve`] (integration), [`simulate`] (one run sampled on
//! its grid), [`criteria`] (injury criteria and the summary), [`study`] (parameter studies),
//! [`sensitivity`] (Sobol indices over a study), [`fit`] (calibration against measured
//! curves), [`present`] (files, figures, findings and the report), and last [`command`]: each
//! command as one function from a typed request to a typed outcome, which the command line
//! and the Python package both call; above it [`serve`], the local web server of `whiplash
//! serve`, whose page and JSON API answer through the same functions.

pub mod base;
pub mod biofidelity;
pub mod command;
pub mod compare;
pub mod criteria;
pub mod equations;
pub mod error;
pub mod fit;
pub mod measured;
pub mod present;
pub mod request;
pub mod scenario;
pub mod sensitivity;
pub mod serve;
pub mod signal;
pub mod simulate;
pub mod solve;
pub mod study;
