//! Robots: robot folders (`robot.toml` with the URDF), URDF models (links, joints, collision
//! shapes, meshes) and the arm's kinematic chain from its base to its tool frame. Nothing here knows of scenes, tasks or physics.

pub mod chain;
pub mod config;
pub mod urdf;

pub use chain::{Chain, ChainJoint};
pub use config::{RobotFile, RobotFileError, SkillParams, ROBOT_FILE};
pub use urdf::{load_urdf, UrdfError, UrdfModel};
