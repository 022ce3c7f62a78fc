//! Errors of symbolic compilation and code emission.

/// An error raised while compiling an expression graph into a tape or into Rust source.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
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
    /// A model file or the output directory could not be read or written.
    #[error("i/o error: {0}")]
    Io(String),
    /// A model file is not a valid model.
    #[error("invalid model: {0}")]
    Spec(String),
}
