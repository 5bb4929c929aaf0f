//! The runner's planning: joint positions along tool paths (IK per step, warm-started, timed
//! within the joints' speed), the share of a path the arm can follow, changes of posture with
//! the tool held still, and joint-space moves. Every method here takes the runner read-only:
//! planning never steps the physics.

use super::*;

impl Runner<'_> {
    /// Plans joint positions along a tool path (IK per step, warm-started), failing with the
    /// unreachable pose named.
    pub(crate) fn plan(&self, path: &ToolPath, duration: f64) -> Result<Vec<Vec<f64>>, StepError> {
        self.plan_from(&self.q, path, duration)
    }

    /// Plans a tool path starting from arm joints `start`. A path that needs a joint faster
    /// than the robot's `max_joint_speed` is slowed down; one that needs more than four times that
    /// (the arm flipping between configurations) fails.
    pub(crate) fn plan_from(
        &self,
        start: &[f64],
        path: &ToolPath,
        duration: f64,
    ) -> Result<Vec<Vec<f64>>, StepError> {
        self.plan_diagnosed(start, path, duration, true)
    }

    /// [`Runner::plan_from`] for a path that is only tried: where it cannot be followed,
    /// nothing is spent on telling why.
    pub(crate) fn try_plan_from(
        &self,
        start: &[f64],
        path: &ToolPath,
        duration: f64,
    ) -> Option<Vec<Vec<f64>>> {
        self.plan_diagnosed(start, path, duration, false).ok()
    }

    /// [`Runner::try_plan_from`] from the arm's joints now.
    pub(crate) fn try_plan(&self, path: &ToolPath, duration: f64) -> Option<Vec<Vec<f64>>> {
        self.try_plan_from(&self.q, path, duration)
    }

    /// [`Runner::plan_from`], telling why a pose cannot be reached where `diagnose` is set.
    pub(super) fn plan_diagnosed(
        &self,
        start: &[f64],
        path: &ToolPath,
        duration: f64,
        diagnose: bool,
    ) -> Result<Vec<Vec<f64>>, StepError> {
        let (plan, peak, joint, at) = self.plan_timed(start, path, duration, diagnose)?;
        if peak <= self.scene.robot_config.max_joint_speed {
            return Ok(plan);
        }
        let jump = |peak: f64, joint: usize, at: f64| {
            let name = &self.world.chain.joints[joint].name;
            fail(format!(
                "tool pose {} needs a jump between arm configurations ({name} would turn at {peak:.1} rad/s)",
                Pose::from_dpose(&path.at(at))
            ))
        };
        if peak > 4.0 * self.scene.robot_config.max_joint_speed {
            return jump(peak, joint, at);
        }
        let (plan, peak, joint, at) = self.plan_timed(
            start,
            path,
            duration * peak / self.scene.robot_config.max_joint_speed * 1.05,
            diagnose,
        )?;
        // Slowed down, a path that still needs a fast joint flips the arm over (a wrist
        // crossing its singularity), however slowly it is run.
        if peak > 4.0 * self.scene.robot_config.max_joint_speed {
            return jump(peak, joint, at);
        }
        Ok(plan)
    }

    /// A self-motion of the arm (the tool held where it is) to a posture from which the whole
    /// of `path` can be followed, if one is found.
    pub(crate) fn reconfigure_for(&self, path: &ToolPath) -> Option<Vec<Vec<f64>>> {
        let chain = &self.world.chain;
        let here = chain.fk(&self.q);
        let goals = chain.ik_solutions(&here, &self.q).ok()?;
        goals
            .iter()
            .take(12)
            .filter(|g| self.reachable_fraction(g, path) >= 1.0)
            .find_map(|g| self.self_motion(&self.q, g, &here))
    }

    /// Joint positions from `from` to `to` (both with the tool at `pose`) that keep the tool at
    /// `pose` throughout, or None where that needs a jump.
    pub(crate) fn self_motion(
        &self,
        from: &[f64],
        to: &[f64],
        pose: &Iso3,
    ) -> Option<Vec<Vec<f64>>> {
        let chain = &self.world.chain;
        let duration = (1.875 * max_joint_delta(from, to) / 0.8).max(0.5);
        let n = ((duration / self.world.dt).ceil() as usize).max(1);
        let mut out: Vec<Vec<f64>> = Vec::with_capacity(n);
        for k in 1..=n {
            let s = min_jerk(k as f64 / n as f64);
            let mut q: Vec<f64> = from.iter().zip(to).map(|(a, b)| a + (b - a) * s).collect();
            if !chain.ik_iterate(pose, &mut q, 40) {
                return None;
            }
            let prev = out.last().map(|p| p.as_slice()).unwrap_or(from);
            if max_joint_delta(&q, prev) / self.world.dt
                > 2.0 * self.scene.robot_config.max_joint_speed
            {
                return None;
            }
            out.push(q);
        }
        Some(out)
    }

    /// How far along `path` (0 to 1) the arm can follow it from joints `start` without a jump
    /// between configurations.
    pub(crate) fn reachable_fraction(&self, start: &[f64], path: &ToolPath) -> f64 {
        self.reach_from(start, path).0
    }

    /// How far along `path` the arm gets from `start` (0 to 1) and the joints it ends with.
    pub(crate) fn reach_from(&self, start: &[f64], path: &ToolPath) -> (f64, Vec<f64>) {
        let (f, mut qs) = self.reach_path(start, path);
        (f, qs.pop().unwrap_or_else(|| start.to_vec()))
    }

    /// How far along `path` the arm gets from `start` (0 to 1) and the joints on the way there
    /// (sample `k` at `(k + 1) / REACH_STEPS` of the whole path).
    pub(crate) fn reach_path(&self, start: &[f64], path: &ToolPath) -> (f64, Vec<Vec<f64>>) {
        let chain = &self.world.chain;
        let mut q = start.to_vec();
        let mut out = Vec::with_capacity(REACH_STEPS);
        for k in 1..=REACH_STEPS {
            let s = k as f64 / REACH_STEPS as f64;
            let prev = q.clone();
            let ok = chain.ik_iterate(&path.at(s), &mut q, 60);
            if !ok || max_joint_delta(&q, &prev) > 0.1 {
                return ((k - 1) as f64 / REACH_STEPS as f64, out);
            }
            out.push(q.clone());
        }
        (1.0, out)
    }

    /// Plans a tool path in `duration`: the joint positions, the highest joint speed, the
    /// joint that has it and where along the path (0 to 1). A pose that cannot be reached is
    /// named, and where `diagnose` is set, told out of reach or needing another configuration.
    pub(super) fn plan_timed(
        &self,
        start: &[f64],
        path: &ToolPath,
        duration: f64,
        diagnose: bool,
    ) -> Result<TimedPlan, StepError> {
        let chain = &self.world.chain;
        let n = ((duration / self.world.dt).ceil() as usize).max(1);
        let mut q = start.to_vec();
        let mut out = Vec::with_capacity(n);
        let mut peak = (0.0, 0, 0.0);
        for k in 1..=n {
            let pose = path.at(min_jerk(k as f64 / n as f64));
            if !chain.ik_follow(&pose, &mut q, 60) {
                let why = if diagnose {
                    self.plan_miss(&pose, &q)
                } else {
                    format!(
                        "the path cannot be followed at tool pose {}",
                        Pose::from_dpose(&pose)
                    )
                };
                return fail(why);
            }
            let prev = out.last().map(|p: &Vec<f64>| p.as_slice()).unwrap_or(start);
            for (i, (a, b)) in q.iter().zip(prev).enumerate() {
                let speed = (a - b).abs() / self.world.dt;
                if speed > peak.0 {
                    peak = (speed, i, k as f64 / n as f64);
                }
            }
            out.push(q.clone());
        }
        Ok((out, peak.0, peak.1, peak.2))
    }

    /// Why a planned path cannot go on at tool pose `pose` from joints `q`: out of reach, or
    /// reachable only from another arm configuration.
    pub(super) fn plan_miss(&self, pose: &Iso3, q: &[f64]) -> String {
        let chain = &self.world.chain;
        match chain.ik(pose, q) {
            Err(e) => e.to_string(),
            Ok(_) => {
                let at: Vec<&str> = chain
                    .joints
                    .iter()
                    .zip(q)
                    .filter(|(j, &v)| v - j.lower < 1e-3 || j.upper - v < 1e-3)
                    .map(|(j, _)| j.name.as_str())
                    .collect();
                format!(
                    "tool pose {} needs a jump between arm configurations{}",
                    Pose::from_dpose(pose),
                    if at.is_empty() {
                        String::new()
                    } else {
                        format!(" ({} at the limit)", at.join(", "))
                    }
                )
            }
        }
    }

    /// Plans a joint-space move (minimum jerk) from `start` to `goal` at `rate` (rad/s).
    pub(crate) fn plan_joint_move(&self, start: &[f64], goal: &[f64], rate: f64) -> Vec<Vec<f64>> {
        let duration = (1.875 * max_joint_delta(start, goal) / rate).max(0.25);
        let n = ((duration / self.world.dt).ceil() as usize).max(1);
        (1..=n)
            .map(|k| {
                let s = min_jerk(k as f64 / n as f64);
                start
                    .iter()
                    .zip(goal)
                    .map(|(a, b)| a + (b - a) * s)
                    .collect()
            })
            .collect()
    }

    /// The duration of a path at `speed`.
    pub(crate) fn path_duration(path: &ToolPath, speed: f64) -> f64 {
        path.duration(speed, 2.0, 0.25)
    }
}
