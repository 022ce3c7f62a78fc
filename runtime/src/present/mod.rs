//! What a person reads: result files, the paper's figures and findings, and the report.

pub mod figures;
pub mod files;
pub mod findings;
pub mod overlay;
pub mod report;
