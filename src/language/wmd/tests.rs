use super::*;
use proptest::prelude::*;

/// Brute force: the optimum of a transportation problem is attained at a basic feasible
/// solution, a spanning tree of n + m - 1 cells of the bipartite graph. Enumerate every
/// such cell set, solve for its (unique) flows by peeling leaves, keep the feasible ones.
fn brute_force(a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    let (n, m) = (a.len(), b.len());
    let cells = n * m;
    let k = n + m - 1;
    let mut best = f64::INFINITY;
    for mask in 0u32..(1u32 << cells) {
        if mask.count_ones() as usize != k {
            continue;
        }
        let basic: Vec<usize> = (0..cells).filter(|&x| mask >> x & 1 == 1).collect();
        let (mut ar, mut br) = (a.to_vec(), b.to_vec());
        let mut open = basic.clone();
        let mut flows = vec![0.0; cells];
        let mut ok = true;
        while !open.is_empty() {
            // A leaf: a row or column holding exactly one open cell.
            let leaf = open.iter().position(|&x| {
                let (i, j) = (x / m, x % m);
                open.iter().filter(|&&y| y / m == i).count() == 1
                    || open.iter().filter(|&&y| y % m == j).count() == 1
            });
            let Some(p) = leaf else {
                ok = false;
                break;
            };
            let x = open.remove(p);
            let (i, j) = (x / m, x % m);
            let row_leaf = open.iter().all(|&y| y / m != i);
            let f = if row_leaf { ar[i] } else { br[j] };
            flows[x] = f;
            ar[i] -= f;
            br[j] -= f;
        }
        if !ok || flows.iter().any(|&f| f < -1e-12) {
            continue;
        }
        if ar.iter().chain(&br).any(|r| r.abs() > 1e-9) {
            continue;
        }
        best = best.min(flows.iter().zip(c).map(|(f, c)| f * c).sum());
    }
    best
}

fn simplex_weights(raw: &[f64]) -> Vec<f64> {
    let s: f64 = raw.iter().sum();
    raw.iter().map(|x| x / s).collect()
}

#[test]
fn emd_hand_worked() {
    // Two points each; moving straight across costs 1 + 1, crossing costs 5 + 5.
    let c = [1.0, 5.0, 5.0, 1.0];
    assert!((emd(&[0.5, 0.5], &[0.5, 0.5], &c) - 1.0).abs() < 1e-12);
    // Unequal masses: 0.7 and 0.3 into 0.4 and 0.6 on the line 0, 1 -> 0, 1:
    // 0.4 stays at 0, 0.3 moves 0 -> 1 (cost 1), 0.3 stays at 1. Total 0.3.
    let c = [0.0, 1.0, 1.0, 0.0];
    assert!((emd(&[0.7, 0.3], &[0.4, 0.6], &c) - 0.3).abs() < 1e-12);
    // One side with a single point.
    assert!((emd(&[1.0], &[0.25, 0.75], &[2.0, 4.0]) - 3.5).abs() < 1e-12);
    assert_eq!(emd(&[], &[1.0], &[]), 0.0);
}

#[test]
fn emd_needs_a_reverse_arc() {
    // The greedy first path (0 -> 0, cost 0) must be partly undone for the optimum:
    // supply [0.5, 0.5], demand [0.5, 0.5], cost [[0, 1], [0, 10]]: the optimum sends
    // 0 -> 1 and 1 -> 0, cost 0.5 * 1 + 0.5 * 0 = 0.5.
    let c = [0.0, 1.0, 0.0, 10.0];
    assert!((emd(&[0.5, 0.5], &[0.5, 0.5], &c) - 0.5).abs() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn emd_matches_brute_force(
        n in 1usize..=3, m in 1usize..=4,
        raw_a in proptest::collection::vec(0.05f64..1.0, 3),
        raw_b in proptest::collection::vec(0.05f64..1.0, 4),
        raw_c in proptest::collection::vec(0.0f64..3.0, 12),
    ) {
        let a = simplex_weights(&raw_a[..n]);
        let b = simplex_weights(&raw_b[..m]);
        let c = &raw_c[..n * m];
        let want = brute_force(&a, &b, c);
        let got = emd(&a, &b, c);
        prop_assert!((got - want).abs() < 1e-9, "emd {} brute force {}", got, want);
        for plan in [transport_plan(&a, &b, c), transport_plan_ssp(&a, &b, c)] {
            for i in 0..n {
                let s: f64 = plan[i * m..(i + 1) * m].iter().sum();
                prop_assert!((s - a[i]).abs() < 1e-9);
            }
            for j in 0..m {
                let s: f64 = (0..n).map(|i| plan[i * m + j]).sum();
                prop_assert!((s - b[j]).abs() < 1e-9);
            }
            prop_assert!(plan.iter().all(|&f| f >= -1e-12));
            let cost: f64 = plan.iter().zip(c).map(|(f, c)| f * c).sum();
            prop_assert!((cost - want).abs() < 1e-9, "plan cost {} brute force {}", cost, want);
        }
        prop_assert!(relaxed_wmd(&a, &b, c) <= got + 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    /// Degenerate problems (equal masses, tied integer costs) stress the simplex's basis
    /// handling; the answer must still be the brute-force optimum.
    #[test]
    fn emd_on_degenerate_problems(
        n in 2usize..=3, m in 2usize..=4,
        raw_a in proptest::collection::vec(1u8..=2, 3),
        raw_b in proptest::collection::vec(1u8..=2, 4),
        raw_c in proptest::collection::vec(0u8..=2, 12),
    ) {
        let a = simplex_weights(&raw_a[..n].iter().map(|&x| f64::from(x)).collect::<Vec<_>>());
        let b = simplex_weights(&raw_b[..m].iter().map(|&x| f64::from(x)).collect::<Vec<_>>());
        let c: Vec<f64> = raw_c[..n * m].iter().map(|&x| f64::from(x)).collect();
        let want = brute_force(&a, &b, &c);
        prop_assert!((emd(&a, &b, &c) - want).abs() < 1e-9);
        let mut solver = EmdSolver::default();
        prop_assert!(solver.simplex(&a, &b, &c), "the simplex converges");
    }
}

#[test]
fn simplex_converges_on_sentence_pairs() {
    let w = Wmd::new(
        Embeddings::embedded(),
        Tokenizer::default(),
        WmdOptions::default(),
    );
    let docs: Vec<Document> = SENTENCES.iter().map(|s| w.document(s)).collect();
    let mut solver = EmdSolver::default();
    for a in &docs {
        for b in &docs {
            let c = w.cost_matrix(a, b);
            assert!(solver.simplex(&a.weights, &b.weights, &c));
            let simplex: f64 = solver.flow.iter().zip(&c).map(|(f, c)| f * c).sum();
            let ssp = transport_plan_ssp(&a.weights, &b.weights, &c);
            let ssp: f64 = ssp.iter().zip(&c).map(|(f, c)| f * c).sum();
            assert!((simplex - ssp).abs() < 1e-12, "{simplex} vs {ssp}");
        }
    }
}

fn toy() -> Embeddings {
    Embeddings::from_vectors(
        2,
        "toy",
        [
            ("open", vec![1.0, 0.0]),
            ("close", vec![0.0, 1.0]),
            ("door", vec![3.0, 4.0]),
            ("cup", vec![-2.0, 0.0]),
        ],
    )
    .unwrap()
}

#[test]
fn wmd_hand_worked_on_toy_vectors() {
    let e = toy();
    let raw = Wmd::new(
        &e,
        Tokenizer::default(),
        WmdOptions {
            normalize: false,
            no_words_distance: None,
        },
    );
    // "open the door" vs "close the door": door stays, half the mass moves open -> close.
    let d = raw.sentence_distance("open the door", "close the door");
    assert!((d - 0.5 * 2f64.sqrt()).abs() < 1e-12, "{d}");
    // Unit vectors: door = (0.6, 0.8), cup = (-1, 0).
    let unit = Wmd::new(&e, Tokenizer::default(), WmdOptions::default());
    let d = unit.sentence_distance("door", "cup");
    assert!(
        (d - (1.6f64.powi(2) + 0.8f64.powi(2)).sqrt()).abs() < 1e-6,
        "{d}"
    );
    // Repeated words weigh more: "open open close" vs "close" moves 2/3 of the mass.
    let d = raw.sentence_distance("open open close", "close");
    assert!((d - 2.0 / 3.0 * 2f64.sqrt()).abs() < 1e-12, "{d}");
}

#[test]
fn unknown_words_are_dropped_and_reported() {
    let e = toy();
    let w = Wmd::new(&e, Tokenizer::default(), WmdOptions::default());
    let d = w.document("open the fridge door");
    assert_eq!(d.words, ["open", "door"]);
    assert_eq!(d.unknown, ["fridge"]);
    assert_eq!(w.distance(&d, &w.document("open door")), 0.0);
}

#[test]
fn sentences_without_known_words_have_the_documented_distance() {
    let e = toy();
    let w = Wmd::new(&e, Tokenizer::default(), WmdOptions::default());
    assert_eq!(w.sentence_distance("the", "open door"), 2.0);
    assert_eq!(w.sentence_distance("fridge", "open door"), 2.0);
    assert_eq!(w.sentence_distance("fridge", "kettle"), 2.0);
    assert_eq!(w.sentence_distance("fridge", "Fridge!"), 0.0);
    let raw = Wmd::new(
        &e,
        Tokenizer::default(),
        WmdOptions {
            normalize: false,
            no_words_distance: None,
        },
    );
    assert_eq!(raw.sentence_distance("fridge", "door"), 10.0);
    let fixed = Wmd::new(
        &e,
        Tokenizer::default(),
        WmdOptions {
            normalize: true,
            no_words_distance: Some(1.25),
        },
    );
    assert_eq!(fixed.sentence_distance("", "door"), 1.25);
}

const SENTENCES: [&str; 10] = [
    "open the microwave door with the right hand",
    "take the cup from the table",
    "put the cup into the microwave",
    "close the microwave door",
    "pick up the red cup and move it to the left",
    "grasp the handle and pull the door open",
    "the person scratches his head",
    "wipe the table with a cloth",
    "push the door until it closes",
    "place the mug inside the oven",
];

#[test]
fn wmd_is_a_metric_on_samples() {
    let w = Wmd::new(
        Embeddings::embedded(),
        Tokenizer::default(),
        WmdOptions::default(),
    );
    let docs: Vec<Document> = SENTENCES.iter().map(|s| w.document(s)).collect();
    let n = docs.len();
    let mut d = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            d[i * n + j] = w.distance(&docs[i], &docs[j]);
        }
    }
    for i in 0..n {
        assert!(d[i * n + i].abs() < 1e-9, "identity {}", SENTENCES[i]);
        for j in 0..n {
            assert!((d[i * n + j] - d[j * n + i]).abs() < 1e-9, "symmetry");
            if i != j {
                assert!(d[i * n + j] > 0.05 && d[i * n + j] <= 2.0);
                assert!(w.relaxed(&docs[i], &docs[j]) <= d[i * n + j] + 1e-12);
            }
            for k in 0..n {
                assert!(
                    d[i * n + k] <= d[i * n + j] + d[j * n + k] + 1e-9,
                    "triangle"
                );
            }
        }
    }
    // Related sentences are closer than unrelated ones.
    assert!(d[2 * n + 9] < d[2 * n + 6]);
    assert!(d[3 * n + 8] < d[3 * n + 7]);
}
