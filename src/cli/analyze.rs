//! `vib analyze` (spec §4): to be filled in by the stage that owns it.

use super::{AnalyzeArgs, CliError, CommandOutput, ModelInput, not_implemented};

/// Runs `vib analyze` on a checked model.
pub fn run_analyze(_input: &ModelInput, _args: &AnalyzeArgs) -> Result<CommandOutput, CliError> {
    Err(not_implemented("analyze"))
}
