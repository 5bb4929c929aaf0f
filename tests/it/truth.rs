//! Observation and truth apart: a file stripped of its truth by another tool (the Python
//! `mcap` package) gives the chain's every output byte for byte; truth lives only under
//! `/truth/` and in `truth.*` keys; a recording that shows no contact states learns no task
//! (exit 3).

use lfo::demo::mcap::{read_with_notes, write, TOPIC_GROUND_TRUTH};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn lfo_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("lfo runs")
}

fn scene() -> String {
    root()
        .join("scenes/microwave")
        .to_string_lossy()
        .into_owned()
}

/// Strips the truth from `src` into `dst` with the Python `mcap` package and returns its
/// summary (the topics and keys removed). CI installs the package
/// (tools/requirements-test.txt); without it this fails.
fn strip(src: &Path, dst: &Path) -> serde_json::Value {
    let out = Command::new("python3")
        .arg(root().join("tools/strip_truth.py"))
        .arg(src)
        .arg(dst)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "tools/strip_truth.py needs the Python mcap package (pip install -r tools/requirements-test.txt): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// A generated demonstration with a layout of its own (dataset seed 6151, never used to tune
/// anything), at `dir/demo.mcap`.
fn generated(dir: &Path, index: usize) -> PathBuf {
    let scene_dir = root().join("scenes/microwave");
    let scene = lfo::scene::Scene::load(&scene_dir).unwrap();
    let (_, demo) = lfo::synth::dataset::generate_one(&scene, 6151, index).unwrap();
    let path = dir.join("demo.mcap");
    write(&demo, &path, &Default::default()).unwrap();
    path
}

#[test]
fn truth_lives_under_its_own_topics_and_keys_only() {
    let dir = tempfile::tempdir().unwrap();
    let path = generated(dir.path(), 0);
    let (demo, _) = read_with_notes(&path).unwrap();
    let truth = demo
        .truth
        .as_ref()
        .expect("generated demonstrations carry truth");
    assert!(truth.layout().is_some() && truth.camera_to_world().is_some());
    assert!(truth.joint("door").is_some());
    assert!(!truth.contact_events.is_empty());
    // Nothing of the truth is left in the observation's metadata.
    for k in demo.metadata.extra.keys() {
        assert!(
            !k.starts_with("truth.") && k != "layout" && !k.starts_with("hinge."),
            "{k} in the observation"
        );
    }
    let summary = strip(&path, &dir.path().join("stripped.mcap"));
    assert_eq!(
        summary["removed_topics"],
        serde_json::json!([TOPIC_GROUND_TRUTH])
    );
    let keys: Vec<String> = serde_json::from_value(summary["removed_keys"].clone()).unwrap();
    for k in ["truth.layout", "truth.camera_to_world", "truth.joint.door"] {
        assert!(keys.iter().any(|x| x == k), "{k} removed: {keys:?}");
    }
    let (stripped, _) = read_with_notes(&dir.path().join("stripped.mcap")).unwrap();
    assert_eq!(stripped.truth, None);
    assert_eq!(stripped.observation, demo.observation);
}

#[test]
fn stripping_the_truth_changes_no_output_of_the_chain() {
    for index in [0, 1] {
        let dir = tempfile::tempdir().unwrap();
        let (with, without) = (dir.path().join("with"), dir.path().join("without"));
        std::fs::create_dir_all(&with).unwrap();
        std::fs::create_dir_all(&without).unwrap();
        let path = generated(&with, index);
        strip(&path, &without.join("demo.mcap"));
        let args = [
            "run",
            "demo.mcap",
            "--scene",
            &scene(),
            "--out",
            "out",
            "--no-report",
        ];
        let (a, b) = (lfo_in(&with, &args), lfo_in(&without, &args));
        assert_eq!(
            a.status.code(),
            b.status.code(),
            "{}",
            String::from_utf8_lossy(&a.stderr)
        );
        assert_eq!(a.stdout, b.stdout);
        let mut compared = 0;
        for name in lfo::report::artifacts::FILES {
            let (x, y) = (with.join("out").join(name), without.join("out").join(name));
            let (x, y) = (std::fs::read(&x).unwrap(), std::fs::read(&y).unwrap());
            assert!(
                x == y,
                "demo {index}: {name} differs with the truth stripped"
            );
            compared += 1;
        }
        assert_eq!(compared, lfo::report::artifacts::FILES.len());
        // The verdict's expectation is the observation's, not the task's.
        let v: serde_json::Value =
            serde_json::from_slice(&std::fs::read(with.join("out/verdict.json")).unwrap()).unwrap();
        assert_eq!(v["expected_from"], "observation");
    }
}

#[test]
fn a_recording_that_tracks_no_objects_learns_no_task() {
    let dir = tempfile::tempdir().unwrap();
    let path = generated(dir.path(), 0);
    let (mut demo, _) = read_with_notes(&path).unwrap();
    demo.objects.clear();
    demo.truth = None;
    let bare = dir.path().join("bare.mcap");
    write(&demo, &bare, &Default::default()).unwrap();
    let out = lfo_in(
        dir.path(),
        &["run", "bare.mcap", "--scene", &scene(), "--out", "out"],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(
        err.contains("bare.mcap") && err.contains("no task learned"),
        "{err}"
    );
    assert!(err.contains("tracks no objects"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    // Without instructions, the same.
    demo.instructions.clear();
    write(&demo, &bare, &Default::default()).unwrap();
    let out = lfo_in(dir.path(), &["validate", "bare.mcap", "--scene", &scene()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("no instructions"), "{err}");
}

#[test]
fn a_real_kinect_capture_learns_no_task_and_says_why() {
    // A Kinect v2 capture of a person waving (no instructions, no objects): split and
    // described, then exit 3.
    let dir = tempfile::tempdir().unwrap();
    let capture = root().join("data/kinect-v2/Ges01_wavehand.csv");
    let out = lfo_in(
        dir.path(),
        &[
            "run",
            capture.to_str().unwrap(),
            "--scene",
            &scene(),
            "--out",
            "out",
            "--no-report",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(3), "{err}");
    assert!(err.contains("Ges01_wavehand.csv"), "{err}");
    assert!(
        err.contains("no instructions") && err.contains("segments"),
        "{err}"
    );
}

#[test]
fn the_eval_with_and_without_truth_gives_the_same_verdicts() {
    // tools/eval_truth_apart.py strips a folder with the Python mcap package and compares
    // `lfo eval chain` on both.
    let dir = tempfile::tempdir().unwrap();
    for index in [2, 3] {
        let sub = dir.path().join(format!("d{index}"));
        std::fs::create_dir_all(&sub).unwrap();
        let p = generated(&sub, index);
        std::fs::rename(&p, dir.path().join(format!("demo-{index}.mcap"))).unwrap();
    }
    let out = Command::new("python3")
        .arg(root().join("tools/eval_truth_apart.py"))
        .arg(env!("CARGO_BIN_EXE_lfo"))
        .arg(dir.path())
        .arg("--scene")
        .arg(scene())
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["demos"], 2);
    assert_eq!(v["verdicts_that_differ"], serde_json::json!([]));
    assert_eq!(v["pass_rate_with_truth"], v["pass_rate_truth_stripped"]);
}

#[test]
fn a_calibration_file_places_a_kinect_capture_in_the_world() {
    let dir = tempfile::tempdir().unwrap();
    let cal = dir.path().join("kinect.toml");
    std::fs::write(
        &cal,
        "translation = [1.5, -0.3, 1.2]\nrotation_rpy_deg = [-90.0, 0.0, 90.0]\n",
    )
    .unwrap();
    let capture = root().join("data/kinect-v2/Ges01_wavehand.csv");
    let out = lfo_in(
        dir.path(),
        &[
            "import",
            capture.to_str().unwrap(),
            "-o",
            "k.mcap",
            "--calibration",
            "kinect.toml",
            "--instructions",
            "wave",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (demo, _) = read_with_notes(&dir.path().join("k.mcap")).unwrap();
    let v: serde_json::Value =
        serde_json::from_str(&demo.metadata.extra["camera_to_world"]).unwrap();
    assert_eq!(v["position"], serde_json::json!([1.5, -0.3, 1.2]));
    // The rotation is stored as a unit quaternion.
    let q: Vec<f64> = serde_json::from_value(v["orientation_xyzw"].clone()).unwrap();
    assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9);
    // Without a calibration the import says the scene's camera will stand for it.
    let out = lfo_in(
        dir.path(),
        &["import", capture.to_str().unwrap(), "-o", "bare.mcap"],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.contains("no calibration"), "{err}");
    // A bad calibration is bad input, naming the file.
    std::fs::write(&cal, "translation = [1.5, -0.3]\n").unwrap();
    let out = lfo_in(
        dir.path(),
        &[
            "import",
            capture.to_str().unwrap(),
            "-o",
            "k2.mcap",
            "--calibration",
            "kinect.toml",
        ],
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("kinect.toml"), "{err}");
    assert!(!dir.path().join("k2.mcap").exists());
}
