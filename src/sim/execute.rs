//! Running a task model in a scene: the [`Runner`] steps the world under the skills' control,
//! watches the grasp (slip, loss) and the state (divergence), samples trajectories, records
//! contact states, and produces the [`SimRun`] artifact.

use super::contacts::{
    articulation_state, debounce, pair_name, ContactEvent, ContactRecorder, ContactState, StateSpan,
};
use super::world::World;
use super::SimError;
use crate::geom::{Iso3, Pose};
use crate::plan::{max_joint_delta, min_jerk, ToolPath};
use crate::scene::Scene;
use crate::task::{Action, TaskModel};
use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::glamx::DVec3;
use serde::{Deserialize, Serialize};

/// Handle slip (m) above which a grasp counts as failed.
pub const SLIP_LIMIT: f64 = 0.005;
/// How much further each finger opens than it held before the hand moves off (m).
pub const LET_GO_OPENING: f64 = 0.008;

/// How far (m) the tool yields to where a held handle really goes while it turns or slides it,
/// as a compliant wrist does: enough for a hinge estimated a centimetre off, not for a wrong
/// one.
pub const COMPLIANCE: f64 = 0.015;

/// How many times the handle's drift in the gripper the tool's target gives way by.
const COMPLIANCE_GAIN: f64 = 4.0;
/// The part of the way to its new offset the tool's target moves each physics step.
const COMPLIANCE_SMOOTHING: f64 = 0.05;

/// Options of a run.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Contact states shorter than this (s) are dropped from the sequence; default from the
    /// scene.
    pub debounce_s: Option<f64>,
    /// Samples of trajectories per simulated second.
    pub sample_hz: f64,
    /// Slip (m) above which a held object counts as slipping out of the grasp.
    pub slip_limit: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            debounce_s: None,
            sample_hz: 60.0,
            slip_limit: SLIP_LIMIT,
        }
    }
}

/// What became of one step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepOutcome {
    /// Index in the task.
    pub index: usize,
    /// The action.
    pub action: Action,
    /// The object, if any.
    pub object: Option<String>,
    /// Whether the step did what it should.
    pub ok: bool,
    /// What happened, in words.
    pub message: String,
    /// Start time (s).
    pub start: f64,
    /// End time (s).
    pub end: f64,
    /// Largest slip of the held object in the gripper during the step (mm).
    pub max_slip_mm: f64,
}

/// One sample of the run's trajectories.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Simulated time (s).
    pub time: f64,
    /// Arm joint positions (rad), in `SimRun::joint_names` order.
    pub joints: Vec<f64>,
    /// Finger joint position (m).
    pub finger: f64,
    /// Tool pose.
    pub tool: Pose,
    /// Pose of each body, in `SimRun::bodies` order.
    pub bodies: Vec<Pose>,
    /// Position of each articulation (rad or m), in `SimRun::articulations` order.
    pub articulations: Vec<f64>,
}

/// A shape attached to a body, for drawing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShapeGeometry {
    /// A box with full sizes (m).
    Box {
        /// Sizes.
        size: [f64; 3],
    },
    /// A cylinder along its local z axis.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Height.
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A capsule along its local z axis (`height` between the sphere centres).
    Capsule {
        /// Radius.
        radius: f64,
        /// Height.
        height: f64,
    },
    /// A triangle mesh (convex hull), vertices in triples.
    Mesh {
        /// Triangle vertices.
        triangles: Vec<[f64; 3]>,
    },
}

/// A body of the run and its shapes, for drawing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyGeometry {
    /// Frame name: "robot/<link>" or "<object>/<link>" or "<object>".
    pub name: String,
    /// The shapes, each with its pose in the body frame.
    pub shapes: Vec<(Pose, ShapeGeometry)>,
}

/// What happened in one run: the `SimRun` artifact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimRun {
    /// Task name.
    pub task: String,
    /// Scene name.
    pub scene: String,
    /// Time step (s).
    pub dt: f64,
    /// Physics steps taken.
    pub steps: u64,
    /// Whether every step succeeded.
    pub success: bool,
    /// The first failure, in words.
    pub failure: Option<String>,
    /// Outcome of each step that ran.
    pub outcomes: Vec<StepOutcome>,
    /// Arm joint names.
    pub joint_names: Vec<String>,
    /// Articulation names.
    pub articulations: Vec<String>,
    /// Bodies with their shapes.
    pub bodies: Vec<BodyGeometry>,
    /// Sampled trajectories.
    pub samples: Vec<Sample>,
    /// Raw contact events.
    pub contact_events: Vec<ContactEvent>,
    /// The debounced contact-state sequence with time spans.
    pub contact_states: Vec<StateSpan>,
    /// Final pose of every object (URDF objects: their root), by name.
    pub final_object_poses: Vec<(String, Pose)>,
    /// Final position of each articulation (rad or m), by name.
    pub final_articulations: Vec<(String, f64)>,
}

/// A run without its trajectories and geometry, for printing.
#[derive(Clone, Debug, Serialize)]
pub struct SimSummary<'a> {
    /// Task name.
    pub task: &'a str,
    /// Scene name.
    pub scene: &'a str,
    /// Time step (s).
    pub dt: f64,
    /// Physics steps.
    pub steps: u64,
    /// Whether every step succeeded.
    pub success: bool,
    /// The first failure.
    pub failure: &'a Option<String>,
    /// Step outcomes.
    pub outcomes: &'a [StepOutcome],
    /// The contact-state sequence.
    pub contact_states: &'a [StateSpan],
    /// Final object poses.
    pub final_object_poses: &'a [(String, Pose)],
    /// Final articulation positions.
    pub final_articulations: &'a [(String, f64)],
}

impl SimRun {
    /// The run without trajectories and geometry.
    pub fn summary(&self) -> SimSummary<'_> {
        SimSummary {
            task: &self.task,
            scene: &self.scene,
            dt: self.dt,
            steps: self.steps,
            success: self.success,
            failure: &self.failure,
            outcomes: &self.outcomes,
            contact_states: &self.contact_states,
            final_object_poses: &self.final_object_poses,
            final_articulations: &self.final_articulations,
        }
    }

    /// The contact-state sequence without time spans.
    pub fn sequence(&self) -> Vec<ContactState> {
        self.contact_states
            .iter()
            .map(|s| s.state.clone())
            .collect()
    }

    /// Final pose of an object.
    pub fn final_pose(&self, name: &str) -> Option<Pose> {
        self.final_object_poses
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, p)| *p)
    }

    /// Final position of an articulation.
    pub fn final_articulation(&self, name: &str) -> Option<f64> {
        self.final_articulations
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, a)| *a)
    }
}

/// The fastest a planned arm joint may turn (rad/s): the Panda's slowest joints (2.175 rad/s)
/// with a margin.
pub const MAX_JOINT_SPEED: f64 = 2.5;

/// How far a held object has slipped out of (or across) the grasp, from its displacement in
/// the tool frame since it was taken: sliding deeper between the fingers (towards the palm,
/// against the approach) keeps the grasp, and the palm bounds it, so it does not count.
pub fn grasp_slip(d: DVec3) -> f64 {
    DVec3::new(d.x, d.y, d.z.max(0.0)).length()
}

/// Samples of a tool path that `Runner::reach_path` solves.
pub(crate) const REACH_STEPS: usize = 150;

/// Time steps taken as one while the robot moves free (holding nothing, touching nothing).
pub const FREE_SPAN: usize = 2;

/// Time steps taken as one while the robot moves free and far from everything: where the
/// arm's planned postures halfway and at the end of such a step keep [`FAR_CLEARANCE`] from
/// every collider, no joint moves more than [`FAR_JOINT_STEP`] in it, and every object is at
/// rest (asleep: a step this long would shake a cup standing on the table).
pub const FAR_SPAN: usize = 8;

/// How far (m) the arm's links stay from every collider for a free step of [`FAR_SPAN`].
pub const FAR_CLEARANCE: f64 = 0.05;

/// The most (rad) a joint may move in a free step of [`FAR_SPAN`]: less than the distance
/// from a joint limit at which the simulation starts to watch it ([`super::world::LIMIT_WATCH`]).
pub const FAR_JOINT_STEP: f64 = 0.2;

/// A planned path: the joint positions, the highest joint speed (rad/s), the joint that has it
/// and where along the path (0 to 1).
type TimedPlan = (Vec<Vec<f64>>, f64, usize, f64);

/// A held object.
#[derive(Clone, Debug)]
pub(crate) struct Held {
    /// Grasp name.
    pub name: String,
    /// Entity index.
    pub entity: usize,
    /// The body held.
    pub body: RigidBodyHandle,
    /// The grasp point in the body frame.
    pub point: DVec3,
    /// The grasp point in the tool frame at the grasp; slip is its drift from here.
    pub point_in_tool: DVec3,
    /// Time the gripper last touched the object.
    pub last_touch: f64,
}

/// A step that did not do what it should.
pub(crate) struct StepFailure(pub String);

/// Error within a step: a failure (the run goes on being a result) or a hard error.
pub(crate) enum StepError {
    Failed(StepFailure),
    Error(SimError),
}

impl From<SimError> for StepError {
    fn from(e: SimError) -> Self {
        StepError::Error(e)
    }
}

/// Shorthand for a failed step.
pub(crate) fn fail<T>(msg: impl Into<String>) -> Result<T, StepError> {
    Err(StepError::Failed(StepFailure(msg.into())))
}

/// The state of one run.
pub struct Runner<'a> {
    pub(crate) scene: &'a Scene,
    pub(crate) world: World,
    /// Commanded arm joints.
    pub(crate) q: Vec<f64>,
    pub(crate) held: Option<Held>,
    pub(crate) options: SimOptions,
    recorder: ContactRecorder,
    art_states: Vec<&'static str>,
    samples: Vec<Sample>,
    sample_every: u64,
    /// `steps / sample_every` at the last sample.
    sampled_at: u64,
    body_handles: Vec<RigidBodyHandle>,
    bodies: Vec<BodyGeometry>,
    pub(crate) step_slip: f64,
    pub(crate) step_label: String,
    /// How far the robot has turned each handle so far (rad, opening positive), by grasp.
    pub(crate) turned: std::collections::BTreeMap<String, f64>,
    /// Where the tool held each handle when the robot first turned it open (world).
    pub(crate) closed_at: std::collections::BTreeMap<String, DVec3>,
    /// Entity pairs in real contact after the last step.
    contacts_now: Vec<(usize, usize)>,
    gripper: Option<usize>,
    robot_entity: Option<usize>,
    /// Whether the held object slipped or was lost (a failure no other motion undoes).
    pub(crate) grasp_failed: bool,
    /// Whether the step under way (after the last, the last one) turns or slides an
    /// articulation: such steps have their own substeps.
    articulating: bool,
}

impl<'a> Runner<'a> {
    /// A new run in `scene`.
    pub fn new(scene: &'a Scene, options: SimOptions) -> Result<Runner<'a>, SimError> {
        let world = World::new(scene)?;
        let q = scene.robot_config.home.clone();
        let sample_every = ((1.0 / world.dt) / options.sample_hz).round().max(1.0) as u64;
        let (body_handles, bodies) = super::record::body_geometry(&world);
        let art_states = (0..world.articulations.len())
            .map(|i| {
                let a = &world.articulations[i];
                articulation_state(
                    world.articulation_position(i),
                    a.closed_max,
                    a.open_min,
                    None,
                )
            })
            .collect();
        let mut r = Runner {
            scene,
            world,
            q,
            held: None,
            options,
            recorder: ContactRecorder::default(),
            art_states,
            samples: Vec::new(),
            sample_every,
            sampled_at: 0,
            body_handles,
            bodies,
            step_slip: 0.0,
            step_label: String::new(),
            turned: Default::default(),
            closed_at: Default::default(),
            contacts_now: Vec::new(),
            gripper: None,
            robot_entity: None,
            grasp_failed: false,
            articulating: false,
        };
        r.gripper = r.world.entity("gripper");
        r.robot_entity = r.world.entity("robot");
        r.observe();
        Ok(r)
    }

    /// The world of this run.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Records contact state and samples at the current instant.
    fn observe(&mut self) {
        let w = &self.world;
        let t = w.time();
        let previous = std::mem::replace(&mut self.contacts_now, w.contacts());
        let states: Vec<&'static str> = (0..w.articulations.len())
            .map(|i| {
                let a = &w.articulations[i];
                articulation_state(
                    w.articulation_position(i),
                    a.closed_max,
                    a.open_min,
                    Some(self.art_states[i]),
                )
            })
            .collect();
        // Unchanged since the last step: the state goes on (no names to build).
        let same = previous == self.contacts_now && states == self.art_states;
        if !(same && self.recorder.extend(t)) {
            self.art_states = states;
            self.record_state(t);
        }
        let w = &self.world;
        if w.steps / self.sample_every != self.sampled_at {
            self.sampled_at = w.steps / self.sample_every;
            self.samples.push(Sample {
                time: t,
                joints: w.arm_positions(),
                finger: w.finger_position(),
                tool: Pose::from_dpose(&w.tool_pose()),
                bodies: self
                    .body_handles
                    .iter()
                    .map(|b| Pose::from_dpose(&w.body_pose(*b)))
                    .collect(),
                articulations: (0..w.articulations.len())
                    .map(|i| w.articulation_position(i))
                    .collect(),
            });
        }
    }

    /// Records the contact state of now (contacts and articulation states), by name.
    fn record_state(&mut self, t: f64) {
        let w = &self.world;
        let mut contacts: Vec<String> = self
            .contacts_now
            .iter()
            .copied()
            .map(|(a, b)| pair_name(&w.entities[a], &w.entities[b]))
            .collect();
        contacts.sort();
        contacts.dedup();
        let articulations = w
            .articulations
            .iter()
            .zip(&self.art_states)
            .map(|(a, s)| (a.name.clone(), s.to_string()))
            .collect();
        self.recorder.record(
            t,
            ContactState {
                contacts,
                articulations,
            },
        );
    }

    /// One physics step with the grasp watched.
    pub(crate) fn step(&mut self) -> Result<(), StepError> {
        self.step_span(1)
    }

    /// Whether the robot holds nothing and touches nothing.
    fn free(&self) -> bool {
        let robot = |e: usize| Some(e) == self.gripper || Some(e) == self.robot_entity;
        self.held.is_none() && !self.contacts_now.iter().any(|&(a, b)| robot(a) || robot(b))
    }

    /// How many of the `left` time steps still to go the next step takes: `span` while the
    /// robot is free and they fit, else one.
    fn next_span(&self, span: usize, left: usize) -> usize {
        if span > 1 && span <= left && self.free() {
            span
        } else {
            1
        }
    }

    /// One physics step `span` time steps long (free motion only; else one time step), with
    /// the grasp watched. While the robot holds nothing and touches nothing, the step is taken
    /// in one substep: free motion needs no more.
    fn step_span(&mut self, span: u64) -> Result<(), StepError> {
        let free = self.free();
        let physics = &self.scene.config.physics;
        let (substeps, passes) = if free {
            (1, 1)
        } else if self.articulating {
            (
                physics
                    .articulation_substeps
                    .unwrap_or(physics.solver_iterations),
                physics.articulation_passes,
            )
        } else {
            (physics.solver_iterations, 1)
        };
        self.world.set_solver(substeps, passes);
        self.world.step_span(if free { span } else { 1 })?;
        self.observe();
        if let Some(h) = &mut self.held {
            let t = self.world.time();
            let tool = self.world.tool_pose();
            let obj = self.world.body_pose(h.body);
            let p = tool.inverse_transform_point(obj * h.point);
            let slip = grasp_slip(p - h.point_in_tool);
            self.step_slip = self.step_slip.max(slip);
            let touching = self.gripper.is_some_and(|g| {
                let p = (g.min(h.entity), g.max(h.entity));
                self.contacts_now.contains(&p)
            });
            if touching {
                h.last_touch = t;
            }
            let name = h.name.clone();
            if slip > self.options.slip_limit {
                self.grasp_failed = true;
                return fail(format!(
                    "{name} slipped {:.1} mm in the gripper at t = {t:.2} s (limit {:.1} mm)",
                    slip * 1000.0,
                    self.options.slip_limit * 1000.0
                ));
            }
            if t - h.last_touch > 0.1 {
                self.grasp_failed = true;
                return fail(format!(
                    "the gripper lost its grasp of {name} at t = {t:.2} s"
                ));
            }
        }
        Ok(())
    }

    /// Opens the gripper and holds still until the fingers stand [`LET_GO_OPENING`] further
    /// apart than they held, or fully open (at most 0.4 s).
    pub(crate) fn let_go(&mut self) -> Result<(), StepError> {
        self.world.set_gripper(false);
        let held_at = self.world.finger_position();
        let open = self.world.finger_range.1 - 0.001;
        self.hold_until(0.4, |w, waited| {
            let f = w.finger_position();
            waited >= 0.05 && (f >= open || f - held_at >= LET_GO_OPENING)
        })?;
        Ok(())
    }

    /// Holds the current targets, step by step, until `done` (given the world and the time
    /// waited so far) says so or `seconds` have passed; returns whether `done` ended it.
    pub(crate) fn hold_until(
        &mut self,
        seconds: f64,
        mut done: impl FnMut(&World, f64) -> bool,
    ) -> Result<bool, StepError> {
        let q = self.q.clone();
        self.world.set_arm_targets(&q, None);
        let dt = self.world.dt;
        let mut waited = 0.0;
        while waited < seconds {
            self.step()?;
            waited += dt;
            if done(&self.world, waited) {
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Holds the current targets for `seconds`.
    pub(crate) fn wait(&mut self, seconds: f64) -> Result<(), StepError> {
        let q = self.q.clone();
        self.world.set_arm_targets(&q, None);
        let n = (seconds / self.world.dt).ceil() as usize;
        let mut k = 0;
        while k < n {
            // Standing free, FREE_SPAN time steps at once.
            let span = self.next_span(FREE_SPAN, n - k);
            self.step_span(span as u64)?;
            k += span;
        }
        Ok(())
    }

    /// Plans joint positions along a tool path (IK per step, warm-started), failing with the
    /// unreachable pose named.
    pub(crate) fn plan(&self, path: &ToolPath, duration: f64) -> Result<Vec<Vec<f64>>, StepError> {
        self.plan_from(&self.q, path, duration)
    }

    /// Plans a tool path starting from arm joints `start`. A path that needs a joint faster
    /// than [`MAX_JOINT_SPEED`] is slowed down; one that needs more than four times that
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
    fn plan_diagnosed(
        &self,
        start: &[f64],
        path: &ToolPath,
        duration: f64,
        diagnose: bool,
    ) -> Result<Vec<Vec<f64>>, StepError> {
        let (plan, peak, joint, at) = self.plan_timed(start, path, duration, diagnose)?;
        if peak <= MAX_JOINT_SPEED {
            return Ok(plan);
        }
        let jump = |peak: f64, joint: usize, at: f64| {
            let name = &self.world.chain.joints[joint].name;
            fail(format!(
                "tool pose {} needs a jump between arm configurations ({name} would turn at {peak:.1} rad/s)",
                Pose::from_dpose(&path.at(at))
            ))
        };
        if peak > 4.0 * MAX_JOINT_SPEED {
            return jump(peak, joint, at);
        }
        let (plan, peak, joint, at) = self.plan_timed(
            start,
            path,
            duration * peak / MAX_JOINT_SPEED * 1.05,
            diagnose,
        )?;
        // Slowed down, a path that still needs a fast joint flips the arm over (a wrist
        // crossing its singularity), however slowly it is run.
        if peak > 4.0 * MAX_JOINT_SPEED {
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
            if max_joint_delta(&q, prev) / self.world.dt > 2.0 * MAX_JOINT_SPEED {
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
    fn plan_timed(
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
            if !chain.ik_iterate(&pose, &mut q, 60) {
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
    fn plan_miss(&self, pose: &Iso3, q: &[f64]) -> String {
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

    /// Follows planned joint positions with velocity feed-forward; stops early when `stop`
    /// says so (returns whether it stopped).
    pub(crate) fn follow(
        &mut self,
        plan: &[Vec<f64>],
        stop: &dyn Fn(&World) -> bool,
    ) -> Result<bool, StepError> {
        self.follow_spanned(plan, stop, 1)
    }

    /// Follows a move through free space (away from what it will touch): while the robot
    /// holds and touches nothing, [`FREE_SPAN`] samples at a time in one step that long.
    pub(crate) fn follow_free(&mut self, plan: &[Vec<f64>]) -> Result<(), StepError> {
        self.follow_spanned(plan, &|_| false, FREE_SPAN).map(|_| ())
    }

    fn follow_spanned(
        &mut self,
        plan: &[Vec<f64>],
        stop: &dyn Fn(&World) -> bool,
        free_span: usize,
    ) -> Result<bool, StepError> {
        let dt = self.world.dt;
        let mut k = 0;
        // Steps until the next look for room for a far step, after one that found none.
        let mut crowded = 0;
        while k < plan.len() {
            let mut span = self.next_span(free_span, plan.len() - k);
            if span > 1 && plan.len() - k >= FAR_SPAN {
                if crowded > 0 {
                    crowded -= 1;
                } else if self.far_from_all(&self.q, &plan[k..k + FAR_SPAN]) {
                    span = FAR_SPAN;
                } else {
                    crowded = 3;
                }
            }
            let q = &plan[k + span - 1];
            k += span;
            let qd: Vec<f64> = q
                .iter()
                .zip(&self.q)
                .map(|(a, b)| (a - b) / (dt * span as f64))
                .collect();
            self.world.set_arm_targets(q, Some(&qd));
            self.q = q.clone();
            self.step_span(span as u64)?;
            if stop(&self.world) {
                // Hold where the arm is now.
                self.q = self.world.arm_positions();
                let q = self.q.clone();
                self.world.set_arm_targets(&q, None);
                return Ok(true);
            }
        }
        self.world.set_arm_targets(&self.q.clone(), None);
        Ok(false)
    }

    /// Whether the arm, moving from joints `from` through `next` in one step, keeps
    /// [`FAR_CLEARANCE`] from every collider halfway and at the end, and no joint moves more
    /// than [`FAR_JOINT_STEP`].
    fn far_from_all(&self, from: &[f64], next: &[Vec<f64>]) -> bool {
        let (Some(mid), Some(end)) = (next.get(next.len() / 2), next.last()) else {
            return false;
        };
        if max_joint_delta(from, end) > FAR_JOINT_STEP || !self.world.objects_asleep() {
            return false;
        }
        let clear = self.world.clearance(&[], None, FAR_CLEARANCE);
        clear.hit(end).is_none() && clear.hit(mid).is_none()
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

    /// Plans `path` at `speed`; where the arm cannot follow it from its posture, it first
    /// changes posture with the tool held still (that motion is carried out), where another
    /// posture can.
    fn plan_or_reconfigure(
        &mut self,
        path: &ToolPath,
        speed: f64,
    ) -> Result<Vec<Vec<f64>>, StepError> {
        let duration = Self::path_duration(path, speed);
        match self.plan(path, duration) {
            Ok(p) => Ok(p),
            Err(e) => match self.reconfigure_for(path) {
                Some(motion) => {
                    self.follow(&motion, &|_| false)?;
                    self.plan(path, duration)
                }
                None => Err(e),
            },
        }
    }

    /// Moves the tool along a path at the given speed; returns whether `stop` ended it. When
    /// the arm cannot follow the path from its posture, it first changes posture with the tool
    /// held still, where another posture can.
    pub(crate) fn move_along(
        &mut self,
        path: ToolPath,
        speed: f64,
        stop: &dyn Fn(&World) -> bool,
    ) -> Result<bool, StepError> {
        let plan = self.plan_or_reconfigure(&path, speed)?;
        let stopped = self.follow(&plan, stop)?;
        self.wait(0.1)?;
        Ok(stopped)
    }

    /// Moves the tool along a path while it holds a handle, yielding to where the handle
    /// really goes by up to [`COMPLIANCE`]: the target follows the handle's drift in the
    /// gripper, so that a hinge estimated a few millimetres off does not pull the handle out of
    /// the fingers, while a wrong one still does.
    pub(crate) fn move_compliant(&mut self, path: ToolPath, speed: f64) -> Result<(), StepError> {
        let plan = self.plan_or_reconfigure(&path, speed)?;
        let dt = self.world.dt;
        let n = plan.len();
        // The handle's drift in the gripper since the move began (world frame).
        let drift =
            |w: &World, h: &Held| w.body_pose(h.body) * h.point - w.tool_pose() * h.point_in_tool;
        let drift0 = self.held.as_ref().map(|h| drift(&self.world, h));
        let mut offset = DVec3::ZERO;
        for (k, planned) in plan.iter().enumerate() {
            // Where the handle goes elsewhere than the tool, the tool's target follows it
            // (in proportion, smoothed, bounded): a wrist that gives way to the handle's pull.
            if let (Some(h), Some(d0)) = (&self.held, drift0) {
                let mut want = (drift(&self.world, h) - d0) * COMPLIANCE_GAIN;
                if want.length() > COMPLIANCE {
                    want = want.normalize() * COMPLIANCE;
                }
                offset += (want - offset) * COMPLIANCE_SMOOTHING;
            }
            let pose = path.at(min_jerk((k + 1) as f64 / n as f64));
            let target = Iso3::from_parts(pose.translation + offset, pose.rotation);
            let mut q = planned.clone();
            if !self.world.chain.ik_iterate(&target, &mut q, 20) {
                q = planned.clone();
            }
            let qd: Vec<f64> = q.iter().zip(&self.q).map(|(a, b)| (a - b) / dt).collect();
            self.world.set_arm_targets(&q, Some(&qd));
            self.q = q;
            self.step()?;
        }
        self.world.set_arm_targets(&self.q.clone(), None);
        self.wait(0.1)
    }

    /// Runs the whole task.
    pub fn run(mut self, task: &TaskModel) -> Result<SimRun, SimError> {
        super::skills::check_task(self.scene, task)?;
        self.wait(0.2).map_err(|e| match e {
            StepError::Error(e) => e,
            StepError::Failed(f) => SimError::Setup(format!("the scene does not settle: {}", f.0)),
        })?;
        let mut outcomes = Vec::new();
        let mut failure = None;
        for (i, step) in task.steps.iter().enumerate() {
            let start = self.world.time();
            self.step_slip = 0.0;
            self.step_label = format!("step {i} ({})", step.action.name());
            self.articulating = step.action.opening_sign() != 0.0;
            let res = super::skills::run_step(&mut self, step, &task.steps[i + 1..]);
            let end = self.world.time();
            let (ok, message) = match res {
                Ok(m) => (true, m),
                Err(StepError::Failed(f)) => (false, f.0),
                Err(StepError::Error(e)) => return Err(e),
            };
            outcomes.push(StepOutcome {
                index: i,
                action: step.action,
                object: step.object.clone(),
                ok,
                message: message.clone(),
                start,
                end,
                max_slip_mm: self.step_slip * 1000.0,
            });
            if !ok {
                // The target asked for, where the step has one: what the user would change.
                let asked = step
                    .target
                    .as_ref()
                    .map(|t| format!(" (the step's target: {t})"))
                    .unwrap_or_default();
                failure = Some(format!("{}: {message}{asked}", self.step_label));
                break;
            }
        }
        if failure.is_none() {
            // Let things come to rest so the final state is a state.
            if let Err(e) = self.wait(0.3) {
                match e {
                    StepError::Error(e) => return Err(e),
                    StepError::Failed(f) => failure = Some(f.0),
                }
            }
        }
        let debounce_s = self
            .options
            .debounce_s
            .unwrap_or(self.scene.config.physics.debounce_s);
        let w = &self.world;
        let final_object_poses = w
            .objects
            .iter()
            .map(|o| (o.name.clone(), Pose::from_dpose(&w.body_pose(o.body))))
            .collect();
        let final_articulations = (0..w.articulations.len())
            .map(|i| (w.articulations[i].name.clone(), w.articulation_position(i)))
            .collect();
        Ok(SimRun {
            task: task.name.clone(),
            scene: self.scene.config.name.clone(),
            dt: w.dt,
            steps: w.steps,
            success: failure.is_none(),
            failure,
            outcomes,
            joint_names: w.chain.joints.iter().map(|j| j.name.clone()).collect(),
            articulations: w.articulations.iter().map(|a| a.name.clone()).collect(),
            bodies: self.bodies,
            samples: self.samples,
            contact_events: self.recorder.events().to_vec(),
            contact_states: debounce(self.recorder.spans(), debounce_s),
            final_object_poses,
            final_articulations,
        })
    }
}

/// Runs `task` in `scene` and returns what happened.
pub fn simulate(scene: &Scene, task: &TaskModel, options: SimOptions) -> Result<SimRun, SimError> {
    Runner::new(scene, options)?.run(task)
}

#[cfg(test)]
mod tests {
    use super::grasp_slip;
    use rapier3d::glamx::DVec3;

    #[test]
    fn sliding_deeper_into_the_grasp_is_no_slip_and_every_other_way_is() {
        // Towards the palm (against the approach, tool -z): held all the same.
        assert_eq!(grasp_slip(DVec3::new(0.0, 0.0, -0.004)), 0.0);
        // Towards the fingertips, out of the grasp: all of it.
        assert!((grasp_slip(DVec3::new(0.0, 0.0, 0.004)) - 0.004).abs() < 1e-15);
        // Across the fingers and along them, a 3-4-5 triangle; the part towards the palm
        // leaves it.
        assert!((grasp_slip(DVec3::new(0.003, 0.004, -0.01)) - 0.005).abs() < 1e-15);
    }
}
