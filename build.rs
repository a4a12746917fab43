//! Links the `vib` binary as a position-dependent executable on Linux: a
//! PIE of this size carries ~12 700 relative relocations that the dynamic
//! loader applies (and copies pages for) at every start, about 0.8 ms of a
//! 2 ms `vib check`. Library, tests and benches are unaffected.

fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let env = std::env::var("CARGO_CFG_TARGET_ENV").unwrap_or_default();
    if os == "linux" && env == "gnu" {
        println!("cargo:rustc-link-arg-bins=-no-pie");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
