//! Poses as written in scene and task files, and their conversion to the math types.

use rapier3d::glamx::{DQuat, DVec3, EulerRot};

/// A rigid transform in f64: rotation then translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Iso3 {
    /// Rotation.
    pub rotation: DQuat,
    /// Translation.
    pub translation: DVec3,
}

impl Iso3 {
    /// The identity.
    pub const IDENTITY: Iso3 = Iso3 {
        rotation: DQuat::IDENTITY,
        translation: DVec3::ZERO,
    };

    /// A transform from a translation and a rotation.
    pub fn from_parts(translation: DVec3, rotation: DQuat) -> Iso3 {
        Iso3 {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    pub fn from_translation(translation: DVec3) -> Iso3 {
        Iso3::from_parts(translation, DQuat::IDENTITY)
    }

    /// A pure rotation.
    pub fn from_rotation(rotation: DQuat) -> Iso3 {
        Iso3::from_parts(DVec3::ZERO, rotation)
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Iso3 {
        let r = self.rotation.inverse();
        Iso3::from_parts(r * -self.translation, r)
    }

    /// Maps a world point into this frame.
    pub fn inverse_transform_point(&self, p: DVec3) -> DVec3 {
        self.rotation.inverse() * (p - self.translation)
    }
}

impl std::ops::Mul<Iso3> for Iso3 {
    type Output = Iso3;
    fn mul(self, o: Iso3) -> Iso3 {
        Iso3::from_parts(
            self.translation + self.rotation * o.translation,
            (self.rotation * o.rotation).normalize(),
        )
    }
}

impl std::ops::Mul<DVec3> for Iso3 {
    type Output = DVec3;
    fn mul(self, p: DVec3) -> DVec3 {
        self.translation + self.rotation * p
    }
}

use serde::{Deserialize, Serialize};

/// A rigid transform as written in files: a position (m) and fixed-axis roll, pitch, yaw (rad),
/// the URDF convention (`R = Rz(yaw) · Ry(pitch) · Rx(roll)`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// Position in metres.
    pub position: [f64; 3],
    /// Roll, pitch, yaw in radians.
    #[serde(default)]
    pub rpy: [f64; 3],
}

impl Pose {
    /// A pose from a position and roll, pitch, yaw.
    pub fn new(position: [f64; 3], rpy: [f64; 3]) -> Pose {
        Pose { position, rpy }
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(self.rpy.iter())
            .all(|v| v.is_finite())
    }

    /// The transform as a `Iso3`.
    pub fn to_dpose(&self) -> Iso3 {
        Iso3::from_parts(DVec3::from_array(self.position), rpy_to_quat(self.rpy))
    }

    /// The pose of a `Iso3`.
    pub fn from_dpose(p: &Iso3) -> Pose {
        let (yaw, pitch, roll) = p.rotation.to_euler(EulerRot::ZYX);
        Pose {
            position: p.translation.to_array(),
            rpy: [roll, pitch, yaw],
        }
    }
}

impl std::fmt::Display for Pose {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = self.position;
        let r = self.rpy;
        write!(
            f,
            "position [{:.3}, {:.3}, {:.3}] rpy [{:.3}, {:.3}, {:.3}]",
            p[0], p[1], p[2], r[0], r[1], r[2]
        )
    }
}

/// Roll, pitch, yaw (URDF convention) to a quaternion.
pub fn rpy_to_quat(rpy: [f64; 3]) -> DQuat {
    DQuat::from_euler(EulerRot::ZYX, rpy[2], rpy[1], rpy[0])
}

/// The rotation whose z axis is `approach` and whose y axis is horizontal (perpendicular to
/// world z and to `approach`); for a vertical approach the y axis is world y.
pub fn tool_rotation(approach: DVec3) -> DQuat {
    let z = approach.normalize();
    let mut y = DVec3::Z.cross(z);
    if y.length() < 1e-6 {
        y = DVec3::Y;
    }
    let y = y.normalize();
    let x = y.cross(z);
    DQuat::from_mat3(&rapier3d::glamx::DMat3::from_cols(x, y, z)).normalize()
}

/// The part of `p - c` across the unit `axis`: a point's offset from the axis through `c`.
pub fn radial(p: DVec3, c: DVec3, axis: DVec3) -> DVec3 {
    let r = p - c;
    r - axis * r.dot(axis)
}

/// The signed angle (rad) from `a` to `b` about the unit `axis` (both across it), positive by
/// the right-hand rule.
pub fn turn_about(a: DVec3, b: DVec3, axis: DVec3) -> f64 {
    a.cross(b).dot(axis).atan2(a.dot(b))
}

/// The signed angle (rad, in (-pi, pi]) that the rotation `q` turns about the unit `axis`:
/// the twist of its swing-twist decomposition, which leaves out any turn about other axes.
pub fn twist_about(q: DQuat, axis: DVec3) -> f64 {
    let along = DVec3::new(q.x, q.y, q.z).dot(axis);
    let a = 2.0 * along.atan2(q.w);
    a.sin().atan2(a.cos())
}

/// The `q` quantile of sorted values by nearest rank (the value at `(n - 1) q` rounded);
/// none for no values.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    Some(sorted[(last as f64 * q).round() as usize])
}

/// The indices of `count` of `n` items spread evenly over them, the first and the last
/// included (all of them where `count` is `n` or more).
pub fn spread(n: usize, count: usize) -> Vec<usize> {
    match (count.min(n), n) {
        (0, _) => Vec::new(),
        (1, _) => vec![0],
        (k, n) => (0..k).map(|i| i * (n - 1) / (k - 1)).collect(),
    }
}

/// Angle of the rotation between two orientations (rad).
pub fn angle_between(a: DQuat, b: DQuat) -> f64 {
    let d = (a.inverse() * b).normalize();
    2.0 * d.w.abs().min(1.0).acos()
}

/// A rapier (f32) pose as f64.
pub fn to_f64(p: &rapier3d::math::Pose) -> Iso3 {
    let t = p.translation;
    let r = p.rotation;
    Iso3::from_parts(
        DVec3::new(t.x as f64, t.y as f64, t.z as f64),
        DQuat::from_xyzw(r.x as f64, r.y as f64, r.z as f64, r.w as f64).normalize(),
    )
}

/// An f64 pose as a rapier (f32) pose.
pub fn to_f32(p: &Iso3) -> rapier3d::math::Pose {
    let t = p.translation;
    let r = p.rotation;
    rapier3d::math::Pose::from_parts(
        rapier3d::math::Vector::new(t.x as f32, t.y as f32, t.z as f32),
        rapier3d::math::Rotation::from_xyzw(r.x as f32, r.y as f32, r.z as f32, r.w as f32)
            .normalize(),
    )
}

/// The upper median of some numbers (for an even count, the greater of the middle two: one of
/// the values, never between them); NaN for none.
pub fn upper_median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The running upper median of values at sorted `times` (ns) over `half_ns` on either side.
pub fn running_median(times: &[i64], v: &[f64], half_ns: i64) -> Vec<f64> {
    (0..v.len())
        .map(|i| {
            let lo = times.partition_point(|t| *t < times[i] - half_ns);
            let hi = times.partition_point(|t| *t <= times[i] + half_ns);
            upper_median(v[lo..hi.max(lo + 1)].to_vec())
        })
        .collect()
}

/// Orientation changes below this are within an object tracker's noise (rad): a few degrees
/// per pose.
pub const TURN_NOISE_RAD: f64 = 0.17;

/// Position changes below this are within an object tracker's noise and bias (m): a few
/// millimetres per pose, a centimetre or two between two tracked bodies.
pub const SLIDE_NOISE_M: f64 = 0.03;

/// How many leading poses a track's starting pose is first estimated from.
const START_LEAD: usize = 30;

/// The pose a track starts in (a part closed, an object at rest): the mean of all its poses
/// turned less than `tolerance` (rad) from a first estimate, the mean of the leading poses
/// (at most [`START_LEAD`]) within it of the first pose. One noisy pose is no reference:
/// against it, half of a tracker's still poses look turned.
pub fn start_pose(poses: &[Iso3], tolerance: f64) -> Option<Iso3> {
    let first = *poses.first()?;
    let coarse = mean_pose_near(&poses[..poses.len().min(START_LEAD)], &first, tolerance)?;
    mean_pose_near(poses, &coarse, tolerance)
}

/// The mean (mean position, normalised quaternion sum) of the poses turned less than
/// `tolerance` (rad) from `near`; none where no pose is.
pub fn mean_pose_near(poses: &[Iso3], near: &Iso3, tolerance: f64) -> Option<Iso3> {
    let close: Vec<&Iso3> = poses
        .iter()
        .filter(|p| angle_between(near.rotation, p.rotation) < tolerance)
        .collect();
    if close.is_empty() {
        return None;
    }
    let t = close.iter().map(|p| p.translation).sum::<DVec3>() / close.len() as f64;
    let q = close
        .iter()
        .fold(DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0), |acc, p| {
            if near.rotation.dot(p.rotation) < 0.0 {
                acc - p.rotation
            } else {
                acc + p.rotation
            }
        });
    Some(Iso3::from_parts(t, q.normalize()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_takes_the_ends_and_even_steps_between() {
        assert_eq!(spread(10, 3), vec![0, 4, 9]);
        assert_eq!(spread(13, 4), vec![0, 4, 8, 12]);
        assert_eq!(spread(5, 12), vec![0, 1, 2, 3, 4]);
        assert_eq!(spread(7, 1), vec![0]);
        assert!(spread(0, 3).is_empty() && spread(4, 0).is_empty());
    }
}
