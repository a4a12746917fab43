//! The search for equilibria (spec §3.2): the roots of
//! `g(q) = ∂(V − T0)/∂q − Q(q, 0)` inside a box of coordinate ranges,
//! endpoints included. One coordinate: a fine grid, Brent on every sign
//! change and Newton from every local minimum of |g| (double roots, roots on
//! an endpoint). Several: damped, box-clipped Newton from the products of the
//! per-axis roots and from a grid of starts. A continuum of equilibria (a
//! coordinate with no restoring force) is reported as one point.
//!
//! The search itself (Newton, Brent, the continuum probe) is [`search`].

mod search;
#[cfg(test)]
mod tests;

use super::MAX_EIGEN_ITERATIONS;

/// A budget of residual + Jacobian evaluations that suits models of a few
/// coordinates with cheap closures.
pub const DEFAULT_BUDGET: usize = 200_000;

/// Grid points of the one-coordinate search (endpoints included).
const LINE_GRID_POINTS: usize = 2001;

/// Grid points of each per-axis scan that seeds the multi-coordinate search.
const AXIS_GRID_POINTS: usize = 201;

/// Number of grid (or Halton) starts of the multi-coordinate search.
const SAMPLE_STARTS: usize = 256;

/// A point is an equilibrium when every |g_i| ≤ this × the typical |g_i|.
const ACCEPT_TOLERANCE: f64 = 1e-9;

/// An axis local minimum of |g_i| below this × typical seeds a start.
const AXIS_MINIMUM_TOLERANCE: f64 = 1e-3;

/// Points closer than this × range width (every coordinate) are one point.
const DEDUP_TOLERANCE: f64 = 1e-8;

/// Components within this × range width of 0 or an endpoint are snapped to it
/// when the residual stays accepted.
const SNAP_TOLERANCE: f64 = 1e-10;

/// Newton iterations per start (polishing included).
const NEWTON_ITERATIONS: usize = 100;

/// Step halvings of Newton's line search.
const LINE_SEARCH_HALVINGS: usize = 12;

/// Largest Newton step, as a fraction of each range width.
const MAX_STEP_FRACTION: f64 = 0.5;

/// Relative singular-value cutoff of the pseudo-inverse Newton step.
const SINGULAR_CUTOFF: f64 = 1e-12;

/// The Jacobian is singular when σ_min ≤ this × σ_max (scaled).
const SINGULAR_JACOBIAN: f64 = 1e-8;

/// Distances (fractions of range width) probed along a null direction.
const NULL_PROBES: [f64; 4] = [0.01, -0.01, 0.1, -0.1];

/// One-coordinate grid values at most this × max|g| count as zero when
/// looking for a continuum.
const CONTINUUM_ZERO: f64 = 1e-12;

/// A run of zero grid values over at least this fraction of the grid is a
/// continuum of equilibria.
const CONTINUUM_FRACTION: usize = 20;

/// The outcome of [`find_equilibria`].
#[derive(Debug, Clone, PartialEq)]
pub struct EquilibriumSearch {
    /// Equilibria, sorted lexicographically, deduplicated, Newton-polished.
    pub points: Vec<Vec<f64>>,
    /// The evaluation budget ran out before the search was complete.
    pub truncated: bool,
    /// The equilibria are not isolated; `points` then holds one point, the
    /// origin if it is in range, else an equilibrium nearest to it.
    pub not_isolated: bool,
}

/// Finds the equilibria in the box `ranges` (one `(lo, hi)` per coordinate).
///
/// `residual(q, g)` writes g(q) and returns false where it is not finite;
/// `jacobian(q, j)` writes ∂g/∂q row-major (n×n) likewise. `budget` bounds
/// the number of calls of both together; when it runs out the points found
/// so far are returned with `truncated` set. A range with a non-finite bound
/// gives an empty result; reversed bounds are swapped.
pub fn find_equilibria(
    ranges: &[(f64, f64)],
    residual: &mut dyn FnMut(&[f64], &mut [f64]) -> bool,
    jacobian: &mut dyn FnMut(&[f64], &mut [f64]) -> bool,
    budget: usize,
) -> EquilibriumSearch {
    let empty = EquilibriumSearch {
        points: Vec::new(),
        truncated: false,
        not_isolated: false,
    };
    if ranges.is_empty()
        || ranges
            .iter()
            .any(|(lo, hi)| !lo.is_finite() || !hi.is_finite())
    {
        return empty;
    }
    let mut search = Search::new(ranges, residual, jacobian, budget);
    let outcome = if ranges.len() == 1 {
        search.run_one_coordinate()
    } else {
        search.run_several_coordinates()
    };
    let truncated = outcome.is_err();
    search.finish(truncated)
}

/// The evaluation budget ran out.
#[derive(Debug, Clone, Copy)]
struct Exhausted;

/// An accepted equilibrium and its scaled residual norm.
#[derive(Debug, Clone)]
struct Root {
    point: Vec<f64>,
    norm: f64,
}

/// State of one search.
struct Search<'a> {
    residual: &'a mut dyn FnMut(&[f64], &mut [f64]) -> bool,
    jacobian: &'a mut dyn FnMut(&[f64], &mut [f64]) -> bool,
    budget: usize,
    used: usize,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// Range widths, 1 for a degenerate range (used only for scaling).
    width: Vec<f64>,
    /// Typical |g_i|, from samples.
    scale: Vec<f64>,
    roots: Vec<Root>,
    not_isolated: bool,
}

/// `count` evenly spaced points from `lo` to `hi`, both included.
fn linspace(lo: f64, hi: f64, count: usize) -> Vec<f64> {
    match count {
        0 => Vec::new(),
        1 => vec![lo],
        _ => (0..count)
            .map(|i| {
                if i + 1 == count {
                    hi
                } else {
                    lo + (hi - lo) * (i as f64 / (count - 1) as f64)
                }
            })
            .collect(),
    }
}

/// Length of the longest run of consecutive finite values satisfying `test`.
fn longest_run(values: &[Option<f64>], test: impl Fn(f64) -> bool) -> usize {
    let mut longest = 0;
    let mut current = 0;
    for value in values {
        if value.is_some_and(&test) {
            current += 1;
            longest = longest.max(current);
        } else {
            current = 0;
        }
    }
    longest
}

fn distance_sq(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn lexicographic(a: &[f64], b: &[f64]) -> std::cmp::Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.total_cmp(y))
        .find(|ordering| ordering.is_ne())
        .unwrap_or(std::cmp::Ordering::Equal)
}

fn checked_power(base: usize, exponent: usize) -> Option<usize> {
    u32::try_from(exponent)
        .ok()
        .and_then(|exponent| base.checked_pow(exponent))
}

/// The `index`-th element of the van der Corput sequence in `base`.
fn halton(mut index: usize, base: usize) -> f64 {
    let mut result = 0.0;
    let mut fraction = 1.0;
    while index > 0 {
        fraction /= base as f64;
        result += fraction * (index % base) as f64;
        index /= base;
    }
    result
}

fn first_primes(count: usize) -> Vec<usize> {
    let mut primes: Vec<usize> = Vec::with_capacity(count);
    let mut candidate = 2;
    while primes.len() < count {
        if primes.iter().all(|prime| candidate % prime != 0) {
            primes.push(candidate);
        }
        candidate += 1;
    }
    primes
}
