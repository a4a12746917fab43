//! The `vib` command end to end, through the built binary: exit statuses,
//! file handling, `simulate`, `sweep` and `identify`.
//!
//! Where a new integration test goes (one binary per folder, so the crate is
//! linked four times, not once per file):
//! - a test that runs the `vib` binary: a module here, `tests/cli/`;
//! - an insta snapshot of a command's whole output: `tests/output/`;
//! - a property test (proptest): `tests/props/`;
//! - a test of the library API without the binary: `tests/library/`.
//!
//! Shared helpers (the binary, example paths, checked models) live in
//! `tests/common/mod.rs`. Insta names a snapshot after the module path, so a
//! snapshot of `tests/cli/sweep_identify.rs` is
//! `tests/cli/snapshots/cli__sweep_identify__NAME.snap`.

#[path = "../common/mod.rs"]
mod common;

mod check;
#[cfg(feature = "jit")]
mod code_cache;
mod export_cli;
mod export_run;
mod frf;
mod lsp;
mod nvim;
mod periodic;
mod plots;
mod readme_output;
mod simulate;
mod student;
mod student2;
mod studies;
mod sweep;
mod sweep_identify;
