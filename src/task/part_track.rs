//! A hinge from the tracked poses of the part that turns on it (a door's track), where the
//! recording has one: the relative rotations of the part give the axis, and the point on the
//! axis is the one every relative motion leaves in place (least squares). An object tracker
//! sees a door's whole panel, which says more about its hinge than the hand on its handle.
//! Likewise a slide from the track of a part that moves without turning (a drawer's): the
//! principal direction of its displacements.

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
const MIN_TURN: f64 = crate::geom::TURN_NOISE_RAD;

/// The fewest poses turned [`MIN_TURN`] or more that make a hinge: fewer are a tracker's
/// glitches (a sixth of a second at 30 Hz).
const MIN_TURNED_POSES: usize = 5;

/// The hinge of a part from its world poses in time order, the first taken as the reference
/// (the part closed); none where the part never turned [`MIN_TURN`] from it.
pub fn hinge_from_poses(poses: &[Iso3]) -> Option<TrackedHinge> {
    let first = &crate::geom::start_pose(poses, MIN_TURN)?;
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
    // A pose or two turned by a tracker's glitch are no hinge.
    if turned.len() < MIN_TURNED_POSES {
        return None;
    }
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

/// A slide estimated from a part's track.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackedSlide {
    /// Unit direction of the motion (the way the part moved from its first pose).
    pub direction: [f64; 3],
    /// The farthest the part moved along it from its first pose (m).
    pub max_travel: f64,
    /// How many poses moved [`MIN_SLIDE`] or more from the start (the direction is fitted to
    /// all of them).
    pub poses: usize,
}

/// What the tracks of a recording's articulated parts show of their joints, by articulation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TrackedParts {
    /// Parts that turned.
    pub hinges: std::collections::BTreeMap<String, TrackedHinge>,
    /// Parts that moved without turning.
    pub slides: std::collections::BTreeMap<String, TrackedSlide>,
    /// When the recording shows a hand on each object it touched (by the object's contact
    /// name): the intervals from a contact's begin to its end.
    pub held: std::collections::BTreeMap<String, Vec<(crate::demo::TimeNs, crate::demo::TimeNs)>>,
}

impl TrackedParts {
    /// Whether the recording shows a hand on `entity` throughout `from` to `to`.
    pub fn held_throughout(
        &self,
        entity: &str,
        from: crate::demo::TimeNs,
        to: crate::demo::TimeNs,
    ) -> bool {
        self.held
            .get(entity)
            .is_some_and(|spans| spans.iter().any(|&(a, b)| a <= from && b >= to))
    }
}

/// Poses that moved less than this from the first one say nothing of a slide (m).
const MIN_SLIDE: f64 = crate::geom::SLIDE_NOISE_M;

/// Half the window (poses) of the running median a slide's motion is read through: 4 either
/// way, about a quarter of a second at 30 Hz.
const SMOOTH_POSES: usize = 4;

/// The running median of each coordinate of the poses' positions, `half` poses either way.
fn running_median_positions(poses: &[Iso3], half: usize) -> Vec<DVec3> {
    (0..poses.len())
        .map(|i| {
            let w = &poses[i.saturating_sub(half)..(i + half + 1).min(poses.len())];
            let med = |k: usize| {
                crate::geom::upper_median(w.iter().map(|p| p.translation[k]).collect::<Vec<_>>())
            };
            DVec3::new(med(0), med(1), med(2))
        })
        .collect()
}

/// The slide of a part from its world poses in time order: the principal line of its
/// positions, the first poses (their median) taken as where it starts; none where more than a
/// tenth of the poses turned [`MIN_TURN`] from the start or none moved [`MIN_SLIDE`] from it.
pub fn slide_from_poses(poses: &[Iso3]) -> Option<TrackedSlide> {
    let head = &poses[..poses.len().min(15)];
    if head.is_empty() {
        return None;
    }
    let med = |k: usize| {
        crate::geom::upper_median(head.iter().map(|p| p.translation[k]).collect::<Vec<_>>())
    };
    let start = DVec3::new(med(0), med(1), med(2));
    // The reference orientation: the mean of the first poses near the first one.
    let first = crate::geom::start_pose(head, MIN_TURN).map_or(head[0].rotation, |p| p.rotation);
    // A part that turned is no slide (a few poses off by a tracker's glitch aside).
    let turned = poses
        .iter()
        .filter(|p| crate::geom::angle_between(first, p.rotation) >= MIN_TURN)
        .count();
    if turned * 10 > poses.len() {
        return None;
    }
    // Moved, by the running median of the positions: a tracker's jitter (a centimetre per
    // axis and pose, twice a Kinect-class one's) does not reach that far, a part that slides
    // does.
    let smoothed = running_median_positions(poses, SMOOTH_POSES);
    let moved: Vec<DVec3> = smoothed
        .iter()
        .map(|p| *p - start)
        .filter(|d| d.length() >= MIN_SLIDE)
        .collect();
    if moved.is_empty() {
        return None;
    }
    // The principal direction of all positions about their centroid (power iteration on
    // their scatter): the line through every pose, still ones included.
    let centroid = poses.iter().map(|p| p.translation).sum::<DVec3>() / poses.len() as f64;
    let scatter = poses.iter().fold(DMat3::ZERO, |m, p| {
        let d = p.translation - centroid;
        m + DMat3::from_cols(d * d.x, d * d.y, d * d.z)
    });
    let farthest = moved
        .iter()
        .copied()
        .max_by(|a, b| a.length().total_cmp(&b.length()))?;
    let mut dir = farthest.normalize_or_zero();
    for _ in 0..50 {
        dir = (scatter * dir).normalize_or_zero();
    }
    if dir == DVec3::ZERO {
        return None;
    }
    if dir.dot(farthest) < 0.0 {
        dir = -dir;
    }
    // How far along it the part went, by the poses themselves (a running median clips a
    // quick turn-round).
    let max_travel = poses
        .iter()
        .map(|p| (p.translation - start).dot(dir))
        .fold(0.0, f64::max);
    Some(TrackedSlide {
        direction: dir.to_array(),
        max_travel,
        poses: moved.len(),
    })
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
        // The reference averages the poses within 10 degrees of the start, the start of the
        // opening among them (3, 6 and 9 degrees): a pose a little inside the hinge's circle,
        // which moves the point a few tenths of a millimetre.
        let p = DVec3::from_array(h.point);
        assert!((p.truncate() - c.truncate()).length() < 1e-3, "{h:?}");
        assert!(
            (p.z - 0.2).abs() < 1e-9,
            "level with the first position: {h:?}"
        );
        // The reference is turned a degree or so by the opening's first poses.
        assert!((h.max_angle - std::f64::consts::FRAC_PI_2).abs() < 2f64.to_radians());
    }

    #[test]
    fn a_noisy_door_track_gives_its_hinge_within_a_degree_and_a_half() {
        use rand::{Rng, SeedableRng};
        use rand_distr::{Distribution, Normal};
        // A door frame on a vertical hinge through (0.6, -0.15), still for 40 poses, turned
        // to 90 degrees over 60 and left open for 40, each pose off by a random rotation of
        // 4 degrees (standard deviation of the angle) and 1 cm per axis: twice a Kinect-class
        // object tracker. The worst of 20 tracks stays within 1.5 degrees and 1 cm.
        let c = DVec3::new(0.6, -0.15, 0.0);
        let closed = Iso3::from_parts(DVec3::new(0.6, -0.13, 0.0), DQuat::IDENTITY);
        let mut worst = (0.0f64, 0.0f64);
        for seed in 0..20 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let unit = Normal::new(0.0, 1.0).unwrap();
            let poses: Vec<Iso3> = (0..140)
                .map(|i| {
                    let ang =
                        std::f64::consts::FRAC_PI_2 * ((i as f64 - 40.0) / 60.0).clamp(0.0, 1.0);
                    let r = DQuat::from_axis_angle(DVec3::Z, ang);
                    let mut n3 = || {
                        DVec3::new(
                            unit.sample(&mut rng),
                            unit.sample(&mut rng),
                            unit.sample(&mut rng),
                        )
                    };
                    let noise_axis = n3().normalize();
                    let jitter = n3() * 0.01;
                    let noise = DQuat::from_axis_angle(
                        noise_axis,
                        4f64.to_radians() * unit.sample(&mut rng),
                    );
                    let _ = rng.random::<f64>();
                    Iso3::from_parts(c + r * (closed.translation - c) + jitter, noise * r)
                })
                .collect();
            let h = hinge_from_poses(&poses).unwrap();
            let axis_deg = DVec3::from_array(h.axis)
                .angle_between(DVec3::Z)
                .to_degrees();
            let point_m = (DVec3::from_array(h.point).truncate() - c.truncate()).length();
            worst = (worst.0.max(axis_deg), worst.1.max(point_m));
        }
        assert!(
            worst.0 < 1.5 && worst.1 < 0.01,
            "worst axis {:.2} deg, point {:.1} mm",
            worst.0,
            worst.1 * 1e3
        );
    }

    #[test]
    fn a_drawer_pulled_out_and_back_gives_its_slide_and_no_hinge() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        // A drawer still for 20 poses, pulled 0.2 m along -x (turned 20 degrees about z in
        // the world) over 30 and pushed back over 30, each pose off by 5 mm per axis and 2
        // degrees: a Kinect-class object tracker.
        let dir = DQuat::from_rotation_z(20f64.to_radians()) * -DVec3::X;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let unit = Normal::new(0.0, 1.0).unwrap();
        let poses: Vec<Iso3> = (0..80)
            .map(|i| {
                let k = ((i as f64 - 20.0) / 30.0).clamp(0.0, 1.0)
                    - ((i as f64 - 50.0) / 30.0).clamp(0.0, 1.0);
                let mut n = || unit.sample(&mut rng);
                let jitter = DVec3::new(n(), n(), n()) * 0.005;
                let axis = DVec3::new(n(), n(), n()).normalize();
                let turn = DQuat::from_axis_angle(axis, 2f64.to_radians() * n());
                Iso3::from_parts(DVec3::new(0.6, 0.0, 0.06) + dir * 0.2 * k + jitter, turn)
            })
            .collect();
        let s = slide_from_poses(&poses).unwrap();
        let angle = DVec3::from_array(s.direction)
            .angle_between(dir)
            .to_degrees();
        assert!(angle < 2.0, "{s:?} is {angle:.2} degrees off");
        assert!((s.max_travel - 0.2).abs() < 0.015, "{s:?}");
        assert_eq!(hinge_from_poses(&poses), None);
    }

    #[test]
    fn a_still_part_tracked_with_a_centimetre_of_jitter_gives_no_slide() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        // 1 cm per axis and pose (twice a Kinect-class tracker), 20 tracks of 60 s at 30 Hz:
        // single poses land 3 cm and more from the start, and none of it is a slide.
        let unit = Normal::new(0.0, 1.0).unwrap();
        for seed in 0..20 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let poses: Vec<Iso3> = (0..1800)
                .map(|_| {
                    let mut n = || unit.sample(&mut rng);
                    let jitter = DVec3::new(n(), n(), n()) * 0.01;
                    Iso3::from_parts(DVec3::new(0.6, -0.15, 0.0) + jitter, DQuat::IDENTITY)
                })
                .collect();
            assert_eq!(slide_from_poses(&poses), None, "seed {seed}");
        }
    }

    #[test]
    fn a_door_or_a_still_part_gives_no_slide() {
        let still = vec![Iso3::IDENTITY; 20];
        assert_eq!(slide_from_poses(&still), None);
        // A door's frame on its hinge turns in place.
        let door: Vec<Iso3> = (0..40)
            .map(|i| Iso3::from_parts(DVec3::X, DQuat::from_rotation_z(0.04 * i as f64)))
            .collect();
        assert_eq!(slide_from_poses(&door), None);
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
