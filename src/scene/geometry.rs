//! Where things stand in a scene: the tops of its surfaces, the sizes of its free objects,
//! and the entities surfaces stand for in contact states.

use super::Scene;
use rapier3d::glamx::DVec3;

/// The articulation whose moving part carries a surface (a drawer's floor), if any.
pub fn surface_articulation<'a>(
    scene: &'a Scene,
    surface: &str,
) -> Option<&'a super::ArticulationConfig> {
    let s = scene.surface(surface)?;
    let c = s.collision.as_deref()?;
    let m = scene.object(&s.object)?.model.as_ref()?;
    let li = m
        .shapes
        .iter()
        .position(|shapes| shapes.iter().any(|sh| sh.name == c))?;
    let link = &m.robot.links[li].name;
    scene
        .config
        .articulations
        .iter()
        .filter(|a| a.object == s.object)
        .find(|a| scene.articulation_link(&a.name).as_deref() == Some(link.as_str()))
}

/// The sliding articulation whose part carries a surface (a drawer's floor), if any.
pub fn surface_slide<'a>(scene: &'a Scene, surface: &str) -> Option<&'a super::ArticulationConfig> {
    surface_articulation(scene, surface).filter(|a| {
        scene
            .articulation_axis(&a.name)
            .is_some_and(|j| j.prismatic)
    })
}

/// The top of a surface carried by a sliding part (see [`surface_slide`]) with the part's
/// joint at `q` (m, the joint's own coordinate): where a drawer's floor is with the drawer
/// there.
pub fn slid_surface_top(scene: &Scene, surface: &str, q: f64) -> Option<(DVec3, [f64; 2])> {
    let a = surface_slide(scene, surface)?;
    let axis = DVec3::from_array(scene.articulation_axis(&a.name)?.axis).normalize_or_zero();
    surface_top_at_zero(scene, surface).map(|(top, half)| (top + axis * q, half))
}

/// The top of a surface: its centre point and height in the world, and its half extents. A
/// surface on a sliding part (a drawer's floor) covers every place the slide can take it.
pub fn surface_top(scene: &Scene, name: &str) -> Option<(DVec3, [f64; 2])> {
    let (centre, half) = surface_top_at_zero(scene, name)?;
    let Some(joint) = surface_articulation(scene, name)
        .and_then(|a| scene.articulation_axis(&a.name))
        .filter(|j| j.prismatic)
    else {
        return Some((centre, half));
    };
    let axis = DVec3::from_array(joint.axis).normalize_or_zero();
    let (a, b) = (
        centre + axis * joint.range[0],
        centre + axis * joint.range[1],
    );
    let (lo, hi) = (a.min(b), a.max(b));
    Some((
        DVec3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, centre.z),
        [half[0] + (hi.x - lo.x) / 2.0, half[1] + (hi.y - lo.y) / 2.0],
    ))
}

/// The top of a surface with every articulation of the scene at zero (closed).
pub fn surface_top_at_zero(scene: &Scene, name: &str) -> Option<(DVec3, [f64; 2])> {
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

/// What a surface is inside of, as people name it: the articulation whose part carries it
/// ("drawer"), else its object ("microwave"); none for an open surface (a table top).
pub fn container_name(scene: &Scene, surface: &str) -> Option<String> {
    let s = scene.surface(surface)?;
    s.collision.as_ref()?;
    Some(
        surface_articulation(scene, surface)
            .map(|a| a.name.clone())
            .unwrap_or_else(|| s.object.clone()),
    )
}

/// Whether a surface lies inside an object and is reached through its opening (a
/// microwave's floor), not from above (a table top, or a drawer's floor, pulled out).
pub fn enclosed(scene: &Scene, surface: &str) -> bool {
    let slides = surface_slide(scene, surface).is_some();
    scene
        .surface(surface)
        .is_some_and(|s| s.collision.is_some() && !slides)
}

/// How far (m) the other colliders of the part that carries a surface rise above its top
/// (the walls of a drawer's tray); 0 for a surface on a whole object.
pub fn rim_height(scene: &Scene, surface: &str) -> f64 {
    let Some((top, _)) = surface_top_at_zero(scene, surface) else {
        return 0.0;
    };
    let Some(s) = scene.surface(surface) else {
        return 0.0;
    };
    let (Some(c), Some(o)) = (s.collision.as_deref(), scene.object(&s.object)) else {
        return 0.0;
    };
    let Some(m) = o.model.as_ref() else {
        return 0.0;
    };
    let base = o.config.pose.to_dpose();
    let mut rim: f64 = 0.0;
    for (li, shapes) in m.shapes.iter().enumerate() {
        if !shapes.iter().any(|sh| sh.name == c) {
            continue;
        }
        let Some(link) = m.link_pose_at_zero(&m.robot.links[li].name) else {
            continue;
        };
        for sh in shapes.iter().filter(|sh| sh.name != c) {
            let aabb = sh
                .shape
                .compute_aabb(&crate::geom::to_f32(&(base * link * sh.local)));
            rim = rim.max(aabb.maxs.z as f64 - top.z);
        }
    }
    rim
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
/// (within their extents across, grown by `margin` (m) on every side), with the heights of
/// their tops.
pub fn surfaces_over<'a>(
    scene: &'a Scene,
    object: &'a str,
    at: DVec3,
    margin: f64,
) -> impl Iterator<Item = (&'a super::SurfaceConfig, f64)> + 'a {
    scene
        .config
        .surfaces
        .iter()
        .filter(move |s| s.object != object)
        .filter_map(move |s| {
            let (top, half) = surface_top(scene, &s.name)?;
            ((at.x - top.x).abs() <= half[0] + margin && (at.y - top.y).abs() <= half[1] + margin)
                .then_some((s, top.z))
        })
}

/// The highest surface of another object than `object` that lies under the point `at` (its
/// extent grown by `margin` (m): where a tracked point may lie that far off) and whose top is
/// within `tolerance` of `bottom` (above or below it): its name and the height of its top.
pub fn surface_under(
    scene: &Scene,
    object: &str,
    at: DVec3,
    bottom: f64,
    tolerance: f64,
    margin: f64,
) -> Option<(String, f64)> {
    surfaces_over(scene, object, at, margin)
        .filter(|(_, top)| (bottom - top).abs() <= tolerance)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(s, top)| (s.name.clone(), top))
}
