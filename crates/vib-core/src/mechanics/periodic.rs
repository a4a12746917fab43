//! Periodic coefficients (spec §3.7), symbolically: whether the residuals
//! depend on t only through cos/sin(Ω_k t + φ) with constant Ω_k that share
//! a common period T (the smallest such, 2π over the greatest common
//! divisor of the Ω_k), and the time-dependent linearisation at rest — the
//! residual E(q, 0, 0, t) and the full Jacobians M(t) = ∂E/∂q'',
//! C(t) = ∂E/∂q', K(t) = ∂E/∂q at (q, 0, 0, t), compiled to one tape of
//! (q, t) — from which `analysis::floquet` builds the monodromy.

use crate::symbolic::{Fun, FxMap, Id, Node, Store, SymId, Tape};

/// Largest denominator accepted in the ratio of two frequencies: `w` and
/// `1.5*w` share a period, `w` and `sqrt(2)*w` do not.
const MAX_DENOMINATOR: i64 = 1_000;

/// Relative distance within which a ratio of frequencies is that rational.
const RATIO_TOLERANCE: f64 = 1e-12;

/// Most periods of the fastest frequency in one common period: beyond it
/// the frequencies are treated as incommensurate (a monodromy over 10⁴
/// fast cycles is no practical answer).
const MAX_HARMONIC: i64 = 10_000;

/// The common period of a periodic model.
#[derive(Debug, Clone, PartialEq)]
pub struct Periodicity {
    /// The distinct frequencies Ω_k of the t-terms (rad/s), ascending.
    pub frequencies: Vec<f64>,
    /// The fundamental ω0 = 2π/T: every Ω_k is an integer multiple of it.
    pub fundamental: f64,
    /// T, the smallest common period (s).
    pub period: f64,
    /// The largest Ω_k / ω0.
    pub highest_harmonic: i64,
}

/// How the residuals depend on t.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeDependence {
    /// Not at all.
    None,
    /// Only through cos/sin of constant multiples of t with a common period.
    Periodic(Periodicity),
    /// Otherwise (`t*x`, `exp(-t)`, incommensurate frequencies).
    NotPeriodic,
}

/// What one node of the walk is.
enum Visit {
    Skip,
    Time,
    Children(Vec<Id>),
    Trig(Id),
}

/// Decides whether `equations` (the residuals E_i) are periodic in t.
pub fn time_dependence(store: &mut Store, equations: &[Id]) -> TimeDependence {
    let Some(t) = store.time_if_used() else {
        return TimeDependence::None;
    };
    let Some(arguments) = trig_arguments(store, equations, t) else {
        return TimeDependence::NotPeriodic;
    };
    if arguments.is_empty() {
        return TimeDependence::None;
    }
    let mut frequencies = Vec::with_capacity(arguments.len());
    for argument in arguments {
        match frequency(store, argument, t) {
            Some(omega) => frequencies.push(omega),
            None => return TimeDependence::NotPeriodic,
        }
    }
    match common_period(&frequencies) {
        Some(periodicity) => TimeDependence::Periodic(periodicity),
        None => TimeDependence::NotPeriodic,
    }
}

/// The frequencies Ω_k of the t-terms as expressions of the parameters
/// (∂/∂t of each sin/cos argument), for callers that vary the parameters
/// (`vib map`): `None` where some t-term is not periodic in form or a
/// slope is not constant; empty where nothing depends on t.
pub fn frequency_expressions(store: &mut Store, equations: &[Id]) -> Option<Vec<Id>> {
    let Some(t) = store.time_if_used() else {
        return Some(Vec::new());
    };
    let arguments = trig_arguments(store, equations, t)?;
    let mut slopes = Vec::with_capacity(arguments.len());
    for argument in arguments {
        let slope = store.diff(argument, t);
        let slope = store.simplify(slope);
        if !store.is_constant(slope) {
            return None;
        }
        slopes.push(slope);
    }
    Some(slopes)
}

/// The arguments of the sin/cos that hold t, in walk order; `None` where t
/// appears outside any sin/cos (`t*x`, `exp(-t)`).
fn trig_arguments(store: &Store, equations: &[Id], t: SymId) -> Option<Vec<Id>> {
    let mut stack: Vec<Id> = equations
        .iter()
        .copied()
        .filter(|&e| store.depends_on(e, t))
        .collect();
    let mut seen: FxMap<Id, ()> = FxMap::default();
    let mut arguments: Vec<Id> = Vec::new();
    while let Some(x) = stack.pop() {
        if !store.may_depend(x, t) || seen.insert(x, ()).is_some() {
            continue;
        }
        let visit = match store.node(x) {
            Node::Num(_) => Visit::Skip,
            Node::Sym(s) if *s == t => Visit::Time,
            Node::Sym(_) => Visit::Skip,
            Node::Add(xs) | Node::Mul(xs) => Visit::Children(xs.to_vec()),
            Node::Pow(b, p) => Visit::Children(vec![*b, *p]),
            Node::Call(Fun::Sin | Fun::Cos, a) => Visit::Trig(*a),
            Node::Call(_, a) => Visit::Children(vec![*a]),
        };
        match visit {
            Visit::Skip => {}
            Visit::Time => return None,
            Visit::Children(children) => stack.extend(children),
            Visit::Trig(argument) => arguments.push(argument),
        }
    }
    Some(arguments)
}

/// Ω of an argument Ω t + φ(q) with Ω constant and non-zero, as |Ω|.
fn frequency(store: &mut Store, argument: Id, t: SymId) -> Option<f64> {
    let slope = store.diff(argument, t);
    let slope = store.simplify(slope);
    if !store.is_constant(slope) {
        return None;
    }
    let tape = Tape::compile(store, &[slope], &[]).ok()?;
    let mut out = [0.0];
    tape.eval(&[], &mut tape.scratch(), &mut out);
    let omega = out[0].abs();
    (omega.is_finite() && omega > 0.0).then_some(omega)
}

/// p/q with q ≤ [`MAX_DENOMINATOR`] within [`RATIO_TOLERANCE`] of `x` > 0,
/// by continued fractions.
fn rational(x: f64) -> Option<(i64, i64)> {
    let (mut p0, mut q0, mut p1, mut q1) = (0i64, 1i64, 1i64, 0i64);
    let mut rest = x;
    for _ in 0..40 {
        let a = rest.floor();
        if !(a.is_finite() && a < 1e12) {
            return None;
        }
        let a = a as i64;
        let p2 = a.checked_mul(p1)?.checked_add(p0)?;
        let q2 = a.checked_mul(q1)?.checked_add(q0)?;
        if q2 > MAX_DENOMINATOR {
            return None;
        }
        if (p2 as f64 / q2 as f64 - x).abs() <= RATIO_TOLERANCE * x {
            return Some((p2, q2));
        }
        (p0, q0, p1, q1) = (p1, q1, p2, q2);
        let fraction = rest - a as f64;
        if fraction <= 0.0 {
            return None;
        }
        rest = 1.0 / fraction;
    }
    None
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 { a.abs() } else { gcd(b, a % b) }
}

/// The smallest common period of the frequencies, if they have one.
pub fn common_period(frequencies: &[f64]) -> Option<Periodicity> {
    let mut distinct: Vec<f64> = Vec::new();
    for &omega in frequencies {
        if !distinct
            .iter()
            .any(|&d| (d - omega).abs() <= RATIO_TOLERANCE * d.max(omega))
        {
            distinct.push(omega);
        }
    }
    distinct.sort_by(f64::total_cmp);
    let base = *distinct.first()?;
    let ratios: Vec<(i64, i64)> = distinct
        .iter()
        .map(|&omega| rational(omega / base))
        .collect::<Option<_>>()?;
    // Ω_k = base·p_k/q_k = (base/L)·n_k with L = lcm(q_k); ω0 = (base/L)·gcd(n_k).
    let mut lcm = 1i64;
    for &(_, q) in &ratios {
        lcm = (lcm / gcd(lcm, q)).checked_mul(q)?;
    }
    let multiples: Vec<i64> = ratios
        .iter()
        .map(|&(p, q)| p.checked_mul(lcm / q))
        .collect::<Option<_>>()?;
    let divisor = multiples.iter().fold(0, |g, &n| gcd(g, n));
    if divisor == 0 {
        return None;
    }
    let highest = multiples.iter().copied().max()? / divisor;
    if highest > MAX_HARMONIC {
        return None;
    }
    let fundamental = base * divisor as f64 / lcm as f64;
    Some(Periodicity {
        frequencies: distinct,
        fundamental,
        period: std::f64::consts::TAU / fundamental,
        highest_harmonic: highest,
    })
}

/// The compiled time-dependent linearisation at rest of an n-coordinate
/// model: inputs (q_1 … q_n, t), outputs E_i(q, 0, 0, t) (n), then M, C, K
/// row-major (n² each).
#[derive(Debug, Clone)]
pub struct PeriodicLinearization {
    /// The number of coordinates.
    pub n: usize,
    /// The tape.
    pub tape: Tape,
}

/// Compiles E(q, 0, 0, t), M(q, t), C(q, t), K(q, t) from the residuals.
pub fn periodic_linearization(
    store: &mut Store,
    equations: &[Id],
) -> Result<PeriodicLinearization, crate::symbolic::UnboundSymbol> {
    periodic_linearization_with(store, equations, &[])
}

/// As [`periodic_linearization`], with `extra` symbols (parameters) as
/// tape inputs after t: inputs (q_1 … q_n, t, extra…).
pub fn periodic_linearization_with(
    store: &mut Store,
    equations: &[Id],
    extra: &[SymId],
) -> Result<PeriodicLinearization, crate::symbolic::UnboundSymbol> {
    let coordinates = store.coordinates().to_vec();
    let n = coordinates.len();
    let t = store.time();
    let mut residual = Vec::with_capacity(n);
    let mut mass = Vec::with_capacity(n * n);
    let mut damping = Vec::with_capacity(n * n);
    let mut stiffness = Vec::with_capacity(n * n);
    for i in 0..n {
        let equation = equations.get(i).copied().unwrap_or(store.zero());
        let at_rest = store.at_rest(equation);
        residual.push(at_rest);
        for c in &coordinates {
            let m = store.diff(equation, c[2]);
            mass.push(store.at_rest(m));
            let d = store.diff(equation, c[1]);
            damping.push(store.at_rest(d));
            stiffness.push(store.diff(at_rest, c[0]));
        }
    }
    let mut outputs = residual;
    outputs.extend(mass);
    outputs.extend(damping);
    outputs.extend(stiffness);
    let mut inputs: Vec<SymId> = coordinates.iter().map(|c| c[0]).collect();
    inputs.push(t);
    inputs.extend_from_slice(extra);
    let tape = Tape::compile(store, &outputs, &inputs)?;
    Ok(PeriodicLinearization { n, tape })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::derive;

    fn dependence(source: &str) -> TimeDependence {
        let model = crate::model::check_source(source, &[]).expect("valid model");
        let mut derived = derive(&model).expect("derivable");
        let equations: Vec<Id> = derived.derivations.iter().map(|d| d.equation).collect();
        time_dependence(&mut derived.store, &equations)
    }

    const HEAD: &str = "param w = 2 rad/s\nparam e = 0.1\nparam r = 0.1 1/s\nparam m = 1 kg\n\
                        param k = 1 N/m\ncoord x m\nkinetic 1/2*m*x'^2\n";

    #[test]
    fn harmonics_of_one_frequency_have_its_period() {
        let TimeDependence::Periodic(p) = dependence(&format!(
            "{HEAD}potential 1/2*k*(1 + e*cos(w*t) + e*sin(2*w*t))*x^2\n"
        )) else {
            panic!("periodic");
        };
        assert_eq!(p.frequencies, [2.0, 4.0]);
        assert!((p.period - std::f64::consts::PI).abs() < 1e-15);
        assert_eq!(p.highest_harmonic, 2);
    }

    #[test]
    fn rational_ratios_share_the_longer_period() {
        // 2 and 3 rad/s: ω0 = 1 rad/s, T = 2π.
        let p = common_period(&[2.0, 3.0]).expect("commensurate");
        assert!((p.period - std::f64::consts::TAU).abs() < 1e-14);
        assert_eq!(p.highest_harmonic, 3);
        let p = common_period(&[1.0, 1.5]).expect("commensurate");
        assert!((p.fundamental - 0.5).abs() < 1e-15);
    }

    #[test]
    fn incommensurate_and_non_harmonic_terms_are_not_periodic() {
        assert!(common_period(&[1.0, std::f64::consts::SQRT_2]).is_none());
        assert_eq!(
            dependence(&format!("{HEAD}potential 1/2*k*(1 + r*t)*x^2\n")),
            TimeDependence::NotPeriodic
        );
        assert_eq!(
            dependence(&format!("{HEAD}potential 1/2*k*(1 + e*exp(-w*t))*x^2\n")),
            TimeDependence::NotPeriodic
        );
        assert_eq!(
            dependence(&format!(
                "{HEAD}potential 1/2*k*(1 + e*cos(w*t) + e*cos(sqrt(2)*w*t))*x^2\n"
            )),
            TimeDependence::NotPeriodic
        );
        assert_eq!(
            dependence(&format!("{HEAD}potential 1/2*k*x^2\n")),
            TimeDependence::None
        );
    }
}
