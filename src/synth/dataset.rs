//! Datasets of synthetic demonstrations: varied tasks, layouts, speeds, noise, unintended
//! actions and phrasings, with a manifest of every demonstration's variation parameters.

use super::demonstrator::{generate, SynthError, SynthParams};
use super::noise::{observe, NoiseProfile};
use super::reaches::Noise;
use super::script::{Action, Roles, Script};
use crate::geom::Pose;
use crate::scene::Scene;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Placements that differ from the scene file, by object name.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
pub struct Layout {
    /// Object name to its placement in the world.
    pub poses: BTreeMap<String, Pose>,
}

impl Layout {
    /// Applies the placements to a loaded scene (an unknown object is an error).
    pub fn apply(&self, scene: &mut Scene) -> Result<(), SynthError> {
        for (name, pose) in &self.poses {
            let Some(i) = scene.objects.iter().position(|o| &o.config.name == name) else {
                return Err(SynthError::Scene(format!(
                    "has no object '{name}' to place"
                )));
            };
            scene.objects[i].config.pose = *pose;
            if let Some(c) = scene.config.objects.iter_mut().find(|o| &o.name == name) {
                c.pose = *pose;
            }
        }
        Ok(())
    }

    /// The true layout recorded in a demonstration's truth, if any.
    pub fn from_truth(truth: &crate::demo::Truth) -> Option<Layout> {
        serde_json::from_str(truth.layout()?).ok()
    }
}

/// One demonstration of a dataset and how it was drawn.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ManifestEntry {
    /// File name inside the dataset folder.
    pub file: String,
    /// Which task (a built-in script name).
    pub task: String,
    /// The actions, unintended ones included.
    pub script: Script,
    /// Demonstrator parameters (seed, speed, noise, overlap).
    pub params: SynthParams,
    /// Object placements.
    pub layout: Layout,
    /// The unintended actions inserted, in order.
    pub unintended: Vec<String>,
    /// The sensor noise profile of the observation, where one was applied.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseProfile>,
    /// What the demonstrator said.
    pub instructions: Vec<String>,
    /// Duration in seconds.
    pub duration_s: f64,
}

/// The manifest of a dataset.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Manifest {
    /// The scene the demonstrations were made in.
    pub scene: PathBuf,
    /// Dataset seed.
    pub seed: u64,
    /// The demonstrations.
    pub demos: Vec<ManifestEntry>,
}

/// Draws the variation of demonstration `index` of a dataset with seed `seed`.
pub fn draw(
    scene: &Scene,
    seed: u64,
    index: usize,
) -> Result<(Script, SynthParams, Layout, Vec<String>), SynthError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index as u64 + 1);
    let task = match rng.random_range(0..10) {
        0..=3 => "heat-cup",
        4..=5 => "take-out",
        6..=7 => "open-close",
        _ => "move-cup",
    };
    let roles = Roles::of(scene).map_err(|why| SynthError::Scene(why.to_string()))?;
    let mut script = Script::builtin_with(task, &roles)
        .ok_or_else(|| SynthError::Parameter(format!("no built-in script {task}")))?;
    // Layout: the articulated object within reach, the free object on the table (inside the
    // articulated object for take-out).
    let mut layout = Layout::default();
    let container = scene
        .articulation(&roles.articulation)
        .map(|a| a.object.clone())
        .unwrap_or_default();
    if let Some(c) = scene.object(&container) {
        let p = c.config.pose;
        layout.poses.insert(
            container.clone(),
            Pose::new(
                [
                    p.position[0] + rng.random_range(-0.04..0.04),
                    p.position[1] + rng.random_range(-0.05..0.05),
                    p.position[2],
                ],
                [0.0, 0.0, p.rpy[2] + rng.random_range(-0.12..0.12)],
            ),
        );
    }
    if let Some(object) = scene.object(&roles.object) {
        let p = object.config.pose;
        let yaw = p.rpy[2] + rng.random_range(-0.2..0.2);
        let pos = if task == "take-out" {
            // In the middle of the surface inside, with the container where the layout has it.
            let mut placed = scene.clone();
            layout.apply(&mut placed)?;
            let (top, _) = crate::scene::surface_top_at_zero(&placed, &roles.inside)
                .ok_or_else(|| SynthError::Scene(format!("has no top for {}", roles.inside)))?;
            let half = crate::scene::half_height(scene, &roles.object).unwrap_or(0.0);
            [top.x, top.y, top.z + half]
        } else {
            [
                p.position[0] + rng.random_range(-0.05..0.05),
                p.position[1] + rng.random_range(-0.06..0.04),
                p.position[2],
            ]
        };
        layout
            .poses
            .insert(roles.object.clone(), Pose::new(pos, [0.0, 0.0, yaw]));
    }
    // Unintended actions: none to two, where a free hand can make them.
    let count = match rng.random_range(0..10) {
        0..=3 => 0,
        4..=7 => 1,
        _ => 2,
    };
    let mut unintended = Vec::new();
    for _ in 0..count {
        let holding_at = |actions: &[Action], k: usize| {
            let mut held = false;
            for a in &actions[..k] {
                match a {
                    Action::Pick { .. } => held = true,
                    Action::Place { .. } => held = false,
                    _ => {}
                }
            }
            held
        };
        let k = rng.random_range(1..=script.actions.len());
        let held = holding_at(&script.actions, k);
        let action = match rng.random_range(0..3) {
            0 => Action::Pause { seconds: None },
            1 => Action::Drift,
            _ if !held => Action::Touch {
                surface: roles.table.clone(),
            },
            _ => Action::Pause { seconds: None },
        };
        unintended.push(action.label());
        script.actions.insert(k, action);
    }
    let params = SynthParams {
        seed: rng.random(),
        rate_hz: 30.0,
        noise: Noise {
            position_sigma_m: rng.random_range(0.003..0.007),
            ..Noise::default()
        },
        speed: rng.random_range(0.8..1.25),
        overlap: rng.random_range(0.1..0.35),
    };
    Ok((script, params, layout, unintended))
}

/// Generates demonstration `index` of a dataset: its manifest entry and the demonstration.
pub fn generate_one(
    scene: &Scene,
    seed: u64,
    index: usize,
) -> Result<(ManifestEntry, crate::demo::Demonstration), SynthError> {
    generate_one_with(scene, seed, index, None)
}

/// Like [`generate_one`], with the observation degraded by a sensor noise profile (in place
/// of the drawn hand jitter) where one is given.
pub fn generate_one_with(
    scene: &Scene,
    seed: u64,
    index: usize,
    noise: Option<NoiseProfile>,
) -> Result<(ManifestEntry, crate::demo::Demonstration), SynthError> {
    let (script, mut params, layout, unintended) = draw(scene, seed, index)?;
    if noise.is_some() {
        params.noise = Noise::NONE;
    }
    let mut placed = scene.clone();
    layout.apply(&mut placed)?;
    let mut demo = generate(&placed, &script, &params)?;
    if let Some(p) = noise {
        observe(&mut demo, p, params.seed);
    }
    if let Some(truth) = &mut demo.truth {
        truth
            .keys
            .insert("layout".into(), crate::io::json_text(&layout));
    }
    let entry = ManifestEntry {
        file: format!("demo-{index:04}.mcap"),
        task: script.name.clone(),
        instructions: demo.instructions.clone(),
        duration_s: demo.duration_s(),
        script,
        params,
        layout,
        unintended,
        noise,
    };
    Ok((entry, demo))
}

/// Errors writing a dataset.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// A demonstration could not be generated.
    #[error("demonstration {index}: {source}")]
    Synth {
        /// Its index.
        index: usize,
        /// Why.
        source: SynthError,
    },
    /// A file could not be written.
    #[error(transparent)]
    Write(#[from] crate::demo::DemoError),
    /// The manifest could not be written.
    #[error(transparent)]
    Manifest(#[from] crate::io::WriteError),
}

/// What a dataset holds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DatasetSpec {
    /// How many demonstrations.
    pub n: usize,
    /// The dataset seed.
    pub seed: u64,
    /// The sensor noise profile of their observation, if any.
    pub noise: Option<NoiseProfile>,
}

/// Generates a dataset's demonstrations into `dir` on `threads` threads, then writes
/// `manifest.json`.
/// `progress` is called once per finished demonstration.
pub fn generate_dataset(
    scene: &Scene,
    scene_path: &Path,
    spec: DatasetSpec,
    dir: &Path,
    threads: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Manifest, DatasetError> {
    let DatasetSpec { n, seed, noise } = spec;
    std::fs::create_dir_all(dir).map_err(|source| crate::demo::DemoError::Io {
        path: dir.to_owned(),
        source,
    })?;
    let threads = threads.clamp(1, 64);
    let results: Vec<Result<ManifestEntry, DatasetError>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|w| {
                s.spawn(move || {
                    let mut out = Vec::new();
                    for index in (w..n).step_by(threads) {
                        let r = generate_one_with(scene, seed, index, noise)
                            .map_err(|source| DatasetError::Synth { index, source })
                            .and_then(|(entry, demo)| {
                                crate::demo::mcap::write(
                                    &demo,
                                    &dir.join(&entry.file),
                                    &Default::default(),
                                )?;
                                Ok(entry)
                            });
                        progress();
                        out.push((index, r));
                    }
                    out
                })
            })
            .collect();
        let mut all: Vec<(usize, Result<ManifestEntry, DatasetError>)> = handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect();
        all.sort_by_key(|(i, _)| *i);
        all.into_iter().map(|(_, r)| r).collect()
    });
    let demos = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let manifest = Manifest {
        scene: scene_path.to_owned(),
        seed,
        demos,
    };
    let text = crate::io::json_pretty(&manifest);
    crate::io::write_bytes_atomic(&dir.join("manifest.json"), &text)?;
    Ok(manifest)
}
