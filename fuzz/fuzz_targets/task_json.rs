//! Task files: `lfo::task::model::TaskModel::load` (JSON parsing and the checks after it) on a
//! scratch `task.json`. Any `Err` is accepted.
#![no_main]

#[path = "common.rs"]
mod common;

use libfuzzer_sys::fuzz_target;
use std::path::PathBuf;
use std::sync::OnceLock;

static FILE: OnceLock<PathBuf> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let path = FILE.get_or_init(|| common::scratch_dir("task").join("task.json"));
    common::write(path, data);
    let _ = lfo::task::model::TaskModel::load(path);
});
