//! `lfo eval match`.

use crate::cli::matching::LanguageArgs;
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::language::Embeddings;
use lfo::matching::eval::{evaluate, MatchEvaluation, Splitter};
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
        let has_sections = demo
            .ground_truth
            .as_ref()
            .is_some_and(|g| !g.sections.is_empty());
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
    let ev = evaluate(&demos, &splitters, &matcher).map_err(bad)?;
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
