//! The binary's cache of generated code (`vib::cli::code_cache`): code
//! kept by one run gives the interpreter's bits in the next, and an entry
//! for another tape, another build, a damaged or torn file, or a directory
//! others may write into is never used (the run then generates the code);
//! a kept mode range is found only for the same source, `--set`s and build.

use std::path::{Path, PathBuf};

use crate::common::example_model;
use vib::cli::code_cache::CodeCache;
use vib::mechanics::{CompiledSystem, derive};
use vib::numeric::OdeSystem;
use vib::symbolic::{Backend, CodeGenerator, Generation, RhsOutputs, Tape};

/// An empty directory of this test's own.
fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("code_cache")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The entries in `dir`, sorted (and no other file: a temporary left
/// behind fails the test).
fn entries(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|list| list.filter_map(|e| Some(e.ok()?.path())).collect())
        .unwrap_or_default();
    files.sort();
    for file in &files {
        let name = file.file_name().unwrap_or_default().to_string_lossy();
        assert!(name.ends_with(".code") && !name.starts_with('.'), "{name}");
    }
    files
}

/// The double pendulum with `overrides`: its rhs tape, the rhs outputs,
/// the energies' tape and the interpreted system (the reference).
fn pendulum(overrides: &[&str]) -> (Tape, RhsOutputs, Tape, CompiledSystem) {
    let model = example_model("double_pendulum.vib", overrides);
    let derived = derive(&model).unwrap_or_else(|e| panic!("derives: {e}"));
    let system = CompiledSystem::with_backend(&derived, &model, Backend::Interpreter)
        .unwrap_or_else(|e| panic!("compiles: {e}"));
    let rhs = system.rhs_tape().clone();
    let outputs = if rhs.outputs() == 2 {
        RhsOutputs::Accelerations
    } else {
        RhsOutputs::MassAndForce
    };
    let energy = system.energy_evaluator().tape().clone();
    (rhs, outputs, energy, system)
}

/// States of the double pendulum to compare the code's bits at.
const STATES: [[f64; 4]; 3] = [
    [0.3, -0.2, 0.0, 0.0],
    [2.5, 1.0, -3.0, 0.7],
    [-1.2, 3.1, 10.0, -8.5],
];

/// Runs the rhs (generated soon, as a run does) and keeps it.
fn keep_rhs(cache: &CodeCache, tape: &Tape, outputs: RhsOutputs) {
    let generated = cache.rhs(tape, 2, outputs, Generation::Soon);
    assert!(generated.is_ok(), "the rhs is generated");
    cache.keep_generated();
}

#[test]
fn kept_code_gives_the_interpreters_bits() {
    let dir = fresh_dir("kept");
    let cache = CodeCache::new(dir.clone());
    let (rhs, outputs, energy, mut reference) = pendulum(&[]);
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_none(), "an empty cache");
    keep_rhs(&cache, &rhs, outputs);
    assert!(cache.tape(&energy, Generation::Soon).is_ok());
    cache.keep_generated();
    assert_eq!(entries(&dir).len(), 2, "the rhs and the energies are kept");
    let (Some(kept), Some(kept_energy)) =
        (cache.kept_rhs(&rhs, 2, outputs), cache.kept_tape(&energy))
    else {
        panic!("both are found")
    };
    for state in STATES {
        let (mut want, mut got) = ([0.0; 4], [0.0; 4]);
        assert!(reference.rhs(0.0, &state, &mut want).is_ok());
        assert!(kept.eval(&state, 0.0, &[], &mut got));
        assert_eq!(want.map(f64::to_bits), got.map(f64::to_bits));
        let inputs = [state.as_slice(), &[0.0]].concat();
        let (mut want, mut got) = ([0.0; 2], [0.0; 2]);
        energy.eval(&inputs, &mut energy.scratch(), &mut want);
        kept_energy.eval(&inputs, &mut got);
        assert_eq!(want.map(f64::to_bits), got.map(f64::to_bits));
    }
}

#[test]
fn a_stale_or_damaged_entry_is_never_used() {
    let dir = fresh_dir("stale");
    let cache = CodeCache::new(dir.clone());
    let (rhs, outputs, _, _) = pendulum(&[]);
    // The same equations with one parameter changed: another tape.
    let (other, other_outputs, _, _) = pendulum(&["m2=1.5 kg"]);
    keep_rhs(&cache, &rhs, outputs);
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_some());
    assert!(
        cache.kept_rhs(&other, 2, other_outputs).is_none(),
        "another tape"
    );
    // Another build reads the same directory: none of this build's entries.
    let other_build = CodeCache::for_build(dir.clone(), b"another vib".to_vec());
    assert!(
        other_build.kept_rhs(&rhs, 2, outputs).is_none(),
        "another build"
    );
    // The first entry written under the other tape's name: its key differs.
    let first = entries(&dir);
    keep_rhs(&cache, &other, other_outputs);
    let both = entries(&dir);
    assert_eq!(both.len(), 2);
    let (Some(mine), Some(theirs)) = (
        first.first(),
        both.iter().find(|path| !first.contains(path)),
    ) else {
        panic!("two entries")
    };
    let bytes = std::fs::read(mine).unwrap_or_default();
    assert!(std::fs::write(theirs, &bytes).is_ok());
    assert!(
        cache.kept_rhs(&other, 2, other_outputs).is_none(),
        "a foreign entry"
    );
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_some());
    // Damaged anywhere, torn, or empty: a miss.
    for damage in [0, bytes.len() / 3, bytes.len() / 2, bytes.len() - 1] {
        let mut damaged = bytes.clone();
        damaged[damage] ^= 0x10;
        assert!(std::fs::write(mine, &damaged).is_ok());
        assert!(cache.kept_rhs(&rhs, 2, outputs).is_none(), "byte {damage}");
    }
    for torn in [0, 8, bytes.len() / 2, bytes.len() - 1] {
        assert!(std::fs::write(mine, &bytes[..torn]).is_ok());
        assert!(cache.kept_rhs(&rhs, 2, outputs).is_none(), "{torn} bytes");
    }
    // Generated again, it is kept again (the entry is replaced whole).
    keep_rhs(&cache, &rhs, outputs);
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_some());
    assert_eq!(entries(&dir).len(), 2);
}

#[cfg(unix)]
#[test]
fn a_directory_others_may_write_into_is_not_read() {
    use std::os::unix::fs::PermissionsExt;
    let dir = fresh_dir("shared");
    let cache = CodeCache::new(dir.clone());
    let (rhs, outputs, _, _) = pendulum(&[]);
    keep_rhs(&cache, &rhs, outputs);
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_some());
    let writable = std::fs::Permissions::from_mode(0o777);
    assert!(std::fs::set_permissions(&dir, writable).is_ok());
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_none());
    let private = std::fs::Permissions::from_mode(0o700);
    assert!(std::fs::set_permissions(&dir, private).is_ok());
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_some());
}

#[test]
fn a_kept_mode_range_is_the_one_of_the_same_source_and_settings() {
    let dir = fresh_dir("modes");
    let cache = CodeCache::new(dir.clone());
    let source = crate::common::example_source("double_pendulum.vib");
    let heavier = vib::model::parse_override("m2=1.5 kg").ok();
    let overrides: Vec<_> = heavier.into_iter().collect();
    assert_eq!(overrides.len(), 1);
    assert_eq!(cache.known_modes(&source, &[]), None, "an empty cache");
    let modes = Some((2.0, 5.5));
    cache.keep_modes(&source, &[], modes);
    cache.keep_modes(&source, &overrides, None);
    assert_eq!(cache.known_modes(&source, &[]), Some(modes));
    assert_eq!(cache.known_modes(&source, &overrides), Some(None));
    // One character more in the source, or another build: not kept.
    assert_eq!(cache.known_modes(&format!("{source} "), &[]), None);
    let other_build = CodeCache::for_build(dir.clone(), b"another vib".to_vec());
    assert_eq!(other_build.known_modes(&source, &[]), None);
    // A damaged entry is a miss.
    for file in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
        let mut bytes = std::fs::read(file.path()).unwrap_or_default();
        if let Some(byte) = bytes.get_mut(30) {
            *byte ^= 1;
        }
        assert!(std::fs::write(file.path(), &bytes).is_ok());
    }
    assert_eq!(cache.known_modes(&source, &[]), None);
    assert_eq!(cache.known_modes(&source, &overrides), None);
}

#[test]
fn temporary_files_left_over_by_an_ended_run_are_swept() {
    let dir = fresh_dir("sweep");
    let cache = CodeCache::new(dir.clone());
    assert!(std::fs::create_dir_all(&dir).is_ok());
    let (left, fresh) = (dir.join(".left.1.0.tmp"), dir.join(".fresh.2.0.tmp"));
    assert!(
        std::fs::write(&left, b"torn").is_ok() && std::fs::write(&fresh, b"being written").is_ok()
    );
    let an_hour_ago = std::time::SystemTime::now() - std::time::Duration::from_secs(3600);
    let file = std::fs::File::options().write(true).open(&left);
    assert!(file.is_ok_and(|f| f.set_modified(an_hour_ago).is_ok()));
    let (rhs, outputs, _, _) = pendulum(&[]);
    keep_rhs(&cache, &rhs, outputs);
    assert!(!left.exists(), "an hour-old temporary is swept");
    assert!(fresh.exists(), "one being written is left alone");
    assert!(cache.kept_rhs(&rhs, 2, outputs).is_some());
}

#[test]
fn the_oldest_entries_beyond_the_cap_are_swept() {
    let dir = fresh_dir("cap");
    let cache = CodeCache::new(dir.clone());
    assert!(std::fs::create_dir_all(&dir).is_ok());
    // 520 entries of earlier builds (the cap is 512), the first 8 oldest.
    let now = std::time::SystemTime::now();
    let names: Vec<PathBuf> = (0..520)
        .map(|i| dir.join(format!("{i:032x}.code")))
        .collect();
    for (i, name) in names.iter().enumerate() {
        assert!(std::fs::write(name, b"an earlier build's entry").is_ok());
        let age = std::time::Duration::from_secs(if i < 8 { 86_400 + i as u64 } else { 60 });
        let file = std::fs::File::options().write(true).open(name);
        assert!(file.is_ok_and(|f| f.set_modified(now - age).is_ok()));
    }
    let unrelated = dir.join("notes.txt");
    assert!(std::fs::write(&unrelated, b"not an entry").is_ok());
    let (rhs, outputs, _, _) = pendulum(&[]);
    keep_rhs(&cache, &rhs, outputs);
    assert!(
        names[..8].iter().all(|name| !name.exists()),
        "the 8 oldest are swept"
    );
    assert!(
        names[8..].iter().all(|name| name.exists()),
        "the newer are kept"
    );
    assert!(unrelated.exists(), "a file that is no entry is left alone");
    assert!(
        cache.kept_rhs(&rhs, 2, outputs).is_some(),
        "the new entry is kept"
    );
}
