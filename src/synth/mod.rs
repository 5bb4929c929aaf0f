//! Synthetic human demonstrations with ground truth.
//!
//! [`reaches`] builds hand trajectories from minimum-jerk point-to-point reaches with known
//! boundaries and tracker-like noise; [`demonstrator`] carries out a [`script`] of actions in a
//! scene as a person would, with exact ground truth; [`dataset`] draws many such
//! demonstrations with varied layouts, speeds, noise, unintended actions and phrasings.

pub mod dataset;
pub mod demonstrator;
pub mod hand;
pub mod noise;
pub mod reaches;
pub mod script;

pub use demonstrator::{generate, SynthError, SynthParams};
pub use script::{Action, Script};
