//! `vib eom` (spec §4): to be filled in by the stage that owns it.

use super::{CliError, CommandOutput, EomArgs, ModelInput, not_implemented};

/// Runs `vib eom` on a checked model.
pub fn run_eom(_input: &ModelInput, _args: &EomArgs) -> Result<CommandOutput, CliError> {
    Err(not_implemented("eom"))
}
