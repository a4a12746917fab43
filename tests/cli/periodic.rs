//! `vib backbone` and `vib frf --nonlinear` end to end (spec §3.9): the JSON
//! keys of §4.1 and §3.9 in order, the last backbone point exactly at
//! `--to` in a written unit, usage errors (exit 2) and the plots. The
//! accuracy against closed forms and independent computations is tested in
//! the library (`analysis::periodic::tests`).

use crate::common::{run_vib, scratch_file, vib_json};

use serde_json::Value;

fn keys(value: &Value) -> Vec<String> {
    value
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default()
}

const FREE_DUFFING: &str = "param m = 1 kg\nparam k = 1 N/m\nparam a = 0.5 N/m^3\n\
    coord x mm\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2 + 1/4*a*x^4\n";

#[test]
fn backbone_json_has_the_keys_of_the_spec_and_ends_at_to() {
    let model = scratch_file("backbone", "duffing.vib", FREE_DUFFING);
    let model = model.to_string_lossy();
    let json = vib_json(&["backbone", &model, "--to", "0.3 m", "--json"]);
    assert_eq!(
        keys(&json),
        ["mode", "equilibrium", "omega_n", "points", "end"]
    );
    assert_eq!(json["end"], "to");
    assert_eq!(json["mode"], 1);
    let points = json["points"].as_array().cloned().unwrap_or_default();
    assert!(points.len() > 3);
    assert_eq!(
        keys(&points[0]),
        ["amplitude", "omega", "period", "ratio", "amplitudes"]
    );
    let last = &points[points.len() - 1];
    // `--to 0.3 m` on a coordinate declared in mm: SI in the JSON, exactly there.
    let amplitude = last["amplitude"].as_f64().unwrap_or(f64::NAN);
    assert!((amplitude - 0.3).abs() < 1e-10, "{amplitude}");
    let ratio = last["ratio"].as_f64().unwrap_or(f64::NAN);
    assert!(ratio > 1.0 && ratio < 1.02, "hardening: {ratio}");
}

#[test]
fn nonlinear_frf_json_has_the_keys_of_the_spec() {
    let json = vib_json(&[
        "frf",
        "examples/duffing_hardening.vib",
        "--param",
        "w=0.4:0.6:0.1",
        "--nonlinear",
        "--json",
    ]);
    assert_eq!(
        keys(&json),
        ["parameter", "branches", "folds", "jumps", "bifurcations"]
    );
    assert_eq!(json["parameter"], "w");
    let point = &json["branches"][0]["points"][0];
    assert_eq!(
        keys(point),
        ["omega", "amplitude", "harmonic", "multipliers", "stability"]
    );
    assert_eq!(point["stability"], "stable");
    assert_eq!(keys(&point["multipliers"][0]), ["re", "im"]);
    assert_eq!(point["harmonic"]["x"].as_array().map(Vec::len), Some(2));
    let last = json["branches"][0]["points"]
        .as_array()
        .and_then(|p| p.last().cloned())
        .unwrap_or(Value::Null);
    // The end is located on the branch by root finding: within a few ulps of `to`.
    let omega = last["omega"].as_f64().unwrap_or(f64::NAN);
    assert!((omega - 0.6).abs() < 1e-12, "{omega}");
}

#[test]
fn usage_errors_exit_2() {
    let model = scratch_file("backbone-usage", "duffing.vib", FREE_DUFFING);
    let model = model.to_string_lossy();
    let (code, _, stderr) = run_vib(&["backbone", &model, "--mode", "2"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("no mode 2"), "{stderr}");
    let (code, _, stderr) = run_vib(&["backbone", &model, "--to", "3 kg"]);
    assert_eq!(code, 2, "{stderr}");
    let (code, _, stderr) = run_vib(&["backbone", &model, "--plot", "x.png"]);
    assert_eq!(code, 2, "{stderr}");
    let (code, _, stderr) = run_vib(&[
        "frf",
        "examples/duffing_hardening.vib",
        "--param",
        "w=0.5:0.4:0.1",
        "--nonlinear",
        "--output",
        "x",
    ]);
    assert_eq!(code, 2, "{stderr}");
}

#[test]
fn nonlinear_frf_plot_is_written() {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-nlplot", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let plot = dir.join("duffing.svg");
    let plot_name = plot.to_string_lossy();
    let (code, _, stderr) = run_vib(&[
        "frf",
        "examples/duffing_hardening.vib",
        "--param",
        "w=0.4:0.6:0.1",
        "--nonlinear",
        "--plot",
        &plot_name,
    ]);
    assert_eq!(code, 0, "{stderr}");
    let svg = std::fs::read_to_string(&plot).unwrap_or_default();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("class=\"legend\"") && svg.contains("linear response"));
}

#[test]
fn nonlinear_frf_plot_marks_bifurcations_and_shades_the_quasi_periodic_band() {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-nlbif", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let plot = |file: &str, range: &str, name: &str| {
        let path = dir.join(name);
        let (code, _, stderr) = run_vib(&[
            "frf",
            file,
            "--param",
            range,
            "--nonlinear",
            "--plot",
            &path.to_string_lossy(),
        ]);
        assert_eq!(code, 0, "{stderr}");
        std::fs::read_to_string(&path).unwrap_or_default()
    };
    // Two Neimark–Sacker points on each of the two panels, one in the
    // legend; the band between them once per panel.
    let absorber = plot(
        "examples/nonlinear_absorber.vib",
        "w=1.12:1.3:0.03",
        "absorber.svg",
    );
    assert_eq!(absorber.matches("class=\"neimark-sacker\"").count(), 5);
    assert_eq!(absorber.matches("class=\"quasi-periodic\"").count(), 2);
    assert!(absorber.contains("Neimark–Sacker") && absorber.contains("quasi-periodic motion"));
    let escape = plot(
        "examples/escape_oscillator.vib",
        "w=1.1:0.7:-0.02",
        "escape.svg",
    );
    assert_eq!(escape.matches("class=\"period-doubling\"").count(), 2);
    assert!(escape.contains("period doubling") && !escape.contains("quasi-periodic"));
}

/// `bifurcations` of a `--json` run as (kind, omega).
fn bifurcations(json: &Value) -> Vec<(String, f64)> {
    json["bifurcations"]
        .as_array()
        .cloned()
        .unwrap_or_default()
        .iter()
        .map(|b| {
            (
                b["kind"].as_str().unwrap_or("").to_string(),
                b["omega"].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect()
}

#[test]
fn nonlinear_absorber_has_two_neimark_sacker_points_and_a_quasi_periodic_band() {
    // Independent reference: SciPy shooting (benches/scipy/bifurcations.py,
    // DOP853 at rtol 1e-12, brentq on |μ| − 1 of the complex pair): the pair
    // leaves the unit circle at w = 1.1432438833 and comes back at
    // 1.2729829685 (vib's values within 3e-14 relative).
    let args = [
        "frf",
        "examples/nonlinear_absorber.vib",
        "--param",
        "w=1.1:1.3:0.05",
        "--nonlinear",
    ];
    let json = vib_json(&[&args[..], &["--json"]].concat());
    let found = bifurcations(&json);
    assert_eq!(found.len(), 2, "{found:?}");
    for ((kind, omega), reference) in found.iter().zip([1.1432438833, 1.2729829685]) {
        assert_eq!(kind, "neimark_sacker");
        assert!((omega - reference).abs() < 1e-8 * reference, "{omega}");
    }
    // Between the two the orbit is unstable through a complex pair outside the circle.
    let points = json["branches"][0]["points"]
        .as_array()
        .cloned()
        .unwrap_or_default();
    for p in &points {
        let omega = p["omega"].as_f64().unwrap_or(f64::NAN);
        if omega > 1.15 && omega < 1.265 {
            assert_eq!(p["stability"], "unstable", "w = {omega}");
            let outside = p["multipliers"].as_array().cloned().unwrap_or_default();
            assert!(outside.iter().any(|m| {
                let (re, im) = (
                    m["re"].as_f64().unwrap_or(0.0),
                    m["im"].as_f64().unwrap_or(0.0),
                );
                im.abs() > 1e-6 && re.hypot(im) > 1.0
            }));
        }
    }
    let (code, stdout, stderr) = run_vib(&args);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains(
            "no stable periodic response between w = 1.14324388 rad/s and 1.27298297 rad/s: \
             quasi-periodic motion"
        ),
        "{stdout}"
    );
    assert_eq!(stdout.matches("Neimark–Sacker").count(), 2, "{stdout}");
}

#[test]
fn escape_oscillator_period_doubles() {
    // Independent reference: SciPy shooting as above, brentq on det(Φ + I):
    // a real multiplier through −1 at w = 0.7620284616 (the other 0.43844).
    let args = [
        "frf",
        "examples/escape_oscillator.vib",
        "--param",
        "w=1.1:0.7:-0.05",
        "--nonlinear",
    ];
    let json = vib_json(&[&args[..], &["--json"]].concat());
    let found = bifurcations(&json);
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].0, "period_doubling");
    assert!(
        (found[0].1 - 0.7620284616).abs() < 1e-8 * 0.762,
        "{found:?}"
    );
    let (code, stdout, stderr) = run_vib(&args);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("period doubling (a multiplier through −1) at w = 0.762028462 rad/s"),
        "{stdout}"
    );
    assert!(!stdout.contains("quasi-periodic"), "{stdout}");
}
