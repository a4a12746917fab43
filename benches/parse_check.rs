//! Parse + check of a generated 10 000-statement model (goal: under 50 ms).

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
}

criterion_group!(benches, bench);
criterion_main!(benches);
