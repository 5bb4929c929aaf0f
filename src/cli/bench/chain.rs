//! `lfo bench chain`: the whole chain (split, describe, match, task, simulate, validate),
//! without rendering, on a generated 60 s demonstration, one thread.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::chain::{default_matcher, understand};
use lfo::synth::Script;
use lfo::task::extract::extract;
use lfo::validate::validate;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lfo bench chain`.
#[derive(Args)]
pub struct BenchChainArgs {
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// Seed of the generated demonstration.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Rounds of heating the cup and bringing it back (about 20 s each; three make the
    /// 60 s demonstration the target is set for).
    #[arg(long, default_value_t = 3)]
    pub rounds: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Figures of `lfo bench chain` (seconds).
#[derive(Serialize)]
pub struct ChainBench {
    /// Length of the demonstration.
    pub demo_s: f64,
    /// Segments found.
    pub segments: usize,
    /// Steps of the task.
    pub steps: usize,
    /// Split, describe and match.
    pub understand_s: f64,
    /// Task extraction with the hinge fits.
    pub task_s: f64,
    /// Simulation and validation.
    pub sim_s: f64,
    /// Everything.
    pub total_s: f64,
    /// Simulated seconds.
    pub simulated_s: f64,
    /// Simulated seconds by action, longest first.
    pub simulated_by_action: Vec<(String, f64)>,
    /// Whether the verdict was a pass.
    pub pass: bool,
    /// Why not, when it was not.
    pub reason: Option<String>,
}

/// Runs `lfo bench chain`.
pub fn run(a: BenchChainArgs) -> CliResult {
    let (scene, demo) =
        super::synthetic_demo(&a.scene, &Script::heat_and_return(a.rounds.max(1)), a.seed)?;
    let matcher = default_matcher();
    let t0 = Instant::now();
    let (segs, d, m, path) = understand(&demo, &scene, &matcher).map_err(bad)?;
    let t1 = Instant::now();
    let x = extract("bench-chain", &m, &d, &segs.segments, &path, &scene).map_err(bad)?;
    let t2 = Instant::now();
    let (run, v) = validate(&scene, &x.task, demo.ground_truth.as_ref()).map_err(bad)?;
    let t3 = Instant::now();
    let mut by_action: std::collections::BTreeMap<String, f64> = Default::default();
    for o in &run.outcomes {
        *by_action.entry(o.action.name().to_string()).or_default() += o.end - o.start;
    }
    let mut simulated_by_action: Vec<(String, f64)> = by_action.into_iter().collect();
    simulated_by_action.sort_by(|a, b| b.1.total_cmp(&a.1));
    let b = ChainBench {
        demo_s: demo.duration_s(),
        segments: segs.segments.len(),
        steps: x.task.steps.len(),
        understand_s: (t1 - t0).as_secs_f64(),
        task_s: (t2 - t1).as_secs_f64(),
        sim_s: (t3 - t2).as_secs_f64(),
        total_s: (t3 - t0).as_secs_f64(),
        simulated_s: run.steps as f64 * run.dt,
        simulated_by_action,
        pass: v.pass,
        reason: v.reason.clone(),
    };
    if a.json {
        return print_json(&b);
    }
    println!(
        "chain on a {:.1} s demonstration ({} segments, {} steps): {:.3} s in all (target < 2 s)",
        b.demo_s, b.segments, b.steps, b.total_s
    );
    println!(
        "  split+describe+match {:.3} s, task {:.3} s, simulate+validate {:.3} s ({:.1} s simulated); verdict {}",
        b.understand_s,
        b.task_s,
        b.sim_s,
        b.simulated_s,
        if b.pass { "pass" } else { "FAIL" }
    );
    let parts: Vec<String> = b
        .simulated_by_action
        .iter()
        .map(|(a, s)| format!("{a} {s:.1} s"))
        .collect();
    println!("  simulated by action: {}", parts.join(", "));
    if let Some(r) = &b.reason {
        println!("  {r}");
    }
    Ok(0)
}
