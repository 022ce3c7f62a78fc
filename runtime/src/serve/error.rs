//! The server's errors: what stops it from starting.

use crate::command::CommandError;

/// Why `whiplash serve` could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The address could not be bound (in use, not this machine's, not permitted).
    #[error("cannot listen on {address}: {message}")]
    Bind {
        /// The host and port asked for.
        address: String,
        /// Why not, as the system says.
        message: String,
    },
    /// A data directory (`--data`) cannot be used.
    #[error("--data {}", dir.display())]
    Data {
        /// The directory as given.
        dir: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The model the server runs is unknown or invalid.
    #[error(transparent)]
    Model(#[from] CommandError),
}
