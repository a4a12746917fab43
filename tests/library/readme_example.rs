//! The README's library example is the crate-root doctest of `src/lib.rs`
//! (which `cargo test --doc` compiles and runs): the two must not drift.

/// The first ```rust block after `marker`, in `text` (README form).
fn first_rust_block_after(text: &str, marker: &str) -> String {
    let start = text.find(marker).expect("the marker is present");
    let rest = &text[start..];
    let open = rest.find("```rust\n").expect("a rust block follows") + "```rust\n".len();
    let close = rest[open..].find("```").expect("the block is closed");
    rest[open..open + close].to_string()
}

#[test]
fn readme_library_example_is_the_crate_doctest() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md"))
        .expect("README.md is readable");
    let lib = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/src/lib.rs"))
        .expect("src/lib.rs is readable");
    let doc: String = lib
        .lines()
        .filter_map(|line| line.strip_prefix("//!"))
        .map(|line| format!("{}\n", line.strip_prefix(' ').unwrap_or(line)))
        .collect();
    let open = doc.find("```\n").expect("lib.rs has a doctest") + "```\n".len();
    let close = doc[open..].find("```").expect("the doctest is closed");
    let doctest = &doc[open..open + close];
    let example = first_rust_block_after(&readme, "## The library");
    assert_eq!(
        example, doctest,
        "README's library example differs from lib.rs's doctest"
    );
    assert!(
        example.contains("use vib::"),
        "the example uses the crate-root API"
    );
}
