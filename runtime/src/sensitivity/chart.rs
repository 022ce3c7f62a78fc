//! The bar chart of one output's indices: per parameter a first-order and a total bar, each
//! with its confidence interval as a whisker (plotters, no system fonts).

use super::sobol::Index;
use crate::base::plot::FONT;
use crate::base::plot::{plottable, tick_label};
use crate::sensitivity::SensitivityError;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const FIRST: RGBColor = RGBColor(31, 119, 180);
const TOTAL: RGBColor = RGBColor(255, 127, 14);

/// One index of a parameter and its interval.
type Pick = fn(&Index) -> (f64, (f64, f64));

/// The SVG of `output`'s indices over `parameters` (one [`Index`] each).
pub(super) fn bars(
    output: &str,
    parameters: &[String],
    indices: &[Index],
) -> Result<String, SensitivityError> {
    let err = |e: &dyn std::fmt::Display| SensitivityError::Draw {
        chart: super::chart_file(output),
        message: e.to_string(),
    };
    let values = indices
        .iter()
        .flat_map(|x| {
            [
                x.first_order_ci.0,
                x.first_order_ci.1,
                x.total_ci.0,
                x.total_ci.1,
            ]
        })
        .filter(|v| v.is_finite())
        .map(plottable);
    let (lo, hi) = values.fold((0.0f64, 1.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let y_range = (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo));
    let d = parameters.len() as f64;
    let width = (160 * parameters.len() as u32 + 160).max(480);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, 420)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("Sobol indices of {output}"), (FONT, 20))
            .margin(12)
            .margin_right(24)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..d, y_range.0..y_range.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc("index [1]")
            .y_label_formatter(&|&v| tick_label(v, y_range, 1))
            .axis_desc_style((FONT, 15))
            .label_style((FONT, 13))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, 0.0), (d, 0.0)],
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        let kinds: [(&str, RGBColor, f64, Pick); 2] = [
            ("first order", FIRST, 0.12, |x| {
                (x.first_order, x.first_order_ci)
            }),
            ("total", TOTAL, 0.52, |x| (x.total, x.total_ci)),
        ];
        for (label, colour, offset, value) in kinds {
            let bars = indices.iter().enumerate().map(|(i, x)| {
                let v = plottable(value(x).0);
                let left = i as f64 + offset;
                Rectangle::new([(left, 0.0), (left + 0.36, v)], colour.filled())
            });
            chart
                .draw_series(bars)
                .map_err(|e| err(&e))?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
                });
            let whiskers = indices.iter().enumerate().map(|(i, x)| {
                let (_, (low, high)) = value(x);
                let (low, high) = (plottable(low), plottable(high));
                let centre = i as f64 + offset + 0.18;
                PathElement::new(
                    vec![
                        (centre - 0.05, low),
                        (centre + 0.05, low),
                        (centre, low),
                        (centre, high),
                        (centre - 0.05, high),
                        (centre + 0.05, high),
                    ],
                    BLACK.stroke_width(1),
                )
            });
            chart.draw_series(whiskers).map_err(|e| err(&e))?;
        }
        crate::base::plot::legend(&mut chart, SeriesLabelPosition::UpperRight, 14)
            .map_err(|e| err(&e))?;
        let style = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
        for (i, parameter) in parameters.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(i as f64 + 0.5, y_range.0));
            root.draw(&Text::new(parameter.as_str(), (x, y + 8), style.clone()))
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Bars of the tornado charts: how many parameters, and the colours of a differentiable
/// increase, decrease and a non-differentiable derivative.
const TORNADO_BARS: usize = 12;
const INCREASE: RGBColor = RGBColor(214, 39, 40);
const DECREASE: RGBColor = RGBColor(31, 119, 180);
const UNDEFINED: RGBColor = RGBColor(170, 170, 170);

/// The tornado chart of one output: the normalised sensitivities (p/y)·dy/dp of its
/// [`TORNADO_BARS`] largest parameters as horizontal bars, largest on top: a positive one
/// (d ln|y| / d ln p > 0) means |y| grows with p; a bar whose output is not differentiable
/// there is grey.
pub(super) fn tornado(
    output: &super::local::Output,
    parameters: &[super::local::Parameter],
) -> Result<String, SensitivityError> {
    let file = super::local::tornado_file(&output.name);
    let err = |e: &dyn std::fmt::Display| SensitivityError::Draw {
        chart: file.clone(),
        message: e.to_string(),
    };
    let mut bars: Vec<(&str, f64, bool)> = parameters
        .iter()
        .zip(&output.derivatives)
        .filter(|(_, d)| d.normalised.is_finite())
        .map(|(p, d)| {
            (
                p.path.as_str(),
                plottable(d.normalised),
                d.not_differentiable.is_none(),
            )
        })
        .collect();
    bars.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    bars.truncate(TORNADO_BARS);
    let extent = bars.iter().fold(0.0f64, |m, b| m.max(b.1.abs())).max(1e-12) * 1.1;
    let rows = bars.len().max(1) as f64;
    // two empty rows below the bars hold the legend
    let height = 26 * (bars.len().max(1) as u32 + 2) + 110;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (760, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("Normalised sensitivities of {}", output.name),
                (FONT, 18),
            )
            .margin(12)
            .margin_right(24)
            .x_label_area_size(40)
            .y_label_area_size(250)
            .build_cartesian_2d(-extent..extent, -2.0..rows)
            .map_err(|e| err(&e))?;
        let labels: Vec<&str> = bars.iter().map(|b| b.0).collect();
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(0)
            .x_desc("(p / y) · dy/dp [1]")
            .x_label_formatter(&|&v| tick_label(v, (-extent, extent), 2))
            .axis_desc_style((FONT, 14))
            .label_style((FONT, 12))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, -2.0), (0.0, rows)],
                RGBColor(120, 120, 120).stroke_width(1),
            ))
            .map_err(|e| err(&e))?;
        let colour = |value: f64, differentiable: bool| match (differentiable, value >= 0.0) {
            (false, _) => UNDEFINED,
            (true, true) => INCREASE,
            (true, false) => DECREASE,
        };
        chart
            .draw_series(bars.iter().enumerate().map(|(i, &(_, v, ok))| {
                let top = rows - i as f64 - 0.15;
                Rectangle::new([(0.0, top), (v, top - 0.7)], colour(v, ok).filled())
            }))
            .map_err(|e| err(&e))?;
        for (label, colour) in [
            ("|y| grows with p", INCREASE),
            ("|y| shrinks with p", DECREASE),
            ("not differentiable", UNDEFINED),
        ] {
            chart
                .draw_series(std::iter::empty::<Rectangle<(f64, f64)>>())
                .map_err(|e| err(&e))?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
                });
        }
        crate::base::plot::legend(&mut chart, SeriesLabelPosition::LowerRight, 12)
            .map_err(|e| err(&e))?;
        let style =
            TextStyle::from((FONT, 12).into_font()).pos(Pos::new(HPos::Right, VPos::Center));
        for (i, label) in labels.iter().enumerate() {
            let (x, y) = chart.backend_coord(&(-extent, rows - i as f64 - 0.5));
            root.draw(&Text::new(*label, (x - 6, y), style.clone()))
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::super::local::{Derivative, Output, Parameter};
    use super::*;

    /// Tick labels of an SVG, in order.
    fn labels(svg: &str) -> Vec<&str> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| t.split_once('>').and_then(|(_, r)| r.split_once('<')))
            .map(|(text, _)| text.trim())
            .collect()
    }

    #[test]
    fn indices_and_sensitivities_near_the_largest_float_are_drawn() {
        // ±1e308 would make an axis span overflow and plotters' tick search never end
        let index = Index {
            first_order: 1e308,
            first_order_ci: (-1e308, 1e308),
            total: -1e308,
            total_ci: (-1e308, f64::MAX),
        };
        let svg = bars("nic_max", &["backset".to_string()], &[index]).unwrap();
        assert!(labels(&svg).contains(&"1.000e300"), "{:?}", labels(&svg));
        let derivative = |normalised: f64| Derivative {
            derivative: normalised,
            normalised,
            not_differentiable: None,
            note: None,
        };
        let parameter = |path: &str| Parameter {
            path: path.to_string(),
            value: 1.0,
            unit: "m".to_string(),
        };
        let output = Output {
            name: "nic_max".into(),
            unit: "m^2/s^2".into(),
            value: 1.0,
            t: 0.0,
            derivatives: vec![derivative(1e308), derivative(-1e308)],
        };
        let svg = tornado(&output, &[parameter("a"), parameter("b")]).unwrap();
        assert!(svg.contains("</svg>"));
        assert!(
            labels(&svg).iter().any(|l| l.ends_with("e300")),
            "{:?}",
            labels(&svg)
        );
    }
}
