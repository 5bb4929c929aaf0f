//! A part followed through a calibrated video by the edges on its face, one joint hypothesis at
//! a time: the model-based edge tracking of RAPiD (Harris, "Tracking with rigid models", 1992)
//! and of ViSP's moving edges, with the pose held to one joint value per frame.
//!
//! Corners on a plain face are few, and points on its straight edges slide along them as the
//! part moves (the aperture problem), so a point-to-point fit of them drifts. An edge point
//! gives one sure measurement: how far the edge lies along its normal. At the first frame, where
//! the part rests in its model's pose, the strong edges inside the face's outline (a door's
//! window, its frame, a label) are sampled and placed on the face's plane. In each later frame,
//! for each joint hypothesis ([`super::articulated`]'s: a turn about each edge of the face, a
//! slide along its normal or its sides), the joint value is the one that brings the projected
//! edge points onto the image's edges of the same polarity, found by a coarse search about the
//! last value and robust Gauss-Newton on the normal distances. The fit keeps every hypothesis,
//! the cheapest over the whole video first, with its cost, share of edge points found and
//! image motion in each frame, for the caller to tell which one the part moved by.

use super::articulated::{face_normal, hypotheses, on_plane, Joint, JointFit};
use super::depth::project_front;
use super::flow::{Gray, Region};
use super::part::{inside, Occluder, PartModel};
use super::roi::Image;
use crate::demo::Intrinsics;
use crate::geom::{quantile, Iso3};
use rapier3d::glamx::DVec3;

/// Least share of a face's edge points that must land on an edge for a frame to show the
/// part where a joint value puts it: half.
pub const MIN_FOUND_SHARE: f64 = 0.5;

/// Settings of the edge tracker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeParams {
    /// Fewest pixels between two edge points.
    pub spacing_px: f64,
    /// Most edge points sampled on the face.
    pub max_points: usize,
    /// Weakest edge sampled (grey levels per pixel, on the blurred image).
    pub min_gradient: f64,
    /// An edge point is sampled where its edge is at least this fraction of the face's 95th
    /// percentile.
    pub relative_gradient: f64,
    /// How far inside the face's outline edge points are taken (px).
    pub margin_px: f64,
    /// How far along its normal an edge point's edge is looked for (px).
    pub search_px: f64,
    /// A normal distance beyond this is an outlier (px).
    pub inlier_px: f64,
    /// Fewest edge points found on edges that a frame's value is solved from.
    pub min_points: usize,
    /// Largest change of the joint value between two frames (rad, or m for a slide).
    pub max_turn_rad: f64,
    /// The same for a slide (m).
    pub max_shift_m: f64,
    /// A hypothesis moves from its last value only where at least this share of the edge
    /// points looked for land on an edge (within the inlier bound) at the value it solves: a
    /// frame where no value finds the part (hidden, in glare, or posed as the hypothesis
    /// cannot pose it) does not carry it off.
    pub min_share: f64,
}

impl Default for EdgeParams {
    fn default() -> Self {
        EdgeParams {
            spacing_px: 6.0,
            max_points: 400,
            min_gradient: 3.0,
            relative_gradient: 0.25,
            margin_px: 3.0,
            search_px: 8.0,
            inlier_px: 2.5,
            min_points: 12,
            max_turn_rad: 6f64.to_radians(),
            max_shift_m: 0.03,
            min_share: MIN_FOUND_SHARE,
        }
    }
}

/// An edge sampled on the face: its place on the face and the direction, on the face, in which
/// the image grows brighter across it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgePoint {
    /// The point in the part's frame.
    pub local: DVec3,
    /// A unit direction on the face's plane across the edge, towards the brighter side.
    pub across: DVec3,
}

/// What one frame showed under one joint value: the normal distances of the edge points
/// found on edges, and how many were looked for.
#[derive(Clone, Debug, Default, PartialEq)]
struct Measured {
    /// (normal distance px, its derivative by the joint value) per edge point found.
    found: Vec<(f64, f64)>,
    /// Edge points in view and not hidden.
    looked: usize,
}

impl Measured {
    /// The share of the points looked for found on an edge within the inlier bound.
    fn share(&self, bound: f64) -> f64 {
        let inliers = self.found.iter().filter(|(r, _)| r.abs() < bound).count();
        inliers as f64 / self.looked.max(1) as f64
    }

    /// The mean robust cost per point looked for: the squared distance, capped at the inlier
    /// bound's square, which is also what a point whose edge was not found costs.
    fn cost(&self, bound: f64) -> f64 {
        if self.looked == 0 {
            return f64::INFINITY;
        }
        let c2 = bound * bound;
        let found: f64 = self.found.iter().map(|(r, _)| (r * r).min(c2)).sum();
        (found + (self.looked - self.found.len()) as f64 * c2) / self.looked as f64
    }
}

/// One joint hypothesis followed through the frames.
#[derive(Clone, Debug)]
struct Follow {
    joint: Joint,
    limit: f64,
    value: f64,
    values: Vec<Option<f64>>,
    costs: Vec<f64>,
    shares: Vec<f64>,
    inlier_sq: f64,
    inliers: usize,
    looked: usize,
}

/// Follows one part through a video by the edges on its face, under every joint hypothesis.
pub struct EdgeTracker {
    k: Intrinsics,
    model: PartModel,
    normal: DVec3,
    params: EdgeParams,
    points: Vec<EdgePoint>,
    follows: Vec<Follow>,
    still: Follow,
    frames: usize,
}

impl EdgeTracker {
    /// A tracker of `model` seen through a camera of intrinsics `k`; an error where the face
    /// has no area.
    pub fn new(k: Intrinsics, model: PartModel, params: EdgeParams) -> Result<EdgeTracker, String> {
        let normal = face_normal(&model.face)
            .ok_or_else(|| format!("{}: the face has no area", model.name))?;
        let follow = |joint: Joint| Follow {
            limit: match joint {
                Joint::Revolute { .. } => params.max_turn_rad,
                Joint::Prismatic { .. } => params.max_shift_m,
            },
            joint,
            value: 0.0,
            values: Vec::new(),
            costs: Vec::new(),
            shares: Vec::new(),
            inlier_sq: 0.0,
            inliers: 0,
            looked: 0,
        };
        // Each joint both ways, each kept to its own side of rest: a part turns or slides one
        // way from its closed pose, and a door seen from the front looks nearly alike turned
        // as far either way, which a follow free to cross rest would mix up.
        let follows = hypotheses(&model.face)
            .into_iter()
            .flat_map(|j| [j, reversed(j)])
            .map(follow)
            .collect();
        // The part standing still: a slide held at zero.
        let mut still = follow(Joint::Prismatic { axis: normal });
        still.limit = 0.0;
        Ok(EdgeTracker {
            k,
            model,
            normal,
            params,
            points: Vec::new(),
            follows,
            still,
            frames: 0,
        })
    }

    /// The edge points sampled on the face (none before the first frame).
    pub fn points(&self) -> &[EdgePoint] {
        &self.points
    }

    /// Frames stepped through.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Follows the part into the next frame, with what hides it there. The first frame
    /// samples the edge points.
    pub fn step(&mut self, image: &Image, occluders: &[Occluder]) {
        let gray = Gray::from_rgb(image).blurred();
        if self.frames == 0 {
            self.points = self.sample(&gray, occluders);
        }
        let view = View {
            k: &self.k,
            start: self.model.start,
            points: &self.points,
            gray: &gray,
            occluders,
            params: &self.params,
        };
        for f in self
            .follows
            .iter_mut()
            .chain(std::iter::once(&mut self.still))
        {
            view.follow(f);
        }
        self.frames += 1;
    }

    /// Every hypothesis as followed, the best (the smallest mean robust cost per edge point
    /// over the frames) first, with what standing still costs.
    pub fn fit(&self) -> EdgeFit {
        let mut hypotheses: Vec<Hypothesis> = self
            .follows
            .iter()
            .map(|f| Hypothesis {
                fit: f.joint_fit(),
                frame_costs: f.costs.clone(),
                frame_shares: f.shares.clone(),
                frame_motions: self.motions(f),
            })
            .collect();
        hypotheses.sort_by(|a, b| a.cost().total_cmp(&b.cost()));
        EdgeFit {
            hypotheses,
            still_frame_costs: self.still.costs.clone(),
            points: self.points.len(),
            search_px: self.params.search_px,
            min_share: self.params.min_share,
        }
    }

    /// How far hypothesis `f` moves the face's corners in the image in each frame, from
    /// where they are at rest: the farthest (px; none where the frame has no value).
    fn motions(&self, f: &Follow) -> Vec<f64> {
        let project = |pose: Iso3, p: DVec3| project_front(&self.k, (pose * p).to_array());
        let rest: Vec<_> = self
            .model
            .face
            .iter()
            .map(|c| project(self.model.start, *c))
            .collect();
        f.values
            .iter()
            .map(|v| {
                let Some(v) = v else { return 0.0 };
                let moved = self.model.start * f.joint.motion(*v);
                self.model
                    .face
                    .iter()
                    .zip(&rest)
                    .filter_map(|(c, a)| {
                        let (a, b) = ((*a)?, project(moved, *c)?);
                        Some((a[0] - b[0]).hypot(a[1] - b[1]))
                    })
                    .fold(0.0, f64::max)
            })
            .collect()
    }

    /// Edge points on the face at the first frame: the strongest pixels of the blurred
    /// image's gradient that are maxima across their edge, inside the face's outline and
    /// away from the hands, at least `spacing_px` apart.
    fn sample(&self, gray: &Gray, occluders: &[Occluder]) -> Vec<EdgePoint> {
        let p = &self.params;
        let Some(outline) = self
            .model
            .face
            .iter()
            .map(|c| project_front(&self.k, (self.model.start * *c).to_array()))
            .collect::<Option<Vec<_>>>()
        else {
            return Vec::new();
        };
        // A pixel's gradient needs its neighbours: the image's border rows are left out.
        let r = Region::around(&outline, gray.width, gray.height);
        let mut candidates = Vec::new();
        for y in r.y0.max(1)..r.y1.min(gray.height.saturating_sub(1)) {
            for x in r.x0.max(1)..r.x1.min(gray.width.saturating_sub(1)) {
                let px = [x as f64, y as f64];
                if !inside(&outline, px, p.margin_px) || occluders.iter().any(|o| o.covers(px)) {
                    continue;
                }
                let g = gradient(gray, px);
                let m = g[0].hypot(g[1]);
                if m < p.min_gradient {
                    continue;
                }
                let u = [g[0] / m, g[1] / m];
                let along = |s: f64| {
                    let q = gradient(gray, [px[0] + s * u[0], px[1] + s * u[1]]);
                    q[0] * u[0] + q[1] * u[1]
                };
                if m >= along(1.0) && m >= along(-1.0) {
                    candidates.push((m, px, u));
                }
            }
        }
        let mut strengths: Vec<f64> = candidates.iter().map(|c| c.0).collect();
        strengths.sort_by(f64::total_cmp);
        let top = quantile(&strengths, 0.95).unwrap_or(0.0);
        candidates.retain(|c| c.0 >= p.relative_gradient * top);
        candidates.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut kept: Vec<[f64; 2]> = Vec::new();
        let mut points = Vec::new();
        let plane = (self.model.face[0], self.normal);
        for (_, px, u) in candidates {
            if points.len() >= p.max_points {
                break;
            }
            if kept
                .iter()
                .any(|k| (k[0] - px[0]).hypot(k[1] - px[1]) < p.spacing_px)
            {
                continue;
            }
            let here = on_plane(&self.k, &self.model.start, plane, px);
            let there = on_plane(
                &self.k,
                &self.model.start,
                plane,
                [px[0] + u[0], px[1] + u[1]],
            );
            if let (Some(a), Some(b)) = (here, there) {
                let across = (b - a).normalize_or_zero();
                if across != DVec3::ZERO {
                    kept.push(px);
                    points.push(EdgePoint { local: a, across });
                }
            }
        }
        points
    }
}

/// The joint turned the other way: its values negated.
fn reversed(joint: Joint) -> Joint {
    match joint {
        Joint::Revolute { axis, point } => Joint::Revolute { axis: -axis, point },
        Joint::Prismatic { axis } => Joint::Prismatic { axis: -axis },
    }
}

/// The image's gradient at a sub-pixel place (central differences of bilinear samples).
fn gradient(gray: &Gray, p: [f64; 2]) -> [f64; 2] {
    let s = |x: f64, y: f64| gray.sample(x, y) as f64;
    [
        0.5 * (s(p[0] + 1.0, p[1]) - s(p[0] - 1.0, p[1])),
        0.5 * (s(p[0], p[1] + 1.0) - s(p[0], p[1] - 1.0)),
    ]
}

/// One frame as the edge points see it.
struct View<'a> {
    k: &'a Intrinsics,
    start: Iso3,
    points: &'a [EdgePoint],
    gray: &'a Gray,
    occluders: &'a [Occluder],
    params: &'a EdgeParams,
}

impl View<'_> {
    /// Where an edge point shows with the part at `pose` (camera frame): its pixel and its
    /// unit normal towards the brighter side.
    fn place(&self, pose: &Iso3, e: &EdgePoint) -> Option<([f64; 2], [f64; 2])> {
        let a = project_front(self.k, (*pose * e.local).to_array())?;
        let b = project_front(self.k, (*pose * (e.local + e.across * 0.002)).to_array())?;
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        (len > 0.05).then_some((a, [dx / len, dy / len]))
    }

    /// The distance along `n` from `at` to the strongest edge of the same polarity within
    /// `reach` px (the nearer preferred), to a tenth of a pixel; none where no edge is there.
    fn edge_along(&self, at: [f64; 2], n: [f64; 2], reach: f64) -> Option<f64> {
        let step = 0.5;
        let steps = (reach / step).round() as i32;
        let response = |d: f64| {
            let g = gradient(self.gray, [at[0] + d * n[0], at[1] + d * n[1]]);
            g[0] * n[0] + g[1] * n[1]
        };
        let sigma = reach.max(1.0);
        let (mut best, mut best_d, mut best_r) = (0.0, None, 0.0);
        for i in -steps..=steps {
            let d = i as f64 * step;
            let r = response(d);
            let score = r * (-0.5 * (d / sigma).powi(2)).exp();
            if r >= self.params.min_gradient && score > best {
                (best, best_d, best_r) = (score, Some(d), r);
            }
        }
        let d = best_d?;
        let (a, b) = (response(d - step), response(d + step));
        let curve = a - 2.0 * best_r + b;
        let offset = if curve < 0.0 {
            (0.5 * (a - b) / curve).clamp(-0.5, 0.5) * step
        } else {
            0.0
        };
        Some(d + offset)
    }

    /// Every edge point in view measured under the joint at value `v`, looked for within
    /// `reach` px.
    fn measure(&self, joint: &Joint, v: f64, reach: f64) -> Measured {
        let (w, h) = (self.gray.width as f64, self.gray.height as f64);
        let dv = 1e-4;
        let (pose, nudged) = (
            self.start * joint.motion(v),
            self.start * joint.motion(v + dv),
        );
        let mut m = Measured::default();
        let margin = reach + 2.0;
        for e in self.points {
            // A point put behind the camera, out of the image or onto a face seen edge-on
            // finds no edge: a joint value cannot gain by hiding the points it does not fit.
            let placed = self.place(&pose, e).filter(|(at, _)| {
                at[0] >= margin && at[1] >= margin && at[0] <= w - margin && at[1] <= h - margin
            });
            if let Some((at, _)) = placed {
                if self.occluders.iter().any(|o| o.covers(at)) {
                    continue;
                }
            }
            m.looked += 1;
            let Some((at, n)) = placed else {
                continue;
            };
            let Some(d) = self.edge_along(at, n, reach) else {
                continue;
            };
            let j = project_front(self.k, (nudged * e.local).to_array()).map_or(0.0, |b| {
                ((b[0] - at[0]) * n[0] + (b[1] - at[1]) * n[1]) / dv
            });
            m.found.push((d, j));
        }
        m
    }

    /// The joint value in this frame under hypothesis `f`, from its last value: the best of a
    /// few values about it, then robust Gauss-Newton on the normal distances.
    fn solve(&self, f: &Follow) -> Option<(f64, Measured)> {
        let p = self.params;
        let reach = p.search_px;
        let mut best: Option<(f64, f64)> = None;
        for s in [-1.0, -0.5, 0.0, 0.5, 1.0] {
            let v = (f.value + s * f.limit).max(f.floor());
            let c = self.measure(&f.joint, v, reach).cost(p.inlier_px);
            if best.is_none_or(|(bc, _)| c < bc) {
                best = Some((c, v));
            }
        }
        let (_, mut v) = best?;
        let floor = f.floor();
        for iteration in 0..5 {
            let m = self.measure(
                &f.joint,
                v,
                if iteration == 0 { reach } else { reach / 2.0 },
            );
            let (mut num, mut den) = (0.0, 0.0);
            for &(r, j) in &m.found {
                // Tukey's biweight at the inlier bound.
                let u = r / p.inlier_px;
                let w = if u.abs() < 1.0 {
                    (1.0 - u * u).powi(2)
                } else {
                    0.0
                };
                num += w * j * r;
                den += w * j * j;
            }
            if den <= 1e-12 {
                break;
            }
            let step = (num / den).clamp(-f.limit, f.limit);
            v = (v + step)
                .clamp(f.value - 2.0 * f.limit, f.value + 2.0 * f.limit)
                .max(floor);
            if step.abs() < 1e-6 {
                break;
            }
        }
        let m = self.measure(&f.joint, v, reach / 2.0);
        if m.share(p.inlier_px) < p.min_share {
            return Some((f.value, self.measure(&f.joint, f.value, reach / 2.0)));
        }
        Some((v, m))
    }

    /// Steps hypothesis `f` into this frame.
    fn follow(&self, f: &mut Follow) {
        let p = self.params;
        let solved = if f.limit > 0.0 {
            self.solve(f)
        } else {
            Some((0.0, self.measure(&f.joint, 0.0, p.search_px / 2.0)))
        };
        let m = match solved {
            Some((v, m)) if m.found.len() >= p.min_points => {
                f.value = v;
                f.values.push(Some(v));
                m
            }
            // Too few edges found: the frame has no value, and costs what the last value
            // finds in it.
            _ => {
                f.values.push(None);
                self.measure(&f.joint, f.value, p.search_px / 2.0)
            }
        };
        // A frame with every point hidden tells nothing: it costs as if none was found.
        f.costs.push(match m.looked {
            0 => p.inlier_px * p.inlier_px,
            _ => m.cost(p.inlier_px),
        });
        f.looked += m.looked;
        for &(r, _) in &m.found {
            if r.abs() < p.inlier_px {
                f.inlier_sq += r * r;
                f.inliers += 1;
            }
        }
        f.shares.push(m.share(p.inlier_px));
    }
}

impl Follow {
    /// The lowest value it may take: a tenth of a frame's largest change behind rest, room
    /// for noise about the closed pose.
    fn floor(&self) -> f64 {
        -0.1 * self.limit
    }

    /// The mean over the frames of each frame's mean cost per edge point: every frame counts
    /// alike, however many of its points were hidden.
    fn mean_cost(&self) -> f64 {
        mean_or_infinity(&self.costs)
    }

    fn joint_fit(&self) -> JointFit {
        JointFit {
            joint: self.joint,
            values: self.values.clone(),
            rms_px: (self.inlier_sq / self.inliers.max(1) as f64).sqrt(),
            inliers: self.inliers,
            sightings: self.looked,
            moving: Vec::new(),
            bic: self.mean_cost(),
        }
    }
}

/// The mean of `costs`, infinite where there are none.
fn mean_or_infinity(costs: &[f64]) -> f64 {
    if costs.is_empty() {
        f64::INFINITY
    } else {
        costs.iter().sum::<f64>() / costs.len() as f64
    }
}

impl Hypothesis {
    /// Its mean over the frames of each frame's cost per edge point (px²): every frame
    /// counts alike, however many of its points were hidden.
    pub fn cost(&self) -> f64 {
        mean_or_infinity(&self.frame_costs)
    }
}

impl EdgeFit {
    /// The mean robust cost per edge point over the frames with the part standing still
    /// throughout (px²).
    pub fn still_cost(&self) -> f64 {
        mean_or_infinity(&self.still_frame_costs)
    }

    /// Every hypothesis' joint as fitted, in order.
    pub fn fits(&self) -> Vec<JointFit> {
        self.hypotheses.iter().map(|h| h.fit.clone()).collect()
    }

    /// Every hypothesis' mean cost per edge point (px²), in order.
    pub fn costs(&self) -> Vec<f64> {
        self.hypotheses.iter().map(Hypothesis::cost).collect()
    }

    /// The same fit with only the hypotheses whose joint `keep` accepts, in the same order.
    pub fn keeping(mut self, keep: impl Fn(&JointFit) -> bool) -> EdgeFit {
        self.hypotheses.retain(|h| keep(&h.fit));
        self
    }

    /// The same fit with hypothesis `i` put first, the others after it in their order.
    pub fn with_first(mut self, i: usize) -> EdgeFit {
        if i < self.hypotheses.len() {
            self.hypotheses[..=i].rotate_right(1);
        }
        self
    }
}

/// One joint hypothesis as the edges on a part's face followed it.
#[derive(Clone, Debug, PartialEq)]
pub struct Hypothesis {
    /// Its values per frame, the root mean square normal distance of its inliers, its inliers
    /// among the edge points looked for.
    pub fit: JointFit,
    /// Its mean cost per edge point in each frame (px²).
    pub frame_costs: Vec<f64>,
    /// The share of the edge points looked for in each frame that it finds on an edge within
    /// the inlier bound.
    pub frame_shares: Vec<f64>,
    /// The farthest its value moves the face's corners from rest in the image in each frame
    /// (px).
    pub frame_motions: Vec<f64>,
}

/// What the edges on a part's face showed.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeFit {
    /// Every hypothesis followed, the cheapest ([`Hypothesis::cost`]) first.
    pub hypotheses: Vec<Hypothesis>,
    /// Each frame's cost with the part standing still (px²).
    pub still_frame_costs: Vec<f64>,
    /// Edge points sampled on the face.
    pub points: usize,
    /// How far along its normal an edge point's edge was looked for (px): a motion of the
    /// face no larger is not told from its edges shifting (glare, exposure, blur).
    pub search_px: f64,
    /// The least share of the edge points looked for in a frame that shows the part where a
    /// hypothesis puts it ([`EdgeParams::min_share`]).
    pub min_share: f64,
}
