//! `lfo eval chain`: the whole chain over a synthetic dataset: pass rate, articulation error
//! against the generator's true hinge, and the stages failures come from.

use crate::cli::{bad, print_json, CliResult};
use clap::Args;
use lfo::chain::{
    default_matcher, observed_states, run_chain_with, scene_registered, ChainOutput, Stage,
};
use lfo::demo::Demonstration;
use lfo::describe::{hand_path_world, segment_points};
use lfo::eval::observation::{
    registration_errors, states_accuracy, PlacementError, StatesAccuracy,
};
use lfo::task::{Action, Joint};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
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
    /// The scene.
    #[arg(long, default_value = "scenes/microwave")]
    pub scene: PathBuf,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// The describer.
    #[command(flatten)]
    pub describe: crate::cli::chain::DescriberArgs,
    /// Demonstrations run at once, each on its own thread (default: the cores available).
    #[arg(long, short = 'j')]
    pub jobs: Option<usize>,
    /// Evaluate only the K-th of N disjoint shards (demonstrations K-1, K-1+N, ...) and write
    /// the shard's results to --output, for `lfo eval merge`.
    #[arg(long, value_name = "K/N", requires = "output")]
    pub shard: Option<String>,
    /// The shard result file (with --shard).
    #[arg(short, long, value_name = "FILE.json", requires = "shard")]
    pub output: Option<PathBuf>,
}

/// Which demonstrations a shard holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based shard number.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Shard {
    /// Whether demonstration `i` (0-based) is in this shard.
    fn holds(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }
}

/// Parses `K/N` with 1 <= K <= N.
fn parse_shard(text: &str) -> Result<Shard, crate::cli::CliError> {
    let bad_shard = || {
        bad(format!(
            "--shard must be K/N with 1 <= K <= N (got {text:?})"
        ))
    };
    let (k, n) = text.split_once('/').ok_or_else(bad_shard)?;
    let (k, n): (usize, usize) = (
        k.trim().parse().map_err(|_| bad_shard())?,
        n.trim().parse().map_err(|_| bad_shard())?,
    );
    if k == 0 || k > n || n > 100_000 {
        return Err(bad_shard());
    }
    Ok(Shard { k, n })
}

/// The results of one shard of `lfo eval chain`, as `--shard K/N --output F` writes them.
#[derive(Serialize, Deserialize)]
pub struct ShardResult {
    /// What was evaluated (the source of the demonstrations, the scene, the describer): shards
    /// merge only with shards of the same evaluation.
    pub evaluation: String,
    /// This shard.
    pub shard: Shard,
    /// Demonstrations in the whole evaluation.
    pub total: usize,
    /// (index in the whole evaluation, result), by index.
    pub results: Vec<(usize, DemoResult)>,
}

/// The format tag of shard result files.
pub const SHARD_FORMAT: &str = "lfo.eval-chain-shard/1";

/// The result on one demonstration.
#[derive(Serialize, Deserialize)]
pub struct DemoResult {
    /// The file.
    pub file: String,
    /// Whether validation passed.
    pub pass: bool,
    /// The stage a failure comes from (split, match, task, sim, or input/describe).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failed_at: Option<String>,
    /// Why it failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Hinge errors of each turning step against the true hinge.
    pub hinge_errors: Vec<HingeError>,
    /// The registered objects against their true placements.
    pub registration: Vec<PlacementError>,
    /// The observed contact-state sequence against the true one (where the chain got that
    /// far and the demonstration has truth).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub states: Option<StatesAccuracy>,
}

/// One fitted hinge against the true one.
#[derive(Serialize, Deserialize, Clone, Copy)]
pub struct HingeError {
    /// Angle between the fitted and the true axis (degrees).
    pub axis_deg: f64,
    /// Distance of the fitted point from the true axis line (cm).
    pub point_cm: f64,
    /// Fitted radius minus the hand's mean distance from the true axis in that turn (cm).
    pub radius_cm: f64,
}

/// The figures of `lfo eval chain`.
#[derive(Serialize)]
pub struct ChainEval {
    /// Demonstrations evaluated.
    pub demos: usize,
    /// Fraction that passed validation.
    pub pass_rate: f64,
    /// Failures by the stage they come from.
    pub failures_by_stage: BTreeMap<String, usize>,
    /// Median axis error (degrees).
    pub median_axis_deg: Option<f64>,
    /// Median hinge-point distance (cm).
    pub median_point_cm: Option<f64>,
    /// Median absolute radius error (cm).
    pub median_radius_cm: Option<f64>,
    /// Median registration error of the objects' positions (mm).
    pub median_registration_mm: Option<f64>,
    /// Median registration error of the objects' headings (degrees).
    pub median_registration_deg: Option<f64>,
    /// Fraction of demonstrations whose observed contact-state sequence equals the true one.
    pub states_exact_rate: Option<f64>,
    /// Mean edit distance between the observed and the true contact-state sequences.
    pub mean_states_edit_distance: Option<f64>,
    /// Median absolute timing error of the observed contact events (ms).
    pub median_event_timing_ms: Option<f64>,
    /// Per demonstration.
    pub results: Vec<DemoResult>,
}

#[derive(Deserialize)]
struct TrueHinge {
    point_world: [f64; 3],
    axis_world: [f64; 3],
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}
/// Distance of `p` from the line through `q` along unit `u`.
fn from_line(p: [f64; 3], q: [f64; 3], u: [f64; 3]) -> f64 {
    let d = sub(p, q);
    let t = dot(d, u);
    (dot(d, d) - t * t).max(0.0).sqrt()
}

fn hinge_errors(
    demo: &Demonstration,
    scene: &lfo::scene::Scene,
    out: &ChainOutput,
) -> Vec<HingeError> {
    let Some(truth) = demo
        .truth
        .as_ref()
        .and_then(|t| t.joint("door"))
        .and_then(|t| serde_json::from_str::<TrueHinge>(t).ok())
    else {
        return vec![];
    };
    let ta = unit(truth.axis_world);
    let path = hand_path_world(demo, scene).unwrap_or_default();
    let mut errs = Vec::new();
    for f in &out.extracted.fits {
        let step = &out.extracted.task.steps[f.step];
        let Some(Joint::Revolute {
            axis,
            point,
            radius,
            ..
        }) = step.joint
        else {
            continue;
        };
        if !matches!(step.action, Action::OpenByRotate | Action::CloseByRotate) {
            continue;
        }
        let pts = segment_points(&path, &out.segments.segments[f.segment]);
        if pts.is_empty() {
            continue;
        }
        let true_r = pts
            .iter()
            .map(|p| from_line(p.position, truth.point_world, ta))
            .sum::<f64>()
            / pts.len() as f64;
        errs.push(HingeError {
            axis_deg: dot(unit(axis), ta).abs().min(1.0).acos().to_degrees(),
            point_cm: from_line(point, truth.point_world, ta) * 100.0,
            radius_cm: (radius - true_r) * 100.0,
        });
    }
    errs
}

/// Whether the simulated state where the verdict diverges has a contact that no expected
/// state has.
fn stray_contact(v: &lfo::validate::Verdict) -> bool {
    let Some(got) = v.divergence.as_ref().and_then(|d| d.got.as_ref()) else {
        return false;
    };
    got.contacts
        .iter()
        .any(|c| !v.expected.iter().any(|e| e.contacts.contains(c)))
}

/// Whether the matched sections follow the ground-truth sections (IoU at least 0.5 each).
fn matched_well(demo: &Demonstration, out: &ChainOutput) -> bool {
    let Some(gt) = &demo.truth else {
        return true;
    };
    gt.sections
        .iter()
        .filter_map(|s| s.instruction.map(|j| (j, s)))
        .all(|(j, s)| {
            out.matched
                .sections
                .iter()
                .find(|m| m.instruction == j)
                .is_some_and(|m| {
                    let inter = (m.end_ns.min(s.end_ns) - m.start_ns.max(s.start_ns)).max(0) as f64;
                    let union = (m.end_ns.max(s.end_ns) - m.start_ns.min(s.start_ns)).max(1) as f64;
                    inter / union >= 0.5
                })
        })
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    })
}

/// Where the demonstrations of an evaluation come from.
enum Source {
    /// Files.
    Files(Vec<PathBuf>),
    /// Generated from these seeds with this noise profile.
    Seeds(
        std::ops::Range<u64>,
        Option<lfo::synth::noise::NoiseProfile>,
    ),
}

impl Source {
    fn len(&self) -> usize {
        match self {
            Source::Files(f) => f.len(),
            Source::Seeds(r, _) => (r.end - r.start) as usize,
        }
    }

    /// Demonstration `i` and its name.
    fn demo(
        &self,
        i: usize,
        scene: Option<&lfo::scene::Scene>,
    ) -> Result<(Demonstration, String), crate::cli::CliError> {
        match self {
            Source::Files(f) => Ok((
                lfo::demo::load(&f[i]).map_err(bad)?,
                f[i].display().to_string(),
            )),
            Source::Seeds(r, noise) => {
                let seed = r.start + i as u64;
                let scene =
                    scene.ok_or_else(|| bad("generating demonstrations needs the scene"))?;
                let (_, d) = lfo::synth::dataset::generate_one_with(scene, seed, 0, *noise)
                    .map_err(|e| bad(format!("seed {seed}: {e}")))?;
                Ok((d, format!("seed {seed}")))
            }
        }
    }
}

/// Parses a seed range `A..B`.
pub(super) fn parse_seeds(text: &str) -> Result<std::ops::Range<u64>, crate::cli::CliError> {
    let bad_range = || bad(format!("--seeds must be A..B with A < B (got {text:?})"));
    let (a, b) = text.split_once("..").ok_or_else(bad_range)?;
    let (a, b): (u64, u64) = (
        a.trim().parse().map_err(|_| bad_range())?,
        b.trim().parse().map_err(|_| bad_range())?,
    );
    if a >= b || b - a > 1_000_000 {
        return Err(bad_range());
    }
    Ok(a..b)
}

/// The chain on one demonstration, as a result.
fn evaluate(
    demo: Demonstration,
    name: String,
    scene_arg: &std::path::Path,
    matcher: &lfo::matching::Matcher<'_>,
    describer: &dyn lfo::describe::Describer,
) -> Result<DemoResult, crate::cli::CliError> {
    let (scene, reg) =
        scene_registered(&demo, scene_arg).map_err(|e| bad(format!("{name}: {e}")))?;
    if let Some(t) = &demo.truth {
        lfo::eval::observation::check_truth_names(t, &scene)
            .map_err(|e| bad(format!("{name}: {e}")))?;
    }
    let registration = demo
        .truth
        .as_ref()
        .map(|t| registration_errors(&reg, t))
        .unwrap_or_default();
    // The estimator against truth, whatever the chain makes of the demonstration: from the
    // chain's output, or on its own where the chain stopped before it.
    let chain = run_chain_with(&demo, &scene, "eval", matcher, describer);
    let states = demo.truth.as_ref().and_then(|t| {
        let accuracy =
            |o: &lfo::validate::observed::ObservedContacts| states_accuracy(o, t, &scene);
        match &chain {
            Ok(out) => Some(accuracy(&out.observed)),
            Err(_) => observed_states(&demo, &scene)
                .ok()
                .map(|(o, _)| accuracy(&o)),
        }
    });
    Ok(match chain {
        Ok(out) => {
            let hinge_errors = hinge_errors(&demo, &scene, &out);
            // A step the robot could not do, or a contact the demonstration never has (the
            // arm against the door or the table), is the simulation's; other contact
            // states that differ after sections matched far from the true ones are the
            // matching's.
            let failed_at = (!out.verdict.pass).then(|| {
                if out.verdict.sim_failure.is_some()
                    || stray_contact(&out.verdict)
                    || matched_well(&demo, &out)
                {
                    "sim"
                } else {
                    "match"
                }
                .to_string()
            });
            DemoResult {
                file: name,
                pass: out.verdict.pass,
                failed_at,
                reason: out.verdict.reason.clone(),
                hinge_errors,
                registration,
                states,
            }
        }
        Err(e) => DemoResult {
            file: name,
            pass: false,
            failed_at: Some(
                if e.stage == Stage::Describe {
                    Stage::Split
                } else {
                    e.stage
                }
                .name()
                .to_string(),
            ),
            reason: Some(e.message),
            hinge_errors: vec![],
            registration,
            states,
        },
    })
}

/// Runs `lfo eval chain`.
pub fn run(a: EvalChainArgs) -> CliResult {
    let shard = a.shard.as_deref().map(parse_shard).transpose()?;
    let (evaluation, total, results) = collect(&a, shard)?;
    if let (Some(shard), Some(path)) = (shard, &a.output) {
        let r = ShardResult {
            evaluation,
            shard,
            total,
            results,
        };
        let mut text = serde_json::to_value(&r).map_err(bad)?;
        text["format"] = SHARD_FORMAT.into();
        let bytes = serde_json::to_vec_pretty(&text).map_err(bad)?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| bad(format!("{}: {e}", dir.display())))?;
        }
        lfo::io::write_bytes_atomic(path, &bytes).map_err(bad)?;
        eprintln!(
            "shard {}/{}: {} of {} demonstrations, written to {}",
            shard.k,
            shard.n,
            r.results.len(),
            total,
            path.display()
        );
        return Ok(0);
    }
    let e = summarize(results.into_iter().map(|(_, r)| r).collect());
    print_eval(&e, a.json)
}

/// What an evaluation is, in words: shards of the same one say the same.
fn evaluation_of(a: &EvalChainArgs) -> String {
    let source = match &a.seeds {
        Some(s) => format!("seeds {s} noise {:?}", a.noise),
        None => format!("files {:?}", a.paths),
    };
    format!(
        "{source}; scene {}; describer {}",
        a.scene.display(),
        a.describe.label()
    )
}

/// The evaluation in words, its number of demonstrations, and the results by index.
type Collected = (String, usize, Vec<(usize, DemoResult)>);

/// Evaluates the demonstrations of `shard` (all without one): the evaluation in words, how
/// many demonstrations the whole evaluation has, and the results by index.
fn collect(a: &EvalChainArgs, shard: Option<Shard>) -> Result<Collected, crate::cli::CliError> {
    let source = match &a.seeds {
        Some(text) => Source::Seeds(parse_seeds(text)?, a.noise),
        None => Source::Files(
            super::collect_demos(&a.paths)?
                .into_iter()
                .map(|(f, _)| f)
                .collect(),
        ),
    };
    let base = match source {
        Source::Seeds(..) => Some(lfo::scene::Scene::load(&a.scene).map_err(bad)?),
        Source::Files(_) => None,
    };
    let total = source.len();
    let mine: Vec<usize> = (0..total)
        .filter(|&i| shard.is_none_or(|s| s.holds(i)))
        .collect();
    let jobs = a
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, mine.len().max(1));
    // Each worker takes the next file and returns what it found, by file index; the first
    // error (a describer that does not load, a broken file) ends the run.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let stop = || next.store(mine.len(), std::sync::atomic::Ordering::Relaxed);
    type Found = Vec<(usize, Result<DemoResult, crate::cli::CliError>)>;
    let mut found: Found = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..jobs)
            .map(|_| {
                scope.spawn(|| -> Found {
                    // Describers need not be shareable across threads: one per worker.
                    let describer = match a.describe.load() {
                        Ok(d) => d,
                        Err(e) => {
                            stop();
                            return vec![(0, Err(e))];
                        }
                    };
                    let matcher = default_matcher();
                    let mut out = Vec::new();
                    loop {
                        let at = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&i) = mine.get(at) else {
                            return out;
                        };
                        let r = source.demo(i, base.as_ref()).and_then(|(demo, name)| {
                            evaluate(demo, name, &a.scene, &matcher, describer.as_ref())
                        });
                        if r.is_err() {
                            stop();
                        }
                        out.push((i, r));
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    found.sort_by_key(|(i, r)| (r.is_ok(), *i));
    let results = found
        .into_iter()
        .map(|(i, r)| r.map(|r| (i, r)))
        .collect::<Result<Vec<(usize, DemoResult)>, _>>()?;
    Ok((evaluation_of(a), total, results))
}

/// The figures over the results, in index order.
pub fn summarize(results: Vec<DemoResult>) -> ChainEval {
    let n = results.len();
    let mut by_stage = BTreeMap::new();
    for r in &results {
        if let Some(s) = &r.failed_at {
            *by_stage.entry(s.clone()).or_insert(0) += 1;
        }
    }
    let all: Vec<HingeError> = results
        .iter()
        .flat_map(|r| r.hinge_errors.iter().copied())
        .collect();
    let placed: Vec<PlacementError> = results
        .iter()
        .flat_map(|r| r.registration.iter().cloned())
        .collect();
    let states: Vec<StatesAccuracy> = results.iter().filter_map(|r| r.states.clone()).collect();
    ChainEval {
        demos: n,
        pass_rate: results.iter().filter(|r| r.pass).count() as f64 / n.max(1) as f64,
        failures_by_stage: by_stage,
        median_axis_deg: median(all.iter().map(|h| h.axis_deg).collect()),
        median_point_cm: median(all.iter().map(|h| h.point_cm).collect()),
        median_radius_cm: median(all.iter().map(|h| h.radius_cm.abs()).collect()),
        median_registration_mm: median(placed.iter().map(|p| p.position_mm).collect()),
        median_registration_deg: median(placed.iter().map(|p| p.yaw_deg).collect()),
        states_exact_rate: (!states.is_empty()).then(|| {
            states
                .iter()
                .filter(|s| s.edit_distance_transitional == 0)
                .count() as f64
                / states.len() as f64
        }),
        mean_states_edit_distance: (!states.is_empty()).then(|| {
            states
                .iter()
                .map(|s| s.edit_distance_transitional as f64)
                .sum::<f64>()
                / states.len() as f64
        }),
        median_event_timing_ms: median(
            states
                .iter()
                .flat_map(|s| s.timing_errors_ms.iter().map(|t| t.abs()))
                .collect(),
        ),
        results,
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
        "hinge, median over {} turns: axis {} deg (target < 3), point {} cm (< 1.5), radius {} cm (< 1)",
        all.len(),
        f(e.median_axis_deg),
        f(e.median_point_cm),
        f(e.median_radius_cm)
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

#[cfg(test)]
mod tests {
    use super::stray_contact;
    use lfo::sim::contacts::ContactState;
    use lfo::validate::{Divergence, Verdict};

    fn state(pairs: &[&str]) -> ContactState {
        ContactState {
            contacts: pairs.iter().map(|p| p.to_string()).collect(),
            articulations: Default::default(),
        }
    }

    fn verdict(expected: &[&[&str]], got: &[&str]) -> Verdict {
        Verdict {
            pass: false,
            reason: None,
            expected_from: "ground truth".into(),
            expected: expected.iter().map(|s| state(s)).collect(),
            got: vec![],
            got_in_turn: vec![],
            divergence: Some(Divergence {
                index: 1,
                expected: Some(state(expected[1])),
                got: Some(state(got)),
                step: Some(3),
                action: None,
                instruction: None,
            }),
            sim_failure: None,
        }
    }

    #[test]
    fn a_contact_no_expected_state_has_is_stray() {
        let expected: &[&[&str]] = &[
            &["cup-table"],
            &["cup-gripper", "cup-table"],
            &["cup-gripper"],
        ];
        // The arm against the table: the robot's doing.
        assert!(stray_contact(&verdict(
            expected,
            &["cup-table", "robot-table"]
        )));
        // Holding the cup too early or too long: a contact the demonstration has, elsewhere.
        assert!(!stray_contact(&verdict(expected, &["cup-gripper"])));
        assert!(!stray_contact(&verdict(expected, &["cup-table"])));
    }
}
