//! The learned captioner through ONNX: the committed model on tract and on ONNX Runtime,
//! the model contract's errors, and captions that beat the most-frequent-caption baseline
//! on held-out synthetic demonstrations.
//!
//! ort takes one backend per process: this test process uses tract, and the comparison with
//! ONNX Runtime runs `lfo` in child processes. The ONNX Runtime test needs the library from
//! PyPI's onnxruntime wheel (`tools/requirements-test.txt`); without it the test is skipped
//! with a note, unless `LFO_REQUIRE_ORT=1` (set by `.ci/run`).

use super::video_common::assert_ok;
use lfo::chain::scene_for;
use lfo::describe::eval::{most_frequent, score_captions};
use lfo::describe::onnx::{find_onnxruntime, OnnxError};
use lfo::describe::{hand_path_world, Backend, Describer, OnnxDescriber};
use lfo::matching::eval::captions_for_segments;
use lfo::split::{split_velocity, VelocityParams};
use prost::Message;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn model() -> PathBuf {
    root().join("models/captioner.onnx")
}

fn load_tract(p: &Path) -> Result<OnnxDescriber, OnnxError> {
    OnnxDescriber::load(p, &Backend::Tract)
}

/// A copy of the committed model in a temporary folder, edited, with or without vocabulary.
fn edited(
    edit: impl FnOnce(&mut tract_onnx::pb::ModelProto),
    vocab: Option<&str>,
) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(model()).unwrap();
    let mut m = tract_onnx::pb::ModelProto::decode(bytes.as_slice()).unwrap();
    edit(&mut m);
    let p = dir.path().join("captioner.onnx");
    std::fs::write(&p, m.encode_to_vec()).unwrap();
    if let Some(v) = vocab {
        std::fs::write(dir.path().join("captioner.vocab.txt"), v).unwrap();
    }
    (dir, p)
}

fn committed_vocab() -> String {
    std::fs::read_to_string(root().join("models/captioner.vocab.txt")).unwrap()
}

#[test]
fn the_committed_model_describes_a_demonstration_on_tract() {
    let m = load_tract(&model()).unwrap();
    assert_eq!(m.spec.dim(), 25, "13 + 4 x 2 grasps + 2 x 2 surfaces");
    let demo = lfo::demo::load(&root().join("scenes/microwave/demos/heat-cup.mcap")).unwrap();
    let scene = scene_for(&demo, &root().join("scenes/microwave")).unwrap();
    let segs = split_velocity(&demo, &VelocityParams::default()).unwrap();
    let path = hand_path_world(&demo, &scene).unwrap();
    let d = m.describe(&path, &segs.segments, &scene).unwrap();
    assert_eq!(d.len(), segs.segments.len());
    let vocab = &m.vocabulary.tokens;
    for x in &d {
        assert!(!x.text.is_empty());
        for w in x.text.split(' ') {
            assert!(vocab.iter().any(|v| v == w), "{w} is not in the vocabulary");
        }
    }
    // The heat-cup demonstration opens the door, puts the cup in and closes it: the captions
    // say so, and the grammar reads an event from each.
    let texts: Vec<&str> = d.iter().map(|x| x.text.as_str()).collect();
    for want in [
        "open the microwave door",
        "put the cup in the microwave",
        "close the microwave door",
    ] {
        assert!(texts.contains(&want), "no '{want}' in {texts:?}");
    }
    let kinds: Vec<String> = d
        .iter()
        .filter_map(|x| x.event.as_ref())
        .map(|e| {
            serde_json::to_value(e).unwrap()["kind"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    for want in ["open", "take", "put", "close"] {
        assert!(
            kinds.iter().any(|k| k == want),
            "no {want} event in {kinds:?}"
        );
    }
    // Same input, same captions.
    let again = m.describe(&path, &segs.segments, &scene).unwrap();
    assert_eq!(again, d);
}

fn lfo_describe(demo: &Path, backend: &str) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(root())
        .args([
            "describe",
            "--json",
            "--describer",
            "onnx",
            "--backend",
            backend,
        ])
        .arg(demo)
        .output()
        .unwrap()
}

#[test]
fn tract_and_onnxruntime_give_the_same_captions() {
    if find_onnxruntime().is_none() {
        assert!(
            std::env::var("LFO_REQUIRE_ORT").as_deref() != Ok("1"),
            "LFO_REQUIRE_ORT=1 but ONNX Runtime's library was not found (pip install -r tools/requirements-test.txt)"
        );
        eprintln!("note: skipped: ONNX Runtime's library not found (pip install onnxruntime==1.31.1, or set ORT_DYLIB_PATH)");
        return;
    }
    let demos = root().join("scenes/microwave/demos");
    let mut compared = 0;
    for name in [
        "heat-cup.mcap",
        "heat-cup-pause.mcap",
        "move-cup.mcap",
        "open-close.mcap",
    ] {
        let t = lfo_describe(&demos.join(name), "tract");
        let o = lfo_describe(&demos.join(name), "onnxruntime");
        assert_ok(&t);
        assert_ok(&o);
        let parse = |b: &[u8]| -> Vec<String> {
            let v: serde_json::Value = serde_json::from_slice(b).unwrap();
            v.as_array()
                .unwrap()
                .iter()
                .map(|d| d["text"].as_str().unwrap().to_string())
                .collect()
        };
        let (a, b) = (parse(&t.stdout), parse(&o.stdout));
        assert!(!a.is_empty());
        assert_eq!(a, b, "{name}: tract and onnxruntime differ");
        compared += a.len();
    }
    assert!(compared > 20);
}

#[test]
fn an_unloadable_onnxruntime_is_a_clear_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(root())
        .args([
            "describe",
            "scenes/microwave/demos/heat-cup.mcap",
            "--describer",
            "onnx",
        ])
        .args([
            "--backend",
            "onnxruntime",
            "--ort-library",
            "/nonexistent/libonnxruntime.so",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("/nonexistent/libonnxruntime.so") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn a_wrong_input_rank_is_a_contract_error() {
    let (_d, p) = edited(
        |m| {
            let g = m.graph.as_mut().unwrap();
            let f = g.input.iter_mut().find(|i| i.name == "features").unwrap();
            if let Some(tract_onnx::pb::type_proto::Value::TensorType(t)) =
                f.r#type.as_mut().unwrap().value.as_mut()
            {
                t.shape.as_mut().unwrap().dim.remove(0);
            }
        },
        Some(&committed_vocab()),
    );
    let e = load_tract(&p).unwrap_err();
    assert!(matches!(e, OnnxError::Contract { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("'features' has rank 2") && msg.contains("rank 3"),
        "{msg}"
    );
}

#[test]
fn a_missing_vocabulary_is_an_error() {
    let (_d, p) = edited(|_| {}, None);
    let e = load_tract(&p).unwrap_err();
    assert!(matches!(e, OnnxError::Vocabulary { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("captioner.vocab.txt") && msg.contains("cannot read"),
        "{msg}"
    );
}

#[test]
fn a_vocabulary_of_the_wrong_size_is_an_error() {
    let mut v = committed_vocab();
    v.push_str("extra\n");
    let n = v.lines().count();
    let (_d, p) = edited(|_| {}, Some(&v));
    let e = load_tract(&p).unwrap_err();
    assert!(matches!(e, OnnxError::Vocabulary { .. }), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains(&format!("{n} tokens")) && msg.contains(&format!("{}", n - 1)),
        "{msg}"
    );
}

#[test]
fn a_model_without_a_feature_kind_is_refused() {
    let (_d, p) = edited(
        |m| m.metadata_props.retain(|p| p.key != "lfo.feature_kind"),
        Some(&committed_vocab()),
    );
    let e = load_tract(&p).unwrap_err();
    assert!(e.to_string().contains("lfo.feature_kind"), "{e}");
    let (_d, p) = edited(
        |m| {
            for p in &mut m.metadata_props {
                if p.key == "lfo.feature_kind" {
                    p.value = "mart.appearance_flow".into();
                }
            }
        },
        Some(&committed_vocab()),
    );
    let e = load_tract(&p).unwrap_err();
    assert!(e.to_string().contains("mart.appearance_flow"), "{e}");
}

#[test]
fn the_learned_captioner_beats_the_most_frequent_caption_on_held_out_demos() {
    // Dataset seed 11: the committed model was trained on seed 7 (models/captioner.json).
    let base = lfo::scene::Scene::load(&root().join("scenes/microwave")).unwrap();
    let m = load_tract(&model()).unwrap();
    let (mut hyps, mut refs) = (Vec::new(), Vec::new());
    for i in 0..12 {
        let (_, demo) = lfo::synth::dataset::generate_one(&base, 11, i).unwrap();
        let scene = scene_for(&demo, &root().join("scenes/microwave")).unwrap();
        let segs = split_velocity(&demo, &VelocityParams::default())
            .unwrap()
            .segments;
        let path = hand_path_world(&demo, &scene).unwrap();
        let gt = demo.truth.as_ref().unwrap();
        refs.extend(captions_for_segments(&gt.sections, &segs));
        hyps.extend(
            m.describe(&path, &segs, &scene)
                .unwrap()
                .into_iter()
                .map(|d| d.text),
        );
    }
    let wrapped: Vec<Vec<String>> = refs.iter().map(|r| vec![r.clone()]).collect();
    let learned = score_captions(&hyps, &wrapped);
    // The baseline knows the most frequent caption of these very demonstrations.
    let top = most_frequent(&refs).unwrap();
    let baseline = score_captions(&vec![top; refs.len()], &wrapped);
    for (name, (l, b)) in lfo::describe::eval::CaptionScores::NAMES
        .iter()
        .zip(learned.values().iter().zip(baseline.values()))
    {
        assert!(*l > b, "{name}: learned {l:.3} <= baseline {b:.3}");
    }
}
