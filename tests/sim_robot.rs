//! Robot models: our Panda-like URDF (tool frame, joint limits from the published data, the
//! mimic finger), and a third-party URDF with OBJ meshes behind package:// URIs (pybullet's
//! Franka Panda, fetched by tools/fetch-pybullet-panda.sh; skipped with a note when absent).

use lfo::scene::Scene;
use lfo::sim::control::Chain;
use lfo::sim::robot::load_urdf;
use lfo::sim::world::World;
use std::path::Path;

#[test]
fn our_panda_has_the_published_kinematics() {
    let m = load_urdf(Path::new("robots/panda/panda.urdf")).unwrap();
    let chain = Chain::new(&m, "panda_tcp", lfo::geom::Iso3::IDENTITY).unwrap();
    assert_eq!(chain.dof(), 7);
    // Franka's documented limits of joints 4 and 6.
    assert_eq!(
        (chain.joints[3].lower, chain.joints[3].upper),
        (-3.0718, -0.0698)
    );
    assert_eq!(
        (chain.joints[5].lower, chain.joints[5].upper),
        (-0.0175, 3.7525)
    );
    // With every joint at zero the flange is 0.333 + 0.316 + 0.384 - 0.107 above the base,
    // 0.088 forward; the tool 0.1034 further along the flange axis (pointing down).
    let t = chain.fk(&[0.0; 7]);
    assert!((t.translation.x - 0.088).abs() < 1e-9, "{t:?}");
    assert!(
        (t.translation.z - (0.333 + 0.316 + 0.384 - 0.107 - 0.1034)).abs() < 1e-9,
        "{t:?}"
    );
    // Every link collides through primitives only.
    assert!(m.shapes.iter().flatten().count() >= 12);
}

#[test]
fn simulated_tool_frame_matches_forward_kinematics_and_the_arm_holds_its_pose() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut w = World::new(&scene).unwrap();
    let home = scene.robot_config.home.clone();
    let fk = w.chain.fk(&home);
    let t0 = w.tool_pose();
    assert!(
        (fk.translation - t0.translation).length() < 1e-4,
        "{fk:?} vs {t0:?}"
    );
    for _ in 0..240 {
        w.step().unwrap();
    }
    let drift = (w.tool_pose().translation - t0.translation).length();
    assert!(drift < 1e-3, "tool drifted {drift} m in a second");
    for (a, b) in w.arm_positions().iter().zip(&home) {
        assert!((a - b).abs() < 2e-3);
    }
}

#[test]
fn mimic_finger_follows_the_driven_finger() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut w = World::new(&scene).unwrap();
    w.set_gripper(true);
    for _ in 0..120 {
        w.step().unwrap();
    }
    let a = w.robot_joint_position("panda_finger_joint1").unwrap();
    let b = w.robot_joint_position("panda_finger_joint2").unwrap();
    assert!(a < 0.01, "driven finger at {a}");
    assert!((a - b).abs() < 1e-3, "fingers at {a} and {b}");
}

#[test]
fn closing_axis_is_the_line_the_open_fingers_stand_apart_on() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut w = World::new(&scene).unwrap();
    w.set_gripper(false);
    for _ in 0..120 {
        w.step().unwrap();
    }
    let body = |link: &str| {
        w.body_pose(*w.robot.bodies.get(link).expect(link))
            .translation
    };
    let apart = body("panda_leftfinger") - body("panda_rightfinger");
    assert!(apart.length() > 0.05, "fingers {apart:?} apart");
    let in_tool = (w.tool_pose().rotation.inverse() * apart).normalize();
    let axis = w.closing_axis;
    assert!((axis.length() - 1.0).abs() < 1e-9);
    assert!(in_tool.dot(axis).abs() > 0.999, "{in_tool:?} vs {axis:?}");
    // The Panda's fingers slide along its hand's y axis; the tool frame is the hand's, moved.
    assert!(axis.y.abs() > 0.999, "{axis:?}");
}

#[test]
fn diverged_simulation_is_an_error() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut w = World::new(&scene).unwrap();
    let cup = w.object("cup").unwrap().body;
    // A state gone non-finite (as an exploding contact leaves it) must stop the run.
    w.phys.bodies[cup].set_translation(rapier3d::math::Vector::new(0.4, f32::NAN, 0.05), true);
    let e = w.step().unwrap_err();
    assert!(
        e.to_string().contains("diverged") && e.to_string().contains("cup"),
        "{e}"
    );
}

#[test]
fn pybullet_panda_with_obj_meshes_loads() {
    let path = Path::new("third_party/pybullet_data/franka_panda/panda.urdf");
    if !path.exists() {
        println!(
            "skipped: {} is absent; run tools/fetch-pybullet-panda.sh",
            path.display()
        );
        return;
    }
    let m = load_urdf(path).expect("pybullet's panda loads");
    let meshes = m.shapes.iter().filter(|s| !s.is_empty()).count();
    assert_eq!(meshes, 11, "links with collision meshes");
    let chain = Chain::new(&m, "panda_grasptarget", lfo::geom::Iso3::IDENTITY).unwrap();
    assert_eq!(chain.dof(), 7);
    // Same kinematics as the published Panda: at zero the grasp target is 0.088 forward.
    let t = chain.fk(&[0.0; 7]);
    assert!((t.translation.x - 0.088).abs() < 1e-6, "{t:?}");
    // In a scene, its mimic finger follows the driven one.
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(
        &scene,
        format!(
            "name = \"pb\"\n[robot]\nurdf = \"{}\"\ntool_link = \"panda_grasptarget\"\n\
             gripper_links = [\"panda_hand\", \"panda_leftfinger\", \"panda_rightfinger\"]\n\
             finger_joint = \"panda_finger_joint1\"\n\
             home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]\n",
            path.canonicalize().unwrap().display()
        ),
    )
    .unwrap();
    let scene = Scene::load(&scene).unwrap();
    let mut w = World::new(&scene).unwrap();
    w.set_gripper(true);
    for _ in 0..240 {
        w.step().unwrap();
    }
    let a = w.robot_joint_position("panda_finger_joint1").unwrap();
    let b = w.robot_joint_position("panda_finger_joint2").unwrap();
    assert!(a < 0.01 && (a - b).abs() < 1e-3, "fingers at {a} and {b}");
}
