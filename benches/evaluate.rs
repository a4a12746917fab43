//! One right-hand-side evaluation of the 1-, 5- and 10-link pendulum with
//! the machine code (`native`) and the tape interpreter (`interpreted`),
//! each against hand-written Rust of the same equations (`hand_written`,
//! benches/by_hand; goal: native within 1.3×), and `vib simulate` of the
//! 5-link pendulum (0–10 s, rtol 1e-8, `--every 0.01`, CSV to stdout) as a
//! whole process against a hand-written Rust process doing the same job
//! with the same integrator (goal: within 1.3×). The hand-written process
//! is this bench binary run with `--simulate-by-hand`.
//!
//! Models: planar pendulums with unequal masses and lengths
//! (benches/models). The setup asserts that both compiled paths and the
//! hand-written accelerations agree to 1e-12 relative on several states, so
//! all sides compute the same thing, and that the two simulate processes
//! print the same columns and rows.

use criterion::{BenchmarkGroup, BenchmarkId, Criterion, SamplingMode, measurement::WallTime};
use std::hint::black_box;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;
use vib::mechanics::CompiledSystem;
use vib::numeric::OdeSystem;
use vib::symbolic::Backend;

mod by_hand;
mod models;

use by_hand::{Chain, GRAVITY, simulate::INITIAL_DEGREES};

const MASSES_5: [f64; 5] = by_hand::simulate::MASSES;
const LENGTHS_5: [f64; 5] = by_hand::simulate::LENGTHS;
const MASSES_10: [f64; 10] = [1.0, 0.8, 1.2, 0.6, 0.9, 1.1, 0.7, 1.3, 0.5, 1.0];
const LENGTHS_10: [f64; 10] = [1.0, 0.7, 0.9, 0.5, 0.8, 0.6, 1.1, 0.4, 0.9, 0.7];

/// The 5-link pendulum of the simulate bench, with its initial angles.
fn five_link_source() -> String {
    let mut source = models::pendulum(GRAVITY, &MASSES_5, &LENGTHS_5, "");
    let init: Vec<String> = INITIAL_DEGREES
        .iter()
        .enumerate()
        .map(|(i, d)| format!("q{} = {d} deg", i + 1))
        .collect();
    source.push_str(&format!("init {}\n", init.join(", ")));
    source
}

/// The compiled system of `source` evaluated by `backend`.
fn compiled(source: &str, backend: Backend) -> CompiledSystem {
    let model = match vib::model::check_source(source, &[]) {
        Ok(model) => model,
        Err(errors) => panic!("the model does not check: {:?}", errors.first()),
    };
    let derived = match vib::mechanics::derive(&model) {
        Ok(derived) => derived,
        Err(e) => panic!("derive failed: {e}"),
    };
    match CompiledSystem::with_backend(&derived, &model, backend) {
        Ok(system) => system,
        Err(e) => panic!("compile failed: {e}"),
    }
}

/// Panics unless the two derivative vectors agree to 1e-12 relative to the
/// larger of their max-norms.
fn assert_same(what: &str, compiled: &[f64], by_hand: &[f64]) {
    let scale = compiled
        .iter()
        .chain(by_hand)
        .fold(0.0_f64, |acc, x| acc.max(x.abs()));
    for (i, (a, b)) in compiled.iter().zip(by_hand).enumerate() {
        assert!(
            (a - b).abs() <= 1e-12 * scale,
            "{what}: component {i}: compiled {a} vs hand-written {b}"
        );
    }
}

/// Deterministic states `[q, q']` of a chain of `links`, angles up to ±2 rad.
fn states(links: usize) -> Vec<Vec<f64>> {
    (0..4)
        .map(|s| {
            (0..2 * links)
                .map(|k| 2.0 * (1.7 * k as f64 + 0.9 * s as f64 + 0.3).sin())
                .collect()
        })
        .collect()
}

/// rhs/LABEL/{native, interpreted, hand_written} for one model.
fn bench_model(
    group: &mut BenchmarkGroup<'_, WallTime>,
    label: &str,
    source: &str,
    by_hand: &dyn Fn(&[f64], &mut [f64]),
) {
    let mut native = compiled(source, Backend::Native);
    let mut interpreted = compiled(source, Backend::Interpreter);
    let dim = native.dim();
    let states = states(dim / 2);
    let mut expected = vec![0.0; dim];
    let mut got = vec![0.0; dim];
    for y in &states {
        by_hand(y, &mut expected);
        for (path, system) in [("native", &mut native), ("interpreted", &mut interpreted)] {
            if let Err(e) = system.rhs(0.0, y, &mut got) {
                panic!("{label} {path} rhs: {e}");
            }
            assert_same(&format!("{label} {path}"), &got, &expected);
        }
    }
    assert!(
        native.is_native(),
        "{label}: the native path runs machine code"
    );
    let y = states[0].clone();
    let mut dy = vec![0.0; dim];
    group.bench_function(BenchmarkId::new(label, "native"), |b| {
        b.iter(|| native.rhs(0.0, black_box(&y), black_box(&mut dy)))
    });
    group.bench_function(BenchmarkId::new(label, "interpreted"), |b| {
        b.iter(|| interpreted.rhs(0.0, black_box(&y), black_box(&mut dy)))
    });
    group.bench_function(BenchmarkId::new(label, "hand_written"), |b| {
        b.iter(|| by_hand(black_box(&y), black_box(&mut dy)))
    });
}

fn bench_rhs(c: &mut Criterion) {
    let mut group = c.benchmark_group("rhs");
    group
        .sample_size(50)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let one = models::pendulum(GRAVITY, &[1.0], &[1.0], "");
    bench_model(&mut group, "1_link", &one, &by_hand::one_link);
    let five = Chain::new(&MASSES_5, &LENGTHS_5);
    let source = models::pendulum(GRAVITY, &MASSES_5, &LENGTHS_5, "");
    bench_model(&mut group, "5_link", &source, &|y, dy| five.rhs(y, dy));
    let ten = Chain::new(&MASSES_10, &LENGTHS_10);
    let source = models::pendulum(GRAVITY, &MASSES_10, &LENGTHS_10, "");
    bench_model(&mut group, "10_link", &source, &|y, dy| ten.rhs(y, dy));
    group.finish();
}

/// Runs `command` with its stdout into `csv`; panics unless it succeeds.
fn run_into(mut command: Command, csv: &Path) {
    let file = match std::fs::File::create(csv) {
        Ok(file) => file,
        Err(e) => panic!("cannot create {}: {e}", csv.display()),
    };
    let status = command
        .stdout(Stdio::from(file))
        .stderr(Stdio::null())
        .status();
    match status {
        Ok(status) if status.success() => {}
        other => panic!("{command:?} failed: {other:?}"),
    }
}

/// `vib simulate MODEL --t-end 10 --every 0.01 --rtol 1e-8` (CSV to stdout).
fn vib_simulate(binary: &Path, model: &Path) -> Command {
    let mut command = Command::new(binary);
    command
        .arg("simulate")
        .arg(model)
        .args(["--t-end", "10", "--every", "0.01", "--rtol", "1e-8"]);
    command
}

/// The hand-written process: this binary with `--simulate-by-hand`.
fn by_hand_simulate() -> Command {
    let exe = match std::env::current_exe() {
        Ok(exe) => exe,
        Err(e) => panic!("cannot find this bench binary: {e}"),
    };
    let mut command = Command::new(exe);
    command.arg("--simulate-by-hand");
    command
}

/// The rows of a CSV file as numbers, after its header line.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default().to_string();
    let rows = lines
        .map(|line| {
            line.split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

fn bench_simulate(c: &mut Criterion) {
    let binary = Path::new(env!("CARGO_BIN_EXE_vib"));
    let dir = std::env::temp_dir().join(format!("vib-bench-evaluate-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    let model = dir.join("five_link.vib");
    let (vib_csv, hand_csv) = (dir.join("vib.csv"), dir.join("by_hand.csv"));
    if let Err(e) = std::fs::write(&model, five_link_source()) {
        panic!("cannot write {}: {e}", model.display());
    }
    run_into(vib_simulate(binary, &model), &vib_csv);
    run_into(by_hand_simulate(), &hand_csv);
    let (vib_header, vib_rows) = read_csv(&vib_csv);
    let (hand_header, hand_rows) = read_csv(&hand_csv);
    assert_eq!(vib_header, hand_header, "the same columns");
    assert_eq!(vib_rows.len(), 1001, "rows at t = 0, 0.01, …, 10");
    assert_eq!(hand_rows.len(), 1001, "rows at t = 0, 0.01, …, 10");
    // The two round differently, and the chain is chaotic: the rows agree
    // closely only for the first seconds.
    for (a, b) in vib_rows.iter().zip(&hand_rows).take(200) {
        assert_same("simulate rows", a, b);
    }

    let mut group = c.benchmark_group("simulate_process");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sampling_mode(SamplingMode::Flat);
    group.bench_function("five_link_10s_rtol1e-8/vib", |b| {
        b.iter(|| run_into(vib_simulate(binary, black_box(&model)), &vib_csv))
    });
    group.bench_function("five_link_10s_rtol1e-8/hand_written", |b| {
        b.iter(|| run_into(by_hand_simulate(), &hand_csv))
    });
    group.finish();
    // Best effort: a leftover directory in the temp dir is harmless.
    let _ = std::fs::remove_dir_all(&dir);
}

fn benches() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_rhs(&mut criterion);
    bench_simulate(&mut criterion);
}

// The CLI derives on a large-stack thread; the benches do the same.
fn main() -> std::process::ExitCode {
    if std::env::args().any(|a| a == "--simulate-by-hand") {
        return by_hand::simulate::run();
    }
    vib::stack::with_large_stack(benches);
    Criterion::default().configure_from_args().final_summary();
    std::process::ExitCode::SUCCESS
}
