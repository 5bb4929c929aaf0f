//! `lfo report`: the HTML report of an artifact folder written by `lfo run`.

use super::{bad, CliResult};
use clap::Args;
use lfo::render::{Backend, View};
use lfo::report::{self, Artifacts, KeyframeOptions, Keyframes};
use std::path::{Path, PathBuf};

/// Arguments of `lfo report`.
#[derive(Args)]
pub struct ReportArgs {
    /// The artifact folder (`lfo run --out DIR`).
    pub dir: PathBuf,
    /// The HTML file to write (default: DIR/report.html).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// The scene, when not where run.json says (needed for the keyframes and the hand path).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Leave the keyframes out (no rendering).
    #[arg(long)]
    pub no_keyframes: bool,
    /// Graphics backend for the keyframes: auto, vulkan, gl.
    #[arg(long, default_value = "auto")]
    pub backend: String,
}

/// Renders the keyframes of a run in its scene, or says why there are none.
pub fn keyframes_for(
    a: &Artifacts,
    scene: Result<&lfo::scene::Scene, &str>,
    backend: Backend,
    skip: bool,
) -> Keyframes {
    if skip {
        return Keyframes::Unavailable("left out (--no-keyframes)".into());
    }
    report::keyframes::keyframes(
        scene,
        &a.sim,
        &a.poses,
        &KeyframeOptions {
            backend,
            view: View::Front,
            ..Default::default()
        },
    )
}

/// Writes the report of `a` to `out`, printing a warning for what it had to leave out.
pub fn write_report(
    a: &Artifacts,
    scene_ref: Result<&lfo::scene::Scene, &str>,
    out: &Path,
    backend: Backend,
    skip_keyframes: bool,
) -> Result<Keyframes, super::CliError> {
    if let Err(e) = &scene_ref {
        eprintln!("lfo: warning: scene: {e}; the report has no keyframes");
    }
    let k = keyframes_for(a, scene_ref, backend, skip_keyframes);
    if let (Keyframes::Unavailable(why), Ok(_)) = (&k, &scene_ref) {
        if !skip_keyframes {
            eprintln!("lfo: warning: {why}");
        }
    }
    let html = report::build_html(a, scene_ref.ok(), &k);
    report::write(out, &html).map_err(bad)?;
    Ok(k)
}

/// Runs `lfo report`.
pub fn run(a: ReportArgs) -> CliResult {
    let backend: Backend = a.backend.parse().map_err(bad)?;
    let artifacts = Artifacts::load(&a.dir).map_err(bad)?;
    if let Some(s) = &a.scene {
        if !s.exists() {
            return Err(bad(format!("{}: no such scene", s.display())));
        }
    }
    let scene = report::scene_of(&artifacts, a.scene.as_deref());
    if let (Some(p), Err(e)) = (&a.scene, &scene) {
        return Err(bad(format!("{}: {e}", p.display())));
    }
    let out = a
        .output
        .clone()
        .unwrap_or_else(|| a.dir.join(report::artifacts::REPORT));
    let k = write_report(
        &artifacts,
        scene.as_ref().map_err(|e| e.as_str()),
        &out,
        backend,
        a.no_keyframes,
    )?;
    let frames = match &k {
        Keyframes::Rendered { frames, .. } => format!("{} keyframes", frames.len()),
        Keyframes::Unavailable(_) => "no keyframes".into(),
    };
    println!(
        "{}: report of {} ({frames})",
        out.display(),
        a.dir.display()
    );
    Ok(0)
}
