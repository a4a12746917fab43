//! `vib sweep` text and `--json` on examples, as reviewed insta snapshots:
//! a damping sweep through critical damping (branch labels, every mode's
//! ωn and ζ, the changes snapped to c = 2√(km)) and a Campbell sweep of the
//! rotating frame (whirl per mode).

use crate::common::vib_stdout;

#[test]
fn sweep_reports_match_their_snapshots() {
    let damping = [
        "sweep",
        "examples/overdamped.vib",
        "--param",
        "c=200:400:100",
    ];
    insta::assert_snapshot!("overdamped_text", vib_stdout(&damping));
    let mut json = damping.to_vec();
    json.push("--json");
    insta::assert_snapshot!("overdamped_json", vib_stdout(&json));
    let campbell = ["sweep", "examples/rotating_frame.vib", "--param", "W=0:8:2"];
    insta::assert_snapshot!("rotating_frame_text", vib_stdout(&campbell));
}
