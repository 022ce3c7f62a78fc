//! Whiplash: simulate the neck of a car occupant in a rear-end collision.
//!
//! The models of `model-spec/models` are compiled in: their equations of motion, analytic
//! Jacobians and output channels are generated at build time by `whiplash-codegen`.
//!
//! The modules follow a run through the pipeline, each importing only those before it
//! (ARCHITECTURE.md gives the order, `tests/tests/architecture.rs` checks it): [`base`] (what
//! every stage shares: staged result files, number formats, chart pieces), [`error`] (the
//! errors of running a simulation), [`equations`] (compiled or interpreted, behind the
//! `Dynamics` trait), [`solve`] (integration), [`signal`] (sampled curves as a laboratory
//! treats them: CFC filters, corridors, ISO/TS 18571 ratings), [`scenario`] (the one way a
//! scenario changes a model), [`simulate`] (one run sampled on its grid), [`criteria`]
//! (injury criteria and the summary), [`measured`] (measured curves, ISO-MME tests and
//! datasets), [`compare`] (a run rated against measured curves), [`study`] (parameter studies
//! and the seed paper's findings), [`sensitivity`] (exact local sensitivities and Sobol
//! indices), [`fit`] (calibration against measured curves), [`biofidelity`] (a model against
//! a dataset of volunteers), [`present`] (files, figures and the report), [`request`] (a run
//! as a user asks for it), [`command`] (each command as one function from a typed request to
//! a typed outcome, which the command line and the Python package both call), and last
//! [`serve`], the local web server of `whiplash serve`, whose page and JSON API answer
//! through the same functions.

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
