//! How far a turning step turns and about which hinge: from the tracked part where the recording tracks it, else from the hand path fitted to a hinge, with the two reconciled.

use super::*;

/// A hinge or slide fitted to one section's hand path, with its residuals.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FittedArticulation {
    /// The step it belongs to.
    pub step: usize,
    /// The instruction's index.
    pub instruction: usize,
    /// The articulation turned.
    pub articulation: String,
    /// The segment whose hand path was fitted.
    pub segment: usize,
    /// Every model's fit and the BIC choice.
    pub fit: ArticulationFit,
}

/// A tracked hinge as a fitted one, with the radius of the scene's handle on the part from its
/// axis (the gripper holds the handle, not the tracked hand point); none for an articulation
/// the scene does not hinge or whose handle it does not name.
pub(super) fn tracked_fit(
    scene: &Scene,
    articulation: &str,
    h: &super::super::part_track::TrackedHinge,
) -> Option<super::super::articulation::RevoluteFit> {
    use super::super::articulation::{HingeUncertainty, Residuals, RevoluteFit, Score};
    let cfg = scene.articulation(articulation)?;
    if scene.articulation_axis(articulation)?.prismatic {
        return None;
    }
    let part = scene.articulation_link(articulation)?;
    let g = scene.articulation_grasp(articulation)?;
    let handle = scene.link_pose(&cfg.object, Some(&part))? * DVec3::from_array(g.point);
    let axis = DVec3::from_array(h.axis);
    let from_axis = |p: DVec3| {
        let off = p - DVec3::from_array(h.point);
        (off - axis * off.dot(axis)).length()
    };
    let radius = from_axis(handle);
    Some(RevoluteFit {
        axis: h.axis,
        point: h.point,
        radius,
        swept_angle: h.max_angle,
        angle_span: h.max_angle,
        uncertainty: HingeUncertainty {
            radius: 0.0,
            point: 0.0,
            axis_deg: 0.0,
        },
        residuals: Residuals {
            rms: 0.0,
            max: 0.0,
            sigma: 0.0,
            inliers: h.poses,
            outliers: vec![],
        },
        score: Score {
            params: 0,
            log_likelihood: 0.0,
            bic: 0.0,
        },
    })
}

/// The least turn (degrees) about the hinge fitted to every turn of an articulation that
/// decides the direction of one turn over its own circle fit.
pub(super) const MIN_SHARED_TURN: f64 = 2.0;

/// The angle of a turn: an opening turns by its fitted swept angle; a closing turns back by
/// what the task has opened (a closed door is the goal), or by its own swept angle when the
/// task opened nothing.
pub(super) fn turn_angle(
    opened: &std::collections::BTreeMap<String, f64>,
    articulation: &str,
    opening: bool,
    swept: f64,
) -> f64 {
    match opened.get(articulation) {
        Some(&o) if !opening && o > 0.0 => o,
        _ => swept,
    }
}

/// What turning a handle needs to know of the demonstration and of the hinges found so far.
pub(super) struct TurnContext<'a> {
    pub(super) scene: &'a Scene,
    pub(super) segments: &'a [Segment],
    pub(super) path: &'a [PathPoint],
    pub(super) descriptions: &'a [Description],
    pub(super) joint_fits:
        &'a std::collections::BTreeMap<String, super::super::articulation::RevoluteFit>,
    pub(super) tracked: &'a super::super::part_track::TrackedParts,
    pub(super) openings: &'a [PartOpening],
    pub(super) params: &'a FitParams,
}

/// The joint of a turn or a slide from the hand's path in its segment (its own fit, or the
/// hinge fitted to every turn of the articulation), whether it opened, and the fit.
pub(super) fn hand_turn(
    cx: &TurnContext,
    d: &Description,
    section: &crate::matching::MatchedSection,
    articulation: &str,
    said_opening: bool,
    opened: &std::collections::BTreeMap<String, f64>,
    notes: &mut Vec<String>,
) -> Result<(Joint, bool, ArticulationFit), ExtractError> {
    let TurnContext {
        scene,
        segments,
        path,
        descriptions,
        joint_fits,
        tracked,
        params,
        ..
    } = *cx;
    let pts = segment_points(path, &segments[d.segment]);
    if pts.len() < params.min_points.max(5) {
        return Err(ExtractError::TooShort {
            index: section.instruction,
            text: section.text.clone(),
            points: pts.len(),
            needed: params.min_points.max(5),
        });
    }
    let fit = fit_articulation(pts, params).map_err(|e| ExtractError::Degenerate {
        index: section.instruction,
        text: section.text.clone(),
        why: e.to_string(),
    })?;
    // The scene says whether the articulation turns or slides; the fit must agree.
    let hinged = scene.articulation_axis(articulation).map(|a| !a.prismatic);
    let own_hinge = fit.revolute.is_some() && fit.choice == ModelKind::Revolute;
    // A turn whose path alone looks straight (a short or shallow arc) still turns
    // about the hinge fitted to all turns of the same articulation.
    let shared = (hinged == Some(true) && !own_hinge)
        .then(|| joint_fits.get(articulation))
        .flatten()
        .and_then(|all| {
            // A hinge seen in the part's track holds whatever the hand's noisy
            // path looks like: the turn is the segment's.
            turn_on_hinge(all, d.segment, descriptions, segments, path)
                .or_else(|| {
                    tracked
                        .hinges
                        .contains_key(articulation)
                        .then(|| pts.to_vec())
                })
                .map(|on| (all, on))
        })
        .map(|(all, on)| {
            let swept = signed_turn(&on, all);
            notes.push(format!(
                "segment {}: the hand path of this turn alone fits a {} model better than a hinge; it turns by {:.1} degrees about the hinge fitted to every turn of the {articulation}",
                d.segment,
                fit.choice.name(),
                swept.abs().to_degrees()
            ));
            (all, swept)
        });
    // Which way the hand turned about the scene's hinge decides opening or closing
    // (a joint opens in its positive direction), whatever the words said: a
    // description that lost track of the door's state says "open" for a closing.
    // A short arc's own circle may be small and far off the hinge, and turn the other
    // way about it: the turn about the hinge fitted to every turn of the articulation
    // says more, where it is clear.
    let about_all = joint_fits
        .get(articulation)
        .map(|all| (all, signed_turn(pts, all)))
        .filter(|(_, swept)| swept.abs() >= MIN_SHARED_TURN.to_radians());
    // A slide the part's track shows keeps the hand path's line fit, whatever model the
    // path alone fits best (the track shows no motion in this segment, which its ends cut).
    let slide_seen = hinged == Some(false) && tracked.slides.contains_key(articulation);
    let choice = if slide_seen && fit.choice != ModelKind::Prismatic && fit.prismatic.is_some() {
        notes.push(format!(
            "segment {}: the hand path of this slide alone fits a {} model better than a line; the {articulation}'s track shows it sliding, so it slides along the line fitted to the path",
            d.segment,
            fit.choice.name()
        ));
        ModelKind::Prismatic
    } else {
        fit.choice
    };
    if hinged == Some(false) && choice != ModelKind::Prismatic {
        return Err(ExtractError::Degenerate {
            index: section.instruction,
            text: section.text.clone(),
            why: format!(
                "the {articulation} slides, but the hand path fits a {} model better than a slide",
                fit.choice.name()
            ),
        });
    }
    // The hand's motion: about the hinge (oriented the way it turned), or along the slide.
    let motion = match (&shared, &fit.revolute, &fit.prismatic) {
        (Some((all, swept)), ..) => Some(DVec3::from_array(all.axis) * swept.signum()),
        (None, Some(r), _) if own_hinge => {
            Some(about_all.map_or(DVec3::from_array(r.axis), |(all, swept)| {
                DVec3::from_array(all.axis) * swept.signum()
            }))
        }
        (None, _, Some(p)) if hinged == Some(false) => Some(DVec3::from_array(p.direction)),
        _ => None,
    };
    // The way the scene's joint opens: about its hinge, or along its slide.
    let hinge = scene
        .articulation_axis(articulation)
        .map(|a| DVec3::from_array(a.axis) * a.opening_sign());
    let opening = match (motion, hinge) {
        (Some(m), Some(h)) if m.normalize_or_zero().dot(h).abs() > 0.5 => {
            let turned_open = m.dot(h) > 0.0;
            if turned_open != said_opening {
                notes.push(format!(
                    "segment {}: described as {}, but the hand moved the {articulation} {}",
                    d.segment,
                    if said_opening { "opening" } else { "closing" },
                    if turned_open { "open" } else { "closed" }
                ));
            }
            turned_open
        }
        _ => said_opening,
    };
    let sign = if opening { 1.0 } else { -1.0 };
    if hinged == Some(true) && !own_hinge && shared.is_none() {
        let why = fit
            .candidate(ModelKind::Revolute)
            .unavailable
            .clone()
            .unwrap_or_else(|| {
                format!(
                    "the hand path fits a {} model better than a hinge",
                    fit.choice.name()
                )
            });
        return Err(ExtractError::Degenerate {
            index: section.instruction,
            text: section.text.clone(),
            why: format!("the {articulation} turns on a hinge, but {why}"),
        });
    }
    let joint = match (shared, choice, &fit.revolute, &fit.prismatic) {
        (Some((all, swept)), ..) => {
            let motion = DVec3::from_array(all.axis) * swept.signum();
            Joint::Revolute {
                axis: (motion * sign).to_array(),
                point: all.point,
                radius: all.radius,
                angle: turn_angle(opened, articulation, opening, swept.abs()),
            }
        }
        (None, ModelKind::Prismatic, _, Some(p)) => Joint::Prismatic {
            direction: (DVec3::from_array(p.direction) * sign).to_array(),
            travel: turn_angle(opened, articulation, opening, p.travel),
        },
        (None, _, Some(r), _) => {
            // The axis the hand turned about, oriented the way it turned (the
            // direction decided above), then the way the joint opens.
            let own = motion.map_or(DVec3::from_array(r.axis), |m| m.normalize_or_zero()) * sign;
            match joint_fits.get(articulation) {
                Some(all) => {
                    let a = DVec3::from_array(all.axis);
                    let a = if a.dot(own) < 0.0 { -a } else { a };
                    Joint::Revolute {
                        axis: a.to_array(),
                        point: all.point,
                        radius: all.radius,
                        angle: turn_angle(
                            opened,
                            articulation,
                            opening,
                            r.angle_span.max(r.swept_angle),
                        ),
                    }
                }
                None => Joint::Revolute {
                    axis: own.to_array(),
                    point: r.point,
                    radius: r.radius,
                    angle: turn_angle(
                        opened,
                        articulation,
                        opening,
                        r.angle_span.max(r.swept_angle),
                    ),
                },
            }
        }
        _ => {
            let why = fit
                .candidate(ModelKind::Revolute)
                .unavailable
                .clone()
                .unwrap_or_else(|| "the hand did not move".into());
            return Err(ExtractError::Degenerate {
                index: section.instruction,
                text: section.text.clone(),
                why,
            });
        }
    };
    Ok((joint, opening, fit))
}

/// Where a part's track shows a joint of the other kind than the scene's (a slide where the
/// scene hinges the part, or the reverse), what is wrong, in words.
pub fn joint_kind_conflict(
    scene: &Scene,
    parts: &super::super::part_track::TrackedParts,
) -> Option<String> {
    scene.config.articulations.iter().find_map(|a| {
        let joint = scene.articulation_axis(&a.name)?;
        let name = &a.name;
        if joint.prismatic {
            parts.hinges.get(name).map(|h| {
                format!(
                    "in the scene the {name} slides, but its track shows it turning about a hinge (by up to {:.0} degrees): the scene's joint '{}' is not the one the recording shows",
                    h.max_angle.to_degrees(),
                    a.joint
                )
            })
        } else {
            parts.slides.get(name).map(|s| {
                format!(
                    "in the scene the {name} turns on a hinge, but its track shows it sliding without turning (by up to {:.0} mm): the scene's joint '{}' is not the one the recording shows",
                    s.max_travel * 1000.0,
                    a.joint
                )
            })
        }
    })
}

/// Whether the part opened in a segment by its track, and the farthest it stood open (or the
/// nearest to closed) from the segment's start until the next action: a door swings back a
/// little when the hand lets go of it. None where the track shows no such motion.
fn tracked_motion(
    part: &PartOpening,
    d: &Description,
    descriptions: &[Description],
    segments: &[Segment],
) -> Option<(bool, f64)> {
    let seg = segments.get(d.segment)?;
    let change = part.change(seg.start_ns, seg.end_ns)?;
    if change.abs() < part.closed_max {
        return None;
    }
    let opening = change > 0.0;
    let until = descriptions
        .iter()
        .filter(|x| x.segment > d.segment && x.event.as_ref().is_some_and(Event::is_action))
        .find_map(|x| segments.get(x.segment))
        .map(|s| s.start_ns);
    let during = part.during(seg.start_ns, until.unwrap_or(TimeNs::MAX));
    let fold = if opening { f64::max } else { f64::min };
    let start = if opening {
        f64::NEG_INFINITY
    } else {
        f64::INFINITY
    };
    let reached = during.iter().map(|s| s.1).fold(start, fold);
    reached.is_finite().then_some((opening, reached.max(0.0)))
}

/// What the track of a turned part says of a turn or slide step.
pub(super) enum PartMotion {
    /// The step's joint, and whether it opens.
    Step(Joint, bool),
    /// The part moved only as far as the task has already moved it (a turn the describer saw
    /// twice, the hand lost between): the step would add nothing.
    Made,
}

/// The joint of a turn or a slide of an articulation whose part the recording tracks, by that
/// track: which way the part moved in the segment, and how far (from where the task left it
/// to the farthest open, or nearest to closed, the part stood before the next action; a
/// closing goes back by what the task opened). A turn goes about the hinge seen in the track,
/// a slide along the track's direction turned the way the scene's slide opens. None where the
/// track does not show the part move in the segment.
pub(super) fn part_step(
    cx: &TurnContext,
    articulation: &str,
    d: &Description,
    opened: &std::collections::BTreeMap<String, f64>,
) -> Option<PartMotion> {
    let part = cx
        .openings
        .iter()
        .find(|p| p.articulation == articulation)?;
    let (opening, reached) = tracked_motion(part, d, cx.descriptions, cx.segments)?;
    let before = opened.get(articulation).copied().unwrap_or(0.0);
    let amount = if opening {
        reached - before
    } else {
        turn_angle(opened, articulation, false, before - reached)
    };
    if amount <= 0.0 {
        return Some(PartMotion::Made);
    }
    let joint = if part.prismatic {
        let slide = cx.tracked.slides.get(articulation)?;
        let direction = DVec3::from_array(slide.direction);
        let opens = cx
            .scene
            .articulation_axis(articulation)
            .map_or(direction, |j| DVec3::from_array(j.axis) * j.opening_sign());
        let direction = if direction.dot(opens) < 0.0 {
            -direction
        } else {
            direction
        };
        Joint::Prismatic {
            direction: direction.to_array(),
            travel: amount,
        }
    } else {
        let hinge = cx
            .joint_fits
            .get(articulation)
            .filter(|_| cx.tracked.hinges.contains_key(articulation))?;
        Joint::Revolute {
            axis: hinge.axis,
            point: hinge.point,
            radius: hinge.radius,
            angle: amount,
        }
    };
    Some(PartMotion::Step(joint, opening))
}

/// The horizontal direction into the opening a surface lies in (a surface that is a collider
/// of its object, such as the microwave's floor), None for an open surface.
pub(super) fn inside_direction(scene: &Scene, surface: &str) -> Option<DVec3> {
    let s = scene.surface(surface)?;
    if !crate::scene::enclosed(scene, surface) {
        return None;
    }
    let p = scene.object_pose(&s.object)?;
    let mut into = p.rotation * DVec3::X;
    into.z = 0.0;
    (into.length() > 1e-6).then(|| into.normalize())
}

/// Whether a grasp's object is round about the vertical (a standing cylinder or a sphere), so
/// that it can be taken from any side.
pub(super) fn round_object(scene: &Scene, grasp: &str) -> bool {
    let Some(g) = scene.grasp(grasp) else {
        return false;
    };
    scene.object(&g.object).is_some_and(|o| {
        let r = o.config.pose.rpy;
        (o.config.cylinder.is_some() && r[0].abs() < 1e-3 && r[1].abs() < 1e-3)
            || o.config.sphere.is_some()
    })
}

/// The points of a turn that lie on a hinge's circle (within 1.5 cm), where they are most of
/// them (60 %, at least 5): the segment may also hold the last of the reach to the handle.
pub(super) fn on_circle(
    hinge: &super::super::articulation::RevoluteFit,
    pts: &[PathPoint],
) -> Option<Vec<PathPoint>> {
    let on: Vec<PathPoint> = pts
        .iter()
        .filter(|p| (hinge.distance_from_axis(p.position) - hinge.radius).abs() < 0.015)
        .copied()
        .collect();
    (on.len() >= 5 && on.len() as f64 >= 0.6 * pts.len() as f64).then_some(on)
}

/// The points of the turn in `segment` that lie on `hinge`'s circle ([`on_circle`]). Where the
/// split cut the turn short, the next or the previous segment, when it shows no action of its
/// own, may hold the rest of it.
pub(super) fn turn_on_hinge(
    hinge: &super::super::articulation::RevoluteFit,
    segment: usize,
    descriptions: &[Description],
    segments: &[Segment],
    path: &[PathPoint],
) -> Option<Vec<PathPoint>> {
    let free = |k: usize| {
        descriptions
            .iter()
            .find(|n| n.segment == k)
            .is_some_and(|n| !n.event.as_ref().is_some_and(Event::is_action))
    };
    let joined = |first: usize, last: usize| {
        let (a, b) = (segments.get(first)?, segments.get(last)?);
        let mut both = *a;
        both.end_ns = b.end_ns;
        both.end_frame = b.end_frame;
        on_circle(hinge, segment_points(path, &both))
    };
    let s = segment;
    on_circle(hinge, segment_points(path, segments.get(s)?))
        .or_else(|| free(s + 1).then(|| joined(s, s + 1)).flatten())
        .or_else(|| (s > 0 && free(s - 1)).then(|| joined(s - 1, s)).flatten())
}

/// The signed angle (rad) the path turns about a fitted hinge, from its first to its last
/// point, positive by the right-hand rule about the hinge's axis.
pub(super) fn signed_turn(
    points: &[PathPoint],
    hinge: &super::super::articulation::RevoluteFit,
) -> f64 {
    let axis = DVec3::from_array(hinge.axis).normalize();
    let centre = DVec3::from_array(hinge.point);
    let across = |p: &PathPoint| radial(DVec3::from_array(p.position), centre, axis);
    // Accumulate the turn point to point so that a path over more than half a turn keeps its
    // angle.
    let mut total = 0.0;
    for w in points.windows(2) {
        let (a, b) = (across(&w[0]), across(&w[1]));
        if a.length() < 1e-9 || b.length() < 1e-9 {
            continue;
        }
        total += turn_about(a, b, axis);
    }
    total
}
