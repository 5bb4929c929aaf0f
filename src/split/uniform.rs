//! The uniform baseline of the paper: a split every fixed period.

use super::{timeline_hand, HandChoice, Segments, SplitError, SplitMethod, SplitPoint};
use crate::demo::{Observation, TimeNs};
use serde::{Deserialize, Serialize};

/// Parameters of uniform splitting.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default)]
pub struct UniformParams {
    /// Hand whose timeline the frames refer to.
    pub hand: HandChoice,
    /// Time between splits, in seconds.
    pub period_s: f64,
}

impl Default for UniformParams {
    /// The paper's baseline: a split every 0.5 s.
    fn default() -> Self {
        UniformParams {
            hand: HandChoice::Right,
            period_s: 0.5,
        }
    }
}

/// Splits a demonstration every `period_s` seconds from its first frame, each split at the
/// frame nearest in time to `t_0 + k * period`.
pub fn split_uniform(demo: &Observation, params: &UniformParams) -> Result<Segments, SplitError> {
    if !params.period_s.is_finite() || params.period_s <= 0.0 {
        return Err(SplitError::Parameter(format!(
            "period must be a finite number > 0 (got {})",
            params.period_s
        )));
    }
    let timeline = timeline_hand(demo, params.hand)?;
    let times: Vec<TimeNs> = demo.hand(timeline).iter().map(|s| s.t_ns).collect();
    if times.len() < 3 {
        return Err(SplitError::TooFewFrames {
            hand: timeline,
            count: times.len(),
        });
    }
    let period = (params.period_s * 1e9).round() as TimeNs;
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let mut points = Vec::new();
    let mut k = 1;
    while t0 + k * period < t1 {
        let f = super::velocity::nearest_frame(&times, t0 + k * period);
        points.push(SplitPoint {
            frame: f,
            t_ns: times[f],
            speed: None,
        });
        k += 1;
    }
    Ok(Segments::from_split_frames(
        SplitMethod::Uniform(params.clone()),
        timeline,
        &times,
        points,
        Vec::new(),
        0,
    ))
}
