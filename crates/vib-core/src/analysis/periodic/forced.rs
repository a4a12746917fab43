//! The nonlinear forced response (spec §3.9, `vib frf --nonlinear`): the
//! periodic steady states of period 2π/Ω of the full equations under the
//! model's own harmonic forcing, from the linear steady state at the first
//! frequency, continued in Ω by pseudo-arclength through folds. Each orbit
//! gets its Floquet multipliers (the eigenvalues of the monodromy matrix,
//! which the shooting Jacobian already holds); folds (Ω's tangent through
//! 0), period doubling (det(Φ + I) through 0) and Neimark–Sacker points
//! (a complex pair through the unit circle: Π_{i<j}(μ_i μ_j − 1) through
//! 0) are located on the curve, and the folds give the jump frequencies.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

use super::backbone::{Backbone, Family, backbone_of};
use super::orbit::{OrbitKind, OrbitSystem, amplitude, first_harmonic};
use super::{PeriodicError, stable_equilibrium};
use crate::analysis::{ComplexValue, Named};
use crate::mechanics::Derived;
use crate::mechanics::full_jacobian::FullEquations;
use crate::model::Model;
use crate::numeric::continuation::{
    Continuation, ContinuationError, ContinuationOptions, Curve, Evaluation, Point, locate,
};
use crate::numeric::eigen::eigensystem;
use crate::numeric::variational::{Flow, FlowError};
use crate::symbolic::Backend;

/// The stability of a periodic orbit from its multipliers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OrbitStability {
    /// Every |μ| ≤ 1 (within 1e-7).
    Stable,
    /// Some |μ| > 1.
    Unstable,
}

/// What kind of point of the branch a point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointKind {
    /// A point of the continuation.
    Regular,
    /// A located fold.
    Fold,
    /// A located period doubling or Neimark–Sacker point.
    Bifurcation,
    /// The first or last point.
    End,
}

/// One periodic steady state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponsePoint {
    /// Ω (rad/s; the parameter's SI value).
    pub omega: f64,
    /// max |q_j − q0_j| over the period, per coordinate (SI).
    pub amplitude: Named<f64>,
    /// The first harmonic's amplitude and phase lag (rad, in [0, 2π)) per coordinate.
    pub harmonic: Named<[f64; 2]>,
    /// The Floquet multipliers.
    pub multipliers: Vec<ComplexValue>,
    /// Stable or unstable.
    pub stability: OrbitStability,
    /// What kind of point.
    #[serde(skip)]
    pub kind: PointKind,
}

/// A continuous curve of steady states.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseBranch {
    /// Its points, in the order followed.
    pub points: Vec<ResponsePoint>,
}

/// A fold (a real multiplier through +1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fold {
    /// Ω at the fold.
    pub omega: f64,
    /// The amplitudes there.
    pub amplitude: Named<f64>,
}

/// Which way a jump goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum JumpDirection {
    /// To a larger amplitude (sweeping down, at the lower fold).
    Up,
    /// To a smaller amplitude (sweeping up, at the upper fold).
    Down,
}

/// A jump of the response at a fold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Jump {
    /// Up or down.
    pub direction: JumpDirection,
    /// The fold's Ω.
    pub omega: f64,
    /// The amplitudes at the fold.
    pub from: Named<f64>,
    /// The amplitudes of the stable orbit jumped to.
    pub to: Named<f64>,
    /// True when the fold is reached sweeping Ω up.
    #[serde(skip)]
    pub sweeping_up: bool,
}

/// A bifurcation other than a fold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BifurcationKind {
    /// A real multiplier through −1.
    PeriodDoubling,
    /// A complex pair through the unit circle.
    NeimarkSacker,
}

/// A located bifurcation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bifurcation {
    /// Which.
    pub kind: BifurcationKind,
    /// Ω there.
    pub omega: f64,
    /// The amplitudes there.
    pub amplitude: Named<f64>,
}

/// Why the branch stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResponseEnd {
    /// At STOP.
    Stop,
    /// The branch turned back past START.
    TurnedBack,
    /// The continuation could not go on.
    NoConvergence,
    /// The point budget ran out.
    Budget,
    /// At the first fold (a check that follows one sweep direction only:
    /// [`Limits::first_fold_ends`]).
    Fold,
}

/// `vib frf --nonlinear` (spec §3.9).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NonlinearResponse {
    /// The swept parameter.
    pub parameter: String,
    /// The branches followed.
    pub branches: Vec<ResponseBranch>,
    /// The folds.
    pub folds: Vec<Fold>,
    /// The jumps at the folds.
    pub jumps: Vec<Jump>,
    /// Period doubling and Neimark–Sacker points.
    pub bifurcations: Vec<Bifurcation>,
    /// Ranges of Ω between two Neimark–Sacker points: no stable periodic response.
    #[serde(skip)]
    pub quasi_periodic: Vec<(f64, f64)>,
    /// The equilibrium (SI).
    #[serde(skip)]
    pub equilibrium: Vec<f64>,
    /// The coordinates' names.
    #[serde(skip)]
    pub names: Vec<String>,
    /// The linear response |X_j| on a fine grid of Ω.
    #[serde(skip)]
    pub linear: Vec<(f64, Vec<f64>)>,
    /// The backbones of the modes in range (of the unforced, undamped model).
    #[serde(skip)]
    pub backbones: Vec<Backbone>,
    /// Why the branch stops.
    #[serde(skip)]
    pub end: ResponseEnd,
    /// The sweep's START and STOP.
    #[serde(skip)]
    pub range: (f64, f64),
}

/// The tolerance on |μ| = 1.
const UNIT_CIRCLE: f64 = 1e-7;

#[derive(Debug, Clone)]
struct ForcedData {
    omega: f64,
    amplitudes: Vec<f64>,
    harmonics: Vec<Complex64>,
    multipliers: Vec<Complex64>,
}

impl ForcedData {
    fn stability(&self) -> OrbitStability {
        if self
            .multipliers
            .iter()
            .all(|m| m.norm() <= 1.0 + UNIT_CIRCLE)
        {
            OrbitStability::Stable
        } else {
            OrbitStability::Unstable
        }
    }

    /// det(Φ + I) = Π(1 + μ): through 0 where a real μ passes −1.
    fn period_doubling_test(&self) -> f64 {
        self.multipliers
            .iter()
            .fold(Complex64::new(1.0, 0.0), |p, m| p * (1.0 + m))
            .re
    }

    /// Π_{i<j}(μ_i μ_j − 1): through 0 where a complex pair crosses |μ| = 1
    /// (or a real pair has product 1, a neutral saddle: checked apart).
    fn neimark_sacker_test(&self) -> f64 {
        let m = &self.multipliers;
        let mut p = Complex64::new(1.0, 0.0);
        for i in 0..m.len() {
            for j in i + 1..m.len() {
                p *= m[i] * m[j] - 1.0;
            }
        }
        p.re
    }

    /// A complex pair on the unit circle.
    fn has_complex_pair_on_circle(&self) -> bool {
        self.multipliers
            .iter()
            .any(|m| m.im.abs() > 1e-6 * m.norm() && (m.norm() - 1.0).abs() < 1e-4)
    }
}

/// The shooting problem of the forced orbit as a curve in (y0, Ω).
struct ForcedCurve<'s, 'e> {
    system: &'s mut OrbitSystem<'e>,
    centre: Vec<f64>,
    /// The last evaluation's start and flow, for [`Curve::confirm`]: the
    /// iterates' flows are single passes, the converged one is checked.
    last: Option<(Vec<f64>, Flow)>,
}

impl Curve for ForcedCurve<'_, '_> {
    type Error = FlowError;
    type Data = ForcedData;

    fn unknowns(&self) -> usize {
        2 * self.system.n() + 1
    }

    fn evaluate(&mut self, x: &DVector<f64>) -> Result<Evaluation<ForcedData>, FlowError> {
        let n = self.system.n();
        let z: Vec<f64> = x.iter().copied().collect();
        let omega = self.system.factors[0] * z[2 * n];
        if !(omega > 0.0 && omega.is_finite()) {
            return Err(FlowError::Invalid("the frequency left the positive axis"));
        }
        let flow = self.system.period_unchecked(&z)?;
        let residual = DVector::from_iterator(2 * n, (0..2 * n).map(|i| flow.end[i] - z[i]));
        let mut jacobian = flow.sensitivity.rows(0, 2 * n).into_owned();
        for i in 0..2 * n {
            jacobian[(i, i)] -= 1.0;
        }
        let monodromy: DMatrix<f64> = flow.sensitivity.view((0, 0), (2 * n, 2 * n)).into_owned();
        let multipliers = eigensystem(&monodromy)
            .map(|e| e.values)
            .unwrap_or_else(|_| vec![Complex64::new(f64::NAN, 0.0); 2 * n]);
        let mut amplitudes = Vec::with_capacity(n);
        let mut harmonics = Vec::with_capacity(n);
        for j in 0..n {
            amplitudes.push(amplitude(self.system, &flow.states, j, self.centre[j])?);
            harmonics.push(first_harmonic(&flow.states, j));
        }
        self.last = Some((z, flow));
        Ok(Evaluation {
            residual,
            jacobian,
            data: ForcedData {
                omega,
                amplitudes,
                harmonics,
                multipliers,
            },
        })
    }

    fn confirm(&mut self) -> Result<bool, FlowError> {
        match self.last.take() {
            Some((z, flow)) => self.system.period_accurate(&z, &flow),
            None => Ok(true),
        }
    }
}

/// The linearisation at the equilibrium and the forcing's first harmonic,
/// both from the compiled full equations.
struct Linear<'e> {
    equations: &'e mut FullEquations,
    centre: Vec<f64>,
}

impl Linear<'_> {
    /// (K − Ω²M + iΩC)⁻¹ F and F at Ω.
    fn response(&mut self, omega: f64) -> Result<(Vec<Complex64>, Vec<Complex64>), PeriodicError> {
        let n = self.centre.len();
        let zero = vec![0.0; n];
        let period = 2.0 * std::f64::consts::PI / omega;
        let mut motion = vec![0.0; n * n + n];
        let mut derivatives = vec![0.0; 2 * n * n + 2 * n];
        const SAMPLES: usize = 64;
        let mut force = vec![Complex64::new(0.0, 0.0); n];
        let mut stiffness_first: Option<Vec<f64>> = None;
        for k in 0..SAMPLES {
            let t = period * k as f64 / SAMPLES as f64;
            self.equations
                .motion(t, &self.centre, &zero, omega, &mut motion);
            let angle = -omega * t;
            for i in 0..n {
                force[i] +=
                    Complex64::from_polar(motion[n * n + i], angle) * (2.0 / SAMPLES as f64);
            }
            if k % 16 == 0 {
                self.equations
                    .derivatives(t, &self.centre, &zero, &zero, omega, &mut derivatives);
                let stiffness = derivatives[..2 * n * n].to_vec();
                match &stiffness_first {
                    None => stiffness_first = Some(stiffness),
                    Some(first) => {
                        let size = first.iter().fold(0.0f64, |s, v| s.max(v.abs()));
                        let change = first
                            .iter()
                            .zip(&stiffness)
                            .fold(0.0f64, |s, (a, b)| s.max((a - b).abs()));
                        if change > 1e-9 * size.max(f64::MIN_POSITIVE) {
                            return Err(PeriodicError::Parametric);
                        }
                    }
                }
            }
        }
        self.equations
            .motion(0.0, &self.centre, &zero, omega, &mut motion);
        self.equations
            .derivatives(0.0, &self.centre, &zero, &zero, omega, &mut derivatives);
        let nn = n * n;
        let dynamic = DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(
                derivatives[i * n + j] - omega * omega * motion[i * n + j],
                omega * derivatives[nn + i * n + j],
            )
        });
        let x = dynamic
            .lu()
            .solve(&DVector::from_column_slice(&force))
            .filter(|x| x.iter().all(|v| v.re.is_finite() && v.im.is_finite()))
            .ok_or(PeriodicError::SingularStart)?;
        Ok((x.iter().copied().collect(), force))
    }
}

/// The phase lag of X behind the largest component of F, in [0, 2π).
fn phase_lag(force: &[Complex64], x: Complex64) -> f64 {
    let reference = force
        .iter()
        .fold((0.0f64, 0.0f64), |(best, arg), f| {
            if f.norm() > best {
                (f.norm(), f.arg())
            } else {
                (best, arg)
            }
        })
        .1;
    let lag = (reference - x.arg()).rem_euclid(2.0 * std::f64::consts::PI);
    if lag >= 2.0 * std::f64::consts::PI {
        0.0
    } else {
        lag
    }
}

fn named<T: Clone>(names: &[String], values: &[T]) -> Named<T> {
    names.iter().cloned().zip(values.iter().cloned()).collect()
}

/// The nonlinear forced response with parameter `parameter` (by index;
/// Ω = its value) from `start` to `stop` (SI), printed points at most
/// `step` apart in Ω.
pub fn nonlinear_response(
    model: &Model,
    derived: &mut Derived,
    parameter: usize,
    start: f64,
    stop: f64,
    step: f64,
) -> Result<NonlinearResponse, PeriodicError> {
    response(
        model,
        derived,
        parameter,
        (start, stop, step),
        true,
        None,
        None,
    )
}

/// As [`nonlinear_response`] without the plot's overlays (the linear
/// curve and the backbones, left empty), which only the plot draws: for
/// text and JSON output, which are the same, bit for bit.
pub fn nonlinear_response_without_overlays(
    model: &Model,
    derived: &mut Derived,
    parameter: usize,
    start: f64,
    stop: f64,
    step: f64,
) -> Result<NonlinearResponse, PeriodicError> {
    response(
        model,
        derived,
        parameter,
        (start, stop, step),
        false,
        None,
        None,
    )
}

/// Bounds on a response followed for a check rather than printed
/// (`analyze`'s steady-state check): at most `points` orbits, and, with
/// `first_fold_ends`, the branch ends at its first fold (where a slow
/// sweep would jump) and is not sought from lower frequencies when Newton
/// fails at START.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub(crate) points: usize,
    pub(crate) first_fold_ends: bool,
}

/// The stable equilibrium a response starts from, its oscillating modes
/// (ω_n, shape) and the other equilibria.
pub(crate) struct StartPoint {
    pub(crate) centre: Vec<f64>,
    pub(crate) oscillating: Vec<(f64, Vec<f64>)>,
    pub(crate) saddles: Vec<Vec<f64>>,
}

impl StartPoint {
    /// From an analysis' equilibria: the first stable one.
    pub(crate) fn of(equilibria: &[crate::analysis::Equilibrium]) -> Result<Self, PeriodicError> {
        let (_, equilibrium) = stable_equilibrium(equilibria).ok_or(
            PeriodicError::NoStableEquilibrium("there is no steady state to follow"),
        )?;
        let centre = equilibrium.values.clone();
        let oscillating = equilibrium
            .modes
            .iter()
            .filter(|m| m.phase.is_none())
            .filter_map(|m| Some((m.omega_n?, m.shape.iter().map(|(_, v)| *v).collect())))
            .collect();
        let saddles = equilibria
            .iter()
            .filter(|e| !e.requested && e.values != centre)
            .map(|e| e.values.clone())
            .collect();
        Ok(StartPoint {
            centre,
            oscillating,
            saddles,
        })
    }
}

/// As [`nonlinear_response`], without the linear curve and the backbones
/// of the plot when `overlays` is false.
pub(crate) fn response(
    model: &Model,
    derived: &mut Derived,
    parameter: usize,
    (start, stop, step): (f64, f64, f64),
    overlays: bool,
    given: Option<StartPoint>,
    limits: Option<Limits>,
) -> Result<NonlinearResponse, PeriodicError> {
    let budget = limits.map(|l| l.points);
    let first_fold_ends = limits.is_some_and(|l| l.first_fold_ends);
    if !(start > 0.0 && stop > 0.0 && start.is_finite() && stop.is_finite() && start != stop) {
        return Err(PeriodicError::BadRange);
    }
    let step = if step > 0.0 && step.is_finite() {
        step.abs()
    } else {
        (stop - start).abs() / 100.0
    };
    let start_point = match given {
        Some(point) => point,
        None => {
            let analysis = crate::analysis::analyze_derived(model, derived, &[])?;
            StartPoint::of(&analysis.equilibria)?
        }
    };
    let StartPoint {
        centre,
        oscillating,
        saddles,
    } = start_point;
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let symbol = derived
        .params
        .get(parameter)
        .copied()
        .ok_or(PeriodicError::NotDriven)?;
    let parameter_name = model
        .params
        .get(parameter)
        .map(|p| p.name.clone())
        .unwrap_or_default();
    let mut equations = FullEquations::full(derived, Some(symbol), Backend::Native)?;
    if !equations.time_dependent {
        return Err(PeriodicError::NotDriven);
    }
    let n = centre.len();
    let (low, high) = (start.min(stop), start.max(stop));
    let mut linear_curve = Vec::new();
    let (start_x, scale) = {
        let mut linear = Linear {
            equations: &mut equations,
            centre: centre.clone(),
        };
        let (x, _) = linear.response(start)?;
        // The linear peak in the range sets the continuation's scale (also
        // without the overlays: a scale of the start's small amplitude
        // makes the steps crawl up a resonance).
        const GRID: usize = 400;
        let mut largest = x.iter().fold(0.0f64, |s, v| s.max(v.norm()));
        for k in 0..=GRID {
            let omega = low + (high - low) * k as f64 / GRID as f64;
            if let Ok((xs, _)) = linear.response(omega) {
                let amplitudes: Vec<f64> = xs.iter().map(|v| v.norm()).collect();
                largest = largest.max(amplitudes.iter().fold(0.0f64, |s, v| s.max(*v)));
                if overlays {
                    linear_curve.push((omega, amplitudes));
                }
            }
        }
        (x, largest)
    };
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(PeriodicError::SingularStart);
    }
    // Where Newton from the linear orbit at START fails (the response is
    // far from linear there), the branch is followed from a lower
    // frequency, where it is closer to linear, up to START.
    let mut approaches = Vec::new();
    for divisor in [2.0, 4.0, 8.0] {
        let omega = start / divisor;
        if let Ok((x, _)) = (Linear {
            equations: &mut equations,
            centre: centre.clone(),
        })
        .response(omega)
        {
            approaches.push((omega, x));
        }
    }
    // The reference phase: the forcing's largest component at START.
    let force = Linear {
        equations: &mut equations,
        centre: centre.clone(),
    }
    .response(start)?
    .1;
    let factor = start / scale;
    let mut system = OrbitSystem::new(&mut equations, OrbitKind::Forced, [factor, 0.0]);
    let mut curve = ForcedCurve {
        system: &mut system,
        centre: centre.clone(),
        last: None,
    };
    let orbit_guess = |omega: f64, x: &[Complex64]| {
        let mut x0 = DVector::zeros(2 * n + 1);
        for j in 0..n {
            x0[j] = centre[j] + x[j].re;
            x0[n + j] = (Complex64::new(0.0, omega) * x[j]).re;
        }
        x0[2 * n] = omega / factor;
        x0
    };
    let x0 = orbit_guess(start, &start_x);
    let range = high - low;
    let mut options = ContinuationOptions::new(2 * n + 1);
    for (c, s) in options.scale.iter_mut().enumerate() {
        *s = if c < n {
            scale
        } else if c < 2 * n {
            scale * start
        } else {
            range / factor
        };
    }
    options.max_step = (step / range).min(0.05);
    options.initial_step = options.max_step * 0.5;
    options.min_step = options.max_step * 1e-7;
    options.tolerance = 1e-10;
    options.residual_tolerance = 1e-6 * scale * start.max(1.0);
    let up = stop > start;
    let sign = if up { 1.0 } else { -1.0 };
    let mut direction = DVector::zeros(2 * n + 1);
    direction[2 * n] = sign;
    let x0 = match Continuation::start(&mut curve, options.clone(), &x0, &direction) {
        Ok(c) => c.last().x.clone(),
        Err(first) if first_fold_ends => return Err(PeriodicError::Start(first.to_string())),
        Err(first) => {
            let mut found = None;
            for (omega, x) in &approaches {
                let guess = orbit_guess(*omega, x);
                if let Some(x) = approach(
                    &mut curve,
                    &options,
                    &guess,
                    n,
                    start,
                    budget.unwrap_or_else(|| max_points_of(range, step)),
                ) {
                    found = Some(x);
                    break;
                }
            }
            found.ok_or_else(|| PeriodicError::Start(first.to_string()))?
        }
    };
    let mut continuation = Continuation::start(&mut curve, options.clone(), &x0, &direction)
        .map_err(|e| PeriodicError::Start(e.to_string()))?;
    let mut all: Vec<(Point<ForcedData>, PointKind)> =
        vec![(continuation.last().clone(), PointKind::End)];
    let mut folds = Vec::new();
    let mut bifurcations = Vec::new();
    let max_points = budget.unwrap_or_else(|| max_points_of(range, step));
    let omega_of = |p: &Point<ForcedData>| p.data.omega;
    let end = loop {
        if all.len() >= max_points {
            break ResponseEnd::Budget;
        }
        let previous = continuation.last().clone();
        let point = match continuation.advance() {
            Ok(p) => p,
            Err(ContinuationError::Curve(_)) | Err(ContinuationError::NoConvergence { .. }) => {
                break ResponseEnd::NoConvergence;
            }
            Err(_) => break ResponseEnd::NoConvergence,
        };
        let mut specials: Vec<(Point<ForcedData>, PointKind)> = Vec::new();
        if previous.tangent[2 * n].signum() != point.tangent[2 * n].signum() {
            let fold = locate(continuation.curve(), &options, &previous, &point, |p| {
                p.tangent[2 * n]
            })?;
            folds.push(Fold {
                omega: fold.data.omega,
                amplitude: named(&names, &fold.data.amplitudes),
            });
            specials.push((fold, PointKind::Fold));
        }
        let pd = |p: &Point<ForcedData>| p.data.period_doubling_test();
        if pd(&previous).signum() != pd(&point).signum() {
            let found = locate(continuation.curve(), &options, &previous, &point, pd)?;
            bifurcations.push(Bifurcation {
                kind: BifurcationKind::PeriodDoubling,
                omega: found.data.omega,
                amplitude: named(&names, &found.data.amplitudes),
            });
            specials.push((found, PointKind::Bifurcation));
        }
        let ns = |p: &Point<ForcedData>| p.data.neimark_sacker_test();
        if ns(&previous).signum() != ns(&point).signum() {
            let found = locate(continuation.curve(), &options, &previous, &point, ns)?;
            if found.data.has_complex_pair_on_circle() {
                bifurcations.push(Bifurcation {
                    kind: BifurcationKind::NeimarkSacker,
                    omega: found.data.omega,
                    amplitude: named(&names, &found.data.amplitudes),
                });
                specials.push((found, PointKind::Bifurcation));
            }
        }
        // The special points in the order of the branch (by chord fraction).
        let chord = &point.x - &previous.x;
        specials.sort_by(|a, b| {
            let fa = chord.dot(&(&a.0.x - &previous.x));
            let fb = chord.dot(&(&b.0.x - &previous.x));
            fa.total_cmp(&fb)
        });
        all.extend(specials);
        if first_fold_ends && let Some(fold) = folds.first() {
            if sign * (fold.omega - stop) < 0.0 {
                break ResponseEnd::Fold;
            }
            // STOP lies between the last point and the fold: end there.
            let (fold_point, _) = all
                .iter()
                .rev()
                .find(|(_, kind)| *kind == PointKind::Fold)
                .cloned()
                .ok_or(PeriodicError::Start(String::new()))?;
            all.retain(|(_, kind)| *kind != PointKind::Fold);
            folds.clear();
            let last = locate(
                continuation.curve(),
                &options,
                &previous,
                &fold_point,
                |p| p.data.omega - stop,
            )?;
            all.push((last, PointKind::End));
            break ResponseEnd::Stop;
        }
        let past_stop = sign * (omega_of(&point) - stop) >= 0.0;
        if past_stop {
            let last = locate(continuation.curve(), &options, &previous, &point, |p| {
                p.data.omega - stop
            })?;
            all.push((last, PointKind::End));
            break ResponseEnd::Stop;
        }
        if sign * (omega_of(&point) - start) < -range {
            all.push((point, PointKind::End));
            break ResponseEnd::TurnedBack;
        }
        all.push((point, PointKind::Regular));
    };
    let jumps = find_jumps(continuation.curve(), &options, &all, &names, n)?;
    drop(continuation);
    let points: Vec<ResponsePoint> = all
        .iter()
        .map(|(p, kind)| ResponsePoint {
            omega: p.data.omega,
            amplitude: named(&names, &p.data.amplitudes),
            harmonic: names
                .iter()
                .cloned()
                .zip(
                    p.data
                        .harmonics
                        .iter()
                        .map(|x| [x.norm(), phase_lag(&force, *x)]),
                )
                .collect(),
            multipliers: p.data.multipliers.iter().map(|&m| m.into()).collect(),
            stability: p.data.stability(),
            kind: *kind,
        })
        .collect();
    let quasi_periodic = quasi_periodic_ranges(&points, &bifurcations);
    drop(system);
    let backbones = if !overlays {
        Vec::new()
    } else {
        overlay_backbones(
            derived,
            &oscillating,
            &centre,
            &names,
            &saddles,
            &points,
            (low, high),
        )
    };
    Ok(NonlinearResponse {
        parameter: parameter_name,
        branches: vec![ResponseBranch { points }],
        folds,
        jumps,
        bifurcations,
        quasi_periodic,
        equilibrium: centre,
        names,
        linear: linear_curve,
        backbones,
        end,
        range: (start, stop),
    })
}

/// The most points of one branch.
fn max_points_of(range: f64, step: f64) -> usize {
    50 * ((range / step).ceil() as usize).min(100_000) + 2_000
}

/// Follows the branch from the orbit near `guess` (at a lower frequency)
/// up to Ω = `target`: the unknowns there, or None.
fn approach(
    curve: &mut ForcedCurve,
    options: &ContinuationOptions,
    guess: &DVector<f64>,
    n: usize,
    target: f64,
    max_points: usize,
) -> Option<DVector<f64>> {
    let mut direction = DVector::zeros(2 * n + 1);
    direction[2 * n] = 1.0;
    let mut continuation = Continuation::start(curve, options.clone(), guess, &direction).ok()?;
    for _ in 0..max_points {
        let previous = continuation.last().clone();
        let point = continuation.advance().ok()?;
        if point.data.omega >= target {
            let at = locate(continuation.curve(), options, &previous, &point, |p| {
                p.data.omega - target
            })
            .ok()?;
            return Some(at.x);
        }
    }
    None
}

/// Between two successive Neimark–Sacker points of the branch whose orbits
/// in between are all unstable (a complex pair outside the circle): no
/// stable periodic response on this branch there.
fn quasi_periodic_ranges(
    points: &[ResponsePoint],
    bifurcations: &[Bifurcation],
) -> Vec<(f64, f64)> {
    let is_ns = |p: &ResponsePoint| {
        p.kind == PointKind::Bifurcation
            && bifurcations
                .iter()
                .any(|b| b.kind == BifurcationKind::NeimarkSacker && b.omega == p.omega)
    };
    let mut ranges = Vec::new();
    let mut last: Option<usize> = None;
    for (k, p) in points.iter().enumerate() {
        if !is_ns(p) {
            continue;
        }
        if let Some(first) = last {
            let between = &points[first + 1..k];
            if !between.is_empty()
                && between
                    .iter()
                    .all(|q| q.stability == OrbitStability::Unstable)
            {
                let (a, b) = (points[first].omega, p.omega);
                ranges.push((a.min(b), a.max(b)));
                last = None;
                continue;
            }
        }
        last = Some(k);
    }
    ranges
}

/// The jump at each fold: to the stable orbit of the same Ω elsewhere on
/// the branch (located on the curve between the two points around it).
fn find_jumps(
    curve: &mut ForcedCurve,
    options: &ContinuationOptions,
    all: &[(Point<ForcedData>, PointKind)],
    names: &[String],
    n: usize,
) -> Result<Vec<Jump>, PeriodicError> {
    let mut jumps = Vec::new();
    for (f, (fold, kind)) in all.iter().enumerate() {
        if *kind != PointKind::Fold || f == 0 {
            continue;
        }
        let omega = fold.data.omega;
        // An Ω maximum along the branch is reached sweeping up.
        let sweeping_up = all[f - 1].0.data.omega < omega;
        let order: Vec<usize> = (f + 1..all.len().saturating_sub(1))
            .chain((0..f.saturating_sub(1)).rev())
            .collect();
        let mut target = None;
        for k in order {
            let (a, b) = (&all[k].0, &all[k + 1].0);
            if k + 1 == f || k == f {
                continue;
            }
            let straddles = (a.data.omega - omega) * (b.data.omega - omega) <= 0.0;
            let stable = a.data.stability() == OrbitStability::Stable
                && b.data.stability() == OrbitStability::Stable;
            if straddles && stable {
                target = Some(locate(curve, options, a, b, |p| p.data.omega - omega)?);
                break;
            }
        }
        let Some(to) = target else { continue };
        let lead = (0..n)
            .max_by(|&i, &j| fold.data.amplitudes[i].total_cmp(&fold.data.amplitudes[j]))
            .unwrap_or(0);
        let direction = if to.data.amplitudes[lead] > fold.data.amplitudes[lead] {
            JumpDirection::Up
        } else {
            JumpDirection::Down
        };
        jumps.push(Jump {
            direction,
            omega,
            from: named(names, &fold.data.amplitudes),
            to: named(names, &to.data.amplitudes),
            sweeping_up,
        });
    }
    Ok(jumps)
}

/// The backbones of the undamped, unforced model for the modes whose ω_n
/// lies near the swept range, to 1.2 times the response's largest
/// amplitude of each mode's leading coordinate. Where the conservative
/// part still depends on t, or a family cannot be followed, none.
fn overlay_backbones(
    derived: &Derived,
    modes: &[(f64, Vec<f64>)],
    centre: &[f64],
    names: &[String],
    saddles: &[Vec<f64>],
    points: &[ResponsePoint],
    (low, high): (f64, f64),
) -> Vec<Backbone> {
    let Ok((mut equations, _)) = FullEquations::conservative(derived, Backend::Native) else {
        return Vec::new();
    };
    if equations.time_dependent {
        return Vec::new();
    }
    let mut backbones = Vec::new();
    for (k, (omega_n, shape)) in modes.iter().enumerate() {
        if !(*omega_n > 0.5 * low && *omega_n < 1.5 * high) {
            continue;
        }
        let lead = shape
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .map(|(j, _)| j)
            .unwrap_or(0);
        let Some(name) = names.get(lead) else {
            continue;
        };
        let largest = points
            .iter()
            .filter_map(|p| p.amplitude.get(name).copied())
            .fold(0.0f64, f64::max);
        let family = Family {
            mode: k + 1,
            omega_n: *omega_n,
            shape,
            centre,
            names,
            saddles,
        };
        if let Ok(b) = backbone_of(&mut equations, &family, 1.2 * largest) {
            backbones.push(b);
        }
    }
    backbones
}
