//! `lfo bench synth`.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::scene::Scene;
use lfo::synth::{generate, Action, Script, SynthParams};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `lfo bench synth`.
#[derive(Args)]
pub struct BenchSynthArgs {
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// Timed repetitions.
    #[arg(long, default_value_t = 10)]
    pub repeat: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// A script of about a minute: the cup goes into the microwave and out again, five times.
fn minute_script() -> Script {
    let mut actions = Vec::new();
    for (surface, pause) in [
        ("microwave_floor", true),
        ("table_top", false),
        ("microwave_floor", false),
        ("table_top", true),
        ("microwave_floor", false),
    ] {
        {
            actions.push(Action::Open {
                articulation: "door".into(),
                angle_deg: None,
                travel_m: None,
            });
            actions.push(Action::Pick {
                object: "cup".into(),
            });
            actions.push(Action::Place {
                object: "cup".into(),
                surface: surface.into(),
                at: None,
            });
            if pause {
                actions.push(Action::Pause { seconds: None });
            }
            actions.push(Action::Close {
                articulation: "door".into(),
            });
        }
    }
    Script {
        name: "minute".into(),
        actions,
    }
}

/// Runs `lfo bench synth`: time to generate (and to write) a demonstration of about 60 s.
pub fn run(a: BenchSynthArgs) -> CliResult {
    let scene = Scene::load(&a.scene).map_err(bad)?;
    let script = minute_script();
    let mut gen_ms = Vec::new();
    let mut write_ms = Vec::new();
    let mut duration = 0.0;
    let dir = std::env::temp_dir().join(format!("lfo-bench-synth-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(bad)?;
    for i in 0..a.repeat.max(1) {
        let params = SynthParams {
            seed: i as u64,
            ..Default::default()
        };
        let t = Instant::now();
        let demo = generate(&scene, &script, &params).map_err(bad)?;
        gen_ms.push(t.elapsed().as_secs_f64() * 1e3);
        duration = demo.duration_s();
        let t = Instant::now();
        lfo::demo::mcap::write(&demo, &dir.join("demo.mcap"), &Default::default()).map_err(bad)?;
        write_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let _ = std::fs::remove_dir_all(&dir);
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (g, w) = (median(gen_ms), median(write_ms));
    if a.json {
        return print_json(&serde_json::json!({
            "demo_duration_s": duration,
            "generate_ms_median": g,
            "write_mcap_ms_median": w,
        }));
    }
    println!(
        "a {duration:.1} s demonstration ({} actions): generated in {g:.1} ms, written as MCAP in {w:.1} ms (medians of {})",
        script.actions.len(),
        a.repeat.max(1)
    );
    Ok(0)
}
