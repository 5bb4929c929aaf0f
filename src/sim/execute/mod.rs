//! Running a task model in a scene: the [`Runner`] steps the world under the skills' control,
//! watches the grasp (slip, loss) and the state (divergence), samples trajectories, records
//! contact states, and produces the [`SimRun`] artifact.

use super::contacts::{articulation_state, debounce, pair_name, ContactRecorder, ContactState};
use super::world::World;
use super::SimError;
use crate::geom::{Iso3, Pose};
use crate::plan::{max_joint_delta, min_jerk, ToolPath};
use crate::scene::Scene;
use crate::task::TaskModel;
use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::glamx::DVec3;
mod planning;

pub use super::run::*;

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

/// How far (rad) a turn goes before its hinge is fitted to where the handle went: an arc
/// this long places the circle's centre well.
pub(crate) const FEEL_ANGLE: f64 = 15.0 * std::f64::consts::PI / 180.0;

/// The most (rad) a felt hinge's axis may lie from the given one: farther is not this hinge.
const FELT_AXIS_MAX: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The most (m, RMS) the handle's path may lie off the felt hinge's circle.
const FELT_RMS: f64 = 0.002;

/// A turn's feel of its hinge: where the held grasp point went, and the hinge fitted to it.
#[derive(Clone, Debug, Default)]
pub(crate) struct Feeling {
    /// The farthest (m) the felt hinge's line may lie from the given one's (`skills.feel_hinge`):
    /// farther, the given hinge is wrong, not an estimate's error.
    pub max_off: f64,
    /// The grasp point's world positions, one per physics step.
    trace: Vec<crate::demo::PathPoint>,
    /// Whether the fit was tried.
    tried: bool,
    /// The felt hinge (axis, point; world), the axis pointing as the given one.
    pub felt: Option<(DVec3, DVec3)>,
}

impl Feeling {
    /// A feel of a hinge that trusts what it feels within `max_off` (m) of the given hinge.
    pub fn within(max_off: f64) -> Feeling {
        Feeling {
            max_off,
            ..Default::default()
        }
    }
}

/// The hinge a held handle turned about, from where its grasp point went (`trace`): what a
/// compliant wrist feels from its own path. The axis points as `axis` does; `None` where the
/// path is no circle about an axis near the given hinge (`axis` through `point`; its line
/// within `max_off`).
fn felt_hinge(
    trace: &[crate::demo::PathPoint],
    axis: DVec3,
    point: DVec3,
    max_off: f64,
) -> Option<(DVec3, DVec3)> {
    use crate::task::articulation::{fit_revolute, FitParams};
    let fit = fit_revolute(trace, &FitParams::default()).ok()?;
    let mut a = DVec3::from_array(fit.axis).normalize();
    if a.dot(axis) < 0.0 {
        a = -a;
    }
    let p = DVec3::from_array(fit.point);
    let sound = a.angle_between(axis) <= FELT_AXIS_MAX
        && fit.residuals.rms <= FELT_RMS
        && fit.angle_span >= FEEL_ANGLE / 2.0
        && crate::geom::radial(p, point, axis).length() <= max_off;
    sound.then_some((a, p))
}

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
    /// The hinge each handle was felt to turn about (axis, point; world), by grasp.
    pub(crate) felt_hinges: std::collections::BTreeMap<String, (DVec3, DVec3)>,
    /// What a turn asks a compliant move to feel of its hinge, while it asks.
    pub(crate) feel: Option<Feeling>,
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
    /// How the skills move this robot (its robot file's `[skills]`).
    pub(crate) fn params(&self) -> &crate::robot::SkillParams {
        &self.scene.robot_config.skills
    }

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
            felt_hinges: Default::default(),
            feel: None,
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
    /// the fingers, while a wrong one still does. Where a turn asks to feel its hinge
    /// ([`Runner::feel`]), the rest of an arc goes about the hinge fitted to where the handle
    /// went in its first [`FEEL_ANGLE`].
    pub(crate) fn move_compliant(&mut self, path: ToolPath, speed: f64) -> Result<(), StepError> {
        let plan = self.plan_or_reconfigure(&path, speed)?;
        let mut path = path;
        // Where along the move (its min-jerk fraction) `path` begins: 0 until it is felt.
        let mut begun = 0.0;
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
            let s = min_jerk((k + 1) as f64 / n as f64);
            // How far along `path` (0 to 1) the move is now.
            let along = (s - begun) / (1.0 - begun);
            let pose = path.at(along);
            let target = Iso3::from_parts(pose.translation + offset, pose.rotation);
            // Off the planned path once it is felt: from the last posture.
            let mut q = if begun > 0.0 {
                self.q.clone()
            } else {
                planned.clone()
            };
            if !self.world.chain.ik_iterate(&target, &mut q, 20) {
                q = planned.clone();
            }
            let qd: Vec<f64> = q.iter().zip(&self.q).map(|(a, b)| (a - b) / dt).collect();
            self.world.set_arm_targets(&q, Some(&qd));
            self.q = q;
            self.step()?;
            if let Some(felt) = self.feel_step(&path, along) {
                let (ToolPath::Arc { angle, .. }, Some(h)) = (&path, &self.held) else {
                    continue;
                };
                // The rest of the arc about the felt hinge, from where the tool holds the
                // handle as it took it; the target moves there as the compliance lets it.
                let handle = self.world.body_pose(h.body) * h.point;
                let from =
                    Iso3::from_parts(handle - pose.rotation * h.point_in_tool, pose.rotation);
                offset = pose.translation + offset - from.translation;
                path = ToolPath::Arc {
                    from,
                    point: felt.1,
                    axis: felt.0,
                    angle: angle * (1.0 - along),
                };
                begun = s;
            }
        }
        self.world.set_arm_targets(&self.q.clone(), None);
        self.wait(0.1)
    }

    /// Records where the held grasp point is while a turn feels its hinge, and fits the hinge
    /// once an arc `path` has gone [`FEEL_ANGLE`] (at fraction `s`): the felt hinge, where
    /// it was fitted now.
    fn feel_step(&mut self, path: &ToolPath, s: f64) -> Option<(DVec3, DVec3)> {
        let (feel, h) = (self.feel.as_mut()?, self.held.as_ref()?);
        if feel.tried {
            // Fitted once: the path after it is not needed.
            return None;
        }
        feel.trace.push(crate::demo::PathPoint {
            t_ns: (self.world.time() * 1e9).round() as i64,
            position: (self.world.body_pose(h.body) * h.point).to_array(),
        });
        let ToolPath::Arc {
            axis, point, angle, ..
        } = path
        else {
            return None;
        };
        if (s * angle).abs() < FEEL_ANGLE {
            return None;
        }
        feel.tried = true;
        feel.felt = felt_hinge(&feel.trace, *axis, *point, feel.max_off);
        feel.felt
    }

    /// Lets the scene settle before the first step; a scene that does not is a bad setup.
    pub(crate) fn settle(&mut self) -> Result<(), SimError> {
        self.wait(0.2).map_err(|e| match e {
            StepError::Error(e) => e,
            StepError::Failed(f) => SimError::Setup(format!("the scene does not settle: {}", f.0)),
        })
    }

    /// Starts step `i` of a task: its label, the slip watch, whether it articulates.
    pub(crate) fn begin_step(&mut self, i: usize, step: &crate::task::Step) {
        self.step_slip = 0.0;
        self.step_label = format!("step {i} ({})", step.action.name());
        self.articulating = step.action.opening_sign() != 0.0;
    }

    /// The run this runner has recorded, with the steps' outcomes and the failure that ended
    /// it, if any.
    pub(crate) fn into_run(
        self,
        task: &TaskModel,
        outcomes: Vec<StepOutcome>,
        failure: Option<String>,
    ) -> SimRun {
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
        SimRun {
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
        }
    }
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
