//! The geometry of a run's bodies and the MCAP writer of a [`SimRun`]: `foxglove.SceneUpdate`
//! (the shapes, once, each locked to its body's frame), `foxglove.FrameTransforms` (every
//! body's pose per sample) and the contact-state sequence, JSON-encoded, so a run can be
//! scrubbed in Foxglove; and the motor commands of a run as JSON, for replaying it elsewhere.

use super::run::{BodyGeometry, ShapeGeometry, SimRun};
use super::world::{MotorCommand, World};
use crate::geom::Iso3;
use crate::geom::{to_f64, Pose};
use rapier3d::dynamics::RigidBodyHandle;
use rapier3d::glamx::{DQuat, DVec3};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// The bodies of a world in a fixed order with their frame names: robot links as
/// `robot/<link>`, then each object's links as `<object>/<link>` (an object without links is one
/// body named after the object). These are the frame names of a run's MCAP.
pub fn named_bodies(world: &World) -> Vec<(String, RigidBodyHandle)> {
    let mut list = Vec::new();
    let mut robot: Vec<_> = world.robot.bodies.iter().collect();
    robot.sort_by(|a, b| a.0.cmp(b.0));
    for (name, b) in robot {
        list.push((format!("robot/{name}"), *b));
    }
    for o in &world.objects {
        if o.articulated.bodies.is_empty() {
            list.push((o.name.clone(), o.body));
        } else {
            let mut links: Vec<_> = o.articulated.bodies.iter().collect();
            links.sort_by(|a, b| a.0.cmp(b.0));
            for (name, b) in links {
                list.push((format!("{}/{name}", o.name), *b));
            }
        }
    }
    list
}

/// The bodies of a world with their shapes, in a fixed order (robot links by name, then each
/// object's links by name).
pub fn body_geometry(world: &World) -> (Vec<RigidBodyHandle>, Vec<BodyGeometry>) {
    let list = named_bodies(world);
    let mut handles = Vec::new();
    let mut geometry = Vec::new();
    for (name, b) in list {
        let Some(rb) = world.phys.bodies.get(b) else {
            continue;
        };
        let mut shapes = Vec::new();
        for ch in rb.colliders() {
            let Some(c) = world.phys.colliders.get(*ch) else {
                continue;
            };
            let local = c
                .position_wrt_parent()
                .map(to_f64)
                .unwrap_or(Iso3::IDENTITY);
            let s = c.shape();
            if let Some(cu) = s.as_cuboid() {
                let h = cu.half_extents;
                shapes.push((
                    Pose::from_dpose(&local),
                    ShapeGeometry::Box {
                        size: [2.0 * h.x as f64, 2.0 * h.y as f64, 2.0 * h.z as f64],
                    },
                ));
            } else if let Some(cy) = s.as_cylinder() {
                // rapier's cylinder runs along its local y axis.
                let turn =
                    Iso3::from_rotation(DQuat::from_rotation_x(-std::f64::consts::FRAC_PI_2));
                shapes.push((
                    Pose::from_dpose(&(local * turn)),
                    ShapeGeometry::Cylinder {
                        radius: cy.radius as f64,
                        height: 2.0 * cy.half_height as f64,
                    },
                ));
            } else if let Some(ba) = s.as_ball() {
                shapes.push((
                    Pose::from_dpose(&local),
                    ShapeGeometry::Sphere {
                        radius: ba.radius as f64,
                    },
                ));
            } else if let Some(ca) = s.as_capsule() {
                let a = DVec3::new(
                    ca.segment.a.x as f64,
                    ca.segment.a.y as f64,
                    ca.segment.a.z as f64,
                );
                let bb = DVec3::new(
                    ca.segment.b.x as f64,
                    ca.segment.b.y as f64,
                    ca.segment.b.z as f64,
                );
                let axis = (bb - a).normalize_or_zero();
                let rot = if axis == DVec3::ZERO {
                    DQuat::IDENTITY
                } else {
                    DQuat::from_rotation_arc(DVec3::Z, axis)
                };
                let p = local * Iso3::from_parts((a + bb) * 0.5, rot);
                shapes.push((
                    Pose::from_dpose(&p),
                    ShapeGeometry::Capsule {
                        radius: ca.radius as f64,
                        height: (bb - a).length(),
                    },
                ));
            } else if let Some(cp) = s.as_convex_polyhedron() {
                let (vtx, idx) = cp.to_trimesh();
                let mut triangles = Vec::with_capacity(idx.len() * 3);
                for t in idx {
                    for i in t {
                        let v = vtx[i as usize];
                        triangles.push(
                            (local * DVec3::new(v.x as f64, v.y as f64, v.z as f64)).to_array(),
                        );
                    }
                }
                shapes.push((Pose::default(), ShapeGeometry::Mesh { triangles }));
            }
        }
        handles.push(b);
        geometry.push(BodyGeometry { name, shapes });
    }
    (handles, geometry)
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

fn stamp(t: f64) -> Value {
    let n = ns(t);
    json!({"sec": n / 1_000_000_000, "nsec": n % 1_000_000_000})
}

fn fox_pose(p: &Pose) -> Value {
    let d = p.to_dpose();
    json!({
        "position": {"x": d.translation.x, "y": d.translation.y, "z": d.translation.z},
        "orientation": {"x": d.rotation.x, "y": d.rotation.y, "z": d.rotation.z, "w": d.rotation.w},
    })
}

fn color(name: &str) -> Value {
    let (r, g, b) = if name.starts_with("robot/") {
        (0.85, 0.85, 0.9)
    } else if name.starts_with("cup") {
        (0.9, 0.4, 0.2)
    } else if name.contains("door") {
        (0.3, 0.3, 0.35)
    } else if name.starts_with("table") {
        (0.6, 0.45, 0.3)
    } else {
        (0.5, 0.6, 0.7)
    };
    json!({"r": r, "g": g, "b": b, "a": 1.0})
}

/// The `foxglove.SceneUpdate` message with every body's shapes.
pub fn scene_update(run: &SimRun) -> Value {
    let mut entities = Vec::new();
    for b in &run.bodies {
        let (mut cubes, mut spheres, mut cylinders, mut triangles) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let c = color(&b.name);
        for (pose, shape) in &b.shapes {
            match shape {
                ShapeGeometry::Box { size } => cubes.push(json!({
                    "pose": fox_pose(pose), "size": {"x": size[0], "y": size[1], "z": size[2]}, "color": c})),
                ShapeGeometry::Sphere { radius } => spheres.push(json!({
                    "pose": fox_pose(pose), "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": 2.0 * radius}, "color": c})),
                ShapeGeometry::Cylinder { radius, height } => cylinders.push(json!({
                    "pose": fox_pose(pose), "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": height},
                    "bottom_scale": 1.0, "top_scale": 1.0, "color": c})),
                ShapeGeometry::Capsule { radius, height } => {
                    cylinders.push(json!({
                        "pose": fox_pose(pose), "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": height},
                        "bottom_scale": 1.0, "top_scale": 1.0, "color": c}));
                    let d = pose.to_dpose();
                    for s in [-0.5, 0.5] {
                        let end = Pose::from_dpose(&(d * Iso3::from_translation(DVec3::Z * (s * height))));
                        spheres.push(json!({
                            "pose": fox_pose(&end),
                            "size": {"x": 2.0 * radius, "y": 2.0 * radius, "z": 2.0 * radius}, "color": c}));
                    }
                }
                ShapeGeometry::Mesh { triangles: t } => triangles.push(json!({
                    "pose": fox_pose(pose),
                    "points": t.iter().map(|p| json!({"x": p[0], "y": p[1], "z": p[2]})).collect::<Vec<_>>(),
                    "color": c, "colors": [], "indices": []})),
            }
        }
        entities.push(json!({
            "timestamp": stamp(0.0), "frame_id": b.name, "id": b.name,
            "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": true, "metadata": [],
            "arrows": [], "cubes": cubes, "spheres": spheres, "cylinders": cylinders,
            "lines": [], "triangles": triangles, "texts": [], "models": [],
        }));
    }
    json!({"deletions": [], "entities": entities})
}

/// Errors writing a run.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// MCAP encoding failed.
    #[error("{path}: cannot write MCAP: {message}")]
    Mcap {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        message: String,
    },
    /// Writing the file failed.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
}

/// Encodes a run as MCAP bytes.
pub fn mcap_bytes(run: &SimRun) -> Result<Vec<u8>, mcap::McapError> {
    let schema_dir = |name: &str| -> &'static str {
        match name {
            "SceneUpdate" => include_str!("../../schemas/foxglove/SceneUpdate.json"),
            _ => include_str!("../../schemas/foxglove/FrameTransforms.json"),
        }
    };
    let mut w = mcap::Writer::new(std::io::Cursor::new(Vec::new()))?;
    let meta = BTreeMap::new();
    let s_scene = w.add_schema(
        "foxglove.SceneUpdate",
        "jsonschema",
        schema_dir("SceneUpdate").as_bytes(),
    )?;
    let s_tf = w.add_schema(
        "foxglove.FrameTransforms",
        "jsonschema",
        schema_dir("FrameTransforms").as_bytes(),
    )?;
    let s_state = w.add_schema(
        "lfo.ContactState",
        "jsonschema",
        br#"{"type":"object","properties":{"contacts":{"type":"array","items":{"type":"string"}},"articulations":{"type":"object"}}}"#,
    )?;
    let s_sample = w.add_schema("lfo.SimSample", "jsonschema", br#"{"type":"object"}"#)?;
    let c_scene = w.add_channel(s_scene, "/scene", "json", &meta)?;
    let c_tf = w.add_channel(s_tf, "/tf", "json", &meta)?;
    let c_state = w.add_channel(s_state, "/contact_state", "json", &meta)?;
    let c_sample = w.add_channel(s_sample, "/sim/sample", "json", &meta)?;
    let mut seq = 0u32;
    let mut put =
        |w: &mut mcap::Writer<_>, ch: u16, t: f64, v: &Value| -> Result<(), mcap::McapError> {
            seq += 1;
            let header = mcap::records::MessageHeader {
                channel_id: ch,
                sequence: seq,
                log_time: ns(t),
                publish_time: ns(t),
            };
            w.write_to_known_channel(&header, v.to_string().as_bytes())
        };
    put(&mut w, c_scene, 0.0, &scene_update(run))?;
    let mut states = run.contact_states.iter().peekable();
    for s in &run.samples {
        let transforms: Vec<Value> = run
            .bodies
            .iter()
            .zip(&s.bodies)
            .map(|(b, p)| {
                let d = p.to_dpose();
                json!({
                    "timestamp": stamp(s.time), "parent_frame_id": "world", "child_frame_id": b.name,
                    "translation": {"x": d.translation.x, "y": d.translation.y, "z": d.translation.z},
                    "rotation": {"x": d.rotation.x, "y": d.rotation.y, "z": d.rotation.z, "w": d.rotation.w},
                })
            })
            .collect();
        put(&mut w, c_tf, s.time, &json!({ "transforms": transforms }))?;
        put(
            &mut w,
            c_sample,
            s.time,
            &json!({"joint_names": run.joint_names, "joints": s.joints, "finger": s.finger,
                    "articulations": run.articulations, "articulation_positions": s.articulations}),
        )?;
        while let Some(st) = states.peek() {
            if st.start > s.time {
                break;
            }
            put(
                &mut w,
                c_state,
                st.start,
                &serde_json::to_value(&st.state).unwrap_or_default(),
            )?;
            states.next();
        }
    }
    for st in states {
        put(
            &mut w,
            c_state,
            st.start,
            &serde_json::to_value(&st.state).unwrap_or_default(),
        )?;
    }
    w.finish()?;
    let cursor = w.into_inner();
    Ok(cursor.into_inner())
}

/// Writes a run as MCAP (atomically).
pub fn write_mcap(run: &SimRun, path: &Path) -> Result<(), RecordError> {
    let bytes = mcap_bytes(run).map_err(|e| RecordError::Mcap {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    crate::io::write_bytes_atomic(path, &bytes)?;
    Ok(())
}

/// The motor commands of a run as JSON: the run's task, scene, time step and arm joint names,
/// the motors' models and gains, and each physics step's command in order (the arm starts at
/// the first command's targets with the fingers at the first's finger target).
pub fn commands_json(run: &SimRun, commands: &[MotorCommand]) -> Value {
    use super::world::{ARM_DAMPING, ARM_STIFFNESS, FINGER_DAMPING, FINGER_STIFFNESS};
    json!({
        "task": run.task,
        "scene": run.scene,
        "dt": run.dt,
        "steps": run.steps,
        "physics_steps": commands.len(),
        "arm_joints": run.joint_names,
        "arm_motor": {"model": "acceleration", "stiffness": ARM_STIFFNESS, "damping": ARM_DAMPING},
        "finger_motor": {"model": "force", "stiffness": FINGER_STIFFNESS, "damping": FINGER_DAMPING},
        "commands": commands,
    })
}

/// Writes the motor commands of a run as JSON ([`commands_json`]), atomically.
pub fn write_commands(
    run: &SimRun,
    commands: &[MotorCommand],
    path: &Path,
) -> Result<(), RecordError> {
    let text = commands_json(run, commands).to_string();
    crate::io::write_bytes_atomic(path, text.as_bytes())?;
    Ok(())
}
