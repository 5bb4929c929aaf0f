//! Importers for Kinect body tracking: Azure Kinect Body Tracking JSON (the Azure Kinect
//! samples' offline processor output) and Kinect v2 joint CSV.
//!
//! Both give joint positions in the camera frame; the importers keep that frame
//! ([`Reference::Camera`]), convert to metres, and shift time so the first frame is at 0.

use super::{DemoError, Demonstration, Hand, HandSample, Metadata, Reference};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Which joint stands for the hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum HandJoint {
    /// The hand joint (HAND_LEFT / HAND_RIGHT).
    #[default]
    Hand,
    /// The tip of the hand (HANDTIP_LEFT / HANDTIP_RIGHT), Azure Kinect only.
    Handtip,
}

fn read_file(path: &Path) -> Result<Vec<u8>, DemoError> {
    let bytes = std::fs::read(path).map_err(|source| DemoError::Io {
        path: path.to_owned(),
        source,
    })?;
    if bytes.iter().all(|b| b.is_ascii_whitespace()) {
        return Err(DemoError::Empty {
            path: path.to_owned(),
        });
    }
    Ok(bytes)
}

#[derive(Deserialize)]
struct AzureFile {
    joint_names: Vec<String>,
    frames: Vec<AzureFrame>,
    #[serde(default)]
    source_file: Option<String>,
    #[serde(default)]
    k4abt_sdk_version: Option<String>,
}

#[derive(Deserialize)]
struct AzureFrame {
    timestamp_usec: i64,
    bodies: Vec<AzureBody>,
}

#[derive(Deserialize)]
struct AzureBody {
    body_id: i64,
    joint_positions: Vec<[f64; 3]>,
    /// Per-joint confidence levels (k4abt: 0 none, 1 low, 2 medium, 3 high), when exported.
    #[serde(default, alias = "confidence_levels", alias = "joint_confidences")]
    joint_confidence_levels: Option<Vec<f64>>,
}

/// Imports Azure Kinect body-tracking JSON, taking HAND_LEFT/HAND_RIGHT of the body present
/// in the most frames.
pub fn read_azure_kinect(path: &Path) -> Result<Demonstration, DemoError> {
    read_azure_kinect_with(path, HandJoint::Hand)
}

/// Imports Azure Kinect body-tracking JSON with the given hand joint.
pub fn read_azure_kinect_with(path: &Path, joint: HandJoint) -> Result<Demonstration, DemoError> {
    let bytes = read_file(path)?;
    let fmt = |message: String| DemoError::Format {
        path: path.to_owned(),
        message,
    };
    let file: AzureFile = serde_json::from_slice(&bytes)
        .map_err(|e| fmt(format!("not Azure Kinect body-tracking JSON: {e}")))?;
    let name = |side: &str| match joint {
        HandJoint::Hand => format!("HAND_{side}"),
        HandJoint::Handtip => format!("HANDTIP_{side}"),
    };
    let index = |side: &str| {
        let n = name(side);
        file.joint_names
            .iter()
            .position(|j| j.eq_ignore_ascii_case(&n))
            .ok_or_else(|| fmt(format!("joint_names has no {n}")))
    };
    let (li, ri) = (index("LEFT")?, index("RIGHT")?);
    let mut presence: BTreeMap<i64, usize> = BTreeMap::new();
    for f in &file.frames {
        for b in &f.bodies {
            *presence.entry(b.body_id).or_insert(0) += 1;
        }
    }
    // The body present most; the lowest id on a tie.
    let Some((&body, _)) = presence
        .iter()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
    else {
        return Err(fmt(format!(
            "no bodies in any of the {} frames",
            file.frames.len()
        )));
    };
    let mut demo = Demonstration::default();
    for (fi, f) in file.frames.iter().enumerate() {
        let Some(b) = f.bodies.iter().find(|b| b.body_id == body) else {
            continue;
        };
        for (hand, ji) in [(Hand::Left, li), (Hand::Right, ri)] {
            let Some(p) = b.joint_positions.get(ji) else {
                return Err(fmt(format!(
                    "frame {fi}: body {body} has {} joint positions, fewer than the {} joint names",
                    b.joint_positions.len(),
                    file.joint_names.len()
                )));
            };
            let confidence = match &b.joint_confidence_levels {
                Some(levels) => levels
                    .get(ji)
                    .map(|&c| (c / 3.0).clamp(0.0, 1.0) as f32)
                    .unwrap_or(1.0),
                None => 1.0,
            };
            demo.hand_mut(hand).push(HandSample {
                t_ns: f.timestamp_usec.saturating_mul(1000),
                position: [p[0] / 1000.0, p[1] / 1000.0, p[2] / 1000.0],
                confidence,
            });
        }
    }
    demo.rebase_time();
    let mut extra = BTreeMap::new();
    extra.insert("body_id".to_owned(), body.to_string());
    extra.insert("joint".to_owned(), name("*"));
    if let Some(s) = &file.source_file {
        extra.insert("source_file".to_owned(), s.clone());
    }
    if let Some(v) = &file.k4abt_sdk_version {
        extra.insert("k4abt_sdk_version".to_owned(), v.clone());
    }
    demo.metadata = Metadata {
        source: format!("Azure Kinect body tracking JSON ({})", path.display()),
        frame_rate_hz: super::measured_rate_hz(&demo.right),
        reference: Reference::Camera,
        frame_id: "camera".to_owned(),
        extra,
    };
    Ok(demo)
}

/// Kinect v2 JointType index of the left hand.
pub const KINECT_V2_HAND_LEFT: usize = 7;
/// Kinect v2 JointType index of the right hand.
pub const KINECT_V2_HAND_RIGHT: usize = 11;
/// Number of joints per Kinect v2 body.
pub const KINECT_V2_JOINTS: usize = 25;
/// Kinect v2 JointType indices of the head and the feet (left, right).
const KINECT_V2_HEAD: usize = 3;
const KINECT_V2_FEET: [usize; 2] = [15, 19];

/// The floor a standing person's body shows in the camera's frame, from frames where the
/// head and both feet are tracked (state 2): up is the mean direction from the feet's
/// midpoint to the head, the floor point the feet's mean position. None from fewer than 10
/// such frames.
fn floor_from_feet(frames: &[[[f64; 3]; 3]]) -> Option<crate::demo::FloorEstimate> {
    use rapier3d::glamx::DVec3;
    if frames.len() < 10 {
        return None;
    }
    let ups: Vec<DVec3> = frames
        .iter()
        .filter_map(|[head, l, r]| {
            let feet = (DVec3::from_array(*l) + DVec3::from_array(*r)) * 0.5;
            (DVec3::from_array(*head) - feet).try_normalize()
        })
        .collect();
    let up = ups.iter().sum::<DVec3>().try_normalize()?;
    let spread =
        (ups.iter().map(|u| u.angle_between(up).powi(2)).sum::<f64>() / ups.len() as f64).sqrt();
    let point = frames
        .iter()
        .map(|[_, l, r]| (DVec3::from_array(*l) + DVec3::from_array(*r)) * 0.5)
        .sum::<DVec3>()
        / frames.len() as f64;
    Some(crate::demo::FloorEstimate {
        up: up.to_array(),
        floor_point: point.to_array(),
        frames: frames.len(),
        spread_deg: spread.to_degrees(),
    })
}

/// Imports a Kinect v2 joint CSV: per line a timestamp in 100 ns ticks, then 25 joints x
/// (x, y, z in metres, tracking state 0 not tracked / 1 inferred / 2 tracked), in Kinect v2
/// JointType order. Tracking states map to confidence 0, 0.5 and 1.
pub fn read_kinect_v2_csv(path: &Path) -> Result<Demonstration, DemoError> {
    let bytes = read_file(path)?;
    let text = std::str::from_utf8(&bytes).map_err(|e| DemoError::Format {
        path: path.to_owned(),
        message: format!("not UTF-8 text: {e}"),
    })?;
    let mut demo = Demonstration::default();
    let mut standing: Vec<[[f64; 3]; 3]> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let fmt = |message: String| DemoError::Format {
            path: path.to_owned(),
            message: format!("line {}: {message}", ln + 1),
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let need = 1 + 4 * KINECT_V2_JOINTS;
        let used: Vec<&str> = fields
            .iter()
            .copied()
            .take_while(|f| !f.is_empty())
            .collect();
        if used.len() < need {
            return Err(fmt(format!(
                "{} values, expected a timestamp and {} joints x 4 = {need}",
                used.len(),
                KINECT_V2_JOINTS
            )));
        }
        let num = |i: usize| -> Result<f64, DemoError> {
            used[i]
                .parse::<f64>()
                .map_err(|_| fmt(format!("column {}: {:?} is not a number", i + 1, used[i])))
        };
        let ticks: i64 = used[0]
            .parse()
            .map_err(|_| fmt(format!("timestamp {:?} is not an integer", used[0])))?;
        // Every joint's values, not only the hands': a row with text or NaN anywhere is broken.
        for (i, text) in used.iter().enumerate().take(need).skip(1) {
            if !num(i)?.is_finite() {
                return Err(fmt(format!("column {}: non-finite value {text:?}", i + 1)));
            }
        }
        for (hand, j) in [
            (Hand::Left, KINECT_V2_HAND_LEFT),
            (Hand::Right, KINECT_V2_HAND_RIGHT),
        ] {
            let c = 1 + 4 * j;
            let state = num(c + 3)?;
            let confidence = match state as i64 {
                0 => 0.0,
                1 => 0.5,
                2 => 1.0,
                _ => {
                    return Err(fmt(format!(
                        "tracking state {state} of joint {j}, expected 0, 1 or 2"
                    )))
                }
            };
            demo.hand_mut(hand).push(HandSample {
                t_ns: ticks.saturating_mul(100),
                position: [num(c)?, num(c + 1)?, num(c + 2)?],
                confidence,
            });
        }
        let joint = |j: usize| -> Result<Option<[f64; 3]>, DemoError> {
            let c = 1 + 4 * j;
            let p = [num(c)?, num(c + 1)?, num(c + 2)?];
            Ok((num(c + 3)? == 2.0 && p.iter().all(|v| v.is_finite())).then_some(p))
        };
        if let (Some(h), Some(l), Some(r)) = (
            joint(KINECT_V2_HEAD)?,
            joint(KINECT_V2_FEET[0])?,
            joint(KINECT_V2_FEET[1])?,
        ) {
            standing.push([h, l, r]);
        }
    }
    demo.rebase_time();
    demo.metadata = Metadata {
        source: format!("Kinect v2 joint CSV ({})", path.display()),
        frame_rate_hz: super::measured_rate_hz(&demo.right),
        reference: Reference::Camera,
        frame_id: "camera".to_owned(),
        extra: BTreeMap::new(),
    };
    if let Some(f) = floor_from_feet(&standing) {
        if let Ok(text) = serde_json::to_string(&f) {
            demo.metadata
                .extra
                .insert(crate::demo::FLOOR_KEY.to_owned(), text);
        }
    }
    Ok(demo)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rapier3d::glamx::{DQuat, DVec3};

    #[test]
    fn a_standing_body_seen_by_a_pitched_camera_gives_the_floor_and_its_up() {
        // A person standing upright 2.5 m in front of a camera 1.2 m above the floor, pitched
        // 25 degrees down (camera space: x left, y up, z forward, as Kinect v2's), swaying a
        // little: the up direction is the world's up seen from the camera, and the floor
        // point lies 1.2 m below the camera along it.
        let pitch = DQuat::from_rotation_x(25f64.to_radians());
        // World (x right, y up, z forward from the camera's foot) into camera space.
        let to_cam = |p: DVec3| pitch * (p - DVec3::new(0.0, 1.2, 0.0));
        let frames: Vec<[[f64; 3]; 3]> = (0..40)
            .map(|i| {
                let sway = 0.01 * ((i as f64) * 0.7).sin();
                let head = DVec3::new(sway, 1.7, 2.5);
                let l = DVec3::new(-0.15, 0.0, 2.5);
                let r = DVec3::new(0.15, 0.0, 2.5);
                [
                    to_cam(head).to_array(),
                    to_cam(l).to_array(),
                    to_cam(r).to_array(),
                ]
            })
            .collect();
        let f = floor_from_feet(&frames).unwrap();
        let up = DVec3::from_array(f.up);
        let true_up = pitch * DVec3::Y;
        assert!(up.angle_between(true_up).to_degrees() < 0.05, "{f:?}");
        let height = -DVec3::from_array(f.floor_point).dot(up);
        assert!((height - 1.2).abs() < 1e-3, "{height}");
        assert_eq!(f.frames, 40);
        assert!(f.spread_deg < 0.5);
        assert!(floor_from_feet(&frames[..9]).is_none());
    }
}
