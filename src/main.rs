//! The `vib` binary: everything is in [`vib::cli`].

fn main() {
    std::process::exit(vib::cli::main());
}
