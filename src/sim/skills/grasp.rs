//! Grasping: the approach and grasp planned among candidate postures (clear of the scene, with
//! room for what follows), the final approach, and a force-limited close of the fingers.

use super::*;

/// grasp_object: approach the step's object and close the fingers on it.
pub(super) struct Grasp;

impl Skill for Grasp {
    fn needs_held(&self) -> bool {
        false
    }

    fn run(&self, r: &mut Runner, step: &Step, rest: &[Step]) -> Result<String, StepError> {
        let object = step.object.as_deref().unwrap_or("");
        grasp(r, step, object, rest)
    }
}

/// The tool pose a grasp step aims at: the scene's grasp of the object where it is now, or the
/// step's own target, moved by the robot's grasp offset. A grasp on an upright object's axis (a cup) takes the approach the task
/// gives at the point where the object is now, which the robot may have set down a little
/// away from where the demonstration had it.
pub(super) fn grasp_target(r: &Runner, step: &Step) -> Option<Iso3> {
    let g = r.scene.grasp(step.object.as_deref()?)?;
    let body = r.world.object_body(&g.object, g.link.as_deref())?;
    let link_pose = r.world.body_pose(body);
    let (at_object, _) = r.scene.grasp_tool_pose(g, &link_pose);
    let Some(t) = step.target else {
        return Some(r.scene.robot_grasp_pose(&at_object));
    };
    let t = t.to_dpose();
    let on_axis = g.link.is_none() && g.point[0].abs() < 1e-9 && g.point[1].abs() < 1e-9;
    let upright = (link_pose.rotation * DVec3::Z).z > 0.99;
    let tool = if on_axis && upright {
        Iso3::from_parts(at_object.translation, t.rotation)
    } else {
        t
    };
    // The robot's own offset, in the tool frame it takes the grasp with.
    Some(r.scene.robot_grasp_pose(&tool))
}

/// A planned grasp: ((collision-free, the whole follow-up can be followed, its carries keep
/// the arm clear, the part of it that can be followed), limit margin, approach plan, final
/// approach plan, grasp pose).
pub(super) type GraspCandidate = (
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
pub(super) fn plan_grasp(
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
                    translated(&at, DVec3::Z * n.distance.unwrap_or(r.params().lift))
                }
                (Action::AttachToPlane, _) => {
                    // It stops at the surface: down to it (and a little farther), where the
                    // scene says where that is, else half the descent.
                    let d = n.distance.unwrap_or(r.params().descent);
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
                    let back = at.rotation * DVec3::Z * -n.distance.unwrap_or(r.params().retreat);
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
                    .path_hit(&qs, &own, r.params().free_clearance, CHECK_STRIDE)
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
        let pre = translated(&t, approach * -r.params().approach);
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
                firsts.push(r.plan_joint_move(&r.q.clone(), &g, r.params().joint_rate));
                let mut q_high = g.clone();
                if r.world.chain.ik_iterate(&high, &mut q_high, 100) {
                    let duration = Runner::path_duration(&descent, r.params().free_speed);
                    if let Some(down) = r.try_plan_from(&q_high, &descent, duration) {
                        let mut p = r.plan_joint_move(&r.q.clone(), &q_high, r.params().joint_rate);
                        p.extend(down.iter().cloned());
                        firsts.push(p);
                        // By way of the home posture, where the arm stands clear of it all.
                        let home = r.scene.robot_config.home.clone();
                        let mut p = r.plan_joint_move(&r.q.clone(), &home, r.params().joint_rate);
                        p.extend(r.plan_joint_move(&home, &q_high, r.params().joint_rate));
                        p.extend(down);
                        firsts.push(p);
                    }
                }
            }
        } else {
            // (Where only the room at the object is asked, the postures of the approach pose
            // are what counts, not the straight ways there.)
            if !room_only {
                if let Some(p) = r.try_plan(&l1, Runner::path_duration(&l1, r.params().free_speed))
                {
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
                if let Some(mut p) =
                    r.try_plan(&roll, Runner::path_duration(&roll, r.params().free_speed))
                {
                    let q = p.last().cloned().unwrap_or_else(|| r.q.clone());
                    if let Some(p2) =
                        r.try_plan_from(&q, &on, Runner::path_duration(&on, r.params().free_speed))
                    {
                        p.extend(p2);
                        firsts.push(p);
                    }
                }
            }
            match nearest_solutions(r, &pre, 12) {
                Ok(goals) => {
                    for g in goals {
                        firsts.push(r.plan_joint_move(&r.q.clone(), &g, r.params().joint_rate));
                    }
                }
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        let l2_time = Runner::path_duration(&l2, r.params().approach_speed);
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
                .path_hit(&p1, &[], r.params().free_clearance, CHECK_STRIDE)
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
pub(super) fn grasp(
    r: &mut Runner,
    step: &Step,
    object: &str,
    rest: &[Step],
) -> Result<String, StepError> {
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
    if let Some(why) = too_wide(r, &g) {
        return fail(why);
    }
    if r.world.gripper_closed() {
        r.world.set_gripper(false);
        r.wait(0.3)?;
    }
    let (best, first_err) = plan_grasp(r, &g, object, body, target, rest, false);
    let Some((_, _, p1, mut p2, t)) = best else {
        return Err(first_err.unwrap_or_else(|| {
            StepError::Failed(crate::sim::execute::StepFailure("no grasp".into()))
        }));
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
        if let Some(p) = r.try_plan(
            &line,
            Runner::path_duration(&line, r.params().approach_speed),
        ) {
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

/// Where a free round object (a cylinder or a sphere) is wider than the two fingers open
/// (each opens by the finger joint's open position), why it cannot be taken.
fn too_wide(r: &Runner, g: &crate::scene::GraspConfig) -> Option<String> {
    if g.link.is_some() {
        return None;
    }
    let c = &r.scene.object(&g.object)?.config;
    let width = 2.0 * c.cylinder.map(|cy| cy.radius).or(c.sphere)?;
    let span = 2.0 * r.world.finger_range.1;
    (width > span).then(|| {
        format!(
            "the {} is {:.0} mm across, wider than the fingers open ({:.0} mm)",
            g.object,
            width * 1000.0,
            span * 1000.0
        )
    })
}

/// How a grasp's approach is looked for.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum Pass {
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

/// Postures for the start of `approach` (a grasp's final approach) from which the arm can do
/// the grasp and the whole `follow_up` up to its last carry clear of the scene: found by
/// following them backwards from clear postures at the end of that carry.
pub(super) fn backward_postures(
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
            .path_hit(qs, own, r.params().free_clearance, CHECK_STRIDE)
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
