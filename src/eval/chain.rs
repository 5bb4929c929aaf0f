//! The whole chain over a dataset against its truth: whether each demonstration passes, the
//! stage a failure comes from, the fitted hinges against the true ones, the registration and
//! the observed contact states against truth; the figures over them; shards of an evaluation
//! and their merge into the figures of the whole.

use super::observation::{registration_errors, states_accuracy, PlacementError, StatesAccuracy};
use super::shard::Shard;
use crate::chain::{observed_states, run_chain_with, scene_registered, ChainOutput, Stage};
use crate::demo::Demonstration;
use crate::describe::{hand_path_world, segment_points, Describer};
use crate::matching::Matcher;
use crate::scene::Scene;
use crate::synth::noise::NoiseProfile;
use crate::task::{Action, Joint};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Why an evaluation cannot go on: its input is bad (a file, a seed range, a shard), or its
/// describer does not load.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Bad input, with the file or argument and the problem.
    #[error("{0}")]
    Input(String),
}

/// A bad-input error from anything displayable.
pub(super) fn input(e: impl std::fmt::Display) -> EvalError {
    EvalError::Input(e.to_string())
}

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
    /// Errors of each sliding step against the true slide.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub slide_errors: Vec<SlideError>,
    /// The kinds of joint read for each articulation step and part track, against the truth.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub joint_kinds: Vec<KindCheck>,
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
    /// The step's angle minus how far the true part turned over the step's section
    /// (degrees), where the truth has the part's poses.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle_deg: Option<f64>,
}

/// One fitted slide against the true one.
#[derive(Serialize, Deserialize, Clone, Copy)]
pub struct SlideError {
    /// Angle between the learned and the true direction of the slide (degrees).
    pub direction_deg: f64,
    /// Learned travel minus the true part's travel over the step's section (cm).
    pub travel_cm: f64,
}

/// Whether the kind of joint (hinge or slide) read from the observation is the true one.
#[derive(Serialize, Deserialize, Clone)]
pub struct KindCheck {
    /// The articulation.
    pub articulation: String,
    /// What was read: "revolute" or "prismatic" (or "static", for a hand path that did not
    /// move).
    pub read: String,
    /// Read from: "hand" (the BIC choice on a step's hand path) or "track" (the part's own
    /// track).
    pub from: String,
    /// Whether it is the true kind.
    pub correct: bool,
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
    /// Median absolute error of the turns' angles against the true parts' (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_angle_deg: Option<f64>,
    /// Median slide direction error (degrees), where there are slides.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_slide_deg: Option<f64>,
    /// Median absolute slide travel error (cm), where there are slides.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub median_travel_cm: Option<f64>,
    /// Fraction of articulation steps whose hand path's BIC choice is the true kind of joint.
    pub kind_rate_hand: Option<f64>,
    /// Fraction of tracked parts whose track shows the true kind of joint.
    pub kind_rate_track: Option<f64>,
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
    /// Per demonstration (left out where there are none).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub results: Vec<DemoResult>,
}

#[derive(Deserialize)]
struct TrueHinge {
    point_world: [f64; 3],
    axis_world: [f64; 3],
    #[serde(default)]
    prismatic: bool,
}

fn true_joint(demo: &Demonstration, articulation: &str) -> Option<TrueHinge> {
    let t = demo.truth.as_ref()?.joint(articulation)?;
    serde_json::from_str(t).ok()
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

fn hinge_errors(demo: &Demonstration, scene: &Scene, out: &ChainOutput) -> Vec<HingeError> {
    let path = hand_path_world(demo, scene).unwrap_or_default();
    let mut errs = Vec::new();
    for f in &out.extracted.fits {
        let Some(truth) = true_joint(demo, &f.articulation).filter(|t| !t.prismatic) else {
            continue;
        };
        let ta = unit(truth.axis_world);
        let step = &out.extracted.task.steps[f.step];
        let Some(Joint::Revolute {
            axis,
            point,
            radius,
            angle,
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
            angle_deg: true_turn(demo, &f.articulation, step).map(|t| angle.to_degrees() - t),
        });
    }
    errs
}

/// Where the true track of `name` stood at `t` (the nearest pose at or after it, else the
/// last), in the observation's frame.
fn true_pose<'a>(
    demo: &'a Demonstration,
    name: &str,
    t: i64,
) -> Option<&'a crate::demo::PoseSample> {
    let track = demo
        .truth
        .as_ref()?
        .objects
        .iter()
        .find(|o| o.name == name)?;
    let i = track.poses.partition_point(|p| p.t_ns < t);
    track.poses.get(i).or(track.poses.last())
}

fn true_position(demo: &Demonstration, name: &str, t: i64) -> Option<[f64; 3]> {
    true_pose(demo, name, t).map(|p| p.position)
}

/// How far (degrees) the true part turned over a step's section.
fn true_turn(demo: &Demonstration, name: &str, step: &crate::task::Step) -> Option<f64> {
    let [t0, t1] = step.origin.as_ref()?.time_span_ns;
    let q = |t: u64| {
        true_pose(demo, name, t as i64).map(|p| {
            let [x, y, z, w] = p.orientation;
            rapier3d::glamx::DQuat::from_xyzw(x, y, z, w)
        })
    };
    Some(crate::geom::angle_between(q(t0)?, q(t1)?).to_degrees())
}

fn slide_errors(demo: &Demonstration, scene: &Scene, out: &ChainOutput) -> Vec<SlideError> {
    let mut errs = Vec::new();
    for f in &out.extracted.fits {
        let Some(truth) = true_joint(demo, &f.articulation).filter(|t| t.prismatic) else {
            continue;
        };
        let step = &out.extracted.task.steps[f.step];
        let Some(Joint::Prismatic { direction, travel }) = step.joint else {
            continue;
        };
        // The true part's travel over the step's section (a distance: the same in any frame).
        let Some([t0, t1]) = step.origin.as_ref().map(|o| o.time_span_ns) else {
            continue;
        };
        let (Some(a), Some(b)) = (
            true_position(demo, &f.articulation, t0 as i64),
            true_position(demo, &f.articulation, t1 as i64),
        ) else {
            continue;
        };
        let d = sub(b, a);
        // A learned direction is the way the part opens: the true axis, turned the way the
        // scene's joint opens (its limits).
        let sign = scene
            .articulation_axis(&f.articulation)
            .map_or(1.0, |j| j.opening_sign());
        let opens = unit(truth.axis_world).map(|c| c * sign);
        errs.push(SlideError {
            direction_deg: dot(unit(direction), opens)
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees(),
            travel_cm: (travel - dot(d, d).sqrt()) * 100.0,
        });
    }
    errs
}

/// The kinds of joint the chain read, from each step's hand path and from each part track,
/// against the true kinds.
fn joint_kinds(demo: &Demonstration, scene: &Scene, out: &ChainOutput) -> Vec<KindCheck> {
    use crate::task::articulation::ModelKind;
    let kind = |prismatic: bool| if prismatic { "prismatic" } else { "revolute" };
    let mut checks = Vec::new();
    for f in &out.extracted.fits {
        let Some(truth) = true_joint(demo, &f.articulation) else {
            continue;
        };
        let read = match f.fit.choice {
            ModelKind::Prismatic => "prismatic",
            ModelKind::Revolute => "revolute",
            ModelKind::Static => "static",
        };
        checks.push(KindCheck {
            articulation: f.articulation.clone(),
            read: read.into(),
            from: "hand".into(),
            correct: read == kind(truth.prismatic),
        });
    }
    if let Ok(parts) = crate::chain::tracked_parts(demo, scene) {
        for a in &scene.config.articulations {
            let Some(truth) = true_joint(demo, &a.name) else {
                continue;
            };
            let read = match (
                parts.hinges.contains_key(&a.name),
                parts.slides.contains_key(&a.name),
            ) {
                (true, _) => "revolute",
                (false, true) => "prismatic",
                (false, false) => continue,
            };
            checks.push(KindCheck {
                articulation: a.name.clone(),
                read: read.into(),
                from: "track".into(),
                correct: read == kind(truth.prismatic),
            });
        }
    }
    checks
}

/// Whether the simulated state where the verdict diverges has a contact that no expected
/// state has.
fn stray_contact(v: &crate::validate::Verdict) -> bool {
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
pub enum Source {
    /// Files.
    Files(Vec<PathBuf>),
    /// Generated from these seeds with this noise profile (demonstration 0 of the dataset of
    /// each seed, as `lfo synth dataset` makes it).
    Seeds(std::ops::Range<u64>, Option<NoiseProfile>),
}

impl Source {
    /// The number of demonstrations.
    pub fn len(&self) -> usize {
        match self {
            Source::Files(f) => f.len(),
            Source::Seeds(r, _) => (r.end - r.start) as usize,
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Demonstration `i` and its name.
    fn demo(&self, i: usize, scene: Option<&Scene>) -> Result<(Demonstration, String), EvalError> {
        match self {
            Source::Files(f) => Ok((
                crate::demo::load(&f[i]).map_err(input)?,
                f[i].display().to_string(),
            )),
            Source::Seeds(r, noise) => {
                let seed = r.start + i as u64;
                let scene =
                    scene.ok_or_else(|| input("generating demonstrations needs the scene"))?;
                let (_, d) = crate::synth::dataset::generate_one_with(scene, seed, 0, *noise)
                    .map_err(|e| input(format!("seed {seed}: {e}")))?;
                Ok((d, format!("seed {seed}")))
            }
        }
    }
}

/// Parses a seed range `A..B` (B not included, A < B, at most a million seeds).
pub fn parse_seeds(text: &str) -> Result<std::ops::Range<u64>, EvalError> {
    let bad_range = || input(format!("--seeds must be A..B with A < B (got {text:?})"));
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

/// The chain on one demonstration, as a result; with `robot`, a scene whose robot stands in
/// for the scene file's.
pub fn evaluate(
    demo: Demonstration,
    name: String,
    scene_arg: &Path,
    robot: Option<&Scene>,
    matcher: &Matcher<'_>,
    describer: &dyn Describer,
) -> Result<DemoResult, EvalError> {
    let (mut scene, reg) =
        scene_registered(&demo, scene_arg).map_err(|e| input(format!("{name}: {e}")))?;
    if let Some(r) = robot {
        scene.robot = r.robot.clone();
        scene.robot_config = r.robot_config.clone();
    }
    if let Some(t) = &demo.truth {
        super::observation::check_truth_names(t, &scene)
            .map_err(|e| input(format!("{name}: {e}")))?;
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
            |o: &crate::validate::observed::ObservedContacts| states_accuracy(o, t, &scene);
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
            let slide_errors = slide_errors(&demo, &scene, &out);
            let joint_kinds = joint_kinds(&demo, &scene, &out);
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
                slide_errors,
                joint_kinds,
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
            slide_errors: vec![],
            joint_kinds: vec![],
            registration,
            states,
        },
    })
}

/// An evaluation: where its demonstrations come from, their scene, and how they are described.
pub struct Evaluation<'a> {
    /// The demonstrations.
    pub source: Source,
    /// The scene (a folder with scene.toml, or the file).
    pub scene: PathBuf,
    /// Another robot in place of the scene's (a robot folder, or a URDF).
    pub robot: Option<PathBuf>,
    /// What the evaluation is, in words: shards of one evaluation say the same, and merge only
    /// with each other.
    pub label: String,
    /// Makes a describer; each worker makes its own (describers need not be shareable across
    /// threads).
    pub describer: &'a (dyn Fn() -> Result<Box<dyn Describer>, EvalError> + Sync),
    /// Demonstrations run at once, each on its own thread.
    pub jobs: usize,
}

/// The results of an evaluation (or of one shard of it): how many demonstrations the whole
/// evaluation has, and the results by index.
pub struct Collected {
    /// Demonstrations in the whole evaluation.
    pub total: usize,
    /// (index in the whole evaluation, result), by index.
    pub results: Vec<(usize, DemoResult)>,
}

/// Evaluates the demonstrations of `shard` (all of them without one), `jobs` at a time. The
/// first error (a describer that does not load, a broken file) ends the run.
pub fn collect(e: &Evaluation, shard: Option<Shard>) -> Result<Collected, EvalError> {
    let base = match e.source {
        Source::Seeds(..) => Some(Scene::load(&e.scene).map_err(input)?),
        Source::Files(_) => None,
    };
    // The robot swapped in is read once, not once per demonstration.
    let robot = match &e.robot {
        Some(r) => {
            let mut scene = Scene::load(&e.scene).map_err(input)?;
            scene.set_robot(r).map_err(input)?;
            Some(scene)
        }
        None => None,
    };
    let total = e.source.len();
    let mine: Vec<usize> = (0..total)
        .filter(|&i| shard.is_none_or(|s| s.holds(i)))
        .collect();
    let jobs = e.jobs.clamp(1, mine.len().max(1));
    // Each worker takes the next demonstration and returns what it found, by index.
    let next = std::sync::atomic::AtomicUsize::new(0);
    let stop = || next.store(mine.len(), std::sync::atomic::Ordering::Relaxed);
    type Found = Vec<(usize, Result<DemoResult, EvalError>)>;
    let worker = || -> Found {
        let describer = match (e.describer)() {
            Ok(d) => d,
            Err(err) => {
                stop();
                return vec![(0, Err(err))];
            }
        };
        let matcher = crate::chain::default_matcher();
        let mut out = Vec::new();
        loop {
            let at = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let Some(&i) = mine.get(at) else {
                return out;
            };
            let r = e.source.demo(i, base.as_ref()).and_then(|(demo, name)| {
                evaluate(
                    demo,
                    name,
                    &e.scene,
                    robot.as_ref(),
                    &matcher,
                    describer.as_ref(),
                )
            });
            if r.is_err() {
                stop();
            }
            out.push((i, r));
        }
    };
    let mut found: Found = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..jobs).map(|_| scope.spawn(worker)).collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    });
    found.sort_by_key(|(i, r)| (r.is_ok(), *i));
    let results = found
        .into_iter()
        .map(|(i, r)| r.map(|r| (i, r)))
        .collect::<Result<Vec<(usize, DemoResult)>, _>>()?;
    Ok(Collected { total, results })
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
    let slides: Vec<SlideError> = results
        .iter()
        .flat_map(|r| r.slide_errors.iter().copied())
        .collect();
    let kind_rate = |from: &str| {
        let checks: Vec<bool> = results
            .iter()
            .flat_map(|r| r.joint_kinds.iter())
            .filter(|k| k.from == from)
            .map(|k| k.correct)
            .collect();
        (!checks.is_empty())
            .then(|| checks.iter().filter(|c| **c).count() as f64 / checks.len() as f64)
    };
    let states: Vec<StatesAccuracy> = results.iter().filter_map(|r| r.states.clone()).collect();
    ChainEval {
        demos: n,
        pass_rate: results.iter().filter(|r| r.pass).count() as f64 / n.max(1) as f64,
        failures_by_stage: by_stage,
        median_axis_deg: median(all.iter().map(|h| h.axis_deg).collect()),
        median_point_cm: median(all.iter().map(|h| h.point_cm).collect()),
        median_radius_cm: median(all.iter().map(|h| h.radius_cm.abs()).collect()),
        median_angle_deg: median(
            all.iter()
                .filter_map(|h| h.angle_deg.map(f64::abs))
                .collect(),
        ),
        median_slide_deg: median(slides.iter().map(|e| e.direction_deg).collect()),
        median_travel_cm: median(slides.iter().map(|e| e.travel_cm.abs()).collect()),
        kind_rate_hand: kind_rate("hand"),
        kind_rate_track: kind_rate("track"),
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

/// The chain's figures under one noise profile (`lfo eval noise`): those of `lfo eval chain`
/// but the per-demonstration results.
#[derive(Serialize)]
pub struct NoisePoint {
    /// The profile.
    pub profile: NoiseProfile,
    /// The figures.
    #[serde(flatten)]
    pub figures: ChainEval,
}

/// The chain on the demonstrations of the same seeds under each noise profile, cleanest
/// first: one evaluation per profile, as `lfo eval chain --seeds A..B --noise PROFILE` makes
/// it. The template's source gives the seeds; its noise profile is replaced.
pub fn noise_sweep(template: &Evaluation) -> Result<Vec<NoisePoint>, EvalError> {
    use clap::ValueEnum;
    let Source::Seeds(seeds, _) = &template.source else {
        return Err(EvalError::Input(
            "a noise sweep generates its demonstrations: give it seeds, not files".into(),
        ));
    };
    NoiseProfile::value_variants()
        .iter()
        .map(|&profile| {
            let e = Evaluation {
                source: Source::Seeds(seeds.clone(), Some(profile)),
                scene: template.scene.clone(),
                robot: template.robot.clone(),
                label: format!("{} noise {profile:?}", template.label),
                describer: template.describer,
                jobs: template.jobs,
            };
            let mut figures = summarize(
                collect(&e, None)?
                    .results
                    .into_iter()
                    .map(|(_, r)| r)
                    .collect(),
            );
            figures.results.clear();
            Ok(NoisePoint { profile, figures })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::stray_contact;
    use crate::sim::contacts::ContactState;
    use crate::validate::{Divergence, Verdict};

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
