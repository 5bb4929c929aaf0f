//! A synthetic hand seen by a camera, with its truth: a generic adult hand's 21 joints (in
//! MediaPipe's landmark order) posed before the camera, drawn by ray casting capsules about
//! its bones, skin-coloured and lit from the camera, over a plain background.
//!
//! It is what a hand tracker's depth from one camera is measured on: the image goes through
//! the tracker as a video frame would, and where the hand's joints really were is known.

use crate::demo::Intrinsics;
use crate::geom::Iso3;
use crate::track::depth::project;
use crate::track::roi::Image;
use rapier3d::glamx::DVec3;

/// The joints of a generic adult right hand, open and flat (metres, in the hand's frame: the
/// wrist at the origin, y from the wrist towards the fingers, x towards the thumb, z out of
/// the palm), in MediaPipe's order: wrist, thumb CMC..tip, then index, middle, ring and
/// little finger, each MCP..tip. About 19 cm from the wrist to the middle fingertip and 6 cm
/// across the knuckles: an ordinary hand, not any tracker's model of one.
pub fn joints() -> [DVec3; 21] {
    let mut j = [DVec3::ZERO; 21];
    let thumb = [
        [0.022, 0.020],
        [0.045, 0.042],
        [0.062, 0.068],
        [0.074, 0.092],
    ];
    for (i, [x, y]) in thumb.into_iter().enumerate() {
        j[1 + i] = DVec3::new(x, y, 0.0);
    }
    // Per finger: its knuckle, its phalanges' lengths and how far it spreads from straight.
    let fingers: [([f64; 2], [f64; 3], f64); 4] = [
        ([0.030, 0.085], [0.040, 0.024, 0.020], 0.12),
        ([0.010, 0.090], [0.045, 0.027, 0.022], 0.03),
        ([-0.010, 0.085], [0.042, 0.026, 0.021], -0.06),
        ([-0.028, 0.075], [0.032, 0.019, 0.018], -0.16),
    ];
    for (f, ([x, y], lengths, spread)) in fingers.into_iter().enumerate() {
        let base = 5 + 4 * f;
        let dir = DVec3::new(spread.sin(), spread.cos(), 0.0);
        let mut p = DVec3::new(x, y, 0.0);
        j[base] = p;
        for (k, l) in lengths.into_iter().enumerate() {
            p += dir * l;
            j[base + 1 + k] = p;
        }
    }
    j
}

/// A capsule: the points within `radius` of the segment from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Capsule {
    /// One end of its axis.
    pub a: DVec3,
    /// The other end.
    pub b: DVec3,
    /// Its radius (m).
    pub radius: f64,
}

impl Capsule {
    /// Where a ray from the origin along the unit direction `d` first meets it, and the
    /// surface's unit normal there.
    pub fn hit(&self, d: DVec3) -> Option<(f64, DVec3)> {
        let mut best: Option<(f64, DVec3)> = None;
        let mut keep = |t: f64, n: DVec3| {
            if t > 0.0 && best.is_none_or(|(bt, _)| t < bt) {
                best = Some((t, n));
            }
        };
        let axis = self.b - self.a;
        let len = axis.length();
        let r2 = self.radius * self.radius;
        if len > 1e-12 {
            let u = axis / len;
            // The side: |(t d - a) x u| = r.
            let (dxu, axu) = (d.cross(u), (-self.a).cross(u));
            let qa = dxu.length_squared();
            let qb = 2.0 * dxu.dot(axu);
            let qc = axu.length_squared() - r2;
            let disc = qb * qb - 4.0 * qa * qc;
            if qa > 1e-15 && disc >= 0.0 {
                let t = (-qb - disc.sqrt()) / (2.0 * qa);
                let p = d * t;
                let s = (p - self.a).dot(u);
                if (0.0..=len).contains(&s) {
                    keep(t, (p - (self.a + u * s)) / self.radius);
                }
            }
        }
        for c in [self.a, self.b] {
            let bb = d.dot(c);
            let disc = bb * bb - (c.length_squared() - r2);
            if disc >= 0.0 {
                let t = bb - disc.sqrt();
                keep(t, (d * t - c) / self.radius);
            }
        }
        best
    }
}

/// The capsules of the hand posed by `pose` (hand frame to camera frame), scaled by `scale`:
/// the palm as broad capsules from near the wrist to each knuckle, the fingers' and thumb's
/// bones, and the forearm.
pub fn capsules(pose: &Iso3, scale: f64) -> Vec<Capsule> {
    let j = joints();
    let at = |p: DVec3| *pose * (p * scale);
    let mut out = Vec::new();
    let mut bone = |a: DVec3, b: DVec3, r: f64| {
        out.push(Capsule {
            a: at(a),
            b: at(b),
            radius: r * scale,
        })
    };
    for f in 0..4 {
        let base = 5 + 4 * f;
        bone(j[0] * 0.7 + j[base] * 0.3 - DVec3::Y * 0.01, j[base], 0.017);
        for (k, r) in [0.0095, 0.0085, 0.0078].into_iter().enumerate() {
            bone(j[base + k], j[base + k + 1], r);
        }
    }
    for (k, r) in [0.02, 0.011, 0.0095, 0.0085].into_iter().enumerate() {
        bone(j[k], j[k + 1], r);
    }
    bone(j[0] + DVec3::Y * 0.01, j[0] - DVec3::Y * 0.25, 0.03);
    out
}

/// The skin's colour, lit face-on.
const SKIN: [f64; 3] = [222.0, 170.0, 138.0];
/// The background's colour.
const BACKGROUND: [u8; 3] = [190, 196, 204];
/// The share of the light that reaches a surface whatever its slope.
const AMBIENT: f64 = 0.35;

/// The pixels (with their rectangle) that a capsule may cover: the projection of its
/// bounding box, or none where it reaches behind the camera.
fn footprint(k: &Intrinsics, c: &Capsule) -> Option<[usize; 4]> {
    let (lo, hi) = (
        c.a.min(c.b) - DVec3::splat(c.radius),
        c.a.max(c.b) + DVec3::splat(c.radius),
    );
    if lo.z <= 1e-6 {
        return None;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    for i in 0..8 {
        let p = DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let [u, v] = project(k, p.to_array());
        (x0, y0, x1, y1) = (x0.min(u), y0.min(v), x1.max(u), y1.max(v));
    }
    let clamp = |v: f64, n: u32| v.floor().clamp(0.0, n as f64) as usize;
    Some([
        clamp(x0, k.width),
        clamp(y0, k.height),
        clamp(x1 + 1.0, k.width),
        clamp(y1 + 1.0, k.height),
    ])
}

/// Draws capsules as the camera `k` sees them (camera frame, OpenCV axes), each pixel the
/// nearest surface along its centre's ray.
pub fn render(k: &Intrinsics, capsules: &[Capsule]) -> Image {
    let (w, h) = (k.width as usize, k.height as usize);
    let mut depth = vec![f64::INFINITY; w * h];
    let mut shade = vec![0.0f64; w * h];
    for c in capsules {
        let Some([x0, y0, x1, y1]) = footprint(k, c) else {
            continue;
        };
        for y in y0..y1 {
            for x in x0..x1 {
                let d = DVec3::new(
                    (x as f64 + 0.5 - k.cx) / k.fx,
                    (y as f64 + 0.5 - k.cy) / k.fy,
                    1.0,
                )
                .normalize();
                if let Some((t, n)) = c.hit(d) {
                    let i = y * w + x;
                    if t < depth[i] {
                        depth[i] = t;
                        shade[i] = AMBIENT + (1.0 - AMBIENT) * n.dot(d).abs();
                    }
                }
            }
        }
    }
    let mut rgb = Vec::with_capacity(w * h * 3);
    for (z, s) in depth.iter().zip(&shade) {
        if z.is_finite() {
            rgb.extend(SKIN.map(|c| (c * s).round().clamp(0.0, 255.0) as u8));
        } else {
            rgb.extend(BACKGROUND);
        }
    }
    Image {
        width: w,
        height: h,
        rgb,
    }
}

/// A hand before a camera, and where its joints are (camera frame, metres).
#[derive(Clone, Debug)]
pub struct HandView {
    /// The camera's image.
    pub image: Image,
    /// The 21 joints in the camera's frame.
    pub joints: [DVec3; 21],
}

/// The hand scaled by `scale` with its wrist at `pose` (hand frame to camera frame; the
/// camera's frame has x right, y down, z forward), as the camera `k` sees it.
pub fn view(k: &Intrinsics, pose: &Iso3, scale: f64) -> HandView {
    let joints = joints().map(|p| *pose * (p * scale));
    HandView {
        image: render(k, &capsules(pose, scale)),
        joints,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::glamx::DQuat;

    /// Whether a pixel is the skin's colour (red well above blue), not the background's.
    fn is_skin(p: &[u8]) -> bool {
        p[0] as i32 - p[2] as i32 > 20
    }

    /// Whether the pixel at (x, y) is skin.
    fn skin_at(img: &Image, x: usize, y: usize) -> bool {
        is_skin(&img.rgb[(y * img.width + x) * 3..])
    }

    fn skin_pixels(img: &Image) -> usize {
        img.rgb.chunks(3).filter(|p| is_skin(p)).count()
    }

    #[test]
    fn a_ball_covers_the_disc_its_projection_works_out_to() {
        let k = Intrinsics::from_fov(320, 240, 60.0);
        for (r, z) in [(0.05, 0.6), (0.03, 1.2), (0.08, 0.4)] {
            let c = Capsule {
                a: DVec3::new(0.0, 0.0, z),
                b: DVec3::new(0.0, 0.0, z),
                radius: r,
            };
            let img = render(&k, &[c]);
            // A sphere on the optical axis projects to a disc of radius f r / sqrt(z² - r²).
            let disc = std::f64::consts::PI * (k.fx * r / (z * z - r * r).sqrt()).powi(2);
            let n = skin_pixels(&img) as f64;
            assert!(
                (n / disc - 1.0).abs() < 0.03,
                "{n} pixels against {disc:.0}"
            );
        }
    }

    #[test]
    fn a_capsule_across_the_view_is_as_wide_and_long_as_projected() {
        let k = Intrinsics::from_fov(320, 240, 60.0);
        let z = 0.8;
        let c = Capsule {
            a: DVec3::new(-0.1, 0.0, z),
            b: DVec3::new(0.1, 0.0, z),
            radius: 0.02,
        };
        let img = render(&k, &[c]);
        let row = |y: usize| -> usize { (0..img.width).filter(|&x| skin_at(&img, x, y)).count() };
        // Through its axis: from one end cap to the other, 0.24 m at 0.8 m.
        let long = row(k.cy as usize) as f64;
        assert!((long - k.fx * 0.24 / z).abs() < 3.0, "{long}");
        let col = (0..img.height).filter(|&y| skin_at(&img, 160, y)).count() as f64;
        assert!((col - k.fx * 0.04 / z).abs() < 2.0, "{col}");
    }

    #[test]
    fn the_nearer_surface_hides_the_farther_and_faces_light_brighter_than_slopes() {
        let k = Intrinsics::from_fov(160, 120, 60.0);
        let far = Capsule {
            a: DVec3::new(0.0, 0.0, 1.0),
            b: DVec3::new(0.0, 0.0, 1.0),
            radius: 0.2,
        };
        let near = Capsule {
            radius: 0.05,
            a: DVec3::new(0.0, 0.0, 0.5),
            b: DVec3::new(0.0, 0.0, 0.5),
        };
        let img = render(&k, &[far, near]);
        let centre = &img.rgb[(60 * 160 + 80) * 3..][..3];
        assert_eq!(centre[0], SKIN[0].round() as u8, "face-on, fully lit");
        // The near ball's rim, 16 px from the centre at 0.5 m, is darker than its middle.
        let rim = &img.rgb[(60 * 160 + 80 + 13) * 3..][..3];
        assert!(rim[0] < centre[0], "{rim:?} against {centre:?}");
    }

    #[test]
    fn the_hand_is_of_ordinary_size_and_its_joints_are_where_it_is_drawn() {
        let j = joints();
        let length = (j[12] - j[0]).length();
        assert!((0.17..0.21).contains(&length), "{length}");
        let k = Intrinsics::from_fov(640, 480, 60.0);
        let pose = Iso3::from_parts(
            DVec3::new(0.0, 0.05, 0.6),
            DQuat::from_rotation_x(std::f64::consts::PI),
        );
        let v = view(&k, &pose, 1.0);
        for (i, p) in v.joints.iter().enumerate() {
            let [u, w] = project(&k, p.to_array());
            assert!(
                skin_at(&v.image, u as usize, w as usize),
                "joint {i} at ({u:.0}, {w:.0}) is not on the hand"
            );
        }
        // Fingers up: the middle fingertip above the wrist in the image.
        assert!(v.joints[12].y < v.joints[0].y);
    }
}
