//! `vib sample` (spec §3.10): the uncertainty study of
//! [`crate::analysis::sample`] on a model, or `--merge` of shards' JSON
//! files; printed by [`crate::report::sample`].

use super::analyze::point_to_si;
use super::{
    CliError, CommandOutput, ModelInput, OutputFile, SampleArgs, check_svg_name, read_text,
};
use crate::analysis::sample::{SampleError, SampleRequest, SampleRun, merge, sample};
use crate::report::sample::{read_shard, sample_json_text, sample_plot, sample_text};

/// Runs `vib sample` on a checked model, or merges shards (`input` `None`).
pub fn run_sample(
    input: Option<&ModelInput>,
    args: &SampleArgs,
) -> Result<CommandOutput, CliError> {
    if let Some(path) = &args.plot {
        check_svg_name("--plot", path)?;
    }
    let run = match input {
        Some(input) => {
            let at = match &args.at {
                Some(point) => point_to_si(&input.model, point)?,
                None => vec![0.0; input.model.coords.len()],
            };
            let request = SampleRequest {
                distributions: &args.dist,
                n: args.n,
                seed: args.seed,
                shard: args.shard,
                at: &at,
            };
            sample(&input.model, &request).map_err(|e| match e {
                SampleError::Study(crate::analysis::study::StudyError::Mechanics(m)) => {
                    CliError::Failed(format!("{}: {m}", input.file_name))
                }
                other @ (SampleError::TooMany(_) | SampleError::Shard { .. }) => {
                    CliError::Usage(other.to_string())
                }
                other => CliError::Usage(format!("--dist: {other}")),
            })?
        }
        None => merged(args)?,
    };
    let mut output = if args.json {
        CommandOutput::text(
            sample_json_text(&run)
                .map_err(|e| CliError::Failed(format!("cannot write JSON: {e}")))?,
        )
    } else {
        CommandOutput::text(sample_text(&run))
    };
    if let Some(path) = &args.plot {
        output.files.push(OutputFile {
            path: path.clone(),
            contents: sample_plot(&run).into_bytes(),
        });
    }
    Ok(output)
}

/// The run the shards of `--merge` make together.
fn merged(args: &SampleArgs) -> Result<SampleRun, CliError> {
    let mut shards = Vec::with_capacity(args.merge.len());
    for path in &args.merge {
        let text = read_text(path)?;
        let shard =
            read_shard(&text).map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))?;
        shards.push(shard);
    }
    merge(shards).map_err(|e| CliError::Failed(format!("--merge: {e}")))
}
