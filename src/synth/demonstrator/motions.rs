//! The demonstrator's hand motions: reaching, picking, placing, turning a door by its handle and sweeping it, and where the objects stand meanwhile.

use super::*;

pub(super) fn initial_objects(scene: &Scene) -> Vec<(String, Iso3)> {
    scene
        .objects
        .iter()
        .filter(|o| !o.config.fixed && o.model.is_none())
        .map(|o| (o.config.name.clone(), o.config.pose.to_dpose()))
        .collect()
}

pub(super) fn object_position(path: &Path, start: DVec3, carries: &[Carry], t: f64) -> DVec3 {
    let mut p = start;
    for c in carries {
        if t >= c.t0 {
            p = match c.slide {
                None => path.at(t.min(c.t1)) + c.offset,
                Some((dir, turn)) => c.offset + dir * (angle_at(&[turn], t) - turn.a0),
            };
        }
    }
    p
}

pub(super) fn angle_at(turns: &[Turn], t: f64) -> f64 {
    let mut a = 0.0;
    for tr in turns {
        if t >= tr.t0 {
            let s = ((t - tr.t0) / (tr.t1 - tr.t0)).clamp(0.0, 1.0);
            a = tr.a0 + (tr.a1 - tr.a0) * min_jerk([0.0; 3], [1.0, 0.0, 0.0], s)[0];
        }
    }
    a
}

/// The hand's centre when holding a grasp: 4 cm behind the grasp point along the approach.
pub(super) const PALM_OFFSET: f64 = 0.04;
/// Length of the final approach from a pre-grasp point (m).
pub(super) const APPROACH: f64 = 0.12;

/// Opens (`Some(angle)`) or closes (`None`) an articulation through its handle grasp.
pub(super) fn turn(
    b: &mut Builder,
    name: &str,
    open_to: Option<f64>,
    fail: &dyn Fn(String) -> SynthError,
) -> Result<(), SynthError> {
    let scene = b.scene;
    let art = scene
        .articulation(name)
        .ok_or_else(|| fail(format!("the scene has no articulation '{name}'")))?;
    let axis = scene
        .articulation_axis(name)
        .ok_or_else(|| fail(format!("articulation '{name}' has no joint axis")))?;
    if b.objects.values().any(|o| o.held) {
        return Err(fail("the hand is holding an object".into()));
    }
    let grasp = scene
        .config
        .grasps
        .iter()
        .find(|g| g.object == art.object && g.link.is_some())
        .ok_or_else(|| fail(format!("no grasp on a link of '{}' (a handle)", art.object)))?;
    let link_pose = scene
        .link_pose(&art.object, grasp.link.as_deref())
        .ok_or_else(|| fail("the handle's link is not in the object's model".into()))?;
    let current = b.door_angle[name];
    // Openings in the scene's unit: degrees for a hinge, metres for a slide.
    let unit = |x: f64| if axis.prismatic { x } else { x.to_degrees() };
    let target = match open_to {
        Some(a) => {
            if unit(current) >= art.open_min_deg {
                return Err(fail(format!("the {name} is already open")));
            }
            // A continuous hinge (limits 0 to 0) turns any way.
            let (lo, hi) = (axis.range[0].min(0.0), axis.range[1].max(0.0));
            let limited = hi - lo > 0.0;
            if !(a.is_finite() && a > 0.0 && (!limited || a <= hi.max(-lo) + 1e-9)) {
                return Err(fail(format!(
                    "opening to {:.3} is outside the joint's range {:.3}..{:.3}",
                    unit(a),
                    unit(lo),
                    unit(hi)
                )));
            }
            a
        }
        None => {
            if unit(current) <= art.closed_max_deg {
                return Err(fail(format!("the {name} is already closed")));
            }
            0.0
        }
    };
    if axis.prismatic {
        return slide(
            b,
            name,
            grasp,
            &link_pose,
            v(axis.axis).normalize() * axis.opening_sign(),
            current,
            target,
        );
    }
    // Openings are positive the way the joint opens (its limits say which).
    let (hp, ha) = (
        v(axis.point),
        v(axis.axis).normalize() * axis.opening_sign(),
    );
    let r = DQuat::from_axis_angle(ha, current);
    let grasp_point = hp + r * (link_pose * v(grasp.point) - hp);
    let approach = r * (link_pose.rotation * v(grasp.approach).normalize());
    take_handle(b, grasp_point, approach, &grasp.name);
    let t0 = b.t;
    b.arc(hp, ha, target - current);
    let turn = Turn {
        t0,
        t1: b.t,
        a0: current,
        a1: target,
    };
    let out = DQuat::from_axis_angle(ha, target) * approach;
    let_go_of_handle(b, name, turn, &grasp.name, out);
    Ok(())
}

/// Reaches a handle at `grasp_point` along `approach` and takes it.
fn take_handle(b: &mut Builder, grasp_point: DVec3, approach: DVec3, handle: &str) {
    let palm = grasp_point - approach * PALM_OFFSET;
    b.reach(palm - approach * APPROACH, false);
    b.reach(palm, false);
    b.dwell(0.1, 0.25);
    b.event(ContactChange::Begin, HAND, handle);
}

/// Ends the motion `turn` of articulation `name`: the part stays where it went, the hand lets
/// go of its handle and backs off against `out` (the approach as the part left it).
fn let_go_of_handle(b: &mut Builder, name: &str, turn: Turn, handle: &str, out: DVec3) {
    b.turns.entry(name.to_owned()).or_default().push(turn);
    b.change_points.push(b.t);
    b.door_angle.insert(name.to_owned(), turn.a1);
    b.dwell(0.1, 0.25);
    b.event(ContactChange::End, HAND, handle);
    let here = b.pos;
    b.reach(here - out * APPROACH, false);
}

/// Pulls (or pushes) the handle `grasp` of the sliding articulation `name` along `dir` from
/// `current` to `target` (m); the objects resting on its part ride along.
fn slide(
    b: &mut Builder,
    name: &str,
    grasp: &crate::scene::GraspConfig,
    link_pose: &Iso3,
    dir: DVec3,
    current: f64,
    target: f64,
) -> Result<(), SynthError> {
    let scene = b.scene;
    let grasp_point = *link_pose * v(grasp.point) + dir * current;
    let approach = link_pose.rotation * v(grasp.approach).normalize();
    take_handle(b, grasp_point, approach, &grasp.name);
    let t0 = b.t;
    // A pull is steadier than a free reach: about a second for 20 cm.
    let d = target - current;
    let dur =
        b.rng.random_range(0.8..1.3) * (d.abs() / 0.2).clamp(0.6, 1.4) / b.params.speed.max(0.3);
    b.path.prims.push(Prim::Linear {
        t0,
        dur,
        delta: dir * d,
    });
    b.t += dur;
    b.pos += dir * d;
    b.can_overlap = false;
    let turn = Turn {
        t0,
        t1: b.t,
        a0: current,
        a1: target,
    };
    // What rests on the sliding part moves with it.
    let riding: Vec<String> = scene
        .config
        .surfaces
        .iter()
        .filter(|s| {
            crate::scene::surface_articulation(scene, &s.name).is_some_and(|a| a.name == name)
        })
        .filter_map(|s| surface_entity(scene, &s.name))
        .collect();
    for (object, state) in b.objects.iter_mut() {
        if state.held || !state.on.as_ref().is_some_and(|on| riding.contains(on)) {
            continue;
        }
        b.carries.entry(object.clone()).or_default().push(Carry {
            t0,
            t1: b.t,
            offset: state.position,
            slide: Some((dir, turn)),
        });
        state.position += dir * d;
    }
    let_go_of_handle(b, name, turn, &grasp.name, approach);
    Ok(())
}

/// Whether an articulation whose object contains `surface` is closed (blocking it).
pub(super) fn blocked_by_closed_door(b: &Builder, surface_object: &str) -> Option<String> {
    b.scene
        .config
        .articulations
        .iter()
        .filter(|a| a.object == surface_object)
        .find(|a| {
            let opening = b.door_angle[&a.name];
            let slides = b
                .scene
                .articulation_axis(&a.name)
                .is_some_and(|j| j.prismatic);
            (if slides {
                opening
            } else {
                opening.to_degrees()
            }) < a.open_min_deg
        })
        .map(|a| a.name.clone())
}

pub(super) fn pick(
    b: &mut Builder,
    object: &str,
    fail: &dyn Fn(String) -> SynthError,
) -> Result<(), SynthError> {
    let scene = b.scene;
    let state = b
        .objects
        .get(object)
        .cloned()
        .ok_or_else(|| fail(format!("the scene has no free object '{object}'")))?;
    if state.held {
        return Err(fail(format!("the {object} is already held")));
    }
    if b.objects.values().any(|o| o.held) {
        return Err(fail("the hand is already holding an object".into()));
    }
    let grasp = scene
        .config
        .grasps
        .iter()
        .find(|g| g.object == object)
        .ok_or_else(|| fail(format!("the scene has no grasp for '{object}'")))?;
    if let Some(on) = &state.on {
        if let Some(owner) = scene
            .config
            .surfaces
            .iter()
            .find(|s| s.collision.as_deref() == Some(on.as_str()))
            .map(|s| s.object.clone())
        {
            if let Some(door) = blocked_by_closed_door(b, &owner) {
                return Err(fail(format!(
                    "the {object} is inside the {owner} and the {door} is closed"
                )));
            }
        }
    }
    let pose = Iso3::from_parts(state.position, state.orientation);
    let approach = pose.rotation * v(grasp.approach).normalize();
    let palm = pose * v(grasp.point) - approach * PALM_OFFSET;
    b.reach(
        palm - approach * APPROACH + DVec3::new(0.0, 0.0, 0.04),
        false,
    );
    b.reach(palm, false);
    b.dwell(0.15, 0.3);
    b.event(ContactChange::Begin, HAND, object);
    // The object starts moving with the hand: it leaves its surface.
    let offset = state.position - b.pos;
    let lift_start = b.t;
    if let Some(on) = &state.on {
        b.event(ContactChange::End, object, on);
    }
    let up = b.pos + DVec3::new(0.0, 0.0, b.rng.random_range(0.08..0.12));
    b.reach(up, false);
    b.carries.entry(object.to_owned()).or_default().push(Carry {
        t0: lift_start,
        t1: f64::INFINITY,
        offset,
        slide: None,
    });
    let s = b
        .objects
        .get_mut(object)
        .ok_or_else(|| fail(format!("the scene has no free object '{object}'")))?;
    s.held = true;
    s.on = None;
    Ok(())
}

/// The hinge point of a turning articulation and the farthest its moving link reaches from the
/// hinge (horizontally, m): the disc a door sweeps.
pub(super) fn door_sweep(scene: &Scene, articulation: &str) -> Option<(DVec3, f64)> {
    let axis = scene.articulation_axis(articulation)?;
    if axis.prismatic {
        return None;
    }
    let a = scene.articulation(articulation)?;
    let o = scene.object(&a.object)?;
    let m = o.model.as_ref()?;
    let ji = m.joint_index(&a.joint)?;
    let child = &m.robot.joints[ji].child.link;
    let li = m.link_index(child)?;
    let base = o.config.pose.to_dpose() * m.link_pose_at_zero(child)?;
    let hinge = DVec3::from_array(axis.point);
    let mut r: f64 = 0.0;
    for sh in &m.shapes[li] {
        let aabb = sh
            .shape
            .compute_aabb(&crate::geom::to_f32(&(base * sh.local)));
        for x in [aabb.mins.x, aabb.maxs.x] {
            for y in [aabb.mins.y, aabb.maxs.y] {
                let d = DVec3::new(x as f64 - hinge.x, y as f64 - hinge.y, 0.0).length();
                r = r.max(d);
            }
        }
    }
    (r > 0.0).then_some((hinge, r))
}

pub(super) fn place(
    b: &mut Builder,
    object: &str,
    surface: &str,
    at: Option<[f64; 2]>,
    fail: &dyn Fn(String) -> SynthError,
) -> Result<(), SynthError> {
    let scene = b.scene;
    let state = b
        .objects
        .get(object)
        .cloned()
        .ok_or_else(|| fail(format!("the scene has no free object '{object}'")))?;
    if !state.held {
        return Err(fail(format!("the {object} is not held")));
    }
    let entity = surface_entity(scene, surface)
        .ok_or_else(|| fail(format!("the scene has no surface '{surface}'")))?;
    let (top, half) = surface_top(scene, surface)
        .ok_or_else(|| fail(format!("the top of surface '{surface}' cannot be found")))?;
    let owner = scene
        .surface(surface)
        .map(|s| s.object.clone())
        .ok_or_else(|| fail(format!("the scene has no surface '{surface}'")))?;
    if let Some(door) = blocked_by_closed_door(b, &owner) {
        return Err(fail(format!(
            "the {door} of the {owner} is closed, so nothing can be put on the {surface}"
        )));
    }
    let carry = *b
        .carries
        .get(object)
        .and_then(|c| c.last())
        .ok_or_else(|| fail(format!("the {object} was never lifted")))?;
    // A surface on a sliding part (a drawer's floor) is where the part now stands, and is
    // reached from above; one inside an object (a microwave's floor), through its front.
    let sliding = crate::scene::surface_slide(scene, surface).map(|a| {
        // The joint's coordinate: the opening, signed the way the joint opens.
        let sign = scene
            .articulation_axis(&a.name)
            .map_or(1.0, |j| j.opening_sign());
        sign * b.door_angle[&a.name]
    });
    let (top, half) = match sliding {
        Some(q) => crate::scene::slid_surface_top(scene, surface, q)
            .ok_or_else(|| fail(format!("the top of surface '{surface}' cannot be found")))?,
        None => (top, half),
    };
    let inside = crate::scene::enclosed(scene, surface);
    let spot = match at {
        Some(xy) => top + DVec3::new(xy[0], xy[1], 0.0),
        None if inside || sliding.is_some() => {
            top + DVec3::new(
                b.rng.random_range(-0.02..0.02),
                b.rng.random_range(-0.03..0.03),
                0.0,
            )
        }
        None => {
            // A free spot on the table near the object's start, clear of the footprints of the
            // objects with an opening (the microwave): an object taken out of one is put down
            // in front of it.
            let start = scene
                .object_pose(object)
                .ok_or_else(|| fail(format!("the scene has no object '{object}'")))?
                .translation;
            let footprints: Vec<(DVec3, [f64; 2])> = scene
                .config
                .surfaces
                .iter()
                .filter(|s| s.collision.is_some())
                .filter_map(|s| surface_top(scene, &s.name))
                .collect();
            // Nor where a door sweeps when it turns.
            let sweeps: Vec<(DVec3, f64)> = scene
                .config
                .articulations
                .iter()
                .filter_map(|a| door_sweep(scene, &a.name))
                .collect();
            let clear_by = |p: DVec3, margin: f64| {
                footprints.iter().all(|(c, h)| {
                    (p.x - c.x).abs() > h[0] + margin || (p.y - c.y).abs() > h[1] + margin
                }) && sweeps.iter().all(|(hinge, r)| {
                    DVec3::new(p.x - hinge.x, p.y - hinge.y, 0.0).length() > r + margin
                })
            };
            let clear = |p: DVec3| clear_by(p, 0.08);
            let mut spot = None;
            for _ in 0..200 {
                let ang: f64 = b.rng.random_range(0.0..std::f64::consts::TAU);
                let d = b.rng.random_range(0.12..0.2);
                let p = DVec3::new(start.x + d * ang.cos(), start.y + d * ang.sin(), top.z);
                let p = DVec3::new(
                    p.x.clamp(top.x - half[0] + 0.08, top.x + half[0] - 0.08),
                    p.y.clamp(top.y - half[1] + 0.08, top.y + half[1] - 0.08),
                    top.z,
                );
                if clear(p) {
                    spot = Some(p);
                    break;
                }
            }
            if spot.is_none() {
                // Out in front of the opening the object came out of (towards -x, where the
                // demonstrator stands), beside the door's sweep.
                if let Some((c, h)) = footprints
                    .iter()
                    .find(|(c, h)| (start.x - c.x).abs() <= h[0] && (start.y - c.y).abs() <= h[1])
                    .copied()
                {
                    for _ in 0..200 {
                        let p = DVec3::new(
                            c.x - h[0] - b.rng.random_range(0.05..0.25),
                            start.y + b.rng.random_range(-0.45..0.45),
                            top.z,
                        );
                        let on_table = (p.x - top.x).abs() < half[0] - 0.08
                            && (p.y - top.y).abs() < half[1] - 0.08;
                        if on_table && clear(p) {
                            spot = Some(p);
                            break;
                        }
                    }
                }
            }
            if spot.is_none() {
                // Anywhere on the surface clear of them, as near to where the object is now as
                // can be (a drawer opens over the table in front of it).
                let start = state.position;
                let mut best: Option<(f64, DVec3)> = None;
                for _ in 0..400 {
                    let p = DVec3::new(
                        top.x + b.rng.random_range(-1.0..1.0) * (half[0] - 0.08),
                        top.y + b.rng.random_range(-1.0..1.0) * (half[1] - 0.08),
                        top.z,
                    );
                    // Beside an open part, with room for a hand between them.
                    let d = DVec3::new(p.x - start.x, p.y - start.y, 0.0).length();
                    if clear_by(p, 0.14) && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, p));
                    }
                }
                spot = best.map(|(_, p)| p);
            }
            spot.ok_or_else(|| fail(format!("no free spot on the {surface} near the {object}")))?
        }
    };
    if (spot.x - top.x).abs() > half[0] || (spot.y - top.y).abs() > half[1] {
        return Err(fail(format!("the spot {at:?} is off the {surface}")));
    }
    let centre = spot + DVec3::new(0.0, 0.0, state.half_height);
    let palm = centre - carry.offset;
    let lift = DVec3::new(0.0, 0.0, 0.04);
    if inside {
        // In front of the opening at the height of the cavity, then in.
        let front = DVec3::new(top.x - half[0] - 0.12, centre.y, centre.z) - carry.offset + lift;
        b.reach(front, false);
    }
    b.reach(palm + lift, false);
    b.reach(palm, false);
    // Down on the surface: the object stops moving.
    let c = b
        .carries
        .get_mut(object)
        .and_then(|c| c.last_mut())
        .ok_or_else(|| fail(format!("the {object} was never lifted")))?;
    c.t1 = b.t;
    b.event(ContactChange::Begin, object, &entity);
    b.dwell(0.15, 0.3);
    b.event(ContactChange::End, HAND, object);
    let s = b
        .objects
        .get_mut(object)
        .ok_or_else(|| fail(format!("the scene has no free object '{object}'")))?;
    s.held = false;
    s.on = Some(entity);
    s.position = centre;
    let here = b.pos;
    b.reach(here + DVec3::new(0.0, 0.0, 0.08), false);
    if inside {
        let out = DVec3::new(top.x - half[0] - 0.15, here.y, here.z + 0.05);
        b.reach(out, false);
    }
    Ok(())
}
