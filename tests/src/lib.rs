//! Integration and snapshot tests of whiplash live in `tests/`.
