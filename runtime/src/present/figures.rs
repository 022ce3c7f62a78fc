//! The seed paper's Figures 2–11 as SVG, and the plotting functions
//! that draw them (line plots of channels over time and spine posture snapshots).
//!
//! Figures are rendered in memory first; [`write_figures`] stages them in a temporary
//! folder inside the output folder and renames them into place only when all are written,
//! so a failed run leaves no partial set.

use crate::base::Staged;
use crate::base::plot::{FONT, legend, plottable, tick_label};
use crate::equations::roles::{ChannelRef, Missing, Role, Roles};
use crate::error::RunError;
use crate::scenario::{self, Change, Quantity};
use crate::simulate::Simulation;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use whiplash_spec::Model;

/// Why figures could not be made.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// A simulation failed.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The model cannot give what a figure needs.
    #[error("{0}")]
    Model(String),
    /// The model lacks what some figures need: one problem per figure, each saying which
    /// figure needs what.
    #[error("model `{model}` cannot give every figure: {}", .problems.join("; "))]
    Lacking {
        /// The model.
        model: String,
        /// What each figure lacks, in words.
        problems: Vec<String>,
    },
    /// Drawing failed.
    #[error("drawing {figure}: {message}")]
    Draw {
        /// The figure or plot being drawn.
        figure: String,
        /// What went wrong.
        message: String,
    },
}

/// One rendered figure.
#[derive(Clone, Debug)]
pub struct Figure {
    /// File name in the output folder (`fig05_oc_moment.svg`).
    pub file_name: &'static str,
    /// Title drawn on the figure.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// The SVG document.
    pub svg: String,
}

/// One curve of a line plot.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// Abscissae, in the plot's x unit.
    pub x: Vec<f64>,
    /// Ordinates, in the plot's y unit.
    pub y: Vec<f64>,
}

/// Where a plot's legend sits inside the plotting area.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegendCorner {
    /// Top right.
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
}

/// A line plot: curves over a shared x axis.
#[derive(Clone, Debug)]
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// The curves, drawn in order.
    pub series: Vec<Series>,
    /// Legend position.
    pub legend: LegendCorner,
    /// Size in pixels (width, height).
    pub size: (u32, u32),
}

/// A rendered line plot with the pixel geometry of its plotting area, so that a page can
/// place a time cursor on it.
#[derive(Clone, Debug)]
pub struct RenderedPlot {
    /// The SVG document.
    pub svg: String,
    /// Left and right pixel columns of the plotting area (px).
    pub x_pixels: (i32, i32),
    /// Top and bottom pixel rows of the plotting area (px).
    pub y_pixels: (i32, i32),
    /// The x values at the left and right edges of the plotting area, in the x unit.
    pub x_range: (f64, f64),
}

/// Colours of successive curves: distinguishable, and readable on white.
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn draw_error(figure: &str) -> impl Fn(&dyn std::fmt::Display) -> FigureError + '_ {
    move |e| FigureError::Draw {
        figure: figure.to_string(),
        message: e.to_string(),
    }
}

/// Padded range of some values, each [`plottable`]; never empty, its span finite.
pub(crate) fn padded_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .map(plottable)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= f64::EPSILON * hi.abs().max(1.0) {
        let half = if hi.abs() > 0.0 { 0.1 * hi.abs() } else { 1.0 };
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// Decimals enough to tell apart ticks about a tenth of `span` apart.
pub(crate) fn tick_decimals(span: f64) -> usize {
    let step = span.abs() / 10.0;
    if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).max(0.0) as usize
    } else {
        0
    }
}

fn legend_position(corner: LegendCorner) -> SeriesLabelPosition {
    match corner {
        LegendCorner::UpperRight => SeriesLabelPosition::UpperRight,
        LegendCorner::UpperLeft => SeriesLabelPosition::UpperLeft,
        LegendCorner::LowerRight => SeriesLabelPosition::LowerRight,
        LegendCorner::LowerLeft => SeriesLabelPosition::LowerLeft,
    }
}

/// Draw a line plot as SVG: title, axes with their labels, a grid, the curves and a
/// legend of the labelled curves.
pub fn line_plot(plot: &LinePlot) -> Result<RenderedPlot, FigureError> {
    let err = draw_error(&plot.title);
    let x_range = padded_range(plot.series.iter().flat_map(|s| s.x.iter().copied()), 0.0);
    let y_range = padded_range(plot.series.iter().flat_map(|s| s.y.iter().copied()), 0.06);
    let (x_decimals, y_decimals) = (
        tick_decimals(x_range.1 - x_range.0),
        tick_decimals(y_range.1 - y_range.0),
    );
    let mut svg = String::new();
    let pixels;
    {
        let root = SVGBackend::with_string(&mut svg, plot.size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&plot.title, (FONT, 20))
            .margin(12)
            .margin_right(24)
            .x_label_area_size(44)
            .y_label_area_size(72)
            .build_cartesian_2d(x_range.0..x_range.1, y_range.0..y_range.1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(&plot.x_label)
            .y_desc(&plot.y_label)
            .x_label_formatter(&|&v| tick_label(v, x_range, x_decimals))
            .y_label_formatter(&|&v| tick_label(v, y_range, y_decimals))
            .axis_desc_style((FONT, 15))
            .label_style((FONT, 13))
            .light_line_style(RGBColor(240, 240, 240))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(|e| err(&e))?;
        if y_range.0 < 0.0 && y_range.1 > 0.0 {
            chart
                .draw_series(LineSeries::new(
                    [(x_range.0, 0.0), (x_range.1, 0.0)],
                    RGBColor(120, 120, 120).stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
        let mut labelled = false;
        for (i, series) in plot.series.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            let drawn = chart
                .draw_series(LineSeries::new(
                    series
                        .x
                        .iter()
                        .map(|&x| plottable(x))
                        .zip(series.y.iter().map(|&y| plottable(y))),
                    colour.stroke_width(2),
                ))
                .map_err(|e| err(&e))?;
            if !series.label.is_empty() {
                labelled = true;
                drawn.label(&series.label).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3))
                });
            }
        }
        if labelled {
            legend(&mut chart, legend_position(plot.legend), 14).map_err(|e| err(&e))?;
        }
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        pixels = ((xs.start, xs.end), (ys.start, ys.end));
        root.present().map_err(|e| err(&e))?;
    }
    Ok(RenderedPlot {
        svg,
        x_pixels: pixels.0,
        y_pixels: pixels.1,
        x_range,
    })
}

/// The geometry of one posture: pivot positions and the head CG, vehicle frame (m).
#[derive(Clone, Debug, PartialEq)]
pub struct Posture {
    /// Time (s).
    pub t: f64,
    /// Pivot positions `P_0 … P_n` (m): `P_0` is the origin (the seat pivot) and `P_i` the top
    /// of link i (channels `top_<link>_x`, `top_<link>_y`), so `P_n` is the top of the last link.
    pub pivots: Vec<(f64, f64)>,
    /// The head CG (m), if the model has a head.
    pub head_cg: Option<(f64, f64)>,
}

/// The columns of a run's posture: the top of every link from the seat up (`top_<link>_x`,
/// `top_<link>_y`, m) and the head CG (`head_cg_x`, `head_cg_y`, m) if the model has a head.
pub struct PostureColumns<'a> {
    /// x and y of the top of each link, from the seat up.
    pub tops: Vec<(&'a [f64], &'a [f64])>,
    /// x and y of the head CG.
    pub head_cg: Option<(&'a [f64], &'a [f64])>,
}

impl<'a> PostureColumns<'a> {
    /// The posture columns of `sim`, a run of `model`.
    pub fn of(model: &Model, sim: &'a Simulation) -> Result<PostureColumns<'a>, FigureError> {
        let tops = model
            .links
            .iter()
            .map(|link| {
                let x = column(sim, &format!("top_{}_x", link.name))?;
                let y = column(sim, &format!("top_{}_y", link.name))?;
                Ok((x, y))
            })
            .collect::<Result<_, FigureError>>()?;
        let head_cg = match model.head() {
            Some(_) => Some((column(sim, "head_cg_x")?, column(sim, "head_cg_y")?)),
            None => None,
        };
        Ok(PostureColumns { tops, head_cg })
    }

    /// The posture at sample `k`, whose time is `t` (s).
    pub fn at(&self, k: usize, t: f64) -> Posture {
        let mut pivots = vec![(0.0, 0.0)];
        pivots.extend(self.tops.iter().map(|(x, y)| (x[k], y[k])));
        Posture {
            t,
            pivots,
            head_cg: self.head_cg.map(|(x, y)| (x[k], y[k])),
        }
    }
}

/// The head restraint's front plane `x = x_HR` (m) of a run: `x_HR = x_head_cg(0) − r_head −
/// backset`, or `None` when the model has no head restraint (or no head).
pub fn head_restraint_plane(model: &Model, sim: &Simulation) -> Option<f64> {
    let hr = model.head_restraint.as_ref()?;
    model.head()?;
    let x = *sim.column("head_cg_x")?.first()?;
    Some(x - hr.head_radius - hr.backset)
}

/// The postures at the samples nearest to `times` (s), from the position channels.
pub fn postures_at(
    model: &Model,
    sim: &Simulation,
    times: &[f64],
) -> Result<Vec<Posture>, FigureError> {
    let columns = PostureColumns::of(model, sim)?;
    if sim.t.is_empty() {
        return Err(FigureError::Model("the simulation has no samples".into()));
    }
    Ok(times
        .iter()
        .map(|&t| {
            let k = nearest_sample(&sim.t, t);
            columns.at(k, sim.t[k])
        })
        .collect())
}

/// Index of the sample nearest to `t` in the increasing times `ts` (non-empty).
fn nearest_sample(ts: &[f64], t: f64) -> usize {
    let upper = ts.partition_point(|&s| s < t).min(ts.len() - 1);
    if upper > 0 && (t - ts[upper - 1]) <= (ts[upper] - t) {
        upper - 1
    } else {
        upper
    }
}

/// Points on a circle of radius `r` about `centre` (closed polyline).
fn circle_points(centre: (f64, f64), r: f64) -> Vec<(f64, f64)> {
    (0..=72)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 72.0;
            (centre.0 + r * a.cos(), centre.1 + r * a.sin())
        })
        .collect()
}

/// Draw posture snapshots with equal axis scaling: each snapshot's pivot polyline
/// `P_0…P_n` with its pivots marked, the head outline (radius `head_radius` m about the
/// head CG), and the head restraint plane `x = x_hr` (m) as a vertical line.
pub fn posture_plot(
    title: &str,
    postures: &[Posture],
    head_radius: f64,
    x_hr: Option<f64>,
    size: (u32, u32),
) -> Result<String, FigureError> {
    let err = draw_error(title);
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    for p in postures {
        xs.extend(p.pivots.iter().map(|q| q.0));
        ys.extend(p.pivots.iter().map(|q| q.1));
        if let Some((x, y)) = p.head_cg {
            xs.extend([x - head_radius, x + head_radius]);
            ys.extend([y - head_radius, y + head_radius]);
        }
    }
    xs.extend(x_hr);
    let (x0, x1) = padded_range(xs.into_iter(), 0.05);
    let (y0, y1) = padded_range(ys.into_iter(), 0.05);

    fn build<'a, 'b>(
        root: &'a DrawingArea<SVGBackend<'b>, Shift>,
        title: &str,
    ) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(title, (FONT, 20))
            .margin(12)
            .margin_right(24)
            .x_label_area_size(44)
            .y_label_area_size(64);
        builder
    }
    // The plotting area's pixel size does not depend on the ranges: measure it on a
    // throwaway drawing, then widen one range so that a metre is as long in x as in y.
    let (pw, ph) = {
        let mut scratch = String::new();
        let root = SVGBackend::with_string(&mut scratch, size).into_drawing_area();
        let chart = build(&root, title)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .map_err(|e| err(&e))?;
        let (px, py) = chart.plotting_area().get_pixel_range();
        (f64::from(px.end - px.start), f64::from(py.end - py.start))
    };
    let scale = (pw / (x1 - x0)).min(ph / (y1 - y0));
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hx, hy) = (pw / scale / 2.0, ph / scale / 2.0);
    let (x0, x1, y0, y1) = (cx - hx, cx + hx, cy - hy, cy + hy);

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = build(&root, title)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("x, forward (m)")
            .y_desc("y, up (m)")
            .x_label_formatter(&|v| format!("{v:.*}", tick_decimals(x1 - x0)))
            .y_label_formatter(&|v| format!("{v:.*}", tick_decimals(y1 - y0)))
            .axis_desc_style((FONT, 15))
            .label_style((FONT, 13))
            .light_line_style(RGBColor(242, 242, 242))
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .map_err(|e| err(&e))?;
        if let Some(x) = x_hr {
            let grey = RGBColor(90, 90, 90);
            chart
                .draw_series(LineSeries::new([(x, y0), (x, y1)], grey.stroke_width(3)))
                .map_err(|e| err(&e))?
                .label(format!("head restraint plane x = {x:.3} m"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], grey.stroke_width(3))
                });
        }
        for (i, p) in postures.iter().enumerate() {
            let colour = COLOURS[i % COLOURS.len()];
            chart
                .draw_series(LineSeries::new(
                    p.pivots.iter().copied(),
                    colour.stroke_width(3),
                ))
                .map_err(|e| err(&e))?
                .label(format!("t = {:.0} ms", p.t * 1e3))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], colour.stroke_width(3))
                });
            chart
                .draw_series(p.pivots.iter().map(|&q| Circle::new(q, 3, colour.filled())))
                .map_err(|e| err(&e))?;
            if let Some(cg) = p.head_cg {
                chart
                    .draw_series(LineSeries::new(
                        circle_points(cg, head_radius),
                        colour.mix(0.8).stroke_width(1),
                    ))
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series([Circle::new(cg, 4, colour.stroke_width(2))])
                    .map_err(|e| err(&e))?;
            }
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight, 13).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// A channel's samples, or an error naming it.
fn column<'a>(sim: &'a Simulation, name: &str) -> Result<&'a [f64], FigureError> {
    sim.column(name)
        .ok_or_else(|| FigureError::Model(format!("the simulation has no channel `{name}`")))
}

/// The sample times in ms.
fn times_ms(sim: &Simulation) -> Vec<f64> {
    sim.t.iter().map(|t| t * 1e3).collect()
}

const SIZE: (u32, u32) = (860, 520);

/// One curve of a comparison: the model with some scenario changes.
struct Variant {
    /// Legend text; empty for no legend entry.
    label: String,
    /// The changes to the model's own scenario; none for the baseline.
    changes: Vec<Change>,
}

/// One line figure of the seed paper: a channel over time across variants of the model.
struct LineFigure {
    /// File name in the output folder.
    file_name: &'static str,
    /// `Figure N`, the start of the title and the name of the figure in messages.
    figure: &'static str,
    /// The rest of the title; `{pivot}` stands for the word of the channel's pivot.
    what: &'static str,
    /// The channel plotted.
    channel: ChannelRef,
    /// Vertical axis label, with unit; `{pivot}` as in `what`.
    y_label: &'static str,
    /// Factor from the channel's unit to the axis unit.
    scale: f64,
    /// The curves. A figure of the baseline alone names the scenario in its title.
    variants: Vec<Variant>,
    /// Legend position.
    legend: LegendCorner,
}

impl LineFigure {
    fn is_baseline_only(&self) -> bool {
        matches!(&self.variants[..], [v] if v.changes.is_empty())
    }
}

/// The baseline alone, unlabelled.
fn baseline() -> Vec<Variant> {
    vec![Variant {
        label: String::new(),
        changes: Vec::new(),
    }]
}

/// One variant per value, each labelled and changed by the functions given.
fn each(
    values: &[f64],
    label: impl Fn(f64) -> String,
    changes: impl Fn(f64) -> Vec<Change>,
) -> Vec<Variant> {
    values
        .iter()
        .map(|&v| Variant {
            label: label(v),
            changes: changes(v),
        })
        .collect()
}

fn head_restraint(on: bool) -> Change {
    Change::new(Quantity::HeadRestraint, f64::from(u8::from(on)))
}

fn with_and_without_head_restraint() -> Vec<Variant> {
    let variant = |label: &str, on: bool| Variant {
        label: label.to_string(),
        changes: vec![head_restraint(on)],
    };
    vec![
        variant("with head restraint", true),
        variant("without head restraint", false),
    ]
}

/// Δv at `kmh` (km/h).
fn delta_v_series(kmh: &[f64]) -> Vec<Variant> {
    each(
        kmh,
        |kmh| format!("Δv = {kmh:.0} km/h"),
        |kmh| vec![Change::new(Quantity::DeltaV, kmh / 3.6)],
    )
}

/// The awareness factor at `values`.
fn awareness_series(values: &[f64]) -> Vec<Variant> {
    each(
        values,
        |awareness| format!("awareness {awareness:.1}"),
        |awareness| vec![Change::new(Quantity::Awareness, awareness)],
    )
}

/// The backset at `cm` (cm), with the head restraint on.
fn backset_series(cm: &[f64]) -> Vec<Variant> {
    let changes = |cm: f64| {
        vec![
            Change::new(Quantity::Backset, cm / 100.0),
            head_restraint(true),
        ]
    };
    each(cm, |cm| format!("backset {cm:.0} cm"), changes)
}

const MOMENT_LABEL: &str = "{pivot} moment (N·m), + flexion";

/// Figures 3–11 of the seed paper.
fn line_figures() -> Vec<LineFigure> {
    use ChannelRef::{Head, Pivot};
    use Role::{HeadPivot, LowerNeckPivot, MidNeckPivot};
    vec![
        LineFigure {
            file_name: "fig03_ramping.svg",
            figure: "Figure 3",
            what: "ramping, head CG height in the T1 frame",
            channel: Head("head_cg_in_t1_y"),
            y_label: "head CG y in T1 frame (mm)",
            scale: 1e3,
            variants: baseline(),
            legend: LegendCorner::UpperRight,
        },
        LineFigure {
            file_name: "fig04_head_angular_acceleration.svg",
            figure: "Figure 4",
            what: "head angular acceleration",
            channel: Head("head_ang_acc"),
            y_label: "head angular acceleration (rad/s²)",
            scale: 1.0,
            variants: baseline(),
            legend: LegendCorner::UpperRight,
        },
        LineFigure {
            file_name: "fig05_oc_moment.svg",
            figure: "Figure 5",
            what: "neck moment at {pivot}",
            channel: Pivot("moment", HeadPivot),
            y_label: MOMENT_LABEL,
            scale: 1.0,
            variants: baseline(),
            legend: LegendCorner::UpperRight,
        },
        LineFigure {
            file_name: "fig06_c5_c6_shear.svg",
            figure: "Figure 6",
            what: "neck shear force at {pivot}",
            channel: Pivot("shear", MidNeckPivot),
            y_label: "{pivot} shear (N), + anterior",
            scale: 1.0,
            variants: baseline(),
            legend: LegendCorner::UpperRight,
        },
        LineFigure {
            file_name: "fig07_delta_v.svg",
            figure: "Figure 7",
            what: "effect of Δv on the {pivot} moment",
            channel: Pivot("moment", LowerNeckPivot),
            y_label: MOMENT_LABEL,
            scale: 1.0,
            variants: delta_v_series(&[10.0, 15.0, 20.0, 25.0, 30.0]),
            legend: LegendCorner::LowerRight,
        },
        LineFigure {
            file_name: "fig08_awareness.svg",
            figure: "Figure 8",
            what: "effect of awareness on the {pivot} moment",
            channel: Pivot("moment", LowerNeckPivot),
            y_label: MOMENT_LABEL,
            scale: 1.0,
            variants: awareness_series(&[1.0, 1.1, 1.2]),
            legend: LegendCorner::LowerRight,
        },
        LineFigure {
            file_name: "fig09_head_restraint_oc.svg",
            figure: "Figure 9",
            what: "effect of the head restraint on the {pivot} moment",
            channel: Pivot("moment", HeadPivot),
            y_label: MOMENT_LABEL,
            scale: 1.0,
            variants: with_and_without_head_restraint(),
            legend: LegendCorner::UpperRight,
        },
        LineFigure {
            file_name: "fig10_head_restraint_c7_t1.svg",
            figure: "Figure 10",
            what: "effect of the head restraint on the {pivot} moment",
            channel: Pivot("moment", LowerNeckPivot),
            y_label: MOMENT_LABEL,
            scale: 1.0,
            variants: with_and_without_head_restraint(),
            legend: LegendCorner::LowerLeft,
        },
        LineFigure {
            file_name: "fig11_backset.svg",
            figure: "Figure 11",
            what: "effect of backset on the {pivot} moment",
            channel: Pivot("moment", HeadPivot),
            y_label: MOMENT_LABEL,
            scale: 1.0,
            variants: backset_series(&[2.0, 4.0, 8.0, 12.0, 16.0]),
            legend: LegendCorner::UpperRight,
        },
    ]
}

/// What `model` lacks for each of `figures`: the first missing need of each figure, in
/// words.
fn lacking(model: &Model, roles: &Roles, figures: &[LineFigure]) -> Vec<String> {
    figures
        .iter()
        .filter_map(|f| {
            let name = format!("{} ({})", f.figure, f.file_name);
            if let Err(missing) = roles.channel(f.channel) {
                return Some(format!("{name} needs {missing}"));
            }
            f.variants
                .iter()
                .flat_map(|v| &v.changes)
                .find_map(|c| Quantity::parse(c.quantity.name(), model).err())
                .map(|e| format!("{name} varies {e}"))
        })
        .collect()
}

/// A line figure, its runs taken from `runs`.
fn line_figure(
    runs: &Runs,
    model: &Model,
    roles: &Roles,
    spec: &LineFigure,
    words: &str,
) -> Result<Figure, FigureError> {
    let missing = |e: Missing| FigureError::Model(format!("{} needs {e}", spec.figure));
    let channel = roles.channel(spec.channel).map_err(missing)?;
    let mut title = format!(
        "{}: {}",
        spec.figure,
        roles.fill(spec.what, spec.channel).map_err(missing)?
    );
    if spec.is_baseline_only() {
        title = format!("{title} ({words})");
    }
    let mut series = Vec::new();
    for variant in &spec.variants {
        let changed = scenario::changed(model, &variant.changes).map_err(RunError::from)?;
        let sim = runs.get(&changed)?;
        series.push(Series {
            label: variant.label.clone(),
            x: times_ms(sim),
            y: column(sim, &channel)?
                .iter()
                .map(|v| v * spec.scale)
                .collect(),
        });
    }
    let plot = LinePlot {
        title: title.clone(),
        x_label: "t (ms)".into(),
        y_label: roles.fill(spec.y_label, spec.channel).map_err(missing)?,
        series,
        legend: spec.legend,
        size: SIZE,
    };
    Ok(Figure {
        file_name: spec.file_name,
        svg: line_plot(&plot)?.svg,
        title,
        x_label: plot.x_label,
        y_label: plot.y_label,
    })
}

/// Times of the posture snapshots of Figure 2: every 25 ms over the first 150 ms (s).
pub const POSTURE_TIMES: [f64; 7] = [0.0, 0.025, 0.05, 0.075, 0.1, 0.125, 0.15];

/// The model's name and scenario in a few words, for figure titles.
fn scenario_words(model: &Model) -> String {
    let s = crate::criteria::scenario_summary(model);
    let mut words = Vec::new();
    if let Some(dv) = s.pulse.delta_v {
        words.push(format!("{:.0} km/h", dv * 3.6));
    }
    match (s.head_restraint, s.backset) {
        (true, Some(b)) => words.push(format!("backset {:.0} cm", b * 100.0)),
        _ => words.push("no head restraint".into()),
    }
    words.join(", ")
}

/// Figure 2: the spine and head posture every 25 ms over the first 150 ms.
fn posture_figure(runs: &Runs, model: &Model, words: &str) -> Result<Figure, FigureError> {
    let sim = runs.get(model)?;
    let postures = postures_at(model, sim, &POSTURE_TIMES)?;
    let head_radius = model
        .head_restraint
        .as_ref()
        .map_or(0.10, |h| h.head_radius);
    let x_hr = model
        .head_restraint
        .as_ref()
        .filter(|h| h.enabled)
        .and_then(|_| head_restraint_plane(model, sim));
    let title = format!("Figure 2: spine and head posture, 0-150 ms ({words})");
    Ok(Figure {
        file_name: "fig02_s_shape.svg",
        svg: posture_plot(&title, &postures, head_radius, x_hr, (860, 760))?,
        title,
        x_label: "x, forward (m)".into(),
        y_label: "y, up (m)".into(),
    })
}

/// The runs of a figure set: each scenario variant of the model once, with its simulation.
struct Runs<'a> {
    models: &'a [Model],
    simulations: &'a [Simulation],
}

impl Runs<'_> {
    fn get(&self, model: &Model) -> Result<&Simulation, FigureError> {
        self.models
            .iter()
            .position(|m| m == model)
            .and_then(|i| self.simulations.get(i))
            .ok_or_else(|| FigureError::Model(format!("no run of a variant of `{}`", model.name)))
    }
}

/// Figures 2–11 of the seed paper for a model, whose scenario is the baseline that each
/// figure varies: [`SeedFigures::plan`] says which variants of the model they need,
/// the caller simulates each (figures draw runs, they do not make them), and
/// [`SeedFigures::draw`] draws them.
///
/// The pivots are those of the roles [`Model::anatomy`] gives; the file names and the
/// channels below are those of the default model.
///
/// | file | figure |
/// |------|--------|
/// | `fig02_s_shape.svg` | spine posture every 25 ms over the first 150 ms |
/// | `fig03_ramping.svg` | head CG height in the T1 frame, `head_cg_in_t1_y` |
/// | `fig04_head_angular_acceleration.svg` | `head_ang_acc` |
/// | `fig05_oc_moment.svg` | `moment_oc` |
/// | `fig06_c5_c6_shear.svg` | `shear_c5_c6` |
/// | `fig07_delta_v.svg` | `moment_c7_t1` for Δv = 10, 15, 20, 25, 30 km/h |
/// | `fig08_awareness.svg` | `moment_c7_t1` for awareness 1.0, 1.1, 1.2 |
/// | `fig09_head_restraint_oc.svg` | `moment_oc` with and without the head restraint |
/// | `fig10_head_restraint_c7_t1.svg` | `moment_c7_t1` with and without the head restraint |
/// | `fig11_backset.svg` | `moment_oc` for backset 2, 4, 8, 12, 16 cm |
///
/// A model that lacks what some figure needs (a head, a pivot in a role, a head restraint,
/// a half-sine pulse) gives [`FigureError::Lacking`] from [`SeedFigures::plan`], before
/// anything is simulated.
#[derive(Clone, Debug)]
pub struct SeedFigures {
    model: Model,
    /// The distinct variants of the model the figures plot, the model itself first.
    models: Vec<Model>,
}

impl SeedFigures {
    /// The figures of `model`, or what it lacks for them.
    pub fn plan(model: &Model) -> Result<SeedFigures, FigureError> {
        let roles = Roles::of(model);
        let specs = line_figures();
        let problems = lacking(model, &roles, &specs);
        if !problems.is_empty() {
            return Err(FigureError::Lacking {
                model: model.name.clone(),
                problems,
            });
        }
        let mut models = vec![model.clone()];
        for variant in specs.iter().flat_map(|s| &s.variants) {
            let changed = scenario::changed(model, &variant.changes).map_err(RunError::from)?;
            if !models.contains(&changed) {
                models.push(changed);
            }
        }
        Ok(SeedFigures {
            model: model.clone(),
            models,
        })
    }

    /// The models to simulate, in the order [`SeedFigures::draw`] takes their runs.
    pub fn models(&self) -> &[Model] {
        &self.models
    }

    /// The figures, from one simulation of each of [`SeedFigures::models`], in order.
    pub fn draw(&self, simulations: &[Simulation]) -> Result<Vec<Figure>, FigureError> {
        if simulations.len() != self.models.len() {
            return Err(FigureError::Model(format!(
                "{} runs given for {} variants",
                simulations.len(),
                self.models.len()
            )));
        }
        let runs = Runs {
            models: &self.models,
            simulations,
        };
        let model = &self.model;
        let roles = Roles::of(model);
        let words = scenario_words(model);
        let mut figures = vec![posture_figure(&runs, model, &words)?];
        for spec in &line_figures() {
            figures.push(line_figure(&runs, model, &roles, spec, &words)?);
        }
        Ok(figures)
    }
}

/// Write `figures` into `dir` (created if missing), all renamed into place only when every
/// one is complete (see [`Staged`]). Returns the written paths.
pub fn write_figures(dir: &Path, figures: &[Figure]) -> std::io::Result<Vec<PathBuf>> {
    crate::base::create_folder(dir)?;
    let mut staged = Staged::new();
    for figure in figures {
        staged.write(&dir.join(figure.file_name), figure.svg.as_bytes())?;
    }
    staged.commit()
}
