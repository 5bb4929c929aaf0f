//! `lfo eval noise`: the whole chain on the same seeds under each sensor noise profile, with
//! the curve of its pass rate ([`lfo::eval::chain::noise_sweep`] does the work).

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::eval::chain::{noise_sweep, parse_seeds, NoisePoint, Source};
use std::path::PathBuf;

/// Arguments of `lfo eval noise`.
#[derive(Args)]
pub struct EvalNoiseArgs {
    /// One demonstration per seed of the range A..B (B not included) under each profile:
    /// demonstration 0 of the dataset with that seed, as `lfo eval chain --seeds` makes it.
    #[arg(long, value_name = "A..B")]
    pub seeds: String,
    /// The scene, the robot, the describer and the threads.
    #[command(flatten)]
    pub setup: super::chain::ChainSetup,
    /// Draw the pass rate and the observed states' accuracy against the profile as SVG.
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<PathBuf>,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// Runs `lfo eval noise`.
pub fn run(a: EvalNoiseArgs) -> CliResult {
    let seeds = parse_seeds(&a.seeds).map_err(bad)?;
    let describer = a.setup.describer();
    let label = format!("seeds {}{}", a.seeds, a.setup.label());
    let template = a
        .setup
        .evaluation(Source::Seeds(seeds, None), label, &describer);
    let points = noise_sweep(&template).map_err(bad)?;
    if let Some(path) = &a.svg {
        let curve: Vec<(String, f64, Option<f64>)> = points
            .iter()
            .map(|p| {
                let f = &p.figures;
                (profile_name(p), f.pass_rate, f.states_exact_rate)
            })
            .collect();
        let svg = lfo::report::plots::noise_curve(&curve).map_err(bad)?;
        lfo::io::write_bytes_atomic(path, svg.as_bytes()).map_err(bad)?;
    }
    if a.json {
        return print_json(&points);
    }
    print_table(&a.seeds, &points);
    Ok(0)
}

/// The profile's name as the command line spells it.
fn profile_name(p: &NoisePoint) -> String {
    use clap::ValueEnum;
    p.profile
        .to_possible_value()
        .map_or_else(|| format!("{:?}", p.profile), |v| v.get_name().to_owned())
}

fn print_table(seeds: &str, points: &[NoisePoint]) {
    let pct = |x: Option<f64>| x.map_or("-".into(), |x| format!("{:.1} %", 100.0 * x));
    let num = |x: Option<f64>, d: usize| x.map_or("-".into(), |x| format!("{x:.d$}"));
    println!("the chain on seeds {seeds} under each noise profile");
    println!(
        "{:<9} {:>6} {:>8} {:>13} {:>13} {:>18} {:>13}",
        "profile",
        "demos",
        "pass",
        "states=true",
        "registration",
        "hinge axis/point",
        "event timing"
    );
    for p in points {
        let f = &p.figures;
        println!(
            "{:<9} {:>6} {:>8} {:>13} {:>10} mm {:>7} deg/{:>5} cm {:>10} ms",
            profile_name(p),
            f.demos,
            pct(Some(f.pass_rate)),
            pct(f.states_exact_rate),
            num(f.median_registration_mm, 1),
            num(f.median_axis_deg, 2),
            num(f.median_point_cm, 2),
            num(f.median_event_timing_ms, 0),
        );
    }
}
