//! Drawing what was tracked onto a video's frames: the hands' landmarks and bones, a part's
//! outline, and the corners followed on it.

use super::roi::Image;
use crate::demo::HAND_BONES;

/// An 8-bit RGB colour.
pub type Color = [u8; 3];

/// Landmarks and bones of a hand.
pub const HAND: Color = [255, 64, 64];
/// A part's fitted outline.
pub const PART: Color = [64, 255, 64];
/// A corner moving with the part.
pub const MOVING: Color = [255, 255, 0];
/// A corner standing still.
pub const STILL: Color = [0, 160, 255];

fn put(image: &mut Image, x: i64, y: i64, c: Color) {
    if x >= 0 && y >= 0 && (x as usize) < image.width && (y as usize) < image.height {
        let i = 3 * (y as usize * image.width + x as usize);
        image.rgb[i..i + 3].copy_from_slice(&c);
    }
}

/// A disc of `radius` pixels at `p`.
pub fn disc(image: &mut Image, p: [f64; 2], radius: f64, c: Color) {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return;
    }
    let r = radius.ceil() as i64;
    let (cx, cy) = (p[0].round() as i64, p[1].round() as i64);
    for dy in -r..=r {
        for dx in -r..=r {
            if ((dx * dx + dy * dy) as f64) <= radius * radius {
                put(image, cx + dx, cy + dy, c);
            }
        }
    }
}

/// A line `width` pixels wide from `a` to `b`.
pub fn line(image: &mut Image, a: [f64; 2], b: [f64; 2], width: f64, c: Color) {
    if !a.iter().chain(&b).all(|v| v.is_finite() && v.abs() < 1e5) {
        return;
    }
    let steps = (b[0] - a[0]).abs().max((b[1] - a[1]).abs()).ceil().max(1.0) as usize;
    for i in 0..=steps {
        let s = i as f64 / steps as f64;
        let p = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
        disc(image, p, width / 2.0, c);
    }
}

/// A closed polygon's outline.
pub fn polygon(image: &mut Image, points: &[[f64; 2]], width: f64, c: Color) {
    for i in 0..points.len() {
        line(image, points[i], points[(i + 1) % points.len()], width, c);
    }
}

/// A hand's 21 landmarks (pixels) and the bones between them.
pub fn hand(image: &mut Image, landmarks: &[[f64; 2]]) {
    for &(a, b) in &HAND_BONES {
        if let (Some(&pa), Some(&pb)) = (landmarks.get(a), landmarks.get(b)) {
            line(image, pa, pb, 2.0, HAND);
        }
    }
    for &p in landmarks {
        disc(image, p, 2.5, [255, 255, 255]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blank() -> Image {
        Image {
            width: 20,
            height: 10,
            rgb: vec![0; 20 * 10 * 3],
        }
    }

    fn at(image: &Image, x: usize, y: usize) -> Color {
        let i = 3 * (y * image.width + x);
        [image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]]
    }

    #[test]
    fn a_line_covers_its_ends_and_stays_inside_the_image() {
        let mut image = blank();
        line(&mut image, [2.0, 2.0], [30.0, 2.0], 1.0, PART);
        assert_eq!(at(&image, 2, 2), PART);
        assert_eq!(at(&image, 19, 2), PART);
        assert_eq!(at(&image, 2, 5), [0, 0, 0]);
        // Off the image, or not finite: nothing drawn, no panic.
        line(&mut image, [-50.0, -50.0], [-40.0, -40.0], 3.0, HAND);
        line(&mut image, [f64::NAN, 0.0], [3.0, 3.0], 3.0, HAND);
        assert!(image.rgb.chunks(3).all(|p| p == PART || p == [0, 0, 0]));
    }
}
