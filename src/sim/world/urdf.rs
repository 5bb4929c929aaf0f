//! Putting a URDF robot into the physics world: its links as a multibody, placed at the scene's base, with its joint motors.

use super::*;

/// Where and how a URDF model goes into the world.
pub(super) struct Placement {
    /// Pose of the root link.
    pub(super) base: Iso3,
    /// Whether the root link is fixed.
    pub(super) fixed_root: bool,
    /// Whether gravity acts on the links (off for the robot: gravity compensation).
    pub(super) gravity: bool,
    /// Whether links fixed to their parents are merged into them (the robot: fewer multibody
    /// links). An object keeps its links, which grasps may name.
    pub(super) merge_fixed: bool,
}

/// Inserts a URDF model as one multibody. `collider_for` names the entity of each collider
/// from its link and collision names, and gives its friction.
pub(super) fn insert_urdf(
    phys: &mut PhysicsWorld,
    model: &UrdfModel,
    place: Placement,
    mut collider_for: impl FnMut(&str, &str) -> (String, f64),
    entities: &mut Vec<String>,
    collider_entity: &mut HashMap<ColliderHandle, usize>,
) -> Articulated {
    let Placement {
        base,
        fixed_root,
        gravity,
        merge_fixed,
    } = place;
    let dir = model.path.parent().unwrap_or(std::path::Path::new("."));
    let options = UrdfLoaderOptions {
        create_colliders_from_collision_shapes: false,
        create_colliders_from_visual_shapes: false,
        make_roots_fixed: fixed_root,
        shift: to_f32(&base),
        rigid_body_blueprint: RigidBodyBuilder::dynamic()
            .gravity_scale(if gravity { 1.0 } else { 0.0 })
            // The robot is always driven; objects may rest until touched.
            .can_sleep(gravity),
        ..Default::default()
    };
    // Links fixed to their parents become part of them: fewer bodies for the multibody solver.
    let merged = if merge_fixed {
        model.merged()
    } else {
        model.unmerged()
    };
    let mut urdf = UrdfRobot::from_robot(&merged.robot, options, dir);
    let mut link_entities: Vec<Vec<usize>> = Vec::new();
    for link in urdf.links.iter_mut() {
        let li = link.urdf_link_index;
        let mut ents = Vec::new();
        for m in &merged.shapes[li] {
            let s = &m.shape;
            let (entity, friction) = collider_for(&m.link, &s.name);
            let collider = ColliderBuilder::new(s.shape.clone())
                .position(to_f32(&s.local))
                .density(0.0)
                .friction(friction as f32)
                .friction_combine_rule(CoefficientCombineRule::Average)
                .build();
            link.colliders.push(UrdfCollider {
                collider,
                visual: None,
            });
            ents.push(entity_index(entities, &entity));
        }
        link_entities.push(ents);
    }
    let link_names: Vec<String> = urdf
        .links
        .iter()
        .map(|l| merged.robot.links[l.urdf_link_index].name.clone())
        .collect();
    let joint_sources: Vec<usize> = urdf
        .joints
        .iter()
        .map(|j| j.source_urdf_joint_index())
        .collect();
    let handles = urdf.insert_using_multibody_joints(
        &mut phys.bodies,
        &mut phys.colliders,
        &mut phys.multibody_joints,
        UrdfMultibodyOptions::DISABLE_SELF_CONTACTS,
    );
    let mut art = Articulated::default();
    for ((lh, name), ents) in handles.links.iter().zip(&link_names).zip(&link_entities) {
        art.bodies.insert(name.clone(), lh.body);
        for (ch, e) in lh.colliders.iter().zip(ents) {
            collider_entity.insert(ch.handle, *e);
        }
    }
    for (jh, &src) in handles.joints.iter().zip(&joint_sources) {
        let j = &merged.robot.joints[src];
        let axis = match j.joint_type {
            urdf_rs::JointType::Prismatic => JointAxis::LinX,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => JointAxis::AngX,
            _ => continue,
        };
        if let Some(h) = jh.joint {
            art.joints
                .insert(j.name.clone(), JointRef { handle: h, axis });
        }
    }
    // Settle the root type (a fixed root drops the free 6-DoF joint) before any DoF indexing.
    if let Some(first) = art.joints.values().next() {
        if let Some((mb, _)) = phys.multibody_joints.get_mut(first.handle) {
            mb.forward_kinematics(&phys.bodies, true);
        }
    }
    // Mimic joints: couple their DoF to the mimicked one.
    for j in &model.robot.joints {
        let (Some(m), Some(follower)) = (&j.mimic, art.joints.get(&j.name)) else {
            continue;
        };
        let Some(leader) = art.joints.get(&m.joint) else {
            continue;
        };
        let (Some((_, l1)), Some((_, l2))) = (
            phys.multibody_joints.get(leader.handle),
            phys.multibody_joints.get(follower.handle),
        ) else {
            continue;
        };
        if let Some((mb, _)) = phys.multibody_joints.get_mut(follower.handle) {
            mb.add_dof_coupling(MultibodyDofCoupling {
                link1: l1,
                dof1: 0,
                axis1: leader.axis as usize,
                link2: l2,
                dof2: 0,
                axis2: follower.axis as usize,
                coeff: m.multiplier.unwrap_or(1.0) as f32,
                offset: m.offset.unwrap_or(0.0) as f32,
            });
        }
    }
    art
}
