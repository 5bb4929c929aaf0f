//! `lfo import`.

use super::{bad, CliResult};
use clap::Args;
use lfo::demo::kinect::HandJoint;
use lfo::demo::{parse_instructions, Format};
use std::path::PathBuf;

/// Arguments of `lfo import`.
#[derive(Args)]
pub struct ImportArgs {
    /// Azure Kinect body-tracking JSON or Kinect v2 joint CSV (or an MCAP to rewrite).
    pub file: PathBuf,
    /// Output MCAP file.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Force the input format instead of detecting it.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Which Azure Kinect joint stands for the hand.
    #[arg(long, value_enum, default_value_t = HandJoint::Hand)]
    pub joint: HandJoint,
    /// What the demonstrator said: instructions separated by ';' (or newlines).
    #[arg(long)]
    pub instructions: Option<String>,
    /// Where the tracking camera stood in the world: a TOML calibration (`translation`, and
    /// `rotation_rpy_deg` or `quaternion_xyzw`), written into the recording's metadata.
    #[arg(long)]
    pub calibration: Option<PathBuf>,
}

/// Runs `lfo import`.
pub fn run(a: ImportArgs) -> CliResult {
    let mut demo = match (a.format, a.joint) {
        (Some(Format::AzureKinect), j) | (None, j @ HandJoint::Handtip) => {
            let d = lfo::demo::kinect::read_azure_kinect_with(&a.file, j).map_err(bad)?;
            d.validate()
                .map_err(|p| bad(format!("{}: {p}", a.file.display())))?;
            d
        }
        (f, _) => super::split::load_demo(&a.file, f)?,
    };
    if let Some(text) = &a.instructions {
        demo.instructions = parse_instructions(text);
    }
    if let Some(path) = &a.calibration {
        let pose = lfo::demo::calibration::Calibration::load(path).map_err(bad)?;
        demo.metadata.set_calibration(&pose);
    }
    lfo::demo::mcap::write(&demo, &a.output, &Default::default()).map_err(bad)?;
    if demo.metadata.reference == lfo::demo::Reference::Camera
        && !demo.metadata.extra.contains_key(lfo::demo::CALIBRATION_KEY)
    {
        eprintln!(
            "lfo: note: {} is in the camera's frame with no calibration; give --calibration, or the scene's camera pose stands for it",
            a.file.display()
        );
    }
    println!(
        "{} -> {}: {:.2} s, left {} frames, right {} frames, {:.1} Hz, {} instruction(s)",
        a.file.display(),
        a.output.display(),
        demo.duration_s(),
        demo.left.len(),
        demo.right.len(),
        demo.metadata.frame_rate_hz,
        demo.instructions.len()
    );
    Ok(0)
}
