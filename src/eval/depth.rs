//! Depth from one camera against truth: a synthetic hand ([`crate::synth::hand`]) drawn at
//! known places before a camera, each image through the hand tracker and the depth solver
//! as a video frame would go, and where the solver puts the hand against where it was.

use crate::demo::{s_to_ns, HandSample, Intrinsics, Metadata, Observation, Reference, TimeNs};
use crate::geom::quantile;
use crate::geom::Iso3;
use crate::split::eval::score_change_points;
use crate::split::{split_velocity, VelocityParams};
use crate::synth::hand::view;
use crate::synth::reaches::{total_duration, trajectory, Reach};
use crate::track::depth::{hand_position, project, PALM};
use crate::track::landmark::HandLandmarks;
use crate::track::HandTracker;
use rand::{Rng, SeedableRng};
use rapier3d::glamx::{DQuat, DVec3};
use serde::{Deserialize, Serialize};

/// What to draw: how many views, where and how large the hand is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DepthParams {
    /// Views drawn.
    pub views: usize,
    /// The seed of the poses.
    pub seed: u64,
    /// The hand's distance from the camera is drawn uniformly from `near..far` (m).
    pub near: f64,
    /// See `near`.
    pub far: f64,
    /// The hand's size against the ordinary hand of [`crate::synth::hand::joints`].
    pub hand_scale: f64,
    /// The camera.
    pub camera: Intrinsics,
}

impl Default for DepthParams {
    fn default() -> Self {
        DepthParams {
            views: 60,
            seed: 1,
            near: 0.35,
            far: 1.0,
            hand_scale: 1.0,
            camera: Intrinsics::from_fov(640, 480, 60.0),
        }
    }
}

impl DepthParams {
    /// What is wrong with these parameters, if anything.
    pub fn problem(&self) -> Option<String> {
        if self.views == 0 {
            return Some("no views to draw (--views 0)".into());
        }
        if !(self.near > 0.05 && self.near.is_finite()) {
            return Some(format!(
                "--near {} m: give a distance over 0.05 m",
                self.near
            ));
        }
        if !(self.far > self.near && self.far.is_finite() && self.far <= 20.0) {
            return Some(format!(
                "--far {} m: give a distance beyond --near ({} m) and within 20 m",
                self.far, self.near
            ));
        }
        if !(self.hand_scale > 0.2 && self.hand_scale < 5.0) {
            return Some(format!(
                "--hand-scale {}: give a factor between 0.2 and 5",
                self.hand_scale
            ));
        }
        self.camera.problem()
    }
}

/// One view: where the hand was and where the solver put it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DepthView {
    /// The hand's point (the mean of the wrist and the four knuckles), camera frame (m).
    pub truth: [f64; 3],
    /// Where the solver put that point; none where the tracker found no hand.
    pub estimate: Option<[f64; 3]>,
    /// Whether the palm faces the camera (else its back does).
    pub palm_facing: bool,
    /// The median distance of the tracker's 21 image landmarks from the joints' projections
    /// (px).
    pub landmark_px: Option<f64>,
}

impl DepthView {
    /// The estimate's distance from the truth (m).
    pub fn error(&self) -> Option<f64> {
        let e = self.estimate?;
        Some(DVec3::from(e).distance(DVec3::from(self.truth)))
    }

    /// The estimate's depth over the true depth.
    pub fn depth_ratio(&self) -> Option<f64> {
        Some(self.estimate?[2] / self.truth[2])
    }

    /// The estimate's distance from the truth across the line of sight (m): what is left of
    /// the error once the estimate is carried along its ray to the true depth.
    pub fn lateral(&self) -> Option<f64> {
        let e = DVec3::from(self.estimate?);
        let on_ray = e * (self.truth[2] / e.z);
        Some(on_ray.distance(DVec3::from(self.truth)))
    }
}

/// The figures of views within one range of distances.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DepthFigures {
    /// Nearest true depth of the range (m).
    pub from_m: f64,
    /// Farthest (m).
    pub to_m: f64,
    /// Views in the range.
    pub views: usize,
    /// Of them, views where the tracker found the hand.
    pub found: usize,
    /// Median distance of the estimate from the truth (m).
    pub median_error_m: Option<f64>,
    /// 90th percentile of the same (m).
    pub p90_error_m: Option<f64>,
    /// Median of |estimated depth / true depth - 1|.
    pub median_depth_error: Option<f64>,
    /// Median of estimated depth / true depth (above 1: placed too far).
    pub median_depth_ratio: Option<f64>,
    /// Median error across the line of sight (m).
    pub median_lateral_m: Option<f64>,
    /// Median landmark distance from the joints' projections (px).
    pub median_landmark_px: Option<f64>,
}

/// The evaluation: its parameters, every view, and the figures overall and by distance.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DepthReport {
    /// What was drawn.
    pub params: DepthParams,
    /// Every view.
    pub views: Vec<DepthView>,
    /// Over all views.
    pub overall: DepthFigures,
    /// Over the nearest, middle and farthest third of the distances.
    pub by_distance: Vec<DepthFigures>,
}

/// The figures of the views whose true depth lies in `from..to`.
pub fn figures(views: &[DepthView], from: f64, to: f64) -> DepthFigures {
    let within: Vec<&DepthView> = views
        .iter()
        .filter(|v| (from..to).contains(&v.truth[2]))
        .collect();
    // The values of the views that have one, sorted.
    let of = |f: &dyn Fn(&DepthView) -> Option<f64>| -> Vec<f64> {
        let mut v: Vec<f64> = within.iter().filter_map(|v| f(v)).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let median = |f: &dyn Fn(&DepthView) -> Option<f64>| quantile(&of(f), 0.5);
    let errors = of(&|v| v.error());
    DepthFigures {
        from_m: from,
        to_m: to,
        views: within.len(),
        found: within.iter().filter(|v| v.estimate.is_some()).count(),
        median_error_m: quantile(&errors, 0.5),
        p90_error_m: quantile(&errors, 0.9),
        median_depth_error: median(&|v| Some((v.depth_ratio()? - 1.0).abs())),
        median_depth_ratio: median(&|v| v.depth_ratio()),
        median_lateral_m: median(&|v| v.lateral()),
        median_landmark_px: median(&|v| v.landmark_px),
    }
}

/// A place for the hand's point: a drawn depth and image place (within the middle 60 % of the
/// image), in the camera's frame.
fn draw_place(rng: &mut impl Rng, p: &DepthParams) -> DVec3 {
    let k = &p.camera;
    let z = rng.random_range(p.near..p.far);
    let u = k.cx + rng.random_range(-0.3..0.3) * k.width as f64;
    let v = k.cy + rng.random_range(-0.3..0.3) * k.height as f64;
    DVec3::new((u - k.cx) / k.fx * z, (v - k.cy) / k.fy * z, z)
}

/// The hand's point of joints in MediaPipe's order: the mean of the wrist and the four
/// knuckles, as the depth solver takes it.
fn palm_point(joints: &[DVec3; 21]) -> DVec3 {
    PALM.iter().map(|&i| joints[i]).sum::<DVec3>() / PALM.len() as f64
}

/// The most present of the hands the tracker found, and where the solver puts it.
fn best_hand<'a>(
    k: &Intrinsics,
    found: &'a [HandLandmarks],
) -> Option<(&'a HandLandmarks, Option<[f64; 3]>)> {
    let hl = found
        .iter()
        .max_by(|a, b| a.presence.total_cmp(&b.presence))?;
    let position = hand_position(k, &hl.world, &hl.pixels(k.width as f64, k.height as f64));
    Some((hl, position))
}

/// A pose of the hand: its point at a drawn place ([`draw_place`]), fingers up and turned by
/// up to 35 degrees in the image, tilted by up to 25 degrees either way, the palm or the back
/// towards the camera.
fn draw_pose(rng: &mut impl Rng, p: &DepthParams) -> (Iso3, bool) {
    let target = draw_place(rng, p);
    let palm_facing = rng.random_bool(0.5);
    let tilt = 25f64.to_radians();
    // Hand frame to camera frame: fingers up (camera -y), the palm's normal towards the camera.
    let mut rotation = DQuat::from_rotation_z(rng.random_range(-35f64..35.0).to_radians())
        * DQuat::from_rotation_x(rng.random_range(-tilt..tilt))
        * DQuat::from_rotation_y(rng.random_range(-tilt..tilt))
        * DQuat::from_rotation_x(std::f64::consts::PI);
    if !palm_facing {
        rotation *= DQuat::from_rotation_y(std::f64::consts::PI);
    }
    // The wrist placed so that the hand's point lands on the drawn place.
    let point = palm_point(&crate::synth::hand::joints());
    let wrist = target - rotation * (point * p.hand_scale);
    (Iso3::from_parts(wrist, rotation), palm_facing)
}

/// Draws the views, tracks each as a first frame (the palm detector on it), and solves each
/// hand's position; the error says what the tracker could not run.
pub fn evaluate(tracker: &mut HandTracker, params: &DepthParams) -> Result<DepthReport, String> {
    if let Some(p) = params.problem() {
        return Err(p);
    }
    let k = params.camera;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(params.seed);
    let mut views = Vec::with_capacity(params.views);
    for _ in 0..params.views {
        let (pose, palm_facing) = draw_pose(&mut rng, params);
        let hand = view(&k, &pose, params.hand_scale);
        let truth = palm_point(&hand.joints);
        tracker.reset();
        let (found, _) = tracker.track(&hand.image, 0.0).map_err(|e| e.to_string())?;
        let (estimate, landmark_px) = match best_hand(&k, &found) {
            Some((hl, estimate)) => {
                let mut dist: Vec<f64> = hl
                    .pixels(k.width as f64, k.height as f64)
                    .iter()
                    .zip(&hand.joints)
                    .map(|(px, j)| {
                        let q = project(&k, j.to_array());
                        (px[0] - q[0]).hypot(px[1] - q[1])
                    })
                    .collect();
                dist.sort_by(f64::total_cmp);
                (estimate, quantile(&dist, 0.5))
            }
            None => (None, None),
        };
        views.push(DepthView {
            truth: truth.to_array(),
            estimate,
            palm_facing,
            landmark_px,
        });
    }
    let third = (params.far - params.near) / 3.0;
    let by_distance = (0..3)
        .map(|i| {
            let from = params.near + third * i as f64;
            let to = if i == 2 { params.far } else { from + third };
            figures(&views, from, to)
        })
        .collect();
    Ok(DepthReport {
        overall: figures(&views, params.near, params.far),
        by_distance,
        params: params.clone(),
        views,
    })
}

/// What the moving hand does: reaches between drawn places, tracked as a video.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathParams {
    /// Reaches drawn.
    pub reaches: usize,
    /// Frames per second.
    pub rate_hz: f64,
    /// A split within this of a true change point finds it (s).
    pub margin_s: f64,
}

impl Default for PathParams {
    fn default() -> Self {
        PathParams {
            reaches: 12,
            rate_hz: 30.0,
            margin_s: 0.2,
        }
    }
}

/// The splitter's change points against the path's true ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SplitAgreement {
    /// Splits found.
    pub splits: usize,
    /// Of the true change points, those a split lies within the margin of.
    pub found: usize,
    /// `found` over the true change points.
    pub recall: Option<f64>,
    /// The share of splits that find no true change point.
    pub false_positive_rate: Option<f64>,
}

/// A tracked path against the drawn one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PathReport {
    /// What was drawn.
    pub params: DepthParams,
    /// How it moved.
    pub path: PathParams,
    /// The path's figures, frame by frame as [`DepthFigures`] counts views.
    pub figures: DepthFigures,
    /// The path's true change points (each reach's start and end where a rest lies between).
    pub change_points: usize,
    /// lfo's velocity splitter on the tracked path.
    pub split_tracked: SplitAgreement,
    /// The same splitter on the drawn path sampled at the same times, for reference.
    pub split_drawn: SplitAgreement,
}

/// Reaches between places drawn as [`draw_pose`] draws a hand's point, 0.6 to 1.2 s each,
/// half of them followed by a rest of 0.2 to 0.5 s, from a first place.
fn draw_reaches(rng: &mut impl Rng, p: &DepthParams, n: usize) -> ([f64; 3], Vec<Reach>) {
    let start = draw_place(rng, p).to_array();
    let targets: Vec<[f64; 3]> = (0..n).map(|_| draw_place(rng, p).to_array()).collect();
    let reaches = targets
        .into_iter()
        .map(|to| {
            let duration_s = rng.random_range(0.6..1.2);
            let dwell_s = if rng.random_bool(0.5) {
                rng.random_range(0.2..0.5)
            } else {
                0.0
            };
            Reach {
                to,
                duration_s,
                dwell_s,
            }
        })
        .collect();
    (start, reaches)
}

/// An observation of one hand through `points` (time in s, camera-frame position or none).
fn hand_observation(points: &[(f64, Option<[f64; 3]>)], rate_hz: f64) -> Observation {
    let mut obs = Observation {
        metadata: Metadata {
            source: "lfo eval depth --path".into(),
            frame_rate_hz: rate_hz,
            reference: Reference::Camera,
            frame_id: "camera".into(),
            extra: Default::default(),
        },
        ..Observation::default()
    };
    for (t, p) in points {
        if let Some(position) = p {
            obs.right.push(HandSample {
                t_ns: s_to_ns(*t),
                position: *position,
                confidence: 1.0,
            });
        }
    }
    obs
}

/// How the velocity splitter's splits of `points` agree with `truth` (s).
fn split_agreement(
    points: &[(f64, Option<[f64; 3]>)],
    truth: &[f64],
    path: &PathParams,
) -> Result<SplitAgreement, String> {
    let obs = hand_observation(points, path.rate_hz);
    let segments = split_velocity(&obs, &VelocityParams::default()).map_err(|e| e.to_string())?;
    let truth: Vec<TimeNs> = truth.iter().map(|t| s_to_ns(*t)).collect();
    let splits = segments.split_times_ns();
    let score = score_change_points(&truth, &splits, s_to_ns(path.margin_s));
    Ok(SplitAgreement {
        splits: splits.len(),
        found: score.n_cr,
        recall: score.recall(),
        false_positive_rate: score.false_positive_rate(),
    })
}

/// Draws the hand moving through reaches, tracks the frames as a video (the landmark
/// regions carried from frame to frame), solves each frame's position, and splits the tracked
/// path and the drawn one; the error says what the tracker or the splitter could not do.
pub fn evaluate_path(
    tracker: &mut HandTracker,
    params: &DepthParams,
    path: &PathParams,
) -> Result<PathReport, String> {
    if let Some(p) = params.problem() {
        return Err(p);
    }
    if path.reaches == 0 || !(path.rate_hz >= 5.0 && path.rate_hz <= 240.0) {
        return Err(format!(
            "a path needs a reach or more (--reaches {}) at 5 to 240 frames/s ({} given)",
            path.reaches, path.rate_hz
        ));
    }
    let k = params.camera;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(params.seed);
    let (start, reaches) = draw_reaches(&mut rng, params, path.reaches);
    let (pose, palm_facing) = draw_pose(&mut rng, params);
    let rotation = pose.rotation;
    let point = palm_point(&crate::synth::hand::joints());
    let (at, boundaries) = trajectory(start, &reaches);
    let frames = (total_duration(&reaches) * path.rate_hz).ceil() as usize + 1;
    tracker.reset();
    let (mut views, mut tracked, mut drawn) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..frames {
        let t = i as f64 / path.rate_hz;
        let target = DVec3::from_array(at(t));
        let wrist = target - rotation * (point * params.hand_scale);
        let hand = view(&k, &Iso3::from_parts(wrist, rotation), params.hand_scale);
        let (found, _) = tracker.track(&hand.image, t).map_err(|e| e.to_string())?;
        let estimate = best_hand(&k, &found).and_then(|(_, p)| p);
        views.push(DepthView {
            truth: target.to_array(),
            estimate,
            palm_facing,
            landmark_px: None,
        });
        tracked.push((t, estimate));
        drawn.push((t, Some(target.to_array())));
    }
    Ok(PathReport {
        figures: figures(&views, params.near, params.far + 1e-9),
        change_points: boundaries.len(),
        split_tracked: split_agreement(&tracked, &boundaries, path)?,
        split_drawn: split_agreement(&drawn, &boundaries, path)?,
        params: params.clone(),
        path: path.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(truth: [f64; 3], estimate: Option<[f64; 3]>) -> DepthView {
        DepthView {
            truth,
            estimate,
            palm_facing: true,
            landmark_px: None,
        }
    }

    #[test]
    fn an_estimate_on_the_hands_ray_is_off_in_depth_only() {
        let v = at([0.1, -0.05, 0.5], Some([0.12, -0.06, 0.6]));
        assert!((v.depth_ratio().unwrap() - 1.2).abs() < 1e-12);
        assert!(v.lateral().unwrap() < 1e-12);
        let e = ((0.02f64).powi(2) + 0.01f64.powi(2) + 0.01).sqrt();
        assert!((v.error().unwrap() - e).abs() < 1e-12);
    }

    #[test]
    fn figures_count_misses_and_take_medians_of_the_found() {
        let views = vec![
            at([0.0, 0.0, 0.4], Some([0.0, 0.0, 0.44])),
            at([0.0, 0.0, 0.5], Some([0.0, 0.0, 0.45])),
            at([0.0, 0.0, 0.6], None),
            at([0.0, 0.0, 0.9], Some([0.0, 0.0, 0.9])),
        ];
        let f = figures(&views, 0.35, 0.7);
        assert_eq!((f.views, f.found), (3, 2));
        // Depth errors 10 % and 10 %; ratios 1.1 and 0.9 (the upper of the two is the median).
        assert!((f.median_depth_error.unwrap() - 0.1).abs() < 1e-9);
        assert!((f.median_depth_ratio.unwrap() - 1.1).abs() < 1e-9);
        let all = figures(&views, 0.35, 1.0);
        assert_eq!((all.views, all.found), (4, 3));
        assert!((all.median_error_m.unwrap() - 0.04).abs() < 1e-9);
    }

    #[test]
    fn drawn_poses_put_the_hands_point_where_it_was_drawn_within_range() {
        let p = DepthParams::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for _ in 0..50 {
            let (pose, _) = draw_pose(&mut rng, &p);
            let j = crate::synth::hand::joints().map(|q| pose * q);
            let point = PALM.iter().map(|&i| j[i]).sum::<DVec3>() / 5.0;
            assert!((p.near..p.far).contains(&point.z), "{point:?}");
            let px = project(&p.camera, point.to_array());
            assert!((px[0] - 320.0).abs() <= 0.3 * 640.0 + 1e-9);
            assert!((px[1] - 240.0).abs() <= 0.3 * 480.0 + 1e-9);
            // Fingers up in the image: the middle fingertip above the wrist.
            assert!(
                project(&p.camera, j[12].to_array())[1] < project(&p.camera, j[0].to_array())[1]
            );
        }
    }

    #[test]
    fn drawn_reaches_stay_in_view_and_take_human_times() {
        let p = DepthParams::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (start, reaches) = draw_reaches(&mut rng, &p, 40);
        for to in std::iter::once(start).chain(reaches.iter().map(|r| r.to)) {
            assert!((p.near..p.far).contains(&to[2]), "{to:?}");
            let px = project(&p.camera, to);
            assert!((px[0] - 320.0).abs() <= 0.3 * 640.0 + 1e-9, "{px:?}");
            assert!((px[1] - 240.0).abs() <= 0.3 * 480.0 + 1e-9, "{px:?}");
        }
        assert!(reaches.iter().all(|r| (0.6..1.2).contains(&r.duration_s)));
        let rests = reaches.iter().filter(|r| r.dwell_s > 0.0).count();
        assert!((10..30).contains(&rests), "{rests} rests of 40");
    }

    #[test]
    fn a_path_through_two_rests_splits_at_them() {
        // Three reaches with short rests between: the splitter finds each rest (one split in
        // it, within the margin of both its ends, scoring one of them).
        let reaches = [[0.3, 0.0, 0.6], [-0.3, 0.0, 0.6], [0.3, 0.1, 0.8]].map(|to| Reach {
            to,
            duration_s: 1.0,
            dwell_s: 0.2,
        });
        let (at, truth) = trajectory([-0.3, -0.1, 0.8], &reaches);
        let points: Vec<(f64, Option<[f64; 3]>)> = (0..150)
            .map(|i| {
                let t = i as f64 / 30.0;
                (t, Some(at(t)))
            })
            .collect();
        let s = split_agreement(&points, &truth, &PathParams::default()).unwrap();
        assert!(s.found <= s.splits && s.found <= truth.len(), "{s:?}");
        assert_eq!(s.recall, Some(s.found as f64 / truth.len() as f64));
        assert!(s.found >= 2, "{s:?} against {truth:?}");
    }

    #[test]
    fn parameters_that_make_no_sense_are_refused() {
        let ok = DepthParams::default();
        assert!(ok.problem().is_none());
        for bad in [
            DepthParams {
                views: 0,
                ..ok.clone()
            },
            DepthParams {
                near: -1.0,
                ..ok.clone()
            },
            DepthParams {
                far: 0.2,
                ..ok.clone()
            },
            DepthParams {
                far: f64::NAN,
                ..ok.clone()
            },
            DepthParams {
                hand_scale: 0.0,
                ..ok.clone()
            },
        ] {
            assert!(bad.problem().is_some(), "{bad:?}");
        }
    }
}
