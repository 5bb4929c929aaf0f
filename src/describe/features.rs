//! Kinematic features of a segment for learned captioners (feature kind `lfo.kinematic.v1`).
//!
//! A segment's hand path is resampled at a fixed rate (at most `max_frames` frames, spread
//! evenly over the segment when it is longer) and each frame gets, in this order:
//!
//! | index | feature |
//! |---|---|
//! | 0 | phase within the segment, 0 at its start and 1 at its end |
//! | 1 | the segment's duration (s) |
//! | 2..5 | hand position, world frame (m) |
//! | 5..8 | hand velocity (m/s), central differences on the resampled path |
//! | 8 | hand speed (m/s) |
//! | 9 | magnitude of the hand's acceleration (m/s^2) |
//! | 10..13 | hand displacement from the segment's first frame (m) |
//! | then, per grasp | hand minus the grasp point in the scene's initial state (3, m), and its length |
//! | then, per surface | height of the hand above the surface's top (m), and the horizontal distance outside its extent (m) |
//!
//! The grasps and surfaces are named by the model (`lfo.feature_grasps`,
//! `lfo.feature_surfaces` in its metadata), so a model trained on one scene's names runs on
//! any scene that has them.

use super::segment_points;
use crate::demo::PathPoint;
use crate::scene::surface_top;
use crate::scene::Scene;
use crate::split::Segment;
use rapier3d::glamx::DVec3;
use serde::{Deserialize, Serialize};

/// The feature kind of [`kinematic_features`], as named in a model's metadata.
pub const KINEMATIC_V1: &str = "lfo.kinematic.v1";

/// Number of per-frame features before the per-grasp and per-surface ones.
pub const BASE_DIM: usize = 13;

/// What to compute: the frame rate, the frame cap and the named scene entities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureSpec {
    /// Frames per second of the resampled path.
    pub rate_hz: f64,
    /// At most this many frames per segment.
    pub max_frames: usize,
    /// Grasps whose points the hand is measured against, in order.
    pub grasps: Vec<String>,
    /// Surfaces whose tops the hand is measured against, in order.
    pub surfaces: Vec<String>,
}

impl FeatureSpec {
    /// The spec for a scene: 10 frames per second, at most 64 frames, every grasp and surface
    /// of the scene in file order.
    pub fn for_scene(scene: &Scene) -> FeatureSpec {
        FeatureSpec {
            rate_hz: 10.0,
            max_frames: 64,
            grasps: scene.config.grasps.iter().map(|g| g.name.clone()).collect(),
            surfaces: scene
                .config
                .surfaces
                .iter()
                .map(|s| s.name.clone())
                .collect(),
        }
    }

    /// Features per frame.
    pub fn dim(&self) -> usize {
        BASE_DIM + 4 * self.grasps.len() + 2 * self.surfaces.len()
    }
}

/// The features of one segment: `frames` rows of `dim` values, row-major.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SegmentFeatures {
    /// Number of frames.
    pub frames: usize,
    /// Features per frame.
    pub dim: usize,
    /// The values, `frames * dim`.
    pub values: Vec<f32>,
}

/// The scene's reference points for a spec: grasp points and surface tops with extents.
#[derive(Clone, Debug)]
pub struct FeatureFrame {
    grasps: Vec<DVec3>,
    surfaces: Vec<(DVec3, [f64; 2])>,
}

impl FeatureFrame {
    /// Looks up the spec's grasps and surfaces in the scene (its initial state).
    pub fn new(spec: &FeatureSpec, scene: &Scene) -> Result<FeatureFrame, String> {
        let mut grasps = Vec::with_capacity(spec.grasps.len());
        for name in &spec.grasps {
            let g = scene
                .config
                .grasps
                .iter()
                .find(|g| &g.name == name)
                .ok_or_else(|| {
                    format!("the scene has no grasp '{name}' (the model's features need it)")
                })?;
            let pose = scene
                .link_pose(&g.object, g.link.as_deref())
                .ok_or_else(|| format!("grasp '{name}': the scene has no pose for its object"))?;
            grasps.push(pose * DVec3::from_array(g.point));
        }
        let mut surfaces = Vec::with_capacity(spec.surfaces.len());
        for name in &spec.surfaces {
            let top = surface_top(scene, name).ok_or_else(|| {
                format!("the scene has no surface '{name}' (the model's features need it)")
            })?;
            surfaces.push(top);
        }
        Ok(FeatureFrame { grasps, surfaces })
    }
}

/// The hand position at time `t` (ns), linearly interpolated; clamped at the ends.
fn position_at(pts: &[PathPoint], t: f64) -> DVec3 {
    let i = pts.partition_point(|p| (p.t_ns as f64) < t);
    if i == 0 {
        return DVec3::from_array(pts[0].position);
    }
    if i >= pts.len() {
        return DVec3::from_array(pts[pts.len() - 1].position);
    }
    let (a, b) = (&pts[i - 1], &pts[i]);
    let span = (b.t_ns - a.t_ns) as f64;
    let w = if span > 0.0 {
        (t - a.t_ns as f64) / span
    } else {
        1.0
    };
    DVec3::from_array(a.position).lerp(DVec3::from_array(b.position), w)
}

/// The features of one segment of a world-frame hand path.
///
/// A segment with fewer than two path points (a tracking gap) gets two frames at the nearest
/// known position, so every segment has features.
pub fn kinematic_features(
    path: &[PathPoint],
    segment: &Segment,
    spec: &FeatureSpec,
    frame: &FeatureFrame,
) -> SegmentFeatures {
    let dim = spec.dim();
    let start = segment.start_ns as f64;
    let end = (segment.end_ns as f64).max(start);
    let duration = (end - start) / 1e9;
    let wanted = (duration * spec.rate_hz).ceil() as usize + 1;
    let frames = wanted.clamp(2, spec.max_frames.max(2));
    let pts = segment_points(path, segment);
    let source: &[PathPoint] = if pts.len() >= 2 { pts } else { path };
    let dt = if frames > 1 {
        duration / (frames - 1) as f64
    } else {
        0.0
    };
    let pos: Vec<DVec3> = (0..frames)
        .map(|k| {
            let t = start + (end - start) * k as f64 / (frames - 1) as f64;
            if source.is_empty() {
                DVec3::ZERO
            } else {
                position_at(source, t)
            }
        })
        .collect();
    let vel: Vec<DVec3> = (0..frames)
        .map(|k| {
            if dt <= 0.0 {
                return DVec3::ZERO;
            }
            let (a, b) = (k.saturating_sub(1), (k + 1).min(frames - 1));
            (pos[b] - pos[a]) / (dt * (b - a) as f64)
        })
        .collect();
    let mut values = Vec::with_capacity(frames * dim);
    for k in 0..frames {
        let p = pos[k];
        let v = vel[k];
        let acc = if dt > 0.0 {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(frames - 1));
            ((vel[b] - vel[a]) / (dt * (b - a) as f64)).length()
        } else {
            0.0
        };
        let d0 = p - pos[0];
        let row = [
            k as f64 / (frames - 1) as f64,
            duration,
            p.x,
            p.y,
            p.z,
            v.x,
            v.y,
            v.z,
            v.length(),
            acc,
            d0.x,
            d0.y,
            d0.z,
        ];
        values.extend(row.iter().map(|&x| x as f32));
        for g in &frame.grasps {
            let r = p - *g;
            values.extend([r.x, r.y, r.z, r.length()].iter().map(|&x| x as f32));
        }
        for (top, extent) in &frame.surfaces {
            let outside = ((p.x - top.x).abs() - extent[0])
                .max((p.y - top.y).abs() - extent[1])
                .max(0.0);
            values.extend([(p.z - top.z) as f32, outside as f32]);
        }
    }
    SegmentFeatures {
        frames,
        dim,
        values,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(start_s: f64, end_s: f64) -> Segment {
        Segment {
            index: 0,
            start_frame: 0,
            end_frame: 0,
            start_ns: (start_s * 1e9) as i64,
            end_ns: (end_s * 1e9) as i64,
        }
    }

    fn frame_with(grasps: Vec<DVec3>, surfaces: Vec<(DVec3, [f64; 2])>) -> FeatureFrame {
        FeatureFrame { grasps, surfaces }
    }

    #[test]
    fn a_straight_line_at_constant_speed() {
        // x = 0.5 t (m), sampled at 30 Hz for 2 s.
        let path: Vec<PathPoint> = (0..=60)
            .map(|i| {
                let t = i as f64 / 30.0;
                PathPoint {
                    t_ns: (t * 1e9) as i64,
                    position: [0.5 * t, 0.0, 1.0],
                }
            })
            .collect();
        let spec = FeatureSpec {
            rate_hz: 10.0,
            max_frames: 64,
            grasps: vec!["g".into()],
            surfaces: vec!["s".into()],
        };
        let fr = frame_with(
            vec![DVec3::new(1.0, 0.0, 1.0)],
            vec![(DVec3::new(0.0, 0.0, 0.75), [0.2, 0.5])],
        );
        let f = kinematic_features(&path, &seg(0.5, 1.5), &spec, &fr);
        assert_eq!(f.dim, BASE_DIM + 4 + 2);
        assert_eq!(f.frames, 11);
        let row = |k: usize| &f.values[k * f.dim..(k + 1) * f.dim];
        let r5 = row(5); // t = 1.0 s, x = 0.5
        assert!((r5[0] - 0.5).abs() < 1e-6);
        assert!((r5[1] - 1.0).abs() < 1e-6);
        assert!((r5[2] - 0.5).abs() < 1e-6);
        assert!((r5[5] - 0.5).abs() < 1e-5, "vx {}", r5[5]);
        assert!((r5[8] - 0.5).abs() < 1e-5);
        assert!(r5[9].abs() < 1e-3, "no acceleration: {}", r5[9]);
        assert!((r5[10] - 0.25).abs() < 1e-6, "moved 0.25 m since the start");
        // Against the grasp at x = 1: 0.5 m short along x.
        assert!((r5[13] + 0.5).abs() < 1e-6 && (r5[16] - 0.5).abs() < 1e-6);
        // 0.25 m above the surface, 0.3 m beyond its half extent of 0.2 in x.
        assert!((r5[17] - 0.25).abs() < 1e-6);
        assert!((r5[18] - 0.3).abs() < 1e-6);
    }

    #[test]
    fn long_segments_are_capped() {
        let path: Vec<PathPoint> = (0..=300)
            .map(|i| PathPoint {
                t_ns: i * 100_000_000,
                position: [0.0; 3],
            })
            .collect();
        let spec = FeatureSpec {
            rate_hz: 10.0,
            max_frames: 16,
            grasps: vec![],
            surfaces: vec![],
        };
        let f = kinematic_features(&path, &seg(0.0, 30.0), &spec, &frame_with(vec![], vec![]));
        assert_eq!(f.frames, 16);
        assert_eq!(f.values.len(), 16 * BASE_DIM);
    }
}
