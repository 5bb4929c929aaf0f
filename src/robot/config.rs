//! A robot folder: `robots/<name>/robot.toml` beside (or pointing to) the robot's URDF, with
//! what lfo needs to drive it: the tool frame, the gripper's links and finger joint, the home
//! posture, the grip, and the joints' speed limit.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The file a robot folder holds.
pub const ROBOT_FILE: &str = "robot.toml";

/// Default grip force limit of the finger motor (N).
pub const DEFAULT_GRIP_FORCE: f64 = 20.0;
/// Default friction coefficient of the gripper's links.
pub const DEFAULT_PAD_FRICTION: f64 = 1.0;
/// Default speed limit of the arm's joints (rad/s, or m/s for prismatic ones): the Panda's
/// slowest joints (2.175 rad/s) with a margin.
pub const DEFAULT_MAX_JOINT_SPEED: f64 = 2.5;

fn default_grip() -> f64 {
    DEFAULT_GRIP_FORCE
}
fn default_pad_friction() -> f64 {
    DEFAULT_PAD_FRICTION
}
fn default_max_joint_speed() -> f64 {
    DEFAULT_MAX_JOINT_SPEED
}

/// How the skills move this robot: speeds, approach and retreat distances, and the clearance
/// kept on free moves. `[skills]` in robot.toml overrides any of them; the defaults suit a
/// Panda-sized arm at a kitchen counter.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SkillParams {
    /// Tool speed of free moves (m/s).
    pub free_speed: f64,
    /// Peak joint speed of free moves in joint space (rad/s).
    pub joint_rate: f64,
    /// Peak tool speed when carrying an object (m/s).
    pub carry_speed: f64,
    /// Peak tool speed when turning or sliding a handle (m/s).
    pub turn_speed: f64,
    /// Tool speed of contact moves: lowering an object onto a surface (m/s).
    pub contact_speed: f64,
    /// Tool speed of lifting an object off a surface (m/s).
    pub lift_speed: f64,
    /// Tool speed of a grasp's last approach, from the pre-grasp pose to the grasp pose (m/s).
    pub approach_speed: f64,
    /// Approach distance before a grasp (m).
    pub approach: f64,
    /// Retreat after a release where the step gives none (m).
    pub retreat: f64,
    /// Lift of detach_from_plane where the step gives none (m).
    pub lift: f64,
    /// Longest descent of attach_to_plane where the step gives none (m).
    pub descent: f64,
    /// Clearance kept between the arm and the scene on free moves (m).
    pub free_clearance: f64,
    /// How many times a turn may let go of the handle and take it again when the arm runs out
    /// of room.
    pub max_regrasps: usize,
    /// The farthest (m) the hinge a turn feels may lie from the task's for the rest of the turn
    /// to go about it (a compliant wrist); 0: the robot turns about the task's hinge only.
    pub feel_hinge: f64,
}

impl Default for SkillParams {
    fn default() -> Self {
        SkillParams {
            free_speed: 0.5,
            joint_rate: 2.0,
            carry_speed: 0.25,
            turn_speed: 0.3,
            contact_speed: 0.06,
            lift_speed: 0.16,
            approach_speed: 0.12,
            approach: 0.08,
            retreat: 0.1,
            lift: 0.08,
            descent: 0.15,
            free_clearance: 0.01,
            max_regrasps: 2,
            feel_hinge: 0.10,
        }
    }
}

impl SkillParams {
    /// The values that make no sense: speeds and distances that are not positive and finite.
    pub fn check(&self) -> Result<(), String> {
        let all = [
            ("free_speed", self.free_speed),
            ("joint_rate", self.joint_rate),
            ("carry_speed", self.carry_speed),
            ("turn_speed", self.turn_speed),
            ("contact_speed", self.contact_speed),
            ("lift_speed", self.lift_speed),
            ("approach_speed", self.approach_speed),
            ("approach", self.approach),
            ("retreat", self.retreat),
            ("lift", self.lift),
            ("descent", self.descent),
            ("free_clearance", self.free_clearance),
        ];
        if let Some((k, v)) = all.iter().find(|(_, v)| !(v.is_finite() && *v > 0.0)) {
            return Err(format!("skills.{k} must be positive, got {v}"));
        }
        if !(self.feel_hinge.is_finite() && self.feel_hinge >= 0.0) {
            return Err(format!(
                "skills.feel_hinge must be 0 or more, got {}",
                self.feel_hinge
            ));
        }
        Ok(())
    }
}

/// The farthest (m) a robot's grasp offset may move its tool from a scene's grasp point.
pub const MAX_GRASP_OFFSET: f64 = 0.05;

/// Checks a grasp offset: finite and within [`MAX_GRASP_OFFSET`].
pub fn check_grasp_offset(o: [f64; 3]) -> Result<(), String> {
    let n = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt();
    if n.is_finite() && n <= MAX_GRASP_OFFSET {
        Ok(())
    } else {
        Err(format!(
            "grasp_offset {o:?} must be finite and within {MAX_GRASP_OFFSET} m of the grasp point"
        ))
    }
}

/// What `robot.toml` holds.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// The robot's name.
    pub name: String,
    /// Where it comes from and under what license, in words.
    #[serde(default)]
    pub source: String,
    /// The URDF file, relative to `robot.toml`.
    pub urdf: PathBuf,
    /// The tool frame's link: the point between the fingertips that grasps are aimed with.
    pub tool_link: String,
    /// Links whose contacts count as the gripper's; the robot's other links count as "robot".
    pub gripper_links: Vec<String>,
    /// The driven finger joint: prismatic, closing towards its lower limit (mimic joints
    /// follow it).
    pub finger_joint: String,
    /// The finger joint's open position (m; default its URDF upper limit).
    #[serde(default)]
    pub finger_open: Option<f64>,
    /// The finger joint's position at or below which the fingers count as closed on nothing
    /// (m; default its URDF lower limit).
    #[serde(default)]
    pub finger_closed: Option<f64>,
    /// Start positions of the arm joints, base first (rad or m).
    pub home: Vec<f64>,
    /// Grip force limit of the finger motor (N).
    #[serde(default = "default_grip")]
    pub grip_force: f64,
    /// Friction coefficient of the gripper's links.
    #[serde(default = "default_pad_friction")]
    pub pad_friction: f64,
    /// Speed limit of the arm's joints (rad/s): planned motions are slowed to keep within it.
    #[serde(default = "default_max_joint_speed")]
    pub max_joint_speed: f64,
    /// Where this robot's tool frame stands at a grasp, from the task's grasp pose, in the
    /// tool frame (m; z along the approach): for fingers that hold best deeper or shallower.
    /// Task models stay robot-independent: only the simulation applies it.
    #[serde(default)]
    pub grasp_offset: [f64; 3],
    /// How the skills move the robot (`[skills]`; defaults where not given).
    #[serde(default)]
    pub skills: SkillParams,
}

/// A robot file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum RobotFileError {
    /// The file cannot be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a robot file, or its values make no sense.
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl RobotFile {
    /// Reads a robot folder's `robot.toml` (or a `.toml` file given itself); returns it and
    /// the file's path.
    pub fn load(path: &Path) -> Result<(RobotFile, PathBuf), RobotFileError> {
        let file = if path.extension().is_some_and(|e| e == "toml") {
            path.to_path_buf()
        } else {
            path.join(ROBOT_FILE)
        };
        let text = std::fs::read_to_string(&file).map_err(|source| RobotFileError::Read {
            path: file.clone(),
            source,
        })?;
        let invalid = |message: String| RobotFileError::Invalid {
            path: file.clone(),
            message,
        };
        let robot: RobotFile =
            toml::from_str(&text).map_err(|e| invalid(crate::io::toml_message(&e)))?;
        robot.check().map_err(invalid)?;
        Ok((robot, file))
    }

    /// The URDF's path, given where `robot.toml` is.
    pub fn urdf_path(&self, file: &Path) -> PathBuf {
        file.parent().unwrap_or(Path::new(".")).join(&self.urdf)
    }

    /// The values that make no sense whatever the URDF: non-finite or non-positive numbers.
    fn check(&self) -> Result<(), String> {
        if self.home.iter().any(|q| !q.is_finite()) {
            return Err("home has a non-finite value".into());
        }
        if !(self.grip_force.is_finite() && self.grip_force > 0.0) {
            return Err(format!(
                "grip_force must be positive, got {}",
                self.grip_force
            ));
        }
        if !(self.pad_friction.is_finite() && self.pad_friction >= 0.0) {
            return Err(format!(
                "pad_friction must be non-negative, got {}",
                self.pad_friction
            ));
        }
        check_grasp_offset(self.grasp_offset)?;
        if !(self.max_joint_speed.is_finite() && self.max_joint_speed > 0.0) {
            return Err(format!(
                "max_joint_speed must be positive, got {}",
                self.max_joint_speed
            ));
        }
        self.skills.check()
    }
}
