//! The library API without the binary: the checked model, the course's
//! numbers through `check_source` + `analyze`, the derived equations against
//! hand derivations, the symbolic Lagrange equations, Coulomb contacts
//! against closed forms, gyroscopic, circulatory and non-proportionally
//! damped linearisations against closed forms, and malformed input.
//! Where other tests go: see `tests/cli/main.rs`.

#[path = "../common/mod.rs"]
mod common;

mod bad_inputs;
#[cfg(feature = "jit")]
mod code_cache;
mod constraints;
mod constraints_follow;
mod contacts;
mod course_examples;
mod derivation;
mod floquet;
mod forced;
mod layout;
mod linear_systems;
mod model;
mod readme_example;
mod simulate_held;
mod studies;
mod studies_floquet;
mod symbolic_derive;
mod tidy;
mod typed_errors;
