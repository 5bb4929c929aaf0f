//! Kinect body tracking: the same bytes through `lfo::demo::kinect::read_kinect_v2_csv` (Kinect
//! v2 joint CSV) and `lfo::demo::kinect::read_azure_kinect` (Azure Kinect body-tracking JSON),
//! both of which take a path; the input is written to a scratch file first. Any `Err` is
//! accepted.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

static FILE: OnceLock<PathBuf> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let path = FILE.get_or_init(|| common::scratch_dir("kinect").join("capture"));
    common::write(path, data);
    let _ = lfo::demo::kinect::read_kinect_v2_csv(path);
    let _ = lfo::demo::kinect::read_azure_kinect(path);
});
