//! `lfo sim`: execute a task model in a scene and report what happened.

use super::{bad, print_json, sim_error, CliResult, EXIT_FAILED};
use clap::Args;
use lfo::scene::Scene;
use lfo::sim::simulate::simulate_commanded;
use lfo::sim::{record, simulate, SimOptions};
use lfo::task::TaskModel;
use std::path::PathBuf;

/// Arguments of `lfo sim`.
#[derive(Args)]
pub struct SimArgs {
    /// The scene: a folder with scene.toml, or the file itself.
    #[arg(long)]
    pub scene: PathBuf,
    /// The task model (JSON).
    #[arg(long)]
    pub task: PathBuf,
    /// Write the run as MCAP (Foxglove: foxglove.SceneUpdate, foxglove.FrameTransforms).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write what the motors were told in every physics step as JSON (arm joint targets and
    /// velocities, the finger's target and force), for replaying the run in another simulator.
    #[arg(long, value_name = "FILE")]
    pub joints: Option<PathBuf>,
    /// Contact states shorter than this (s) are dropped; default from the scene.
    #[arg(long)]
    pub debounce: Option<f64>,
    /// Print JSON (the run without its sampled trajectories) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `lfo sim`.
pub fn run(a: SimArgs) -> CliResult {
    if let Some(d) = a.debounce {
        if !(d.is_finite() && d >= 0.0) {
            return Err(bad(format!(
                "--debounce must be a non-negative number, got {d}"
            )));
        }
    }
    let scene = Scene::load(&a.scene).map_err(bad)?;
    let task = TaskModel::load(&a.task).map_err(bad)?;
    let options = SimOptions {
        debounce_s: a.debounce,
        ..Default::default()
    };
    let run = match &a.joints {
        Some(path) => {
            let (run, commands) =
                simulate_commanded(&scene, &task, options).map_err(|e| sim_error(&a.task, e))?;
            record::write_commands(&run, &commands, path).map_err(bad)?;
            run
        }
        None => simulate(&scene, &task, options).map_err(|e| sim_error(&a.task, e))?,
    };
    if let Some(out) = &a.output {
        record::write_mcap(&run, out).map_err(bad)?;
    }
    let code = if run.success { 0 } else { EXIT_FAILED };
    if a.json {
        print_json(&run.summary())?;
        return Ok(code);
    }
    println!(
        "task {} in scene {}: {} ({} steps of {:.2} ms, {:.2} s simulated)",
        run.task,
        run.scene,
        if run.success { "succeeded" } else { "FAILED" },
        run.steps,
        run.dt * 1000.0,
        run.steps as f64 * run.dt
    );
    for o in &run.outcomes {
        println!(
            "  {:>2} {:<18} {:<8} {:>6.2}-{:<6.2} {} {}",
            o.index,
            o.action.name(),
            o.object.as_deref().unwrap_or("-"),
            o.start,
            o.end,
            if o.ok { "ok  " } else { "FAIL" },
            o.message
        );
    }
    println!("contact states:");
    for s in &run.contact_states {
        println!("  {:>6.2}-{:<6.2} {}", s.start, s.end, s.state);
    }
    for (name, p) in &run.final_object_poses {
        println!("final {name}: {p}");
    }
    for (name, v) in &run.final_articulations {
        if scene.articulation_axis(name).is_some_and(|j| j.prismatic) {
            println!("final {name}: {:.1} mm", v * 1000.0);
        } else {
            println!("final {name}: {:.1} degrees", v.to_degrees());
        }
    }
    if let Some(f) = &run.failure {
        eprintln!("lfo: {}: {f}", a.task.display());
    }
    for out in a.output.iter().chain(&a.joints) {
        eprintln!("wrote {}", out.display());
    }
    Ok(code)
}
