//! `vib check FILE`: the model parsed and checked; prints the counts.

use super::{CheckArgs, CliError, CommandOutput, ModelInput};

/// `1 coordinate`, `2 coordinates`: a count with its noun in the right number.
fn counted(count: usize, noun: &str) -> String {
    if count == 1 {
        format!("1 {noun}")
    } else {
        format!("{count} {noun}s")
    }
}

/// Prints `ok: 1 coordinate, 3 parameters` (singular or plural as it falls).
pub fn run_check(input: &ModelInput, _args: &CheckArgs) -> Result<CommandOutput, CliError> {
    Ok(CommandOutput::text(format!(
        "ok: {}, {}\n",
        counted(input.model.coords.len(), "coordinate"),
        counted(input.model.params.len(), "parameter")
    )))
}
