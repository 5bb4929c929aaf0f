//! Where things stand in a scene: the tops of its surfaces, the sizes of its free objects,
//! and the entities surfaces stand for in contact states.

use super::Scene;
use rapier3d::glamx::DVec3;

/// The top of a surface: its centre point and height in the world, and its half extents.
pub fn surface_top(scene: &Scene, name: &str) -> Option<(DVec3, [f64; 2])> {
    let s = scene.surface(name)?;
    let o = scene.object(&s.object)?;
    let base = o.config.pose.to_dpose();
    match (&s.collision, &o.model, o.config.box_size) {
        (None, None, Some(b)) => {
            let top = base * DVec3::new(0.0, 0.0, b[2] / 2.0);
            Some((top, [b[0] / 2.0, b[1] / 2.0]))
        }
        (Some(c), Some(m), _) => {
            for (li, shapes) in m.shapes.iter().enumerate() {
                for sh in shapes {
                    if &sh.name == c {
                        let link = &m.robot.links[li].name;
                        let pose = base * m.link_pose_at_zero(link)? * sh.local;
                        let aabb = sh.shape.compute_aabb(&crate::geom::to_f32(&pose));
                        let (lo, hi) = (aabb.mins, aabb.maxs);
                        let centre = DVec3::new(
                            (lo.x + hi.x) as f64 / 2.0,
                            (lo.y + hi.y) as f64 / 2.0,
                            hi.z as f64,
                        );
                        return Some((
                            centre,
                            [(hi.x - lo.x) as f64 / 2.0, (hi.y - lo.y) as f64 / 2.0],
                        ));
                    }
                }
            }
            None
        }
        _ => None,
    }
}

/// The entity a surface stands for in contact states (its collision name, or its object).
pub fn surface_entity(scene: &Scene, surface: &str) -> Option<String> {
    let s = scene.surface(surface)?;
    Some(s.collision.clone().unwrap_or_else(|| s.object.clone()))
}

/// Half height of a free primitive object (cylinder, box, sphere).
pub fn half_height(scene: &Scene, object: &str) -> Option<f64> {
    let c = &scene.object(object)?.config;
    c.cylinder
        .map(|c| c.height / 2.0)
        .or(c.box_size.map(|b| b[2] / 2.0))
        .or(c.sphere)
}

/// Radius of the footprint of a free primitive object on a surface (cylinder, sphere, box).
pub fn footprint_radius(scene: &Scene, object: &str) -> Option<f64> {
    let c = &scene.object(object)?.config;
    c.cylinder
        .as_ref()
        .map(|cy| cy.radius)
        .or(c.sphere)
        .or(c.box_size.map(|b| 0.5 * b[0].hypot(b[1])))
}

/// The surfaces of other objects than `object` whose tops lie over or under the point `at`
/// (within their extents across), with the heights of their tops.
pub fn surfaces_over<'a>(
    scene: &'a Scene,
    object: &'a str,
    at: DVec3,
) -> impl Iterator<Item = (&'a super::SurfaceConfig, f64)> + 'a {
    scene
        .config
        .surfaces
        .iter()
        .filter(move |s| s.object != object)
        .filter_map(move |s| {
            let (top, half) = surface_top(scene, &s.name)?;
            ((at.x - top.x).abs() <= half[0] && (at.y - top.y).abs() <= half[1])
                .then_some((s, top.z))
        })
}

/// The highest surface of another object than `object` that lies under the point `at` and
/// whose top is within `tolerance` of `bottom` (above or below it): its name and the height of
/// its top.
pub fn surface_under(
    scene: &Scene,
    object: &str,
    at: DVec3,
    bottom: f64,
    tolerance: f64,
) -> Option<(String, f64)> {
    surfaces_over(scene, object, at)
        .filter(|(_, top)| (bottom - top).abs() <= tolerance)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(s, top)| (s.name.clone(), top))
}
