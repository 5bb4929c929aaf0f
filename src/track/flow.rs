//! Sparse optical flow: Shi-Tomasi corners ("Good features to track", CVPR 1994) followed from
//! frame to frame by pyramidal Lucas-Kanade (Bouguet, "Pyramidal implementation of the
//! Lucas Kanade feature tracker", 2000), each track checked forward and backward (Kalal,
//! Mikolajczyk and Matas, "Forward-backward error", ICPR 2010).

use super::roi::Image;

/// The binomial kernel [1 4 6 4 1] / 16 the image is blurred by.
const BINOMIAL: [f32; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];

/// A grey image in floating point (0 to 255), rows top to bottom.
#[derive(Clone, Debug, PartialEq)]
pub struct Gray {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// `width * height` intensities.
    pub data: Vec<f32>,
}

impl Gray {
    /// The luma (ITU-R BT.601) of an RGB image.
    pub fn from_rgb(image: &Image) -> Gray {
        let data = image
            .rgb
            .chunks_exact(3)
            .map(|p| 0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32)
            .collect();
        Gray {
            width: image.width,
            height: image.height,
            data,
        }
    }

    fn at(&self, x: isize, y: isize) -> f32 {
        if self.width == 0 || self.height == 0 {
            return 0.0;
        }
        let x = x.clamp(0, self.width as isize - 1) as usize;
        let y = y.clamp(0, self.height as isize - 1) as usize;
        self.data[y * self.width + x]
    }

    /// The intensity at a sub-pixel place (bilinear; the border repeats outside).
    pub fn sample(&self, x: f64, y: f64) -> f32 {
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = ((x - x0) as f32, (y - y0) as f32);
        let (x0, y0) = (x0 as isize, y0 as isize);
        let top = self.at(x0, y0) * (1.0 - fx) + self.at(x0 + 1, y0) * fx;
        let bottom = self.at(x0, y0 + 1) * (1.0 - fx) + self.at(x0 + 1, y0 + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// The image blurred by the binomial kernel [1 4 6 4 1] / 16 and halved in each direction.
    fn half(&self) -> Gray {
        let (w, h) = (self.width.div_ceil(2), self.height.div_ceil(2));
        // Horizontal pass at the kept columns, then vertical at the kept rows.
        let mut rows = vec![0.0f32; w * self.height];
        for y in 0..self.height {
            for x in 0..w {
                let cx = 2 * x as isize;
                rows[y * w + x] = (0..5)
                    .map(|i| BINOMIAL[i] * self.at(cx + i as isize - 2, y as isize))
                    .sum();
            }
        }
        let horizontal = Gray {
            width: w,
            height: self.height,
            data: rows,
        };
        let mut data = vec![0.0f32; w * h];
        for y in 0..h {
            for x in 0..w {
                let cy = 2 * y as isize;
                data[y * w + x] = (0..5)
                    .map(|i| BINOMIAL[i] * horizontal.at(x as isize, cy + i as isize - 2))
                    .sum();
            }
        }
        Gray {
            width: w,
            height: h,
            data,
        }
    }

    /// The image blurred by the binomial kernel [1 4 6 4 1] / 16 in each direction, at full
    /// size.
    pub fn blurred(&self) -> Gray {
        let (w, h) = (self.width, self.height);
        let pass = |src: &Gray, dx: isize, dy: isize| {
            let mut data = vec![0.0f32; w * h];
            for y in 0..h as isize {
                for x in 0..w as isize {
                    data[y as usize * w + x as usize] = (0..5)
                        .map(|i| {
                            BINOMIAL[i]
                                * src.at(x + (i as isize - 2) * dx, y + (i as isize - 2) * dy)
                        })
                        .sum();
                }
            }
            Gray {
                width: w,
                height: h,
                data,
            }
        };
        pass(&pass(self, 1, 0), 0, 1)
    }

    /// The image's derivatives along x and y (central differences, the border repeated).
    fn gradients(&self) -> (Gray, Gray) {
        let mut gx = vec![0.0f32; self.data.len()];
        let mut gy = vec![0.0f32; self.data.len()];
        for y in 0..self.height as isize {
            for x in 0..self.width as isize {
                let i = y as usize * self.width + x as usize;
                gx[i] = 0.5 * (self.at(x + 1, y) - self.at(x - 1, y));
                gy[i] = 0.5 * (self.at(x, y + 1) - self.at(x, y - 1));
            }
        }
        let make = |data| Gray {
            width: self.width,
            height: self.height,
            data,
        };
        (make(gx), make(gy))
    }
}

/// An image at several scales, each half the one below, with its derivatives.
#[derive(Clone, Debug)]
pub struct Pyramid {
    levels: Vec<(Gray, Gray, Gray)>,
}

impl Pyramid {
    /// The pyramid of `image` with `levels` levels (1 = the image alone); a level is not
    /// made below 16 pixels on a side.
    pub fn new(image: Gray, levels: usize) -> Pyramid {
        let mut out = Vec::with_capacity(levels.max(1));
        let mut current = image;
        loop {
            let (gx, gy) = current.gradients();
            let next = (out.len() + 1 < levels && current.width >= 32 && current.height >= 32)
                .then(|| current.half());
            out.push((current, gx, gy));
            match next {
                Some(n) => current = n,
                None => break,
            }
        }
        Pyramid { levels: out }
    }

    /// The full-resolution image.
    pub fn base(&self) -> &Gray {
        &self.levels[0].0
    }
}

/// Settings of the Lucas-Kanade tracker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowParams {
    /// Half the side of the square window a point is matched over (px).
    pub half_window: usize,
    /// Pyramid levels.
    pub levels: usize,
    /// Most Gauss-Newton iterations per level.
    pub iterations: usize,
    /// An iteration moving the point less than this ends the level (px).
    pub epsilon: f64,
    /// Smallest eigenvalue of the window's gradient matrix per pixel ((grey levels / px)^2)
    /// below which the window holds too little texture to follow.
    pub min_eigen: f64,
    /// Largest distance between a point and where tracking back brings it (px).
    pub max_forward_backward_px: f64,
}

impl Default for FlowParams {
    fn default() -> Self {
        FlowParams {
            half_window: 7,
            levels: 3,
            iterations: 20,
            epsilon: 0.01,
            min_eigen: 1.0,
            max_forward_backward_px: 1.0,
        }
    }
}

/// The mean and standard deviation of some values.
fn mean_sd(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count().max(1) as f64;
    let mean = values.clone().sum::<f64>() / n;
    let var = values.map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// Where `point` of `from` lies in `to`, starting from `guess` (a displacement); none where
/// the window has too little texture or the point leaves the image.
fn lucas_kanade(from: &Pyramid, to: &Pyramid, point: [f64; 2], p: &FlowParams) -> Option<[f64; 2]> {
    let r = p.half_window as isize;
    let n = ((2 * r + 1) * (2 * r + 1)) as f64;
    let top = from.levels.len().min(to.levels.len());
    let mut g = [0.0f64; 2];
    for level in (0..top).rev() {
        let scale = (1u32 << level) as f64;
        let (i_img, gx, gy) = &from.levels[level];
        let j_img = &to.levels[level].0;
        let (px, py) = (point[0] / scale, point[1] / scale);
        let mut template = Vec::with_capacity(n as usize);
        let (mut gxx, mut gxy, mut gyy) = (0.0f64, 0.0f64, 0.0f64);
        for dy in -r..=r {
            for dx in -r..=r {
                let (x, y) = (px + dx as f64, py + dy as f64);
                let (ix, iy) = (gx.sample(x, y) as f64, gy.sample(x, y) as f64);
                gxx += ix * ix;
                gxy += ix * iy;
                gyy += iy * iy;
                template.push((i_img.sample(x, y) as f64, ix, iy));
            }
        }
        let det = gxx * gyy - gxy * gxy;
        let min_eig = smaller_eigenvalue(gxx, gxy, gyy);
        if min_eig.is_nan() || min_eig / n < p.min_eigen || det <= 0.0 {
            // Fine texture blurred away at a coarse level: that level says nothing, the
            // finer ones still may. Only the full image decides that a point is lost.
            if level == 0 {
                return None;
            }
            g = [2.0 * g[0], 2.0 * g[1]];
            continue;
        }
        let (mean_i, sd_i) = mean_sd(template.iter().map(|t| t.0));
        let mut v = [0.0f64; 2];
        let mut window = vec![0.0f64; template.len()];
        for _ in 0..p.iterations {
            let mut k = 0;
            for dy in -r..=r {
                for dx in -r..=r {
                    let x = px + g[0] + v[0] + dx as f64;
                    let y = py + g[1] + v[1] + dy as f64;
                    window[k] = j_img.sample(x, y) as f64;
                    k += 1;
                }
            }
            // The window's brightness and contrast brought to the template's: a camera's
            // exposure changing between frames is no motion.
            let (mean_j, sd_j) = mean_sd(window.iter().copied());
            let gain = if sd_j > 1e-6 { sd_i / sd_j } else { 1.0 };
            let (mut bx, mut by) = (0.0, 0.0);
            for ((i, ix, iy), j) in template.iter().zip(&window) {
                let diff = (i - mean_i) - gain * (j - mean_j);
                bx += diff * ix;
                by += diff * iy;
            }
            let step = [(gyy * bx - gxy * by) / det, (gxx * by - gxy * bx) / det];
            v[0] += step[0];
            v[1] += step[1];
            if step[0].hypot(step[1]) < p.epsilon {
                break;
            }
        }
        g = if level == 0 {
            [g[0] + v[0], g[1] + v[1]]
        } else {
            [2.0 * (g[0] + v[0]), 2.0 * (g[1] + v[1])]
        };
    }
    let out = [point[0] + g[0], point[1] + g[1]];
    let base = to.base();
    let inside = out[0] >= 0.0
        && out[1] >= 0.0
        && out[0] <= (base.width - 1) as f64
        && out[1] <= (base.height - 1) as f64;
    (inside && out.iter().all(|v| v.is_finite())).then_some(out)
}

/// Where each point of `from` lies in `to`: none for a point lost (too little texture, out of
/// the image, or tracked back more than [`FlowParams::max_forward_backward_px`] from where it
/// started).
pub fn track_points(
    from: &Pyramid,
    to: &Pyramid,
    points: &[[f64; 2]],
    p: &FlowParams,
) -> Vec<Option<[f64; 2]>> {
    points
        .iter()
        .map(|&pt| {
            let forward = lucas_kanade(from, to, pt, p)?;
            let back = lucas_kanade(to, from, forward, p)?;
            ((back[0] - pt[0]).hypot(back[1] - pt[1]) <= p.max_forward_backward_px)
                .then_some(forward)
        })
        .collect()
}

/// Settings of the corner detector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerParams {
    /// Half the side of the window the gradient matrix is summed over (px).
    pub half_window: usize,
    /// Most corners returned.
    pub max_corners: usize,
    /// A corner's response (smallest eigenvalue per pixel) at least this fraction of the
    /// strongest's.
    pub quality: f64,
    /// A corner's response at least this much ((grey levels / px)^2).
    pub min_response: f64,
    /// Least distance between two corners, and from a corner to `avoid` (px).
    pub min_distance: f64,
}

impl Default for CornerParams {
    fn default() -> Self {
        CornerParams {
            half_window: 3,
            max_corners: 100,
            quality: 0.02,
            min_response: 4.0,
            min_distance: 8.0,
        }
    }
}

/// A rectangle of an image: columns `x0..x1`, rows `y0..y1` (px).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    /// First column.
    pub x0: usize,
    /// First row.
    pub y0: usize,
    /// One past the last column.
    pub x1: usize,
    /// One past the last row.
    pub y1: usize,
}

impl Region {
    /// The pixels of a `width` x `height` image that a polygon's box covers.
    pub fn around(outline: &[[f64; 2]], width: usize, height: usize) -> Region {
        let (xs, ys) = (outline.iter().map(|p| p[0]), outline.iter().map(|p| p[1]));
        let clamp = |v: f64, hi: usize| v.clamp(0.0, hi as f64) as usize;
        Region {
            x0: clamp(xs.clone().fold(f64::INFINITY, f64::min).floor(), width),
            y0: clamp(ys.clone().fold(f64::INFINITY, f64::min).floor(), height),
            x1: clamp(xs.fold(f64::NEG_INFINITY, f64::max).ceil() + 1.0, width),
            y1: clamp(ys.fold(f64::NEG_INFINITY, f64::max).ceil() + 1.0, height),
        }
    }
}

/// Shi-Tomasi corners of a pyramid's full-resolution image (from the gradients it holds)
/// within `region` where `keep` allows (a pixel's centre), strongest first, none nearer than
/// [`CornerParams::min_distance`] to each other or to a point of `avoid`.
pub fn corners(
    pyramid: &Pyramid,
    region: Region,
    keep: impl Fn(f64, f64) -> bool,
    avoid: &[[f64; 2]],
    p: &CornerParams,
) -> Vec<[f64; 2]> {
    let (image, gx, gy) = &pyramid.levels[0];
    let r = p.half_window;
    // The region grown by the window and a pixel, within the image; the work is done there.
    let x0 = region.x0.saturating_sub(r + 1);
    let y0 = region.y0.saturating_sub(r + 1);
    let x1 = (region.x1 + r + 1).min(image.width);
    let y1 = (region.y1 + r + 1).min(image.height);
    if x1 <= x0 + 2 * r + 2 || y1 <= y0 + 2 * r + 2 {
        return Vec::new();
    }
    let (w, h) = (x1 - x0, y1 - y0);
    // Integral images of the gradient products.
    let mut sums = vec![[0.0f64; 3]; (w + 1) * (h + 1)];
    for y in 0..h {
        let mut row = [0.0f64; 3];
        for x in 0..w {
            let i = (y0 + y) * image.width + x0 + x;
            let (a, b) = (gx.data[i] as f64, gy.data[i] as f64);
            row[0] += a * a;
            row[1] += a * b;
            row[2] += b * b;
            let above = sums[y * (w + 1) + x + 1];
            sums[(y + 1) * (w + 1) + x + 1] = [0, 1, 2].map(|k| above[k] + row[k]);
        }
    }
    let n = ((2 * r + 1) * (2 * r + 1)) as f64;
    let mut response = vec![0.0f64; w * h];
    for y in r..h.saturating_sub(r) {
        for x in r..w.saturating_sub(r) {
            let (gx, gy) = (x0 + x, y0 + y);
            let within = gx >= region.x0 && gx < region.x1 && gy >= region.y0 && gy < region.y1;
            if !within || !keep(gx as f64, gy as f64) {
                continue;
            }
            let s = |xx: usize, yy: usize| sums[yy * (w + 1) + xx];
            let (a, b, c, d) = (
                s(x - r, y - r),
                s(x + r + 1, y - r),
                s(x - r, y + r + 1),
                s(x + r + 1, y + r + 1),
            );
            let m = [0, 1, 2].map(|k| (d[k] - b[k] - c[k] + a[k]) / n);
            response[y * w + x] = smaller_eigenvalue(m[0], m[1], m[2]);
        }
    }
    let strongest = response.iter().cloned().fold(0.0f64, f64::max);
    let floor = (p.quality * strongest).max(p.min_response);
    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    for y in 1..h.saturating_sub(1) {
        for x in 1..w.saturating_sub(1) {
            let v = response[y * w + x];
            let local_max = v >= floor
                && (-1isize..=1).all(|dy| {
                    (-1isize..=1).all(|dx| {
                        response[(y as isize + dy) as usize * w + (x as isize + dx) as usize] <= v
                    })
                });
            if local_max {
                candidates.push((v, x, y));
            }
        }
    }
    candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut out: Vec<[f64; 2]> = Vec::new();
    let far = |q: [f64; 2], s: &[[f64; 2]]| {
        s.iter()
            .all(|o| (o[0] - q[0]).hypot(o[1] - q[1]) >= p.min_distance)
    };
    for (_, x, y) in candidates {
        if out.len() >= p.max_corners {
            break;
        }
        let q = [(x0 + x) as f64, (y0 + y) as f64];
        if far(q, &out) && far(q, avoid) {
            out.push(q);
        }
    }
    out
}

/// The smaller eigenvalue of the symmetric 2x2 matrix [[xx, xy], [xy, yy]] (a gradient
/// structure tensor): how well a window's texture pins its motion down.
fn smaller_eigenvalue(xx: f64, xy: f64, yy: f64) -> f64 {
    0.5 * (xx + yy - ((xx - yy).powi(2) + 4.0 * xy * xy).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth textured pattern (sums of sines), shifted by (sx, sy).
    fn pattern(w: usize, h: usize, sx: f64, sy: f64) -> Gray {
        let data = (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f64 - sx, (i / w) as f64 - sy);
                (128.0
                    + 50.0 * (x / 7.0).sin() * (y / 9.0).cos()
                    + 40.0 * ((x + 2.0 * y) / 13.0).sin()) as f32
            })
            .collect();
        Gray {
            width: w,
            height: h,
            data,
        }
    }

    #[test]
    fn a_shifted_pattern_is_followed_to_a_hundredth_of_a_pixel() {
        // A shift larger than the window, which only the pyramid can follow.
        let (sx, sy) = (9.3, -6.6);
        let a = Pyramid::new(pattern(160, 120, 0.0, 0.0), 3);
        let b = Pyramid::new(pattern(160, 120, sx, sy), 3);
        let points = [[60.0, 50.0], [80.5, 70.25], [100.0, 40.0]];
        let tracked = track_points(&a, &b, &points, &FlowParams::default());
        for (p, q) in points.iter().zip(&tracked) {
            let q = q.expect("tracked");
            assert!((q[0] - p[0] - sx).abs() < 0.02, "{q:?} from {p:?}");
            assert!((q[1] - p[1] - sy).abs() < 0.02, "{q:?} from {p:?}");
        }
    }

    #[test]
    fn a_change_of_exposure_is_no_motion() {
        let (sx, sy) = (3.4, 2.2);
        let a = Pyramid::new(pattern(160, 120, 0.0, 0.0), 3);
        let mut brighter = pattern(160, 120, sx, sy);
        for v in &mut brighter.data {
            *v = 0.6 * *v + 70.0;
        }
        let b = Pyramid::new(brighter, 3);
        let tracked = track_points(&a, &b, &[[70.0, 60.0]], &FlowParams::default());
        let q = tracked[0].expect("tracked");
        assert!(
            (q[0] - 70.0 - sx).abs() < 0.02 && (q[1] - 60.0 - sy).abs() < 0.02,
            "{q:?}"
        );
    }

    #[test]
    fn a_flat_window_is_not_tracked() {
        let flat = Gray {
            width: 64,
            height: 64,
            data: vec![100.0; 64 * 64],
        };
        let a = Pyramid::new(flat.clone(), 2);
        let tracked = track_points(&a, &a, &[[32.0, 32.0]], &FlowParams::default());
        assert_eq!(tracked, vec![None]);
    }

    #[test]
    fn a_point_occluded_in_the_next_frame_fails_the_backward_check() {
        let a = pattern(120, 120, 0.0, 0.0);
        let mut b = pattern(120, 120, 2.0, 0.0);
        // The neighbourhood of the point is painted over by something that does not move
        // with the pattern.
        for y in 50..70 {
            for x in 50..70 {
                b.data[y * 120 + x] = ((x * 37 + y * 91) % 255) as f32;
            }
        }
        let (pa, pb) = (Pyramid::new(a, 3), Pyramid::new(b, 3));
        let tracked = track_points(
            &pa,
            &pb,
            &[[60.0, 60.0], [20.0, 90.0]],
            &FlowParams::default(),
        );
        assert!(tracked[0].is_none() || (tracked[0].unwrap()[0] - 62.0).abs() > 0.5);
        assert!((tracked[1].unwrap()[0] - 22.0).abs() < 0.05);
    }

    #[test]
    fn the_corners_of_a_square_are_found_and_kept_apart() {
        let (w, h) = (80, 80);
        let mut data = vec![20.0f32; w * h];
        for y in 20..60 {
            for x in 20..60 {
                data[y * w + x] = 220.0;
            }
        }
        let image = Gray {
            width: w,
            height: h,
            data,
        };
        let all = Region {
            x0: 0,
            y0: 0,
            x1: w,
            y1: h,
        };
        let image = Pyramid::new(image, 1);
        let found = corners(&image, all, |_, _| true, &[], &CornerParams::default());
        assert_eq!(found.len(), 4, "{found:?}");
        // The smallest eigenvalue over a box window peaks inside the corner, by up to the
        // window's half side.
        for c in [[20.0, 20.0], [59.0, 20.0], [20.0, 59.0], [59.0, 59.0]] {
            assert!(
                found
                    .iter()
                    .any(|f| (f[0] - c[0]).abs() <= 3.0 && (f[1] - c[1]).abs() <= 3.0),
                "{c:?} in {found:?}"
            );
        }
        // A mask keeps only the left ones; a point to avoid removes one more.
        let left = corners(
            &image,
            all,
            |x, _| x < 40.0,
            &[[20.0, 20.0]],
            &CornerParams::default(),
        );
        assert_eq!(left.len(), 1, "{left:?}");
        assert!(left[0][1] > 50.0);
        // A region gives the corners within it, where the whole image has them.
        let region = Region {
            x0: 40,
            y0: 40,
            x1: 80,
            y1: 80,
        };
        let corner = corners(&image, region, |_, _| true, &[], &CornerParams::default());
        assert_eq!(corner.len(), 1, "{corner:?}");
        assert!(found.contains(&corner[0]), "{corner:?} not in {found:?}");
    }
}
