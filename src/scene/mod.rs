//! Scenes: what exists before a run. A scene file (`scene.toml`) names the robot (a robot
//! folder, or a URDF with its settings, and its base pose), the objects (URDF models or primitive shapes, fixed or free, with mass and
//! friction) and their placements, where objects are grasped, the articulations (e.g. a
//! microwave door) with their open/closed thresholds, named surfaces, and a camera with its
//! intrinsics and pose. A [`Scene`] is loaded once (files parsed, meshes turned into convex
//! hulls) and serves many simulation runs.

use crate::geom::Iso3;
use crate::geom::{tool_rotation, Pose};
use crate::robot::{load_urdf, UrdfError, UrdfModel};

pub mod geometry;
pub mod register;
pub mod tracked;
pub use geometry::{
    container_name, enclosed, footprint_radius, half_height, rim_height, slid_surface_top,
    surface_articulation, surface_entity, surface_slide, surface_top, surface_top_at_zero,
    surface_under, surfaces_over,
};
use rapier3d::glamx::{DQuat, DVec3};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod config;

pub use config::*;

/// A scene that could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The scene file cannot be read.
    #[error("{path}: cannot read scene file: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The scene file is not valid TOML for a scene, or is inconsistent.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A URDF named by the scene is unusable.
    #[error(transparent)]
    Urdf(#[from] UrdfError),
}

/// A pinhole camera with its pose, ready for queries.
#[derive(Clone, Debug)]
pub struct Camera {
    /// The configuration.
    pub config: CameraConfig,
    /// Camera-to-world transform (OpenCV camera frame).
    pub camera_to_world: Iso3,
}

impl Camera {
    fn new(config: CameraConfig) -> Result<Camera, String> {
        let eye = DVec3::from_array(config.position);
        let rot = match (config.look_at, config.rpy) {
            (Some(_), Some(_)) => return Err("camera: give look_at or rpy, not both".into()),
            (None, None) => return Err("camera: give look_at or rpy".into()),
            (None, Some(rpy)) => crate::geom::rpy_to_quat(rpy),
            (Some(t), None) => {
                let z = (DVec3::from_array(t) - eye).normalize_or_zero();
                if z == DVec3::ZERO {
                    return Err("camera: look_at equals position".into());
                }
                let mut x = z.cross(DVec3::Z);
                if x.length() < 1e-6 {
                    x = DVec3::X;
                }
                let x = x.normalize();
                let y = z.cross(x);
                DQuat::from_mat3(&rapier3d::glamx::DMat3::from_cols(x, y, z)).normalize()
            }
        };
        let ok = [config.fx, config.fy, config.cx, config.cy]
            .iter()
            .all(|v| v.is_finite())
            && config.fx > 0.0
            && config.fy > 0.0
            && config.width > 0
            && config.height > 0;
        if !ok || !eye.is_finite() {
            return Err("camera: intrinsics must be positive and finite".into());
        }
        Ok(Camera {
            config,
            camera_to_world: Iso3::from_parts(eye, rot),
        })
    }

    /// A point in the camera frame (m) in world coordinates.
    pub fn to_world(&self, p_camera: [f64; 3]) -> [f64; 3] {
        (self.camera_to_world * DVec3::from_array(p_camera)).to_array()
    }

    /// A world point in the camera frame.
    pub fn to_camera(&self, p_world: [f64; 3]) -> [f64; 3] {
        self.camera_to_world
            .inverse_transform_point(DVec3::from_array(p_world))
            .to_array()
    }

    /// The pixel of a world point, or `None` behind the camera.
    pub fn project(&self, p_world: [f64; 3]) -> Option<[f64; 2]> {
        let c = self.to_camera(p_world);
        if c[2] <= 1e-9 {
            return None;
        }
        let k = &self.config;
        Some([k.fx * c[0] / c[2] + k.cx, k.fy * c[1] / c[2] + k.cy])
    }
}

/// A loaded object.
#[derive(Clone, Debug)]
pub struct SceneObject {
    /// Its configuration.
    pub config: ObjectConfig,
    /// Its URDF model, for URDF objects.
    pub model: Option<UrdfModel>,
}

/// A loaded scene: configuration, robot and object models, camera. Immutable; serves many runs.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The scene file.
    pub path: PathBuf,
    /// Its contents.
    pub config: SceneConfig,
    /// The robot's model.
    pub robot: UrdfModel,
    /// The robot's configuration.
    pub robot_config: RobotConfig,
    /// The objects, in file order.
    pub objects: Vec<SceneObject>,
    /// The camera, when the scene has one.
    pub camera: Option<Camera>,
    /// The camera-to-world pose of the recording this scene was registered to, as
    /// registration refined its calibration (see [`register`]); none before registration or
    /// for a recording in world coordinates.
    pub recording_camera: Option<Iso3>,
}

/// The finger joint's closed and open positions: the robot's settings, else the joint's URDF
/// limits.
pub fn finger_range(rc: &RobotConfig, joint: &rapier3d_urdf::urdf_rs::Joint) -> (f64, f64) {
    (
        rc.finger_closed.unwrap_or(joint.limit.lower),
        rc.finger_open.unwrap_or(joint.limit.upper),
    )
}

/// The hinge (or slide) of an articulation in world coordinates at the scene's start.
#[derive(Clone, Copy, Debug)]
pub struct JointAxisWorld {
    /// A point on the axis.
    pub point: [f64; 3],
    /// Unit direction.
    pub axis: [f64; 3],
    /// Whether the joint is prismatic.
    pub prismatic: bool,
    /// The joint's limits (rad or m), lower and upper.
    pub range: [f64; 2],
}

impl JointAxisWorld {
    /// +1 where the joint opens the positive way about (or along) its axis, -1 where it opens
    /// the negative way (its range reaches farther below zero than above).
    pub fn opening_sign(&self) -> f64 {
        if -self.range[0] > self.range[1] {
            -1.0
        } else {
            1.0
        }
    }
}

impl Scene {
    /// Loads a scene from a folder holding `scene.toml`, or from a scene file.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        let file = if path.is_dir() {
            path.join("scene.toml")
        } else {
            path.to_path_buf()
        };
        let text = std::fs::read_to_string(&file).map_err(|source| SceneError::Read {
            path: file.clone(),
            source,
        })?;
        let invalid = |message: String| SceneError::Invalid {
            path: file.clone(),
            message,
        };
        let config: SceneConfig =
            toml::from_str(&text).map_err(|e| invalid(crate::io::toml_message(&e)))?;
        let dir = file.parent().unwrap_or(Path::new("."));
        let robot_config = config
            .robot
            .as_ref()
            .ok_or_else(|| invalid("the scene has no [robot]".into()))
            .and_then(|r| resolve_robot(r, dir).map_err(invalid))?;
        let p = &config.physics;
        if !(p.rate_hz.is_finite() && p.rate_hz >= 30.0 && p.rate_hz <= 10_000.0) {
            return Err(invalid(format!(
                "physics.rate_hz must be between 30 and 10000, got {}",
                p.rate_hz
            )));
        }
        if p.solver_iterations == 0
            || p.articulation_substeps == Some(0)
            || p.articulation_passes == 0
            || p.debounce_s.is_nan()
            || p.debounce_s < 0.0
            || p.gravity.iter().any(|g| !g.is_finite())
        {
            return Err(invalid(
                "physics: solver_iterations, articulation_substeps and articulation_passes must be positive, debounce_s non-negative, gravity finite".into(),
            ));
        }
        let robot = load_urdf(&robot_config.urdf)?;
        // A setting from a robot folder is named with the folder it comes from.
        let from = match config.robot.as_ref().and_then(|r| r.get("robot")) {
            Some(folder) => format!("robot = {}: ", folder.as_str().unwrap_or_default()),
            None => String::new(),
        };
        check_robot(&robot, &robot_config).map_err(|m| invalid(format!("{from}{m}")))?;
        let mut objects = Vec::new();
        let mut names = vec!["gripper".to_string(), "robot".to_string()];
        for o in &config.objects {
            if names.contains(&o.name) {
                return Err(invalid(format!("object name '{}' is used twice", o.name)));
            }
            names.push(o.name.clone());
            let kinds = [
                o.urdf.is_some(),
                o.box_size.is_some(),
                o.cylinder.is_some(),
                o.sphere.is_some(),
            ]
            .iter()
            .filter(|k| **k)
            .count();
            if kinds != 1 {
                return Err(invalid(format!(
                    "object '{}' needs exactly one of urdf, box, cylinder, sphere",
                    o.name
                )));
            }
            if !o.pose.is_finite() {
                return Err(invalid(format!(
                    "object '{}' has a non-finite pose",
                    o.name
                )));
            }
            let positive = |v: f64| v.is_finite() && v > 0.0;
            let sizes_ok = o.box_size.is_none_or(|b| b.iter().all(|v| positive(*v)))
                && o.cylinder
                    .is_none_or(|c| positive(c.radius) && positive(c.height))
                && o.sphere.is_none_or(positive);
            if !sizes_ok {
                return Err(invalid(format!("object '{}' needs positive sizes", o.name)));
            }
            if o.urdf.is_none() && !o.fixed && !o.mass.is_some_and(positive) {
                return Err(invalid(format!(
                    "free object '{}' needs a positive mass",
                    o.name
                )));
            }
            let model = match &o.urdf {
                Some(u) => Some(load_urdf(&dir.join(u))?),
                None => None,
            };
            objects.push(SceneObject {
                config: o.clone(),
                model,
            });
        }
        let scene_object = |name: &str| objects.iter().find(|o| o.config.name == name);
        for g in &config.grasps {
            let o = scene_object(&g.object).ok_or_else(|| {
                invalid(format!(
                    "grasp '{}' names unknown object '{}'",
                    g.name, g.object
                ))
            })?;
            if let Some(l) = &g.link {
                if o.model.as_ref().and_then(|m| m.link_index(l)).is_none() {
                    return Err(invalid(format!(
                        "grasp '{}' names link '{l}', which object '{}' does not have",
                        g.name, g.object
                    )));
                }
            }
            if DVec3::from_array(g.approach).length() < 1e-9 {
                return Err(invalid(format!("grasp '{}' has a zero approach", g.name)));
            }
            if !(0.0..=90.0).contains(&g.turn_deg) {
                return Err(invalid(format!(
                    "grasp '{}' has turn_deg = {}; it must be between 0 and 90 degrees",
                    g.name, g.turn_deg
                )));
            }
        }
        for a in &config.articulations {
            let m = scene_object(&a.object)
                .and_then(|o| o.model.as_ref())
                .ok_or_else(|| {
                    invalid(format!(
                        "articulation '{}' names '{}', which is not a URDF object",
                        a.name, a.object
                    ))
                })?;
            if m.joint_index(&a.joint).is_none() {
                return Err(invalid(format!(
                    "articulation '{}' names joint '{}', which {} does not have",
                    a.name,
                    a.joint,
                    m.path.display()
                )));
            }
            let joint = m.joint_index(&a.joint).map(|ji| &m.robot.joints[ji]);
            let slides =
                joint.is_some_and(|j| j.joint_type == rapier3d_urdf::urdf_rs::JointType::Prismatic);
            let (closed, open) = if slides {
                ("closed_max_m", "open_min_m")
            } else {
                ("closed_max_deg", "open_min_deg")
            };
            if a.closed_max_deg > a.open_min_deg {
                return Err(invalid(format!(
                    "articulation '{}': {closed} is above {open}",
                    a.name
                )));
            }
            // A slide's thresholds are metres: one beyond its travel was written in degrees.
            if let Some(j) = joint.filter(|_| slides) {
                let travel = j.limit.upper.abs().max(j.limit.lower.abs());
                if a.open_min_deg > travel {
                    return Err(invalid(format!(
                        "articulation '{}': {open} {} is beyond the joint '{}''s travel of {travel} m (a slide's thresholds are in metres)",
                        a.name, a.open_min_deg, a.joint
                    )));
                }
            }
            if let Some(p) = a.passage_deg {
                let Some(ji) = m.joint_index(&a.joint) else {
                    return Err(invalid(format!(
                        "articulation '{}': the model has no joint '{}'",
                        a.name, a.joint
                    )));
                };
                let joint = &m.robot.joints[ji];
                let upper = match joint.joint_type {
                    rapier3d_urdf::urdf_rs::JointType::Revolute => joint.limit.upper.to_degrees(),
                    rapier3d_urdf::urdf_rs::JointType::Continuous => 360.0,
                    _ => {
                        return Err(invalid(format!(
                            "articulation '{}': passage_deg is for revolute joints, and '{}' is not one",
                            a.name, a.joint
                        )))
                    }
                };
                if !(p.is_finite() && p > a.open_min_deg && p <= upper) {
                    return Err(invalid(format!(
                        "articulation '{}' has passage_deg = {p}; it must lie above open_min_deg ({}) and at most at the joint's upper limit ({upper:.1} degrees)",
                        a.name, a.open_min_deg
                    )));
                }
            }
        }
        for s in &config.surfaces {
            let o = scene_object(&s.object).ok_or_else(|| {
                invalid(format!(
                    "surface '{}' names unknown object '{}'",
                    s.name, s.object
                ))
            })?;
            if let Some(c) = &s.collision {
                let found = o
                    .model
                    .as_ref()
                    .is_some_and(|m| m.shapes.iter().flatten().any(|sh| &sh.name == c));
                if !found {
                    return Err(invalid(format!(
                        "surface '{}' names collision '{c}', which object '{}' does not have",
                        s.name, s.object
                    )));
                }
            }
        }
        let camera = match &config.camera {
            Some(c) => Some(Camera::new(c.clone()).map_err(invalid)?),
            None => None,
        };
        Ok(Scene {
            path: file,
            robot,
            robot_config,
            objects,
            camera,
            config,
            recording_camera: None,
        })
    }

    /// Simulation time step (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.config.physics.rate_hz
    }

    /// An object by name.
    pub fn object(&self, name: &str) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.config.name == name)
    }

    /// An object's placement in the world.
    pub fn object_pose(&self, name: &str) -> Option<Iso3> {
        self.object(name).map(|o| o.config.pose.to_dpose())
    }

    /// A grasp by name.
    pub fn grasp(&self, name: &str) -> Option<&GraspConfig> {
        self.config.grasps.iter().find(|g| g.name == name)
    }

    /// An articulation by name.
    pub fn articulation(&self, name: &str) -> Option<&ArticulationConfig> {
        self.config.articulations.iter().find(|a| a.name == name)
    }

    /// A surface by name.
    pub fn surface(&self, name: &str) -> Option<&SurfaceConfig> {
        self.config.surfaces.iter().find(|s| s.name == name)
    }

    /// The pose of a link of a URDF object at the start (all joints at zero).
    pub fn link_pose(&self, object: &str, link: Option<&str>) -> Option<Iso3> {
        let o = self.object(object)?;
        let base = o.config.pose.to_dpose();
        match (link, &o.model) {
            (None, _) => Some(base),
            (Some(l), Some(m)) => Some(base * m.link_pose_at_zero(l)?),
            (Some(_), None) => None,
        }
    }

    /// The tool pose that grasps `grasp` with its object at `link_pose` (its link's world
    /// pose), and the approach direction in the world.
    pub fn grasp_tool_pose(&self, grasp: &GraspConfig, link_pose: &Iso3) -> (Iso3, DVec3) {
        let p = *link_pose * DVec3::from_array(grasp.point);
        let a = link_pose.rotation * DVec3::from_array(grasp.approach).normalize();
        (Iso3::from_parts(p, tool_rotation(a)), a)
    }

    /// Where this scene's robot puts its tool to take a grasp whose tool pose is `tool`: moved
    /// by the robot's grasp offset, in that tool frame.
    pub fn robot_grasp_pose(&self, tool: &Iso3) -> Iso3 {
        let offset = DVec3::from_array(self.robot_config.grasp_offset);
        Iso3::from_parts(tool.translation + tool.rotation * offset, tool.rotation)
    }

    /// Puts another robot in the scene, its base where the scene's stands: a robot folder
    /// (`robots/NAME`, with its robot.toml), or a URDF that has the links and joints the
    /// scene's `[robot]` settings name.
    pub fn set_robot(&mut self, path: &Path) -> Result<(), SceneError> {
        // A URDF by its extension; anything else is a robot folder (or its robot.toml). Of
        // the scene's own [robot], only where the base stands carries over to a folder's.
        let urdf = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("urdf"));
        let (config, named) = if urdf {
            let config = RobotConfig {
                urdf: path.to_path_buf(),
                ..self.robot_config.clone()
            };
            (config, path.to_path_buf())
        } else {
            let (mut table, at) = robot_file_table(path).map_err(|e| match e {
                crate::robot::RobotFileError::Read { path, source } => {
                    SceneError::Read { path, source }
                }
                crate::robot::RobotFileError::Invalid { path, message } => {
                    SceneError::Invalid { path, message }
                }
            })?;
            let invalid = |message: String| SceneError::Invalid {
                path: at.clone(),
                message,
            };
            let base = toml::Value::try_from(self.robot_config.base)
                .map_err(|e| invalid(e.to_string()))?;
            table.insert("base".into(), base);
            (robot_from_table(table).map_err(invalid)?, at)
        };
        let robot = load_urdf(&config.urdf)?;
        check_robot(&robot, &config).map_err(|message| SceneError::Invalid {
            path: named,
            message: if urdf {
                format!("does not fit the scene's [robot] settings: {message}")
            } else {
                message
            },
        })?;
        self.robot = robot;
        self.robot_config = config;
        Ok(())
    }

    /// The link of an articulation's moving part (its joint's child: the door).
    pub fn articulation_link(&self, name: &str) -> Option<String> {
        let a = self.articulation(name)?;
        let m = self.object(&a.object)?.model.as_ref()?;
        Some(m.robot.joints[m.joint_index(&a.joint)?].child.link.clone())
    }

    /// The grasp on an articulation's moving part (its handle).
    pub fn articulation_grasp(&self, name: &str) -> Option<&GraspConfig> {
        let a = self.articulation(name)?;
        let link = self.articulation_link(name)?;
        self.config
            .grasps
            .iter()
            .find(|g| g.object == a.object && g.link.as_deref() == Some(link.as_str()))
    }

    /// The joint axis of an articulation in the world at the start.
    pub fn articulation_axis(&self, name: &str) -> Option<JointAxisWorld> {
        let a = self.articulation(name)?;
        let o = self.object(&a.object)?;
        let m = o.model.as_ref()?;
        let ji = m.joint_index(&a.joint)?;
        let parent = &m.robot.joints[ji].parent.link;
        let parent_pose = o.config.pose.to_dpose() * m.link_pose_at_zero(parent)?;
        let (origin, axis) = m.joint_frame(ji);
        let frame = parent_pose * origin;
        Some(JointAxisWorld {
            point: frame.translation.to_array(),
            axis: (frame.rotation * axis).to_array(),
            prismatic: m.robot.joints[ji].joint_type
                == rapier3d_urdf::urdf_rs::JointType::Prismatic,
            range: [
                m.robot.joints[ji].limit.lower,
                m.robot.joints[ji].limit.upper,
            ],
        })
    }

    /// The robot's arm chain from its base to the tool frame.
    pub fn chain(&self) -> crate::robot::Chain {
        // Invariant: Scene::load builds this chain once and refuses the scene where it fails.
        #[allow(clippy::expect_used)]
        crate::robot::Chain::new(
            &self.robot,
            &self.robot_config.tool_link,
            self.robot_config.base.to_dpose(),
        )
        .expect("checked when the scene was loaded")
    }

    /// Every entity name that can appear in a contact state: "gripper", "robot", primitive
    /// objects, and the collision names of URDF objects.
    pub fn entity_names(&self) -> Vec<String> {
        let mut names = vec!["gripper".to_string(), "robot".to_string()];
        for o in &self.objects {
            match &o.model {
                None => names.push(o.config.name.clone()),
                Some(m) => {
                    for s in m.shapes.iter().flatten() {
                        if !names.contains(&s.name) {
                            names.push(s.name.clone());
                        }
                    }
                }
            }
        }
        names
    }
}

/// Checks that a robot model fits the scene's robot settings: the named links and finger joint
/// exist, the home posture has one value per arm joint within the limits.
fn check_robot(robot: &UrdfModel, rc: &RobotConfig) -> Result<(), String> {
    if !rc.base.is_finite() {
        return Err("robot.base has a non-finite number".into());
    }
    for l in rc
        .gripper_links
        .iter()
        .chain(std::iter::once(&rc.tool_link))
    {
        if robot.link_index(l).is_none() {
            return Err(format!(
                "robot link '{l}' is not in {}",
                robot.path.display()
            ));
        }
    }
    let fj = robot.joint_index(&rc.finger_joint).ok_or_else(|| {
        format!(
            "robot.finger_joint '{}' is not a joint of {}",
            rc.finger_joint,
            robot.path.display()
        )
    })?;
    let joint = &robot.robot.joints[fj];
    if joint.joint_type != rapier3d_urdf::urdf_rs::JointType::Prismatic {
        return Err(format!(
            "robot.finger_joint '{}' is {:?}, not prismatic: lfo drives parallel grippers whose finger joint slides, closing towards its lower limit",
            rc.finger_joint, joint.joint_type
        ));
    }
    if joint.limit.upper.partial_cmp(&joint.limit.lower) != Some(std::cmp::Ordering::Greater) {
        return Err(format!(
            "robot.finger_joint '{}' has no range to open in (limits {} to {})",
            rc.finger_joint, joint.limit.lower, joint.limit.upper
        ));
    }
    let (closed, open) = finger_range(rc, joint);
    let within = |v: f64| v.is_finite() && v >= joint.limit.lower && v <= joint.limit.upper;
    if !(within(closed) && within(open) && open > closed) {
        return Err(format!(
            "robot.finger_closed {closed} and finger_open {open} must lie within the finger joint's limits {} to {}, open above closed",
            joint.limit.lower, joint.limit.upper
        ));
    }
    let chain = crate::robot::Chain::new(robot, &rc.tool_link, rc.base.to_dpose())?;
    if rc.home.len() != chain.dof() || rc.home.iter().any(|q| !q.is_finite()) {
        return Err(format!(
            "robot.home has {} values; the arm has {} joints",
            rc.home.len(),
            chain.dof()
        ));
    }
    if !chain.within_limits(&rc.home) {
        return Err("robot.home is outside the joint limits".into());
    }
    if !(rc.grip_force > 0.0 && rc.pad_friction >= 0.0) {
        return Err("robot.grip_force must be positive".into());
    }
    if !(rc.max_joint_speed.is_finite() && rc.max_joint_speed > 0.0) {
        return Err("robot.max_joint_speed must be positive".into());
    }
    crate::robot::config::check_grasp_offset(rc.grasp_offset).map_err(|m| format!("robot.{m}"))?;
    rc.skills.check()?;
    Ok(())
}
