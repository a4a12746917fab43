//! Parse + check of a generated 10 000-statement model, the parse alone, and
//! one 1.6 MB line of 200 000 terms (which must check without panic or hang
//! in under 2 s). The old "< 50 ms" goal is dropped (issue 11: pest is the
//! one parser). Figures of 2026-12-20 on the shared 2-core machine under a
//! load average of ~9 (four builds at once; a quiet machine is faster):
//! parse_check 165 ms, parse_only 158 ms, long line parse_check 2.46 s and
//! parse_only 1.82 s wall; the long-line library test took 0.83–1.08 s of
//! CPU (2.7–3.7 s wall under that load). After the AST borrows its names
//! from the source (no allocation per token), 2026-12-20 18:00 under a load
//! of 8 → 5: parse_check 165 ms, parse_only 121 ms, long line parse_check
//! 2.18 s and parse_only 1.67 s wall; `vib check` of the long line 1.12 s
//! CPU best of 7 (was 1.20 s), 272 MB peak (was 324 MB), 96 k page faults
//! (was 109 k).
//! `cargo bench --bench parse_check -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

/// 3001 params, 3000 lets, 100 coordinates, 3900 energy terms.
fn generated_model() -> String {
    let mut source = String::from("model \"generated\"\nparam m = 1 kg\n");
    for i in 0..3000 {
        source.push_str(&format!("param k{i} = {}.5 N/m\n", i + 1));
    }
    for i in 0..3000 {
        let previous = if i == 0 {
            "k0".to_string()
        } else {
            format!("s{}", i - 1)
        };
        source.push_str(&format!("let s{i} = {previous} + 2*k{i}*(1 + 1/3)\n"));
    }
    for i in 0..100 {
        source.push_str(&format!("coord x{i} mm in [-10, 10]\n"));
        source.push_str(&format!("kinetic 1/2*m*x{i}'^2\n"));
    }
    for i in 0..3800 {
        let c = i % 100;
        source.push_str(&format!("potential 1/2*s{}*x{c}^2\n", i % 3000));
    }
    source
}

fn bench(c: &mut Criterion) {
    let source = generated_model();
    let statements = source.lines().count();
    assert!(statements >= 10_000, "{statements} statements");
    if let Err(errors) = vib::model::check_source(&source, &[]) {
        panic!("the generated model does not check: {:?}", errors.first());
    }
    c.bench_function("parse_check_10000_statements", |b| {
        b.iter(|| vib::model::check_source(black_box(&source), &[]).map(|m| m.params.len()))
    });
    c.bench_function("parse_only_10000_statements", |b| {
        b.iter(|| vib::syntax::parse(black_box(&source)).map(|f| f.statements.len()))
    });
}

/// The line of `tests/library/bad_inputs.rs`: 200 000 terms, over 1.6 MB.
fn long_line_model() -> String {
    let mut source =
        String::from("param m = 1 kg\nparam k = 1 N/m\ncoord x m\nkinetic 1/2*m*x'^2\n");
    source.push_str("potential k*x^2");
    for i in 0..200_000 {
        source.push_str(&format!(" + k*x^2/{}", i % 7 + 1));
    }
    source.push('\n');
    source
}

fn bench_long_line(c: &mut Criterion) {
    let source = long_line_model();
    assert!(source.len() > 1_600_000);
    let mut group = c.benchmark_group("long_line_200000_terms");
    group.sample_size(10);
    group.bench_function("parse_check", |b| {
        b.iter(|| vib::model::check_source(black_box(&source), &[]).map(|m| m.potential.len()))
    });
    group.bench_function("parse_only", |b| {
        b.iter(|| vib::syntax::parse(black_box(&source)).map(|f| f.statements.len()))
    });
    group.finish();
}

criterion_group!(benches, bench, bench_long_line);
criterion_main!(benches);
