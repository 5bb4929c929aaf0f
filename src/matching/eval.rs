//! Evaluation of matching (section V-C, Table II of the paper): average precision of matched
//! sections at temporal IoU thresholds 0.5, 0.75 and 0.95.
//!
//! # The rule
//!
//! - The ground-truth section of instruction `j` of a demonstration is the time span from the
//!   earliest start to the latest end of the ground-truth [`Section`]s whose `instruction` is
//!   `j` (usually one section). Instructions without one have no ground truth.
//! - Each matched section is a prediction `(demonstration, instruction, start, end,
//!   confidence)`, its confidence `1 / (1 + cost)` from the DP ([`super::confidence`]).
//! - Temporal IoU of `[s1, e1]` and `[s2, e2]`: `max(0, min(e1, e2) - max(s1, s2))` over
//!   `(e1 - s1) + (e2 - s2) - intersection` (0 when the union is empty), as ActivityNet's
//!   `segment_iou`.
//! - AP as ActivityNet's `compute_average_precision_detection`, all predictions pooled in one
//!   class: predictions sorted by confidence, highest first (a stable sort, so ties keep
//!   demonstration-then-instruction order); each is a true positive when a ground truth of the
//!   same demonstration and instruction that no earlier prediction took has IoU >= the
//!   threshold, otherwise a false positive (a prediction for an instruction without ground
//!   truth is a false positive). Precision and recall (over the number of ground truths,
//!   including those no prediction reached, e.g. when matching failed) are accumulated down the
//!   ranking, precision is made monotone from the right, and AP is the sum of
//!   `(r_k - r_{k-1}) * p_k` over the points where recall rises (the area under the
//!   interpolated curve, with recall extended to 1 at precision 0).
//! - For Table II, each demonstration is split two ways (velocity splitting with default
//!   parameters; uniform every 0.5 s), each segment gets the caption of the ground-truth section
//!   it overlaps most (ties to the earlier; "nothing" when it overlaps none), and the
//!   instructions are matched to those captions. This isolates the effect of splitting, as the
//!   paper's comparison does.

use super::{MatchError, Matcher};
use crate::demo::{Demonstration, Section, TimeNs, Truth, NOTHING};
use crate::split::{
    split_uniform, split_velocity, Segment, SplitError, UniformParams, VelocityParams,
};
use serde::{Deserialize, Serialize};

/// The IoU thresholds of the paper's Table II.
pub const IOU_THRESHOLDS: [f64; 3] = [0.5, 0.75, 0.95];

/// Temporal intersection over union of two closed intervals.
pub fn temporal_iou(a: (TimeNs, TimeNs), b: (TimeNs, TimeNs)) -> f64 {
    let inter = (a.1.min(b.1) - a.0.max(b.0)).max(0) as f64;
    let union = (a.1 - a.0) as f64 + (b.1 - b.0) as f64 - inter;
    if union <= 0.0 {
        0.0
    } else {
        inter / union
    }
}

/// A matched section to score.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Prediction {
    /// Which demonstration.
    pub demo: usize,
    /// Which instruction of it.
    pub instruction: usize,
    /// Start of the matched section.
    pub start_ns: TimeNs,
    /// End of the matched section.
    pub end_ns: TimeNs,
    /// Ranking score, higher first.
    pub confidence: f64,
}

/// A ground-truth section of one instruction.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct TruthSpan {
    /// Which demonstration.
    pub demo: usize,
    /// Which instruction of it.
    pub instruction: usize,
    /// Start.
    pub start_ns: TimeNs,
    /// End.
    pub end_ns: TimeNs,
}

/// Average precision at one IoU threshold (see the module docs); `None` without ground truth.
pub fn average_precision(
    predictions: &[Prediction],
    truth: &[TruthSpan],
    iou_threshold: f64,
) -> Option<f64> {
    if truth.is_empty() {
        return None;
    }
    let mut order: Vec<usize> = (0..predictions.len()).collect();
    order.sort_by(|&a, &b| {
        predictions[b]
            .confidence
            .total_cmp(&predictions[a].confidence)
    });
    let mut taken = vec![false; truth.len()];
    let (mut tp, mut fp) = (0usize, 0usize);
    let mut precision = Vec::with_capacity(order.len());
    let mut recall = Vec::with_capacity(order.len());
    for &k in &order {
        let p = &predictions[k];
        let mut cands: Vec<(f64, usize)> = truth
            .iter()
            .enumerate()
            .filter(|(_, t)| t.demo == p.demo && t.instruction == p.instruction)
            .map(|(i, t)| {
                (
                    temporal_iou((p.start_ns, p.end_ns), (t.start_ns, t.end_ns)),
                    i,
                )
            })
            .collect();
        cands.sort_by(|a, b| b.0.total_cmp(&a.0));
        let hit = cands
            .iter()
            .take_while(|(iou, _)| *iou >= iou_threshold)
            .find(|(_, i)| !taken[*i]);
        match hit {
            Some(&(_, i)) => {
                taken[i] = true;
                tp += 1;
            }
            None => fp += 1,
        }
        precision.push(tp as f64 / (tp + fp) as f64);
        recall.push(tp as f64 / truth.len() as f64);
    }
    Some(interpolated_ap(&precision, &recall))
}

/// ActivityNet's `interpolated_prec_rec`: area under the precision-recall curve with
/// precision made monotone from the right.
fn interpolated_ap(precision: &[f64], recall: &[f64]) -> f64 {
    let mut mprec = Vec::with_capacity(precision.len() + 2);
    mprec.push(0.0);
    mprec.extend_from_slice(precision);
    mprec.push(0.0);
    let mut mrec = Vec::with_capacity(recall.len() + 2);
    mrec.push(0.0);
    mrec.extend_from_slice(recall);
    mrec.push(1.0);
    for i in (0..mprec.len() - 1).rev() {
        mprec[i] = mprec[i].max(mprec[i + 1]);
    }
    (1..mrec.len())
        .filter(|&i| mrec[i] != mrec[i - 1])
        .map(|i| (mrec[i] - mrec[i - 1]) * mprec[i])
        .sum()
}

/// The ground-truth span of each instruction (`None` for an instruction with no section).
pub fn instruction_spans(gt: &Truth, instructions: usize) -> Vec<Option<(TimeNs, TimeNs)>> {
    let mut spans: Vec<Option<(TimeNs, TimeNs)>> = vec![None; instructions];
    for s in &gt.sections {
        if let Some(j) = s.instruction.filter(|&j| j < instructions) {
            spans[j] = Some(match spans[j] {
                None => (s.start_ns, s.end_ns),
                Some((a, b)) => (a.min(s.start_ns), b.max(s.end_ns)),
            });
        }
    }
    spans
}

/// The caption of the ground-truth section each segment overlaps most ("nothing" for none).
pub fn captions_for_segments(sections: &[Section], segments: &[Segment]) -> Vec<String> {
    segments
        .iter()
        .map(|seg| {
            let mut best: Option<(TimeNs, &Section)> = None;
            for s in sections {
                let overlap = seg.end_ns.min(s.end_ns) - seg.start_ns.max(s.start_ns);
                if overlap > 0 && best.is_none_or(|(o, _)| overlap > o) {
                    best = Some((overlap, s));
                }
            }
            best.map(|(_, s)| s.caption.clone())
                .unwrap_or_else(|| NOTHING.to_owned())
        })
        .collect()
}

/// Errors of a matching evaluation; each names the demonstration.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The demonstration has no ground-truth sections.
    #[error("{demo}: no ground-truth sections to evaluate against")]
    NoGroundTruth {
        /// The demonstration's name (file).
        demo: String,
    },
    /// The demonstration has no instructions.
    #[error("{demo}: no instructions")]
    NoInstructions {
        /// The demonstration's name (file).
        demo: String,
    },
    /// Splitting failed.
    #[error("{demo}: {method} splitting: {source}")]
    Split {
        /// The demonstration's name (file).
        demo: String,
        /// Which splitter.
        method: String,
        /// What went wrong.
        source: SplitError,
    },
    /// The describer could not describe the segments.
    #[error("{demo}: describing: {message}")]
    Describe {
        /// The demonstration's name (file).
        demo: String,
        /// What went wrong.
        message: String,
    },
    /// A coefficient or sentence is invalid.
    #[error("{demo}: {source}")]
    Match {
        /// The demonstration's name (file).
        demo: String,
        /// What went wrong.
        source: MatchError,
    },
}

/// How one demonstration fared under one splitter.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct DemoResult {
    /// The demonstration's name (file).
    pub demo: String,
    /// Number of segments the splitter made.
    pub segments: usize,
    /// IoU of each instruction's matched section with its ground truth (`None` when either is
    /// missing).
    pub iou: Vec<Option<f64>>,
    /// Why matching produced nothing, if it did not (e.g. fewer segments than instructions).
    pub failure: Option<String>,
}

/// The scores of one splitter.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct MethodScore {
    /// The splitter ("velocity" or "uniform 0.5 s").
    pub method: String,
    /// AP at each threshold of [`IOU_THRESHOLDS`] (`None` without ground truth).
    pub ap: Vec<Option<f64>>,
    /// Number of predictions (matched sections).
    pub predictions: usize,
    /// Number of ground-truth instruction sections.
    pub ground_truth: usize,
    /// Per-demonstration details.
    pub demos: Vec<DemoResult>,
}

/// The Table II comparison.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct MatchEvaluation {
    /// The IoU thresholds.
    pub thresholds: Vec<f64>,
    /// One row per splitter.
    pub methods: Vec<MethodScore>,
}

/// A way to split a demonstration for the evaluation.
#[derive(Clone, Debug)]
pub enum Splitter {
    /// Velocity splitting.
    Velocity(VelocityParams),
    /// Uniform splitting.
    Uniform(UniformParams),
}

impl Splitter {
    /// The row name in the table.
    pub fn name(&self) -> String {
        match self {
            Splitter::Velocity(_) => "velocity".to_owned(),
            Splitter::Uniform(p) => format!("uniform {} s", p.period_s),
        }
    }

    fn split(&self, demo: &Demonstration) -> Result<Vec<Segment>, SplitError> {
        Ok(match self {
            Splitter::Velocity(p) => split_velocity(demo, p)?.segments,
            Splitter::Uniform(p) => split_uniform(demo, p)?.segments,
        })
    }
}

/// The paper's two splitters: velocity (default parameters) and uniform every 0.5 s.
pub fn paper_splitters() -> Vec<Splitter> {
    vec![
        Splitter::Velocity(VelocityParams::default()),
        Splitter::Uniform(UniformParams::default()),
    ]
}

/// Scores matching on named demonstrations for each splitter, with ground-truth captions as
/// descriptions (see the module docs).
pub fn evaluate(
    demos: &[(String, Demonstration)],
    splitters: &[Splitter],
    matcher: &Matcher,
) -> Result<MatchEvaluation, EvalError> {
    evaluate_with(demos, splitters, matcher, &|demo, segments| {
        let gt = demo.truth.as_ref().map(|g| &g.sections[..]).unwrap_or(&[]);
        Ok(captions_for_segments(gt, segments))
    })
}

/// One description per segment of a demonstration (a describer, or the ground truth).
pub type DescribeFn<'a> = dyn Fn(&Demonstration, &[Segment]) -> Result<Vec<String>, String> + 'a;

/// Scores matching as [`evaluate`] does, with descriptions from `describe` instead of the
/// ground-truth captions.
pub fn evaluate_with(
    demos: &[(String, Demonstration)],
    splitters: &[Splitter],
    matcher: &Matcher,
    describe: &DescribeFn,
) -> Result<MatchEvaluation, EvalError> {
    let mut truth = Vec::new();
    for (d, (name, demo)) in demos.iter().enumerate() {
        let gt = demo
            .truth
            .as_ref()
            .filter(|g| !g.sections.is_empty())
            .ok_or_else(|| EvalError::NoGroundTruth { demo: name.clone() })?;
        if demo.instructions.is_empty() {
            return Err(EvalError::NoInstructions { demo: name.clone() });
        }
        for (j, span) in instruction_spans(gt, demo.instructions.len())
            .into_iter()
            .enumerate()
        {
            if let Some((s, e)) = span {
                truth.push(TruthSpan {
                    demo: d,
                    instruction: j,
                    start_ns: s,
                    end_ns: e,
                });
            }
        }
    }
    let mut methods = Vec::new();
    for splitter in splitters {
        let mut predictions = Vec::new();
        let mut results = Vec::new();
        for (d, (name, demo)) in demos.iter().enumerate() {
            let segments = splitter.split(demo).map_err(|source| EvalError::Split {
                demo: name.clone(),
                method: splitter.name(),
                source,
            })?;
            let captions = describe(demo, &segments).map_err(|message| EvalError::Describe {
                demo: name.clone(),
                message,
            })?;
            let spans = instruction_spans(
                demo.truth.as_ref().unwrap_or(&Truth::default()),
                demo.instructions.len(),
            );
            let mut result = DemoResult {
                demo: name.clone(),
                segments: segments.len(),
                iou: vec![None; demo.instructions.len()],
                failure: None,
            };
            match matcher.match_segments(&demo.instructions, &captions, &segments) {
                Ok(m) => {
                    for s in &m.sections {
                        result.iou[s.instruction] =
                            spans[s.instruction].map(|g| temporal_iou((s.start_ns, s.end_ns), g));
                        predictions.push(Prediction {
                            demo: d,
                            instruction: s.instruction,
                            start_ns: s.start_ns,
                            end_ns: s.end_ns,
                            confidence: s.confidence,
                        });
                    }
                }
                Err(e @ MatchError::TooFewDescriptions { .. }) => {
                    result.failure = Some(e.to_string())
                }
                Err(source) => {
                    return Err(EvalError::Match {
                        demo: name.clone(),
                        source,
                    })
                }
            }
            results.push(result);
        }
        methods.push(MethodScore {
            method: splitter.name(),
            ap: IOU_THRESHOLDS
                .iter()
                .map(|&t| average_precision(&predictions, &truth, t))
                .collect(),
            predictions: predictions.len(),
            ground_truth: truth.len(),
            demos: results,
        });
    }
    Ok(MatchEvaluation {
        thresholds: IOU_THRESHOLDS.to_vec(),
        methods,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::{s_to_ns, HandSample, Observation};
    use crate::language::{Embeddings, Tokenizer, Wmd, WmdOptions};
    use crate::matching::MatchParams;

    const S: i64 = 1_000_000_000;

    fn pred(demo: usize, instruction: usize, s: f64, e: f64, confidence: f64) -> Prediction {
        Prediction {
            demo,
            instruction,
            start_ns: s_to_ns(s),
            end_ns: s_to_ns(e),
            confidence,
        }
    }

    fn truth(demo: usize, instruction: usize, s: f64, e: f64) -> TruthSpan {
        TruthSpan {
            demo,
            instruction,
            start_ns: s_to_ns(s),
            end_ns: s_to_ns(e),
        }
    }

    #[test]
    fn iou_hand_worked() {
        assert_eq!(temporal_iou((0, 10), (0, 10)), 1.0);
        assert_eq!(temporal_iou((0, 10), (5, 15)), 5.0 / 15.0);
        assert_eq!(temporal_iou((0, 10), (10, 20)), 0.0);
        assert_eq!(temporal_iou((0, 10), (2, 4)), 0.2);
        assert_eq!(temporal_iou((3, 3), (3, 3)), 0.0);
    }

    #[test]
    fn ap_hand_worked() {
        // Three ground truths; four predictions ranked TP, FP, TP, FP (IoU 1, 0.5, 0.9, 0).
        // Precision 1, 1/2, 2/3, 1/2 at recall 1/3, 1/3, 2/3, 2/3. Interpolated: 1 on
        // (0, 1/3], 2/3 on (1/3, 2/3], 0 on (2/3, 1]: AP = (1 + 2/3) / 3 = 5/9.
        let t = [
            truth(0, 0, 0.0, 2.0),
            truth(0, 1, 2.0, 4.0),
            truth(1, 0, 0.0, 1.0),
        ];
        let p = [
            pred(0, 0, 0.0, 2.0, 0.9),
            pred(0, 1, 2.0, 6.0, 0.8), // IoU 2/4 = 0.5
            pred(1, 0, 0.0, 0.9, 0.7), // IoU 0.9
            pred(1, 1, 0.0, 1.0, 0.6), // no ground truth for instruction 1 of demo 1
        ];
        let ap = average_precision(&p, &t, 0.75).unwrap();
        assert!((ap - 5.0 / 9.0).abs() < 1e-12, "{ap}");
        // At 0.5 the second is a TP too: precision 1, 1, 1, 3/4 at recall 1/3, 2/3, 1, 1: AP 1.
        assert!((average_precision(&p, &t, 0.5).unwrap() - 1.0).abs() < 1e-12);
        // At 0.95 only the first: AP = 1/3.
        assert!((average_precision(&p, &t, 0.95).unwrap() - 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn ap_ranks_by_confidence() {
        // The same predictions with the FP ranked first: precision 0, 1/2, 2/3 at recall 0,
        // 1/2, 1 -> interpolated 2/3 on (0, 1]: AP = 2/3.
        let t = [truth(0, 0, 0.0, 1.0), truth(0, 1, 1.0, 2.0)];
        let p = [
            pred(0, 0, 0.0, 1.0, 0.5),
            pred(0, 1, 1.0, 2.0, 0.4),
            pred(0, 2, 5.0, 6.0, 0.9),
        ];
        assert!((average_precision(&p, &t, 0.5).unwrap() - 2.0 / 3.0).abs() < 1e-12);
        // Missing predictions cap recall: one TP of two ground truths -> AP 1/2.
        assert!((average_precision(&p[..1], &t, 0.5).unwrap() - 0.5).abs() < 1e-12);
        assert_eq!(average_precision(&[], &t, 0.5), Some(0.0));
        assert_eq!(average_precision(&p, &[], 0.5), None);
    }

    #[test]
    fn ap_is_the_same_for_any_confidence_that_falls_with_the_cost() {
        // AP uses only the ranking of the predictions, so the project's confidence 1/(1+cost)
        // gives the same AP as ranking by the DP cost itself (or by exp(-cost)): the choice,
        // which the paper does not state, has no effect on Table II.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..200 {
            let truths: Vec<TruthSpan> = (0..4)
                .flat_map(|d| (0..3).map(move |i| (d, i)))
                .map(|(d, i)| truth(d, i, i as f64 * 2.0, i as f64 * 2.0 + 1.5))
                .collect();
            let preds: Vec<(Prediction, f64)> = (0..12)
                .map(|k| {
                    let (s, len, cost) = (next() * 6.0, 0.5 + next() * 2.0, next() * 4.0);
                    (pred(k / 3, k % 3, s, s + len, 0.0), cost)
                })
                .collect();
            let with = |f: &dyn Fn(f64) -> f64| -> Vec<Prediction> {
                preds
                    .iter()
                    .map(|(p, c)| Prediction {
                        confidence: f(*c),
                        ..p.clone()
                    })
                    .collect()
            };
            for iou in [0.5, 0.75, 0.95] {
                let ours = average_precision(&with(&|c| 1.0 / (1.0 + c)), &truths, iou);
                assert_eq!(ours, average_precision(&with(&|c| -c), &truths, iou));
                assert_eq!(
                    ours,
                    average_precision(&with(&|c| (-c).exp()), &truths, iou)
                );
            }
        }
    }

    #[test]
    fn a_ground_truth_is_taken_once() {
        // Two predictions of the same instruction (as from two runs merged): one TP, one FP.
        let t = [truth(0, 0, 0.0, 1.0)];
        let p = [pred(0, 0, 0.0, 1.0, 0.9), pred(0, 0, 0.0, 1.0, 0.8)];
        assert!((average_precision(&p, &t, 0.5).unwrap() - 1.0).abs() < 1e-12);
        let p = [pred(0, 0, 0.0, 3.0, 0.9), pred(0, 0, 0.0, 1.0, 0.8)];
        // First ranked is an FP (IoU 1/3), second TP: precision 0, 1/2 at recall 0, 1 -> 1/2.
        assert!((average_precision(&p, &t, 0.5).unwrap() - 0.5).abs() < 1e-12);
    }

    fn section(s: f64, e: f64, caption: &str, instruction: Option<usize>) -> Section {
        Section {
            start_ns: s_to_ns(s),
            end_ns: s_to_ns(e),
            caption: caption.into(),
            instruction,
        }
    }

    #[test]
    fn captions_by_largest_overlap() {
        let sections = [
            section(0.0, 1.0, "open", Some(0)),
            section(1.0, 3.0, "take", Some(1)),
        ];
        let seg = |s: f64, e: f64| Segment {
            index: 0,
            start_frame: 0,
            end_frame: 1,
            start_ns: s_to_ns(s),
            end_ns: s_to_ns(e),
        };
        let segs = [
            seg(0.0, 0.6),
            seg(0.6, 1.5),
            seg(1.5, 3.0),
            seg(3.0, 4.0),
            seg(0.5, 1.5),
        ];
        assert_eq!(
            captions_for_segments(&sections, &segs),
            ["open", "take", "take", "nothing", "open"]
        );
    }

    #[test]
    fn instruction_spans_are_unions() {
        let gt = Truth {
            sections: vec![
                section(0.0, 1.0, "grasp the handle", Some(0)),
                section(1.0, 2.5, "pull the door", Some(0)),
                section(2.5, 3.0, "nothing", None),
                section(3.0, 4.0, "take the cup", Some(1)),
            ],
            ..Default::default()
        };
        assert_eq!(
            instruction_spans(&gt, 3),
            [Some((0, 5 * S / 2)), Some((3 * S, 4 * S)), None]
        );
    }

    /// A right hand that moves 0.25 m along x in each section, with a smoothstep profile: it
    /// stops exactly at every section boundary, so velocity splitting finds the boundaries.
    fn synthetic_demo() -> Demonstration {
        let bounds = [0.0, 2.8, 6.1, 8.0, 11.1, 13.8];
        let captions = [
            ("open the door of the microwave", Some(0)),
            ("take the cup from the table", Some(1)),
            ("nothing", None),
            ("put the cup in the microwave", Some(2)),
            ("close the door of the microwave", Some(3)),
        ];
        let mut right = Vec::new();
        let frames = (bounds[5] * 30.0) as usize;
        for f in 0..=frames {
            let t = f as f64 / 30.0;
            let k = bounds.windows(2).position(|w| t < w[1]).unwrap_or(4);
            let u = ((t - bounds[k]) / (bounds[k + 1] - bounds[k])).clamp(0.0, 1.0);
            let x = 0.25 * k as f64 + 0.25 * u * u * (3.0 - 2.0 * u);
            right.push(HandSample {
                t_ns: s_to_ns(t),
                position: [x, 0.0, 1.0],
                confidence: 1.0,
            });
        }
        Demonstration {
            observation: Observation {
                right,
                instructions: vec![
                    "open the microwave door".into(),
                    "take the cup".into(),
                    "put the cup into the microwave".into(),
                    "close the microwave door".into(),
                ],
                ..Default::default()
            },
            truth: Some(Truth {
                sections: captions
                    .iter()
                    .enumerate()
                    .map(|(k, (c, i))| section(bounds[k], bounds[k + 1], c, *i))
                    .collect(),
                ..Default::default()
            }),
        }
    }

    #[test]
    fn velocity_splitting_recovers_the_sections_uniform_does_not() {
        let matcher = Matcher::new(
            Wmd::new(
                Embeddings::embedded(),
                Tokenizer::default(),
                WmdOptions::default(),
            ),
            MatchParams::default(),
        );
        let demos = vec![("synthetic".to_owned(), synthetic_demo())];
        let ev = evaluate(&demos, &paper_splitters(), &matcher).unwrap();
        let (vel, uni) = (&ev.methods[0], &ev.methods[1]);
        assert_eq!(
            (vel.method.as_str(), uni.method.as_str()),
            ("velocity", "uniform 0.5 s")
        );
        assert_eq!((vel.predictions, vel.ground_truth), (4, 4));
        for iou in &vel.demos[0].iou {
            assert!(iou.unwrap() > 0.95, "{:?}", vel.demos[0]);
        }
        assert_eq!(vel.ap, [Some(1.0), Some(1.0), Some(1.0)]);
        // Uniform splits every 0.5 s miss boundaries at 2.8, 6.1, 8.0 (hit), 11.1 by up to
        // 0.2 s: every section still overlaps its truth by > 0.75, none by > 0.95 except
        // perhaps by luck; AP falls at the strict threshold.
        assert_eq!(uni.ap[0], Some(1.0));
        assert!(uni.ap[2].unwrap() < 1.0, "{:?}", uni);
    }

    #[test]
    fn demos_without_ground_truth_are_errors() {
        let matcher = Matcher::new(
            Wmd::new(
                Embeddings::embedded(),
                Tokenizer::default(),
                WmdOptions::default(),
            ),
            MatchParams::default(),
        );
        let mut d = synthetic_demo();
        d.truth = None;
        let e = evaluate(&[("a.mcap".into(), d)], &paper_splitters(), &matcher).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a.mcap: no ground-truth sections to evaluate against"
        );
    }
}
