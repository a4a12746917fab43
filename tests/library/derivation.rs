//! The derived equations of every example against an independent derivation:
//! at random states, the accelerations of the compiled mass-matrix form
//! (`CompiledSystem::rhs`) equal the ones written here by hand from the
//! physics (Newton's law or the textbook closed forms), to 1e-10 relative;
//! and T, V equal the hand-written energies.

use crate::common::{example_model, value};

use std::f64::consts::PI;
use vib::mechanics::{CompiledSystem, derive};
use vib::model::Model;
use vib::numeric::OdeSystem;

#[path = "hand_derivations.rs"]
mod hands;
use hands::*;

const RELATIVE_TOLERANCE: f64 = 1e-10;
const STATES_PER_EXAMPLE: usize = 25;

/// xorshift64*: deterministic, so a failure is reproducible.
struct Random(u64);

impl Random {
    fn next_unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11;
        bits as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [-scale, scale].
    fn symmetric(&mut self, scale: f64) -> f64 {
        scale * (2.0 * self.next_unit() - 1.0)
    }
}

/// Hand-derived accelerations q'' at state `[q.., v..]`.
type Accelerations = fn(&Model, &[f64]) -> Vec<f64>;
/// Hand-derived (T, V) at a state.
type Energies = fn(&Model, &[f64]) -> (f64, f64);

struct Case {
    file: &'static str,
    overrides: &'static [&'static str],
    /// Scale of the random positions and velocities.
    scale: (f64, f64),
    accelerations: Accelerations,
    energies: Option<Energies>,
}

fn spring_mass(model: &Model, s: &[f64]) -> Vec<f64> {
    vec![-value(model, "k") * s[0] / value(model, "m")]
}

fn spring_mass_energy(model: &Model, s: &[f64]) -> (f64, f64) {
    (
        0.5 * value(model, "m") * s[1] * s[1],
        0.5 * value(model, "k") * s[0] * s[0],
    )
}

fn damped(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, c, k) = (value(model, "m"), value(model, "c"), value(model, "k"));
    vec![-(c * s[1] + k * s[0]) / m]
}

fn pendulum(model: &Model, s: &[f64]) -> Vec<f64> {
    vec![-value(model, "g") / value(model, "l") * s[0].sin()]
}

fn pendulum_energy(model: &Model, s: &[f64]) -> (f64, f64) {
    let (m, g, l) = (value(model, "m"), value(model, "g"), value(model, "l"));
    (
        0.5 * m * l * l * s[1] * s[1],
        m * g * l * (1.0 - s[0].cos()),
    )
}

/// The standard closed form of the double pendulum (e.g. myphysicslab).
fn double_pendulum(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m1, m2, g, l1, l2) = (
        value(model, "m1"),
        value(model, "m2"),
        value(model, "g"),
        value(model, "l1"),
        value(model, "l2"),
    );
    let (t1, t2, w1, w2) = (s[0], s[1], s[2], s[3]);
    let delta = t1 - t2;
    let den = 2.0 * m1 + m2 - m2 * (2.0 * delta).cos();
    let a1 = (-g * (2.0 * m1 + m2) * t1.sin()
        - m2 * g * (t1 - 2.0 * t2).sin()
        - 2.0 * delta.sin() * m2 * (w2 * w2 * l2 + w1 * w1 * l1 * delta.cos()))
        / (l1 * den);
    let a2 = 2.0
        * delta.sin()
        * (w1 * w1 * l1 * (m1 + m2) + g * (m1 + m2) * t1.cos() + w2 * w2 * l2 * m2 * delta.cos())
        / (l2 * den);
    vec![a1, a2]
}

fn double_pendulum_energy(model: &Model, s: &[f64]) -> (f64, f64) {
    let (m1, m2, g, l1, l2) = (
        value(model, "m1"),
        value(model, "m2"),
        value(model, "g"),
        value(model, "l1"),
        value(model, "l2"),
    );
    let (t1, t2, w1, w2) = (s[0], s[1], s[2], s[3]);
    let kinetic = 0.5 * (m1 + m2) * l1 * l1 * w1 * w1
        + 0.5 * m2 * l2 * l2 * w2 * w2
        + m2 * l1 * l2 * w1 * w2 * (t1 - t2).cos();
    let potential = -(m1 + m2) * g * l1 * t1.cos() - m2 * g * l2 * t2.cos();
    (kinetic, potential)
}

fn two_mass_chain(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m1, m2, k1, k2, k3) = (
        value(model, "m1"),
        value(model, "m2"),
        value(model, "k1"),
        value(model, "k2"),
        value(model, "k3"),
    );
    let (x1, x2) = (s[0], s[1]);
    // Newton on each mass: the middle spring pulls them together.
    vec![
        (-k1 * x1 + k2 * (x2 - x1)) / m1,
        (-k2 * (x2 - x1) - k3 * x2) / m2,
    ]
}

fn coulomb(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k, mu, g) = (
        value(model, "m"),
        value(model, "k"),
        value(model, "mu"),
        value(model, "g"),
    );
    let sign = if s[1] > 0.0 {
        1.0
    } else if s[1] < 0.0 {
        -1.0
    } else {
        0.0
    };
    vec![(-k * s[0] - mu * m * g * sign) / m]
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn friction_joint(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m1, m2, k1, k, f) = (
        value(model, "m1"),
        value(model, "m2"),
        value(model, "k1"),
        value(model, "k"),
        value(model, "F"),
    );
    // The joint's friction F pulls the faster mass back and the slower on.
    let joint = f * sign(s[2] - s[3]);
    vec![
        (-k1 * s[0] + k * (s[1] - s[0]) - joint) / m1,
        (-k * (s[1] - s[0]) + joint) / m2,
    ]
}

fn two_blocks(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m1, m2, k1, k, mu, g) = (
        value(model, "m1"),
        value(model, "m2"),
        value(model, "k1"),
        value(model, "k"),
        value(model, "mu"),
        value(model, "g"),
    );
    vec![
        (-k1 * s[0] + k * (s[1] - s[0]) - mu * m1 * g * sign(s[2])) / m1,
        (-k * (s[1] - s[0]) - mu * m2 * g * sign(s[3])) / m2,
    ]
}

fn belt(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k, v0, fs, fk, vs) = (
        value(model, "m"),
        value(model, "k"),
        value(model, "v0"),
        value(model, "Fs"),
        value(model, "Fk"),
        value(model, "vs"),
    );
    // Friction against the belt's motion relative to the block, falling
    // from Fs to Fk with the slip speed.
    let slip = s[1] - v0;
    let friction = fk + (fs - fk) * (-slip.abs() / vs).exp();
    vec![(-k * s[0] - friction * sign(slip)) / m]
}

fn brake(model: &Model, s: &[f64]) -> Vec<f64> {
    // At t = 0 (where the states are checked) the load T0 sin(w t) is 0.
    let (j, kt, tb) = (value(model, "J"), value(model, "kt"), value(model, "Tb"));
    vec![(-kt * s[0] - tb * sign(s[1])) / j]
}

fn inverted_pendulum(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, g, k, l) = (
        value(model, "m"),
        value(model, "g"),
        value(model, "k"),
        value(model, "l"),
    );
    // Moment about the pivot: gravity tips it over, the horizontal spring
    // (stretched l sin θ, arm l cos θ) pulls it back.
    let theta = s[0];
    vec![(m * g * l * theta.sin() - k * l * theta.sin() * l * theta.cos()) / (m * l * l)]
}

fn rolling_disk(model: &Model, s: &[f64]) -> Vec<f64> {
    let (j, m, k, r) = (
        value(model, "J"),
        value(model, "m"),
        value(model, "k"),
        value(model, "r"),
    );
    vec![-k * r * r * s[0] / (j + m * r * r)]
}

fn massive_spring(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, m_s, k) = (value(model, "m"), value(model, "m_s"), value(model, "k"));
    vec![-k * s[0] / (m + m_s / 3.0)]
}

fn shaft(model: &Model, s: &[f64]) -> Vec<f64> {
    let (g, d, l, j) = (
        value(model, "G"),
        value(model, "d"),
        value(model, "l"),
        value(model, "J"),
    );
    let k = g * PI * d.powi(4) / 32.0 / l;
    vec![-k * s[0] / j]
}

fn softening_spring(model: &Model, s: &[f64]) -> Vec<f64> {
    let beta = value(model, "β");
    vec![-s[0] + beta * beta * s[0].powi(3)]
}

fn springs_series(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k1, k2) = (value(model, "m"), value(model, "k1"), value(model, "k2"));
    vec![-(1.0 / (1.0 / k1 + 1.0 / k2)) * s[0] / m]
}

fn springs_parallel(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k1, k2) = (value(model, "m"), value(model, "k1"), value(model, "k2"));
    vec![-(k1 + k2) * s[0] / m]
}

fn wing_pod(model: &Model, s: &[f64]) -> Vec<f64> {
    let (e, i, l, m) = (
        value(model, "E"),
        value(model, "I"),
        value(model, "l"),
        value(model, "m"),
    );
    vec![-3.0 * e * i / l.powi(3) * s[0] / m]
}

fn helical_spring(model: &Model, s: &[f64]) -> Vec<f64> {
    let (g, d, n, r, m) = (
        value(model, "G"),
        value(model, "d"),
        value(model, "n"),
        value(model, "R"),
        value(model, "m"),
    );
    vec![-g * d.powi(4) / (64.0 * n * r.powi(3)) * s[0] / m]
}

fn leg(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, f_n, zeta) = (value(model, "m"), value(model, "f_n"), value(model, "zeta"));
    // k from the frequency, c from the damping ratio (course example 1.3.2).
    let k = m * (2.0 * PI * f_n).powi(2);
    let c = zeta * 2.0 * (k * m).sqrt();
    vec![-(c * s[1] + k * s[0]) / m]
}

fn ode_1_9(_: &Model, s: &[f64]) -> Vec<f64> {
    vec![-(s[1] + 2.0 * s[0]) / 3.0]
}

/// Newton in a frame turning at W: Coriolis 2W×v and centrifugal W² r.
fn rotating_frame(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k, w) = (value(model, "m"), value(model, "k"), value(model, "W"));
    let (x, y, vx, vy) = (s[0], s[1], s[2], s[3]);
    vec![
        -k * x / m + 2.0 * w * vy + w * w * x,
        -k * y / m - 2.0 * w * vx + w * w * y,
    ]
}

/// A a'' + C Ω b' = m g l sin a, A b'' − C Ω a' = m g l sin b.
fn sleeping_top(model: &Model, s: &[f64]) -> Vec<f64> {
    let (a_moment, c_moment, m, g, l, spin) = (
        value(model, "A"),
        value(model, "C"),
        value(model, "m"),
        value(model, "g"),
        value(model, "l"),
        value(model, "Ω"),
    );
    let (a, b, va, vb) = (s[0], s[1], s[2], s[3]);
    vec![
        (m * g * l * a.sin() - c_moment * spin * vb) / a_moment,
        (m * g * l * b.sin() + c_moment * spin * va) / a_moment,
    ]
}

/// Rotating frame with a stationary damper on the absolute velocity
/// (v − W×r in these coordinates) and a rotating one on the relative one.
fn jeffcott_rotor(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k, c, ci, w) = (
        value(model, "m"),
        value(model, "k"),
        value(model, "c"),
        value(model, "ci"),
        value(model, "W"),
    );
    let (x, y, vx, vy) = (s[0], s[1], s[2], s[3]);
    vec![
        (-k * x - c * (vx - w * y) - ci * vx) / m + 2.0 * w * vy + w * w * x,
        (-k * y - c * (vy + w * x) - ci * vy) / m - 2.0 * w * vx + w * w * y,
    ]
}

/// M(δ) [a'', b''] = f with M = m l² [[3, cos δ], [cos δ, 1]], δ = a − b.
fn ziegler(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, l, k, p) = (
        value(model, "m"),
        value(model, "l"),
        value(model, "k"),
        value(model, "P"),
    );
    let (a, b, va, vb) = (s[0], s[1], s[2], s[3]);
    let delta = a - b;
    let inertia = m * l * l;
    let f1 = -inertia * vb * vb * delta.sin() - k * a + k * (b - a) + p * l * delta.sin();
    let f2 = inertia * va * va * delta.sin() - k * (b - a);
    let (m11, m12, m22) = (3.0 * inertia, inertia * delta.cos(), inertia);
    let det = m11 * m22 - m12 * m12;
    vec![(m22 * f1 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det]
}

fn ziegler_damped(model: &Model, s: &[f64]) -> Vec<f64> {
    // Ziegler's pendulum plus ∂D/∂a' = c(2a' − b'), ∂D/∂b' = c(b' − a').
    let (m, l, k, p, c) = (
        value(model, "m"),
        value(model, "l"),
        value(model, "k"),
        value(model, "P"),
        value(model, "c"),
    );
    let (a, b, va, vb) = (s[0], s[1], s[2], s[3]);
    let delta = a - b;
    let inertia = m * l * l;
    let f1 = -inertia * vb * vb * delta.sin() - k * a + k * (b - a) + p * l * delta.sin()
        - c * (2.0 * va - vb);
    let f2 = inertia * va * va * delta.sin() - k * (b - a) - c * (vb - va);
    let (m11, m12, m22) = (3.0 * inertia, inertia * delta.cos(), inertia);
    let det = m11 * m22 - m12 * m12;
    vec![(m22 * f1 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det]
}

fn cart_pendulum_pd(model: &Model, s: &[f64]) -> Vec<f64> {
    // (M + m) x'' + m l cos θ θ'' = m l sin θ θ'² − kx x − cx x' + ka θ
    // m l cos θ x'' + m l² θ'' = m g l sin θ − kp θ − kd θ'
    let v = |name: &str| value(model, name);
    let (big_m, m, l, g) = (v("M"), v("m"), v("l"), v("g"));
    let (kp, kd, kx, cx, ka) = (v("kp"), v("kd"), v("kx"), v("cx"), v("ka"));
    let (x, th, vx, vth) = (s[0], s[1], s[2], s[3]);
    let f1 = m * l * th.sin() * vth * vth - kx * x - cx * vx + ka * th;
    let f2 = m * g * l * th.sin() - kp * th - kd * vth;
    let (m11, m12, m22) = (big_m + m, m * l * th.cos(), m * l * l);
    let det = m11 * m22 - m12 * m12;
    vec![(m22 * f1 - m12 * f2) / det, (m11 * f2 - m12 * f1) / det]
}

fn machine_mounts(model: &Model, s: &[f64]) -> Vec<f64> {
    let v = |name: &str| value(model, name);
    let (m, j, a, b) = (v("m"), v("J"), v("a"), v("b"));
    let (k1, k2, c1, c2) = (v("k1"), v("k2"), v("c1"), v("c2"));
    let (z, phi, vz, vphi) = (s[0], s[1], s[2], s[3]);
    let rear = k1 * (z - a * phi) + c1 * (vz - a * vphi);
    let front = k2 * (z + b * phi) + c2 * (vz + b * vphi);
    vec![-(rear + front) / m, (a * rear - b * front) / j]
}

fn quarter_car(model: &Model, s: &[f64]) -> Vec<f64> {
    let (ms, mu, ks, kt, cs) = (
        value(model, "ms"),
        value(model, "mu"),
        value(model, "ks"),
        value(model, "kt"),
        value(model, "cs"),
    );
    let (zs, zu, vs, vu) = (s[0], s[1], s[2], s[3]);
    let suspension = ks * (zs - zu) + cs * (vs - vu);
    vec![-suspension / ms, (suspension - kt * zu) / mu]
}

fn equal_frequencies(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m, k, c) = (value(model, "m"), value(model, "k"), value(model, "c"));
    vec![(-k * s[0] - c * s[2]) / m, -k * s[1] / m]
}

fn free_chain(model: &Model, s: &[f64]) -> Vec<f64> {
    let (m1, m2, k) = (value(model, "m1"), value(model, "m2"), value(model, "k"));
    let stretch = s[1] - s[0];
    vec![k * stretch / m1, -k * stretch / m2]
}

/// θ'' = sin θ cos θ φ'² − (g/l) sin θ, φ'' = −2 cot θ θ' φ'.
fn spherical_pendulum(model: &Model, s: &[f64]) -> Vec<f64> {
    let (g, l) = (value(model, "g"), value(model, "l"));
    let (theta, vt, vp) = (s[0], s[2], s[3]);
    vec![
        theta.sin() * theta.cos() * vp * vp - g / l * theta.sin(),
        -2.0 * theta.cos() / theta.sin() * vt * vp,
    ]
}

fn cases() -> Vec<Case> {
    let metres = (0.1, 2.0);
    let angles = (3.0, 3.0);
    vec![
        Case {
            file: "bolt.vib",
            overrides: &[],
            scale: metres,
            accelerations: spring_mass,
            energies: Some(spring_mass_energy),
        },
        Case {
            file: "damped_bolt.vib",
            overrides: &[],
            scale: metres,
            accelerations: damped,
            energies: Some(spring_mass_energy),
        },
        Case {
            file: "critically_damped.vib",
            overrides: &[],
            scale: metres,
            accelerations: damped,
            energies: None,
        },
        Case {
            file: "overdamped.vib",
            overrides: &[],
            scale: metres,
            accelerations: damped,
            energies: None,
        },
        Case {
            file: "flutter.vib",
            overrides: &[],
            scale: metres,
            accelerations: damped,
            energies: None,
        },
        Case {
            file: "divergent.vib",
            overrides: &[],
            scale: metres,
            accelerations: damped,
            energies: Some(spring_mass_energy),
        },
        Case {
            file: "leg.vib",
            overrides: &[],
            scale: metres,
            accelerations: leg,
            energies: None,
        },
        Case {
            file: "coulomb.vib",
            overrides: &[],
            scale: metres,
            accelerations: coulomb,
            energies: Some(spring_mass_energy),
        },
        Case {
            file: "friction_joint.vib",
            overrides: &[],
            scale: metres,
            accelerations: friction_joint,
            energies: None,
        },
        Case {
            file: "two_blocks.vib",
            overrides: &[],
            scale: metres,
            accelerations: two_blocks,
            energies: None,
        },
        Case {
            file: "belt.vib",
            overrides: &[],
            scale: metres,
            accelerations: belt,
            energies: Some(spring_mass_energy),
        },
        Case {
            file: "brake.vib",
            overrides: &[],
            scale: angles,
            accelerations: brake,
            energies: None,
        },
        Case {
            file: "pendulum.vib",
            overrides: &["l=0.7"],
            scale: angles,
            accelerations: pendulum,
            energies: Some(pendulum_energy),
        },
        Case {
            file: "pendulum_nonlinear.vib",
            overrides: &[],
            scale: angles,
            accelerations: pendulum,
            energies: Some(pendulum_energy),
        },
        Case {
            file: "pendulum_equilibria.vib",
            overrides: &[],
            scale: angles,
            accelerations: pendulum,
            energies: None,
        },
        Case {
            file: "double_pendulum.vib",
            overrides: &["m1=1.3", "m2=0.7", "l1=0.9", "l2=1.4"],
            scale: angles,
            accelerations: double_pendulum,
            energies: Some(double_pendulum_energy),
        },
        Case {
            file: "double_pendulum.vib",
            overrides: &[],
            scale: angles,
            accelerations: double_pendulum,
            energies: Some(double_pendulum_energy),
        },
        Case {
            file: "units_as_declared.vib",
            overrides: &[],
            scale: (0.02, 0.5),
            accelerations: units_as_declared,
            energies: Some(units_as_declared_energy),
        },
        Case {
            file: "two_mass_chain.vib",
            overrides: &["k3=70"],
            scale: metres,
            accelerations: two_mass_chain,
            energies: None,
        },
        Case {
            file: "inverted_pendulum.vib",
            overrides: &[],
            scale: angles,
            accelerations: inverted_pendulum,
            energies: None,
        },
        Case {
            file: "rolling_disk.vib",
            overrides: &[],
            scale: angles,
            accelerations: rolling_disk,
            energies: None,
        },
        Case {
            file: "massive_spring.vib",
            overrides: &[],
            scale: metres,
            accelerations: massive_spring,
            energies: None,
        },
        Case {
            file: "shaft.vib",
            overrides: &[],
            scale: angles,
            accelerations: shaft,
            energies: None,
        },
        Case {
            file: "softening_spring.vib",
            overrides: &[],
            scale: (3.0, 3.0),
            accelerations: softening_spring,
            energies: None,
        },
        Case {
            file: "springs_series.vib",
            overrides: &[],
            scale: metres,
            accelerations: springs_series,
            energies: None,
        },
        Case {
            file: "springs_parallel.vib",
            overrides: &[],
            scale: metres,
            accelerations: springs_parallel,
            energies: None,
        },
        Case {
            file: "wing_pod.vib",
            overrides: &[],
            scale: metres,
            accelerations: wing_pod,
            energies: None,
        },
        Case {
            file: "helical_spring.vib",
            overrides: &[],
            scale: metres,
            accelerations: helical_spring,
            energies: None,
        },
        Case {
            file: "ode_1_9.vib",
            overrides: &[],
            scale: (2.0, 2.0),
            accelerations: ode_1_9,
            energies: None,
        },
        Case {
            file: "duffing_hardening.vib",
            overrides: &[],
            scale: (2.0, 3.0),
            accelerations: duffing,
            energies: None,
        },
        Case {
            file: "duffing_softening.vib",
            overrides: &[],
            scale: (1.0, 3.0),
            accelerations: duffing,
            energies: None,
        },
        Case {
            file: "forced_pendulum.vib",
            overrides: &[],
            scale: (3.0, 5.0),
            accelerations: forced_pendulum,
            energies: None,
        },
        Case {
            file: "cubic_two_dof.vib",
            overrides: &[],
            scale: (2.0, 3.0),
            accelerations: cubic_two_dof,
            energies: None,
        },
        Case {
            file: "coupled_pendulums.vib",
            overrides: &[],
            scale: (2.0, 3.0),
            accelerations: coupled_pendulums,
            energies: None,
        },
        Case {
            file: "nonlinear_absorber.vib",
            overrides: &[],
            scale: (2.0, 3.0),
            accelerations: nonlinear_absorber,
            energies: None,
        },
        Case {
            file: "escape_oscillator.vib",
            overrides: &[],
            scale: (0.9, 2.0),
            accelerations: escape_oscillator,
            energies: None,
        },
        Case {
            file: "forced_oscillator.vib",
            overrides: &[],
            scale: (0.5, 5.0),
            accelerations: forced_oscillator,
            energies: None,
        },
        Case {
            file: "base_excitation.vib",
            overrides: &[],
            scale: (0.5, 5.0),
            accelerations: base_excitation,
            energies: None,
        },
        Case {
            file: "mathieu.vib",
            overrides: &[],
            scale: (0.5, 5.0),
            accelerations: mathieu,
            energies: Some(mathieu_energy),
        },
        Case {
            file: "damped_mathieu.vib",
            overrides: &[],
            scale: (0.5, 5.0),
            accelerations: mathieu,
            energies: Some(mathieu_energy),
        },
        Case {
            file: "kapitza.vib",
            overrides: &[],
            scale: angles,
            accelerations: kapitza,
            energies: Some(kapitza_energy),
        },
        Case {
            file: "unbalance.vib",
            overrides: &[],
            scale: (0.5, 5.0),
            accelerations: unbalance,
            energies: None,
        },
        Case {
            file: "tuned_absorber.vib",
            overrides: &[],
            scale: (0.5, 5.0),
            accelerations: tuned_absorber,
            energies: None,
        },
        Case {
            file: "shear_building.vib",
            overrides: &[],
            scale: (0.05, 0.5),
            accelerations: shear_building,
            energies: None,
        },
        Case {
            file: "rotating_frame.vib",
            overrides: &[],
            scale: metres,
            accelerations: rotating_frame,
            energies: None,
        },
        Case {
            file: "sleeping_top.vib",
            overrides: &[],
            scale: angles,
            accelerations: sleeping_top,
            energies: None,
        },
        Case {
            file: "jeffcott_rotor.vib",
            overrides: &[],
            scale: metres,
            accelerations: jeffcott_rotor,
            energies: None,
        },
        Case {
            file: "ziegler.vib",
            overrides: &["P=1.7"],
            scale: angles,
            accelerations: ziegler,
            energies: None,
        },
        Case {
            file: "ziegler_damped.vib",
            overrides: &["P=1.7"],
            scale: angles,
            accelerations: ziegler_damped,
            energies: None,
        },
        Case {
            file: "cart_pendulum_pd.vib",
            overrides: &[],
            scale: metres,
            accelerations: cart_pendulum_pd,
            energies: None,
        },
        Case {
            file: "machine_mounts.vib",
            overrides: &[],
            scale: metres,
            accelerations: machine_mounts,
            energies: None,
        },
        Case {
            file: "quarter_car.vib",
            overrides: &[],
            scale: metres,
            accelerations: quarter_car,
            energies: None,
        },
        Case {
            file: "equal_frequencies.vib",
            overrides: &[],
            scale: metres,
            accelerations: equal_frequencies,
            energies: None,
        },
        Case {
            file: "free_chain.vib",
            overrides: &[],
            scale: metres,
            accelerations: free_chain,
            energies: None,
        },
        Case {
            file: "spherical_pendulum.vib",
            overrides: &[],
            scale: (1.0, 3.0),
            accelerations: spherical_pendulum,
            energies: None,
        },
    ]
}

fn assert_close(actual: &[f64], expected: &[f64], what: &str) {
    assert_eq!(actual.len(), expected.len(), "{what}: length");
    let scale = expected.iter().fold(0.0_f64, |a, e| a.max(e.abs()));
    for (a, e) in actual.iter().zip(expected) {
        assert!(
            (a - e).abs() <= RELATIVE_TOLERANCE * scale.max(f64::MIN_POSITIVE),
            "{what}: got {actual:?}, expected {expected:?}"
        );
    }
}

#[test]
fn every_example_has_a_hand_derivation() {
    let mut covered: Vec<&str> = cases().iter().map(|c| c.file).collect();
    covered.sort();
    covered.dedup();
    let examples = crate::common::example_names();
    assert_eq!(
        covered, examples,
        "add a hand derivation for each new example"
    );
}

#[test]
fn compiled_accelerations_match_the_hand_derivations() {
    let mut random = Random(0x9E37_79B9_7F4A_7C15);
    for case in cases() {
        let what = format!("{} {:?}", case.file, case.overrides);
        let model = example_model(case.file, case.overrides);
        let derived = derive(&model).unwrap_or_else(|e| panic!("{what}: derive: {e}"));
        let mut system =
            CompiledSystem::new(&derived, &model).unwrap_or_else(|e| panic!("{what}: {e}"));
        let n = model.coords.len();
        assert_eq!(system.dim(), 2 * n);
        for _ in 0..STATES_PER_EXAMPLE {
            let mut state: Vec<f64> = (0..n).map(|_| random.symmetric(case.scale.0)).collect();
            state.extend((0..n).map(|_| random.symmetric(case.scale.1)));
            let mut rate = vec![f64::NAN; 2 * n];
            system
                .rhs(0.0, &state, &mut rate)
                .unwrap_or_else(|e| panic!("{what}: rhs at {state:?}: {e}"));
            assert_eq!(&rate[..n], &state[n..], "{what}: q' = v");
            let expected = (case.accelerations)(&model, &state);
            assert_close(&rate[n..], &expected, &format!("{what} at {state:?}"));
            if let Some(energies) = case.energies {
                let (kinetic, potential) = system.energy(0.0, &state);
                let (t, v) = energies(&model, &state);
                let scale = t.abs().max(v.abs());
                assert!(
                    (kinetic - t).abs() <= RELATIVE_TOLERANCE * scale
                        && (potential - v).abs() <= RELATIVE_TOLERANCE * scale,
                    "{what} at {state:?}: (T, V) = ({kinetic}, {potential}), expected ({t}, {v})"
                );
            }
        }
    }
}

#[test]
fn coulomb_friction_force_vanishes_at_rest() {
    // sign(0) = 0: at rest only the spring acts.
    let model = example_model("coulomb.vib", &[]);
    let derived = derive(&model).unwrap_or_else(|e| panic!("derive: {e}"));
    let mut system = CompiledSystem::new(&derived, &model).unwrap_or_else(|e| panic!("{e}"));
    for x in [-0.05, 0.0, 0.003] {
        let state = [x, 0.0];
        let mut rate = [f64::NAN; 2];
        system
            .rhs(0.0, &state, &mut rate)
            .unwrap_or_else(|e| panic!("rhs: {e}"));
        assert_close(&rate[1..], &coulomb(&model, &state), "at rest");
    }
}
