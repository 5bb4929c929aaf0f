//! Matching benchmarks: WMD pairs per second on 5-15 word sentences with the embedded vectors
//! (compare with `tools/bench/wmd_gensim.py` on the same pairs), and the whole match of 20
//! instructions against 60 descriptions (distance matrix + DP).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use lfo::language::{Embeddings, Tokenizer, Wmd, WmdOptions};
use lfo::matching::{MatchParams, Matcher};
use lfo::split::Segment;
use std::hint::black_box;

const SENTENCES: &str = include_str!("../data/language/sentences.txt");

fn sentences() -> Vec<String> {
    SENTENCES
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(str::to_owned)
        .collect()
}

/// All pairs i < j of the sentence file (the pairs `wmd_gensim.py` times).
fn pairs(s: &[String]) -> Vec<(usize, usize)> {
    (0..s.len())
        .flat_map(|i| (i + 1..s.len()).map(move |j| (i, j)))
        .collect()
}

fn bench_wmd(c: &mut Criterion) {
    let wmd = Wmd::new(
        Embeddings::embedded(),
        Tokenizer::default(),
        WmdOptions::default(),
    );
    let s = sentences();
    let pairs = pairs(&s);
    let tokens: Vec<Vec<String>> = s.iter().map(|x| Tokenizer::default().tokenize(x)).collect();
    let docs: Vec<_> = tokens.iter().map(|t| wmd.document_from_tokens(t)).collect();
    let mut g = c.benchmark_group("wmd");
    g.throughput(Throughput::Elements(pairs.len() as u64));
    // As gensim's wmdistance is called: two token lists in, a distance out.
    g.bench_function("pairs_from_tokens", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &(i, j) in &pairs {
                let (a, bb) = (
                    wmd.document_from_tokens(&tokens[i]),
                    wmd.document_from_tokens(&tokens[j]),
                );
                sum += wmd.distance(&a, &bb);
            }
            black_box(sum)
        })
    });
    // Documents built once (as the matcher does).
    g.bench_function("pairs_prebuilt_documents", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &(i, j) in &pairs {
                sum += wmd.distance(&docs[i], &docs[j]);
            }
            black_box(sum)
        })
    });
    g.bench_function("pairs_relaxed", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for &(i, j) in &pairs {
                sum += wmd.relaxed(&docs[i], &docs[j]);
            }
            black_box(sum)
        })
    });
    g.finish();
}

/// Deterministic, all-distinct action sentences of 4-9 words.
fn action_sentences(n: usize, seed: u64) -> Vec<String> {
    const VERBS: [&str; 12] = [
        "open", "close", "take", "put", "pick up", "move", "push", "pull", "lift", "place", "wipe",
        "turn",
    ];
    const OBJECTS: [&str; 10] = [
        "cup", "door", "bottle", "plate", "box", "drawer", "lid", "towel", "knob", "bowl",
    ];
    const PLACES: [&str; 8] = [
        "on the table",
        "into the microwave",
        "onto the shelf",
        "in the sink",
        "next to the fridge",
        "under the counter",
        "with the left hand",
        "towards the window",
    ];
    let mut state = seed;
    let mut next = |k: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % k
    };
    let mut out: Vec<String> = Vec::new();
    while out.len() < n {
        let s = format!(
            "{} the {} {}",
            VERBS[next(VERBS.len())],
            OBJECTS[next(OBJECTS.len())],
            PLACES[next(PLACES.len())]
        );
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

fn bench_match(c: &mut Criterion) {
    let matcher = Matcher::new(
        Wmd::new(
            Embeddings::embedded(),
            Tokenizer::default(),
            WmdOptions::default(),
        ),
        MatchParams::default(),
    );
    let instructions = action_sentences(20, 1);
    // 60 descriptions, every fifth "nothing", the others all different sentences.
    let mut others = action_sentences(48, 2).into_iter();
    let descriptions: Vec<String> = (0..60)
        .map(|k| {
            if k % 5 == 4 {
                "nothing".to_owned()
            } else {
                others.next().unwrap_or_default()
            }
        })
        .collect();
    let segments: Vec<Segment> = (0..60)
        .map(|i| Segment {
            index: i,
            start_frame: 15 * i,
            end_frame: 15 * (i + 1),
            start_ns: i as i64 * 500_000_000,
            end_ns: (i as i64 + 1) * 500_000_000,
        })
        .collect();
    c.bench_function("match_20x60", |b| {
        b.iter_batched(
            || (),
            |_| {
                black_box(
                    matcher
                        .match_segments(&instructions, &descriptions, &segments)
                        .map(|m| m.total_cost),
                )
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench_wmd, bench_match);
criterion_main!(benches);
