//! `lfo eval ...`: the paper's evaluations.

mod caption;
mod chain;
mod depth;
mod matching;
mod merge;
mod mutate;
mod noise;
mod split;

use super::CliResult;
use clap::Subcommand;

/// Evaluations.
#[derive(Subcommand)]
pub enum EvalCommand {
    /// Change-point recall and false positive rate of velocity splitting against uniform
    /// sampling, with the sweep of the paper's Fig. 5.
    Split(split::EvalSplitArgs),
    /// AP of matched sections at IoU 0.5 / 0.75 / 0.95 (the paper's Table II), velocity
    /// against uniform 0.5 s splitting, with ground-truth captions as descriptions.
    Match(matching::EvalMatchArgs),
    /// Caption metrics (the paper's Table I: BLEU-4, METEOR, ROUGE-L, CIDEr) with K-fold
    /// cross-validation: most frequent caption, kinematic describer, learned captioner.
    Caption(caption::EvalCaptionArgs),
    /// The whole chain over a dataset: pass rate, hinge error against the true hinge, and
    /// where failures come from.
    Chain(chain::EvalChainArgs),
    /// How often validation catches a learned task changed on purpose (hinge moved or
    /// tilted, radius wrong, steps swapped or dropped, wrong object, release before place).
    Mutate(mutate::EvalMutateArgs),
    /// The whole chain on the same seeds under each sensor noise profile (none, mocap, kinect,
    /// kinect2x): pass rate, observed states, registration and hinge errors, and their curve.
    Noise(noise::EvalNoiseArgs),
    /// The hand's depth from one camera against truth: a synthetic hand drawn at known
    /// places, each image through the hand tracker and the depth solver.
    Depth(depth::EvalDepthArgs),
    /// Merges the shard results of `lfo eval chain --shard K/N --output F` into the figures
    /// of the whole evaluation.
    Merge(merge::EvalMergeArgs),
}

/// Runs an evaluation.
pub fn run(c: EvalCommand) -> CliResult {
    match c {
        EvalCommand::Split(a) => split::run(a),
        EvalCommand::Match(a) => matching::run(a),
        EvalCommand::Chain(a) => chain::run(a),
        EvalCommand::Caption(a) => caption::run(a),
        EvalCommand::Mutate(a) => mutate::run(a),
        EvalCommand::Noise(a) => noise::run(a),
        EvalCommand::Depth(a) => depth::run(a),
        EvalCommand::Merge(a) => merge::run(a),
    }
}

/// Expands files and folders into demonstration files: a folder contributes every `.mcap`
/// below it, in sorted order. Returns (path, given explicitly).
pub fn collect_demos(
    paths: &[std::path::PathBuf],
) -> Result<Vec<(std::path::PathBuf, bool)>, super::CliError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut found = Vec::new();
            walk(p, &mut found).map_err(|e| super::bad(format!("{}: {e}", p.display())))?;
            found.sort();
            if found.is_empty() {
                return Err(super::bad(format!(
                    "{}: no .mcap files in this folder",
                    p.display()
                )));
            }
            out.extend(found.into_iter().map(|f| (f, false)));
        } else {
            out.push((p.clone(), true));
        }
    }
    Ok(out)
}

fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let path = entry?.path();
        if path.is_dir() {
            walk(&path, out)?;
        } else if path.extension().is_some_and(|e| e == "mcap") {
            out.push(path);
        }
    }
    Ok(())
}
