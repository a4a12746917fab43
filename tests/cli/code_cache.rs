//! `vib simulate` with the code cache (src/cli/code_cache.rs): with the
//! cache off, empty, filled by the run before, holding damaged entries, or
//! in a directory that cannot be made,
//! the same stdout, stderr and status byte for byte, for runs whose notes
//! come from the modes (the coarse-rows warning, the default end time and
//! step) and for the interpreter.

use crate::common::{example, vib};
use std::path::{Path, PathBuf};
use std::process::Output;

/// `vib simulate FILE ARGS` with the cache in `dir` (`None`: off).
fn simulate(dir: Option<&Path>, file: &str, args: &[&str]) -> Output {
    let mut command = vib();
    match dir {
        Some(dir) => command.env("VIB_CACHE_DIR", dir),
        None => command.env("VIB_CACHE", "off"),
    };
    command
        .arg("simulate")
        .arg(example(file))
        .args(args)
        .output()
        .unwrap_or_else(|error| panic!("cannot run vib: {error}"))
}

/// Every file in `dir` with one byte flipped near its middle.
fn damage(dir: &Path) {
    for entry in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let mut bytes = std::fs::read(entry.path()).unwrap_or_default();
        let middle = bytes.len() / 2;
        if let Some(byte) = bytes.get_mut(middle) {
            *byte ^= 0x40;
        }
        assert!(std::fs::write(entry.path(), &bytes).is_ok());
    }
}

#[test]
fn simulate_prints_the_same_bytes_whatever_the_cache_holds() {
    let runs: [(&str, &[&str]); 4] = [
        ("double_pendulum.vib", &["--t-end", "30", "--every", "0.4"]),
        ("double_pendulum.vib", &["--every", "0.05"]),
        (
            "coupled_pendulums.vib",
            &["--method", "rk4", "--t-end", "5"],
        ),
        (
            "pendulum_nonlinear.vib",
            &["--t-end", "60", "--every", "0.05"],
        ),
    ];
    for (name, (file, args)) in runs.iter().enumerate() {
        let dir: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR"))
            .join("cli_code_cache")
            .join(name.to_string());
        let _ = std::fs::remove_dir_all(&dir);
        let off = simulate(None, file, args);
        assert!(off.status.success(), "{file} {args:?}");
        let mut outputs = vec![("cold", simulate(Some(&dir), file, args))];
        outputs.push(("warm", simulate(Some(&dir), file, args)));
        outputs.push(("warm again", simulate(Some(&dir), file, args)));
        damage(&dir);
        outputs.push(("damaged", simulate(Some(&dir), file, args)));
        outputs.push(("after the damage", simulate(Some(&dir), file, args)));
        // A cache that cannot be made (its parent is a file).
        let blocked = dir.join("file");
        assert!(std::fs::write(&blocked, b"not a directory").is_ok());
        outputs.push((
            "unwritable",
            simulate(Some(&blocked.join("cache")), file, args),
        ));
        for (what, output) in &outputs {
            assert_eq!(
                output.status.code(),
                off.status.code(),
                "{what}: {file} {args:?}"
            );
            assert!(
                output.stdout == off.stdout,
                "{what}: stdout of {file} {args:?}"
            );
            assert!(
                output.stderr == off.stderr,
                "{what}: stderr of {file} {args:?}"
            );
        }
    }
}
