//! Demonstrations in MCAP: JSON message encoding with JSON schemas, one channel per stream.
//!
//! Channels written (and read back):
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/lfo/metadata` | `lfo.Metadata` | one message: source, frame rate, frame of reference |
//! | `/lfo/instructions` | `lfo.Instructions` | one message: the verbal instructions |
//! | `/lfo/hand/left`, `/lfo/hand/right` | `lfo.HandSample` | one message per tracked frame |
//! | `/lfo/object/<name>` | `lfo.ObjectPose` | one message per tracked object pose |
//! | `/truth/ground_truth` | `lfo.GroundTruth` | truth: one message, when known |
//! | `/truth/object/<name>` | `lfo.ObjectPose` | truth: the true object poses, when known |
//! | `/lfo/camera/image` | `foxglove.CompressedImage` | camera images |
//! | `/foxglove/hands` | `foxglove.SceneUpdate` | the hands as spheres, for Foxglove's 3D panel |
//! | `/foxglove/objects` | `foxglove.SceneUpdate` | the objects as small cubes |
//!
//! Truth lives only under `/truth/` and in the metadata keys that start with `truth.`
//! (`truth.layout`, `truth.camera_to_world`, `truth.joint.<articulation>`, ...); reading puts
//! them into [`Truth`], never into the observation. Files of earlier lfo versions kept their
//! truth on `/lfo/ground_truth` and in the keys `layout`, `hinge.<name>`, `script` and
//! `params`: those are read as truth too.
//!
//! Reading accepts files written by other tools: channels it does not know, and known topics
//! in an encoding other than JSON, are skipped with a note; a file without any hand channel is
//! an error that lists the channels it does have.

use super::{
    DemoError, Demonstration, Hand, HandLandmarkSample, HandSample, Intrinsics, Metadata,
    ObjectTrack, Observation, PoseSample, RgbFrame, TimeNs, Truth, TRUTH_KEY_PREFIX,
    TRUTH_TOPIC_PREFIX,
};
use base64::Engine;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};
use std::path::Path;

mod write;

pub use write::*;

mod integrity;

pub use integrity::*;

/// Topic of the metadata message.
pub const TOPIC_METADATA: &str = "/lfo/metadata";
/// Topic of the instructions message.
pub const TOPIC_INSTRUCTIONS: &str = "/lfo/instructions";
/// Topic of the ground-truth message (sections, change points, contact and articulation
/// events).
pub const TOPIC_GROUND_TRUTH: &str = "/truth/ground_truth";
/// Where lfo before the truth/observation split wrote the ground truth (read, never written).
pub const TOPIC_GROUND_TRUTH_LEGACY: &str = "/lfo/ground_truth";
/// Topic prefix of the true object poses.
pub const TOPIC_TRUTH_OBJECT_PREFIX: &str = "/truth/object/";
/// Metadata keys of earlier lfo versions that held truth, and the truth key each becomes.
const LEGACY_TRUTH_KEYS: [(&str, &str); 3] = [
    ("layout", "layout"),
    ("script", "script"),
    ("params", "params"),
];
/// Topic prefix of the per-object pose channels.
pub const TOPIC_OBJECT_PREFIX: &str = "/lfo/object/";
/// Topic of the camera images.
pub const TOPIC_IMAGE: &str = "/lfo/camera/image";
/// Topic of the Foxglove hand spheres.
pub const TOPIC_FOXGLOVE_HANDS: &str = "/foxglove/hands";
/// Topic of the camera's intrinsics (`foxglove.CameraCalibration`).
pub const TOPIC_CAMERA_CALIBRATION: &str = "/lfo/camera/calibration";
/// Topic of Foxglove image annotations drawing the hand landmarks on the camera image.
pub const TOPIC_FOXGLOVE_LANDMARKS: &str = "/foxglove/hand_landmarks";

/// Topic of one hand's landmarks in the camera's images.
pub fn landmarks_topic(hand: Hand) -> &'static str {
    match hand {
        Hand::Left => "/lfo/hand/left/landmarks",
        Hand::Right => "/lfo/hand/right/landmarks",
    }
}
/// Topic of the Foxglove object cubes.
pub const TOPIC_FOXGLOVE_OBJECTS: &str = "/foxglove/objects";

/// Topic of one hand's samples.
pub fn hand_topic(hand: Hand) -> &'static str {
    match hand {
        Hand::Left => "/lfo/hand/left",
        Hand::Right => "/lfo/hand/right",
    }
}

/// Topic of one hand's true path.
pub fn truth_hand_topic(hand: Hand) -> &'static str {
    match hand {
        Hand::Left => "/truth/hand/left",
        Hand::Right => "/truth/hand/right",
    }
}

/// Version of lfo's channel layout, stored in the metadata message.
pub const FORMAT_VERSION: u32 = 1;

/// Foxglove JSON schemas (from `@foxglove/schemas`, MIT).
pub mod foxglove_schema {
    /// `foxglove.SceneUpdate`.
    pub const SCENE_UPDATE: &str = include_str!("../../schemas/foxglove/SceneUpdate.json");
    /// `foxglove.CompressedImage`.
    pub const COMPRESSED_IMAGE: &str = include_str!("../../schemas/foxglove/CompressedImage.json");
    /// `foxglove.FrameTransforms`.
    pub const FRAME_TRANSFORMS: &str = include_str!("../../schemas/foxglove/FrameTransforms.json");
    /// `foxglove.PosesInFrame`.
    pub const POSES_IN_FRAME: &str = include_str!("../../schemas/foxglove/PosesInFrame.json");
    /// `foxglove.JointStates`.
    pub const JOINT_STATES: &str = include_str!("../../schemas/foxglove/JointStates.json");
    /// `foxglove.CameraCalibration`.
    pub const CAMERA_CALIBRATION: &str =
        include_str!("../../schemas/foxglove/CameraCalibration.json");
    /// `foxglove.ImageAnnotations`.
    pub const IMAGE_ANNOTATIONS: &str =
        include_str!("../../schemas/foxglove/ImageAnnotations.json");
}

const SCHEMA_LANDMARKS: &str = r#"{"title":"lfo.HandLandmarks","description":"One hand's 21 landmarks in one camera image","type":"object","properties":{"t_ns":{"type":"integer","description":"nanoseconds since the recording's start"},"hand":{"type":"string","enum":["left","right"]},"score":{"type":"number","minimum":0,"maximum":1},"image":{"type":"array","description":"pixels, x right, y down","items":{"type":"array","items":{"type":"number"},"minItems":2,"maxItems":2}},"metric":{"type":"array","description":"metres about the hand's centre, camera axes","items":{"type":"array","items":{"type":"number"},"minItems":3,"maxItems":3}}},"required":["t_ns","hand","score","image","metric"]}"#;

const SCHEMA_XYZ: &str = r#"{"type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}},"required":["x","y","z"]}"#;

fn schema_hand_sample() -> String {
    format!(
        r#"{{"title":"lfo.HandSample","description":"One tracked hand position","type":"object","properties":{{"t_ns":{{"type":"integer","description":"nanoseconds since the recording's start"}},"position":{xyz},"confidence":{{"type":"number","minimum":0,"maximum":1}}}},"required":["t_ns","position","confidence"]}}"#,
        xyz = SCHEMA_XYZ
    )
}

fn schema_object_pose() -> String {
    format!(
        r#"{{"title":"lfo.ObjectPose","description":"Pose of a named object","type":"object","properties":{{"t_ns":{{"type":"integer"}},"name":{{"type":"string"}},"position":{xyz},"orientation":{{"type":"object","properties":{{"x":{{"type":"number"}},"y":{{"type":"number"}},"z":{{"type":"number"}},"w":{{"type":"number"}}}},"required":["x","y","z","w"]}}}},"required":["t_ns","name","position","orientation"]}}"#,
        xyz = SCHEMA_XYZ
    )
}

const SCHEMA_METADATA: &str = r#"{"title":"lfo.Metadata","description":"Where a demonstration came from","type":"object","properties":{"format_version":{"type":"integer"},"source":{"type":"string"},"frame_rate_hz":{"type":"number"},"reference":{"type":"string","enum":["camera","world"]},"frame_id":{"type":"string"},"extra":{"type":"object","additionalProperties":{"type":"string"}}},"required":["source","frame_rate_hz","reference","frame_id"]}"#;

const SCHEMA_INSTRUCTIONS: &str = r#"{"title":"lfo.Instructions","description":"What the demonstrator said, one sentence per instruction, in order","type":"object","properties":{"instructions":{"type":"array","items":{"type":"string"}}},"required":["instructions"]}"#;

const SCHEMA_GROUND_TRUTH: &str = r#"{"title":"lfo.GroundTruth","description":"Ground truth of a demonstration","type":"object","properties":{"change_points_ns":{"type":"array","items":{"type":"integer"}},"sections":{"type":"array","items":{"type":"object","properties":{"start_ns":{"type":"integer"},"end_ns":{"type":"integer"},"caption":{"type":"string"},"instruction":{"type":["integer","null"]}},"required":["start_ns","end_ns","caption"]}},"contact_events":{"type":"array","items":{"type":"object","properties":{"t_ns":{"type":"integer"},"change":{"type":"string","enum":["begin","end"]},"a":{"type":"string"},"b":{"type":"string"}},"required":["t_ns","change","a","b"]}},"articulation_events":{"type":"array","items":{"type":"object","properties":{"t_ns":{"type":"integer"},"name":{"type":"string"},"state":{"type":"string"}},"required":["t_ns","name","state"]}}}}"#;

/// `foxglove.CameraCalibration`, as lfo writes and reads it (no distortion).
#[derive(Serialize, Deserialize)]
struct CameraCalibrationMsg {
    timestamp: FoxTime,
    frame_id: String,
    width: u32,
    height: u32,
    distortion_model: String,
    #[serde(rename = "D")]
    d: Vec<f64>,
    #[serde(rename = "K")]
    k: [f64; 9],
    #[serde(rename = "R")]
    r: [f64; 9],
    #[serde(rename = "P")]
    p: [f64; 12],
}

impl CameraCalibrationMsg {
    fn of(k: &Intrinsics, frame_id: &str) -> CameraCalibrationMsg {
        CameraCalibrationMsg {
            timestamp: FoxTime::of(0),
            frame_id: frame_id.to_owned(),
            width: k.width,
            height: k.height,
            distortion_model: "plumb_bob".into(),
            d: vec![0.0; 5],
            k: [k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
            r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p: [
                k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0,
            ],
        }
    }

    fn intrinsics(&self) -> Intrinsics {
        Intrinsics {
            width: self.width,
            height: self.height,
            fx: self.k[0],
            fy: self.k[4],
            cx: self.k[2],
            cy: self.k[5],
        }
    }
}

#[derive(Serialize, Deserialize)]
struct Xyz {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(Serialize, Deserialize)]
struct Quat {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

#[derive(Serialize, Deserialize)]
struct HandMsg {
    t_ns: TimeNs,
    position: Xyz,
    confidence: f32,
}

#[derive(Serialize, Deserialize)]
struct ObjectMsg<'a> {
    t_ns: TimeNs,
    #[serde(borrow)]
    name: Cow<'a, str>,
    position: Xyz,
    orientation: Quat,
}

#[derive(Serialize, Deserialize)]
struct MetadataMsg {
    #[serde(default)]
    format_version: u32,
    #[serde(flatten)]
    metadata: Metadata,
}

#[derive(Serialize, Deserialize)]
struct InstructionsMsg {
    instructions: Vec<String>,
}

#[derive(Serialize, Deserialize)]
struct FoxTime {
    sec: u64,
    nsec: u32,
}

impl FoxTime {
    fn of(t: TimeNs) -> FoxTime {
        let t = t.max(0) as u64;
        FoxTime {
            sec: t / 1_000_000_000,
            nsec: (t % 1_000_000_000) as u32,
        }
    }
    fn ns(&self) -> TimeNs {
        (self.sec * 1_000_000_000 + self.nsec as u64) as TimeNs
    }
}

#[derive(Serialize, Deserialize)]
struct CompressedImageMsg {
    timestamp: FoxTime,
    frame_id: String,
    data: String,
    format: String,
}

fn xyz(p: [f64; 3]) -> Xyz {
    Xyz {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn quat(q: [f64; 4]) -> Quat {
    Quat {
        x: q[0],
        y: q[1],
        z: q[2],
        w: q[3],
    }
}

fn log_time(t: TimeNs) -> u64 {
    t.max(0) as u64
}

/// Typed `foxglove.SceneUpdate` messages (the subset lfo writes), serialised with every
/// field the schema lists so Foxglove's JSON decoder finds them.
mod fox {
    use super::{FoxTime, Quat, Xyz};
    use serde::Serialize;

    /// RGBA colour.
    #[derive(Serialize, Clone, Copy)]
    pub struct Color {
        pub r: f64,
        pub g: f64,
        pub b: f64,
        pub a: f64,
    }

    impl Color {
        /// An opaque colour.
        pub fn rgb(c: [f64; 3]) -> Color {
            Color {
                r: c[0],
                g: c[1],
                b: c[2],
                a: 1.0,
            }
        }
    }

    /// Position and orientation.
    #[derive(Serialize)]
    pub struct Pose {
        pub position: Xyz,
        pub orientation: Quat,
    }

    impl Pose {
        /// A pose with the given position and quaternion (x, y, z, w).
        pub fn new(p: [f64; 3], q: [f64; 4]) -> Pose {
            Pose {
                position: super::xyz(p),
                orientation: super::quat(q),
            }
        }
        /// A pose at `p` with no rotation.
        pub fn at(p: [f64; 3]) -> Pose {
            Pose::new(p, [0.0, 0.0, 0.0, 1.0])
        }
    }

    /// A sphere or cube primitive.
    #[derive(Serialize)]
    pub struct Primitive {
        pub pose: Pose,
        pub size: Xyz,
        pub color: Color,
    }

    /// A text label.
    #[derive(Serialize)]
    pub struct Text<'a> {
        pub pose: Pose,
        pub billboard: bool,
        pub font_size: f64,
        pub scale_invariant: bool,
        pub color: Color,
        pub text: &'a str,
    }

    /// A key/value pair of entity metadata.
    #[derive(Serialize)]
    pub struct KeyValue<'a> {
        pub key: &'a str,
        pub value: String,
    }

    /// One scene entity.
    #[derive(Serialize)]
    pub struct Entity<'a> {
        pub timestamp: FoxTime,
        pub frame_id: &'a str,
        pub id: &'a str,
        pub lifetime: FoxTime,
        pub frame_locked: bool,
        pub metadata: Vec<KeyValue<'a>>,
        pub spheres: Vec<Primitive>,
        pub cubes: Vec<Primitive>,
        pub texts: Vec<Text<'a>>,
    }

    impl Serialize for SceneUpdate<'_> {
        fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            use serde::ser::SerializeStruct;
            #[derive(Serialize)]
            struct Full<'e, 'a> {
                #[serde(flatten)]
                entity: &'e Entity<'a>,
                arrows: [(); 0],
                cylinders: [(); 0],
                lines: [(); 0],
                triangles: [(); 0],
                models: [(); 0],
            }
            let entities: Vec<Full> = self
                .entities
                .iter()
                .map(|e| Full {
                    entity: e,
                    arrows: [],
                    cylinders: [],
                    lines: [],
                    triangles: [],
                    models: [],
                })
                .collect();
            let mut st = s.serialize_struct("SceneUpdate", 2)?;
            st.serialize_field("deletions", &[(); 0])?;
            st.serialize_field("entities", &entities)?;
            st.end()
        }
    }

    /// A 2-D point in an image (px).
    #[derive(Serialize)]
    pub struct Point2 {
        pub x: f64,
        pub y: f64,
    }

    /// A `foxglove.PointsAnnotation`.
    #[derive(Serialize)]
    pub struct PointsAnnotation {
        pub timestamp: FoxTime,
        /// 1 points, 4 line list.
        #[serde(rename = "type")]
        pub kind: u8,
        pub points: Vec<Point2>,
        pub outline_color: Color,
        pub outline_colors: Vec<Color>,
        pub fill_color: Color,
        pub thickness: f64,
        pub metadata: Vec<KeyValue<'static>>,
    }

    /// A `foxglove.ImageAnnotations` message.
    #[derive(Serialize)]
    pub struct ImageAnnotations {
        pub timestamp: FoxTime,
        pub circles: Vec<()>,
        pub points: Vec<PointsAnnotation>,
        pub texts: Vec<()>,
        pub metadata: Vec<KeyValue<'static>>,
    }

    impl ImageAnnotations {
        /// One hand's landmarks as points and its bones as lines.
        pub fn of(l: &super::HandLandmarkSample) -> ImageAnnotations {
            let color = match l.hand {
                super::Hand::Left => Color::rgb([0.2, 0.5, 1.0]),
                super::Hand::Right => Color::rgb([1.0, 0.45, 0.1]),
            };
            let at = |i: usize| Point2 {
                x: l.image[i][0],
                y: l.image[i][1],
            };
            let annotation = |kind: u8, points: Vec<Point2>, thickness: f64| PointsAnnotation {
                timestamp: FoxTime::of(l.t_ns),
                kind,
                points,
                outline_color: color,
                outline_colors: vec![],
                fill_color: color,
                thickness,
                metadata: vec![],
            };
            let bones = crate::demo::HAND_BONES
                .iter()
                .filter(|&&(a, b)| a < l.image.len() && b < l.image.len())
                .flat_map(|&(a, b)| [at(a), at(b)])
                .collect();
            ImageAnnotations {
                timestamp: FoxTime::of(l.t_ns),
                circles: vec![],
                points: vec![
                    annotation(4, bones, 2.0),
                    annotation(1, (0..l.image.len()).map(at).collect(), 5.0),
                ],
                texts: vec![],
                metadata: vec![],
            }
        }
    }

    /// A `foxglove.SceneUpdate` with its entities.
    pub struct SceneUpdate<'a> {
        pub entities: Vec<Entity<'a>>,
    }

    impl<'a> SceneUpdate<'a> {
        /// An update of one entity.
        pub fn one(e: Entity<'a>) -> SceneUpdate<'a> {
            SceneUpdate { entities: vec![e] }
        }
    }
}

/// What the reader did with each channel that is not part of a demonstration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadNotes {
    /// One line per skipped channel: topic, schema and encoding, and why.
    pub skipped: Vec<String>,
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Metadata,
    Instructions,
    GroundTruth,
    Hand(Hand),
    Object,
    TruthObject,
    TruthHand(Hand),
    Image,
    Landmarks,
    Calibration,
    /// Our own visualisation channels: derived data, ignored silently.
    Ours,
    Skip,
}

fn describe_channel(c: &::mcap::Channel) -> String {
    let schema = c
        .schema
        .as_ref()
        .map(|s| format!("{}, schema encoding {}", s.name, s.encoding))
        .unwrap_or_else(|| "no schema".to_owned());
    format!(
        "{} ({schema}, message encoding {})",
        c.topic, c.message_encoding
    )
}

/// Reads a demonstration from an MCAP file.
pub fn read(path: &Path) -> Result<Demonstration, DemoError> {
    read_with_notes(path).map(|(d, _)| d)
}

/// Reads a demonstration from an MCAP file, also returning notes on the channels it skipped.
pub fn read_with_notes(path: &Path) -> Result<(Demonstration, ReadNotes), DemoError> {
    let file = std::fs::File::open(path).map_err(|source| DemoError::Io {
        path: path.to_owned(),
        source,
    })?;
    let len = file
        .metadata()
        .map_err(|source| DemoError::Io {
            path: path.to_owned(),
            source,
        })?
        .len();
    if len == 0 {
        return Err(DemoError::Empty {
            path: path.to_owned(),
        });
    }
    // SAFETY: the map is read-only and lives only for this call; the file is not expected to
    // change while it is read (as with every MCAP reader that maps files).
    let map = unsafe { memmap2::Mmap::map(&file) }.map_err(|source| DemoError::Io {
        path: path.to_owned(),
        source,
    })?;
    read_bytes(path, &map)
}

/// Reads a demonstration from MCAP bytes; `path` is used in error messages.
///
/// With a summary section, only the chunks holding demonstration channels are decompressed
/// (the Foxglove visualisation channels are written in chunks of their own); without one, or
/// when the index does not account for every message, the file is read linearly.
pub fn read_bytes(path: &Path, bytes: &[u8]) -> Result<(Demonstration, ReadNotes), DemoError> {
    if bytes.is_empty() {
        return Err(DemoError::Empty {
            path: path.to_owned(),
        });
    }
    let profile = check_integrity(path, bytes)?;
    if let Ok(Some(summary)) = ::mcap::Summary::read(bytes) {
        if let Some(result) = read_indexed(path, &profile, bytes, &summary) {
            return result;
        }
    }
    read_linear(path, &profile, bytes)
}

/// Reads through the chunk index; `None` when the index cannot be trusted to cover the file.
fn read_indexed(
    path: &Path,
    profile: &str,
    bytes: &[u8],
    summary: &::mcap::Summary,
) -> Option<Result<(Demonstration, ReadNotes), DemoError>> {
    let stats = summary.stats.as_ref()?;
    if summary.chunk_indexes.is_empty() {
        return None;
    }
    let mut acc = Accumulator::new(path, profile);
    let mut ids: Vec<&u16> = summary.channels.keys().collect();
    ids.sort();
    for id in ids {
        let ch = &summary.channels[id];
        // Only channels that have messages count, as in the linear reader.
        if stats.channel_message_counts.get(id).copied().unwrap_or(0) > 0 {
            acc.add_channel(*id, ch);
        } else if Hand::BOTH.iter().any(|&h| ch.topic == hand_topic(h)) {
            acc.silent.push(ch.topic.clone());
        }
    }
    let wanted_ids: std::collections::HashSet<u16> = acc
        .kinds
        .keys()
        .copied()
        .filter(|&id| acc.wants(id))
        .collect();
    let wanted = |id: u16| wanted_ids.contains(&id);
    let mut expected = 0u64;
    for (id, n) in &stats.channel_message_counts {
        if wanted(*id) {
            expected += n;
        }
    }
    let mut chunks: Vec<&::mcap::records::ChunkIndex> = summary.chunk_indexes.iter().collect();
    chunks.sort_by_key(|c| c.chunk_start_offset);
    let mut seen = 0u64;
    for c in chunks {
        let needed = c.message_index_offsets.is_empty()
            || c.message_index_offsets.keys().any(|&id| wanted(id));
        if !needed {
            continue;
        }
        let stream = match summary.stream_chunk(bytes, c) {
            Ok(s) => s,
            Err(_) => return None,
        };
        for m in stream {
            let m = match m {
                Ok(m) => m,
                Err(_) => return None,
            };
            if !wanted(m.channel.id) {
                continue;
            }
            seen += 1;
            if let Err(e) = acc.message(m.channel.id, m.sequence, &m.data) {
                return Some(Err(e));
            }
        }
    }
    if seen != expected {
        return None;
    }
    Some(acc.finish())
}

fn read_linear(
    path: &Path,
    profile: &str,
    bytes: &[u8],
) -> Result<(Demonstration, ReadNotes), DemoError> {
    let mut stream = ::mcap::read::RawMessageStream::new(bytes).map_err(|e| mcap_error(path, e))?;
    let mut acc = Accumulator::new(path, profile);
    let mut count = 0usize;
    while let Some(next) = stream.next() {
        let msg = next.map_err(|e| mcap_error(path, e))?;
        count += 1;
        let id = msg.header.channel_id;
        if !acc.knows(id) {
            let Some(ch) = stream.get_channel(id) else {
                return Err(DemoError::Mcap {
                    path: path.to_owned(),
                    message: format!("message {count} refers to unknown channel {id}"),
                });
            };
            acc.add_channel(id, &ch);
        }
        acc.message(id, msg.header.sequence, &msg.data)?;
    }
    acc.finish()
}

/// Builds a demonstration from messages, channel by channel.
struct Accumulator<'p> {
    path: &'p Path,
    /// The header's profile (named where the file has no hand channel).
    profile: &'p str,
    kinds: HashMap<u16, Kind>,
    channels: BTreeMap<u16, String>,
    notes: ReadNotes,
    demo: Demonstration,
    objects: BTreeMap<String, Vec<PoseSample>>,
    truth_objects: BTreeMap<String, Vec<PoseSample>>,
    saw_hand: bool,
    saw_metadata: bool,
    /// Hand channels declared with no messages.
    silent: Vec<String>,
}

impl<'p> Accumulator<'p> {
    fn new(path: &'p Path, profile: &'p str) -> Self {
        Accumulator {
            path,
            profile,
            kinds: HashMap::new(),
            channels: BTreeMap::new(),
            notes: ReadNotes::default(),
            demo: Demonstration::default(),
            objects: BTreeMap::new(),
            truth_objects: BTreeMap::new(),
            saw_hand: false,
            saw_metadata: false,
            silent: Vec::new(),
        }
    }

    fn knows(&self, id: u16) -> bool {
        self.kinds.contains_key(&id)
    }

    fn wants(&self, id: u16) -> bool {
        !matches!(
            self.kinds.get(&id),
            None | Some(Kind::Ours) | Some(Kind::Skip)
        )
    }

    fn add_channel(&mut self, id: u16, ch: &::mcap::Channel) {
        let k = classify(ch, &mut self.notes);
        if matches!(k, Kind::Hand(_)) {
            self.saw_hand = true;
        }
        self.channels.insert(id, describe_channel(ch));
        self.kinds.insert(id, k);
    }

    fn message(&mut self, id: u16, seq: u32, data: &[u8]) -> Result<(), DemoError> {
        let kind = self.kinds.get(&id).copied().unwrap_or(Kind::Skip);
        let path = self.path;
        let topic = |s: &Self| s.channels.get(&id).cloned().unwrap_or_default();
        let fmt_err = |s: &Self, e: serde_json::Error| DemoError::Format {
            path: path.to_owned(),
            message: format!("message {seq} on {} is not a valid message: {e}", topic(s)),
        };
        match kind {
            Kind::Hand(hand) | Kind::TruthHand(hand) => {
                let m: HandMsg = serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                let sample = HandSample {
                    t_ns: m.t_ns,
                    position: [m.position.x, m.position.y, m.position.z],
                    confidence: m.confidence,
                };
                let track = if kind == Kind::Hand(hand) {
                    self.demo.hand_mut(hand)
                } else {
                    self.demo
                        .truth
                        .get_or_insert_with(Truth::default)
                        .hand_mut(hand)
                };
                track.push(sample);
            }
            Kind::Metadata => {
                let m: MetadataMsg = serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                if m.format_version > FORMAT_VERSION {
                    self.notes.skipped.push(format!(
                        "metadata says format version {}, newer than this lfo's {}; reading what is known",
                        m.format_version, FORMAT_VERSION
                    ));
                }
                self.demo.metadata = m.metadata;
                self.saw_metadata = true;
            }
            Kind::Instructions => {
                let m: InstructionsMsg =
                    serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                self.demo.instructions = m.instructions;
            }
            Kind::GroundTruth => {
                let m: Truth = serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                let truth = self.demo.truth.get_or_insert_with(Truth::default);
                truth.change_points_ns = m.change_points_ns;
                truth.sections = m.sections;
                truth.contact_events = m.contact_events;
                truth.articulation_events = m.articulation_events;
            }
            Kind::Object | Kind::TruthObject => {
                let m: ObjectMsg = serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                let tracks = if kind == Kind::Object {
                    &mut self.objects
                } else {
                    &mut self.truth_objects
                };
                tracks
                    .entry(m.name.into_owned())
                    .or_default()
                    .push(PoseSample {
                        t_ns: m.t_ns,
                        position: [m.position.x, m.position.y, m.position.z],
                        orientation: [
                            m.orientation.x,
                            m.orientation.y,
                            m.orientation.z,
                            m.orientation.w,
                        ],
                    });
            }
            Kind::Image => {
                let m: CompressedImageMsg =
                    serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                let bytes = base64::engine::general_purpose::STANDARD
                    .decode(m.data.as_bytes())
                    .map_err(|e| DemoError::Format {
                        path: path.to_owned(),
                        message: format!("image {seq} on {}: bad base64 data: {e}", topic(self)),
                    })?;
                self.demo.frames.push(RgbFrame {
                    t_ns: m.timestamp.ns(),
                    format: m.format,
                    data: bytes,
                });
            }
            Kind::Landmarks => {
                let l: HandLandmarkSample =
                    serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                self.demo.landmarks.push(l);
            }
            Kind::Calibration => {
                let m: CameraCalibrationMsg =
                    serde_json::from_slice(data).map_err(|e| fmt_err(self, e))?;
                self.demo.intrinsics = Some(m.intrinsics());
            }
            Kind::Ours | Kind::Skip => {}
        }
        Ok(())
    }

    fn finish(self) -> Result<(Demonstration, ReadNotes), DemoError> {
        if !self.saw_hand {
            let found = if self.channels.is_empty() {
                "no channels with messages".to_owned()
            } else {
                format!(
                    "{} channel(s) with messages: {}",
                    self.channels.len(),
                    self.channels
                        .values()
                        .cloned()
                        .collect::<Vec<_>>()
                        .join("; ")
                )
            };
            let found = match self.silent.as_slice() {
                [] => found,
                silent => format!(
                    "{found}, and {} declared with no messages",
                    silent.join(" and ")
                ),
            };
            let found = match self.profile {
                "" => found,
                profile => format!("profile \"{profile}\" and {found}"),
            };
            return Err(DemoError::NoHandChannel {
                path: self.path.to_owned(),
                expected: format!(
                    "{} or {} with JSON encoding",
                    hand_topic(Hand::Left),
                    hand_topic(Hand::Right)
                ),
                found,
            });
        }
        let mut demo = self.demo;
        if !self.saw_metadata {
            // A file of another tool's with lfo's hand topics: the rate is what its samples show.
            demo.metadata.frame_rate_hz = observed_rate(&demo.observation);
        }
        let tracks = |m: BTreeMap<String, Vec<PoseSample>>| -> Vec<ObjectTrack> {
            m.into_iter()
                .map(|(name, poses)| ObjectTrack { name, poses })
                .collect()
        };
        demo.objects = tracks(self.objects);
        let keys = take_truth_keys(&mut demo.observation);
        if !keys.is_empty() || !self.truth_objects.is_empty() {
            let truth = demo.truth.get_or_insert_with(Truth::default);
            truth.keys = keys;
            truth.objects = tracks(self.truth_objects);
        }
        Ok((demo, self.notes))
    }
}

/// Moves the truth keys out of an observation's metadata: every `truth.*` key, and the keys
/// in which earlier lfo versions kept truth (`layout`, `hinge.<name>`, `script`, `params`).
fn take_truth_keys(obs: &mut Observation) -> BTreeMap<String, String> {
    let extra = std::mem::take(&mut obs.metadata.extra);
    let mut keys = BTreeMap::new();
    for (k, v) in extra {
        if let Some(rest) = k.strip_prefix(TRUTH_KEY_PREFIX) {
            keys.insert(rest.to_owned(), v);
        } else if let Some(name) = k.strip_prefix("hinge.") {
            keys.entry(format!("joint.{name}")).or_insert(v);
        } else if let Some((_, to)) = LEGACY_TRUTH_KEYS.iter().find(|(from, _)| *from == k) {
            keys.entry((*to).to_owned()).or_insert(v);
        } else {
            obs.metadata.extra.insert(k, v);
        }
    }
    keys
}

fn classify(ch: &::mcap::Channel, notes: &mut ReadNotes) -> Kind {
    let topic = ch.topic.as_str();
    let kind = match topic {
        TOPIC_METADATA => Kind::Metadata,
        TOPIC_INSTRUCTIONS => Kind::Instructions,
        TOPIC_GROUND_TRUTH | TOPIC_GROUND_TRUTH_LEGACY => Kind::GroundTruth,
        TOPIC_IMAGE => Kind::Image,
        TOPIC_FOXGLOVE_HANDS | TOPIC_FOXGLOVE_OBJECTS | TOPIC_FOXGLOVE_LANDMARKS => Kind::Ours,
        TOPIC_CAMERA_CALIBRATION => Kind::Calibration,
        t if t == landmarks_topic(Hand::Left) || t == landmarks_topic(Hand::Right) => {
            Kind::Landmarks
        }
        t if t == hand_topic(Hand::Left) => Kind::Hand(Hand::Left),
        t if t == hand_topic(Hand::Right) => Kind::Hand(Hand::Right),
        t if t.starts_with(TOPIC_OBJECT_PREFIX) => Kind::Object,
        t if t.starts_with(TOPIC_TRUTH_OBJECT_PREFIX) => Kind::TruthObject,
        t if t == truth_hand_topic(Hand::Left) => Kind::TruthHand(Hand::Left),
        t if t == truth_hand_topic(Hand::Right) => Kind::TruthHand(Hand::Right),
        t if t.starts_with(TRUTH_TOPIC_PREFIX) => {
            notes.skipped.push(format!(
                "skipped truth channel {}: not one lfo knows",
                describe_channel(ch)
            ));
            return Kind::Skip;
        }
        _ => {
            notes.skipped.push(format!(
                "skipped channel {}: not a demonstration channel",
                describe_channel(ch)
            ));
            return Kind::Skip;
        }
    };
    if ch.message_encoding != "json" {
        notes.skipped.push(format!(
            "skipped channel {}: lfo reads this topic only in JSON encoding",
            describe_channel(ch)
        ));
        return Kind::Skip;
    }
    kind
}
