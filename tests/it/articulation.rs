//! Articulation fits against arcs and lines generated about known hinges and rails.

use lfo::task::articulation::{
    fit_articulation, fit_prismatic, fit_revolute, fit_static, ArticulationError, ArticulationFit,
    FitParams, ModelKind, PathPoint,
};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const DEG: f64 = std::f64::consts::PI / 180.0;

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    scale(a, 1.0 / norm(a))
}
fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    (dot(a, b) / (norm(a) * norm(b))).clamp(-1.0, 1.0).acos() / DEG
}
/// Distance of `p` from the line through `c` along the unit `a`.
fn line_distance(p: [f64; 3], c: [f64; 3], a: [f64; 3]) -> f64 {
    let q = sub(p, c);
    norm(sub(q, scale(a, dot(q, a))))
}

/// Minimum-jerk progress in [0, 1], as a hand opening a door moves.
fn min_jerk(s: f64) -> f64 {
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// A known hinge: the axis line through `point` along the unit `axis`.
#[derive(Clone, Copy, Debug)]
struct Hinge {
    axis: [f64; 3],
    point: [f64; 3],
    radius: f64,
    /// Angle swept about `axis` (right-hand rule), radians; negative sweeps backwards.
    swept: f64,
}

/// `n` points at 30 Hz along the hinge's arc (minimum-jerk in angle, starting at rest),
/// 2 cm along the axis from `point`, with isotropic Gaussian noise of `sigma` metres.
fn arc(h: &Hinge, n: usize, sigma: f64, seed: u64) -> Vec<PathPoint> {
    let a = unit(h.axis);
    let helper = if a[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = unit(cross(a, helper));
    let e2 = cross(a, e1);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma.max(1e-300)).unwrap();
    (0..n)
        .map(|i| {
            let phi = 0.7 + h.swept * min_jerk(i as f64 / (n - 1) as f64);
            let mut p = add(
                add(h.point, scale(a, 0.02)),
                add(
                    scale(e1, h.radius * phi.cos()),
                    scale(e2, h.radius * phi.sin()),
                ),
            );
            if sigma > 0.0 {
                p = add(
                    p,
                    [
                        noise.sample(&mut rng),
                        noise.sample(&mut rng),
                        noise.sample(&mut rng),
                    ],
                );
            }
            PathPoint {
                t_ns: i as i64 * 33_333_333,
                position: p,
            }
        })
        .collect()
}

/// `n` points along a straight pull from `start` by `travel` along `dir` (minimum-jerk).
fn line(
    start: [f64; 3],
    dir: [f64; 3],
    travel: f64,
    n: usize,
    sigma: f64,
    seed: u64,
) -> Vec<PathPoint> {
    let d = unit(dir);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma.max(1e-300)).unwrap();
    (0..n)
        .map(|i| {
            let mut p = add(
                start,
                scale(d, travel * min_jerk(i as f64 / (n - 1) as f64)),
            );
            if sigma > 0.0 {
                p = add(
                    p,
                    [
                        noise.sample(&mut rng),
                        noise.sample(&mut rng),
                        noise.sample(&mut rng),
                    ],
                );
            }
            PathPoint {
                t_ns: i as i64 * 33_333_333,
                position: p,
            }
        })
        .collect()
}

fn microwave(radius: f64, swept_deg: f64) -> Hinge {
    Hinge {
        axis: [0.0, 0.0, 1.0],
        point: [0.8, -0.3, 1.0],
        radius,
        swept: swept_deg * DEG,
    }
}

fn params() -> FitParams {
    FitParams::default()
}

fn tilted(radius: f64, swept_deg: f64, tilt_deg: f64, azimuth_deg: f64) -> Hinge {
    let (t, a) = (tilt_deg * DEG, azimuth_deg * DEG);
    Hinge {
        axis: [t.sin() * a.cos(), t.sin() * a.sin(), t.cos()],
        point: [0.6, 0.2, 0.9],
        radius,
        swept: swept_deg * DEG,
    }
}

/// Errors of a revolute fit against the truth: axis degrees, hinge-line distance, radius
/// error (both metres) and swept-angle error in degrees.
fn errors(f: &lfo::task::articulation::RevoluteFit, h: &Hinge) -> [f64; 4] {
    let true_axis = if h.swept >= 0.0 {
        unit(h.axis)
    } else {
        scale(unit(h.axis), -1.0)
    };
    [
        angle_deg(f.axis, true_axis),
        line_distance(f.point, h.point, unit(h.axis)),
        (f.radius - h.radius).abs(),
        (f.swept_angle - h.swept.abs()).abs() / DEG,
    ]
}

#[test]
fn exact_arcs_give_the_hinge_exactly() {
    for (h, n) in [
        (microwave(0.3, 20.0), 40),
        (microwave(0.45, 110.0), 120),
        (tilted(0.35, 45.0, 30.0, 60.0), 60),
        (tilted(0.4, 90.0, 70.0, -120.0), 200),
        (tilted(0.3, 250.0, 15.0, 10.0), 150),
    ] {
        let f = fit_revolute(&arc(&h, n, 0.0, 0), &params()).unwrap();
        let e = errors(&f, &h);
        assert!(e[0] < 1e-6 && e[1] < 1e-8 && e[2] < 1e-8, "{h:?}: {e:?}");
        // The swept angle's ends come from a regression over the first and last tenth of the
        // path, which the curvature of a minimum-jerk start biases by up to 0.2 degrees.
        assert!(e[3] < 0.25, "{h:?}: {e:?}");
        assert!(f.residuals.max < 1e-8 && f.residuals.outliers.is_empty());
        assert!((f.angle_span - h.swept).abs() < 1e-6);
        // Exact data does not degenerate: the noise is floored at 1 mm and the BIC is finite.
        let all = fit_articulation(&arc(&h, n, 0.0, 0), &params()).unwrap();
        assert_eq!(all.choice, ModelKind::Revolute);
        assert_eq!(all.revolute.unwrap().residuals.sigma, 0.001);
        assert!(all.candidates.iter().all(|c| c.bic.unwrap().is_finite()));
    }
}

#[test]
fn noisy_arcs_recover_the_hinge_within_tolerance() {
    // 5 mm isotropic noise, 150 points (5 s at 30 Hz), 10 seeds per hinge. Below about 80
    // degrees the radius' standard error at this noise approaches 1 cm (see the next test).
    let hinges = [
        microwave(0.3, 90.0),
        microwave(0.45, 100.0),
        microwave(0.35, 110.0),
        tilted(0.4, 90.0, 20.0, 45.0),
        tilted(0.3, 100.0, 60.0, 200.0),
        tilted(0.45, 100.0, 90.0, 0.0),
    ];
    for h in hinges {
        for seed in 0..10 {
            let pts = arc(&h, 150, 0.005, seed);
            let f = fit_revolute(&pts, &params()).unwrap();
            let e = errors(&f, &h);
            assert!(e[0] < 3.0, "axis {:.2} deg off for {h:?} seed {seed}", e[0]);
            assert!(
                e[1] < 0.015,
                "hinge {:.4} m off for {h:?} seed {seed}",
                e[1]
            );
            assert!(
                e[2] < 0.01,
                "radius {:.4} m off for {h:?} seed {seed}",
                e[2]
            );
            assert!(
                e[3] < 3.0,
                "swept {:.2} deg off for {h:?} seed {seed}",
                e[3]
            );
            // The noise estimate is near the truth and the reported errors are honest.
            assert!(
                (f.residuals.sigma - 0.005).abs() < 0.001,
                "{}",
                f.residuals.sigma
            );
            assert!(
                e[2] < 4.0 * f.uncertainty.radius + 1e-4,
                "{e:?} {:?}",
                f.uncertainty
            );
            let choice = fit_articulation(&pts, &params()).unwrap().choice;
            assert_eq!(choice, ModelKind::Revolute, "{h:?} seed {seed}");
        }
    }
}

#[test]
fn shorter_noisy_arcs_report_standard_errors_that_cover_the_true_errors() {
    for h in [
        microwave(0.3, 45.0),
        tilted(0.45, 30.0, 25.0, 90.0),
        tilted(0.35, 60.0, 10.0, 0.0),
    ] {
        for seed in 0..10 {
            let f = fit_revolute(&arc(&h, 150, 0.005, seed), &params()).unwrap();
            let e = errors(&f, &h);
            let u = f.uncertainty;
            assert!(e[0] < 4.0 * u.axis_deg, "{h:?} seed {seed}: {e:?} {u:?}");
            assert!(e[1] < 4.0 * u.point, "{h:?} seed {seed}: {e:?} {u:?}");
            assert!(e[2] < 4.0 * u.radius, "{h:?} seed {seed}: {e:?} {u:?}");
        }
    }
}

#[test]
fn a_short_noisy_arc_reports_a_poorly_determined_hinge() {
    // 20 degrees at 0.3 m with 5 mm noise: the sagitta (4.6 mm) is the size of the noise.
    let short = microwave(0.3, 20.0);
    let long = microwave(0.3, 90.0);
    let fs = fit_revolute(&arc(&short, 90, 0.005, 3), &params());
    let fl = fit_revolute(&arc(&long, 90, 0.005, 3), &params()).unwrap();
    match fs {
        Ok(fs) => {
            assert!(
                fs.uncertainty.radius > 5.0 * fl.uncertainty.radius,
                "{:?} {:?}",
                fs.uncertainty,
                fl.uncertainty
            );
            assert!(fs.uncertainty.axis_deg > 5.0 * fl.uncertainty.axis_deg);
        }
        Err(e) => assert!(
            matches!(e, ArticulationError::RadiusOutOfRange { .. }),
            "{e}"
        ),
    }
    assert!(
        fl.uncertainty.radius < 0.005 && fl.uncertainty.axis_deg < 2.0,
        "{:?}",
        fl.uncertainty
    );
}

#[test]
fn closing_a_door_flips_the_axis_and_keeps_the_angle_positive() {
    let mut h = microwave(0.4, -80.0);
    h.point = [0.1, 0.5, 0.8];
    let f = fit_revolute(&arc(&h, 100, 0.0, 0), &params()).unwrap();
    assert!(angle_deg(f.axis, [0.0, 0.0, -1.0]) < 1e-6, "{:?}", f.axis);
    assert!(
        (f.swept_angle - 80.0 * DEG).abs() < 0.25 * DEG,
        "{}",
        f.swept_angle / DEG
    );
}

#[test]
fn outliers_are_rejected_and_the_hinge_survives_them() {
    let h = microwave(0.35, 90.0);
    let mut pts = arc(&h, 150, 0.005, 7);
    for (i, off) in [
        (20, [0.12, 0.0, 0.0]),
        (70, [0.0, -0.15, 0.05]),
        (121, [0.0, 0.0, 0.2]),
    ] {
        pts[i].position = add(pts[i].position, off);
    }
    let f = fit_revolute(&pts, &params()).unwrap();
    for i in [20, 70, 121] {
        assert!(
            f.residuals.outliers.contains(&i),
            "{:?}",
            f.residuals.outliers
        );
    }
    assert!(f.residuals.outliers.len() <= 5);
    let e = errors(&f, &h);
    assert!(
        e[0] < 3.0 && e[1] < 0.015 && e[2] < 0.01 && e[3] < 3.0,
        "{e:?}"
    );
    assert_eq!(
        fit_articulation(&pts, &params()).unwrap().choice,
        ModelKind::Revolute
    );
}

#[test]
fn a_drawer_pull_is_prismatic() {
    let dir = unit([0.3, -0.9, 0.05]);
    for seed in 0..10 {
        let pts = line([0.5, 0.4, 0.7], dir, 0.3, 120, 0.005, seed);
        let fit = fit_articulation(&pts, &params()).unwrap();
        assert_eq!(
            fit.choice,
            ModelKind::Prismatic,
            "seed {seed}: {:?}",
            fit.candidates
        );
        let p = fit.prismatic.unwrap();
        assert!(
            angle_deg(p.direction, dir) < 2.0,
            "seed {seed}: {:?}",
            p.direction
        );
        assert!(
            (p.travel - 0.3).abs() < 0.01,
            "seed {seed}: travel {}",
            p.travel
        );
        assert!(line_distance(p.origin, [0.5, 0.4, 0.7], dir) < 0.01);
        assert!(
            norm(sub(p.origin, [0.5, 0.4, 0.7])) < 0.015,
            "{:?}",
            p.origin
        );
    }
}

#[test]
fn a_revolute_fit_of_a_noisy_drawer_pull_finds_no_confident_hinge() {
    let dir = unit([0.3, -0.9, 0.05]);
    for seed in 0..10 {
        let pts = line([0.5, 0.4, 0.7], dir, 0.3, 120, 0.005, seed);
        match fit_revolute(&pts, &params()) {
            Err(ArticulationError::RadiusOutOfRange { radius, max }) => assert!(radius > max),
            Ok(f) => {
                assert!(
                    f.radius > 0.5,
                    "seed {seed}: a {:.3} m hinge in a straight pull",
                    f.radius
                );
                assert!(
                    f.uncertainty.radius > 0.1 * f.radius,
                    "seed {seed}: {:?}",
                    f.uncertainty
                );
            }
            Err(e) => panic!("seed {seed}: {e}"),
        }
    }
}

#[test]
fn a_hand_worked_line_gives_its_direction_and_travel() {
    // Five points 0.1 m apart along -y: direction -y, travel 0.4, origin the first point.
    let pts: Vec<PathPoint> = (0..5)
        .map(|i| PathPoint {
            t_ns: i * 100_000_000,
            position: [1.0, 2.0 - 0.1 * i as f64, 0.5],
        })
        .collect();
    let p = fit_prismatic(&pts, &params()).unwrap();
    assert!(
        norm(sub(p.direction, [0.0, -1.0, 0.0])) < 1e-12,
        "{:?}",
        p.direction
    );
    assert!((p.travel - 0.4).abs() < 1e-12 && (p.span - 0.4).abs() < 1e-12);
    assert!(norm(sub(p.origin, [1.0, 2.0, 0.5])) < 1e-12);
    assert!(p.residuals.max < 1e-12);
    // A straight line admits no circle.
    assert!(matches!(
        fit_revolute(&pts, &params()),
        Err(ArticulationError::Collinear { .. })
    ));
    let fit = fit_articulation(&pts, &params()).unwrap();
    assert_eq!(fit.choice, ModelKind::Prismatic);
    assert!(fit.revolute.is_none());
    assert!(fit
        .candidate(ModelKind::Revolute)
        .unavailable
        .as_deref()
        .unwrap()
        .contains("collinear"));
}

#[test]
fn bic_prefers_revolute_for_a_quarter_turn_and_prismatic_for_a_tiny_one() {
    let quarter = fit_articulation(&arc(&microwave(0.35, 90.0), 100, 0.005, 1), &params()).unwrap();
    assert_eq!(quarter.choice, ModelKind::Revolute);
    assert!(
        quarter.margin().unwrap() < -100.0,
        "{:?}",
        quarter.candidates
    );
    // 5 degrees at 0.4 m: the path bows by 0.4 mm, far below the 5 mm noise.
    for seed in 0..5 {
        let tiny =
            fit_articulation(&arc(&microwave(0.4, 5.0), 60, 0.005, seed), &params()).unwrap();
        assert_eq!(
            tiny.choice,
            ModelKind::Prismatic,
            "seed {seed}: {:?}",
            tiny.candidates
        );
    }
}

#[test]
fn a_still_hand_is_static() {
    for seed in 0..5 {
        let pts = line([0.2, 0.3, 1.1], [1.0, 0.0, 0.0], 0.0, 60, 0.005, seed);
        let fit = fit_articulation(&pts, &params()).unwrap();
        assert_eq!(
            fit.choice,
            ModelKind::Static,
            "seed {seed}: {:?}",
            fit.candidates
        );
        assert!(norm(sub(fit.static_fit.position, [0.2, 0.3, 1.1])) < 0.003);
    }
    // Exactly identical points: only the static model is available.
    let pts = line([0.2, 0.3, 1.1], [1.0, 0.0, 0.0], 0.0, 10, 0.0, 0);
    let fit = fit_articulation(&pts, &params()).unwrap();
    assert_eq!(fit.choice, ModelKind::Static);
    assert!(fit.prismatic.is_none() && fit.revolute.is_none());
    assert!(fit.candidate(ModelKind::Prismatic).unavailable.is_some());
    assert!(fit.static_fit.score.bic.is_finite());
    assert!(matches!(
        fit_revolute(&pts, &params()),
        Err(ArticulationError::NoMotion { .. })
    ));
    assert!(matches!(
        fit_prismatic(&pts, &params()),
        Err(ArticulationError::NoMotion { .. })
    ));
}

#[test]
fn a_tracker_glitch_on_a_still_hand_is_an_outlier_not_motion() {
    let mut pts = line([0.2, 0.3, 1.1], [1.0, 0.0, 0.0], 0.0, 40, 0.0, 0);
    pts[17].position[2] += 0.25;
    let fit = fit_articulation(&pts, &params()).unwrap();
    assert_eq!(fit.choice, ModelKind::Static, "{:?}", fit.candidates);
    assert_eq!(fit.static_fit.residuals.outliers, vec![17]);
    assert!(norm(sub(fit.static_fit.position, [0.2, 0.3, 1.1])) < 1e-12);
    assert!(fit.revolute.is_none());
}

#[test]
fn degenerate_inputs_are_typed_errors() {
    let good = arc(&microwave(0.35, 90.0), 30, 0.0, 0);
    let p = params();
    assert_eq!(
        fit_articulation(&good[..4], &p).unwrap_err(),
        ArticulationError::TooFewPoints { count: 4, min: 5 }
    );
    assert!(matches!(
        fit_static(&[], &p),
        Err(ArticulationError::TooFewPoints { count: 0, .. })
    ));
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut pts = good.clone();
        pts[11].position[1] = bad;
        for r in [
            fit_articulation(&pts, &p).map(|_| ()),
            fit_revolute(&pts, &p).map(|_| ()),
            fit_prismatic(&pts, &p).map(|_| ()),
            fit_static(&pts, &p).map(|_| ()),
        ] {
            assert!(
                matches!(r, Err(ArticulationError::NonFinite { index: 11, .. })),
                "{r:?}"
            );
        }
    }
    let mut backwards = good.clone();
    backwards.swap(3, 4);
    assert_eq!(
        fit_articulation(&backwards, &p).unwrap_err(),
        ArticulationError::NotTimeOrdered { index: 4 }
    );
    let bad = FitParams {
        sigma_floor: 0.0,
        ..p
    };
    assert!(matches!(
        fit_articulation(&good, &bad),
        Err(ArticulationError::Parameter(_))
    ));
    // A long, almost straight path puts the hinge beyond the accepted radius.
    let straightish = arc(
        &Hinge {
            radius: 20.0,
            ..microwave(20.0, 1.0)
        },
        30,
        0.0,
        0,
    );
    assert!(matches!(
        fit_revolute(&straightish, &p),
        Err(ArticulationError::RadiusOutOfRange { .. })
    ));
    // Errors say what to do.
    let msg = fit_revolute(&line([0.0; 3], [1.0, 0.0, 0.0], 0.3, 10, 0.0, 0), &p)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("prismatic"), "{msg}");
}

#[test]
fn fits_round_trip_through_json() {
    let fit = fit_articulation(&arc(&microwave(0.35, 90.0), 60, 0.005, 2), &params()).unwrap();
    let json = serde_json::to_string(&fit).unwrap();
    assert!(json.contains("\"choice\":\"revolute\""));
    let back: ArticulationFit = serde_json::from_str(&json).unwrap();
    assert_eq!(back, fit);
}

/// A rotation matrix from a (not necessarily unit) quaternion.
fn rotation(q: [f64; 4]) -> [[f64; 3]; 3] {
    let n = (q.iter().map(|v| v * v).sum::<f64>()).sqrt();
    let [w, x, y, z] = [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn rotate(r: &[[f64; 3]; 3], p: [f64; 3]) -> [f64; 3] {
    [dot(r[0], p), dot(r[1], p), dot(r[2], p)]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 48,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn fits_are_equivariant_under_rigid_motions(
        q in prop::array::uniform4(-1.0f64..1.0)
            .prop_filter("non-zero", |q| q.iter().map(|v| v * v).sum::<f64>() > 0.05),
        t in prop::array::uniform3(-2.0f64..2.0),
        radius in 0.25f64..0.5,
        swept in 30.0f64..150.0,
        seed in 0u64..1000,
    ) {
        let r = rotation(q);
        let h = microwave(radius, swept);
        let pts = arc(&h, 80, 0.003, seed);
        let moved: Vec<PathPoint> = pts
            .iter()
            .map(|p| PathPoint { t_ns: p.t_ns, position: add(rotate(&r, p.position), t) })
            .collect();
        let a = fit_articulation(&pts, &params()).unwrap();
        let b = fit_articulation(&moved, &params()).unwrap();
        prop_assert_eq!(a.choice, b.choice);
        let (ra, rb) = (a.revolute.unwrap(), b.revolute.unwrap());
        prop_assert!(angle_deg(rotate(&r, ra.axis), rb.axis) < 1e-5);
        prop_assert!(line_distance(add(rotate(&r, ra.point), t), rb.point, rb.axis) < 1e-7);
        prop_assert!((ra.radius - rb.radius).abs() < 1e-7);
        prop_assert!((ra.swept_angle - rb.swept_angle).abs() < 1e-7);
        prop_assert_eq!(&ra.residuals.outliers, &rb.residuals.outliers);
        let (pa, pb) = (a.prismatic.unwrap(), b.prismatic.unwrap());
        prop_assert!(angle_deg(rotate(&r, pa.direction), pb.direction) < 1e-5);
        prop_assert!((pa.travel - pb.travel).abs() < 1e-7);
        for (ca, cb) in a.candidates.iter().zip(&b.candidates) {
            let (x, y) = (ca.bic.unwrap(), cb.bic.unwrap());
            prop_assert!((x - y).abs() < 1e-6 * (1.0 + x.abs()), "{} vs {}", x, y);
        }
    }
}
