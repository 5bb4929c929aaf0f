//! The hand tracker against a reference tracker's output on the same video (MediaPipe's own
//! `mp.solutions.hands`, run by `tools/hands/reference.py`): how often it finds the hands the
//! reference finds, how far its landmarks lie from the reference's, and the two speeds.

use crate::geom::quantile;
use crate::track::JsonFrame;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Agreement of one tracker's frames with a reference's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Agreement {
    /// Frames compared.
    pub frames: usize,
    /// Frames where the reference found a hand.
    pub reference_frames: usize,
    /// Of those, frames where the tracker found a hand too.
    pub found: usize,
    /// `found / reference_frames`.
    pub detection_rate: f64,
    /// Frames where the tracker found a hand and the reference none.
    pub extra: usize,
    /// Median distance of a landmark from the reference's (px), over matched hands.
    pub median_px: f64,
    /// 90th percentile of the same (px).
    pub p90_px: f64,
    /// Matched hands whose handedness label agrees with the reference's, of all matched.
    pub handedness_rate: f64,
}

fn mean_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let n = a.len().min(b.len()).max(1);
    a.iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .sum::<f64>()
        / n as f64
}

/// Compares `ours` with `reference`, frame by frame (both from the same video's frames in
/// order); each reference hand is matched with the tracker's nearest hand. The error says
/// where the two disagree on the frames.
pub fn agreement(ours: &[JsonFrame], reference: &[JsonFrame]) -> Result<Agreement, String> {
    if ours.len() != reference.len() {
        return Err(format!(
            "the tracker gives {} frames, the reference {}",
            ours.len(),
            reference.len()
        ));
    }
    let (mut reference_frames, mut found, mut extra) = (0, 0, 0);
    let (mut distances, mut matched, mut same_label) = (Vec::new(), 0usize, 0usize);
    for (o, r) in ours.iter().zip(reference) {
        if r.hands.is_empty() {
            extra += usize::from(!o.hands.is_empty());
            continue;
        }
        reference_frames += 1;
        if o.hands.is_empty() {
            continue;
        }
        found += 1;
        for rh in &r.hands {
            let Some(oh) = o.hands.iter().min_by(|a, b| {
                mean_distance(&a.landmarks, &rh.landmarks)
                    .total_cmp(&mean_distance(&b.landmarks, &rh.landmarks))
            }) else {
                continue;
            };
            matched += 1;
            same_label += usize::from(oh.handedness == rh.handedness);
            distances.extend(
                oh.landmarks
                    .iter()
                    .zip(&rh.landmarks)
                    .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1])),
            );
        }
    }
    distances.sort_by(f64::total_cmp);
    Ok(Agreement {
        frames: ours.len(),
        reference_frames,
        found,
        detection_rate: found as f64 / reference_frames.max(1) as f64,
        extra,
        median_px: quantile(&distances, 0.5).unwrap_or(f64::NAN),
        p90_px: quantile(&distances, 0.9).unwrap_or(f64::NAN),
        handedness_rate: same_label as f64 / matched.max(1) as f64,
    })
}

/// MediaPipe's tracker as `tools/hands/reference.py` runs it.
#[derive(Clone, Debug)]
pub struct Reference {
    /// The Python that has mediapipe (`models/hands/mediapipe-python`).
    pub python: PathBuf,
    /// The script.
    pub script: PathBuf,
}

/// What the reference gave on one video.
#[derive(Clone, Debug)]
pub struct ReferenceRun {
    /// Its frames.
    pub frames: Vec<JsonFrame>,
    /// Its frames per second, decoding included.
    pub fps: f64,
}

impl Reference {
    /// The reference in a checkout: `models/hands/mediapipe-python` and
    /// `tools/hands/reference.py` under `root`.
    pub fn in_checkout(root: &Path) -> Reference {
        Reference {
            python: root.join("models/hands/mediapipe-python"),
            script: root.join("tools/hands/reference.py"),
        }
    }

    /// Runs the reference on `video` with at most `max_hands` hands, writing its frames into
    /// `scratch`.
    pub fn run(
        &self,
        video: &Path,
        max_hands: usize,
        scratch: &Path,
    ) -> Result<ReferenceRun, String> {
        if !self.python.is_file() {
            return Err(format!(
                "{}: no MediaPipe reference; make it with tools/hands/make-models.sh",
                self.python.display()
            ));
        }
        let out = std::process::Command::new(&self.python)
            .arg(&self.script)
            .arg(video)
            .arg(scratch)
            .args(["--max-hands", &max_hands.to_string()])
            .stderr(std::process::Stdio::null())
            .output()
            .map_err(|e| format!("{}: {e}", self.python.display()))?;
        if !out.status.success() {
            return Err(format!(
                "{} {} {}: exit {}",
                self.python.display(),
                self.script.display(),
                video.display(),
                out.status
            ));
        }
        #[derive(Deserialize)]
        struct Summary {
            fps: f64,
        }
        let stdout = String::from_utf8_lossy(&out.stdout);
        let summary: Summary = stdout
            .lines()
            .rev()
            .find_map(|l| serde_json::from_str(l).ok())
            .ok_or_else(|| format!("the reference printed no summary: {stdout}"))?;
        let text =
            std::fs::read_to_string(scratch).map_err(|e| format!("{}: {e}", scratch.display()))?;
        let frames =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", scratch.display()))?;
        Ok(ReferenceRun {
            frames,
            fps: summary.fps,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::JsonHand;

    fn frame(hands: &[(&str, f64)]) -> JsonFrame {
        JsonFrame {
            t: 0.0,
            hands: hands
                .iter()
                .map(|&(label, x)| JsonHand {
                    handedness: label.into(),
                    score: 1.0,
                    presence: None,
                    landmarks: vec![[x, 10.0]; 21],
                })
                .collect(),
        }
    }

    #[test]
    fn agreement_counts_frames_and_measures_the_nearest_hand() {
        // Reference hands in frames 0 to 3; the tracker is 2 px off in frame 0 (its nearer
        // hand), misses frame 1, is 4 px off in frame 2 with the other label, 2 px in frame 3,
        // and finds a hand in frame 4 where the reference has none.
        let mut reference = vec![frame(&[("Left", 100.0)]); 4];
        reference.push(frame(&[]));
        let ours = vec![
            frame(&[("Right", 300.0), ("Left", 102.0)]),
            frame(&[]),
            frame(&[("Right", 104.0)]),
            frame(&[("Left", 98.0)]),
            frame(&[("Left", 50.0)]),
        ];
        let a = agreement(&ours, &reference).unwrap();
        assert_eq!((a.reference_frames, a.found, a.extra), (4, 3, 1));
        assert_eq!(a.detection_rate, 0.75);
        assert!((a.handedness_rate - 2.0 / 3.0).abs() < 1e-12);
        // 42 landmark distances of 2 px and 21 of 4 px.
        assert_eq!(a.median_px, 2.0);
        assert_eq!(a.p90_px, 4.0);
        assert!(agreement(&ours[..2], &reference).is_err());
    }
}
