//! `vib eom` on every example (text, LaTeX, JSON, `--steps`) as reviewed
//! insta snapshots, and the textbook forms of the course asserted exactly.

use crate::common::{example, vib};

use std::path::Path;

/// Runs `vib eom FILE ARGS...`, asserts success and an empty stderr, returns stdout.
fn eom(path: &Path, args: &[&str]) -> String {
    let output = vib()
        .arg("eom")
        .arg(path)
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"));
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(
        output.status.success(),
        "vib eom {} {args:?} failed: {stderr}",
        path.display()
    );
    assert_eq!(stderr, "", "vib eom {} {args:?} warned", path.display());
    stdout
}

fn equations(name: &str) -> Vec<String> {
    eom(&example(name), &[])
        .lines()
        .map(str::to_string)
        .collect()
}

#[test]
fn eom_text_of_every_example() {
    insta::glob!("../../examples", "*.vib", |path| {
        insta::assert_snapshot!(eom(path, &[]));
    });
}

#[test]
fn eom_latex_of_every_example() {
    insta::glob!("../../examples", "*.vib", |path| {
        insta::assert_snapshot!(eom(path, &["--format", "latex"]));
    });
}

#[test]
fn eom_json_of_every_example() {
    insta::glob!("../../examples", "*.vib", |path| {
        let text = eom(path, &["--format", "json"]);
        let json: serde_json::Value = serde_json::from_str(&text)
            .unwrap_or_else(|error| panic!("{}: not JSON: {error}", path.display()));
        let keys: Vec<&String> = json
            .as_object()
            .map(|o| o.keys().collect())
            .unwrap_or_default();
        assert_eq!(
            keys,
            [
                "coordinates",
                "kinetic",
                "potential",
                "dissipation",
                "equations"
            ]
        );
        // The JSON equations are the text ones.
        let text_equations: Vec<String> = eom(path, &[]).lines().map(str::to_string).collect();
        assert_eq!(json["equations"], serde_json::json!(text_equations));
        insta::assert_snapshot!(text);
    });
}

#[test]
fn eom_steps_of_every_example() {
    insta::glob!("../../examples", "*.vib", |path| {
        insta::assert_snapshot!(eom(path, &["--steps"]));
    });
}

#[test]
fn textbook_forms_are_printed_exactly() {
    let cases = [
        ("rolling_disk.vib", "(J + m*r^2)*θ'' + k*r^2*θ = 0"),
        ("massive_spring.vib", "(m + m_s/3)*x'' + k*x = 0"),
        ("pendulum.vib", "m*l^2*θ'' + m*g*l*sin(θ) = 0"),
        ("damped_bolt.vib", "m*x'' + c*x' + k*x = 0"),
        ("bolt.vib", "m*x'' + k*x = 0"),
        ("ode_1_9.vib", "3*x'' + x' + 2*x = 0"),
        ("softening_spring.vib", "x'' + x - β^2*x^3 = 0"),
        ("springs_parallel.vib", "m*x'' + (k1 + k2)*x = 0"),
        ("shaft.vib", "J*θ'' + k*θ = 0"),
    ];
    for (file, expected) in cases {
        assert_eq!(equations(file), [expected], "{file}");
    }
}

#[test]
fn latex_uses_dot_notation() {
    let latex = eom(&example("pendulum.vib"), &["--format", "latex"]);
    assert_eq!(
        latex.trim_end(),
        r"m l^{2} \ddot{\theta} + m g l \sin\left(\theta\right) = 0"
    );
    let latex = eom(&example("damped_bolt.vib"), &["--format", "latex"]);
    assert!(
        latex.contains(r"\ddot{x}") && latex.contains(r"\dot{x}"),
        "{latex}"
    );
    assert!(!latex.contains('\''), "no primes in LaTeX: {latex}");
}

#[test]
fn double_pendulum_is_simplified_with_angle_differences() {
    let text = equations("double_pendulum.vib").join("\n");
    for squared in ["sin(θ1)^2", "cos(θ1)^2", "sin(θ2)^2", "cos(θ2)^2"] {
        assert!(!text.contains(squared), "{squared} left in:\n{text}");
    }
    assert!(text.contains("cos(θ1 - θ2)"), "{text}");
    assert!(text.contains("sin(θ1 - θ2)"), "{text}");
    // The textbook equations, each term once.
    assert_eq!(
        equations("double_pendulum.vib"),
        [
            "(m1 + m2)*l1^2*θ1'' + m2*l1*l2*cos(θ1 - θ2)*θ2'' + m2*l1*l2*sin(θ1 - θ2)*θ2'^2 \
             + (m1 + m2)*g*l1*sin(θ1) = 0",
            "m2*l1*l2*cos(θ1 - θ2)*θ1'' + m2*l2^2*θ2'' - m2*l1*l2*sin(θ1 - θ2)*θ1'^2 \
             + m2*g*l2*sin(θ2) = 0",
        ]
    );
}

#[test]
fn printed_equations_hold_no_trivial_forms() {
    // Spec §3.1: no `1*`, `+ -`, `0*` or `x^1`.
    let mut checked = 0;
    for path in crate::common::example_files() {
        for line in eom(&path, &[]).lines() {
            assert!(line.ends_with(" = 0"), "{}: {line}", path.display());
            let lhs = format!(" {}", line.trim_end_matches(" = 0"));
            for bad in [" 1*", "(1*", "+ -", "- -", " 0*", "^1 ", "^1*", "^1)"] {
                assert!(!lhs.contains(bad), "{}: '{bad}' in {line}", path.display());
            }
            assert!(!lhs.ends_with("^1"), "{}: {line}", path.display());
        }
        checked += 1;
    }
    assert!(checked >= 20);
}

#[test]
fn steps_show_the_energy_method_for_one_conservative_coordinate() {
    for file in [
        "pendulum.vib",
        "bolt.vib",
        "rolling_disk.vib",
        "massive_spring.vib",
    ] {
        let steps = eom(&example(file), &["--steps"]);
        assert!(steps.contains("Energy method"), "{file}:\n{steps}");
        assert!(steps.contains("d(T + V)/dt ="), "{file}:\n{steps}");
        assert!(steps.contains("they agree"), "{file}:\n{steps}");
        // The two sides printed are the same expression.
        let side = |marker: &str| {
            steps
                .lines()
                .find(|l| l.contains(marker) && !l.contains("they agree"))
                .and_then(|l| l.split_once(" = "))
                .map(|(_, rest)| rest.trim().to_string())
                .unwrap_or_else(|| panic!("{file}: no '{marker}' line:\n{steps}"))
        };
        assert_eq!(side("d(T + V)/dt"), side("'·(LHS)"), "{file}");
    }
    let pendulum = eom(&example("pendulum.vib"), &["--steps"]);
    assert!(
        pendulum.contains("m*l^2*θ'*θ'' + m*g*l*sin(θ)*θ'"),
        "{pendulum}"
    );
    // Not for damped or several-coordinate models.
    for file in ["damped_bolt.vib", "double_pendulum.vib", "coulomb.vib"] {
        let steps = eom(&example(file), &["--steps"]);
        assert!(!steps.contains("Energy method"), "{file}:\n{steps}");
    }
}
