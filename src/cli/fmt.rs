//! `vib fmt FILE [--check] [-w]`: the model in canonical layout
//! ([`crate::syntax::format_source`]) on stdout, checked (`--check`: exit 1
//! with a diff on stderr when the file is not so laid out) or written back
//! in place (`-w`, whole or not at all).

use similar::TextDiff;

use super::{CliError, CommandOutput, FmtArgs, OutputFile, input_name, read_text};
use crate::diagnostics::{Diagnostic, render};
use crate::model::ModelError;
use crate::syntax::{LayoutError, format_source};

/// Formats the file; see the module's doc.
pub fn run_fmt(args: &FmtArgs) -> Result<CommandOutput, CliError> {
    let name = input_name(&args.file);
    if args.write && name == super::STDIN_NAME {
        return Err(CliError::Usage(
            "-w writes the file in place: it needs a file, not standard input".to_string(),
        ));
    }
    let source = read_text(&args.file)?;
    let formatted = format_source(&source).map_err(|error| match error {
        LayoutError::Syntax(errors) => {
            let diagnostics: Vec<Diagnostic> = errors
                .into_iter()
                .map(|e| Diagnostic::from(&ModelError::Syntax(e)))
                .collect();
            CliError::Model(render(&name, &source, &diagnostics))
        }
        error @ LayoutError::Changed(_) => CliError::Failed(format!("{name}: {error}")),
    })?;
    if args.check {
        if formatted == source {
            return Ok(CommandOutput::default());
        }
        return Err(CliError::Model(not_formatted(&name, &source, &formatted)));
    }
    if args.write {
        let mut output = CommandOutput::default();
        if formatted != source {
            output.files.push(OutputFile {
                path: args.file.clone(),
                contents: formatted.into_bytes(),
            });
        }
        return Ok(output);
    }
    Ok(CommandOutput::text(formatted))
}

/// `FILE: not formatted` and a unified diff from the file to its layout.
fn not_formatted(name: &str, source: &str, formatted: &str) -> String {
    let diff = TextDiff::from_lines(source, formatted);
    let mut text = format!("{name}: not in canonical layout (`vib fmt -w {name}` fixes it)\n");
    let fixed = format!("{name} (formatted)");
    text.push_str(
        &diff
            .unified_diff()
            .context_radius(1)
            .header(name, &fixed)
            .to_string(),
    );
    if !text.ends_with('\n') {
        text.push('\n');
    }
    text
}
