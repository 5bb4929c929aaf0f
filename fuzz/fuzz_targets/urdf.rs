//! URDF models: `lfo::robot::load_urdf` (XML parsing, joint-type and structure checks,
//! collision shapes from primitives) on a scratch `robot.urdf`. Meshes named in the input do not
//! resolve (the scratch folder holds nothing else), so those inputs end in an `Err`, which is
//! accepted like any other.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

static FILE: OnceLock<PathBuf> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let path = FILE.get_or_init(|| common::scratch_dir("urdf").join("robot.urdf"));
    common::write(path, data);
    let _ = lfo::robot::load_urdf(path);
});
