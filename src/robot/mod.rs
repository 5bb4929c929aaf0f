//! Robots: URDF models (links, joints, collision shapes, meshes) and the arm's kinematic chain
//! from its base to its tool frame. Nothing here knows of scenes, tasks or physics.

pub mod chain;
pub mod urdf;

pub use chain::{Chain, ChainJoint};
pub use urdf::{load_urdf, UrdfError, UrdfModel};
