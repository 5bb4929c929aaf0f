//! `lfo eval chain`: the whole chain over a synthetic dataset: pass rate, articulation error
//! against the generator's true hinge, and the stages failures come from
//! ([`lfo::eval::chain`] does the work).

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::eval::chain::{
    collect, parse_seeds, ChainEval, EvalError, Evaluation, HingeError, Source,
};
use lfo::eval::observation::{PlacementError, StatesAccuracy};
use lfo::eval::shard::{write_shard, Shard, ShardResult};
use std::path::PathBuf;

/// Arguments of `lfo eval chain`.
#[derive(Args)]
pub struct EvalChainArgs {
    /// A folder of demonstrations (every .mcap below it), or files.
    #[arg(required_unless_present = "seeds")]
    pub paths: Vec<PathBuf>,
    /// Generate the demonstrations instead, in memory: one per seed of the range A..B (B not
    /// included), demonstration 0 of the dataset with that seed (`lfo synth dataset`).
    #[arg(long, value_name = "A..B", conflicts_with = "paths")]
    pub seeds: Option<String>,
    /// The sensor noise profile of the generated demonstrations (with --seeds).
    #[arg(long, value_enum, requires = "seeds")]
    pub noise: Option<lfo::synth::noise::NoiseProfile>,
    /// The scene, the robot, the describer and the threads.
    #[command(flatten)]
    pub setup: ChainSetup,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Evaluate only the K-th of N disjoint shards (demonstrations K-1, K-1+N, ...) and write
    /// the shard's results to --output, for `lfo eval merge`.
    #[arg(long, value_name = "K/N", requires = "output")]
    pub shard: Option<String>,
    /// The shard result file (with --shard).
    #[arg(short, long, value_name = "FILE.json", requires = "shard")]
    pub output: Option<PathBuf>,
}

/// Runs `lfo eval chain`.
pub fn run(a: EvalChainArgs) -> CliResult {
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(bad)?;
    let source = match &a.seeds {
        Some(text) => Source::Seeds(parse_seeds(text).map_err(bad)?, a.noise),
        None => Source::Files(
            super::collect_demos(&a.paths)?
                .into_iter()
                .map(|(f, _)| f)
                .collect(),
        ),
    };
    let describer = a.setup.describer();
    let evaluation = a.setup.evaluation(source, evaluation_of(&a), &describer);
    let collected = collect(&evaluation, shard).map_err(bad)?;
    if let (Some(shard), Some(path)) = (shard, &a.output) {
        let r = ShardResult {
            evaluation: evaluation.label,
            shard,
            total: collected.total,
            results: collected.results,
        };
        write_shard(path, &r).map_err(bad)?;
        eprintln!(
            "shard {}/{}: {} of {} demonstrations, written to {}",
            shard.k,
            shard.n,
            r.results.len(),
            r.total,
            path.display()
        );
        return Ok(0);
    }
    let e = lfo::eval::chain::summarize(collected.results.into_iter().map(|(_, r)| r).collect());
    print_eval(&e, a.json)
}

/// What an evaluation is, in words: shards of the same one say the same.
fn evaluation_of(a: &EvalChainArgs) -> String {
    let source = match &a.seeds {
        Some(s) => format!("seeds {s} noise {:?}", a.noise),
        None => format!("files {:?}", a.paths),
    };
    format!("{source}{}", a.setup.label())
}

/// Where and how the chain runs over demonstrations: the scene, the robot, the describer and
/// the threads (`lfo eval chain` and `lfo eval noise`).
#[derive(Args)]
pub struct ChainSetup {
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// Another robot in place of the scene's: a robot folder (robots/NAME) or a URDF.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// The describer.
    #[command(flatten)]
    pub describe: crate::cli::chain::DescriberArgs,
    /// Demonstrations run at once, each on its own thread (default: the cores available).
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
}

/// What makes a describer for each worker of an evaluation.
pub type MakeDescriber<'a> =
    dyn Fn() -> Result<Box<dyn lfo::describe::Describer>, EvalError> + Sync + 'a;

impl ChainSetup {
    /// Makes the describer the arguments name.
    pub fn describer(
        &self,
    ) -> impl Fn() -> Result<Box<dyn lfo::describe::Describer>, EvalError> + Sync + '_ {
        || {
            self.describe
                .load()
                .map_err(|e| EvalError::Input(e.message))
        }
    }

    /// The evaluation of `source` in this setup, called `label`.
    pub fn evaluation<'a>(
        &'a self,
        source: Source,
        label: String,
        describer: &'a MakeDescriber<'a>,
    ) -> Evaluation<'a> {
        Evaluation {
            source,
            scene: self.scene.clone(),
            robot: self.robot.clone(),
            label,
            describer,
            jobs: self
                .jobs
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        }
    }

    /// The setup in words, after what is evaluated: shards of the same evaluation say the same.
    pub fn label(&self) -> String {
        let robot = self
            .robot
            .as_ref()
            .map(|r| format!("; robot {}", r.display()))
            .unwrap_or_default();
        format!(
            "; scene {}{robot}; describer {}",
            self.scene.display(),
            self.describe.label()
        )
    }
}

/// Prints the figures (a table, or JSON).
pub fn print_eval(e: &ChainEval, json: bool) -> CliResult {
    let all: Vec<HingeError> = e
        .results
        .iter()
        .flat_map(|r| r.hinge_errors.iter().copied())
        .collect();
    let placed: Vec<PlacementError> = e
        .results
        .iter()
        .flat_map(|r| r.registration.iter().cloned())
        .collect();
    let states: Vec<StatesAccuracy> = e.results.iter().filter_map(|r| r.states.clone()).collect();
    if json {
        return print_json(e);
    }
    for r in &e.results {
        if !r.pass {
            println!(
                "FAIL {} [{}]: {}",
                r.file,
                r.failed_at.as_deref().unwrap_or("?"),
                r.reason.as_deref().unwrap_or("")
            );
        }
    }
    let f = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_else(|| "-".into());
    println!(
        "{} demonstrations: {:.1}% pass validation (target 95%)",
        e.demos,
        e.pass_rate * 100.0
    );
    println!("failures by stage: {:?}", e.failures_by_stage);
    println!(
        "hinge, median over {} turns: axis {} deg (target < 3), point {} cm (< 1.5), radius {} cm (< 1), angle {} deg",
        all.len(),
        f(e.median_axis_deg),
        f(e.median_point_cm),
        f(e.median_radius_cm),
        f(e.median_angle_deg)
    );
    let slides = e
        .results
        .iter()
        .map(|r| r.slide_errors.len())
        .sum::<usize>();
    if slides > 0 {
        println!(
            "slide, median over {slides} slides: direction {} deg, travel {} cm",
            f(e.median_slide_deg),
            f(e.median_travel_cm)
        );
    }
    let pct = |v: Option<f64>| {
        v.map(|x| format!("{:.0}%", x * 100.0))
            .unwrap_or_else(|| "-".into())
    };
    println!(
        "kind of joint read right: from hand paths {}, from part tracks {}",
        pct(e.kind_rate_hand),
        pct(e.kind_rate_track)
    );
    println!(
        "registration against truth, median over {} objects: position {} mm, heading {} deg",
        placed.len(),
        f(e.median_registration_mm),
        f(e.median_registration_deg)
    );
    println!(
        "observed contact states against truth: {} of {} sequences the same but for transitional states ({} exactly), mean edit distance {}, median event timing error {} ms",
        states
            .iter()
            .filter(|s| s.edit_distance_transitional == 0)
            .count(),
        states.len(),
        states.iter().filter(|s| s.edit_distance == 0).count(),
        f(e.mean_states_edit_distance),
        f(e.median_event_timing_ms)
    );
    Ok(0)
}
