//! Importers for Kinect body tracking.
use super::{DemoError, Demonstration};
use std::path::Path;

/// Imports Azure Kinect body-tracking JSON.
pub fn read_azure_kinect(path: &Path) -> Result<Demonstration, DemoError> {
    Err(DemoError::Format { path: path.to_owned(), message: "being written".into() })
}

/// Imports Kinect v2 joint CSV.
pub fn read_kinect_v2_csv(path: &Path) -> Result<Demonstration, DemoError> {
    Err(DemoError::Format { path: path.to_owned(), message: "being written".into() })
}
