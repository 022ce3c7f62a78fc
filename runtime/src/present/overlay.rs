//! The overlay of a model channel on its measured reference, with the ISO/TS 18571 inner and
//! outer corridors, as `whiplash compare` draws it.

use super::figures::{FigureError, LegendCorner, LinePlot, Series, line_plot};
use crate::compare::ChannelComparison;

/// The overlay plot of `channel` (SVG): the measured curve, the model's, and the corridors.
pub fn overlay_svg(channel: &str, compared: &ChannelComparison) -> Result<String, FigureError> {
    let ms: Vec<f64> = compared.t.iter().map(|t| t * 1e3).collect();
    let series = |label: &str, y: &[f64]| Series {
        label: label.to_string(),
        x: ms.clone(),
        y: y.to_vec(),
    };
    let rating = &compared.rating;
    // Each corridor as one closed outline (upper bound forward, lower bound back), so both
    // of its bounds have its colour.
    let outline = |label: &str, band: &crate::signal::Band| Series {
        label: label.to_string(),
        x: ms.iter().chain(ms.iter().rev()).copied().collect(),
        y: band
            .upper
            .iter()
            .chain(band.lower.iter().rev())
            .copied()
            .collect(),
    };
    let plot = LinePlot {
        title: format!(
            "{channel}: ISO/TS 18571 rating {:.3} ({})",
            compared.overall, compared.grade
        ),
        x_label: "t (ms)".into(),
        y_label: format!("{channel} ({})", compared.unit),
        series: vec![
            outline("outer corridor", &rating.outer),
            outline("inner corridor", &rating.inner),
            series("measured", &compared.measured),
            series("model", &compared.model),
        ],
        legend: LegendCorner::UpperRight,
        size: (860, 520),
    };
    Ok(line_plot(&plot)?.svg)
}

#[cfg(test)]
mod tests {
    use super::super::figures::{LegendCorner, LinePlot, Series, line_plot};

    #[test]
    fn curves_near_the_largest_float_are_drawn_clamped() {
        // a reference of 1e308 and corridors beyond: the axis span would overflow and
        // plotters' tick search would never end
        let series = |label: &str, y: Vec<f64>| Series {
            label: label.into(),
            x: vec![0.0, 1.0, 2.0],
            y,
        };
        let plot = LinePlot {
            title: "huge".into(),
            x_label: "t (ms)".into(),
            y_label: "y".into(),
            series: vec![
                series("measured", vec![0.0, 1e308, 0.0]),
                series("outer corridor", vec![-5e307, 1.5e308, f64::INFINITY]),
                series("model", vec![0.0, 1.0, -f64::MAX]),
            ],
            legend: LegendCorner::UpperRight,
            size: (400, 300),
        };
        let rendered = line_plot(&plot).unwrap();
        assert!(
            rendered.svg.contains("1.000e300"),
            "scientific ticks up to the limit"
        );
        assert!(!rendered.svg.contains("inf") && !rendered.svg.contains("NaN"));
        assert_eq!(rendered.x_range, (0.0, 2.0));
    }
}
