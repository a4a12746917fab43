//! Hand derivations (Newton's law or Lagrange by hand) of the driven, periodic
//! and forced examples, compared with the compiled accelerations by
//! `derivation.rs`.

use super::*;

// The forced examples at t = 0 (the rhs is evaluated there).
/// m x'' + c x' + k x + a x³ = F0 cos(w t), at t = 0.
pub(super) fn duffing(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, c, k, a, f0) = (
        value(model, "m"),
        value(model, "c"),
        value(model, "k"),
        value(model, "a"),
        value(model, "F0"),
    );
    vec![(f0 - c * s[1] - k * s[0] - a * s[0].powi(3)) / m]
}

/// m l² θ'' + c θ' + m g l sin θ = M0 cos(w t), at t = 0.
pub(super) fn forced_pendulum(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, g, l, c, m0) = (
        value(model, "m"),
        value(model, "g"),
        value(model, "l"),
        value(model, "c"),
        value(model, "M0"),
    );
    vec![(m0 - c * s[1] - m * g * l * s[0].sin()) / (m * l * l)]
}

/// Newton for each mass: the cubic spring grounds the first, k2 joins them;
/// F0 cos(w t) on the first, at t = 0.
pub(super) fn cubic_two_dof(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k, k2, a, c, f0) = (
        value(model, "m"),
        value(model, "k"),
        value(model, "k2"),
        value(model, "a"),
        value(model, "c"),
        value(model, "F0"),
    );
    let (x1, x2, v1, v2) = (s[0], s[1], s[2], s[3]);
    vec![
        (f0 - c * v1 - k * x1 - a * x1.powi(3) + k2 * (x2 - x1)) / m,
        (-c * v2 - k2 * (x2 - x1)) / m,
    ]
}

/// Newton for each mass: the machine on k1 and c1, the absorber joined to it
/// by k2 (e + k3/k2 e³, e = x2 − x1) and c2; F0 cos(w t) on the machine, at t = 0.
pub(super) fn nonlinear_absorber(model: &Model, s: &[f64]) -> Vec<f64> {
    let v = |name| value(model, name);
    let (m1, k1, c1, m2, k2, k3, c2, f0) = (
        v("m1"),
        v("k1"),
        v("c1"),
        v("m2"),
        v("k2"),
        v("k3"),
        v("c2"),
        v("F0"),
    );
    let (x1, x2, v1, v2) = (s[0], s[1], s[2], s[3]);
    let (e, ev) = (x2 - x1, v2 - v1);
    let joint = k2 * e + k3 * e.powi(3) + c2 * ev;
    vec![(f0 - k1 * x1 - c1 * v1 + joint) / m1, -joint / m2]
}

/// m x'' + c x' + k x − b x² = F0 cos(w t), at t = 0.
pub(super) fn escape_oscillator(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k, b, c, f0) = (
        value(model, "m"),
        value(model, "k"),
        value(model, "b"),
        value(model, "c"),
        value(model, "F0"),
    );
    vec![(f0 - c * s[1] - k * s[0] + b * s[0] * s[0]) / m]
}

pub(super) fn forced_oscillator(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, c, k, f0) = (
        value(model, "m"),
        value(model, "c"),
        value(model, "k"),
        value(model, "F0"),
    );
    vec![(f0 - c * s[1] - k * s[0]) / m]
}

pub(super) fn base_excitation(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, c, k) = (value(model, "m"), value(model, "c"), value(model, "k"));
    // y(0) = 0, y'(0) = Y ω: the damper pulls with c (x' − y').
    let y_rate = value(model, "Y") * value(model, "w");
    vec![(-c * (s[1] - y_rate) - k * s[0]) / m]
}

/// m x'' + c x' + (d + eps cos(w t)) x = 0 at t = 0 (c = 0 where undeclared).
pub(super) fn mathieu(model: &Model, s: &[f64]) -> Vec<f64> {
    let c = model
        .params
        .iter()
        .find(|p| p.name == "c")
        .map_or(0.0, |p| p.value);
    let (m, d, eps) = (value(model, "m"), value(model, "d"), value(model, "eps"));
    vec![(-c * s[1] - (d + eps) * s[0]) / m]
}

pub(super) fn mathieu_energy(model: &Model, s: &[f64]) -> (f64, f64) {
    let (m, d, eps) = (value(model, "m"), value(model, "d"), value(model, "eps"));
    (0.5 * m * s[1] * s[1], 0.5 * (d + eps) * s[0] * s[0])
}

/// l θ'' + (g − a w² cos(w t)) sin θ = 0 at t = 0 (pivot at a cos(w t)).
pub(super) fn kapitza(model: &Model, s: &[f64]) -> Vec<f64> {
    let (l, g, a, w) = (
        value(model, "l"),
        value(model, "g"),
        value(model, "a"),
        value(model, "w"),
    );
    vec![-(g - a * w * w) * s[0].sin() / l]
}

/// At t = 0 the pivot is at y = a and at rest: T = ½ m l² θ'², V = m g (a − l cos θ).
pub(super) fn kapitza_energy(model: &Model, s: &[f64]) -> (f64, f64) {
    let (m, l, g, a) = (
        value(model, "m"),
        value(model, "l"),
        value(model, "g"),
        value(model, "a"),
    );
    (0.5 * m * l * l * s[1] * s[1], m * g * (a - l * s[0].cos()))
}

pub(super) fn unbalance(model: &Model, s: &[f64]) -> Vec<f64> {
    // m0 e ω² sin(0) = 0 at t = 0.
    let (m, c, k) = (value(model, "M"), value(model, "c"), value(model, "k"));
    vec![(-c * s[1] - k * s[0]) / m]
}

pub(super) fn tuned_absorber(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m1, k1, m2, k2, f0) = (
        value(model, "m1"),
        value(model, "k1"),
        value(model, "m2"),
        value(model, "k2"),
        value(model, "F0"),
    );
    let (x1, x2) = (s[0], s[1]);
    vec![(f0 - k1 * x1 + k2 * (x2 - x1)) / m1, -k2 * (x2 - x1) / m2]
}

pub(super) fn shear_building(model: &Model, s: &[f64]) -> Vec<f64> {
    // F0 sin(0) = 0 on the top floor at t = 0.
    let (m, k, c) = (value(model, "m"), value(model, "k"), value(model, "c"));
    let (x, v) = (&s[..3], &s[3..]);
    let storey = |i: usize| -> (f64, f64) {
        // Drift and drift rate of storey i (storey 0 is against the ground).
        if i == 0 {
            (x[0], v[0])
        } else {
            (x[i] - x[i - 1], v[i] - v[i - 1])
        }
    };
    (0..3)
        .map(|i| {
            let (d, r) = storey(i);
            let below = -(k * d + c * r);
            let above = if i < 2 {
                let (d, r) = storey(i + 1);
                k * d + c * r
            } else {
                0.0
            };
            (below + above) / m
        })
        .collect()
}

/// A bar in tension k = E·A/l pulling the mass towards d, and a torsion
/// spring kt on the angle x/l: m x'' = −k (x − d) − kt x / l².
pub(super) fn units_as_declared(model: &Model, s: &[f64]) -> Vec<f64> {
    let (e, a, l) = (value(model, "E"), value(model, "A"), value(model, "l"));
    let (kt, m, d) = (value(model, "kt"), value(model, "m"), value(model, "d"));
    let k = e * a / l;
    vec![-(k * (s[0] - d) + kt * s[0] / (l * l)) / m]
}

pub(super) fn units_as_declared_energy(model: &Model, s: &[f64]) -> (f64, f64) {
    let (e, a, l) = (value(model, "E"), value(model, "A"), value(model, "l"));
    let (kt, m, d) = (value(model, "kt"), value(model, "m"), value(model, "d"));
    let k = e * a / l;
    (
        0.5 * m * s[1] * s[1],
        0.5 * k * (s[0] - d).powi(2) + 0.5 * kt * (s[0] / l).powi(2),
    )
}

/// Each pendulum m l² θᵢ'' = −m g l sin θᵢ ∓ kc (θ1 − θ2): the torsional
/// spring pulls the angles together.
pub(super) fn coupled_pendulums(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, g, l, kc) = (
        value(model, "m"),
        value(model, "g"),
        value(model, "l"),
        value(model, "kc"),
    );
    let (a, b) = (s[0], s[1]);
    let inertia = m * l * l;
    vec![
        (-m * g * l * a.sin() - kc * (a - b)) / inertia,
        (-m * g * l * b.sin() + kc * (a - b)) / inertia,
    ]
}
