//! Task models built from matched sections of a demonstration.

pub mod articulation;
