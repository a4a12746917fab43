//! What a student meets from the command line (issue 13): units as
//! declared in the text report, the notes `simulate` owes on stderr, usage
//! errors for options that cannot work, and the plots' structure.

use crate::common::{example, scratch_file, vib};

/// stdout, stderr and the exit status of `vib ARGS`.
fn run(args: &[&str]) -> (String, String, i32) {
    let output = vib()
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("vib {args:?} did not run: {error}"));
    (
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
        output.status.code().unwrap_or(-1),
    )
}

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
