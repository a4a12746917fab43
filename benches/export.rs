//! `vib export` speed: the exported C right-hand side of the 5-link
//! pendulum against a hand-written C one, both compiled with `cc -O2` and
//! timed in one C loop (goal: exported within 1.3× of hand-written), and
//! `vib export` of the 20-link pendulum as a whole process (goal under
//! 150 ms). The C timing program first checks that both right-hand sides
//! give the same rates (1e-12 relative).

use criterion::{Criterion, SamplingMode};
use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::Duration;
use vib::report::export::{Language, export};

mod models;

const MASSES: [f64; 5] = [1.0, 0.8, 1.2, 0.6, 0.9];
const LENGTHS: [f64; 5] = [1.0, 0.7, 0.9, 0.5, 0.8];

/// The textbook 5-link pendulum in C: M_ij = μ_ij l_i l_j cos(q_i − q_j),
/// f_i = −Σ_j μ_ij l_i l_j sin(q_i − q_j) q_j'^2 − μ_ii g l_i sin q_i,
/// μ_ij = Σ_{k ≥ max(i,j)} m_k, the coefficients computed once, solved by
/// Cholesky.
const HAND_WRITTEN: &str = r#"
#define LINKS 5
static double hand_coefficients[LINKS][LINKS];
static double hand_gravity[LINKS];

static void hand_setup(const double *masses, const double *lengths, double g)
{
    double tail[LINKS];
    double sum = 0.0;
    for (int k = LINKS - 1; k >= 0; --k) {
        sum += masses[k];
        tail[k] = sum;
    }
    for (int i = 0; i < LINKS; ++i) {
        for (int j = 0; j < LINKS; ++j) {
            hand_coefficients[i][j] = tail[i > j ? i : j] * lengths[i] * lengths[j];
        }
        hand_gravity[i] = tail[i] * g * lengths[i];
    }
}

static int hand_rhs(const double *y, double *dy)
{
    const double *q = y, *v = y + LINKS;
    double m[LINKS][LINKS], f[LINKS];
    for (int i = 0; i < LINKS; ++i) {
        m[i][i] = hand_coefficients[i][i];
        f[i] = -hand_gravity[i] * sin(q[i]);
    }
    for (int i = 0; i < LINKS; ++i) {
        for (int j = i + 1; j < LINKS; ++j) {
            double s = sin(q[i] - q[j]), c = cos(q[i] - q[j]);
            double k = hand_coefficients[i][j];
            m[j][i] = k * c;
            f[i] -= k * s * v[j] * v[j];
            f[j] += k * s * v[i] * v[i];
        }
    }
    for (int j = 0; j < LINKS; ++j) {
        double d = m[j][j];
        for (int k = 0; k < j; ++k) d -= m[j][k] * m[j][k];
        if (!(d > 0.0)) return 1;
        d = sqrt(d);
        m[j][j] = d;
        for (int i = j + 1; i < LINKS; ++i) {
            double s = m[i][j];
            for (int k = 0; k < j; ++k) s -= m[i][k] * m[j][k];
            m[i][j] = s / d;
        }
    }
    for (int i = 0; i < LINKS; ++i) {
        double s = f[i];
        for (int k = 0; k < i; ++k) s -= m[i][k] * f[k];
        f[i] = s / m[i][i];
    }
    for (int i = LINKS - 1; i >= 0; --i) {
        double s = f[i];
        for (int k = i + 1; k < LINKS; ++k) s -= m[k][i] * f[k];
        f[i] = s / m[i][i];
    }
    for (int i = 0; i < LINKS; ++i) {
        dy[i] = v[i];
        dy[LINKS + i] = f[i];
    }
    return 0;
}
"#;

/// Times both right-hand sides: 9 rounds of 2·10^6 calls each, alternating,
/// on states that change every call; prints the medians in ns per call.
const TIMER: &str = r#"
#include <stdio.h>
#include <time.h>
#include <math.h>
#include "exported.c"
#include "hand.c"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(void)
{
    const double masses[5] = {1.0, 0.8, 1.2, 0.6, 0.9};
    const double lengths[5] = {1.0, 0.7, 0.9, 0.5, 0.8};
    hand_setup(masses, lengths, 9.81);
    vib_params p = vib_default_params();
    double y[10] = {0.5, -0.3, 0.8, 0.2, -0.6, 0.4, -1.1, 0.7, 1.3, -0.2};
    double a[10], b[10];
    if (vib_rhs(0.0, y, a, &p) || hand_rhs(y, b)) return 1;
    for (int i = 0; i < 10; ++i) {
        if (fabs(a[i] - b[i]) > 1e-12 * (1.0 + fabs(b[i]))) {
            fprintf(stderr, "rates differ at %d: %.17g vs %.17g\n", i, a[i], b[i]);
            return 1;
        }
    }
    enum { ROUNDS = 9, CALLS = 2000000 };
    double exported[ROUNDS], hand[ROUNDS], sink = 0.0;
    for (int round = 0; round < ROUNDS; ++round) {
        double start = now();
        for (int call = 0; call < CALLS; ++call) {
            y[call % 5] += 1e-9;
            vib_rhs(0.0, y, a, &p);
            sink += a[5 + call % 5];
        }
        exported[round] = (now() - start) / CALLS * 1e9;
        start = now();
        for (int call = 0; call < CALLS; ++call) {
            y[call % 5] += 1e-9;
            hand_rhs(y, b);
            sink += b[5 + call % 5];
        }
        hand[round] = (now() - start) / CALLS * 1e9;
    }
    qsort(exported, ROUNDS, sizeof(double), by_value);
    qsort(hand, ROUNDS, sizeof(double), by_value);
    printf("%.2f %.2f %g\n", exported[ROUNDS / 2], hand[ROUNDS / 2], sink);
    return 0;
}
"#;

fn five_link_source() -> String {
    models::pendulum(9.81, &MASSES, &LENGTHS, "")
}

fn bench_c_rhs(dir: &Path) {
    let model = match vib::model::check_source(&five_link_source(), &[]) {
        Ok(model) => model,
        Err(errors) => panic!("the model does not check: {:?}", errors.first()),
    };
    let source = match export(&model, "five_link.vib", Language::C) {
        Ok(source) => source,
        Err(e) => panic!("export failed: {e}"),
    };
    let write = |name: &str, text: &str| {
        if let Err(e) = std::fs::write(dir.join(name), text) {
            panic!("cannot write {name}: {e}");
        }
    };
    write("exported.c", &source);
    write("hand.c", HAND_WRITTEN);
    write("timer.c", &format!("#include <stdlib.h>\n{TIMER}"));
    let binary = dir.join("timer");
    let compiled = Command::new("cc")
        .args(["-std=gnu99", "-O2", "-Wall", "-Werror"])
        .arg(dir.join("timer.c"))
        .arg("-o")
        .arg(&binary)
        .arg("-lm")
        .output();
    match compiled {
        Ok(output) if output.status.success() => {}
        Ok(output) => panic!("cc failed: {}", String::from_utf8_lossy(&output.stderr)),
        Err(e) => panic!("cannot run cc: {e}"),
    }
    let output = match Command::new(&binary).output() {
        Ok(output) if output.status.success() => output,
        Ok(output) => panic!(
            "the timer failed: {}",
            String::from_utf8_lossy(&output.stderr)
        ),
        Err(e) => panic!("cannot run the timer: {e}"),
    };
    let text = String::from_utf8_lossy(&output.stdout);
    let numbers: Vec<f64> = text
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    if let [exported, hand, ..] = numbers.as_slice() {
        println!(
            "export/c_rhs_five_link: exported {exported:.1} ns, hand-written {hand:.1} ns per call: {:.2}x (goal < 1.3x)",
            exported / hand
        );
    } else {
        panic!("unexpected timer output: {text}");
    }
}

fn bench_export_process(c: &mut Criterion, dir: &Path) {
    let binary = Path::new(env!("CARGO_BIN_EXE_vib"));
    let model = dir.join("twenty_link.vib");
    if let Err(e) = std::fs::write(&model, models::uniform_pendulum(20)) {
        panic!("cannot write {}: {e}", model.display());
    }
    let target = dir.join("twenty_link.c");
    let run = || {
        Command::new(binary)
            .arg("export")
            .arg(&model)
            .args(["--lang", "c", "--output"])
            .arg(&target)
            .output()
    };
    match run() {
        Ok(output) if output.status.success() => {}
        Ok(output) => panic!(
            "vib export failed: {}",
            String::from_utf8_lossy(&output.stderr)
        ),
        Err(e) => panic!("cannot run vib: {e}"),
    }
    let mut group = c.benchmark_group("export_process");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5))
        .sampling_mode(SamplingMode::Flat);
    group.bench_function("twenty_link_c", |b| {
        b.iter(|| black_box(run()).is_ok_and(|o| o.status.success()))
    });
    group.finish();
}

fn benches() {
    let dir = std::env::temp_dir().join(format!("vib-bench-export-{}", std::process::id()));
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    let mut criterion = Criterion::default().configure_from_args();
    bench_c_rhs(&dir);
    bench_export_process(&mut criterion, &dir);
    // Best effort: a leftover directory in the temp dir is harmless.
    let _ = std::fs::remove_dir_all(&dir);
}

// The CLI derives on a large-stack thread; the benches do the same.
fn main() {
    vib::stack::with_large_stack(benches);
    Criterion::default().configure_from_args().final_summary();
}
