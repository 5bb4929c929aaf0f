//! The `TaskModel` types (JSON): ordered steps, each an action with its object, surfaces,
//! target pose, articulation parameters and, when it came from a demonstration, its origin.

use crate::geom::Pose;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The action vocabulary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Action {
    /// Move the empty hand to a tool pose.
    MoveHand,
    /// Approach an object and close the fingers on it.
    GraspObject,
    /// Open the fingers and retreat.
    ReleaseObject,
    /// Carry the held object to a target pose.
    MoveObject,
    /// Lift the held object off a surface.
    DetachFromPlane,
    /// Lower the held object until it rests on a surface.
    AttachToPlane,
    /// Turn a held handle about a hinge, opening.
    OpenByRotate,
    /// Turn a held handle about a hinge, closing.
    CloseByRotate,
    /// Pull a held handle along a slide, opening.
    OpenBySlide,
    /// Push a held handle along a slide, closing.
    CloseBySlide,
}

impl Action {
    /// Which way a turning or sliding action moves its articulation: 1 opening, -1 closing,
    /// 0 for every other action.
    pub fn opening_sign(&self) -> f64 {
        match self {
            Action::OpenByRotate | Action::OpenBySlide => 1.0,
            Action::CloseByRotate | Action::CloseBySlide => -1.0,
            _ => 0.0,
        }
    }

    /// The action's name as written in task files.
    pub fn name(&self) -> &'static str {
        match self {
            Action::MoveHand => "move_hand",
            Action::GraspObject => "grasp_object",
            Action::ReleaseObject => "release_object",
            Action::MoveObject => "move_object",
            Action::DetachFromPlane => "detach_from_plane",
            Action::AttachToPlane => "attach_to_plane",
            Action::OpenByRotate => "open_by_rotate",
            Action::CloseByRotate => "close_by_rotate",
            Action::OpenBySlide => "open_by_slide",
            Action::CloseBySlide => "close_by_slide",
        }
    }
}

/// An articulation's joint as estimated (e.g. from a demonstration).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Joint {
    /// A hinge: the handle turns about `axis` through `point`, at `radius`, by `angle` (rad,
    /// right-handed about `axis` when opening).
    Revolute {
        /// Axis direction (world).
        axis: [f64; 3],
        /// A point on the axis (world, m).
        point: [f64; 3],
        /// Distance of the handle from the axis (m).
        radius: f64,
        /// Swept angle (rad).
        angle: f64,
    },
    /// A slide: the handle moves along `direction` by `travel` (m) when opening.
    Prismatic {
        /// Direction (world).
        direction: [f64; 3],
        /// Travel (m).
        travel: f64,
    },
}

/// Where a step came from in a demonstration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    /// The verbal instruction.
    pub instruction: String,
    /// Index of the matched section.
    pub section: usize,
    /// Start and end of the section (ns since the recording's start).
    pub time_span_ns: [u64; 2],
}

/// One step of a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    /// The action.
    pub action: Action,
    /// The object acted on (a grasp name of the scene, e.g. "cup" or "handle").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object: Option<String>,
    /// Surfaces involved (e.g. the plane detached from or attached to).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub surfaces: Vec<String>,
    /// Target pose: of the tool (move_hand, grasp_object) or of the object (move_object).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target: Option<Pose>,
    /// Distance (m): lift height for detach_from_plane, retreat for release_object, the
    /// longest descent for attach_to_plane.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// The joint of an articulated step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joint: Option<Joint>,
    /// Where the step came from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<Origin>,
}

/// A task: an ordered list of steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskModel {
    /// Task name.
    pub name: String,
    /// The steps, in order.
    pub steps: Vec<Step>,
}

/// A task file that could not be used.
#[derive(Debug, thiserror::Error)]
pub enum TaskError {
    /// The file cannot be read.
    #[error("{path}: cannot read task file: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a valid task model.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl TaskModel {
    /// Reads and checks a task file (JSON).
    pub fn load(path: &Path) -> Result<TaskModel, TaskError> {
        let text = std::fs::read_to_string(path).map_err(|source| TaskError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let invalid = |message: String| TaskError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        let task: TaskModel = serde_json::from_str(&text).map_err(|e| {
            let (line, col) = (e.line(), e.column());
            let at = text
                .lines()
                .nth(line.saturating_sub(1))
                .map(|l| {
                    let start = col.saturating_sub(3).min(l.len());
                    let end = (col + 8).min(l.len());
                    l.get(start..end).unwrap_or("")
                })
                .unwrap_or("");
            let non_finite = ["NaN", "Infinity", "nan", "inf"].iter().any(|t| at.contains(t));
            if non_finite {
                invalid(format!(
                    "non-finite number (NaN or infinity) at line {line} column {col}: task numbers must be finite"
                ))
            } else {
                invalid(e.to_string())
            }
        })?;
        task.check().map_err(invalid)?;
        Ok(task)
    }

    /// Checks what can be checked without a scene: non-empty, finite numbers, and each action
    /// has what it needs.
    pub fn check(&self) -> Result<(), String> {
        if self.steps.is_empty() {
            return Err("the task has no steps".into());
        }
        for (i, s) in self.steps.iter().enumerate() {
            let at = format!("step {i} ({})", s.action.name());
            if let Some(p) = &s.target {
                if !p.is_finite() {
                    return Err(format!("{at}: target pose has a non-finite number: {p:?}"));
                }
            }
            if let Some(d) = s.distance {
                if !(d.is_finite() && d >= 0.0) {
                    return Err(format!("{at}: distance must be finite and non-negative"));
                }
            }
            let needs_object = !matches!(s.action, Action::MoveHand);
            if needs_object && s.object.is_none() {
                return Err(format!("{at}: needs an object"));
            }
            match s.action {
                Action::MoveHand | Action::MoveObject if s.target.is_none() => {
                    return Err(format!("{at}: needs a target pose"));
                }
                Action::DetachFromPlane | Action::AttachToPlane if s.surfaces.is_empty() => {
                    return Err(format!("{at}: needs a surface"));
                }
                _ => {}
            }
            match (s.action, &s.joint) {
                (
                    Action::OpenByRotate | Action::CloseByRotate,
                    Some(Joint::Revolute {
                        axis,
                        point,
                        radius,
                        angle,
                    }),
                ) => {
                    let nums = axis.iter().chain(point).chain([radius, angle]);
                    if nums.clone().any(|v| !v.is_finite()) {
                        return Err(format!("{at}: the joint has a non-finite number"));
                    }
                    if axis.iter().map(|v| v * v).sum::<f64>() < 1e-12 {
                        return Err(format!("{at}: the joint axis is zero"));
                    }
                }
                (Action::OpenByRotate | Action::CloseByRotate, _) => {
                    return Err(format!("{at}: needs a revolute joint"));
                }
                (
                    Action::OpenBySlide | Action::CloseBySlide,
                    Some(Joint::Prismatic { direction, travel }),
                ) => {
                    if direction.iter().chain([travel]).any(|v| !v.is_finite()) {
                        return Err(format!("{at}: the joint has a non-finite number"));
                    }
                    if direction.iter().map(|v| v * v).sum::<f64>() < 1e-12 {
                        return Err(format!("{at}: the slide direction is zero"));
                    }
                }
                (Action::OpenBySlide | Action::CloseBySlide, _) => {
                    return Err(format!("{at}: needs a prismatic joint"));
                }
                _ => {}
            }
        }
        Ok(())
    }
}
