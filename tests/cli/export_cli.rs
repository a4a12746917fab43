//! `vib export` as a command (stdout, `--output` written atomically, model
//! errors), `vib completions`, and FILE `-` (the model from standard input).

use crate::common::{example, example_source, scratch_file, vib};

fn stdout_of(args: &[&str], stdin: Option<String>) -> (bool, String, String) {
    let mut command = vib();
    command.args(args);
    if let Some(input) = stdin {
        command.write_stdin(input);
    }
    let output = command
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"));
    (
        output.status.success(),
        String::from_utf8_lossy(&output.stdout).into_owned(),
        String::from_utf8_lossy(&output.stderr).into_owned(),
    )
}

#[test]
fn completions_name_every_subcommand() {
    let command = <vib::cli::Cli as clap::CommandFactory>::command();
    let subcommands: Vec<String> = command
        .get_subcommands()
        .map(|s| s.get_name().to_string())
        .collect();
    assert!(subcommands.len() >= 8, "{subcommands:?}");
    let (ok, bash, stderr) = stdout_of(&["completions", "bash"], None);
    assert!(ok, "{stderr}");
    assert!(
        bash.contains("complete -F _vib"),
        "not a bash completion script"
    );
    for name in &subcommands {
        assert!(
            bash.contains(name.as_str()),
            "the bash script does not name {name}"
        );
    }
    for shell in ["zsh", "fish", "elvish", "powershell"] {
        let (ok, script, stderr) = stdout_of(&["completions", shell], None);
        assert!(ok, "{shell}: {stderr}");
        assert!(
            script.contains("export"),
            "{shell}: the script does not name export"
        );
    }
    let (ok, _, _) = stdout_of(&["completions", "tcsh"], None);
    assert!(!ok, "an unknown shell is a usage error");
}

#[test]
fn a_model_from_standard_input() {
    let source = example_source("pendulum.vib");
    let path = example("pendulum.vib");
    let path = path.to_str().unwrap_or_default();
    let (ok, text, stderr) = stdout_of(&["check", "-"], Some(source.clone()));
    assert!(ok, "{stderr}");
    assert!(text.starts_with("ok: 1 coordinate"), "{text}");
    assert_eq!(text, stdout_of(&["check", path], None).1);
    let (ok, from_stdin, stderr) = stdout_of(&["analyze", "-", "--json"], Some(source.clone()));
    assert!(ok, "{stderr}");
    let (_, from_file, _) = stdout_of(&["analyze", path, "--json"], None);
    assert_eq!(from_stdin, from_file);
    assert!(from_stdin.contains("\"model\": \"Pendulum\""));
    for command in ["eom", "simulate", "export"] {
        let mut args = vec![command, "-"];
        if command == "export" {
            args.extend(["--lang", "python"]);
        }
        let (ok, _, stderr) = stdout_of(&args, Some(source.clone()));
        assert!(ok, "vib {command} - failed: {stderr}");
    }
    // Errors name the input <stdin>.
    let (ok, _, stderr) = stdout_of(&["check", "-"], Some("coord x\nkinetic x'^2 +\n".into()));
    assert!(!ok);
    assert!(stderr.starts_with("<stdin>:"), "{stderr}");
}

#[test]
fn export_writes_output_atomically_and_only_on_success() {
    let good = example("double_pendulum.vib");
    let good = good.to_str().unwrap_or_default();
    let target = scratch_file("export-output", "model.py", "old contents");
    let target_text = target.to_str().unwrap_or_default();
    let (ok, printed, stderr) = stdout_of(&["export", good, "--lang", "python"], None);
    assert!(ok, "{stderr}");
    let (ok, quiet, stderr) = stdout_of(
        &["export", good, "--lang", "python", "--output", target_text],
        None,
    );
    assert!(ok, "{stderr}");
    assert_eq!(quiet, "", "nothing on stdout with --output");
    let written = std::fs::read_to_string(&target).unwrap_or_default();
    assert_eq!(written, printed);
    let dir = target.parent().map(|d| d.to_path_buf()).unwrap_or_default();
    let leftovers: Vec<String> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n != "model.py" && n != "bad.vib")
                .collect()
        })
        .unwrap_or_default();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    // A model error writes nothing and keeps the old file.
    let bad = scratch_file("export-output", "bad.vib", "coord x\nkinetic x'^2/2 + y\n");
    let (ok, _, stderr) = stdout_of(
        &[
            "export",
            bad.to_str().unwrap_or_default(),
            "--lang",
            "c",
            "--output",
            target_text,
        ],
        None,
    );
    assert!(!ok);
    assert!(stderr.contains("error"), "{stderr}");
    assert_eq!(
        std::fs::read_to_string(&target).unwrap_or_default(),
        printed
    );
    // --lang is required and checked.
    let (ok, _, _) = stdout_of(&["export", good], None);
    assert!(!ok);
    let (ok, _, _) = stdout_of(&["export", good, "--lang", "fortran"], None);
    assert!(!ok);
}
