//! `vib frf` on the forced examples, text and `--json`, as reviewed insta
//! snapshots.

use crate::common::vib_stdout;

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
        let stdout = vib_stdout(args);
        insta::assert_snapshot!(name, stdout);
    }
}
