//! `vib sweep` and `vib identify` end to end: sweeps against closed forms
//! (the wing pod's ω_n = √(3EI/(m l³)), the inverted pendulum's stability
//! change at k = m g / l), units on `--param`, usage errors, identification
//! of decays generated from the closed form (clean and noisy), malformed
//! CSVs, the `--model` comparison, and snapshots of the text reports.

use crate::common::{example_model, example_source, vib};

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::Value;
use vib::analysis::Stability;
use vib::analysis::sweep::{SweepParameter, TransitionState, sweep};
use vib::model::Model;

/// A parameter's SI value from the checked model.
fn param(model: &Model, name: &str) -> f64 {
    match model.params.iter().find(|p| p.name == name) {
        Some(p) => p.value,
        None => panic!("no parameter {name}"),
    }
}

/// Runs vib with `args` (relative paths from the crate root); returns
/// (status, stdout, stderr).
fn run(args: &[&str]) -> (i32, String, String) {
    let output = match vib()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
    {
        Ok(output) => output,
        Err(error) => panic!("vib did not run: {error}"),
    };
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

fn run_json(args: &[&str]) -> Value {
    let (status, stdout, stderr) = run(args);
    assert_eq!(status, 0, "vib {args:?} failed: {stderr}");
    match serde_json::from_str(&stdout) {
        Ok(value) => value,
        Err(error) => panic!("not JSON ({error}): {stdout}"),
    }
}

fn number(value: &Value) -> f64 {
    match value.as_f64() {
        Some(x) => x,
        None => panic!("not a number: {value}"),
    }
}

fn rows(json: &Value) -> Vec<Value> {
    json["rows"].as_array().cloned().unwrap_or_default()
}

fn assert_relative(actual: f64, expected: f64, tolerance: f64, what: &str) {
    let error = ((actual - expected) / expected).abs();
    assert!(
        error <= tolerance,
        "{what}: {actual} vs {expected} (relative error {error:e} > {tolerance:e})"
    );
}

#[test]
fn wing_pod_sweep_follows_the_cantilever_formula() {
    let model = example_model("wing_pod.vib", &[]);
    let (e, i, l) = (param(&model, "E"), param(&model, "I"), param(&model, "l"));
    let json = run_json(&[
        "sweep",
        "examples/wing_pod.vib",
        "--param",
        "m=10:1000:110",
        "--json",
    ]);
    assert_eq!(json["parameter"], "m");
    let rows = rows(&json);
    assert_eq!(rows.len(), 10, "10, 120, …, 1000");
    for (index, row) in rows.iter().enumerate() {
        let m = number(&row["value"]);
        assert_relative(m, 10.0 + 110.0 * index as f64, 1e-12, "swept value");
        let equilibria = row["equilibria"].as_array().cloned().unwrap_or_default();
        assert_eq!(equilibria.len(), 1, "one equilibrium at m = {m}");
        let omega = number(&equilibria[0]["modes"][0]["omega_n"]);
        let expected = (3.0 * e * i / (m * l.powi(3))).sqrt();
        assert_relative(omega, expected, 1e-9, &format!("ω_n at m = {m}"));
        assert_eq!(equilibria[0]["stability"], "stable");
    }
    assert_eq!(json["transitions"], Value::Array(Vec::new()));
}

#[test]
fn sweeping_a_length_recomputes_the_constant_let() {
    // k = 3EI/l³ is a let: each value must re-check the source.
    let model = example_model("wing_pod.vib", &[]);
    let (e, i, m) = (param(&model, "E"), param(&model, "I"), param(&model, "m"));
    let json = run_json(&[
        "sweep",
        "examples/wing_pod.vib",
        "--param",
        "l=1:3:0.5",
        "--json",
    ]);
    let rows = rows(&json);
    assert_eq!(rows.len(), 5);
    for row in &rows {
        let l = number(&row["value"]);
        let omega = number(&row["equilibria"][0]["modes"][0]["omega_n"]);
        let expected = (3.0 * e * i / (m * l.powi(3))).sqrt();
        assert_relative(omega, expected, 1e-9, &format!("ω_n at l = {l}"));
    }
}

/// The labels of the equilibrium θ = 0 at each row, with the row's k.
fn upright_labels(json: &Value) -> Vec<(f64, String)> {
    rows(json)
        .iter()
        .filter_map(|row| {
            let k = row["value"].as_f64()?;
            let upright = row["equilibria"]
                .as_array()?
                .iter()
                .find(|e| e["point"]["θ"].as_f64() == Some(0.0))?;
            Some((k, upright["stability"].as_str()?.to_string()))
        })
        .collect()
}

#[test]
fn inverted_pendulum_becomes_stable_at_m_g_over_l() {
    let model = example_model("inverted_pendulum.vib", &[]);
    let critical = param(&model, "m") * param(&model, "g") / param(&model, "l");
    let json = run_json(&[
        "sweep",
        "examples/inverted_pendulum.vib",
        "--param",
        "k=50:150:10",
        "--json",
    ]);
    let labels = upright_labels(&json);
    assert_eq!(labels.len(), 11, "θ = 0 is an equilibrium at every k");
    for (k, label) in &labels {
        let expected = if *k < critical {
            "unstable_divergent"
        } else {
            "stable"
        };
        assert_eq!(label, expected, "θ = 0 at k = {k}");
    }
    let transitions = json["transitions"].as_array().cloned().unwrap_or_default();
    let upright: Vec<&Value> = transitions
        .iter()
        .filter(|t| t["point"]["θ"].as_f64() == Some(0.0))
        .collect();
    assert_eq!(upright.len(), 1, "one change at θ = 0: {transitions:?}");
    assert_eq!(upright[0]["from"], "unstable_divergent");
    assert_eq!(upright[0]["to"], "stable");
    assert_relative(number(&upright[0]["value"]), critical, 1e-6, "crossing");
    assert_eq!(upright[0]["bracket"], serde_json::json!([90.0, 100.0]));

    let (status, text, _) = run(&[
        "sweep",
        "examples/inverted_pendulum.vib",
        "--param",
        "k=50:150:10",
    ]);
    assert_eq!(status, 0);
    assert!(
        text.contains("θ = 0: stability unstable_divergent -> stable at k = 98.1 N/m"),
        "{text}"
    );
}

#[test]
fn set_overrides_apply_at_every_sweep_value() {
    // With m doubled the crossing moves to 2 m g / l.
    let model = example_model("inverted_pendulum.vib", &[]);
    let critical = 20.0 * param(&model, "g") / param(&model, "l");
    let json = run_json(&[
        "--set",
        "m=20",
        "sweep",
        "examples/inverted_pendulum.vib",
        "--param",
        "k=150:250:25",
        "--json",
    ]);
    let transitions = json["transitions"].as_array().cloned().unwrap_or_default();
    let upright = transitions
        .iter()
        .find(|t| t["point"]["θ"].as_f64() == Some(0.0));
    match upright {
        Some(t) => assert_relative(number(&t["value"]), critical, 1e-6, "crossing"),
        None => panic!("no transition at θ = 0: {transitions:?}"),
    }
}

#[test]
fn library_sweep_reports_progress_and_the_crossing() {
    let source = example_source("inverted_pendulum.vib");
    let model = example_model("inverted_pendulum.vib", &[]);
    let critical = param(&model, "m") * param(&model, "g") / param(&model, "l");
    let parameter = SweepParameter {
        name: "k".to_string(),
        values: vec![60.0, 80.0, 100.0, 120.0],
        unit: Some("N/m".to_string()),
        text: "k=60:120:20".to_string(),
    };
    let calls = AtomicUsize::new(0);
    let result = sweep(&source, &[], &parameter, &|| {
        calls.fetch_add(1, Ordering::SeqCst);
    });
    let result = match result {
        Ok(result) => result,
        Err(error) => panic!("sweep failed: {error}"),
    };
    assert_eq!(calls.load(Ordering::SeqCst), 4);
    let values: Vec<f64> = result.rows.iter().map(|r| r.value).collect();
    assert_eq!(values, vec![60.0, 80.0, 100.0, 120.0]);
    let upright: Vec<_> = result
        .transitions
        .iter()
        .filter(|t| t.position == vec![0.0])
        .collect();
    assert_eq!(upright.len(), 1);
    assert_eq!(
        upright[0].from,
        TransitionState::Stability(Stability::UnstableDivergent)
    );
    assert_eq!(upright[0].to, TransitionState::Stability(Stability::Stable));
    assert_relative(upright[0].value, critical, 1e-6, "crossing");
    assert_eq!(result.value_text(upright[0].value), "98.1 N/m");

    let unknown = SweepParameter {
        name: "kk".to_string(),
        ..parameter
    };
    let error = sweep(&source, &[], &unknown, &|| {});
    assert!(
        matches!(&error, Err(vib::analysis::sweep::SweepError::Parameter(m)) if m.to_string().contains("did you mean 'k'")),
        "{error:?}"
    );
}

#[test]
fn units_on_the_sweep_are_converted() {
    let plain = run_json(&[
        "sweep",
        "examples/wing_pod.vib",
        "--param",
        "m=10:1000:110",
        "--json",
    ]);
    let kilograms = run_json(&[
        "sweep",
        "examples/wing_pod.vib",
        "--param",
        "m=10kg:1000kg:110kg",
        "--json",
    ]);
    assert_eq!(plain, kilograms);
    let grams = run_json(&[
        "sweep",
        "examples/wing_pod.vib",
        "--param",
        "m=10000g:1000000g:110000g",
        "--json",
    ]);
    let (plain_rows, gram_rows) = (rows(&plain), rows(&grams));
    assert_eq!(plain_rows.len(), gram_rows.len());
    for (a, b) in plain_rows.iter().zip(&gram_rows) {
        assert_relative(number(&b["value"]), number(&a["value"]), 1e-12, "m in g");
        let omega_a = number(&a["equilibria"][0]["modes"][0]["omega_n"]);
        let omega_b = number(&b["equilibria"][0]["modes"][0]["omega_n"]);
        assert_relative(omega_b, omega_a, 1e-12, "ω_n with m in g");
    }
}

#[test]
fn a_wrong_unit_or_an_unknown_parameter_is_a_usage_error() {
    let (status, stdout, stderr) = run(&[
        "sweep",
        "examples/wing_pod.vib",
        "--param",
        "m=10s:1000s:110s",
    ]);
    assert_eq!(status, 2, "{stderr}");
    assert!(stdout.is_empty());
    assert!(
        stderr.contains("--param m=10s:1000s:110s") && stderr.contains("'s'"),
        "{stderr}"
    );
    let (status, stdout, stderr) = run(&[
        "sweep",
        "examples/inverted_pendulum.vib",
        "--param",
        "kk=50:150:10",
    ]);
    assert_eq!(status, 2, "{stderr}");
    assert!(stdout.is_empty());
    assert!(
        stderr.contains("not a parameter") && stderr.contains("did you mean 'k'"),
        "{stderr}"
    );
}

#[test]
fn sweep_plot_is_written() {
    let dir = temp_dir("plot");
    let path = dir.join("omega.svg");
    let path_text = path.display().to_string();
    let (status, stdout, stderr) = run(&[
        "sweep",
        "examples/wing_pod.vib",
        "--param",
        "m=10:1000:110",
        "--plot",
        &path_text,
    ]);
    assert_eq!(status, 0, "{stderr}");
    assert!(stdout.contains("sweep of m over 10 values"));
    let svg = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(svg.contains("<svg") && svg.contains("</svg>"), "{svg}");
}

#[test]
fn sweep_text_snapshot() {
    let (status, stdout, stderr) = run(&[
        "sweep",
        "examples/inverted_pendulum.vib",
        "--param",
        "k=80:120:10",
    ]);
    assert_eq!(status, 0, "{stderr}");
    insta::assert_snapshot!("sweep_inverted_pendulum", stdout);
}

// ---------------------------------------------------------------- identify

/// A fresh directory under the target directory for this test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("sweep_identify_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(error) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {error}", dir.display());
    }
    dir
}

fn write(path: &Path, text: &str) {
    if let Err(error) = std::fs::write(path, text) {
        panic!("cannot write {}: {error}", path.display());
    }
}

/// A deterministic generator (Knuth's MMIX LCG), uniform in [-1, 1).
struct Lcg(u64);

impl Lcg {
    fn next_symmetric(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// CSV of x(t) = offset + A e^(−ζω_n t) cos(ω_d t) over `cycles` damped
/// periods, `per_cycle` samples a period, plus uniform noise of
/// `noise` × A.
fn decay_csv(zeta: f64, omega_n: f64, cycles: f64, per_cycle: usize, noise: f64) -> String {
    let amplitude = 0.01;
    let offset = 0.002;
    let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega_d;
    let dt = period / per_cycle as f64;
    let samples = (cycles * per_cycle as f64) as usize;
    let mut random = Lcg(42);
    let mut csv = String::from("t,x\n");
    for index in 0..=samples {
        let t = index as f64 * dt;
        let x = offset
            + amplitude * (-zeta * omega_n * t).exp() * (omega_d * t).cos()
            + noise * amplitude * random.next_symmetric();
        csv.push_str(&format!("{t:.9},{x:.12e}\n"));
    }
    csv
}

fn identify_json(path: &Path, extra: &[&str]) -> Value {
    let path_text = path.display().to_string();
    let mut args = vec!["identify", path_text.as_str(), "--json"];
    args.extend_from_slice(extra);
    run_json(&args)
}

#[test]
fn identify_recovers_a_clean_decay() {
    let (zeta, omega_n): (f64, f64) = (0.02, 2.0 * std::f64::consts::PI * 5.0);
    let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
    let dir = temp_dir("clean");
    let path = dir.join("decay.csv");
    write(&path, &decay_csv(zeta, omega_n, 12.0, 200, 0.0));
    let json = identify_json(&path, &[]);
    let keys: Vec<&str> = json
        .as_object()
        .map(|o| o.keys().map(String::as_str).take(6).collect())
        .unwrap_or_default();
    assert_eq!(
        keys,
        ["peaks", "delta", "zeta", "omega_d", "omega_n", "period"]
    );
    assert_relative(number(&json["zeta"]), zeta, 1e-3, "ζ");
    assert_relative(number(&json["omega_d"]), omega_d, 1e-3, "ω_d");
    assert_relative(number(&json["omega_n"]), omega_n, 1e-3, "ω_n");
    let delta = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
    assert_relative(number(&json["delta"]), delta, 1e-3, "δ");
    assert_relative(
        number(&json["period"]),
        2.0 * std::f64::consts::PI / omega_d,
        1e-3,
        "period",
    );
}

#[test]
fn identify_tolerates_one_percent_noise() {
    let (zeta, omega_n): (f64, f64) = (0.03, 20.0);
    let omega_d = omega_n * (1.0 - zeta * zeta).sqrt();
    let dir = temp_dir("noisy");
    let path = dir.join("noisy.csv");
    write(&path, &decay_csv(zeta, omega_n, 10.0, 100, 0.01));
    let json = identify_json(&path, &["--column", "x"]);
    assert_relative(number(&json["zeta"]), zeta, 0.05, "ζ with noise");
    assert_relative(number(&json["omega_d"]), omega_d, 0.005, "ω_d with noise");
}

#[test]
fn malformed_csvs_are_located_errors() {
    let dir = temp_dir("malformed");
    let cases: [(&str, &str, &str); 4] = [
        ("empty.csv", "", "empty.csv: error: the file is empty"),
        ("one_column.csv", "t\n0\n0.1\n", "one_column.csv:1: error:"),
        (
            "text.csv",
            "t,x\n0,1\n0.1,abc\n0.2,3\n",
            "text.csv:3: error: column 'x':",
        ),
        (
            "decreasing.csv",
            "t,x\n0,1\n0.1,2\n0.05,3\n",
            "decreasing.csv:4: error: column 't':",
        ),
    ];
    for (name, text, expected) in cases {
        let path = dir.join(name);
        write(&path, text);
        let path_text = path.display().to_string();
        let (status, stdout, stderr) = run(&["identify", &path_text]);
        assert_eq!(status, 1, "{name}: {stderr}");
        assert!(stdout.is_empty(), "{name}: {stdout}");
        assert!(stderr.contains(expected), "{name}: {stderr}");
    }
}

#[test]
fn identify_compares_with_the_model() {
    let model = example_model("damped_bolt.vib", &[]);
    let (m, k, c) = (param(&model, "m"), param(&model, "k"), param(&model, "c"));
    let omega_n = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let dir = temp_dir("model");
    let path = dir.join("bolt.csv");
    write(&path, &decay_csv(zeta, omega_n, 30.0, 100, 0.0));
    let json = identify_json(&path, &["--model", "examples/damped_bolt.vib"]);
    let keys: Vec<&str> = json
        .as_object()
        .map(|o| o.keys().map(String::as_str).collect())
        .unwrap_or_default();
    assert_eq!(keys.last(), Some(&"model"), "{keys:?}");
    let compared = &json["model"];
    assert_relative(number(&compared["omega_n"]), omega_n, 1e-9, "model ω_n");
    assert_relative(number(&compared["zeta"]), zeta, 1e-9, "model ζ");
    assert_relative(number(&json["zeta"]), number(&compared["zeta"]), 1e-2, "ζ");
    assert!(number(&compared["zeta_difference"]).abs() <= 1e-2);
    assert!(number(&compared["omega_n_difference"]).abs() <= 1e-3);

    let path_text = path.display().to_string();
    let (status, text, stderr) = run(&[
        "identify",
        &path_text,
        "--model",
        "examples/damped_bolt.vib",
    ]);
    assert_eq!(status, 0, "{stderr}");
    assert!(
        text.contains("compared with examples/damped_bolt.vib (equilibrium x = 0, mode 1)"),
        "{text}"
    );
}

#[test]
fn identify_text_snapshot() {
    let dir = temp_dir("snapshot");
    let path = dir.join("decay.csv");
    write(&path, &decay_csv(0.05, 10.0, 6.0, 50, 0.0));
    let path_text = path.display().to_string();
    let (status, stdout, stderr) = run(&["identify", &path_text]);
    assert_eq!(status, 0, "{stderr}");
    insta::assert_snapshot!("identify_clean_decay", stdout);
}

#[test]
fn the_example_measurement_matches_the_bolt_model() {
    // examples/data/bolt_decay.csv: the bolt's decay in mm with ±0.05 mm of noise.
    let model = example_model("damped_bolt.vib", &[]);
    let (m, k, c) = (param(&model, "m"), param(&model, "k"), param(&model, "c"));
    let omega_n = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let json = run_json(&[
        "identify",
        "examples/data/bolt_decay.csv",
        "--json",
        "--model",
        "examples/damped_bolt.vib",
    ]);
    assert_eq!(json["column"], "x_mm");
    assert_relative(number(&json["zeta"]), zeta, 0.05, "ζ");
    assert_relative(number(&json["omega_n"]), omega_n, 0.005, "ω_n");
    assert_relative(
        number(&json["model"]["omega_n"]),
        omega_n,
        1e-9,
        "model ω_n",
    );
}

/// `decay_csv` with its time column scaled by `per_second` and headed `header`.
fn decay_csv_headed(header: &str, per_second: f64) -> String {
    let csv = decay_csv(0.02, 2.0 * std::f64::consts::PI * 5.0, 12.0, 200, 0.0);
    let mut out = format!("{header},x\n");
    for line in csv.lines().skip(1) {
        let (t, x) = line.split_once(',').unwrap_or_default();
        let t: f64 = t.parse().unwrap_or(f64::NAN);
        out.push_str(&format!("{},{x}\n", t * per_second));
    }
    out
}

#[test]
fn a_time_column_headed_t_ms_is_read_in_milliseconds_not_as_209_s() {
    let dir = temp_dir("time_units");
    let seconds = dir.join("s.csv");
    write(&seconds, &decay_csv_headed("t", 1.0));
    let reference = number(&identify_json(&seconds, &[])["period"]);
    let omega_d = 2.0 * std::f64::consts::PI * 5.0 * (1.0f64 - 0.02 * 0.02).sqrt();
    assert_relative(
        reference,
        2.0 * std::f64::consts::PI / omega_d,
        1e-3,
        "period",
    );
    for (header, per_second, unit) in [
        ("t_ms", 1e3, "ms"),
        ("time [ms]", 1e3, "ms"),
        ("t (s)", 1.0, "s"),
        ("t (us)", 1e6, "us"),
        ("t/ms", 1e3, "ms"),
    ] {
        let path = dir.join("headed.csv");
        write(&path, &decay_csv_headed(header, per_second));
        let json = identify_json(&path, &[]);
        assert_relative(number(&json["period"]), reference, 1e-9, header);
        assert_eq!(json["time_unit"], unit, "{header}");
    }
    let path = dir.join("bad_unit.csv");
    write(&path, &decay_csv_headed("t [m]", 1.0));
    let path_text = path.display().to_string();
    let (status, _, stderr) = run(&["identify", &path_text]);
    assert_eq!(status, 1);
    assert!(stderr.contains("'m' is not a time unit"), "{stderr}");
}

#[test]
fn the_bolt_decay_is_viscous_and_the_dry_friction_decay_is_coulomb_with_f_over_k() {
    let bolt = run_json(&["identify", "examples/data/bolt_decay.csv", "--json"]);
    assert_eq!(bolt["verdict"], "viscous");
    assert!(bolt["drop_per_cycle"].is_null() && bolt["friction_per_stiffness"].is_null());
    // examples/data/coulomb_decay.csv: examples/coulomb.vib with mu = 0.01,
    // time in ms. Friction force over stiffness: F/k = μ m g / k.
    let model = example_model("coulomb.vib", &["mu=0.01"]);
    let f_over_k =
        param(&model, "mu") * param(&model, "m") * param(&model, "g") / param(&model, "k");
    let dry = run_json(&["identify", "examples/data/coulomb_decay.csv", "--json"]);
    assert_eq!(dry["verdict"], "coulomb");
    assert_eq!(dry["time_unit"], "ms");
    assert_relative(
        number(&dry["friction_per_stiffness"]),
        f_over_k,
        1e-3,
        "F/k",
    );
    assert_relative(number(&dry["drop_per_cycle"]), 4.0 * f_over_k, 1e-3, "drop");
    let omega = (param(&model, "k") / param(&model, "m")).sqrt();
    assert_relative(number(&dry["omega_n"]), omega, 1e-3, "ω_n");
    let (status, text, _) = run(&["identify", "examples/data/coulomb_decay.csv"]);
    assert_eq!(status, 0);
    assert!(text.contains("verdict: Coulomb friction"), "{text}");
    assert!(text.contains("F/k = drop/4 = 0.00098"), "{text}");
    assert!(
        !text.contains("damping ratio ζ ="),
        "ζ presented on a Coulomb record: {text}"
    );
    // Too little decay to tell a line from an exponential.
    let dir = temp_dir("unclear");
    let path = dir.join("slow.csv");
    write(&path, &decay_csv(0.0005, 10.0, 6.0, 100, 0.0));
    assert_eq!(identify_json(&path, &[])["verdict"], "unclear");
}

#[test]
fn a_semicolon_separated_csv_is_told_so() {
    let dir = temp_dir("semicolon");
    let path = dir.join("excel.csv");
    write(&path, "t;x\n0;1,5\n0,1;1,2\n");
    let path_text = path.display().to_string();
    let (status, _, stderr) = run(&["identify", &path_text]);
    assert_eq!(status, 1);
    assert!(stderr.contains("the file looks ';'-separated"), "{stderr}");
}
