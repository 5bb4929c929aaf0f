//! Word vectors: `lfo::language::embeddings::Embeddings::load` (format detection, word2vec
//! binary, word2vec/GloVe/fastText text, `.lfoemb`) on the input written twice, as `vectors.txt`
//! and as `vectors.bin` (detection takes a `.bin` extension as a hint for word2vec binary). Any
//! `Err` is accepted.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

static FILES: OnceLock<[PathBuf; 2]> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let files = FILES.get_or_init(|| {
        let dir = common::scratch_dir("embeddings");
        [dir.join("vectors.txt"), dir.join("vectors.bin")]
    });
    for path in files {
        common::write(path, data);
        let _ = lfo::language::embeddings::Embeddings::load(path);
    }
});
