//! `lfo eval caption`: the paper's Table I (BLEU-4, METEOR, ROUGE-L, CIDEr) with K-fold
//! cross-validation, for the most-frequent-caption baseline, the kinematic describer and a
//! learned captioner; `--export` writes the features and reference captions for training
//! ([`lfo::eval::caption`] does the work).

use crate::cli::chain::{BackendArgs, DEFAULT_SCENE};
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::describe::eval::CaptionScores;
use lfo::describe::OnnxDescriber;
use lfo::eval::caption::{caption_eval, export_features, prepare, Learned};
use lfo::scene::Scene;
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

/// Runs `lfo eval caption`.
pub fn run(a: EvalCaptionArgs) -> CliResult {
    if a.k < 2 {
        return Err(bad("--k must be at least 2"));
    }
    if a.model.is_some() && a.fold_models.is_some() {
        return Err(bad("give --model or --fold-models, not both"));
    }
    // One demonstration in memory at a time: each is read as the preparation reaches it.
    let loaded = super::collect_demos(&a.demos)?
        .into_iter()
        .map(|(p, explicit)| {
            crate::cli::split::load_demo(&p, None)
                .map(|demo| (p.display().to_string(), demo, explicit))
                .map_err(|e| lfo::eval::chain::EvalError::Input(e.message))
        });
    let (demos, skipped) = prepare(loaded, &a.scene, a.k).map_err(bad)?;
    for name in skipped {
        eprintln!("lfo: note: {name}: skipped, no ground-truth sections");
    }
    if let Some(file) = &a.export {
        let base = Scene::load(&a.scene).map_err(bad)?;
        let (text, rows) =
            export_features(&base, &demos, a.k, a.demos.first().map(|d| d.as_path()))
                .map_err(bad)?;
        lfo::io::write_bytes_atomic(file, text.as_bytes())
            .map_err(|e| bad(format!("{}: {e}", file.display())))?;
        eprintln!(
            "wrote {} ({rows} segments of {} demonstrations, {} features per frame, {} folds)",
            file.display(),
            demos.len(),
            lfo::describe::features::FeatureSpec::for_scene(&base).dim(),
            a.k
        );
        return Ok(0);
    }
    let model = a.model.as_ref().map(|m| a.runtime.load(m)).transpose()?;
    let fold_models: Option<Vec<OnnxDescriber>> = a
        .fold_models
        .as_ref()
        .map(|dir| {
            (0..a.k)
                .map(|f| a.runtime.load(&dir.join(format!("fold-{f}.onnx"))))
                .collect::<Result<_, _>>()
        })
        .transpose()?;
    let mut learned = Vec::new();
    if let (Some(m), Some(path)) = (&model, &a.model) {
        learned.push((format!("onnx {}", path.display()), Learned::All(m)));
    }
    if let (Some(ms), Some(dir)) = (&fold_models, &a.fold_models) {
        let per = ms
            .iter()
            .map(|m| m as &dyn lfo::describe::Describer)
            .collect();
        learned.push((
            format!("onnx per fold {}", dir.display()),
            Learned::PerFold(per),
        ));
    }
    let e = caption_eval(&demos, a.k, &learned).map_err(bad)?;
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
