//! Carrying a held object to a pose: clear routes (straight, via points aside, sampled), a
//! posture from which the next carry goes on clear, and a put short of a blocked target.

use super::*;

/// move_object: carry the held object to the step's pose.
pub(super) struct Carry;

impl Skill for Carry {
    fn needs_held(&self) -> bool {
        true
    }

    fn run(&self, r: &mut Runner, step: &Step, rest: &[Step]) -> Result<String, StepError> {
        let object = step.object.as_deref().unwrap_or("");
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
                let lower = lowering_after_next(r, rest);
                match carry_into_posture_for(r, &held, &tool, &to, &then, lower)? {
                    Some(note) => Some(note),
                    None => via_aside(r, &held, &tool, &to, &then, lower)?,
                }
            }
            None => None,
        };
        let detour = match prepared {
            Some(note) => note,
            None => match carry_route(r, &held, &tool, &to, lowering(r, rest))
                .or_else(|| short_of(r, &held, object, &tool, &to, rest))
                .or_else(|| touching_carry(r, &held, &tool, &to, rest))
            {
                Some((plans, note)) => {
                    follow_all(r, &plans)?;
                    note
                }
                // For the physics to decide.
                None => {
                    r.move_along(line(&tool, &to), r.params().carry_speed, &never)?;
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
}

/// Clearance the planner keeps between the arm or the carried object and the scene (m).
pub const CARRY_CLEARANCE: f64 = 0.008;

/// Whether the arm and the object it holds keep clear of the scene along `qs`.
pub(super) fn carry_clear(r: &Runner, held: &Held, qs: &[Vec<f64>]) -> bool {
    r.world
        .carry_path_hit(qs, (held.entity, held.body), CARRY_CLEARANCE, CHECK_STRIDE)
        .is_none()
}

/// How far short of a blocked put the arm may set the object down, in steps (m).
pub const SHORT_PUT_STEPS: [f64; 6] = [0.02, 0.04, 0.06, 0.08, 0.1, 0.12];

/// Where a carry onto a surface (the next step lowers the object onto it) is blocked all the
/// way, a clear route to a spot short of the target along the carry, where the object still
/// stands wholly over that surface: the contact states the task asks for do not depend on the
/// last few centimetres, the arm's reach does.
pub(super) fn short_of(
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
    let (top, half) = surface_top_now(r, surface)?;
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
pub(super) fn carry_into_posture_for(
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
        .try_plan(
            &carry,
            Runner::path_duration(&carry, r.params().carry_speed),
        )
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
        let Some(last) = r.try_plan_from(
            &q_up,
            &down,
            Runner::path_duration(&down, r.params().carry_speed),
        ) else {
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
pub(super) fn next_clear(
    r: &Runner,
    held: &Held,
    q: &[f64],
    next: &ToolPath,
    lower: Option<f64>,
) -> bool {
    let lowers_from = |end: &[f64], at: &Iso3, d: f64| descent(r, end, at, d).is_some();
    let whole = r
        .try_plan_from(q, next, Runner::path_duration(next, r.params().carry_speed))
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
    let steps = crate::sim::execute::REACH_STEPS as f64;
    SHORT_PUT_STEPS.iter().any(|&short| {
        let s = 1.0 - short / length;
        let k = (s * steps).round() as usize;
        k >= 1 && k <= qs.len() && lowers_from(&qs[k - 1], &next.at(k as f64 / steps), d)
    })
}

/// Where the step after the next lowers the held object onto a surface, the descent it plans
/// (m).
pub(super) fn lowering_after_next(r: &Runner, rest: &[Step]) -> Option<f64> {
    lowering(r, rest.get(1..).unwrap_or_default()).map(|(d, _)| d)
}

/// Offsets (m) of a carry's via point tried where the arm cannot pass through it clear of
/// the scene: back from the next carry's way, to either side of it, and up.
pub(super) const VIA_SHIFTS: [(f64, f64, f64); 8] = [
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
pub(super) fn via_aside(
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

/// When the next step lowers the held object onto a surface, the descent it plans (m) and
/// the surface: the arm must be able to plan the descent from the end of a carry, though the
/// object stops at the surface.
pub(super) fn lowering<'s>(r: &Runner, rest: &'s [Step]) -> Option<(f64, Option<&'s str>)> {
    rest.first()
        .filter(|n| n.action == Action::AttachToPlane)
        .map(|n| {
            (
                n.distance.unwrap_or(r.params().descent),
                n.surfaces.first().map(String::as_str),
            )
        })
}

/// Where the next step carries the held object on: the tool pose it carries it to, the grasp
/// kept as it is now.
pub(super) fn next_carry(r: &Runner, held: &Held, rest: &[Step]) -> Option<Iso3> {
    let n = rest.first().filter(|n| {
        n.action == Action::MoveObject && n.object.as_deref() == Some(held.name.as_str())
    })?;
    let tool_in_obj = r.world.body_pose(held.body).inverse() * r.world.tool_pose();
    Some(n.target?.to_dpose() * tool_in_obj)
}
