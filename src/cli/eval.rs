//! `lfo eval`: evaluations against ground truth.

use super::matching::LanguageArgs;
use super::{bad, print_json, CliResult};
use clap::{Args, Subcommand};
use lfo::language::Embeddings;
use lfo::matching::eval::{evaluate, MatchEvaluation, Splitter};
use lfo::split::{HandChoice, UniformParams, VelocityParams};
use std::path::PathBuf;

/// Arguments of `lfo eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// What to evaluate.
    #[command(subcommand)]
    pub command: EvalCommand,
}

/// The evaluations.
#[derive(Subcommand)]
pub enum EvalCommand {
    /// AP of matched sections at IoU 0.5 / 0.75 / 0.95 (the paper's Table II), velocity
    /// against uniform 0.5 s splitting, with ground-truth captions as descriptions.
    Match(EvalMatchArgs),
}

/// Arguments of `lfo eval match`.
#[derive(Args)]
pub struct EvalMatchArgs {
    /// Demonstrations with ground-truth sections and instructions.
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

/// Runs `lfo eval`.
pub fn run(a: EvalArgs) -> CliResult {
    match a.command {
        EvalCommand::Match(m) => run_match(m),
    }
}

fn run_match(a: EvalMatchArgs) -> CliResult {
    let owned = a.language.load_embeddings()?;
    let matcher = a
        .language
        .matcher(owned.as_ref().unwrap_or_else(|| Embeddings::embedded()))?;
    let mut demos = Vec::with_capacity(a.demos.len());
    for p in &a.demos {
        let demo = lfo::demo::load(p).map_err(bad)?;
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
