//! `lfo eval merge`: the shards of an `lfo eval chain --shard K/N` run, merged into the figures
//! of the whole run.

use super::chain::{print_eval, summarize, ShardResult, SHARD_FORMAT};
use crate::cli::{bad, CliError, CliResult};
use clap::Args;
use std::path::{Path, PathBuf};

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
    for f in shard_files(&a.paths)? {
        shards.push((read_shard(&f)?, f));
    }
    let Some((first, first_file)) = shards.first() else {
        return Err(bad("no shard result files (.json) found"));
    };
    let (evaluation, total, n) = (first.evaluation.clone(), first.total, first.shard.n);
    let first_file = first_file.clone();
    let mut slots: Vec<Option<(usize, PathBuf)>> = (0..total).map(|_| None).collect();
    let mut results = Vec::with_capacity(total);
    let mut seen_shards = std::collections::BTreeSet::new();
    for (s, f) in shards {
        let other = |what: String| {
            bad(format!(
                "{}: {what}, unlike {}",
                f.display(),
                first_file.display()
            ))
        };
        if s.evaluation != evaluation {
            return Err(other(format!("another evaluation ({})", s.evaluation)));
        }
        if s.total != total || s.shard.n != n {
            return Err(other(format!(
                "shard {}/{} of {} demonstrations",
                s.shard.k, s.shard.n, s.total
            )));
        }
        if !seen_shards.insert(s.shard.k) {
            return Err(bad(format!(
                "{}: shard {}/{n} is given twice",
                f.display(),
                s.shard.k
            )));
        }
        for (i, r) in s.results {
            let slot = slots.get_mut(i).ok_or_else(|| {
                bad(format!(
                    "{}: result for demonstration {i} of {total}",
                    f.display()
                ))
            })?;
            if let Some((_, before)) = slot {
                return Err(bad(format!(
                    "{}: demonstration {i} is also in {}",
                    f.display(),
                    before.display()
                )));
            }
            *slot = Some((i, f.clone()));
            results.push((i, r));
        }
    }
    if let Some(missing) = (1..=n).find(|k| !seen_shards.contains(k)) {
        return Err(bad(format!(
            "shard {missing}/{n} is missing (merging {} of {n})",
            seen_shards.len()
        )));
    }
    if let Some(i) = slots.iter().position(Option::is_none) {
        return Err(bad(format!("no result for demonstration {i} of {total}")));
    }
    results.sort_by_key(|(i, _)| *i);
    let e = summarize(results.into_iter().map(|(_, r)| r).collect());
    print_eval(&e, a.json)
}

/// The shard files: those given, and every .json in the folders given, sorted.
fn shard_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, CliError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries = std::fs::read_dir(p).map_err(|e| bad(format!("{}: {e}", p.display())))?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "json"))
                .collect();
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

fn read_shard(f: &Path) -> Result<ShardResult, CliError> {
    let at = |e: String| bad(format!("{}: {e}", f.display()));
    let text = std::fs::read(f).map_err(|e| at(e.to_string()))?;
    let v: serde_json::Value = serde_json::from_slice(&text).map_err(|e| at(e.to_string()))?;
    if v["format"] != SHARD_FORMAT {
        return Err(at(format!(
            "not an lfo eval chain shard result (format {}, expected {SHARD_FORMAT})",
            v["format"]
        )));
    }
    let s: ShardResult = serde_json::from_value(v).map_err(|e| at(e.to_string()))?;
    if s.shard.k == 0 || s.shard.k > s.shard.n {
        return Err(at(format!(
            "shard {}/{} is not a shard",
            s.shard.k, s.shard.n
        )));
    }
    Ok(s)
}
