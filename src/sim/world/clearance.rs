//! Clearance queries: whether arm postures (and what the arm carries) keep a margin from the scene's colliders, without stepping the physics.

use super::*;

/// A carried body: its pose in the tool frame, its colliders in its own frame, its name.
pub(super) type Carried = (Iso3, Vec<(Iso3, SharedShape)>, String);

/// A collision check of arm configurations (and of a carried body) against the scene's
/// colliders as they were when it was made; see [`World::clearance`].
pub struct Clearance<'a> {
    pub(super) world: &'a World,
    pub(super) obstacles: Vec<Obstacle>,
    pub(super) finger: f64,
    /// The carried body: its pose in the tool frame, its colliders in its frame, its name.
    pub(super) carried: Option<Carried>,
    pub(super) margin: f64,
}

impl Clearance<'_> {
    /// The first robot link, or the carried body, within the margin of an obstacle at arm
    /// joints `q`.
    pub fn hit(&self, q: &[f64]) -> Option<crate::plan::collide::ArmHit> {
        let w = self.world;
        if let Some(h) = w.geometry.first_hit(
            &w.chain.base,
            q,
            self.finger,
            &self.obstacles,
            self.margin,
            &[],
        ) {
            return Some(h);
        }
        let (body_in_tool, shapes, name) = self.carried.as_ref()?;
        let at = w.chain.fk(q) * *body_in_tool;
        let scene_hit = shapes.iter().find_map(|(local, shape)| {
            let pose = to_f32(&(at * *local));
            let bounds = crate::plan::collide::bounds(&pose, shape, self.margin);
            self.obstacles.iter().find_map(|o| {
                o.near(&pose, shape, &bounds, self.margin)
                    .then(|| crate::plan::collide::ArmHit {
                        link: name.clone(),
                        entity: o.name.clone(),
                    })
            })
        });
        if scene_hit.is_some() {
            return scene_hit;
        }
        // The arm's own links (the gripper's aside, which hold it) must not touch what it
        // carries either: a forearm swung against the cup knocks it in the grasp.
        let placed: Vec<Obstacle> = shapes
            .iter()
            .map(|(local, shape)| Obstacle::new(at * *local, shape.clone(), name.clone()))
            .collect();
        w.geometry.first_hit(
            &w.chain.base,
            q,
            self.finger,
            &placed,
            self.margin.min(SELF_CLEARANCE),
            &w.gripper_links,
        )
    }

    /// The first configuration of `plan` (every `stride`-th and the last) that [`hit`]s.
    ///
    /// [`hit`]: Clearance::hit
    pub fn path_hit(
        &self,
        plan: &[Vec<f64>],
        stride: usize,
    ) -> Option<(usize, crate::plan::collide::ArmHit)> {
        let n = plan.len();
        (0..n)
            .filter(|i| i % stride.max(1) == 0 || *i + 1 == n)
            .find_map(|i| self.hit(&plan[i]).map(|h| (i, h)))
    }
}
