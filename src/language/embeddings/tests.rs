use super::*;
use std::io::Write;

fn file(bytes: &[u8], name: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join(name);
    std::fs::File::create(&p).unwrap().write_all(bytes).unwrap();
    (dir, p)
}

fn w2v_binary(items: &[(&str, [f32; 3])], count: usize) -> Vec<u8> {
    let mut b = format!("{count} 3\n").into_bytes();
    for (w, v) in items {
        b.extend_from_slice(w.as_bytes());
        b.push(b' ');
        for x in v {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b.push(b'\n');
    }
    b
}

const ITEMS: [(&str, [f32; 3]); 3] = [
    ("cup", [1.0, 0.0, -0.5]),
    ("door", [0.25, 2.0, 0.0]),
    ("open", [-1.0, 1.5, 3.0]),
];

fn check_items(e: &Embeddings) {
    assert_eq!(e.dim(), 3);
    assert_eq!(e.len(), 3);
    for (w, v) in ITEMS {
        assert_eq!(e.get(w).unwrap(), v);
    }
    assert!(e.get("table").is_none());
}

#[test]
fn embedded_vectors_parse_and_are_glove() {
    let e = Embeddings::embedded();
    assert_eq!((e.len(), e.dim()), (40_000, 50));
    assert_eq!(&e.words()[..3], ["the", "of", "to"]);
    // GloVe 6B 50d "the" starts 0.418 0.24968 -0.41242; int8 quantisation keeps it
    // within half a quantisation step (max|v| / 254).
    let the = e.get("the").unwrap();
    let step = the.iter().fold(0f32, |m, x| m.max(x.abs())) / 127.0;
    for (x, want) in the.iter().zip([0.418f32, 0.24968, -0.41242]) {
        assert!((x - want).abs() <= step / 2.0 + 1e-6, "{x} vs {want}");
    }
    assert!(e.contains("microwave") && e.contains("cup") && e.contains("door"));
}

#[test]
fn reads_word2vec_binary() {
    let (_d, p) = file(&w2v_binary(&ITEMS, 3), "v.bin");
    check_items(&Embeddings::load(&p).unwrap());
    // Detected without the extension too.
    let (_d, p) = file(&w2v_binary(&ITEMS, 3), "vectors");
    check_items(&Embeddings::load(&p).unwrap());
    let e = Embeddings::load_as(&p, EmbeddingFormat::Word2vecBinary, Some(2)).unwrap();
    assert_eq!(e.len(), 2);
}

#[test]
fn reads_text_with_and_without_header() {
    let body = "cup 1 0 -0.5\ndoor 0.25 2 0\nopen -1 1.5 3e0\n";
    let (_d, p) = file(body.as_bytes(), "glove.txt");
    check_items(&Embeddings::load(&p).unwrap());
    let (_d, p) = file(format!("3 3\n{body}").as_bytes(), "wiki.vec");
    check_items(&Embeddings::load(&p).unwrap());
    // fastText writes a trailing space; CRLF line ends are accepted too.
    let (_d, p) = file(
        b"3 3 \r\ncup 1 0 -0.5 \r\ndoor 0.25 2 0 \r\nopen -1 1.5 3 \r\n",
        "crlf.vec",
    );
    check_items(&Embeddings::load(&p).unwrap());
    let (_d, p) = file(
        "\u{feff}cup 1 0 -0.5\ndoor 0.25 2 0\nopen -1 1.5 3\n".as_bytes(),
        "bom.txt",
    );
    check_items(&Embeddings::load(&p).unwrap());
    let (_d, p) = file(b"cup 1 1 1\nat name@example.com 1 2 3\n", "spaces.txt");
    let e = Embeddings::load(&p).unwrap();
    assert_eq!(e.get("at name@example.com").unwrap(), [1.0, 2.0, 3.0]);
}

#[test]
fn truncated_binary_names_the_vector() {
    let mut b = w2v_binary(&ITEMS, 3);
    b.truncate(b.len() - 6);
    let (_d, p) = file(&b, "v.bin");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.contains("v.bin") && msg.contains("truncated") && msg.contains("vector 3 of 3"),
        "{msg}"
    );
    // Header promising more vectors than there are.
    let (_d, p) = file(&w2v_binary(&ITEMS, 5), "v.bin");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.contains("truncated") && msg.contains("vector 4 of 5"),
        "{msg}"
    );
}

#[test]
fn truncated_text_with_header() {
    let (_d, p) = file(b"4 3\ncup 1 0 -0.5\ndoor 0.25 2 0\n", "v.vec");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.contains("v.vec") && msg.contains("truncated") && msg.contains("promises 4"),
        "{msg}"
    );
}

#[test]
fn wrong_dimension_names_the_line() {
    let (_d, p) = file(b"cup 1 0 -0.5\ndoor 0.25 2\nopen -1 1.5 3\n", "g.txt");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert_eq!(
        msg,
        format!(
            "{}: line 2 ('door') has 2 components, expected 3",
            p.display()
        )
    );
    let (_d, p) = file(b"2 4\ncup 1 0 -0.5\ndoor 0.25 2 0\n", "h.vec");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.ends_with("line 2 ('cup') has 3 components, expected 4"),
        "{msg}"
    );
    let (_d, p) = file(b"3 3\ncup 1 0 -0.5\ndoor 0.25 2 0 7\n", "g.vec");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.ends_with("line 3 ('door') has 4 components, expected 3"),
        "{msg}"
    );
}

#[test]
fn nan_is_rejected() {
    let (_d, p) = file(b"cup 1 0 -0.5\ndoor 0.25 nan 0\n", "g.txt");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.contains("line 2") && msg.contains("'door'") && msg.contains("not a finite number"),
        "{msg}"
    );
    let mut items = ITEMS;
    items[1].1[2] = f32::NAN;
    let (_d, p) = file(&w2v_binary(&items, 3), "v.bin");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.contains("vector 2") && msg.contains("'door'") && msg.contains("component 2"),
        "{msg}"
    );
    let (_d, p) = file(b"cup 1 inf 0\n", "g.txt");
    assert!(Embeddings::load(&p)
        .unwrap_err()
        .to_string()
        .contains("not a finite number"));
}

#[test]
fn non_utf8_is_rejected() {
    let (_d, p) = file(b"cup 1 0 -0.5\ndo\xffor 0.25 2 0\n", "g.txt");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.contains("line 2") && msg.contains("not valid UTF-8"),
        "{msg}"
    );
    let mut b = w2v_binary(&ITEMS, 3);
    let at = b.iter().position(|&c| c == b'd').unwrap();
    b[at + 1] = 0xfe;
    let (_d, p) = file(&b, "v.bin");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(
        msg.contains("vector 2") && msg.contains("not valid UTF-8"),
        "{msg}"
    );
}

#[test]
fn empty_and_garbage_files() {
    let (_d, p) = file(b"", "e.txt");
    assert!(Embeddings::load(&p)
        .unwrap_err()
        .to_string()
        .contains("no word vectors"));
    let (_d, p) = file(b"\n\n", "e.txt");
    assert!(Embeddings::load(&p)
        .unwrap_err()
        .to_string()
        .contains("no word vectors"));
    let (_d, p) = file(b"3 4000000000\ncup ", "v.bin");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(msg.contains("bad header: dimension 4000000000"), "{msg}");
    let (_d, p) = file(b"hello world\n", "v.bin");
    let msg = Embeddings::load(&p).unwrap_err().to_string();
    assert!(msg.contains("bad header"), "{msg}");
    let missing = Path::new("/nonexistent/vectors.bin");
    let msg = Embeddings::load(missing).unwrap_err().to_string();
    assert!(msg.starts_with("/nonexistent/vectors.bin: "), "{msg}");
    let (_d, p) = file(b"LFOEMB01\x05\0\0\0\x02\0\0\0", "x.lfoemb");
    assert!(Embeddings::load(&p)
        .unwrap_err()
        .to_string()
        .contains("truncated"));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(200))]
    /// Arbitrary bytes, bare or behind each format's opening, give an error or vectors,
    /// never a panic.
    #[test]
    fn arbitrary_bytes_never_panic(
        body in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..300),
        prefix in 0usize..4,
    ) {
        let mut bytes = [&b""[..], b"LFOEMB01", b"3 3\n", b"2 2\ncup 1 "][prefix].to_vec();
        bytes.extend_from_slice(&body);
        let (_d, p) = file(&bytes, "fuzz.bin");
        for f in [EmbeddingFormat::Auto, EmbeddingFormat::Word2vecBinary, EmbeddingFormat::Text, EmbeddingFormat::Lfoemb] {
            if let Ok(e) = Embeddings::load_as(&p, f, None) {
                proptest::prop_assert!(!e.is_empty() && e.dim() > 0);
            }
        }
    }
}

#[test]
fn duplicate_words_keep_the_first_vector() {
    let (_d, p) = file(b"cup 1 2 3\ncup 4 5 6\n", "g.txt");
    let e = Embeddings::load(&p).unwrap();
    assert_eq!(
        (e.len(), e.get("cup").unwrap()),
        (1, &[1.0f32, 2.0, 3.0][..])
    );
}

#[test]
fn from_vectors_checks_its_input() {
    assert!(Embeddings::from_vectors(2, "t", [("a", vec![1.0])]).is_err());
    assert!(Embeddings::from_vectors(2, "t", [("a", vec![1.0, f32::NAN])]).is_err());
    assert!(Embeddings::from_vectors(2, "t", Vec::<(String, Vec<f32>)>::new()).is_err());
    let e = Embeddings::from_vectors(2, "t", [("a", vec![3.0, 4.0])]).unwrap();
    assert_eq!(e.max_norm(), 5.0);
}
