//! `lfo match`: match the instructions of a demonstration to descriptions of its segments.

use super::{bad, print_json, CliError, CliResult};
use clap::Args;
use lfo::language::{EmbeddingFormat, Embeddings, Tokenizer, Wmd, WmdOptions};
use lfo::matching::descriptions::read_descriptions;
use lfo::matching::{MatchError, MatchParams, MatchedSections, Matcher};
use lfo::split::{split_velocity, HandChoice, VelocityParams};
use std::path::PathBuf;

/// Word-vector and coefficient options shared by `lfo match` and `lfo eval match`.
#[derive(Args, Clone, Debug)]
pub struct LanguageArgs {
    /// Word vectors to use instead of the embedded GloVe 6B 50d subset: word2vec binary
    /// (GoogleNews-vectors-negative300.bin), or word2vec / GloVe / fastText text.
    #[arg(long, value_name = "PATH")]
    pub embeddings: Option<PathBuf>,
    /// Format of --embeddings.
    #[arg(long, value_enum, default_value_t = EmbeddingFormat::Auto)]
    pub embeddings_format: EmbeddingFormat,
    /// Read only the first N vectors of --embeddings (the most frequent words).
    #[arg(long, value_name = "N")]
    pub embeddings_limit: Option<usize>,
    /// Keep stop words ("the", "a", ...) instead of removing them before WMD.
    #[arg(long, conflicts_with = "stop_words")]
    pub keep_stop_words: bool,
    /// Remove these stop words instead of the default English list (one word a line, '#'
    /// comments).
    #[arg(long, value_name = "PATH")]
    pub stop_words: Option<PathBuf>,
    /// Use the raw word vectors instead of unit-length ones (gensim's norm=False).
    #[arg(long)]
    pub raw_vectors: bool,
    /// Weight of the instruction-to-first-description distance.
    #[arg(long, default_value_t = MatchParams::default().c_dist)]
    pub c_dist: f64,
    /// Weight of the distance accumulated within a group.
    #[arg(long, default_value_t = MatchParams::default().c_group)]
    pub c_group: f64,
    /// Cost of each skipped description.
    #[arg(long, default_value_t = MatchParams::default().c_skip)]
    pub c_skip: f64,
    /// Distance between any instruction and a "nothing" description.
    #[arg(long, default_value_t = MatchParams::default().c_nothing)]
    pub c_nothing: f64,
    /// The paper's reading of C_nothing: only between an instruction and a "nothing"
    /// description; a "nothing" inside a group then adds no distance to it (by default it adds
    /// C_nothing, the project's reading).
    #[arg(long)]
    pub paper_nothing: bool,
    /// The paper's skip cost: C_skip for every skipped description, each piece of an idle
    /// period counted (by default a run of "nothing" descriptions is matched or skipped as one).
    #[arg(long)]
    pub paper_skips: bool,
}

impl LanguageArgs {
    /// Loads --embeddings, if given (the embedded vectors are used otherwise).
    pub fn load_embeddings(&self) -> Result<Option<Embeddings>, CliError> {
        let Some(p) = &self.embeddings else {
            return Ok(None);
        };
        // Full vocabularies take a while (GoogleNews: 3.6 GB): a spinner on a terminal.
        let spinner = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
            let s = indicatif::ProgressBar::new_spinner();
            s.set_message(format!("reading word vectors from {}", p.display()));
            s.enable_steady_tick(std::time::Duration::from_millis(120));
            s
        });
        let loaded = Embeddings::load_as(p, self.embeddings_format, self.embeddings_limit);
        if let Some(s) = spinner {
            s.finish_and_clear();
        }
        let e = loaded.map_err(bad)?;
        eprintln!(
            "lfo: {}: {} words x {} dimensions",
            p.display(),
            e.len(),
            e.dim()
        );
        Ok(Some(e))
    }

    /// The matcher over `embeddings` with these options.
    pub fn matcher<'e>(&self, embeddings: &'e Embeddings) -> Result<Matcher<'e>, CliError> {
        let tokenizer = if self.keep_stop_words {
            Tokenizer::keep_all()
        } else if let Some(p) = &self.stop_words {
            let bytes = std::fs::read(p).map_err(|e| bad(format!("{}: {e}", p.display())))?;
            let text = std::str::from_utf8(&bytes).map_err(|e| {
                bad(format!(
                    "{}: not valid UTF-8 (invalid byte at offset {})",
                    p.display(),
                    e.valid_up_to()
                ))
            })?;
            Tokenizer::with_stop_words(lfo::language::tokenize::parse_word_list(text))
        } else {
            Tokenizer::default()
        };
        let wmd = Wmd::new(
            embeddings,
            tokenizer,
            WmdOptions {
                normalize: !self.raw_vectors,
                no_words_distance: None,
            },
        );
        let params = MatchParams {
            c_dist: self.c_dist,
            c_group: self.c_group,
            c_skip: self.c_skip,
            c_nothing: self.c_nothing,
            nothing_in_groups: !self.paper_nothing,
            nothing_runs_once: !self.paper_skips,
        };
        params.check().map_err(bad)?;
        Ok(Matcher::new(wmd, params))
    }
}

/// Arguments of `lfo match`.
#[derive(Args)]
pub struct MatchArgs {
    /// The demonstration (MCAP, Azure Kinect JSON or Kinect v2 CSV).
    pub demo: PathBuf,
    /// One description per segment of the velocity split, in time order: a JSON array of
    /// strings, or an object {"descriptions": [...]}; "nothing" marks unintended motion.
    #[arg(long, value_name = "DESCRIPTIONS.json")]
    pub descriptions: PathBuf,
    /// The instructions, separated by ';' or newlines (default: the demonstration's own).
    #[arg(long)]
    pub instructions: Option<String>,
    /// Which hand drives the split.
    #[arg(long, value_enum, default_value_t = HandChoice::Right)]
    pub hand: HandChoice,
    /// Word vectors and matching coefficients.
    #[command(flatten)]
    pub language: LanguageArgs,
    /// Print JSON (MatchedSections) instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Prints the words without a vector as one warning line.
pub fn warn_unknown(words: &[String]) {
    if !words.is_empty() {
        eprintln!(
            "lfo: warning: {} word(s) have no vector and were dropped: {}",
            words.len(),
            words.join(", ")
        );
    }
}

/// Runs `lfo match`.
pub fn run(a: MatchArgs) -> CliResult {
    let descriptions = read_descriptions(&a.descriptions).map_err(bad)?;
    let owned = a.language.load_embeddings()?;
    let matcher = a
        .language
        .matcher(owned.as_ref().unwrap_or_else(|| Embeddings::embedded()))?;
    let demo = lfo::demo::load(&a.demo).map_err(bad)?;
    let instructions = match &a.instructions {
        Some(text) => lfo::demo::parse_instructions(text),
        None => demo.instructions.clone(),
    };
    if instructions.is_empty() {
        return Err(bad(format!(
            "{}: no instructions (the demonstration has none; give --instructions \"a; b; c\")",
            a.demo.display()
        )));
    }
    let params = VelocityParams {
        hand: a.hand,
        ..Default::default()
    };
    let segs =
        split_velocity(&demo, &params).map_err(|e| bad(format!("{}: {e}", a.demo.display())))?;
    let m = matcher
        .match_segments(&instructions, &descriptions, &segs.segments)
        .map_err(|e| {
            let hint = match e {
                MatchError::CountMismatch { .. } => " (`lfo split DEMO --json` lists the segments)",
                _ => "",
            };
            bad(format!(
                "{} with {}: {e}{hint}",
                a.demo.display(),
                a.descriptions.display()
            ))
        })?;
    warn_unknown(&m.unknown_words);
    for s in &m.without_known_words {
        eprintln!("lfo: warning: no word of {s:?} has a vector: it is as far from every sentence as two sentences can be");
    }
    if a.json {
        return print_json(&m);
    }
    print_table(&m);
    Ok(0)
}

fn print_table(m: &MatchedSections) {
    let s = |t: i64| lfo::demo::ns_to_s(t);
    println!(
        "{:<3} {:<40} {:>9} {:>17} {:>8} {:>8} {:>6}",
        "#", "instruction", "segments", "time (s)", "distance", "cost", "conf."
    );
    for x in &m.sections {
        let segs = match (x.segments.first(), x.segments.last()) {
            (Some(a), Some(b)) if a != b => format!("{a}-{b}"),
            (Some(a), _) => a.to_string(),
            _ => String::new(),
        };
        let text: String = x.text.chars().take(40).collect();
        println!(
            "{:<3} {:<40} {:>9} {:>17} {:>8.3} {:>8.3} {:>6.3}",
            x.instruction + 1,
            text,
            segs,
            format!("{:.2}-{:.2}", s(x.start_ns), s(x.end_ns)),
            x.distance,
            x.cost,
            x.confidence
        );
    }
    let skipped: Vec<String> = m.skipped.iter().map(|i| i.to_string()).collect();
    println!(
        "total cost {:.3}; skipped segments: {}",
        m.total_cost,
        if skipped.is_empty() {
            "none".to_owned()
        } else {
            skipped.join(", ")
        }
    );
}
