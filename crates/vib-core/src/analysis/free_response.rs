//! The closed-form free response of one linearised coordinate,
//! `m x'' + c x' + k x = 0` from `x(0) = x0`, `x'(0) = v0` (spec §3.5), in
//! the course's four forms, with a printable expression.

use serde::Serialize;

use std::f64::consts::PI;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::{Serializer, ser::SerializeMap};

use super::modes::{ModalBasis, Mode};
use super::stability::StateEigen;

/// Significant digits of the numbers in printed expressions (§3.5).
const EXPRESSION_DIGITS: usize = 6;

/// Formats `x` with 6 significant digits ([`crate::format::format_significant`]).
pub fn format_number(x: f64) -> String {
    crate::format::format_significant(x, EXPRESSION_DIGITS)
}

fn serialize_expressions<S: Serializer>(
    expressions: &[(String, String)],
    serializer: S,
) -> Result<S::Ok, S::Error> {
    let mut map = serializer.serialize_map(Some(expressions.len()))?;
    for (name, value) in expressions {
        map.serialize_entry(name, value)?;
    }
    map.end()
}

/// `ζ ≤ this` is treated as undamped (as for modes).
const UNDAMPED_TOLERANCE: f64 = 1e-12;
/// `|ζ − 1| ≤ this` is critically damped.
const CRITICAL_TOLERANCE: f64 = 1e-9;

/// Which closed form the free response takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ResponseForm {
    /// `A sin(ω_n t + φ)`.
    Undamped,
    /// `A e^(−ζω_n t) sin(ω_d t + φ)`.
    Underdamped,
    /// `(a1 + a2 t) e^(−ω_n t)`.
    CriticallyDamped,
    /// `e^(−ζω_n t)(a1 e^(−ω_n√(ζ²−1) t) + a2 e^(ω_n√(ζ²−1) t))`.
    Overdamped,
    /// Several coordinates: a sum over the modes (modal superposition).
    Modal,
}

/// A closed-form free response. Serializes with the keys of spec §4.1 in
/// order (`equilibrium, form, amplitude, phase, a1, a2, expression`); the
/// other fields are for reports and evaluation and are not serialized.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FreeResponse {
    /// Index of the equilibrium the model was linearised about; 0 from
    /// [`free_response`], set by the caller.
    pub equilibrium: usize,
    /// The closed form.
    pub form: ResponseForm,
    /// `A` of the undamped and underdamped forms.
    pub amplitude: Option<f64>,
    /// `φ` (rad) of the undamped and underdamped forms.
    pub phase: Option<f64>,
    /// `a1` of the critically damped and overdamped forms.
    pub a1: Option<f64>,
    /// `a2` of the critically damped and overdamped forms.
    pub a2: Option<f64>,
    /// `x(t)` with numbers, e.g. `0.0100004*exp(-1.11789*t)*sin(132.037*t + 1.56233)`;
    /// for several coordinates the first coordinate's.
    pub expression: String,
    /// One expression per coordinate, in coordinate order.
    #[serde(serialize_with = "serialize_expressions")]
    pub expressions: Vec<(String, String)>,
    /// Natural frequency ω_n = √(k/m) (rad/s).
    #[serde(skip)]
    pub omega_n: f64,
    /// Damping ratio ζ = c / (2√(km)).
    #[serde(skip)]
    pub zeta: f64,
    /// Damped frequency ω_d = ω_n√(1 − ζ²) of the underdamped form.
    #[serde(skip)]
    pub omega_d: Option<f64>,
    /// Peak velocity ω_n A of the undamped form.
    #[serde(skip)]
    pub v_max: Option<f64>,
    /// Peak acceleration ω_n² A of the undamped form.
    #[serde(skip)]
    pub a_max: Option<f64>,
}

/// The free response of `m x'' + c x' + k x = 0` from `x0`, `v0`; `None`
/// unless the model is stable (m > 0, k > 0, c ≥ 0) and all inputs finite.
/// Critically damped when |ζ − 1| ≤ 1e-9, undamped when ζ ≤ 1e-12.
pub fn free_response(m: f64, c: f64, k: f64, x0: f64, v0: f64) -> Option<FreeResponse> {
    if ![m, c, k, x0, v0].iter().all(|value| value.is_finite()) || m <= 0.0 || k <= 0.0 || c < 0.0 {
        return None;
    }
    let omega_n = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    if !omega_n.is_finite() || !zeta.is_finite() || omega_n == 0.0 {
        return None;
    }
    let base = FreeResponse {
        equilibrium: 0,
        form: ResponseForm::Undamped,
        amplitude: None,
        phase: None,
        a1: None,
        a2: None,
        expression: String::new(),
        expressions: Vec::new(),
        omega_n,
        zeta,
        omega_d: None,
        v_max: None,
        a_max: None,
    };
    let mut response = if zeta <= UNDAMPED_TOLERANCE {
        FreeResponse {
            amplitude: Some((omega_n * x0).hypot(v0) / omega_n),
            phase: Some((omega_n * x0).atan2(v0)),
            v_max: Some((omega_n * x0).hypot(v0)),
            a_max: Some(omega_n * (omega_n * x0).hypot(v0)),
            ..base
        }
    } else if (zeta - 1.0).abs() <= CRITICAL_TOLERANCE {
        FreeResponse {
            form: ResponseForm::CriticallyDamped,
            a1: Some(x0),
            a2: Some(v0 + omega_n * x0),
            ..base
        }
    } else if zeta < 1.0 {
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        let shifted_velocity = v0 + zeta * omega_n * x0;
        FreeResponse {
            form: ResponseForm::Underdamped,
            amplitude: Some(shifted_velocity.hypot(x0 * omega_d) / omega_d),
            phase: Some((x0 * omega_d).atan2(shifted_velocity)),
            omega_d: Some(omega_d),
            ..base
        }
    } else {
        let root = (zeta * zeta - 1.0).sqrt();
        let denominator = 2.0 * omega_n * root;
        FreeResponse {
            form: ResponseForm::Overdamped,
            a1: Some((-v0 + (-zeta + root) * omega_n * x0) / denominator),
            a2: Some((v0 + (zeta + root) * omega_n * x0) / denominator),
            ..base
        }
    };
    response.expression = response.build_expression();
    Some(response)
}

impl FreeResponse {
    /// x(t) of the closed form.
    pub fn evaluate(&self, t: f64) -> f64 {
        let omega_n = self.omega_n;
        let zeta = self.zeta;
        let amplitude = self.amplitude.unwrap_or(0.0);
        let phase = self.phase.unwrap_or(0.0);
        let a1 = self.a1.unwrap_or(0.0);
        let a2 = self.a2.unwrap_or(0.0);
        match self.form {
            ResponseForm::Undamped => amplitude * (omega_n * t + phase).sin(),
            ResponseForm::Underdamped => {
                let omega_d = self.omega_d.unwrap_or(omega_n);
                amplitude * (-zeta * omega_n * t).exp() * (omega_d * t + phase).sin()
            }
            ResponseForm::CriticallyDamped => (a1 + a2 * t) * (-omega_n * t).exp(),
            ResponseForm::Overdamped => {
                let (fast, slow) = self.overdamped_rates();
                a1 * (-fast * t).exp() + a2 * (-slow * t).exp()
            }
            // The modal sum is evaluated from its terms, not from one closed form.
            ResponseForm::Modal => f64::NAN,
        }
    }

    /// Decay rates ω_n(ζ + √(ζ²−1)) and ω_n(ζ − √(ζ²−1)) of the overdamped
    /// form; the slow one as ω_n / (ζ + √(ζ²−1)) to avoid cancellation.
    fn overdamped_rates(&self) -> (f64, f64) {
        let root = (self.zeta * self.zeta - 1.0).max(0.0).sqrt();
        let sum = self.zeta + root;
        (self.omega_n * sum, self.omega_n / sum)
    }

    /// The printable `x(t)`.
    fn build_expression(&self) -> String {
        let amplitude = self.amplitude.unwrap_or(0.0);
        let phase = self.phase.unwrap_or(0.0);
        let a1 = self.a1.unwrap_or(0.0);
        let a2 = self.a2.unwrap_or(0.0);
        match self.form {
            ResponseForm::Undamped => {
                if amplitude == 0.0 {
                    return "0".to_string();
                }
                format!(
                    "{}sin({})",
                    factor(amplitude),
                    linear_phase(self.omega_n, phase)
                )
            }
            ResponseForm::Underdamped => {
                if amplitude == 0.0 {
                    return "0".to_string();
                }
                format!(
                    "{}exp({})*sin({})",
                    factor(amplitude),
                    rate_times_t(-self.zeta * self.omega_n),
                    linear_phase(self.omega_d.unwrap_or(self.omega_n), phase)
                )
            }
            ResponseForm::CriticallyDamped => {
                let terms = sum_of_terms(&[(a1, String::new()), (a2, "t".to_string())]);
                let decay = format!("exp({})", rate_times_t(-self.omega_n));
                match terms {
                    None => "0".to_string(),
                    Some((text, 1)) => format!("{text}*{decay}"),
                    Some((text, _)) => format!("({text})*{decay}"),
                }
            }
            ResponseForm::Overdamped => {
                let root = (self.zeta * self.zeta - 1.0).max(0.0).sqrt();
                let spread = self.omega_n * root;
                let terms = sum_of_terms(&[
                    (a1, format!("exp({})", rate_times_t(-spread))),
                    (a2, format!("exp({})", rate_times_t(spread))),
                ]);
                let decay = format!("exp({})", rate_times_t(-self.zeta * self.omega_n));
                match terms {
                    None => "0".to_string(),
                    Some((text, 1)) => format!("{decay}*{text}"),
                    Some((text, _)) => format!("{decay}*({text})"),
                }
            }
            ResponseForm::Modal => self.expression.clone(),
        }
    }

    /// This closed form with every coefficient times `factor` (one mode's
    /// share of one coordinate).
    fn scaled(&self, factor: f64) -> FreeResponse {
        let mut copy = self.clone();
        copy.amplitude = self.amplitude.map(|a| a * factor);
        copy.a1 = self.a1.map(|a| a * factor);
        copy.a2 = self.a2.map(|a| a * factor);
        copy.expression = copy.build_expression();
        copy
    }
}

/// Joins terms with ` + ` / ` - ` (a term's own leading `-` becomes the
/// operator); `0` terms are left out, an empty sum is `0`.
fn join_terms(terms: &[String]) -> String {
    let mut text = String::new();
    for term in terms.iter().filter(|t| t.as_str() != "0") {
        let (negative, body) = match term.strip_prefix('-') {
            Some(rest) => (true, rest),
            None => (false, term.as_str()),
        };
        if text.is_empty() {
            text = term.clone();
        } else {
            text.push_str(if negative { " - " } else { " + " });
            text.push_str(body);
        }
    }
    if text.is_empty() {
        "0".to_string()
    } else {
        text
    }
}

/// An angle in (−π, π].
fn wrap_phase(angle: f64) -> f64 {
    let wrapped = (angle + PI).rem_euclid(2.0 * PI) - PI;
    if wrapped <= -PI {
        wrapped + 2.0 * PI
    } else {
        wrapped
    }
}

/// The linearisation a several-coordinate free response is built from.
pub struct ModalProblem<'a> {
    /// M, C, K at the equilibrium.
    pub matrices: (&'a DMatrix<f64>, &'a DMatrix<f64>, &'a DMatrix<f64>),
    /// Which modes describe it.
    pub basis: ModalBasis,
    /// The modes (normal modes for the normal basis).
    pub modes: &'a [Mode],
    /// The state eigenvalues and eigenvectors.
    pub eigen: &'a StateEigen,
    /// Coordinate names.
    pub names: &'a [String],
}

/// The free response of several coordinates from the displacement `x0`
/// (from the equilibrium) and velocity `v0` by modal superposition (§3.5):
/// for a classical system each normal mode's own closed form, otherwise
/// Σ c_k v_k e^(λ_k t) over the state eigenvectors, written as damped sines
/// and exponentials. `None` where a mode does not oscillate or the
/// eigenvectors do not span the state space.
pub fn modal_free_response(problem: &ModalProblem, x0: &[f64], v0: &[f64]) -> Option<FreeResponse> {
    let n = problem.names.len();
    if x0.len() != n || v0.len() != n || !x0.iter().chain(v0).all(|v| v.is_finite()) {
        return None;
    }
    let per_coordinate: Vec<Vec<String>> = match problem.basis {
        ModalBasis::Normal => normal_terms(problem, x0, v0)?,
        ModalBasis::Complex => complex_terms(problem, x0, v0)?,
    };
    let expressions: Vec<(String, String)> = problem
        .names
        .iter()
        .zip(&per_coordinate)
        .map(|(name, terms)| (name.clone(), join_terms(terms)))
        .collect();
    Some(FreeResponse {
        equilibrium: 0,
        form: ResponseForm::Modal,
        amplitude: None,
        phase: None,
        a1: None,
        a2: None,
        expression: expressions.first().map(|e| e.1.clone()).unwrap_or_default(),
        expressions,
        omega_n: 0.0,
        zeta: 0.0,
        omega_d: None,
        v_max: None,
        a_max: None,
    })
}

/// Each normal mode's closed form η_k(t) times its shape: x = Σ φ_k η_k.
fn normal_terms(problem: &ModalProblem, x0: &[f64], v0: &[f64]) -> Option<Vec<Vec<String>>> {
    let n = problem.names.len();
    let (mass, _, _) = problem.matrices;
    let x = DVector::from_column_slice(x0);
    let v = DVector::from_column_slice(v0);
    let mut terms = vec![Vec::new(); n];
    for mode in problem.modes {
        let phi = DVector::from_iterator(n, mode.shape.iter().map(|(_, value)| *value));
        let modal_mass = phi.dot(&(mass * &phi));
        let eta0 = phi.dot(&(mass * &x)) / modal_mass;
        let eta_rate0 = phi.dot(&(mass * &v)) / modal_mass;
        if eta0 == 0.0 && eta_rate0 == 0.0 {
            continue;
        }
        let omega = mode.omega_n.filter(|&w| w > 0.0)?;
        let zeta = mode.zeta.unwrap_or(0.0).max(0.0);
        let response = free_response(1.0, 2.0 * zeta * omega, omega * omega, eta0, eta_rate0)?;
        for (j, slot) in terms.iter_mut().enumerate() {
            if phi[j] != 0.0 {
                slot.push(response.scaled(phi[j]).expression);
            }
        }
    }
    Some(terms)
}

/// Σ c_k v_k e^(λ_k t) with c solving V c = [x0, v0]; a conjugate pair is
/// one damped sine, a real eigenvalue one exponential.
fn complex_terms(problem: &ModalProblem, x0: &[f64], v0: &[f64]) -> Option<Vec<Vec<String>>> {
    let n = problem.names.len();
    let eigen = problem.eigen;
    let size = eigen.vectors.nrows();
    if size != 2 * n || eigen.values.len() != size {
        return None;
    }
    let start = DVector::from_iterator(
        size,
        x0.iter().chain(v0).map(|&value| Complex64::new(value, 0.0)),
    );
    let coefficients = eigen.vectors.clone().lu().solve(&start)?;
    let back = &eigen.vectors * &coefficients;
    let scale = start.camax().max(f64::MIN_POSITIVE);
    if (back - &start).camax() > 1e-8 * scale || coefficients.iter().any(|c| !c.re.is_finite()) {
        return None;
    }
    let mut order: Vec<usize> = (0..size).filter(|&k| eigen.values[k].im >= 0.0).collect();
    order.sort_by(|&a, &b| eigen.values[a].norm().total_cmp(&eigen.values[b].norm()));
    let mut terms = vec![Vec::new(); n];
    for k in order {
        let lambda = eigen.values[k];
        for (j, slot) in terms.iter_mut().enumerate() {
            let share = coefficients[k] * eigen.vectors[(j, k)];
            let text = if lambda.im > 0.0 {
                let amplitude = 2.0 * share.norm();
                if format_number(amplitude) == "0" || amplitude <= 1e-12 * scale {
                    continue;
                }
                let phase = wrap_phase(share.arg() + PI / 2.0);
                let oscillation = format!("sin({})", linear_phase(lambda.im, phase));
                if lambda.re == 0.0 {
                    format!("{}{oscillation}", factor(amplitude))
                } else {
                    format!(
                        "{}exp({})*{oscillation}",
                        factor(amplitude),
                        rate_times_t(lambda.re)
                    )
                }
            } else {
                let amount = share.re;
                if format_number(amount) == "0" || amount.abs() <= 1e-12 * scale {
                    continue;
                }
                format!("{}exp({})", factor(amount), rate_times_t(lambda.re))
            };
            slot.push(text);
        }
    }
    Some(terms)
}

/// `"A*"`, or `""` / `"-"` when A prints as ±1.
fn factor(value: f64) -> String {
    match format_number(value).as_str() {
        "1" => String::new(),
        "-1" => "-".to_string(),
        text => format!("{text}*"),
    }
}

/// `"r*t"` with the sign in front (`-1.1179*t`, `t`).
fn rate_times_t(rate: f64) -> String {
    format!("{}t", factor(rate))
}

/// `"ω*t + φ"` / `"ω*t - φ"` / `"ω*t"`.
fn linear_phase(omega: f64, phase: f64) -> String {
    let argument = rate_times_t(omega);
    let printed = format_number(phase.abs());
    if printed == "0" {
        argument
    } else if phase < 0.0 {
        format!("{argument} - {printed}")
    } else {
        format!("{argument} + {printed}")
    }
}

/// Joins `coefficient*term` pairs with ` + ` / ` - `, dropping zero
/// coefficients; also returns how many terms were kept.
fn sum_of_terms(terms: &[(f64, String)]) -> Option<(String, usize)> {
    let mut text = String::new();
    let mut count = 0;
    for (coefficient, term) in terms {
        let printed = format_number(coefficient.abs());
        if printed == "0" {
            continue;
        }
        let magnitude = match (printed.as_str(), term.is_empty()) {
            (_, true) => printed.clone(),
            ("1", false) => term.clone(),
            (_, false) => format!("{printed}*{term}"),
        };
        let negative = *coefficient < 0.0;
        if count == 0 {
            text = if negative {
                format!("-{magnitude}")
            } else {
                magnitude
            };
        } else {
            text.push_str(if negative { " - " } else { " + " });
            text.push_str(&magnitude);
        }
        count += 1;
    }
    (count > 0).then_some((text, count))
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;
    use proptest::prelude::*;

    /// Checks x(0) = x0, x'(0) = v0 (central differences) and the ODE
    /// residual at `times`, relative to the size of the terms.
    fn check_solves_ode(
        response: &FreeResponse,
        m: f64,
        c: f64,
        k: f64,
        x0: f64,
        v0: f64,
        times: &[f64],
    ) {
        let omega_n = response.omega_n;
        let zeta = response.zeta;
        let size = x0.abs() + v0.abs() / omega_n;
        // The slowest decay of the solution bounds |x(t)| up to a constant.
        let envelope = |t: f64| match response.form {
            ResponseForm::Undamped | ResponseForm::Underdamped => (-zeta * omega_n * t).exp(),
            ResponseForm::CriticallyDamped => (1.0 + omega_n * t) * (-omega_n * t).exp(),
            ResponseForm::Overdamped => (-omega_n / (zeta + (zeta * zeta - 1.0).sqrt()) * t).exp(),
            ResponseForm::Modal => unreachable!("one coordinate has a closed form"),
        };
        let step = 1e-3 / omega_n.max(c / m);
        let derivative =
            |t: f64| (response.evaluate(t + step) - response.evaluate(t - step)) / (2.0 * step);
        let second = |t: f64| {
            (response.evaluate(t + step) - 2.0 * response.evaluate(t) + response.evaluate(t - step))
                / (step * step)
        };
        assert!((response.evaluate(0.0) - x0).abs() <= 1e-12 * size, "x(0)");
        assert!(
            (derivative(0.0) - v0).abs() <= 1e-6 * size * omega_n.max(c / m),
            "x'(0)"
        );
        for &t in times {
            let residual = m * second(t) + c * derivative(t) + k * response.evaluate(t);
            let scale = (k + c * omega_n.max(c / m)) * size * envelope(t);
            assert!(
                residual.abs() <= 1e-6 * scale,
                "residual {residual} at t = {t} (scale {scale})"
            );
        }
    }

    #[test]
    fn bolt_is_underdamped_with_the_course_numbers() {
        let (m, k, c, x0) = (0.0492, 857.8, 0.11, 0.01);
        let response = free_response(m, c, k, x0, 0.0).unwrap();
        assert_eq!(response.form, ResponseForm::Underdamped);
        let omega_n = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
        assert!((omega_n - 132.04).abs() < 0.005 && (zeta - 0.008466).abs() < 1e-6);
        // φ = atan(ω_d / (ζ ω_n)) = π/2 − atan(ζ ω_n / ω_d).
        let phase = PI / 2.0 - (zeta * omega_n / omega_d).atan();
        assert!((response.phase.unwrap() - phase).abs() < 1e-14);
        assert!((response.phase.unwrap() - 1.5624).abs() < 1e-4);
        assert!((response.amplitude.unwrap() - x0 * omega_n / omega_d).abs() < 1e-15);
        assert_eq!(response.a1, None);
        assert_eq!(
            response.expression,
            format!(
                "0.0100004*exp(-{})*sin({}*t + {})",
                format_number(c / (2.0 * m)) + "*t",
                format_number(omega_d),
                format_number(phase)
            )
        );
        assert!(
            response
                .expression
                .starts_with("0.0100004*exp(-1.11789*t)*sin(132.037*t + 1.56233)")
        );
        check_solves_ode(&response, m, c, k, x0, 0.0, &[0.001, 0.013, 0.1, 0.5]);
    }

    #[test]
    fn leg_matches_the_course_example() {
        let omega_n = 2.0 * PI * 20.0;
        let zeta = 0.224;
        let m = 1.0;
        let k = omega_n * omega_n;
        let c = 2.0 * zeta * omega_n;
        let response = free_response(m, c, k, 0.0, 0.6).unwrap();
        assert_eq!(response.form, ResponseForm::Underdamped);
        assert!((response.omega_d.unwrap() - 122.47).abs() < 0.005);
        assert!((response.amplitude.unwrap() - 0.6 / response.omega_d.unwrap()).abs() < 1e-15);
        assert!((response.amplitude.unwrap() - 0.005).abs() < 1.5e-4);
        assert!((response.zeta * response.omega_n - 28.15).abs() < 0.005);
        assert_eq!(response.phase, Some(0.0));
        assert_eq!(
            response.expression,
            "0.00489914*exp(-28.1487*t)*sin(122.47*t)"
        );
        check_solves_ode(&response, m, c, k, 0.0, 0.6, &[0.002, 0.02, 0.05]);
        // Undamped: peak acceleration ω_n² A = ω_n v0 = 75.398 m/s² (course: 75.396).
        let undamped = free_response(m, 0.0, k, 0.0, 0.6).unwrap();
        assert!((undamped.a_max.unwrap() - 0.6 * omega_n).abs() < 1e-12);
        assert!((undamped.v_max.unwrap() - 0.6).abs() < 1e-15);
    }

    #[test]
    fn bolt_without_damping_is_a_sine() {
        let (m, k, x0) = (0.0492, 857.8, 0.01);
        let response = free_response(m, 0.0, k, x0, 0.0).unwrap();
        assert_eq!(response.form, ResponseForm::Undamped);
        assert_eq!(response.amplitude, Some(x0));
        assert_eq!(response.phase, Some(PI / 2.0));
        assert_eq!(response.expression, "0.01*sin(132.042*t + 1.5708)");
        check_solves_ode(&response, m, 0.0, k, x0, 0.0, &[0.003, 0.5, 3.0]);
    }

    #[test]
    fn critically_damped_form() {
        // m = 1, k = 2.25, c = 3: ω_n = 1.5, ζ = 1.
        let response = free_response(1.0, 3.0, 2.25, 0.0004, 0.001).unwrap();
        assert_eq!(response.form, ResponseForm::CriticallyDamped);
        assert_eq!(response.a1, Some(0.0004));
        assert!((response.a2.unwrap() - (0.001 + 1.5 * 0.0004)).abs() < 1e-18);
        assert_eq!(response.amplitude, None);
        assert_eq!(response.expression, "(0.0004 + 0.0016*t)*exp(-1.5*t)");
        check_solves_ode(&response, 1.0, 3.0, 2.25, 0.0004, 0.001, &[0.1, 1.0, 4.0]);
    }

    #[test]
    fn overdamped_form() {
        // m = 1, k = 2.75, c = 6: ω_n = √2.75, ζω_n = 3, ω_n√(ζ²−1) = √(9 − 2.75) = 2.5.
        let (m, c, k, x0, v0) = (1.0, 6.0, 2.75, 0.02, -0.1);
        let response = free_response(m, c, k, x0, v0).unwrap();
        assert_eq!(response.form, ResponseForm::Overdamped);
        let a1 = response.a1.unwrap();
        let a2 = response.a2.unwrap();
        // x = a1 e^(−5.5 t) + a2 e^(−0.5 t): a1 + a2 = x0, −5.5 a1 − 0.5 a2 = v0.
        assert!((a1 + a2 - x0).abs() < 1e-15);
        assert!((-5.5 * a1 - 0.5 * a2 - v0).abs() < 1e-14);
        assert_eq!(
            response.expression,
            format!(
                "exp(-3*t)*({}*exp(-2.5*t) + {}*exp(2.5*t))",
                format_number(a1),
                format_number(a2)
            )
        );
        check_solves_ode(&response, m, c, k, x0, v0, &[0.1, 1.0, 10.0]);
        let negative = free_response(1.0, 6.0, 2.75, 0.0, 1.0).unwrap();
        assert_eq!(
            negative.expression,
            "exp(-3*t)*(-0.2*exp(-2.5*t) + 0.2*exp(2.5*t))"
        );
    }

    #[test]
    fn unstable_or_invalid_models_have_none() {
        assert!(free_response(1.0, 0.1, -1.0, 1.0, 0.0).is_none());
        assert!(free_response(1.0, 0.1, 0.0, 1.0, 0.0).is_none());
        assert!(free_response(0.0, 0.1, 1.0, 1.0, 0.0).is_none());
        assert!(free_response(1.0, -0.1, 1.0, 1.0, 0.0).is_none());
        assert!(free_response(1.0, 0.1, 1.0, f64::NAN, 0.0).is_none());
        let rest = free_response(1.0, 0.1, 1.0, 0.0, 0.0).unwrap();
        assert_eq!(rest.expression, "0");
        assert_eq!(rest.evaluate(1.0), 0.0);
    }

    #[test]
    fn serializes_the_spec_keys_in_order() {
        let response = free_response(0.0492, 0.11, 857.8, 0.01, 0.0).unwrap();
        let json = serde_json::to_string(&response).unwrap();
        let prefix = r#"{"equilibrium":0,"form":"underdamped","amplitude":"#;
        assert!(json.starts_with(prefix), "{json}");
        let keys = [
            "\"phase\":",
            "\"a1\":null",
            "\"a2\":null",
            "\"expression\":",
        ];
        let positions: Vec<usize> = keys
            .iter()
            .map(|key| json.find(key).unwrap_or(usize::MAX))
            .collect();
        assert!(
            positions.windows(2).all(|pair| pair[0] < pair[1]) && positions[3] != usize::MAX,
            "{json}"
        );
        assert!(
            !json.contains("omega_n") && !json.contains("v_max"),
            "{json}"
        );
    }

    proptest! {
        /// Every stable model's closed form solves the ODE with its initial state.
        #[test]
        fn closed_form_solves_the_ode(
            m in 0.01f64..10.0,
            k in 0.01f64..1000.0,
            zeta in prop_oneof![Just(0.0), 0.001f64..0.99, Just(1.0), 1.01f64..20.0],
            x0 in -1.0f64..1.0,
            v0 in -10.0f64..10.0,
            phases in proptest::collection::vec(0.0f64..6.0, 3),
        ) {
            let c = 2.0 * zeta * (k * m).sqrt();
            let response = free_response(m, c, k, x0, v0).unwrap();
            let omega_n = (k / m).sqrt();
            // Times as fractions of the slowest time scale, where x is not yet negligible.
            let slow = if zeta > 1.0 { zeta + (zeta * zeta - 1.0).sqrt() } else { 1.0 };
            let times: Vec<f64> = phases.iter().map(|phase| 0.05 + phase * slow / omega_n).collect();
            check_solves_ode(&response, m, c, k, x0, v0, &times);
        }
    }
}
