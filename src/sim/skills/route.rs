//! Planning routes for the arm without stepping the physics (every function here takes the
//! runner read-only): nearest IK solutions, joint-space moves clear of the scene, carries
//! kept upright, and sampled routes (RRT-Connect) where the straight ones are blocked.

use super::*;

/// Joint plans to follow one after another, and what they do in words.
pub(super) type Route = (Vec<Vec<Vec<f64>>>, String);

/// A clear route for carrying the held object from `from` to `to`: straight, after a change
/// of posture, or the shortest clear detour, over the top or round either side, ending, with
/// `lower`, where the arm can go on to lower the object that far (None when there is none;
/// the note is "" when straight).
pub(super) fn carry_route(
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
            let plan = r.try_plan_from(
                &q,
                &path,
                Runner::path_duration(&path, r.params().carry_speed),
            )?;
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
pub(super) fn nearest_solutions(
    r: &Runner,
    target: &Iso3,
    n: usize,
) -> Result<Vec<Vec<f64>>, StepError> {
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
pub(super) fn free_move(
    r: &Runner,
    target: &Iso3,
    ignore: &[usize],
) -> Result<Option<Vec<Vec<f64>>>, StepError> {
    Ok(nearest_solutions(r, target, 12)?.into_iter().find_map(|g| {
        let plan = r.plan_joint_move(&r.q.clone(), &g, r.params().joint_rate);
        r.world
            .path_hit(&plan, ignore, r.params().free_clearance, CHECK_STRIDE)
            .is_none()
            .then_some(plan)
    }))
}

/// Among good inverse-kinematics solutions for `target`, the one nearest the arm's commanded
/// joints.
pub(super) fn nearest_roomy(r: &Runner, target: &Iso3) -> Result<Vec<f64>, StepError> {
    Ok(nearest_solutions(r, target, 8)?.swap_remove(0))
}

/// Largest tilt (rad) of a carried object from its posture at the start of a sampled carry.
pub const CARRY_TILT: f64 = 0.06;

/// Joint speed (rad/s) of sampled free moves, which may pass close to things.
pub const SAMPLED_JOINT_RATE: f64 = 1.0;

/// Joint speed (rad/s) of sampled carries.
pub const CARRY_JOINT_RATE: f64 = 0.6;

/// A clear joint-space path from the commanded joints to one of `goals`, found by sampling
/// (see [`crate::plan::rrt`]) and timed as one motion at `rate`. With `held`, the held object moves
/// with the tool, clear of the scene, and stays as upright as it is now.
pub(super) fn sampled_route(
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
        None => [2.0 * r.params().free_clearance, r.params().free_clearance],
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

/// A sampled carry of the held object to tool pose `to` (see [`sampled_route`]).
pub(super) fn sampled_carry(r: &Runner, held: &Held, to: &Iso3, rest: &[Step]) -> Option<Route> {
    let mut goals = r.world.chain.ik_solutions(to, &r.q).ok()?;
    // A carry onto a surface ends in a posture from which the object can be lowered.
    if let Some((d, _)) = lowering(r, rest) {
        let lower = line(to, &translated(to, DVec3::Z * -d));
        goals = preferred(goals, |g| r.reachable_fraction(g, &lower) >= 1.0);
    }
    // A carry that the next one goes on from (into an opening) ends in a posture from which
    // that one goes straight and clear: else the arm must swing round with the object again.
    if let Some(then) = next_carry(r, held, rest) {
        let next = line(to, &then);
        let lower = lowering_after_next(r, rest);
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
pub(super) fn touching_carry(
    r: &Runner,
    held: &Held,
    from: &Iso3,
    to: &Iso3,
    rest: &[Step],
) -> Option<Route> {
    let path = line(from, to);
    if let Some(plan) = r.try_plan(&path, Runner::path_duration(&path, r.params().carry_speed)) {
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
pub(super) fn preferred(goals: Vec<Vec<f64>>, keep: impl Fn(&[f64]) -> bool) -> Vec<Vec<f64>> {
    let good: Vec<Vec<f64>> = goals.iter().filter(|g| keep(g)).cloned().collect();
    if good.is_empty() {
        goals
    } else {
        good
    }
}

/// A sampled free move to tool pose `target` (see [`sampled_route`]).
pub(super) fn sampled_move(r: &Runner, target: &Iso3, ignore: &[usize]) -> Option<Vec<Vec<f64>>> {
    let goals = r.world.chain.ik_solutions(target, &r.q).ok()?;
    sampled_route(r, &goals, None, ignore, SAMPLED_JOINT_RATE)
}
