//! Helpers of the tests that run lfo from the checkout (`track`, `calibrate`, `slurm`), the
//! bad-input check the video tests share, and the success check every command test uses.

use std::path::Path;
use std::process::{Command, Output};

/// The checkout.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs lfo in the checkout.
pub fn lfo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lfo"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("lfo runs")
}

/// Asserts success, showing the command's stderr where it failed.
pub fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Asserts exit 2, each of `needles` on stderr, and no panic.
pub fn assert_bad(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    for n in needles {
        assert!(err.contains(n), "{n:?} not in {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
}
