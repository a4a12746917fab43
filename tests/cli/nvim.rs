//! A real editor: Neovim, headless, with its built-in LSP client started on
//! `vib lsp` (the script is `tests/cli/nvim/client.lua`). It opens an
//! example with an error and reads `vim.diagnostic.get()`, asks two hovers,
//! and formats a buffer. Skipped, with the reason printed, only where
//! `nvim` is not installed (`.ci/run` installs it). Bounded: Neovim is
//! killed after [`LIMIT`].

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::common::{example, vib};

const LIMIT: Duration = Duration::from_secs(60);

fn nvim_installed() -> bool {
    Command::new("nvim")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn neovim_shows_diagnostics_hovers_and_formats() {
    if !nvim_installed() {
        println!("skipped: nvim is not installed (apt-get install -y neovim)");
        return;
    }
    // Neovim's default (UTF-16), and UTF-8 offered by the client.
    for encoding in ["utf-16", "utf-8"] {
        run_neovim(encoding);
    }
}

fn run_neovim(encoding: &str) {
    let dir = std::env::temp_dir().join(format!("vib-nvim-{}-{encoding}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let unformatted = dir.join("unformatted.vib");
    let text = "param m=1 kg\nparam kk = 2 N/m # spring\ncoord x m\nkinetic 1/2*m*x' ^2\npotential 1/2*kk*x^2\n";
    std::fs::write(&unformatted, text).unwrap_or_else(|e| panic!("{e}"));
    let out = dir.join("out.json");
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/cli/nvim/client.lua");
    let binary = vib().get_program().to_owned();
    let mut child = Command::new("nvim")
        .args(["--headless", "-u", "NONE", "-i", "NONE", "-n", "-c"])
        .arg(format!("luafile {}", script.display()))
        .env("VIB_BIN", binary)
        .env("VIB_EXAMPLE", example("errors/names/unicode_typo.vib"))
        .env("VIB_UNFORMATTED", &unformatted)
        .env("VIB_OUT", &out)
        .env("VIB_ENCODING", encoding)
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start nvim: {e}"));
    let started = Instant::now();
    loop {
        if let Ok(Some(_)) = child.try_wait() {
            break;
        }
        if started.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("nvim did not finish within {LIMIT:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let written =
        std::fs::read_to_string(&out).unwrap_or_else(|e| panic!("nvim wrote no result: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
    let seen: Value = serde_json::from_str(&written).unwrap_or_else(|e| panic!("{e}: {written}"));
    assert!(seen.get("error").is_none(), "{seen}");
    assert_eq!(seen["offset_encoding"], encoding, "{seen}");
    // `potential -m*g*l*cos(θ2)`: θ2 unknown, at line 7, column 22 of vib check.
    let diagnostics = seen["diagnostics"].as_array().cloned().unwrap_or_default();
    assert_eq!(diagnostics.len(), 1, "{seen}");
    let d = &diagnostics[0];
    assert_eq!(d["message"], "unknown name 'θ2'");
    assert_eq!(d["lnum"], 6);
    assert_eq!(d["col"], 21);
    // Neovim's columns are bytes: θ2 is three.
    assert_eq!(d["end_col"], 24);
    assert_eq!(d["severity"], 1);
    assert_eq!(d["code"], "unknown-name");
    let coordinate = seen["hover_coordinate"].as_str().unwrap_or("");
    assert!(coordinate.contains("**θ1** — coordinate"), "{coordinate}");
    assert!(coordinate.contains("unit: `rad`"), "{coordinate}");
    let parameter = seen["hover_parameter"].as_str().unwrap_or("");
    assert!(parameter.contains("**m** — parameter"), "{parameter}");
    assert!(parameter.contains("`1 kg` = `1 kg` in SI"), "{parameter}");
    let formatted = vib::syntax::format_source(text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(seen["formatted"], formatted.as_str(), "{seen}");
}
