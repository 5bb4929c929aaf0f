//! Word vectors: the formats people have, and an embedded default that needs no download.
//!
//! - word2vec binary (the `GoogleNews-vectors-negative300.bin` layout the paper used): a
//!   header line `COUNT DIM`, then per word its UTF-8 bytes, a space, and `DIM` little-endian
//!   `f32`s (newlines between records are skipped, as word2vec and gensim do);
//! - text (word2vec `.txt`, fastText `.vec`, GloVe `.txt`): one word and its `DIM` numbers a
//!   line, separated by spaces, with or without the `COUNT DIM` header line (GloVe has none);
//!   a word containing spaces (a few in GloVe 840B) is read as everything before the last
//!   `DIM` numbers;
//! - `.lfoemb`, lfo's compact format (int8 components with one `f32` scale per vector; see
//!   `tools/embeddings/lfoemb.py`), in which the default vectors are embedded: the 40,000 most
//!   frequent alphabetic words of GloVe 6B 50d ([`Embeddings::embedded`]).
//!
//! Every defect of a file is an [`EmbeddingError`] naming the file and where in it the problem
//! is (line, or vector and byte offset): truncation, a line with the wrong number of
//! components, NaN or infinite components, words that are not UTF-8. When a word appears
//! twice, its first vector is kept (as gensim does).

use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The embedded default vectors (GloVe 6B 50d, 40k words, int8-quantised).
const EMBEDDED: &[u8] = include_bytes!("../../data/embeddings/glove-6b-50d-40k.lfoemb");
/// Name under which the embedded vectors report themselves.
pub const EMBEDDED_NAME: &str = "embedded GloVe 6B 50d (40,000 words)";
const LFOEMB_MAGIC: &[u8; 8] = b"LFOEMB01";
/// The largest number of dimensions accepted (published vectors have 25 to 1,000); a larger
/// header is taken for a damaged file rather than allocated.
pub const MAX_DIM: usize = 65_536;

/// The file formats [`Embeddings::load_as`] reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum EmbeddingFormat {
    /// Detect from the contents (and a `.bin` extension for word2vec binary).
    #[default]
    Auto,
    /// word2vec binary (GoogleNews layout).
    Word2vecBinary,
    /// word2vec / GloVe / fastText text, with or without a header line.
    Text,
    /// lfo's compact quantised format.
    Lfoemb,
}

/// What is wrong with a word-vector file; each names the file and the place in it.
#[derive(Debug, thiserror::Error)]
pub enum EmbeddingError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is empty or holds no vectors.
    #[error("{path}: no word vectors in the file")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The header line is malformed.
    #[error("{path}: bad header: {message}")]
    Header {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The file ends before the vectors its header promises.
    #[error("{path}: truncated: the header promises {expected} vectors, the file ends {at}")]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Vectors promised.
        expected: usize,
        /// Where it ends (which vector, which byte).
        at: String,
    },
    /// A line has the wrong number of components.
    #[error("{path}: line {line} ('{word}') has {found} components, expected {expected}")]
    Dimension {
        /// The file.
        path: PathBuf,
        /// Line number, from 1.
        line: usize,
        /// The word on that line.
        word: String,
        /// Components expected.
        expected: usize,
        /// Components found.
        found: usize,
    },
    /// A component is not a finite number.
    #[error("{path}: {at}: component {component} of '{word}' is not a finite number ({value})")]
    NotFinite {
        /// The file.
        path: PathBuf,
        /// Line or vector and byte.
        at: String,
        /// The word.
        word: String,
        /// Component index, from 0.
        component: usize,
        /// The offending text or value.
        value: String,
    },
    /// A word is not valid UTF-8.
    #[error("{path}: {at}: not valid UTF-8 (byte {byte} of the word)")]
    NotUtf8 {
        /// The file.
        path: PathBuf,
        /// Line or vector and byte.
        at: String,
        /// Offset of the first invalid byte within the word or line.
        byte: usize,
    },
    /// Any other malformation.
    #[error("{path}: {at}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// Line or vector and byte.
        at: String,
        /// What is wrong.
        message: String,
    },
}

/// A vocabulary of words with one vector each.
#[derive(Clone, Debug)]
pub struct Embeddings {
    dim: usize,
    words: Vec<String>,
    index: HashMap<String, u32>,
    data: Vec<f32>,
    max_norm: f64,
    name: String,
}

impl Embeddings {
    /// The embedded default vectors (parsed once, on first use).
    pub fn embedded() -> &'static Embeddings {
        static CELL: OnceLock<Embeddings> = OnceLock::new();
        CELL.get_or_init(|| {
            // Invariant: the embedded file is part of the build and a unit test reads it.
            #[allow(clippy::expect_used)]
            read_lfoemb(EMBEDDED, Path::new(EMBEDDED_NAME))
                .expect("the embedded word vectors are well-formed")
        })
    }

    /// Builds a vocabulary from words and their vectors (all of length `dim`). A repeated
    /// word keeps its first vector.
    pub fn from_vectors<I, S>(
        dim: usize,
        name: &str,
        items: I,
    ) -> Result<Embeddings, EmbeddingError>
    where
        I: IntoIterator<Item = (S, Vec<f32>)>,
        S: Into<String>,
    {
        let mut e = Embeddings::empty(dim, name);
        for (n, (w, v)) in items.into_iter().enumerate() {
            let w = w.into();
            if v.len() != dim {
                return Err(EmbeddingError::Dimension {
                    path: name.into(),
                    line: n + 1,
                    word: w,
                    expected: dim,
                    found: v.len(),
                });
            }
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                return Err(EmbeddingError::NotFinite {
                    path: name.into(),
                    at: format!("vector {}", n + 1),
                    word: w,
                    component: k,
                    value: v[k].to_string(),
                });
            }
            e.push(w, &v);
        }
        if e.is_empty() {
            return Err(EmbeddingError::Empty { path: name.into() });
        }
        Ok(e)
    }

    /// Loads a vector file, detecting its format.
    pub fn load(path: &Path) -> Result<Embeddings, EmbeddingError> {
        Embeddings::load_as(path, EmbeddingFormat::Auto, None)
    }

    /// Loads a vector file in the given format, keeping at most `limit` vectors (the first
    /// ones, which in the published files are the most frequent words).
    pub fn load_as(
        path: &Path,
        format: EmbeddingFormat,
        limit: Option<usize>,
    ) -> Result<Embeddings, EmbeddingError> {
        let io = |source| EmbeddingError::Io {
            path: path.to_owned(),
            source,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let mut r = BufReader::with_capacity(1 << 20, file);
        let format = match format {
            EmbeddingFormat::Auto => detect(path, &mut r)?,
            f => f,
        };
        let limit = limit.unwrap_or(usize::MAX);
        match format {
            EmbeddingFormat::Lfoemb => {
                let mut bytes = Vec::new();
                r.read_to_end(&mut bytes).map_err(io)?;
                let mut e = read_lfoemb(&bytes, path)?;
                e.truncate(limit);
                Ok(e)
            }
            EmbeddingFormat::Word2vecBinary => read_word2vec_binary(&mut r, path, limit),
            EmbeddingFormat::Text | EmbeddingFormat::Auto => read_text(&mut r, path, limit),
        }
    }

    fn empty(dim: usize, name: &str) -> Embeddings {
        Embeddings {
            dim,
            words: Vec::new(),
            index: HashMap::new(),
            data: Vec::new(),
            max_norm: 0.0,
            name: name.to_owned(),
        }
    }

    fn push(&mut self, word: String, v: &[f32]) {
        if self.index.contains_key(&word) {
            return;
        }
        let norm = v.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>().sqrt();
        self.max_norm = self.max_norm.max(norm);
        self.index.insert(word.clone(), self.words.len() as u32);
        self.words.push(word);
        self.data.extend_from_slice(v);
    }

    fn truncate(&mut self, n: usize) {
        if n >= self.words.len() {
            return;
        }
        for w in self.words.drain(n..) {
            self.index.remove(&w);
        }
        self.data.truncate(n * self.dim);
        self.max_norm = self
            .data
            .chunks_exact(self.dim)
            .map(|v| v.iter().map(|&x| f64::from(x).powi(2)).sum::<f64>().sqrt())
            .fold(0.0, f64::max);
    }

    /// Number of dimensions of every vector.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of words.
    pub fn len(&self) -> usize {
        self.words.len()
    }

    /// True when there are no words.
    pub fn is_empty(&self) -> bool {
        self.words.is_empty()
    }

    /// The file (or name) the vectors came from.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The words in file order.
    pub fn words(&self) -> &[String] {
        &self.words
    }

    /// The largest Euclidean norm of any vector.
    pub fn max_norm(&self) -> f64 {
        self.max_norm
    }

    /// True when `word` has a vector.
    pub fn contains(&self, word: &str) -> bool {
        self.index.contains_key(word)
    }

    /// The row of `word` (its position in file order), if known.
    pub fn id(&self, word: &str) -> Option<usize> {
        self.index.get(word).map(|&i| i as usize)
    }

    /// The vector of `word`, if known.
    pub fn get(&self, word: &str) -> Option<&[f32]> {
        self.index.get(word).map(|&i| self.vector(i as usize))
    }

    /// The vector of the `i`-th word.
    pub fn vector(&self, i: usize) -> &[f32] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }
}

/// Picks the format of a file from its first bytes (and a `.bin` extension).
fn detect(
    path: &Path,
    r: &mut BufReader<std::fs::File>,
) -> Result<EmbeddingFormat, EmbeddingError> {
    let head = r.fill_buf().map_err(|source| EmbeddingError::Io {
        path: path.to_owned(),
        source,
    })?;
    if head.is_empty() {
        return Err(EmbeddingError::Empty {
            path: path.to_owned(),
        });
    }
    if head.starts_with(LFOEMB_MAGIC) {
        return Ok(EmbeddingFormat::Lfoemb);
    }
    let ext_bin = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("bin"));
    // A header line followed by bytes that do not form a text line of numbers is binary.
    let first_end = head.iter().position(|&b| b == b'\n');
    if let Some(end) = first_end {
        if std::str::from_utf8(&head[..end])
            .ok()
            .and_then(parse_header)
            .is_some()
        {
            let rest = &head[end + 1..];
            let line_end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
            let looks_text = std::str::from_utf8(&rest[..line_end])
                .ok()
                .map(|l| {
                    // A word and numbers, however many: a wrong count is reported by the
                    // text reader, with its line.
                    let toks: Vec<&str> = l.split_ascii_whitespace().collect();
                    toks.len() >= 2 && toks[1..].iter().all(|t| t.parse::<f32>().is_ok())
                })
                .unwrap_or(false);
            if !looks_text {
                return Ok(EmbeddingFormat::Word2vecBinary);
            }
            return Ok(EmbeddingFormat::Text);
        }
    }
    if ext_bin {
        return Ok(EmbeddingFormat::Word2vecBinary);
    }
    Ok(EmbeddingFormat::Text)
}

/// Parses a `COUNT DIM` header line.
fn parse_header(line: &str) -> Option<(usize, usize)> {
    let mut it = line.split_ascii_whitespace();
    let count = it.next()?.parse::<usize>().ok()?;
    let dim = it.next()?.parse::<usize>().ok()?;
    if it.next().is_some() {
        return None;
    }
    Some((count, dim))
}

fn read_lfoemb(bytes: &[u8], path: &Path) -> Result<Embeddings, EmbeddingError> {
    let fmt = |at: usize, message: &str| EmbeddingError::Format {
        path: path.to_owned(),
        at: format!("byte {at}"),
        message: message.to_owned(),
    };
    if bytes.len() < 16 || &bytes[..8] != LFOEMB_MAGIC {
        return Err(fmt(0, "not an lfoemb file (no LFOEMB01 magic)"));
    }
    let u32_at =
        |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let count = u32_at(8) as usize;
    let dim = u32_at(12) as usize;
    if dim == 0 || dim > MAX_DIM {
        return Err(fmt(
            12,
            &format!("dimension {dim} (expected 1 to {MAX_DIM})"),
        ));
    }
    let scales_at = 16;
    let q_at = scales_at + 4 * count;
    let words_at = q_at + count * dim;
    if bytes.len() < words_at {
        return Err(EmbeddingError::Truncated {
            path: path.to_owned(),
            expected: count,
            at: format!("at byte {} before the vectors end", bytes.len()),
        });
    }
    let mut e = Embeddings::empty(dim, &path.display().to_string());
    e.data.reserve(count * dim);
    let mut off = words_at;
    let mut v = vec![0f32; dim];
    for i in 0..count {
        let Some(&n) = bytes.get(off) else {
            return Err(EmbeddingError::Truncated {
                path: path.to_owned(),
                expected: count,
                at: format!("after {i} words (byte {off})"),
            });
        };
        let n = n as usize;
        let Some(wb) = bytes.get(off + 1..off + 1 + n) else {
            return Err(EmbeddingError::Truncated {
                path: path.to_owned(),
                expected: count,
                at: format!("inside word {} (byte {off})", i + 1),
            });
        };
        let word = std::str::from_utf8(wb).map_err(|err| EmbeddingError::NotUtf8 {
            path: path.to_owned(),
            at: format!("word {} (byte {off})", i + 1),
            byte: err.valid_up_to(),
        })?;
        let s = f32::from_le_bytes(
            bytes[scales_at + 4 * i..scales_at + 4 * i + 4]
                .try_into()
                .unwrap_or([0; 4]),
        );
        if !s.is_finite() {
            return Err(fmt(scales_at + 4 * i, "scale is not finite"));
        }
        for (k, x) in v.iter_mut().enumerate() {
            *x = f32::from(bytes[q_at + i * dim + k] as i8) * s;
        }
        e.push(word.to_owned(), &v);
        off += 1 + n;
    }
    if off != bytes.len() {
        return Err(fmt(off, "trailing bytes after the last word"));
    }
    if e.is_empty() {
        return Err(EmbeddingError::Empty {
            path: path.to_owned(),
        });
    }
    Ok(e)
}

fn read_word2vec_binary<R: BufRead>(
    r: &mut R,
    path: &Path,
    limit: usize,
) -> Result<Embeddings, EmbeddingError> {
    let io = |source| EmbeddingError::Io {
        path: path.to_owned(),
        source,
    };
    let mut header = Vec::new();
    r.read_until(b'\n', &mut header).map_err(io)?;
    if header.is_empty() {
        return Err(EmbeddingError::Empty {
            path: path.to_owned(),
        });
    }
    let (count, dim) = std::str::from_utf8(&header)
        .ok()
        .and_then(parse_header)
        .ok_or_else(|| EmbeddingError::Header {
            path: path.to_owned(),
            message: format!(
                "expected 'COUNT DIM' on the first line, found {:?}",
                String::from_utf8_lossy(&header[..header.len().min(40)]).trim_end()
            ),
        })?;
    if dim == 0 || dim > MAX_DIM {
        return Err(EmbeddingError::Header {
            path: path.to_owned(),
            message: format!("dimension {dim} (expected 1 to {MAX_DIM})"),
        });
    }
    let mut e = Embeddings::empty(dim, &path.display().to_string());
    let mut offset = header.len();
    let mut word = Vec::with_capacity(64);
    let mut raw = vec![0u8; 4 * dim];
    let mut v = vec![0f32; dim];
    let truncated = |i: usize, offset: usize| EmbeddingError::Truncated {
        path: path.to_owned(),
        expected: count,
        at: format!("in vector {} of {count} (byte {offset})", i + 1),
    };
    for i in 0..count.min(limit) {
        let start = offset;
        word.clear();
        loop {
            let mut b = [0u8; 1];
            match r.read(&mut b).map_err(io)? {
                0 => return Err(truncated(i, offset)),
                _ => offset += 1,
            }
            match b[0] {
                b' ' if !word.is_empty() => break,
                b'\n' | b' ' if word.is_empty() => continue,
                c => word.push(c),
            }
            if word.len() > 4096 {
                return Err(EmbeddingError::Format {
                    path: path.to_owned(),
                    at: format!("vector {} (byte {start})", i + 1),
                    message:
                        "no space after 4096 bytes of word: not word2vec binary, or a wrong header"
                            .into(),
                });
            }
        }
        let w = std::str::from_utf8(&word).map_err(|err| EmbeddingError::NotUtf8 {
            path: path.to_owned(),
            at: format!("vector {} (byte {start})", i + 1),
            byte: err.valid_up_to(),
        })?;
        if let Err(err) = r.read_exact(&mut raw) {
            return Err(if err.kind() == std::io::ErrorKind::UnexpectedEof {
                truncated(i, offset)
            } else {
                io(err)
            });
        }
        offset += raw.len();
        for (k, x) in v.iter_mut().enumerate() {
            *x = f32::from_le_bytes([raw[4 * k], raw[4 * k + 1], raw[4 * k + 2], raw[4 * k + 3]]);
            if !x.is_finite() {
                return Err(EmbeddingError::NotFinite {
                    path: path.to_owned(),
                    at: format!("vector {} (byte {start})", i + 1),
                    word: w.to_owned(),
                    component: k,
                    value: x.to_string(),
                });
            }
        }
        e.push(w.to_owned(), &v);
    }
    if e.is_empty() {
        return Err(EmbeddingError::Empty {
            path: path.to_owned(),
        });
    }
    Ok(e)
}

fn read_text<R: BufRead>(
    r: &mut R,
    path: &Path,
    limit: usize,
) -> Result<Embeddings, EmbeddingError> {
    let io = |source| EmbeddingError::Io {
        path: path.to_owned(),
        source,
    };
    let mut e: Option<Embeddings> = None;
    let mut promised: Option<usize> = None;
    let mut buf = Vec::new();
    let mut line_no = 0usize;
    let mut vector_lines = 0usize;
    let mut v = Vec::new();
    loop {
        buf.clear();
        if r.read_until(b'\n', &mut buf).map_err(io)? == 0 {
            break;
        }
        line_no += 1;
        let line = std::str::from_utf8(&buf).map_err(|err| EmbeddingError::NotUtf8 {
            path: path.to_owned(),
            at: format!("line {line_no}"),
            byte: err.valid_up_to(),
        })?;
        // A byte-order mark (some editors and tools write one) is not part of the first word.
        let line = if line_no == 1 {
            line.trim_start_matches('\u{feff}')
        } else {
            line
        };
        let toks: Vec<&str> = line.split_ascii_whitespace().collect();
        if toks.is_empty() {
            continue;
        }
        if line_no == 1 {
            if let Some((count, dim)) = parse_header(line) {
                if dim == 0 || dim > MAX_DIM {
                    return Err(EmbeddingError::Header {
                        path: path.to_owned(),
                        message: format!("dimension {dim} (expected 1 to {MAX_DIM})"),
                    });
                }
                promised = Some(count);
                e = Some(Embeddings::empty(dim, &path.display().to_string()));
                continue;
            }
        }
        let emb = e.get_or_insert_with(|| {
            Embeddings::empty(
                toks.len().saturating_sub(1).max(1),
                &path.display().to_string(),
            )
        });
        let dim = emb.dim;
        // The word is everything before the last `dim` tokens, unless those leading tokens
        // are themselves numbers (then the line simply has too many components).
        let found = toks.len() - 1;
        let wrong = |found| EmbeddingError::Dimension {
            path: path.to_owned(),
            line: line_no,
            word: toks[0].to_owned(),
            expected: dim,
            found,
        };
        if toks.len() < dim + 1 {
            return Err(wrong(found));
        }
        let split = toks.len() - dim;
        if split > 1 && toks[1..split].iter().all(|t| t.parse::<f32>().is_ok()) {
            return Err(wrong(found));
        }
        let word = toks[..split].join(" ");
        v.clear();
        for (k, t) in toks[split..].iter().enumerate() {
            match t.parse::<f32>() {
                Ok(x) if x.is_finite() => v.push(x),
                _ => {
                    return Err(EmbeddingError::NotFinite {
                        path: path.to_owned(),
                        at: format!("line {line_no}"),
                        word,
                        component: k,
                        value: (*t).to_owned(),
                    })
                }
            }
        }
        emb.push(word, &v);
        vector_lines += 1;
        if vector_lines >= limit {
            break;
        }
    }
    let Some(emb) = e.filter(|e| !e.is_empty()) else {
        return Err(EmbeddingError::Empty {
            path: path.to_owned(),
        });
    };
    if let Some(count) = promised {
        if vector_lines < count.min(limit) {
            return Err(EmbeddingError::Truncated {
                path: path.to_owned(),
                expected: count,
                at: format!("after {vector_lines} vector lines (line {line_no})"),
            });
        }
    }
    Ok(emb)
}

#[cfg(test)]
mod tests;
