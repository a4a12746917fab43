//! `vib identify DATA.csv` (spec §4): to be filled in by the stage that owns it.

use super::{CliError, CommandOutput, DataInput, IdentifyArgs, ModelInput, not_implemented};

/// Runs `vib identify` on a data file, with the optional `--model`.
pub fn run_identify(
    _data: &DataInput,
    _model: Option<&ModelInput>,
    _args: &IdentifyArgs,
) -> Result<CommandOutput, CliError> {
    Err(not_implemented("identify"))
}
