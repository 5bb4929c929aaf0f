//! `lfo eval caption` and the learned describer on the command line: K-fold figures, the
//! training export, and bad input.

use super::video_common::assert_ok;
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn lfo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("lfo runs")
}

fn dataset(dir: &Path, n: usize, seed: u64) -> String {
    let out = dir.join("ds");
    let o = lfo(&[
        "synth",
        "dataset",
        "--scene",
        "scenes/microwave",
        "--n",
        &n.to_string(),
        "--seed",
        &seed.to_string(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_ok(&o);
    out.to_string_lossy().into_owned()
}

#[test]
fn eval_caption_reports_every_describer_per_fold() {
    let tmp = tempfile::tempdir().unwrap();
    // Seed 11 is not the committed model's training data (seed 7).
    let ds = dataset(tmp.path(), 6, 11);
    let o = lfo(&[
        "eval",
        "caption",
        &ds,
        "--k",
        "3",
        "--model",
        "models/captioner.onnx",
        "--json",
    ]);
    assert_ok(&o);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["k"], 3);
    assert_eq!(v["demos"], 6);
    let rows = v["describers"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0]["describer"], "most frequent caption");
    assert_eq!(rows[1]["describer"], "kinematic");
    for r in rows {
        let folds = r["folds"].as_array().unwrap();
        assert_eq!(folds.len(), 3);
        for m in ["bleu4", "meteor", "rouge_l", "cider"] {
            let vals: Vec<f64> = folds.iter().map(|f| f[m].as_f64().unwrap()).collect();
            let mean = vals.iter().sum::<f64>() / 3.0;
            let var = vals.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0;
            assert!(
                (r[m]["mean"].as_f64().unwrap() - mean).abs() < 1e-12,
                "{m} mean"
            );
            assert!(
                (r[m]["variance"].as_f64().unwrap() - var).abs() < 1e-12,
                "{m} variance"
            );
        }
    }
    for m in ["bleu4", "meteor", "rouge_l", "cider"] {
        let learned = rows[2][m]["mean"].as_f64().unwrap();
        let baseline = rows[0][m]["mean"].as_f64().unwrap();
        assert!(
            learned > baseline,
            "{m}: learned {learned} vs most frequent {baseline}"
        );
    }
}

#[test]
fn export_writes_one_row_per_segment_with_its_fold() {
    let tmp = tempfile::tempdir().unwrap();
    let ds = dataset(tmp.path(), 4, 12);
    let file = tmp.path().join("features.jsonl");
    let o = lfo(&[
        "eval",
        "caption",
        &ds,
        "--k",
        "2",
        "--export",
        file.to_str().unwrap(),
    ]);
    assert_ok(&o);
    let text = std::fs::read_to_string(&file).unwrap();
    let mut lines = text.lines();
    let header: Value = serde_json::from_str(lines.next().unwrap()).unwrap();
    assert_eq!(header["format"], "lfo.caption-features.v1");
    assert_eq!(header["feature_kind"], "lfo.kinematic.v1");
    assert_eq!(header["dataset"]["seed"], 12);
    let dim = header["dim"].as_u64().unwrap() as usize;
    assert_eq!(dim, 25);
    let rows: Vec<Value> = lines.map(|l| serde_json::from_str(l).unwrap()).collect();
    assert!(rows.len() > 4 * 5, "{} rows", rows.len());
    let mut demos: Vec<String> = rows
        .iter()
        .map(|r| r["demo"].as_str().unwrap().to_string())
        .collect();
    demos.dedup();
    assert_eq!(demos.len(), 4);
    for r in &rows {
        let i = demos
            .iter()
            .position(|d| d == r["demo"].as_str().unwrap())
            .unwrap();
        assert_eq!(r["fold"].as_u64().unwrap() as usize, i % 2);
        let frames = r["frames"].as_u64().unwrap() as usize;
        assert_eq!(r["features"].as_array().unwrap().len(), frames * dim);
        assert!(!r["caption"].as_str().unwrap().is_empty());
    }
}

#[test]
fn bad_captioner_input_is_one_line_and_exit_code_2() {
    let demo = "scenes/microwave/demos/heat-cup.mcap";
    for args in [
        vec![
            "describe",
            demo,
            "--describer",
            "onnx",
            "--model",
            "/nonexistent/captioner.onnx",
        ],
        vec![
            "describe",
            demo,
            "--describer",
            "onnx",
            "--model",
            "README.md",
        ],
        vec!["eval", "caption", "scenes/microwave/demos", "--k", "1"],
    ] {
        let o = lfo(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(!err.contains("panicked"));
    }
    let o = lfo(&[
        "describe",
        demo,
        "--describer",
        "onnx",
        "--model",
        "/nonexistent/captioner.onnx",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/captioner.onnx"));
}

#[test]
fn run_with_the_learned_captioner_writes_its_descriptions() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run");
    let o = lfo(&[
        "run",
        "--describer",
        "onnx",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(matches!(o.status.code(), Some(0) | Some(1)), "{err}");
    let d: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("descriptions.json")).unwrap())
            .unwrap();
    let texts: Vec<&str> = d
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["text"].as_str().unwrap())
        .collect();
    assert!(texts.contains(&"open the microwave door"), "{texts:?}");
}
