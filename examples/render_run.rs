//! Simulates a task of the microwave scene, writes the run's MCAP and a keyframe PNG at the
//! end of each step (front view), the way a report takes its keyframes. Run:
//! `cargo run --release --example render_run -- [TASK] [OUT_DIR]` (default heat-cup, /tmp).
use lfo::render::{Renderer, RendererOptions, RunPoses, SceneFrame, View};
use lfo::scene::Scene;
use lfo::sim::{simulate, SimOptions};
use lfo::task::TaskModel;
use std::path::{Path, PathBuf};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    lfo::render::gpu::quiet_vulkan_device_select();
    let mut args = std::env::args().skip(1);
    let task_name = args.next().unwrap_or_else(|| "heat-cup".into());
    let out = PathBuf::from(args.next().unwrap_or_else(|| "/tmp".into()));
    let scene = Scene::load(Path::new("scenes/microwave"))?;
    let task = TaskModel::load(Path::new(&format!(
        "scenes/microwave/tasks/{task_name}.json"
    )))?;
    let run = simulate(&scene, &task, SimOptions::default())?;
    let mcap = out.join(format!("{task_name}.mcap"));
    lfo::sim::record::write_mcap(&run, &mcap)?;
    println!(
        "{}: {} steps, success {}, {:?}",
        mcap.display(),
        run.steps,
        run.success,
        run.failure
    );
    let poses = RunPoses::from_run(&run, &mcap)?;
    let mut renderer = Renderer::new(RendererOptions {
        samples: Some(4),
        ..Default::default()
    })?;
    let mut frame = SceneFrame::new(&scene)?;
    let (start, end) = poses.range();
    for o in &run.outcomes {
        let t = o.end.clamp(start, end);
        poses.apply(&mut frame.frame, t)?;
        let png = frame.render_png(&mut renderer, &scene, View::Front, 640, 480)?;
        let file = out.join(format!("{task_name}-{:02}-{:?}.png", o.index, o.action));
        std::fs::write(&file, png)?;
        println!("{} at {t:.2} s: {}", file.display(), o.message);
    }
    println!("adapter {}", renderer.adapter());
    Ok(())
}
