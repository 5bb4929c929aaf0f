//! The arm's kinematic chain: the serial chain of moving joints from the robot's base to its
//! tool frame, forward kinematics, the geometric Jacobian and the joint limits.

use super::urdf::UrdfModel;
use crate::geom::angle_between;
use crate::geom::Iso3;
use rapier3d::glamx::{DQuat, DVec3};
use rapier3d_urdf::urdf_rs;

/// One moving joint of the chain.
#[derive(Clone, Debug)]
pub struct ChainJoint {
    /// The URDF joint's name.
    pub name: String,
    /// Index of the joint in the URDF.
    pub urdf_index: usize,
    /// Transform from the previous moving joint's frame (or the base) to this joint's frame.
    pub origin: Iso3,
    /// Unit axis in the joint frame.
    pub axis: DVec3,
    /// Whether the joint is prismatic (else revolute).
    pub prismatic: bool,
    /// Lower limit (rad or m).
    pub lower: f64,
    /// Upper limit (rad or m).
    pub upper: f64,
}

/// The serial chain from the robot's root link to its tool frame.
#[derive(Clone, Debug)]
pub struct Chain {
    /// Pose of the root link in the world.
    pub base: Iso3,
    /// The moving joints, root first.
    pub joints: Vec<ChainJoint>,
    /// Transform from the last moving joint's frame to the tool frame.
    pub tool: Iso3,
    /// A preferred posture that inverse kinematics leans towards in the null space of the
    /// task (default: the middle of the joint ranges).
    pub rest: Option<Vec<f64>>,
}

impl Chain {
    /// Builds the chain from the URDF model's root to `tool_link`, placed at `base`.
    pub fn new(model: &UrdfModel, tool_link: &str, base: Iso3) -> Result<Chain, String> {
        let path = model
            .path_to(tool_link)
            .ok_or_else(|| format!("tool link '{tool_link}' is not a link of the robot"))?;
        let mut joints = Vec::new();
        let mut acc = Iso3::IDENTITY;
        for ji in path {
            let j = &model.robot.joints[ji];
            let (origin, axis) = model.joint_frame(ji);
            acc = acc * origin;
            let (prismatic, lower, upper) = match j.joint_type {
                urdf_rs::JointType::Fixed => continue,
                urdf_rs::JointType::Prismatic => (true, j.limit.lower, j.limit.upper),
                urdf_rs::JointType::Continuous => (false, -1e9, 1e9),
                _ => (false, j.limit.lower, j.limit.upper),
            };
            if lower.is_nan() || upper.is_nan() || lower > upper {
                return Err(format!(
                    "joint '{}' has lower limit {lower} above upper limit {upper}",
                    j.name
                ));
            }
            joints.push(ChainJoint {
                name: j.name.clone(),
                urdf_index: ji,
                origin: acc,
                axis,
                prismatic,
                lower,
                upper,
            });
            acc = Iso3::IDENTITY;
        }
        if joints.is_empty() {
            return Err(format!(
                "no moving joint between the root and '{tool_link}'"
            ));
        }
        Ok(Chain {
            base,
            joints,
            tool: acc,
            rest: None,
        })
    }

    /// Number of moving joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The tool pose for joint positions `q`.
    pub fn fk(&self, q: &[f64]) -> Iso3 {
        let mut t = self.base;
        for (j, &qi) in self.joints.iter().zip(q) {
            t = Self::through_joint(&t, j, qi).0;
        }
        t * self.tool
    }

    /// The frame after joint `j` at position `q` from the frame `t` before it, the joint's
    /// origin and its axis in the world (unit quaternions multiplied without renormalising:
    /// the chain is short).
    fn through_joint(t: &Iso3, j: &ChainJoint, q: f64) -> (Iso3, DVec3, DVec3) {
        let rot = t.rotation * j.origin.rotation;
        let pos = t.translation + t.rotation * j.origin.translation;
        let z = rot * j.axis;
        let next = if j.prismatic {
            Iso3::from_parts(pos + z * q, rot)
        } else {
            Iso3::from_parts(pos, rot * DQuat::from_axis_angle(j.axis, q))
        };
        (next, pos, z)
    }

    /// The tool pose for `q`, with the columns of the geometric Jacobian (linear part first)
    /// written to `cols` (one per joint).
    pub(crate) fn jacobian_columns(&self, q: &[f64], cols: &mut [[f64; 6]]) -> Iso3 {
        let tool = self.joint_frames(q, cols);
        self.frames_to_jacobian(cols, tool.translation);
        tool
    }

    /// The tool pose for `q`, with each joint's origin and axis (world) written to `cols`.
    pub(crate) fn joint_frames(&self, q: &[f64], cols: &mut [[f64; 6]]) -> Iso3 {
        let mut t = self.base;
        for ((col, j), &qi) in cols.iter_mut().zip(&self.joints).zip(q) {
            let (next, o, z) = Self::through_joint(&t, j, qi);
            *col = [o.x, o.y, o.z, z.x, z.y, z.z];
            t = next;
        }
        t * self.tool
    }

    /// Turns the joint origins and axes of [`Chain::joint_frames`] into the columns of the
    /// geometric Jacobian at the tool position `p`.
    pub(crate) fn frames_to_jacobian(&self, cols: &mut [[f64; 6]], p: DVec3) {
        for (col, j) in cols.iter_mut().zip(&self.joints) {
            let o = DVec3::new(col[0], col[1], col[2]);
            let z = DVec3::new(col[3], col[4], col[5]);
            let (lin, ang) = if j.prismatic {
                (z, DVec3::ZERO)
            } else {
                (z.cross(p - o), z)
            };
            *col = [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z];
        }
    }

    /// Clamps joint positions to their limits.
    pub fn clamp(&self, q: &mut [f64]) {
        for (j, qi) in self.joints.iter().zip(q.iter_mut()) {
            *qi = qi.clamp(j.lower, j.upper);
        }
    }

    /// Whether `q` is within the joint limits (with a small tolerance).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        self.joints
            .iter()
            .zip(q)
            .all(|(j, &qi)| qi >= j.lower - 1e-9 && qi <= j.upper + 1e-9)
    }

    /// The smallest distance of any joint from its limits, relative to its range (0 at a
    /// limit, 0.5 in the middle).
    pub fn limit_margin(&self, q: &[f64]) -> f64 {
        self.joints
            .iter()
            .zip(q)
            .map(|(j, &qi)| {
                let range = j.upper - j.lower;
                if range > 1e6 {
                    0.5
                } else {
                    ((qi - j.lower).min(j.upper - qi) / range).max(0.0)
                }
            })
            .fold(0.5, f64::min)
    }

    /// Position (m) and orientation (rad) errors of `q` against `target`.
    pub fn pose_error(&self, q: &[f64], target: &Iso3) -> (f64, f64) {
        let t = self.fk(q);
        (
            (t.translation - target.translation).length(),
            angle_between(t.rotation, target.rotation),
        )
    }

    /// The angle (rad) between `axis` (in the tool frame) and `up` (world) at joints `q`.
    pub fn axis_tilt(&self, q: &[f64], axis: DVec3, up: DVec3) -> f64 {
        (self.fk(q).rotation * axis).angle_between(up)
    }
}
