//! `lfo bench report`: the report of a generated 60 s demonstration, from its artifact folder
//! to the HTML file, with the time of each part.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::chain::{default_matcher, run_chain};
use lfo::render::{Backend, Renderer, RendererOptions};
use lfo::report::{self, Artifacts, KeyframeOptions, Keyframes};
use lfo::synth::{Action, Script};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lfo bench report`.
#[derive(Args)]
pub struct BenchReportArgs {
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// Seed of the generated demonstration.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Graphics backend for the keyframes: auto, vulkan, gl.
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Keep the artifact folder and the report here (default: a temporary folder, removed).
    #[arg(long)]
    pub keep: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Figures of `lfo bench report` (seconds unless named otherwise).
#[derive(Serialize)]
pub struct ReportBench {
    /// Length of the demonstration.
    pub demo_s: f64,
    /// Segments.
    pub segments: usize,
    /// Task steps (one keyframe each).
    pub steps: usize,
    /// Keyframes rendered.
    pub keyframes: usize,
    /// The adapter, or why there were no keyframes.
    pub adapter: String,
    /// Reading and checking the artifact folder.
    pub read_s: f64,
    /// Loading the scene.
    pub scene_s: f64,
    /// Starting the renderer.
    pub renderer_startup_s: f64,
    /// Rendering and encoding the keyframes.
    pub keyframes_s: f64,
    /// Drawing the figures and writing the HTML.
    pub html_s: f64,
    /// Writing the file.
    pub write_s: f64,
    /// Everything from the folder to the file.
    pub total_s: f64,
    /// Size of the report (bytes).
    pub bytes: usize,
}

/// About 60 s: the cup moved on the table and put in the microwave, the door opened and
/// closed seven times, with pauses and drifts between (unintended "nothing" sections).
pub fn script() -> Script {
    let door = || "door".to_string();
    let open = || Action::Open {
        articulation: door(),
        angle_deg: None,
        travel_m: None,
    };
    let close = || Action::Close {
        articulation: door(),
    };
    let pick = || Action::Pick {
        object: "cup".into(),
    };
    let place = |s: &str| Action::Place {
        object: "cup".into(),
        surface: s.into(),
        at: None,
    };
    let pause = |s: f64| Action::Pause { seconds: Some(s) };
    let mut actions = vec![
        open(),
        pick(),
        place("table_top"),
        pause(2.0),
        pick(),
        place("microwave_floor"),
        close(),
        pause(2.0),
    ];
    for k in 0..6 {
        actions.extend([open(), close()]);
        actions.push(match k % 3 {
            0 => Action::Drift,
            1 => pause(2.0),
            _ => pause(1.5),
        });
    }
    actions.pop();
    Script {
        name: "bench-report".into(),
        actions,
    }
}

/// Runs `lfo bench report`.
pub fn run(a: BenchReportArgs) -> CliResult {
    let backend: Backend = a.backend.parse().map_err(bad)?;
    let (scene, demo, registration) = super::synthetic_demo(&a.scene, &script(), a.seed)?;
    let out = run_chain(&demo, &scene, "bench-report", &default_matcher()).map_err(bad)?;
    let tmp;
    let dir = match &a.keep {
        Some(d) => {
            std::fs::create_dir_all(d).map_err(|e| bad(format!("{}: {e}", d.display())))?;
            d.clone()
        }
        None => {
            tmp = tempfile_dir()?;
            tmp.0.clone()
        }
    };
    let demo_path = dir.join("generated.mcap");
    report::artifacts::write_folder(
        &dir,
        &demo_path,
        &a.scene,
        "bench-report",
        &demo,
        &registration,
        &out,
    )
    .map_err(bad)?;

    let t0 = Instant::now();
    let artifacts = Artifacts::load(&dir).map_err(bad)?;
    let t1 = Instant::now();
    let scene = report::scene_of(&artifacts, None).map_err(bad)?;
    let t2 = Instant::now();
    lfo::render::gpu::quiet_vulkan_device_select();
    let renderer = Renderer::new(RendererOptions {
        backend,
        samples: None,
    });
    let t3 = Instant::now();
    let options = KeyframeOptions {
        backend,
        ..Default::default()
    };
    let keyframes = match renderer {
        Ok(mut r) => match report::keyframes::render_keyframes(
            &scene,
            &artifacts.sim,
            &artifacts.poses,
            &mut r,
            &options,
        ) {
            Ok(frames) => Keyframes::Rendered {
                adapter: r.adapter().to_string(),
                view: options.view,
                frames,
            },
            Err(e) => Keyframes::Unavailable(e.to_string()),
        },
        Err(e) => Keyframes::Unavailable(e.to_string()),
    };
    let t4 = Instant::now();
    let html = report::build_html(&artifacts, Some(&scene), &keyframes);
    let t5 = Instant::now();
    let path = dir.join(report::artifacts::REPORT);
    report::write(&path, &html).map_err(bad)?;
    let t6 = Instant::now();
    let (n, adapter) = match &keyframes {
        Keyframes::Rendered {
            adapter, frames, ..
        } => (frames.len(), adapter.clone()),
        Keyframes::Unavailable(why) => (0, format!("none: {why}")),
    };
    let b = ReportBench {
        demo_s: demo.duration_s(),
        segments: artifacts.segments.segments.len(),
        steps: artifacts.task.steps.len(),
        keyframes: n,
        adapter,
        read_s: (t1 - t0).as_secs_f64(),
        scene_s: (t2 - t1).as_secs_f64(),
        renderer_startup_s: (t3 - t2).as_secs_f64(),
        keyframes_s: (t4 - t3).as_secs_f64(),
        html_s: (t5 - t4).as_secs_f64(),
        write_s: (t6 - t5).as_secs_f64(),
        total_s: (t6 - t0).as_secs_f64(),
        bytes: html.len(),
    };
    if a.json {
        return print_json(&b);
    }
    println!(
        "report of a {:.1} s demonstration ({} segments, {} steps, {} keyframes): {:.3} s in all (target < 3 s), {:.2} MB",
        b.demo_s,
        b.segments,
        b.steps,
        b.keyframes,
        b.total_s,
        b.bytes as f64 / 1e6
    );
    println!(
        "  read the folder {:.3} s, scene {:.3} s, renderer start-up {:.3} s, keyframes {:.3} s, figures and HTML {:.3} s, write {:.3} s",
        b.read_s, b.scene_s, b.renderer_startup_s, b.keyframes_s, b.html_s, b.write_s
    );
    println!("  adapter: {}", b.adapter);
    if a.keep.is_some() {
        println!("  {}", path.display());
    }
    Ok(0)
}

/// A temporary folder removed when dropped.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn tempfile_dir() -> Result<TempDir, crate::cli::CliError> {
    let base = std::env::temp_dir().join(format!("lfo-bench-report-{}", std::process::id()));
    std::fs::create_dir_all(&base).map_err(|e| bad(format!("{}: {e}", base.display())))?;
    Ok(TempDir(base))
}
