//! The backbone of a mode (spec §3.9): the family of free periodic motions
//! of the conservative equations that starts at linear mode K (Lyapunov's
//! centre theorem), followed in amplitude by pseudo-arclength continuation.
//!
//! Shooting unknowns: the state at a turning point of the leading
//! coordinate (its velocity is 0 there: the phase condition), the period T
//! and the unfolding dissipation ε (0 on the family); the equations are
//! z(T) = z(0). The amplitude of a coordinate is max |q_j − q0_j| over the
//! period, from the flow's states and the extremes between them.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::orbit::{OrbitKind, OrbitSystem, amplitude};
use super::{PeriodicError, stable_equilibrium};
use crate::analysis::Named;
use crate::mechanics::Derived;
use crate::mechanics::full_jacobian::{FullEquations, LeftOut};
use crate::model::Model;
use crate::numeric::continuation::{
    Continuation, ContinuationError, ContinuationOptions, Curve, Evaluation, Point, locate,
};
use crate::numeric::variational::FlowError;
use crate::symbolic::Backend;

/// One periodic motion of the family.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BackbonePoint {
    /// The leading coordinate's amplitude (SI).
    pub amplitude: f64,
    /// ω = 2π/T (rad/s).
    pub omega: f64,
    /// T (s).
    pub period: f64,
    /// ω/ω_n.
    pub ratio: f64,
    /// Every coordinate's amplitude max |q_j − q0_j| (SI).
    pub amplitudes: Named<f64>,
    /// The state [q, q'] at the turning point the orbit starts from (SI).
    #[serde(skip)]
    pub start: Vec<f64>,
}

/// Where the followed family stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BackboneEnd {
    /// At the amplitude asked for (`--to`).
    To,
    /// At the edge of the leading coordinate's range.
    Range,
    /// The orbits approach a saddle: the period grows without bound there.
    Separatrix,
    /// The period grows without bound, with no saddle near.
    UnboundedPeriod,
    /// The amplitude reaches a maximum along the family.
    Fold,
    /// The continuation could not go on (the last point is the last found).
    NoConvergence,
}

impl BackboneEnd {
    /// The JSON word.
    pub fn label(&self) -> &'static str {
        match self {
            BackboneEnd::To => "to",
            BackboneEnd::Range => "range",
            BackboneEnd::Separatrix => "separatrix",
            BackboneEnd::UnboundedPeriod => "unbounded_period",
            BackboneEnd::Fold => "fold",
            BackboneEnd::NoConvergence => "no_convergence",
        }
    }
}

/// `vib backbone` (spec §3.9, §4.1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Backbone {
    /// The mode followed (1-based).
    pub mode: usize,
    /// The equilibrium (SI).
    pub equilibrium: Named<f64>,
    /// ω_n of the linear mode (rad/s).
    pub omega_n: f64,
    /// The family, by increasing amplitude.
    pub points: Vec<BackbonePoint>,
    /// Where it stops.
    pub end: BackboneEnd,
    /// The leading coordinate (index).
    #[serde(skip)]
    pub lead: usize,
    /// What the conservative part leaves out of the model.
    #[serde(skip)]
    pub left_out: Vec<LeftOut>,
}

/// A ratio of period to linear period past which the period counts as unbounded.
const UNBOUNDED_PERIOD: f64 = 4.0;
/// The most points of one family.
const MAX_POINTS: usize = 2_000;

/// The linear mode `mode` (1-based) at the first stable equilibrium:
/// ω_n, its shape, the analysis and the equilibrium's index.
fn linear_mode(
    model: &Model,
    derived: &mut Derived,
    mode: usize,
) -> Result<(f64, Vec<f64>, crate::analysis::Analysis, usize), PeriodicError> {
    let analysis = crate::analysis::analyze_derived(model, derived, &[])?;
    let (index, equilibrium) = stable_equilibrium(&analysis.equilibria).ok_or(
        PeriodicError::NoStableEquilibrium("no family of free periodic motions starts there"),
    )?;
    let modes: Vec<(f64, Vec<f64>)> = equilibrium
        .modes
        .iter()
        .filter(|m| m.phase.is_none())
        .filter_map(|m| {
            let w = m.omega_n.filter(|w| *w > 0.0)?;
            Some((w, m.shape.iter().map(|(_, v)| *v).collect()))
        })
        .collect();
    let (omega_n, shape) = mode
        .checked_sub(1)
        .and_then(|k| modes.get(k))
        .cloned()
        .ok_or(PeriodicError::NoSuchMode {
            mode,
            modes: modes.len(),
        })?;
    Ok((omega_n, shape, analysis, index))
}

/// The coordinate that leads mode `mode`'s shape (the unit of `--to`).
pub fn leading_coordinate(
    model: &Model,
    derived: &mut Derived,
    mode: usize,
) -> Result<usize, PeriodicError> {
    let (_, shape, _, _) = linear_mode(model, derived, mode)?;
    Ok(leading(&shape))
}

/// The backbone of mode `mode` (1-based) of a model, to amplitude `to`
/// (SI) or the leading coordinate's range.
pub fn backbone(
    model: &Model,
    derived: &mut Derived,
    mode: usize,
    to: Option<f64>,
) -> Result<Backbone, PeriodicError> {
    let (omega_n, shape, analysis, index) = linear_mode(model, derived, mode)?;
    let (mut equations, left_out) = FullEquations::conservative(derived, Backend::Native)?;
    if equations.time_dependent {
        return Err(PeriodicError::TimeInEnergies);
    }
    let centre = analysis.equilibria[index].values.clone();
    let lead = leading(&shape);
    let saddles: Vec<Vec<f64>> = analysis
        .equilibria
        .iter()
        .enumerate()
        .filter(|(k, e)| *k != index && !e.requested)
        .map(|(_, e)| e.values.clone())
        .collect();
    let (target, end) = match to {
        Some(a) => (a, BackboneEnd::To),
        None => {
            let (lo, hi) = model
                .coords
                .get(lead)
                .map(|c| c.range)
                .unwrap_or((0.0, 0.0));
            let c = centre.get(lead).copied().unwrap_or(0.0);
            ((hi - c).min(c - lo), BackboneEnd::Range)
        }
    };
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let family = Family {
        mode,
        omega_n,
        shape: &shape,
        centre: &centre,
        names: &names,
        saddles: &saddles,
    };
    let mut result = family.follow(&mut equations, target, end, None)?;
    result.left_out = left_out;
    Ok(result)
}

/// The coordinate with the largest |shape| component (the first of equals).
pub(crate) fn leading(shape: &[f64]) -> usize {
    shape
        .iter()
        .enumerate()
        .fold((0, 0.0f64), |(k, best), (j, v)| {
            if v.abs() > best {
                (j, v.abs())
            } else {
                (k, best)
            }
        })
        .0
}

/// A mode's family of free periodic motions about an equilibrium.
pub struct Family<'a> {
    /// The mode's number (1-based), for the result.
    pub mode: usize,
    /// Its linear natural frequency.
    pub omega_n: f64,
    /// Its linear shape, in coordinate order.
    pub shape: &'a [f64],
    /// The equilibrium.
    pub centre: &'a [f64],
    /// The coordinates' names.
    pub names: &'a [String],
    /// The other equilibria (saddles a family may end at).
    pub saddles: &'a [Vec<f64>],
}

/// Follows the family of `family` in `equations` (their conservative part)
/// to the leading coordinate's amplitude `target`.
pub fn backbone_of(
    equations: &mut FullEquations,
    family: &Family,
    target: f64,
) -> Result<Backbone, PeriodicError> {
    family.follow(equations, target, BackboneEnd::To, None)
}

/// The orbit of `family` whose energy `energy(state)` (of its start
/// [q, q'] in SI) reaches `level`, followed from the linear mode with
/// `scale` an estimate of the leading coordinate's amplitude there; None
/// where the family ends first or passes five times `scale`.
pub fn orbit_at_energy(
    equations: &mut FullEquations,
    family: &Family,
    scale: f64,
    energy: &mut dyn FnMut(&[f64]) -> f64,
    level: f64,
) -> Option<BackbonePoint> {
    let result = family
        .follow(equations, scale, BackboneEnd::To, Some((energy, level)))
        .ok()?;
    (result.end == BackboneEnd::To)
        .then(|| result.points.last().cloned())
        .flatten()
}

/// The energy level a family is followed to, with the energy of a start.
type EnergyStop<'f> = (&'f mut dyn FnMut(&[f64]) -> f64, f64);

/// An energy-stopped family may overshoot its amplitude estimate by this
/// factor before it is given up.
const ENERGY_REACH: f64 = 5.0;
/// The most points of an energy-stopped family (`analyze`'s period check).
const ENERGY_POINTS: usize = 200;

#[derive(Debug, Clone)]
struct FreeData {
    period: f64,
    amplitudes: Vec<f64>,
    start: Vec<f64>,
}

/// The shooting problem of the free family as a curve.
struct FreeCurve<'s, 'e> {
    system: &'s mut OrbitSystem<'e>,
    lead: usize,
    centre: Vec<f64>,
}

impl FreeCurve<'_, '_> {
    /// The augmented initial state of the unknowns.
    fn state(&self, x: &DVector<f64>) -> Vec<f64> {
        let n = self.system.n();
        let mut z = Vec::with_capacity(2 * n + 2);
        z.extend(x.iter().take(n));
        let mut k = n;
        for j in 0..n {
            if j == self.lead {
                z.push(0.0);
            } else {
                z.push(x[k]);
                k += 1;
            }
        }
        z.push(x[2 * n - 1]);
        z.push(x[2 * n]);
        z
    }

    /// The index in the augmented state of each unknown.
    fn column(&self, c: usize) -> usize {
        let n = self.system.n();
        if c < n {
            c
        } else if c < 2 * n - 1 {
            let k = c - n;
            n + if k >= self.lead { k + 1 } else { k }
        } else {
            c + 1
        }
    }
}

impl Curve for FreeCurve<'_, '_> {
    type Error = FlowError;
    type Data = FreeData;

    fn unknowns(&self) -> usize {
        2 * self.system.n() + 1
    }

    fn evaluate(&mut self, x: &DVector<f64>) -> Result<Evaluation<FreeData>, FlowError> {
        let n = self.system.n();
        let z = self.state(x);
        let flow = self.system.period(&z)?;
        let residual = DVector::from_iterator(2 * n, (0..2 * n).map(|i| flow.end[i] - z[i]));
        let mut jacobian = DMatrix::zeros(2 * n, 2 * n + 1);
        for c in 0..2 * n + 1 {
            let zc = self.column(c);
            for i in 0..2 * n {
                jacobian[(i, c)] = flow.sensitivity[(i, zc)] - if i == zc { 1.0 } else { 0.0 };
            }
        }
        let mut amplitudes = Vec::with_capacity(n);
        for j in 0..n {
            amplitudes.push(amplitude(self.system, &flow.states, j, self.centre[j])?);
        }
        Ok(Evaluation {
            residual,
            jacobian,
            data: FreeData {
                period: self.system.factors[0] * z[2 * n],
                amplitudes,
                start: z[..2 * n].to_vec(),
            },
        })
    }
}

impl Family<'_> {
    /// Follows the family to the leading amplitude `target`, or with
    /// `energy` to that energy level (`target` then the amplitude's
    /// estimate, which scales the unknowns).
    fn follow(
        &self,
        equations: &mut FullEquations,
        target: f64,
        end_at_target: BackboneEnd,
        mut energy: Option<EnergyStop>,
    ) -> Result<Backbone, PeriodicError> {
        if !(target > 0.0 && target.is_finite()) {
            return Err(PeriodicError::BadTarget);
        }
        let n = self.centre.len();
        let lead = leading(self.shape);
        let linear_period = 2.0 * std::f64::consts::PI / self.omega_n;
        let scale = target;
        let mut system = OrbitSystem::new(
            equations,
            OrbitKind::Free,
            [linear_period / scale, self.omega_n / scale],
        );
        let mut curve = FreeCurve {
            system: &mut system,
            lead,
            centre: self.centre.to_vec(),
        };
        let start = 0.01 * target;
        let lead_shape = self.shape.get(lead).copied().unwrap_or(1.0);
        let mut x0 = DVector::zeros(2 * n + 1);
        for j in 0..n {
            x0[j] = self.centre[j] + start * self.shape[j] / lead_shape;
        }
        x0[2 * n - 1] = scale;
        let mut options = ContinuationOptions::new(2 * n + 1);
        for (c, s) in options.scale.iter_mut().enumerate() {
            *s = if c >= n && c < 2 * n - 1 {
                scale * self.omega_n
            } else {
                scale
            };
        }
        options.initial_step = 0.05;
        options.max_step = 0.1;
        options.min_step = 1e-8;
        options.tolerance = 1e-10;
        options.residual_tolerance = 1e-6 * scale * self.omega_n.max(1.0);
        let mut direction = DVector::zeros(2 * n + 1);
        direction[lead] = 1.0;
        let mut continuation = Continuation::start(&mut curve, options.clone(), &x0, &direction)
            .map_err(start_error)?;
        let mut points = vec![continuation.last().clone()];
        let max_points = if energy.is_some() {
            ENERGY_POINTS
        } else {
            MAX_POINTS
        };
        let end = loop {
            if points.len() >= max_points {
                break BackboneEnd::NoConvergence;
            }
            let previous = continuation.last().clone();
            let point = match continuation.advance() {
                Ok(p) => p,
                Err(ContinuationError::Curve(_)) | Err(ContinuationError::NoConvergence { .. }) => {
                    break self.unbounded(&previous, linear_period, false);
                }
                Err(_) => break BackboneEnd::NoConvergence,
            };
            if point.tangent[lead] <= 0.0 {
                let fold = locate(continuation.curve(), &options, &previous, &point, |p| {
                    p.tangent[lead]
                })?;
                points.push(fold);
                break BackboneEnd::Fold;
            }
            if let Some((energy_of, level)) = energy.as_mut() {
                if energy_of(&point.data.start) >= *level {
                    let last = locate(continuation.curve(), &options, &previous, &point, |p| {
                        energy_of(&p.data.start) - *level
                    })?;
                    points.push(last);
                    break end_at_target;
                }
                if point.data.amplitudes[lead] > ENERGY_REACH * target {
                    points.push(point);
                    break BackboneEnd::NoConvergence;
                }
            } else if point.data.amplitudes[lead] >= target {
                let last = locate(continuation.curve(), &options, &previous, &point, |p| {
                    p.data.amplitudes[lead] - target
                })?;
                points.push(last);
                break end_at_target;
            }
            if point.data.period > UNBOUNDED_PERIOD * linear_period {
                points.push(point.clone());
                break self.unbounded(&point, linear_period, true);
            }
            points.push(point);
        };
        Ok(Backbone {
            mode: self.mode,
            equilibrium: self
                .names
                .iter()
                .cloned()
                .zip(self.centre.iter().copied())
                .collect(),
            omega_n: self.omega_n,
            points: points
                .iter()
                .map(|p| self.backbone_point(p, lead, linear_period))
                .collect(),
            end,
            lead,
            left_out: Vec::new(),
        })
    }

    fn backbone_point(
        &self,
        p: &Point<FreeData>,
        lead: usize,
        linear_period: f64,
    ) -> BackbonePoint {
        let period = p.data.period;
        BackbonePoint {
            amplitude: p.data.amplitudes.get(lead).copied().unwrap_or(f64::NAN),
            omega: 2.0 * std::f64::consts::PI / period,
            period,
            ratio: linear_period / period,
            amplitudes: self
                .names
                .iter()
                .cloned()
                .zip(p.data.amplitudes.iter().copied())
                .collect(),
            start: p.data.start.clone(),
        }
    }

    /// Why the family stopped with its period growing: a saddle within
    /// reach of the last orbit's amplitude makes it a separatrix.
    fn unbounded(&self, last: &Point<FreeData>, linear_period: f64, grown: bool) -> BackboneEnd {
        if !grown && last.data.period < 2.0 * linear_period {
            return BackboneEnd::NoConvergence;
        }
        let lead = leading(self.shape);
        let reach = last.data.amplitudes.get(lead).copied().unwrap_or(0.0);
        let near = self.saddles.iter().any(|s| {
            let distance = (s[lead] - self.centre[lead]).abs();
            distance > 0.0 && distance <= 1.25 * reach
        });
        if near {
            BackboneEnd::Separatrix
        } else {
            BackboneEnd::UnboundedPeriod
        }
    }
}

/// The period of the free orbit of a one-coordinate model through the
/// turning point `turning` (at rest there), by Newton from the linear
/// period; None where it does not converge.
pub fn period_through(
    equations: &mut FullEquations,
    centre: f64,
    turning: f64,
    omega_n: f64,
) -> Option<f64> {
    if equations.n() != 1 || omega_n.is_nan() || omega_n <= 0.0 {
        return None;
    }
    let linear_period = 2.0 * std::f64::consts::PI / omega_n;
    let scale = (turning - centre).abs();
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let mut system = OrbitSystem::new(
        equations,
        OrbitKind::Free,
        [linear_period / scale, omega_n / scale],
    );
    let mut curve = FreeCurve {
        system: &mut system,
        lead: 0,
        centre: vec![centre],
    };
    let x0 = DVector::from_vec(vec![turning, scale, 0.0]);
    let mut options = ContinuationOptions::new(3);
    options.scale = vec![scale; 3];
    options.tolerance = 1e-10;
    options.residual_tolerance = 1e-6 * scale * omega_n.max(1.0);
    let direction = DVector::from_vec(vec![1.0, 0.0, 0.0]);
    let continuation = Continuation::start(&mut curve, options, &x0, &direction).ok()?;
    let period = continuation.last().data.period;
    (period > 0.0 && period.is_finite()).then_some(period)
}

fn start_error(e: ContinuationError<FlowError>) -> PeriodicError {
    PeriodicError::Start(e.to_string())
}
