//! `lfo eval caption`: the paper's Table I (BLEU-4, METEOR, ROUGE-L, CIDEr) with K-fold
//! cross-validation, for the most-frequent-caption baseline, the kinematic describer and a
//! learned captioner; `--export` writes the features and reference captions for training.

use crate::cli::chain::{BackendArgs, DEFAULT_SCENE};
use crate::cli::{bad, print_json, CliError, CliResult};
use clap::Args;
use lfo::chain::scene_for;
use lfo::demo::PathPoint;
use lfo::describe::eval::{
    fold_of, mean_var, most_frequent, score_captions, CaptionScores, MeanVar,
};
use lfo::describe::features::{kinematic_features, FeatureFrame, FeatureSpec, KINEMATIC_V1};
use lfo::describe::{hand_path_world, Describer, KinematicDescriber, OnnxDescriber};
use lfo::matching::eval::captions_for_segments;
use lfo::scene::Scene;
use lfo::split::{split_velocity, Segment, VelocityParams};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `lfo eval caption`.
#[derive(Args)]
pub struct EvalCaptionArgs {
    /// Demonstrations with ground-truth sections, or folders of them (e.g. from `lfo synth
    /// dataset`).
    #[arg(required = true)]
    pub demos: Vec<PathBuf>,
    /// The scene of the demonstrations.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Number of folds: the i-th demonstration in sorted order is in fold i mod K.
    #[arg(long, default_value_t = 5)]
    pub k: usize,
    /// A learned captioner that describes every fold (use demonstrations it was not trained
    /// on).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// A folder with one captioner per fold, fold-0.onnx .. fold-<K-1>.onnx, each trained
    /// without its fold (`tools/captioner/train.py --folds`): each describes its own fold.
    #[arg(long)]
    pub fold_models: Option<PathBuf>,
    /// The ONNX runtime.
    #[command(flatten)]
    pub runtime: BackendArgs,
    /// Instead of evaluating, write every segment's features and reference caption to this
    /// file (JSON lines) for `tools/captioner/train.py`.
    #[arg(long)]
    pub export: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// One demonstration prepared for captioning.
struct Prepared {
    name: String,
    fold: usize,
    scene: Scene,
    path: Vec<PathPoint>,
    segments: Vec<Segment>,
    references: Vec<String>,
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

fn prepare(a: &EvalCaptionArgs) -> Result<Vec<Prepared>, CliError> {
    let mut out = Vec::new();
    for (p, explicit) in super::collect_demos(&a.demos)? {
        let demo = crate::cli::split::load_demo(&p, None)?;
        let name = p.display().to_string();
        let Some(gt) = demo.truth.as_ref().filter(|g| !g.sections.is_empty()) else {
            if explicit {
                return Err(bad(format!(
                    "{name}: no ground-truth sections to caption against"
                )));
            }
            eprintln!("lfo: note: {name}: skipped, no ground-truth sections");
            continue;
        };
        let scene = scene_for(&demo, &a.scene).map_err(|e| bad(format!("{name}: {e}")))?;
        let segments = split_velocity(&demo, &VelocityParams::default())
            .map_err(|e| bad(format!("{name}: {e}")))?
            .segments;
        let path = hand_path_world(&demo, &scene).map_err(|e| bad(format!("{name}: {e}")))?;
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
        d.fold = fold_of(i, a.k);
    }
    Ok(out)
}

fn export(a: &EvalCaptionArgs, demos: &[Prepared], file: &std::path::Path) -> CliResult {
    let base = Scene::load(&a.scene).map_err(bad)?;
    let spec = FeatureSpec::for_scene(&base);
    let dataset = a.demos.first().and_then(|d| {
        let m = std::fs::read_to_string(d.join("manifest.json")).ok()?;
        let m: lfo::synth::dataset::Manifest = serde_json::from_str(&m).ok()?;
        Some(serde_json::json!({ "manifest": d.join("manifest.json"), "seed": m.seed, "demos": m.demos.len() }))
    });
    let header = serde_json::json!({
        "format": "lfo.caption-features.v1",
        "feature_kind": KINEMATIC_V1,
        "spec": spec,
        "dim": spec.dim(),
        "k": a.k,
        "demos": demos.len(),
        "dataset": dataset,
    });
    let mut text = serde_json::to_string(&header).map_err(bad)?;
    text.push('\n');
    let mut rows = 0;
    for d in demos {
        let frame =
            FeatureFrame::new(&spec, &d.scene).map_err(|e| bad(format!("{}: {e}", d.name)))?;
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
            text.push_str(&serde_json::to_string(&row).map_err(bad)?);
            text.push('\n');
            rows += 1;
        }
    }
    lfo::io::write_bytes_atomic(file, text.as_bytes())
        .map_err(|e| bad(format!("{}: {e}", file.display())))?;
    eprintln!(
        "wrote {} ({rows} segments of {} demonstrations, {} features per frame, {} folds)",
        file.display(),
        demos.len(),
        spec.dim(),
        a.k
    );
    Ok(0)
}

fn describe_all(describer: &dyn Describer, d: &Prepared) -> Result<Vec<String>, CliError> {
    Ok(describer
        .describe(&d.path, &d.segments, &d.scene)
        .map_err(|e| bad(format!("{}: {e}", d.name)))?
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
    hyps: &mut dyn FnMut(&Prepared) -> Result<Vec<String>, CliError>,
) -> Result<Vec<CaptionScores>, CliError> {
    let mut h: Vec<Vec<String>> = vec![Vec::new(); k];
    let mut r: Vec<Vec<Vec<String>>> = vec![Vec::new(); k];
    for d in demos {
        let texts = hyps(d)?;
        h[d.fold].extend(texts);
        r[d.fold].extend(d.references.iter().map(|x| vec![x.clone()]));
    }
    Ok((0..k).map(|f| score_captions(&h[f], &r[f])).collect())
}

/// Runs `lfo eval caption`.
pub fn run(a: EvalCaptionArgs) -> CliResult {
    if a.k < 2 {
        return Err(bad("--k must be at least 2"));
    }
    if a.model.is_some() && a.fold_models.is_some() {
        return Err(bad("give --model or --fold-models, not both"));
    }
    let demos = prepare(&a)?;
    if let Some(file) = &a.export {
        return export(&a, &demos, file);
    }
    if demos.len() < a.k {
        return Err(bad(format!(
            "{} demonstrations with ground truth make fewer than {} folds",
            demos.len(),
            a.k
        )));
    }
    let mut rows = Vec::new();
    // The trivial baseline: the most frequent reference caption of the other folds.
    let baseline: Vec<String> = (0..a.k)
        .map(|f| {
            let train: Vec<String> = demos
                .iter()
                .filter(|d| d.fold != f)
                .flat_map(|d| d.references.iter().cloned())
                .collect();
            most_frequent(&train).unwrap_or_else(|| lfo::demo::NOTHING.into())
        })
        .collect();
    rows.push(summarise(
        "most frequent caption",
        per_fold(&demos, a.k, &mut |d| {
            Ok(vec![baseline[d.fold].clone(); d.segments.len()])
        })?,
    ));
    let kinematic = KinematicDescriber::default();
    rows.push(summarise(
        "kinematic",
        per_fold(&demos, a.k, &mut |d| describe_all(&kinematic, d))?,
    ));
    if let Some(m) = &a.model {
        let model = a.runtime.load(m)?;
        rows.push(summarise(
            &format!("onnx {}", m.display()),
            per_fold(&demos, a.k, &mut |d| describe_all(&model, d))?,
        ));
    }
    if let Some(dir) = &a.fold_models {
        let models: Vec<OnnxDescriber> = (0..a.k)
            .map(|f| a.runtime.load(&dir.join(format!("fold-{f}.onnx"))))
            .collect::<Result<_, _>>()?;
        rows.push(summarise(
            &format!("onnx per fold {}", dir.display()),
            per_fold(&demos, a.k, &mut |d| describe_all(&models[d.fold], d))?,
        ));
    }
    let e = CaptionEval {
        k: a.k,
        demos: demos.len(),
        segments: demos.iter().map(|d| d.segments.len()).sum(),
        describers: rows,
    };
    if a.json {
        return print_json(&e);
    }
    println!(
        "{} demonstrations, {} segments, {}-fold cross-validation: mean (variance) over folds",
        e.demos, e.segments, e.k
    );
    print!("{:<36}", "describer");
    for n in CaptionScores::NAMES {
        print!(" {n:>18}");
    }
    println!();
    for r in &e.describers {
        print!("{:<36}", r.describer);
        for m in [r.bleu4, r.meteor, r.rouge_l, r.cider] {
            print!(" {:>18}", format!("{:.3} ({:.4})", m.mean, m.variance));
        }
        println!();
    }
    Ok(0)
}
