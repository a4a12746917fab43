//! The parameter studies (§3.10). `vib map` of a 2-DOF model (the damped
//! Ziegler pendulum, 21 × 21 values of P and c) in-process and as a whole
//! process, against one `vib --set P=… --set c=… analyze` process (the
//! map replaces 441 of them; goal: the map at most 1/200 of their time);
//! and `vib sample -n 100000` of a 2-DOF model (the machine on two mounts,
//! four parameters drawn) in-process (goal: at most 2 s on two cores).

use criterion::{Criterion, SamplingMode};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use vib::analysis::map::map;
use vib::analysis::sample::{Distribution, DistributionKind, SampleRequest, sample};
use vib::analysis::sweep::SweepParameter;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn model(name: &str) -> vib::model::Model {
    let source = std::fs::read_to_string(example(name))
        .unwrap_or_else(|e| panic!("cannot read {name}: {e}"));
    vib::model::check_source(&source, &[])
        .unwrap_or_else(|errors| panic!("{name} does not check: {:?}", errors.first()))
}

fn axis(name: &str, start: f64, step: f64, count: usize) -> SweepParameter {
    SweepParameter {
        name: name.to_string(),
        values: (0..count).map(|i| start + i as f64 * step).collect(),
        unit: None,
        text: name.to_string(),
    }
}

fn run(binary: &Path, args: &[&str]) -> usize {
    match Command::new(binary).args(args).output() {
        Ok(output) if output.status.success() => output.stdout.len(),
        Ok(output) => panic!("vib {args:?}: {}", String::from_utf8_lossy(&output.stderr)),
        Err(e) => panic!("cannot run {}: {e}", binary.display()),
    }
}

fn bench_map(c: &mut Criterion) {
    let ziegler = model("ziegler_damped.vib");
    let (p, damping) = (axis("P", 0.0, 0.15, 21), axis("c", 0.0, 0.025, 21));
    let mut group = c.benchmark_group("map_21x21");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    group.bench_function("in_process", |b| {
        b.iter(|| {
            map(black_box(&ziegler), &p, &damping, &[0.0, 0.0])
                .map(|m| m.boundaries.len())
                .unwrap_or(0)
        })
    });
    let binary = PathBuf::from(env!("CARGO_BIN_EXE_vib"));
    let file = example("ziegler_damped.vib").display().to_string();
    let map_args = [
        "map",
        file.as_str(),
        "--param",
        "P=0:3:0.15",
        "--param",
        "c=0:0.5:0.025",
    ];
    group.bench_function("process", |b| b.iter(|| run(&binary, black_box(&map_args))));
    let analyze_args = [
        "--set",
        "P=1.5",
        "--set",
        "c=0.25",
        "analyze",
        file.as_str(),
    ];
    group.bench_function("one_analyze_process", |b| {
        b.iter(|| run(&binary, black_box(&analyze_args)))
    });
    group.finish();
}

fn bench_sample(c: &mut Criterion) {
    let machine = model("machine_mounts.vib");
    let distributions = [
        (
            "k1",
            DistributionKind::Normal {
                mean: 80.0,
                sd: 8.0,
            },
        ),
        (
            "k2",
            DistributionKind::Normal {
                mean: 60.0,
                sd: 6.0,
            },
        ),
        (
            "m",
            DistributionKind::Uniform {
                lo: 110.0,
                hi: 130.0,
            },
        ),
        (
            "c1",
            DistributionKind::LogNormal {
                mean: 400.0,
                sd: 80.0,
            },
        ),
    ]
    .map(|(name, kind)| Distribution {
        name: name.to_string(),
        kind,
    });
    let mut group = c.benchmark_group("sample");
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(10));
    group.bench_function("n_100000", |b| {
        b.iter(|| {
            let request = SampleRequest {
                distributions: &distributions,
                n: 100_000,
                seed: 1,
                shard: None,
                at: &[0.0, 0.0],
            };
            sample(black_box(&machine), &request)
                .map(|run| run.samples.len())
                .unwrap_or(0)
        })
    });
    group.finish();
}

fn main() {
    let mut criterion = Criterion::default().configure_from_args();
    bench_map(&mut criterion);
    bench_sample(&mut criterion);
    criterion.final_summary();
}
