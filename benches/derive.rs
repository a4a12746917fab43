//! Symbolic derivation of Lagrange's equations through the real pipeline
//! (`check_source` → `mechanics::derive`) for generated models: the N-link
//! planar pendulum written with Cartesian lets (N = 2, 5, 10, 20; goals:
//! 10-link under 20 ms, 20-link under 200 ms) and an N-mass spring–damper
//! chain (N = 10, 50; goal: 50-mass under 20 ms). Parse + check is reported
//! separately from derive.

use criterion::{BenchmarkId, Criterion, SamplingMode};
use std::hint::black_box;
use std::time::Duration;

mod models;

use models::uniform_pendulum as pendulum_source;

/// wall –k1,c1– x1 –k2,c2– x2 … xN –k(N+1),c(N+1)– wall.
fn chain_source(masses: usize) -> String {
    let mut source = format!("model \"{masses}-mass chain\"\n");
    for i in 1..=masses {
        source.push_str(&format!("param m{i} = {} kg\n", 1.0 + 0.01 * i as f64));
    }
    for i in 1..=masses + 1 {
        source.push_str(&format!("param k{i} = {} N/m\n", 100 + i));
        source.push_str(&format!("param c{i} = 0.{i} N*s/m\n"));
    }
    for i in 1..=masses {
        source.push_str(&format!("coord x{i} m\n"));
        source.push_str(&format!("kinetic 1/2*m{i}*x{i}'^2\n"));
    }
    source.push_str("potential 1/2*k1*x1^2\ndissipation 1/2*c1*x1'^2\n");
    for i in 2..=masses {
        let p = i - 1;
        source.push_str(&format!("potential 1/2*k{i}*(x{i} - x{p})^2\n"));
        source.push_str(&format!("dissipation 1/2*c{i}*(x{i}' - x{p}')^2\n"));
    }
    let last = masses + 1;
    source.push_str(&format!(
        "potential 1/2*k{last}*x{masses}^2\ndissipation 1/2*c{last}*x{masses}'^2\n"
    ));
    source
}

fn checked(source: &str) -> vib::model::Model {
    match vib::model::check_source(source, &[]) {
        Ok(model) => model,
        Err(errors) => panic!("the generated model does not check: {:?}", errors.first()),
    }
}

fn bench_family(c: &mut Criterion, family: &str, sizes: &[usize], generate: fn(usize) -> String) {
    let mut parse_group = c.benchmark_group(format!("parse_check/{family}"));
    parse_group
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for &n in sizes {
        let source = generate(n);
        checked(&source);
        parse_group.bench_with_input(BenchmarkId::from_parameter(n), &source, |b, source| {
            b.iter(|| vib::model::check_source(black_box(source), &[]).map(|m| m.coords.len()))
        });
    }
    parse_group.finish();

    let mut derive_group = c.benchmark_group(format!("derive/{family}"));
    derive_group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .sampling_mode(SamplingMode::Flat);
    for &n in sizes {
        let model = checked(&generate(n));
        let derived = match vib::mechanics::derive(&model) {
            Ok(derived) => derived,
            Err(e) => panic!("{family} {n}: derive failed: {e}"),
        };
        assert_eq!(
            derived.equations.len(),
            n,
            "{family} {n}: one equation per coordinate"
        );
        eprintln!(
            "{family} N={n}: expression store holds {} nodes after derive",
            derived.store.len()
        );
        derive_group.bench_with_input(BenchmarkId::from_parameter(n), &model, |b, model| {
            b.iter(|| vib::mechanics::derive(black_box(model)).map(|d| d.equations.len()))
        });
    }
    derive_group.finish();
}

fn benches() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_family(
        &mut criterion,
        "pendulum_cartesian",
        &[2, 5, 10, 20],
        pendulum_source,
    );
    bench_family(
        &mut criterion,
        "spring_damper_chain",
        &[10, 50],
        chain_source,
    );
}

// The CLI derives on a large-stack thread; the benches do the same.
fn main() {
    vib::stack::with_large_stack(benches);
    Criterion::default().configure_from_args().final_summary();
}
