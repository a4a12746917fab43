//! `vib analyze`: the course examples as whole processes (spawn the release
//! binary; goal under 5 ms each) and the 10-link pendulum (all coordinates in
//! [−1, 1]) in-process through `vib::analysis::analyze` — derive, equilibria,
//! linearisation, modes and stability (goal under 50 ms; SymPy: 35 s).

use criterion::{BenchmarkId, Criterion, SamplingMode};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

mod models;

use models::uniform_pendulum as pendulum_source;

fn run_analyze(binary: &Path, example: &Path) -> std::process::Output {
    match Command::new(binary).arg("analyze").arg(example).output() {
        Ok(output) => output,
        Err(e) => panic!("cannot run {}: {e}", binary.display()),
    }
}

fn bench_processes(c: &mut Criterion) {
    let binary = PathBuf::from(env!("CARGO_BIN_EXE_vib"));
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut group = c.benchmark_group("analyze_process");
    group
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for name in [
        "damped_bolt.vib",
        "pendulum_equilibria.vib",
        "double_pendulum.vib",
    ] {
        let path = examples.join(name);
        let first = run_analyze(&binary, &path);
        assert!(
            first.status.success() && !first.stdout.is_empty(),
            "vib analyze {name} failed: {}",
            String::from_utf8_lossy(&first.stderr)
        );
        group.bench_with_input(BenchmarkId::from_parameter(name), &path, |b, path| {
            b.iter(|| run_analyze(&binary, black_box(path)).stdout.len())
        });
    }
    group.finish();
}

fn bench_in_process(c: &mut Criterion) {
    let source = pendulum_source(10);
    let model = match vib::model::check_source(&source, &[]) {
        Ok(model) => model,
        Err(errors) => panic!("the 10-link pendulum does not check: {:?}", errors.first()),
    };
    let analysis = match vib::analysis::analyze(&model, &[]) {
        Ok(analysis) => analysis,
        Err(e) => panic!("analyze failed: {e}"),
    };
    // In [−1, 1]^10 the only equilibrium is hanging straight down, with ten
    // oscillating modes.
    assert_eq!(analysis.equilibria.len(), 1, "one equilibrium in range");
    let modes = &analysis.equilibria[0].modes;
    assert_eq!(modes.len(), 10, "ten modes");
    assert!(
        modes.iter().all(|m| m.omega_sq.is_some_and(|w| w > 0.0)),
        "all modes oscillate"
    );
    let mut group = c.benchmark_group("analyze_in_process");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .sampling_mode(SamplingMode::Flat);
    group.bench_function("pendulum_cartesian/10", |b| {
        b.iter(|| vib::analysis::analyze(black_box(&model), &[]).map(|a| a.equilibria.len()))
    });
    group.finish();
}

fn benches() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_processes(&mut criterion);
    bench_in_process(&mut criterion);
}

// The CLI analyses on a large-stack thread; the benches do the same.
fn main() {
    vib::stack::with_large_stack(benches);
    Criterion::default().configure_from_args().final_summary();
}
