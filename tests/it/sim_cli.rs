//! `lfo sim` and `lfo bench sim` from the command line: exit codes, JSON, and the MCAP file
//! (Foxglove scene and transforms) of a run.

use std::path::Path;
use std::process::Command;

fn lfo() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lfo"))
}

#[test]
fn sim_writes_a_foxglove_mcap_and_json() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("run.mcap");
    let o = lfo()
        .args([
            "sim",
            "--scene",
            "scenes/microwave",
            "--task",
            "scenes/microwave/tasks/move-cup.json",
            "--json",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["success"], true);
    assert_eq!(v["contact_states"].as_array().unwrap().len(), 5);
    let bytes = std::fs::read(&out).unwrap();
    let mut topics = std::collections::BTreeMap::<String, (String, usize)>::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m
            .channel
            .schema
            .as_ref()
            .map(|s| s.name.clone())
            .unwrap_or_default();
        let e = topics.entry(m.channel.topic.clone()).or_insert((schema, 0));
        e.1 += 1;
        let _: serde_json::Value = serde_json::from_slice(&m.data).expect("JSON messages");
    }
    assert_eq!(topics["/scene"], ("foxglove.SceneUpdate".to_string(), 1));
    assert_eq!(topics["/tf"].0, "foxglove.FrameTransforms");
    assert!(topics["/tf"].1 > 100);
    assert_eq!(topics["/contact_state"].1, 5);
}

#[test]
fn sim_with_a_bad_task_exits_2_naming_the_file() {
    let d = tempfile::tempdir().unwrap();
    let t = d.path().join("task.json");
    std::fs::write(
        &t,
        r#"{"name": "x", "steps": [{"action": "grasp_object", "object": "teapot"}]}"#,
    )
    .unwrap();
    let o = lfo()
        .args(["sim", "--scene", "scenes/microwave", "--task"])
        .arg(&t)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("task.json") && err.contains("unknown object 'teapot'"),
        "{err}"
    );
    let o = lfo()
        .args(["sim", "--scene", "nowhere", "--task"])
        .arg(&t)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nowhere"));
}

#[test]
fn sim_of_a_failing_task_exits_1() {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("scenes/microwave/tasks/heat-cup.json").unwrap();
    let t = d.path().join("wrong-hinge.json");
    std::fs::write(&t, text.replace("[0.58, -0.15, 0.0]", "[0.73, -0.15, 0.0]")).unwrap();
    let o = lfo()
        .args(["sim", "--scene", "scenes/microwave", "--task"])
        .arg(&t)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("step 1 (open_by_rotate)"), "{err}");
    assert!(Path::new(&t).exists());
}
