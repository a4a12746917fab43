//! Property tests (proptest) of the front end (whole files, statements), of
//! the symbolic core, of the Coulomb contacts and of the machine code
//! against the tape interpreter (and the switch from one to the other).
//!
//! Each module keeps the seeds of past failures beside its source, as
//! `tests/props/MODULE.proptest-regressions` (see [`config`]); commit them.
//! Where other tests go: see `tests/cli/main.rs`.

#[path = "../common/mod.rs"]
mod common;
#[path = "../../benches/models/mod.rs"]
mod models;

mod contacts;
mod floquet;
mod frontend;
mod layout;
#[cfg(feature = "jit")]
mod native;
mod statements;
mod store;
#[cfg(feature = "jit")]
mod switch;
mod symbolic;

use proptest::test_runner::{Config, FileFailurePersistence};

/// `cases` random cases per property, and the regression seeds read from and
/// written to the file beside the module's source (proptest's default would
/// look for a sibling `proptest-regressions/` folder because this binary has
/// a `main.rs`).
pub fn config(cases: u32) -> Config {
    Config {
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..Config::with_cases(cases)
    }
}
