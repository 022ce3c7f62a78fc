//! Numbers and units as the product writes them in tables and files.

/// A column header: the name, then its SI unit in brackets (`moment_oc [N*m]`), so that a
/// person sees the unit and pandas or polars read the table with default arguments.
pub fn with_unit(name: &str, unit: &str) -> String {
    format!("{name} [{unit}]")
}

/// A number as the table writes it: the shortest text that reads back to the same f64.
pub fn number(v: f64) -> String {
    // Debug is shortest round-trip and switches to exponents for very small or large values
    format!("{v:?}")
}
