//! Demonstrations: what body tracking recorded of a person doing a task, what they said, and
//! (for synthetic or annotated demonstrations) the ground truth.
//!
//! A [`Demonstration`] is read from MCAP ([`mcap`]), imported from Azure Kinect body-tracking
//! JSON or Kinect v2 joint CSV ([`kinect`]), or generated synthetically. [`load`] picks the
//! reader from the file's contents.

pub mod calibration;
mod error;
pub mod kinect;
pub mod mcap;
mod sanity;
mod truth;

pub use error::{DemoError, InvalidDemo};
pub use sanity::{measured_rate_hz, MAX_RATE_HZ, MAX_SPAN_NS};
pub use truth::*;

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Nanoseconds since the start of the recording.
pub type TimeNs = i64;

/// Nanoseconds per second.
pub const NS_PER_S: f64 = 1e9;

/// Converts nanoseconds to seconds.
pub fn ns_to_s(t: TimeNs) -> f64 {
    t as f64 / NS_PER_S
}

/// Converts seconds to nanoseconds, rounded to the nearest nanosecond.
pub fn s_to_ns(t: f64) -> TimeNs {
    (t * NS_PER_S).round() as TimeNs
}

/// Which hand a track belongs to.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[serde(rename_all = "lowercase")]
pub enum Hand {
    /// The demonstrator's left hand.
    Left,
    /// The demonstrator's right hand.
    Right,
}

impl Hand {
    /// Both hands, left first.
    pub const BOTH: [Hand; 2] = [Hand::Left, Hand::Right];

    /// The lower-case name used in topics and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Hand::Left => "left",
            Hand::Right => "right",
        }
    }
}

impl std::fmt::Display for Hand {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One tracked hand position.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct HandSample {
    /// Time of the sample.
    pub t_ns: TimeNs,
    /// Position in metres, in the demonstration's frame of reference.
    pub position: [f64; 3],
    /// Tracking confidence in [0, 1] (1 = tracked, 0 = not tracked).
    pub confidence: f32,
}

/// One point of a hand path: a time and a position in metres.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct PathPoint {
    /// Time of the point.
    pub t_ns: TimeNs,
    /// Position in metres (world frame, Z up).
    pub position: [f64; 3],
}

impl From<HandSample> for PathPoint {
    fn from(s: HandSample) -> Self {
        PathPoint {
            t_ns: s.t_ns,
            position: s.position,
        }
    }
}

impl From<&HandSample> for PathPoint {
    fn from(s: &HandSample) -> Self {
        PathPoint::from(*s)
    }
}

/// The frame of reference positions are given in.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Reference {
    /// The tracking camera's frame (as body tracking reports it).
    #[default]
    Camera,
    /// The scene's world frame (right-handed, Z up).
    World,
}

/// Where a demonstration came from and how it was recorded.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
pub struct Metadata {
    /// Free text naming the source (device, importer, generator and its seed, ...).
    pub source: String,
    /// Nominal frame rate of the hand tracks in Hz (0 when unknown).
    pub frame_rate_hz: f64,
    /// Frame of reference of all positions.
    pub reference: Reference,
    /// Frame name used in Foxglove messages (e.g. "camera" or "world").
    pub frame_id: String,
    /// Further key/value facts (scene, script, seed, original file, ...).
    #[serde(default)]
    pub extra: BTreeMap<String, String>,
}

/// The metadata key of a recording's camera calibration: the camera-to-world pose.
pub const CALIBRATION_KEY: &str = "camera_to_world";

/// The metadata key of the up direction a recording's body tracking shows in the camera's
/// frame (the floor plane from the feet, [`FloorEstimate`]), where the recording has no
/// calibration.
pub const FLOOR_KEY: &str = "floor_from_feet";

/// The floor as a standing person's tracked body shows it in the camera's frame: the up
/// direction (from the feet to the head, averaged) and a point on the floor (the feet).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct FloorEstimate {
    /// Unit up direction in the camera's frame.
    pub up: [f64; 3],
    /// The feet's mean position in the camera's frame (m): a point on the floor.
    pub floor_point: [f64; 3],
    /// How many frames the estimate rests on.
    pub frames: usize,
    /// The spread of the frames' up directions about the mean (degrees, RMS).
    pub spread_deg: f64,
}

impl FloorEstimate {
    /// A camera pose turned (about the camera) so that the up direction this estimate shows
    /// is the world's up, its optical axis keeping its heading: the camera's tilt from the
    /// floor plane, its heading and position from `camera` (the scene's).
    pub fn level(&self, camera: &crate::geom::Iso3) -> crate::geom::Iso3 {
        use rapier3d::glamx::{DQuat, DVec3};
        let up = camera.rotation * DVec3::from_array(self.up);
        let level = DQuat::from_rotation_arc(up.normalize(), DVec3::Z) * camera.rotation;
        // The levelling turned the optical axis's heading a little: turned back about the up.
        let heading = |q: DQuat| {
            let f = q * DVec3::Z;
            f.y.atan2(f.x)
        };
        let back = DQuat::from_rotation_z(heading(camera.rotation) - heading(level));
        crate::geom::Iso3::from_parts(camera.translation, (back * level).normalize())
    }
}

/// A camera pose as a recording's metadata holds it:
/// A camera pose as [`calibration_text`] writes it; the error says what is wrong with it.
pub fn parse_calibration(text: &str) -> Result<crate::geom::Iso3, String> {
    #[derive(Deserialize)]
    struct Extrinsics {
        position: [f64; 3],
        orientation_xyzw: [f64; 4],
    }
    let e: Extrinsics = serde_json::from_str(text).map_err(|e| format!("is not a pose: {e}"))?;
    let [x, y, z, w] = e.orientation_xyzw;
    let q = rapier3d::glamx::DQuat::from_xyzw(x, y, z, w);
    if !(q.length() > 1e-9 && e.position.iter().all(|v| v.is_finite())) {
        return Err("has a bad orientation or position".into());
    }
    Ok(crate::geom::Iso3::from_parts(
        rapier3d::glamx::DVec3::from_array(e.position),
        q.normalize(),
    ))
}

/// `{"orientation_xyzw": [x, y, z, w], "position": [x, y, z]}`.
pub fn calibration_text(pose: &crate::geom::Iso3) -> String {
    serde_json::json!({
        "position": pose.translation.to_array(),
        "orientation_xyzw": pose.rotation.to_array(),
    })
    .to_string()
}

impl Metadata {
    /// The camera calibration the recording holds, if any; an error where the value is not a
    /// pose.
    pub fn calibration(&self) -> Result<Option<crate::geom::Iso3>, String> {
        self.extra
            .get(CALIBRATION_KEY)
            .map(|text| {
                parse_calibration(text).map_err(|e| format!("metadata camera_to_world {e}"))
            })
            .transpose()
    }

    /// The floor estimate the recording holds ([`FLOOR_KEY`]), if any and well-formed.
    pub fn floor_estimate(&self) -> Option<FloorEstimate> {
        let f: FloorEstimate = serde_json::from_str(self.extra.get(FLOOR_KEY)?).ok()?;
        let up = rapier3d::glamx::DVec3::from_array(f.up);
        (up.is_finite() && (up.length() - 1.0).abs() < 1e-6).then_some(f)
    }

    /// Sets the recording's camera calibration.
    pub fn set_calibration(&mut self, pose: &crate::geom::Iso3) {
        self.extra
            .insert(CALIBRATION_KEY.to_owned(), calibration_text(pose));
    }
}

/// The bones of a hand between its 21 landmarks (MediaPipe's order).
pub const HAND_BONES: [(usize, usize); 21] = [
    (0, 1),
    (1, 2),
    (2, 3),
    (3, 4),
    (0, 5),
    (5, 6),
    (6, 7),
    (7, 8),
    (5, 9),
    (9, 10),
    (10, 11),
    (11, 12),
    (9, 13),
    (13, 14),
    (14, 15),
    (15, 16),
    (13, 17),
    (0, 17),
    (17, 18),
    (18, 19),
    (19, 20),
];

/// A timestamped pose of an object.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct PoseSample {
    /// Time of the pose.
    pub t_ns: TimeNs,
    /// Position in metres.
    pub position: [f64; 3],
    /// Orientation as a unit quaternion (x, y, z, w).
    pub orientation: [f64; 4],
}

impl PoseSample {
    /// The pose as a transform, or none where it is not finite or its quaternion is zero.
    pub fn to_iso(&self) -> Option<crate::geom::Iso3> {
        let [x, y, z, w] = self.orientation;
        let q = rapier3d::glamx::DQuat::from_xyzw(x, y, z, w);
        let ok = self
            .position
            .iter()
            .chain(self.orientation.iter())
            .all(|v| v.is_finite())
            && q.length() > 1e-6;
        ok.then(|| {
            crate::geom::Iso3::from_parts(
                rapier3d::glamx::DVec3::from_array(self.position),
                q.normalize(),
            )
        })
    }
}

/// The poses of one named object over time.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ObjectTrack {
    /// Object name as in the scene (e.g. "cup", "microwave_door").
    pub name: String,
    /// Poses in time order.
    pub poses: Vec<PoseSample>,
}

/// One encoded camera image.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct RgbFrame {
    /// Time of the image.
    pub t_ns: TimeNs,
    /// Image encoding as Foxglove names it ("jpeg", "png", ...).
    pub format: String,
    /// Encoded image bytes.
    pub data: Vec<u8>,
}

/// What the sensors of a recording gave: hand tracks with confidence, object pose tracks,
/// the calibrated camera (in the metadata), timed instructions and optional camera images.
/// This is all the chain's stages see.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
pub struct Observation {
    /// Source, frame rate, frame of reference and calibration.
    pub metadata: Metadata,
    /// Left-hand positions in time order (may be empty).
    pub left: Vec<HandSample>,
    /// Right-hand positions in time order (may be empty).
    pub right: Vec<HandSample>,
    /// What the demonstrator said, one sentence per instruction, in order.
    pub instructions: Vec<String>,
    /// Tracked object poses over time, as an object tracker reported them.
    pub objects: Vec<ObjectTrack>,
    /// Camera images, when recorded.
    pub frames: Vec<RgbFrame>,
    /// Hand landmarks seen in the camera's images (a video hand tracker's output), in time
    /// order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub landmarks: Vec<HandLandmarkSample>,
    /// The camera's intrinsics, where the recording comes from its images.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intrinsics: Option<Intrinsics>,
}

/// Landmarks of a hand: the wrist, then four joints of each finger from the thumb.
pub const HAND_LANDMARKS: usize = 21;

/// One hand's landmarks in one camera image.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct HandLandmarkSample {
    /// Time of the image.
    pub t_ns: TimeNs,
    /// Whose hand.
    pub hand: Hand,
    /// The tracker's confidence that a hand is there, 0..1.
    pub score: f32,
    /// The 21 landmarks in the image (pixels, x right, y down).
    pub image: Vec<[f64; 2]>,
    /// The 21 landmarks in metres about the hand's centre, axes as the camera's (x right, y
    /// down, z forward), as the tracker estimates the hand's shape.
    pub metric: Vec<[f64; 3]>,
}

/// A pinhole camera's intrinsics (OpenCV's convention: x right, y down, z forward).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
pub struct Intrinsics {
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// Focal length along x (px).
    pub fx: f64,
    /// Focal length along y (px).
    pub fy: f64,
    /// Principal point x (px).
    pub cx: f64,
    /// Principal point y (px).
    pub cy: f64,
}

impl Intrinsics {
    /// The intrinsics of a `width` x `height` image with horizontal field of view `fov_deg`,
    /// square pixels and the principal point at the centre.
    pub fn from_fov(width: u32, height: u32, fov_deg: f64) -> Intrinsics {
        let f = width as f64 / 2.0 / (fov_deg.to_radians() / 2.0).tan();
        Intrinsics {
            width,
            height,
            fx: f,
            fy: f,
            cx: width as f64 / 2.0,
            cy: height as f64 / 2.0,
        }
    }

    /// What is wrong with these intrinsics, if anything.
    pub fn problem(&self) -> Option<String> {
        let positive = [self.fx, self.fy].iter().all(|v| v.is_finite() && *v > 0.0);
        let centre = [self.cx, self.cy].iter().all(|v| v.is_finite());
        if self.width == 0 || self.height == 0 || !positive || !centre {
            return Some(format!(
                "camera intrinsics {}x{} px, fx {}, fy {}, cx {}, cy {}: the size and focal lengths must be positive and all finite",
                self.width, self.height, self.fx, self.fy, self.cx, self.cy
            ));
        }
        None
    }
}

/// A recorded (or generated) human demonstration: its observation and, for synthetic or
/// annotated demonstrations, its truth. It dereferences to its [`Observation`], which is
/// what the chain takes.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
pub struct Demonstration {
    /// What the sensors gave.
    #[serde(flatten)]
    pub observation: Observation,
    /// What really happened, for evaluation only.
    pub truth: Option<Truth>,
}

impl std::ops::Deref for Demonstration {
    type Target = Observation;
    fn deref(&self) -> &Observation {
        &self.observation
    }
}

impl std::ops::DerefMut for Demonstration {
    fn deref_mut(&mut self) -> &mut Observation {
        &mut self.observation
    }
}

impl Observation {
    /// The samples of one hand.
    pub fn hand(&self, hand: Hand) -> &[HandSample] {
        match hand {
            Hand::Left => &self.left,
            Hand::Right => &self.right,
        }
    }

    /// Mutable access to the samples of one hand.
    pub fn hand_mut(&mut self, hand: Hand) -> &mut Vec<HandSample> {
        match hand {
            Hand::Left => &mut self.left,
            Hand::Right => &mut self.right,
        }
    }

    /// The hands that have samples.
    pub fn hands_present(&self) -> Vec<Hand> {
        Hand::BOTH
            .into_iter()
            .filter(|&h| !self.hand(h).is_empty())
            .collect()
    }

    /// First and last timestamps over both hands, or `None` when there are no samples.
    pub fn time_range(&self) -> Option<(TimeNs, TimeNs)> {
        let mut range: Option<(TimeNs, TimeNs)> = None;
        for h in Hand::BOTH {
            let s = self.hand(h);
            if let (Some(a), Some(b)) = (s.first(), s.last()) {
                range = Some(match range {
                    None => (a.t_ns, b.t_ns),
                    Some((lo, hi)) => (lo.min(a.t_ns), hi.max(b.t_ns)),
                });
            }
        }
        range
    }

    /// Duration in seconds from the first to the last sample (0 when empty).
    pub fn duration_s(&self) -> f64 {
        self.time_range()
            .map(|(a, b)| ns_to_s(b - a))
            .unwrap_or(0.0)
    }

    /// Checks that the hand tracks can be used: at least one hand with 2 or more frames,
    /// finite values, confidences in [0, 1], strictly increasing timestamps.
    pub fn validate(&self) -> Result<(), InvalidDemo> {
        if self.left.is_empty() && self.right.is_empty() {
            return Err(InvalidDemo::NoHands);
        }
        for hand in Hand::BOTH {
            let samples = self.hand(hand);
            if samples.is_empty() {
                continue;
            }
            if samples.len() < 2 {
                return Err(InvalidDemo::TooFewFrames {
                    hand,
                    count: samples.len(),
                });
            }
            for (frame, s) in samples.iter().enumerate() {
                if !s.position.iter().all(|v| v.is_finite()) || !s.confidence.is_finite() {
                    return Err(InvalidDemo::NonFinite {
                        hand,
                        frame,
                        t_ns: s.t_ns,
                    });
                }
                if !(0.0..=1.0).contains(&s.confidence) {
                    return Err(InvalidDemo::Confidence {
                        hand,
                        frame,
                        confidence: s.confidence,
                    });
                }
                if frame > 0 {
                    let prev = samples[frame - 1].t_ns;
                    if s.t_ns <= prev {
                        return Err(InvalidDemo::Timestamps {
                            hand,
                            frame,
                            prev_ns: prev,
                            t_ns: s.t_ns,
                            what: if s.t_ns == prev {
                                "duplicated"
                            } else {
                                "out of order"
                            },
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Shifts all timestamps so that the earliest hand sample is at t = 0.
    pub fn rebase_time(&mut self) {
        self.shift_time();
    }

    /// Shifts the observation's timestamps so that the earliest hand sample is at t = 0, and
    /// returns the shift (0 when there was nothing to do).
    fn shift_time(&mut self) -> TimeNs {
        let Some((t0, _)) = self.time_range() else {
            return 0;
        };
        if t0 == 0 {
            return 0;
        }
        for h in Hand::BOTH {
            for s in self.hand_mut(h) {
                s.t_ns = s.t_ns.saturating_sub(t0);
            }
        }
        for o in &mut self.objects {
            for p in &mut o.poses {
                p.t_ns = p.t_ns.saturating_sub(t0);
            }
        }
        for f in &mut self.frames {
            f.t_ns = f.t_ns.saturating_sub(t0);
        }
        for l in &mut self.landmarks {
            l.t_ns = l.t_ns.saturating_sub(t0);
        }
        t0
    }
}

impl Demonstration {
    /// A demonstration of an observation alone (no truth).
    pub fn observed(observation: Observation) -> Demonstration {
        Demonstration {
            observation,
            truth: None,
        }
    }

    /// Shifts all timestamps, the truth's included, so that the earliest hand sample is at
    /// t = 0.
    pub fn rebase_time(&mut self) {
        let t0 = self.observation.shift_time();
        if t0 == 0 {
            return;
        }
        if let Some(gt) = &mut self.truth {
            for c in &mut gt.change_points_ns {
                *c = c.saturating_sub(t0);
            }
            for s in &mut gt.sections {
                s.start_ns = s.start_ns.saturating_sub(t0);
                s.end_ns = s.end_ns.saturating_sub(t0);
            }
            for e in &mut gt.contact_events {
                e.t_ns = e.t_ns.saturating_sub(t0);
            }
            for e in &mut gt.articulation_events {
                e.t_ns = e.t_ns.saturating_sub(t0);
            }
            for o in &mut gt.objects {
                for p in &mut o.poses {
                    p.t_ns = p.t_ns.saturating_sub(t0);
                }
            }
            for s in gt.left.iter_mut().chain(gt.right.iter_mut()) {
                s.t_ns = s.t_ns.saturating_sub(t0);
            }
        }
    }
}

/// Splits an instruction list given as one string ("open the door; take the cup") at
/// semicolons and newlines, trimming and dropping empty pieces.
pub fn parse_instructions(text: &str) -> Vec<String> {
    text.split([';', '\n'])
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
        .collect()
}

/// Input formats a demonstration can be read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Format {
    /// MCAP written by lfo (or another tool with lfo's hand channels).
    Mcap,
    /// Azure Kinect Body Tracking JSON (the offline processor's output).
    AzureKinect,
    /// Kinect v2 joint CSV (100 ns ticks, 25 joints x (x, y, z, state)).
    KinectV2Csv,
}

/// Guesses a file's format from its first bytes and its extension (a head of only
/// whitespace counts as an empty file).
pub fn sniff_format(path: &Path, head: &[u8]) -> Result<Format, DemoError> {
    if head.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(DemoError::Empty {
            path: path.to_owned(),
        });
    }
    if head.starts_with(b"\x89MCAP") {
        return Ok(Format::Mcap);
    }
    let first = head.iter().find(|b| !b.is_ascii_whitespace()).copied();
    match first {
        Some(b'{') => return Ok(Format::AzureKinect),
        Some(b'0'..=b'9') | Some(b'-') => return Ok(Format::KinectV2Csv),
        _ => {}
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let hint = match ext.as_str() {
        "mcap" => "extension .mcap but no MCAP magic at the start".to_owned(),
        _ => format!(
            "starts with {:?}",
            String::from_utf8_lossy(&head[..head.len().min(16)])
        ),
    };
    Err(DemoError::UnknownFormat {
        path: path.to_owned(),
        hint,
    })
}

/// Reads a demonstration from an MCAP file or imports it from a supported tracking format,
/// choosing the reader from the file's contents, and validates it.
pub fn load(path: &Path) -> Result<Demonstration, DemoError> {
    load_with_notes(path, None).map(|(d, _)| d)
}

/// Like [`load`], with the format given explicitly (or sniffed when `None`), also returning
/// notes on what was skipped (channels of other tools, unknown encodings).
pub fn load_with_notes(
    path: &Path,
    format: Option<Format>,
) -> Result<(Demonstration, Vec<String>), DemoError> {
    let io = |source| DemoError::Io {
        path: path.to_owned(),
        source,
    };
    let format = match format {
        Some(f) => f,
        None => {
            use std::io::Read;
            let mut head = [0u8; 64];
            let mut file = std::fs::File::open(path).map_err(io)?;
            let mut n = 0;
            while n < head.len() {
                let k = file.read(&mut head[n..]).map_err(io)?;
                if k == 0 {
                    break;
                }
                n += k;
            }
            sniff_format(path, &head[..n])?
        }
    };
    let (demo, notes) = match format {
        Format::Mcap => {
            let (d, n) = mcap::read_with_notes(path)?;
            (d, n.skipped)
        }
        Format::AzureKinect => (kinect::read_azure_kinect(path)?, Vec::new()),
        Format::KinectV2Csv => (kinect::read_kinect_v2_csv(path)?, Vec::new()),
    };
    demo.check().map_err(|problem| DemoError::Invalid {
        path: path.to_owned(),
        problem,
    })?;
    Ok((demo, notes))
}
