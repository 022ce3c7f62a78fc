//! Errors of symbolic compilation and code emission.

/// An error raised while compiling an expression graph into a tape or into Rust source.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// A variable is needed to compute an output but was not listed among the inputs.
    #[error("variable `{name}` is reachable but not an input of the tape")]
    UnboundVariable {
        /// Name of the variable.
        name: String,
    },
    /// An id given as an input is not a variable node.
    #[error("input {position} of the tape is not a variable")]
    NotAVariable {
        /// Position of the offending id in the input list.
        position: usize,
    },
    /// The same variable was listed twice among the inputs.
    #[error("variable `{name}` is listed more than once among the inputs of the tape")]
    DuplicateInput {
        /// Name of the variable.
        name: String,
    },
    /// Emitted tokens are not a valid Rust file.
    #[error("generated code does not parse: {0}")]
    Syntax(String),
    /// The models folder could not be listed, or a generated file could not be written.
    #[error("cannot {action} {}", path.display())]
    Io {
        /// What was being done: `list`, `write`.
        action: &'static str,
        /// The folder or file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A model file is not a valid model (the cause names the file, line and field).
    #[error("invalid model")]
    Spec(#[from] whiplash_spec::SpecError),
}
