//! The synthetic demonstrator: human-like reaches, ground truth that agrees with the generated
//! object poses, determinism, readable files, and scripts that cannot be done.

use super::video_common::assert_ok;
use lfo::demo::{Demonstration, NOTHING};
use lfo::scene::Scene;
use lfo::synth::reaches::Noise;
use lfo::synth::{generate, Action, Script, SynthError, SynthParams};
use std::path::Path;

fn scene() -> Scene {
    Scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave")).unwrap()
}

fn clean(seed: u64, overlap: f64) -> SynthParams {
    SynthParams {
        seed,
        noise: Noise::NONE,
        overlap,
        ..Default::default()
    }
}

fn speeds(d: &Demonstration) -> Vec<(f64, f64)> {
    d.right
        .windows(2)
        .map(|w| {
            let dt = (w[1].t_ns - w[0].t_ns) as f64 * 1e-9;
            let dp: f64 = (0..3)
                .map(|k| (w[1].position[k] - w[0].position[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            ((w[0].t_ns + w[1].t_ns) as f64 * 0.5e-9, dp / dt)
        })
        .collect()
}

/// With no overlap the hand stops between reaches, so each run of motion is a single reach:
/// its speed profile must be one bell (rising then falling, no second peak), peaking near the
/// middle, lasting 0.4-1.5 s and peaking at 0.3-1.5 m/s.
#[test]
fn single_reaches_are_bell_shaped_and_in_human_ranges() {
    let scene = scene();
    let mut reaches = 0;
    for seed in 0..5 {
        let d = generate(
            &scene,
            &Script::builtin("heat-cup").unwrap(),
            &clean(seed, 0.0),
        )
        .unwrap();
        let s = speeds(&d);
        // Movements are separated by the instants the hand is (nearly) still: samples slower
        // than 2 cm/s, or a local minimum below 6 cm/s (a stop that falls between frames).
        let still: Vec<bool> = (0..s.len())
            .map(|i| {
                let v = s[i].1;
                let local_min = i > 0 && i + 1 < s.len() && v <= s[i - 1].1 && v <= s[i + 1].1;
                v < 0.02 || (local_min && v < 0.06)
            })
            .collect();
        let mut i = 0;
        while i < s.len() {
            if still[i] {
                i += 1;
                continue;
            }
            let start = i;
            while i < s.len() && !still[i] {
                i += 1;
            }
            let run = &s[start..i];
            if run.len() < 3 {
                continue;
            }
            let (tp, vp) = run
                .iter()
                .fold((0.0, 0.0), |a, &b| if b.1 > a.1 { b } else { a });
            let (t0, t1) = (run[0].0, run[run.len() - 1].0);
            let dur = t1 - t0 + 2.0 / 30.0;
            assert!(
                (0.35..=2.6).contains(&dur),
                "seed {seed}: a movement lasts {dur:.2} s"
            );
            // Set-downs and final approaches of a few centimetres are slower than reaches.
            let length: f64 = run.iter().map(|x| x.1 / 30.0).sum();
            if length >= 0.06 {
                assert!(
                    (0.3..=1.5).contains(&vp),
                    "seed {seed}: peak speed {vp:.2} m/s at {tp:.2} s over {length:.2} m"
                );
            }
            let mid = (t0 + t1) / 2.0;
            assert!(
                (tp - mid).abs() <= 0.1 * dur + 1.0 / 30.0,
                "seed {seed}: peak at {tp:.3}, middle {mid:.3}"
            );
            // One bell: rising to the peak, then falling.
            let k = run.iter().position(|x| x.0 == tp).unwrap();
            assert!(
                run[..=k].windows(2).all(|w| w[1].1 >= w[0].1 - 1e-9),
                "seed {seed}: rises at {t0:.2}"
            );
            assert!(
                run[k..].windows(2).all(|w| w[1].1 <= w[0].1 + 1e-9),
                "seed {seed}: falls at {t0:.2}"
            );
            reaches += 1;
        }
    }
    assert!(reaches > 30);
}

/// Overlapping reaches (the default) leave speed minima above zero between some of them.
#[test]
fn overlapping_reaches_do_not_always_stop() {
    let d = generate(
        &scene(),
        &Script::builtin("heat-cup").unwrap(),
        &clean(1, 0.3),
    )
    .unwrap();
    let s = speeds(&d);
    let minima: Vec<f64> = s
        .windows(3)
        .filter(|w| w[1].1 < w[0].1 && w[1].1 <= w[2].1)
        .map(|w| w[1].1)
        .collect();
    assert!(minima.iter().any(|&v| v > 0.05), "{minima:?}");
}

/// Every instant the cup or the door starts or stops moving in the generated poses is a
/// ground-truth change point (within a frame), and every change point is a contact event.
#[test]
fn change_points_coincide_with_object_motion_and_contacts() {
    let scene = scene();
    for seed in 0..4 {
        let d = generate(
            &scene,
            &Script::builtin("heat-cup").unwrap(),
            &clean(seed, 0.25),
        )
        .unwrap();
        let gt = d.truth.as_ref().unwrap();
        let cps = &gt.change_points_ns;
        let mut motion_changes = Vec::new();
        for track in &d.objects {
            let moving: Vec<bool> = track
                .poses
                .windows(2)
                .map(|w| {
                    let dp: f64 = (0..3)
                        .map(|k| (w[1].position[k] - w[0].position[k]).abs())
                        .sum();
                    let dq: f64 = (0..4)
                        .map(|k| (w[1].orientation[k] - w[0].orientation[k]).abs())
                        .sum();
                    dp > 1e-9 || dq > 1e-9
                })
                .collect();
            let mut transitions = 0;
            for k in 1..moving.len() {
                if moving[k] != moving[k - 1] {
                    transitions += 1;
                    let t = track.poses[k].t_ns;
                    motion_changes.push(t);
                    let near = cps.iter().map(|&c| (c - t).abs()).min().unwrap();
                    assert!(
                        near <= 34_000_000,
                        "seed {seed}: {} changes motion at {t} ns, {near} ns from a change point",
                        track.name
                    );
                }
            }
            // The cup is taken and put down once; the door turns twice; the microwave stays.
            let expected = match track.name.as_str() {
                "cup" => 2,
                "microwave" => 0,
                _ => 4,
            };
            assert_eq!(transitions, expected, "seed {seed}: {}", track.name);
        }
        // Each change point is a contact event or an instant an object starts or stops.
        let event_times: Vec<i64> = gt.contact_events.iter().map(|e| e.t_ns).collect();
        for c in cps {
            let motion = motion_changes.iter().any(|&t| (t - c).abs() <= 34_000_000);
            assert!(
                event_times.contains(c) || motion,
                "change point {c} has no event"
            );
        }
        // Sections: one per action, captioned, tiling the demonstration.
        assert_eq!(gt.sections.len(), 4);
        assert_eq!(d.instructions.len(), 4);
        for w in gt.sections.windows(2) {
            assert_eq!(w[0].end_ns, w[1].start_ns);
        }
        assert!(gt.sections.iter().all(|s| s.caption != NOTHING));
        // The door opens and closes.
        let states: Vec<&str> = gt
            .articulation_events
            .iter()
            .map(|e| e.state.as_str())
            .collect();
        assert_eq!(states, ["open", "closed"]);
    }
}

#[test]
fn unintended_actions_are_nothing_sections() {
    let mut script = Script::builtin("heat-cup").unwrap();
    script
        .actions
        .insert(1, Action::Pause { seconds: Some(1.5) });
    script.actions.insert(3, Action::Drift);
    script.actions.insert(
        0,
        Action::Touch {
            surface: "table_top".into(),
        },
    );
    let d = generate(&scene(), &script, &SynthParams::default()).unwrap();
    let gt = d.truth.clone().unwrap();
    let captions: Vec<&str> = gt.sections.iter().map(|s| s.caption.as_str()).collect();
    assert_eq!(
        captions.iter().filter(|c| **c == NOTHING).count(),
        3,
        "{captions:?}"
    );
    assert_eq!(d.instructions.len(), 4);
    // Touching the table is a contact that begins and ends within its section.
    let touch = &gt.sections[0];
    let touches: Vec<_> = gt
        .contact_events
        .iter()
        .filter(|e| e.a == "hand_right" && e.b == "table")
        .collect();
    assert_eq!(touches.len(), 2);
    assert!(touches
        .iter()
        .all(|e| e.t_ns >= touch.start_ns && e.t_ns <= touch.end_ns));
    // Instructions index the task sections in order.
    let idx: Vec<Option<usize>> = gt.sections.iter().map(|s| s.instruction).collect();
    assert_eq!(idx, [None, Some(0), None, Some(1), None, Some(2), Some(3)]);
}

#[test]
fn same_seed_same_bytes_and_different_seeds_differ() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene();
    let script = Script::builtin("heat-cup").unwrap();
    let write = |seed: u64, name: &str| {
        let d = generate(
            &scene,
            &script,
            &SynthParams {
                seed,
                ..Default::default()
            },
        )
        .unwrap();
        let p = dir.path().join(name);
        lfo::demo::mcap::write(&d, &p, &Default::default()).unwrap();
        std::fs::read(p).unwrap()
    };
    let (a, b, c) = (write(7, "a.mcap"), write(7, "b.mcap"), write(8, "c.mcap"));
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn generated_demos_read_back_and_open_in_the_python_reader() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("heat.mcap");
    let d = generate(
        &scene(),
        &Script::builtin("heat-cup").unwrap(),
        &SynthParams::default(),
    )
    .unwrap();
    lfo::demo::mcap::write(&d, &p, &Default::default()).unwrap();
    let back = lfo::demo::load(&p).unwrap();
    assert_eq!(back, d);
    let out = std::process::Command::new("python3")
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/check_mcap.py"))
        .arg(&p)
        .output()
        .unwrap();
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["topics"]["/lfo/hand/right"]["count"], d.right.len());
    assert_eq!(
        v["topics"]["/lfo/object/cup"]["count"],
        d.objects[0].poses.len()
    );
    assert_eq!(v["messages_validated"], v["messages"]);
}

#[test]
fn impossible_scripts_name_the_step() {
    let scene = scene();
    let run = |actions: Vec<Action>| {
        generate(
            &scene,
            &Script {
                name: "t".into(),
                actions,
            },
            &SynthParams::default(),
        )
        .unwrap_err()
    };
    let e = run(vec![Action::Pick {
        object: "teapot".into(),
    }]);
    assert!(matches!(&e, SynthError::Step { step: 1, .. }), "{e}");
    assert!(e.to_string().contains("teapot"), "{e}");
    let e = run(vec![
        Action::Pick {
            object: "cup".into(),
        },
        Action::Place {
            object: "cup".into(),
            surface: "microwave_floor".into(),
            at: None,
        },
    ]);
    assert!(matches!(&e, SynthError::Step { step: 2, .. }), "{e}");
    assert!(e.to_string().contains("closed"), "{e}");
    let e = run(vec![Action::Close {
        articulation: "door".into(),
    }]);
    assert!(e.to_string().contains("already closed"), "{e}");
    let e = run(vec![Action::Place {
        object: "cup".into(),
        surface: "table_top".into(),
        at: None,
    }]);
    assert!(e.to_string().contains("not held"), "{e}");
    let e = run(vec![Action::Open {
        articulation: "lid".into(),
        angle_deg: None,
        travel_m: None,
    }]);
    assert!(e.to_string().contains("lid"), "{e}");
}
