//! An object's moving part (a door, a drawer front) followed through a calibrated video: corners
//! on the part's visible face are tracked by optical flow ([`super::flow`]), and in each frame
//! the part's pose is the rigid motion of the face that best reprojects them (robust PnP from
//! the previous frame's pose). The pose is free in six dimensions: whether the part turned
//! about a hinge or slid along a rail is left to what reads the track.
//!
//! The face's corners come from the object's model and the part's pose at the first frame
//! from the camera's calibration, so the part must be at rest in its model's pose when the
//! video starts (a closed door). Corners are looked for only on the face and away from the
//! hands and forearms the hand tracker found; where too few remain, new ones are found on the
//! face where the current pose puts it.

use super::articulated::{
    face_normal, fit_joint, on_plane, robust_sigma, FeatureTrack, JointFit, JointParams,
};
use super::depth::project_front;
use super::flow::{corners, track_points, CornerParams, FlowParams, Gray, Pyramid, Region};
use super::pnp::{refine_from, CameraPose, Correspondence};
use super::roi::Image;
use crate::demo::{s_to_ns, Intrinsics, ObjectTrack, PoseSample};
use crate::geom::Iso3;
use rapier3d::glamx::{DMat3, DQuat, DVec3};

/// A part to follow: its name, its visible face, and where it is at the first frame.
#[derive(Clone, Debug, PartialEq)]
pub struct PartModel {
    /// The track's name (the scene's articulation).
    pub name: String,
    /// The face's corners in the part's frame, in order around it, on one plane.
    pub face: Vec<DVec3>,
    /// The part's pose in the camera frame (OpenCV axes) at the first frame.
    pub start: Iso3,
}

/// Settings of the part tracker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartParams {
    /// The optical flow.
    pub flow: FlowParams,
    /// The corner detector.
    pub corners: CornerParams,
    /// Corners are looked for again when fewer than this fraction of the most are tracked
    /// (and the frame's pose was solved, or too few are left to solve one).
    pub reseed_fraction: f64,
    /// Fewest corners a pose is solved from.
    pub min_points: usize,
    /// How far inside the face's outline corners are taken (px).
    pub margin_px: f64,
    /// A corner farther than this from its reprojection is an outlier (px), or farther than
    /// three robust standard deviations where those are larger.
    pub max_error_px: f64,
    /// Largest turn of the part between two frames (degrees); a larger one is a lost frame.
    pub max_turn_deg: f64,
    /// Largest shift of the part between two frames (m); a larger one is a lost frame.
    pub max_shift_m: f64,
}

impl Default for PartParams {
    fn default() -> Self {
        PartParams {
            flow: FlowParams::default(),
            corners: CornerParams {
                max_corners: 200,
                quality: 0.005,
                min_response: 2.0,
                ..CornerParams::default()
            },
            reseed_fraction: 0.6,
            min_points: 8,
            margin_px: 6.0,
            max_error_px: 2.0,
            max_turn_deg: 10.0,
            max_shift_m: 0.05,
        }
    }
}

/// Something in front of the part in one frame: a disc or a thick segment (px).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Occluder {
    /// One end.
    pub a: [f64; 2],
    /// The other end (equal to `a` for a disc).
    pub b: [f64; 2],
    /// Half the thickness.
    pub radius: f64,
}

impl Occluder {
    /// Whether `p` lies within the occluder.
    pub fn covers(&self, p: [f64; 2]) -> bool {
        let (dx, dy) = (self.b[0] - self.a[0], self.b[1] - self.a[1]);
        let len2 = dx * dx + dy * dy;
        let s = if len2 > 0.0 {
            (((p[0] - self.a[0]) * dx + (p[1] - self.a[1]) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (cx, cy) = (self.a[0] + s * dx, self.a[1] + s * dy);
        (p[0] - cx).hypot(p[1] - cy) <= self.radius
    }

    /// What a tracked hand hides: its landmarks' disc and its forearm (a segment from the
    /// wrist away from the middle finger's knuckle, three hand lengths long). What it holds
    /// is not hidden: a handle it pulls moves with the part and is the part's best texture,
    /// and a tool that moves otherwise is told apart by the joint fit, corner by corner.
    pub fn of_hand(landmarks: &[[f64; 2]]) -> Vec<Occluder> {
        if landmarks.len() < 13 {
            return Vec::new();
        }
        let n = landmarks.len() as f64;
        let c = [
            landmarks.iter().map(|p| p[0]).sum::<f64>() / n,
            landmarks.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        let reach = landmarks
            .iter()
            .map(|p| (p[0] - c[0]).hypot(p[1] - c[1]))
            .fold(0.0, f64::max);
        let (wrist, knuckle) = (landmarks[0], landmarks[9]);
        let along = [wrist[0] - knuckle[0], wrist[1] - knuckle[1]];
        let length = along[0].hypot(along[1]).max(1e-9);
        let elbow = [
            wrist[0] + along[0] / length * 6.0 * reach,
            wrist[1] + along[1] / length * 6.0 * reach,
        ];
        vec![
            Occluder {
                a: c,
                b: c,
                radius: 1.3 * reach + 8.0,
            },
            Occluder {
                a: wrist,
                b: elbow,
                radius: 0.8 * reach + 8.0,
            },
        ]
    }
}

/// A corner on the part: where it is on the part and where it was last seen.
#[derive(Clone, Copy, Debug)]
struct Feature {
    id: usize,
    local: DVec3,
    pixel: [f64; 2],
}

/// Follows one part through the frames of a video.
pub struct PartTracker {
    k: Intrinsics,
    model: PartModel,
    params: PartParams,
    pose: Iso3,
    normal: DVec3,
    features: Vec<Feature>,
    previous: Option<Pyramid>,
    /// Frames since the last pose solved.
    lost: usize,
    /// The time of each frame stepped through (s).
    times: Vec<f64>,
    history: Vec<FeatureTrack>,
}

fn to_camera_pose(pose: &Iso3) -> CameraPose {
    let m = DMat3::from_quat(pose.rotation);
    CameraPose {
        rotation: [0, 1, 2].map(|i| [0, 1, 2].map(|j| m.col(j)[i])),
        translation: pose.translation.to_array(),
        rms_px: 0.0,
        errors_px: Vec::new(),
    }
}

fn from_camera_pose(pose: &CameraPose) -> Iso3 {
    let r = pose.rotation;
    let m = DMat3::from_cols(
        DVec3::new(r[0][0], r[1][0], r[2][0]),
        DVec3::new(r[0][1], r[1][1], r[2][1]),
        DVec3::new(r[0][2], r[1][2], r[2][2]),
    );
    Iso3::from_parts(
        DVec3::from_array(pose.translation),
        DQuat::from_mat3(&m).normalize(),
    )
}

impl PartTracker {
    /// A tracker of `model` seen through a camera of intrinsics `k`; an error where the face
    /// is not a polygon on one plane or is not in front of the camera.
    pub fn new(k: Intrinsics, model: PartModel, params: PartParams) -> Result<PartTracker, String> {
        if model.face.len() < 3 || model.face.iter().any(|p| !p.is_finite()) {
            return Err(format!(
                "{}: the face needs at least 3 finite corners",
                model.name
            ));
        }
        let normal = face_normal(&model.face)
            .ok_or_else(|| format!("{}: the face has no area", model.name))?;
        let extent = model
            .face
            .iter()
            .map(|p| (*p - model.face[0]).length())
            .fold(0.0, f64::max);
        if model
            .face
            .iter()
            .any(|p| (*p - model.face[0]).dot(normal).abs() > 0.01 * extent)
        {
            return Err(format!(
                "{}: the face's corners are not on one plane",
                model.name
            ));
        }
        if model.face.iter().any(|p| (model.start * *p).z <= 1e-3) {
            return Err(format!(
                "{}: the face is not in front of the camera at the first frame",
                model.name
            ));
        }
        Ok(PartTracker {
            k,
            pose: model.start,
            model,
            params,
            normal,
            features: Vec::new(),
            previous: None,
            lost: 0,
            times: Vec::new(),
            history: Vec::new(),
        })
    }

    fn project(&self, p_camera: DVec3) -> Option<[f64; 2]> {
        project_front(&self.k, p_camera.to_array())
    }

    /// The face's outline in the image at the current pose.
    fn outline(&self) -> Option<Vec<[f64; 2]>> {
        self.model
            .face
            .iter()
            .map(|p| self.project(self.pose * *p))
            .collect()
    }

    /// The point of the face (in the part's frame) seen at `pixel`, at the current pose.
    fn on_face(&self, pixel: [f64; 2]) -> Option<DVec3> {
        on_plane(
            &self.k,
            &self.pose,
            (self.model.face[0], self.normal),
            pixel,
        )
    }

    /// Follows the part into the next frame (time `t` in seconds), with what hides it there.
    pub fn step(&mut self, t: f64, image: &Image, occluders: &[Occluder]) {
        let pyramid = Pyramid::new(Gray::from_rgb(image), self.params.flow.levels);
        let hidden = |p: [f64; 2]| occluders.iter().any(|o| o.covers(p));
        if let Some(previous) = &self.previous {
            let pixels: Vec<[f64; 2]> = self.features.iter().map(|f| f.pixel).collect();
            let moved = track_points(previous, &pyramid, &pixels, &self.params.flow);
            self.features = self
                .features
                .iter()
                .zip(moved)
                .filter_map(|(f, m)| {
                    m.filter(|&p| !hidden(p))
                        .map(|pixel| Feature { pixel, ..*f })
                })
                .collect();
            match self.solve() {
                Some(pose) => {
                    self.pose = pose;
                    self.lost = 0;
                }
                None => self.lost += 1,
            }
        }
        // New corners where this frame's pose says the face is; from the last pose solved only
        // where too few corners are left to solve one.
        let wanted = self.params.corners.max_corners;
        let current = self.lost == 0 || self.features.len() < self.params.min_points;
        if current && (self.features.len() as f64) < self.params.reseed_fraction * wanted as f64 {
            self.reseed(&pyramid, &hidden);
        }
        for f in &self.features {
            self.history[f.id].seen.push((self.times.len(), f.pixel));
        }
        self.previous = Some(pyramid);
        self.times.push(t);
    }

    /// The pose from the tracked corners; none where too few agree or the part would have
    /// jumped. Outliers are dropped from the corners.
    fn solve(&mut self) -> Option<Iso3> {
        let p = self.params;
        if self.features.len() < p.min_points {
            return None;
        }
        // Solved about the face's centre, so that neither the solve nor the bounds on a
        // frame's motion depend on where the part's link frame lies.
        let centre = self.model.face.iter().sum::<DVec3>() / self.model.face.len() as f64;
        let (to_centre, from_centre) = (
            Iso3::from_translation(centre),
            Iso3::from_translation(-centre),
        );
        let mut keep = vec![true; self.features.len()];
        let mut pose = to_camera_pose(&(self.pose * to_centre));
        let mut iso = self.pose;
        for _ in 0..3 {
            let points: Vec<Correspondence> = self
                .features
                .iter()
                .zip(&keep)
                .filter(|(_, k)| **k)
                .map(|(f, _)| Correspondence {
                    world: (f.local - centre).to_array(),
                    pixel: f.pixel,
                })
                .collect();
            if points.len() < p.min_points {
                return None;
            }
            pose = refine_from(&self.k, &points, &pose).ok()?;
            iso = from_camera_pose(&pose) * from_centre;
            let errors: Vec<f64> = self
                .features
                .iter()
                .map(|f| {
                    self.project(iso * f.local).map_or(f64::INFINITY, |q| {
                        (q[0] - f.pixel[0]).hypot(q[1] - f.pixel[1])
                    })
                })
                .collect();
            let limit = p.max_error_px.max(3.0 * robust_sigma(&errors));
            keep = errors.iter().map(|&e| e <= limit).collect();
        }
        let turn = self.pose.rotation.angle_between(iso.rotation).to_degrees();
        let shift = (iso * centre - self.pose * centre).length();
        // The part may have moved on while it was lost: the bounds grow with the frames since
        // its last pose.
        let frames = (self.lost + 1) as f64;
        if turn > p.max_turn_deg * frames || shift > p.max_shift_m * frames {
            return None;
        }
        let inliers: Vec<Feature> = self
            .features
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(f, _)| *f)
            .collect();
        if inliers.len() < p.min_points {
            return None;
        }
        self.features = inliers;
        Some(iso)
    }

    /// Finds new corners on the face where the current pose puts it.
    fn reseed(&mut self, pyramid: &Pyramid, hidden: &dyn Fn([f64; 2]) -> bool) {
        let image = pyramid.base();
        let Some(outline) = self.outline() else {
            return;
        };
        let margin = self.params.margin_px;
        let keep = |x: f64, y: f64| inside(&outline, [x, y], margin) && !hidden([x, y]);
        let have: Vec<[f64; 2]> = self.features.iter().map(|f| f.pixel).collect();
        let params = CornerParams {
            max_corners: self
                .params
                .corners
                .max_corners
                .saturating_sub(self.features.len()),
            ..self.params.corners
        };
        let region = Region::around(&outline, image.width, image.height);
        for pixel in corners(pyramid, region, keep, &have, &params) {
            if let Some(local) = self.on_face(pixel) {
                let id = self.history.len();
                self.history.push(FeatureTrack { seen: Vec::new() });
                self.features.push(Feature { id, local, pixel });
            }
        }
    }

    /// Frames stepped through.
    pub fn frames(&self) -> usize {
        self.times.len()
    }

    /// The part's joint fitted to every corner followed, the best first
    /// ([`fit_joint`]).
    pub fn fit(&self, params: &JointParams) -> Vec<JointFit> {
        fit_joint(
            &self.k,
            self.model.start,
            &self.model.face,
            &self.history,
            self.times.len(),
            params,
        )
    }

    /// The part's poses in the camera frame as a fitted joint moves it, named as the model:
    /// one per frame with a joint value.
    pub fn fitted_track(&self, fit: &JointFit) -> ObjectTrack {
        ObjectTrack {
            name: self.model.name.clone(),
            poses: self
                .times
                .iter()
                .enumerate()
                .filter_map(|(f, &t)| {
                    let pose = fit.pose(self.model.start, f)?;
                    Some(PoseSample {
                        t_ns: s_to_ns(t),
                        position: pose.translation.to_array(),
                        orientation: pose.rotation.to_array(),
                    })
                })
                .collect(),
        }
    }

    /// The face's corners in the part's frame.
    pub fn face(&self) -> &[DVec3] {
        &self.model.face
    }

    /// The camera's intrinsics.
    pub fn intrinsics(&self) -> Intrinsics {
        self.k
    }

    /// Every corner followed, with where it showed in each frame.
    pub fn history(&self) -> &[FeatureTrack] {
        &self.history
    }

    /// The part's name.
    pub fn name(&self) -> &str {
        &self.model.name
    }

    /// The part's pose in the camera frame at the first frame.
    pub fn start(&self) -> Iso3 {
        self.model.start
    }
}

/// Whether `p` lies inside the polygon `poly` and at least `margin` from its edges.
pub(crate) fn inside(poly: &[[f64; 2]], p: [f64; 2], margin: f64) -> bool {
    let mut crossings = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                crossings = !crossings;
            }
        }
        let edge = Occluder {
            a,
            b,
            radius: margin,
        };
        if edge.covers(p) {
            return false;
        }
    }
    crossings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_inside_a_square_and_off_its_edges_is_inside() {
        let sq = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]];
        assert!(inside(&sq, [5.0, 5.0], 2.0));
        assert!(!inside(&sq, [1.0, 5.0], 2.0));
        assert!(!inside(&sq, [12.0, 5.0], 0.0));
    }

    #[test]
    fn a_forearm_reaches_away_from_the_fingers_and_what_is_held_stays_in_view() {
        // A hand pointing up: the wrist below the knuckles; the forearm hides what is below.
        let mut lm = vec![[100.0, 100.0]; 21];
        lm[0] = [100.0, 120.0];
        lm[9] = [100.0, 90.0];
        lm[12] = [100.0, 70.0];
        let occ = Occluder::of_hand(&lm);
        assert!(occ.iter().any(|o| o.covers([100.0, 200.0])));
        // Beyond the fingertips lies what it holds, which moves with a pulled part: not hidden.
        assert!(!occ.iter().any(|o| o.covers([100.0, 30.0])));
        assert!(!occ.iter().any(|o| o.covers([200.0, 100.0])));
    }

    #[test]
    fn camera_poses_convert_both_ways() {
        let pose = Iso3::from_parts(
            DVec3::new(0.1, -0.2, 0.8),
            DQuat::from_euler(rapier3d::glamx::EulerRot::XYZ, 0.3, -0.5, 1.1),
        );
        let back = from_camera_pose(&to_camera_pose(&pose));
        let p = DVec3::new(0.3, 0.1, -0.2);
        assert!((back * p - pose * p).length() < 1e-12);
    }
}
