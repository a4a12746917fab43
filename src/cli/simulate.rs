//! `vib simulate` (spec §4): to be filled in by the stage that owns it.

use super::{CliError, CommandOutput, ModelInput, SimulateArgs, not_implemented};

/// Runs `vib simulate` on a checked model.
pub fn run_simulate(_input: &ModelInput, _args: &SimulateArgs) -> Result<CommandOutput, CliError> {
    Err(not_implemented("simulate"))
}
