//! The one way vib's plots reach sub-pixel precision. plotters places
//! everything on whole pixels, which draws a slowly varying curve as a
//! staircase; so plotters draws only the frame (axes, grid, tick and axis
//! labels), and everything placed by data (curves, markers, cells, legends)
//! is written here as SVG elements with fractional coordinates, added to the
//! document before its end. A [`Frame`] maps data to pixels (exactly as
//! plotters maps its grid, without the rounding; plots written without
//! plotters build one from their rectangle with [`Frame::from_rect`]);
//! every pixel number is printed by [`coordinate`] (two decimals at most);
//! an [`Overlay`] collects the elements.

use std::fmt::Write as _;
use std::ops::Range;

use plotters::style::RGBColor;

/// A curve with fewer points than one per this many pixels of width gets a
/// marker at each point: the reader should see where the samples are.
const PIXELS_PER_MARKED_SAMPLE: f64 = 8.0;

/// The font size of legend text, in pixels.
pub const LEGEND_FONT: f64 = 13.0;

/// The mapping from data to pixels of one plotting area.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Pixel rectangle of the plotting area: left, top, right, bottom.
    pub left: f64,
    /// Top edge, in pixels.
    pub top: f64,
    /// Right edge (the pixel of the x range's end).
    pub right: f64,
    /// Bottom edge (the pixel of the y range's start).
    pub bottom: f64,
    x: Range<f64>,
    y: Range<f64>,
    log_y: bool,
}

impl Frame {
    /// The frame of a plotting area whose pixels are `pixels` (as
    /// plotters' `get_pixel_range`) showing `x` by `y`; a logarithmic y axis
    /// with `log_y` (then `y` must be positive).
    pub fn new(
        pixels: (Range<i32>, Range<i32>),
        x: Range<f64>,
        y: Range<f64>,
        log_y: bool,
    ) -> Frame {
        let (px, py) = pixels;
        let (y, log_y) = if log_y && y.start > 0.0 && y.end > 0.0 {
            (y.start.ln()..y.end.ln(), true)
        } else {
            (y, false)
        };
        Frame {
            left: f64::from(px.start),
            right: f64::from(px.end - 1),
            top: f64::from(py.start),
            bottom: f64::from(py.end - 1),
            x,
            y,
            log_y,
        }
    }

    /// The frame of a rectangle `width` by `height` pixels with its top left
    /// corner at (`left`, `top`), showing `x` by `y` (linear axes), for a plot
    /// written without plotters.
    pub fn from_rect(
        (left, top): (f64, f64),
        (width, height): (f64, f64),
        x: Range<f64>,
        y: Range<f64>,
    ) -> Frame {
        Frame {
            left,
            top,
            right: left + width,
            bottom: top + height,
            x,
            y,
            log_y: false,
        }
    }

    /// The width of the plotting area in pixels.
    pub fn width(&self) -> f64 {
        self.right - self.left
    }

    /// The height of the plotting area in pixels.
    pub fn height(&self) -> f64 {
        self.bottom - self.top
    }

    /// The x range shown.
    pub fn x_range(&self) -> Range<f64> {
        self.x.clone()
    }

    /// The y range shown (of the values, also on a logarithmic axis).
    pub fn y_range(&self) -> Range<f64> {
        if self.log_y {
            self.y.start.exp()..self.y.end.exp()
        } else {
            self.y.clone()
        }
    }

    /// The pixel column of `x`; a value outside the range maps outside the
    /// frame, limited to a few frames' distance.
    pub fn x_pixel(&self, x: f64) -> f64 {
        let fx = (x - self.x.start) / span(&self.x);
        self.left + fx.clamp(-3.0, 4.0) * (self.right - self.left)
    }

    /// The pixel row of `y` on a linear axis (of ln y on a logarithmic one),
    /// limited as [`Frame::x_pixel`].
    fn y_pixel_linear(&self, y: f64) -> f64 {
        let fy = (y - self.y.start) / span(&self.y);
        self.bottom + fy.clamp(-3.0, 4.0) * (self.top - self.bottom)
    }

    /// The pixel row of `y` (linear axes only: see [`Frame::map`]).
    pub fn y_pixel(&self, y: f64) -> f64 {
        self.y_pixel_linear(y)
    }

    /// The pixel of a data point, or `None` for a point that cannot be shown
    /// (not finite, or not positive on a logarithmic axis). Points outside
    /// the ranges map outside the frame (the clip path hides them), limited
    /// to a few frames' distance.
    pub fn map(&self, (x, y): (f64, f64)) -> Option<(f64, f64)> {
        let y = if self.log_y {
            if y > 0.0 { y.ln() } else { return None }
        } else {
            y
        };
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let (px, py) = (self.x_pixel(x), self.y_pixel_linear(y));
        (px.is_finite() && py.is_finite()).then_some((px, py))
    }

    /// The SVG path data (`M x,y x,y …`) of `points` joined in order, a
    /// point that cannot be shown breaking the line, with the pixels of the
    /// points shown.
    pub fn path_data(&self, points: &[(f64, f64)]) -> (String, Vec<(f64, f64)>) {
        let mut d = String::new();
        let mut pen_down = false;
        let mut mapped = Vec::with_capacity(points.len());
        for &point in points {
            match self.map(point) {
                Some((x, y)) => {
                    let command = if pen_down { " " } else { "M" };
                    let _ = write!(d, "{command}{},{}", coordinate(x), coordinate(y));
                    pen_down = true;
                    mapped.push((x, y));
                }
                None => pen_down = false,
            }
        }
        (d, mapped)
    }
}

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Its colour.
    pub colour: RGBColor,
    /// Its width in pixels.
    pub width: f64,
    /// Dash and gap lengths in pixels (`Some("6,4")`), or solid.
    pub dash: Option<&'static str>,
}

impl Stroke {
    /// A solid line.
    pub fn solid(colour: RGBColor, width: f64) -> Stroke {
        Stroke {
            colour,
            width,
            dash: None,
        }
    }

    /// The stroke attributes of an SVG element.
    fn attributes(&self) -> String {
        let mut out = format!(
            "stroke=\"{}\" stroke-width=\"{}\"",
            hex(self.colour),
            coordinate(self.width)
        );
        if let Some(dash) = self.dash {
            let _ = write!(out, " stroke-dasharray=\"{dash}\"");
        }
        out
    }
}

/// How a legend entry's swatch is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Swatch {
    /// A line in the entry's colour (3 px wide), dashed with `Some(dash)`.
    Line(Option<&'static str>),
    /// A line (2 px, dashed with `Some(dash)`) with a marker on it, filled
    /// or, when `open`, white inside.
    Marked {
        /// The line's dashes.
        dash: Option<&'static str>,
        /// A white marker with a coloured edge.
        open: bool,
    },
    /// A filled circle.
    Dot,
}

/// One legend row: a name, its colour and its swatch.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// The text.
    pub name: String,
    /// The swatch's colour.
    pub colour: RGBColor,
    /// How the swatch is drawn.
    pub swatch: Swatch,
}

/// The length of a range; an empty or reversed one (a single grid value)
/// counts as one unit long, so that its values map to the frame's start.
fn span(range: &Range<f64>) -> f64 {
    let span = range.end - range.start;
    if span > 0.0 { span } else { 1.0 }
}

/// SVG elements to add to a plotters document.
#[derive(Debug, Default)]
pub struct Overlay {
    defs: String,
    body: String,
    clips: usize,
}

/// A pixel coordinate with at most two decimals, trailing zeros dropped
/// (deterministic, and short).
pub fn coordinate(value: f64) -> String {
    let text = format!("{value:.2}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

/// The position and size attributes (`x=… y=… width=… height=…`) of a
/// grid cell from its top left to its bottom right pixel, 0.3 px larger
/// each way so that anti-aliased neighbours leave no light seam.
pub fn cell((left, top): (f64, f64), (right, bottom): (f64, f64)) -> String {
    format!(
        "x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"",
        coordinate(left),
        coordinate(top),
        coordinate((right - left).max(0.0) + CELL_OVERLAP),
        coordinate((bottom - top).max(0.0) + CELL_OVERLAP)
    )
}

/// How far a grid cell reaches over its neighbours, in pixels.
const CELL_OVERLAP: f64 = 0.3;

/// `#RRGGBB` of a colour.
pub fn hex(colour: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", colour.0, colour.1, colour.2)
}

/// Text with the XML special characters escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// The approximate width in pixels of `text` in a sans-serif font of
/// `size` pixels (there are no font metrics here: an average glyph).
pub fn text_width(text: &str, size: f64) -> f64 {
    0.6 * size * text.chars().count() as f64
}

impl Overlay {
    /// Registers a plotting area: a clip path for its curves and an
    /// invisible `plot-area` rectangle (tests and tools find the data area
    /// by it). Returns the clip's id.
    pub fn area(&mut self, frame: &Frame) -> String {
        self.clips += 1;
        let id = format!("vib-clip-{}", self.clips);
        let (x, y) = (coordinate(frame.left), coordinate(frame.top));
        let (w, h) = (
            coordinate(frame.right - frame.left),
            coordinate(frame.bottom - frame.top),
        );
        let _ = writeln!(
            self.defs,
            "<clipPath id=\"{id}\"><rect x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\"/></clipPath>"
        );
        // The data ranges, for readers of the file: pixel = linear map of
        // the value (of its logarithm on a log axis) onto the rectangle.
        let (ys, ye) = if frame.log_y {
            (frame.y.start.exp(), frame.y.end.exp())
        } else {
            (frame.y.start, frame.y.end)
        };
        let _ = writeln!(
            self.body,
            "<rect class=\"plot-area\" x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\" data-x-range=\"{:e} {:e}\" data-y-range=\"{ys:e} {ye:e}\" data-y-scale=\"{}\" fill=\"none\" stroke=\"none\"/>",
            frame.x.start,
            frame.x.end,
            if frame.log_y { "log" } else { "linear" }
        );
        id
    }

    /// A curve through `points` (in order; a point that cannot be shown
    /// breaks the line), clipped to the frame's area `clip`, with markers
    /// at the points when they are sparse. `name` becomes its `<title>`.
    pub fn curve(
        &mut self,
        frame: &Frame,
        clip: &str,
        name: &str,
        points: &[(f64, f64)],
        colour: RGBColor,
    ) {
        let mapped = self.line(frame, clip, name, points, Stroke::solid(colour, 2.0));
        if (mapped.len() as f64) * PIXELS_PER_MARKED_SAMPLE < frame.width() || mapped.len() == 1 {
            self.markers(clip, &mapped, &hex(colour));
        }
    }

    /// A line through `points` (in order; a point that cannot be shown
    /// breaks it) drawn with `stroke`, clipped to the frame's area `clip`,
    /// without markers. `name` becomes its `<title>`. Returns the pixels of
    /// the points shown.
    pub fn line(
        &mut self,
        frame: &Frame,
        clip: &str,
        name: &str,
        points: &[(f64, f64)],
        stroke: Stroke,
    ) -> Vec<(f64, f64)> {
        let (d, mapped) = frame.path_data(points);
        if !d.is_empty() {
            let _ = writeln!(
                self.body,
                "<path class=\"curve\" clip-path=\"url(#{clip})\" d=\"{}\" fill=\"none\" {} stroke-linejoin=\"round\" stroke-linecap=\"round\"><title>{}</title></path>",
                d,
                stroke.attributes(),
                escape(name)
            );
        }
        mapped
    }

    /// A marker of radius `r` at a data point, clipped to `clip`: filled
    /// with `colour`, or white inside a `colour` edge when `open`.
    pub fn marker(
        &mut self,
        frame: &Frame,
        clip: &str,
        point: (f64, f64),
        r: f64,
        colour: RGBColor,
        open: bool,
    ) {
        if let Some((x, y)) = frame.map(point) {
            let fill = if open {
                "#FFFFFF".to_owned()
            } else {
                hex(colour)
            };
            let _ = writeln!(
                self.body,
                "<circle class=\"marker\" clip-path=\"url(#{clip})\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{fill}\" stroke=\"{}\" stroke-width=\"1\"/>",
                coordinate(x),
                coordinate(y),
                coordinate(r),
                hex(colour)
            );
        }
    }

    /// A filled triangle pointing up, its corners `r` pixels from a data
    /// point.
    pub fn triangle(&mut self, frame: &Frame, point: (f64, f64), r: f64, colour: RGBColor) {
        if let Some((x, y)) = frame.map(point) {
            let side = r * 3f64.sqrt() / 2.0;
            let _ = writeln!(
                self.body,
                "<polygon points=\"{},{} {},{} {},{}\" fill=\"{}\"/>",
                coordinate(x),
                coordinate(y - r),
                coordinate(x - side),
                coordinate(y + r / 2.0),
                coordinate(x + side),
                coordinate(y + r / 2.0),
                hex(colour)
            );
        }
    }

    fn markers(&mut self, clip: &str, pixels: &[(f64, f64)], colour: &str) {
        let _ = write!(
            self.body,
            "<g class=\"markers\" clip-path=\"url(#{clip})\" fill=\"{colour}\">"
        );
        for &(x, y) in pixels {
            let _ = write!(
                self.body,
                "<circle cx=\"{}\" cy=\"{}\" r=\"3\"/>",
                coordinate(x),
                coordinate(y)
            );
        }
        self.body.push_str("</g>\n");
    }

    /// A marker (filled circle of radius `r`) at one data point.
    pub fn dot(&mut self, frame: &Frame, point: (f64, f64), r: f64, colour: RGBColor) {
        if let Some((x, y)) = frame.map(point) {
            let _ = writeln!(
                self.body,
                "<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>",
                coordinate(x),
                coordinate(y),
                coordinate(r),
                hex(colour)
            );
        }
    }

    /// A legend box with its top left corner at (`x`, `y`) in pixels: a
    /// line swatch and the name of each entry, one per row. Returns the
    /// box's width and height.
    pub fn legend(&mut self, x: f64, y: f64, entries: &[(String, RGBColor)]) -> (f64, f64) {
        let entries: Vec<LegendEntry> = entries
            .iter()
            .map(|(name, colour)| LegendEntry {
                name: name.clone(),
                colour: *colour,
                swatch: Swatch::Line(None),
            })
            .collect();
        self.legend_entries(x, y, &entries)
    }

    /// A legend box as [`Overlay::legend`], each entry with its own swatch.
    pub fn legend_entries(&mut self, x: f64, y: f64, entries: &[LegendEntry]) -> (f64, f64) {
        let (width, height) = legend_size(entries.iter().map(|e| e.name.as_str()));
        let _ = write!(
            self.body,
            "<g class=\"legend\"><rect class=\"legend-box\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#FFFFFF\" stroke=\"#000000\" stroke-opacity=\"0.4\"/>",
            coordinate(x),
            coordinate(y),
            coordinate(width),
            coordinate(height)
        );
        for (row, entry) in entries.iter().enumerate() {
            let middle = y + LEGEND_PADDING + (row as f64 + 0.5) * LEGEND_ROW;
            let m = coordinate(middle);
            let colour = hex(entry.colour);
            let (x1, x2) = (
                coordinate(x + LEGEND_PADDING),
                coordinate(x + LEGEND_PADDING + SWATCH),
            );
            let centre = coordinate(x + LEGEND_PADDING + SWATCH / 2.0);
            let dash = |dash: Option<&str>| {
                dash.map(|d| format!(" stroke-dasharray=\"{d}\""))
                    .unwrap_or_default()
            };
            match entry.swatch {
                Swatch::Line(dashes) => {
                    let _ = write!(
                        self.body,
                        "<line x1=\"{x1}\" y1=\"{m}\" x2=\"{x2}\" y2=\"{m}\" stroke=\"{colour}\" stroke-width=\"3\"{}/>",
                        dash(dashes)
                    );
                }
                Swatch::Marked { dash: dashes, open } => {
                    let fill = if open { "#FFFFFF" } else { colour.as_str() };
                    let _ = write!(
                        self.body,
                        "<line x1=\"{x1}\" y1=\"{m}\" x2=\"{x2}\" y2=\"{m}\" stroke=\"{colour}\" stroke-width=\"2\"{}/>\
                         <circle cx=\"{centre}\" cy=\"{m}\" r=\"3.5\" fill=\"{fill}\" stroke=\"{colour}\" stroke-width=\"1\"/>",
                        dash(dashes)
                    );
                }
                Swatch::Dot => {
                    let _ = write!(
                        self.body,
                        "<circle cx=\"{centre}\" cy=\"{m}\" r=\"4.5\" fill=\"{colour}\"/>"
                    );
                }
            }
            let _ = write!(
                self.body,
                "<text x=\"{}\" y=\"{m}\" dy=\"0.35em\" font-family=\"sans-serif\" font-size=\"{}\" fill=\"#000000\">{}</text>",
                coordinate(x + 2.0 * LEGEND_PADDING + SWATCH),
                coordinate(LEGEND_FONT),
                escape(&entry.name),
            );
        }
        self.body.push_str("</g>\n");
        (width, height)
    }

    /// Text at (`x`, `y`) pixels, `anchor` `start`, `middle` or `end`.
    pub fn text(&mut self, (x, y): (f64, f64), text: &str, size: f64, anchor: &str) {
        let _ = writeln!(
            self.body,
            "<text x=\"{}\" y=\"{}\" dy=\"0.35em\" text-anchor=\"{anchor}\" font-family=\"sans-serif\" font-size=\"{}\" fill=\"#000000\">{}</text>",
            coordinate(x),
            coordinate(y),
            coordinate(size),
            escape(text)
        );
    }

    /// The document with the overlay added before its closing `</svg>`.
    pub fn finish(self, mut svg: String) -> String {
        let at = svg.rfind("</svg>").unwrap_or(svg.len());
        let mut added = String::new();
        if !self.defs.is_empty() {
            added.push_str("<defs>\n");
            added.push_str(&self.defs);
            added.push_str("</defs>\n");
        }
        added.push_str(&self.body);
        svg.insert_str(at, &added);
        svg
    }
}

/// Space around and between legend entries, in pixels.
const LEGEND_PADDING: f64 = 8.0;
/// Height of one legend row.
const LEGEND_ROW: f64 = 20.0;
/// Length of a legend's line swatch.
const SWATCH: f64 = 22.0;

/// The width and height of the legend box of entries named `names`.
pub fn legend_size<'a>(names: impl Iterator<Item = &'a str>) -> (f64, f64) {
    let (mut longest, mut rows) = (0.0f64, 0usize);
    for name in names {
        longest = longest.max(text_width(name, LEGEND_FONT));
        rows += 1;
    }
    (
        3.0 * LEGEND_PADDING + SWATCH + longest,
        2.0 * LEGEND_PADDING + LEGEND_ROW * rows as f64,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame::new((100..301, 50..151), 0.0..10.0, -1.0..1.0, false)
    }

    #[test]
    fn the_frame_maps_the_range_corners_to_the_area_corners() {
        let f = frame();
        assert_eq!(f.map((0.0, -1.0)), Some((100.0, 150.0)));
        assert_eq!(f.map((10.0, 1.0)), Some((300.0, 50.0)));
        assert_eq!(f.map((2.5, 0.0)), Some((150.0, 100.0)));
        assert_eq!(f.map((f64::NAN, 0.0)), None);
        let log = Frame::new((0..101, 0..101), 0.0..1.0, 1.0..100.0, true);
        assert_eq!(log.map((0.0, 10.0)).map(|p| p.1.round()), Some(50.0));
        assert_eq!(log.map((0.0, 0.0)), None);
    }

    #[test]
    fn coordinates_keep_two_decimals_at_most() {
        assert_eq!(coordinate(12.3456), "12.35");
        assert_eq!(coordinate(12.0), "12");
        assert_eq!(coordinate(12.5), "12.5");
        assert_eq!(coordinate(-0.001), "0");
    }

    #[test]
    fn a_curve_is_a_path_with_fractional_coordinates_and_sparse_markers() {
        let f = frame();
        let mut overlay = Overlay::default();
        let clip = overlay.area(&f);
        let points: Vec<(f64, f64)> = (0..10).map(|i| (i as f64 * 1.1, 0.3)).collect();
        overlay.curve(&f, &clip, "x", &points, RGBColor(1, 2, 3));
        let svg = overlay.finish("<svg></svg>".to_owned());
        assert!(svg.contains("d=\"M100,85 122,85"), "{svg}");
        assert!(svg.contains("<circle"), "ten points on 200 px are marked");
        assert!(svg.contains("clipPath id=\"vib-clip-1\""));
        assert!(svg.ends_with("</svg>"));
    }

    #[test]
    fn a_gap_breaks_the_line() {
        let f = frame();
        let mut overlay = Overlay::default();
        let clip = overlay.area(&f);
        let points = [(0.0, 0.0), (1.0, f64::NAN), (2.0, 0.0), (3.0, 0.5)];
        overlay.curve(&f, &clip, "x", &points, RGBColor(1, 2, 3));
        let svg = overlay.finish(String::new());
        assert!(svg.contains("d=\"M100,100M140,100 160,75\""), "{svg}");
    }
}
