//! What a line plot can show of a long series, kept while the series
//! streams past: the x range (known in advance) is cut into one bucket per
//! pixel column and each bucket keeps its first, lowest, highest and last
//! point, in their order. The drawn envelope is the same as the full
//! series' at screen resolution, and memory does not grow with the run.
//! A curve whose points are not ordered in x (a phase portrait) is
//! [`Thinned`] instead: every k-th point, k doubling whenever the kept
//! points fill their budget.

/// Buckets per series: more than the plot's drawing width in pixels.
pub const COLUMNS: usize = 1000;

/// The kept points of one series whose x values arrive in increasing order.
#[derive(Debug, Clone)]
pub struct Envelope {
    start: f64,
    scale: f64,
    kept: Vec<(f64, f64)>,
    bucket: Option<Bucket>,
}

/// The points of the bucket being filled.
#[derive(Debug, Clone, Copy)]
struct Bucket {
    index: usize,
    first: (f64, f64),
    lowest: (f64, f64, u64),
    highest: (f64, f64, u64),
    last: (f64, f64, u64),
    count: u64,
}

impl Envelope {
    /// An envelope for x in `[start, end]` (points outside go to the end buckets).
    pub fn new(start: f64, end: f64) -> Envelope {
        let width = end - start;
        let scale = if width.is_finite() && width > 0.0 {
            COLUMNS as f64 / width
        } else {
            0.0
        };
        Envelope {
            start,
            scale,
            kept: Vec::with_capacity(4 * COLUMNS),
            bucket: None,
        }
    }

    /// Adds one point; non-finite points are skipped (the plot skips them too).
    pub fn push(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        let index = self.column(x);
        match &mut self.bucket {
            Some(bucket) if bucket.index == index => {
                let order = bucket.count;
                bucket.count += 1;
                if y < bucket.lowest.1 {
                    bucket.lowest = (x, y, order);
                }
                if y > bucket.highest.1 {
                    bucket.highest = (x, y, order);
                }
                bucket.last = (x, y, order);
            }
            _ => {
                self.flush();
                self.bucket = Some(Bucket {
                    index,
                    first: (x, y),
                    lowest: (x, y, 0),
                    highest: (x, y, 0),
                    last: (x, y, 0),
                    count: 1,
                });
            }
        }
    }

    /// The bucket of `x`.
    pub fn column(&self, x: f64) -> usize {
        // `as` saturates: below the start (or NaN) is bucket 0.
        (((x - self.start) * self.scale) as usize).min(COLUMNS - 1)
    }

    fn flush(&mut self) {
        let Some(bucket) = self.bucket.take() else {
            return;
        };
        self.kept.push(bucket.first);
        let mut inner = [bucket.lowest, bucket.highest, bucket.last];
        inner.sort_by_key(|p| p.2);
        let mut previous = 0;
        for (x, y, order) in inner {
            if order > previous {
                self.kept.push((x, y));
                previous = order;
            }
        }
    }

    /// The kept points, in order.
    pub fn into_points(mut self) -> Vec<(f64, f64)> {
        self.flush();
        self.kept
    }
}

/// Points kept of a curve of unknown length whose x values are in no
/// order: every `stride`-th point, the stride doubling (and every other
/// kept point dropped) when [`THINNED_BUDGET`] points are kept; the last
/// point is always kept.
#[derive(Debug, Clone)]
pub struct Thinned {
    kept: Vec<(f64, f64)>,
    stride: usize,
    seen: usize,
    last: Option<(f64, f64)>,
}

/// Most points a [`Thinned`] curve keeps (between half and all of them).
pub const THINNED_BUDGET: usize = 4000;

impl Default for Thinned {
    fn default() -> Thinned {
        Thinned::new()
    }
}

impl Thinned {
    /// An empty curve.
    pub fn new() -> Thinned {
        Thinned {
            kept: Vec::with_capacity(THINNED_BUDGET),
            stride: 1,
            seen: 0,
            last: None,
        }
    }

    /// Adds one point; non-finite points are skipped.
    pub fn push(&mut self, x: f64, y: f64) {
        if !(x.is_finite() && y.is_finite()) {
            return;
        }
        if self.seen.is_multiple_of(self.stride) {
            if self.kept.len() >= THINNED_BUDGET {
                let mut index = 0;
                self.kept.retain(|_| {
                    index += 1;
                    index % 2 == 1
                });
                self.stride *= 2;
            }
            if self.seen.is_multiple_of(self.stride) {
                self.kept.push((x, y));
                self.last = None;
            } else {
                self.last = Some((x, y));
            }
        } else {
            self.last = Some((x, y));
        }
        self.seen += 1;
    }

    /// The kept points, in order, the last point included.
    pub fn into_points(mut self) -> Vec<(f64, f64)> {
        self.kept.extend(self.last);
        self.kept
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn thinning_keeps_evenly_spaced_points_and_the_last() {
        let mut short = Thinned::new();
        for i in 0..10 {
            short.push(i as f64, 0.0);
        }
        assert_eq!(short.into_points().len(), 10);
        let mut long = Thinned::new();
        let n = 100_003;
        for i in 0..n {
            long.push(i as f64, 1.0);
        }
        let kept = long.into_points();
        assert!(
            (THINNED_BUDGET / 2..=THINNED_BUDGET + 1).contains(&kept.len()),
            "{}",
            kept.len()
        );
        assert_eq!(kept.last(), Some(&((n - 1) as f64, 1.0)));
        let steps: std::collections::BTreeSet<i64> = kept[..kept.len() - 1]
            .windows(2)
            .map(|w| (w[1].0 - w[0].0) as i64)
            .collect();
        assert_eq!(steps.len(), 1, "even spacing: {steps:?}");
    }

    #[test]
    fn short_series_are_kept_whole() {
        let mut envelope = Envelope::new(0.0, 10.0);
        let points: Vec<(f64, f64)> = (0..=10).map(|i| (i as f64, (i * i) as f64)).collect();
        for &(x, y) in &points {
            envelope.push(x, y);
        }
        assert_eq!(envelope.into_points(), points);
    }

    #[test]
    fn a_long_series_keeps_at_most_four_points_per_column() {
        let mut envelope = Envelope::new(0.0, 1.0);
        let n = 1_000_000;
        for i in 0..=n {
            let x = i as f64 / n as f64;
            envelope.push(x, (40.0 * x).sin());
        }
        let kept = envelope.into_points();
        assert!(kept.len() <= 4 * COLUMNS, "{}", kept.len());
        let highest = kept.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        assert!((highest - 1.0).abs() < 1e-9, "the peaks survive: {highest}");
    }

    #[test]
    fn non_finite_points_are_skipped() {
        let mut envelope = Envelope::new(0.0, 1.0);
        envelope.push(0.0, f64::NAN);
        envelope.push(0.5, 1.0);
        envelope.push(f64::INFINITY, 1.0);
        assert_eq!(envelope.into_points(), vec![(0.5, 1.0)]);
    }

    proptest! {
        /// Against the obvious method: every column's extremes, first and
        /// last point of the full series are among the kept points, and the
        /// kept points are a subsequence of the series.
        #[test]
        fn each_column_keeps_its_first_last_and_extremes(
            ys in proptest::collection::vec(-1e3f64..1e3, 1..5000),
        ) {
            let n = ys.len();
            let points: Vec<(f64, f64)> = ys.iter().enumerate().map(|(i, &y)| (i as f64, y)).collect();
            let mut envelope = Envelope::new(0.0, n as f64);
            for &(x, y) in &points {
                envelope.push(x, y);
            }
            let columns: Vec<usize> = points.iter().map(|p| envelope.column(p.0)).collect();
            let kept = envelope.into_points();
            let mut cursor = points.iter();
            for p in &kept {
                prop_assert!(cursor.any(|q| q == p), "kept points keep their order");
            }
            let mut start = 0;
            while start < n {
                let c = columns[start];
                let end = start + columns[start..].iter().take_while(|&&k| k == c).count();
                let in_column = &points[start..end];
                let low = in_column.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
                let high = in_column.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
                // Kept points are in x order: the column's are one slice.
                let from = kept.partition_point(|p| p.0 < in_column[0].0);
                let to = kept.partition_point(|p| p.0 <= in_column[end - start - 1].0);
                let kept_here: Vec<&(f64, f64)> = kept[from..to].iter().collect();
                prop_assert!(kept_here.contains(&&in_column[0]) && kept_here.contains(&&in_column[end - start - 1]));
                prop_assert!(kept_here.iter().any(|p| p.1 == low) && kept_here.iter().any(|p| p.1 == high));
                prop_assert!(kept_here.len() <= 4);
                start = end;
            }
        }
    }
}
