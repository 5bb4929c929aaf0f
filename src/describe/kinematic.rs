//! A describer that needs no trained model: it follows the hand through the scene, keeps
//! track of what it holds and where the objects are, and words each segment from a small
//! grammar ("reach for the cup", "take the cup from the table", "put the cup in the
//! microwave", "open the microwave door", "nothing"). It reads the hand path and the scene
//! only, never ground truth.

use super::{segment_points, DescribeError, Describer, Description, Event};
use crate::demo::PathPoint;
use crate::geom::{radial, turn_about};
use crate::scene::tracked::{PartOpening, Tracked};
use crate::scene::{container_name, half_height, surface_top, Scene};
use crate::split::Segment;
use rapier3d::glamx::DVec3;

/// The describer's thresholds.
#[derive(Clone, Debug)]
pub struct KinematicDescriber {
    /// A hand this close to a grasp point (m) is at it.
    pub near: f64,
    /// A hand this close to a grasp point (m) at the end of a segment is reaching for it.
    pub approach: f64,
    /// A held handle or object that moves this far (m) in a segment was turned or carried.
    pub moved: f64,
    /// A rise of the hand of at least this much (m) lifts a held object.
    pub lift: f64,
    /// An object whose bottom is this close (m) above a surface's top rests on it.
    pub rest: f64,
    /// A held object lowered by at least this much (m) in a segment rests on a surface a
    /// little farther off (1.6 times `rest`).
    pub lowered: f64,
    /// A hand that turns a handle keeps this near (m) to the circle the handle turns on.
    pub grip: f64,
    /// A hand this near (m, on median) to a handle while its tracked part turns is the hand
    /// that turns it: a body tracker's hand point is at the palm or wrist, centimetres off.
    pub hold: f64,
}

impl Default for KinematicDescriber {
    fn default() -> Self {
        KinematicDescriber {
            near: 0.08,
            approach: 0.25,
            moved: 0.05,
            lift: 0.03,
            rest: 0.025,
            lowered: 0.06,
            grip: 0.03,
            hold: 0.15,
        }
    }
}

/// A grasp of the scene as the describer tracks it.
#[derive(Clone, Debug)]
struct Target {
    grasp: String,
    object: String,
    /// The articulation a handle turns, if it is a handle.
    articulation: Option<String>,
    point: DVec3,
    centre: DVec3,
    surface: Option<String>,
    open: bool,
    /// A handle's distance from its hinge axis (m).
    radius: Option<f64>,
}

enum Holding {
    Nothing,
    /// Nothing, the hand having stopped on its way to a target.
    Approaching {
        target: usize,
    },
    Handle {
        target: usize,
        turned: bool,
    },
    Object {
        target: usize,
        offset: DVec3,
        lifted: bool,
        /// Where the segment that took the object also set it down again (the surface and
        /// the object's centre): the next segment lets go of it there.
        set_down: Option<(String, DVec3)>,
    },
}

fn v(p: &PathPoint) -> DVec3 {
    DVec3::from_array(p.position)
}

/// The words for an object: "the cup", "the microwave door".
fn noun(t: &Target) -> String {
    match &t.articulation {
        Some(a) => format!("the {} {a}", t.object),
        None => format!("the {}", t.object),
    }
}

/// The surface on which a point (an object's centre, with the object's half height) rests:
/// of the surfaces under it, the highest not above its bottom (a surface covers the ones
/// below it, as a microwave's floor covers the table it stands on), if the gap is small.
pub fn resting_surface(scene: &Scene, centre: DVec3, half: f64, tolerance: f64) -> Option<String> {
    let mut best: Option<(f64, f64, String)> = None;
    for s in &scene.config.surfaces {
        let Some((top, extent)) = surface_top(scene, &s.name) else {
            continue;
        };
        let under = (centre.x - top.x).abs() <= extent[0] + 0.01
            && (centre.y - top.y).abs() <= extent[1] + 0.01;
        let gap = centre.z - half - top.z;
        if under && gap > -tolerance {
            let higher = best.as_ref().is_none_or(|(z, _, _)| top.z > *z);
            if higher {
                best = Some((top.z, gap, s.name.clone()));
            }
        }
    }
    best.filter(|(_, gap, _)| *gap < tolerance)
        .map(|(_, _, s)| s)
}

/// Whether a hand that moved a handle from `p0` to `p1` turned it at all: a motion in the
/// articulation's opening direction (about the scene's joint, or along a sliding one) is an
/// opening only when it goes at least as far as the articulation counts as open
/// (`open_min_deg`, or metres): a hand that drifts off a handle it just let go of does not
/// open the door. A motion in the closing direction may be the start of a closing that the
/// hand finishes over several motions, and counts however short.
fn turned_enough(scene: &Scene, t: &Target, p0: DVec3, p1: DVec3) -> bool {
    let Some(name) = &t.articulation else {
        return true;
    };
    let (Some(a), Some(joint)) = (scene.articulation(name), scene.articulation_axis(name)) else {
        return true;
    };
    // Positive the way the joint opens (its limits say which).
    let axis = DVec3::from_array(joint.axis).normalize() * joint.opening_sign();
    let (opened, least) = if joint.prismatic {
        ((p1 - p0).dot(axis), a.open_min_deg)
    } else {
        let c = DVec3::from_array(joint.point);
        let (u, w) = (radial(p0, c, axis), radial(p1, c, axis));
        (turn_about(u, w, axis), a.open_min_deg.to_radians())
    };
    opened <= 0.0 || opened >= least
}

/// Whether a hand path keeps to the circle the handle turns on (its distance from the scene's
/// hinge axis that of the handle, within `tolerance` m, for most of the way): a hand that moves
/// near a handle without holding it does not turn it. Sliding joints and targets with no
/// hinge pass.
fn on_handle_circle(scene: &Scene, t: &Target, pts: &[PathPoint], tolerance: f64) -> bool {
    let (Some(name), Some(radius)) = (&t.articulation, t.radius) else {
        return true;
    };
    let Some(joint) = scene.articulation_axis(name).filter(|j| !j.prismatic) else {
        return true;
    };
    let axis = DVec3::from_array(joint.axis).normalize();
    let c = DVec3::from_array(joint.point);
    let mut off: Vec<f64> = pts
        .iter()
        .map(|p| (radial(v(p), c, axis).length() - radius).abs())
        .collect();
    off.sort_by(f64::total_cmp);
    off.get(off.len() / 2).is_none_or(|&m| m <= tolerance)
}

/// The put of target `t` on `surface`, its centre at `resting` and the hand at `hand` (the
/// target is left there).
fn put(
    scene: &Scene,
    t: &mut Target,
    surface: String,
    resting: DVec3,
    hand: DVec3,
) -> (String, Option<Event>) {
    t.centre = resting;
    t.point = hand;
    t.surface = Some(surface.clone());
    let text = format!("put {} {}", noun(t), place_words(scene, &surface));
    let event = Event::Put {
        grasp: t.grasp.clone(),
        surface,
        position: resting.to_array(),
    };
    (text, Some(event))
}

/// Words for a surface: "in the microwave" for one inside an object, "on the table" otherwise.
fn place_words(scene: &Scene, surface: &str) -> String {
    match (container_name(scene, surface), scene.surface(surface)) {
        (Some(c), _) => format!("in the {c}"),
        (None, Some(s)) => format!("on the {}", s.object),
        (None, None) => format!("on the {surface}"),
    }
}

/// Words for leaving a surface: "out of the microwave" for one inside an object; nothing
/// for an open surface ("take the cup"), whose name would make the sentence as near to
/// putting the object back on it as to taking it.
fn from_words(scene: &Scene, surface: &str) -> String {
    match container_name(scene, surface) {
        Some(c) => format!(" out of the {c}"),
        None => String::new(),
    }
}

fn targets(scene: &Scene, rest: f64) -> Vec<Target> {
    let mut out = Vec::new();
    for g in &scene.config.grasps {
        let Some(link_pose) = scene.link_pose(&g.object, g.link.as_deref()) else {
            continue;
        };
        let point = link_pose * DVec3::from_array(g.point);
        let articulation = g.link.as_ref().and_then(|_| {
            scene
                .config
                .articulations
                .iter()
                .find(|a| a.object == g.object)
                .map(|a| a.name.clone())
        });
        let centre = scene
            .object_pose(&g.object)
            .map(|p| p.translation)
            .unwrap_or(point);
        let surface = if articulation.is_none() {
            half_height(scene, &g.object).and_then(|h| resting_surface(scene, centre, h, rest))
        } else {
            None
        };
        let radius = articulation
            .as_deref()
            .and_then(|a| scene.articulation_axis(a))
            .filter(|j| !j.prismatic)
            .map(|j| {
                let axis = DVec3::from_array(j.axis).normalize();
                radial(point, DVec3::from_array(j.point), axis).length()
            });
        out.push(Target {
            grasp: g.name.clone(),
            object: g.object.clone(),
            articulation,
            point,
            centre,
            surface,
            open: false,
            radius,
        });
    }
    out
}

/// The words and event for a hand opening (or closing) the articulation of handle `t`.
fn turn_words(t: &Target, opened: bool) -> (String, Option<Event>) {
    let articulation = t.articulation.clone().unwrap_or_default();
    let verb = if opened { "open" } else { "close" };
    let text = format!("{verb} the {} {articulation}", t.object);
    let grasp = t.grasp.clone();
    let event = if opened {
        Event::Open {
            grasp,
            articulation,
        }
    } else {
        Event::Close {
            grasp,
            articulation,
        }
    };
    (text, Some(event))
}

/// How long (ns) after a segment ends the tracker may first see an object at rest that the
/// hand set down in it: the hand covers it until it leaves.
const SEEN_LATE_NS: i64 = 250_000_000;

/// Where a held object taken at `taken_ns` from `from` came to rest in a segment, by its own
/// track: the surface and the centre of a rest that begins in the segment (or just after
/// it), away from where it was taken or after the track showed it lifted. Some(None) where the
/// track shows no such rest; None where the object is not tracked.
fn seen_rest(
    tracked: &Tracked,
    object: &str,
    from: DVec3,
    taken_ns: i64,
    seg: &Segment,
) -> Option<Option<(String, DVec3)>> {
    let support = tracked.object(object)?;
    let moved = support.moved();
    Some(
        support
            .rests()
            .into_iter()
            .find(|r| {
                r.start_ns > taken_ns
                    && r.start_ns >= seg.start_ns
                    && r.start_ns <= seg.end_ns + SEEN_LATE_NS
                    && ((r.centre - from).length() > moved
                        || support.lifted_between(taken_ns, r.start_ns))
            })
            .map(|r| (r.surface, r.centre)),
    )
}

/// Whether the hand path `pts` (time order) has no sample from `t0` to `t1`: the tracker had
/// lost the hand then.
fn unseen(pts: &[PathPoint], t0: i64, t1: i64) -> bool {
    let i = pts.partition_point(|p| p.t_ns < t0);
    pts.get(i).is_none_or(|p| p.t_ns > t1)
}

/// When a part turned within a segment: from its last sample still within a quarter of the
/// segment's change of where it stood at the start, to its first within a quarter of where
/// it stood at the end.
fn turn_span(part: &PartOpening, seg: &Segment) -> Option<(i64, i64)> {
    let (from, to) = (part.at(seg.start_ns)?, part.at(seg.end_ns)?);
    let quarter = 0.25 * (to - from).abs();
    let samples = part.during(seg.start_ns, seg.end_ns);
    let t0 = samples
        .iter()
        .rev()
        .find(|s| (s.1 - from).abs() <= quarter)?
        .0;
    let t1 = samples.iter().find(|s| (s.1 - to).abs() <= quarter)?.0;
    (t0 < t1).then_some((t0, t1))
}

/// After the part of handle target `part` moved in a segment, the free objects resting on a
/// surface it carries (a cup in a drawer) stand where their tracks show them at the
/// segment's end.
fn ride_along(
    scene: &Scene,
    tracked: &Tracked,
    targets: &mut [Target],
    part: usize,
    seg: &Segment,
) {
    let Some(articulation) = targets[part].articulation.clone() else {
        return;
    };
    for t in targets.iter_mut().filter(|t| t.articulation.is_none()) {
        let rides = t.surface.as_deref().is_some_and(|s| {
            crate::scene::surface_articulation(scene, s).is_some_and(|a| a.name == articulation)
        });
        let Some(support) = tracked.object(&t.object).filter(|_| rides) else {
            continue;
        };
        let i = support.times.partition_point(|&x| x <= seg.end_ns);
        let Some(now) = i
            .checked_sub(1)
            .map(|i| support.centres[i] - DVec3::Z * support.offset)
        else {
            continue;
        };
        let shift = DVec3::new(now.x - t.centre.x, now.y - t.centre.y, 0.0);
        t.centre += shift;
        t.point += shift;
    }
}

impl KinematicDescriber {
    fn nearest(&self, targets: &[Target], p: DVec3) -> Option<(usize, f64)> {
        targets
            .iter()
            .enumerate()
            .map(|(i, t)| (i, (t.point - p).length()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Whether a hand at `p` is low enough to hold the target: not above an object's top by
    /// more than `rest` (a hand hovering over a cup it just set down is not at its grasp).
    /// A handle is held from any side.
    fn within_height(&self, scene: &Scene, t: &Target, p: DVec3) -> bool {
        if t.articulation.is_some() {
            return true;
        }
        half_height(scene, &t.object).is_none_or(|half| p.z <= t.centre.z + half + self.rest)
    }

    /// Where a hand that lifts the object it holds (grasp offset `offset`) in `pts` comes
    /// down again by at least `lowered` by the end, at least `moved` across from where it took
    /// it, with the object resting on a surface: that surface and the object's centre there.
    /// (A hand that lifts an object and lowers it a little where it took it, as under a
    /// microwave's roof, still holds it.)
    fn set_down(
        &self,
        scene: &Scene,
        object: &str,
        offset: DVec3,
        pts: &[PathPoint],
    ) -> Option<(String, DVec3)> {
        let (first, last) = (v(pts.first()?), v(pts.last()?));
        let zmax = pts.iter().map(|p| p.position[2]).fold(f64::MIN, f64::max);
        let across = (last - first).truncate().length();
        if zmax - last.z <= self.lowered || across <= self.moved {
            return None;
        }
        let centre = last + offset;
        let half = half_height(scene, object).unwrap_or(0.0);
        resting_surface(scene, centre, half, self.rest).map(|s| (s, centre))
    }

    /// Describes a segment with an empty hand.
    fn free(
        &self,
        (scene, tracked): (&Scene, &Tracked),
        targets: &mut [Target],
        holding: &mut Holding,
        pts: &[PathPoint],
    ) -> (String, Option<Event>) {
        let (p0, p1) = (v(&pts[0]), v(&pts[pts.len() - 1]));
        // A hand that stopped on its way to an object and then, without stopping at it,
        // took it and lifted it (the grasp blended into the lift): its closest approach in
        // this segment, which must come right to the grasp point, is the grasp. A hand that
        // only passes the object comes less near and does not rise from there.
        if let Holding::Approaching { target } = *holding {
            let t = &mut targets[target];
            let closest = pts
                .iter()
                .enumerate()
                .map(|(k, p)| (k, (v(p) - t.point).length()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let untracked = tracked.object(&t.object).is_none();
            if let (None, Some((k, d)), true) = (&t.articulation, closest, untracked) {
                let at = v(&pts[k]);
                let zmax = pts[k..]
                    .iter()
                    .map(|p| p.position[2])
                    .fold(f64::MIN, f64::max);
                if d < 0.5 * self.near && k + 1 < pts.len() && zmax - at.z > self.lift {
                    let surface = t.surface.take().unwrap_or_default();
                    let offset = t.centre - at;
                    *holding = Holding::Object {
                        target,
                        offset,
                        lifted: true,
                        set_down: self.set_down(scene, &t.object, offset, &pts[k..]),
                    };
                    let text = format!("take {}{}", noun(t), from_words(scene, &surface));
                    let event = Event::Take {
                        grasp: t.grasp.clone(),
                        surface,
                    };
                    return (text, Some(event));
                }
            }
        }
        let Some((i, d1)) = self.nearest(targets, p1) else {
            return (crate::demo::NOTHING.into(), None);
        };
        let t = &targets[i];
        let d0 = (t.point - p0).length();
        // A hand that came to rest near something, short of taking it, and now closes in
        // on it takes it, however near it already was.
        let closing_in = matches!(*holding, Holding::Approaching { target } if target == i);
        if d1 < self.near && (d0 >= self.near || closing_in) && self.within_height(scene, t, p1) {
            *holding = match t.articulation {
                Some(_) => Holding::Handle {
                    target: i,
                    turned: false,
                },
                None => Holding::Object {
                    target: i,
                    offset: t.centre - p1,
                    lifted: false,
                    set_down: None,
                },
            };
            let what = match &t.articulation {
                Some(a) => format!("the handle of the {} {a}", t.object),
                None => noun(t),
            };
            return (
                format!("reach for {what}"),
                Some(Event::Reach {
                    grasp: t.grasp.clone(),
                }),
            );
        }
        if d1 < self.approach && d1 < d0 - 0.02 {
            *holding = Holding::Approaching { target: i };
            let what = match &t.articulation {
                Some(a) => format!("the {} {a}", t.object),
                None => noun(t),
            };
            return (format!("reach for {what}"), None);
        }
        if d1 >= self.approach {
            *holding = Holding::Nothing;
        }
        (crate::demo::NOTHING.into(), None)
    }
}

impl KinematicDescriber {
    /// The handle target whose tracked part turned in a segment with the hand at its handle:
    /// the part's opening changed by at least what the scene still calls closed, and the hand
    /// kept within `hold` of the handle (where the part's opening puts it) on median. Gives
    /// the target, whether the part opened, and where the handle ended.
    fn part_turn(
        &self,
        scene: &Scene,
        targets: &[Target],
        tracked: &Tracked,
        seg: &Segment,
        pts: &[PathPoint],
    ) -> Option<(usize, bool, DVec3)> {
        targets.iter().enumerate().find_map(|(i, t)| {
            let a = t.articulation.as_ref()?;
            let part = tracked.part(a)?;
            let change = part.change(seg.start_ns, seg.end_ns)?;
            if change.abs() < part.closed_max.max(1e-9) {
                return None;
            }
            let joint = scene.articulation_axis(a)?;
            let closed = scene.articulation_grasp(a).and_then(|g| {
                Some(scene.link_pose(&g.object, g.link.as_deref())? * DVec3::from_array(g.point))
            })?;
            let handle = |opening: f64| -> DVec3 {
                let axis = DVec3::from_array(joint.axis).normalize();
                if joint.prismatic {
                    closed + axis * opening
                } else {
                    let c = DVec3::from_array(joint.point);
                    c + rapier3d::glamx::DQuat::from_axis_angle(axis, opening) * (closed - c)
                }
            };
            let mut off: Vec<f64> = pts
                .iter()
                .filter_map(|p| Some(tracked.hand_distance(v(p), handle(part.at(p.t_ns)?))))
                .collect();
            off.sort_by(f64::total_cmp);
            let near = off.get(off.len() / 2).is_some_and(|d| *d <= self.hold);
            // A part turns only in a hand: one that turned while the tracker had lost the
            // hand throughout was turned by it.
            let unseen = turn_span(part, seg).is_some_and(|(t0, t1)| unseen(pts, t0, t1));
            (near || unseen).then(|| (i, change > 0.0, handle(part.at(seg.end_ns).unwrap_or(0.0))))
        })
    }

    /// The free object a hand takes in a segment by the object's own track: the rest it stood
    /// in ends in the segment (or just after it, the hand covering it), and the hand came
    /// within `hold` of its grasp point or was not seen while the object left its rest. Gives
    /// the target, the surface it left and the sample of the hand nearest to it (the grasp
    /// point for an unseen hand). None while the hand carries something.
    fn seen_take(
        &self,
        tracked: &Tracked,
        targets: &[Target],
        holding: &Holding,
        seg: &Segment,
        pts: &[PathPoint],
    ) -> Option<(usize, String, DVec3)> {
        if matches!(holding, Holding::Object { lifted: true, .. }) {
            return None;
        }
        targets.iter().enumerate().find_map(|(i, t)| {
            if t.articulation.is_some() {
                return None;
            }
            let support = tracked.object(&t.object)?;
            let rest = support.rests().into_iter().find(|r| {
                r.end_ns >= seg.start_ns
                    && r.end_ns <= seg.end_ns + SEEN_LATE_NS
                    && support.times.last().is_some_and(|l| r.end_ns < *l)
            })?;
            let nearest = pts
                .iter()
                .map(|p| (v(p), (v(p) - t.point).length()))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((at, _)) = nearest.filter(|n| n.1 <= self.hold) {
                return Some((i, rest.surface, at));
            }
            // An object leaves its rest only in a hand: one that left it while the tracker
            // had lost the hand was taken by it, at its grasp point.
            unseen(pts, rest.end_ns, rest.left_ns.unwrap_or(rest.end_ns)).then_some((
                i,
                rest.surface,
                t.point,
            ))
        })
    }

    /// The words for a take seen in an object's track: the hand holds the object, lifted, with
    /// its grasp offset from the hand's sample nearest to it (`at`).
    fn took(
        &self,
        scene: &Scene,
        tracked: &Tracked,
        targets: &mut [Target],
        holding: &mut Holding,
        (target, surface, at): (usize, String, DVec3),
        seg: &Segment,
    ) -> (String, Option<Event>) {
        let t = &mut targets[target];
        t.surface = None;
        *holding = Holding::Object {
            target,
            offset: t.centre - at,
            lifted: true,
            set_down: seen_rest(tracked, &t.object, t.centre, seg.start_ns - 1, seg).flatten(),
        };
        let text = format!("take {}{}", noun(t), from_words(scene, &surface));
        let event = Event::Take {
            grasp: t.grasp.clone(),
            surface,
        };
        (text, Some(event))
    }

    /// The words for a segment in which the hand was not seen: a put where the held object's
    /// own track shows it come to rest in the segment (the hand where the grasp offset puts
    /// it), else nothing.
    fn put_unseen(
        &self,
        scene: &Scene,
        tracked: &Tracked,
        targets: &mut [Target],
        holding: &mut Holding,
        taken_ns: i64,
        seg: &Segment,
    ) -> (String, Option<Event>) {
        let Holding::Object {
            target,
            offset,
            lifted: true,
            set_down: None,
        } = *holding
        else {
            return (crate::demo::NOTHING.into(), None);
        };
        let t = &mut targets[target];
        match seen_rest(tracked, &t.object, t.centre, taken_ns, seg) {
            Some(Some((surface, centre))) => {
                *holding = Holding::Nothing;
                put(scene, t, surface, centre, centre - offset)
            }
            _ => (crate::demo::NOTHING.into(), None),
        }
    }

    /// The words for a segment in which the hand turned a tracked part: opening or closing it,
    /// or nothing where it goes on turning it the way it already did in the segment before.
    fn turned_part(
        &self,
        targets: &mut [Target],
        holding: &mut Holding,
        target: usize,
        opened: bool,
        handle: DVec3,
    ) -> (String, Option<Event>) {
        let t = &mut targets[target];
        let going_on = matches!(*holding, Holding::Handle { target: h, turned: true } if h == target)
            && t.open == opened;
        t.point = handle;
        *holding = Holding::Handle {
            target,
            turned: true,
        };
        if going_on {
            return (crate::demo::NOTHING.into(), None);
        }
        t.open = opened;
        turn_words(t, opened)
    }
}

impl Describer for KinematicDescriber {
    fn describe(
        &self,
        path: &[PathPoint],
        segments: &[Segment],
        scene: &Scene,
    ) -> Result<Vec<Description>, DescribeError> {
        self.describe_seen(path, &Tracked::default(), segments, scene)
    }

    fn describe_seen(
        &self,
        path: &[PathPoint],
        tracked: &Tracked,
        segments: &[Segment],
        scene: &Scene,
    ) -> Result<Vec<Description>, DescribeError> {
        if path.is_empty() {
            return Err(DescribeError::Input("the hand path is empty".into()));
        }
        let mut targets = targets(scene, self.rest);
        let mut holding = Holding::Nothing;
        // When the hand took what it holds (the start of that segment, ns).
        let mut taken_ns = 0;
        let mut out = Vec::with_capacity(segments.len());
        for (k, seg) in segments.iter().enumerate() {
            let pts = segment_points(path, seg);
            // How far the hand rises in the next segment (0 after the last).
            let rise_next = || {
                segments.get(k + 1).map_or(0.0, |next| {
                    let start = pts.last().map_or(f64::MAX, |p| p.position[2]);
                    segment_points(path, next)
                        .iter()
                        .map(|p| p.position[2] - start)
                        .fold(0.0, f64::max)
                })
            };
            let turn = self.part_turn(scene, &targets, tracked, seg, pts);
            let (text, event) = if pts.len() < 2 {
                // Unseen, the hand may still have taken what left its rest meanwhile.
                match self.seen_take(tracked, &targets, &holding, seg, pts) {
                    Some(taken) => {
                        self.took(scene, tracked, &mut targets, &mut holding, taken, seg)
                    }
                    None => {
                        self.put_unseen(scene, tracked, &mut targets, &mut holding, taken_ns, seg)
                    }
                }
            } else if let Some((target, opened, handle)) = turn {
                let words = self.turned_part(&mut targets, &mut holding, target, opened, handle);
                ride_along(scene, tracked, &mut targets, target, seg);
                words
            } else if let Some(taken) = self.seen_take(tracked, &targets, &holding, seg, pts) {
                self.took(scene, tracked, &mut targets, &mut holding, taken, seg)
            } else {
                let p0 = v(&pts[0]);
                let p1 = v(&pts[pts.len() - 1]);
                let zmax = pts.iter().map(|p| p.position[2]).fold(f64::MIN, f64::max);
                match holding {
                    Holding::Nothing | Holding::Approaching { .. } => {
                        self.free((scene, tracked), &mut targets, &mut holding, pts)
                    }
                    Holding::Handle { target, turned } => {
                        let moved = (p1 - p0).length() > self.moved;
                        // A part the recording tracks turned when its track says so.
                        let part_tracked = targets[target]
                            .articulation
                            .as_ref()
                            .is_some_and(|a| tracked.part(a).is_some());
                        if !turned
                            && !part_tracked
                            && moved
                            && turned_enough(scene, &targets[target], p0, p1)
                            && on_handle_circle(scene, &targets[target], pts, self.grip)
                        {
                            let t = &mut targets[target];
                            let opening = !t.open;
                            t.open = opening;
                            t.point = p1;
                            holding = Holding::Handle {
                                target,
                                turned: true,
                            };
                            turn_words(t, opening)
                        } else if (p1 - targets[target].point).length() > self.near {
                            holding = Holding::Nothing;
                            self.free((scene, tracked), &mut targets, &mut holding, pts)
                        } else {
                            (crate::demo::NOTHING.into(), None)
                        }
                    }
                    Holding::Object {
                        set_down: Some((surface, resting)),
                        target,
                        offset,
                        ..
                    } => {
                        // Taken and set down again in one segment: this one lets go of it.
                        holding = Holding::Nothing;
                        put(
                            scene,
                            &mut targets[target],
                            surface,
                            resting,
                            resting - offset,
                        )
                    }
                    Holding::Object {
                        target,
                        offset,
                        lifted,
                        set_down: None,
                    } => {
                        let centre = p1 + offset;
                        let half = half_height(scene, &targets[target].object).unwrap_or(0.0);
                        // A hand that came down a long way to where it stops set the object
                        // down, though the grasp offset seen may be a little off.
                        // So may one that came down by as much as a lift and rises as much
                        // again next (it let go there).
                        let rest_tolerance = if zmax - p1.z > self.lowered
                            || (zmax - p1.z > self.lift && rise_next() > self.lift)
                        {
                            self.rest * 1.6
                        } else {
                            self.rest
                        };
                        let t = &mut targets[target];
                        if !lifted {
                            // A tracked object is taken when its track leaves its surface.
                            let untracked = tracked.object(&t.object).is_none();
                            if untracked
                                && (zmax - p0.z > self.lift || (p1 - p0).length() > self.moved)
                            {
                                let surface = t.surface.take().unwrap_or_default();
                                holding = Holding::Object {
                                    target,
                                    offset,
                                    lifted: true,
                                    set_down: self.set_down(scene, &t.object, offset, pts),
                                };
                                let text =
                                    format!("take {}{}", noun(t), from_words(scene, &surface));
                                let event = Event::Take {
                                    grasp: t.grasp.clone(),
                                    surface,
                                };
                                (text, Some(event))
                            } else {
                                (crate::demo::NOTHING.into(), None)
                            }
                        } else if let Some((surface, centre)) =
                            match seen_rest(tracked, &t.object, t.centre, taken_ns, seg) {
                                // The object's own track says where it came to rest.
                                Some(rest) => rest,
                                None => resting_surface(scene, centre, half, rest_tolerance)
                                    .filter(|_| zmax - p1.z > 0.01)
                                    .map(|s| (s, centre)),
                            }
                        {
                            holding = Holding::Nothing;
                            put(scene, t, surface, centre, p1)
                        } else if (p1 - p0).length() > self.moved {
                            let text = format!("carry {}", noun(t));
                            (
                                text,
                                Some(Event::Carry {
                                    grasp: t.grasp.clone(),
                                }),
                            )
                        } else {
                            (crate::demo::NOTHING.into(), None)
                        }
                    }
                }
            };
            if let Some(Event::Take { .. }) = event {
                taken_ns = seg.start_ns;
            }
            out.push(Description {
                segment: seg.index,
                text,
                event,
            });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests;
