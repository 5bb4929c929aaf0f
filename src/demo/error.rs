//! What can be wrong with a demonstration file or its contents.

use super::{Hand, TimeNs, NS_PER_S};
use std::path::PathBuf;

/// What is wrong with a demonstration's contents.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum InvalidDemo {
    /// Neither hand has any samples.
    #[error("no hand samples")]
    NoHands,
    /// A hand has too few samples to compute a speed.
    #[error("the {hand} hand has {count} frame(s); at least 2 are needed")]
    TooFewFrames {
        /// The hand.
        hand: Hand,
        /// How many samples it has.
        count: usize,
    },
    /// A position or confidence is NaN or infinite.
    #[error("the {hand} hand has a non-finite value at frame {frame} (t = {t_ns} ns)")]
    NonFinite {
        /// The hand.
        hand: Hand,
        /// Sample index.
        frame: usize,
        /// Its time.
        t_ns: TimeNs,
    },
    /// Timestamps are not strictly increasing.
    #[error(
        "the {hand} hand's timestamps are {what} at frame {frame} ({prev_ns} ns then {t_ns} ns)"
    )]
    Timestamps {
        /// The hand.
        hand: Hand,
        /// Sample index of the offending sample.
        frame: usize,
        /// Previous timestamp.
        prev_ns: TimeNs,
        /// This timestamp.
        t_ns: TimeNs,
        /// "out of order" or "duplicated".
        what: &'static str,
    },
    /// A confidence outside [0, 1].
    #[error("the {hand} hand has confidence {confidence} outside [0, 1] at frame {frame}")]
    Confidence {
        /// The hand.
        hand: Hand,
        /// Sample index.
        frame: usize,
        /// The value.
        confidence: f32,
    },
    /// A nominal frame rate no tracker has.
    #[error("metadata frame rate {hz} Hz is not a rate in (0, 10000] Hz")]
    FrameRate {
        /// The value.
        hz: f64,
    },
    /// Timestamps too far apart to belong to one recording.
    #[error("{what}: timestamps {first_ns} ns and {last_ns} ns are {} apart; one recording spans at most a day", span_text(*.first_ns, *.last_ns))]
    TimeSpan {
        /// The stream holding the far timestamp.
        what: String,
        /// The earlier timestamp.
        first_ns: TimeNs,
        /// The later timestamp.
        last_ns: TimeNs,
    },
    /// A metadata value that does not parse as what its key says.
    #[error("metadata {key} {problem}")]
    Metadata {
        /// The key.
        key: String,
        /// What is wrong with its value.
        problem: String,
    },
    /// An object pose that is not a pose, or a track out of order.
    #[error("object {name} {problem} at pose {frame}")]
    Object {
        /// The object's name.
        name: String,
        /// Pose index.
        frame: usize,
        /// What is wrong.
        problem: String,
    },
    /// A stream other than the hands is out of order.
    #[error("{what}: {problem}")]
    Stream {
        /// The stream.
        what: String,
        /// What is wrong.
        problem: String,
    },
    /// An instruction that cannot be matched.
    #[error("instruction {index} {problem}")]
    Instruction {
        /// 1-based index.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// Ground truth that does not fit the observation it annotates.
    #[error("truth {what} {problem}")]
    Truth {
        /// The annotation (e.g. "section 2").
        what: String,
        /// What is wrong.
        problem: String,
    },
}

/// A time span in words: seconds, days or years.
fn span_text(a: TimeNs, b: TimeNs) -> String {
    let s = b.abs_diff(a) as f64 / NS_PER_S;
    let day = 86_400.0;
    if s >= 365.25 * day {
        format!("{:.1} years", s / (365.25 * day))
    } else {
        format!("{:.1} days", s / day)
    }
}

/// Errors reading, importing or writing a demonstration; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    /// The file could not be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is empty.
    #[error("{path}: the file is empty")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// The file is not a valid MCAP file or is truncated.
    #[error("{path}: not a readable MCAP file: {message}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What the MCAP reader reported.
        message: String,
    },
    /// The MCAP file has no hand channel.
    #[error("{path}: no hand channel (expected {expected}); the file has {found}")]
    NoHandChannel {
        /// The file.
        path: PathBuf,
        /// The topics looked for.
        expected: String,
        /// The channels the file does have.
        found: String,
    },
    /// A message or record could not be decoded.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the position in the file where known.
        message: String,
    },
    /// The file was read but its contents are not a usable demonstration.
    #[error("{path}: {problem}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        problem: InvalidDemo,
    },
    /// The file's format could not be recognised.
    #[error("{path}: unrecognised format ({hint}); expected MCAP, Azure Kinect body-tracking JSON or Kinect v2 joint CSV")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// What the file looked like.
        hint: String,
    },
}
