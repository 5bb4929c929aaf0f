//! A hinge from the tracked poses of the part that turns on it (a door's track), where the
//! recording has one: the relative rotations of the part give the axis, and the point on the
//! axis is the one every relative motion leaves in place (least squares). An object tracker
//! sees a door's whole panel, which says more about its hinge than the hand on its handle.

use crate::geom::Iso3;
use rapier3d::glamx::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// A hinge estimated from a part's track.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackedHinge {
    /// Unit axis direction (the way the part turned from its first pose, right-hand rule).
    pub axis: [f64; 3],
    /// The point of the axis nearest to the part's first position.
    pub point: [f64; 3],
    /// The largest angle the part turned from its first pose (rad).
    pub max_angle: f64,
    /// How many poses the estimate rests on.
    pub poses: usize,
}

/// Poses turned less than this from the first one say nothing of the axis (rad): a tracker's
/// orientation noise is a few degrees.
const MIN_TURN: f64 = 0.17;

/// The hinge of a part from its world poses in time order, the first taken as the reference
/// (the part closed); none where the part never turned [`MIN_TURN`] from it.
pub fn hinge_from_poses(poses: &[Iso3]) -> Option<TrackedHinge> {
    let first = &reference(poses)?;
    let turned: Vec<(&Iso3, DVec3, f64)> = poses
        .iter()
        .filter_map(|p| {
            let (axis, angle) = (p.rotation * first.rotation.inverse()).to_axis_angle();
            let (axis, angle) = if angle > std::f64::consts::PI {
                (-axis, std::f64::consts::TAU - angle)
            } else {
                (axis, angle)
            };
            (angle >= MIN_TURN && axis.is_finite()).then_some((p, axis, angle))
        })
        .collect();
    let widest = turned.iter().max_by(|a, b| a.2.total_cmp(&b.2))?;
    // The axes of the relative rotations, weighted by the angle (a larger turn fixes the axis
    // better), all oriented as the widest turn's.
    let axis = turned
        .iter()
        .map(|(_, a, w)| {
            if a.dot(widest.1) < 0.0 {
                -*a * *w
            } else {
                *a * *w
            }
        })
        .sum::<DVec3>()
        .normalize_or_zero();
    if axis == DVec3::ZERO {
        return None;
    }
    // Each relative motion p -> R (p - c) + c leaves c in place: (I - R) c = o_i - R o_0.
    let mut a = DMat3::ZERO;
    let mut b = DVec3::ZERO;
    for (p, _, _) in &turned {
        let r = DMat3::from_quat(p.rotation * first.rotation.inverse());
        let m = DMat3::IDENTITY - r;
        let rhs = p.translation - r * first.translation;
        a += m.transpose() * m;
        b += m.transpose() * rhs;
    }
    // Along the axis the point is free: take the one level with the first position.
    let along = DMat3::from_cols(axis * axis.x, axis * axis.y, axis * axis.z);
    a += along;
    b += axis * axis.dot(first.translation);
    if a.determinant().abs() < 1e-12 {
        return None;
    }
    let point = a.inverse() * b;
    Some(TrackedHinge {
        axis: axis.to_array(),
        point: point.to_array(),
        max_angle: widest.2,
        poses: turned.len(),
    })
}

/// The part's pose at the start: the mean of the leading poses within half of [`MIN_TURN`] of
/// the first (at most 30), which averages out a tracker's noise.
fn reference(poses: &[Iso3]) -> Option<Iso3> {
    let first = poses.first()?;
    let lead: Vec<&Iso3> = poses
        .iter()
        .take(30)
        .take_while(|p| crate::geom::angle_between(first.rotation, p.rotation) < MIN_TURN / 2.0)
        .collect();
    let n = lead.len() as f64;
    let t = lead.iter().map(|p| p.translation).sum::<DVec3>() / n;
    let q = lead.iter().fold(
        rapier3d::glamx::DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0),
        |acc, p| {
            let q = if acc.dot(p.rotation) < 0.0 {
                -p.rotation
            } else {
                p.rotation
            };
            acc + q
        },
    );
    Some(Iso3::from_parts(t, q.normalize()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::glamx::DQuat;

    #[test]
    fn a_door_turning_about_a_known_hinge_gives_that_hinge() {
        // A door frame 30 cm from a vertical hinge through (0.6, -0.15, z), turning to 90
        // degrees and back, its frame tilted a little on its own.
        let c = DVec3::new(0.6, -0.15, 0.0);
        let axis = DVec3::Z;
        let closed = Iso3::from_parts(DVec3::new(0.6, 0.15, 0.2), DQuat::from_rotation_x(0.1));
        // Closed and still for ten poses, then open and back.
        let poses: Vec<Iso3> = (-10..=60)
            .map(|i: i32| {
                let i = i.max(0);
                let ang = std::f64::consts::FRAC_PI_2 * (1.0 - ((i as f64 / 30.0) - 1.0).abs());
                let r = DQuat::from_axis_angle(axis, ang);
                Iso3::from_parts(c + r * (closed.translation - c), r * closed.rotation)
            })
            .collect();
        let h = hinge_from_poses(&poses).unwrap();
        assert!((DVec3::from_array(h.axis) - axis).length() < 1e-9, "{h:?}");
        // The reference averages the poses within 5 degrees of the first, the start of the
        // opening among them (3 degrees): a quarter of a degree off, a tenth of a mm.
        let p = DVec3::from_array(h.point);
        assert!((p.truncate() - c.truncate()).length() < 1e-4, "{h:?}");
        assert!(
            (p.z - 0.2).abs() < 1e-9,
            "level with the first position: {h:?}"
        );
        assert!((h.max_angle - std::f64::consts::FRAC_PI_2).abs() < 0.5f64.to_radians());
    }

    #[test]
    fn a_part_that_never_turns_gives_no_hinge() {
        let still = vec![Iso3::IDENTITY; 20];
        assert_eq!(hinge_from_poses(&still), None);
        let slid: Vec<Iso3> = (0..20)
            .map(|i| Iso3::from_parts(DVec3::X * 0.01 * i as f64, DQuat::IDENTITY))
            .collect();
        assert_eq!(hinge_from_poses(&slid), None);
    }
}
