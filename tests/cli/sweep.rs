//! `vib sweep` against closed forms: the rotating frame's √(k/m) ± W, the
//! critical damping c = 2√(km) and the stability change at c = 0 (snapped
//! exactly), the Jeffcott rotor's threshold ω_n(1 + c/c_i), branch labels
//! through a pitchfork (a bead on a turning hoop), a failing value as a row
//! with its reason, and the plot's structure (two panels, legend right of
//! the data, a marker per sample, the 1× line of a Campbell diagram).

use crate::common::{example_model, run_vib, scratch_file, value, vib_json};

use serde_json::Value;

fn array(value: &Value) -> Vec<Value> {
    value.as_array().cloned().unwrap_or_default()
}

fn number(value: &Value) -> f64 {
    value
        .as_f64()
        .unwrap_or_else(|| panic!("not a number: {value}"))
}

fn transitions(json: &Value, kind: &str) -> Vec<Value> {
    array(&json["transitions"])
        .into_iter()
        .filter(|t| t["kind"] == kind)
        .collect()
}

#[test]
fn rotating_frame_frequencies_are_sqrt_k_over_m_plus_and_minus_w() {
    let model = example_model("rotating_frame.vib", &[]);
    let omega0 = (value(&model, "k") / value(&model, "m")).sqrt();
    let json = vib_json(&[
        "sweep",
        "examples/rotating_frame.vib",
        "--param",
        "W=0:8:0.5",
        "--json",
    ]);
    let rows = array(&json["rows"]);
    assert_eq!(rows.len(), 17);
    for row in &rows {
        let w = number(&row["value"]);
        let equilibria = array(&row["equilibria"]);
        assert_eq!(equilibria.len(), 1, "W = {w}");
        let e = &equilibria[0];
        assert_eq!(
            e["branch"], "x = 0, y = 0",
            "one branch, labelled by position"
        );
        if (w - omega0).abs() < 1e-12 {
            continue; // a rigid-body mode: undetermined
        }
        let mut omegas: Vec<f64> = array(&e["modes"])
            .iter()
            .map(|m| number(&m["omega_n"]))
            .collect();
        omegas.sort_by(f64::total_cmp);
        let mut expected = [(omega0 - w).abs(), omega0 + w];
        expected.sort_by(f64::total_cmp);
        assert_eq!(omegas.len(), 2, "W = {w}");
        for (got, want) in omegas.iter().zip(expected) {
            assert!(
                (got - want).abs() < 1e-9 * omega0,
                "W = {w}: {got} vs {want}"
            );
        }
        assert_eq!(
            e["stability"], "stable",
            "W = {w}: gyroscopically stable above √(k/m)"
        );
        if w > 0.0 {
            for mode in array(&e["modes"]) {
                assert!(
                    mode["whirl"].is_string(),
                    "W = {w}: a whirl per complex mode"
                );
            }
        }
    }
    // The only changes: into and out of the rigid-body point W = √(k/m).
    let changes = transitions(&json, "stability");
    assert_eq!(changes.len(), 2, "{changes:?}");
    for change in &changes {
        assert!((number(&change["value"]) - omega0).abs() < 1e-6, "{change}");
    }
}

#[test]
fn critical_damping_is_snapped_to_two_sqrt_k_m_and_stability_to_c_zero() {
    // k = 200 N/m, m = 100 kg: c_cr = 2√(km) = 282.84… N·s/m.
    let json = vib_json(&[
        "--set",
        "k=200",
        "sweep",
        "examples/overdamped.vib",
        "--param",
        "c=-150:650:100",
        "--json",
    ]);
    let critical = 2.0 * (200.0_f64 * 100.0).sqrt();
    let damping = transitions(&json, "damping");
    let to_over: Vec<&Value> = damping
        .iter()
        .filter(|t| t["from"] == "underdamped" && t["to"] == "overdamped")
        .collect();
    assert_eq!(to_over.len(), 1, "{damping:?}");
    let found = number(&to_over[0]["value"]);
    assert!(
        (found - critical).abs() <= 2.0 * f64::EPSILON * critical,
        "{found} vs 2√(km) = {critical}"
    );
    assert_eq!(to_over[0]["bracket"], serde_json::json!([250.0, 350.0]));
    let keys: Vec<&String> = to_over[0]
        .as_object()
        .map(|o| o.keys().collect())
        .unwrap_or_default();
    assert_eq!(keys, ["point", "from", "to", "value", "bracket", "kind"]);

    let stability = transitions(&json, "stability");
    assert_eq!(stability.len(), 1, "{stability:?}");
    assert_eq!(stability[0]["from"], "unstable_flutter");
    assert_eq!(stability[0]["to"], "asymptotically_stable");
    assert_eq!(number(&stability[0]["value"]), 0.0, "exactly c = 0");
    // ζ changes sign at c = 0 too: negatively damped → underdamped.
    assert!(damping.iter().any(|t| t["from"] == "negatively_damped"
        && t["to"] == "underdamped"
        && number(&t["value"]) == 0.0));

    let (status, text, _) = run_vib(&[
        "--set",
        "k=200",
        "sweep",
        "examples/overdamped.vib",
        "--param",
        "c=-150:650:100",
    ]);
    assert_eq!(status, 0);
    assert!(
        text.contains(
            "x = 0: damping of mode 1 underdamped -> overdamped at c = 282.84 N*s/m (exact: c^2 - 4*m*k = 0)"
        ),
        "{text}"
    );
    assert!(
        text.contains("x = 0: stability unstable_flutter -> asymptotically_stable at c = 0 N*s/m (exact: c = 0)"),
        "{text}"
    );
}

#[test]
fn jeffcott_rotor_whirls_unstably_above_omega_n_times_one_plus_c_over_ci() {
    let model = example_model("jeffcott_rotor.vib", &[]);
    let (m, k, c, ci) = (
        value(&model, "m"),
        value(&model, "k"),
        value(&model, "c"),
        value(&model, "ci"),
    );
    let threshold = (k / m).sqrt() * (1.0 + c / ci);
    let json = vib_json(&[
        "sweep",
        "examples/jeffcott_rotor.vib",
        "--param",
        "W=0:24:2",
        "--json",
    ]);
    let changes = transitions(&json, "stability");
    let flutter: Vec<&Value> = changes
        .iter()
        .filter(|t| t["to"] == "unstable_flutter")
        .collect();
    assert_eq!(flutter.len(), 1, "{changes:?}");
    assert_eq!(flutter[0]["from"], "asymptotically_stable");
    let found = number(&flutter[0]["value"]);
    assert!(
        (found - threshold).abs() < 1e-6 * threshold,
        "{found} vs ω_n(1 + c/ci) = {threshold}"
    );
    assert_eq!(flutter[0]["bracket"], serde_json::json!([14.0, 16.0]));
}

/// A bead on a hoop of radius R turning at W about its vertical diameter:
/// θ = 0 is stable below W = √(g/R) and a pitchfork of θ = ±acos(g/(R W²))
/// appears above it.
const HOOP: &str = "model \"Bead on a turning hoop\"
param m = 0.1 kg
param R = 0.5 m
param g = 9.81 m/s^2
param W = 1 rad/s
coord θ rad in [-3, 3]
kinetic 1/2*m*R^2*(θ'^2 + W^2*sin(θ)^2)
potential -m*g*R*cos(θ)
";

#[test]
fn a_pitchfork_keeps_every_branch_label() {
    let path = scratch_file("sweep-hoop", "hoop.vib", HOOP);
    let file = path.display().to_string();
    let critical = (9.81_f64 / 0.5).sqrt();
    let json = vib_json(&["sweep", &file, "--param", "W=2:8:0.5", "--json"]);
    let mut labels: Vec<String> = Vec::new();
    for row in array(&json["rows"]) {
        let w = number(&row["value"]);
        let equilibria = array(&row["equilibria"]);
        let expected = if w > critical { 3 } else { 1 };
        assert_eq!(equilibria.len(), expected, "W = {w}");
        for e in &equilibria {
            let label = e["branch"].as_str().unwrap_or_default().to_string();
            let theta = number(&e["point"]["θ"]);
            if theta == 0.0 {
                assert_eq!(label, "θ = 0", "W = {w}");
            } else {
                let expected_theta = (9.81 / (0.5 * w * w)).acos();
                assert!(
                    (theta.abs() - expected_theta).abs() < 1e-9,
                    "W = {w}: θ = {theta}"
                );
                assert!(label.starts_with("θ = "), "{label}");
                assert_eq!(
                    label.starts_with("θ = -"),
                    theta < 0.0,
                    "{label} at θ = {theta}"
                );
            }
            if !labels.contains(&label) {
                labels.push(label);
            }
        }
    }
    assert_eq!(
        labels.len(),
        3,
        "three branches, each keeping its label: {labels:?}"
    );
    let changes = transitions(&json, "stability");
    let centre: Vec<&Value> = changes.iter().filter(|t| t["point"]["θ"] == 0.0).collect();
    assert_eq!(centre.len(), 1, "{changes:?}");
    assert_eq!(centre[0]["from"], "stable");
    assert_eq!(centre[0]["to"], "unstable_divergent");
    let found = number(&centre[0]["value"]);
    assert!(
        (found - critical).abs() <= 4.0 * f64::EPSILON * critical,
        "{found} vs √(g/R) = {critical}"
    );
}

#[test]
fn a_value_where_the_analysis_fails_is_a_row_with_its_reason() {
    let source = "model \"Spring of length 1/(a - 2)\"
param m = 1 kg
param a = 1
param k0 = 100 N/m
let k = k0/(a - 2)
coord x m
kinetic 1/2*m*x'^2
potential 1/2*k*x^2
";
    let path = scratch_file("sweep-failing", "failing.vib", source);
    let file = path.display().to_string();
    let json = vib_json(&["sweep", &file, "--param", "a=0:4:1", "--json"]);
    let rows = array(&json["rows"]);
    assert_eq!(rows.len(), 5, "the sweep goes on past a = 2");
    let failed: Vec<&Value> = rows.iter().filter(|r| r["error"].is_string()).collect();
    assert_eq!(failed.len(), 1, "{rows:?}");
    assert_eq!(number(&failed[0]["value"]), 2.0);
    assert_eq!(failed[0]["equilibria"], serde_json::json!([]));
    for row in rows.iter().filter(|r| number(&r["value"]) > 2.0) {
        assert_eq!(array(&row["equilibria"]).len(), 1);
    }
    let (status, text, stderr) = run_vib(&["sweep", &file, "--param", "a=0:4:1"]);
    assert_eq!(status, 0, "{stderr}");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("2 "))
        .unwrap_or_default();
    assert!(line.contains("(analysis failed: "), "{text}");
}

#[test]
fn an_unknown_or_mistyped_parameter_names_the_param_flag() {
    let (status, _, stderr) = run_vib(&["sweep", "examples/overdamped.vib", "--param", "cc=1:2:1"]);
    assert_eq!(status, 2);
    assert!(
        stderr.contains("--param cc=1:2:1: 'cc' is not a parameter"),
        "{stderr}"
    );
    assert!(stderr.contains("did you mean 'c'?"), "{stderr}");
    let (status, _, stderr) =
        run_vib(&["sweep", "examples/overdamped.vib", "--param", "c=1s:2s:1s"]);
    assert_eq!(status, 2);
    assert!(
        stderr.starts_with("error: --param c=1s:2s:1s: 'c' is "),
        "{stderr}"
    );
    assert!(!stderr.contains("--set"), "{stderr}");
}

/// The numbers of attribute `name` in every `<TAG ...>` element.
fn attributes(svg: &str, tag: &str, name: &str) -> Vec<f64> {
    let open = format!("<{tag} ");
    let key = format!(" {name}=\"");
    svg.split(&open)
        .skip(1)
        .filter_map(|element| {
            let head = format!(" {}", element.split('>').next()?);
            let start = head.find(&key)? + key.len();
            let rest = head.get(start..)?;
            rest.split('"').next()?.parse().ok()
        })
        .collect()
}

#[test]
fn the_campbell_plot_has_two_panels_markers_and_the_legend_outside_the_data() {
    let path = scratch_file("sweep-plot", "placeholder", "");
    let svg_path = path.with_file_name("campbell.svg");
    let svg_text = svg_path.display().to_string();
    let (status, _, stderr) = run_vib(&[
        "sweep",
        "examples/rotating_frame.vib",
        "--param",
        "W=0:8:1",
        "--plot",
        &svg_text,
    ]);
    assert_eq!(status, 0, "{stderr}");
    let svg = std::fs::read_to_string(&svg_path).unwrap_or_default();
    // Drawn at the displayed size, the curves and markers at sub-pixel
    // precision (report::plot::curve).
    assert!(
        svg.contains("width=\"960\" height=\"680\" viewBox=\"0 0 960 680\""),
        "{}",
        &svg[..200.min(svg.len())]
    );
    for label in [
        "ωn [rad/s]",
        "ζ [-]",
        "W [rad/s]",
        "Campbell diagram",
        "forward whirl",
        "backward whirl",
        "1× line",
    ] {
        assert!(svg.contains(label), "no {label}");
    }
    assert!(!svg.contains("ω_n"), "a literal underscore");
    // A marker per mode per sample on each panel: 8 values × 2 modes + 1
    // (the rigid-body point has one mode), times two panels; plus legend.
    let circles = attributes(&svg, "circle", "cx");
    assert!(circles.len() >= 2 * 17, "{} markers", circles.len());
    // The legend's labels sit right of every data marker.
    let rightmost_marker = circles.iter().copied().fold(f64::MIN, f64::max);
    let texts: Vec<(f64, &str)> = svg
        .split("<text ")
        .skip(1)
        .filter_map(|t| {
            let x = attributes(&format!("<text {t}"), "text", "x")
                .first()
                .copied()?;
            let body = t.split('>').nth(1)?.split('<').next()?;
            Some((x, body))
        })
        .collect();
    let legend: Vec<&(f64, &str)> = texts
        .iter()
        .filter(|(_, body)| body.contains("mode"))
        .collect();
    assert_eq!(legend.len(), 2, "one entry per branch and mode: {texts:?}");
    let data_right = 960.0 - 250.0;
    for (x, body) in legend {
        assert!(
            *x > data_right,
            "legend entry {body} at x = {x} is inside the data"
        );
        assert!(
            *x > rightmost_marker,
            "legend entry {body} left of a marker"
        );
    }
    // The backward whirl is dashed, the forward whirl solid.
    let curves: Vec<&str> = svg.split("<path class=\"curve\"").skip(1).collect();
    let dashed = curves
        .iter()
        .filter(|c| c.contains("stroke-dasharray=\"6,4\""))
        .count();
    assert!(dashed >= 2, "{dashed} dashed backward curves");
    assert!(curves.len() > dashed, "no solid forward curve");
}
