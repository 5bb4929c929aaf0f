//! Change-point metrics of the paper's section V-A, worked by hand and against a brute-force
//! maximum matching, and `lfo eval split` over a folder of demonstrations.

use super::video_common::assert_ok;
use lfo::demo::TimeNs;
use lfo::split::eval::score_change_points;
use proptest::prelude::*;

const MS: TimeNs = 1_000_000;
const MARGIN: TimeNs = 100 * MS;

#[test]
fn one_alarm_near_two_true_points_counts_once() {
    // True points 1.00 s and 1.12 s; one alarm at 1.06 s lies within 0.1 s of both.
    let s = score_change_points(&[1000 * MS, 1120 * MS], &[1060 * MS], MARGIN);
    assert_eq!((s.n_cp, s.n_al, s.n_cr), (2, 1, 1));
    assert_eq!(s.recall(), Some(0.5));
    assert_eq!(s.false_positive_rate(), Some(0.0));
}

#[test]
fn two_alarms_near_one_true_point_give_one_false_positive() {
    let s = score_change_points(&[2000 * MS], &[1950 * MS, 2080 * MS], MARGIN);
    assert_eq!((s.n_cp, s.n_al, s.n_cr), (1, 2, 1));
    assert_eq!(s.recall(), Some(1.0));
    assert_eq!(s.false_positive_rate(), Some(0.5));
}

#[test]
fn no_alarms_and_no_truth() {
    let s = score_change_points(&[1000 * MS, 3000 * MS], &[], MARGIN);
    assert_eq!(s.recall(), Some(0.0));
    assert_eq!(s.false_positive_rate(), None);
    let s = score_change_points(&[], &[1000 * MS], MARGIN);
    assert_eq!(s.recall(), None);
    assert_eq!(s.false_positive_rate(), Some(1.0));
}

#[test]
fn margin_is_inclusive_and_greedy_order_matters_not() {
    // Alarm exactly 0.1 s after the true point counts; 0.1 s + 1 ns does not.
    assert_eq!(score_change_points(&[0], &[MARGIN], MARGIN).n_cr, 1);
    assert_eq!(score_change_points(&[0], &[MARGIN + 1], MARGIN).n_cr, 0);
    // True points 1.0, 1.15; alarms 1.06 (near both) and 1.2 (near the second only). A
    // careless matcher gives 1.06 to the second point and loses the first; the maximum is 2.
    let s = score_change_points(&[1000 * MS, 1150 * MS], &[1200 * MS, 1060 * MS], MARGIN);
    assert_eq!(s.n_cr, 2);
}

/// Maximum one-to-one matching by brute force (independent of the greedy rule).
fn brute_force(truth: &[TimeNs], alarms: &[TimeNs], margin: TimeNs) -> usize {
    fn go(truth: &[TimeNs], alarms: &[TimeNs], used: &mut Vec<bool>, margin: TimeNs) -> usize {
        let Some((&t, rest)) = truth.split_first() else {
            return 0;
        };
        let mut best = go(rest, alarms, used, margin);
        for j in 0..alarms.len() {
            if !used[j] && (alarms[j] - t).abs() <= margin {
                used[j] = true;
                best = best.max(1 + go(rest, alarms, used, margin));
                used[j] = false;
            }
        }
        best
    }
    go(truth, alarms, &mut vec![false; alarms.len()], margin)
}

proptest! {
    #[test]
    fn greedy_equals_maximum_matching(
        truth in prop::collection::vec(0i64..3000, 0..7),
        alarms in prop::collection::vec(0i64..3000, 0..7),
    ) {
        let truth: Vec<TimeNs> = truth.into_iter().map(|t| t * MS).collect();
        let alarms: Vec<TimeNs> = alarms.into_iter().map(|t| t * MS).collect();
        let s = score_change_points(&truth, &alarms, MARGIN);
        prop_assert_eq!(s.n_cr, brute_force(&truth, &alarms, MARGIN));
        prop_assert!(s.n_cr <= s.n_cp.min(s.n_al));
        if let Some(r) = s.recall() { prop_assert!((0.0..=1.0).contains(&r)); }
    }
}

#[test]
fn eval_split_over_a_folder_prints_both_methods_and_the_curves() {
    let dir = tempfile::tempdir().unwrap();
    for seed in 0..4 {
        let demo = lfo::synth::reaches::random_demo(
            40.0,
            30.0,
            &lfo::synth::reaches::Noise::default(),
            seed,
        );
        lfo::demo::mcap::write(
            &demo,
            &dir.path().join(format!("d{seed}.mcap")),
            &Default::default(),
        )
        .unwrap();
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(["eval", "split", dir.path().to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["demos"], 4);
    let vr = v["velocity"]["recall"].as_f64().unwrap();
    let ur = v["uniform"]["recall"].as_f64().unwrap();
    let vf = v["velocity"]["false_positive_rate"].as_f64().unwrap();
    let uf = v["uniform"]["false_positive_rate"].as_f64().unwrap();
    assert!(
        vr > ur && vf < uf,
        "velocity {vr}/{vf} vs uniform {ur}/{uf}"
    );
    assert_eq!(v["velocity_curve"].as_array().unwrap().len(), 10);
    assert_eq!(v["uniform_curve"].as_array().unwrap().len(), 10);
    // A finer uniform grid raises recall and the false positive rate together.
    let curve = v["uniform_curve"].as_array().unwrap();
    let first = curve[0]["recall"].as_f64().unwrap();
    let last = curve[curve.len() - 1]["recall"].as_f64().unwrap();
    assert!(first > last);
    // A demonstration without ground truth named explicitly is an error.
    let plain = dir.path().join("plain.mcap");
    let mut demo = lfo::synth::reaches::random_demo(5.0, 30.0, &Default::default(), 9);
    demo.truth = None;
    lfo::demo::mcap::write(&demo, &plain, &Default::default()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_lfo"))
        .args(["eval", "split", plain.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no ground-truth change points"));
}
