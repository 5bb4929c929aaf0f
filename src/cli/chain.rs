//! `lfo describe`, `lfo task`, `lfo validate` and `lfo run`: the chain from a demonstration
//! to a verdict, stage by stage or all at once.

use super::{bad, chain_error, print_json, CliError, CliResult, EXIT_FAILED};
use clap::Args;
use lfo::chain::{
    default_matcher, learn_task, run_chain_with, scene_registered, understand_with,
    validate_observed,
};
use lfo::demo::Demonstration;
use lfo::describe::{Backend, Describer, KinematicDescriber, OnnxDescriber};
use lfo::report;
use lfo::scene::register::Registration;
use lfo::scene::Scene;
use lfo::split::{split_velocity, VelocityParams};
use lfo::validate::{describe_state, Verdict};
use std::path::{Path, PathBuf};

/// The scene used when none is given.
pub const DEFAULT_SCENE: &str = "scenes/microwave";
/// The demonstration `lfo run` uses when none is given.
pub const DEFAULT_DEMO: &str = "scenes/microwave/demos/heat-cup.mcap";
/// The learned captioner used with `--describer onnx` when no `--model` is given.
pub const DEFAULT_MODEL: &str = "models/captioner.onnx";

/// Which describer turns segments into words.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DescriberKind {
    /// From the hand path and the scene's objects (no model).
    Kinematic,
    /// A learned captioner (an ONNX model, see models/README.md).
    Onnx,
}

/// Which runtime runs ONNX models.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BackendKind {
    /// tract: pure Rust, built in.
    Tract,
    /// ONNX Runtime's shared library, loaded at run time.
    Onnxruntime,
}

/// The ONNX runtime options.
#[derive(Args, Clone, Debug)]
pub struct BackendArgs {
    /// Which runtime runs the ONNX model.
    #[arg(long, value_enum, default_value_t = BackendKind::Tract)]
    pub backend: BackendKind,
    /// ONNX Runtime's library (libonnxruntime.so) for --backend onnxruntime; default
    /// $ORT_DYLIB_PATH, then the one in the onnxruntime Python package.
    #[arg(long)]
    pub ort_library: Option<PathBuf>,
}

impl BackendArgs {
    /// The backend these options name.
    pub fn backend(&self) -> Backend {
        match self.backend {
            BackendKind::Tract => Backend::Tract,
            BackendKind::Onnxruntime => Backend::OnnxRuntime(self.ort_library.clone()),
        }
    }

    /// Loads an ONNX captioner with this backend.
    pub fn load(&self, model: &Path) -> Result<OnnxDescriber, CliError> {
        OnnxDescriber::load(model, &self.backend()).map_err(bad)
    }
}

/// The describer options.
#[derive(Args, Clone, Debug)]
pub struct DescriberArgs {
    /// How segments are described.
    #[arg(long, value_enum, default_value_t = DescriberKind::Kinematic)]
    pub describer: DescriberKind,
    /// The ONNX captioner for --describer onnx (its vocabulary beside it).
    #[arg(long, default_value = DEFAULT_MODEL)]
    pub model: PathBuf,
    /// The ONNX runtime.
    #[command(flatten)]
    pub runtime: BackendArgs,
}

impl DescriberArgs {
    /// The describer these options name.
    pub fn load(&self) -> Result<Box<dyn Describer>, CliError> {
        Ok(match self.describer {
            DescriberKind::Kinematic => Box::new(KinematicDescriber::default()),
            DescriberKind::Onnx => Box::new(self.runtime.load(&self.model)?),
        })
    }
    /// The describer in words (which one, and its model).
    pub fn label(&self) -> String {
        match self.describer {
            DescriberKind::Kinematic => "kinematic".into(),
            DescriberKind::Onnx => format!("onnx {}", self.model.display()),
        }
    }
}

/// A demonstration and its scene.
#[derive(Args)]
pub struct DemoArgs {
    /// The demonstration (MCAP, Azure Kinect JSON or Kinect v2 CSV).
    pub demo: PathBuf,
    /// The scene: a folder with scene.toml, or the file itself.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// The describer.
    #[command(flatten)]
    pub describe: DescriberArgs,
}

/// Arguments of `lfo task`.
#[derive(Args)]
pub struct TaskArgs {
    /// The demonstration and scene.
    #[command(flatten)]
    pub input: DemoArgs,
    /// Write the task model here (JSON) instead of printing it.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// Arguments of `lfo run`.
#[derive(Args)]
pub struct RunArgs {
    /// The demonstration (MCAP, Kinect, or a video: AVI, MP4, ... tracked as `lfo track`
    /// does); default: the embedded heat-cup demonstration.
    pub demo: Option<PathBuf>,
    /// The scene.
    #[arg(long, default_value = DEFAULT_SCENE)]
    pub scene: PathBuf,
    /// Another robot in place of the scene's, its base where the scene's stands: a robot
    /// folder (robots/NAME, with its robot.toml), or a URDF that has the links and joints the
    /// scene's [robot] settings name.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// The folder for the artifacts.
    #[arg(long, default_value = "lfo-run")]
    pub out: PathBuf,
    /// Replace what --out holds (a run into a folder with files refuses otherwise).
    #[arg(long)]
    pub force: bool,
    /// Print the verdict as JSON.
    #[arg(long)]
    pub json: bool,
    /// The describer.
    #[command(flatten)]
    pub describe: DescriberArgs,
    /// Do not write report.html.
    #[arg(long)]
    pub no_report: bool,
    /// For a video: the camera and what was said (--instructions and --calibration also
    /// replace a recording's own).
    #[command(flatten)]
    pub video: super::track::VideoArgs,
    /// For a video: the hand models' folder.
    #[arg(long, default_value = lfo::track::DEFAULT_MODELS)]
    pub hand_models: PathBuf,
}

impl RunArgs {
    /// The demonstration `lfo run` works on: a video tracked, or a recording read; with
    /// `--instructions` in place of its own.
    fn demonstration(&self, path: &Path) -> Result<Demonstration, CliError> {
        let mut demo = if super::track::is_video(path) {
            // One ONNX runtime per process: the captioner's where it runs one, else ONNX
            // Runtime where its library is found.
            let backend = match self.describe.describer {
                DescriberKind::Onnx => self.describe.runtime.backend(),
                DescriberKind::Kinematic => match lfo::onnx::find_onnxruntime() {
                    Some(_) => Backend::OnnxRuntime(None),
                    None => Backend::Tract,
                },
            };
            let options = lfo::track::TrackOptions {
                models: self.hand_models.clone(),
                backend,
                ..Default::default()
            };
            let scene = Scene::load(&self.scene).map_err(bad)?;
            super::track::track_demonstration(path, &options, &self.video, Some(&scene))?
        } else {
            let mut demo = lfo::demo::load(path).map_err(bad)?;
            if let Some(cal) = &self.video.calibration {
                let pose = lfo::demo::calibration::Calibration::load(cal).map_err(bad)?;
                demo.metadata.set_calibration(&pose);
            }
            demo
        };
        if let Some(text) = &self.video.instructions {
            demo.instructions = lfo::demo::parse_instructions(text);
        }
        Ok(demo)
    }
}

fn load(demo: &Path, scene: &Path) -> Result<(Demonstration, Scene), CliError> {
    load_registered(demo, scene).map(|(d, s, _)| (d, s))
}

fn load_registered(
    demo: &Path,
    scene: &Path,
) -> Result<(Demonstration, Scene, Registration), CliError> {
    register(lfo::demo::load(demo).map_err(bad)?, demo, scene)
}

/// The scene registered to the demonstration `d` read from `demo`, with a note where the
/// recording has no calibration.
fn register(
    d: Demonstration,
    demo: &Path,
    scene: &Path,
) -> Result<(Demonstration, Scene, Registration), CliError> {
    let (s, r) = scene_registered(&d, scene).map_err(|e| chain_error(demo, e))?;
    if r.camera.starts_with("the scene's") {
        let how = match d.metadata.floor_estimate() {
            Some(f) => format!(
                "the scene's camera pose, tilted as the floor plane from the feet shows it ({} frames, up within {:.1} degrees), maps its tracks",
                f.frames, f.spread_deg
            ),
            None => "the scene's camera pose maps its tracks".to_owned(),
        };
        eprintln!(
            "lfo: note: {} has no camera calibration (--calibration, or lfo import --calibration); {how}",
            demo.display()
        );
    }
    Ok((d, s, r))
}

fn task_name(demo: &Path) -> String {
    demo.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "task".into())
}

/// Runs `lfo describe`.
pub fn describe(a: DemoArgs) -> CliResult {
    let (demo, scene) = load(&a.demo, &a.scene)?;
    let describer = a.describe.load()?;
    let at = |e: String| bad(format!("{}: {e}", a.demo.display()));
    let segs = split_velocity(&demo, &VelocityParams::default()).map_err(|e| at(e.to_string()))?;
    let (path, parts) = lfo::chain::seen(&demo, &scene).map_err(|e| at(e.to_string()))?;
    let d = describer
        .describe_seen(&path, &parts, &segs.segments, &scene)
        .map_err(|e| at(e.to_string()))?;
    if a.json {
        return print_json(&d);
    }
    for (x, s) in d.iter().zip(&segs.segments) {
        println!(
            "{:>3} {:>7.2}-{:<7.2} {}",
            x.segment,
            lfo::demo::ns_to_s(s.start_ns),
            lfo::demo::ns_to_s(s.end_ns),
            x.text
        );
    }
    Ok(0)
}

/// Runs `lfo task`.
pub fn task(a: TaskArgs) -> CliResult {
    let p = &a.input;
    let (demo, scene) = load(&p.demo, &p.scene)?;
    let describer = p.describe.load()?;
    let matcher = default_matcher();
    let (segs, d, m, path) = understand_with(&demo, &scene, &matcher, describer.as_ref())
        .map_err(|e| chain_error(&p.demo, e))?;
    let x = learn_task(&demo, &scene, &task_name(&p.demo), (&segs, &d, &m, &path))
        .map_err(|e| chain_error(&p.demo, e))?;
    for n in &x.notes {
        eprintln!("lfo: note: {n}");
    }
    for f in &x.fits {
        if let Some(r) = &f.fit.revolute {
            eprintln!(
                "step {} ({}): {} chosen; hinge axis [{:.3}, {:.3}, {:.3}] point [{:.3}, {:.3}, {:.3}] radius {:.3} m angle {:.1} deg, rms residual {:.1} mm",
                f.step, f.articulation, f.fit.choice.name(), r.axis[0], r.axis[1], r.axis[2],
                r.point[0], r.point[1], r.point[2], r.radius, r.swept_angle.to_degrees(), r.residuals.rms * 1000.0
            );
        }
    }
    let text = serde_json::to_string_pretty(&x.task).map_err(bad)?;
    match &a.output {
        Some(o) => {
            lfo::io::write_bytes_atomic(o, text.as_bytes())
                .map_err(|e| bad(format!("{}: {e}", o.display())))?;
            eprintln!("wrote {}", o.display());
        }
        None => println!("{text}"),
    }
    Ok(0)
}

fn print_verdict(v: &Verdict) {
    if v.pass {
        println!(
            "PASS: {} contact states as expected (from the {})",
            v.got.len(),
            v.expected_from
        );
        return;
    }
    println!("FAIL: {}", v.reason.as_deref().unwrap_or(""));
    if let Some(d) = &v.divergence {
        let show = |s: &Option<lfo::sim::contacts::ContactState>| {
            s.as_ref()
                .map(describe_state)
                .unwrap_or_else(|| "(none)".into())
        };
        println!(
            "  first diverging state {}: expected {}",
            d.index,
            show(&d.expected)
        );
        println!("  {:>28} got {}", "", show(&d.got));
        if let (Some(i), Some(act)) = (d.step, &d.action) {
            println!(
                "  at step {i} ({act}){}",
                d.instruction
                    .as_ref()
                    .map(|s| format!(" from \"{s}\""))
                    .unwrap_or_default()
            );
        }
    }
}

/// Runs `lfo validate`.
pub fn validate_cmd(a: DemoArgs) -> CliResult {
    let (demo, scene) = load(&a.demo, &a.scene)?;
    let describer = a.describe.load()?;
    let matcher = default_matcher();
    let (segs, d, m, path) = understand_with(&demo, &scene, &matcher, describer.as_ref())
        .map_err(|e| chain_error(&a.demo, e))?;
    let x = learn_task(&demo, &scene, &task_name(&a.demo), (&segs, &d, &m, &path))
        .map_err(|e| chain_error(&a.demo, e))?;
    let (_, v) = validate_observed(&demo, &scene, &x.task).map_err(|e| chain_error(&a.demo, e))?;
    if a.json {
        print_json(&v)?;
    } else {
        print_verdict(&v);
    }
    Ok(if v.pass { 0 } else { EXIT_FAILED })
}

/// Runs `lfo run`.
pub fn run(a: RunArgs) -> CliResult {
    let demo_path = a
        .demo
        .clone()
        .unwrap_or_else(|| PathBuf::from(DEFAULT_DEMO));
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let say = |s: &str| {
        if progress {
            eprintln!("lfo run: {s}");
        }
    };
    say(&format!("reading {}", demo_path.display()));
    let (demo, mut scene, registration) =
        register(a.demonstration(&demo_path)?, &demo_path, &a.scene)?;
    if let Some(urdf) = &a.robot {
        scene.set_robot(urdf).map_err(bad)?;
    }
    let describer = a.describe.load()?;
    // Written whole or not at all: a run that fails before its artifacts leaves --out as it was.
    let staged = lfo::io::OutputDir::create(&a.out, a.force).map_err(bad)?;
    let dir = staged.path().to_owned();
    say("split, describe, match, task, simulate, validate");
    let t0 = std::time::Instant::now();
    let name = task_name(&demo_path);
    let out = run_chain_with(&demo, &scene, &name, &default_matcher(), describer.as_ref())
        .map_err(|e| chain_error(&demo_path, e))?;
    say(&format!(
        "chain done in {:.2} s; writing artifacts",
        t0.elapsed().as_secs_f64()
    ));
    let manifest = report::artifacts::write_folder(
        &dir,
        &demo_path,
        &a.scene,
        &name,
        &demo,
        &registration,
        &out,
    )
    .map_err(bad)?;
    if a.no_report {
        say("report left out (--no-report)");
    } else {
        say("report: rendering keyframes");
        let artifacts =
            report::Artifacts::from_chain(&a.out, manifest, &demo, &out).map_err(bad)?;
        super::report::write_report(
            &artifacts,
            Ok(&scene),
            &dir.join(report::artifacts::REPORT),
            lfo::render::Backend::Auto,
            false,
        )?;
    }
    staged.commit().map_err(bad)?;
    let report_path = a.out.join(report::artifacts::REPORT);
    if a.json {
        print_json(&out.verdict)?;
    } else {
        for d in &out.descriptions {
            println!("  segment {:>2}: {}", d.segment, d.text);
        }
        for s in &out.matched.sections {
            println!("  \"{}\" <- segments {:?}", s.text, s.segments);
        }
        print_verdict(&out.verdict);
        if !a.no_report {
            println!("report: {}", report_path.display());
        }
        eprintln!("wrote {}", a.out.display());
    }
    Ok(if out.verdict.pass { 0 } else { EXIT_FAILED })
}
