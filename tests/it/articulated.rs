//! The drawer and cabinet scenes: their committed demonstrations go through the whole chain
//! and the robot leaves the world as the person did (the cup inside, the part shut), the
//! synthetic drawer carries what rests in it, and a recording whose part moves by a joint of
//! the other kind than the scene's is refused with the reason.

use lfo::chain::{default_matcher, run_chain, scene_for, ChainOutput};
use lfo::scene::Scene;
use lfo::synth::script::Roles;
use lfo::task::{Action, Joint};
use rapier3d::glamx::DVec3;
use std::path::Path;
use std::process::Command;

fn chain(demo: &str, scene: &str) -> (Scene, ChainOutput) {
    let d = lfo::demo::load(Path::new(demo)).unwrap();
    let scene = scene_for(&d, Path::new(scene)).unwrap();
    let out = run_chain(&d, &scene, "t", &default_matcher()).unwrap();
    (scene, out)
}

/// Where the sim left `object`, in the frame of the scene object `of` (as registered).
fn final_in(scene: &Scene, out: &ChainOutput, object: &str, of: &str) -> DVec3 {
    let at = out.run.final_pose(object).unwrap().to_dpose().translation;
    scene.object_pose(of).unwrap().inverse() * at
}

fn final_articulation(out: &ChainOutput, name: &str) -> f64 {
    out.run
        .final_articulations
        .iter()
        .find(|(n, _)| n == name)
        .unwrap()
        .1
}

#[test]
fn the_drawer_demo_leaves_the_cup_in_the_shut_drawer() {
    let (scene, out) = chain("scenes/drawer/demos/put-in.mcap", "scenes/drawer");
    assert!(out.verdict.pass, "{:?}", out.verdict.divergence);
    let actions: Vec<Action> = out.extracted.task.steps.iter().map(|s| s.action).collect();
    assert!(actions.contains(&Action::OpenBySlide) && actions.contains(&Action::CloseBySlide));
    assert!(!actions.contains(&Action::OpenByRotate));
    // Shut: within the scene's 10 mm of closed.
    let d = final_articulation(&out, "drawer");
    assert!(d.abs() <= 0.01, "the drawer ends {:.1} mm open", d * 1e3);
    // In the dresser's frame (x into the body, the cavity 0..0.28 deep, 0.36 wide): the cup
    // stands on the drawer's floor (its top at 0.065) inside the body.
    let c = final_in(&scene, &out, "cup", "dresser");
    assert!(c.x > 0.03 && c.x < 0.27 && c.y.abs() < 0.14, "cup at {c:?}");
    assert!((c.z - (0.065 + 0.045)).abs() < 0.01, "cup at {c:?}");
    // Each slide goes along the scene's joint (the dresser's -x), within 5 degrees.
    let axis = scene.articulation_axis("drawer").unwrap();
    for s in &out.extracted.task.steps {
        if let Some(Joint::Prismatic { direction, travel }) = s.joint {
            let angle = DVec3::from_array(direction)
                .angle_between(DVec3::from_array(axis.axis))
                .to_degrees();
            assert!(angle < 5.0, "{:?} is {angle:.1} degrees off", s.action);
            assert!(travel > 0.1 && travel < 0.25, "travel {travel}");
        }
    }
}

#[test]
fn the_cabinet_demo_leaves_the_cup_inside_behind_the_shut_door() {
    let (scene, out) = chain("scenes/cabinet/demos/put-in.mcap", "scenes/cabinet");
    assert!(out.verdict.pass, "{:?}", out.verdict.divergence);
    let door = final_articulation(&out, "door");
    assert!(
        door.to_degrees().abs() <= 5.0,
        "door at {:.1} degrees",
        door.to_degrees()
    );
    // In the cabinet's frame: the cavity is 0..0.32 deep and 0.40 wide, its floor's top at
    // 0.03.
    let c = final_in(&scene, &out, "cup", "cabinet");
    assert!(c.x > 0.03 && c.x < 0.3 && c.y.abs() < 0.17, "cup at {c:?}");
    assert!((c.z - (0.03 + 0.045)).abs() < 0.01, "cup at {c:?}");
    // The door hangs on the left and opens about -z: every learned turn turns about a
    // vertical axis through the hinge.
    let hinge = scene.articulation_axis("door").unwrap();
    let (p, a) = (
        DVec3::from_array(hinge.point),
        DVec3::from_array(hinge.axis),
    );
    for s in &out.extracted.task.steps {
        if let Some(Joint::Revolute { axis, point, .. }) = s.joint {
            // A step's axis is the way the joint opens, for a closing too.
            let axis = DVec3::from_array(axis);
            assert!(axis.dot(a) > 0.99, "{:?} turns about {axis:?}", s.action);
            let off = DVec3::from_array(point) - p;
            let from_line = (off - a * off.dot(a)).length();
            assert!(from_line < 0.03, "hinge {from_line:.3} m off");
        }
    }
}

#[test]
fn the_open_close_demos_of_both_scenes_pass() {
    for scene in ["drawer", "cabinet"] {
        let (_, out) = chain(
            &format!("scenes/{scene}/demos/open-close.mcap"),
            &format!("scenes/{scene}"),
        );
        assert!(out.verdict.pass, "{scene}: {:?}", out.verdict.divergence);
    }
}

#[test]
fn the_built_in_scripts_act_on_what_each_scene_holds() {
    let roles = |s: &str| Roles::of(&Scene::load(Path::new(s)).unwrap()).unwrap();
    let drawer = roles("scenes/drawer");
    assert_eq!(
        (drawer.articulation.as_str(), drawer.inside.as_str()),
        ("drawer", "drawer_floor")
    );
    let cabinet = roles("scenes/cabinet");
    assert_eq!(
        (cabinet.articulation.as_str(), cabinet.inside.as_str()),
        ("door", "cabinet_floor")
    );
    assert_eq!(roles("scenes/microwave"), Roles::default());
}

#[test]
fn a_cup_in_the_synthetic_drawer_rides_along_as_it_shuts() {
    // Put in, then shut: from the put to the end the cup's track moves as the drawer's does.
    let scene = Scene::load(Path::new("scenes/drawer")).unwrap();
    let script = lfo::synth::Script::builtin_with("put-in", &Roles::of(&scene).unwrap()).unwrap();
    let params = lfo::synth::SynthParams {
        seed: 5,
        noise: lfo::synth::reaches::Noise::NONE,
        ..Default::default()
    };
    let demo = lfo::synth::generate(&scene, &script, &params).unwrap();
    let cam = scene.camera.as_ref().unwrap().camera_to_world;
    let track = |name: &str| {
        let t = demo.objects.iter().find(|t| t.name == name).unwrap();
        t.poses
            .iter()
            .map(|p| (p.t_ns, cam * DVec3::from_array(p.position)))
            .collect::<Vec<_>>()
    };
    let (cup, drawer) = (track("cup"), track("drawer"));
    let truth = demo.truth.as_ref().unwrap();
    // The put ends with the hand letting go of the cup.
    let put = truth
        .contact_events
        .iter()
        .filter(|e| e.a == "hand_right" && e.b == "cup")
        .map(|e| e.t_ns)
        .max()
        .unwrap();
    let at = |t: &[(i64, DVec3)], ns: i64| t.iter().find(|p| p.0 >= ns).unwrap().1;
    let end = cup.last().unwrap().0;
    let cup_moved = at(&cup, end) - at(&cup, put);
    let drawer_moved = at(&drawer, end) - at(&drawer, put);
    assert!(
        drawer_moved.length() > 0.15,
        "the drawer shuts: {drawer_moved:?}"
    );
    assert!(
        (cup_moved - drawer_moved).length() < 1e-6,
        "cup {cup_moved:?}, drawer {drawer_moved:?}"
    );
}

/// A copy of `scene` in a temporary folder whose URDF `file` has `from` replaced by `to`.
fn variant(scene: &str, file: &str, from: &str, to: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(scene).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let text = std::fs::read_to_string(dir.path().join(file)).unwrap();
    assert!(text.contains(from), "{file} has no {from:?}");
    let robot = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/panda");
    std::fs::write(dir.path().join(file), text.replace(from, to)).unwrap();
    let toml = dir.path().join("scene.toml");
    let s = std::fs::read_to_string(&toml).unwrap().replace(
        "\"../../robots/panda\"",
        &format!("{:?}", robot.display().to_string()),
    );
    std::fs::write(&toml, s).unwrap();
    dir
}

/// `lfo run DEMO --scene SCENE`, which must exit 3 (no task learned): its stderr.
fn refused(demo: &str, scene: &Path) -> String {
    let out = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(["run", demo, "--scene"])
        .arg(scene)
        .arg("--out")
        .arg(out.path().join("r"))
        .arg("--no-report")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(3), "{err}");
    err
}

#[test]
fn a_drawer_demo_in_a_scene_that_hinges_the_drawer_is_refused() {
    // The same dresser, its drawer hung on a vertical hinge at its front right corner.
    let dir = variant(
        "scenes/drawer",
        "dresser.urdf",
        r#"<joint name="drawer_slide" type="prismatic">
    <parent link="dresser"/>
    <child link="tray"/>
    <origin xyz="0.12 0 0.06" rpy="0 0 0"/>
    <axis xyz="-1 0 0"/>
    <limit lower="0" upper="0.24" effort="50" velocity="1"/>"#,
        r#"<joint name="drawer_slide" type="revolute">
    <parent link="dresser"/>
    <child link="tray"/>
    <origin xyz="0.12 0 0.06" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.5" effort="50" velocity="1"/>"#,
    );
    let err = refused("scenes/drawer/demos/open-close.mcap", dir.path());
    assert!(
        err.contains("in the scene the drawer turns on a hinge, but its track shows it sliding"),
        "{err}"
    );
}

#[test]
fn a_cabinet_demo_in_a_scene_that_slides_the_door_is_refused() {
    let dir = variant(
        "scenes/cabinet",
        "cabinet.urdf",
        r#"<joint name="door_hinge" type="revolute">"#,
        r#"<joint name="door_hinge" type="prismatic">"#,
    );
    // How far the door may open for the arm to pass is a hinge's setting, and a slide's
    // thresholds are metres.
    let toml = dir.path().join("scene.toml");
    let text = std::fs::read_to_string(&toml)
        .unwrap()
        .replace("passage_deg = 100.0", "")
        .replace("closed_max_deg = 5.0", "closed_max_m = 0.01")
        .replace("open_min_deg = 10.0", "open_min_m = 0.03");
    std::fs::write(&toml, text).unwrap();
    let err = refused("scenes/cabinet/demos/open-close.mcap", dir.path());
    assert!(
        err.contains("in the scene the door slides, but its track shows it turning about a hinge"),
        "{err}"
    );
}

#[test]
fn a_slides_threshold_written_in_degrees_is_refused_naming_the_unit() {
    let dir = variant(
        "scenes/drawer",
        "dresser.urdf",
        "drawer_slide",
        "drawer_slide",
    );
    let toml = dir.path().join("scene.toml");
    let text = std::fs::read_to_string(&toml).unwrap();
    std::fs::write(
        &toml,
        text.replace("open_min_m = 0.03", "open_min_deg = 10.0"),
    )
    .unwrap();
    let e = Scene::load(dir.path()).unwrap_err().to_string();
    assert!(
        e.contains("open_min_m 10 is beyond the joint 'drawer_slide''s travel of 0.24 m"),
        "{e}"
    );
}

#[test]
fn the_panda_opens_and_shuts_the_rbo_cabinets_top_drawer() {
    let scene = Scene::load(Path::new("scenes/rbo-cabinet")).unwrap();
    let task =
        lfo::task::TaskModel::load(Path::new("scenes/rbo-cabinet/tasks/open-close.json")).unwrap();
    let run = lfo::sim::simulate(&scene, &task, Default::default()).unwrap();
    assert!(run.success, "{:?}", run.failure);
    // Held by its handle the whole time the drawer is open, and shut again at the end.
    let open: Vec<_> = run
        .contact_states
        .iter()
        .filter(|s| s.state.articulations.get("drawer").map(String::as_str) == Some("open"))
        .collect();
    assert!(!open.is_empty());
    for s in &open {
        assert!(
            s.state.contacts.iter().any(|c| c == "gripper-handle"),
            "{s:?}"
        );
    }
    let shut = run
        .final_articulations
        .iter()
        .find(|(n, _)| n == "drawer")
        .unwrap()
        .1;
    assert!(shut.abs() < 0.01, "{shut} m open at the end");
    let slid = run.outcomes[1].message.clone();
    assert!(slid.contains("250 mm"), "{slid}");
}
