//! `vib check FILE`: the model parsed and checked; prints the counts.

use super::{CheckArgs, CliError, CommandOutput, ModelInput};

/// Prints `ok: N coordinates, N parameters`.
pub fn run_check(input: &ModelInput, _args: &CheckArgs) -> Result<CommandOutput, CliError> {
    Ok(CommandOutput::text(format!(
        "ok: {} coordinates, {} parameters\n",
        input.model.coords.len(),
        input.model.params.len()
    )))
}
