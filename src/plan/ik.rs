//! Inverse kinematics of the arm's chain: damped least squares on the geometric Jacobian,
//! joint limits respected, restarts from other postures, and the choice among solutions.

use super::motion::{max_joint_delta, SplitMix};
use crate::geom::Iso3;
use crate::geom::Pose;
use crate::robot::Chain;
use rapier3d::glamx::DVec3;
use rapier3d::na;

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
        self.ik_solve(target, q, iters, usize::MAX)
    }

    /// [`Chain::ik_iterate`] for one sample of a path the arm follows: the pull towards the
    /// preferred posture acts in the first iteration only, so that a sample that needs more
    /// iterations does not drift towards it further (a pull in every iteration moves the
    /// joints more in samples that need two than in those that need one, and the commanded
    /// joint velocities alternate from step to step). A sample already within the tolerance
    /// takes no iteration, and no pull.
    pub fn ik_follow(&self, target: &Iso3, q: &mut [f64], iters: usize) -> bool {
        self.ik_solve(target, q, iters, 1)
    }

    /// Damped least-squares iterations, the null-space pull in the first `pulled` of them.
    fn ik_solve(&self, target: &Iso3, q: &mut [f64], iters: usize, pulled: usize) -> bool {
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
                if k < pulled && j.upper - j.lower < 1e6 {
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
