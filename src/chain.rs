//! The whole chain on one demonstration: split, describe, match, extract the task, simulate
//! and validate, keeping every artifact and, on failure, the stage that failed.

use crate::demo::{Observation, Reference};
use crate::describe::{
    camera_to_world, hand_path_world, Describer, Description, KinematicDescriber,
};
use crate::geom::Iso3;
use crate::language::{Embeddings, Tokenizer, Wmd, WmdOptions};
use crate::matching::{MatchParams, MatchedSections, Matcher};
use crate::scene::register::{register, Registration};
use crate::scene::tracked::{part_openings, tracked, world_poses, Tracked};
use crate::scene::Scene;
use crate::sim::SimRun;
use crate::split::{split_velocity, Segments, VelocityParams};
use crate::task::extract::{extract_with, Extracted};
use crate::task::part_track::{hinge_from_poses, slide_from_poses, TrackedParts};
use crate::validate::observed::{observe_contacts, ObservedContacts};
use crate::validate::{expected_from_events, validate, Verdict};
use serde::Serialize;
use std::path::Path;

pub mod video;

/// The stages of the chain.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Stage {
    /// Reading the demonstration and preparing the scene.
    Input,
    /// Splitting at minima of hand speed.
    Split,
    /// Describing the segments.
    Describe,
    /// Matching instructions to descriptions.
    Match,
    /// Building the task model.
    Task,
    /// Reading the demonstration's contact states from its observation.
    Observe,
    /// Simulating and validating.
    Sim,
}

/// What a failed chain says of its input: the exit code a command gives for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The task was learned, simulated, and passed validation (exit 0).
    Pass,
    /// The task was learned but failed validation (exit 1).
    Failed,
    /// The input is bad: a file, its values or the scene (exit 2).
    BadInput,
    /// The input is sound but no task could be learned from it (exit 3).
    NoTask,
}

impl Outcome {
    /// The process exit code of this outcome.
    pub const fn exit_code(self) -> u8 {
        match self {
            Outcome::Pass => 0,
            Outcome::Failed => 1,
            Outcome::BadInput => 2,
            Outcome::NoTask => 3,
        }
    }
}

impl Stage {
    /// The stage's name.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Input => "input",
            Stage::Split => "split",
            Stage::Describe => "describe",
            Stage::Match => "match",
            Stage::Task => "task",
            Stage::Observe => "observe",
            Stage::Sim => "sim",
        }
    }

    /// What a failure at this stage means: bad input before the chain starts, no task
    /// learned in the understanding stages, a failed validation in the simulation.
    pub fn outcome(self) -> Outcome {
        match self {
            Stage::Input => Outcome::BadInput,
            Stage::Split | Stage::Describe | Stage::Match | Stage::Task | Stage::Observe => {
                Outcome::NoTask
            }
            Stage::Sim => Outcome::Failed,
        }
    }
}

/// A stage that could not produce its artifact.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", stage.name())]
pub struct ChainError {
    /// The stage.
    pub stage: Stage,
    /// What went wrong.
    pub message: String,
}

fn err(stage: Stage, e: impl std::fmt::Display) -> ChainError {
    ChainError {
        stage,
        message: e.to_string(),
    }
}

/// Every artifact of one run of the chain.
#[derive(Debug)]
pub struct ChainOutput {
    /// The segments.
    pub segments: Segments,
    /// One description per segment.
    pub descriptions: Vec<Description>,
    /// Instructions matched to segments.
    pub matched: MatchedSections,
    /// The task model and its articulation fits.
    pub extracted: Extracted,
    /// The demonstration's contact events as its observation shows them.
    pub observed: ObservedContacts,
    /// The simulation run.
    pub run: SimRun,
    /// The verdict.
    pub verdict: Verdict,
}

/// The map from a recording's frame into the world: none where it is already in the world,
/// else its calibrated camera (or the scene's).
pub fn frame_to_world(obs: &Observation, scene: &Scene) -> Result<Option<Iso3>, ChainError> {
    match obs.metadata.reference {
        Reference::World => Ok(None),
        Reference::Camera => camera_to_world(obs, scene)
            .map(Some)
            .map_err(|e| err(Stage::Input, e)),
    }
}

/// The scene of a demonstration: the scene file with its objects placed where the
/// recording's object tracks observed them ([`register`]).
pub fn scene_for(obs: &Observation, scene_path: &Path) -> Result<Scene, ChainError> {
    scene_registered(obs, scene_path).map(|(s, _)| s)
}

/// Like [`scene_for`], also saying how each object was placed.
pub fn scene_registered(
    obs: &Observation,
    scene_path: &Path,
) -> Result<(Scene, Registration), ChainError> {
    let scene = Scene::load(scene_path).map_err(|e| err(Stage::Input, e))?;
    registered(obs, scene)
}

/// Places a loaded scene's objects where the recording observed them, and refines the
/// recording's camera calibration by what stands upright in it.
pub fn registered(
    obs: &Observation,
    mut scene: Scene,
) -> Result<(Scene, Registration), ChainError> {
    // From the recording's own calibration, not a refinement made for another recording.
    scene.recording_camera = None;
    let to_world = frame_to_world(obs, &scene)?;
    let mut reg = register(&mut scene, obs, to_world).map_err(|e| err(Stage::Input, e))?;
    reg.camera = match obs.metadata.reference {
        Reference::World => "world frame",
        Reference::Camera
            if obs
                .metadata
                .extra
                .contains_key(crate::demo::CALIBRATION_KEY) =>
        {
            "the recording's calibration"
        }
        Reference::Camera => match obs.metadata.floor_estimate() {
            Some(_) => "the scene's camera levelled by the floor plane from the feet (the recording has no calibration)",
            None => "the scene's camera (the recording has no calibration)",
        },
    }
    .to_owned();
    Ok((scene, reg))
}

/// The demonstration's observed contact events and its expected contact-state sequence; an
/// error where the recording tracks nothing that shows a contact state.
pub fn observed_states(
    obs: &Observation,
    scene: &Scene,
) -> Result<(ObservedContacts, Vec<crate::sim::contacts::ContactState>), ChainError> {
    if obs.objects.is_empty() {
        return Err(err(
            Stage::Observe,
            "the recording tracks no objects, so the demonstration's contact states are not observed and no task can be checked",
        ));
    }
    let observed = observe_contacts(obs, scene, frame_to_world(obs, scene)?);
    let expected = expected_from_events(
        &observed.contact_events,
        &observed.articulation_events,
        scene,
        recording_start(obs),
    );
    Ok((observed, expected))
}

/// The recording's first instant: its first hand or object sample.
pub fn recording_start(obs: &Observation) -> Option<crate::demo::TimeNs> {
    let hands = obs.time_range().map(|r| r.0);
    let objects = obs
        .objects
        .iter()
        .filter_map(|o| o.poses.first().map(|p| p.t_ns));
    hands.into_iter().chain(objects).min()
}

/// Simulates a task and judges it against the contact states the recording shows.
pub fn validate_observed(
    obs: &Observation,
    scene: &Scene,
    task: &crate::task::TaskModel,
) -> Result<(SimRun, Verdict), ChainError> {
    let (_, expected) = observed_states(obs, scene)?;
    validate(scene, task, &expected).map_err(|e| err(Stage::Sim, e))
}

/// The task model from the understood demonstration, with the hinges of the parts the
/// recording tracks ([`tracked_parts`]), how far their tracks show them moved, and where the
/// hands held on ([`observed_states`]).
pub fn learn_task(
    obs: &Observation,
    scene: &Scene,
    name: &str,
    understood: (
        &Segments,
        &[Description],
        &MatchedSections,
        &[crate::demo::PathPoint],
    ),
) -> Result<Extracted, ChainError> {
    let seen = observed_states(obs, scene).ok();
    learn_task_seen(obs, scene, name, understood, seen.as_ref().map(|s| &s.0))
}

/// [`learn_task`] with the recording's observed contacts given (none where it tracks no
/// objects).
fn learn_task_seen(
    obs: &Observation,
    scene: &Scene,
    name: &str,
    (segments, descriptions, matched, path): (
        &Segments,
        &[Description],
        &MatchedSections,
        &[crate::demo::PathPoint],
    ),
    observed: Option<&ObservedContacts>,
) -> Result<Extracted, ChainError> {
    let mut parts = tracked_parts(obs, scene)?;
    if let Some(o) = observed {
        parts.held = o.hand_spans();
    }
    let openings = part_openings(obs, scene, frame_to_world(obs, scene)?);
    extract_with(
        name,
        matched,
        descriptions,
        &segments.segments,
        path,
        scene,
        (&parts, &openings),
    )
    .map_err(|e| err(Stage::Task, e))
}

/// What the tracks of the scene's articulated parts show: the hinges of those that turned
/// and the slides of those that moved without turning, from the tracks in the world (as
/// registration refined the camera).
pub fn tracked_parts(obs: &Observation, scene: &Scene) -> Result<TrackedParts, ChainError> {
    let to_world = frame_to_world(obs, scene)?;
    let mut out = TrackedParts::default();
    for a in &scene.config.articulations {
        let Some(track) = world_poses(obs, &a.name, to_world) else {
            continue;
        };
        let poses: Vec<Iso3> = track.into_iter().map(|(_, p)| p).collect();
        if let Some(h) = hinge_from_poses(&poses) {
            out.hinges.insert(a.name.clone(), h);
        } else if let Some(s) = slide_from_poses(&poses) {
            out.slides.insert(a.name.clone(), s);
        }
    }
    Ok(out)
}

/// The matcher the chain uses: the embedded word vectors and the default coefficients.
pub fn default_matcher() -> Matcher<'static> {
    let wmd = Wmd::new(
        Embeddings::embedded(),
        Tokenizer::default(),
        WmdOptions::default(),
    );
    Matcher::new(wmd, MatchParams::default())
}

/// The artifacts up to the matched sections: segments, descriptions, matched sections and
/// the world-frame hand path.
pub type Understood = (
    Segments,
    Vec<Description>,
    MatchedSections,
    Vec<crate::demo::PathPoint>,
);

/// What a describer sees of a recording: the task hand's path in the world and what its
/// object tracks show.
pub fn seen(
    obs: &Observation,
    scene: &Scene,
) -> Result<(Vec<crate::demo::PathPoint>, Tracked), ChainError> {
    let path = hand_path_world(obs, scene).map_err(|e| err(Stage::Describe, e))?;
    let seen = tracked(obs, scene, frame_to_world(obs, scene)?);
    Ok((path, seen))
}

/// Splits, describes (kinematic describer) and matches: the artifacts up to the matched
/// sections.
pub fn understand(
    demo: &Observation,
    scene: &Scene,
    matcher: &Matcher,
) -> Result<Understood, ChainError> {
    understand_with(demo, scene, matcher, &KinematicDescriber::default())
}

/// Splits, describes with `describer` and matches.
pub fn understand_with(
    demo: &Observation,
    scene: &Scene,
    matcher: &Matcher,
    describer: &dyn Describer,
) -> Result<Understood, ChainError> {
    matcher
        .check_instructions(&demo.instructions)
        .map_err(|e| err(Stage::Input, e))?;
    let segments =
        split_velocity(demo, &VelocityParams::default()).map_err(|e| err(Stage::Split, e))?;
    let (path, parts) = seen(demo, scene)?;
    let descriptions = describer
        .describe_seen(&path, &parts, &segments.segments, scene)
        .map_err(|e| err(Stage::Describe, e))?;
    if demo.instructions.is_empty() {
        let acts = descriptions
            .iter()
            .filter(|d| !d.text.eq_ignore_ascii_case(crate::demo::NOTHING))
            .count();
        return Err(err(
            Stage::Match,
            format!(
                "the recording has no instructions to match its {} segments to ({acts} of them described as more than nothing)",
                segments.segments.len()
            ),
        ));
    }
    if demo.objects.is_empty() {
        return Err(err(
            Stage::Observe,
            format!(
                "the recording tracks no objects, so where they stood and which contacts the {} segments made are not observed",
                segments.segments.len()
            ),
        ));
    }
    let texts: Vec<String> = descriptions.iter().map(|d| d.text.clone()).collect();
    let matched = matcher
        .match_segments(&demo.instructions, &texts, &segments.segments)
        .map_err(|e| err(Stage::Match, e))?;
    Ok((segments, descriptions, matched, path))
}

/// Runs the whole chain on a demonstration in its scene (kinematic describer).
pub fn run_chain(
    demo: &Observation,
    scene: &Scene,
    name: &str,
    matcher: &Matcher,
) -> Result<ChainOutput, ChainError> {
    run_chain_with(demo, scene, name, matcher, &KinematicDescriber::default())
}

/// Runs the whole chain on a demonstration in its scene, describing with `describer`.
pub fn run_chain_with(
    demo: &Observation,
    scene: &Scene,
    name: &str,
    matcher: &Matcher,
    describer: &dyn Describer,
) -> Result<ChainOutput, ChainError> {
    let (segments, descriptions, matched, path) = understand_with(demo, scene, matcher, describer)?;
    // Observed once, for the task (where the hands held on) and for the verdict; a task that
    // cannot be learned is the error to report first.
    let seen = observed_states(demo, scene);
    let extracted = learn_task_seen(
        demo,
        scene,
        name,
        (&segments, &descriptions, &matched, &path),
        seen.as_ref().ok().map(|s| &s.0),
    )?;
    let (observed, expected) = seen?;
    let (run, verdict) =
        validate(scene, &extracted.task, &expected).map_err(|e| err(Stage::Sim, e))?;
    Ok(ChainOutput {
        segments,
        descriptions,
        matched,
        extracted,
        observed,
        run,
        verdict,
    })
}
