//! MCAP reading and writing of demonstrations.
use super::{DemoError, Demonstration};
use std::path::Path;

/// Reads a demonstration from an MCAP file.
pub fn read(path: &Path) -> Result<Demonstration, DemoError> {
    Err(DemoError::Format { path: path.to_owned(), message: "MCAP reading is being written".into() })
}
