//! Bad input to scenes, URDF models and tasks: each is a clear error naming the file and the
//! problem, never a panic.

use lfo::geom::Pose;
use lfo::robot::load_urdf;
use lfo::scene::Scene;
use lfo::sim::{simulate, SimOptions};
use lfo::task::{Action, Step, TaskModel};
use std::path::{Path, PathBuf};

fn panda() -> PathBuf {
    Path::new("robots/panda/panda.urdf").canonicalize().unwrap()
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn scene_text(urdf: &Path) -> String {
    format!(
        r#"name = "t"
[robot]
urdf = "{}"
tool_link = "panda_tcp"
gripper_links = ["panda_hand"]
finger_joint = "panda_finger_joint1"
home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
"#,
        urdf.display()
    )
}

const ONE_LINK: &str = r#"<robot name="r">
  <link name="a"/>
  <link name="b"><collision><geometry>GEOM</geometry></collision></link>
  <joint name="j" type="TYPE"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#;

fn urdf(geom: &str, kind: &str) -> String {
    ONE_LINK.replace("GEOM", geom).replace("TYPE", kind)
}

#[test]
fn missing_urdf_file_names_the_file() {
    let d = tempfile::tempdir().unwrap();
    let scene = write(
        d.path(),
        "scene.toml",
        &scene_text(&d.path().join("nowhere.urdf")),
    );
    let e = Scene::load(&scene).unwrap_err().to_string();
    assert!(
        e.contains("nowhere.urdf") && e.contains("cannot read URDF"),
        "{e}"
    );
}

#[test]
fn missing_mesh_names_the_mesh_and_link() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "r.urdf",
        &urdf(r#"<mesh filename="meshes/gone.obj"/>"#, "revolute"),
    );
    let e = load_urdf(&p).unwrap_err().to_string();
    assert!(
        e.contains("r.urdf") && e.contains("meshes/gone.obj") && e.contains("link 'b'"),
        "{e}"
    );
    let p = write(
        d.path(),
        "s.urdf",
        &urdf(r#"<mesh filename="package://nopkg/m.stl"/>"#, "revolute"),
    );
    let e = load_urdf(&p).unwrap_err().to_string();
    assert!(
        e.contains("package 'nopkg'") && e.contains("not found"),
        "{e}"
    );
}

#[test]
fn malformed_urdf_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "bad.urdf", r#"<robot name="r"><link name="a">"#);
    let e = load_urdf(&p).unwrap_err().to_string();
    assert!(
        e.contains("bad.urdf") && e.contains("malformed URDF"),
        "{e}"
    );
    // A joint naming a link that does not exist.
    let p = write(
        d.path(),
        "dangling.urdf",
        &urdf(r#"<box size="0.1 0.1 0.1"/>"#, "revolute")
            .replace(r#"<child link="b"/>"#, r#"<child link="c"/>"#),
    );
    let e = load_urdf(&p).unwrap_err().to_string();
    assert!(e.contains("link 'c', which does not exist"), "{e}");
}

#[test]
fn unknown_and_unsupported_joint_types_are_errors() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "hinge.urdf",
        &urdf(r#"<box size="0.1 0.1 0.1"/>"#, "hinge"),
    );
    let e = load_urdf(&p).unwrap_err().to_string();
    assert!(
        e.contains("hinge.urdf") && e.contains("joint 'j' has type 'hinge'"),
        "{e}"
    );
    let p = write(
        d.path(),
        "planar.urdf",
        &urdf(r#"<box size="0.1 0.1 0.1"/>"#, "planar"),
    );
    let e = load_urdf(&p).unwrap_err().to_string();
    assert!(e.contains("type 'planar'"), "{e}");
}

#[test]
fn scene_without_robot_or_with_unknown_keys_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "scene.toml", "name = \"empty\"\n");
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(e.contains("scene.toml") && e.contains("no [robot]"), "{e}");
    let text = scene_text(&panda()) + "colour = \"red\"\n";
    let p = write(d.path(), "scene.toml", &text);
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(e.contains("scene.toml") && e.contains("colour"), "{e}");
    let text = scene_text(&panda())
        + "[[objects]]\nname = \"cup\"\nsphere = 0.03\nmass = 0.1\npose = { position = [0.5, 0.0, 0.1] }\nshiny = true\n";
    let p = write(d.path(), "scene.toml", &text);
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(e.contains("shiny"), "{e}");
}

#[test]
fn zero_substeps_or_solver_passes_are_an_error() {
    let d = tempfile::tempdir().unwrap();
    for physics in [
        "solver_iterations = 0",
        "articulation_substeps = 0",
        "articulation_passes = 0",
    ] {
        let text = scene_text(&panda()) + &format!("[physics]\n{physics}\n");
        let p = write(d.path(), "scene.toml", &text);
        let e = Scene::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("scene.toml") && e.contains("must be positive"),
            "{physics}: {e}"
        );
    }
    let text =
        scene_text(&panda()) + "[physics]\narticulation_substeps = 2\narticulation_passes = 2\n";
    let p = write(d.path(), "scene.toml", &text);
    let s = Scene::load(&p).unwrap();
    assert_eq!(s.config.physics.articulation_substeps, Some(2));
    assert_eq!(s.config.physics.articulation_passes, 2);
}

#[test]
fn scene_with_a_nan_pose_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let text = scene_text(&panda())
        + "[[objects]]\nname = \"cup\"\nsphere = 0.03\nmass = 0.1\npose = { position = [0.5, nan, 0.1] }\n";
    let p = write(d.path(), "scene.toml", &text);
    let e = Scene::load(&p).unwrap_err().to_string();
    assert!(e.contains("object 'cup' has a non-finite pose"), "{e}");
}

#[test]
fn grasp_turn_out_of_range_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let cup = "[[objects]]\nname = \"cup\"\nsphere = 0.03\nmass = 0.1\npose = { position = [0.5, 0.0, 0.1] }\n";
    for turn in ["120.0", "-5.0", "nan"] {
        let text = scene_text(&panda())
            + cup
            + &format!("[[grasps]]\nname = \"cup\"\nobject = \"cup\"\npoint = [0.0, 0.0, 0.0]\napproach = [1.0, 0.0, 0.0]\nturn_deg = {turn}\n");
        let p = write(d.path(), "scene.toml", &text);
        let e = Scene::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("scene.toml") && e.contains("grasp 'cup' has turn_deg"),
            "{e}"
        );
    }
}

#[test]
fn door_passage_out_of_range_is_an_error() {
    // The microwave scene, with the door's passage_deg below its open_min_deg (10), above its
    // hinge's upper limit (1.9 rad, 108.9 degrees) and not a number.
    let d = tempfile::tempdir().unwrap();
    std::fs::copy(
        "scenes/microwave/microwave.urdf",
        d.path().join("microwave.urdf"),
    )
    .unwrap();
    let robot = std::fs::canonicalize("robots").unwrap();
    let text = std::fs::read_to_string("scenes/microwave/scene.toml")
        .unwrap()
        .replace("../../robots", &robot.display().to_string());
    assert!(text.contains("passage_deg = 100.0"));
    for bad in ["5.0", "120.0", "nan"] {
        let t = text.replace("passage_deg = 100.0", &format!("passage_deg = {bad}"));
        let p = write(d.path(), "scene.toml", &t);
        let e = Scene::load(&p).unwrap_err().to_string();
        assert!(
            e.contains("scene.toml")
                && e.contains("articulation 'door' has passage_deg")
                && e.contains("108.9"),
            "{e}"
        );
    }
    let p = write(d.path(), "scene.toml", &text);
    assert!(Scene::load(&p).is_ok());
}

#[test]
fn task_with_unknown_object_or_action_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let p = write(
        d.path(),
        "t.json",
        r#"{"name": "t", "steps": [{"action": "grasp_object", "object": "mug"}]}"#,
    );
    let t = TaskModel::load(&p).unwrap();
    let e = simulate(&scene, &t, SimOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("step 0 (grasp_object): unknown object 'mug'") && e.contains("cup"),
        "{e}"
    );
    let p = write(
        d.path(),
        "u.json",
        r#"{"name": "t", "steps": [{"action": "fly", "object": "cup"}]}"#,
    );
    let e = TaskModel::load(&p).unwrap_err().to_string();
    assert!(
        e.contains("u.json") && e.contains("unknown variant `fly`"),
        "{e}"
    );
    let p = write(
        d.path(),
        "s.json",
        r#"{"name": "t", "steps": [{"action": "attach_to_plane", "object": "cup", "surfaces": ["ceiling"]}]}"#,
    );
    let t = TaskModel::load(&p).unwrap();
    let e = simulate(&scene, &t, SimOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown surface 'ceiling'"), "{e}");
}

#[test]
fn nan_in_a_task_pose_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "nan.json",
        r#"{"name": "t", "steps": [{"action": "move_hand", "target": {"position": [0.4, NaN, 0.3]}}]}"#,
    );
    let e = TaskModel::load(&p).unwrap_err().to_string();
    assert!(e.contains("nan.json") && e.contains("NaN"), "{e}");
    let t = TaskModel {
        name: "t".into(),
        steps: vec![Step {
            action: Action::MoveHand,
            object: None,
            surfaces: vec![],
            target: Some(Pose::new([0.4, f64::NAN, 0.3], [0.0; 3])),
            distance: None,
            joint: None,
            origin: None,
        }],
    };
    let e = t.check().unwrap_err();
    assert!(
        e.contains("step 0 (move_hand)") && e.contains("non-finite"),
        "{e}"
    );
}

#[test]
fn unreachable_target_fails_the_step_naming_step_and_pose() {
    let scene = Scene::load(Path::new("scenes/microwave")).unwrap();
    let t: TaskModel = serde_json::from_str(
        r#"{"name": "t", "steps": [{"action": "move_hand", "target": {"position": [1.6, 0.0, 0.3], "rpy": [0, 1.5708, 0]}}]}"#,
    )
    .unwrap();
    let r = simulate(&scene, &t, SimOptions::default()).unwrap();
    assert!(!r.success);
    let f = r.failure.unwrap();
    assert!(
        f.contains("step 0 (move_hand)") && f.contains("unreachable") && f.contains("1.600"),
        "{f}"
    );
}
