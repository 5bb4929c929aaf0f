//! Caption metrics of the paper's Table I — BLEU-4, METEOR, ROUGE-L and CIDEr — and their
//! mean and variance over cross-validation folds.
//!
//! Each metric follows a reference implementation, checked on fixed examples against its
//! output (`tests/fixtures/caption_metrics.json`, made by `tools/captioner/reference_metrics.py`):
//! - BLEU-4: corpus BLEU with the closest reference length, as `pycocoevalcap`'s `Bleu(4)`
//!   (its tiny smoothing constants included);
//! - ROUGE-L: LCS F-measure with beta 1.2 per caption, best reference, averaged, as
//!   `pycocoevalcap`'s `Rouge`;
//! - CIDEr: CIDEr-D (tf-idf n-grams 1-4 over the references of the evaluated set, clipped,
//!   Gaussian length penalty with sigma 6, times 10), as `pycocoevalcap`'s `Cider`;
//! - METEOR: unigram F-mean (alpha 0.9) with the fragmentation penalty (gamma 0.5, beta 3)
//!   of Lavie and Agarwal, exact word matches only, best reference, averaged over captions,
//!   as NLTK's `meteor_score` with stemming and WordNet synonyms turned off. METEOR 1.5 (the
//!   Java tool the paper's figures come from) also matches stems, synonyms and paraphrases
//!   and weighs function words, so its values are not these.
//!
//! Captions are compared as lower-case words (runs of letters, digits and apostrophes).

use serde::Serialize;
use std::collections::HashMap;

/// A caption's words as the metrics see them.
pub fn caption_words(text: &str) -> Vec<String> {
    text.to_lowercase()
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '\''))
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect()
}

/// The four caption metrics of one set of captions.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CaptionScores {
    /// Corpus BLEU-4.
    pub bleu4: f64,
    /// METEOR (exact matches).
    pub meteor: f64,
    /// ROUGE-L.
    pub rouge_l: f64,
    /// CIDEr-D.
    pub cider: f64,
}

impl CaptionScores {
    /// The metrics' names, in field order.
    pub const NAMES: [&'static str; 4] = ["BLEU-4", "METEOR", "ROUGE-L", "CIDEr"];

    /// The values in field order.
    pub fn values(&self) -> [f64; 4] {
        [self.bleu4, self.meteor, self.rouge_l, self.cider]
    }
}

type Words = Vec<String>;

fn ngrams(words: &[String], n: usize) -> HashMap<&[String], usize> {
    let mut out: HashMap<&[String], usize> = HashMap::new();
    for k in 1..=n {
        for w in words.windows(k) {
            *out.entry(w).or_default() += 1;
        }
    }
    out
}

/// Corpus BLEU-1..4 (`pycocoevalcap` `Bleu(4)`, option "closest").
pub fn bleu(hyps: &[Words], refs: &[Vec<Words>]) -> [f64; 4] {
    const TINY: f64 = 1e-15;
    const SMALL: f64 = 1e-9;
    let mut correct = [0usize; 4];
    let mut guess = [0usize; 4];
    let (mut testlen, mut reflen) = (0usize, 0usize);
    for (h, rs) in hyps.iter().zip(refs) {
        let mut maxcounts: HashMap<&[String], usize> = HashMap::new();
        for r in rs {
            for (g, c) in ngrams(r, 4) {
                let e = maxcounts.entry(g).or_default();
                *e = (*e).max(c);
            }
        }
        let closest = rs
            .iter()
            .map(|r| (r.len().abs_diff(h.len()), r.len()))
            .min()
            .map(|(_, l)| l)
            .unwrap_or(0);
        testlen += h.len();
        reflen += closest;
        for (k, g) in guess.iter_mut().enumerate() {
            *g += (h.len() + 1).saturating_sub(k + 1);
        }
        for (g, c) in ngrams(h, 4) {
            correct[g.len() - 1] += c.min(maxcounts.get(g).copied().unwrap_or(0));
        }
    }
    let mut out = [0.0; 4];
    let mut b = 1.0;
    for k in 0..4 {
        b *= (correct[k] as f64 + TINY) / (guess[k] as f64 + SMALL);
        out[k] = b.powf(1.0 / (k as f64 + 1.0));
    }
    let ratio = (testlen as f64 + TINY) / (reflen as f64 + SMALL);
    if ratio < 1.0 {
        for v in &mut out {
            *v *= (1.0 - 1.0 / ratio).exp();
        }
    }
    out
}

fn lcs(a: &[String], b: &[String]) -> usize {
    let mut row = vec![0usize; b.len() + 1];
    for x in a {
        let mut diag = 0;
        for (j, y) in b.iter().enumerate() {
            let up = row[j + 1];
            row[j + 1] = if x == y {
                diag + 1
            } else {
                row[j + 1].max(row[j])
            };
            diag = up;
        }
    }
    row[b.len()]
}

/// ROUGE-L of one caption against its references (`pycocoevalcap` `Rouge`, beta 1.2).
pub fn rouge_l_one(hyp: &[String], refs: &[Words]) -> f64 {
    const BETA: f64 = 1.2;
    if hyp.is_empty() || refs.is_empty() {
        return 0.0;
    }
    let (mut p, mut r) = (0.0f64, 0.0f64);
    for reference in refs {
        if reference.is_empty() {
            continue;
        }
        let l = lcs(reference, hyp) as f64;
        p = p.max(l / hyp.len() as f64);
        r = r.max(l / reference.len() as f64);
    }
    if p == 0.0 || r == 0.0 {
        return 0.0;
    }
    (1.0 + BETA * BETA) * p * r / (r + BETA * BETA * p)
}

/// Exact-match METEOR of one caption against one reference (NLTK's alignment).
pub fn meteor_single(hyp: &[String], reference: &[String]) -> f64 {
    const ALPHA: f64 = 0.9;
    const BETA: f64 = 3.0;
    const GAMMA: f64 = 0.5;
    let mut positions: HashMap<&str, Vec<usize>> = HashMap::new();
    for (j, w) in reference.iter().enumerate() {
        positions.entry(w.as_str()).or_default().push(j);
    }
    // NLTK: hypothesis words from the last, each taking the last free position of its word.
    let mut matches: Vec<(usize, usize)> = Vec::new();
    for i in (0..hyp.len()).rev() {
        if let Some(p) = positions.get_mut(hyp[i].as_str()) {
            if let Some(j) = p.pop() {
                matches.push((i, j));
            }
        }
    }
    matches.sort();
    let m = matches.len();
    if m == 0 || hyp.is_empty() || reference.is_empty() {
        return 0.0;
    }
    let precision = m as f64 / hyp.len() as f64;
    let recall = m as f64 / reference.len() as f64;
    let fmean = precision * recall / (ALPHA * precision + (1.0 - ALPHA) * recall);
    let mut chunks = 1;
    for w in matches.windows(2) {
        if !(w[1].0 == w[0].0 + 1 && w[1].1 == w[0].1 + 1) {
            chunks += 1;
        }
    }
    let penalty = GAMMA * (chunks as f64 / m as f64).powf(BETA);
    (1.0 - penalty) * fmean
}

type Vector<'a> = [HashMap<&'a [String], f64>; 4];

/// The tf-idf vectors of a caption's 1- to 4-grams, their norms and its length in bigrams.
fn tfidf<'a>(
    w: &'a [String],
    df: &HashMap<&[String], f64>,
    ref_len: f64,
) -> (Vector<'a>, [f64; 4], usize) {
    let mut vec: Vector = Default::default();
    let mut norm = [0.0; 4];
    let mut length = 0;
    for (g, tf) in ngrams(w, 4) {
        let d = df.get(g).copied().unwrap_or(0.0).max(1.0).ln();
        let n = g.len() - 1;
        let v = tf as f64 * (ref_len - d);
        norm[n] += v * v;
        vec[n].insert(g, v);
        // pycocoevalcap counts the length in bigrams (its `n == 1`).
        if n == 1 {
            length += tf;
        }
    }
    (vec, norm.map(f64::sqrt), length)
}

/// CIDEr-D of each caption (`pycocoevalcap` `Cider`: document frequencies from the
/// references of this set).
pub fn cider_each(hyps: &[Words], refs: &[Vec<Words>]) -> Vec<f64> {
    const SIGMA: f64 = 6.0;
    let mut df: HashMap<&[String], f64> = HashMap::new();
    for rs in refs {
        let mut seen: std::collections::HashSet<&[String]> = Default::default();
        for r in rs {
            for g in ngrams(r, 4).into_keys() {
                seen.insert(g);
            }
        }
        for g in seen {
            *df.entry(g).or_default() += 1.0;
        }
    }
    let ref_len = (refs.len() as f64).ln();
    let vec_of = |w| tfidf(w, &df, ref_len);
    hyps.iter()
        .zip(refs)
        .map(|(h, rs)| {
            let (vh, nh, lh) = vec_of(h);
            let mut score = [0.0; 4];
            for r in rs {
                let (vr, nr, lr) = vec_of(r);
                let delta = lh as f64 - lr as f64;
                for n in 0..4 {
                    let mut val = 0.0;
                    for (g, &x) in &vh[n] {
                        let y = vr[n].get(g).copied().unwrap_or(0.0);
                        val += x.min(y) * y;
                    }
                    if nh[n] != 0.0 && nr[n] != 0.0 {
                        val /= nh[n] * nr[n];
                    }
                    score[n] += val * (-(delta * delta) / (2.0 * SIGMA * SIGMA)).exp();
                }
            }
            let mean = score.iter().sum::<f64>() / 4.0;
            if rs.is_empty() {
                0.0
            } else {
                mean / rs.len() as f64 * 10.0
            }
        })
        .collect()
}

/// The four metrics of captions against their references (one list of references each).
pub fn score_captions(hyps: &[String], refs: &[Vec<String>]) -> CaptionScores {
    let h: Vec<Words> = hyps.iter().map(|s| caption_words(s)).collect();
    let r: Vec<Vec<Words>> = refs
        .iter()
        .map(|rs| rs.iter().map(|s| caption_words(s)).collect())
        .collect();
    let n = h.len().max(1) as f64;
    let mean = |f: &dyn Fn(usize) -> f64| (0..h.len()).map(f).sum::<f64>() / n;
    CaptionScores {
        bleu4: bleu(&h, &r)[3],
        meteor: mean(&|i| {
            r[i].iter()
                .map(|x| meteor_single(&h[i], x))
                .fold(0.0, f64::max)
        }),
        rouge_l: mean(&|i| rouge_l_one(&h[i], &r[i])),
        cider: cider_each(&h, &r).iter().sum::<f64>() / n,
    }
}

/// Mean and variance of a metric over folds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeanVar {
    /// Mean over folds.
    pub mean: f64,
    /// Variance over folds (divided by K - 1; 0 for one fold).
    pub variance: f64,
}

/// Mean and sample variance.
pub fn mean_var(values: &[f64]) -> MeanVar {
    let n = values.len();
    if n == 0 {
        return MeanVar {
            mean: f64::NAN,
            variance: f64::NAN,
        };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let variance = if n > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    MeanVar { mean, variance }
}

/// The fold of the `i`-th demonstration (in sorted order) among `k`.
pub fn fold_of(i: usize, k: usize) -> usize {
    i % k.max(1)
}

/// The most frequent caption (the first in sorted order among equally frequent ones).
pub fn most_frequent(captions: &[String]) -> Option<String> {
    let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
    for c in captions {
        *counts.entry(c.as_str()).or_default() += 1;
    }
    let top = counts.values().copied().max()?;
    counts
        .into_iter()
        .find(|(_, n)| *n == top)
        .map(|(c, _)| c.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(s: &str) -> Vec<String> {
        caption_words(s)
    }

    #[test]
    fn identical_captions_score_full_marks() {
        let hyps = vec![
            "open the microwave door".to_string(),
            "put the cup on the table".into(),
        ];
        let refs: Vec<Vec<String>> = hyps.iter().map(|h| vec![h.clone()]).collect();
        let s = score_captions(&hyps, &refs);
        assert!((s.bleu4 - 1.0).abs() < 1e-9, "{s:?}");
        assert!((s.rouge_l - 1.0).abs() < 1e-9);
        // One chunk of m words: penalty 0.5 / m^3.
        let m4 = 1.0 - 0.5 / 64.0;
        let m6 = 1.0 - 0.5 / 216.0;
        assert!((s.meteor - (m4 + m6) / 2.0).abs() < 1e-12);
    }

    #[test]
    fn rouge_l_by_hand() {
        // LCS of "take the cup" and "take the red cup" is 3: P = 1, R = 0.75.
        let r = rouge_l_one(&w("take the cup"), &[w("take the red cup")]);
        let (p, rc, b2) = (1.0, 0.75, 1.44);
        assert!((r - (1.0 + b2) * p * rc / (rc + b2 * p)).abs() < 1e-12);
    }

    #[test]
    fn meteor_by_hand() {
        // "the cup take" against "take the cup": 3 matches in 2 chunks.
        let m = meteor_single(&w("the cup take"), &w("take the cup"));
        let fmean = 1.0;
        assert!((m - fmean * (1.0 - 0.5 * (2.0f64 / 3.0).powi(3))).abs() < 1e-12);
        assert_eq!(meteor_single(&w("nothing"), &w("open the door")), 0.0);
    }

    #[test]
    fn most_frequent_breaks_ties_by_order() {
        let c: Vec<String> = ["b", "a", "b", "a", "c"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(most_frequent(&c).as_deref(), Some("a"));
        assert_eq!(most_frequent(&[]), None);
    }

    #[test]
    fn variance_is_the_sample_variance() {
        let m = mean_var(&[1.0, 2.0, 3.0]);
        assert_eq!((m.mean, m.variance), (2.0, 1.0));
    }
}
