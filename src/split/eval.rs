//! Change-point detection metrics of the paper's section V-A.
//!
//! - recall = n_cr / n_cp
//! - false positive rate = (n_al - n_cr) / n_al
//!
//! where n_cp is the number of true change points, n_al the number of alarms (split points)
//! and n_cr the number of correctly detected change points.
//!
//! **Matching rule.** An alarm at `t` can detect a true change point `t*` when
//! `|t - t*| <= margin`. Alarms and true points are matched one to one: each true point is
//! detected by at most one alarm and each alarm detects at most one true point, and n_cr is the
//! size of a *maximum* such matching. Because all windows have the same width, a greedy pass
//! finds it: take the true points in time order and give each the earliest unused alarm inside
//! its window. So an alarm between two true points counts once, two alarms near one true point
//! count once (the second is a false positive), and recall never exceeds 1.
//!
//! Over many demonstrations the counts are summed before dividing (micro-average). With no
//! true points recall is undefined, and with no alarms the false positive rate is undefined:
//! both are then reported as `None`.

use crate::demo::TimeNs;
use serde::{Deserialize, Serialize};

/// Counts and rates of one change-point evaluation.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
pub struct ChangePointScore {
    /// Number of true change points (n_cp).
    pub n_cp: usize,
    /// Number of alarms (n_al).
    pub n_al: usize,
    /// Number of correctly detected change points (n_cr).
    pub n_cr: usize,
}

impl ChangePointScore {
    /// n_cr / n_cp, or `None` when there are no true change points.
    pub fn recall(&self) -> Option<f64> {
        (self.n_cp > 0).then(|| self.n_cr as f64 / self.n_cp as f64)
    }

    /// (n_al - n_cr) / n_al, or `None` when there are no alarms.
    pub fn false_positive_rate(&self) -> Option<f64> {
        (self.n_al > 0).then(|| (self.n_al - self.n_cr) as f64 / self.n_al as f64)
    }

    /// Sums the counts of two evaluations (micro-averaging).
    pub fn add(&mut self, other: &ChangePointScore) {
        self.n_cp += other.n_cp;
        self.n_al += other.n_al;
        self.n_cr += other.n_cr;
    }
}

/// Scores alarms against true change points with the one-to-one rule of the module docs.
pub fn score_change_points(
    truth: &[TimeNs],
    alarms: &[TimeNs],
    margin_ns: TimeNs,
) -> ChangePointScore {
    let mut truth = truth.to_vec();
    let mut alarms = alarms.to_vec();
    truth.sort_unstable();
    alarms.sort_unstable();
    let mut next = 0usize; // first alarm not yet used or passed
    let mut n_cr = 0;
    for &t in &truth {
        // Alarms before this window can serve no later true point either.
        while next < alarms.len() && alarms[next] < t - margin_ns {
            next += 1;
        }
        if next < alarms.len() && alarms[next] <= t + margin_ns {
            n_cr += 1;
            next += 1;
        }
    }
    ChangePointScore {
        n_cp: truth.len(),
        n_al: alarms.len(),
        n_cr,
    }
}

/// Recall and false positive rate of one method over a set of demonstrations.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct MethodScore {
    /// The method's parameter that the curve sweeps (window for velocity, period for uniform).
    pub parameter_s: f64,
    /// Summed counts.
    #[serde(flatten)]
    pub score: ChangePointScore,
    /// Recall (None without true change points).
    pub recall: Option<f64>,
    /// False positive rate (None without alarms).
    pub false_positive_rate: Option<f64>,
}

impl MethodScore {
    fn new(parameter_s: f64, score: ChangePointScore) -> MethodScore {
        MethodScore {
            parameter_s,
            score,
            recall: score.recall(),
            false_positive_rate: score.false_positive_rate(),
        }
    }
}

/// The evaluation of velocity splitting against uniform sampling (section V-A, Fig. 5).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SplitEvaluation {
    /// Tolerance around a true change point, seconds.
    pub margin_s: f64,
    /// Number of demonstrations scored.
    pub demos: usize,
    /// Velocity splitting with the given parameters.
    pub velocity: MethodScore,
    /// Uniform splitting with the given period.
    pub uniform: MethodScore,
    /// Velocity splitting over a sweep of smoothing windows.
    pub velocity_curve: Vec<MethodScore>,
    /// Uniform splitting over a sweep of periods.
    pub uniform_curve: Vec<MethodScore>,
}

/// Smoothing windows swept for the velocity curve, seconds.
pub const WINDOW_SWEEP_S: [f64; 10] = [0.033, 0.067, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.75, 1.0];
/// Periods swept for the uniform curve, seconds.
pub const PERIOD_SWEEP_S: [f64; 10] = [0.1, 0.15, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0];

/// Scores velocity and uniform splitting on demonstrations with ground-truth change points,
/// with the curves of the paper's Fig. 5. Demonstrations without ground truth are an error
/// naming their index.
pub fn evaluate_split(
    demos: &[&crate::demo::Demonstration],
    velocity: &super::VelocityParams,
    uniform: &super::UniformParams,
    margin_s: f64,
) -> Result<SplitEvaluation, super::SplitError> {
    if !margin_s.is_finite() || margin_s < 0.0 {
        return Err(super::SplitError::Parameter(format!(
            "margin must be a finite number >= 0 (got {margin_s})"
        )));
    }
    let margin = (margin_s * 1e9).round() as TimeNs;
    let truth: Vec<Vec<TimeNs>> = demos
        .iter()
        .enumerate()
        .map(|(i, d)| {
            d.truth
                .as_ref()
                .map(|g| g.change_points_ns.clone())
                .ok_or_else(|| {
                    super::SplitError::Parameter(format!(
                        "demonstration {i} has no ground-truth change points"
                    ))
                })
        })
        .collect::<Result<_, _>>()?;
    let score_v = |p: &super::VelocityParams| -> Result<ChangePointScore, super::SplitError> {
        let mut total = ChangePointScore::default();
        for (d, t) in demos.iter().zip(&truth) {
            let segs = super::split_velocity(d, p)?;
            total.add(&score_change_points(t, &segs.split_times_ns(), margin));
        }
        Ok(total)
    };
    let score_u = |p: &super::UniformParams| -> Result<ChangePointScore, super::SplitError> {
        let mut total = ChangePointScore::default();
        for (d, t) in demos.iter().zip(&truth) {
            let segs = super::split_uniform(d, p)?;
            total.add(&score_change_points(t, &segs.split_times_ns(), margin));
        }
        Ok(total)
    };
    let mut velocity_curve = Vec::new();
    for w in WINDOW_SWEEP_S {
        let p = super::VelocityParams {
            window_s: w,
            ..velocity.clone()
        };
        velocity_curve.push(MethodScore::new(w, score_v(&p)?));
    }
    let mut uniform_curve = Vec::new();
    for period in PERIOD_SWEEP_S {
        let p = super::UniformParams {
            period_s: period,
            ..uniform.clone()
        };
        uniform_curve.push(MethodScore::new(period, score_u(&p)?));
    }
    Ok(SplitEvaluation {
        margin_s,
        demos: demos.len(),
        velocity: MethodScore::new(velocity.window_s, score_v(velocity)?),
        uniform: MethodScore::new(uniform.period_s, score_u(uniform)?),
        velocity_curve,
        uniform_curve,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    const MS: TimeNs = 1_000_000;

    #[test]
    fn greedy_matches_by_hand() {
        // Truth at 1.0 s and 1.15 s, margin 0.1 s; one alarm at 1.08 s is within both windows
        // but counts once.
        let s = score_change_points(&[1000 * MS, 1150 * MS], &[1080 * MS], 100 * MS);
        assert_eq!((s.n_cp, s.n_al, s.n_cr), (2, 1, 1));
        assert_eq!(s.recall(), Some(0.5));
        assert_eq!(s.false_positive_rate(), Some(0.0));
    }
}
