//! Kinematics and control of the arm: the serial chain from the robot's base to its tool frame,
//! forward kinematics, inverse kinematics by damped least squares on the chain's geometric
//! Jacobian (joint limits respected), and tool paths (straight lines with orientation
//! interpolation, arcs about an axis).

use super::robot::UrdfModel;
use crate::geom::Iso3;
use crate::geom::{angle_between, Pose};
use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::na;
use rapier3d_urdf::urdf_rs;

/// Position tolerance of inverse kinematics (m): well inside the 1 mm the controller is held
/// to.
pub const IK_POSITION_TOL: f64 = 3e-4;
/// Orientation tolerance of inverse kinematics (rad).
pub const IK_ANGLE_TOL: f64 = 1e-3;
/// An inverse-kinematics solve still this far off (position error in m plus 0.2 m times the
/// angle error in rad) that has not cut its error by a tenth over [`STALL_ITERATIONS`]
/// iterations has stalled (at a joint limit, or out of reach) and stops.
pub const STALL_ERROR: f64 = 0.01;
/// See [`STALL_ERROR`].
pub const STALL_ITERATIONS: usize = 25;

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

/// Why inverse kinematics found no solution.
#[derive(Debug, Clone, thiserror::Error)]
#[error("tool pose {pose} is unreachable: the closest solution found is {position_error_mm:.1} mm and {angle_error_deg:.1} degrees away")]
pub struct IkError {
    /// The requested tool pose.
    pub pose: Pose,
    /// Remaining position error (mm).
    pub position_error_mm: f64,
    /// Remaining orientation error (degrees).
    pub angle_error_deg: f64,
}

/// Per-joint scratch of one inverse-kinematics solve: Jacobian columns, null-space goal,
/// step, and the joints held at a limit.
type IkScratch<'a> = (
    &'a mut [[f64; 6]],
    &'a mut [f64],
    &'a mut [f64],
    &'a mut [Option<f64>],
);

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
    fn jacobian_columns(&self, q: &[f64], cols: &mut [[f64; 6]]) -> Iso3 {
        let tool = self.joint_frames(q, cols);
        self.frames_to_jacobian(cols, tool.translation);
        tool
    }

    /// The tool pose for `q`, with each joint's origin and axis (world) written to `cols`.
    fn joint_frames(&self, q: &[f64], cols: &mut [[f64; 6]]) -> Iso3 {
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
    fn frames_to_jacobian(&self, cols: &mut [[f64; 6]], p: DVec3) {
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

    /// Turns the arm from `q`, in place and within the joint limits, until `axis` (in the tool
    /// frame) points along `up` (world) within `tol` (rad), leaving the tool's position and
    /// its turn about `up` free; false where that is not reached in `iters` iterations.
    pub fn project_axis(
        &self,
        q: &mut [f64],
        axis: DVec3,
        up: DVec3,
        tol: f64,
        iters: usize,
    ) -> bool {
        type M3 = na::SMatrix<f64, 3, 3>;
        let n = self.dof();
        let mut cols = vec![[0.0; 6]; n];
        for _ in 0..iters {
            let t = self.jacobian_columns(q, &mut cols);
            let u = t.rotation * axis;
            let angle = u.angle_between(up);
            if angle <= tol {
                return true;
            }
            let w = u.cross(up).normalize_or_zero() * angle;
            let mut jjt = M3::identity() * 1e-4;
            for c in &cols {
                let a = na::Vector3::new(c[3], c[4], c[5]);
                jjt += a * a.transpose();
            }
            let Some(chol) = jjt.cholesky() else {
                return false;
            };
            let y = chol.solve(&na::Vector3::new(w.x, w.y, w.z));
            let dq = |c: &[f64; 6]| c[3] * y.x + c[4] * y.y + c[5] * y.z;
            let max = cols.iter().map(|c| dq(c).abs()).fold(0.0, f64::max);
            let scale = if max > 0.3 { 0.3 / max } else { 1.0 };
            for (qi, c) in q.iter_mut().zip(&cols) {
                *qi += dq(c) * scale;
            }
            self.clamp(q);
        }
        self.axis_tilt(q, axis, up) <= tol
    }

    /// Damped least-squares iterations from `q`, at most `iters`; returns whether the
    /// tolerances were reached. `q` stays within the joint limits.
    pub fn ik_iterate(&self, target: &Iso3, q: &mut [f64], iters: usize) -> bool {
        type V6 = na::SVector<f64, 6>;
        let n = self.dof();
        // Scratch on the stack for arms of up to 16 joints (this runs for every planned sample).
        let mut on_stack = ([[0.0; 6]; 16], [0.0; 16], [0.0; 16], [None; 16]);
        let mut on_heap;
        let (cols, z, dq, locked): IkScratch = if n <= 16 {
            let (c, z, d, l) = &mut on_stack;
            (&mut c[..n], &mut z[..n], &mut d[..n], &mut l[..n])
        } else {
            on_heap = (vec![[0.0; 6]; n], vec![0.0; n], vec![0.0; n], vec![None; n]);
            let (c, z, d, l) = &mut on_heap;
            (c, z, d, l)
        };
        let col = |c: &[f64; 6]| V6::from_column_slice(c);
        // A solve that has stopped closing in, far from the target, is given up.
        let mut checkpoint = f64::INFINITY;
        for k in 0..iters {
            let t = self.joint_frames(q, cols);
            let ep = target.translation - t.translation;
            let er = (target.rotation * t.rotation.inverse()).normalize();
            let er = if er.w < 0.0 { -er } else { er };
            let (axis, angle) = er.to_axis_angle();
            let ew = if angle.is_finite() {
                axis * angle
            } else {
                DVec3::ZERO
            };
            if ep.length() < IK_POSITION_TOL * 0.1 && ew.length() < IK_ANGLE_TOL * 0.1 {
                return true;
            }
            self.frames_to_jacobian(cols, t.translation);
            let e = V6::new(ep.x, ep.y, ep.z, ew.x, ew.y, ew.z);
            let err = ep.length() + 0.2 * ew.length();
            if k % STALL_ITERATIONS == 0 {
                if err > STALL_ERROR && err > 0.9 * checkpoint {
                    break;
                }
                checkpoint = err;
            }
            let lambda: f64 = (0.05 * err).clamp(1e-4, 0.05);
            // Secondary goal in the null space: stay near the preferred posture (or the middle
            // of the ranges), away from the joint limits.
            for (i, j) in self.joints.iter().enumerate() {
                z[i] = 0.0;
                if j.upper - j.lower < 1e6 {
                    let mid = 0.5 * (j.lower + j.upper);
                    let goal = self.rest.as_ref().map(|r| r[i]).unwrap_or(mid);
                    let half = 0.5 * (j.upper - j.lower);
                    z[i] = 0.2 * (goal - q[i]) / half;
                }
            }
            // Joints that would leave their range are held at the limit and the task is
            // solved again with the others (saturation in the null space), so that a joint
            // at its limit does not stall the whole solve.
            locked.fill(None);
            for _ in 0..=n {
                let mut rem = e;
                let mut jz = V6::zeros();
                let mut jjt = na::SMatrix::<f64, 6, 6>::identity() * (lambda * lambda);
                for (i, c) in cols.iter().enumerate() {
                    match locked[i] {
                        Some(d) => rem -= col(c) * d,
                        None => {
                            // J J^T is symmetric: its lower triangle, mirrored above.
                            let c = col(c);
                            jjt.syger(1.0, &c, &c, 1.0);
                            jz += c * z[i];
                        }
                    }
                }
                jjt.fill_upper_triangle_with_lower_triangle();
                // Damping keeps J J^T + lambda^2 I positive definite.
                let Some(chol) = jjt.cholesky() else {
                    return false;
                };
                let sol = chol.solve(&rem);
                let w = chol.solve(&jz);
                let mut max: f64 = 0.0;
                for (i, c) in cols.iter().enumerate() {
                    dq[i] = if locked[i].is_some() {
                        0.0
                    } else {
                        let c = col(c);
                        c.dot(&sol) + z[i] - c.dot(&w)
                    };
                    max = max.max(dq[i].abs());
                }
                if max > 0.3 {
                    dq.iter_mut().for_each(|d| *d *= 0.3 / max);
                }
                let mut again = false;
                for (i, j) in self.joints.iter().enumerate() {
                    if let Some(d) = locked[i] {
                        dq[i] = d;
                        continue;
                    }
                    let next = q[i] + dq[i];
                    if next > j.upper || next < j.lower {
                        locked[i] = Some(next.clamp(j.lower, j.upper) - q[i]);
                        again = true;
                    }
                }
                if !again {
                    break;
                }
            }
            for i in 0..n {
                q[i] += dq[i];
            }
            self.clamp(q);
        }
        let (dp, da) = self.pose_error(q, target);
        dp < IK_POSITION_TOL && da < IK_ANGLE_TOL
    }

    /// Inverse kinematics: joint positions within the limits that put the tool at `target`,
    /// starting from `seed` and, failing that, from a fixed set of other starts.
    pub fn ik(&self, target: &Iso3, seed: &[f64]) -> Result<Vec<f64>, IkError> {
        let mut best: Option<(f64, Vec<f64>)> = None;
        let mut rng = SplitMix(0x5eed);
        for attempt in 0..24 {
            let mut q: Vec<f64> = if attempt == 0 {
                seed.to_vec()
            } else {
                self.joints
                    .iter()
                    .zip(seed)
                    .map(|(j, &s)| {
                        let (lo, hi) = (j.lower.max(-3.2), j.upper.min(3.2));
                        if attempt < 8 {
                            // Near the seed first, then anywhere.
                            (s + (rng.uniform() - 0.5) * 1.2).clamp(lo, hi)
                        } else {
                            lo + rng.uniform() * (hi - lo)
                        }
                    })
                    .collect()
            };
            self.clamp(&mut q);
            if self.ik_iterate(target, &mut q, 200) {
                return Ok(q);
            }
            let (dp, da) = self.pose_error(&q, target);
            let score = dp + 0.1 * da;
            if best.as_ref().is_none_or(|(s, _)| score < *s) {
                best = Some((score, q));
            }
        }
        let q = best.map(|b| b.1).unwrap_or_else(|| seed.to_vec());
        let (dp, da) = self.pose_error(&q, target);
        Err(IkError {
            pose: Pose::from_dpose(target),
            position_error_mm: dp * 1000.0,
            angle_error_deg: da.to_degrees(),
        })
    }
}

impl Chain {
    /// Inverse kinematics choosing, among solutions from many starts, the one farthest from
    /// the joint limits (a posture with room to move).
    pub fn ik_roomy(&self, target: &Iso3, seed: &[f64]) -> Result<Vec<f64>, IkError> {
        let mut all = self.ik_solutions(target, seed)?;
        Ok(all.swap_remove(0))
    }

    /// Distinct inverse-kinematics solutions from many starts, best first: far from the joint
    /// limits and near the preferred posture.
    pub fn ik_solutions(&self, target: &Iso3, seed: &[f64]) -> Result<Vec<Vec<f64>>, IkError> {
        let rest = self.rest.clone().unwrap_or_else(|| seed.to_vec());
        let score = |q: &[f64]| {
            let d: f64 = q.iter().zip(&rest).map(|(a, b)| (a - b) * (a - b)).sum();
            self.limit_margin(q) - 0.05 * (d / q.len() as f64).sqrt()
        };
        let first = self.ik(target, seed)?;
        let mut found = vec![(score(&first), first)];
        let mut rng = SplitMix(0xa11ce);
        for k in 0..32 {
            let mut q: Vec<f64> = if k == 0 {
                rest.clone()
            } else {
                self.joints
                    .iter()
                    .zip(&rest)
                    .map(|(j, &r)| {
                        let (lo, hi) = (j.lower.max(-3.2), j.upper.min(3.2));
                        let spread = if k < 16 { 2.0 } else { 6.0 };
                        (r + (rng.uniform() - 0.5) * spread).clamp(lo, hi)
                    })
                    .collect()
            };
            if self.ik_iterate(target, &mut q, 120) {
                let distinct = found.iter().all(|(_, f)| max_joint_delta(f, &q) > 0.1);
                if distinct {
                    found.push((score(&q), q));
                }
            }
        }
        found.sort_by(|a, b| b.0.total_cmp(&a.0));
        Ok(found.into_iter().map(|f| f.1).collect())
    }
}

/// The largest difference between two sets of joint positions (rad or m).
pub fn max_joint_delta(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// A small deterministic random number generator (SplitMix64), for IK restarts and tests.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// A uniform number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Smooth 0..1 time scaling with zero velocity and acceleration at both ends (minimum jerk).
pub fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

/// A tool path: the pose at path parameter `s` in 0..1.
#[derive(Clone, Debug)]
pub enum ToolPath {
    /// A straight line with the orientation interpolated (slerp).
    Line {
        /// Start pose.
        from: Iso3,
        /// End pose.
        to: Iso3,
    },
    /// The start pose turned about an axis by `angle` (rad) times `s`.
    Arc {
        /// Start pose.
        from: Iso3,
        /// A point on the axis.
        point: DVec3,
        /// Unit axis.
        axis: DVec3,
        /// Total angle (rad), right-handed about `axis`.
        angle: f64,
    },
}

impl ToolPath {
    /// The pose at `s` in 0..1.
    pub fn at(&self, s: f64) -> Iso3 {
        match self {
            ToolPath::Line { from, to } => Iso3::from_parts(
                from.translation.lerp(to.translation, s),
                from.rotation.slerp(to.rotation, s),
            ),
            ToolPath::Arc {
                from,
                point,
                axis,
                angle,
            } => {
                let r = DQuat::from_axis_angle(*axis, angle * s);
                Iso3::from_parts(
                    *point + r * (from.translation - *point),
                    (r * from.rotation).normalize(),
                )
            }
        }
    }

    /// The duration for moving along the path at `speed` (m/s) and `turn_rate` (rad/s), at
    /// least `min` seconds.
    pub fn duration(&self, speed: f64, turn_rate: f64, min: f64) -> f64 {
        let (dist, turn) = match self {
            ToolPath::Line { from, to } => (
                (to.translation - from.translation).length(),
                angle_between(from.rotation, to.rotation),
            ),
            ToolPath::Arc {
                from,
                point,
                axis,
                angle,
            } => {
                let rel = from.translation - *point;
                let radius = (rel - *axis * rel.dot(*axis)).length();
                (radius * angle.abs(), angle.abs())
            }
        };
        // Minimum-jerk timing peaks at 1.875 times the mean speed.
        (1.875 * dist / speed)
            .max(1.875 * turn / turn_rate)
            .max(min)
    }
}
