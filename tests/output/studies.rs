//! `vib map` and `vib sample` text and `--json` on examples, as reviewed
//! insta snapshots: Ziegler's damped pendulum (areas, the character map,
//! the Hurwitz boundary, the c = 0 boundaries, the paradox note) and the
//! machine on two mounts sampled under tolerances (statistics, Spearman
//! sensitivities, Wilson intervals).

use crate::common::vib_stdout;

#[test]
fn map_reports_match_their_snapshots() {
    let map = [
        "map",
        "examples/ziegler_damped.vib",
        "--param",
        "P=0:3:0.25",
        "--param",
        "c=0:0.5:0.1",
    ];
    insta::assert_snapshot!("ziegler_map_text", vib_stdout(&map));
    let mut json = map.to_vec();
    json.push("--json");
    insta::assert_snapshot!("ziegler_map_json", vib_stdout(&json));
}

#[test]
fn sample_reports_match_their_snapshots() {
    let sample = [
        "sample",
        "examples/machine_mounts.vib",
        "--dist",
        "k1=normal(80, 8)",
        "--dist",
        "m=uniform(110, 130)",
        "-n",
        "400",
        "--seed",
        "2",
    ];
    insta::assert_snapshot!("machine_mounts_sample_text", vib_stdout(&sample));
    let mut json = sample.to_vec();
    json.push("--json");
    insta::assert_snapshot!("machine_mounts_sample_json", vib_stdout(&json));
}
