//! The plots of `vib frf --nonlinear` and `vib backbone`: amplitude against
//! the forcing frequency per coordinate, stable orbits solid, unstable
//! dashed, folds (circles), period doubling (squares) and Neimark–Sacker
//! points (triangles) marked, the quasi-periodic band between two
//! Neimark–Sacker points shaded, with the linear response and the backbone
//! for comparison; and a backbone's frequency against amplitude. plotters
//! draws the frames; the curves, markers and the legend (in a strip right
//! of the data) are SVG elements written here at sub-pixel precision.

use std::fmt::Write as _;
use std::ops::Range;

use plotters::prelude::*;

use super::plot::PlotError;
use super::plot::axes::{MAX_TICKS, TickFormat, padded};
use super::plot::curve::{Frame, LEGEND_FONT, Overlay, coordinate, escape, hex, text_width};
use super::plot::{Figure, Layout, Panel, Series, colour, figure};
use crate::analysis::periodic::{Backbone, BifurcationKind, NonlinearResponse, OrbitStability};
use crate::model::Model;

const WIDTH: u32 = 900;
const PANEL_HEIGHT: u32 = 340;

/// One drawn line: its points, colour, dashed or not, width.
struct Line {
    points: Vec<(f64, f64)>,
    colour: RGBColor,
    dashed: bool,
    width: f64,
}

/// The marker of a special point of the branch.
#[derive(Clone, Copy, PartialEq)]
enum Marker {
    /// A fold: a circle.
    Fold,
    /// A period doubling: a square.
    PeriodDoubling,
    /// A Neimark–Sacker point: a triangle.
    NeimarkSacker,
}

impl Marker {
    fn colour(self) -> RGBColor {
        match self {
            Marker::Fold => FOLD,
            Marker::PeriodDoubling => PERIOD_DOUBLING,
            Marker::NeimarkSacker => NEIMARK_SACKER,
        }
    }

    fn class(self) -> &'static str {
        match self {
            Marker::Fold => "fold",
            Marker::PeriodDoubling => "period-doubling",
            Marker::NeimarkSacker => "neimark-sacker",
        }
    }

    /// The SVG element of the marker centred at (x, y), `r` its half size.
    fn svg(self, x: f64, y: f64, r: f64) -> String {
        let fill = hex(self.colour());
        let class = self.class();
        match self {
            Marker::Fold => format!(
                "<circle class=\"{class}\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{fill}\"/>",
                coordinate(x),
                coordinate(y),
                coordinate(r)
            ),
            Marker::PeriodDoubling => format!(
                "<rect class=\"{class}\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{fill}\"/>",
                coordinate(x - 0.9 * r),
                coordinate(y - 0.9 * r),
                coordinate(1.8 * r),
                coordinate(1.8 * r)
            ),
            Marker::NeimarkSacker => format!(
                "<path class=\"{class}\" d=\"M{},{} L{},{} L{},{} Z\" fill=\"{fill}\"/>",
                coordinate(x),
                coordinate(y - 1.2 * r),
                coordinate(x + 1.1 * r),
                coordinate(y + 0.8 * r),
                coordinate(x - 1.1 * r),
                coordinate(y + 0.8 * r)
            ),
        }
    }
}

/// How a legend entry's swatch is drawn.
#[derive(Clone, Copy, PartialEq)]
enum Swatch {
    /// A line, dashed or not.
    Line { dashed: bool },
    /// A marker.
    Marker(Marker),
    /// A shaded band.
    Band,
}

/// A legend entry: its name and how its swatch is drawn.
struct Entry {
    name: String,
    colour: RGBColor,
    swatch: Swatch,
}

impl Entry {
    fn line(name: &str, colour: RGBColor, dashed: bool) -> Self {
        Entry {
            name: name.into(),
            colour,
            swatch: Swatch::Line { dashed },
        }
    }
}

struct PanelData {
    y_label: String,
    lines: Vec<Line>,
    markers: Vec<(Marker, (f64, f64))>,
    /// Ranges of the x axis shaded over the panel's height.
    bands: Vec<(f64, f64)>,
    y: Range<f64>,
}

fn path(frame: &Frame, clip: &str, line: &Line) -> String {
    let (d, _) = frame.path_data(&line.points);
    if d.is_empty() {
        return String::new();
    }
    let dash = if line.dashed {
        " stroke-dasharray=\"7,5\""
    } else {
        ""
    };
    format!(
        "<path class=\"curve\" clip-path=\"url(#{clip})\" d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"{dash} stroke-linejoin=\"round\"/>\n",
        hex(line.colour),
        coordinate(line.width)
    )
}

fn legend(x: f64, y: f64, entries: &[Entry]) -> String {
    const PAD: f64 = 8.0;
    const ROW: f64 = 20.0;
    const SWATCH: f64 = 26.0;
    let longest = entries
        .iter()
        .map(|e| text_width(&e.name, LEGEND_FONT))
        .fold(0.0, f64::max);
    let (w, h) = (
        3.0 * PAD + SWATCH + longest,
        2.0 * PAD + ROW * entries.len() as f64,
    );
    let mut out = format!(
        "<g class=\"legend\"><rect class=\"legend-box\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#FFFFFF\" stroke=\"#000000\" stroke-opacity=\"0.4\"/>",
        coordinate(x),
        coordinate(y),
        coordinate(w),
        coordinate(h)
    );
    for (row, e) in entries.iter().enumerate() {
        let middle = y + PAD + (row as f64 + 0.5) * ROW;
        let m = coordinate(middle);
        match e.swatch {
            Swatch::Marker(marker) => {
                out.push_str(&marker.svg(x + PAD + SWATCH / 2.0, middle, 4.5));
            }
            Swatch::Band => {
                let _ = write!(
                    out,
                    "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"{BAND_OPACITY}\"/>",
                    coordinate(x + PAD),
                    coordinate(middle - 7.0),
                    coordinate(SWATCH),
                    coordinate(14.0),
                    hex(e.colour)
                );
            }
            Swatch::Line { dashed } => {
                let dash = if dashed {
                    " stroke-dasharray=\"7,5\""
                } else {
                    ""
                };
                let _ = write!(
                    out,
                    "<line x1=\"{}\" y1=\"{m}\" x2=\"{}\" y2=\"{m}\" stroke=\"{}\" stroke-width=\"2.5\"{dash}/>",
                    coordinate(x + PAD),
                    coordinate(x + PAD + SWATCH),
                    hex(e.colour)
                );
            }
        }
        let _ = write!(
            out,
            "<text x=\"{}\" y=\"{m}\" dy=\"0.35em\" font-family=\"sans-serif\" font-size=\"{}\" fill=\"#000000\">{}</text>",
            coordinate(x + 2.0 * PAD + SWATCH),
            coordinate(LEGEND_FONT),
            escape(&e.name)
        );
    }
    out.push_str("</g>\n");
    out
}

const GREY: RGBColor = RGBColor(127, 127, 127);
const FOLD: RGBColor = RGBColor(214, 39, 40);
const PERIOD_DOUBLING: RGBColor = RGBColor(148, 103, 189);
const NEIMARK_SACKER: RGBColor = RGBColor(255, 127, 14);
/// The quasi-periodic band's colour and opacity.
const BAND: RGBColor = RGBColor(255, 127, 14);
const BAND_OPACITY: &str = "0.15";

/// The plot of `vib frf --nonlinear`.
pub fn response_plot(response: &NonlinearResponse, model: &Model) -> Result<String, PlotError> {
    let name = response.parameter.as_str();
    let parameter = model.params.iter().find(|p| p.name == name);
    let (x_scale, x_unit) = parameter
        .map(|p| (p.unit_scale, p.unit.as_str()))
        .unwrap_or((1.0, ""));
    let (start, stop) = response.range;
    let x = padded(start.min(stop) / x_scale, start.max(stop) / x_scale, 0.0)?;
    let main = colour(0);
    let backbone_colour = colour(2);
    let mut panels = Vec::new();
    for (j, c) in model.coords.iter().enumerate() {
        let scale = c.unit_scale;
        let mut lines = Vec::new();
        let mut largest = 0.0f64;
        for branch in &response.branches {
            let mut run: Vec<(f64, f64)> = Vec::new();
            let mut stable = None;
            for p in &branch.points {
                let a = p.amplitude.get(&c.name).copied().unwrap_or(f64::NAN) / scale;
                largest = largest.max(a);
                let point = (p.omega / x_scale, a);
                let here = p.stability == OrbitStability::Stable;
                if stable.is_some_and(|s| s != here) {
                    // The run ends at this point, where the stability changes.
                    run.push(point);
                    lines.push(Line {
                        points: std::mem::take(&mut run),
                        colour: main,
                        dashed: stable == Some(false),
                        width: 2.5,
                    });
                }
                run.push(point);
                stable = Some(here);
            }
            if run.len() > 1 {
                lines.push(Line {
                    points: run,
                    colour: main,
                    dashed: stable == Some(false),
                    width: 2.5,
                });
            }
        }
        let linear: Vec<(f64, f64)> = response
            .linear
            .iter()
            .map(|(w, a)| (w / x_scale, a.get(j).copied().unwrap_or(f64::NAN) / scale))
            .collect();
        let linear_peak = linear.iter().map(|p| p.1).fold(0.0f64, f64::max);
        lines.insert(
            0,
            Line {
                points: linear,
                colour: GREY,
                dashed: false,
                width: 1.5,
            },
        );
        for b in &response.backbones {
            let points: Vec<(f64, f64)> = b
                .points
                .iter()
                .map(|p| {
                    (
                        p.omega / x_scale,
                        p.amplitudes.get(&c.name).copied().unwrap_or(f64::NAN) / scale,
                    )
                })
                .collect();
            lines.push(Line {
                points,
                colour: backbone_colour,
                dashed: false,
                width: 1.5,
            });
        }
        let at = |omega: f64, amplitude: &crate::analysis::Named<f64>| {
            (
                omega / x_scale,
                amplitude.get(&c.name).copied().unwrap_or(f64::NAN) / scale,
            )
        };
        let mut markers: Vec<(Marker, (f64, f64))> = response
            .folds
            .iter()
            .map(|f| (Marker::Fold, at(f.omega, &f.amplitude)))
            .collect();
        markers.extend(response.bifurcations.iter().map(|b| {
            let marker = match b.kind {
                BifurcationKind::PeriodDoubling => Marker::PeriodDoubling,
                BifurcationKind::NeimarkSacker => Marker::NeimarkSacker,
            };
            (marker, at(b.omega, &b.amplitude))
        }));
        let bands = response
            .quasi_periodic
            .iter()
            .map(|(a, b)| (a / x_scale, b / x_scale))
            .collect();
        // The linear peak may be far above the true response (or
        // unbounded): show it up to three times the nonlinear maximum.
        let top = largest.max(linear_peak.min(3.0 * largest));
        let top = if top > 0.0 && top.is_finite() {
            top
        } else {
            1.0
        };
        let unit = if c.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", c.unit)
        };
        panels.push(PanelData {
            y_label: format!("amplitude of {}{unit}", c.name),
            lines,
            markers,
            bands,
            y: 0.0..top * 1.08,
        });
    }
    let mut entries = vec![
        Entry::line("stable periodic response", main, false),
        Entry::line("unstable", main, true),
        Entry::line("linear response", GREY, false),
    ];
    if !response.backbones.is_empty() {
        entries.push(Entry::line(
            "backbone (free, undamped)",
            backbone_colour,
            false,
        ));
    }
    let has = |kind: BifurcationKind| response.bifurcations.iter().any(|b| b.kind == kind);
    for (present, name, marker) in [
        (!response.folds.is_empty(), "fold (jump)", Marker::Fold),
        (
            has(BifurcationKind::PeriodDoubling),
            "period doubling",
            Marker::PeriodDoubling,
        ),
        (
            has(BifurcationKind::NeimarkSacker),
            "Neimark–Sacker",
            Marker::NeimarkSacker,
        ),
    ] {
        if present {
            entries.push(Entry {
                name: name.into(),
                colour: marker.colour(),
                swatch: Swatch::Marker(marker),
            });
        }
    }
    if !response.quasi_periodic.is_empty() {
        entries.push(Entry {
            name: "quasi-periodic motion".into(),
            colour: BAND,
            swatch: Swatch::Band,
        });
    }
    let x_label = if x_unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} [{x_unit}]")
    };
    let title = match &model.title {
        Some(title) => format!("{title}: nonlinear frequency response"),
        None => "Nonlinear frequency response".to_string(),
    };
    draw(&title, &x_label, x, &panels, &entries)
}

fn draw(
    title: &str,
    x_label: &str,
    x: Range<f64>,
    panels: &[PanelData],
    entries: &[Entry],
) -> Result<String, PlotError> {
    if panels.is_empty() {
        return Err(PlotError::NoSeries);
    }
    // The legend's strip right of the data, as wide as its longest entry.
    let strip = entries
        .iter()
        .map(|e| text_width(&e.name, LEGEND_FONT))
        .fold(0.0, f64::max)
        .ceil() as u32
        + 70;
    let title_height = 40u32;
    let height = title_height + PANEL_HEIGHT * panels.len() as u32 + 20;
    let mut svg = String::new();
    let mut extra = String::new();
    let overlay = {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, height)).into_drawing_area();
        let result = (|| -> Result<Overlay, Box<dyn std::error::Error>> {
            root.fill(&WHITE)?;
            let style = ("sans-serif", 20).into_font().into_text_style(&root).pos(
                plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Top,
                ),
            );
            root.draw(&Text::new(
                title.to_string(),
                ((WIDTH / 2) as i32, 12),
                style,
            ))?;
            let mut overlay = Overlay::default();
            let mut top = title_height;
            for (index, p) in panels.iter().enumerate() {
                let last = index + 1 == panels.len();
                let h = PANEL_HEIGHT + if last { 20 } else { 0 };
                let area = root.clone().shrink((0, top), (WIDTH, h));
                top += PANEL_HEIGHT;
                let x_ticks = TickFormat::for_range(&x);
                let y_ticks = TickFormat::for_range(&p.y);
                let mut chart = ChartBuilder::on(&area)
                    .margin_left(15)
                    .margin_right(15 + strip)
                    .margin_top(8)
                    .margin_bottom(4)
                    .x_label_area_size(45)
                    .y_label_area_size(80)
                    .build_cartesian_2d(x.clone(), p.y.clone())?;
                let y_label = |y: &f64| y_ticks.label(*y);
                let x_label_of = |v: &f64| x_ticks.label(*v);
                chart
                    .configure_mesh()
                    .y_desc(p.y_label.as_str())
                    .x_desc(x_label)
                    .x_labels(MAX_TICKS)
                    .y_labels(MAX_TICKS)
                    .y_label_formatter(&y_label)
                    .x_label_formatter(&x_label_of)
                    .max_light_lines(0)
                    .bold_line_style(BLACK.mix(0.12))
                    .label_style(("sans-serif", 14))
                    .axis_desc_style(("sans-serif", 16))
                    .draw()?;
                let frame = Frame::new(
                    chart.plotting_area().get_pixel_range(),
                    x.clone(),
                    p.y.clone(),
                    false,
                );
                let clip = overlay.area(&frame);
                for &(a, b) in &p.bands {
                    let (Some((xa, _)), Some((xb, _))) =
                        (frame.map((a, p.y.start)), frame.map((b, p.y.start)))
                    else {
                        continue;
                    };
                    let (left, right) = (xa.min(xb).max(frame.left), xa.max(xb).min(frame.right));
                    if right > left {
                        let _ = writeln!(
                            extra,
                            "<rect class=\"quasi-periodic\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"{BAND_OPACITY}\"/>",
                            coordinate(left),
                            coordinate(frame.top),
                            coordinate(right - left),
                            coordinate(frame.bottom - frame.top),
                            hex(BAND)
                        );
                    }
                }
                for line in &p.lines {
                    extra.push_str(&path(&frame, &clip, line));
                }
                for &(marker, point) in &p.markers {
                    if let Some((px, py)) = frame.map(point) {
                        extra.push_str(&marker.svg(px, py, 5.0));
                        extra.push('\n');
                    }
                }
                if index == 0 && !entries.is_empty() {
                    extra.push_str(&legend(frame.right + 16.0, frame.top, entries));
                }
            }
            root.present()?;
            Ok(overlay)
        })();
        result.map_err(|e| PlotError::Drawing(e.to_string()))?
    };
    let mut svg = overlay.finish(svg);
    let at = svg.rfind("</svg>").unwrap_or(svg.len());
    svg.insert_str(at, &extra);
    Ok(svg)
}

/// The plot of `vib backbone`: ω/ω_n against the leading coordinate's
/// amplitude in its declared unit.
pub fn backbone_plot(backbone: &Backbone, model: &Model) -> Result<String, PlotError> {
    let lead = model.coords.get(backbone.lead);
    let (scale, unit, name) = lead
        .map(|c| (c.unit_scale, c.unit.as_str(), c.name.as_str()))
        .unwrap_or((1.0, "", "q"));
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" [{unit}]")
    };
    figure(&Figure {
        title: match &model.title {
            Some(t) => format!("{t}: backbone of mode {}", backbone.mode),
            None => format!("Backbone of mode {}", backbone.mode),
        },
        panels: vec![Panel {
            x_label: format!("amplitude of {name}{unit}"),
            y_label: "ω/ω_n".to_string(),
            series: vec![Series {
                name: format!("mode {}", backbone.mode),
                points: backbone
                    .points
                    .iter()
                    .map(|p| (p.amplitude / scale, p.ratio))
                    .collect(),
            }],
        }],
        layout: Layout::SharedX,
    })
}
