//! What a frame shows: the colliders of a physics world as meshes on named bodies, each body
//! at a pose, plus marker spheres (the demonstrator's hands). Built once from a world (the
//! shapes are tessellated then); poses change per frame.

use super::mesh::{shape_mesh, Mesh};
use super::RenderError;
use crate::geom::{to_f64, Iso3};
use crate::sim::world::World;
use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::glamx::DVec3;
use std::sync::Arc;

/// An sRGB colour, 8 bits per channel.
pub type Rgb = [u8; 3];

/// The background colour.
pub const BACKGROUND: Rgb = [206, 219, 232];
/// The colour of the left hand's marker.
pub const LEFT_HAND: Rgb = [52, 110, 235];
/// The colour of the right hand's marker.
pub const RIGHT_HAND: Rgb = [36, 178, 84];
/// Radius of a hand marker (m).
pub const HAND_RADIUS: f64 = 0.035;

/// The colour an entity (a collision name such as "cup", "door", "microwave_floor", or
/// "robot" / "gripper") is drawn in.
pub fn entity_color(entity: &str) -> Rgb {
    match entity {
        "cup" => [222, 74, 36],
        "door" => [58, 62, 74],
        "handle" => [150, 156, 170],
        "table" | "table_top" => [168, 124, 80],
        "robot" => [236, 236, 232],
        "gripper" => [96, 98, 104],
        e if e.starts_with("microwave") => [196, 198, 204],
        other => hashed_color(other),
    }
}

/// A stable, saturated colour for a name nothing else claims.
fn hashed_color(name: &str) -> Rgb {
    // FNV-1a: the same name gives the same colour on every machine.
    let mut h: u32 = 0x811c_9dc5;
    for b in name.bytes() {
        h ^= b as u32;
        h = h.wrapping_mul(0x0100_0193);
    }
    let hue = (h % 360) as f64;
    let (s, v) = (0.55, 0.85);
    let c = v * s;
    let x = c * (1.0 - ((hue / 60.0) % 2.0 - 1.0).abs());
    let (r, g, b) = match (hue / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = v - c;
    [r, g, b].map(|ch| ((ch + m) * 255.0).round() as u8)
}

/// A rigid body of the frame: its name ("robot/<link>", "<object>/<link>" or "<object>",
/// as in a sim run's frames) and its pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Frame name.
    pub name: String,
    /// Pose in the world.
    pub pose: Iso3,
}

/// One collider drawn on a body.
#[derive(Clone, Debug)]
pub struct Part {
    /// Index of its body in [`DrawScene::bodies`].
    pub body: usize,
    /// The entity it belongs to (its collision name in contact states).
    pub entity: String,
    /// Pose of the collider in its body's frame.
    pub local: Iso3,
    /// Its surface in the collider's frame.
    pub mesh: Arc<Mesh>,
    /// Its colour.
    pub color: Rgb,
}

/// A sphere drawn at a point (e.g. a tracked hand).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// What it marks.
    pub name: String,
    /// Centre in the world (m).
    pub centre: DVec3,
    /// Radius (m).
    pub radius: f64,
    /// Colour.
    pub color: Rgb,
}

/// Everything one frame draws.
#[derive(Clone, Debug, Default)]
pub struct DrawScene {
    /// The bodies with their current poses.
    pub bodies: Vec<Body>,
    /// The colliders on them.
    pub parts: Vec<Part>,
    /// Marker spheres.
    pub markers: Vec<Marker>,
    handles: Vec<RigidBodyHandle>,
}

/// The bodies of a world in a fixed order with their frame names (those of a run's MCAP).
pub use crate::sim::record::named_bodies as world_bodies;

impl DrawScene {
    /// An empty frame: nothing but the background.
    pub fn empty() -> DrawScene {
        DrawScene::default()
    }

    /// Every collider of a world, on its body at the body's current pose, coloured by entity.
    pub fn from_world(world: &World) -> DrawScene {
        let mut scene = DrawScene::default();
        for (name, handle) in world_bodies(world) {
            let Some(rb) = world.phys.bodies.get(handle) else {
                continue;
            };
            let body = scene.bodies.len();
            scene.bodies.push(Body {
                name: name.clone(),
                pose: to_f64(rb.position()),
            });
            scene.handles.push(handle);
            for ch in rb.colliders() {
                let Some(c) = world.phys.colliders.get(*ch) else {
                    continue;
                };
                let Some(mesh) = shape_mesh(c.shape()) else {
                    continue;
                };
                let entity = world
                    .collider_entity
                    .get(ch)
                    .and_then(|e| world.entities.get(*e))
                    .cloned()
                    .unwrap_or_else(|| name.clone());
                scene.parts.push(Part {
                    body,
                    color: entity_color(&entity),
                    entity,
                    local: c
                        .position_wrt_parent()
                        .map(to_f64)
                        .unwrap_or(Iso3::IDENTITY),
                    mesh: Arc::new(mesh),
                });
            }
        }
        scene
    }

    /// Takes every body's pose from the world again (after it stepped or was posed).
    pub fn update_from_world(&mut self, world: &World) {
        for (b, h) in self.bodies.iter_mut().zip(&self.handles) {
            if let Some(rb) = world.phys.bodies.get(*h) {
                b.pose = to_f64(rb.position());
            }
        }
    }

    /// Sets the pose of the body with this frame name; `false` when there is none.
    pub fn set_body_pose(&mut self, name: &str, pose: Iso3) -> bool {
        match self.bodies.iter_mut().find(|b| b.name == name) {
            Some(b) => {
                b.pose = pose;
                true
            }
            None => false,
        }
    }

    /// A body's pose by frame name.
    pub fn body_pose(&self, name: &str) -> Option<Iso3> {
        self.bodies.iter().find(|b| b.name == name).map(|b| b.pose)
    }

    /// The world pose of a part.
    pub fn part_pose(&self, part: &Part) -> Iso3 {
        self.bodies[part.body].pose * part.local
    }

    /// Points that outline everything drawn: the corners of each part's box and of each
    /// marker's, in the world (for framing views).
    pub fn outline_points(&self) -> Vec<DVec3> {
        let mut out = Vec::new();
        let mut corners = |lo: DVec3, hi: DVec3, pose: &Iso3| {
            for i in 0..8 {
                let c = DVec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                out.push(*pose * c);
            }
        };
        for part in &self.parts {
            let mut lo = DVec3::splat(f64::INFINITY);
            let mut hi = DVec3::splat(f64::NEG_INFINITY);
            for p in &part.mesh.positions {
                let v = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                lo = lo.min(v);
                hi = hi.max(v);
            }
            if lo.is_finite() && hi.is_finite() {
                corners(lo, hi, &self.part_pose(part));
            }
        }
        for m in &self.markers {
            let r = DVec3::splat(m.radius);
            corners(m.centre - r, m.centre + r, &Iso3::IDENTITY);
        }
        out
    }

    /// The centre of an entity's colliders in the world (the mean of their bounding-box
    /// centres), or `None` when nothing belongs to it.
    pub fn entity_centre(&self, entity: &str) -> Option<DVec3> {
        let mut sum = DVec3::ZERO;
        let mut n = 0.0;
        for part in self.parts.iter().filter(|p| p.entity == entity) {
            let pose = self.part_pose(part);
            let mut lo = DVec3::splat(f64::INFINITY);
            let mut hi = DVec3::splat(f64::NEG_INFINITY);
            for p in &part.mesh.positions {
                let w = pose * DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                lo = lo.min(w);
                hi = hi.max(w);
            }
            sum += (lo + hi) * 0.5;
            n += 1.0;
        }
        (n > 0.0).then(|| sum / n)
    }

    /// Adds a marker sphere.
    pub fn add_marker(&mut self, name: &str, centre: DVec3, radius: f64, color: Rgb) {
        self.markers.push(Marker {
            name: name.to_string(),
            centre,
            radius,
            color,
        });
    }
}

/// Sets a joint of a URDF object (e.g. the microwave's `door_hinge`) to a position (rad or
/// m) in a world that has not started stepping, moving the links below it. The world is
/// posed, not simulated: nothing else changes.
pub fn pose_object_joint(
    world: &mut World,
    object: &str,
    joint: &str,
    position: f64,
) -> Result<(), RenderError> {
    let unknown = || RenderError::UnknownJoint {
        object: object.to_string(),
        joint: joint.to_string(),
    };
    if !position.is_finite() {
        return Err(RenderError::BadJointPosition {
            joint: joint.to_string(),
            position,
        });
    }
    let o = world.object(object).ok_or_else(unknown)?;
    let j = *o.articulated.joints.get(joint).ok_or_else(unknown)?;
    let phys = &mut world.phys;
    let (mb, link) = phys
        .multibody_joints
        .get_mut(j.handle)
        .ok_or_else(unknown)?;
    let (id, current) = {
        let l = mb.link(link).ok_or_else(unknown)?;
        (l.assembly_id(), l.joint().coords()[j.axis as usize] as f64)
    };
    let mut disp = vec![0.0f32; mb.ndofs()];
    if id >= disp.len() {
        return Err(unknown());
    }
    disp[id] = (position - current) as f32;
    mb.apply_displacements(&disp);
    mb.forward_kinematics(&phys.bodies, false);
    mb.update_rigid_bodies(&mut phys.bodies, true);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_stable_and_distinct() {
        assert_eq!(hashed_color("kettle"), hashed_color("kettle"));
        assert_ne!(entity_color("cup"), entity_color("door"));
        assert_ne!(entity_color("table"), entity_color("microwave_floor"));
        assert_ne!(hashed_color("kettle"), hashed_color("plate"));
    }
}
