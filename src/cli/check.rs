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

/// Prints `ok: 1 coordinate, 3 parameters` (singular or plural as it
/// falls), and `, 1 constraint` for a model with constraints.
pub fn run_check(input: &ModelInput, _args: &CheckArgs) -> Result<CommandOutput, CliError> {
    let constraints = match input.model.constraints.len() {
        0 => String::new(),
        m => format!(", {}", counted(m, "constraint")),
    };
    Ok(CommandOutput::text(format!(
        "ok: {}, {}{constraints}\n",
        counted(input.model.coords.len(), "coordinate"),
        counted(input.model.params.len(), "parameter")
    )))
}
