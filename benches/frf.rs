//! `vib frf` of the three-storey shear building (examples/shear_building.vib,
//! 3 coordinates) over 10 000 driving frequencies as a whole process (parse,
//! derive, equilibria, one complex 3×3 solve per frequency, peaks refined,
//! the report written): its own forcing swept with `--param` as JSON and as
//! the text table, and the receptance with `--input`. Goal: under 20 ms.

use criterion::{Criterion, SamplingMode};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn frf(binary: &Path, args: &[&str]) -> std::process::Output {
    match Command::new(binary).arg("frf").args(args).output() {
        Ok(output) => output,
        Err(e) => panic!("cannot run {}: {e}", binary.display()),
    }
}

fn main() {
    let binary = Path::new(env!("CARGO_BIN_EXE_vib"));
    let model = example("shear_building.vib");
    let model = model.to_string_lossy();
    let mut criterion = Criterion::default().configure_from_args();
    let mut group = criterion.benchmark_group("frf_process");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .sampling_mode(SamplingMode::Flat);
    let cases: [(&str, Vec<&str>); 3] = [
        (
            "param_json_10000",
            vec![&model, "--param", "w=0.01:100:0.01", "--json"],
        ),
        (
            "param_text_10000",
            vec![&model, "--param", "w=0.01:100:0.01"],
        ),
        (
            "input_json_10000",
            vec![
                &model,
                "--input",
                "x1",
                "--omega",
                "0.01:100:0.01",
                "--json",
            ],
        ),
    ];
    for (name, args) in cases {
        let first = frf(binary, &args);
        assert!(
            first.status.success(),
            "vib frf failed: {}",
            String::from_utf8_lossy(&first.stderr)
        );
        let rows = String::from_utf8_lossy(&first.stdout)
            .matches("\"omega\"")
            .count();
        assert!(rows == 0 || rows >= 10_000, "{name}: {rows} rows");
        group.bench_function(name, |b| b.iter(|| frf(binary, &args).status.success()));
    }
    group.finish();
    criterion.final_summary();
}
