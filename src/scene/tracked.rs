//! How far each articulated part stood open over a recording, read from the part's own track
//! (a door's panel, a drawer's front) against its closed pose in the registered scene.

use super::Scene;
use super::{half_height, surface_under};
use crate::demo::{Observation, TimeNs};
use crate::geom::{running_median, twist_about, upper_median, Iso3};
use rapier3d::glamx::DVec3;

/// Half the window of the running median that smooths a part's track (ns): it takes out a
/// tracker's jitter and single outliers, and keeps motions longer than a few tenths of a
/// second.
pub const SMOOTH_HALF_NS: TimeNs = 150_000_000;

/// The farthest (ns) a sample may lie from a time and still say the part's opening then.
const NEAREST_NS: TimeNs = 500_000_000;

/// An articulated part's opening over time.
#[derive(Clone, Debug, PartialEq)]
pub struct PartOpening {
    /// The articulation.
    pub articulation: String,
    /// Whether it slides (openings in metres) rather than turns (radians).
    pub prismatic: bool,
    /// Times (ns, ascending) and openings from the closed pose, smoothed: signed, positive
    /// the way the joint opens, about (or along) its axis.
    pub samples: Vec<(TimeNs, f64)>,
    /// At or below this opening the scene calls the part closed (rad or m).
    pub closed_max: f64,
    /// At or above this opening the scene calls it open (rad or m).
    pub open_min: f64,
}

impl PartOpening {
    /// The opening at time `t`: the nearest sample's, where one lies within half a second.
    pub fn at(&self, t: TimeNs) -> Option<f64> {
        let i = self.samples.partition_point(|s| s.0 < t);
        [i.checked_sub(1), Some(i)]
            .into_iter()
            .flatten()
            .filter_map(|k| self.samples.get(k))
            .min_by_key(|s| (s.0 - t).abs())
            .filter(|s| (s.0 - t).abs() <= NEAREST_NS)
            .map(|s| s.1)
    }

    /// The samples within `[t0, t1]`.
    pub fn during(&self, t0: TimeNs, t1: TimeNs) -> &[(TimeNs, f64)] {
        let lo = self.samples.partition_point(|s| s.0 < t0);
        let hi = self.samples.partition_point(|s| s.0 <= t1);
        &self.samples[lo..hi.max(lo)]
    }

    /// The opening's change from `t0` to `t1` (positive: it opened), where both are seen.
    pub fn change(&self, t0: TimeNs, t1: TimeNs) -> Option<f64> {
        Some(self.at(t1)? - self.at(t0)?)
    }
}

/// The opening of the scene's articulation `name` along a track of its part's world poses
/// (time order); none where the scene has no such articulation or too few poses.
pub fn part_opening(scene: &Scene, name: &str, poses: &[(TimeNs, Iso3)]) -> Option<PartOpening> {
    let cfg = scene.articulation(name)?;
    let joint = scene.articulation_axis(name)?;
    if poses.len() < 2 {
        return None;
    }
    let closed = scene
        .articulation_link(name)
        .and_then(|l| scene.link_pose(&cfg.object, Some(&l)))
        .unwrap_or(poses[0].1);
    let axis = DVec3::from_array(joint.axis).normalize_or_zero();
    let times: Vec<TimeNs> = poses.iter().map(|p| p.0).collect();
    let raw: Vec<f64> = poses
        .iter()
        .map(|(_, p)| {
            // Signed, the way the joint opens, about (or along) its axis only: a tracker's
            // noise about other axes averages out instead of reading as an opening.
            joint.opening_sign()
                * if joint.prismatic {
                    (p.translation - closed.translation).dot(axis)
                } else {
                    twist_about(p.rotation * closed.rotation.inverse(), axis)
                }
        })
        .collect();
    let smooth = running_median(&times, &raw, SMOOTH_HALF_NS);
    let unit = |v: f64| if joint.prismatic { v } else { v.to_radians() };
    Some(PartOpening {
        articulation: name.to_owned(),
        prismatic: joint.prismatic,
        samples: times.into_iter().zip(smooth).collect(),
        closed_max: unit(cfg.closed_max_deg),
        open_min: unit(cfg.open_min_deg),
    })
}

/// The openings of every articulation of the scene whose part the recording tracks (on the
/// object channel named as the articulation). `to_world` maps the recording's frame into the
/// world (none: already world).
pub fn part_openings(obs: &Observation, scene: &Scene, to_world: Option<Iso3>) -> Vec<PartOpening> {
    scene
        .config
        .articulations
        .iter()
        .filter_map(|a| part_opening(scene, &a.name, &world_poses(obs, &a.name, to_world)?))
        .collect()
}
/// The running median of each coordinate over the samples within [`SMOOTH_HALF_NS`].
pub fn smooth(points: &[(TimeNs, DVec3)]) -> Vec<(TimeNs, DVec3)> {
    let times: Vec<TimeNs> = points.iter().map(|p| p.0).collect();
    let axis = |k: usize| -> Vec<f64> {
        let v: Vec<f64> = points.iter().map(|p| p.1[k]).collect();
        running_median(&times, &v, SMOOTH_HALF_NS)
    };
    let (x, y, z) = (axis(0), axis(1), axis(2));
    (0..points.len())
        .map(|i| (times[i], DVec3::new(x[i], y[i], z[i])))
        .collect()
}

/// A robust standard deviation of what smoothing took out of a track (1.4826 times the
/// median absolute residual, over all three axes).
pub fn residual_sigma(raw: &[(TimeNs, DVec3)], smoothed: &[(TimeNs, DVec3)]) -> f64 {
    let r: Vec<f64> = raw
        .iter()
        .zip(smoothed)
        .flat_map(|(a, b)| {
            let d = a.1 - b.1;
            [d.x.abs(), d.y.abs(), d.z.abs()]
        })
        .collect();
    if r.is_empty() {
        0.0
    } else {
        1.4826 * upper_median(r)
    }
}

/// Labels that hold for less than `min_ns` take the label before them (a tracker's flicker
/// is not a contact change).
pub fn steady<T: Clone + PartialEq>(times: &[TimeNs], labels: &[T], min_ns: TimeNs) -> Vec<T> {
    let mut out = labels.to_vec();
    let mut i = 0;
    while i < out.len() {
        let mut j = i;
        while j + 1 < out.len() && out[j + 1] == out[i] {
            j += 1;
        }
        let lasts = times[j] - times[i];
        if i > 0 && j + 1 < out.len() && lasts < min_ns {
            let prev = out[i - 1].clone();
            for l in &mut out[i..=j] {
                *l = prev.clone();
            }
        }
        i = j + 1;
    }
    out
}

/// The shortest time a contact or articulation state must hold to count (ns).
pub const STEADY_NS: TimeNs = 200_000_000;

/// How far a lifted object's bottom may be from a surface's top and still stand on it (m):
/// a tracker's noise and a grasp that lifts it a few millimetres.
pub const STAND_TOLERANCE_M: f64 = 0.015;

/// What a free object's track says of where it stood: its smoothed centres and, at each
/// sample, the surface it stood on.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectSupport {
    /// The object.
    pub object: String,
    /// Sample times (ns, ascending).
    pub times: Vec<TimeNs>,
    /// The tracked centres, smoothed (world, m).
    pub centres: Vec<DVec3>,
    /// The tracker's jitter about the smoothed centres (a robust standard deviation, m).
    pub sigma: f64,
    /// The tracker's height offset where the object stood at the start (m): the registered
    /// scene has it on its surface there. Heights are read with it taken out.
    pub offset: f64,
    /// The surface (by name) it stood on at each sample, flicker shorter than
    /// [`STEADY_NS`] taken out.
    pub on: Vec<Option<String>>,
    /// At each sample, whether the tracker lost the object for more than [`LOST_NS`] before
    /// it and found it again farther than [`ObjectSupport::moved`] away (a hand carried it).
    pub found_moved: Vec<bool>,
}

/// Where a free object stood over a track of its world poses (time order): on a surface while
/// its bottom is within a tolerance of the surface's top and its centre over the surface's
/// extent grown by the same tolerance ([`STAND_TOLERANCE_M`], or three times the tracker's
/// jitter if that is more); none for too few poses.
pub fn object_support(
    scene: &Scene,
    name: &str,
    poses: &[(TimeNs, Iso3)],
) -> Option<ObjectSupport> {
    if poses.len() < 2 {
        return None;
    }
    let times: Vec<TimeNs> = poses.iter().map(|p| p.0).collect();
    let raw: Vec<(TimeNs, DVec3)> = poses.iter().map(|p| (p.0, p.1.translation)).collect();
    let centres = smooth(&raw);
    let sigma = residual_sigma(&raw, &centres);
    let hh = half_height(scene, name).unwrap_or(0.0);
    let rest_z = scene
        .object_pose(name)
        .map(|p| p.translation.z)
        .unwrap_or(centres[0].1.z);
    let start = centres
        .iter()
        .take_while(|(t, c)| {
            *t - times[0] < 1_000_000_000
                && (c.truncate() - centres[0].1.truncate()).length() < 0.02
        })
        .count()
        .max(1);
    let offset = upper_median(centres[..start].iter().map(|(_, c)| c.z).collect()) - rest_z;
    let tolerance = STAND_TOLERANCE_M.max(3.0 * sigma);
    let on: Vec<Option<String>> = centres
        .iter()
        .map(|(_, c)| {
            let c = *c - DVec3::Z * offset;
            surface_under(scene, name, c, c.z - hh, tolerance, tolerance).map(|(s, _)| s)
        })
        .collect();
    let found_moved = (0..times.len())
        .map(|i| {
            if i == 0 || times[i] - times[i - 1] <= LOST_NS {
                return false;
            }
            let (before, m) = side_median(&raw, &on, i - 1, false);
            let (after, n) = side_median(&raw, &on, i, true);
            (before - after).length() > moved_beyond(sigma * sides_spread(m, n))
        })
        .collect();
    Some(ObjectSupport {
        object: name.to_owned(),
        on: steady(&times, &on, STEADY_NS),
        found_moved,
        times,
        centres: centres.into_iter().map(|c| c.1).collect(),
        sigma,
        offset,
    })
}

/// How many samples on one side of a tracking loss say where the object stood there.
const SIDE_SAMPLES: usize = 5;

/// Where a track stood on one side of sample `i`: the median of each coordinate over up to
/// [`SIDE_SAMPLES`] raw samples from `i` on (`forward`) or up to `i` (backward), within
/// [`SMOOTH_HALF_NS`] twice over, on the surface sample `i` is on (`on`, or on none), and not
/// across another loss. A single glimpse between two losses says little; the smoothed centre
/// there is that glimpse alone.
fn side_median(
    raw: &[(TimeNs, DVec3)],
    on: &[Option<String>],
    i: usize,
    forward: bool,
) -> (DVec3, usize) {
    let mut picked = vec![raw[i].1];
    let mut k = i;
    while picked.len() < SIDE_SAMPLES {
        let next = if forward { k + 1 } else { k.wrapping_sub(1) };
        let Some(s) = raw.get(next) else {
            break;
        };
        let step = (s.0 - raw[k].0).abs();
        if step > LOST_NS || (s.0 - raw[i].0).abs() > 2 * SMOOTH_HALF_NS || on[next] != on[i] {
            break;
        }
        picked.push(s.1);
        k = next;
    }
    let at = |c: usize| upper_median(picked.iter().map(|p| p[c]).collect());
    (DVec3::new(at(0), at(1), at(2)), picked.len())
}

/// How many times the jitter of the difference between two side medians of `m` and `n`
/// samples is that of two full sides ([`SIDE_SAMPLES`] each): a glimpse jitters more than a
/// median of five, so it must lie farther off to show a move.
fn sides_spread(m: usize, n: usize) -> f64 {
    let full = 2.0 / SIDE_SAMPLES as f64;
    ((1.0 / m.max(1) as f64 + 1.0 / n.max(1) as f64) / full).sqrt()
}

/// A track that misses this long (ns) lost its object for a while.
pub const LOST_NS: TimeNs = 250_000_000;
/// An object found this far (m) from where it was lost was moved meanwhile.
pub const MOVED_M: f64 = 0.03;

/// What a recording's object tracks say of its scene over time: how far each tracked part
/// stood open, and where each tracked free object stood.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tracked {
    /// The tracked articulated parts.
    pub parts: Vec<PartOpening>,
    /// The tracked free objects.
    pub objects: Vec<ObjectSupport>,
    /// Where the hand path comes from one camera's image (its depth from the hand's size),
    /// the camera's place (world): along the ray from it, a hand's place is least sure.
    pub one_view: Option<DVec3>,
}

impl Tracked {
    /// How far the hand at `hand` is from `point` (world, m): the distance between them, or,
    /// where the hand path comes from one camera, the distance of `point` from the camera's
    /// ray through the hand, its depth along the ray being the least sure of its coordinates.
    pub fn hand_distance(&self, hand: DVec3, point: DVec3) -> f64 {
        hand_distance(self.one_view, hand, point)
    }

    /// The opening of the articulation `name`, where its part is tracked.
    pub fn part(&self, name: &str) -> Option<&PartOpening> {
        self.parts.iter().find(|p| p.articulation == name)
    }

    /// Where the free object `name` stood, where it is tracked.
    pub fn object(&self, name: &str) -> Option<&ObjectSupport> {
        self.objects.iter().find(|o| o.object == name)
    }
}

/// The world poses of the recording's track of `name`, bad samples dropped.
pub fn world_poses(
    obs: &Observation,
    name: &str,
    to_world: Option<Iso3>,
) -> Option<Vec<(TimeNs, Iso3)>> {
    let track = obs.objects.iter().find(|t| t.name == name)?;
    Some(
        track
            .poses
            .iter()
            .filter_map(|p| {
                let iso = p.to_iso()?;
                Some((p.t_ns, to_world.map(|w| w * iso).unwrap_or(iso)))
            })
            .collect(),
    )
}

/// What the recording's object tracks say of the scene ([`Tracked`]). `to_world` maps the
/// recording's frame into the world (none: already world).
pub fn tracked(obs: &Observation, scene: &Scene, to_world: Option<Iso3>) -> Tracked {
    let objects = scene
        .objects
        .iter()
        .filter(|o| !o.config.fixed && o.model.is_none())
        .filter_map(|o| {
            object_support(
                scene,
                &o.config.name,
                &world_poses(obs, &o.config.name, to_world)?,
            )
        })
        .collect();
    Tracked {
        parts: part_openings(obs, scene, to_world),
        objects,
        one_view: one_view(obs, to_world),
    }
}

/// Where a recording's hand paths come from one camera's image (its hand landmarks, their
/// depth from the hand's size), the camera's place in the world; `to_world` maps the
/// recording's frame (the camera's) into the world.
pub fn one_view(obs: &Observation, to_world: Option<Iso3>) -> Option<DVec3> {
    (!obs.landmarks.is_empty() && obs.intrinsics.is_some())
        .then(|| to_world.unwrap_or(Iso3::IDENTITY).translation)
}

/// How far a hand at `hand` is from `point` (m): the distance between them, or where the
/// hand's path comes from one camera at `eye`, the distance of `point` from the camera's ray
/// through the hand (its depth along the ray being the least sure of its coordinates).
pub fn hand_distance(eye: Option<DVec3>, hand: DVec3, point: DVec3) -> f64 {
    match eye {
        Some(eye) if (hand - eye).length() > 1e-9 => {
            let ray = (hand - eye).normalize();
            (point - eye).reject_from_normalized(ray).length()
        }
        _ => (hand - point).length(),
    }
}

/// A time an object stood still on one surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Rest {
    /// From (ns).
    pub start_ns: TimeNs,
    /// Until (ns): its last sample on the surface.
    pub end_ns: TimeNs,
    /// When it left the surface: the first sample off it, or just after the last one on it
    /// where the tracker lost it and found it moved; none where it stood there at the end.
    pub left_ns: Option<TimeNs>,
    /// The surface.
    pub surface: String,
    /// Where its centre stood (the median, height offset taken out; world, m).
    pub centre: DVec3,
}

/// How far (m) a tracked object must move to have moved: [`MOVED_M`], or four times the
/// tracker's jitter if that is more.
fn moved_beyond(sigma: f64) -> f64 {
    MOVED_M.max(4.0 * sigma)
}

impl ObjectSupport {
    /// How far (m) this object must move to have moved, above its tracker's jitter.
    pub fn moved(&self) -> f64 {
        moved_beyond(self.sigma)
    }

    /// Whether the track shows the object off every surface at some sample after `t0` and
    /// before `t1` (it was lifted then).
    pub fn lifted_between(&self, t0: TimeNs, t1: TimeNs) -> bool {
        self.times
            .iter()
            .zip(&self.on)
            .any(|(t, on)| *t > t0 && *t < t1 && on.is_none())
    }

    /// The runs of samples on one surface, a run broken where the tracker found the object
    /// moved ([`ObjectSupport::found_moved`]); a run shorter than [`STEADY_NS`] that such a
    /// break ends is left out (as the contact-state estimator leaves it out).
    pub fn rests(&self) -> Vec<Rest> {
        let mut out: Vec<Rest> = Vec::new();
        let mut run: Option<(usize, String)> = None;
        for i in 0..=self.times.len() {
            let gap = i < self.times.len() && self.found_moved[i];
            let same = i < self.times.len() && run.as_ref().map(|r| &r.1) == self.on[i].as_ref();
            if !gap && same {
                continue;
            }
            if let Some((a, surface)) = run.take() {
                let end = i.saturating_sub(1);
                // A stand glimpsed for less than a steady state between two losses in the
                // hand that carries the object is no rest: it was still coming down.
                let glimpse = gap && a > 0 && self.times[end] - self.times[a] < STEADY_NS;
                if !glimpse {
                    let left_ns = match (i < self.times.len(), gap) {
                        (false, _) => None,
                        (true, true) => Some(self.times[end] + 1),
                        (true, false) => Some(self.times[i]),
                    };
                    out.push(self.rest(a, end, left_ns, surface));
                }
            }
            if i < self.times.len() {
                run = self.on[i].clone().map(|s| (i, s));
            }
        }
        out
    }

    /// The rest on `surface` over samples `a..=end`: its centre the median of theirs while it
    /// stood where it came to rest (an object on a drawer's floor rides on with the drawer).
    fn rest(&self, a: usize, end: usize, left_ns: Option<TimeNs>, surface: String) -> Rest {
        let first = (a + 9).min(end);
        let at = |k: usize| upper_median(self.centres[a..=first].iter().map(|c| c[k]).collect());
        let start = DVec3::new(at(0), at(1), at(2));
        // Until it leaves that place for good: three samples in a row beyond the tracker's
        // reach of it (a single outlier does not end the rest).
        let moved = self.moved();
        let away: Vec<bool> = self.centres[a..=end]
            .iter()
            .map(|c| (*c - start).length() > moved)
            .collect();
        let still = away
            .windows(3)
            .position(|w| w.iter().all(|x| *x))
            .unwrap_or(away.len())
            .max(1);
        let last = a + still - 1;
        let mid = |k: usize| upper_median(self.centres[a..=last].iter().map(|c| c[k]).collect());
        Rest {
            start_ns: self.times[a],
            end_ns: self.times[end],
            left_ns,
            surface,
            centre: DVec3::new(mid(0), mid(1), mid(2) - self.offset),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::glamx::DQuat;

    fn scene() -> Scene {
        Scene::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/microwave"
        )))
        .unwrap()
    }

    #[test]
    fn a_closed_door_tracked_with_tilt_noise_reads_closed() {
        // A closed door whose tracked orientation wobbles 4 degrees about the horizontal
        // axes, and 1 degree about the hinge's: the opening reads only the hinge's degree,
        // signed, and its running median is 0 (the total angle would read 4 degrees).
        let s = scene();
        let cfg = s.articulation("door").unwrap();
        let closed = s
            .link_pose(&cfg.object, s.articulation_link("door").as_deref())
            .unwrap();
        let poses: Vec<(TimeNs, Iso3)> = (0..60)
            .map(|i| {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                let wobble = DQuat::from_rotation_x(sign * 4f64.to_radians())
                    * DQuat::from_rotation_z(sign * 1f64.to_radians());
                let pose = Iso3::from_parts(closed.translation, wobble * closed.rotation);
                (i * 33_333_333, pose)
            })
            .collect();
        let o = part_opening(&s, "door", &poses).unwrap();
        assert!(o
            .samples
            .iter()
            .all(|(_, a)| a.to_degrees().abs() <= 1.0 + 1e-6));
        assert!(o.at(1_000_000_000).unwrap().to_degrees().abs() <= 1.0 + 1e-6);
        let raw = twist_about(poses[0].1.rotation * closed.rotation.inverse(), DVec3::Z);
        assert!((raw.to_degrees() - 1.0).abs() < 0.1, "{}", raw.to_degrees());
    }

    #[test]
    fn a_door_turned_about_its_hinge_reads_the_angle_turned() {
        let s = scene();
        let joint = s.articulation_axis("door").unwrap();
        let cfg = s.articulation("door").unwrap();
        let closed = s
            .link_pose(&cfg.object, s.articulation_link("door").as_deref())
            .unwrap();
        let (axis, c) = (
            DVec3::from_array(joint.axis).normalize(),
            DVec3::from_array(joint.point),
        );
        // Still for a second, then turned to 60 degrees at 60 degrees a second, 30 Hz.
        let poses: Vec<(TimeNs, Iso3)> = (0..90)
            .map(|i| {
                let t = i as f64 / 30.0;
                let ang = (t - 1.0).clamp(0.0, 1.0) * 60f64.to_radians();
                let r = DQuat::from_axis_angle(axis, ang);
                let pose = Iso3::from_parts(c + r * (closed.translation - c), r * closed.rotation);
                ((t * 1e9) as TimeNs, pose)
            })
            .collect();
        let o = part_opening(&s, "door", &poses).unwrap();
        assert!(!o.prismatic);
        assert!(o.at(500_000_000).unwrap().abs() < 1e-9);
        let end = o.at(2_900_000_000).unwrap().to_degrees();
        assert!((end - 60.0).abs() < 1e-6, "{end}");
        let turned = o.change(0, 2_900_000_000).unwrap().to_degrees();
        assert!((turned - 60.0).abs() < 1e-6);
        assert_eq!(o.closed_max, cfg.closed_max_deg.to_radians());
        // Nothing seen 10 s later.
        assert_eq!(o.at(12_000_000_000), None);
    }

    #[test]
    fn a_stand_glimpsed_between_two_losses_is_no_rest() {
        // On the table for 10 samples at A, lost and found 10 cm up and across (on the table
        // for that one sample, by the tolerance), lost and found at B, on the table from then
        // on: two rests, at A and at B.
        let ms = |m: i64| m * 1_000_000;
        let mut times: Vec<TimeNs> = (0..10).map(|i| ms(33 * i)).collect();
        times.push(ms(2000));
        times.extend((0..10).map(|i| ms(2500 + 33 * i)));
        let a = DVec3::new(0.4, 0.3, 0.045);
        let b = DVec3::new(0.4, 0.0, 0.045);
        let mut centres = vec![a; 10];
        centres.push(DVec3::new(0.4, 0.15, 0.12));
        centres.extend(vec![b; 10]);
        let mut found_moved = vec![false; times.len()];
        found_moved[10] = true;
        found_moved[11] = true;
        let support = ObjectSupport {
            object: "cup".into(),
            on: vec![Some("table_top".to_string()); times.len()],
            found_moved,
            times,
            centres,
            sigma: 0.005,
            offset: 0.0,
        };
        let rests = support.rests();
        assert_eq!(rests.len(), 2, "{rests:?}");
        assert!((rests[0].centre - a).length() < 1e-9);
        assert!((rests[1].centre - b).length() < 1e-9);
        assert_eq!(rests[1].start_ns, ms(2500));
    }

    /// The cup's track in the scene's world: poses at `times` and `centres`, upright.
    fn cup_track(times: &[TimeNs], centres: &[DVec3]) -> Vec<(TimeNs, Iso3)> {
        times
            .iter()
            .zip(centres)
            .map(|(t, c)| (*t, Iso3::from_translation(*c)))
            .collect()
    }

    #[test]
    fn one_stray_glimpse_after_a_loss_does_not_move_a_standing_object() {
        // The cup stands at A (its bottom on the table), seen with +-4 mm of jitter; the
        // tracker loses it for 0.4 s, glimpses it once 3.6 cm off, misses it for 0.2 s and
        // sees it at A from then on. Judged by its neighbours the glimpse is a stray: one
        // rest, not a take and a put.
        let ms = |m: i64| m * 1_000_000;
        let scene = scene();
        let a = scene.object_pose("cup").unwrap().translation;
        let jitter = |i: usize| DVec3::new(0.004 * ((i % 3) as f64 - 1.0), 0.0, 0.0);
        let mut times: Vec<TimeNs> = (0..20).map(|i| ms(33 * i)).collect();
        let mut centres: Vec<DVec3> = (0..20).map(|i| a + jitter(i)).collect();
        times.push(ms(660 + 400));
        centres.push(a + DVec3::new(0.025, 0.025, -0.008));
        for i in 0..20 {
            times.push(ms(1060 + 200 + 33 * i as i64));
            centres.push(a + jitter(i));
        }
        let support = object_support(&scene, "cup", &cup_track(&times, &centres)).unwrap();
        assert!(
            support.found_moved.iter().all(|f| !f),
            "{:?}",
            support.found_moved
        );
        assert_eq!(support.rests().len(), 1, "{:?}", support.rests());
    }

    #[test]
    fn a_glimpse_between_two_losses_must_lie_farther_off_to_show_a_move() {
        // A median of five on each side is the yardstick; a lone glimpse jitters as one
        // sample does, and the difference of two glimpses more still.
        assert!((sides_spread(SIDE_SAMPLES, SIDE_SAMPLES) - 1.0).abs() < 1e-12);
        assert!((sides_spread(1, 1) - 5f64.sqrt()).abs() < 1e-12);
        assert!((sides_spread(1, SIDE_SAMPLES) - 3f64.sqrt()).abs() < 1e-12);
        // The cup stands at A, tracked with about a centimetre of jitter across the table;
        // the tracker loses it for 0.4 s, glimpses it once farther off than a move between
        // full sides, loses it for 0.4 s again and sees it at A from then on: the glimpse is
        // that jitter, not a take and a put.
        let ms = |m: i64| m * 1_000_000;
        let scene = scene();
        let a = scene.object_pose("cup").unwrap().translation;
        // Spread evenly over +-2 cm (+-5 mm up), in an order no window repeats.
        let spread = |i: usize, step: f64| 2.0 * ((i as f64 * step).fract() - 0.5);
        let jitter = |i: usize| {
            DVec3::new(
                0.02 * spread(i, 0.618),
                0.02 * spread(i + 7, 0.414),
                0.005 * spread(i + 3, 0.732),
            )
        };
        let track = |glimpse: DVec3| {
            let mut times: Vec<TimeNs> = (0..20).map(|i| ms(33 * i)).collect();
            let mut centres: Vec<DVec3> = (0..20).map(|i| a + jitter(i)).collect();
            times.push(ms(660 + 400));
            centres.push(a + glimpse);
            for i in 0..20 {
                times.push(ms(1060 + 400 + 33 * i as i64));
                centres.push(a + jitter(i));
            }
            object_support(&scene, "cup", &cup_track(&times, &centres)).unwrap()
        };
        let moved = track(DVec3::ZERO).moved();
        assert!(moved > MOVED_M, "{moved}: jitter must set the yardstick");
        let support = track(DVec3::new(1.0, 0.5, 0.0).normalize() * 1.3 * moved);
        assert!(
            support.found_moved.iter().all(|f| !f),
            "{:?}",
            support.found_moved
        );
        assert_eq!(support.rests().len(), 1, "{:?}", support.rests());
    }

    #[test]
    fn an_object_found_elsewhere_after_a_loss_was_moved() {
        // The same, but found 10 cm across and seen there from then on: two rests.
        let ms = |m: i64| m * 1_000_000;
        let scene = scene();
        let a = scene.object_pose("cup").unwrap().translation;
        let b = a + DVec3::new(0.1, 0.0, 0.0);
        let mut times: Vec<TimeNs> = (0..20).map(|i| ms(33 * i)).collect();
        let mut centres = vec![a; 20];
        for i in 0..20 {
            times.push(ms(1500 + 33 * i));
            centres.push(b);
        }
        let support = object_support(&scene, "cup", &cup_track(&times, &centres)).unwrap();
        assert!(support.found_moved[20]);
        let rests = support.rests();
        assert_eq!(rests.len(), 2, "{rests:?}");
        assert!(!support.lifted_between(0, ms(1500)));
    }

    #[test]
    fn an_object_just_past_the_table_edge_within_the_tolerance_stands_on_it() {
        // The table's near edge is at x = 0.28; a cup tracked with its centre 1 cm short of
        // it, its bottom on the table's top, stands on the table (tolerance 1.5 cm).
        let scene = scene();
        let ms = |m: i64| m * 1_000_000;
        let at = DVec3::new(0.27, 0.3, 0.045);
        let times: Vec<TimeNs> = (0..20).map(|i| ms(33 * i)).collect();
        let support = object_support(&scene, "cup", &cup_track(&times, &vec![at; 20])).unwrap();
        assert!(support.on.iter().all(|s| s.as_deref() == Some("table_top")));
        let far = DVec3::new(0.24, 0.3, 0.045);
        let support = object_support(&scene, "cup", &cup_track(&times, &vec![far; 20])).unwrap();
        assert!(support.on.iter().all(Option::is_none));
    }

    #[test]
    fn from_one_camera_a_hand_is_as_far_from_a_point_as_the_point_is_from_its_ray() {
        // The camera at the origin, the hand seen 0.5 m along x; a handle 1 m along x and
        // 0.1 m aside lies 0.1 m from the ray, whatever the hand's depth.
        let (eye, hand, handle) = (
            DVec3::ZERO,
            DVec3::new(0.5, 0.0, 0.0),
            DVec3::new(1.0, 0.1, 0.0),
        );
        assert!((hand_distance(Some(eye), hand, handle) - 0.1).abs() < 1e-12);
        // Without one camera, the distance between them: (0.5^2 + 0.1^2)^0.5.
        assert!((hand_distance(None, hand, handle) - 0.26f64.sqrt()).abs() < 1e-12);
        // A hand at the camera itself has no ray: the distance between them.
        assert!((hand_distance(Some(eye), eye, handle) - 1.01f64.sqrt()).abs() < 1e-12);
    }
}
