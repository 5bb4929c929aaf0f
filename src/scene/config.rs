//! What scene.toml holds: the physics, the robot, the objects, their grasps, articulations and surfaces, and the camera.

use super::*;

/// Physics settings.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Steps per simulated second.
    #[serde(default = "default_rate")]
    pub rate_hz: f64,
    /// Solver iterations per step.
    #[serde(default = "default_iterations")]
    pub solver_iterations: usize,
    /// Substeps of each step while the robot turns or slides an articulation (default:
    /// `solver_iterations`).
    #[serde(default)]
    pub articulation_substeps: Option<usize>,
    /// Solver passes in each of those substeps (default 1).
    #[serde(default = "default_passes")]
    pub articulation_passes: usize,
    /// Gravity (m/s²), world frame.
    #[serde(default = "default_gravity")]
    pub gravity: [f64; 3],
    /// Contact states shorter than this (s) are dropped from the contact-state sequence.
    #[serde(default = "default_debounce")]
    pub debounce_s: f64,
}

pub(super) fn default_rate() -> f64 {
    240.0
}
pub(super) fn default_iterations() -> usize {
    4
}
pub(super) fn default_passes() -> usize {
    1
}
pub(super) fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}
pub(super) fn default_debounce() -> f64 {
    0.1
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        PhysicsConfig {
            rate_hz: default_rate(),
            solver_iterations: default_iterations(),
            articulation_substeps: None,
            articulation_passes: default_passes(),
            gravity: default_gravity(),
            debounce_s: default_debounce(),
        }
    }
}

/// The robot, resolved: from a robot folder, with what the scene's `[robot]` sets over it.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// The URDF file: resolved against the scene file's folder where the scene names it, and
    /// against robot.toml's where the robot file does.
    pub urdf: PathBuf,
    /// Pose of the robot's root link in the world.
    #[serde(default)]
    pub base: Pose,
    /// The tool frame's link.
    pub tool_link: String,
    /// Links whose contacts count as the gripper's.
    pub gripper_links: Vec<String>,
    /// The driven finger joint (mimic joints follow it).
    pub finger_joint: String,
    /// The finger joint's open position (m; default its URDF upper limit).
    #[serde(default)]
    pub finger_open: Option<f64>,
    /// The finger joint's position at or below which the fingers count as closed on nothing
    /// (m; default its URDF lower limit).
    #[serde(default)]
    pub finger_closed: Option<f64>,
    /// Start positions of the arm joints, base first.
    pub home: Vec<f64>,
    /// Grip force limit of the finger motor (N).
    #[serde(default = "default_grip")]
    pub grip_force: f64,
    /// Friction coefficient of the gripper's links.
    #[serde(default = "default_pad_friction")]
    pub pad_friction: f64,
    /// Speed limit of the arm's joints (rad/s).
    #[serde(default = "default_max_joint_speed")]
    pub max_joint_speed: f64,
    /// The tool frame's offset at a grasp from the scene's grasp point, in the tool frame (m).
    #[serde(default)]
    pub grasp_offset: [f64; 3],
    /// How the skills move the robot.
    #[serde(default)]
    pub skills: crate::robot::SkillParams,
}

/// The robot a scene's `[robot]` table gives, paths resolved against `dir` (the scene file's
/// folder). With `robot = FOLDER`, the robot file's settings come first and every key of the
/// table is set over them (tables such as `[robot.skills]` key by key); without one, the
/// table gives every setting.
pub fn resolve_robot(section: &toml::Table, dir: &Path) -> Result<RobotConfig, String> {
    let mut section = section.clone();
    let mut table = toml::Table::new();
    if let Some(folder) = section.remove("robot") {
        let folder = folder
            .as_str()
            .ok_or("robot must be the path of a robot folder")?;
        table = robot_file_table(&dir.join(folder))
            .map_err(|e| format!("robot = {folder}: {e}"))?
            .0;
    }
    if let Some(urdf) = section.get("urdf").and_then(|u| u.as_str()) {
        let urdf = path_value(&dir.join(urdf)).map_err(|e| e.to_string())?;
        section.insert("urdf".into(), urdf);
    }
    overlay(&mut table, section);
    robot_from_table(table)
}

/// A robot folder's settings as a `[robot]` table (its URDF's path resolved), and where its
/// robot.toml is.
pub fn robot_file_table(
    folder: &Path,
) -> Result<(toml::Table, PathBuf), crate::robot::RobotFileError> {
    let (file, at) = crate::robot::RobotFile::load(folder)?;
    let invalid = |message: String| crate::robot::RobotFileError::Invalid {
        path: at.clone(),
        message,
    };
    let mut table = toml::Table::try_from(&file).map_err(|e| invalid(e.to_string()))?;
    table.remove("name");
    table.remove("source");
    table.insert(
        "urdf".into(),
        path_value(&file.urdf_path(&at)).map_err(invalid)?,
    );
    Ok((table, at))
}

/// The robot a `[robot]` table gives, every setting in it (defaults aside).
pub fn robot_from_table(table: toml::Table) -> Result<RobotConfig, String> {
    if let Some(skills) = table.get("skills") {
        skills
            .clone()
            .try_into::<crate::robot::SkillParams>()
            .map_err(|e| format!("[robot.skills]: {}", e.message()))?;
    }
    table.try_into().map_err(|e: toml::de::Error| {
        let message = e.message();
        match message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'))
        {
            Some(key) => format!(
                "[robot] needs {key}, or a robot folder (robot = \"../../robots/NAME\") that gives it"
            ),
            None => format!("[robot]: {message}"),
        }
    })
}

/// Sets every key of `over` over `into`, tables key by key.
fn overlay(into: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (into.get_mut(&key), value) {
            (Some(toml::Value::Table(inner)), toml::Value::Table(more)) => overlay(inner, more),
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}

fn path_value(p: &Path) -> Result<toml::Value, String> {
    p.to_str()
        .map(toml::Value::from)
        .ok_or_else(|| format!("{}: the path is not UTF-8", p.display()))
}

pub(super) fn default_grip() -> f64 {
    crate::robot::config::DEFAULT_GRIP_FORCE
}
pub(super) fn default_pad_friction() -> f64 {
    crate::robot::config::DEFAULT_PAD_FRICTION
}
pub(super) fn default_max_joint_speed() -> f64 {
    crate::robot::config::DEFAULT_MAX_JOINT_SPEED
}

/// A cylinder's size.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderSize {
    /// Radius (m).
    pub radius: f64,
    /// Height (m), along the object's z axis.
    pub height: f64,
}

/// An object of the scene: a URDF model or a primitive shape.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectConfig {
    /// Entity name (used in tasks and contact states).
    pub name: String,
    /// A URDF model, relative to the scene file.
    #[serde(default)]
    pub urdf: Option<PathBuf>,
    /// A box of these full sizes (m).
    #[serde(default, rename = "box")]
    pub box_size: Option<[f64; 3]>,
    /// An upright cylinder.
    #[serde(default)]
    pub cylinder: Option<CylinderSize>,
    /// A sphere of this radius (m).
    #[serde(default)]
    pub sphere: Option<f64>,
    /// Placement in the world (for a URDF, of its root link).
    pub pose: Pose,
    /// Whether the object (for a URDF, its root link) is fixed in the world.
    #[serde(default)]
    pub fixed: bool,
    /// Mass (kg) of a free primitive object.
    #[serde(default)]
    pub mass: Option<f64>,
    /// Friction coefficient.
    #[serde(default = "default_friction")]
    pub friction: f64,
}

pub(super) fn default_friction() -> f64 {
    0.7
}

/// Where and how an object is grasped.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspConfig {
    /// The name tasks use (e.g. "cup", "handle").
    pub name: String,
    /// The object.
    pub object: String,
    /// The object's link (URDF objects), default its root.
    #[serde(default)]
    pub link: Option<String>,
    /// Grasp point in the link frame.
    pub point: [f64; 3],
    /// Approach direction of the tool in the link frame.
    pub approach: [f64; 3],
    /// How far (degrees, either way) the grasp may be turned about the fingers' closing axis,
    /// where the given pose leaves the arm no clear way: pads on a bar or on two parallel faces
    /// keep their contacts when so turned. 0 keeps the given approach.
    #[serde(default = "default_grasp_turn")]
    pub turn_deg: f64,
}

pub(super) fn default_grasp_turn() -> f64 {
    40.0
}

/// An articulation with discrete states.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArticulationConfig {
    /// Name in contact states (e.g. "door").
    pub name: String,
    /// The URDF object.
    pub object: String,
    /// Its joint.
    pub joint: String,
    /// "closed" at or below this angle (degrees; metres for prismatic joints, which may
    /// name it `closed_max_m`).
    #[serde(alias = "closed_max_m")]
    pub closed_max_deg: f64,
    /// "open" at or above this angle (or opening, `open_min_m`).
    #[serde(alias = "open_min_m")]
    pub open_min_deg: f64,
    /// Dry friction at the joint (N m or N).
    #[serde(default)]
    pub friction: f64,
    /// How far (degrees) the robot may open a revolute articulation beyond what the task
    /// asks, where its arm must reach through the opening later and would not fit; unset,
    /// no farther than asked.
    #[serde(default)]
    pub passage_deg: Option<f64>,
}

/// A named surface: an object, or one named collision element of a URDF object.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SurfaceConfig {
    /// Surface name (e.g. "table_top").
    pub name: String,
    /// The object.
    pub object: String,
    /// The collision element's name in the object's URDF.
    #[serde(default)]
    pub collision: Option<String>,
}

/// A pinhole camera: intrinsics (pixels) and pose. The camera frame follows OpenCV: x right,
/// y down, z forward.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// Focal length along x (px).
    pub fx: f64,
    /// Focal length along y (px).
    pub fy: f64,
    /// Principal point x (px).
    pub cx: f64,
    /// Principal point y (px).
    pub cy: f64,
    /// Camera centre in the world (m).
    pub position: [f64; 3],
    /// A world point on the optical axis.
    #[serde(default)]
    pub look_at: Option<[f64; 3]>,
    /// Alternatively, the camera orientation as roll, pitch, yaw of the camera frame.
    #[serde(default)]
    pub rpy: Option<[f64; 3]>,
}

/// The contents of `scene.toml`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneConfig {
    /// Scene name.
    pub name: String,
    /// Physics settings.
    #[serde(default)]
    pub physics: PhysicsConfig,
    /// The robot: a robot folder and where its base stands, and settings over the folder's
    /// ([`resolve_robot`]).
    pub robot: Option<toml::Table>,
    /// Objects.
    #[serde(default)]
    pub objects: Vec<ObjectConfig>,
    /// Grasps.
    #[serde(default)]
    pub grasps: Vec<GraspConfig>,
    /// Articulations.
    #[serde(default)]
    pub articulations: Vec<ArticulationConfig>,
    /// Named surfaces.
    #[serde(default)]
    pub surfaces: Vec<SurfaceConfig>,
    /// The camera.
    pub camera: Option<CameraConfig>,
}
