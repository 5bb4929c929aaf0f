//! Synthetic human demonstrations with ground truth.
//!
//! [`reaches`] builds hand trajectories from minimum-jerk point-to-point reaches with known
//! boundaries, with tracker-like noise.

pub mod reaches;
