//! Planning the arm's motions without stepping any physics: inverse kinematics, tool paths and
//! their timing, collision checking of arm postures against the scene's shapes, and sampling
//! in joint space (RRT-Connect).

pub mod collide;
pub mod ik;
pub mod motion;
pub mod rrt;

pub use ik::IkError;
pub use motion::{max_joint_delta, min_jerk, SplitMix, ToolPath};
