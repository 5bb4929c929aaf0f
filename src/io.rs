//! Writing output files atomically.

use std::io::Write;
use std::path::{Path, PathBuf};

/// A TOML parse error as one line: where it is (line and column) and what is wrong.
pub fn toml_message(e: &toml::de::Error) -> String {
    e.to_string()
        .trim()
        .lines()
        .collect::<Vec<_>>()
        .join(" ")
        .replace("TOML parse error at ", "at ")
}

/// Plain data as compact JSON text.
pub fn json_text<T: serde::Serialize + ?Sized>(value: &T) -> String {
    // Invariant: lfo's artifacts are structs, vectors and string-keyed maps of numbers and
    // strings, which serde_json always serialises (a NaN becomes null).
    #[allow(clippy::expect_used)]
    serde_json::to_string(value).expect("plain data serialises to JSON")
}

/// Plain data as pretty-printed JSON bytes.
pub fn json_pretty<T: serde::Serialize + ?Sized>(value: &T) -> Vec<u8> {
    // Invariant: as in `json_text`.
    #[allow(clippy::expect_used)]
    serde_json::to_vec_pretty(value).expect("plain data serialises to JSON")
}

/// An error writing an output file, naming it.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct WriteError {
    /// The file being written.
    pub path: PathBuf,
    /// What went wrong.
    pub source: std::io::Error,
}

/// Writes a file atomically: `fill` writes into a temporary file beside `path`, which is
/// flushed, synced and renamed over `path` only when `fill` succeeds. On any failure the
/// temporary file is removed and an existing `path` is left untouched.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<(), WriteError>
where
    F: FnOnce(&mut std::io::BufWriter<&std::fs::File>) -> std::io::Result<()>,
{
    let err = |source| WriteError {
        path: path.to_owned(),
        source,
    };
    let tmp = sibling(path, "tmp");
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        {
            let mut w = std::io::BufWriter::new(&file);
            fill(&mut w)?;
            w.flush()?;
        }
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// Writes bytes to a file atomically.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic(path, |w| w.write_all(bytes))
}

/// Why an output folder cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputDirError {
    /// The path names something that is not a folder.
    #[error("{0}: exists and is not a folder")]
    NotAFolder(PathBuf),
    /// The folder holds files and replacing them was not asked for.
    #[error("{0}: the folder is not empty; give --force to replace what it holds")]
    NotEmpty(PathBuf),
    /// Creating, reading or renaming failed.
    #[error(transparent)]
    Io(#[from] WriteError),
}

/// An output folder written whole or not at all: files go into a hidden staging folder beside
/// it, which replaces the folder only on [`OutputDir::commit`]. Dropped uncommitted, the
/// staging folder is removed and the folder is as it was.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl OutputDir {
    /// Prepares to write `target`: refused where it is a file, or a folder with contents and
    /// `force` is not set.
    pub fn create(target: &Path, force: bool) -> Result<OutputDir, OutputDirError> {
        if target.exists() {
            if !target.is_dir() {
                return Err(OutputDirError::NotAFolder(target.to_owned()));
            }
            let mut entries = std::fs::read_dir(target).map_err(io(target))?;
            if entries.next().is_some() && !force {
                return Err(OutputDirError::NotEmpty(target.to_owned()));
            }
        }
        let staging = sibling(target, "tmp");
        if staging.exists() {
            std::fs::remove_dir_all(&staging).map_err(io(&staging))?;
        }
        std::fs::create_dir_all(&staging).map_err(io(&staging))?;
        Ok(OutputDir {
            target: target.to_owned(),
            staging,
            committed: false,
        })
    }

    /// The folder to write into until the commit.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The folder the files will be in after the commit.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Puts the written folder in place of the target, removing what the target held.
    pub fn commit(mut self) -> Result<PathBuf, WriteError> {
        let old = sibling(&self.target, "old");
        if self.target.exists() {
            std::fs::rename(&self.target, &old).map_err(io(&self.target))?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            // Put the old folder back: a failed commit changes nothing.
            if old.exists() {
                let _ = std::fs::rename(&old, &self.target);
            }
            return Err(io(&self.target)(e));
        }
        self.committed = true;
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(io(&old))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

/// A maker of the error naming `path`, for `map_err`.
fn io(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError {
    let path = path.to_owned();
    move |source| WriteError { path, source }
}

/// A hidden sibling of `path` for this process: `.<name>.<what>-<pid>`.
fn sibling(path: &Path, what: &str) -> PathBuf {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".to_owned());
    dir.join(format!(".{name}.{what}-{}", std::process::id()))
}
