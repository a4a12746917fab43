//! Snapshot of the rendered diagnostics of every bad model in
//! examples/errors/: one mistake each (some with several), reviewed by hand.

use vib::diagnostics::render;
use vib::model::check_source;

#[test]
fn bad_models_render_their_errors() {
    insta::glob!("../../examples/errors", "**/*.vib", |path| {
        let source = std::fs::read_to_string(path).unwrap_or_default();
        let name = path
            .strip_prefix(env!("CARGO_MANIFEST_DIR"))
            .unwrap_or(path)
            .display()
            .to_string();
        let rendered = match check_source(&source, &[]) {
            Ok(_) => panic!("{name} should not check"),
            Err(diagnostics) => render(&name, &source, &diagnostics),
        };
        insta::assert_snapshot!(rendered);
    });
}
