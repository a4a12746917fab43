//! Constraints beyond the analysis at the model's values (spec §3.8):
//! `simulate --linear` on the constraints against the hand-reduced linear
//! motion, and `frf --param` of a parameter the constrained linearisation
//! depends on against the hand-reduced receptance.

use crate::constraints::{column, model_of, run_model};
use vib::analysis::simulation::{CollectedRows, Settings, simulate};
use vib::model::{Model, check_source};
use vib::numeric::Method;

fn run_linear(model: &Model, point: Vec<f64>, t_end: f64, every: f64) -> CollectedRows {
    run_model(model, Some(point), t_end, every)
}

#[test]
fn linear_bead_on_the_hoop_is_the_hand_reduced_oscillator() {
    // Hand reduction: θ from the bottom, x = R sin θ, z = −R cos θ;
    // L = ½ m R² θ'² + ½ m W² R² sin²θ + m g R cos θ, rest at
    // cos θ* = g/(R W²), linearised δθ'' = −W² sin²θ* δθ. In arc length
    // η = R δθ along the tangent t = (cos θ*, sin θ*): η(t) = η0 cos ω t,
    // η0 = t·(q_init − q0) (from rest). The x equation
    // m x'' − m W² x + 2 λ x = 0 linearised at x0 gives
    // λ = m W²/2 − m δx''/(2 x0) = m W²/2 + m ω² δx/(2 x0).
    let (m, g, r, w) = (0.1f64, 9.81f64, 0.5f64, 10.0f64);
    let cos = g / (r * w * w);
    let sin = (1.0 - cos * cos).sqrt();
    let (x0, z0) = (r * sin, -r * cos);
    let omega = w * sin;
    let (xi, zi) = (r * 1f64.sin(), -r * 1f64.cos());
    let eta0 = cos * (xi - x0) + sin * (zi - z0);
    let model = model_of("examples/constraints/bead_on_hoop.vib");
    let rows = run_linear(&model, vec![x0, z0], 2.0, 0.05);
    let (t, x, z) = (column(&rows, "t"), column(&rows, "x"), column(&rows, "z"));
    let lambda = column(&rows, "λ_hoop");
    let energy = column(&rows, "energy");
    assert_eq!(t.len(), 41);
    for i in 0..t.len() {
        let eta = eta0 * (omega * t[i]).cos();
        assert!(
            (x[i] - x0 - cos * eta).abs() <= 1e-8 * r,
            "x at t = {}",
            t[i]
        );
        assert!(
            (z[i] - z0 - sin * eta).abs() <= 1e-8 * r,
            "z at t = {}",
            t[i]
        );
        let expected = m * w * w / 2.0 + m * omega * omega * cos * eta / (2.0 * x0);
        assert!(
            (lambda[i] - expected).abs() <= 1e-8 * expected,
            "λ at t = {}: {} vs {expected}",
            t[i],
            lambda[i]
        );
        let e0 = 0.5 * m * omega * omega * eta0 * eta0;
        assert!(
            (energy[i] - e0).abs() <= 1e-9 * e0,
            "energy at t = {}",
            t[i]
        );
    }
}

#[test]
fn linear_cartesian_pendulum_swings_along_x_with_the_tension_m_g() {
    // About the bottom (0, −l) the tangent is x: x = x_init cos(√(g/l) t),
    // y = −l, and the tension's first-order change is 0 (it is m g plus
    // second-order terms).
    let (m, g, l) = (1.0f64, 9.81f64, 0.8f64);
    let model = model_of("examples/constraints/cartesian_pendulum.vib");
    // The default point: the stable equilibrium nearest the init.
    let point =
        vib::analysis::constrained_linear::default_point(&model).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        point[0].abs() <= 1e-12 && (point[1] + l).abs() <= 1e-12,
        "{point:?}"
    );
    let rows = run_linear(&model, point, 3.0, 0.1);
    let xi = l * 60f64.to_radians().sin();
    let omega = (g / l).sqrt();
    let (t, x, y) = (column(&rows, "t"), column(&rows, "x"), column(&rows, "y"));
    let lambda = column(&rows, "λ_rod");
    for i in 0..t.len() {
        let expected = xi * (omega * t[i]).cos();
        assert!((x[i] - expected).abs() <= 1e-8 * l, "x at t = {}", t[i]);
        assert!((y[i] + l).abs() <= 1e-12, "y at t = {}", t[i]);
        assert!(
            (lambda[i] - m * g).abs() <= 1e-9 * m * g,
            "λ at t = {}",
            t[i]
        );
    }
}

#[test]
fn linear_about_a_point_off_the_constraints_is_an_error() {
    let model = model_of("examples/constraints/cartesian_pendulum.vib");
    let settings = Settings {
        method: Method::Rk45,
        dt: None,
        rtol: 1e-9,
        atol: 1e-12,
        t_end: Some(1.0),
        every: Some(0.1),
        linear_about: Some(vec![0.0, 0.0]),
        backend: vib::symbolic::Backend::Interpreter,
    };
    let mut rows = CollectedRows::default();
    let error = simulate(&model, &settings, &mut rows).err();
    assert!(
        matches!(
            error,
            Some(vib::analysis::simulation::SimulateError::NotAnEquilibrium { .. })
        ),
        "{error:?}"
    );
    assert!(rows.rows.is_empty());
}

/// The bead on the turning hoop with a damper on x and the horizontal
/// force F cos(W t): its forcing's frequency is the hoop's speed.
fn driven_hoop(w: f64) -> Model {
    let source = format!(
        "param m = 0.1 kg\nparam g = 9.81 m/s^2\nparam R = 0.5 m\nparam W = {w} rad/s\n\
         param c = 0.05 N*s/m\nparam F = 0.2 N\ncoord x m in [-1, 1]\ncoord z m in [-1, 1]\n\
         kinetic 1/2*m*(x'^2 + z'^2) + 1/2*m*W^2*x^2\npotential m*g*z\n\
         dissipation 1/2*c*x'^2\nforce x = F*cos(W*t)\nconstraint hoop: x^2 + z^2 = R^2\n"
    );
    check_source(&source, &[]).unwrap_or_else(|e| panic!("{e:?}"))
}

fn sweep_w(model: &Model, values: &[f64]) -> vib::analysis::forced::FrequencySweep {
    let mut derived = vib::mechanics::derive(model).unwrap_or_else(|e| panic!("{e}"));
    let w = model
        .params
        .iter()
        .position(|p| p.name == "W")
        .unwrap_or(usize::MAX);
    vib::analysis::forced::frequency_sweep(
        model,
        &mut derived,
        &vib::analysis::forced::Drive::Parameter(w),
        values,
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn close(a: f64, b: f64, tolerance: f64) -> bool {
    (a - b).abs() <= tolerance * b.abs().max(1e-300)
}

#[test]
fn frf_over_the_hoops_speed_at_the_bottom_is_the_hand_reduced_receptance() {
    // Hand reduction at the bottom (stable for W² < g/R): θ from the
    // bottom, m R² θ'' + c R² θ' + (m g R − m W² R²) θ = F R cos(W t), so at
    // Ω = W: X_θ = F R / (m g R − 2 m W² R² + i W c R²), X_x = R X_θ, X_z = 0.
    // The stiffness follows W while the rest does not move.
    let (m, g, r, c, f) = (0.1f64, 9.81f64, 0.5f64, 0.05f64, 0.2f64);
    let values = [0.5, 1.0, 2.0, 2.9, 3.1, 4.0];
    let sweep = sweep_w(&driven_hoop(1.0), &values);
    for (i, &w) in values.iter().enumerate() {
        let re = m * g * r - 2.0 * m * w * w * r * r;
        let im = w * c * r * r;
        let x = r * f * r / (re * re + im * im).sqrt();
        let got = sweep.rows.amplitude(0)[i];
        assert!(close(got, x, 1e-9), "W = {w}: |X_x| {got} vs {x}");
        assert!(sweep.rows.amplitude(1)[i] <= 1e-12 * x, "W = {w}: X_z");
        let lag = im.atan2(re);
        let phase = sweep.rows.phase_lag(0)[i];
        assert!((phase - lag).abs() <= 1e-9, "W = {w}: lag {phase} vs {lag}");
    }
}

#[test]
fn frf_over_the_hoops_speed_off_centre_follows_the_moving_rest() {
    // For W² > g/R the bead rests where cos θ* = g/(R W²), which moves
    // with W. Hand reduction there: M_θ = m R², C_θ = c R² cos²θ*,
    // K_θ = m W² R² sin²θ*, Q_θ = F R cos θ*; at Ω = W,
    // K_θ − W² M_θ = −m W² R² cos²θ*, so X_x = R cos θ* X_θ =
    // F / (−m W² + i c W) and |X_z| = tan θ* |X_x|.
    let (m, g, r, c, f) = (0.1f64, 9.81f64, 0.5f64, 0.05f64, 0.2f64);
    let values = [5.0, 5.5, 6.0, 7.0, 8.0, 10.0];
    let sweep = sweep_w(&driven_hoop(6.0), &values);
    assert!(
        sweep.notes.iter().any(|n| n.contains("solved again")),
        "{:?}",
        sweep.notes
    );
    for (i, &w) in values.iter().enumerate() {
        let cos = g / (r * w * w);
        let tan = (1.0 - cos * cos).sqrt() / cos;
        let x = f / (w * (m * m * w * w + c * c).sqrt());
        let (got_x, got_z) = (sweep.rows.amplitude(0)[i], sweep.rows.amplitude(1)[i]);
        assert!(close(got_x, x, 1e-9), "W = {w}: |X_x| {got_x} vs {x}");
        assert!(
            close(got_z, tan * x, 1e-9),
            "W = {w}: |X_z| {got_z} vs {}",
            tan * x
        );
    }
}

fn conditions_of(path: &str) -> Vec<Option<String>> {
    let analysis = vib::analysis::analyze(&model_of(path), &[]).unwrap_or_else(|e| panic!("{e}"));
    analysis
        .equilibria
        .iter()
        .map(|e| e.stability_condition.clone())
        .collect()
}

#[test]
fn stability_conditions_on_the_constraints_are_the_reduced_stiffness() {
    // Hoop bottom: K_r = m g/R − m W² per unit arc (hand reduction), so
    // stable iff g > R W² (the off-centre rests exist iff g < R W²; their
    // position R sin θ* is no parameter: no condition, with the note).
    assert_eq!(
        conditions_of("examples/constraints/bead_on_hoop.vib"),
        [
            None,
            Some("4*(g - R*W^2)*m*R > 0".to_string()),
            Some("false".to_string()),
            None
        ]
    );
    // Cartesian pendulum: K_r = m g/l at the bottom, −m g/l at the top.
    assert_eq!(
        conditions_of("examples/constraints/cartesian_pendulum.vib"),
        [Some("m*g/l > 0".to_string()), Some("false".to_string())]
    );
    // Block and bob at rest (x, φ of the rod, hand-reduced):
    // M = [[M + m, m l], [m l, m l²]], K = [[k, 0], [0, m g l]] is positive
    // definite iff k > 0 and m g l > 0; on the tangent basis of ∇Φ =
    // (0, 0, −2l) the minors carry the positive factors 4 l² and 16 l⁴.
    let block = conditions_of("examples/constraints/block_and_bob.vib");
    assert_eq!(
        block,
        [Some("4*(m*g + k*l)*l > 0 and 16*m*k*g*l^3 > 0".to_string())]
    );
    assert_eq!(
        conditions_of("examples/constraints/rolling_disk_constrained.vib"),
        [Some("r^2*k > 0".to_string())]
    );
}
