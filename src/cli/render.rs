//! `lfo render`: one frame of a scene as a PNG.

use super::{bad, CliResult};
use clap::Args;
use lfo::render::{
    default_size, default_view, encode_png, parse_size, state, Backend, Renderer, RendererOptions,
    RunPoses, SceneFrame, View,
};
use lfo::scene::Scene;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lfo render`.
#[derive(Args)]
pub struct RenderArgs {
    /// The scene (a folder with scene.toml, or a scene file).
    #[arg(long)]
    pub scene: PathBuf,
    /// A sim run's MCAP: draw the bodies where the run had them at --at.
    #[arg(long, conflicts_with = "demo", requires = "at")]
    pub run: Option<PathBuf>,
    /// A demonstration: draw the demonstrator's hands at --at as spheres (left blue, right
    /// green) in the scene's initial state.
    #[arg(long, requires = "at")]
    pub demo: Option<PathBuf>,
    /// Time in seconds on the run's or demonstration's clock.
    #[arg(long)]
    pub at: Option<f64>,
    /// The PNG to write.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Image size WIDTHxHEIGHT (default: the scene camera's size for the camera view,
    /// 640x480 otherwise).
    #[arg(long)]
    pub size: Option<String>,
    /// View: camera (the scene's camera), front, top (default: camera when the scene has one).
    #[arg(long)]
    pub view: Option<String>,
    /// Set an articulation before drawing, NAME=POSITION in rad or m (e.g. door=1.2);
    /// repeatable.
    #[arg(long = "set", value_name = "NAME=POSITION")]
    pub set: Vec<String>,
    /// Graphics backend: auto, vulkan, gl.
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Multisampling (antialiasing): 4 (where the adapter has it) or 1 (default: 4 on a GPU,
    /// 1 in software).
    #[arg(long)]
    pub samples: Option<u32>,
}

/// Runs `lfo render`.
pub fn run(a: RenderArgs) -> CliResult {
    lfo::render::gpu::quiet_vulkan_device_select();
    if a.at.is_some() && a.run.is_none() && a.demo.is_none() {
        return Err(bad("--at needs --run or --demo"));
    }
    let backend: Backend = a.backend.parse().map_err(bad)?;
    let scene = Scene::load(&a.scene).map_err(bad)?;
    let view = match &a.view {
        Some(v) => v.parse::<View>().map_err(bad)?,
        None => default_view(&scene),
    };
    if view == View::Camera && scene.camera.is_none() {
        return Err(bad(format!(
            "{}: the scene has no [camera]; use --view front or --view top",
            scene.path.display()
        )));
    }
    let (width, height) = match &a.size {
        Some(s) => parse_size(s).map_err(bad)?,
        None => default_size(view, &scene),
    };
    let mut sets = Vec::new();
    for s in &a.set {
        let (name, value) = s.split_once('=').ok_or_else(|| {
            bad(format!(
                "--set '{s}': expected NAME=POSITION, e.g. door=1.2"
            ))
        })?;
        let value: f64 = value
            .trim()
            .parse()
            .map_err(|_| bad(format!("--set '{s}': '{value}' is not a number")))?;
        sets.push((name.trim().to_string(), value));
    }
    let run = match &a.run {
        Some(p) => {
            let r = RunPoses::read(p).map_err(bad)?;
            r.poses_at(a.at.unwrap_or(f64::NAN)).map_err(bad)?;
            Some(r)
        }
        None => None,
    };
    let demo = match &a.demo {
        Some(p) => Some(super::split::load_demo(p, None)?),
        None => None,
    };

    let started = Instant::now();
    let mut renderer = Renderer::new(RendererOptions {
        backend,
        samples: a.samples,
    })
    .map_err(bad)?;
    let startup_ms = started.elapsed().as_secs_f64() * 1e3;
    renderer.check_size(width, height).map_err(bad)?;

    let mut frame = SceneFrame::new(&scene).map_err(bad)?;
    for (name, value) in &sets {
        frame.set_articulation(&scene, name, *value).map_err(bad)?;
    }
    let mut what = "the scene's initial state".to_string();
    if let (Some(r), Some(t)) = (&run, a.at) {
        let moved = r.apply(&mut frame.frame, t).map_err(bad)?;
        what = format!("{} at {t} s ({moved} bodies)", r.path.display());
    }
    if let (Some(d), Some(p), Some(t)) = (&demo, &a.demo, a.at) {
        let n = state::add_hands(&mut frame.frame, d, p, &scene, t).map_err(bad)?;
        what = format!("{} at {t} s ({n} hands tracked)", p.display());
    }
    let t = Instant::now();
    let image = frame
        .render(&mut renderer, &scene, view, width, height)
        .map_err(bad)?;
    let frame_ms = t.elapsed().as_secs_f64() * 1e3;
    let png = encode_png(&image).map_err(bad)?;
    lfo::io::write_bytes_atomic(&a.output, &png).map_err(bad)?;
    println!(
        "{}: {width}x{height}, view {view}, {what}; adapter {} ({} samples); start-up {startup_ms:.0} ms, frame {frame_ms:.1} ms",
        a.output.display(),
        renderer.adapter(),
        renderer.samples(),
    );
    Ok(0)
}
