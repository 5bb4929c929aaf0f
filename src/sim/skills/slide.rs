//! Sliding a held handle along its joint (open_by_slide, close_by_slide).

use super::*;

/// A closing slide at least this fraction of the way back to where the part was taken closed
/// closes it.
pub const FULL_CLOSE: f64 = 0.75;

/// open_by_slide and close_by_slide: slide the held handle along the step's joint.
pub(super) struct Slide;

impl Skill for Slide {
    fn needs_held(&self) -> bool {
        true
    }

    fn run(&self, r: &mut Runner, step: &Step, _rest: &[Step]) -> Result<String, StepError> {
        let object = step.object.as_deref().unwrap_or("");
        let Some(Joint::Prismatic { direction, travel }) = step.joint else {
            return fail("needs a prismatic joint");
        };
        let sign = step.action.opening_sign();
        let dir = DVec3::from_array(direction).normalize();
        let tool = r.world.tool_pose();
        // Closing that goes most of the way back pushes the handle back to where the robot
        // took it when it opened the part (the demonstration's push may fall short of that
        // by the tracker's noise); else it goes by the task's travel.
        let mut travel = travel;
        let mut note = String::new();
        if sign > 0.0 {
            r.closed_at
                .entry(object.to_string())
                .or_insert(tool.translation);
        } else if let Some(&c) = r.closed_at.get(object) {
            let back = (tool.translation - c).dot(dir);
            if back > 0.0 && travel >= FULL_CLOSE * back {
                if (back - travel).abs() > 0.005 {
                    note = format!(
                        "; pushed back by {:.0} mm, to where the handle was taken closed, not {:.0}",
                        back * 1000.0,
                        travel * 1000.0
                    );
                }
                travel = back;
            }
        }
        r.move_compliant(
            ToolPath::Line {
                from: tool,
                to: translated(&tool, dir * travel * sign),
            },
            r.params().turn_speed,
        )?;
        Ok(format!(
            "slid {object} by {:.0} mm{note}",
            travel * sign * 1000.0
        ))
    }
}
