//! The scene's tasks executed in physics, checked against independent expectations: the
//! microwave's geometry (from microwave.urdf and its placement), the door's angle, the
//! expected contact-state sequences written beside the tasks; and the ways a wrong task must
//! fail: a wrong hinge, a cup put outside the cavity, a dropped cup.

use lfo::geom::Pose;
use lfo::scene::Scene;
use lfo::sim::contacts::ContactState;
use lfo::sim::{simulate, SimOptions, SimRun};
use lfo::task::{Joint, TaskModel};
use rapier3d::glamx::DVec3;
use std::path::Path;
use std::sync::OnceLock;

fn scene() -> &'static Scene {
    static SCENE: OnceLock<Scene> = OnceLock::new();
    SCENE.get_or_init(|| Scene::load(Path::new("scenes/microwave")).expect("scene loads"))
}

fn task(name: &str) -> TaskModel {
    TaskModel::load(Path::new(&format!("scenes/microwave/tasks/{name}.json"))).expect("task loads")
}

fn expected(name: &str) -> Vec<ContactState> {
    let text = std::fs::read_to_string(format!("scenes/microwave/tasks/{name}.expected.json"))
        .expect("expected sequence");
    serde_json::from_str(&text).expect("expected sequence parses")
}

fn run(t: &TaskModel) -> SimRun {
    simulate(scene(), t, SimOptions::default()).expect("simulation runs")
}

fn heat_cup() -> &'static SimRun {
    static RUN: OnceLock<SimRun> = OnceLock::new();
    RUN.get_or_init(|| run(&task("heat-cup")))
}

fn door_angles(r: &SimRun) -> Vec<f64> {
    let i = r
        .articulations
        .iter()
        .position(|a| a == "door")
        .expect("door");
    r.samples.iter().map(|s| s.articulations[i]).collect()
}

fn report(r: &SimRun) -> String {
    let mut s = format!("failure: {:?}\n", r.failure);
    for o in &r.outcomes {
        s += &format!("  {} {:?} ok={} {}\n", o.index, o.action, o.ok, o.message);
    }
    for st in &r.contact_states {
        s += &format!("  {:.2}-{:.2} {}\n", st.start, st.end, st.state);
    }
    s
}

#[test]
fn heat_cup_succeeds_with_every_step() {
    let r = heat_cup();
    assert!(r.success, "{}", report(r));
    assert_eq!(r.outcomes.len(), task("heat-cup").steps.len());
    assert!(r.outcomes.iter().all(|o| o.ok));
}

#[test]
fn heat_cup_opens_the_door_past_80_degrees_and_closes_it_below_5() {
    let r = heat_cup();
    let angles = door_angles(r);
    let max = angles.iter().cloned().fold(f64::MIN, f64::max);
    assert!(
        max >= 80f64.to_radians(),
        "door opened to {:.1} degrees",
        max.to_degrees()
    );
    let last = r.final_articulation("door").unwrap();
    assert!(
        last <= 5f64.to_radians(),
        "door ended at {:.1} degrees",
        last.to_degrees()
    );
}

#[test]
fn heat_cup_leaves_the_cup_upright_on_the_microwave_floor_inside_the_cavity() {
    let r = heat_cup();
    let cup = r.final_pose("cup").unwrap().to_dpose();
    // The cavity of microwave.urdf (x 0..0.34, y -0.16..0.16, floor top z 0.02) placed at
    // (0.60, 0.03, 0); the cup is 0.066 wide and 0.09 tall.
    let (x, y, z) = (cup.translation.x, cup.translation.y, cup.translation.z);
    let r_cup = 0.033;
    assert!(x > 0.60 + r_cup && x < 0.94 - r_cup, "cup x {x}");
    assert!(y > -0.13 + r_cup && y < 0.19 - r_cup, "cup y {y}");
    assert!(
        (z - (0.02 + 0.045)).abs() < 0.003,
        "cup centre at z {z}, not resting on the floor"
    );
    let up = cup.rotation * DVec3::Z;
    assert!(up.z > 5f64.to_radians().cos(), "cup tilted: axis {up:?}");
    let last = &r.contact_states.last().unwrap().state;
    assert!(
        last.contacts.contains(&"cup-microwave_floor".to_string()),
        "{last}"
    );
}

#[test]
fn heat_cup_contact_state_sequence_is_the_expected_one() {
    let r = heat_cup();
    assert_eq!(r.sequence(), expected("heat-cup"), "{}", report(r));
}

#[test]
fn two_runs_are_bit_identical() {
    let a = serde_json::to_string(heat_cup()).unwrap();
    let b = serde_json::to_string(&run(&task("heat-cup"))).unwrap();
    assert!(a == b, "two runs of heat-cup differ");
}

#[test]
fn open_close_door_gives_its_expected_sequence() {
    let r = run(&task("open-close-door"));
    assert!(r.success, "{}", report(&r));
    assert_eq!(r.sequence(), expected("open-close-door"), "{}", report(&r));
    let max = door_angles(&r).into_iter().fold(f64::MIN, f64::max);
    assert!(max >= 80f64.to_radians());
}

#[test]
fn move_cup_gives_its_expected_sequence_and_moves_the_cup() {
    let r = run(&task("move-cup"));
    assert!(r.success, "{}", report(&r));
    assert_eq!(r.sequence(), expected("move-cup"), "{}", report(&r));
    let cup = r.final_pose("cup").unwrap();
    assert!(
        (cup.position[0] - 0.46).abs() < 0.01 && (cup.position[1] - 0.32).abs() < 0.01,
        "{cup:?}"
    );
    assert!((cup.position[2] - 0.045).abs() < 0.003, "{cup:?}");
}

fn with_hinge(f: impl Fn(&mut [f64; 3], &mut [f64; 3])) -> TaskModel {
    let mut t = task("heat-cup");
    for s in &mut t.steps {
        if let Some(Joint::Revolute { axis, point, .. }) = &mut s.joint {
            f(axis, point);
        }
    }
    t
}

fn assert_hinge_failure(r: &SimRun) {
    assert!(!r.success, "a wrong hinge went unnoticed:\n{}", report(r));
    let failed = r.outcomes.iter().find(|o| !o.ok).expect("a failed step");
    assert_eq!(failed.index, 1, "{}", report(r));
    assert!(
        failed.message.contains("slipped") || failed.message.contains("lost its grasp"),
        "{}",
        failed.message
    );
    assert!(r
        .failure
        .as_ref()
        .unwrap()
        .contains("step 1 (open_by_rotate)"));
}

#[test]
fn hinge_moved_15_cm_fails_with_the_slip_reported() {
    let r = run(&with_hinge(|_, p| p[0] += 0.15));
    assert_hinge_failure(&r);
}

#[test]
fn hinge_6_cm_off_is_felt_in_the_turn_and_the_door_opens() {
    // A hinge estimated 6 cm off along the door's normal (a poor recording's error): the
    // wrist feels the real hinge in the first 15 degrees of the turn and goes on about it.
    let r = run(&with_hinge(|_, p| p[0] -= 0.06));
    assert!(r.success, "{}", report(&r));
    let open = &r.outcomes[1];
    let felt: f64 = open
        .message
        .split("felt the hinge ")
        .nth(1)
        .and_then(|m| m.split(" mm").next())
        .and_then(|m| m.parse().ok())
        .unwrap_or_else(|| panic!("{}", open.message));
    assert!((55.0..=65.0).contains(&felt), "{}", open.message);
    assert!(open.max_slip_mm < 5.0, "{}", report(&r));
    let door = open
        .message
        .split("door at ")
        .nth(1)
        .and_then(|m| m.split(" degrees").next())
        .and_then(|m| m.parse::<f64>().ok())
        .unwrap();
    assert!((85.0..95.0).contains(&door), "{}", open.message);
    let closed = r
        .final_articulations
        .iter()
        .find(|a| a.0 == "door")
        .unwrap()
        .1;
    assert!(closed.to_degrees() < 5.0, "{}", report(&r));
}

#[test]
fn hinge_6_cm_off_fails_on_a_robot_that_does_not_feel_it() {
    // The same task on a robot whose wrist turns about the task's hinge only
    // (`skills.feel_hinge = 0`): the handle is pulled out of the fingers.
    let mut stiff = scene().clone();
    stiff.robot_config.skills.feel_hinge = 0.0;
    let task = with_hinge(|_, p| p[0] -= 0.06);
    let r = simulate(&stiff, &task, SimOptions::default()).unwrap();
    assert_hinge_failure(&r);
}

#[test]
fn hinge_axis_tilted_30_degrees_fails_with_the_slip_reported() {
    let a = 30f64.to_radians();
    let r = run(&with_hinge(|axis, _| *axis = [a.sin(), 0.0, a.cos()]));
    assert_hinge_failure(&r);
}

#[test]
fn cup_put_outside_the_cavity_is_reported() {
    let mut t = task("heat-cup");
    // Carry the cup to the table in front of the microwave instead of into it.
    t.steps[8].target = Some(Pose::new([0.42, 0.03, 0.10], [0.0, 0.0, 0.0]));
    let r = run(&t);
    assert!(!r.success);
    let failed = r.outcomes.iter().find(|o| !o.ok).unwrap();
    assert_eq!(failed.index, 9, "{}", report(&r));
    assert!(
        failed.message.contains("did not reach microwave_floor"),
        "{}",
        failed.message
    );
    assert!(failed.message.contains("table"), "{}", failed.message);
}

#[test]
fn dropped_cup_is_reported() {
    let mut weak = scene().clone();
    weak.robot_config.grip_force = 1.0;
    let r = simulate(&weak, &task("move-cup"), SimOptions::default()).unwrap();
    assert!(!r.success, "{}", report(&r));
    let failed = r.outcomes.iter().find(|o| !o.ok).unwrap();
    assert!(
        failed.message.contains("slipped") || failed.message.contains("lost its grasp"),
        "{}",
        report(&r)
    );
}

#[test]
fn slide_moves_the_held_object_along_the_direction_by_the_travel() {
    let t: TaskModel = serde_json::from_str(
        r#"{"name": "slide", "steps": [
            {"action": "grasp_object", "object": "cup"},
            {"action": "detach_from_plane", "object": "cup", "surfaces": ["table_top"], "distance": 0.05},
            {"action": "open_by_slide", "object": "cup", "joint": {"prismatic": {"direction": [0, -1, 0], "travel": 0.06}}},
            {"action": "close_by_slide", "object": "cup", "joint": {"prismatic": {"direction": [0, -1, 0], "travel": 0.02}}}
        ]}"#,
    )
    .unwrap();
    let r = run(&t);
    assert!(r.success, "{}", report(&r));
    let start = scene().object_pose("cup").unwrap().translation;
    let end = r.final_pose("cup").unwrap().to_dpose().translation;
    assert!(
        (end.y - (start.y - 0.04)).abs() < 0.003,
        "cup y {} from {}",
        end.y,
        start.y
    );
    assert!(
        (end.x - start.x).abs() < 0.003,
        "cup x {} from {}",
        end.x,
        start.x
    );
}

#[test]
fn a_slide_without_the_object_in_hand_fails_saying_so() {
    let t: TaskModel = serde_json::from_str(
        r#"{"name": "slide", "steps": [
            {"action": "open_by_slide", "object": "handle", "joint": {"prismatic": {"direction": [1, 0, 0], "travel": 0.1}}}
        ]}"#,
    )
    .unwrap();
    let r = run(&t);
    assert!(!r.success);
    assert!(r
        .failure
        .unwrap()
        .contains("needs handle in the gripper, which is empty"));
}

#[test]
fn a_run_round_trips_through_json() {
    let r = run(&task("move-cup"));
    let text = serde_json::to_string(&r).unwrap();
    let back: SimRun = serde_json::from_str(&text).unwrap();
    assert_eq!(back.sequence(), r.sequence());
    assert_eq!(back.outcomes.len(), r.outcomes.len());
    assert!(
        serde_json::to_string(&back).unwrap() == text,
        "the run changes through JSON"
    );
}

/// A free-move target 1-3 cm beyond the arm's reach either way round the approach (made for
/// this arm: the tool pointing down, far out to the right of the base).
fn just_out_of_reach() -> Pose {
    use lfo::geom::Iso3;
    use rapier3d::glamx::DQuat;
    let p = Pose {
        position: [0.241, -0.425, 0.36],
        rpy: [0.0, std::f64::consts::FRAC_PI_2, 1.163],
    };
    let chain = scene().chain();
    let t = p.to_dpose();
    let flipped = Iso3::from_parts(
        t.translation,
        t.rotation * DQuat::from_rotation_z(std::f64::consts::PI),
    );
    for pose in [t, flipped] {
        let err = chain
            .ik(&pose, &scene().robot_config.home)
            .expect_err("the pose must be out of reach for this test");
        assert!(err.position_error_mm < 30.0, "{err}");
    }
    p
}

fn free_moves(targets: &[Pose]) -> TaskModel {
    let steps: Vec<serde_json::Value> = targets
        .iter()
        .map(|p| serde_json::json!({"action": "move_hand", "target": p}))
        .collect();
    serde_json::from_value(serde_json::json!({"name": "via", "steps": steps})).expect("task")
}

#[test]
fn a_via_point_a_little_out_of_reach_is_left_out_when_a_move_follows() {
    let reachable = Pose {
        position: [0.35, -0.2, 0.36],
        rpy: [0.0, std::f64::consts::FRAC_PI_2, 1.163],
    };
    let r = run(&free_moves(&[just_out_of_reach(), reachable]));
    assert!(r.success, "{}", report(&r));
    assert!(r.outcomes[0].message.contains("left out"), "{}", report(&r));
    assert!(
        r.outcomes[1].message.contains("from the target"),
        "{}",
        report(&r)
    );
}

#[test]
fn a_via_point_farther_out_of_reach_is_lowered_into_reach_when_a_move_follows() {
    // At the safe height, 0.36 m, this point far out to the right is beyond the arm's reach
    // by more than 3 cm either way round the approach, too far to be left out; lower down the
    // arm reaches it.
    use rapier3d::glamx::DQuat;
    let far = Pose {
        position: [0.32, -0.428, 0.36],
        rpy: [0.0, std::f64::consts::FRAC_PI_2, 1.313],
    };
    let chain = scene().chain();
    let t = far.to_dpose();
    let home = scene().robot_config.home.clone();
    for rot in [
        t.rotation,
        t.rotation * DQuat::from_rotation_z(std::f64::consts::PI),
    ] {
        let miss = chain.ik(&lfo::geom::Iso3::from_parts(t.translation, rot), &home);
        assert!(
            miss.as_ref().is_err_and(|e| e.position_error_mm > 30.0),
            "{miss:?}"
        );
    }
    let reachable = Pose {
        position: [0.35, -0.2, 0.36],
        rpy: [0.0, std::f64::consts::FRAC_PI_2, 1.163],
    };
    let r = run(&free_moves(&[far, reachable]));
    assert!(r.success, "{}", report(&r));
    let m = &r.outcomes[0].message;
    assert!(
        m.contains("lowered") && m.contains("to come within reach"),
        "{}",
        report(&r)
    );
    // The lowered move itself is reached: the tool stood within a few mm of the point below.
    let mm: f64 = m
        .split("tool at ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|v| v.parse().ok())
        .expect("distance in the message");
    assert!(mm < 5.0, "{m}");
}

#[test]
fn a_last_move_out_of_reach_fails_naming_the_pose() {
    let r = run(&free_moves(&[just_out_of_reach()]));
    assert!(!r.success);
    let f = r.failure.clone().unwrap_or_default();
    assert!(f.contains("unreachable") && f.contains("0.241"), "{f}");
}

/// Whether the pair (e.g. "robot-table") was in contact in any contact state of the run.
fn touched(r: &SimRun, pair: &str) -> bool {
    r.contact_states
        .iter()
        .any(|st| st.state.contacts.iter().any(|c| c == pair))
}

/// The scene with objects placed by a layout (JSON, as a synthetic dataset's manifest gives it).
fn with_layout(json: &str) -> Scene {
    let mut s = scene().clone();
    let layout: lfo::synth::dataset::Layout = serde_json::from_str(json).expect("layout parses");
    layout.apply(&mut s).expect("objects exist");
    s
}

/// The scene with the microwave and the cup placed as `close-door-past-cup.json` expects
/// them: the cup starts inside the microwave and is set down in front of its door.
fn scene_for_close_past_cup() -> Scene {
    with_layout(
        r#"{"poses": {
            "cup": {"position": [0.8027, 0.0293, 0.065], "rpy": [0.0, 0.0, 0.7119]},
            "microwave": {"position": [0.6333, 0.0152, 0.0], "rpy": [0.0, 0.0, 0.0835]}
        }}"#,
    )
}

#[test]
fn a_door_closes_past_a_cup_set_down_in_front_of_it_without_touching_it() {
    // Taking the given handle grasp, the wrist sweeps through where the cup stands as the
    // door comes shut; a grasp turned about the fingers' closing axis keeps it clear.
    let t = TaskModel::load(Path::new("tests/fixtures/close-door-past-cup.json")).expect("task");
    let s = scene_for_close_past_cup();
    let r = simulate(&s, &t, SimOptions::default()).expect("simulation runs");
    assert!(r.success, "{}", report(&r));
    assert!(
        !touched(&r, "cup-robot"),
        "the arm touched the cup: {}",
        report(&r)
    );
    let last = *door_angles(&r).last().expect("samples");
    assert!(
        last < 5f64.to_radians(),
        "door at {:.1} deg",
        last.to_degrees()
    );
    // The cup stands where it was set down (in front of the door, on the table).
    let cup = r.final_pose("cup").expect("cup");
    let put = DVec3::new(0.3609, 0.2143, 0.0711);
    let p = DVec3::from_array(cup.position);
    assert!(
        (p.truncate() - put.truncate()).length() < 0.03,
        "cup at {p:?}, set down at {put:?}"
    );
}

#[test]
fn a_cup_set_down_far_out_beside_the_microwave_is_lowered_with_the_arm_clear_of_the_table() {
    // The cup goes from (0.42, 0.39) to (0.54, 0.43) on the table, left of the microwave.
    // Carried straight in the posture it was taken in, the forearm comes down onto the table
    // as the cup is lowered; the carry ends where the lowering keeps the arm clear (here a
    // little short of the spot, as the step says).
    let s = with_layout(
        r#"{"poses": {
            "cup": {"position": [0.4185, 0.3872, 0.045], "rpy": [0.0, 0.0, 0.9729]},
            "microwave": {"position": [0.6023, 0.0256, 0.0], "rpy": [0.0, 0.0, -0.0346]}
        }}"#,
    );
    let t =
        TaskModel::load(Path::new("tests/fixtures/set-down-beside-microwave.json")).expect("task");
    let r = simulate(&s, &t, SimOptions::default()).expect("simulation runs");
    assert!(r.success, "{}", report(&r));
    assert!(
        !touched(&r, "robot-table"),
        "the arm touched the table: {}",
        report(&r)
    );
    let cup = r.final_pose("cup").expect("cup");
    let p = DVec3::from_array(cup.position);
    let target = DVec3::new(0.5415, 0.4279, 0.045);
    assert!(
        (p - target).length() < 0.03,
        "cup at {p:?}, to be set down at {target:?}: {}",
        report(&r)
    );
}

/// The scene with the microwave and the cup placed as `take-out-through-narrow-door.json`
/// expects them: the cup inside, the microwave turned 3 degrees.
fn scene_for_narrow_door() -> Scene {
    with_layout(
        r#"{"poses": {
            "cup": {"position": [0.765, 0.0675, 0.065], "rpy": [0.0, 0.0, 1.0304]},
            "microwave": {"position": [0.5952, 0.0759, 0.0], "rpy": [0.0, 0.0, -0.0492]}
        }}"#,
    )
}

#[test]
fn a_door_opened_too_little_for_the_arm_is_opened_on_to_take_the_cup_out_clear_of_it() {
    // The task opens the door 81.7 degrees, as the hand did; through that opening the elbow
    // meets the door's edge as the gripper reaches the cup. The scene lets the robot open it
    // on to 100 degrees (`passage_deg`), and it does as far as it needs.
    let t = TaskModel::load(Path::new(
        "tests/fixtures/take-out-through-narrow-door.json",
    ))
    .expect("task");
    let s = scene_for_narrow_door();
    assert_eq!(
        s.articulation("door").and_then(|a| a.passage_deg),
        Some(100.0)
    );
    let r = simulate(&s, &t, SimOptions::default()).expect("simulation runs");
    assert!(r.success, "{}", report(&r));
    assert!(
        !touched(&r, "door-robot"),
        "the arm touched the door: {}",
        report(&r)
    );
    assert!(
        r.outcomes[1].message.contains("farther than asked"),
        "{}",
        report(&r)
    );
    let angles = door_angles(&r);
    let widest = angles.iter().copied().fold(f64::MIN, f64::max).to_degrees();
    assert!(
        widest > 83.0 && widest < 101.0,
        "door opened to {widest:.1} deg"
    );
    let last = angles.last().expect("samples").to_degrees();
    assert!(last < 5.0, "door at {last:.1} deg at the end");
    let cup = DVec3::from_array(r.final_pose("cup").expect("cup").position);
    let put = DVec3::new(0.4579, 0.5065, 0.045);
    assert!(
        (cup - put).length() < 0.03,
        "cup at {cup:?}, put at {put:?}"
    );
    // Held to the demonstrated opening, the arm runs into the door.
    let mut held = s.clone();
    held.config.articulations[0].passage_deg = None;
    let r = simulate(&held, &t, SimOptions::default()).expect("simulation runs");
    assert!(touched(&r, "door-robot"), "{}", report(&r));
}

#[test]
fn a_cup_set_down_short_inside_the_microwave_is_lowered_as_far_as_the_wrist_allows() {
    // The way to the demonstrated spot at the back of the microwave is blocked, so the cup is
    // set down 2 cm short of it; from there the arm cannot follow the whole planned descent
    // (8 cm: the wrist would reach its limits), but it can go down far enough for the cup to
    // stand on the floor, 2 cm below.
    let s = with_layout(
        r#"{"poses": {
            "cup": {"position": [0.4048, 0.4271, 0.045], "rpy": [0.0, 0.0, 0.7067]},
            "microwave": {"position": [0.622, -0.0012, 0.0], "rpy": [0.0, 0.0, 0.0119]}
        }}"#,
    );
    let t = TaskModel::load(Path::new("tests/fixtures/put-in-at-wrist-limit.json")).expect("task");
    let r = simulate(&s, &t, SimOptions::default()).expect("simulation runs");
    assert!(r.success, "{}", report(&r));
    assert!(
        r.outcomes[9].message.contains("rests on microwave_floor"),
        "{}",
        report(&r)
    );
    // The cup stands inside, on the floor (2 cm above the table), the door shut.
    let cup = DVec3::from_array(r.final_pose("cup").expect("cup").position);
    assert!(
        cup.x > 0.65 && (cup.z - 0.065).abs() < 0.01,
        "cup at {cup:?}"
    );
    let last = door_angles(&r).last().expect("samples").to_degrees();
    assert!(last < 5.0, "door at {last:.1} deg at the end");
}

#[test]
fn a_door_opened_too_little_for_the_put_inside_opens_on_until_the_arm_clears_it() {
    // heat-cup with the door opened to only 55 degrees and closed by as much: the arm that
    // lets go of the cup inside and retreats would meet the door there, so the opening goes
    // on (up to the scene's passage_deg) and the gripper never touches the door.
    let mut t = task("heat-cup");
    for s in &mut t.steps {
        if let Some(Joint::Revolute { angle, .. }) = &mut s.joint {
            *angle = 55f64.to_radians();
        }
    }
    let r = run(&t);
    let widest = door_angles(&r).into_iter().fold(f64::MIN, f64::max);
    assert!(
        widest > 60f64.to_radians(),
        "door opened to {:.1} degrees\n{}",
        widest.to_degrees(),
        report(&r)
    );
    assert!(
        widest <= 100.5f64.to_radians(),
        "past passage_deg: {:.1}",
        widest.to_degrees()
    );
    let touched = r
        .contact_states
        .iter()
        .find(|s| s.state.contacts.iter().any(|c| c == "door-gripper"));
    assert!(touched.is_none(), "{}", report(&r));
    assert!(r.success, "{}", report(&r));
}
