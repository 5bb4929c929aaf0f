//! Lifting a held object off the surface it stands on.

use super::*;

/// detach_from_plane: lift the held object off its surface.
pub(super) struct Lift;

impl Skill for Lift {
    fn needs_held(&self) -> bool {
        true
    }

    fn run(&self, r: &mut Runner, step: &Step, _rest: &[Step]) -> Result<String, StepError> {
        let object = step.object.as_deref().unwrap_or("");
        let surface = &step.surfaces[0];
        let tool = r.world.tool_pose();
        let up = DVec3::Z * step.distance.unwrap_or(r.params().lift);
        r.move_along(
            ToolPath::Line {
                from: tool,
                to: translated(&tool, up),
            },
            r.params().lift_speed,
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
}
