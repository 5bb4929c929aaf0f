//! Room to reach through an opening: the later steps that reach into the object a handle
//! belongs to, and whether the arm fits through the opening as it now stands.

use super::*;

/// The later steps, before the handle `handle` is taken again, that reach into the object it
/// belongs to (their indices in `rest`): puts something onto a surface inside it or takes
/// something resting there.
pub(super) fn reach_ins(r: &Runner, handle: &str, rest: &[Step]) -> Vec<usize> {
    let Some(owner) = r.scene.grasp(handle).map(|g| g.object.clone()) else {
        return Vec::new();
    };
    let inner: Vec<&str> = r
        .scene
        .config
        .surfaces
        .iter()
        .filter(|s| s.object == owner && crate::scene::enclosed(r.scene, &s.name))
        .map(|s| s.name.as_str())
        .collect();
    let mut out = Vec::new();
    for (i, n) in rest.iter().enumerate() {
        if n.object.as_deref() == Some(handle) && n.action == Action::GraspObject {
            break;
        }
        let reaches = match n.action {
            Action::AttachToPlane => n.surfaces.iter().any(|s| inner.contains(&s.as_str())),
            Action::GraspObject => n.object.as_deref().is_some_and(|o| {
                grasp_entity(&r.world, r.scene, o).is_some_and(|e| {
                    inner.iter().any(|s| {
                        surface_entity(&r.world, r.scene, s).is_some_and(|f| r.world.touching(e, f))
                    })
                })
            }),
            _ => false,
        };
        if reaches {
            out.push(i);
        }
    }
    out
}

/// Whether a later step reaches into the object the handle `handle` belongs to ([`reach_ins`]).
pub(super) fn reaches_in_later(r: &Runner, handle: &str, rest: &[Step]) -> bool {
    !reach_ins(r, handle, rest).is_empty()
}

/// The articulation the handle `handle` turns (its index in the world) and how far it may be
/// opened for the arm to reach through (rad), where the scene gives a `passage_deg`.
pub(super) fn passage_limit(r: &Runner, handle: &str) -> Option<(usize, f64)> {
    let owner = &r.scene.grasp(handle)?.object;
    let a = r
        .scene
        .config
        .articulations
        .iter()
        .find(|a| &a.object == owner && a.passage_deg.is_some())?;
    let index = r
        .world
        .articulations
        .iter()
        .position(|w| w.name == a.name)?;
    Some((index, a.passage_deg?.to_radians()))
}

/// Whether the arm has room, with the scene as it is now, to take each object resting inside
/// the object the handle `handle` belongs to that a later step takes: a grasp of it is
/// planned whose final approach keeps the clearance and whose follow-up the arm can follow.
pub(super) fn passage_clear(r: &Runner, handle: &str, rest: &[Step]) -> bool {
    reach_ins(r, handle, rest).into_iter().all(|i| {
        let n = &rest[i];
        if n.action == Action::AttachToPlane {
            return put_clear(r, handle, rest, i);
        }
        if n.action != Action::GraspObject {
            return true;
        }
        let (Some(object), Some(target)) = (n.object.as_deref(), grasp_target(r, n)) else {
            return true;
        };
        let Some(g) = r.scene.grasp(object) else {
            return true;
        };
        let Some(body) = r.world.object_body(&g.object, g.link.as_deref()) else {
            return true;
        };
        // The way there from the handle, which the arm still holds, does not count.
        let own = body_entities(&r.world, body);
        plan_grasp(r, g, object, body, target, &rest[i + 1..], true)
            .0
            .is_some_and(|(rank, _, _, p2, _)| {
                rank.1
                    && r.world
                        .path_hit(&p2, &own, r.params().free_clearance, CHECK_STRIDE)
                        .is_none()
            })
    })
}

/// Whether the arm that puts an object down inside (step `i` of `rest`, an attach_to_plane)
/// and lets go of it, retreating as far as the release after it does, keeps clear of the
/// part the handle `handle` moves, standing as it stands now: the tool at the object's
/// place, then along its retreat, each posture the IK solution nearest the one before. A
/// place the arm cannot reach says nothing of the part.
pub(super) fn put_clear(r: &Runner, handle: &str, rest: &[Step], i: usize) -> bool {
    let Some(object) = rest[i].object.as_deref() else {
        return true;
    };
    // Where the carry before the put brings the object: above its place.
    let Some(above) = rest[..i]
        .iter()
        .rev()
        .find(|s| s.action == Action::MoveObject && s.object.as_deref() == Some(object))
        .and_then(|s| s.target)
    else {
        return true;
    };
    let (Some(g), Some(h)) = (r.scene.grasp(object), r.scene.grasp(handle)) else {
        return true;
    };
    let Some(part) = r.world.object_body(&h.object, h.link.as_deref()) else {
        return true;
    };
    let part: Vec<&str> = body_entities(&r.world, part)
        .into_iter()
        .filter_map(|e| r.world.entities.get(e).map(String::as_str))
        .collect();
    let place = translated(
        &above.to_dpose(),
        -DVec3::Z * crate::task::extract::CLEARANCE,
    );
    let (tool, approach) = r.scene.grasp_tool_pose(g, &place);
    let retreat = rest[i + 1..]
        .iter()
        .find(|s| s.action == Action::ReleaseObject)
        .and_then(|s| s.distance)
        .unwrap_or(0.0);
    let check = r.world.clearance(&[], None, r.params().free_clearance);
    let mut q = r.q.clone();
    for k in 0..=4 {
        let at = translated(&tool, -approach * retreat * k as f64 / 4.0);
        let Some(next) = r.world.chain.ik_solutions(&at, &q).ok().and_then(|sols| {
            sols.into_iter()
                .min_by(|a, b| max_joint_delta(a, &q).total_cmp(&max_joint_delta(b, &q)))
        }) else {
            return true;
        };
        if check
            .hit(&next)
            .is_some_and(|h| part.contains(&h.entity.as_str()))
        {
            return false;
        }
        q = next;
    }
    true
}
