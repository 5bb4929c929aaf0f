//! `lfo eval depth`: the hand's depth from one camera against truth, on a synthetic hand
//! drawn at known places ([`lfo::eval::depth`] does the work).

use crate::cli::track::TrackingArgs;
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::demo::Intrinsics;
use lfo::eval::depth::{
    evaluate, evaluate_path, DepthFigures, DepthParams, DepthReport, PathParams, PathReport,
    SplitAgreement,
};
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
    /// Move the hand through reaches between drawn places instead, track the frames as a
    /// video, and split the tracked path as the chain would.
    #[arg(long)]
    pub path: bool,
    /// With --path: the reaches.
    #[arg(long, default_value_t = 12)]
    pub reaches: usize,
    /// Print JSON (every view, and the figures).
    #[arg(long)]
    pub json: bool,
}

/// Runs `lfo eval depth`.
pub fn run(a: EvalDepthArgs) -> CliResult {
    let (w, h) = lfo::render::parse_size(&a.size)
        .ok()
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
    if a.path {
        let path = PathParams {
            reaches: a.reaches,
            ..PathParams::default()
        };
        let report = evaluate_path(&mut tracker, &params, &path).map_err(bad)?;
        if a.json {
            return print_json(&report);
        }
        print_path(&report);
        return Ok(0);
    }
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

fn print_path(r: &PathReport) {
    let p = &r.params;
    let f = &r.figures;
    println!(
        "a synthetic hand ({:.2}x an ordinary hand) through {} reaches at {:.2} to {:.2} m, {} frames at {} Hz tracked as a video, seed {}",
        p.hand_scale, r.path.reaches, p.near, p.far, f.views, r.path.rate_hz, p.seed
    );
    let cm = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.1} cm", 100.0 * x));
    println!(
        "found in {:.1} % of the frames; median error {} (p90 {}), {} across the ray; depth {:.1} % off, ratio {}",
        100.0 * f.found as f64 / f.views.max(1) as f64,
        cm(f.median_error_m),
        cm(f.p90_error_m),
        cm(f.median_lateral_m),
        100.0 * f.median_depth_error.unwrap_or(f64::NAN),
        f.median_depth_ratio.map_or("-".into(), |x| format!("{x:.3}")),
    );
    let row = |name: &str, s: &SplitAgreement| {
        let pct = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.1} %", 100.0 * x));
        println!(
            "velocity splitting on the {name} path: {} splits, {} of {} change points within {} s (recall {}, false positives {})",
            s.splits,
            s.found,
            r.change_points,
            r.path.margin_s,
            pct(s.recall),
            pct(s.false_positive_rate)
        );
    };
    row("tracked", &r.split_tracked);
    row("drawn", &r.split_drawn);
}
