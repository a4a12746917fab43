//! One right-hand-side evaluation of compiled models against hand-written Rust
//! of the same equations (goal: compiled within 2× of hand-written), and
//! `vib simulate` of the 5-link pendulum over 10 s at rtol 1e-8 as a whole
//! process (goal under 20 ms).
//!
//! Models: the course pendulum (examples/pendulum.vib) and a generated 5-link
//! planar pendulum with unequal masses and lengths. The setup asserts that
//! compiled and hand-written accelerations agree to 1e-12 relative, so both
//! sides compute the same thing.

use criterion::{BenchmarkId, Criterion, SamplingMode};
use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::Duration;
use vib::mechanics::CompiledSystem;
use vib::numeric::OdeSystem;

const LINKS: usize = 5;
const GRAVITY: f64 = 9.81;
const MASSES: [f64; LINKS] = [1.0, 0.8, 1.2, 0.6, 0.9];
const LENGTHS: [f64; LINKS] = [1.0, 0.7, 0.9, 0.5, 0.8];

mod models;

/// The 5-link pendulum with `MASSES`, `LENGTHS` and an initial state.
fn five_link_source() -> String {
    let mut source = models::pendulum(GRAVITY, &MASSES, &LENGTHS, "");
    source.push_str("init q1 = 30 deg, q2 = -20 deg, q3 = 45 deg, q4 = 10 deg, q5 = -35 deg\n");
    source
}

fn compiled(source: &str) -> CompiledSystem {
    let model = match vib::model::check_source(source, &[]) {
        Ok(model) => model,
        Err(errors) => panic!("the model does not check: {:?}", errors.first()),
    };
    let derived = match vib::mechanics::derive(&model) {
        Ok(derived) => derived,
        Err(e) => panic!("derive failed: {}", e.message),
    };
    match CompiledSystem::new(&derived, &model) {
        Ok(system) => system,
        Err(e) => panic!("compile failed: {}", e.message),
    }
}

/// θ'' = −(g/l) sin θ, for examples/pendulum.vib (g = 9.81, l = 1).
fn pendulum_by_hand(y: &[f64], dy: &mut [f64]) {
    const G_OVER_L: f64 = 9.81 / 1.0;
    dy[0] = y[1];
    dy[1] = -G_OVER_L * y[0].sin();
}

/// The textbook N-link pendulum: M_ij = μ_ij l_i l_j cos(q_i − q_j),
/// f_i = −Σ_j μ_ij l_i l_j sin(q_i − q_j) q_j'^2 − μ_ii g l_i sin q_i with
/// μ_ij = Σ_{k ≥ max(i,j)} m_k, solved by Cholesky.
struct FiveLinkByHand {
    /// μ_ij l_i l_j.
    coefficients: [[f64; LINKS]; LINKS],
    /// μ_ii g l_i.
    gravity: [f64; LINKS],
}

impl FiveLinkByHand {
    fn new() -> Self {
        let mut tail_mass = [0.0; LINKS];
        let mut sum = 0.0;
        for k in (0..LINKS).rev() {
            sum += MASSES[k];
            tail_mass[k] = sum;
        }
        let mut coefficients = [[0.0; LINKS]; LINKS];
        let mut gravity = [0.0; LINKS];
        for i in 0..LINKS {
            for j in 0..LINKS {
                coefficients[i][j] = tail_mass[i.max(j)] * LENGTHS[i] * LENGTHS[j];
            }
            gravity[i] = tail_mass[i] * GRAVITY * LENGTHS[i];
        }
        FiveLinkByHand {
            coefficients,
            gravity,
        }
    }

    fn rhs(&self, y: &[f64], dy: &mut [f64]) {
        let (q, v) = y.split_at(LINKS);
        let mut mass = [[0.0; LINKS]; LINKS];
        let mut force = [0.0; LINKS];
        for i in 0..LINKS {
            mass[i][i] = self.coefficients[i][i];
            force[i] -= self.gravity[i] * q[i].sin();
            for j in i + 1..LINKS {
                let (sin, cos) = (q[i] - q[j]).sin_cos();
                let c = self.coefficients[i][j];
                mass[i][j] = c * cos;
                mass[j][i] = c * cos;
                force[i] -= c * sin * v[j] * v[j];
                force[j] += c * sin * v[i] * v[i];
            }
        }
        // Cholesky M = L Lᵀ in place (lower triangle), then L z = f, Lᵀ a = z.
        for j in 0..LINKS {
            let d = mass[j][..j]
                .iter()
                .fold(mass[j][j], |d, l| d - l * l)
                .sqrt();
            mass[j][j] = d;
            for i in j + 1..LINKS {
                let s = mass[i][..j]
                    .iter()
                    .zip(&mass[j][..j])
                    .fold(mass[i][j], |s, (a, b)| s - a * b);
                mass[i][j] = s / d;
            }
        }
        for i in 0..LINKS {
            let mut s = force[i];
            for k in 0..i {
                s -= mass[i][k] * force[k];
            }
            force[i] = s / mass[i][i];
        }
        for i in (0..LINKS).rev() {
            let mut s = force[i];
            for k in i + 1..LINKS {
                s -= mass[k][i] * force[k];
            }
            force[i] = s / mass[i][i];
        }
        dy[..LINKS].copy_from_slice(v);
        dy[LINKS..].copy_from_slice(&force);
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

fn bench_rhs(c: &mut Criterion) {
    let mut pendulum = compiled(include_str!("../examples/pendulum.vib"));
    let mut five_link = compiled(&five_link_source());
    let by_hand = FiveLinkByHand::new();

    let pendulum_states = [[0.3, -1.2], [2.5, 0.4], [-1.0, 3.0]];
    for y in &pendulum_states {
        let (mut a, mut b) = ([0.0; 2], [0.0; 2]);
        if let Err(e) = pendulum.rhs(0.0, y, &mut a) {
            panic!("pendulum rhs: {e}");
        }
        pendulum_by_hand(y, &mut b);
        assert_same("pendulum", &a, &b);
    }
    let five_link_states = [
        [0.3, -0.5, 0.8, -1.1, 0.4, 0.7, -0.2, 1.3, 0.5, -0.9],
        [1.2, 0.9, -0.3, 0.2, 2.0, -1.5, 0.4, 0.0, 2.2, 0.3],
        [0.0, 0.1, 0.2, 0.3, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
    ];
    for y in &five_link_states {
        let (mut a, mut b) = ([0.0; 2 * LINKS], [0.0; 2 * LINKS]);
        if let Err(e) = five_link.rhs(0.0, y, &mut a) {
            panic!("5-link rhs: {e}");
        }
        by_hand.rhs(y, &mut b);
        assert_same("5-link pendulum", &a, &b);
    }

    let mut group = c.benchmark_group("rhs");
    group
        .sample_size(50)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    let y = pendulum_states[0];
    let mut dy = [0.0; 2];
    group.bench_function(BenchmarkId::new("pendulum", "compiled"), |b| {
        b.iter(|| pendulum.rhs(0.0, black_box(&y), black_box(&mut dy)))
    });
    group.bench_function(BenchmarkId::new("pendulum", "hand_written"), |b| {
        b.iter(|| pendulum_by_hand(black_box(&y), black_box(&mut dy)))
    });
    let y = five_link_states[0];
    let mut dy = [0.0; 2 * LINKS];
    group.bench_function(BenchmarkId::new("five_link", "compiled"), |b| {
        b.iter(|| five_link.rhs(0.0, black_box(&y), black_box(&mut dy)))
    });
    group.bench_function(BenchmarkId::new("five_link", "hand_written"), |b| {
        b.iter(|| by_hand.rhs(black_box(&y), black_box(&mut dy)))
    });
    group.finish();
}

fn simulate(binary: &Path, model: &Path, csv: &Path) -> std::process::Output {
    let run = Command::new(binary)
        .arg("simulate")
        .arg(model)
        .args([
            "--t-end", "10", "--every", "0.01", "--rtol", "1e-8", "--output",
        ])
        .arg(csv)
        .output();
    match run {
        Ok(output) => output,
        Err(e) => panic!("cannot run {}: {e}", binary.display()),
    }
}

fn bench_simulate(c: &mut Criterion) {
    let binary = Path::new(env!("CARGO_BIN_EXE_vib"));
    let dir = std::env::temp_dir().join(format!("vib-bench-evaluate-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    let model = dir.join("five_link.vib");
    let csv = dir.join("five_link.csv");
    if let Err(e) = std::fs::write(&model, five_link_source()) {
        panic!("cannot write {}: {e}", model.display());
    }
    let first = simulate(binary, &model, &csv);
    assert!(
        first.status.success(),
        "vib simulate failed: {}",
        String::from_utf8_lossy(&first.stderr)
    );
    let rows = std::fs::read_to_string(&csv).map_or(0, |text| text.lines().count());
    assert_eq!(rows, 1 + 1001, "a header and rows at t = 0, 0.01, …, 10");

    let mut group = c.benchmark_group("simulate_process");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sampling_mode(SamplingMode::Flat);
    group.bench_function("five_link_10s_rtol1e-8", |b| {
        b.iter(|| simulate(binary, black_box(&model), &csv).status.success())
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
fn main() {
    vib::stack::with_large_stack(benches);
    Criterion::default().configure_from_args().final_summary();
}
