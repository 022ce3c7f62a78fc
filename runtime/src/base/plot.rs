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
