//! Harmonic forcing (spec §3.6), symbolically: the time-dependent part of
//! the residuals at rest, f(t) = −[E(q0, 0, 0, t) − E(q0, 0, 0)], written as
//! Σ a·cos(Ω t) + b·sin(Ω t) with a, b and Ω free of t and of the motion.
//! Terms in t whose coefficient involves a coordinate, velocity or
//! acceleration at q0 are parametric excitation and no forcing; terms in t
//! that are not such harmonics are reported as unrecognised.

use crate::symbolic::{Fun, FxMap, Id, Node, Num, Store, SymId, Tape};

/// One frequency of the forcing: f_i(t) = cos_i·cos(Ω t) + sin_i·sin(Ω t).
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicComponent {
    /// Ω, an expression in the constants only (printed `w`, `2*w`).
    pub omega: Id,
    /// The cosine amplitude on each coordinate.
    pub cos: Vec<Id>,
    /// The sine amplitude on each coordinate.
    pub sin: Vec<Id>,
}

/// The harmonic forcing of a model about one point at rest.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Forcing {
    /// One entry per distinct Ω, in the order first met.
    pub components: Vec<HarmonicComponent>,
    /// Terms in t that multiply a coordinate, velocity or acceleration
    /// (they change the linearisation with time: parametric excitation).
    pub parametric: bool,
    /// Terms in t that are no a·cos(Ω t + φ) with constant a, Ω, φ.
    pub unrecognised: bool,
}

impl Forcing {
    /// True when the residuals depend on time in any way.
    pub fn depends_on_time(&self) -> bool {
        !self.components.is_empty() || self.parametric || self.unrecognised
    }
}

/// Times at which a derivative of the time part is sampled to decide
/// whether it vanishes identically (no common period with usual Ω).
const SAMPLE_TIMES: [f64; 4] = [0.0, 0.371_293, 1.913_77, 4.302_511];

/// Relative size below which a sampled sum counts as cancelled to zero.
const CANCELLATION: f64 = 1e-9;

/// Extracts the harmonic forcing from the residuals `equations` (each
/// E_i = d/dt ∂T/∂q_i' − ∂T/∂q_i + ∂V/∂q_i + ∂D/∂q_i' − Q_i) about the point
/// `point` (SI, one value per coordinate).
pub fn harmonic_forcing(store: &mut Store, equations: &[Id], point: &[f64]) -> Forcing {
    let mut forcing = Forcing::default();
    let Some(t) = store.time_if_used() else {
        return forcing;
    };
    let coordinates = store.coordinates().to_vec();
    let n = coordinates.len();
    let mut position = FxMap::default();
    for (c, &q) in coordinates.iter().zip(point) {
        let value = if q == 0.0 {
            store.zero()
        } else {
            store.num(Num::Float(q))
        };
        position.insert(c[0], value);
    }
    let mut cos_parts: Vec<Vec<Vec<Id>>> = Vec::new();
    let mut sin_parts: Vec<Vec<Vec<Id>>> = Vec::new();
    let mut omegas: Vec<Id> = Vec::new();
    for (i, &equation) in equations.iter().enumerate().take(n) {
        let expanded = store.expand(equation);
        let timed: Vec<Id> = store
            .terms(expanded)
            .into_iter()
            .filter(|&term| store.depends_on(term, t))
            .collect();
        if timed.is_empty() {
            continue;
        }
        let time_part = store.add(&timed);
        if is_parametric(store, time_part, &coordinates, point, t) {
            forcing.parametric = true;
        }
        let at_rest = store.at_rest(time_part);
        let at_point = store.substitute(at_rest, &position);
        let minus = store.neg(at_point);
        let simplified = store.simplify(minus);
        let force = store.expand(simplified);
        for term in store.terms(force) {
            if !store.depends_on(term, t) {
                // A constant left over after substituting q0 (e.g. cos(0)·sin…
                // folding) is static, not forcing.
                continue;
            }
            let Some((omega, cos, sin)) = harmonic_term(store, term, t) else {
                forcing.unrecognised = true;
                continue;
            };
            let slot = match omegas.iter().position(|&o| o == omega) {
                Some(slot) => slot,
                None => {
                    omegas.push(omega);
                    cos_parts.push(vec![Vec::new(); n]);
                    sin_parts.push(vec![Vec::new(); n]);
                    omegas.len() - 1
                }
            };
            cos_parts[slot][i].push(cos);
            sin_parts[slot][i].push(sin);
        }
    }
    for (slot, &omega) in omegas.iter().enumerate() {
        let mut sum = |parts: &[Id]| {
            let total = store.add(parts);
            store.simplify(total)
        };
        let cos: Vec<Id> = cos_parts[slot].iter().map(|p| sum(p)).collect();
        let sin: Vec<Id> = sin_parts[slot].iter().map(|p| sum(p)).collect();
        let zero = store.zero();
        if cos.iter().chain(&sin).all(|&a| a == zero) {
            continue;
        }
        forcing
            .components
            .push(HarmonicComponent { omega, cos, sin });
    }
    forcing
}

/// True when some derivative of the time part with respect to a coordinate,
/// velocity or acceleration is not identically zero at (q0, 0, 0).
fn is_parametric(
    store: &mut Store,
    time_part: Id,
    coordinates: &[[SymId; 3]],
    point: &[f64],
    t: SymId,
) -> bool {
    let mut inputs: Vec<SymId> = coordinates.iter().map(|c| c[0]).collect();
    inputs.push(t);
    for c in coordinates {
        for &s in c {
            let d = store.diff(time_part, s);
            let d = store.at_rest(d);
            let d = store.expand(d);
            let terms = store.terms(d);
            let Ok(tape) = Tape::compile(store, &terms, &inputs) else {
                // Depends on something that is no constant: cannot be a forcing.
                return true;
            };
            let mut scratch = tape.scratch();
            let mut values = vec![0.0; terms.len()];
            let mut input_values: Vec<f64> = point.to_vec();
            input_values.push(0.0);
            for &time in &SAMPLE_TIMES {
                if let Some(last) = input_values.last_mut() {
                    *last = time;
                }
                tape.eval(&input_values, &mut scratch, &mut values);
                let sum: f64 = values.iter().sum();
                let size: f64 = values.iter().map(|v| v.abs()).sum();
                if !sum.is_finite() || sum.abs() > CANCELLATION * size {
                    return true;
                }
            }
        }
    }
    false
}

/// `c·cos(Ω t + φ)` or `c·sin(Ω t + φ)` with c, Ω, φ constant, as
/// (Ω > 0 in form, the cosine amplitude, the sine amplitude).
fn harmonic_term(store: &mut Store, term: Id, t: SymId) -> Option<(Id, Id, Id)> {
    let factors: Vec<Id> = match store.node(term) {
        Node::Mul(xs) => xs.to_vec(),
        _ => vec![term],
    };
    let mut trig: Option<(Fun, Id)> = None;
    let mut coefficient = Vec::with_capacity(factors.len());
    for f in factors {
        if !store.depends_on(f, t) {
            if !store.is_constant(f) {
                return None;
            }
            coefficient.push(f);
            continue;
        }
        match store.node(f) {
            Node::Call(fun @ (Fun::Sin | Fun::Cos), argument) if trig.is_none() => {
                trig = Some((*fun, *argument));
            }
            _ => return None,
        }
    }
    let (fun, argument) = trig?;
    let mut coefficient = store.mul(&coefficient);
    let omega = store.diff(argument, t);
    let mut omega = store.simplify(omega);
    if store.depends_on(omega, t) || !store.is_constant(omega) {
        return None;
    }
    let mut argument = argument;
    if store.looks_negative(omega) {
        // cos(−u) = cos(u), sin(−u) = −sin(u)
        omega = store.neg(omega);
        omega = store.simplify(omega);
        argument = store.neg(argument);
        if fun == Fun::Sin {
            coefficient = store.neg(coefficient);
        }
    }
    let ts = store.sym(t);
    let omega_t = store.mul2(omega, ts);
    let phase = store.sub(argument, omega_t);
    let phase = store.expand(phase);
    let phase = store.simplify(phase);
    if store.depends_on(phase, t) || !store.is_constant(phase) {
        return None;
    }
    let zero = store.zero();
    let (cos, sin) = if phase == zero {
        match fun {
            Fun::Cos => (coefficient, zero),
            _ => (zero, coefficient),
        }
    } else {
        // c·cos(Ωt + φ) = c cos φ·cos Ωt − c sin φ·sin Ωt
        // c·sin(Ωt + φ) = c sin φ·cos Ωt + c cos φ·sin Ωt
        let cos_phase = store.call(Fun::Cos, phase);
        let sin_phase = store.call(Fun::Sin, phase);
        let c_cos = store.mul2(coefficient, cos_phase);
        let c_sin = store.mul2(coefficient, sin_phase);
        match fun {
            Fun::Cos => (c_cos, store.neg(c_sin)),
            _ => (c_sin, c_cos),
        }
    };
    Some((omega, cos, sin))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::derive;

    fn forcing_of(source: &str) -> (Store, Forcing) {
        let model = crate::model::check_source(source, &[]).expect("valid model");
        let derived = derive(&model).expect("derivable");
        let mut store = derived.store.clone();
        let equations: Vec<Id> = derived.derivations.iter().map(|d| d.equation).collect();
        let point = vec![0.0; derived.coordinates.len()];
        let forcing = harmonic_forcing(&mut store, &equations, &point);
        (store, forcing)
    }

    fn texts(store: &Store, ids: &[Id]) -> Vec<String> {
        ids.iter().map(|&i| store.text(i)).collect()
    }

    #[test]
    fn a_cosine_force_keeps_its_sign() {
        let (store, f) = forcing_of(
            "param m = 1 kg\nparam k = 4 N/m\nparam F0 = 2 N\nparam w = 3 rad/s\n\
             coord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\nforce x = F0*cos(w*t)\n",
        );
        assert!(!f.parametric && !f.unrecognised);
        assert_eq!(f.components.len(), 1);
        assert_eq!(store.text(f.components[0].omega), "w");
        assert_eq!(texts(&store, &f.components[0].cos), ["F0"]);
        assert_eq!(texts(&store, &f.components[0].sin), ["0"]);
    }

    #[test]
    fn a_moving_support_drives_through_spring_and_damper() {
        let (store, f) = forcing_of(
            "param m = 1 kg\nparam k = 4 N/m\nparam c = 0.1 N*s/m\nparam Y = 0.01 m\n\
             param w = 3 rad/s\nlet y = Y*sin(w*t)\ncoord x m\nkinetic 1/2*m*x'^2\n\
             potential 1/2*k*(x - y)^2\ndissipation 1/2*c*(x' - y')^2\n",
        );
        assert!(!f.parametric && !f.unrecognised, "{f:?}");
        assert_eq!(f.components.len(), 1);
        let cos = store.text(f.components[0].cos[0]);
        let sin = store.text(f.components[0].sin[0]);
        assert!(
            cos.contains('c') && cos.contains('Y') && cos.contains('w'),
            "{cos}"
        );
        assert!(sin.contains('k') && sin.contains('Y'), "{sin}");
    }

    #[test]
    fn phases_and_negative_frequencies_are_normalised() {
        let (store, f) = forcing_of(
            "param F0 = 2 N\nparam w = 3 rad/s\nparam m = 1 kg\nparam k = 1 N/m\ncoord x m\n\
             kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\nforce x = F0*sin(-w*t) + F0*cos(w*t + 1)\n",
        );
        assert_eq!(f.components.len(), 1, "{f:?}");
        let c = &f.components[0];
        assert_eq!(store.text(c.omega), "w");
        let values = FxMap::default();
        // F0 cos(wt + 1) − F0 sin(wt) = F0 cos1 cos wt − F0 (sin1 + 1) sin wt
        let a = store.eval(c.cos[0], &values);
        let b = store.eval(c.sin[0], &values);
        assert!((a - 2.0 * 1f64.cos()).abs() < 1e-14, "{a}");
        assert!((b + 2.0 * (1f64.sin() + 1.0)).abs() < 1e-14, "{b}");
    }

    #[test]
    fn two_frequencies_are_two_components() {
        let (_, f) = forcing_of(
            "param w = 3 rad/s\nparam F = 1 N\nparam m = 1 kg\ncoord x m\nkinetic 1/2*m*x'^2\n\
             potential 1/2*m*w^2*x^2\nforce x = F*cos(w*t) + F*sin(2*w*t)\n",
        );
        assert_eq!(f.components.len(), 2);
    }

    #[test]
    fn a_time_varying_stiffness_is_parametric() {
        let (_, f) = forcing_of(
            "param k = 4 N/m\nparam m = 1 kg\nparam e = 0.1\nparam w = 3 rad/s\ncoord x m\n\
             kinetic 1/2*m*x'^2\npotential k*(1 + e*cos(w*t))*x^2/2\n",
        );
        assert!(f.parametric);
        assert!(f.components.is_empty());
    }

    #[test]
    fn other_time_dependence_is_unrecognised() {
        let (_, f) = forcing_of(
            "param w = 3 rad/s\nparam F = 1 N\nparam m = 1 kg\ncoord x m\nkinetic 1/2*m*x'^2\n\
             potential 1/2*m*w^2*x^2\nforce x = F*exp(-w*t)\n",
        );
        assert!(f.unrecognised && !f.parametric && f.components.is_empty());
        let (_, none) = forcing_of("coord x\nkinetic 1/2*x'^2\npotential 1/2*x^2\n");
        assert!(!none.depends_on_time());
    }
}
