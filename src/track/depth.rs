//! Depth from one camera: where a hand is in 3-D, from its landmarks in the image, its shape
//! in metres (the landmark model's metric landmarks) and the camera's intrinsics.
//!
//! The metric landmarks give the hand's shape and orientation about its centre, with the
//! camera's axes; the hand's position is the translation that projects that shape onto the
//! image landmarks best (least squares in pixels, Gauss-Newton on three unknowns). Its scale
//! comes from the model's idea of a hand's size, so a hand much larger or smaller than the
//! model's average lies proportionally farther or nearer than it is.

use crate::demo::Intrinsics;

/// Landmarks whose mean stands for the hand's position: the wrist and the four knuckles.
pub const PALM: [usize; 5] = [0, 5, 9, 13, 17];
const ITERATIONS: usize = 12;
/// Nearest a hand can be to the camera (m).
const MIN_DEPTH_M: f64 = 0.05;

/// The pixel where a point in the camera's frame (metres) projects.
pub fn project(k: &Intrinsics, p: [f64; 3]) -> [f64; 2] {
    [k.fx * p[0] / p[2] + k.cx, k.fy * p[1] / p[2] + k.cy]
}

/// The pixel where a point in the camera's frame projects; none at or behind the camera.
pub fn project_front(k: &Intrinsics, p: [f64; 3]) -> Option<[f64; 2]> {
    (p[2] > 1e-6).then(|| project(k, p))
}

/// The translation (camera frame, metres) that carries the metric landmarks `metric` onto
/// the image landmarks `image` best, or `None` when there is no solution in front of the
/// camera (too few points, a degenerate shape, or a fit that does not converge).
pub fn solve_translation(
    k: &Intrinsics,
    metric: &[[f64; 3]],
    image: &[[f64; 2]],
) -> Option<[f64; 3]> {
    let n = metric.len().min(image.len());
    if n < 3 {
        return None;
    }
    // Start from the scale: the spread of the points in pixels against their spread in metres.
    let mean2 = |pts: &[[f64; 2]]| {
        let s = pts
            .iter()
            .fold([0.0, 0.0], |a, p| [a[0] + p[0], a[1] + p[1]]);
        [s[0] / n as f64, s[1] / n as f64]
    };
    let c_img = mean2(&image[..n]);
    let spread_px = image[..n]
        .iter()
        .map(|p| (p[0] - c_img[0]).hypot(p[1] - c_img[1]))
        .sum::<f64>()
        / n as f64;
    let c_m = metric[..n]
        .iter()
        .fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
    let c_m = c_m.map(|v| v / n as f64);
    let spread_m = metric[..n]
        .iter()
        .map(|p| (p[0] - c_m[0]).hypot(p[1] - c_m[1]))
        .sum::<f64>()
        / n as f64;
    if !(spread_px > 0.0 && spread_m > 0.0) {
        return None;
    }
    let z = 0.5 * (k.fx + k.fy) * spread_m / spread_px;
    let mut t = [
        (c_img[0] - k.cx) * z / k.fx - c_m[0],
        (c_img[1] - k.cy) * z / k.fy - c_m[1],
        z - c_m[2],
    ];
    for _ in 0..ITERATIONS {
        // Normal equations of the reprojection residuals in t.
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for (m, px) in metric[..n].iter().zip(&image[..n]) {
            let p = [m[0] + t[0], m[1] + t[1], m[2] + t[2]];
            if p[2] < MIN_DEPTH_M {
                return None;
            }
            let proj = project(k, p);
            let r = [proj[0] - px[0], proj[1] - px[1]];
            let iz = 1.0 / p[2];
            let ju = [k.fx * iz, 0.0, -k.fx * p[0] * iz * iz];
            let jv = [0.0, k.fy * iz, -k.fy * p[1] * iz * iz];
            for a in 0..3 {
                for b in 0..3 {
                    jtj[a][b] += ju[a] * ju[b] + jv[a] * jv[b];
                }
                jtr[a] += ju[a] * r[0] + jv[a] * r[1];
            }
        }
        let step = solve3(jtj, jtr)?;
        for a in 0..3 {
            t[a] -= step[a];
        }
        if step.iter().map(|v| v * v).sum::<f64>().sqrt() < 1e-7 {
            break;
        }
    }
    (t.iter().all(|v| v.is_finite()) && t[2] + c_m[2] > MIN_DEPTH_M).then_some(t)
}

/// The hand's position (camera frame, metres): the mean of its palm landmarks carried by the
/// best translation.
pub fn hand_position(k: &Intrinsics, metric: &[[f64; 3]], image: &[[f64; 2]]) -> Option<[f64; 3]> {
    let t = solve_translation(k, metric, image)?;
    let palm: Vec<&[f64; 3]> = PALM.iter().filter_map(|&i| metric.get(i)).collect();
    if palm.is_empty() {
        return None;
    }
    let mean = palm
        .iter()
        .fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
    Some([0, 1, 2].map(|i| mean[i] / palm.len() as f64 + t[i]))
}

/// Solves a 3x3 linear system by Cramer's rule; `None` when it is singular.
fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    if d.abs() < 1e-300 || !d.is_finite() {
        return None;
    }
    let mut out = [0.0; 3];
    for (col, o) in out.iter_mut().enumerate() {
        let mut m = a;
        for row in 0..3 {
            m[row][col] = b[row];
        }
        *o = det(m) / d;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A hand-sized shape: 21 points within about 9 cm.
    fn shape(rng: &mut impl Rng) -> Vec<[f64; 3]> {
        (0..21)
            .map(|i| {
                let finger = (i as f64 / 4.0).floor();
                [
                    -0.04 + 0.02 * finger + rng.random_range(-0.005..0.005),
                    0.045 - 0.018 * (i % 4) as f64 + rng.random_range(-0.005..0.005),
                    rng.random_range(-0.02..0.02),
                ]
            })
            .collect()
    }

    #[test]
    fn a_hand_projected_exactly_is_placed_where_it_was() {
        let k = Intrinsics::from_fov(640, 480, 60.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for truth in [[0.1, -0.05, 0.6], [-0.3, 0.2, 1.5], [0.0, 0.0, 0.3]] {
            let metric = shape(&mut rng);
            let image: Vec<[f64; 2]> = metric
                .iter()
                .map(|m| project(&k, [m[0] + truth[0], m[1] + truth[1], m[2] + truth[2]]))
                .collect();
            let t = solve_translation(&k, &metric, &image).unwrap();
            for a in 0..3 {
                assert!((t[a] - truth[a]).abs() < 1e-6, "{t:?} against {truth:?}");
            }
        }
    }

    #[test]
    fn half_a_pixel_of_noise_moves_a_hand_at_60_cm_by_under_a_centimetre() {
        let k = Intrinsics::from_fov(640, 480, 60.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let truth = [0.05, 0.1, 0.6];
        let mut worst: f64 = 0.0;
        for _ in 0..50 {
            let metric = shape(&mut rng);
            let image: Vec<[f64; 2]> = metric
                .iter()
                .map(|m| {
                    let p = project(&k, [m[0] + truth[0], m[1] + truth[1], m[2] + truth[2]]);
                    [
                        p[0] + rng.random_range(-0.5..0.5),
                        p[1] + rng.random_range(-0.5..0.5),
                    ]
                })
                .collect();
            let t = solve_translation(&k, &metric, &image).unwrap();
            let e = (0..3)
                .map(|a| (t[a] - truth[a]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst = worst.max(e);
        }
        assert!(worst < 0.01, "worst error {worst} m");
    }

    #[test]
    fn no_answer_for_a_shape_without_extent_or_too_few_points() {
        let k = Intrinsics::from_fov(640, 480, 60.0);
        assert!(solve_translation(&k, &[[0.0; 3]; 21], &[[320.0, 240.0]; 21]).is_none());
        assert!(solve_translation(&k, &[[0.0; 3]; 2], &[[1.0, 2.0]; 2]).is_none());
    }
}
