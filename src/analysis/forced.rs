//! Forced harmonic response of a linearisation (spec §3.6): the steady
//! state X = (K − Ω²M + iΩC)⁻¹F of one harmonic load, amplitudes and phase
//! lags, a frequency sweep (one complex n×n solve per frequency), and the
//! resonance peaks (refined between samples, with half-power bandwidth and
//! damping estimate) and antiresonances of each output coordinate.

use num_complex::Complex64;
use serde::Serialize;

use super::{Equilibrium, Named, Stability, free_response};
use crate::mechanics::Derived;
use crate::mechanics::forcing::{Forcing, harmonic_forcing};
use crate::model::Model;
use crate::symbolic::{FxMap, Store, Tape};

/// M, C, K of a linearisation, row-major, with a work buffer for solves.
#[derive(Debug, Clone)]
pub struct DynamicStiffness {
    n: usize,
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    work: Vec<Complex64>,
}

impl DynamicStiffness {
    /// From n×n row-major matrices; `None` when a matrix has the wrong size
    /// or a non-finite entry.
    pub fn new(
        n: usize,
        mass: Vec<f64>,
        damping: Vec<f64>,
        stiffness: Vec<f64>,
    ) -> Option<DynamicStiffness> {
        let size_ok = [&mass, &damping, &stiffness]
            .iter()
            .all(|m| m.len() == n * n && m.iter().all(|v| v.is_finite()));
        size_ok.then(|| DynamicStiffness {
            n,
            mass,
            damping,
            stiffness,
            work: vec![Complex64::new(0.0, 0.0); n * (n + 1)],
        })
    }

    /// From nested rows (as in [`super::Equilibrium`]).
    pub fn from_rows(
        mass: &[Vec<f64>],
        damping: &[Vec<f64>],
        stiffness: &[Vec<f64>],
    ) -> Option<DynamicStiffness> {
        let n = mass.len();
        let flat = |m: &[Vec<f64>]| m.iter().flatten().copied().collect::<Vec<f64>>();
        DynamicStiffness::new(n, flat(mass), flat(damping), flat(stiffness))
    }

    /// Number of coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Replaces the matrices (same size), for a linearisation that changes
    /// with the swept parameter.
    pub fn set_matrices(&mut self, mass: &[f64], damping: &[f64], stiffness: &[f64]) {
        let nn = self.n * self.n;
        if mass.len() == nn && damping.len() == nn && stiffness.len() == nn {
            self.mass.copy_from_slice(mass);
            self.damping.copy_from_slice(damping);
            self.stiffness.copy_from_slice(stiffness);
        }
    }

    /// Solves (K − Ω²M + iΩC) X = F into `x` by Gaussian elimination with
    /// partial pivoting; false when the matrix is singular (an undamped
    /// resonance hit exactly) or a value is not finite.
    pub fn solve(&mut self, omega: f64, force: &[Complex64], x: &mut [Complex64]) -> bool {
        let n = self.n;
        if force.len() != n || x.len() != n {
            return false;
        }
        let w = n + 1;
        let a = &mut self.work;
        let omega_sq = omega * omega;
        for i in 0..n {
            for j in 0..n {
                let ij = i * n + j;
                a[i * w + j] = Complex64::new(
                    self.stiffness[ij] - omega_sq * self.mass[ij],
                    omega * self.damping[ij],
                );
            }
            a[i * w + n] = force[i];
        }
        let scale = a.iter().fold(0.0f64, |s, v| s.max(v.norm()));
        for col in 0..n {
            let mut pivot = col;
            let mut best = a[col * w + col].norm();
            for row in (col + 1)..n {
                let size = a[row * w + col].norm();
                if size > best {
                    best = size;
                    pivot = row;
                }
            }
            if !(best > 1e-300 && best > scale * f64::EPSILON) {
                return false;
            }
            if pivot != col {
                for j in col..w {
                    a.swap(col * w + j, pivot * w + j);
                }
            }
            let inverse = a[col * w + col].inv();
            for row in (col + 1)..n {
                let factor = a[row * w + col] * inverse;
                if factor == Complex64::new(0.0, 0.0) {
                    continue;
                }
                for j in col..w {
                    let upper = a[col * w + j];
                    a[row * w + j] -= factor * upper;
                }
            }
        }
        for i in (0..n).rev() {
            let mut sum = a[i * w + n];
            for j in (i + 1)..n {
                sum -= a[i * w + j] * x[j];
            }
            x[i] = sum / a[i * w + i];
        }
        x.iter().all(|v| v.re.is_finite() && v.im.is_finite())
    }
}

/// The complex amplitude F of a·cos(Ωt) + b·sin(Ωt) = Re(F e^(iΩt)): a − ib.
pub fn complex_amplitude(cos: f64, sin: f64) -> Complex64 {
    Complex64::new(cos, -sin)
}

/// arg F_r of the largest component of F (the first of equal ones), the
/// reference of the phase lags.
pub fn reference_phase(force: &[Complex64]) -> f64 {
    let mut best = 0.0;
    let mut phase = 0.0;
    for f in force {
        if f.norm() > best {
            best = f.norm();
            phase = f.arg();
        }
    }
    phase
}

/// φ = arg F_r − arg X in [0, 2π) (0 where X = 0).
pub fn phase_lag(reference: f64, x: Complex64) -> f64 {
    if x.norm() == 0.0 {
        return 0.0;
    }
    let lag = (reference - x.arg()).rem_euclid(std::f64::consts::TAU);
    if lag >= std::f64::consts::TAU {
        0.0
    } else {
        lag
    }
}

/// The amplitude and phase lag of each coordinate at one frequency (the
/// `frequencies` entries of `steady_state` and the `rows` of `vib frf`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ResponseRow {
    /// Ω in rad/s (with `frf --param`, the parameter's value in SI).
    pub omega: f64,
    /// |X| per coordinate.
    pub amplitude: Named<f64>,
    /// Phase lag per coordinate (rad, in [0, 2π)).
    pub phase_lag: Named<f64>,
}

impl ResponseRow {
    /// A row from (name, |X|, φ) triples.
    pub fn new<'a>(omega: f64, values: impl IntoIterator<Item = (&'a str, f64, f64)>) -> Self {
        let mut amplitude = Named::new();
        let mut phase_lag = Named::new();
        for (name, a, p) in values {
            // + 0.0: −0 is reported as 0.
            amplitude.insert(name, a + 0.0);
            phase_lag.insert(name, p + 0.0);
        }
        ResponseRow {
            omega,
            amplitude,
            phase_lag,
        }
    }
}

/// The steady state of a driven model in `analyze` (spec §4.1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyState {
    /// Index of the equilibrium linearised about.
    pub equilibrium: usize,
    /// One row per harmonic component.
    pub frequencies: Vec<ResponseRow>,
    /// The particular solution q_j(t) per coordinate.
    pub expressions: Named<String>,
    /// |X|·K/|F| per frequency (one coordinate).
    #[serde(skip)]
    pub magnification: Option<Vec<f64>>,
    /// The total response from `init`: free part plus steady state (one coordinate).
    #[serde(skip)]
    pub total: Option<String>,
    /// X per frequency and coordinate.
    #[serde(skip)]
    pub amplitudes: Vec<Vec<Complex64>>,
    /// F per frequency and coordinate.
    #[serde(skip)]
    pub forces: Vec<Vec<Complex64>>,
}

/// One harmonic load: f(t) = Re(F e^(iΩt)).
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicLoad {
    /// Ω (rad/s).
    pub omega: f64,
    /// F per coordinate.
    pub force: Vec<Complex64>,
}

/// `A*cos(Ω*t - φ)` terms summed, numbers as in the free response.
fn harmonic_expression(terms: &[(f64, f64, f64)]) -> String {
    use super::format_number;
    let mut text = String::new();
    for &(amplitude, omega, phase) in terms {
        let a = format_number(amplitude);
        if a == "0" {
            continue;
        }
        let w = format_number(omega);
        let argument = if w == "1" {
            "t".to_string()
        } else {
            format!("{w}*t")
        };
        let p = format_number(phase.abs());
        let argument = match (p.as_str(), phase < 0.0) {
            ("0", _) => argument,
            (_, true) => format!("{argument} - {p}"),
            (_, false) => format!("{argument} + {p}"),
        };
        let term = if a == "1" {
            format!("cos({argument})")
        } else {
            format!("{a}*cos({argument})")
        };
        if !text.is_empty() {
            text.push_str(" + ");
        }
        text.push_str(&term);
    }
    if text.is_empty() {
        "0".to_string()
    } else {
        text
    }
}

/// The steady state of `loads` on the linearisation `system`; `None` when a
/// load hits a singular dynamic stiffness.
pub fn steady_state(
    system: &mut DynamicStiffness,
    names: &[String],
    loads: &[HarmonicLoad],
    equilibrium: usize,
) -> Option<SteadyState> {
    let n = system.n();
    let mut frequencies = Vec::with_capacity(loads.len());
    let mut amplitudes = Vec::with_capacity(loads.len());
    let mut per_coordinate: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); n];
    for load in loads {
        let mut x = vec![Complex64::new(0.0, 0.0); n];
        if !system.solve(load.omega, &load.force, &mut x) {
            return None;
        }
        let reference = reference_phase(&load.force);
        frequencies.push(ResponseRow::new(
            load.omega,
            names
                .iter()
                .zip(&x)
                .map(|(name, v)| (name.as_str(), v.norm(), phase_lag(reference, *v))),
        ));
        for (terms, v) in per_coordinate.iter_mut().zip(&x) {
            terms.push((v.norm(), load.omega, v.arg()));
        }
        amplitudes.push(x);
    }
    let expressions = names
        .iter()
        .zip(&per_coordinate)
        .map(|(name, terms)| (name.clone(), harmonic_expression(terms)))
        .collect();
    let magnification = (n == 1).then(|| {
        loads
            .iter()
            .zip(&amplitudes)
            .map(|(load, x)| x[0].norm() * system.stiffness[0] / load.force[0].norm())
            .collect()
    });
    Some(SteadyState {
        equilibrium,
        frequencies,
        expressions,
        magnification,
        total: None,
        amplitudes,
        forces: loads.iter().map(|l| l.force.clone()).collect(),
    })
}

impl SteadyState {
    /// q_j(t) of the steady state.
    pub fn evaluate(&self, loads: &[HarmonicLoad], coordinate: usize, t: f64) -> f64 {
        loads
            .iter()
            .zip(&self.amplitudes)
            .map(|(l, x)| (x[coordinate] * Complex64::new(0.0, l.omega * t).exp()).re)
            .sum()
    }

    /// q_j'(t) of the steady state.
    pub fn rate(&self, loads: &[HarmonicLoad], coordinate: usize, t: f64) -> f64 {
        loads
            .iter()
            .zip(&self.amplitudes)
            .map(|(l, x)| {
                (x[coordinate]
                    * Complex64::new(0.0, l.omega)
                    * Complex64::new(0.0, l.omega * t).exp())
                .re
            })
            .sum()
    }
}

/// A resonance peak of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Peak {
    /// The output coordinate.
    pub output: String,
    /// Frequency of the maximum, refined between samples.
    pub omega: f64,
    /// |X| there (infinite, `null` in JSON, for an undamped resonance).
    pub amplitude: f64,
    /// Half-power bandwidth Δω (null where |X| does not fall to peak/√2
    /// on both sides within the sweep).
    pub bandwidth: Option<f64>,
    /// ζ ≈ Δω/(2 ω_peak).
    pub zeta: Option<f64>,
    /// The half-power frequencies (below, above).
    #[serde(skip)]
    pub half_power: Option<(f64, f64)>,
}

/// An antiresonance (local minimum) of one output.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Antiresonance {
    /// The output coordinate.
    pub output: String,
    /// Frequency of the minimum, refined between samples.
    pub omega: f64,
    /// |X| there.
    pub amplitude: f64,
}

/// Golden-section iterations: the bracket shrinks by 0.618 each, so 120
/// reach the rounding level of any bracket.
const GOLDEN_ITERATIONS: usize = 120;

/// Bisection iterations for a half-power point.
const BISECTION_ITERATIONS: usize = 200;

/// The extremum of `f` in [lo, hi] by golden section (`maximum` or minimum).
fn golden(f: &mut dyn FnMut(f64) -> f64, lo: f64, hi: f64, maximum: bool) -> (f64, f64) {
    let sign = if maximum { -1.0 } else { 1.0 };
    let mut g = |x: f64| sign * f(x);
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (lo, hi);
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut fc, mut fd) = (g(c), g(d));
    for _ in 0..GOLDEN_ITERATIONS {
        if (b - a).abs() <= 4.0 * f64::EPSILON * (a.abs() + b.abs()) {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - ratio * (b - a);
            fc = g(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + ratio * (b - a);
            fd = g(d);
        }
    }
    let x = if fc < fd { c } else { d };
    (x, f(x))
}

/// The point in [a, b] where `f` crosses `level` (f(a) ≥ level > f(b) or
/// the reverse), by bisection.
fn crossing(f: &mut dyn FnMut(f64) -> f64, mut a: f64, mut b: f64, level: f64) -> f64 {
    let above_at_a = f(a) >= level;
    for _ in 0..BISECTION_ITERATIONS {
        let m = 0.5 * (a + b);
        if m == a || m == b {
            break;
        }
        if (f(m) >= level) == above_at_a {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Amplitude for comparisons: a singular solve (exact undamped resonance)
/// counts as infinitely large.
fn magnitude(value: Option<f64>) -> f64 {
    match value {
        Some(v) if v.is_finite() => v,
        _ => f64::INFINITY,
    }
}

/// The peaks and antiresonances of one output, from its samples
/// `amplitudes[i]` at `omegas[i]` and the exact response `f(ω)` = |X(ω)|
/// (None where singular).
pub fn peaks_of(
    output: &str,
    omegas: &[f64],
    amplitudes: &[f64],
    f: &mut dyn FnMut(f64) -> Option<f64>,
) -> (Vec<Peak>, Vec<Antiresonance>) {
    let mut peaks = Vec::new();
    let mut minima = Vec::new();
    let count = omegas.len().min(amplitudes.len());
    let mut exact = |w: f64| magnitude(f(w));
    for i in 1..count.saturating_sub(1) {
        let (before, here, after) = (amplitudes[i - 1], amplitudes[i], amplitudes[i + 1]);
        let (lo, hi) = (omegas[i - 1], omegas[i + 1]);
        if here > before && here >= after {
            let (omega, height) = golden(&mut exact, lo, hi, true);
            let half_power = half_power_points(&mut exact, omegas, amplitudes, omega, height);
            let bandwidth = half_power.map(|(a, b)| b - a);
            peaks.push(Peak {
                output: output.to_string(),
                omega,
                amplitude: height,
                bandwidth,
                zeta: bandwidth.map(|b| b / (2.0 * omega)),
                half_power,
            });
        } else if here < before && here <= after {
            let (omega, depth) = golden(&mut exact, lo, hi, false);
            minima.push(Antiresonance {
                output: output.to_string(),
                omega,
                amplitude: depth,
            });
        }
    }
    (peaks, minima)
}

/// Where |X| falls to peak/√2 on each side of a peak at `omega`, walking
/// the samples outwards and bisecting the bracketing interval; `None` on a
/// side that reaches the end of the sweep or a higher value first.
fn half_power_points(
    f: &mut dyn FnMut(f64) -> f64,
    omegas: &[f64],
    amplitudes: &[f64],
    omega: f64,
    height: f64,
) -> Option<(f64, f64)> {
    if !height.is_finite() {
        return None;
    }
    let level = height / std::f64::consts::SQRT_2;
    let mut side = |towards_lower: bool| -> Option<f64> {
        let mut previous = omega;
        let samples: Box<dyn Iterator<Item = (&f64, &f64)>> = if towards_lower {
            Box::new(
                omegas
                    .iter()
                    .zip(amplitudes)
                    .rev()
                    .filter(|(w, _)| **w < omega),
            )
        } else {
            Box::new(omegas.iter().zip(amplitudes).filter(|(w, _)| **w > omega))
        };
        for (&w, &a) in samples {
            if a > height {
                return None;
            }
            if a < level {
                return Some(crossing(f, previous, w, level));
            }
            previous = w;
        }
        None
    };
    let lower = side(true)?;
    let upper = side(false)?;
    Some((lower, upper))
}

/// Which equilibrium a driven model's steady state is taken about: the one
/// nearest the initial state with `init` (as the free response), else the
/// first asymptotically stable one.
fn driven_equilibrium(model: &Model, equilibria: &[Equilibrium]) -> Option<usize> {
    match model.init.as_ref() {
        Some(init) => {
            let distance = |e: &Equilibrium| -> f64 {
                e.values
                    .iter()
                    .zip(init)
                    .map(|(q, i)| (q - i.position).powi(2))
                    .sum()
            };
            (0..equilibria.len())
                .min_by(|&a, &b| distance(&equilibria[a]).total_cmp(&distance(&equilibria[b])))
        }
        None => equilibria
            .iter()
            .position(|e| e.stability == Stability::AsymptoticallyStable)
            .or(if equilibria.is_empty() { None } else { Some(0) }),
    }
}

/// The numeric harmonic loads of a symbolic forcing (constants at their
/// values), ascending in Ω; components whose Ω is not a positive finite
/// number are left out with a note.
pub fn numeric_loads(
    store: &Store,
    forcing: &Forcing,
    notes: &mut Vec<String>,
) -> Vec<HarmonicLoad> {
    let values = FxMap::default();
    let mut loads = Vec::new();
    for component in &forcing.components {
        let omega = store.eval(component.omega, &values);
        if !(omega.is_finite() && omega > 0.0) {
            notes.push(format!(
                "the forcing term at Ω = {} has no positive frequency and is left out",
                store.text(component.omega)
            ));
            continue;
        }
        let force: Vec<Complex64> = component
            .cos
            .iter()
            .zip(&component.sin)
            .map(|(&a, &b)| complex_amplitude(store.eval(a, &values), store.eval(b, &values)))
            .collect();
        loads.push(HarmonicLoad { omega, force });
    }
    loads.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    loads
}

/// The steady state of a driven model for `analyze` (spec §3.6), with the
/// notes on what it leaves out; `None` for a model without time terms.
pub fn analyze_steady_state(
    model: &Model,
    derived: &mut Derived,
    equilibria: &[Equilibrium],
    notes: &mut Vec<String>,
) -> Option<SteadyState> {
    derived.store.time_if_used()?;
    let index = driven_equilibrium(model, equilibria)?;
    let e = equilibria.get(index)?;
    let equations: Vec<_> = derived.derivations.iter().map(|d| d.equation).collect();
    let forcing = harmonic_forcing(&mut derived.store, &equations, &e.values);
    if forcing.parametric {
        notes.push(
            "terms in t multiply a coordinate (parametric excitation): they are no harmonic forcing, and there is no steady state"
                .to_string(),
        );
        return None;
    }
    if forcing.unrecognised {
        notes.push(
            "terms in t that are no a*cos(Ω*t) + b*sin(Ω*t) with constant a, b, Ω are left out of the steady state"
                .to_string(),
        );
    }
    let loads = numeric_loads(&derived.store, &forcing, notes);
    if loads.is_empty() {
        return None;
    }
    if e.stability != Stability::AsymptoticallyStable {
        notes.push(format!(
            "no steady-state response: equilibrium {} is not asymptotically stable",
            index + 1
        ));
        return None;
    }
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let mut system =
        DynamicStiffness::from_rows(&e.mass_matrix, &e.damping_matrix, &e.stiffness_matrix)?;
    let Some(mut state) = steady_state(&mut system, &names, &loads, index) else {
        notes.push("no steady-state response: the dynamic stiffness is singular".to_string());
        return None;
    };
    if let (1, Some(init)) = (names.len(), model.init.as_ref().and_then(|i| i.first())) {
        let q0 = e.values[0];
        let x0 = init.position - q0 - state.evaluate(&loads, 0, 0.0);
        let v0 = init.velocity - state.rate(&loads, 0, 0.0);
        let free = free_response(
            e.mass_matrix[0][0],
            e.damping_matrix[0][0],
            e.stiffness_matrix[0][0],
            x0,
            v0,
        );
        if let (Some(free), Some(particular)) = (free, state.expressions.get(&names[0])) {
            let offset = if q0 == 0.0 {
                String::new()
            } else {
                format!("{} + ", super::format_number(q0))
            };
            state.total = Some(format!("{offset}{} + {particular}", free.expression));
        }
    }
    Some(state)
}

/// What drives a frequency sweep.
#[derive(Debug, Clone, PartialEq)]
pub enum Drive {
    /// A unit harmonic generalized force on this coordinate (the receptance).
    Input(usize),
    /// The model's own harmonic forcing, with this parameter (by index)
    /// swept; its frequency is the forcing's Ω, its amplitude follows it.
    Parameter(usize),
}

/// `vib frf` (spec §3.6, §4.1 `frf --json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrequencySweep {
    /// The equilibrium linearised about, by coordinate.
    pub equilibrium: Named<f64>,
    /// The coordinate of `--input`.
    pub input: Option<String>,
    /// The parameter of `--param`.
    pub parameter: Option<String>,
    /// One row per frequency.
    pub rows: Vec<ResponseRow>,
    /// Resonance peaks, by output then frequency.
    pub peaks: Vec<Peak>,
    /// Antiresonances, by output then frequency.
    pub antiresonances: Vec<Antiresonance>,
    /// Index of the equilibrium among the model's.
    #[serde(skip)]
    pub equilibrium_index: usize,
    /// The output coordinates, in order.
    #[serde(skip)]
    pub outputs: Vec<String>,
    /// What the sweep leaves out or assumes.
    #[serde(skip)]
    pub notes: Vec<String>,
}

/// Why a frequency sweep could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepFailure {
    /// A usage error (exit status 2).
    #[error("{0}")]
    Usage(String),
    /// No equilibrium is stable (exit status 1).
    #[error("no equilibrium is stable: there is no steady-state response to sweep")]
    NoStableEquilibrium,
    /// The analysis failed.
    #[error("{0}")]
    Analyze(String),
}

/// Evaluates the harmonic loads of a driving parameter at each of its values.
struct ParameterDrive {
    forcing: Tape,
    matrices: Option<Tape>,
    scratch: Vec<f64>,
    matrix_scratch: Vec<f64>,
    values: Vec<f64>,
    matrix_values: Vec<f64>,
    point: Vec<f64>,
}

impl ParameterDrive {
    /// Ω and F at parameter value `p` (and M, C, K into `system` where they
    /// depend on it).
    fn load(&mut self, p: f64, system: &mut DynamicStiffness, force: &mut [Complex64]) -> f64 {
        let n = force.len();
        self.forcing.eval(&[p], &mut self.scratch, &mut self.values);
        for (i, f) in force.iter_mut().enumerate() {
            *f = complex_amplitude(self.values[1 + i], self.values[1 + n + i]);
        }
        if let Some(matrices) = &self.matrices {
            let mut inputs = self.point.clone();
            inputs.push(p);
            matrices.eval(&inputs, &mut self.matrix_scratch, &mut self.matrix_values);
            let nn = n * n;
            let (mass, rest) = self.matrix_values.split_at(nn);
            let (damping, stiffness) = rest.split_at(nn);
            system.set_matrices(mass, damping, stiffness);
        }
        self.values[0]
    }
}

/// The frequency response of the linearisation at the first stable
/// equilibrium at each of `values` (Ω in rad/s for an input, the
/// parameter's SI value for a parameter), for `output` or every coordinate.
pub fn frequency_sweep(
    model: &Model,
    derived: &mut Derived,
    drive: &Drive,
    values: &[f64],
    output: Option<usize>,
) -> Result<FrequencySweep, SweepFailure> {
    let analysis = super::analyze_derived(model, derived, &[])
        .map_err(|e| SweepFailure::Analyze(e.to_string()))?;
    let names: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
    let n = names.len();
    let index = analysis
        .equilibria
        .iter()
        .position(|e| {
            matches!(
                e.stability,
                Stability::Stable | Stability::AsymptoticallyStable
            )
        })
        .ok_or(SweepFailure::NoStableEquilibrium)?;
    let e = &analysis.equilibria[index];
    let mut system =
        DynamicStiffness::from_rows(&e.mass_matrix, &e.damping_matrix, &e.stiffness_matrix)
            .ok_or_else(|| SweepFailure::Analyze("the linearisation is not finite".to_string()))?;
    let undamped = e.damping_matrix.iter().flatten().all(|&c| c == 0.0);
    let mut notes = Vec::new();
    let mut parameter_drive = match drive {
        Drive::Input(_) => None,
        Drive::Parameter(p) => Some(parameter_drive(model, derived, *p, &e.values, &mut notes)?),
    };
    let outputs: Vec<usize> = match output {
        Some(j) => vec![j],
        None => (0..n).collect(),
    };
    let mut force = vec![Complex64::new(0.0, 0.0); n];
    if let Drive::Input(j) = drive
        && let Some(f) = force.get_mut(*j)
    {
        *f = Complex64::new(1.0, 0.0);
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    // The exact response at one value: Some((X, arg F_r)) unless singular.
    let mut respond = |value: f64, x: &mut [Complex64]| -> Option<f64> {
        let omega = match parameter_drive.as_mut() {
            Some(d) => d.load(value, &mut system, &mut force),
            None => value,
        };
        system
            .solve(omega, &force, x)
            .then(|| reference_phase(&force))
    };
    let mut rows = Vec::with_capacity(values.len());
    let mut samples: Vec<Vec<f64>> = vec![Vec::with_capacity(values.len()); outputs.len()];
    for &value in values {
        let reference = respond(value, &mut x);
        let row = outputs.iter().zip(samples.iter_mut()).map(|(&j, column)| {
            let (amplitude, lag) = match reference {
                Some(r) => (x[j].norm(), phase_lag(r, x[j])),
                None => (f64::INFINITY, f64::NAN),
            };
            column.push(amplitude);
            (names[j].as_str(), amplitude, lag)
        });
        let row = ResponseRow::new(value, row.collect::<Vec<_>>());
        rows.push(row);
    }
    let mut peaks = Vec::new();
    let mut antiresonances = Vec::new();
    for (&j, column) in outputs.iter().zip(&samples) {
        let mut exact = |value: f64| {
            let mut y = vec![Complex64::new(0.0, 0.0); n];
            respond(value, &mut y).map(|_| y[j].norm())
        };
        let (mut p, a) = peaks_of(&names[j], values, column, &mut exact);
        if undamped {
            // Without damping a resonance is unbounded and has no width.
            for peak in &mut p {
                peak.amplitude = f64::INFINITY;
                peak.bandwidth = Some(0.0);
                peak.zeta = Some(0.0);
                peak.half_power = Some((peak.omega, peak.omega));
            }
        }
        peaks.extend(p);
        antiresonances.extend(a);
    }
    Ok(FrequencySweep {
        equilibrium: names
            .iter()
            .zip(&e.values)
            .map(|(name, v)| (name.clone(), *v + 0.0))
            .collect(),
        input: match drive {
            Drive::Input(j) => names.get(*j).cloned(),
            Drive::Parameter(_) => None,
        },
        parameter: match drive {
            Drive::Parameter(p) => model.params.get(*p).map(|p| p.name.clone()),
            Drive::Input(_) => None,
        },
        rows,
        peaks,
        antiresonances,
        equilibrium_index: index,
        outputs: outputs.iter().map(|&j| names[j].clone()).collect(),
        notes,
    })
}

/// The forcing of the model as a function of parameter `p`: the harmonic
/// component whose Ω depends on it, compiled once (no re-derivation per
/// value); M, C, K compiled too where they depend on it.
fn parameter_drive(
    model: &Model,
    derived: &mut Derived,
    p: usize,
    point: &[f64],
    notes: &mut Vec<String>,
) -> Result<ParameterDrive, SweepFailure> {
    let name = model
        .params
        .get(p)
        .map(|p| p.name.clone())
        .unwrap_or_default();
    let symbol = *derived
        .params
        .get(p)
        .ok_or_else(|| SweepFailure::Usage(format!("'{name}' is not a parameter")))?;
    let equations: Vec<_> = derived.derivations.iter().map(|d| d.equation).collect();
    let forcing = harmonic_forcing(&mut derived.store, &equations, point);
    if forcing.parametric {
        return Err(SweepFailure::Usage(
            "the model's time terms multiply a coordinate (parametric excitation): it has no harmonic forcing to sweep; use --input NAME --omega START:STOP:STEP".to_string(),
        ));
    }
    if forcing.components.is_empty() {
        return Err(SweepFailure::Usage(
            "the model has no harmonic forcing (a*cos(Ω*t) + b*sin(Ω*t)) to sweep with --param; use --input NAME --omega START:STOP:STEP".to_string(),
        ));
    }
    let store = &derived.store;
    let (driven, others): (Vec<_>, Vec<_>) = forcing
        .components
        .iter()
        .partition(|c| store.depends_on(c.omega, symbol));
    let Some(component) = driven.first() else {
        let frequencies: Vec<String> = forcing
            .components
            .iter()
            .map(|c| store.text(c.omega))
            .collect();
        let hint = frequencies
            .iter()
            .find_map(|f| {
                model
                    .params
                    .iter()
                    .find(|p| p.name == *f)
                    .map(|p| p.name.clone())
            })
            .map(|f| format!("; did you mean '{f}'?"))
            .unwrap_or_default();
        return Err(SweepFailure::Usage(format!(
            "--param: '{name}' is not a frequency of the forcing (its frequencies are {}){hint}",
            frequencies.join(", ")
        )));
    };
    if driven.len() > 1 || !others.is_empty() {
        notes.push(format!(
            "only the forcing at Ω = {} is swept; the forcing at {} is left out",
            store.text(component.omega),
            driven
                .iter()
                .skip(1)
                .chain(&others)
                .map(|c| format!("Ω = {}", store.text(c.omega)))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if forcing.unrecognised {
        notes.push("terms in t that are no a*cos(Ω*t) + b*sin(Ω*t) are left out".to_string());
    }
    let mut outputs = vec![component.omega];
    outputs.extend(&component.cos);
    outputs.extend(&component.sin);
    let unbound = |e: crate::symbolic::UnboundSymbol| {
        SweepFailure::Analyze(format!("the forcing depends on '{}'", e.0))
    };
    let forcing_tape = Tape::compile(store, &outputs, &[symbol]).map_err(unbound)?;
    let lin = derived.linearize();
    let store = &derived.store;
    let mut matrices: Vec<_> = lin.mass.clone();
    matrices.extend(&lin.damping);
    matrices.extend(&lin.stiffness);
    let moves = lin.residual.iter().any(|&g| store.depends_on(g, symbol));
    let matrix_tape = if matrices.iter().any(|&m| store.depends_on(m, symbol)) {
        let mut inputs: Vec<_> = derived.coordinates.iter().map(|c| c[0]).collect();
        inputs.push(symbol);
        Some(Tape::compile(store, &matrices, &inputs).map_err(unbound)?)
    } else {
        None
    };
    if moves {
        notes.push(format!(
            "the equilibrium depends on '{name}': the linearisation is taken at the equilibrium for its value in the model"
        ));
    }
    let n = point.len();
    Ok(ParameterDrive {
        scratch: forcing_tape.scratch(),
        values: vec![0.0; 1 + 2 * n],
        forcing: forcing_tape,
        matrix_scratch: matrix_tape.as_ref().map(Tape::scratch).unwrap_or_default(),
        matrix_values: vec![0.0; 3 * n * n],
        matrices: matrix_tape,
        point: point.to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use proptest::prelude::*;

    fn sdof(m: f64, c: f64, k: f64) -> DynamicStiffness {
        DynamicStiffness::new(1, vec![m], vec![c], vec![k]).expect("valid")
    }

    fn response(system: &mut DynamicStiffness, omega: f64, force: &[Complex64]) -> Vec<Complex64> {
        let mut x = vec![Complex64::new(0.0, 0.0); system.n()];
        assert!(system.solve(omega, force, &mut x));
        x
    }

    #[test]
    fn sdof_amplitude_and_lag_match_the_closed_form() {
        let (m, c, k, f0) = (2.0, 0.7, 800.0, 3.0);
        let mut system = sdof(m, c, k);
        for i in 1..400 {
            let omega = 0.25 * i as f64;
            let force = [complex_amplitude(f0, 0.0)];
            let x = response(&mut system, omega, &force)[0];
            let expected = f0 / ((k - m * omega * omega).powi(2) + (c * omega).powi(2)).sqrt();
            assert!(
                (x.norm() - expected).abs() <= 1e-13 * expected,
                "ω = {omega}"
            );
            let lag = phase_lag(reference_phase(&force), x);
            let textbook = (c * omega).atan2(k - m * omega * omega);
            assert!(
                (lag - textbook).abs() < 1e-12,
                "ω = {omega}: {lag} vs {textbook}"
            );
            // A sine force lags by the same angle.
            let force = [complex_amplitude(0.0, f0)];
            let x = response(&mut system, omega, &force)[0];
            assert!((phase_lag(reference_phase(&force), x) - textbook).abs() < 1e-12);
        }
    }

    #[test]
    fn sdof_peak_height_and_half_power_points_are_exact() {
        let (m, k, f0): (f64, f64, f64) = (1.5, 600.0, 2.0);
        let omega_n = (k / m).sqrt();
        for zeta in [0.02, 0.05, 0.1, 0.3] {
            let c = 2.0 * zeta * (k * m).sqrt();
            let mut system = sdof(m, c, k);
            let omegas: Vec<f64> = (0..=300)
                .map(|i| omega_n * (0.2 + 1.8 * i as f64 / 300.0))
                .collect();
            let amplitude = |s: &mut DynamicStiffness, w: f64| {
                let mut x = [Complex64::new(0.0, 0.0)];
                s.solve(w, &[Complex64::new(f0, 0.0)], &mut x)
                    .then(|| x[0].norm())
            };
            let samples: Vec<f64> = omegas
                .iter()
                .map(|&w| amplitude(&mut system, w).unwrap_or(f64::NAN))
                .collect();
            let (peaks, minima) =
                peaks_of("x", &omegas, &samples, &mut |w| amplitude(&mut system, w));
            assert_eq!(peaks.len(), 1, "ζ = {zeta}");
            assert!(minima.is_empty());
            let peak = &peaks[0];
            let expected_omega = omega_n * (1.0 - 2.0 * zeta * zeta).sqrt();
            let expected_height = f0 / (2.0 * zeta * k * (1.0 - zeta * zeta).sqrt());
            assert!(
                (peak.omega - expected_omega).abs() < 1e-6 * omega_n,
                "ζ = {zeta}"
            );
            assert!((peak.amplitude - expected_height).abs() < 1e-12 * expected_height);
            // (1 − r²)² + (2ζr)² = 8ζ²(1 − ζ²): r² = 1 − 2ζ² ∓ 2ζ√(1 − ζ²)
            let root = 2.0 * zeta * (1.0 - zeta * zeta).sqrt();
            let lower = omega_n * (1.0 - 2.0 * zeta * zeta - root).sqrt();
            let upper = omega_n * (1.0 - 2.0 * zeta * zeta + root).sqrt();
            let (a, b) = peak
                .half_power
                .expect("both half-power points in the sweep");
            assert!((a - lower).abs() < 1e-9 * omega_n, "{a} vs {lower}");
            assert!((b - upper).abs() < 1e-9 * omega_n, "{b} vs {upper}");
            if zeta <= 0.05 {
                let estimate = peak.zeta.unwrap_or(f64::NAN);
                assert!((estimate - zeta).abs() < 0.05 * zeta, "ζ ≈ {estimate}");
            }
        }
    }

    #[test]
    fn a_peak_at_the_end_of_the_sweep_has_no_bandwidth() {
        let mut system = sdof(1.0, 0.1, 100.0);
        let omegas: Vec<f64> = (0..=100).map(|i| 9.0 + 0.0102 * i as f64).collect();
        let mut amp = |w: f64| {
            let mut x = [Complex64::new(0.0, 0.0)];
            system
                .solve(w, &[Complex64::new(1.0, 0.0)], &mut x)
                .then(|| x[0].norm())
        };
        let samples: Vec<f64> = omegas.iter().map(|&w| amp(w).unwrap_or(0.0)).collect();
        let (peaks, _) = peaks_of("x", &omegas, &samples, &mut amp);
        assert_eq!(peaks.len(), 1);
        assert_eq!(peaks[0].bandwidth, None);
        assert_eq!(peaks[0].zeta, None);
    }

    #[test]
    fn a_two_dof_receptance_matches_a_direct_complex_solve() {
        let m = [3.0, 0.2, 0.2, 1.0];
        let c = [0.5, -0.2, -0.2, 0.3];
        let k = [900.0, -300.0, -300.0, 300.0];
        let mut system =
            DynamicStiffness::new(2, m.to_vec(), c.to_vec(), k.to_vec()).expect("valid");
        for omega in [0.0, 3.0, 11.0, 17.5, 30.0, 120.0] {
            let z = DMatrix::from_fn(2, 2, |i, j| {
                Complex64::new(
                    k[2 * i + j] - omega * omega * m[2 * i + j],
                    omega * c[2 * i + j],
                )
            });
            let inverse = z.try_inverse().expect("regular");
            let x = response(
                &mut system,
                omega,
                &[Complex64::new(0.0, 0.0), Complex64::new(1.0, 0.0)],
            );
            for i in 0..2 {
                let expected = inverse[(i, 1)];
                assert!(
                    (x[i] - expected).norm() <= 1e-13 * expected.norm().max(1e-300),
                    "ω = {omega}"
                );
            }
        }
    }

    #[test]
    fn an_exact_undamped_resonance_is_singular() {
        let mut system = sdof(1.0, 0.0, 4.0);
        let mut x = [Complex64::new(0.0, 0.0)];
        assert!(!system.solve(2.0, &[Complex64::new(1.0, 0.0)], &mut x));
    }

    #[test]
    fn expressions_print_amplitude_frequency_and_phase() {
        assert_eq!(
            harmonic_expression(&[(0.25, 20.0, -1.5)]),
            "0.25*cos(20*t - 1.5)"
        );
        assert_eq!(
            harmonic_expression(&[(1.0, 1.0, 0.0), (0.5, 3.0, 0.25)]),
            "cos(t) + 0.5*cos(3*t + 0.25)"
        );
        assert_eq!(harmonic_expression(&[]), "0");
    }

    proptest! {
        #[test]
        fn elimination_agrees_with_nalgebra_lu(
            n in 1usize..5,
            seed in proptest::collection::vec(-10.0f64..10.0, 3 * 16 + 8),
            omega in 0.0f64..50.0,
        ) {
            let take = |offset: usize| seed[offset..offset + n * n].to_vec();
            // M = AᵀA + I keeps the mass positive definite.
            let a = DMatrix::from_row_slice(n, n, &take(0));
            let mass = a.transpose() * &a + DMatrix::identity(n, n);
            let mass: Vec<f64> = (0..n * n).map(|ij| mass[(ij / n, ij % n)]).collect();
            let damping = take(16);
            let stiffness = take(32);
            let force: Vec<Complex64> = (0..n).map(|i| Complex64::new(seed[48 + i], seed[48 + 4 + i % 4])).collect();
            let z = DMatrix::from_fn(n, n, |i, j| Complex64::new(
                stiffness[i * n + j] - omega * omega * mass[i * n + j], omega * damping[i * n + j]));
            let lu = z.clone().lu();
            prop_assume!(lu.determinant().norm() > 1e-6);
            let expected = lu.solve(&DVector::from_vec(force.clone())).expect("regular");
            let mut system = DynamicStiffness::new(n, mass, damping, stiffness).expect("valid");
            let mut x = vec![Complex64::new(0.0, 0.0); n];
            prop_assert!(system.solve(omega, &force, &mut x));
            let residual = &z * DVector::from_vec(x.clone()) - DVector::from_vec(force.clone());
            let size = z.iter().map(|v| v.norm()).fold(0.0, f64::max) * x.iter().map(|v| v.norm()).fold(0.0, f64::max) + 1.0;
            prop_assert!(residual.iter().all(|r| r.norm() <= 1e-9 * size));
            for i in 0..n {
                prop_assert!((x[i] - expected[i]).norm() <= 1e-6 * (1.0 + expected[i].norm()));
            }
        }
    }
}
