//! `vib frf --nonlinear` of the hardening Duffing oscillator
//! (examples/duffing_hardening.vib) from w = 0.5 to 2 rad/s through its two
//! folds, 196 branch points, as a whole process (parse, derive,
//! shooting with the variational equations, continuation, fold location,
//! Floquet multipliers, the JSON written). Goal (issue 23): at most 1/20 of
//! a SciPy shooting + pseudo-arclength continuation of the same curve
//! (README, speed table).

use criterion::{Criterion, SamplingMode};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn main() {
    let binary = Path::new(env!("CARGO_BIN_EXE_vib"));
    let model = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join("duffing_hardening.vib");
    let model = model.to_string_lossy();
    let args = [
        "frf",
        &model,
        "--param",
        "w=0.5:2:0.04",
        "--nonlinear",
        "--json",
    ];
    let run = || match Command::new(binary).args(args).output() {
        Ok(output) => output,
        Err(e) => panic!("cannot run {}: {e}", binary.display()),
    };
    let first = run();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let mut criterion = Criterion::default().configure_from_args();
    let mut group = criterion.benchmark_group("nonlinear_frf_process");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sampling_mode(SamplingMode::Flat);
    group.bench_function("duffing_200_points", |b| b.iter(run));
    group.finish();
}
