//! `vib sweep` text and `--json` on examples, as reviewed insta snapshots:
//! a damping sweep through critical damping (branch labels, every mode's
//! ωn and ζ, the changes snapped to c = 2√(km)) and a Campbell sweep of the
//! rotating frame (whirl per mode).

use crate::common::vib;

fn sweep(args: &[&str]) -> String {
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
fn sweep_reports_match_their_snapshots() {
    let damping = [
        "sweep",
        "examples/overdamped.vib",
        "--param",
        "c=200:400:100",
    ];
    insta::assert_snapshot!("overdamped_text", sweep(&damping));
    let mut json = damping.to_vec();
    json.push("--json");
    insta::assert_snapshot!("overdamped_json", sweep(&json));
    let campbell = ["sweep", "examples/rotating_frame.vib", "--param", "W=0:8:2"];
    insta::assert_snapshot!("rotating_frame_text", sweep(&campbell));
}
