//! The `vib` command: every example checks, exit statuses 0/1/2, unreadable
//! files, invalid UTF-8 and `--set`.

mod common;
use common::{example, vib};

use predicates::prelude::*;
use std::path::PathBuf;

fn examples() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "vib"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

#[test]
fn every_example_passes_check() {
    let files = examples();
    assert!(
        files.len() >= 20,
        "expected the course examples, found {}",
        files.len()
    );
    for file in files {
        vib().arg("check").arg(&file).assert().success().stdout(
            predicate::str::is_match(r"^ok: \d+ coordinates, \d+ parameters\n$")
                .unwrap_or_else(|e| panic!("{e}")),
        );
    }
}

#[test]
fn check_prints_the_counts() {
    vib()
        .arg("check")
        .arg(example("damped_bolt.vib"))
        .assert()
        .success()
        .stdout("ok: 1 coordinates, 3 parameters\n");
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
        .stderr(predicate::str::contains("did you mean 'k'?"));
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
