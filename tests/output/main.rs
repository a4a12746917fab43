//! Reviewed insta snapshots of the commands' whole output: `vib analyze` and
//! `vib eom` on every example, and the rendered errors of every bad model in
//! `examples/errors/`.
//!
//! A new example in `examples/*.vib` gets its snapshots from the globs here;
//! its files are `tests/output/snapshots/output__MODULE__TEST@FILE.snap`
//! (insta names them after the module path). Where other tests go: see
//! `tests/cli/main.rs`.

#[path = "../common/mod.rs"]
mod common;

mod analyze;
mod eom;
mod errors;
mod export;
mod frf;
mod studies;
mod sweep;
