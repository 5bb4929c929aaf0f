//! The demonstration's contact states as the observation shows them: which hand holds
//! what, which object stands on which surface, and whether each articulation is open, from
//! hand-object proximity, object motion and the pose of the articulated part's track.
//!
//! Nothing here reads truth. The estimate rests on these observations:
//! - an object stands on a surface while its bottom is within a tolerance of the surface's top
//!   and over it; it is off every surface while lifted;
//! - a hand holds an object while the object is off its surface or moving, and from the time
//!   the hand came as close to it as it held it until the time it left it that far again
//!   (how close a hand holds an object is measured, not assumed: the median hand-object
//!   distance while the object is carried);
//! - an articulation is open or closed by the angle (or travel) of its part's track from the
//!   closed pose of the registered scene, with the scene's thresholds; a hand holds its handle
//!   while the part moves, and from when it came that close until it left.

use super::surface_entity;
use crate::demo::{ArticulationEvent, ContactChange, ContactEvent, Hand, Observation, TimeNs};
use crate::geom::Iso3;
use crate::scene::tracked::{
    hand_distance, object_support, one_view, part_opening, smooth, steady, ObjectSupport, LOST_NS,
    SMOOTH_HALF_NS, STEADY_NS,
};
use crate::scene::Scene;
use rapier3d::glamx::DVec3;
use serde::{Deserialize, Serialize};

/// The contact events the observation shows, in time order, named as ground truth names
/// them (hands "hand_left" and "hand_right", objects, grasps, surfaces' entities).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct ObservedContacts {
    /// Contact begins and ends.
    pub contact_events: Vec<ContactEvent>,
    /// Articulation state changes.
    pub articulation_events: Vec<ArticulationEvent>,
    /// What could not be observed, in words.
    pub notes: Vec<String>,
}

impl ObservedContacts {
    /// The spans of the hands' contacts, by what they touched: from each begin to its end (or
    /// on past the recording's end).
    pub fn hand_spans(&self) -> std::collections::BTreeMap<String, Vec<(TimeNs, TimeNs)>> {
        let mut open = std::collections::BTreeMap::new();
        let mut out: std::collections::BTreeMap<String, Vec<_>> = Default::default();
        for e in &self.contact_events {
            let other = match (is_hand_entity(&e.a), is_hand_entity(&e.b)) {
                (true, false) => &e.b,
                (false, true) => &e.a,
                _ => continue,
            };
            match e.change {
                ContactChange::Begin => {
                    open.entry(other.clone()).or_insert(e.t_ns);
                }
                ContactChange::End => {
                    if let Some(from) = open.remove(other) {
                        out.entry(other.clone()).or_default().push((from, e.t_ns));
                    }
                }
            }
        }
        for (other, from) in open {
            out.entry(other).or_default().push((from, TimeNs::MAX));
        }
        out
    }
}

/// Whether a contact entity is one of the demonstrator's hands.
pub fn is_hand_entity(name: &str) -> bool {
    Hand::BOTH.into_iter().any(|h| hand_entity(h) == name)
}

/// A track in the world frame: times and poses, bad samples dropped.
type Track = Vec<(TimeNs, Iso3)>;

/// A hand track in the world frame.
type HandTrack = Vec<(TimeNs, DVec3)>;

/// Speed (m/s) above which a tracked object moves.
const MOVING_SPEED: f64 = 0.05;
/// The farthest a tracked hand can be from what it holds (m): a body tracker's hand point
/// is at the palm or the wrist, and biased by centimetres.
const MAX_HOLD_M: f64 = 0.15;
/// The hands' tracks, and where their paths come from one camera's image, the camera's place
/// ([`one_view`]).
type Seen<'a> = (&'a [(Hand, HandTrack)], Option<DVec3>);

/// Margin over the carrying distance within which a hand is at an object it takes (m).
const REACH_MARGIN_M: f64 = 0.02;

/// Estimates the demonstration's contact events from its observation, in the registered
/// scene. `to_world` maps the observation's frame into the world (none: already world).
pub fn observe_contacts(
    obs: &Observation,
    scene: &Scene,
    to_world: Option<Iso3>,
) -> ObservedContacts {
    let map = |p: DVec3| to_world.map(|w| w * p).unwrap_or(p);
    let map_pose = |p: Iso3| to_world.map(|w| w * p).unwrap_or(p);
    let hands: Vec<(Hand, HandTrack)> = Hand::BOTH
        .into_iter()
        .map(|h| {
            let t = obs
                .hand(h)
                .iter()
                .filter(|s| s.confidence > 0.0 && s.position.iter().all(|v| v.is_finite()))
                .map(|s| (s.t_ns, map(DVec3::from_array(s.position))))
                .collect::<HandTrack>();
            (h, smooth(&t))
        })
        .filter(|(_, t): &(Hand, HandTrack)| !t.is_empty())
        .collect();
    let eye = one_view(obs, to_world);
    let mut out = ObservedContacts::default();
    for track in &obs.objects {
        let poses: Track = track
            .poses
            .iter()
            .filter_map(|p| Some((p.t_ns, map_pose(p.to_iso()?))))
            .collect();
        if poses.len() < 2 {
            continue;
        }
        if let Some(a) = scene.articulation(&track.name) {
            articulation(scene, &a.name, &poses, (&hands, eye), &mut out);
        } else if let Some(o) = scene.object(&track.name) {
            if !o.config.fixed && o.model.is_none() {
                free_object(scene, &track.name, &poses, (&hands, eye), &mut out);
            }
        }
    }
    for a in &scene.config.articulations {
        if !obs.objects.iter().any(|t| t.name == a.name) {
            out.notes.push(format!(
                "the recording does not track the {} ({}): its state is not observed",
                a.name, a.object
            ));
        }
    }
    out.contact_events.sort_by_key(|e| e.t_ns);
    out.articulation_events.sort_by_key(|e| e.t_ns);
    out
}

fn hand_entity(h: Hand) -> String {
    format!("hand_{}", h.name())
}

fn event(t_ns: TimeNs, change: ContactChange, a: &str, b: &str) -> ContactEvent {
    ContactEvent {
        t_ns,
        change,
        a: a.to_owned(),
        b: b.to_owned(),
    }
}

/// The speed of a track at each sample, over a window of about 0.1 s on either side (robust
/// to a tracker's jitter).
fn speeds(points: &[(TimeNs, DVec3)]) -> Vec<f64> {
    let n = points.len();
    (0..n)
        .map(|i| {
            let t = points[i].0;
            let lo = points.partition_point(|p| p.0 < t - 100_000_000).min(i);
            let hi = (points.partition_point(|p| p.0 <= t + 100_000_000) - 1).max(i);
            let dt = (points[hi].0 - points[lo].0) as f64 * 1e-9;
            if dt <= 0.0 {
                0.0
            } else {
                (points[hi].1 - points[lo].1).length() / dt
            }
        })
        .collect()
}

/// The speed above which a smoothed track moves: [`MOVING_SPEED`], or more where the track's
/// own speeds while still (their median, robustly spread) say its noise reaches that far: six
/// spreads above the median. The still speeds are found by clipping those more than three
/// spreads above the median until none is left to clip: the median and spread of all speeds,
/// moves included, put a part that moves a third of the time at rest through a slow turn.
fn moving_threshold(v: &[f64]) -> f64 {
    let spread = |x: &[f64]| {
        let m = median(x.to_vec());
        (
            m,
            1.4826 * median(x.iter().map(|s| (s - m).abs()).collect()),
        )
    };
    let mut still = v.to_vec();
    while !still.is_empty() {
        let (m, s) = spread(&still);
        let kept: Vec<f64> = still
            .iter()
            .copied()
            .filter(|x| *x <= m + 3.0 * s)
            .collect();
        if kept.len() == still.len() || kept.is_empty() {
            break;
        }
        still = kept;
    }
    if still.is_empty() {
        return MOVING_SPEED;
    }
    let (m, s) = spread(&still);
    MOVING_SPEED.max(m + 6.0 * s)
}

/// The hand's position at time `t` (the nearest sample), if it was tracked within 0.2 s.
fn hand_at(track: &HandTrack, t: TimeNs) -> Option<DVec3> {
    let i = track.partition_point(|p| p.0 < t);
    let near = [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|k| track.get(k))
        .min_by_key(|p| (p.0 - t).abs())?;
    ((near.0 - t).abs() <= 200_000_000).then_some(near.1)
}

/// Intervals (first, last sample index) where `flag` holds, joined across gaps shorter than
/// `gap_ns`.
fn runs(times: &[TimeNs], flag: &[bool], gap_ns: TimeNs) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    let mut i = 0;
    while i < flag.len() {
        if !flag[i] {
            i += 1;
            continue;
        }
        let start = i;
        while i + 1 < flag.len() && flag[i + 1] {
            i += 1;
        }
        match out.last_mut() {
            Some(last) if times[start] - times[last.1] < gap_ns => last.1 = i,
            _ => out.push((start, i)),
        }
        i += 1;
    }
    out
}

/// How long (ns) around a hold a hand's samples may lie and still say where the hand was at
/// its ends: a tracker loses a hand for a second or so, and an object tracker loses the
/// object in the hand that covers it.
const ENDS_WINDOW_NS: TimeNs = 1_000_000_000;

/// The hand that holds a point track over `[a, b]` (no farther than [`MAX_HOLD_M`]), with how
/// close it held it: the median distance over the run's samples, or where that is too far
/// or not seen, the distance at the run's ends (the farther of the hand's closest approach
/// to where the run starts and to where it ends). The ends speak where the hand and the
/// object are not both seen during the run: an object tracker loses what a hand covers, so
/// the samples left are those with the hand away. Where no tracked hand was near, the one
/// hand the tracker lost throughout the run ([`lost_holder`]).
fn holder(
    (hands, eye): Seen,
    points: &[(TimeNs, DVec3)],
    a: usize,
    b: usize,
) -> Option<(usize, f64)> {
    seen_holder((hands, eye), points, a, b).or_else(|| lost_holder(hands, points[a].0, points[b].0))
}

/// Where no tracked hand was near a moving thing: the one hand the tracker lost from `t0`
/// to `t1` (nothing moves by itself), said to hold it at [`MAX_HOLD_M`].
fn lost_holder(hands: &[(Hand, HandTrack)], t0: TimeNs, t1: TimeNs) -> Option<(usize, f64)> {
    let lost: Vec<usize> = (0..hands.len())
        .filter(|&k| {
            let track = &hands[k].1;
            let lo = track.partition_point(|s| s.0 < t0);
            track.get(lo).is_none_or(|s| s.0 > t1)
        })
        .collect();
    match lost[..] {
        [k] => Some((k, MAX_HOLD_M)),
        _ => None,
    }
}

/// The tracked hand near a moving thing ([`holder`]).
fn seen_holder(
    (hands, eye): Seen,
    points: &[(TimeNs, DVec3)],
    a: usize,
    b: usize,
) -> Option<(usize, f64)> {
    hands
        .iter()
        .enumerate()
        .filter_map(|(k, (_, track))| {
            let d: Vec<f64> = points[a..=b]
                .iter()
                .filter_map(|(t, p)| Some(hand_distance(eye, hand_at(track, *t)?, *p)))
                .collect();
            let seen = (!d.is_empty())
                .then(|| median(d))
                .filter(|d| *d <= MAX_HOLD_M);
            let hold = seen.or_else(|| ends_distance(track, eye, points[a], points[b]))?;
            (hold <= MAX_HOLD_M).then_some((k, hold))
        })
        .min_by(|x, y| x.1.total_cmp(&y.1))
}

/// How close a hand came to a run's start point (from [`ENDS_WINDOW_NS`] before it to the
/// run's end) and to its end point (from the start to the window after the end): the
/// farther of the two; none where the hand was not tracked then.
fn ends_distance(
    track: &HandTrack,
    eye: Option<DVec3>,
    (ta, pa): (TimeNs, DVec3),
    (tb, pb): (TimeNs, DVec3),
) -> Option<f64> {
    let closest = |from: TimeNs, to: TimeNs, p: DVec3| {
        let lo = track.partition_point(|s| s.0 < from);
        let hi = track.partition_point(|s| s.0 <= to);
        track[lo..hi]
            .iter()
            .map(|s| hand_distance(eye, s.1, p))
            .min_by(f64::total_cmp)
    };
    let at_start = closest(ta - ENDS_WINDOW_NS, tb, pa)?;
    let at_end = closest(ta, tb + ENDS_WINDOW_NS, pb)?;
    Some(at_start.max(at_end))
}

use crate::geom::upper_median as median;

/// When a hand that holds a point over samples `[a, b]` at distance `hold` took it and let
/// go of it: from where it came within `hold` + margin before `a` until it left that far
/// after `b`.
fn hold_span(
    track: &HandTrack,
    eye: Option<DVec3>,
    points: &[(TimeNs, DVec3)],
    a: usize,
    b: usize,
    hold: f64,
) -> (TimeNs, TimeNs) {
    let reach = hold + REACH_MARGIN_M;
    let near = |i: usize| {
        hand_at(track, points[i].0)
            .map(|h| hand_distance(eye, h, points[i].1) <= reach)
            .unwrap_or(false)
    };
    let mut start = a;
    while start > 0 && near(start - 1) {
        start -= 1;
    }
    let mut end = b;
    while end + 1 < points.len() && near(end + 1) {
        end += 1;
    }
    (points[start].0, points[end].0)
}

/// A free object's contacts: the surfaces it stands on and the hands that carry it.
fn free_object(
    scene: &Scene,
    name: &str,
    poses: &Track,
    (hands, eye): Seen,
    out: &mut ObservedContacts,
) {
    let Some(support) = object_support(scene, name, poses) else {
        return;
    };
    let times = &support.times;
    let centres: Vec<(TimeNs, DVec3)> = times
        .iter()
        .copied()
        .zip(support.centres.iter().copied())
        .collect();
    let on = &support.on;
    let v = speeds(&centres);
    let fast = moving_threshold(&v);
    // Where the tracker lost the object (a hand covers it) and found it again elsewhere, it
    // was carried in between.
    let moved_gap = &support.found_moved;
    surface_contacts(scene, &support, out);
    // Carried: off every surface, or moving.
    let carried: Vec<bool> = on
        .iter()
        .zip(&v)
        .map(|(s, v)| s.is_none() || *v > fast)
        .collect();
    let mut carried = steady(times, &carried, STEADY_NS);
    for i in 1..times.len() {
        if moved_gap[i] {
            carried[i - 1] = true;
            carried[i] = true;
        }
    }
    let grasp_point = scene
        .config
        .grasps
        .iter()
        .find(|g| g.object == name && g.link.is_none())
        .map(|g| DVec3::from_array(g.point))
        .unwrap_or(DVec3::ZERO);
    // The grasp point of the smoothed track (its centre, the tracked orientation).
    let points: Vec<(TimeNs, DVec3)> = centres
        .iter()
        .zip(poses)
        .map(|(c, p)| (c.0, c.1 + p.1.rotation * grasp_point))
        .collect();
    // When each rest began: a carry that ends with the object lifted lasts until the next.
    let rest_starts: Vec<TimeNs> = support
        .rests()
        .iter()
        .map(|r| rest_began(&support, r))
        .collect();
    let mut spans: Vec<Span> = Vec::new();
    for (a, b) in runs(times, &carried, 500_000_000) {
        // A run that neither lifts the object nor leaves it elsewhere is the tracker's
        // noise, not a carry.
        let lifted = on[a..=b].iter().any(Option::is_none);
        let before = centres[a.saturating_sub(1)].1;
        let after = centres[(b + 1).min(centres.len() - 1)].1;
        if !lifted && (after - before).length() <= support.moved() {
            continue;
        }
        let Some((k, hold)) = holder((hands, eye), &points, a, b) else {
            out.notes.push(format!(
                "the {name} moves at {:.2} s with no hand tracked near it",
                times[a] as f64 * 1e-9
            ));
            continue;
        };
        let (t0, t1) = hold_span(&hands[k].1, eye, &points, a, b, hold);
        let mut t1 = t1.max(times[b] + 1);
        if on[b].is_none() {
            // Nothing stays in the air by itself: the hand held the lifted object until
            // it stood again, however early the hand is seen to leave it.
            if let Some(&rest) = rest_starts.iter().find(|&&r| r > times[b]) {
                t1 = t1.max(rest + 1);
            }
        }
        join_span(&mut spans, k, t0.min(times[a] - 1), t1);
    }
    push_spans(&spans, hands, name, out);
}

/// The contact events of an object with the surfaces it stands on: one contact for each of
/// its rests ([`ObjectSupport::rests`]), from when the rest began until the object left the
/// surface.
fn surface_contacts(scene: &Scene, support: &ObjectSupport, out: &mut ObservedContacts) {
    for r in support.rests() {
        let surface = surface_entity(scene, &r.surface);
        let name = support.object.as_str();
        out.contact_events.push(event(
            rest_began(support, &r),
            ContactChange::Begin,
            name,
            &surface,
        ));
        if let Some(t) = r.left_ns {
            out.contact_events
                .push(event(t, ContactChange::End, name, &surface));
        }
    }
}

/// When a rest began: where the tracker lost the object before it and last saw it where it
/// then rests (the hand covered it while it set it down there), just after that last
/// sighting; else when the rest was first seen.
fn rest_began(support: &ObjectSupport, r: &crate::scene::tracked::Rest) -> TimeNs {
    let i = support.times.partition_point(|&t| t < r.start_ns);
    let Some(before) = i.checked_sub(1) else {
        return r.start_ns;
    };
    // Lost for a while, and not found moved (as a carried object is).
    let lost = r.start_ns - support.times[before] > LOST_NS
        && !support.found_moved.get(i).copied().unwrap_or(false);
    let there = (support.centres[before] - DVec3::Z * support.offset - r.centre).length()
        <= support.moved();
    if lost && there {
        support.times[before] + 1
    } else {
        r.start_ns
    }
}

/// A hand's hold of something: the hand's index, when it took it and when it let go.
type Span = (usize, TimeNs, TimeNs);

/// Adds a hold, joined to the one before where the same hand still held it.
fn join_span(spans: &mut Vec<Span>, k: usize, t0: TimeNs, t1: TimeNs) {
    match spans.last_mut() {
        Some(last) if last.0 == k && t0 <= last.2 => last.2 = last.2.max(t1),
        _ => spans.push((k, t0, t1)),
    }
}

/// The contact events of the holds of `what`.
fn push_spans(spans: &[Span], hands: &[(Hand, HandTrack)], what: &str, out: &mut ObservedContacts) {
    for &(k, t0, t1) in spans {
        let hand = hand_entity(hands[k].0);
        out.contact_events
            .push(event(t0, ContactChange::Begin, &hand, what));
        out.contact_events
            .push(event(t1, ContactChange::End, &hand, what));
    }
}

/// An articulation's states and the hands that move its handle.
fn articulation(
    scene: &Scene,
    name: &str,
    poses: &Track,
    (hands, eye): Seen,
    out: &mut ObservedContacts,
) {
    let Some(part) = part_opening(scene, name, poses) else {
        return;
    };
    let times: Vec<TimeNs> = poses.iter().map(|p| p.0).collect();
    let opening: Vec<f64> = part.samples.iter().map(|s| s.1).collect();
    let mut state = "closed";
    for (i, d) in opening.iter().enumerate() {
        let now = if *d >= part.open_min {
            "open"
        } else if *d <= part.closed_max {
            "closed"
        } else {
            state
        };
        if now != state {
            out.articulation_events.push(ArticulationEvent {
                t_ns: poses[i].0,
                name: name.to_owned(),
                state: now.to_owned(),
            });
            state = now;
        }
    }
    // The hands on its handle while the part moves.
    let Some(grasp) = scene.articulation_grasp(name) else {
        return;
    };
    let point = DVec3::from_array(grasp.point);
    let raw: Vec<(TimeNs, DVec3)> = poses.iter().map(|p| (p.0, p.1 * point)).collect();
    let handle = smooth(&raw);
    let v = speeds(&handle);
    let fast = moving_threshold(&v);
    let moving: Vec<bool> = v.iter().map(|v| *v > fast).collect();
    let moving = steady(&times, &moving, STEADY_NS);
    let mut spans: Vec<Span> = Vec::new();
    for (a, b) in runs(&times, &moving, 300_000_000) {
        // The part must turn (or slide) as far as the scene still calls closed, and a hand
        // must be at its handle, for a run to be a hand moving it.
        let lo = a.saturating_sub(1);
        let hi = (b + 1).min(opening.len() - 1);
        let (min, max) = opening[lo..=hi]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
                (l.min(*x), h.max(*x))
            });
        if max - min < part.closed_max {
            continue;
        }
        let Some((k, hold)) = holder((hands, eye), &handle, a, b) else {
            continue;
        };
        let (t0, t1) = hold_span(&hands[k].1, eye, &handle, a, b, hold);
        let before = spans.last().map_or(TimeNs::MIN, |s| s.2);
        let t0 = held_from_change(&out.articulation_events, name, t0, before);
        let t1 = held_through_change(&out.articulation_events, name, t1);
        join_span(&mut spans, k, t0, t1);
    }
    push_spans(&spans, hands, &grasp.name, out);
}

/// The start of a hold of a part's handle that the hand is seen to take at `t0`, reaching
/// back to a state change of the part seen just before it (within the estimator's time
/// resolution, as in [`held_through_change`]) and after `before`, the end of the hold
/// before: the part changed state in this hand, which the trackers' lag shows late.
fn held_from_change(
    events: &[ArticulationEvent],
    name: &str,
    t0: TimeNs,
    before: TimeNs,
) -> TimeNs {
    changes_within(
        events,
        name,
        (t0 - CHANGE_RESOLUTION_NS).max(before + 1),
        t0 - 1,
    )
    .map(|t| t - 1)
    .min()
    .unwrap_or(t0)
}

/// The end of a hold of a part's handle that the hand let go of at `t1`, reaching the part's state change
/// that follows within the estimator's time resolution (the smoothing half-window and the
/// shortest steady state): a part held by its hinge's friction changes state only in a
/// hand, so a change seen just after the hand let go happened while it held the handle,
/// and the order the two are seen in is the trackers' lag and smoothing.
fn held_through_change(events: &[ArticulationEvent], name: &str, t1: TimeNs) -> TimeNs {
    changes_within(events, name, t1 + 1, t1 + CHANGE_RESOLUTION_NS)
        .map(|t| t + 1)
        .max()
        .unwrap_or(t1)
}

/// How near (ns) to a hold's end a state change of the part may be seen and still be the
/// hold's: the estimator's time resolution, the smoothing half-window and the shortest steady
/// state.
const CHANGE_RESOLUTION_NS: TimeNs = SMOOTH_HALF_NS + STEADY_NS;

/// When articulation `name` was seen to change state from `from` to `to` (ns, both included).
fn changes_within<'a>(
    events: &'a [ArticulationEvent],
    name: &'a str,
    from: TimeNs,
    to: TimeNs,
) -> impl Iterator<Item = TimeNs> + 'a {
    events
        .iter()
        .filter(move |e| e.name == name && (from..=to).contains(&e.t_ns))
        .map(|e| e.t_ns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::demo::{HandSample, Metadata, ObjectTrack, PoseSample, Reference};
    use crate::validate::{describe_state, expected_from_events};

    #[test]
    fn a_hands_contacts_become_spans_by_what_it_touched() {
        let o = ObservedContacts {
            contact_events: vec![
                event(1, ContactChange::Begin, "hand_right", "handle"),
                event(2, ContactChange::Begin, "cup", "table"),
                event(3, ContactChange::End, "handle", "hand_right"),
                event(4, ContactChange::Begin, "hand_left", "cup"),
                event(5, ContactChange::Begin, "hand_right", "handle"),
            ],
            ..Default::default()
        };
        let spans = o.hand_spans();
        // The cup on the table is no hand's; a contact still on at the end runs on past it.
        assert_eq!(spans.len(), 2);
        assert_eq!(spans["handle"], vec![(1, 3), (5, TimeNs::MAX)]);
        assert_eq!(spans["cup"], vec![(4, TimeNs::MAX)]);
    }

    /// Speeds (m/s) of a still track's jitter: a 3-D Gaussian's length, 4 cm/s per axis.
    fn jitter_speeds(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = crate::plan::SplitMix(seed);
        let mut gauss = || {
            let (u, v) = (rng.uniform().max(1e-12), rng.uniform());
            (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
        };
        (0..n)
            .map(|_| 0.04 * DVec3::new(gauss(), gauss(), gauss()).length())
            .collect()
    }

    #[test]
    fn a_slow_move_a_third_of_the_time_is_above_the_still_tracks_noise() {
        // Jitter alone: the threshold lies above 99 % of its speeds.
        let still = jitter_speeds(600, 3);
        let t = moving_threshold(&still);
        let above = still.iter().filter(|v| **v > t).count();
        assert!(above <= 6, "{above} of 600 still speeds above {t}");
        // The same jitter with a move at 0.3 m/s for a third of the track: the move's
        // samples must not raise the threshold past the move (all speeds, moves included,
        // gave m + 6 MAD above 0.3 here).
        let mut track = jitter_speeds(400, 4);
        track.extend(std::iter::repeat_n(0.3, 200));
        let t = moving_threshold(&track);
        assert!(t < 0.3, "threshold {t} m/s hides a move at 0.3 m/s");
        let m = median(track.clone());
        let mad = median(track.iter().map(|x| (x - m).abs()).collect());
        assert!(
            m + 6.0 * 1.4826 * mad > 0.3,
            "the unclipped estimate would see it too"
        );
    }

    fn scene() -> Scene {
        Scene::load(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/microwave"))
            .unwrap()
    }

    /// A cup taken at A at 1.0 s, carried 10 cm up to B and set down there at 2.0 s, by a
    /// right hand that arrives at 0.8 s and leaves after 2.2 s; 30 Hz.
    fn pick_and_place(lost_in_hand: bool) -> Observation {
        let a = DVec3::new(0.40, 0.30, 0.045);
        let b = DVec3::new(0.40, 0.00, 0.045);
        let cup_at = |t: f64| -> DVec3 {
            if t < 1.0 {
                a
            } else if t < 2.0 {
                let s = t - 1.0;
                a.lerp(b, s) + DVec3::Z * 0.10 * (std::f64::consts::PI * s).sin()
            } else {
                b
            }
        };
        let grip = DVec3::new(-0.06, 0.0, 0.03);
        let hand_at = |t: f64| -> DVec3 {
            let rest = DVec3::new(0.1, 0.3, 0.3);
            if t < 0.5 {
                rest
            } else if t < 0.8 {
                rest.lerp(a + grip, (t - 0.5) / 0.3)
            } else if t < 2.2 {
                cup_at(t) + grip
            } else {
                (b + grip).lerp(rest, ((t - 2.2) / 0.5).min(1.0))
            }
        };
        let times: Vec<f64> = (0..90).map(|i| i as f64 / 30.0).collect();
        let cup = ObjectTrack {
            name: "cup".into(),
            poses: times
                .iter()
                .filter(|&&t| !(lost_in_hand && (1.05..1.95).contains(&t)))
                .map(|&t| PoseSample {
                    t_ns: crate::demo::s_to_ns(t),
                    position: cup_at(t).to_array(),
                    orientation: [0.0, 0.0, 0.0, 1.0],
                })
                .collect(),
        };
        Observation {
            metadata: Metadata {
                reference: Reference::World,
                frame_rate_hz: 30.0,
                ..Default::default()
            },
            right: times
                .iter()
                .map(|&t| HandSample {
                    t_ns: crate::demo::s_to_ns(t),
                    position: hand_at(t).to_array(),
                    confidence: 1.0,
                })
                .collect(),
            objects: vec![cup],
            ..Default::default()
        }
    }

    /// The states of [`pick_and_place`]: grasp, lift, set down, release.
    const PICK_AND_PLACE: [&str; 5] = [
        "{cup-table} door closed",
        "{cup-gripper, cup-table} door closed",
        "{cup-gripper} door closed",
        "{cup-gripper, cup-table} door closed",
        "{cup-table} door closed",
    ];

    fn states(obs: &Observation) -> Vec<String> {
        let scene = scene();
        let o = observe_contacts(obs, &scene, None);
        expected_from_events(&o.contact_events, &o.articulation_events, &scene, None)
            .iter()
            .map(describe_state)
            .collect()
    }

    #[test]
    fn a_carry_with_the_only_hand_lost_throughout_is_held_by_that_hand() {
        // The body tracker loses the hand from 0.9 s to 2.1 s (confidence 0), the object
        // tracker the cup in it: nothing moves by itself, so the lost hand carried it.
        let mut obs = pick_and_place(true);
        for s in &mut obs.right {
            if (900_000_000..2_100_000_000).contains(&s.t_ns) {
                s.confidence = 0.0;
            }
        }
        let o = observe_contacts(&obs, &scene(), None);
        assert!(
            !o.notes.iter().any(|n| n.contains("no hand")),
            "{:?}",
            o.notes
        );
        let held: Vec<_> = o
            .contact_events
            .iter()
            .filter(|e| e.a == "hand_right" && e.b == "cup")
            .collect();
        assert_eq!(held.len(), 2, "{:?}", o.contact_events);
        assert!(held[0].t_ns <= 1_100_000_000 && held[1].t_ns >= 1_900_000_000);
    }

    #[test]
    fn a_pick_and_place_reads_as_grasp_lift_set_down_release() {
        let want = PICK_AND_PLACE;
        assert_eq!(states(&pick_and_place(false)), want);
        // A tracker that loses the cup in the hand and finds it 30 cm on: the same.
        assert_eq!(states(&pick_and_place(true)), want);
    }

    #[test]
    fn the_grasp_begins_before_the_lift_and_ends_after_the_set_down() {
        let scene = scene();
        let o = observe_contacts(&pick_and_place(false), &scene, None);
        // The last such event.
        let at = |change: ContactChange, a: &str, b: &str| {
            o.contact_events
                .iter()
                .rfind(|e| e.change == change && e.a == a && e.b == b)
                .map(|e| e.t_ns as f64 * 1e-9)
                .unwrap()
        };
        let grasp = at(ContactChange::Begin, "hand_right", "cup");
        let lift = at(ContactChange::End, "cup", "table");
        let down = at(ContactChange::Begin, "cup", "table");
        let release = at(ContactChange::End, "hand_right", "cup");
        // The hand is within reach from about 0.78 s; the cup's bottom leaves the 1.5 cm band
        // near 1.05 s and comes back into it near 1.95 s; the hand leaves after 2.2 s.
        assert!((0.6..1.0).contains(&grasp), "{grasp}");
        assert!((1.0..1.2).contains(&lift), "{lift}");
        assert!((1.8..2.05).contains(&down), "{down}");
        assert!((2.2..2.6).contains(&release), "{release}");
        assert!(o.notes.iter().any(|n| n.contains("door")), "{:?}", o.notes);
    }

    #[test]
    fn a_jittering_still_cup_is_not_carried() {
        let mut obs = pick_and_place(false);
        let cup = &mut obs.objects[0];
        // The cup never moves; the tracker jitters by up to 4 mm.
        for (i, p) in cup.poses.iter_mut().enumerate() {
            let j = 0.004 * ((i * 7919) % 13) as f64 / 12.0 - 0.002;
            p.position = [0.40 + j, 0.30 - j, 0.045 + j];
        }
        assert_eq!(states(&obs), ["{cup-table} door closed"]);
    }

    #[test]
    fn a_cup_seen_only_while_the_hand_is_away_is_carried_by_that_hand() {
        // An object tracker that loses the cup whenever the hand is within 16 cm of it (the
        // hand covers it), beyond the farthest a hand holds from: every pose left has the
        // hand away, and the hold is judged by the hand's approach to where the cup was
        // taken and where it was found again.
        let mut obs = pick_and_place(false);
        let hand: Vec<(TimeNs, DVec3)> = obs
            .right
            .iter()
            .map(|s| (s.t_ns, DVec3::from_array(s.position)))
            .collect();
        obs.objects[0].poses.retain(|p| {
            let h = hand.iter().find(|h| h.0 == p.t_ns).unwrap().1;
            (h - DVec3::from_array(p.position)).length() >= 0.16
        });
        let want = PICK_AND_PLACE;
        assert_eq!(states(&obs), want);
    }

    /// The door seen to open at 1 s and to close at 3 s.
    fn door_opened_and_closed() -> [ArticulationEvent; 2] {
        let ev = |t: f64, state: &str| ArticulationEvent {
            t_ns: crate::demo::s_to_ns(t),
            name: "door".into(),
            state: state.into(),
        };
        [ev(1.0, "open"), ev(3.0, "closed")]
    }

    #[test]
    fn a_hold_of_a_handle_reaches_the_state_change_seen_just_after_it() {
        let events = door_opened_and_closed();
        let s = crate::demo::s_to_ns;
        // Let go 0.2 s before the door reads closed: within the 0.35 s resolution.
        assert_eq!(held_through_change(&events, "door", s(2.8)), s(3.0) + 1);
        // 0.5 s before: the hand let go of an open door.
        assert_eq!(held_through_change(&events, "door", s(2.5)), s(2.5));
        // Another articulation's change is none of this hold's.
        assert_eq!(held_through_change(&events, "drawer", s(2.8)), s(2.8));
        // A change before the hold's end is already in it.
        assert_eq!(held_through_change(&events, "door", s(1.2)), s(1.2));
    }

    #[test]
    fn a_hold_of_a_handle_reaches_back_to_the_state_change_seen_just_before_it() {
        let events = door_opened_and_closed();
        let s = crate::demo::s_to_ns;
        let none = TimeNs::MIN;
        // Seen to take the handle 0.13 s after the door read open: within the 0.35 s
        // resolution, so the door opened in this hand.
        assert_eq!(held_from_change(&events, "door", s(1.13), none), s(1.0) - 1);
        // 0.5 s after: the door stood open when the hand took it.
        assert_eq!(held_from_change(&events, "door", s(1.5), none), s(1.5));
        // A change the hold before reached is that hold's.
        assert_eq!(
            held_from_change(&events, "door", s(1.13), s(1.0) + 1),
            s(1.13)
        );
        // Another articulation's change is none of this hold's.
        assert_eq!(held_from_change(&events, "drawer", s(1.13), none), s(1.13));
    }

    #[test]
    fn a_lifted_cup_is_held_until_it_stands_again_however_early_the_hand_leaves() {
        // The object tracker loses the cup from 1.8 s (still 6 cm up) until it stands at
        // 2.1 s, and the hand is seen 30 cm away from 1.8 s on: the cup did not come down
        // by itself, so the hand held it until it stood.
        let mut obs = pick_and_place(false);
        obs.objects[0]
            .poses
            .retain(|p| !(1_800_000_000..2_100_000_000).contains(&p.t_ns));
        for h in &mut obs.right {
            if h.t_ns >= 1_800_000_000 {
                h.position = [0.1, 0.3, 0.4];
            }
        }
        let o = observe_contacts(&obs, &scene(), None);
        let at = |change: ContactChange, a: &str, b: &str| {
            o.contact_events
                .iter()
                .rfind(|e| e.change == change && e.a == a && e.b == b)
                .map(|e| e.t_ns)
                .unwrap()
        };
        let down = at(ContactChange::Begin, "cup", "table");
        let release = at(ContactChange::End, "hand_right", "cup");
        assert!(down >= 2_000_000_000, "{down}");
        assert!(
            release > down,
            "let go at {release} before the cup stood at {down}"
        );
        assert_eq!(states(&obs), PICK_AND_PLACE);
    }

    #[test]
    fn a_surface_contact_glimpsed_between_two_losses_is_dropped() {
        // On the table for 10 samples, lost and found moved at 2.0 s (on the table for that
        // one sample), lost and found moved again at 2.5 s, on the table from then on.
        let s = crate::demo::s_to_ns;
        let mut times: Vec<TimeNs> = (0..10).map(|i| i * 33_333_333).collect();
        times.push(s(2.0));
        times.extend((0..10).map(|i| s(2.5) + i * 33_333_333));
        let mut found_moved = vec![false; times.len()];
        found_moved[10] = true;
        found_moved[11] = true;
        let support = ObjectSupport {
            object: "cup".into(),
            on: vec![Some("table_top".to_string()); times.len()],
            found_moved,
            centres: vec![DVec3::new(0.4, 0.3, 0.045); times.len()],
            times: times.clone(),
            sigma: 0.005,
            offset: 0.0,
        };
        let mut out = ObservedContacts::default();
        surface_contacts(&scene(), &support, &mut out);
        let got: Vec<(TimeNs, ContactChange)> = out
            .contact_events
            .iter()
            .map(|e| (e.t_ns, e.change))
            .collect();
        assert_eq!(
            got,
            [
                (0, ContactChange::Begin),
                (times[9] + 1, ContactChange::End),
                (s(2.5), ContactChange::Begin),
            ]
        );
    }
}
