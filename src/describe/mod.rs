//! Describing segments (the paper's pi_theta): one sentence per segment of a split
//! demonstration, or "nothing" for unintended motion.
//!
//! [`kinematic`] describes from the hand trajectory and the scene's objects alone; [`onnx`]
//! runs a learned captioner (an ONNX model) on the [`features`] of each segment. Every
//! describer also reports the structured [`Event`] behind its sentence, which task extraction
//! turns into steps: the kinematic describer from its own tracking, the learned one by
//! reading its words with [`grammar`].

pub mod eval;
pub mod features;
pub mod grammar;
pub mod kinematic;
pub mod onnx;

use crate::demo::PathPoint;
use crate::demo::{Hand, Observation, Reference};
use crate::geom::Iso3;
use crate::scene::tracked::Tracked;
use crate::scene::Scene;
use crate::split::Segment;
use rapier3d::glamx::DVec3;
use serde::{Deserialize, Serialize};

pub use kinematic::KinematicDescriber;
pub use onnx::{Backend, OnnxDescriber};

/// What the hand did in one segment, as inferred by a describer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    /// The hand arrived at a grasp of the scene (e.g. "cup", "handle").
    Reach {
        /// The grasp name.
        grasp: String,
    },
    /// The hand lifted a held object off a surface.
    Take {
        /// The grasp name of the object.
        grasp: String,
        /// The surface it left.
        surface: String,
    },
    /// The hand moved a held object without putting it down.
    Carry {
        /// The grasp name of the object.
        grasp: String,
    },
    /// The hand put a held object down on a surface and let go.
    Put {
        /// The grasp name of the object.
        grasp: String,
        /// The surface it now rests on.
        surface: String,
        /// Where the object's centre came to rest (world, m).
        position: [f64; 3],
    },
    /// The hand turned a held handle, opening its articulation.
    Open {
        /// The handle's grasp name.
        grasp: String,
        /// The articulation.
        articulation: String,
    },
    /// The hand turned a held handle, closing its articulation.
    Close {
        /// The handle's grasp name.
        grasp: String,
        /// The articulation.
        articulation: String,
    },
}

impl Event {
    /// Whether the hand acted on something (took, put, opened or closed it), not only moved.
    pub fn is_action(&self) -> bool {
        !matches!(self, Event::Reach { .. } | Event::Carry { .. })
    }
}

/// One segment's description.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Description {
    /// Index of the segment.
    pub segment: usize,
    /// The sentence, or "nothing".
    pub text: String,
    /// The event behind the sentence, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub event: Option<Event>,
}

/// A describer could not describe a demonstration.
#[derive(Debug, thiserror::Error)]
pub enum DescribeError {
    /// The hand path or scene is unusable.
    #[error("{0}")]
    Input(String),
}

/// Describes each segment of a split demonstration.
pub trait Describer {
    /// One description per segment, in order, from the world-frame hand path.
    fn describe(
        &self,
        path: &[PathPoint],
        segments: &[Segment],
        scene: &Scene,
    ) -> Result<Vec<Description>, DescribeError>;

    /// Like [`Describer::describe`], also seeing what the recording's object tracks show
    /// (how far the parts stood open, where the objects stood); a describer that cannot use them describes from the hand path alone.
    fn describe_seen(
        &self,
        path: &[PathPoint],
        tracked: &Tracked,
        segments: &[Segment],
        scene: &Scene,
    ) -> Result<Vec<Description>, DescribeError> {
        let _ = tracked;
        self.describe(path, segments, scene)
    }
}

/// The hand whose path the chain follows: the right hand if tracked, else the left.
pub fn task_hand(demo: &Observation) -> Option<Hand> {
    if !demo.right.is_empty() {
        Some(Hand::Right)
    } else if !demo.left.is_empty() {
        Some(Hand::Left)
    } else {
        None
    }
}

/// The camera-to-world transform of a recording: as registration refined it, else its
/// calibration (`extra["camera_to_world"]`), else the scene's camera.
pub fn camera_to_world(demo: &Observation, scene: &Scene) -> Result<Iso3, String> {
    if let Some(refined) = scene.recording_camera {
        return Ok(refined);
    }
    if let Some(calibrated) = demo.metadata.calibration()? {
        return Ok(calibrated);
    }
    let scene_camera = scene.camera.as_ref().map(|c| c.camera_to_world).ok_or_else(|| {
        "positions are in the camera frame, but neither the recording nor the scene gives the camera pose".to_string()
    })?;
    Ok(match demo.metadata.floor_estimate() {
        Some(f) => f.level(&scene_camera),
        None => scene_camera,
    })
}

/// The task hand's path in the world frame (samples with zero confidence are dropped).
pub fn hand_path_world(demo: &Observation, scene: &Scene) -> Result<Vec<PathPoint>, String> {
    let hand = task_hand(demo).ok_or("the demonstration has no hand samples")?;
    let to_world = match demo.metadata.reference {
        Reference::World => None,
        Reference::Camera => Some(camera_to_world(demo, scene)?),
    };
    Ok(demo
        .hand(hand)
        .iter()
        .filter(|s| s.confidence > 0.0 && s.position.iter().all(|v| v.is_finite()))
        .map(|s| PathPoint {
            t_ns: s.t_ns,
            position: match &to_world {
                Some(t) => (*t * DVec3::from_array(s.position)).to_array(),
                None => s.position,
            },
        })
        .collect())
}

/// The points of `path` within a segment's time span.
pub fn segment_points<'a>(path: &'a [PathPoint], segment: &Segment) -> &'a [PathPoint] {
    let lo = path.partition_point(|p| p.t_ns < segment.start_ns);
    let hi = path.partition_point(|p| p.t_ns <= segment.end_ns);
    &path[lo..hi.max(lo)]
}
