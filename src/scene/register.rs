//! Scene registration: the scene file's objects placed where the recording observed them.
//!
//! An object tracker reports each object's 6-D pose over time, with noise, dropouts and the
//! object lost while a hand covers it. The scene is built from the scene file's object models
//! and these tracks: an object's placement is a robust estimate (the median position and the
//! circular mean of the heading) over the still period it starts in, snapped onto the
//! surface it stands on (upright, its bottom on the surface's top). Nothing is read from the
//! recording's truth.

use super::{footprint_radius, half_height, surface_top, surface_under, surfaces_over, Scene};
use crate::demo::{ObjectTrack, Observation, TimeNs};
use crate::geom::{mean_pose_near, start_pose, Iso3, Pose, SLIDE_NOISE_M, TURN_NOISE_RAD};
use rapier3d::glamx::{DQuat, DVec3, EulerRot};
use serde::{Deserialize, Serialize};

/// How one object was placed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Registered {
    /// The object's name.
    pub object: String,
    /// Its placement in the world.
    pub pose: Pose,
    /// How many tracked poses the estimate rests on.
    pub samples: usize,
    /// The end of the still period the estimate was taken over.
    pub still_until_ns: TimeNs,
    /// The median distance of those poses from the estimate (m): the tracker's spread.
    pub spread_m: f64,
    /// The surface it was snapped onto, if any.
    pub support: Option<String>,
}

/// The outcome of registering a scene to a recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct Registration {
    /// The objects placed from their tracks, in placement order.
    pub objects: Vec<Registered>,
    /// Objects of the scene the recording does not track (they keep the scene file's pose).
    pub unobserved: Vec<String>,
    /// Tracks that name no object of the scene (articulated parts are used elsewhere).
    pub unmatched: Vec<String>,
    /// Which camera pose mapped the tracks into the world: "world frame" (none needed), "the
    /// recording's calibration" or "the scene's camera (the recording has no calibration)".
    #[serde(default)]
    pub camera: String,
    /// How far the tracked objects' up directions, averaged, leaned from the world's up
    /// (degrees): the tilt of the recording's calibration, which registration takes out.
    pub tilt_deg: f64,
    /// How far the tracked objects stood above their supports on median after that (m): the
    /// height error of the calibration, also taken out.
    pub height_shift_m: f64,
    /// The horizontal shift (m, world) that brought every tracked object standing on an
    /// untracked surface (the table) over it: the part of the calibration's error across
    /// that the objects reveal, taken out (zero where they all stood over it).
    #[serde(default)]
    pub across_shift_m: [f64; 3],
}

/// Why a scene could not be registered.
#[derive(Debug, thiserror::Error)]
pub enum RegisterError {
    /// A track has a pose that is not finite or a zero quaternion.
    #[error("object track '{object}' has a bad pose at t = {t_ns} ns")]
    BadPose {
        /// The track.
        object: String,
        /// When.
        t_ns: TimeNs,
    },
}

/// Tracking tolerance of the still test: a pose counts as still while it stays within this
/// many robust standard deviations of the tracker's frame-to-frame jitter of the start.
const STILL_SIGMAS: f64 = 6.0;
/// The smallest still tolerance (m): below it, a tracker's quantisation passes for motion.
const STILL_FLOOR_M: f64 = 0.01;
/// How far above a surface an object's bottom may be and still stand on it (m).
const SUPPORT_GAP_M: f64 = 0.05;
/// How far below a surface's top a tracker may put an object's bottom (m), the object then
/// standing on that surface: nothing stands inside a table.
const SINK_M: f64 = 0.15;

/// Places the scene's objects where the recording's object tracks show them at the start,
/// and reports how. `to_world` maps the tracks' frame into the world (none: already world).
pub fn register(
    scene: &mut Scene,
    obs: &Observation,
    to_world: Option<Iso3>,
) -> Result<Registration, RegisterError> {
    let mut reg = Registration::default();
    let mut tracks: Vec<(String, Vec<(TimeNs, Iso3)>)> = obs
        .objects
        .iter()
        .map(|t| Ok((t.name.clone(), world_poses(t, to_world)?)))
        .collect::<Result<_, RegisterError>>()?;
    let level = levelling(scene, &tracks);
    reg.tilt_deg = level.rotation.to_axis_angle().1.to_degrees();
    for (_, poses) in &mut tracks {
        for (_, p) in poses.iter_mut() {
            *p = level * *p;
        }
    }
    // The calibration's height error, taken out before anything is snapped: an error beyond
    // the snapping gap would leave every object floating.
    let pre_shift = height_error(scene, &tracks);
    for (_, poses) in &mut tracks {
        for (_, p) in poses.iter_mut() {
            p.translation.z -= pre_shift;
        }
    }
    // The calibration's error across: every object standing on the table stands over it.
    let across = support_shift(scene, &tracks);
    reg.across_shift_m = across.to_array();
    for (_, poses) in &mut tracks {
        for (_, p) in poses.iter_mut() {
            p.translation += across;
        }
    }
    for t in &tracks {
        if scene.object(&t.0).is_none() {
            reg.unmatched.push(t.0.clone());
        }
    }
    // Objects with a model (furniture with surfaces of its own) first, then free objects,
    // which may stand on them.
    let mut heights = Vec::new();
    let mut order: Vec<usize> = (0..scene.objects.len()).collect();
    order.sort_by_key(|&i| scene.objects[i].model.is_none());
    for i in order {
        let name = scene.objects[i].config.name.clone();
        let Some((_, poses)) = tracks.iter().find(|t| t.0 == name) else {
            if !(scene.objects[i].config.fixed && scene.objects[i].model.is_none()) {
                reg.unobserved.push(name);
            }
            continue;
        };
        if poses.is_empty() {
            reg.unobserved.push(name);
            continue;
        }
        let parts = implied_by_parts(scene, &name, &tracks);
        let (r, above) = place(scene, &name, poses, &parts);
        set_pose(scene, &name, r.pose);
        reg.objects.push(r);
        if let Some(a) = above {
            heights.push(a);
        }
    }
    // The calibration's height error: how far the objects stood above their supports.
    reg.height_shift_m = pre_shift;
    if !heights.is_empty() {
        reg.height_shift_m += median(heights);
    }
    let correction =
        Iso3::from_parts(across - DVec3::Z * reg.height_shift_m, DQuat::IDENTITY) * level;
    scene.recording_camera = to_world.map(|w| correction * w);
    Ok(reg)
}

/// The rotation (about the tracked objects' centre) that turns the mean of their observed up
/// directions, over the still periods they start in, to the world's up: it takes out the
/// tilt of a recording's camera calibration.
fn levelling(scene: &Scene, tracks: &[(String, Vec<(TimeNs, Iso3)>)]) -> Iso3 {
    let mut up = DVec3::ZERO;
    let mut centre = DVec3::ZERO;
    let mut n = 0usize;
    for (name, poses) in tracks {
        let Some(o) = scene.object(name) else {
            continue;
        };
        if poses.len() < 5 {
            continue;
        }
        // The object's up in its own frame: where the scene file's upright placement puts
        // the world's up.
        let local_up = o.config.pose.to_dpose().rotation.inverse() * DVec3::Z;
        let still = &poses[..still_prefix(poses)];
        for (_, p) in still {
            up += p.rotation * local_up;
            centre += p.translation;
            n += 1;
        }
    }
    if n == 0 || up.length() < 1e-9 {
        return Iso3::IDENTITY;
    }
    let centre = centre / n as f64;
    let r = DQuat::from_rotation_arc(up.normalize(), DVec3::Z);
    // About the centre: centre stays where it is.
    Iso3::from_parts(centre - r * centre, r)
}

/// Each tracked object of the scene where it stands at the start: its name, the median of
/// its positions over the still period it starts in, and the height of its bottom there.
fn starts<'a>(
    scene: &'a Scene,
    tracks: &'a [(String, Vec<(TimeNs, Iso3)>)],
) -> impl Iterator<Item = (&'a str, DVec3, f64)> + 'a {
    tracks
        .iter()
        .filter(|(name, poses)| scene.object(name).is_some() && !poses.is_empty())
        .map(|(name, poses)| {
            let position = median_position(&poses[..still_prefix(poses)]);
            (
                name.as_str(),
                position,
                position.z - bottom_below_origin(scene, name),
            )
        })
}

/// The calibration's height error: the median height of the tracked objects' bottoms, over
/// the still periods they start in, above the tops of the surfaces of untracked objects under
/// them (the table the scene file places), where one lies within [`SINK_M`] either way; 0
/// where none does. The tracked objects stand on something at the start; a camera tilted by a
/// degree or two puts a table 1.5 m away several centimetres high or low.
fn height_error(scene: &Scene, tracks: &[(String, Vec<(TimeNs, Iso3)>)]) -> f64 {
    let tracked = |object: &str| tracks.iter().any(|t| t.0 == object);
    let mut above = Vec::new();
    for (name, position, bottom) in starts(scene, tracks) {
        let under: Vec<(bool, f64)> = surfaces_over(scene, name, position, 0.0)
            .map(|(s, top)| (tracked(&s.object), bottom - top))
            .collect();
        // Over a tracked object's surface (a cup in the microwave), it may stand on that.
        if under.iter().any(|(t, _)| *t) {
            continue;
        }
        let nearest = under
            .into_iter()
            .map(|(_, d)| d)
            .filter(|d| d.abs() <= SINK_M)
            .min_by(|a, b| a.abs().total_cmp(&b.abs()));
        above.extend(nearest);
    }
    if above.is_empty() {
        0.0
    } else {
        median(above)
    }
}

/// The smallest horizontal shift that puts every tracked object whose bottom stands at the
/// height of an untracked surface (the table the scene file places) with its footprint
/// over that surface, each at the median of the still period it starts in. Where no shift
/// satisfies them all, the middle of what they ask. A calibration turned by a degree or two
/// about the vertical moves objects 1.5 m away by centimetres, past a table's edge.
fn support_shift(scene: &Scene, tracks: &[(String, Vec<(TimeNs, Iso3)>)]) -> DVec3 {
    let tracked = |object: &str| tracks.iter().any(|t| t.0 == object);
    let (mut lo, mut hi) = ([f64::NEG_INFINITY; 2], [f64::INFINITY; 2]);
    for (name, position, bottom) in starts(scene, tracks) {
        let radius = footprint_radius(scene, name).unwrap_or(0.0);
        let under: Vec<_> = surfaces_over(scene, name, position, SINK_M)
            .filter(|(_, top)| (bottom - top).abs() <= SUPPORT_GAP_M)
            .collect();
        // Over a tracked object's surface (a cup in the microwave), it may stand on that.
        if under.iter().any(|(s, _)| tracked(&s.object)) {
            continue;
        }
        let Some((top, half)) = under
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .and_then(|(s, _)| surface_top(scene, &s.name))
        else {
            continue;
        };
        for k in 0..2 {
            let room = half[k] - radius;
            if room < 0.0 {
                continue;
            }
            lo[k] = lo[k].max(top[k] - room - position[k]);
            hi[k] = hi[k].min(top[k] + room - position[k]);
        }
    }
    let pick = |k: usize| {
        if !lo[k].is_finite() && !hi[k].is_finite() {
            0.0
        } else if lo[k] <= hi[k] {
            0.0_f64.clamp(lo[k], hi[k])
        } else {
            0.5 * (lo[k] + hi[k])
        }
    };
    DVec3::new(pick(0), pick(1), 0.0)
}

fn world_poses(
    t: &ObjectTrack,
    to_world: Option<Iso3>,
) -> Result<Vec<(TimeNs, Iso3)>, RegisterError> {
    t.poses
        .iter()
        .map(|p| {
            let q = p.to_iso().ok_or(RegisterError::BadPose {
                object: t.name.clone(),
                t_ns: p.t_ns,
            })?;
            Ok((p.t_ns, to_world.map(|w| w * q).unwrap_or(q)))
        })
        .collect()
}

fn set_pose(scene: &mut Scene, name: &str, pose: Pose) {
    if let Some(o) = scene.objects.iter_mut().find(|o| o.config.name == name) {
        o.config.pose = pose;
    }
    if let Some(c) = scene.config.objects.iter_mut().find(|o| o.name == name) {
        c.pose = pose;
    }
}

/// The median of a list of numbers (the mean of the middle two for an even count; 0 for
/// none).
fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The number of leading poses that stay still: within the still tolerance of the median of
/// the first poses.
fn still_prefix(poses: &[(TimeNs, Iso3)]) -> usize {
    let head = &poses[..poses.len().min(15)];
    let centre = median_position(head);
    // The tracker's jitter, robustly, from frame-to-frame steps at the start (1.4826 MAD).
    let steps: Vec<f64> = head
        .windows(2)
        .map(|w| (w[1].1.translation - w[0].1.translation).length())
        .collect();
    let sigma = 1.4826 * median(steps) / std::f64::consts::SQRT_2;
    let tol = (STILL_SIGMAS * sigma).max(STILL_FLOOR_M);
    poses
        .iter()
        .position(|(_, p)| (p.translation - centre).length() > tol)
        .unwrap_or(poses.len())
        .max(1)
}

fn median_position(poses: &[(TimeNs, Iso3)]) -> DVec3 {
    let axis = |k: usize| median(poses.iter().map(|(_, p)| p.translation[k]).collect());
    DVec3::new(axis(0), axis(1), axis(2))
}

/// The heading (yaw) of the poses, as the direction of the mean of their unit headings.
fn mean_yaw(poses: &[(TimeNs, Iso3)]) -> f64 {
    let (s, c) = poses.iter().fold((0.0, 0.0), |(s, c), (_, p)| {
        let (yaw, _, _) = p.rotation.to_euler(EulerRot::ZYX);
        (s + yaw.sin(), c + yaw.cos())
    });
    s.atan2(c)
}

/// The poses of the articulated object `name` that its tracked parts imply: the mean of each
/// part's closed poses (within a tracker's turn noise of where the object's own track puts
/// the closed part, whenever they were seen) composed with the inverse of its link's pose in
/// the object's model at zero. A part never seen closed says nothing of the object's pose.
fn implied_by_parts(
    scene: &Scene,
    name: &str,
    tracks: &[(String, Vec<(TimeNs, Iso3)>)],
) -> Vec<Iso3> {
    let Some(model) = scene.object(name).and_then(|o| o.model.as_ref()) else {
        return Vec::new();
    };
    let own = tracks
        .iter()
        .find(|t| t.0 == name)
        .and_then(|t| start_pose(&still_poses(&t.1), TURN_NOISE_RAD));
    scene
        .config
        .articulations
        .iter()
        .filter(|a| a.object == name)
        .filter_map(|a| {
            let link = model.link_pose_at_zero(&scene.articulation_link(&a.name)?)?;
            let (_, track) = tracks.iter().find(|t| t.0 == a.name)?;
            let mut poses: Vec<Iso3> = track.iter().map(|p| p.1).collect();
            // A sliding part keeps its orientation as it opens: its closed poses are also
            // near the closed place.
            let slides = scene
                .articulation_axis(&a.name)
                .is_some_and(|j| j.prismatic);
            if slides {
                let near = own.map_or(poses.first().copied(), |o| Some(o * link))?;
                poses.retain(|p| (p.translation - near.translation).length() < SLIDE_NOISE_M);
            }
            // Its closed poses: near where the object's own track puts the closed part, at
            // any time (a door opened at the start is closed later); without an own track,
            // those it starts in.
            let closed = match own {
                Some(o) => mean_pose_near(&poses, &(o * link), TURN_NOISE_RAD)?,
                None => start_pose(&poses, TURN_NOISE_RAD)?,
            };
            Some(closed * link.inverse())
        })
        .collect()
}

fn still_poses(poses: &[(TimeNs, Iso3)]) -> Vec<Iso3> {
    poses[..still_prefix(poses)].iter().map(|p| p.1).collect()
}

fn yaw_of(p: &Iso3) -> f64 {
    p.rotation.to_euler(EulerRot::ZYX).0
}

/// Estimates one object's placement from its track and the poses its tracked parts imply
/// ([`implied_by_parts`]), and how far above its support it was observed (none: it stands on
/// no known surface). Each part counts as much as the object's own track: each is one
/// tracked body, with its own bias.
fn place(
    scene: &Scene,
    name: &str,
    poses: &[(TimeNs, Iso3)],
    parts: &[Iso3],
) -> (Registered, Option<f64>) {
    let n = still_prefix(poses);
    let still = &poses[..n];
    let own = median_position(still);
    let spread = median(
        still
            .iter()
            .map(|(_, p)| (p.translation - own).length())
            .collect(),
    );
    let k = (parts.len() + 1) as f64;
    let mut position = (own + parts.iter().map(|p| p.translation).sum::<DVec3>()) / k;
    let (s, c) = parts
        .iter()
        .map(yaw_of)
        .chain(std::iter::once(mean_yaw(still)))
        .fold((0.0, 0.0), |(s, c), y| (s + y.sin(), c + y.cos()));
    let yaw = s.atan2(c);
    let bottom_offset = bottom_below_origin(scene, name);
    let bottom = position.z - bottom_offset;
    // An object cannot stand inside a surface: where the tracker puts its bottom below a
    // surface's top by more than the gap (a calibration's height error), it stands on it.
    let support = surface_under(scene, name, position, bottom, SUPPORT_GAP_M, 0.0).or_else(|| {
        surface_under(scene, name, position, bottom, SINK_M, 0.0).filter(|(_, top)| *top > bottom)
    });
    let above = support.as_ref().map(|(_, top)| bottom - top);
    if let Some((_, top)) = &support {
        position.z = top + bottom_offset;
    }
    let file = scene
        .object(name)
        .map(|o| o.config.pose.rpy)
        .unwrap_or_default();
    let r = Registered {
        object: name.to_owned(),
        // Upright as the scene file has it, turned to the observed heading.
        pose: Pose::new(position.to_array(), [file[0], file[1], yaw]),
        samples: n,
        still_until_ns: still.last().map(|p| p.0).unwrap_or(0),
        spread_m: spread,
        support: support.map(|s| s.0),
    };
    (r, above)
}

/// How far an object's lowest point lies below its origin, upright: half the height of a
/// primitive, the lowest collision shape of a model.
fn bottom_below_origin(scene: &Scene, name: &str) -> f64 {
    if let Some(h) = half_height(scene, name) {
        return h;
    }
    let Some(m) = scene.object(name).and_then(|o| o.model.as_ref()) else {
        return 0.0;
    };
    let mut lowest = f64::INFINITY;
    for (li, shapes) in m.shapes.iter().enumerate() {
        let Some(link) = m.link_pose_at_zero(&m.robot.links[li].name) else {
            continue;
        };
        for sh in shapes {
            let aabb = sh
                .shape
                .compute_aabb(&crate::geom::to_f32(&(link * sh.local)));
            lowest = lowest.min(aabb.mins.z as f64);
        }
    }
    if lowest.is_finite() {
        -lowest
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::{Metadata, PoseSample, Reference};
    use crate::scene::surface_top;

    fn scene() -> Scene {
        Scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave"))
            .unwrap()
    }

    /// A still track of `n` poses at 30 Hz.
    fn still(name: &str, p: DVec3, q: DQuat, n: usize) -> ObjectTrack {
        ObjectTrack {
            name: name.into(),
            poses: (0..n)
                .map(|i| PoseSample {
                    t_ns: i as i64 * 33_333_333,
                    position: p.to_array(),
                    orientation: q.to_array(),
                })
                .collect(),
        }
    }

    #[test]
    fn a_tilted_calibration_is_levelled_and_objects_stand_on_their_surfaces() {
        let mut scene = scene();
        // Everything seen through a camera tilted 2 degrees about x, the cup 1 cm high.
        let tilt = DQuat::from_rotation_x(2f64.to_radians());
        let seen = |p: DVec3, yaw: f64| (tilt * p, tilt * DQuat::from_rotation_z(yaw));
        let (cp, cq) = seen(DVec3::new(0.40, 0.30, 0.055), 0.5);
        let (mp, mq) = seen(DVec3::new(0.62, 0.05, 0.0), 0.1);
        let obs = Observation {
            metadata: Metadata {
                reference: Reference::World,
                ..Default::default()
            },
            objects: vec![still("cup", cp, cq, 60), still("microwave", mp, mq, 60)],
            ..Default::default()
        };
        let reg = register(&mut scene, &obs, None).unwrap();
        assert!((reg.tilt_deg - 2.0).abs() < 1e-6, "{}", reg.tilt_deg);
        let cup = reg.objects.iter().find(|r| r.object == "cup").unwrap();
        let mw = reg
            .objects
            .iter()
            .find(|r| r.object == "microwave")
            .unwrap();
        assert_eq!(cup.support.as_deref(), Some("table_top"));
        assert_eq!(mw.support.as_deref(), Some("table_top"));
        // Upright on the table top (z = 0): the cup's centre half its 9 cm up.
        assert!((cup.pose.position[2] - 0.045).abs() < 1e-9);
        assert!(mw.pose.position[2].abs() < 1e-9);
        assert_eq!(cup.pose.rpy[..2], [0.0, 0.0]);
        assert!((cup.pose.rpy[2] - 0.5).abs() < 1e-9);
        // Levelled about the objects' centre (where the camera turned about is not seen), the
        // positions come back within 2 mm: 2 degrees over the centre's 3 cm height.
        assert!((cup.pose.position[0] - 0.40).abs() < 2e-3);
        assert!((cup.pose.position[1] - 0.30).abs() < 2e-3);
        // The scene follows the registration.
        assert_eq!(scene.object("cup").unwrap().config.pose, cup.pose);
        assert!(reg.unobserved.is_empty(), "{:?}", reg.unobserved);
    }

    #[test]
    fn a_cup_registered_past_the_tables_edge_brings_everything_back_over_it() {
        // The table's near edge is at x = 0.28 and the cup's footprint 3.3 cm across: a cup
        // seen at x = 0.26 (a calibration turned about the vertical) and the microwave seen
        // with it are shifted together by what brings the cup's footprint onto the table.
        let mut scene = scene();
        let obs = Observation {
            metadata: Metadata {
                reference: Reference::World,
                ..Default::default()
            },
            objects: vec![
                still("cup", DVec3::new(0.26, 0.30, 0.045), DQuat::IDENTITY, 60),
                still(
                    "microwave",
                    DVec3::new(0.62, 0.05, 0.0),
                    DQuat::IDENTITY,
                    60,
                ),
            ],
            ..Default::default()
        };
        let reg = register(&mut scene, &obs, None).unwrap();
        let want = 0.28 + 0.033 - 0.26;
        assert!(
            (reg.across_shift_m[0] - want).abs() < 1e-9,
            "{:?}",
            reg.across_shift_m
        );
        assert_eq!(reg.across_shift_m[1], 0.0);
        let at = |name: &str| reg.objects.iter().find(|r| r.object == name).unwrap();
        assert_eq!(at("cup").support.as_deref(), Some("table_top"));
        assert!((at("cup").pose.position[0] - 0.313).abs() < 1e-9);
        assert!((at("microwave").pose.position[0] - (0.62 + want)).abs() < 1e-9);
        // Objects already over the table are left where they are seen.
        let mut scene2 = self::scene();
        let obs2 = Observation {
            objects: vec![still(
                "cup",
                DVec3::new(0.40, 0.30, 0.045),
                DQuat::IDENTITY,
                60,
            )],
            ..obs
        };
        let reg2 = register(&mut scene2, &obs2, None).unwrap();
        assert_eq!(reg2.across_shift_m, [0.0; 3]);
    }

    #[test]
    fn a_cup_inside_the_microwave_stands_on_its_floor_and_untracked_objects_are_listed() {
        let mut scene = scene();
        let floor = surface_top(&scene, "microwave_floor").unwrap().0;
        let at = floor + DVec3::new(0.0, 0.0, 0.045);
        let obs = Observation {
            metadata: Metadata {
                reference: Reference::World,
                ..Default::default()
            },
            objects: vec![still("cup", at, DQuat::IDENTITY, 30)],
            ..Default::default()
        };
        let reg = register(&mut scene, &obs, None).unwrap();
        assert_eq!(reg.objects[0].support.as_deref(), Some("microwave_floor"));
        assert_eq!(reg.unobserved, vec!["microwave".to_string()]);
    }

    #[test]
    fn the_still_period_ends_where_the_object_is_moved() {
        let mut track = still("cup", DVec3::new(0.4, 0.3, 0.045), DQuat::IDENTITY, 40);
        for (i, p) in track.poses.iter_mut().enumerate().skip(25) {
            p.position[0] += 0.01 * (i - 24) as f64;
        }
        let poses = world_poses(&track, None).unwrap();
        // Within 1 cm (the floor of the tolerance) up to sample 25.
        assert_eq!(still_prefix(&poses), 25);
    }

    #[test]
    fn a_tracked_door_weighs_in_the_microwave_placement_as_much_as_its_body() {
        // The body tracked 1 cm off in x and 4 degrees of heading one way, the closed door
        // 1 cm and 4 degrees the other: the placement is the true one, halfway. A door seen
        // open at the start (40 degrees) says nothing of the body, which is then placed from
        // its own track.
        let truth = (DVec3::new(0.62, 0.05, 0.0), 0.1);
        let placed = |door_turn: f64| {
            let mut scene = scene();
            let link = scene.link_pose("microwave", Some("door")).unwrap();
            let body = |dx: f64, dyaw: f64| {
                Iso3::from_parts(
                    truth.0 + DVec3::X * dx,
                    DQuat::from_rotation_z(truth.1 + dyaw),
                )
            };
            let off = 4f64.to_radians();
            let b = body(0.01, off);
            // The door's link at zero in the microwave's frame, the microwave off the other way.
            let local = scene.link_pose("microwave", None).unwrap().inverse() * link;
            let mut d = body(-0.01, -off) * local;
            d.rotation = DQuat::from_rotation_z(door_turn) * d.rotation;
            let obs = Observation {
                metadata: Metadata {
                    reference: Reference::World,
                    ..Default::default()
                },
                objects: vec![
                    still("microwave", b.translation, b.rotation, 60),
                    still("door", d.translation, d.rotation, 60),
                ],
                ..Default::default()
            };
            register(&mut scene, &obs, None).unwrap();
            scene.object("microwave").unwrap().config.pose
        };
        let fused = placed(0.0);
        assert!((fused.position[0] - truth.0.x).abs() < 1e-9, "{fused:?}");
        assert!((fused.position[1] - truth.0.y).abs() < 1e-9, "{fused:?}");
        assert!((fused.rpy[2] - truth.1).abs() < 1e-9, "{fused:?}");
        let own = placed(40f64.to_radians());
        assert!(
            (own.position[0] - (truth.0.x + 0.01)).abs() < 1e-9,
            "{own:?}"
        );
        assert!(
            (own.rpy[2] - (truth.1 + 4f64.to_radians())).abs() < 1e-9,
            "{own:?}"
        );
    }

    #[test]
    fn a_calibration_8_cm_high_is_taken_out_before_snapping() {
        // Everything seen 8 cm above where it stands: beyond the 5 cm snapping gap, yet the
        // microwave and the cup stand on the table, and the camera is lowered by 8 cm.
        let mut scene = scene();
        let up = DVec3::Z * 0.08;
        let obs = Observation {
            metadata: Metadata {
                reference: Reference::World,
                ..Default::default()
            },
            objects: vec![
                still(
                    "cup",
                    DVec3::new(0.40, 0.30, 0.045) + up,
                    DQuat::IDENTITY,
                    60,
                ),
                still(
                    "microwave",
                    DVec3::new(0.62, 0.05, 0.0) + up,
                    DQuat::IDENTITY,
                    60,
                ),
            ],
            ..Default::default()
        };
        let reg = register(&mut scene, &obs, None).unwrap();
        for r in &reg.objects {
            assert_eq!(r.support.as_deref(), Some("table_top"), "{r:?}");
        }
        assert!(
            (reg.height_shift_m - 0.08).abs() < 1e-9,
            "{}",
            reg.height_shift_m
        );
        let cup = scene.object("cup").unwrap().config.pose;
        assert!((cup.position[2] - 0.045).abs() < 1e-9);
    }
}
