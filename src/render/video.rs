//! Camera images of a demonstration: the scene drawn as the recording shows it (each object
//! at its ground-truth pose, each articulation at the angle of its recorded link pose, the
//! demonstrator's hands as spheres, no robot) from the demonstrator's camera, at a fixed
//! frame rate, as `foxglove.CompressedImage` PNG frames ([`RgbFrame`]).

use super::draw::{HAND_RADIUS, LEFT_HAND, RIGHT_HAND};
use super::state::hand_at;
use super::{encode_png, CameraModel, RenderError, Renderer, SceneFrame};
use crate::demo::{Hand, Observation, PoseSample, Reference, RgbFrame, TimeNs};
use crate::geom::Iso3;
use crate::scene::Scene;
use rapier3d::glamx::{DQuat, DVec3};
use std::path::Path;

/// The frame rate of the paper's videos (Hz).
pub const DEFAULT_FPS: f64 = 6.0;

/// The pose of a track at `t_ns`: the last sample at or before it (the first before the
/// track starts).
fn pose_at(poses: &[PoseSample], t_ns: TimeNs) -> Option<&PoseSample> {
    let i = poses.partition_point(|p| p.t_ns <= t_ns);
    poses.get(i.saturating_sub(1))
}

fn iso(p: &PoseSample) -> Iso3 {
    let [x, y, z, w] = p.orientation;
    Iso3::from_parts(
        DVec3::from_array(p.position),
        DQuat::from_xyzw(x, y, z, w).normalize(),
    )
}

/// How one articulation is read from a recorded link pose.
struct Articulated {
    name: String,
    /// The link's pose at joint position 0 (world).
    rest: Iso3,
    /// The joint axis (world, unit).
    axis: DVec3,
    prismatic: bool,
}

impl Articulated {
    /// The joint position (rad or m) that puts the link at `pose` (world).
    fn position(&self, pose: &Iso3) -> f64 {
        if self.prismatic {
            return (pose.translation - self.rest.translation).dot(self.axis);
        }
        let rel = pose.rotation * self.rest.rotation.inverse();
        let s = DVec3::new(rel.x, rel.y, rel.z).dot(self.axis);
        2.0 * s.atan2(rel.w)
    }
}

fn articulations(scene: &Scene) -> Vec<Articulated> {
    let mut out = Vec::new();
    for a in &scene.config.articulations {
        let Some(axis) = scene.articulation_axis(&a.name) else {
            continue;
        };
        let link = scene.articulation_link(&a.name);
        let Some(rest) = link.and_then(|l| scene.link_pose(&a.object, Some(&l))) else {
            continue;
        };
        out.push(Articulated {
            name: a.name.clone(),
            rest,
            axis: DVec3::from_array(axis.axis).normalize(),
            prismatic: axis.prismatic,
        });
    }
    out
}

/// Renders a demonstration's camera images at `fps` from its camera
/// (`metadata.extra["camera_to_world"]`, else the scene's) with the scene camera's
/// intrinsics scaled to `size` (default: the camera's own size). `path` names the
/// demonstration in errors.
pub fn render_demo_frames(
    scene: &Scene,
    demo: &Observation,
    path: &Path,
    renderer: &mut Renderer,
    fps: f64,
    size: Option<(u32, u32)>,
) -> Result<Vec<RgbFrame>, RenderError> {
    let bad = |message: String| RenderError::Demo {
        path: path.to_path_buf(),
        message,
    };
    if !(fps.is_finite() && fps > 0.0 && fps <= 120.0) {
        return Err(bad(format!(
            "frame rate {fps} Hz: it must be above 0 and at most 120"
        )));
    }
    let cam = scene
        .camera
        .as_ref()
        .ok_or_else(|| RenderError::NoSceneCamera {
            path: scene.path.clone(),
            why: "for the demonstrator's camera intrinsics",
        })?;
    let cam_to_world = crate::describe::camera_to_world(demo, scene).map_err(bad)?;
    let (width, height) = size.unwrap_or((cam.config.width, cam.config.height));
    renderer.check_size(width, height)?;
    let camera = CameraModel::from_scene(&cam.config, cam_to_world).resized(width, height);
    let to_world = |p: Iso3| match demo.metadata.reference {
        Reference::World => p,
        Reference::Camera => cam_to_world * p,
    };
    let (t0, t1) = demo
        .time_range()
        .ok_or_else(|| bad("no hand samples".into()))?;
    let mut frame = SceneFrame::new(scene)?;
    // A person demonstrates, not the robot: its links are not drawn.
    let robot: Vec<bool> = frame
        .frame
        .bodies
        .iter()
        .map(|b| b.name.starts_with("robot/"))
        .collect();
    frame.frame.parts.retain(|p| !robot[p.body]);
    let arts = articulations(scene);
    let step_ns = 1e9 / fps;
    let count = ((t1 - t0) as f64 / step_ns).floor() as usize + 1;
    let mut out = Vec::with_capacity(count);
    for k in 0..count {
        let t_ns = t0 + (k as f64 * step_ns).round() as TimeNs;
        // Articulations first: posing one takes every body's pose from the world again.
        let poses: Vec<(&str, Iso3)> = demo
            .objects
            .iter()
            .filter_map(|track| {
                let p = pose_at(&track.poses, t_ns)?;
                Some((track.name.as_str(), to_world(iso(p))))
            })
            .collect();
        for (name, pose) in &poses {
            if let Some(a) = arts.iter().find(|a| a.name == *name) {
                frame.set_articulation(scene, &a.name, a.position(pose))?;
            }
        }
        for (name, pose) in &poses {
            if !arts.iter().any(|a| a.name == *name) {
                frame.frame.set_body_pose(name, *pose);
            }
        }
        frame.frame.markers.clear();
        for hand in Hand::BOTH {
            if let Some(p) = hand_at(demo.hand(hand), t_ns, 250_000_000) {
                let p = match demo.metadata.reference {
                    Reference::World => p,
                    Reference::Camera => cam_to_world * p,
                };
                let color = match hand {
                    Hand::Left => LEFT_HAND,
                    Hand::Right => RIGHT_HAND,
                };
                frame
                    .frame
                    .add_marker(&format!("{} hand", hand.name()), p, HAND_RADIUS, color);
            }
        }
        let image = renderer.render(&frame.frame, &camera)?;
        out.push(RgbFrame {
            t_ns,
            format: "png".into(),
            data: encode_png(&image)?,
        });
    }
    Ok(out)
}
