//! `lfo bench render`.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::render::{encode_png, parse_size, Backend, Renderer, RendererOptions, SceneFrame, View};
use lfo::scene::Scene;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lfo bench render`.
#[derive(Args)]
pub struct BenchRenderArgs {
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// Image size WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480")]
    pub size: String,
    /// View: camera, front, top.
    #[arg(long, default_value = "camera")]
    pub view: String,
    /// Timed frames after the first.
    #[arg(long, default_value_t = 50)]
    pub frames: usize,
    /// Graphics backend: auto, vulkan, gl.
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Multisampling: 4 (where the adapter has it) or 1 (default: 4 on a GPU, 1 in software).
    #[arg(long)]
    pub samples: Option<u32>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Figures {
    adapter: String,
    samples: u32,
    width: u32,
    height: u32,
    view: String,
    triangles: usize,
    renderer_startup_ms: f64,
    scene_load_ms: f64,
    scene_frame_ms: f64,
    first_frame_ms: f64,
    frames: usize,
    frame_ms_median: f64,
    frame_ms_min: f64,
    frame_ms_max: f64,
    png_encode_ms: f64,
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// Runs `lfo bench render`.
pub fn run(a: BenchRenderArgs) -> CliResult {
    lfo::render::gpu::quiet_vulkan_device_select();
    let backend: Backend = a.backend.parse().map_err(bad)?;
    let view: View = a.view.parse().map_err(bad)?;
    let (width, height) = parse_size(&a.size).map_err(bad)?;
    if a.frames == 0 {
        return Err(bad("--frames must be at least 1"));
    }
    let t = Instant::now();
    let mut renderer = Renderer::new(RendererOptions {
        backend,
        samples: a.samples,
    })
    .map_err(bad)?;
    let startup = ms(t);
    renderer.check_size(width, height).map_err(bad)?;
    let t = Instant::now();
    let scene = Scene::load(&a.scene).map_err(bad)?;
    let scene_load = ms(t);
    let t = Instant::now();
    let mut frame = SceneFrame::new(&scene).map_err(bad)?;
    let scene_frame = ms(t);
    let triangles = frame.frame.parts.iter().map(|p| p.mesh.triangles()).sum();
    let t = Instant::now();
    let image = frame
        .render(&mut renderer, &scene, view, width, height)
        .map_err(bad)?;
    let first = ms(t);
    let has_door = scene.articulation("door").is_some();
    let mut times = Vec::with_capacity(a.frames);
    for i in 0..a.frames {
        // Each frame is posed anew (the door swings) so nothing is cached between frames.
        if has_door {
            frame
                .set_articulation(&scene, "door", 1.5 * i as f64 / a.frames as f64)
                .map_err(bad)?;
        }
        let t = Instant::now();
        let img = frame
            .render(&mut renderer, &scene, view, width, height)
            .map_err(bad)?;
        times.push(ms(t));
        std::hint::black_box(img);
    }
    let t = Instant::now();
    let png = encode_png(&image).map_err(bad)?;
    let png_ms = ms(t);
    std::hint::black_box(png);
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let f = Figures {
        adapter: renderer.adapter().to_string(),
        samples: renderer.samples(),
        width,
        height,
        view: view.to_string(),
        triangles,
        renderer_startup_ms: startup,
        scene_load_ms: scene_load,
        scene_frame_ms: scene_frame,
        first_frame_ms: first,
        frames: a.frames,
        frame_ms_median: sorted[sorted.len() / 2],
        frame_ms_min: sorted[0],
        frame_ms_max: sorted[sorted.len() - 1],
        png_encode_ms: png_ms,
    };
    if a.json {
        return print_json(&f);
    }
    println!("adapter: {} ({} samples per pixel)", f.adapter, f.samples);
    println!(
        "scene {}: {} triangles; view {}, {}x{}",
        scene.config.name, f.triangles, f.view, width, height
    );
    println!(
        "start-up: renderer {:.1} ms, scene load {:.1} ms, world and meshes {:.1} ms, first frame {:.1} ms",
        f.renderer_startup_ms, f.scene_load_ms, f.scene_frame_ms, f.first_frame_ms
    );
    println!(
        "frame (draw and read back): median {:.2} ms, min {:.2} ms, max {:.2} ms over {} frames",
        f.frame_ms_median, f.frame_ms_min, f.frame_ms_max, f.frames
    );
    println!("PNG encoding: {:.1} ms", f.png_encode_ms);
    Ok(0)
}
