//! Velocity splitting on trajectories built from known minimum-jerk reaches, against the
//! known boundaries, and the uniform baseline on the same data.

use lfo::demo::{s_to_ns, Demonstration, Observation, TimeNs};
use lfo::split::eval::score_change_points;
use lfo::split::{split_uniform, split_velocity, HandChoice, UniformParams, VelocityParams};
use lfo::synth::reaches::{sample_hand, trajectory, Noise, Reach};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Back-to-back reaches (no rest), so the speed is zero only at each boundary, with lengths
/// and durations of everyday reaches.
fn reaches(rng: &mut ChaCha8Rng, n: usize) -> Vec<Reach> {
    let mut p = [0.0, 0.0, 1.0];
    (0..n)
        .map(|i| {
            let len = rng.random_range(0.25..0.5);
            let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            // Alternate out and back so the hand stays in a 1 m box.
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            p = [
                p[0] + sign * len * ang.cos().abs(),
                p[1] + len * ang.sin() * 0.5,
                p[2],
            ];
            Reach {
                to: p,
                duration_s: rng.random_range(0.6..1.2),
                dwell_s: 0.0,
            }
        })
        .collect()
}

fn demo_of(reaches: &[Reach], noise: &Noise, seed: u64) -> (Demonstration, Vec<TimeNs>) {
    demo_at(reaches, noise, seed, 30.0)
}

/// The right hand doing `reaches`, sampled at `rate_hz`, and the reaches' boundaries.
fn demo_at(
    reaches: &[Reach],
    noise: &Noise,
    seed: u64,
    rate_hz: f64,
) -> (Demonstration, Vec<TimeNs>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let start = [0.0, 0.0, 1.0];
    let right = sample_hand(start, reaches, rate_hz, noise, &mut rng);
    let (_, ends) = trajectory(start, reaches);
    let last = right.last().unwrap().t_ns;
    let boundaries = ends
        .iter()
        .map(|&t| s_to_ns(t))
        .filter(|&t| t < last - 100_000_000)
        .collect();
    let demo = Demonstration {
        observation: Observation {
            right,
            ..Default::default()
        },
        truth: None,
    };
    (demo, boundaries)
}

/// For each boundary, the distance in frames (at 30 Hz) to the nearest split point.
fn frame_errors(boundaries: &[TimeNs], splits: &[TimeNs]) -> Vec<f64> {
    boundaries
        .iter()
        .map(|&b| {
            splits
                .iter()
                .map(|&s| (s - b).abs() as f64 / 1e9 * 30.0)
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// Split errors (frames) at every boundary and the number of splits, over several seeds.
fn errors_over_seeds(noise: Noise, seeds: std::ops::Range<u64>) -> (Vec<f64>, usize, usize) {
    let params = VelocityParams::default();
    let (mut errors, mut splits_n, mut stray_n) = (Vec::new(), 0, 0);
    for seed in seeds {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let r = reaches(&mut rng, 12);
        let (demo, boundaries) = demo_of(&r, &noise, seed);
        let segs = split_velocity(&demo, &params).unwrap();
        let splits = segs.split_times_ns();
        errors.extend(frame_errors(&boundaries, &splits));
        splits_n += splits.len();
        stray_n += frame_errors(&splits, &boundaries)
            .into_iter()
            .filter(|&e| e > 3.0)
            .count();
    }
    (errors, splits_n, stray_n)
}

fn fraction_within(errors: &[f64], frames: f64) -> f64 {
    errors.iter().filter(|&&e| e <= frames + 1e-6).count() as f64 / errors.len() as f64
}

#[test]
fn splits_fall_within_one_frame_of_reach_boundaries_without_noise() {
    let (errors, splits, stray) = errors_over_seeds(Noise::NONE, 0..20);
    let worst = errors.iter().copied().fold(0.0, f64::max);
    assert!(
        worst <= 1.0,
        "a boundary is {worst:.2} frames from the nearest split"
    );
    assert_eq!(splits, errors.len(), "one split per boundary");
    assert_eq!(stray, 0);
}

/// With 5 mm of jitter per axis the hand moves less than the jitter within about 0.1 s of a
/// stop, so no detector places every split within one frame: a least-squares fit of the stop
/// model started at the true boundary does so for 77% of them (examples/explore_stop.rs).
/// The splits are held to that, to the paper's +-0.1 s tolerance, and to few spurious splits.
#[test]
fn splits_stay_near_reach_boundaries_with_5mm_noise() {
    let (errors, splits, stray) = errors_over_seeds(Noise::jitter(0.005), 100..140);
    let mut sorted = errors.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    assert!(median <= 0.75, "median error {median:.2} frames");
    assert!(
        fraction_within(&errors, 1.0) >= 0.70,
        "{:.3} within one frame",
        fraction_within(&errors, 1.0)
    );
    assert!(
        fraction_within(&errors, 3.0) >= 0.99,
        "{:.3} within 0.1 s",
        fraction_within(&errors, 3.0)
    );
    assert!(
        splits <= errors.len() + errors.len() / 50,
        "{splits} splits for {} boundaries",
        errors.len()
    );
    assert!(
        stray <= errors.len() / 50,
        "{stray} splits away from any boundary"
    );
}

/// The stop-model localisation is what puts splits within a frame: without it the moving
/// average's bias toward the slower side of a stop leaves some splits two frames off.
#[test]
fn localisation_beats_the_plain_smoothed_minimum() {
    let mut plain = Vec::new();
    for seed in 0..20 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let r = reaches(&mut rng, 12);
        let (demo, boundaries) = demo_of(&r, &Noise::NONE, seed);
        let p = VelocityParams {
            localize: false,
            ..Default::default()
        };
        let segs = split_velocity(&demo, &p).unwrap();
        plain.extend(frame_errors(&boundaries, &segs.split_times_ns()));
    }
    let (localized, _, _) = errors_over_seeds(Noise::NONE, 0..20);
    assert!(fraction_within(&plain, 1.0) < 0.95);
    assert_eq!(fraction_within(&localized, 1.0), 1.0);
}

#[test]
fn uniform_sampling_scores_clearly_worse_on_the_same_data() {
    let margin = 100_000_000; // 0.1 s, the paper's margin
    let (mut v, mut u) = (Default::default(), Default::default());
    for seed in 200..230 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let r = reaches(&mut rng, 12);
        let (demo, truth) = demo_of(&r, &Noise::jitter(0.005), seed);
        let vs = split_velocity(&demo, &VelocityParams::default()).unwrap();
        let us = split_uniform(&demo, &UniformParams::default()).unwrap();
        lfo::split::eval::ChangePointScore::add(
            &mut v,
            &score_change_points(&truth, &vs.split_times_ns(), margin),
        );
        lfo::split::eval::ChangePointScore::add(
            &mut u,
            &score_change_points(&truth, &us.split_times_ns(), margin),
        );
    }
    let (vr, vf) = (v.recall().unwrap(), v.false_positive_rate().unwrap());
    let (ur, uf) = (u.recall().unwrap(), u.false_positive_rate().unwrap());
    assert!(vr > 0.95 && vf < 0.05, "velocity recall {vr}, FPR {vf}");
    assert!(
        ur < vr - 0.3 && uf > vf + 0.3,
        "uniform recall {ur}, FPR {uf}"
    );
}

#[test]
fn both_hands_union_finds_each_hands_boundaries() {
    let noise = Noise::jitter(0.003);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let right_reaches = reaches(&mut rng, 8);
    let (mut demo, right_b) = demo_of(&right_reaches, &noise, 1);
    // The left hand moves with different timing.
    let mut left_reaches = reaches(&mut rng, 8);
    for r in &mut left_reaches {
        r.duration_s *= 0.83;
    }
    let (left_demo, left_b) = demo_of(&left_reaches, &noise, 2);
    demo.left = left_demo.observation.right;
    let segs = split_velocity(
        &demo,
        &VelocityParams {
            hand: HandChoice::Both,
            ..Default::default()
        },
    )
    .unwrap();
    let splits = segs.split_times_ns();
    let near = |b: &[TimeNs]| {
        frame_errors(b, &splits)
            .iter()
            .filter(|&&e| e <= 1.0 + 1e-6)
            .count()
    };
    // Boundaries of the two hands closer than the minimum separation merge into one split.
    let mut all: Vec<TimeNs> = right_b.iter().chain(&left_b).copied().collect();
    all.sort();
    let merged = all.windows(2).filter(|w| w[1] - w[0] < 250_000_000).count();
    assert!(near(&right_b) + near(&left_b) >= right_b.len() + left_b.len() - 2 * merged);
    assert!(near(&right_b) >= right_b.len() - merged);
}

#[test]
fn short_tracking_gaps_are_bridged_and_long_ones_reported() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let r = reaches(&mut rng, 10);
    let (clean, _) = demo_of(&r, &Noise::NONE, 3);
    let base = split_velocity(&clean, &VelocityParams::default()).unwrap();

    // Short: 6 low-confidence frames (0.2 s) with garbage positions, and 3 dropped frames.
    let mut short = clean.clone();
    for s in &mut short.right[100..106] {
        s.confidence = 0.1;
        s.position = [9.0, 9.0, 9.0];
    }
    short.right.drain(200..203);
    let segs = split_velocity(&short, &VelocityParams::default()).unwrap();
    assert!(segs.gaps.is_empty());
    assert_eq!(segs.bridged_frames, 6);
    let base_t = base.split_times_ns();
    for t in segs.split_times_ns() {
        let nearest = base_t.iter().map(|&b| (b - t).abs()).min().unwrap();
        assert!(nearest <= 34_000_000, "split at {t} moved by {nearest} ns");
    }

    // Long: 1.2 s without tracking is reported, and splits the demonstration at both ends.
    let mut long = clean.clone();
    let (a, b) = (150, 186);
    long.right.drain(a + 1..b);
    let segs = split_velocity(&long, &VelocityParams::default()).unwrap();
    assert_eq!(segs.gaps.len(), 1);
    let g = segs.gaps[0];
    assert_eq!(
        (g.start_ns, g.end_ns),
        (long.right[a].t_ns, long.right[a + 1].t_ns)
    );
    let splits = segs.split_times_ns();
    assert!(splits.contains(&g.start_ns) && splits.contains(&g.end_ns));
    assert!(!splits.iter().any(|&t| t > g.start_ns && t < g.end_ns));
}

/// Split times of the right hand of `demo` with the default parameters.
fn split_times(demo: &Demonstration) -> Vec<TimeNs> {
    split_velocity(demo, &VelocityParams::default())
        .unwrap()
        .split_times_ns()
}

/// The thresholds are relative to the track's own speed scale: the same reaches in
/// millimetres split at the same instants as in metres, and so does a 2-D image track of
/// them in pixels (a pinhole camera looking down at them obliquely, 500 px focal length),
/// each boundary within a frame.
#[test]
fn splitting_is_free_of_the_tracks_unit() {
    for seed in 0..10 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let r = reaches(&mut rng, 12);
        let (demo, boundaries) = demo_of(&r, &Noise::NONE, seed);
        let metres = split_times(&demo);
        let mut mm = demo.clone();
        for s in &mut mm.observation.right {
            s.position = s.position.map(|v| v * 1000.0);
        }
        assert_eq!(split_times(&mm), metres, "seed {seed}: millimetres");
        let mut px = demo.clone();
        for s in &mut px.observation.right {
            let [x, y, _] = s.position;
            let depth = 2.0 + 0.5 * x;
            s.position = [500.0 * x / depth + 320.0, 500.0 * y / depth + 240.0, 0.0];
        }
        let image = split_times(&px);
        assert_eq!(image.len(), boundaries.len(), "seed {seed}: {image:?}");
        let worst = frame_errors(&boundaries, &image)
            .into_iter()
            .fold(0.0, f64::max);
        assert!(
            worst <= 1.0,
            "seed {seed}: a boundary {worst:.2} frames off in pixels"
        );
    }
}

/// Tracks sampled at 10, 30, 60 and 120 Hz split at every boundary and nowhere else, each
/// boundary within a frame of its rate or 1/30 s, whichever is longer.
#[test]
fn splitting_works_from_10_to_120_hz() {
    for rate in [10.0, 30.0, 60.0, 120.0] {
        for seed in 0..10 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let r = reaches(&mut rng, 12);
            let (demo, boundaries) = demo_at(&r, &Noise::NONE, seed, rate);
            let splits = split_times(&demo);
            assert_eq!(
                splits.len(),
                boundaries.len(),
                "{rate} Hz, seed {seed}: {splits:?}"
            );
            let tolerance_s = (1.0 / rate).max(1.0 / 30.0) + 1e-9;
            for b in &boundaries {
                let off = splits.iter().map(|s| (s - b).abs()).min().unwrap() as f64 * 1e-9;
                assert!(
                    off <= tolerance_s,
                    "{rate} Hz, seed {seed}: a boundary {off:.3} s off"
                );
            }
        }
    }
}
