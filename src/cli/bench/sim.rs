//! `lfo bench sim`.

use crate::cli::sim_error;
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::scene::Scene;
use lfo::sim::{simulate, SimOptions};
use lfo::task::TaskModel;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lfo bench sim`.
#[derive(Args)]
pub struct BenchSimArgs {
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// The task.
    #[arg(long, default_value = "scenes/microwave/tasks/heat-cup.json")]
    pub task: PathBuf,
    /// Another robot in place of the scene's: a robot folder (robots/NAME) or a URDF.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Timed runs (after one warm-up run).
    #[arg(long, default_value_t = 3)]
    pub runs: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Figures of `lfo bench sim`.
#[derive(Serialize)]
pub struct SimBench {
    /// Task name.
    pub task: String,
    /// Time step (s).
    pub dt: f64,
    /// Physics steps per run.
    pub steps: u64,
    /// Simulated seconds per run.
    pub simulated_s: f64,
    /// Wall-clock seconds per run (best of the timed runs).
    pub wall_s: f64,
    /// Physics steps per wall-clock second (including control, IK and recording).
    pub steps_per_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Whether the task succeeded.
    pub success: bool,
    /// Threads used.
    pub threads: usize,
}

/// Runs `lfo bench sim`.
pub fn run(a: BenchSimArgs) -> CliResult {
    if a.runs == 0 {
        return Err(bad("--runs must be at least 1"));
    }
    let mut scene = Scene::load(&a.scene).map_err(bad)?;
    if let Some(r) = &a.robot {
        scene.set_robot(r).map_err(bad)?;
    }
    let task = TaskModel::load(&a.task).map_err(bad)?;
    let warm = simulate(&scene, &task, SimOptions::default()).map_err(|e| sim_error(&a.task, e))?;
    let mut best = f64::INFINITY;
    for _ in 0..a.runs {
        let t = Instant::now();
        let run =
            simulate(&scene, &task, SimOptions::default()).map_err(|e| sim_error(&a.task, e))?;
        best = best.min(t.elapsed().as_secs_f64());
        std::hint::black_box(&run);
    }
    let simulated = warm.steps as f64 * warm.dt;
    let b = SimBench {
        task: warm.task.clone(),
        dt: warm.dt,
        steps: warm.steps,
        simulated_s: simulated,
        wall_s: best,
        steps_per_s: warm.steps as f64 / best,
        real_time_factor: simulated / best,
        success: warm.success,
        threads: 1,
    };
    if a.json {
        return print_json(&b);
    }
    println!(
        "sim {}: {} steps of {:.3} ms ({:.1} s simulated) in {:.3} s: {:.0} steps/s, {:.1}x real time, 1 thread{}",
        b.task,
        b.steps,
        b.dt * 1000.0,
        b.simulated_s,
        b.wall_s,
        b.steps_per_s,
        b.real_time_factor,
        if b.success { "" } else { " (the task failed)" }
    );
    Ok(0)
}
