//! A demonstration's truth: what a synthetic or annotated recording knows beyond its
//! observation (sections with captions, contact and articulation events, the true layout,
//! camera and joints). Only evaluation reads it.

use super::{Hand, HandSample, ObjectTrack, TimeNs};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The caption of a ground-truth section that is not part of the task.
pub const NOTHING: &str = "nothing";

/// A ground-truth section of the demonstration with its caption.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Section {
    /// Start of the section.
    pub start_ns: TimeNs,
    /// End of the section.
    pub end_ns: TimeNs,
    /// One sentence describing the action, or [`NOTHING`] for unintended motion.
    pub caption: String,
    /// Index into the instructions of the instruction this section carries out, if any.
    #[serde(default)]
    pub instruction: Option<usize>,
}

impl Section {
    /// True for sections of unintended motion (caption "nothing").
    pub fn is_nothing(&self) -> bool {
        self.caption.trim().eq_ignore_ascii_case(NOTHING)
    }
}

/// Whether a contact began or ended.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ContactChange {
    /// The two entities started touching.
    Begin,
    /// The two entities stopped touching.
    End,
}

/// A change in contact between two named entities (e.g. "hand_right" and "cup").
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ContactEvent {
    /// When the contact changed.
    pub t_ns: TimeNs,
    /// Begin or end of the contact.
    pub change: ContactChange,
    /// First entity.
    pub a: String,
    /// Second entity.
    pub b: String,
}

/// A change of an articulation's discrete state (e.g. the door becomes "open").
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ArticulationEvent {
    /// When the state changed.
    pub t_ns: TimeNs,
    /// Articulation name (e.g. "door").
    pub name: String,
    /// The new state ("open" or "closed").
    pub state: String,
}

/// What really happened in a demonstration, when known: for synthetic or annotated
/// demonstrations only, and for evaluation only. No stage of the chain reads it.
///
/// In MCAP it lives under the topic prefix `/truth/` and in metadata keys that start with
/// `truth.` (see [`mcap`]); everything else in a file is observation.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
pub struct Truth {
    /// Times at which the action changes (contact transitions), ascending.
    #[serde(default)]
    pub change_points_ns: Vec<TimeNs>,
    /// Captioned sections in time order, including "nothing" sections.
    #[serde(default)]
    pub sections: Vec<Section>,
    /// Contact-state events in time order.
    #[serde(default)]
    pub contact_events: Vec<ContactEvent>,
    /// Articulation state changes in time order.
    #[serde(default)]
    pub articulation_events: Vec<ArticulationEvent>,
    /// The true object poses (`/truth/object/<name>`), in the observation's frame.
    #[serde(skip)]
    pub objects: Vec<ObjectTrack>,
    /// The true left-hand path (`/truth/hand/left`), where the observation's is noisy.
    #[serde(skip)]
    pub left: Vec<HandSample>,
    /// The true right-hand path (`/truth/hand/right`), where the observation's is noisy.
    #[serde(skip)]
    pub right: Vec<HandSample>,
    /// Further true facts, by key without the `truth.` prefix: `layout` (object placements),
    /// `camera_to_world` (the true camera pose), `joint.<articulation>` (the true joint),
    /// `script`, `params`.
    #[serde(skip)]
    pub keys: BTreeMap<String, String>,
}

/// The prefix of every truth topic in MCAP.
pub const TRUTH_TOPIC_PREFIX: &str = "/truth/";
/// The prefix of every truth key in a demonstration's metadata.
pub const TRUTH_KEY_PREFIX: &str = "truth.";

impl Truth {
    /// Mutable access to one hand's true path.
    pub fn hand_mut(&mut self, hand: Hand) -> &mut Vec<HandSample> {
        match hand {
            Hand::Left => &mut self.left,
            Hand::Right => &mut self.right,
        }
    }

    /// The true camera-to-world pose, when recorded.
    pub fn camera_to_world(&self) -> Option<&str> {
        self.keys.get("camera_to_world").map(String::as_str)
    }

    /// The true placement of objects (JSON `{"poses": {name: pose}}`), when recorded.
    pub fn layout(&self) -> Option<&str> {
        self.keys.get("layout").map(String::as_str)
    }

    /// The true joint of an articulation (JSON with `point_world`, `axis_world`,
    /// `prismatic`), when recorded.
    pub fn joint(&self, articulation: &str) -> Option<&str> {
        self.keys
            .get(&format!("joint.{articulation}"))
            .map(String::as_str)
    }
}
