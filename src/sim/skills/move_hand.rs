//! A free move of the tool to a pose: straight where the arm can follow the line clear of the
//! scene, else in joint space; either way round the approach, and lowered into reach where
//! another motion follows.

use super::*;

/// move_hand: the tool to the step's pose, the hand empty or not.
pub(super) struct MoveHand;

impl Skill for MoveHand {
    fn needs_held(&self) -> bool {
        false
    }

    fn run(&self, r: &mut Runner, step: &Step, rest: &[Step]) -> Result<String, StepError> {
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
        let straight = r.plan(&line, Runner::path_duration(&line, r.params().free_speed));
        match straight {
            Ok(plan)
                if r.world
                    .path_hit(&plan, &[], r.params().free_clearance, CHECK_STRIDE)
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
                        r.plan_joint_move(&r.q.clone(), &goal, r.params().joint_rate)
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
pub(super) fn skip_via(miss: &crate::plan::IkError, rest: &[Step]) -> Option<String> {
    (leads_on(rest) && miss.position_error_mm < VIA_SKIP_DISTANCE * 1000.0)
        .then(|| format!("left out, the way on being planned from here: {miss}"))
}

/// Whether the next step is a motion that plans its own way from wherever the arm is.
pub(super) fn leads_on(rest: &[Step]) -> bool {
    rest.first()
        .is_some_and(|n| matches!(n.action, Action::MoveHand | Action::GraspObject))
}

/// The orientation of the grasp that the free moves at the head of `rest` lead to.
pub(super) fn grasp_ahead(r: &Runner, rest: &[Step]) -> Option<DQuat> {
    let step = rest.iter().find(|s| s.action != Action::MoveHand)?;
    if step.action != Action::GraspObject {
        return None;
    }
    grasp_target(r, step).map(|t| t.rotation)
}
