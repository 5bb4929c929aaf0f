//! The skills of the action vocabulary, each a controller over the world: approach and grasp
//! with a force-limited close, release and retreat, lift off and lower onto a surface, carry,
//! and turn or slide a held handle.

use super::execute::{fail, Held, Runner, StepError, StepFailure};
use super::world::World;
use super::SimError;
use crate::geom::{angle_between, radial, turn_about, Iso3};
use crate::plan::{max_joint_delta, ToolPath};
use crate::scene::Scene;
use crate::task::{Action, Joint, Step, TaskModel};
use rapier3d::glamx::{DQuat, DVec3};

/// Tool speed of free moves (m/s).
pub const FREE_SPEED: f64 = 0.5;
/// Peak joint speed of free moves in joint space (rad/s).
pub const JOINT_RATE: f64 = 2.0;
/// Peak tool speed when carrying an object (m/s).
pub const CARRY_SPEED: f64 = 0.25;
/// Peak tool speed when turning or sliding a handle (m/s).
pub const TURN_SPEED: f64 = 0.3;
/// Tool speed of contact moves: lowering an object onto a surface (m/s).
pub const CONTACT_SPEED: f64 = 0.06;
/// Tool speed of lifting an object off a surface (m/s).
pub const LIFT_SPEED: f64 = 0.16;
/// Tool speed of a grasp's last approach, from the pre-grasp pose to the grasp pose (m/s).
pub const APPROACH_SPEED: f64 = 0.12;
/// Approach distance before a grasp (m).
pub const APPROACH: f64 = 0.08;
/// Default retreat after a release (m).
pub const RETREAT: f64 = 0.1;
/// Default lift of detach_from_plane (m).
pub const LIFT: f64 = 0.08;
/// Default longest descent of attach_to_plane (m).
pub const DESCENT: f64 = 0.15;
/// Clearance the planner keeps between the arm and the scene on free moves (m).
pub const FREE_CLEARANCE: f64 = 0.01;
/// The least part of a demonstrated turn the robot must manage when the arm cannot follow the
/// whole arc: the door is then left less far open than demonstrated, and the step says so.
pub const MIN_TURN_FRACTION: f64 = 0.55;
/// The least part of a demonstrated opening the robot must manage when it is to reach through
/// the opening later (put something inside or take it out).
pub const MIN_PASSAGE_FRACTION: f64 = 0.9;
/// How far (rad) an opening goes on at a time when the arm needs a wider passage.
pub const WIDEN_STEP: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// How many times a turn may let go of the handle and take it again to go on.
pub const MAX_REGRASPS: usize = 2;
/// Every how many configurations a planned path is checked for collisions.
const CHECK_STRIDE: usize = 4;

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
fn step_target(step: &Step) -> Result<Iso3, StepError> {
    match step.target {
        Some(t) => Ok(t.to_dpose()),
        None => fail(format!("{} has no target", step.action.name())),
    }
}

/// The entity a grasp touches: its name when that is an entity, else its object's name.
fn grasp_entity(world: &World, scene: &Scene, name: &str) -> Option<usize> {
    let g = scene.grasp(name)?;
    world.entity(&g.name).or_else(|| world.entity(&g.object))
}

/// The entity of a surface.
fn surface_entity(world: &World, scene: &Scene, name: &str) -> Option<usize> {
    let s = scene.surface(name)?;
    world.entity(s.collision.as_deref().unwrap_or(&s.object))
}

fn translated(p: &Iso3, d: DVec3) -> Iso3 {
    Iso3::from_parts(p.translation + d, p.rotation)
}

fn never(_: &World) -> bool {
    false
}

/// The straight tool path from `a` to `b`.
fn line(a: &Iso3, b: &Iso3) -> ToolPath {
    ToolPath::Line { from: *a, to: *b }
}

/// The plan of a straight descent of the tool by `drop` (m) from pose `at`, from joints `q`,
/// at contact speed (None where the arm cannot follow it).
fn descent(r: &Runner, q: &[f64], at: &Iso3, drop: f64) -> Option<Vec<Vec<f64>>> {
    let down = line(at, &translated(at, DVec3::Z * -drop));
    r.try_plan_from(q, &down, Runner::path_duration(&down, CONTACT_SPEED))
}

/// The orientation of the grasp that the free moves at the head of `rest` lead to.
fn grasp_ahead(r: &Runner, rest: &[Step]) -> Option<DQuat> {
    let step = rest.iter().find(|s| s.action != Action::MoveHand)?;
    if step.action != Action::GraspObject {
        return None;
    }
    grasp_target(r, step).map(|t| t.rotation)
}

/// The tool pose a grasp step aims at: the scene's grasp of the object where it is now, or the
/// step's own target. A grasp on an upright object's axis (a cup) takes the approach the task
/// gives at the point where the object is now, which the robot may have set down a little
/// away from where the demonstration had it.
fn grasp_target(r: &Runner, step: &Step) -> Option<Iso3> {
    let g = r.scene.grasp(step.object.as_deref()?)?;
    let body = r.world.object_body(&g.object, g.link.as_deref())?;
    let link_pose = r.world.body_pose(body);
    let (at_object, _) = r.scene.grasp_tool_pose(g, &link_pose);
    let Some(t) = step.target else {
        return Some(at_object);
    };
    let t = t.to_dpose();
    let on_axis = g.link.is_none() && g.point[0].abs() < 1e-9 && g.point[1].abs() < 1e-9;
    let upright = (link_pose.rotation * DVec3::Z).z > 0.99;
    Some(if on_axis && upright {
        Iso3::from_parts(at_object.translation, t.rotation)
    } else {
        t
    })
}

/// Runs one step; the message says what happened.
pub(crate) fn run_step(r: &mut Runner, step: &Step, rest: &[Step]) -> Result<String, StepError> {
    let object = step.object.as_deref().unwrap_or("");
    let holding = r.held.as_ref().map(|h| h.name.clone());
    let need_held = |what: &str| -> Result<(), StepError> {
        match &holding {
            Some(h) if h == object => Ok(()),
            Some(h) => fail(format!(
                "{what} needs {object} in the gripper, which holds {h}"
            )),
            None => fail(format!(
                "{what} needs {object} in the gripper, which is empty"
            )),
        }
    };
    match step.action {
        Action::MoveHand => {
            let mut target = step_target(step)?;
            let from = r.world.tool_pose();
            // The two fingers are alike: a tool pose counts modulo a half turn about the
            // approach; take the one nearer the hand's orientation.
            let flipped = target.rotation * DQuat::from_rotation_z(std::f64::consts::PI);
            // Free moves that lead to a grasp come in turned as the grasp is, so that the hand
            // does not roll over low down, close to what it takes.
            let nearer = grasp_ahead(r, rest).unwrap_or(from.rotation);
            let miss = |rot: DQuat| {
                let t = Iso3::from_parts(target.translation, rot);
                r.world.chain.ik(&t, &r.q).err()
            };
            // The preferred way round where it is reachable, else the other; where neither
            // is, the target as given (its miss says by how much).
            let (first, second) =
                if angle_between(nearer, flipped) < angle_between(nearer, target.rotation) {
                    (flipped, target.rotation)
                } else {
                    (target.rotation, flipped)
                };
            let mut lowered = None;
            match miss(first) {
                None => target.rotation = first,
                Some(first_miss) => match miss(second) {
                    None => target.rotation = second,
                    Some(second_miss) => {
                        let e = if first == target.rotation {
                            first_miss
                        } else {
                            second_miss
                        };
                        if let Some(note) = skip_via(&e, rest) {
                            return Ok(note);
                        }
                        // Farther out of reach at its height (a point far out to the side) on
                        // the way to another motion: lowered, up to VIA_LOWERING, where the arm
                        // reaches it. A last move out of reach fails, naming the pose.
                        let reachable = |z: f64| {
                            [first, second].into_iter().find(|&rot| {
                                let t = Iso3::from_parts(target.translation - DVec3::Z * z, rot);
                                r.world.chain.ik(&t, &r.q).is_ok()
                            })
                        };
                        let found = leads_on(rest)
                            .then(|| {
                                VIA_LOWERING
                                    .iter()
                                    .find_map(|&z| reachable(z).map(|rot| (z, rot)))
                            })
                            .flatten();
                        if let Some((z, rot)) = found {
                            target.translation.z -= z;
                            target.rotation = rot;
                            lowered = Some(z);
                        }
                    }
                },
            }
            let line = ToolPath::Line { from, to: target };
            let straight = r.plan(&line, Runner::path_duration(&line, FREE_SPEED));
            match straight {
                Ok(plan)
                    if r.world
                        .path_hit(&plan, &[], FREE_CLEARANCE, CHECK_STRIDE)
                        .is_none() =>
                {
                    r.follow_free(&plan)?;
                }
                straight => {
                    // Free motion: a joint-space move when the straight line cannot be followed
                    // or sweeps the arm into something.
                    let plan = match free_move(r, &target, &[])? {
                        Some(p) => Some(p),
                        None => sampled_move(r, &target, &[]),
                    };
                    let plan = match (plan, straight) {
                        (Some(p), _) => p,
                        (None, Ok(p)) => p,
                        (None, Err(_)) => {
                            let goal = nearest_roomy(r, &target)?;
                            r.plan_joint_move(&r.q.clone(), &goal, JOINT_RATE)
                        }
                    };
                    r.follow_free(&plan)?;
                }
            }
            r.wait(0.1)?;
            let d = (r.world.tool_pose().translation - target.translation).length();
            let low = lowered
                .map(|z| format!(", lowered {:.0} mm to come within reach", z * 1000.0))
                .unwrap_or_default();
            Ok(format!("tool at {:.1} mm from the target{low}", d * 1000.0))
        }
        Action::GraspObject => grasp(r, step, object, rest),
        Action::ReleaseObject => {
            need_held("release_object")?;
            let released = r.held.as_ref().map(|h| h.entity);
            r.held = None;
            r.let_go()?;
            let tool = r.world.tool_pose();
            let distance = step.distance.unwrap_or(RETREAT);
            let line = |d: f64| ToolPath::Line {
                from: tool,
                to: translated(&tool, tool.rotation * DVec3::Z * -d),
            };
            // A cramped arm may back off only part of the way; the next move goes on from there.
            let mut reach = r.reachable_fraction(&r.q.clone(), &line(distance));
            if reach >= 1.0 {
                match r.move_along(line(distance), FREE_SPEED, &never) {
                    Ok(_) => return Ok(format!("released {object}")),
                    // A line that cannot be timed (a wrist near its limits): in joint space.
                    Err(StepError::Failed(_)) => reach = 0.0,
                    Err(e) => return Err(e),
                }
            }
            let mut d = distance * (reach - 0.05).max(0.0);
            if d > 0.005 {
                match r.move_along(line(d), FREE_SPEED, &never) {
                    Ok(_) => {}
                    Err(StepError::Failed(_)) => (reach, d) = (0.0, 0.0),
                    Err(e) => return Err(e),
                }
            }
            if reach >= 0.4 {
                return Ok(format!(
                    "released {object} and backed off {:.0} of {:.0} mm",
                    d * 1000.0,
                    distance * 1000.0
                ));
            }
            // Too cramped to back straight off: the rest of the way in joint space, clear of
            // everything but what was just let go.
            let own: Vec<usize> = released.into_iter().collect();
            let to = translated(&tool, tool.rotation * DVec3::Z * -distance);
            let goals = [
                to,
                translated(&to, DVec3::Z * 0.05),
                translated(&tool, tool.rotation * DVec3::Z * -1.5 * distance),
            ];
            for goal in &goals {
                if let Some(plan) = free_move(r, goal, &own)? {
                    r.follow(&plan, &never)?;
                    r.wait(0.1)?;
                    return Ok(format!(
                        "released {object}, backed off {:.0} mm and moved off in joint space",
                        d * 1000.0
                    ));
                }
            }
            if let Some(plan) = sampled_move(r, &to, &[]) {
                follow_all(r, &[plan])?;
                return Ok(format!(
                    "released {object}, backed off {:.0} mm and moved off by a sampled route",
                    d * 1000.0
                ));
            }
            // Let go where it stands: the next move plans its own way from here.
            Ok(format!(
                "released {object}; backed off {:.0} of {:.0} mm, no clear way farther being found",
                d * 1000.0,
                distance * 1000.0
            ))
        }
        Action::DetachFromPlane => {
            need_held("detach_from_plane")?;
            let surface = &step.surfaces[0];
            let tool = r.world.tool_pose();
            let up = DVec3::Z * step.distance.unwrap_or(LIFT);
            r.move_along(
                ToolPath::Line {
                    from: tool,
                    to: translated(&tool, up),
                },
                LIFT_SPEED,
                &never,
            )?;
            let (o, s) = (
                grasp_entity(&r.world, r.scene, object),
                surface_entity(&r.world, r.scene, surface),
            );
            if let (Some(o), Some(s)) = (o, s) {
                if r.world.touching(o, s) {
                    return fail(format!("{object} is still on {surface} after the lift"));
                }
            }
            Ok(format!("lifted {object} off {surface}"))
        }
        Action::MoveObject => {
            need_held("move_object")?;
            let Some(held) = r.held.clone() else {
                return fail("move_object needs an object in the gripper, which is empty");
            };
            let target = step_target(step)?;
            let tool = r.world.tool_pose();
            let obj = r.world.body_pose(held.body);
            let tool_in_obj = obj.inverse() * tool;
            let to = target * tool_in_obj;
            // A carry that the next one goes on from (into an opening, say) ends in a posture
            // from which that one is clear too.
            let next = next_carry(r, &held, rest);
            let prepared = match next {
                Some(then) => {
                    let lower = lowering_after_next(rest);
                    match carry_into_posture_for(r, &held, &tool, &to, &then, lower)? {
                        Some(note) => Some(note),
                        None => via_aside(r, &held, &tool, &to, &then, lower)?,
                    }
                }
                None => None,
            };
            let detour = match prepared {
                Some(note) => note,
                None => match carry_route(r, &held, &tool, &to, lowering(rest))
                    .or_else(|| short_of(r, &held, object, &tool, &to, rest))
                    .or_else(|| touching_carry(r, &held, &tool, &to, rest))
                {
                    Some((plans, note)) => {
                        follow_all(r, &plans)?;
                        note
                    }
                    // For the physics to decide.
                    None => {
                        r.move_along(line(&tool, &to), CARRY_SPEED, &never)?;
                        "; no clear route was found: carried straight".into()
                    }
                },
            };
            let now = r.world.body_pose(held.body);
            let d = (now.translation - target.translation).length();
            Ok(format!(
                "{object} at {:.1} mm from the target{detour}",
                d * 1000.0
            ))
        }
        Action::AttachToPlane => {
            need_held("attach_to_plane")?;
            let surface = step.surfaces[0].clone();
            let (Some(o), Some(s)) = (
                grasp_entity(&r.world, r.scene, object),
                surface_entity(&r.world, r.scene, &surface),
            ) else {
                return fail(format!("{object} or {surface} has no body"));
            };
            let tool = r.world.tool_pose();
            let down = DVec3::Z * -step.distance.unwrap_or(DESCENT);
            let gripper = r.world.entity("gripper");
            let robot = r.world.entity("robot");
            // What the object touches besides the hand.
            let supports = move |w: &World| -> Vec<usize> {
                w.contacts()
                    .into_iter()
                    .filter(|&(a, b)| a == o || b == o)
                    .map(|(a, b)| if a == o { b } else { a })
                    .filter(|e| Some(*e) != gripper && Some(*e) != robot)
                    .collect()
            };
            let stop = |w: &World| !supports(w).is_empty();
            // Where the arm cannot follow the whole descent (a wrist at its limit low inside the
            // microwave), as far as it can, if that is still past where the object stands.
            let plan = |d: DVec3| {
                let path = line(&tool, &translated(&tool, d));
                r.try_plan(&path, Runner::path_duration(&path, CONTACT_SPEED))
            };
            let shorter = || {
                let held = r.held.as_ref()?;
                let need = drop_to(r, held, &tool, &surface)? + SETTLE_MARGIN;
                // Last, the shortest descent that still comes down past where the object
                // stands (what the carry there was planned for).
                let least = (need < down.length()).then(|| down.normalize() * need);
                [0.75, 0.5, 0.35, 0.25]
                    .into_iter()
                    .map(|f| down * f)
                    .filter(|d| d.length() >= need)
                    .chain(least)
                    .find_map(plan)
            };
            match plan(down).or_else(shorter) {
                Some(p) => {
                    r.follow(&p, &stop)?;
                    r.wait(0.1)?;
                }
                // For a change of posture, or for the planner to name the pose.
                None => {
                    r.move_along(line(&tool, &translated(&tool, down)), CONTACT_SPEED, &stop)?;
                }
            }
            let on = supports(&r.world);
            if !on.contains(&s) {
                let names: Vec<String> = on.iter().map(|e| r.world.entities[*e].clone()).collect();
                return fail(if names.is_empty() {
                    format!(
                        "{object} did not reach {surface} within {:.0} mm of descent",
                        down.length() * 1000.0
                    )
                } else {
                    format!(
                        "{object} did not reach {surface}: it came down on {}",
                        names.join(", ")
                    )
                });
            }
            // Let the object settle on the surface before anything lets go of it.
            r.wait(0.2)?;
            Ok(format!("{object} rests on {surface}"))
        }
        Action::OpenByRotate | Action::CloseByRotate => {
            need_held(step.action.name())?;
            let Some(Joint::Revolute {
                axis,
                point,
                radius,
                angle,
            }) = step.joint
            else {
                return fail("needs a revolute joint");
            };
            let axis = DVec3::from_array(axis).normalize();
            let point = DVec3::from_array(point);
            let sign = step.action.opening_sign();
            let tool = r.world.tool_pose();
            let actual_radius = radial(tool.translation, point, axis).length();
            // Closing turns the handle back to where the robot took it when it opened it
            // (a door may swing on a little after it is let go), else no further than the
            // robot itself turned it open.
            let mut angle = angle;
            let mut notes = String::new();
            if sign > 0.0 {
                r.closed_at
                    .entry(object.to_string())
                    .or_insert(tool.translation);
            }
            if sign < 0.0 {
                let (a, note) = closing_angle(r, object, tool.translation, point, axis, angle);
                angle = a;
                notes.push_str(&note);
            }
            let speed = TURN_SPEED;
            // Turn as far as the arm can follow the arc; where it runs out of room, let go and
            // take the handle again in a posture that can go on (at most [`MAX_REGRASPS`] times).
            let planned = angle;
            let mut remaining = angle;
            let mut done = 0.0;
            let mut regrasps = 0;
            let small = 0.5f64.to_radians();
            loop {
                let from = r.world.tool_pose();
                let arc = |a: f64| ToolPath::Arc {
                    from,
                    point,
                    axis,
                    angle: sign * a,
                };
                let mut reach = r.reachable_fraction(&r.q.clone(), &arc(remaining));
                if reach < 1.0 {
                    // Another posture with the handle held still may follow the whole arc.
                    if let Some(motion) = r.reconfigure_for(&arc(remaining)) {
                        r.follow(&motion, &never)?;
                        reach = 1.0;
                    }
                }
                // Stop short of where the arm runs out of room, so that it can let go.
                let part = if reach >= 1.0 {
                    remaining
                } else {
                    remaining * (reach - 0.1).max(0.0)
                };
                if part > small {
                    let mut turned = r.move_compliant(arc(part), speed);
                    if matches!(turned, Err(StepError::Failed(_))) && !r.grasp_failed {
                        // The arc cannot be timed from this posture (a wrist that would flip
                        // on the way): from another posture with the handle held still, else
                        // after taking the handle again.
                        if let Some(motion) = r.reconfigure_for(&arc(part)) {
                            r.follow(&motion, &never)?;
                            turned = r.move_compliant(arc(part), speed);
                        }
                    }
                    match turned {
                        Ok(()) => {
                            done += part;
                            remaining -= part;
                        }
                        // Not where the handle slipped or was lost: that fails the step.
                        Err(StepError::Failed(_)) if !r.grasp_failed && regrasps < MAX_REGRASPS => {
                        }
                        Err(e) => return Err(e),
                    }
                }
                if remaining <= small {
                    break;
                }
                // An opening that went far enough stands; a closing must finish, and so must
                // an opening that the arm is to reach through later.
                let least = if reaches_in_later(r, object, rest) {
                    MIN_PASSAGE_FRACTION
                } else {
                    MIN_TURN_FRACTION
                };
                let enough = sign > 0.0 && done >= least * planned;
                if enough {
                    break;
                }
                if regrasps >= MAX_REGRASPS {
                    // Let the planner name the pose it cannot reach.
                    r.move_compliant(arc(remaining), speed)?;
                    break;
                }
                regrasps += 1;
                r.held = None;
                r.let_go()?;
                let tool = r.world.tool_pose();
                let back = ToolPath::Line {
                    from: tool,
                    to: translated(&tool, tool.rotation * DVec3::Z * -0.05),
                };
                if r.reachable_fraction(&r.q.clone(), &back) >= 1.0 {
                    r.move_along(back, FREE_SPEED, &never)?;
                }
                let mut again = step.clone();
                again.action = Action::GraspObject;
                again.target = None;
                again.joint = None;
                let mut rest_of_turn = step.clone();
                rest_of_turn.joint = Some(Joint::Revolute {
                    axis: axis.to_array(),
                    point: point.to_array(),
                    radius,
                    angle: remaining,
                });
                grasp(r, &again, object, std::slice::from_ref(&rest_of_turn))?;
            }
            if regrasps > 0 {
                notes.push_str(&format!("; took the handle again {regrasps} time(s)"));
            }
            if remaining > small {
                notes.push_str(&format!(
                    "; the arm follows the arc only {:.1} of the {:.1} degrees",
                    done.to_degrees(),
                    planned.to_degrees()
                ));
            }
            // An opening that the arm is to reach through later, and would not fit through,
            // goes on a few degrees at a time, as far as the articulation's `passage_deg`.
            if sign > 0.0 && !r.grasp_failed {
                if let Some((index, widest)) = passage_limit(r, object) {
                    let mut more = 0.0;
                    while r.world.articulation_position(index) + WIDEN_STEP <= widest
                        && !passage_clear(r, object, rest)
                    {
                        let arc = ToolPath::Arc {
                            from: r.world.tool_pose(),
                            point,
                            axis,
                            angle: WIDEN_STEP,
                        };
                        match r.move_compliant(arc, speed) {
                            Ok(()) => more += WIDEN_STEP,
                            Err(StepError::Failed(_)) if !r.grasp_failed => break,
                            Err(e) => return Err(e),
                        }
                    }
                    if more > 0.0 {
                        done += more;
                        notes.push_str(&format!(
                            "; opened {:.0} degrees farther than asked, for the arm to reach through later",
                            more.to_degrees()
                        ));
                    }
                }
            }
            let angle = done;
            *r.turned.entry(object.to_string()).or_insert(0.0) += sign * angle;
            let mut msg = format!(
                "turned {object} by {:.1} degrees about the given axis{notes}",
                angle.to_degrees() * sign
            );
            if (actual_radius - radius).abs() > 0.02 {
                msg.push_str(&format!(
                    "; the handle is {:.0} mm from the axis, not {:.0} mm",
                    actual_radius * 1000.0,
                    radius * 1000.0
                ));
            }
            for (i, a) in r.world.articulations.iter().enumerate() {
                msg.push_str(&format!(
                    "; {} at {:.1} degrees",
                    a.name,
                    r.world.articulation_position(i).to_degrees()
                ));
            }
            Ok(msg)
        }
        Action::OpenBySlide | Action::CloseBySlide => {
            need_held(step.action.name())?;
            let Some(Joint::Prismatic { direction, travel }) = step.joint else {
                return fail("needs a prismatic joint");
            };
            let sign = step.action.opening_sign();
            let d = DVec3::from_array(direction).normalize() * travel * sign;
            let tool = r.world.tool_pose();
            r.move_compliant(
                ToolPath::Line {
                    from: tool,
                    to: translated(&tool, d),
                },
                TURN_SPEED,
            )?;
            Ok(format!("slid {object} by {:.0} mm", travel * sign * 1000.0))
        }
    }
}

/// A planned grasp: ((collision-free, the whole follow-up can be followed, its carries keep
/// the arm clear, the part of it that can be followed), limit margin, approach plan, final
/// approach plan, grasp pose).
type GraspCandidate = (
    (bool, bool, bool, f64),
    f64,
    Vec<Vec<f64>>,
    Vec<Vec<f64>>,
    Iso3,
);

/// A grasp's approach and final approach, planned from where the arm is now: the best
/// candidate found by [`grasp`]'s passes, and the first reason met why one failed. With
/// `room_only`, only the given grasp and its flip are tried, in the postures found for them
/// directly: what is asked is whether the arm has room at the object.
fn plan_grasp(
    r: &Runner,
    g: &crate::scene::GraspConfig,
    object: &str,
    body: rapier3d::dynamics::RigidBodyHandle,
    target: Iso3,
    rest: &[Step],
    room_only: bool,
) -> (Option<GraspCandidate>, Option<StepError>) {
    // A parallel gripper is symmetric: of the two grasps turned 180 degrees about the
    // approach, take the one whose approach can be planned and leaves the arm farthest from
    // its joint limits.
    let flipped = Iso3::from_parts(
        target.translation,
        target.rotation * DQuat::from_rotation_z(std::f64::consts::PI),
    );
    let from = r.world.tool_pose();
    // When the next step turns or slides the object, pick a posture from which that motion
    // can be followed too.
    let object_pose = r.world.body_pose(body);
    // What the arm must do while it holds the object: lift, carry, lower, turn or slide; a
    // posture from which all of it can be followed is preferred.
    // Each path comes with whether the arm must keep clear of the scene along it (carries and
    // turns: a wrist swept over what stands in front of a door as it closes).
    let follow_up = |t: &Iso3| -> Vec<(ToolPath, bool)> {
        let tool_in_obj = object_pose.inverse() * *t;
        let mut paths = Vec::new();
        let mut at = *t;
        for n in rest {
            if n.object.as_deref() != Some(object) {
                break;
            }
            let to = match (n.action, n.joint) {
                (Action::DetachFromPlane, _) => {
                    translated(&at, DVec3::Z * n.distance.unwrap_or(LIFT))
                }
                (Action::AttachToPlane, _) => {
                    // It stops at the surface: down to it (and a little farther), where the
                    // scene says where that is, else half the descent.
                    let d = n.distance.unwrap_or(DESCENT);
                    let bottom = (at * tool_in_obj.inverse()).translation.z
                        - crate::scene::half_height(r.scene, object).unwrap_or(0.0);
                    let need = n
                        .surfaces
                        .first()
                        .and_then(|s| crate::scene::surface_top(r.scene, s))
                        .map(|(top, _)| (bottom - top.z).max(0.0) + SETTLE_MARGIN);
                    translated(&at, DVec3::Z * -need.map_or(0.5 * d, |n| n.min(d)))
                }
                (Action::ReleaseObject, _) => {
                    // Letting go ends the hold: the arm must still be able to back off.
                    let back = at.rotation * DVec3::Z * -n.distance.unwrap_or(RETREAT);
                    paths.push((
                        ToolPath::Line {
                            from: at,
                            to: translated(&at, back),
                        },
                        false,
                    ));
                    break;
                }
                (Action::MoveObject, _) => match n.target {
                    Some(p) => p.to_dpose() * tool_in_obj,
                    None => break,
                },
                (
                    Action::OpenByRotate | Action::CloseByRotate,
                    Some(Joint::Revolute {
                        axis, point, angle, ..
                    }),
                ) => {
                    let sign = n.action.opening_sign();
                    let (point, axis) = (
                        DVec3::from_array(point),
                        DVec3::from_array(axis).normalize(),
                    );
                    // A closing turns as far as it will be run.
                    let angle = if sign < 0.0 {
                        closing_angle(r, object, at.translation, point, axis, angle).0
                    } else {
                        angle
                    };
                    let arc = ToolPath::Arc {
                        from: at,
                        point,
                        axis,
                        angle: sign * angle,
                    };
                    at = arc.at(1.0);
                    paths.push((arc, true));
                    continue;
                }
                (
                    Action::OpenBySlide | Action::CloseBySlide,
                    Some(Joint::Prismatic { direction, travel }),
                ) => {
                    let sign = n.action.opening_sign();
                    translated(
                        &at,
                        DVec3::from_array(direction).normalize() * travel * sign,
                    )
                }
                _ => break,
            };
            paths.push((
                ToolPath::Line { from: at, to },
                n.action == Action::MoveObject,
            ));
            at = to;
        }
        paths
    };
    // What the fingers may touch on the final approach: the grasped body's own colliders.
    let own = body_entities(&r.world, body);
    // How much of the follow-up of grasp `t` the arm can do from joints `end` (all of it when
    // none), and whether its carries keep clear.
    let follow_reach = |t: &Iso3, end: &[f64]| -> (f64, bool) {
        let paths = follow_up(t);
        let mut clear = true;
        let mut q = end.to_vec();
        for (k, (path, check)) in paths.iter().enumerate() {
            let (f, qs) = r.reach_path(&q, path);
            if *check && clear {
                clear = r
                    .world
                    .path_hit(&qs, &own, FREE_CLEARANCE, CHECK_STRIDE)
                    .is_none();
            }
            if f < 1.0 {
                return ((k as f64 + f) / paths.len() as f64, clear);
            }
            q = qs.last().cloned().unwrap_or(q);
        }
        (1.0, clear)
    };
    let mut best: Option<GraspCandidate> = None;
    let mut first_err = None;
    // Postures for the approach pose are tried first as they come (the straight line, the
    // nearest solutions); where none of them lets the arm do the whole follow-up clear of the
    // scene, the follow-up is planned backwards from a clear posture at the end of its last
    // carry, and the posture it comes back to is tried.
    // Then the same grasp turned about the line between the finger pads (an antipodal grasp
    // keeps both contacts when turned about it), half and all of the scene's `turn_deg` either
    // way, which stands the wrist higher or lower.
    // Last, where still none is clear, sampled joint-space routes to the approach pose.
    let closing = r.world.closing_axis;
    let pitched = |t: &Iso3, a: f64| {
        Iso3::from_parts(
            t.translation,
            t.rotation * DQuat::from_axis_angle(closing, a),
        )
    };
    let mut passes = vec![
        (target, Pass::Direct),
        (flipped, Pass::Direct),
        (target, Pass::Backwards),
        (flipped, Pass::Backwards),
    ];
    let turn = g.turn_deg.to_radians();
    if turn > 0.0 {
        for a in [0.5 * turn, -0.5 * turn, turn, -turn] {
            passes.push((pitched(&target, a), Pass::Pitched));
            passes.push((pitched(&flipped, a), Pass::Pitched));
        }
    }
    passes.push((target, Pass::Sampled));
    passes.push((flipped, Pass::Sampled));
    'outer: for (t, pass) in passes {
        let approach = t.rotation * DVec3::Z;
        let pre = translated(&t, approach * -APPROACH);
        let l1 = ToolPath::Line { from, to: pre };
        let l2 = ToolPath::Line { from: pre, to: t };
        // To the approach pose: a straight line when it can be followed, else free motion in
        // joint space to a posture with room to move, nearest postures first.
        let mut firsts: Vec<Vec<Vec<f64>>> = Vec::new();
        if room_only && pass != Pass::Direct {
            continue;
        }
        if pass == Pass::Sampled {
            // Only where the best approach so far would run into something, not merely come
            // nearer than the clearance.
            let touches = |p1: &[Vec<f64>], p2: &[Vec<f64>]| {
                r.world.path_hit(p1, &[], 0.0, 1).is_some()
                    || r.world.path_hit(p2, &own, 0.0, 1).is_some()
            };
            if best
                .as_ref()
                .is_some_and(|(b, _, p1, p2, _)| b.0 || !touches(p1, p2))
            {
                break;
            }
            // To the postures of the approach pose from which the approach and the whole
            // follow-up can be done, where there are such.
            let Ok(goals) = r.world.chain.ik_solutions(&pre, &r.q) else {
                continue;
            };
            let goals = preferred(goals, |g| {
                let (f, qs) = r.reach_path(g, &l2);
                f >= 1.0
                    && qs
                        .last()
                        .is_some_and(|e| follow_reach(&t, e) == (1.0, true))
            });
            firsts.extend(sampled_route(r, &goals, None, &[], SAMPLED_JOINT_RATE));
        } else if pass == Pass::Backwards {
            // Straight to each such posture in joint space, or to it raised and then down.
            let high = translated(&pre, DVec3::Z * 0.15);
            let descent = ToolPath::Line {
                from: high,
                to: pre,
            };
            for g in backward_postures(r, &follow_up(&t), &l2, &own) {
                firsts.push(r.plan_joint_move(&r.q.clone(), &g, JOINT_RATE));
                let mut q_high = g.clone();
                if r.world.chain.ik_iterate(&high, &mut q_high, 100) {
                    let duration = Runner::path_duration(&descent, FREE_SPEED);
                    if let Some(down) = r.try_plan_from(&q_high, &descent, duration) {
                        let mut p = r.plan_joint_move(&r.q.clone(), &q_high, JOINT_RATE);
                        p.extend(down.iter().cloned());
                        firsts.push(p);
                        // By way of the home posture, where the arm stands clear of it all.
                        let home = r.scene.robot_config.home.clone();
                        let mut p = r.plan_joint_move(&r.q.clone(), &home, JOINT_RATE);
                        p.extend(r.plan_joint_move(&home, &q_high, JOINT_RATE));
                        p.extend(down);
                        firsts.push(p);
                    }
                }
            }
        } else {
            // (Where only the room at the object is asked, the postures of the approach pose
            // are what counts, not the straight ways there.)
            if !room_only {
                if let Some(p) = r.try_plan(&l1, Runner::path_duration(&l1, FREE_SPEED)) {
                    firsts.push(p);
                }
            }
            // A hand that must roll over to this grasp rolls higher up, where its width clears
            // what it stands over, then goes straight to the approach pose.
            if !room_only && angle_between(from.rotation, t.rotation) > std::f64::consts::FRAC_PI_2
            {
                let up = Iso3::from_parts(from.translation + DVec3::Z * 0.1, t.rotation);
                let roll = ToolPath::Line { from, to: up };
                let on = ToolPath::Line { from: up, to: pre };
                if let Some(mut p) = r.try_plan(&roll, Runner::path_duration(&roll, FREE_SPEED)) {
                    let q = p.last().cloned().unwrap_or_else(|| r.q.clone());
                    if let Some(p2) =
                        r.try_plan_from(&q, &on, Runner::path_duration(&on, FREE_SPEED))
                    {
                        p.extend(p2);
                        firsts.push(p);
                    }
                }
            }
            match nearest_solutions(r, &pre, 12) {
                Ok(goals) => {
                    for g in goals {
                        firsts.push(r.plan_joint_move(&r.q.clone(), &g, JOINT_RATE));
                    }
                }
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        let l2_time = Runner::path_duration(&l2, APPROACH_SPEED);
        for p1 in firsts {
            let goal = p1.last().cloned().unwrap_or_else(|| r.q.clone());
            // Only the first failure is told: the others are not worth telling why.
            let p2 = if first_err.is_none() {
                r.plan_from(&goal, &l2, l2_time)
                    .map_err(|e| first_err = Some(e))
                    .ok()
            } else {
                r.try_plan_from(&goal, &l2, l2_time)
            };
            let Some(p2) = p2 else {
                continue;
            };
            let end = p2.last().cloned().unwrap_or(goal);
            let margin = r.world.chain.limit_margin(&end);
            let hit = r
                .world
                .path_hit(&p1, &[], FREE_CLEARANCE, CHECK_STRIDE)
                .or_else(|| r.world.path_hit(&p2, &own, 0.003, CHECK_STRIDE));
            if let Some((_, h)) = &hit {
                first_err.get_or_insert(StepError::Failed(StepFailure(format!(
                    "every approach to {object} found puts the arm's {} against {}",
                    h.link, h.entity
                ))));
            }
            // One that runs into something cannot beat one found clear, nor stand as a
            // turned grasp, whatever its follow-up.
            if hit.is_some() && (pass == Pass::Pitched || best.as_ref().is_some_and(|(b, ..)| b.0))
            {
                continue;
            }
            let (then, clear) = follow_reach(&t, &end);
            let rank = (hit.is_none(), then >= 1.0, clear, then);
            // A turned grasp is only worth it where it does all the given one could not.
            if pass == Pass::Pitched && !(rank.0 && rank.1 && rank.2) {
                continue;
            }
            if best.as_ref().is_none_or(|(b, _, _, _, _)| {
                rank.partial_cmp(b) == Some(std::cmp::Ordering::Greater)
            }) {
                best = Some((rank, margin, p1, p2, t));
            }
            if rank.0 && rank.1 && rank.2 {
                break 'outer;
            }
        }
    }
    (best, first_err)
}

/// Approach, close with the force limit until both fingers touch, and hold.
fn grasp(r: &mut Runner, step: &Step, object: &str, rest: &[Step]) -> Result<String, StepError> {
    if let Some(h) = &r.held {
        return fail(format!("the gripper already holds {}", h.name));
    }
    let Some(g) = r.scene.grasp(object).cloned() else {
        return fail(format!("the scene has no grasp {object}"));
    };
    let Some(body) = r.world.object_body(&g.object, g.link.as_deref()) else {
        return fail(format!("{object} has no body in the world"));
    };
    let Some(entity) = grasp_entity(&r.world, r.scene, object) else {
        return fail(format!("{object} is not an entity of the world"));
    };
    let link_pose = r.world.body_pose(body);
    let Some(mut target) = grasp_target(r, step) else {
        return fail(format!("{object} has no grasp pose"));
    };
    if r.world.gripper_closed() {
        r.world.set_gripper(false);
        r.wait(0.3)?;
    }
    let (best, first_err) = plan_grasp(r, &g, object, body, target, rest, false);
    let Some((_, _, p1, mut p2, t)) = best else {
        return Err(first_err
            .unwrap_or_else(|| StepError::Failed(super::execute::StepFailure("no grasp".into()))));
    };
    r.follow_free(&p1)?;
    r.wait(0.1)?;
    // What is to be taken may have moved meanwhile (a door still swinging a little after it
    // was let go): the last approach goes to where it is now.
    let now = r.world.body_pose(body);
    let moved = now * link_pose.inverse();
    if (now.translation - link_pose.translation).length() > 0.002
        || angle_between(now.rotation, link_pose.rotation) > 0.005
    {
        let to = moved * t;
        let line = ToolPath::Line {
            from: r.world.tool_pose(),
            to,
        };
        if let Some(p) = r.try_plan(&line, Runner::path_duration(&line, APPROACH_SPEED)) {
            p2 = p;
            target = moved * target;
        }
    }
    r.follow(&p2, &never)?;
    r.wait(0.1)?;
    r.world.set_gripper(true);
    let gripper = r.world.entity("gripper");
    let dt = r.world.dt;
    // Both fingers on the object, and the fingers still (within 1 mm) for 0.15 s.
    let window = (0.15 / dt).ceil() as usize;
    let mut history: Vec<f64> = Vec::new();
    let settled = r.hold_until(1.5, |w, _| {
        if finger_contacts(w, entity) {
            history.push(w.finger_position());
        } else {
            history.clear();
        }
        history.len() >= window && {
            let recent = &history[history.len() - window..];
            let (lo, hi) = recent
                .iter()
                .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
            hi - lo < 0.001
        }
    })?;
    let finger = r.world.finger_position();
    if finger <= r.world.finger_range.0 + 0.001 {
        return fail(format!(
            "the fingers closed on nothing where {object} should be"
        ));
    }
    if !settled || gripper.is_none() {
        return fail(format!("the fingers did not both come to rest on {object}"));
    }
    let tool = r.world.tool_pose();
    let obj = r.world.body_pose(body);
    let point = DVec3::from_array(g.point);
    r.held = Some(Held {
        name: object.to_string(),
        entity,
        body,
        point,
        point_in_tool: tool.inverse_transform_point(obj * point),
        last_touch: r.world.time(),
    });
    let miss = (tool.translation - target.translation).length();
    Ok(format!(
        "holding {object} with the fingers {:.1} mm apart, tool {:.1} mm from the grasp pose",
        2000.0 * finger,
        miss * 1000.0
    ))
}

/// How far (rad) a closing of the handle `object`, taken with the tool at `tool`, turns about
/// the axis through `point`: back to where the robot took the handle when it opened it (a
/// door may swing on a little after it is let go, or the robot opened it farther than the
/// task asked), else no further than the robot itself turned it open, else `angle`; and a
/// note where that is not `angle`.
fn closing_angle(
    r: &Runner,
    object: &str,
    tool: DVec3,
    point: DVec3,
    axis: DVec3,
    angle: f64,
) -> (f64, String) {
    let back_to = r.closed_at.get(object).map(|&c| {
        let (a, b) = (radial(tool, point, axis), radial(c, point, axis));
        // Positive when closing (turning against the opening direction).
        -turn_about(a, b, axis)
    });
    if let Some(b) = back_to.filter(|&b| b > 0.0) {
        let note = if (b - angle).abs() > 1f64.to_radians() {
            format!(
                "; turned back by {:.1} degrees, to where the handle was taken closed, not {:.1}",
                b.to_degrees(),
                angle.to_degrees()
            )
        } else {
            String::new()
        };
        return (b, note);
    }
    match r.turned.get(object) {
        Some(&t) if t > 0.0 && t < angle => (
            t,
            format!(
                "; turned back by the {:.1} degrees the robot opened, not {:.1}",
                t.to_degrees(),
                angle.to_degrees()
            ),
        ),
        _ => (angle, String::new()),
    }
}

/// How far (m) a free move's target may be out of reach for the move to be left out when
/// another motion follows it.
pub const VIA_SKIP_DISTANCE: f64 = 0.03;
/// How far (m) a free move's target farther out of reach at its height than
/// [`VIA_SKIP_DISTANCE`] is lowered to come within reach, where another motion follows (tried
/// in turn).
pub const VIA_LOWERING: [f64; 3] = [0.05, 0.1, 0.15];

/// Where a free move's target is a little out of the arm's reach (`miss`, either way round
/// the approach) and a motion step follows that plans its own way from wherever the arm is:
/// why the move is left out. None when it must be made (and fail).
fn skip_via(miss: &crate::plan::IkError, rest: &[Step]) -> Option<String> {
    (leads_on(rest) && miss.position_error_mm < VIA_SKIP_DISTANCE * 1000.0)
        .then(|| format!("left out, the way on being planned from here: {miss}"))
}

/// Whether the next step is a motion that plans its own way from wherever the arm is.
fn leads_on(rest: &[Step]) -> bool {
    rest.first()
        .is_some_and(|n| matches!(n.action, Action::MoveHand | Action::GraspObject))
}

/// How a grasp's approach is looked for.
#[derive(Clone, Copy, PartialEq)]
enum Pass {
    /// Straight to the approach pose, or in joint space to one of its nearest postures.
    Direct,
    /// To a posture found by planning the follow-up backwards from its end.
    Backwards,
    /// As `Direct`, for the grasp turned about the fingers' closing axis; taken only where
    /// the whole follow-up is then clear.
    Pitched,
    /// By a sampled joint-space route clear of the scene.
    Sampled,
}

/// The later steps, before the handle `handle` is taken again, that reach into the object it
/// belongs to (their indices in `rest`): puts something onto a surface inside it or takes
/// something resting there.
fn reach_ins(r: &Runner, handle: &str, rest: &[Step]) -> Vec<usize> {
    let Some(owner) = r.scene.grasp(handle).map(|g| g.object.clone()) else {
        return Vec::new();
    };
    let inner: Vec<&str> = r
        .scene
        .config
        .surfaces
        .iter()
        .filter(|s| s.object == owner && s.collision.is_some())
        .map(|s| s.name.as_str())
        .collect();
    let mut out = Vec::new();
    for (i, n) in rest.iter().enumerate() {
        if n.object.as_deref() == Some(handle) && n.action == Action::GraspObject {
            break;
        }
        let reaches = match n.action {
            Action::AttachToPlane => n.surfaces.iter().any(|s| inner.contains(&s.as_str())),
            Action::GraspObject => n.object.as_deref().is_some_and(|o| {
                grasp_entity(&r.world, r.scene, o).is_some_and(|e| {
                    inner.iter().any(|s| {
                        surface_entity(&r.world, r.scene, s).is_some_and(|f| r.world.touching(e, f))
                    })
                })
            }),
            _ => false,
        };
        if reaches {
            out.push(i);
        }
    }
    out
}

/// Whether a later step reaches into the object the handle `handle` belongs to ([`reach_ins`]).
fn reaches_in_later(r: &Runner, handle: &str, rest: &[Step]) -> bool {
    !reach_ins(r, handle, rest).is_empty()
}

/// The articulation the handle `handle` turns (its index in the world) and how far it may be
/// opened for the arm to reach through (rad), where the scene gives a `passage_deg`.
fn passage_limit(r: &Runner, handle: &str) -> Option<(usize, f64)> {
    let owner = &r.scene.grasp(handle)?.object;
    let a = r
        .scene
        .config
        .articulations
        .iter()
        .find(|a| &a.object == owner && a.passage_deg.is_some())?;
    let index = r
        .world
        .articulations
        .iter()
        .position(|w| w.name == a.name)?;
    Some((index, a.passage_deg?.to_radians()))
}

/// Whether the arm has room, with the scene as it is now, to take each object resting inside
/// the object the handle `handle` belongs to that a later step takes: a grasp of it is
/// planned whose final approach keeps the clearance and whose follow-up the arm can follow.
fn passage_clear(r: &Runner, handle: &str, rest: &[Step]) -> bool {
    reach_ins(r, handle, rest).into_iter().all(|i| {
        let n = &rest[i];
        if n.action == Action::AttachToPlane {
            return put_clear(r, handle, rest, i);
        }
        if n.action != Action::GraspObject {
            return true;
        }
        let (Some(object), Some(target)) = (n.object.as_deref(), grasp_target(r, n)) else {
            return true;
        };
        let Some(g) = r.scene.grasp(object) else {
            return true;
        };
        let Some(body) = r.world.object_body(&g.object, g.link.as_deref()) else {
            return true;
        };
        // The way there from the handle, which the arm still holds, does not count.
        let own = body_entities(&r.world, body);
        plan_grasp(r, g, object, body, target, &rest[i + 1..], true)
            .0
            .is_some_and(|(rank, _, _, p2, _)| {
                rank.1
                    && r.world
                        .path_hit(&p2, &own, FREE_CLEARANCE, CHECK_STRIDE)
                        .is_none()
            })
    })
}

/// Whether the arm that puts an object down inside (step `i` of `rest`, an attach_to_plane)
/// and lets go of it, retreating as far as the release after it does, keeps clear of the
/// part the handle `handle` moves, standing as it stands now: the tool at the object's
/// place, then along its retreat, each posture the IK solution nearest the one before. A
/// place the arm cannot reach says nothing of the part.
fn put_clear(r: &Runner, handle: &str, rest: &[Step], i: usize) -> bool {
    let Some(object) = rest[i].object.as_deref() else {
        return true;
    };
    // Where the carry before the put brings the object: above its place.
    let Some(above) = rest[..i]
        .iter()
        .rev()
        .find(|s| s.action == Action::MoveObject && s.object.as_deref() == Some(object))
        .and_then(|s| s.target)
    else {
        return true;
    };
    let (Some(g), Some(h)) = (r.scene.grasp(object), r.scene.grasp(handle)) else {
        return true;
    };
    let Some(part) = r.world.object_body(&h.object, h.link.as_deref()) else {
        return true;
    };
    let part: Vec<&str> = body_entities(&r.world, part)
        .into_iter()
        .filter_map(|e| r.world.entities.get(e).map(String::as_str))
        .collect();
    let place = translated(
        &above.to_dpose(),
        -DVec3::Z * crate::task::extract::CLEARANCE,
    );
    let (tool, approach) = r.scene.grasp_tool_pose(g, &place);
    let retreat = rest[i + 1..]
        .iter()
        .find(|s| s.action == Action::ReleaseObject)
        .and_then(|s| s.distance)
        .unwrap_or(0.0);
    let check = r.world.clearance(&[], None, FREE_CLEARANCE);
    let mut q = r.q.clone();
    for k in 0..=4 {
        let at = translated(&tool, -approach * retreat * k as f64 / 4.0);
        let Some(next) = r.world.chain.ik_solutions(&at, &q).ok().and_then(|sols| {
            sols.into_iter()
                .min_by(|a, b| max_joint_delta(a, &q).total_cmp(&max_joint_delta(b, &q)))
        }) else {
            return true;
        };
        if check
            .hit(&next)
            .is_some_and(|h| part.contains(&h.entity.as_str()))
        {
            return false;
        }
        q = next;
    }
    true
}

/// The same path run backwards.
fn reversed(path: &ToolPath) -> ToolPath {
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

/// Postures for the start of `approach` (a grasp's final approach) from which the arm can do
/// the grasp and the whole `follow_up` up to its last carry clear of the scene: found by
/// following them backwards from clear postures at the end of that carry.
fn backward_postures(
    r: &Runner,
    follow_up: &[(ToolPath, bool)],
    approach: &ToolPath,
    own: &[usize],
) -> Vec<Vec<f64>> {
    let Some(last) = follow_up.iter().rposition(|(_, carry)| *carry) else {
        return vec![];
    };
    let end = follow_up[last].0.at(1.0);
    let Ok(ends) = r.world.chain.ik_solutions(&end, &r.q) else {
        return vec![];
    };
    let clear = |qs: &[Vec<f64>]| {
        r.world
            .path_hit(qs, own, FREE_CLEARANCE, CHECK_STRIDE)
            .is_none()
    };
    let mut out = Vec::new();
    'ends: for q_end in ends.into_iter().take(12) {
        if !clear(std::slice::from_ref(&q_end)) {
            continue;
        }
        let mut q = q_end;
        for (path, carry) in follow_up[..=last].iter().rev() {
            let (f, qs) = r.reach_path(&q, &reversed(path));
            if f < 1.0 || (*carry && !clear(&qs)) {
                continue 'ends;
            }
            q = qs.last().cloned().unwrap_or(q);
        }
        let (f, qs) = r.reach_path(&q, &reversed(approach));
        if f < 1.0 {
            continue;
        }
        if let Some(q_pre) = qs.last() {
            out.push(q_pre.clone());
        }
    }
    out
}

/// The entities of a body's colliders.
fn body_entities(world: &World, body: rapier3d::dynamics::RigidBodyHandle) -> Vec<usize> {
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
fn finger_contacts(world: &World, entity: usize) -> bool {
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

/// Clearance the planner keeps between the arm or the carried object and the scene (m).
pub const CARRY_CLEARANCE: f64 = 0.008;

/// Whether the arm and the object it holds keep clear of the scene along `qs`.
fn carry_clear(r: &Runner, held: &Held, qs: &[Vec<f64>]) -> bool {
    r.world
        .carry_path_hit(qs, (held.entity, held.body), CARRY_CLEARANCE, CHECK_STRIDE)
        .is_none()
}

/// Follows planned joint positions one plan after another, then holds for a moment.
fn follow_all(r: &mut Runner, plans: &[Vec<Vec<f64>>]) -> Result<(), StepError> {
    for p in plans {
        r.follow(p, &never)?;
    }
    r.wait(0.1)
}

/// How far short of a blocked put the arm may set the object down, in steps (m).
pub const SHORT_PUT_STEPS: [f64; 6] = [0.02, 0.04, 0.06, 0.08, 0.1, 0.12];

/// Where a carry onto a surface (the next step lowers the object onto it) is blocked all the
/// way, a clear route to a spot short of the target along the carry, where the object still
/// stands wholly over that surface: the contact states the task asks for do not depend on the
/// last few centimetres, the arm's reach does.
fn short_of(
    r: &Runner,
    held: &Held,
    object: &str,
    from: &Iso3,
    to: &Iso3,
    rest: &[Step],
) -> Option<Route> {
    let surface = rest
        .first()
        .filter(|n| n.action == Action::AttachToPlane)
        .and_then(|n| n.surfaces.first())?;
    let (top, half) = crate::scene::surface_top(r.scene, surface)?;
    let radius = crate::scene::footprint_radius(r.scene, object)?;
    let obj_in_tool = r.world.tool_pose().inverse() * r.world.body_pose(held.body);
    let along = DVec3::new(
        to.translation.x - from.translation.x,
        to.translation.y - from.translation.y,
        0.0,
    )
    .normalize_or_zero();
    SHORT_PUT_STEPS.iter().find_map(|&d| {
        let tool = translated(to, -along * d);
        let c = (tool * obj_in_tool).translation;
        let inside = (c.x - top.x).abs() + radius + 0.005 <= half[0]
            && (c.y - top.y).abs() + radius + 0.005 <= half[1];
        if !inside {
            return None;
        }
        let (plans, note) = carry_route(r, held, from, &tool, None)?;
        // The lowering onto the surface from there must keep the arm clear too (checked down
        // to just above the surface, which the object then touches).
        let bottom = c.z - crate::scene::half_height(r.scene, object)?;
        let drop = (bottom - top.z - 1.5 * CARRY_CLEARANCE).max(0.0);
        let end = plans.last().and_then(|p| p.last())?;
        let lower = descent(r, end, &tool, drop)?;
        if !carry_clear(r, held, &lower) {
            return None;
        }
        // And the arm alone on down to where the object stands.
        if !settles_clear(r, held, end, &tool, (bottom - top.z).max(0.0)) {
            return None;
        }
        Some((
            plans,
            format!(
                "{note}; set down {:.0} mm short of the target, the way there being blocked",
                d * 1000.0
            ),
        ))
    })
}

/// Carries the held object from `from` to `to` so that the arm ends in a posture from which
/// the straight carry on to `then` keeps it and the object clear of the scene: straight when
/// that posture comes of itself, else in joint space to a posture found by planning the next
/// carry backwards from a clear one at its end. None when no such posture is found (nothing
/// moved).
fn carry_into_posture_for(
    r: &mut Runner,
    held: &Held,
    from: &Iso3,
    to: &Iso3,
    then: &Iso3,
    lower: Option<f64>,
) -> Result<Option<String>, StepError> {
    let clear = |r: &Runner, qs: &[Vec<f64>]| carry_clear(r, held, qs);
    let next = line(to, then);
    let next_clear_from = |r: &Runner, q: &[f64]| next_clear(r, held, q, &next, lower);
    let carry = line(from, to);
    // The straight carry, where it is clear.
    let straight = r
        .try_plan(&carry, Runner::path_duration(&carry, CARRY_SPEED))
        .filter(|p| clear(r, p));
    if let Some(plan) = &straight {
        let end = plan.last().cloned().unwrap_or_else(|| r.q.clone());
        if next_clear_from(r, &end) {
            follow_all(r, std::slice::from_ref(plan))?;
            return Ok(Some(String::new()));
        }
    }
    let back = line(then, to);
    let Ok(ends) = r.world.chain.ik_solutions(then, &r.q) else {
        return Ok(None);
    };
    for end in ends.iter().take(16) {
        if !clear(r, std::slice::from_ref(end)) {
            continue;
        }
        let (f, qs) = r.reach_path(end, &back);
        if f < 1.0 || !clear(r, &qs) {
            continue;
        }
        let Some(start) = qs.last() else { continue };
        if !next_clear_from(r, start) {
            continue;
        }
        // Straight there, then a change of posture with the object held still.
        if let Some(plan) = &straight {
            let end = plan.last().cloned().unwrap_or_else(|| r.q.clone());
            if let Some(motion) = r.self_motion(&end, start, to).filter(|m| clear(r, m)) {
                follow_all(r, &[plan.clone(), motion])?;
                return Ok(Some(
                    "; then changed the arm's posture for the next carry to be clear".into(),
                ));
            }
        }
        // In joint space to that posture raised a little (straight, or through a posture
        // with the object higher up between the two ends), then straight down into it.
        let q0 = r.q.clone();
        let up = DVec3::Z * 0.06;
        let above = Iso3::from_parts(to.translation + up, to.rotation);
        let mut q_up = start.clone();
        if !r.world.chain.ik_iterate(&above, &mut q_up, 100) {
            continue;
        }
        let down = line(&above, to);
        let Some(last) = r.try_plan_from(&q_up, &down, Runner::path_duration(&down, CARRY_SPEED))
        else {
            continue;
        };
        let end = last.last().cloned().unwrap_or_else(|| q_up.clone());
        if !clear(r, &last) || !next_clear_from(r, &end) {
            continue;
        }
        let mut routes = vec![vec![r.plan_joint_move(&q0, &q_up, 1.0)]];
        for h in [0.1, 0.2] {
            let mid = Iso3::from_parts(
                (from.translation + to.translation) / 2.0 + DVec3::Z * h,
                from.rotation.slerp(to.rotation, 0.5),
            );
            let mut q: Vec<f64> = q0.iter().zip(&q_up).map(|(a, b)| (a + b) / 2.0).collect();
            if r.world.chain.ik_iterate(&mid, &mut q, 100) {
                routes.push(vec![
                    r.plan_joint_move(&q0, &q, 1.0),
                    r.plan_joint_move(&q, &q_up, 1.0),
                ]);
            }
        }
        for mut plans in routes {
            if plans.iter().all(|p| clear(r, p)) {
                plans.push(last.clone());
                follow_all(r, &plans)?;
                return Ok(Some(
                    "; carried in joint space, to a posture from which the next carry is clear"
                        .into(),
                ));
            }
        }
    }
    Ok(None)
}

/// Whether the arm can carry the held object along `next` from joints `q` clear of the scene
/// and, where the step after it lowers the object `lower` (m), lower it there, or, failing
/// that, at a point as far short of the end as a blocked put may set it down.
fn next_clear(r: &Runner, held: &Held, q: &[f64], next: &ToolPath, lower: Option<f64>) -> bool {
    let lowers_from = |end: &[f64], at: &Iso3, d: f64| descent(r, end, at, d).is_some();
    let whole = r
        .try_plan_from(q, next, Runner::path_duration(next, CARRY_SPEED))
        .filter(|p| carry_clear(r, held, p));
    if let Some(plan) = &whole {
        let Some(d) = lower else { return true };
        let end = plan.last().map_or(q, |e| e.as_slice());
        if lowers_from(end, &next.at(1.0), d) {
            return true;
        }
    }
    let (Some(d), ToolPath::Line { from, to }) = (lower, next) else {
        return false;
    };
    let length = (to.translation - from.translation).length();
    if length <= 0.0 {
        return false;
    }
    // The samples the arm reaches clear of the scene.
    let (_, mut qs) = r.reach_path(q, next);
    if let Some((i, _)) = r
        .world
        .carry_path_hit(&qs, (held.entity, held.body), CARRY_CLEARANCE, 1)
    {
        qs.truncate(i);
    }
    let steps = super::execute::REACH_STEPS as f64;
    SHORT_PUT_STEPS.iter().any(|&short| {
        let s = 1.0 - short / length;
        let k = (s * steps).round() as usize;
        k >= 1 && k <= qs.len() && lowers_from(&qs[k - 1], &next.at(k as f64 / steps), d)
    })
}

/// Where the step after the next lowers the held object onto a surface, the descent it plans
/// (m).
fn lowering_after_next(rest: &[Step]) -> Option<f64> {
    lowering(rest.get(1..).unwrap_or_default()).map(|(d, _)| d)
}

/// Offsets (m) of a carry's via point tried where the arm cannot pass through it clear of
/// the scene: back from the next carry's way, to either side of it, and up.
const VIA_SHIFTS: [(f64, f64, f64); 8] = [
    (-0.04, 0.0, 0.0),
    (0.0, 0.04, 0.0),
    (0.0, -0.04, 0.0),
    (0.0, 0.0, 0.04),
    (-0.08, 0.0, 0.0),
    (0.0, 0.08, 0.0),
    (0.0, -0.08, 0.0),
    (-0.06, 0.0, 0.06),
];

/// Where a carry to `to` that the next carry goes on from (to `then`) cannot end in a posture
/// from which that one is clear: the carry to a point near `to` from which it is (see
/// [`carry_into_posture_for`]). A demonstrated via point is where a hand went, not a place the
/// arm must be; the next carry starts from wherever this one ends. None when no nearby point
/// serves (nothing moved).
fn via_aside(
    r: &mut Runner,
    held: &Held,
    from: &Iso3,
    to: &Iso3,
    then: &Iso3,
    lower: Option<f64>,
) -> Result<Option<String>, StepError> {
    let ahead = then.translation - to.translation;
    let ahead = DVec3::new(ahead.x, ahead.y, 0.0).normalize_or_zero();
    if ahead == DVec3::ZERO {
        return Ok(None);
    }
    let side = DVec3::new(-ahead.y, ahead.x, 0.0);
    for (a, s, z) in VIA_SHIFTS {
        let d = ahead * a + side * s + DVec3::Z * z;
        let via = translated(to, d);
        if let Some(note) = carry_into_posture_for(r, held, from, &via, then, lower)? {
            return Ok(Some(format!(
                "{note}; by way of a point {:.0} mm from the demonstrated via point, where no \
                 posture of the arm is clear for the carry on",
                d.length() * 1000.0
            )));
        }
    }
    Ok(None)
}

/// Joint plans to follow one after another, and what they do in words.
type Route = (Vec<Vec<Vec<f64>>>, String);

/// When the next step lowers the held object onto a surface, the descent it plans (m) and
/// the surface: the arm must be able to plan the descent from the end of a carry, though the
/// object stops at the surface.
fn lowering(rest: &[Step]) -> Option<(f64, Option<&str>)> {
    rest.first()
        .filter(|n| n.action == Action::AttachToPlane)
        .map(|n| {
            (
                n.distance.unwrap_or(DESCENT),
                n.surfaces.first().map(String::as_str),
            )
        })
}

/// How much farther (m) than the held object's bottom is above a surface the arm must be able
/// to lower it, for the object to come down on it (the descent stops at the touch).
pub const SETTLE_MARGIN: f64 = 0.01;

/// How near (m) the arm may come to the scene while it lowers a held object onto a surface.
pub const LOWER_CLEARANCE: f64 = 0.003;

/// Whether the arm, from joints `q` with the tool at `to`, can lower the held object by `drop`
/// (m) keeping [`LOWER_CLEARANCE`] from the scene (the object itself left out).
fn settles_clear(r: &Runner, held: &Held, q: &[f64], to: &Iso3, drop: f64) -> bool {
    descent(r, q, to, drop).is_some_and(|plan| {
        r.world
            .path_hit(&plan, &[held.entity], LOWER_CLEARANCE, CHECK_STRIDE)
            .is_none()
    })
}

/// How far (m) the held object, carried to tool pose `to`, comes down before it stands on
/// `surface` (None when the scene does not say where the surface or the object's bottom is).
fn drop_to(r: &Runner, held: &Held, to: &Iso3, surface: &str) -> Option<f64> {
    let (top, _) = crate::scene::surface_top(r.scene, surface)?;
    let obj_in_tool = r.world.tool_pose().inverse() * r.world.body_pose(held.body);
    let c = (*to * obj_in_tool).translation;
    let bottom = c.z - crate::scene::half_height(r.scene, &held.name)?;
    Some((bottom - top.z).max(0.0))
}

/// A clear route for carrying the held object from `from` to `to`: straight, after a change
/// of posture, or the shortest clear detour, over the top or round either side, ending, with
/// `lower`, where the arm can go on to lower the object that far (None when there is none;
/// the note is "" when straight).
fn carry_route(
    r: &Runner,
    held: &Held,
    from: &Iso3,
    to: &Iso3,
    lower: Option<(f64, Option<&str>)>,
) -> Option<Route> {
    // The last of the lowering, down to where the object stands on the surface, where the arm
    // must not touch the scene either (a forearm low over the table beside a far spot).
    let settle = lower
        .and_then(|(_, s)| s)
        .and_then(|s| drop_to(r, held, to, s));
    // Plans a polyline through `via` from the commanded joints; None where the arm cannot
    // follow it, it comes too near something, or the arm cannot lower the object at its end.
    let plan_route = |r: &Runner, start: &[f64], via: &[Iso3]| -> Option<Vec<Vec<Vec<f64>>>> {
        let mut q = start.to_vec();
        let mut plans = Vec::new();
        for w in via.windows(2) {
            let path = line(&w[0], &w[1]);
            let plan = r.try_plan_from(&q, &path, Runner::path_duration(&path, CARRY_SPEED))?;
            if !carry_clear(r, held, &plan) {
                return None;
            }
            q = plan.last().cloned().unwrap_or(q);
            plans.push(plan);
        }
        if let Some((d, _)) = lower {
            descent(r, &q, to, d)?;
        }
        if settle.is_some_and(|d| !settles_clear(r, held, &q, to, d)) {
            return None;
        }
        Some(plans)
    };
    let q0 = r.q.clone();
    if let Some(plans) = plan_route(r, &q0, &[*from, *to]) {
        return Some((plans, String::new()));
    }
    // Another posture of the arm, taken with the object held still, may carry it straight.
    let here = r.world.chain.fk(&q0);
    if let Ok(goals) = r.world.chain.ik_solutions(&here, &q0) {
        for g in goals.iter().take(12) {
            let Some(motion) = r.self_motion(&q0, g, &here) else {
                continue;
            };
            if !carry_clear(r, held, &motion) {
                continue;
            }
            if let Some(plans) = plan_route(r, g, &[*from, *to]) {
                return Some((
                    [vec![motion], plans].concat(),
                    "; changed the arm's posture to carry it straight".into(),
                ));
            }
        }
    }
    // Detours, shortest first.
    let (a, b) = (from.translation, to.translation);
    let across = b - a;
    let side = DVec3::new(-across.y, across.x, 0.0).normalize_or_zero();
    let mid = Iso3::from_parts((a + b) / 2.0, from.rotation.slerp(to.rotation, 0.5));
    let shifted = |p: &Iso3, d: DVec3| Iso3::from_parts(p.translation + d, p.rotation);
    let mut routes: Vec<(String, Vec<Iso3>)> = Vec::new();
    for h in [0.08, 0.16] {
        let up = DVec3::Z * h;
        routes.push((
            format!("over the top, {:.0} mm up", h * 1000.0),
            vec![*from, shifted(from, up), shifted(to, up), *to],
        ));
    }
    for d in [0.1, 0.2] {
        for s in [1.0, -1.0] {
            for h in [0.0, 0.08] {
                let off = side * s * d + DVec3::Z * h;
                routes.push((
                    format!(
                        "round the side, {:.0} mm off the straight line and {:.0} mm up",
                        d * 1000.0,
                        h * 1000.0
                    ),
                    vec![*from, shifted(&mid, off), *to],
                ));
            }
        }
    }
    let length = |v: &[Iso3]| {
        v.windows(2)
            .map(|w| (w[1].translation - w[0].translation).length())
            .sum::<f64>()
    };
    routes.sort_by(|x, y| length(&x.1).total_cmp(&length(&y.1)));
    routes.into_iter().find_map(|(what, via)| {
        plan_route(r, &q0, &via).map(|plans| {
            (
                plans,
                format!("; carried {what}, the straight line being blocked"),
            )
        })
    })
}

/// The best `n` inverse-kinematics solutions for `target` (far from the joint limits, near the
/// preferred posture), nearest the arm's commanded joints first.
fn nearest_solutions(r: &Runner, target: &Iso3, n: usize) -> Result<Vec<Vec<f64>>, StepError> {
    let mut goals = r
        .world
        .chain
        .ik_solutions(target, &r.q)
        .map_err(|e| StepError::Failed(StepFailure(e.to_string())))?;
    goals.truncate(n);
    goals.sort_by(|a, b| max_joint_delta(a, &r.q).total_cmp(&max_joint_delta(b, &r.q)));
    Ok(goals)
}

/// A collision-free joint-space move to `target`: to the nearest of the good inverse-kinematics
/// solutions whose move keeps the arm clear of the scene (None when every one collides).
fn free_move(
    r: &Runner,
    target: &Iso3,
    ignore: &[usize],
) -> Result<Option<Vec<Vec<f64>>>, StepError> {
    Ok(nearest_solutions(r, target, 12)?.into_iter().find_map(|g| {
        let plan = r.plan_joint_move(&r.q.clone(), &g, JOINT_RATE);
        r.world
            .path_hit(&plan, ignore, FREE_CLEARANCE, CHECK_STRIDE)
            .is_none()
            .then_some(plan)
    }))
}

/// Among good inverse-kinematics solutions for `target`, the one nearest the arm's commanded
/// joints.
fn nearest_roomy(r: &Runner, target: &Iso3) -> Result<Vec<f64>, StepError> {
    Ok(nearest_solutions(r, target, 8)?.swap_remove(0))
}

/// Largest tilt (rad) of a carried object from its posture at the start of a sampled carry.
pub const CARRY_TILT: f64 = 0.06;
/// Joint speed (rad/s) of sampled free moves, which may pass close to things.
pub const SAMPLED_JOINT_RATE: f64 = 1.0;
/// Joint speed (rad/s) of sampled carries.
pub const CARRY_JOINT_RATE: f64 = 0.6;

/// A clear joint-space path from the commanded joints to one of `goals`, found by sampling
/// (see [`super::plan`]) and timed as one motion at `rate`. With `held`, the held object moves
/// with the tool, clear of the scene, and stays as upright as it is now.
fn sampled_route(
    r: &Runner,
    goals: &[Vec<f64>],
    held: Option<&Held>,
    ignore: &[usize],
    rate: f64,
) -> Option<Vec<Vec<f64>>> {
    let chain = &r.world.chain;
    let start = r.q.clone();
    let tool = chain.fk(&start);
    // The world's up in the tool frame, to be kept up while carrying.
    let axis = tool.rotation.inverse() * DVec3::Z;
    let tilt0 = chain.axis_tilt(&start, axis, DVec3::Z);
    let project = |q: &mut [f64]| chain.project_axis(q, axis, DVec3::Z, 0.01, 30);
    // A start already close to something may leave it, at a smaller clearance.
    let margins = match held {
        Some(_) => [CARRY_CLEARANCE, 0.002],
        None => [2.0 * FREE_CLEARANCE, FREE_CLEARANCE],
    };
    for margin in margins {
        let check = r
            .world
            .clearance(ignore, held.map(|h| (h.entity, h.body)), margin);
        let valid = |q: &[f64]| {
            (held.is_none() || chain.axis_tilt(q, axis, DVec3::Z) <= tilt0 + CARRY_TILT)
                && check.hit(q).is_none()
        };
        if !valid(&start) {
            continue;
        }
        let query = crate::plan::rrt::Query {
            chain,
            valid: &valid,
            project: held.map(|_| &project as &dyn Fn(&mut [f64]) -> bool),
            resolution: 0.025,
            step: 0.1,
            max_samples: 20000,
            seed: 0x1f0,
        };
        let Some(path) = query.connect_goals(&start, goals) else {
            continue;
        };
        let path = query.shortcut(path, 100);
        return Some(crate::plan::rrt::timed(&path, rate, r.world.dt));
    }
    None
}

/// Where the next step carries the held object on: the tool pose it carries it to, the grasp
/// kept as it is now.
fn next_carry(r: &Runner, held: &Held, rest: &[Step]) -> Option<Iso3> {
    let n = rest.first().filter(|n| {
        n.action == Action::MoveObject && n.object.as_deref() == Some(held.name.as_str())
    })?;
    let tool_in_obj = r.world.body_pose(held.body).inverse() * r.world.tool_pose();
    Some(n.target?.to_dpose() * tool_in_obj)
}

/// A sampled carry of the held object to tool pose `to` (see [`sampled_route`]).
fn sampled_carry(r: &Runner, held: &Held, to: &Iso3, rest: &[Step]) -> Option<Route> {
    let mut goals = r.world.chain.ik_solutions(to, &r.q).ok()?;
    // A carry onto a surface ends in a posture from which the object can be lowered.
    if let Some((d, _)) = lowering(rest) {
        let lower = line(to, &translated(to, DVec3::Z * -d));
        goals = preferred(goals, |g| r.reachable_fraction(g, &lower) >= 1.0);
    }
    // A carry that the next one goes on from (into an opening) ends in a posture from which
    // that one goes straight and clear: else the arm must swing round with the object again.
    if let Some(then) = next_carry(r, held, rest) {
        let next = line(to, &then);
        let lower = lowering_after_next(rest);
        goals = preferred(goals, |g| next_clear(r, held, g, &next, lower));
    }
    let plan = sampled_route(r, &goals, Some(held), &[], CARRY_JOINT_RATE)?;
    let seconds = plan.len() as f64 * r.world.dt;
    Some((
        vec![plan],
        format!("; carried in joint space by a sampled route ({seconds:.1} s), the tool paths being blocked"),
    ))
}

/// Where no clear route is found: the straight carry when it only comes nearer to something
/// than the planner's clearance, else a sampled carry when one is found, else None (the
/// straight carry, for the physics to decide).
fn touching_carry(r: &Runner, held: &Held, from: &Iso3, to: &Iso3, rest: &[Step]) -> Option<Route> {
    let path = line(from, to);
    if let Some(plan) = r.try_plan(&path, Runner::path_duration(&path, CARRY_SPEED)) {
        let touches = r
            .world
            .carry_path_hit(&plan, (held.entity, held.body), 0.0, 1)
            .is_some();
        if !touches {
            return Some((
                vec![plan],
                "; carried straight, nearer to the scene than the planner's clearance".into(),
            ));
        }
    }
    sampled_carry(r, held, to, rest)
}

/// The goal postures that `keep` accepts, or all of them where it accepts none.
fn preferred(goals: Vec<Vec<f64>>, keep: impl Fn(&[f64]) -> bool) -> Vec<Vec<f64>> {
    let good: Vec<Vec<f64>> = goals.iter().filter(|g| keep(g)).cloned().collect();
    if good.is_empty() {
        goals
    } else {
        good
    }
}

/// A sampled free move to tool pose `target` (see [`sampled_route`]).
fn sampled_move(r: &Runner, target: &Iso3, ignore: &[usize]) -> Option<Vec<Vec<f64>>> {
    let goals = r.world.chain.ik_solutions(target, &r.q).ok()?;
    sampled_route(r, &goals, None, ignore, SAMPLED_JOINT_RATE)
}
