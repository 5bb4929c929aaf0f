//! The paper's Table I against truth: BLEU-4, METEOR, ROUGE-L and CIDEr of segment
//! descriptions with K-fold cross-validation, for the most-frequent-caption baseline, the
//! kinematic describer and learned captioners; and the segment features a captioner is
//! trained on.

use super::chain::{input, EvalError};
use crate::chain::scene_for;
use crate::demo::{Demonstration, PathPoint};
use crate::describe::eval::{
    fold_of, mean_var, most_frequent, score_captions, CaptionScores, MeanVar,
};
use crate::describe::features::{kinematic_features, FeatureFrame, FeatureSpec, KINEMATIC_V1};
use crate::describe::{hand_path_world, Describer, KinematicDescriber};
use crate::matching::eval::captions_for_segments;
use crate::scene::Scene;
use crate::split::{split_velocity, Segment, VelocityParams};
use serde::Serialize;
use std::path::Path;

/// One demonstration prepared for captioning.
pub struct Prepared {
    /// Its name (the file).
    pub name: String,
    /// Its fold.
    pub fold: usize,
    /// Its scene, registered.
    pub scene: Scene,
    /// The hand path in the world.
    pub path: Vec<PathPoint>,
    /// Its segments (velocity splitting).
    pub segments: Vec<Segment>,
    /// Each segment's reference caption: that of the ground-truth section it overlaps most.
    pub references: Vec<String>,
}

/// One describer's figures.
#[derive(Serialize)]
pub struct DescriberScores {
    /// The describer.
    pub describer: String,
    /// Scores of each fold.
    pub folds: Vec<CaptionScores>,
    /// BLEU-4 over folds.
    pub bleu4: MeanVar,
    /// METEOR over folds.
    pub meteor: MeanVar,
    /// ROUGE-L over folds.
    pub rouge_l: MeanVar,
    /// CIDEr-D over folds.
    pub cider: MeanVar,
}

/// The figures of `lfo eval caption`.
#[derive(Serialize)]
pub struct CaptionEval {
    /// Folds.
    pub k: usize,
    /// Demonstrations.
    pub demos: usize,
    /// Segments (velocity splitting), each with the caption of the ground-truth section it
    /// overlaps most as its reference.
    pub segments: usize,
    /// Per describer.
    pub describers: Vec<DescriberScores>,
}

/// Splits and registers each demonstration as it comes (name, demonstration, given by name
/// rather than found in a folder; or the error that reading it gave) against its truth, and deals them into `k` folds in order. A
/// demonstration without ground-truth sections is an error where it was given by name, and
/// skipped (its name in the second list) where it was found in a folder.
pub fn prepare(
    demos: impl IntoIterator<Item = Result<(String, Demonstration, bool), EvalError>>,
    scene: &Path,
    k: usize,
) -> Result<(Vec<Prepared>, Vec<String>), EvalError> {
    let (mut out, mut skipped) = (Vec::new(), Vec::new());
    for d in demos {
        let (name, demo, explicit) = d?;
        let Some(gt) = demo.truth.as_ref().filter(|g| !g.sections.is_empty()) else {
            if explicit {
                return Err(input(format!(
                    "{name}: no ground-truth sections to caption against"
                )));
            }
            skipped.push(name);
            continue;
        };
        let scene = scene_for(&demo, scene).map_err(|e| input(format!("{name}: {e}")))?;
        let segments = split_velocity(&demo, &VelocityParams::default())
            .map_err(|e| input(format!("{name}: {e}")))?
            .segments;
        let path = hand_path_world(&demo, &scene).map_err(|e| input(format!("{name}: {e}")))?;
        let references = captions_for_segments(&gt.sections, &segments);
        out.push(Prepared {
            name,
            fold: 0,
            scene,
            path,
            segments,
            references,
        });
    }
    for (i, d) in out.iter_mut().enumerate() {
        d.fold = fold_of(i, k);
    }
    Ok((out, skipped))
}

/// The features a captioner is trained on, as JSON lines: a header (the feature spec, the
/// folds, the dataset's manifest where `dataset` is one), then one row per segment with its
/// fold, reference caption and features. Returns the text and the number of rows.
pub fn export_features(
    base: &Scene,
    demos: &[Prepared],
    k: usize,
    dataset: Option<&Path>,
) -> Result<(String, usize), EvalError> {
    let spec = FeatureSpec::for_scene(base);
    let dataset = dataset.and_then(|d| {
        let m = std::fs::read_to_string(d.join("manifest.json")).ok()?;
        let m: crate::synth::dataset::Manifest = serde_json::from_str(&m).ok()?;
        Some(serde_json::json!({ "manifest": d.join("manifest.json"), "seed": m.seed, "demos": m.demos.len() }))
    });
    let header = serde_json::json!({
        "format": "lfo.caption-features.v1",
        "feature_kind": KINEMATIC_V1,
        "spec": spec,
        "dim": spec.dim(),
        "k": k,
        "demos": demos.len(),
        "dataset": dataset,
    });
    let mut text = serde_json::to_string(&header).map_err(input)?;
    text.push('\n');
    let mut rows = 0;
    for d in demos {
        let frame =
            FeatureFrame::new(&spec, &d.scene).map_err(|e| input(format!("{}: {e}", d.name)))?;
        for (s, caption) in d.segments.iter().zip(&d.references) {
            let f = kinematic_features(&d.path, s, &spec, &frame);
            let row = serde_json::json!({
                "demo": d.name,
                "fold": d.fold,
                "segment": s.index,
                "caption": caption,
                "frames": f.frames,
                "features": f.values,
            });
            text.push_str(&serde_json::to_string(&row).map_err(input)?);
            text.push('\n');
            rows += 1;
        }
    }
    Ok((text, rows))
}

fn describe_all(describer: &dyn Describer, d: &Prepared) -> Result<Vec<String>, EvalError> {
    Ok(describer
        .describe(&d.path, &d.segments, &d.scene)
        .map_err(|e| input(format!("{}: {e}", d.name)))?
        .into_iter()
        .map(|x| x.text)
        .collect())
}

fn summarise(name: &str, folds: Vec<CaptionScores>) -> DescriberScores {
    let of = |f: fn(&CaptionScores) -> f64| mean_var(&folds.iter().map(f).collect::<Vec<_>>());
    DescriberScores {
        describer: name.to_string(),
        bleu4: of(|s| s.bleu4),
        meteor: of(|s| s.meteor),
        rouge_l: of(|s| s.rouge_l),
        cider: of(|s| s.cider),
        folds,
    }
}

/// Scores of `hyps(demo)` on every fold.
fn per_fold(
    demos: &[Prepared],
    k: usize,
    hyps: &mut dyn FnMut(&Prepared) -> Result<Vec<String>, EvalError>,
) -> Result<Vec<CaptionScores>, EvalError> {
    let mut h: Vec<Vec<String>> = vec![Vec::new(); k];
    let mut r: Vec<Vec<Vec<String>>> = vec![Vec::new(); k];
    for d in demos {
        let texts = hyps(d)?;
        h[d.fold].extend(texts);
        r[d.fold].extend(d.references.iter().map(|x| vec![x.clone()]));
    }
    Ok((0..k).map(|f| score_captions(&h[f], &r[f])).collect())
}

/// A learned describer to score: one for every fold, or one per fold (each trained without
/// its fold).
pub enum Learned<'a> {
    /// One describer describes every fold.
    All(&'a dyn Describer),
    /// Describer `f` describes fold `f`.
    PerFold(Vec<&'a dyn Describer>),
}

/// Table I over `k` folds: the most frequent reference caption of the other folds, the
/// kinematic describer, and each learned describer (named).
pub fn caption_eval(
    demos: &[Prepared],
    k: usize,
    learned: &[(String, Learned)],
) -> Result<CaptionEval, EvalError> {
    if demos.len() < k {
        return Err(input(format!(
            "{} demonstrations with ground truth make fewer than {k} folds",
            demos.len()
        )));
    }
    let mut rows = Vec::new();
    let baseline: Vec<String> = (0..k)
        .map(|f| {
            let train: Vec<String> = demos
                .iter()
                .filter(|d| d.fold != f)
                .flat_map(|d| d.references.iter().cloned())
                .collect();
            most_frequent(&train).unwrap_or_else(|| crate::demo::NOTHING.into())
        })
        .collect();
    rows.push(summarise(
        "most frequent caption",
        per_fold(demos, k, &mut |d| {
            Ok(vec![baseline[d.fold].clone(); d.segments.len()])
        })?,
    ));
    let kinematic = KinematicDescriber::default();
    rows.push(summarise(
        "kinematic",
        per_fold(demos, k, &mut |d| describe_all(&kinematic, d))?,
    ));
    for (name, l) in learned {
        let folds = match l {
            Learned::All(m) => per_fold(demos, k, &mut |d| describe_all(*m, d))?,
            Learned::PerFold(ms) => per_fold(demos, k, &mut |d| describe_all(ms[d.fold], d))?,
        };
        rows.push(summarise(name, folds));
    }
    Ok(CaptionEval {
        k,
        demos: demos.len(),
        segments: demos.iter().map(|d| d.segments.len()).sum(),
        describers: rows,
    })
}
