//! The artifact folder a run of the chain leaves (`lfo run --out DIR`), read back for the
//! report: every file named, each one checked, and a missing or damaged file reported by name.

use super::ReportError;
use crate::chain::ChainOutput;
use crate::demo::{Demonstration, Truth};
use crate::describe::Description;
use crate::matching::MatchedSections;
use crate::render::RunPoses;
use crate::scene::register::Registration;
use crate::sim::contacts::StateSpan;
use crate::sim::{SimRun, StepOutcome};
use crate::split::Segments;
use crate::task::extract::FittedArticulation;
use crate::task::TaskModel;
use crate::validate::Verdict;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The manifest: where the run came from.
pub const MANIFEST: &str = "run.json";
/// The demonstration as the chain read it (without its camera images, unless they are few).
pub const DEMO: &str = "demo.mcap";
/// The segments (`lfo split --json`).
pub const SEGMENTS: &str = "segments.json";
/// One description per segment.
pub const DESCRIPTIONS: &str = "descriptions.json";
/// The matched sections, with the WMD matrix the DP saw.
pub const MATCHED: &str = "matched.json";
/// The task model.
pub const TASK: &str = "task.json";
/// The articulation fits of the task's turning steps.
pub const FITS: &str = "fits.json";
/// The simulation run for Foxglove (body poses over time).
pub const RUN_MCAP: &str = "run.mcap";
/// The simulation's step outcomes and timed contact states.
pub const SIM: &str = "sim.json";
/// The verdict.
pub const VERDICT: &str = "verdict.json";
/// The report.
pub const REPORT: &str = "report.html";
/// The demonstration's truth, where it has one (an eval file: the chain never reads it).
pub const TRUTH: &str = "truth.json";
/// Where the scene's objects were placed from the recording's object tracks.
pub const REGISTRATION: &str = "registration.json";
/// The demonstration's contact events as its observation shows them.
pub const OBSERVED: &str = "observed.json";

/// Every file of an artifact folder, in the order `lfo run` writes them.
pub const FILES: [&str; 12] = [
    REGISTRATION,
    SEGMENTS,
    DESCRIPTIONS,
    MATCHED,
    TASK,
    FITS,
    RUN_MCAP,
    SIM,
    OBSERVED,
    VERDICT,
    DEMO,
    MANIFEST,
];

/// `run.json`: what a run of the chain was given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunManifest {
    /// The lfo version that wrote the folder.
    pub lfo_version: String,
    /// The demonstration file, as given.
    pub demo: String,
    /// The scene (folder or file) as given.
    pub scene: String,
    /// The scene as an absolute path, where it could be resolved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene_abs: Option<String>,
    /// The task's name.
    pub task: String,
    /// Camera images of the demonstration left out of the copy in `demo.mcap`.
    #[serde(default)]
    pub demo_images_dropped: usize,
    /// The files of the folder.
    pub files: Vec<String>,
}

impl RunManifest {
    /// The manifest of a run of `demo` in `scene`.
    pub fn new(demo: &Path, scene: &Path, task: &str, demo_images_dropped: usize) -> RunManifest {
        RunManifest {
            lfo_version: env!("CARGO_PKG_VERSION").to_string(),
            demo: demo.display().to_string(),
            scene: scene.display().to_string(),
            scene_abs: std::fs::canonicalize(scene)
                .ok()
                .map(|p| p.display().to_string()),
            task: task.to_string(),
            demo_images_dropped,
            files: FILES.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// Where to look for the scene: the absolute path if it still exists, else as given.
    pub fn scene_path(&self) -> PathBuf {
        match &self.scene_abs {
            Some(p) if Path::new(p).exists() => PathBuf::from(p),
            _ => PathBuf::from(&self.scene),
        }
    }
}

/// `sim.json`: a simulation run without its trajectories and geometry (the fields of
/// [`SimRun::summary`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimRecord {
    /// Task name.
    pub task: String,
    /// Scene name.
    pub scene: String,
    /// Time step (s).
    pub dt: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Whether every step succeeded.
    pub success: bool,
    /// The first failure, in words.
    pub failure: Option<String>,
    /// Outcome of each step that ran.
    pub outcomes: Vec<StepOutcome>,
    /// The debounced contact-state sequence with time spans.
    pub contact_states: Vec<StateSpan>,
    /// Final position of each articulation (rad or m), by name.
    #[serde(default)]
    pub final_articulations: Vec<(String, f64)>,
}

impl SimRecord {
    /// The record of a run.
    pub fn of(run: &SimRun) -> SimRecord {
        SimRecord {
            task: run.task.clone(),
            scene: run.scene.clone(),
            dt: run.dt,
            steps: run.steps,
            success: run.success,
            failure: run.failure.clone(),
            outcomes: run.outcomes.clone(),
            contact_states: run.contact_states.clone(),
            final_articulations: run.final_articulations.clone(),
        }
    }

    /// Simulated time (s).
    pub fn duration(&self) -> f64 {
        self.steps as f64 * self.dt
    }
}

/// Everything a report shows, as `lfo run` leaves it.
#[derive(Clone, Debug)]
pub struct Artifacts {
    /// The folder (or, for a run in memory, where it is written).
    pub dir: PathBuf,
    /// Where the run came from.
    pub manifest: RunManifest,
    /// The demonstration.
    pub demo: Demonstration,
    /// Its segments.
    pub segments: Segments,
    /// One description per segment.
    pub descriptions: Vec<Description>,
    /// The matched sections.
    pub matched: MatchedSections,
    /// The task model.
    pub task: TaskModel,
    /// The articulation fits.
    pub fits: Vec<FittedArticulation>,
    /// The simulation's outcomes and contact states.
    pub sim: SimRecord,
    /// The body poses of the simulation over time.
    pub poses: RunPoses,
    /// The verdict.
    pub verdict: Verdict,
}

fn write_json<T: Serialize>(dir: &Path, name: &str, v: &T) -> Result<(), ReportError> {
    let bytes = serde_json::to_vec_pretty(v).map_err(|e| ReportError::Corrupt {
        path: dir.join(name),
        message: format!("cannot encode: {e}"),
    })?;
    crate::io::write_bytes_atomic(&dir.join(name), &bytes)?;
    Ok(())
}

/// Most camera images of a demonstration its copy in the folder keeps.
pub const KEPT_IMAGES: usize = 12;

/// Writes every artifact of a run of the chain on `demo` (read from `demo_path`, in the
/// scene at `scene_path`) into `dir`, each file atomically; returns the manifest.
pub fn write_folder(
    dir: &Path,
    demo_path: &Path,
    scene_path: &Path,
    name: &str,
    demo: &Demonstration,
    registration: &Registration,
    out: &ChainOutput,
) -> Result<RunManifest, ReportError> {
    write_json(dir, REGISTRATION, registration)?;
    write_json(dir, SEGMENTS, &out.segments)?;
    write_json(dir, DESCRIPTIONS, &out.descriptions)?;
    write_json(dir, MATCHED, &out.matched)?;
    write_json(dir, TASK, &out.extracted.task)?;
    write_json(dir, FITS, &out.extracted.fits)?;
    let mcap = crate::sim::record::mcap_bytes(&out.run).map_err(|e| ReportError::Corrupt {
        path: dir.join(RUN_MCAP),
        message: format!("cannot encode: {e}"),
    })?;
    crate::io::write_bytes_atomic(&dir.join(RUN_MCAP), &mcap)?;
    write_json(dir, SIM, &SimRecord::of(&out.run))?;
    write_json(dir, OBSERVED, &out.observed)?;
    write_json(dir, VERDICT, &out.verdict)?;
    // The observation only: the chain's outputs do not depend on the truth, which goes to
    // its own file for the report.
    if let Some(t) = &demo.truth {
        write_json(dir, TRUTH, &TruthFile::of(t))?;
    } else {
        remove_stale(dir, TRUTH)?;
    }
    let mut copy = Demonstration::observed(demo.observation.clone());
    // A few images (a video's drawn keyframes) stay for the report; a camera stream does not.
    let images = if copy.frames.len() > KEPT_IMAGES {
        std::mem::take(&mut copy.frames).len()
    } else {
        0
    };
    crate::demo::mcap::write(&copy, &dir.join(DEMO), &Default::default()).map_err(|e| {
        ReportError::Corrupt {
            path: dir.join(DEMO),
            message: strip_path(&e.to_string(), &dir.join(DEMO)),
        }
    })?;
    let manifest = RunManifest::new(demo_path, scene_path, name, images);
    write_json(dir, MANIFEST, &manifest)?;
    Ok(manifest)
}

/// `truth.json`: the truth's sections, events and keys (its true tracks are left out).
#[derive(Serialize, Deserialize)]
struct TruthFile {
    #[serde(flatten)]
    events: Truth,
    keys: std::collections::BTreeMap<String, String>,
}

impl TruthFile {
    fn of(t: &Truth) -> TruthFile {
        TruthFile {
            events: t.clone(),
            keys: t.keys.clone(),
        }
    }

    fn into_truth(self) -> Truth {
        Truth {
            keys: self.keys,
            ..self.events
        }
    }
}

/// The truth as the report sees it: its sections, events and keys, not its true tracks.
pub fn report_truth(t: &Truth) -> Truth {
    TruthFile::of(t).into_truth()
}

fn remove_stale(dir: &Path, name: &str) -> Result<(), ReportError> {
    match std::fs::remove_file(dir.join(name)) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(ReportError::Corrupt {
            path: dir.join(name),
            message: format!("cannot remove a stale file: {e}"),
        }),
    }
}

fn read_bytes(dir: &Path, name: &str) -> Result<Vec<u8>, ReportError> {
    let path = dir.join(name);
    match std::fs::read(&path) {
        Ok(b) => Ok(b),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(ReportError::Missing { path }),
        Err(e) => Err(ReportError::Corrupt {
            path,
            message: format!("cannot read: {e}"),
        }),
    }
}

fn read_json<T: DeserializeOwned>(dir: &Path, name: &str) -> Result<T, ReportError> {
    let bytes = read_bytes(dir, name)?;
    serde_json::from_slice(&bytes).map_err(|e| ReportError::Corrupt {
        path: dir.join(name),
        message: if e.is_eof() {
            format!("truncated JSON ({e})")
        } else {
            format!("not the expected JSON: {e}")
        },
    })
}

impl Artifacts {
    /// Reads and checks an artifact folder.
    pub fn load(dir: &Path) -> Result<Artifacts, ReportError> {
        if !dir.is_dir() {
            return Err(ReportError::NoFolder {
                path: dir.to_path_buf(),
            });
        }
        let manifest: RunManifest = read_json(dir, MANIFEST)?;
        let demo_path = dir.join(DEMO);
        if !demo_path.exists() {
            return Err(ReportError::Missing { path: demo_path });
        }
        let mut demo = crate::demo::load(&demo_path).map_err(|e| ReportError::Corrupt {
            path: demo_path.clone(),
            message: strip_path(&e.to_string(), &demo_path),
        })?;
        if dir.join(TRUTH).exists() {
            let t: TruthFile = read_json(dir, TRUTH)?;
            demo.truth = Some(t.into_truth());
        }
        let run_path = dir.join(RUN_MCAP);
        let run_bytes = read_bytes(dir, RUN_MCAP)?;
        let poses =
            RunPoses::from_bytes(&run_path, &run_bytes).map_err(|e| ReportError::Corrupt {
                path: run_path.clone(),
                message: strip_path(&e.to_string(), &run_path),
            })?;
        let a = Artifacts {
            dir: dir.to_path_buf(),
            manifest,
            demo,
            segments: read_json(dir, SEGMENTS)?,
            descriptions: read_json(dir, DESCRIPTIONS)?,
            matched: read_json(dir, MATCHED)?,
            task: read_json(dir, TASK)?,
            fits: read_json(dir, FITS)?,
            sim: read_json(dir, SIM)?,
            poses,
            verdict: read_json(dir, VERDICT)?,
        };
        a.check()?;
        Ok(a)
    }

    /// Checks that the artifacts agree with each other (counts and indices), naming the file
    /// that does not.
    pub fn check(&self) -> Result<(), ReportError> {
        let bad = |name: &str, message: String| ReportError::Corrupt {
            path: self.dir.join(name),
            message,
        };
        let n = self.segments.segments.len();
        if n == 0 {
            return Err(bad(SEGMENTS, "no segments".into()));
        }
        if self.descriptions.len() != n {
            return Err(bad(
                DESCRIPTIONS,
                format!(
                    "{} descriptions for the {n} segments of {SEGMENTS}",
                    self.descriptions.len()
                ),
            ));
        }
        let m = &self.matched;
        if m.descriptions.len() != n {
            return Err(bad(
                MATCHED,
                format!(
                    "{} descriptions for the {n} segments of {SEGMENTS}",
                    m.descriptions.len()
                ),
            ));
        }
        if m.distances.len() != m.instructions.len() || m.distances.iter().any(|r| r.len() != n) {
            return Err(bad(
                MATCHED,
                format!(
                    "the distance matrix is not {} instructions by {n} descriptions",
                    m.instructions.len()
                ),
            ));
        }
        if m.distances.iter().flatten().any(|d| !d.is_finite()) {
            return Err(bad(
                MATCHED,
                "the distance matrix has a non-finite entry".into(),
            ));
        }
        for s in &m.sections {
            if s.instruction >= m.instructions.len() || s.segments.iter().any(|&i| i >= n) {
                return Err(bad(
                    MATCHED,
                    format!(
                        "section of instruction {} names an instruction or segment that does not exist",
                        s.instruction
                    ),
                ));
            }
        }
        if m.skipped.iter().any(|&i| i >= n) {
            return Err(bad(MATCHED, "a skipped segment does not exist".into()));
        }
        for f in &self.fits {
            if f.segment >= n {
                return Err(bad(
                    FITS,
                    format!(
                        "the fit of step {} names segment {}, of {n}",
                        f.step, f.segment
                    ),
                ));
            }
        }
        for (i, s) in self.segments.segments.iter().enumerate() {
            if s.end_ns < s.start_ns {
                return Err(bad(SEGMENTS, format!("segment {i} ends before it starts")));
            }
        }
        let nonfinite_time = self
            .sim
            .outcomes
            .iter()
            .any(|o| !(o.start.is_finite() && o.end.is_finite()))
            || self
                .sim
                .contact_states
                .iter()
                .any(|s| !(s.start.is_finite() && s.end.is_finite()));
        if nonfinite_time {
            return Err(bad(SIM, "a non-finite time".into()));
        }
        Ok(())
    }
}

/// An error message without the leading "PATH: " that the error will be prefixed with again.
fn strip_path(message: &str, path: &Path) -> String {
    let prefix = format!("{}: ", path.display());
    message.strip_prefix(&prefix).unwrap_or(message).to_string()
}
