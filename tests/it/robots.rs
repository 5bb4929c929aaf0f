//! Robots as folders (`robots/NAME/robot.toml` beside or pointing to the URDF): the default
//! scene takes its Panda from one, a scene's `[robot]` overrides it, `lfo run --robot` swaps in
//! another (pybullet's Panda, a URDF written by other people), and a folder that cannot work
//! says why.

use lfo::robot::RobotFile;
use lfo::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::Command;

fn lfo(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(args)
        .output()
        .unwrap()
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A scene file in `dir` whose `[robot]` is `robot` (TOML lines), with no objects.
fn scene_with(dir: &Path, robot: &str) -> PathBuf {
    let p = dir.join("scene.toml");
    std::fs::write(&p, format!("name = \"s\"\n[robot]\n{robot}\n")).unwrap();
    p
}

fn abs(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .display()
        .to_string()
}

/// robots/panda/robot.toml with its URDF's absolute path, to copy into another folder.
fn panda_robot_toml() -> String {
    std::fs::read_to_string("robots/panda/robot.toml")
        .unwrap()
        .replace(
            "urdf = \"panda.urdf\"",
            &format!("urdf = {:?}", abs("robots/panda/panda.urdf")),
        )
}

/// Whether a file that tools/fetch-pybullet-panda.sh unpacks is here; a test without it is
/// skipped with a note, except in CI (LFO_REQUIRE_PYBULLET=1), where it must run.
pub(crate) fn fetched(path: &Path) -> bool {
    if path.exists() {
        return true;
    }
    assert!(
        std::env::var("LFO_REQUIRE_PYBULLET").as_deref() != Ok("1"),
        "LFO_REQUIRE_PYBULLET=1 but {} is absent (bash tools/fetch-pybullet-panda.sh)",
        path.display()
    );
    eprintln!(
        "note: skipped: {} is absent; run tools/fetch-pybullet-panda.sh",
        path.display()
    );
    false
}

#[test]
fn the_default_scene_takes_its_robot_from_the_panda_folder() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let (file, at) = RobotFile::load(Path::new("robots/panda")).unwrap();
    assert_eq!(at, Path::new("robots/panda/robot.toml"));
    let rc = &scene.robot_config;
    assert_eq!(rc.tool_link, file.tool_link);
    assert_eq!(rc.tool_link, "panda_tcp");
    assert_eq!(rc.home, file.home);
    assert_eq!(rc.gripper_links, file.gripper_links);
    assert_eq!(rc.finger_joint, "panda_finger_joint1");
    assert_eq!(rc.max_joint_speed, 2.5);
    // The URDF beside robot.toml; the base where the scene puts it.
    assert_eq!(
        rc.urdf.canonicalize().unwrap(),
        Path::new("robots/panda/panda.urdf").canonicalize().unwrap()
    );
    assert!((rc.base.position[2] + 0.45).abs() < 1e-12);
    assert_eq!(scene.chain().dof(), 7);
}

#[test]
fn a_scene_overrides_what_the_robot_folder_says() {
    let d = tempfile::tempdir().unwrap();
    let p = scene_with(
        d.path(),
        &format!(
            "robot = {:?}\ngrip_force = 7.5\nhome = [0.1, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]",
            abs("robots/panda")
        ),
    );
    let rc = Scene::load(&p).unwrap().robot_config;
    assert_eq!(rc.grip_force, 7.5);
    assert_eq!(rc.home[0], 0.1);
    assert_eq!(rc.tool_link, "panda_tcp");
    assert_eq!(rc.pad_friction, 1.0);
}

#[test]
fn robot_folders_that_cannot_work_say_why() {
    let d = tempfile::tempdir().unwrap();
    let err = |robot: &str| {
        Scene::load(&scene_with(d.path(), robot))
            .unwrap_err()
            .to_string()
    };
    // No folder and no settings.
    let e = err("base = { position = [0.0, 0.0, 0.0] }");
    assert!(e.contains("[robot] needs urdf"), "{e}");
    // A folder without robot.toml.
    let empty = d.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    let e = err(&format!("robot = {:?}", empty.display().to_string()));
    assert!(
        e.contains("empty/robot.toml") && e.contains("No such file"),
        "{e}"
    );
    // A robot file with a key lfo does not know, or a negative speed limit.
    let write_robot = |name: &str, extra: &str| {
        let f = d.path().join(name);
        std::fs::create_dir_all(&f).unwrap();
        let text = panda_robot_toml();
        std::fs::write(f.join("robot.toml"), format!("{text}\n{extra}\n")).unwrap();
        f
    };
    let f = write_robot("typo", "gripper_force = 3.0");
    let e = err(&format!("robot = {:?}", f.display().to_string()));
    assert!(
        e.contains("typo/robot.toml") && e.contains("gripper_force"),
        "{e}"
    );
    let f = write_robot("slow", "").join("robot.toml");
    let text = std::fs::read_to_string(&f)
        .unwrap()
        .replace("max_joint_speed = 2.5", "max_joint_speed = -1.0");
    std::fs::write(&f, text).unwrap();
    let e = err(&format!("robot = {:?}", f.display().to_string()));
    assert!(e.contains("max_joint_speed must be positive"), "{e}");
    // A gripper whose finger joint turns (a linkage gripper such as the xArm's): lfo drives
    // sliding parallel fingers only.
    let urdf = d.path().join("turning.urdf");
    let panda = std::fs::read_to_string("robots/panda/panda.urdf").unwrap();
    let turned = panda.replacen(
        "<joint name=\"panda_finger_joint1\" type=\"prismatic\">",
        "<joint name=\"panda_finger_joint1\" type=\"revolute\">",
        1,
    );
    assert_ne!(turned, panda);
    std::fs::write(&urdf, turned.replace("package://", "")).unwrap();
    let e = err(&format!(
        "urdf = {:?}\ntool_link = \"panda_tcp\"\ngripper_links = [\"panda_hand\"]\nfinger_joint = \"panda_finger_joint1\"\nhome = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]",
        urdf.display().to_string()
    ));
    assert!(
        e.contains("panda_finger_joint1")
            && e.contains("not prismatic")
            && e.contains("parallel grippers"),
        "{e}"
    );
}

#[test]
fn lfo_run_with_the_panda_folder_is_the_default_run() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("a"), d.path().join("b"));
    let o = lfo(&["run", "--out", &a.display().to_string(), "--no-report"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = lfo(&[
        "run",
        "--robot",
        "robots/panda",
        "--out",
        &b.display().to_string(),
        "--no-report",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for f in ["verdict.json", "task.json", "sim.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
    let o = lfo(&[
        "run",
        "--robot",
        "robots/no-such-robot",
        "--out",
        &d.path().join("c").display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("robots/no-such-robot/robot.toml"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn pybullets_panda_heats_the_cup_through_its_robot_folder() {
    let urdf = Path::new("third_party/pybullet_data/franka_panda/panda.urdf");
    if !fetched(urdf) {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run");
    let o = lfo(&[
        "run",
        "--robot",
        "robots/pybullet-panda",
        "--out",
        &out.display().to_string(),
        "--no-report",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let verdict: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("verdict.json")).unwrap()).unwrap();
    assert_eq!(verdict["pass"], true);
    // The door ends closed with the cup inside: the run's final state, from the physics.
    let sim: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("sim.json")).unwrap()).unwrap();
    let door = sim["final_articulations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|a| a[0] == "door")
        .and_then(|a| a[1].as_f64())
        .unwrap();
    assert!(door.abs() < 0.2, "door at {door} rad");
    let states = sim["contact_states"].as_array().unwrap();
    let last = states.last().unwrap().to_string();
    assert!(
        last.contains("cup-microwave_floor") && last.contains("closed"),
        "{last}"
    );
}

#[test]
fn a_six_joint_arm_of_another_make_heats_the_cup() {
    // The UR5e-like arm (robots/ur5e: 6 joints, an offset wrist) runs the scene's heat-cup
    // task: the cup ends on the microwave's floor and the door closed.
    let mut scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    scene.set_robot(Path::new("robots/ur5e")).unwrap();
    assert_eq!(scene.chain().dof(), 6);
    let task =
        lfo::task::TaskModel::load(Path::new("scenes/microwave/tasks/heat-cup.json")).unwrap();
    let run = lfo::sim::simulate(&scene, &task, Default::default()).unwrap();
    assert!(run.success, "{:?}", run.failure);
    let cup = run
        .final_object_poses
        .iter()
        .find(|(n, _)| n == "cup")
        .map(|(_, p)| p.position)
        .unwrap();
    let floor = scene.surface("microwave_floor").unwrap();
    let (top, half) = lfo::scene::surface_top(&scene, &floor.name).unwrap();
    assert!(
        (cup[0] - top.x).abs() < half[0] && (cup[1] - top.y).abs() < half[1],
        "cup at {cup:?}, floor centre {top:?} half {half:?}"
    );
    let door = run
        .final_articulations
        .iter()
        .find(|(n, _)| n == "door")
        .map(|(_, a)| *a)
        .unwrap();
    assert!(door.abs() < 0.1, "door at {door} rad");
    let last = run.contact_states.last().unwrap();
    assert!(
        last.state
            .contacts
            .iter()
            .any(|c| c == "cup-microwave_floor"),
        "{last:?}"
    );
}

#[test]
fn a_robot_files_skill_speeds_change_how_the_robot_moves() {
    let task =
        lfo::task::TaskModel::load(Path::new("scenes/microwave/tasks/heat-cup.json")).unwrap();
    let turn_time = |turn_speed: f64| {
        let mut scene = Scene::load(Path::new("scenes/microwave")).unwrap();
        scene.robot_config.skills.turn_speed = turn_speed;
        let run = lfo::sim::simulate(&scene, &task, Default::default()).unwrap();
        assert!(run.success, "{:?}", run.failure);
        let o = run
            .outcomes
            .iter()
            .find(|o| o.action == lfo::task::Action::OpenByRotate)
            .unwrap();
        o.end - o.start
    };
    let (normal, slow) = (turn_time(0.3), turn_time(0.15));
    // Half the tool speed along the same arc: the turn takes longer by most of a factor 2.
    assert!(
        slow > 1.5 * normal,
        "turn took {normal:.2} s at 0.3 m/s, {slow:.2} s at 0.15 m/s"
    );
    // A speed that makes no sense is refused, naming it.
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("robot.toml");
    let text = std::fs::read_to_string("robots/panda/robot.toml").unwrap();
    std::fs::write(&f, format!("{text}\n[skills]\ncarry_speed = 0.0\n")).unwrap();
    let e = RobotFile::load(&f).unwrap_err().to_string();
    assert!(e.contains("skills.carry_speed must be positive"), "{e}");
}

#[test]
fn pybullets_xarm6_is_refused_with_the_reason() {
    let urdf = Path::new("third_party/pybullet_data/xarm/xarm6_with_gripper.urdf");
    if !fetched(urdf) {
        return;
    }
    // The URDF loads (STL and OBJ meshes, mimic joints with multipliers) ...
    let m = lfo::robot::load_urdf(urdf).unwrap();
    let chain =
        lfo::robot::Chain::new(&m, "xarm_gripper_base_link", lfo::geom::Iso3::IDENTITY).unwrap();
    assert_eq!(chain.dof(), 6);
    // ... but its gripper is a linkage, which lfo cannot drive: exit 2, and why.
    let d = tempfile::tempdir().unwrap();
    let o = lfo(&[
        "run",
        "--robot",
        "robots/pybullet-xarm6",
        "--out",
        &d.path().join("x").display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("robots/pybullet-xarm6")
            && e.contains("'drive_joint' is Revolute, not prismatic"),
        "{e}"
    );
}

#[test]
fn skill_settings_come_from_the_robot_file_and_the_scene_key_by_key() {
    let d = tempfile::tempdir().unwrap();
    let folder = d.path().join("slow-panda");
    std::fs::create_dir(&folder).unwrap();
    let text = panda_robot_toml();
    std::fs::write(
        folder.join("robot.toml"),
        format!("{text}\n[skills]\nturn_speed = 0.15\n"),
    )
    .unwrap();
    // From the robot file: its key, and the defaults for the rest.
    let p = scene_with(
        d.path(),
        &format!("robot = {:?}", folder.display().to_string()),
    );
    let skills = Scene::load(&p).unwrap().robot_config.skills;
    assert_eq!(skills.turn_speed, 0.15);
    assert_eq!(
        skills,
        lfo::robot::SkillParams {
            turn_speed: 0.15,
            ..Default::default()
        }
    );
    // The scene's [robot.skills] sets one key over the robot file's; the file's others stay.
    let p = scene_with(
        d.path(),
        &format!(
            "robot = {:?}\n[robot.skills]\ncarry_speed = 0.2",
            folder.display().to_string()
        ),
    );
    let skills = Scene::load(&p).unwrap().robot_config.skills;
    assert_eq!(
        (skills.turn_speed, skills.carry_speed, skills.free_speed),
        (0.15, 0.2, 0.5)
    );
    // A key that is not a skill setting, or a speed of zero, is refused and named.
    let p = scene_with(
        d.path(),
        &format!(
            "robot = {:?}\n[robot.skills]\ncary_speed = 0.2",
            folder.display().to_string()
        ),
    );
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("[robot.skills]") && e.contains("cary_speed"),
        "{e}"
    );
    let p = scene_with(
        d.path(),
        &format!(
            "robot = {:?}\n[robot.skills]\nlift_speed = 0.0",
            folder.display().to_string()
        ),
    );
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(e.contains("skills.lift_speed must be positive"), "{e}");
}

#[test]
fn a_setting_from_a_robot_folder_that_does_not_fit_names_the_folder() {
    let d = tempfile::tempdir().unwrap();
    let folder = d.path().join("short-home");
    std::fs::create_dir(&folder).unwrap();
    let text = panda_robot_toml().replace(
        "home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]",
        "home = [0.0, 0.0]",
    );
    std::fs::write(folder.join("robot.toml"), text).unwrap();
    let p = scene_with(
        d.path(),
        &format!("robot = {:?}", folder.display().to_string()),
    );
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("short-home") && e.contains("robot.home has 2 values; the arm has 7 joints"),
        "{e}"
    );
    // Swapped in with --robot, the error names its robot.toml.
    let mut scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let e = scene.set_robot(&folder).unwrap_err().to_string();
    assert!(
        e.contains("short-home/robot.toml") && e.contains("robot.home has 2 values"),
        "{e}"
    );
    // A urdf given in the scene is a path from the scene's folder.
    std::fs::copy("robots/panda/panda.urdf", d.path().join("mine.urdf")).unwrap();
    let p = scene_with(
        d.path(),
        &format!("robot = {:?}\nurdf = \"mine.urdf\"", abs("robots/panda")),
    );
    let rc = Scene::load(&p).unwrap().robot_config;
    assert_eq!(rc.urdf, d.path().join("mine.urdf"));
}

#[test]
fn a_robots_grasp_offset_moves_its_tool_at_every_grasp() {
    // 1 cm deeper along the approach (the tool's z) at every grasp of the scene, handles and
    // cups alike; the grasp poses a task is learned from stay where they are.
    let plain = Scene::load(Path::new("scenes/microwave")).unwrap();
    let mut deeper = plain.clone();
    deeper.robot_config.grasp_offset = [0.0, 0.0, 0.01];
    for g in &plain.config.grasps {
        let link = plain.link_pose(&g.object, g.link.as_deref()).unwrap();
        let (a, approach) = plain.grasp_tool_pose(g, &link);
        let (same, _) = deeper.grasp_tool_pose(g, &link);
        assert_eq!(same.translation, a.translation, "{}", g.name);
        let b = deeper.robot_grasp_pose(&a);
        let moved = b.translation - a.translation;
        assert!(
            (moved - approach * 0.01).length() < 1e-12,
            "{}: {moved:?}",
            g.name
        );
        assert!((b.rotation.dot(a.rotation).abs() - 1.0).abs() < 1e-12);
    }
}

#[test]
fn a_grasp_offset_in_robot_toml_is_read_checked_and_run() {
    let d = tempfile::tempdir().unwrap();
    let folder = |name: &str, offset: &str| {
        let f = d.path().join(name);
        std::fs::create_dir_all(&f).unwrap();
        let text = format!("{}\ngrasp_offset = {offset}\n", panda_robot_toml());
        std::fs::write(f.join("robot.toml"), text).unwrap();
        f
    };
    // Too far from the grasp point to be an offset: refused, naming the file.
    let far = folder("far", "[0.0, 0.0, 0.2]");
    let mut scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let e = scene.set_robot(&far).unwrap_err().to_string();
    assert!(
        e.contains("far/robot.toml") && e.contains("grasp_offset"),
        "{e}"
    );
    // 4 mm shallower: read into the scene's robot, and the default demo still passes.
    let near = folder("near", "[0.0, 0.0, -0.004]");
    scene.set_robot(&near).unwrap();
    assert_eq!(scene.robot_config.grasp_offset, [0.0, 0.0, -0.004]);
    let out = d.path().join("run");
    let o = lfo(&[
        "run",
        "--robot",
        near.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-report",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

#[test]
fn the_fingers_open_no_wider_than_robot_toml_says() {
    let d = tempfile::tempdir().unwrap();
    let folder = |name: &str, extra: &str| {
        let f = d.path().join(name);
        std::fs::create_dir_all(&f).unwrap();
        std::fs::write(
            f.join("robot.toml"),
            format!("{}\n{extra}\n", panda_robot_toml()),
        )
        .unwrap();
        f
    };
    // Past the finger joint's URDF limit (0.04 m): refused, naming the setting.
    let wide = folder("wide", "finger_open = 0.5");
    let mut scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let e = scene.set_robot(&wide).unwrap_err().to_string();
    assert!(
        e.contains("wide/robot.toml") && e.contains("finger_open"),
        "{e}"
    );
    // Opened to 2 x 30 mm, the fingers cannot take the 66 mm cup: the default demo fails at
    // the cup's grasp, saying so, while the handle (a 20 mm bar) is still turned.
    let narrow = folder("narrow", "finger_open = 0.03");
    let out = d.path().join("run");
    let o = lfo(&[
        "run",
        "--robot",
        narrow.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-report",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let sim: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sim.json")).unwrap()).unwrap();
    let failed = sim["outcomes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["ok"] == false)
        .unwrap();
    assert_eq!(failed["object"], "cup", "{failed}");
    assert_eq!(failed["action"], "grasp_object", "{failed}");
    let why = failed["message"].as_str().unwrap();
    assert!(
        why.contains("the cup is 66 mm across, wider than the fingers open (60 mm)"),
        "{why}"
    );
    let turned = sim["outcomes"]
        .as_array()
        .unwrap()
        .iter()
        .any(|s| s["action"] == "open_by_rotate" && s["ok"] == true);
    assert!(turned);
}
