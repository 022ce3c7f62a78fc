//! What every stage shares and none owns: result files written all or none, numbers and
//! units as tables write them, and plotting primitives.
//!
//! It sits below every other module of the crate and imports none of them.

pub mod choice;
pub mod files;
pub mod format;
pub mod plot;

pub use choice::Choice;
pub use files::{Staged, create_folder};
pub use format::{number, with_unit};
