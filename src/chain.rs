//! The whole chain on one demonstration: split, describe, match, extract the task, simulate
//! and validate, keeping every artifact and, on failure, the stage that failed.

use crate::demo::Demonstration;
use crate::describe::{hand_path_world, Describer, Description, KinematicDescriber};
use crate::language::{Embeddings, Tokenizer, Wmd, WmdOptions};
use crate::matching::{MatchParams, MatchedSections, Matcher};
use crate::scene::Scene;
use crate::sim::SimRun;
use crate::split::{split_velocity, Segments, VelocityParams};
use crate::task::extract::{extract, Extracted};
use crate::validate::{validate, Verdict};
use serde::Serialize;
use std::path::Path;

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
    /// Simulating and validating.
    Sim,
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
            Stage::Sim => "sim",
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
    /// The simulation run.
    pub run: SimRun,
    /// The verdict.
    pub verdict: Verdict,
}

/// The scene of a demonstration: the scene file with the recording's object layout
/// (`metadata.extra["layout"]`) applied.
pub fn scene_for(demo: &Demonstration, scene_path: &Path) -> Result<Scene, ChainError> {
    let mut scene = Scene::load(scene_path).map_err(|e| err(Stage::Input, e))?;
    if let Some(text) = demo.metadata.extra.get("layout") {
        let layout: crate::synth::dataset::Layout = serde_json::from_str(text).map_err(|e| {
            err(
                Stage::Input,
                format!("metadata layout is not a layout: {e}"),
            )
        })?;
        layout.apply(&mut scene).map_err(|e| err(Stage::Input, e))?;
    }
    Ok(scene)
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
    Vec<crate::task::articulation::PathPoint>,
);

/// Splits, describes (kinematic describer) and matches: the artifacts up to the matched
/// sections.
pub fn understand(
    demo: &Demonstration,
    scene: &Scene,
    matcher: &Matcher,
) -> Result<Understood, ChainError> {
    understand_with(demo, scene, matcher, &KinematicDescriber::default())
}

/// Splits, describes with `describer` and matches.
pub fn understand_with(
    demo: &Demonstration,
    scene: &Scene,
    matcher: &Matcher,
    describer: &dyn Describer,
) -> Result<Understood, ChainError> {
    if demo.instructions.is_empty() {
        return Err(err(Stage::Input, "the demonstration has no instructions"));
    }
    let segments =
        split_velocity(demo, &VelocityParams::default()).map_err(|e| err(Stage::Split, e))?;
    let path = hand_path_world(demo, scene).map_err(|e| err(Stage::Describe, e))?;
    let descriptions = describer
        .describe(&path, &segments.segments, scene)
        .map_err(|e| err(Stage::Describe, e))?;
    let texts: Vec<String> = descriptions.iter().map(|d| d.text.clone()).collect();
    let matched = matcher
        .match_segments(&demo.instructions, &texts, &segments.segments)
        .map_err(|e| err(Stage::Match, e))?;
    Ok((segments, descriptions, matched, path))
}

/// Runs the whole chain on a demonstration in its scene (kinematic describer).
pub fn run_chain(
    demo: &Demonstration,
    scene: &Scene,
    name: &str,
    matcher: &Matcher,
) -> Result<ChainOutput, ChainError> {
    run_chain_with(demo, scene, name, matcher, &KinematicDescriber::default())
}

/// Runs the whole chain on a demonstration in its scene, describing with `describer`.
pub fn run_chain_with(
    demo: &Demonstration,
    scene: &Scene,
    name: &str,
    matcher: &Matcher,
    describer: &dyn Describer,
) -> Result<ChainOutput, ChainError> {
    let (segments, descriptions, matched, path) = understand_with(demo, scene, matcher, describer)?;
    let extracted = extract(
        name,
        &matched,
        &descriptions,
        &segments.segments,
        &path,
        scene,
    )
    .map_err(|e| err(Stage::Task, e))?;
    let (run, verdict) = validate(scene, &extracted.task, demo.ground_truth.as_ref())
        .map_err(|e| err(Stage::Sim, e))?;
    Ok(ChainOutput {
        segments,
        descriptions,
        matched,
        extracted,
        run,
        verdict,
    })
}
