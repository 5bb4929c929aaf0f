//! Tokenisation for Word Mover's Distance: lower case, words only, stop words removed.
//!
//! A *word* is a maximal run of alphabetic characters (Unicode `Alphabetic`) after lower-casing;
//! everything else (digits, punctuation, apostrophes, white space) separates words, so
//! "Don't open the door!" gives `don`, `t`, `open`, `the`, `door`. Stop words are then removed
//! (by default the list in `data/language/stopwords-en.txt`, NLTK's English list minus the
//! spatial particles such as "on", "off", "up", "in", which tell manipulation actions apart),
//! as WMD implementations do before comparing documents.

use std::collections::HashSet;

/// The default English stop-word list, one word a line, `#` comments.
pub const DEFAULT_STOP_WORDS: &str = include_str!("../../data/language/stopwords-en.txt");

/// Splits sentences into lower-case words and removes stop words.
#[derive(Clone, Debug)]
pub struct Tokenizer {
    stop_words: HashSet<String>,
}

impl Default for Tokenizer {
    /// The default English stop words removed.
    fn default() -> Self {
        Tokenizer::with_stop_words(parse_word_list(DEFAULT_STOP_WORDS))
    }
}

impl Tokenizer {
    /// A tokenizer that keeps every word.
    pub fn keep_all() -> Tokenizer {
        Tokenizer {
            stop_words: HashSet::new(),
        }
    }

    /// A tokenizer that removes the given stop words (compared after lower-casing).
    pub fn with_stop_words<I, S>(words: I) -> Tokenizer
    where
        I: IntoIterator<Item = S>,
        S: AsRef<str>,
    {
        Tokenizer {
            stop_words: words
                .into_iter()
                .map(|w| w.as_ref().to_lowercase())
                .collect(),
        }
    }

    /// True when `word` (lower case) is removed as a stop word.
    pub fn is_stop_word(&self, word: &str) -> bool {
        self.stop_words.contains(word)
    }

    /// The words of `text` in order, stop words removed.
    pub fn tokenize(&self, text: &str) -> Vec<String> {
        words(text)
            .into_iter()
            .filter(|w| !self.stop_words.contains(w))
            .collect()
    }
}

/// The lower-case words of `text` in order (no stop-word removal).
pub fn words(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    for c in text.chars() {
        if c.is_alphabetic() {
            cur.extend(c.to_lowercase());
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Parses a word list: one word a line, blank lines and lines starting with `#` ignored.
pub fn parse_word_list(text: &str) -> Vec<String> {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_lowercase)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_lower_case_alphabetic_runs() {
        assert_eq!(
            words("Don't open the Door!  Take cup #2, put it in."),
            ["don", "t", "open", "the", "door", "take", "cup", "put", "it", "in"]
        );
        assert_eq!(words("Öffne die TÜR"), ["öffne", "die", "tür"]);
        assert!(words("  42 -- !? ").is_empty());
        assert!(words("").is_empty());
    }

    #[test]
    fn default_removes_stop_words_but_keeps_spatial_particles() {
        let t = Tokenizer::default();
        assert_eq!(
            t.tokenize("Pick up the cup and put it on the table"),
            ["pick", "up", "cup", "put", "on", "table"]
        );
        assert_eq!(t.tokenize("turn off the light"), ["turn", "off", "light"]);
        assert!(t
            .tokenize("it is the one that I")
            .contains(&"one".to_owned()));
        assert!(t.tokenize("it is the").is_empty());
    }

    #[test]
    fn keep_all_and_custom_lists() {
        assert_eq!(Tokenizer::keep_all().tokenize("the cup"), ["the", "cup"]);
        let t = Tokenizer::with_stop_words(["CUP"]);
        assert_eq!(t.tokenize("the Cup"), ["the"]);
    }

    #[test]
    fn stop_word_file_parses_to_the_nltk_subset() {
        let list = parse_word_list(DEFAULT_STOP_WORDS);
        assert_eq!(list.len(), 141);
        for kept in [
            "up", "down", "in", "out", "on", "off", "over", "under", "into",
        ] {
            assert!(
                !list.iter().any(|w| w == kept),
                "{kept} must stay a content word"
            );
        }
        for removed in ["the", "a", "and", "it", "is", "to", "of"] {
            assert!(
                list.iter().any(|w| w == removed),
                "{removed} is a stop word"
            );
        }
    }
}
