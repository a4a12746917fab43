//! The `vib` command: every example checks, exit statuses 0/1/2, unreadable
//! files, invalid UTF-8 and `--set`.

use crate::common::{example, example_files, scratch_file, vib};

use predicates::prelude::*;
use std::path::PathBuf;

#[test]
fn every_example_passes_check() {
    let files = example_files();
    assert!(
        files.len() >= 20,
        "expected the course examples, found {}",
        files.len()
    );
    for file in files {
        vib().arg("check").arg(&file).assert().success().stdout(
            predicate::str::is_match(r"^ok: \d+ coordinates?, \d+ parameters?\n$")
                .unwrap_or_else(|e| panic!("{e}")),
        );
    }
}

#[test]
fn check_says_1_coordinate_not_1_coordinates() {
    vib()
        .arg("check")
        .arg(example("damped_bolt.vib"))
        .assert()
        .success()
        .stdout("ok: 1 coordinate, 3 parameters\n");
    vib()
        .arg("check")
        .arg(scratch_file(
            "check",
            "one.vib",
            "param m = 1 kg\ncoord x m\nkinetic 1/2*m*x'^2\n",
        ))
        .assert()
        .success()
        .stdout("ok: 1 coordinate, 1 parameter\n");
    vib()
        .arg("check")
        .arg(scratch_file(
            "check",
            "none.vib",
            "coord x\nkinetic 1/2*x'^2\n",
        ))
        .assert()
        .success()
        .stdout("ok: 1 coordinate, 0 parameters\n");
    vib()
        .arg("check")
        .arg(example("double_pendulum.vib"))
        .assert()
        .success()
        .stdout("ok: 2 coordinates, 5 parameters\n");
}

#[test]
fn a_model_error_exits_1_with_a_located_message() {
    let file = example("errors/names/unknown_name.vib");
    vib()
        .arg("check")
        .arg(&file)
        .assert()
        .code(1)
        .stdout("")
        .stderr(predicate::str::contains(format!(
            "{}:6:15: error: unknown name 'kk'",
            file.display()
        )))
        // 'k' is one letter: no did-you-mean (§4), the declaration instead.
        .stderr(predicate::str::contains(
            "declare it first: `param kk = … N/m`",
        ));
}

#[test]
fn usage_errors_exit_2() {
    vib().assert().code(2);
    vib().arg("frobnicate").assert().code(2);
    vib().arg("check").assert().code(2);
    vib()
        .args(["simulate", "x.vib", "--method", "leapfrog"])
        .assert()
        .code(2);
    vib()
        .args(["simulate", "x.vib", "--rtol", "-1"])
        .assert()
        .code(2);
}

#[test]
fn a_missing_file_exits_1() {
    vib()
        .args(["check", "/nonexistent/model.vib"])
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            "cannot read '/nonexistent/model.vib'",
        ));
}

#[test]
fn invalid_utf8_is_located() {
    let dir = std::env::temp_dir().join(format!("vib-cli-utf8-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let file = dir.join("bad.vib");
    let mut bytes = b"param m = 1 kg\ncoord x m\nkinetic 1/2*m*x'^2 ".to_vec();
    bytes.extend([0xff, 0xfe]);
    if let Err(e) = std::fs::write(&file, &bytes) {
        panic!("cannot write the test file: {e}");
    }
    vib()
        .arg("check")
        .arg(&file)
        .assert()
        .code(1)
        .stderr(predicate::str::contains(
            ":3:20: error: the file is not valid UTF-8",
        ));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn set_overrides_parameters() {
    let bolt = example("damped_bolt.vib");
    for good in ["k=5", "m=50 g", "m=0.05kg", "c=-0.2"] {
        vib()
            .args(["--set", good, "check"])
            .arg(&bolt)
            .assert()
            .success();
    }
    // --set is global: after the command too.
    vib()
        .arg("check")
        .arg(&bolt)
        .args(["--set", "k=5 N/m"])
        .assert()
        .success();
}

#[test]
fn bad_set_is_a_usage_error() {
    let bolt = example("damped_bolt.vib");
    vib()
        .args(["--set", "kk=5", "check"])
        .arg(&bolt)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("did you mean 'k'?"));
    vib()
        .args(["--set", "m=5 s", "check"])
        .arg(&bolt)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("'m' is kg"));
    vib()
        .args(["--set", "c_cr=1", "check"])
        .arg(&bolt)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("it is a let"));
    vib()
        .args(["--set", "k=five", "check"])
        .arg(&bolt)
        .assert()
        .code(2);
    vib()
        .args(["--set", "k=5 Nm", "check"])
        .arg(&bolt)
        .assert()
        .code(2)
        .stderr(predicate::str::contains("N*m"));
}

#[test]
fn help_texts_cite_no_spec_section() {
    for command in ["check", "eom", "analyze", "simulate", "sweep", "identify"] {
        let output = vib().arg(command).arg("--help").output();
        let text = output
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
            .unwrap_or_default();
        assert!(text.contains("Usage"), "{command} --help printed {text}");
        assert!(
            !text.contains('§') && !text.contains("spec"),
            "{command} --help cites the spec: {text}"
        );
    }
}

#[test]
fn readme_links_stay_inside_the_repository_and_reach_the_language_reference() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap_or_default();
    assert!(
        readme.contains("(docs/language.md)"),
        "README links docs/language.md"
    );
    assert!(
        readme.contains("cargo install --path ."),
        "README says how to install"
    );
    assert!(
        !readme.contains("shared/") && !readme.contains("vib-spec"),
        "README points outside"
    );
    for link in readme.split("](").skip(1) {
        let target = link.split(')').next().unwrap_or_default();
        if target.starts_with("http") || target.starts_with('#') {
            continue;
        }
        assert!(
            !target.starts_with("..") && root.join(target).exists(),
            "README links '{target}', which is not a file of the repository"
        );
    }
    let reference = std::fs::read_to_string(root.join("docs/language.md")).unwrap_or_default();
    // Every statement of the one table, by its form as the section heads it.
    for statement in &vib::syntax::STATEMENTS {
        assert!(
            reference.contains(&format!("`{}`", statement.form)),
            "docs/language.md lacks the statement `{}`",
            statement.form
        );
    }
    for needed in [
        "GPa",
        "deg",
        "φᵀCφ",
        "−Re λ / |λ|",
        "--t-end",
        "--dt",
        "overdamped",
    ] {
        assert!(
            reference.contains(needed),
            "docs/language.md lacks '{needed}'"
        );
    }
}

#[test]
fn an_initial_angle_of_30_without_a_unit_warns_that_it_is_30_rad() {
    let pendulum = "param m = 1 kg\nparam g = 9.81 m/s^2\nparam l = 1 m\ncoord θ rad\n\
                    kinetic 1/2*m*l^2*θ'^2\npotential m*g*l*(1 - cos(θ))\n";
    let unitless = scratch_file("angle", "thirty.vib", &format!("{pendulum}init θ = 30\n"));
    vib()
        .arg("check")
        .arg(&unitless)
        .assert()
        .success()
        .stdout("ok: 1 coordinate, 3 parameters\n")
        .stderr(predicate::str::contains(
            "warning: the initial angle of 'θ' has no unit, so it is 30 rad",
        ))
        .stderr(predicate::str::contains("write `30 deg`"));
    for quiet in ["init θ = 30 deg\n", "init θ = 0.5\n", "init θ = 30 rad\n"] {
        let file = scratch_file("angle", "quiet.vib", &format!("{pendulum}{quiet}"));
        vib().arg("check").arg(&file).assert().success().stderr("");
    }
}
