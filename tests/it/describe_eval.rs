//! Caption metrics against the reference implementations' values on fixed examples
//! (pycocoevalcap's BLEU, ROUGE-L and CIDEr-D; NLTK's METEOR with exact matches), made by
//! `tools/captioner/reference_metrics.py`.

use lfo::describe::eval::{bleu, caption_words, meteor_single, score_captions};
use serde_json::Value;

fn fixture() -> Value {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/caption_metrics.json"
    );
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn close(a: f64, b: f64, what: &str) {
    let tol = 1e-9 * b.abs().max(1.0);
    assert!((a - b).abs() <= tol, "{what}: lfo {a} vs reference {b}");
}

#[test]
fn metrics_match_the_reference_implementations() {
    let f = fixture();
    let sets = f["sets"].as_object().unwrap();
    assert!(sets.len() >= 3);
    for (name, set) in sets {
        let pairs = set["pairs"].as_array().unwrap();
        let hyps: Vec<String> = pairs
            .iter()
            .map(|p| p["hypothesis"].as_str().unwrap().to_string())
            .collect();
        let refs: Vec<Vec<String>> = pairs
            .iter()
            .map(|p| {
                p["references"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|r| r.as_str().unwrap().to_string())
                    .collect()
            })
            .collect();
        let want = &set["scores"];
        let s = score_captions(&hyps, &refs);
        let hw: Vec<Vec<String>> = hyps.iter().map(|h| caption_words(h)).collect();
        let rw: Vec<Vec<Vec<String>>> = refs
            .iter()
            .map(|rs| rs.iter().map(|r| caption_words(r)).collect())
            .collect();
        let b = bleu(&hw, &rw);
        for (n, v) in b.iter().enumerate() {
            close(
                *v,
                want["bleu"][n].as_f64().unwrap(),
                &format!("{name} BLEU-{}", n + 1),
            );
        }
        close(
            s.bleu4,
            want["bleu"][3].as_f64().unwrap(),
            &format!("{name} BLEU-4"),
        );
        close(
            s.rouge_l,
            want["rouge_l"].as_f64().unwrap(),
            &format!("{name} ROUGE-L"),
        );
        close(
            s.cider,
            want["cider"].as_f64().unwrap(),
            &format!("{name} CIDEr"),
        );
        close(
            s.meteor,
            want["meteor"].as_f64().unwrap(),
            &format!("{name} METEOR"),
        );
        for (i, m) in want["meteor_each"].as_array().unwrap().iter().enumerate() {
            let best = rw[i]
                .iter()
                .map(|r| meteor_single(&hw[i], r))
                .fold(0.0, f64::max);
            close(
                best,
                m.as_f64().unwrap(),
                &format!("{name} METEOR of caption {i}"),
            );
        }
    }
}

#[test]
fn a_better_caption_set_scores_higher_on_every_metric() {
    let refs: Vec<Vec<String>> = ["open the microwave door", "take the cup from the table"]
        .iter()
        .map(|s| vec![s.to_string()])
        .collect();
    let good = score_captions(
        &["open the microwave door".into(), "take the cup".into()],
        &refs,
    );
    let bad = score_captions(&["nothing".into(), "nothing".into()], &refs);
    for (g, b) in good.values().iter().zip(bad.values()) {
        assert!(g > &b, "{good:?} vs {bad:?}");
    }
}
