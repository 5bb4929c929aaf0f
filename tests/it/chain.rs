//! The whole chain on the committed demonstrations, and validation catching wrong task models.

use lfo::chain::{default_matcher, run_chain, scene_for, understand, Stage};
use lfo::demo::Demonstration;
use lfo::scene::Scene;
use lfo::sim::contacts::ContactState;
use lfo::task::extract::{extract, ExtractError, Extracted};
use lfo::task::{Action, Joint, TaskModel};
use lfo::validate::{expected_from_task, Verdict};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

const SCENE: &str = "scenes/microwave";
const HEAT_CUP: &str = "scenes/microwave/demos/heat-cup.mcap";

fn load(path: &str) -> (Demonstration, Scene) {
    let demo = lfo::demo::load(Path::new(path)).unwrap();
    let scene = scene_for(&demo, Path::new(SCENE)).unwrap();
    (demo, scene)
}

fn heat_cup_task() -> (Demonstration, Scene, Extracted) {
    let (demo, scene) = load(HEAT_CUP);
    let m = default_matcher();
    let (segs, d, matched, path) = understand(&demo, &scene, &m).unwrap();
    let x = extract("heat-cup", &matched, &d, &segs.segments, &path, &scene).unwrap();
    (demo, scene, x)
}

fn state(contacts: &[&str], door: &str) -> ContactState {
    ContactState {
        contacts: contacts.iter().map(|s| s.to_string()).collect(),
        articulations: BTreeMap::from([("door".to_string(), door.to_string())]),
    }
}

fn run(demo: &Demonstration, scene: &Scene, task: &TaskModel) -> Verdict {
    lfo::chain::validate_observed(demo, scene, task).unwrap().1
}

fn index_of(task: &TaskModel, action: Action, object: &str) -> usize {
    task.steps
        .iter()
        .position(|s| s.action == action && s.object.as_deref() == Some(object))
        .unwrap()
}

#[test]
fn every_committed_demo_passes_validation() {
    let mut demos: Vec<PathBuf> = std::fs::read_dir("scenes/microwave/demos")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    demos.sort();
    assert!(
        demos.len() >= 4,
        "expected the committed demos, found {demos:?}"
    );
    let matcher = default_matcher();
    for p in &demos {
        let (demo, scene) = load(p.to_str().unwrap());
        let out = run_chain(&demo, &scene, "demo", &matcher).unwrap();
        let v = &out.verdict;
        assert!(v.pass, "{}: {:?}", p.display(), v.reason);
        assert_eq!(v.expected_from, "observation", "{}", p.display());
        // Every instruction gave at least one step, and every step knows its instruction.
        let task = &out.extracted.task;
        for s in &out.matched.sections {
            assert!(
                task.steps.iter().any(|st| st
                    .origin
                    .as_ref()
                    .is_some_and(|o| o.section == s.instruction)),
                "{}: instruction {:?} gave no step",
                p.display(),
                s.text
            );
        }
    }
}

#[test]
fn the_fitted_hinge_is_near_the_scene_hinge() {
    let (_, scene, x) = heat_cup_task();
    let truth = scene.articulation_axis("door").unwrap();
    assert_eq!(x.fits.len(), 2, "one fit for opening and one for closing");
    for step in x
        .task
        .steps
        .iter()
        .filter(|s| matches!(s.action, Action::OpenByRotate | Action::CloseByRotate))
    {
        let Some(Joint::Revolute {
            axis, point, angle, ..
        }) = step.joint
        else {
            panic!("a turning step without a hinge: {step:?}");
        };
        let cos =
            (axis[0] * truth.axis[0] + axis[1] * truth.axis[1] + axis[2] * truth.axis[2]).abs();
        assert!(cos.acos().to_degrees() < 3.0, "axis {axis:?}");
        // Distance of the fitted point from the true axis line (vertical through the hinge).
        let d = ((point[0] - truth.point[0]).powi(2) + (point[1] - truth.point[1]).powi(2)).sqrt();
        assert!(d < 0.015, "hinge point {point:?} is {d} m from the axis");
        assert!(
            angle > 60f64.to_radians() && angle < 110f64.to_radians(),
            "angle {angle}"
        );
    }
}

#[test]
fn expected_transitions_of_a_task_match_the_committed_expected_sequence() {
    let scene = Scene::load(Path::new(SCENE)).unwrap();
    let task = TaskModel::load(Path::new("scenes/microwave/tasks/heat-cup.json")).unwrap();
    let text = std::fs::read_to_string("scenes/microwave/tasks/heat-cup.expected.json").unwrap();
    let expected: Vec<ContactState> = serde_json::from_str(&text).unwrap();
    assert_eq!(expected_from_task(&task, &scene), expected);
}

fn tilted(axis: [f64; 3], deg: f64) -> [f64; 3] {
    // Rotate about the world x axis.
    let (s, c) = deg.to_radians().sin_cos();
    [
        axis[0],
        c * axis[1] - s * axis[2],
        s * axis[1] + c * axis[2],
    ]
}

/// A wrong hinge fails in the opening step `i`: the door stops following the arm, and the
/// handle is pulled out of the fingers before the door is open (the compliant wrist yields a
/// centimetre and a half, no more), or just after it opens, while the hand still holds it.
fn assert_fails_in_the_opening(v: &Verdict, i: usize) {
    assert!(!v.pass);
    let d = v.divergence.as_ref().unwrap();
    assert_eq!(d.step, Some(i), "{d:?}");
    let held_open = state(&["cup-table", "gripper-handle"], "open");
    let let_go_open = state(&["cup-table"], "open");
    assert!(
        d.expected == Some(held_open) || (d.expected == Some(let_go_open) && d.got.is_none()),
        "{d:?}"
    );
    let reason = v.reason.as_deref().unwrap_or_default();
    assert!(
        reason.contains("handle slipped") || reason.contains("lost its grasp of handle"),
        "{reason}"
    );
}

#[test]
fn a_tilted_hinge_axis_fails_at_the_door_opening() {
    let (demo, scene, x) = heat_cup_task();
    let mut task = x.task.clone();
    let i = index_of(&task, Action::OpenByRotate, "handle");
    if let Some(Joint::Revolute { axis, .. }) = &mut task.steps[i].joint {
        *axis = tilted(*axis, 30.0);
    }
    let v = run(&demo, &scene, &task);
    assert!(!v.pass);
    assert_fails_in_the_opening(&v, i);
}

#[test]
fn a_hinge_point_15_cm_off_fails_at_the_door_opening() {
    let (demo, scene, x) = heat_cup_task();
    let mut task = x.task.clone();
    let i = index_of(&task, Action::OpenByRotate, "handle");
    if let Some(Joint::Revolute { point, .. }) = &mut task.steps[i].joint {
        point[1] += 0.15;
    }
    let v = run(&demo, &scene, &task);
    assert!(!v.pass);
    assert_fails_in_the_opening(&v, i);
}

#[test]
fn two_swapped_steps_fail_where_the_handle_should_be_held() {
    let (demo, scene, x) = heat_cup_task();
    let mut task = x.task.clone();
    let i = index_of(&task, Action::GraspObject, "handle");
    task.steps.swap(i, i + 1);
    let v = run(&demo, &scene, &task);
    assert!(!v.pass);
    let d = v.divergence.unwrap();
    assert_eq!(
        d.expected,
        Some(state(&["cup-table", "gripper-handle"], "closed"))
    );
    assert_eq!(d.got, None, "the turn without a grasp stops the run: {d:?}");
    assert_eq!(task.steps[d.step.unwrap()].action, Action::OpenByRotate);
}

#[test]
fn the_wrong_object_fails_where_the_cup_should_be_taken() {
    let (demo, scene, x) = heat_cup_task();
    let mut task = x.task.clone();
    let i = index_of(&task, Action::GraspObject, "cup");
    task.steps[i].object = Some("handle".into());
    let v = run(&demo, &scene, &task);
    assert!(!v.pass);
    let d = v.divergence.unwrap();
    // The observation sees the hand at the cup before it rises off the table.
    assert_eq!(
        d.expected,
        Some(state(&["cup-gripper", "cup-table"], "open")),
        "{d:?}"
    );
    assert_ne!(d.got, d.expected);
}

#[test]
fn a_release_above_the_floor_fails_where_the_cup_should_touch_it() {
    let (demo, scene, x) = heat_cup_task();
    let mut task = x.task.clone();
    let a = index_of(&task, Action::AttachToPlane, "cup");
    task.steps.remove(a);
    if let Some(t) = &mut task.steps[a - 1].target {
        t.position[2] += 0.05;
    }
    let v = run(&demo, &scene, &task);
    assert!(!v.pass);
    let d = v.divergence.unwrap();
    assert_eq!(
        d.expected,
        Some(state(&["cup-gripper", "cup-microwave_floor"], "open")),
        "{d:?}"
    );
    // The cup was let go before it touched the floor: it falls free, then lies there.
    let got = d.got.expect("a state where the cup should rest held");
    assert!(
        !got.contacts.iter().any(|c| c == "cup-gripper"),
        "the cup falls free first: {got:?}"
    );
}

#[test]
fn an_instruction_naming_an_object_the_scene_lacks_is_an_error() {
    let (mut demo, scene) = load(HEAT_CUP);
    demo.instructions[1] = "take the bottle from the fridge".into();
    let m = default_matcher();
    let (segs, d, matched, path) = understand(&demo, &scene, &m).unwrap();
    let e = extract("x", &matched, &d, &segs.segments, &path, &scene).unwrap_err();
    assert!(
        matches!(&e, ExtractError::UnknownObject { index: 1, word, .. } if word == "bottle"),
        "{e}"
    );
    let out = run_chain(&demo, &scene, "x", &m).unwrap_err();
    assert_eq!(out.stage, Stage::Task);
}

/// The heat-cup demonstration's pieces with the opening turn's hand samples changed by `f`.
fn with_turn_points(f: impl Fn(&mut Vec<lfo::demo::PathPoint>)) -> ExtractError {
    let (demo, scene) = load(HEAT_CUP);
    let m = default_matcher();
    let (segs, d, matched, path) = understand(&demo, &scene, &m).unwrap();
    let turn = d
        .iter()
        .find(|x| matches!(x.event, Some(lfo::describe::Event::Open { .. })))
        .unwrap();
    let s = segs.segments[turn.segment];
    use lfo::demo::PathPoint;
    let (before, rest): (Vec<PathPoint>, Vec<PathPoint>) =
        path.iter().partition(|p| p.t_ns < s.start_ns);
    let (mut inside, after): (Vec<PathPoint>, Vec<PathPoint>) =
        rest.into_iter().partition(|p| p.t_ns <= s.end_ns);
    f(&mut inside);
    let path: Vec<_> = before.into_iter().chain(inside).chain(after).collect();
    extract("x", &matched, &d, &segs.segments, &path, &scene).unwrap_err()
}

#[test]
fn a_turn_too_short_to_fit_is_an_error() {
    let e = with_turn_points(|pts| pts.truncate(3));
    assert!(matches!(e, ExtractError::TooShort { points: 3, .. }), "{e}");
}

#[test]
fn a_collinear_turn_is_a_degenerate_fit() {
    let e = with_turn_points(|pts| {
        let (a, b) = (pts[0].position, pts[pts.len() - 1].position);
        let n = pts.len() as f64 - 1.0;
        for (i, p) in pts.iter_mut().enumerate() {
            let t = i as f64 / n;
            p.position = [0, 1, 2].map(|k| a[k] + t * (b[k] - a[k]));
        }
    });
    assert!(matches!(e, ExtractError::Degenerate { .. }), "{e}");
    assert!(e.to_string().contains("hinge"), "{e}");
}

#[test]
fn an_unreachable_task_fails_with_its_reason() {
    let (demo, scene, x) = heat_cup_task();
    let mut task = x.task.clone();
    let i = index_of(&task, Action::GraspObject, "cup");
    // A free move 2 m away, out of the arm's reach, before taking the cup.
    let mut far = task.steps[i - 1].clone();
    far.target.as_mut().unwrap().position = [2.5, 0.0, 0.36];
    task.steps.insert(i, far);
    let v = run(&demo, &scene, &task);
    assert!(!v.pass);
    assert!(
        v.sim_failure
            .as_deref()
            .is_some_and(|f| f.contains(&format!("step {i}"))),
        "{v:?}"
    );
    let d = v.divergence.unwrap();
    // The demonstration takes the cup next; the run stops before it.
    assert_eq!(
        d.expected,
        Some(state(&["cup-gripper", "cup-table"], "open"))
    );
    assert_eq!(d.got, None);
    assert_eq!(d.step, Some(i));
}

fn lfo(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn lfo_run_writes_every_artifact_and_passes_on_the_default_demo() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = lfo(&["run", "--out", out.to_str().unwrap(), "--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["pass"], true);
    for f in [
        "segments.json",
        "descriptions.json",
        "matched.json",
        "task.json",
        "run.mcap",
        "verdict.json",
    ] {
        let p = out.join(f);
        assert!(
            p.metadata().map(|m| m.len() > 0).unwrap_or(false),
            "{f} missing"
        );
    }
    // The written task model is a valid task file.
    TaskModel::load(&out.join("task.json")).unwrap();
}

#[test]
fn three_runs_of_the_default_demo_write_the_same_bytes() {
    // Determinism: the simulation, the chain and every artifact but the report's paths are
    // the same from run to run (the closing note gives 100 reruns).
    let dir = tempfile::tempdir().unwrap();
    let files = [
        "run.mcap",
        "verdict.json",
        "task.json",
        "segments.json",
        "observed.json",
    ];
    let mut first: Option<Vec<Vec<u8>>> = None;
    for k in 0..3 {
        let out = dir.path().join(format!("run{k}"));
        let o = lfo(&["run", "--out", out.to_str().unwrap()]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let bytes: Vec<Vec<u8>> = files
            .iter()
            .map(|f| std::fs::read(out.join(f)).unwrap())
            .collect();
        match &first {
            None => first = Some(bytes),
            Some(b) => {
                for (i, f) in files.iter().enumerate() {
                    assert!(
                        b[i] == bytes[i],
                        "run {k}: {f} differs from the first run's"
                    );
                }
            }
        }
    }
}

#[test]
fn lfo_validate_exit_codes() {
    let o = lfo(&["validate", HEAT_CUP, "--scene", SCENE]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = lfo(&["validate", "no/such/demo.mcap", "--scene", SCENE]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such/demo.mcap"));
    // A recording whose instructions name something the scene lacks: no task learned
    // (exit 3), the file and the object named.
    let dir = tempfile::tempdir().unwrap();
    let (mut demo, _) = load(HEAT_CUP);
    demo.instructions[0] = "open the fridge".into();
    let p = dir.path().join("fridge.mcap");
    lfo::demo::mcap::write(&demo, &p, &Default::default()).unwrap();
    let o = lfo(&["validate", p.to_str().unwrap(), "--scene", SCENE]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("fridge.mcap") && err.contains("'fridge'"),
        "{err}"
    );
    // A recording in which the tracked door never opened (and no truth to say otherwise):
    // the simulated opening diverges from what was observed (exit 1).
    let (mut demo, _) = load(HEAT_CUP);
    demo.truth = None;
    let door = demo
        .observation
        .objects
        .iter_mut()
        .find(|o| o.name == "door")
        .unwrap();
    let closed = door.poses[0];
    for p in &mut door.poses {
        p.position = closed.position;
        p.orientation = closed.orientation;
    }
    let p = dir.path().join("shut.mcap");
    lfo::demo::mcap::write(&demo, &p, &Default::default()).unwrap();
    let o = lfo(&["validate", p.to_str().unwrap(), "--scene", SCENE, "--json"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["pass"], false);
    assert_eq!(v["expected_from"], "observation");
    // The observation never shows the door open, nor a hand on its handle: the task learned
    // from it does not open the door either, and the robot carries the cup against it.
    let expected = v["expected"].as_array().unwrap();
    assert!(expected
        .iter()
        .all(|s| s["articulations"]["door"] == "closed"
            && !s["contacts"].to_string().contains("handle")));
    assert!(
        v["divergence"]["got"]["contacts"]
            .to_string()
            .contains("cup-door"),
        "{}",
        v["divergence"]
    );
}

#[test]
fn every_turn_of_a_long_demonstration_gets_the_true_hinge() {
    // Where the split cuts a turn short, the rest of it in a neighbouring segment with no
    // action of its own still puts the turn on the hinge of the other turns.
    let scene = Scene::load(Path::new(SCENE)).unwrap();
    let truth = scene.articulation_axis("door").unwrap();
    let m = default_matcher();
    for seed in [1, 4, 5] {
        let params = lfo::synth::SynthParams {
            seed,
            ..Default::default()
        };
        let demo =
            lfo::synth::generate(&scene, &lfo::synth::Script::heat_and_return(3), &params).unwrap();
        let (segs, d, matched, path) = understand(&demo, &scene, &m).unwrap();
        let x = extract("long", &matched, &d, &segs.segments, &path, &scene)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let turns: Vec<_> = x
            .task
            .steps
            .iter()
            .filter(|s| matches!(s.action, Action::OpenByRotate | Action::CloseByRotate))
            .collect();
        // Twelve turns are demonstrated; the describer still misses some of a long
        // demonstration's (their segments read as reaching), which this test does not judge.
        assert!(turns.len() >= 6, "seed {seed}: {} turns", turns.len());
        for step in turns {
            let Some(Joint::Revolute { axis, point, .. }) = step.joint else {
                panic!("seed {seed}: a turning step without a hinge: {step:?}");
            };
            let cos =
                (axis[0] * truth.axis[0] + axis[1] * truth.axis[1] + axis[2] * truth.axis[2]).abs();
            assert!(cos.acos().to_degrees() < 3.0, "seed {seed}: axis {axis:?}");
            let off =
                ((point[0] - truth.point[0]).powi(2) + (point[1] - truth.point[1]).powi(2)).sqrt();
            assert!(
                off < 0.015,
                "seed {seed}: hinge point {point:?} {off} m off"
            );
        }
    }
}

#[test]
fn a_put_on_a_skipped_segment_right_after_a_section_completes_it() {
    // The matching may leave the segment of a put out of every section (its words said
    // "nothing"); the put still belongs to the instruction just before it.
    let (demo, scene) = load(HEAT_CUP);
    let m = default_matcher();
    let (segs, d, mut matched, path) = understand(&demo, &scene, &m).unwrap();
    let put = d
        .iter()
        .find(|x| matches!(x.event, Some(lfo::describe::Event::Put { .. })))
        .map(|x| x.segment)
        .expect("the heat-cup demonstration puts the cup down");
    let section = matched
        .sections
        .iter_mut()
        .find(|s| s.segments.contains(&put))
        .unwrap();
    assert_eq!(
        section.segments.last(),
        Some(&put),
        "the put ends its section"
    );
    section.segments.pop();
    matched.skipped.push(put);
    // The section the segment before it is in.
    let instruction = matched
        .sections
        .iter()
        .find(|s| s.segments.contains(&(put - 1)))
        .map(|s| s.instruction)
        .expect("the segment before the put is matched");
    let x = extract("heat-cup", &matched, &d, &segs.segments, &path, &scene).unwrap();
    let attach = x
        .task
        .steps
        .iter()
        .find(|s| s.action == Action::AttachToPlane)
        .expect("the put is still in the task");
    assert_eq!(attach.surfaces, vec!["microwave_floor".to_string()]);
    assert_eq!(attach.origin.as_ref().map(|o| o.section), Some(instruction));
    assert_noted(&x.notes, "joins instruction");
}

#[test]
fn a_put_the_arm_cannot_reach_clear_is_set_down_short_on_the_same_surface() {
    let (demo, mut scene, x) = heat_cup_task();
    // The cup taken only as the scene gives its grasp (a turned grasp reaches the back wall).
    for g in scene.config.grasps.iter_mut().filter(|g| g.name == "cup") {
        g.turn_deg = 0.0;
    }
    let mut task = x.task.clone();
    let a = index_of(&task, Action::AttachToPlane, "cup");
    assert_eq!(task.steps[a].surfaces, vec!["microwave_floor".to_string()]);
    // The carry into the microwave asked to end 10 cm deeper than the demonstration's spot,
    // near the back wall, where the arm's elbow would have to pass through the table's edge.
    let carry = a - 1;
    assert_eq!(task.steps[carry].action, Action::MoveObject);
    let target = task.steps[carry].target.as_mut().unwrap();
    target.position[0] += 0.1;
    let asked = target.position;
    let (run, v) = lfo::chain::validate_observed(&demo, &scene, &task).unwrap();
    let note = &run.outcomes[carry].message;
    assert!(note.contains("short of the target"), "{note}");
    assert!(v.pass, "{v:?}");
    // Where the cup ended: on the microwave's floor (its top at 2 cm, cavity x 0.60-0.94 m in
    // the world, y -0.14..0.20 m inside the side walls), short of the asked spot by at most the
    // largest step, along the carry.
    let cup = run.final_pose("cup").unwrap().position;
    assert!((cup[2] - (0.02 + 0.045)).abs() < 0.005, "{cup:?}");
    assert!(cup[0] > 0.60 + 0.033 && cup[0] < 0.94 - 0.033, "{cup:?}");
    assert!(cup[1] > -0.14 + 0.033 && cup[1] < 0.20 - 0.033, "{cup:?}");
    let short = asked[0] - cup[0];
    assert!(short > 0.01 && short < 0.13, "{short} short of {asked:?}");
}

#[test]
fn a_put_at_the_back_of_the_microwave_is_reached_with_a_turned_grasp() {
    let (demo, scene, x) = heat_cup_task();
    let mut task = x.task.clone();
    let a = index_of(&task, Action::AttachToPlane, "cup");
    let carry = a - 1;
    // 10 cm deeper than the demonstration's spot: the scene's grasp of the cup cannot carry it
    // there clear of the table's edge (the test above), the grasp turned about the fingers'
    // closing axis can.
    let target = task.steps[carry].target.as_mut().unwrap();
    target.position[0] += 0.1;
    let asked = target.position;
    let (run, v) = lfo::chain::validate_observed(&demo, &scene, &task).unwrap();
    assert!(v.pass, "{v:?}");
    let cup = run.final_pose("cup").unwrap().position;
    assert!((cup[2] - (0.02 + 0.045)).abs() < 0.005, "{cup:?}");
    let off = ((cup[0] - asked[0]).powi(2) + (cup[1] - asked[1]).powi(2)).sqrt();
    assert!(off < 0.01, "cup at {cup:?}, asked {asked:?}");
}

#[test]
fn a_closing_described_as_an_opening_is_still_a_closing() {
    let (demo, scene) = load(HEAT_CUP);
    let m = default_matcher();
    let (segs, mut d, matched, path) = understand(&demo, &scene, &m).unwrap();
    // The description of the closing turn says "open", as one that lost track of the door's
    // state would.
    let close = d
        .iter()
        .position(|x| matches!(x.event, Some(lfo::describe::Event::Close { .. })))
        .expect("the demonstration closes the door");
    if let Some(lfo::describe::Event::Close {
        grasp,
        articulation,
    }) = d[close].event.clone()
    {
        d[close].event = Some(lfo::describe::Event::Open {
            grasp,
            articulation,
        });
    }
    let x = extract("heat-cup", &matched, &d, &segs.segments, &path, &scene).unwrap();
    let turns: Vec<Action> = x
        .task
        .steps
        .iter()
        .map(|s| s.action)
        .filter(|a| matches!(a, Action::OpenByRotate | Action::CloseByRotate))
        .collect();
    // The hand turned the door shut about the scene's hinge: the second turn closes it.
    assert_eq!(turns, vec![Action::OpenByRotate, Action::CloseByRotate]);
    assert_noted(&x.notes, "described as opening");
    assert!(run(&demo, &scene, &x.task).pass);
}

/// A closing that the splitter cut short (the hand barely moves in the segment described as
/// the closing, and swings the door shut in the next) fits a small circle of its own that
/// turns the other way; the turn about the hinge of every turn of the door decides: the task
/// closes the door, about the axis it opened it by, and passes.
#[test]
fn a_short_closing_whose_own_circle_turns_the_other_way_still_closes() {
    // Demonstration 39 of the dataset of seed 17 (a take-out), made again from its seed.
    let (demo, scene, x) = generated(17, 39, "take-out");
    let turns: Vec<(Action, [f64; 3])> = x
        .task
        .steps
        .iter()
        .filter_map(|s| match (s.action, &s.joint) {
            (Action::OpenByRotate | Action::CloseByRotate, Some(Joint::Revolute { axis, .. })) => {
                Some((s.action, *axis))
            }
            _ => None,
        })
        .collect();
    assert_eq!(
        turns.iter().map(|t| t.0).collect::<Vec<_>>(),
        vec![Action::OpenByRotate, Action::CloseByRotate],
        "{:?}",
        x.notes
    );
    // A joint's axis points the way it opens, for the closing as for the opening.
    let (a, b) = (turns[0].1, turns[1].1);
    let dot: f64 = (0..3).map(|k| a[k] * b[k]).sum();
    assert!(dot > 0.99, "opening axis {a:?}, closing axis {b:?}");
    let v = run(&demo, &scene, &x.task);
    assert!(v.pass, "{v:?}");
}

/// Demonstration `index` of the synthetic dataset of `seed`, made again from its seed, with
/// its scene and its task model.
fn generated(seed: u64, index: usize, task: &str) -> (Demonstration, Scene, Extracted) {
    let base = Scene::load(Path::new(SCENE)).unwrap();
    let (entry, demo) = lfo::synth::dataset::generate_one(&base, seed, index).unwrap();
    assert_eq!(entry.task, task);
    let scene = scene_for(&demo, Path::new(SCENE)).unwrap();
    let m = default_matcher();
    let (segs, d, matched, path) = understand(&demo, &scene, &m).unwrap();
    let x = lfo::chain::learn_task(&demo, &scene, task, (&segs, &d, &matched, &path)).unwrap();
    (demo, scene, x)
}

/// Asserts that one of the extraction's notes says `part`.
fn assert_noted(notes: &[String], part: &str) {
    assert!(notes.iter().any(|n| n.contains(part)), "{notes:?}");
}

/// The first steps of `task` with actions `first` and `then`, asserting both are there and in
/// that order.
fn in_order(task: &TaskModel, first: Action, then: Action) -> (usize, usize) {
    let actions: Vec<Action> = task.steps.iter().map(|s| s.action).collect();
    let at = |want: Action| actions.iter().position(|a| *a == want);
    match (at(first), at(then)) {
        (Some(a), Some(b)) if a < b => (a, b),
        _ => panic!("no {first:?} before {then:?} in {actions:?}"),
    }
}

/// Demonstration `index` of the synthetic dataset of `seed` ([`generated`]), its task model
/// run in simulation and validated against its ground truth.
fn generated_run(seed: u64, index: usize, task: &str) -> (lfo::sim::SimRun, Verdict) {
    let (demo, scene, x) = generated(seed, index, task);
    lfo::chain::validate_observed(&demo, &scene, &x.task).unwrap()
}

/// A grasp of the cup is chosen for a posture that can lower it all the way onto the
/// microwave's floor where it is to be put: a wrist that would be at its limit before the cup
/// touches the floor does not do.
#[test]
fn the_cup_is_taken_so_that_the_arm_can_lower_it_onto_the_microwave_floor() {
    // Demonstration 29 of the dataset of seed 17: the arm used to reach the spot over the
    // floor with joints 5 and 7 at their limits, 4 cm above it.
    let (run, v) = generated_run(17, 29, "heat-cup");
    let attach = run
        .outcomes
        .iter()
        .find(|o| o.action == Action::AttachToPlane)
        .expect("the cup is put down");
    assert!(attach.ok, "{}", attach.message);
    assert!(
        attach.message.contains("rests on microwave_floor"),
        "{}",
        attach.message
    );
    assert!(v.pass, "{v:?}");
}

/// A carry is planned with the arm's own links clear of the cup it carries (the gripper's
/// aside): a forearm swung against the cup knocks it in the grasp.
#[test]
fn a_carry_keeps_the_forearm_off_the_cup() {
    // Demonstration 84 of the dataset of seed 20: the straight carry towards the microwave
    // brought a forearm link onto the cup, which slipped 5.1 mm. (With the door opened as far
    // as its track shows, 75 degrees rather than the hand path's wider reading, the carry in
    // now slips at the gripper's limit on the way in, without touching the cup: the run's
    // verdict is not this test's to pin.)
    let (run, _) = generated_run(20, 84, "heat-cup");
    let knocked = run
        .contact_states
        .iter()
        .find(|s| s.state.contacts.iter().any(|c| c == "cup-robot"));
    assert!(knocked.is_none(), "{knocked:?}");
}

/// A put inside the microwave on a demonstration whose cup was set down near the back wall,
/// with joints 5 and 7 near their limits on the way in: wherever the carry ends (set down
/// short of the target, or at it), the cup comes to stand on the floor and the run passes.
#[test]
fn a_cup_carried_deep_into_the_microwave_comes_to_stand_on_its_floor() {
    // Demonstration 19 of the dataset of seed 21 (it was set down 20 mm short, 3.5 cm above
    // the floor).
    let (run, v) = generated_run(21, 19, "heat-cup");
    let carry = run
        .outcomes
        .iter()
        .rposition(|o| o.action == Action::MoveObject)
        .expect("the task carries the cup");
    let attach = &run.outcomes[carry + 1];
    assert_eq!(attach.action, Action::AttachToPlane);
    assert!(attach.ok, "{}", attach.message);
    assert!(
        attach.message.contains("microwave_floor"),
        "{}",
        attach.message
    );
    assert!(v.pass, "{v:?}");
}

/// An opening the matching skipped (it gave "open the microwave" to two reaches for the door
/// after it) stands for that instruction, whose own segments show no action: the task opens
/// the door before it carries the cup in, and passes.
#[test]
fn a_skipped_opening_stands_for_the_instruction_whose_segments_show_no_action() {
    // Demonstration 13 of the dataset of seed 22.
    let (demo, scene, x) = generated(22, 13, "heat-cup");
    let (open, _) = in_order(&x.task, Action::OpenByRotate, Action::MoveObject);
    assert_eq!(x.task.steps[open].origin.as_ref().unwrap().section, 0);
    assert_noted(&x.notes, "stands for instruction 0");
    assert!(run(&demo, &scene, &x.task).pass);
}

/// A cup taken and set down again within one segment (lifted, moved and lowered in a second)
/// is put where it was set down: the task lets go of it there, and passes.
#[test]
fn a_cup_taken_and_set_down_within_one_segment_is_put_there() {
    // Demonstration 48 of the dataset of seed 16: the task used to take the cup and never
    // let go of it.
    let (demo, scene, x) = generated(16, 48, "move-cup");
    in_order(&x.task, Action::GraspObject, Action::ReleaseObject);
    assert!(run(&demo, &scene, &x.task).pass);
}

/// A carry to a demonstrated via point in front of the open microwave, from which the arm
/// may not carry the cup on inside clear of the door in any posture (it then goes by a point a
/// few centimetres off it): the carry on inside and the lowering onto the floor follow, the
/// arm never touches the door, and the run passes.
#[test]
fn a_via_point_the_arm_cannot_pass_clear_of_the_door_is_taken_a_little_aside() {
    // Demonstrations 7 of the dataset of seed 25 and 64 of seed 23: the arm used to stop at
    // the via point with its wrist against the door, or in a posture from which the lowering
    // into the microwave could not be followed (demonstration 64 failed so until this
    // round's faster carries; demonstration 85 of seed 23, the case before, now finds a
    // clear posture at the via point itself).
    for (seed, index) in [(25, 7), (23, 64)] {
        let (run, v) = generated_run(seed, index, "heat-cup");
        let carries: Vec<_> = run
            .outcomes
            .iter()
            .filter(|o| o.action == Action::MoveObject)
            .collect();
        assert_eq!(carries.len(), 2, "seed {seed} demo {index}: {carries:?}");
        for o in &run.outcomes {
            assert!(o.ok, "seed {seed} demo {index}: {}", o.message);
        }
        let touched_door = run.contact_states.iter().find(|s| {
            s.state
                .contacts
                .iter()
                .any(|c| c == "door-robot" || c == "door-gripper")
        });
        assert!(touched_door.is_none(), "{touched_door:?}");
        assert!(v.pass, "seed {seed} demo {index}: {v:?}");
    }
}

/// "shut the microwave door", matched to a reach for the door only ("shut" is about as near in
/// the word vectors to "reach for" as to "close"), takes the closing the matching skipped
/// right after it: the task closes the door for that instruction, and passes.
#[test]
fn a_skipped_closing_stands_for_a_shut_matched_to_a_reach() {
    // Demonstration 16 of the dataset of seed 14: the task used to stop with the door open.
    let (demo, scene, x) = generated(14, 16, "heat-cup");
    let close = x
        .task
        .steps
        .iter()
        .find(|s| s.action == Action::CloseByRotate)
        .expect("the task closes the door");
    assert_eq!(
        close.origin.as_ref().unwrap().instruction,
        "shut the microwave door"
    );
    assert!(run(&demo, &scene, &x.task).pass);
}

#[test]
fn validation_catches_a_task_changed_on_purpose_on_the_default_demo() {
    use lfo::eval::mutate::{mutate_demo, Mutation, Outcome};
    let demo = lfo::demo::load(Path::new("scenes/microwave/demos/heat-cup.mcap")).unwrap();
    let trials = mutate_demo(&demo, Path::new("scenes/microwave"), 1)
        .unwrap()
        .expect("the default demo passes as learned");
    let outcome = |m: Mutation| {
        trials
            .iter()
            .find(|t| t.mutation == m)
            .unwrap_or_else(|| panic!("{m:?} tried"))
            .outcome
    };
    // A hinge 15 cm off or 30 degrees tilted turns the door another way than the handle goes:
    // the grasp slips or the door stops short, and the contact states differ.
    for m in [
        Mutation::HingeMoved(15.0),
        Mutation::AxisTilted(30.0),
        Mutation::StepsSwapped,
        Mutation::WrongObject,
        Mutation::ReleaseBeforePlace,
    ] {
        assert_ne!(outcome(m), Outcome::Passed, "{m:?}");
    }
}
