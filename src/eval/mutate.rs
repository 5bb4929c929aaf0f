//! How sensitive the validation is: a learned task that passes is changed on purpose (its hinge
//! moved or tilted, its radius wrong, steps swapped or dropped, the wrong object, a release
//! before the place), simulated again, and judged against the same observed contact states. A
//! change the verdict does not catch is a false pass.

use crate::chain::{default_matcher, run_chain, scene_registered, ChainError, Stage};
use crate::demo::Observation;
use crate::scene::Scene;
use crate::sim::contacts::ContactState;
use crate::task::{Action, Joint, Step, TaskModel};
use crate::validate::{expected_from_events, validate};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::glamx::{DQuat, DVec3};
use serde::Serialize;
use std::path::Path;

/// Hinge point moves tried (cm), perpendicular to the axis.
pub const HINGE_MOVES_CM: [f64; 6] = [1.0, 2.0, 3.0, 5.0, 10.0, 15.0];
/// Axis tilts tried (degrees).
pub const AXIS_TILTS_DEG: [f64; 5] = [2.0, 5.0, 10.0, 20.0, 30.0];
/// Radius errors tried (percent, either sign).
pub const RADIUS_ERRORS_PCT: [f64; 3] = [10.0, 20.0, 30.0];

/// One way to change a learned task.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", content = "magnitude", rename_all = "snake_case")]
pub enum Mutation {
    /// Every hinge's point moved this far (cm) in a random direction across its axis.
    HingeMoved(f64),
    /// Every hinge's axis tilted by this angle (degrees) about a random axis across it.
    AxisTilted(f64),
    /// Every hinge's radius too long or too short by this fraction (percent).
    RadiusWrong(f64),
    /// Two consecutive steps that change contacts, in the other order.
    StepsSwapped,
    /// A step that changes contacts, left out.
    StepDropped,
    /// A grasp of another of the scene's graspable things.
    WrongObject,
    /// The object let go before it is set on its surface.
    ReleaseBeforePlace,
}

impl Mutation {
    /// Every mutation tried, in the order they are reported.
    pub fn all() -> Vec<Mutation> {
        let mut out: Vec<Mutation> = HINGE_MOVES_CM.map(Mutation::HingeMoved).to_vec();
        out.extend(AXIS_TILTS_DEG.map(Mutation::AxisTilted));
        out.extend(RADIUS_ERRORS_PCT.map(Mutation::RadiusWrong));
        out.extend([
            Mutation::StepsSwapped,
            Mutation::StepDropped,
            Mutation::WrongObject,
            Mutation::ReleaseBeforePlace,
        ]);
        out
    }

    /// The mutation's name.
    pub fn name(&self) -> &'static str {
        match self {
            Mutation::HingeMoved(_) => "hinge_moved",
            Mutation::AxisTilted(_) => "axis_tilted",
            Mutation::RadiusWrong(_) => "radius_wrong",
            Mutation::StepsSwapped => "steps_swapped",
            Mutation::StepDropped => "step_dropped",
            Mutation::WrongObject => "wrong_object",
            Mutation::ReleaseBeforePlace => "release_before_place",
        }
    }

    /// Its size where it has one (cm, degrees or percent).
    pub fn magnitude(&self) -> Option<f64> {
        match *self {
            Mutation::HingeMoved(x) | Mutation::AxisTilted(x) | Mutation::RadiusWrong(x) => Some(x),
            _ => None,
        }
    }

    /// The unit of its size.
    pub fn unit(&self) -> &'static str {
        match self {
            Mutation::HingeMoved(_) => "cm",
            Mutation::AxisTilted(_) => "deg",
            Mutation::RadiusWrong(_) => "%",
            _ => "",
        }
    }

    /// The task changed this way and the change in words, or None where the task has nothing
    /// to change (no hinge, no put, one graspable thing). `rng` picks the direction, the steps
    /// or the object.
    pub fn apply(
        &self,
        task: &TaskModel,
        scene: &Scene,
        rng: &mut ChaCha8Rng,
    ) -> Option<(TaskModel, String)> {
        let mut t = task.clone();
        let what = |ok: bool, text: String| ok.then_some(text);
        let changed = match *self {
            Mutation::HingeMoved(cm) => {
                let dir = random_unit(rng);
                let moved = each_hinge(&mut t, |axis, point, _| {
                    let across = (dir - *axis * dir.dot(*axis)).normalize_or_zero();
                    *point += across * (cm / 100.0);
                });
                what(moved, format!("hinge point moved {cm} cm"))
            }
            Mutation::AxisTilted(deg) => {
                let dir = random_unit(rng);
                let tilted = each_hinge(&mut t, |axis, _, _| {
                    let across = (dir - *axis * dir.dot(*axis)).normalize_or_zero();
                    *axis = DQuat::from_axis_angle(across, deg.to_radians()) * *axis;
                });
                what(tilted, format!("hinge axis tilted {deg} degrees"))
            }
            Mutation::RadiusWrong(pct) => {
                let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                let scaled = each_hinge(&mut t, |_, _, radius| *radius *= 1.0 + sign * pct / 100.0);
                what(scaled, format!("hinge radius {:+} %", sign * pct))
            }
            Mutation::StepsSwapped => swap_contact_steps(&mut t, rng),
            Mutation::StepDropped => drop_contact_step(&mut t, rng),
            Mutation::WrongObject => wrong_object(&mut t, scene, rng),
            Mutation::ReleaseBeforePlace => release_before_place(&mut t),
        };
        changed.map(|text| (t, text))
    }
}

/// A uniformly random unit vector.
fn random_unit(rng: &mut ChaCha8Rng) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.length();
        if n > 0.1 && n <= 1.0 {
            return v / n;
        }
    }
}

/// Applies `f` to every revolute joint of the task (axis, point, radius); false where it has
/// none.
fn each_hinge(t: &mut TaskModel, mut f: impl FnMut(&mut DVec3, &mut DVec3, &mut f64)) -> bool {
    let mut any = false;
    for s in &mut t.steps {
        if let Some(Joint::Revolute {
            axis,
            point,
            radius,
            ..
        }) = &mut s.joint
        {
            let (mut a, mut p) = (DVec3::from_array(*axis), DVec3::from_array(*point));
            f(&mut a, &mut p, radius);
            *axis = a.to_array();
            *point = p.to_array();
            any = true;
        }
    }
    any
}

/// Steps that change a contact state (all but the free and carrying moves).
fn changes_contacts(s: &Step) -> bool {
    !matches!(s.action, Action::MoveHand | Action::MoveObject)
}

fn contact_steps(t: &TaskModel) -> Vec<usize> {
    (0..t.steps.len())
        .filter(|&i| changes_contacts(&t.steps[i]))
        .collect()
}

/// Step `i` in words, numbered from 0 as the simulation numbers them.
fn label(t: &TaskModel, i: usize) -> String {
    let s = &t.steps[i];
    match &s.object {
        Some(o) => format!("step {i} ({} {o})", s.action.name()),
        None => format!("step {i} ({})", s.action.name()),
    }
}

fn swap_contact_steps(t: &mut TaskModel, rng: &mut ChaCha8Rng) -> Option<String> {
    let idx = contact_steps(t);
    let pairs: Vec<(usize, usize)> = idx
        .windows(2)
        .map(|w| (w[0], w[1]))
        .filter(|&(a, b)| t.steps[a].action != t.steps[b].action)
        .collect();
    if pairs.is_empty() {
        return None;
    }
    let (a, b) = pairs[rng.random_range(0..pairs.len())];
    let text = format!("{} and {} swapped", label(t, a), label(t, b));
    t.steps.swap(a, b);
    Some(text)
}

fn drop_contact_step(t: &mut TaskModel, rng: &mut ChaCha8Rng) -> Option<String> {
    let idx = contact_steps(t);
    if idx.is_empty() {
        return None;
    }
    let i = idx[rng.random_range(0..idx.len())];
    let text = format!("{} dropped", label(t, i));
    t.steps.remove(i);
    Some(text)
}

fn wrong_object(t: &mut TaskModel, scene: &Scene, rng: &mut ChaCha8Rng) -> Option<String> {
    let grasps: Vec<usize> = (0..t.steps.len())
        .filter(|&i| t.steps[i].action == Action::GraspObject)
        .collect();
    if grasps.is_empty() {
        return None;
    }
    let i = grasps[rng.random_range(0..grasps.len())];
    let others: Vec<&str> = scene
        .config
        .grasps
        .iter()
        .map(|g| g.name.as_str())
        .filter(|&n| Some(n) != t.steps[i].object.as_deref())
        .collect();
    if others.is_empty() {
        return None;
    }
    let other = others[rng.random_range(0..others.len())].to_owned();
    let text = format!("{} grasps {other} instead", label(t, i));
    t.steps[i].object = Some(other);
    Some(text)
}

fn release_before_place(t: &mut TaskModel) -> Option<String> {
    let at = (1..t.steps.len()).find(|&i| {
        t.steps[i].action == Action::ReleaseObject && t.steps[i - 1].action == Action::AttachToPlane
    });
    let i = at?;
    let text = format!("{} before {}", label(t, i), label(t, i - 1));
    t.steps.swap(i - 1, i);
    Some(text)
}

/// How a changed task fared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The verdict failed: caught.
    Failed,
    /// The simulation refused the task (a step it cannot start, a divergence): caught.
    Refused,
    /// The verdict passed: a false pass.
    Passed,
}

/// One changed task and its outcome.
#[derive(Clone, Debug, Serialize)]
pub struct Trial {
    /// The change.
    pub mutation: Mutation,
    /// The change in words (which steps, which object).
    pub change: String,
    /// What the validation made of it.
    pub outcome: Outcome,
}

/// Every mutation of a passing task, each simulated and judged against `expected`; `seed`
/// makes the random choices.
pub fn trials(task: &TaskModel, scene: &Scene, expected: &[ContactState], seed: u64) -> Vec<Trial> {
    Mutation::all()
        .into_iter()
        .enumerate()
        .filter_map(|(k, m)| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(k as u64 + 1);
            let (changed, change) = m.apply(task, scene, &mut rng)?;
            let outcome = match validate(scene, &changed, expected) {
                Ok((_, v)) if v.pass => Outcome::Passed,
                Ok(_) => Outcome::Failed,
                Err(_) => Outcome::Refused,
            };
            Some(Trial {
                mutation: m,
                change,
                outcome,
            })
        })
        .collect()
}

/// The trials of one mutation over many demonstrations.
#[derive(Clone, Debug, Serialize)]
pub struct Tally {
    /// The mutation.
    pub mutation: Mutation,
    /// Demonstrations it applied to.
    pub trials: usize,
    /// Caught by a failed verdict.
    pub failed: usize,
    /// Caught by the simulation refusing the task.
    pub refused: usize,
    /// Caught, of the trials (1 where there were none).
    pub caught_rate: f64,
}

/// Counts the outcomes per mutation, in [`Mutation::all`]'s order.
pub fn tally(all: &[Trial]) -> Vec<Tally> {
    Mutation::all()
        .into_iter()
        .map(|m| {
            let of: Vec<&Trial> = all.iter().filter(|t| t.mutation == m).collect();
            let count = |o: Outcome| of.iter().filter(|t| t.outcome == o).count();
            let (failed, refused) = (count(Outcome::Failed), count(Outcome::Refused));
            Tally {
                mutation: m,
                trials: of.len(),
                failed,
                refused,
                caught_rate: if of.is_empty() {
                    1.0
                } else {
                    (failed + refused) as f64 / of.len() as f64
                },
            }
        })
        .collect()
}

/// The trials on one demonstration: None where the chain does not pass on it (a task that
/// fails as learned has nothing to show by failing changed); an error where the input is bad.
pub fn mutate_demo(
    obs: &Observation,
    scene_path: &Path,
    seed: u64,
) -> Result<Option<Vec<Trial>>, ChainError> {
    let (scene, _) = scene_registered(obs, scene_path)?;
    let out = match run_chain(obs, &scene, "mutate", &default_matcher()) {
        Ok(out) => out,
        Err(e) if matches!(e.stage, Stage::Input) => return Err(e),
        Err(_) => return Ok(None),
    };
    if !out.verdict.pass {
        return Ok(None);
    }
    let expected = expected_from_events(
        &out.observed.contact_events,
        &out.observed.articulation_events,
        &scene,
        crate::chain::recording_start(obs),
    );
    Ok(Some(trials(&out.extracted.task, &scene, &expected, seed)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave")).unwrap()
    }

    fn task() -> TaskModel {
        TaskModel::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave/tasks/heat-cup.json"),
        )
        .unwrap()
    }

    fn hinges(t: &TaskModel) -> Vec<(DVec3, DVec3, f64)> {
        t.steps
            .iter()
            .filter_map(|s| match s.joint {
                Some(Joint::Revolute {
                    axis,
                    point,
                    radius,
                    ..
                }) => Some((DVec3::from_array(axis), DVec3::from_array(point), radius)),
                _ => None,
            })
            .collect()
    }

    fn apply(m: Mutation, seed: u64) -> (TaskModel, String) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        m.apply(&task(), &scene(), &mut rng).unwrap()
    }

    #[test]
    fn a_moved_hinge_is_that_far_from_the_old_axis() {
        for seed in 0..20 {
            let (t, _) = apply(Mutation::HingeMoved(5.0), seed);
            for ((a0, p0, r0), (a1, p1, r1)) in hinges(&task()).into_iter().zip(hinges(&t)) {
                // The distance of the new point from the old axis line, by the cross product.
                let d = (p1 - p0).cross(a0.normalize()).length();
                assert!((d - 0.05).abs() < 1e-9, "{d}");
                assert_eq!((a0, r0), (a1, r1));
            }
        }
    }

    #[test]
    fn a_tilted_axis_is_that_angle_off_and_still_a_unit_vector() {
        for seed in 0..20 {
            let (t, _) = apply(Mutation::AxisTilted(10.0), seed);
            for ((a0, p0, _), (a1, p1, _)) in hinges(&task()).into_iter().zip(hinges(&t)) {
                let deg = a0.normalize().dot(a1).clamp(-1.0, 1.0).acos().to_degrees();
                assert!((deg - 10.0).abs() < 1e-6, "{deg}");
                assert!((a1.length() - 1.0).abs() < 1e-9);
                assert_eq!(p0, p1);
            }
        }
    }

    #[test]
    fn a_wrong_radius_is_off_by_the_fraction_either_way() {
        let mut signs = std::collections::BTreeSet::new();
        for seed in 0..20 {
            let (t, _) = apply(Mutation::RadiusWrong(20.0), seed);
            for ((_, _, r0), (_, _, r1)) in hinges(&task()).into_iter().zip(hinges(&t)) {
                let ratio = r1 / r0;
                assert!((ratio - 0.8).abs() < 1e-12 || (ratio - 1.2).abs() < 1e-12);
                signs.insert(ratio > 1.0);
            }
        }
        assert_eq!(signs.len(), 2, "both signs drawn");
    }

    #[test]
    fn step_changes_keep_the_other_steps() {
        let t0 = task();
        let name = |t: &TaskModel| -> Vec<String> {
            let mut v: Vec<String> = t.steps.iter().map(|s| format!("{s:?}")).collect();
            v.sort();
            v
        };
        for seed in 0..10 {
            let (t, text) = apply(Mutation::StepsSwapped, seed);
            assert_eq!(name(&t), name(&t0), "{text}");
            assert_ne!(t.steps, t0.steps, "{text}");
            let (t, text) = apply(Mutation::StepDropped, seed);
            assert_eq!(t.steps.len() + 1, t0.steps.len(), "{text}");
            let (t, text) = apply(Mutation::WrongObject, seed);
            let changed: Vec<usize> = (0..t.steps.len())
                .filter(|&i| t.steps[i] != t0.steps[i])
                .collect();
            assert_eq!(changed.len(), 1, "{text}");
            let s = &t.steps[changed[0]];
            assert_eq!(s.action, Action::GraspObject);
            assert!(scene().grasp(s.object.as_deref().unwrap()).is_some());
        }
        // heat-cup puts the cup down once: attach_to_plane, then release_object.
        let (t, text) = apply(Mutation::ReleaseBeforePlace, 0);
        let at = t
            .steps
            .iter()
            .position(|s| s.action == Action::AttachToPlane)
            .unwrap();
        assert_eq!(t.steps[at - 1].action, Action::ReleaseObject, "{text}");
    }

    #[test]
    fn a_task_without_a_hinge_or_a_put_has_nothing_to_change() {
        let t = TaskModel {
            name: "reach".into(),
            steps: task().steps.into_iter().take(1).collect(),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for m in [
            Mutation::HingeMoved(5.0),
            Mutation::ReleaseBeforePlace,
            Mutation::StepsSwapped,
        ] {
            assert!(m.apply(&t, &scene(), &mut rng).is_none(), "{m:?}");
        }
    }
}
