//! `lfo eval merge`: the shards of an `lfo eval chain --shard K/N` run, merged into the figures
//! of the whole run ([`lfo::eval::shard`] does the work).

use super::chain::print_eval;
use crate::cli::{bad, CliResult};
use clap::Args;
use lfo::eval::shard::{merge, read_shard, shard_files};
use std::path::PathBuf;

/// Arguments of `lfo eval merge`.
#[derive(Args)]
pub struct EvalMergeArgs {
    /// Shard result files, or folders of them (every .json inside).
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `lfo eval merge`.
pub fn run(a: EvalMergeArgs) -> CliResult {
    let mut shards = Vec::new();
    for f in shard_files(&a.paths).map_err(bad)? {
        shards.push((read_shard(&f).map_err(bad)?, f));
    }
    let results = merge(shards).map_err(bad)?;
    print_eval(&lfo::eval::chain::summarize(results), a.json)
}
