//! `lfo synth` and `lfo synth dataset`.

use super::{bad, print_json, CliResult};
use clap::{Args, Subcommand};
use lfo::scene::Scene;
use lfo::synth::noise::{observe, NoiseProfile};
use lfo::synth::reaches::Noise;
use lfo::synth::{generate, Script, SynthParams};
use std::path::PathBuf;

/// Arguments of `lfo synth`.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SynthArgs {
    #[command(subcommand)]
    command: Option<SynthCommand>,
    #[command(flatten)]
    one: OneArgs,
}

#[derive(Subcommand)]
enum SynthCommand {
    /// Generate a dataset of varied demonstrations with a manifest.
    Dataset(DatasetArgs),
}

/// Arguments for one demonstration.
#[derive(Args)]
struct OneArgs {
    /// The scene (a folder with scene.toml, or the file).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// The script: a TOML or JSON file, or a built-in name acting on what the scene holds
    /// (put-in, also called heat-cup; take-out; open-close; move-cup).
    #[arg(long)]
    script: Option<String>,
    /// Seed of every random draw (same seed, same bytes).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The observation's noise: a sensor profile (none, mocap, kinect, kinect2x; see the
    /// README), or the hand tracker's position jitter alone, standard deviation per axis in mm.
    #[arg(long, default_value = "5")]
    noise: String,
    /// Probability that a frame is dropped.
    #[arg(long, default_value_t = Noise::default().drop_prob)]
    drop: f64,
    /// Probability that a frame has low confidence.
    #[arg(long, default_value_t = Noise::default().low_confidence_prob)]
    low_confidence: f64,
    /// Timestamp jitter, standard deviation in ms.
    #[arg(long, default_value_t = Noise::default().timestamp_jitter_s * 1e3)]
    timestamp_jitter: f64,
    /// Pace: multiplies the drawn peak hand speeds.
    #[arg(long, default_value_t = 1.0)]
    speed: f64,
    /// Fraction of a reach during which the next one already starts.
    #[arg(long, default_value_t = SynthParams::default().overlap)]
    overlap: f64,
    /// Tracking rate in Hz.
    #[arg(long, default_value_t = 30.0)]
    rate: f64,
    /// Output MCAP file.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Also render camera images (`foxglove.CompressedImage`, PNG) of the scene as the
    /// demonstrator's camera sees it, on /lfo/camera/image.
    #[arg(long)]
    render_frames: bool,
    /// Frame rate of the rendered images (Hz).
    #[arg(long, default_value_t = lfo::render::video::DEFAULT_FPS, requires = "render_frames")]
    fps: f64,
    /// Size of the rendered images, WIDTHxHEIGHT (default: the scene camera's).
    #[arg(long, requires = "render_frames")]
    frame_size: Option<String>,
    /// Print a JSON summary instead of a line.
    #[arg(long)]
    json: bool,
}

/// Arguments of `lfo synth dataset`.
#[derive(Args)]
struct DatasetArgs {
    /// The scene (a folder with scene.toml, or the file).
    #[arg(long)]
    scene: PathBuf,
    /// Number of demonstrations.
    #[arg(long, default_value_t = 200)]
    n: usize,
    /// Dataset seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output folder (demo-NNNN.mcap and manifest.json).
    #[arg(short, long)]
    output: PathBuf,
    /// Replace what the output folder holds (a folder with files is refused otherwise).
    #[arg(long)]
    force: bool,
    /// Worker threads (default: the machine's cores).
    #[arg(long)]
    threads: Option<usize>,
    /// A sensor noise profile for the observation (in place of the drawn hand jitter).
    #[arg(long, value_enum)]
    noise: Option<NoiseProfile>,
}

/// The `--noise` of `lfo synth`: a profile, or hand jitter in mm.
enum NoiseArg {
    Profile(NoiseProfile),
    JitterMm(f64),
}

fn parse_noise(text: &str) -> Result<NoiseArg, super::CliError> {
    use clap::ValueEnum;
    if let Ok(p) = NoiseProfile::from_str(text, true) {
        return Ok(NoiseArg::Profile(p));
    }
    match text.parse::<f64>() {
        Ok(v) => Ok(NoiseArg::JitterMm(v)),
        Err(_) => Err(bad(format!(
            "--noise must be a profile (none, mocap, kinect, kinect2x) or a jitter in mm (got {text:?})"
        ))),
    }
}

fn load_scene(path: &std::path::Path) -> Result<Scene, super::CliError> {
    Scene::load(path).map_err(bad)
}

/// A script file, or a built-in script acting on what the scene holds.
fn load_script(
    name: &str,
    scene: &Scene,
    scene_path: &std::path::Path,
) -> Result<Script, super::CliError> {
    let builtin = Script::builtin(name).is_some() && !std::path::Path::new(name).exists();
    let roles = match lfo::synth::script::Roles::of(scene) {
        Ok(r) => r,
        Err(why) if builtin => {
            return Err(bad(format!(
                "{}: the built-in script {name} cannot run here: the scene {why}",
                scene_path.display()
            )))
        }
        Err(_) => Default::default(),
    };
    Script::load_with(name, &roles).map_err(bad)
}

/// Runs `lfo synth`.
pub fn run(a: SynthArgs) -> CliResult {
    if let Some(SynthCommand::Dataset(d)) = a.command {
        return run_dataset(d);
    }
    let o = a.one;
    let (Some(scene_path), Some(script_name), Some(output)) = (&o.scene, &o.script, &o.output)
    else {
        return Err(bad(
            "lfo synth needs --scene, --script and -o (or the dataset subcommand)",
        ));
    };
    let scene = load_scene(scene_path)?;
    let script = load_script(script_name, &scene, scene_path)?;
    let noise = parse_noise(&o.noise)?;
    let jitter_mm = match noise {
        NoiseArg::JitterMm(v) => v,
        NoiseArg::Profile(_) => 0.0,
    };
    for (what, v, lo, hi) in [
        ("--noise", jitter_mm, 0.0, 100.0),
        ("--drop", o.drop, 0.0, 0.5),
        ("--low-confidence", o.low_confidence, 0.0, 0.5),
        ("--timestamp-jitter", o.timestamp_jitter, 0.0, 20.0),
    ] {
        if !(v.is_finite() && v >= lo && v <= hi) {
            return Err(bad(format!(
                "{what} must be between {lo} and {hi} (got {v})"
            )));
        }
    }
    let params = SynthParams {
        seed: o.seed,
        rate_hz: o.rate,
        noise: match noise {
            NoiseArg::JitterMm(mm) => Noise {
                position_sigma_m: mm * 1e-3,
                drop_prob: o.drop,
                low_confidence_prob: o.low_confidence,
                timestamp_jitter_s: o.timestamp_jitter * 1e-3,
            },
            NoiseArg::Profile(_) => Noise::NONE,
        },
        speed: o.speed,
        overlap: o.overlap,
    };
    let size = match &o.frame_size {
        Some(t) => Some(lfo::render::parse_size(t).map_err(bad)?),
        None => None,
    };
    let mut demo =
        generate(&scene, &script, &params).map_err(|e| bad(format!("{script_name}: {e}")))?;
    if let NoiseArg::Profile(p) = noise {
        observe(&mut demo, p, params.seed);
    }
    if o.render_frames {
        lfo::render::gpu::quiet_vulkan_device_select();
        let mut renderer =
            lfo::render::Renderer::new(lfo::render::RendererOptions::default()).map_err(bad)?;
        demo.frames = lfo::render::video::render_demo_frames(
            &scene,
            &demo,
            output,
            &mut renderer,
            o.fps,
            size,
        )
        .map_err(bad)?;
    }
    lfo::demo::mcap::write(&demo, output, &Default::default()).map_err(bad)?;
    let gt = demo.truth.as_ref();
    let summary = serde_json::json!({
        "output": output,
        "duration_s": demo.duration_s(),
        "frames": demo.right.len(),
        "instructions": demo.instructions,
        "change_points": gt.map(|g| g.change_points_ns.len()),
        "sections": gt.map(|g| g.sections.len()),
        "images": demo.frames.len(),
    });
    if o.json {
        return print_json(&summary);
    }
    println!(
        "{}: {} in {}, {:.1} s, {} frames per hand, {} change points{}; said: {}",
        output.display(),
        script.name,
        scene.config.name,
        demo.duration_s(),
        demo.right.len(),
        gt.map(|g| g.change_points_ns.len()).unwrap_or(0),
        if demo.frames.is_empty() {
            String::new()
        } else {
            format!(", {} camera images at {} Hz", demo.frames.len(), o.fps)
        },
        demo.instructions.join("; ")
    );
    Ok(0)
}

fn run_dataset(d: DatasetArgs) -> CliResult {
    if d.n == 0 || d.n > 100_000 {
        return Err(bad("--n must be between 1 and 100000"));
    }
    let scene = load_scene(&d.scene)?;
    let threads = d
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        indicatif::ProgressBar::new(d.n as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let t = std::time::Instant::now();
    // Written whole or not at all, as `lfo run --out`.
    let staged = lfo::io::OutputDir::create(&d.output, d.force).map_err(bad)?;
    let manifest = lfo::synth::dataset::generate_dataset(
        &scene,
        &d.scene,
        lfo::synth::dataset::DatasetSpec {
            n: d.n,
            seed: d.seed,
            noise: d.noise,
        },
        staged.path(),
        threads,
        &|| bar.inc(1),
    )
    .map_err(|e| bad(format!("{}: {e}", d.output.display())))?;
    staged.commit().map_err(bad)?;
    bar.finish_and_clear();
    let total: f64 = manifest.demos.iter().map(|e| e.duration_s).sum();
    println!(
        "{}: {} demonstrations ({:.0} s of demonstration) in {:.1} s on {threads} thread(s); manifest.json lists their variation",
        d.output.display(),
        manifest.demos.len(),
        total,
        t.elapsed().as_secs_f64()
    );
    Ok(0)
}
