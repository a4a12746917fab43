//! Axis ranges and tick labels: the data bounds of a set of series, padded
//! so that no curve touches the frame, refused where the plotting library's
//! tick arithmetic would overflow, and tick values printed with just enough
//! digits.

use std::ops::Range;

/// At most this many tick labels per axis.
pub const MAX_TICKS: usize = 10;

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

/// The bounds `(x_min, x_max, y_min, y_max)` of the points, or `None`
/// when there is none.
pub fn bounds<'a>(
    points: impl IntoIterator<Item = &'a (f64, f64)>,
) -> Option<(f64, f64, f64, f64)> {
    let mut points = points.into_iter();
    let &(x0, y0) = points.next()?;
    Some(points.fold((x0, x0, y0, y0), |(a, b, c, d), &(x, y)| {
        (a.min(x), b.max(x), c.min(y), d.max(y))
    }))
}

/// The low end, high end of a range with `fraction` of its span added on
/// each side (a flat range gets a band around its value so that it is not
/// empty).
pub fn padded(low: f64, high: f64, fraction: f64) -> Result<Range<f64>, PlotError> {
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

/// How to print the tick values of one axis: enough digits to tell ticks
/// apart, no more, and no `-0.0`.
pub struct TickFormat {
    smallest_step: f64,
    scientific: bool,
    digits: usize,
}

impl TickFormat {
    /// The format for ticks spread over `range`.
    pub fn for_range(range: &Range<f64>) -> Self {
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

    /// The label of the tick at `value`.
    pub fn label(&self, value: f64) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn flat_ranges_are_not_empty() {
        let range = padded(5.0, 5.0, 0.05).unwrap();
        assert!(range.start < 5.0 && range.end > 5.0);
        let zero = padded(0.0, 0.0, 0.05).unwrap();
        assert!(zero.start < 0.0 && zero.end > 0.0);
        assert_eq!(
            padded(-f64::MAX, f64::MAX, 0.0),
            Err(PlotError::RangeTooLarge)
        );
    }

    #[test]
    fn bounds_of_points() {
        assert_eq!(bounds(&[]), None);
        let points = [(1.0, -2.0), (3.0, 4.0), (-1.0, 0.0)];
        assert_eq!(bounds(&points), Some((-1.0, 3.0, -2.0, 4.0)));
    }
}
