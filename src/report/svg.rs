//! SVG line plots (`--plot FILE.svg`): series of (x, y) points drawn with
//! plotters' SVG backend into a String; the caller writes the file.

use plotters::prelude::*;

/// Width and height of the plot in pixels.
const SIZE: (u32, u32) = (800, 500);

/// A series longer than this is decimated before drawing: the plot is only
/// about 700 pixels wide, and a polyline of 1e5 points bloats the file.
const MAX_POINTS_PER_SERIES: usize = 4000;

/// Series colours, in order (Tableau 10: distinct, colour-blind friendlier).
const COLOURS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// A line plot of one or more series against a common x axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinePlot {
    /// Caption above the plot; empty for none.
    pub title: String,
    /// Label of the x axis, with its unit (`t [s]`).
    pub x_label: String,
    /// Label of the y axis, with its unit (`x [m]`).
    pub y_label: String,
    /// The series, drawn in order; a legend is shown when there are several.
    pub series: Vec<Series>,
}

/// One named line of a plot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Name shown in the legend.
    pub name: String,
    /// Points (x, y) joined in order; non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
}

/// Why a plot could not be drawn.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PlotError {
    /// The plot has no series.
    #[error("nothing to plot: no series")]
    NoSeries,
    /// No series has a finite point.
    #[error("nothing to plot: no series has a finite point")]
    NoFinitePoint,
    /// The values span more than a 64-bit float can hold.
    #[error("the values are too large to plot")]
    RangeTooLarge,
    /// The plotting library failed.
    #[error("drawing the plot failed: {0}")]
    Drawing(String),
}

/// Draws `plot` and returns the complete SVG document.
pub fn line_plot(plot: &LinePlot) -> Result<String, PlotError> {
    if plot.series.is_empty() {
        return Err(PlotError::NoSeries);
    }
    let series: Vec<Vec<(f64, f64)>> = plot
        .series
        .iter()
        .map(|s| decimate(finite_points(&s.points)))
        .collect();
    let (x_range, y_range) = ranges(&series)?;
    let mut svg = String::new();
    draw(plot, &series, x_range, y_range, &mut svg)
        .map_err(|error| PlotError::Drawing(error.to_string()))?;
    Ok(svg)
}

fn draw(
    plot: &LinePlot,
    series: &[Vec<(f64, f64)>],
    x_range: std::ops::Range<f64>,
    y_range: std::ops::Range<f64>,
    svg: &mut String,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = SVGBackend::with_string(svg, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(&root);
    builder
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75);
    if !plot.title.is_empty() {
        builder.caption(&plot.title, ("sans-serif", 22));
    }
    let x_ticks = TickFormat::for_range(&x_range);
    let y_ticks = TickFormat::for_range(&y_range);
    let mut chart = builder.build_cartesian_2d(x_range, y_range)?;
    chart
        .configure_mesh()
        .x_desc(plot.x_label.as_str())
        .y_desc(plot.y_label.as_str())
        .x_labels(MAX_TICKS)
        .y_labels(MAX_TICKS)
        .x_label_formatter(&|x| x_ticks.label(*x))
        .y_label_formatter(&|y| y_ticks.label(*y))
        .max_light_lines(0)
        .bold_line_style(BLACK.mix(0.12))
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()?;
    for (index, (points, named)) in series.iter().zip(&plot.series).enumerate() {
        let colour = COLOURS.get(index % COLOURS.len()).copied().unwrap_or(BLACK);
        let style = ShapeStyle::from(colour).stroke_width(2);
        chart
            .draw_series(LineSeries::new(points.iter().copied(), style))?
            .label(named.name.as_str())
            // A filled swatch rather than a line keeps one polyline per series.
            .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 18, y + 4)], colour.filled()));
    }
    if plot.series.len() > 1 {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()?;
    }
    root.present()?;
    Ok(())
}

/// At most this many tick labels per axis.
const MAX_TICKS: usize = 10;

/// How to print the tick values of one axis: enough digits to tell ticks
/// apart, no more, and no `-0.0`.
struct TickFormat {
    smallest_step: f64,
    scientific: bool,
    digits: usize,
}

impl TickFormat {
    fn for_range(range: &std::ops::Range<f64>) -> Self {
        let smallest_step = (range.end - range.start) / MAX_TICKS as f64;
        let magnitude = range.start.abs().max(range.end.abs());
        let scientific = !(1e-3..1e5).contains(&magnitude);
        let digits = if scientific {
            (magnitude / smallest_step).log10().ceil()
        } else {
            // Slack so that a step just under a power of ten needs no digit.
            (-smallest_step.log10() - 0.05).ceil()
        };
        // `as` saturates; NaN becomes 0.
        let digits = (digits.max(0.0) as usize).min(15);
        TickFormat {
            smallest_step,
            scientific,
            digits,
        }
    }

    fn label(&self, value: f64) -> String {
        let digits = self.digits;
        if value.abs() < 1e-6 * self.smallest_step {
            "0".to_owned()
        } else if self.scientific {
            format!("{value:.digits$e}")
        } else {
            format!("{value:.digits$}")
        }
    }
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
fn decimate(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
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

type AxisRanges = (std::ops::Range<f64>, std::ops::Range<f64>);

/// The x range of the data, and the y range padded by 5% (a flat series
/// gets a band around its value so the range is not empty).
fn ranges(series: &[Vec<(f64, f64)>]) -> Result<AxisRanges, PlotError> {
    let mut points = series.iter().flatten();
    let &(x0, y0) = points.next().ok_or(PlotError::NoFinitePoint)?;
    let (mut x_min, mut x_max, mut y_min, mut y_max) = (x0, x0, y0, y0);
    for &(x, y) in points {
        x_min = x_min.min(x);
        x_max = x_max.max(x);
        y_min = y_min.min(y);
        y_max = y_max.max(y);
    }
    Ok((padded(x_min, x_max, 0.0)?, padded(y_min, y_max, 0.05)?))
}

fn padded(low: f64, high: f64, fraction: f64) -> Result<std::ops::Range<f64>, PlotError> {
    // Beyond this magnitude, or below this resolution, the tick arithmetic of
    // the plotting library overflows or underflows (and can loop for ever).
    const LARGEST: f64 = 1e300;
    const FINEST: f64 = 1e-250;
    let span = high - low;
    if !span.is_finite() || low.abs() > LARGEST || high.abs() > LARGEST {
        return Err(PlotError::RangeTooLarge);
    }
    let magnitude = low.abs().max(high.abs());
    let flat = span <= 1e-12 * magnitude || span < FINEST;
    let pad = if !flat {
        fraction * span
    } else {
        0.1 * magnitude
    };
    let range = (low - pad)..(high + pad);
    // A flat series at (or extremely near) zero gets a band of ±1.
    let range = if range.start < range.end && range.end - range.start >= FINEST {
        range
    } else {
        (low - 1.0)..(high + 1.0)
    };
    if range.start.is_finite() && range.end.is_finite() && range.start < range.end {
        Ok(range)
    } else {
        Err(PlotError::RangeTooLarge)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sine(name: &str, count: usize, phase: f64) -> Series {
        Series {
            name: name.to_owned(),
            points: (0..count)
                .map(|i| {
                    let t = 10.0 * i as f64 / count as f64;
                    (t, (3.0 * t + phase).sin())
                })
                .collect(),
        }
    }

    fn plot_of(series: Vec<Series>) -> LinePlot {
        LinePlot {
            title: "Free response".to_owned(),
            x_label: "t [s]".to_owned(),
            y_label: "x [m]".to_owned(),
            series,
        }
    }

    /// The data lines: axes and ticks are 1 px wide, series 2 px.
    fn series_lines(svg: &str) -> Vec<&str> {
        svg.split("<polyline")
            .skip(1)
            .filter(|element| element.contains("stroke-width=\"2\""))
            .collect()
    }

    fn point_count(polyline: &str) -> usize {
        let points = polyline.split("points=\"").nth(1).unwrap_or("");
        points
            .split('"')
            .next()
            .unwrap_or("")
            .split_whitespace()
            .count()
    }

    /// The contents of the `<text>` elements, trimmed.
    fn texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|element| element.split_once('>'))
            .filter_map(|(_, rest)| rest.split("</text>").next())
            .map(|content| content.trim().to_owned())
            .collect()
    }

    #[test]
    fn single_series_is_a_complete_svg_with_labels() {
        let svg = line_plot(&plot_of(vec![sine("x", 500, 0.0)])).unwrap();
        assert!(svg.trim_start().starts_with("<svg"), "{}", &svg[..80]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains("width=\"800\"") && svg.contains("height=\"500\""));
        let texts = texts(&svg);
        for text in ["t [s]", "x [m]", "Free response"] {
            assert!(
                texts.iter().any(|t| t == text),
                "missing {text} in {texts:?}"
            );
        }
        assert_eq!(series_lines(&svg).len(), 1);
        assert!(svg.matches("<polyline").count() > 1, "axes are drawn");
        // One series: no legend.
        assert!(!texts.iter().any(|t| t == "x"), "{texts:?}");
    }

    #[test]
    fn several_series_get_a_legend_and_distinct_colours() {
        let plot = plot_of(vec![
            sine("θ1", 300, 0.0),
            sine("θ2", 300, 1.0),
            sine("x'", 300, 2.0),
        ]);
        let svg = line_plot(&plot).unwrap();
        let lines = series_lines(&svg);
        assert_eq!(lines.len(), 3);
        assert!(lines.iter().all(|line| point_count(line) == 300));
        let texts = texts(&svg);
        for name in ["θ1", "θ2", "x&apos;"] {
            assert!(
                texts.iter().any(|t| t == name),
                "missing {name} in {texts:?}"
            );
        }
        let strokes: std::collections::BTreeSet<&str> = lines
            .iter()
            .filter_map(|element| element.split("stroke=\"").nth(1))
            .filter_map(|rest| rest.split('"').next())
            .collect();
        assert_eq!(strokes.len(), 3, "{strokes:?}");
    }

    #[test]
    fn special_characters_are_escaped() {
        let mut plot = plot_of(vec![sine("a<b & c", 10, 0.0), sine("\"q\"", 10, 1.0)]);
        plot.title = "<script>".to_owned();
        let svg = line_plot(&plot).unwrap();
        assert!(!svg.contains("<script>"));
        assert!(svg.contains("&lt;script&gt;"));
        assert!(svg.contains("a&lt;b &amp; c"));
    }

    #[test]
    fn huge_series_are_decimated() {
        let svg = line_plot(&plot_of(vec![sine("x", 100_000, 0.0)])).unwrap();
        let lines = series_lines(&svg);
        assert_eq!(lines.len(), 1);
        let count = point_count(lines[0]);
        assert!(
            (1000..=MAX_POINTS_PER_SERIES).contains(&count),
            "{count} points"
        );
        assert!(svg.len() < 200_000, "{} bytes", svg.len());
    }

    #[test]
    fn decimation_keeps_order_and_extremes() {
        let points: Vec<(f64, f64)> = (0..50_000)
            .map(|i| (i as f64, ((i * 7919) % 1000) as f64))
            .collect();
        let kept = decimate(points.clone());
        assert!(kept.len() <= MAX_POINTS_PER_SERIES);
        assert!(kept.windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(kept.first(), points.first());
        assert_eq!(kept.last(), points.last());
        let max_y = |p: &[(f64, f64)]| p.iter().map(|q| q.1).fold(f64::MIN, f64::max);
        let min_y = |p: &[(f64, f64)]| p.iter().map(|q| q.1).fold(f64::MAX, f64::min);
        assert_eq!(max_y(&kept), max_y(&points));
        assert_eq!(min_y(&kept), min_y(&points));
    }

    #[test]
    fn non_finite_points_are_skipped() {
        let series = Series {
            name: "x".to_owned(),
            points: vec![
                (0.0, 1.0),
                (1.0, f64::NAN),
                (f64::INFINITY, 2.0),
                (2.0, 3.0),
                (3.0, 2.0),
            ],
        };
        let svg = line_plot(&plot_of(vec![series])).unwrap();
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        let lines = series_lines(&svg);
        assert_eq!(lines.len(), 1);
        assert_eq!(point_count(lines[0]), 3);
    }

    #[test]
    fn flat_series_gets_a_non_empty_range() {
        for value in [0.0, 5.0, -1e-300, 1e300] {
            let series = Series {
                name: "x".to_owned(),
                points: vec![(0.0, value), (1.0, value)],
            };
            assert!(line_plot(&plot_of(vec![series])).is_ok(), "value {value}");
        }
        let range = padded(5.0, 5.0, 0.05).unwrap();
        assert!(range.start < 5.0 && range.end > 5.0);
        let single = Series {
            name: "x".to_owned(),
            points: vec![(2.0, 3.0)],
        };
        assert!(line_plot(&plot_of(vec![single])).is_ok());
    }

    #[test]
    fn nothing_to_plot_is_an_error() {
        assert_eq!(line_plot(&plot_of(vec![])), Err(PlotError::NoSeries));
        let empty = Series {
            name: "x".to_owned(),
            points: vec![(f64::NAN, 1.0)],
        };
        assert_eq!(
            line_plot(&plot_of(vec![empty])),
            Err(PlotError::NoFinitePoint)
        );
        let huge = Series {
            name: "x".to_owned(),
            points: vec![(0.0, -f64::MAX), (1.0, f64::MAX)],
        };
        assert_eq!(
            line_plot(&plot_of(vec![huge])),
            Err(PlotError::RangeTooLarge)
        );
    }

    #[test]
    fn tick_labels_have_just_enough_digits() {
        let unit = TickFormat::for_range(&(0.0..10.0));
        assert_eq!(unit.label(3.0), "3");
        let tenths = TickFormat::for_range(&(-1.1..1.1));
        assert_eq!(tenths.label(0.5), "0.5");
        assert_eq!(tenths.label(-1e-17), "0");
        let tiny = TickFormat::for_range(&(0.0..2e-6));
        assert_eq!(tiny.label(5e-7), "5.0e-7");
        let large = TickFormat::for_range(&(0.0..3e6));
        assert_eq!(large.label(1.5e6), "1.5e6");
    }

    #[test]
    fn ranges_near_the_float_limits_are_refused_not_looped_over() {
        // These made the plotting library's tick search run for ever.
        for points in [
            vec![(0.0, 0.0), (0.0, 1.7e308)],
            vec![(-1.7e308, 0.0), (1.7e308, 1.0)],
        ] {
            let plot = plot_of(vec![Series {
                name: "x".into(),
                points,
            }]);
            assert_eq!(line_plot(&plot), Err(PlotError::RangeTooLarge));
        }
        let tiny = plot_of(vec![Series {
            name: "x".into(),
            points: vec![(0.0, 0.0), (5e-324, 5e-324)],
        }]);
        assert!(line_plot(&tiny).is_ok());
    }

    proptest::proptest! {
        #[test]
        fn arbitrary_points_never_panic(
            points in proptest::collection::vec((proptest::num::f64::ANY, proptest::num::f64::ANY), 0..50),
            name in "\\PC{0,12}",
        ) {
            let plot = plot_of(vec![Series { name, points: points.clone() }, Series { name: String::new(), points }]);
            let _ = line_plot(&plot);
        }
    }
}
