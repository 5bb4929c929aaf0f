//! `lfo bench split`.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::split::{split_velocity, HandChoice, VelocityParams};
use serde::Serialize;
use std::time::Instant;

/// Arguments of `lfo bench split`.
#[derive(Args)]
pub struct BenchSplitArgs {
    /// Length of the generated demonstration in minutes.
    #[arg(long, default_value_t = 60.0)]
    pub minutes: f64,
    /// Timed repetitions of the split.
    #[arg(long, default_value_t = 20)]
    pub repeat: usize,
    /// Keep the generated MCAP at this path instead of a temporary file.
    #[arg(long)]
    pub keep: Option<std::path::PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Figures {
    frames_per_hand: usize,
    split_right_ms_median: f64,
    split_right_ms_min: f64,
    split_right_without_localization_ms_median: f64,
    split_both_ms_median: f64,
    mcap_bytes: u64,
    mcap_write_ms: f64,
    mcap_read_ms: f64,
    mcap_read_peak_rss_mb: f64,
    mcap_read_rss_before_mb: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn time_split(
    demo: &lfo::demo::Demonstration,
    hand: HandChoice,
    localize: bool,
    n: usize,
) -> Result<Vec<f64>, crate::cli::CliError> {
    let p = VelocityParams {
        hand,
        localize,
        ..Default::default()
    };
    let mut out = Vec::with_capacity(n);
    for _ in 0..n.max(1) {
        let t = Instant::now();
        let segs = split_velocity(demo, &p).map_err(bad)?;
        out.push(t.elapsed().as_secs_f64() * 1e3);
        std::hint::black_box(segs);
    }
    Ok(out)
}

/// Runs `lfo bench split`.
pub fn run(a: BenchSplitArgs) -> CliResult {
    if !(a.minutes.is_finite() && a.minutes > 0.0 && a.minutes <= 600.0) {
        return Err(bad("--minutes must be in (0, 600]"));
    }
    let noise = lfo::synth::reaches::Noise::default();
    let demo = lfo::synth::reaches::random_demo(a.minutes * 60.0, 30.0, &noise, 1);
    let right = time_split(&demo, HandChoice::Right, true, a.repeat)?;
    let plain = time_split(&demo, HandChoice::Right, false, a.repeat)?;
    let both = time_split(&demo, HandChoice::Both, true, a.repeat)?;
    let dir = tempfile_dir().map_err(bad)?;
    let path = a
        .keep
        .clone()
        .unwrap_or_else(|| dir.join("bench-split.mcap"));
    let t = Instant::now();
    lfo::demo::mcap::write(&demo, &path, &Default::default()).map_err(bad)?;
    let write_ms = t.elapsed().as_secs_f64() * 1e3;
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    let exe = std::env::current_exe().map_err(bad)?;
    let out = std::process::Command::new(exe)
        .args(["bench", "read-mcap"])
        .arg(&path)
        .output()
        .map_err(bad)?;
    let _ = std::fs::remove_dir_all(&dir);
    if !out.status.success() {
        return Err(bad(format!(
            "the MCAP read child failed: {}",
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    let child: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(bad)?;
    let f = Figures {
        frames_per_hand: demo.right.len(),
        split_right_ms_median: median(right.clone()),
        split_right_ms_min: right.iter().copied().fold(f64::INFINITY, f64::min),
        split_right_without_localization_ms_median: median(plain),
        split_both_ms_median: median(both),
        mcap_bytes: bytes,
        mcap_write_ms: write_ms,
        mcap_read_ms: child["read_ms"].as_f64().unwrap_or(f64::NAN),
        mcap_read_peak_rss_mb: child["peak_rss_mb"].as_f64().unwrap_or(f64::NAN),
        mcap_read_rss_before_mb: child["rss_before_mb"].as_f64().unwrap_or(f64::NAN),
    };
    if a.json {
        return print_json(&f);
    }
    println!(
        "demonstration: {:.0} min, 30 Hz, two hands, {} frames per hand",
        a.minutes, f.frames_per_hand
    );
    println!(
        "split (right hand)   median {:.3} ms, min {:.3} ms over {} runs",
        f.split_right_ms_median, f.split_right_ms_min, a.repeat
    );
    println!(
        "split (right hand, minima of the smoothed speed only, --no-localize) median {:.3} ms",
        f.split_right_without_localization_ms_median
    );
    println!(
        "split (both hands)   median {:.3} ms",
        f.split_both_ms_median
    );
    println!(
        "MCAP write           {:.1} ms, {:.1} MB",
        f.mcap_write_ms,
        f.mcap_bytes as f64 / 1e6
    );
    println!(
        "MCAP read            {:.1} ms, peak RSS {:.1} MB (process before reading: {:.1} MB)",
        f.mcap_read_ms, f.mcap_read_peak_rss_mb, f.mcap_read_rss_before_mb
    );
    Ok(0)
}

fn tempfile_dir() -> std::io::Result<std::path::PathBuf> {
    let dir = std::env::temp_dir().join(format!("lfo-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    Ok(dir)
}

/// Reads `VmHWM` / `VmRSS` from /proc/self/status in MB (NaN where unavailable).
fn proc_mb(key: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with(key)).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<f64>().ok())
            })
        })
        .map(|kb| kb / 1024.0)
        .unwrap_or(f64::NAN)
}

/// The child side of `bench split`: reads one MCAP, prints time and memory as JSON.
pub fn read_mcap_child(file: &std::path::Path) -> CliResult {
    let before = proc_mb("VmRSS:");
    let t = Instant::now();
    let demo = lfo::demo::mcap::read(file).map_err(bad)?;
    let ms = t.elapsed().as_secs_f64() * 1e3;
    std::hint::black_box(&demo);
    print_json(&serde_json::json!({
        "read_ms": ms,
        "frames": demo.right.len() + demo.left.len(),
        "peak_rss_mb": proc_mb("VmHWM:"),
        "rss_before_mb": before,
    }))
}
