//! Word Mover's Distance against gensim 4.4 (`tests/fixtures/wmd_gensim.json`, written by
//! `tools/embeddings/gensim_fixture.py` on the same dequantised vectors lfo embeds).

use lfo::language::{Embeddings, Tokenizer, Wmd, WmdOptions};
use serde::Deserialize;

#[derive(Deserialize)]
struct Fixture {
    gensim: String,
    pairs: Vec<Pair>,
}

#[derive(Deserialize)]
struct Pair {
    a: String,
    b: String,
    tokens_a: Vec<String>,
    tokens_b: Vec<String>,
    norm_true: f64,
    norm_false: f64,
}

fn fixture() -> Fixture {
    let text = include_str!("../fixtures/wmd_gensim.json");
    serde_json::from_str(text).expect("fixture parses")
}

#[test]
fn tokenizer_agrees_with_the_fixture_script() {
    let t = Tokenizer::default();
    for p in fixture().pairs {
        assert_eq!(t.tokenize(&p.a), p.tokens_a, "{}", p.a);
        assert_eq!(t.tokenize(&p.b), p.tokens_b, "{}", p.b);
    }
}

#[test]
fn wmd_agrees_with_gensim_to_1e_4() {
    let f = fixture();
    assert_eq!(f.gensim, "4.4.0");
    assert!(f.pairs.len() > 50);
    for (normalize, pick) in [(true, 0), (false, 1)] {
        let w = Wmd::new(
            Embeddings::embedded(),
            Tokenizer::default(),
            WmdOptions {
                normalize,
                no_words_distance: None,
            },
        );
        let mut worst = 0f64;
        for p in &f.pairs {
            let want = [p.norm_true, p.norm_false][pick];
            let got = w.sentence_distance(&p.a, &p.b);
            assert!(
                (got - want).abs() < 1e-4,
                "norm={normalize}: {:?} / {:?}: lfo {got}, gensim {want}",
                p.a,
                p.b
            );
            worst = worst.max((got - want).abs());
            // The relaxed bound stays below the exact distance.
            let (da, db) = (w.document(&p.a), w.document(&p.b));
            assert!(w.relaxed(&da, &db) <= got + 1e-12);
        }
        eprintln!("norm={normalize}: largest difference from gensim {worst:.2e}");
    }
}

/// Files written by gensim's `save_word2vec_format` (tools/embeddings/gensim_formats.py) from
/// the first 100 embedded words: every loader must give back exactly the embedded vectors.
#[test]
fn loaders_read_what_gensim_writes() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures");
    let embedded = Embeddings::embedded();
    for name in ["gensim-100.bin", "gensim-100.txt", "glove-100.txt"] {
        let e = Embeddings::load(&dir.join(name)).unwrap_or_else(|err| panic!("{err}"));
        assert_eq!((e.len(), e.dim()), (100, 50), "{name}");
        assert_eq!(e.words(), &embedded.words()[..100], "{name}");
        for w in e.words() {
            assert_eq!(e.get(w), embedded.get(w), "{name}: {w}");
        }
    }
    // The limit keeps the first (most frequent) words.
    let e = Embeddings::load_as(
        &dir.join("gensim-100.bin"),
        lfo::language::EmbeddingFormat::Auto,
        Some(10),
    )
    .unwrap();
    assert_eq!(e.words(), &embedded.words()[..10]);
}
