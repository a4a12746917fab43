//! What a student meets, second round (issue 26): frequencies in Hz used as
//! rad/s, numbers that cancel, long runs, identify on clean decays, hints
//! that help, plot names, units in the output, and the notes owed.

use crate::common::{run, scratch_file};

/// Writes a model to a scratch file and returns its path as text.
fn model_file(tag: &str, source: &str) -> String {
    scratch_file(tag, "model.vib", source).display().to_string()
}

pub(crate) const DRIVEN_IN_HZ: &str = "param m = 1 kg\nparam k = 400 N/m\nparam F0 = 1 N\nparam f = 3.1831 Hz\n\
    coord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\nforce x = F0*cos(f*t)\n";

#[test]
fn a_parameter_in_hz_multiplying_t_inside_cos_is_warned_about_at_check_time() {
    let file = model_file("hz", DRIVEN_IN_HZ);
    let (text, stderr, status) = run(&["check", &file]);
    assert_eq!(status, 0, "{stderr}");
    assert!(text.starts_with("ok:"), "{text}");
    let warning = "`f` is in Hz (cycles per second) but multiplies t inside cos: \
                   write `2*pi*f*t`, or declare it in rad/s";
    assert!(stderr.contains("warning"), "{stderr}");
    assert!(stderr.contains(warning), "missing '{warning}' in\n{stderr}");
    // Written with the 2π, or in rad/s, there is nothing to warn about.
    for fixed in [
        DRIVEN_IN_HZ.replace("cos(f*t)", "cos(2*pi*f*t)"),
        DRIVEN_IN_HZ.replace("3.1831 Hz", "20 rad/s"),
    ] {
        let file = model_file("hz-fixed", &fixed);
        let (_, stderr, status) = run(&["check", &file]);
        assert_eq!(status, 0, "{stderr}");
        assert!(!stderr.contains("warning"), "{stderr}");
    }
}

#[test]
fn a_whole_number_initial_angle_between_3_and_a_turn_gets_the_degrees_warning() {
    let pendulum = |start: &str| {
        format!(
            "param m = 1 kg\nparam g = 9.81 m/s^2\nparam l = 1 m\ncoord θ rad\n\
             kinetic 1/2*m*l^2*θ'^2\npotential m*g*l*(1 - cos(θ))\ninit θ = {start}\n"
        )
    };
    let file = model_file("deg5", &pendulum("5"));
    let (_, stderr, status) = run(&["check", &file]);
    assert_eq!(status, 0, "{stderr}");
    assert!(stderr.contains("warning"), "{stderr}");
    assert!(stderr.contains("`5 deg`"), "{stderr}");
    // 2.5 rad and 3.5 rad are plausible radians; 2 is below 3.
    for start in ["2", "3.5", "0.5"] {
        let file = model_file("deg-ok", &pendulum(start));
        let (_, stderr, _) = run(&["check", &file]);
        assert!(!stderr.contains("warning"), "{start}: {stderr}");
    }
}

/// Two springs across the motion, anchored at ±a with free length a: their
/// stiffness at x = 0 is 2k(1 − L0/a) = 0 exactly, which rounding turns into
/// about 3e-14 unless the cancellation is seen.
const LATERAL_SPRINGS: &str = "model \"Two lateral springs\"\nparam m = 1 kg\nparam k = 100 N/m\n\
    param a = 0.1 m\nparam L0 = 0.1 m\ncoord x m in [-0.05, 0.05]\nkinetic 1/2*m*x'^2\n\
    potential k*(sqrt(x^2 + a^2) - L0)^2\ninit x = 0.01\n";

#[test]
fn a_stiffness_that_cancels_is_exactly_zero_and_undetermined() {
    let file = model_file("lateral", LATERAL_SPRINGS);
    let (text, stderr, status) = run(&["analyze", &file]);
    assert_eq!(status, 0, "{stderr}");
    assert!(text.contains("  K = [0]\n"), "{text}");
    assert!(text.contains("stability: undetermined"), "{text}");
    assert!(!text.contains("ω_n ="), "{text}");
    let (json, _, _) = run(&["analyze", &file, "--json"]);
    let value: serde_json::Value = serde_json::from_str(&json).unwrap_or_default();
    let equilibrium = &value["equilibria"][0];
    assert_eq!(equilibrium["stiffness_matrix"][0][0].as_f64(), Some(0.0));
    assert_eq!(equilibrium["stability"], "undetermined");
    // No oscillating mode: the default end time is 10 s, said on stderr.
    let (csv, stderr, status) = run(&["simulate", &file, "--every", "1"]);
    assert_eq!(status, 0, "{stderr}");
    assert!(stderr.contains("--t-end 10 s"), "{stderr}");
    assert_eq!(csv.lines().count(), 12, "{csv}");
}

#[test]
fn the_default_t_end_is_at_most_a_thousand_periods_of_the_fastest_mode() {
    // ω = 0.01 rad/s and ω = 100 rad/s, uncoupled: ten periods of the slow
    // one are 6283 s, a thousand of the fast one 62.832 s.
    let model = "param m = 1 kg\nparam k1 = 0.0001 N/m\nparam k2 = 10000 N/m\ncoord x m\ncoord y m\n\
                 kinetic 1/2*m*x'^2 + 1/2*m*y'^2\npotential 1/2*k1*x^2 + 1/2*k2*y^2\n\
                 init x = 0.01, y = 0.01\n";
    let file = model_file("cap", model);
    let (csv, stderr, status) = run(&["simulate", &file, "--every", "1"]);
    assert_eq!(status, 0, "{stderr}");
    assert!(
        stderr.contains("--t-end 62.832 s (1000 periods of the fastest mode"),
        "{stderr}"
    );
    let last = csv.lines().last().unwrap_or_default();
    let t: f64 = last
        .split(',')
        .next()
        .unwrap_or("")
        .parse()
        .unwrap_or(f64::NAN);
    assert!((t - 20.0 * std::f64::consts::PI).abs() < 1e-9, "{last}");
}

/// Starts `vib ARGS` with stdout discarded and returns the stderr lines
/// that arrive before `wanted` has matched them all (or the process ends),
/// then kills it: what a long run says before it integrates.
fn stderr_before_the_run(args: &[&str], wanted: &[&str]) -> Vec<String> {
    use std::io::BufRead;
    let binary = assert_cmd::cargo::cargo_bin("vib");
    let mut child = std::process::Command::new(binary)
        .env("VIB_CACHE_DIR", crate::common::code_cache_dir())
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap_or_else(|error| panic!("vib did not start: {error}"));
    let mut lines = Vec::new();
    if let Some(stderr) = child.stderr.take() {
        for line in std::io::BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            lines.push(line);
            let all = wanted.iter().all(|w| lines.iter().any(|l| l.contains(w)));
            if all {
                break;
            }
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    lines
}

#[test]
fn a_long_run_says_its_end_time_and_its_row_count_before_it_integrates() {
    let bolt = crate::common::example("bolt.vib").display().to_string();
    // Ten periods of 0.04759 s at dt = 1e-7 s: 4.76 million rows.
    let args = ["simulate", &bolt, "--method", "euler", "--dt", "1e-7"];
    let wanted = ["note: using --t-end 0.47585 s", "rows", "--every"];
    let lines = stderr_before_the_run(&args, &wanted);
    let text = lines.join("\n");
    for w in wanted {
        assert!(text.contains(w), "missing '{w}' in\n{text}");
    }
    assert!(text.contains("475"), "the row count: {text}");
    // Not a terminal: no progress bar.
    assert!(!text.contains('█') && !text.contains('\r'), "{text}");
}

#[test]
fn simulate_linear_of_a_model_with_friction_says_friction_is_left_out() {
    let coulomb = crate::common::example("coulomb.vib").display().to_string();
    let (_, stderr, status) = run(&["simulate", &coulomb, "--linear", "--t-end", "1"]);
    assert_eq!(status, 0, "{stderr}");
    assert!(
        stderr.contains("--linear leaves the Coulomb friction out"),
        "{stderr}"
    );
    let (_, stderr, _) = run(&["simulate", &coulomb, "--t-end", "1"]);
    assert!(
        !stderr.contains("leaves the Coulomb friction out"),
        "{stderr}"
    );
}

#[test]
fn simulate_into_a_closed_pipe_ends_quietly_with_status_0() {
    use std::io::Read;
    let bolt = crate::common::example("bolt.vib").display().to_string();
    let binary = assert_cmd::cargo::cargo_bin("vib");
    let mut child = std::process::Command::new(binary)
        .env("VIB_CACHE_DIR", crate::common::code_cache_dir())
        .args(["simulate", &bolt, "--t-end", "5"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap_or_else(|error| panic!("vib did not start: {error}"));
    // Read a little, then close the pipe as `head` does.
    if let Some(mut stdout) = child.stdout.take() {
        let mut start = [0u8; 100];
        let _ = stdout.read_exact(&mut start);
    }
    let mut stderr = String::new();
    if let Some(mut pipe) = child.stderr.take() {
        let _ = pipe.read_to_string(&mut stderr);
    }
    let status = child.wait().map(|s| s.code()).ok().flatten();
    assert_eq!(status, Some(0), "{stderr}");
    assert!(!stderr.contains("error"), "{stderr}");
}

/// `vib identify --json` of a CSV written from `x(t)` at the given times.
fn identify_closed_form(
    tag: &str,
    times: impl Iterator<Item = f64>,
    x: impl Fn(f64) -> f64,
) -> serde_json::Value {
    let mut csv = String::from("t,x\n");
    for t in times {
        csv.push_str(&format!("{t},{}\n", x(t)));
    }
    let file = scratch_file(tag, "decay.csv", &csv).display().to_string();
    let (json, stderr, status) = run(&["identify", &file, "--json"]);
    assert_eq!(status, 0, "{stderr}");
    serde_json::from_str(&json).unwrap_or_default()
}

#[test]
fn identify_recovers_a_heavily_damped_decay_sampled_at_one_millisecond() {
    // Released from rest at x = 1: x = e^(−ζω t)(cos ω_d t + ζ/√(1−ζ²) sin ω_d t).
    let (zeta, omega): (f64, f64) = (0.25, std::f64::consts::TAU * 2.0);
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let x = |t: f64| {
        (-zeta * omega * t).exp()
            * ((omega_d * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (omega_d * t).sin())
    };
    let id = identify_closed_form("zeta25", (0..3000).map(|i| i as f64 * 1e-3), x);
    let value = |key: &str| id[key].as_f64().unwrap_or(f64::NAN);
    assert_eq!(id["verdict"], "viscous", "{id}");
    assert!((value("zeta") - zeta).abs() < 1e-3 * zeta, "{id}");
    assert!((value("omega_d") - omega_d).abs() < 1e-3 * omega_d, "{id}");
    assert!((value("omega_n") - omega).abs() < 1e-3 * omega, "{id}");
    // The first sample is the first crest (placed by the parabola through
    // the first three samples, within 1% of a sample of t = 0).
    let first = id["peaks"][0][0].as_f64().unwrap_or(f64::NAN);
    assert!(first.abs() < 1e-5, "{id}");
    assert_eq!(id["n_peaks"].as_u64(), Some(4), "{id}");
}

#[test]
fn identify_recovers_a_coulomb_decay() {
    // Dry friction, x'' + ω² x = −ω² d sign(x'): each half cycle is a cosine
    // about +d or −d (the side it starts on), the amplitude falling by 2d
    // until it is within d and sticks. ω = 2π rad/s, d = F/k = 0.02.
    let (omega, d, start) = (std::f64::consts::TAU, 0.02_f64, 0.3_f64);
    let x = |t: f64| {
        let half = std::f64::consts::PI / omega;
        let mut from = start;
        let mut t0 = 0.0;
        while t >= t0 + half && from.abs() > d {
            from = -(from - 2.0 * d * from.signum());
            t0 += half;
        }
        if from.abs() <= d {
            return from;
        }
        let centre = d * from.signum();
        centre + (from - centre) * (omega * (t - t0)).cos()
    };
    let id = identify_closed_form("coulomb", (0..8000).map(|i| i as f64 * 1e-3), x);
    assert_eq!(id["verdict"], "coulomb", "{id}");
    let per_stiffness = id["friction_per_stiffness"].as_f64().unwrap_or(f64::NAN);
    assert!((per_stiffness - d).abs() < 1e-3 * d, "{id}");
    let drop = id["drop_per_cycle"].as_f64().unwrap_or(f64::NAN);
    assert!((drop - 4.0 * d).abs() < 1e-3 * 4.0 * d, "{id}");
    let omega_d = id["omega_d"].as_f64().unwrap_or(f64::NAN);
    assert!((omega_d - omega).abs() < 1e-3 * omega, "{id}");
}

#[test]
fn identify_calls_a_growing_signal_growing_with_negative_zeta() {
    let (zeta, omega): (f64, f64) = (0.02, 10.0);
    let omega_d = omega * (1.0 - zeta * zeta).sqrt();
    let x = |t: f64| (zeta * omega * t).exp() * (omega_d * t).sin();
    let id = identify_closed_form("growing", (0..5000).map(|i| i as f64 * 1e-3), x);
    assert_eq!(id["verdict"], "growing", "{id}");
    let found = id["zeta"].as_f64().unwrap_or(f64::NAN);
    assert!((found + zeta).abs() < 2e-3 * zeta, "{found}: {id}");
}

#[test]
fn a_let_of_the_swept_parameter_keeps_the_exact_transitions() {
    let model = "param m = 1 kg\nparam k = 10000 N/m\nparam c = 10 N*s/m\nlet c_cr = 2*sqrt(k*m)\n\
                 let zeta = c/c_cr\ncoord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\n\
                 dissipation 1/2*c*x'^2\n";
    let file = model_file("let-sweep", model);
    let (text, stderr, status) = run(&["sweep", &file, "--param", "c=-100:400:25"]);
    assert_eq!(status, 0, "{stderr}");
    assert!(
        text.contains("stable -> asymptotically_stable at c = 0 N*s/m (exact: c = 0)"),
        "{text}"
    );
    assert!(text.contains("at c = 200 N*s/m (exact: "), "{text}");
    // No bracket is claimed tighter than the labels' resolution, 1e-3 of the
    // step (25 N*s/m): every "within" is at least 0.025.
    for line in text.lines().filter(|l| l.contains("within")) {
        let within = line
            .split("within ")
            .nth(1)
            .and_then(|rest| rest.split(' ').next())
            .and_then(|number| number.parse::<f64>().ok())
            .unwrap_or(f64::NAN);
        assert!(within >= 0.025, "{line}");
    }
}

/// `vib check` of a spring–mass model with `extra` appended (and `params`
/// before it): the stderr (errors and hints) and the status.
fn check_with(tag: &str, params: &str, extra: &str) -> (String, i32) {
    let model = format!(
        "param m = 1 kg\nparam k = 100 N/m\n{params}coord x m\nkinetic 1/2*m*x'^2\n\
         potential 1/2*k*x^2\n{extra}\n"
    );
    let file = model_file(tag, &model);
    let (_, stderr, status) = run(&["check", &file]);
    (stderr, status)
}

#[test]
fn hints_for_a_unit_in_an_expression_and_for_an_undeclared_name() {
    let (stderr, status) = check_with("unit-in-expr", "", "force x = 3 N");
    assert_eq!(status, 1);
    assert!(
        stderr.contains(
            "hint: units are written in `param` and `init` only: declare `param F = 3 N` and use `F`"
        ),
        "{stderr}"
    );
    // c is one edit from k, but k is one letter: no did-you-mean; the
    // declaration, with the dimension from a force on x times a velocity.
    let (stderr, _) = check_with("undeclared-c", "", "force x = -c*x'");
    assert!(!stderr.contains("did you mean"), "{stderr}");
    assert!(stderr.contains("`param c = … N*s/m`"), "{stderr}");
    let (stderr, _) = check_with("undeclared-kk", "", "force x = -kk*x");
    assert!(!stderr.contains("did you mean"), "{stderr}");
    assert!(stderr.contains("`param kk = … N/m`"), "{stderr}");
    // Plausible: one edit from a name of three letters or more, case,
    // accent, Greek spelt out.
    for (params, extra, meant) in [
        (
            "param damping = 2 N*s/m\n",
            "force x = -dampng*x'",
            "damping",
        ),
        ("param Fo = 2 N\n", "force x = fo", "Fo"),
        ("param θ0 = 2 N\n", "force x = theta0", "θ0"),
        ("param café = 2 N\n", "force x = cafe", "café"),
    ] {
        let (stderr, _) = check_with("plausible", params, extra);
        let hint = format!("did you mean '{meant}'?");
        assert!(stderr.contains(&hint), "{extra}: {stderr}");
    }
}

#[test]
fn the_micro_sign_and_the_greek_mu_are_one_letter() {
    let (stderr, status) = check_with("micro", "param µ = 0.3\n", "force x = -μ*k*x");
    assert_eq!(status, 0, "{stderr}");
    let (stderr, status) = check_with("micro-unit", "param d = 5 µm\nparam e = 5 μm\n", "");
    assert_eq!(status, 0, "{stderr}");
}

#[test]
fn hints_for_the_slips_of_other_languages() {
    for (extra, hint) in [
        ("init x = 10°", "`10 deg`"),
        ("init x = 10 degrees", "deg"),
        ("force x = -x_dot", "x'"),
        ("force x = -k*x**2", "'^'"),
        ("// a comment", "'#'"),
        ("force x = -k*x;", "';'"),
        ("kinetic = 1/2*m*x'^2", "no '='"),
        ("coord y [m]", "coord y m"),
        ("force x = sin(time)", "`t`"),
        ("force x = cos(omega*t)", "`param omega = … rad/s`"),
        ("force x = cos(ω*t)", "`param ω = … rad/s`"),
    ] {
        let (stderr, status) = check_with("slips", "", extra);
        assert_eq!(status, 1, "{extra}: {stderr}");
        let hint_line = stderr
            .lines()
            .find(|l| l.contains("hint:"))
            .unwrap_or_default();
        assert!(hint_line.contains(hint), "{extra}: {stderr}");
        assert!(!hint_line.contains("did you mean 'k'"), "{extra}: {stderr}");
    }
}

#[test]
fn every_plot_name_must_end_in_svg() {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-png", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let png = dir.join("plot.png").display().to_string();
    let bolt = crate::common::example("damped_bolt.vib")
        .display()
        .to_string();
    let forced = crate::common::example("forced_oscillator.vib")
        .display()
        .to_string();
    for args in [
        vec!["sweep", &bolt, "--param", "c=0:1:0.5", "--plot", &png],
        vec!["frf", &forced, "--param", "w=10:20:5", "--plot", &png],
        vec!["simulate", &bolt, "--t-end", "0.1", "--plot", &png],
        vec!["simulate", &bolt, "--t-end", "0.1", "--phase-plot", &png],
    ] {
        let (_, stderr, status) = run(&args);
        assert_eq!(status, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(".svg"), "{args:?}: {stderr}");
        assert!(!std::path::Path::new(&png).exists(), "{args:?} wrote {png}");
    }
}

#[test]
fn plots_use_the_declared_units_and_the_friction_force_has_its_unit() {
    let model = "param m = 1 kg\nparam k = 100 N/m\nparam g = 9.81 m/s^2\nparam l = 1 m\n\
                 coord x mm\ncoord θ deg\nkinetic 1/2*m*x'^2 + 1/2*m*l^2*θ'^2\n\
                 potential 1/2*k*x^2 + m*g*l*(1 - cos(θ))\ninit x = 10 mm, θ = 5 deg\n";
    let file = model_file("declared-plot", model);
    let dir = std::env::temp_dir().join(format!("vib-test-{}-declared", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let (time, phase) = (dir.join("time.svg"), dir.join("phase.svg"));
    let args = [
        "simulate",
        &file,
        "--t-end",
        "2",
        "--every",
        "0.01",
        "--plot",
        &time.display().to_string(),
        "--phase-plot",
        &phase.display().to_string(),
    ];
    let (_, stderr, status) = run(&args);
    assert_eq!(status, 0, "{stderr}");
    let time = std::fs::read_to_string(&time).unwrap_or_default();
    assert!(
        time.contains("x [mm]") && time.contains("θ [deg]"),
        "{time}"
    );
    assert!(!time.contains("x [m]") && !time.contains("[rad]"), "{time}");
    // The largest |x| is 10 mm: a tick at 10 on the mm axis (not 0.01).
    assert!(time.contains("\n10\n"), "{time}");
    let phase = std::fs::read_to_string(&phase).unwrap_or_default();
    assert!(
        phase.contains("x&apos; [mm/s]") && phase.contains("θ&apos; [deg/s]"),
        "{phase}"
    );
    // The friction force F = μ m g = 0.981 N on x (m).
    let coulomb = crate::common::example("coulomb.vib").display().to_string();
    let (text, _, _) = run(&["analyze", &coulomb]);
    assert!(
        text.contains("friction force F = 0.981 N at rest"),
        "{text}"
    );
}

/// An inverted pendulum on a cart, held upright by state feedback on the
/// cart (the LQR gains for Q = I, R = 1, from SciPy's
/// `solve_continuous_are`; closed-loop eigenvalues −5.7582, −3.7666,
/// −0.81065 ± 0.49745i).
const CART_PENDULUM_FEEDBACK: &str = "model \"Cart pendulum held upright by feedback\"\n\
    param M = 1 kg\nparam m = 0.1 kg\nparam l = 0.5 m\nparam g = 9.81 m/s^2\n\
    param kx = 1 N/m\nparam kt = 30.309 N\nparam cx = 2.2314 N*s/m\nparam ct = 6.6888 N*s\n\
    coord x m in [-1, 1]\ncoord θ rad in [-0.5, 0.5]\n\
    kinetic 1/2*(M + m)*x'^2 + m*l*cos(θ)*x'*θ' + 1/2*m*l^2*θ'^2\n\
    potential m*g*l*cos(θ)\nforce x = kx*x + kt*θ + cx*x' + ct*θ'\n";

#[test]
fn feedback_that_stabilises_is_not_called_gyroscopic_stabilisation() {
    let file = model_file("cart-feedback", CART_PENDULUM_FEEDBACK);
    let (text, stderr, status) = run(&["analyze", &file]);
    assert_eq!(status, 0, "{stderr}");
    assert!(
        text.contains("-5.7586, -3.7664, -0.81064 + 0.49747i"),
        "{text}"
    );
    assert!(!text.contains("gyroscopic stabilisation"), "{text}");
    assert!(
        text.contains("the velocity-dependent forces (damping, feedback) stabilise it"),
        "{text}"
    );
    // A spinning top is held by its gyroscopic terms alone: that note stays.
    let top = crate::common::example("sleeping_top.vib")
        .display()
        .to_string();
    let (text, _, _) = run(&["analyze", &top]);
    if text.contains("stable") && text.contains("not positive definite") {
        assert!(text.contains("gyroscopic stabilisation"), "{text}");
    }
}

#[test]
fn rows_coarser_than_an_eighth_of_the_shortest_period_warn_of_aliasing() {
    // The bolt's period is 0.047585 s: rows every 0.01 s are 4.8 a period.
    let bolt = crate::common::example("bolt.vib").display().to_string();
    let (_, stderr, status) = run(&["simulate", &bolt, "--every", "0.01"]);
    assert_eq!(status, 0, "{stderr}");
    assert!(
        stderr.contains(
            "warning: --every 0.01 s gives fewer than 8 rows per shortest period (0.047585 s)"
        ),
        "{stderr}"
    );
    let (_, stderr, _) = run(&["simulate", &bolt, "--every", "0.005"]);
    assert!(!stderr.contains("alias"), "{stderr}");
}

#[test]
fn the_damped_period_is_given_in_text_and_json() {
    let bolt = crate::common::example("damped_bolt.vib")
        .display()
        .to_string();
    let model = crate::common::example_model("damped_bolt.vib", &[]);
    let value = |name| crate::common::value(&model, name);
    let (m, k, c) = (value("m"), value("k"), value("c"));
    let omega_n = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let damped = std::f64::consts::TAU / (omega_n * (1.0 - zeta * zeta).sqrt());
    let (text, _, status) = run(&["analyze", &bolt]);
    assert_eq!(status, 0);
    let expected = format!("damped period = {} s", vib::analysis::format_number(damped));
    assert!(text.contains(&expected), "missing '{expected}' in\n{text}");
    let (json, _, _) = run(&["analyze", &bolt, "--json"]);
    let parsed: serde_json::Value = serde_json::from_str(&json).unwrap_or_default();
    let found = parsed["equilibria"][0]["modes"][0]["damped_period"]
        .as_f64()
        .unwrap_or(f64::NAN);
    assert!(
        (found - damped).abs() < 1e-12 * damped,
        "{found} vs {damped}"
    );
}

#[test]
fn exported_names_are_ascii_and_subscripts_become_underscores() {
    let model = "param m = 1 kg\nparam k = 100 N/m\nparam F₀ = 10 N\nparam w = 5 rad/s\ncoord x m\n\
                 kinetic 1/2*m*x'^2\npotential 1/2*k*x^2\nforce x = F₀*cos(w*t)\n";
    let file = model_file("subscript", model);
    for lang in ["python", "c", "rust"] {
        let (code, stderr, status) = run(&["export", &file, "--lang", lang]);
        assert_eq!(status, 0, "{stderr}");
        assert!(code.contains("F_0"), "{lang}: {code}");
        assert!(!code.contains("u2080"), "{lang}: {code}");
        assert!(!code.contains("spec "), "{lang}: {code}");
    }
    let (latex, _, _) = run(&["eom", &file, "--format", "latex"]);
    assert!(latex.contains("F_{0}"), "{latex}");
    assert!(!latex.contains('₀'), "{latex}");
    // A friction model's export cites docs/language.md, not the contract.
    let coulomb = crate::common::example("coulomb.vib").display().to_string();
    let (code, _, _) = run(&["export", &coulomb, "--lang", "python"]);
    assert!(code.contains("docs/language.md"), "{code}");
    assert!(!code.contains("spec 3.4"), "{code}");
}

#[test]
fn an_undetermined_linear_chain_names_its_rigid_body_motion() {
    let chain = crate::common::example("free_chain.vib")
        .display()
        .to_string();
    let (text, stderr, status) = run(&["analyze", &chain]);
    assert_eq!(status, 0, "{stderr}");
    assert!(!text.contains("the nonlinear terms do"), "{text}");
    assert!(
        text.contains("stability: undetermined: mode 1 (x1 = 1, x2 = 1) is a rigid-body motion"),
        "{text}"
    );
    // A nonlinear model with K = 0 still defers to its nonlinear terms.
    let file = model_file("lateral-undetermined", LATERAL_SPRINGS);
    let (text, _, _) = run(&["analyze", &file]);
    assert!(text.contains("the nonlinear terms do"), "{text}");
}

#[test]
fn more_than_twelve_equilibria_print_one_line_each_unless_all() {
    // A pendulum over ±40 rad: 25 equilibria at kπ.
    let model = "param m = 1 kg\nparam g = 9.81 m/s^2\nparam l = 1 m\ncoord θ rad in [-40, 40]\n\
                 kinetic 1/2*m*l^2*θ'^2\npotential m*g*l*(1 - cos(θ))\n";
    let file = model_file("many-equilibria", model);
    let (text, stderr, status) = run(&["analyze", &file]);
    assert_eq!(status, 0, "{stderr}");
    let lines: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("equilibrium "))
        .collect();
    assert_eq!(lines.len(), 25, "{text}");
    assert!(!text.contains("  M = ["), "{text}");
    assert!(
        lines
            .iter()
            .any(|l| l.contains("stable") && l.contains("lowest ω_n = 3.1321 rad/s")),
        "{text}"
    );
    assert!(text.contains("--all"), "{text}");
    let (full, _, _) = run(&["analyze", &file, "--all"]);
    assert_eq!(full.matches("  M = [").count(), 25, "{full}");
}

/// The SVG text of a plot written by `vib ARGS --plot FILE`.
fn plotted(tag: &str, args: &[&str]) -> String {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-{tag}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("plot.svg").display().to_string();
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--plot", &path]);
    let (_, stderr, status) = run(&all);
    assert_eq!(status, 0, "{stderr}");
    std::fs::read_to_string(&path).unwrap_or_default()
}

#[test]
fn sweep_plots_carry_the_model_name_only_drawn_legends_and_the_zero_frequency_point() {
    let rotating = crate::common::example("rotating_frame.vib")
        .display()
        .to_string();
    let svg = plotted("campbell", &["sweep", &rotating, "--param", "W=0:8:1"]);
    assert!(
        svg.contains("Mass in a rotating frame: Campbell diagram"),
        "{svg}"
    );
    // 9 + 9 markers on the ω panel (mode 1 through ω = 0 at W = 5), 8 + 9
    // on the ζ panel, each one circle with its edge, and the legend's
    // forward and backward whirl markers.
    assert_eq!(svg.matches("<circle class=\"marker\"").count(), 35, "{svg}");
    assert_eq!(svg.matches("<circle").count(), 37, "{svg}");
    // The upside-down pendulum has no ω_n and no ζ: no legend entry.
    let pendulum = crate::common::example("pendulum_equilibria.vib")
        .display()
        .to_string();
    let svg = plotted("legend", &["sweep", &pendulum, "--param", "m=1:2:0.5"]);
    assert!(svg.contains("θ = 0, mode 1"), "{svg}");
    assert!(!svg.contains("θ = 3.1416, mode 1"), "{svg}");
}

#[test]
fn the_receptance_bode_axis_has_metres_per_newton() {
    let absorber = crate::common::example("tuned_absorber.vib")
        .display()
        .to_string();
    let svg = plotted(
        "receptance",
        &["frf", &absorber, "--input", "x1", "--omega", "5:40:1"],
    );
    assert!(svg.contains("|X| per unit force [m/N] (log)"), "{svg}");
}

#[test]
fn conditions_use_the_declared_signs_and_say_so_once() {
    // An inverted pendulum whose stiffness is −m*L*g/2: never stable.
    let model = "param m = 1 kg\nparam L = 1 m\nparam g = 9.81 m/s^2\ncoord θ rad in [-1, 1]\n\
                 kinetic 1/6*m*L^2*θ'^2\npotential m*g*L/2*cos(θ)\n";
    let file = model_file("never", model);
    let (text, stderr, status) = run(&["analyze", &file]);
    assert_eq!(status, 0, "{stderr}");
    assert!(text.contains("condition: false"), "{text}");
    assert_eq!(
        text.matches("for the declared signs of the parameters")
            .count(),
        1,
        "{text}"
    );
    // sqrt(a^2) is a for a positive a.
    let model = "param m = 1 kg\nparam k = 100 N/m\nparam a = 0.3 m\nparam L0 = 0.2 m\n\
                 coord x m in [-0.1, 0.1]\nkinetic 1/2*m*x'^2\n\
                 potential k*(sqrt(x^2 + a^2) - L0)^2\n";
    let file = model_file("sqrt", model);
    let (text, _, _) = run(&["analyze", &file]);
    assert!(!text.contains("sqrt(a^2)"), "{text}");
    assert!(text.contains("condition: stable when"), "{text}");
}
