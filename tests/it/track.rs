//! `lfo track`: hands from RGB video, checked against MediaPipe's own tracker on real videos
//! (the RBO microwave and drawer videos), on an H.264/MP4 copy written by the `ffmpeg`
//! program, and on bad input.
//!
//! The models come from `tools/hands/make-models.sh`, and so does MediaPipe's Python; without
//! them the tests that need them are skipped with a note, unless `LFO_REQUIRE_HANDS=1` (set by
//! `.ci/run`).

use super::video_common::{assert_bad, assert_ok, lfo, root};
use lfo::eval::track::{agreement, Reference};
use lfo::track::{models_present, JsonFrame};
use std::path::{Path, PathBuf};
use std::process::Command;

fn rbo(name: &str) -> PathBuf {
    root().join("../shared/external/rbo").join(name)
}

/// Whether the models (and, with `reference`, MediaPipe's Python) and the RBO videos are
/// here; panics where CI requires them.
fn ready(reference: bool) -> bool {
    let models = root().join("models/hands");
    let have = models_present(&models)
        && (!reference || models.join("mediapipe-python").is_file())
        && rbo("microwave01.avi").is_file();
    if !have {
        assert!(
            std::env::var("LFO_REQUIRE_HANDS").as_deref() != Ok("1"),
            "LFO_REQUIRE_HANDS=1 but models/hands or the RBO videos are missing (bash tools/hands/make-models.sh)"
        );
        eprintln!("note: skipped: no hand models (bash tools/hands/make-models.sh)");
    }
    have
}

fn track_json(video: &Path, dir: &Path) -> Vec<JsonFrame> {
    let out = dir.join(format!(
        "{}.json",
        video.file_name().unwrap().to_string_lossy()
    ));
    let run = lfo(&[
        "track",
        video.to_str().unwrap(),
        "--json",
        out.to_str().unwrap(),
    ]);
    assert_ok(&run);
    serde_json::from_str(&std::fs::read_to_string(out).unwrap()).unwrap()
}

#[test]
fn the_rbo_videos_track_as_mediapipe_tracks_them() {
    if !ready(true) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let reference = Reference::in_checkout(root());
    for name in ["microwave01.avi", "cabinet01.avi"] {
        let video = rbo(name);
        let ours = track_json(&video, dir.path());
        let theirs = reference
            .run(&video, 2, &dir.path().join("mp.json"))
            .unwrap();
        let a = agreement(&ours, &theirs.frames).unwrap();
        eprintln!("{name}: {a:?}");
        // The goals: a hand in at least 95 % of MediaPipe's frames, a median landmark
        // within 3 px at 640x480.
        assert!(a.reference_frames > 200, "{name}: {a:?}");
        assert!(a.detection_rate >= 0.95, "{name}: {a:?}");
        assert!(a.median_px <= 3.0, "{name}: {a:?}");
        assert!(a.handedness_rate >= 0.9, "{name}: {a:?}");
    }
}

fn ffmpeg() -> bool {
    let have = Command::new("ffmpeg").arg("-version").output().is_ok();
    if !have {
        assert!(
            std::env::var("LFO_REQUIRE_HANDS").as_deref() != Ok("1"),
            "LFO_REQUIRE_HANDS=1 but the ffmpeg program is missing (apt install ffmpeg)"
        );
        eprintln!("note: skipped: no ffmpeg program");
    }
    have
}

#[test]
fn an_h264_mp4_copy_tracks_as_its_avi() {
    if !ready(false) || !ffmpeg() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mp4 = dir.path().join("microwave01.mp4");
    let made = Command::new("ffmpeg")
        .args(["-loglevel", "error", "-i"])
        .arg(rbo("microwave01.avi"))
        .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18"])
        .arg(&mp4)
        .status()
        .unwrap();
    assert!(made.success());
    let avi = track_json(&rbo("microwave01.avi"), dir.path());
    let h264 = track_json(&mp4, dir.path());
    let a = agreement(&h264, &avi).unwrap();
    assert_eq!(h264.len(), 267);
    assert!(
        (h264[30].t - 1.0).abs() < 1e-6,
        "frame 30 at {} s",
        h264[30].t
    );
    assert!(a.detection_rate >= 0.95 && a.median_px <= 3.0, "{a:?}");
}

#[test]
fn a_tracked_video_is_a_demonstration_with_its_landmarks_camera_and_hand_path() {
    if !ready(false) {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mw.mcap");
    let run = lfo(&[
        "track",
        rbo("microwave01.avi").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--intrinsics",
        "525,525,319.5,239.5",
        "--instructions",
        "open the microwave",
    ]);
    assert_ok(&run);
    let demo = lfo::demo::load(&out).unwrap();
    let k = demo.intrinsics.unwrap();
    assert_eq!((k.width, k.height, k.fx, k.cy), (640, 480, 525.0, 239.5));
    assert_eq!(demo.instructions, vec!["open the microwave".to_string()]);
    // One hand, the person's right (MediaPipe's "Left" in an unmirrored image), in nearly
    // every frame, an arm's length from the camera; its landmarks beside each 3-D sample.
    assert!(
        demo.right.len() >= 250 && demo.left.len() < 10,
        "{} {}",
        demo.right.len(),
        demo.left.len()
    );
    let right: Vec<_> = demo
        .landmarks
        .iter()
        .filter(|l| l.hand == lfo::demo::Hand::Right)
        .collect();
    assert_eq!(right.len(), demo.right.len());
    for (l, s) in right.iter().zip(&demo.right) {
        assert_eq!(l.t_ns, s.t_ns);
        assert!(
            s.position[2] > 0.2 && s.position[2] < 1.5,
            "{:?}",
            s.position
        );
    }
}

#[test]
fn bad_videos_and_missing_models_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("t.json");
    let json = json.to_str().unwrap();
    let missing = dir.path().join("nothing.avi");
    assert_bad(
        &lfo(&["track", missing.to_str().unwrap(), "--json", json]),
        &["nothing.avi", "no such file"],
    );
    let text = dir.path().join("notes.mp4");
    std::fs::write(&text, "this is not a video\n").unwrap();
    assert_bad(
        &lfo(&["track", text.to_str().unwrap(), "--json", json]),
        &["notes.mp4", "video"],
    );
    if rbo("microwave01.avi").is_file() {
        // The first 2 KB of a real AVI: a header and no frame.
        let cut = dir.path().join("cut.avi");
        let bytes = std::fs::read(rbo("microwave01.avi")).unwrap();
        std::fs::write(&cut, &bytes[..2048]).unwrap();
        let out = lfo(&[
            "track",
            cut.to_str().unwrap(),
            "--json",
            json,
            "--models",
            "/nonexistent",
        ]);
        assert_bad(&out, &["cut.avi"]);
        let out = lfo(&[
            "track",
            rbo("microwave01.avi").to_str().unwrap(),
            "--json",
            json,
            "--models",
            dir.path().to_str().unwrap(),
        ]);
        assert_bad(&out, &["palm_detection_full.onnx", "make-models.sh"]);
    }
    assert!(!Path::new(json).exists(), "nothing is written on an error");
    let video = rbo("microwave01.avi");
    let video = video.to_str().unwrap();
    assert_bad(&lfo(&["track", video]), &["--out", "--json"]);
    assert_bad(
        &lfo(&["track", video, "--json", json, "--intrinsics", "500,500"]),
        &["FX,FY,CX,CY"],
    );
    assert_bad(
        &lfo(&[
            "track",
            video,
            "--json",
            json,
            "--intrinsics=-5,500,320,240",
        ]),
        &["intrinsics"],
    );
    assert_bad(
        &lfo(&["track", video, "--json", json, "--fov-deg", "0"]),
        &["--fov-deg"],
    );
    assert_bad(
        &lfo(&[
            "track",
            video,
            "--json",
            json,
            "--scene",
            "scenes/microwave",
        ]),
        &["--scene", "--calibration"],
    );
}

#[test]
fn a_calibrated_video_follows_the_scenes_door_or_says_why_not() {
    if !ready(false) {
        return;
    }
    // The RBO microwave video, calibrated by its marked points: the door is followed, and its
    // fitted joint is reported; where the joint does not explain the corners followed on the
    // door, the door is left out with why, and the chain says the recording tracks nothing.
    let dir = tempfile::tempdir().unwrap();
    let cal = calibrate_rbo("microwave01", "scenes/rbo-microwave", dir.path());
    let (demo, frames) = (dir.path().join("m.mcap"), dir.path().join("frames"));
    let track = lfo(&[
        "track",
        rbo("microwave01.avi").to_str().unwrap(),
        "--instructions",
        "open the microwave",
        "--calibration",
        cal.to_str().unwrap(),
        "--scene",
        "scenes/rbo-microwave",
        "--out",
        demo.to_str().unwrap(),
        "--overlay",
        frames.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&track.stderr);
    assert!(track.status.success(), "{err}");
    assert!(
        err.contains("the door is revolute") || err.contains("the door is prismatic"),
        "{err}"
    );
    // Every frame drawn over, as a JPEG.
    let jpegs: Vec<_> = std::fs::read_dir(&frames).unwrap().collect();
    assert_eq!(jpegs.len(), 267);
    let first = std::fs::read(frames.join("frame_00000.jpg")).unwrap();
    assert_eq!(&first[..2], &[0xFF, 0xD8]);
    let run = lfo(&[
        "run",
        demo.to_str().unwrap(),
        "--out",
        dir.path().join("run").to_str().unwrap(),
    ]);
    let chain = String::from_utf8_lossy(&run.stderr);
    if err.contains("the door is not tracked") {
        assert!(err.contains("px"), "{err}");
        assert_eq!(run.status.code(), Some(3), "{chain}");
        assert!(chain.contains("tracks no objects"), "{chain}");
    } else {
        assert!(!chain.contains("tracks no objects"), "{chain}");
    }
}

/// The camera's calibration of an RBO video made in `dir` from its committed marks
/// (`data/rbo/NAME.points.toml`) in `scene`.
fn calibrate_rbo(name: &str, scene: &str, dir: &Path) -> PathBuf {
    let cal = dir.join(format!("{name}.cal.toml"));
    assert_ok(&lfo(&[
        "calibrate",
        "--points",
        &format!("data/rbo/{name}.points.toml"),
        "--scene",
        scene,
        "--out",
        cal.to_str().unwrap(),
    ]));
    cal
}

/// `lfo run` on the RBO video `NAME.avi` in `scene`, calibrated by `cal`, told
/// `instructions`, into `out`.
fn run_rbo(
    name: &str,
    scene: &str,
    cal: &Path,
    instructions: &str,
    out: &Path,
) -> std::process::Output {
    lfo(&[
        "run",
        rbo(&format!("{name}.avi")).to_str().unwrap(),
        "--scene",
        scene,
        "--instructions",
        instructions,
        "--calibration",
        cal.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

/// A JSON array of numbers.
fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn lfo_run_on_the_rbo_microwave_video_learns_the_doors_hinge_and_the_panda_turns_it() {
    if !ready(false) {
        return;
    }
    // The person swings the oven's door open (by eye, a third of a right angle) and shuts it,
    // holding the stick on its free edge. The door's edges are followed under every joint
    // that does not move it into the oven; the hinge found must be the model's (its left
    // edge, vertical), and the Panda must open and shut it with the contact states the video
    // shows. Told only to open it, the run fails where the door is shut again.
    let dir = tempfile::tempdir().unwrap();
    let scene = "scenes/rbo-microwave";
    let cal = calibrate_rbo("microwave01", scene, dir.path());
    let run_with =
        |instructions: &str, out: &Path| run_rbo("microwave01", scene, &cal, instructions, out);
    let out = dir.path().join("run");
    let run = run_with("open the microwave; close the microwave", &out);
    let err = String::from_utf8_lossy(&run.stderr);
    let said = String::from_utf8_lossy(&run.stdout);
    assert!(err.contains("the door is revolute"), "{err}");
    assert_eq!(run.status.code(), Some(0), "{said}\n{err}");
    assert!(said.contains("PASS"), "{said}");
    let task: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("task.json")).unwrap()).unwrap();
    let steps = task["steps"].as_array().unwrap();
    let actions: Vec<&str> = steps
        .iter()
        .map(|s| s["action"].as_str().unwrap())
        .collect();
    let turns: Vec<&&str> = actions.iter().filter(|a| a.ends_with("_rotate")).collect();
    assert_eq!(
        turns,
        [&"open_by_rotate", &"close_by_rotate"],
        "{actions:?}"
    );
    let open = steps
        .iter()
        .find(|s| s["action"] == "open_by_rotate")
        .unwrap();
    let j = &open["joint"]["revolute"];
    let (axis, point) = (numbers(&j["axis"]), numbers(&j["point"]));
    // The model's hinge: microwave.urdf's axis 0 0 -1 through (-0.02, 0.25) of the oven,
    // which stands unturned at (0.60, 0.10) on the table.
    assert!(-axis[2] > 5f64.to_radians().cos(), "axis {axis:?}");
    let off = ((point[0] - 0.58).powi(2) + (point[1] - 0.35).powi(2)).sqrt();
    assert!(
        off < 0.03,
        "hinge through {point:?}, {off} m off the model's"
    );
    let angle = j["angle"].as_f64().unwrap();
    assert!(
        (25f64.to_radians()..=55f64.to_radians()).contains(&angle),
        "opened {} deg",
        angle.to_degrees()
    );
    let only_open = run_with("open the microwave", &dir.path().join("open"));
    let said = String::from_utf8_lossy(&only_open.stdout);
    assert_eq!(only_open.status.code(), Some(1), "{said}");
    assert!(said.contains("FAIL"), "{said}");
}

#[test]
fn a_video_with_no_hand_exits_3_saying_so() {
    if !ready(false) || !ffmpeg() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let grey = dir.path().join("grey.mp4");
    let made = Command::new("ffmpeg")
        .args([
            "-loglevel",
            "error",
            "-f",
            "lavfi",
            "-i",
            "color=c=gray:s=320x240:d=1:r=15",
        ])
        .args(["-c:v", "libx264", "-pix_fmt", "yuv420p"])
        .arg(&grey)
        .status()
        .unwrap();
    assert!(made.success());
    let out = dir.path().join("grey.mcap");
    let run = lfo(&[
        "track",
        grey.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{err}");
    assert!(
        err.contains("grey.mp4") && err.contains("0 of 15 frames"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn lfo_run_on_a_video_tracks_it_and_says_why_no_task_is_learned() {
    if !ready(false) {
        return;
    }
    // A video holds hands but no object tracks: the chain splits and describes what it can,
    // then exits 3 with why, writing no artifact folder.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let run = lfo(&[
        "run",
        rbo("microwave01.avi").to_str().unwrap(),
        "--instructions",
        "open the microwave",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{err}");
    assert!(
        err.contains("microwave01.avi") && err.contains("no task learned"),
        "{err}"
    );
    assert!(
        err.contains("tracks no objects") && err.contains("segments"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn lfo_run_on_the_rbo_cabinet_video_learns_the_drawers_slide_and_the_panda_does_it() {
    if !ready(false) {
        return;
    }
    // The person pulls the top drawer out and pushes it back twice, holding its handle
    // throughout. Its front is followed by its edges; the slide it shows must be the one of
    // the cabinet's model (its front's normal, chosen among seven joints), and the Panda must
    // do the four steps with the contact states the video shows.
    let dir = tempfile::tempdir().unwrap();
    let scene = "scenes/rbo-cabinet";
    let cal = calibrate_rbo("cabinet01", scene, dir.path());
    let out = dir.path().join("run");
    let run = run_rbo(
        "cabinet01",
        scene,
        &cal,
        "open the drawer; close the drawer; open the drawer again; close the drawer",
        &out,
    );
    let err = String::from_utf8_lossy(&run.stderr);
    let said = String::from_utf8_lossy(&run.stdout);
    assert!(err.contains("the drawer is prismatic"), "{err}");
    assert_eq!(run.status.code(), Some(0), "{said}\n{err}");
    assert!(said.contains("PASS"), "{said}");
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(out.join(name)).unwrap()).unwrap()
    };
    let task = read("task.json");
    let steps = task["steps"].as_array().unwrap();
    let actions: Vec<&str> = steps
        .iter()
        .map(|s| s["action"].as_str().unwrap())
        .collect();
    let turns: Vec<&&str> = actions
        .iter()
        .filter(|a| a.ends_with("_by_slide"))
        .collect();
    assert_eq!(
        turns,
        [
            &"open_by_slide",
            &"close_by_slide",
            &"open_by_slide",
            &"close_by_slide"
        ],
        "{actions:?}"
    );
    // One grasp and one release: the hand holds on between the turns, as in the video.
    assert_eq!(
        actions.iter().filter(|a| **a == "grasp_object").count(),
        1,
        "{actions:?}"
    );
    for s in steps.iter().filter(|s| s["action"] == "open_by_slide") {
        let j = &s["joint"]["prismatic"];
        let d = numbers(&j["direction"]);
        // The model's slide: -x in the world (cabinet.urdf's axis, the cabinet unturned).
        assert!(-d[0] > 5f64.to_radians().cos(), "direction {d:?}");
        let travel = j["travel"].as_f64().unwrap();
        assert!((0.1..=0.36).contains(&travel), "travel {travel}");
    }
    let verdict = read("verdict.json");
    assert_eq!(verdict["expected_from"], "observation");
    assert!(verdict["pass"].as_bool().unwrap());
    // The report shows the video's frames drawn over.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.matches("data:image/jpeg;base64,").count() >= 10);
}

fn eval_depth(args: &[&str]) -> lfo::eval::depth::DepthReport {
    let mut all = vec!["eval", "depth", "--json"];
    all.extend_from_slice(args);
    let run = lfo(&all);
    assert_ok(&run);
    serde_json::from_slice(&run.stdout).unwrap()
}

#[test]
fn a_drawn_hand_is_placed_near_where_it_was_and_as_far_as_its_size_says() {
    if !ready(false) {
        return;
    }
    let views = ["--views", "24", "--seed", "7"];
    let ordinary = eval_depth(&[&views[..], &["--hand-scale", "1.0"]].concat());
    let f = &ordinary.overall;
    eprintln!("ordinary hand: {f:?}");
    assert_eq!(ordinary.views.len(), 24);
    assert!(f.found >= 20, "{f:?}");
    // The metric hand shape is the landmark model's estimate of an average hand, so the depth
    // is off by how far this hand differs from it; across the line of sight the ray is right.
    assert!(f.median_depth_error.unwrap() < 0.15, "{f:?}");
    assert!(f.median_lateral_m.unwrap() < 0.02, "{f:?}");
    assert!(f.median_landmark_px.unwrap() < 10.0, "{f:?}");
    // A hand 1.25 times as large at the same place looks like the ordinary hand 1.25 times as
    // far: the solver, knowing one size of hand, puts it nearer by that factor.
    let large = eval_depth(&[&views[..], &["--hand-scale", "1.25"]].concat());
    let (r1, r2) = (
        f.median_depth_ratio.unwrap(),
        large.overall.median_depth_ratio.unwrap(),
    );
    assert!(
        ((r2 * 1.25) / r1 - 1.0).abs() < 0.06,
        "depth ratios {r1:.3} and {r2:.3} at 1.25x"
    );
    for (a, b) in ordinary.views.iter().zip(&large.views) {
        let d: f64 = (0..3).map(|i| (a.truth[i] - b.truth[i]).abs()).sum();
        assert!(d < 1e-9, "the same places at either size");
    }
}

#[test]
fn eval_depth_refuses_what_makes_no_sense_naming_it() {
    assert_bad(&lfo(&["eval", "depth", "--views", "0"]), &["--views 0"]);
    assert_bad(&lfo(&["eval", "depth", "--far", "0.2"]), &["--far 0.2"]);
    assert_bad(&lfo(&["eval", "depth", "--size", "640x"]), &["--size"]);
    assert_bad(
        &lfo(&["eval", "depth", "--hand-scale=-1"]),
        &["--hand-scale"],
    );
    assert_bad(
        &lfo(&["eval", "depth", "--models", "/nonexistent"]),
        &["/nonexistent"],
    );
}

#[test]
fn a_drawn_hand_tracked_through_reaches_splits_as_its_drawn_path_does() {
    if !ready(false) {
        return;
    }
    let run = lfo(&[
        "eval",
        "depth",
        "--path",
        "--reaches",
        "5",
        "--seed",
        "7",
        "--json",
    ]);
    assert_ok(&run);
    let r: lfo::eval::depth::PathReport = serde_json::from_slice(&run.stdout).unwrap();
    let f = &r.figures;
    eprintln!(
        "path: {f:?}\ntracked {:?}\ndrawn {:?}",
        r.split_tracked, r.split_drawn
    );
    // Tracked from frame to frame, the hand is kept in nearly every frame, on its ray.
    assert!(f.found as f64 >= 0.9 * f.views as f64, "{f:?}");
    assert!(f.median_lateral_m.unwrap() < 0.02, "{f:?}");
    assert!(f.median_depth_error.unwrap() < 0.15, "{f:?}");
    // A depth off by about one scale keeps the path's speed minima: the splitter finds on the
    // tracked path about the change points it finds on the drawn one.
    assert!(r.change_points >= 5);
    assert!(
        r.split_tracked.found + 1 >= r.split_drawn.found,
        "{:?} against {:?}",
        r.split_tracked,
        r.split_drawn
    );
}
