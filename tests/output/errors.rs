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

/// The first hint printed for `examples/errors/student/NAME`.
fn hint_of(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/errors/student")
        .join(name);
    let source = std::fs::read_to_string(&path).unwrap_or_default();
    match check_source(&source, &[]) {
        Ok(_) => panic!("{name} should not check"),
        Err(diagnostics) => {
            let rendered = render(name, &source, &diagnostics);
            rendered
                .lines()
                .find_map(|line| line.trim_start().strip_prefix("= hint: "))
                .unwrap_or_default()
                .to_string()
        }
    }
}

#[test]
fn theta_written_for_a_coordinate_named_theta_suggests_theta_not_g() {
    assert_eq!(hint_of("greek_spelling.vib"), "did you mean 'theta'?");
}

#[test]
fn dot_notation_says_how_to_write_the_velocity() {
    assert_eq!(
        hint_of("dot_velocity.vib"),
        "a velocity is written with a prime: x'"
    );
    assert!(hint_of("dot_acceleration.vib").starts_with("only first derivatives are written: x'"));
}

#[test]
fn init_without_commas_says_the_comma_is_missing() {
    let hint = hint_of("init_missing_comma.vib");
    assert!(hint.contains("separated by commas"), "{hint}");
    assert!(!hint.contains("juxtaposition"), "{hint}");
}

#[test]
fn a_damper_in_a_potential_is_told_about_the_velocity_not_the_units() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/errors/student/damper_in_potential.vib");
    let source = std::fs::read_to_string(path).unwrap_or_default();
    let diagnostics = check_source(&source, &[]).err().unwrap_or_default();
    let first = render("f", &source, &diagnostics);
    let first = first.lines().next().unwrap_or_default();
    assert!(
        first.ends_with("error: a potential term cannot depend on a velocity"),
        "{first}"
    );
    assert!(hint_of("damper_in_potential.vib").contains("dissipation"));
}

#[test]
fn megagram_is_never_offered_milligram() {
    let hint = hint_of("megagram.vib");
    assert!(
        hint.contains("megagram") && hint.contains("1000 kg"),
        "{hint}"
    );
    assert!(!hint.contains("did you mean"), "{hint}");
}

#[test]
fn typical_typing_slips_each_get_the_fix() {
    assert_eq!(hint_of("grams_as_gm.vib"), "a gram is 'g'");
    assert!(hint_of("decimal_comma.vib").contains("2.5, not 2,5"));
    assert!(hint_of("unit_power_without_caret.vib").contains("s^2"));
    assert!(hint_of("one_half_character.vib").contains("1/2"));
    assert!(hint_of("typographic_quote.vib").contains("ASCII apostrophe"));
}
