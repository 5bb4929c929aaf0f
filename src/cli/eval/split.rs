//! `lfo eval split`.

use crate::cli::split::SplitOptions;
use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::split::eval::{evaluate_split, MethodScore};
use lfo::split::UniformParams;
use std::path::PathBuf;

/// Arguments of `lfo eval split`.
#[derive(Args)]
pub struct EvalSplitArgs {
    /// Demonstrations with ground-truth change points, or folders of them.
    #[arg(required = true)]
    pub paths: Vec<PathBuf>,
    /// An alarm is correct within this many seconds of a true change point.
    #[arg(long, default_value_t = 0.1)]
    pub margin: f64,
    /// Period of the uniform baseline in seconds.
    #[arg(long, default_value_t = UniformParams::default().period_s)]
    pub period: f64,
    #[command(flatten)]
    pub options: SplitOptions,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Runs `lfo eval split`.
pub fn run(a: EvalSplitArgs) -> CliResult {
    let files = super::collect_demos(&a.paths)?;
    let mut demos = Vec::new();
    for (path, explicit) in &files {
        let demo = crate::cli::split::load_demo(path, None)?;
        let has_truth = demo
            .truth
            .as_ref()
            .is_some_and(|g| !g.change_points_ns.is_empty());
        if !has_truth {
            if *explicit {
                return Err(bad(format!(
                    "{}: no ground-truth change points to evaluate against",
                    path.display()
                )));
            }
            eprintln!(
                "lfo: note: {}: skipped, no ground-truth change points",
                path.display()
            );
            continue;
        }
        demos.push(demo);
    }
    if demos.is_empty() {
        return Err(bad(
            "no demonstration with ground-truth change points was given",
        ));
    }
    let refs: Vec<&lfo::demo::Demonstration> = demos.iter().collect();
    let uniform = UniformParams {
        hand: a.options.hand,
        period_s: a.period,
    };
    let eval = evaluate_split(&refs, &a.options.velocity(), &uniform, a.margin).map_err(bad)?;
    if a.json {
        return print_json(&eval);
    }
    let pct = |v: Option<f64>| v.map(|v| format!("{:.3}", v)).unwrap_or_else(|| "-".into());
    println!(
        "{} demonstrations, {} true change points, margin ±{} s",
        eval.demos, eval.velocity.score.n_cp, eval.margin_s
    );
    println!(
        "{:<28} {:>8} {:>8} {:>8} {:>8}",
        "method", "recall", "FPR", "alarms", "correct"
    );
    let row = |name: String, m: &MethodScore| {
        println!(
            "{:<28} {:>8} {:>8} {:>8} {:>8}",
            name,
            pct(m.recall),
            pct(m.false_positive_rate),
            m.score.n_al,
            m.score.n_cr
        )
    };
    row(
        format!("velocity (window {} s)", eval.velocity.parameter_s),
        &eval.velocity,
    );
    row(
        format!("uniform (every {} s)", eval.uniform.parameter_s),
        &eval.uniform,
    );
    println!("\nFig. 5 curve, velocity: smoothing window swept");
    for m in &eval.velocity_curve {
        row(format!("  window {:.3} s", m.parameter_s), m);
    }
    println!("\nFig. 5 curve, uniform: period swept");
    for m in &eval.uniform_curve {
        row(format!("  period {:.3} s", m.parameter_s), m);
    }
    Ok(0)
}
