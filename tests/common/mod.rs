//! Helpers shared by the integration tests: the `vib` binary and the
//! example models.

// Each test binary uses its own share of these.
#![allow(dead_code)]

use assert_cmd::Command;
use std::path::{Path, PathBuf};
use vib::model::{Model, Override, check_source, parse_override};

/// The `vib` binary of this build, its code cache in the build's
/// temporary directory (never the user's).
pub fn vib() -> Command {
    let mut command = Command::cargo_bin("vib")
        .unwrap_or_else(|error| panic!("the vib binary is not built: {error}"));
    command.env("VIB_CACHE_DIR", code_cache_dir());
    command
}

/// The code cache of the tests' `vib` runs.
pub fn code_cache_dir() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("vib-code-cache")
}

/// The path of `examples/NAME`.
pub fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

/// Every `examples/*.vib`, sorted by name (the test fails when the folder
/// cannot be read).
pub fn example_files() -> Vec<PathBuf> {
    let dir = example("");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|error| panic!("cannot list {}: {error}", dir.display()))
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|x| x == "vib"))
        .collect();
    files.sort();
    files
}

/// The file names (`bolt.vib`) of [`example_files`], sorted.
pub fn example_names() -> Vec<String> {
    example_files()
        .iter()
        .filter_map(|path| Some(path.file_name()?.to_string_lossy().into_owned()))
        .collect()
}

/// The text of `examples/NAME`.
pub fn example_source(name: &str) -> String {
    let path = example(name);
    std::fs::read_to_string(&path)
        .unwrap_or_else(|error| panic!("cannot read {}: {error}", path.display()))
}

/// `examples/NAME` checked, with `--set`-style overrides (`"m=2 kg"`).
pub fn example_model(name: &str, overrides: &[&str]) -> Model {
    let overrides: Vec<Override> = overrides
        .iter()
        .map(|text| parse_override(text).unwrap_or_else(|e| panic!("bad override {text}: {e}")))
        .collect();
    check_source(&example_source(name), &overrides)
        .unwrap_or_else(|errors| panic!("{name} does not check: {errors:?}"))
}

/// The SI value of a parameter or constant let.
pub fn value(model: &Model, name: &str) -> f64 {
    if let Some(p) = model.params.iter().find(|p| p.name == name) {
        return p.value;
    }
    model
        .lets
        .iter()
        .find(|l| l.name == name)
        .and_then(|l| l.value)
        .unwrap_or_else(|| panic!("no constant named {name}"))
}

/// Writes `contents` to a fresh file `NAME` in a scratch directory of this
/// test process (`tag` keeps tests apart) and returns its path.
pub fn scratch_file(tag: &str, name: &str, contents: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vib-test-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|error| panic!("cannot create {}: {error}", dir.display()));
    let path = dir.join(name);
    std::fs::write(&path, contents)
        .unwrap_or_else(|error| panic!("cannot write {}: {error}", path.display()));
    path
}

/// Runs vib with `args` from the crate root: (exit status, stdout, stderr).
pub fn run_vib(args: &[&str]) -> (i32, String, String) {
    let output = vib()
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("vib did not run: {error}"));
    (
        output.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

/// The stdout of vib run with `args` from the crate root; the test fails
/// unless vib succeeds.
pub fn vib_stdout(args: &[&str]) -> String {
    let (status, stdout, stderr) = run_vib(args);
    assert_eq!(status, 0, "vib {args:?} failed: {stderr}");
    stdout
}

/// The JSON on the stdout of vib run with `args` from the crate root; the
/// test fails unless vib succeeds and prints JSON.
pub fn vib_json(args: &[&str]) -> serde_json::Value {
    let stdout = vib_stdout(args);
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {stdout}"))
}

/// [`run_vib`] as (stdout, stderr, exit status).
pub fn run(args: &[&str]) -> (String, String, i32) {
    let (status, stdout, stderr) = run_vib(args);
    (stdout, stderr, status)
}
