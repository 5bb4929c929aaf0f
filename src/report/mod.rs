//! The run report: one self-contained HTML file (figures as inline SVG, keyframes as PNG data
//! URIs, no JavaScript, nothing fetched) that shows at a glance where a demonstration was
//! split, what each segment was taken to be, how the instructions matched, the task model
//! with its fitted hinges, what the robot did in simulation and whether it reproduced the
//! demonstration's contact states.
//!
//! [`artifacts`] reads the folder `lfo run` writes, [`plots`] draws the figures with
//! `plotters`, [`keyframes`] renders the simulation at each step, and [`html`] puts it
//! together.

pub mod artifacts;
pub mod html;
pub mod keyframes;
pub mod plots;

pub use artifacts::{Artifacts, RunManifest, SimRecord};
pub use html::build_html;
pub use keyframes::{KeyframeOptions, Keyframes};

use crate::chain::ChainOutput;
use crate::demo::Demonstration;
use crate::render::RunPoses;
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// A report that cannot be made, naming the file at fault.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// The artifact folder does not exist.
    #[error("{path}: no such artifact folder (lfo run --out DIR writes one)")]
    NoFolder {
        /// The folder.
        path: PathBuf,
    },
    /// An artifact is missing.
    #[error("{path}: missing from the artifact folder (written by lfo run; run it again)")]
    Missing {
        /// The file.
        path: PathBuf,
    },
    /// An artifact cannot be read or does not hold what it should.
    #[error("{path}: {message}")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A figure could not be drawn.
    #[error("cannot draw a figure: {0}")]
    Plot(String),
    /// The report could not be written.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
}

impl Artifacts {
    /// The artifacts of a run of the chain held in memory, as `lfo run` writes them to `dir`.
    pub fn from_chain(
        dir: &Path,
        manifest: RunManifest,
        demo: &Demonstration,
        out: &ChainOutput,
    ) -> Result<Artifacts, ReportError> {
        let run_path = dir.join(artifacts::RUN_MCAP);
        let poses = RunPoses::from_run(&out.run, &run_path).map_err(|e| ReportError::Corrupt {
            path: run_path,
            message: e.to_string(),
        })?;
        let mut demo = demo.clone();
        // As the folder's copy of the demonstration keeps them.
        if demo.frames.len() > artifacts::KEPT_IMAGES {
            demo.frames.clear();
        }
        demo.truth = demo.truth.as_ref().map(artifacts::report_truth);
        let a = Artifacts {
            dir: dir.to_path_buf(),
            manifest,
            demo,
            segments: out.segments.clone(),
            descriptions: out.descriptions.clone(),
            matched: out.matched.clone(),
            task: out.extracted.task.clone(),
            fits: out.extracted.fits.clone(),
            sim: SimRecord::of(&out.run),
            poses,
            verdict: out.verdict.clone(),
        };
        a.check()?;
        Ok(a)
    }
}

/// The scene of an artifact folder: `scene` when given, else the manifest's, with the
/// recording's layout applied; an error in words when it cannot be loaded.
pub fn scene_of(a: &Artifacts, scene: Option<&Path>) -> Result<Scene, String> {
    let path = scene
        .map(Path::to_path_buf)
        .unwrap_or_else(|| a.manifest.scene_path());
    crate::chain::scene_for(&a.demo, &path).map_err(|e| e.message)
}

/// Writes a report atomically.
pub fn write(path: &Path, html: &str) -> Result<(), ReportError> {
    crate::io::write_bytes_atomic(path, html.as_bytes())?;
    Ok(())
}
