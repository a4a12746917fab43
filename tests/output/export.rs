//! `vib export` of the pendulum and the double pendulum in each language,
//! as reviewed insta snapshots (readable, named, commented). That the code
//! runs and agrees with `vib simulate` is `tests/cli/export_run.rs`. Every
//! example's C export is also kept byte for byte.

use crate::common::vib;

/// `vib export examples/NAME --lang LANG`, run from the crate root so the
/// header names the file the same way on every machine.
fn export(name: &str, language: &str) -> String {
    let output = vib()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("export")
        .arg(format!("examples/{name}"))
        .args(["--lang", language])
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"));
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(
        output.status.success(),
        "vib export {name} --lang {language} failed: {stderr}"
    );
    assert_eq!(stderr, "", "vib export {name} --lang {language} warned");
    String::from_utf8_lossy(&output.stdout).into_owned()
}

#[test]
fn pendulum_in_c() {
    insta::assert_snapshot!(export("pendulum.vib", "c"));
}

#[test]
fn pendulum_in_python() {
    insta::assert_snapshot!(export("pendulum.vib", "python"));
}

#[test]
fn pendulum_in_rust() {
    insta::assert_snapshot!(export("pendulum.vib", "rust"));
}

#[test]
fn double_pendulum_in_c() {
    insta::assert_snapshot!(export("double_pendulum.vib", "c"));
}

#[test]
fn double_pendulum_in_python() {
    insta::assert_snapshot!(export("double_pendulum.vib", "python"));
}

#[test]
fn double_pendulum_in_rust() {
    insta::assert_snapshot!(export("double_pendulum.vib", "rust"));
}

/// Every example's C export, byte for byte: the printed term order follows
/// the store's node order, which the numeric run tests cannot see.
#[test]
fn c_export_of_every_example() {
    insta::glob!("../../examples", "*.vib", |path| {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_else(|| panic!("no file name in {}", path.display()));
        insta::assert_snapshot!(export(name, "c"));
    });
}
