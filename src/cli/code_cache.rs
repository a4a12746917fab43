//! The binary's cache of generated machine code: `vib simulate` generates
//! the right-hand side's and the energies' code on a second thread while
//! the first steps are interpreted; this keeps that code in the user's
//! cache directory, so the next run of the same equations runs machine code
//! from its first step. An entry's key is everything the code depends on:
//! this `vib` executable (its size, modification time and file id), the
//! generator's build, Cranelift's version, flags and the host's ISA, and
//! every field of the tape (which the source and every `--set` decide); the
//! file holds the whole key and a checksum, and anything that does not match
//! is a miss. Entries are written to a temporary file and renamed; any
//! failure to read or write falls back to generating the code, with the
//! same output. It keeps a model's mode range too (the slowest and fastest
//! ω_n at the equilibrium nearest its start, which decide simulate's default
//! end time and step and its coarse-rows warning), keyed by this executable,
//! the exact source and every `--set`. `VIB_CACHE=off` turns it off,
//! `VIB_CACHE_DIR` moves it.

use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use crate::analysis::simulation::ModeRange;
use crate::symbolic::{
    CodeGenerator, Generation, NativeError, RhsCode, RhsOutputs, Tape, TapeCode,
};
use vib_jit::{CodeObject, NativeRhs, NativeTape};

/// Files larger than this are no entry of this cache.
const MAX_ENTRY: u64 = 64 << 20;

/// Cranelift, with the code of what a run generates [`Generation::Soon`]
/// kept in `dir` (generated again for [`Generation::FastCode`]).
pub struct CodeCache {
    dir: PathBuf,
    /// This executable's identity, the first part of every key (found at
    /// the first key: commands that generate no code never ask).
    build: OnceLock<Option<Vec<u8>>>,
    /// Generated soon for a run, not yet kept ([`CodeGenerator::keep_generated`]
    /// keeps them once the run has the code).
    unkept: Mutex<Vec<Unkept>>,
}

/// A tape whose code a run generated [`Generation::Soon`]: the cache keeps
/// the code generated for [`Generation::FastCode`] from it (the same bits,
/// faster), which the next run loads.
enum Unkept {
    Tape(Tape),
    Rhs(Tape, usize, RhsOutputs),
}

/// The code the cache keeps.
const KEPT: Generation = Generation::FastCode;

/// The cache [`install`] installed.
static INSTALLED: OnceLock<&'static CodeCache> = OnceLock::new();

/// Installs the cache as the process's code generator, unless `VIB_CACHE`
/// is `off` or there is no cache directory (then the plain generator is
/// installed by the caller's `install_jit`).
pub fn install() {
    if let Some(cache) = CodeCache::from_environment() {
        let cache: &'static CodeCache = Box::leak(Box::new(cache));
        if crate::symbolic::install_code_generator(cache) {
            let _ = INSTALLED.set(cache);
        }
    }
}

/// The cache of this process, if [`install`] installed one.
pub fn installed() -> Option<&'static CodeCache> {
    INSTALLED.get().copied()
}

impl CodeCache {
    /// The cache the environment gives: `VIB_CACHE_DIR`, else the user's
    /// cache directory's `vib` (`$XDG_CACHE_HOME/vib`, `~/.cache/vib`;
    /// `~/Library/Caches/vib` on macOS, `%LOCALAPPDATA%\vib\cache` on
    /// Windows); None with `VIB_CACHE=off`.
    fn from_environment() -> Option<CodeCache> {
        if std::env::var_os("VIB_CACHE").is_some_and(|v| v == "off") {
            return None;
        }
        directory().map(CodeCache::new)
    }

    /// A cache in `dir` for this executable.
    pub fn new(dir: PathBuf) -> CodeCache {
        CodeCache {
            dir,
            build: OnceLock::new(),
            unkept: Mutex::new(Vec::new()),
        }
    }

    /// A cache in `dir` whose keys start with `build` instead of this
    /// executable's identity (another build's entries, for tests).
    pub fn for_build(dir: PathBuf, build: Vec<u8>) -> CodeCache {
        CodeCache {
            dir,
            build: OnceLock::from(Some(build)),
            unkept: Mutex::new(Vec::new()),
        }
    }

    /// The full key of `generator_key` (this executable's identity first).
    fn key(&self, generator_key: Result<Vec<u8>, NativeError>) -> Option<Vec<u8>> {
        let mut key = self.build.get_or_init(build_identity).clone()?;
        key.extend(generator_key.ok()?);
        Some(key)
    }

    /// Keeps the code of `unkept` at the next [`CodeGenerator::keep_generated`].
    fn keep_later(&self, unkept: Unkept) {
        if let Ok(mut list) = self.unkept.lock() {
            list.push(unkept);
        }
    }

    /// Generates the code of `unkept` for [`KEPT`] and writes it.
    fn keep(&self, unkept: &Unkept) -> Option<()> {
        let (key, object) = match unkept {
            Unkept::Tape(tape) => (
                self.key(vib_jit::tape_key(tape, KEPT))?,
                NativeTape::compile_keeping(tape, KEPT).ok()?.1?,
            ),
            Unkept::Rhs(tape, n, outputs) => (
                self.key(vib_jit::rhs_key(tape, *n, *outputs, KEPT))?,
                NativeRhs::compile_keeping(tape, *n, *outputs, KEPT)
                    .ok()?
                    .1?,
            ),
        };
        self.write(&key, CODE, &object.to_bytes());
        Some(())
    }

    /// The key of the mode range of the model checked from `source` with
    /// `overrides` (what decides the model, hence its derivation and its
    /// equilibria).
    fn modes_key(&self, source: &str, overrides: &[crate::model::Override]) -> Option<Vec<u8>> {
        let mut key = self.key(Ok(b"modes\n".to_vec()))?;
        for part in [source.as_bytes(), format!("{overrides:?}").as_bytes()] {
            key.extend((part.len() as u64).to_le_bytes());
            key.extend(part);
        }
        Some(key)
    }

    /// The mode range an earlier run found for the model of `source` with
    /// `overrides`, if it is kept.
    pub fn known_modes(
        &self,
        source: &str,
        overrides: &[crate::model::Override],
    ) -> Option<ModeRange> {
        let bytes = self.read(&self.modes_key(source, overrides)?, MODES)?;
        let number = |at: usize| -> Option<f64> {
            Some(f64::from_bits(u64::from_le_bytes(
                bytes.get(at..at + 8)?.try_into().ok()?,
            )))
        };
        match bytes.as_slice() {
            [0] => Some(None),
            [1, ..] if bytes.len() == 17 => Some(Some((number(1)?, number(9)?))),
            _ => None,
        }
    }

    /// Keeps the mode range `modes` found for the model of `source` with
    /// `overrides`.
    pub fn keep_modes(&self, source: &str, overrides: &[crate::model::Override], modes: ModeRange) {
        let Some(key) = self.modes_key(source, overrides) else {
            return;
        };
        let payload = match modes {
            None => vec![0],
            Some((slow, fast)) => [
                &[1][..],
                &slow.to_bits().to_le_bytes(),
                &fast.to_bits().to_le_bytes(),
            ]
            .concat(),
        };
        self.write(&key, MODES, &payload);
    }

    /// The payload kept under `key` (a file named `.{kind}`), if a whole
    /// entry for exactly `key` is there.
    fn read(&self, key: &[u8], kind: &str) -> Option<Vec<u8>> {
        if !private(&self.dir) {
            return None;
        }
        let path = self.dir.join(file_name(key, kind));
        let mut file = std::fs::File::open(path).ok()?;
        let size = file.metadata().ok()?.len();
        if size > MAX_ENTRY {
            return None;
        }
        let mut bytes = Vec::with_capacity(size as usize);
        std::io::Read::read_to_end(&mut file, &mut bytes).ok()?;
        entry_payload(&bytes, key).map(<[u8]>::to_vec)
    }

    /// Keeps `payload` under `key`: written whole to a temporary file, then
    /// renamed over the entry (a reader sees the old entry, the new one or
    /// none). Failures are ignored: the next run does the work again.
    fn write(&self, key: &[u8], kind: &str, payload: &[u8]) {
        static WRITTEN: AtomicU64 = AtomicU64::new(0);
        let name = file_name(key, kind);
        let temporary = self.dir.join(format!(
            ".{name}.{}.{}.tmp",
            std::process::id(),
            WRITTEN.fetch_add(1, Ordering::Relaxed)
        ));
        let written = (|| -> std::io::Result<()> {
            create_private_dir(&self.dir)?;
            let mut file = create_new(&temporary)?;
            file.write_all(&entry_file(key, payload))?;
            drop(file);
            std::fs::rename(&temporary, self.dir.join(&name))
        })();
        if written.is_err() {
            let _ = std::fs::remove_file(&temporary);
        }
    }

    /// Removes temporary files older than [`STALE`] (those of runs that
    /// ended while their thread was writing: a run does not wait for the
    /// code it keeps), and the oldest entries beyond [`MAX_ENTRIES`] (every
    /// rebuilt or updated `vib` leaves its entries behind). Called before
    /// code is kept, off the run's thread.
    fn sweep(&self) {
        let Ok(list) = std::fs::read_dir(&self.dir) else {
            return;
        };
        let mut entries = Vec::new();
        for entry in list.flatten() {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            let modified = entry.metadata().and_then(|m| m.modified()).ok();
            if name.starts_with('.') && name.ends_with(".tmp") {
                let old = modified.is_some_and(|t| t.elapsed().is_ok_and(|age| age > STALE));
                if old {
                    let _ = std::fs::remove_file(entry.path());
                }
            } else if name.ends_with(&format!(".{CODE}")) || name.ends_with(&format!(".{MODES}")) {
                entries.push((modified, entry.path()));
            }
        }
        if entries.len() > MAX_ENTRIES {
            // Oldest first (an entry of unknown age counts as oldest).
            entries.sort();
            for (_, path) in &entries[..entries.len() - MAX_ENTRIES] {
                let _ = std::fs::remove_file(path);
            }
        }
    }
}

/// The most entries the cache keeps (one model's are a few tens of
/// kilobytes).
const MAX_ENTRIES: usize = 512;

/// The age beyond which a temporary file in the cache is left over (a
/// write takes well under a second).
const STALE: std::time::Duration = std::time::Duration::from_secs(600);

impl CodeGenerator for CodeCache {
    fn tape(&self, tape: &Tape, generation: Generation) -> Result<Arc<dyn TapeCode>, NativeError> {
        if generation != Generation::Soon {
            return vib_jit::CRANELIFT.tape(tape, generation);
        }
        let code = NativeTape::compile(tape, generation)?;
        self.keep_later(Unkept::Tape(tape.clone()));
        Ok(Arc::new(code))
    }

    fn rhs(
        &self,
        tape: &Tape,
        n: usize,
        outputs: RhsOutputs,
        generation: Generation,
    ) -> Result<Arc<dyn RhsCode>, NativeError> {
        if generation != Generation::Soon {
            return vib_jit::CRANELIFT.rhs(tape, n, outputs, generation);
        }
        let code = NativeRhs::compile(tape, n, outputs, generation)?;
        self.keep_later(Unkept::Rhs(tape.clone(), n, outputs));
        Ok(Arc::new(code))
    }

    fn keep_generated(&self) {
        let unkept = match self.unkept.lock() {
            Ok(mut list) => std::mem::take(&mut *list),
            Err(_) => return,
        };
        if !unkept.is_empty() {
            // Once for the entries kept now, not once per entry.
            self.sweep();
        }
        for entry in &unkept {
            let _ = self.keep(entry);
        }
    }

    fn kept_tape(&self, tape: &Tape) -> Option<Arc<dyn TapeCode>> {
        let key = self.key(vib_jit::tape_key(tape, KEPT))?;
        let object = CodeObject::from_bytes(&self.read(&key, CODE)?)?;
        let code = NativeTape::load(&object, tape).ok()?;
        Some(Arc::new(code))
    }

    fn kept_rhs(&self, tape: &Tape, n: usize, outputs: RhsOutputs) -> Option<Arc<dyn RhsCode>> {
        let key = self.key(vib_jit::rhs_key(tape, n, outputs, KEPT))?;
        let object = CodeObject::from_bytes(&self.read(&key, CODE)?)?;
        let code = NativeRhs::load(&object, tape, n, outputs).ok()?;
        Some(Arc::new(code))
    }
}

/// The file kinds: generated code, a model's mode range.
const CODE: &str = "code";
const MODES: &str = "modes";

/// The first bytes of an entry (its format's version).
const MAGIC: &[u8] = b"vib cache entry 1\n";

/// An entry's file: the magic line, the key, the payload, and a checksum
/// of all of it.
fn entry_file(key: &[u8], payload: &[u8]) -> Vec<u8> {
    let mut out = MAGIC.to_vec();
    for part in [key, payload] {
        out.extend((part.len() as u64).to_le_bytes());
        out.extend(part);
    }
    out.extend(checksum(&out).to_le_bytes());
    out
}

/// The payload of `file` when it is whole (its checksum holds) and was
/// written by [`entry_file`] for exactly `key`.
fn entry_payload<'a>(file: &'a [u8], key: &[u8]) -> Option<&'a [u8]> {
    let (body, sum) = file.split_at_checked(file.len().checked_sub(8)?)?;
    if checksum(body).to_le_bytes() != sum {
        return None;
    }
    let rest = body.strip_prefix(MAGIC)?;
    let part = |rest: &mut &'a [u8]| -> Option<&'a [u8]> {
        let (length, tail) = rest.split_at_checked(8)?;
        let length = usize::try_from(u64::from_le_bytes(length.try_into().ok()?)).ok()?;
        let (part, tail) = tail.split_at_checked(length)?;
        *rest = tail;
        Some(part)
    };
    let mut rest = rest;
    let (written_for, payload) = (part(&mut rest)?, part(&mut rest)?);
    (written_for == key && rest.is_empty()).then_some(payload)
}

/// The checksum of an entry's body (it catches a torn or damaged file; the
/// key is compared in full).
fn checksum(bytes: &[u8]) -> u64 {
    xxhash_rust::xxh3::xxh3_64(bytes)
}

/// The file name of `key`'s entry of `kind`: 32 hex digits of the key's
/// 128-bit hash (a clash costs a miss only: the file holds its whole key).
fn file_name(key: &[u8], kind: &str) -> String {
    format!("{:032x}.{kind}", xxhash_rust::xxh3::xxh3_128(key))
}

/// The cache directory (see [`CodeCache::from_environment`]).
fn directory() -> Option<PathBuf> {
    let var = |name: &str| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    if let Some(dir) = var("VIB_CACHE_DIR") {
        return Some(dir);
    }
    if cfg!(windows) {
        return var("LOCALAPPDATA").map(|d| d.join("vib").join("cache"));
    }
    if cfg!(target_os = "macos") {
        return var("HOME").map(|h| h.join("Library").join("Caches").join("vib"));
    }
    match var("XDG_CACHE_HOME").filter(|d| d.is_absolute()) {
        Some(dir) => Some(dir.join("vib")),
        None => var("HOME").map(|h| h.join(".cache").join("vib")),
    }
}

/// This executable's size, modification time and file id (a rebuilt or
/// replaced `vib` has other ones), with its version.
fn build_identity() -> Option<Vec<u8>> {
    let metadata = std::fs::metadata(std::env::current_exe().ok()?).ok()?;
    let modified = metadata
        .modified()
        .ok()?
        .duration_since(std::time::UNIX_EPOCH)
        .ok()?;
    let mut key = format!("vib {}\n", env!("CARGO_PKG_VERSION")).into_bytes();
    key.extend(metadata.len().to_le_bytes());
    key.extend(modified.as_nanos().to_le_bytes());
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        key.extend(metadata.dev().to_le_bytes());
        key.extend(metadata.ino().to_le_bytes());
    }
    Some(key)
}

/// True when only its owner may write into `dir` (the cache holds code
/// the process runs).
fn private(dir: &std::path::Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::metadata(dir).is_ok_and(|m| m.is_dir() && m.permissions().mode() & 0o022 == 0)
    }
    #[cfg(not(unix))]
    {
        dir.is_dir()
    }
}

/// Creates `dir` (and its parents) readable and writable by its owner only.
fn create_private_dir(dir: &std::path::Path) -> std::io::Result<()> {
    let mut builder = std::fs::DirBuilder::new();
    builder.recursive(true);
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
    builder.create(dir)
}

/// A new file at `path` (an error if one is there), for its owner only.
fn create_new(path: &std::path::Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.write(true).create_new(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::mode(&mut options, 0o600);
    options.open(path)
}
