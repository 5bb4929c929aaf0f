//! Where a frame's state comes from besides the scene's start: the body poses of a sim run
//! (its MCAP's `/tf` frames, `foxglove.FrameTransforms`, one per sample) at a time, and the
//! demonstrator's hands at a time (camera-frame positions brought into the world through the
//! scene camera's pose).

use super::draw::{DrawScene, HAND_RADIUS, LEFT_HAND, RIGHT_HAND};
use super::RenderError;
use crate::demo::{ns_to_s, s_to_ns, Hand, HandSample, Observation, Reference, TimeNs};
use crate::geom::Iso3;
use crate::scene::Scene;
use rapier3d::glamx::{DQuat, DVec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The topic of a sim run's body poses.
pub const TF_TOPIC: &str = "/tf";

#[derive(Deserialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Deserialize)]
struct Xyzw {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Deserialize)]
struct Transform {
    child_frame_id: String,
    translation: Xyz,
    rotation: Xyzw,
}

#[derive(Deserialize)]
struct FrameTransforms {
    transforms: Vec<Transform>,
}

/// The body poses of a sim run over time.
#[derive(Clone, Debug, Default)]
pub struct RunPoses {
    /// The file read.
    pub path: PathBuf,
    /// Sample times (s), increasing.
    pub times: Vec<f64>,
    /// Body poses of each sample, by frame name.
    pub frames: Vec<Vec<(String, Iso3)>>,
}

impl RunPoses {
    /// Reads the `/tf` frames of a sim run's MCAP.
    pub fn read(path: &Path) -> Result<RunPoses, RenderError> {
        let bad = |message: String| RenderError::Run {
            path: path.to_path_buf(),
            message,
        };
        let bytes = std::fs::read(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        RunPoses::from_bytes(path, &bytes)
    }

    /// Reads the `/tf` frames of a sim run's MCAP held in memory (`path` names it in errors).
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<RunPoses, RenderError> {
        let bad = |message: String| RenderError::Run {
            path: path.to_path_buf(),
            message,
        };
        let stream =
            mcap::MessageStream::new(bytes).map_err(|e| bad(format!("not an MCAP file: {e}")))?;
        let mut run = RunPoses {
            path: path.to_path_buf(),
            ..Default::default()
        };
        for m in stream {
            let m = m.map_err(|e| bad(format!("not a readable MCAP file: {e}")))?;
            if m.channel.topic != TF_TOPIC {
                continue;
            }
            let msg: FrameTransforms = serde_json::from_slice(&m.data).map_err(|e| {
                bad(format!(
                    "a {TF_TOPIC} message at {} ns is not FrameTransforms JSON: {e}",
                    m.log_time
                ))
            })?;
            let t = m.log_time as f64 * 1e-9;
            let frame: Vec<(String, Iso3)> = msg
                .transforms
                .into_iter()
                .map(|tr| {
                    let p = DVec3::new(tr.translation.x, tr.translation.y, tr.translation.z);
                    let q = DQuat::from_xyzw(
                        tr.rotation.x,
                        tr.rotation.y,
                        tr.rotation.z,
                        tr.rotation.w,
                    );
                    (tr.child_frame_id, Iso3::from_parts(p, q.normalize()))
                })
                .collect();
            if frame
                .iter()
                .any(|(_, p)| !(p.translation.is_finite() && p.rotation.is_finite()))
            {
                return Err(bad(format!(
                    "a {TF_TOPIC} message at {t:.3} s has a non-finite pose"
                )));
            }
            if run.times.last().is_some_and(|&last| t < last) {
                return Err(bad(format!(
                    "{TF_TOPIC} messages are not in time order at {t:.3} s"
                )));
            }
            run.times.push(t);
            run.frames.push(frame);
        }
        if run.times.is_empty() {
            return Err(bad(format!(
                "no {TF_TOPIC} messages (foxglove.FrameTransforms): not a sim run"
            )));
        }
        Ok(run)
    }

    /// The body poses of a run held in memory (the [`SimRun`](crate::sim::SimRun) artifact),
    /// as its MCAP would give them; `path` names the run in errors.
    pub fn from_run(run: &crate::sim::SimRun, path: &Path) -> Result<RunPoses, RenderError> {
        if run.samples.is_empty() {
            return Err(RenderError::Run {
                path: path.to_path_buf(),
                message: "the run has no samples".into(),
            });
        }
        let names: Vec<&str> = run.bodies.iter().map(|b| b.name.as_str()).collect();
        Ok(RunPoses {
            path: path.to_path_buf(),
            times: run.samples.iter().map(|s| s.time).collect(),
            frames: run
                .samples
                .iter()
                .map(|s| {
                    names
                        .iter()
                        .zip(&s.bodies)
                        .map(|(n, p)| (n.to_string(), p.to_dpose()))
                        .collect()
                })
                .collect(),
        })
    }

    /// First and last sample times (s).
    pub fn range(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    /// Body poses at time `t` (s), interpolated between the samples around it.
    pub fn poses_at(&self, t: f64) -> Result<Vec<(String, Iso3)>, RenderError> {
        let (start, end) = self.range();
        if !(t >= start && t <= end) {
            return Err(RenderError::TimeOutside {
                what: "the run",
                path: self.path.clone(),
                t,
                start,
                end,
            });
        }
        let i = self.times.partition_point(|&s| s <= t).saturating_sub(1);
        let j = (i + 1).min(self.times.len() - 1);
        let span = self.times[j] - self.times[i];
        let s = if span > 0.0 {
            (t - self.times[i]) / span
        } else {
            0.0
        };
        let next = &self.frames[j];
        Ok(self.frames[i]
            .iter()
            .map(|(name, a)| match next.iter().find(|(n, _)| n == name) {
                Some((_, b)) if s > 0.0 => (
                    name.clone(),
                    Iso3::from_parts(
                        a.translation.lerp(b.translation, s),
                        a.rotation.slerp(b.rotation, s).normalize(),
                    ),
                ),
                _ => (name.clone(), *a),
            })
            .collect())
    }

    /// Poses the bodies of a frame as the run had them at `t`. Every body of the frame that
    /// the run names moves; an error when the run and the scene share no body.
    pub fn apply(&self, scene: &mut DrawScene, t: f64) -> Result<usize, RenderError> {
        let poses = self.poses_at(t)?;
        let moved = poses
            .iter()
            .filter(|(name, pose)| scene.set_body_pose(name, *pose))
            .count();
        if moved == 0 {
            return Err(RenderError::Run {
                path: self.path.clone(),
                message: "none of its bodies is in the scene: a run of another scene?".into(),
            });
        }
        Ok(moved)
    }
}

/// The tracked position of a hand at `t_ns`, linearly interpolated between the tracked
/// samples around it; `None` where the hand is not tracked then (no confident sample on
/// both sides, or the nearest ones too far apart).
pub(crate) fn hand_at(samples: &[HandSample], t_ns: TimeNs, max_gap_ns: TimeNs) -> Option<DVec3> {
    let tracked = |s: &&HandSample| s.confidence > 0.0;
    let i = samples.partition_point(|s| s.t_ns <= t_ns);
    let before = samples[..i].iter().rev().find(tracked)?;
    if before.t_ns == t_ns {
        return Some(DVec3::from_array(before.position));
    }
    let after = samples[i..].iter().find(tracked)?;
    if after.t_ns - before.t_ns > max_gap_ns {
        return None;
    }
    let s = (t_ns - before.t_ns) as f64 / (after.t_ns - before.t_ns) as f64;
    Some(DVec3::from_array(before.position).lerp(DVec3::from_array(after.position), s))
}

/// The world positions of the demonstrator's hands at `t` (s on the demonstration's clock):
/// camera-frame positions are brought into the world through the scene camera's pose.
pub fn hands_at(
    demo: &Observation,
    path: &Path,
    scene: &Scene,
    t: f64,
) -> Result<Vec<(Hand, DVec3)>, RenderError> {
    let (a, b) = demo.time_range().ok_or_else(|| RenderError::Demo {
        path: path.to_path_buf(),
        message: "no hand samples".into(),
    })?;
    let (start, end) = (ns_to_s(a), ns_to_s(b));
    if !(t >= start && t <= end) {
        return Err(RenderError::TimeOutside {
            what: "the demonstration",
            path: path.to_path_buf(),
            t,
            start,
            end,
        });
    }
    let to_world = |p: DVec3| -> Result<DVec3, RenderError> {
        match demo.metadata.reference {
            Reference::World => Ok(p),
            Reference::Camera => {
                let cam = scene
                    .camera
                    .as_ref()
                    .ok_or_else(|| RenderError::NoSceneCamera {
                        path: scene.path.clone(),
                        why: "to bring camera-frame hand positions into the world",
                    })?;
                Ok(DVec3::from_array(cam.to_world(p.to_array())))
            }
        }
    };
    let t_ns = s_to_ns(t);
    // Bridge tracking gaps of up to a quarter second.
    let max_gap = 250_000_000;
    let mut out = Vec::new();
    for hand in Hand::BOTH {
        if let Some(p) = hand_at(demo.hand(hand), t_ns, max_gap) {
            out.push((hand, to_world(p)?));
        }
    }
    Ok(out)
}

/// Adds the demonstrator's hands at `t` to a frame as spheres (left blue, right green).
pub fn add_hands(
    frame: &mut DrawScene,
    demo: &Observation,
    path: &Path,
    scene: &Scene,
    t: f64,
) -> Result<usize, RenderError> {
    let hands = hands_at(demo, path, scene, t)?;
    for (hand, p) in &hands {
        let color = match hand {
            Hand::Left => LEFT_HAND,
            Hand::Right => RIGHT_HAND,
        };
        frame.add_marker(&format!("{} hand", hand.name()), *p, HAND_RADIUS, color);
    }
    Ok(hands.len())
}
