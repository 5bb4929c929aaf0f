//! Shared by the targets that feed a path-taking parser: a scratch file per process, rewritten
//! with each input.

use std::path::PathBuf;

/// `<temp>/lfo-fuzz-<target>-<pid>/`, created once.
pub fn scratch_dir(target: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lfo-fuzz-{target}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// Overwrites `path` with `data`.
pub fn write(path: &std::path::Path, data: &[u8]) {
    std::fs::write(path, data).expect("write scratch file");
}
