//! Floquet stability of Mathieu's equation (examples/mathieu.vib): `vib
//! analyze` as a whole process (parse, derive, monodromy, report), the
//! analysis in process, and the monodromy Φ(T) alone (Gauss–Legendre to
//! 1e-11). The anchor is SciPy's DOP853 monodromy at rtol 1e-12 alone, in
//! process (README's speed table gives the script).

use criterion::Criterion;
use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

use vib::analysis::floquet::{PeriodicModel, PeriodicSystem, monodromy};

fn benches() {
    let mut criterion = Criterion::default().configure_from_args();
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/mathieu.vib");
    let binary = env!("CARGO_BIN_EXE_vib");
    let mut group = criterion.benchmark_group("floquet");
    group
        .sample_size(40)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    group.bench_function("analyze_process_mathieu", |b| {
        b.iter(|| {
            let output = Command::new(binary)
                .arg("analyze")
                .arg(black_box(&example))
                .output()
                .unwrap_or_else(|e| panic!("cannot run vib: {e}"));
            assert!(output.status.success());
            output.stdout.len()
        })
    });
    let source = std::fs::read_to_string(&example).unwrap_or_else(|e| panic!("{e}"));
    let model = vib::model::check_source(&source, &[]).unwrap_or_else(|e| panic!("{e:?}"));
    group.bench_function("analyze_in_process_mathieu", |b| {
        b.iter(|| vib::analysis::analyze(black_box(&model), &[]).map(|a| a.equilibria.len()))
    });
    let mut derived = vib::mechanics::derive(&model).unwrap_or_else(|e| panic!("{e}"));
    let periodic = PeriodicModel::detect(&mut derived, true)
        .ok()
        .flatten()
        .unwrap_or_else(|| panic!("mathieu.vib is periodic"));
    let period = periodic.periodicity.period;
    group.bench_function("monodromy_mathieu", |b| {
        b.iter(|| {
            let mut system = PeriodicSystem::new(&periodic.linearization, &[0.0]);
            monodromy(&mut system, black_box(period)).map(|flow| flow.steps)
        })
    });
    group.finish();
}

// The CLI analyses on a large-stack thread; the benches do the same.
fn main() {
    vib::stack::with_large_stack(benches);
    Criterion::default().configure_from_args().final_summary();
}
