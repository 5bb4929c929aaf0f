//! `lfo bench chain`: the whole chain (split, describe, match, task, simulate, validate),
//! without rendering, on a generated 60 s demonstration, one thread.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::chain::{default_matcher, understand};
use lfo::synth::Script;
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
    /// Times the chain is run; the figures are those of the median run.
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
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
    /// Everything (the median run).
    pub total_s: f64,
    /// Everything, in each run.
    pub runs_s: Vec<f64>,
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
    let (scene, demo, _) =
        super::synthetic_demo(&a.scene, &Script::heat_and_return(a.rounds.max(1)), a.seed)?;
    let matcher = default_matcher();
    let mut runs = Vec::new();
    for _ in 0..a.repeat.max(1) {
        let t0 = Instant::now();
        let (segs, d, m, path) = understand(&demo, &scene, &matcher).map_err(bad)?;
        let t1 = Instant::now();
        let x = lfo::chain::learn_task(&demo, &scene, "bench-chain", (&segs, &d, &m, &path))
            .map_err(bad)?;
        let t2 = Instant::now();
        let (run, v) = lfo::chain::validate_observed(&demo, &scene, &x.task).map_err(bad)?;
        let t3 = Instant::now();
        let mut by_action: std::collections::BTreeMap<String, f64> = Default::default();
        for o in &run.outcomes {
            *by_action.entry(o.action.name().to_string()).or_default() += o.end - o.start;
        }
        let mut simulated_by_action: Vec<(String, f64)> = by_action.into_iter().collect();
        simulated_by_action.sort_by(|a, b| b.1.total_cmp(&a.1));
        runs.push(ChainBench {
            demo_s: demo.duration_s(),
            segments: segs.segments.len(),
            steps: x.task.steps.len(),
            understand_s: (t1 - t0).as_secs_f64(),
            task_s: (t2 - t1).as_secs_f64(),
            sim_s: (t3 - t2).as_secs_f64(),
            total_s: (t3 - t0).as_secs_f64(),
            runs_s: Vec::new(),
            simulated_s: run.steps as f64 * run.dt,
            simulated_by_action,
            pass: v.pass,
            reason: v.reason.clone(),
        });
    }
    let runs_s: Vec<f64> = runs.iter().map(|r| r.total_s).collect();
    runs.sort_by(|a, b| a.total_s.total_cmp(&b.total_s));
    let mut b = runs.swap_remove(runs.len() / 2);
    b.runs_s = runs_s;
    if a.json {
        return print_json(&b);
    }
    let each: Vec<String> = b.runs_s.iter().map(|t| format!("{t:.2}")).collect();
    println!(
        "chain on a {:.1} s demonstration ({} segments, {} steps): {:.3} s in all, median of {} runs ({} s) (target < 0.4 s)",
        b.demo_s,
        b.segments,
        b.steps,
        b.total_s,
        b.runs_s.len(),
        each.join(", ")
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
