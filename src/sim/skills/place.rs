//! Lowering a held object onto a surface until it rests there.

use super::*;

/// attach_to_plane: lower the held object until it rests on the surface.
pub(super) struct Place;

impl Skill for Place {
    fn needs_held(&self) -> bool {
        true
    }

    fn run(&self, r: &mut Runner, step: &Step, _rest: &[Step]) -> Result<String, StepError> {
        let object = step.object.as_deref().unwrap_or("");
        let surface = step.surfaces[0].clone();
        let (Some(o), Some(s)) = (
            grasp_entity(&r.world, r.scene, object),
            surface_entity(&r.world, r.scene, &surface),
        ) else {
            return fail(format!("{object} or {surface} has no body"));
        };
        let tool = r.world.tool_pose();
        let down = DVec3::Z * -step.distance.unwrap_or(r.params().descent);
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
            r.try_plan(
                &path,
                Runner::path_duration(&path, r.params().contact_speed),
            )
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
                r.move_along(
                    line(&tool, &translated(&tool, down)),
                    r.params().contact_speed,
                    &stop,
                )?;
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
}

/// How much farther (m) than the held object's bottom is above a surface the arm must be able
/// to lower it, for the object to come down on it (the descent stops at the touch).
pub const SETTLE_MARGIN: f64 = 0.01;

/// How near (m) the arm may come to the scene while it lowers a held object onto a surface.
pub const LOWER_CLEARANCE: f64 = 0.003;

/// Whether the arm, from joints `q` with the tool at `to`, can lower the held object by `drop`
/// (m) keeping [`LOWER_CLEARANCE`] from the scene (the object itself left out).
pub(super) fn settles_clear(r: &Runner, held: &Held, q: &[f64], to: &Iso3, drop: f64) -> bool {
    descent(r, q, to, drop).is_some_and(|plan| {
        r.world
            .path_hit(&plan, &[held.entity], LOWER_CLEARANCE, CHECK_STRIDE)
            .is_none()
    })
}

/// How far (m) the held object, carried to tool pose `to`, comes down before it stands on
/// `surface` (None when the scene does not say where the surface or the object's bottom is).
pub(super) fn drop_to(r: &Runner, held: &Held, to: &Iso3, surface: &str) -> Option<f64> {
    let (top, _) = crate::scene::surface_top(r.scene, surface)?;
    let obj_in_tool = r.world.tool_pose().inverse() * r.world.body_pose(held.body);
    let c = (*to * obj_in_tool).translation;
    let bottom = c.z - crate::scene::half_height(r.scene, &held.name)?;
    Some((bottom - top.z).max(0.0))
}
