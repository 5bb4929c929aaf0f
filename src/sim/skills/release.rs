//! Letting go: the fingers open and the tool backs off along its approach, or, where that is
//! too cramped, moves off in joint space.

use super::*;

/// release_object: let go of the held object and back off.
pub(super) struct Release;

impl Skill for Release {
    fn needs_held(&self) -> bool {
        true
    }

    fn run(&self, r: &mut Runner, step: &Step, _rest: &[Step]) -> Result<String, StepError> {
        let object = step.object.as_deref().unwrap_or("");
        let released = r.held.as_ref().map(|h| h.entity);
        r.held = None;
        r.let_go()?;
        let tool = r.world.tool_pose();
        let distance = step.distance.unwrap_or(r.params().retreat);
        let line = |d: f64| ToolPath::Line {
            from: tool,
            to: translated(&tool, tool.rotation * DVec3::Z * -d),
        };
        // A cramped arm may back off only part of the way; the next move goes on from there.
        let mut reach = r.reachable_fraction(&r.q.clone(), &line(distance));
        if reach >= 1.0 {
            match r.move_along(line(distance), r.params().free_speed, &never) {
                Ok(_) => return Ok(format!("released {object}")),
                // A line that cannot be timed (a wrist near its limits): in joint space.
                Err(StepError::Failed(_)) => reach = 0.0,
                Err(e) => return Err(e),
            }
        }
        let mut d = distance * (reach - 0.05).max(0.0);
        if d > 0.005 {
            match r.move_along(line(d), r.params().free_speed, &never) {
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
}
