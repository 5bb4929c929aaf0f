//! Camera calibration files: where the tracking camera stood in the world, so that tracks in
//! the camera's frame (Kinect camera space, for example) map into the scene's.
//!
//! A calibration is TOML:
//!
//! ```toml
//! # The camera's position in the world (m) and its orientation: roll, pitch, yaw (degrees,
//! # applied about x, y, z of the world), or a unit quaternion (x, y, z, w).
//! translation = [1.6, -0.2, 1.0]
//! rotation_rpy_deg = [-120.0, 0.0, 110.0]
//! # quaternion_xyzw = [0.70, 0.56, -0.27, -0.34]
//! ```

use crate::geom::{rpy_to_quat, Iso3};
use rapier3d::glamx::{DQuat, DVec3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A camera-to-world calibration.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Calibration {
    /// The camera's position in the world (m).
    pub translation: [f64; 3],
    /// Roll, pitch, yaw (degrees).
    #[serde(default)]
    pub rotation_rpy_deg: Option<[f64; 3]>,
    /// A unit quaternion (x, y, z, w).
    #[serde(default)]
    pub quaternion_xyzw: Option<[f64; 4]>,
}

/// Why a calibration file cannot be used; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum CalibrationError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a calibration.
    #[error("{path}: not a camera calibration: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl Calibration {
    /// Reads a calibration file: the camera-to-world pose it gives.
    pub fn load(path: &Path) -> Result<Iso3, CalibrationError> {
        let text = std::fs::read_to_string(path).map_err(|source| CalibrationError::Io {
            path: path.to_owned(),
            source,
        })?;
        let invalid = |message: String| CalibrationError::Invalid {
            path: path.to_owned(),
            message,
        };
        let c: Calibration = toml::from_str(&text).map_err(|e| invalid(e.message().to_owned()))?;
        c.pose().map_err(invalid)
    }

    /// The camera-to-world pose, or what is wrong with the numbers.
    pub fn pose(&self) -> Result<Iso3, String> {
        if !self.translation.iter().all(|v| v.is_finite()) {
            return Err("translation is not finite".into());
        }
        let rotation = match (self.rotation_rpy_deg, self.quaternion_xyzw) {
            (Some(_), Some(_)) => {
                return Err("give rotation_rpy_deg or quaternion_xyzw, not both".into())
            }
            (None, None) => return Err("no rotation (rotation_rpy_deg or quaternion_xyzw)".into()),
            (Some(rpy), None) => {
                if !rpy.iter().all(|v| v.is_finite()) {
                    return Err("rotation_rpy_deg is not finite".into());
                }
                rpy_to_quat(rpy.map(f64::to_radians))
            }
            (None, Some([x, y, z, w])) => {
                let q = DQuat::from_xyzw(x, y, z, w);
                let n = q.length();
                if !n.is_finite() || (n - 1.0).abs() > 1e-3 {
                    return Err(format!("quaternion_xyzw has length {n}, not 1"));
                }
                q.normalize()
            }
        };
        Ok(Iso3::from_parts(
            DVec3::from_array(self.translation),
            rotation,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("cal.toml");
        std::fs::write(&p, text).unwrap();
        (dir, p)
    }

    #[test]
    fn a_quarter_turn_about_z_maps_the_camera_x_to_the_world_y() {
        let (_d, p) = write("translation = [1.0, 2.0, 3.0]\nrotation_rpy_deg = [0.0, 0.0, 90.0]\n");
        let pose = Calibration::load(&p).unwrap();
        let x = pose * DVec3::X;
        assert!((x - DVec3::new(1.0, 3.0, 3.0)).length() < 1e-12, "{x}");
    }

    #[test]
    fn bad_calibrations_name_the_file_and_the_problem() {
        for (text, needle) in [
            ("translation = [0.0, 0.0]\nrotation_rpy_deg = [0.0, 0.0, 0.0]\n", "cal.toml"),
            ("translation = [0.0, 0.0, 0.0]\n", "no rotation"),
            (
                "translation = [0.0, 0.0, 0.0]\nquaternion_xyzw = [0.0, 0.0, 0.0, 2.0]\n",
                "length 2",
            ),
            (
                "translation = [0.0, 0.0, 0.0]\nrotation_rpy_deg = [0.0, 0.0, 0.0]\nquaternion_xyzw = [0.0, 0.0, 0.0, 1.0]\n",
                "not both",
            ),
            ("translation = [0.0, 0.0, 0.0]\nrotation_rpy_deg = [0.0, 0.0, 0.0]\nscale = 2\n", "scale"),
            ("translation = [nan, 0.0, 0.0]\nrotation_rpy_deg = [0.0, 0.0, 0.0]\n", "not finite"),
        ] {
            let (_d, p) = write(text);
            let e = Calibration::load(&p).unwrap_err().to_string();
            assert!(e.contains("cal.toml") && e.contains(needle), "{text:?}: {e}");
        }
    }

    #[test]
    fn a_camera_levelled_by_the_floor_maps_the_bodys_up_to_the_worlds() {
        // The true camera looks along world x, pitched down 20 degrees; the scene's camera pose
        // is pitched too far, and rolled. The body's up, seen from the true camera, becomes the
        // world's up; the levelled pose keeps the scene camera's position, and its heading.
        let look = DQuat::from_rotation_z(-std::f64::consts::FRAC_PI_2)
            * DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2);
        let pose = |pitch: f64, roll: f64| {
            Iso3::from_parts(
                DVec3::new(1.6, -0.2, 1.0),
                DQuat::from_rotation_y(pitch.to_radians())
                    * DQuat::from_rotation_x(roll.to_radians())
                    * look,
            )
        };
        let truth = pose(20.0, 0.0);
        let up_cam = truth.rotation.inverse() * DVec3::Z;
        let floor = crate::demo::FloorEstimate {
            up: up_cam.to_array(),
            floor_point: [0.0; 3],
            frames: 100,
            spread_deg: 0.5,
        };
        let heading = |p: &Iso3| {
            let f = p.rotation * DVec3::Z;
            f.y.atan2(f.x)
        };
        // Pitched 8 degrees too far: levelled, it is the true camera.
        let levelled = floor.level(&pose(28.0, 0.0));
        assert!((levelled.rotation * up_cam).angle_between(DVec3::Z) < 1e-9);
        assert_eq!(levelled.translation, pose(28.0, 0.0).translation);
        assert!(levelled.rotation.angle_between(truth.rotation) < 1e-9);
        // Also rolled 3 degrees: the up is the world's, the heading the scene camera's.
        let scene_camera = pose(28.0, 3.0);
        let rolled = floor.level(&scene_camera);
        assert!((rolled.rotation * up_cam).angle_between(DVec3::Z) < 1e-9);
        assert!((heading(&rolled) - heading(&scene_camera)).abs() < 1e-9);
        // Up and the optical axis's heading fix the camera: it is the true one again.
        assert!(rolled.rotation.angle_between(truth.rotation) < 1e-9);
    }
}
