//! What a student meets from the command line (issue 13): units as
//! declared in the text report, the notes `simulate` owes on stderr, usage
//! errors for options that cannot work, and the plots' structure.

use crate::common::{example, run, scratch_file};

fn path_of(name: &str) -> String {
    example(name).display().to_string()
}

#[test]
fn analyze_prints_parameters_as_declared_with_si_beside_and_the_equilibrium_in_mm() {
    let file = path_of("units_as_declared.vib");
    let (text, stderr, status) = run(&["analyze", &file]);
    assert_eq!(status, 0, "{stderr}");
    for shown in [
        "coordinates: x [mm]",
        "W = 5 rad/s,",
        "kt = 10 N*m/rad,",
        "E = 200 GPa (2e11 Pa)",
        "m = 250 g (0.25 kg)",
        "d = 5 mm (0.005 m)",
        "derived constants: k = 100000 N/m, f = 0.79577 1/s",
    ] {
        assert!(text.contains(shown), "missing '{shown}' in\n{text}");
    }
    // Equilibrium: k (x − d) + kt x / l² = 0, so x = k d / (k + kt/l²), in mm.
    let k = 200e9 * 1e-6 / 2.0;
    let x = k * 0.005 / (k + 10.0 / 4.0);
    let expected = format!(
        "equilibrium 1: x = {} mm",
        vib::analysis::format_number(x * 1e3)
    );
    assert!(text.contains(&expected), "missing '{expected}' in\n{text}");
    // JSON stays SI.
    let (json, _, status) = run(&["analyze", &file, "--json"]);
    assert_eq!(status, 0);
    let value: serde_json::Value = serde_json::from_str(&json).unwrap_or_default();
    assert_eq!(value["parameters"]["E"].as_f64(), Some(2e11));
    assert_eq!(value["parameters"]["m"].as_f64(), Some(0.25));
    let point = value["equilibria"][0]["point"]["x"]
        .as_f64()
        .unwrap_or(f64::NAN);
    assert!((point - x).abs() < 1e-12 * x, "{point} vs {x}");
    assert_eq!(value["coordinates"][0]["unit"], "m");
}

#[test]
fn a_degree_coordinate_shows_its_equilibria_in_degrees() {
    let model = "param m = 1 kg\nparam g = 9.81 m/s^2\nparam l = 1 m\ncoord θ deg in [-270, 270]\n\
                 kinetic 1/2*m*l^2*θ'^2\npotential m*g*l*(1 - cos(θ))\n";
    let file = scratch_file("degrees", "pendulum.vib", model);
    let (text, stderr, status) = run(&["analyze", &file.display().to_string()]);
    assert_eq!(status, 0, "{stderr}");
    assert!(text.contains(": θ = 0 deg\n"), "{text}");
    assert!(text.contains(": θ = 180 deg\n"), "{text}");
    assert!(text.contains(": θ = -180 deg\n"), "{text}");
}

/// The bolt's period 2π/√(k/m) from its parameters (examples/bolt.vib).
fn bolt_period() -> f64 {
    let model = crate::common::example_model("bolt.vib", &[]);
    let (k, m) = (
        crate::common::value(&model, "k"),
        crate::common::value(&model, "m"),
    );
    std::f64::consts::TAU / (k / m).sqrt()
}

#[test]
fn simulate_without_init_says_on_stderr_that_it_starts_at_rest() {
    let file = scratch_file(
        "rest",
        "no_init.vib",
        "param m = 1 kg\nparam k = 100 N/m\ncoord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\n",
    );
    let (csv, stderr, status) = run(&["simulate", &file.display().to_string(), "--t-end", "0.1"]);
    assert_eq!(status, 0, "{stderr}");
    assert!(
        stderr.contains("no `init`: the simulation starts at rest at the origin"),
        "{stderr}"
    );
    assert!(
        csv.lines()
            .nth(1)
            .is_some_and(|row| row.starts_with("0,0,0")),
        "{csv}"
    );
    let (_, stderr, _) = run(&["simulate", &path_of("bolt.vib"), "--t-end", "0.01"]);
    assert!(!stderr.contains("starts at rest"), "{stderr}");
}

#[test]
fn euler_with_every_0_1_and_no_dt_picks_a_step_that_divides_it_and_says_why() {
    let (csv, stderr, status) = run(&[
        "simulate",
        &path_of("bolt.vib"),
        "--method",
        "euler",
        "--every",
        "0.1",
        "--t-end",
        "0.3",
    ]);
    assert_eq!(status, 0, "{stderr}");
    let period = bolt_period();
    let steps = (0.1 / (period / 100.0)).ceil();
    let dt = 0.1 / steps;
    let note = format!(
        "--dt {} s (1/100 of the shortest period, {} s, of the modes at the equilibrium nearest the initial state, shortened to divide --every 0.1 into {steps} steps)",
        vib::analysis::format_number(dt),
        vib::analysis::format_number(period)
    );
    assert!(stderr.contains(&note), "expected\n{note}\nin\n{stderr}");
    let times: Vec<&str> = csv
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next())
        .collect();
    assert_eq!(times, ["0", "0.1", "0.2", "0.3"]);
}

#[test]
fn an_explicit_dt_that_does_not_divide_every_is_a_usage_error() {
    let (_, stderr, status) = run(&[
        "simulate",
        &path_of("bolt.vib"),
        "--method",
        "rk4",
        "--every",
        "0.1",
        "--dt",
        "0.03",
    ]);
    assert_eq!(status, 2, "{stderr}");
    assert!(
        stderr.contains("--every 0.1 is not a whole multiple of --dt 0.03"),
        "{stderr}"
    );
    let (_, stderr, status) = run(&[
        "simulate",
        &path_of("bolt.vib"),
        "--method",
        "rk4",
        "--every",
        "0.1",
        "--dt",
        "0.025",
        "--t-end",
        "0.2",
    ]);
    assert_eq!(status, 0, "{stderr}");
}

#[test]
fn the_default_t_end_is_ten_periods_and_stderr_says_so() {
    let (csv, stderr, status) = run(&["simulate", &path_of("bolt.vib")]);
    assert_eq!(status, 0, "{stderr}");
    let t_end = 10.0 * bolt_period();
    assert!(
        stderr.contains(&format!(
            "--t-end {} s (ten periods of the slowest oscillating mode",
            vib::analysis::format_number(t_end)
        )),
        "{stderr}"
    );
    let last: f64 = csv
        .lines()
        .last()
        .and_then(|l| l.split(',').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or(f64::NAN);
    assert!((last - t_end).abs() < 1e-9 * t_end, "{last} vs {t_end}");
}

#[test]
fn plot_into_a_png_name_is_a_usage_error_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-png", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let png = dir.join("p01.png");
    let png_text = png.display().to_string();
    let (_, stderr, status) = run(&[
        "simulate",
        &path_of("bolt.vib"),
        "--t-end",
        "0.01",
        "--plot",
        &png_text,
    ]);
    assert_eq!(status, 2, "{stderr}");
    assert!(stderr.contains("vib draws SVG only"), "{stderr}");
    assert!(!png.exists());
}

#[test]
fn the_linear_plot_title_says_linearised_about_the_point() {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-linear-title", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let svg = dir.join("linear.svg");
    let svg_text = svg.display().to_string();
    let (_, stderr, status) = run(&[
        "simulate",
        &path_of("pendulum_nonlinear.vib"),
        "--linear",
        "--t-end",
        "1",
        "--plot",
        &svg_text,
    ]);
    assert_eq!(status, 0, "{stderr}");
    let text = std::fs::read_to_string(&svg).unwrap_or_default();
    assert!(
        text.contains("linearised about θ = 0"),
        "title without 'linearised about'"
    );
    let nonlinear = dir.join("nonlinear.svg");
    let nonlinear_text = nonlinear.display().to_string();
    let (_, _, status) = run(&[
        "simulate",
        &path_of("pendulum_nonlinear.vib"),
        "--t-end",
        "1",
        "--plot",
        &nonlinear_text,
    ]);
    assert_eq!(status, 0);
    assert!(
        !std::fs::read_to_string(&nonlinear)
            .unwrap_or_default()
            .contains("linearised")
    );
}

#[test]
fn the_sweep_plot_draws_omega_n_without_a_literal_underscore() {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-sweep-label", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let svg = dir.join("sweep.svg");
    let svg_text = svg.display().to_string();
    let (_, stderr, status) = run(&[
        "sweep",
        &path_of("wing_pod.vib"),
        "--param",
        "m=10:1000:110",
        "--plot",
        &svg_text,
    ]);
    assert_eq!(status, 0, "{stderr}");
    let text = std::fs::read_to_string(&svg).unwrap_or_default();
    assert!(text.contains("ωn"), "no ωn in the plot");
    assert!(!text.contains("ω_n"), "a literal ω_n in the plot");
}
