//! `lfo info`.

use super::{print_json, CliResult};
use clap::Args;
use lfo::demo::{ns_to_s, Format};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `lfo info`.
#[derive(Args)]
pub struct InfoArgs {
    /// The demonstration.
    pub demo: PathBuf,
    /// Force the input format instead of detecting it.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Info<'a> {
    source: &'a str,
    reference: lfo::demo::Reference,
    frame_rate_hz: f64,
    duration_s: f64,
    left_frames: usize,
    right_frames: usize,
    instructions: &'a [String],
    ground_truth_change_points: Option<usize>,
    ground_truth_sections: Option<usize>,
    ground_truth_contact_events: Option<usize>,
    objects: Vec<&'a str>,
    images: usize,
}

/// Runs `lfo info`.
pub fn run(a: InfoArgs) -> CliResult {
    let demo = super::split::load_demo(&a.demo, a.format)?;
    let gt = demo.truth.as_ref();
    let info = Info {
        source: &demo.metadata.source,
        reference: demo.metadata.reference,
        frame_rate_hz: demo.metadata.frame_rate_hz,
        duration_s: demo.duration_s(),
        left_frames: demo.left.len(),
        right_frames: demo.right.len(),
        instructions: &demo.instructions,
        ground_truth_change_points: gt.map(|g| g.change_points_ns.len()),
        ground_truth_sections: gt.map(|g| g.sections.len()),
        ground_truth_contact_events: gt.map(|g| g.contact_events.len()),
        objects: demo.objects.iter().map(|o| o.name.as_str()).collect(),
        images: demo.frames.len(),
    };
    if a.json {
        return print_json(&info);
    }
    println!("{}", a.demo.display());
    println!("  source       {}", info.source);
    println!(
        "  frame        {:?}, {:.1} Hz",
        info.reference, info.frame_rate_hz
    );
    println!(
        "  duration     {:.3} s; left {} frames, right {} frames",
        info.duration_s, info.left_frames, info.right_frames
    );
    for (i, s) in demo.instructions.iter().enumerate() {
        println!("  instruction  {}: {s}", i + 1);
    }
    match gt {
        Some(g) => {
            println!(
                "  ground truth {} change points, {} sections, {} contact events",
                g.change_points_ns.len(),
                g.sections.len(),
                g.contact_events.len()
            );
            for s in &g.sections {
                println!(
                    "    {:>8.3} - {:>8.3} s  {}",
                    ns_to_s(s.start_ns),
                    ns_to_s(s.end_ns),
                    s.caption
                );
            }
        }
        None => println!("  ground truth none"),
    }
    if !info.objects.is_empty() {
        println!("  objects      {}", info.objects.join(", "));
    }
    if info.images > 0 {
        println!("  images       {}", info.images);
    }
    Ok(0)
}
