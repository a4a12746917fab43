//! Coulomb contacts (spec §3.4) through `simulate` on the examples, against
//! references written here: the friction joint against a piecewise closed
//! form with its own events, the block on the ground against the textbook
//! decay, two blocks against their friction work and static limits, the
//! belt against its release point and limit cycle, the brake that holds.

use crate::common::{example_model, value};

use std::f64::consts::PI;
use vib::analysis::simulation::{CollectedRows, Run, Settings, simulate};
use vib::model::Model;
use vib::numeric::Method;

/// The rows and the report of a run.
struct Trajectory {
    rows: Vec<Vec<f64>>,
    stats: vib::numeric::Stats,
    contacts: Vec<(String, vib::numeric::ContactHistory)>,
}

fn simulated(model: &Model, settings: &Settings) -> Trajectory {
    let mut rows = CollectedRows::default();
    let report: Run =
        simulate(model, settings, &mut rows).unwrap_or_else(|e| panic!("simulate: {e}"));
    Trajectory {
        rows: rows.rows,
        stats: report.stats,
        contacts: report.contacts,
    }
}

/// simulate with the default tolerances, a row every `every` seconds.
fn run(model: &Model, t_end: f64, every: f64) -> Trajectory {
    let settings = Settings {
        method: Method::Rk45,
        dt: None,
        rtol: 1e-8,
        atol: 1e-10,
        t_end: Some(t_end),
        every: Some(every),
        linear_about: None,
        backend: vib::symbolic::Backend::Native,
    };
    simulated(model, &settings)
}

/// The friction joint (examples/friction_joint.vib) in closed form: in a
/// slip phase M x'' + K x = s F (−1, 1) (two modes about a shifted rest
/// point), in a stick phase the pair moves as one mass m1 + m2 on k1 with
/// the spring between them frozen. Events: the relative velocity's zero
/// (found by scanning and bisecting the closed form), the stuck force
/// reaching F.
struct JointReference {
    m: [f64; 2],
    k1: f64,
    k: f64,
    f: f64,
    /// (start time, slip sign or None for stuck, state [x1, x2, v1, v2]).
    phases: Vec<(f64, Option<f64>, [f64; 4])>,
}

impl JointReference {
    fn new(model: &Model) -> Self {
        JointReference {
            m: [value(model, "m1"), value(model, "m2")],
            k1: value(model, "k1"),
            k: value(model, "k"),
            f: value(model, "F"),
            phases: Vec::new(),
        }
    }

    /// M-orthonormal modes (ω, φ) of M x'' + K x = 0.
    fn modes(&self) -> [(f64, [f64; 2]); 2] {
        let [m1, m2] = self.m;
        let (s1, s2) = (1.0 / m1.sqrt(), 1.0 / m2.sqrt());
        // A = M^(-1/2) K M^(-1/2), K = [[k1 + k, −k], [−k, k]].
        let (a, b, d) = (
            (self.k1 + self.k) * s1 * s1,
            -self.k * s1 * s2,
            self.k * s2 * s2,
        );
        let mean = 0.5 * (a + d);
        let radius = (0.25 * (a - d) * (a - d) + b * b).sqrt();
        [mean - radius, mean + radius].map(|lambda| {
            let (u1, u2) = (b, lambda - a);
            let norm = (u1 * u1 + u2 * u2).sqrt();
            (lambda.sqrt(), [s1 * u1 / norm, s2 * u2 / norm])
        })
    }

    /// The state τ after the start of a phase.
    fn state(&self, sign: Option<f64>, start: &[f64; 4], tau: f64) -> [f64; 4] {
        let [m1, m2] = self.m;
        match sign {
            Some(s) => {
                // Rest point K xp = s F (−1, 1): x1 = 0, x2 = s F / k.
                let xp = [0.0, s * self.f / self.k];
                let mut out = [xp[0], xp[1], 0.0, 0.0];
                for (omega, phi) in self.modes() {
                    let alpha = phi[0] * m1 * (start[0] - xp[0]) + phi[1] * m2 * (start[1] - xp[1]);
                    let beta = (phi[0] * m1 * start[2] + phi[1] * m2 * start[3]) / omega;
                    let (sin, cos) = (omega * tau).sin_cos();
                    for i in 0..2 {
                        out[i] += phi[i] * (alpha * cos + beta * sin);
                        out[2 + i] += phi[i] * omega * (beta * cos - alpha * sin);
                    }
                }
                out
            }
            None => {
                let omega = (self.k1 / (m1 + m2)).sqrt();
                let gap = start[1] - start[0];
                let (sin, cos) = (omega * tau).sin_cos();
                let x = start[0] * cos + start[2] / omega * sin;
                let v = start[2] * cos - start[0] * omega * sin;
                [x, x + gap, v, v]
            }
        }
    }

    /// σ that holds the joint at a stuck state: m2 x2'' = −k (x2 − x1) + F σ.
    fn stuck_force(&self, y: &[f64; 4]) -> f64 {
        let [m1, m2] = self.m;
        let acceleration = -self.k1 * y[0] / (m1 + m2);
        (m2 * acceleration + self.k * (y[1] - y[0])) / self.f
    }

    /// At zero relative velocity: the slip direction Newton allows (the
    /// relative acceleration leaving zero that way), else stuck.
    fn decide(&self, y: &[f64; 4]) -> Option<f64> {
        let [m1, m2] = self.m;
        [1.0, -1.0].into_iter().find(|&s| {
            let spring = self.k * (y[1] - y[0]);
            let a1 = (-self.k1 * y[0] + spring - s * self.f) / m1;
            let a2 = (-spring + s * self.f) / m2;
            s * (a1 - a2) > 0.0
        })
    }

    /// The first τ in (0, horizon] where `event` turns non-positive, if any.
    fn first_event(horizon: f64, event: impl Fn(f64) -> f64) -> Option<f64> {
        let h = 1e-3;
        let mut a = 1e-9;
        while a < horizon {
            let b = (a + h).min(horizon);
            if event(b) <= 0.0 {
                let (mut lo, mut hi) = (a, b);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if event(mid) <= 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(hi);
            }
            a = b;
        }
        None
    }

    /// Builds the phases from `start` (at rest relative to each other) to `t_end`.
    fn solve(&mut self, start: [f64; 4], t_end: f64) {
        let mut t = 0.0;
        let mut y = start;
        let mut mode = self.decide(&y);
        while t < t_end {
            self.phases.push((t, mode, y));
            let phase_start = y;
            let horizon = t_end - t;
            let end = match mode {
                Some(s) => Self::first_event(horizon, |tau| {
                    let z = self.state(mode, &phase_start, tau);
                    s * (z[2] - z[3])
                }),
                None => Self::first_event(horizon, |tau| {
                    1.0 - self.stuck_force(&self.state(None, &phase_start, tau)).abs()
                }),
            };
            let Some(tau) = end else {
                break;
            };
            t += tau;
            y = self.state(mode, &phase_start, tau);
            mode = match mode {
                Some(_) => {
                    // Momentum kept, relative velocity zero.
                    let v = (self.m[0] * y[2] + self.m[1] * y[3]) / (self.m[0] + self.m[1]);
                    y[2] = v;
                    y[3] = v;
                    self.decide(&y)
                }
                None => Some(self.stuck_force(&y).signum()),
            };
        }
    }

    fn at(&self, t: f64) -> [f64; 4] {
        let phase = self
            .phases
            .iter()
            .rev()
            .find(|p| p.0 <= t)
            .unwrap_or(&self.phases[0]);
        self.state(phase.1, &phase.2, t - phase.0)
    }
}

#[test]
fn friction_joint_follows_the_piecewise_closed_form_and_sticks_for_good() {
    let model = example_model("friction_joint.vib", &[]);
    let t_end = 5.0;
    let trajectory = run(&model, t_end, 0.01);
    let mut reference = JointReference::new(&model);
    reference.solve([0.0, 0.2, 0.0, 0.0], t_end);
    let mut worst: f64 = 0.0;
    for row in &trajectory.rows {
        let expected = reference.at(row[0]);
        for i in 0..4 {
            worst = worst.max((row[1 + i] - expected[i]).abs());
        }
    }
    assert!(worst < 1e-6, "largest difference {worst}");
    let (label, history) = &trajectory.contacts[0];
    assert_eq!(label, "x1' - x2'");
    let last = reference.phases.last().map(|p| (p.0, p.1));
    let Some((last_start, None)) = last else {
        panic!("the reference does not end stuck: {:?}", reference.phases);
    };
    let stuck_since = history.stuck_since.unwrap_or(f64::NAN);
    assert!(
        (stuck_since - last_start).abs() < 1e-6,
        "stuck from {stuck_since}, the reference from {last_start}"
    );
    let stick_phases = reference.phases.iter().filter(|p| p.1.is_none()).count() as u64;
    let slip_phases = reference.phases.len() as u64 - stick_phases;
    assert_eq!(
        (history.slip_phases, history.stick_phases),
        (slip_phases, stick_phases)
    );
    // Stuck for good: the reduced system costs a few steps per period of the
    // pair (ω = √(k1/(m1 + m2))), no more than sliding did.
    assert!(
        trajectory.stats.steps < 2_000,
        "{} steps",
        trajectory.stats.steps
    );
}

#[test]
fn block_on_the_ground_loses_4f_over_k_per_cycle_and_stops_inside_the_band() {
    let model = example_model("coulomb.vib", &[]);
    let (m, k) = (value(&model, "m"), value(&model, "k"));
    let band = value(&model, "mu") * m * value(&model, "g") / k;
    let omega = (k / m).sqrt();
    let x0 = 0.05;
    let trajectory = run(&model, 20.0, 0.001);
    // Closed form: half-cycle j ends at t = jπ/ω at the extreme
    // (−1)^j (x0 − 2jδ); it stops at the first extreme inside the band δ.
    let stops = (0..)
        .find(|&j| (x0 - 2.0 * band * j as f64).abs() <= band)
        .unwrap_or(0);
    let x_stop = (-1f64).powi(stops) * (x0 - 2.0 * band * stops as f64);
    let t_stop = stops as f64 * PI / omega;
    let history = trajectory.contacts[0].1;
    let stuck_since = history.stuck_since.unwrap_or(f64::NAN);
    assert!(
        (stuck_since - t_stop).abs() < 1e-8,
        "{stuck_since} vs {t_stop}"
    );
    assert_eq!(
        (history.slip_phases, history.stick_phases),
        (stops as u64, 1)
    );
    assert!(x_stop.abs() <= band);
    let held = trajectory
        .rows
        .iter()
        .find(|r| r[0] >= t_stop)
        .unwrap_or_else(|| panic!("no row after the stop"));
    for row in &trajectory.rows {
        let t = row[0];
        let expected = if t >= t_stop {
            x_stop
        } else {
            let j = (t * omega / PI).floor() as i32;
            let extreme = (-1f64).powi(j) * (x0 - 2.0 * band * j as f64);
            let centre = extreme.signum() * band;
            centre + (extreme - centre) * (omega * (t - j as f64 * PI / omega)).cos()
        };
        assert!(
            (row[1] - expected).abs() < 1e-7,
            "t = {t}: {} vs {expected}",
            row[1]
        );
        if t >= t_stop {
            // Held exactly where it stopped.
            assert_eq!((row[1], row[2]), (held[1], 0.0), "t = {t}");
        }
    }
    // The simulated extremes (largest |x| of the rows around each reversal
    // jπ/ω, rows 1 ms apart: within ω²|x|Δt²/2 ≈ 1e-8 of the extreme) a
    // whole cycle apart differ by 4δ.
    let extremes: Vec<f64> = (0..stops)
        .map(|j| {
            let t_j = j as f64 * PI / omega;
            trajectory
                .rows
                .iter()
                .filter(|r| (r[0] - t_j).abs() <= 0.002)
                .map(|r| r[1].abs())
                .fold(0.0, f64::max)
        })
        .collect();
    assert!(extremes.len() >= 3);
    for pair in extremes.windows(3) {
        let drop = pair[0] - pair[2];
        assert!(
            (drop - 4.0 * band).abs() < 1e-7,
            "drop {drop} vs {}",
            4.0 * band
        );
    }
}

#[test]
fn two_blocks_dissipate_the_friction_work_and_rest_within_their_limits() {
    let model = example_model("two_blocks.vib", &[]);
    let (k1, k) = (value(&model, "k1"), value(&model, "k"));
    let (mu, g) = (value(&model, "mu"), value(&model, "g"));
    let limits = [mu * value(&model, "m1") * g, mu * value(&model, "m2") * g];
    let every = 1e-4;
    let trajectory = run(&model, 4.0, every);
    // Energy lost = ∫ Σ F_i |x_i'| dt (trapezoids on the fine rows).
    let mut work = 0.0;
    for pair in trajectory.rows.windows(2) {
        let power = |r: &Vec<f64>| limits[0] * r[3].abs() + limits[1] * r[4].abs();
        work += 0.5 * (pair[1][0] - pair[0][0]) * (power(&pair[0]) + power(&pair[1]));
    }
    let energy = |r: &Vec<f64>| r[r.len() - 1];
    let (first, last) = (
        &trajectory.rows[0],
        &trajectory.rows[trajectory.rows.len() - 1],
    );
    let lost = energy(first) - energy(last);
    assert!(
        (lost - work).abs() < 1e-6 * energy(first),
        "lost {lost}, friction work {work}"
    );
    // At rest for good, each block held by no more than its friction.
    assert_eq!((last[3], last[4]), (0.0, 0.0));
    let (x1, x2) = (last[1], last[2]);
    assert!((-k1 * x1 + k * (x2 - x1)).abs() <= limits[0] * (1.0 + 1e-12));
    assert!((k * (x2 - x1)).abs() <= limits[1] * (1.0 + 1e-12));
    for (_, history) in &trajectory.contacts {
        assert!(history.stuck_since.is_some(), "{:?}", trajectory.contacts);
    }
}

#[test]
fn belt_reaches_a_stick_slip_limit_cycle_released_at_the_static_limit() {
    let model = example_model("belt.vib", &[]);
    let (k, v0, fs) = (value(&model, "k"), value(&model, "v0"), value(&model, "Fs"));
    let trajectory = run(&model, 10.0, 1e-3);
    // Stuck rows move with the belt exactly; the phases start and end at events.
    let carried: Vec<&Vec<f64>> = trajectory.rows.iter().filter(|r| r[2] == v0).collect();
    assert!(!carried.is_empty());
    // Released where the spring reaches the static friction, x = Fs/k: no
    // carried row beyond it.
    let release = fs / k;
    assert!(carried.iter().all(|r| r[1] <= release * (1.0 + 1e-9)));
    let history = trajectory.contacts[0].1;
    assert!(history.stick_phases >= 5, "{history:?}");
    assert!(
        history.slip_phases.abs_diff(history.stick_phases) <= 1,
        "{history:?}"
    );
    // A limit cycle: after the first, the starts of the stick phases (the
    // first carried row after a slipping one) repeat at one period.
    let mut starts = Vec::new();
    for pair in trajectory.rows.windows(2) {
        if pair[0][2] != v0 && pair[1][2] == v0 {
            starts.push((pair[1][0], pair[1][1]));
        }
    }
    assert!(starts.len() >= 5, "{starts:?}");
    let period = starts[2].0 - starts[1].0;
    for pair in starts[1..].windows(2) {
        assert!(
            ((pair[1].0 - pair[0].0) - period).abs() < 2e-3,
            "{starts:?}"
        );
        assert!((pair[1].1 - pair[0].1).abs() < 1e-3, "{starts:?}");
    }
}

#[test]
fn brake_holds_against_the_load_without_slipping_or_small_steps() {
    let model = example_model("brake.vib", &[]);
    let settings = Settings {
        method: Method::Rk45,
        dt: None,
        rtol: 1e-8,
        atol: 1e-10,
        t_end: Some(100.0),
        every: None,
        linear_about: None,
        backend: vib::symbolic::Backend::Native,
    };
    let trajectory = simulated(&model, &settings);
    assert!(trajectory.rows.iter().all(|r| r[1] == 0.02 && r[2] == 0.0));
    let history = trajectory.contacts[0].1;
    assert_eq!((history.slip_phases, history.stick_phases), (0, 1));
    assert_eq!(history.stuck_since, Some(0.0));
    // Nothing moves: the steps grow to the end at once.
    assert!(trajectory.stats.steps < 50, "{:?}", trajectory.stats);
}
