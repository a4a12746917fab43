//! The budgeted root search behind [`super::find_equilibria`]: per-axis
//! grids and Brent, box-clipped damped Newton from grid and Halton starts,
//! deduplication and snapping, and the probe for a continuum of equilibria.

use super::*;

use nalgebra::{DMatrix, DVector, SVD};

use super::MAX_EIGEN_ITERATIONS;

impl<'a> Search<'a> {
    pub(super) fn new(
        ranges: &[(f64, f64)],
        residual: &'a mut dyn FnMut(&[f64], &mut [f64]) -> bool,
        jacobian: &'a mut dyn FnMut(&[f64], &mut [f64]) -> bool,
        budget: usize,
    ) -> Self {
        let lower: Vec<f64> = ranges.iter().map(|(lo, hi)| lo.min(*hi)).collect();
        let upper: Vec<f64> = ranges.iter().map(|(lo, hi)| lo.max(*hi)).collect();
        let width = lower
            .iter()
            .zip(&upper)
            .map(|(lo, hi)| if hi > lo { hi - lo } else { 1.0 })
            .collect();
        Search {
            residual,
            jacobian,
            budget,
            used: 0,
            scale: vec![1.0; ranges.len()],
            lower,
            upper,
            width,
            roots: Vec::new(),
            not_isolated: false,
        }
    }

    fn dimension(&self) -> usize {
        self.lower.len()
    }

    /// g(q), `None` where not finite.
    fn evaluate(&mut self, point: &[f64]) -> Result<Option<Vec<f64>>, Exhausted> {
        if self.used >= self.budget {
            return Err(Exhausted);
        }
        self.used += 1;
        let mut values = vec![0.0; self.dimension()];
        let ok = (self.residual)(point, &mut values);
        Ok((ok && values.iter().all(|value| value.is_finite())).then_some(values))
    }

    /// ∂g/∂q, `None` where not finite.
    fn evaluate_jacobian(&mut self, point: &[f64]) -> Result<Option<DMatrix<f64>>, Exhausted> {
        if self.used >= self.budget {
            return Err(Exhausted);
        }
        self.used += 1;
        let n = self.dimension();
        let mut values = vec![0.0; n * n];
        let ok = (self.jacobian)(point, &mut values);
        Ok((ok && values.iter().all(|value| value.is_finite()))
            .then(|| DMatrix::from_row_slice(n, n, &values)))
    }

    /// max_i |g_i| / scale_i.
    fn norm(&self, values: &[f64]) -> f64 {
        values
            .iter()
            .zip(&self.scale)
            .fold(0.0_f64, |acc, (value, scale)| acc.max(value.abs() / scale))
    }

    fn clip(&self, point: &mut [f64]) {
        for ((value, lo), hi) in point.iter_mut().zip(&self.lower).zip(&self.upper) {
            *value = value.clamp(*lo, *hi);
        }
    }

    /// The origin clamped into the box: the origin if in range, else the
    /// nearest point of the box.
    fn clamped_origin(&self) -> Vec<f64> {
        let mut origin = vec![0.0; self.dimension()];
        self.clip(&mut origin);
        origin
    }

    /// Typical magnitudes of g from sampled values (RMS; 1 where every
    /// sample was exactly 0, so that the tolerance is absolute there).
    fn set_scale(&mut self, samples: &[Vec<f64>]) {
        let n = self.dimension();
        for i in 0..n {
            let (sum, count) = samples
                .iter()
                .filter_map(|values| values.get(i))
                .fold((0.0_f64, 0usize), |(sum, count), value| {
                    (sum + value * value, count + 1)
                });
            let rms = if count > 0 {
                (sum / count as f64).sqrt()
            } else {
                0.0
            };
            self.scale[i] = if rms > 0.0 && rms.is_finite() {
                rms
            } else {
                1.0
            };
        }
    }

    fn same_point(&self, a: &[f64], b: &[f64]) -> bool {
        a.iter()
            .zip(b)
            .zip(&self.width)
            .all(|((x, y), width)| (x - y).abs() <= DEDUP_TOLERANCE * width)
    }

    /// Snaps components near 0 or an endpoint there if the residual stays
    /// accepted, then records the root (keeping the better of duplicates).
    fn add_root(&mut self, mut point: Vec<f64>, mut norm: f64) -> Result<(), Exhausted> {
        for i in 0..self.dimension() {
            let targets = [0.0, self.lower[i], self.upper[i]];
            for target in targets {
                let near = (point[i] - target).abs() <= SNAP_TOLERANCE * self.width[i];
                if !near || point[i] == target || target < self.lower[i] || target > self.upper[i] {
                    continue;
                }
                let mut candidate = point.clone();
                candidate[i] = target;
                if let Some(values) = self.evaluate(&candidate)? {
                    let candidate_norm = self.norm(&values);
                    if candidate_norm <= ACCEPT_TOLERANCE {
                        point = candidate;
                        norm = candidate_norm;
                        break;
                    }
                }
            }
        }
        match self
            .roots
            .iter()
            .position(|root| self.same_point(&root.point, &point))
        {
            Some(index) => {
                if norm < self.roots[index].norm {
                    self.roots[index] = Root { point, norm };
                }
            }
            None => self.roots.push(Root { point, norm }),
        }
        Ok(())
    }

    /// Damped Newton from `start`, clipped to the box, with the step solved
    /// by a scaled pseudo-inverse. Keeps iterating past acceptance while the
    /// residual still falls (to polish multiple roots). Returns the final
    /// point and its scaled norm.
    fn newton(&mut self, start: &[f64]) -> Result<Option<(Vec<f64>, f64)>, Exhausted> {
        let n = self.dimension();
        let mut point = start.to_vec();
        self.clip(&mut point);
        let Some(mut values) = self.evaluate(&point)? else {
            return Ok(None);
        };
        let mut norm = self.norm(&values);
        for _ in 0..NEWTON_ITERATIONS {
            if norm == 0.0 {
                break;
            }
            let Some(jacobian) = self.evaluate_jacobian(&point)? else {
                break;
            };
            let Some(step) = self.newton_step(&jacobian, &values) else {
                break;
            };
            let largest = (0..n).fold(0.0_f64, |acc, i| acc.max(step[i].abs() / self.width[i]));
            let limit = if largest > MAX_STEP_FRACTION {
                MAX_STEP_FRACTION / largest
            } else {
                1.0
            };
            let mut improved = false;
            let mut factor = limit;
            // Once accepted, only full steps polish: halving would not pay.
            let halvings = if norm <= ACCEPT_TOLERANCE {
                1
            } else {
                LINE_SEARCH_HALVINGS
            };
            for _ in 0..halvings {
                let mut trial: Vec<f64> = (0..n).map(|i| point[i] + factor * step[i]).collect();
                self.clip(&mut trial);
                if trial == point {
                    break;
                }
                if let Some(trial_values) = self.evaluate(&trial)? {
                    let trial_norm = self.norm(&trial_values);
                    if trial_norm < norm {
                        point = trial;
                        values = trial_values;
                        norm = trial_norm;
                        improved = true;
                        break;
                    }
                }
                factor *= 0.5;
            }
            if !improved {
                break;
            }
        }
        Ok(Some((point, norm)))
    }

    /// Solves J δ = −g in scaled variables (rows by the typical |g_i|,
    /// columns by the range widths) with a truncated pseudo-inverse.
    fn newton_step(&self, jacobian: &DMatrix<f64>, values: &[f64]) -> Option<Vec<f64>> {
        let n = self.dimension();
        let scaled = DMatrix::from_fn(n, n, |i, j| {
            jacobian[(i, j)] * self.width[j] / self.scale[i]
        });
        let rhs = DVector::from_fn(n, |i, _| -values[i] / self.scale[i]);
        // LU when it is well conditioned (cheap); the SVD otherwise.
        let lu = scaled.clone().lu();
        let pivots = lu.u().diagonal().abs();
        if pivots.min() > SINGULAR_CUTOFF.sqrt() * pivots.max()
            && let Some(solution) = lu.solve(&rhs)
        {
            let step: Vec<f64> = (0..n).map(|j| solution[j] * self.width[j]).collect();
            if step.iter().all(|value| value.is_finite()) {
                return Some(step);
            }
        }
        let svd = SVD::try_new(scaled, true, true, f64::EPSILON, MAX_EIGEN_ITERATIONS)?;
        let largest = svd.singular_values.max();
        if largest.is_nan() || largest <= 0.0 {
            return None;
        }
        let solution = svd.solve(&rhs, SINGULAR_CUTOFF * largest).ok()?;
        let step: Vec<f64> = (0..n).map(|j| solution[j] * self.width[j]).collect();
        step.iter().all(|value| value.is_finite()).then_some(step)
    }

    /// Whether the equilibria through `point` form a continuum: the scaled
    /// Jacobian is singular there and g stays ~0 along its null direction.
    fn is_continuum(&mut self, point: &[f64]) -> Result<bool, Exhausted> {
        let n = self.dimension();
        let Some(jacobian) = self.evaluate_jacobian(point)? else {
            return Ok(false);
        };
        let scaled = DMatrix::from_fn(n, n, |i, j| {
            jacobian[(i, j)] * self.width[j] / self.scale[i]
        });
        let Some(svd) = SVD::try_new(scaled, false, true, f64::EPSILON, MAX_EIGEN_ITERATIONS)
        else {
            return Ok(false);
        };
        let Some(v_t) = svd.v_t else {
            return Ok(false);
        };
        let largest = svd.singular_values.max();
        let (smallest_index, smallest) = svd.singular_values.iter().copied().enumerate().fold(
            (0, f64::INFINITY),
            |best, (index, value)| {
                if value < best.1 { (index, value) } else { best }
            },
        );
        if largest > 0.0 && smallest > SINGULAR_JACOBIAN * largest {
            return Ok(false);
        }
        let direction: Vec<f64> = (0..n)
            .map(|j| v_t[(smallest_index, j)] * self.width[j])
            .collect();
        let mut probed = 0;
        for distance in NULL_PROBES {
            let mut probe: Vec<f64> = (0..n).map(|j| point[j] + distance * direction[j]).collect();
            self.clip(&mut probe);
            if self.same_point(&probe, point) {
                continue;
            }
            match self.evaluate(&probe)? {
                Some(values) if self.norm(&values) <= ACCEPT_TOLERANCE => probed += 1,
                _ => return Ok(false),
            }
        }
        Ok(probed > 0)
    }

    /// Reports one point of a continuum: the clamped origin if it is an
    /// equilibrium (directly or after Newton), else the root nearest to it.
    fn settle_continuum(&mut self) -> Result<(), Exhausted> {
        self.not_isolated = true;
        let origin = self.clamped_origin();
        let chosen = match self.evaluate(&origin)? {
            Some(values) if self.norm(&values) <= ACCEPT_TOLERANCE => Some(origin.clone()),
            _ => match self.newton(&origin)? {
                Some((point, norm)) if norm <= ACCEPT_TOLERANCE => Some(point),
                _ => None,
            },
        };
        let chosen = chosen.or_else(|| {
            self.roots
                .iter()
                .min_by(|a, b| {
                    distance_sq(&a.point, &origin).total_cmp(&distance_sq(&b.point, &origin))
                })
                .map(|root| root.point.clone())
        });
        self.roots = chosen
            .into_iter()
            .map(|point| Root { point, norm: 0.0 })
            .collect();
        Ok(())
    }

    /// One coordinate: grid, Brent on sign changes, Newton from local minima of |g|.
    pub(super) fn run_one_coordinate(&mut self) -> Result<(), Exhausted> {
        let (lo, hi) = (self.lower[0], self.upper[0]);
        let points = if hi > lo { LINE_GRID_POINTS } else { 1 };
        let xs = linspace(lo, hi, points);
        let mut values: Vec<Option<f64>> = Vec::with_capacity(points);
        for &x in &xs {
            values.push(self.evaluate(&[x])?.and_then(|g| g.first().copied()));
        }
        let finite: Vec<Vec<f64>> = values.iter().flatten().map(|g| vec![*g]).collect();
        self.set_scale(&finite);
        let largest = values
            .iter()
            .flatten()
            .fold(0.0_f64, |acc, g| acc.max(g.abs()));
        let zero_run = longest_run(&values, |g| g.abs() <= CONTINUUM_ZERO * largest);
        let continuum = largest == 0.0 || zero_run * CONTINUUM_FRACTION >= points;
        if points > 1 && !finite.is_empty() && continuum {
            return self.settle_continuum();
        }
        let magnitude = |value: &Option<f64>| value.map_or(f64::INFINITY, f64::abs);
        for i in 0..points {
            let here = values[i];
            if let (Some(g), Some(Some(next))) = (here, values.get(i + 1))
                && g * next < 0.0
            {
                let root = self.brent(xs[i], xs[i + 1], g, *next)?;
                // A sign change across a pole is no root: check |g| there.
                if let Some(g_root) = self.evaluate(&[root])?.and_then(|g| g.first().copied())
                    && g_root.abs() / self.scale[0] <= ACCEPT_TOLERANCE
                {
                    self.add_root(vec![root], g_root.abs() / self.scale[0])?;
                }
            }
            let Some(g) = here else { continue };
            let sign_change_beside =
                |other: Option<&Option<f64>>| matches!(other, Some(Some(o)) if g * o < 0.0);
            let previous = if i > 0 { values.get(i - 1) } else { None };
            let next = values.get(i + 1);
            let below_previous = previous.is_none_or(|p| g.abs() < magnitude(p));
            let not_above_next = next.is_none_or(|n| g.abs() <= magnitude(n));
            let is_minimum = below_previous && not_above_next;
            if g == 0.0 {
                self.add_root(vec![xs[i]], 0.0)?;
            } else if is_minimum && !sign_change_beside(previous) && !sign_change_beside(next) {
                // A double root or a root on an endpoint: no sign change.
                self.try_start(&[xs[i]])?;
            }
        }
        Ok(())
    }

    /// Brent's method on a bracket [a, b] of g (sign change), to machine precision.
    fn brent(&mut self, a: f64, b: f64, fa: f64, fb: f64) -> Result<f64, Exhausted> {
        let tiny = 1e-15 * self.width[0];
        let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
        let (mut c, mut fc) = (b, fb);
        let mut d = b - a;
        let mut e = d;
        for _ in 0..200 {
            if (fb > 0.0 && fc > 0.0) || (fb < 0.0 && fc < 0.0) {
                c = a;
                fc = fa;
                d = b - a;
                e = d;
            }
            if fc.abs() < fb.abs() {
                a = b;
                b = c;
                c = a;
                fa = fb;
                fb = fc;
                fc = fa;
            }
            let tolerance = 2.0 * f64::EPSILON * b.abs() + 0.5 * tiny;
            let middle = 0.5 * (c - b);
            if middle.abs() <= tolerance || fb == 0.0 {
                return Ok(b);
            }
            if e.abs() >= tolerance && fa.abs() > fb.abs() {
                let s = fb / fa;
                let (mut p, mut q) = if a == c {
                    (2.0 * middle * s, 1.0 - s)
                } else {
                    let q = fa / fc;
                    let r = fb / fc;
                    (
                        s * (2.0 * middle * q * (q - r) - (b - a) * (r - 1.0)),
                        (q - 1.0) * (r - 1.0) * (s - 1.0),
                    )
                };
                if p > 0.0 {
                    q = -q;
                }
                p = p.abs();
                let interpolation_bound = 3.0 * middle * q - (tolerance * q).abs();
                if 2.0 * p < interpolation_bound.min((e * q).abs()) {
                    e = d;
                    d = p / q;
                } else {
                    d = middle;
                    e = d;
                }
            } else {
                d = middle;
                e = d;
            }
            a = b;
            fa = fb;
            b += if d.abs() > tolerance {
                d
            } else {
                tolerance.copysign(middle)
            };
            match self.evaluate(&[b])?.and_then(|g| g.first().copied()) {
                Some(value) => fb = value,
                None => return Ok(b),
            }
        }
        Ok(b)
    }

    /// Several coordinates: multi-start Newton.
    pub(super) fn run_several_coordinates(&mut self) -> Result<(), Exhausted> {
        let n = self.dimension();
        let reference = self.clamped_origin();
        let centre: Vec<f64> = (0..n)
            .map(|i| 0.5 * (self.lower[i] + self.upper[i]))
            .collect();
        let samples = self.sample_starts();
        let mut sample_values = Vec::with_capacity(samples.len());
        for sample in &samples {
            if let Some(values) = self.evaluate(sample)? {
                sample_values.push(values);
            }
        }
        self.set_scale(&sample_values);

        let mut axis_roots = Vec::with_capacity(n);
        for axis in 0..n {
            axis_roots.push(self.axis_roots(axis, &reference)?);
        }
        // Products of the per-axis roots, enumerated lazily (mixed radix).
        let mut digits = vec![0usize; n];
        loop {
            let start: Vec<f64> = (0..n).map(|i| axis_roots[i][digits[i]]).collect();
            self.try_start(&start)?;
            let mut position = 0;
            while position < n {
                digits[position] += 1;
                if digits[position] < axis_roots[position].len() {
                    break;
                }
                digits[position] = 0;
                position += 1;
            }
            if position == n {
                break;
            }
        }
        self.try_start(&reference)?;
        self.try_start(&centre)?;
        for sample in &samples {
            self.try_start(sample)?;
        }

        let candidates: Vec<Vec<f64>> = self.roots.iter().map(|root| root.point.clone()).collect();
        for candidate in candidates {
            if self.is_continuum(&candidate)? {
                return self.settle_continuum();
            }
        }
        Ok(())
    }

    /// Newton from `start`; records the result if accepted.
    fn try_start(&mut self, start: &[f64]) -> Result<(), Exhausted> {
        if let Some((point, norm)) = self.newton(start)?
            && norm <= ACCEPT_TOLERANCE
        {
            self.add_root(point, norm)?;
        }
        Ok(())
    }

    /// Approximate roots of g_axis along coordinate `axis`, the others at
    /// `reference`: sign changes (interpolated) and small local minima of
    /// |g_axis|. `[reference]` when there are none (so products still exist).
    fn axis_roots(&mut self, axis: usize, reference: &[f64]) -> Result<Vec<f64>, Exhausted> {
        let (lo, hi) = (self.lower[axis], self.upper[axis]);
        let points = if hi > lo { AXIS_GRID_POINTS } else { 1 };
        let xs = linspace(lo, hi, points);
        let mut values: Vec<Option<f64>> = Vec::with_capacity(points);
        for &x in &xs {
            let mut point = reference.to_vec();
            point[axis] = x;
            values.push(self.evaluate(&point)?.and_then(|g| g.get(axis).copied()));
        }
        let threshold = AXIS_MINIMUM_TOLERANCE * self.scale[axis];
        let magnitude = |value: Option<f64>| value.map_or(f64::INFINITY, f64::abs);
        let mut roots = Vec::new();
        for i in 0..points {
            let Some(g) = values[i] else { continue };
            if let Some(Some(next)) = values.get(i + 1)
                && g * next < 0.0
            {
                roots.push(xs[i] + (xs[i + 1] - xs[i]) * g / (g - next));
            }
            let previous = if i > 0 {
                Some(magnitude(values[i - 1]))
            } else {
                None
            };
            let next = values.get(i + 1).map(|value| magnitude(*value));
            let is_minimum =
                previous.is_none_or(|p| g.abs() < p) && next.is_none_or(|n| g.abs() <= n);
            if is_minimum && g.abs() <= threshold {
                roots.push(xs[i]);
            }
        }
        roots.sort_by(f64::total_cmp);
        let width = self.width[axis];
        roots.dedup_by(|a, b| (*a - *b).abs() <= DEDUP_TOLERANCE * width);
        if roots.is_empty() {
            roots.push(reference[axis]);
        }
        Ok(roots)
    }

    /// Starts spread over the box: a tensor grid (endpoints included) when it
    /// has at least 3 points per coordinate, else a Halton sequence.
    fn sample_starts(&self) -> Vec<Vec<f64>> {
        let n = self.dimension();
        let mut per_axis = 1usize;
        while checked_power(per_axis + 1, n).is_some_and(|count| count <= SAMPLE_STARTS) {
            per_axis += 1;
        }
        if per_axis >= 3 {
            let axes: Vec<Vec<f64>> = (0..n)
                .map(|i| linspace(self.lower[i], self.upper[i], per_axis))
                .collect();
            let total = checked_power(per_axis, n).unwrap_or(0);
            (0..total)
                .map(|mut index| {
                    (0..n)
                        .map(|i| {
                            let value = axes[i][index % per_axis];
                            index /= per_axis;
                            value
                        })
                        .collect()
                })
                .collect()
        } else {
            let bases = first_primes(n);
            (1..=SAMPLE_STARTS)
                .map(|index| {
                    (0..n)
                        .map(|i| {
                            self.lower[i]
                                + (self.upper[i] - self.lower[i]) * halton(index, bases[i])
                        })
                        .collect()
                })
                .collect()
        }
    }

    /// Sorts, deduplicates and packages the result.
    pub(super) fn finish(mut self, truncated: bool) -> EquilibriumSearch {
        self.roots.sort_by(|a, b| lexicographic(&a.point, &b.point));
        let mut points: Vec<Vec<f64>> = Vec::with_capacity(self.roots.len());
        for root in &self.roots {
            if !points
                .iter()
                .any(|point| self.same_point(point, &root.point))
            {
                points.push(root.point.clone());
            }
        }
        EquilibriumSearch {
            points,
            truncated,
            not_isolated: self.not_isolated,
        }
    }
}
