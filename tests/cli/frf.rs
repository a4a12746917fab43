//! `vib frf` end to end: the JSON of spec §4.1 (keys in order), units on
//! `--param`, `--output`, usage errors (exit 2, with a did-you-mean), exit 1
//! when no equilibrium is stable, and the Bode SVG (well-formed, both
//! panels). The report snapshots are in `tests/output/frf.rs`.

use crate::common::{run_vib, scratch_file, vib_json};

use serde_json::Value;

fn keys(value: &Value) -> Vec<String> {
    value
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default()
}

#[test]
fn json_has_the_keys_of_the_spec_in_order() {
    let json = vib_json(&[
        "frf",
        "examples/forced_oscillator.vib",
        "--param",
        "w=1:40:0.5",
        "--json",
    ]);
    assert_eq!(
        keys(&json),
        [
            "equilibrium",
            "input",
            "parameter",
            "rows",
            "peaks",
            "antiresonances"
        ]
    );
    assert_eq!(json["parameter"], "w");
    assert_eq!(json["input"], Value::Null);
    assert_eq!(keys(&json["rows"][0]), ["omega", "amplitude", "phase_lag"]);
    assert_eq!(json["rows"].as_array().map(Vec::len), Some(79));
    assert_eq!(
        keys(&json["peaks"][0]),
        ["output", "omega", "amplitude", "bandwidth", "zeta"]
    );
    // m = 2, k = 800, c = 8: ζ = 0.1, peak at 20√(1 − 2ζ²).
    let omega = json["peaks"][0]["omega"].as_f64().unwrap_or(f64::NAN);
    assert!(
        (omega - 20.0 * (1.0f64 - 0.02).sqrt()).abs() < 1e-5,
        "{omega}"
    );
    let zeta = json["peaks"][0]["zeta"].as_f64().unwrap_or(f64::NAN);
    assert!((zeta - 0.1).abs() < 0.01, "{zeta}");
}

#[test]
fn param_values_without_a_unit_are_in_the_declared_unit() {
    let source = "param m = 1 kg\nparam k = 400 N/m\nparam c = 4 N*s/m\nparam F = 1 N\n\
                  param f = 2 Hz\ncoord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\n\
                  dissipation 1/2*c*x'^2\nforce x = F*cos(2*pi*f*t)\n";
    let path = scratch_file("frf-units", "hz.vib", source);
    let path = path.to_string_lossy().into_owned();
    let json = vib_json(&["frf", &path, "--param", "f=1:5:1", "--json"]);
    // Hz is 1/s: the SI value equals the number; Ω = 2π f drives it.
    let row = &json["rows"][2];
    assert_eq!(row["omega"].as_f64(), Some(3.0));
    let w = 2.0 * std::f64::consts::PI * 3.0;
    let expected = 1.0 / ((400.0 - w * w).powi(2) + (4.0 * w).powi(2)).sqrt();
    let found = row["amplitude"]["x"].as_f64().unwrap_or(f64::NAN);
    assert!((found - expected).abs() < 1e-12 * expected);
    let (status, _, stderr) = run_vib(&["frf", &path, "--param", "f=1 kg:5 kg:1 kg"]);
    assert_eq!(status, 2, "{stderr}");
}

#[test]
fn output_keeps_one_coordinate() {
    let json = vib_json(&[
        "frf",
        "examples/shear_building.vib",
        "--input",
        "x1",
        "--omega",
        "1:80:1",
        "--output",
        "x3",
        "--json",
    ]);
    assert_eq!(json["input"], "x1");
    assert_eq!(keys(&json["rows"][0]["amplitude"]), ["x3"]);
    let peaks = json["peaks"].as_array().map(Vec::len);
    assert_eq!(peaks, Some(3), "three storeys, three resonances");
}

#[test]
fn usage_errors_exit_2_with_a_suggestion() {
    let cases: [(&[&str], &str); 7] = [
        (
            &[
                "frf",
                "examples/forced_oscillator.vib",
                "--param",
                "ww=1:2:1",
            ],
            "did you mean 'w'?",
        ),
        (
            &[
                "frf",
                "examples/forced_oscillator.vib",
                "--param",
                "k=1:2:1",
            ],
            "not a frequency of the forcing",
        ),
        (
            &["frf", "examples/two_mass_chain.vib", "--param", "k1=1:2:1"],
            "no harmonic forcing",
        ),
        (
            &[
                "frf",
                "examples/two_mass_chain.vib",
                "--input",
                "x3",
                "--omega",
                "1:2:1",
            ],
            "did you mean",
        ),
        (
            &[
                "frf",
                "examples/two_mass_chain.vib",
                "--input",
                "x1",
                "--omega",
                "1:2:1",
                "--output",
                "y",
            ],
            "not a coordinate",
        ),
        (
            &["frf", "examples/two_mass_chain.vib", "--input", "x1"],
            "--omega",
        ),
        (
            &[
                "frf",
                "examples/forced_oscillator.vib",
                "--param",
                "w=1:2:1",
                "--plot",
                "bode.png",
            ],
            ".svg",
        ),
    ];
    for (args, message) in cases {
        let (status, stdout, stderr) = run_vib(args);
        assert_eq!(status, 2, "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(stdout.is_empty());
    }
}

#[test]
fn no_stable_equilibrium_exits_1() {
    let (status, _, stderr) = run_vib(&[
        "frf",
        "examples/divergent.vib",
        "--input",
        "x",
        "--omega",
        "1:10:1",
    ]);
    assert_eq!(status, 1, "{stderr}");
    assert!(stderr.contains("no equilibrium is stable"), "{stderr}");
}

/// A minimal well-formedness check: every tag closed in order.
fn balanced_tags(svg: &str) -> bool {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = svg;
    while let Some(open) = rest.find('<') {
        let Some(close) = rest[open..].find('>') else {
            return false;
        };
        let tag = &rest[open + 1..open + close];
        rest = &rest[open + close + 1..];
        if tag.starts_with('?') || tag.starts_with('!') || tag.ends_with('/') {
            continue;
        }
        let name: String = tag
            .trim_start_matches('/')
            .split_whitespace()
            .next()
            .unwrap_or("")
            .to_string();
        if tag.starts_with('/') {
            if stack.pop().as_deref() != Some(name.as_str()) {
                return false;
            }
        } else {
            stack.push(name);
        }
    }
    stack.is_empty()
}

#[test]
fn the_bode_plot_has_both_panels() {
    let dir = scratch_file("frf-plot", "placeholder", "");
    let path = dir.with_file_name("bode.svg");
    let target = path.to_string_lossy().into_owned();
    let (status, _, stderr) = run_vib(&[
        "frf",
        "examples/tuned_absorber.vib",
        "--param",
        "w=5:40:0.1",
        "--plot",
        &target,
    ]);
    assert_eq!(status, 0, "{stderr}");
    let svg = std::fs::read_to_string(&path).expect("the plot is written");
    assert!(svg.trim_start().starts_with("<svg") || svg.trim_start().starts_with("<?xml"));
    assert!(balanced_tags(&svg), "the SVG is not well formed");
    assert!(svg.contains("(log)"), "amplitude panel");
    assert!(svg.contains("phase lag [deg]"), "phase panel");
    assert!(svg.contains("f [Hz]"), "Hz axis");
    assert!(svg.contains("17.086 rad/s"), "the first peak is labelled");
    assert!(
        svg.matches("<polyline").count() >= 4,
        "two curves in each panel"
    );
}
