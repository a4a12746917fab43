//! `vib sweep` (spec §4): to be filled in by the stage that owns it.

use super::{CliError, CommandOutput, ModelInput, SweepArgs, not_implemented};

/// Runs `vib sweep` on a checked model.
pub fn run_sweep(_input: &ModelInput, _args: &SweepArgs) -> Result<CommandOutput, CliError> {
    Err(not_implemented("sweep"))
}
