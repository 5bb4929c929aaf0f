//! The physics world of one run: built from a [`Scene`] (robot and URDF objects as rapier
//! multibodies, primitive objects as rigid bodies), stepped, and queried for joint positions,
//! poses and contacts.

use super::SimError;
use crate::geom::Iso3;
use crate::geom::{to_f32, to_f64};
use crate::plan::collide::Obstacle;
use crate::robot::{Chain, UrdfModel};
use crate::scene::Scene;
use rapier3d::dynamics::CoefficientCombineRule;
use rapier3d::dynamics::{
    JointAxesMask, JointAxis, MotorModel, MultibodyDofCoupling, MultibodyJointHandle,
    RigidBodyBuilder, RigidBodyHandle, RigidBodyType,
};
use rapier3d::geometry::{ColliderBuilder, ColliderHandle, SharedShape};
use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::pipeline::PhysicsWorld;
use rapier3d_urdf::{urdf_rs, UrdfCollider, UrdfLoaderOptions, UrdfMultibodyOptions, UrdfRobot};
use std::collections::HashMap;

mod urdf;

use urdf::*;

mod clearance;

pub use clearance::*;

/// How near (rad or m) an arm joint must stand to one of its limits at the start of a step
/// for the simulation to watch that limit in the step: farther than any planned motion moves a
/// joint in one step (a slowed-down plan may run a joint at 10 rad/s, 0.17 rad in a two-step
/// span). Within it the limit also caps the motor's velocity target, as rapier does.
pub const LIMIT_WATCH: f32 = 0.3;

/// Stiffness of the arm's joint motors (acceleration-based).
pub const ARM_STIFFNESS: f32 = 1.0e4;
/// Damping of the arm's joint motors.
pub const ARM_DAMPING: f32 = 200.0;
/// Stiffness of the finger motor (force-based; the grip force caps it).
pub const FINGER_STIFFNESS: f32 = 3000.0;
/// Damping of the finger motor.
pub const FINGER_DAMPING: f32 = 60.0;

/// A moving joint of a multibody.
#[derive(Clone, Copy, Debug)]
pub struct JointRef {
    /// The multibody joint.
    pub handle: MultibodyJointHandle,
    /// Its free axis.
    pub axis: JointAxis,
}

/// A loaded URDF object or robot: its link bodies and joints.
#[derive(Clone, Debug, Default)]
pub struct Articulated {
    /// Body of each URDF link that has one, by link name.
    pub bodies: HashMap<String, RigidBodyHandle>,
    /// Moving joints, by URDF joint name.
    pub joints: HashMap<String, JointRef>,
}

/// An object of the world.
#[derive(Clone, Debug)]
pub struct WorldObject {
    /// Its name.
    pub name: String,
    /// Its root body.
    pub body: RigidBodyHandle,
    /// Links and joints (URDF objects).
    pub articulated: Articulated,
}

/// An articulation with discrete states.
#[derive(Clone, Debug)]
pub struct WorldArticulation {
    /// Its name.
    pub name: String,
    /// Its joint.
    pub joint: JointRef,
    /// Closed at or below this position (rad or m).
    pub closed_max: f64,
    /// Open at or above this position.
    pub open_min: f64,
}

/// What the motors were told for one physics step (what `lfo sim --joints` writes).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MotorCommand {
    /// The time step at which the physics step starts.
    pub step: u64,
    /// Time steps the physics step spans.
    pub span: u64,
    /// Solver substeps of the step.
    pub substeps: usize,
    /// Solver passes in each substep.
    pub passes: usize,
    /// Target positions of the arm's joints (rad or m), in chain order.
    pub q: Vec<f64>,
    /// Target velocities of the arm's joints.
    pub qd: Vec<f64>,
    /// Target position of the driven finger joint (m).
    pub finger: f64,
    /// The most force the finger motor gives (N).
    pub finger_force: f64,
}

/// The physics world of one run.
pub struct World {
    /// rapier's world.
    pub phys: PhysicsWorld,
    /// Time step (s).
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Entity names; contact pairs refer to them by index.
    pub entities: Vec<String>,
    /// Entity of each collider.
    pub collider_entity: HashMap<ColliderHandle, usize>,
    /// The robot's links and joints.
    pub robot: Articulated,
    /// The arm's joints, in chain order.
    pub arm: Vec<JointRef>,
    /// The driven finger joint.
    pub finger: JointRef,
    /// Finger joint limits (closed, open).
    pub finger_range: (f64, f64),
    /// Body carrying the tool frame and the tool frame's pose in it.
    pub tool: (RigidBodyHandle, Iso3),
    /// The direction in which the fingers close, in the tool frame (unit).
    pub closing_axis: DVec3,
    /// Objects, in scene order.
    pub objects: Vec<WorldObject>,
    /// Articulations, in scene order.
    pub articulations: Vec<WorldArticulation>,
    /// The arm's kinematic chain.
    pub chain: Chain,
    /// Grip force (N).
    pub grip_force: f64,
    /// Bodies of the finger links (the driven finger and its mimic followers).
    pub fingers: Vec<RigidBodyHandle>,
    /// The robot's collision geometry, for checking configurations before moving.
    pub geometry: crate::plan::collide::ArmGeometry,
    /// The links whose contacts count as the gripper's.
    pub gripper_links: Vec<String>,
    /// The motor commands of every physics step since recording began, where it did.
    pub commands: Option<Vec<MotorCommand>>,
    gripper_closed: bool,
}

/// How near (m) the arm's links other than the gripper's may come to what it carries.
pub const SELF_CLEARANCE: f64 = 0.003;

/// Whether a contact pair is a real contact: solver contacts this step with an impulse above
/// zero (points kept from earlier steps and near misses inside the prediction distance do not
/// count).
pub fn real_contact(pair: &rapier3d::geometry::ContactPair) -> bool {
    pair.has_any_active_contact() && pair.total_impulse_magnitude() > 0.0
}

fn entity_index(entities: &mut Vec<String>, name: &str) -> usize {
    match entities.iter().position(|e| e == name) {
        Some(i) => i,
        None => {
            entities.push(name.to_string());
            entities.len() - 1
        }
    }
}

impl World {
    /// Builds the world of a new run from a scene.
    pub fn new(scene: &Scene) -> Result<World, SimError> {
        let cfg = &scene.config;
        let rc = &scene.robot_config;
        let mut phys = PhysicsWorld::default();
        let g = cfg.physics.gravity;
        phys.gravity = rapier3d::math::Vector::new(g[0] as f32, g[1] as f32, g[2] as f32);
        let dt = 1.0 / cfg.physics.rate_hz;
        phys.integration_parameters.dt = dt as f32;
        phys.integration_parameters.num_solver_iterations = cfg.physics.solver_iterations;
        phys.integration_parameters.contact_recycling = false;

        let mut entities = vec!["gripper".to_string(), "robot".to_string()];
        let mut collider_entity = HashMap::new();
        let gripper_links = rc.gripper_links.clone();
        let pad_friction = rc.pad_friction;
        let robot = insert_urdf(
            &mut phys,
            &scene.robot,
            Placement {
                base: rc.base.to_dpose(),
                fixed_root: true,
                gravity: false,
                merge_fixed: true,
            },
            |link, _| {
                if gripper_links.iter().any(|l| l == link) {
                    ("gripper".into(), pad_friction)
                } else {
                    ("robot".into(), 0.5)
                }
            },
            &mut entities,
            &mut collider_entity,
        );
        let mut chain = scene.chain();
        chain.rest = Some(rc.home.clone());
        let mut arm = Vec::new();
        for j in &chain.joints {
            arm.push(*robot.joints.get(&j.name).ok_or_else(|| {
                SimError::Setup(format!("arm joint '{}' has no multibody joint", j.name))
            })?);
        }
        let finger = *robot.joints.get(&rc.finger_joint).ok_or_else(|| {
            SimError::Setup(format!(
                "finger joint '{}' has no multibody joint",
                rc.finger_joint
            ))
        })?;
        let fj_index = scene.robot.joint_index(&rc.finger_joint).unwrap_or(0);
        let fj = &scene.robot.robot.joints[fj_index];
        let finger_range = crate::scene::finger_range(rc, fj);
        let fingers: Vec<RigidBodyHandle> = scene
            .robot
            .robot
            .joints
            .iter()
            .filter(|j| {
                j.name == rc.finger_joint
                    || j.mimic.as_ref().is_some_and(|m| m.joint == rc.finger_joint)
            })
            .filter_map(|j| robot.bodies.get(&j.child.link).copied())
            .collect();

        // A link's frame rides on its nearest ancestor link that has a body.
        let on_body = |link: &str| -> Option<(RigidBodyHandle, Iso3)> {
            let mut link = link.to_string();
            let mut offset = Iso3::IDENTITY;
            loop {
                if let Some(b) = robot.bodies.get(&link) {
                    return Some((*b, offset));
                }
                let ji = scene
                    .robot
                    .robot
                    .joints
                    .iter()
                    .position(|j| j.child.link == link)?;
                offset = scene.robot.joint_frame(ji).0 * offset;
                link = scene.robot.robot.joints[ji].parent.link.clone();
            }
        };
        let (tool_body, offset) = on_body(&rc.tool_link).ok_or_else(|| {
            SimError::Setup(format!(
                "tool link '{}' is not attached to a body",
                rc.tool_link
            ))
        })?;
        // Where the finger joint's frame rides; its axis is put in the tool frame once the
        // world stands.
        let finger_frame = on_body(&fj.parent.link);

        let arm_names: Vec<String> = chain.joints.iter().map(|j| j.name.clone()).collect();
        let geometry =
            crate::plan::collide::ArmGeometry::new(&scene.robot, &arm_names, &rc.finger_joint);
        let mut objects = Vec::new();
        for o in &scene.objects {
            let c = &o.config;
            let pose = c.pose.to_dpose();
            if let Some(model) = &o.model {
                let friction = c.friction;
                let name = c.name.clone();
                let art = insert_urdf(
                    &mut phys,
                    model,
                    Placement {
                        base: pose,
                        fixed_root: c.fixed,
                        gravity: true,
                        merge_fixed: false,
                    },
                    |_, col| (col.to_string(), friction),
                    &mut entities,
                    &mut collider_entity,
                );
                let root = *art.bodies.get(model.root()).ok_or_else(|| {
                    SimError::Setup(format!("object '{name}': root link has no body"))
                })?;
                objects.push(WorldObject {
                    name,
                    body: root,
                    articulated: art,
                });
                continue;
            }
            let (shape, local) = if let Some(b) = c.box_size {
                (
                    SharedShape::cuboid(b[0] as f32 / 2.0, b[1] as f32 / 2.0, b[2] as f32 / 2.0),
                    Iso3::IDENTITY,
                )
            } else if let Some(cy) = c.cylinder {
                (
                    SharedShape::cylinder(cy.height as f32 / 2.0, cy.radius as f32),
                    Iso3::from_rotation(DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2)),
                )
            } else {
                (
                    SharedShape::ball(c.sphere.unwrap_or(0.05) as f32),
                    Iso3::IDENTITY,
                )
            };
            let builder = if c.fixed {
                RigidBodyBuilder::fixed()
            } else {
                RigidBodyBuilder::dynamic()
            };
            let body = phys.bodies.insert(builder.pose(to_f32(&pose)).build());
            let mut col = ColliderBuilder::new(shape)
                .position(to_f32(&local))
                .friction(c.friction as f32)
                .friction_combine_rule(CoefficientCombineRule::Average);
            if let Some(m) = c.mass {
                col = col.mass(m as f32);
            }
            let ch = phys
                .colliders
                .insert_with_parent(col.build(), body, &mut phys.bodies);
            collider_entity.insert(ch, entity_index(&mut entities, &c.name));
            objects.push(WorldObject {
                name: c.name.clone(),
                body,
                articulated: Articulated::default(),
            });
        }

        let mut articulations = Vec::new();
        for a in &cfg.articulations {
            let o = objects
                .iter()
                .find(|o| o.name == a.object)
                .ok_or_else(|| SimError::Setup(format!("articulation '{}': no object", a.name)))?;
            let joint = *o.articulated.joints.get(&a.joint).ok_or_else(|| {
                SimError::Setup(format!(
                    "articulation '{}': joint '{}' is fixed",
                    a.name, a.joint
                ))
            })?;
            let scale = if joint.axis == JointAxis::LinX {
                1.0
            } else {
                std::f64::consts::PI / 180.0
            };
            if a.friction > 0.0 {
                if let Some((mb, link)) = phys.multibody_joints.get_mut(joint.handle) {
                    let dof = mb.link(link).map(|l| l.assembly_id());
                    if let Some(d) = dof {
                        if d < mb.frictions_mut().len() {
                            mb.frictions_mut()[d] = a.friction as f32;
                        }
                    }
                }
            }
            articulations.push(WorldArticulation {
                name: a.name.clone(),
                joint,
                closed_max: a.closed_max_deg * scale,
                open_min: a.open_min_deg * scale,
            });
        }

        let mut world = World {
            phys,
            dt,
            steps: 0,
            entities,
            collider_entity,
            robot,
            arm,
            finger,
            finger_range,
            tool: (tool_body, offset),
            closing_axis: DVec3::Y,
            objects,
            articulations,
            chain,
            grip_force: rc.grip_force,
            fingers,
            geometry,
            gripper_links: rc.gripper_links.clone(),
            commands: None,
            gripper_closed: false,
        };
        // The fingers' closing axis in the tool frame (the hand as it stands at the start).
        if let Some((body, on)) = finger_frame {
            let (origin, axis) = scene.robot.joint_frame(fj_index);
            let joint = world.body_pose(body) * on * origin;
            world.closing_axis = (world.tool_pose().rotation.inverse() * (joint.rotation * axis))
                .normalize_or(DVec3::Y);
        }
        world.set_arm_configuration(&rc.home);
        world.set_arm_targets(&rc.home, None);
        world.set_gripper(false);
        Ok(world)
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    fn joint_position(&self, j: &JointRef) -> f64 {
        self.phys
            .multibody_joints
            .get(j.handle)
            .and_then(|(mb, l)| mb.link(l))
            .map(|l| l.joint().coords()[j.axis as usize] as f64)
            .unwrap_or(f64::NAN)
    }

    /// Positions of the arm's joints.
    pub fn arm_positions(&self) -> Vec<f64> {
        self.arm.iter().map(|j| self.joint_position(j)).collect()
    }

    /// Position of the driven finger joint.
    pub fn finger_position(&self) -> f64 {
        self.joint_position(&self.finger)
    }

    /// Position of a named joint of the robot (all moving joints, fingers included).
    pub fn robot_joint_position(&self, name: &str) -> Option<f64> {
        self.robot.joints.get(name).map(|j| self.joint_position(j))
    }

    /// Position of an articulation's joint.
    pub fn articulation_position(&self, i: usize) -> f64 {
        self.joint_position(&self.articulations[i].joint)
    }

    /// Teleports the arm to joint positions (before a run starts).
    pub fn set_arm_configuration(&mut self, q: &[f64]) {
        let Some(first) = self.arm.first().copied() else {
            return;
        };
        let Some((mb, _)) = self.phys.multibody_joints.get(first.handle) else {
            return;
        };
        let mut disp = vec![0.0f32; mb.ndofs()];
        for (j, &target) in self.arm.iter().zip(q) {
            let cur = self.joint_position(j);
            if let Some((mb, l)) = self.phys.multibody_joints.get(j.handle) {
                if let Some(link) = mb.link(l) {
                    disp[link.assembly_id()] = (target - cur) as f32;
                }
            }
        }
        let open = self.finger_range.1;
        let cur = self.finger_position();
        let bodies = &mut self.phys.bodies;
        if let Some((mb, l)) = self.phys.multibody_joints.get_mut(self.finger.handle) {
            if let Some(link) = mb.link(l) {
                disp[link.assembly_id()] = (open - cur) as f32;
            }
            // Mimic followers: apply the same opening.
            for c in mb.couplings().to_vec() {
                if let Some(link) = mb.link(c.link2) {
                    disp[link.assembly_id() + c.dof2] = ((open - cur) * c.coeff as f64) as f32;
                }
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(bodies, false);
            mb.update_rigid_bodies(bodies, true);
        }
    }

    /// Turns each arm joint's limit on where the joint stands within [`LIMIT_WATCH`] of it and
    /// off elsewhere: a limit away from the joint holds nothing, and each one costs the solver a
    /// constraint in every substep.
    fn watch_arm_limits(&mut self) {
        for j in &self.arm {
            let Some((mb, l)) = self.phys.multibody_joints.get_mut(j.handle) else {
                continue;
            };
            let Some(link) = mb.link_mut(l) else {
                continue;
            };
            let i = j.axis as usize;
            let q = link.joint.coords()[i];
            let data = &mut link.joint.data;
            let lim = data.limits[i];
            let near = q - lim.min < LIMIT_WATCH || lim.max - q < LIMIT_WATCH;
            data.limit_axes.set(JointAxesMask::from(j.axis), near);
        }
    }

    /// Sets the arm's motor targets (positions and optional velocity feed-forward).
    pub fn set_arm_targets(&mut self, q: &[f64], qd: Option<&[f64]>) {
        for (i, j) in self.arm.iter().enumerate() {
            if let Some((mb, l)) = self.phys.multibody_joints.get_mut(j.handle) {
                if let Some(link) = mb.link_mut(l) {
                    let v = qd.map(|v| v[i]).unwrap_or(0.0);
                    link.joint
                        .data
                        .set_motor_model(j.axis, MotorModel::AccelerationBased);
                    link.joint.data.set_motor(
                        j.axis,
                        q[i] as f32,
                        v as f32,
                        ARM_STIFFNESS,
                        ARM_DAMPING,
                    );
                }
            }
        }
    }

    /// Closes (with the grip force limit) or opens the fingers.
    pub fn set_gripper(&mut self, close: bool) {
        self.gripper_closed = close;
        let j = self.finger;
        let (lo, hi) = self.finger_range;
        // Aim past the object so the force limit, not the position, sets the grip.
        let target = if close { lo - 0.02 } else { hi };
        let force = self.grip_force as f32;
        if let Some((mb, l)) = self.phys.multibody_joints.get_mut(j.handle) {
            if let Some(link) = mb.link_mut(l) {
                link.joint
                    .data
                    .set_motor_model(j.axis, MotorModel::ForceBased);
                link.joint.data.set_motor(
                    j.axis,
                    target as f32,
                    0.0,
                    FINGER_STIFFNESS,
                    FINGER_DAMPING,
                );
                link.joint.data.set_motor_max_force(j.axis, force);
            }
        }
    }

    /// Bodies of the finger links.
    pub fn finger_bodies(&self) -> &[RigidBodyHandle] {
        &self.fingers
    }

    /// Whether the gripper was last commanded closed.
    pub fn gripper_closed(&self) -> bool {
        self.gripper_closed
    }

    /// A body's pose.
    pub fn body_pose(&self, b: RigidBodyHandle) -> Iso3 {
        self.phys
            .bodies
            .get(b)
            .map(|rb| to_f64(rb.position()))
            .unwrap_or(Iso3::IDENTITY)
    }

    /// The tool frame's pose in the world.
    pub fn tool_pose(&self) -> Iso3 {
        self.body_pose(self.tool.0) * self.tool.1
    }

    /// An object by name.
    pub fn object(&self, name: &str) -> Option<&WorldObject> {
        self.objects.iter().find(|o| o.name == name)
    }

    /// A body of an object: a link (URDF objects) or its root.
    pub fn object_body(&self, object: &str, link: Option<&str>) -> Option<RigidBodyHandle> {
        let o = self.object(object)?;
        match link {
            None => Some(o.body),
            Some(l) => o.articulated.bodies.get(l).copied(),
        }
    }

    /// Index of an entity name.
    pub fn entity(&self, name: &str) -> Option<usize> {
        self.entities.iter().position(|e| e == name)
    }

    /// Entity pairs (sorted indices) in real contact now: solver impulse above zero.
    pub fn contacts(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for pair in self.phys.narrow_phase.contact_pairs() {
            if !real_contact(pair) {
                continue;
            }
            let (Some(&a), Some(&b)) = (
                self.collider_entity.get(&pair.collider1),
                self.collider_entity.get(&pair.collider2),
            ) else {
                continue;
            };
            if a == b {
                continue;
            }
            let p = (a.min(b), a.max(b));
            if !out.contains(&p) {
                out.push(p);
            }
        }
        out.sort_unstable();
        out
    }

    /// Whether every moving body other than the robot's is asleep (at rest).
    pub fn objects_asleep(&self) -> bool {
        self.phys.bodies.iter().all(|(h, rb)| {
            rb.body_type() != RigidBodyType::Dynamic
                || rb.is_sleeping()
                || self.robot.bodies.values().any(|&b| b == h)
        })
    }

    /// Whether two entities are in real contact now.
    pub fn touching(&self, a: usize, b: usize) -> bool {
        let p = (a.min(b), a.max(b));
        self.contacts().contains(&p)
    }

    /// Sets the substeps of the next steps and the solver passes in each (at least one).
    pub fn set_solver(&mut self, substeps: usize, passes: usize) {
        self.phys.integration_parameters.num_solver_iterations = substeps.max(1);
        self.phys.integration_parameters.num_internal_pgs_iterations = passes.max(1);
    }

    /// Advances one step; a non-finite state is an error.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.step_span(1)
    }

    /// Advances `span` time steps in one step of that length; a non-finite state is an error.
    pub fn step_span(&mut self, span: u64) -> Result<(), SimError> {
        let span = span.max(1);
        self.watch_arm_limits();
        if self.commands.is_some() {
            let c = self.motor_command(span);
            if let Some(list) = &mut self.commands {
                list.push(c);
            }
        }
        self.phys.integration_parameters.dt = (self.dt * span as f64) as f32;
        self.phys.step();
        self.phys.integration_parameters.dt = self.dt as f32;
        self.steps += span;
        for (_, rb) in self.phys.bodies.iter() {
            if rb.body_type() != RigidBodyType::Dynamic {
                continue;
            }
            let p = rb.position();
            let v = rb.linvel();
            if !(p.translation.is_finite() && p.rotation.is_finite() && v.is_finite()) {
                return Err(SimError::Diverged {
                    time: self.time(),
                    body: self.body_name(rb),
                });
            }
        }
        Ok(())
    }

    /// The motors' targets and the solver's settings for a physics step `span` time steps long
    /// starting now.
    fn motor_command(&self, span: u64) -> MotorCommand {
        let motor = |j: &JointRef| {
            self.phys
                .multibody_joints
                .get(j.handle)
                .and_then(|(mb, l)| mb.link(l))
                .map(|l| l.joint.data.motors[j.axis as usize])
                .unwrap_or_default()
        };
        let arm: Vec<_> = self.arm.iter().map(motor).collect();
        let finger = motor(&self.finger);
        let p = &self.phys.integration_parameters;
        MotorCommand {
            step: self.steps,
            span,
            substeps: p.num_solver_iterations,
            passes: p.num_internal_pgs_iterations,
            q: arm.iter().map(|m| m.target_pos as f64).collect(),
            qd: arm.iter().map(|m| m.target_vel as f64).collect(),
            finger: finger.target_pos as f64,
            finger_force: finger.max_force as f64,
        }
    }

    fn body_name(&self, rb: &rapier3d::dynamics::RigidBody) -> String {
        for c in rb.colliders() {
            if let Some(e) = self.collider_entity.get(c) {
                return self.entities[*e].clone();
            }
        }
        "a body".into()
    }

    /// The colliders of everything but the robot, where they are now, leaving out the
    /// entities in `ignore`.
    pub fn obstacles(&self, ignore: &[usize]) -> Vec<Obstacle> {
        let robot = [self.entity("robot"), self.entity("gripper")];
        let mut out: Vec<(usize, Iso3, SharedShape)> = self
            .collider_entity
            .iter()
            .filter(|(_, e)| !ignore.contains(e) && !robot.contains(&Some(**e)))
            .filter_map(|(h, e)| {
                let c = self.phys.colliders.get(*h)?;
                Some((*e, to_f64(c.position()), c.shared_shape().clone()))
            })
            .collect();
        // A stable order (the map's is not), so that runs are deterministic.
        out.sort_by(|a, b| {
            a.0.cmp(&b.0).then(
                a.1.translation
                    .to_array()
                    .partial_cmp(&b.1.translation.to_array())
                    .unwrap_or(std::cmp::Ordering::Equal),
            )
        });
        out.into_iter()
            .map(|(e, p, s)| Obstacle::new(p, s, self.entities[e].clone()))
            .collect()
    }

    /// The first robot link within `margin` (m) of an obstacle at arm joints `q` (fingers as
    /// they are now), leaving out the entities in `ignore`.
    pub fn arm_hit(
        &self,
        q: &[f64],
        ignore: &[usize],
        margin: f64,
    ) -> Option<crate::plan::collide::ArmHit> {
        let obstacles = self.obstacles(ignore);
        self.geometry.first_hit(
            &self.chain.base,
            q,
            self.finger_position(),
            &obstacles,
            margin,
            &[],
        )
    }

    /// The first configuration of a planned path (checked every `stride` configurations and
    /// at its end) within `margin` of an obstacle: its index and the hit.
    pub fn path_hit(
        &self,
        plan: &[Vec<f64>],
        ignore: &[usize],
        margin: f64,
        stride: usize,
    ) -> Option<(usize, crate::plan::collide::ArmHit)> {
        self.clearance(ignore, None, margin).path_hit(plan, stride)
    }

    /// The first configuration of a planned path (checked every `stride` configurations and
    /// at its end) where the arm, or the body it carries (held as it is now relative to the
    /// tool), comes within `margin` of an obstacle other than the carried entity.
    pub fn carry_path_hit(
        &self,
        plan: &[Vec<f64>],
        carried: (usize, RigidBodyHandle),
        margin: f64,
        stride: usize,
    ) -> Option<(usize, crate::plan::collide::ArmHit)> {
        self.clearance(&[], Some(carried), margin)
            .path_hit(plan, stride)
    }

    /// A collision check of arm configurations against the scene as it is now, leaving out
    /// `ignore`, with the body `carried` (entity, body) moving with the tool as it is held now
    /// (and left out of the obstacles).
    pub fn clearance(
        &self,
        ignore: &[usize],
        carried: Option<(usize, RigidBodyHandle)>,
        margin: f64,
    ) -> Clearance<'_> {
        let mut left_out = ignore.to_vec();
        left_out.extend(carried.map(|(entity, _)| entity));
        let carried = carried.map(|(entity, body)| {
            let body_in_tool = self.tool_pose().inverse() * self.body_pose(body);
            // The carried body's colliders in its own frame.
            let shapes: Vec<(Iso3, SharedShape)> = self
                .phys
                .bodies
                .get(body)
                .map(|rb| {
                    rb.colliders()
                        .iter()
                        .filter_map(|h| self.phys.colliders.get(*h))
                        .map(|c| {
                            let local = c.position_wrt_parent().copied().unwrap_or_default();
                            (to_f64(&local), c.shared_shape().clone())
                        })
                        .collect()
                })
                .unwrap_or_default();
            (body_in_tool, shapes, self.entities[entity].clone())
        });
        Clearance {
            world: self,
            obstacles: self.obstacles(&left_out),
            finger: self.finger_position(),
            carried,
            margin,
        }
    }

    /// World-space position of an entity's first collider (for reports).
    pub fn entity_position(&self, e: usize) -> Option<DVec3> {
        let (c, _) = self.collider_entity.iter().find(|(_, v)| **v == e)?;
        self.phys
            .colliders
            .get(*c)
            .map(|c| to_f64(c.position()).translation)
    }
}
