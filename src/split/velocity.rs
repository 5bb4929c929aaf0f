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
//!    shallower than `min_dip_rel` of the demonstration's speed scale (the 95th percentile
//!    of the smoothed speed of its fastest hand split), or than `min_dip_mps`, are dropped.
//!    The scale makes the threshold free of the track's unit: metres, millimetres or the
//!    pixels of a 2-D image track split alike.
//! 5. Of candidates closer than `min_separation_s`, the slower one is kept.
//! 6. Each split is moved to the instant the hand stopped, found by fitting a local model of
//!    a stop to the positions around it (see [`localize_stop`]), rounded to the nearest frame.

use super::{
    timeline_hand, Gap, HandChoice, Segments, SpeedScale, SplitError, SplitMethod, SplitPoint,
};
use crate::demo::{Hand, HandSample, Observation, TimeNs};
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
    /// Minimum dip depth (prominence) of a speed minimum, as a fraction of the speed scale
    /// (the 95th percentile of the smoothed speed of the fastest hand split).
    pub min_dip_rel: f64,
    /// Minimum dip depth in the track's units per second (m/s for 3-D tracks in metres), on
    /// top of the relative one: 0 leaves the relative one alone.
    pub min_dip_mps: f64,
    /// Samples with lower confidence count as missing.
    pub min_confidence: f32,
    /// Longest run of missing samples (in seconds) that is bridged by interpolation.
    pub max_bridge_s: f64,
    /// Move each split to the stop instant found by a local fit to the positions (step 6).
    pub localize: bool,
}

impl Default for VelocityParams {
    /// Defaults for daily-life manipulation: reaches last 0.4-1.5 s, so a 0.2 s window keeps
    /// the dips between them while averaging over several frames of tracker jitter (by time,
    /// at any frame rate), and a 0.25 s separation rejects wobbles within one movement. A dip
    /// must fall by an eighth of the demonstration's speed scale: a hand that slows between two
    /// movements loses most of its speed, while a tracker's jitter, after the smoothing,
    /// leaves wobbles of a small fraction of it (see `tests/it/split.rs`).
    fn default() -> Self {
        VelocityParams {
            hand: HandChoice::Right,
            window_s: 0.2,
            min_separation_s: 0.25,
            min_dip_rel: 0.125,
            min_dip_mps: 0.0,
            min_confidence: 0.5,
            max_bridge_s: 0.5,
            localize: true,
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
            ("relative min dip", self.min_dip_rel),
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
    profile(samples, hand, params, true).map(|(p, _)| p)
}

/// Hand positions, one per sample.
type Positions = Vec<[f64; 3]>;

/// Steps 1-3; the raw speed is only kept when `with_raw` (it is not needed to split).
fn profile(
    samples: &[HandSample],
    hand: Hand,
    params: &VelocityParams,
    with_raw: bool,
) -> Result<(SpeedProfile, Option<Positions>), SplitError> {
    params.check()?;
    let n = samples.len();
    if n < 3 {
        return Err(SplitError::TooFewFrames { hand, count: n });
    }
    let t: Vec<TimeNs> = samples.iter().map(|s| s.t_ns).collect();
    let (bridged_pos, gaps, bridged) = bridge(samples, hand, params)?;
    let pos = |i: usize| match &bridged_pos {
        Some(p) => p[i],
        None => samples[i].position,
    };

    // Central-difference velocity over real timestamps, accumulated into prefix sums for the
    // moving average.
    let mut prefix = vec![[0.0f64; 3]; n + 1];
    let mut raw = if with_raw {
        Vec::with_capacity(n)
    } else {
        Vec::new()
    };
    for i in 0..n {
        let (a, b) = if i == 0 {
            (0, 1)
        } else if i == n - 1 {
            (n - 2, n - 1)
        } else {
            (i - 1, i + 1)
        };
        let inv_dt = 1e9 / (t[b] - t[a]) as f64;
        let (pa, pb) = (pos(a), pos(b));
        let v = [
            (pb[0] - pa[0]) * inv_dt,
            (pb[1] - pa[1]) * inv_dt,
            (pb[2] - pa[2]) * inv_dt,
        ];
        if with_raw {
            raw.push(norm(v));
        }
        let p = prefix[i];
        prefix[i + 1] = [p[0] + v[0], p[1] + v[1], p[2] + v[2]];
    }

    // Centred moving average of the velocity vectors, by time.
    let half = (params.window_s * 0.5 * 1e9).round() as TimeNs;
    let mut smoothed = Vec::with_capacity(n);
    let (mut lo, mut hi) = (0usize, 0usize);
    for i in 0..n {
        let ti = t[i];
        while t[lo] < ti - half {
            lo += 1;
        }
        hi = hi.max(i);
        while hi + 1 < n && t[hi + 1] <= ti + half {
            hi += 1;
        }
        let inv = 1.0 / (hi + 1 - lo) as f64;
        let (a, b) = (prefix[lo], prefix[hi + 1]);
        smoothed.push(norm([
            (b[0] - a[0]) * inv,
            (b[1] - a[1]) * inv,
            (b[2] - a[2]) * inv,
        ]));
    }
    Ok((
        SpeedProfile {
            hand,
            t_ns: t,
            raw,
            smoothed,
            gaps,
            bridged_frames: bridged,
        },
        bridged_pos,
    ))
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

type Bridged = (Option<Vec<[f64; 3]>>, Vec<Gap>, usize);

/// Step 1: interpolates short runs of missing samples and reports long gaps. The positions
/// are copied only when some sample needs replacing.
fn bridge(
    samples: &[HandSample],
    hand: Hand,
    params: &VelocityParams,
) -> Result<Bridged, SplitError> {
    let n = samples.len();
    let good = |i: usize| samples[i].confidence >= params.min_confidence;
    let max_bridge = (params.max_bridge_s * 1e9).round() as TimeNs;
    let all_good = samples
        .iter()
        .all(|s| s.confidence >= params.min_confidence);
    let mut gaps = Vec::new();
    let mut bridged = 0usize;
    let Some(first) = (0..n).find(|&i| good(i)) else {
        return Err(SplitError::Parameter(format!(
            "the {hand} hand has no sample with confidence >= {}",
            params.min_confidence
        )));
    };
    let last = (0..n).rev().find(|&i| good(i)).unwrap_or(first);
    if all_good {
        for w in samples.windows(2) {
            if w[1].t_ns - w[0].t_ns > max_bridge {
                gaps.push(Gap {
                    hand,
                    start_ns: w[0].t_ns,
                    end_ns: w[1].t_ns,
                });
            }
        }
        return Ok((None, gaps, 0));
    }
    let mut pos: Vec<[f64; 3]> = samples.iter().map(|s| s.position).collect();
    // Leading and trailing runs hold the nearest good position.
    pos[..first].fill(samples[first].position);
    pos[last + 1..].fill(samples[last].position);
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
    Ok((Some(pos), gaps, bridged))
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
///
/// The signal is first reduced to its alternating sequence of local minima and the maxima
/// between them (the prominence of a minimum depends only on those), then the stack pass of
/// [`left_peaks`] runs on that short sequence in both directions.
fn minima_with_dips(s: &[f64]) -> Vec<(usize, f64)> {
    let n = s.len();
    if n < 3 {
        return Vec::new();
    }
    // Reduced sequence: (value, frame of a minimum or usize::MAX for a maximum).
    let mut seq: Vec<(f64, usize)> = Vec::new();
    let mut run_max = s[0];
    let mut i = 1;
    while i + 1 < n {
        if s[i] < s[i - 1] {
            let mut j = i;
            while j + 1 < n && s[j + 1] == s[i] {
                j += 1;
            }
            if j + 1 < n && s[j + 1] > s[j] {
                seq.push((run_max, usize::MAX));
                seq.push((s[i], (i + j) / 2));
                run_max = s[j];
            }
            i = j + 1;
        } else {
            run_max = run_max.max(s[i]);
            i += 1;
        }
    }
    if seq.is_empty() {
        return Vec::new();
    }
    run_max = run_max.max(s[n - 1]);
    seq.push((run_max, usize::MAX));
    let vals: Vec<f64> = seq.iter().map(|e| e.0).collect();
    let left = left_peaks(&vals);
    let rev: Vec<f64> = vals.iter().rev().copied().collect();
    let right_rev = left_peaks(&rev);
    let m = vals.len();
    seq.iter()
        .enumerate()
        .filter(|(_, e)| e.1 != usize::MAX)
        .map(|(k, e)| (e.1, left[k].min(right_rev[m - 1 - k]) - e.0))
        .collect()
}

/// Keeps, of candidates closer than `min_sep`, the one with the lower value (greedy
/// non-maximum suppression, lowest first); returns frames in time order.
fn enforce_separation(mut cands: Vec<(usize, f64)>, t: &[TimeNs], min_sep: TimeNs) -> Vec<usize> {
    cands.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    let mut kept = vec![false; t.len()];
    let mut out = Vec::with_capacity(cands.len());
    for (f, _) in cands {
        let tf = t[f];
        let mut clash = kept[f];
        let mut j = f;
        while !clash && j > 0 && tf - t[j - 1] < min_sep {
            j -= 1;
            clash = kept[j];
        }
        let mut j = f;
        while !clash && j + 1 < t.len() && t[j + 1] - tf < min_sep {
            j += 1;
            clash = kept[j];
        }
        if !clash {
            kept[f] = true;
            out.push(f);
        }
    }
    out.sort_unstable();
    out
}

/// Locates the instant the hand stopped near a speed minimum at frame `f`, from the positions.
///
/// A smooth movement reaches and leaves a rest point with zero velocity and (for the
/// minimum-jerk movements of human reaching) zero acceleration, so near a stop at `t_s` the
/// position is a polynomial in `d_l = max(t_s - t, 0)` and in `d_r = max(t - t_s, 0)` without
/// linear or quadratic terms: `p(t) = a + sum_k (b_k d_l^k + c_k d_r^k)` with vector
/// coefficients. Two such models are fitted by linear least squares to the positions within
/// [`LOCALIZE_HALF_WINDOW_S`] of `t_s`: the cubic onset only (`k = 3`), robust to tracker
/// jitter, and the full minimum-jerk shape (`k = 3, 4, 5`), exact on clean data. Each is
/// minimised over `t_s` on a quarter-frame grid (the cubic within two frames of `f` or
/// [`STOP_SEARCH_S`], the quintic within one frame of the cubic's best or half of that
/// time), and the Bayesian information criterion chooses between them. The moving average is
/// biased toward the slower side when the movements before and after a stop differ in speed;
/// this is not. Returns the frame nearest to the chosen `t_s`, or `f` when too few frames
/// surround it.
fn localize_stop(t: &[TimeNs], pos: &[[f64; 3]], f: usize, half: TimeNs) -> usize {
    let n = t.len();
    if f == 0 || f + 1 >= n {
        return f;
    }
    let frame = ((t[f + 1] - t[f - 1]) / 2).max(1);
    let (mut lo, mut hi) = (f, f);
    while lo > 0 && t[f] - t[lo - 1] <= half + 3 * frame {
        lo -= 1;
    }
    while hi + 1 < n && t[hi + 1] - t[f] <= half + 3 * frame {
        hi += 1;
    }
    let (t, pos) = (&t[lo..=hi], &pos[lo..=hi]);
    let cubic_row = |x: f64| {
        let (l, r) = if x < 0.0 { (-x, 0.0) } else { (0.0, x) };
        [1.0, l * l * l, r * r * r]
    };
    let quintic_row = |x: f64| {
        let (l, r) = if x < 0.0 { (-x, 0.0) } else { (0.0, x) };
        let (l3, r3) = (l * l * l, r * r * r);
        [1.0, l3, l3 * l, l3 * l * l, r3, r3 * r, r3 * r * r]
    };
    // Best of a grid of stop times `centre + k * step` for |k| <= steps.
    fn search<const K: usize>(
        t: &[TimeNs],
        pos: &[[f64; 3]],
        centre: TimeNs,
        step: TimeNs,
        steps: i64,
        half: TimeNs,
        row: impl Fn(f64) -> [f64; K] + Copy,
    ) -> Option<(f64, TimeNs, usize)> {
        let mut best: Option<(f64, TimeNs, usize)> = None;
        for k in -steps..=steps {
            let ts = centre + k * step;
            if let Some((sse, rows)) = stop_model_residual(t, pos, ts, half, row) {
                if best.is_none_or(|(b, _, _)| sse < b) {
                    best = Some((sse, ts, rows));
                }
            }
        }
        best
    }
    let bic = |(sse, _, rows): (f64, TimeNs, usize), params: usize| {
        let m = 3.0 * rows as f64;
        m * (sse.max(1e-24) / m).ln() + (3 * params + 1) as f64 * m.ln()
    };
    // The cubic on a half-frame grid within two frames (or [`STOP_SEARCH_S`], whichever is
    // longer: the moving average's bias is a time, not a number of frames), then a quarter
    // frame either side.
    let reach = (STOP_SEARCH_S * 1e9) as TimeNs;
    let steps = (reach / (frame / 2).max(1)).max(4);
    let Some(coarse) = search(t, pos, t[f - lo], frame / 2, steps, half, cubic_row) else {
        return f;
    };
    let cubic = search(t, pos, coarse.1, frame / 4, 1, half, cubic_row).unwrap_or(coarse);
    let mut ts = cubic.1;
    // The quintic is searched only when, at the cubic's best stop, it already explains the
    // data better by BIC (clean data); on jittery data the cubic wins and the search is saved.
    let promising = search(t, pos, cubic.1, frame, 0, half, quintic_row)
        .is_some_and(|q| bic(q, 7) < bic(cubic, 3));
    if promising {
        // Within a frame of it, or half of [`STOP_SEARCH_S`]: the cubic's own bias on clean
        // data is a time too.
        let steps = (reach / 2 / (frame / 2).max(1)).max(2);
        if let Some(quintic) = search(t, pos, cubic.1, frame / 2, steps, half, quintic_row) {
            if bic(quintic, 7) < bic(cubic, 3) {
                ts = quintic.1;
            }
        }
    }
    lo + nearest_frame(t, ts)
}

/// Residual sum of squares (and number of frames used) of a stop model of [`localize_stop`]
/// whose design row at time offset `x = t - ts` (seconds) is `row(x)`, over the frames within
/// `half` of `ts`; `None` when a side has fewer than 3 frames or the fit is degenerate.
fn stop_model_residual<const K: usize>(
    t: &[TimeNs],
    pos: &[[f64; 3]],
    ts: TimeNs,
    half: TimeNs,
    row: impl Fn(f64) -> [f64; K],
) -> Option<(f64, usize)> {
    let mut ata = [[0.0f64; K]; K];
    let mut atb = [[0.0f64; 3]; K];
    let mut btb = 0.0;
    let (mut left, mut right) = (0, 0);
    let mut rows = 0;
    for (ti, p) in t.iter().zip(pos) {
        let d = ti - ts;
        if d.abs() > half {
            continue;
        }
        left += (d < 0) as usize;
        right += (d > 0) as usize;
        let r = row(d as f64 * 1e-9);
        for a in 0..K {
            for b in a..K {
                ata[a][b] += r[a] * r[b];
            }
            for c in 0..3 {
                atb[a][c] += r[a] * p[c];
            }
        }
        btb += p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        rows += 1;
    }
    if left < 3 || right < 3 || rows <= K {
        return None;
    }
    // Cholesky of the normal matrix; SSE = b'b - y'y with L y = A'b.
    let mut l = [[0.0f64; K]; K];
    for i in 0..K {
        for j in 0..=i {
            let mut sum = ata[j][i];
            for (a, b) in l[i][..j].iter().zip(&l[j][..j]) {
                sum -= a * b;
            }
            if i == j {
                if sum <= 1e-13 * ata[i][i] {
                    return None;
                }
                l[i][i] = sum.sqrt();
            } else {
                l[i][j] = sum / l[j][j];
            }
        }
    }
    let mut explained = 0.0;
    #[allow(clippy::needless_range_loop)]
    for c in 0..3 {
        let mut y = [0.0f64; K];
        for i in 0..K {
            let mut sum = atb[i][c];
            for j in 0..i {
                sum -= l[i][j] * y[j];
            }
            y[i] = sum / l[i][i];
        }
        explained += y.iter().map(|v| v * v).sum::<f64>();
    }
    Some(((btb - explained).max(0.0), rows))
}

/// Half-width of the neighbourhood the stop models are fitted over, seconds.
const LOCALIZE_HALF_WINDOW_S: f64 = 0.3;

/// How far from the smoothed speed's minimum the stop is searched at least (s): two frames
/// at 30 Hz, about the largest bias of the moving-average window toward a stop's slower side.
const STOP_SEARCH_S: f64 = 1.0 / 15.0;

/// Split frames of one hand's speed profile (steps 4-6), plus the ends of long gaps.
fn split_frames(
    profile: &SpeedProfile,
    pos: &[[f64; 3]],
    params: &VelocityParams,
    min_dip: f64,
) -> Vec<usize> {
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
        .filter(|&(f, dip)| dip >= min_dip && !in_gap(t[f]))
        .map(|(f, _)| (f, s[f]))
        .collect();
    let min_sep = (params.min_separation_s * 1e9).round() as TimeNs;
    let half = (LOCALIZE_HALF_WINDOW_S * 1e9).round() as TimeNs;
    let mut frames: Vec<usize> = enforce_separation(cands, t, min_sep)
        .into_iter()
        .map(|f| {
            if params.localize {
                localize_stop(t, pos, f, half)
            } else {
                f
            }
        })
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
pub fn split_velocity(demo: &Observation, params: &VelocityParams) -> Result<Segments, SplitError> {
    params.check()?;
    let timeline = timeline_hand(demo, params.hand)?;
    let mut times: Vec<TimeNs> = Vec::new();
    let mut points: Vec<(SplitPoint, f64)> = Vec::new();
    let mut gaps = Vec::new();
    let mut bridged = 0;
    // The timeline hand goes first, so its timestamps are at hand for mapping the other's.
    let mut hands: Vec<Hand> = params.hand.hands().to_vec();
    hands.sort_by_key(|&h| h != timeline);
    let mut profiles = Vec::new();
    for hand in hands {
        let samples = demo.hand(hand);
        if samples.is_empty() {
            continue;
        }
        let (profile, bridged_pos) = profile(samples, hand, params, false)?;
        let pos: Vec<[f64; 3]> = match bridged_pos {
            Some(p) => p,
            None if params.localize => samples.iter().map(|s| s.position).collect(),
            None => Vec::new(),
        };
        profiles.push((hand, profile, pos));
    }
    let scale = speed_scale(profiles.iter().map(|(_, p, _)| p), params);
    for (hand, profile, pos) in profiles {
        let frames = split_frames(&profile, &pos, params, scale.min_dip);
        gaps.extend(profile.gaps.iter().copied());
        bridged += profile.bridged_frames;
        let smoothed = profile.smoothed;
        if hand == timeline {
            times = profile.t_ns;
            for f in frames {
                points.push((
                    SplitPoint {
                        frame: f,
                        t_ns: times[f],
                        speed: Some(smoothed[f]),
                    },
                    smoothed[f],
                ));
            }
        } else {
            for f in frames {
                let frame = nearest_frame(&times, profile.t_ns[f]);
                points.push((
                    SplitPoint {
                        frame,
                        t_ns: times[frame],
                        speed: Some(smoothed[f]),
                    },
                    smoothed[f],
                ));
            }
        }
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
    let mut out = Segments::from_split_frames(
        SplitMethod::Velocity(params.clone()),
        timeline,
        &times,
        points.into_iter().map(|(p, _)| p).collect(),
        gaps,
        bridged,
    );
    out.speed_scale = Some(scale);
    Ok(out)
}

/// The speed scale of the hands' smoothed speeds (the largest of their 95th percentiles) and
/// the dip depth a split needs from it: `min_dip_rel` of the scale, at least `min_dip_mps`.
fn speed_scale<'a>(
    profiles: impl Iterator<Item = &'a SpeedProfile>,
    params: &VelocityParams,
) -> SpeedScale {
    let p95 = profiles
        .map(|p| {
            let mut v: Vec<f64> = p
                .smoothed
                .iter()
                .copied()
                .filter(|x| x.is_finite())
                .collect();
            v.sort_by(f64::total_cmp);
            v.get((v.len() as f64 * 0.95) as usize)
                .or(v.last())
                .copied()
                .unwrap_or(0.0)
        })
        .fold(0.0, f64::max);
    SpeedScale {
        p95,
        min_dip: (params.min_dip_rel * p95).max(params.min_dip_mps),
    }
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
        // Frame 2 (1.0) is the global minimum: nothing lower on either side, so the peaks are
        // the highest values to each end, 5 and 6: depth 5 - 1 = 4. Frame 5 (2.0): to the left
        // the walk stops at frame 2 (lower) with peak 4, to the right it reaches the end with
        // peak 6: depth 4 - 2 = 2. Frame 7 (5.0) is a notch on a slope: peak 6 on the left,
        // 5.5 to the right end: depth 0.5.
        let s = [3.0, 5.0, 1.0, 4.0, 4.0, 2.0, 6.0, 5.0, 5.5];
        let m = minima_with_dips(&s);
        assert_eq!(m, vec![(2, 4.0), (5, 2.0), (7, 0.5)]);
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
}
