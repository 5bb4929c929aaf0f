//! Hands from RGB video: MediaPipe's palm detector and 21-point hand-landmark model, converted
//! to ONNX (`tools/hands/make-models.sh`) and run through `ort`, with MediaPipe's tracking
//! scheme: a hand found in one frame gives the region its landmarks are looked for in the
//! next, and the palm detector runs only while fewer hands than wanted are tracked.

pub mod articulated;
pub mod depth;
pub mod edges;
pub mod flow;
pub mod landmark;
pub mod observe;
pub mod overlay;
pub mod palm;
pub mod part;
pub mod pnp;
pub mod roi;
#[cfg(feature = "video")]
pub mod video;

use crate::onnx::Backend;
use landmark::HandLandmarks;
use ort::session::Session;
use ort::value::Tensor;
use roi::{crop, Border, Image, NormRect};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The models' folder when none is given.
pub const DEFAULT_MODELS: &str = "models/hands";
/// The palm detector's file in the models' folder.
pub const PALM_MODEL: &str = "palm_detection_full.onnx";
/// The landmark model's file in the models' folder.
pub const LANDMARK_MODEL: &str = "hand_landmark_full.onnx";
/// Overlap above which a newly detected hand is one already tracked.
const SAME_HAND_IOU: f64 = 0.5;

/// Tracking hands failed.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// The input (video, image) is missing or unreadable.
    #[error("{path}: {message}")]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A model is missing, unreadable, or not the one expected.
    #[error("{path}: {message}")]
    Model {
        /// The model file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Running a model failed.
    #[error("running {model}: {message}")]
    Run {
        /// The model's name.
        model: &'static str,
        /// What failed.
        message: String,
    },
}

/// How hands are tracked.
#[derive(Clone, Debug)]
pub struct TrackOptions {
    /// The folder of the two ONNX models.
    pub models: PathBuf,
    /// The runtime the models run on.
    pub backend: Backend,
    /// At most this many hands.
    pub max_hands: usize,
    /// A palm needs at least this score (0..1).
    pub min_detection: f64,
    /// A tracked hand is kept while the landmark model's presence is at least this (0..1).
    pub min_presence: f64,
    /// While some hands are tracked but fewer than `max_hands`, the palm detector looks for
    /// more at most this often (s); 0 looks on every frame, as MediaPipe does. With no hand
    /// tracked it looks on every frame.
    pub redetect_s: f64,
    /// Threads each model runs on.
    pub threads: usize,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            models: PathBuf::from(DEFAULT_MODELS),
            backend: Backend::Tract,
            max_hands: 2,
            min_detection: 0.5,
            min_presence: 0.5,
            redetect_s: 0.25,
            threads: 1,
        }
    }
}

/// Work done on one frame, for the tracker's figures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameWork {
    /// Whether the palm detector ran.
    pub detected: bool,
    /// How many times the landmark model ran.
    pub landmark_runs: usize,
}

/// A hand tracker over a sequence of frames of one camera.
pub struct HandTracker {
    options: TrackOptions,
    palm: Session,
    landmark: Session,
    anchors: Vec<[f64; 2]>,
    tracked: Vec<NormRect>,
    last_detection: Option<f64>,
}

fn load(options: &TrackOptions, file: &str) -> Result<Session, TrackError> {
    let path = options.models.join(file);
    if !path.is_file() {
        return Err(TrackError::Model {
            path,
            message: "no such model; make the hand models with tools/hands/make-models.sh".into(),
        });
    }
    crate::onnx::session(&path, &options.backend, Some(options.threads.max(1)))
        .map_err(|message| TrackError::Model { path, message })
}

/// Runs a one-input image model and returns its outputs by name, flattened.
fn run(
    session: &mut Session,
    model: &'static str,
    input: Vec<f32>,
    size: usize,
    outputs: &[(&str, usize)],
) -> Result<Vec<Vec<f32>>, TrackError> {
    let err = |e: ort::Error| TrackError::Run {
        model,
        message: e.to_string(),
    };
    let tensor = Tensor::from_array(([1usize, size, size, 3], input)).map_err(err)?;
    let out = session
        .run(ort::inputs!["input_1" => tensor])
        .map_err(err)?;

    outputs
        .iter()
        .map(|&(name, len)| {
            let value = out.get(name).ok_or_else(|| TrackError::Run {
                model,
                message: format!("no output '{name}': not MediaPipe's model"),
            })?;
            let (_, data) = value.try_extract_tensor::<f32>().map_err(err)?;
            if data.len() != len {
                return Err(TrackError::Run {
                    model,
                    message: format!(
                        "output '{name}' holds {} values, not {len}: not MediaPipe's model",
                        data.len()
                    ),
                });
            }
            Ok(data.to_vec())
        })
        .collect()
}

impl HandTracker {
    /// Loads the two models.
    pub fn new(options: TrackOptions) -> Result<HandTracker, TrackError> {
        let palm = load(&options, PALM_MODEL)?;
        let landmark = load(&options, LANDMARK_MODEL)?;
        Ok(HandTracker {
            options,
            palm,
            landmark,
            anchors: palm::anchors(),
            tracked: Vec::new(),
            last_detection: None,
        })
    }

    /// Forgets the hands tracked so far (the next frame starts with a detection).
    pub fn reset(&mut self) {
        self.tracked.clear();
        self.last_detection = None;
    }

    /// The hands in the next frame, taken at `t` seconds, and the work it took.
    pub fn track(
        &mut self,
        image: &Image,
        t: f64,
    ) -> Result<(Vec<HandLandmarks>, FrameWork), TrackError> {
        let mut work = FrameWork::default();
        let tracked = std::mem::take(&mut self.tracked);
        let mut found = Vec::new();
        let due = self
            .last_detection
            .is_none_or(|last| t - last >= self.options.redetect_s || t < last);
        if tracked.is_empty() || (tracked.len() < self.options.max_hands && due) {
            self.last_detection = Some(t);
            work.detected = true;
            found = self.detect(image)?;
            found.truncate(self.options.max_hands);
        }
        let regions = associate(found, tracked);
        let (iw, ih) = (image.width as f64, image.height as f64);
        let mut hands = Vec::new();
        for region in regions {
            work.landmark_runs += 1;
            let Some(hand) = self.landmarks(image, &region)? else {
                continue;
            };
            if hand.presence.is_nan() || hand.presence < self.options.min_presence {
                continue;
            }
            self.tracked
                .push(landmark::next_region(&hand.points, iw, ih));
            hands.push(hand);
        }
        Ok((hands, work))
    }

    /// Hand regions from the palm detector over the whole image, best first.
    fn detect(&mut self, image: &Image) -> Result<Vec<NormRect>, TrackError> {
        let (iw, ih) = (image.width as f64, image.height as f64);
        // Letterboxed to a square: the long side fills the input.
        let side = iw.max(ih);
        let (pad_x, pad_y) = ((side - iw) / 2.0 / side, (side - ih) / 2.0 / side);
        let square = NormRect {
            cx: 0.5,
            cy: 0.5,
            w: side / iw,
            h: side / ih,
            rotation: 0.0,
        };
        let input = crop(image, &square, palm::INPUT, Border::Zero);
        let out = run(
            &mut self.palm,
            "the palm detector",
            input,
            palm::INPUT,
            &[
                ("Identity", palm::ANCHORS * palm::COORDS),
                ("Identity_1", palm::ANCHORS),
            ],
        )?;
        let palms = palm::decode(&out[0], &out[1], &self.anchors, self.options.min_detection);
        Ok(palm::suppress(palms)
            .into_iter()
            .map(|p| palm::hand_region(&palm::unletterbox(p, pad_x, pad_y), iw, ih))
            .collect())
    }

    /// The landmark model's reading of one region.
    fn landmarks(
        &mut self,
        image: &Image,
        region: &NormRect,
    ) -> Result<Option<HandLandmarks>, TrackError> {
        let input = crop(image, region, landmark::INPUT, Border::Replicate);
        let out = run(
            &mut self.landmark,
            "the hand-landmark model",
            input,
            landmark::INPUT,
            &[
                ("Identity", 3 * landmark::POINTS),
                ("Identity_1", 1),
                ("Identity_2", 1),
                ("Identity_3", 3 * landmark::POINTS),
            ],
        )?;
        let score = |v: &[f32]| v.first().copied().unwrap_or(0.0);
        Ok(landmark::project(
            &out[0],
            &out[3],
            score(&out[1]),
            score(&out[2]),
            region,
        ))
    }
}

/// The regions to read landmarks in: newly detected hands, then the tracked ones, each
/// replacing any earlier one it overlaps by more than [`SAME_HAND_IOU`] (a tracked hand wins
/// over its new detection, and two regions that drifted onto one hand become one).
pub fn associate(detected: Vec<NormRect>, tracked: Vec<NormRect>) -> Vec<NormRect> {
    let mut out: Vec<NormRect> = Vec::new();
    for r in detected.into_iter().chain(tracked) {
        out.retain(|e| e.iou(&r) <= SAME_HAND_IOU);
        out.push(r);
    }
    out
}

/// One hand of one frame as `lfo track --json` writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JsonHand {
    /// MediaPipe's label, "Left" or "Right" (mirrored: "Left" is a person's right hand in an
    /// unmirrored camera image).
    pub handedness: String,
    /// The label's score, 0..1.
    pub score: f64,
    /// The landmark model's hand presence, 0..1 (absent from a reference that does not give
    /// it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub presence: Option<f64>,
    /// The 21 landmarks in pixels.
    pub landmarks: Vec<[f64; 2]>,
}

/// One frame as `lfo track --json` writes it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JsonFrame {
    /// Time from the video's start (s).
    pub t: f64,
    /// The hands found.
    pub hands: Vec<JsonHand>,
}

/// The hands of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedFrame {
    /// Time from the video's start (s).
    pub t: f64,
    /// The hands found.
    pub hands: Vec<HandLandmarks>,
    /// The work it took.
    pub work: FrameWork,
}

impl TrackedFrame {
    /// The frame as `--json` writes it, for an image of `width` x `height` pixels.
    pub fn json(&self, width: usize, height: usize) -> JsonFrame {
        JsonFrame {
            t: self.t,
            hands: self
                .hands
                .iter()
                .map(|h| {
                    let (label, score) = h.handedness();
                    JsonHand {
                        handedness: label.to_string(),
                        score,
                        presence: Some(h.presence),
                        landmarks: h.pixels(width as f64, height as f64),
                    }
                })
                .collect(),
        }
    }
}

/// Every frame of a video, tracked.
#[derive(Clone, Debug, PartialEq)]
pub struct VideoTracks {
    /// The video.
    pub path: PathBuf,
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Frames per second the video declares (0 when unknown).
    pub frame_rate: f64,
    /// The frames, in order.
    pub frames: Vec<TrackedFrame>,
    /// Seconds spent decoding (on its own thread).
    pub decode_s: f64,
    /// Seconds spent tracking.
    pub track_s: f64,
    /// Seconds from opening the video to its last frame tracked.
    pub wall_s: f64,
    /// Seconds of that spent loading the models.
    pub load_s: f64,
}

impl VideoTracks {
    /// Frames per second from the first frame decoded to the last tracked, decoding
    /// included, model loading not.
    pub fn fps(&self) -> f64 {
        self.frames.len() as f64 / (self.wall_s - self.load_s).max(1e-9)
    }

    /// The frames as `--json` writes them.
    pub fn json(&self) -> Vec<JsonFrame> {
        self.frames
            .iter()
            .map(|f| f.json(self.width, self.height))
            .collect()
    }
}

/// Tracks the hands of every frame of the video at `path`; `each` sees every frame as it is
/// tracked (for progress), with its image. Frames are decoded on a second thread while the
/// models run.
#[cfg(feature = "video")]
pub fn track_video(
    path: &Path,
    options: &TrackOptions,
    mut each: impl FnMut(&TrackedFrame, &Image),
) -> Result<VideoTracks, TrackError> {
    /// What the decoding thread sends: the video's size and rate once, then its frames.
    enum Decoded {
        Opened(usize, usize, f64),
        Frame(f64, Image, f64),
    }
    // The video is checked before the models load, so that a bad video is named as such.
    drop(video::VideoReader::open(path)?);
    let start = std::time::Instant::now();
    let mut tracker = HandTracker::new(options.clone())?;
    let load_s = start.elapsed().as_secs_f64();
    let (tx, rx) = std::sync::mpsc::sync_channel::<Result<Decoded, TrackError>>(4);
    let owned = path.to_path_buf();
    let decoder = move || {
        let mut reader = match video::VideoReader::open(&owned) {
            Ok(r) => r,
            Err(e) => return drop(tx.send(Err(e))),
        };
        let opened = Decoded::Opened(reader.width, reader.height, reader.frame_rate);
        if tx.send(Ok(opened)).is_err() {
            return;
        }
        loop {
            let t0 = std::time::Instant::now();
            let next = reader.next_frame();
            let spent = t0.elapsed().as_secs_f64();
            let sent = match next {
                Ok(Some((t, image))) => tx.send(Ok(Decoded::Frame(t, image, spent))),
                Ok(None) => return,
                Err(e) => return drop(tx.send(Err(e))),
            };
            if sent.is_err() {
                return;
            }
        }
    };
    let mut frames = Vec::new();
    let (mut width, mut height, mut frame_rate) = (0, 0, 0.0);
    let (mut decode_s, mut track_s) = (0.0, 0.0);
    std::thread::scope(|scope| -> Result<(), TrackError> {
        scope.spawn(decoder);
        for decoded in rx {
            let (t, image, spent) = match decoded? {
                Decoded::Opened(w, h, rate) => {
                    (width, height, frame_rate) = (w, h, rate);
                    continue;
                }
                Decoded::Frame(t, image, spent) => (t, image, spent),
            };
            decode_s += spent;
            let t1 = std::time::Instant::now();
            let (hands, work) = tracker.track(&image, t)?;
            track_s += t1.elapsed().as_secs_f64();
            let frame = TrackedFrame { t, hands, work };
            each(&frame, &image);
            frames.push(frame);
        }
        Ok(())
    })?;
    if frames.is_empty() {
        return Err(TrackError::Input {
            path: path.to_path_buf(),
            message: "the video holds no frame that decodes".into(),
        });
    }
    Ok(VideoTracks {
        path: path.to_path_buf(),
        width,
        height,
        frame_rate,
        frames,
        decode_s,
        track_s,
        wall_s: start.elapsed().as_secs_f64(),
        load_s,
    })
}

/// Tracking from video needs the `video` feature; without it every video is refused.
#[cfg(not(feature = "video"))]
pub fn track_video(
    path: &Path,
    _options: &TrackOptions,
    _each: impl FnMut(&TrackedFrame, &Image),
) -> Result<VideoTracks, TrackError> {
    Err(TrackError::Input {
        path: path.to_path_buf(),
        message: "this build of lfo reads no video (build it with the video feature)".into(),
    })
}

/// The size of a video's frames (width, height in pixels).
pub fn video_size(path: &Path) -> Result<(usize, usize), TrackError> {
    #[cfg(feature = "video")]
    {
        let reader = video::VideoReader::open(path)?;
        Ok((reader.width, reader.height))
    }
    #[cfg(not(feature = "video"))]
    Err(TrackError::Input {
        path: path.to_path_buf(),
        message: "this build of lfo reads no video (build it with the video feature)".into(),
    })
}

/// Whether both hand models are in the folder `models`.
pub fn models_present(models: &Path) -> bool {
    models.join(PALM_MODEL).is_file() && models.join(LANDMARK_MODEL).is_file()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect(cx: f64) -> NormRect {
        NormRect {
            cx,
            cy: 0.5,
            w: 0.2,
            h: 0.2,
            rotation: 0.0,
        }
    }

    #[test]
    fn a_tracked_hand_replaces_its_new_detection_and_drifted_twins_become_one() {
        // Detections at 0.30 and 0.70; tracked hands at 0.31 (the first detection's hand) and
        // 0.32 (a twin that drifted onto it): the tracked 0.31 replaces the detection, the
        // twin replaces it in turn, and the other detection stays.
        let out = associate(vec![rect(0.30), rect(0.70)], vec![rect(0.31), rect(0.32)]);
        assert_eq!(out, vec![rect(0.70), rect(0.32)]);
        // Apart by more than the overlap threshold (IoU 1/3), both stay.
        assert_eq!(associate(vec![rect(0.3)], vec![rect(0.4)]).len(), 2);
    }
}
