//! `vib export FILE --lang c|python|rust [--output FILE]` and
//! `vib completions SHELL`.

use super::{
    CliError, CommandOutput, CompletionsArgs, ExportArgs, ExportLanguage, ModelInput, OutputFile,
};
use crate::report::export::{Language, export};

/// Runs `vib export` on a checked model: the source on stdout, or written
/// (atomically) to `--output`.
pub fn run_export(input: &ModelInput, args: &ExportArgs) -> Result<CommandOutput, CliError> {
    let language = match args.lang {
        ExportLanguage::C => Language::C,
        ExportLanguage::Python => Language::Python,
        ExportLanguage::Rust => Language::Rust,
    };
    let source = export(&input.model, &input.file_name, language)
        .map_err(|e| CliError::Failed(format!("{}: {e}", input.file_name)))?;
    Ok(match &args.output {
        Some(path) => CommandOutput {
            files: vec![OutputFile {
                path: path.clone(),
                contents: source.into_bytes(),
            }],
            ..CommandOutput::default()
        },
        None => CommandOutput::text(source),
    })
}

/// Runs `vib completions SHELL`: the completion script on stdout.
pub fn run_completions(args: &CompletionsArgs) -> CommandOutput {
    let mut command = <super::Cli as clap::CommandFactory>::command();
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut command, "vib", &mut script);
    CommandOutput::text(String::from_utf8_lossy(&script).into_owned())
}
