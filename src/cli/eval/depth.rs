//! `lfo eval depth`: the hand's depth from one camera against truth, on a synthetic hand
//! drawn at known places ([`lfo::eval::depth`] does the work).

use crate::cli::track::TrackingArgs;
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::demo::Intrinsics;
use lfo::eval::depth::{evaluate, DepthFigures, DepthParams, DepthReport};
use lfo::track::HandTracker;

/// Arguments of `lfo eval depth`.
#[derive(Args)]
pub struct EvalDepthArgs {
    /// Views of the hand to draw.
    #[arg(long, default_value_t = 60)]
    pub views: usize,
    /// The seed of the hand's poses.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Nearest distance of the hand from the camera (m).
    #[arg(long, default_value_t = 0.35)]
    pub near: f64,
    /// Farthest distance (m).
    #[arg(long, default_value_t = 1.0)]
    pub far: f64,
    /// The drawn hand's size against an ordinary adult hand (19 cm from the wrist to the
    /// middle fingertip).
    #[arg(long, default_value_t = 1.0)]
    pub hand_scale: f64,
    /// The image's size, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x480")]
    pub size: String,
    /// The camera's horizontal field of view (degrees).
    #[arg(long, default_value_t = 60.0)]
    pub fov_deg: f64,
    /// The tracker.
    #[command(flatten)]
    pub tracking: TrackingArgs,
    /// Print JSON (every view, and the figures).
    #[arg(long)]
    pub json: bool,
}

/// Runs `lfo eval depth`.
pub fn run(a: EvalDepthArgs) -> CliResult {
    let (w, h) = a
        .size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse::<u32>().ok()?, h.parse::<u32>().ok()?)))
        .filter(|&(w, h)| (32..=8192).contains(&w) && (32..=8192).contains(&h))
        .ok_or_else(|| {
            bad(format!(
                "--size {:?}: give WIDTHxHEIGHT in pixels, 32 to 8192 each",
                a.size
            ))
        })?;
    if !(a.fov_deg > 1.0 && a.fov_deg < 179.0) {
        return Err(bad(format!(
            "--fov-deg {}: give an angle between 1 and 179 degrees",
            a.fov_deg
        )));
    }
    let params = DepthParams {
        views: a.views,
        seed: a.seed,
        near: a.near,
        far: a.far,
        hand_scale: a.hand_scale,
        camera: Intrinsics::from_fov(w, h, a.fov_deg),
    };
    if let Some(p) = params.problem() {
        return Err(bad(p));
    }
    let mut tracker = HandTracker::new(a.tracking.options()?).map_err(bad)?;
    let report = evaluate(&mut tracker, &params).map_err(bad)?;
    if a.json {
        return print_json(&report);
    }
    print_table(&report);
    Ok(0)
}

fn print_table(r: &DepthReport) {
    let p = &r.params;
    println!(
        "depth from one camera: {} views of a synthetic hand ({:.2}x an ordinary hand) at {:.2} to {:.2} m, {}x{} px, fx {:.0} px, seed {}",
        p.views, p.hand_scale, p.near, p.far, p.camera.width, p.camera.height, p.camera.fx, p.seed
    );
    println!(
        "{:<13} {:>6} {:>7} {:>10} {:>10} {:>12} {:>11} {:>10} {:>11}",
        "distance",
        "views",
        "found",
        "error",
        "p90",
        "depth error",
        "depth ratio",
        "lateral",
        "landmarks"
    );
    for f in r.by_distance.iter().chain(std::iter::once(&r.overall)) {
        print_row(f);
    }
}

fn print_row(f: &DepthFigures) {
    let cm = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.1} cm", 100.0 * x));
    let pct = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.1} %", 100.0 * x));
    let num = |x: Option<f64>, d: usize| x.map_or("-".into(), |x| format!("{x:.d$}"));
    println!(
        "{:<13} {:>6} {:>7} {:>10} {:>10} {:>12} {:>11} {:>10} {:>8} px",
        format!("{:.2}-{:.2} m", f.from_m, f.to_m),
        f.views,
        pct(Some(f.found as f64 / f.views.max(1) as f64)),
        cm(f.median_error_m),
        cm(f.p90_error_m),
        pct(f.median_depth_error),
        num(f.median_depth_ratio, 3),
        cm(f.median_lateral_m),
        num(f.median_landmark_px, 2),
    );
}
