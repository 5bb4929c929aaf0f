//! `lfo eval match`.

use crate::cli::matching::LanguageArgs;
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::language::Embeddings;
use lfo::matching::eval::{evaluate, evaluate_with, MatchEvaluation, Splitter};
use lfo::split::{HandChoice, UniformParams, VelocityParams};
use std::path::PathBuf;

/// Arguments of `lfo eval match`.
#[derive(Args)]
pub struct EvalMatchArgs {
    /// Demonstrations with ground-truth sections and instructions, or folders of them.
    #[arg(required = true)]
    pub demos: Vec<PathBuf>,
    /// Which hand drives both splits.
    #[arg(long, value_enum, default_value_t = HandChoice::Right)]
    pub hand: HandChoice,
    /// Word vectors and matching coefficients.
    #[command(flatten)]
    pub language: LanguageArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Where the descriptions come from: the ground-truth captions (the paper's Table II),
    /// the kinematic describer, or a learned captioner (--model).
    #[arg(long, value_enum, default_value_t = MatchDescriber::Truth)]
    pub describer: MatchDescriber,
    /// The ONNX captioner for --describer onnx.
    #[arg(long, default_value = crate::cli::chain::DEFAULT_MODEL)]
    pub model: PathBuf,
    /// The ONNX runtime.
    #[command(flatten)]
    pub runtime: crate::cli::chain::BackendArgs,
    /// The scene of the demonstrations (for --describer kinematic or onnx).
    #[arg(long, default_value = crate::cli::chain::DEFAULT_SCENE)]
    pub scene: PathBuf,
}

/// Sources of the descriptions `lfo eval match` matches against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum MatchDescriber {
    /// The ground-truth caption of the section each segment overlaps most.
    Truth,
    /// The kinematic describer.
    Kinematic,
    /// A learned captioner.
    Onnx,
}

/// Runs `lfo eval match`.
pub fn run(a: EvalMatchArgs) -> CliResult {
    let owned = a.language.load_embeddings()?;
    let matcher = a
        .language
        .matcher(owned.as_ref().unwrap_or_else(|| Embeddings::embedded()))?;
    let mut demos = Vec::with_capacity(a.demos.len());
    for (p, explicit) in super::collect_demos(&a.demos)? {
        let demo = crate::cli::split::load_demo(&p, None)?;
        let has_sections = demo.truth.as_ref().is_some_and(|g| !g.sections.is_empty());
        if !has_sections && !explicit {
            eprintln!(
                "lfo: note: {}: skipped, no ground-truth sections",
                p.display()
            );
            continue;
        }
        demos.push((p.display().to_string(), demo));
    }
    let splitters = [
        Splitter::Velocity(VelocityParams {
            hand: a.hand,
            ..Default::default()
        }),
        Splitter::Uniform(UniformParams {
            hand: a.hand,
            ..Default::default()
        }),
    ];
    let ev = match a.describer {
        MatchDescriber::Truth => evaluate(&demos, &splitters, &matcher).map_err(bad)?,
        kind => {
            let describer: Box<dyn lfo::describe::Describer> = match kind {
                MatchDescriber::Onnx => Box::new(a.runtime.load(&a.model)?),
                _ => Box::new(lfo::describe::KinematicDescriber::default()),
            };
            let describe = |demo: &lfo::demo::Demonstration, segments: &[lfo::split::Segment]| {
                let scene = lfo::chain::scene_for(demo, &a.scene).map_err(|e| e.to_string())?;
                let (path, parts) = lfo::chain::seen(demo, &scene).map_err(|e| e.to_string())?;
                Ok(describer
                    .describe_seen(&path, &parts, segments, &scene)
                    .map_err(|e| e.to_string())?
                    .into_iter()
                    .map(|d| d.text)
                    .collect())
            };
            evaluate_with(&demos, &splitters, &matcher, &describe).map_err(bad)?
        }
    };
    for m in &ev.methods {
        for d in &m.demos {
            if let Some(f) = &d.failure {
                eprintln!("lfo: warning: {}: {} splitting: {f}", d.demo, m.method);
            }
        }
    }
    if a.json {
        return print_json(&ev);
    }
    print_table(&ev);
    Ok(0)
}

fn print_table(ev: &MatchEvaluation) {
    print!("{:<16}", "splitting");
    for t in &ev.thresholds {
        print!(" {:>8}", format!("AP@{t}"));
    }
    println!(" {:>14}", "matched/truth");
    for m in &ev.methods {
        print!("{:<16}", m.method);
        for ap in &m.ap {
            match ap {
                Some(v) => print!(" {v:>8.3}"),
                None => print!(" {:>8}", "-"),
            }
        }
        println!(" {:>14}", format!("{}/{}", m.predictions, m.ground_truth));
    }
}
