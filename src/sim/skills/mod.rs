//! The skills of the action vocabulary, each a controller over the world: approach and grasp
//! with a force-limited close, release and retreat, lift off and lower onto a surface, carry,
//! and turn or slide a held handle.

use crate::sim::execute::{fail, Feeling, Held, Runner, StepError, StepFailure};

mod carry;
mod grasp;
mod lift;
mod move_hand;
mod passage;
mod place;
mod release;
mod route;
mod slide;
mod turn;

use carry::*;
use grasp::*;
use lift::*;
use move_hand::*;
use passage::*;
use place::*;
use release::*;
use route::*;
use slide::*;
use turn::*;

use super::world::World;
use super::SimError;
use crate::geom::{angle_between, radial, turn_about, Iso3};
use crate::plan::{max_joint_delta, ToolPath};
use crate::scene::Scene;
use crate::task::{Action, Joint, Step, TaskModel};
use rapier3d::glamx::{DQuat, DVec3};

/// The least part of a demonstrated turn the robot must manage when the arm cannot follow the
/// whole arc: the door is then left less far open than demonstrated, and the step says so.
pub const MIN_TURN_FRACTION: f64 = 0.55;

/// The least part of a demonstrated opening the robot must manage when it is to reach through
/// the opening later (put something inside or take it out).
pub const MIN_PASSAGE_FRACTION: f64 = 0.9;

/// How far (rad) an opening goes on at a time when the arm needs a wider passage.
pub const WIDEN_STEP: f64 = 5.0 * std::f64::consts::PI / 180.0;

/// Every how many configurations a planned path is checked for collisions.
pub(super) const CHECK_STRIDE: usize = 4;

/// Checks a task against a scene before running: objects are grasps of the scene, surfaces
/// are its surfaces.
pub fn check_task(scene: &Scene, task: &TaskModel) -> Result<(), SimError> {
    task.check().map_err(SimError::Task)?;
    let unknown = |at: &str, what: &str, name: &str, known: Vec<&str>| {
        SimError::Task(format!(
            "{at}: unknown {what} '{name}'; the scene has {}",
            known.join(", ")
        ))
    };
    for (i, s) in task.steps.iter().enumerate() {
        let at = format!("step {i} ({})", s.action.name());
        if let Some(o) = &s.object {
            if scene.grasp(o).is_none() {
                let known = scene.config.grasps.iter().map(|g| g.name.as_str());
                return Err(unknown(&at, "object", o, known.collect()));
            }
        }
        for sf in &s.surfaces {
            if scene.surface(sf).is_none() {
                let known = scene.config.surfaces.iter().map(|g| g.name.as_str());
                return Err(unknown(&at, "surface", sf, known.collect()));
            }
        }
    }
    Ok(())
}

/// The step's target pose (the task's check makes sure the steps that need one have one).
pub(super) fn step_target(step: &Step) -> Result<Iso3, StepError> {
    match step.target {
        Some(t) => Ok(t.to_dpose()),
        None => fail(format!("{} has no target", step.action.name())),
    }
}

/// The entity a grasp touches: its name when that is an entity, else its object's name.
pub(super) fn grasp_entity(world: &World, scene: &Scene, name: &str) -> Option<usize> {
    let g = scene.grasp(name)?;
    world.entity(&g.name).or_else(|| world.entity(&g.object))
}

/// The top of a surface where it is now: a surface on a sliding part (a drawer's floor)
/// where the part's joint stands, any other as the scene places it.
pub(super) fn surface_top_now(r: &Runner, surface: &str) -> Option<(DVec3, [f64; 2])> {
    let q = crate::scene::surface_slide(r.scene, surface).and_then(|a| {
        let i = r
            .world
            .articulations
            .iter()
            .position(|w| w.name == a.name)?;
        Some(r.world.articulation_position(i))
    });
    match q {
        Some(q) => crate::scene::slid_surface_top(r.scene, surface, q),
        None => crate::scene::surface_top(r.scene, surface),
    }
}

/// The entity of a surface.
pub(super) fn surface_entity(world: &World, scene: &Scene, name: &str) -> Option<usize> {
    let s = scene.surface(name)?;
    world.entity(s.collision.as_deref().unwrap_or(&s.object))
}

pub(super) fn translated(p: &Iso3, d: DVec3) -> Iso3 {
    Iso3::from_parts(p.translation + d, p.rotation)
}

pub(super) fn never(_: &World) -> bool {
    false
}

/// The straight tool path from `a` to `b`.
pub(super) fn line(a: &Iso3, b: &Iso3) -> ToolPath {
    ToolPath::Line { from: *a, to: *b }
}

/// The plan of a straight descent of the tool by `drop` (m) from pose `at`, from joints `q`,
/// at contact speed (None where the arm cannot follow it).
pub(super) fn descent(r: &Runner, q: &[f64], at: &Iso3, drop: f64) -> Option<Vec<Vec<f64>>> {
    let down = line(at, &translated(at, DVec3::Z * -drop));
    r.try_plan_from(
        q,
        &down,
        Runner::path_duration(&down, r.params().contact_speed),
    )
}

/// The same path run backwards.
pub(super) fn reversed(path: &ToolPath) -> ToolPath {
    match *path {
        ToolPath::Line { from, to } => ToolPath::Line { from: to, to: from },
        ToolPath::Arc {
            point, axis, angle, ..
        } => ToolPath::Arc {
            from: path.at(1.0),
            point,
            axis,
            angle: -angle,
        },
    }
}

/// The entities of a body's colliders.
pub(super) fn body_entities(
    world: &World,
    body: rapier3d::dynamics::RigidBodyHandle,
) -> Vec<usize> {
    let mut out: Vec<usize> = world
        .collider_entity
        .iter()
        .filter(|(h, _)| world.phys.colliders.get(**h).and_then(|c| c.parent()) == Some(body))
        .map(|(_, e)| *e)
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Whether both finger links touch `entity` (solver impulse above zero).
pub(super) fn finger_contacts(world: &World, entity: usize) -> bool {
    let fingers = world.finger_bodies();
    if fingers.is_empty() {
        return false;
    }
    fingers.iter().all(|b| {
        world.phys.narrow_phase.contact_pairs().any(|p| {
            if !super::world::real_contact(p) {
                return false;
            }
            let (c1, c2) = (p.collider1, p.collider2);
            let parent = |c| world.phys.colliders.get(c).and_then(|c| c.parent());
            let e = |c| world.collider_entity.get(&c).copied();
            (parent(c1) == Some(*b) && e(c2) == Some(entity))
                || (parent(c2) == Some(*b) && e(c1) == Some(entity))
        })
    })
}

/// Follows planned joint positions one plan after another, then holds for a moment.
pub(super) fn follow_all(r: &mut Runner, plans: &[Vec<Vec<f64>>]) -> Result<(), StepError> {
    for p in plans {
        r.follow(p, &never)?;
    }
    r.wait(0.1)
}

/// One action of the task vocabulary, as the simulated robot does it.
pub(crate) trait Skill {
    /// Whether the step's object must be in the gripper when the step begins.
    fn needs_held(&self) -> bool;
    /// Does the step from the robot's state now (`rest`: the steps after it); a note on how
    /// it went.
    fn run(&self, r: &mut Runner, step: &Step, rest: &[Step]) -> Result<String, StepError>;
}

/// The skill that does an action.
pub(crate) fn skill(action: Action) -> &'static dyn Skill {
    match action {
        Action::MoveHand => &MoveHand,
        Action::GraspObject => &Grasp,
        Action::ReleaseObject => &Release,
        Action::DetachFromPlane => &Lift,
        Action::MoveObject => &Carry,
        Action::AttachToPlane => &Place,
        Action::OpenByRotate | Action::CloseByRotate => &Turn,
        Action::OpenBySlide | Action::CloseBySlide => &Slide,
    }
}

/// Does one step of a task with its skill, after checking that the gripper holds what the
/// step needs; `rest` are the steps after it.
pub(crate) fn run_step(r: &mut Runner, step: &Step, rest: &[Step]) -> Result<String, StepError> {
    let s = skill(step.action);
    if s.needs_held() {
        let object = step.object.as_deref().unwrap_or("");
        let what = step.action.name();
        match r.held.as_ref().map(|h| h.name.as_str()) {
            Some(h) if h == object => {}
            Some(h) => {
                return fail(format!(
                    "{what} needs {object} in the gripper, which holds {h}"
                ))
            }
            None => {
                return fail(format!(
                    "{what} needs {object} in the gripper, which is empty"
                ))
            }
        }
    }
    s.run(r, step, rest)
}
