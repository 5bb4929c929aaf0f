//! Splitting a demonstration into segments where the hand slows down (the paper's f_split),
//! and the uniform baseline.

pub mod eval;
pub mod uniform;
pub mod velocity;

use crate::demo::{Hand, Observation, TimeNs};
use serde::{Deserialize, Serialize};

pub use uniform::{split_uniform, UniformParams};
pub use velocity::{speed_profile, split_velocity, SpeedProfile, VelocityParams};

/// Which hand's motion drives the split.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum HandChoice {
    /// The right hand only.
    #[default]
    Right,
    /// The left hand only.
    Left,
    /// Both hands: the union of each hand's split points (a change for either hand is a change).
    Both,
}

impl HandChoice {
    /// The hands this choice reads.
    pub fn hands(self) -> &'static [Hand] {
        match self {
            HandChoice::Right => &[Hand::Right],
            HandChoice::Left => &[Hand::Left],
            HandChoice::Both => &[Hand::Left, Hand::Right],
        }
    }
}

/// How a demonstration was split.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum SplitMethod {
    /// Local minima of the smoothed hand speed.
    Velocity(VelocityParams),
    /// A split every fixed period.
    Uniform(UniformParams),
}

/// A point where the demonstration is split.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct SplitPoint {
    /// Frame index on the timeline hand's samples.
    pub frame: usize,
    /// Time of that frame.
    pub t_ns: TimeNs,
    /// Smoothed hand speed there in m/s (velocity splitting only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed: Option<f64>,
}

/// One piece of a split demonstration.
///
/// Frames are half-open, `[start_frame, end_frame)`, on the timeline hand; times are closed,
/// `[start_ns, end_ns]`, and consecutive segments share their boundary time (the split point).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// Position of the segment in time order, from 0.
    pub index: usize,
    /// First frame of the segment.
    pub start_frame: usize,
    /// One past the last frame of the segment.
    pub end_frame: usize,
    /// Start time.
    pub start_ns: TimeNs,
    /// End time.
    pub end_ns: TimeNs,
}

impl Segment {
    /// Duration in seconds.
    pub fn duration_s(&self) -> f64 {
        crate::demo::ns_to_s(self.end_ns - self.start_ns)
    }
}

/// A stretch where a hand was not tracked for longer than the bridging limit.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Gap {
    /// The hand.
    pub hand: Hand,
    /// Last well-tracked time before the gap.
    pub start_ns: TimeNs,
    /// First well-tracked time after the gap.
    pub end_ns: TimeNs,
}

/// The result of splitting a demonstration.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Segments {
    /// The method and its parameters.
    pub method: SplitMethod,
    /// The hand whose samples the frame indices refer to.
    pub timeline: Hand,
    /// Split points in time order (the boundaries between segments).
    pub split_points: Vec<SplitPoint>,
    /// Segments in time order, covering the whole demonstration.
    pub segments: Vec<Segment>,
    /// Gaps in tracking too long to bridge (reported, not interpolated).
    pub gaps: Vec<Gap>,
    /// Short gaps (missing or low-confidence frames) that were bridged by interpolation.
    pub bridged_frames: usize,
    /// Velocity splitting: the demonstration's speed scale (the 95th percentile of the
    /// smoothed speed of its fastest hand split, in the track's units per second) and the
    /// dip depth a split needed, from it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_scale: Option<SpeedScale>,
}

/// The speed scale a velocity split measured its dips against.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct SpeedScale {
    /// The 95th percentile of the smoothed speed of the fastest hand split (units/s).
    pub p95: f64,
    /// The smallest dip depth a speed minimum needed to be a split (units/s).
    pub min_dip: f64,
}

impl Segments {
    /// Split times in nanoseconds.
    pub fn split_times_ns(&self) -> Vec<TimeNs> {
        self.split_points.iter().map(|p| p.t_ns).collect()
    }

    /// Builds the segments between consecutive split frames over a timeline of `times`.
    pub(crate) fn from_split_frames(
        method: SplitMethod,
        timeline: Hand,
        times: &[TimeNs],
        mut points: Vec<SplitPoint>,
        gaps: Vec<Gap>,
        bridged_frames: usize,
    ) -> Segments {
        points.sort_by_key(|p| p.frame);
        points.dedup_by_key(|p| p.frame);
        points.retain(|p| p.frame > 0 && p.frame + 1 < times.len());
        let mut segments = Vec::with_capacity(points.len() + 1);
        let mut start = 0usize;
        for p in points
            .iter()
            .map(|p| p.frame)
            .chain(std::iter::once(times.len()))
        {
            let end_time = if p < times.len() {
                times[p]
            } else {
                times[times.len() - 1]
            };
            segments.push(Segment {
                index: segments.len(),
                start_frame: start,
                end_frame: p,
                start_ns: times[start],
                end_ns: end_time,
            });
            start = p;
        }
        Segments {
            speed_scale: None,
            method,
            timeline,
            split_points: points,
            segments,
            gaps,
            bridged_frames,
        }
    }
}

/// Errors from splitting.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SplitError {
    /// The chosen hand has no samples.
    #[error("the demonstration has no {hand} hand samples (it has: {present})")]
    MissingHand {
        /// The hand asked for.
        hand: Hand,
        /// The hands it does have.
        present: String,
    },
    /// Too few frames to compute a speed.
    #[error("the {hand} hand has {count} frame(s); splitting needs at least 3")]
    TooFewFrames {
        /// The hand.
        hand: Hand,
        /// Its number of samples.
        count: usize,
    },
    /// A parameter is out of range.
    #[error("invalid parameter: {0}")]
    Parameter(String),
    /// The demonstration itself is invalid.
    #[error(transparent)]
    Invalid(#[from] crate::demo::InvalidDemo),
}

/// The hand whose frames index the segments for a hand choice: the chosen hand, or for both
/// the hand with more samples (right on a tie).
pub fn timeline_hand(demo: &Observation, choice: HandChoice) -> Result<Hand, SplitError> {
    let present = || {
        let p: Vec<&str> = demo.hands_present().iter().map(|h| h.name()).collect();
        if p.is_empty() {
            "none".to_owned()
        } else {
            p.join(", ")
        }
    };
    match choice {
        HandChoice::Right | HandChoice::Left => {
            let hand = choice.hands()[0];
            if demo.hand(hand).is_empty() {
                return Err(SplitError::MissingHand {
                    hand,
                    present: present(),
                });
            }
            Ok(hand)
        }
        HandChoice::Both => {
            let (l, r) = (demo.left.len(), demo.right.len());
            if l == 0 && r == 0 {
                return Err(SplitError::MissingHand {
                    hand: Hand::Right,
                    present: present(),
                });
            }
            Ok(if l > r { Hand::Left } else { Hand::Right })
        }
    }
}
