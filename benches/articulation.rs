//! Articulation fits on 300-point hand paths (10 s at 30 Hz), after a printed accuracy survey
//! against known hinges with 5 mm tracker noise.

use criterion::{criterion_group, criterion_main, Criterion};
use lfo::task::articulation::{fit_articulation, fit_revolute, FitParams, ModelKind, PathPoint};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::hint::black_box;

const DEG: f64 = std::f64::consts::PI / 180.0;

/// `n` points along an arc of `radius` about the axis tilted `tilt_deg` from Z through
/// `hinge`, sweeping `swept_deg` (minimum-jerk), with `sigma` metres of Gaussian noise.
fn arc(
    radius: f64,
    swept_deg: f64,
    tilt_deg: f64,
    n: usize,
    sigma: f64,
    seed: u64,
) -> Vec<PathPoint> {
    let t = tilt_deg * DEG;
    let axis = [t.sin(), 0.0, t.cos()];
    let e1 = [t.cos(), 0.0, -t.sin()];
    let e2 = [0.0, 1.0, 0.0]; // axis x e1
    let hinge = [0.8, -0.3, 1.0];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma).unwrap();
    (0..n)
        .map(|i| {
            let s = i as f64 / (n - 1) as f64;
            let phi = 0.4 + swept_deg * DEG * s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
            let mut position = [0.0; 3];
            for k in 0..3 {
                position[k] = hinge[k]
                    + 0.02 * axis[k]
                    + radius * (phi.cos() * e1[k] + phi.sin() * e2[k])
                    + noise.sample(&mut rng);
            }
            PathPoint {
                t_ns: i as i64 * 33_333_333,
                position,
            }
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn survey() {
    let p = FitParams::default();
    println!("accuracy, 5 mm noise, 150 points, 50 seeds: median (95th percentile)");
    for (radius, swept, tilt) in [
        (0.3, 20.0, 0.0),
        (0.3, 45.0, 0.0),
        (0.35, 60.0, 25.0),
        (0.4, 90.0, 40.0),
        (0.45, 110.0, 0.0),
    ] {
        let t = tilt * DEG;
        let axis = [t.sin(), 0.0, t.cos()];
        let mut errs: [Vec<f64>; 4] = Default::default();
        let mut revolute = 0;
        for seed in 0..50 {
            let pts = arc(radius, swept, tilt, 150, 0.005, seed);
            if fit_articulation(&pts, &p).unwrap().choice == ModelKind::Revolute {
                revolute += 1;
            }
            let Ok(f) = fit_revolute(&pts, &p) else {
                continue;
            };
            let cos =
                (f.axis[0] * axis[0] + f.axis[1] * axis[1] + f.axis[2] * axis[2]).clamp(-1.0, 1.0);
            errs[0].push(cos.acos() / DEG);
            errs[1].push(f.distance_from_axis([0.8, -0.3, 1.0]) * 100.0);
            errs[2].push((f.radius - radius).abs() * 100.0);
            errs[3].push((f.swept_angle / DEG - swept).abs());
        }
        let q = |v: &Vec<f64>| {
            let mut s = v.clone();
            s.sort_by(f64::total_cmp);
            (median(v.clone()), s[(s.len() * 95 / 100).min(s.len() - 1)])
        };
        let [a, d, r, w] = [q(&errs[0]), q(&errs[1]), q(&errs[2]), q(&errs[3])];
        println!(
            "  r {radius} m, {swept} deg, tilt {tilt} deg: axis {:.2} ({:.2}) deg, \
             hinge {:.2} ({:.2}) cm, radius {:.2} ({:.2}) cm, swept {:.2} ({:.2}) deg; \
             {}/{} fitted, BIC revolute {revolute}/50",
            a.0,
            a.1,
            d.0,
            d.1,
            r.0,
            r.1,
            w.0,
            w.1,
            errs[0].len(),
            50
        );
    }
}

fn bench(c: &mut Criterion) {
    survey();
    let p = FitParams::default();
    let pts = arc(0.4, 90.0, 20.0, 300, 0.005, 1);
    let mut g = c.benchmark_group("articulation_300");
    g.bench_function("fit_articulation", |b| {
        b.iter(|| fit_articulation(black_box(&pts), &p).unwrap())
    });
    g.bench_function("fit_revolute", |b| {
        b.iter(|| fit_revolute(black_box(&pts), &p).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
