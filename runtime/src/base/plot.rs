//! Plotting primitives every chart shares (plotters).

use plotters::prelude::*;

/// The font family of every chart: a generic name, so no system font is required.
pub const FONT: &str = "sans-serif";

/// The legend of every chart: at `position`, in the figures' font at `size` px, on a
/// translucent white box with a grey border.
pub fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    size: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font((FONT, size))
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(160, 160, 160))
        .draw()
}

/// The largest magnitude a plot draws: a value beyond it is drawn at it, so that an axis's
/// span, its ticks and the pixel mapping stay finite (values near 1e308 overflow them, and
/// plotters' tick search then never ends).
pub const PLOT_LIMIT: f64 = 1e300;

/// `value` clamped into ±[`PLOT_LIMIT`] (NaN stays NaN), as a plot draws it.
pub fn plottable(value: f64) -> f64 {
    value.clamp(-PLOT_LIMIT, PLOT_LIMIT)
}

/// Tick values from this magnitude on are written in scientific notation, not in as many
/// digits.
pub const SCIENTIFIC_TICKS: f64 = 1e12;

/// A tick label of an axis over `range`, with `decimals` decimals, or in scientific notation
/// when the axis reaches [`SCIENTIFIC_TICKS`].
pub fn tick_label(value: f64, range: (f64, f64), decimals: usize) -> String {
    if range.0.abs().max(range.1.abs()) >= SCIENTIFIC_TICKS {
        format!("{value:.3e}")
    } else {
        format!("{value:.decimals$}")
    }
}
