//! Robot models: our Panda-like URDF (tool frame, joint limits from the published data, the
//! mimic finger), and a third-party URDF with OBJ meshes behind package:// URIs (pybullet's
//! Franka Panda, fetched by tools/fetch-pybullet-panda.sh; skipped with a note when absent).

use lfo::robot::load_urdf;
use lfo::robot::Chain;
use lfo::scene::Scene;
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

/// The default scene's world after a second with the gripper commanded closed or open.
fn with_gripper(closed: bool) -> World {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut w = World::new(&scene).unwrap();
    w.set_gripper(closed);
    for _ in 0..120 {
        w.step().unwrap();
    }
    w
}

#[test]
fn mimic_finger_follows_the_driven_finger() {
    let w = with_gripper(true);
    let a = w.robot_joint_position("panda_finger_joint1").unwrap();
    let b = w.robot_joint_position("panda_finger_joint2").unwrap();
    assert!(a < 0.01, "driven finger at {a}");
    assert!((a - b).abs() < 1e-3, "fingers at {a} and {b}");
}

#[test]
fn closing_axis_is_the_line_the_open_fingers_stand_apart_on() {
    let w = with_gripper(false);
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
    if !crate::robots::fetched(path) {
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

#[test]
fn merging_a_fixed_link_keeps_the_assembly_mass_inertia_and_frames() {
    // Link a (1 kg, unit inertia) with b fixed 1 m along x, turned 90 degrees about z (1 kg,
    // inertia diag(1, 2, 3) in b's frame), and c hanging from b by a revolute joint 1 m above b.
    let urdf = r#"<robot name="m">
  <link name="a">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="b">
    <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial>
    <collision name="pad"><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="c">
    <inertial><mass value="0.5"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <joint name="ab" type="fixed"><parent link="a"/><child link="b"/>
    <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/></joint>
  <joint name="bc" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;
    let d = tempfile::tempdir().unwrap();
    let path = d.path().join("m.urdf");
    std::fs::write(&path, urdf).unwrap();
    let m = load_urdf(&path).unwrap().merged();
    let names: Vec<&str> = m.robot.links.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["a", "c"]);
    // Mass 2 kg with the centre of mass halfway; b's inertia turned into a's frame is
    // diag(2, 1, 3); each part 0.5 m off the centre adds 1 kg x 0.25 m^2 about y and z.
    let i = &m.robot.links[0].inertial;
    assert!((i.mass.value - 2.0).abs() < 1e-12);
    let com = i.origin.xyz.0;
    assert!((com[0] - 0.5).abs() < 1e-12 && com[1].abs() < 1e-12 && com[2].abs() < 1e-12);
    let t = &i.inertia;
    for (got, want) in [(t.ixx, 3.0), (t.iyy, 2.5), (t.izz, 4.5)] {
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }
    assert!(t.ixy.abs() < 1e-9 && t.ixz.abs() < 1e-9 && t.iyz.abs() < 1e-9);
    // c now hangs from a, where b's frame put it: 1 m along x, 1 m up, turned as b is.
    assert_eq!(m.robot.joints.len(), 1);
    let j = &m.robot.joints[0];
    assert_eq!(j.parent.link, "a");
    let o = j.origin.xyz.0;
    assert!((o[0] - 1.0).abs() < 1e-12 && o[1].abs() < 1e-12 && (o[2] - 1.0).abs() < 1e-12);
    assert!((j.origin.rpy.0[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    // b's shape rides on a at b's place, still named for b's link.
    let pad = m.shapes[0]
        .iter()
        .find(|s| s.link == "b")
        .expect("b's shape");
    assert!((pad.shape.local.translation - rapier3d::glamx::DVec3::X).length() < 1e-12);
    assert_eq!(pad.shape.name, "pad");
}

#[test]
fn an_object_link_fixed_to_its_parent_keeps_its_own_body_for_grasps_to_name() {
    // Only the robot's fixed links are merged: a scene's grasp may name an object's link that
    // is fixed to another (a handle on a door), and its frame must stay where the URDF puts it.
    let d = tempfile::tempdir().unwrap();
    let urdf = r#"<robot name="cabinet">
  <link name="body"><collision><geometry><box size="0.3 0.3 0.3"/></geometry></collision></link>
  <link name="door">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.02 0.3 0.3"/></geometry></collision>
  </link>
  <link name="knob">
    <inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><sphere radius="0.01"/></geometry></collision>
  </link>
  <joint name="hinge" type="revolute"><parent link="body"/><child link="door"/>
    <origin xyz="-0.16 0 0"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="1.5" effort="1" velocity="1"/></joint>
  <joint name="knob_mount" type="fixed"><parent link="door"/><child link="knob"/>
    <origin xyz="-0.03 0.1 0"/></joint>
</robot>"#;
    std::fs::write(d.path().join("cabinet.urdf"), urdf).unwrap();
    let panda = Path::new("robots/panda/panda.urdf").canonicalize().unwrap();
    let scene = format!(
        r#"name = "t"
[robot]
urdf = "{}"
tool_link = "panda_tcp"
gripper_links = ["panda_hand", "panda_leftfinger", "panda_rightfinger"]
finger_joint = "panda_finger_joint1"
home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]

[[objects]]
name = "cabinet"
urdf = "cabinet.urdf"
pose = {{ position = [0.6, 0.0, 0.2] }}
fixed = true

[[grasps]]
name = "knob"
object = "cabinet"
link = "knob"
point = [0.0, 0.0, 0.0]
approach = [1.0, 0.0, 0.0]
"#,
        panda.display()
    );
    std::fs::write(d.path().join("scene.toml"), scene).unwrap();
    let scene = Scene::load(&d.path().join("scene.toml")).unwrap();
    let w = World::new(&scene).unwrap();
    let knob = w
        .object_body("cabinet", Some("knob"))
        .expect("the knob has a body");
    let door = w
        .object_body("cabinet", Some("door"))
        .expect("the door has a body");
    assert_ne!(knob, door);
    // At the door's closed position the knob stands where the URDF's origins put it.
    let p = w.body_pose(knob).translation;
    let want = rapier3d::glamx::DVec3::new(0.6 - 0.16 - 0.03, 0.1, 0.2);
    assert!((p - want).length() < 1e-3, "knob at {p:?}, want {want:?}");
    // The robot's hand, fixed to link 7, is part of link 7's body.
    assert!(!w.robot.bodies.contains_key("panda_hand"));
    assert!(w.robot.bodies.contains_key("panda_link7"));
}

#[test]
fn an_arm_joint_driven_past_its_limit_stops_at_the_limit() {
    // The simulation watches a joint's limit only near it: one driven there from across its
    // range (joint 4 from home, 2.3 rad away) must still stop at the URDF's limit.
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut w = World::new(&scene).unwrap();
    let upper = w.chain.joints[3].upper;
    let mut q = scene.robot_config.home.clone();
    q[3] = upper + 0.3;
    w.set_arm_targets(&q, None);
    let mut highest = f64::MIN;
    for _ in 0..480 {
        w.step().unwrap();
        highest = highest.max(w.arm_positions()[3]);
    }
    let at = w.arm_positions()[3];
    assert!(
        at > upper - 0.02,
        "joint 4 at {at}, limit {upper}: it did not get there"
    );
    // The limit is soft: a motor driving 0.3 rad past it presses it in by about 15 mrad.
    assert!(
        highest < upper + 0.03,
        "joint 4 went to {highest}, past its limit {upper}"
    );
}

/// The default scene's objects come to rest where they stand (rapier puts them to sleep); a
/// push wakes the cup, and they are not all at rest again until it has settled.
#[test]
fn objects_at_rest_fall_asleep_and_a_push_wakes_them() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut w = World::new(&scene).unwrap();
    assert!(!w.objects_asleep(), "nothing sleeps before the first steps");
    let mut asleep_at = None;
    for k in 0..(120 * 5) {
        w.step().unwrap();
        if w.objects_asleep() {
            asleep_at = Some(k);
            break;
        }
    }
    assert!(
        asleep_at.is_some(),
        "the cup and the door still move after 5 s"
    );
    let cup = w.object("cup").unwrap().body;
    w.phys.bodies[cup].set_linvel(rapier3d::math::Vector::new(0.3, 0.0, 0.0), true);
    w.step().unwrap();
    assert!(!w.objects_asleep(), "the pushed cup counts as at rest");
    // The robot's own bodies never sleep and do not count.
    let hand = *w
        .robot
        .bodies
        .get("panda_hand")
        .or(w.robot.bodies.get("panda_link7"))
        .unwrap();
    assert!(!w.phys.bodies[hand].is_sleeping());
}
