//! `lfo eval mutate`: how often validation catches a learned task changed on purpose.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::eval::mutate::{mutate_demo, tally, Mutation, Outcome, Tally, Trial};
use lfo::report::plots::{mutation_curve, CurvePanel};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Arguments of `lfo eval mutate`.
#[derive(Args)]
pub struct EvalMutateArgs {
    /// One generated demonstration per seed of the range A..B (B not included), as in
    /// `lfo eval chain --seeds`.
    #[arg(long, value_name = "A..B")]
    pub seeds: String,
    /// The sensor noise profile of the generated demonstrations.
    #[arg(long, value_enum)]
    pub noise: Option<lfo::synth::noise::NoiseProfile>,
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// Also draw the curve (caught against the size of the change) into this SVG file.
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Demonstrations run at once (default: the cores available).
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
}

#[derive(Serialize)]
struct Report {
    seeds: String,
    noise: Option<String>,
    demos: usize,
    passing: usize,
    tallies: Vec<Tally>,
    /// Changes of the task's steps or objects the validation passed, with their seeds.
    false_passes: Vec<FalsePass>,
}

#[derive(Serialize)]
struct FalsePass {
    seed: u64,
    change: String,
}

/// Runs `lfo eval mutate`.
pub fn run(a: EvalMutateArgs) -> CliResult {
    let seeds = lfo::eval::chain::parse_seeds(&a.seeds).map_err(crate::cli::bad)?;
    let scene = lfo::scene::Scene::load(&a.scene).map_err(bad)?;
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, 64);
    let list: Vec<u64> = seeds.collect();
    let next = AtomicUsize::new(0);
    type Found = Vec<(u64, Result<Option<Vec<Trial>>, String>)>;
    let mut found: Found = std::thread::scope(|s| {
        let workers: Vec<_> = (0..jobs)
            .map(|_| {
                s.spawn(|| {
                    let mut out = Found::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(&seed) = list.get(i) else { break };
                        let r = lfo::synth::dataset::generate_one_with(&scene, seed, 0, a.noise)
                            .map_err(|e| format!("seed {seed}: {e}"))
                            .and_then(|(_, d)| {
                                mutate_demo(&d, &a.scene, seed)
                                    .map_err(|e| format!("seed {seed}: {e}"))
                            });
                        out.push((seed, r));
                    }
                    out
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    found.sort_by_key(|(seed, _)| *seed);
    let mut trials = Vec::new();
    let mut passing = 0;
    let mut false_passes = Vec::new();
    for (seed, r) in &found {
        if let Some(t) = r.as_ref().map_err(bad)? {
            passing += 1;
            for x in t {
                if x.outcome == Outcome::Passed && x.mutation.magnitude().is_none() {
                    false_passes.push(FalsePass {
                        seed: *seed,
                        change: x.change.clone(),
                    });
                }
            }
            trials.extend(t.iter().cloned());
        }
    }
    let report = Report {
        seeds: a.seeds.clone(),
        noise: a.noise.map(|n| format!("{n:?}").to_lowercase()),
        demos: found.len(),
        passing,
        tallies: tally(&trials),
        false_passes,
    };
    if let Some(path) = &a.svg {
        write_curve(path, &report.tallies)?;
    }
    if a.json {
        return print_json(&report);
    }
    print_table(&report);
    Ok(0)
}

fn print_table(r: &Report) {
    println!(
        "{} demonstrations (seeds {}), {} passing as learned: each passing task changed, simulated and judged again",
        r.demos, r.seeds, r.passing
    );
    println!(
        "{:<22} {:>8} {:>7} {:>7} {:>8} {:>8}",
        "change", "size", "trials", "failed", "refused", "caught"
    );
    for t in &r.tallies {
        let size = t
            .mutation
            .magnitude()
            .map(|m| format!("{m} {}", t.mutation.unit()))
            .unwrap_or_default();
        println!(
            "{:<22} {:>8} {:>7} {:>7} {:>8} {:>7.1}%",
            t.mutation.name(),
            size,
            t.trials,
            t.failed,
            t.refused,
            100.0 * t.caught_rate
        );
    }
    for f in &r.false_passes {
        println!("false pass: seed {}: {}", f.seed, f.change);
    }
}

fn write_curve(path: &std::path::Path, tallies: &[Tally]) -> Result<(), crate::cli::CliError> {
    let panel = |desc: &str, pick: fn(&Mutation) -> bool| CurvePanel {
        x_desc: desc.to_owned(),
        points: tallies
            .iter()
            .filter(|t| pick(&t.mutation))
            .filter_map(|t| Some((t.mutation.magnitude()?, t.caught_rate, t.trials)))
            .collect(),
    };
    let panels = [
        panel("hinge point moved (cm)", |m| {
            matches!(m, Mutation::HingeMoved(_))
        }),
        panel("hinge axis tilted (deg)", |m| {
            matches!(m, Mutation::AxisTilted(_))
        }),
        panel("door radius wrong (%)", |m| {
            matches!(m, Mutation::RadiusWrong(_))
        }),
    ];
    let svg = mutation_curve(&panels).map_err(bad)?;
    lfo::io::write_bytes_atomic(path, svg.as_bytes()).map_err(bad)
}
