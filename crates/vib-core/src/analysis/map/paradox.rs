//! The destabilisation paradox note (§3.10): where one axis is a damping
//! parameter (it appears in the dissipation function) whose grid holds 0,
//! the stability boundary on the other axis is extrapolated to vanishing
//! damping (a polynomial through the curve's three points of smallest
//! non-zero damping) and compared with the boundary found at zero damping.
//! Ziegler's pendulum: the flutter load tends to 41/28·k/l as the damping
//! vanishes, but is (7/2 − √2)·k/l = 2.086 k/l without damping.

use super::Axis;
use super::boundaries::BoundaryPoint;
use super::curves::Boundary;
use crate::analysis::study::PointLabel;

/// A relative difference above this is noted.
const PARADOX_THRESHOLD: f64 = 0.01;

/// The limit of a boundary as a damping parameter tends to 0 differs from
/// its value at 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Paradox {
    /// The damping parameter.
    pub damping: String,
    /// The other parameter.
    pub parameter: String,
    /// The boundary's stable side.
    pub from: PointLabel,
    /// Its unstable side.
    pub to: PointLabel,
    /// The limit (SI) as the damping tends to 0.
    pub limit: f64,
    /// The boundary at zero damping (SI), nearest the limit; `None` where
    /// the map has none there.
    pub at_zero: Option<f64>,
    /// `P = 1.4643 N`.
    pub limit_text: String,
    /// `P = 2.0858 N`.
    pub at_zero_text: Option<String>,
}

impl std::fmt::Display for Paradox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "as {} tends to 0 the {} → {} boundary tends to {}, ",
            self.damping,
            self.from.label(),
            self.to.label(),
            self.limit_text
        )?;
        match (&self.at_zero_text, self.at_zero) {
            (Some(text), Some(zero)) => {
                let change = 100.0 * (self.limit - zero).abs() / zero.abs().max(f64::MIN_POSITIVE);
                write!(
                    f,
                    "but at {} = 0 the stability boundary is at {text} ({} % apart)",
                    self.damping,
                    crate::analysis::format_number(change)
                )?;
            }
            _ => write!(
                f,
                "but at {} = 0 the map has no stability boundary there",
                self.damping
            )?,
        }
        write!(
            f,
            ": the destabilisation paradox (Ziegler): vanishing damping does not give the undamped boundary"
        )
    }
}

/// The value at 0 of the polynomial through `points` (x, y) (Lagrange).
fn extrapolate(points: &[(f64, f64)]) -> Option<f64> {
    let mut total = 0.0;
    for (k, &(xk, yk)) in points.iter().enumerate() {
        let mut weight = 1.0;
        for (m, &(xm, _)) in points.iter().enumerate() {
            if m != k {
                let d = xk - xm;
                if d == 0.0 {
                    return None;
                }
                weight *= (0.0 - xm) / d;
            }
        }
        total += weight * yk;
    }
    total.is_finite().then_some(total)
}

/// The paradox of the map, if there is one.
pub(crate) fn find(
    axes: &[Axis; 2],
    boundaries: &[Boundary],
    points: &[BoundaryPoint],
) -> Option<Paradox> {
    for d in 0..2 {
        let o = 1 - d;
        let (damping, other) = (axes.get(d)?, axes.get(o)?);
        if !damping.is_damping || !damping.values.contains(&0.0) {
            continue;
        }
        let coordinate = |p: &[f64; 2], axis: usize| p.get(axis).copied().unwrap_or(f64::NAN);
        // Boundaries at zero damping, crossed along the other parameter.
        let at_zero: Vec<f64> = points
            .iter()
            .filter(|p| p.edge.along == o)
            .filter(|p| {
                let value = if d == 0 { p.a } else { p.b };
                value == 0.0 && (p.first.is_unstable() != p.second.is_unstable())
            })
            .map(|p| if o == 0 { p.a } else { p.b })
            .collect();
        for boundary in boundaries {
            if !(boundary.from.is_stable() && boundary.to.is_unstable()) {
                continue;
            }
            let mut near: Vec<(f64, f64)> = boundary
                .points
                .iter()
                .map(|p| (coordinate(p, d), coordinate(p, o)))
                .filter(|(x, y)| *x != 0.0 && x.is_finite() && y.is_finite())
                .collect();
            near.sort_by(|a, b| a.0.abs().total_cmp(&b.0.abs()));
            near.dedup_by(|a, b| a.0 == b.0);
            near.truncate(3);
            if near.len() < 2 {
                continue;
            }
            let Some(limit) = extrapolate(&near) else {
                continue;
            };
            let (low, high) = other
                .values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                    (l.min(v), h.max(v))
                });
            if limit < low || limit > high {
                continue;
            }
            let zero = at_zero
                .iter()
                .copied()
                .min_by(|x, y| (x - limit).abs().total_cmp(&(y - limit).abs()));
            let differs = match zero {
                Some(z) => (limit - z).abs() > PARADOX_THRESHOLD * z.abs(),
                None => true,
            };
            if differs {
                return Some(Paradox {
                    damping: damping.name.clone(),
                    parameter: other.name.clone(),
                    from: boundary.from,
                    to: boundary.to,
                    limit,
                    at_zero: zero,
                    limit_text: other.value_text(limit),
                    at_zero_text: zero.map(|z| other.value_text(z)),
                });
            }
        }
    }
    None
}
