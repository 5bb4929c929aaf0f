//! Velocity-based splitting (section IV-A of the paper): hand velocity from positions and real
//! timestamps, moving-average smoothing, and split points at local minima of the smoothed speed.
//!
//! The steps, for one hand with samples `(t_i, p_i, c_i)`:
//! 1. Samples with confidence below `min_confidence` are missing. Runs of missing samples and
//!    dropped frames lasting at most `max_bridge_s` (from the last good sample to the next) are
//!    bridged by linear interpolation in time; longer ones are reported as [`Gap`]s and split
//!    the demonstration at both ends.
//! 2. Velocity by central differences over the real timestamps,
//!    `v_i = (p_{i+1} - p_{i-1}) / (t_{i+1} - t_{i-1})` (one-sided at the ends).
//! 3. Moving-average smoothing of the velocity *vectors* over a centred window of `window_s`
//!    seconds (by time, so dropped frames do not shorten it); the smoothed speed is the norm.
//!    Averaging the vectors rather than the speeds removes tracker jitter instead of adding
//!    its magnitude to the speed.
//! 4. Candidates are the local minima of the smoothed speed (the middle of a flat run).
//!    Each gets a dip depth, its prominence: the lower of the highest speeds reached on each
//!    side before the speed falls below the candidate again, minus its own speed. Candidates
//!    shallower than `min_dip_mps` are dropped.
//! 5. Of candidates closer than `min_separation_s`, the slower one is kept.
//! 6. Each split is refined to the vertex of a least-squares parabola fitted to the smoothed
//!    speed over the half-window around it, rounded to the nearest frame.

use super::{timeline_hand, Gap, HandChoice, Segments, SplitError, SplitMethod, SplitPoint};
use crate::demo::{Demonstration, Hand, HandSample, TimeNs};
use serde::{Deserialize, Serialize};

/// Parameters of velocity-based splitting.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default)]
pub struct VelocityParams {
    /// Which hand drives the split.
    pub hand: HandChoice,
    /// Width of the centred moving-average window, in seconds.
    pub window_s: f64,
    /// Minimum time between two split points, in seconds.
    pub min_separation_s: f64,
    /// Minimum dip depth (prominence) of a speed minimum, in m/s.
    pub min_dip_mps: f64,
    /// Samples with lower confidence count as missing.
    pub min_confidence: f32,
    /// Longest run of missing samples (in seconds) that is bridged by interpolation.
    pub max_bridge_s: f64,
}

impl Default for VelocityParams {
    /// Defaults for daily-life manipulation tracked at 30 Hz: reaches last 0.4-1.5 s and peak
    /// at 0.3-1.5 m/s, so a 0.2 s window keeps the dips between them while averaging over six
    /// frames of tracker jitter; 0.25 s separation and a 0.05 m/s dip reject wobbles within one
    /// movement.
    fn default() -> Self {
        VelocityParams {
            hand: HandChoice::Right,
            window_s: 0.2,
            min_separation_s: 0.25,
            min_dip_mps: 0.05,
            min_confidence: 0.5,
            max_bridge_s: 0.5,
        }
    }
}

impl VelocityParams {
    fn check(&self) -> Result<(), SplitError> {
        let bad = |what: &str, v: f64| {
            Err(SplitError::Parameter(format!(
                "{what} must be a finite number >= 0 (got {v})"
            )))
        };
        for (what, v) in [
            ("window", self.window_s),
            ("min separation", self.min_separation_s),
            ("min dip", self.min_dip_mps),
            ("max bridge", self.max_bridge_s),
        ] {
            if !v.is_finite() || v < 0.0 {
                return bad(what, v);
            }
        }
        if !(0.0..=1.0).contains(&self.min_confidence) {
            return Err(SplitError::Parameter(format!(
                "min confidence must be in [0, 1] (got {})",
                self.min_confidence
            )));
        }
        Ok(())
    }
}

/// Hand speed over time, raw and smoothed, as the splitter saw it.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SpeedProfile {
    /// The hand.
    pub hand: Hand,
    /// Sample times.
    pub t_ns: Vec<TimeNs>,
    /// Speed from central differences, m/s.
    pub raw: Vec<f64>,
    /// Speed of the moving-averaged velocity, m/s.
    pub smoothed: Vec<f64>,
    /// Gaps too long to bridge.
    pub gaps: Vec<Gap>,
    /// Number of samples that were interpolated.
    pub bridged_frames: usize,
}

/// Computes the raw and smoothed speed of one hand (steps 1-3 of the module docs).
pub fn speed_profile(
    samples: &[HandSample],
    hand: Hand,
    params: &VelocityParams,
) -> Result<SpeedProfile, SplitError> {
    params.check()?;
    let n = samples.len();
    if n < 3 {
        return Err(SplitError::TooFewFrames { hand, count: n });
    }
    let t: Vec<TimeNs> = samples.iter().map(|s| s.t_ns).collect();
    let (pos, gaps, bridged) = bridge(samples, hand, params)?;

    // Central-difference velocity over real timestamps.
    let mut vel = vec![[0.0f64; 3]; n];
    for i in 0..n {
        let (a, b) = if i == 0 {
            (0, 1)
        } else if i == n - 1 {
            (n - 2, n - 1)
        } else {
            (i - 1, i + 1)
        };
        let dt = (t[b] - t[a]) as f64 * 1e-9;
        for k in 0..3 {
            vel[i][k] = (pos[b][k] - pos[a][k]) / dt;
        }
    }
    let raw: Vec<f64> = vel.iter().map(|v| norm(*v)).collect();

    // Centred moving average of the velocity vectors, by time, with prefix sums.
    let half = (params.window_s * 0.5 * 1e9).round() as TimeNs;
    let mut prefix = vec![[0.0f64; 3]; n + 1];
    for i in 0..n {
        for k in 0..3 {
            prefix[i + 1][k] = prefix[i][k] + vel[i][k];
        }
    }
    let mut smoothed = vec![0.0; n];
    let (mut lo, mut hi) = (0usize, 0usize);
    for i in 0..n {
        while t[lo] < t[i] - half {
            lo += 1;
        }
        if hi < i {
            hi = i;
        }
        while hi + 1 < n && t[hi + 1] <= t[i] + half {
            hi += 1;
        }
        let count = (hi + 1 - lo) as f64;
        let mut m = [0.0; 3];
        for k in 0..3 {
            m[k] = (prefix[hi + 1][k] - prefix[lo][k]) / count;
        }
        smoothed[i] = norm(m);
    }
    Ok(SpeedProfile {
        hand,
        t_ns: t,
        raw,
        smoothed,
        gaps,
        bridged_frames: bridged,
    })
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

type Bridged = (Vec<[f64; 3]>, Vec<Gap>, usize);

/// Step 1: interpolates short runs of missing samples and reports long gaps.
fn bridge(
    samples: &[HandSample],
    hand: Hand,
    params: &VelocityParams,
) -> Result<Bridged, SplitError> {
    let n = samples.len();
    let good = |i: usize| samples[i].confidence >= params.min_confidence;
    let max_bridge = (params.max_bridge_s * 1e9).round() as TimeNs;
    let mut pos: Vec<[f64; 3]> = samples.iter().map(|s| s.position).collect();
    let mut gaps = Vec::new();
    let mut bridged = 0usize;
    let Some(first) = (0..n).find(|&i| good(i)) else {
        return Err(SplitError::Parameter(format!(
            "the {hand} hand has no sample with confidence >= {}",
            params.min_confidence
        )));
    };
    let last = (0..n).rev().find(|&i| good(i)).unwrap_or(first);
    // Leading and trailing runs hold the nearest good position.
    for i in 0..first {
        pos[i] = samples[first].position;
    }
    for i in last + 1..n {
        pos[i] = samples[last].position;
    }
    bridged += first + (n - 1 - last);
    for (end, edge) in [(first, 0usize), (last, n - 1)] {
        let span = (samples[end].t_ns - samples[edge].t_ns).abs();
        if span > max_bridge {
            let (a, b) = if edge == 0 { (edge, end) } else { (end, edge) };
            gaps.push(Gap {
                hand,
                start_ns: samples[a].t_ns,
                end_ns: samples[b].t_ns,
            });
        }
    }
    let mut prev = first;
    for i in first + 1..=last {
        if !good(i) {
            continue;
        }
        let (t0, t1) = (samples[prev].t_ns, samples[i].t_ns);
        if t1 - t0 > max_bridge {
            gaps.push(Gap {
                hand,
                start_ns: t0,
                end_ns: t1,
            });
        }
        if i > prev + 1 {
            let (p0, p1) = (samples[prev].position, samples[i].position);
            for (j, p) in pos.iter_mut().enumerate().take(i).skip(prev + 1) {
                let a = (samples[j].t_ns - t0) as f64 / (t1 - t0) as f64;
                for k in 0..3 {
                    p[k] = p0[k] + a * (p1[k] - p0[k]);
                }
            }
            bridged += i - prev - 1;
        }
        prev = i;
    }
    gaps.sort_by_key(|g| g.start_ns);
    Ok((pos, gaps, bridged))
}

/// For each i, the highest value between i and the nearest strictly lower value before it
/// (or the start); `-inf` when the value just before is lower. Monotonic stack, O(n).
fn left_peaks(s: &[f64]) -> Vec<f64> {
    let mut out = vec![f64::NEG_INFINITY; s.len()];
    // (index, max of s over (index of the entry below, index])
    let mut stack: Vec<(usize, f64)> = Vec::new();
    for (i, &v) in s.iter().enumerate() {
        let mut acc = f64::NEG_INFINITY;
        while let Some(&(j, m)) = stack.last() {
            if s[j] >= v {
                acc = acc.max(m);
                stack.pop();
            } else {
                break;
            }
        }
        out[i] = acc;
        stack.push((i, acc.max(v)));
    }
    out
}

/// Local minima of `s` with their dip depth (prominence), in frame order.
fn minima_with_dips(s: &[f64]) -> Vec<(usize, f64)> {
    let n = s.len();
    let left = left_peaks(s);
    let rev: Vec<f64> = s.iter().rev().copied().collect();
    let right_rev = left_peaks(&rev);
    let mut out = Vec::new();
    let mut i = 1;
    while i + 1 < n {
        if s[i] < s[i - 1] {
            // Extend over a flat run.
            let mut j = i;
            while j + 1 < n && s[j + 1] == s[i] {
                j += 1;
            }
            if j + 1 < n && s[j + 1] > s[j] {
                let m = (i + j) / 2;
                let right = right_rev[n - 1 - m];
                let dip = left[m].min(right) - s[m];
                out.push((m, dip));
            }
            i = j + 1;
        } else {
            i += 1;
        }
    }
    out
}

/// Keeps, of candidates closer than `min_sep`, the one with the lower value; returns frames
/// in time order.
fn enforce_separation(
    mut cands: Vec<(usize, f64)>,
    t: &[TimeNs],
    min_sep: TimeNs,
) -> Vec<usize> {
    cands.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let mut kept: std::collections::BTreeSet<usize> = std::collections::BTreeSet::new();
    for (f, _) in cands {
        let tf = t[f];
        let before = kept.range(..f).next_back().copied();
        let after = kept.range(f..).next().copied();
        let clash = before.is_some_and(|b| tf - t[b] < min_sep)
            || after.is_some_and(|a| t[a] - tf < min_sep);
        if !clash {
            kept.insert(f);
        }
    }
    kept.into_iter().collect()
}

/// Moves a minimum to the vertex of a least-squares parabola through the smoothed speed within
/// `half` of it, when the fit is convex and the vertex stays inside the fitted span.
fn refine(s: &[f64], t: &[TimeNs], f: usize, half: TimeNs) -> usize {
    let n = s.len();
    let (mut lo, mut hi) = (f, f);
    while lo > 0 && t[f] - t[lo - 1] <= half {
        lo -= 1;
    }
    while hi + 1 < n && t[hi + 1] - t[f] <= half {
        hi += 1;
    }
    if hi - lo < 2 {
        return f;
    }
    // Fit s = a x^2 + b x + c with x in seconds relative to t[f].
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for i in lo..=hi {
        let x = (t[i] - t[f]) as f64 * 1e-9;
        let p = [x * x, x, 1.0];
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] += p[a] * p[b];
            }
            r[a] += p[a] * s[i];
        }
    }
    let Some([a, b, _]) = solve3(m, r) else {
        return f;
    };
    if a <= 0.0 {
        return f;
    }
    let xv = -b / (2.0 * a);
    let tv = t[f] + (xv * 1e9).round() as TimeNs;
    if tv < t[lo] || tv > t[hi] {
        return f;
    }
    // Nearest frame to the vertex.
    let k = t.partition_point(|&x| x < tv).min(n - 1);
    if k > 0 && (tv - t[k - 1]) <= (t[k] - tv) {
        k - 1
    } else {
        k
    }
}

fn solve3(mut m: [[f64; 3]; 3], mut r: [f64; 3]) -> Option<[f64; 3]> {
    for c in 0..3 {
        let p = (c..3).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
        if m[p][c].abs() < 1e-300 {
            return None;
        }
        m.swap(c, p);
        r.swap(c, p);
        for row in 0..3 {
            if row != c {
                let k = m[row][c] / m[c][c];
                for col in 0..3 {
                    m[row][col] -= k * m[c][col];
                }
                r[row] -= k * r[c];
            }
        }
    }
    Some([r[0] / m[0][0], r[1] / m[1][1], r[2] / m[2][2]])
}

/// Split frames of one hand's speed profile (steps 4-6), plus the ends of long gaps.
fn split_frames(profile: &SpeedProfile, params: &VelocityParams) -> Vec<usize> {
    let s = &profile.smoothed;
    let t = &profile.t_ns;
    let in_gap = |tf: TimeNs| {
        profile
            .gaps
            .iter()
            .any(|g| tf >= g.start_ns && tf <= g.end_ns)
    };
    let cands: Vec<(usize, f64)> = minima_with_dips(s)
        .into_iter()
        .filter(|&(f, dip)| dip >= params.min_dip_mps && !in_gap(t[f]))
        .map(|(f, _)| (f, s[f]))
        .collect();
    let min_sep = (params.min_separation_s * 1e9).round() as TimeNs;
    let half = (params.window_s * 0.5 * 1e9).round() as TimeNs;
    let mut frames: Vec<usize> = enforce_separation(cands, t, min_sep)
        .into_iter()
        .map(|f| refine(s, t, f, half))
        .collect();
    for g in &profile.gaps {
        for edge in [g.start_ns, g.end_ns] {
            if let Ok(f) = t.binary_search(&edge) {
                frames.push(f);
            }
        }
    }
    frames.sort_unstable();
    frames.dedup();
    frames
}

/// Splits a demonstration at the local minima of the smoothed hand speed.
pub fn split_velocity(
    demo: &Demonstration,
    params: &VelocityParams,
) -> Result<Segments, SplitError> {
    params.check()?;
    let timeline = timeline_hand(demo, params.hand)?;
    let times: Vec<TimeNs> = demo.hand(timeline).iter().map(|s| s.t_ns).collect();
    let mut points: Vec<(SplitPoint, f64)> = Vec::new();
    let mut gaps = Vec::new();
    let mut bridged = 0;
    for &hand in params.hand.hands() {
        let samples = demo.hand(hand);
        if samples.is_empty() {
            continue;
        }
        let profile = speed_profile(samples, hand, params)?;
        for f in split_frames(&profile, params) {
            let t = profile.t_ns[f];
            let frame = nearest_frame(&times, t);
            points.push((
                SplitPoint {
                    frame,
                    t_ns: times[frame],
                    speed: Some(profile.smoothed[f]),
                },
                profile.smoothed[f],
            ));
        }
        gaps.extend(profile.gaps.iter().copied());
        bridged += profile.bridged_frames;
    }
    if params.hand == HandChoice::Both {
        // Merge the two hands' points: of points closer than the minimum separation, keep the
        // one where its own hand was slower.
        let cands: Vec<(usize, f64)> = points.iter().map(|(p, v)| (p.frame, *v)).collect();
        let min_sep = (params.min_separation_s * 1e9).round() as TimeNs;
        let keep = enforce_separation(cands, &times, min_sep);
        points.retain(|(p, _)| keep.binary_search(&p.frame).is_ok());
        points.sort_by_key(|(p, _)| p.frame);
        points.dedup_by_key(|(p, _)| p.frame);
        gaps.sort_by_key(|g| g.start_ns);
    }
    Ok(Segments::from_split_frames(
        SplitMethod::Velocity(params.clone()),
        timeline,
        &times,
        points.into_iter().map(|(p, _)| p).collect(),
        gaps,
        bridged,
    ))
}

/// Index of the sample nearest in time to `t` (times ascending, non-empty).
pub(crate) fn nearest_frame(times: &[TimeNs], t: TimeNs) -> usize {
    let k = times.partition_point(|&x| x < t);
    if k == 0 {
        return 0;
    }
    if k >= times.len() {
        return times.len() - 1;
    }
    if t - times[k - 1] <= times[k] - t {
        k - 1
    } else {
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prominence_by_hand() {
        // Valleys at 2 (depth min(5,4)-1 = 3) and 5 (depth min(4,6)-2 = 2); 7 is a shallow
        // notch on a slope: left peak 6, right the end (5.5): depth 5.5-5 = 0.5.
        let s = [3.0, 5.0, 1.0, 4.0, 4.0, 2.0, 6.0, 5.0, 5.5];
        let m = minima_with_dips(&s);
        assert_eq!(m, vec![(2, 3.0), (5, 2.0), (7, 0.5)]);
    }

    #[test]
    fn plateau_minimum_takes_the_middle() {
        let s = [3.0, 1.0, 1.0, 1.0, 3.0];
        assert_eq!(minima_with_dips(&s), vec![(2, 2.0)]);
    }

    #[test]
    fn separation_keeps_the_slower() {
        let t: Vec<TimeNs> = (0..10).map(|i| i * 100_000_000).collect();
        let kept = enforce_separation(vec![(2, 0.5), (3, 0.1), (8, 0.3)], &t, 250_000_000);
        assert_eq!(kept, vec![3, 8]);
    }

    #[test]
    fn parabola_vertex_refines_to_nearest_frame() {
        let t: Vec<TimeNs> = (0..21).map(|i| i * 33_333_333).collect();
        // Vertex at frame 10.4 in time: nearest frame 10.
        let tv = 10.4 * 0.033_333_333;
        let s: Vec<f64> = t
            .iter()
            .map(|&x| (x as f64 * 1e-9 - tv).powi(2) + 0.1)
            .collect();
        assert_eq!(refine(&s, &t, 12, 100_000_000), 10);
    }
}
