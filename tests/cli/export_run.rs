//! `vib export` run for real: every example exported to C, Python and Rust,
//! compiled with `cc -std=c99 -Wall -Wextra -Werror` and `rustc -D warnings`
//! (Python run with `python3`, standard library only), integrated with a
//! small fixed-step RK4 harness, and compared with `vib simulate --method
//! rk4` of the same model and step (states and T, V within 1e-6 relative to
//! max(1, |value|)). For a model with Coulomb friction the reference is the
//! library's RK4 over the compiled system with the plain sign, since `vib
//! simulate` brings sticking contacts to rest (events) and the export does
//! not. A missing `cc`, `rustc` or `python3` fails the test.

use crate::common::{example, example_names, vib};

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Mutex, OnceLock};

/// The step: a power of two, so the step times are exact.
const DT: f64 = 1.0 / 1024.0;
const T_END: f64 = 0.5;
const TOLERANCE: f64 = 1e-6;

/// Every example, then the model of names the export must change.
fn examples() -> Vec<String> {
    let mut names = example_names();
    names.push(NAMES_MODEL.to_string());
    // The constrained examples: λ solved inside rhs (spec §3.8).
    for model in CONSTRAINED_MODELS {
        names.push(model.to_string());
    }
    names
}

/// The examples with constraints (in examples/constraints/).
const CONSTRAINED_MODELS: [&str; 4] = [
    "constraints/cartesian_pendulum.vib",
    "constraints/bead_on_hoop.vib",
    "constraints/block_and_bob.vib",
    "constraints/rolling_disk_constrained.vib",
];

/// Models beside the harnesses rather than in examples/.
const NAMES_MODEL: &str = "names.vib";

fn model_path(name: &str) -> PathBuf {
    if name == NAMES_MODEL {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/cli/export_harness")
            .join(name)
    } else {
        example(name)
    }
}

/// A file stem for a model's exported source (`constraints/x.vib` → `constraints_x`).
fn stem_of(name: &str) -> String {
    name.trim_end_matches(".vib").replace('/', "_")
}

fn work_dir(language: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("export_run_{language}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    dir
}

/// `vib export EXAMPLE --lang LANG --output PATH`.
fn export(name: &str, language: &str, path: &Path) {
    let output = vib()
        .arg("export")
        .arg(model_path(name))
        .args(["--lang", language, "--output"])
        .arg(path)
        .output()
        .unwrap_or_else(|e| panic!("cannot run vib: {e}"));
    assert!(
        output.status.success(),
        "vib export {name} --lang {language} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Runs a tool, failing clearly when it is not installed.
fn run_tool(program: &str, args: &[&std::ffi::OsStr]) -> String {
    let output = Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!("`{program}` is needed to test the exported code and could not be run: {e}")
        });
    assert!(
        output.status.success(),
        "{program} {args:?} failed:\n{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn parse_rows(text: &str) -> Vec<Vec<f64>> {
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("not a number {v:?} in {l:?}: {e}"))
                })
                .collect()
        })
        .collect()
}

/// Rows `t, state…, T, V` of the reference integration, computed once per
/// model for all three languages (the tests run in parallel; a model two
/// tests reach at once is integrated twice, with the same result).
fn reference(name: &str) -> Arc<Rows> {
    static DONE: OnceLock<Mutex<HashMap<String, Arc<Rows>>>> = OnceLock::new();
    let done = DONE.get_or_init(Default::default);
    let cached = done
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .get(name)
        .cloned();
    if let Some(rows) = cached {
        return rows;
    }
    let rows = Arc::new(integrate_reference(name));
    done.lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
        .insert(name.to_string(), Arc::clone(&rows));
    rows
}

type Rows = Vec<Vec<f64>>;

fn integrate_reference(name: &str) -> Rows {
    let source = std::fs::read_to_string(model_path(name))
        .unwrap_or_else(|e| panic!("cannot read {name}: {e}"));
    let model = vib::model::check_source(&source, &[])
        .unwrap_or_else(|e| panic!("{name} does not check: {e:?}"));
    let derived = vib::mechanics::derive(&model).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut system = vib::mechanics::CompiledSystem::new(&derived, &model)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    if system.has_friction() {
        let options = vib::numeric::Options {
            method: vib::numeric::Method::Rk4,
            dt: Some(DT),
            t_end: T_END,
            ..vib::numeric::Options::new(T_END)
        };
        let y0 = system.initial_state();
        let mut states = Vec::new();
        vib::numeric::integrate(&mut system, 0.0, &y0, &options, &mut |t, y| {
            states.push((t, y.to_vec()))
        })
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        return states
            .into_iter()
            .map(|(t, y)| {
                let (kinetic, potential) = system.energy(t, &y);
                let mut row = vec![t];
                row.extend(y);
                row.extend([kinetic, potential]);
                row
            })
            .collect();
    }
    let output = vib()
        .arg("simulate")
        .arg(model_path(name))
        .args([
            "--method",
            "rk4",
            "--dt",
            &format!("{DT}"),
            "--t-end",
            &format!("{T_END}"),
        ])
        .output()
        .unwrap_or_else(|e| panic!("cannot run vib: {e}"));
    assert!(
        output.status.success(),
        "vib simulate {name} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let csv = String::from_utf8_lossy(&output.stdout);
    // Columns: t, state…, the multipliers λ_NAME of a constrained model
    // (not part of the exported state), kinetic, potential, energy.
    let multipliers: Vec<usize> = csv
        .lines()
        .next()
        .unwrap_or_default()
        .split(',')
        .enumerate()
        .filter(|(_, h)| h.starts_with("λ_"))
        .map(|(i, _)| i)
        .collect();
    parse_rows(csv.lines().skip(1).collect::<Vec<_>>().join("\n").as_str())
        .into_iter()
        .map(|row| {
            let mut row: Vec<f64> = row
                .into_iter()
                .enumerate()
                .filter(|(i, _)| !multipliers.contains(i))
                .map(|(_, v)| v)
                .collect();
            row.pop();
            row
        })
        .collect()
}

fn compare(name: &str, language: &str, exported: &[Vec<f64>]) {
    let expected = reference(name);
    assert_eq!(
        exported.len(),
        expected.len(),
        "{name} ({language}): {} rows, vib gives {}",
        exported.len(),
        expected.len()
    );
    for (row, (mine, theirs)) in exported.iter().zip(expected.iter()).enumerate() {
        assert_eq!(
            mine.len(),
            theirs.len(),
            "{name} ({language}) row {row}: columns"
        );
        for (column, (a, b)) in mine.iter().zip(theirs).enumerate() {
            let scale = 1f64.max(a.abs()).max(b.abs());
            assert!(
                (a - b).abs() <= TOLERANCE * scale,
                "{name} ({language}) row {row} column {column}: exported {a}, vib {b}"
            );
        }
    }
}

fn sections(text: &str) -> Vec<(String, Vec<Vec<f64>>)> {
    let mut out: Vec<(String, String)> = Vec::new();
    for line in text.lines() {
        if let Some(name) = line.strip_prefix("== ") {
            out.push((name.to_string(), String::new()));
        } else if let Some(last) = out.last_mut() {
            last.1.push_str(line);
            last.1.push('\n');
        }
    }
    out.into_iter().map(|(n, t)| (n, parse_rows(&t))).collect()
}

#[test]
fn exported_c_matches_vib_simulate_on_every_example() {
    let dir = work_dir("c");
    let harness = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cli/export_harness/harness.c");
    for name in examples() {
        let stem = &stem_of(&name);
        let source = dir.join(format!("{stem}.c"));
        export(&name, "c", &source);
        let binary = dir.join(stem);
        let define = format!("-DMODEL=\"{}\"", source.display());
        // A model with t in T or V exports vib_energy(..., t).
        let exported = std::fs::read_to_string(&source).unwrap_or_default();
        let energy_takes_t = if exported.contains("double *V, double t)") {
            "-DVIB_ENERGY_TAKES_T"
        } else {
            "-DVIB_ENERGY_FREE_OF_T"
        };
        run_tool(
            "cc",
            &[
                "-std=c99".as_ref(),
                energy_takes_t.as_ref(),
                "-Wall".as_ref(),
                "-Wextra".as_ref(),
                "-Werror".as_ref(),
                "-O2".as_ref(),
                define.as_ref(),
                harness.as_os_str(),
                "-o".as_ref(),
                binary.as_os_str(),
                "-lm".as_ref(),
            ],
        );
        let text = run_tool(
            binary.to_str().unwrap_or_default(),
            &[format!("{DT}").as_ref(), format!("{T_END}").as_ref()],
        );
        compare(&name, "c", &parse_rows(&text));
    }
}

#[test]
fn exported_python_matches_vib_simulate_on_every_example() {
    let dir = work_dir("python");
    let harness = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cli/export_harness/harness.py");
    let names = examples();
    let mut args: Vec<std::ffi::OsString> = vec![
        "-I".into(),
        harness.into_os_string(),
        format!("{DT}").into(),
        format!("{T_END}").into(),
    ];
    for name in &names {
        let path = dir.join(format!("{}.py", stem_of(name)));
        export(name, "python", &path);
        args.push(path.into_os_string());
    }
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|a| a.as_os_str()).collect();
    let text = run_tool("python3", &refs);
    let runs = sections(&text);
    assert_eq!(runs.len(), names.len(), "one run per example");
    for (name, (_, rows)) in names.iter().zip(&runs) {
        compare(name, "python", rows);
    }
}

#[test]
fn exported_rust_matches_vib_simulate_on_every_example() {
    let dir = work_dir("rust");
    let names = examples();
    let mut main =
        String::from("//! RK4 over every exported example, as vib's fixed-step RK4.\n\n");
    let modules: Vec<String> = names.iter().map(|n| format!("ex_{}", stem_of(n))).collect();
    for (name, module) in names.iter().zip(&modules) {
        export(name, "rust", &dir.join(format!("{module}.rs")));
        main.push_str(&format!("#[path = \"{module}.rs\"]\nmod {module};\n"));
    }
    main.push_str(
        r#"
macro_rules! run {
    ($m:ident, $dt:expr, $t_end:expr, $energy:expr) => {{
        println!("== {}", stringify!($m));
        let p = $m::Params::default();
        let mut y = $m::initial_state().to_vec();
        let size = $m::STATE_SIZE;
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; size], vec![0.0; size], vec![0.0; size], vec![0.0; size]);
        let steps = ($t_end / $dt + 0.5) as usize;
        for step in 0..=steps {
            let t = step as f64 * $dt;
            let (kinetic, potential) = $energy(&y, &p, t);
            let mut row = vec![t];
            row.extend(y.iter().copied());
            row.extend([kinetic, potential]);
            let texts: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
            println!("{}", texts.join(","));
            if step == steps {
                break;
            }
            $m::rhs(t, &y, &mut k1, &p);
            let stage: Vec<f64> = y.iter().zip(&k1).map(|(a, b)| a + 0.5 * $dt * b).collect();
            $m::rhs(t + 0.5 * $dt, &stage, &mut k2, &p);
            let stage: Vec<f64> = y.iter().zip(&k2).map(|(a, b)| a + 0.5 * $dt * b).collect();
            $m::rhs(t + 0.5 * $dt, &stage, &mut k3, &p);
            let stage: Vec<f64> = y.iter().zip(&k3).map(|(a, b)| a + $dt * b).collect();
            $m::rhs(t + $dt, &stage, &mut k4, &p);
            for i in 0..size {
                y[i] += $dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }};
}

fn main() {
    let args: Vec<f64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let (dt, t_end) = (args[0], args[1]);
"#,
    );
    for module in &modules {
        // A model with t in T or V exports energy(state, p, t).
        let exported =
            std::fs::read_to_string(dir.join(format!("{module}.rs"))).unwrap_or_default();
        let energy = if exported.contains("p: &Params, t: f64) -> (f64, f64)") {
            format!("|y: &[f64], p: &{module}::Params, t: f64| {module}::energy(y, p, t)")
        } else {
            format!("|y: &[f64], p: &{module}::Params, _t: f64| {module}::energy(y, p)")
        };
        main.push_str(&format!("    run!({module}, dt, t_end, {energy});\n"));
    }
    main.push_str("}\n");
    let main_path = dir.join("main.rs");
    std::fs::write(&main_path, main).unwrap_or_else(|e| panic!("cannot write main.rs: {e}"));
    let binary = dir.join("harness");
    run_tool(
        "rustc",
        &[
            "--edition".as_ref(),
            "2021".as_ref(),
            "-D".as_ref(),
            "warnings".as_ref(),
            // Unoptimised: overflow and debug checks on, and 2 s to build
            // instead of 7 s; 512 steps of 42 models run in 0.1 s either way.
            main_path.as_os_str(),
            "-o".as_ref(),
            binary.as_os_str(),
        ],
    );
    let text = run_tool(
        binary.to_str().unwrap_or_default(),
        &[format!("{DT}").as_ref(), format!("{T_END}").as_ref()],
    );
    let runs = sections(&text);
    assert_eq!(runs.len(), names.len(), "one run per example");
    for (name, (_, rows)) in names.iter().zip(&runs) {
        compare(name, "rust", rows);
    }
}
