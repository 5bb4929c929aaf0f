//! Collision checks of arm configurations before they are commanded: the robot's collision
//! shapes placed by forward kinematics over the whole URDF tree, tested against the scene's
//! colliders where they are now (the door at its current angle, the cup where it stands).
//!
//! The planner uses them to choose among inverse-kinematics solutions and to avoid joint-space
//! moves that sweep the arm through the table or the microwave; the physics still decides what
//! really happens.

use crate::geom::{to_f32, Iso3};
use crate::robot::UrdfModel;
use rapier3d::glamx::{DQuat, DVec3};
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use rapier3d::parry::query;
use rapier3d::prelude::SharedShape;
use rapier3d_urdf::urdf_rs;

/// A collider that a check keeps the arm clear of: its entity's name, with its pose in
/// rapier's precision and its bounding box worked out once.
#[derive(Clone)]
pub struct Obstacle {
    /// Its entity's name.
    pub name: String,
    shape: SharedShape,
    at: rapier3d::math::Pose,
    aabb: Aabb,
}

impl Obstacle {
    /// An obstacle of `shape` at `pose`, of the entity `name`.
    pub fn new(pose: Iso3, shape: SharedShape, name: String) -> Obstacle {
        let at = to_f32(&pose);
        let aabb = shape.compute_aabb(&at);
        Obstacle {
            name,
            shape,
            at,
            aabb,
        }
    }

    /// Whether the placed shape `shape` at `at`, whose [`bounds`] for `margin` are `bounds`,
    /// is within `margin` (m) of it.
    pub fn near(
        &self,
        at: &rapier3d::math::Pose,
        shape: &SharedShape,
        bounds: &Aabb,
        margin: f64,
    ) -> bool {
        bounds.intersects(&self.aabb) && within(at, shape, &self.at, &self.shape, margin)
    }
}

/// The bounding box of `shape` at `at`, grown by `margin` (m): a shape whose box misses an
/// obstacle's is farther than `margin` from it.
pub fn bounds(at: &rapier3d::math::Pose, shape: &SharedShape, margin: f64) -> Aabb {
    shape.compute_aabb(at).loosened(margin as f32)
}

/// How a link's parent joint moves.
#[derive(Clone, Debug)]
enum Motion {
    /// A fixed joint (or one the planner does not move).
    Fixed,
    /// Arm joint `i` of the chain.
    Arm(usize),
    /// The driven finger joint, scaled and offset (mimic joints follow it).
    Finger { multiplier: f64, offset: f64 },
}

/// One link of the tree, in an order where parents come first.
#[derive(Clone, Debug)]
struct TreeLink {
    name: String,
    /// Position of the parent in the list (None for the root).
    parent: Option<usize>,
    /// The parent joint's origin in the parent link frame.
    origin: Iso3,
    /// The parent joint's unit axis.
    axis: DVec3,
    prismatic: bool,
    motion: Motion,
    /// Collision shapes with their poses in the link frame.
    shapes: Vec<(Iso3, SharedShape)>,
}

/// The robot's collision geometry as a function of its joint positions.
#[derive(Clone, Debug)]
pub struct ArmGeometry {
    links: Vec<TreeLink>,
}

/// A collision found for an arm configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmHit {
    /// The robot link.
    pub link: String,
    /// The entity it would touch.
    pub entity: String,
}

impl ArmGeometry {
    /// Builds the geometry of a URDF model whose arm joints are `arm` (chain order) and whose
    /// fingers are driven by `finger_joint`.
    pub fn new(model: &UrdfModel, arm: &[String], finger_joint: &str) -> ArmGeometry {
        let robot = &model.robot;
        let root = model.root().to_string();
        let mut links: Vec<TreeLink> = Vec::new();
        let mut queue = vec![(root.clone(), None::<usize>, None::<usize>)];
        while let Some((name, parent, joint)) = queue.pop() {
            let (origin, axis, prismatic, motion) = match joint {
                None => (Iso3::IDENTITY, DVec3::Z, false, Motion::Fixed),
                Some(ji) => {
                    let j = &robot.joints[ji];
                    let (origin, axis) = model.joint_frame(ji);
                    let prismatic = matches!(j.joint_type, urdf_rs::JointType::Prismatic);
                    let motion = if let Some(i) = arm.iter().position(|a| *a == j.name) {
                        Motion::Arm(i)
                    } else if j.name == finger_joint {
                        Motion::Finger {
                            multiplier: 1.0,
                            offset: 0.0,
                        }
                    } else if let Some(m) = j.mimic.as_ref().filter(|m| m.joint == finger_joint) {
                        Motion::Finger {
                            multiplier: m.multiplier.unwrap_or(1.0),
                            offset: m.offset.unwrap_or(0.0),
                        }
                    } else {
                        Motion::Fixed
                    };
                    (origin, axis, prismatic, motion)
                }
            };
            let shapes = model
                .link_index(&name)
                .map(|li| {
                    model.shapes[li]
                        .iter()
                        .map(|s| (s.local, s.shape.clone()))
                        .collect()
                })
                .unwrap_or_default();
            let me = links.len();
            links.push(TreeLink {
                name: name.clone(),
                parent,
                origin,
                axis,
                prismatic,
                motion,
                shapes,
            });
            for (ji, j) in robot.joints.iter().enumerate() {
                if j.parent.link == name {
                    queue.push((j.child.link.clone(), Some(me), Some(ji)));
                }
            }
        }
        ArmGeometry { links }
    }

    /// World poses of every link for arm joints `q` and finger joint position `finger`, with
    /// the root link at `base`.
    fn link_poses(&self, base: &Iso3, q: &[f64], finger: f64) -> Vec<Iso3> {
        let mut out: Vec<Iso3> = Vec::with_capacity(self.links.len());
        for l in &self.links {
            let Some(p) = l.parent else {
                out.push(*base);
                continue;
            };
            let v = match l.motion {
                Motion::Fixed => 0.0,
                Motion::Arm(i) => q.get(i).copied().unwrap_or(0.0),
                Motion::Finger { multiplier, offset } => multiplier * finger + offset,
            };
            let m = if l.prismatic {
                Iso3::from_translation(l.axis * v)
            } else {
                Iso3::from_rotation(DQuat::from_axis_angle(l.axis, v))
            };
            out.push(out[p] * l.origin * m);
        }
        out
    }

    /// The first robot shape within `margin` of an obstacle, for arm joints `q`, the links
    /// named in `skip` left out.
    ///
    /// `obstacles` are the scene's colliders as (world pose, shape, entity name).
    pub fn first_hit(
        &self,
        base: &Iso3,
        q: &[f64],
        finger: f64,
        obstacles: &[Obstacle],
        margin: f64,
        skip: &[String],
    ) -> Option<ArmHit> {
        let poses = self.link_poses(base, q, finger);
        for (l, pose) in self.links.iter().zip(&poses) {
            if skip.contains(&l.name) {
                continue;
            }
            for (local, shape) in &l.shapes {
                let at = to_f32(&(*pose * *local));
                let aabb = bounds(&at, shape, margin);
                for o in obstacles {
                    if o.near(&at, shape, &aabb, margin) {
                        return Some(ArmHit {
                            link: l.name.clone(),
                            entity: o.name.clone(),
                        });
                    }
                }
            }
        }
        None
    }
}

/// Whether two placed shapes are within `margin` (m) of each other (or overlap, for shapes
/// the distance query does not handle).
pub(crate) fn within(
    a: &rapier3d::math::Pose,
    sa: &SharedShape,
    b: &rapier3d::math::Pose,
    sb: &SharedShape,
    margin: f64,
) -> bool {
    match query::distance(a, sa.as_ref(), b, sb.as_ref()) {
        Ok(d) => (d.distance as f64) <= margin,
        Err(_) => {
            query::intersection_test(a, sa.as_ref(), b, sb.as_ref()).is_ok_and(|h| h.intersecting)
        }
    }
}
