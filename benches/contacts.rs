//! `vib simulate` of the Coulomb-contact examples as whole processes (parse,
//! derive, compile, integrate, write the CSV): the friction joint
//! (examples/friction_joint.vib) over 5 s, goal under 50 ms, and one block
//! on the ground (examples/coulomb.vib) over 20 s, goal under 10 ms. The
//! setup checks that each run ends with its contact stuck, as it must.

use criterion::{Criterion, SamplingMode};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn simulate(binary: &Path, model: &Path, t_end: &str, csv: &Path) -> std::process::Output {
    let run = Command::new(binary)
        .arg("simulate")
        .arg(model)
        .args(["--t-end", t_end, "--output"])
        .arg(csv)
        .output();
    match run {
        Ok(output) => output,
        Err(e) => panic!("cannot run {}: {e}", binary.display()),
    }
}

fn main() {
    let binary = Path::new(env!("CARGO_BIN_EXE_vib"));
    let dir = std::env::temp_dir().join(format!("vib-bench-contacts-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    let mut criterion = Criterion::default().configure_from_args();
    let mut group = criterion.benchmark_group("contacts_process");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sampling_mode(SamplingMode::Flat);
    for (name, file, t_end) in [
        ("friction_joint_5s", "friction_joint.vib", "5"),
        ("block_20s", "coulomb.vib", "20"),
    ] {
        let model = example(file);
        let csv = dir.join(format!("{name}.csv"));
        let first = simulate(binary, &model, t_end, &csv);
        let report = String::from_utf8_lossy(&first.stderr);
        assert!(first.status.success(), "vib simulate failed: {report}");
        assert!(
            report.contains("to the end"),
            "not stuck at the end: {report}"
        );
        group.bench_function(name, |b| {
            b.iter(|| simulate(binary, &model, t_end, &csv).status.success())
        });
    }
    group.finish();
    criterion.final_summary();
    // Best effort: a leftover directory in the temp dir is harmless.
    let _ = std::fs::remove_dir_all(&dir);
}
