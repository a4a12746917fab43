//! Holonomic constraints (spec §3.8) against closed forms, hand-reduced
//! models and SymPy: the four examples of `examples/constraints/`.
//!
//! λ at rest was checked against SymPy's `LagrangesMethod(L, qs,
//! hol_coneqs=[Φ]).solve_multipliers(op_point=rest)` (a throw-away script:
//! the Lagrangians and constraints of the four examples, written again in
//! SymPy, with the same parameter values). It gave λ = 981/100 (m g, the
//! rod's tension, as the constraint is written sqrt(x² + y²) = l) for the
//! Cartesian pendulum at the bottom, 5 for the bead at its off-centre rest,
//! 327/80 for the block and bob at rest, and −4/3 for the rolling disk held
//! at x = 0.02 m, θ = 0.2 rad from rest (SymPy's sign, as vib's).

use vib::analysis::simulation::{CollectedRows, Settings, simulate};
use vib::analysis::{Analysis, Stability, analyze};
use vib::model::{Model, check_source};
use vib::numeric::Method;

pub(crate) fn model_of(path: &str) -> Model {
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    let source = std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{path}: {e}"));
    check_source(&source, &[]).unwrap_or_else(|e| panic!("{path}: {e:?}"))
}

fn analysis_of(path: &str) -> Analysis {
    analyze(&model_of(path), &[]).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The ω_n of every stable equilibrium's modes.
fn stable_omegas(analysis: &Analysis) -> Vec<Vec<f64>> {
    analysis
        .equilibria
        .iter()
        .filter(|e| e.stability == Stability::Stable)
        .map(|e| e.modes.iter().filter_map(|m| m.omega_n).collect())
        .collect()
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * b.abs().max(1e-300)
}

fn run(path: &str, t_end: f64, every: f64) -> CollectedRows {
    run_model(&model_of(path), None, t_end, every)
}

/// The rows of `simulate` (RK45 at rtol 1e-12, interpreted), linearised
/// about `linear_about` where given.
pub(crate) fn run_model(
    model: &Model,
    linear_about: Option<Vec<f64>>,
    t_end: f64,
    every: f64,
) -> CollectedRows {
    let settings = Settings {
        method: Method::Rk45,
        dt: None,
        rtol: 1e-12,
        atol: 1e-14,
        t_end: Some(t_end),
        every: Some(every),
        linear_about,
        backend: vib::symbolic::Backend::Interpreter,
    };
    let mut rows = CollectedRows::default();
    simulate(model, &settings, &mut rows).unwrap_or_else(|e| panic!("{:?}: {e}", model.title));
    rows
}

pub(crate) fn column(rows: &CollectedRows, name: &str) -> Vec<f64> {
    let index = rows
        .header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {:?}", rows.header));
    rows.rows.iter().map(|r| r[index]).collect()
}

/// The multiplier of the first equilibrium (or of `index`).
fn multiplier(analysis: &Analysis, index: usize) -> f64 {
    let data = analysis.equilibria[index]
        .constraint_data
        .as_ref()
        .unwrap_or_else(|| panic!("no constraint data"));
    *data
        .multipliers
        .iter()
        .next()
        .map(|(_, v)| v)
        .unwrap_or(&f64::NAN)
}

#[test]
fn cartesian_pendulum_has_the_pendulums_frequency_and_tension() {
    let (g, l, m) = (9.81f64, 0.8f64, 1.0f64);
    let analysis = analysis_of("examples/constraints/cartesian_pendulum.vib");
    assert_eq!(stable_omegas(&analysis).len(), 1);
    let omega = stable_omegas(&analysis)[0][0];
    assert!(close(omega, (g / l).sqrt(), 1e-9), "{omega}");
    // λ at rest: the tension m g = 981/100 (SymPy).
    assert!(close(multiplier(&analysis, 0), 981.0 / 100.0, 1e-12));
    let constrained = analysis
        .constrained
        .as_ref()
        .unwrap_or_else(|| panic!("summary"));
    assert_eq!(constrained.degrees_of_freedom, 1);
    assert_eq!(constrained.constraints, ["rod"]);
    // The hand-reduced pendulum has the same ω_n.
    let reduced = analysis_of("tests/library/reduced/pendulum.vib");
    assert!(close(stable_omegas(&reduced)[0][0], omega, 1e-9));
    let _ = m;
}

#[test]
fn cartesian_pendulum_tension_along_a_swing_is_m_g_3cos_minus_2cos0() {
    let (g, l, m) = (9.81f64, 0.8f64, 1.0f64);
    let theta0 = 60f64.to_radians();
    let rows = run("examples/constraints/cartesian_pendulum.vib", 3.0, 0.01);
    let (x, y, lambda) = (
        column(&rows, "x"),
        column(&rows, "y"),
        column(&rows, "λ_rod"),
    );
    let mut worst = 0.0f64;
    for i in 0..x.len() {
        let cos = -y[i] / l;
        // Tension = |λ ∇Φ| = λ (∇Φ is a unit vector).
        let tension = lambda[i];
        let expected = m * g * (3.0 * cos - 2.0 * theta0.cos());
        worst = worst.max((tension - expected).abs() / (m * g));
        // Drift from the rod: relative to l.
        let drift = ((x[i] * x[i] + y[i] * y[i]).sqrt() - l).abs() / l;
        assert!(drift <= 1e-9, "drift {drift} at row {i}");
    }
    assert!(worst <= 1e-8, "tension off by {worst} m g");
}

#[test]
fn cartesian_pendulum_follows_the_hand_reduced_pendulum() {
    let l = 0.8f64;
    let full = run("examples/constraints/cartesian_pendulum.vib", 3.0, 0.05);
    let reduced = run("tests/library/reduced/pendulum.vib", 3.0, 0.05);
    let (x, y) = (column(&full, "x"), column(&full, "y"));
    let theta = column(&reduced, "θ");
    assert_eq!(x.len(), theta.len());
    for i in 0..x.len() {
        assert!(
            (x[i] - l * theta[i].sin()).abs() <= 1e-8 * l,
            "x at row {i}"
        );
        assert!(
            (y[i] + l * theta[i].cos()).abs() <= 1e-8 * l,
            "y at row {i}"
        );
    }
}

#[test]
fn bead_on_a_turning_hoop_rests_off_centre() {
    let (g, r, w, m) = (9.81f64, 0.5f64, 10.0f64, 0.1f64);
    let analysis = analysis_of("examples/constraints/bead_on_hoop.vib");
    let cos = g / (r * w * w);
    let sin = (1.0 - cos * cos).sqrt();
    let stable: Vec<_> = analysis
        .equilibria
        .iter()
        .enumerate()
        .filter(|(_, e)| e.stability == Stability::Stable)
        .collect();
    assert_eq!(stable.len(), 2, "the two off-centre rests");
    for (index, e) in &stable {
        assert!(close(e.values[0].abs(), r * sin, 1e-9), "{:?}", e.values);
        assert!(close(e.values[1], -r * cos, 1e-9), "{:?}", e.values);
        let omega = e.modes[0].omega_n.unwrap_or(f64::NAN);
        assert!(close(omega, w * sin, 1e-9), "{omega}");
        // λ = m W²/2 = 5 (SymPy); the reaction |λ ∇Φ| = m W² R.
        let lambda = multiplier(&analysis, *index);
        assert!(close(lambda, 5.0, 1e-12), "{lambda}");
        assert!(close(2.0 * lambda * r, m * w * w * r, 1e-12));
    }
    let reduced = analysis_of("tests/library/reduced/hoop.vib");
    assert!(close(stable_omegas(&reduced)[0][0], w * sin, 1e-9));
    // The bottom is unstable for R W² > g.
    let bottom = analysis
        .equilibria
        .iter()
        .find(|e| e.values[0] == 0.0 && e.values[1] < 0.0)
        .unwrap_or_else(|| panic!("bottom"));
    assert_eq!(bottom.stability, Stability::UnstableDivergent);
}

#[test]
fn bead_on_a_turning_hoop_follows_the_hand_reduced_bead() {
    let r = 0.5f64;
    let full = run("examples/constraints/bead_on_hoop.vib", 2.0, 0.05);
    let reduced = run("tests/library/reduced/hoop.vib", 2.0, 0.05);
    let (x, z) = (column(&full, "x"), column(&full, "z"));
    let theta = column(&reduced, "θ");
    for i in 0..x.len() {
        assert!(
            (x[i] - r * theta[i].sin()).abs() <= 1e-8 * r,
            "x at row {i}"
        );
        assert!(
            (z[i] + r * theta[i].cos()).abs() <= 1e-8 * r,
            "z at row {i}"
        );
    }
}

#[test]
fn block_and_bob_match_the_hand_reduced_model() {
    let analysis = analysis_of("examples/constraints/block_and_bob.vib");
    let reduced = analysis_of("tests/library/reduced/block_and_bob.vib");
    let full = &stable_omegas(&analysis)[0];
    let hand = &stable_omegas(&reduced)[0];
    assert_eq!(full.len(), 2);
    for (a, b) in full.iter().zip(hand) {
        assert!(close(*a, *b, 1e-9), "{a} vs {b}");
    }
    // The closed form: 0.36 w² − 14.5575 w + 117.72 = 0 in w = ω².
    let (a, b, c) = (0.36f64, -14.5575f64, 117.72f64);
    let root = (b * b - 4.0 * a * c).sqrt();
    assert!(close(full[0], ((-b - root) / (2.0 * a)).sqrt(), 1e-9));
    assert!(close(full[1], ((-b + root) / (2.0 * a)).sqrt(), 1e-9));
    // λ at rest = m g / (2 l) = 327/80 (SymPy).
    assert!(close(multiplier(&analysis, 0), 327.0 / 80.0, 1e-12));
    let l = 0.6f64;
    let rows_full = run("examples/constraints/block_and_bob.vib", 3.0, 0.05);
    let rows_hand = run("tests/library/reduced/block_and_bob.vib", 3.0, 0.05);
    let (x, bx, by) = (
        column(&rows_full, "x"),
        column(&rows_full, "bx"),
        column(&rows_full, "by"),
    );
    let (xh, theta) = (column(&rows_hand, "x"), column(&rows_hand, "θ"));
    for i in 0..x.len() {
        assert!((x[i] - xh[i]).abs() <= 1e-8 * l, "x at row {i}");
        assert!(
            (bx[i] - xh[i] - l * theta[i].sin()).abs() <= 1e-8 * l,
            "bx at row {i}"
        );
        assert!(
            (by[i] + l * theta[i].cos()).abs() <= 1e-8 * l,
            "by at row {i}"
        );
    }
}

#[test]
fn rolling_disk_frequency_and_the_friction_that_keeps_it_rolling() {
    let (m, r, j, k) = (2.0f64, 0.1f64, 0.01f64, 200.0f64);
    let analysis = analysis_of("examples/constraints/rolling_disk_constrained.vib");
    let omega = stable_omegas(&analysis)[0][0];
    assert!(
        close(omega, (k * r * r / (j + m * r * r)).sqrt(), 1e-9),
        "{omega}"
    );
    let reduced = analysis_of("tests/library/reduced/rolling_disk.vib");
    assert!(close(stable_omegas(&reduced)[0][0], omega, 1e-9));
    // Along the motion, λ = −k x/(1 + m r²/J) (SymPy: −4/3 at x = 0.02 m),
    // and the friction force on x is −λ.
    let rows = run(
        "examples/constraints/rolling_disk_constrained.vib",
        1.0,
        0.05,
    );
    let (x, lambda) = (column(&rows, "x"), column(&rows, "λ_rolling"));
    assert!(close(lambda[0], -4.0 / 3.0, 1e-12), "{}", lambda[0]);
    for i in 0..x.len() {
        let expected = -k * x[i] / (1.0 + m * r * r / j);
        assert!(
            (lambda[i] - expected).abs() <= 1e-9 * k * 0.02,
            "λ at row {i}"
        );
    }
    let hand = run("tests/library/reduced/rolling_disk.vib", 1.0, 0.05);
    let xh = column(&hand, "x");
    for i in 0..x.len() {
        assert!((x[i] - xh[i]).abs() <= 1e-8 * 0.02, "x at row {i}");
    }
}

#[test]
fn an_init_off_the_constraint_is_an_error_naming_it() {
    let source = "param l = 1\ncoord x\ncoord y\nkinetic 1/2*(x'^2 + y'^2)\n\
                  potential 9.81*y\nconstraint rod: x^2 + y^2 = l^2\ninit x = 0.5, y = -0.866\n";
    let model = check_source(source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let settings = Settings {
        method: Method::Rk45,
        dt: None,
        rtol: 1e-8,
        atol: 1e-10,
        t_end: Some(0.1),
        every: None,
        linear_about: None,
        backend: vib::symbolic::Backend::Interpreter,
    };
    let mut rows = CollectedRows::default();
    let error = simulate(&model, &settings, &mut rows)
        .err()
        .map(|e| e.to_string());
    let message = error.unwrap_or_default();
    assert!(
        message.contains("constraint 'rod'") && message.contains("residual"),
        "{message}"
    );
    assert!(rows.rows.is_empty());
}

#[test]
fn inconsistent_initial_velocities_are_projected_with_a_warning() {
    let source = "param l = 1\ncoord x\ncoord y\nkinetic 1/2*(x'^2 + y'^2)\n\
                  potential 9.81*y\nconstraint rod: x^2 + y^2 = l^2\ninit y = -1, x' = 1, y' = 1\n";
    let model = check_source(source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let settings = Settings {
        method: Method::Rk4,
        dt: Some(0.001),
        rtol: 1e-8,
        atol: 1e-10,
        t_end: Some(0.01),
        every: None,
        linear_about: None,
        backend: vib::symbolic::Backend::Interpreter,
    };
    let mut rows = CollectedRows::default();
    let run = simulate(&model, &settings, &mut rows).unwrap_or_else(|e| panic!("{e}"));
    let warning = run
        .notes
        .iter()
        .find(|n| n.is_warning())
        .map(|n| n.to_string())
        .unwrap_or_default();
    assert!(warning.contains("x' = 1, y' = 0"), "{warning}");
    assert_eq!(rows.rows[0][3], 1.0);
    assert_eq!(rows.rows[0][4], 0.0);
}

#[test]
fn constraint_errors_are_located_and_coded() {
    let cases = [
        ("constraint rod: x^2 + y'^2 = l^2", "constraint-velocity"),
        ("constraint rod: x = l*l", "constraint-dimension"),
        ("constraint rod: l = l", "constraint-without-coordinate"),
        ("constraint x: x = y", "declared-twice"),
    ];
    for (line, code) in cases {
        let source =
            format!("param l = 1 m\ncoord x m\ncoord y m\nkinetic 1/2*(x'^2 + y'^2)\n{line}\n");
        let errors = check_source(&source, &[]).err().unwrap_or_default();
        assert!(errors.iter().any(|d| d.code == code), "{line}: {errors:?}");
    }
    let source = "param l = 1 m\ncoord x m\ncoord y m\nkinetic 1/2*(x'^2 + y'^2)\n\
                  constraint rod: x^2 + y^2 = l^2\npotential rod*x\n";
    let errors = check_source(source, &[]).err().unwrap_or_default();
    assert!(
        errors.iter().any(|d| d.code == "constraint-as-value"),
        "{errors:?}"
    );
    let source = "coord x\nkinetic x'^2\nconstraint a: x = 1\n";
    let errors = check_source(source, &[]).err().unwrap_or_default();
    assert!(
        errors.iter().any(|d| d.code == "no-degree-of-freedom"),
        "{errors:?}"
    );
}

#[test]
fn a_driven_constrained_model_has_the_reduced_steady_state_and_receptance() {
    // The rolling disk with a damper and F cos(w t) on x: on the
    // constraints it is one coordinate of mass m + J/r², so
    // X = F / (k − (m + J/r²) w² + i c w).
    let source = "param m = 2 kg\nparam r = 0.1 m\nparam J = 0.01 kg*m^2\nparam k = 200 N/m\n\
                  param c = 1 N*s/m\nparam F = 1 N\nparam w = 5 rad/s\ncoord x m in [-1, 1]\n\
                  coord θ rad in [-10, 10]\nkinetic 1/2*m*x'^2 + 1/2*J*θ'^2\n\
                  potential 1/2*k*x^2\ndissipation 1/2*c*x'^2\nforce x = F*cos(w*t)\n\
                  constraint rolling: x = r*θ\n";
    let model = check_source(source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let analysis = analyze(&model, &[]).unwrap_or_else(|e| panic!("{e}"));
    let (m, r, j, k, c, f, w) = (2.0f64, 0.1f64, 0.01f64, 200.0f64, 1.0f64, 1.0f64, 5.0f64);
    let mass = m + j / (r * r);
    let re = k - mass * w * w;
    let im = c * w;
    let amplitude = f / (re * re + im * im).sqrt();
    let lag = im.atan2(re);
    let state = analysis
        .steady_state
        .as_ref()
        .unwrap_or_else(|| panic!("steady state"));
    let row = &state.frequencies[0];
    let x = row
        .amplitude
        .iter()
        .find(|(n, _)| *n == "x")
        .map(|(_, v)| *v);
    let theta = row
        .amplitude
        .iter()
        .find(|(n, _)| *n == "θ")
        .map(|(_, v)| *v);
    let phase = row
        .phase_lag
        .iter()
        .find(|(n, _)| *n == "x")
        .map(|(_, v)| *v);
    assert!(
        close(x.unwrap_or(f64::NAN), amplitude, 1e-9),
        "{x:?} vs {amplitude}"
    );
    assert!(
        close(theta.unwrap_or(f64::NAN), amplitude / r, 1e-9),
        "{theta:?}"
    );
    assert!(
        close(phase.unwrap_or(f64::NAN), lag, 1e-9),
        "{phase:?} vs {lag}"
    );
    // The receptance of x to a unit force on x, the same from `frf`.
    let mut derived = vib::mechanics::derive(&model).unwrap_or_else(|e| panic!("{e}"));
    let values = [1.0, 5.0, 12.0];
    let sweep = vib::analysis::forced::frequency_sweep(
        &model,
        &mut derived,
        &vib::analysis::forced::Drive::Input(0),
        &values,
        Some(0),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for (i, &omega) in values.iter().enumerate() {
        let re = k - mass * omega * omega;
        let expected = 1.0 / (re * re + (c * omega).powi(2)).sqrt();
        let got = sweep.rows.amplitude(0)[i];
        assert!(
            close(got, expected, 1e-9),
            "ω = {omega}: {got} vs {expected}"
        );
    }
    // The model's own forcing F cos(w t) swept in w (frf --param).
    let w_index = model
        .params
        .iter()
        .position(|p| p.name == "w")
        .unwrap_or(usize::MAX);
    let sweep = vib::analysis::forced::frequency_sweep(
        &model,
        &mut derived,
        &vib::analysis::forced::Drive::Parameter(w_index),
        &values,
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    for (i, &omega) in values.iter().enumerate() {
        let re = k - mass * omega * omega;
        let expected = f / (re * re + (c * omega).powi(2)).sqrt();
        let x = sweep.rows.amplitude(0)[i];
        let theta = sweep.rows.amplitude(1)[i];
        assert!(close(x, expected, 1e-9), "w = {omega}: {x} vs {expected}");
        assert!(close(theta, expected / r, 1e-9), "w = {omega}: θ {theta}");
    }
}

#[test]
fn a_turning_wire_drives_the_bead_out_as_cosh() {
    // A time-dependent constraint (a straight wire through the origin
    // turning at W): the bead's radius is r0 cosh(W t) from rest along the
    // wire. The initial velocity (0, 0) is projected onto the wire's
    // motion, (0, r0 W), with a warning.
    let source = "param m = 1 kg\nparam W = 2 rad/s\ncoord x m\ncoord y m\n\
                  kinetic 1/2*m*(x'^2 + y'^2)\nconstraint wire: y*cos(W*t) = x*sin(W*t)\n\
                  init x = 0.1\n";
    let model = check_source(source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let settings = Settings {
        method: Method::Rk45,
        dt: None,
        rtol: 1e-12,
        atol: 1e-14,
        t_end: Some(1.0),
        every: Some(0.1),
        linear_about: None,
        backend: vib::symbolic::Backend::Interpreter,
    };
    let mut rows = CollectedRows::default();
    let run = simulate(&model, &settings, &mut rows).unwrap_or_else(|e| panic!("{e}"));
    assert!(run.notes.iter().any(|n| n.is_warning()));
    let (w, r0) = (2.0f64, 0.1f64);
    for row in &rows.rows {
        let (t, x, y) = (row[0], row[1], row[2]);
        let r = r0 * (w * t).cosh();
        assert!((x - r * (w * t).cos()).abs() <= 1e-9, "x at t = {t}");
        assert!((y - r * (w * t).sin()).abs() <= 1e-9, "y at t = {t}");
    }
}

#[test]
fn dependent_constraints_and_a_continuum_of_rests_are_undetermined_with_a_note() {
    let source = "param k = 1 N/m\nparam m = 1 kg\ncoord x m\ncoord y m\ncoord z m\n\
                  kinetic 1/2*m*(x'^2 + y'^2 + z'^2)\npotential 1/2*k*(x^2 + y^2 + z^2)\n\
                  constraint a: x = y\nconstraint b: 2*x = 2*y\n";
    let model = check_source(source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let analysis = analyze(&model, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(analysis.equilibria.len(), 1);
    assert_eq!(analysis.equilibria[0].stability, Stability::Undetermined);
    assert!(
        analysis
            .notes
            .iter()
            .any(|n| n.to_string().contains("constraints are dependent")),
        "{:?}",
        analysis.notes
    );
    // Rolling without a spring: every point of x = r θ is a rest.
    let source = "param r = 0.1 m\nparam m = 1 kg\nparam J = 1 kg*m^2\ncoord x m\ncoord θ rad\n\
                  kinetic 1/2*m*x'^2 + 1/2*J*θ'^2\nconstraint rolling: x - r*θ = 0\n";
    let model = check_source(source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    let analysis = analyze(&model, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(analysis.equilibria.len(), 1, "one point of the continuum");
    assert_eq!(analysis.equilibria[0].values, [0.0, 0.0]);
    assert_eq!(analysis.equilibria[0].stability, Stability::Undetermined);
    assert!(
        analysis
            .notes
            .iter()
            .any(|n| n.to_string().contains("not isolated"))
    );
}
