//! Hand trajectories made of minimum-jerk reaches (Flash and Hogan 1985) with known
//! boundaries, and tracker-like noise.
//!
//! A minimum-jerk reach from `p0` to `p1` over `T` seconds follows
//! `p(t) = p0 + (p1 - p0) (10 s^3 - 15 s^4 + 6 s^5)` with `s = t / T`: its speed is
//! bell-shaped, zero at both ends, and peaks at `1.875 |p1 - p0| / T` in the middle.

use crate::demo::{
    s_to_ns, Demonstration, HandSample, Metadata, Observation, Reference, TimeNs, Truth,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Position along a minimum-jerk reach at normalised time `s` in [0, 1].
pub fn min_jerk(p0: [f64; 3], p1: [f64; 3], s: f64) -> [f64; 3] {
    let s = s.clamp(0.0, 1.0);
    let k = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    [
        p0[0] + (p1[0] - p0[0]) * k,
        p0[1] + (p1[1] - p0[1]) * k,
        p0[2] + (p1[2] - p0[2]) * k,
    ]
}

/// Speed along a minimum-jerk reach of length `dist` metres and `duration` seconds at `s`.
pub fn min_jerk_speed(dist: f64, duration: f64, s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    dist / duration * 30.0 * s * s * (1.0 - s) * (1.0 - s)
}

/// One reach: where to and how long, then an optional rest.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Reach {
    /// Target position in metres.
    pub to: [f64; 3],
    /// Duration of the movement in seconds.
    pub duration_s: f64,
    /// Rest at the target before the next reach, in seconds.
    pub dwell_s: f64,
}

/// Tracker-like noise.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Standard deviation of Gaussian position jitter per axis, metres.
    pub position_sigma_m: f64,
    /// Probability that a frame is dropped.
    pub drop_prob: f64,
    /// Probability that a frame is reported with low confidence (0.2) and a 5 cm error.
    pub low_confidence_prob: f64,
    /// Standard deviation of timestamp jitter, seconds.
    pub timestamp_jitter_s: f64,
}

impl Noise {
    /// No noise at all.
    pub const NONE: Noise = Noise {
        position_sigma_m: 0.0,
        drop_prob: 0.0,
        low_confidence_prob: 0.0,
        timestamp_jitter_s: 0.0,
    };

    /// Gaussian position jitter only.
    pub fn jitter(sigma_m: f64) -> Noise {
        Noise {
            position_sigma_m: sigma_m,
            ..Noise::NONE
        }
    }
}

impl Default for Noise {
    /// About what a body tracker gives: 5 mm jitter, 1% dropped and 1% low-confidence frames,
    /// 2 ms timestamp jitter.
    fn default() -> Self {
        Noise {
            position_sigma_m: 0.005,
            drop_prob: 0.01,
            low_confidence_prob: 0.01,
            timestamp_jitter_s: 0.002,
        }
    }
}

/// The noise-free position of a hand following `reaches` from `start` at time `t` seconds,
/// and the motion boundaries in seconds: each reach's end, and the start of the next reach
/// when a rest lies between them.
pub fn trajectory(start: [f64; 3], reaches: &[Reach]) -> (impl Fn(f64) -> [f64; 3] + '_, Vec<f64>) {
    let mut ends = Vec::with_capacity(reaches.len());
    let mut t = 0.0;
    let mut rested = false;
    for r in reaches {
        if rested {
            ends.push(t);
        }
        t += r.duration_s;
        ends.push(t);
        t += r.dwell_s;
        rested = r.dwell_s > 0.0;
    }
    let f = move |time: f64| {
        let mut p0 = start;
        let mut t0 = 0.0;
        for r in reaches {
            if time < t0 + r.duration_s {
                return min_jerk(p0, r.to, (time - t0) / r.duration_s);
            }
            t0 += r.duration_s;
            p0 = r.to;
            if time < t0 + r.dwell_s {
                return p0;
            }
            t0 += r.dwell_s;
        }
        p0
    };
    (f, ends)
}

/// Total duration in seconds of a reach sequence.
pub fn total_duration(reaches: &[Reach]) -> f64 {
    reaches.iter().map(|r| r.duration_s + r.dwell_s).sum()
}

/// Samples a hand following `reaches` at `rate_hz` with `noise` (seeded), as hand samples.
pub fn sample_hand(
    start: [f64; 3],
    reaches: &[Reach],
    rate_hz: f64,
    noise: &Noise,
    rng: &mut ChaCha8Rng,
) -> Vec<HandSample> {
    let (f, _) = trajectory(start, reaches);
    sample_path(&f, total_duration(reaches), rate_hz, noise, rng)
}

/// Samples a path `f(t)` (t in seconds) from 0 to `duration_s` at `rate_hz` as a tracker would
/// report it: Gaussian position jitter, timestamp jitter (kept under a third of a frame so
/// timestamps stay in order), dropped frames (never the first or last), and low-confidence
/// frames (confidence 0.2, up to 5 cm off).
pub fn sample_path(
    f: &dyn Fn(f64) -> [f64; 3],
    duration_s: f64,
    rate_hz: f64,
    noise: &Noise,
    rng: &mut ChaCha8Rng,
) -> Vec<HandSample> {
    let n = (duration_s * rate_hz).floor() as usize + 1;
    let mut out = Vec::with_capacity(n);
    let dt = 1.0 / rate_hz;
    let mut last: TimeNs = -1;
    for i in 0..n {
        let nominal = i as f64 * dt;
        let jit = if noise.timestamp_jitter_s > 0.0 {
            let z: f64 = rng.sample(StandardNormal);
            (noise.timestamp_jitter_s * z).clamp(-dt / 3.0, dt / 3.0)
        } else {
            0.0
        };
        let t = (nominal + jit).max(0.0);
        let dropped = noise.drop_prob > 0.0 && rng.random::<f64>() < noise.drop_prob;
        let low =
            noise.low_confidence_prob > 0.0 && rng.random::<f64>() < noise.low_confidence_prob;
        let mut p = f(t);
        if noise.position_sigma_m > 0.0 {
            for v in &mut p {
                let z: f64 = rng.sample(StandardNormal);
                *v += noise.position_sigma_m * z;
            }
        }
        if dropped && i > 0 && i + 1 < n {
            continue;
        }
        let mut confidence = 1.0;
        if low {
            confidence = 0.2;
            for v in &mut p {
                *v += 0.05 * (rng.random::<f64>() * 2.0 - 1.0);
            }
        }
        let t_ns = s_to_ns(t).max(last + 1);
        last = t_ns;
        out.push(HandSample {
            t_ns,
            position: p,
            confidence,
        });
    }
    out
}

/// Draws a random sequence of reaches of human-like durations (0.4-1.5 s) and lengths
/// (0.15-0.6 m) inside a 1 m box in front of the camera, covering at least `duration_s`.
pub fn random_reaches(
    start: [f64; 3],
    duration_s: f64,
    dwell_prob: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<Reach> {
    let mut out = Vec::new();
    let mut p = start;
    let mut t = 0.0;
    while t < duration_s {
        let len = rng.random_range(0.15..0.6);
        // A random direction; reflect into the box around the start.
        let mut d = [
            rng.random_range(-1.0..1.0f64),
            rng.random_range(-1.0..1.0f64),
            rng.random_range(-1.0..1.0f64),
        ];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt().max(1e-6);
        for v in &mut d {
            *v /= n;
        }
        let mut to = [0.0; 3];
        for k in 0..3 {
            to[k] = p[k] + d[k] * len;
            if (to[k] - start[k]).abs() > 0.5 {
                to[k] = p[k] - d[k] * len;
            }
        }
        let duration = rng.random_range(0.4..1.5);
        let dwell = if rng.random::<f64>() < dwell_prob {
            rng.random_range(0.2..0.8)
        } else {
            0.0
        };
        out.push(Reach {
            to,
            duration_s: duration,
            dwell_s: dwell,
        });
        t += duration + dwell;
        p = to;
    }
    out
}

/// A two-hand demonstration of random reaches lasting about `duration_s`, with the right
/// hand's reach boundaries as ground-truth change points.
pub fn random_demo(duration_s: f64, rate_hz: f64, noise: &Noise, seed: u64) -> Demonstration {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let right_start = [0.25, 0.0, 1.2];
    let left_start = [-0.25, 0.0, 1.2];
    let right = random_reaches(right_start, duration_s, 0.3, &mut rng);
    let left = random_reaches(left_start, duration_s, 0.3, &mut rng);
    let (_, ends) = trajectory(right_start, &right);
    let mut demo = Demonstration {
        observation: Observation {
            metadata: Metadata {
                source: format!("lfo synthetic random reaches (seed {seed})"),
                frame_rate_hz: rate_hz,
                reference: Reference::Camera,
                frame_id: "camera".to_owned(),
                ..Default::default()
            },
            ..Default::default()
        },
        truth: None,
    };
    demo.right = sample_hand(right_start, &right, rate_hz, noise, &mut rng);
    demo.left = sample_hand(left_start, &left, rate_hz, noise, &mut rng);
    let last = demo.right.last().map(|s| s.t_ns).unwrap_or(0);
    demo.truth = Some(Truth {
        change_points_ns: ends
            .iter()
            .map(|&t| s_to_ns(t))
            .filter(|&t| t > 0 && t < last)
            .collect(),
        ..Default::default()
    });
    demo
}
