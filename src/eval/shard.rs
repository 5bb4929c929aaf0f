//! Shards of an evaluation: the K-th of N disjoint parts of a dataset (demonstrations K-1,
//! K-1+N, ...), their result files, and their merge into the results of the whole run.

use super::chain::{input, DemoResult, EvalError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which demonstrations a shard holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard number.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Shard {
    /// Whether demonstration `i` (0-based) is in this shard.
    pub fn holds(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

impl Shard {
    /// Parses `K/N` with 1 <= K <= N.
    pub fn parse(text: &str) -> Result<Shard, EvalError> {
        let bad_shard = || {
            input(format!(
                "--shard must be K/N with 1 <= K <= N (got {text:?})"
            ))
        };
        let (k, n) = text.split_once('/').ok_or_else(bad_shard)?;
        let (k, n): (usize, usize) = (
            k.trim().parse().map_err(|_| bad_shard())?,
            n.trim().parse().map_err(|_| bad_shard())?,
        );
        if k == 0 || k > n || n > 100_000 {
            return Err(bad_shard());
        }
        Ok(Shard { k, n })
    }
}

/// The results of one shard of `lfo eval chain`, as `--shard K/N --output F` writes them.
#[derive(Serialize, Deserialize)]
pub struct ShardResult {
    /// What was evaluated (the source of the demonstrations, the scene, the describer): shards
    /// merge only with shards of the same evaluation.
    pub evaluation: String,
    /// This shard.
    pub shard: Shard,
    /// Demonstrations in the whole evaluation.
    pub total: usize,
    /// (index in the whole evaluation, result), by index.
    pub results: Vec<(usize, DemoResult)>,
}

/// The format tag of shard result files.
pub const SHARD_FORMAT: &str = "lfo.eval-chain-shard/1";

/// Writes a shard result file (pretty JSON with its format tag), atomically, making its
/// folder where needed.
pub fn write_shard(path: &Path, r: &ShardResult) -> Result<(), EvalError> {
    let mut value = serde_json::to_value(r).map_err(input)?;
    value["format"] = SHARD_FORMAT.into();
    let bytes = serde_json::to_vec_pretty(&value).map_err(input)?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| input(format!("{}: {e}", dir.display())))?;
    }
    crate::io::write_bytes_atomic(path, &bytes).map_err(input)
}

/// Merges the shards of one evaluation into its results in index order. Refuses shards of
/// other evaluations or shard counts, a shard or demonstration given twice, and a missing one.
pub fn merge(shards: Vec<(ShardResult, PathBuf)>) -> Result<Vec<DemoResult>, EvalError> {
    let Some((first, first_file)) = shards.first() else {
        return Err(input("no shard result files (.json) found"));
    };
    let (evaluation, total, n) = (first.evaluation.clone(), first.total, first.shard.n);
    let first_file = first_file.clone();
    let mut slots: Vec<Option<(usize, PathBuf)>> = (0..total).map(|_| None).collect();
    let mut results = Vec::with_capacity(total);
    let mut seen_shards = std::collections::BTreeSet::new();
    for (s, f) in shards {
        let other = |what: String| {
            input(format!(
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
            return Err(input(format!(
                "{}: shard {}/{n} is given twice",
                f.display(),
                s.shard.k
            )));
        }
        for (i, r) in s.results {
            let slot = slots.get_mut(i).ok_or_else(|| {
                input(format!(
                    "{}: result for demonstration {i} of {total}",
                    f.display()
                ))
            })?;
            if let Some((_, before)) = slot {
                return Err(input(format!(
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
        return Err(input(format!(
            "shard {missing}/{n} is missing (merging {} of {n})",
            seen_shards.len()
        )));
    }
    if let Some(i) = slots.iter().position(Option::is_none) {
        return Err(input(format!("no result for demonstration {i} of {total}")));
    }
    results.sort_by_key(|(i, _)| *i);
    Ok(results.into_iter().map(|(_, r)| r).collect())
}

/// The shard files: those given, and every .json in the folders given, sorted.
pub fn shard_files(paths: &[PathBuf]) -> Result<Vec<PathBuf>, EvalError> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries =
                std::fs::read_dir(p).map_err(|e| input(format!("{}: {e}", p.display())))?;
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

/// Reads a shard result file, checking its format tag and its shard.
pub fn read_shard(f: &Path) -> Result<ShardResult, EvalError> {
    let at = |e: String| input(format!("{}: {e}", f.display()));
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
