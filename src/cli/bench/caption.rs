//! `lfo bench caption`: describing every segment of a generated 60 s demonstration (heating
//! the cup and bringing it back, three times) with the
//! learned captioner, on tract and on ONNX Runtime (each in its own process: ort takes one
//! backend per process).

use crate::cli::chain::{BackendArgs, BackendKind, DEFAULT_MODEL, DEFAULT_SCENE};
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::describe::{hand_path_world, Describer};
use lfo::split::{split_velocity, VelocityParams};

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lfo bench caption`.
#[derive(Args)]
pub struct BenchCaptionArgs {
    /// The scene.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// The captioner.
    #[arg(long, default_value = DEFAULT_MODEL)]
    pub model: PathBuf,
    /// Seed of the generated demonstration.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Timed repetitions (the median is reported).
    #[arg(long, default_value_t = 20)]
    pub repeats: usize,
    /// Measure only this runtime, in this process (default: both, each in a child process).
    #[arg(long, value_enum)]
    pub backend: Option<BackendKind>,
    /// ONNX Runtime's library; default $ORT_DYLIB_PATH, then the onnxruntime Python package.
    #[arg(long)]
    pub ort_library: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Figures of one backend (seconds).
#[derive(Serialize, Deserialize, Clone, Debug)]
pub struct CaptionBench {
    /// The runtime.
    pub backend: String,
    /// Length of the demonstration.
    pub demo_s: f64,
    /// Segments described.
    pub segments: usize,
    /// Loading the model (parsing, optimising).
    pub load_s: f64,
    /// The first description of all segments (includes plan building).
    pub first_s: f64,
    /// Median over the repetitions of describing all segments (features, decoding, events).
    pub median_s: f64,
    /// Fastest repetition.
    pub min_s: f64,
    /// The captions (the same on every backend).
    pub captions: Vec<String>,
}

fn measure(a: &BenchCaptionArgs, kind: BackendKind) -> Result<CaptionBench, crate::cli::CliError> {
    let (scene, demo, _) =
        super::synthetic_demo(&a.scene, &lfo::synth::Script::heat_and_return(3), a.seed)?;
    let segs = split_velocity(&demo, &VelocityParams::default()).map_err(bad)?;
    let path = hand_path_world(&demo, &scene).map_err(bad)?;
    let runtime = BackendArgs {
        backend: kind,
        ort_library: a.ort_library.clone(),
    };
    let t0 = Instant::now();
    let model = runtime.load(&a.model)?;
    let load_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let first = model.describe(&path, &segs.segments, &scene).map_err(bad)?;
    let first_s = t1.elapsed().as_secs_f64();
    let mut times = Vec::with_capacity(a.repeats.max(1));
    for _ in 0..a.repeats.max(1) {
        let t = Instant::now();
        let d = model.describe(&path, &segs.segments, &scene).map_err(bad)?;
        times.push(t.elapsed().as_secs_f64());
        std::hint::black_box(d);
    }
    times.sort_by(f64::total_cmp);
    Ok(CaptionBench {
        backend: runtime.backend().name().to_string(),
        demo_s: demo.duration_s(),
        segments: segs.segments.len(),
        load_s,
        first_s,
        median_s: times[times.len() / 2],
        min_s: times[0],
        captions: first.into_iter().map(|d| d.text).collect(),
    })
}

fn child(a: &BenchCaptionArgs, kind: &str) -> Result<CaptionBench, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let mut cmd = std::process::Command::new(exe);
    cmd.args(["bench", "caption", "--json", "--backend", kind])
        .arg("--scene")
        .arg(&a.scene)
        .arg("--model")
        .arg(&a.model)
        .args([
            "--seed",
            &a.seed.to_string(),
            "--repeats",
            &a.repeats.to_string(),
        ]);
    if let Some(l) = &a.ort_library {
        cmd.arg("--ort-library").arg(l);
    }
    let out = cmd.output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    serde_json::from_slice(&out.stdout).map_err(|e| e.to_string())
}

/// Runs `lfo bench caption`.
pub fn run(a: BenchCaptionArgs) -> CliResult {
    if let Some(kind) = a.backend {
        let b = measure(&a, kind)?;
        if a.json {
            return print_json(&b);
        }
        print_one(&b);
        return Ok(0);
    }
    let mut all = Vec::new();
    for kind in ["tract", "onnxruntime"] {
        match child(&a, kind) {
            Ok(b) => all.push(b),
            Err(e) => eprintln!("lfo: note: {kind}: {e}"),
        }
    }
    if all.is_empty() {
        return Err(bad("no backend could run the captioner"));
    }
    if all.len() == 2 && all[0].captions != all[1].captions {
        eprintln!("lfo: warning: tract and onnxruntime gave different captions");
    }
    if a.json {
        return print_json(&all);
    }
    for b in &all {
        print_one(b);
    }
    Ok(0)
}

fn print_one(b: &CaptionBench) {
    println!(
        "{:<12} {} segments of a {:.1} s demonstration: {:.2} ms median, {:.2} ms fastest (target < 50 ms); first {:.1} ms, load {:.1} ms",
        b.backend,
        b.segments,
        b.demo_s,
        b.median_s * 1e3,
        b.min_s * 1e3,
        b.first_s * 1e3,
        b.load_s * 1e3
    );
}
