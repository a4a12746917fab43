//! `vib frf` on the forced examples, text and `--json`, as reviewed insta
//! snapshots.

use crate::common::vib;

fn frf(args: &[&str]) -> String {
    let output = vib()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"));
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(output.status.success(), "vib {args:?} failed: {stderr}");
    String::from_utf8_lossy(&output.stdout).into_owned()
}

#[test]
fn frf_reports_match_their_snapshots() {
    let cases: [(&str, &[&str]); 4] = [
        (
            "forced_oscillator",
            &[
                "frf",
                "examples/forced_oscillator.vib",
                "--param",
                "w=2:40:2",
            ],
        ),
        (
            "tuned_absorber",
            &[
                "frf",
                "examples/tuned_absorber.vib",
                "--param",
                "w=10:30:1",
                "--output",
                "x1",
            ],
        ),
        (
            "shear_building_input",
            &[
                "frf",
                "examples/shear_building.vib",
                "--input",
                "x3",
                "--omega",
                "5:65:5",
            ],
        ),
        (
            "base_excitation_json",
            &[
                "frf",
                "examples/base_excitation.vib",
                "--param",
                "w=10:30:5",
                "--json",
            ],
        ),
    ];
    for (name, args) in cases {
        let stdout = frf(args);
        insta::assert_snapshot!(name, stdout);
    }
}
