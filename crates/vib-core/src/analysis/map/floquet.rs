//! Floquet labels on the map of a periodic model (§3.7, §3.10): the
//! periodic linearisation E(q, 0, 0, t), M, C, K compiled once with the
//! parameters as tape inputs after (q, t) (its machine code generated once
//! and shared by every thread), and the frequencies of the t-terms as
//! expressions of the parameters, so that a grid point costs its period,
//! one monodromy and its eigenvalues, never a new derivation. For one
//! coordinate each point also gives the transition margin
//! |tr Φ(T)| − (1 + det Φ(T)), continuous in the parameters and zero on
//! the transition curves: [`FloquetStudy::crossing`] finds its root on a
//! grid edge (the boundary snapped to the Floquet condition).

use super::MAP_BISECTION_TOLERANCE;
use crate::analysis::Stability;
use crate::analysis::floquet::{
    PeriodicSystem, Resonance, floquet_at, isolated_at, sample_times, singular_mass_at,
    unbalanced_at,
};
use crate::analysis::study::{ParameterSet, Study};
use crate::analysis::sweep::floquet::transition_condition;
use crate::mechanics::periodic::{
    common_period, frequency_expressions, periodic_linearization_with,
};
use crate::symbolic::{Backend, Evaluator, Id, Tape};

/// Most margin evaluations on one edge.
const MAX_CROSSING_STEPS: usize = 100;

/// A grid point whose margin is within this of 0 lies on the transition
/// curve (a tongue's tip on the axis ε = 0: there |tr Φ(T)| = 2 to
/// round-off, with either sign).
const ON_CURVE: f64 = 1e-9;

/// The periodic part of a map's study.
pub(crate) struct FloquetStudy {
    n: usize,
    /// E, M, C, K on (q, t, parameters…), machine code generated once.
    evaluator: Evaluator,
    /// The frequencies Ω_k on the parameters.
    frequencies: Tape,
}

/// One thread's evaluator and scratch.
pub(crate) struct FloquetWorkspace {
    evaluator: Option<Evaluator>,
    scratch: Vec<f64>,
    frequencies: Vec<f64>,
}

/// The Floquet result of one grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct FloquetPoint {
    /// §3.7's label.
    pub(crate) stability: Stability,
    /// For `unstable_parametric`: which resonance.
    pub(crate) resonance: Option<Resonance>,
    /// For one coordinate: |tr Φ(T)| − (1 + det Φ(T)).
    pub(crate) margin: Option<f64>,
    /// det Φ(T) (NaN where there is none).
    pub(crate) determinant: f64,
    /// Why the point has no multipliers, if it has none.
    pub(crate) failure: Option<FloquetGap>,
}

/// What a grid point's Floquet label leaves out: no multipliers (the point
/// is labelled `undetermined`), or a point that does not balance at every t.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum FloquetGap {
    /// The frequencies have no common period here (one is 0, or their
    /// ratio is irrational).
    NoPeriod,
    /// The point does not balance at every t (it is labelled all the same).
    Unbalanced,
    /// M(t) is singular somewhere in the period.
    SingularMass,
    /// The monodromy could not be integrated or its eigenvalues computed.
    Failed,
}

impl FloquetPoint {
    fn gap(gap: FloquetGap) -> FloquetPoint {
        FloquetPoint {
            stability: Stability::Undetermined,
            resonance: None,
            margin: None,
            determinant: f64::NAN,
            failure: Some(gap),
        }
    }
}

impl FloquetStudy {
    /// The periodic part of `study`'s model when its t-terms multiply the
    /// motion and are cos/sin of t (else `None`: the map then leaves the
    /// t-terms out with a note).
    pub(crate) fn new(study: &Study) -> Option<FloquetStudy> {
        if !study.linearization().time_terms.parametric {
            return None;
        }
        let derived = study.derived();
        let mut store = derived.store.clone();
        let equations: Vec<Id> = derived.derivations.iter().map(|d| d.equation).collect();
        let slopes = frequency_expressions(&mut store, &equations)?;
        if slopes.is_empty() {
            return None;
        }
        let frequencies = Tape::compile(&store, &slopes, study.symbols()).ok()?;
        let linearization =
            periodic_linearization_with(&mut store, &equations, study.symbols()).ok()?;
        let mut evaluator = Evaluator::new(linearization.tape, Backend::Native);
        evaluator.generate();
        Some(FloquetStudy {
            n: linearization.n,
            evaluator,
            frequencies,
        })
    }

    /// A fresh workspace for one thread.
    pub(crate) fn workspace(&self) -> FloquetWorkspace {
        FloquetWorkspace {
            evaluator: Some(self.evaluator.clone()),
            scratch: self.frequencies.scratch(),
            frequencies: vec![0.0; self.frequencies.outputs()],
        }
    }

    /// The label of the point at rest `q` of the parameter set `set`
    /// (`undetermined` where it is not isolated: K(t) is singular in one
    /// direction at every t, as `analyze` leaves it).
    pub(crate) fn at(
        &self,
        ws: &mut FloquetWorkspace,
        set: &ParameterSet,
        q: &[f64],
    ) -> FloquetPoint {
        self.frequencies
            .eval(&set.0, &mut ws.scratch, &mut ws.frequencies);
        let frequencies: Vec<f64> = ws.frequencies.iter().map(|w| w.abs()).collect();
        if frequencies.iter().any(|w| !(w.is_finite() && *w > 0.0)) {
            return FloquetPoint::gap(FloquetGap::NoPeriod);
        }
        let Some(periodicity) = common_period(&frequencies) else {
            return FloquetPoint::gap(FloquetGap::NoPeriod);
        };
        let evaluator = ws
            .evaluator
            .take()
            .unwrap_or_else(|| self.evaluator.clone());
        let mut system = PeriodicSystem::with_evaluator(self.n, evaluator, q, &set.0);
        let point = self.classify(&mut system, &periodicity);
        ws.evaluator = Some(system.into_evaluator());
        point
    }

    fn classify(
        &self,
        system: &mut PeriodicSystem,
        periodicity: &crate::mechanics::periodic::Periodicity,
    ) -> FloquetPoint {
        let times = sample_times(periodicity);
        // As `analyze`: equilibria that are not isolated are undetermined.
        // K(t) singular at every t in one direction makes the time-free
        // part's singular too, whether or not Newton's method saw it.
        if !isolated_at(system, &times) {
            return FloquetPoint {
                failure: None,
                ..FloquetPoint::gap(FloquetGap::Failed)
            };
        }
        // As `analyze`, a point that does not balance at every t is still
        // labelled (the map counts it in a note).
        let unbalanced = unbalanced_at(system, &times).is_some();
        if singular_mass_at(system, &times).is_some() {
            return FloquetPoint::gap(FloquetGap::SingularMass);
        }
        match floquet_at(system, periodicity.period) {
            Ok((stability, floquet)) => FloquetPoint {
                stability,
                resonance: floquet.resonance,
                margin: floquet.transition_margin(),
                determinant: floquet.determinant,
                failure: unbalanced.then_some(FloquetGap::Unbalanced),
            },
            Err(_) => FloquetPoint::gap(FloquetGap::Failed),
        }
    }

    /// The root of the transition margin between s0 and s1 on an edge,
    /// where the margins `f0`, `f1` at its ends (with det Φ(T) there)
    /// differ in sign: regula falsi with the Illinois modification until
    /// the bracket or the step is within [`MAP_BISECTION_TOLERANCE`]
    /// relative. An end on the curve itself ([`ON_CURVE`]) is the crossing.
    /// `margin(s)` gives the margin and det Φ(T) at s (`None` where there
    /// is none). Returns (s, the condition's name).
    pub(crate) fn crossing(
        [s0, s1]: [f64; 2],
        [(f0, det0), (f1, det1)]: [(f64, f64); 2],
        mut margin: impl FnMut(f64) -> Option<(f64, f64)>,
    ) -> Option<(f64, &'static str)> {
        if f0.abs() <= ON_CURVE && f1.abs() > ON_CURVE {
            return Some((s0, transition_condition(det0)));
        }
        if f1.abs() <= ON_CURVE && f0.abs() > ON_CURVE {
            return Some((s1, transition_condition(det1)));
        }
        // NaN margins never bracket a root.
        if (f0 * f1).partial_cmp(&0.0) != Some(std::cmp::Ordering::Less) {
            return None;
        }
        let (mut lo, mut f_lo, mut hi, mut f_hi) = (s0, f0, s1, f1);
        let mut side = 0i8;
        let mut determinant = f64::NAN;
        let mut last = f64::NAN;
        let mut root = lo + (hi - lo) / 2.0;
        for _ in 0..MAX_CROSSING_STEPS {
            let scale = lo.abs().max(hi.abs());
            let tolerance = MAP_BISECTION_TOLERANCE * scale;
            if (hi - lo).abs() <= tolerance {
                break;
            }
            let mut s = hi - f_hi * (hi - lo) / (f_hi - f_lo);
            if !(s > lo.min(hi) && s < lo.max(hi)) {
                s = lo + (hi - lo) / 2.0;
            }
            let (f, det) = margin(s)?;
            if !f.is_finite() {
                return None;
            }
            determinant = det;
            root = s;
            if f == 0.0 || (s - last).abs() <= tolerance {
                break;
            }
            last = s;
            if f.signum() == f_hi.signum() {
                (hi, f_hi) = (s, f);
                if side == -1 {
                    f_lo /= 2.0;
                }
                side = -1;
            } else {
                (lo, f_lo) = (s, f);
                if side == 1 {
                    f_hi /= 2.0;
                }
                side = 1;
            }
        }
        Some((root, transition_condition(determinant)))
    }
}
