//! A part's joint fitted to the corners followed on it through a video: one axis for the whole
//! video and one joint value per frame, chosen to reproject the corners best. A free pose per
//! frame leaves a plane's turn about an axis in the image plane nearly unobserved (a door seen
//! from the front looks the same turned towards or away from the camera); one axis shared by
//! every frame, with the values searched over their whole range in each frame, does not.
//!
//! The hypotheses: a revolute joint about each edge of the part's face (a door turns about
//! one of its edges) and a prismatic joint along the face's normal or either edge direction
//! (a drawer slides out of its front). Each is refined in full (the axis moves away from the
//! edge where the corners say so) by alternating Gauss-Newton on the axis and on the values,
//! with outliers trimmed, and the one with the smallest BIC is chosen.
//!
//! Not every corner found on the part's face in the image is on the part: what is seen
//! through a door's window, or beside a part whose model is larger than the real one, stands
//! still. Each corner is therefore taken as moving with the part or as standing still (the
//! camera does not move), whichever explains its whole track better, and the joint is fitted
//! to the corners moving with the part.

use super::depth::project_front;
use crate::demo::Intrinsics;
use crate::geom::{upper_median, Iso3};
use rapier3d::glamx::{DQuat, DVec3};

/// A corner followed on the part: where it showed in the frames it was seen in (the fit
/// places it on the part from its first sighting).
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureTrack {
    /// (frame index, pixel) where it was seen.
    pub seen: Vec<(usize, [f64; 2])>,
}

/// The kind and axis of a fitted joint, in the part's frame at the first frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Joint {
    /// Turning about `axis` (unit) through `point`.
    Revolute {
        /// Unit direction.
        axis: DVec3,
        /// A point on the axis.
        point: DVec3,
    },
    /// Sliding along `axis` (unit).
    Prismatic {
        /// Unit direction.
        axis: DVec3,
    },
}

impl Joint {
    /// The motion of the part's frame at joint value `v` (rad or m).
    pub fn motion(&self, v: f64) -> Iso3 {
        match *self {
            Joint::Revolute { axis, point } => {
                let r = DQuat::from_axis_angle(axis, v);
                Iso3::from_parts(point - r * point, r)
            }
            Joint::Prismatic { axis } => Iso3::from_translation(axis * v),
        }
    }

    /// "revolute" or "prismatic".
    pub fn kind(&self) -> &'static str {
        match self {
            Joint::Revolute { .. } => "revolute",
            Joint::Prismatic { .. } => "prismatic",
        }
    }

    fn axis(&self) -> DVec3 {
        match *self {
            Joint::Revolute { axis, .. } | Joint::Prismatic { axis } => axis,
        }
    }

    fn params(&self) -> usize {
        match self {
            Joint::Revolute { .. } => 4,
            Joint::Prismatic { .. } => 2,
        }
    }

    /// The joint with its axis turned by the small rotation `(a, b)` about two directions
    /// normal to it, and (revolute) its point moved by `(c, d)` along them.
    fn perturbed(&self, d: &[f64]) -> Joint {
        let u = self.axis();
        let e1 = u.any_orthonormal_vector();
        let e2 = u.cross(e1);
        let turn = DQuat::from_scaled_axis(e1 * d[0] + e2 * d[1]);
        match *self {
            Joint::Revolute { axis, point } => Joint::Revolute {
                axis: (turn * axis).normalize(),
                point: point + e1 * d[2] + e2 * d[3],
            },
            Joint::Prismatic { axis } => Joint::Prismatic {
                axis: (turn * axis).normalize(),
            },
        }
    }
}

/// A joint fitted to the corners.
#[derive(Clone, Debug, PartialEq)]
pub struct JointFit {
    /// The joint.
    pub joint: Joint,
    /// The joint value in each frame (rad or m from the first frame's pose); none where too
    /// few corners were seen.
    pub values: Vec<Option<f64>>,
    /// Root mean square reprojection error of the inliers (px).
    pub rms_px: f64,
    /// Corner sightings within the outlier bound.
    pub inliers: usize,
    /// Sightings of the corners moving with the part.
    pub sightings: usize,
    /// Per corner (in the order given): whether it moves with the part; the others stood
    /// still (what is seen through the part or beside it).
    pub moving: Vec<bool>,
    /// The Bayesian information criterion (smaller is better).
    pub bic: f64,
}

impl JointFit {
    /// The part's pose in the camera frame at frame `frame`, from its pose at rest `start`;
    /// none where the frame has no value.
    pub fn pose(&self, start: Iso3, frame: usize) -> Option<Iso3> {
        Some(
            start
                * self
                    .joint
                    .motion(self.values.get(frame).copied().flatten()?),
        )
    }
}

/// Settings of the joint fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointParams {
    /// Fewest corners a frame's value is solved from.
    pub min_points: usize,
    /// Largest turn searched (rad, either way).
    pub max_angle: f64,
    /// Largest slide searched (m, either way).
    pub max_travel: f64,
    /// Steps of the search over each frame's value.
    pub search_steps: usize,
    /// Smallest outlier bound (px); the bound is three robust standard deviations where
    /// those are larger.
    pub min_outlier_px: f64,
    /// Rounds of alternating refinement.
    pub rounds: usize,
}

impl Default for JointParams {
    fn default() -> Self {
        JointParams {
            min_points: 6,
            max_angle: 1.9,
            max_travel: 0.6,
            search_steps: 120,
            min_outlier_px: 2.0,
            rounds: 20,
        }
    }
}

/// What the fit works on.
struct Problem<'a> {
    k: &'a Intrinsics,
    start: Iso3,
    /// A point of the face and its normal, in the part's frame.
    plane: (DVec3, DVec3),
    /// Per frame: (corner, pixel).
    sightings: Vec<Vec<(usize, [f64; 2])>>,
    /// Per corner: (frame, pixel) of each sighting.
    tracks: Vec<Vec<(usize, [f64; 2])>>,
    /// Per corner: whether it moves with the part (else it stands still: something seen
    /// through the part or beside it), from [`Problem::assign`].
    member: Vec<bool>,
    /// Per corner: its place on the part, from [`Problem::place`].
    locals: Vec<Option<DVec3>>,
    /// Per frame: (the place on the part, pixel) of the corners moving with it.
    frames: Vec<Vec<(DVec3, [f64; 2])>>,
}

impl Problem<'_> {
    /// Puts each corner where its first sighting meets the face as `joint` at `values`
    /// places it: a corner first seen with the part moved is placed by that motion.
    fn place(&mut self, joint: &Joint, values: &[Option<f64>]) {
        let locals: Vec<Option<DVec3>> = self
            .tracks
            .iter()
            .map(|track| {
                let (f, px) = track[0];
                let pose = self.start * joint.motion(values.get(f).copied().flatten()?);
                on_plane(self.k, &pose, self.plane, px)
            })
            .collect();
        self.frames = self
            .sightings
            .iter()
            .map(|obs| {
                obs.iter()
                    .filter(|(c, _)| self.member[*c])
                    .filter_map(|&(c, px)| Some((locals[c]?, px)))
                    .collect()
            })
            .collect();
        self.locals = locals;
    }

    /// Each corner's trimmed squared error moving with the part (as placed) and standing
    /// still where it was first seen (the camera does not move).
    fn feature_costs(&self, joint: &Joint, values: &[Option<f64>], bound: f64) -> Vec<(f64, f64)> {
        let poses: Vec<Option<Iso3>> = values
            .iter()
            .map(|v| Some(self.pose(joint, (*v)?)))
            .collect();
        self.tracks
            .iter()
            .zip(&self.locals)
            .map(|(track, local)| {
                let first = track[0];
                let (mut moving, mut still) = (0.0, 0.0);
                for &(f, px) in track {
                    // A frame the joint does not place leaves the corner unexplained there.
                    let e = match (poses[f], local) {
                        (Some(pose), Some(l)) => self.error(&pose, *l, px),
                        _ => bound,
                    };
                    moving += e.min(bound).powi(2);
                    let d = (px[0] - first.1[0]).hypot(px[1] - first.1[1]);
                    still += d.min(bound).powi(2);
                }
                (moving, still)
            })
            .collect()
    }

    /// Takes as moving with the part the corners it explains at least as well as standing
    /// still; returns the cost of every corner under the better of the two.
    fn assign(&mut self, joint: &Joint, values: &[Option<f64>], bound: f64) -> f64 {
        let costs = self.feature_costs(joint, values, bound);
        self.member = costs.iter().map(|(m, s)| m <= s).collect();
        costs.iter().map(|(m, s)| m.min(*s)).sum()
    }

    /// The pixel distance between where `pose` (the part in the camera frame) shows `local`
    /// and `pixel`.
    fn error(&self, pose: &Iso3, local: DVec3, pixel: [f64; 2]) -> f64 {
        match project_front(self.k, (*pose * local).to_array()) {
            Some(q) => (q[0] - pixel[0]).hypot(q[1] - pixel[1]),
            None => 1e6,
        }
    }

    /// The part's pose in the camera frame at joint value `v`.
    fn pose(&self, joint: &Joint, v: f64) -> Iso3 {
        self.start * joint.motion(v)
    }

    /// The trimmed squared error of frame `f` at value `v`.
    fn frame_cost(&self, joint: &Joint, f: usize, v: f64, bound: f64) -> f64 {
        let pose = self.pose(joint, v);
        self.frames[f]
            .iter()
            .map(|(l, p)| self.error(&pose, *l, *p).min(bound).powi(2))
            .sum()
    }

    /// The best value of frame `f`: a search over the range, then golden-section refinement.
    fn search(&self, joint: &Joint, f: usize, range: f64, steps: usize, bound: f64) -> f64 {
        let steps = steps.max(1);
        let step = 2.0 * range / steps as f64;
        let mut best = (f64::INFINITY, 0.0);
        for i in 0..=steps {
            let v = -range + i as f64 * step;
            let c = self.frame_cost(joint, f, v, bound);
            if c < best.0 {
                best = (c, v);
            }
        }
        self.refine(joint, f, best.1, step, bound)
    }

    /// Golden-section search for frame `f`'s value within `half` of `v`.
    fn refine(&self, joint: &Joint, f: usize, v: f64, half: f64, bound: f64) -> f64 {
        let g = 0.5 * (5f64.sqrt() - 1.0);
        let cost = |x: f64| self.frame_cost(joint, f, x, bound);
        let (mut a, mut b) = (v - half, v + half);
        let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
        let (mut c1, mut c2) = (cost(x1), cost(x2));
        for _ in 0..20 {
            if c1 < c2 {
                (b, x2, c2) = (x2, x1, c1);
                x1 = b - g * (b - a);
                c1 = cost(x1);
            } else {
                (a, x1, c1) = (x1, x2, c2);
                x2 = a + g * (b - a);
                c2 = cost(x2);
            }
        }
        0.5 * (a + b)
    }

    /// Every sighting's error.
    fn errors(&self, joint: &Joint, values: &[Option<f64>]) -> Vec<f64> {
        let mut out = Vec::new();
        for (f, obs) in self.frames.iter().enumerate() {
            if let Some(v) = values[f] {
                let pose = self.pose(joint, v);
                out.extend(obs.iter().map(|(l, p)| self.error(&pose, *l, *p)));
            }
        }
        out
    }

    /// The trimmed cost over every frame.
    fn cost(&self, joint: &Joint, values: &[Option<f64>], bound: f64) -> f64 {
        self.errors(joint, values)
            .iter()
            .map(|e| e.min(bound).powi(2))
            .sum()
    }

    /// Gauss-Newton-like steps on the axis (a numeric gradient and a line search on the
    /// trimmed cost), the values held.
    fn refine_axis(&self, joint: Joint, values: &[Option<f64>], bound: f64) -> Joint {
        let n = joint.params();
        let mut joint = joint;
        let mut cost = self.cost(&joint, values, bound);
        for _ in 0..4 {
            // Residual vector and its Jacobian, inliers only.
            let res = |j: &Joint| -> Vec<f64> {
                self.errors(j, values)
                    .into_iter()
                    .map(|e| if e <= bound { e } else { 0.0 })
                    .collect()
            };
            let r0 = res(&joint);
            let h = 1e-6;
            let cols: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    let mut d = [0.0; 4];
                    d[i] = h;
                    res(&joint.perturbed(&d))
                        .iter()
                        .zip(&r0)
                        .map(|(a, b)| (a - b) / h)
                        .collect()
                })
                .collect();
            let mut jtj = rapier3d::na::DMatrix::<f64>::zeros(n, n);
            let mut jtr = rapier3d::na::DVector::<f64>::zeros(n);
            for a in 0..n {
                for b in 0..n {
                    jtj[(a, b)] = cols[a].iter().zip(&cols[b]).map(|(x, y)| x * y).sum();
                }
                jtr[a] = cols[a].iter().zip(&r0).map(|(x, y)| x * y).sum();
            }
            for a in 0..n {
                jtj[(a, a)] += 1e-9 + 1e-6 * jtj[(a, a)];
            }
            let Some(step) = jtj.lu().solve(&jtr) else {
                break;
            };
            let mut d = [0.0; 4];
            for i in 0..n {
                d[i] = -step[i];
            }
            let mut improved = false;
            for scale in [1.0, 0.5, 0.25, 0.1] {
                let ds: Vec<f64> = d.iter().map(|x| x * scale).collect();
                let candidate = joint.perturbed(&ds);
                let c = self.cost(&candidate, values, bound);
                if c < cost {
                    (joint, cost, improved) = (candidate, c, true);
                    break;
                }
            }
            if !improved {
                break;
            }
        }
        joint
    }
}

/// The robust standard deviation of errors (1.4826 times their median).
pub(super) fn robust_sigma(errors: &[f64]) -> f64 {
    let e: Vec<f64> = errors.iter().copied().filter(|v| v.is_finite()).collect();
    if e.is_empty() {
        return f64::INFINITY;
    }
    1.4826 * upper_median(e)
}

/// Fits one joint hypothesis from its first axis.
fn fit_one(problem: &mut Problem, first: Joint, p: &JointParams) -> JointFit {
    let range = match first {
        Joint::Revolute { .. } => p.max_angle,
        Joint::Prismatic { .. } => p.max_travel,
    };
    let mut joint = first;
    let mut bound = 4.0 * p.min_outlier_px;
    // Every corner on the part, and the part at rest, until the fit says otherwise.
    problem.member = vec![true; problem.tracks.len()];
    problem.place(&joint, &vec![Some(0.0); problem.sightings.len()]);
    let mut values: Vec<Option<f64>> = (0..problem.frames.len())
        .map(|f| {
            (problem.frames[f].len() >= p.min_points)
                .then(|| problem.search(&joint, f, range, p.search_steps, bound))
        })
        .collect();
    for round in 0..p.rounds {
        problem.place(&joint, &values);
        if round == 1 {
            // The corners first seen with the part moved are placed now: search again.
            for (f, v) in values.iter_mut().enumerate() {
                if v.is_some() {
                    *v = Some(problem.search(&joint, f, range, p.search_steps, bound));
                }
            }
        }
        let sigma = robust_sigma(&problem.errors(&joint, &values));
        bound = (3.0 * sigma).max(p.min_outlier_px);
        joint = problem.refine_axis(joint, &values, bound);
        let step = 2.0 * range / p.search_steps.max(1) as f64;
        for (f, v) in values.iter_mut().enumerate() {
            if let Some(v) = v {
                *v = problem.refine(&joint, f, *v, step, bound);
            }
        }
        problem.place(&joint, &values);
        problem.assign(&joint, &values, bound);
        problem.place(&joint, &values);
        // A frame is valued only while enough corners moving with the part were seen in it.
        for (f, v) in values.iter_mut().enumerate() {
            let enough = problem.frames[f].len() >= p.min_points;
            match (enough, &v) {
                (false, Some(_)) => *v = None,
                (true, None) => *v = Some(problem.search(&joint, f, range, p.search_steps, bound)),
                _ => {}
            }
        }
    }
    problem.place(&joint, &values);
    let errors = problem.errors(&joint, &values);
    let inliers: Vec<f64> = errors.iter().copied().filter(|e| *e <= bound).collect();
    let rms = (inliers.iter().map(|e| e * e).sum::<f64>() / inliers.len().max(1) as f64).sqrt();
    JointFit {
        joint,
        values,
        rms_px: rms,
        inliers: inliers.len(),
        sightings: errors.len(),
        moving: problem.member.clone(),
        bic: f64::NAN,
    }
}

/// The unit normal of a polygon (Newell's method); none for a degenerate one.
pub fn face_normal(face: &[DVec3]) -> Option<DVec3> {
    let mut n = DVec3::ZERO;
    for (i, a) in face.iter().enumerate() {
        let b = face[(i + 1) % face.len()];
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    (n.length() > 1e-9 && n.is_finite()).then(|| n.normalize())
}

/// Where the ray of `pixel` meets the plane `(point, normal)` of a part (in its frame) posed
/// at `pose` in the camera frame, in the part's frame; none where it runs along the plane or
/// meets it behind the camera.
pub fn on_plane(
    k: &Intrinsics,
    pose: &Iso3,
    (point, normal): (DVec3, DVec3),
    pixel: [f64; 2],
) -> Option<DVec3> {
    let ray = DVec3::new((pixel[0] - k.cx) / k.fx, (pixel[1] - k.cy) / k.fy, 1.0);
    let (o, n) = (*pose * point, pose.rotation * normal);
    let denom = ray.dot(n);
    let s = o.dot(n) / denom;
    (denom.abs() > 1e-6 && s > 0.0).then(|| pose.inverse_transform_point(ray * s))
}

/// The first axes tried for a part whose face has corners `face` (in the part's frame).
pub(crate) fn hypotheses(face: &[DVec3]) -> Vec<Joint> {
    let n = face.len();
    let mut out = Vec::new();
    for i in 0..n {
        let (a, b) = (face[i], face[(i + 1) % n]);
        let axis = (b - a).normalize_or_zero();
        if axis != DVec3::ZERO {
            out.push(Joint::Revolute { axis, point: a });
        }
    }
    if let Some(normal) = face_normal(face) {
        out.push(Joint::Prismatic { axis: normal });
    }
    for i in 0..n.min(2) {
        let axis = (face[(i + 1) % n] - face[i]).normalize_or_zero();
        if axis != DVec3::ZERO {
            out.push(Joint::Prismatic { axis });
        }
    }
    out
}

/// Every hypothesis fitted, the best (smallest BIC) first. The BIC takes the trimmed
/// squared errors over the best fit's robust noise, plus the axis' parameters times the log
/// of the sightings (the per-frame values count alike in every hypothesis).
pub fn fit_joint(
    k: &Intrinsics,
    start: Iso3,
    face: &[DVec3],
    features: &[FeatureTrack],
    frames: usize,
    p: &JointParams,
) -> Vec<JointFit> {
    let mut sightings = vec![Vec::new(); frames];
    let mut tracks: Vec<Vec<(usize, [f64; 2])>> = Vec::new();
    let mut kept = Vec::new();
    for (index, f) in features.iter().enumerate() {
        let seen: Vec<(usize, [f64; 2])> =
            f.seen.iter().copied().filter(|s| s.0 < frames).collect();
        if seen.is_empty() {
            continue;
        }
        for &(i, px) in &seen {
            sightings[i].push((tracks.len(), px));
        }
        tracks.push(seen);
        kept.push(index);
    }
    let normal = face_normal(face).unwrap_or(DVec3::ZERO);
    let mut problem = Problem {
        k,
        start,
        plane: (face.first().copied().unwrap_or(DVec3::ZERO), normal),
        member: vec![true; tracks.len()],
        locals: vec![None; tracks.len()],
        sightings,
        tracks,
        frames: Vec::new(),
    };
    let mut fits: Vec<JointFit> = hypotheses(face)
        .into_iter()
        .map(|h| fit_one(&mut problem, h, p))
        .collect();
    let sigma = fits
        .iter()
        .map(|f| f.rms_px)
        .fold(f64::INFINITY, f64::min)
        .max(0.1);
    for f in &mut fits {
        let bound = 3.0 * sigma;
        problem.member = f.moving.clone();
        problem.place(&f.joint, &f.values);
        let cost = problem.assign(&f.joint, &f.values, bound) / (sigma * sigma);
        f.bic = cost + f.joint.params() as f64 * (f.sightings.max(1) as f64).ln();
    }
    fits.sort_by(|a, b| a.bic.total_cmp(&b.bic));
    // The corners never seen were left out of the fit: they move with nothing.
    for f in &mut fits {
        let mut moving = vec![false; features.len()];
        for (m, &index) in f.moving.iter().zip(&kept) {
            moving[index] = *m;
        }
        f.moving = moving;
    }
    fits
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every hypothesis fitted to corners on a 0.36 x 0.28 m door face seen from 0.8 m,
    /// moved by `joint` through `values`, projected exactly and then moved by up to `noise`
    /// pixels (deterministic).
    fn fitted(joint: Joint, values: &[f64], noise: f64) -> Vec<JointFit> {
        let k = Intrinsics::from_fov(640, 480, 60.0);
        // Part frame: x out of the face (towards the camera), y along it, z up. The camera
        // looks along -x at the face, a little from the side.
        let face = vec![
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(0.0, 0.36, 0.0),
            DVec3::new(0.0, 0.36, 0.28),
            DVec3::new(0.0, 0.0, 0.28),
        ];
        let eye = DVec3::new(0.8, 0.25, 0.3);
        let z = (DVec3::new(0.0, 0.18, 0.14) - eye).normalize();
        let x = z.cross(DVec3::Z).normalize();
        let rot = DQuat::from_mat3(&rapier3d::glamx::DMat3::from_cols(x, z.cross(x), z));
        let start = Iso3::from_parts(eye, rot).inverse();
        let mut features = Vec::new();
        for i in 0..6 {
            for j in 0..5 {
                let local = DVec3::new(0.0, 0.03 + 0.06 * i as f64, 0.02 + 0.06 * j as f64);
                let seen = values
                    .iter()
                    .enumerate()
                    .map(|(f, &v)| {
                        let c = start * (joint.motion(v) * local);
                        (f, crate::track::depth::project(&k, c.to_array()))
                    })
                    .collect();
                features.push(FeatureTrack { seen });
            }
        }
        for (n, f) in features.iter_mut().enumerate() {
            for (m, s) in f.seen.iter_mut().enumerate() {
                s.1[0] += noise * ((n * 7 + m * 13) as f64).sin();
                s.1[1] += noise * ((n * 11 + m * 5) as f64).cos();
            }
        }
        fit_joint(
            &k,
            start,
            &face,
            &features,
            values.len(),
            &JointParams::default(),
        )
    }

    #[test]
    fn a_door_turning_about_its_left_edge_is_fitted_as_revolute_about_it() {
        // The hinge 1 cm off the face's edge, turning out towards the camera (+x).
        let joint = Joint::Revolute {
            axis: DVec3::new(0.0, 0.0, -1.0),
            point: DVec3::new(-0.01, 0.36, 0.0),
        };
        let values: Vec<f64> = (0..30).map(|i| 0.6 * (i as f64 / 29.0)).collect();
        let fits = fitted(joint, &values, 0.0);
        let best = &fits[0];
        let Joint::Revolute { axis, point } = best.joint else {
            panic!("{:?}", best.joint)
        };
        let sign = axis.dot(DVec3::new(0.0, 0.0, -1.0)).signum();
        assert!(
            (axis * sign - DVec3::new(0.0, 0.0, -1.0)).length() < 1e-3,
            "{axis} {point} {}",
            best.rms_px
        );
        // The point's distance from the true axis.
        let off = (point - DVec3::new(-0.01, 0.36, 0.0))
            .reject_from(DVec3::Z)
            .length();
        assert!(off < 1e-3, "{point}");
        for (v, t) in best.values.iter().zip(&values) {
            assert!((v.unwrap() * sign - t).abs() < 1e-3, "{v:?} vs {t}");
        }
        assert!(best.rms_px < 0.05, "{}", best.rms_px);
        assert!(fits
            .iter()
            .any(|f| matches!(f.joint, Joint::Prismatic { .. })));
    }

    #[test]
    fn a_drawer_sliding_out_is_fitted_as_prismatic() {
        let joint = Joint::Prismatic {
            axis: DVec3::new(1.0, 0.0, 0.0),
        };
        let values: Vec<f64> = (0..30).map(|i| 0.25 * (i as f64 / 29.0)).collect();
        // Half a pixel of noise, deterministic.
        let fits = fitted(joint, &values, 0.5);
        let Joint::Prismatic { axis } = fits[0].joint else {
            panic!("{:?}", fits[0].joint)
        };
        assert!(axis.dot(DVec3::X).abs() > 0.995, "{axis}");
        let last = fits[0].values[29].unwrap() * axis.dot(DVec3::X).signum();
        assert!((last - 0.25).abs() < 0.01, "{last}");
    }
}
