//! What a calibrated video shows of the scene's articulated parts: each part's visible face,
//! taken from its object's model, is followed through the frames by the corners on it
//! ([`crate::track::part`]) and by the edges on it ([`crate::track::edges`]), and the poses of
//! the joint that explains them become the recording's object tracks, as an object tracker's
//! would.

use crate::demo::{Intrinsics, ObjectTrack};
use crate::geom::Iso3;
use crate::scene::Scene;
use crate::track::articulated::{face_normal, Joint, JointFit, JointParams};
use crate::track::depth::project_front;
use crate::track::edges::{EdgeFit, EdgeParams, EdgeTracker, Hypothesis};
use crate::track::part::{Occluder, PartModel, PartParams, PartTracker};
use crate::track::roi::Image;
use crate::track::TrackedFrame;
use rapier3d::glamx::DVec3;
use rapier3d::parry::query::{Ray, RayCast};
use rapier3d::parry::shape::Cuboid;

/// The face of an articulated part that a camera sees largest when every joint is at zero
/// (its image area times the share of it that no other box of the object hides), in the part
/// link's frame, and the part's pose in the camera frame; none where the part has no
/// box-shaped collision facing the camera.
pub fn part_model(
    scene: &Scene,
    articulation: &str,
    camera_to_world: &Iso3,
    k: &Intrinsics,
) -> Option<PartModel> {
    let a = scene.articulation(articulation)?;
    let link = scene.articulation_link(articulation)?;
    let model = scene.object(&a.object)?.model.as_ref()?;
    let index = model.robot.links.iter().position(|l| l.name == link)?;
    let link_world = scene.link_pose(&a.object, Some(&link))?;
    let start = camera_to_world.inverse() * link_world;
    let eye = start.inverse_transform_point(DVec3::ZERO);
    let project = |p: DVec3| project_front(k, (start * p).to_array());
    let boxes: Vec<(Iso3, Cuboid)> = object_boxes(scene, &a.object, &link_world)
        .into_iter()
        .map(|(_, pose, c)| (pose, c))
        .collect();
    let mut best: Option<(f64, Vec<DVec3>)> = None;
    for shape in &model.shapes[index] {
        let Some(cuboid) = shape.shape.as_cuboid() else {
            continue;
        };
        let half = cuboid.half_extents.as_dvec3().to_array();
        for axis in 0..3 {
            for sign in [-1.0, 1.0] {
                let face = box_face(half, axis, sign).map(|p| shape.local * p).to_vec();
                let centre = face.iter().sum::<DVec3>() / 4.0;
                let normal = shape.local.rotation * (DVec3::AXES[axis] * sign);
                if normal.dot(eye - centre) <= 0.0 {
                    continue;
                }
                let Some(pixels) = face.iter().map(|p| project(*p)).collect::<Option<Vec<_>>>()
                else {
                    continue;
                };
                let area = shoelace(&pixels) * unhidden(&face, eye, &boxes);
                if best.as_ref().is_none_or(|(b, _)| area > *b) {
                    best = Some((area, face));
                }
            }
        }
    }
    let (_, face) = best?;
    Some(PartModel {
        name: articulation.to_owned(),
        face,
        start,
    })
}

/// Every box-shaped collision of an object with its joints at zero: its link's name, and its
/// pose in the frame `frame` (world).
fn object_boxes<'a>(scene: &'a Scene, object: &str, frame: &Iso3) -> Vec<(&'a str, Iso3, Cuboid)> {
    let Some(model) = scene.object(object).and_then(|o| o.model.as_ref()) else {
        return Vec::new();
    };
    let to_frame = frame.inverse();
    let mut out = Vec::new();
    for (link, shapes) in model.robot.links.iter().zip(&model.shapes) {
        let Some(world) = scene.link_pose(object, Some(&link.name)) else {
            continue;
        };
        for shape in shapes {
            if let Some(c) = shape.shape.as_cuboid() {
                out.push((link.name.as_str(), to_frame * world * shape.local, *c));
            }
        }
    }
    out
}

/// The corners of the box `c` at `pose`, the middles of its edges and faces, and its centre:
/// a 3 x 3 x 3 grid over it (a face's edges can lie on another box's sides, its middles
/// inside them).
fn box_points(pose: &Iso3, c: &Cuboid) -> [DVec3; 27] {
    let h = c.half_extents.as_dvec3();
    std::array::from_fn(|i| {
        let step = |k: usize| ((i / 3usize.pow(k as u32)) % 3) as f64 - 1.0;
        *pose * DVec3::new(step(0) * h.x, step(1) * h.y, step(2) * h.z)
    })
}

/// An articulated part against the body of its object, to tell a joint that moves the part
/// out of the body (a door swung open, a drawer pulled) from one that moves it into it (the
/// door turned into the cavity, the drawer pushed past shut), which no closed part can do.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The part's frame in the object's frame, with every joint at zero.
    to_object: Iso3,
    /// Points over the part's boxes ([`box_points`]), in its frame.
    points: Vec<DVec3>,
    /// The least and greatest corner of the box along the object's axes that holds the
    /// object's other boxes.
    lo: DVec3,
    hi: DVec3,
    /// The axis of the body's side that the part's face looks out of, and which way it
    /// faces along it (+1 or -1).
    front: (usize, f64),
}

impl Body {
    /// The part of the scene that `model` follows (the articulation it is named after),
    /// against the rest of its object; none where either has no box-shaped collision.
    pub fn of(scene: &Scene, model: &PartModel) -> Option<Body> {
        let a = scene.articulation(&model.name)?;
        let link = scene.articulation_link(&model.name)?;
        let object = scene.link_pose(&a.object, None)?;
        let to_object = object.inverse() * scene.link_pose(&a.object, Some(&link))?;
        let boxes = object_boxes(scene, &a.object, &object);
        let (own, rest): (Vec<_>, Vec<_>) = boxes.iter().partition(|(l, _, _)| *l == link);
        let inverse = to_object.inverse();
        let points: Vec<DVec3> = own
            .iter()
            .flat_map(|(_, pose, c)| box_points(&(inverse * *pose), c))
            .collect();
        let others: Vec<DVec3> = rest
            .iter()
            .flat_map(|(_, pose, c)| box_points(pose, c))
            .collect();
        let first = *others.first()?;
        points.first()?;
        let (lo, hi) = others
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        let (face, eye) = (
            &model.face,
            model.start.inverse_transform_point(DVec3::ZERO),
        );
        let centre = face.iter().sum::<DVec3>() / face.len().max(1) as f64;
        let mut normal = face_normal(face)?;
        if normal.dot(eye - centre) < 0.0 {
            normal = -normal;
        }
        let out = to_object.rotation * normal;
        let axis = (0..3)
            .max_by(|&i, &j| out[i].abs().total_cmp(&out[j].abs()))
            .unwrap_or(0);
        Some(Body {
            to_object,
            points,
            lo,
            hi,
            front: (axis, out[axis].signum()),
        })
    }

    /// How far a point of the object's frame inside the body's box lies behind the side the
    /// part looks out of (m; zero outside the box).
    fn depth(&self, p: DVec3) -> f64 {
        if p.cmplt(self.lo).any() || p.cmpgt(self.hi).any() {
            return 0.0;
        }
        let (axis, sign) = self.front;
        if sign > 0.0 {
            self.hi[axis] - p[axis]
        } else {
            p[axis] - self.lo[axis]
        }
    }

    /// At joint value `v` of `joint` (in the part's frame), the most any point of the part's
    /// boxes has gone deeper into the body's box than it lies at rest, and the farthest any
    /// has moved (m).
    pub fn intrusion(&self, joint: &Joint, v: f64) -> (f64, f64) {
        let motion = joint.motion(v);
        self.points.iter().fold((0.0f64, 0.0f64), |(deep, far), c| {
            let (at_rest, moved) = (self.to_object * *c, self.to_object * (motion * *c));
            (
                deep.max(self.depth(moved) - self.depth(at_rest)),
                far.max(moved.distance(at_rest)),
            )
        })
    }

    /// Whether `fit` moves the part into the body: at the value farthest from rest it
    /// reaches (the other side's few degrees or millimetres are the tracker's noise), a point
    /// of the part goes deeper into the body than half the farthest any point moved (a
    /// drawer pushed in goes as deep as it moves, the free edge of a door turned inwards
    /// nearly so; a part moving out goes no deeper at all).
    pub fn entered_by(&self, fit: &JointFit) -> bool {
        let farthest = fit.values.iter().flatten().copied().fold(0.0f64, |m, v| {
            if v.abs() > m.abs() {
                v
            } else {
                m
            }
        });
        away(fit, farthest) && {
            let (deep, far) = self.intrusion(&fit.joint, farthest);
            deep > 0.5 * far
        }
    }
}

/// The share of a face's points (a 5 x 5 grid over it) that `eye` sees, no box of `boxes`
/// lying between (the face's own box, which the face bounds, never hides it).
fn unhidden(face: &[DVec3], eye: DVec3, boxes: &[(Iso3, Cuboid)]) -> f64 {
    let n = 5;
    let mut seen = 0;
    for i in 0..n {
        for j in 0..n {
            let (u, v) = ((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            let p = face[0] + (face[1] - face[0]) * u + (face[3] - face[0]) * v;
            if !boxes.iter().any(|(pose, c)| hides(pose, c, eye, p - eye)) {
                seen += 1;
            }
        }
    }
    seen as f64 / (n * n) as f64
}

/// Whether the box `c` at `pose` lies on the segment from `from` along `to`, short of 99 %
/// of its length (where the point looked at, on a box's own face, is reached).
fn hides(pose: &Iso3, c: &Cuboid, from: DVec3, to: DVec3) -> bool {
    let inv = pose.inverse();
    let ray = Ray::new((inv * from).as_vec3(), (inv.rotation * to).as_vec3());
    c.cast_local_ray(&ray, 0.99, true).is_some()
}

/// The four corners of the face of a box of half extents `half` normal to `axis` on the
/// `sign` side, in order around it.
fn box_face(half: [f64; 3], axis: usize, sign: f64) -> [DVec3; 4] {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].map(|(a, b)| {
        let mut p = [0.0; 3];
        p[axis] = sign * half[axis];
        p[u] = a * half[u];
        p[v] = b * half[v];
        DVec3::from_array(p)
    })
}

/// The area of a polygon in the image (px²).
fn shoelace(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1])
        .sum::<f64>()
        .abs()
        / 2.0
}

/// The scene's articulated parts followed through a calibrated video, frame by frame.
pub struct PartWatch {
    parts: Vec<Watched>,
}

/// One part as watched: by its corners, by its edges, and against its object's body.
struct Watched {
    corners: PartTracker,
    edges: EdgeTracker,
    body: Option<Body>,
}

impl Watched {
    /// Whether `fit` is a motion the part can make: none into its object's body.
    fn possible(&self, fit: &JointFit) -> bool {
        self.body.as_ref().is_none_or(|b| !b.entered_by(fit))
    }
}

impl PartWatch {
    /// Watches every articulated part of `scene` that a camera at `camera_to_world` with
    /// intrinsics `k` sees; an error names a part that cannot be followed.
    pub fn new(scene: &Scene, camera_to_world: &Iso3, k: Intrinsics) -> Result<PartWatch, String> {
        let mut parts = Vec::new();
        for a in &scene.config.articulations {
            let Some(model) = part_model(scene, &a.name, camera_to_world, &k) else {
                continue;
            };
            parts.push(Watched {
                body: Body::of(scene, &model),
                edges: EdgeTracker::new(k, model.clone(), EdgeParams::default())?,
                corners: PartTracker::new(k, model, PartParams::default())?,
            });
        }
        Ok(PartWatch { parts })
    }

    /// Follows the parts into the next frame, with the hands tracked in it.
    pub fn step(&mut self, frame: &TrackedFrame, image: &Image) {
        let (w, h) = (image.width as f64, image.height as f64);
        let occluders: Vec<Occluder> = frame
            .hands
            .iter()
            .flat_map(|hand| Occluder::of_hand(&hand.pixels(w, h)))
            .collect();
        for part in &mut self.parts {
            part.corners.step(frame.t, image, &occluders);
            part.edges.step(image, &occluders);
        }
    }

    /// What was followed of each part: the joint fitted to its corners
    /// ([`PartTracker::fit`]) where that explains them, else the joint its edges follow where
    /// that explains them, else neither, with why. Joints that move a part into its object's
    /// body ([`Body::entered_by`]) are left out.
    pub fn fits(&self) -> Vec<PartFit> {
        self.parts
            .iter()
            .map(|part| {
                let (t, e) = (&part.corners, &part.edges);
                let mut fits = t.fit(&JointParams::default());
                let fitted = fits.len();
                fits.retain(|f| part.possible(f));
                let corner_problem = match fits.first() {
                    None if fitted > 0 => {
                        Some("every joint fitted to its corners moves it into its object".into())
                    }
                    None => Some("no corners were followed on it".to_owned()),
                    Some(f) => fit_problem(f, t.frames()),
                };
                let edges = e.fit().keeping(|f| part.possible(f));
                let edges = explaining_first(edges, e.frames());
                let edge_problem = edge_problem(&edges, e.frames());
                let (method, fits, why) = match (&corner_problem, &edge_problem) {
                    (None, _) => (FollowedBy::Corners, fits, None),
                    (Some(_), None) => (FollowedBy::Edges, edges.fits(), None),
                    (Some(c), Some(e)) => (
                        FollowedBy::Corners,
                        fits,
                        Some(format!("by its corners, {c}; by its edges, {e}")),
                    ),
                };
                let track = fits
                    .first()
                    .filter(|_| why.is_none())
                    .map(|f| t.fitted_track(f));
                PartFit {
                    name: t.name().to_owned(),
                    start: t.start(),
                    face: t.face().to_vec(),
                    intrinsics: t.intrinsics(),
                    corners: t.history().iter().map(|f| f.seen.clone()).collect(),
                    edge_points: e.points().iter().map(|p| p.local).collect(),
                    frames: t.frames(),
                    method,
                    fits,
                    edges,
                    why,
                    track,
                }
            })
            .collect()
    }
}

/// Fewest of the frames where the part is away from rest that its joint must explain, for its
/// edges to describe it: a joint that explains some stretches of a video and loses the part in
/// others (the same hinge turned the other way explaining those) is not the part's.
pub const MIN_EXPLAINED_FRAMES: f64 = 0.8;

/// Largest cost of the edges where the part is away from rest, as a share of what standing
/// still costs in the same frames: its motion must explain the edges clearly better.
pub const MAX_EDGE_COST_SHARE: f64 = 0.75;

/// Fewest edge points a part's joint is told from.
pub const MIN_EDGE_POINTS: usize = 24;

/// A joint value farther than this from rest is away from it (rad, or m for a slide): a
/// degree, or half a centimetre.
fn away(fit: &JointFit, v: f64) -> bool {
    match fit.joint {
        Joint::Revolute { .. } => v.abs() > 1f64.to_radians(),
        Joint::Prismatic { .. } => v.abs() > 0.005,
    }
}

/// The frames where hypothesis `h` of the edges' fit moves the part away from rest: its
/// face's corners farther in the image than edges are looked for ([`EdgeFit::search_px`]),
/// a motion no shift of the edges themselves (glare, exposure) mimics.
fn moved_frames(fit: &EdgeFit, h: &Hypothesis) -> Vec<usize> {
    (0..h.frame_motions.len())
        .filter(|&j| h.frame_motions[j] > fit.search_px)
        .collect()
}

/// The share of `frames` in which hypothesis `h` finds the part where it puts it (at least
/// [`EdgeFit::min_share`] of the edge points it looks for on an edge).
fn explained_share(fit: &EdgeFit, h: &Hypothesis, frames: &[usize]) -> f64 {
    frames
        .iter()
        .filter(|&&j| h.frame_shares.get(j).is_some_and(|s| *s >= fit.min_share))
        .count() as f64
        / frames.len().max(1) as f64
}

/// Of the frames where the best joint the edges followed moves the part away from rest, how
/// many there are and the share it explains (half its edge points on an edge).
pub fn edge_explained(fit: &EdgeFit) -> (usize, f64) {
    fit.hypotheses.first().map_or((0, 0.0), |h| {
        let moved = moved_frames(fit, h);
        (moved.len(), explained_share(fit, h, &moved))
    })
}

/// How much of the part's motion hypothesis `h` explains: over the frames where it moves the
/// part, the sum of how much less its edges cost than standing still's (px² a point).
pub fn motion_gain(fit: &EdgeFit, h: &Hypothesis) -> f64 {
    moved_frames(fit, h)
        .into_iter()
        .map(|j| {
            let still = fit.still_frame_costs.get(j).copied().unwrap_or(0.0);
            still - h.frame_costs.get(j).copied().unwrap_or(still)
        })
        .sum()
}

/// The edges' fit with the hypothesis that describes the part ([`edge_problem`]) and explains
/// the most of its motion ([`motion_gain`]) first; as it was, cheapest first, where none
/// describes it. The cheapest hypothesis overall can be one that nudges the part in the many
/// frames where glare or a shadow shifts its edges; the part's joint is the one that follows
/// it through the frames where it clearly moves.
pub fn explaining_first(fit: EdgeFit, frames: usize) -> EdgeFit {
    let best = (fit.hypotheses.iter().enumerate())
        .filter(|(_, h)| hypothesis_problem(&fit, h, frames).is_none())
        .map(|(i, h)| (motion_gain(&fit, h), i))
        .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)));
    match best {
        Some((_, i)) => fit.with_first(i),
        None => fit,
    }
}

/// Why the joint the edges on a part followed does not describe it: too few edges on its
/// face, too few frames placed, or, where it moved, too many frames whose edges are not found
/// where the joint puts them, or edges no better explained than by standing still (and where
/// it never moved, too many frames unexplained by rest); none where it does.
pub fn edge_problem(fit: &EdgeFit, frames: usize) -> Option<String> {
    match fit.hypotheses.first() {
        None => Some("it has no joint hypothesis".into()),
        Some(h) => hypothesis_problem(fit, h, frames),
    }
}

/// [`edge_problem`] for hypothesis `h` of the fit.
fn hypothesis_problem(fit: &EdgeFit, h: &Hypothesis, frames: usize) -> Option<String> {
    let f = &h.fit;
    let placed = f.values.iter().flatten().count();
    if fit.points < MIN_EDGE_POINTS {
        return Some(format!(
            "{} edge points were found on its face, fewer than {MIN_EDGE_POINTS}",
            fit.points
        ));
    }
    if 2 * placed < frames {
        return Some(format!(
            "edges enough to place it were found in {placed} of {frames} frames, under half"
        ));
    }
    let moved = moved_frames(fit, h);
    if moved.is_empty() {
        let all: Vec<usize> = (0..f.values.len())
            .filter(|&j| f.values[j].is_some())
            .collect();
        let explained = explained_share(fit, h, &all);
        return (explained < MIN_EXPLAINED_FRAMES).then(|| {
            format!(
                "it never moves, and standing still explains {:.0} % of the frames (half its edge points on an edge), under {:.0} %",
                100.0 * explained,
                100.0 * MIN_EXPLAINED_FRAMES
            )
        });
    }
    let mean = |v: &[f64]| {
        moved
            .iter()
            .map(|&j| v.get(j).copied().unwrap_or(0.0))
            .sum::<f64>()
            / moved.len() as f64
    };
    let explained = explained_share(fit, h, &moved);
    let (cost, still) = (mean(&h.frame_costs), mean(&fit.still_frame_costs));
    if explained < MIN_EXPLAINED_FRAMES {
        Some(format!(
            "its best joint ({}) explains {:.0} % of the {} frames where it moves it (half its edge points on an edge), under {:.0} %: it loses the part in the others",
            f.joint.kind(),
            100.0 * explained,
            moved.len(),
            100.0 * MIN_EXPLAINED_FRAMES
        ))
    } else if cost > MAX_EDGE_COST_SHARE * still {
        Some(format!(
            "where its best joint ({}) moves it, its edges cost {cost:.2} px² a point against {still:.2} standing still: the motion explains them no better than {:.0} % of that",
            f.joint.kind(),
            100.0 * MAX_EDGE_COST_SHARE
        ))
    } else {
        None
    }
}

/// Largest root mean square reprojection error of a joint that explains the corners (px):
/// three times the bound a corner's forward-backward flow error is held to.
pub const MAX_JOINT_RMS_PX: f64 = 3.0;

/// Fewest corners moving with a part that its joint is told from: twice the corners a frame's
/// value is solved from.
pub const MIN_MOVING_CORNERS: usize = 12;

/// Why a fitted joint does not describe the part: its corners reproject too far, or too few
/// frames had corners enough to place it; none where it does.
pub fn fit_problem(fit: &JointFit, frames: usize) -> Option<String> {
    let placed = fit.values.iter().flatten().count();
    let moving = fit.moving.iter().filter(|m| **m).count();
    if moving < MIN_MOVING_CORNERS {
        Some(format!(
            "{moving} of the {} corners followed on it move with it, fewer than {MIN_MOVING_CORNERS}",
            fit.moving.len()
        ))
    } else if fit.rms_px > MAX_JOINT_RMS_PX {
        Some(format!(
            "its best joint ({}) reprojects the corners followed on it to {:.1} px, more than {MAX_JOINT_RMS_PX} px: what moved on its face is not the part alone (something seen through it, or held in front of it)",
            fit.joint.kind(),
            fit.rms_px
        ))
    } else if 2 * placed < frames {
        Some(format!(
            "corners enough to place it were followed in {placed} of {frames} frames, under half"
        ))
    } else {
        None
    }
}

/// What a part's joint was told from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FollowedBy {
    /// The corners followed on its face by optical flow.
    Corners,
    /// The edges on its face.
    Edges,
}

impl FollowedBy {
    /// "corners" or "edges".
    pub fn name(self) -> &'static str {
        match self {
            FollowedBy::Corners => "corners",
            FollowedBy::Edges => "edges",
        }
    }
}

/// What a video showed of one part.
#[derive(Clone, Debug)]
pub struct PartFit {
    /// The part (the scene's articulation).
    pub name: String,
    /// Its pose in the camera frame at the first frame.
    pub start: Iso3,
    /// Its face's corners in its frame.
    pub face: Vec<DVec3>,
    /// The camera's intrinsics.
    pub intrinsics: Intrinsics,
    /// Each corner followed on it: (frame, pixel) of its sightings.
    pub corners: Vec<Vec<(usize, [f64; 2])>>,
    /// The edge points sampled on its face, in its frame.
    pub edge_points: Vec<DVec3>,
    /// Frames in all.
    pub frames: usize,
    /// What its joint was told from.
    pub method: FollowedBy,
    /// Every joint hypothesis fitted by that method, the best first.
    pub fits: Vec<JointFit>,
    /// What its edges showed.
    pub edges: EdgeFit,
    /// Why it was left out of the demonstration, if it was.
    pub why: Option<String>,
    /// Its poses in the camera frame as the best joint moves it.
    pub track: Option<ObjectTrack>,
}

impl PartFit {
    /// The face's outline in frame `frame` as the best joint places it (px).
    pub fn outline(&self, frame: usize) -> Option<Vec<[f64; 2]>> {
        self.placed(&self.face, frame)
    }

    /// Points of the part (in its frame) in frame `frame` as the best joint places them (px).
    fn placed(&self, points: &[DVec3], frame: usize) -> Option<Vec<[f64; 2]>> {
        let pose = self.fits.first()?.pose(self.start, frame)?;
        points
            .iter()
            .map(|p| project_front(&self.intrinsics, (pose * *p).to_array()))
            .collect()
    }

    /// Why the part's track was left out of the demonstration, if it was.
    pub fn problem(&self) -> Option<String> {
        self.why.clone()
    }

    /// The best joint in the camera frame: its kind, unit axis and (revolute) a point on it,
    /// and the range of its values (rad or m).
    pub fn joint_in_camera(&self) -> Option<(&'static str, DVec3, Option<DVec3>, f64, f64)> {
        let best = self.fits.first()?;
        let r = self.start.rotation;
        let (axis, point) = match best.joint {
            Joint::Revolute { axis, point } => (r * axis, Some(self.start * point)),
            Joint::Prismatic { axis } => (r * axis, None),
        };
        let values: Vec<f64> = best.values.iter().flatten().copied().collect();
        let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Some((best.joint.kind(), axis, point, lo, hi))
    }
}

/// Draws onto `image` (frame `index` of a video) the hands tracked in it, each part's outline
/// as its fitted joint places it, and what the joint was told from: the corners followed on
/// the part (moving with it, or standing still), or its edge points where the joint places
/// them.
pub fn draw_frame(image: &mut Image, index: usize, frame: &TrackedFrame, parts: &[PartFit]) {
    use crate::track::overlay;
    let (w, h) = (image.width as f64, image.height as f64);
    for part in parts {
        if part.method == FollowedBy::Edges {
            for p in part.placed(&part.edge_points, index).unwrap_or_default() {
                overlay::disc(image, p, 1.5, overlay::MOVING);
            }
        }
        let corners: &[Vec<(usize, [f64; 2])>] = if part.method == FollowedBy::Corners {
            &part.corners
        } else {
            &[]
        };
        let moving = part
            .fits
            .first()
            .map(|f| f.moving.as_slice())
            .unwrap_or(&[]);
        for (c, seen) in corners.iter().enumerate() {
            if let Some((_, px)) = seen.iter().find(|(f, _)| *f == index) {
                let colour = if moving.get(c).copied().unwrap_or(false) {
                    overlay::MOVING
                } else {
                    overlay::STILL
                };
                overlay::disc(image, *px, 1.5, colour);
            }
        }
        if let Some(outline) = part.outline(index) {
            overlay::polygon(image, &outline, 2.0, overlay::PART);
        }
    }
    for hand in &frame.hands {
        overlay::hand(image, &hand.pixels(w, h));
    }
}

/// Writes every frame of the video at `path`, drawn over as [`draw_frame`] draws it, into
/// `dir` as `frame_00000.jpg`, ...; returns how many were written.
pub fn write_overlays(
    path: &std::path::Path,
    tracks: &crate::track::VideoTracks,
    parts: &[PartFit],
    dir: &std::path::Path,
) -> Result<usize, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    drawn(path, tracks, parts, |index, image| {
        let jpeg = crate::track::roi::encode_jpeg(image, 85)?;
        let out = dir.join(format!("frame_{index:05}.jpg"));
        crate::io::write_bytes_atomic(&out, &jpeg).map_err(|e| e.to_string())
    })
}

/// `count` frames of the video at `path` spread evenly over it, drawn over as [`draw_frame`]
/// draws them, as JPEG camera images of a demonstration.
pub fn drawn_frames(
    path: &std::path::Path,
    tracks: &crate::track::VideoTracks,
    parts: &[PartFit],
    count: usize,
) -> Result<Vec<crate::demo::RgbFrame>, String> {
    let wanted = crate::geom::spread(tracks.frames.len(), count);
    let mut out = Vec::new();
    drawn(path, tracks, parts, |index, image| {
        if wanted.contains(&index) {
            out.push(crate::demo::RgbFrame {
                t_ns: crate::demo::s_to_ns(tracks.frames[index].t),
                format: "jpeg".into(),
                data: crate::track::roi::encode_jpeg(image, 85)?,
            });
        }
        Ok(())
    })?;
    Ok(out)
}

/// Decodes the video at `path` and hands each frame that was tracked, drawn over, to `each`;
/// returns how many.
fn drawn(
    path: &std::path::Path,
    tracks: &crate::track::VideoTracks,
    parts: &[PartFit],
    mut each: impl FnMut(usize, &Image) -> Result<(), String>,
) -> Result<usize, String> {
    #[cfg(feature = "video")]
    {
        let mut reader = crate::track::video::VideoReader::open(path).map_err(|e| e.to_string())?;
        let mut index = 0;
        while let Some((_, mut image)) = reader.next_frame().map_err(|e| e.to_string())? {
            let Some(frame) = tracks.frames.get(index) else {
                break;
            };
            draw_frame(&mut image, index, frame, parts);
            each(index, &image)?;
            index += 1;
        }
        Ok(index)
    }
    #[cfg(not(feature = "video"))]
    {
        let _ = (path, tracks, parts, &mut each);
        Err("this build of lfo reads no video (build it with the video feature)".into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 0.2 m square face at x = 0 facing -x, seen from 1 m in front of it.
    fn face() -> (Vec<DVec3>, DVec3) {
        let face = box_face([0.01, 0.1, 0.1], 0, -1.0)
            .map(|p| p + DVec3::new(0.01, 0.0, 0.0))
            .to_vec();
        (face, DVec3::new(-1.0, 0.0, 0.0))
    }

    fn slab(centre: DVec3, half: DVec3) -> (Iso3, Cuboid) {
        (Iso3::from_translation(centre), Cuboid::new(half.as_vec3()))
    }

    #[test]
    fn a_face_is_seen_whole_past_its_own_box_and_not_through_another() {
        let (face, eye) = face();
        let own = slab(DVec3::new(0.01, 0.0, 0.0), DVec3::new(0.01, 0.1, 0.1));
        assert_eq!(unhidden(&face, eye, &[own]), 1.0);
        // A plate between the eye and the face hides all of it.
        let before = slab(DVec3::new(-0.3, 0.0, 0.0), DVec3::new(0.01, 0.5, 0.5));
        assert_eq!(unhidden(&face, eye, &[own, before]), 0.0);
        // One over its top (z from 0.01 up, 0.1 m before it) hides the grid's two upper rows
        // (z = 0.04 and 0.08, met at 0.9 of the way: 0.036 and 0.072), not the middle one.
        let upper = slab(DVec3::new(-0.1, 0.0, 0.07), DVec3::new(0.005, 0.2, 0.06));
        assert_eq!(unhidden(&face, eye, &[own, upper]), 15.0 / 25.0);
        // A box behind the face, or beside the line of sight, hides nothing.
        let behind = slab(DVec3::new(0.3, 0.0, 0.0), DVec3::new(0.1, 0.5, 0.5));
        let beside = slab(DVec3::new(-0.5, 0.5, 0.0), DVec3::new(0.05, 0.05, 0.05));
        assert_eq!(unhidden(&face, eye, &[own, behind, beside]), 1.0);
    }

    /// A door 0.4 wide, 0.3 tall and 0.02 thick hung on the front (x = 0) of a 0.3 m deep
    /// body, its frame at its hinge (its left edge seen from the front, y = 0.2 of the body):
    /// the door spans x -0.02..0 and y -0.4..0 of its frame.
    fn door() -> Body {
        let (pose, c) = slab(DVec3::new(-0.01, -0.2, 0.15), DVec3::new(0.01, 0.2, 0.15));
        Body {
            to_object: Iso3::from_translation(DVec3::new(0.0, 0.2, 0.0)),
            points: box_points(&pose, &c).to_vec(),
            lo: DVec3::new(0.0, -0.2, 0.0),
            hi: DVec3::new(0.3, 0.2, 0.3),
            front: (0, -1.0),
        }
    }

    fn fit(joint: Joint, most: f64) -> JointFit {
        JointFit {
            joint,
            values: vec![Some(0.0), Some(most / 2.0), Some(most), None],
            rms_px: 0.0,
            inliers: 0,
            sightings: 0,
            moving: Vec::new(),
            bic: 0.0,
        }
    }

    #[test]
    fn a_door_swung_out_is_possible_and_one_turned_into_its_body_is_not() {
        let body = door();
        // About its hinge (the door's back edge at x = 0, y = 0 of its frame, along z):
        // turning about -z swings the free edge (y = -0.4) towards -x, out of the body.
        let hinge = |z: f64| Joint::Revolute {
            axis: DVec3::new(0.0, 0.0, z),
            point: DVec3::ZERO,
        };
        let out = 30f64.to_radians();
        let (deep, far) = body.intrusion(&hinge(-1.0), out);
        assert_eq!(deep, 0.0);
        assert!(!body.entered_by(&fit(hinge(-1.0), out)));
        // Turned the other way, the free edge's back goes 0.4 sin 30° = 0.2 m behind the
        // front (its middle: its corners lie on the body's top and bottom), and its front
        // moved farthest, 2 (0.4^2 + 0.02^2)^0.5 sin 15°.
        let (deep, far_in) = body.intrusion(&hinge(1.0), out);
        assert!((deep - 0.4 * out.sin()).abs() < 1e-6, "{deep}");
        let radius = (0.4f64.powi(2) + 0.02f64.powi(2)).sqrt();
        assert!((far_in - 2.0 * radius * (out / 2.0).sin()).abs() < 1e-6);
        assert!((far - far_in).abs() < 1e-6);
        assert!(body.entered_by(&fit(hinge(1.0), out)));
        // Less than a degree either way is rest: not judged.
        assert!(!body.entered_by(&fit(hinge(1.0), 0.5f64.to_radians())));
        // A swing out with a few degrees of noise inwards is judged where it went farthest.
        let mut noisy = fit(hinge(-1.0), out);
        noisy.values.push(Some(-3f64.to_radians()));
        assert!(!body.entered_by(&noisy));
        // A slide out of the front is possible; pushed in, it goes as deep as it moves.
        let slide = |x: f64| Joint::Prismatic {
            axis: DVec3::new(x, 0.0, 0.0),
        };
        assert!(!body.entered_by(&fit(slide(-1.0), 0.1)));
        let (deep, far) = body.intrusion(&slide(1.0), 0.1);
        assert!((deep - 0.1).abs() < 1e-6 && (far - 0.1).abs() < 1e-6);
        assert!(body.entered_by(&fit(slide(1.0), 0.1)));
        // Sliding sideways past the body's side stays out of it.
        let sideways = Joint::Prismatic { axis: DVec3::Y };
        assert!(!body.entered_by(&fit(sideways, 0.1)));
    }

    /// An edges' fit of 20 frames with the part open in frames 10-19: a small slide that
    /// never moves the face 8 px (cheapest over the video: it fits the shut frames' shifted
    /// edges), and a turn that follows the opening.
    fn slide_and_turn() -> EdgeFit {
        let n = 20;
        let open = |j: usize| j >= 10;
        let hinge = Joint::Revolute {
            axis: DVec3::Z,
            point: DVec3::ZERO,
        };
        let slide = Joint::Prismatic { axis: DVec3::Z };
        let values = |most: f64| {
            (0..n)
                .map(|j| Some(if open(j) { most } else { 0.0 }))
                .collect()
        };
        let by = |open_shut: [f64; 2]| -> Vec<f64> {
            (0..n)
                .map(|j| if open(j) { open_shut[0] } else { open_shut[1] })
                .collect()
        };
        // Per frame, open and shut: its cost, its share of edge points on an edge, how far it
        // moves the face in the image.
        let hypothesis = |joint, most, cost, share, motion| Hypothesis {
            fit: JointFit {
                values: values(most),
                ..fit(joint, 0.0)
            },
            frame_costs: by(cost),
            frame_shares: by(share),
            frame_motions: by(motion),
        };
        EdgeFit {
            hypotheses: vec![
                hypothesis(slide, 0.006, [5.0, 0.5], [0.3, 0.9], [5.0, 0.0]),
                hypothesis(hinge, 0.5, [2.0, 4.0], [0.8, 0.4], [40.0, 0.0]),
            ],
            still_frame_costs: by([5.0, 4.0]),
            points: 100,
            search_px: 8.0,
            min_share: 0.5,
        }
    }

    #[test]
    fn the_joint_is_the_one_that_explains_the_parts_motion_not_the_cheapest() {
        let fit = slide_and_turn();
        let (slide, turn) = (&fit.hypotheses[0], &fit.hypotheses[1]);
        // The slide (the cheaper: 2.75 px² a point against 3) never moves the face past the
        // edge search: it must explain 80 % of all frames, and explains the 10 shut ones
        // only (50 %).
        assert_eq!(fit.costs(), [2.75, 3.0]);
        assert!(moved_frames(&fit, slide).is_empty());
        let why = hypothesis_problem(&fit, slide, 20).expect("the slide fails");
        assert!(why.contains("never moves") && why.contains("50 %"), "{why}");
        // The turn moves it in the 10 open frames, explains them all, at 2 px² against 5 for
        // standing still: it describes the part, and gains 10 x 3 = 30 px² a point.
        assert_eq!(moved_frames(&fit, turn), (10..20).collect::<Vec<_>>());
        assert_eq!(hypothesis_problem(&fit, turn, 20), None);
        assert!((motion_gain(&fit, turn) - 30.0).abs() < 1e-12);
        let chosen = explaining_first(fit.clone(), 20);
        assert!(matches!(
            chosen.hypotheses[0].fit.joint,
            Joint::Revolute { .. }
        ));
        assert_eq!(chosen.costs(), [3.0, 2.75]);
        assert_eq!(chosen.hypotheses[0].frame_motions[15], 40.0);
        // Where none describes the part, the cheapest stays first.
        let mut none = fit;
        none.hypotheses[1].frame_shares = vec![0.1; 20];
        assert_eq!(explaining_first(none, 20).costs(), [2.75, 3.0]);
    }
}
