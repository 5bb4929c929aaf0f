//! `lfo track`.

use super::{bad, CliError, CliResult, EXIT_NO_TASK};
use clap::Args;
use lfo::demo::Intrinsics;
use lfo::track::observe::ObserveOptions;
use lfo::track::{TrackOptions, DEFAULT_MODELS};
use std::path::{Path, PathBuf};

/// Arguments of `lfo track`.
#[derive(Args)]
pub struct TrackArgs {
    /// The video (AVI, MP4, ... anything FFmpeg reads).
    #[arg(value_name = "VIDEO")]
    pub video_path: PathBuf,
    /// The demonstration to write (MCAP): the landmarks, the hand paths and the camera.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write the landmarks per frame as JSON: {"t", "hands": [{"handedness", "score",
    /// "presence", "landmarks": [[x_px, y_px] x 21]}]}.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Also write every frame into the demonstration (JPEG, on /lfo/camera/image).
    #[arg(long)]
    pub frames: bool,
    /// Also write every frame with what was tracked drawn over it (the hands' landmarks, each
    /// part's fitted outline and the corners followed on it) into this folder, as JPEG.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// With --calibration: also follow this scene's articulated parts (a door, a drawer)
    /// through the video, into the demonstration's object tracks.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// How hands are tracked.
    #[command(flatten)]
    pub tracking: TrackingArgs,
    /// The camera and what was said.
    #[command(flatten)]
    pub video: VideoArgs,
}

/// What a video does not hold: the camera and what the demonstrator said.
#[derive(Args, Clone, Debug)]
pub struct VideoArgs {
    /// The camera's intrinsics in pixels, "FX,FY,CX,CY" (default: from --fov-deg).
    #[arg(long)]
    pub intrinsics: Option<String>,
    /// The camera's horizontal field of view (degrees), for the intrinsics when
    /// --intrinsics is not given (square pixels, principal point at the centre).
    #[arg(long, default_value_t = 60.0)]
    pub fov_deg: f64,
    /// The video is mirrored (a selfie view).
    #[arg(long)]
    pub mirrored: bool,
    /// What the demonstrator said: instructions separated by ';' (or newlines).
    #[arg(long)]
    pub instructions: Option<String>,
    /// Where the camera stood in the world: a TOML calibration (`translation`, and
    /// `rotation_rpy_deg` or `quaternion_xyzw`), written into the demonstration's metadata.
    #[arg(long)]
    pub calibration: Option<PathBuf>,
}

/// File extensions read as videos.
const VIDEO_EXTENSIONS: [&str; 7] = ["avi", "mp4", "m4v", "mov", "mkv", "webm", "mpg"];

/// Whether `path` names a video (by its extension).
pub fn is_video(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| VIDEO_EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// What the video options say, checked once before a video is tracked.
pub struct VideoSetup {
    camera: CameraSpec,
    calibration: Option<lfo::geom::Iso3>,
    mirrored: bool,
    instructions: Vec<String>,
}

impl VideoArgs {
    /// The camera, calibration and instructions these options give, checked.
    pub fn setup(&self) -> Result<VideoSetup, CliError> {
        let calibration = match &self.calibration {
            Some(path) => Some(lfo::demo::calibration::Calibration::load(path).map_err(bad)?),
            None => None,
        };
        Ok(VideoSetup {
            camera: CameraSpec::parse(self)?,
            calibration,
            mirrored: self.mirrored,
            instructions: self
                .instructions
                .as_deref()
                .map(lfo::demo::parse_instructions)
                .unwrap_or_default(),
        })
    }
}

/// The demonstration of a tracked video with what `v` adds (the camera, the instructions);
/// exit 3 when no hand path could be made.
pub fn video_demonstration(
    video: &Path,
    tracks: &lfo::track::VideoTracks,
    v: &VideoSetup,
) -> Result<lfo::demo::Demonstration, CliError> {
    let observe = ObserveOptions {
        intrinsics: v.camera.resolve(tracks.width, tracks.height),
        mirrored: v.mirrored,
        instructions: v.instructions.clone(),
    };
    let mut demo = lfo::track::observe::demonstration(tracks, &observe);
    if let Some(pose) = &v.calibration {
        demo.metadata.set_calibration(pose);
    }
    if demo.left.len() < 2 && demo.right.len() < 2 {
        return Err(CliError {
            message: format!(
                "{}: no hand path: a hand was found in {} of {} frames, too few for a demonstration",
                video.display(),
                tracks.frames.iter().filter(|f| !f.hands.is_empty()).count(),
                tracks.frames.len()
            ),
            code: EXIT_NO_TASK,
        });
    }
    demo.check()
        .map_err(|p| bad(format!("{}: {p}", video.display())))?;
    Ok(demo)
}

/// Tracks `video` and makes its demonstration, with `options` for the tracker; where a
/// scene and a calibration are given, the scene's articulated parts are followed too and
/// become the demonstration's object tracks.
pub fn track_demonstration(
    video: &Path,
    options: &TrackOptions,
    v: &VideoArgs,
    scene: Option<&lfo::scene::Scene>,
) -> Result<lfo::demo::Demonstration, CliError> {
    let setup = v.setup()?;
    let (tracks, parts) = track_parts(video, options, &setup, scene, |_, _| {})?;
    let mut demo = video_demonstration(video, &tracks, &setup)?;
    demo.frames = lfo::chain::video::drawn_frames(
        video,
        &tracks,
        &parts,
        lfo::report::artifacts::KEPT_IMAGES,
    )
    .map_err(|e| bad(format!("{}: {e}", video.display())))?;
    demo.objects = part_tracks(parts);
    Ok(demo)
}

/// The object tracks of the parts whose fitted joint describes them.
fn part_tracks(parts: Vec<lfo::chain::video::PartFit>) -> Vec<lfo::demo::ObjectTrack> {
    parts.into_iter().filter_map(|f| f.track).collect()
}

/// Tracks the hands of `video`, and the scene's articulated parts where a scene and a
/// calibration are given; `each` sees every frame.
fn track_parts(
    video: &Path,
    options: &TrackOptions,
    setup: &VideoSetup,
    scene: Option<&lfo::scene::Scene>,
    mut each: impl FnMut(&lfo::track::TrackedFrame, &lfo::track::roi::Image),
) -> Result<(lfo::track::VideoTracks, Vec<lfo::chain::video::PartFit>), CliError> {
    let mut watch = match (scene, &setup.calibration) {
        (Some(scene), Some(camera)) => {
            let (w, h) = lfo::track::video_size(video).map_err(bad)?;
            let k = setup.camera.resolve(w, h);
            Some(
                lfo::chain::video::PartWatch::new(scene, camera, k)
                    .map_err(|e| bad(format!("{}: {e}", scene.path.display())))?,
            )
        }
        _ => None,
    };
    let tracks = lfo::track::track_video(video, options, |f, image| {
        if let Some(w) = &mut watch {
            w.step(f, image);
        }
        each(f, image);
    })
    .map_err(bad)?;
    let fits = watch.map(|w| w.fits()).unwrap_or_default();
    let to_world = setup.calibration.unwrap_or(lfo::geom::Iso3::IDENTITY);
    for part in &fits {
        eprintln!("{}: {}", video.display(), part_line(part, &to_world));
        if let Some(why) = part.problem() {
            eprintln!(
                "{}: the {} is not tracked: {why}",
                video.display(),
                part.name
            );
        }
    }
    Ok((tracks, fits))
}

/// One line on what the video showed of a part: its joint in the world, and the other
/// hypotheses' errors.
fn part_line(part: &lfo::chain::video::PartFit, to_world: &lfo::geom::Iso3) -> String {
    let Some((kind, axis, point, lo, hi)) = part.joint_in_camera() else {
        return format!("the {} was not followed", part.name);
    };
    let axis = to_world.rotation * axis;
    let f = |v: rapier3d::glamx::DVec3| format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z);
    let best = &part.fits[0];
    let (range, unit) = match point {
        Some(_) => (
            format!("{:.1} to {:.1}", lo.to_degrees(), hi.to_degrees()),
            "deg",
        ),
        None => (format!("{lo:.3} to {hi:.3}"), "m"),
    };
    let through = point.map_or(String::new(), |p| format!(" through {}", f(*to_world * p)));
    let others: Vec<String> = part.fits[1..]
        .iter()
        .map(|o| format!("{} {:.2} px", o.joint.kind(), o.rms_px))
        .collect();
    let (seen, still) = match part.method {
        lfo::chain::video::FollowedBy::Edges => {
            let (moved, share) = lfo::chain::video::edge_explained(&part.edges);
            (
                "edge point sightings",
                format!(
                    "; {:.2} px² a point against {:.2} standing still; it explains {:.0} % of the {moved} frames where it moves the part",
                    part.edges.hypotheses.first().map_or(f64::NAN, |h| h.cost()),
                    part.edges.still_cost(),
                    100.0 * share
                ),
            )
        }
        lfo::chain::video::FollowedBy::Corners => ("corner sightings", String::new()),
    };
    format!(
        "the {} is {kind} along {}{through}, {range} {unit}, in {} of {} frames, by its {} ({:.2} px over {} of {} {seen}; other fits: {}{still})",
        part.name,
        f(axis),
        best.values.iter().flatten().count(),
        part.frames,
        part.method.name(),
        best.rms_px,
        best.inliers,
        best.sightings,
        others.join(", ")
    )
}

/// The tracker's options.
#[derive(Args, Clone, Debug)]
pub struct TrackingArgs {
    /// The hand models' folder (tools/hands/make-models.sh makes it).
    #[arg(long, default_value = DEFAULT_MODELS)]
    pub models: PathBuf,
    /// At most this many hands.
    #[arg(long, default_value_t = 2)]
    pub max_hands: usize,
    /// While a hand is tracked, look for further hands at most this often (s); 0 looks on
    /// every frame, as MediaPipe does.
    #[arg(long, default_value_t = 0.25)]
    pub redetect_s: f64,
    /// Threads each model runs on.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// The runtime: onnxruntime (its library from --ort-library, $ORT_DYLIB_PATH or the
    /// onnxruntime Python package; about 6x faster than tract on these models) or tract (pure
    /// Rust, built in).
    #[arg(long, value_enum, default_value_t = super::chain::BackendKind::Onnxruntime)]
    pub backend: super::chain::BackendKind,
    /// ONNX Runtime's library (libonnxruntime.so).
    #[arg(long)]
    pub ort_library: Option<PathBuf>,
}

impl TrackingArgs {
    /// The tracking options these arguments give, checked.
    pub fn options(&self) -> Result<TrackOptions, CliError> {
        if !(self.redetect_s >= 0.0 && self.redetect_s.is_finite()) {
            return Err(bad(
                "--redetect-s must be a finite number of seconds, 0 or more",
            ));
        }
        if self.max_hands == 0 || self.threads == 0 {
            return Err(bad("--max-hands and --threads must be at least 1"));
        }
        let backend = super::chain::BackendArgs {
            backend: self.backend,
            ort_library: self.ort_library.clone(),
        }
        .backend();
        Ok(TrackOptions {
            models: self.models.clone(),
            backend,
            max_hands: self.max_hands,
            redetect_s: self.redetect_s,
            threads: self.threads,
            ..TrackOptions::default()
        })
    }
}

/// The camera as the command line gives it, before the video's size is known.
enum CameraSpec {
    /// FX, FY, CX, CY in pixels.
    Given([f64; 4]),
    /// A horizontal field of view in degrees.
    Fov(f64),
}

impl CameraSpec {
    /// What `--intrinsics` or `--fov-deg` say, checked.
    fn parse(a: &VideoArgs) -> Result<CameraSpec, CliError> {
        match &a.intrinsics {
            Some(text) => {
                let wrong = || {
                    bad(format!(
                        "--intrinsics {text:?}: give four numbers FX,FY,CX,CY"
                    ))
                };
                let v: Vec<f64> = text
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| wrong())?;
                let [fx, fy, cx, cy] = v[..] else {
                    return Err(wrong());
                };
                let spec = CameraSpec::Given([fx, fy, cx, cy]);
                match spec.resolve(1, 1).problem() {
                    Some(p) => Err(bad(format!("--intrinsics: {p}"))),
                    None => Ok(spec),
                }
            }
            None if a.fov_deg > 1.0 && a.fov_deg < 179.0 => Ok(CameraSpec::Fov(a.fov_deg)),
            None => Err(bad(format!(
                "--fov-deg {}: a camera's field of view lies between 1 and 179 degrees",
                a.fov_deg
            ))),
        }
    }

    /// The intrinsics for a `width` x `height` video.
    fn resolve(&self, width: usize, height: usize) -> Intrinsics {
        match *self {
            CameraSpec::Given([fx, fy, cx, cy]) => Intrinsics {
                width: width as u32,
                height: height as u32,
                fx,
                fy,
                cx,
                cy,
            },
            CameraSpec::Fov(deg) => Intrinsics::from_fov(width as u32, height as u32, deg),
        }
    }
}

/// Runs `lfo track`.
pub fn run(a: TrackArgs) -> CliResult {
    if a.out.is_none() && a.json.is_none() && a.overlay.is_none() {
        return Err(bad(
            "lfo track: give --out DEMO.mcap, --json TRACKS.json or --overlay DIR",
        ));
    }
    let options = a.tracking.options()?;
    let setup = a.video.setup()?;
    let mut frames = Vec::new();
    let mut encoding: Result<(), String> = Ok(());
    let scene = match &a.scene {
        Some(path) => Some(lfo::scene::Scene::load(path).map_err(bad)?),
        None => None,
    };
    if scene.is_some() && setup.calibration.is_none() {
        return Err(bad(
            "lfo track: --scene needs --calibration, to know where the scene stands in the video",
        ));
    }
    let (tracks, parts) = track_parts(
        &a.video_path,
        &options,
        &setup,
        scene.as_ref(),
        |f, image| {
            if a.frames && a.out.is_some() && encoding.is_ok() {
                match lfo::track::roi::encode_jpeg(image, 85) {
                    Ok(data) => frames.push(lfo::demo::RgbFrame {
                        t_ns: lfo::demo::s_to_ns(f.t),
                        format: "jpeg".into(),
                        data,
                    }),
                    Err(e) => encoding = Err(e),
                }
            }
        },
    )?;
    encoding.map_err(|e| bad(format!("{}: {e}", a.video_path.display())))?;
    if let Some(path) = &a.json {
        lfo::io::write_bytes_atomic(path, &lfo::io::json_pretty(&tracks.json())).map_err(bad)?;
    }
    if let Some(dir) = &a.overlay {
        let n = lfo::chain::video::write_overlays(&a.video_path, &tracks, &parts, dir)
            .map_err(|e| bad(format!("{}: {e}", a.video_path.display())))?;
        println!("{}: {n} frames drawn over", dir.display());
    }
    if let Some(out) = &a.out {
        let mut demo = video_demonstration(&a.video_path, &tracks, &setup)?;
        demo.frames = frames;
        demo.objects = part_tracks(parts);
        lfo::demo::mcap::write(&demo, out, &Default::default()).map_err(bad)?;
    }
    let n = tracks.frames.len();
    let with_hand = tracks.frames.iter().filter(|f| !f.hands.is_empty()).count();
    let detections = tracks.frames.iter().filter(|f| f.work.detected).count();
    println!(
        "{}: {n} frames {}x{} at {:.1} Hz, a hand in {with_hand} ({:.1} %), palm detection on {detections}; {:.1} frames/s with decoding",
        a.video_path.display(),
        tracks.width,
        tracks.height,
        tracks.frame_rate,
        100.0 * with_hand as f64 / n as f64,
        tracks.fps(),
    );
    Ok(0)
}
