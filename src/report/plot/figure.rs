//! Figures of stacked panels: each panel a plotters chart (frame, grid,
//! tick labels, axis labels) with its curves drawn over it at sub-pixel
//! precision ([`super::curve`]) and its legend, when it has several
//! series, in a strip right of the plotting areas, so that a legend never
//! covers data. Panels either share one x axis (time: one range, tick
//! labels and axis label on the bottom panel only) or each have their own
//! (phase portraits).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axes::{MAX_TICKS, PlotError, TickFormat, bounds, padded};
use super::curve::{Frame, Overlay, legend_size};
use super::{Series, colour};

/// Width of every figure in pixels.
pub const WIDTH: u32 = 800;

/// A series longer than this is decimated before drawing: the plot is only
/// about 700 pixels wide, and a path of 1e5 points bloats the file.
pub const MAX_POINTS_PER_SERIES: usize = 4000;

/// How the panels of a figure relate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// One x axis for all panels (time).
    #[default]
    SharedX,
    /// Each panel with its own x axis.
    Separate,
}

/// One panel: a y axis (and, in a [`Layout::Separate`] figure, an x axis)
/// with its series.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Label of the x axis, with its unit (`t [s]`).
    pub x_label: String,
    /// Label of the y axis, with its unit (`x [m]`).
    pub y_label: String,
    /// The series; a legend names them when there are several.
    pub series: Vec<Series>,
}

/// A titled column of panels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Caption above the panels; empty for none.
    pub title: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Shared or separate x axes.
    pub layout: Layout,
}

/// A panel's data, ready to draw.
struct Prepared<'a> {
    panel: &'a Panel,
    series: Vec<Vec<(f64, f64)>>,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
    /// Index of the panel's first series among all the figure's series.
    first_colour: usize,
    legend: Vec<(String, RGBColor)>,
}

/// Draws `figure` and returns the complete SVG document.
pub fn figure(figure: &Figure) -> Result<String, PlotError> {
    if figure.panels.iter().all(|p| p.series.is_empty()) {
        return Err(PlotError::NoSeries);
    }
    let data: Vec<Vec<Vec<(f64, f64)>>> = figure
        .panels
        .iter()
        .map(|p| {
            p.series
                .iter()
                .map(|s| decimate(finite_points(&s.points)))
                .collect()
        })
        .collect();
    let all = bounds(data.iter().flatten().flatten()).ok_or(PlotError::NoFinitePoint)?;
    let shared_x = padded(all.0, all.1, 0.0)?;
    let mut prepared = Vec::with_capacity(data.len());
    let mut colours = 0;
    for (panel, series) in figure.panels.iter().zip(data) {
        let own = bounds(series.iter().flatten());
        let (x, y) = match (figure.layout, own) {
            (Layout::SharedX, Some(b)) => (shared_x.clone(), padded(b.2, b.3, 0.05)?),
            (Layout::SharedX, None) => (shared_x.clone(), -1.0..1.0),
            (Layout::Separate, Some(b)) => (padded(b.0, b.1, 0.05)?, padded(b.2, b.3, 0.05)?),
            (Layout::Separate, None) => (-1.0..1.0, -1.0..1.0),
        };
        let legend = if panel.series.len() > 1 {
            panel
                .series
                .iter()
                .enumerate()
                .map(|(i, s)| (s.name.clone(), colour(colours + i)))
                .collect()
        } else {
            Vec::new()
        };
        prepared.push(Prepared {
            panel,
            series,
            x,
            y,
            first_colour: colours,
            legend,
        });
        colours += panel.series.len();
    }
    let strip = prepared
        .iter()
        .filter(|p| !p.legend.is_empty())
        .map(|p| legend_size(p.legend.iter().map(|(name, _)| name.as_str())).0 + 20.0)
        .fold(0.0, f64::max)
        .ceil() as u32;
    let heights = panel_heights(figure.layout, prepared.len());
    let title_height = if figure.title.is_empty() { 10 } else { 40 };
    let height = title_height + heights.iter().sum::<u32>();
    let mut svg = String::new();
    let overlay = {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        let overlay = draw(&root, figure, &prepared, &heights, title_height, strip)
            .map_err(|e| PlotError::Drawing(e.to_string()))?;
        root.present()
            .map_err(|e| PlotError::Drawing(e.to_string()))?;
        overlay
    };
    Ok(overlay.finish(svg))
}

/// Height of each panel in pixels (the bottom one of a shared axis also
/// holds the x labels).
fn panel_heights(layout: Layout, count: usize) -> Vec<u32> {
    match layout {
        Layout::SharedX if count == 1 => vec![450],
        Layout::SharedX => (0..count)
            .map(|i| if i + 1 == count { 245 } else { 200 })
            .collect(),
        Layout::Separate => vec![330; count],
    }
}

fn draw(
    root: &DrawingArea<SVGBackend<'_>, Shift>,
    figure: &Figure,
    panels: &[Prepared<'_>],
    heights: &[u32],
    title_height: u32,
    strip: u32,
) -> Result<Overlay, Box<dyn std::error::Error>> {
    root.fill(&WHITE)?;
    if !figure.title.is_empty() {
        let style = ("sans-serif", 22).into_font().into_text_style(root).pos(
            plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ),
        );
        root.draw(&Text::new(
            figure.title.clone(),
            ((WIDTH / 2) as i32, 12),
            style,
        ))?;
    }
    let mut overlay = Overlay::default();
    let mut top = title_height;
    let count = panels.len();
    for (index, (p, &height)) in panels.iter().zip(heights).enumerate() {
        let area = root.clone().shrink((0, top), (WIDTH, height));
        top += height;
        let labelled_x = figure.layout == Layout::Separate || index + 1 == count;
        let x_ticks = TickFormat::for_range(&p.x);
        let y_ticks = TickFormat::for_range(&p.y);
        let mut chart = ChartBuilder::on(&area)
            .margin_left(15)
            .margin_right(15 + strip)
            .margin_top(8)
            .margin_bottom(4)
            .x_label_area_size(if labelled_x { 45 } else { 10 })
            .y_label_area_size(80)
            .build_cartesian_2d(p.x.clone(), p.y.clone())?;
        let y_label = |y: &f64| y_ticks.label(*y);
        let mut mesh = chart.configure_mesh();
        mesh.y_desc(p.panel.y_label.as_str())
            .x_labels(MAX_TICKS)
            .y_labels(if height < 300 { 6 } else { MAX_TICKS })
            .y_label_formatter(&y_label)
            .max_light_lines(0)
            .bold_line_style(BLACK.mix(0.12))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16));
        let no_label = |_: &f64| String::new();
        let label = |x: &f64| x_ticks.label(*x);
        if labelled_x {
            mesh.x_desc(p.panel.x_label.as_str())
                .x_label_formatter(&label);
        } else {
            mesh.x_label_formatter(&no_label);
        }
        mesh.draw()?;
        let frame = Frame::new(
            chart.plotting_area().get_pixel_range(),
            p.x.clone(),
            p.y.clone(),
            false,
        );
        let clip = overlay.area(&frame);
        for (i, (points, named)) in p.series.iter().zip(&p.panel.series).enumerate() {
            overlay.curve(
                &frame,
                &clip,
                &named.name,
                points,
                colour(p.first_colour + i),
            );
        }
        if !p.legend.is_empty() {
            overlay.legend(frame.right + 14.0, frame.top, &p.legend);
        }
    }
    Ok(overlay)
}

fn finite_points(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// Keeps, of each run of consecutive points, the first, the lowest, the
/// highest and the last, in their original order, so that the drawn
/// envelope is unchanged at screen resolution.
pub fn decimate(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    const KEPT_PER_CHUNK: usize = 4;
    if points.len() <= MAX_POINTS_PER_SERIES {
        return points;
    }
    let chunk_size = points
        .len()
        .div_ceil(MAX_POINTS_PER_SERIES / KEPT_PER_CHUNK);
    let mut kept = Vec::with_capacity(MAX_POINTS_PER_SERIES);
    for chunk in points.chunks(chunk_size) {
        let by_y = |a: &(usize, &(f64, f64)), b: &(usize, &(f64, f64))| a.1.1.total_cmp(&b.1.1);
        let lowest = chunk.iter().enumerate().min_by(by_y).map(|(i, _)| i);
        let highest = chunk.iter().enumerate().max_by(by_y).map(|(i, _)| i);
        let mut indices: Vec<usize> = [Some(0), lowest, highest, Some(chunk.len() - 1)]
            .into_iter()
            .flatten()
            .collect();
        indices.sort_unstable();
        indices.dedup();
        kept.extend(indices.into_iter().filter_map(|i| chunk.get(i).copied()));
    }
    kept
}
