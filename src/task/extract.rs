//! Task models from matched sections: the describer's events in each instruction's section
//! become object-centred steps (grasp, detach from a plane, carry, attach to a plane,
//! release, turn a handle about the hinge fitted to the hand path), each keeping the
//! instruction and section it came from. Robot-side via points (a safe height above each
//! pre-grasp and retreat) come from the scene's geometry, not from the demonstration.

use super::articulation::{fit_articulation, ArticulationFit, FitParams, ModelKind, PathPoint};
use super::{Action, Joint, Origin, Step, TaskModel};
use crate::demo::TimeNs;
use crate::describe::{segment_points, Description, Event};
use crate::geom::{radial, tool_rotation, turn_about, Iso3, Pose};
use crate::matching::MatchedSections;
use crate::scene::tracked::PartOpening;
use crate::scene::{half_height, surface_top, Scene};
use crate::split::Segment;
use rapier3d::glamx::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

mod turn;

pub use turn::*;

mod objects;

pub use objects::*;

/// Height of the robot's free moves between grasps (m above the table top).
pub const SAFE_Z: f64 = 0.36;
/// Distance of a pre-grasp point from the grasp point along the approach (m).
pub const PRE_GRASP: f64 = 0.08;
/// Retreat after releasing a handle (m).
pub const HANDLE_RETREAT: f64 = 0.1;
/// Retreat after putting an object inside another (m): out of the opening.
pub const INSIDE_RETREAT: f64 = 0.3;
/// Retreat after putting an object on an open surface (m).
pub const OPEN_RETREAT: f64 = 0.1;
/// Lift of detach_from_plane (m).
pub const LIFT: f64 = 0.06;
/// Longest descent of attach_to_plane (m).
pub const DESCENT: f64 = 0.08;
/// Height above its resting place at which a carried object arrives (m).
pub const CLEARANCE: f64 = 0.035;
/// How far (m) a put object's bottom clears the rim of the part it is put on, above the part.
pub const RIM_CLEARANCE: f64 = 0.025;
/// How deep past the front of an opening (the owner object's origin) the arm puts an object (m).
pub const MAX_INSIDE_DEPTH: f64 = 0.13;
/// How far to the side of an opening's middle line the arm puts an object (m): the hand is
/// wider than the object and must clear the door's edge.
pub const MAX_INSIDE_OFFSET: f64 = 0.01;
/// Distance in front of an opening from which an object is carried in (m).
pub const ENTRY: f64 = 0.3;

/// The result of extraction: the task and how its articulations were estimated.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Extracted {
    /// The task model.
    pub task: TaskModel,
    /// The articulation fits, one per turning step.
    pub fits: Vec<FittedArticulation>,
    /// Things to know: events outside every section, sections without an action.
    pub notes: Vec<String>,
}

/// Why no task model could be built.
#[derive(Debug, thiserror::Error)]
pub enum ExtractError {
    /// An instruction names an object the scene does not have.
    #[error("instruction {index} \"{text}\" names '{word}', which the scene does not have (it has {known})")]
    UnknownObject {
        /// Instruction index.
        index: usize,
        /// Instruction text.
        text: String,
        /// The word.
        word: String,
        /// The scene's objects.
        known: String,
    },
    /// A turning section has too few hand samples to fit a hinge.
    #[error("instruction {index} \"{text}\": the turning segment has {points} hand samples, too few to fit a hinge (at least {needed})")]
    TooShort {
        /// Instruction index.
        index: usize,
        /// Instruction text.
        text: String,
        /// Samples in the segment.
        points: usize,
        /// Samples needed.
        needed: usize,
    },
    /// The hinge fit is degenerate (collinear or motionless hand path).
    #[error("instruction {index} \"{text}\": no hinge can be fitted to the hand path: {why}")]
    Degenerate {
        /// Instruction index.
        index: usize,
        /// Instruction text.
        text: String,
        /// The fit's reason.
        why: String,
    },
    /// The events do not make a task (nothing to do, or a step on something not held).
    #[error("{0}")]
    Invalid(String),
    /// A part's track shows a joint of another kind than the scene's.
    #[error("{0}")]
    JointKind(String),
}

/// A move of the free hand to `position` raised to the safe height, facing `approach`.
fn via(position: DVec3, approach: DVec3) -> Step {
    let a = DVec3::new(approach.x, approach.y, 0.0);
    let a = if a.length() > 1e-6 {
        a.normalize()
    } else {
        DVec3::X
    };
    let pose = Iso3::from_parts(DVec3::new(position.x, position.y, SAFE_Z), tool_rotation(a));
    Step {
        action: Action::MoveHand,
        object: None,
        surfaces: vec![],
        target: Some(Pose::from_dpose(&pose)),
        distance: None,
        joint: None,
        origin: None,
    }
}

fn step(action: Action, object: &str, origin: &Origin) -> Step {
    Step {
        action,
        object: Some(object.to_string()),
        surfaces: vec![],
        target: None,
        distance: None,
        joint: None,
        origin: Some(origin.clone()),
    }
}

/// The task's current idea of a grasp: its point and approach in the world.
#[derive(Clone, Copy)]
struct GraspState {
    point: DVec3,
    approach: DVec3,
    /// The object's yaw (rad), for objects that are carried.
    yaw: f64,
}

/// How much farther in words (WMD) than a section's own segments a skipped action may be and
/// still stand for that section's instruction, where its own segments show no action: "shut"
/// is about as near to "reach for" as to "close" in the word vectors.
pub const IDLE_MARGIN: f64 = 0.1;

/// The matched section that a skipped segment `k` with an action stands for: one whose own
/// segments show no action (reaches, carries, nothing), next to `k` with no other section
/// between them; of those, one whose instruction is nearer in words to `k`'s description than
/// to any of its own, or at most [`IDLE_MARGIN`] farther (the nearest such), else the nearest.
fn idle_section_for<'a>(
    matched: &'a MatchedSections,
    descriptions: &[Description],
    k: usize,
) -> Option<&'a crate::matching::MatchedSection> {
    let acts = |s: &crate::matching::MatchedSection| {
        descriptions.iter().any(|d| {
            s.segments.contains(&d.segment) && d.event.as_ref().is_some_and(Event::is_action)
        })
    };
    let secs = &matched.sections;
    let mut best: Option<(&crate::matching::MatchedSection, f64, bool)> = None;
    for (i, s) in secs.iter().enumerate() {
        let (Some(&first), Some(&last)) = (s.segments.first(), s.segments.last()) else {
            continue;
        };
        if acts(s) {
            continue;
        }
        let prev_end = i
            .checked_sub(1)
            .and_then(|p| secs[p].segments.last().copied());
        let next_start = secs.get(i + 1).and_then(|n| n.segments.first().copied());
        let before = k < first && prev_end.is_none_or(|e| e < k);
        let after = k > last && next_start.is_none_or(|b| k < b);
        if !(before || after) {
            continue;
        }
        let Some(row) = matched.distances.get(s.instruction) else {
            continue;
        };
        let own = s
            .segments
            .iter()
            .filter_map(|&j| row.get(j))
            .fold(f64::INFINITY, |a, &b| a.min(b));
        let Some(&here) = row.get(k) else {
            continue;
        };
        let near = here < own + IDLE_MARGIN;
        let better = match best {
            None => true,
            Some((_, d, was_near)) => (near && !was_near) || (near == was_near && here < d),
        };
        if better {
            best = Some((s, here, near));
        }
    }
    // Nearer in words than a margin over the section's own segments, else the nearest: an
    // action the demonstration shows is not left out where an instruction beside it has none
    // (the task would lose a take or a put and not hold together).
    best.map(|(s, _, _)| s)
}

/// Builds the task model of a demonstration from its matched sections.
///
/// `descriptions` and `segments` are in segment order; `path` is the world-frame hand path.
pub fn extract(
    name: &str,
    matched: &MatchedSections,
    descriptions: &[Description],
    segments: &[Segment],
    path: &[PathPoint],
    scene: &Scene,
) -> Result<Extracted, ExtractError> {
    extract_with(
        name,
        matched,
        descriptions,
        segments,
        path,
        scene,
        (&Default::default(), &[]),
    )
}

/// Like [`extract`], with the hinges of articulations whose turning part the recording
/// tracks ([`super::part_track`]) and those parts' openings: every turn of such an
/// articulation turns about that hinge instead of the one fitted to the hand paths (see
/// `tracked_fit` for its radius), as far as the opening shows (`part_step`).
pub fn extract_with(
    name: &str,
    matched: &MatchedSections,
    descriptions: &[Description],
    segments: &[Segment],
    path: &[PathPoint],
    scene: &Scene,
    (parts, openings): (&super::part_track::TrackedParts, &[PartOpening]),
) -> Result<Extracted, ExtractError> {
    check_instruction_objects(&matched.instructions, scene)?;
    if let Some(why) = joint_kind_conflict(scene, parts) {
        return Err(ExtractError::JointKind(why));
    }
    let params = FitParams::default();
    // Every turn of the same articulation turns about the same hinge: fit all of their hand
    // paths together for the hinge line (each turn keeps its own direction and angle).
    let mut turns: std::collections::BTreeMap<String, Vec<PathPoint>> = Default::default();
    for d in descriptions {
        if let Some(Event::Open { articulation, .. } | Event::Close { articulation, .. }) = &d.event
        {
            if let Some(seg) = segments.get(d.segment) {
                // Only turns that are arcs on their own vouch for the hinge.
                let pts = segment_points(path, seg);
                let arc = fit_articulation(pts, &params)
                    .is_ok_and(|f| f.choice == ModelKind::Revolute && f.revolute.is_some());
                if arc {
                    turns
                        .entry(articulation.clone())
                        .or_default()
                        .extend_from_slice(pts);
                }
            }
        }
    }
    let mut joint_fits: std::collections::BTreeMap<String, super::articulation::RevoluteFit> =
        turns
            .iter()
            .filter_map(|(a, pts)| {
                let f = fit_articulation(pts, &params).ok()?;
                (f.choice == ModelKind::Revolute).then_some(())?;
                Some((a.clone(), f.revolute?))
            })
            .collect();
    let tracked = &parts.hinges;
    let mut tracked_notes = Vec::new();
    for (a, h) in tracked {
        if let Some(fit) = tracked_fit(scene, a, h) {
            tracked_notes.push(format!(
                "the {a} turns about the hinge seen in its track ({} poses, up to {:.0} degrees): axis [{:.3}, {:.3}, {:.3}], point [{:.3}, {:.3}, {:.3}], handle radius {:.3} m",
                h.poses,
                h.max_angle.to_degrees(),
                h.axis[0], h.axis[1], h.axis[2],
                h.point[0], h.point[1], h.point[2],
                fit.radius
            ));
            joint_fits.insert(a.clone(), fit);
        }
    }
    let mut grasps: std::collections::BTreeMap<String, GraspState> = Default::default();
    for g in &scene.config.grasps {
        let Some(link_pose) = scene.link_pose(&g.object, g.link.as_deref()) else {
            continue;
        };
        let (tool, approach) = scene.grasp_tool_pose(g, &link_pose);
        let yaw = Pose::from_dpose(&link_pose).rpy[2];
        grasps.insert(
            g.name.clone(),
            GraspState {
                point: tool.translation,
                approach,
                yaw,
            },
        );
    }
    let mut steps: Vec<Step> = Vec::new();
    let mut fits = Vec::new();
    let mut notes = tracked_notes;
    let mut held: Option<String> = None;
    // The handle the hand let go of after its last turn, where nothing has happened since,
    // and when that turn's segment ended: a next turn of it goes on holding where the
    // recording shows the hand on it in between.
    let mut turned: Option<(String, crate::demo::TimeNs)> = None;
    // How far each articulation has been opened by the task so far (rad, or m for a slide).
    let mut opened: std::collections::BTreeMap<String, f64> = Default::default();
    let turn_context = TurnContext {
        scene,
        segments,
        path,
        descriptions,
        joint_fits: &joint_fits,
        tracked: parts,
        openings,
        params: &params,
    };
    let section_of = |seg: usize| matched.sections.iter().find(|s| s.segments.contains(&seg));
    for d in descriptions {
        let Some(event) = &d.event else { continue };
        if !event.is_action() {
            // A reach or a carry: the hand moved away from what it last turned.
            turned = None;
            continue;
        }
        // An event on a segment the matching skipped, right after a matched section (a put
        // whose words were "nothing"), completes that section.
        let Some(section) = section_of(d.segment).or_else(|| {
            d.segment
                .checked_sub(1)
                .and_then(section_of)
                .inspect(|s| {
                    notes.push(format!(
                        "segment {} (\"{}\") is in no instruction's section: its {} joins instruction {} \"{}\" before it",
                        d.segment,
                        d.text,
                        match event {
                            Event::Take { .. } => "take",
                            Event::Put { .. } => "put",
                            Event::Open { .. } => "opening",
                            Event::Close { .. } => "closing",
                            Event::Reach { .. } | Event::Carry { .. } => "motion",
                        },
                        s.instruction,
                        s.text
                    ))
                })
        })
        .or_else(|| {
            idle_section_for(matched, descriptions, d.segment).inspect(|s| {
                notes.push(format!(
                    "segment {} (\"{}\") is in no instruction's section: it stands for instruction {} \"{}\" beside it, whose own segments show no action",
                    d.segment, d.text, s.instruction, s.text
                ))
            })
        }) else {
            notes.push(format!(
                "segment {} (\"{}\") is in no instruction's section: left out of the task",
                d.segment, d.text
            ));
            continue;
        };
        let origin = Origin {
            instruction: section.text.clone(),
            section: section.instruction,
            time_span_ns: [section.start_ns.max(0) as u64, section.end_ns.max(0) as u64],
        };
        let grasp_name = match event {
            Event::Take { grasp, .. }
            | Event::Put { grasp, .. }
            | Event::Open { grasp, .. }
            | Event::Close { grasp, .. }
            | Event::Reach { grasp }
            | Event::Carry { grasp } => grasp.clone(),
        };
        let (Some(g), Some(spec)) = (grasps.get(&grasp_name).copied(), scene.grasp(&grasp_name))
        else {
            return Err(ExtractError::Invalid(format!(
                "segment {}: the scene has no grasp '{grasp_name}'",
                d.segment
            )));
        };
        let pre_grasp = |steps: &mut Vec<Step>, g: &GraspState| {
            if !steps.is_empty() {
                steps.push(via(g.point - g.approach * PRE_GRASP, g.approach));
            }
        };
        match event {
            Event::Open { articulation, .. } | Event::Close { articulation, .. } => {
                let said_opening = matches!(event, Event::Open { .. });
                let seen = match part_step(&turn_context, articulation, d, &opened) {
                    Some(PartMotion::Made) => {
                        notes.push(format!(
                            "segment {}: the {articulation}'s track shows it no farther {} than the task has already turned it; no step",
                            d.segment,
                            if said_opening { "open" } else { "closed" },
                        ));
                        continue;
                    }
                    Some(PartMotion::Step(joint, opening)) => Some((joint, opening)),
                    None => None,
                };
                let by_track = seen.is_some();
                let (joint, opening, fit) = match seen {
                    Some((joint, opening)) => {
                        let pts = segment_points(path, &segments[d.segment]);
                        (joint, opening, fit_articulation(pts, &params).ok())
                    }
                    None => {
                        let (j, o, f) = hand_turn(
                            &turn_context,
                            d,
                            section,
                            articulation,
                            said_opening,
                            &opened,
                            &mut notes,
                        )?;
                        (j, o, Some(f))
                    }
                };
                let sign = if opening { 1.0 } else { -1.0 };
                if let Some(h) = &held {
                    return Err(ExtractError::Invalid(format!(
                        "instruction {} \"{}\": the hand still holds the {h} when it turns the {articulation}",
                        section.instruction, section.text
                    )));
                }
                let start = segments[d.segment].start_ns;
                let held_on = turned.as_ref().is_some_and(|(g, end)| {
                    *g == grasp_name && parts.held_throughout(&grasp_name, *end, start)
                });
                if held_on {
                    // Turned again straight after its last turn: the release and the retreat
                    // after that turn are undone, and the hand holds on.
                    steps.truncate(steps.len().saturating_sub(2));
                } else {
                    pre_grasp(&mut steps, &g);
                    steps.push(step(Action::GraspObject, &grasp_name, &origin));
                }
                let action = match (&joint, opening) {
                    (Joint::Revolute { .. }, true) => Action::OpenByRotate,
                    (Joint::Revolute { .. }, false) => Action::CloseByRotate,
                    (Joint::Prismatic { .. }, true) => Action::OpenBySlide,
                    (Joint::Prismatic { .. }, false) => Action::CloseBySlide,
                };
                let mut turn = step(action, &grasp_name, &origin);
                turn.joint = Some(joint);
                if let Some(fit) = fit {
                    fits.push(FittedArticulation {
                        step: steps.len(),
                        instruction: section.instruction,
                        articulation: articulation.clone(),
                        segment: d.segment,
                        fit,
                    });
                }
                let moved_by = match turn.joint {
                    Some(Joint::Revolute { angle, .. }) => Some(angle),
                    Some(Joint::Prismatic { travel, .. }) => Some(travel),
                    None => None,
                };
                if let Some(angle) = moved_by {
                    let o = opened.entry(articulation.clone()).or_insert(0.0);
                    *o = if opening {
                        *o + angle
                    } else {
                        (*o - angle).max(0.0)
                    };
                    if by_track {
                        let to = if matches!(turn.joint, Some(Joint::Prismatic { .. })) {
                            format!("{:.0} mm", *o * 1000.0)
                        } else {
                            format!("{:.1} degrees", o.to_degrees())
                        };
                        notes.push(format!(
                            "segment {}: the {articulation}'s track shows it {} to {to}; the step goes by that",
                            d.segment,
                            if opening { "opened" } else { "closed" },
                        ));
                    }
                }
                steps.push(turn);
                // Where the handle is now, by the fitted joint.
                let moved = match joint {
                    Joint::Revolute {
                        axis, point, angle, ..
                    } => {
                        let r = DQuat::from_axis_angle(
                            DVec3::from_array(axis).normalize(),
                            sign * angle,
                        );
                        let p = DVec3::from_array(point);
                        GraspState {
                            point: p + r * (g.point - p),
                            approach: r * g.approach,
                            yaw: g.yaw,
                        }
                    }
                    Joint::Prismatic { direction, travel } => GraspState {
                        point: g.point + DVec3::from_array(direction).normalize() * travel * sign,
                        approach: g.approach,
                        yaw: g.yaw,
                    },
                };
                grasps.insert(grasp_name.clone(), moved);
                let mut release = step(Action::ReleaseObject, &grasp_name, &origin);
                release.distance = Some(HANDLE_RETREAT);
                steps.push(release);
                steps.push(via(
                    moved.point - moved.approach * HANDLE_RETREAT,
                    moved.approach,
                ));
                turned = Some((grasp_name.clone(), segments[d.segment].end_ns));
                continue;
            }
            Event::Take { surface, .. } => {
                if let Some(h) = &held {
                    return Err(ExtractError::Invalid(format!(
                        "instruction {} \"{}\": the hand takes the {grasp_name} while it holds the {h}",
                        section.instruction, section.text
                    )));
                }
                if surface.is_empty() {
                    return Err(ExtractError::Invalid(format!(
                        "instruction {} \"{}\": the {grasp_name} rests on no surface of the scene",
                        section.instruction, section.text
                    )));
                }
                // Out of an opening (a cup in the microwave) the hand reaches in straight
                // through the opening at the object's height, and carries it straight out.
                let opening =
                    inside_direction(scene, surface).filter(|_| round_object(scene, &grasp_name));
                match opening {
                    Some(into) => {
                        let centre =
                            g.point - DQuat::from_rotation_z(g.yaw) * DVec3::from_array(spec.point);
                        let front = g.point - into * ENTRY;
                        steps.push(via(front, into));
                        let mut enter = via(front, into);
                        enter.target = Some(Pose::from_dpose(&Iso3::from_parts(
                            front,
                            tool_rotation(into),
                        )));
                        steps.push(enter);
                        let mut grasp = step(Action::GraspObject, &grasp_name, &origin);
                        grasp.target = Some(Pose::from_dpose(&Iso3::from_parts(
                            g.point,
                            tool_rotation(into),
                        )));
                        steps.push(grasp);
                        let mut detach = step(Action::DetachFromPlane, &grasp_name, &origin);
                        detach.surfaces = vec![surface.clone()];
                        detach.distance = Some(LIFT);
                        steps.push(detach);
                        let mut out = step(Action::MoveObject, &grasp_name, &origin);
                        let yaw = into.y.atan2(into.x);
                        out.target = Some(Pose::new(
                            (centre - into * ENTRY + DVec3::Z * LIFT).to_array(),
                            [0.0, 0.0, yaw],
                        ));
                        steps.push(out);
                        // Held facing the opening: that is the yaw it has from now on.
                        grasps.insert(
                            grasp_name.clone(),
                            GraspState {
                                point: g.point,
                                approach: into,
                                yaw,
                            },
                        );
                    }
                    None => {
                        pre_grasp(&mut steps, &g);
                        steps.push(step(Action::GraspObject, &grasp_name, &origin));
                        let mut detach = step(Action::DetachFromPlane, &grasp_name, &origin);
                        detach.surfaces = vec![surface.clone()];
                        detach.distance = Some(LIFT);
                        steps.push(detach);
                    }
                }
                held = Some(grasp_name.clone());
            }
            Event::Put {
                surface, position, ..
            } => {
                if held.as_deref() != Some(grasp_name.as_str()) {
                    return Err(ExtractError::Invalid(format!(
                        "instruction {} \"{}\": the {grasp_name} is put down but was not taken",
                        section.instruction, section.text
                    )));
                }
                let mut c = DVec3::from_array(*position);
                // It stands on the surface: its centre half its height above the surface's
                // top, at whatever height the track or the hand put it (a calibration's height
                // error, a rest seen while it was still being set down).
                if let (Some((top, _)), Some(half)) = (
                    surface_top(scene, surface),
                    scene
                        .grasp(&grasp_name)
                        .and_then(|g| half_height(scene, &g.object)),
                ) {
                    c.z = top.z + half;
                }
                let inside = crate::scene::enclosed(scene, surface);
                let owner = scene
                    .surface(surface)
                    .map(|s| s.object.clone())
                    .unwrap_or_default();
                let into = inside_direction(scene, surface).unwrap_or(DVec3::X);
                if inside {
                    // The arm reaches only so deep into an opening: a spot deeper than that
                    // moves out towards the opening (it stays on the same surface).
                    if let Some(p) = scene.object_pose(&owner) {
                        let side = DVec3::new(-into.y, into.x, 0.0);
                        let off = (c - p.translation).dot(side);
                        if off.abs() > MAX_INSIDE_OFFSET {
                            let shift = off - off.clamp(-MAX_INSIDE_OFFSET, MAX_INSIDE_OFFSET);
                            c -= side * shift;
                            notes.push(format!(
                                "segment {}: the {grasp_name} is put {:.0} mm nearer the middle of the {owner}'s opening than demonstrated, for the gripper's clearance",
                                d.segment,
                                shift.abs() * 1000.0
                            ));
                        }
                        let depth = (c - p.translation).dot(into);
                        if depth > MAX_INSIDE_DEPTH {
                            c -= into * (depth - MAX_INSIDE_DEPTH);
                            notes.push(format!(
                                "segment {}: the {grasp_name} is put {:.0} mm nearer the opening of the {owner} than demonstrated: the arm reaches {:.0} mm in",
                                d.segment,
                                (depth - MAX_INSIDE_DEPTH) * 1000.0,
                                MAX_INSIDE_DEPTH * 1000.0
                            ));
                        }
                    }
                }
                // Over the rim of the part that carries an open surface (a drawer's walls).
                let rise = if inside {
                    CLEARANCE
                } else {
                    CLEARANCE.max(crate::scene::rim_height(scene, surface) + RIM_CLEARANCE)
                };
                let above = c + DVec3::new(0.0, 0.0, rise);
                // Into an opening the object turns to face it (the gripper reaches straight
                // in); on an open surface it keeps the yaw it was taken with, or, when it is
                // round, turns so that the gripper reaches out from the robot's base to it (the
                // arm's most comfortable grasp).
                let yaw = if inside {
                    into.y.atan2(into.x)
                } else if round_object(scene, &grasp_name) {
                    let base = scene.robot_config.base.to_dpose().translation;

                    let a = DVec3::from_array(spec.approach);
                    (c.y - base.y).atan2(c.x - base.x) - a.y.atan2(a.x)
                } else {
                    g.yaw
                };
                let carry = |p: DVec3| {
                    let mut s = step(Action::MoveObject, &grasp_name, &origin);
                    s.target = Some(Pose::new(p.to_array(), [0.0, 0.0, yaw]));
                    s
                };
                if inside {
                    steps.push(carry(above - into * ENTRY));
                } else {
                    // Lifted as high as the put first where that is above the lift, then
                    // across: over the rim of the part it goes in (a drawer's walls).
                    let taken =
                        g.point - DQuat::from_rotation_z(g.yaw) * DVec3::from_array(spec.point);
                    let lift = steps.iter_mut().rev().find(|s| {
                        s.action == Action::DetachFromPlane
                            && s.object.as_deref() == Some(grasp_name.as_str())
                    });
                    if let Some(lift) = lift.filter(|_| above.z > taken.z + LIFT + 0.01) {
                        lift.distance = Some(above.z - taken.z);
                    }
                }
                steps.push(carry(above));
                let mut attach = step(Action::AttachToPlane, &grasp_name, &origin);
                attach.surfaces = vec![surface.clone()];
                attach.distance = Some(DESCENT);
                steps.push(attach);
                let retreat = if inside { INSIDE_RETREAT } else { OPEN_RETREAT };
                let mut release = step(Action::ReleaseObject, &grasp_name, &origin);
                release.distance = Some(retreat);
                steps.push(release);
                // The object now rests at `c`, turned to `yaw`.

                let rotation = DQuat::from_rotation_z(yaw);
                let approach = rotation * DVec3::from_array(spec.approach).normalize();
                let point = c + rotation * DVec3::from_array(spec.point);
                grasps.insert(
                    grasp_name.clone(),
                    GraspState {
                        point,
                        approach,
                        yaw,
                    },
                );
                let back = if inside { into } else { approach };
                steps.push(via(point - back * retreat, back));
                held = None;
            }
            Event::Reach { .. } | Event::Carry { .. } => {}
        }
        turned = None;
    }
    if steps.is_empty() {
        return Err(ExtractError::Invalid(
            "no section shows an action the robot can do (every segment was described as reaching, carrying or nothing)".into(),
        ));
    }
    for s in &matched.sections {
        if !steps.iter().any(|st| {
            st.origin
                .as_ref()
                .is_some_and(|o| o.section == s.instruction)
        }) {
            notes.push(format!(
                "instruction {} \"{}\" gave no step: its segments show no action",
                s.instruction, s.text
            ));
        }
    }
    let task = TaskModel {
        name: name.to_string(),
        steps,
    };
    task.check().map_err(ExtractError::Invalid)?;
    Ok(Extracted { task, fits, notes })
}
