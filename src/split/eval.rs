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
