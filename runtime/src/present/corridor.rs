//! A characteristic average and its corridor as `whiplash corridor` writes them:
//! `corridor.csv` (the average and the bounds, units in the headers) and `corridor.svg`
//! (every curve thin, the average, the corridor shaded, and a model curve when one is given).

use super::figures::{FigureError, padded_range, tick_decimals};
use crate::base::Staged;
use crate::base::format::{number, with_unit};
use crate::base::plot::{FONT, legend, plottable, tick_label};
use crate::signal::corridor::{Corridor, Method};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// `corridor.csv` of `corridor`, its values in `unit`.
///
/// Point-wise, one row per time: `time [s]`, `average`, `sd`, `lower`, `upper`. By arc
/// length the average has its own times: `average_time [s]`, `average`, `sd_time [s]`, `sd`
/// (one row per point of arc length), then the corridor's grid `time [s]`, `lower`, `upper`;
/// the shorter block's cells are empty below its end.
pub fn corridor_csv(corridor: &Corridor, unit: &str) -> String {
    let average = &corridor.average;
    let (header, columns): (Vec<String>, Vec<&[f64]>) = match corridor.method {
        Method::Pointwise => (
            vec![
                with_unit("time", "s"),
                with_unit("average", unit),
                with_unit("sd", unit),
                with_unit("lower", unit),
                with_unit("upper", unit),
            ],
            vec![
                &corridor.t,
                &average.value,
                &average.sd_value,
                &corridor.lower,
                &corridor.upper,
            ],
        ),
        Method::ArcLength { .. } => (
            vec![
                with_unit("average_time", "s"),
                with_unit("average", unit),
                with_unit("sd_time", "s"),
                with_unit("sd", unit),
                with_unit("time", "s"),
                with_unit("lower", unit),
                with_unit("upper", unit),
            ],
            vec![
                &average.t,
                &average.value,
                &average.sd_t,
                &average.sd_value,
                &corridor.t,
                &corridor.lower,
                &corridor.upper,
            ],
        ),
    };
    let rows = columns.iter().map(|c| c.len()).max().unwrap_or(0);
    let mut text = header.join(",") + "\n";
    for row in 0..rows {
        let cells: Vec<String> = columns
            .iter()
            .map(|c| c.get(row).map_or_else(String::new, |&v| number(v)))
            .collect();
        text.push_str(&cells.join(","));
        text.push('\n');
    }
    text
}

/// A curve drawn over a corridor: its label, times (s) and values (in the corridor's unit).
pub type Drawn<'a> = (&'a str, &'a [f64], &'a [f64]);

/// The corridor's chart (SVG): each of `curves` as a thin grey line, the corridor shaded,
/// the average, and `model` over them when given; `channel` and `unit` label the value axis.
pub fn corridor_svg(
    channel: &str,
    unit: &str,
    curves: &[Drawn<'_>],
    corridor: &Corridor,
    model: Option<Drawn<'_>>,
) -> Result<String, FigureError> {
    let title = format!(
        "{channel}: {} average of {} curves, ±{} SD",
        match corridor.method {
            Method::Pointwise => "point-wise",
            Method::ArcLength { .. } => "arc-length",
        },
        corridor.curves,
        corridor.k
    );
    overlay_svg(&title, channel, unit, curves, corridor, &[], model)
}

/// [`corridor_svg`] titled `title`, with `models` (the model's curve of each test, labelled
/// by the first's label) drawn thin in light red under the bold `model`.
pub fn overlay_svg(
    title: &str,
    channel: &str,
    unit: &str,
    curves: &[Drawn<'_>],
    corridor: &Corridor,
    models: &[Drawn<'_>],
    model: Option<Drawn<'_>>,
) -> Result<String, FigureError> {
    let err = |e: &dyn std::fmt::Display| FigureError::Draw {
        figure: "corridor.svg".into(),
        message: e.to_string(),
    };
    let ms = |t: &[f64]| t.iter().map(|t| t * 1e3).collect::<Vec<f64>>();
    let all_t = curves
        .iter()
        .flat_map(|c| c.1.iter())
        .chain(&corridor.t)
        .chain(model.iter().chain(models).flat_map(|m| m.1.iter()))
        .map(|t| t * 1e3);
    let all_v = curves
        .iter()
        .flat_map(|c| c.2.iter())
        .chain(&corridor.lower)
        .chain(&corridor.upper)
        .chain(model.iter().chain(models).flat_map(|m| m.2.iter()))
        .copied();
    let x_range = padded_range(all_t, 0.0);
    let y_range = padded_range(all_v, 0.06);
    let (x_decimals, y_decimals) = (
        tick_decimals(x_range.1 - x_range.0),
        tick_decimals(y_range.1 - y_range.0),
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (860, 520)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 20))
            .margin(12)
            .margin_right(24)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("t (ms)")
            .y_desc(format!("{channel} ({unit})"))
            .x_label_formatter(&|&v| tick_label(v, x_range, x_decimals))
            .y_label_formatter(&|&v| tick_label(v, y_range, y_decimals))
            .axis_desc_style((FONT, 15))
            .label_style((FONT, 13))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(|e| err(&e))?;
        let shade = RGBColor(31, 119, 180);
        let grid_ms = ms(&corridor.t);
        let outline: Vec<(f64, f64)> = grid_ms
            .iter()
            .zip(&corridor.upper)
            .chain(grid_ms.iter().zip(&corridor.lower).rev())
            .map(|(&x, &y)| (plottable(x), plottable(y)))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                outline,
                shade.mix(0.2).filled(),
            )))
            .map_err(|e| err(&e))?
            .label(format!("corridor (±{} SD)", corridor.k))
            .legend(move |(x, y)| {
                Rectangle::new([(x, y - 5), (x + 22, y + 5)], shade.mix(0.2).filled())
            });
        let grey = RGBColor(130, 130, 130);
        for (i, (_, t, v)) in curves.iter().enumerate() {
            let drawn = chart
                .draw_series(LineSeries::new(
                    ms(t)
                        .into_iter()
                        .map(plottable)
                        .zip(v.iter().map(|&y| plottable(y))),
                    grey.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            if i == 0 {
                drawn
                    .label(format!("curves ({})", curves.len()))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 22, y)], grey.stroke_width(1))
                    });
            }
        }
        let average = &corridor.average;
        chart
            .draw_series(LineSeries::new(
                ms(&average.t)
                    .into_iter()
                    .map(plottable)
                    .zip(average.value.iter().map(|&y| plottable(y))),
                shade.stroke_width(2),
            ))
            .map_err(|e| err(&e))?
            .label("average")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], shade.stroke_width(3))
            });
        let pale = RGBColor(240, 150, 150);
        for (i, (label, t, v)) in models.iter().enumerate() {
            let drawn = chart
                .draw_series(LineSeries::new(
                    ms(t)
                        .into_iter()
                        .map(plottable)
                        .zip(v.iter().map(|&y| plottable(y))),
                    pale.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
            if i == 0 {
                drawn.label(*label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], pale.stroke_width(1))
                });
            }
        }
        if let Some((label, t, v)) = model {
            let red = RGBColor(214, 39, 40);
            chart
                .draw_series(LineSeries::new(
                    ms(t)
                        .into_iter()
                        .map(plottable)
                        .zip(v.iter().map(|&y| plottable(y))),
                    red.stroke_width(if models.is_empty() { 2 } else { 3 }),
                ))
                .map_err(|e| err(&e))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], red.stroke_width(3))
                });
        }
        legend(&mut chart, SeriesLabelPosition::UpperRight, 14).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// Write `corridor.csv` and `corridor.svg` into `dir`, both or neither (`base::Staged`);
/// returns the files written.
pub fn write_corridor(dir: &Path, csv: &str, svg: &str) -> std::io::Result<Vec<PathBuf>> {
    crate::base::create_folder(dir)?;
    let mut staged = Staged::new();
    staged.write(&dir.join("corridor.csv"), csv.as_bytes())?;
    staged.write(&dir.join("corridor.svg"), svg.as_bytes())?;
    staged.commit()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signal::corridor::corridor;

    #[test]
    fn the_csv_has_its_columns_and_units_and_the_chart_its_curves() {
        let t: Vec<f64> = (0..=100).map(|i| i as f64 * 1e-3).collect();
        let a: Vec<f64> = t.iter().map(|x| x.sin()).collect();
        let b: Vec<f64> = t.iter().map(|x| 2.0 * x.sin()).collect();
        let curves = [(&t[..], &a[..]), (&t[..], &b[..])];
        let point = corridor(&curves, Method::Pointwise, 1.0, None).unwrap();
        let csv = corridor_csv(&point, "rad");
        let mut lines = csv.lines();
        assert_eq!(
            lines.next(),
            Some("time [s],average [rad],sd [rad],lower [rad],upper [rad]")
        );
        assert_eq!(csv.lines().count(), 1 + point.t.len());
        let arc = Method::ArcLength {
            points: 50,
            warp_points: 0,
        };
        let arc = corridor(&curves, arc, 1.0, None).unwrap();
        let csv = corridor_csv(&arc, "rad");
        assert!(csv.starts_with(
            "average_time [s],average [rad],sd_time [s],sd [rad],time [s],lower [rad],upper [rad]\n"
        ));
        // 50 points of arc length, then empty cells beside the longer grid
        assert_eq!(csv.lines().count(), 1 + arc.t.len().max(50));
        assert!(csv.lines().last().unwrap().starts_with(",,,,"));
        let drawn = [("a", &t[..], &a[..]), ("b", &t[..], &b[..])];
        let svg = corridor_svg("head_rot", "rad", &drawn, &arc, Some(("model", &t, &a))).unwrap();
        assert!(svg.contains("curves (2)") && svg.contains("corridor (±1 SD)"));
        assert!(svg.contains("average") && svg.contains("model"));
    }
}
