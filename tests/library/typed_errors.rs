//! The typed errors of the library: `check_source_detailed` gives each
//! error as a `ModelError` (a `SyntaxError` or a `CheckProblem`) with its
//! data, and the diagnostic of each carries the same stable code. The
//! integrators' option errors name the setting as a value, not a flag; a
//! simulation's or a frequency sweep's failure carries the error of the
//! stage that failed; so do an identification's refusal, a failed
//! evaluation, a sweep row's failure, and the notes of an analysis carry
//! their data.

use vib::Diagnostic;
use vib::model::{
    CheckError, CheckProblem, Energy, ModelError, NameHint, check_source, check_source_detailed,
};
use vib::syntax::{FoundHint, StatementEnd, SyntaxError};
use vib::units::Dimension;

const HEAD: &str = "param m = 1 kg\nparam k = 1 N/m\ncoord x m\nkinetic 1/2*m*x'^2\n";

fn model_errors(source: &str) -> Vec<ModelError> {
    match check_source_detailed(source, &[]) {
        Err(CheckError::Model(errors)) => errors,
        Err(CheckError::Usage(error)) => panic!("a usage error: {error}"),
        Ok(_) => panic!("expected errors in {source:?}"),
    }
}

/// The slice of `source` an error points at.
fn at(source: &str, error: &ModelError) -> String {
    let span = error.span();
    source.get(span.start..span.end).unwrap_or("").to_string()
}

#[test]
fn an_unknown_name_carries_the_name_and_its_suggestion() {
    let source = format!("{HEAD}potential 1/2*kk*x^2\n");
    let errors = model_errors(&source);
    let [error] = errors.as_slice() else {
        panic!("{errors:?}")
    };
    match error {
        ModelError::Check(CheckProblem::UnknownName { name, hint, .. }) => {
            assert_eq!(name, "kk");
            // 'k' is one letter: no did-you-mean (§4), the declaration.
            assert_eq!(
                hint,
                &Some(NameHint::Declare {
                    name: "kk".to_string(),
                    unit: Some("N/m".to_string())
                })
            );
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(at(&source, error), "kk");
    assert_eq!(error.code(), "unknown-name");
    assert_eq!(error.to_string(), "unknown name 'kk'");
}

#[test]
fn a_second_declaration_points_at_the_first() {
    let source = format!("{HEAD}param k = 2 N/m\n");
    let errors = model_errors(&source);
    let first = source.find("k =").unwrap_or(0);
    match errors.as_slice() {
        [
            ModelError::Check(CheckProblem::DeclaredTwice {
                name,
                first: Some(span),
                ..
            }),
        ] => {
            assert_eq!(name, "k");
            assert_eq!(span.start, first);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_energy_of_the_wrong_dimension_carries_both_dimensions() {
    let source = format!("{HEAD}potential k*x\n");
    match model_errors(&source).as_slice() {
        [ModelError::Check(CheckProblem::EnergyDimension { energy, found, .. })] => {
            assert_eq!(*energy, Energy::Potential);
            assert_eq!(*found, Dimension::ENERGY / Dimension::LENGTH);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn syntax_errors_are_typed_with_what_was_found() {
    let source = format!("{HEAD}potential 1/2*k*x^2\ninit x = 2,5 m\n");
    let errors = model_errors(&source);
    match errors.as_slice() {
        [ModelError::Syntax(SyntaxError::Unexpected { found, hint, .. })] => {
            assert_eq!(found, "5");
            assert_eq!(hint, &Some(FoundHint::DecimalComma));
        }
        other => panic!("{other:?}"),
    }
    let source = format!("{HEAD}potential 1/2*k*(x^2\n");
    match model_errors(&source).as_slice() {
        [
            ModelError::Syntax(SyntaxError::UnexpectedEnd {
                end,
                unclosed_paren,
                ..
            }),
        ] => {
            assert_eq!(*end, StatementEnd::FileEnd);
            assert!(unclosed_paren);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn diagnostics_render_the_typed_errors_and_carry_their_codes() {
    let source = format!("{HEAD}potential 1/2*kk*x^2 + k*x\nforce y = 1\n");
    let errors = model_errors(&source);
    let from_typed: Vec<Diagnostic> = errors.iter().map(ModelError::to_diagnostic).collect();
    let Err(diagnostics) = check_source(&source, &[]) else {
        panic!("expected errors")
    };
    assert_eq!(diagnostics, from_typed);
    let codes: Vec<&str> = diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["unknown-name", "unknown-coordinate"]);
    for (error, diagnostic) in errors.iter().zip(&diagnostics) {
        assert_eq!(diagnostic.message, error.to_string());
        assert_eq!(diagnostic.span, error.span());
    }
}

/// A caller's own spelling of the integration settings.
fn shouted(setting: vib::setting::Setting) -> &'static str {
    use vib::setting::Setting;
    match setting {
        Setting::Dt => "--DT",
        Setting::Every => "--EVERY",
        Setting::Rtol => "--RTOL",
        Setting::Atol => "--ATOL",
        _ => "--OTHER",
    }
}

#[test]
fn a_numeric_option_error_names_the_setting_as_a_value_not_a_flag() {
    use vib::setting::Setting;
    use vib::{CompiledSystem, NumericError, Options, derive, integrate};
    let source = format!("{HEAD}potential 1/2*k*x^2\ninit x = 1 m\n");
    let model = check_source(&source, &[]).expect("a valid model");
    let derived = derive(&model).expect("derivable");
    let mut system = CompiledSystem::new(&derived, &model).expect("compilable");
    let start = system.initial_state();
    let cases = [
        (Setting::Dt, -1.0, "dt must be a positive number, not -1"),
        (
            Setting::Every,
            0.0,
            "every must be a positive number, not 0",
        ),
        (
            Setting::Rtol,
            f64::NAN,
            "rtol must be a positive number, not NaN",
        ),
        (Setting::Atol, -2.0, "atol must be zero or positive, not -2"),
    ];
    for (setting, value, text) in cases {
        let mut options = Options::new(1.0);
        match setting {
            Setting::Dt => options.dt = Some(value),
            Setting::Every => options.every = Some(value),
            Setting::Rtol => options.rtol = value,
            _ => options.atol = value,
        }
        let error = integrate(&mut system, 0.0, &start, &options, &mut |_, _| {})
            .expect_err("invalid options");
        match &error {
            NumericError::OutOfRange {
                setting: s,
                value: v,
            } => {
                assert_eq!(*s, setting);
                assert!(v.to_bits() == value.to_bits(), "{v} for {value}");
            }
            other => panic!("{other:?}"),
        }
        let message = error.to_string();
        assert_eq!(message, format!("invalid simulation options: {text}"));
        assert!(!message.contains("--"), "{message}");
        let flagged = error.describe(shouted);
        let name = format!("--{} must be", setting.name().to_uppercase());
        assert!(flagged.contains(&name), "{flagged}");
    }
    let fixed = NumericError::EveryNotMultiple {
        every: 0.3,
        dt: 0.2,
    };
    assert_eq!(
        fixed.to_string(),
        "every 0.3 s is not a whole multiple of dt 0.2 s; choose every = k*dt for a whole number k"
    );
}

#[test]
fn simulation_notes_and_errors_name_settings_as_values() {
    use vib::analysis::simulation::{
        CollectedRows, Note, Settings, SimulateError, StepFrom, simulate,
    };
    let source = format!("{HEAD}potential 1/2*k*x^2\ninit x = 1 m\n");
    let model = check_source(&source, &[]).expect("a valid model");
    let mut settings = Settings {
        method: vib::Method::Rk4,
        dt: None,
        rtol: 1e-8,
        atol: 1e-10,
        t_end: None,
        every: None,
        linear_about: None,
        backend: vib::symbolic::Backend::Interpreter,
    };
    let run = simulate(&model, &settings, &mut CollectedRows::default()).expect("runs");
    let period = std::f64::consts::TAU;
    match run.notes.as_slice() {
        [
            Note::TEnd {
                t_end,
                slowest: Some(slow),
                capped: None,
            },
            Note::Dt {
                dt,
                from: StepFrom::ShortestPeriod(p),
                shortened: None,
            },
        ] => {
            assert!((t_end - 10.0 * period).abs() < 1e-9 && (slow - 1.0).abs() < 1e-9);
            assert!((dt - period / 100.0).abs() < 1e-12 && (p - period).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    for note in &run.notes {
        let text = note.to_string();
        assert!(
            text.starts_with("t_end ") || text.starts_with("dt "),
            "{text}"
        );
        assert!(!text.contains("--"), "{text}");
    }
    settings.linear_about = Some(vec![0.5]);
    let error =
        simulate(&model, &settings, &mut CollectedRows::default()).expect_err("no equilibrium");
    assert!(
        matches!(error, SimulateError::NotAnEquilibrium { .. }),
        "{error:?}"
    );
    assert!(!error.to_string().contains("--"), "{error}");
}

#[test]
fn a_requested_point_that_is_no_equilibrium_is_a_typed_note() {
    use vib::analysis::driver::Note;
    let source = format!("{HEAD}potential 1/2*k*x^2\n");
    let model = check_source(&source, &[]).expect("a valid model");
    let analysis = vib::analyze(&model, &[vec![0.5]]).expect("analysable");
    let notes: Vec<&Note> = analysis
        .notes
        .iter()
        .filter(|n| matches!(n, Note::NotAnEquilibrium { .. }))
        .collect();
    assert_eq!(notes.len(), 1, "{:?}", analysis.notes);
    let text = notes[0].to_string();
    assert!(
        text.contains("given with at is not an equilibrium"),
        "{text}"
    );
    assert!(!text.contains("--"), "{text}");
}

#[test]
fn a_frequency_sweep_of_a_parameter_that_is_no_frequency_is_typed() {
    use vib::analysis::forced::{Drive, SweepFailure, frequency_sweep};
    let source = format!(
        "{HEAD}param F = 1 N\nparam w = 2 rad/s\nparam c = 0.1 N*s/m\npotential 1/2*k*x^2\ndissipation 1/2*c*x'^2\nforce x = F*cos(w*t)\n"
    );
    let model = check_source(&source, &[]).expect("a valid model");
    let mut derived = vib::derive(&model).expect("derivable");
    let k = model.params.iter().position(|p| p.name == "k").expect("k");
    let error = frequency_sweep(
        &model,
        &mut derived,
        &Drive::Parameter(k),
        &[1.0, 2.0],
        None,
    )
    .expect_err("k is no frequency");
    match &error {
        SweepFailure::NotAFrequency {
            name, suggestion, ..
        } => {
            assert_eq!(name, "k");
            assert_eq!(suggestion.as_deref(), Some("w"));
        }
        other => panic!("{other:?}"),
    }
    assert!(error.is_usage());
    let text = error.to_string();
    assert!(text.starts_with("param: 'k' is not a frequency"), "{text}");
    assert!(!text.contains("--"), "{text}");
}

/// A model whose constant let `a` has lost its value: [`vib::derive`]
/// refuses it (the checker never gives one, so the test removes it).
fn model_without_a_constant() -> vib::Model {
    let source = format!("{HEAD}let a = 2*k\npotential 1/2*a*x^2\ninit x = 1 m\n");
    let mut model = check_source(&source, &[]).expect("a valid model");
    for l in &mut model.lets {
        l.value = None;
    }
    model
}

#[test]
fn a_simulation_names_the_stage_that_failed_with_its_error() {
    use std::error::Error;
    use vib::MechanicsError;
    use vib::analysis::simulation::{CollectedRows, Settings, SimulateError, simulate};
    let settings = Settings {
        method: vib::Method::Rk45,
        dt: None,
        rtol: 1e-8,
        atol: 1e-10,
        t_end: Some(1.0),
        every: None,
        linear_about: None,
        backend: vib::symbolic::Backend::Interpreter,
    };
    let error = simulate(
        &model_without_a_constant(),
        &settings,
        &mut CollectedRows::default(),
    )
    .expect_err("no value for a");
    let message = "the constant 'a' has no finite value";
    match &error {
        SimulateError::Derive(MechanicsError::ConstantWithoutValue { name }) => {
            assert_eq!(name, "a")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(error.to_string(), message);
    let source = error.source().map(|s| s.to_string());
    assert_eq!(source.as_deref(), Some(message));
    for stage in [SimulateError::Compile, SimulateError::Linearize] {
        let error = stage(MechanicsError::NotNumeric {
            symbol: "z".to_string(),
        });
        assert_eq!(error.to_string(), "cannot evaluate 'z' numerically");
        assert_eq!(error.describe(shouted), error.to_string());
        assert!(error.source().is_some(), "{error:?}");
    }
}

#[test]
fn a_frequency_sweep_carries_the_error_of_the_stage_that_failed() {
    use std::error::Error;
    use vib::analysis::AnalysisError;
    use vib::analysis::forced::{Drive, SweepFailure, frequency_sweep};
    // y's kinetic terms cancel: the checker passes it, the analysis finds no inertia.
    let source = format!(
        "{HEAD}coord y m\nkinetic 1/2*m*y'^2 - 1/2*m*y'^2\npotential 1/2*k*x^2 + 1/2*k*y^2\n"
    );
    let model = check_source(&source, &[]).expect("a valid model");
    let mut derived = vib::derive(&model).expect("derivable");
    let error = frequency_sweep(&model, &mut derived, &Drive::Input(0), &[1.0, 2.0], None)
        .expect_err("y has no inertia");
    match &error {
        SweepFailure::Analyze(vib::AnalyzeError::Numeric(AnalysisError::NoInertia {
            coordinate,
        })) => assert_eq!(coordinate, "y"),
        other => panic!("{other:?}"),
    }
    assert!(!error.is_usage());
    let message = "coordinate 'y' has no inertia: the mass matrix is not positive definite";
    assert_eq!(error.to_string(), message);
    assert_eq!(error.describe(shouted), message);
    assert_eq!(
        error.source().map(|s| s.to_string()).as_deref(),
        Some(message)
    );

    let forced = format!(
        "{HEAD}param F = 1 N\nparam w = 2 rad/s\nparam c = 0.1 N*s/m\npotential 1/2*k*x^2\ndissipation 1/2*c*x'^2\nforce x = F*cos(w*t)\n"
    );
    let model = check_source(&forced, &[]).expect("a valid model");
    let mut derived = vib::derive(&model).expect("derivable");
    let error = frequency_sweep(&model, &mut derived, &Drive::Parameter(99), &[1.0], None)
        .expect_err("no parameter 99");
    assert_eq!(
        error,
        SweepFailure::NotAParameter {
            index: 99,
            name: String::new()
        }
    );
    assert!(error.is_usage());
    assert_eq!(error.to_string(), "'' is not a parameter");

    let failed = vib::derive(&model_without_a_constant()).expect_err("no value for a");
    let error = SweepFailure::Derive(failed);
    assert!(!error.is_usage());
    assert_eq!(error.to_string(), "the constant 'a' has no finite value");
    let rest = [
        (
            SweepFailure::NonFiniteLinearisation,
            "the linearisation is not finite",
        ),
        (
            SweepFailure::UnboundForcing {
                symbol: "z".to_string(),
            },
            "the forcing depends on 'z'",
        ),
    ];
    for (error, message) in rest {
        assert!(!error.is_usage());
        assert_eq!(error.to_string(), message);
        assert_eq!(error.describe(shouted), message);
    }
}

#[test]
fn a_compiled_system_reports_wrong_sizes_as_typed_option_errors() {
    use vib::NumericError;
    use vib::numeric::{MechanicalSystem, OptionsError};
    let source = format!(
        "{HEAD}param mu = 0.1 N\npotential 1/2*k*x^2\nforce x = -mu*sign(x')\ninit x = 1 m\n"
    );
    let model = check_source(&source, &[]).expect("a valid model");
    let derived = vib::derive(&model).expect("derivable");
    let mut system = vib::CompiledSystem::new(&derived, &model).expect("compiles");
    assert_eq!(system.contacts().len(), 1);
    let error = system
        .contact_forces(0.0, &[0.0], &[0.0], &mut [0.0; 3])
        .expect_err("3 entries for 1 contact of 1 coordinate");
    assert_eq!(
        error,
        NumericError::InvalidOptions(OptionsError::ContactForces {
            entries: 3,
            contacts: 1
        })
    );
    assert_eq!(
        error.to_string(),
        "invalid simulation options: 3 contact force entries for 1 contacts"
    );
    let error = vib::OdeSystem::rhs(&mut system, 0.0, &[0.0; 3], &mut [0.0; 3])
        .expect_err("a state of 3 for 1 coordinate");
    assert_eq!(
        error,
        NumericError::InvalidOptions(OptionsError::StateLength {
            length: 3,
            coordinates: 1
        })
    );
}

#[test]
fn derivation_and_export_errors_are_typed() {
    use vib::MechanicsError;
    use vib::report::export::{ExportError, Language, export};
    // 2 100 lets each adding to the last: deeper than derivation recurses.
    let mut source = String::from("param m = 1 kg\nparam k = 1 N/m\ncoord x m\nlet a0 = x\n");
    for i in 1..2100 {
        source.push_str(&format!("let a{i} = a{} + x\n", i - 1));
    }
    source.push_str("kinetic 1/2*m*x'^2\npotential 1/2*k*a2099^2\n");
    // Deep input runs on the large stack, as the binary runs it.
    let (derived, exported) = vib::stack::with_large_stack(|| {
        let model = check_source(&source, &[]).expect("a valid model");
        let derived = vib::derive(&model).err();
        (derived, export(&model, "deep.vib", Language::C))
    });
    assert!(
        matches!(derived, Some(MechanicsError::TooDeep { limit: 2000 })),
        "{derived:?}"
    );
    match &exported {
        Err(ExportError::Derive(MechanicsError::TooDeep { limit })) => assert_eq!(*limit, 2000),
        other => panic!("{:?}", other.as_ref().err()),
    }
    assert_eq!(
        exported.err().map(|e| e.to_string()).as_deref(),
        Some("an expression is nested more than 2000 levels deep")
    );
}

#[test]
fn identify_errors_are_located_kinds_with_their_data() {
    use vib::analysis::identify::{IdentifyProblem, identify};
    let error_of = |text: &str, column: Option<&str>| match identify(text, column) {
        Ok(found) => panic!("expected an error, got {found:?}"),
        Err(error) => error,
    };
    let error = error_of("t,x\n0,1\n0.2,2\n0.1,3\n", None);
    assert_eq!((error.line, error.column.as_deref()), (Some(4), Some("t")));
    assert_eq!(
        error.kind,
        IdentifyProblem::TimeNotIncreasing {
            time: 0.1,
            previous: 0.2,
            previous_line: 3
        }
    );
    assert_eq!(
        error.to_string(),
        "line 4, column 't': time 0.1 is not after 0.2 on line 3; time must be strictly increasing"
    );
    let error = error_of("t;x\n0;1\n", None);
    assert_eq!(
        error.kind,
        IdentifyProblem::TooFewColumns {
            columns: 1,
            semicolons: true
        }
    );
    let error = error_of("t,x,y\n0,1,2\n0.1,2,3\n", Some("xx"));
    match &error.kind {
        IdentifyProblem::NoSuchColumn {
            signal_columns,
            suggestion,
        } => {
            assert_eq!(signal_columns, &["x", "y"]);
            assert_eq!(suggestion.as_deref(), Some("x"));
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(
        error.to_string(),
        "column 'xx': no such column; the signal columns are 'x', 'y'; did you mean 'x'?"
    );
    let error = error_of("t [kg],x\n0,1\n", None);
    assert_eq!(
        error.kind,
        IdentifyProblem::NotATimeUnit {
            unit: "kg".to_string()
        }
    );
    let error = error_of("t,x\n0,1\n0.1,2,3\n", None);
    assert_eq!(
        error.kind,
        IdentifyProblem::FieldCount {
            fields: 3,
            header: 2
        }
    );
    assert_eq!(
        error.to_string(),
        "line 3: 3 field(s), but the header has 2"
    );
    let flat: String = std::iter::once("t,x\n".to_string())
        .chain((0..100).map(|i| format!("{},1\n", i as f64 * 0.01)))
        .collect();
    assert_eq!(
        error_of(&flat, None).kind,
        IdentifyProblem::TooFewPeaks { found: 0 }
    );
}

#[test]
fn identify_problems_that_no_csv_reaches_keep_their_words() {
    use vib::analysis::identify::{IdentifyError, IdentifyProblem};
    let cases = [
        (IdentifyProblem::BadHeader, "bad header"),
        (
            IdentifyProblem::MalformedCsv {
                detail: "invalid UTF-8".to_string(),
            },
            "malformed CSV: invalid UTF-8",
        ),
        (
            IdentifyProblem::TooLarge,
            "the values are too large to process",
        ),
        (
            IdentifyProblem::NotProcessable,
            "the values are too large or too close together to process",
        ),
    ];
    for (kind, words) in cases {
        assert_eq!(kind.to_string(), words);
        let located = IdentifyError {
            line: Some(2),
            column: Some("x".to_string()),
            kind,
        };
        assert_eq!(located.to_string(), format!("line 2, column 'x': {words}"));
    }
}

#[test]
fn an_evaluation_failure_carries_its_cause_as_data() {
    use vib::numeric::{EvaluationError, NumericError};
    let error = NumericError::Evaluation {
        t: 0.25,
        cause: EvaluationError::StuckContactsDependent {
            contacts: vec!["x'".to_string(), "x' - y'".to_string()],
        },
    };
    let NumericError::Evaluation { t, cause } = &error else {
        panic!("{error:?}")
    };
    assert_eq!(*t, 0.25);
    let EvaluationError::StuckContactsDependent { contacts } = cause else {
        panic!("{cause:?}")
    };
    assert_eq!(contacts, &["x'", "x' - y'"]);
    assert_eq!(
        error.to_string(),
        "the equations cannot be evaluated at t = 0.25 s: the stuck contacts sign(x'), \
         sign(x' - y') cannot be held: their friction forces do not act on their relative \
         velocities independently"
    );
}

#[test]
fn a_sweep_row_that_fails_carries_the_error_of_its_stage() {
    use vib::analysis::sweep::{RowFailure, RowOutcome, SweepParameter, sweep};
    use vib::analysis::{AnalysisError, AnalyzeError};
    let source = "model \"Two lets of 1/(a - 2)\"
param m = 1 kg
param a = 1
param k0 = 100 N/m
let k = k0/(a - 2)
let k2 = k0/(a - 2)
coord x m
kinetic 1/2*m*x'^2
potential 1/2*k*x^2 + 1/2*k2*x^2
";
    let parameter = SweepParameter {
        name: "a".to_string(),
        values: vec![1.0, 2.0, 3.0],
        unit: None,
        text: "a=1:3:1".to_string(),
    };
    let result = match sweep(source, &[], &parameter, &|| {}) {
        Ok(result) => result,
        Err(error) => panic!("{error}"),
    };
    let failed: Vec<&RowFailure> = result
        .rows
        .iter()
        .filter_map(|row| match &row.outcome {
            RowOutcome::Failed(failure) => Some(failure),
            RowOutcome::Analysed(_) => None,
        })
        .collect();
    let [failure] = failed.as_slice() else {
        panic!("{failed:?}")
    };
    let RowFailure::Model(errors) = failure else {
        panic!("{failure:?}")
    };
    let names: Vec<&str> = errors
        .iter()
        .map(|error| match error {
            ModelError::Check(CheckProblem::LetNotFinite { name, .. }) => name.as_str(),
            other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(names, ["k", "k2"]);
    assert_eq!(
        failure.to_string(),
        "the model has errors: 'k' does not evaluate to a finite number; \
         'k2' does not evaluate to a finite number"
    );
    // The other stages' errors are the reason as they word themselves.
    let analyze = RowFailure::Analyze(AnalyzeError::Numeric(AnalysisError::NoInertia {
        coordinate: "x".to_string(),
    }));
    assert_eq!(
        analyze.to_string(),
        "coordinate 'x' has no inertia: the mass matrix is not positive definite"
    );
    let unknown = RowFailure::Override(vib::model::OverrideError::UnknownParameter {
        name: "b".to_string(),
        detail: String::new(),
    });
    assert_eq!(unknown.to_string(), "'b' is not a parameter of this model");
}

fn analysis_notes(source: &str) -> Vec<vib::analysis::driver::Note> {
    let model = match check_source(source, &[]) {
        Ok(model) => model,
        Err(error) => panic!("{error:?}"),
    };
    match vib::analyze(&model, &[]) {
        Ok(analysis) => analysis.notes,
        Err(error) => panic!("{error}"),
    }
}

#[test]
fn the_notes_of_an_analysis_are_typed_with_their_data() {
    use vib::analysis::driver::Note;
    use vib::analysis::forced::SteadyNote;
    let driven = format!(
        "{HEAD}potential 1/2*k*x^2\nparam F0 = 1 N\nparam w = 2 rad/s\nforce x = F0*cos(w*t)\n"
    );
    assert_eq!(
        analysis_notes(&driven),
        [
            Note::TimeTermsLeftOut {
                statements: vec!["force x".to_string()]
            },
            Note::SteadyState(SteadyNote::NotAsymptoticallyStable { number: 1 }),
        ]
    );
    let friction = format!("{HEAD}potential 1/2*k*x^2\nparam F = 1 N\nforce x = -F*sign(x')\n");
    let notes = analysis_notes(&friction);
    let [
        Note::FrictionBand {
            force,
            stiffness,
            coordinate,
            unit,
            ..
        },
    ] = notes.as_slice()
    else {
        panic!("{notes:?}")
    };
    assert_eq!((*force, *stiffness), (1.0, 1.0));
    assert_eq!((coordinate.as_str(), unit.as_str()), ("x", "m"));
    assert_eq!(
        notes[0].to_string(),
        "the linearisation leaves out the Coulomb friction (`sign` terms): with the friction \
         force F = 1 N at rest the amplitude falls by 4F/K = 4 m per cycle, and the motion ends \
         within |x - 0| <= F/K = 1 m"
    );
    let free =
        "param m = 1 kg\nparam k = 0 N/m\ncoord x m\nkinetic 1/2*m*x'^2\npotential 1/2*k*x^2\n";
    assert_eq!(
        analysis_notes(free),
        [Note::NotIsolated {
            stability_undetermined: true
        }]
    );
}

#[test]
fn notes_no_example_reaches_keep_their_words() {
    use vib::analysis::driver::Note;
    use vib::analysis::forced::SteadyNote;
    let cases = [
        (
            Note::TimeTermsLeftOut {
                statements: vec!["potential".to_string(), "force x".to_string()],
            },
            "the terms of `potential`, `force x` that depend on t are left out of the equilibria \
             and the linearisation",
        ),
        (
            Note::ParametricLeftOut,
            "some time-dependent terms multiply the coordinates (parametric excitation): that is \
             no harmonic forcing, and the linearisation leaves it out",
        ),
        (
            Note::SearchBudget,
            "the equilibrium search reached its budget: there may be equilibria it did not find",
        ),
        (
            Note::NotIsolated {
                stability_undetermined: false,
            },
            "the equilibria are not isolated (a coordinate has no restoring force): one point is \
             reported",
        ),
        (
            Note::GyroscopicStabilisation {
                requested: true,
                number: 2,
            },
            "point 2 is stable by gyroscopic stabilisation: its stiffness matrix is not positive \
             definite, the gyroscopic terms keep the motion bounded",
        ),
        (
            Note::SingularMass {
                requested: false,
                number: 1,
                point: "θ = 0, φ = 0".to_string(),
                coordinates: vec!["φ".to_string()],
            },
            "the mass matrix is singular at equilibrium 1 (θ = 0, φ = 0): the coordinates are \
             singular there along φ, so its stability is undetermined",
        ),
        (
            Note::FrictionLeftOut,
            "the linearisation leaves out the Coulomb friction (`sign` terms)",
        ),
        (
            Note::FrictionBand {
                force: 0.5,
                stiffness: 2.0,
                coordinate: "θ".to_string(),
                rest: 0.0,
                unit: String::new(),
            },
            "the linearisation leaves out the Coulomb friction (`sign` terms): with the friction \
             force F = 0.5 at rest the amplitude falls by 4F/K = 1 per cycle, and the motion ends \
             within |θ - 0| <= F/K = 0.25",
        ),
        (
            Note::SteadyState(SteadyNote::SingularDynamicStiffness),
            "no steady-state response: the dynamic stiffness is singular",
        ),
    ];
    for (note, words) in cases {
        assert_eq!(note.to_string(), words);
    }
}
