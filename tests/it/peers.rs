//! lfo's simulation against a peer simulator: the motor commands `lfo sim --joints` exports,
//! and MuJoCo replaying them on the same scene beside `lfo bench sim`
//! (`benches/peers/mujoco_sim.py`). The MuJoCo test skips with a note where Python's `mujoco`
//! is not installed, unless `LFO_REQUIRE_MUJOCO=1` (set by `.ci/run`).

use std::path::Path;
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

const HEAT_CUP: &str = "scenes/microwave/tasks/heat-cup.json";

fn ok(o: &Output) {
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn joints_export_has_every_physics_step_of_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("joints.json");
    let o = Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(root())
        .args([
            "sim",
            "--scene",
            "scenes/microwave",
            "--task",
            HEAT_CUP,
            "--json",
        ])
        .arg("--joints")
        .arg(&file)
        .output()
        .unwrap();
    ok(&o);
    let run: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    assert_eq!(doc["task"], "heat-cup");
    assert_eq!(doc["steps"], run["steps"]);
    assert!((doc["dt"].as_f64().unwrap() - 1.0 / 120.0).abs() < 1e-12);
    assert_eq!(doc["arm_joints"].as_array().unwrap().len(), 7);
    assert_eq!(doc["arm_motor"]["model"], "acceleration");
    assert_eq!(doc["finger_motor"]["model"], "force");
    let commands = doc["commands"].as_array().unwrap();
    assert_eq!(
        doc["physics_steps"].as_u64().unwrap(),
        commands.len() as u64
    );
    // The physics steps tile the run: each starts where the one before ended.
    let mut at = 0;
    let (mut open, mut closed) = (0, 0);
    for c in commands {
        assert_eq!(c["step"].as_u64().unwrap(), at);
        let span = c["span"].as_u64().unwrap();
        assert!(span >= 1);
        at += span;
        assert_eq!(c["q"].as_array().unwrap().len(), 7);
        assert_eq!(c["qd"].as_array().unwrap().len(), 7);
        assert!(c["q"]
            .as_array()
            .unwrap()
            .iter()
            .all(|v| v.as_f64().unwrap().is_finite()));
        assert!(c["substeps"].as_u64().unwrap() >= 1);
        assert_eq!(c["finger_force"].as_f64().unwrap(), 20.0);
        // Fingers open (0.04 m) or driven past closed (below 0) to grip.
        let f = c["finger"].as_f64().unwrap();
        if f < 0.0 {
            closed += 1;
        } else {
            assert!((f - 0.04).abs() < 1e-6, "finger target {f}");
            open += 1;
        }
    }
    assert_eq!(at, run["steps"].as_u64().unwrap());
    assert!(open > 0 && closed > 0);
    // Free moves take several time steps in one physics step.
    assert!(commands.len() < at as usize);
}

fn mujoco_importable() -> bool {
    Command::new("python3")
        .args(["-c", "import mujoco"])
        .output()
        .is_ok_and(|o| o.status.success())
}

fn peer(extra: &[&str]) -> Output {
    Command::new("python3")
        .current_dir(root())
        .arg("benches/peers/mujoco_sim.py")
        .arg("--lfo")
        .arg(env!("CARGO_BIN_EXE_lfo"))
        .args(["--runs", "1"])
        .args(extra)
        .output()
        .unwrap()
}

fn number(v: &serde_json::Value) -> f64 {
    let x = v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"));
    assert!(x.is_finite() && x > 0.0, "{x}");
    x
}

#[test]
fn mujoco_replays_heat_cup_beside_lfo_and_both_figures_print() {
    if !mujoco_importable() {
        assert!(
            std::env::var("LFO_REQUIRE_MUJOCO").as_deref() != Ok("1"),
            "LFO_REQUIRE_MUJOCO=1 but Python's mujoco is not installed (pip install -r benches/peers/requirements.txt)"
        );
        eprintln!("note: skipped: Python's mujoco is not installed (pip install -r benches/peers/requirements.txt)");
        return;
    }
    let o = peer(&["--json"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["task"], "heat-cup");
    assert_eq!(v["threads"], 1);
    assert!((v["dt"].as_f64().unwrap() - 1.0 / 120.0).abs() < 1e-12);
    let steps = number(&v["steps"]);
    let simulated = number(&v["simulated_s"]);
    assert!((simulated - steps / 120.0).abs() < 1e-9);
    assert_eq!(v["lfo"]["success"], true);
    let lfo_rtf = number(&v["lfo"]["real_time_factor"]);
    assert!(number(&v["lfo"]["physics_steps"]) <= steps);
    for way in ["mj_step", "rollout"] {
        let m = &v["mujoco"][way];
        let wall = number(&m["wall_s"]);
        assert!((number(&m["steps_per_s"]) - steps / wall).abs() < 1e-6 * steps / wall);
        let rtf = number(&m["real_time_factor"]);
        assert!((rtf - simulated / wall).abs() < 1e-6 * rtf);
        let ratio = number(&v["ratio"][way]);
        assert!((ratio - lfo_rtf / rtf).abs() < 1e-9 * ratio);
    }
    // The timed runs end where the checked one does: the same replay, three ways.
    assert_eq!(v["mujoco"]["same_state_all_ways"], true);
    // MuJoCo's outcome, judged as lfo's: the doors, the cup's place and the contact-state
    // sequence as lfo's. Its grasps slip more than lfo's (docs/robots.md): none is lost, and
    // each stays under twice lfo's 5 mm limit.
    let checks = v["mujoco"]["checks"].as_array().unwrap();
    assert!(checks.len() >= 8, "{checks:?}");
    for c in checks {
        let name = c["check"].as_str().unwrap();
        if name.contains("slip in the grasp") {
            assert!(!name.contains("LOST"), "{c}");
            let slip = c["mujoco"].as_f64().unwrap();
            assert!(slip < 10.0, "{c}");
            assert!(c["lfo"].as_f64().unwrap() <= 5.0, "{c}");
        } else {
            assert_eq!(c["ok"], true, "{c}");
        }
    }
    assert!(checks.iter().any(|c| c["check"]
        .as_str()
        .unwrap()
        .starts_with("contact-state sequence")));

    // The same as text: both real-time factors, steps per second and the ratios.
    let o = peer(&[]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    let figure = |label: &str| -> (f64, f64) {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(label))
            .unwrap_or_else(|| panic!("no '{label}' line in:\n{text}"));
        let words: Vec<&str> = line.split_whitespace().collect();
        let at = |unit: &str| -> f64 {
            let i = words.iter().position(|w| w.starts_with(unit)).unwrap();
            words[i - 1].trim_end_matches('x').parse().unwrap()
        };
        (at("steps/s"), at("real"))
    };
    for label in ["lfo", "MuJoCo mj_step", "MuJoCo rollout"] {
        let (per_s, rtf) = figure(label);
        assert!(per_s > 0.0 && rtf > 0.0, "{label}: {per_s} {rtf}");
        assert!((per_s / 120.0 - rtf).abs() < 0.1 + 1e-3 * rtf, "{label}");
    }
    assert!(text.contains("lfo/MuJoCo: "), "{text}");
    assert!(text.contains("contact-state sequence"), "{text}");

    // Bad input: one line naming the file, exit 2.
    let o = peer(&["--scene", "scenes/no-such-scene"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("scenes/no-such-scene") && err.lines().count() == 1,
        "{err}"
    );
}
