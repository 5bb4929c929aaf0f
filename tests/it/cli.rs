//! The command line: help, results, and bad input (one clear line, exit code 2, no panic).

#[path = "../bad_inputs/mod.rs"]
mod bad_inputs;

use super::video_common::assert_ok;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn lfo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(args)
        .output()
        .expect("lfo runs")
}

fn data(p: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .to_string_lossy()
        .into_owned()
}

/// Asserts a bad-input failure: exit code 2, one line on stderr mentioning each of `needles`,
/// nothing on stdout, no panic.
fn assert_bad_input(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    for n in needles {
        assert!(err.contains(n), "{err:?} should mention {n:?}");
    }
    assert!(out.stdout.is_empty());
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn samples_json(lines: &[(i64, [f64; 3])]) -> Vec<u8> {
    // A Kinect v2 CSV with the given right-hand samples (left hand fixed).
    let mut out = String::new();
    for &(ticks, p) in lines {
        out.push_str(&ticks.to_string());
        for j in 0..25 {
            let q = if j == 11 { p } else { [0.0, 0.0, 2.0] };
            out.push_str(&format!(",{},{},{},2", q[0], q[1], q[2]));
        }
        out.push_str(",\n");
    }
    out.into_bytes()
}

#[test]
fn help_describes_every_command() {
    let out = lfo(&["--help"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for cmd in ["split", "import", "info", "eval", "bench"] {
        assert!(text.contains(cmd), "{cmd} in --help");
    }
    for cmd in [
        vec!["split", "--help"],
        vec!["import", "--help"],
        vec!["eval", "split", "--help"],
        vec!["bench", "split", "--help"],
    ] {
        let out = lfo(&cmd);
        assert!(out.status.success(), "{cmd:?}");
        assert!(String::from_utf8_lossy(&out.stdout).contains("Usage"));
    }
}

#[test]
fn split_prints_a_table_and_json() {
    let demo = data("data/kinect-v2/Ges01_wavehand.csv");
    let out = lfo(&["split", &demo]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("segments"), "{text}");
    let out = lfo(&["split", &demo, "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let segs = v["segments"].as_array().unwrap();
    assert!(!segs.is_empty());
    // Segments tile the demonstration.
    for w in segs.windows(2) {
        assert_eq!(w[0]["end_frame"], w[1]["start_frame"]);
        assert_eq!(w[0]["end_ns"], w[1]["start_ns"]);
    }
    assert_eq!(segs.last().unwrap()["end_frame"], 154);
    let out = lfo(&[
        "split", &demo, "--method", "uniform", "--period", "1.0", "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["split_points"].as_array().unwrap().len(), 5);
}

#[test]
fn import_then_split_gives_the_same_segments() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("wave.mcap");
    let csv = data("tests/data/kinect-v2/Ges01_wavehand.csv");
    let out = lfo(&[
        "import",
        &csv,
        "-o",
        out_path.to_str().unwrap(),
        "--instructions",
        "wave; wave again",
    ]);
    assert_ok(&out);
    let a = lfo(&["split", &csv, "--json"]);
    let b = lfo(&["split", out_path.to_str().unwrap(), "--json"]);
    assert_eq!(a.stdout, b.stdout);
    let info = lfo(&["info", out_path.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(v["instructions"], serde_json::json!(["wave", "wave again"]));
}

#[test]
fn bad_input_is_one_clear_line_with_exit_code_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // Empty file.
    let empty = write(d, "empty.mcap", b"");
    assert_bad_input(
        &lfo(&["split", empty.to_str().unwrap()]),
        &["empty.mcap", "empty"],
    );
    // Missing file.
    assert_bad_input(
        &lfo(&["split", "/nonexistent/demo.mcap"]),
        &["/nonexistent/demo.mcap"],
    );
    // Truncated MCAP: a real demo cut in half.
    let whole = d.join("whole.mcap");
    let csv = data("tests/data/kinect-v2/Ges01_wavehand.csv");
    assert!(lfo(&["import", &csv, "-o", whole.to_str().unwrap()])
        .status
        .success());
    let bytes = std::fs::read(&whole).unwrap();
    for cut in [bytes.len() / 2, bytes.len() - 10, 20] {
        let t = write(d, "truncated.mcap", &bytes[..cut]);
        let out = lfo(&["split", t.to_str().unwrap()]);
        assert_bad_input(&out, &["truncated.mcap"]);
    }
    // MCAP with no hand channel.
    let bag = data("tests/data/mcap-ros2/rosbag2_py__test__resources__mcap__talker__talker.mcap");
    assert_bad_input(&lfo(&["split", &bag]), &["no hand channel", "/topic"]);
    // NaN positions.
    let mut rows: Vec<(i64, [f64; 3])> = (0..30)
        .map(|i| (i * 333_333, [i as f64 * 0.01, 0.0, 2.0]))
        .collect();
    rows[7].1[1] = f64::NAN;
    let nan = write(d, "nan.csv", &samples_json(&rows));
    assert_bad_input(
        &lfo(&["split", nan.to_str().unwrap()]),
        &["nan.csv", "non-finite", "line 8"],
    );
    // Timestamps out of order, and duplicated.
    let mut rows: Vec<(i64, [f64; 3])> = (0..30)
        .map(|i| (i * 333_333, [i as f64 * 0.01, 0.0, 2.0]))
        .collect();
    rows.swap(10, 11);
    let unsorted = write(d, "unsorted.csv", &samples_json(&rows));
    assert_bad_input(
        &lfo(&["split", unsorted.to_str().unwrap()]),
        &["unsorted.csv", "out of order", "frame 11"],
    );
    let mut rows: Vec<(i64, [f64; 3])> = (0..30)
        .map(|i| (i * 333_333, [i as f64 * 0.01, 0.0, 2.0]))
        .collect();
    rows[12].0 = rows[11].0;
    let dup = write(d, "dup.csv", &samples_json(&rows));
    assert_bad_input(
        &lfo(&["split", dup.to_str().unwrap()]),
        &["dup.csv", "duplicated", "frame 12"],
    );
    // 0 and 1 frames.
    let one = write(d, "one.csv", &samples_json(&[(0, [0.0, 0.0, 2.0])]));
    assert_bad_input(
        &lfo(&["split", one.to_str().unwrap()]),
        &["one.csv", "1 frame"],
    );
    let blank = write(d, "blank.csv", b"\n\n");
    assert_bad_input(
        &lfo(&["split", blank.to_str().unwrap()]),
        &["blank.csv", "empty"],
    );
    // Two frames: valid demo, but too short to split.
    let two = write(
        d,
        "two.csv",
        &samples_json(&[(0, [0.0, 0.0, 2.0]), (333_333, [0.01, 0.0, 2.0])]),
    );
    assert_bad_input(
        &lfo(&["split", two.to_str().unwrap()]),
        &["two.csv", "2 frame"],
    );
    // JSON with missing fields.
    let json = write(
        d,
        "bt.json",
        br#"{"joint_names": ["HAND_LEFT", "HAND_RIGHT"], "frames": [{"bodies": []}]}"#,
    );
    assert_bad_input(
        &lfo(&["split", json.to_str().unwrap()]),
        &["bt.json", "timestamp_usec"],
    );
    let json = write(d, "notjson.json", b"{ this is not json");
    assert_bad_input(&lfo(&["split", json.to_str().unwrap()]), &["notjson.json"]);
    // A CSV line with too few columns.
    let short = write(d, "short.csv", b"123,0.1,0.2\n");
    assert_bad_input(
        &lfo(&["split", short.to_str().unwrap()]),
        &["short.csv", "line 1"],
    );
    // Unknown --hand (clap's own error, still exit 2).
    let out = lfo(&["split", &csv, "--hand", "middle"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("middle"));
    // A hand the demonstration does not have.
    let only_right = d.join("only_right.mcap");
    let demo = lfo::demo::Demonstration::observed(lfo::demo::Observation {
        right: (0..10)
            .map(|i| lfo::demo::HandSample {
                t_ns: i * 33_333_333,
                position: [i as f64 * 0.01, 0.0, 1.0],
                confidence: 1.0,
            })
            .collect(),
        ..Default::default()
    });
    lfo::demo::mcap::write(&demo, &only_right, &Default::default()).unwrap();
    assert_bad_input(
        &lfo(&["split", only_right.to_str().unwrap(), "--hand", "left"]),
        &["only_right.mcap", "no left hand samples", "right"],
    );
    // Invalid parameter.
    assert_bad_input(&lfo(&["split", &csv, "--window=-1"]), &["window"]);
    // Not a recognised format.
    let junk = write(d, "junk.bin", b"\x00\x01\x02garbage");
    assert_bad_input(
        &lfo(&["split", junk.to_str().unwrap()]),
        &["junk.bin", "unrecognised format"],
    );
}

#[test]
fn a_failed_write_leaves_an_existing_file_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("keep.mcap");
    std::fs::write(&target, b"precious").unwrap();
    // Importing a bad file fails before anything is written.
    let bad = write(dir.path(), "bad.csv", b"1,2,3\n");
    let out = lfo(&[
        "import",
        bad.to_str().unwrap(),
        "-o",
        target.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read(&target).unwrap(), b"precious");
    // A write into a folder that does not exist fails cleanly and leaves no temporary file.
    let csv = data("tests/data/kinect-v2/Ges01_wavehand.csv");
    let out = lfo(&[
        "import",
        &csv,
        "-o",
        dir.path().join("no/such/dir/x.mcap").to_str().unwrap(),
    ]);
    assert_bad_input(&out, &["x.mcap"]);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn eval_chain_gives_the_same_results_on_one_thread_and_on_two() {
    let demos = data("scenes/microwave/demos");
    let run = |jobs: &str| {
        let out = lfo(&["eval", "chain", &demos, "--json", "--jobs", jobs]);
        assert_ok(&out);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v
    };
    let (one, two) = (run("1"), run("2"));
    // Every committed demonstration passes, in file order, whatever the number of threads.
    assert_eq!(one["demos"], 4);
    assert_eq!(one["pass_rate"], 1.0);
    assert_eq!(one["results"], two["results"]);
    let files: Vec<&str> = one["results"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["file"].as_str().unwrap())
        .collect();
    let mut sorted = files.clone();
    sorted.sort();
    assert_eq!(files, sorted);
}

#[test]
fn eval_chain_names_a_broken_file_among_good_ones() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        data("scenes/microwave/demos/open-close.mcap"),
        dir.path().join("a.mcap"),
    )
    .unwrap();
    write(dir.path(), "b.mcap", b"not an mcap file");
    let out = lfo(&[
        "eval",
        "chain",
        &dir.path().to_string_lossy(),
        "--jobs",
        "2",
    ]);
    assert_bad_input(&out, &["b.mcap"]);
}

#[test]
fn bench_chain_reports_the_median_of_its_runs() {
    let out = lfo(&[
        "bench",
        "chain",
        "--scene",
        &data("scenes/microwave"),
        "--rounds",
        "1",
        "--repeat",
        "3",
        "--json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut runs: Vec<f64> = v["runs_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap())
        .collect();
    assert_eq!(runs.len(), 3);
    runs.sort_by(f64::total_cmp);
    assert_eq!(v["total_s"].as_f64().unwrap(), runs[1]);
    // One round heats the cup and brings it back: about 20 s shown, longer for the robot.
    let shown = v["demo_s"].as_f64().unwrap();
    assert!((10.0..40.0).contains(&shown), "{shown}");
    assert!(v["simulated_s"].as_f64().unwrap() > shown);
    let by_action: f64 = v["simulated_by_action"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[1].as_f64().unwrap())
        .sum();
    assert!(by_action <= v["simulated_s"].as_f64().unwrap() + 1e-9);
}

#[test]
fn run_writes_its_folder_whole_or_not_at_all() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = out.to_str().unwrap();
    // A recording with no instructions: no task (exit 3), and no folder left behind.
    let csv = data("tests/data/kinect-v2/Ges01_wavehand.csv");
    let r = lfo(&["run", &csv, "--out", o, "--no-report"]);
    assert_eq!(r.status.code(), Some(3));
    assert!(!out.exists(), "a failed run leaves no folder");
    // A good run writes it.
    assert!(lfo(&["run", "--out", o, "--no-report"]).status.success());
    let verdict = std::fs::read(out.join("verdict.json")).unwrap();
    // Into a folder with files: refused without --force, and the folder is as it was.
    assert_bad_input(
        &lfo(&["run", "--out", o, "--no-report"]),
        &["run", "--force"],
    );
    assert_eq!(std::fs::read(out.join("verdict.json")).unwrap(), verdict);
    // With --force, a failing run still leaves the old artifacts whole.
    let r = lfo(&["run", &csv, "--out", o, "--no-report", "--force"]);
    assert_eq!(r.status.code(), Some(3));
    assert_eq!(std::fs::read(out.join("verdict.json")).unwrap(), verdict);
    // And a passing one replaces them: nothing of the old folder stays.
    std::fs::write(out.join("stale.txt"), b"old").unwrap();
    assert!(lfo(&["run", "--out", o, "--no-report", "--force"])
        .status
        .success());
    assert!(!out.join("stale.txt").exists());
    assert!(out.join("verdict.json").exists());
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["run"], "no staging folder left beside it");
}

/// The texts of an SVG file, trimmed, as another XML parser (roxmltree) reads them.
fn svg_texts(path: &std::path::Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    doc.descendants()
        .filter_map(|n| n.text())
        .map(|t| t.trim().to_owned())
        .collect()
}

#[test]
fn eval_mutate_tallies_every_change() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("curve.svg");
    let out = lfo(&[
        "eval",
        "mutate",
        "--seeds",
        "13000..13002",
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_ok(&out);
    // The curve: an SVG (read by another XML parser) with one panel per kind of size.
    let texts = svg_texts(&svg);
    let labels: Vec<&str> = texts
        .iter()
        .map(String::as_str)
        .filter(|t| t.ends_with(')'))
        .collect();
    for want in [
        "hinge point moved (cm)",
        "hinge axis tilted (deg)",
        "door radius wrong (%)",
    ] {
        assert!(labels.contains(&want), "{want} in {labels:?}");
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["demos"], 2);
    let passing = v["passing"].as_u64().unwrap();
    let tallies = v["tallies"].as_array().unwrap();
    assert_eq!(tallies.len(), 18);
    for t in tallies {
        let n = t["trials"].as_u64().unwrap();
        assert!(n <= passing, "{t}");
        let caught = t["failed"].as_u64().unwrap() + t["refused"].as_u64().unwrap();
        assert!(caught <= n, "{t}");
    }
    // Every passing demo has steps to swap and an object to get wrong.
    let kind = |k: &str| tallies.iter().find(|t| t["mutation"]["kind"] == k).unwrap();
    assert_eq!(kind("steps_swapped")["trials"].as_u64(), Some(passing));
    assert_eq!(kind("wrong_object")["trials"].as_u64(), Some(passing));
}

#[test]
fn eval_noise_sweeps_the_four_profiles_as_eval_chain_runs_each() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("noise.svg");
    let seeds = "13000..13002";
    let out = lfo(&[
        "eval",
        "noise",
        "--seeds",
        seeds,
        "--svg",
        svg.to_str().unwrap(),
        "--json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let points = v.as_array().unwrap();
    let names: Vec<&str> = points
        .iter()
        .map(|p| p["profile"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["none", "mocap", "kinect", "kinect2x"]);
    // Each profile's figures are those of `lfo eval chain` on the same seeds and profile.
    for p in points {
        let profile = p["profile"].as_str().unwrap();
        let one = lfo(&[
            "eval", "chain", "--seeds", seeds, "--noise", profile, "--json",
        ]);
        assert_ok(&one);
        let one: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
        for key in [
            "demos",
            "pass_rate",
            "states_exact_rate",
            "median_registration_mm",
        ] {
            assert_eq!(p[key], one[key], "{profile}: {key}");
        }
    }
    // The curve: an SVG (read by another XML parser) naming every profile.
    let texts = svg_texts(&svg);
    for want in names {
        assert!(texts.iter().any(|t| t == want), "{want} in {texts:?}");
    }
    // A seed range that ends before it starts is bad input, and no curve is written.
    let none = dir.path().join("none.svg");
    let bad = lfo(&[
        "eval",
        "noise",
        "--seeds",
        "20..10",
        "--svg",
        none.to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(!none.exists());
}

#[test]
fn sharded_evaluation_merges_to_the_unsharded_one_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let seeds = ["--seeds", "13000..13004"];
    let whole = |json: bool| {
        let mut args = vec!["eval", "chain"];
        args.extend(seeds);
        if json {
            args.push("--json");
        }
        let o = lfo(&args);
        assert_ok(&o);
        o.stdout
    };
    let shards = dir.path().join("shards");
    for k in 1..=3 {
        let file = shards.join(format!("s{k}.json"));
        let shard = format!("{k}/3");
        let mut args = vec!["eval", "chain"];
        args.extend(seeds);
        args.extend(["--shard", &shard, "--output", file.to_str().unwrap()]);
        let o = lfo(&args);
        assert_ok(&o);
    }
    let s = shards.to_str().unwrap();
    let merged = lfo(&["eval", "merge", s, "--json"]);
    assert!(merged.status.success());
    assert_eq!(merged.stdout, whole(true));
    assert_eq!(lfo(&["eval", "merge", s]).stdout, whole(false));
    // A missing shard, a shard given twice, a shard of another evaluation, and a file that is
    // no shard are bad input.
    let one = shards.join("s1.json");
    let two = shards.join("s2.json");
    let (one, two) = (one.to_str().unwrap(), two.to_str().unwrap());
    assert_bad_input(
        &lfo(&["eval", "merge", one, two]),
        &["shard 3/3 is missing"],
    );
    assert_bad_input(
        &lfo(&["eval", "merge", one, one, two]),
        &["s1.json", "given twice"],
    );
    let other = dir.path().join("other.json");
    let o = lfo(&[
        "eval",
        "chain",
        "--seeds",
        "13100..13104",
        "--shard",
        "3/3",
        "-o",
        other.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert_bad_input(
        &lfo(&["eval", "merge", one, two, other.to_str().unwrap()]),
        &["other.json", "another evaluation"],
    );
    let junk = write(dir.path(), "junk.json", b"{\"results\": []}");
    assert_bad_input(
        &lfo(&["eval", "merge", junk.to_str().unwrap()]),
        &["junk.json", "not an lfo eval chain shard"],
    );
    assert_bad_input(
        &lfo(&[
            "eval", "chain", "--seeds", "1..3", "--shard", "4/3", "-o", "x.json",
        ]),
        &["--shard must be K/N"],
    );
}

#[test]
fn the_slurm_scripts_run_an_array_of_shards_then_the_merge() {
    // A stand-in for sbatch that runs each job at once, in order: the array's tasks with
    // SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT set, then a --wrap job.
    let dir = tempfile::tempdir().unwrap();
    let bin = dir.path().join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let fake = r#"#!/usr/bin/env bash
set -euo pipefail
array=""; wrap=""; exports=""; script=""; dep=""
for a in "$@"; do
  case "$a" in
    --array=*) array="${a#--array=}";; --export=*) exports="${a#--export=}";;
    --wrap=*) wrap="${a#--wrap=}";; --dependency=*) dep="${a#--dependency=}";;
    --*) ;; *) script="$a";;
  esac
done
echo "$dep" >> "$FAKE_LOG"
IFS=',' read -ra kv <<< "$exports"
for e in "${kv[@]}"; do [ "$e" = ALL ] || export "$e"; done
if [ -n "$wrap" ]; then bash -c "$wrap"; echo 2; exit 0; fi
hi="${array#*-}"
for k in $(seq "${array%-*}" "$hi"); do
  SLURM_ARRAY_TASK_ID=$k SLURM_ARRAY_TASK_COUNT=$hi bash "$script" >/dev/null 2>&1
done
echo 1
"#;
    let sbatch = write(&bin, "sbatch", fake.as_bytes());
    std::process::Command::new("chmod")
        .args(["+x", sbatch.to_str().unwrap()])
        .status()
        .unwrap();
    let out = dir.path().join("results");
    let log = dir.path().join("sbatch.log");
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap());
    let o = Command::new("bash")
        .args([
            &data("scripts/slurm/submit.sh"),
            "2",
            out.to_str().unwrap(),
            "--",
            "--seeds",
            "13000..13003",
        ])
        .env("PATH", path)
        .env("LFO", env!("CARGO_BIN_EXE_lfo"))
        .env("FAKE_LOG", &log)
        .output()
        .unwrap();
    assert_ok(&o);
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "1 2");
    // The merge waited for the array: it was submitted with afterok on the array's job id.
    let deps = std::fs::read_to_string(&log).unwrap();
    assert_eq!(deps.lines().collect::<Vec<_>>(), ["", "afterok:1"]);
    let merged = std::fs::read(out.join("eval.json")).unwrap();
    let whole = lfo(&["eval", "chain", "--seeds", "13000..13003", "--json"]);
    assert_eq!(merged, whole.stdout);
    assert!(out.join("shards/shard-1.json").exists() && out.join("shards/shard-2.json").exists());
}
