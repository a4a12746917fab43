//! `vib simulate` through the binary: the CSV layout and row times, the
//! closed forms of the course against rk45, Euler against its recursion,
//! RK4's order, the nonlinear pendulum of Example 1.10.4, Coulomb friction,
//! Verlet's energy, and the file options (`--output`, `--plot`, atomicity).
//!
//! Every run goes twice, with machine code (the default) and with
//! `VIB_BACKEND=interpreter`: the two must agree (same status, CSV values
//! within 1e-12 relative), so each test here holds for both.

use crate::common::{example, vib};

use std::f64::consts::PI;
use std::path::PathBuf;
use std::process::Output;

fn run_with(backend: &str, file: &str, args: &[&str]) -> Output {
    vib()
        .env("VIB_BACKEND", backend)
        .arg("simulate")
        .arg(example(file))
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"))
}

/// Two CSV texts with the same cells, numbers within 1e-12 relative.
fn same_csv(native: &str, interpreted: &str) -> bool {
    let cells = |text: &str| -> Vec<String> {
        text.lines()
            .flat_map(|line| line.split(',').map(str::to_string).collect::<Vec<_>>())
            .collect()
    };
    let (a, b) = (cells(native), cells(interpreted));
    a.len() == b.len()
        && a.iter().zip(&b).all(|(p, q)| {
            p == q
                || match (p.parse::<f64>(), q.parse::<f64>()) {
                    (Ok(x), Ok(y)) => (x - y).abs() <= 1e-12 * x.abs().max(y.abs()),
                    _ => false,
                }
        })
}

fn run(file: &str, args: &[&str]) -> Output {
    let native = run_with("native", file, args);
    let interpreted = run_with("interpreter", file, args);
    assert_eq!(
        native.status.code(),
        interpreted.status.code(),
        "{file} {args:?}: the backends disagree on success"
    );
    let (a, b) = (
        String::from_utf8_lossy(&native.stdout),
        String::from_utf8_lossy(&interpreted.stdout),
    );
    assert!(
        same_csv(&a, &b),
        "{file} {args:?}: machine code and interpreter print different CSVs"
    );
    native
}

/// A successful run's CSV on stdout.
fn csv(file: &str, args: &[&str]) -> String {
    let output = run(file, args);
    assert!(
        output.status.success(),
        "vib simulate {file} {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).unwrap_or_else(|e| panic!("CSV is not UTF-8: {e}"))
}

struct Table {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Table {
    fn parse(text: &str) -> Table {
        let mut lines = text.lines();
        let header = lines
            .next()
            .unwrap_or_else(|| panic!("empty CSV"))
            .split(',')
            .map(str::to_string)
            .collect::<Vec<_>>();
        let rows = lines
            .map(|line| {
                let row: Vec<f64> = line
                    .split(',')
                    .map(|cell| {
                        cell.parse()
                            .unwrap_or_else(|e| panic!("bad number {cell:?} in {line:?}: {e}"))
                    })
                    .collect();
                assert_eq!(row.len(), header.len(), "row {line:?}");
                row
            })
            .collect();
        Table { header, rows }
    }

    fn simulate(file: &str, args: &[&str]) -> Table {
        Table::parse(&csv(file, args))
    }

    fn column(&self, name: &str) -> Vec<f64> {
        let index = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[index]).collect()
    }
}

/// x(t) of m x'' + c x' + k x = 0 from x0, v0, in the course's closed forms.
fn closed_form(m: f64, c: f64, k: f64, x0: f64, v0: f64, t: f64) -> f64 {
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    if zeta == 0.0 {
        x0 * (wn * t).cos() + v0 / wn * (wn * t).sin()
    } else if zeta < 1.0 {
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        (-zeta * wn * t).exp() * (x0 * (wd * t).cos() + (v0 + zeta * wn * x0) / wd * (wd * t).sin())
    } else if zeta == 1.0 {
        (x0 + (v0 + wn * x0) * t) * (-wn * t).exp()
    } else {
        let root = (zeta * zeta - 1.0).sqrt();
        let a1 = (-v0 + (-zeta + root) * wn * x0) / (2.0 * wn * root);
        let a2 = (v0 + (zeta + root) * wn * x0) / (2.0 * wn * root);
        (-zeta * wn * t).exp() * (a1 * (-wn * root * t).exp() + a2 * (wn * root * t).exp())
    }
}

#[test]
fn csv_header_is_t_coordinates_velocities_energies() {
    let table = Table::simulate("bolt.vib", &["--t-end", "0.01"]);
    assert_eq!(
        table.header,
        ["t", "x", "x'", "kinetic", "potential", "energy"]
    );
    let table = Table::simulate("double_pendulum.vib", &["--t-end", "0.01"]);
    assert_eq!(
        table.header,
        [
            "t",
            "θ1",
            "θ2",
            "θ1'",
            "θ2'",
            "kinetic",
            "potential",
            "energy"
        ]
    );
    // energy = kinetic + potential, and the first row is the init state.
    let table = Table::simulate("damped_bolt.vib", &["--t-end", "0.05"]);
    assert_eq!(table.rows[0][..3], [0.0, 0.01, 0.0]);
    for row in &table.rows {
        assert!((row[5] - (row[3] + row[4])).abs() <= 1e-15 * row[5].abs());
    }
}

#[test]
fn rows_at_exact_multiples_of_every_and_the_last_at_t_end() {
    for method in [
        &["--method", "rk45"][..],
        &["--method", "rk4", "--dt", "0.001"],
    ] {
        let mut args = vec!["--every", "0.01", "--t-end", "0.055"];
        args.extend_from_slice(method);
        let times = Table::simulate("bolt.vib", &args).column("t");
        let mut expected: Vec<f64> = (0..=5).map(|k| k as f64 * 0.01).collect();
        expected.push(0.055);
        assert_eq!(times, expected, "{method:?}");
    }
    // Fixed step without --every: a row per step, the last step shortened.
    let times = Table::simulate(
        "bolt.vib",
        &["--method", "rk4", "--dt", "0.02", "--t-end", "0.05"],
    )
    .column("t");
    assert_eq!(times, [0.0, 0.02, 0.04, 0.05]);
}

/// The worst |x_rk45 − x_exact| over the default run (ten periods) and the
/// amplitude max |x_exact|, for m x'' + c x' + k x = 0 from (x0, v0).
fn rk45_error(file: &str, mck: (f64, f64, f64), start: (f64, f64), args: &[&str]) -> (f64, f64) {
    let (m, c, k) = mck;
    let table = Table::simulate(file, args);
    let (times, xs) = (table.column("t"), table.column("x"));
    let period = 2.0 * PI / (k / m).sqrt();
    let t_end = *times.last().unwrap_or(&0.0);
    assert!(
        (t_end - 10.0 * period).abs() <= 1e-9 * t_end,
        "{file}: default --t-end {t_end}, ten periods are {}",
        10.0 * period
    );
    let exact: Vec<f64> = times
        .iter()
        .map(|&t| closed_form(m, c, k, start.0, start.1, t))
        .collect();
    let amplitude = exact.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let error = xs
        .iter()
        .zip(&exact)
        .fold(0.0_f64, |a, (x, e)| a.max((x - e).abs()));
    (error, amplitude)
}

/// (file, (m, c, k), (x0, v0)) of a course oscillator.
type Oscillator = (&'static str, (f64, f64, f64), (f64, f64));

/// The damped and undamped oscillators of the course, from its numbers.
fn course_oscillators() -> Vec<Oscillator> {
    let leg_k = (2.0 * PI * 20.0_f64).powi(2);
    vec![
        ("bolt.vib", (0.0492, 0.0, 857.8), (0.01, 0.0)),
        ("damped_bolt.vib", (0.0492, 0.11, 857.8), (0.01, 0.0)),
        (
            "leg.vib",
            (1.0, 2.0 * 0.224 * leg_k.sqrt(), leg_k),
            (0.0, 0.6),
        ),
        (
            "critically_damped.vib",
            (100.0, 300.0, 225.0),
            (0.4e-3, 1e-3),
        ),
        ("overdamped.vib", (100.0, 600.0, 225.0), (0.4e-3, 1e-3)),
        ("ode_1_9.vib", (3.0, 1.0, 2.0), (0.0, 0.25)),
    ]
}

#[test]
fn rk45_matches_the_closed_forms_of_the_course() {
    // Default rtol 1e-8, atol 1e-10: a global error over ten periods within
    // 20 local tolerances. (1e-7 of the amplitude is not attainable here: the
    // bolt accumulates 1.1e-7 over 730 steps, and atol alone is 1.7e-7 of
    // the critically damped 0.6 mm.)
    for (file, mck, start) in course_oscillators() {
        let (error, amplitude) = rk45_error(file, mck, start, &[]);
        let bound = 20.0 * (1e-8 * amplitude + 1e-10);
        assert!(
            error <= bound,
            "{file}: max error {error:e} > {bound:e} (amplitude {amplitude:e})"
        );
    }
}

#[test]
fn rk45_with_tight_tolerances_is_within_1e_8_of_the_amplitude() {
    for (file, mck, start) in course_oscillators() {
        let (error, amplitude) =
            rk45_error(file, mck, start, &["--rtol", "1e-10", "--atol", "1e-14"]);
        assert!(
            error <= 1e-8 * amplitude,
            "{file}: max error {error:e} > 1e-8 × amplitude {amplitude:e}"
        );
    }
}

#[test]
fn euler_is_the_recursion_i_plus_dt_a_of_the_course() {
    // 3x'' + x' + 2x = 0, x(0) = 0, x'(0) = 0.25 (course 1.9), Δt = 0.5.
    let table = Table::simulate(
        "ode_1_9.vib",
        &["--method", "euler", "--dt", "0.5", "--t-end", "20"],
    );
    let (times, xs, vs) = (table.column("t"), table.column("x"), table.column("x'"));
    assert_eq!(times.len(), 41);
    let (m, c, k, dt) = (3.0, 1.0, 2.0, 0.5);
    let (mut x, mut v) = (0.0_f64, 0.25_f64);
    for (step, ((t, xi), vi)) in times.iter().zip(&xs).zip(&vs).enumerate() {
        assert_eq!(*t, step as f64 * dt);
        assert!(
            (xi - x).abs() <= 1e-12 && (vi - v).abs() <= 1e-12,
            "step {step}: ({xi}, {vi}) != ({x}, {v})"
        );
        // x_{i+1} = (I + Δt A) x_i with A = [[0, 1], [−k/m, −c/m]].
        (x, v) = (x + dt * v, v + dt * (-k / m * x - c / m * v));
    }
}

#[test]
fn rk4_error_falls_like_dt_to_the_fourth() {
    let exact = closed_form(3.0, 1.0, 2.0, 0.0, 0.25, 10.0);
    let error = |dt: &str| {
        let table = Table::simulate(
            "ode_1_9.vib",
            &["--method", "rk4", "--dt", dt, "--t-end", "10"],
        );
        let last = table.rows.last().unwrap_or_else(|| panic!("no rows"));
        assert_eq!(last[0], 10.0);
        (last[1] - exact).abs()
    };
    let errors = [error("0.2"), error("0.1"), error("0.05")];
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!(
            (12.0..=20.0).contains(&ratio),
            "halving Δt divided the error by {ratio} (errors {errors:?}), expected ~16"
        );
    }
}

#[test]
fn nonlinear_pendulum_goes_over_the_top_example_1_10_4() {
    let table = Table::simulate("pendulum_nonlinear.vib", &["--t-end", "50"]);
    let top = table.column("θ").into_iter().fold(f64::MIN, f64::max);
    assert!(
        top > PI,
        "max θ = {top}: the pendulum should go over the top"
    );
    // Energy is conserved by the nonlinear run (g/l = 0.01, m l² = 1).
    let energy = table.column("energy");
    let e0 = 0.5 * 0.3 * 0.3 + 0.01 * (1.0 - 0.3_f64.cos());
    for e in energy {
        assert!((e - e0).abs() <= 1e-6 * e0, "energy {e} vs {e0}");
    }
}

#[test]
fn linear_pendulum_oscillates_with_the_linear_amplitude() {
    // ω_n = 0.1, peak at ω_n t + φ = π/2, t ≈ 14.7 s; rows every 1 ms.
    let table = Table::simulate(
        "pendulum_nonlinear.vib",
        &["--linear", "--every", "0.001", "--t-end", "40"],
    );
    let (theta0, rate0, wn) = (0.3_f64, 0.3_f64, 0.1_f64);
    let amplitude = (theta0 * theta0 + (rate0 / wn).powi(2)).sqrt();
    let top = table
        .column("θ")
        .into_iter()
        .fold(0.0_f64, |a, x| a.max(x.abs()));
    assert!(
        (top - amplitude).abs() <= 1e-6 * amplitude,
        "max |θ| = {top}, expected √(θ0² + (θ0'/ω_n)²) = {amplitude}"
    );
}

#[test]
fn linear_about_a_point_that_is_no_equilibrium_is_an_error() {
    let output = run("pendulum.vib", &["--linear", "--at", "θ=1"]);
    assert!(!output.status.success());
    assert!(output.stdout.is_empty(), "no CSV on error");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("not an equilibrium") && stderr.contains("θ = 1"),
        "unclear message: {stderr}"
    );
    // About an equilibrium it runs.
    let at_top = run(
        "pendulum.vib",
        &["--linear", "--at", "θ=3.141592653589793", "--t-end", "0.1"],
    );
    assert!(at_top.status.success());
}

#[test]
fn coulomb_friction_decays_linearly_and_sticks() {
    // δ = μ m g / k; each half cycle the extreme drops by 2δ (course 1.10).
    let (m, k, mu, g, x0) = (1.0, 100.0, 0.1, 9.81, 0.05);
    let delta = mu * m * g / k;
    let table = Table::simulate("coulomb.vib", &["--every", "0.0001", "--t-end", "3"]);
    let (times, xs, vs) = (table.column("t"), table.column("x"), table.column("x'"));
    // Extremes: local extrema of the sampled x while moving.
    let mut extremes = vec![xs[0]];
    for i in 1..xs.len() - 1 {
        let moving = vs[i] != 0.0 || vs[i - 1] != 0.0;
        if moving && (xs[i] - xs[i - 1]) * (xs[i + 1] - xs[i]) < 0.0 {
            extremes.push(xs[i]);
        }
    }
    // x_{n+1} = −(x_n − 2δ sign x_n) while |x_n| > δ; then it sticks.
    let mut expected = vec![x0];
    while expected.last().is_some_and(|x: &f64| x.abs() > delta) {
        let x = *expected.last().unwrap_or(&0.0);
        expected.push(-(x - 2.0 * delta * x.signum()));
    }
    assert_eq!(expected.len(), 4, "three half cycles: {expected:?}");
    let rest = *expected.last().unwrap_or(&0.0);
    assert!((rest - (6.0 * delta - x0)).abs() < 1e-15);
    assert_eq!(
        extremes.len(),
        expected.len() - 1,
        "extremes {extremes:?} (the last is the rest position)"
    );
    for (x, e) in extremes.iter().zip(&expected) {
        assert!((x - e).abs() <= 1e-7, "extreme {x}, expected {e}");
    }
    for pair in extremes.windows(2) {
        assert!((pair[0].abs() - pair[1].abs() - 2.0 * delta).abs() <= 1e-7);
    }
    // It stops after three half periods π/ω_n and stays.
    let stop = 3.0 * PI / (k / m).sqrt();
    for ((t, x), v) in times.iter().zip(&xs).zip(&vs) {
        if *t > stop + 1e-3 {
            assert!(
                (x - rest).abs() <= 1e-8 && *v == 0.0,
                "t = {t}: x = {x}, x' = {v}; expected to rest at {rest}"
            );
        }
    }
}

#[test]
fn verlet_keeps_the_energy_bounded_over_a_thousand_periods() {
    let period = 2.0 * PI / (857.8_f64 / 0.0492).sqrt();
    let dt = format!("{}", period / 100.0);
    let every = format!("{}", period / 100.0 * 10.0);
    let t_end = format!("{}", period * 1000.0);
    let table = Table::simulate(
        "bolt.vib",
        &[
            "--method", "verlet", "--dt", &dt, "--every", &every, "--t-end", &t_end,
        ],
    );
    assert!(table.rows.len() >= 10_000);
    let energy = table.column("energy");
    let e0 = energy[0];
    assert!((e0 - 0.5 * 857.8 * 0.01 * 0.01).abs() <= 1e-15);
    let worst = energy
        .iter()
        .fold(0.0_f64, |a, e| a.max((e - e0).abs() / e0));
    assert!(worst < 1e-3, "relative energy error {worst}");
    // Not trivially: Euler at the same step drifts far.
    let euler = Table::simulate(
        "bolt.vib",
        &[
            "--method",
            "euler",
            "--dt",
            &dt,
            "--t-end",
            &format!("{}", period * 10.0),
        ],
    );
    let drift = euler.column("energy").last().copied().unwrap_or(e0) / e0 - 1.0;
    assert!(drift > 1e-2, "Euler's energy grows: {drift}");
}

fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vib-simulate-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("temp dir: {e}"));
    dir
}

#[test]
fn output_file_gets_the_csv_and_stdout_stays_empty() {
    let dir = scratch_dir("output");
    let path = dir.join("bolt.csv");
    let path_text = path.to_string_lossy().into_owned();
    let args = ["--every", "0.01", "--t-end", "0.1"];
    let mut with_output = args.to_vec();
    with_output.extend(["--output", &path_text]);
    let output = run("bolt.vib", &with_output);
    assert!(output.status.success());
    assert!(output.stdout.is_empty(), "stdout: {:?}", output.stdout);
    let written = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("no file: {e}"));
    assert_eq!(written, csv("bolt.vib", &args));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_error_writes_no_output_file() {
    let dir = scratch_dir("atomic");
    let path = dir.join("never.csv");
    let plot = dir.join("never.svg");
    let output = run(
        "bolt.vib",
        &[
            "--every",
            "0.3",
            "--dt",
            "0.2",
            "--method",
            "rk4",
            "--output",
            &path.to_string_lossy(),
            "--plot",
            &plot.to_string_lossy(),
        ],
    );
    assert!(!output.status.success());
    assert!(output.stdout.is_empty());
    assert!(!String::from_utf8_lossy(&output.stderr).is_empty());
    assert!(!path.exists(), "a failed run wrote {}", path.display());
    assert!(!plot.exists(), "a failed run wrote {}", plot.display());
    let entries = std::fs::read_dir(&dir).map(|d| d.count()).unwrap_or(0);
    assert_eq!(entries, 0, "no temporary files left behind");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plot_writes_an_svg_naming_the_coordinate() {
    let dir = scratch_dir("plot");
    let path = dir.join("pendulum.svg");
    let output = run(
        "pendulum.vib",
        &["--t-end", "2", "--plot", &path.to_string_lossy()],
    );
    assert!(output.status.success());
    // The CSV still goes to stdout.
    assert!(String::from_utf8_lossy(&output.stdout).starts_with("t,θ,θ',"));
    let svg = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("no SVG: {e}"));
    assert!(svg.contains("<svg"), "not an SVG");
    assert!(svg.trim_end().ends_with("</svg>"), "truncated SVG");
    assert!(svg.contains('θ'), "the coordinate name is missing");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_failure_after_rows_were_streamed_leaves_no_file() {
    // x'' = x^3 from x = 1 reaches infinity at t ≈ 1.854: rk45 writes rows
    // into the temporary until its step underflows.
    let dir = scratch_dir("blowup");
    let model = dir.join("blowup.vib");
    let source = "param m = 1 kg\nparam k = 1 N/m^3\ncoord x m\n\
                  kinetic 1/2*m*x'^2\npotential -1/4*k*x^4\ninit x = 1 m\n";
    std::fs::write(&model, source).unwrap_or_else(|e| panic!("cannot write the model: {e}"));
    let path = dir.join("never.csv");
    let plot = dir.join("never.svg");
    let output = vib()
        .arg("simulate")
        .arg(&model)
        .args(["--t-end", "10", "--every", "0.001", "--output"])
        .arg(&path)
        .arg("--plot")
        .arg(&plot)
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"));
    assert!(!output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("t = 1.85"),
        "the failure is located: {stderr}"
    );
    assert!(!path.exists() && !plot.exists());
    let entries: Vec<_> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(|e| e.ok()).map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert_eq!(
        entries,
        vec![std::ffi::OsString::from("blowup.vib")],
        "no temporary left"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn times_print_as_exact_multiples_of_every() {
    // 3 * 0.1 is 0.30000000000000004 in floating point; the CSV says 0.3.
    let text = csv("bolt.vib", &["--every", "0.1", "--t-end", "1.25"]);
    let times: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|line| line.split(',').next().unwrap_or(""))
        .collect();
    assert_eq!(
        times,
        [
            "0", "0.1", "0.2", "0.3", "0.4", "0.5", "0.6", "0.7", "0.8", "0.9", "1", "1.1", "1.2",
            "1.25"
        ]
    );
    for method in ["rk4", "euler", "verlet"] {
        let text = csv(
            "bolt.vib",
            &[
                "--method", method, "--dt", "0.001", "--every", "0.1", "--t-end", "0.35",
            ],
        );
        let times: Vec<&str> = text
            .lines()
            .skip(1)
            .map(|line| line.split(',').next().unwrap_or(""))
            .collect();
        assert_eq!(times, ["0", "0.1", "0.2", "0.3", "0.35"], "{method}");
    }
}

#[test]
fn stderr_reports_each_contact_and_the_signs_that_are_no_contacts() {
    let output = run("friction_joint.vib", &["--t-end", "5"]);
    assert!(output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains(
            "contact sign(x1' - x2'): 5 slip phases, 4 stick phases; stuck from t = 1.7616 s to the end"
        ),
        "{stderr}"
    );
    let output = run("belt.vib", &["--t-end", "10"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("contact sign(x' - v0): ") && stderr.contains("slipping at the end"),
        "{stderr}"
    );
    let model = crate::common::scratch_file(
        "plain-sign",
        "plain.vib",
        "coord x\nkinetic 1/2*x'^2\npotential 1/2*x^2\nforce x = -0.1*sign(x)\ninit x = 1\n",
    );
    let output = vib()
        .arg("simulate")
        .arg(&model)
        .args(["--t-end", "1"])
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"));
    assert!(output.status.success());
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("note: sign(x) is not a linear combination of velocities")
            && !stderr.contains("contact sign"),
        "{stderr}"
    );
    // The fixed-step methods refuse contacts, with the reason.
    let output = run(
        "friction_joint.vib",
        &["--t-end", "1", "--method", "rk4", "--dt", "0.001"],
    );
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("needs --method rk45"));
}
