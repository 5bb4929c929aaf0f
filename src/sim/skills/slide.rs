//! Sliding a held handle along its joint (open_by_slide, close_by_slide).

use super::*;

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
        let d = DVec3::from_array(direction).normalize() * travel * sign;
        let tool = r.world.tool_pose();
        r.move_compliant(
            ToolPath::Line {
                from: tool,
                to: translated(&tool, d),
            },
            r.params().turn_speed,
        )?;
        Ok(format!("slid {object} by {:.0} mm", travel * sign * 1000.0))
    }
}
