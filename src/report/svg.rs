//! Single-panel SVG line plots (`--plot FILE.svg` of commands with one
//! axis): a [`LinePlot`] is drawn as a one-panel [`Figure`]; the caller
//! writes the file.

use crate::report::plot::{Figure, Layout, Panel, figure};
pub use crate::report::plot::{PlotError, Series};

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

/// Draws `plot` and returns the complete SVG document.
pub fn line_plot(plot: &LinePlot) -> Result<String, PlotError> {
    figure(&Figure {
        title: plot.title.clone(),
        panels: vec![Panel {
            x_label: plot.x_label.clone(),
            y_label: plot.y_label.clone(),
            series: plot.series.clone(),
        }],
        layout: Layout::SharedX,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::plot::figure::MAX_POINTS_PER_SERIES;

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

    /// The data curves.
    fn curves(svg: &str) -> Vec<&str> {
        svg.split("<path class=\"curve\"").skip(1).collect()
    }

    fn point_count(path: &str) -> usize {
        let d = path.split(" d=\"").nth(1).unwrap_or("");
        d.split('"')
            .next()
            .unwrap_or("")
            .split(['M', ' '])
            .filter(|p| !p.is_empty())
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
        assert!(svg.contains("width=\"800\""));
        let texts = texts(&svg);
        for text in ["t [s]", "x [m]", "Free response"] {
            assert!(
                texts.iter().any(|t| t == text),
                "missing {text} in {texts:?}"
            );
        }
        assert_eq!(curves(&svg).len(), 1);
        assert!(svg.matches("<polyline").count() > 1, "axes are drawn");
        // One series: no legend.
        assert!(!svg.contains("class=\"legend\""));
    }

    #[test]
    fn several_series_get_a_legend_and_distinct_colours() {
        let plot = plot_of(vec![
            sine("θ1", 300, 0.0),
            sine("θ2", 300, 1.0),
            sine("x'", 300, 2.0),
        ]);
        let svg = line_plot(&plot).unwrap();
        let lines = curves(&svg);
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
        let lines = curves(&svg);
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
        let kept = crate::report::plot::figure::decimate(points.clone());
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
        let lines = curves(&svg);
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
