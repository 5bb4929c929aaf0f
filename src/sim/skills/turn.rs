//! Turning a held handle about its hinge (open_by_rotate, close_by_rotate): along the arc as
//! far as the arm follows it, taking the handle again where it runs out of room.

use super::*;

/// open_by_rotate and close_by_rotate: turn the held handle about the step's hinge.
pub(super) struct Turn;

impl Skill for Turn {
    fn needs_held(&self) -> bool {
        true
    }

    fn run(&self, r: &mut Runner, step: &Step, rest: &[Step]) -> Result<String, StepError> {
        let object = step.object.as_deref().unwrap_or("");
        let Some(Joint::Revolute {
            axis,
            point,
            radius,
            angle,
        }) = step.joint
        else {
            return fail("needs a revolute joint");
        };
        // A hinge felt in an earlier turn of this handle stands for the task's estimate.
        r.feel = None;
        let (mut axis, mut point) = r.felt_hinges.get(object).copied().unwrap_or((
            DVec3::from_array(axis).normalize(),
            DVec3::from_array(point),
        ));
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
        let speed = r.params().turn_speed;
        // Turn as far as the arm can follow the arc; where it runs out of room, let go and
        // take the handle again in a posture that can go on (at most `skills.max_regrasps` times).
        let planned = angle;
        let mut remaining = angle;
        let mut done = 0.0;
        let mut regrasps = 0;
        let small = 0.5f64.to_radians();
        loop {
            let from = r.world.tool_pose();
            let arc = move |a: f64| ToolPath::Arc {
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
                // Where the hinge has not been felt yet, the turn feels it on the way.
                let max_off = r.params().feel_hinge;
                if !r.felt_hinges.contains_key(object) && max_off > 0.0 {
                    r.feel = Some(Feeling::within(max_off));
                }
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
                if let Some((a, p)) = r.feel.take().and_then(|f| f.felt) {
                    notes.push_str(&format!(
                        "; felt the hinge {:.0} mm and {:.1} degrees from the given one",
                        radial(p, point, axis).length() * 1000.0,
                        a.angle_between(axis).to_degrees()
                    ));
                    (axis, point) = (a, p);
                    r.felt_hinges.insert(object.to_string(), (a, p));
                }
                match turned {
                    Ok(()) => {
                        done += part;
                        remaining -= part;
                    }
                    // Not where the handle slipped or was lost: that fails the step.
                    Err(StepError::Failed(_))
                        if !r.grasp_failed && regrasps < r.params().max_regrasps => {}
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
            if regrasps >= r.params().max_regrasps {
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
                r.move_along(back, r.params().free_speed, &never)?;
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
}

/// How far (rad) a closing of the handle `object`, taken with the tool at `tool`, turns about
/// the axis through `point`: back to where the robot took the handle when it opened it (a
/// door may swing on a little after it is let go, or the robot opened it farther than the
/// task asked), else no further than the robot itself turned it open, else `angle`; and a
/// note where that is not `angle`.
pub(super) fn closing_angle(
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
