//! The microwave scene as later stages query it: the camera's intrinsics and pose, object and
//! hinge positions, grasps and surfaces, against the numbers written in scene.toml and
//! microwave.urdf.

use lfo::scene::Scene;
use std::path::Path;

fn scene() -> Scene {
    Scene::load(Path::new("scenes/microwave")).unwrap()
}

#[test]
fn camera_maps_between_pixels_camera_frame_and_world() {
    let s = scene();
    let cam = s.camera.as_ref().expect("camera");
    // The look-at point lies on the optical axis: it projects to the principal point.
    let px = cam.project([0.5, 0.05, 0.1]).unwrap();
    assert!(
        (px[0] - 320.0).abs() < 1e-6 && (px[1] - 288.0).abs() < 1e-6,
        "{px:?}"
    );
    // The camera centre maps to the camera origin and back.
    let c = cam.to_camera([1.6, -0.2, 1.0]);
    assert!(c.iter().all(|v| v.abs() < 1e-9), "{c:?}");
    let w = cam.to_world(cam.to_camera([0.3, 0.4, 0.05]));
    assert!((w[0] - 0.3).abs() < 1e-9 && (w[1] - 0.4).abs() < 1e-9 && (w[2] - 0.05).abs() < 1e-9);
    // Image "down" (camera y) points downwards in the world for a camera looking down at the table.
    let down = cam.to_world([0.0, 1.0, 0.0]);
    let origin = cam.to_world([0.0, 0.0, 0.0]);
    assert!(down[2] < origin[2]);
    // A point behind the camera has no pixel.
    assert!(cam.project([2.5, -0.4, 1.5]).is_none());
}

#[test]
fn hinge_objects_grasps_and_surfaces_are_queryable() {
    let s = scene();
    // microwave.urdf: hinge at (-0.02, -0.18, 0) about +z, microwave placed at (0.60, 0.03, 0).
    let h = s.articulation_axis("door").unwrap();
    assert!(
        (h.point[0] - 0.58).abs() < 1e-9 && (h.point[1] + 0.15).abs() < 1e-9,
        "{h:?}"
    );
    assert_eq!(h.axis, [0.0, 0.0, 1.0]);
    assert!(!h.prismatic);
    let cup = s.object_pose("cup").unwrap();
    assert!((cup.translation.x - 0.38).abs() < 1e-9 && (cup.translation.y - 0.42).abs() < 1e-9);
    // The handle's grasp point in the world: door frame at the hinge, handle 0.04 out, 0.32 along.
    let g = s.grasp("handle").unwrap();
    let door = s.link_pose("microwave", Some("door")).unwrap();
    let (tool, approach) = s.grasp_tool_pose(g, &door);
    assert!((tool.translation.x - 0.54).abs() < 1e-9 && (tool.translation.y - 0.17).abs() < 1e-9);
    assert!(approach.z.abs() < 1e-12);
    assert!(s.surface("microwave_floor").is_some() && s.surface("table_top").is_some());
    let names = s.entity_names();
    for n in [
        "gripper",
        "robot",
        "table",
        "cup",
        "microwave_floor",
        "door",
        "handle",
    ] {
        assert!(names.contains(&n.to_string()), "{n} missing from {names:?}");
    }
    assert!((s.dt() - 1.0 / 120.0).abs() < 1e-12);
}
