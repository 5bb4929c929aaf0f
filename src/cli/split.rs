//! `lfo split`.

use super::{bad, print_json, CliResult};
use clap::Args;
use lfo::split::{split_velocity, HandChoice, VelocityParams};
use std::path::PathBuf;

/// Arguments of `lfo split`.
#[derive(Args)]
pub struct SplitArgs {
    /// The demonstration (MCAP, Azure Kinect JSON or Kinect v2 CSV).
    pub demo: PathBuf,
    /// Which hand drives the split.
    #[arg(long, value_enum, default_value_t = HandChoice::Right)]
    pub hand: HandChoice,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `lfo split`.
pub fn run(a: SplitArgs) -> CliResult {
    let demo = lfo::demo::load(&a.demo).map_err(bad)?;
    let params = VelocityParams {
        hand: a.hand,
        ..Default::default()
    };
    let segs =
        split_velocity(&demo, &params).map_err(|e| bad(format!("{}: {e}", a.demo.display())))?;
    if a.json {
        return print_json(&segs);
    }
    println!("{} segments", segs.segments.len());
    Ok(0)
}
