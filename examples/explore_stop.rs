#![allow(clippy::needless_range_loop)]
//! Measures how close stop localisation can get to known minimum-jerk reach boundaries under
//! tracker jitter: a least-squares fit of the stop model started at the true boundary (an upper
//! bound for any detector of this kind), and lfo's splitter. Run:
//! `cargo run --release --example explore_stop -- NOISE_MM`.
use lfo::demo::{s_to_ns, TimeNs};
use lfo::synth::reaches::{sample_hand, trajectory, Noise, Reach};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn reaches(rng: &mut ChaCha8Rng, n: usize) -> Vec<Reach> {
    let mut p = [0.0, 0.0, 1.0];
    (0..n)
        .map(|i| {
            let len = rng.random_range(0.25..0.5);
            let ang: f64 = rng.random_range(0.0..std::f64::consts::TAU);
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

fn fit(t: &[f64], p: &[[f64; 3]], ts: f64, half: f64, powers: &[i32]) -> Option<f64> {
    let k = 1 + 2 * powers.len();
    let mut ata = vec![vec![0.0; k]; k];
    let mut atb = vec![[0.0; 3]; k];
    let mut btb = 0.0;
    let mut rows = 0;
    let (mut l_, mut r_) = (0, 0);
    for i in 0..t.len() {
        let x = t[i] - ts;
        if x.abs() > half {
            continue;
        }
        if x < 0.0 {
            l_ += 1
        } else {
            r_ += 1
        }
        let (l, r) = if x < 0.0 { (-x, 0.0) } else { (0.0, x) };
        let mut row = vec![1.0; k];
        for (j, &pw) in powers.iter().enumerate() {
            row[1 + j] = l.powi(pw);
            row[1 + powers.len() + j] = r.powi(pw);
        }
        for a in 0..k {
            for b in 0..k {
                ata[a][b] += row[a] * row[b];
            }
            for c in 0..3 {
                atb[a][c] += row[a] * p[i][c];
            }
        }
        btb += p[i].iter().map(|v| v * v).sum::<f64>();
        rows += 1;
    }
    if l_ < 3 || r_ < 3 || rows <= k {
        return None;
    }
    // gaussian elimination for each rhs
    let mut m = ata.clone();
    let mut rhs = atb.clone();
    for c in 0..k {
        let piv = (c..k)
            .max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))
            .unwrap();
        m.swap(c, piv);
        rhs.swap(c, piv);
        if m[c][c].abs() < 1e-30 {
            return None;
        }
        for r in 0..k {
            if r != c {
                let f = m[r][c] / m[c][c];
                for cc in 0..k {
                    m[r][cc] -= f * m[c][cc];
                }
                for d in 0..3 {
                    rhs[r][d] -= f * rhs[c][d];
                }
            }
        }
    }
    let mut expl = 0.0;
    for i in 0..k {
        for d in 0..3 {
            expl += (rhs[i][d] / m[i][i]) * atb[i][d];
        }
    }
    Some(btb - expl)
}

fn main() {
    let noise_mm: f64 = std::env::args()
        .nth(1)
        .map(|s| s.parse().unwrap())
        .unwrap_or(5.0);
    let configs: Vec<(f64, Vec<i32>)> = vec![(0.3, vec![3]), (0.35, vec![3]), (0.3, vec![99])];
    for (half, powers) in configs {
        let mut errs = vec![];
        for seed in 0..40u64 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let r = reaches(&mut rng, 12);
            let start = [0.0, 0.0, 1.0];
            let samples = sample_hand(start, &r, 30.0, &Noise::jitter(noise_mm * 1e-3), &mut rng);
            let (_, ends) = trajectory(start, &r);
            let t: Vec<f64> = samples.iter().map(|s| s.t_ns as f64 * 1e-9).collect();
            let p: Vec<[f64; 3]> = samples.iter().map(|s| s.position).collect();
            for &b in &ends[..ends.len() - 1] {
                // oracle start: nearest frame to b, search +-3 frames on 1/8 grid
                let mut best = (f64::INFINITY, b);
                if powers[0] == 99 {
                    // BIC between cubic-only and quintic models, each minimised over ts
                    let mut cand = vec![];
                    for pw in [vec![3], vec![3, 4, 5]] {
                        let mut b1 = (f64::INFINITY, b);
                        for step in -24..=24 {
                            let ts = b + step as f64 / 240.0;
                            if let Some(sse) = fit(&t, &p, ts, half, &pw) {
                                if sse < b1.0 {
                                    b1 = (sse, ts);
                                }
                            }
                        }
                        let nobs = 3.0 * (2.0 * half * 30.0);
                        let k = 3.0 * (1.0 + 2.0 * pw.len() as f64) + 1.0;
                        let bic = nobs * (b1.0.max(1e-30) / nobs).ln() + k * nobs.ln();
                        cand.push((bic, b1.1));
                    }
                    best = if cand[0].0 <= cand[1].0 {
                        cand[0]
                    } else {
                        cand[1]
                    };
                } else {
                    for step in -24..=24 {
                        let ts = b + step as f64 / 240.0;
                        if let Some(sse) = fit(&t, &p, ts, half, &powers) {
                            if sse < best.0 {
                                best = (sse, ts);
                            }
                        }
                    }
                }
                errs.push((best.1 - b).abs() * 30.0);
            }
        }
        errs.sort_by(f64::total_cmp);
        let n = errs.len();
        println!("half {half} powers {powers:?}: median {:.2} p90 {:.2} p99 {:.2} max {:.2} frames; within 1 frame {:.1}%",
            errs[n/2], errs[n*9/10], errs[n*99/100], errs[n-1], 100.0 * errs.iter().filter(|&&e| e <= 1.0).count() as f64 / n as f64);
    }
    let _ = s_to_ns(0.0) as TimeNs;
    for w in [0.2, 0.25, 0.3] {
        for loc in [0.05, 0.08, 0.12] {
            let p = lfo::split::VelocityParams {
                window_s: w,
                min_dip_mps: loc,
                ..Default::default()
            };
            let (errs, ns, nb) = lib_errors(noise_mm, &p);
            let n = errs.len();
            println!("lib window {w} localize {loc}: median {:.2} p90 {:.2} p99 {:.2} max {:.2}; within 1 frame {:.1}% within 3 {:.1}%; splits {ns} / boundaries {nb}",
            errs[n/2], errs[n*9/10], errs[n*99/100], errs[n-1], 100.0 * errs.iter().filter(|&&e| e <= 1.0).count() as f64 / n as f64, 100.0 * errs.iter().filter(|&&e| e <= 3.0).count() as f64 / n as f64);
        }
    }
}

#[allow(dead_code)]
pub fn lib_errors(noise_mm: f64, params: &lfo::split::VelocityParams) -> (Vec<f64>, usize, usize) {
    let mut errs = vec![];
    let mut nsplit = 0;
    let mut nb = 0;
    for seed in 0..40u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let r = reaches(&mut rng, 12);
        let start = [0.0, 0.0, 1.0];
        let samples = sample_hand(start, &r, 30.0, &Noise::jitter(noise_mm * 1e-3), &mut rng);
        let (_, ends) = trajectory(start, &r);
        let demo = lfo::demo::Demonstration::observed(lfo::demo::Observation {
            right: samples,
            ..Default::default()
        });
        let segs = lfo::split::split_velocity(&demo, params).unwrap();
        let st = segs.split_times_ns();
        nsplit += st.len();
        nb += ends.len() - 1;
        for &b in &ends[..ends.len() - 1] {
            let bn = s_to_ns(b);
            errs.push(
                st.iter()
                    .map(|&x| (x - bn).abs() as f64 / 1e9 * 30.0)
                    .fold(f64::INFINITY, f64::min),
            );
        }
    }
    errs.sort_by(f64::total_cmp);
    (errs, nsplit, nb)
}
