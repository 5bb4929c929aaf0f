//! Matching verbal instructions to motion descriptions (section IV-D of the paper): the WMD
//! between every instruction and every description, the DP of [`dp`], and the matched sections
//! in time; [`eval`] scores them by average precision at IoU thresholds (section V-C).
//!
//! A description is *"nothing"* when, trimmed, it equals "nothing" in any case (the caption of
//! unintended motion, as [`crate::demo::Section::is_nothing`]). Its distance to every
//! instruction is `C_nothing`, and so is its distance to a neighbouring description that is
//! not "nothing" (two "nothing" descriptions in a row are at distance 0). The latter is the
//! project's reading; with [`MatchParams::nothing_in_groups`] off, the paper's, a "nothing"
//! inside a group adds no distance to it.

pub mod descriptions;
pub mod dp;
pub mod eval;

use crate::demo::TimeNs;
use crate::language::{Document, Wmd};
use crate::split::Segment;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeSet, HashMap};

pub use dp::{align, Alignment, Group, MatchError, MatchParams};

/// True for the caption of unintended motion ("nothing", any case, surrounding blanks ignored).
pub fn is_nothing(description: &str) -> bool {
    description
        .trim()
        .eq_ignore_ascii_case(crate::demo::NOTHING)
}

/// The instructions matched to a split demonstration.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct MatchedSections {
    /// The instructions, in order.
    pub instructions: Vec<String>,
    /// The descriptions, one per segment, in time order.
    pub descriptions: Vec<String>,
    /// The coefficients used.
    pub params: MatchParams,
    /// One matched section per instruction, in order.
    pub sections: Vec<MatchedSection>,
    /// Descriptions (segments) matched to no instruction.
    pub skipped: Vec<usize>,
    /// The DP's optimal cost.
    pub total_cost: f64,
    /// `distances[j][a]`: distance between instruction `j` and description `a` as the DP saw
    /// it (WMD, or `C_nothing` for "nothing"): the paper's Fig. 8 heat map.
    pub distances: Vec<Vec<f64>>,
    /// `consecutive[t]`: distance between descriptions `t` and `t + 1`.
    pub consecutive: Vec<f64>,
    /// Words with no vector, dropped from the sentences (sorted, each once).
    pub unknown_words: Vec<String>,
    /// Sentences left with no known word (their distances are the WMD's no-words
    /// distance), each once, instructions first.
    pub without_known_words: Vec<String>,
}

/// The section one instruction was matched to.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct MatchedSection {
    /// Index of the instruction, from 0.
    pub instruction: usize,
    /// The instruction's text.
    pub text: String,
    /// Indices of the segments (descriptions) in its group, consecutive and ascending.
    pub segments: Vec<usize>,
    /// Start of the first segment.
    pub start_ns: TimeNs,
    /// End of the last segment.
    pub end_ns: TimeNs,
    /// Distance between the instruction and the group's first description.
    pub distance: f64,
    /// Distance accumulated along the group.
    pub group_distance: f64,
    /// `C_dist * distance + C_group * group_distance`.
    pub cost: f64,
    /// `1 / (1 + cost)`, in (0, 1]: higher is a better match; ranks matches for AP.
    pub confidence: f64,
}

/// Confidence of a match from its cost: `1 / (1 + cost)`.
pub fn confidence(cost: f64) -> f64 {
    1.0 / (1.0 + cost)
}

/// Computes distances with WMD and matches instructions to descriptions with the DP.
#[derive(Clone, Debug)]
pub struct Matcher<'e> {
    /// The sentence distance.
    pub wmd: Wmd<'e>,
    /// The DP coefficients.
    pub params: MatchParams,
}

/// The distances the DP needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Distances {
    /// `matrix[j][a]`: instruction `j` to description `a`.
    pub matrix: Vec<Vec<f64>>,
    /// Consecutive descriptions.
    pub consecutive: Vec<f64>,
    /// Unknown words, sorted, each once.
    pub unknown_words: Vec<String>,
    /// Sentences with no known word, each once, instructions first.
    pub without_known_words: Vec<String>,
}

fn check_sentences(what: &'static str, sentences: &[String]) -> Result<(), MatchError> {
    match sentences.iter().position(|s| s.trim().is_empty()) {
        Some(i) => Err(MatchError::EmptySentence { what, index: i + 1 }),
        None => Ok(()),
    }
}

impl<'e> Matcher<'e> {
    /// Checks instructions before anything is matched to them: none empty, each with a word
    /// the word vectors know.
    pub fn check_instructions(&self, instructions: &[String]) -> Result<(), MatchError> {
        check_sentences("instruction", instructions)?;
        match instructions
            .iter()
            .position(|s| self.wmd.document(s).has_no_known_words())
        {
            Some(i) => Err(MatchError::NoKnownWord {
                index: i + 1,
                text: instructions[i].trim().to_owned(),
            }),
            None => Ok(()),
        }
    }

    /// A matcher with the given WMD and coefficients.
    pub fn new(wmd: Wmd<'e>, params: MatchParams) -> Matcher<'e> {
        Matcher { wmd, params }
    }

    /// The instruction-description and consecutive-description distances.
    pub fn distances(
        &self,
        instructions: &[String],
        descriptions: &[String],
    ) -> Result<Distances, MatchError> {
        self.params.check()?;
        if instructions.is_empty() {
            return Err(MatchError::NoInstructions);
        }
        self.check_instructions(instructions)?;
        check_sentences("description", descriptions)?;
        let mut unknown = BTreeSet::new();
        let inst: Vec<Document> = instructions.iter().map(|s| self.wmd.document(s)).collect();
        // Identical descriptions (common: a captioner repeats itself) share one document.
        let mut slot: HashMap<&str, usize> = HashMap::new();
        let mut docs: Vec<Option<Document>> = Vec::new();
        let mut doc_text: Vec<&str> = Vec::new();
        let which: Vec<usize> = descriptions
            .iter()
            .map(|s| {
                let key = s.trim();
                *slot.entry(key).or_insert_with(|| {
                    docs.push((!is_nothing(key)).then(|| self.wmd.document(key)));
                    doc_text.push(key);
                    docs.len() - 1
                })
            })
            .collect();
        for d in inst.iter().chain(docs.iter().flatten()) {
            unknown.extend(d.unknown.iter().cloned());
        }
        let mut without_known_words: Vec<String> = Vec::new();
        let texts = instructions
            .iter()
            .map(|s| s.trim())
            .zip(inst.iter().map(Some))
            .chain(
                doc_text
                    .iter()
                    .copied()
                    .zip(docs.iter().map(Option::as_ref)),
            );
        for (text, d) in texts {
            if d.is_some_and(Document::has_no_known_words)
                && !without_known_words.iter().any(|w| w == text)
            {
                without_known_words.push(text.to_owned());
            }
        }
        let c_nothing = self.params.c_nothing;
        let table = self
            .wmd
            .word_table(inst.iter().chain(docs.iter().flatten()));
        let slots = |d: &Document| table.slots(d).unwrap_or_default();
        let inst_slots: Vec<Vec<usize>> = inst.iter().map(slots).collect();
        let doc_slots: Vec<Vec<usize>> = docs
            .iter()
            .map(|d| d.as_ref().map(slots).unwrap_or_default())
            .collect();
        let mut cost = Vec::new();
        let mut per_doc = vec![0.0; inst.len() * docs.len()];
        for (j, i_doc) in inst.iter().enumerate() {
            for (k, d) in docs.iter().enumerate() {
                per_doc[j * docs.len() + k] = match d {
                    Some(d) => self.wmd.distance_slots(
                        &table,
                        i_doc,
                        &inst_slots[j],
                        d,
                        &doc_slots[k],
                        &mut cost,
                    ),
                    None => c_nothing,
                };
            }
        }
        let matrix = (0..inst.len())
            .map(|j| which.iter().map(|&k| per_doc[j * docs.len() + k]).collect())
            .collect();
        let consecutive = which
            .windows(2)
            .map(|w| match (&docs[w[0]], &docs[w[1]]) {
                _ if w[0] == w[1] => 0.0,
                (Some(a), Some(b)) => self.wmd.distance_slots(
                    &table,
                    a,
                    &doc_slots[w[0]],
                    b,
                    &doc_slots[w[1]],
                    &mut cost,
                ),
                (None, None) => 0.0,
                _ if self.params.nothing_in_groups => c_nothing,
                _ => 0.0,
            })
            .collect();
        Ok(Distances {
            matrix,
            consecutive,
            unknown_words: unknown.into_iter().collect(),
            without_known_words,
        })
    }

    /// Matches instructions to the descriptions of `segments` (one description per segment,
    /// in time order).
    pub fn match_segments(
        &self,
        instructions: &[String],
        descriptions: &[String],
        segments: &[Segment],
    ) -> Result<MatchedSections, MatchError> {
        if descriptions.len() != segments.len() {
            return Err(MatchError::CountMismatch {
                descriptions: descriptions.len(),
                segments: segments.len(),
            });
        }
        let dist = self.distances(instructions, descriptions)?;
        let alignment = if self.params.nothing_runs_once {
            align_runs(&dist, descriptions, &self.params)?
        } else {
            align(&dist.matrix, &dist.consecutive, &self.params)?
        };
        let sections = alignment
            .groups
            .iter()
            .map(|g| MatchedSection {
                instruction: g.instruction,
                text: instructions[g.instruction].clone(),
                segments: (g.first..=g.last).collect(),
                start_ns: segments[g.first].start_ns,
                end_ns: segments[g.last].end_ns,
                distance: g.distance,
                group_distance: g.group_distance,
                cost: g.cost,
                confidence: confidence(g.cost),
            })
            .collect();
        Ok(MatchedSections {
            instructions: instructions.to_vec(),
            descriptions: descriptions.to_vec(),
            params: self.params.clone(),
            sections,
            skipped: alignment.skipped,
            total_cost: alignment.total_cost,
            distances: dist.matrix,
            consecutive: dist.consecutive,
            unknown_words: dist.unknown_words,
            without_known_words: dist.without_known_words,
        })
    }
}

/// The descriptions' runs: each run of consecutive "nothing" descriptions as one, every
/// other description alone (first and last index of each).
fn nothing_runs(descriptions: &[String]) -> Vec<(usize, usize)> {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (i, d) in descriptions.iter().enumerate() {
        match runs.last_mut() {
            Some(last) if is_nothing(d) && is_nothing(&descriptions[last.1]) => last.1 = i,
            _ => runs.push((i, i)),
        }
    }
    runs
}

/// The DP over the descriptions with each run of "nothing" as one description
/// ([`MatchParams::nothing_runs_once`]), its groups and skips given back per description.
/// Inside a run every distance is `C_nothing` and consecutive ones are 0, so only the count
/// of skipped descriptions differs from the DP over all of them.
fn align_runs(
    dist: &Distances,
    descriptions: &[String],
    params: &MatchParams,
) -> Result<Alignment, MatchError> {
    let runs = nothing_runs(descriptions);
    if runs.len() < dist.matrix.len() {
        // Too few runs for one each: as many descriptions may still do.
        return align(&dist.matrix, &dist.consecutive, params);
    }
    let matrix: Vec<Vec<f64>> = dist
        .matrix
        .iter()
        .map(|row| runs.iter().map(|r| row[r.0]).collect())
        .collect();
    let consecutive: Vec<f64> = runs.windows(2).map(|w| dist.consecutive[w[0].1]).collect();
    let a = align(&matrix, &consecutive, params)?;
    Ok(Alignment {
        groups: a
            .groups
            .iter()
            .map(|g| Group {
                first: runs[g.first].0,
                last: runs[g.last].1,
                ..g.clone()
            })
            .collect(),
        skipped: a
            .skipped
            .iter()
            .flat_map(|&k| runs[k].0..=runs[k].1)
            .collect(),
        total_cost: a.total_cost,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::language::{Embeddings, Tokenizer, WmdOptions};

    fn matcher() -> Matcher<'static> {
        Matcher::new(
            Wmd::new(
                Embeddings::embedded(),
                Tokenizer::default(),
                WmdOptions::default(),
            ),
            MatchParams::default(),
        )
    }

    fn segs(n: usize) -> Vec<Segment> {
        (0..n)
            .map(|i| Segment {
                index: i,
                start_frame: 30 * i,
                end_frame: 30 * (i + 1),
                start_ns: i as i64 * 1_000_000_000,
                end_ns: (i as i64 + 1) * 1_000_000_000,
            })
            .collect()
    }

    fn strings(s: &[&str]) -> Vec<String> {
        s.iter().map(|x| x.to_string()).collect()
    }

    #[test]
    fn microwave_demonstration_of_the_paper() {
        // Fig. 7/8 of the paper: a pause ("nothing") and a wrong caption ("turning a knob")
        // in the middle, both skipped; the door opening split in two and grouped.
        let instructions = strings(&[
            "open the microwave door",
            "take the cup",
            "put the cup into the microwave",
            "close the microwave door",
        ]);
        let descriptions = strings(&[
            "open the microwave door",
            "pull the microwave door open",
            "nothing",
            "turning a knob",
            "take a cup from the table",
            "put the cup in the microwave",
            "close the door of the microwave",
        ]);
        let m = matcher()
            .match_segments(&instructions, &descriptions, &segs(7))
            .unwrap();
        let got: Vec<Vec<usize>> = m.sections.iter().map(|s| s.segments.clone()).collect();
        assert_eq!(got, [vec![0, 1], vec![4], vec![5], vec![6]]);
        assert_eq!(m.skipped, [2, 3]);
        assert_eq!(
            (m.sections[0].start_ns, m.sections[0].end_ns),
            (0, 2_000_000_000)
        );
        assert_eq!(m.distances.len(), 4);
        assert!(m.distances.iter().all(|r| r[2] == 2.0));
        assert_eq!(m.consecutive[1], 2.0);
        assert!(m.unknown_words.is_empty());
        for s in &m.sections {
            assert!((s.confidence - 1.0 / (1.0 + s.cost)).abs() < 1e-15);
        }
    }

    #[test]
    fn the_papers_reading_lets_a_pause_inside_a_group_cost_nothing() {
        // One door opening split by a pause. The project's reading puts C_nothing (2) between
        // the pause and each neighbour, so the pause and what follows are skipped (2 x 0.7);
        // the paper's puts C_nothing only against instructions, so the group runs through the
        // pause at no cost.
        let instructions = strings(&["open the microwave door"]);
        let descriptions = strings(&[
            "open the microwave door",
            "nothing",
            "open the microwave door",
        ]);
        let mut m = matcher();
        let ours = m
            .match_segments(&instructions, &descriptions, &segs(3))
            .unwrap();
        assert_eq!(ours.sections[0].segments, [0]);
        assert_eq!(ours.consecutive, [2.0, 2.0]);
        m.params.nothing_in_groups = false;
        let papers = m
            .match_segments(&instructions, &descriptions, &segs(3))
            .unwrap();
        assert_eq!(papers.sections[0].segments, [0, 1, 2]);
        assert_eq!(papers.consecutive, [0.0, 0.0]);
        assert!(papers.sections[0].cost < ours.sections[0].cost + 1.4);
    }

    #[test]
    fn an_idle_period_cut_into_pieces_costs_one_skip() {
        // Five pieces of idle motion before the door: the paper's count makes skipping them
        // (5 x 0.7) dearer than giving the instruction a group of "nothing" (C_nothing = 2),
        // so the opening goes to the next instruction's group; counted once, the idle period
        // is skipped and the opening matched.
        let instructions = strings(&["open the microwave door", "take the cup"]);
        let mut descriptions = vec!["nothing".to_string(); 5];
        descriptions.extend(strings(&[
            "reach for the microwave door",
            "open the microwave door",
            "nothing",
            "take the cup",
        ]));
        let mut m = matcher();
        let ours = m
            .match_segments(&instructions, &descriptions, &segs(9))
            .unwrap();
        assert!(
            ours.sections[0].segments.contains(&6),
            "{:?}",
            ours.sections
        );
        assert_eq!(ours.sections[1].segments, [8]);
        assert_eq!(ours.skipped[..5], [0, 1, 2, 3, 4]);
        m.params.nothing_runs_once = false;
        let papers = m
            .match_segments(&instructions, &descriptions, &segs(9))
            .unwrap();
        assert_eq!(papers.sections[0].segments, [0, 1, 2, 3, 4]);
    }

    #[test]
    fn a_run_of_nothing_alone_still_serves_as_many_instructions_as_it_has_pieces() {
        let instructions = strings(&["open the door", "take the cup"]);
        let descriptions = strings(&["nothing", "nothing"]);
        let m = matcher()
            .match_segments(&instructions, &descriptions, &segs(2))
            .unwrap();
        assert_eq!(m.sections[0].segments, [0]);
        assert_eq!(m.sections[1].segments, [1]);
    }

    #[test]
    fn matched_sections_round_trip_through_json() {
        let m = matcher()
            .match_segments(
                &strings(&["open the door", "take the cup"]),
                &strings(&["open the door", "nothing", "take the cup"]),
                &segs(3),
            )
            .unwrap();
        let text = serde_json::to_string(&m).unwrap();
        let back: MatchedSections = serde_json::from_str(&text).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn identical_descriptions_group_for_free() {
        let m = matcher()
            .match_segments(
                &strings(&["open the door", "take the cup"]),
                &strings(&["open the door", "open the door", "take the cup", "NOTHING "]),
                &segs(4),
            )
            .unwrap();
        assert_eq!(m.sections[0].segments, [0, 1]);
        assert_eq!(m.sections[0].group_distance, 0.0);
        assert_eq!(m.skipped, [3]);
        assert_eq!(m.consecutive, [0.0, m.consecutive[1], 2.0]);
    }

    #[test]
    fn bad_sentences_are_errors() {
        let mm = matcher();
        let e = mm
            .match_segments(&strings(&["open"]), &strings(&["a", "  "]), &segs(2))
            .unwrap_err();
        assert_eq!(e.to_string(), "description 2 is empty");
        let e = mm
            .match_segments(&strings(&[]), &strings(&["open"]), &segs(1))
            .unwrap_err();
        assert_eq!(e, MatchError::NoInstructions);
        let e = mm
            .match_segments(&strings(&["open"]), &strings(&["open"]), &segs(2))
            .unwrap_err();
        assert!(matches!(e, MatchError::CountMismatch { .. }));
        let e = mm
            .match_segments(&strings(&["open", "close"]), &strings(&["open"]), &segs(1))
            .unwrap_err();
        assert!(matches!(e, MatchError::TooFewDescriptions { .. }));
    }

    #[test]
    fn unknown_words_are_reported() {
        let m = matcher()
            .match_segments(
                &strings(&["open the zqxjv door"]),
                &strings(&["open the door"]),
                &segs(1),
            )
            .unwrap();
        assert_eq!(m.unknown_words, ["zqxjv"]);
        assert!(m.distances[0][0] < 1e-12);
        assert!(m.without_known_words.is_empty());
        let m = matcher()
            .match_segments(
                &strings(&["open the door"]),
                &strings(&["it is the", "open the door", "zqxjv"]),
                &segs(3),
            )
            .unwrap();
        assert_eq!(m.without_known_words, ["it is the", "zqxjv"]);
        assert_eq!(m.distances[0][0], 2.0);
        assert_eq!(m.distances[0][2], 2.0);
        assert_eq!(m.sections[0].segments, [1]);
    }

    /// The rationale of the default C_skip (see [`MatchParams::default`]): same-action
    /// paraphrases are nearer than C_skip / C_group, different actions farther.
    #[test]
    fn default_skip_separates_paraphrases() {
        let w = Wmd::new(
            Embeddings::embedded(),
            Tokenizer::default(),
            WmdOptions::default(),
        );
        let p = MatchParams::default();
        let same = [
            ("open the microwave door", "pull the microwave door open"),
            ("take the cup", "take a cup from the table"),
            (
                "put the cup into the microwave",
                "put the cup in the microwave",
            ),
            (
                "close the microwave door",
                "close the door of the microwave",
            ),
            ("pick up the cup", "lift the cup"),
            ("pour water into the glass", "pour the water in a glass"),
        ];
        let different = [
            ("open the microwave door", "take a cup from the table"),
            ("take the cup", "close the door of the microwave"),
            ("put the cup into the microwave", "turning a knob"),
            ("close the microwave door", "wipe the table"),
            ("pick up the cup", "open the drawer"),
            ("open the microwave door", "turning a knob"),
        ];
        let threshold = p.c_skip / p.c_group;
        for (a, b) in same {
            let d = w.sentence_distance(a, b);
            eprintln!("same      {d:.3}  {a} / {b}");
            assert!(d < threshold, "{a} / {b}: {d}");
        }
        for (a, b) in different {
            let d = w.sentence_distance(a, b);
            eprintln!("different {d:.3}  {a} / {b}");
            assert!(d > threshold, "{a} / {b}: {d}");
        }
    }
}
