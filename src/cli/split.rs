//! `lfo split`.

use super::{bad, print_json, CliResult};
use clap::{Args, ValueEnum};
use lfo::demo::{ns_to_s, Format};
use lfo::split::{
    split_uniform, split_velocity, HandChoice, Segments, UniformParams, VelocityParams,
};
use std::path::PathBuf;

/// How to split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// At local minima of the smoothed hand speed (the paper's method).
    Velocity,
    /// Every `--period` seconds (the paper's baseline).
    Uniform,
}

/// Options shared by the commands that split (split, eval split, ...).
#[derive(Args, Clone, Debug)]
pub struct SplitOptions {
    /// Which hand drives the split: right, left, or both (union of both hands' split points).
    #[arg(long, value_enum, default_value_t = HandChoice::Right)]
    pub hand: HandChoice,
    /// Moving-average window in seconds.
    #[arg(long, default_value_t = VelocityParams::default().window_s)]
    pub window: f64,
    /// Minimum time between split points in seconds.
    #[arg(long, default_value_t = VelocityParams::default().min_separation_s)]
    pub min_separation: f64,
    /// Minimum dip depth of a speed minimum, as a fraction of the demonstration's speed scale
    /// (the 95th percentile of the smoothed speed of its fastest hand split).
    #[arg(long, default_value_t = VelocityParams::default().min_dip_rel)]
    pub min_dip_rel: f64,
    /// Minimum dip depth in the track's units per second (m/s for tracks in metres), on top
    /// of the relative one (0: none).
    #[arg(long, default_value_t = VelocityParams::default().min_dip_mps)]
    pub min_dip: f64,
    /// Samples with lower tracking confidence count as missing.
    #[arg(long, default_value_t = VelocityParams::default().min_confidence)]
    pub min_confidence: f32,
    /// Longest tracking gap in seconds that is bridged by interpolation; longer gaps are
    /// reported and split the demonstration.
    #[arg(long, default_value_t = VelocityParams::default().max_bridge_s)]
    pub max_bridge: f64,
    /// Keep each split at the minimum of the smoothed speed instead of moving it to the stop
    /// instant fitted from the positions.
    #[arg(long)]
    pub no_localize: bool,
}

impl SplitOptions {
    /// Velocity parameters from these options.
    pub fn velocity(&self) -> VelocityParams {
        VelocityParams {
            hand: self.hand,
            window_s: self.window,
            min_separation_s: self.min_separation,
            min_dip_rel: self.min_dip_rel,
            min_dip_mps: self.min_dip,
            min_confidence: self.min_confidence,
            max_bridge_s: self.max_bridge,
            localize: !self.no_localize,
        }
    }
}

/// Arguments of `lfo split`.
#[derive(Args)]
pub struct SplitArgs {
    /// The demonstration (MCAP, Azure Kinect JSON or Kinect v2 CSV; the format is detected).
    pub demo: PathBuf,
    /// Force the input format instead of detecting it.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Splitting method.
    #[arg(long, value_enum, default_value_t = Method::Velocity)]
    pub method: Method,
    /// Period in seconds for uniform splitting.
    #[arg(long, default_value_t = UniformParams::default().period_s)]
    pub period: f64,
    #[command(flatten)]
    pub options: SplitOptions,
    /// Also write the segments as JSON to this file.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Loads a demonstration, printing notes on skipped channels to stderr.
pub fn load_demo(
    path: &std::path::Path,
    format: Option<Format>,
) -> Result<lfo::demo::Demonstration, super::CliError> {
    let (demo, notes) = lfo::demo::load_with_notes(path, format).map_err(bad)?;
    for n in notes {
        eprintln!("lfo: note: {}: {n}", path.display());
    }
    Ok(demo)
}

/// Runs `lfo split`.
pub fn run(a: SplitArgs) -> CliResult {
    let demo = load_demo(&a.demo, a.format)?;
    let segs = match a.method {
        Method::Velocity => split_velocity(&demo, &a.options.velocity()),
        Method::Uniform => split_uniform(
            &demo,
            &UniformParams {
                hand: a.options.hand,
                period_s: a.period,
            },
        ),
    }
    .map_err(|e| bad(format!("{}: {e}", a.demo.display())))?;
    for g in &segs.gaps {
        eprintln!(
            "lfo: warning: {}: the {} hand is not tracked from {:.3} s to {:.3} s ({:.2} s); split at both ends",
            a.demo.display(),
            g.hand,
            ns_to_s(g.start_ns),
            ns_to_s(g.end_ns),
            ns_to_s(g.end_ns - g.start_ns)
        );
    }
    if let Some(out) = &a.output {
        let text = serde_json::to_vec_pretty(&segs).map_err(bad)?;
        lfo::io::write_bytes_atomic(out, &text).map_err(bad)?;
    }
    if a.json {
        return print_json(&segs);
    }
    print_table(&a.demo, &demo, &segs);
    Ok(0)
}

fn print_table(path: &std::path::Path, demo: &lfo::demo::Demonstration, segs: &Segments) {
    let method = match &segs.method {
        lfo::split::SplitMethod::Velocity(p) => {
            let scale = segs
                .speed_scale
                .map(|s| format!(": {:.3} of speed scale {:.3}", s.min_dip, s.p95))
                .unwrap_or_default();
            format!(
                "velocity (window {} s, min separation {} s, min dip {:.3} of the speed scale{scale}, at least {})",
                p.window_s, p.min_separation_s, p.min_dip_rel, p.min_dip_mps
            )
        }
        lfo::split::SplitMethod::Uniform(p) => format!("uniform every {} s", p.period_s),
    };
    println!(
        "{}: {:.2} s, {} frames on the {} hand; {method}",
        path.display(),
        demo.duration_s(),
        demo.hand(segs.timeline).len(),
        segs.timeline
    );
    println!(
        "{} split points, {} segments, {} bridged frames, {} long gaps",
        segs.split_points.len(),
        segs.segments.len(),
        segs.bridged_frames,
        segs.gaps.len()
    );
    println!(
        "{:>5} {:>9} {:>9} {:>8} {:>7} {:>7} {:>12}",
        "seg", "start s", "end s", "dur s", "frame0", "frame1", "speed m/s"
    );
    for s in &segs.segments {
        let speed = segs
            .split_points
            .iter()
            .find(|p| p.frame == s.end_frame)
            .and_then(|p| p.speed)
            .map(|v| format!("{v:.3}"))
            .unwrap_or_else(|| "-".to_owned());
        println!(
            "{:>5} {:>9.3} {:>9.3} {:>8.3} {:>7} {:>7} {:>12}",
            s.index,
            ns_to_s(s.start_ns),
            ns_to_s(s.end_ns),
            s.duration_s(),
            s.start_frame,
            s.end_frame,
            speed
        );
    }
}
