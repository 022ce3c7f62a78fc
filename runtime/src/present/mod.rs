//! What a person reads, drawn from what it is given: result files, the paper's figures and the
//! report.

pub mod figures;
pub mod files;
pub mod overlay;
pub mod report;
