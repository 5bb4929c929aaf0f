//! A describer that needs no trained model: it follows the hand through the scene, keeps
//! track of what it holds and where the objects are, and words each segment from a small
//! grammar ("reach for the cup", "take the cup from the table", "put the cup in the
//! microwave", "open the microwave door", "nothing"). It reads the hand path and the scene
//! only, never ground truth.

use super::{segment_points, DescribeError, Describer, Description, Event};
use crate::demo::PathPoint;
use crate::geom::{radial, turn_about};
use crate::scene::tracked::Tracked;
use crate::scene::{half_height, surface_top, Scene};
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
    let axis = DVec3::from_array(joint.axis).normalize();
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
    match scene.surface(surface) {
        Some(s) if s.collision.is_some() => format!("in the {}", s.object),
        Some(s) => format!("on the {}", s.object),
        None => format!("on the {surface}"),
    }
}

/// Words for leaving a surface: "out of the microwave" for one inside an object; nothing
/// for an open surface ("take the cup"), whose name would make the sentence as near to
/// putting the object back on it as to taking it.
fn from_words(scene: &Scene, surface: &str) -> String {
    match scene.surface(surface) {
        Some(s) if s.collision.is_some() => format!(" out of the {}", s.object),
        _ => String::new(),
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
/// it), away from where it was taken. Some(None) where the track shows no such rest; None
/// where the object is not tracked.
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
                    && (r.centre - from).length() > moved
            })
            .map(|r| (r.surface, r.centre)),
    )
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
                .filter_map(|p| Some((v(p) - handle(part.at(p.t_ns)?)).length()))
                .collect();
            off.sort_by(f64::total_cmp);
            let near = off.get(off.len() / 2).is_some_and(|d| *d <= self.hold);
            near.then(|| (i, change > 0.0, handle(part.at(seg.end_ns).unwrap_or(0.0))))
        })
    }

    /// The free object a hand takes in a segment by the object's own track: the rest it stood
    /// in ends in the segment (or just after it, the hand covering it), and the hand came
    /// within `hold` of its grasp point. Gives the target, the surface it left and the sample
    /// of the hand nearest to it. None while the hand carries something.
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
            let (k, d) = pts
                .iter()
                .enumerate()
                .map(|(k, p)| (k, (v(p) - t.point).length()))
                .min_by(|a, b| a.1.total_cmp(&b.1))?;
            (d <= self.hold).then(|| (i, rest.surface, v(&pts[k])))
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
                (crate::demo::NOTHING.to_string(), None)
            } else if let Some((target, opened, handle)) = turn {
                self.turned_part(&mut targets, &mut holding, target, opened, handle)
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
mod tests {
    use super::*;

    fn scene() -> Scene {
        Scene::load(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/microwave"
        )))
        .unwrap()
    }

    /// A hand path through `waypoints` (straight between them, 30 points a segment, 1/30 s
    /// apart), one segment per leg.
    fn legs(waypoints: &[DVec3]) -> (Vec<PathPoint>, Vec<Segment>) {
        let mut path = Vec::new();
        let mut segments = Vec::new();
        let dt: i64 = 33_333_333;
        for (i, w) in waypoints.windows(2).enumerate() {
            let start = path.len();
            for k in 0..30 {
                let s = k as f64 / 29.0;
                let p = w[0] + (w[1] - w[0]) * s;
                path.push(PathPoint {
                    t_ns: (start + k) as i64 * dt,
                    position: p.to_array(),
                });
            }
            segments.push(Segment {
                index: i,
                start_frame: start,
                end_frame: path.len(),
                start_ns: start as i64 * dt,
                end_ns: (path.len() - 1) as i64 * dt,
            });
        }
        (path, segments)
    }

    /// Three legs as two segments, the last two legs one: the grasp blended into what follows.
    fn last_two_as_one(segments: &[Segment]) -> Vec<Segment> {
        vec![
            segments[0],
            Segment {
                index: 1,
                start_frame: segments[1].start_frame,
                end_frame: segments[2].end_frame,
                start_ns: segments[1].start_ns,
                end_ns: segments[2].end_ns,
            },
        ]
    }

    fn texts(path: &[PathPoint], segments: &[Segment]) -> Vec<String> {
        KinematicDescriber::default()
            .describe(path, segments, &scene())
            .unwrap()
            .into_iter()
            .map(|d| d.text)
            .collect()
    }

    #[test]
    fn a_take_that_blends_into_the_lift_after_stopping_short_is_a_take() {
        // The scene's cup stands at (0.38, 0.42), its grasp point 3 cm above its centre
        // (z 0.075). The hand stops 9 cm short of it (farther than `near`, 8 cm), then in one
        // motion comes to 1 cm from the grasp point and rises 10 cm towards the microwave.
        let grasp = DVec3::new(0.38, 0.42, 0.075);
        let short = grasp + DVec3::new(-0.09, 0.0, 0.0);
        let at = grasp + DVec3::new(-0.01, 0.0, 0.0);
        let start = DVec3::new(0.1, 0.0, 0.3);
        let (path, segments) = legs(&[start, short, at, at + DVec3::new(0.1, -0.2, 0.1)]);
        let merged = last_two_as_one(&segments);
        assert_eq!(texts(&path, &merged), ["reach for the cup", "take the cup"]);
    }

    /// The texts of a reach for the cup, one segment that lifts it by `lift`, moves it
    /// `across` and lowers it to `end_height` above where it was taken (m), and a leg away.
    fn lifted_and_lowered(lift: f64, across: f64, end_height: f64) -> Vec<String> {
        let grasp = DVec3::new(0.38, 0.42, 0.075);
        let up = grasp + DVec3::new(0.5 * across, 0.0, lift);
        let down = grasp + DVec3::new(across, 0.0, end_height);
        let away = down + DVec3::new(-0.2, 0.0, 0.15);
        let (path, legs) = legs(&[DVec3::new(0.1, 0.0, 0.3), grasp, up, down, away]);
        let one = Segment {
            index: 1,
            start_frame: legs[1].start_frame,
            end_frame: legs[2].end_frame,
            start_ns: legs[1].start_ns,
            end_ns: legs[2].end_ns,
        };
        let last = Segment {
            index: 2,
            ..legs[3]
        };
        texts(&path, &[legs[0], one, last])
    }

    #[test]
    fn a_take_that_sets_the_cup_down_again_in_the_same_segment_puts_it_in_the_next() {
        // Taken and set down again 10 cm on in one segment: the hand that leaves puts it.
        assert_eq!(
            lifted_and_lowered(0.1, 0.1, 0.0),
            [
                "reach for the cup",
                "take the cup",
                "put the cup on the table"
            ]
        );
        // Lowered to 5 cm above the table only, the cup is still held: the hand carries it.
        assert_eq!(
            lifted_and_lowered(0.1, 0.1, 0.05),
            ["reach for the cup", "take the cup", "carry the cup"]
        );
        // Lifted 5 cm and lowered again 1 cm on (under a microwave's roof): still held.
        assert_eq!(
            lifted_and_lowered(0.05, 0.01, 0.005),
            ["reach for the cup", "take the cup", "carry the cup"]
        );
        // Lifted 10 cm and lowered all the way where it was taken: a set-down asks for a move
        // across, so this hand still holds it.
        assert_eq!(
            lifted_and_lowered(0.1, 0.01, 0.0),
            ["reach for the cup", "take the cup", "carry the cup"]
        );
    }

    /// The texts of a take of the cup (lifted 7 cm), a carry, a lowering of 4 cm that leaves
    /// its bottom 3 cm above the table (farther than `rest`, 2.5 cm), and a last leg `then`.
    fn lowered_short(then: DVec3) -> Vec<String> {
        let grasp = DVec3::new(0.38, 0.42, 0.075);
        let up = grasp + DVec3::new(0.0, 0.0, 0.07);
        let over = up + DVec3::new(0.15, -0.1, 0.0);
        let low = over - DVec3::new(0.0, 0.0, 0.04);
        let (path, segments) = legs(&[DVec3::new(0.1, 0.0, 0.3), grasp, up, over, low, low + then]);
        texts(&path, &segments)
    }

    #[test]
    fn a_hand_that_lowers_the_cup_and_rises_from_there_put_it_down() {
        // The hand rises 8 cm from where it stopped: it let go there, 3 cm above the table as
        // the hand is seen.
        let t = lowered_short(DVec3::new(-0.05, 0.0, 0.08));
        assert_eq!(
            t[..4],
            [
                "reach for the cup",
                "take the cup",
                "carry the cup",
                "put the cup on the table"
            ]
        );
        // The hand goes on level from there: it still holds the cup.
        let t = lowered_short(DVec3::new(-0.2, 0.0, 0.0));
        assert_eq!(t[3..], ["nothing", "carry the cup"]);
    }

    #[test]
    fn a_hand_that_stops_short_and_only_passes_the_cup_takes_nothing() {
        // As above, but the hand passes 6 cm from the grasp point and does not rise: no take.
        let grasp = DVec3::new(0.38, 0.42, 0.075);
        let short = grasp + DVec3::new(-0.09, 0.0, 0.0);
        let by = grasp + DVec3::new(-0.02, -0.057, 0.0);
        let (path, segments) = legs(&[
            DVec3::new(0.1, 0.0, 0.3),
            short,
            by,
            by + DVec3::new(0.1, -0.3, 0.0),
        ]);
        let merged = last_two_as_one(&segments);
        let t = texts(&path, &merged);
        assert_eq!(t[0], "reach for the cup");
        assert!(!t[1].starts_with("take"), "{t:?}");
    }

    #[test]
    fn a_hand_hovering_over_a_cup_it_set_down_does_not_take_it() {
        // Take the cup (grasp point 3 cm above its centre, which stands on the table), set it
        // down 15 cm along y, rise 8 cm, drift, come back to 7.5 cm straight above the grasp
        // point (inside `near`, 8 cm, but 6 cm above the cup's top) and leave: no second take.
        let grasp = DVec3::new(0.38, 0.42, 0.075);
        let put = grasp + DVec3::new(0.0, -0.15, 0.0);
        let start = DVec3::new(0.1, 0.0, 0.3);
        let up = DVec3::new(0.0, 0.0, 1.0);
        let hover = [
            start,
            grasp,
            grasp + DVec3::new(0.0, -0.08, 0.1),
            put,
            put + up * 0.08,
            put + DVec3::new(0.03, -0.1, 0.11),
            put + up * 0.075,
            start,
        ];
        let (path, segments) = legs(&hover);
        let t = texts(&path, &segments);
        assert_eq!(
            t[..3],
            [
                "reach for the cup",
                "take the cup",
                "put the cup on the table"
            ]
        );
        assert!(t[3..].iter().all(|s| !s.starts_with("take")), "{t:?}");
        // Coming back down to the cup and lifting it is a second take.
        let mut again = hover.to_vec();
        again.splice(6.., [put, put + up * 0.1]);
        let (path, segments) = legs(&again);
        let t = texts(&path, &segments);
        assert_eq!(t[5..], ["reach for the cup", "take the cup"], "{t:?}");
    }

    /// The handle's grasp point with the door closed, and the door's hinge: a point on it and
    /// its axis.
    fn handle_and_hinge(s: &Scene) -> (DVec3, DVec3, DVec3) {
        let g = s.grasp("handle").unwrap();
        let handle = s.link_pose("microwave", Some("door")).unwrap() * DVec3::from_array(g.point);
        let hinge = s.articulation_axis("door").unwrap();
        (
            handle,
            DVec3::from_array(hinge.point),
            DVec3::from_array(hinge.axis),
        )
    }

    #[test]
    fn a_door_opens_only_when_the_hand_swings_it_open_far_enough() {
        let (handle, c, axis) = handle_and_hinge(&scene());
        let about = |deg: f64| {
            c + rapier3d::glamx::DQuat::from_axis_angle(axis, deg.to_radians()) * (handle - c)
        };
        let start = handle + DVec3::new(-0.3, -0.2, 0.1);
        // Reach the handle, then swing it 80 degrees open along the door's circle.
        let mut swing = vec![start, handle];
        swing.extend((1..=8).map(|k| about(10.0 * k as f64)));
        let (path, mut segments) = legs(&swing);
        let last = *segments.last().unwrap();
        segments.truncate(2);
        segments[1].end_frame = last.end_frame;
        segments[1].end_ns = last.end_ns;
        let t = texts(&path, &segments);
        assert_eq!(
            t,
            [
                "reach for the handle of the microwave door",
                "open the microwave door"
            ]
        );
        // Reach the handle, then drift 8 cm off it, 3 cm of them the way the door opens and
        // the rest away from the hinge: a turn of about 4 degrees (the door counts as open from
        // 10), no opening.
        let out = radial(handle, c, axis).normalize();
        let drift = handle + out * 0.074 + axis.cross(out) * 0.03;
        let (path, segments) = legs(&[start, handle, drift]);
        let t = texts(&path, &segments);
        assert!(!t[1].starts_with("open"), "{t:?}");
    }

    #[test]
    fn a_hand_that_swings_off_the_door_circle_does_not_turn_the_door() {
        let (handle, c, axis) = handle_and_hinge(&scene());
        let out = radial(handle, c, axis).normalize();
        // Swings of 60 degrees about the hinge, one 1 cm off the handle's circle (the hand
        // holds the handle), one 8 cm outside it (the hand moves near the door, not with it).
        let swing = |off: f64| {
            let from = handle + out * off;
            let mut w = vec![handle + DVec3::new(-0.3, -0.2, 0.1), handle];
            w.extend((0..=6).map(|k| {
                c + rapier3d::glamx::DQuat::from_axis_angle(axis, (10.0 * k as f64).to_radians())
                    * (from - c)
            }));
            let (path, mut segments) = legs(&w);
            let last = *segments.last().unwrap();
            segments.truncate(2);
            segments[1].end_frame = last.end_frame;
            segments[1].end_ns = last.end_ns;
            texts(&path, &segments)
        };
        assert_eq!(swing(0.01)[1], "open the microwave door");
        let t = swing(0.08);
        assert!(!t[1].starts_with("open"), "{t:?}");
    }

    #[test]
    fn a_cup_in_the_microwave_rests_on_its_floor_even_when_seen_low() {
        let s = scene();
        // The microwave stands at x 0.60, y 0.03; its floor's top is at z 0.02, the table's at
        // 0. A cup (half height 0.045) seen 1.5 cm low inside it is still on the floor: the
        // floor covers the table there.
        let half = 0.045;
        for z in [0.02, 0.005, 0.035] {
            let c = DVec3::new(0.78, 0.03, z + half);
            assert_eq!(
                resting_surface(&s, c, half, 0.025).as_deref(),
                Some("microwave_floor"),
                "bottom at z = {z}"
            );
        }
        // Beside the microwave the table holds it.
        let c = DVec3::new(0.35, -0.4, half + 0.005);
        assert_eq!(
            resting_surface(&s, c, half, 0.025).as_deref(),
            Some("table_top")
        );
        // Held 5 cm above the floor it rests on nothing.
        let c = DVec3::new(0.78, 0.03, 0.07 + half);
        assert_eq!(resting_surface(&s, c, half, 0.025), None);
    }
}
