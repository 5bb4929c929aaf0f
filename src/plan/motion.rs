//! Motions of the arm: tool paths (straight lines with orientation interpolation, arcs about an
//! axis), minimum-jerk timing, joint-space distances, and a small deterministic random source.

use crate::geom::angle_between;
use crate::geom::Iso3;
use rapier3d::glamx::{DQuat, DVec3};

/// The largest difference between two sets of joint positions (rad or m).
pub fn max_joint_delta(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A small deterministic random number generator (SplitMix64), for IK restarts and tests.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// A uniform number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Smooth 0..1 time scaling with zero velocity and acceleration at both ends (minimum jerk).
pub fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// A tool path: the pose at path parameter `s` in 0..1.
#[derive(Clone, Debug)]
pub enum ToolPath {
    /// A straight line with the orientation interpolated (slerp).
    Line {
        /// Start pose.
        from: Iso3,
        /// End pose.
        to: Iso3,
    },
    /// The start pose turned about an axis by `angle` (rad) times `s`.
    Arc {
        /// Start pose.
        from: Iso3,
        /// A point on the axis.
        point: DVec3,
        /// Unit axis.
        axis: DVec3,
        /// Total angle (rad), right-handed about `axis`.
        angle: f64,
    },
}

impl ToolPath {
    /// The pose at `s` in 0..1.
    pub fn at(&self, s: f64) -> Iso3 {
        match self {
            ToolPath::Line { from, to } => Iso3::from_parts(
                from.translation.lerp(to.translation, s),
                from.rotation.slerp(to.rotation, s),
            ),
            ToolPath::Arc {
                from,
                point,
                axis,
                angle,
            } => {
                let r = DQuat::from_axis_angle(*axis, angle * s);
                Iso3::from_parts(
                    *point + r * (from.translation - *point),
                    (r * from.rotation).normalize(),
                )
            }
        }
    }

    /// The duration for moving along the path at `speed` (m/s) and `turn_rate` (rad/s), at
    /// least `min` seconds.
    pub fn duration(&self, speed: f64, turn_rate: f64, min: f64) -> f64 {
        let (dist, turn) = match self {
            ToolPath::Line { from, to } => (
                (to.translation - from.translation).length(),
                angle_between(from.rotation, to.rotation),
            ),
            ToolPath::Arc {
                from,
                point,
                axis,
                angle,
            } => {
                let rel = from.translation - *point;
                let radius = (rel - *axis * rel.dot(*axis)).length();
                (radius * angle.abs(), angle.abs())
            }
        };
        // Minimum-jerk timing peaks at 1.875 times the mean speed.
        (1.875 * dist / speed)
            .max(1.875 * turn / turn_rate)
            .max(min)
    }
}
