//! Language for matching: tokenisation, word vectors and Word Mover's Distance between
//! sentences (section IV-D of the paper).
//!
//! A sentence becomes a bag of known words ([`tokenize`]), each word a vector
//! ([`embeddings`]); two bags are compared by the exact Word Mover's Distance ([`wmd`]).

pub mod embeddings;
pub mod tokenize;
pub mod wmd;

pub use embeddings::{EmbeddingError, EmbeddingFormat, Embeddings};
pub use tokenize::Tokenizer;
pub use wmd::{emd, relaxed_wmd, Document, Wmd, WmdOptions, WordTable};
