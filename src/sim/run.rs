//! What a simulation run produces: its options, each step's outcome, the sampled trajectories,
//! the bodies' shapes, the contact-state timeline, and a summary of it.

use super::contacts::{ContactEvent, ContactState, StateSpan};
use crate::geom::Pose;
use crate::task::Action;
use serde::{Deserialize, Serialize};

/// Handle slip (m) above which a grasp counts as failed.
pub const SLIP_LIMIT: f64 = 0.005;

/// Options of a run.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Contact states shorter than this (s) are dropped from the sequence; default from the
    /// scene.
    pub debounce_s: Option<f64>,
    /// Samples of trajectories per simulated second.
    pub sample_hz: f64,
    /// Slip (m) above which a held object counts as slipping out of the grasp.
    pub slip_limit: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            debounce_s: None,
            sample_hz: 60.0,
            slip_limit: SLIP_LIMIT,
        }
    }
}

/// What became of one step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepOutcome {
    /// Index in the task.
    pub index: usize,
    /// The action.
    pub action: Action,
    /// The object, if any.
    pub object: Option<String>,
    /// Whether the step did what it should.
    pub ok: bool,
    /// What happened, in words.
    pub message: String,
    /// Start time (s).
    pub start: f64,
    /// End time (s).
    pub end: f64,
    /// Largest slip of the held object in the gripper during the step (mm).
    pub max_slip_mm: f64,
}

/// One sample of the run's trajectories.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Simulated time (s).
    pub time: f64,
    /// Arm joint positions (rad), in `SimRun::joint_names` order.
    pub joints: Vec<f64>,
    /// Finger joint position (m).
    pub finger: f64,
    /// Tool pose.
    pub tool: Pose,
    /// Pose of each body, in `SimRun::bodies` order.
    pub bodies: Vec<Pose>,
    /// Position of each articulation (rad or m), in `SimRun::articulations` order.
    pub articulations: Vec<f64>,
}

/// A shape attached to a body, for drawing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeGeometry {
    /// A box with full sizes (m).
    Box {
        /// Sizes.
        size: [f64; 3],
    },
    /// A cylinder along its local z axis.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Height.
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A capsule along its local z axis (`height` between the sphere centres).
    Capsule {
        /// Radius.
        radius: f64,
        /// Height.
        height: f64,
    },
    /// A triangle mesh (convex hull), vertices in triples.
    Mesh {
        /// Triangle vertices.
        triangles: Vec<[f64; 3]>,
    },
}

/// A body of the run and its shapes, for drawing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyGeometry {
    /// Frame name: `robot/<link>`, `<object>/<link>` or `<object>`.
    pub name: String,
    /// The shapes, each with its pose in the body frame.
    pub shapes: Vec<(Pose, ShapeGeometry)>,
}

/// What happened in one run: the `SimRun` artifact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimRun {
    /// Task name.
    pub task: String,
    /// Scene name.
    pub scene: String,
    /// Time step (s).
    pub dt: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Whether every step succeeded.
    pub success: bool,
    /// The first failure, in words.
    pub failure: Option<String>,
    /// Outcome of each step that ran.
    pub outcomes: Vec<StepOutcome>,
    /// Arm joint names.
    pub joint_names: Vec<String>,
    /// Articulation names.
    pub articulations: Vec<String>,
    /// Bodies with their shapes.
    pub bodies: Vec<BodyGeometry>,
    /// Sampled trajectories.
    pub samples: Vec<Sample>,
    /// Raw contact events.
    pub contact_events: Vec<ContactEvent>,
    /// The debounced contact-state sequence with time spans.
    pub contact_states: Vec<StateSpan>,
    /// Final pose of every object (URDF objects: their root), by name.
    pub final_object_poses: Vec<(String, Pose)>,
    /// Final position of each articulation (rad or m), by name.
    pub final_articulations: Vec<(String, f64)>,
}

/// A run without its trajectories and geometry, for printing.
#[derive(Clone, Debug, Serialize)]
pub struct SimSummary<'a> {
    /// Task name.
    pub task: &'a str,
    /// Scene name.
    pub scene: &'a str,
    /// Time step (s).
    pub dt: f64,
    /// Physics steps.
    pub steps: u64,
    /// Whether every step succeeded.
    pub success: bool,
    /// The first failure.
    pub failure: &'a Option<String>,
    /// Step outcomes.
    pub outcomes: &'a [StepOutcome],
    /// The contact-state sequence.
    pub contact_states: &'a [StateSpan],
    /// Final object poses.
    pub final_object_poses: &'a [(String, Pose)],
    /// Final articulation positions.
    pub final_articulations: &'a [(String, f64)],
}

impl SimRun {
    /// The run without trajectories and geometry.
    pub fn summary(&self) -> SimSummary<'_> {
        SimSummary {
            task: &self.task,
            scene: &self.scene,
            dt: self.dt,
            steps: self.steps,
            success: self.success,
            failure: &self.failure,
            outcomes: &self.outcomes,
            contact_states: &self.contact_states,
            final_object_poses: &self.final_object_poses,
            final_articulations: &self.final_articulations,
        }
    }

    /// The contact-state sequence without time spans.
    pub fn sequence(&self) -> Vec<ContactState> {
        self.contact_states
            .iter()
            .map(|s| s.state.clone())
            .collect()
    }

    /// Final pose of an object.
    pub fn final_pose(&self, name: &str) -> Option<Pose> {
        self.final_object_poses
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, p)| *p)
    }

    /// Final position of an articulation.
    pub fn final_articulation(&self, name: &str) -> Option<f64> {
        self.final_articulations
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, a)| *a)
    }
}
